//! # rcf-lab
//!
//! Experiments with the simulated robot: the closed loop between `rcf-control` and `rcf-sim`,
//! the model report, the push-robustness sweep, and (later) scenarios and reports. The `rcf`
//! binary is its front end.
#![warn(missing_docs)]

pub mod closed_loop;
pub mod model_report;
pub mod plot;
pub mod sweep;
