//! Interpreted reference: the thesis' kinematics and dynamics (chapter 3) written plainly with
//! nalgebra, sizes at run time. It is the oracle the generated kernels are measured against.
//!
//! One concept per file:
//! - [`mod@bodies`]: the body list in the order of (3.12) — B0, B1..Bn, B(n+1), P1..Pm;
//! - [`kinematics`]: U (3.9), twists (3.11), 𝒥_e (3.14), 𝒥̇_e and twist rates (3.18), poses;
//! - `aerovdc_core::euler`: G(E) (3.16), its inverse and derivative (re-exported here);
//! - [`rigid_body`]: M_α, C_α(ω), G_α (3.21) and the hand-typed regressor Y (3.22);
//! - [`mod@inverse_dynamics`]: the backward recursion (3.23)–(3.32);
//! - [`mod@forward_dynamics`]: 𝓜 (3.37) and the Cholesky solve of (3.36);
//! - [`vdc_terms`]: VDC's required motion, Y·θ̂ and Yᵀ·s, required-force recursion (6.18),
//!   (8.4) and constraint matrices (6.26), (8.11).

pub mod bodies;
pub mod error;
pub mod forward_dynamics;
pub mod inverse_dynamics;
pub mod kinematics;
pub mod rigid_body;
pub mod vdc_terms;

pub use aerovdc_core::euler;
pub use aerovdc_core::euler::{
    euler_rate_matrix, euler_rate_matrix_dot, euler_rate_matrix_inverse,
};
pub use bodies::{bodies, object_index, rotor_index, Attachment, BodyKind, BodySpec};
pub use error::ReferenceError;
pub use forward_dynamics::{
    bias_forces, forward_dynamics, generalized_mass_matrix, stacked_mass_matrix,
};
pub use inverse_dynamics::{interaction_wrenches, inverse_dynamics, rotor_aero_wrench};
pub use kinematics::{
    base_pose, crm, end_effector_pose, generalized_jacobian, generalized_jacobian_dot,
    gravity_in_bodies, orientations_in_inertial, poses_in_base, poses_in_inertial, poses_in_parent,
    stack, twist_rates, twists, u_matrices,
};
pub use rigid_body::{
    coriolis_matrix, gravity_wrench, mass_matrix, net_wrench, regressor, theta, Regressor,
};
pub use vdc_terms::{
    base_transformation, body_twists, constraint_matrices, jacobians, mass_matrix_of_theta,
    regressor_product, regressor_transpose_product, required_twist_rates,
    required_wrench_recursion, Chain,
};
