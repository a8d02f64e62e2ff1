//! [`WorldState`]: everything a [`crate::World`] must save to resume bit for bit. A
//! [`crate::Snapshot`] is a clone of it.

use super::model::WorldModel;
use crate::config::SensorConfig;
use crate::contact::{ContactMemory, ContactState};
use crate::error::{Result, SimError};
use crate::sensors::{Gaussian, SensorPipeline, SensorReadings, TrueSignals};
use crate::truth::GroundTruth;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rcf_dynamics::neutral;

/// The mutable state of a [`crate::World`]: the robot's configuration and velocity, time, the
/// contact springs, the disturbance timers, the noise generator and the sensor delay lines, and
/// the outputs of the last step (sensor readings and ground truth). Everything else in a world
/// is either fixed at construction or recomputed from this, so [`crate::World::snapshot`] is a
/// clone of it and [`crate::World::restore`] resumes from it bit for bit. [`crate::Snapshot`] is
/// this type.
#[derive(Debug, Clone)]
pub struct WorldState {
    /// Configuration `q` (nq): `[x y z qx qy qz qw, joints]`, the quaternion unit.
    pub(crate) q: Vec<f64>,
    /// Velocity `v` (nv): `[v_lin (base frame), ω (base frame), joint rates]`.
    pub(crate) v: Vec<f64>,
    /// Steps taken; the time is `step_count · dt`.
    pub(crate) step_count: u64,
    /// Per contact point: whether it touched and slipped in the last step, its tangential
    /// stretch and normal force (the first guess of the next step's active set).
    pub(crate) mem: Vec<ContactMemory>,
    /// Per registered disturbance: the step it starts at (`None` until triggered, if on trigger).
    pub(crate) dist_start: Vec<Option<u64>>,
    /// The sensor noise generator (seeded by [`crate::SimConfig::seed`]).
    pub(crate) gauss: Gaussian,
    /// The sensors' delay lines.
    pub(crate) pipeline: SensorPipeline,
    /// What the sensors delivered after the last step.
    pub(crate) readings: SensorReadings,
    /// The ground truth after the last step.
    pub(crate) truth: GroundTruth,
}

impl WorldState {
    /// The state of a new world of `model`: the neutral configuration at rest, at time 0, no
    /// contact memory, the noise generator at its seed (readings and truth are filled by the
    /// first `set_state`).
    pub(crate) fn new(model: &WorldModel) -> Self {
        let (nj, np) = (model.nj, model.points.len());
        Self {
            q: neutral(&model.robot),
            v: vec![0.0; model.robot.nv],
            step_count: 0,
            mem: vec![ContactMemory::default(); np],
            dist_start: Vec::new(),
            gauss: Gaussian { rng: ChaCha8Rng::seed_from_u64(model.config.seed), spare: None },
            pipeline: SensorPipeline::new(nj, &model.config.sensors),
            readings: SensorReadings {
                time: 0.0,
                joint_position: vec![0.0; nj],
                joint_velocity: vec![0.0; nj],
                joint_torque: vec![0.0; nj],
                imu: Default::default(),
            },
            truth: GroundTruth {
                contacts: vec![ContactState::default(); np],
                joint_torque: vec![0.0; nj],
                joint_passive_torque: vec![0.0; nj],
                ..Default::default()
            },
        }
    }

    /// Configuration at the snapshot.
    pub fn q(&self) -> &[f64] {
        &self.q
    }
    /// Velocity at the snapshot.
    pub fn v(&self) -> &[f64] {
        &self.v
    }
    /// Number of steps taken at the snapshot.
    pub fn step_count(&self) -> u64 {
        self.step_count
    }

    /// Simulated time \[s\] for the step `dt`.
    #[inline]
    pub(crate) fn time(&self, dt: f64) -> f64 {
        self.step_count as f64 * dt
    }

    /// The base orientation in the world (the quaternion of `q`).
    #[inline]
    pub(crate) fn base_rotation(&self) -> UnitQuaternion<f64> {
        base_rotation(&self.q)
    }

    /// An error unless `other` has this state's shape (sizes of `q`, `v`, the contact memory,
    /// the disturbance timers and the sensor delay lines): a world can only resume a state of a
    /// world built the same way.
    pub(crate) fn check_same_shape(&self, other: &WorldState) -> Result<()> {
        if other.q.len() != self.q.len()
            || other.v.len() != self.v.len()
            || other.mem.len() != self.mem.len()
            || other.dist_start.len() != self.dist_start.len()
            || !self.pipeline.same_shape(&other.pipeline)
        {
            return Err(SimError::SnapshotMismatch {
                message: format!(
                    "sizes (nq {}, nv {}, contacts {}, disturbances {}) vs the world's ({}, {}, {}, {}), or other sensor delays",
                    other.q.len(),
                    other.v.len(),
                    other.mem.len(),
                    other.dist_start.len(),
                    self.q.len(),
                    self.v.len(),
                    self.mem.len(),
                    self.dist_start.len()
                ),
            });
        }
        Ok(())
    }

    /// Copies `other` (of this state's shape: [`WorldState::check_same_shape`]) into this state,
    /// reusing the buffers. Every field is named, so that a new one cannot be forgotten.
    pub(crate) fn copy_from(&mut self, other: &WorldState) {
        let WorldState { q, v, step_count, mem, dist_start, gauss, pipeline, readings, truth } = other;
        self.q.copy_from_slice(q);
        self.v.copy_from_slice(v);
        self.step_count = *step_count;
        self.mem.copy_from_slice(mem);
        self.dist_start.copy_from_slice(dist_start);
        self.gauss.clone_from(gauss);
        self.pipeline.copy_from(pipeline);
        self.readings.clone_from(readings);
        self.truth.clone_from(truth);
    }

    /// Takes a measurement of the current state (joints, the applied torques of
    /// [`GroundTruth::joint_torque`], the IMU with the `specific_force` \[m/s²\] in base axes)
    /// into the sensor pipeline, and delivers the delayed readings. `prefill` fills the delay
    /// lines with it (start-up).
    pub(crate) fn measure(&mut self, sensors: &SensorConfig, dt: f64, specific_force: Vector3<f64>, prefill: bool) {
        let time = self.time(dt);
        let signals = TrueSignals {
            q_joints: &self.q[7..],
            v_joints: &self.v[6..],
            tau: &self.truth.joint_torque,
            orientation: base_rotation(&self.q),
            angular_velocity: Vector3::new(self.v[3], self.v[4], self.v[5]),
            specific_force,
        };
        self.pipeline.measure(sensors, &mut self.gauss, &signals, time, prefill, &mut self.readings);
    }
}

/// The base orientation of the configuration `q` (its quaternion `[qx qy qz qw]` at 3..7).
#[inline]
pub(crate) fn base_rotation(q: &[f64]) -> UnitQuaternion<f64> {
    UnitQuaternion::new_unchecked(Quaternion::new(q[6], q[3], q[4], q[5]))
}
