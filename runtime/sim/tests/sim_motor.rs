//! Motors, ESC and battery (`sim::motor`, `sim::battery`) inside the plant: the steady state of
//! the rotors under a constant PWM matches the algebra of Appendix A.2, (A.5)–(A.12), and the
//! inverse map flies a hover.

use aerovdc_core::motor::Esc;
use aerovdc_core::motor::MotorParams;
use aerovdc_model::Model;
use aerovdc_sim::ReferenceRobot;
use aerovdc_sim::{BatteryParams, Plant, PlantConfig, PlantInput, Simulator};

const NJ: usize = 10;
const ND: usize = 16;

fn model() -> Model {
    aerovdc_model::load_model(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/thesis_sim_octo_arm2.urdf"
    ))
    .expect("robot loads")
}

fn plant(config: PlantConfig) -> Plant<ReferenceRobot<NJ, ND>, NJ, ND> {
    let m = model();
    Plant::new(ReferenceRobot::new(m.clone()).unwrap(), m, config).unwrap()
}

#[test]
fn rotor_steady_state_matches_appendix_a2() {
    // Free fall without gravity so the base stays level; all rotors at one PWM. A huge capacity
    // keeps the open-circuit voltage constant, so the rotors reach an exact steady state.
    let cfg = PlantConfig {
        gravity: false,
        battery: BatteryParams {
            capacity_ah: 1e9,
            ..BatteryParams::default()
        },
        ..PlantConfig::default()
    };
    let p = plant(cfg);
    let m = p.model().clone();
    let s0 = p.hover_state([0.0; 3]);
    let pwm = 1520.0;
    let input = PlantInput::pwm(&[pwm; 8], &[0.0, 0.0]);
    let mut sim = Simulator::new(p, s0).unwrap();
    sim.advance(&input, 1.5, |_, _| {}).unwrap();
    let s = *sim.state();
    let e = sim.plant().electrical(&s, &input).unwrap();
    let motor = cfg.motor;
    let duty = cfg.esc.duty(pwm).unwrap();
    let r = &m.rotors[0];
    for j in 0..8 {
        let w = sim.plant().spin(j) * s.velocity[8 + j];
        // (A.11): τ_p = τ_drag, (A.6)
        let tau = motor.torque(e.motor_currents[j]);
        assert!(
            (tau - r.k_drag * w * w).abs() < 1e-6 * tau,
            "rotor {j} not settled"
        );
        // (A.12): V_m = (R_m kQ/(k_m kT))·F + (k_bemf/√kT)·√F, F = kT ω² (A.5)
        let f = r.k_thrust * w * w;
        let v_m = motor.r_m * r.k_drag / (motor.k_m * r.k_thrust) * f
            + motor.k_bemf / r.k_thrust.sqrt() * f.sqrt();
        assert!(
            (v_m - duty * e.battery_voltage).abs() < 1e-6,
            "{v_m} vs {}",
            duty * e.battery_voltage
        );
        // The closed-form steady speed.
        let w_ss = motor.steady_speed(duty, e.battery_voltage, r.k_drag);
        assert!((w - w_ss).abs() < 1e-6);
    }
    // (A.13): D_pwm = γ1 F + γ2 √F + γ3 at the bus voltage.
    let w = s.velocity[8].abs();
    let f = r.k_thrust * w * w;
    let g = cfg
        .esc
        .gammas(&motor, r.k_thrust, r.k_drag, e.battery_voltage);
    assert!((g[0] * f + g[1] * f.sqrt() + g[2] - pwm).abs() < 1e-3);
    // Battery: sag = R_int·I_b, I_b = Σ duty·I_m.
    let i_b: f64 = (0..8).map(|j| duty * e.motor_currents[j]).sum();
    assert!((e.battery_current - i_b).abs() < 1e-9);
    let b = sim.plant().battery();
    let v_oc = b.open_circuit_voltage(b.soc(s.charge_drawn));
    assert!((e.battery_voltage - (v_oc - cfg.battery.internal_resistance * i_b)).abs() < 1e-9);
    println!(
        "PWM {pwm} µs: duty {duty:.3}, ω {w:.1} rad/s, thrust {f:.3} N/rotor, I_m {:.2} A, V_b {:.3} V (OCV {v_oc:.3}), γ = {g:.3?}",
        e.motor_currents[0], e.battery_voltage
    );
}

#[test]
fn hover_throttle_and_inverse_map() {
    // With R_int = 0 the bus voltage is known, so the thrust → PWM map (A.12)–(A.13) is exact.
    let cfg = PlantConfig {
        battery: BatteryParams {
            internal_resistance: 0.0,
            ..BatteryParams::default()
        },
        ..PlantConfig::default()
    };
    let p = plant(cfg);
    let m = p.model().clone();
    let v_b = p.battery().open_circuit_voltage(cfg.battery.initial_soc);
    let hover = m.hover_thrust_per_rotor();
    let r = &m.rotors[0];
    let pwm = cfg
        .esc
        .pwm_for_thrust(&cfg.motor, r.k_thrust, r.k_drag, hover, v_b)
        .unwrap();
    let duty = cfg.esc.duty(pwm).unwrap();
    println!(
        "hover of {}: {hover:.3} N per rotor, PWM {pwm:.1} µs, duty {duty:.3} at {v_b:.2} V; at 22.2 V: duty {:.3}",
        m.name,
        (cfg.motor.k_bemf * (hover / r.k_thrust).sqrt()
            + cfg.motor.r_m / cfg.motor.k_m * r.k_drag * hover / r.k_thrust)
            / 22.2
    );
    assert!((0.45..0.62).contains(&duty), "hover duty {duty}");
    let s0 = p.hover_state([0.0, 0.0, 1.0]);
    let mut sim = Simulator::new(p, s0).unwrap();
    // The charge drawn in 1 s changes the SoC by 1e-4, so the voltage barely moves.
    sim.advance(&PlantInput::pwm(&[pwm; 8], &[0.0, 0.0]), 1.0, |_, _| {})
        .unwrap();
    let s = sim.state();
    let dz = s.position[2] - 1.0;
    println!(
        "1 s at the hover PWM: Δz = {dz:.2e} m, charge drawn {:.2} C",
        s.charge_drawn
    );
    assert!(dz.abs() < 1e-3, "Δz {dz}");
    assert!(s.charge_drawn > 0.0);
}

#[test]
fn motor_and_esc_validation() {
    let m = MotorParams {
        r_m: 0.0,
        ..MotorParams::default()
    };
    assert!(m.validate().is_err());
    let esc = Esc {
        threshold_us: 2000.0,
        max_us: 1000.0,
    };
    assert!(esc.validate().is_err());
    assert!(Esc::thesis()
        .pwm_for_thrust(&MotorParams::default(), 2.9e-5, 1.1e-6, f64::NAN, 22.0)
        .is_err());
}
