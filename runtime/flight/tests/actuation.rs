//! Tests of `aerovdc_core::actuation`: control allocation on the thesis octo-copter and a
//! quadrotor (both from their URDFs), desaturation priorities, coupled rotor pairs (§11.2),
//! thrust ↔ speed, the thrust → PWM map (11.1), its identification and its CSV reader.
//!
//! Independent checks: wrenches are recomputed with the model's allocation matrix, the
//! minimum-norm solution with nalgebra's SVD pseudo-inverse, and fits against the γ that
//! generated the samples.

use aerovdc_core::actuation::rotor_speed::rotor_speeds;
use aerovdc_core::actuation::{
    rotor_speed, rotor_thrust, AllocationError, Allocator, AllocatorConfig, BatteryCompensation,
    EscRange, PwmClamp, ThrustLimits, ThrustPwm,
};
use aerovdc_flight::thrust_fit::{
    fit_thrust_pwm, identify_from_csv, parse_thrust_csv, FitError, IdentifyError,
};
use aerovdc_model::SpinDirection;
use aerovdc_model::{load_model, Model};
use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};

// ---------------------------------------------------------------- helpers

fn robot(name: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots")
        .join(name);
    load_model(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn octo() -> Model {
    robot("thesis_octo_arm3.urdf")
}

fn quad() -> Model {
    robot("quad_arm6.urdf")
}

fn limits(model: &Model) -> ThrustLimits {
    ThrustLimits::from_model(model).expect("rotors have max_speed")
}

/// A·T with the model's own allocation matrix.
fn wrench_of(model: &Model, thrusts: &[f64]) -> [f64; 6] {
    let w = model.allocation_matrix() * DVector::from_column_slice(thrusts);
    std::array::from_fn(|k| w[k])
}

fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * (1.0 + b.abs()),
        "{what}: {a} vs {b} (tol {tol})"
    );
}

/// `assert_close` on entries `range` of two slices.
fn assert_all_close(a: &[f64], b: &[f64], range: std::ops::Range<usize>, tol: f64, what: &str) {
    for k in range {
        assert_close(a[k], b[k], tol, &format!("{what} [{k}]"));
    }
}

fn assert_within_limits(thrusts: &[f64], l: ThrustLimits) {
    for (i, &t) in thrusts.iter().enumerate() {
        assert!(t.is_finite(), "rotor {i} thrust {t}");
        assert!(
            t >= l.min - 1e-12 && t <= l.max + 1e-12,
            "rotor {i} thrust {t} outside [{}, {}]",
            l.min,
            l.max
        );
    }
}

fn at_a_limit(thrusts: &[f64], l: ThrustLimits) -> bool {
    thrusts
        .iter()
        .any(|&t| (t - l.max).abs() < 1e-9 || (t - l.min).abs() < 1e-9)
}

/// Rotors 1&3, 2&4, 5&7, 6&8 (0-based pairs (0,2), (1,3), (4,6), (5,7)): each pair has one
/// spin direction, and the four pairs form an X quad-copter with alternating spins.
const OCTO_AS_QUAD: [usize; 8] = [0, 1, 0, 1, 2, 3, 2, 3];

// ---------------------------------------------------------------- allocation counting

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations_in;

// ---------------------------------------------------------------- allocation

#[test]
fn octo_reproduces_achievable_wrenches_with_the_minimum_norm_thrusts() {
    let model = octo();
    let l = limits(&model);
    let alloc = Allocator::new(&model, &AllocatorConfig::new(l)).unwrap();
    assert_eq!((alloc.n_rotors(), alloc.n_groups()), (8, 8));
    let a = model.allocation_matrix();
    let a4 = a.rows(2, 4).into_owned();
    let pinv = a4.clone().pseudo_inverse(1e-12).unwrap();
    let mut rng = StdRng::seed_from_u64(1);
    for _ in 0..200 {
        // T = 0.5·max·1 + δ with |δ_i| ≤ 0.15·max. The pure-lift pattern 1 is in the row space
        // of A₄, so the minimum-norm solution is u = 0.5·max·1 + Π·δ with
        // |Π·δ|∞ ≤ ‖δ‖₂ ≤ √8·0.15·max < 0.5·max: inside the limits, so exact.
        let t: Vec<f64> = (0..8)
            .map(|_| rng.random_range(0.35..0.65) * l.max)
            .collect();
        let w = wrench_of(&model, &t);
        let out = alloc.allocate(&w).unwrap();
        assert!(!out.saturation.is_saturated());
        assert_within_limits(out.thrusts(), l);
        assert_all_close(&out.achieved, &w, 2..6, 1e-10, "actuated axis");
        let reference = &pinv * DVector::from_column_slice(&w[2..6]);
        for i in 0..8 {
            assert_close(out.thrusts()[i], reference[i], 1e-9, "minimum-norm thrust");
        }
        let recomputed = wrench_of(&model, out.thrusts());
        assert_all_close(&out.achieved, &recomputed, 0..6, 1e-12, "achieved = A·T");
    }
}

