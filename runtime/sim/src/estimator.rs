//! The state estimate the controller sees, built as the thesis' testbed did (§10.3):
//!
//! - base position ᴵP_B0 from the mocap; roll and pitch from the IMU, yaw from the mocap
//!   (§10.2.1: the magnetometer is useless indoors);
//! - base linear velocity: the mocap positions numerically differentiated and low-pass filtered
//!   (§10.3.1), then expressed in B0, `v_B0 = R_I_B0ᵀ·ᴵṖ_B0`;
//! - ω_B0 from the gyro (optionally low-pass filtered);
//! - arm joint positions from the encoders, their rates differentiated and filtered (§10.3.2);
//! - rotor angles and speeds from the ESC telemetry, taken exactly.
//!
//! Each derivative is updated once per new sample of its sensor (tracked by sequence number), with
//! the filter discretised at that sensor's nominal rate ([`aerovdc_core::filter`]). Before a sensor
//! has delivered anything the estimate holds the initial measurement. [`perfect_measurement`]
//! bypasses all of it (the true state), for noise-free, latency-free acceptance tests.
//!
//! Default cut-offs (chosen; the thesis gives none): 10 Hz for the base velocity (mocap at
//! 120 Hz), 15 Hz for the joint rates (encoders at 200 Hz), gyro unfiltered, second-order
//! Butterworth.

use crate::plant::PlantState;
use crate::sensors::{SensorConfig, SensorSuite};
use aerovdc_core::control::{Measured, MAX_ARM, MAX_DOF, MAX_ROTORS};
use aerovdc_core::error::SimError;
use aerovdc_core::filter::{Differentiator, FilterKind, LowPass};
use aerovdc_model::rotation_zyx;
use nalgebra::Vector3;

/// Filters of the estimator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorConfig {
    pub filter: FilterKind,
    /// Cut-off of the base velocity filter (Hz).
    pub base_cutoff_hz: f64,
    /// Cut-off of the joint-rate filter (Hz).
    pub joint_cutoff_hz: f64,
    /// Cut-off of the gyro filter (Hz); `None`: the raw gyro.
    pub gyro_cutoff_hz: Option<f64>,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        EstimatorConfig {
            filter: FilterKind::Butterworth2,
            base_cutoff_hz: 10.0,
            joint_cutoff_hz: 15.0,
            gyro_cutoff_hz: None,
        }
    }
}

/// The true state as a [`Measured`] (the "perfect" estimator).
pub fn perfect_measurement<const NJ: usize, const ND: usize>(s: &PlantState<NJ, ND>) -> Measured {
    let mut m = Measured {
        position: s.position,
        euler: s.euler,
        ..Measured::default()
    };
    for (d, x) in m.joints.iter_mut().zip(&s.joints) {
        *d = *x;
    }
    for (d, x) in m.velocity.iter_mut().zip(&s.velocity) {
        *d = *x;
    }
    m
}

/// Velocity estimation from the sensor suite.
#[derive(Clone, Debug)]
pub struct Estimator {
    n_arm: usize,
    n_rotors: usize,
    base: [Differentiator; 3],
    joints: [Differentiator; MAX_ARM],
    gyro: Option<[LowPass; 3]>,
    seen: [Option<u64>; 3],
    current: Measured,
}

