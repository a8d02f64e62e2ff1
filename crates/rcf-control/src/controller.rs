//! The controller: the paper's Fig. 2 wired into one `step` per control tick.
//!
//! Inputs are what a real robot measures ([`Measurement`]: joint encoders and torques, an IMU);
//! the output is joint torques plus the desired joint positions and velocities for logging. The
//! controller never sees simulator ground truth.
//!
//! [`Controller::step`] runs Fig. 2's blocks in order, one method each: the trunk attitude from the
//! IMU; the status machine; *motion generation* (Sec. III): push recovery's capture points
//! (Eqs. 28–29) feeding the CPG and its output filters (Eqs. 1–9), the kinematic adjustment
//! (Sec. III-B) and the leg IK (`k⁻¹`); *motion control* (Sec. IV): the velocity estimate (Eq. 30),
//! the trunk controller (Eqs. 10–17), the rigid-body terms with touchdown detection (Sec. III-A)
//! and the inverse-dynamics feed-forward (Sec. III-C); and the joint PD with torque saturation.

use crate::cadence::{
    blend, cadence_for_speed, careful_cadence, command_speed, Cadence, CadenceChange, CadenceMode, CarefulGaitParams,
};
use crate::coords::{config, dynamics, leg_joints, leg_values, trunk, NV};
use crate::cpg::{pattern_distance, step_lags_toward, Cpg, CpgError, CpgParams, CpgState, Gait};
use crate::ground_plane::{GroundPlane, GroundPlaneParams};
use crate::inverse_dynamics::contact_consistent_torques;
use crate::kinematic_adjustment::{held, horizontal_to_base, world_to_horizontal, Attitude, LegAttitude};
use crate::leg_ik::{leg_jacobian_inverse, LegGeometry};
use crate::output_filter::{sigma_f2, FilterParams, LegFilter, StepDepthMode, SwingStart};
use crate::plausibility::{PlausibilityParams, SensorCheck};
use crate::push_recovery::{
    capture_offsets_with, capture_time, external_acceleration, pendulum_acceleration, CaptureModel, PushRecoveryParams,
    TrunkMotion,
};
use crate::robot::{LegNames, RobotBinding};
use crate::stumble::{is_side_strike, recedes_from_a_face, ReflexInput, StumbleParams, StumbleReflex};
use crate::touchdown::{foot_force_from_torques, load_timer, MeasuredAcceleration, TouchdownParams};
use crate::trunk::{fuse_velocity, leg_odometry, stance_jacobian, trunk_torques, BaseRotation, TrunkParams};
use nalgebra::{DMatrix, Matrix3, SMatrix, SVector, UnitQuaternion, Vector3};
use rcf_dynamics::{self as dy, DynamicsError, Model, ReferenceFrame};
use thiserror::Error;

/// Number of actuated joints (4 legs × HAA, HFE, KFE). Joint arrays that cross the controller's
/// interface ([`Measurement`], [`Output`]) are in the model's joint order; the controller's own
/// (its state, [`TorqueParts`], [`JointTargets`]) in the paper's leg order LF, RF, LH, RH
/// ([`crate::robot`]).
pub use crate::coords::NJ;

/// The IMU reading, as a robot gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Imu {
    /// Orientation of the trunk in the world (gravity-aligned, yaw arbitrary).
    pub orientation: UnitQuaternion<f64>,
    /// Angular velocity, trunk frame \[rad/s\].
    pub angular_velocity: Vector3<f64>,
    /// Specific force (acceleration minus gravity), trunk frame \[m/s²\].
    pub linear_acceleration: Vector3<f64>,
}

/// One tick of sensor data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Robot clock \[s\].
    pub time: f64,
    /// Joint positions \[rad\], in the model's joint order (its velocity order after the base).
    pub joint_position: [f64; NJ],
    /// Joint velocities \[rad/s\].
    pub joint_velocity: [f64; NJ],
    /// Measured joint torques \[N·m\].
    pub joint_torque: [f64; NJ],
    /// The trunk IMU.
    pub imu: Imu,
}

impl Measurement {
    fn is_finite(&self) -> bool {
        let j = self.joint_position.iter().chain(&self.joint_velocity).chain(&self.joint_torque).all(|x| x.is_finite());
        let q = self.imu.orientation.coords.iter().all(|x| x.is_finite());
        let w = self.imu.angular_velocity.iter().chain(self.imu.linear_acceleration.iter()).all(|x| x.is_finite());
        j && q && w && self.time.is_finite()
    }
}

/// What the user asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Walk (true) or stand (false).
    pub walk: bool,
    /// Gait.
    pub gait: Gait,
    /// Step height `H_s` \[m\].
    pub step_height: f64,
    /// Duty factor `D_f` ∈ (0, 1).
    pub duty_factor: f64,
    /// Step frequency \[Hz\].
    pub step_frequency_hz: f64,
    /// Forward velocity `V_f` \[m/s\] (horizontal frame x).
    pub forward_velocity: f64,
    /// Lateral velocity \[m/s\] (horizontal frame y).
    pub lateral_velocity: f64,
    /// Yaw rate \[rad/s\].
    pub yaw_rate: f64,
    /// The ellipses' shift backward along each leg's stance velocity, as a fraction of its step
    /// length (default 0: centred on the ellipse origin), in \[0, 0.25\]. DEVIATION (beyond the
    /// paper): at speed the stance legs' vertical force peaks early in the stance, when a foot
    /// placed ahead of its hip pushes the trunk back; placing the sweep further back removes that
    /// braking (docs/speed.md).
    pub stance_shift: f64,
    /// Whether `step_height`, `duty_factor`, `step_frequency_hz` and `stance_shift` are the
    /// user's ([`CadenceMode::Fixed`], the default) or follow the speed
    /// ([`CadenceMode::FromSpeed`]: [`crate::cadence`]'s rule at the ramped velocity command,
    /// every tick).
    pub cadence: CadenceMode,
}

impl Default for Command {
    /// Stand; when walking, the paper's trot (H_s 0.08, D_f 0.55, 1.604 Hz ⇔ L_s 0.12 at 0.35 m/s).
    fn default() -> Self {
        Self {
            walk: false,
            gait: Gait::Trot,
            step_height: 0.08,
            duty_factor: 0.55,
            step_frequency_hz: 0.35 * 0.55 / 0.12,
            forward_velocity: 0.0,
            lateral_velocity: 0.0,
            yaw_rate: 0.0,
            stance_shift: 0.0,
            cadence: CadenceMode::Fixed,
        }
    }
}

impl Command {
    /// The command with its cadence fields set to the rule's at `speed` \[m/s\] for a robot of
    /// stance height `stance_height` \[m\] when it follows the speed; unchanged when fixed.
    pub fn with_cadence_at(self, speed: f64, stance_height: f64) -> Command {
        if self.cadence == CadenceMode::Fixed {
            return self;
        }
        self.with_cadence(&cadence_for_speed(self.gait, speed, stance_height))
    }

    /// The command with the cadence fields of `c`.
    pub fn with_cadence(self, c: &Cadence) -> Command {
        Command {
            step_height: c.step_height,
            duty_factor: c.duty_factor,
            step_frequency_hz: c.step_frequency_hz,
            stance_shift: c.stance_shift,
            ..self
        }
    }

    /// The command's cadence fields.
    pub fn cadence_fields(&self) -> Cadence {
        Cadence {
            step_frequency_hz: self.step_frequency_hz,
            duty_factor: self.duty_factor,
            step_height: self.step_height,
            stance_shift: self.stance_shift,
        }
    }
}

/// Why the controller refused a command or a configuration, or failed a tick.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ControlError {
    /// Bad CPG parameters.
    #[error(transparent)]
    Cpg(#[from] CpgError),
    /// The model's legs do not have the expected structure.
    #[error(transparent)]
    Leg(#[from] crate::leg_ik::LegError),
    /// A command outside the feasible range.
    #[error("command {field} = {value}: expected {expected}")]
    Command {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The valid range.
        expected: String,
    },
    /// A configuration parameter outside its range.
    #[error("controller parameter {field} = {value}: expected {expected}")]
    Param {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The valid range.
        expected: &'static str,
    },
    /// A model whose velocity vector is not a free-flyer base and four 3-joint legs.
    #[error(
        "model with nv = {nv}: the controller expects {expected} (a free-flyer base and four legs of three joints)"
    )]
    ModelSize {
        /// The model's number of generalised velocities.
        nv: usize,
        /// What the controller needs.
        expected: usize,
    },
    /// A rigid-body algorithm of the controller's own model failed during a tick (the inverse
    /// dynamics, the touchdown estimate or a foot Jacobian).
    #[error("controller dynamics: {0}")]
    Dynamics(#[from] DynamicsError),
}

/// What the controller is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Moving the feet from where they are to the nominal stance.
    StandingUp,
    /// Standing on four feet.
    Standing,
    /// Walking.
    Walking,
    /// Walking to a halt: the velocity ramps to zero, then the gait ends with four feet down.
    Stopping,
    /// A fault: the last valid targets are held with damping.
    Fault(Fault),
}

/// Faults reported in the status.
///
/// The reaction to a measurement fault (non-finite or implausible, [`crate::plausibility`]): the
/// tick uses the last valid measurement and reports the fault in [`Output::status`], while the
/// status machine and the gait carry on (a short fault is ridden through); once the fault has
/// lasted [`PlausibilityParams::hold_time`] the controller only damps the joints (`−kd_stance q̇`,
/// from the current velocities where they are plausible), so that the robot sits down slowly
/// instead of acting on garbage. When the data is sane again after damping, the robot stands up
/// again from where its feet are (over `stand_up_time`) and walks again if the command says so.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// A sensor value was not finite; the tick used the last valid measurement.
    NonFiniteMeasurement,
    /// The dynamics produced a non-finite torque; damping only.
    NonFiniteTorque,
    /// An encoder read beyond its joint's limits by more than the margin.
    EncoderOutOfRange {
        /// The joint (leg order LF, RF, LH, RH; HAA, HFE, KFE each).
        joint: usize,
    },
    /// An encoder's step between ticks is not explained by its measured velocity.
    EncoderJump {
        /// The joint.
        joint: usize,
    },
    /// An encoder stayed bit-identical while its joint's torque changed.
    EncoderFrozen {
        /// The joint.
        joint: usize,
    },
    /// An IMU rate or specific force beyond physical bounds.
    ImuImplausible,
}

/// Controller parameters (SI units). Defaults in [`ControllerParams::default`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerParams {
    /// Control period \[s\] (default 1 ms).
    pub dt: f64,
    /// Ellipse-origin height below the trunk origin, `z_p0` \[m\] (default 0.58, the standing height).
    pub stance_height: f64,
    /// Lateral position of the ellipse origins from the trunk's centre line \[m\] (default 0.33).
    pub stance_width: f64,
    /// Longitudinal position of the ellipse origins \[m\] (default 0.3735, under the hips).
    pub stance_length: f64,
    /// Horizontal offset of the centre of the four ellipse origins from the trunk origin \[m\].
    /// `None` (the default): computed by [`Controller::new`] as the horizontal position of the
    /// robot's centre of mass in the nominal stance, so that both diagonal support lines of a trot
    /// pass under the CoM (HyQ's CoM is 3.9 cm ahead of and 1.5 cm left of the trunk origin;
    /// uncentred, gravity rocks the trunk about each diagonal). The value in force is
    /// [`NominalStance::offset`].
    pub stance_offset: Option<[f64; 2]>,
    /// Output filter.
    pub filter: FilterParams,
    /// Kinematic adjustment on/off (default on).
    pub kinematic_adjustment: bool,
    /// Scale of the compensated angles (default 1 = full, the paper's figures).
    pub kinematic_adjustment_gain: f64,
    /// Joint PD stiffness in swing \[N·m/rad\] (default 250).
    pub kp_swing: f64,
    /// Joint PD damping in swing \[N·m·s/rad\] (default 8).
    pub kd_swing: f64,
    /// Joint PD stiffness in stance \[N·m/rad\] (default 750). The paper gives no gains; HyQ's
    /// hydraulic joints are stiff. Calibrated once on Table I's push-recovery-off column with the
    /// pendulum stance model (100 and 200 N·m from LF/RH's swing start, paper 31.5° and 60.2°;
    /// `push_table yaw --kp-stance K`): 300 gives 74° / 146°, 750 gives 34° / 62°. The
    /// push-recovery-on column, the lateral pushes and the other pair are then the test
    /// (docs/paper-map.md).
    pub kp_stance: f64,
    /// Joint PD damping in stance \[N·m·s/rad\] (default 10).
    pub kd_stance: f64,
    /// Inverse-dynamics feed-forward on/off (default on).
    pub inverse_dynamics: bool,
    /// Duration of the stand-up motion \[s\] (default 1.5).
    pub stand_up_time: f64,
    /// Touchdown detection.
    pub touchdown: TouchdownParams,
    /// The null-space trunk controller (Sec. IV-A).
    pub trunk: TrunkParams,
    /// Capture-point push recovery (Sec. IV-B). Its `yaw_lever` and `leg_lateral_stiffness` left
    /// `None` (the defaults) are computed from the model ([`NominalStance`]).
    pub push_recovery: PushRecoveryParams,
    /// Largest rate of change of the velocity command \[m/s² and rad/s²\] (default 0.5).
    pub max_acceleration: f64,
    /// How fast the CPG's phase pattern moves to a new gait's, in cycles of lag per stride
    /// (default 0.1: half a cycle, e.g. trot → pace, in five strides). DEVIATION (beyond the
    /// paper): the gait changes through [`crate::cpg::step_lags_toward`]; switching the coupling
    /// matrix alone leaves the network in the old gait (trot is an equilibrium of the pace and
    /// bound networks).
    pub gait_change_rate: f64,
    /// Heading hold \[1/s\]: `Some(k)` adds `k (ψ_target − ψ_IMU)` (at most ±0.5 rad/s) to the
    /// feet's yaw-rate command, `ψ_target` the heading at the gait's start integrated with the
    /// commanded yaw rate, `ψ_IMU` the IMU's yaw. Default `None` (the paper: no heading feedback;
    /// its yaw pushes, Table I, measure the heading the push leaves). DEVIATION (beyond the paper):
    /// without it a fast trot's heading drifts by tens of degrees (docs/speed.md).
    pub heading_gain: Option<f64>,
    /// A leg enters the odometry this long after its touchdown, once the impact has died out
    /// \[s\] (default 0.04).
    pub odometry_settle_time: f64,
    /// Time constant of the low-pass correction of the velocity estimate toward the leg odometry
    /// \[s\] (default 0.05).
    pub velocity_filter_tau: f64,
    /// The inverse dynamics distributes the load only over planned-stance legs whose estimated
    /// foot force is above the touchdown threshold (default false: every planned-stance leg, as
    /// in the paper). An option: it was the default while the simulator's sliding friction was
    /// wrong; with the friction fixed the two sets trade robustness to different pushes
    /// (docs/paper-map.md).
    pub id_loaded_legs_only: bool,
    /// The trunk acceleration the inverse dynamics asks for while stepping (default
    /// [`StanceModel::Pendulum`], the paper's Fig. 5 model; docs/paper-map.md).
    pub stance_model: StanceModel,
    /// Sensor plausibility checks and the fault hold time ([`crate::plausibility`]).
    pub plausibility: PlausibilityParams,
    /// The commands [`Controller::set_command`] accepts (defaults HyQ's: [`CommandLimits::default`]).
    pub command_limits: CommandLimits,
    /// The ground plane from the stance feet, beyond the paper ([`crate::ground_plane`]; default
    /// off).
    pub ground_plane: GroundPlaneParams,
    /// Side strikes of swing feet and the stumble reflex, beyond the paper ([`crate::stumble`]).
    pub stumble: StumbleParams,
    /// The careful gait after strikes, beyond the paper ([`crate::cadence::CarefulGaitParams`];
    /// needs the stumble reflex's strikes).
    pub careful_gait: CarefulGaitParams,
}

/// The size of the commands the controller accepts: the robot-relative bounds of
/// [`Controller::set_command`]'s checks. The defaults are HyQ's; another robot scales the lengths
/// with its size and the frequency with its time scale (`rcf_lab::robot`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandLimits {
    /// Largest step height `H_s` \[m\] (default 0.2).
    pub max_step_height: f64,
    /// Largest step length `|V| D_f / f` \[m\] (default 0.4: the legs' workspace, ±0.2 m about the
    /// ellipse origin).
    pub max_step_length: f64,
    /// The lever arm that turns the yaw rate into a foot speed in the step-length check \[m\]
    /// (default 0.5, about HyQ's hip distance from the trunk centre).
    pub yaw_lever_arm: f64,
    /// Largest step frequency \[Hz\] (default 4, the upper end of [`STEP_FREQUENCY_RANGE_HZ`]).
    pub max_step_frequency_hz: f64,
}

impl Default for CommandLimits {
    /// HyQ's.
    fn default() -> Self {
        Self {
            max_step_height: 0.2,
            max_step_length: 0.4,
            yaw_lever_arm: 0.5,
            max_step_frequency_hz: STEP_FREQUENCY_RANGE_HZ[1],
        }
    }
}