#[test]
fn quad_allocation_is_the_unique_inverse() {
    let model = quad();
    let l = limits(&model);
    let alloc = Allocator::new(&model, &AllocatorConfig::new(l)).unwrap();
    let mut rng = StdRng::seed_from_u64(2);
    for _ in 0..200 {
        let t: Vec<f64> = (0..4).map(|_| rng.random_range(0.0..1.0) * l.max).collect();
        let out = alloc.allocate(&wrench_of(&model, &t)).unwrap();
        assert_all_close(out.thrusts(), &t, 0..4, 1e-9, "quad thrust");
    }
}

#[test]
fn octo_hover_is_equal_thrust() {
    let model = octo();
    let alloc = Allocator::new(&model, &AllocatorConfig::new(limits(&model))).unwrap();
    let weight = model.total_mass() * 9.81;
    let out = alloc.allocate(&[0.0, 0.0, weight, 0.0, 0.0, 0.0]).unwrap();
    for &t in out.thrusts() {
        assert_close(t, model.hover_thrust_per_rotor(), 1e-12, "hover thrust");
    }
}

#[test]
fn yaw_is_sacrificed_first_and_roll_pitch_thrust_stay_exact() {
    let model = octo();
    let l = limits(&model);
    let alloc = Allocator::new(&model, &AllocatorConfig::new(l)).unwrap();
    let weight = model.total_mass() * 9.81;
    for (mx, my, mz) in [(2.0, -1.0, 15.0), (-3.0, 2.5, -12.0), (0.0, 0.0, 40.0)] {
        let request = [0.0, 0.0, weight, mx, my, mz];
        let out = alloc.allocate(&request).unwrap();
        let s = out.saturation;
        assert!(s.is_saturated(), "request {request:?} should saturate");
        assert!(s.above_max_n > 0.0 || s.below_min_n > 0.0);
        assert!(
            s.yaw_scale < 1.0 && s.yaw_scale > 0.0,
            "yaw scale {}",
            s.yaw_scale
        );
        assert_eq!(s.roll_pitch_scale, 1.0);
        assert_eq!(s.collective_shift_n, 0.0);
        assert_within_limits(out.thrusts(), l);
        assert!(at_a_limit(out.thrusts(), l), "yaw scale is not maximal");
        assert_all_close(&out.achieved, &request, 2..5, 1e-10, "F_z, M_x, M_y");
        assert_close(out.achieved[5], s.yaw_scale * mz, 1e-10, "M_z = y·request");
    }
}

#[test]
fn collective_is_shifted_before_roll_pitch_is_scaled() {
    let model = octo();
    let l = limits(&model);
    let alloc = Allocator::new(&model, &AllocatorConfig::new(l)).unwrap();
    // Nearly no thrust but a roll moment: some rotors would need to pull.
    let low = [0.0, 0.0, 2.0, 3.0, 0.0, 0.0];
    let out = alloc.allocate(&low).unwrap();
    assert!(out.saturation.rotors_below_min != 0);
    assert_eq!(out.saturation.roll_pitch_scale, 1.0);
    assert!(out.saturation.collective_shift_n > 0.0);
    assert_close(
        out.achieved[2],
        2.0 + out.saturation.collective_shift_n,
        1e-10,
        "F_z",
    );
    assert_close(out.achieved[3], 3.0, 1e-10, "M_x exact");
    assert_within_limits(out.thrusts(), l);
    // Far more thrust than the rotors have: collective clamped down, moments kept.
    let high = [0.0, 0.0, 10.0 * l.max, 0.0, 1.0, 0.0];
    let out = alloc.allocate(&high).unwrap();
    assert!(out.saturation.collective_shift_n < 0.0);
    assert_close(out.achieved[4], 1.0, 1e-10, "M_y exact");
    assert_within_limits(out.thrusts(), l);
}

