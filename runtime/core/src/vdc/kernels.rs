//! The per-cycle computations a VDC controller needs, behind one slice interface, so the
//! controller is written once and runs on the generated kernels (`aerovdc::robots::NAME`) or on
//! their interpreted reference twins (parity tests).
//!
//! Every kernel takes its inputs and writes its outputs as flat `f64` slices in the order and
//! layout of the generated function of the same name (`aerovdc gen URDF` documents each); a call
//! returns false when a slice count or length does not match.

use crate::control::Dims;
use crate::prelude::*;

/// The kernels a controller step calls (names as in the generated code).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KernelId {
    /// Body poses in their parents, R and r of U (3.9).
    Transforms,
    /// End-effector pose, 𝒥 (7.4) and 𝒥̇.
    EndEffector,
    /// G, G⁻¹, Ġ of (3.16).
    EulerRates,
    /// Required motion of every body, rotors lumped (6.12)–(6.14).
    RequiredMotion,
    /// Required motion with the rotors as bodies (8.2)–(8.3).
    RequiredMotionRotors,
    /// Y·θ̂ and Yᵀ·s of B0..B(n+1) (4.1), (4.3).
    RegressorProducts,
    /// Y·θ̂ and Yᵀ·s of the rotors P1..Pm.
    RegressorProductsRotors,
    /// Backward recursion (6.18)–(6.19).
    RequiredWrench,
    /// Backward recursion (8.4)–(8.5).
    RequiredWrenchRotors,
    /// 𝒜, ℬ of (6.25)–(6.26).
    ConstraintMatrices,
    /// 𝒜, ℬ of (8.10)–(8.11).
    ConstraintMatricesRotors,
}

impl KernelId {
    /// Every kernel, in a fixed order (the index of [`KernelId::index`]).
    pub const ALL: [KernelId; 11] = [
        KernelId::Transforms,
        KernelId::EndEffector,
        KernelId::EulerRates,
        KernelId::RequiredMotion,
        KernelId::RequiredMotionRotors,
        KernelId::RegressorProducts,
        KernelId::RegressorProductsRotors,
        KernelId::RequiredWrench,
        KernelId::RequiredWrenchRotors,
        KernelId::ConstraintMatrices,
        KernelId::ConstraintMatricesRotors,
    ];

    /// Name of the generated function.
    pub fn name(self) -> &'static str {
        match self {
            KernelId::Transforms => "transforms",
            KernelId::EndEffector => "end_effector",
            KernelId::EulerRates => "euler_rates",
            KernelId::RequiredMotion => "required_motion",
            KernelId::RequiredMotionRotors => "required_motion_rotors",
            // The loop forms: measured faster than the unrolled kernels (README, "Loop form").
            KernelId::RegressorProducts => "regressor_products_loop",
            KernelId::RegressorProductsRotors => "regressor_products_rotors_loop",
            KernelId::RequiredWrench => "required_wrench",
            KernelId::RequiredWrenchRotors => "required_wrench_rotors",
            KernelId::ConstraintMatrices => "constraint_matrices",
            KernelId::ConstraintMatricesRotors => "constraint_matrices_rotors",
        }
    }

    /// Position in [`KernelId::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// A provider of the controller's kernels for one robot.
pub trait VdcKernels {
    fn dims(&self) -> Dims;
    /// Run kernel `id`; false on a slice count or length mismatch (outputs then unspecified).
    fn call(&self, id: KernelId, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) -> bool;
}

/// The uniform slice signature of a generated kernel (`aerovdc::robots::KernelFn`).
pub type SliceFn = fn(&[&[f64]], &mut [&mut [f64]]) -> bool;

/// Generated kernels, looked up once by name (no string comparison per call).
#[derive(Clone, Copy, Debug)]
pub struct GeneratedKernels {
    dims: Dims,
    fns: [SliceFn; 11],
}

impl GeneratedKernels {
    /// From a robot's sizes and its `kernel_fn(name)` lookup; `None` names the missing kernel.
    pub fn new(dims: Dims, lookup: impl Fn(&str) -> Option<SliceFn>) -> Result<Self, &'static str> {
        let mut fns: [SliceFn; 11] = [|_, _| false; 11];
        for id in KernelId::ALL {
            fns[id.index()] = lookup(id.name()).ok_or(id.name())?;
        }
        Ok(GeneratedKernels { dims, fns })
    }
}

impl VdcKernels for GeneratedKernels {
    fn dims(&self) -> Dims {
        self.dims
    }
    #[inline]
    fn call(&self, id: KernelId, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) -> bool {
        (self.fns[id.index()])(inputs, outputs)
    }
}

impl<K: VdcKernels + ?Sized> VdcKernels for Box<K> {
    fn dims(&self) -> Dims {
        (**self).dims()
    }
    #[inline]
    fn call(&self, id: KernelId, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) -> bool {
        (**self).call(id, inputs, outputs)
    }
}
