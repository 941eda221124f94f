//! aerovdc: a compiler and runtime for Virtual Decomposition Control of under-actuated aerial
//! manipulators (a multirotor carrying a serial arm).
//!
//! The command-line binary on top of the workspace's crates (README, "Layout"):
//! `aerovdc-model` (URDF front-end, model), `aerovdc-codegen` (the symbolic compiler),
//! `aerovdc-core` (controllers, no_std), `aerovdc-sim` (reference, plant, twins) and
//! `aerovdc-flight` (links, real-time loop). This crate adds:
//!
//! - [`eval`]: the stable `aerovdc eval` JSON interface of `docs/conventions.md`;
//! - [`robots`]: the kernels generated at build time for every `robots/*.urdf`;
//! - [`generate`]: `aerovdc gen`, the same generated source printed for any URDF;
//! - [`sweep`]: `aerovdc sweep`, campaigns of simulations (docs/campaigns.md).

pub use aerovdc_codegen as codegen;

pub mod bench;
pub mod check;
pub mod controllers;
pub mod eval;
pub mod fly;
pub mod generate;
pub mod plot;
#[macro_use]
pub mod robots;
#[macro_use]
pub mod sim_robot;
pub mod hil;
pub mod sim;
pub mod sim_log;
pub mod sweep;
pub mod thesis_figures;
pub mod variation;
