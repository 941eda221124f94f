//! `aerovdc hil`: hardware in the loop without the hardware (thesis Ch. 10). The simulated plant
//! of `runtime::sim` steps in real time behind emulations of the three links `aerovdc fly`
//! talks to: the flight controller (MSP on a pty, [`fc`]), the arm MCU (its protocol on a pty,
//! [`arm`]) and the motion-capture stream (AVP1 or NatNet over loopback UDP, unicast or
//! multicast, [`mocap`]), with fault injection ([`corrupt`]) for the tests.
//!
//! | file | what |
//! |---|---|
//! | [`mod@run`] | the real-time loop: plant, links, streams, fault options |
//! | [`pty`] | raw pty pairs (`openpty`) |
//! | [`fc`] | the MSP responder (Betaflight's conventions and replies, its MSP task rate) with the 100 ms motor cut of §10.4 |
//! | [`fc_info`] | the identity and status replies MSP clients ask for first |
//! | [`arm`] | joint torques in, encoder counts out at 200 Hz |
//! | [`mocap`] | the pose stream at 120 Hz: AVP1, or NatNet 3.0–4.4 (unicast or multicast) with the server's command answers |
//! | [`corrupt`] | bit flips and garbage bytes on every link |

pub mod arm;
pub mod corrupt;
pub mod fc;
pub mod fc_info;
pub mod mocap;
pub mod pty;
pub mod run;

pub use run::{run, run_on, HilOptions};

/// Prints one event line on stdout and flushes (the tests read them as they come).
pub fn say(line: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{line}");
    let _ = out.flush();
}
