//! The flight states and their transitions (thesis §10.4; `docs/flight.md` has the tables),
//! as a pure type: [`FailSafe::apply`] maps (state, input) to the next state and nothing else
//! — no clock, no I/O — so every trigger in every state is unit-tested from a table.
//!
//! ```text
//!  Disarmed ──arm──▶ Flying ──mission end, log lost, battery critical──▶ Landing
//!                      │                                                  │
//!                      ├──sensor/arm/tracking/non-finite────────▶ ControlledDescent
//!                      │                                  (Landing too)   │
//!  Landing, ControlledDescent ──touchdown──▶ Landed (disarmed on the ground)
//!  any armed state ──E-stop, FC link lost, guard tripped──▶ MotorStop
//!  ControlledDescent ──non-finite, no attitude source, descent timeout──▶ MotorStop
//! ```
//!
//! Escalation: a trigger never moves the state back up the list
//! Flying → Landing → ControlledDescent → MotorStop; Landed is final except for MotorStop
//! (an E-stop on the ground). Only the first trigger is recorded as the cause. In the air the
//! motors are cut only by the triggers of the MotorStop column: everything else lands.

use serde::Serialize;
use std::fmt;

/// What can end or degrade normal flight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Trigger {
    /// Flight-controller attitude or gyro older than the stream timeout.
    StaleImu,
    StaleMocap,
    /// Encoder samples older than the timeout.
    StaleArm,
    /// Battery voltage older than its timeout.
    StaleBattery,
    FcLinkLost,
    ArmLinkLost,
    /// The arm MCU reported a driver or encoder fault.
    ArmFault,
    /// Mocap roll/pitch and the flight controller's disagree beyond the tolerance.
    AttitudeDisagree,
    TrackingDeviation,
    NonFinite,
    /// Below the critical cell voltage: land now.
    BatteryCritical,
    /// The log writer failed (disk full, I/O error): land, the record is lost.
    LogWriteFailed,
    /// A descent did not reach the ground in time.
    DescentTimeout,
    /// A panic or the watchdog tripped the motor guard.
    GuardTripped,
    EStop,
}

impl Trigger {
    /// Every trigger, for tables and tests.
    pub const ALL: [Trigger; 15] = [
        Trigger::StaleImu,
        Trigger::StaleMocap,
        Trigger::StaleArm,
        Trigger::StaleBattery,
        Trigger::FcLinkLost,
        Trigger::ArmLinkLost,
        Trigger::ArmFault,
        Trigger::AttitudeDisagree,
        Trigger::TrackingDeviation,
        Trigger::NonFinite,
        Trigger::BatteryCritical,
        Trigger::LogWriteFailed,
        Trigger::DescentTimeout,
        Trigger::GuardTripped,
        Trigger::EStop,
    ];

    /// The snake_case name of the logs.
    pub fn name(self) -> &'static str {
        match self {
            Trigger::StaleImu => "stale_imu",
            Trigger::StaleMocap => "stale_mocap",
            Trigger::StaleArm => "stale_arm",
            Trigger::StaleBattery => "stale_battery",
            Trigger::FcLinkLost => "fc_link_lost",
            Trigger::ArmLinkLost => "arm_link_lost",
            Trigger::ArmFault => "arm_fault",
            Trigger::AttitudeDisagree => "attitude_disagree",
            Trigger::TrackingDeviation => "tracking_deviation",
            Trigger::NonFinite => "non_finite",
            Trigger::BatteryCritical => "battery_critical",
            Trigger::LogWriteFailed => "log_write_failed",
            Trigger::DescentTimeout => "descent_timeout",
            Trigger::GuardTripped => "guard_tripped",
            Trigger::EStop => "e_stop",
        }
    }

    fn bit(self) -> u32 {
        1 << (self as u32)
    }
}

/// What a trigger does from Flying (its column in `docs/flight.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reaction {
    Land,
    Descend,
    Stop,
}

