//! The live simulation: a robot (HyQ by default, or any robot file) on flat ground in closed loop,
//! stepped in real time on its own thread, taking the page's requests between steps and publishing
//! a sample every 20 ms.

use super::protocol::{PushKind, Reply, Request, Settings, Switch};
use crate::closed_loop::ClosedLoop;
use crate::robot::Robot;
use crate::view::{FrameCapture, Scene};
use anyhow::{Context, Result};
use nalgebra::Vector3;
use rcf_control::controller::{Command, Controller, ControllerParams};
use rcf_control::cpg::Gait;
use rcf_control::output_filter::StepDepthMode;
use rcf_sim::{Disturbance, Start, Terrain};

/// Simulated (and wall-clock) time between two published samples \[s\].
pub const PUBLISH_INTERVAL: f64 = 0.02;

/// The name of a gait as the page writes it.
pub fn gait_name(g: Gait) -> &'static str {
    match g {
        Gait::Trot => "trot",
        Gait::Walk => "walk",
        Gait::Pace => "pace",
        Gait::Bound => "bound",
    }
}

/// The closed loop and what the page has set.
pub struct LiveSim {
    robot: Robot,
    cl: ClosedLoop,
    capture: FrameCapture,
    params: ControllerParams,
    command: Command,
    pushes: usize,
    sample: Vec<f32>,
}

impl LiveSim {
    /// HyQ standing up on flat ground with the default controller (push recovery off, as the
    /// controller's default).
    pub fn new() -> Result<Self> {
        Self::for_robot(Robot::shipped("hyq")?)
    }

    /// `robot` standing up on flat ground with its parameters (HyQ's defaults scaled for it) and
    /// its gait timing.
    pub fn for_robot(robot: Robot) -> Result<Self> {
        let (params, command) = (robot.controller_params(), Command { walk: false, ..robot.command() });
        Self::with(robot, params, command)
    }

    /// A fresh closed loop of `robot` with `params` and `command`.
    fn with(robot: Robot, params: ControllerParams, command: Command) -> Result<Self> {
        let mut cl =
            robot.on(Terrain::default(), params, robot.sim_config()).context("building the live simulation")?;
        cl.controller.set_command(command).context("setting the live command")?;
        let capture = FrameCapture::new(&cl, &foot_names(&robot));
        let sample = Vec::with_capacity(capture.layout().stride);
        Ok(Self { robot, cl, capture, params, command, pushes: 0, sample })
    }

    /// The scene the page draws.
    pub fn scene(&self) -> Scene {
        Scene::new(&self.scene_name(), self.cl.world.model(), &foot_names(&self.robot), self.cl.world.terrain())
    }

    /// The name the page shows (the robot's, then "(live)").
    pub fn scene_name(&self) -> String {
        format!("{} (live)", self.robot.name)
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.cl.world.time()
    }

    /// What the page has set.
    pub fn settings(&self) -> Settings {
        Settings {
            walk: self.command.walk,
            gait: gait_name(self.command.gait),
            drive: [self.command.forward_velocity, self.command.lateral_velocity, self.command.yaw_rate],
            push_recovery: self.params.push_recovery.enabled,
            kinematic_adjustment: self.params.kinematic_adjustment,
            adaptive_step_depth: self.params.filter.mode == StepDepthMode::Adaptive,
            pushes: self.pushes,
        }
    }

    /// Steps the closed loop until simulated time `t` \[s\]. A failed step (a fault the
    /// controller cannot continue from) restarts the run; the error says so.
    pub fn advance_to(&mut self, t: f64) -> Result<(), String> {
        while self.cl.world.time() < t - 1e-9 {
            if let Err(e) = self.cl.step() {
                let message = format!("the simulation stopped at t = {:.3} s ({e}); restarted", self.time());
                self.restart().map_err(|r| format!("{message}, but the restart failed: {r:#}"))?;
                return Err(message);
            }
        }
        Ok(())
    }

    /// The current sample (see [`crate::view::FrameLayout`]) as little-endian bytes.
    pub fn sample_bytes(&mut self) -> Result<Vec<u8>> {
        self.sample.clear();
        self.capture.capture(&self.cl, &mut self.sample)?;
        Ok(self.sample.iter().flat_map(|x| x.to_le_bytes()).collect())
    }

    /// Carries out a request; on error nothing changed.
    pub fn handle(&mut self, r: &Request) -> Reply {
        match self.apply(r) {
            Ok(message) => Reply::Ack { message, settings: self.settings() },
            Err(message) => Reply::Error { message },
        }
    }

