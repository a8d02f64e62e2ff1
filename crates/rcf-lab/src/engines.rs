//! The physics engine a run uses: rcf-sim (embedded, the default) or MuJoCo (the `mujoco`
//! feature; `eval "$(scripts/setup-mujoco.sh)"` before building), and turning a placed rcf-sim
//! world (its robot, state, flat floor or box field, friction and sensors) into a MuJoCo one.

use crate::closed_loop::ClosedLoop;
use rcf_mujoco::ContactPreset;
use rcf_sim::{Engine, World};

/// Which engine steps the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EngineChoice {
    /// rcf-sim (embedded; every terrain, sensor noise, every contact point).
    RcfSim,
    /// MuJoCo 3.17.0 with a contact preset (flat ground or boxes; rcf-sim's sensor model).
    Mujoco(ContactPreset),
}

/// Why a world cannot move to MuJoCo.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// This build has no MuJoCo; the request that needed it (`--engine mujoco`, `engines-compare`).
    #[error(
        "{0}: this `rcf` was built without MuJoCo; run `eval \"$(scripts/setup-mujoco.sh)\"` and build \
         with `cargo build --release --features mujoco`"
    )]
    NotBuilt(&'static str),
    /// Something the MuJoCo model does not have.
    #[error("--engine mujoco: {0} (MuJoCo runs have a flat floor or a box field)")]
    Unsupported(&'static str),
    /// MuJoCo refused the model.
    #[cfg(feature = "mujoco")]
    #[error(transparent)]
    Mujoco(#[from] rcf_mujoco::MujocoError),
}

/// The MuJoCo world of a placed rcf-sim `world` (same robot, state, time step, ground, friction
/// and sensors: rcf-sim's sensor model with the world's noise, bias, delay and seed) with the
/// contact `preset`: an error for an incline or a height map, which the MJCF does not write.
#[cfg(feature = "mujoco")]
pub fn mujoco_world(world: &World, preset: ContactPreset) -> Result<rcf_mujoco::MujocoWorld, EngineError> {
    check_mujoco_can_run(world)?;
    let c = world.config();
    let opts = rcf_mujoco::MjcfOptions {
        contact: preset,
        dt: world.dt(),
        friction: c.contact.friction,
        imu_position: c.sensors.imu_position,
        terrain: world.terrain().clone(),
    };
    let mut w = rcf_mujoco::MujocoWorld::new(world.model().clone(), &opts, world.q())?;
    w.set_state(world.q(), world.v())?;
    w.set_sensors(c.sensors, c.seed)?;
    Ok(w)
}

/// The world has what the MuJoCo model reproduces: a flat floor or a box field.
pub fn check_mujoco_can_run(world: &World) -> Result<(), EngineError> {
    match world.terrain() {
        rcf_sim::Terrain::Flat { .. } | rcf_sim::Terrain::Boxes(_) => Ok(()),
        rcf_sim::Terrain::Incline(_) => Err(EngineError::Unsupported("an incline is not written into the MJCF")),
        rcf_sim::Terrain::Heightfield(_) => Err(EngineError::Unsupported("a height map is not written into the MJCF")),
    }
}

/// Work on a closed loop of any engine: what [`EngineChoice::run`] hands the loop to (a closure
/// generic over the engine).
pub trait OnEngine {
    /// What the work gives.
    type Output;
    /// Does the work on `cl`.
    fn run<E: Engine + Clone + Send + Sync>(self, cl: ClosedLoop<E>) -> anyhow::Result<Self::Output>;
}

impl EngineChoice {
    /// Runs `work` on `start` (HyQ's rcf-sim closed loop placed at time 0, not yet stepped) on
    /// this engine: rcf-sim's loop itself, or its MuJoCo copy (`mujoco_world`: same state,
    /// ground, friction and sensors) with a new controller of the same parameters.
    pub fn run<W: OnEngine>(self, start: ClosedLoop, work: W) -> anyhow::Result<W::Output> {
        match self {
            EngineChoice::RcfSim => work.run(start),
            EngineChoice::Mujoco(preset) => run_on_mujoco(start, preset, work),
        }
    }

    /// The engine as a key in files (the sweep's grid line): `rcf-sim`, `mujoco-matched`,
    /// `mujoco-default`.
    pub fn key(self) -> &'static str {
        match self {
            EngineChoice::RcfSim => "rcf-sim",
            EngineChoice::Mujoco(ContactPreset::Matched) => "mujoco-matched",
            EngineChoice::Mujoco(ContactPreset::MujocoDefault) => "mujoco-default",
        }
    }

    /// The engine of a [`Self::key`].
    pub fn from_key(key: &str) -> Option<Self> {
        [
            EngineChoice::RcfSim,
            EngineChoice::Mujoco(ContactPreset::Matched),
            EngineChoice::Mujoco(ContactPreset::MujocoDefault),
        ]
        .into_iter()
        .find(|e| e.key() == key)
    }

    /// The engine's name in reports: "rcf-sim", "MuJoCo (matched contact)".
    pub fn name(self) -> &'static str {
        match self {
            EngineChoice::RcfSim => "rcf-sim",
            EngineChoice::Mujoco(ContactPreset::Matched) => "MuJoCo (matched contact)",
            EngineChoice::Mujoco(ContactPreset::MujocoDefault) => "MuJoCo (MuJoCo's default contact)",
        }
    }
}

/// [`EngineChoice::run`] on MuJoCo.
#[cfg(feature = "mujoco")]
fn run_on_mujoco<W: OnEngine>(start: ClosedLoop, preset: ContactPreset, work: W) -> anyhow::Result<W::Output> {
    let world = mujoco_world(&start.world, preset)?;
    let mut cl = ClosedLoop::new(world, *start.controller.params())?;
    cl.fall_height = start.fall_height;
    cl.faults = start.faults.clone();
    work.run(cl)
}

/// Without the `mujoco` feature: the error saying how to build with it.
#[cfg(not(feature = "mujoco"))]
fn run_on_mujoco<W: OnEngine>(_start: ClosedLoop, _preset: ContactPreset, _work: W) -> anyhow::Result<W::Output> {
    Err(EngineError::NotBuilt("--engine mujoco").into())
}
