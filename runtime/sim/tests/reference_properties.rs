//! Property tests of the interpreted reference (`aerovdc_sim::reference`) on random,
//! seeded models and states. Every check compares against an independent computation:
//! finite differences of forward kinematics written here from `Joint::pose`, the Newton–Euler
//! equations written out by hand, energy balance, or statics.

use aerovdc_model::{
    ArmLink, Body, EndEffector, Inertia, Joint, JointKind, Model, Pose, Rotor, SpinDirection,
    GRAVITY,
};
use aerovdc_sim::reference::{
    bias_forces, bodies, coriolis_matrix, end_effector_pose, forward_dynamics,
    generalized_jacobian, generalized_jacobian_dot, generalized_mass_matrix, gravity_in_bodies,
    gravity_wrench, interaction_wrenches, inverse_dynamics, mass_matrix, net_wrench, regressor,
    rotor_aero_wrench, stack, theta, twist_rates, twists, ReferenceError,
};
use aerovdc_sim::State;
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3, Vector6};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const SEEDS: u64 = 40;

// ---------------------------------------------------------------- random models and states

fn rvec(rng: &mut StdRng, s: f64) -> Vector3<f64> {
    Vector3::new(
        rng.random_range(-s..s),
        rng.random_range(-s..s),
        rng.random_range(-s..s),
    )
}

fn rvec6(rng: &mut StdRng, s: f64) -> Vector6<f64> {
    let a = rvec(rng, s);
    let b = rvec(rng, s);
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

fn runit(rng: &mut StdRng) -> Vector3<f64> {
    loop {
        let v = rvec(rng, 1.0);
        if v.norm() > 0.2 {
            return v.normalize();
        }
    }
}

fn rrot(rng: &mut StdRng) -> Matrix3<f64> {
    *Rotation3::new(rvec(rng, 3.0)).matrix()
}

/// A physical inertia: principal moments obeying the triangle inequality, rotated.
fn rinertia(rng: &mut StdRng, mass: (f64, f64), com: f64, scale: f64) -> Inertia {
    let m = rng.random_range(mass.0..mass.1);
    let a = rng.random_range(0.2..1.0) * scale;
    let b = rng.random_range(0.2..1.0) * scale;
    let c = rng.random_range((a - b).abs() + 0.05 * scale..a + b);
    let r = rrot(rng);
    Inertia {
        mass: m,
        com: rvec(rng, com),
        inertia_com: r * Matrix3::from_diagonal(&Vector3::new(a, b, c)) * r.transpose(),
    }
}

fn body(name: &str, inertia: Inertia) -> Body {
    Body {
        link: name.to_string(),
        inertia,
        merged_links: vec![],
    }
}

fn joint(name: &str, kind: JointKind, origin: Pose, axis: Vector3<f64>) -> Joint {
    Joint {
        name: name.to_string(),
        kind,
        origin,
        axis,
        limits: None,
        effort_limit: None,
        velocity_limit: None,
    }
}

fn random_model(rng: &mut StdRng, n_arm: usize) -> Model {
    let base = body("base", rinertia(rng, (1.0, 3.0), 0.1, 0.05));
    let arm = (0..n_arm)
        .map(|i| {
            let kind = if rng.random_bool(0.7) {
                JointKind::Revolute
            } else {
                JointKind::Prismatic
            };
            let origin = Pose {
                rotation: rrot(rng),
                translation: rvec(rng, 0.3),
            };
            ArmLink {
                joint: joint(&format!("arm{i}"), kind, origin, runit(rng)),
                body: body(&format!("link{i}"), rinertia(rng, (0.1, 0.8), 0.2, 0.01)),
            }
        })
        .collect();
    let end_effector = EndEffector {
        link: "ee".into(),
        pose: Pose {
            rotation: rrot(rng),
            translation: rvec(rng, 0.2),
        },
        object: rinertia(rng, (0.05, 0.5), 0.1, 0.002),
    };
    // Parallel thrust axes: a common direction in B0, each joint frame rotated arbitrarily.
    let thrust = (Vector3::z() + rvec(rng, 0.2)).normalize();
    let m = rng.random_range(4..=8);
    let rotors = (0..m)
        .map(|j| {
            let rot = rrot(rng);
            let origin = Pose {
                rotation: rot,
                translation: rvec(rng, 0.4),
            };
            Rotor {
                joint: joint(
                    &format!("rotor{j}"),
                    JointKind::Revolute,
                    origin,
                    rot.transpose() * thrust,
                ),
                body: body(
                    &format!("prop{j}"),
                    rinertia(rng, (0.01, 0.05), 0.005, 2e-4),
                ),
                k_thrust: 2.9e-5 * rng.random_range(0.5..2.0),
                k_drag: 1.1e-6 * rng.random_range(0.5..2.0),
                direction: if j % 2 == 0 {
                    SpinDirection::Ccw
                } else {
                    SpinDirection::Cw
                },
                max_speed: None,
                time_constant_up: None,
                time_constant_down: None,
            }
        })
        .collect();
    Model {
        name: "random".into(),
        source: "random.urdf".into(),
        base,
        arm,
        end_effector,
        rotors,
        frames: vec![],
    }
}

fn random_state(rng: &mut StdRng, model: &Model) -> State {
    let (n, m) = (model.n_arm(), model.n_rotors());
    let mut velocity = DVector::zeros(model.n_dof());
    velocity.fixed_rows_mut::<6>(0).copy_from(&rvec6(rng, 1.0));
    for i in 0..n {
        velocity[6 + i] = rng.random_range(-1.5..1.5);
    }
    for (j, rotor) in model.rotors.iter().enumerate() {
        velocity[6 + n + j] = rotor.direction.sign() * rng.random_range(200.0..800.0);
    }
    State {
        base_position: rvec(rng, 2.0),
        base_euler: Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.2..1.2),
            rng.random_range(-3.0..3.0),
        ),
        joint_positions: DVector::from_fn(n + m, |_, _| rng.random_range(-3.0..3.0)),
        velocity,
    }
}