#[test]
fn roll_pitch_are_scaled_last_keeping_their_direction() {
    let model = octo();
    let l = limits(&model);
    let alloc = Allocator::new(&model, &AllocatorConfig::new(l)).unwrap();
    let request = [0.0, 0.0, 80.0, 60.0, -40.0, 3.0];
    let out = alloc.allocate(&request).unwrap();
    let s = out.saturation;
    assert!(s.roll_pitch_scale < 1.0 && s.roll_pitch_scale > 0.0);
    assert_close(out.achieved[5], s.yaw_scale * 3.0, 1e-9, "M_z = y·request");
    assert_close(
        out.achieved[3],
        s.roll_pitch_scale * 60.0,
        1e-9,
        "M_x scaled",
    );
    assert_close(
        out.achieved[4],
        s.roll_pitch_scale * -40.0,
        1e-9,
        "M_y scaled",
    );
    assert_within_limits(out.thrusts(), l);
    let t = out.thrusts();
    assert!(
        t.iter().any(|&x| (x - l.max).abs() < 1e-9),
        "a rotor at max"
    );
    assert!(
        t.iter().any(|&x| (x - l.min).abs() < 1e-9),
        "a rotor at min"
    );
}

#[test]
fn random_requests_never_leave_the_limits() {
    for model in [octo(), quad()] {
        let l = limits(&model);
        for groups in [None, Some(OCTO_AS_QUAD)] {
            if groups.is_some() && model.n_rotors() != 8 {
                continue;
            }
            let mut config = AllocatorConfig::new(l);
            if let Some(g) = groups {
                config = config.with_groups(&g);
            }
            let alloc = Allocator::new(&model, &config).unwrap();
            let mut rng = StdRng::seed_from_u64(3);
            for _ in 0..2000 {
                let w: [f64; 6] = std::array::from_fn(|k| match k {
                    0 | 1 => rng.random_range(-5.0..5.0),
                    2 => rng.random_range(-20.0..250.0),
                    _ => rng.random_range(-30.0..30.0),
                });
                let out = alloc.allocate(&w).unwrap();
                assert_within_limits(out.thrusts(), l);
                assert!(out.achieved.iter().all(|x| x.is_finite()));
                let s = out.saturation;
                assert!((0.0..=1.0).contains(&s.roll_pitch_scale));
                assert!((0.0..=1.0).contains(&s.yaw_scale));
                // Yaw never costs roll/pitch or thrust: without it they come out the same.
                let no_yaw = alloc
                    .allocate(&[w[0], w[1], w[2], w[3], w[4], 0.0])
                    .unwrap();
                assert_eq!(s.roll_pitch_scale, no_yaw.saturation.roll_pitch_scale);
                assert_eq!(s.collective_shift_n, no_yaw.saturation.collective_shift_n);
                let expected = [
                    w[2] + s.collective_shift_n,
                    s.roll_pitch_scale * w[3],
                    s.roll_pitch_scale * w[4],
                    s.yaw_scale * w[5],
                ];
                for (k, e) in expected.iter().enumerate() {
                    assert_close(out.achieved[k + 2], *e, 1e-9, "achieved = scaled request");
                }
            }
        }
    }
}

#[test]
fn coupled_pairs_get_equal_thrust_and_act_as_a_quad() {
    let model = octo();
    let l = limits(&model);
    let alloc =
        Allocator::new(&model, &AllocatorConfig::new(l).with_groups(&OCTO_AS_QUAD)).unwrap();
    assert_eq!(alloc.n_groups(), 4);
    let mut rng = StdRng::seed_from_u64(4);
    for trial in 0..300 {
        let w = [
            0.0,
            0.0,
            rng.random_range(0.0..200.0),
            rng.random_range(-8.0..8.0),
            rng.random_range(-8.0..8.0),
            rng.random_range(-8.0..8.0),
        ];
        let out = alloc.allocate(&w).unwrap();
        let t = out.thrusts();
        for (i, &gi) in OCTO_AS_QUAD.iter().enumerate() {
            for (j, &gj) in OCTO_AS_QUAD.iter().enumerate() {
                if gi == gj {
                    assert_eq!(t[i], t[j], "trial {trial}: rotors {i}, {j} coupled");
                }
            }
        }
        assert_within_limits(t, l);
        if !out.saturation.is_saturated() {
            assert_all_close(&out.achieved, &w, 2..6, 1e-10, "coupled, unsaturated");
        }
    }
    // Group thrusts of an achievable wrench are recovered exactly (4 groups, rank 4).
    let group_thrust = [9.0, 11.0, 12.5, 8.0];
    let t: Vec<f64> = OCTO_AS_QUAD.iter().map(|&g| group_thrust[g]).collect();
    let out = alloc.allocate(&wrench_of(&model, &t)).unwrap();
    assert_all_close(out.thrusts(), &t, 0..8, 1e-9, "coupled inverse");
}