/// The reaction to each trigger in flight.
pub fn reaction(t: Trigger, action: FailAction) -> Reaction {
    let r = match t {
        Trigger::EStop | Trigger::FcLinkLost | Trigger::GuardTripped => return Reaction::Stop,
        Trigger::BatteryCritical | Trigger::LogWriteFailed => return Reaction::Land,
        Trigger::DescentTimeout => return Reaction::Stop,
        _ => Reaction::Descend,
    };
    match action {
        FailAction::Descent => r,
        FailAction::Stop => Reaction::Stop,
    }
}

/// The reaction to the descend-class triggers: `fly --failsafe descent|stop`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FailAction {
    Descent,
    Stop,
}

/// The loop's state. Times are ns, CLOCK_MONOTONIC.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FlightState {
    /// Before arming: only stop pulses are sent.
    Disarmed,
    /// The mission (take-off included).
    Flying,
    /// Closed-loop landing on every sensor: the mission ended, or the log or battery asks.
    Landing { since_ns: u64 },
    /// The fail-safe descent: attitude on the flight controller, descent rate from mocap while
    /// fresh (else a thrust schedule), the arm stowed.
    ControlledDescent { since_ns: u64 },
    /// Stop pulses; the flight ends after `fly --stop-hold`.
    MotorStop { since_ns: u64 },
    /// Touchdown detected: disarmed on the ground, stop pulses.
    Landed { since_ns: u64 },
}

impl FlightState {
    /// The CSV code: 0 flying, 1 controlled descent, 2 motor stop, 3 landing, 4 landed,
    /// 5 disarmed.
    pub fn code(&self) -> u8 {
        match self {
            FlightState::Flying => 0,
            FlightState::ControlledDescent { .. } => 1,
            FlightState::MotorStop { .. } => 2,
            FlightState::Landing { .. } => 3,
            FlightState::Landed { .. } => 4,
            FlightState::Disarmed => 5,
        }
    }

    /// Whether the controller flies the aircraft (pulses above stop may be sent).
    pub fn is_armed(&self) -> bool {
        matches!(
            self,
            FlightState::Flying
                | FlightState::Landing { .. }
                | FlightState::ControlledDescent { .. }
        )
    }

    /// The rank of the escalation order (module doc).
    fn rank(&self) -> u8 {
        match self {
            FlightState::Disarmed => 0,
            FlightState::Flying => 1,
            FlightState::Landing { .. } => 2,
            FlightState::ControlledDescent { .. } => 3,
            FlightState::Landed { .. } => 4,
            FlightState::MotorStop { .. } => 5,
        }
    }
}

/// A trigger's numbers, formatted only off the loop (no allocation in flight).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Detail {
    /// What was measured, e.g. "mocap age ms", "position error m", "SIGHUP".
    pub what: &'static str,
    pub value: f64,
    pub limit: f64,
}

impl Detail {
    pub const fn new(what: &'static str, value: f64, limit: f64) -> Self {
        Detail { what, value, limit }
    }
    /// A detail without numbers.
    pub const fn text(what: &'static str) -> Self {
        Detail {
            what,
            value: f64::NAN,
            limit: f64::NAN,
        }
    }
}

impl fmt::Display for Detail {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.value.is_nan() && self.limit.is_nan() {
            write!(f, "{}", self.what)
        } else {
            write!(f, "{} {:.3} > {}", self.what, self.value, self.limit)
        }
    }
}

impl Serialize for Detail {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// The recorded cause.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Cause {
    pub trigger: Trigger,
    pub detail: Detail,
    /// Mission time (s) and monotonic time (ns) of detection.
    pub t: f64,
    pub mono_ns: u64,
    pub cycle: u64,
}

/// An input of the state machine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Input {
    /// The operator's arm command, after the pre-arm checks passed.
    Arm,
    Trigger(Trigger),
    MissionEnd,
    /// The land detector reports landed.
    Touchdown,
}

/// The state machine.
#[derive(Clone, Debug)]
pub struct FailSafe {
    pub state: FlightState,
    pub cause: Option<Cause>,
    action: FailAction,
    /// Triggers reported in the current cycle (bit set; [`FailSafe::begin_cycle`] clears it).
    active: u32,
}

impl FailSafe {
    pub fn new(action: FailAction) -> Self {
        FailSafe {
            state: FlightState::Disarmed,
            cause: None,
            action,
            active: 0,
        }
    }

