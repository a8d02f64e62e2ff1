//! Scenario files: one TOML file describes a whole closed-loop run (robot, terrain, gait and its
//! command schedule, pushes, controller switches, sensor noise, duration, seeds), and
//! [`Scenario::build`] turns it into a [`ScenarioRun`] that steps the closed loop, applies the
//! schedule, fires the pushes and records a [`RunLog`].
//!
//! Everything not named in a file keeps the one default parameter set
//! ([`ControllerParams::default`], [`SimConfig::default`], [`Command::default`]).
//!
//! ```toml
//! name = "lateral_push_400"
//! description = "trot in place, 400 N sideways push at the start of the LF/RH swing"
//! duration = 10.0          # simulated time from t = 0 [s]
//! seed = 0                 # default seed of the sensor noise and of a rough terrain
//!
//! [robot]
//! model = "hyq"            # the embedded HyQ; or urdf = "path/to/robot.urdf" (relative to this file)
//!
//! [terrain]
//! kind = "flat"            # flat | incline | boxes | rough
//!
//! [gait]
//! kind = "trot"            # trot | walk | pace | bound
//! step_frequency_hz = 1.65
//! duty_factor = 0.55
//! step_height = 0.08       # [m]
//! schedule = [{ at = 2.0, walk = true, vx = 0.0 }]
//!
//! [[disturbance]]
//! force = [0.0, 400.0, 0.0]    # [N]; or torque = [0, 0, 100] [N·m]
//! point = [0.0, -0.17, 0.0]    # trunk frame [m]
//! axes = "world"               # world | body
//! at_swing_start = "LF_RH"     # or at = 5.0
//! after = 5.0
//! duration = 1.0
//!
//! [controller]
//! push_recovery = true
//! ```
//!
//! All sections, their keys, units and defaults are documented on the types below
//! ([`Scenario`], [`RobotSpec`], [`TerrainSpec`], [`GaitSpec`], [`CommandEntry`],
//! [`DisturbanceSpec`], [`ControllerSwitches`], [`SensorSpec`], [`LogSpec`]).
//!
//! Errors ([`ScenarioError`]) name the key as a dotted path (`gait.duty_factor`,
//! `disturbance[1].after`, `gait.schedule[0].vx`), the line in the file, what was expected and
//! what was found. Unknown keys, wrong types and bad names come from serde (with the span the
//! `toml` crate reports); range checks run after deserialising and find the key's line in a map
//! of the document's spans built from a second, generic parse.

use crate::closed_loop::ClosedLoop;
use crate::run_log::RunLog;
use rcf_control::controller::{Command, ControlError, ControllerParams};
use rcf_control::cpg::{CpgError, Gait};
use rcf_control::output_filter::StepDepthMode;
use rcf_sim::terrain::{Aabb, RoughConfig, TerrainError};
use rcf_sim::{Disturbance, DisturbanceId, DisturbanceKind, SensorConfig, SimConfig, Start, Terrain, World};
use serde::de::{Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use thiserror::Error;
use toml::Spanned;

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

/// Why a scenario could not be read, checked, built or run.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario file {}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error (in the message, so not also a `source()`).
        error: std::io::Error,
    },
    /// The text is not valid TOML.
    #[error("{file}:{line}:{column}: TOML syntax error: {message}")]
    Syntax {
        /// File name (or the name given to [`Scenario::parse`]).
        file: String,
        /// Line, from 1.
        line: usize,
        /// Column (characters), from 1.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// A key with a wrong name, type or value (also a valid file that cannot be built, e.g. a
    /// URDF robot the controller cannot drive).
    #[error("{}: `{}`: expected {expected}, found {found}", location(file, *line), display_key(key))]
    Invalid {
        /// File name.
        file: String,
        /// Dotted path of the key (`gait.duty_factor`, `disturbance[0].at`; empty: top level).
        key: String,
        /// Line of the key in the file, from 1 (`None` when the value did not come from the file,
        /// e.g. a field changed in code after parsing).
        line: Option<usize>,
        /// What a valid value is.
        expected: String,
        /// What was found.
        found: String,
    },
    /// The simulation failed during the run.
    #[error("{file}: the simulation failed at t = {time} s: {error}")]
    Step {
        /// File name.
        file: String,
        /// Simulated time of the failure \[s\].
        time: f64,
        /// The controller's or the simulator's error (in the message, so not also a `source()`).
        error: crate::closed_loop::LoopError,
    },
}

fn location(file: &str, line: Option<usize>) -> String {
    match line {
        Some(l) => format!("{file}:{l}"),
        None => file.to_string(),
    }
}

fn display_key(key: &str) -> &str {
    if key.is_empty() {
        "(top level)"
    } else {
        key
    }
}

impl ScenarioError {
    /// The line the error points at, if any.
    pub fn line(&self) -> Option<usize> {
        match self {
            ScenarioError::Syntax { line, .. } => Some(*line),
            ScenarioError::Invalid { line, .. } => *line,
            _ => None,
        }
    }

    /// The dotted key the error is about, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            ScenarioError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The file's schema
// ---------------------------------------------------------------------------------------------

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
    #[serde(skip)]
    origin: Origin,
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
            origin: Origin::default(),
        }
    }
}

