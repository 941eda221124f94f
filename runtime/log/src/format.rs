//! Which log files a run writes (`--log`).

use serde::Serialize;
use std::str::FromStr;

/// `--log csv|mcap|both`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LogFormat {
    /// `log.csv` only.
    #[default]
    Csv,
    /// `log.mcap` only.
    Mcap,
    /// Both, with the same rows.
    Both,
}

impl LogFormat {
    pub fn csv(self) -> bool {
        self != LogFormat::Mcap
    }
    pub fn mcap(self) -> bool {
        self != LogFormat::Csv
    }
}

impl FromStr for LogFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "csv" => Ok(LogFormat::Csv),
            "mcap" => Ok(LogFormat::Mcap),
            "both" => Ok(LogFormat::Both),
            _ => Err(format!("--log {s}: expected csv, mcap or both")),
        }
    }
}
