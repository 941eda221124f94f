//! System state in the thesis' generalized coordinates and velocities.
//!
//! - configuration ξ (3.1): base position ᴵP_B0, Euler angles E = [Φx, Θy, Ψz] and joint
//!   positions [q_m; q_p];
//! - generalized velocity 𝒱 = [V_B0; q̇_m; q̇_p] (3.10), V_B0 = [v; ω] in B0;
//! - its time derivative 𝒱̇ = [V̇_B0; q̈_m; q̈_p] (3.17), component by component.
//!
//! Joint vectors list the arm joints B1..Bn first, then the rotors P1..Pm, the order of
//! [`aerovdc_model::Model::joint_names`].

use aerovdc_model::{rotation_zyx, Model};
use nalgebra::{DVector, Matrix3, Vector3, Vector6};

/// Configuration and generalized velocity of the whole system.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// ᴵP_B0: position of B0's origin in I (m).
    pub base_position: Vector3<f64>,
    /// E = [roll, pitch, yaw], `R_I_B0 = Rz(yaw)·Ry(pitch)·Rx(roll)` (rad).
    pub base_euler: Vector3<f64>,
    /// [q_m; q_p]: n arm joint positions then m rotor angles.
    pub joint_positions: DVector<f64>,
    /// 𝒱 of (3.10): `[V_B0; q̇_m; q̇_p]`, length N_d.
    pub velocity: DVector<f64>,
}

impl State {
    /// The system at rest at the origin, level, with every joint at zero.
    pub fn rest(model: &Model) -> Self {
        State {
            base_position: Vector3::zeros(),
            base_euler: Vector3::zeros(),
            joint_positions: DVector::zeros(model.n_arm() + model.n_rotors()),
            velocity: DVector::zeros(model.n_dof()),
        }
    }

    /// R_I_B0: orientation of B0 in the inertial frame.
    pub fn base_rotation(&self) -> Matrix3<f64> {
        rotation_zyx(self.base_euler.x, self.base_euler.y, self.base_euler.z)
    }

    /// V_B0 = [v; ω] in B0.
    pub fn base_twist(&self) -> Vector6<f64> {
        self.velocity.fixed_rows::<6>(0).into_owned()
    }

    /// q̇ of joint `j` (arm joints first, then rotors).
    pub fn joint_velocity(&self, j: usize) -> f64 {
        self.velocity[6 + j]
    }
}
