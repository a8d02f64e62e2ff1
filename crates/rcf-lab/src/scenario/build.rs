//! Building a scenario: [`Scenario::build`] turns a checked [`Scenario`] into a [`ScenarioRun`]
//! in named steps — the robot, the terrain, the world with the robot resting on it, the pushes,
//! the controller with the file's switches and gains, and the command schedule.

use super::error::fmt_num;
use super::run::{PendingPush, PushStart, Pushes, Scheduled};
use super::schema::{
    AxesName, CaptureModelName, InverseDynamicsLegs, NoiseLevel, Pair, SensorFaultKind, StanceModelName, TerrainKind,
};
use super::{Scenario, ScenarioError, ScenarioRun};
use crate::closed_loop::{ClosedLoop, START_PENETRATION};
use crate::sensor_faults::{FaultKind, FaultWindow, SensorFaults};
use rcf_control::controller::{Command, ControlError, ControllerParams, StanceModel};
use rcf_control::cpg::CpgError;
use rcf_control::output_filter::StepDepthMode;
use rcf_control::push_recovery::CaptureModel;
use rcf_control::robot::LegNames;
use rcf_dynamics::Model;
use rcf_sim::terrain::Aabb;
use rcf_sim::{Disturbance, DisturbanceKind, Engine, SensorConfig, SimConfig, Start, Terrain, World};

/// What a robot must be for the controller to drive it (the `expected` of a robot error).
const QUADRUPED: &str = "a quadruped the controller can drive (free-flyer base; HyQ's joint names; legs lf, rf, lh, \
                         rh with HAA, HFE, KFE joints; feet lf_foot…rh_foot with collision spheres)";

/// The robot of a scenario before it is placed.
struct Robot {
    model: Model,
    /// Its standing pose (`q`), base at the origin.
    standing: Vec<f64>,
    /// The key it came from (`robot.model`, `robot.urdf` or `robot.name`), for errors.
    key: &'static str,
    /// Its legs' names, base link, scaled parameters and fall height (HyQ's for a bare URDF).
    spec: RobotDefaults,
}

/// What a scenario's robot brings besides its model: HyQ's values unless a robot file says.
struct RobotDefaults {
    legs: [LegNames; 4],
    base_link: String,
    params: ControllerParams,
    /// The gait's defaults (step frequency and height) for what `[gait]` leaves out.
    command: Command,
    sim: SimConfig,
    fall_height: f64,
}

impl RobotDefaults {
    fn hyq() -> Self {
        Self {
            legs: rcf_control::robot::hyq_leg_names(),
            base_link: "trunk".into(),
            params: ControllerParams::default(),
            command: Command::default(),
            sim: SimConfig::default(),
            fall_height: crate::closed_loop::FALL_HEIGHT,
        }
    }
}

impl Scenario {
    /// Builds the run: robot, terrain, world (robot at the origin resting on the terrain),
    /// pushes, controller with the scenario's switches and gains, commands.
    pub fn build(&self) -> Result<ScenarioRun, ScenarioError> {
        self.build_on(Ok)
    }

    /// [`Self::build`] on another engine: `engine` turns the placed rcf-sim world (robot resting
    /// on the terrain, at t = 0) into it, before the pushes are added.
    pub fn build_on<E: Engine>(
        &self,
        engine: impl FnOnce(World) -> Result<E, ScenarioError>,
    ) -> Result<ScenarioRun<E>, ScenarioError> {
        self.validate()?;
        let robot = self.robot()?;
        let terrain = self.terrain()?;
        let key = robot.key;
        let (legs, base_link, fall_height, defaults) =
            (robot.spec.legs.clone(), robot.spec.base_link.clone(), robot.spec.fall_height, robot.spec.command);
        let params = self.controller_params_from(robot.spec.params);
        let mut world = engine(self.place_robot(robot, terrain)?)?;
        let pushes = self.add_pushes(&mut world, &base_link)?;
        let mut cl = ClosedLoop::with_legs(world, &legs, params).map_err(|e| self.robot_err(key, e))?;
        cl.fall_height = fall_height;
        cl.faults = self.sensor_faults();
        let schedule = self.commands(&mut cl, &defaults)?;
        Ok(ScenarioRun::start(self, cl, schedule, pushes))
    }

