//! The motor guard: whatever ends `fly`, the flight controller receives stop frames, repeated,
//! before the process ends. Stock firmware (Betaflight, MultiWii) keeps applying the last
//! MSP_SET_MOTOR pulses forever, so nothing else would stop the motors.
//!
//! The guard owns a second handle of the flight-controller port (a `dup` of its descriptor)
//! and a stop frame encoded once, at construction: MSP_SET_MOTOR with the stop pulse on every
//! slot. It sends [`STOP_REPEATS`] of them, [`STOP_GAP`] apart:
//!
//! | exit path | who sends |
//! |---|---|
//! | normal end, fail-safe, E-stop, signal, log or link error: `run` returns | [`MotorGuard`]'s `Drop` |
//! | an error returned anywhere after the port opened (`?`) | `Drop`, during the return |
//! | a panic on any thread (unwinding or abort) | the panic hook ([`install_panic_hook`]), then `Drop` while unwinding |
//! | the main loop stalls (a blocked call, a livelock) | the watchdog thread (`crate::watchdog`) |
//!
//! A panic or the watchdog also *trips* the guard: the main loop reads [`MotorGuard::tripped`]
//! every cycle and then sends only stop pulses. SIGKILL and a power cut of the ground PC
//! cannot be caught by any process; `docs/first-flight.md` lists what covers them (the
//! tether, the E-stop relay).

use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;

/// Stop frames sent per exit.
pub const STOP_REPEATS: usize = 5;
/// Time between them.
pub const STOP_GAP: Duration = Duration::from_millis(10);

/// What the guard writes to.
pub type GuardPort = Box<dyn Write + Send>;

struct Shared {
    port: Mutex<GuardPort>,
    stop_frame: Vec<u8>,
    tripped: AtomicBool,
    why: Mutex<Option<&'static str>>,
    frames_sent: AtomicU64,
}

impl Shared {
    /// Sends the stop frame `repeats` times; `patient`: wait for the port lock (not in a panic
    /// hook, where the panicking thread may hold it).
    fn stop(&self, repeats: usize, patient: bool) {
        for k in 0..repeats {
            let port = if patient {
                Some(self.port.lock().unwrap_or_else(|e| e.into_inner()))
            } else {
                (0..50).find_map(|_| match self.port.try_lock() {
                    Ok(p) => Some(p),
                    Err(std::sync::TryLockError::Poisoned(e)) => Some(e.into_inner()),
                    Err(std::sync::TryLockError::WouldBlock) => {
                        std::thread::sleep(Duration::from_micros(200));
                        None
                    }
                })
            };
            if let Some(mut p) = port {
                if p.write_all(&self.stop_frame)
                    .and_then(|_| p.flush())
                    .is_ok()
                {
                    self.frames_sent.fetch_add(1, Ordering::SeqCst);
                }
            }
            if k + 1 < repeats {
                std::thread::sleep(STOP_GAP);
            }
        }
    }
}

/// The guard of one flight (module doc). Cheap to clone: clones share the port.
#[derive(Clone)]
pub struct MotorGuard {
    shared: Arc<Shared>,
    /// Only the original sends on drop (clones are the watchdog's).
    owner: bool,
}

/// The guard the panic hook stops (the flight in progress).
static ACTIVE: OnceLock<Mutex<Option<Arc<Shared>>>> = OnceLock::new();

fn active() -> &'static Mutex<Option<Arc<Shared>>> {
    ACTIVE.get_or_init(|| Mutex::new(None))
}

impl MotorGuard {
    /// A guard writing `stop_frame` (the complete encoded MSP_SET_MOTOR) to `port`; it becomes
    /// the one the panic hook stops.
    pub fn new(port: GuardPort, stop_frame: Vec<u8>) -> Self {
        let shared = Arc::new(Shared {
            port: Mutex::new(port),
            stop_frame,
            tripped: AtomicBool::new(false),
            why: Mutex::new(None),
            frames_sent: AtomicU64::new(0),
        });
        *active().lock().unwrap_or_else(|e| e.into_inner()) = Some(shared.clone());
        MotorGuard {
            shared,
            owner: true,
        }
    }

    /// A handle for another thread (the watchdog); dropping it sends nothing.
    pub fn handle(&self) -> MotorGuard {
        MotorGuard {
            shared: self.shared.clone(),
            owner: false,
        }
    }

    /// Sends the stop frames now.
    pub fn stop_motors(&self) {
        self.shared.stop(STOP_REPEATS, true);
    }

    /// Latches the guard (`why` is reported) and stops the motors.
    pub fn trip(&self, why: &'static str) {
        self.latch(why);
        self.stop_motors();
    }

    fn latch(&self, why: &'static str) {
        if !self.shared.tripped.swap(true, Ordering::SeqCst) {
            *self.shared.why.lock().unwrap_or_else(|e| e.into_inner()) = Some(why);
        }
    }

    /// Whether a panic or the watchdog tripped it, and why.
    pub fn tripped(&self) -> Option<&'static str> {
        if self.shared.tripped.load(Ordering::SeqCst) {
            Some(
                self.shared
                    .why
                    .try_lock()
                    .ok()
                    .and_then(|w| *w)
                    .unwrap_or("tripped"),
            )
        } else {
            None
        }
    }

    /// Stop frames written so far (by every path).
    pub fn frames_sent(&self) -> u64 {
        self.shared.frames_sent.load(Ordering::SeqCst)
    }
}

impl Drop for MotorGuard {
    fn drop(&mut self) {
        if self.owner {
            self.shared.stop(STOP_REPEATS, !std::thread::panicking());
            let mut a = active().lock().unwrap_or_else(|e| e.into_inner());
            if a.as_ref().is_some_and(|s| Arc::ptr_eq(s, &self.shared)) {
                *a = None;
            }
        }
    }
}

/// Installs (once) a panic hook that trips the active guard, stopping the motors, before the
/// previous hook prints the panic. It covers panics on every thread, and `panic = "abort"`.
pub fn install_panic_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let shared = active().try_lock().ok().and_then(|a| a.clone());
            if let Some(s) = shared {
                if !s.tripped.swap(true, Ordering::SeqCst) {
                    if let Ok(mut w) = s.why.try_lock() {
                        *w = Some("panic");
                    }
                }
                s.stop(STOP_REPEATS, false);
            }
            previous(info);
        }));
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The active guard is process-wide: these tests take turns.
    static SERIAL: Mutex<()> = Mutex::new(());

    /// A port that records what was written.
    #[derive(Clone, Default)]
    struct Recorder(Arc<Mutex<Vec<u8>>>);

    impl Write for Recorder {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn drop_sends_the_stop_frame_repeatedly_and_clones_do_not() {
        let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
        let rec = Recorder::default();
        let g = MotorGuard::new(Box::new(rec.clone()), b"STOP".to_vec());
        drop(g.handle());
        assert!(rec.0.lock().unwrap().is_empty());
        drop(g);
        assert_eq!(
            rec.0.lock().unwrap().as_slice(),
            b"STOP".repeat(STOP_REPEATS)
        );
    }

    #[test]
    fn a_panic_on_another_thread_trips_the_guard_and_stops() {
        let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
        install_panic_hook();
        let rec = Recorder::default();
        let g = MotorGuard::new(Box::new(rec.clone()), b"S".to_vec());
        let _ = std::thread::spawn(|| panic!("injected")).join();
        assert_eq!(g.tripped(), Some("panic"));
        assert_eq!(rec.0.lock().unwrap().len(), STOP_REPEATS);
        drop(g);
        assert_eq!(rec.0.lock().unwrap().len(), 2 * STOP_REPEATS);
    }
}
