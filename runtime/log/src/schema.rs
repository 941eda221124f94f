//! The columns of a log: one [`Row`] per control cycle, the same for `sim` and `fly`, and the
//! one walk ([`walk`]) that names each column, gives its unit and topic, and reads its value.
//! The CSV header, the CSV lines, the MCAP channels and the table of `docs/logs.md` are all
//! this walk, so they cannot disagree.
//!
//! Coordinates are the thesis' (§3.1): ᴵP_B0 in the inertial frame I (z up), Z-Y-X Euler angles
//! E = [roll, pitch, yaw] (3.15), the twist 𝒱 of B0 in B0 (3.10), joint positions q_m.

// Index loops over parallel arrays (names, units, measured, desired) read more clearly here.
#![allow(clippy::needless_range_loop)]

use aerovdc_core::control::{Internals, MAX_ARM, MAX_ROTORS, N_THETA};
use aerovdc_core::vdc::task::wrap;
use std::fmt;

/// The version of the column list: raised whenever a column is renamed, removed, reordered or
/// changes its meaning or unit (adding columns at the end raises it too).
pub const SCHEMA_VERSION: u32 = 1;

/// One control cycle, by value: fixed size and `Copy`, so the flight loop queues it without
/// allocating. Entries past the robot's n, m are ignored.
#[derive(Clone, Copy, Debug)]
pub struct Row {
    pub cycle: u64,
    /// Time since the start of the mission (sim) or since arming (fly) (s).
    pub t: f64,
    /// CLOCK_MONOTONIC at the cycle's start (fly); `t` in ns (sim).
    pub mono_ns: u64,
    /// The fail-safe state code (`docs/flight.md`): 0 flying … 5 disarmed.
    pub state: u8,
    pub lateness_us: f64,
    pub compute_us: f64,
    /// [x, y, z, roll, pitch, yaw]: ᴵP_B0 (m) and E (rad), measured and desired.
    pub base: [f64; 6],
    pub base_d: [f64; 6],
    /// v_B0, ω_B0 in B0 (m/s, rad/s).
    pub twist: [f64; 6],
    pub joints: [f64; MAX_ARM],
    pub joints_d: [f64; MAX_ARM],
    pub joint_rates: [f64; MAX_ARM],
    /// ᴵP_B(n+1) of the measured and of the desired base and joints (m); [`crate::Kinematics`]
    /// fills them.
    pub ee: [f64; 3],
    pub ee_d: [f64; 3],
    /// F_B0 = [f; m] in B0 (6.19) (N, N·m): zero for the rotor-torque forms.
    pub wrench: [f64; 6],
    /// Commanded rotor thrusts (N); [`crate::Kinematics`] fills them.
    pub thrusts: [f64; MAX_ROTORS],
    /// ESC pulses sent (µs).
    pub pulses: [f64; MAX_ROTORS],
    /// τ_m (N·m or N), τ_p (N·m) of (6.19), (8.5).
    pub joint_torques: [f64; MAX_ARM],
    pub rotor_torques: [f64; MAX_ROTORS],
    /// Rotor speeds: sim the true ones, fly the ESC model's estimate (rad/s, spin sense).
    pub rotor_speeds: [f64; MAX_ROTORS],
    /// The required rotor speeds q̇_p^(r) of the rotor-dynamics forms (Ch. 8) (rad/s).
    pub rotor_speeds_r: [f64; MAX_ROTORS],
    pub vbat: f64,
    pub internals: Internals,
    /// Ages of the newest IMU, mocap and encoder samples (ms).
    pub ages_ms: [f64; 3],
}