/// Where a scenario came from: for error messages and relative paths.
#[derive(Debug, Clone)]
struct Origin {
    /// File name for messages.
    file: String,
    /// Stem of the file (default name).
    stem: Option<String>,
    /// Directory relative paths are resolved against.
    dir: PathBuf,
    /// Spans of the document's keys.
    map: SourceMap,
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
    fn name(self) -> &'static str {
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
    pub x: [f64; 2],
    /// `[y_min, y_max]` \[m\].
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

/// `[gait]`: the gait parameters (shared by every command) and the command schedule. Defaults
/// from [`Command::default`] (trot, 1.604 Hz, D_f 0.55, H_s 0.08 m).
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitSpec {
    /// `trot`, `walk`, `pace` or `bound`.
    pub kind: GaitName,
    /// Step frequency \[Hz\], in (0, 4]. The step length is `|V| D_f / f`.
    pub step_frequency_hz: f64,
    /// Duty factor `D_f`, in (0, 1).
    pub duty_factor: f64,
    /// Step height `H_s` \[m\], in (0, 0.2].
    pub step_height: f64,
    /// Commands, applied in order at their times (non-decreasing). Before the first, the robot
    /// stands. Empty (default): it stands for the whole run.
    pub schedule: Vec<CommandEntry>,
}

impl Default for GaitSpec {
    fn default() -> Self {
        let c = Command::default();
        Self {
            kind: GaitName::Trot,
            step_frequency_hz: c.step_frequency_hz,
            duty_factor: c.duty_factor,
            step_height: c.step_height,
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
    #[serde(default)]
    pub force: Option<[f64; 3]>,
    /// Point of application of the force in the trunk frame \[m\] (default the trunk origin).
    #[serde(default)]
    pub point: Option<[f64; 3]>,
    /// Pure torque \[N·m\].
    #[serde(default)]
    pub torque: Option<[f64; 3]>,
    /// Axes of `force` / `torque`: `world` (default) or `body`.
    #[serde(default)]
    pub axes: AxesName,
    /// Start time \[s\] (exactly one of `at` and `at_swing_start`).
    #[serde(default)]
    pub at: Option<f64>,
    /// Start at the first swing start of this pair (`"LF_RH"` or `"RF_LH"`) after `after`.
    #[serde(default)]
    pub at_swing_start: Option<Pair>,
    /// With `at_swing_start`: the earliest time \[s\] (default 0).
    #[serde(default)]
    pub after: Option<f64>,
    /// Duration \[s\], > 0.
    pub duration: f64,
}

/// `[controller]`: switches of the controller; an absent key keeps [`ControllerParams::default`].
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerSwitches {
    /// Capture-point push recovery (`push_recovery.enabled`; default off).
    pub push_recovery: Option<bool>,
    /// The capture point's model: `lip` (the paper's, default) or `stiff_stance`.
    pub capture_model: Option<CaptureModelName>,
    /// Kinematic adjustment (default on).
    pub kinematic_adjustment: Option<bool>,
    /// The null-space trunk controller (`trunk.enabled`; default on).
    pub trunk_controller: Option<bool>,
    /// Adaptive step depth (true, the default) or the fixed `z_td = 0` (false).
    pub adaptive_step_depth: Option<bool>,
    /// Lateral distance of the ellipse origins from the trunk's centre line \[m\], in (0, 0.5]
    /// (default 0.33; smaller for the narrow-stance experiment).
    pub stance_width: Option<f64>,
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
    /// [`SensorConfig::typical`].
    Typical,
}

/// `[sensors]`.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSpec {
    /// `none` (default) or `typical`.
    pub noise: NoiseLevel,
    /// Seed of the noise (default: the scenario's `seed`).
    pub seed: Option<u64>,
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

impl Default for Origin {
    fn default() -> Self {
        Self { file: "scenario".into(), stem: None, dir: PathBuf::new(), map: SourceMap::default() }
    }
}

// ---------------------------------------------------------------------------------------------
// Span map of a document
// ---------------------------------------------------------------------------------------------

/// The byte spans of every key and value of a TOML document, by dotted path.
#[derive(Debug, Clone, Default)]
struct SourceMap {
    text: String,
    entries: Vec<MapEntry>,
}

#[derive(Debug, Clone)]
struct MapEntry {
    path: String,
    depth: usize,
    key: Option<Range<usize>>,
    value: Range<usize>,
}

/// A generic TOML value with spans (only the structure is kept).
enum Node {
    Leaf,
    Table(Vec<(Spanned<String>, Spanned<Node>)>),
    Array(Vec<Spanned<Node>>),
}

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Node;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("any TOML value")
            }
            fn visit_bool<E>(self, _: bool) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_i64<E>(self, _: i64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_u64<E>(self, _: u64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_f64<E>(self, _: f64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_str<E>(self, _: &str) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Node, A::Error> {
                let mut items = Vec::new();
                while let Some(k) = m.next_key::<Spanned<String>>()? {
                    items.push((k, m.next_value::<Spanned<Node>>()?));
                }
                Ok(Node::Table(items))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut s: A) -> Result<Node, A::Error> {
                let mut items = Vec::new();
                while let Some(v) = s.next_element::<Spanned<Node>>()? {
                    items.push(v);
                }
                Ok(Node::Array(items))
            }
        }
        d.deserialize_any(V)
    }
}

impl SourceMap {
    /// Parses `text`; a TOML syntax error is returned as is.
    fn new(text: &str) -> Result<Self, toml::de::Error> {
        let root: Node = toml::from_str(text)?;
        let mut map = SourceMap { text: text.to_string(), entries: Vec::new() };
        map.walk(&root, "", 0);
        Ok(map)
    }

