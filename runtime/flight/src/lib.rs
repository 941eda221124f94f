//! The flight runtime on the ground PC (thesis Ch. 10, §10.3–10.4): `aerovdc fly`.
//!
//! | file | what |
//! |---|---|
//! | [`mod@run`] | the main thread at the IMU rate: telemetry, estimate, mission, controller, ESC pulses, log |
//! | [`fc`] | the MSP link to the flight controller (§10.3.3): slots, schedule, fixed send buffer |
//! | [`fc_frame`] | the firmware's frame (Betaflight's by default) → B0 |
//! | [`fc_requests`] | the requests in flight, to stamp each reply with its request's time |
//! | [`hardware`] | the hardware file: motor, ESC, battery, encoder constants, slot map, frame, schedule |
//! | [`motor_slots`] | rotor → MSP_SET_MOTOR slot |
//! | [`motor_test`] | `aerovdc motor-test`: each motor in turn at idle, propellers off |
//! | [`arm`] | the arm thread at 200 Hz (§10.3.2) |
//! | [`mocap`] | the motion-capture thread, AVP1 or NatNet over UDP (§10.3.1) |
//! | [`estimate`] | differentiation and low-pass filtering into a `Measured` (§10.3.1–10.3.2) |
//! | [`actuate`] | command → thrusts → ESC pulses, saturation counts, the non-finite guard |
//! | [`failsafe`] | the flight states and the escalation table, as a pure type (§10.4) |
//! | [`prearm`] | the pre-arm checks |
//! | [`maneuver`] | take-off, landing and fail-safe descent references |
//! | [`guard`] | stop frames on every exit: drop, panic hook |
//! | [`watchdog`] | stops the motors when the main loop stalls |
//! | [`log`] | the CSV flight log and events, on a writer thread |
//! | [`inject`] | faults injected for the exit-path tests |
//! | [`signals`] | SIGINT, SIGTERM, SIGHUP, SIGQUIT and standard input: E-stop and arm command |
//! | [`link`] | MSP v1/v2, the arm MCU protocol, NatNet, a UDP pose format, serial links (`docs/links.md`) |
//! | [`rt`] | absolute-deadline rate timer, latency histogram, SCHED_FIFO/mlockall, latest-value exchange |
//! | [`thrust_fit`] | least-squares identification of the thrust → PWM map (11.1) |
//!
//! It depends on `aerovdc-core` (controllers, missions, actuation) and on the kernels of the
//! robot it flies ([`run::FlightRobot`]); never on the compiler or the simulator (a test runs
//! `cargo tree` to hold that).
//!
//! `docs/flight.md` describes the states, the timeouts and how to run it against `aerovdc hil`.

pub mod actuate;
pub mod arm;
pub mod estimate;
pub mod failsafe;
pub mod fc;
pub mod fc_frame;
pub mod fc_requests;
pub mod guard;
pub mod hardware;
pub mod inject;
pub mod link;
pub mod log;
pub mod maneuver;
pub mod mocap;
pub mod motor_slots;
pub mod motor_test;
pub mod prearm;
pub mod rt;
pub mod run;
pub mod signals;
pub mod thrust_fit;
pub mod watchdog;

pub use run::{run, ArmMode, FlightRobot, FlyOptions, FlySummary, Ports};