#[test]
fn coupling_opposite_spins_loses_yaw_and_is_refused() {
    let model = octo();
    let config = AllocatorConfig::new(limits(&model)).with_groups(&[0, 0, 1, 1, 2, 2, 3, 3]);
    assert_eq!(
        Allocator::new(&model, &config),
        Err(AllocationError::RankDeficient { rank: 3 })
    );
}

#[test]
fn weights_shift_thrust_away_from_heavy_groups() {
    let model = octo();
    let mut config = AllocatorConfig::new(limits(&model));
    config.weights = Some(vec![1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 4.0]);
    let alloc = Allocator::new(&model, &config).unwrap();
    let weight = model.total_mass() * 9.81;
    let w = [0.0, 0.0, weight, 0.0, 0.0, 0.0];
    let out = alloc.allocate(&w).unwrap();
    assert_all_close(&out.achieved, &w, 2..6, 1e-10, "weighted exact");
    let t = out.thrusts();
    assert!(
        t[7] < model.hover_thrust_per_rotor() - 0.1,
        "rotor 8 is spared: {t:?}"
    );
}

#[test]
fn non_finite_requests_are_rejected_and_huge_ones_stay_finite() {
    let model = octo();
    let l = limits(&model);
    let alloc = Allocator::new(&model, &AllocatorConfig::new(l)).unwrap();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for axis in 0..6 {
            let mut w = [0.0, 0.0, 80.0, 0.0, 0.0, 0.0];
            w[axis] = bad;
            assert!(matches!(
                alloc.allocate(&w),
                Err(AllocationError::NonFiniteWrench { .. })
            ));
        }
    }
    for huge in [1e300, -1e300, f64::MAX] {
        match alloc.allocate(&[huge; 6]) {
            Ok(out) => {
                assert_within_limits(out.thrusts(), l);
                assert!(out.achieved.iter().all(|x| x.is_finite()));
            }
            Err(e) => assert_eq!(e, AllocationError::NonFiniteResult),
        }
    }
}

#[test]
fn bad_configurations_are_errors() {
    let model = octo();
    let l = limits(&model);
    let bad = |config: AllocatorConfig| Allocator::new(&model, &config).unwrap_err();
    assert!(matches!(
        bad(AllocatorConfig::new(ThrustLimits { min: 5.0, max: 1.0 })),
        AllocationError::BadLimits { .. }
    ));
    assert!(matches!(
        bad(AllocatorConfig::new(ThrustLimits {
            min: 0.0,
            max: f64::NAN
        })),
        AllocationError::BadLimits { .. }
    ));
    assert!(matches!(
        bad(AllocatorConfig::new(l).with_groups(&[0, 1, 2, 3])),
        AllocationError::GroupsLength { .. }
    ));
    assert_eq!(
        bad(AllocatorConfig::new(l).with_groups(&[0, 1, 0, 1, 2, 4, 2, 4])),
        AllocationError::EmptyGroup { group: 3 }
    );
    let mut weighted = AllocatorConfig::new(l);
    weighted.weights = Some(vec![1.0; 8]);
    weighted.weights.as_mut().unwrap()[2] = -1.0;
    assert!(matches!(
        bad(weighted),
        AllocationError::BadWeight { group: 2, .. }
    ));
    let too_many = DMatrix::from_element(6, 13, 1.0);
    assert!(matches!(
        Allocator::from_matrix(&too_many, &AllocatorConfig::new(l)),
        Err(AllocationError::TooManyRotors { got: 13, .. })
    ));
    let mut nan = model.allocation_matrix();
    nan[(3, 2)] = f64::NAN;
    assert!(matches!(
        Allocator::from_matrix(&nan, &AllocatorConfig::new(l)),
        Err(AllocationError::NonFiniteMatrix { row: 3, col: 2 })
    ));
}

// ---------------------------------------------------------------- thrust ↔ speed

