//! What a push is: the force or torque on the trunk, where it acts, when it starts and how long
//! its trial watches the robot afterwards ([`PushSpec`]).

use anyhow::{bail, ensure, Result};
use nalgebra::Vector3;
use rcf_sim::{Disturbance, Start};

/// Half sizes (x, y, z) \[m\] of HyQ's trunk collision box (1.0 × 0.34 × 0.18 m, centred at the
/// trunk origin: `models/hyq/hyq.urdf`).
pub const TRUNK_HALF_EXTENTS: [f64; 3] = [0.5, 0.17, 0.09];

/// The application point of the paper's lateral push: the centre of the trunk's right side, in
/// the trunk frame \[m\].
pub const TRUNK_SIDE_CENTRE: [f64; 3] = [0.0, -0.17, 0.0];

/// What a trial does once the robot has fallen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AfterFall {
    /// Watch on to the end of the window: the largest roll and the displacements then describe
    /// the whole window (`rcf reproduce`'s tables show them for fallen trials too).
    WatchOn,
    /// End the trial at the first tick the robot is down (`rcf sweep`: only held trials' numbers
    /// are used, and a fall ends a bisection step early).
    Stop,
}

/// One push and how its trial is observed.
///
/// The push starts `phase` of a gait cycle after the start of swing of the diagonal pair of
/// `pair_leg` (see [`crate::experiments::Warmup`]) and the trial then runs for `observe` seconds
/// of simulated time (or to the fall, with [`AfterFall::Stop`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushSpec {
    /// Force in world axes \[N\] (zero for a pure torque).
    pub force: Vector3<f64>,
    /// Application point in the trunk frame \[m\].
    pub point: Vector3<f64>,
    /// Torque in world axes \[N·m\].
    pub torque: Vector3<f64>,
    /// Duration \[s\].
    pub duration: f64,
    /// The push starts after the start of swing of this leg's diagonal pair (0 = LF, i.e. LF/RH;
    /// 1 = RF, i.e. RF/LH) ...
    pub pair_leg: usize,
    /// ... by this fraction of the gait cycle, in \[0, 1) (rounded to whole ticks).
    pub phase: f64,
    /// Simulated time after the push starts at which the outcome is read \[s\].
    pub observe: f64,
    /// Whether the trial ends at a fall.
    pub after_fall: AfterFall,
}

impl PushSpec {
    /// The paper's lateral push: `force` newtons along +y at the trunk's side centre for 1 s from the
    /// start of swing of LF/RH, the outcome read 4 s after the push starts.
    pub fn lateral(force: f64) -> Self {
        Self {
            force: Vector3::new(0.0, force, 0.0),
            point: Vector3::from(TRUNK_SIDE_CENTRE),
            torque: Vector3::zeros(),
            duration: 1.0,
            pair_leg: 0,
            phase: 0.0,
            observe: 4.0,
            after_fall: AfterFall::WatchOn,
        }
    }

    /// The paper's yaw disturbance: a torque of `torque` N·m about the vertical for 1 s.
    pub fn yaw(torque: f64) -> Self {
        Self { force: Vector3::zeros(), torque: Vector3::new(0.0, 0.0, torque), ..Self::lateral(0.0) }
    }

    /// A horizontal push of `force` N for 1 s along `direction_deg` (0 forward, 90 left, world
    /// axes) at [`push_point`]`(direction_deg)`, i.e. where a hand would push a trunk heading
    /// along +x. (`rcf sweep` takes the point relative to the trunk's heading at the push.)
    pub fn along(force: f64, direction_deg: f64) -> Self {
        let a = direction_deg.to_radians();
        Self {
            force: Vector3::new(force * a.cos(), force * a.sin(), 0.0),
            point: push_point(direction_deg),
            ..Self::lateral(0.0)
        }
    }

    /// Checks the numbers (a push is a force or a torque, not both).
    pub fn validate(&self) -> Result<()> {
        let finite = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
        ensure!(
            finite(&self.force) && finite(&self.point) && finite(&self.torque),
            "a push needs finite vectors: force {:?}, point {:?}, torque {:?}",
            self.force,
            self.point,
            self.torque
        );
        if self.force.norm() > 0.0 && self.torque.norm() > 0.0 {
            bail!("a push is a force or a torque, not both: force {:?}, torque {:?}", self.force, self.torque);
        }
        check_duration(self.duration)?;
        check_phase(self.phase)?;
        ensure!(
            self.observe.is_finite() && self.observe > 0.0,
            "the time a push trial is observed must be finite and > 0 s, found {}",
            self.observe
        );
        Ok(())
    }

    /// The simulator's disturbance on the trunk, started by a trigger: a force at the point when
    /// the force is not zero, else the torque (a zero push is a zero torque).
    pub fn disturbance(&self) -> Disturbance {
        if self.force.norm() > 0.0 {
            Disturbance::force("trunk", self.point, self.force, Start::OnTrigger, self.duration)
        } else {
            Disturbance::torque("trunk", self.torque, Start::OnTrigger, self.duration)
        }
    }
}

/// Checks a push's phase: a fraction of the gait cycle in \[0, 1).
pub(crate) fn check_phase(phase: f64) -> Result<()> {
    ensure!(phase.is_finite() && (0.0..1.0).contains(&phase), "push phase must be in [0, 1), found {phase}");
    Ok(())
}

/// Checks a push's duration: finite and > 0 s.
pub(crate) fn check_duration(duration: f64) -> Result<()> {
    ensure!(duration.is_finite() && duration > 0.0, "push duration must be finite and > 0 s, found {duration}");
    Ok(())
}

/// The point of application \[m\] (trunk frame) of a horizontal push in direction `direction_deg`
/// relative to the trunk's heading (0 = pushing forward, 90 = pushing to the left): where a
/// horizontal ray from the trunk origin, pointing against the force, leaves the trunk box
/// ([`TRUNK_HALF_EXTENTS`]), at the height of the trunk origin.
pub fn push_point(direction_deg: f64) -> Vector3<f64> {
    let (s, c) = direction_deg.to_radians().sin_cos();
    let (ux, uy) = (-c, -s);
    let [a, b, _] = TRUNK_HALF_EXTENTS;
    let tx = if ux.abs() > 1e-12 { a / ux.abs() } else { f64::INFINITY };
    let ty = if uy.abs() > 1e-12 { b / uy.abs() } else { f64::INFINITY };
    let t = tx.min(ty);
    Vector3::new(t * ux, t * uy, 0.0)
}
