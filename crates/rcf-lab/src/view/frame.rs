//! One sample of a run as the page reads it: a flat run of `f32`s whose layout
//! ([`FrameLayout`]) is sent once with the scene.

use crate::closed_loop::ClosedLoop;
use crate::run_log::status_name;
use rcf_control::controller::{Fault, Status};
use rcf_dynamics::{self as dy, Model};
use rcf_sim::Engine;
use serde::Serialize;

/// Where each quantity sits in a sample (offsets in `f32`s); `stride` numbers per sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct FrameLayout {
    /// Numbers per sample.
    pub stride: usize,
    /// Simulated time \[s\].
    pub time: usize,
    /// Per body 7 numbers: world position \[m\] and orientation quaternion `[x, y, z, w]`.
    pub bodies: usize,
    /// Per foot the ground's force on it, world axes \[N\] (3 numbers).
    pub foot_force: usize,
    /// Per foot 1 if it touches the ground, else 0.
    pub contact: usize,
    /// Sum of the external pushes on the robot, world axes \[N\] (3).
    pub push_force: usize,
    /// Their moment about the trunk origin, world axes \[N·m\] (3).
    pub push_torque: usize,
    /// Trunk roll, pitch, yaw (Z-Y-X Euler angles, as in the CSV log) \[rad\] (3).
    pub rpy: usize,
    /// Trunk origin velocity, world axes \[m/s\] (3).
    pub velocity: usize,
    /// The controller's command: forward, lateral \[m/s\], yaw rate \[rad/s\] (3).
    pub command: usize,
    /// Per foot the capture-point offset fed to the CPG \[m\] (as the log's `dyc_*`).
    pub capture: usize,
    /// Per foot 1 if the controller has it in stance, else 0.
    pub stance: usize,
    /// Controller status as an index into [`STATUSES`].
    pub status: usize,
}

/// Every controller status, in the order of a sample's status number.
pub const STATUSES: [Status; 6] = [
    Status::StandingUp,
    Status::Standing,
    Status::Walking,
    Status::Stopping,
    Status::Fault(Fault::NonFiniteMeasurement),
    Status::Fault(Fault::NonFiniteTorque),
];

/// The names of [`STATUSES`] (as in the CSV log).
pub fn status_names() -> [&'static str; 6] {
    STATUSES.map(status_name)
}

impl FrameLayout {
    /// The layout for `bodies` bodies and `feet` feet.
    pub fn new(bodies: usize, feet: usize) -> Self {
        let mut at = 0;
        let mut take = |n: usize| {
            let start = at;
            at += n;
            start
        };
        let time = take(1);
        let bodies = take(7 * bodies);
        let foot_force = take(3 * feet);
        let contact = take(feet);
        let push_force = take(3);
        let push_torque = take(3);
        let rpy = take(3);
        let velocity = take(3);
        let command = take(3);
        let capture = take(feet);
        let stance = take(feet);
        let status = take(1);
        FrameLayout {
            stride: at,
            time,
            bodies,
            foot_force,
            contact,
            push_force,
            push_torque,
            rpy,
            velocity,
            command,
            capture,
            stance,
            status,
        }
    }
}

/// Index of `s` in [`STATUSES`].
fn status_index(s: Status) -> usize {
    STATUSES.iter().position(|x| *x == s).unwrap_or(0)
}

/// Computes samples of a closed loop: owns the kinematics buffers, so a capture allocates
/// nothing.
#[derive(Debug, Clone)]
pub struct FrameCapture {
    data: dy::Data,
    feet: Vec<Option<usize>>,
    layout: FrameLayout,
}

impl FrameCapture {
    /// A capture for the robot of `cl` with the feet `feet` (frame names, the controller's leg
    /// order; feet without a simulated contact get a zero force).
    pub fn new<E: Engine>(cl: &ClosedLoop<E>, feet: &[&str]) -> Self {
        let model = cl.world.model();
        FrameCapture {
            data: dy::Data::new(model),
            feet: feet.iter().map(|f| cl.world.contact_index(f)).collect(),
            layout: FrameLayout::new(model.njoints(), feet.len()),
        }
    }

    /// The layout of the samples.
    pub fn layout(&self) -> FrameLayout {
        self.layout
    }

    /// Appends one sample of the state of `cl` to `out` (`layout().stride` numbers).
    pub fn capture<E: Engine>(&mut self, cl: &ClosedLoop<E>, out: &mut Vec<f32>) -> dy::Result<()> {
        let model: &Model = cl.world.model();
        dy::forward_kinematics(model, &mut self.data, cl.world.q())?;
        let truth = cl.world.truth();
        let state = &cl.controller.state;
        let command = cl.controller.command();
        let push = |out: &mut Vec<f32>, v: &[f64]| out.extend(v.iter().map(|&x| x as f32));
        out.push(cl.world.time() as f32);
        for x in &self.data.world_x_joint {
            let q = x.quaternion();
            push(out, x.trans.as_slice());
            push(out, &[q.i, q.j, q.k, q.w]);
        }
        let contact = |ci: &Option<usize>| ci.and_then(|i| truth.contacts.get(i));
        for ci in &self.feet {
            push(out, contact(ci).map_or([0.0; 3], |c| c.force.into()).as_slice());
        }
        for ci in &self.feet {
            out.push(if contact(ci).is_some_and(|c| c.touching) { 1.0 } else { 0.0 });
        }
        let p = truth.base_position;
        let f = truth.disturbance_force;
        push(out, f.as_slice());
        push(out, (truth.disturbance_torque_origin - p.cross(&f)).as_slice());
        let (roll, pitch, yaw) = truth.base_orientation.euler_angles();
        push(out, &[roll, pitch, yaw]);
        push(out, truth.base_linear_velocity.as_slice());
        push(out, &[command.forward_velocity, command.lateral_velocity, command.yaw_rate]);
        for leg in 0..self.feet.len() {
            out.push(state.capture_offsets.get(leg).copied().unwrap_or(0.0) as f32);
        }
        for leg in 0..self.feet.len() {
            out.push(if state.stance.get(leg).copied().unwrap_or(false) { 1.0 } else { 0.0 });
        }
        out.push(status_index(state.status) as f32);
        Ok(())
    }
}
