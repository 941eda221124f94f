//! The closed loop of §10.3 in simulation: at the control rate (340 Hz, the IMU rate the
//! thesis' main thread runs at) the estimate is formed, the mission gives the references, the
//! controller its command, and a caller-supplied actuation stage (allocation, thrust → PWM,
//! rotor-torque → PWM; `runtime/src/actuation/` or a test's own) turns it into the plant input,
//! which the [`Simulator`] holds for one period while the sensors are polled after every
//! substep.

use crate::estimator::{perfect_measurement, Estimator, EstimatorConfig};
use crate::plant::{Electrical, PlantInput, PlantState};
use crate::robot::Robot;
use crate::sensors::{SensorConfig, SensorSuite};
use crate::simulator::Simulator;
use aerovdc_core::control::{Command, Controller, Desired, Internals, Measured, MAX_ROTORS};
use aerovdc_core::error::SimError;
use aerovdc_core::missions::Mission;

/// Where the controller's measurement comes from.
#[derive(Clone, Debug)]
pub enum Feedback {
    /// The true state (noise off, latency 0: the acceptance tests).
    Perfect,
    /// Sensors and the velocity estimator of §10.3.
    Estimated {
        sensors: Box<SensorSuite>,
        estimator: Box<Estimator>,
    },
}

impl Feedback {
    /// Sensors configured as `sensors` and an estimator configured as `estimator`, for a robot
    /// with `n_arm` joints and `n_rotors` rotors, starting from the true state `initial`.
    pub fn estimated<const NJ: usize, const ND: usize>(
        sensors: SensorConfig,
        estimator: EstimatorConfig,
        n_arm: usize,
        n_rotors: usize,
        initial: &PlantState<NJ, ND>,
    ) -> Result<Self, SimError> {
        let suite = SensorSuite::new(sensors, n_arm)?;
        let est = Estimator::new(
            estimator,
            &sensors,
            n_arm,
            n_rotors,
            &perfect_measurement(initial),
        )?;
        Ok(Feedback::Estimated {
            sensors: Box::new(suite),
            estimator: Box::new(est),
        })
    }
}

/// One control cycle, for logs and plots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopRecord<'a> {
    pub t: f64,
    /// The true state as a measurement.
    pub truth: Measured,
    /// What the controller saw.
    pub measured: Measured,
    pub desired: Desired,
    pub command: Command,
    pub input: PlantInput,
    /// The electrical operating point at the start of the hold interval.
    pub electrical: Electrical,
    /// Ages (ms) of the newest IMU, mocap and encoder samples the controller saw (0 with
    /// perfect feedback, NaN before a stream's first sample): `fly`'s `*_age_ms`.
    pub ages_ms: [f64; 3],
    /// The controller's internals after its step ([`Controller::internals`]; borrowed: they
    /// are kilobytes, filled in place every cycle).
    pub internals: &'a Internals,
}

/// Rate and length of a closed-loop run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosedLoop {
    /// Control rate (Hz).
    pub control_rate_hz: f64,
    /// Simulated time (s).
    pub duration: f64,
}

impl ClosedLoop {
    /// 340 Hz (§10.3.3) for the whole mission.
    pub fn for_mission(mission: &Mission) -> Self {
        ClosedLoop {
            control_rate_hz: 340.0,
            duration: mission.duration(),
        }
    }