#[test]
fn rotor_speed_inverts_the_thrust_law_with_spin_sign() {
    let k = 2.9e-5;
    for (dir, sign) in [(SpinDirection::Ccw, 1.0), (SpinDirection::Cw, -1.0)] {
        for thrust in [0.0, 0.1, 10.73, 23.0] {
            let w = rotor_speed(thrust, k, dir).unwrap();
            assert!(w * sign >= 0.0);
            assert_close(rotor_thrust(w, k).unwrap(), thrust, 1e-12, "F(ω(F))");
        }
        assert_eq!(rotor_speed(-3.0, k, dir).unwrap(), 0.0);
    }
    assert!(rotor_speed(f64::NAN, k, SpinDirection::Ccw).is_err());
    assert!(rotor_speed(1.0, 0.0, SpinDirection::Ccw).is_err());
    assert!(rotor_thrust(f64::INFINITY, k).is_err());

    // The octo URDF: hover 10.73 N per rotor is 608 rad/s, alternating ccw/cw.
    let model = octo();
    let thrusts = [model.hover_thrust_per_rotor(); 8];
    let mut speeds = [0.0; 8];
    rotor_speeds(&model, &thrusts, &mut speeds).unwrap();
    for (i, w) in speeds.iter().enumerate() {
        assert_close(w.abs(), 608.0, 2e-3, "hover speed");
        assert_eq!(w.signum(), if i % 2 == 0 { 1.0 } else { -1.0 });
    }
    assert!(rotor_speeds(&model, &thrusts[..4], &mut speeds).is_err());
}

// ---------------------------------------------------------------- thrust → PWM

#[test]
fn thesis_map_values_and_its_top() {
    let map = ThrustPwm::thesis();
    assert_eq!(map.gamma(), [-7.3, 178.5, 1007.9]);
    assert_close(map.pwm_us(0.0).unwrap(), 1007.9, 1e-15, "threshold");
    assert_close(
        map.pwm_us(4.0).unwrap(),
        -7.3 * 4.0 + 178.5 * 2.0 + 1007.9,
        1e-15,
        "(11.1) at 4 N",
    );
    let top = map.max_thrust().unwrap();
    assert_close(top, (178.5 / 14.6f64).powi(2), 1e-12, "F*");
    let d_top = map.pwm_us(top).unwrap();
    assert_eq!(map.pwm_us(2.0 * top).unwrap(), d_top);
    assert_close(
        map.thrust_n(d_top + 50.0).unwrap(),
        top,
        1e-12,
        "beyond the top",
    );
    assert_eq!(map.thrust_n(900.0).unwrap(), 0.0);
    assert_eq!(map.pwm_us(-1.0).unwrap(), 1007.9);
    assert!(map.pwm_us(f64::NAN).is_err());
    assert!(map.thrust_n(f64::INFINITY).is_err());
    assert!(ThrustPwm::new(1.0, -2.0, 1000.0).is_err());
    assert!(ThrustPwm::new(f64::NAN, 2.0, 1000.0).is_err());
    assert_eq!(
        ThrustPwm::new(0.0, 150.0, 1000.0).unwrap().max_thrust(),
        None
    );
}

#[test]
fn inverse_round_trips() {
    for map in [
        ThrustPwm::thesis(),
        ThrustPwm::new(4.0, 120.0, 1050.0).unwrap(),
        ThrustPwm::new(0.0, 150.0, 1000.0).unwrap(),
    ] {
        for ratio in [1.0, 1.12, 0.9] {
            for k in 0..=400 {
                let thrust = 30.0 * k as f64 / 400.0;
                let d = map.pwm_us_at(thrust, ratio).unwrap();
                let back = map.thrust_n_at(d, ratio).unwrap();
                assert!(
                    (back - thrust).abs() < 1e-9 * (1.0 + thrust),
                    "{thrust} → {d} → {back}"
                );
            }
            // Pulses from the threshold γ3 up to 2000 µs or the top of the parabola.
            let g3 = map.gamma()[2];
            let d_max = map
                .max_thrust()
                .map_or(2000.0, |top| map.pwm_us_at(top, ratio).unwrap().min(2000.0));
            for k in 0..=200 {
                let d = g3 + (d_max - g3) * k as f64 / 200.0;
                let back = map
                    .pwm_us_at(map.thrust_n_at(d, ratio).unwrap(), ratio)
                    .unwrap();
                assert!((back - d).abs() < 1e-9, "{d} µs → {back} µs");
            }
        }
    }
}