    fn walk(&mut self, node: &Node, path: &str, depth: usize) {
        match node {
            Node::Leaf => {}
            Node::Table(items) => {
                for (k, v) in items {
                    let p = if path.is_empty() { k.get_ref().clone() } else { format!("{path}.{}", k.get_ref()) };
                    self.entries.push(MapEntry {
                        path: p.clone(),
                        depth: depth + 1,
                        key: Some(k.span()),
                        value: v.span(),
                    });
                    self.walk(v.get_ref(), &p, depth + 1);
                }
            }
            Node::Array(items) => {
                for (i, v) in items.iter().enumerate() {
                    let p = format!("{path}[{i}]");
                    self.entries.push(MapEntry { path: p.clone(), depth: depth + 1, key: None, value: v.span() });
                    self.walk(v.get_ref(), &p, depth + 1);
                }
            }
        }
    }

    /// 1-based line and column (characters) of byte `offset`.
    fn line_col(&self, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let col = before.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
        (line, col)
    }

    /// The dotted path of the deepest key or value containing byte `offset` (empty: top level).
    fn path_at(&self, offset: usize) -> String {
        let inside = |r: &Range<usize>| r.start <= offset && (offset < r.end || r.is_empty() && offset == r.start);
        self.entries
            .iter()
            .filter(|e| e.key.as_ref().is_some_and(inside) || inside(&e.value))
            .max_by_key(|e| (e.depth, usize::MAX - e.value.len()))
            .map(|e| e.path.clone())
            .unwrap_or_default()
    }

    /// The line of `path` in the file: of its key (of its value for an array element), else of
    /// its longest prefix that is in the file (`None` if not even the section is).
    fn line_of(&self, path: &str) -> Option<usize> {
        let mut p = path;
        loop {
            if let Some(e) = self.entries.iter().find(|e| e.path == p) {
                let at = e.key.as_ref().map_or(e.value.start, |k| k.start);
                return Some(self.line_col(at).0);
            }
            let cut = p.rfind(['.', '['])?;
            p = &p[..cut];
        }
    }
}

/// Rewrites serde's "X, expected Y" messages as (expected, found) in the file's terms.
fn split_message(msg: &str) -> (String, String) {
    let msg = msg.trim();
    let humane = |e: &str| -> String {
        match e {
            "f64" => "a number".into(),
            "u64" => "a non-negative integer".into(),
            "a sequence" => "an array".into(),
            "a boolean" | "bool" => "a boolean (true or false)".into(),
            s if s.starts_with("struct ") => "a table".into(),
            s => s.into(),
        }
    };
    if let Some(field) = msg.strip_prefix("missing field ") {
        return (format!("the required key {field}"), "no such key".into());
    }
    if let Some(rest) = msg.strip_prefix("unknown field ") {
        let (name, exp) = rest.split_once(", ").unwrap_or((rest, ""));
        let exp = exp.strip_prefix("expected ").unwrap_or(exp);
        let expected = if exp.is_empty() || exp == "there are no fields" {
            "no keys here".to_string()
        } else {
            format!("a known key ({exp})")
        };
        return (expected, format!("unknown key {name}"));
    }
    if let Some(rest) = msg.strip_prefix("unknown variant ") {
        let (name, exp) = rest.split_once(", expected ").unwrap_or((rest, "a known name"));
        return (exp.to_string(), name.to_string());
    }
    match msg.rsplit_once(", expected ") {
        Some((found, exp)) => {
            let found = found.trim_start_matches("invalid type: ").trim_start_matches("invalid value: ");
            (humane(exp), found.to_string())
        }
        None => ("a valid value".to_string(), msg.to_string()),
    }
}

// ---------------------------------------------------------------------------------------------
// Parsing and validation
// ---------------------------------------------------------------------------------------------

impl Scenario {
    /// Reads and checks a scenario file (relative paths in it are taken from its directory).
    pub fn from_file(path: &Path) -> Result<Scenario, ScenarioError> {
        let text =
            std::fs::read_to_string(path).map_err(|error| ScenarioError::Io { path: path.to_path_buf(), error })?;
        let mut s = Self::parse(&text, &path.display().to_string())?;
        s.origin.stem = path.file_stem().map(|x| x.to_string_lossy().into_owned());
        s.origin.dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(s)
    }

