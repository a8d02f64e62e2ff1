//! Sensor plausibility: finite readings that cannot be true (DEVIATION: the paper assumes sane
//! sensors; a controller on a real robot must not act on garbage).
//!
//! Each tick [`SensorCheck::check`] compares the measurement with the robot's joint limits, with
//! the previous tick and with physical bounds, without allocating:
//!
//! - an encoder beyond its joint's limits by more than [`PlausibilityParams::limit_margin`]
//!   ([`Fault::EncoderOutOfRange`]);
//! - a position that the measured velocity does not explain: each position is predicted from the
//!   last plausible ones by integrating the measured velocity (trapezoid), and pulled toward the
//!   measurement on plausible ticks with the time constant [`PlausibilityParams::anchor_time`]
//!   (so that velocity noise cannot accumulate); a reading off its prediction by more than
//!   [`PlausibilityParams::jump_margin`] is [`Fault::EncoderJump`] — a jump, or an offset that
//!   stays — until the readings have been consistent from tick to tick (each step explained by
//!   its velocity) for [`PlausibilityParams::resync_time`], when the prediction restarts from them;
//! - an encoder frozen (position and velocity bit-identical tick after tick) for
//!   [`PlausibilityParams::frozen_time`] while its measured torque changed by more than
//!   [`PlausibilityParams::frozen_torque_change`] ([`Fault::EncoderFrozen`]: a joint whose torque
//!   changes moves, if only by a bit);
//! - an IMU angular rate or specific force beyond [`PlausibilityParams::max_angular_velocity`] /
//!   [`PlausibilityParams::max_specific_force`] ([`Fault::ImuImplausible`]).
//!
//! The controller's reaction is documented on [`Fault`].

use crate::controller::{Fault, Measurement, NJ};

/// Thresholds of the plausibility checks (SI units). The defaults sit far above the noise of
/// `rcf_sim::SensorConfig::typical` sensors (encoders 1e-4 rad, rates 0.02 rad/s) and the
/// motions of a trot, push or fall, so that only implausible data trips them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlausibilityParams {
    /// Checks on (default true).
    pub enabled: bool,
    /// How far beyond a joint limit an encoder may read \[rad\] (default 0.3).
    pub limit_margin: f64,
    /// Largest difference between a position step and the step the mean measured velocity
    /// explains \[rad\] (default 0.1; a 12 rad/s joint moves 0.012 rad a tick).
    pub jump_margin: f64,
    /// Time constant with which the predicted positions follow plausible readings \[s\]
    /// (default 1).
    pub anchor_time: f64,
    /// How long readings off their prediction must be consistent from tick to tick before the
    /// prediction restarts from them \[s\] (default 0.05).
    pub resync_time: f64,
    /// How long an encoder may stay bit-identical while its torque changes \[s\] (default 0.05).
    pub frozen_time: f64,
    /// The torque change \[N·m\] over `frozen_time` that makes a frozen encoder a fault (default 5).
    pub frozen_torque_change: f64,
    /// Largest plausible IMU angular rate, any axis \[rad/s\] (default 50).
    pub max_angular_velocity: f64,
    /// Largest plausible IMU specific force, any axis \[m/s²\] (default 500, about 50 g).
    pub max_specific_force: f64,
    /// How long the controller holds the last plausible measurement before it gives up and
    /// only damps \[s\] (default 0.25).
    pub hold_time: f64,
}

impl Default for PlausibilityParams {
    fn default() -> Self {
        Self {
            enabled: true,
            limit_margin: 0.3,
            jump_margin: 0.1,
            anchor_time: 1.0,
            resync_time: 0.05,
            frozen_time: 0.05,
            frozen_torque_change: 5.0,
            max_angular_velocity: 50.0,
            max_specific_force: 500.0,
            hold_time: 0.25,
        }
    }
}

