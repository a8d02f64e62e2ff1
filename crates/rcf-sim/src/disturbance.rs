//! External disturbances: a force at a point of a body (the paper's lateral push at the centre of
//! the trunk's side, Sec. V-A) or a pure torque (the paper's yaw torque, Table I), each lasting
//! `duration` from a start time or from the moment the caller triggers it (the paper pushes at the
//! start of swing of a given diagonal pair: [`crate::World::trigger_disturbance`]).
//!
//! Times are rounded to whole steps: a disturbance starting at `t0` for `T` is applied during the
//! steps `k` with `round(t0/dt) ≤ k < round(t0/dt) + round(T/dt)`, so its impulse is exactly
//! `F · round(T/dt) · dt`.

use crate::error::{check_finite, check_param, Result, SimError};
use nalgebra::Vector3;
use rcf_dynamics::{JointId, Model, Se3};

/// Handle of a disturbance registered with [`crate::World::add_disturbance`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct DisturbanceId(pub usize);

/// Axes in which a disturbance's force or torque vector is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axes {
    /// World axes: the vector keeps its direction while the body turns.
    World,
    /// The body frame's axes: the vector turns with the body.
    Body,
}

/// What a disturbance applies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DisturbanceKind {
    /// A force \[N\] at `point` (in the named frame's coordinates \[m\]).
    Force {
        /// The force \[N\] (in `axes`).
        force: Vector3<f64>,
        /// Point of application in the body frame \[m\].
        point: Vector3<f64>,
    },
    /// A pure torque \[N·m\] (in `axes`).
    Torque {
        /// The torque \[N·m\].
        torque: Vector3<f64>,
    },
}

/// When a disturbance starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// At a simulated time \[s\].
    At(f64),
    /// When [`crate::World::trigger_disturbance`] is called (at the next step).
    OnTrigger,
}

/// An external force or torque on one body for a while.
#[derive(Debug, Clone, PartialEq)]
pub struct Disturbance {
    /// Link or frame name of the body (e.g. `trunk`); `point` is in this frame.
    pub body: String,
    /// Force at a point, or torque.
    pub kind: DisturbanceKind,
    /// Axes of the force/torque vector.
    pub axes: Axes,
    /// Start.
    pub start: Start,
    /// Duration \[s\] (≥ 0).
    pub duration: f64,
}

impl Disturbance {
    /// A force `force_world` \[N\] (world axes) at `point` \[m\] of `body`'s frame, from `start` for
    /// `duration` \[s\].
    pub fn force(body: &str, point: Vector3<f64>, force_world: Vector3<f64>, start: Start, duration: f64) -> Self {
        Self {
            body: body.to_string(),
            kind: DisturbanceKind::Force { force: force_world, point },
            axes: Axes::World,
            start,
            duration,
        }
    }
    /// A pure torque `torque_world` \[N·m\] (world axes) on `body`, from `start` for `duration` \[s\].
    pub fn torque(body: &str, torque_world: Vector3<f64>, start: Start, duration: f64) -> Self {
        Self {
            body: body.to_string(),
            kind: DisturbanceKind::Torque { torque: torque_world },
            axes: Axes::World,
            start,
            duration,
        }
    }
}

/// A validated disturbance, resolved onto the model (not part of the public API).
#[derive(Debug, Clone)]
pub(crate) struct DisturbanceSlot {
    pub joint: JointId,
    pub joint_x_frame: Se3,
    pub kind: DisturbanceKind,
    pub axes: Axes,
    pub duration_steps: u64,
}

impl DisturbanceSlot {
    /// Validates `d` against `model` and returns the slot and its start step (if timed).
    pub fn new(model: &Model, d: &Disturbance, dt: f64) -> Result<(Self, Option<u64>)> {
        let fid = model
            .frame_id(&d.body)
            .map_err(|_| SimError::UnknownBody { name: d.body.clone(), model: model.name.clone() })?;
        let frame = &model.frames[fid];
        let joint = frame.parent.ok_or_else(|| SimError::FixedFrame { name: d.body.clone() })?;
        check_param("disturbance.duration", d.duration, false)?;
        match d.kind {
            DisturbanceKind::Force { force, point } => {
                for k in 0..3 {
                    check_finite("disturbance.force", force[k])?;
                    check_finite("disturbance.point", point[k])?;
                }
            }
            DisturbanceKind::Torque { torque } => {
                for k in 0..3 {
                    check_finite("disturbance.torque", torque[k])?;
                }
            }
        }
        let start = match d.start {
            Start::At(t) => {
                check_param("disturbance.start", t, false)?;
                Some((t / dt).round() as u64)
            }
            Start::OnTrigger => None,
        };
        let slot = Self {
            joint,
            joint_x_frame: frame.placement,
            kind: d.kind,
            axes: d.axes,
            duration_steps: (d.duration / dt).round() as u64,
        };
        Ok((slot, start))
    }

    /// True when active during step `step` given its start step.
    #[inline]
    pub fn active(&self, start: Option<u64>, step: u64) -> bool {
        match start {
            Some(s) => step >= s && step - s < self.duration_steps,
            None => false,
        }
    }
}
