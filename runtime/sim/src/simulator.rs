//! Fixed-step integration of the [`Plant`] behind a zero-order hold.
//!
//! A controller runs at its own rate (§10.3.3: 340 Hz); between two updates its command is held
//! and [`Simulator::advance`] integrates the plant with RK4 in equal substeps no longer than
//! `max_step` (default 1/2000 s, so ≥ 2 kHz; a 340 Hz control period is split into 6 substeps
//! of 0.49 ms). A scheduled grasp ([`Simulator::schedule_grasp`]) splits the substep it falls in
//! so that the object attaches at exactly its time.

use crate::plant::{HeldObject, Plant, PlantInput, PlantState};
use crate::robot::Robot;
use aerovdc_core::error::SimError;

/// Default longest substep (s): 2 kHz.
pub const DEFAULT_MAX_STEP: f64 = 1.0 / 2000.0;

/// The plant, its state and the simulation clock.
#[derive(Clone, Debug)]
pub struct Simulator<R, const NJ: usize, const ND: usize> {
    plant: Plant<R, NJ, ND>,
    state: PlantState<NJ, ND>,
    time: f64,
    max_step: f64,
    /// (time, object) of a pending grasp.
    grasp: Option<(f64, HeldObject)>,
    /// Time of a pending release.
    release: Option<f64>,
}

impl<R: Robot<NJ, ND>, const NJ: usize, const ND: usize> Simulator<R, NJ, ND> {
    /// Starts at t = 0 in `initial`, with substeps of at most [`DEFAULT_MAX_STEP`].
    pub fn new(plant: Plant<R, NJ, ND>, initial: PlantState<NJ, ND>) -> Result<Self, SimError> {
        if !initial.is_finite() {
            return Err(SimError::NonFinite("initial state"));
        }
        Ok(Simulator {
            plant,
            state: initial,
            time: 0.0,
            max_step: DEFAULT_MAX_STEP,
            grasp: None,
            release: None,
        })
    }

    /// Sets the longest substep (s).
    pub fn with_max_step(mut self, max_step: f64) -> Result<Self, SimError> {
        if !(max_step.is_finite() && max_step > 0.0) {
            return Err(SimError::BadStep(max_step));
        }
        self.max_step = max_step;
        Ok(self)
    }

    /// At `time` `object` (at rest) attaches to the end-effector frame.
    pub fn schedule_grasp(&mut self, time: f64, object: HeldObject) -> Result<(), SimError> {
        let HeldObject { mass, radius } = object;
        let finite = time.is_finite() && mass.is_finite() && radius.is_finite();
        if !(finite && mass > 0.0 && radius >= 0.0) {
            return Err(SimError::BadConfig(format!(
                "grasp at t = {time} s of {mass} kg, radius {radius} m: all must be finite, \
                 mass > 0, radius ≥ 0"
            )));
        }
        self.grasp = Some((time, object));
        Ok(())
    }

    /// Lets go of the held object at `time` (it keeps its momentum; the robot's 𝒱 is
    /// continuous), splitting the substep it falls in as a grasp does.
    pub fn schedule_release(&mut self, time: f64) -> Result<(), SimError> {
        if !time.is_finite() {
            return Err(SimError::BadConfig(format!(
                "release at t = {time} s must be finite"
            )));
        }
        self.release = Some(time);
        Ok(())
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn state(&self) -> &PlantState<NJ, ND> {
        &self.state
    }

    pub fn plant(&self) -> &Plant<R, NJ, ND> {
        &self.plant
    }

    pub fn max_step(&self) -> f64 {
        self.max_step
    }

    /// Integrates for `duration` seconds with `input` held, calling `observe(t, state)` after
    /// every substep (sensors, logs). On error the state is left at the last good substep.
    pub fn advance(
        &mut self,
        input: &PlantInput,
        duration: f64,
        mut observe: impl FnMut(f64, &PlantState<NJ, ND>),
    ) -> Result<(), SimError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(SimError::BadStep(duration));
        }
        let n = (duration / self.max_step - 1e-9).ceil().max(1.0) as usize;
        let h = duration / n as f64;
        let t0 = self.time;
        for k in 0..n {
            let t_end = t0 + (k + 1) as f64 * h;
            if let Some((tg, object)) = self.grasp {
                if tg <= self.time {
                    self.attach(object)?;
                } else if tg < t_end {
                    self.state = self.plant.rk4_step(&self.state, input, tg - self.time)?;
                    self.time = tg;
                    self.attach(object)?;
                }
            }
            if let Some(tr) = self.release.filter(|_| self.grasp.is_none()) {
                if tr < t_end {
                    if tr > self.time {
                        self.state = self.plant.rk4_step(&self.state, input, tr - self.time)?;
                        self.time = tr;
                    }
                    self.release = None;
                    self.plant.release();
                }
            }
            self.state = self.plant.rk4_step(&self.state, input, t_end - self.time)?;
            self.time = t_end;
            observe(self.time, &self.state);
        }
        Ok(())
    }

    fn attach(&mut self, object: HeldObject) -> Result<(), SimError> {
        self.grasp = None;
        self.plant.grasp(&mut self.state, object)
    }
}