    /// A new cycle: the triggers of the last one are forgotten.
    pub fn begin_cycle(&mut self) {
        self.active = 0;
    }

    /// Whether `t` has been reported in this cycle.
    pub fn active(&self, t: Trigger) -> bool {
        self.active & t.bit() != 0
    }

    /// The state after `input` in `state` (the transition table; pure).
    pub fn next(&self, input: Input, now: u64) -> FlightState {
        use FlightState::*;
        let s = self.state;
        let to = |target: FlightState| if target.rank() > s.rank() { target } else { s };
        match (s, input) {
            (Disarmed, Input::Arm) => Flying,
            (Disarmed, Input::Trigger(Trigger::EStop)) => MotorStop { since_ns: now },
            (Disarmed, _) => Disarmed,
            (Flying, Input::MissionEnd) => Landing { since_ns: now },
            (Landing { .. } | ControlledDescent { .. }, Input::Touchdown) => {
                Landed { since_ns: now }
            }
            (_, Input::Arm | Input::MissionEnd | Input::Touchdown) => s,
            (Landed { .. }, Input::Trigger(t)) => match t {
                Trigger::EStop | Trigger::GuardTripped => MotorStop { since_ns: now },
                _ => s,
            },
            (MotorStop { .. }, _) => s,
            (ControlledDescent { .. }, Input::Trigger(t)) => {
                // Attitude is held on the flight controller's, else on mocap's: with both
                // stale in the same cycle there is nothing left to hold it on.
                let lost = |x: Trigger| t == x || self.active(x);
                let no_attitude = lost(Trigger::StaleImu) && lost(Trigger::StaleMocap);
                if no_attitude || t == Trigger::NonFinite {
                    MotorStop { since_ns: now }
                } else {
                    match reaction(t, self.action) {
                        Reaction::Stop => MotorStop { since_ns: now },
                        _ => s,
                    }
                }
            }
            (Flying | Landing { .. }, Input::Trigger(t)) => match reaction(t, self.action) {
                Reaction::Stop => MotorStop { since_ns: now },
                Reaction::Descend => to(ControlledDescent { since_ns: now }),
                Reaction::Land => to(Landing { since_ns: now }),
            },
        }
    }