    /// An error about the robot at `key`: not a quadruped the controller can drive, because of
    /// `why`.
    fn robot_err(&self, key: &str, why: impl ToString) -> ScenarioError {
        self.err(key, QUADRUPED, why.to_string())
    }

    /// `[robot]`: the embedded HyQ or the URDF file (relative to the scenario's directory) and
    /// its SRDF-style standing pose.
    fn robot(&self) -> Result<Robot, ScenarioError> {
        if let Some(name) = &self.robot.name {
            let path = self.origin.dir.join(name);
            let arg = if name.ends_with(".toml") { path.to_string_lossy().into_owned() } else { name.clone() };
            let r = crate::robot::Robot::named_or_file(&arg)
                .map_err(|e| self.err("robot.name", "a shipped robot or a robot file", e.to_string()))?;
            let spec = RobotDefaults {
                params: r.controller_params(),
                command: r.command(),
                sim: r.sim_config(),
                fall_height: crate::closed_loop::FALL_HEIGHT * r.scale.height,
                legs: r.legs,
                base_link: r.base_link,
            };
            return Ok(Robot { model: r.model, standing: r.standing, key: "robot.name", spec });
        }
        let (model, key) = match &self.robot.urdf {
            None => (rcf_dynamics::hyq::model(), "robot.model"),
            Some(p) => {
                let path = if p.is_absolute() { p.clone() } else { self.origin.dir.join(p) };
                let m = rcf_dynamics::model_from_urdf_file(&path, rcf_dynamics::RootJoint::FreeFlyer).map_err(|e| {
                    self.err("robot.urdf", "a URDF file that loads", format!("{}: {e}", path.display()))
                })?;
                (m, "robot.urdf")
            }
        };
        let standing = rcf_dynamics::hyq::pose(&model, "standing")
            .map_err(|e| self.robot_err(key, format!("no standing pose: {e}")))?;
        Ok(Robot { model, standing, key, spec: RobotDefaults::hyq() })
    }

    /// `[terrain]` as the simulator's terrain.
    fn terrain(&self) -> Result<Terrain, ScenarioError> {
        let t = &self.terrain;
        let height = t.height.unwrap_or(0.0);
        match t.kind {
            TerrainKind::Flat => Ok(Terrain::Flat { height }),
            TerrainKind::Incline => Terrain::incline(t.roll.unwrap_or(0.0), t.pitch.unwrap_or(0.0), height),
            TerrainKind::Boxes => {
                let boxes =
                    t.boxes.iter().flatten().map(|b| Aabb::on_floor(b.x[0], b.x[1], b.y[0], b.y[1], height, b.height));
                Terrain::boxes(height, boxes.collect())
            }
            TerrainKind::Rough => Terrain::rough(t.seed.unwrap_or(self.seed), &self.rough_config()),
        }
        .map_err(|e| self.terrain_err(e))
    }

    /// The simulator's configuration: the robot's (`robot`) with the file's sensor noise (scaled),
    /// encoder bias, delays and seed.
    fn sim_config(&self, robot: SimConfig) -> SimConfig {
        let spec = &self.sensors;
        let mut sensors = match spec.noise {
            NoiseLevel::None => SensorConfig::default(),
            NoiseLevel::Typical => SensorConfig::typical(),
        };
        if let Some(k) = spec.noise_scale {
            for n in [&mut sensors.joint_position, &mut sensors.joint_velocity, &mut sensors.joint_torque] {
                n.std *= k;
            }
            for n in
                [&mut sensors.imu_orientation, &mut sensors.imu_angular_velocity, &mut sensors.imu_linear_acceleration]
            {
                n.std *= k;
            }
        }
        if let Some(b) = spec.encoder_bias {
            sensors.joint_position.bias = b;
        }
        sensors.encoder_delay = spec.encoder_delay.unwrap_or(sensors.encoder_delay);
        sensors.imu_delay = spec.imu_delay.unwrap_or(sensors.imu_delay);
        SimConfig { sensors, seed: spec.seed.unwrap_or(self.seed), ..robot }
    }