    /// Parses and checks scenario text; `file` names it in error messages. Relative paths are
    /// taken from the working directory.
    pub fn parse(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        let map = SourceMap::new(text).map_err(|e| {
            let (line, column) = e
                .span()
                .map(|s| SourceMap { text: text.to_string(), entries: Vec::new() }.line_col(s.start))
                .unwrap_or((1, 1));
            ScenarioError::Syntax {
                file: file.to_string(),
                line,
                column,
                message: e.message().trim().replace('\n', "; "),
            }
        })?;
        let mut s: Scenario = toml::from_str(text).map_err(|e| {
            let (key, line) = match e.span() {
                Some(sp) => (map.path_at(sp.start), Some(map.line_col(sp.start).0)),
                None => (String::new(), None),
            };
            let (expected, found) = split_message(e.message());
            ScenarioError::Invalid { file: file.to_string(), key, line, expected, found }
        })?;
        s.origin = Origin { file: file.to_string(), stem: None, dir: PathBuf::new(), map };
        s.validate()?;
        Ok(s)
    }

    /// The run's name: `name`, else the file's stem, else `scenario`.
    pub fn name(&self) -> &str {
        self.name.as_deref().or(self.origin.stem.as_deref()).unwrap_or("scenario")
    }

    /// The file name used in messages.
    pub fn file(&self) -> &str {
        &self.origin.file
    }

    fn err(&self, key: &str, expected: impl Into<String>, found: impl Into<String>) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.origin.file.clone(),
            key: key.to_string(),
            line: self.origin.map.line_of(key),
            expected: expected.into(),
            found: found.into(),
        }
    }

    fn check(&self, key: &str, v: f64, ok: bool, expected: &str) -> Result<(), ScenarioError> {
        if v.is_finite() && ok {
            Ok(())
        } else {
            Err(self.err(key, expected, fmt_num(v)))
        }
    }

