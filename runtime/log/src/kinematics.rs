//! What the writers derive from a [`Row`] with the robot's model and generated kernels, off the
//! control loop: the end-effector positions, the commanded thrusts, and the pose of every body
//! for the 3D view.
//!
//! - Poses: the `transforms` kernel gives each body's pose in its parent, U (3.9), at the
//!   measured joint positions (rotor angles 0: they are not measured); the base's pose in I is
//!   ᴵP_B0 and R(E) (3.15). Parents: B1 ← B0, B(i+1) ← Bi, B(n+1) ← Bn (B0 when n = 0),
//!   Pi ← B0. Links welded into a body by fixed joints hang off it at their fixed pose.
//! - ᴵP_B(n+1) = ᴵP_B0 + R_B0·(chain of U to B(n+1)), of the measured and of the desired base
//!   and joints (`sim`'s former `ee_*` columns used the `end_effector` kernel: the same point).
//! - Thrusts: the base-wrench forms' F_B0 through the allocator both `sim` and `fly` drive the
//!   ESCs with (limits from the rotors' `max_speed`); the rotor-torque forms' k_T·(q̇_p^(r))².

use crate::schema::Row;
use aerovdc_core::actuation::{Allocator, AllocatorConfig, ThrustLimits};
use aerovdc_core::control::{Actuation, MAX_ARM, MAX_ROTORS};
use aerovdc_core::vdc::{KernelId, VdcKernels};
use aerovdc_model::BodyRef;
use aerovdc_model::{rotation_zyx, Model};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// A rigid transform: rotation and translation of a child frame in its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub rotation: Matrix3<f64>,
    pub translation: Vector3<f64>,
}

impl Pose {
    fn compose(&self, child: &Pose) -> Pose {
        Pose {
            rotation: self.rotation * child.rotation,
            translation: self.translation + self.rotation * child.translation,
        }
    }

    /// The rotation as a unit quaternion [x, y, z, w].
    pub fn quaternion(&self) -> [f64; 4] {
        let q =
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.rotation));
        [q.i, q.j, q.k, q.w]
    }
}

/// One edge of the frame tree: `child` in `parent`.
#[derive(Clone, Debug, PartialEq)]
pub struct Transform {
    pub parent: String,
    pub child: String,
    pub pose: Pose,
}

/// The inertial frame's name in the logs.
pub const WORLD: &str = "world";

/// The model's frame tree and kernels, for the writers.
pub struct Kinematics<K> {
    kernels: K,
    n: usize,
    m: usize,
    /// Link names: B0, B1..Bn, B(n+1), P1..Pm.
    links: Vec<String>,
    /// Parent body index of bodies 1.. (B1..Bn, B(n+1), P1..Pm).
    parents: Vec<usize>,
    /// Welded links: (body index, link, pose in the body).
    welded: Vec<(usize, String, Pose)>,
    allocator: Option<Allocator>,
    k_thrust: Vec<f64>,
    actuation: Actuation,
}

fn pose_of(p: &aerovdc_model::Pose) -> Pose {
    Pose {
        rotation: p.rotation,
        translation: p.translation,
    }
}

impl<K: VdcKernels> Kinematics<K> {
    /// For `model` on its `kernels`, a controller of the given actuation.
    pub fn new(model: &Model, kernels: K, actuation: Actuation) -> Result<Self, String> {
        let (n, m) = (model.n_arm(), model.n_rotors());
        if n > MAX_ARM || m > MAX_ROTORS {
            return Err(format!("{n} joints, {m} rotors: above the log's capacity"));
        }
        let d = kernels.dims();
        if (d.n_arm, d.n_rotors) != (n, m) {
            return Err("kernels for another robot".into());
        }
        let mut links = vec![model.base.link.clone()];
        links.extend(model.arm.iter().map(|a| a.body.link.clone()));
        links.push(model.end_effector.link.clone());
        links.extend(model.rotors.iter().map(|r| r.body.link.clone()));
        let mut parents: Vec<usize> = (0..n).collect();
        parents.push(n);
        parents.extend(std::iter::repeat_n(0, m));
        let index = |b: BodyRef| match b {
            BodyRef::Base => 0,
            BodyRef::Arm(i) => i + 1,
            BodyRef::Rotor(i) => n + 2 + i,
        };
        let welded = model
            .frames
            .iter()
            .filter(|f| !links.contains(&f.name))
            .map(|f| (index(f.body), f.name.clone(), pose_of(&f.pose)))
            .collect();
        let allocator = match actuation {
            Actuation::BaseWrench => ThrustLimits::from_model(model)
                .and_then(|l| Allocator::new(model, &AllocatorConfig::new(l)).ok()),
            Actuation::RotorTorques => None,
        };
        Ok(Kinematics {
            kernels,
            n,
            m,
            links,
            parents,
            welded,
            allocator,
            k_thrust: model.rotors.iter().map(|r| r.k_thrust).collect(),
            actuation,
        })
    }

