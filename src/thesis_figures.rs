//! The quantities the thesis itself reports for the §11.1 simulation, measured on a run's trace
//! with the thesis' own time windows, so that `summary.json` and the table never put a different
//! quantity next to a thesis number.
//!
//! - **Fig. 11.6** (§11.1.2): the base's movement in inertial Y over 4–6 s, while the arm
//!   reaches for the ball: "about 4 cm" for VDC I and PID, "perfectly remains in its place" (0)
//!   for VDC II. Measured as the largest |Y(t) − Y(4 s)| over 4 ≤ t ≤ 6 s.
//! - **Fig. 11.7** (§11.1.2): the end-effector's Y and Z over 6–8 s, where "the target ball should
//!   be kept in a fixed position": both VDC designs keep it, the PID is off by more than 10 cm in
//!   Y and 3 cm in Z. The wording allows two readings, both reported:
//!   - against the nominal reference (the forward kinematics of the desired base and joint
//!     motion): the largest |Y − Y^(d)| and |Z − Z^(d)| over 6–8 s;
//!   - the movement from the end-effector's own position at 6 s: the largest |Y(t) − Y(6 s)| and
//!     |Z(t) − Z(6 s)| over 6–8 s.

use serde::Serialize;

/// The §11.1 figures' quantities (m).
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct ThesisFigures {
    /// Fig. 11.6: max |Y_B0(t) − Y_B0(4 s)|, 4–6 s.
    pub fig_11_6_base_y_movement_4_6_s_m: f64,
    /// Fig. 11.7, first reading: max |Y_ee − Y_ee^(d)| and |Z_ee − Z_ee^(d)|, 6–8 s.
    pub fig_11_7_ee_error_6_8_s_m: [f64; 2],
    /// Fig. 11.7, second reading: max |Y_ee(t) − Y_ee(6 s)| and |Z_ee(t) − Z_ee(6 s)|, 6–8 s.
    pub fig_11_7_ee_movement_6_8_s_m: [f64; 2],
}

/// The samples of a run the figures are measured on, in inertial coordinates.
pub struct Samples<'a> {
    pub t: &'a [f64],
    /// Base position X, Y.
    pub base_xy: &'a [[f64; 2]],
    /// End-effector position and its reference.
    pub ee: &'a [[f64; 3]],
    pub ee_d: &'a [[f64; 3]],
}

/// The quantities, or `None` when the run did not reach 8 s.
pub fn measure(s: &Samples) -> Option<ThesisFigures> {
    let at = |t0: f64| s.t.iter().position(|&t| t >= t0 - 1e-9);
    let (i4, i6) = (at(4.0)?, at(6.0)?);
    if s.t.last().is_none_or(|&t| t < 8.0 - 1e-9) {
        return None;
    }
    let window = |a: f64, b: f64| {
        s.t.iter()
            .enumerate()
            .filter(move |(_, &t)| t >= a - 1e-9 && t <= b + 1e-9)
            .map(|(k, _)| k)
    };
    let max = |it: &mut dyn Iterator<Item = f64>| it.fold(0.0f64, f64::max);
    let y4 = s.base_xy[i4][1];
    let (ee6y, ee6z) = (s.ee[i6][1], s.ee[i6][2]);
    Some(ThesisFigures {
        fig_11_6_base_y_movement_4_6_s_m: max(
            &mut window(4.0, 6.0).map(|k| (s.base_xy[k][1] - y4).abs())
        ),
        fig_11_7_ee_error_6_8_s_m: [
            max(&mut window(6.0, 8.0).map(|k| (s.ee[k][1] - s.ee_d[k][1]).abs())),
            max(&mut window(6.0, 8.0).map(|k| (s.ee[k][2] - s.ee_d[k][2]).abs())),
        ],
        fig_11_7_ee_movement_6_8_s_m: [
            max(&mut window(6.0, 8.0).map(|k| (s.ee[k][1] - ee6y).abs())),
            max(&mut window(6.0, 8.0).map(|k| (s.ee[k][2] - ee6z).abs())),
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_and_readings() {
        let t: Vec<f64> = (0..=100).map(|k| k as f64 * 0.1).collect();
        // The base drifts in Y by 1 cm/s from 3 s; the tip sits 2 cm below its reference from
        // 5 s and moves in Y at 5 mm/s.
        let base_xy: Vec<[f64; 2]> = t
            .iter()
            .map(|&t| [0.0, 0.01 * (t - 3.0).max(0.0)])
            .collect();
        let ee_d: Vec<[f64; 3]> = t.iter().map(|_| [0.5, 1.0, 0.2]).collect();
        let ee: Vec<[f64; 3]> = t
            .iter()
            .map(|&t| [0.5, 1.0 + 0.005 * t, if t >= 5.0 { 0.18 } else { 0.2 }])
            .collect();
        let f = measure(&Samples {
            t: &t,
            base_xy: &base_xy,
            ee: &ee,
            ee_d: &ee_d,
        })
        .unwrap();
        assert!((f.fig_11_6_base_y_movement_4_6_s_m - 0.02).abs() < 1e-12);
        assert!((f.fig_11_7_ee_error_6_8_s_m[0] - 0.04).abs() < 1e-12);
        assert!((f.fig_11_7_ee_error_6_8_s_m[1] - 0.02).abs() < 1e-12);
        assert!((f.fig_11_7_ee_movement_6_8_s_m[0] - 0.01).abs() < 1e-12);
        assert!(f.fig_11_7_ee_movement_6_8_s_m[1].abs() < 1e-12);
        // A run that stopped before 8 s has no figures.
        let short = Samples {
            t: &t[..75],
            base_xy: &base_xy[..75],
            ee: &ee[..75],
            ee_d: &ee_d[..75],
        };
        assert!(measure(&short).is_none());
    }
}
