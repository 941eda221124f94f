//! The kernels generated at build time: one module per `robots/NAME.urdf`, e.g.
//! `aerovdc::robots::thesis_sim_octo_arm2::inverse_dynamics`, [`ALL`] (every robot's module
//! name), [`ROBOTS`] (their sizes and kernels) and [`run_kernel`] (any kernel by name).
//!
//! `build.rs` runs the compiler (`aerovdc_codegen::kernels::build_kernels` and
//! `aerovdc_codegen::emit::emit_robot`) over `robots/*.urdf` and writes
//! `$OUT_DIR/aerovdc/NAME.rs` plus the index `$OUT_DIR/aerovdc/all.rs` included here.
//! `aerovdc gen robots/NAME.urdf` prints the same source.

// Each generated module's `Robot` implements the runtime's `aerovdc_sim::Robot` trait.
use aerovdc_sim::impl_robot;

include!(concat!(env!("OUT_DIR"), "/aerovdc/all.rs"));
include!(concat!(env!("OUT_DIR"), "/aerovdc/configs.rs"));

/// A kernel behind the uniform slice interface: inputs and outputs in argument order; false
/// when a slice count or length does not match.
pub type KernelFn = fn(&[&[f64]], &mut [&mut [f64]]) -> bool;

/// A batched kernel (`NAME_x4`, 4 states per call) behind the uniform slice interface: inputs
/// and outputs in argument order, `[f64; 4]` (one lane per state) per element; false when a
/// slice count or length does not match.
pub type BatchFn = fn(&[&[[f64; 4]]], &mut [&mut [[f64; 4]]]) -> bool;

/// One generated robot, for code that picks a robot by name at run time.
#[derive(Clone, Copy, Debug)]
pub struct RobotInfo {
    /// The URDF `<robot name>`.
    pub name: &'static str,
    /// The module name, `robots/<module>.urdf`.
    pub module: &'static str,
    pub source: &'static str,
    pub n_arm: usize,
    pub n_rotors: usize,
    pub n_dof: usize,
    /// Arm joints then rotor joints, the order of every joint-indexed array.
    pub joint_names: &'static [&'static str],
    /// Kernel names with their op counts.
    pub kernels: &'static [(&'static str, usize)],
    /// Kernel names with their input and output array lengths.
    pub signatures: &'static [(&'static str, &'static [usize], &'static [usize])],
    pub kernel_fn: fn(&str) -> Option<KernelFn>,
    /// The kernels that also have a batched form `NAME_x4` (4 states per call, one per SIMD
    /// lane; the plant's kernels), by the scalar kernel's name.
    pub batched: &'static [&'static str],
    /// The batched form of a kernel of [`RobotInfo::batched`], by the scalar kernel's name.
    pub batch_fn: fn(&str) -> Option<BatchFn>,
    /// The URDF text the robot was compiled from.
    pub urdf: &'static str,
}

impl RobotInfo {
    /// The robot's model, from the URDF text it was compiled from (for the interpreted twin).
    pub fn model(&self) -> Result<aerovdc_model::Model, aerovdc_model::UrdfError> {
        aerovdc_model::parse_model(self.urdf, self.source)
    }
}

/// The generated robot whose module is `module` (the URDF file stem).
pub fn robot(module: &str) -> Option<&'static RobotInfo> {
    ROBOTS.iter().find(|r| r.module == module)
}

/// The model of generated robot `module`, from the URDF text it was compiled from.
pub fn model(module: &str) -> Result<aerovdc_model::Model, String> {
    robot(module)
        .ok_or_else(|| format!("no generated robot `{module}`"))?
        .model()
        .map_err(|e| e.to_string())
}

/// Runs kernel `kernel` of robot `robot` on slices. False for an unknown robot or kernel, or
/// mismatched slices.
pub fn run_kernel(
    robot_module: &str,
    kernel: &str,
    inputs: &[&[f64]],
    outputs: &mut [&mut [f64]],
) -> bool {
    robot(robot_module)
        .and_then(|r| (r.kernel_fn)(kernel))
        .is_some_and(|f| f(inputs, outputs))
}

/// The scalar functions the generated kernels call (`use super::math;` in each robot module).
pub use aerovdc_math as math;