fn random_accel(rng: &mut StdRng, model: &Model) -> DVector<f64> {
    let n = model.n_arm();
    DVector::from_fn(model.n_dof(), |i, _| {
        let s = if i < 6 + n { 2.0 } else { 50.0 };
        rng.random_range(-s..s)
    })
}

/// (model, state, acceleration) for every seed, arm lengths 0..=6.
fn cases() -> Vec<(Model, State, DVector<f64>)> {
    (0..SEEDS)
        .map(|seed| {
            let mut rng = StdRng::seed_from_u64(0xA3E0_0000 + seed);
            let model = random_model(&mut rng, (seed % 7) as usize);
            let state = random_state(&mut rng, &model);
            let accel = random_accel(&mut rng, &model);
            (model, state, accel)
        })
        .collect()
}

// ---------------------------------------------------------------- independent helpers

fn lin(v: &Vector6<f64>) -> Vector3<f64> {
    v.fixed_rows::<3>(0).into_owned()
}

fn ang(v: &Vector6<f64>) -> Vector3<f64> {
    v.fixed_rows::<3>(3).into_owned()
}

fn vee(s: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * Vector3::new(
        s[(2, 1)] - s[(1, 2)],
        s[(0, 2)] - s[(2, 0)],
        s[(1, 0)] - s[(0, 1)],
    )
}

/// Forward kinematics written from the model alone (Joint::pose and Pose::compose): poses in I
/// of B0, B1..Bn, B(n+1), P1..Pm, given the base pose (R, p) and joint positions.
fn fk(model: &Model, r: &Matrix3<f64>, p: &Vector3<f64>, q: &DVector<f64>) -> Vec<Pose> {
    let n = model.n_arm();
    let base = Pose {
        rotation: *r,
        translation: *p,
    };
    let mut out = vec![base];
    let mut last = base;
    for (i, link) in model.arm.iter().enumerate() {
        last = last.compose(&link.joint.pose(q[i]));
        out.push(last);
    }
    out.push(last.compose(&model.end_effector.pose));
    for (j, rotor) in model.rotors.iter().enumerate() {
        out.push(base.compose(&rotor.joint.pose(q[n + j])));
    }
    out
}