    /// The injected sensor faults of `sensors.fault`.
    fn sensor_faults(&self) -> SensorFaults {
        let windows = self.sensors.fault.iter().map(|f| {
            let v = f.value.unwrap_or(0.0);
            let kind = match f.kind {
                SensorFaultKind::Dropout => FaultKind::Dropout,
                SensorFaultKind::Stuck => FaultKind::Stuck,
                SensorFaultKind::Offset => FaultKind::Offset(v),
                SensorFaultKind::Noise => FaultKind::Noise(v),
                SensorFaultKind::ImuRate => FaultKind::ImuRate(v),
            };
            FaultWindow { kind, at: f.at, duration: f.duration }
        });
        SensorFaults::new(windows.collect())
    }

    /// The world with the robot at the origin in the pose of `closed_loop::hyq_on` (feet
    /// [`START_PENETRATION`] into the plane z = 0), then lifted until its deepest foot is as deep in this terrain as it
    /// would be in that plane (no lift on flat ground at height 0: the same start). On an incline
    /// the trunk is tilted parallel to the plane before the lift (the pose's feet all on it: a
    /// robot set down on the slope, not dropped onto its downhill feet).
    fn place_robot(&self, robot: Robot, terrain: Terrain) -> Result<World, ScenarioError> {
        let Robot { model, standing: mut q, key, spec } = robot;
        let mut world = World::new(model, terrain, self.sim_config(spec.sim)).map_err(|e| self.robot_err(key, e))?;
        let model = world.model();
        let frames = spec.legs.iter().filter_map(|l| model.frame_id(&l.foot).ok()).collect::<Vec<_>>();
        let feet: Vec<usize> = frames.iter().filter_map(|&f| world.foot_contact(f)).collect();
        if feet.len() != 4 {
            return Err(self.robot_err(key, "no collision spheres on the feet"));
        }
        let radius = world.contact_points()[feet[0]].radius;
        q[2] += radius - START_PENETRATION;
        let v = vec![0.0; world.model().nv];
        world.set_state(&q, &v).map_err(|e| self.robot_err(key, e))?;
        let target = deepest_foot(&world, &feet, radius).flat;
        if self.terrain.kind == TerrainKind::Incline {
            let (roll, pitch) = (self.terrain.roll.unwrap_or(0.0), self.terrain.pitch.unwrap_or(0.0));
            let c = nalgebra::UnitQuaternion::from_euler_angles(roll, pitch, 0.0).coords;
            q[3..7].copy_from_slice(&[c[0], c[1], c[2], c[3]]);
            world.set_state(&q, &v).map_err(|e| self.robot_err(key, e))?;
        }
        for _ in 0..4 {
            let d = deepest_foot(&world, &feet, radius);
            if (d.penetration - target).abs() < 1e-9 {
                break;
            }
            q[2] += (d.penetration - target) / d.normal_z.max(0.1);
            world.set_state(&q, &v).map_err(|e| self.robot_err(key, e))?;
        }
        Ok(world)
    }

