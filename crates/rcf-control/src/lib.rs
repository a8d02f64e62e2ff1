//! # rcf-control
//!
//! The Reactive Controller Framework (Barasuol et al., ICRA 2013), laid out as the paper's Fig. 2.
//! It sees only what a real robot measures.
#![warn(missing_docs)]

pub mod cadence;
pub mod controller;
pub mod coords;
pub mod cpg;
pub mod ground_plane;
pub mod inverse_dynamics;
pub mod kinematic_adjustment;
pub mod leg_chain;
pub mod leg_ik;
pub mod output_filter;
pub mod plausibility;
pub mod push_recovery;
pub mod robot;
pub mod stumble;
pub mod touchdown;
pub mod trunk;
