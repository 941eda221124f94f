//! The sensors of the thesis' testbed (Ch. 10), each sampled at its own rate, with optional
//! Gaussian noise and a latency:
//!
//! | sensor | rate | measures | thesis |
//! |---|---|---|---|
//! | [`Mocap`] (OptiTrack, 8 Flex 13 cameras) | 120 Hz | ᴵP_B0 and E (the yaw is used) | §10.2.1, §10.3.1 |
//! | [`Imu`] (DJI flight controller, STM32 F3) | 340 Hz | E and ω_B0 (gyro, body frame) | §10.2.2, §10.3.3 |
//! | [`Encoders`] (5000 pulses per revolution) | 200 Hz | q_m, quantised to 2π/5000 | §10.2.3, §10.3.2 |
//!
//! Rotor speeds (ESC telemetry) are taken exactly from the plant by the estimator.
//!
//! Sampling: a sensor polled at time t takes one sample when its next scheduled instant
//! `t₀ + k·T` has come (scheduled instants never drift, so a sensor gives exactly one sample per
//! period; slots skipped because polls were further apart than T are dropped, not duplicated).
//! The sample holds the truth at the polling instant and is stamped with it, so between
//! schedule and stamp there is at most one plant substep. It is delivered `latency` seconds
//! after its stamp ([`DelayLine`]). Everything is allocation-free after construction.
//!
//! Noise figures of [`SensorConfig::thesis_noisy`] are chosen: mocap 0.5 mm and 0.25° (the
//! thesis: "accuracy of less than a millimeter in position and half a degree in orientation"),
//! IMU 0.2° and 0.02 rad/s ("the measured angular velocity \[is\] significantly noisy",
//! §11.2.2); latencies (mocap 10 ms, IMU 3 ms, encoders 5 ms) are chosen as well.

use crate::delay::{DelayLine, Sample, TIME_EPS};
use crate::noise::Gaussian;
use crate::plant::PlantState;
use aerovdc_core::control::MAX_ARM;
use aerovdc_core::error::SimError;

/// Rate and latency of one sensor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorSpec {
    /// Sampling rate (Hz).
    pub rate_hz: f64,
    /// Delay from acquisition to delivery (s).
    pub latency: f64,
}

impl SensorSpec {
    fn validate(&self, what: &str) -> Result<(), SimError> {
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0) {
            return Err(SimError::BadConfig(format!(
                "{what} rate {} Hz must be finite and > 0",
                self.rate_hz
            )));
        }
        if !(self.latency.is_finite() && self.latency >= 0.0) {
            return Err(SimError::BadConfig(format!(
                "{what} latency {} s must be finite and ≥ 0",
                self.latency
            )));
        }
        Ok(())
    }
}

/// Rates, latencies and noise of the whole suite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorConfig {
    pub mocap: SensorSpec,
    /// σ of each mocap position coordinate (m).
    pub mocap_position_sigma: f64,
    /// σ of each mocap Euler angle (rad).
    pub mocap_angle_sigma: f64,
    pub imu: SensorSpec,
    /// σ of each IMU Euler angle (rad).
    pub imu_angle_sigma: f64,
    /// σ of each gyro axis (rad/s).
    pub gyro_sigma: f64,
    pub encoders: SensorSpec,
    /// Encoder counts per revolution (the quantum is 2π/counts; 0 disables quantisation).
    pub encoder_counts: u32,
    /// σ of each joint angle before quantisation (rad).
    pub encoder_sigma: f64,
    /// Seed of the noise streams.
    pub seed: u64,
}

impl SensorConfig {
    /// The thesis' rates, no noise, no latency.
    pub fn ideal() -> Self {
        SensorConfig {
            mocap: SensorSpec {
                rate_hz: 120.0,
                latency: 0.0,
            },
            mocap_position_sigma: 0.0,
            mocap_angle_sigma: 0.0,
            imu: SensorSpec {
                rate_hz: 340.0,
                latency: 0.0,
            },
            imu_angle_sigma: 0.0,
            gyro_sigma: 0.0,
            encoders: SensorSpec {
                rate_hz: 200.0,
                latency: 0.0,
            },
            encoder_counts: 5000,
            encoder_sigma: 0.0,
            seed: 1,
        }
    }

    /// The thesis' rates without noise, with the latencies of the flight runtime's links: the
    /// flight controller's MSP answers are read one 340 Hz cycle after they are asked for, and
    /// the arm MCU's encoder counts and joint torques travel at the arm link's 200 Hz (one
    /// period). What `aerovdc fly` gets from `aerovdc hil`.
    pub fn links() -> Self {
        let mut c = SensorConfig::ideal();
        c.imu.latency = 1.0 / 340.0;
        c.encoders.latency = 1.0 / 200.0;
        c
    }

