//! A "perfect plant" for controller tests: the controller's own model (the generated dynamics
//! of the same robot), integrated by RK4, with the command held over each control period.
//!
//! - Rotors lumped (Ch. 6–7): the rotors are welded to the base (q̇_p = 0) and the base wrench
//!   F_B0 acts at B0: the first 6 + n rows of (3.36) with the rotor rows dropped.
//! - Rotors as bodies (Ch. 8): all N_d coordinates, motor torques τ_p on the rotor joints and
//!   the aerodynamic wrenches (3.28) of the spinning rotors.

use aerovdc::robots::RobotInfo;
use aerovdc_core::control::{Actuation, Command, Measured};
use nalgebra::{DMatrix, DVector};

#[derive(Clone, Debug)]
pub struct Plant {
    pub info: &'static RobotInfo,
    pub position: [f64; 3],
    pub euler: [f64; 3],
    pub q: Vec<f64>,
    pub v: Vec<f64>,
}

fn kernel(info: &RobotInfo, name: &str, inputs: &[&[f64]], out: &mut [f64]) {
    let f = (info.kernel_fn)(name).expect("kernel");
    assert!(f(inputs, &mut [out]), "{name} refused its slices");
}

impl Plant {
    pub fn at_rest(info: &'static RobotInfo) -> Self {
        Plant {
            info,
            position: [0.0; 3],
            euler: [0.0; 3],
            q: vec![0.0; info.n_arm + info.n_rotors],
            v: vec![0.0; info.n_dof],
        }
    }

    pub fn measured(&self) -> Measured {
        let mut m = Measured {
            position: self.position,
            euler: self.euler,
            ..Default::default()
        };
        m.joints[..self.q.len()].copy_from_slice(&self.q);
        m.velocity[..self.v.len()].copy_from_slice(&self.v);
        m
    }

    /// 𝒱̇ for the command (module doc).
    fn accel(&self, euler: &[f64; 3], q: &[f64], v: &[f64], cmd: &Command) -> DVector<f64> {
        let (n, m, nd) = (self.info.n_arm, self.info.n_rotors, self.info.n_dof);
        let mut mass = vec![0.0; nd * nd];
        kernel(self.info, "mass_matrix", &[q], &mut mass);
        let mut bias = vec![0.0; nd];
        kernel(self.info, "bias_forces", &[euler, q, v], &mut bias);
        let mut force = DVector::zeros(nd);
        for j in 0..n {
            force[6 + j] = cmd.joint_torques[j];
        }
        let k = match cmd.actuation {
            Actuation::BaseWrench => {
                for i in 0..6 {
                    force[i] = cmd.base_wrench[i];
                }
                6 + n
            }
            Actuation::RotorTorques => {
                let mut aero = vec![0.0; nd];
                kernel(self.info, "rotor_aero_forces", &[q, v], &mut aero);
                for i in 0..m {
                    force[6 + n + i] = cmd.rotor_torques[i];
                }
                for i in 0..nd {
                    force[i] += aero[i];
                }
                nd
            }
        };
        let mm = DMatrix::from_row_slice(nd, nd, &mass);
        let sub = mm.view((0, 0), (k, k)).into_owned();
        let rhs = DVector::from_fn(k, |i, _| force[i] - bias[i]);
        let a = sub.cholesky().expect("SPD mass matrix").solve(&rhs);
        let mut out = DVector::zeros(nd);
        out.rows_mut(0, k).copy_from(&a);
        out
    }

    /// ξ̇ and 𝒱̇ at a state: (ṗ, Ė, q̇, 𝒱̇).
    fn derivative(&self, s: &Plant, cmd: &Command) -> (Vec<f64>, DVector<f64>) {
        let e = s.euler;
        let r = aerovdc_model::rotation_zyx(e[0], e[1], e[2]);
        let v = nalgebra::Vector3::new(s.v[0], s.v[1], s.v[2]);
        let pd = r * v;
        let w = nalgebra::Vector3::new(s.v[3], s.v[4], s.v[5]);
        let gi = aerovdc_sim::reference::euler::euler_rate_matrix_inverse(&e.into())
            .expect("pitch away from ±90°");
        let ed = gi * w;
        let mut xi = vec![pd.x, pd.y, pd.z, ed.x, ed.y, ed.z];
        xi.extend_from_slice(&s.v[6..]);
        (xi, self.accel(&s.euler, &s.q, &s.v, cmd))
    }

    fn advanced(&self, xi: &[f64], a: &DVector<f64>, h: f64) -> Plant {
        let mut s = self.clone();
        for i in 0..3 {
            s.position[i] += h * xi[i];
            s.euler[i] += h * xi[3 + i];
        }
        for j in 0..s.q.len() {
            s.q[j] += h * xi[6 + j];
        }
        for i in 0..s.v.len() {
            s.v[i] += h * a[i];
        }
        s
    }

    /// One RK4 step of length h with the command held.
    pub fn step(&mut self, cmd: &Command, h: f64) {
        let (x1, a1) = self.derivative(self, cmd);
        let s2 = self.advanced(&x1, &a1, h / 2.0);
        let (x2, a2) = self.derivative(&s2, cmd);
        let s3 = self.advanced(&x2, &a2, h / 2.0);
        let (x3, a3) = self.derivative(&s3, cmd);
        let s4 = self.advanced(&x3, &a3, h);
        let (x4, a4) = self.derivative(&s4, cmd);
        let xi: Vec<f64> = (0..x1.len())
            .map(|i| (x1[i] + 2.0 * x2[i] + 2.0 * x3[i] + x4[i]) / 6.0)
            .collect();
        let a = (&a1 + 2.0 * &a2 + 2.0 * &a3 + &a4) / 6.0;
        *self = self.advanced(&xi, &a, h);
    }
}
