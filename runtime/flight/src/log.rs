//! The flight log, off the control loop: the loop pushes fixed-size [`Row`]s and [`Event`]s
//! into a bounded channel preallocated at start-up ([`LOG_CAPACITY`] entries, about 12 s at
//! 340 Hz) and never waits; the writer thread formats them, writes `log.csv`, prints the
//! events to standard output, and flushes whenever it has caught up.
//!
//! - **A slow disk** fills the channel; the loop then drops rows and counts them
//!   (`log.rows_dropped` in `summary.json`). It never blocks.
//! - **A failing disk** (full, I/O error): the writer stops writing, keeps draining, and raises
//!   [`LogSender::failed`]; the loop turns that into the `log_write_failed` trigger, which lands.
//! - Every row carries `mono_ns`, the CLOCK_MONOTONIC time of its cycle start: the log's time
//!   origin is the first row's `mono_ns − t·1e9`.
//! - `--log mcap|both`: the writer also writes `log.mcap` ([`aerovdc_log::mcap`]) from the same
//!   rows; the loop does nothing more for it.
//!
//! The rows and their columns are `aerovdc_log`'s, the same as `sim`'s (`docs/logs.md`); the
//! writer thread fills the derived ones (end-effector position, thrusts) with the robot's
//! kernels before writing.

use crate::failsafe::{Detail, FlightState, Trigger};
use aerovdc_core::vdc::VdcKernels;
use aerovdc_log::csv::CsvLog;
use aerovdc_log::mcap::McapLog;
pub use aerovdc_log::schema::Row;
use aerovdc_log::{Kinematics, Layout};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TryRecvError, TrySendError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

/// Entries the channel holds.
pub const LOG_CAPACITY: usize = 4096;

/// Something the operator reads on standard output (and tests parse), one line each.
#[derive(Clone, Copy, Debug)]
pub enum Event {
    /// `ARMED ...`, with the names given to [`spawn`].
    Armed { mono_ns: u64 },
    /// `FAILSAFE trigger=... state=... detail=...`: a trigger changed the state.
    Failsafe {
        trigger: Trigger,
        detail: Detail,
        state: FlightState,
        t: f64,
        mono_ns: u64,
        cycle: u64,
    },
    /// `COMPLETE`: the mission ended; landing follows.
    Complete { t: f64, mono_ns: u64 },
    /// `TOUCHDOWN`: the land detector fired; disarmed.
    Touchdown { t: f64, mono_ns: u64 },
    /// `WARNING ...`: e.g. low battery.
    Warning {
        detail: Detail,
        t: f64,
        mono_ns: u64,
    },
}

// Rows by value, not boxed: the loop must not allocate.
#[allow(clippy::large_enum_variant)]
enum Entry {
    Row(Row),
    Event(Event),
}

/// What the writer thread reports when joined.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct LogStats {
    pub rows_written: u64,
    /// Rows the loop dropped because the channel was full.
    pub rows_dropped: u64,
    pub events_dropped: u64,
    /// The first write error, if any.
    pub write_error: Option<String>,
    /// Messages written to `log.mcap` (0 without it).
    pub mcap_messages: u64,
}

/// The loop's end of the log.
pub struct LogSender {
    tx: SyncSender<Entry>,
    failed: Arc<AtomicBool>,
    rows_dropped: u64,
    events_dropped: u64,
}

impl LogSender {
    /// Queues a row; never blocks (a full channel drops it, counted).
    pub fn row(&mut self, row: Row) {
        if let Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) =
            self.tx.try_send(Entry::Row(row))
        {
            self.rows_dropped += 1;
        }
    }

    /// Queues an event; never blocks.
    pub fn event(&mut self, event: Event) {
        if self.tx.try_send(Entry::Event(event)).is_err() {
            self.events_dropped += 1;
        }
    }

    /// The writer could not write (the loop should land).
    pub fn failed(&self) -> bool {
        self.failed.load(Ordering::Relaxed)
    }

    /// Closes the channel and waits for the writer to finish.
    pub fn finish(self, writer: JoinHandle<LogStats>) -> LogStats {
        let (rows_dropped, events_dropped) = (self.rows_dropped, self.events_dropped);
        drop(self.tx);
        let mut stats = writer.join().unwrap_or_else(|_| LogStats {
            write_error: Some("the log writer panicked".into()),
            ..LogStats::default()
        });
        stats.rows_dropped = rows_dropped;
        stats.events_dropped = events_dropped;
        stats
    }
}