    /// The thesis' rates with the chosen noise and latencies of the module doc.
    pub fn thesis_noisy() -> Self {
        let mut c = SensorConfig::ideal();
        c.mocap.latency = 0.010;
        c.mocap_position_sigma = 0.0005;
        c.mocap_angle_sigma = 0.25_f64.to_radians();
        c.imu.latency = 0.003;
        c.imu_angle_sigma = 0.2_f64.to_radians();
        c.gyro_sigma = 0.02;
        c.encoders.latency = 0.005;
        c
    }

    fn validate(&self) -> Result<(), SimError> {
        self.mocap.validate("mocap")?;
        self.imu.validate("IMU")?;
        self.encoders.validate("encoder")?;
        let sigmas = [
            self.mocap_position_sigma,
            self.mocap_angle_sigma,
            self.imu_angle_sigma,
            self.gyro_sigma,
            self.encoder_sigma,
        ];
        if !sigmas.iter().all(|s| s.is_finite() && *s >= 0.0) {
            return Err(SimError::BadConfig(format!(
                "noise σ {sigmas:?} must be finite and ≥ 0"
            )));
        }
        Ok(())
    }
}

impl Default for SensorConfig {
    fn default() -> Self {
        SensorConfig::ideal()
    }
}

/// The sampling clock of one sensor: instants `k·T`.
#[derive(Clone, Copy, Debug)]
struct Schedule {
    period: f64,
    slot: u64,
    seq: u64,
}

impl Schedule {
    fn new(rate_hz: f64) -> Self {
        Schedule {
            period: 1.0 / rate_hz,
            slot: 0,
            seq: 0,
        }
    }

    /// When a sample is due at `t`: its sequence number (skipped slots are dropped).
    fn take(&mut self, t: f64) -> Option<u64> {
        if (self.slot as f64) * self.period > t + TIME_EPS {
            return None;
        }
        while (self.slot as f64) * self.period <= t + TIME_EPS {
            self.slot += 1;
        }
        self.seq += 1;
        Some(self.seq - 1)
    }
}

/// Mocap output: position (m) and Euler angles (rad).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MocapReading {
    pub position: [f64; 3],
    pub euler: [f64; 3],
}

/// IMU output: Euler angles (rad) and body angular velocity ω_B0 (rad/s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImuReading {
    pub euler: [f64; 3],
    pub gyro: [f64; 3],
}

/// Encoder output: the first n arm joint angles (rad).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EncoderReading {
    pub joints: [f64; MAX_ARM],
}

/// The OptiTrack motion-capture system.
#[derive(Clone, Debug)]
pub struct Mocap {
    schedule: Schedule,
    line: DelayLine<MocapReading>,
    noise: Gaussian,
    sigma_p: f64,
    sigma_a: f64,
}

impl Mocap {
    fn new(c: &SensorConfig) -> Result<Self, SimError> {
        Ok(Mocap {
            schedule: Schedule::new(c.mocap.rate_hz),
            line: DelayLine::new(
                c.mocap.latency,
                DelayLine::<MocapReading>::capacity_for(c.mocap.latency, c.mocap.rate_hz),
            )?,
            noise: Gaussian::new(c.seed.wrapping_mul(3).wrapping_add(1)),
            sigma_p: c.mocap_position_sigma,
            sigma_a: c.mocap_angle_sigma,
        })
    }

    /// Samples `position`, `euler` if due at `t`, then delivers what is due.
    pub fn poll(&mut self, t: f64, position: &[f64; 3], euler: &[f64; 3]) {
        if let Some(seq) = self.schedule.take(t) {
            let mut r = MocapReading {
                position: *position,
                euler: *euler,
            };
            for x in &mut r.position {
                *x += self.noise.sample(self.sigma_p);
            }
            for x in &mut r.euler {
                *x += self.noise.sample(self.sigma_a);
            }
            self.line.push(Sample {
                time: t,
                seq,
                value: r,
            });
        }
        self.line.release(t);
    }

    /// The newest delivered sample.
    pub fn latest(&self) -> Option<&Sample<MocapReading>> {
        self.line.latest()
    }
}

/// The flight controller's IMU (attitude and gyro).
#[derive(Clone, Debug)]
pub struct Imu {
    schedule: Schedule,
    line: DelayLine<ImuReading>,
    noise: Gaussian,
    sigma_a: f64,
    sigma_g: f64,
}