/// Every body's inertia, in the order of (3.12), from the model alone.
fn inertias(model: &Model) -> Vec<Inertia> {
    let mut v = vec![model.base.inertia];
    v.extend(model.arm.iter().map(|l| l.body.inertia));
    v.push(model.end_effector.object);
    v.extend(model.rotors.iter().map(|r| r.body.inertia));
    v
}

/// Base pose along a motion with constant body twist V: R(t) = R0·exp(S(ω)t), p(t) ≈ p0 + R0·v·t
/// (the neglected terms are even in t, so central differences stay second-order accurate).
fn base_pose_at(state: &State, t: f64) -> (Matrix3<f64>, Vector3<f64>) {
    let v = state.base_twist();
    let r0 = state.base_rotation();
    let r = r0 * Rotation3::new(ang(&v) * t).matrix();
    let p = state.base_position + r0 * lin(&v) * t;
    (r, p)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

fn assert_vec_close(got: &DVector<f64>, want: &DVector<f64>, rel: f64, what: &str) {
    let scale = 1.0 + want.amax();
    let err = (got - want).amax();
    assert!(
        err <= rel * scale,
        "{what}: error {err:.3e} > {rel:.1e}·{scale:.3e}\n got  {got}\n want {want}"
    );
}

fn is_positive_definite(m: &DMatrix<f64>) -> bool {
    m.clone().cholesky().is_some() && m.clone().symmetric_eigen().eigenvalues.min() > 0.0
}

// ---------------------------------------------------------------- one rigid body

#[test]
fn rigid_body_matrices_and_regressor() {
    let mut rng = StdRng::seed_from_u64(7);
    for _ in 0..200 {
        let b = rinertia(&mut rng, (0.01, 5.0), 0.5, 0.2);
        let omega = rvec(&mut rng, 5.0);
        let v = rvec6(&mut rng, 3.0);
        let vd = rvec6(&mut rng, 3.0);
        let g = rrot(&mut rng) * Vector3::new(0.0, 0.0, GRAVITY);

        // M symmetric positive definite, C(ω) skew-symmetric.
        let m = mass_matrix(&b);
        assert!((m - m.transpose()).amax() < 1e-15);
        assert!(m.symmetric_eigen().eigenvalues.min() > 0.0);
        let c = coriolis_matrix(&b, &omega);
        assert!((c + c.transpose()).amax() < 1e-12 * (1.0 + c.amax()));

        // Y·θ = M·V̇_r + C(ω)·V_r + G with ω independent of V_r, to 1e-12 relative.
        let y = regressor(&omega, &v, &vd, &g);
        let lhs = y * theta(&b);
        let rhs = m * vd + c * v + gravity_wrench(&b, &g);
        assert!(
            (lhs - rhs).norm() <= 1e-12 * rhs.norm(),
            "Y·θ {lhs} vs {rhs}"
        );

        // With V_r = V (ω its angular part): the Newton–Euler wrench about the frame origin.
        let w = ang(&v);
        let (av, al) = (lin(&vd), ang(&vd));
        let r = b.com;
        let a_com = av + w.cross(&lin(&v)) + al.cross(&r) + w.cross(&w.cross(&r));
        let f = b.mass * (a_com + g);
        let n = r.cross(&f) + b.inertia_com * al + w.cross(&(b.inertia_com * w));
        let ne = net_wrench(&b, &v, &vd, &g);
        let want = Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z);
        assert!((ne - want).norm() <= 1e-12 * want.norm(), "{ne} vs {want}");
    }
}

// ---------------------------------------------------------------- kinematics

#[test]
fn body_list_order_and_parents() {
    for (model, _, _) in cases().iter().take(7) {
        let list = bodies(model);
        let n = model.n_arm();
        assert_eq!(list.len(), model.n_bodies());
        assert_eq!(list[0].parent, None);
        for (i, b) in list.iter().enumerate().skip(1).take(n) {
            assert_eq!(b.parent, Some(i - 1));
            assert_eq!(b.velocity_column(), Some(6 + i - 1));
        }
        assert_eq!(list[n + 1].parent, Some(n));
        assert_eq!(list[n + 1].velocity_column(), None);
        for j in 0..model.n_rotors() {
            assert_eq!(list[n + 2 + j].parent, Some(0));
            assert_eq!(list[n + 2 + j].velocity_column(), Some(6 + n + j));
        }
    }
}

