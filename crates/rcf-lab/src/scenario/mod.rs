//! Scenario files: one TOML file describes a whole closed-loop run (robot, terrain, gait and its
//! command schedule, pushes, controller switches and gains, sensor noise, duration, seeds), and
//! [`Scenario::build`] turns it into a [`ScenarioRun`] that steps the closed loop, applies the
//! schedule, fires the pushes and records a [`RunLog`](crate::run_log::RunLog); [`trace()`] prints
//! what happens tick by tick (`rcf trace`).
//!
//! Everything not named in a file keeps the one default parameter set
//! ([`ControllerParams::default`](rcf_control::controller::ControllerParams::default),
//! [`SimConfig::default`](rcf_sim::SimConfig::default),
//! [`Command::default`](rcf_control::controller::Command::default)); for a robot named by
//! `[robot] name`, its scaled ones ([`crate::robot`]: the gains, the contact, the gait's step
//! frequency and height, and the command checks).
//!
//! ```toml
//! name = "lateral_push_400"
//! description = "trot in place, 400 N sideways push at the start of the LF/RH swing"
//! duration = 10.0          # simulated time from t = 0 [s]
//! seed = 0                 # default seed of the sensor noise and of a rough terrain
//!
//! [robot]
//! model = "hyq"            # the embedded HyQ; or urdf = "path/to/robot.urdf" (relative to this file,
//!                          # HyQ's names and gains); or name = "a1" (a shipped robot: hyq, anymal_c,
//!                          # a1, solo12) or name = "my_robot.toml" (a robot file, robots/README.md)
//!
//! [terrain]
//! kind = "flat"            # flat | incline | boxes | rough
//!
//! [gait]
//! kind = "trot"            # trot | walk | pace | bound
//! step_frequency_hz = 1.65  # default: HyQ's 1.604, or the named robot's (scaled by 1/√λ)
//! duty_factor = 0.55
//! step_height = 0.08       # [m]; default: HyQ's 0.08, or the named robot's (scaled by λ)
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
//! inverse_dynamics_legs = "planned_stance"   # or "loaded"
//! stance_model = "pendulum"                  # or "rigid"
//! ```
//!
//! All sections, their keys, units and defaults are documented on the types of [`schema`]
//! ([`Scenario`], [`RobotSpec`], [`TerrainSpec`], [`GaitSpec`], [`CommandEntry`],
//! [`DisturbanceSpec`], [`ControllerSwitches`], [`SensorSpec`] with [`SensorFaultSpec`],
//! [`LogSpec`], [`ExpectSpec`]: `[expect] upright = true` makes `rcf run` exit with an error when
//! the robot falls).
//!
//! Errors ([`ScenarioError`]) name the key as a dotted path (`gait.duty_factor`,
//! `disturbance[1].after`, `gait.schedule[0].vx`), the line in the file, what was expected and
//! what was found. Unknown keys, wrong types and bad names come from serde (with the span the
//! `toml` crate reports); range checks run after deserialising and find the key's line in a map
//! of the document's spans built from a second, generic parse.
//!
//! The parts, in the order a file goes through them: [`schema`] (the serde types), `parse`
//! (text → [`Scenario`]) with `spans` (the span map), `validate` (ranges and combinations),
//! `build` ([`Scenario`] → [`ScenarioRun`] in named steps), `run` (stepping, pushes at swing
//! starts, the [`RunSummary`]) and [`trace`](mod@trace) (the per-tick trace).

mod build;
mod error;
mod parse;
mod run;
pub mod schema;
pub(crate) mod spans;
pub mod trace;
mod validate;

pub use error::ScenarioError;
pub(crate) use parse::read_bounded;
pub use parse::MAX_SCENARIO_BYTES;
pub use run::{RunSummary, ScenarioRun};
pub use schema::{
    AxesName, BoxSpec, CaptureModelName, CommandEntry, ControllerSwitches, DisturbanceSpec, ExpectSpec, GaitName,
    GaitSpec, InverseDynamicsLegs, LogSpec, NoiseLevel, Pair, RobotModel, RobotSpec, Scenario, SensorFaultKind,
    SensorFaultSpec, SensorSpec, StanceModelName, TerrainKind, TerrainSpec,
};
pub use trace::{trace, TraceError, TraceOptions};
pub use validate::{MAX_BOX_HEIGHT_M, MAX_SCHEDULE_ENTRIES, MAX_TERRAIN_HEIGHT_M};
