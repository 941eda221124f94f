//! Control allocation: the required base wrench F_B0 = [0, 0, F_z, M_x, M_y, M_z] of (6.19),
//! at B0 in B0, to the thrusts of the m rotors.
//!
//! The rotors can only act on the four actuated axes (F_z, M_x, M_y, M_z) of the base; the
//! other two (f_x, f_y) are the under-actuation of §5. So only rows 2..5 of the allocation
//! matrix A of [`Model::allocation_matrix`] (column i: the wrench at B0 per newton of thrust of
//! rotor i, (3.28) through U (3.9)) are inverted. Requested f_x, f_y are ignored; the achieved
//! wrench reports whatever the thrusts really produce on all six axes.
//!
//! # Coupled rotors
//!
//! §11.2: "a pair of propellers are coupled together treating the UAV as a standard
//! quad-copter". An optional map `groups[i] = g` puts rotor i in group g; every rotor of a group
//! gets the same thrust, so the unknowns are the g group thrusts and the matrix inverted is
//! `B = A₄·G` (4 × g), with `G[i][groups[i]] = 1`. Without a map each rotor is its own group.
//!
//! # Allocation
//!
//! The weighted minimum-norm solution `u = W⁻¹·Bᵀ·(B·W⁻¹·Bᵀ)⁻¹·v = P·v` (minimising Σ w_g·u_g²
//! subject to B·u = v) is precomputed at construction; B must have rank 4. The columns of P are
//! the thrust patterns of unit collective thrust (p, "lift"), unit roll and pitch moments and
//! unit yaw moment, so `u = F_z·p + d + w` with `d = M_x·P₁ + M_y·P₂` and `w = M_z·P₃`.
//!
//! # Desaturation (the order, exactly)
//!
//! When `u` leaves `[t_min, t_max]` the axes are given up in the manner of PX4's sequential
//! desaturation (`ControlAllocationSequentialDesaturation`, airmode off): roll/pitch first in
//! priority, then collective thrust, then yaw. The result is `u = c·p + s·d + y·w` with:
//!
//! 1. **Roll/pitch scale s ∈ [0, 1]**: the largest s for which *some* collective c puts
//!    `c·p + s·d` inside the limits (computed exactly from the pairwise conditions
//!    `s·(e_j − e_i) ≤ t_max/p_j − t_min/p_i`, `e = d/p`). s < 1 only when no collective can
//!    fit the requested roll/pitch moments; the ratio M_x : M_y (the tilt direction) is kept.
//! 2. **Collective c**: the requested F_z clamped to the interval of collectives that fit
//!    `c·p + s·d` (thrust is shifted up or down only as far as needed). Because `B·P = I`, the
//!    achieved F_z is exactly c and the achieved roll/pitch moments exactly s·(M_x, M_y).
//! 3. **Yaw scale y ∈ [0, 1]**: the largest y for which `c·p + s·d + y·w` stays inside the
//!    limits, with c and s fixed.
//!
//! So, reading the other way, when the request does not fit, yaw is reduced first, then the
//! collective thrust is shifted, then roll and pitch are scaled. Two differences from PX4:
//! roll and pitch are scaled together (PX4 desaturates along each pattern in turn), which
//! keeps the tilt direction M_x : M_y; and no thrust is traded for yaw authority. The achieved
//! wrench equals the request whenever the minimum-norm solution fits the limits (always when
//! g = 4, the quad-copter case, and the request is achievable).
//!
//! Everything in [`Allocator::allocate`] works on fixed arrays of [`MAX_ROTORS`] entries: no
//! heap memory is touched per cycle.

use crate::control::MAX_ROTORS;
use crate::prelude::*;
use aerovdc_model::Model;
use nalgebra::{DMatrix, Matrix4};
use thiserror::Error;

/// Rows of the actuated axes F_z, M_x, M_y, M_z in a wrench [f; m].
const ACTUATED_ROWS: [usize; 4] = [2, 3, 4, 5];
/// Names of the six wrench components, for errors.
const AXIS_NAMES: [&str; 6] = ["f_x", "f_y", "f_z", "m_x", "m_y", "m_z"];

