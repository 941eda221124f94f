//! The state estimate of the flight loop (thesis §10.3): position and yaw from the mocap,
//! roll and pitch from the flight controller's attitude, ω_B0 from its gyro, joint angles from
//! the encoders; the base linear velocity and the joint rates by numerical differentiation and
//! low-pass filtering (§10.3.1–10.3.2), with the filters of the simulator's estimator
//! (`sim::filter`, second-order Butterworth, 10 Hz at 120 Hz and 15 Hz at 200 Hz by default).
//! Rotor angles are not measured (zero); rotor speeds are supplied by the caller.

use super::arm::ArmSample;
use super::mocap::MocapSample;
use aerovdc_core::control::{Measured, MAX_ARM};
use aerovdc_core::filter::{Differentiator, FilterKind, LowPass};
use aerovdc_core::SimError;
use aerovdc_model::rotation_zyx;
use nalgebra::Vector3;

/// Cut-offs and the sensors' nominal rates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimateConfig {
    pub base_cutoff_hz: f64,
    pub joint_cutoff_hz: f64,
    pub mocap_rate_hz: f64,
    pub arm_rate_hz: f64,
}

impl Default for EstimateConfig {
    fn default() -> Self {
        EstimateConfig {
            base_cutoff_hz: 10.0,
            joint_cutoff_hz: 15.0,
            mocap_rate_hz: 120.0,
            arm_rate_hz: 200.0,
        }
    }
}

/// The estimator.
#[derive(Clone, Debug)]
pub struct Estimate {
    n_arm: usize,
    base: [Differentiator; 3],
    joints: [Differentiator; MAX_ARM],
    current: Measured,
}

impl Estimate {
    pub fn new(config: EstimateConfig, n_arm: usize) -> Result<Self, SimError> {
        let kind = FilterKind::Butterworth2;
        let base = LowPass::new(kind, config.base_cutoff_hz, config.mocap_rate_hz)?;
        let joint = LowPass::new(kind, config.joint_cutoff_hz, config.arm_rate_hz)?;
        Ok(Estimate {
            n_arm: n_arm.min(MAX_ARM),
            base: [Differentiator::new(base); 3],
            joints: [Differentiator::new(joint); MAX_ARM],
            current: Measured::default(),
        })
    }

    /// A new mocap pose: position, yaw, and one step of the velocity differentiators.
    pub fn mocap(&mut self, s: &MocapSample) {
        self.current.position = s.position;
        self.current.euler[2] = s.euler[2];
        for k in 0..3 {
            self.base[k].update(s.t, s.position[k]);
        }
    }

    /// The flight controller's roll and pitch, and its gyro.
    pub fn imu(&mut self, attitude: [f64; 3], gyro: [f64; 3]) {
        self.current.euler[0] = attitude[0];
        self.current.euler[1] = attitude[1];
        self.current.velocity[3..6].copy_from_slice(&gyro);
    }

    /// New encoder readings.
    pub fn arm(&mut self, s: &ArmSample) {
        for i in 0..self.n_arm {
            self.current.joints[i] = s.joints[i];
            self.current.velocity[6 + i] = self.joints[i].update(s.t, s.joints[i]);
        }
    }

    /// The estimate with `rotor_speeds` (first m entries after the arm's).
    pub fn measured(&mut self, rotor_speeds: &[f64]) -> Measured {
        let p_dot = Vector3::new(
            self.base[0].rate(),
            self.base[1].rate(),
            self.base[2].rate(),
        );
        let e = self.current.euler;
        let v = rotation_zyx(e[0], e[1], e[2]).transpose() * p_dot;
        self.current.velocity[..3].copy_from_slice(v.as_slice());
        let n = self.n_arm;
        for (j, w) in rotor_speeds.iter().enumerate() {
            if let Some(d) = self.current.velocity.get_mut(6 + n + j) {
                *d = *w;
            }
        }
        self.current
    }
}

/// True when every entry is finite.
pub fn is_finite(m: &Measured) -> bool {
    m.position
        .iter()
        .chain(&m.euler)
        .chain(&m.joints)
        .chain(&m.velocity)
        .all(|x| x.is_finite())
}