impl Default for Row {
    fn default() -> Self {
        Row {
            cycle: 0,
            t: 0.0,
            mono_ns: 0,
            state: 0,
            lateness_us: 0.0,
            compute_us: 0.0,
            base: [0.0; 6],
            base_d: [0.0; 6],
            twist: [0.0; 6],
            joints: [0.0; MAX_ARM],
            joints_d: [0.0; MAX_ARM],
            joint_rates: [0.0; MAX_ARM],
            ee: [f64::NAN; 3],
            ee_d: [f64::NAN; 3],
            wrench: [0.0; 6],
            thrusts: [f64::NAN; MAX_ROTORS],
            pulses: [0.0; MAX_ROTORS],
            joint_torques: [0.0; MAX_ARM],
            rotor_torques: [0.0; MAX_ROTORS],
            rotor_speeds: [0.0; MAX_ROTORS],
            rotor_speeds_r: [0.0; MAX_ROTORS],
            vbat: 0.0,
            internals: Internals::default(),
            ages_ms: [0.0; 3],
        }
    }
}

/// One cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Int(u64),
    Real(f64),
}

impl Value {
    pub fn as_f64(self) -> f64 {
        match self {
            Value::Int(i) => i as f64,
            Value::Real(x) => x,
        }
    }
}

impl fmt::Display for Value {
    /// Integers as such, reals in Rust's shortest round-trip form (`NaN`, `inf` as Rust prints
    /// them): parsing a cell gives back the very bits logged.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Int(i) => write!(f, "{i}"),
            Value::Real(x) => write!(f, "{x}"),
        }
    }
}

/// The MCAP topic a column is published on (`docs/logs.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Topic {
    Time,
    State,
    Reference,
    Error,
    Command,
    Internals,
    Failsafe,
    Sensors,
}

impl Topic {
    pub const ALL: [Topic; 8] = [
        Topic::Time,
        Topic::State,
        Topic::Reference,
        Topic::Error,
        Topic::Command,
        Topic::Internals,
        Topic::Failsafe,
        Topic::Sensors,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Topic::Time => "/time",
            Topic::State => "/state",
            Topic::Reference => "/reference",
            Topic::Error => "/error",
            Topic::Command => "/command",
            Topic::Internals => "/internals",
            Topic::Failsafe => "/failsafe",
            Topic::Sensors => "/sensors",
        }
    }
}

/// The sizes that decide the columns: n arm joints, m rotors (N_b = n + m + 2 bodies).
/// [`Layout::symbolic`] names each indexed group once, with placeholders (the docs' table).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    pub n_arm: usize,
    pub n_rotors: usize,
    symbolic: bool,
}

impl Layout {
    pub fn new(n_arm: usize, n_rotors: usize) -> Self {
        Layout {
            n_arm: n_arm.min(MAX_ARM),
            n_rotors: n_rotors.min(MAX_ROTORS),
            symbolic: false,
        }
    }

    /// One column per group, `J` for a joint, `I` for a rotor, `<body>` and `<p>` for θ̂.
    pub fn symbolic() -> Self {
        Layout {
            n_arm: 1,
            n_rotors: 1,
            symbolic: true,
        }
    }

    pub fn n_bodies(&self) -> usize {
        self.n_arm + self.n_rotors + 2
    }

    /// Label of body `b` in the order of [`Internals::theta`]: B0, B1..Bn, B(n+1), P1..Pm.
    pub fn body_label(&self, b: usize) -> String {
        if self.symbolic {
            "<body>".into()
        } else if b <= self.n_arm + 1 {
            format!("B{b}")
        } else {
            format!("P{}", b - self.n_arm - 1)
        }
    }
}

/// Names of the 13 entries of θ (3.22), `aerovdc_model::Inertia::theta`'s order.
pub const THETA_NAMES: [&str; N_THETA] = [
    "m", "mrx", "mry", "mrz", "mrxx", "mryy", "mrzz", "ixy", "ixz", "iyz", "icxx", "icyy", "iczz",
];

/// A 1-based index in a column name, or its placeholder.
struct Idx(usize, &'static str, bool);

impl fmt::Display for Idx {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.2 {
            f.write_str(self.1)
        } else {
            write!(f, "{}", self.0 + 1)
        }
    }
}