/// Why an allocator could not be built, or a wrench not allocated.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AllocationError {
    #[error("{got} rotors, but the allocator supports at most {max}")]
    TooManyRotors { got: usize, max: usize },
    #[error("the allocation matrix is {rows}×{cols}, expected 6 rows and at least one column")]
    BadMatrixShape { rows: usize, cols: usize },
    #[error("the allocation matrix has a non-finite entry at ({row}, {col})")]
    NonFiniteMatrix { row: usize, col: usize },
    #[error("rotor group map has {got} entries, expected one per rotor ({expected})")]
    GroupsLength { expected: usize, got: usize },
    #[error("rotor group {group} has no rotor (groups must be numbered 0..g−1 without gaps)")]
    EmptyGroup { group: usize },
    #[error("{got} weights given, expected one per group ({expected})")]
    WeightsLength { expected: usize, got: usize },
    #[error("weight of group {group} is {value}; weights must be finite and > 0")]
    BadWeight { group: usize, value: f64 },
    #[error("thrust limits [{min}, {max}] N: need finite 0 ≤ min < max")]
    BadLimits { min: f64, max: f64 },
    #[error("the actuated rows (F_z, M_x, M_y, M_z) of the allocation matrix have rank {rank}, need 4 (check rotor positions, spin directions and groups)")]
    RankDeficient { rank: usize },
    #[error("pure collective thrust needs thrust {value} on group {group}; every group must lift (is B0 far outside the rotor polygon?)")]
    CollectiveNotPositive { group: usize, value: f64 },
    #[error("the thrust limits admit no hover-like (pure collective) thrust pattern: raise max or lower min")]
    LimitsInfeasible,
    #[error("requested wrench component {axis} is not finite")]
    NonFiniteWrench { axis: &'static str },
    #[error("the allocation overflowed (requested wrench far too large)")]
    NonFiniteResult,
}

/// Thrust limits of every rotor (N). Rotors are unidirectional, so `min ≥ 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThrustLimits {
    pub min: f64,
    pub max: f64,
}

impl ThrustLimits {
    /// `[0, min_i kT_i·q̇_max,i²]` from the model's rotor speed limits (3.28), or `None` when a
    /// rotor has no `max_speed`.
    pub fn from_model(model: &Model) -> Option<ThrustLimits> {
        let mut max = f64::INFINITY;
        for rotor in &model.rotors {
            let speed = rotor.max_speed?;
            max = max.min(rotor.k_thrust * speed * speed);
        }
        (max.is_finite() && max > 0.0).then_some(ThrustLimits { min: 0.0, max })
    }

    fn validate(&self) -> Result<(), AllocationError> {
        let ok = self.min.is_finite() && self.max.is_finite() && self.min >= 0.0;
        if ok && self.min < self.max {
            Ok(())
        } else {
            Err(AllocationError::BadLimits {
                min: self.min,
                max: self.max,
            })
        }
    }
}

/// How to build an [`Allocator`].
#[derive(Clone, Debug, PartialEq)]
pub struct AllocatorConfig {
    pub limits: ThrustLimits,
    /// `groups[i]` = group of rotor i (0-based, groups numbered 0..g−1); rotors of one group
    /// get equal thrust (§11.2). `None`: every rotor is its own group.
    pub groups: Option<Vec<usize>>,
    /// Weight w_g > 0 of each group in the minimum-norm objective Σ w_g·u_g² (a larger weight
    /// uses that group less). `None`: all 1.
    pub weights: Option<Vec<f64>>,
}

impl AllocatorConfig {
    /// Independent rotors, unit weights.
    pub fn new(limits: ThrustLimits) -> Self {
        AllocatorConfig {
            limits,
            groups: None,
            weights: None,
        }
    }

    /// The same, with rotor i in group `groups[i]`.
    pub fn with_groups(mut self, groups: &[usize]) -> Self {
        self.groups = Some(groups.to_vec());
        self
    }
}

/// What desaturation did to one request.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Saturation {
    /// How far the largest unconstrained thrust was above `max` (N); 0 when none was.
    pub above_max_n: f64,
    /// How far the smallest unconstrained thrust was below `min` (N); 0 when none was.
    pub below_min_n: f64,
    /// Bit i set: rotor i's unconstrained thrust was above `max`.
    pub rotors_above_max: u16,
    /// Bit i set: rotor i's unconstrained thrust was below `min`.
    pub rotors_below_min: u16,
    /// s: the fraction of the requested (M_x, M_y) achieved (step 1).
    pub roll_pitch_scale: f64,
    /// Achieved minus requested F_z (N) (step 2).
    pub collective_shift_n: f64,
    /// y: the fraction of the requested M_z achieved (step 3).
    pub yaw_scale: f64,
}