impl Estimator {
    /// An estimator for n arm joints and m rotors reading sensors configured as `sensors`,
    /// starting from `initial` (e.g. [`perfect_measurement`] of the initial state).
    pub fn new(
        config: EstimatorConfig,
        sensors: &SensorConfig,
        n_arm: usize,
        n_rotors: usize,
        initial: &Measured,
    ) -> Result<Self, SimError> {
        if n_arm > MAX_ARM || n_rotors > MAX_ROTORS || 6 + n_arm + n_rotors > MAX_DOF {
            return Err(SimError::BadConfig(format!(
                "{n_arm} arm joints, {n_rotors} rotors exceed the Measured capacities"
            )));
        }
        let base_lp = LowPass::new(config.filter, config.base_cutoff_hz, sensors.mocap.rate_hz)?;
        let joint_lp = LowPass::new(
            config.filter,
            config.joint_cutoff_hz,
            sensors.encoders.rate_hz,
        )?;
        let gyro = match config.gyro_cutoff_hz {
            Some(fc) => {
                let mut lp = LowPass::new(config.filter, fc, sensors.imu.rate_hz)?;
                let mut out = [lp; 3];
                for (k, f) in out.iter_mut().enumerate() {
                    lp.reset(initial.velocity[3 + k]);
                    *f = lp;
                }
                Some(out)
            }
            None => None,
        };
        let r = rotation_zyx(initial.euler[0], initial.euler[1], initial.euler[2]);
        let p_dot = r * Vector3::new(
            initial.velocity[0],
            initial.velocity[1],
            initial.velocity[2],
        );
        let mut base = [Differentiator::new(base_lp); 3];
        for (k, d) in base.iter_mut().enumerate() {
            let mut lp = base_lp;
            lp.reset(p_dot[k]);
            *d = Differentiator::new(lp);
        }
        let mut joints = [Differentiator::new(joint_lp); MAX_ARM];
        for (i, d) in joints.iter_mut().enumerate().take(n_arm) {
            let mut lp = joint_lp;
            lp.reset(initial.velocity[6 + i]);
            *d = Differentiator::new(lp);
        }
        Ok(Estimator {
            n_arm,
            n_rotors,
            base,
            joints,
            gyro,
            seen: [None; 3],
            current: *initial,
        })
    }

    /// The estimate after reading the sensors' newest delivered samples and the ESC telemetry
    /// (`rotor_angles`, `rotor_speeds`: first m entries, exact).
    pub fn update(
        &mut self,
        sensors: &SensorSuite,
        rotor_angles: &[f64],
        rotor_speeds: &[f64],
    ) -> Result<Measured, SimError> {
        let (n, m) = (self.n_arm, self.n_rotors);
        if rotor_angles.len() < m || rotor_speeds.len() < m {
            return Err(SimError::DimensionMismatch {
                what: "rotor telemetry entries",
                expected: m,
                got: rotor_angles.len().min(rotor_speeds.len()),
            });
        }
        let mut est = self.current;
        if let Some(s) = sensors.imu.latest() {
            if self.seen[1] != Some(s.seq) {
                self.seen[1] = Some(s.seq);
                est.euler[0] = s.value.euler[0];
                est.euler[1] = s.value.euler[1];
                for k in 0..3 {
                    est.velocity[3 + k] = match &mut self.gyro {
                        Some(f) => f[k].update(s.value.gyro[k]),
                        None => s.value.gyro[k],
                    };
                }
            }
        }
        if let Some(s) = sensors.mocap.latest() {
            if self.seen[0] != Some(s.seq) {
                self.seen[0] = Some(s.seq);
                est.position = s.value.position;
                est.euler[2] = s.value.euler[2];
                for k in 0..3 {
                    self.base[k].update(s.time, s.value.position[k]);
                }
            }
        }
        if let Some(s) = sensors.encoders.latest() {
            if self.seen[2] != Some(s.seq) {
                self.seen[2] = Some(s.seq);
                for i in 0..n {
                    est.joints[i] = s.value.joints[i];
                    est.velocity[6 + i] = self.joints[i].update(s.time, s.value.joints[i]);
                }
            }
        }
        let p_dot = Vector3::new(
            self.base[0].rate(),
            self.base[1].rate(),
            self.base[2].rate(),
        );
        let r = rotation_zyx(est.euler[0], est.euler[1], est.euler[2]);
        let v = r.transpose() * p_dot;
        est.velocity[..3].copy_from_slice(v.as_slice());
        for j in 0..m {
            est.joints[n + j] = rotor_angles[j];
            est.velocity[6 + n + j] = rotor_speeds[j];
        }
        let finite = est
            .position
            .iter()
            .chain(&est.euler)
            .chain(&est.joints)
            .chain(&est.velocity)
            .all(|x| x.is_finite());
        if !finite {
            return Err(SimError::NonFinite("state estimate"));
        }
        self.current = est;
        Ok(est)
    }

    /// The last estimate.
    pub fn current(&self) -> &Measured {
        &self.current
    }
}
