//! The plant simulator of thesis §11.1: the full multibody plant with rotors as spinning bodies,
//! dc motors behind ESCs on a sagging battery, the sensors of Ch. 10 with their rates, noise and
//! latency, the velocity estimator of §10.3, smooth reference trajectories, the built-in
//! missions of §11.1–11.2 and the decoupled PID baseline of §11.1.2.
//!
//! One concept per file:
//! - [`plant`]: state, inputs and the equations of motion (3.36) with rotor aerodynamics (3.28),
//!   base drag and a held object, integrated by RK4;
//! - [`simulator`]: fixed-step substepping behind a zero-order hold, the grasp event;
//! - [`closed_loop`]: sensors → estimator → controller → actuation → plant at the control rate;
//! - [`motor`]: the dc motor (A.8)–(A.9) and its ESC, the PWM map and its inverse (A.10)–(A.13);
//! - [`battery`]: a 6S LiPo with open-circuit voltage vs charge and internal resistance;
//! - [`noise`]: seeded Gaussian noise (Box–Muller);
//! - [`delay`]: the fixed-capacity latency line of every sensor;
//! - [`sensors`]: OptiTrack mocap 120 Hz, IMU 340 Hz, 5000-count encoders 200 Hz (§10.2–10.3);
//! - [`filter`]: first-order and second-order Butterworth low-pass filters, differentiation;
//! - [`estimator`]: the thesis' velocity estimation (§10.3.1–10.3.2) into a [`crate::control::Measured`];
//! - [`trajectory`]: quintic rest-to-rest segments and piecewise schedules;
//! - [`ee_reference`]: the end-effector desired pose from the desired base and joint motion;
//! - [`lateral`]: the outer-loop lateral position PD of §11.2 (roll/pitch references);
//! - [`missions`]: `thesis-11.1`, `thesis-11.2-I`, `thesis-11.2-IV`;
//! - [`pid`]: the per-DOF PID baseline of §11.1.2;
//! - [`error`]: every failure is a [`SimError`], never a panic.

pub mod battery;
pub mod closed_loop;
pub mod delay;
pub mod ee_reference;
pub mod error;
pub mod estimator;
pub mod filter;
pub mod lateral;
pub mod missions;
pub mod motor;
pub mod noise;
pub mod pid;
pub mod plant;
pub mod sensors;
pub mod simulator;
pub mod trajectory;

pub use battery::{Battery, BatteryParams, Bus};
pub use closed_loop::{ClosedLoop, Feedback, LoopRecord};
pub use delay::{DelayLine, Sample};
pub use ee_reference::end_effector_reference;
pub use error::SimError;
pub use estimator::{perfect_measurement, Estimator, EstimatorConfig};
pub use filter::{Differentiator, FilterKind, LowPass};
pub use lateral::{apply_lateral_pd, lateral_pd, LateralPdGains};
pub use missions::{EeKinematics, Mission, MissionKind};
pub use motor::{Esc, MotorParams};
pub use noise::Gaussian;
pub use pid::{PidController, PidGains, PidLoopGains};
pub use plant::{
    BaseDrag, Electrical, Energy, HeldObject, Plant, PlantConfig, PlantInput, PlantState,
    RotorDrive,
};
pub use sensors::{
    EncoderReading, Encoders, Imu, ImuReading, Mocap, MocapReading, SensorConfig, SensorSpec,
    SensorSuite,
};
pub use simulator::Simulator;
pub use trajectory::{Point, Quintic, Schedule};
