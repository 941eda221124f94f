//! Optional real-time setup of the flight process (thesis §10.3.3: "it is paramount that this
//! entire process happens with minimal latency"):
//!
//! - SCHED_FIFO for the calling thread, so ordinary threads cannot preempt the loop;
//! - `mlockall(MCL_CURRENT | MCL_FUTURE)`, so no page fault stalls it;
//! - the calling thread's timer slack (`prctl(PR_SET_TIMERSLACK)`): Linux lets the sleeps of
//!   ordinary threads end up to 50 µs late by default, to batch wake-ups. Needs no privilege.
//!
//! The first two need privileges (root, CAP_SYS_NICE / CAP_IPC_LOCK, or rtprio / memlock limits
//! in `/etc/security/limits.conf`). A refusal is reported, never fatal: the loop still runs,
//! with the lateness [`super::measure_loop`] shows.

use std::fmt;

/// What to ask for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RealtimeRequest {
    /// SCHED_FIFO priority (1..=99 on Linux) for the calling thread; `None`: keep the default
    /// scheduler.
    pub fifo_priority: Option<i32>,
    /// Lock all current and future pages in RAM.
    pub lock_memory: bool,
    /// Timer slack (ns, ≥ 1) for the calling thread; `None`: keep the default (50 µs).
    pub timer_slack_ns: Option<u64>,
}

impl RealtimeRequest {
    /// Everything the flight loop wants: SCHED_FIFO at `priority`, memory locked, 1 ns slack.
    pub fn flight(priority: i32) -> Self {
        RealtimeRequest {
            fifo_priority: Some(priority),
            lock_memory: true,
            timer_slack_ns: Some(1),
        }
    }
}

/// The outcome of one request.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    NotRequested,
    Granted,
    /// Refused, with the reason (the OS error).
    Denied(String),
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Outcome::NotRequested => write!(f, "not requested"),
            Outcome::Granted => write!(f, "granted"),
            Outcome::Denied(why) => write!(f, "denied ({why})"),
        }
    }
}

/// What [`apply_realtime`] obtained.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RealtimeReport {
    pub fifo_priority: Option<i32>,
    pub scheduling: Outcome,
    pub memory_lock: Outcome,
    pub timer_slack: Outcome,
}

impl fmt::Display for RealtimeReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.fifo_priority {
            Some(p) => write!(f, "SCHED_FIFO priority {p}: {}", self.scheduling)?,
            None => write!(f, "SCHED_FIFO: {}", self.scheduling)?,
        }
        write!(
            f,
            "; mlockall: {}; timer slack: {}",
            self.memory_lock, self.timer_slack
        )
    }
}

/// Applies `request` to the calling thread (scheduling) and the process (memory lock).
pub fn apply_realtime(request: &RealtimeRequest) -> RealtimeReport {
    RealtimeReport {
        fifo_priority: request.fifo_priority,
        scheduling: match request.fifo_priority {
            None => Outcome::NotRequested,
            Some(priority) => set_fifo(priority),
        },
        memory_lock: if request.lock_memory {
            lock_memory()
        } else {
            Outcome::NotRequested
        },
        timer_slack: match request.timer_slack_ns {
            None => Outcome::NotRequested,
            Some(ns) => set_timer_slack(ns),
        },
    }
}

#[cfg(target_os = "linux")]
fn set_fifo(priority: i32) -> Outcome {
    // SAFETY: plain queries of constants, no pointers.
    let (lo, hi) = unsafe {
        (
            libc::sched_get_priority_min(libc::SCHED_FIFO),
            libc::sched_get_priority_max(libc::SCHED_FIFO),
        )
    };
    if priority < lo || priority > hi {
        return Outcome::Denied(format!("priority outside {lo}..={hi}"));
    }
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: pthread_self() is the calling thread, always valid; `param` is a valid
    // sched_param that outlives the call, which only reads it.
    let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
    if rc == 0 {
        Outcome::Granted
    } else {
        Outcome::Denied(std::io::Error::from_raw_os_error(rc).to_string())
    }
}

#[cfg(not(target_os = "linux"))]
fn set_fifo(_priority: i32) -> Outcome {
    Outcome::Denied("SCHED_FIFO setup is implemented for Linux only".into())
}

#[cfg(target_os = "linux")]
fn lock_memory() -> Outcome {
    // SAFETY: mlockall takes flags only; it changes paging, not memory contents.
    let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
    if rc == 0 {
        Outcome::Granted
    } else {
        Outcome::Denied(std::io::Error::last_os_error().to_string())
    }
}

#[cfg(not(target_os = "linux"))]
fn lock_memory() -> Outcome {
    Outcome::Denied("mlockall setup is implemented for Linux only".into())
}

#[cfg(target_os = "linux")]
fn set_timer_slack(ns: u64) -> Outcome {
    // 0 would mean "back to the default", so ask for at least 1 ns.
    let ns = ns.max(1) as libc::c_ulong;
    // SAFETY: PR_SET_TIMERSLACK takes one integer argument and touches no memory of ours.
    let rc = unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, ns, 0, 0, 0) };
    if rc == 0 {
        Outcome::Granted
    } else {
        Outcome::Denied(std::io::Error::last_os_error().to_string())
    }
}

#[cfg(not(target_os = "linux"))]
fn set_timer_slack(_ns: u64) -> Outcome {
    Outcome::Denied("timer slack is a Linux setting".into())
}
