//! Which MSP_SET_MOTOR slot drives which rotor: the wiring of the ESCs to the flight
//! controller's motor outputs, and the firmware's own motor numbering (Betaflight's "motor 1"
//! is slot 1 of MSP_SET_MOTOR, whatever its mixer calls it).
//!
//! `slots[j]` is the 1-based MSP_SET_MOTOR slot of rotor j + 1, the rotors in the URDF's order
//! (`aerovdc check` lists them). The default is the identity, 1..8. `aerovdc motor-test`
//! (propellers off) spins one rotor after the other so the map can be confirmed on the bench.

use crate::link::msp_messages::MAX_MOTORS;

/// Errors of [`SlotMap::new`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SlotMapError {
    #[error("motor slot {slot} (rotor {rotor}) is outside 1..={MAX_MOTORS}")]
    OutOfRange { rotor: usize, slot: usize },
    #[error("motor slot {slot} is given to rotors {first} and {second}")]
    Repeated {
        slot: usize,
        first: usize,
        second: usize,
    },
    #[error("{rotors} rotors, but the motor slot map names {slots}")]
    TooFew { rotors: usize, slots: usize },
}

/// A validated rotor → slot map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SlotMap {
    /// 0-based slot of each rotor.
    slot: [usize; MAX_MOTORS],
    n: usize,
}

impl SlotMap {
    /// The map of `slots` (1-based, distinct), for `rotors` rotors (the first `rotors` entries
    /// are used).
    pub fn new(slots: &[usize], rotors: usize) -> Result<Self, SlotMapError> {
        if slots.len() < rotors || rotors > MAX_MOTORS {
            return Err(SlotMapError::TooFew {
                rotors,
                slots: slots.len(),
            });
        }
        let mut slot = [0usize; MAX_MOTORS];
        for (j, &s) in slots.iter().take(rotors).enumerate() {
            if !(1..=MAX_MOTORS).contains(&s) {
                return Err(SlotMapError::OutOfRange {
                    rotor: j + 1,
                    slot: s,
                });
            }
            if let Some(i) = slots[..j].iter().position(|&o| o == s) {
                return Err(SlotMapError::Repeated {
                    slot: s,
                    first: i + 1,
                    second: j + 1,
                });
            }
            slot[j] = s - 1;
        }
        Ok(SlotMap { slot, n: rotors })
    }

    /// The identity for `rotors` rotors (at most 8).
    pub fn identity(rotors: usize) -> Self {
        let mut slot = [0usize; MAX_MOTORS];
        for (j, s) in slot.iter_mut().enumerate() {
            *s = j;
        }
        SlotMap {
            slot,
            n: rotors.min(MAX_MOTORS),
        }
    }

    pub fn rotors(&self) -> usize {
        self.n
    }

    /// The 1-based slot of rotor `j` (0-based).
    pub fn slot_of(&self, j: usize) -> usize {
        self.slot[j] + 1
    }

    /// The MSP_SET_MOTOR payload values: rotor j's pulse in its slot, `stop_us` in the others.
    pub fn to_slots(&self, per_rotor: &[u16; MAX_MOTORS], stop_us: u16) -> [u16; MAX_MOTORS] {
        let mut out = [stop_us; MAX_MOTORS];
        for j in 0..self.n {
            out[self.slot[j]] = per_rotor[j];
        }
        out
    }

    /// The inverse: each rotor's pulse out of the slots (the emulated aircraft's wiring).
    pub fn to_rotors<T: Copy>(&self, slots: &[T; MAX_MOTORS], fill: T) -> [T; MAX_MOTORS] {
        let mut out = [fill; MAX_MOTORS];
        for j in 0..self.n {
            out[j] = slots[self.slot[j]];
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_rotors_to_slots_and_back() {
        let m = SlotMap::new(&[3, 1, 2, 4], 4).unwrap();
        let pulses = [1100, 1200, 1300, 1400, 0, 0, 0, 0];
        let s = m.to_slots(&pulses, 1000);
        assert_eq!(s, [1200, 1300, 1100, 1400, 1000, 1000, 1000, 1000]);
        assert_eq!(m.to_rotors(&s, 0), pulses);
        assert_eq!(m.slot_of(0), 3);
        let id = SlotMap::identity(8);
        assert_eq!(id.to_slots(&[1; 8], 0), [1; 8]);
    }

    #[test]
    fn bad_maps_are_errors() {
        assert!(matches!(
            SlotMap::new(&[1, 2, 9], 3),
            Err(SlotMapError::OutOfRange { rotor: 3, slot: 9 })
        ));
        assert!(matches!(
            SlotMap::new(&[1, 2, 1], 3),
            Err(SlotMapError::Repeated {
                slot: 1,
                first: 1,
                second: 3
            })
        ));
        assert!(matches!(
            SlotMap::new(&[0, 2], 2),
            Err(SlotMapError::OutOfRange { .. })
        ));
        assert!(matches!(
            SlotMap::new(&[1, 2], 3),
            Err(SlotMapError::TooFew { .. })
        ));
    }
}
