//! The file's schema: the serde types of a scenario, one per section, with every key's meaning,
//! unit, range and default in its documentation.

use super::parse::Origin;
use rcf_control::cadence::CadenceMode;
use rcf_control::controller::Command;
use rcf_control::cpg::Gait;
use serde::Deserialize;
use std::path::PathBuf;

/// A scenario: what one run does. Deserialised from TOML (see the module documentation).
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// Name of the run, used for the output files (letters, digits, `_`, `-`, `.`). Default: the
    /// file's stem.
    pub name: Option<String>,
    /// Free text.
    pub description: String,
    /// Simulated time of the run from t = 0 \[s\], in (0, 3600] (default 10). The controller
    /// stands up during its first `stand_up_time` (1.5 s).
    pub duration: f64,
    /// Default seed of the sensor noise (`sensors.seed`) and of a rough terrain (`terrain.seed`)
    /// (default 0).
    pub seed: u64,
    /// The robot.
    pub robot: RobotSpec,
    /// The ground.
    pub terrain: TerrainSpec,
    /// Gait parameters and the command schedule.
    pub gait: GaitSpec,
    /// External pushes (`[[disturbance]]` tables).
    #[serde(rename = "disturbance")]
    pub disturbances: Vec<DisturbanceSpec>,
    /// Controller switches.
    pub controller: ControllerSwitches,
    /// Sensor noise.
    pub sensors: SensorSpec,
    /// Logging.
    pub log: LogSpec,
    /// What the run must show for `rcf run` to succeed (exit code 1 otherwise).
    pub expect: ExpectSpec,
    #[serde(skip)]
    pub(super) origin: Origin,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: None,
            description: String::new(),
            duration: 10.0,
            seed: 0,
            robot: RobotSpec::default(),
            terrain: TerrainSpec::default(),
            gait: GaitSpec::default(),
            disturbances: Vec::new(),
            controller: ControllerSwitches::default(),
            sensors: SensorSpec::default(),
            log: LogSpec::default(),
            expect: ExpectSpec::default(),
            origin: Origin::default(),
        }
    }
}

/// `[robot]`: the embedded HyQ (`model = "hyq"`, the default) or a URDF file (`urdf = "path"`,
/// relative to the scenario file). A URDF robot must be one the controller can drive: a HyQ-like
/// quadruped (legs `lf`, `rf`, `lh`, `rh` with HAA, HFE, KFE joints named as HyQ's, feet
/// `lf_foot`…`rh_foot` with collision spheres).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotSpec {
    /// An embedded model.
    pub model: Option<RobotModel>,
    /// A URDF file.
    pub urdf: Option<PathBuf>,
    /// A shipped robot (`hyq`, `anymal_c`, `a1`, `solo12`) or a robot file (`*.toml`, relative to
    /// the scenario's directory; `robots/README.md`).
    pub name: Option<String>,
}

/// The embedded robots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RobotModel {
    /// IIT's HyQ (`models/hyq`).
    Hyq,
}

/// Terrain kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TerrainKind {
    /// A horizontal plane.
    #[default]
    Flat,
    /// A tilted plane.
    Incline,
    /// A floor with the boxes of `terrain.boxes`.
    Boxes,
    /// A seeded random field of boxes (`rcf_sim::terrain::RoughConfig`).
    Rough,
}

impl TerrainKind {
    /// The kind's name in a file.
    pub(super) fn name(self) -> &'static str {
        match self {
            TerrainKind::Flat => "flat",
            TerrainKind::Incline => "incline",
            TerrainKind::Boxes => "boxes",
            TerrainKind::Rough => "rough",
        }
    }
}