/// What the stance legs do to the trunk in the inverse dynamics (Sec. III-C) while stepping.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StanceModel {
    /// The paper's model of Sec. IV-B (Fig. 5, Eqs. 18–23): the stance legs push along the lines
    /// from their feet to their pivots, so a foothold off its nominal place accelerates the trunk
    /// sideways and in yaw ([`crate::push_recovery::pendulum_acceleration`]). The inverse dynamics
    /// asks for that acceleration (zero roll, pitch, height and forward acceleration): the capture
    /// point's footholds then act on the trunk as Eqs. (24)–(29) assume (the default).
    Pendulum,
    /// DEVIATION from Sec. IV-B's model (an option, the default before issue #12): the inverse
    /// dynamics asks for zero trunk acceleration (bar the stance's yaw balance,
    /// [`PushRecoveryParams::stance_yaw_balance`]), so its contact forces cancel the legs' pendulum
    /// forces and a foothold produces no lateral or yaw force by itself, only through the joint PD
    /// (measured: push recovery then does not change Table I's yaw displacement).
    Rigid,
}

impl Default for ControllerParams {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            stance_height: 0.58,
            stance_width: 0.33,
            stance_length: 0.3735,
            stance_offset: None,
            filter: FilterParams::default(),
            kinematic_adjustment: true,
            kinematic_adjustment_gain: 1.0,
            kp_swing: 250.0,
            kd_swing: 8.0,
            kp_stance: 750.0,
            kd_stance: 10.0,
            inverse_dynamics: true,
            stand_up_time: 1.5,
            touchdown: TouchdownParams::default(),
            trunk: TrunkParams::default(),
            push_recovery: PushRecoveryParams::default(),
            velocity_filter_tau: 0.05,
            odometry_settle_time: 0.04,
            max_acceleration: 0.5,
            gait_change_rate: 0.1,
            heading_gain: None,
            id_loaded_legs_only: false,
            stance_model: StanceModel::Pendulum,
            plausibility: PlausibilityParams::default(),
            command_limits: CommandLimits::default(),
            ground_plane: GroundPlaneParams::default(),
            stumble: StumbleParams::default(),
            careful_gait: CarefulGaitParams::default(),
        }
    }
}

impl ControllerParams {
    /// Checks every number: finite, and in its range (gains, damping and distances ≥ 0; the
    /// period, time constants, filter gains and stance geometry > 0). An error names the field
    /// (dotted for a sub-structure: `trunk.kp_roll`). [`Controller::new`] calls it.
    pub fn validate(&self) -> Result<(), ControlError> {
        let check = |field: &'static str, value: f64, ok: bool, expected: &'static str| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(ControlError::Param { field, value, expected })
            }
        };
        let non_negative = |field, v: f64| check(field, v, v >= 0.0, "a finite number ≥ 0");
        let positive = |field, v: f64| check(field, v, v > 0.0, "a finite number > 0");
        check("dt", self.dt, self.dt > 0.0 && self.dt <= 0.01, "in (0, 0.01] s")?;
        positive("stance_height", self.stance_height)?;
        positive("stance_width", self.stance_width)?;
        check("stance_length", self.stance_length, true, "a finite number")?;
        for v in self.stance_offset.into_iter().flatten() {
            check("stance_offset", v, true, "finite numbers")?;
        }
        let f = &self.filter;
        positive("filter.k_c", f.k_c)?;
        positive("filter.b_f", f.b_f)?;
        positive("filter.max_rate", f.max_rate)?;
        if let Some(d) = f.search_depth {
            non_negative("filter.search_depth", d)?;
        }
        non_negative("kinematic_adjustment_gain", self.kinematic_adjustment_gain)?;
        non_negative("kp_swing", self.kp_swing)?;
        non_negative("kd_swing", self.kd_swing)?;
        non_negative("kp_stance", self.kp_stance)?;
        non_negative("kd_stance", self.kd_stance)?;
        positive("stand_up_time", self.stand_up_time)?;
        let t = &self.touchdown;
        non_negative("touchdown.force_threshold", t.force_threshold)?;
        non_negative("touchdown.confirm_time", t.confirm_time)?;
        non_negative("touchdown.acceleration_filter_tau", t.acceleration_filter_tau)?;
        non_negative("touchdown.bounce_time", t.bounce_time)?;
        let tr = &self.trunk;
        non_negative("trunk.kp_roll", tr.kp_roll)?;
        non_negative("trunk.kd_roll", tr.kd_roll)?;
        non_negative("trunk.kp_pitch", tr.kp_pitch)?;
        non_negative("trunk.kd_pitch", tr.kd_pitch)?;
        non_negative("trunk.kp_height", tr.kp_height)?;
        non_negative("trunk.kd_height", tr.kd_height)?;
        positive("trunk.base_weight_inv", tr.base_weight_inv)?;
        non_negative("trunk.damping", tr.damping)?;
        let pr = &self.push_recovery;
        if let Some(l) = pr.yaw_lever {
            non_negative("push_recovery.yaw_lever", l)?;
        }
        non_negative("push_recovery.max_offset", pr.max_offset)?;
        non_negative("push_recovery.min_midline_distance", pr.min_midline_distance)?;
        non_negative("push_recovery.gain", pr.gain)?;
        if let Some(k) = pr.leg_lateral_stiffness {
            positive("push_recovery.leg_lateral_stiffness", k)?;
        }
        if let Some(t) = pr.disturbance_tau {
            positive("push_recovery.disturbance_tau", t)?;
        }
        if let Some(x) = pr.sagittal_max_offset {
            positive("push_recovery.sagittal_max_offset", x)?;
        }
        if pr.sagittal_capture && pr.sagittal_max_offset.is_none() && pr.workspace_margin.is_none() {
            // Unbounded: the sagittal capture point needs the fixed clamp or the workspace fit.
            return Err(ControlError::Param {
                field: "push_recovery.sagittal_max_offset",
                value: f64::INFINITY,
                expected: "a clamp in m when push_recovery.workspace_margin is off (else nothing bounds the sagittal capture point)",
            });
        }
        if let Some(m) = pr.workspace_margin {
            non_negative("push_recovery.workspace_margin", m)?;
        }
        positive("max_acceleration", self.max_acceleration)?;
        positive("gait_change_rate", self.gait_change_rate)?;
        if let Some(k) = self.heading_gain {
            positive("heading_gain", k)?;
        }
        let st = &self.stumble;
        non_negative("stumble.side_ratio", st.side_ratio)?;
        non_negative("stumble.confirm_time", st.confirm_time)?;
        non_negative("stumble.min_lag", st.min_lag)?;
        non_negative("stumble.max_recoil", st.max_recoil)?;
        non_negative("stumble.retract", st.retract)?;
        non_negative("stumble.raise", st.raise)?;
        non_negative("stumble.retract_time", st.retract_time)?;
        positive("stumble.omega", st.omega)?;
        let cg = &self.careful_gait;
        non_negative("careful_gait.hold_time", cg.hold_time)?;
        positive("careful_gait.blend_time", cg.blend_time)?;
        check("careful_gait.duty_factor", cg.duty_factor, cg.duty_factor > 0.0 && cg.duty_factor < 1.0, "in (0, 1)")?;
        positive("careful_gait.step_length", cg.step_length)?;
        non_negative("odometry_settle_time", self.odometry_settle_time)?;
        positive("velocity_filter_tau", self.velocity_filter_tau)?;
        let s = &self.plausibility;
        non_negative("plausibility.limit_margin", s.limit_margin)?;
        positive("plausibility.jump_margin", s.jump_margin)?;
        positive("plausibility.anchor_time", s.anchor_time)?;
        non_negative("plausibility.resync_time", s.resync_time)?;
        positive("plausibility.frozen_time", s.frozen_time)?;
        non_negative("plausibility.frozen_torque_change", s.frozen_torque_change)?;
        positive("plausibility.max_angular_velocity", s.max_angular_velocity)?;
        positive("plausibility.max_specific_force", s.max_specific_force)?;
        non_negative("plausibility.hold_time", s.hold_time)?;
        let gp = &self.ground_plane;
        positive("ground_plane.filter_tau", gp.filter_tau)?;
        let max = gp.max_slope;
        check("ground_plane.max_slope", max, (0.0..1.5).contains(&max), "in [0, 1.5) rad")?;
        let share = gp.pitch_share;
        check("ground_plane.pitch_share", share, (0.0..=1.0).contains(&share), "in [0, 1]")?;
        let c = &self.command_limits;
        positive("command_limits.max_step_height", c.max_step_height)?;
        positive("command_limits.max_step_length", c.max_step_length)?;
        non_negative("command_limits.yaw_lever_arm", c.yaw_lever_arm)?;
        check(
            "command_limits.max_step_frequency_hz",
            c.max_step_frequency_hz,
            c.max_step_frequency_hz >= STEP_FREQUENCY_RANGE_HZ[0],
            "a finite number ≥ 0.1 Hz",
        )
    }
}

/// What [`Controller::new`] derives from the model at the nominal stance: the values the
/// parameters leave `None`, or the parameters' own values where they are set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NominalStance {
    /// Horizontal offset of the ellipse origins' centre from the trunk origin \[m\]
    /// ([`ControllerParams::stance_offset`]; by default the CoM's).
    pub offset: [f64; 2],
    /// The ellipse origins relative to the trunk origin, paper leg order \[m\].
    pub origins: [Vector3<f64>; 4],
    /// `I_bz / (m_b r)` of Eqs. (28)–(29) \[m\] ([`PushRecoveryParams::yaw_lever`]).
    pub yaw_lever: f64,
    /// One stance leg's lateral stiffness \[N/m\] ([`PushRecoveryParams::leg_lateral_stiffness`]).
    pub leg_lateral_stiffness: f64,
    /// `I_bz` \[kg·m²\]: the whole robot's yaw inertia about the trunk's vertical axis in the
    /// nominal stance (CRBA; 0 without one, never for a valid model).
    pub yaw_inertia: f64,
}

impl NominalStance {
    /// Resolves the nominal stance of `params` for `model` (with its legs `legs`).
    fn resolve(model: &Model, legs: &[LegGeometry; 4], params: &ControllerParams) -> Self {
        let mut data = dy::Data::new(model);
        let offset = params.stance_offset.unwrap_or_else(|| {
            // The CoM of the pose with the origins centred on the trunk (the trunk origin if the
            // CoM cannot be computed, never for a valid model).
            let q0 = stand_pose(model, legs, &ellipse_origins(params, [0.0, 0.0]));
            dy::center_of_mass(model, &mut data, &q0).map_or([0.0, 0.0], |c| [c.x, c.y])
        });
        let origins = ellipse_origins(params, offset);
        let q_stand = stand_pose(model, legs, &origins);
        let pr = &params.push_recovery;
        let leg_lateral_stiffness =
            pr.leg_lateral_stiffness.unwrap_or_else(|| leg_lateral_stiffness(legs, &q_stand, params.kp_stance));
        // I_bz / (m_b r): the whole robot's yaw inertia about the base's vertical axis in the
        // nominal standing pose (`crba_local`: the rounding the recorded runs were made with), its mass, and r = half the hip distance. Without a CRBA
        // (never for a valid model) the yaw term is dropped rather than NaN.
        let yaw = dynamics::BASE_ANGULAR.start + 2;
        let yaw_inertia = dy::crba_local(model, &mut data, &q_stand).map_or(0.0, |m| m[(yaw, yaw)]);
        let yaw_lever = pr.yaw_lever.unwrap_or(yaw_inertia / (model.total_mass() * params.stance_length));
        Self { offset, origins, yaw_lever, leg_lateral_stiffness, yaw_inertia }
    }
}

/// The ellipse origins of `p` around the centre `offset` (paper leg order, trunk frame) \[m\].
fn ellipse_origins(p: &ControllerParams, offset: [f64; 2]) -> [Vector3<f64>; 4] {
    let (x, y, z) = (p.stance_length, p.stance_width, -p.stance_height);
    let (cx, cy) = (offset[0], offset[1]);
    [
        Vector3::new(cx + x, cy + y, z),
        Vector3::new(cx + x, cy - y, z),
        Vector3::new(cx - x, cy + y, z),
        Vector3::new(cx - x, cy - y, z),
    ]
}

/// The configuration with the base at the model's neutral pose and the feet at `feet` (leg IK).
fn stand_pose(model: &Model, legs: &[LegGeometry; 4], feet: &[Vector3<f64>; 4]) -> Vec<f64> {
    let mut q = dy::neutral(model);
    for (leg, foot) in legs.iter().zip(feet) {
        q[leg.idx_q..leg.idx_q + 3].copy_from_slice(&leg.inverse(foot).q);
    }
    q
}

/// One stance leg's lateral stiffness under the joint PD `kp` \[N/m\]: `(J⁻ᵀ K_p J⁻¹)_yy =
/// k_p ((J Jᵀ)⁻¹)_yy` at the configuration `q`, averaged over the legs (0 with no invertible leg
/// Jacobian: the pendulum of the paper).
fn leg_lateral_stiffness(legs: &[LegGeometry; 4], q: &[f64], kp: f64) -> f64 {
    let (mut k, mut n) = (0.0, 0.0);
    for leg in legs {
        let j = leg.jacobian(&[q[leg.idx_q], q[leg.idx_q + 1], q[leg.idx_q + 2]]);
        if let Some(inv) = (j * j.transpose()).try_inverse() {
            k += kp * inv[(1, 1)];
            n += 1.0;
        }
    }
    if n > 0.0 {
        k / n
    } else {
        0.0
    }
}

/// What the controller carries between ticks (Clone: a run can be snapshotted).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerState {
    /// Oscillators.
    pub cpg: Cpg,
    /// Output filters, paper leg order.
    pub filters: [LegFilter; 4],
    /// Status.
    pub status: Status,
    /// Time at which the current status began \[s\] (`None` before the first valid measurement).
    pub status_since: Option<f64>,
    /// Foot positions (base frame) when standing up began.
    pub stand_start: [Vector3<f64>; 4],
    /// Last valid measurement (its joint arrays in the controller's order, paper legs).
    pub last_measurement: Option<Measurement>,
    /// Stance flags used by the inverse dynamics, per leg.
    pub stance: [bool; 4],
    /// Touchdown confirmed this tick, per leg (a descending swing foot loaded for
    /// [`TouchdownParams::confirm_time`]).
    pub touchdown: [bool; 4],
    /// A false touchdown found this tick, per leg: a stance younger than
    /// [`TouchdownParams::bounce_time`] whose foot has been unloaded for
    /// [`TouchdownParams::confirm_time`].
    pub unloaded: [bool; 4],
    /// How long each foot's estimated load has stayed above (positive) or at or below (negative)
    /// the touchdown threshold \[s\] ([`crate::touchdown::load_timer`]).
    pub load_timer: [f64; 4],
    /// Estimated vertical foot force \[N\], per leg.
    pub foot_force_z: [f64; 4],
    /// Estimated foot force \[N\], per leg, world axes (its `z` is [`Self::foot_force_z`]).
    pub foot_force: [Vector3<f64>; 4],
    /// The measured accelerations the foot-force estimate uses (Sec. III-A).
    pub measured_acceleration: MeasuredAcceleration,
    /// The sustained push the capture point balances, as the robot's low-passed external
    /// acceleration: forward and lateral \[m/s²\] in the horizontal frame, yaw \[rad/s²\]
    /// ([`PushRecoveryParams::disturbance_tau`]; zero when off).
    pub disturbance: Vector3<f64>,
    /// The trunk's translational velocity in the horizontal frame (Eq. 30 leg odometry fused with
    /// the IMU acceleration) \[m/s\]; predicted from the IMU alone when no leg is in the odometry.
    pub base_velocity_h: Vector3<f64>,
    /// Time since each leg's stance began \[s\].
    pub stance_time: [f64; 4],
    /// Time since each leg's swing began \[s\] (zero in stance).
    pub swing_time: [f64; 4],
    /// The attitude each leg's phase began with in the kinematic adjustment (Sec. III-B,
    /// DEVIATION in [`crate::kinematic_adjustment`]).
    pub leg_attitude: LegAttitude,
    /// A gait change under way with the cadence following the speed (the cadence blends from the
    /// old gait's into the new one's with the phase pattern); `None` otherwise.
    pub cadence_change: Option<CadenceChange>,
    /// How long the velocity command has been zero while stepping \[s\].
    pub stopped_for: f64,
    /// The velocity command in force (forward, lateral \[m/s\], yaw rate \[rad/s\]), ramped toward
    /// the user's command at `max_acceleration`.
    pub velocity_command: Vector3<f64>,
    /// Capture-point offsets fed to the CPG (Eq. 2) \[m\], per leg; updated only while the leg swings.
    pub capture_offsets: [f64; 4],
    /// Sagittal capture-point offsets \[m\], per leg, added to the primitive's x̄; updated only
    /// while the leg swings ([`PushRecoveryParams::sagittal_capture`]; zero when off).
    pub sagittal_offsets: [f64; 4],
    /// The trunk controller produced torques this tick (false: off, fewer than two stance legs,
    /// or a singular J_H).
    pub trunk_active: bool,
    /// The last tick's joint torques by source, before saturation \[N·m\]: inverse-dynamics
    /// feed-forward, trunk controller (Eq. 16), joint PD. For diagnosis.
    pub torque_parts: TorqueParts,
    /// The sensor plausibility checks' memory and since when the measurement has been faulty.
    pub sensor_check: SensorCheck,
    /// The heading the trunk should have (IMU yaw at the gait's start plus the integrated yaw
    /// command) \[rad\]; only with [`ControllerParams::heading_gain`].
    pub heading_target: f64,
    /// The heading hold's yaw rate added to the feet's command this tick \[rad/s\].
    pub heading_correction: f64,
    /// The ground plane under the robot ([`crate::ground_plane`]; zero slopes when off).
    pub ground: GroundPlane,
    /// A swing foot struck from the side this tick, per leg ([`crate::stumble::is_side_strike`]).
    pub strike: [bool; 4],
    /// How long each swing foot has been struck from the side without a break \[s\]; the reflex
    /// answers once it reaches [`StumbleParams::confirm_time`].
    pub strike_timer: [f64; 4],
    /// The cadence the command asks for before the careful gait ([`Self::careful_level`]): the
    /// command's own when its cadence is fixed (the rule's is recomputed every tick).
    pub commanded_cadence: Cadence,
    /// How far the cadence in force is from the commanded toward the careful one, in \[0, 1\]
    /// ([`crate::cadence::CarefulGaitParams`]).
    pub careful_level: f64,
    /// When the last strike was confirmed \[s\] (controller clock; `None` before any).
    pub last_strike_time: Option<f64>,
    /// Each foot's measured position at its last side strike, relative to its ellipse origin
    /// (horizontal frame) \[m\].
    pub struck_foot: [Vector3<f64>; 4],
    /// Each leg's step direction (the unit horizontal direction its swing travels, zero when
    /// it does not), horizontal frame.
    pub step_direction: [Vector3<f64>; 4],
    /// The stumble reflex's offsets of the swing feet ([`crate::stumble::StumbleReflex`]).
    pub stumble: [StumbleReflex; 4],
    /// The ellipse origins' heights on the last stepping tick \[m\] (horizontal frame; they move
    /// with the ground plane).
    pub origin_heights: [f64; 4],
    /// Where each swing started ([`crate::output_filter::SwingStart`]).
    pub swing_start: [SwingStart; 4],
}

