//! Sensors and the velocity estimator (`sim::sensors`, `sim::delay`, `sim::estimator`): exact
//! rates, latencies and quantisation, noise statistics, and convergence of the estimate on a
//! ramp.

use aerovdc_core::control::Measured;
use aerovdc_core::filter::FilterKind;
use aerovdc_model::rotation_zyx;
use aerovdc_sim::estimator::perfect_measurement;
use aerovdc_sim::{
    DelayLine, Estimator, EstimatorConfig, PlantState, Sample, SensorConfig, SensorSuite,
};
use nalgebra::Vector3;

const NJ: usize = 10;
const ND: usize = 16;
/// Plant substeps of a 340 Hz loop (6 per period).
const H: f64 = 1.0 / 2040.0;

/// A ramp: base moving at constant velocity in I, joints at constant rates.
fn ramp(t: f64) -> PlantState<NJ, ND> {
    let mut s = PlantState::<NJ, ND>::rest([0.3 + 0.5 * t, -0.2 - 0.25 * t, 1.0 + 0.4 * t]);
    s.euler = [0.05, -0.04, 0.7];
    let r = rotation_zyx(0.05, -0.04, 0.7);
    let v = r.transpose() * Vector3::new(0.5, -0.25, 0.4);
    s.velocity[..3].copy_from_slice(v.as_slice());
    s.velocity[3..6].copy_from_slice(&[0.0, 0.0, 0.0]);
    s.joints[0] = 0.1 + 0.5 * t;
    s.joints[1] = -0.2 - 0.3 * t;
    s.velocity[6] = 0.5;
    s.velocity[7] = -0.3;
    for j in 0..8 {
        s.velocity[8 + j] = 400.0;
        s.joints[2 + j] = 400.0 * t;
    }
    s
}

#[test]
fn rates_are_exact() {
    let mut suite = SensorSuite::new(SensorConfig::ideal(), 2).unwrap();
    let mut stamps = [vec![], vec![], vec![]];
    let mut last = [None, None, None];
    for k in 0..2040 {
        let t = k as f64 * H;
        suite.poll(t, &ramp(t));
        let seqs = [
            suite.mocap.latest().map(|s| (s.seq, s.time)),
            suite.imu.latest().map(|s| (s.seq, s.time)),
            suite.encoders.latest().map(|s| (s.seq, s.time)),
        ];
        for i in 0..3 {
            if let Some((seq, time)) = seqs[i] {
                if last[i] != Some(seq) {
                    last[i] = Some(seq);
                    stamps[i].push(time);
                }
            }
        }
    }
    let rates = [120.0, 340.0, 200.0];
    for i in 0..3 {
        assert_eq!(
            stamps[i].len(),
            rates[i] as usize,
            "sensor {i}: samples in 1 s"
        );
        for (k, t) in stamps[i].iter().enumerate() {
            let scheduled = k as f64 / rates[i];
            assert!(
                *t >= scheduled - 1e-9 && *t < scheduled + H + 1e-9,
                "sensor {i} sample {k}"
            );
        }
    }
}