impl Saturation {
    fn none() -> Self {
        Saturation {
            above_max_n: 0.0,
            below_min_n: 0.0,
            rotors_above_max: 0,
            rotors_below_min: 0,
            roll_pitch_scale: 1.0,
            collective_shift_n: 0.0,
            yaw_scale: 1.0,
        }
    }

    /// True when some rotor hit a limit, so the achieved wrench differs from the request.
    pub fn is_saturated(&self) -> bool {
        self.rotors_above_max != 0 || self.rotors_below_min != 0
    }
}

/// The rotor thrusts for one requested wrench, and what they achieve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Allocation {
    thrusts: [f64; MAX_ROTORS],
    n_rotors: usize,
    /// The requested F_B0 = [f; m] (6.19).
    pub requested: [f64; 6],
    /// A·T: the wrench the thrusts produce at B0, all six axes.
    pub achieved: [f64; 6],
    pub saturation: Saturation,
}

impl Allocation {
    /// Thrust of each rotor (N), within the limits, in model order.
    pub fn thrusts(&self) -> &[f64] {
        &self.thrusts[..self.n_rotors]
    }

    /// Achieved minus requested wrench.
    pub fn wrench_error(&self) -> [f64; 6] {
        core::array::from_fn(|k| self.achieved[k] - self.requested[k])
    }
}

/// A precomputed allocator for one rotor geometry (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct Allocator {
    n_rotors: usize,
    n_groups: usize,
    group_of: [usize; MAX_ROTORS],
    /// Column i of A: the wrench at B0 per newton of thrust of rotor i.
    rotor_wrench: [[f64; 6]; MAX_ROTORS],
    /// Row g of P = B⁺_W: thrust of group g per unit of [F_z, M_x, M_y, M_z].
    pinv: [[f64; 4]; MAX_ROTORS],
    limits: ThrustLimits,
}

impl Allocator {
    /// From a model's allocation matrix ([`Model::allocation_matrix`]).
    pub fn new(model: &Model, config: &AllocatorConfig) -> Result<Self, AllocationError> {
        Self::from_matrix(&model.allocation_matrix(), config)
    }