#[test]
fn twists_match_finite_differences_of_poses() {
    let h = 1e-7;
    for (model, state, _) in cases() {
        let q = &state.joint_positions;
        let qd = state.velocity.rows(6, q.len()).into_owned();
        let (rp, pp) = base_pose_at(&state, h);
        let (rm, pm) = base_pose_at(&state, -h);
        let plus = fk(&model, &rp, &pp, &(q + &qd * h));
        let minus = fk(&model, &rm, &pm, &(q - &qd * h));
        let now = fk(&model, &state.base_rotation(), &state.base_position, q);
        let v = twists(&model, &state);
        for k in 0..v.len() {
            let r = now[k].rotation;
            let vl = r.transpose() * (plus[k].translation - minus[k].translation) / (2.0 * h);
            let w = vee(&(r.transpose() * (plus[k].rotation - minus[k].rotation) / (2.0 * h)));
            let want = Vector6::new(vl.x, vl.y, vl.z, w.x, w.y, w.z);
            let tol = 1e-6 * (1.0 + want.amax());
            assert!(
                (v[k] - want).amax() < tol,
                "body {k}: twist {} vs finite difference {}",
                v[k],
                want
            );
        }
        // The object frame is where end_effector_pose says.
        let ee = end_effector_pose(&model, &state);
        let k = model.n_arm() + 1;
        assert!((ee.rotation - now[k].rotation).amax() < 1e-12);
        assert!((ee.translation - now[k].translation).amax() < 1e-12);
    }
}

#[test]
fn jacobian_maps_generalized_velocity_to_twists() {
    for (model, state, _) in cases() {
        let j = generalized_jacobian(&model, &state.joint_positions);
        assert_eq!(j.shape(), (6 * model.n_bodies(), model.n_dof()));
        let ve = stack(&twists(&model, &state));
        assert_vec_close(&(&j * &state.velocity), &ve, 1e-12, "J_e·𝒱");
        // Structure of (3.14): arm columns do not move rotors, rotor columns do not move the arm.
        let n = model.n_arm();
        for k in 0..model.n_bodies() {
            for col in 6..model.n_dof() {
                let zero = if k <= n + 1 {
                    col >= 6 + n // 𝒥_13 = 0
                } else {
                    col < 6 + n || col != 6 + n + (k - n - 2) // 0 and diagonal 𝒥_23
                };
                if zero {
                    assert_eq!(
                        j.view((6 * k, col), (6, 1)).amax(),
                        0.0,
                        "block ({k}, {col})"
                    );
                }
            }
        }
    }
}

#[test]
fn jacobian_dot_matches_finite_difference() {
    let h = 1e-7;
    for (model, state, _) in cases() {
        let q = &state.joint_positions;
        let qd = state.velocity.rows(6, q.len()).into_owned();
        let fd = (generalized_jacobian(&model, &(q + &qd * h))
            - generalized_jacobian(&model, &(q - &qd * h)))
            / (2.0 * h);
        let jd = generalized_jacobian_dot(&model, q, &state.velocity);
        let err = (&jd - &fd).amax();
        assert!(err < 1e-6 * (1.0 + fd.amax()), "J̇_e error {err:.3e}");
    }
}

#[test]
fn twist_rates_match_jacobian_form_and_finite_differences() {
    let h = 1e-7;
    for (model, state, accel) in cases() {
        let rates = stack(&twist_rates(&model, &state, &accel));
        // (3.18): 𝒱̇_e = 𝒥_e·𝒱̇ + 𝒥̇_e·𝒱.
        let j = generalized_jacobian(&model, &state.joint_positions);
        let jd = generalized_jacobian_dot(&model, &state.joint_positions, &state.velocity);
        let want = &j * &accel + &jd * &state.velocity;
        assert_vec_close(&rates, &want, 1e-10, "(3.18)");
        // Finite difference of the propagated twists along q(t), 𝒱(t) = 𝒱 + 𝒱̇·t.
        let at = |t: f64| {
            let mut s = state.clone();
            let nj = s.joint_positions.len();
            s.joint_positions += state.velocity.rows(6, nj) * t;
            s.velocity += &accel * t;
            stack(&twists(&model, &s))
        };
        let fd = (at(h) - at(-h)) / (2.0 * h);
        assert_vec_close(&rates, &fd, 1e-6, "twist rates vs finite difference");
    }
}

