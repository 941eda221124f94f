//! `aerovdc motor-test`: **propellers off**, each rotor in turn at a low pulse, so that the
//! rotor → MSP_SET_MOTOR slot map (`[motors] slots` of the hardware file) and each motor's
//! spin direction can be checked on the bench against the URDF (`aerovdc check` lists the
//! rotors and their directions).
//!
//! For each rotor j (URDF order), or only the one asked for: `MOTOR_TEST rotor=j slot=s
//! pulse_us=p` is printed, then MSP_SET_MOTOR is sent at `[motor_test] rate_hz` with rotor j's
//! slot at `pulse_us` and every other slot at the ESC stop pulse, for `seconds`, then motor
//! stop for `pause_s`. At the end, and at once on SIGINT/SIGTERM (Ctrl-C) or a line on
//! standard input, motor stop is sent for 0.2 s before exiting (`MOTOR_TEST_DONE`). The
//! firmware must apply MSP_SET_MOTOR (Betaflight does while disarmed, its configurator's motor
//! tab; `docs/links.md`).

use crate::fc::{FcConfig, FcLink, FcStats};
use crate::hardware::{HardwareSetup, MspSchedule};
use crate::link::msp_messages::MAX_MOTORS;
use crate::link::open_serial;
use crate::rt::clock::now_ns;
use crate::rt::RateTimer;
use crate::signals;
use anyhow::{anyhow, Context, Result};
use serde::Serialize;
use std::time::Duration;

/// How long motor stop is sent before exiting (s).
pub const STOP_HOLD_S: f64 = 0.2;

/// What `motor-test` is told.
#[derive(Clone, Debug)]
pub struct MotorTestOptions {
    pub fc_port: String,
    pub baud: u32,
    /// Rotors of the robot.
    pub rotors: usize,
    /// Only this rotor (1-based).
    pub only: Option<usize>,
    pub hardware: HardwareSetup,
    /// Watch standard input for the stop line.
    pub stop_on_stdin: bool,
}

/// One rotor spun.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct MotorTestStep {
    pub rotor: usize,
    pub slot: usize,
    pub pulse_us: u16,
    pub commands: u64,
}

/// The outcome.
#[derive(Clone, Debug, Serialize)]
pub struct MotorTestSummary {
    pub steps: Vec<MotorTestStep>,
    /// Ended early by a signal or a line on standard input.
    pub interrupted: bool,
    pub fc: FcStats,
}

fn say(line: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{line}");
    let _ = out.flush();
}

fn stop_requested() -> bool {
    signals::stop_requested() || signals::stdin_requested()
}

/// Runs the test; motor stop is sent on every way out once the port is open.
pub fn run(opts: &MotorTestOptions) -> Result<MotorTestSummary> {
    let h = &opts.hardware;
    let t = &h.motor_test;
    if let Some(r) = opts.only {
        if !(1..=opts.rotors).contains(&r) {
            return Err(anyhow!(
                "--rotor {r}: the robot has rotors 1..={}",
                opts.rotors
            ));
        }
    }
    signals::install().context("installing the SIGINT/SIGTERM handler")?;
    if opts.stop_on_stdin {
        signals::watch_stdin();
    }
    let port = open_serial(&opts.fc_port, opts.baud, Duration::ZERO)?;
    let stop = h.range.stop().pulse_us_u16();
    let mut fc = FcLink::new(
        port,
        FcConfig {
            frame: h.frame,
            slots: h.slots,
            // The battery only: the test reads no attitude.
            schedule: MspSchedule {
                attitude_every: u32::MAX,
                raw_imu_every: u32::MAX,
                analog_every: 1,
            },
            version: h.version,
            stop_us: stop,
        },
    );
    let mut timer = RateTimer::new(t.rate_hz).map_err(|e| anyhow!("{e}"))?;
    let pulse = t.pulse_us.round() as u16;
    let rotors: Vec<usize> = match opts.only {
        Some(r) => vec![r - 1],
        None => (0..opts.rotors).collect(),
    };
    let mut steps = Vec::new();
    let mut interrupted = false;
    let mut result: Result<(), crate::link::LinkError> = Ok(());
    // Runs `seconds` of commands with `pwm`; false when stopped or the link failed.
    let mut hold = |fc: &mut FcLink<_>, pwm: &[u16; MAX_MOTORS], seconds: f64, sent: &mut u64| {
        let end = now_ns() + (seconds * 1e9) as u64;
        loop {
            timer.wait();
            if stop_requested() {
                return Ok(false);
            }
            fc.poll()?;
            fc.command(pwm)?;
            *sent += 1;
            if now_ns() >= end {
                return Ok(true);
            }
        }
    };
    for &j in &rotors {
        let slot = h.slots.slot_of(j);
        say(&format!(
            "MOTOR_TEST rotor={} slot={slot} pulse_us={pulse} seconds={} mono_ns={}",
            j + 1,
            t.seconds,
            now_ns()
        ));
        let mut pwm = [stop; MAX_MOTORS];
        pwm[j] = pulse;
        let mut commands = 0;
        let spun = hold(&mut fc, &pwm, t.seconds, &mut commands);
        steps.push(MotorTestStep {
            rotor: j + 1,
            slot,
            pulse_us: pulse,
            commands,
        });
        let paused = spun.and_then(|ok| {
            if ok && t.pause_s > 0.0 {
                hold(&mut fc, &[stop; MAX_MOTORS], t.pause_s, &mut 0)
            } else {
                Ok(ok)
            }
        });
        match paused {
            Ok(true) => {}
            Ok(false) => {
                interrupted = true;
                break;
            }
            Err(e) => {
                result = Err(e);
                break;
            }
        }
    }
    // Motor stop, whatever happened (a lost link makes this fail too, quietly).
    let end = now_ns() + (STOP_HOLD_S * 1e9) as u64;
    while now_ns() < end {
        if fc.command(&[stop; MAX_MOTORS]).is_err() {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    say(&format!(
        "MOTOR_TEST_DONE interrupted={interrupted} mono_ns={}",
        now_ns()
    ));
    result.context("flight-controller link")?;
    Ok(MotorTestSummary {
        steps,
        interrupted,
        fc: fc.stats(),
    })
}