impl Imu {
    fn new(c: &SensorConfig) -> Result<Self, SimError> {
        Ok(Imu {
            schedule: Schedule::new(c.imu.rate_hz),
            line: DelayLine::new(
                c.imu.latency,
                DelayLine::<ImuReading>::capacity_for(c.imu.latency, c.imu.rate_hz),
            )?,
            noise: Gaussian::new(c.seed.wrapping_mul(3).wrapping_add(2)),
            sigma_a: c.imu_angle_sigma,
            sigma_g: c.gyro_sigma,
        })
    }

    /// Samples `euler`, `omega` (ω_B0 in B0) if due at `t`, then delivers what is due.
    pub fn poll(&mut self, t: f64, euler: &[f64; 3], omega: &[f64; 3]) {
        if let Some(seq) = self.schedule.take(t) {
            let mut r = ImuReading {
                euler: *euler,
                gyro: *omega,
            };
            for x in &mut r.euler {
                *x += self.noise.sample(self.sigma_a);
            }
            for x in &mut r.gyro {
                *x += self.noise.sample(self.sigma_g);
            }
            self.line.push(Sample {
                time: t,
                seq,
                value: r,
            });
        }
        self.line.release(t);
    }

    pub fn latest(&self) -> Option<&Sample<ImuReading>> {
        self.line.latest()
    }
}

/// The arm's incremental encoders.
#[derive(Clone, Debug)]
pub struct Encoders {
    schedule: Schedule,
    line: DelayLine<EncoderReading>,
    noise: Gaussian,
    sigma: f64,
    quantum: f64,
    n: usize,
}

impl Encoders {
    fn new(c: &SensorConfig, n: usize) -> Result<Self, SimError> {
        Ok(Encoders {
            schedule: Schedule::new(c.encoders.rate_hz),
            line: DelayLine::new(
                c.encoders.latency,
                DelayLine::<EncoderReading>::capacity_for(c.encoders.latency, c.encoders.rate_hz),
            )?,
            noise: Gaussian::new(c.seed.wrapping_mul(3).wrapping_add(3)),
            sigma: c.encoder_sigma,
            quantum: if c.encoder_counts == 0 {
                0.0
            } else {
                2.0 * std::f64::consts::PI / c.encoder_counts as f64
            },
            n,
        })
    }

    /// The angle an encoder reports for `q`: `round(q/δ)·δ`, δ = 2π/counts.
    pub fn quantise(&self, q: f64) -> f64 {
        if self.quantum > 0.0 {
            (q / self.quantum).round() * self.quantum
        } else {
            q
        }
    }

    /// Samples the first n entries of `joints` if due at `t`, then delivers what is due.
    pub fn poll(&mut self, t: f64, joints: &[f64]) {
        if let Some(seq) = self.schedule.take(t) {
            let mut r = EncoderReading::default();
            for (d, q) in r.joints.iter_mut().zip(joints).take(self.n) {
                let noisy = *q + self.noise.sample(self.sigma);
                *d = self.quantise(noisy);
            }
            self.line.push(Sample {
                time: t,
                seq,
                value: r,
            });
        }
        self.line.release(t);
    }

    pub fn latest(&self) -> Option<&Sample<EncoderReading>> {
        self.line.latest()
    }
}

/// Every sensor of the testbed.
#[derive(Clone, Debug)]
pub struct SensorSuite {
    pub config: SensorConfig,
    pub mocap: Mocap,
    pub imu: Imu,
    pub encoders: Encoders,
    n_arm: usize,
}

impl SensorSuite {
    /// Sensors for a robot with `n_arm` arm joints.
    pub fn new(config: SensorConfig, n_arm: usize) -> Result<Self, SimError> {
        config.validate()?;
        if n_arm > MAX_ARM {
            return Err(SimError::DimensionMismatch {
                what: "arm joints (at most MAX_ARM)",
                expected: MAX_ARM,
                got: n_arm,
            });
        }
        Ok(SensorSuite {
            config,
            mocap: Mocap::new(&config)?,
            imu: Imu::new(&config)?,
            encoders: Encoders::new(&config, n_arm)?,
            n_arm,
        })
    }

    pub fn n_arm(&self) -> usize {
        self.n_arm
    }

    /// Polls every sensor at `t` on the true state `s` (call after every plant substep).
    pub fn poll<const NJ: usize, const ND: usize>(&mut self, t: f64, s: &PlantState<NJ, ND>) {
        let omega = [s.velocity[3], s.velocity[4], s.velocity[5]];
        self.mocap.poll(t, &s.position, &s.euler);
        self.imu.poll(t, &s.euler, &omega);
        let n = self.n_arm.min(NJ);
        self.encoders.poll(t, &s.joints[..n]);
    }
}
