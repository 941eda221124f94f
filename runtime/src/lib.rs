//! aerovdc runtime: the interpreted reference dynamics (and, later, the VDC controllers, the
//! plant simulator and the flight loop).

pub mod reference;
pub mod robot;
pub mod state;
pub mod vdc;

pub use robot::{ReferenceRobot, Robot};
pub use state::State;