impl ControllerState {
    /// The status a tick reports ([`Output::status`]): this tick's measurement fault if the
    /// measurement was faulty (held over or damped), else the status machine's.
    pub fn reported_status(&self) -> Status {
        self.sensor_check.last_fault.map_or(self.status, Status::Fault)
    }
}

/// Joint torques by source \[N·m\] (see [`ControllerState::torque_parts`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TorqueParts {
    /// Inverse-dynamics feed-forward.
    pub feed_forward: [f64; NJ],
    /// Trunk controller.
    pub trunk: [f64; NJ],
    /// Joint PD.
    pub pd: [f64; NJ],
}

/// The output of one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output {
    /// Joint torque commands \[N·m\] (saturated at the model's effort limits), in the model's
    /// joint order like [`Measurement`]'s.
    pub tau: [f64; NJ],
    /// Desired joint positions \[rad\], the model's joint order.
    pub q_des: [f64; NJ],
    /// Desired joint velocities \[rad/s\], the model's joint order.
    pub qd_des: [f64; NJ],
    /// Status after this tick.
    pub status: Status,
    /// A leg target was out of reach or beyond a joint limit and was clamped.
    pub ik_clamped: bool,
}

/// The trunk's attitude in one tick, read once from the IMU and shared by every block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrunkAttitude {
    /// Roll, pitch and their rates (no accelerations: they are not estimated).
    pub attitude: Attitude,
    /// Yaw rate ψ̇ \[rad/s\].
    pub yaw_rate: f64,
    /// `R_b^h(φ, θ, 0)` and its partials (the horizontal frame has the trunk's yaw).
    pub rotation: BaseRotation,
}

impl TrunkAttitude {
    /// Roll and pitch of `R = R_z(ψ) R_y(θ) R_x(φ)` from the IMU orientation, and the Euler rates
    /// from the gyro.
    pub fn from_imu(imu: &Imu) -> Self {
        let r = imu.orientation.to_rotation_matrix().into_inner();
        let roll = r[(2, 1)].atan2(r[(2, 2)]);
        let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
        let w = imu.angular_velocity;
        let (sr, cr) = roll.sin_cos();
        let (tp, cp) = (pitch.tan(), pitch.cos().max(1e-6));
        let attitude = Attitude {
            roll,
            pitch,
            roll_rate: w.x + sr * tp * w.y + cr * tp * w.z,
            pitch_rate: cr * w.y - sr * w.z,
            roll_acc: 0.0,
            pitch_acc: 0.0,
        };
        let yaw_rate = (sr * w.y + cr * w.z) / cp;
        Self { attitude, yaw_rate, rotation: BaseRotation::new(roll, pitch, 0.0) }
    }

    /// `Φ̇_b = (φ̇, θ̇, ψ̇)` \[rad/s\].
    pub fn euler_rates(&self) -> Vector3<f64> {
        Vector3::new(self.attitude.roll_rate, self.attitude.pitch_rate, self.yaw_rate)
    }
}

/// The feet's targets in one tick, horizontal frame, relative to the trunk origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootTargets {
    /// Positions \[m\].
    pub pos: [Vector3<f64>; 4],
    /// Velocities \[m/s\].
    pub vel: [Vector3<f64>; 4],
    /// Accelerations \[m/s²\].
    pub acc: [Vector3<f64>; 4],
    /// The leg swings (its primitive is above the step depth).
    pub swing: [bool; 4],
    /// The leg is well inside its stance (σ_f2 > 0.99), away from touchdown and lift-off.
    pub deep_stance: [bool; 4],
}

impl FootTargets {
    /// Feet held still at `pos`, every leg in stance.
    pub fn still(pos: [Vector3<f64>; 4]) -> Self {
        let zero = [Vector3::zeros(); 4];
        Self { pos, vel: zero, acc: zero, swing: [false; 4], deep_stance: [true; 4] }
    }
}

/// Desired joint motion in one tick (12 joints, paper leg order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointTargets {
    /// Positions \[rad\].
    pub q: [f64; NJ],
    /// Velocities \[rad/s\].
    pub qd: [f64; NJ],
    /// Accelerations \[rad/s²\].
    pub qdd: [f64; NJ],
    /// A target was out of reach or beyond a joint limit and was clamped.
    pub clamped: bool,
}

/// The rigid-body terms of one tick, in the order of [`crate::coords::dynamics`] with the joints
/// in the controller's (paper) order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBodyTerms {
    /// `M q̈_des + h` from RNEA.
    pub b: SVector<f64, NV>,
    /// The feet's linear Jacobians (LocalWorldAligned), paper leg order.
    pub foot_jacobians: [SMatrix<f64, 3, NV>; 4],
}

/// The largest joint velocity reading damping acts on \[rad/s\] (above: not plausible for HyQ's
/// 12 rad/s joints; the last valid reading is used).
pub const MAX_DAMPED_VELOCITY: f64 = 20.0;

/// The joint speed \[rad/s\] over which the friction compensation turns on, `tanh(q̇_des / v)`:
/// a smooth sign, so that a joint held still gets none and one moving faster than 0.1 rad/s
/// (a stance leg at 0.1 m/s on a 0.5 m leg turns at 0.2 rad/s) nearly all of it.
const FRICTION_VELOCITY: f64 = 0.05;

/// The Reactive Controller Framework's motion generation with joint-space control.
#[derive(Debug, Clone)]
pub struct Controller {
    model: Model,
    data: dy::Data,
    legs: [LegGeometry; 4],
    foot_frames: [usize; 4],
    binding: RobotBinding,
    params: ControllerParams,
    nominal: NominalStance,
    command: Command,
    /// Carried between ticks.
    pub state: ControllerState,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    jac: DMatrix<f64>,
    effort: [f64; NJ],
    /// Joint Coulomb friction \[N·m\] (the model's, from the URDF), compensated along the desired
    /// joint velocity ([`Self::joint_control`]).
    friction: [f64; NJ],
    /// Joint position limits \[rad\]: lower, upper.
    position_limits: [[f64; NJ]; 2],
    /// Total mass \[kg\].
    mass: f64,
}

/// The duty factors a [`Command`] may ask for, inclusive: below, a stance is too short for the
/// legs to carry the trunk (the robot does not leave `Standing`); above, a swing too short to lift.
pub const DUTY_FACTOR_RANGE: [f64; 2] = [0.2, 0.95];

/// The step frequencies a [`Command`] may ask for, inclusive \[Hz\] (below 0.1 Hz a step takes
/// over 10 s and starting on a cycle over 20 s of oscillator steps); the upper end is HyQ's
/// default [`CommandLimits::max_step_frequency_hz`].
pub const STEP_FREQUENCY_RANGE_HZ: [f64; 2] = [0.1, 4.0];

/// Checks the command `c` against the limits `l` (the robot's size). Its cadence is the one it
/// will walk with at its target speed (for [`CadenceMode::FromSpeed`], the rule's:
/// [`Command::with_cadence_at`]).
fn check_command(c: &Command, l: &CommandLimits) -> Result<(), ControlError> {
    let bad =
        |field, value: f64, expected: &str| Err(ControlError::Command { field, value, expected: expected.to_string() });
    let [d0, d1] = DUTY_FACTOR_RANGE;
    if !(c.duty_factor >= d0 && c.duty_factor <= d1) {
        return bad("duty_factor", c.duty_factor, &format!("in [{d0}, {d1}]"));
    }
    if !(c.step_height > 0.0 && c.step_height <= l.max_step_height) {
        return bad("step_height", c.step_height, &format!("in (0, {}] m", l.max_step_height));
    }
    let (f0, f1) = (STEP_FREQUENCY_RANGE_HZ[0], l.max_step_frequency_hz);
    if !(c.step_frequency_hz >= f0 && c.step_frequency_hz <= f1) {
        return bad("step_frequency_hz", c.step_frequency_hz, &format!("in [{f0}, {f1}] Hz"));
    }
    for (f, v) in
        [("forward_velocity", c.forward_velocity), ("lateral_velocity", c.lateral_velocity), ("yaw_rate", c.yaw_rate)]
    {
        if !v.is_finite() {
            return bad(f, v, "finite");
        }
    }
    if !(c.stance_shift >= 0.0 && c.stance_shift <= 0.25) {
        return bad("stance_shift", c.stance_shift, "in [0, 0.25]");
    }
    // Step length L = |V| D_f / f must fit the legs' workspace.
    let speed = command_speed(c.forward_velocity, c.lateral_velocity, c.yaw_rate, l.yaw_lever_arm);
    let step = speed * c.duty_factor / c.step_frequency_hz;
    if step > l.max_step_length {
        // Name the velocity that asks for most of the step: |vx|, |vy| or |yaw rate| × the lever arm.
        let (field, value, _) = [
            ("forward_velocity", c.forward_velocity, c.forward_velocity.abs()),
            ("lateral_velocity", c.lateral_velocity, c.lateral_velocity.abs()),
            ("yaw_rate", c.yaw_rate, c.yaw_rate.abs() * l.yaw_lever_arm),
        ]
        .into_iter()
        .fold(("forward_velocity", c.forward_velocity, -1.0), |a, b| if b.2 > a.2 { b } else { a });
        return bad(
            field,
            value,
            &format!("a step length |V| D_f / f ≤ {} m (this command needs {step:.3} m)", l.max_step_length),
        );
    }
    Ok(())
}

impl Controller {
    /// A controller for a model with HyQ's names (free-flyer root, legs `lf`, `rf`, `lh`, `rh`:
    /// [`crate::robot::hyq_leg_names`]); an error for parameters that
    /// [`ControllerParams::validate`] rejects.
    pub fn new(model: Model, params: ControllerParams) -> Result<Self, ControlError> {
        Self::with_legs(model, &crate::robot::hyq_leg_names(), params)
    }

    /// A controller for `model` (a free-flyer root and four 3-joint legs) whose legs, in the
    /// paper's order LF, RF, LH, RH, have the joint and foot names `names`. The model may list
    /// its legs and joints in any order ([`RobotBinding`]).
    pub fn with_legs(model: Model, names: &[LegNames; 4], params: ControllerParams) -> Result<Self, ControlError> {
        let binding = RobotBinding::new(&model, names)?;
        Self::with_binding(model, binding, params)
    }

    /// A controller for `model` with its legs bound by `binding` (built for this model).
    pub fn with_binding(model: Model, binding: RobotBinding, params: ControllerParams) -> Result<Self, ControlError> {
        params.validate()?;
        if model.nv != NV {
            return Err(ControlError::ModelSize { nv: model.nv, expected: NV });
        }
        let (legs, foot_frames) = (binding.legs, binding.foot_frames);
        let nominal = NominalStance::resolve(&model, &legs, &params);
        let command = Command::default();
        let cpg = Cpg::new(cpg_params(&command, command.gait.phase_lags()))?;
        let mut effort = [0.0; NJ];
        let mut friction = [0.0; NJ];
        let mut position_limits = [[0.0; NJ]; 2];
        for (k, e) in effort.iter_mut().enumerate() {
            let joint = &model.joints[model.v_joint[dynamics::JOINTS.start + binding.joint_slot[k]]];
            let limits = joint.limits;
            *e = limits.effort;
            friction[k] = joint.friction;
            position_limits[0][k] = limits.lower;
            position_limits[1][k] = limits.upper;
        }
        let origins = nominal.origins;
        Ok(Self {
            mass: model.total_mass(),
            data: dy::Data::new(&model),
            legs,
            foot_frames,
            binding,
            params,
            nominal,
            command,
            state: ControllerState {
                cpg,
                filters: origins.map(|_| LegFilter::new(Vector3::zeros())),
                status: Status::StandingUp,
                status_since: None,
                stand_start: origins,
                last_measurement: None,
                stance: [true; 4],
                touchdown: [false; 4],
                unloaded: [false; 4],
                load_timer: [0.0; 4],
                foot_force_z: [0.0; 4],
                foot_force: [Vector3::zeros(); 4],
                measured_acceleration: MeasuredAcceleration::default(),
                disturbance: Vector3::zeros(),
                base_velocity_h: Vector3::zeros(),
                capture_offsets: [0.0; 4],
                sagittal_offsets: [0.0; 4],
                velocity_command: Vector3::zeros(),
                heading_target: 0.0,
                heading_correction: 0.0,
                stopped_for: 0.0,
                stance_time: [0.0; 4],
                swing_time: [0.0; 4],
                leg_attitude: LegAttitude::default(),
                cadence_change: None,
                trunk_active: false,
                torque_parts: TorqueParts::default(),
                sensor_check: SensorCheck::default(),
                ground: GroundPlane::default(),
                origin_heights: origins.map(|o| o.z),
                swing_start: [SwingStart::default(); 4],
                strike: [false; 4],
                strike_timer: [0.0; 4],
                commanded_cadence: Command::default().cadence_fields(),
                careful_level: 0.0,
                last_strike_time: None,
                struck_foot: [Vector3::zeros(); 4],
                step_direction: [Vector3::zeros(); 4],
                stumble: [StumbleReflex::default(); 4],
            },
            q: vec![0.0; model.nq],
            v: vec![0.0; model.nv],
            a: vec![0.0; model.nv],
            jac: DMatrix::zeros(6, model.nv),
            effort,
            friction,
            position_limits,
            model,
        })
    }

    /// The legs bound to the model: their geometry, foot frames and joint order.
    pub fn binding(&self) -> &RobotBinding {
        &self.binding
    }

    /// The parameters, as given to [`Controller::new`].
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// The nominal stance and the push-recovery constants in force (the parameters left `None`
    /// resolved from the model).
    pub fn nominal_stance(&self) -> &NominalStance {
        &self.nominal
    }

    /// Sets the command (validated; on error the previous command stays in force).
    /// A command whose cadence follows the speed ([`CadenceMode::FromSpeed`]) is checked with the
    /// rule's cadence at its target speed and starts with the rule's at the current (ramped)
    /// velocity command.
    pub fn set_command(&mut self, c: Command) -> Result<(), ControlError> {
        let (h, l) = (self.params.stance_height, &self.params.command_limits);
        let target = command_speed(c.forward_velocity, c.lateral_velocity, c.yaw_rate, l.yaw_lever_arm);
        check_command(&c.with_cadence_at(target, h), l)?;
        let lags = self.state.cpg.params().lags;
        if c.cadence == CadenceMode::Fixed {
            self.state.cadence_change = None;
        } else if c.gait != self.command.gait && self.stepping() {
            let distance = pattern_distance(&lags, &c.gait.phase_lags());
            self.state.cadence_change = Some(CadenceChange { from: self.command.cadence_fields(), distance });
        }
        self.state.commanded_cadence = c.cadence_fields();
        let v = self.state.velocity_command;
        let c = self.cadence_in_force(c, command_speed(v.x, v.y, v.z, l.yaw_lever_arm));
        let c = self.with_careful_cadence(c);
        self.state.cpg.set_params(cpg_params(&c, lags))?;
        self.command = c;
        Ok(())
    }