/// Names printed with the `ARMED` event.
#[derive(Clone, Debug)]
pub struct Header {
    pub robot: String,
    pub mission: String,
    pub controller: String,
    pub rate_hz: f64,
}

/// The kinematics the flight's log writer derives with: on the robot's generated kernels.
pub type FlightKinematics = Kinematics<Box<dyn VdcKernels + Send>>;

/// What the writer thread writes to.
pub struct Outputs {
    /// `log.csv`, if written.
    pub csv: Option<Box<dyn Write + Send>>,
    /// `log.mcap` and its `aerovdc` metadata, if written (needs `kinematics`).
    pub mcap: Option<(File, BTreeMap<String, String>)>,
    /// The derived columns and the frames; without it they are NaN and no MCAP is written.
    pub kinematics: Option<FlightKinematics>,
}

/// Creates `path` (header written) and starts the writer thread.
pub fn spawn(
    path: &Path,
    n_arm: usize,
    n_rotors: usize,
    header: Header,
) -> std::io::Result<(LogSender, JoinHandle<LogStats>)> {
    spawn_to(Box::new(File::create(path)?), n_arm, n_rotors, header)
}

/// [`spawn`] on any writer (tests: a disk that fills up).
pub fn spawn_to(
    out: Box<dyn Write + Send>,
    n_arm: usize,
    n_rotors: usize,
    header: Header,
) -> std::io::Result<(LogSender, JoinHandle<LogStats>)> {
    let outputs = Outputs {
        csv: Some(out),
        mcap: None,
        kinematics: None,
    };
    spawn_outputs(outputs, Layout::new(n_arm, n_rotors), header)
}

/// Starts the writer thread on `outputs`, headers written.
pub fn spawn_outputs(
    outputs: Outputs,
    layout: Layout,
    header: Header,
) -> std::io::Result<(LogSender, JoinHandle<LogStats>)> {
    let csv = match outputs.csv {
        Some(out) => {
            let mut c = CsvLog::new(BufWriter::new(out), layout)?;
            c.flush()?;
            Some(c)
        }
        None => None,
    };
    let mcap = match (outputs.mcap, &outputs.kinematics) {
        (Some((file, about)), Some(_)) => Some(McapLog::new(BufWriter::new(file), layout, about)?),
        (Some(_), None) => {
            return Err(std::io::Error::other(
                "an MCAP log needs the robot's kinematics",
            ))
        }
        (None, _) => None,
    };
    let (tx, rx) = sync_channel(LOG_CAPACITY);
    let failed = Arc::new(AtomicBool::new(false));
    let writer = Writer {
        csv,
        mcap,
        kinematics: outputs.kinematics,
        header,
        failed: failed.clone(),
        error: Arc::new(Mutex::new(None)),
    };
    let handle = std::thread::Builder::new()
        .name("log-writer".into())
        .spawn(move || writer.run(rx))?;
    Ok((
        LogSender {
            tx,
            failed,
            rows_dropped: 0,
            events_dropped: 0,
        },
        handle,
    ))
}

struct Writer {
    csv: Option<CsvLog<BufWriter<Box<dyn Write + Send>>>>,
    mcap: Option<McapLog<BufWriter<File>>>,
    kinematics: Option<FlightKinematics>,
    header: Header,
    failed: Arc<AtomicBool>,
    error: Arc<Mutex<Option<String>>>,
}

impl Writer {
    fn run(mut self, rx: Receiver<Entry>) -> LogStats {
        let mut stats = LogStats::default();
        let mut pending = false;
        loop {
            let entry = match rx.try_recv() {
                Ok(e) => e,
                Err(TryRecvError::Empty) => {
                    if pending {
                        pending = false;
                        if let Some(c) = self.csv.as_mut() {
                            let r = c.flush();
                            self.check(r, &mut stats);
                        }
                    }
                    match rx.recv() {
                        Ok(e) => e,
                        Err(_) => break,
                    }
                }
                Err(TryRecvError::Disconnected) => break,
            };
            match entry {
                Entry::Row(mut r) => {
                    if self.failed.load(Ordering::Relaxed) {
                        continue;
                    }
                    if let Some(k) = &self.kinematics {
                        k.complete(&mut r);
                    }
                    let mut ok = true;
                    if let Some(c) = self.csv.as_mut() {
                        let w = c.write(&r);
                        ok &= self.check(w, &mut stats);
                    }
                    if let (Some(m), Some(k)) = (self.mcap.as_mut(), &self.kinematics) {
                        let w = m.write(&r, k).map(|n| stats.mcap_messages += n);
                        ok &= self.check(w, &mut stats);
                    }
                    if ok {
                        stats.rows_written += 1;
                        pending = true;
                    }
                }
                Entry::Event(e) => say(&self.event_line(&e)),
            }
        }
        if let Some(mut c) = self.csv.take() {
            let r = c.flush();
            self.check(r, &mut stats);
        }
        if let Some(m) = self.mcap.take() {
            let r = m.finish().and_then(|mut w| w.flush());
            self.check(r, &mut stats);
        }
        stats.write_error = self.error.lock().ok().and_then(|e| e.clone());
        stats
    }

