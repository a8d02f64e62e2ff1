//! The paper's push experiments (Sec. V-A) as functions: a trot in place, a force or torque on the
//! trunk for a given time from the start of swing of a diagonal pair, and what ground truth saw.

use crate::closed_loop::ClosedLoop;
use anyhow::{bail, ensure, Result};
use nalgebra::Vector3;
use rcf_control::controller::{Command, ControllerParams};
use rcf_sim::{Axes, Disturbance, DisturbanceKind, Start};

/// The application point of the lateral push: the centre of the trunk's right side, in the trunk
/// frame \[m\] (the trunk box is 1.0 × 0.34 × 0.18 m).
pub const TRUNK_SIDE_CENTRE: [f64; 3] = [0.0, -0.17, 0.0];

/// One push.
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
    /// The push starts at the start of swing of this leg's diagonal pair (0 = LF, i.e. LF/RH;
    /// 1 = RF, i.e. RF/LH) ...
    pub pair_leg: usize,
    /// ... plus this delay \[s\].
    pub delay: f64,
    /// Simulated time after the push starts at which the outcome is read \[s\].
    pub observe: f64,
}

impl PushSpec {
    /// The paper's lateral push: `force` newtons along +y at the trunk's side centre for 1 s from the
    /// start of swing of LF/RH.
    pub fn lateral(force: f64) -> Self {
        Self {
            force: Vector3::new(0.0, force, 0.0),
            point: Vector3::from(TRUNK_SIDE_CENTRE),
            torque: Vector3::zeros(),
            duration: 1.0,
            pair_leg: 0,
            delay: 0.0,
            observe: 4.0,
        }
    }

    /// The paper's yaw disturbance: a torque of `torque` N·m about the vertical for 1 s.
    pub fn yaw(torque: f64) -> Self {
        Self { force: Vector3::zeros(), torque: Vector3::new(0.0, 0.0, torque), ..Self::lateral(0.0) }
    }

    /// A horizontal push of `force` N for 1 s along `direction_deg` (0 forward, 90 left), at the
    /// point of the trunk that `rcf sweep` uses ([`crate::sweep::push_point`]).
    pub fn along(force: f64, direction_deg: f64) -> Self {
        let a = direction_deg.to_radians();
        Self {
            force: Vector3::new(force * a.cos(), force * a.sin(), 0.0),
            point: crate::sweep::push_point(direction_deg),
            ..Self::lateral(0.0)
        }
    }
}

/// One sample of a push trial's ground truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrunkSample {
    /// Time since the push started \[s\].
    pub t: f64,
    /// Trunk position (world) \[m\].
    pub position: Vector3<f64>,
    /// Roll, pitch, yaw (unwrapped) \[rad\].
    pub rpy: Vector3<f64>,
    /// The trunk's z axis in world coordinates.
    pub z_axis: Vector3<f64>,
}

/// What a push trial measured (ground truth, metrics only).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PushOutcome {
    /// The trunk fell (height below 0.35 m or |roll|, |pitch| above 45° at any time after the push).
    pub fell: bool,
    /// Largest |roll| after the push started \[rad\].
    pub max_roll: f64,
    /// Lateral displacement of the trunk from the push start to the end \[m\].
    pub lateral_displacement: f64,
    /// Yaw change from the push start to the end \[rad\] (unwrapped).
    pub yaw_displacement: f64,
    /// Samples every 10 ms from the push start (empty unless asked for).
    pub trace: Vec<TrunkSample>,
}

/// A trotting HyQ (in place, the default gait: 1.6 Hz, D_f 0.55, H_s 8 cm) after 2 s standing and
/// 3 s of trot, ready for a push.
/// An error if the robot falls before the push.
pub fn trotting_in_place(params: ControllerParams) -> Result<ClosedLoop> {
    trotting_in_place_with(params, rcf_sim::SimConfig::default())
}