    /// `c` with the cadence in force at `speed` \[m/s\]: its own when fixed; else the rule's for
    /// its gait ([`Command::with_cadence_at`]), blended from the cadence a gait change began
    /// with while the phase pattern is on its way ([`CadenceChange`]).
    fn cadence_in_force(&self, c: Command, speed: f64) -> Command {
        let c = c.with_cadence_at(speed, self.params.stance_height);
        match &self.state.cadence_change {
            Some(change) if c.cadence == CadenceMode::FromSpeed => {
                let left = pattern_distance(&self.state.cpg.params().lags, &c.gait.phase_lags());
                c.with_cadence(&change.cadence(&c.cadence_fields(), left))
            }
            _ => c,
        }
    }

    /// The current command.
    pub fn command(&self) -> &Command {
        &self.command
    }

    /// One control tick: Fig. 2's blocks in order. Never returns non-finite torques; an error
    /// only if a rigid-body algorithm of the controller's own model fails.
    pub fn step(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        let m = self.to_controller_order(m);
        let out = self.tick(&m)?;
        Ok(self.to_model_order(out))
    }

    /// [`Self::step`] in the controller's joint order (the measurement `m` and the output's
    /// joint arrays in the paper's leg order).
    fn tick(&mut self, m: &Measurement) -> Result<Output, ControlError> {
        let (meas, fault) = match self.accept(m) {
            Ok(accepted) => accepted,
            Err(f) => return Ok(self.damp_only(f, Some(m))),
        };
        self.start_clock(&meas);
        let att = TrunkAttitude::from_imu(&meas.imu); // roll, pitch, rates, R_b^h: once per tick
        if let Some(next) = self.next_status(meas.time, fault) {
            self.enter_status(next, meas.time);
        }
        self.state.heading_correction = self.hold_heading(&meas.imu);
        // Push recovery (Sec. IV-B, Eqs. 28–29) feeds the CPG's Δy_c.
        self.state.capture_offsets = self.capture_offsets(att.yaw_rate);
        self.state.sagittal_offsets = self.sagittal_offsets(att.yaw_rate);
        self.fit_capture_steps_to_workspace(&att.attitude);
        // Motion generation (Sec. III): CPG and output filters (Eqs. 1–9), kinematic adjustment
        // (III-B) and k⁻¹.
        let feet = self.foot_targets(meas.time)?;
        self.update_stance(&feet.swing, &att.attitude);
        let joints = self.joint_targets(&att.attitude, &feet);
        // Motion control (Sec. IV): state estimation (Eq. 30), trunk controller (Eqs. 10–17).
        self.state.base_velocity_h = self.estimate_velocity(&meas, &att, &feet.deep_stance);
        self.update_ground_plane(&meas.joint_position, &att, &feet.deep_stance);
        let tau_tc = self.trunk_control(&meas.joint_position, &att);
        self.state.trunk_active = tau_tc.is_some();
        // Joint-space control (Sec. III-C): touchdown detection (III-A), inverse dynamics, PD.
        let base_acc = self.base_acceleration(&meas.joint_position, &att.rotation);
        let rb = self.rigid_body_terms(&meas, &base_acc, &joints.qdd)?;
        let (foot_forces, b_meas) = self.estimate_foot_forces(&meas, &rb.foot_jacobians)?;
        let foot_force_z = foot_forces.map(|f| f.z);
        self.state.disturbance = self.estimate_disturbance(&meas, &b_meas, &rb.foot_jacobians, &foot_forces);
        self.detect_side_strikes(&feet.swing, &joints.q, &foot_forces, &meas, &att);
        self.detect_contact_events(&feet.swing, &foot_forces);
        let tau_ff = self.feed_forward(&rb, &foot_force_z);
        self.state.foot_force_z = foot_force_z;
        self.state.foot_force = foot_forces;
        let tau = self.joint_control(&meas, &joints, &tau_ff, &tau_tc.unwrap_or([0.0; NJ]));
        Ok(self.finish(tau, &joints, fault))
    }
}

/// The phases of [`Controller::step`], in their order.
impl Controller {
    /// `m` with its joint arrays reordered from the model's joint order into the controller's.
    fn to_controller_order(&self, m: &Measurement) -> Measurement {
        Measurement {
            joint_position: self.binding.to_controller(&m.joint_position),
            joint_velocity: self.binding.to_controller(&m.joint_velocity),
            joint_torque: self.binding.to_controller(&m.joint_torque),
            ..*m
        }
    }

    /// `out` with its joint arrays reordered from the controller's order into the model's.
    fn to_model_order(&self, out: Output) -> Output {
        Output {
            tau: self.binding.to_model(&out.tau),
            q_des: self.binding.to_model(&out.q_des),
            qd_des: self.binding.to_model(&out.qd_des),
            ..out
        }
    }

    /// The measurement this tick acts on and its fault: `m` when every value is finite (it becomes
    /// the last valid measurement), else the last valid measurement with
    /// [`Fault::NonFiniteMeasurement`]; `None` when there is none yet.
    fn accept(&mut self, m: &Measurement) -> Result<(Measurement, Option<Fault>), Fault> {
        let fault = if m.is_finite() {
            let [lower, upper] = &self.position_limits;
            self.state.sensor_check.check(m, lower, upper, self.params.dt, &self.params.plausibility)
        } else {
            Some(Fault::NonFiniteMeasurement)
        };
        self.state.sensor_check.last_fault = fault;
        let Some(f) = fault else {
            self.recover();
            self.state.last_measurement = Some(*m);
            return Ok((*m, None));
        };
        let check = &mut self.state.sensor_check;
        let since = *check.fault_since.get_or_insert(m.time);
        let held_out = m.time.is_finite() && m.time - since >= self.params.plausibility.hold_time;
        match self.state.last_measurement {
            Some(last) if !held_out => Ok((last, Some(f))),
            _ => {
                check.damped = true;
                Err(f)
            }
        }
    }

    /// Sane data after a fault: after damping only, the robot stands up again from where its feet
    /// are (the stand-up restarts at this tick, [`Controller::start_clock`]).
    fn recover(&mut self) {
        let check = &mut self.state.sensor_check;
        check.fault_since = None;
        if std::mem::take(&mut check.damped) {
            self.state.status = Status::StandingUp;
            self.state.status_since = None;
        }
    }

    /// On the first valid measurement: the stand-up starts now, from the feet where they are.
    fn start_clock(&mut self, meas: &Measurement) {
        if self.state.status_since.is_none() {
            self.state.status_since = Some(meas.time);
            for (i, leg) in self.legs.iter().enumerate() {
                self.state.stand_start[i] = leg.forward(&leg_values(&meas.joint_position, i));
            }
        }
    }

    /// Time in the current status at `time` \[s\].
    fn time_in_status(&self, time: f64) -> f64 {
        time - self.state.status_since.unwrap_or(time)
    }

    /// The status machine: the status to enter at `time` (`None`: stay), given this tick's fault.
    fn next_status(&self, time: f64, fault: Option<Fault>) -> Option<Status> {
        let s = &self.state;
        match s.status {
            Status::StandingUp if self.time_in_status(time) >= self.params.stand_up_time => Some(Status::Standing),
            Status::Standing if self.command.walk => Some(Status::Walking),
            Status::Walking if !self.command.walk => Some(Status::Stopping),
            Status::Stopping if self.command.walk => Some(Status::Walking),
            // Stopping: the velocity command ramps to zero while the legs keep stepping; once it is
            // zero and a full step period has passed (every foot has landed back on its ellipse
            // origin), the first instant with all four legs in stance ends the gait.
            Status::Stopping
                if s.velocity_command.amax() < 1e-9
                    && s.stopped_for >= 1.0 / self.command.step_frequency_hz
                    && s.stance.iter().all(|&st| st) =>
            {
                Some(Status::Standing)
            }
            Status::Fault(_) if fault.is_none() => Some(Status::Standing),
            _ => None,
        }
    }

    /// Enters `next` at `time`: a gait starts on the CPG's limit cycle with fresh filters, and a
    /// halt clears the stopping timer.
    fn enter_status(&mut self, next: Status, time: f64) {
        match (self.state.status, next) {
            (Status::Standing, Status::Walking) => {
                self.state.cpg.set_pattern(self.command.gait);
                self.state.cpg.start_on_cycle(self.params.dt, 3.0);
                self.state.origin_heights = std::array::from_fn(|i| self.ellipse_origin(i).z);
                for f in &mut self.state.filters {
                    *f = LegFilter::new(Vector3::zeros());
                    f.touched_down = true;
                }
            }
            (Status::Stopping, Status::Standing) => self.state.stopped_for = 0.0,
            _ => {}
        }
        self.set_status(next, time);
    }

    /// Walking or stopping: the CPG runs.
    fn stepping(&self) -> bool {
        matches!(self.state.status, Status::Walking | Status::Stopping)
    }

    /// Push recovery, Eqs. (28)–(29): the capture-point offsets `Δy_c` for the CPG at the trunk's
    /// estimated lateral velocity and yaw rate `yaw_rate`. Only the swing legs take new offsets
    /// (stance legs keep theirs, so a planted foot is not dragged sideways); zero when push
    /// recovery is off or the robot is not stepping.
    fn capture_offsets(&self, yaw_rate: f64) -> [f64; 4] {
        let pr = &self.params.push_recovery;
        if !(self.stepping() && pr.enabled) {
            return [0.0; 4];
        }
        // Each leg's own factor (its z_0j), scaled before the clamp to the workspace.
        let t: [f64; 4] = std::array::from_fn(|j| self.capture_factor(j) * pr.gain);
        // A sustained push's balancing foothold: h_j / g per unit external acceleration.
        let g = self.model.gravity.norm();
        let t_static: [f64; 4] = std::array::from_fn(|j| (-self.nominal.origins[j].z / g).max(0.0) * pr.gain);
        let (v, e) = (&self.state.base_velocity_h, &self.state.disturbance);
        // With the stance balancing the sustained yaw torque, no foothold is asked to.
        let yaw_disturbance = if pr.stance_yaw_balance { 0.0 } else { e.z };
        let motion = TrunkMotion { lateral_velocity: v.y, yaw_rate, lateral_disturbance: e.y, yaw_disturbance };
        let d = capture_offsets_with(&motion, &t, &t_static, self.nominal.yaw_lever, pr.max_offset);
        let mut offsets = self.state.capture_offsets;
        for i in 0..4 {
            if !self.state.stance[i] {
                // The foot stays at least `m` from the trunk's centre line on its own side (a foot
                // across the midline makes a support line under the CoM with no lateral margin,
                // and the legs would collide).
                let (y0, m) = (self.nominal.origins[i].y, pr.min_midline_distance);
                offsets[i] = if y0 > 0.0 { d[i].max(m - y0) } else { d[i].min(-m - y0) };
            }
        }
        offsets
    }

    /// The sagittal capture-point offsets of the swing legs (stance legs keep theirs), see
    /// [`PushRecoveryParams::sagittal_capture`]: `√(−z_0j/g)` times the estimated forward
    /// velocity less the commanded one, plus `h_j/g` times the sustained forward push
    /// ([`PushRecoveryParams::disturbance_tau`]), plus the forward part of the yaw step at the
    /// yaw rate `yaw_rate` \[rad/s\], clamped by [`PushRecoveryParams::sagittal_max_offset`] if
    /// set (the workspace fit bounds it next, [`Self::fit_capture_steps_to_workspace`]). Zero when
    /// push recovery or the option is off, or not stepping.
    ///
    /// DEVIATION (beyond Eqs. 28–29, docs/paper-map.md): the yaw capture step points along the
    /// circle the leg's hip moves on about the trunk's vertical axis, not only sideways: the
    /// paper's `Δy_yaw,j = ±√(−z_0j/g) I_bz/(m_b r) ψ̇` is its lateral part and
    /// `Δx_yaw,j = −(y_j/x_j) Δy_yaw,j` its forward part (`x_j`, `y_j` the nominal foothold). A
    /// sideways-only step moves one diagonal pair's feet toward each other (for a positive yaw
    /// rate RF and LH both step toward the centre line) and shrinks the couple its tangential
    /// forces make; a step along the circle moves every foot away from the centre. Measured
    /// (Table I, 300 N·m from RF/LH's swing start, with the stance's yaw balance): sideways only,
    /// the robot fell; along the circle, 77° (`examples/push_table.rs yaw`).
    fn sagittal_offsets(&self, yaw_rate: f64) -> [f64; 4] {
        let pr = &self.params.push_recovery;
        if !(pr.sagittal_capture && self.stepping() && pr.enabled) {
            return [0.0; 4];
        }
        // Without a fixed clamp the workspace fit bounds it ([`Self::fit_capture_steps_to_workspace`]).
        let max = pr.sagittal_max_offset.unwrap_or(f64::INFINITY);
        let g = self.model.gravity.norm();
        let dv = self.state.base_velocity_h.x - self.state.velocity_command.x;
        let e = &self.state.disturbance;
        let yaw_disturbance = if pr.stance_yaw_balance { 0.0 } else { e.z };
        std::array::from_fn(|j| {
            if self.state.stance[j] {
                return self.state.sagittal_offsets[j];
            }
            let h_over_g = (-self.nominal.origins[j].z / g).max(0.0);
            let o = &self.nominal.origins[j];
            // −(y_j / x_j) times the yaw part of Δy_j (its sign: + front, − hind, that of x_j).
            let along = -o.y / o.x.abs().max(1e-6);
            let yaw = along * self.nominal.yaw_lever * (self.capture_factor(j) * yaw_rate + h_over_g * yaw_disturbance);
            ((h_over_g.sqrt() * dv + h_over_g * e.x + yaw) * pr.gain).clamp(-max, max)
        })
    }

    /// The swing legs' capture steps (lateral and sagittal offsets) scaled down together, each
    /// leg's until the IK reaches its landing foothold in the base frame with every joint
    /// [`PushRecoveryParams::workspace_margin`] inside its limits ([`LegGeometry::reach_along`]).
    /// The foothold is the leg's ellipse origin plus its primitive's touchdown end and the offsets
    /// (horizontal frame), mapped as the leg's targets are this tick (`att`, the kinematic
    /// adjustment): a rolled trunk narrows the inward step's room and widens the outward one's.
    /// Stance legs keep theirs; a leg whose foothold without offsets is already out of reach keeps
    /// its offsets (no fraction of them helps). Nothing when the option is off.
    fn fit_capture_steps_to_workspace(&mut self, att: &Attitude) {
        let Some(margin) = self.params.push_recovery.workspace_margin.filter(|_| self.stepping()) else {
            return;
        };
        let (c, k) = (self.command, self.kinematic_adjustment_gain());
        let v = self.state.velocity_command + Vector3::new(0.0, 0.0, self.state.heading_correction);
        for (i, leg) in self.legs.iter().enumerate() {
            let (dy, dx) = (self.state.capture_offsets[i], self.state.sagittal_offsets[i]);
            if self.state.stance[i] || (dx == 0.0 && dy == 0.0) {
                continue;
            }
            let o = self.ellipse_origin(i);
            // The primitive's touchdown end (u = 1, z̄ = 0; [`leg_primitive`]).
            let (dir, l_i) = step_direction_and_length(&stance_velocity(&v, &o), &c);
            let end = dir * (l_i * (0.5 - c.stance_shift));
            let a = self.leg_attitude(i, att);
            let to_base = |x: &Vector3<f64>| horizontal_to_base(&a, k, x, &Vector3::zeros(), &Vector3::zeros()).0;
            let from = to_base(&(o + end));
            let to = to_base(&(o + end + Vector3::new(dx, dy, 0.0)));
            if let Some(s) = leg.reach_along(&from, &to, margin) {
                self.state.capture_offsets[i] = s * dy;
                self.state.sagittal_offsets[i] = s * dx;
            }
        }
    }

    /// The capture point's `Δy / v` \[s\] of leg `leg` (its ellipse origin's height `z_0j`) for the
    /// configured [`CaptureModel`].
    fn capture_factor(&self, leg: usize) -> f64 {
        let g = self.model.gravity.norm();
        // z_0j: the height of leg j's ellipse origin in the horizontal frame (notes).
        let z0 = self.nominal.origins[leg].z;
        match self.params.push_recovery.model {
            // Eqs. (28)–(29): √(−z_0j / g).
            CaptureModel::Lip => (-z0 / g).max(0.0).sqrt(),
            CaptureModel::StiffStance => {
                // The stance after this leg lands: about 4·D_f legs (a trot's pair) for D_f/f.
                let c = &self.command;
                let n_stance = (4.0 * c.duty_factor).floor().max(1.0);
                let k_over_m = n_stance * self.nominal.leg_lateral_stiffness / self.mass;
                capture_time(-z0, g, k_over_m, c.duty_factor / c.step_frequency_hz)
            }
        }
    }