    /// Adds every `[[disturbance]]` to `world` (timed ones start by themselves; swing-triggered
    /// ones wait for [`ScenarioRun::step`] to trigger them).
    fn add_pushes<E: Engine>(&self, world: &mut E, base_link: &str) -> Result<Pushes, ScenarioError> {
        let mut pushes = Pushes::default();
        for (i, d) in self.disturbances.iter().enumerate() {
            let axes = match d.axes {
                AxesName::World => rcf_sim::Axes::World,
                AxesName::Body => rcf_sim::Axes::Body,
            };
            let kind = match (d.force, d.torque) {
                (Some(f), _) => DisturbanceKind::Force { force: f.into(), point: d.point.unwrap_or([0.0; 3]).into() },
                (None, t) => DisturbanceKind::Torque { torque: t.unwrap_or([0.0; 3]).into() },
            };
            let start = match d.at {
                Some(t) => Start::At(t),
                None => Start::OnTrigger,
            };
            let id = world
                .add_disturbance(Disturbance { body: base_link.into(), kind, axes, start, duration: d.duration })
                .map_err(|e| self.err(&format!("disturbance[{i}]"), "a valid disturbance", e.to_string()))?;
            let how = match d.at {
                Some(t) => PushStart::At(t),
                None => {
                    let leg = d.at_swing_start.unwrap_or(Pair::LfRh).leg();
                    pushes.pending.push(PendingPush { id, leg, after: d.after.unwrap_or(0.0), fired_at: None });
                    PushStart::OnSwingStart(pushes.pending.len() - 1)
                }
            };
            pushes.starts.push(how);
        }
        Ok(pushes)
    }

    /// The controller's parameters the scenario asks for: [`ControllerParams::default`], changed
    /// only where `[controller]` says.
    pub fn controller_params(&self) -> ControllerParams {
        self.controller_params_from(ControllerParams::default())
    }

    /// The robot's parameters `p` (HyQ's defaults, or scaled from them by a robot file) changed
    /// where `[controller]` says.
    fn controller_params_from(&self, mut p: ControllerParams) -> ControllerParams {
        let c = &self.controller;
        set(&mut p.push_recovery.enabled, c.push_recovery);
        if let Some(m) = c.capture_model {
            p.push_recovery.model = match m {
                CaptureModelName::Lip => CaptureModel::Lip,
                CaptureModelName::StiffStance => CaptureModel::StiffStance,
            };
        }
        set(&mut p.push_recovery.gain, c.push_recovery_gain);
        if let Some(false) = c.push_recovery_disturbance {
            p.push_recovery.disturbance_tau = None;
        }
        set(&mut p.push_recovery.stance_yaw_balance, c.push_recovery_yaw_balance);
        if let Some(x) = c.push_recovery_sagittal_offset {
            p.push_recovery.sagittal_max_offset = Some(x);
        }
        if let Some(m) = c.push_recovery_workspace_margin {
            p.push_recovery.workspace_margin = Some(m);
        }
        if let Some(lever) = c.push_recovery_yaw_lever {
            p.push_recovery.yaw_lever = Some(lever);
        }
        set(&mut p.kinematic_adjustment, c.kinematic_adjustment);
        set(&mut p.ground_plane.enabled, c.ground_plane);
        set(&mut p.stumble.enabled, c.stumble_reflex);
        set(&mut p.careful_gait.enabled, c.careful_gait);
        set(&mut p.filter.swing_from_foot, c.swing_from_foot);
        set(&mut p.kinematic_adjustment_gain, c.kinematic_adjustment_gain);
        set(&mut p.trunk.enabled, c.trunk_controller);
        if let Some(adaptive) = c.adaptive_step_depth {
            p.filter.mode = if adaptive { StepDepthMode::Adaptive } else { StepDepthMode::Fixed };
        }
        set(&mut p.stance_width, c.stance_width);
        set(&mut p.inverse_dynamics, c.inverse_dynamics);
        if let Some(legs) = c.inverse_dynamics_legs {
            p.id_loaded_legs_only = legs == InverseDynamicsLegs::Loaded;
        }
        if let Some(m) = c.stance_model {
            p.stance_model = match m {
                StanceModelName::Pendulum => StanceModel::Pendulum,
                StanceModelName::Rigid => StanceModel::Rigid,
            };
        }
        set(&mut p.kp_stance, c.kp_stance);
        set(&mut p.kd_stance, c.kd_stance);
        set(&mut p.kp_swing, c.kp_swing);
        set(&mut p.kd_swing, c.kd_swing);
        set(&mut p.trunk.kp_roll, c.trunk_kp_roll);
        set(&mut p.trunk.kd_roll, c.trunk_kd_roll);
        set(&mut p.trunk.kp_pitch, c.trunk_kp_pitch);
        set(&mut p.trunk.kd_pitch, c.trunk_kd_pitch);
        set(&mut p.trunk.kp_height, c.trunk_kp_height);
        set(&mut p.trunk.kd_height, c.trunk_kd_height);
        p
    }