    /// Runs the loop from the simulator's current time; schedules the mission's grasp. `actuate`
    /// gets the command, the measurement and the last battery voltage (ESC telemetry) and returns
    /// the plant input; `log` sees every cycle.
    #[allow(clippy::too_many_arguments)]
    pub fn run<R, C, const NJ: usize, const ND: usize>(
        &self,
        sim: &mut Simulator<R, NJ, ND>,
        controller: &mut C,
        mission: &Mission,
        feedback: &mut Feedback,
        mut actuate: impl FnMut(&Command, &Measured, f64) -> Result<PlantInput, SimError>,
        mut log: impl FnMut(&LoopRecord<'_>),
    ) -> Result<(), SimError>
    where
        R: Robot<NJ, ND>,
        C: Controller + ?Sized,
    {
        if !(self.control_rate_hz.is_finite() && self.control_rate_hz > 0.0) {
            return Err(SimError::BadConfig(format!(
                "control rate {} Hz must be finite and > 0",
                self.control_rate_hz
            )));
        }
        if !(self.duration.is_finite() && self.duration >= 0.0) {
            return Err(SimError::BadStep(self.duration));
        }
        let dt = 1.0 / self.control_rate_hz;
        let steps = (self.duration * self.control_rate_hz).round() as u64;
        if let (Some(t), Some(m)) = (mission.grasp_time(), mission.object_mass()) {
            let object = crate::HeldObject {
                mass: m,
                radius: mission.object_radius(),
            };
            sim.schedule_grasp(t, object)?;
        }
        if let Some(t) = mission.release_time() {
            sim.schedule_release(t)?;
        }
        let n_arm = sim.plant().model().n_arm();
        let n_rot = sim.plant().model().n_rotors().min(MAX_ROTORS);
        if let Feedback::Estimated { sensors, .. } = feedback {
            sensors.poll(sim.time(), sim.state());
        }
        let mut measured = measure(sim, feedback, n_arm, n_rot)?;
        controller.reset(&measured);
        let mut v_batt = sim
            .plant()
            .battery()
            .open_circuit_voltage(sim.plant().battery().soc(sim.state().charge_drawn));
        let mut internals = Internals::default();
        for k in 0..steps {
            if k > 0 {
                measured = measure(sim, feedback, n_arm, n_rot)?;
            }
            let t = sim.time();
            let desired = mission.desired_with_feedback(t, &measured)?;
            let command = controller.step(t, dt, &measured, &desired)?;
            if !command.is_finite() {
                return Err(SimError::NonFinite("controller command"));
            }
            let input = actuate(&command, &measured, v_batt)?;
            let electrical = sim.plant().electrical(sim.state(), &input)?;
            v_batt = electrical.battery_voltage;
            controller.internals(&mut internals);
            log(&LoopRecord {
                t,
                ages_ms: sample_ages(feedback, t),
                internals: &internals,
                truth: perfect_measurement(sim.state()),
                measured,
                desired,
                command,
                input,
                electrical,
            });
            match feedback {
                Feedback::Perfect => sim.advance(&input, dt, |_, _| {})?,
                Feedback::Estimated { sensors, .. } => {
                    sim.advance(&input, dt, |t, s| sensors.poll(t, s))?
                }
            }
        }
        Ok(())
    }
}

/// [`LoopRecord::ages_ms`] at time `t`.
fn sample_ages(feedback: &Feedback, t: f64) -> [f64; 3] {
    match feedback {
        Feedback::Perfect => [0.0; 3],
        Feedback::Estimated { sensors, .. } => {
            let age = |time: Option<f64>| time.map_or(f64::NAN, |s| (t - s) * 1e3);
            [
                age(sensors.imu.latest().map(|s| s.time)),
                age(sensors.mocap.latest().map(|s| s.time)),
                age(sensors.encoders.latest().map(|s| s.time)),
            ]
        }
    }
}

fn measure<R: Robot<NJ, ND>, const NJ: usize, const ND: usize>(
    sim: &Simulator<R, NJ, ND>,
    feedback: &mut Feedback,
    n_arm: usize,
    n_rot: usize,
) -> Result<Measured, SimError> {
    let s = sim.state();
    match feedback {
        Feedback::Perfect => Ok(perfect_measurement(s)),
        Feedback::Estimated { sensors, estimator } => {
            let mut angles = [0.0; MAX_ROTORS];
            let mut speeds = [0.0; MAX_ROTORS];
            for j in 0..n_rot {
                angles[j] = s.joints[n_arm + j];
                speeds[j] = s.velocity[6 + n_arm + j];
            }
            estimator.update(sensors, &angles[..n_rot], &speeds[..n_rot])
        }
    }
}