    /// The feet's targets at `time` in the horizontal frame: the CPG and its output filters while
    /// stepping (Eqs. 1–9), the stand-up interpolation, or the feet held at the ellipse origins.
    fn foot_targets(&mut self, time: f64) -> Result<FootTargets, ControlError> {
        Ok(if self.stepping() {
            self.ramp_velocity_command();
            self.follow_cadence()?;
            self.take_care(time)?;
            self.change_gait()?;
            self.state.cpg.step(self.params.dt, &self.state.capture_offsets);
            self.filtered_primitives()
        } else if self.state.status == Status::StandingUp {
            self.stand_up_targets(self.time_in_status(time))
        } else {
            FootTargets::still(std::array::from_fn(|i| self.ellipse_origin(i)))
        })
    }

    /// With [`CadenceMode::FromSpeed`], the command's cadence and the CPG's become the rule's for
    /// the commanded gait at the ramped velocity command (so they change as smoothly as the
    /// velocity), blended from the old gait's while the gait changes ([`Self::cadence_in_force`]);
    /// nothing when the cadence is fixed. An error only if the rule gave a cadence the CPG
    /// refuses.
    fn follow_cadence(&mut self) -> Result<(), ControlError> {
        if self.command.cadence == CadenceMode::Fixed {
            return Ok(());
        }
        let lags = self.state.cpg.params().lags;
        if lags == self.command.gait.phase_lags() {
            self.state.cadence_change = None; // the pattern has arrived: the rule's own cadence
        }
        let v = self.state.velocity_command;
        let lever = self.params.command_limits.yaw_lever_arm;
        self.command = self.cadence_in_force(self.command, command_speed(v.x, v.y, v.z, lever));
        self.state.cpg.set_params(cpg_params(&self.command, lags))?;
        Ok(())
    }

    /// The careful gait ([`CarefulGaitParams`]): the level moves toward 1 while the last
    /// confirmed strike is less than `hold_time` old and toward 0 after, by `dt / blend_time` a
    /// tick; the command's cadence and the CPG's become the commanded one blended toward the
    /// careful one by the level. Nothing while the level is 0 and the cadence is the commanded
    /// one. An error only if the CPG refuses the cadence.
    ///
    /// Strikes in a pace or a bound do not count: a pair gait stands on one pair while the trunk
    /// tips about its line, and the swinging pair's feet graze the ground (measured on flat
    /// ground, the bound of `tests/gait_change.rs` at 0.3 m/s: four strikes in 25 s); at the
    /// careful cadence that bound falls within seconds.
    fn take_care(&mut self, time: f64) -> Result<(), ControlError> {
        let p = self.params.careful_gait;
        if !p.enabled {
            return Ok(());
        }
        let confirmed = self.params.stumble.confirm_time - 0.5 * self.params.dt;
        let pair_gait = matches!(self.command.gait, Gait::Pace | Gait::Bound);
        if !pair_gait && self.state.strike_timer.iter().any(|&t| t >= confirmed) {
            self.state.last_strike_time = Some(time);
        }
        let careful = self.state.last_strike_time.is_some_and(|t| time - t < p.hold_time);
        let step = self.params.dt / p.blend_time;
        let level = &mut self.state.careful_level;
        *level = if careful { (*level + step).min(1.0) } else { (*level - step).max(0.0) };
        let c = self.with_careful_cadence(self.command);
        if c == self.command {
            return Ok(());
        }
        self.state.cpg.set_params(cpg_params(&c, self.state.cpg.params().lags))?;
        self.command = c;
        Ok(())
    }

    /// `c` with the cadence in force under the careful gait: the commanded cadence (`c`'s own
    /// when it follows the speed, else the one [`Self::set_command`] was given) blended toward its
    /// [`careful_cadence`] by the careful level.
    fn with_careful_cadence(&self, c: Command) -> Command {
        let base = match c.cadence {
            CadenceMode::Fixed => self.state.commanded_cadence,
            CadenceMode::FromSpeed => c.cadence_fields(),
        };
        let (l, v) = (&self.params.command_limits, self.state.velocity_command);
        let speed = command_speed(v.x, v.y, v.z, l.yaw_lever_arm);
        let careful =
            careful_cadence(&base, speed, &self.params.careful_gait, l.max_step_height, l.max_step_frequency_hz);
        c.with_cadence(&blend(&base, &careful, self.state.careful_level))
    }

    /// While the CPG's phase pattern differs from the commanded gait's, it moves toward it by at
    /// most `gait_change_rate` cycles per stride (the coupling follows the pattern, so the
    /// oscillators are pulled through every pattern in between); nothing once it is there.
    fn change_gait(&mut self) -> Result<(), ControlError> {
        let p = *self.state.cpg.params();
        let target = self.command.gait.phase_lags();
        if p.lags == target {
            return Ok(());
        }
        let max_step = self.params.gait_change_rate * p.step_frequency_hz * self.params.dt;
        let lags = step_lags_toward(&p.lags, &target, max_step);
        self.state.cpg.set_params(CpgParams { lags, ..p })?;
        Ok(())
    }

    /// The heading hold's yaw rate ([`ControllerParams::heading_gain`]) from the IMU's yaw; zero
    /// (and the target reset to the measured heading) when off or not stepping.
    fn hold_heading(&mut self, imu: &Imu) -> f64 {
        let yaw = imu.orientation.euler_angles().2;
        let s = &mut self.state;
        match self.params.heading_gain {
            Some(k) if matches!(s.status, Status::Walking | Status::Stopping) => {
                s.heading_target += s.velocity_command.z * self.params.dt;
                let e = (s.heading_target - yaw + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                (k * e).clamp(-0.5, 0.5)
            }
            _ => {
                s.heading_target = yaw;
                0.0
            }
        }
    }

    /// The velocity command approaches the user's (zero when stopping) at a bounded acceleration:
    /// a step command would ask the feet for a jump in stance velocity.
    fn ramp_velocity_command(&mut self) {
        let dt = self.params.dt;
        let c = &self.command;
        let target = if self.state.status == Status::Stopping {
            Vector3::zeros()
        } else {
            Vector3::new(c.forward_velocity, c.lateral_velocity, c.yaw_rate)
        };
        let max_dv = self.params.max_acceleration * dt;
        let dv = (target - self.state.velocity_command).map(|x| x.clamp(-max_dv, max_dv));
        self.state.velocity_command += dv;
        self.state.stopped_for =
            if self.state.velocity_command.amax() < 1e-9 { self.state.stopped_for + dt } else { 0.0 };
    }

    /// Each leg's CPG primitive through its output filter (Eqs. 7–9, with the adaptive step depth
    /// fed by last tick's touchdowns), around its ellipse origin.
    fn filtered_primitives(&mut self) -> FootTargets {
        let (fp, dt, c) = (self.params.filter, self.params.dt, self.command);
        let s = self.state.cpg.state;
        let d = self.state.cpg.derivative(&self.state.capture_offsets);
        let mut feet = FootTargets::still(self.nominal.origins);
        for i in 0..4 {
            let o = self.ellipse_origin(i);
            self.hold_stance_foot_on_origin_move(i, o.z);
            let v = self.state.velocity_command + Vector3::new(0.0, 0.0, self.state.heading_correction);
            let vi = stance_velocity(&v, &o);
            let speed = vi.norm();
            self.state.step_direction[i] = if speed > 1e-6 { vi / speed } else { Vector3::zeros() };
            let (mut xp, mut xdp) = leg_primitive(&s, &d, i, &vi, &c);
            // The stance foot moves along the ground plane (zero rise on level ground).
            let v_ground = vi + Vector3::z() * self.state.ground.rise(vi.x, vi.y);
            // The sagittal offset moves the primitive; the output filter smooths it in swing and
            // holds it in stance.
            xp.x += self.state.sagittal_offsets[i];
            self.clear_the_slope(s.w[i], d.w[i], &vi, &mut xp, &mut xdp);
            let zd_phase = xdp.z;
            self.start_the_swing_at_the_foot(i, s.u[i], d.u[i], &mut xp, &mut xdp);
            self.stumble_reflex(i, &mut xp, &mut xdp);
            let f = &mut self.state.filters[i];
            if fp.mode == StepDepthMode::Adaptive {
                f.adapt(
                    xp.z,
                    zd_phase,
                    c.step_height,
                    self.state.touchdown[i],
                    self.state.unloaded[i],
                    fp.search_depth,
                );
            }
            f.step(&fp, dt, &xp, &xdp, c.step_height, &v_ground);
            let z_td = if fp.mode == StepDepthMode::Fixed { 0.0 } else { f.z_td };
            feet.swing[i] = xp.z > z_td;
            feet.deep_stance[i] = sigma_f2(fp.b_f, xp.z, z_td, c.step_height) > 0.99;
            feet.pos[i] = o + f.pos;
            feet.vel[i] = f.vel;
            feet.acc[i] = f.acc;
        }
        feet
    }

    /// With the ground-plane estimate, the swing's upper half (the CPG's `w > 0`, rate `wd`) of a
    /// leg with stance velocity `vi` raised by the plane's rise over one stride
    /// ([`GroundPlane::swing_clearance`]), in proportion to `w` so that the primitive `xp` and its
    /// rate `xdp` stay continuous at lift-off and where the ellipse's halves meet. DEVIATION
    /// (beyond the paper): the swing clears the ground it lands on, not the ground under the hip.
    /// Nothing when the estimate is off, in stance or downhill.
    fn clear_the_slope(&self, w: f64, wd: f64, vi: &Vector3<f64>, xp: &mut Vector3<f64>, xdp: &mut Vector3<f64>) {
        if !self.params.ground_plane.enabled || w <= 0.0 {
            return;
        }
        let (dir, _) = step_direction_and_length(vi, &self.command);
        let stride = vi.norm() / self.command.step_frequency_hz;
        let rise = self.state.ground.swing_clearance(&dir, stride);
        xp.z += w * rise;
        xdp.z += wd * rise;
    }

    /// Leg `i`'s swing starts where its foot is along its travel ([`SwingStart`]), given the CPG's
    /// `u` and `u̇`: adds the lag at lift-off along the step direction, spread over the swing, to
    /// the primitive `xp` and its rate `xdp`. Nothing for a leg stepping in place.
    fn start_the_swing_at_the_foot(
        &mut self,
        i: usize,
        u: f64,
        du: f64,
        xp: &mut Vector3<f64>,
        xdp: &mut Vector3<f64>,
    ) {
        if !self.params.filter.swing_from_foot {
            return;
        }
        let dir = &self.state.step_direction[i];
        let f = &self.state.filters[i];
        let z_td = if self.params.filter.mode == StepDepthMode::Fixed { 0.0 } else { f.z_td };
        let (off, rate) = self.state.swing_start[i].update(self.state.stance[i], xp.z > z_td, u, du, dir, &f.pos, xp);
        *xp += off;
        *xdp += rate;
    }

    /// The stumble reflex ([`crate::stumble`]) of leg `i`: advances the reflex (engaged by last
    /// tick's strike, released in stance) and adds its offset to the primitive `xp` and its rate
    /// to `xdp`. In an adaptive stance the step depth moves with the offset's height, so that the
    /// cut stays where the foot touched down while the offset returns to zero. Nothing when the
    /// reflex is off or idle.
    fn stumble_reflex(&mut self, i: usize, xp: &mut Vector3<f64>, xdp: &mut Vector3<f64>) {
        let p = self.params.stumble;
        if !p.enabled {
            return;
        }
        let strike = self.state.strike_timer[i] >= p.confirm_time - 0.5 * self.params.dt;
        let r = &mut self.state.stumble[i];
        if r.is_idle() && !strike {
            return;
        }
        let input = ReflexInput {
            dir: self.state.step_direction[i],
            stance: self.state.stance[i],
            strike,
            foot: self.state.struck_foot[i],
            primitive: *xp,
            primitive_rate: *xdp,
        };
        let dz = r.update(&p, self.params.dt, &input);
        *xp += r.offset;
        *xdp += r.rate;
        let f = &mut self.state.filters[i];
        if f.touched_down {
            f.z_td += dz;
        }
    }

    /// With the ground-plane estimate: when leg `i`'s ellipse origin moves to the height `z`
    /// \[m\] while its foot stands, the filter's output and step depth (relative to the origin)
    /// move the other way, so that the planted foot's target and the stance's cut stay where they
    /// are (the touchdown's step depth already holds the ground's height; moving the stance foot
    /// with the origin would count the terrain twice: measured on the 10 cm step, where the front
    /// legs were pulled up by the plane's rise after landing on the step). Swing feet follow the
    /// origin. Only with the adaptive step depth: with the fixed one (`z_td = 0`, the level-ground
    /// assumption) the plane is the only ground the stance knows, and the planted feet follow it
    /// (measured: holding them there felled all ten 20° climbs). Nothing when the estimate is off.
    fn hold_stance_foot_on_origin_move(&mut self, i: usize, z: f64) {
        if !self.params.ground_plane.enabled || self.params.filter.mode != StepDepthMode::Adaptive {
            return;
        }
        let dz = z - std::mem::replace(&mut self.state.origin_heights[i], z);
        if self.state.stance[i] {
            let f = &mut self.state.filters[i];
            f.pos.z -= dz;
            if f.touched_down {
                f.z_td -= dz;
            }
        }
    }

    /// Leg `i`'s ellipse origin in the horizontal frame: the nominal one, its height moved with
    /// the estimated ground plane ([`crate::ground_plane`]; unchanged when the estimate is off).
    /// DEVIATION (beyond the paper): the ellipses stay level, their origins follow the slope.
    fn ellipse_origin(&self, i: usize) -> Vector3<f64> {
        let o = self.nominal.origins[i];
        if !self.params.ground_plane.enabled {
            return o;
        }
        o + Vector3::z() * self.state.ground.rise(o.x, o.y)
    }

    /// The ground-plane estimate ([`crate::ground_plane`]) from the feet that carry load well
    /// inside their stance (the odometry's legs: loaded on the previous tick, settled after
    /// touchdown, `deep_stance`) at the joint positions `q` and the attitude `att`; the other feet
    /// move with the trunk's estimated velocity. Nothing when the estimate is off.
    fn update_ground_plane(&mut self, q: &[f64; NJ], att: &TrunkAttitude, deep_stance: &[bool; 4]) {
        let gp = self.params.ground_plane;
        if !gp.enabled {
            return;
        }
        let s = &self.state;
        let measured: [Option<Vector3<f64>>; 4] = std::array::from_fn(|i| {
            let loaded = s.foot_force_z[i] > self.params.touchdown.force_threshold;
            let settled = deep_stance[i] && s.stance_time[i] >= self.params.odometry_settle_time;
            (loaded && settled).then(|| att.rotation.r * self.legs[i].forward(&leg_values(q, i)))
        });
        let v = self.state.base_velocity_h;
        self.state.ground.update(&gp, &measured, &v, att.yaw_rate, self.params.dt);
    }

    /// The stand-up, `t` \[s\] after it began: a smooth interpolation in the base frame from the
    /// feet where they were to the ellipse origins (the kinematic adjustment is skipped meanwhile).
    fn stand_up_targets(&self, t: f64) -> FootTargets {
        let s = (t / self.params.stand_up_time).clamp(0.0, 1.0);
        let (h, hd) = (s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s) / self.params.stand_up_time);
        let mut feet = FootTargets::still(self.nominal.origins);
        for i in 0..4 {
            let (a0, o) = (self.state.stand_start[i], self.stand_up_end(i));
            feet.pos[i] = a0 + (o - a0) * h;
            feet.vel[i] = (o - a0) * hd;
        }
        feet
    }

    /// Where leg `i`'s stand-up ends, in the base frame: its nominal ellipse origin; with the
    /// ground-plane estimate, its ellipse origin on the plane ([`Self::ellipse_origin`]) seen
    /// from a trunk at the attitude the trunk controller holds ([`GroundPlane::trunk_attitude`]),
    /// so that the standing pose that follows (horizontal frame, kinematic adjustment, trunk held
    /// at that attitude) starts where the stand-up
    /// ended. DEVIATION (beyond the paper): standing up on an incline.
    fn stand_up_end(&self, i: usize) -> Vector3<f64> {
        if !self.params.ground_plane.enabled {
            return self.nominal.origins[i];
        }
        let (roll, pitch) = self.state.ground.trunk_attitude(&self.params.ground_plane);
        BaseRotation::new(roll, pitch, 0.0).r.transpose() * self.ellipse_origin(i)
    }

    /// The stance flags and the stance and swing timers from this tick's swing legs; a leg that
    /// changes phase starts its blend from the attitude (from the measured `att`) it had.
    fn update_stance(&mut self, swing: &[bool; 4], att: &Attitude) {
        let dt = self.params.dt;
        for i in 0..4 {
            if swing[i] == self.state.stance[i] {
                let last = self.leg_attitude(i, att);
                self.state.leg_attitude.start[i] = held(&last);
            }
            self.state.stance_time[i] = if swing[i] { 0.0 } else { self.state.stance_time[i] + dt };
            self.state.swing_time[i] = if swing[i] { self.state.swing_time[i] + dt } else { 0.0 };
            self.state.stance[i] = !swing[i];
        }
    }