/// What [`walk`] reports for every column, in order.
pub trait Sink {
    fn column(
        &mut self,
        topic: Topic,
        name: fmt::Arguments<'_>,
        unit: &'static str,
        doc: &'static str,
        value: Value,
    );
}

const BASE: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];
const BASE_UNITS: [&str; 6] = ["m", "m", "m", "rad", "rad", "rad"];
const TWIST: [&str; 6] = ["vx", "vy", "vz", "wx", "wy", "wz"];
const TWIST_UNITS: [&str; 6] = ["m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"];
const WRENCH: [&str; 6] = ["fx", "fy", "fz", "mx", "my", "mz"];
const WRENCH_UNITS: [&str; 6] = ["N", "N", "N", "N·m", "N·m", "N·m"];
const XYZ: [&str; 3] = ["x", "y", "z"];

/// Every column of `row` for `layout`, in the CSV's order. `cycle, t, mono_ns, state` come
/// first (`fly`'s tests read them by position).
pub fn walk(l: &Layout, r: &Row, s: &mut dyn Sink) {
    use Topic::*;
    use Value::{Int, Real};
    let sym = l.symbolic;
    let j_ = |j| Idx(j, "J", sym);
    let i_ = |i| Idx(i, "I", sym);
    s.column(
        Time,
        format_args!("cycle"),
        "",
        "control cycle, from 0",
        Int(r.cycle),
    );
    s.column(
        Time,
        format_args!("t"),
        "s",
        "time since the mission start (sim) or arming (fly)",
        Real(r.t),
    );
    s.column(
        Time,
        format_args!("mono_ns"),
        "ns",
        "CLOCK_MONOTONIC at the cycle start (fly); t in ns (sim)",
        Int(r.mono_ns),
    );
    s.column(Failsafe, format_args!("state"), "", "fail-safe state: 0 flying, 1 controlled descent, 2 motor stop, 3 landing, 4 landed, 5 disarmed", Int(u64::from(r.state)));
    s.column(
        Time,
        format_args!("lateness_us"),
        "µs",
        "wake-up lateness of the cycle (fly; 0 in sim)",
        Real(r.lateness_us),
    );
    s.column(
        Time,
        format_args!("compute_us"),
        "µs",
        "compute time of the cycle (fly; 0 in sim)",
        Real(r.compute_us),
    );
    for k in 0..6 {
        let (a, u) = (BASE[k], BASE_UNITS[k]);
        s.column(
            State,
            format_args!("{a}"),
            u,
            "base position ᴵP_B0 / Euler angle E (3.15), measured",
            Real(r.base[k]),
        );
        s.column(
            Reference,
            format_args!("{a}_d"),
            u,
            "its reference",
            Real(r.base_d[k]),
        );
        let e = r.base[k] - r.base_d[k];
        let e = if k >= 3 { wrap(e) } else { e };
        s.column(
            Error,
            format_args!("{a}_e"),
            u,
            "measured − reference (angles wrapped to (−π, π])",
            Real(e),
        );
    }
    for k in 0..6 {
        s.column(
            State,
            format_args!("{}", TWIST[k]),
            TWIST_UNITS[k],
            "twist of B0 in B0: v_B0, ω_B0 (3.10)",
            Real(r.twist[k]),
        );
    }
    for j in 0..l.n_arm {
        s.column(
            State,
            format_args!("q{}", j_(j)),
            "rad",
            "arm joint J, measured",
            Real(r.joints[j]),
        );
        s.column(
            Reference,
            format_args!("q{}_d", j_(j)),
            "rad",
            "its reference",
            Real(r.joints_d[j]),
        );
        s.column(
            Error,
            format_args!("q{}_e", j_(j)),
            "rad",
            "measured − reference",
            Real(r.joints[j] - r.joints_d[j]),
        );
        s.column(
            State,
            format_args!("q{}_dot", j_(j)),
            "rad/s",
            "joint rate, measured or estimated",
            Real(r.joint_rates[j]),
        );
    }
    for k in 0..3 {
        s.column(
            State,
            format_args!("ee_{}", XYZ[k]),
            "m",
            "end-effector position ᴵP_B(n+1), forward kinematics of the measured state",
            Real(r.ee[k]),
        );
    }
    for k in 0..3 {
        s.column(
            Reference,
            format_args!("ee_{}_d", XYZ[k]),
            "m",
            "forward kinematics of the base and joint references",
            Real(r.ee_d[k]),
        );
    }
    let ee_e = (0..3)
        .map(|k| (r.ee[k] - r.ee_d[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    s.column(Error, format_args!("ee_e"), "m", "|ee − ee_d|", Real(ee_e));
    for k in 0..6 {
        s.column(
            Command,
            format_args!("{}", WRENCH[k]),
            WRENCH_UNITS[k],
            "base wrench F_B0 in B0 (6.19); 0 for the rotor-torque forms",
            Real(r.wrench[k]),
        );
    }
    for j in 0..l.n_arm {
        s.column(
            Command,
            format_args!("tau{}", j_(j)),
            "N·m",
            "joint torque τ_m (6.19), (8.5)",
            Real(r.joint_torques[j]),
        );
    }
    for i in 0..l.n_rotors {
        s.column(
            Command,
            format_args!("thrust{}", i_(i)),
            "N",
            "commanded rotor thrust: the allocation of F_B0, or k_T·(q̇_p^(r))² (Ch. 8)",
            Real(r.thrusts[i]),
        );
        s.column(
            Command,
            format_args!("pwm{}", i_(i)),
            "µs",
            "ESC pulse sent",
            Real(r.pulses[i]),
        );
        s.column(
            Command,
            format_args!("rotor{}_torque", i_(i)),
            "N·m",
            "rotor motor torque τ_p (8.5), or the ESC's electrical torque (sim)",
            Real(r.rotor_torques[i]),
        );
        s.column(
            State,
            format_args!("rotor{}_speed", i_(i)),
            "rad/s",
            "rotor speed q̇_p in its joint's sense (as q̇_p^(r)): true (sim), the ESC model's estimate (fly)",
            Real(r.rotor_speeds[i]),
        );
        s.column(
            Reference,
            format_args!("rotor{}_speed_r", i_(i)),
            "rad/s",
            "required rotor speed q̇_p^(r) (Ch. 8; 0 otherwise)",
            Real(r.rotor_speeds_r[i]),
        );
    }
    s.column(
        State,
        format_args!("vbat"),
        "V",
        "battery voltage",
        Real(r.vbat),
    );
    let ages = ["imu_age_ms", "mocap_age_ms", "arm_age_ms"];
    for (a, v) in ages.iter().zip(r.ages_ms) {
        s.column(
            Sensors,
            format_args!("{a}"),
            "ms",
            "age of the newest sample of the stream (0: perfect feedback)",
            Real(v),
        );
    }
    let c = &r.internals;
    s.column(
        Internals,
        format_args!("lyapunov"),
        "J",
        "Lyapunov function V (9.7)",
        Real(c.lyapunov),
    );
    s.column(
        Internals,
        format_args!("lemma2"),
        "W",
        "virtual-power sum of Lemma 2 (9.4): 0 when no force is asked in unactuated directions",
        Real(c.lemma2),
    );
    s.column(
        Internals,
        format_args!("aero_mismatch"),
        "W",
        "Σ Ṽ_Piᵀ·(F^aero(measured q̇_p) − F^aero(required q̇_p)): lemma2 with the actual aerodynamic wrench is lemma2 − this (Ch. 8 forms)",
        Real(c.aero_mismatch),
    );
    s.column(
        Internals,
        format_args!("aero_mismatch_thrust"),
        "W",
        "the thrust part of aero_mismatch (indefinite sign; the drag part dissipates)",
        Real(c.aero_mismatch_thrust),
    );
    s.column(
        Internals,
        format_args!("unactuated_wrench"),
        "N, N·m",
        "largest |F_B0^(r)| entry in the unactuated directions (6.20), (8.6)",
        Real(c.unactuated_wrench),
    );
    s.column(
        Internals,
        format_args!("damping"),
        "",
        "μ² added to L_v·L_vᵀ by the damped pseudo-inverse of (7.12)",
        Real(c.damping),
    );
    s.column(
        Internals,
        format_args!("conditioning"),
        "",
        "λ_min(L_v·L_vᵀ) / its largest diagonal entry",
        Real(c.conditioning),
    );
    for b in 0..if sym { 1 } else { l.n_bodies() } {
        let label = l.body_label(b);
        for (p, name) in THETA_NAMES.iter().enumerate() {
            let name = if sym { "<p>" } else { name };
            s.column(Internals, format_args!("theta_{label}_{name}"), "kg, kg·m, kg·m²", "θ̂ of the body (3.22), entry <p> of m, mrx, mry, mrz, mrxx, mryy, mrzz, ixy, ixz, iyz, icxx, icyy, iczz", Real(c.theta[b][p]));
            if sym {
                break;
            }
        }
    }
}

/// A column's description.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Column {
    pub name: String,
    pub unit: &'static str,
    pub topic: Topic,
    pub doc: &'static str,
}

/// The columns of `layout`, in order.
pub fn columns(layout: &Layout) -> Vec<Column> {
    struct Names(Vec<Column>);
    impl Sink for Names {
        fn column(
            &mut self,
            topic: Topic,
            name: fmt::Arguments<'_>,
            unit: &'static str,
            doc: &'static str,
            _: Value,
        ) {
            self.0.push(Column {
                name: name.to_string(),
                unit,
                topic,
                doc,
            });
        }
    }
    let mut n = Names(Vec::new());
    walk(layout, &Row::default(), &mut n);
    n.0
}

/// The values of `row`, in the order of [`columns`], into `out` (cleared first).
pub fn values(layout: &Layout, row: &Row, out: &mut Vec<Value>) {
    struct Values<'a>(&'a mut Vec<Value>);
    impl Sink for Values<'_> {
        fn column(
            &mut self,
            _: Topic,
            _: fmt::Arguments<'_>,
            _: &'static str,
            _: &'static str,
            v: Value,
        ) {
            self.0.push(v);
        }
    }
    out.clear();
    walk(layout, row, &mut Values(out));
}

