//! The simulated robot (in progress).