    /// The attitude leg `i`'s targets are mapped with this tick (see
    /// [`crate::kinematic_adjustment`]): blended over the first half of its phase toward the
    /// measured `att` in swing, in stance toward the trunk controller's target (level, or
    /// at the estimated ground plane's roll and a share of its pitch, [`GroundPlane::trunk_attitude`]).
    fn leg_attitude(&self, i: usize, att: &Attitude) -> Attitude {
        let (c, s) = (&self.command, &self.state);
        let (time, phase) =
            if s.stance[i] { (s.stance_time[i], c.duty_factor) } else { (s.swing_time[i], 1.0 - c.duty_factor) };
        let (roll, pitch) = s.ground.trunk_attitude(&self.params.ground_plane);
        let desired = Attitude { roll, pitch, ..Attitude::default() };
        s.leg_attitude.of(i, s.stance[i], time, 0.5 * phase / c.step_frequency_hz, att, &desired)
    }

    /// The kinematic adjustment's gain in force this tick (Sec. III-B): zero when it is off or
    /// while standing up.
    fn kinematic_adjustment_gain(&self) -> f64 {
        let use_ka = self.params.kinematic_adjustment && self.state.status != Status::StandingUp;
        if use_ka {
            self.params.kinematic_adjustment_gain
        } else {
            0.0
        }
    }

    /// Kinematic adjustment (Sec. III-B) of the foot targets `feet` by each leg's attitude (from the
    /// measured `att`, [`Self::leg_attitude`]), then the leg IK (`k⁻¹`) and the leg Jacobians for
    /// the joint rates and accelerations.
    fn joint_targets(&self, att: &Attitude, feet: &FootTargets) -> JointTargets {
        let k = self.kinematic_adjustment_gain();
        let mut out = JointTargets { q: [0.0; NJ], qd: [0.0; NJ], qdd: [0.0; NJ], clamped: false };
        for (i, leg) in self.legs.iter().enumerate() {
            let a = self.leg_attitude(i, att);
            let (xb, xdb, xddb) = horizontal_to_base(&a, k, &feet.pos[i], &feet.vel[i], &feet.acc[i]);
            let sol = leg.inverse(&xb);
            out.clamped |= sol.clamped_reach || sol.clamped_limits;
            // A leg at a singularity (a target out of reach clamps it there) follows no velocity.
            let (qd, qdd) = match leg_jacobian_inverse(&leg.jacobian(&sol.q)) {
                Some(ji) => (ji * xdb, ji * xddb),
                None => (Vector3::zeros(), Vector3::zeros()),
            };
            for (c, k) in leg_joints(i).enumerate() {
                out.q[k] = sol.q[c];
                out.qd[k] = qd[c];
                out.qdd[k] = qdd[c];
            }
        }
        out
    }

    /// State estimation, Eq. (30): the trunk velocity in the horizontal frame, predicted with the
    /// IMU's acceleration and corrected toward the leg odometry of the stance legs that carry load
    /// (estimated vertical foot force above the touchdown threshold on the previous tick), have
    /// settled after their touchdown and are well inside their stance (`deep_stance`): a foot near
    /// touchdown or lift-off is still moving, and its joint rates would be read as trunk motion.
    fn estimate_velocity(&self, meas: &Measurement, att: &TrunkAttitude, deep_stance: &[bool; 4]) -> Vector3<f64> {
        // Each used leg weighted by its estimated load (a lightly loaded foot is the one that slides).
        let mut weights = [0.0; 4];
        for i in 0..4 {
            let fz = self.state.foot_force_z[i];
            let used = deep_stance[i]
                && self.state.stance_time[i] >= self.params.odometry_settle_time
                && fz > self.params.touchdown.force_threshold;
            weights[i] = if used { fz } else { 0.0 };
        }
        let (q, qd) = (&meas.joint_position, &meas.joint_velocity);
        let odometry = leg_odometry(&self.legs, q, qd, &att.rotation, &att.euler_rates(), &weights);
        // The measured acceleration in the horizontal frame, a_h = R_b^h f + g (f: specific force).
        let a_h = att.rotation.r * meas.imu.linear_acceleration + self.model.gravity;
        fuse_velocity(&self.state.base_velocity_h, &a_h, odometry, self.params.dt, self.params.velocity_filter_tau)
    }

    /// Trunk controller, Eqs. (10)–(17): the joint torques of the desired generalised force
    /// `Υ_des` projected through the stance legs (joint positions `q`, attitude `att`). `None`
    /// when it is off, standing up, or has no torque to give (fewer than two stance legs or a
    /// singular `J_H`).
    fn trunk_control(&self, q: &[f64; NJ], att: &TrunkAttitude) -> Option<[f64; NJ]> {
        let tp = &self.params.trunk;
        if !tp.enabled || self.state.status == Status::StandingUp {
            return None;
        }
        let (jh, rows) = stance_jacobian(&self.legs, q, &att.rotation, &self.state.stance);
        // The optional height term needs the trunk's height above at least two stance feet.
        let ground = &self.state.ground;
        let height = (tp.kp_height > 0.0 && rows >= 6)
            .then(|| trunk_height_above_stance(&self.legs, q, &att.rotation.r, &self.state.stance, ground));
        // DEVIATION (beyond the paper, whose PD is toward zero): the trunk at the estimated ground
        // plane's roll and a share of its pitch (`GroundPlaneParams::pitch_share`; zero on level
        // ground and when the estimate is off).
        let target = ground.trunk_attitude(&self.params.ground_plane);
        let ups = desired_trunk_force(
            tp,
            &att.attitude,
            target,
            height,
            self.params.stance_height,
            &self.state.base_velocity_h,
        );
        trunk_torques(&jh, rows, &ups, tp).map(|t| t.into())
    }

    /// The trunk acceleration the inverse dynamics asks for (`[linear, angular]` in the base
    /// frame, the order of [`crate::coords::dynamics::BASE`]): while stepping, with the
    /// [`StanceModel::Pendulum`] the lateral and yaw acceleration of the paper's stance model
    /// (Eqs. 18–23) for the stance feet at the joint positions `q` and the trunk rotation `rot`
    /// (the base origin's acceleration, from the CoM's), and the stance's balance of a sustained
    /// yaw torque ([`Self::yaw_balance`]); zero otherwise.
    fn base_acceleration(&self, q: &[f64; NJ], rot: &BaseRotation) -> [f64; 6] {
        if !self.stepping() {
            return [0.0; 6];
        }
        let r = &rot.r;
        let com = r * Vector3::new(self.nominal.offset[0], self.nominal.offset[1], 0.0);
        let pendulum = match self.params.stance_model {
            StanceModel::Pendulum => self.pendulum_acceleration(q, r, &com),
            StanceModel::Rigid => None,
        };
        let balance = self.yaw_balance();
        if pendulum.is_none() && balance == 0.0 {
            return [0.0; 6];
        }
        let (ay, yaw_acc) = pendulum.unwrap_or((0.0, 0.0));
        // The CoM accelerates by (0, ÿ, 0); the trunk origin by that minus ψ̈ ẑ × (com − origin).
        let angular = Vector3::new(0.0, 0.0, yaw_acc + balance);
        let linear = Vector3::new(0.0, ay, 0.0) - angular.cross(&com);
        let (lin_b, ang_b) = (r.transpose() * linear, r.transpose() * angular);
        [lin_b.x, lin_b.y, lin_b.z, ang_b.x, ang_b.y, ang_b.z]
    }

    /// The paper's stance model (Eqs. 18–20): the CoM's lateral and the trunk's yaw acceleration
    /// for the stance feet at `q`, the trunk rotation `r` and the CoM `com` (horizontal frame,
    /// from the trunk origin). `None` with fewer than two stance legs.
    fn pendulum_acceleration(&self, q: &[f64; NJ], r: &Matrix3<f64>, com: &Vector3<f64>) -> Option<(f64, f64)> {
        let feet: [Vector3<f64>; 4] = std::array::from_fn(|i| r * self.legs[i].forward(&leg_values(q, i)));
        // DEVIATION from Eqs. (18)–(20): each leg pivots above its ellipse origin (its nominal
        // foothold), at the hips' height, not at its hip. The paper's model stands on feet under
        // the hips; HyQ's stance puts them 12 cm outside, and with the real hips every diagonal
        // pair would twist the trunk at rest (measured: ±3° roll and pitch, 3° of yaw drift
        // trotting in place). Relative to the nominal footholds the capture offsets of Eqs.
        // (28)–(29) are exactly the Δy of the model.
        // The ellipse origins are already in the horizontal frame; the pivot takes the hip's height.
        let hips: [Vector3<f64>; 4] = std::array::from_fn(|i| {
            let o = self.nominal.origins[i];
            Vector3::new(o.x, o.y, (r * self.legs[i].hip).z)
        });
        let g = self.model.gravity.norm();
        pendulum_acceleration(&feet, &hips, &self.state.stance, com, self.mass, self.nominal.yaw_inertia, g)
    }

    /// The yaw acceleration \[rad/s²\] the stance adds to cancel the estimated sustained yaw
    /// torque, `−α` ([`PushRecoveryParams::stance_yaw_balance`]; the external acceleration of
    /// the last tick): with push recovery, its sustained-push estimate and the balance on, and at
    /// least two stance legs (a couple); zero otherwise.
    fn yaw_balance(&self) -> f64 {
        let pr = &self.params.push_recovery;
        let active = pr.enabled && pr.stance_yaw_balance && pr.disturbance_tau.is_some();
        if active && self.state.stance.iter().filter(|&&s| s).count() >= 2 {
            -self.state.disturbance.z
        } else {
            0.0
        }
    }

    /// The rigid-body terms for the inverse dynamics and the touchdown estimate, in the
    /// controller's own model: base at the origin with its orientation and angular velocity from
    /// the IMU, zero linear velocity and the acceleration `base_acc`
    /// ([`Self::base_acceleration`]); joints at `meas` with the desired accelerations `qdd_des`.
    fn rigid_body_terms(
        &mut self,
        meas: &Measurement,
        base_acc: &[f64; 6],
        qdd_des: &[f64; NJ],
    ) -> Result<RigidBodyTerms, ControlError> {
        let c = meas.imu.orientation.coords;
        self.q[config::BASE_POSITION].copy_from_slice(&[0.0; 3]);
        self.q[config::BASE_ORIENTATION].copy_from_slice(&[c[0], c[1], c[2], c[3]]);
        let bind = &self.binding;
        self.q[config::JOINTS].copy_from_slice(&bind.to_model(&meas.joint_position));
        self.v[dynamics::BASE_LINEAR].copy_from_slice(&[0.0; 3]);
        self.v[dynamics::BASE_ANGULAR].copy_from_slice(meas.imu.angular_velocity.as_slice());
        self.v[dynamics::JOINTS].copy_from_slice(&bind.to_model(&meas.joint_velocity));
        self.a[dynamics::BASE].copy_from_slice(base_acc);
        self.a[dynamics::JOINTS].copy_from_slice(&bind.to_model(qdd_des));
        dy::rnea(&self.model, &mut self.data, &self.q, &self.v, &self.a)?;
        // The placements are rnea's, at the same q.
        dy::compute_joint_jacobians_at_placements(&self.model, &mut self.data)?;
        // Back into the controller's order: the base coordinates, then the joints, paper legs.
        let b = SVector::<f64, NV>::from_fn(|k, _| self.data.tau[bind.velocity_index(k)]);
        let mut foot_jacobians = [SMatrix::<f64, 3, NV>::zeros(); 4];
        for (j, &frame) in foot_jacobians.iter_mut().zip(&self.foot_frames) {
            dy::frame_jacobian(&self.model, &self.data, frame, ReferenceFrame::LocalWorldAligned, &mut self.jac)?;
            *j = SMatrix::<f64, 3, NV>::from_fn(|r, k| self.jac[(r, bind.velocity_index(k))]);
        }
        Ok(RigidBodyTerms { b, foot_jacobians })
    }

    /// The ground force on each foot \[N\] (world axes, paper leg order), estimated from the
    /// measured joint torques (Sec. III-A) with the leg's own dynamics `M q̈ + h` at the measured
    /// accelerations ([`MeasuredAcceleration`]: accelerometer, differentiated gyro and joint
    /// velocities), through the feet's Jacobians `foot_jacobians` of this tick's
    /// [`Self::rigid_body_terms`] (same `q`, `v`; RNEA runs once more with the measured `a`, reusing
    /// that call's placements and velocity terms).
    /// Also returns that `M q̈ + h` (controller order), whose base rows the push estimate reads.
    fn estimate_foot_forces(
        &mut self,
        meas: &Measurement,
        foot_jacobians: &[SMatrix<f64, 3, NV>; 4],
    ) -> Result<([Vector3<f64>; 4], SVector<f64, NV>), ControlError> {
        let (dt, tau) = (self.params.dt, self.params.touchdown.acceleration_filter_tau);
        let acc = self.state.measured_acceleration.update(&meas.imu.angular_velocity, &meas.joint_velocity, dt, tau);
        // The base origin's acceleration in base axes: specific force plus gravity (the IMU at the
        // trunk origin), the gyro's derivative.
        let r = meas.imu.orientation.to_rotation_matrix();
        let lin = meas.imu.linear_acceleration + r.inverse() * self.model.gravity;
        self.a[dynamics::BASE_LINEAR].copy_from_slice(lin.as_slice());
        self.a[dynamics::BASE_ANGULAR].copy_from_slice(&acc[..3]);
        let qdd: [f64; NJ] = std::array::from_fn(|k| acc[3 + k]);
        self.a[dynamics::JOINTS].copy_from_slice(&self.binding.to_model(&qdd));
        // `q` and `v` are those of `rigid_body_terms`'s RNEA (its Jacobian calls since leave the
        // placements and velocity terms as they are).
        dy::rnea_at_last_state(&self.model, &mut self.data, &self.a)?;
        let b = SVector::<f64, NV>::from_fn(|k, _| self.data.tau[self.binding.velocity_index(k)]);
        Ok((std::array::from_fn(|i| foot_force_from_torques(&foot_jacobians[i], &b, &meas.joint_torque, i)), b))
    }

    /// The sustained push the capture point balances ([`PushRecoveryParams::disturbance_tau`]):
    /// the external acceleration ([`external_acceleration`]: the base rows of `b_meas`, the
    /// whole-body `M q̈ + h` at the measured accelerations, less the estimated foot forces
    /// `forces` through the feet's Jacobians' base columns), low-passed. Zero when the option is
    /// off.
    fn estimate_disturbance(
        &self,
        meas: &Measurement,
        b_meas: &SVector<f64, NV>,
        foot_jacobians: &[SMatrix<f64, 3, NV>; 4],
        forces: &[Vector3<f64>; 4],
    ) -> Vector3<f64> {
        let Some(tau) = self.params.push_recovery.disturbance_tau else {
            return Vector3::zeros();
        };
        let base = dynamics::BASE.start;
        let wrench: [f64; 6] = std::array::from_fn(|r| b_meas[base + r]);
        let mut ground = [0.0; 6];
        for (j, f) in foot_jacobians.iter().zip(forces) {
            let share = j.fixed_view::<3, 6>(0, base).transpose() * f;
            ground.iter_mut().zip(share.iter()).for_each(|(g, s)| *g += s);
        }
        let r = meas.imu.orientation.to_rotation_matrix();
        let com = r * Vector3::new(self.nominal.offset[0], self.nominal.offset[1], 0.0);
        let raw = external_acceleration(&wrench, &ground, &r, &com, self.mass, self.nominal.yaw_inertia);
        let previous = self.state.disturbance;
        previous + (raw - previous) * (self.params.dt / (tau + self.params.dt))
    }

    /// Touchdown detection (Sec. III-A), per leg, from the estimated foot forces `foot_forces`
    /// \[N\] (world axes; their `z`) and this tick's `swing` legs: updates the load timers, then
    /// flags a touchdown (while stepping, a swing leg whose foot target descends, whose foot has
    /// been loaded above the threshold for the confirmation time and is not struck from the side
    /// this tick, [`Self::detect_side_strikes`]) and a false touchdown (a stance leg
    /// younger than [`TouchdownParams::bounce_time`] whose foot has carried no more than the
    /// threshold for the confirmation time). The output filters act on both at the next tick
    /// ([`LegFilter::adapt`]).
    fn detect_contact_events(&mut self, swing: &[bool; 4], foot_forces: &[Vector3<f64>; 4]) {
        let (stepping, td, dt) = (self.stepping(), self.params.touchdown, self.params.dt);
        // Half a tick of slack: the timer sums `dt` and must reach the window in whole ticks.
        let confirmed = td.confirm_time - 0.5 * dt;
        for i in 0..4 {
            let timer = load_timer(self.state.load_timer[i], foot_forces[i].z, td.force_threshold, dt);
            let descending = self.state.filters[i].vel.z < 0.0;
            self.state.load_timer[i] = timer;
            let landed = !self.state.strike[i];
            self.state.touchdown[i] = stepping && swing[i] && descending && landed && timer >= confirmed;
            let young = self.state.stance_time[i] <= td.bounce_time;
            self.state.unloaded[i] = stepping && !swing[i] && young && timer <= -confirmed;
        }
    }