#[test]
fn latency_delays_exactly() {
    let mut cfg = SensorConfig::thesis_noisy();
    cfg.mocap.latency = 0.010;
    cfg.imu.latency = 0.003;
    cfg.encoders.latency = 0.005;
    let mut undelayed = cfg;
    undelayed.mocap.latency = 0.0;
    undelayed.imu.latency = 0.0;
    undelayed.encoders.latency = 0.0;
    let mut delayed = SensorSuite::new(cfg, 2).unwrap();
    let mut twin = SensorSuite::new(undelayed, 2).unwrap();
    let mut acquired: [Vec<(f64, f64)>; 3] = [vec![], vec![], vec![]];
    for k in 0..2040 {
        let t = k as f64 * H;
        let s = ramp(t);
        twin.poll(t, &s);
        delayed.poll(t, &s);
        // The twin delivers at once: its newest sample is the newest acquisition.
        let a = [
            twin.mocap.latest().map(|x| (x.time, x.value.position[0])),
            twin.imu.latest().map(|x| (x.time, x.value.gyro[2])),
            twin.encoders.latest().map(|x| (x.time, x.value.joints[0])),
        ];
        for i in 0..3 {
            let a = a[i].unwrap();
            if acquired[i].last() != Some(&a) {
                acquired[i].push(a);
            }
        }
        let got = [
            delayed
                .mocap
                .latest()
                .map(|x| (x.time, x.value.position[0])),
            delayed.imu.latest().map(|x| (x.time, x.value.gyro[2])),
            delayed
                .encoders
                .latest()
                .map(|x| (x.time, x.value.joints[0])),
        ];
        let lat = [0.010, 0.003, 0.005];
        for i in 0..3 {
            let expect = acquired[i]
                .iter()
                .rev()
                .find(|(ts, _)| *ts + lat[i] <= t + 1e-9)
                .copied();
            assert_eq!(got[i], expect, "sensor {i} at t = {t}");
        }
    }
}

#[test]
fn delay_line_is_fifo_with_fixed_capacity() {
    let mut d = DelayLine::<f64>::new(0.02, DelayLine::<f64>::capacity_for(0.02, 100.0)).unwrap();
    for k in 0..10 {
        d.push(Sample {
            time: k as f64 * 0.01,
            seq: k,
            value: k as f64,
        });
        let now = k as f64 * 0.01;
        let got = d.release(now).map(|s| s.seq);
        assert_eq!(got, k.checked_sub(2));
    }
    assert_eq!(d.dropped(), 0);
    assert!(DelayLine::<f64>::new(-1.0, 3).is_err());
}

#[test]
fn encoders_quantise_to_5000_counts() {
    let mut suite = SensorSuite::new(SensorConfig::ideal(), 2).unwrap();
    let quantum = 2.0 * std::f64::consts::PI / 5000.0;
    let mut s = ramp(0.0);
    s.joints[0] = 0.123456;
    s.joints[1] = -1.000001;
    suite.poll(0.0, &s);
    let r = suite.encoders.latest().unwrap().value;
    for (i, q) in [0.123456, -1.000001].iter().enumerate() {
        let counts = r.joints[i] / quantum;
        assert!((counts - counts.round()).abs() < 1e-9);
        assert!((r.joints[i] - q).abs() <= quantum / 2.0 + 1e-15);
    }
    assert_eq!(r.joints[0], (0.123456f64 / quantum).round() * quantum);
}

#[test]
fn noise_has_the_configured_sigma() {
    let cfg = SensorConfig::thesis_noisy();
    let mut suite = SensorSuite::new(cfg, 2).unwrap();
    let s = ramp(0.0);
    let (mut n, mut sum, mut sum2) = (0.0, 0.0, 0.0);
    let (mut gn, mut g2) = (0.0, 0.0);
    let (mut seen_m, mut seen_i) = (None, None);
    for k in 0..(2040 * 60) {
        let t = k as f64 * H;
        suite.poll(t, &s);
        if let Some(m) = suite.mocap.latest() {
            if seen_m != Some(m.seq) {
                seen_m = Some(m.seq);
                let e = m.value.position[0] - s.position[0];
                n += 1.0;
                sum += e;
                sum2 += e * e;
            }
        }
        if let Some(m) = suite.imu.latest() {
            if seen_i != Some(m.seq) {
                seen_i = Some(m.seq);
                gn += 1.0;
                g2 += m.value.gyro[1].powi(2);
            }
        }
    }
    let sd = (sum2 / n - (sum / n).powi(2)).sqrt();
    let gsd = (g2 / gn).sqrt();
    println!("mocap σ {sd:.3e} m over {n} samples, gyro σ {gsd:.4} rad/s over {gn}");
    assert!((sd / cfg.mocap_position_sigma - 1.0).abs() < 0.05);
    assert!((gsd / cfg.gyro_sigma - 1.0).abs() < 0.05);
}