/// The state of the checks: the previous tick's encoder readings and how long each has been
/// frozen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorCheck {
    /// The previous tick's positions and velocities (`None` before the first).
    previous: Option<([f64; NJ], [f64; NJ])>,
    /// The positions predicted from the velocities \[rad\].
    predicted: [f64; NJ],
    /// Ticks the readings have been consistent from tick to tick.
    consistent_ticks: usize,
    /// Per joint: ticks its reading has been bit-identical, and the measured torque when it froze.
    frozen: [(usize, f64); NJ],
    /// Since when the measurement has been faulty without a break \[s\] (`None`: it is not).
    pub fault_since: Option<f64>,
    /// The fault lasted beyond the hold time: the controller damps, and stands up again on
    /// recovery.
    pub damped: bool,
    /// The last tick's measurement fault (`None`: the measurement was used as it came).
    pub last_fault: Option<Fault>,
}

impl Default for SensorCheck {
    fn default() -> Self {
        Self {
            previous: None,
            predicted: [0.0; NJ],
            consistent_ticks: 0,
            frozen: [(0, 0.0); NJ],
            fault_since: None,
            damped: false,
            last_fault: None,
        }
    }
}

impl SensorCheck {
    /// The first implausible reading of `m` (tick `dt` \[s\] after the previous one), if any;
    /// `lower`/`upper` are the joint limits \[rad\]. Updates the state from `m` either way.
    pub fn check(
        &mut self,
        m: &Measurement,
        lower: &[f64; NJ],
        upper: &[f64; NJ],
        dt: f64,
        p: &PlausibilityParams,
    ) -> Option<Fault> {
        if !p.enabled {
            return None;
        }
        let mut fault = imu_fault(m, p);
        for j in 0..NJ {
            let q = m.joint_position[j];
            if fault.is_none() && (q < lower[j] - p.limit_margin || q > upper[j] + p.limit_margin) {
                fault = Some(Fault::EncoderOutOfRange { joint: j });
            }
        }
        let Some((q0, v0)) = self.previous else {
            self.previous = Some((m.joint_position, m.joint_velocity));
            self.predicted = m.joint_position;
            return fault;
        };
        let frozen_ticks = (p.frozen_time / dt).ceil() as usize;
        let resync_ticks = (p.resync_time / dt).ceil() as usize;
        let mut step_ok = true;
        let mut off = None;
        for j in 0..NJ {
            let (q, v) = (m.joint_position[j], m.joint_velocity[j]);
            let step = 0.5 * (v0[j] + v) * dt;
            step_ok &= ((q - q0[j]) - step).abs() <= p.jump_margin;
            self.predicted[j] += step;
            if off.is_none() && (q - self.predicted[j]).abs() > p.jump_margin {
                off = Some(j);
            }
            let tau = m.joint_torque[j];
            self.frozen[j] = if q == q0[j] && v == v0[j] { (self.frozen[j].0 + 1, self.frozen[j].1) } else { (0, tau) };
            let (ticks, tau0) = self.frozen[j];
            if fault.is_none() && ticks >= frozen_ticks && (tau - tau0).abs() > p.frozen_torque_change {
                fault = Some(Fault::EncoderFrozen { joint: j });
            }
        }
        self.consistent_ticks = if step_ok { self.consistent_ticks + 1 } else { 0 };
        match off {
            Some(_) if self.consistent_ticks >= resync_ticks => self.predicted = m.joint_position,
            Some(joint) => fault = fault.or(Some(Fault::EncoderJump { joint })),
            None => {}
        }
        if fault.is_none() {
            let pull = (dt / p.anchor_time).min(1.0);
            for j in 0..NJ {
                self.predicted[j] += pull * (m.joint_position[j] - self.predicted[j]);
            }
        }
        self.previous = Some((m.joint_position, m.joint_velocity));
        fault
    }
}

/// [`Fault::ImuImplausible`] when a rate or specific force is beyond its bound.
fn imu_fault(m: &Measurement, p: &PlausibilityParams) -> Option<Fault> {
    let w = m.imu.angular_velocity.amax();
    let a = m.imu.linear_acceleration.amax();
    (w > p.max_angular_velocity || a > p.max_specific_force).then_some(Fault::ImuImplausible)
}