    /// Checks every value's range and the combinations of keys (done by [`Scenario::parse`] and
    /// [`Scenario::build`]; call it again after changing fields in code).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if let Some(n) = &self.name {
            let ok = !n.is_empty() && n.chars().all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c));
            if !ok || n.starts_with('.') {
                return Err(self.err("name", "a file-name-safe name (letters, digits, _ - .)", format!("{n:?}")));
            }
        }
        let d = self.duration;
        self.check("duration", d, d > 0.0 && d <= 3600.0, "a duration in (0, 3600] s")?;
        self.validate_robot()?;
        self.validate_terrain()?;
        self.validate_gait()?;
        for (i, dist) in self.disturbances.iter().enumerate() {
            self.validate_disturbance(i, dist)?;
        }
        if let Some(w) = self.controller.stance_width {
            self.check("controller.stance_width", w, w > 0.0 && w <= 0.5, "a width in (0, 0.5] m")?;
        }
        let iv = self.log.interval;
        let dt = SimConfig::default().dt;
        self.check("log.interval", iv, iv >= dt - 1e-12, &format!("an interval ≥ the time step ({dt} s)"))?;
        Ok(())
    }

    fn validate_robot(&self) -> Result<(), ScenarioError> {
        if self.robot.model.is_some() && self.robot.urdf.is_some() {
            return Err(self.err("robot.urdf", "either `model` or `urdf`, not both", "both"));
        }
        Ok(())
    }

    fn validate_terrain(&self) -> Result<(), ScenarioError> {
        let t = &self.terrain;
        let kind = t.kind;
        let allowed: &[&str] = match kind {
            TerrainKind::Flat => &[],
            TerrainKind::Incline => &["roll", "pitch"],
            TerrainKind::Boxes => &["boxes"],
            TerrainKind::Rough => &[
                "seed",
                "x_min",
                "x_max",
                "y_min",
                "y_max",
                "width_min",
                "width_max",
                "height_min",
                "height_max",
                "coverage",
            ],
        };
        let given = [
            ("roll", t.roll.is_some()),
            ("pitch", t.pitch.is_some()),
            ("boxes", t.boxes.is_some()),
            ("seed", t.seed.is_some()),
            ("x_min", t.x_min.is_some()),
            ("x_max", t.x_max.is_some()),
            ("y_min", t.y_min.is_some()),
            ("y_max", t.y_max.is_some()),
            ("width_min", t.width_min.is_some()),
            ("width_max", t.width_max.is_some()),
            ("height_min", t.height_min.is_some()),
            ("height_max", t.height_max.is_some()),
            ("coverage", t.coverage.is_some()),
        ];
        for (k, g) in given {
            if g && !allowed.contains(&k) {
                let mut keys = vec!["kind", "height"];
                keys.extend_from_slice(allowed);
                return Err(self.err(
                    &format!("terrain.{k}"),
                    format!("a key of a `kind = \"{}\"` terrain ({})", kind.name(), keys.join(", ")),
                    format!("`{k}`"),
                ));
            }
        }
        let fin = |k: &str, v: Option<f64>| match v {
            Some(x) => self.check(&format!("terrain.{k}"), x, true, "a finite number"),
            None => Ok(()),
        };
        fin("height", t.height)?;
        let half_pi = std::f64::consts::FRAC_PI_2;
        for (k, v) in [("roll", t.roll), ("pitch", t.pitch)] {
            if let Some(a) = v {
                self.check(&format!("terrain.{k}"), a, a.abs() < half_pi, "an angle with |angle| < π/2 rad")?;
            }
        }
        if kind == TerrainKind::Boxes && t.boxes.is_none() {
            return Err(self.err("terrain", "a `boxes` list for `kind = \"boxes\"`", "no `boxes`"));
        }
        for (i, b) in t.boxes.iter().flatten().enumerate() {
            for (k, r) in [("x", b.x), ("y", b.y)] {
                let key = format!("terrain.boxes[{i}].{k}");
                for v in r {
                    self.check(&key, v, true, "finite numbers")?;
                }
                if r[0] >= r[1] {
                    return Err(self.err(&key, "[min, max] with min < max", format!("[{}, {}]", r[0], r[1])));
                }
            }
            let key = format!("terrain.boxes[{i}].height");
            self.check(&key, b.height, b.height > 0.0, "a height > 0 m")?;
        }
        if kind == TerrainKind::Rough {
            self.rough_config().validate().map_err(|e| self.terrain_err(e))?;
        }
        Ok(())
    }

    fn rough_config(&self) -> RoughConfig {
        let t = &self.terrain;
        let d = RoughConfig::default();
        RoughConfig {
            x_min: t.x_min.unwrap_or(d.x_min),
            x_max: t.x_max.unwrap_or(d.x_max),
            y_min: t.y_min.unwrap_or(d.y_min),
            y_max: t.y_max.unwrap_or(d.y_max),
            base: t.height.unwrap_or(d.base),
            width_min: t.width_min.unwrap_or(d.width_min),
            width_max: t.width_max.unwrap_or(d.width_max),
            height_min: t.height_min.unwrap_or(d.height_min),
            height_max: t.height_max.unwrap_or(d.height_max),
            coverage: t.coverage.unwrap_or(d.coverage),
        }
    }

    fn terrain_err(&self, e: TerrainError) -> ScenarioError {
        let TerrainError::InvalidParameter { field, expected, found } = &e else {
            return self.err("terrain", "a valid terrain", e.to_string());
        };
        let field = match field.as_str() {
            "base" => "height",
            f => f,
        };
        self.err(&format!("terrain.{field}"), expected.clone(), found.clone())
    }

    fn validate_gait(&self) -> Result<(), ScenarioError> {
        let g = &self.gait;
        let f = g.step_frequency_hz;
        self.check("gait.step_frequency_hz", f, f > 0.0 && f <= 4.0, "a frequency in (0, 4] Hz")?;
        let df = g.duty_factor;
        self.check("gait.duty_factor", df, df > 0.0 && df < 1.0, "a number in (0, 1)")?;
        let h = g.step_height;
        self.check("gait.step_height", h, h > 0.0 && h <= 0.2, "a height in (0, 0.2] m")?;
        let mut last = 0.0;
        for (i, c) in g.schedule.iter().enumerate() {
            let key = format!("gait.schedule[{i}].at");
            self.check(&key, c.at, c.at >= 0.0, "a time ≥ 0 s")?;
            if c.at < last {
                return Err(self.err(&key, format!("a time ≥ the previous entry's ({last} s)"), fmt_num(c.at)));
            }
            last = c.at;
            for (k, v) in [("vx", c.vx), ("vy", c.vy), ("yaw_rate", c.yaw_rate)] {
                self.check(&format!("gait.schedule[{i}].{k}"), v, true, "a finite number")?;
            }
        }
        Ok(())
    }

    fn validate_disturbance(&self, i: usize, d: &DisturbanceSpec) -> Result<(), ScenarioError> {
        let k = |s: &str| format!("disturbance[{i}].{s}");
        match (d.force, d.torque) {
            (Some(_), Some(_)) => return Err(self.err(&k("torque"), "either `force` or `torque`, not both", "both")),
            (None, None) => {
                return Err(self.err(&format!("disturbance[{i}]"), "a `force` or a `torque`", "neither"));
            }
            _ => {}
        }
        if d.torque.is_some() && d.point.is_some() {
            return Err(self.err(&k("point"), "no `point` with a pure `torque`", "a point"));
        }
        for (name, v) in [("force", d.force), ("torque", d.torque), ("point", d.point)] {
            for x in v.into_iter().flatten() {
                self.check(&k(name), x, true, "finite numbers")?;
            }
        }
        match (d.at, d.at_swing_start) {
            (Some(_), Some(_)) => {
                return Err(self.err(&k("at_swing_start"), "either `at` or `at_swing_start`, not both", "both"));
            }
            (None, None) => {
                return Err(self.err(&format!("disturbance[{i}]"), "a start: `at` or `at_swing_start`", "neither"));
            }
            (Some(t), None) => {
                self.check(&k("at"), t, t >= 0.0, "a time ≥ 0 s")?;
                if d.after.is_some() {
                    return Err(self.err(&k("after"), "`after` only with `at_swing_start`", "`after` with `at`"));
                }
            }
            (None, Some(_)) => {
                if let Some(a) = d.after {
                    self.check(&k("after"), a, a >= 0.0, "a time ≥ 0 s")?;
                }
            }
        }
        self.check(&k("duration"), d.duration, d.duration > 0.0, "a duration > 0 s")
    }
}

fn fmt_num(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else {
        format!("{v}")
    }
}

// ---------------------------------------------------------------------------------------------
// Building and running
// ---------------------------------------------------------------------------------------------