    fn apply(&mut self, r: &Request) -> Result<String, String> {
        match r {
            Request::Drive { vx, vy, yaw_rate } => {
                let moving = *vx != 0.0 || *vy != 0.0 || *yaw_rate != 0.0;
                let c = Command {
                    walk: self.command.walk || moving,
                    forward_velocity: *vx,
                    lateral_velocity: *vy,
                    yaw_rate: *yaw_rate,
                    ..self.command
                };
                self.set_command(c)?;
                Ok(format!("drive vx {vx:.2} m/s, vy {vy:.2} m/s, yaw rate {yaw_rate:.2} rad/s"))
            }
            Request::Walk { on } => {
                self.set_command(Command { walk: *on, ..self.command })?;
                Ok(if *on { "walking" } else { "standing" }.to_string())
            }
            Request::Gait { name } => {
                let gait = Gait::from_name(name).map_err(|e| e.to_string())?;
                self.set_command(Command { gait, ..self.command })?;
                Ok(format!("gait {}", gait_name(gait)))
            }
            Request::Switch { name, on } => self.switch(*name, *on),
            Request::Push { kind, magnitude, duration } => self.push(*kind, *magnitude, *duration),
            Request::Reset {} => {
                self.restart().map_err(|e| format!("reset failed: {e:#}"))?;
                Ok("reset".to_string())
            }
        }
    }

    /// Gives the controller `c` (it may refuse: then nothing changes).
    fn set_command(&mut self, c: Command) -> Result<(), String> {
        self.cl.controller.set_command(c).map_err(|e| format!("the controller refused the command: {e}"))?;
        self.command = c;
        Ok(())
    }

    /// Flips a controller switch: a new controller with the new parameters takes over the old
    /// one's state and command, so the robot carries on.
    fn switch(&mut self, name: Switch, on: bool) -> Result<String, String> {
        let mut params = self.params;
        match name {
            Switch::PushRecovery => params.push_recovery.enabled = on,
            Switch::KinematicAdjustment => params.kinematic_adjustment = on,
            Switch::AdaptiveStepDepth => {
                params.filter.mode = if on { StepDepthMode::Adaptive } else { StepDepthMode::Fixed }
            }
        }
        let model = self.cl.world.model().clone();
        let binding = self.cl.controller.binding().clone();
        let mut c = Controller::with_binding(model, binding, ControllerParams { dt: self.cl.world.dt(), ..params })
            .map_err(|e| format!("the controller refused the switch: {e}"))?;
        c.state = self.cl.controller.state.clone();
        c.set_command(self.command).map_err(|e| format!("the controller refused the switch: {e}"))?;
        self.cl.controller = c;
        self.params = params;
        Ok(format!("{name:?} {}", if on { "on" } else { "off" }))
    }

    /// Starts a push on the base link (HyQ's trunk) at the next step.
    fn push(&mut self, kind: PushKind, magnitude: f64, duration: f64) -> Result<String, String> {
        let yaw = self.cl.world.truth().base_orientation.euler_angles().2;
        let d = match kind {
            PushKind::Lateral => {
                let f = Vector3::new(-yaw.sin(), yaw.cos(), 0.0) * magnitude;
                Disturbance::force(&self.robot.base_link, Vector3::zeros(), f, Start::OnTrigger, duration)
            }
            PushKind::Yaw => Disturbance::torque(
                &self.robot.base_link,
                Vector3::new(0.0, 0.0, magnitude),
                Start::OnTrigger,
                duration,
            ),
        };
        let world = &mut self.cl.world;
        let id = world.add_disturbance(d).map_err(|e| format!("the simulator refused the push: {e}"))?;
        world.trigger_disturbance(id).map_err(|e| format!("the simulator refused the push: {e}"))?;
        self.pushes += 1;
        let unit = if kind == PushKind::Lateral { "N" } else { "N·m" };
        Ok(format!(
            "push {} {kind:?} {magnitude:.0} {unit} for {duration:.2} s at t = {:.3} s",
            self.pushes,
            self.time()
        ))
    }

    /// A fresh run with the same switches and gait, standing up again with a zero command.
    fn restart(&mut self) -> Result<()> {
        let c = Command { walk: false, forward_velocity: 0.0, lateral_velocity: 0.0, yaw_rate: 0.0, ..self.command };
        *self = Self::with(self.robot.clone(), self.params, c)?;
        Ok(())
    }
}

/// The robot's foot frame names, in the paper's leg order.
fn foot_names(robot: &Robot) -> [&str; 4] {
    std::array::from_fn(|i| robot.legs[i].foot.as_str())
}