// ---------------------------------------------------------------- dynamics

#[test]
fn generalized_mass_matrix_is_symmetric_positive_definite() {
    for (model, state, _) in cases() {
        let m = generalized_mass_matrix(&model, &state.joint_positions);
        assert_eq!(m.shape(), (model.n_dof(), model.n_dof()));
        assert!((&m - m.transpose()).amax() < 1e-12 * m.amax());
        assert!(is_positive_definite(&m));
        // Kinetic energy ½𝒱ᵀ𝓜𝒱 = Σ ½ V_αᵀ M_α V_α.
        let v = twists(&model, &state);
        let t: f64 = inertias(&model)
            .iter()
            .zip(&v)
            .map(|(b, v)| 0.5 * v.dot(&(mass_matrix(b) * v)))
            .sum();
        let t2 = 0.5 * state.velocity.dot(&(&m * &state.velocity));
        assert!(close(t, t2, 1e-10 * t), "{t} vs {t2}");
    }
}

/// (3.34)/(3.37) assembled here from per-body matrices:
/// 𝒥_eᵀ(𝓜_e(𝒥_e·𝒱̇ + 𝒥̇_e·𝒱) + 𝒞_e·𝒥_e·𝒱 + 𝒢_e − ℱ_aero).
fn compact_form(model: &Model, state: &State, accel: &DVector<f64>, aero: bool) -> DVector<f64> {
    let q = &state.joint_positions;
    let j = generalized_jacobian(model, q);
    let jd = generalized_jacobian_dot(model, q, &state.velocity);
    let ve = &j * &state.velocity;
    let ae = &j * accel + &jd * &state.velocity;
    let g = gravity_in_bodies(model, state);
    let n = model.n_arm();
    let mut fe = DVector::zeros(ve.len());
    for (k, b) in inertias(model).iter().enumerate() {
        let v: Vector6<f64> = ve.fixed_rows::<6>(6 * k).into_owned();
        let a: Vector6<f64> = ae.fixed_rows::<6>(6 * k).into_owned();
        let mut f =
            mass_matrix(b) * a + coriolis_matrix(b, &ang(&v)) * v + gravity_wrench(b, &g[k]);
        if aero && k >= n + 2 {
            let r = &model.rotors[k - n - 2];
            f -= rotor_aero_wrench(r, state.velocity[6 + k - 2]);
        }
        fe.fixed_rows_mut::<6>(6 * k).copy_from(&f);
    }
    j.transpose() * fe
}

#[test]
fn recursion_matches_the_compact_form() {
    for (model, state, accel) in cases() {
        for aero in [false, true] {
            let id = inverse_dynamics(&model, &state, &accel, aero);
            let cf = compact_form(&model, &state, &accel, aero);
            assert_vec_close(&id, &cf, 1e-10, "recursion vs (3.34)");
        }
    }
}

#[test]
fn forward_inverts_inverse() {
    for (model, state, accel) in cases() {
        for aero in [false, true] {
            let tau = inverse_dynamics(&model, &state, &accel, aero);
            let back = forward_dynamics(&model, &state, &tau, aero).unwrap();
            assert_vec_close(&back, &accel, 1e-9, "forward(inverse(a))");
            // and the affine split: ID(a) = 𝓜·a + bias.
            let m = generalized_mass_matrix(&model, &state.joint_positions);
            let split = &m * &accel + bias_forces(&model, &state, aero);
            assert_vec_close(&tau, &split, 1e-10, "𝓜·a + bias");
        }
    }
}