    /// From a 6 × m allocation matrix (column i: wrench at B0 per newton of rotor i).
    pub fn from_matrix(
        allocation: &DMatrix<f64>,
        config: &AllocatorConfig,
    ) -> Result<Self, AllocationError> {
        let (rows, m) = allocation.shape();
        if rows != 6 || m == 0 {
            return Err(AllocationError::BadMatrixShape { rows, cols: m });
        }
        if m > MAX_ROTORS {
            return Err(AllocationError::TooManyRotors {
                got: m,
                max: MAX_ROTORS,
            });
        }
        for col in 0..m {
            for row in 0..6 {
                if !allocation[(row, col)].is_finite() {
                    return Err(AllocationError::NonFiniteMatrix { row, col });
                }
            }
        }
        config.limits.validate()?;

        let mut group_of = [0usize; MAX_ROTORS];
        let n_groups = match &config.groups {
            None => {
                for (i, g) in group_of.iter_mut().enumerate().take(m) {
                    *g = i;
                }
                m
            }
            Some(groups) => {
                if groups.len() != m {
                    return Err(AllocationError::GroupsLength {
                        expected: m,
                        got: groups.len(),
                    });
                }
                let n_groups = groups.iter().max().map_or(0, |g| g + 1);
                if n_groups > m {
                    return Err(AllocationError::EmptyGroup { group: m });
                }
                for group in 0..n_groups {
                    if !groups.contains(&group) {
                        return Err(AllocationError::EmptyGroup { group });
                    }
                }
                group_of[..m].copy_from_slice(groups);
                n_groups
            }
        };

        let mut weights = [1.0; MAX_ROTORS];
        if let Some(w) = &config.weights {
            if w.len() != n_groups {
                return Err(AllocationError::WeightsLength {
                    expected: n_groups,
                    got: w.len(),
                });
            }
            for (group, &value) in w.iter().enumerate() {
                if !(value.is_finite() && value > 0.0) {
                    return Err(AllocationError::BadWeight { group, value });
                }
            }
            weights[..n_groups].copy_from_slice(w);
        }

        // B = A₄·G: the actuated rows, columns summed per group.
        let mut b = DMatrix::<f64>::zeros(4, n_groups);
        for i in 0..m {
            for (k, &row) in ACTUATED_ROWS.iter().enumerate() {
                b[(k, group_of[i])] += allocation[(row, i)];
            }
        }
        let svd = b.clone().svd(false, false);
        let smax = svd.singular_values.max();
        let rank = svd.rank(1e-9 * smax.max(f64::MIN_POSITIVE));
        if rank < 4 {
            return Err(AllocationError::RankDeficient { rank });
        }

        // P = W⁻¹·Bᵀ·(B·W⁻¹·Bᵀ)⁻¹.
        let w_inv_bt = DMatrix::from_fn(n_groups, 4, |g, k| b[(k, g)] / weights[g]);
        let gram: Matrix4<f64> = (&b * &w_inv_bt).fixed_view::<4, 4>(0, 0).into_owned();
        let gram_inv = gram
            .try_inverse()
            .ok_or(AllocationError::RankDeficient { rank: 3 })?;
        let p = w_inv_bt * gram_inv;

        let mut pinv = [[0.0; 4]; MAX_ROTORS];
        for (g, row) in pinv.iter_mut().enumerate().take(n_groups) {
            *row = core::array::from_fn(|k| p[(g, k)]);
        }
        let lift_max = pinv[..n_groups].iter().map(|r| r[0]).fold(0.0, f64::max);
        for (group, row) in pinv.iter().enumerate().take(n_groups) {
            if !row[0].is_finite() || row[0] <= 1e-9 * lift_max {
                return Err(AllocationError::CollectiveNotPositive {
                    group,
                    value: row[0],
                });
            }
        }
        let mut rotor_wrench = [[0.0; 6]; MAX_ROTORS];
        for (i, col) in rotor_wrench.iter_mut().enumerate().take(m) {
            *col = core::array::from_fn(|row| allocation[(row, i)]);
        }

        let allocator = Allocator {
            n_rotors: m,
            n_groups,
            group_of,
            rotor_wrench,
            pinv,
            limits: config.limits,
        };
        // Some collective (s = 0 in step 1) must fit: max_i t_min/p_i ≤ min_j t_max/p_j.
        let (lo, hi) = allocator.collective_interval(&[0.0; MAX_ROTORS]);
        if lo > hi {
            return Err(AllocationError::LimitsInfeasible);
        }
        Ok(allocator)
    }

    /// m: number of rotors.
    pub fn n_rotors(&self) -> usize {
        self.n_rotors
    }

    /// g: number of independently commanded groups (m without coupling).
    pub fn n_groups(&self) -> usize {
        self.n_groups
    }

    pub fn limits(&self) -> ThrustLimits {
        self.limits
    }