/// `[terrain]`. Keys other than `kind` and `height` belong to one kind only. The robot starts at
/// the origin, lifted so that its highest foot rests on the ground.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TerrainSpec {
    /// `flat` (default), `incline`, `boxes` or `rough`.
    pub kind: TerrainKind,
    /// Height of the plane (flat), of the incline at the origin, or of the floor under the boxes
    /// (boxes, rough) \[m\] (default 0).
    pub height: Option<f64>,
    /// Incline: roll of the plane, |roll| < π/2 \[rad\] (default 0; positive rises along +y).
    pub roll: Option<f64>,
    /// Incline: pitch of the plane, |pitch| < π/2 \[rad\] (default 0; positive descends along +x).
    pub pitch: Option<f64>,
    /// Boxes: the boxes standing on the floor.
    pub boxes: Option<Vec<BoxSpec>>,
    /// Rough: seed of the obstacle field (default: the scenario's `seed`).
    pub seed: Option<u64>,
    /// Rough: start of the obstacle region along x \[m\] (default 0.5).
    pub x_min: Option<f64>,
    /// Rough: end of the obstacle region along x \[m\] (default 6.0).
    pub x_max: Option<f64>,
    /// Rough: start of the obstacle region along y \[m\] (default −1.5).
    pub y_min: Option<f64>,
    /// Rough: end of the obstacle region along y \[m\] (default 1.5).
    pub y_max: Option<f64>,
    /// Rough: smallest footprint side \[m\] (default 0.05).
    pub width_min: Option<f64>,
    /// Rough: largest footprint side \[m\] (default 0.40).
    pub width_max: Option<f64>,
    /// Rough: smallest obstacle height \[m\] (default 0.02).
    pub height_min: Option<f64>,
    /// Rough: largest obstacle height \[m\] (default 0.10).
    pub height_max: Option<f64>,
    /// Rough: expected footprint area over region area (default 0.3).
    pub coverage: Option<f64>,
}

/// One box of a `boxes` terrain: footprint `x × y` \[m\], standing on the floor, `height` tall \[m\].
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// `[x_min, x_max]` \[m\].
    #[serde(deserialize_with = "exact_pair")]
    pub x: [f64; 2],
    /// `[y_min, y_max]` \[m\].
    #[serde(deserialize_with = "exact_pair")]
    pub y: [f64; 2],
    /// Height above the floor \[m\].
    pub height: f64,
}

/// Gait names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GaitName {
    /// Diagonal pairs.
    #[default]
    Trot,
    /// Lateral-sequence walk.
    Walk,
    /// Lateral pairs.
    Pace,
    /// Front and hind pairs.
    Bound,
}

impl GaitName {
    /// The controller's gait.
    pub fn gait(self) -> Gait {
        match self {
            GaitName::Trot => Gait::Trot,
            GaitName::Walk => Gait::Walk,
            GaitName::Pace => Gait::Pace,
            GaitName::Bound => Gait::Bound,
        }
    }
}

/// `gait.cadence`: how the step frequency, duty factor and step height are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CadenceName {
    /// `step_frequency_hz`, `duty_factor` and `step_height` as given (default).
    #[default]
    Fixed,
    /// From the ramped velocity command and the gait, every tick (`rcf_control::cadence`); the three keys are
    /// then only the standing gait's.
    Speed,
}

impl CadenceName {
    /// The controller's cadence mode.
    pub fn mode(self) -> CadenceMode {
        match self {
            CadenceName::Fixed => CadenceMode::Fixed,
            CadenceName::Speed => CadenceMode::FromSpeed,
        }
    }
}

/// `[gait]`: the gait parameters (shared by every command) and the command schedule. Defaults
/// from [`Command::default`] (trot, D_f 0.55; HyQ's 1.604 Hz and H_s 0.08 m, or for a robot named
/// by `[robot] name` these scaled by its size: [`crate::robot::Robot::command`]).
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitSpec {
    /// `trot`, `walk`, `pace` or `bound`.
    pub kind: GaitName,
    /// Step frequency \[Hz\], at least 0.1 and at most the robot's limit (HyQ's 4 Hz, scaled by
    /// `1/√λ`: [`rcf_control::controller::CommandLimits`]). The step length is `|V| D_f / f`.
    /// `None`: the robot's default.
    pub step_frequency_hz: Option<f64>,
    /// Duty factor `D_f`, in (0, 1).
    pub duty_factor: f64,
    /// Step height `H_s` \[m\], positive and at most the robot's limit (HyQ's 0.2 m, scaled by
    /// `λ`). `None`: the robot's default.
    pub step_height: Option<f64>,
    /// `fixed` (default) or `speed`: the cadence follows the commanded speed.
    pub cadence: CadenceName,
    /// Commands, applied in order at their times (non-decreasing). Before the first, the robot
    /// stands. Empty (default): it stands for the whole run.
    pub schedule: Vec<CommandEntry>,
}

