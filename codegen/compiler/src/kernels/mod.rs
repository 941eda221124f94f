//! `codegen::kernels`: one builder per quantity family, each citing its thesis equations. Each
//! builds symbolic outputs in the DAG of [`crate::sym`]; [`crate::emit`] turns them into Rust.

pub mod chain;
pub mod constraints;
pub mod crba;
pub mod dynamics;
pub mod forward_dynamics;
pub mod inverse_dynamics;
pub mod kinematics;
pub mod regressor;
pub mod rotor_split;
pub mod spatial;
pub mod vdc;

use crate::kernel::Kernel;
use crate::model::Model;

/// Every kernel of a robot, built in one fresh DAG that stays the thread's current graph (the
/// emitter reads it) and that each kernel also keeps as its snapshot.
pub fn build_kernels(model: &Model) -> Vec<Kernel> {
    let builders: Vec<fn(&Model) -> Kernel> = vec![
        inverse_dynamics::kernel,
        crba::mass_matrix,
        forward_dynamics::kernel,
        forward_dynamics::held_kernel,
        dynamics::bias_forces,
        dynamics::rotor_aero_forces,
        kinematics::transforms,
        kinematics::twists,
        kinematics::twists_lumped,
        kinematics::end_effector,
        kinematics::euler_rates,
        kinematics::allocation,
        vdc::motion_kernel,
        vdc::rotor_motion_kernel,
        regressor::kernel,
        regressor::rotor_kernel,
        regressor::loop_form,
        regressor::rotor_loop_form,
        vdc::kernel,
        vdc::rotor_kernel,
        constraints::kernel,
        constraints::full_kernel,
        constraints::rotor_kernel,
    ];
    crate::sym::reset();
    let mut kernels: Vec<Kernel> = builders.into_iter().map(|b| b(model)).collect();
    let graph = crate::sym::snapshot();
    for k in &mut kernels {
        k.graph = Some(graph.clone());
    }
    kernels
}

#[cfg(test)]
mod structure_tests;