#[test]
fn statics_at_rest_hold_the_weight() {
    for (model, state, _) in cases() {
        for level in [true, false] {
            let mut s = state.clone();
            s.velocity.fill(0.0);
            if level {
                s.base_euler = Vector3::zeros();
            }
            let tau = inverse_dynamics(&model, &s, &DVector::zeros(model.n_dof()), false);
            let r = s.base_rotation();
            let poses = fk(
                &model,
                &Matrix3::identity(),
                &Vector3::zeros(),
                &s.joint_positions,
            );
            let up_b0 = r.transpose() * Vector3::new(0.0, 0.0, GRAVITY);
            let bs = inertias(&model);
            let coms: Vec<Vector3<f64>> = bs
                .iter()
                .zip(&poses)
                .map(|(b, p)| p.rotation * b.com + p.translation)
                .collect();
            let total = model.total_mass();
            let f_want = up_b0 * total;
            let m_want: Vector3<f64> = bs
                .iter()
                .zip(&coms)
                .map(|(b, c)| c.cross(&(up_b0 * b.mass)))
                .sum();
            let fb = tau.fixed_rows::<3>(0).into_owned();
            let mb = tau.fixed_rows::<3>(3).into_owned();
            assert!(
                (fb - f_want).amax() < 1e-10 * total * GRAVITY,
                "{fb} vs {f_want}"
            );
            assert!(
                (mb - m_want).amax() < 1e-10 * total * GRAVITY,
                "{mb} vs {m_want}"
            );
            if level {
                assert!(fb.xy().amax() < 1e-12 && close(fb.z, total * GRAVITY, 1e-12 * total));
            }
            // Arm joints hold the weight of everything outboard: τ_i = s_i · (moment or force).
            let n = model.n_arm();
            for i in 0..n {
                let jp = &poses[i + 1];
                let axis = jp.rotation * model.arm[i].joint.axis;
                let outboard = (i + 1..=n + 1).map(|k| (bs[k].mass, coms[k]));
                let want: f64 = match model.arm[i].joint.kind {
                    JointKind::Revolute => outboard
                        .map(|(m, c)| axis.dot(&(c - jp.translation).cross(&(up_b0 * m))))
                        .sum(),
                    JointKind::Prismatic => outboard.map(|(m, _)| axis.dot(&(up_b0 * m))).sum(),
                };
                assert!(
                    close(tau[6 + i], want, 1e-10 * total * GRAVITY),
                    "joint {i}"
                );
            }
            // Rotors: gravity moment about the spin axis of their own (possibly off-axis) mass.
            for j in 0..model.n_rotors() {
                let k = n + 2 + j;
                let p = &poses[k];
                let axis = p.rotation * model.rotors[j].joint.axis;
                let want = axis.dot(&(coms[k] - p.translation).cross(&(up_b0 * bs[k].mass)));
                assert!(close(tau[6 + n + j], want, 1e-12));
            }
        }
    }
}

#[test]
fn aerodynamics_add_exactly_the_rotor_wrenches() {
    for (model, state, accel) in cases() {
        let with = inverse_dynamics(&model, &state, &accel, true);
        let without = inverse_dynamics(&model, &state, &accel, false);
        let diff = &with - &without;
        let n = model.n_arm();
        let mut base = Vector6::zeros();
        let mut thrusts = DVector::zeros(model.n_rotors());
        for (j, rotor) in model.rotors.iter().enumerate() {
            let qd = state.velocity[6 + n + j];
            let t = rotor.joint.origin.rotation * rotor.joint.axis; // spin leaves the axis fixed
            let p = rotor.joint.origin.translation;
            let thrust = rotor.k_thrust * qd * qd;
            thrusts[j] = thrust;
            let f = t * thrust;
            let m = p.cross(&f) - t * (rotor.k_drag * qd * qd * qd.signum());
            base -= Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
            // The motor supplies the drag torque.
            assert!(close(diff[6 + n + j], rotor.k_drag * qd * qd.abs(), 1e-9));
        }
        for i in 0..n {
            assert!(diff[6 + i].abs() < 1e-9, "arm joint {i} felt the rotors");
        }
        let d0: Vector6<f64> = diff.fixed_rows::<6>(0).into_owned();
        assert!((d0 - base).amax() < 1e-9 * (1.0 + base.amax()));
        // Spinning in the hover sense, that is −A·thrust with Model::allocation_matrix.
        let alloc = model.allocation_matrix() * &thrusts;
        assert!((d0 + alloc.fixed_rows::<6>(0)).amax() < 1e-9 * (1.0 + base.amax()));
    }
}

