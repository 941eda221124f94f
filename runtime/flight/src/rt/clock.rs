//! The monotonic clock (CLOCK_MONOTONIC) in nanoseconds, and absolute sleeps on it.
//!
//! Times are `u64` nanoseconds since an arbitrary origin (boot on Linux): 584 years of range,
//! integer arithmetic for deadlines, and the same clock `clock_nanosleep` sleeps on.

/// Now on CLOCK_MONOTONIC (ns).
pub fn now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; clock_gettime only writes into it.
    // CLOCK_MONOTONIC always exists, so the call cannot fail with a valid pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    (ts.tv_sec as u64)
        .saturating_mul(1_000_000_000)
        .saturating_add(ts.tv_nsec as u64)
}

/// Sleeps until CLOCK_MONOTONIC reaches `deadline_ns`, with an absolute
/// `clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)`: no drift from computing a relative
/// interval, and a signal (EINTR) just sleeps again to the same deadline.
#[cfg(target_os = "linux")]
pub fn sleep_until_ns(deadline_ns: u64) {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: `ts` is a valid timespec with tv_nsec < 1e9; with TIMER_ABSTIME the
        // remaining-time pointer is unused and may be null.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                std::ptr::null_mut(),
            )
        };
        if rc != libc::EINTR {
            break;
        }
    }
}

/// Elsewhere: a relative sleep for the remaining time.
#[cfg(not(target_os = "linux"))]
pub fn sleep_until_ns(deadline_ns: u64) {
    let now = now_ns();
    if deadline_ns > now {
        std::thread::sleep(std::time::Duration::from_nanos(deadline_ns - now));
    }
}

/// Busy-waits until CLOCK_MONOTONIC reaches `deadline_ns`; returns the time it saw last.
pub fn spin_until_ns(deadline_ns: u64) -> u64 {
    loop {
        let now = now_ns();
        if now >= deadline_ns {
            return now;
        }
        std::hint::spin_loop();
    }
}