impl Default for GaitSpec {
    fn default() -> Self {
        let c = Command::default();
        Self {
            kind: GaitName::Trot,
            step_frequency_hz: None,
            duty_factor: c.duty_factor,
            step_height: None,
            cadence: CadenceName::Fixed,
            schedule: Vec::new(),
        }
    }
}

/// One entry of `gait.schedule`: from time `at` on, walk (or stand) with these velocities.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandEntry {
    /// When the command takes effect \[s\] (≥ 0; an entry after the end of the run is not used).
    pub at: f64,
    /// Walk (default true) or stand (false: the robot walks to a halt).
    #[serde(default = "yes")]
    pub walk: bool,
    /// Forward velocity \[m/s\] (horizontal frame x; default 0).
    #[serde(default)]
    pub vx: f64,
    /// Lateral velocity \[m/s\] (default 0).
    #[serde(default)]
    pub vy: f64,
    /// Yaw rate \[rad/s\] (default 0).
    #[serde(default)]
    pub yaw_rate: f64,
}

fn yes() -> bool {
    true
}

/// Axes of a disturbance vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AxesName {
    /// World axes (the vector keeps its direction).
    #[default]
    World,
    /// The trunk's axes (the vector turns with it).
    Body,
}

/// A diagonal leg pair, named for the swing start that triggers a push.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum Pair {
    /// Left-front and right-hind: the start of LF's swing.
    #[serde(rename = "LF_RH")]
    LfRh,
    /// Right-front and left-hind: the start of RF's swing.
    #[serde(rename = "RF_LH")]
    RfLh,
}

impl Pair {
    /// The leg (paper order 0 = LF, 1 = RF) whose swing start is the pair's.
    pub fn leg(self) -> usize {
        match self {
            Pair::LfRh => 0,
            Pair::RfLh => 1,
        }
    }
}

/// A `[[disturbance]]`: a force at a point of the trunk or a pure torque on it, lasting
/// `duration`, starting at a time (`at`) or at the first start of swing of a diagonal pair after
/// a time (`at_swing_start` and `after`). A swing start is the first tick at which the controller
/// (its own stance flag, not ground truth) takes the pair's front leg out of stance; the push acts
/// from the next step.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// Force \[N\] (exactly one of `force` and `torque`).
    #[serde(default, deserialize_with = "exact_array")]
    pub force: Option<[f64; 3]>,
    /// Point of application of the force in the trunk frame \[m\] (default the trunk origin).
    #[serde(default, deserialize_with = "exact_array")]
    pub point: Option<[f64; 3]>,
    /// Pure torque \[N·m\].
    #[serde(default, deserialize_with = "exact_array")]
    pub torque: Option<[f64; 3]>,
    /// Axes of `force` / `torque`: `world` (default) or `body`.
    #[serde(default)]
    pub axes: AxesName,
    /// Start time \[s\] (exactly one of `at` and `at_swing_start`), before the end of the run.
    #[serde(default)]
    pub at: Option<f64>,
    /// Start at the first swing start of this pair (`"LF_RH"` or `"RF_LH"`) after `after`.
    #[serde(default)]
    pub at_swing_start: Option<Pair>,
    /// With `at_swing_start`: the earliest time \[s\] (default 0), before the end of the run.
    #[serde(default)]
    pub after: Option<f64>,
    /// Duration \[s\], > 0.
    pub duration: f64,
}

