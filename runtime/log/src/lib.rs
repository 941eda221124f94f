//! The logs of `aerovdc sim` and `aerovdc fly`, one schema for both (`docs/logs.md`):
//!
//! - [`schema`] — the fixed-size [`Row`] of one control cycle, its columns (names, units,
//!   topics) and [`SCHEMA_VERSION`];
//! - [`kinematics`] — what the writers derive with the model and the generated kernels (the
//!   end-effector positions, the thrusts, every body's frame);
//! - [`csv`] — `log.csv`;
//! - [`mcap`] — `log.mcap` for Foxglove, PlotJuggler and any MCAP reader;
//! - [`format`](mod@format) — `--log csv|mcap|both`.
//!
//! Nothing here runs in a control loop: `sim` writes after each step, `fly` in its log-writer
//! thread.

pub mod csv;
pub mod format;
pub mod kinematics;
pub mod mcap;
pub mod schema;

pub use format::LogFormat;
pub use kinematics::Kinematics;
pub use schema::{Layout, Row, SCHEMA_VERSION};
