//! The flight battery: a 6S LiPo (§10.2.2: "powered directly from a six-cell (6S) 22.2 V LiPo
//! battery") whose terminal voltage sags under load, the effect §11.2.2 blames for its altitude
//! error.
//!
//! ```text
//! V_b = n_cells·OCV(SoC) − R_int·I_b,    SoC = SoC₀ − Q_drawn/C,    dQ_drawn/dt = I_b
//! ```
//!
//! Every ESC is an ideal buck converter (power in = power out), so the battery current is
//! `I_b = Σ duty_i·I_m,i`, not the sum of the motor currents. The motors and the battery form
//! one algebraic loop (V_m,i = duty_i·V_b); [`Battery::bus`] solves it in closed form.
//!
//! # Numbers (chosen; the thesis gives none beyond "6S 22.2 V")
//!
//! - 6 cells, 12 A·h: DJI's S1000 manual recommends 6S packs of 10–15 A·h.
//! - R_int = 18 mΩ for the pack (3 mΩ per cell, typical of a 15–25 C LiPo of that size).
//! - OCV per cell: the widely published rest-voltage curve of a LiPo cell, 3.27 V empty,
//!   3.84 V at half charge, 4.20 V full ([`LIPO_OCV`]).
//! - Initial state of charge 0.9 (24.7 V at rest).

use aerovdc_core::control::MAX_ROTORS;
use aerovdc_core::error::SimError;
use aerovdc_core::motor::MotorParams;

/// Rest (open-circuit) voltage of one LiPo cell at state of charge 0, 0.05, …, 1.0 (V).
pub const LIPO_OCV: [f64; 21] = [
    3.27, 3.61, 3.69, 3.71, 3.73, 3.75, 3.77, 3.79, 3.80, 3.82, 3.84, 3.85, 3.87, 3.91, 3.95, 3.98,
    4.02, 4.08, 4.11, 4.15, 4.20,
];

/// Battery parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BatteryParams {
    /// Cells in series.
    pub cells: u32,
    /// Capacity C (A·h).
    pub capacity_ah: f64,
    /// Internal resistance of the pack R_int (Ω).
    pub internal_resistance: f64,
    /// State of charge at t = 0, in [0, 1].
    pub initial_soc: f64,
}

impl BatteryParams {
    /// The 6S 12 A·h pack of the module doc.
    pub fn lipo_6s() -> Self {
        BatteryParams {
            cells: 6,
            capacity_ah: 12.0,
            internal_resistance: 0.018,
            initial_soc: 0.9,
        }
    }
}

impl Default for BatteryParams {
    fn default() -> Self {
        BatteryParams::lipo_6s()
    }
}

/// The motors' operating point on the shared bus.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bus {
    /// Terminal voltage V_b (V).
    pub voltage: f64,
    /// Battery current I_b (A), positive when discharging.
    pub current: f64,
    /// Motor currents I_m,i (A), first m entries.
    pub motor_currents: [f64; MAX_ROTORS],
}

/// A battery: its parameters; the drawn charge is a plant state
/// ([`crate::plant::PlantState::charge_drawn`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Battery {
    pub params: BatteryParams,
}

impl Battery {
    /// Checks the parameters.
    pub fn new(params: BatteryParams) -> Result<Self, SimError> {
        let ok = params.cells > 0
            && params.capacity_ah.is_finite()
            && params.capacity_ah > 0.0
            && params.internal_resistance.is_finite()
            && params.internal_resistance >= 0.0
            && (0.0..=1.0).contains(&params.initial_soc);
        if !ok {
            return Err(SimError::BadConfig(format!(
                "battery {params:?}: cells > 0, capacity > 0, R_int ≥ 0, SoC₀ in [0, 1]"
            )));
        }
        Ok(Battery { params })
    }

    /// State of charge after drawing `charge_drawn` coulombs (clamped to [0, 1]).
    pub fn soc(&self, charge_drawn: f64) -> f64 {
        (self.params.initial_soc - charge_drawn / (3600.0 * self.params.capacity_ah))
            .clamp(0.0, 1.0)
    }

