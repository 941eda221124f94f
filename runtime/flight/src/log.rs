//! The flight log: one CSV row per cycle of the main loop, written and flushed in the cycle
//! itself, so that the file is complete up to the last cycle whatever ends the flight
//! (fail-safe, SIGINT, SIGTERM; a SIGKILL loses at most the row being written).

use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// One cycle.
#[derive(Clone, Debug, Default)]
pub struct Row<'a> {
    pub cycle: u64,
    pub t: f64,
    pub state: u8,
    pub lateness_us: f64,
    pub compute_us: f64,
    /// [x, y, z, roll, pitch, yaw] measured and desired.
    pub base: [f64; 6],
    pub base_d: [f64; 6],
    pub joints: &'a [f64],
    pub joints_d: &'a [f64],
    pub joint_torques: &'a [f64],
    pub pwm: &'a [u16],
    pub vbat: f64,
    /// Ages (ms) of the newest IMU, mocap and encoder samples.
    pub ages_ms: [f64; 3],
}

/// The CSV writer.
pub struct FlightLog {
    out: BufWriter<File>,
    line: String,
    pub rows: u64,
}

impl FlightLog {
    pub fn create(path: &Path, n_arm: usize, n_rotors: usize) -> std::io::Result<Self> {
        let mut out = BufWriter::new(File::create(path)?);
        let mut h = String::from("cycle,t,state,lateness_us,compute_us");
        for a in ["x", "y", "z", "roll", "pitch", "yaw"] {
            let _ = write!(h, ",{a},{a}_d");
        }
        for j in 1..=n_arm {
            let _ = write!(h, ",q{j},q{j}_d,tau{j}");
        }
        for i in 1..=n_rotors {
            let _ = write!(h, ",pwm{i}");
        }
        h.push_str(",vbat,imu_age_ms,mocap_age_ms,arm_age_ms\n");
        out.write_all(h.as_bytes())?;
        out.flush()?;
        Ok(FlightLog {
            out,
            line: String::with_capacity(512),
            rows: 0,
        })
    }

    /// Writes and flushes one row.
    pub fn write(&mut self, r: &Row) -> std::io::Result<()> {
        let l = &mut self.line;
        l.clear();
        let _ = write!(
            l,
            "{},{:.6},{},{:.1},{:.1}",
            r.cycle, r.t, r.state, r.lateness_us, r.compute_us
        );
        for k in 0..6 {
            let _ = write!(l, ",{},{}", r.base[k], r.base_d[k]);
        }
        for j in 0..r.joints.len() {
            let _ = write!(
                l,
                ",{},{},{}",
                r.joints[j],
                r.joints_d.get(j).copied().unwrap_or(f64::NAN),
                r.joint_torques.get(j).copied().unwrap_or(0.0)
            );
        }
        for p in r.pwm {
            let _ = write!(l, ",{p}");
        }
        let _ = writeln!(
            l,
            ",{},{:.2},{:.2},{:.2}",
            r.vbat, r.ages_ms[0], r.ages_ms[1], r.ages_ms[2]
        );
        self.out.write_all(l.as_bytes())?;
        self.out.flush()?;
        self.rows += 1;
        Ok(())
    }
}