/// `[controller]`: the controller's switches and the gains a user may change; an absent key
/// keeps [`ControllerParams::default`](rcf_control::controller::ControllerParams::default), the
/// one default parameter set. Everything else in `ControllerParams` (geometry, filter and
/// estimator constants, thresholds) is fixed.
///
/// ```toml
/// [controller]
/// push_recovery = true
/// capture_model = "lip"
/// inverse_dynamics_legs = "loaded"
/// kp_stance = 400.0        # joint PD gains
/// trunk_kp_roll = 600.0    # trunk controller gains
/// trunk_kd_roll = 60.0
/// ```
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerSwitches {
    /// Capture-point push recovery (`push_recovery.enabled`; default off).
    pub push_recovery: Option<bool>,
    /// The capture point's model: `lip` (the paper's, default) or `stiff_stance`.
    pub capture_model: Option<CaptureModelName>,
    /// Scale of the capture-point offsets, ≥ 0 (`push_recovery.gain`; default 1: the capture
    /// point of Eqs. 28–29).
    pub push_recovery_gain: Option<f64>,
    /// The yaw term's lever `I_bz / (m_b r)` of Eqs. 28–29 \[m\], ≥ 0 (`push_recovery.yaw_lever`;
    /// default: computed from the model, 0.395 m for HyQ; 0 drops the yaw term).
    pub push_recovery_yaw_lever: Option<f64>,
    /// The capture point under a sustained push, beyond the paper (true, the default: the
    /// offsets add the foothold that balances the estimated external acceleration; false: the
    /// paper's velocity-only capture point of Eqs. 28–29; `push_recovery.disturbance_tau`).
    pub push_recovery_disturbance: Option<bool>,
    /// The stance legs balance the estimated sustained yaw torque, beyond the paper (true, the
    /// default; false: the yaw capture point balances it with its foothold instead;
    /// `push_recovery.stance_yaw_balance`).
    pub push_recovery_yaw_balance: Option<bool>,
    /// A fixed clamp of the sagittal capture point (beyond the paper), ± this \[m\], > 0
    /// (`push_recovery.sagittal_max_offset`; default: no fixed clamp, the legs' workspace bounds
    /// it; the lab's x clamp is 0.2 m).
    pub push_recovery_sagittal_offset: Option<f64>,
    /// The capture steps kept inside the legs' workspace, every joint this far inside its limits
    /// \[rad\], in \[0, 0.5\] (`push_recovery.workspace_margin`; default 0.05).
    pub push_recovery_workspace_margin: Option<f64>,
    /// Kinematic adjustment (default on).
    pub kinematic_adjustment: Option<bool>,
    /// Scale of the angles the kinematic adjustment compensates, ≥ 0 (default 1: full, the
    /// paper's).
    pub kinematic_adjustment_gain: Option<f64>,
    /// The null-space trunk controller (`trunk.enabled`; default on).
    pub trunk_controller: Option<bool>,
    /// Adaptive step depth (true, the default) or the fixed `z_td = 0` (false).
    pub adaptive_step_depth: Option<bool>,
    /// The ground plane estimated from the stance feet, beyond the paper (`ground_plane.enabled`;
    /// default off): the ellipse origins, the stance feet and the trunk's attitude and height
    /// follow the slope (`rcf_control::ground_plane`).
    pub ground_plane: Option<bool>,
    /// Side strikes of swing feet are no touchdowns and trigger the stumble reflex, beyond the
    /// paper (`stumble.enabled`; default on; `rcf_control::stumble`).
    pub stumble_reflex: Option<bool>,
    /// After a strike the cadence moves to a higher, more supported, quicker one for a while,
    /// beyond the paper (`careful_gait.enabled`; default on; `rcf_control::cadence::CarefulGaitParams`).
    pub careful_gait: Option<bool>,
    /// Each swing starts where its foot is along its travel and rises before it moves forward,
    /// beyond the paper (`filter.swing_from_foot`; default on;
    /// `rcf_control::output_filter::SwingStart`).
    pub swing_from_foot: Option<bool>,
    /// Lateral distance of the ellipse origins from the trunk's centre line \[m\], in (0, 0.5]
    /// (default 0.33; smaller for the narrow-stance experiment).
    pub stance_width: Option<f64>,
    /// The inverse-dynamics feed-forward (default on; off: joint PD and trunk controller only).
    pub inverse_dynamics: Option<bool>,
    /// Which stance legs the inverse dynamics distributes the load over: `planned_stance` (every
    /// leg the gait has in stance, the paper's set and the default) or `loaded` (only those whose
    /// foot force, estimated from the joint torques, is above the touchdown threshold). A
    /// measured trade-off: the two sets hold different pushes (docs/paper-map.md, Sec. III-C).
    pub inverse_dynamics_legs: Option<InverseDynamicsLegs>,
    /// The trunk acceleration the inverse dynamics asks for while stepping
    /// (`ControllerParams::stance_model`): `pendulum` (the default: the lateral and yaw
    /// acceleration of the paper's stance model, Eqs. 18–23) or `rigid` (zero: the stance legs'
    /// forces cancel the pendulum's). docs/paper-map.md, Sec. IV-B.
    pub stance_model: Option<StanceModelName>,
    /// Joint PD stiffness in stance \[N·m/rad\], ≥ 0 (default 750). It also sets the legs'
    /// lateral stiffness in the `stiff_stance` capture model.
    pub kp_stance: Option<f64>,
    /// Joint PD damping in stance \[N·m·s/rad\], ≥ 0 (default 10).
    pub kd_stance: Option<f64>,
    /// Joint PD stiffness in swing \[N·m/rad\], ≥ 0 (default 250).
    pub kp_swing: Option<f64>,
    /// Joint PD damping in swing \[N·m·s/rad\], ≥ 0 (default 8).
    pub kd_swing: Option<f64>,
    /// Trunk controller (Sec. IV-A, `Υ_des`): roll stiffness \[N·m/rad\], ≥ 0 (`trunk.kp_roll`;
    /// default 2000).
    pub trunk_kp_roll: Option<f64>,
    /// Trunk controller: roll damping \[N·m·s/rad\], ≥ 0 (default 200).
    pub trunk_kd_roll: Option<f64>,
    /// Trunk controller: pitch stiffness \[N·m/rad\], ≥ 0 (default 2000).
    pub trunk_kp_pitch: Option<f64>,
    /// Trunk controller: pitch damping \[N·m·s/rad\], ≥ 0 (default 200).
    pub trunk_kd_pitch: Option<f64>,
    /// Trunk controller: stiffness of the trunk-height term \[N/m\], ≥ 0 (default 5000; 0 with
    /// `trunk_kd_height = 0`: the paper's roll/pitch-only controller).
    pub trunk_kp_height: Option<f64>,
    /// Trunk controller: damping of the trunk-height term \[N·s/m\], ≥ 0 (default 400).
    pub trunk_kd_height: Option<f64>,
}