#[test]
fn esc_commands_clamp_to_the_armed_range() {
    let map = ThrustPwm::thesis();
    let esc = EscRange::default();
    let idle = map.command(&esc, 0.0, 1.0).unwrap();
    assert_eq!((idle.pulse_us, idle.clamp), (1050.0, PwmClamp::Idle));
    let full = map.command(&esc, 100.0, 1.0).unwrap();
    assert_eq!((full.pulse_us, full.clamp), (2000.0, PwmClamp::Max));
    let hover = map.command(&esc, 10.73, 1.0).unwrap();
    assert_eq!(hover.clamp, PwmClamp::None);
    assert_eq!(
        hover.pulse_us_u16(),
        map.pwm_us(10.73).unwrap().round() as u16
    );
    assert!(map.command(&esc, f64::NAN, 1.0).is_err());
    assert_eq!(esc.stop().pulse_us, 1000.0);
    assert_eq!(esc.clamp(f64::NAN).pulse_us, 1050.0);
    assert!(EscRange::new(1000.0, 900.0, 2000.0).is_err());
    assert!(EscRange::new(1000.0, 2000.0, 2000.0).is_err());
}

#[test]
fn battery_compensation_scales_the_voltage_share() {
    let map = ThrustPwm::thesis();
    let battery = BatteryCompensation::new(24.0).unwrap();
    assert_eq!(battery.ratio(24.0), 1.0);
    let ratio = battery.ratio(21.6);
    assert_close(ratio, 24.0 / 21.6, 1e-15, "V_nom / V");
    let d_nominal = map.pwm_us(10.0).unwrap();
    let d_sagged = map.pwm_us_at(10.0, ratio).unwrap();
    assert_close(
        d_sagged - 1007.9,
        (d_nominal - 1007.9) * ratio,
        1e-12,
        "(A.13)",
    );
    for missing in [f64::NAN, 0.0, -3.0, f64::INFINITY] {
        assert_eq!(battery.ratio(missing), 1.0);
    }
    assert_eq!(battery.ratio(1.0), 1.5, "bounded");
    assert_eq!(battery.ratio(1000.0), 1.0 / 1.5, "bounded");
    assert!(map.pwm_us_at(10.0, 0.0).is_err());
    assert!(BatteryCompensation::new(0.0).is_err());
    assert!(BatteryCompensation::with_bound(24.0, 0.5).is_err());
}

// ---------------------------------------------------------------- identification

fn synthetic_samples(gamma: [f64; 3], noise_us: f64, seed: u64) -> Vec<(f64, f64)> {
    let mut rng = StdRng::seed_from_u64(seed);
    // 50 duty cycles, as in §11.2.1, over 0.2 .. 20 N.
    (0..50)
        .map(|k| {
            let f = 0.2 + 19.8 * k as f64 / 49.0;
            let d = gamma[0] * f + gamma[1] * f.sqrt() + gamma[2];
            let noise = if noise_us > 0.0 {
                rng.random_range(-noise_us..noise_us)
            } else {
                0.0
            };
            (f, d + noise)
        })
        .collect()
}

#[test]
fn fit_recovers_known_gamma() {
    let gamma = ThrustPwm::THESIS_GAMMA;
    let exact = fit_thrust_pwm(&synthetic_samples(gamma, 0.0, 0)).unwrap();
    for (a, b) in exact.gamma().iter().zip(gamma) {
        assert_close(*a, b, 1e-9, "noise-free fit");
    }
    for seed in 1..=5 {
        let samples = synthetic_samples(gamma, 3.0, seed);
        let fit = fit_thrust_pwm(&samples).unwrap();
        let [g1, g2, g3] = fit.gamma();
        assert!((g1 - gamma[0]).abs() < 0.6, "γ1 {g1}");
        assert!((g2 - gamma[1]).abs() < 5.0, "γ2 {g2}");
        assert!((g3 - gamma[2]).abs() < 4.0, "γ3 {g3}");
        // The fitted map predicts the true one to well within the noise.
        for f in [0.5, 5.0, 10.0, 20.0] {
            let truth = gamma[0] * f + gamma[1] * f.sqrt() + gamma[2];
            assert!((fit.pwm_us(f).unwrap() - truth).abs() < 2.0);
        }
        let (rms, max_abs) = aerovdc_flight::thrust_fit::residuals(&fit, &samples);
        assert!(
            rms > 0.5 && rms < 3.0 && max_abs <= 3.0 + 1.0,
            "rms {rms}, max {max_abs}"
        );
    }
}