    /// Allocates F_B0 = [f_x, f_y, F_z, M_x, M_y, M_z] (6.19) to rotor thrusts within the
    /// limits, desaturating as the module doc says. f_x and f_y are not actuated and are
    /// ignored. Allocation-free.
    pub fn allocate(&self, wrench: &[f64; 6]) -> Result<Allocation, AllocationError> {
        if let Some(k) = wrench.iter().position(|x| !x.is_finite()) {
            return Err(AllocationError::NonFiniteWrench {
                axis: AXIS_NAMES[k],
            });
        }
        let g = self.n_groups;
        let ThrustLimits { min, max } = self.limits;
        let [fz, mx, my, mz] = ACTUATED_ROWS.map(|row| wrench[row]);

        // u = F_z·p + d + w, split by axis.
        let mut lift = [0.0; MAX_ROTORS];
        let mut roll_pitch = [0.0; MAX_ROTORS];
        let mut yaw = [0.0; MAX_ROTORS];
        let mut unconstrained = [0.0; MAX_ROTORS];
        for k in 0..g {
            let p = &self.pinv[k];
            lift[k] = p[0];
            roll_pitch[k] = mx * p[1] + my * p[2];
            yaw[k] = mz * p[3];
            unconstrained[k] = fz * p[0] + roll_pitch[k] + yaw[k];
            if !unconstrained[k].is_finite() {
                return Err(AllocationError::NonFiniteResult);
            }
        }

        let mut saturation = Saturation::none();
        for i in 0..self.n_rotors {
            let u = unconstrained[self.group_of[i]];
            if u > max {
                saturation.rotors_above_max |= 1 << i;
                saturation.above_max_n = saturation.above_max_n.max(u - max);
            }
            if u < min {
                saturation.rotors_below_min |= 1 << i;
                saturation.below_min_n = saturation.below_min_n.max(min - u);
            }
        }

        let group_thrust = if saturation.is_saturated() {
            // Step 1: roll/pitch scale.
            let s = self.roll_pitch_scale(&roll_pitch);
            let mut scaled = [0.0; MAX_ROTORS];
            for k in 0..g {
                scaled[k] = s * roll_pitch[k];
            }
            // Step 2: collective, as close to F_z as fits.
            let (lo, hi) = self.collective_interval(&scaled);
            let c = if lo <= hi {
                fz.clamp(lo, hi)
            } else {
                0.5 * (lo + hi)
            };
            let mut base = [0.0; MAX_ROTORS];
            for k in 0..g {
                base[k] = c * lift[k] + scaled[k];
            }
            // Step 3: yaw scale.
            let y = self.yaw_scale(&base, &yaw);
            saturation.roll_pitch_scale = s;
            saturation.collective_shift_n = c - fz;
            saturation.yaw_scale = y;
            core::array::from_fn(|k| {
                if k < g {
                    // The clamp only removes rounding: steps 1–3 keep u inside the limits.
                    (base[k] + y * yaw[k]).clamp(min, max)
                } else {
                    0.0
                }
            })
        } else {
            unconstrained
        };

        let mut thrusts = [0.0; MAX_ROTORS];
        let mut achieved = [0.0; 6];
        for i in 0..self.n_rotors {
            thrusts[i] = group_thrust[self.group_of[i]];
            for (a, col) in achieved.iter_mut().zip(&self.rotor_wrench[i]) {
                *a += col * thrusts[i];
            }
        }
        if achieved.iter().any(|x| !x.is_finite()) {
            return Err(AllocationError::NonFiniteResult);
        }
        Ok(Allocation {
            thrusts,
            n_rotors: self.n_rotors,
            requested: *wrench,
            achieved,
            saturation,
        })
    }

    /// The lift pattern p (thrust per newton of collective) with an offset, per group.
    fn lift_and<'a>(
        &'a self,
        offset: &'a [f64; MAX_ROTORS],
    ) -> impl Iterator<Item = (f64, f64)> + 'a {
        self.pinv[..self.n_groups]
            .iter()
            .zip(offset.iter())
            .map(|(row, &o)| (row[0], o))
    }

    /// Step 1: the largest s ∈ [0, 1] such that some c puts `c·p + s·d` within the limits:
    /// for every pair (i, j), `s·(e_j − e_i) ≤ t_max/p_j − t_min/p_i`, with `e = d/p`.
    fn roll_pitch_scale(&self, roll_pitch: &[f64; MAX_ROTORS]) -> f64 {
        let ThrustLimits { min, max } = self.limits;
        let mut s: f64 = 1.0;
        for (p_i, d_i) in self.lift_and(roll_pitch) {
            let e_i = d_i / p_i;
            for (p_j, d_j) in self.lift_and(roll_pitch) {
                let de = d_j / p_j - e_i;
                if de > 0.0 {
                    s = s.min((max / p_j - min / p_i) / de);
                }
            }
        }
        s.clamp(0.0, 1.0)
    }

    /// Step 2: the collectives c with `t_min ≤ c·p + offset ≤ t_max` on every group, as
    /// `(lo, hi)` (empty when lo > hi).
    fn collective_interval(&self, offset: &[f64; MAX_ROTORS]) -> (f64, f64) {
        let ThrustLimits { min, max } = self.limits;
        let mut lo = f64::NEG_INFINITY;
        let mut hi = f64::INFINITY;
        for (p, o) in self.lift_and(offset) {
            lo = lo.max((min - o) / p);
            hi = hi.min((max - o) / p);
        }
        (lo, hi)
    }

    /// Step 3: the largest y ∈ [0, 1] with `base + y·w` within the limits (base is).
    fn yaw_scale(&self, base: &[f64; MAX_ROTORS], yaw: &[f64; MAX_ROTORS]) -> f64 {
        let ThrustLimits { min, max } = self.limits;
        let mut y: f64 = 1.0;
        for (&b, &w) in base.iter().zip(yaw).take(self.n_groups) {
            if w > 0.0 {
                y = y.min((max - b) / w);
            } else if w < 0.0 {
                y = y.min((min - b) / w);
            }
        }
        y.clamp(0.0, 1.0)
    }
}
