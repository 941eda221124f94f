//! The simulation side of aerovdc: the interpreted reference dynamics, the plant simulator of
//! thesis §11.1, the sensors and velocity estimator of Ch. 10, and the reference twins of the
//! generated kernels. The controllers it flies are `aerovdc-core`'s.
//!
//! One concept per file:
//! - [`mod@reference`]: the thesis' kinematics and dynamics of chapter 3, interpreted (nalgebra,
//!   sizes at run time): the oracle the generated kernels are measured against;
//! - [`robot`]: the `Robot` trait (const sizes) of generated robots and of the reference;
//! - [`state`]: the configuration and generalized velocity (3.1), (3.10);
//! - [`twins`]: the reference twin of every generated kernel behind the same flat interface;
//! - [`plant`]: state, inputs and the equations of motion (3.36) with rotor aerodynamics (3.28),
//!   base drag and a held object, integrated by RK4;
//! - [`plant_x4`]: 4 plants stepped in lockstep, each RK4 stage's kernels batched (one state per
//!   SIMD lane), every lane to the bit what the plant's own step gives;
//! - [`ground`]: the ground plane, the landing gear's contact points and their penalty contact
//!   with Coulomb friction (off by default);
//! - [`simulator`]: fixed-step substepping behind a zero-order hold, the grasp event;
//! - [`closed_loop`]: sensors → estimator → controller → actuation → plant at the control rate;
//! - [`rotor_drive`]: the actuation stage, command → plant input ([`esc_drive`]);
//! - [`battery`]: a 6S LiPo with open-circuit voltage vs charge and internal resistance;
//! - [`noise`]: seeded Gaussian noise (Box–Muller);
//! - [`delay`]: the fixed-capacity latency line of every sensor;
//! - [`sensors`]: OptiTrack mocap 120 Hz, IMU 340 Hz, 5000-count encoders 200 Hz (§10.2–10.3);
//! - [`estimator`]: the thesis' velocity estimation (§10.3.1–10.3.2) into a
//!   [`aerovdc_core::control::Measured`];
//! - [`touchdown`]: the land detector and disarm of a simulated landing, and its events;
//! - [`trim`]: the rotor speeds of a level hover at rest in a given arm pose;
//! - [`ee_reference`]: the end-effector desired pose from the desired base and joint motion,
//!   and the missions' [`aerovdc_core::missions::EeKinematics`] built on it.

pub mod battery;
pub mod closed_loop;
pub mod delay;
pub mod ee_reference;
pub mod estimator;
pub mod ground;
pub mod noise;
pub mod plant;
pub mod plant_x4;
pub mod reference;
pub mod robot;
pub mod rotor_drive;
pub mod sensors;
pub mod simulator;
pub mod state;
pub mod touchdown;
pub mod trim;
pub mod twins;

pub use battery::{Battery, BatteryParams, Bus};
pub use closed_loop::{ClosedLoop, Feedback, LoopRecord};
pub use delay::{DelayLine, Sample};
pub use ee_reference::{end_effector_reference, mission, reference_ee_kinematics};
pub use estimator::{perfect_measurement, Estimator, EstimatorConfig};
pub use ground::{Contact, GearSource, Ground};
pub use noise::Gaussian;
pub use plant::{
    BaseDrag, Electrical, Energy, HeldObject, Plant, PlantConfig, PlantInput, PlantState,
    RotorDrive,
};
pub use robot::{dense_solve_mass, dense_solve_mass_held, ReferenceRobot, Robot};
pub use rotor_drive::{esc_drive, EscMode};
pub use sensors::{
    EncoderReading, Encoders, Imu, ImuReading, Mocap, MocapReading, SensorConfig, SensorSpec,
    SensorSuite,
};
pub use simulator::Simulator;
pub use state::State;
pub use touchdown::{collective_thrust, TouchdownEvents, TouchdownMonitor};

/// The nalgebra of [`Robot`]'s signatures, for [`impl_robot!`].
#[doc(hidden)]
pub use nalgebra;