#[test]
fn fit_rejects_unusable_samples() {
    assert_eq!(
        fit_thrust_pwm(&[(1.0, 1100.0), (2.0, 1200.0)]),
        Err(FitError::TooFewSamples { got: 2 })
    );
    assert_eq!(
        fit_thrust_pwm(&[(1.0, 1100.0), (1.0, 1101.0), (4.0, 1300.0), (1.0, 1099.0)]),
        Err(FitError::Degenerate)
    );
    assert!(matches!(
        fit_thrust_pwm(&[(1.0, 1100.0), (f64::NAN, 1.0), (3.0, 1300.0)]),
        Err(FitError::NonFiniteSample { index: 1, .. })
    ));
    assert!(matches!(
        fit_thrust_pwm(&[(1.0, 1100.0), (-1.0, 1.0), (3.0, 1300.0)]),
        Err(FitError::NegativeThrust { index: 1, .. })
    ));
    // Pulses falling with thrust give γ2 < 0: refused, not returned.
    let falling: Vec<(f64, f64)> = (0..10)
        .map(|k| (k as f64, 2000.0 - 50.0 * (k as f64).sqrt()))
        .collect();
    assert!(matches!(fit_thrust_pwm(&falling), Err(FitError::BadMap(_))));
}

fn temp_csv(name: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("aerovdc-{}-{name}", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn identify_from_csv_fits_and_prints_gamma() {
    let mut text = String::from("# thrust stand run\nrpm,pwm_us,thrust_n\n\n");
    for (f, d) in synthetic_samples(ThrustPwm::THESIS_GAMMA, 1.0, 9) {
        text.push_str(&format!("0,{d},{f}\n"));
    }
    let path = temp_csv("good.csv", &text);
    let id = identify_from_csv(&path).unwrap();
    std::fs::remove_file(&path).ok();
    assert_eq!(id.n_samples, 50);
    assert!((id.map.gamma()[1] - 178.5).abs() < 2.0);
    assert!(id.rms_us < 1.0);
    let shown = id.to_string();
    for needle in ["γ1 =", "γ2 =", "γ3 =", "residual RMS", "50 samples"] {
        assert!(shown.contains(needle), "{shown}");
    }
}

#[test]
fn csv_errors_name_the_line() {
    let p = Path::new("stand.csv");
    let err = |text: &str| parse_thrust_csv(text, p).unwrap_err();

    let e = err("thrust_n,pwm_us\n1.0,1100\n2.0,abc\n");
    assert!(matches!(e, IdentifyError::BadLine { line: 3, .. }), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.starts_with("stand.csv:3:") && msg.contains("abc"),
        "{msg}"
    );

    let e = err("# comment\n\nthrust_n,pwm_us\n1.0,1100\n\n2.0\n");
    assert!(matches!(e, IdentifyError::BadLine { line: 6, .. }), "{e:?}");
    let e = err("thrust_n,pwm_us\n-1.0,1100\n");
    assert!(matches!(e, IdentifyError::BadLine { line: 2, .. }), "{e:?}");
    let e = err("thrust_n,pwm_us\n1.0,inf\n");
    assert!(e.to_string().contains("not finite"), "{e}");
    let e = err("thrust,pwm_us\n1.0,1100\n");
    assert!(
        matches!(
            e,
            IdentifyError::MissingColumn {
                line: 1,
                column: "thrust_n",
                ..
            }
        ),
        "{e:?}"
    );
    assert!(matches!(
        err("# only a comment\n"),
        IdentifyError::Empty { .. }
    ));

    let ok = parse_thrust_csv("\u{feff}Thrust_N , PWM_us\r\n1.5 , 1200\r\n", p).unwrap();
    assert_eq!(ok, vec![(1.5, 1200.0)]);

    let missing = identify_from_csv("/nonexistent/aerovdc/thrust.csv").unwrap_err();
    assert!(matches!(missing, IdentifyError::Io { .. }));
    let few = temp_csv("few.csv", "thrust_n,pwm_us\n1,1100\n");
    let e = identify_from_csv(&few).unwrap_err();
    std::fs::remove_file(&few).ok();
    assert!(matches!(
        e,
        IdentifyError::Fit {
            source: FitError::TooFewSamples { got: 1 },
            ..
        }
    ));
}

#[test]
fn per_cycle_paths_do_not_allocate() {
    let counted = allocations_in(|| {
        std::hint::black_box(vec![1u8; 8]);
    });
    assert_eq!(counted, 1, "the counter works");
    let model = octo();
    let l = limits(&model);
    let alloc =
        Allocator::new(&model, &AllocatorConfig::new(l).with_groups(&OCTO_AS_QUAD)).unwrap();
    let map = ThrustPwm::thesis();
    let esc = EscRange::default();
    let battery = BatteryCompensation::new(24.0).unwrap();
    let n = allocations_in(|| {
        for k in 0..100 {
            let x = k as f64;
            // Unsaturated and saturated requests, and a rejected one.
            let out = alloc
                .allocate(&[0.0, 0.0, 2.0 * x, 0.3 * x, -0.2 * x, 0.5 * x])
                .unwrap();
            for &t in out.thrusts() {
                let cmd = map
                    .command(&esc, t, battery.ratio(22.0 + 0.01 * x))
                    .unwrap();
                std::hint::black_box(cmd);
            }
            std::hint::black_box(alloc.allocate(&[f64::NAN; 6]).is_err());
        }
    });
    assert_eq!(n, 0, "heap allocations in allocate / command");
}

// ---------------------------------------------------------------- speed loop and observer

/// The observer settles at the motor's own steady state (A.12) and gets there with the rotor's
/// time constant: the linearised J/(2·kQ·ω + k_m·k_bemf/R_m) (about 75 ms), checked against the
/// 63 % rise of a small step. The speed loop's torque is the drag torque on target and pulls by
/// J/T per rad/s off it.
#[test]
fn speed_observer_settles_at_the_steady_state_with_the_rotor_time_constant() {
    use aerovdc_core::actuation::{speed_loop_torque, SpeedObserver, SPEED_LOOP_TIME};
    use aerovdc_core::motor::Esc;
    use aerovdc_core::motor::MotorParams;
    let model = octo();
    let (motor, esc) = (MotorParams::default(), Esc::thesis());
    let mut obs = SpeedObserver::new(&model, motor, esc).unwrap();
    let m = model.n_rotors();
    let v_b = 23.0;
    let (pulse0, pulse1) = (1600.0, 1620.0);
    let k_q = model.rotors[0].k_drag;
    let w0 = motor.steady_speed(esc.duty(pulse0).unwrap(), v_b, k_q);
    let w1 = motor.steady_speed(esc.duty(pulse1).unwrap(), v_b, k_q);
    obs.set_speeds(&vec![w0; m]);
    // Held at pulse0 it stays put.
    obs.advance(&vec![pulse0; m], v_b, 1.0);
    assert!(
        (obs.speeds()[0] - w0).abs() < 1e-6 * w0,
        "{} vs {w0}",
        obs.speeds()[0]
    );
    // A step to pulse1: 63 % of the way after one time constant.
    let (j, _) = obs.rotor(0);
    let tau = j / (2.0 * k_q * w0 + motor.k_m * motor.k_bemf / motor.r_m);
    assert!((0.03..0.2).contains(&tau), "time constant {tau}");
    let dt = 1.0 / 340.0;
    let mut t = 0.0;
    while t < tau {
        obs.advance(&vec![pulse1; m], v_b, dt);
        t += dt;
    }
    let frac = (obs.speeds()[0] - w0) / (w1 - w0);
    assert!((frac - 0.632).abs() < 0.03, "fraction after τ: {frac}");
    obs.advance(&vec![pulse1; m], v_b, 2.0);
    assert!((obs.speeds()[0] - w1).abs() < 1e-6 * w1);
    // Every rotor alike; a bad pulse or voltage is no drive, never NaN.
    assert!(obs.speeds().iter().all(|&w| (w - w1).abs() < 1e-6 * w1));
    obs.advance(&vec![f64::NAN; m], f64::NAN, 0.1);
    assert!(obs.speeds().iter().all(|w| w.is_finite() && *w < w1));
    // The speed loop.
    assert!((speed_loop_torque(k_q, j, w1, w1) - k_q * w1 * w1).abs() < 1e-15);
    let pull = speed_loop_torque(k_q, j, w1, w1 - 1.0) - speed_loop_torque(k_q, j, w1, w1);
    assert!((pull - j / SPEED_LOOP_TIME).abs() < 1e-12);
}