/// `controller.inverse_dynamics_legs`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InverseDynamicsLegs {
    /// Every planned-stance leg (the paper's; `ControllerParams::id_loaded_legs_only = false`).
    PlannedStance,
    /// Only the planned-stance legs whose foot is loaded (`id_loaded_legs_only = true`).
    Loaded,
}

/// `controller.stance_model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StanceModelName {
    /// `StanceModel::Pendulum`, the paper's Fig. 5 model (default).
    Pendulum,
    /// `StanceModel::Rigid`: zero trunk acceleration.
    Rigid,
}

/// `controller.capture_model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CaptureModelName {
    /// [`rcf_control::push_recovery::CaptureModel::Lip`].
    Lip,
    /// [`rcf_control::push_recovery::CaptureModel::StiffStance`].
    StiffStance,
}

/// Sensor noise levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NoiseLevel {
    /// Ideal sensors.
    #[default]
    None,
    /// [`SensorConfig::typical`](rcf_sim::SensorConfig::typical).
    Typical,
}

/// `[sensors]`: noise, bias and delays of the simulated sensors, and faults injected between the
/// sensors and the controller (which the controller's plausibility checks should catch).
///
/// ```toml
/// [sensors]
/// noise = "typical"
/// noise_scale = 2.0        # twice the typical standard deviations
/// encoder_bias = 0.01      # [rad] on every joint position
/// encoder_delay = 2        # [simulation steps]
/// imu_delay = 1
/// fault = [
///   { kind = "dropout", at = 4.0, duration = 0.1 },           # encoders read zero
///   { kind = "stuck", at = 6.0, duration = 0.1 },             # encoders repeat one reading
///   { kind = "offset", at = 8.0, duration = 0.1, value = 0.5 },  # [rad]
///   { kind = "noise", at = 9.0, duration = 0.1, value = 1e3 },   # uniform, amplitude [rad]
///   { kind = "imu_rate", at = 9.5, duration = 0.1, value = 1e3 }, # [rad/s] on every axis
/// ]
/// ```
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSpec {
    /// `none` (default) or `typical`.
    pub noise: NoiseLevel,
    /// Seed of the noise (default: the scenario's `seed`).
    pub seed: Option<u64>,
    /// Scale of every standard deviation of `noise`, in [0, 1000] (default 1).
    pub noise_scale: Option<f64>,
    /// Constant offset of every joint position reading \[rad\], |bias| ≤ 1 (default 0).
    pub encoder_bias: Option<f64>,
    /// Delay of the encoder readings \[simulation steps\], ≤ 100 (default 0).
    pub encoder_delay: Option<usize>,
    /// Delay of the IMU readings \[simulation steps\], ≤ 100 (default 0).
    pub imu_delay: Option<usize>,
    /// Faults injected into the controller's measurements.
    pub fault: Vec<SensorFaultSpec>,
}

