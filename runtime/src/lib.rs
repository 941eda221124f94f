//! aerovdc runtime: the interpreted reference dynamics (and, later, the VDC controllers, the
//! plant simulator and the flight loop).

pub mod actuation;
pub mod control;
pub mod link;
pub mod reference;
pub mod robot;
pub mod rt;
pub mod sim;
pub mod state;
pub mod vdc;

pub use robot::{ReferenceRobot, Robot};
pub use state::State;