/// A push waiting for its pair's swing start.
#[derive(Debug, Clone, Copy)]
struct PendingPush {
    id: DisturbanceId,
    leg: usize,
    after: f64,
    fired_at: Option<f64>,
}

/// What a run measured (ground truth; metrics only).
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// Scenario name.
    pub name: String,
    /// Simulated time run \[s\].
    pub duration: f64,
    /// The robot fell: trunk lower than 0.35 m above the ground under it, |roll| or |pitch| above
    /// 45°, or the trunk touched the ground.
    pub fell: bool,
    /// When it first fell \[s\].
    pub fell_at: Option<f64>,
    /// Horizontal displacement of the trunk from start to end, world x and y \[m\].
    pub displacement: [f64; 2],
    /// Largest |roll| \[rad\] over the run.
    pub max_roll: f64,
    /// Largest |pitch| \[rad\].
    pub max_pitch: f64,
    /// Change of yaw from start to end (unwrapped) \[rad\].
    pub yaw_change: f64,
    /// Per `[[disturbance]]`, when it started \[s\] (`None`: not (yet) started).
    pub push_times: Vec<Option<f64>>,
}

impl RunSummary {
    /// Horizontal distance from start to end \[m\].
    pub fn distance(&self) -> f64 {
        self.displacement[0].hypot(self.displacement[1])
    }
}

impl fmt::Display for RunSummary {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let fell = match self.fell_at {
            Some(t) => format!("fell at t = {t:.2} s"),
            None => "did not fall".to_string(),
        };
        write!(
            f,
            "{}: {:.2} s simulated; the robot {fell}. It moved {:.3} m (x {:+.3} m, y {:+.3} m) and turned {:+.1}°; \
             max |roll| {:.2}°, max |pitch| {:.2}°.",
            self.name,
            self.duration,
            self.distance(),
            self.displacement[0],
            self.displacement[1],
            self.yaw_change.to_degrees(),
            self.max_roll.to_degrees(),
            self.max_pitch.to_degrees()
        )?;
        for (i, p) in self.push_times.iter().enumerate() {
            match p {
                Some(t) => write!(f, " Push {i} started at t = {t:.3} s.")?,
                None => write!(f, " Push {i} did not start.")?,
            }
        }
        Ok(())
    }
}

/// Metrics accumulated tick by tick.
#[derive(Debug, Clone)]
struct Tracker {
    start: [f64; 2],
    fell_at: Option<f64>,
    max_roll: f64,
    max_pitch: f64,
    yaw0: f64,
    last_yaw: f64,
    yaw: f64,
    trunk_points: Vec<usize>,
}

/// A built scenario: the closed loop plus the pending commands and pushes, stepped by
/// [`ScenarioRun::step`] up to the scenario's duration.
pub struct ScenarioRun {
    /// The controller and the simulated robot.
    pub closed_loop: ClosedLoop,
    name: String,
    file: String,
    duration: f64,
    schedule: Vec<(f64, Command)>,
    next_command: usize,
    pushes: Vec<PendingPush>,
    /// Per disturbance: its start time (timed) or its index into `pushes` (swing-triggered).
    push_of: Vec<Result<f64, usize>>,
    prev_stance: [bool; 4],
    log: RunLog,
    tracker: Tracker,
}