/// One entry of `sensors.fault`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorFaultSpec {
    /// `dropout`, `stuck`, `offset`, `noise` or `imu_rate` ([`crate::sensor_faults::FaultKind`]).
    pub kind: SensorFaultKind,
    /// Start \[s\], ≥ 0 and before the end of the run.
    pub at: f64,
    /// Length \[s\], > 0.
    pub duration: f64,
    /// `offset` \[rad\], `noise` amplitude \[rad\] or `imu_rate` \[rad/s\]: finite (required by
    /// those kinds, refused by the others).
    #[serde(default)]
    pub value: Option<f64>,
}

/// `sensors.fault[].kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorFaultKind {
    /// Every encoder reads zero.
    Dropout,
    /// Every encoder repeats one reading.
    Stuck,
    /// Every joint position off by `value`.
    Offset,
    /// Uniform noise of amplitude `value` on every joint position.
    Noise,
    /// The IMU rate reads `value` on every axis.
    ImuRate,
}

/// `[log]`.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LogSpec {
    /// Time between log rows \[s\], rounded to whole simulation steps (default 0.01).
    pub interval: f64,
}

impl Default for LogSpec {
    fn default() -> Self {
        Self { interval: 0.01 }
    }
}

/// `[expect]`: what a run must show; `rcf run` exits with an error when it does not.
///
/// ```toml
/// [expect]
/// upright = true   # the robot must not fall
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExpectSpec {
    /// `true`: the robot must not fall; `false`: it must fall (default: either).
    pub upright: Option<bool>,
}

impl ExpectSpec {
    /// Why `summary` does not meet the expectations, if it does not.
    pub fn unmet(&self, summary: &super::RunSummary) -> Option<String> {
        match (self.upright, summary.fell_at) {
            (Some(true), Some(t)) => {
                Some(format!("`expect.upright`: expected the robot upright to the end, found it fell at t = {t:.2} s"))
            }
            (Some(false), None) => {
                Some("`expect.upright`: expected the robot to fall, found it upright to the end".into())
            }
            _ => None,
        }
    }
}

/// A list of exactly `N` numbers (serde's arrays would drop the extra items of a longer list).
fn exact<'de, D: serde::Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    let v: Vec<f64> = Deserialize::deserialize(d)?;
    let n = v.len();
    v.try_into().map_err(|_| serde::de::Error::invalid_length(n, &format!("a list of {N} numbers").as_str()))
}

/// An optional list of exactly 3 numbers.
fn exact_array<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<[f64; 3]>, D::Error> {
    exact::<D, 3>(d).map(Some)
}

/// A list of exactly 2 numbers.
fn exact_pair<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    exact::<D, 2>(d)
}