    /// Records the first error; true when `r` is fine.
    fn check(&mut self, r: std::io::Result<()>, _stats: &mut LogStats) -> bool {
        match r {
            Ok(()) => true,
            Err(e) => {
                if !self.failed.swap(true, Ordering::Relaxed) {
                    if let Ok(mut slot) = self.error.lock() {
                        *slot = Some(e.to_string());
                    }
                    say(&format!("LOG_ERROR {e}"));
                }
                false
            }
        }
    }

    fn event_line(&self, e: &Event) -> String {
        let h = &self.header;
        match *e {
            Event::Armed { mono_ns } => format!(
                "ARMED robot={} mission={} controller={} rate={} Hz mono_ns={mono_ns}",
                h.robot, h.mission, h.controller, h.rate_hz
            ),
            Event::Failsafe {
                trigger,
                detail,
                state,
                t,
                mono_ns,
                cycle,
            } => format!(
                "FAILSAFE trigger={} state={state:?} t={t:.4} mono_ns={mono_ns} cycle={cycle} detail={detail}",
                trigger.name()
            ),
            Event::Complete { t, mono_ns } => format!("COMPLETE t={t:.4} mono_ns={mono_ns}"),
            Event::Touchdown { t, mono_ns } => format!("TOUCHDOWN t={t:.4} mono_ns={mono_ns}"),
            Event::Warning { detail, t, mono_ns } => {
                format!("WARNING t={t:.4} mono_ns={mono_ns} detail={detail}")
            }
        }
    }
}

/// One line on standard output, flushed; errors (a closed terminal after SIGHUP) ignored.
pub fn say(line: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{line}");
    let _ = out.flush();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> Header {
        Header {
            robot: "r".into(),
            mission: "m".into(),
            controller: "c".into(),
            rate_hz: 340.0,
        }
    }

    #[test]
    fn rows_arrive_in_order_with_the_header() {
        let dir = std::env::temp_dir().join(format!("aerovdc-log-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("log.csv");
        let (mut tx, h) = spawn(&path, 2, 4, header()).unwrap();
        for c in 0..100 {
            tx.row(Row {
                cycle: c,
                ..Row::default()
            });
        }
        let stats = tx.finish(h);
        assert_eq!(stats.rows_written, 100);
        assert_eq!(stats.rows_dropped, 0);
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<_> = text.lines().collect();
        assert_eq!(lines.len(), 101);
        assert!(lines[0].starts_with("cycle,t,mono_ns,state"));
        assert_eq!(lines[0].split(',').count(), lines[100].split(',').count());
        assert!(lines[100].starts_with("99,"));
        std::fs::remove_dir_all(dir).ok();
    }

    /// Fails every write after `ok` bytes, like a disk that fills up.
    struct FillsUp {
        ok: usize,
    }

    impl Write for FillsUp {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            if b.len() > self.ok {
                return Err(std::io::Error::from_raw_os_error(libc::ENOSPC));
            }
            self.ok -= b.len();
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_full_disk_raises_the_flag_and_the_loop_never_blocks() {
        let (mut tx, h) = spawn_to(Box::new(FillsUp { ok: 20_000 }), 2, 4, header()).unwrap();
        let mut waited = 0;
        for c in 0..(10 * LOG_CAPACITY as u64) {
            tx.row(Row {
                cycle: c,
                ..Row::default()
            });
            if c % 1000 == 0 {
                std::thread::sleep(std::time::Duration::from_millis(1));
                waited += 1;
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
        assert!(tx.failed());
        let stats = tx.finish(h);
        assert!(
            stats.write_error.unwrap().contains("space"),
            "ENOSPC reported"
        );
        assert!(stats.rows_written < 400, "{}", stats.rows_written);
        assert!(waited > 0);
    }

    #[test]
    fn a_disk_full_at_creation_is_an_error() {
        if Path::new("/dev/full").exists() {
            assert!(spawn(Path::new("/dev/full"), 2, 4, header()).is_err());
        }
    }
}