/// The table of `docs/logs.md`: one line per column group of [`Layout::symbolic`].
pub fn markdown_table() -> String {
    let mut s = String::from("| column | unit | topic | meaning |\n| --- | --- | --- | --- |\n");
    for c in columns(&Layout::symbolic()) {
        s.push_str(&format!(
            "| `{}` | {} | `{}` | {} |\n",
            c.name,
            c.unit,
            c.topic.name(),
            c.doc
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_values_line_up() {
        let l = Layout::new(3, 4);
        let cols = columns(&l);
        let mut names: Vec<_> = cols.iter().map(|c| c.name.clone()).collect();
        assert_eq!(&names[..4], ["cycle", "t", "mono_ns", "state"]);
        names.sort();
        names.dedup();
        assert_eq!(names.len(), cols.len());
        let mut v = Vec::new();
        values(&l, &Row::default(), &mut v);
        assert_eq!(v.len(), cols.len());
        assert_eq!(
            cols.len(),
            6 + 18 + 6 + 4 * 3 + 7 + 6 + 3 + 5 * 4 + 1 + 3 + 7 + 13 * 9
        );
    }

    #[test]
    fn the_docs_table_lists_every_column() {
        let doc = include_str!("../../../docs/logs.md");
        assert!(
            doc.contains(&markdown_table()),
            "docs/logs.md must contain schema::markdown_table() verbatim:\n{}",
            markdown_table()
        );
        assert!(doc.contains(&format!("Schema version: {SCHEMA_VERSION}")));
    }
}