    /// Open-circuit voltage of the pack at a state of charge (linear in the table [`LIPO_OCV`]).
    pub fn open_circuit_voltage(&self, soc: f64) -> f64 {
        let x = soc.clamp(0.0, 1.0) * 20.0;
        // x ≥ 0 (or NaN, which casts to 0), so the cast is the floor, without libm's call.
        let k = (x as usize).min(19);
        let f = x - k as f64;
        let cell = LIPO_OCV[k] + f * (LIPO_OCV[k + 1] - LIPO_OCV[k]);
        cell * self.params.cells as f64
    }

    /// Solves the bus for `duties` (in [0, 1]) and spin-sense speeds `omegas` of the first m
    /// motors: V_b and every current, with non-regenerative motors whose back-EMF exceeds
    /// `duty·V_b` carrying no current (removed from the loop until none is negative).
    pub fn bus(
        &self,
        charge_drawn: f64,
        motor: &MotorParams,
        duties: &[f64],
        omegas: &[f64],
    ) -> Bus {
        let m = duties.len().min(omegas.len()).min(MAX_ROTORS);
        let v_oc = self.open_circuit_voltage(self.soc(charge_drawn));
        let k = self.params.internal_resistance / motor.r_m;
        // Per motor, what each pass sums (the same products as written out in the loop).
        let (mut num_i, mut den_i, mut bemf) =
            ([0.0; MAX_ROTORS], [0.0; MAX_ROTORS], [0.0; MAX_ROTORS]);
        let mut active = [false; MAX_ROTORS];
        for i in 0..m {
            let kd = k * duties[i];
            num_i[i] = kd * motor.k_bemf * omegas[i];
            den_i[i] = kd * duties[i];
            bemf[i] = motor.k_bemf * omegas[i];
            active[i] = motor.regenerative || duties[i] > 0.0;
        }
        let mut v = v_oc;
        // Each pass only removes motors, so m + 1 passes always suffice.
        for _ in 0..=m {
            let (mut num, mut den) = (v_oc, 1.0);
            for i in 0..m {
                if active[i] {
                    num += num_i[i];
                    den += den_i[i];
                }
            }
            v = num / den;
            let mut changed = false;
            if !motor.regenerative {
                for i in 0..m {
                    if active[i] && duties[i] * v - bemf[i] < 0.0 {
                        active[i] = false;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        let mut bus = Bus {
            voltage: v,
            current: 0.0,
            motor_currents: [0.0; MAX_ROTORS],
        };
        for i in 0..m {
            if active[i] {
                let im = motor.current(duties[i] * v, omegas[i]);
                bus.motor_currents[i] = im;
                bus.current += duties[i] * im;
            }
        }
        bus
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn voltage_sags_by_r_int_times_current() {
        let b = Battery::new(BatteryParams::lipo_6s()).unwrap();
        let m = MotorParams::default();
        let d = [0.5; 8];
        let w = [430.0; 8];
        let bus = b.bus(0.0, &m, &d, &w);
        let v_oc = b.open_circuit_voltage(0.9);
        assert!((v_oc - 6.0 * 4.11).abs() < 1e-12);
        assert!((bus.voltage - (v_oc - 0.018 * bus.current)).abs() < 1e-9);
        for i in 0..8 {
            let expect = (0.5 * bus.voltage - m.k_bemf * 430.0) / m.r_m;
            assert!((bus.motor_currents[i] - expect).abs() < 1e-9);
        }
    }

    #[test]
    fn no_negative_current_without_regeneration() {
        let b = Battery::new(BatteryParams::lipo_6s()).unwrap();
        let m = MotorParams::default();
        let bus = b.bus(0.0, &m, &[0.1, 0.6], &[800.0, 400.0]);
        assert_eq!(bus.motor_currents[0], 0.0);
        assert!(bus.motor_currents[1] > 0.0);
    }
}