impl Scenario {
    /// Builds the run: robot, terrain, world (robot at the origin resting on the terrain),
    /// controller with the scenario's switches, commands and pushes.
    pub fn build(&self) -> Result<ScenarioRun, ScenarioError> {
        self.validate()?;
        // Robot.
        let (model, robot_key) = match &self.robot.urdf {
            None => (rcf_dynamics::hyq::model(), "robot.model"),
            Some(p) => {
                let path = if p.is_absolute() { p.clone() } else { self.origin.dir.join(p) };
                let m = rcf_dynamics::model_from_urdf_file(&path, rcf_dynamics::RootJoint::FreeFlyer).map_err(|e| {
                    self.err("robot.urdf", "a URDF file that loads", format!("{}: {e}", path.display()))
                })?;
                (m, "robot.urdf")
            }
        };
        let quadruped = "a quadruped the controller can drive (free-flyer base; HyQ's joint names; legs lf, rf, lh, \
                         rh with HAA, HFE, KFE joints; feet lf_foot…rh_foot with collision spheres)";
        let mut q = rcf_dynamics::hyq::pose(&model, "standing")
            .map_err(|e| self.err(robot_key, quadruped, format!("no standing pose: {e}")))?;

        // Terrain.
        let t = &self.terrain;
        let height = t.height.unwrap_or(0.0);
        let terrain = match t.kind {
            TerrainKind::Flat => Ok(Terrain::Flat { height }),
            TerrainKind::Incline => Terrain::incline(t.roll.unwrap_or(0.0), t.pitch.unwrap_or(0.0), height),
            TerrainKind::Boxes => {
                let boxes =
                    t.boxes.iter().flatten().map(|b| Aabb::on_floor(b.x[0], b.x[1], b.y[0], b.y[1], height, b.height));
                Terrain::boxes(height, boxes.collect())
            }
            TerrainKind::Rough => Terrain::rough(t.seed.unwrap_or(self.seed), &self.rough_config()),
        }
        .map_err(|e| self.terrain_err(e))?;

        // Simulator and controller parameters: the defaults, changed only where the file says.
        let sensors = match self.sensors.noise {
            NoiseLevel::None => SensorConfig::default(),
            NoiseLevel::Typical => SensorConfig::typical(),
        };
        let sim = SimConfig { sensors, seed: self.sensors.seed.unwrap_or(self.seed), ..SimConfig::default() };
        let mut params = ControllerParams::default();
        let c = &self.controller;
        if let Some(m) = c.capture_model {
            params.push_recovery.model = match m {
                CaptureModelName::Lip => rcf_control::push_recovery::CaptureModel::Lip,
                CaptureModelName::StiffStance => rcf_control::push_recovery::CaptureModel::StiffStance,
            };
        }
        if let Some(on) = c.push_recovery {
            params.push_recovery.enabled = on;
        }
        if let Some(on) = c.kinematic_adjustment {
            params.kinematic_adjustment = on;
        }
        if let Some(on) = c.trunk_controller {
            params.trunk.enabled = on;
        }
        if let Some(on) = c.adaptive_step_depth {
            params.filter.mode = if on { StepDepthMode::Adaptive } else { StepDepthMode::Fixed };
        }
        if let Some(w) = c.stance_width {
            params.stance_width = w;
        }

        // World: the robot at the origin in the pose of `closed_loop::hyq_on` (feet 2.5 mm into
        // the plane z = 0), then lifted until its deepest foot is as deep in this terrain as it
        // would be in that plane (no lift on flat ground at height 0: the same start).
        let mut world = World::new(model, terrain, sim).map_err(|e| self.err(robot_key, quadruped, e.to_string()))?;
        let feet: Vec<usize> = rcf_dynamics::hyq::FOOT_FRAMES.iter().filter_map(|f| world.contact_index(f)).collect();
        if feet.len() != 4 {
            return Err(self.err(robot_key, quadruped, "no collision spheres on the feet".to_string()));
        }
        let radius = world.contact_points()[feet[0]].radius;
        q[2] += radius - 0.0025;
        let v = vec![0.0; world.model().nv];
        world.set_state(&q, &v).map_err(|e| self.err(robot_key, quadruped, e.to_string()))?;
        // Deepest foot: (penetration, vertical component of the terrain normal there, penetration
        // into the plane z = 0 of the foot's sphere centre, found from the terrain's closest point).
        let deepest = |w: &World| {
            let c = &w.truth().contacts;
            let pen = feet.iter().map(|&i| c[i].penetration).fold(f64::MIN, f64::max);
            let k = feet.iter().copied().find(|&i| c[i].penetration == pen).unwrap_or(feet[0]);
            let flat = feet
                .iter()
                .map(|&i| radius - (c[i].point.z + c[i].normal.z * (radius - c[i].penetration)))
                .fold(f64::MIN, f64::max);
            (pen, c[k].normal.z, flat)
        };
        let target = deepest(&world).2;
        for _ in 0..4 {
            let (pen, nz, _) = deepest(&world);
            if (pen - target).abs() < 1e-9 {
                break;
            }
            q[2] += (pen - target) / nz.max(0.1);
            world.set_state(&q, &v).map_err(|e| self.err(robot_key, quadruped, e.to_string()))?;
        }

        // Pushes.
        let mut pushes = Vec::new();
        let mut push_of = Vec::new();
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
                .add_disturbance(Disturbance { body: "trunk".into(), kind, axes, start, duration: d.duration })
                .map_err(|e| self.err(&format!("disturbance[{i}]"), "a valid disturbance", e.to_string()))?;
            match (d.at, d.at_swing_start) {
                (Some(t), _) => push_of.push(Ok(t)),
                (None, pair) => {
                    let leg = pair.unwrap_or(Pair::LfRh).leg();
                    pushes.push(PendingPush { id, leg, after: d.after.unwrap_or(0.0), fired_at: None });
                    push_of.push(Err(pushes.len() - 1));
                }
            }
        }

        let mut cl = ClosedLoop::new(world, params).map_err(|e| match e {
            ControlError::Param { field: "stance_width", value, expected } => {
                self.err("controller.stance_width", expected, fmt_num(value))
            }
            e => self.err(robot_key, quadruped, e.to_string()),
        })?;

        // Commands: the robot stands with the scenario's gait parameters until the first entry;
        // every entry is checked by the controller now (on a copy) so that a run never fails on one.
        let g = &self.gait;
        let base = Command {
            walk: false,
            gait: g.kind.gait(),
            step_height: g.step_height,
            duty_factor: g.duty_factor,
            step_frequency_hz: g.step_frequency_hz,
            ..Command::default()
        };
        cl.controller.set_command(base).map_err(|e| self.control_err(e, None))?;
        let mut schedule = Vec::with_capacity(g.schedule.len());
        for (i, entry) in g.schedule.iter().enumerate() {
            let c = Command {
                walk: entry.walk,
                forward_velocity: entry.vx,
                lateral_velocity: entry.vy,
                yaw_rate: entry.yaw_rate,
                ..base
            };
            cl.controller.clone().set_command(c).map_err(|e| self.control_err(e, Some(i)))?;
            schedule.push((entry.at, c));
        }

