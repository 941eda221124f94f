//! The fail-safe states of the flight loop (thesis §10.4; `docs/flight.md` has the table).
//!
//! ```text
//!   Normal ──(stale sensor, tracking deviation, non-finite command, arm link lost)──▶ action
//!   Normal ──(flight-controller link lost, E-stop)──────────────────────────────────▶ MotorStop
//!   ControlledDescent ──(descent time over, or any further trigger)─────────────────▶ MotorStop
//! ```
//!
//! `action` is [`FailAction::Descent`] (default) or [`FailAction::Stop`]. In ControlledDescent
//! every rotor gets the same fixed thrust, slightly below hover, for a configured time; in
//! MotorStop the minimum pulse is sent. Only the first trigger is recorded as the cause.

use serde::Serialize;

/// What ends normal flight.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Trigger {
    StaleImu,
    StaleMocap,
    StaleArm,
    FcLinkLost,
    ArmLinkLost,
    TrackingDeviation,
    NonFinite,
    EStop,
}

impl Trigger {
    /// Triggers after which descending is impossible or unwanted.
    fn forces_stop(&self) -> bool {
        matches!(self, Trigger::FcLinkLost | Trigger::EStop)
    }
}

/// The reaction to a trigger that does not force a stop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FailAction {
    Descent,
    Stop,
}

/// The loop's state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FlightState {
    Normal,
    /// Since this time (ns, CLOCK_MONOTONIC).
    ControlledDescent {
        since_ns: u64,
    },
    MotorStop {
        since_ns: u64,
    },
}

impl FlightState {
    /// The CSV code: 0 normal, 1 descent, 2 stop.
    pub fn code(&self) -> u8 {
        match self {
            FlightState::Normal => 0,
            FlightState::ControlledDescent { .. } => 1,
            FlightState::MotorStop { .. } => 2,
        }
    }
}

/// The recorded cause.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cause {
    pub trigger: Trigger,
    pub detail: String,
    /// Mission time (s) and monotonic time (ns) of detection.
    pub t: f64,
    pub mono_ns: u64,
    pub cycle: u64,
}

/// The state machine.
#[derive(Clone, Debug)]
pub struct FailSafe {
    pub state: FlightState,
    pub cause: Option<Cause>,
    action: FailAction,
    descent_ns: u64,
}

impl FailSafe {
    pub fn new(action: FailAction, descent_s: f64) -> Self {
        FailSafe {
            state: FlightState::Normal,
            cause: None,
            action,
            descent_ns: (descent_s.max(0.0) * 1e9) as u64,
        }
    }

    /// Reports a trigger; returns true when the state changed.
    pub fn trigger(
        &mut self,
        trigger: Trigger,
        detail: String,
        t: f64,
        now: u64,
        cycle: u64,
    ) -> bool {
        let next = if trigger.forces_stop() || self.action == FailAction::Stop {
            FlightState::MotorStop { since_ns: now }
        } else {
            FlightState::ControlledDescent { since_ns: now }
        };
        let changed = matches!(
            (self.state, next),
            (FlightState::Normal, _)
                | (
                    FlightState::ControlledDescent { .. },
                    FlightState::MotorStop { .. }
                )
        );
        if self.cause.is_none() {
            self.cause = Some(Cause {
                trigger,
                detail,
                t,
                mono_ns: now,
                cycle,
            });
        }
        if changed {
            self.state = next;
        }
        changed
    }

    /// Advances a descent into MotorStop when its time is over.
    pub fn tick(&mut self, now: u64) {
        if let FlightState::ControlledDescent { since_ns } = self.state {
            if now.saturating_sub(since_ns) >= self.descent_ns {
                self.state = FlightState::MotorStop { since_ns: now };
            }
        }
    }
}