/// [`trotting_in_place`] with a simulator configuration (contact, friction, sensors).
pub fn trotting_in_place_with(params: ControllerParams, config: rcf_sim::SimConfig) -> Result<ClosedLoop> {
    let mut cl = crate::closed_loop::hyq_on_flat_ground_with(params, config);
    let stand = cl.run_and_measure(2.0, 2.0)?;
    ensure!(!stand.fell, "the robot fell while standing up, before the push");
    cl.controller.set_command(Command { walk: true, forward_velocity: 0.0, ..Command::default() })?;
    let trot = cl.run_and_measure(5.0, 5.0)?;
    ensure!(!trot.fell, "the robot fell while starting to trot, before the push");
    Ok(cl)
}

/// Runs one push on a loop prepared by [`trotting_in_place`] (or any walking loop). An error if
/// the push asks for a force and a torque at once, or if no swing start of the pair comes within
/// 2 s.
pub fn push_trial(cl: &mut ClosedLoop, push: &PushSpec, record: bool) -> Result<PushOutcome> {
    let kind = match (push.force.norm() > 0.0, push.torque.norm() > 0.0) {
        (true, true) => {
            bail!("a push is a force or a torque, not both: force {:?}, torque {:?}", push.force, push.torque)
        }
        (true, false) => DisturbanceKind::Force { force: push.force, point: push.point },
        _ => DisturbanceKind::Torque { torque: push.torque },
    };
    let id = cl.world.add_disturbance(Disturbance {
        body: "trunk".into(),
        kind,
        axes: Axes::World,
        start: Start::OnTrigger,
        duration: push.duration,
    })?;
    let t_max = cl.world.time() + 2.0;
    ensure!(
        cl.step_until_swing_start(push.pair_leg, t_max)?,
        "no swing start of leg {} within 2 s (is the robot walking?)",
        push.pair_leg
    );
    let t_delay = cl.world.time() + push.delay;
    while cl.world.time() < t_delay - 1e-12 {
        cl.step()?;
    }
    cl.world.trigger_disturbance(id)?;
    let t0 = cl.world.time();
    let start = cl.world.truth().base_position;
    let mut yaw = cl.world.truth().base_orientation.euler_angles().2;
    let yaw0 = yaw;
    let mut unwrapped = yaw;
    let (mut fell, mut max_roll) = (false, 0.0f64);
    let mut trace = Vec::new();
    let mut k = 0usize;
    while cl.world.time() < t0 + push.observe - 1e-12 {
        cl.step()?;
        k += 1;
        let t = cl.world.truth();
        let (r, p, y) = t.base_orientation.euler_angles();
        unwrapped += crate::closed_loop::wrap_angle(y - yaw);
        yaw = y;
        max_roll = max_roll.max(r.abs());
        if crate::closed_loop::has_fallen(t) {
            fell = true;
        }
        if record && k % 10 == 0 {
            trace.push(TrunkSample {
                t: cl.world.time() - t0,
                position: t.base_position,
                rpy: Vector3::new(r, p, unwrapped),
                z_axis: t.base_orientation * Vector3::z(),
            });
        }
    }
    let end = cl.world.truth().base_position;
    Ok(PushOutcome { fell, max_roll, lateral_displacement: end.y - start.y, yaw_displacement: unwrapped - yaw0, trace })
}

/// Prepares a trotting loop with `params` and runs one push on it.
pub fn push_once(params: ControllerParams, push: &PushSpec, record: bool) -> Result<PushOutcome> {
    push_once_with(params, rcf_sim::SimConfig::default(), push, record)
}

/// [`push_once`] with a simulator configuration.
pub fn push_once_with(
    params: ControllerParams,
    config: rcf_sim::SimConfig,
    push: &PushSpec,
    record: bool,
) -> Result<PushOutcome> {
    let mut cl = trotting_in_place_with(params, config)?;
    push_trial(&mut cl, push, record)
}
