//! # rcf-lab
//!
//! Experiments with the simulated robot: the closed loop between `rcf-control` and `rcf-sim`,
//! scenario files, their runs and their tick-by-tick traces (`rcf trace`), the per-tick run log,
//! the paper's experiments and their report (`reproduce`), the push-robustness sweep, and the
//! model report. The `rcf` binary is its front end.
#![warn(missing_docs)]

pub mod closed_loop;
pub mod engines;
pub mod engines_compare;
pub mod experiments;
pub mod gait_change;
pub mod limits;
pub mod model_report;
pub mod output;
pub mod plot;
pub mod reproduce;
pub mod robot;
pub mod run_log;
pub mod scenario;
pub mod sensor_faults;
pub mod serve;
pub mod speed;
pub mod sweep;
pub mod terrain_suite;
pub mod view;