    /// Applies `input`; returns true when the state changed. A trigger is recorded as the
    /// cause when it is the first.
    pub fn apply(&mut self, input: Input, detail: Detail, t: f64, now: u64, cycle: u64) -> bool {
        let next = self.next(input, now);
        if let Input::Trigger(trigger) = input {
            self.active |= trigger.bit();
            if self.cause.is_none() && self.state != FlightState::Disarmed {
                self.cause = Some(Cause {
                    trigger,
                    detail,
                    t,
                    mono_ns: now,
                    cycle,
                });
            }
        }
        let changed = std::mem::discriminant(&next) != std::mem::discriminant(&self.state);
        self.state = next;
        changed
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use FlightState::*;

    const T: u64 = 7;

    fn machine(state: FlightState, action: FailAction) -> FailSafe {
        let mut f = FailSafe::new(action);
        f.state = state;
        f
    }

    fn states() -> [FlightState; 6] {
        [
            Disarmed,
            Flying,
            Landing { since_ns: 1 },
            ControlledDescent { since_ns: 1 },
            MotorStop { since_ns: 1 },
            Landed { since_ns: 1 },
        ]
    }

    /// The escalation table of `docs/flight.md`, row by row: (trigger, from Flying, from
    /// Landing, from ControlledDescent, from Landed). Disarmed stays Disarmed except E-stop;
    /// MotorStop is final.
    #[test]
    fn every_trigger_in_every_state_follows_the_table() {
        let stop = MotorStop { since_ns: T };
        let descent = ControlledDescent { since_ns: T };
        let land = Landing { since_ns: T };
        let (landing, desc, landed) = (
            Landing { since_ns: 1 },
            ControlledDescent { since_ns: 1 },
            Landed { since_ns: 1 },
        );
        use Trigger::*;
        #[rustfmt::skip]
        let table: [(Trigger, FlightState, FlightState, FlightState, FlightState); 15] = [
            (StaleImu,          descent, descent, desc, landed),
            (StaleMocap,        descent, descent, desc, landed),
            (StaleArm,          descent, descent, desc, landed),
            (StaleBattery,      descent, descent, desc, landed),
            (FcLinkLost,        stop,    stop,    stop, landed),
            (ArmLinkLost,       descent, descent, desc, landed),
            (ArmFault,          descent, descent, desc, landed),
            (AttitudeDisagree,  descent, descent, desc, landed),
            (TrackingDeviation, descent, descent, desc, landed),
            (NonFinite,         descent, descent, stop, landed),
            (BatteryCritical,   land,    landing, desc, landed),
            (LogWriteFailed,    land,    landing, desc, landed),
            (DescentTimeout,    stop,    stop,    stop, landed),
            (GuardTripped,      stop,    stop,    stop, stop),
            (EStop,             stop,    stop,    stop, stop),
        ];
        assert_eq!(table.len(), Trigger::ALL.len());
        for (trigger, flying, from_landing, from_descent, from_landed) in table {
            let input = Input::Trigger(trigger);
            let f = |s| machine(s, FailAction::Descent).next(input, T);
            assert_eq!(f(Flying), flying, "{trigger:?} in Flying");
            assert_eq!(f(landing), from_landing, "{trigger:?} in Landing");
            assert_eq!(f(desc), from_descent, "{trigger:?} in ControlledDescent");
            assert_eq!(f(landed), from_landed, "{trigger:?} in Landed");
            assert_eq!(f(MotorStop { since_ns: 1 }), MotorStop { since_ns: 1 });
            let disarmed = if trigger == EStop { stop } else { Disarmed };
            assert_eq!(f(Disarmed), disarmed, "{trigger:?} in Disarmed");
            // --failsafe stop: every descend-class trigger stops instead.
            let g = machine(Flying, FailAction::Stop).next(input, T);
            let want = match reaction(trigger, FailAction::Descent) {
                Reaction::Land => land,
                _ => stop,
            };
            assert_eq!(g, want, "{trigger:?} with --failsafe stop");
        }
    }

    #[test]
    fn the_other_inputs_follow_the_table() {
        for s in states() {
            let f = machine(s, FailAction::Descent);
            let armed = if s == Disarmed { Flying } else { s };
            assert_eq!(f.next(Input::Arm, T), armed, "arm in {s:?}");
            let end = if s == Flying {
                Landing { since_ns: T }
            } else {
                s
            };
            assert_eq!(f.next(Input::MissionEnd, T), end, "mission end in {s:?}");
            let down = match s {
                Landing { .. } | ControlledDescent { .. } => Landed { since_ns: T },
                _ => s,
            };
            assert_eq!(f.next(Input::Touchdown, T), down, "touchdown in {s:?}");
        }
    }

    #[test]
    fn a_descent_without_any_attitude_source_in_one_cycle_stops_and_the_first_cause_is_kept() {
        let mut f = machine(Flying, FailAction::Descent);
        let d = Detail::text("x");
        assert!(f.apply(Input::Trigger(Trigger::StaleMocap), d, 1.0, 10, 1));
        assert!(matches!(f.state, ControlledDescent { .. }));
        f.begin_cycle();
        assert!(!f.apply(Input::Trigger(Trigger::StaleImu), d, 1.1, 11, 2));
        f.begin_cycle();
        assert!(!f.apply(Input::Trigger(Trigger::StaleMocap), d, 1.2, 12, 3));
        assert!(!f.apply(Input::Trigger(Trigger::StaleArm), d, 1.2, 12, 3));
        assert!(f.apply(Input::Trigger(Trigger::StaleImu), d, 1.2, 12, 3));
        assert!(matches!(f.state, MotorStop { .. }));
        assert_eq!(f.cause.unwrap().trigger, Trigger::StaleMocap);
    }

    #[test]
    fn details_format_off_the_loop() {
        assert_eq!(
            Detail::new("mocap age ms", 120.0, 100.0).to_string(),
            "mocap age ms 120.000 > 100"
        );
        assert_eq!(Detail::text("SIGHUP").to_string(), "SIGHUP");
    }
}
