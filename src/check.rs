//! `aerovdc check`: a validated model's summary (bodies, DOFs, rotors, mass, hover thrust,
//! allocation rank, degree of under-actuation).

use aerovdc_model::{BodyRef, JointKind, Model, GRAVITY};
use std::fmt::Write;

fn vec3(v: &nalgebra::Vector3<f64>) -> String {
    format!("[{:.4}, {:.4}, {:.4}]", v.x, v.y, v.z)
}

/// Under-actuation degrees: (rotor thrusts as inputs, rotors as bodies with motor torques as
/// inputs). The first is 6 minus the allocation rank (2 for a conventional multirotor, §5.2);
/// the second is always 6, the unactuated base (3.36).
pub fn underactuation(model: &Model) -> (usize, usize) {
    (6 - model.allocation_rank().min(6), 6)
}

/// The human-readable summary printed by `aerovdc check`.
pub fn summary(model: &Model) -> String {
    let mut s = String::new();
    let n = model.n_arm();
    let m = model.n_rotors();
    let _ = writeln!(s, "robot '{}' ({}): valid", model.name, model.source);
    let _ = writeln!(s, "bodies (N_b = n + m + 2 = {}):", model.n_bodies());
    let merged = |links: &[String]| {
        if links.is_empty() {
            String::new()
        } else {
            format!("  (merged: {})", links.join(", "))
        }
    };
    let b = &model.base;
    let _ = writeln!(
        s,
        "  B0   {:<24} {:>8.4} kg  base, centre of mass {} in B0{}",
        b.link,
        b.inertia.mass,
        vec3(&b.inertia.com),
        merged(&b.merged_links)
    );
    for (i, l) in model.arm.iter().enumerate() {
        let kind = match l.joint.kind {
            JointKind::Revolute if l.joint.limits.is_none() => "continuous",
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        };
        let limits = l
            .joint
            .limits
            .map(|(lo, hi)| format!(", limits [{lo}, {hi}]"))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "  B{:<3} {:<24} {:>8.4} kg  joint '{}' {kind}, axis {}{limits}{}",
            i + 1,
            l.body.link,
            l.body.inertia.mass,
            l.joint.name,
            vec3(&l.joint.axis),
            merged(&l.body.merged_links)
        );
    }
    let ee = &model.end_effector;
    let _ = writeln!(
        s,
        "  B{:<3} {:<24} {:>8.4} kg  end-effector / held-object frame, at {} in B{}",
        n + 1,
        ee.link,
        ee.object.mass,
        vec3(&ee.pose.translation),
        n
    );
    for (i, r) in model.rotors.iter().enumerate() {
        let _ = writeln!(
            s,
            "  P{:<3} {:<24} {:>8.4} kg  joint '{}' {}, at {} in B0, kT = {:e}, kQ = {:e}",
            i + 1,
            r.body.link,
            r.body.inertia.mass,
            r.joint.name,
            if r.direction.sign() > 0.0 {
                "ccw"
            } else {
                "cw"
            },
            vec3(&r.joint.origin.translation),
            r.k_thrust,
            r.k_drag
        );
    }
    let extra: Vec<&str> = model
        .frames
        .iter()
        .filter(|f| f.body != BodyRef::Base || f.name != model.base.link)
        .filter(|f| {
            !model.arm.iter().any(|l| l.body.link == f.name)
                && !model.rotors.iter().any(|r| r.body.link == f.name)
                && f.name != ee.link
        })
        .map(|f| f.name.as_str())
        .collect();
    if !extra.is_empty() {
        let _ = writeln!(s, "other frames (fixed links): {}", extra.join(", "));
    }
    let _ = writeln!(
        s,
        "degrees of freedom: N_d = 6 + n + m = 6 + {n} + {m} = {}",
        model.n_dof()
    );
    let total = model.total_mass();
    let hover = model.hover_thrust_per_rotor();
    let kt = model.rotors.iter().map(|r| r.k_thrust).sum::<f64>() / m.max(1) as f64;
    let _ = writeln!(
        s,
        "total mass: {total:.4} kg (weight {:.3} N)",
        total * GRAVITY
    );
    let _ = writeln!(
        s,
        "hover thrust per rotor: {hover:.4} N (rotor speed {:.1} rad/s at the mean kT)",
        (hover / kt).sqrt()
    );
    if let Some(r) = model.rotors.first() {
        let _ = writeln!(s, "thrust axis in B0: {}", vec3(&r.thrust_axis_in_base()));
    }
    let rank = model.allocation_rank();
    let (lumped, bodies) = underactuation(model);
    let _ = writeln!(s, "allocation matrix: 6 x {m}, rank {rank}");
    let _ = writeln!(
        s,
        "under-actuation: {lumped} DOF with rotor thrusts as inputs (chapters 6-7), \
         {bodies} DOF with rotors as bodies and motor torques as inputs (chapter 8)"
    );
    s
}
