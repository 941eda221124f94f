//! The log files of `aerovdc sim` (`docs/logs.md`): `log.csv` and/or `log.mcap` of the rows of
//! `aerovdc_log`, written as the simulation runs, the derived columns filled with the robot's
//! kernels. The same writers as `fly`'s log thread.

use aerovdc_core::vdc::VdcKernels;
use aerovdc_log::csv::CsvLog;
use aerovdc_log::mcap::McapLog;
use aerovdc_log::{Kinematics, Layout, LogFormat, Row};
use anyhow::{Context, Result};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The open log files of one run.
pub struct SimLogs<K> {
    csv: Option<CsvLog<BufWriter<File>>>,
    mcap: Option<McapLog<BufWriter<File>>>,
    kinematics: Kinematics<K>,
    dir: PathBuf,
}

impl<K: VdcKernels> SimLogs<K> {
    /// Creates the files of `format` in `dir`; `about` is the MCAP's `aerovdc` metadata.
    pub fn create(
        dir: &Path,
        format: LogFormat,
        layout: Layout,
        kinematics: Kinematics<K>,
        about: BTreeMap<String, String>,
    ) -> Result<Self> {
        let open = |name: &str| {
            let p = dir.join(name);
            File::create(&p)
                .map(BufWriter::new)
                .with_context(|| format!("creating {}", p.display()))
        };
        let csv = match format.csv() {
            true => Some(CsvLog::new(open("log.csv")?, layout).context("writing log.csv")?),
            false => None,
        };
        let mcap = match format.mcap() {
            true => {
                Some(McapLog::new(open("log.mcap")?, layout, about).context("writing log.mcap")?)
            }
            false => None,
        };
        Ok(SimLogs {
            csv,
            mcap,
            kinematics,
            dir: dir.to_path_buf(),
        })
    }

    /// One cycle, derived columns filled.
    pub fn write(&mut self, mut row: Row) -> Result<()> {
        self.kinematics.complete(&mut row);
        if let Some(c) = self.csv.as_mut() {
            c.write(&row).context("writing log.csv")?;
        }
        if let Some(m) = self.mcap.as_mut() {
            m.write(&row, &self.kinematics)
                .context("writing log.mcap")?;
        }
        Ok(())
    }

    /// Flushes and closes the files (the MCAP's summary and footer).
    pub fn finish(self) -> Result<()> {
        if let Some(mut c) = self.csv {
            c.flush().context("writing log.csv")?;
        }
        if let Some(m) = self.mcap {
            m.finish()
                .and_then(|mut w| w.flush())
                .with_context(|| format!("writing {}", self.dir.join("log.mcap").display()))?;
        }
        Ok(())
    }
}
