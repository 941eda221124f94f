//! Faults `fly` can inject into itself, for the exit-path tests against `aerovdc hil`
//! (`fly --inject-fault KIND@SECONDS`, hidden from `--help`): a panic in the main loop, a
//! stall of the main loop (the watchdog's case), and a log disk that fails (`ENOSPC`). Times
//! are seconds after arming.

use std::io::Write;
use std::str::FromStr;

/// What to inject.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FaultKind {
    Panic,
    /// The main loop sleeps this long (s) once.
    Stall(f64),
    LogError,
}

/// A fault and when (s after arming).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fault {
    pub kind: FaultKind,
    pub at_s: f64,
}

impl FromStr for Fault {
    type Err = String;

    /// `panic@2`, `stall@2` (1 s), `stall:0.5@2`, `log-error@2`.
    fn from_str(s: &str) -> Result<Self, String> {
        let (kind, at) = s
            .split_once('@')
            .ok_or_else(|| format!("{s}: expected KIND@SECONDS"))?;
        let at_s: f64 = at
            .parse()
            .ok()
            .filter(|t: &f64| t.is_finite() && *t >= 0.0)
            .ok_or_else(|| format!("{s}: {at} is not a time ≥ 0"))?;
        let kind = match kind.split_once(':') {
            None if kind == "panic" => FaultKind::Panic,
            None if kind == "log-error" => FaultKind::LogError,
            None if kind == "stall" => FaultKind::Stall(1.0),
            Some(("stall", d)) => FaultKind::Stall(
                d.parse()
                    .ok()
                    .filter(|d: &f64| d.is_finite() && *d > 0.0)
                    .ok_or_else(|| format!("{s}: {d} is not a duration > 0"))?,
            ),
            _ => return Err(format!("{s}: expected panic, stall[:S] or log-error")),
        };
        Ok(Fault { kind, at_s })
    }
}

/// A log file whose writes fail with `ENOSPC` once `fail` is set.
pub struct FailingDisk<W> {
    pub inner: W,
    pub fail: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

impl<W: Write> Write for FailingDisk<W> {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        if self.fail.load(std::sync::atomic::Ordering::Relaxed) {
            Err(std::io::Error::from_raw_os_error(libc::ENOSPC))
        } else {
            self.inner.write(b)
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        if self.fail.load(std::sync::atomic::Ordering::Relaxed) {
            Err(std::io::Error::from_raw_os_error(libc::ENOSPC))
        } else {
            self.inner.flush()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faults_parse_and_bad_ones_say_why() {
        assert_eq!(
            "stall:0.5@2".parse::<Fault>().unwrap(),
            Fault {
                kind: FaultKind::Stall(0.5),
                at_s: 2.0
            }
        );
        assert_eq!("panic@0".parse::<Fault>().unwrap().kind, FaultKind::Panic);
        for bad in ["panic", "panic@-1", "stall:nan@1", "boom@1", "log-error@x"] {
            assert!(bad.parse::<Fault>().is_err(), "{bad}");
        }
    }
}