    /// The swing feet struck from the side this tick (while stepping, with the reflex on): the
    /// estimated foot force `foot_forces[i]` (world axes, turned into the horizontal frame by the
    /// IMU's yaw) pushes the foot back against its step direction
    /// ([`crate::stumble::is_side_strike`]) *and* the foot lags its target along that direction
    /// by more than [`StumbleParams::min_lag`]: it is held back, not swinging freely (the feet
    /// from the leg kinematics at this tick's joint targets `q_des` and at the encoders of
    /// `meas`, base frame; the direction turned by the IMU's roll and pitch in `att`); only the
    /// `swing` legs. A struck foot's measured position (horizontal frame, relative to its ellipse
    /// origin) is kept for the reflex: it holds the foot back from where the foot is, not from
    /// where its target has gone on to.
    fn detect_side_strikes(
        &mut self,
        swing: &[bool; 4],
        q_des: &[f64; NJ],
        foot_forces: &[Vector3<f64>; 4],
        meas: &Measurement,
        att: &TrunkAttitude,
    ) {
        let p = self.params.stumble;
        if !p.enabled || !self.stepping() {
            self.state.strike = [false; 4];
            self.state.strike_timer = [0.0; 4];
            return;
        }
        let r = meas.imu.orientation.to_rotation_matrix().into_inner();
        for i in 0..4 {
            let f_h = world_to_horizontal(&r, &foot_forces[i]);
            let dir = self.state.step_direction[i];
            let pushed = swing[i] && is_side_strike(&f_h, &dir, self.params.touchdown.force_threshold, p.side_ratio);
            // The lag in the base frame, between the feet at the joint targets and at the
            // encoders: the joint-space tracking error, whatever attitude the kinematic adjustment
            // (Sec. III-B) mapped the targets with (measured: comparing horizontal-frame targets
            // with the feet turned by the current attitude read 2–5 cm of "lag" in free swings
            // while the trunk pitched on a step down).
            let foot = pushed.then(|| self.legs[i].forward(&leg_values(&meas.joint_position, i)));
            let lag = |x: &Vector3<f64>| {
                let target = self.legs[i].forward(&leg_values(q_des, i));
                (target - x).dot(&(att.rotation.r.transpose() * dir))
            };
            let strike = foot.is_some_and(|x| lag(&x) > p.min_lag) && !self.recedes(i, meas, att);
            self.state.strike[i] = strike;
            self.state.strike_timer[i] = if strike { self.state.strike_timer[i] + self.params.dt } else { 0.0 };
            if let Some(x) = foot.filter(|_| strike) {
                self.state.struck_foot[i] = att.rotation.r * x - self.ellipse_origin(i);
            }
        }
    }

    /// Swing foot `i` moves backward over the ground faster than [`StumbleParams::max_recoil`]
    /// ([`crate::stumble::recedes_from_a_face`]): its velocity relative to the trunk from the
    /// encoders (`J q̇ + ω × p`, base frame, turned into the horizontal frame by the IMU's roll and
    /// pitch in `att`) plus the trunk's estimated velocity (Eq. 30).
    fn recedes(&self, i: usize, meas: &Measurement, att: &TrunkAttitude) -> bool {
        let q = leg_values(&meas.joint_position, i);
        let qd = leg_values(&meas.joint_velocity, i);
        let p = self.legs[i].forward(&q);
        let relative = self.legs[i].jacobian(&q) * Vector3::from(qd) + meas.imu.angular_velocity.cross(&p);
        let v_ground = self.state.base_velocity_h + att.rotation.r * relative;
        recedes_from_a_face(&v_ground, &self.state.step_direction[i], self.params.stumble.max_recoil)
    }

    /// The inverse-dynamics feed-forward (Sec. III-C): contact-consistent torques for the desired
    /// accelerations (in `rb`) over the contact set: the planned-stance legs, optionally only
    /// those whose estimated vertical foot force `foot_force_z` \[N\] is above the touchdown
    /// threshold ([`ControllerParams::id_loaded_legs_only`]). Zero when it is off.
    fn feed_forward(&self, rb: &RigidBodyTerms, foot_force_z: &[f64; 4]) -> [f64; NJ] {
        if !self.params.inverse_dynamics {
            return [0.0; NJ];
        }
        let mut jc = [SMatrix::<f64, 3, NV>::zeros(); 4];
        let mut n = 0;
        for i in 0..4 {
            let loaded = foot_force_z[i] > self.params.touchdown.force_threshold;
            if self.state.stance[i] && (!self.params.id_loaded_legs_only || loaded) {
                jc[n] = rb.foot_jacobians[i];
                n += 1;
            }
        }
        contact_consistent_torques(&rb.b, &jc, n).0.into()
    }

    /// Joint PD (Sec. III-C) with separate swing and stance gains on the targets `joints`, plus the
    /// feed-forward `tau_ff` and the trunk torques `tau_tc`; records the parts in
    /// [`ControllerState::torque_parts`] and returns the torques saturated at the effort limits.
    fn joint_control(
        &mut self,
        meas: &Measurement,
        joints: &JointTargets,
        tau_ff: &[f64; NJ],
        tau_tc: &[f64; NJ],
    ) -> [f64; NJ] {
        let mut tau = [0.0; NJ];
        for i in 0..4 {
            let (kp, kd) = if self.state.stance[i] {
                (self.params.kp_stance, self.params.kd_stance)
            } else {
                (self.params.kp_swing, self.params.kd_swing)
            };
            for k in leg_joints(i) {
                let pd = kp * (joints.q[k] - meas.joint_position[k]) + kd * (joints.qd[k] - meas.joint_velocity[k]);
                let parts = &mut self.state.torque_parts;
                // DEVIATION (beyond the paper; docs/paper-map.md): the joints' Coulomb friction
                // of the model, compensated along the desired velocity (the rigid-body inverse
                // dynamics leaves it out). None on HyQ (its URDF's friction is 0).
                let ff = if self.friction[k] == 0.0 {
                    tau_ff[k]
                } else {
                    tau_ff[k] + self.friction[k] * (joints.qd[k] / FRICTION_VELOCITY).tanh()
                };
                parts.feed_forward[k] = ff;
                parts.trunk[k] = tau_tc[k];
                parts.pd[k] = pd;
                tau[k] = (ff + tau_tc[k] + pd).clamp(-self.effort[k], self.effort[k]);
            }
        }
        tau
    }

    /// The tick's output: damping only if a torque is not finite; the measurement's fault, if
    /// any, in the status.
    fn finish(&mut self, tau: [f64; NJ], joints: &JointTargets, fault: Option<Fault>) -> Output {
        if tau.iter().any(|t| !t.is_finite()) {
            return self.damp_only(Fault::NonFiniteTorque, None);
        }
        // A measurement fault held over: reported, while the status machine carries on (the gait
        // goes on through a short fault on the last valid measurement).
        let status = fault.map_or(self.state.status, Status::Fault);
        Output { tau, q_des: joints.q, qd_des: joints.qd, status, ik_clamped: joints.clamped }
    }

    fn set_status(&mut self, s: Status, t: f64) {
        self.state.status = s;
        self.state.status_since = Some(t);
    }

    /// Damping only (a safe reaction to a fault with no valid measurement to hold, or held too
    /// long): `−kd_stance q̇` with the velocities of `current` where they are finite and below
    /// [`MAX_DAMPED_VELOCITY`], else of the last valid measurement.
    fn damp_only(&mut self, f: Fault, current: Option<&Measurement>) -> Output {
        self.state.status = Status::Fault(f);
        let mut out = Output {
            tau: [0.0; NJ],
            q_des: [0.0; NJ],
            qd_des: [0.0; NJ],
            status: self.state.status,
            ik_clamped: false,
        };
        if let Some(m) = self.state.last_measurement {
            for k in 0..NJ {
                let v = current
                    .map(|c| c.joint_velocity[k])
                    .filter(|v| v.abs() <= MAX_DAMPED_VELOCITY)
                    .unwrap_or(m.joint_velocity[k]);
                out.q_des[k] = m.joint_position[k];
                out.tau[k] = (-self.params.kd_stance * v).clamp(-self.effort[k], self.effort[k]);
            }
        }
        out
    }
}

/// Stance velocity of the foot at ellipse origin `o` for omni-directional motion (notes):
/// `V_i = [V_x − ψ̇ y_i, V_y + ψ̇ x_i, 0]` for the velocity command `v` (forward, lateral, yaw rate).
fn stance_velocity(v: &Vector3<f64>, o: &Vector3<f64>) -> Vector3<f64> {
    let (vx, vy, wz) = (v.x, v.y, v.z);
    Vector3::new(vx - wz * o.y, vy + wz * o.x, 0.0)
}

/// Leg `i`'s primitive `X_p` and its rate (horizontal frame, relative to the ellipse origin) from
/// the CPG state `s` and its derivative `d`: the normalised ellipse along the stance velocity `vi`,
/// scaled by the leg's step length `|V_i| D_f / f` and the step height, its centre moved back along
/// `vi` by the command's `stance_shift` of the step length.
fn leg_primitive(s: &CpgState, d: &CpgState, i: usize, vi: &Vector3<f64>, c: &Command) -> (Vector3<f64>, Vector3<f64>) {
    let (dir, l_i) = step_direction_and_length(vi, c);
    let xp = dir * (s.u[i] * l_i / 2.0 - c.stance_shift * l_i) + Vector3::new(0.0, s.y[i], s.w[i] * c.step_height);
    let xdp = dir * (d.u[i] * l_i / 2.0) + Vector3::new(0.0, d.y[i], d.w[i] * c.step_height);
    (xp, xdp)
}

/// The direction of a leg's step and its length `|V_i| D_f / f` \[m\] for its stance velocity
/// `vi` under the command `c` (+x and zero length when the leg does not move).
fn step_direction_and_length(vi: &Vector3<f64>, c: &Command) -> (Vector3<f64>, f64) {
    let speed = vi.norm();
    let dir = if speed > 1e-9 { vi / speed } else { Vector3::x() };
    (dir, speed * c.duty_factor / c.step_frequency_hz)
}

/// The trunk origin's mean height above the stance feet \[m\], from the legs' kinematics at joint
/// positions `q` rotated into the horizontal frame by `r` = `R_b^h`.
fn trunk_height_above_stance(
    legs: &[LegGeometry; 4],
    q: &[f64; NJ],
    r: &Matrix3<f64>,
    stance: &[bool; 4],
    ground: &GroundPlane,
) -> f64 {
    let (mut h, mut n) = (0.0, 0.0);
    for i in 0..4 {
        if stance[i] {
            let f = r * legs[i].forward(&leg_values(q, i));
            // The ground under the trunk origin: each foot's height less the plane's rise to it.
            h -= f.z - ground.rise(f.x, f.y);
            n += 1.0;
        }
    }
    h / n
}

/// `Υ_des` of Eq. (16) in the order of [`crate::coords::trunk`]: a PD on roll and pitch toward zero
/// (attitude `att`), and, with the trunk's measured `height` above its stance feet, the optional
/// vertical base force toward `nominal_height` damped by the estimated vertical velocity of
/// `base_velocity_h` (notes).
fn desired_trunk_force(
    tp: &TrunkParams,
    att: &Attitude,
    (roll_des, pitch_des): (f64, f64),
    height: Option<f64>,
    nominal_height: f64,
    base_velocity_h: &Vector3<f64>,
) -> SVector<f64, NV> {
    let mut ups = SVector::<f64, NV>::zeros();
    ups[trunk::ROLL] = -tp.kp_roll * (att.roll - roll_des) - tp.kd_roll * att.roll_rate;
    ups[trunk::PITCH] = -tp.kp_pitch * (att.pitch - pitch_des) - tp.kd_pitch * att.pitch_rate;
    if let Some(h) = height {
        ups[trunk::HEIGHT] = tp.kp_height * (nominal_height - h) - tp.kd_height * base_velocity_h.z;
    }
    ups
}