fn run_estimator(
    sensors: SensorConfig,
    est: EstimatorConfig,
    seconds: f64,
) -> Vec<(f64, Measured)> {
    let mut suite = SensorSuite::new(sensors, 2).unwrap();
    let s0 = ramp(0.0);
    let mut initial = perfect_measurement(&s0);
    // Start from a wrong velocity so that convergence is visible.
    initial.velocity[0] = 0.0;
    initial.velocity[6] = 0.0;
    let mut e = Estimator::new(est, &sensors, 2, 8, &initial).unwrap();
    let mut out = vec![];
    let steps = (seconds / H).round() as usize;
    for k in 0..steps {
        let t = k as f64 * H;
        let s = ramp(t);
        suite.poll(t, &s);
        if k % 6 == 0 {
            let m = e.update(&suite, &s.joints[2..], &s.velocity[8..]).unwrap();
            out.push((t, m));
        }
    }
    out
}

#[test]
fn estimator_converges_on_a_ramp() {
    for filter in [FilterKind::FirstOrder, FilterKind::Butterworth2] {
        let mut sensors = SensorConfig::ideal();
        sensors.encoder_counts = 0;
        let est = EstimatorConfig {
            filter,
            ..EstimatorConfig::default()
        };
        let out = run_estimator(sensors, est, 2.0);
        let (t, m) = out.last().unwrap();
        let truth = perfect_measurement(&ramp(*t));
        let err_v = (0..3)
            .map(|k| (m.velocity[k] - truth.velocity[k]).abs())
            .fold(0.0, f64::max);
        let err_q = (m.velocity[6] - 0.5).abs().max((m.velocity[7] + 0.3).abs());
        println!("{filter:?}: after 2 s |v error| {err_v:.2e} m/s, |q̇ error| {err_q:.2e} rad/s");
        assert!(err_v < 1e-9 && err_q < 1e-9);
        // Positions and attitude: the newest (latency-free) samples; rotors from telemetry.
        assert!((m.position[0] - truth.position[0]).abs() < 0.5 * (1.0 / 120.0) + 1e-12);
        assert_eq!(m.velocity[8], 400.0);
    }
    // With the 5000-count quantisation the joint-rate estimate is unbiased to a few mrad/s.
    let out = run_estimator(SensorConfig::ideal(), EstimatorConfig::default(), 3.0);
    let tail: Vec<f64> = out
        .iter()
        .filter(|(t, _)| *t > 1.5)
        .map(|(_, m)| m.velocity[6] - 0.5)
        .collect();
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    let worst = tail.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    println!("quantised encoders: joint-rate error mean {mean:.2e}, max {worst:.3} rad/s");
    assert!(mean.abs() < 5e-3 && worst < 0.1);
}

#[test]
fn perfect_mode_is_the_true_state() {
    let s = ramp(0.37);
    let m = perfect_measurement(&s);
    assert_eq!(m.position, s.position);
    assert_eq!(m.euler, s.euler);
    assert_eq!(&m.joints[..NJ], &s.joints[..]);
    assert_eq!(&m.velocity[..ND], &s.velocity[..]);
}

#[test]
fn bad_configuration_is_an_error() {
    let mut c = SensorConfig::ideal();
    c.mocap.rate_hz = 0.0;
    assert!(SensorSuite::new(c, 2).is_err());
    let mut c = SensorConfig::ideal();
    c.gyro_sigma = f64::NAN;
    assert!(SensorSuite::new(c, 2).is_err());
    let est = EstimatorConfig {
        base_cutoff_hz: 80.0, // above the mocap Nyquist rate
        ..EstimatorConfig::default()
    };
    assert!(Estimator::new(est, &SensorConfig::ideal(), 2, 8, &Measured::default()).is_err());
}
