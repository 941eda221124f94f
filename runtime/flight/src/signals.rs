//! The E-stop of the ground PC (thesis §10.4: "an emergency stop (E-stop) button is also
//! mounted beside the ground PC"): SIGINT, SIGTERM, SIGHUP (a dropped ssh session) and SIGQUIT
//! set a flag that the main loop reads once per cycle; it then stops the motors and finishes
//! the log. Should the loop be stalled, the watchdog (`crate::watchdog`) stops them. An optional file path is a
//! second E-stop (`touch FILE`), and a line on standard input (the Enter key) a third
//! ([`watch_stdin`]; end of input is not a stop, so `< /dev/null` flies). The line `arm` on
//! standard input is the operator's arm command.
//!
//! The handler only stores to an `AtomicBool` (async-signal-safe); installed with `sigaction`.

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);
static SIGNAL: AtomicI32 = AtomicI32::new(0);
static STDIN: AtomicBool = AtomicBool::new(false);
static ARM: AtomicBool = AtomicBool::new(false);

/// Reads standard input on a thread of its own: a line `arm` is the operator's arm command
/// ([`arm_requested`]); any other line (the Enter key) requests the E-stop. End of input is
/// neither.
pub fn watch_stdin() {
    std::thread::spawn(|| {
        let mut line = String::new();
        while matches!(std::io::stdin().read_line(&mut line), Ok(n) if n > 0) {
            if line.trim() == "arm" {
                ARM.store(true, Ordering::SeqCst);
            } else {
                STDIN.store(true, Ordering::SeqCst);
            }
            line.clear();
        }
    });
}

/// A line other than `arm` arrived on standard input ([`watch_stdin`]).
pub fn stdin_requested() -> bool {
    STDIN.load(Ordering::SeqCst)
}

/// The operator typed `arm` ([`watch_stdin`]).
pub fn arm_requested() -> bool {
    ARM.load(Ordering::SeqCst)
}

/// Forgets an arm command that was refused: the operator must type `arm` again.
pub fn clear_arm_request() {
    ARM.store(false, Ordering::SeqCst);
}

extern "C" fn on_signal(signal: libc::c_int) {
    SIGNAL.store(signal, Ordering::SeqCst);
    STOP.store(true, Ordering::SeqCst);
}

/// Installs the handler for SIGINT, SIGTERM, SIGHUP and SIGQUIT. Returns the OS error when `sigaction` refuses.
pub fn install() -> std::io::Result<()> {
    for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP, libc::SIGQUIT] {
        // SAFETY: a zeroed sigaction is valid; the handler only touches atomics.
        let ok = unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
            libc::sigemptyset(&mut action.sa_mask);
            action.sa_flags = libc::SA_RESTART;
            libc::sigaction(signal, &action, std::ptr::null_mut()) == 0
        };
        if !ok {
            return Err(std::io::Error::last_os_error());
        }
    }
    Ok(())
}

/// True once one of the handled signals arrived.
pub fn stop_requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// The signal that arrived ("SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT"), if any.
pub fn signal_name() -> Option<&'static str> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        libc::SIGINT => Some("SIGINT"),
        libc::SIGTERM => Some("SIGTERM"),
        libc::SIGHUP => Some("SIGHUP"),
        libc::SIGQUIT => Some("SIGQUIT"),
        _ => Some("signal"),
    }
}