/// The oscillator parameters of a command. The network runs in normalised coordinates; the
/// controller scales x̄ per leg by its own step length |V_i| D_f / f, so `step_length` keeps its
/// default here.
fn cpg_params(c: &Command, lags: [f64; 4]) -> CpgParams {
    CpgParams {
        lags,
        step_height: [c.step_height; 4],
        duty_factor: c.duty_factor,
        step_frequency_hz: c.step_frequency_hz,
        ..CpgParams::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hyq(params: ControllerParams) -> Controller {
        Controller::new(rcf_dynamics::hyq::model(), params).unwrap()
    }

    fn imu(roll: f64, pitch: f64, yaw: f64, w: Vector3<f64>) -> Imu {
        Imu {
            orientation: UnitQuaternion::from_euler_angles(roll, pitch, yaw),
            angular_velocity: w,
            linear_acceleration: Vector3::new(0.0, 0.0, 9.81),
        }
    }

    #[test]
    fn heading_hold_turns_back_toward_the_target_and_is_off_by_default() {
        let mut c = hyq(ControllerParams { heading_gain: Some(1.0), ..ControllerParams::default() });
        c.state.status = Status::Walking;
        c.state.heading_target = 0.1;
        // The IMU reads 0.3 rad: turn back at 1.0 · (0.1 − 0.3) rad/s; across ±π the short way.
        assert!((c.hold_heading(&imu(0.0, 0.0, 0.3, Vector3::zeros())) + 0.2).abs() < 1e-12);
        c.state.heading_target = 3.1;
        assert!((c.hold_heading(&imu(0.0, 0.0, -3.1, Vector3::zeros())) + 0.0832).abs() < 1e-3);
        // Large errors are clamped to 0.5 rad/s.
        c.state.heading_target = 2.0;
        assert_eq!(c.hold_heading(&imu(0.0, 0.0, 0.0, Vector3::zeros())), 0.5);
        let mut off = hyq(ControllerParams::default());
        off.state.status = Status::Walking;
        assert_eq!(off.hold_heading(&imu(0.0, 0.0, 0.3, Vector3::zeros())), 0.0);
        assert!((off.state.heading_target - 0.3).abs() < 1e-12);
    }

    #[test]
    fn attitude_reads_roll_and_pitch_whatever_the_yaw() {
        let att = TrunkAttitude::from_imu(&imu(0.1, -0.2, 2.5, Vector3::zeros()));
        assert!((att.attitude.roll - 0.1).abs() < 1e-12 && (att.attitude.pitch + 0.2).abs() < 1e-12, "{att:?}");
        // R_b^h is the yaw-free part of the orientation.
        let r_no_yaw = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.0).to_rotation_matrix().into_inner();
        assert!((att.rotation.r - r_no_yaw).amax() < 1e-12);
        // Level trunk: the gyro's rates are the Euler rates.
        let w = Vector3::new(0.3, -0.4, 0.5);
        let level = TrunkAttitude::from_imu(&imu(0.0, 0.0, 1.0, w));
        assert!((level.euler_rates() - w).amax() < 1e-15, "{:?}", level.euler_rates());
    }

    #[test]
    fn the_nominal_stance_of_hyq_is_centred_under_its_com() {
        let c = hyq(ControllerParams::default());
        let n = c.nominal_stance();
        // The numbers the parameter docs quote.
        assert!((n.offset[0] - 0.039).abs() < 5e-4 && (n.offset[1] - 0.015).abs() < 5e-4, "{:?}", n.offset);
        assert!((n.yaw_lever - 0.395).abs() < 5e-4, "{}", n.yaw_lever);
        assert!((n.leg_lateral_stiffness - 2779.5).abs() < 0.5, "{}", n.leg_lateral_stiffness);
        assert_eq!(n.origins[0].x - n.origins[2].x, 2.0 * 0.3735);
        // Given values are used as they are.
        let mut p = ControllerParams { stance_offset: Some([0.0, 0.0]), ..ControllerParams::default() };
        p.push_recovery.yaw_lever = Some(0.0);
        p.push_recovery.leg_lateral_stiffness = Some(5.0);
        let c = hyq(p);
        let n = c.nominal_stance();
        assert_eq!((n.offset, n.yaw_lever, n.leg_lateral_stiffness), ([0.0, 0.0], 0.0, 5.0));
        assert_eq!(n.origins[1], Vector3::new(0.3735, -0.33, -0.58));
        assert_eq!(c.params().stance_offset, Some([0.0, 0.0]));
    }

    #[test]
    fn the_status_machine_stands_up_walks_and_recovers_from_a_fault() {
        let mut c = hyq(ControllerParams::default());
        c.state.status_since = Some(1.0);
        assert_eq!(c.next_status(2.4, None), None);
        assert_eq!(c.next_status(2.5, None), Some(Status::Standing));
        c.enter_status(Status::Standing, 2.5);
        assert_eq!(c.next_status(2.6, None), None);
        c.set_command(Command { walk: true, ..Command::default() }).unwrap();
        assert_eq!(c.next_status(2.6, None), Some(Status::Walking));
        c.enter_status(Status::Walking, 2.6);
        assert!(c.state.filters.iter().all(|f| f.touched_down));
        c.state.status = Status::Fault(Fault::NonFiniteMeasurement);
        assert_eq!(c.next_status(2.7, Some(Fault::NonFiniteMeasurement)), None);
        assert_eq!(c.next_status(2.7, None), Some(Status::Standing));
    }

    #[test]
    fn the_stand_up_ends_at_rest_on_the_ellipse_origins() {
        let mut c = hyq(ControllerParams::default());
        c.state.stand_start = [Vector3::new(0.1, 0.2, -0.4); 4];
        let start = c.stand_up_targets(0.0);
        assert_eq!(start.pos, c.state.stand_start);
        let end = c.stand_up_targets(c.params.stand_up_time);
        for i in 0..4 {
            assert!((end.pos[i] - c.nominal.origins[i]).amax() < 1e-15);
            assert_eq!(end.vel[i], Vector3::zeros());
        }
        assert!(end.deep_stance.iter().all(|&d| d) && end.swing.iter().all(|&s| !s));
    }

    #[test]
    fn sagittal_offsets_move_only_swing_feet_by_the_forward_velocity_error() {
        let mut p = ControllerParams::default();
        p.push_recovery.enabled = true;
        let mut c = hyq(p);
        c.state.status = Status::Walking;
        c.state.stance = [true, false, false, true];
        c.state.base_velocity_h = Vector3::new(0.4, 0.0, 0.0);
        c.state.sagittal_offsets = [0.01; 4];
        // On by default, bounded by the workspace fit alone.
        assert!(c.params.push_recovery.sagittal_capture);
        assert_eq!(c.params.push_recovery.sagittal_max_offset, None);
        let d = c.sagittal_offsets(0.0);
        let h_over_g = 0.58f64 / c.model.gravity.norm();
        assert_eq!((d[0], d[3]), (0.01, 0.01), "stance legs keep theirs");
        assert!((d[1] - 0.4 * h_over_g.sqrt()).abs() < 1e-12 && d[1] == d[2], "{d:?}");
        // A sustained forward push adds its balancing foothold, h/g per m/s².
        c.state.disturbance.x = 1.0;
        let d = c.sagittal_offsets(0.0);
        assert!((d[1] - 0.4 * h_over_g.sqrt() - h_over_g).abs() < 1e-12, "{d:?}");
        c.state.base_velocity_h.x = 5.0;
        assert!(c.sagittal_offsets(0.0)[1] > 1.0, "no fixed clamp by default");
        c.params.push_recovery.sagittal_max_offset = Some(0.2);
        assert_eq!(c.sagittal_offsets(0.0)[1], 0.2, "the lab's clamp");
        c.params.push_recovery.sagittal_capture = false;
        assert_eq!(c.sagittal_offsets(0.0), [0.0; 4]);
        // Neither the clamp nor the workspace fit: nothing would bound it, a named error.
        let mut p = ControllerParams::default();
        p.push_recovery.workspace_margin = None;
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("push_recovery.sagittal_max_offset") && e.contains("workspace_margin"), "{e}");
        p.push_recovery.sagittal_max_offset = Some(0.2);
        assert!(p.validate().is_ok());
    }

    #[test]
    fn touchdowns_need_the_confirmation_window_and_young_stances_that_unload_are_flagged() {
        let mut p = ControllerParams::default();
        p.touchdown.confirm_time = 0.003;
        p.touchdown.bounce_time = 0.04;
        let mut c = hyq(p);
        c.state.status = Status::Walking;
        c.state.filters[0].vel.z = -0.2; // LF's target descends
        let swing = [true, false, false, false];
        let loaded = [80.0, 300.0, 300.0, 300.0].map(|z| Vector3::new(0.0, 0.0, z));
        for tick in 1..=3 {
            c.detect_contact_events(&swing, &loaded);
            assert_eq!(c.state.touchdown[0], tick == 3, "tick {tick}");
        }
        // A young stance (RF) that carries nothing for the window is a false touchdown; an old
        // one (LH) is left alone.
        c.state.stance_time = [0.0, 0.01, 0.2, 0.2];
        let unloaded = [80.0, 0.0, 0.0, 300.0].map(|z| Vector3::new(0.0, 0.0, z));
        for _ in 0..3 {
            c.detect_contact_events(&swing, &unloaded);
        }
        assert_eq!(c.state.unloaded, [false, true, false, false]);
    }

    #[test]
    fn a_swing_foot_struck_from_the_side_is_no_touchdown() {
        // LF swings; its joint targets put its foot `lag` ahead of the measured foot along the
        // step direction (base x: the trunk is level).
        let targets = |c: &Controller, m: &Measurement, lag: f64| {
            let foot = c.legs[0].forward(&leg_values(&m.joint_position, 0));
            let mut q_des = m.joint_position;
            q_des[leg_joints(0)].copy_from_slice(&c.legs[0].inverse(&(foot + Vector3::x() * lag)).q);
            q_des
        };
        let events = |c: &mut Controller, f: &[Vector3<f64>; 4], m: &Measurement, lag: f64| {
            let (q_des, att, swing) =
                (targets(c, m, lag), TrunkAttitude::from_imu(&m.imu), [true, false, false, false]);
            c.detect_side_strikes(&swing, &q_des, f, m, &att);
            c.detect_contact_events(&swing, f);
        };
        let walking = |p: ControllerParams| {
            let mut c = hyq(p);
            c.state.status = Status::Walking;
            c.state.filters[0].vel.z = -0.2; // LF's target descends
            c.state.step_direction[0] = Vector3::x();
            c
        };
        let mut c = walking(ControllerParams::default());
        // The IMU turned by 90° of yaw: the trunk walks along the world's y, and a riser's face
        // pushes the foot back along −y.
        let mut m = standing_measurement();
        m.imu.orientation = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let riser =
            [Vector3::new(0.0, -200.0, 60.0), Vector3::new(0.0, 0.0, 300.0), Vector3::zeros(), Vector3::zeros()];
        // The foot on its target (swinging freely): the force alone is no strike (an estimate
        // misread during a fast swing).
        events(&mut c, &riser, &m, 0.0);
        assert!(!c.state.strike[0] && c.state.touchdown[0]);
        let mut c = walking(ControllerParams::default());
        for _ in 0..5 {
            events(&mut c, &riser, &m, 0.05);
            assert!(c.state.strike[0] && !c.state.touchdown[0], "{:?}", c.state.strike);
        }
        assert!((c.state.strike_timer[0] - 0.005).abs() < 1e-12, "{}", c.state.strike_timer[0]);
        // Stance legs are never struck; the foot once on top (load mostly vertical) lands.
        assert_eq!(c.state.strike[1..], [false; 3]);
        let top = [Vector3::new(0.0, -60.0, 200.0), riser[1], riser[2], riser[3]];
        events(&mut c, &top, &m, 0.05);
        assert!(!c.state.strike[0] && c.state.touchdown[0] && c.state.strike_timer[0] == 0.0);
        // With the reflex off, the strike is a touchdown (the paper's load-only rule).
        let mut off = ControllerParams::default();
        off.stumble.enabled = false;
        let mut c = walking(off);
        events(&mut c, &riser, &m, 0.05);
        assert!(!c.state.strike[0] && c.state.touchdown[0]);
    }

    #[test]
    fn capture_offsets_move_only_swing_feet_and_keep_them_off_the_midline() {
        let mut p = ControllerParams { stance_width: 0.1, ..ControllerParams::default() };
        p.push_recovery.enabled = true;
        let mut c = hyq(p);
        // Not stepping: no offsets.
        c.state.capture_offsets = [0.01; 4];
        assert_eq!(c.capture_offsets(0.0), [0.0; 4]);
        c.state.status = Status::Walking;
        c.state.stance = [true, false, false, true];
        c.state.base_velocity_h = Vector3::new(0.0, -10.0, 0.0);
        let d = c.capture_offsets(0.0);
        // Stance legs keep their offsets.
        assert_eq!((d[0], d[3]), (0.01, 0.01));
        // RF (right) steps out by the clamp; LH (left) stops 3 cm from the midline.
        assert_eq!(d[1], -p.push_recovery.max_offset);
        assert!((c.nominal.origins[2].y + d[2] - p.push_recovery.min_midline_distance).abs() < 1e-15, "{d:?}");
    }

    #[test]
    fn a_strike_brings_the_careful_cadence_for_its_hold_time_and_the_commanded_one_after() {
        let p = ControllerParams::default();
        let mut c = hyq(p);
        let trot = Command { walk: true, forward_velocity: 0.35, step_height: 0.12, ..Command::default() };
        c.set_command(trot).unwrap();
        c.state.velocity_command = Vector3::new(0.35, 0.0, 0.0);
        let commanded = trot.cadence_fields();
        let l = &p.command_limits;
        let careful = careful_cadence(&commanded, 0.35, &p.careful_gait, l.max_step_height, l.max_step_frequency_hz);
        let dt = p.dt;
        let run = |c: &mut Controller, from: f64, to: f64| {
            let mut t = from;
            while t < to - 0.5 * dt {
                c.take_care(t).unwrap();
                c.state.strike_timer = [0.0; 4];
                t += dt;
            }
        };
        // No strike: the command's own cadence.
        run(&mut c, 0.0, 1.0);
        assert_eq!((c.state.careful_level, c.command().cadence_fields()), (0.0, commanded));
        // A strike confirmed on RH: the level rises over the blend time to the careful cadence,
        // the CPG's with it, and stays for the hold time.
        c.state.strike_timer[3] = p.stumble.confirm_time;
        run(&mut c, 1.0, 1.0 + 0.5 * p.careful_gait.blend_time);
        assert!((c.state.careful_level - 0.5).abs() < 0.01, "{}", c.state.careful_level);
        run(&mut c, 1.15, 1.0 + p.careful_gait.hold_time);
        assert_eq!((c.state.careful_level, c.command().cadence_fields()), (1.0, careful));
        let cpg = c.state.cpg.params();
        assert_eq!(
            (cpg.step_frequency_hz, cpg.duty_factor, cpg.step_height[0]),
            (careful.step_frequency_hz, careful.duty_factor, careful.step_height)
        );
        // Then back, exactly, to the commanded cadence.
        run(&mut c, 1.0 + p.careful_gait.hold_time, 2.0 + p.careful_gait.hold_time);
        assert_eq!((c.state.careful_level, c.command().cadence_fields()), (0.0, commanded));
        // A pair gait's strikes do not count.
        c.set_command(Command { gait: Gait::Bound, ..trot }).unwrap();
        c.state.strike_timer = [p.stumble.confirm_time; 4];
        c.take_care(10.0).unwrap();
        assert_eq!(c.state.careful_level, 0.0);
    }

    #[test]
    fn capture_steps_are_fitted_to_the_legs_workspace_in_the_base_frame() {
        let mut p = ControllerParams::default();
        p.push_recovery.enabled = true;
        let margin = p.push_recovery.workspace_margin.unwrap();
        let mut c = hyq(p);
        c.state.status = Status::Walking;
        c.state.stance = [true, false, false, true];
        // Past the kinematic adjustment's blend: the swing targets are mapped with the roll.
        c.state.swing_time = [1.0; 4];
        // RF steps 0.7 m inward and LH 0.7 m outward (beyond both legs' reach), RF 0.3 m forward.
        let (dy, dx) = ([0.7; 4], [0.0, 0.3, 0.0, 0.0]);
        let fitted = |c: &mut Controller, roll: f64| {
            c.state.capture_offsets = dy;
            c.state.sagittal_offsets = dx;
            c.fit_capture_steps_to_workspace(&Attitude { roll, ..Attitude::default() });
            (c.state.capture_offsets, c.state.sagittal_offsets)
        };
        for roll in [0.0, 0.2, -0.2] {
            let (y, x) = fitted(&mut c, roll);
            // Stance legs keep theirs.
            assert_eq!((y[0], y[3], x[0], x[3]), (dy[0], dy[3], dx[0], dx[3]));
            let att = Attitude { roll, ..Attitude::default() };
            let k = c.kinematic_adjustment_gain();
            for i in [1, 2] {
                // Scaled together, and the landing foothold is reached with the margin, but a step
                // 1 % longer is not.
                let s = y[i] / dy[i];
                assert!(s > 0.0 && s < 1.0 && (x[i] - s * dx[i]).abs() < 1e-15, "leg {i}: {s}");
                let a = c.leg_attitude(i, &att);
                let foothold = |f: f64| {
                    let h = c.nominal.origins[i] + Vector3::new(f * x[i], f * y[i], 0.0);
                    horizontal_to_base(&a, k, &h, &Vector3::zeros(), &Vector3::zeros()).0
                };
                assert!(c.legs[i].reaches(&foothold(1.0), margin), "leg {i}, roll {roll}");
                assert!(!c.legs[i].reaches(&foothold(1.01), margin), "leg {i}, roll {roll}");
            }
        }
        // The room depends on the roll (the base frame's), and the option off leaves the steps alone.
        assert_ne!(fitted(&mut c, 0.2).0[1], fitted(&mut c, -0.2).0[1]);
        c.params.push_recovery.workspace_margin = None;
        assert_eq!(fitted(&mut c, 0.2), (dy, dx));
    }

    #[test]
    fn the_trunk_force_fills_the_trunk_controller_order() {
        let tp = TrunkParams::default();
        let att = Attitude { roll: 0.1, pitch: -0.05, roll_rate: 0.2, pitch_rate: 0.3, ..Attitude::default() };
        let ups = desired_trunk_force(&tp, &att, (0.0, 0.0), Some(0.57), 0.58, &Vector3::new(0.0, 0.0, -0.1));
        assert_eq!(ups[trunk::ROLL], -2000.0 * 0.1 - 200.0 * 0.2);
        assert_eq!(ups[trunk::PITCH], 2000.0 * 0.05 - 200.0 * 0.3);
        assert!((ups[trunk::HEIGHT] - (5000.0 * 0.01 + 400.0 * 0.1)).abs() < 1e-9);
        let others = (0..NV).filter(|k| ![trunk::ROLL, trunk::PITCH, trunk::HEIGHT].contains(k));
        assert!(others.into_iter().all(|k| ups[k] == 0.0));
        assert_eq!(desired_trunk_force(&tp, &att, (0.0, 0.0), None, 0.58, &Vector3::zeros())[trunk::HEIGHT], 0.0);
    }

    /// HyQ standing in its SRDF pose, level and at rest.
    fn standing_measurement() -> Measurement {
        let model = rcf_dynamics::hyq::model();
        let q = rcf_dynamics::hyq::standing(&model);
        let mut meas = Measurement {
            time: 0.0,
            joint_position: [0.0; NJ],
            joint_velocity: [0.0; NJ],
            joint_torque: [0.0; NJ],
            imu: imu(0.0, 0.0, 0.0, Vector3::zeros()),
        };
        meas.joint_position.copy_from_slice(&q[config::JOINTS]);
        meas
    }

    #[test]
    fn rigid_body_terms_give_the_weight_on_four_standing_feet() {
        let mut c = hyq(ControllerParams::default());
        let model = rcf_dynamics::hyq::model();
        let rb = c.rigid_body_terms(&standing_measurement(), &[0.0; 6], &[0.0; NJ]).unwrap();
        // At rest b is the gravity vector: its vertical base force is the robot's weight.
        let weight = model.total_mass() * model.gravity.norm();
        assert!((rb.b[dynamics::BASE_LINEAR.start + 2] - weight).abs() < 1e-9 * weight, "{}", rb.b);
        // Joint torques that carry the weight are read back as about a quarter of it per foot.
        // The measured accelerations at rest: the accelerometer reads +g, nothing moves.
        let mut meas = standing_measurement();
        meas.joint_torque = c.feed_forward(&rb, &[0.0; 4]);
        meas.imu.linear_acceleration = -(meas.imu.orientation.inverse() * model.gravity);
        let (forces, b) = c.estimate_foot_forces(&meas, &rb.foot_jacobians).unwrap();
        let fz = forces.map(|f| f.z);
        assert!((fz.iter().sum::<f64>() - weight).abs() < 1e-6 * weight, "{fz:?}");
        assert!(fz.iter().all(|&f| f > 0.15 * weight && f < 0.35 * weight), "{fz:?}");
        // The ground forces explain the whole momentum rate: no sustained push.
        c.state.disturbance = Vector3::new(1.0, 1.0, 1.0);
        let d = c.estimate_disturbance(&meas, &b, &rb.foot_jacobians, &forces);
        let k = c.params.dt / (0.2 + c.params.dt);
        assert!((d - Vector3::repeat(1.0 - k)).norm() < 1e-9, "{d}");
    }

    #[test]
    fn a_failing_foot_jacobian_is_an_error_of_the_tick() {
        let mut c = hyq(ControllerParams::default());
        assert!(c.step(&standing_measurement()).is_ok());
        // A Jacobian buffer of the wrong size (never, unless the controller is broken).
        c.jac = DMatrix::zeros(6, 5);
        let e = c.step(&standing_measurement()).unwrap_err();
        assert!(matches!(e, ControlError::Dynamics(DynamicsError::SizeMismatch { .. })), "{e:?}");
        assert!(e.to_string().starts_with("controller dynamics: "), "{e}");
    }
}