        let dt = cl.world.dt();
        let decimation = ((self.log.interval / dt).round() as u64).max(1);
        let rows = (self.duration / dt / decimation as f64).ceil() as usize + 2;
        let mut log = RunLog::new(&cl, decimation, rows);
        log.record(&cl);
        let truth = cl.world.truth();
        let yaw0 = truth.base_orientation.euler_angles().2;
        let trunk_points = cl
            .world
            .contact_points()
            .iter()
            .enumerate()
            .filter(|(_, p)| p.shape == rcf_sim::ContactShape::BoxSample && p.link == "trunk")
            .map(|(i, _)| i)
            .collect();
        let tracker = Tracker {
            start: [truth.base_position.x, truth.base_position.y],
            fell_at: None,
            max_roll: 0.0,
            max_pitch: 0.0,
            yaw0,
            last_yaw: yaw0,
            yaw: yaw0,
            trunk_points,
        };
        let prev_stance = cl.controller.state.stance;
        Ok(ScenarioRun {
            closed_loop: cl,
            name: self.name().to_string(),
            file: self.origin.file.clone(),
            duration: self.duration,
            schedule,
            next_command: 0,
            pushes,
            push_of,
            prev_stance,
            log,
            tracker,
        })
    }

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

impl ScenarioRun {
    /// The scenario's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.closed_loop.world.time()
    }

    /// The scenario's duration \[s\].
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The run has reached its duration.
    pub fn finished(&self) -> bool {
        self.time() >= self.duration - 1e-9
    }

    /// The log so far.
    pub fn log(&self) -> &RunLog {
        &self.log
    }

    /// One tick: applies the commands that are due, steps the closed loop, triggers the pushes
    /// whose pair just started its swing (from the controller's own stance flags), updates the
    /// metrics and records a log row when due.
    pub fn step(&mut self) -> Result<(), ScenarioError> {
        let cl = &mut self.closed_loop;
        let now = cl.world.time();
        while let Some(&(at, c)) = self.schedule.get(self.next_command) {
            if at > now + 1e-9 {
                break;
            }
            // Checked in `build`; the controller keeps the previous command if it refused anyway.
            let _ = cl.controller.set_command(c);
            self.next_command += 1;
        }
        cl.step().map_err(|error| ScenarioError::Step { file: self.file.clone(), time: now, error })?;
        let t_now = cl.world.time();
        let stance = cl.controller.state.stance;
        for p in &mut self.pushes {
            if p.fired_at.is_none() && self.prev_stance[p.leg] && !stance[p.leg] && t_now >= p.after - 1e-9 {
                cl.world.trigger_disturbance(p.id).map_err(|error| ScenarioError::Step {
                    file: self.file.clone(),
                    time: t_now,
                    error: error.into(),
                })?;
                p.fired_at = Some(t_now);
            }
        }
        self.prev_stance = stance;

        // Metrics (ground truth).
        let truth = cl.world.truth();
        let tr = &mut self.tracker;
        let (roll, pitch, yaw) = truth.base_orientation.euler_angles();
        let mut dyaw = yaw - tr.last_yaw;
        if dyaw > std::f64::consts::PI {
            dyaw -= std::f64::consts::TAU;
        } else if dyaw < -std::f64::consts::PI {
            dyaw += std::f64::consts::TAU;
        }
        tr.yaw += dyaw;
        tr.last_yaw = yaw;
        tr.max_roll = tr.max_roll.max(roll.abs());
        tr.max_pitch = tr.max_pitch.max(pitch.abs());
        let p = truth.base_position;
        let clearance = p.z - cl.world.terrain().height_at(p.x, p.y);
        let trunk_touch = tr.trunk_points.iter().any(|&i| truth.contacts[i].touching);
        if tr.fell_at.is_none() && (clearance < 0.35 || roll.abs() > 0.785 || pitch.abs() > 0.785 || trunk_touch) {
            tr.fell_at = Some(t_now);
        }
        self.log.record_if_due(cl);
        Ok(())
    }

    /// Steps to the end of the scenario and returns the summary.
    pub fn run(&mut self) -> Result<RunSummary, ScenarioError> {
        while !self.finished() {
            self.step()?;
        }
        Ok(self.summary())
    }

    /// What the run measured so far.
    pub fn summary(&self) -> RunSummary {
        let tr = &self.tracker;
        let p = self.closed_loop.world.truth().base_position;
        let now = self.time();
        let push_times = self
            .push_of
            .iter()
            .map(|k| match *k {
                Ok(at) => (at <= now + 1e-9).then_some(at),
                Err(k) => self.pushes[k].fired_at,
            })
            .collect();
        RunSummary {
            name: self.name.clone(),
            duration: self.time(),
            fell: tr.fell_at.is_some(),
            fell_at: tr.fell_at,
            displacement: [p.x - tr.start[0], p.y - tr.start[1]],
            max_roll: tr.max_roll,
            max_pitch: tr.max_pitch,
            yaw_change: tr.yaw - tr.yaw0,
            push_times,
        }
    }
}