    /// The command schedule: the robot stands with the scenario's gait parameters (those it
    /// leaves out from the robot's `defaults`) until the first entry; every entry is checked by
    /// the controller now (on a copy) so that a run never fails on one.
    fn commands<E: Engine>(&self, cl: &mut ClosedLoop<E>, defaults: &Command) -> Result<Vec<Scheduled>, ScenarioError> {
        let g = &self.gait;
        let base = Command {
            walk: false,
            gait: g.kind.gait(),
            step_height: g.step_height.unwrap_or(defaults.step_height),
            duty_factor: g.duty_factor,
            step_frequency_hz: g.step_frequency_hz.unwrap_or(defaults.step_frequency_hz),
            cadence: g.cadence.mode(),
            ..Command::default()
        };
        cl.controller.set_command(base).map_err(|e| self.control_err(e, None))?;
        let mut schedule = Vec::with_capacity(g.schedule.len());
        for (i, entry) in g.schedule.iter().enumerate() {
            let command = Command {
                walk: entry.walk,
                forward_velocity: entry.vx,
                lateral_velocity: entry.vy,
                yaw_rate: entry.yaw_rate,
                ..base
            };
            cl.controller.clone().set_command(command).map_err(|e| self.control_err(e, Some(i)))?;
            let line = self.origin.map.line_of(&format!("gait.schedule[{i}]"));
            schedule.push(Scheduled { at: entry.at, command, line });
        }
        Ok(schedule)
    }

    /// A refused command as an error at its key (`gait.<field>`, or for the velocities of
    /// schedule entry `entry`, `gait.schedule[i].vx` …).
    fn control_err(&self, e: ControlError, entry: Option<usize>) -> ScenarioError {
        let field_key = |field: &str| -> String {
            match (field, entry) {
                ("forward_velocity", Some(i)) => format!("gait.schedule[{i}].vx"),
                ("lateral_velocity", Some(i)) => format!("gait.schedule[{i}].vy"),
                ("yaw_rate", Some(i)) => format!("gait.schedule[{i}].yaw_rate"),
                (f, _) => format!("gait.{f}"),
            }
        };
        match e {
            ControlError::Command { field, value, expected } => self.err(&field_key(field), expected, fmt_num(value)),
            ControlError::Cpg(CpgError::OutOfRange { name, value, expected }) => {
                self.err(&field_key(name), expected, fmt_num(value))
            }
            e => self.err("gait", "a command the controller accepts", e.to_string()),
        }
    }
}

/// `*dst = v` if the file gave a value.
fn set<T>(dst: &mut T, v: Option<T>) {
    if let Some(x) = v {
        *dst = x;
    }
}

/// The deepest foot of the robot in `world` (`feet`: the feet's contact points, spheres of
/// `radius`).
struct DeepestFoot {
    /// Its penetration into the terrain \[m\].
    penetration: f64,
    /// The vertical component of the terrain normal there.
    normal_z: f64,
    /// The largest penetration a foot's sphere would have into the plane z = 0 (from the
    /// terrain's closest point) \[m\].
    flat: f64,
}

fn deepest_foot(world: &World, feet: &[usize], radius: f64) -> DeepestFoot {
    let c = &world.truth().contacts;
    let pen = feet.iter().map(|&i| c[i].penetration).fold(f64::MIN, f64::max);
    let k = feet.iter().copied().find(|&i| c[i].penetration == pen).unwrap_or(feet[0]);
    let flat = feet
        .iter()
        .map(|&i| radius - (c[i].point.z + c[i].normal.z * (radius - c[i].penetration)))
        .fold(f64::MIN, f64::max);
    DeepestFoot { penetration: pen, normal_z: c[k].normal.z, flat }
}