/// d(T + U)/dt = 𝒱ᵀ·Q with Q the inverse dynamics without aero: the power of the generalized
/// forces (the base wrench included) balances the rate of kinetic plus potential energy.
#[test]
fn power_balances_energy_rate() {
    let h = 1e-6;
    for (model, state, accel) in cases() {
        let bs = inertias(&model);
        let energy = |t: f64| {
            let mut s = state.clone();
            let nj = s.joint_positions.len();
            let qd = state.velocity.rows(6, nj).into_owned();
            let qdd = accel.rows(6, nj).into_owned();
            s.joint_positions += qd * t + qdd * (0.5 * t * t);
            s.velocity += &accel * t;
            let kinetic: f64 = twists(&model, &s)
                .iter()
                .zip(&bs)
                .map(|(v, b)| 0.5 * v.dot(&(mass_matrix(b) * v)))
                .sum();
            let (r, p) = base_pose_at(&state, t);
            let potential: f64 = fk(&model, &r, &p, &s.joint_positions)
                .iter()
                .zip(&bs)
                .map(|(pose, b)| b.mass * GRAVITY * (pose.rotation * b.com + pose.translation).z)
                .sum();
            kinetic + potential
        };
        let rate = (energy(h) - energy(-h)) / (2.0 * h);
        let q = inverse_dynamics(&model, &state, &accel, false);
        let power = state.velocity.dot(&q);
        let scale: f64 = state
            .velocity
            .iter()
            .zip(q.iter())
            .map(|(a, b)| (a * b).abs())
            .sum();
        assert!(
            close(rate, power, 1e-6 * (1.0 + scale)),
            "dE/dt {rate} vs 𝒱ᵀQ {power} (scale {scale})"
        );
    }
}

#[test]
fn interaction_wrench_of_the_object_is_its_net_wrench() {
    for (model, state, accel) in cases() {
        let f = interaction_wrenches(&model, &state, &accel, false);
        let k = model.n_arm() + 1;
        let v = twists(&model, &state);
        let a = twist_rates(&model, &state, &accel);
        let g = gravity_in_bodies(&model, &state);
        let want = net_wrench(&model.end_effector.object, &v[k], &a[k], &g[k]);
        assert!((f[k] - want).amax() < 1e-12 * (1.0 + want.amax()));
    }
}

// ---------------------------------------------------------------- errors

#[test]
fn forward_dynamics_reports_bad_input() {
    let (model, state, _) = cases().remove(3);
    let nd = model.n_dof();
    let tau = DVector::zeros(nd);
    assert!(matches!(
        forward_dynamics(&model, &state, &DVector::zeros(nd + 1), false),
        Err(ReferenceError::DimensionMismatch { .. })
    ));
    let mut bad = tau.clone();
    bad[2] = f64::NAN;
    assert!(matches!(
        forward_dynamics(&model, &state, &bad, false),
        Err(ReferenceError::NonFinite { .. })
    ));
    let mut s = state.clone();
    s.base_euler.y = f64::INFINITY;
    assert!(matches!(
        forward_dynamics(&model, &s, &tau, false),
        Err(ReferenceError::NonFinite { .. })
    ));
    let mut s = state.clone();
    s.joint_positions = DVector::zeros(1);
    assert!(matches!(
        forward_dynamics(&model, &s, &tau, false),
        Err(ReferenceError::DimensionMismatch { .. })
    ));
    // A massless rotor makes 𝓜 singular.
    let mut m2 = model.clone();
    m2.rotors[0].body.inertia = Inertia::zero();
    let err = forward_dynamics(&m2, &state, &tau, false).unwrap_err();
    assert_eq!(err, ReferenceError::MassMatrixNotPositiveDefinite);
    assert!(err.to_string().contains("positive definite"));
    // Free fall: with no forces and at rest, the base accelerates down at g.
    let mut rest = State::rest(&model);
    rest.base_euler = Vector3::zeros();
    let acc = forward_dynamics(&model, &rest, &tau, false).unwrap();
    // All bodies fall together: every generalized acceleration but the base's vertical one is 0.
    let mut want = DVector::zeros(nd);
    want[2] = -GRAVITY;
    assert_vec_close(&acc, &want, 1e-9, "free fall");
}
