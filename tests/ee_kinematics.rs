//! The missions' end-effector references on the generated `end_effector` kernel (what `fly`
//! uses, allocation-free) equal the interpreted reference's (what the simulator used) along
//! every built-in mission that fits the robot, to 1e-9.

use aerovdc_core::control::Ref3;
use aerovdc_core::ee_kinematics::kernel_ee_kinematics;
use aerovdc_core::missions::{Mission, MissionKind};
use aerovdc_sim::reference_ee_kinematics;

/// The largest relative difference; with `angles`, values are compared modulo 2π (an angle at
/// ±π may come out as +π from one and −π from the other).
fn diff(a: &Ref3, b: &Ref3, angles: bool) -> f64 {
    let value = a.value.iter().zip(&b.value).map(|(x, y)| {
        let d = x - y;
        if angles {
            (d - std::f64::consts::TAU * (d / std::f64::consts::TAU).round()).abs()
        } else {
            d.abs() / x.abs().max(1.0)
        }
    });
    let rates = a
        .rate
        .iter()
        .chain(&a.accel)
        .zip(b.rate.iter().chain(&b.accel))
        .map(|(x, y)| (x - y).abs() / x.abs().max(1.0));
    value.chain(rates).fold(0.0, f64::max)
}

#[test]
fn generated_end_effector_references_equal_the_reference() {
    let mut checked = 0;
    for info in aerovdc::robots::ROBOTS {
        let model = info.model().unwrap();
        let kernels = aerovdc::controllers::generated_kernels(info).unwrap();
        for kind in MissionKind::ALL {
            let Ok(base) = Mission::new(kind, &model, [0.3, -0.2, 0.1]) else {
                continue;
            };
            let generated = base
                .clone()
                .with_ee_kinematics(kernel_ee_kinematics(kernels));
            let reference = base.with_ee_kinematics(reference_ee_kinematics(&model));
            let mut worst = 0.0_f64;
            for k in 0..=200 {
                let t = generated.duration() * k as f64 / 200.0;
                let (g, r) = (generated.desired(t).unwrap(), reference.desired(t).unwrap());
                worst = worst
                    .max(diff(&g.ee_position, &r.ee_position, false))
                    .max(diff(&g.ee_euler, &r.ee_euler, true));
            }
            println!("{} · {}: {worst:.2e}", info.module, kind.name());
            assert!(worst <= 1e-9, "{} {}: {worst:e}", info.module, kind.name());
            checked += 1;
        }
    }
    assert!(checked >= 3, "only {checked} robot-mission pairs");
}