    /// The poses of B1..Bn, B(n+1), P1..Pm in their parents at arm joints `q` (rotors at 0).
    fn local_poses(&self, q: &[f64]) -> Option<Vec<Pose>> {
        let mut joints = vec![0.0; self.n + self.m];
        joints[..self.n].copy_from_slice(&q[..self.n]);
        let mut out = vec![0.0; 12 * (self.n + 1 + self.m)];
        if !self
            .kernels
            .call(KernelId::Transforms, &[&joints], &mut [&mut out])
        {
            return None;
        }
        Some(
            out.chunks_exact(12)
                .map(|c| Pose {
                    rotation: Matrix3::from_row_slice(&c[..9]),
                    translation: Vector3::new(c[9], c[10], c[11]),
                })
                .collect(),
        )
    }

    fn base_pose(base: &[f64; 6]) -> Pose {
        Pose {
            rotation: rotation_zyx(base[3], base[4], base[5]),
            translation: Vector3::new(base[0], base[1], base[2]),
        }
    }

    /// ᴵP_B(n+1) of a base pose and arm joints.
    fn ee(&self, base: &[f64; 6], q: &[f64]) -> [f64; 3] {
        let Some(local) = self.local_poses(q) else {
            return [f64::NAN; 3];
        };
        let mut p = Self::base_pose(base);
        for u in &local[..=self.n] {
            p = p.compose(u);
        }
        [p.translation.x, p.translation.y, p.translation.z]
    }

    /// Fills the derived columns of `row`: `ee`, `ee_d`, `thrusts`.
    pub fn complete(&self, row: &mut Row) {
        row.ee = self.ee(&row.base, &row.joints);
        row.ee_d = self.ee(&row.base_d, &row.joints_d);
        row.thrusts = [f64::NAN; MAX_ROTORS];
        match (self.actuation, &self.allocator) {
            (Actuation::BaseWrench, Some(a)) => {
                if let Ok(al) = a.allocate(&row.wrench) {
                    row.thrusts[..self.m].copy_from_slice(al.thrusts());
                }
            }
            (Actuation::BaseWrench, None) => {}
            (Actuation::RotorTorques, _) => {
                for i in 0..self.m {
                    let w = row.rotor_speeds_r[i];
                    row.thrusts[i] = self.k_thrust[i] * w * w;
                }
            }
        }
    }

    /// Every link's frame at the measured state of `row`: world → B0, each body in its
    /// parent, each welded link in its body.
    pub fn transforms(&self, row: &Row) -> Vec<Transform> {
        let mut out = vec![Transform {
            parent: WORLD.into(),
            child: self.links[0].clone(),
            pose: Self::base_pose(&row.base),
        }];
        if let Some(local) = self.local_poses(&row.joints) {
            for (k, u) in local.iter().enumerate() {
                out.push(Transform {
                    parent: self.links[self.parents[k]].clone(),
                    child: self.links[k + 1].clone(),
                    pose: *u,
                });
            }
        }
        for (b, link, pose) in &self.welded {
            out.push(Transform {
                parent: self.links[*b].clone(),
                child: link.clone(),
                pose: *pose,
            });
        }
        out
    }
}
