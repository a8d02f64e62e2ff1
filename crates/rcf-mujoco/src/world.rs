//! [`MujocoWorld`]: the generated MJCF stepped by MuJoCo 3.17.0, behind [`rcf_sim::Engine`]. The
//! controller reads the same [`SensorReadings`] as on rcf-sim (encoders, applied torques, the
//! trunk IMU; ideal, or with rcf-sim's noise, bias and delay through [`SensorModel`]); the metrics
//! read a [`GroundTruth`] with the base's pose and velocity and which contact geoms touch. The
//! ground is rcf-sim's flat floor or box field ([`crate::mjcf`]).

use std::sync::Arc;

use mujoco_rs::prelude::{MjData, MjModel};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use rcf_dynamics::Model;
use rcf_sim::{
    Axes, ContactState, Disturbance, DisturbanceId, DisturbanceKind, Engine, GroundTruth, SensorConfig, SensorModel,
    SensorReadings, Start, Terrain, TrueSignals,
};

use crate::mjcf::{mjcf, ContactGeom, MjcfError, MjcfOptions, TerrainGeoms};

/// Why MuJoCo could not be set up or stepped.
#[derive(Debug, thiserror::Error)]
pub enum MujocoError {
    /// The robot has no MJCF.
    #[error(transparent)]
    Mjcf(#[from] MjcfError),
    /// MuJoCo refused the generated model.
    #[error("MuJoCo refused the generated model: {0}")]
    Load(String),
    /// A vector of the wrong size.
    #[error("MuJoCo engine: `{what}` has {found} entries, expected {expected}")]
    Size {
        /// Which vector.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Found length.
        found: usize,
    },
    /// A non-finite input.
    #[error("MuJoCo engine: `{0}` is not finite")]
    NotFinite(&'static str),
    /// The state diverged (MuJoCo's own check would reset it).
    #[error("MuJoCo engine: the state is not finite at t = {0} s (diverged)")]
    Diverged(f64),
    /// A disturbance on a body the robot does not have.
    #[error("MuJoCo engine: no link or frame named `{0}` for a disturbance")]
    UnknownBody(String),
    /// An unknown disturbance handle.
    #[error("MuJoCo engine: no disturbance {0}")]
    UnknownDisturbance(usize),
    /// Sensors with an IMU elsewhere than the generated model's IMU site.
    #[error("MuJoCo engine: the sensors' IMU is at {found:?} in the trunk frame, the model's at {expected:?}")]
    ImuPosition {
        /// The model's IMU position \[m\].
        expected: [f64; 3],
        /// The sensors' \[m\].
        found: [f64; 3],
    },
}

/// A registered disturbance: its MuJoCo body, the point in that body's joint frame, and when it
/// is on.
#[derive(Debug, Clone)]
struct Push {
    body: usize,
    point: Vector3<f64>,
    kind: DisturbanceKind,
    axes: Axes,
    start: Option<f64>,
    duration: f64,
}

/// The robot in MuJoCo: the model, MuJoCo's data, and the readings and truth in rcf's layout.
#[derive(Debug, Clone)]
pub struct MujocoWorld {
    model: Model,
    data: MjData<Arc<MjModel>>,
    geoms: Vec<ContactGeom>,
    ground: TerrainGeoms,
    terrain: Terrain,
    sensors: SensorModel,
    pushes: Vec<Push>,
    q: Vec<f64>,
    v: Vec<f64>,
    steps: u64,
    readings: SensorReadings,
    truth: GroundTruth,
    dt: f64,
}

impl MujocoWorld {
    /// Generates the MJCF of `model` with `opts`, loads it into MuJoCo, and places the robot at
    /// rest at `q` (rcf-dynamics layout), with ideal sensors.
    pub fn new(model: Model, opts: &MjcfOptions, q: &[f64]) -> Result<Self, MujocoError> {
        let doc = mjcf(&model, opts)?;
        let mj = MjModel::from_xml_string(&doc.xml).map_err(|e| MujocoError::Load(e.to_string()))?;
        let data = MjData::new(Arc::new(mj));
        let nj = model.nv - 6;
        let readings = SensorReadings {
            joint_position: vec![0.0; nj],
            joint_velocity: vec![0.0; nj],
            joint_torque: vec![0.0; nj],
            ..Default::default()
        };
        let truth = GroundTruth {
            contacts: vec![ContactState::default(); doc.geoms.len()],
            joint_torque: vec![0.0; nj],
            ..Default::default()
        };
        let ideal = SensorConfig { imu_position: opts.imu_position, ..Default::default() };
        let mut w = Self {
            ground: doc.ground,
            terrain: opts.terrain.clone(),
            sensors: SensorModel::new(nj, ideal, 0),
            geoms: doc.geoms,
            data,
            pushes: Vec::new(),
            q: vec![0.0; model.nq],
            v: vec![0.0; model.nv],
            steps: 0,
            readings,
            truth,
            dt: opts.dt,
            model,
        };
        w.set_state(q, &vec![0.0; w.model.nv])?;
        Ok(w)
    }

    /// Gives the robot rcf-sim's sensors of `config` (noise, bias, delay; the noise generator at
    /// `seed`) and takes a first measurement of the current state into every delay slot, as a
    /// reset does. An error if `config` puts the IMU elsewhere than the model's IMU site.
    pub fn set_sensors(&mut self, config: SensorConfig, seed: u64) -> Result<(), MujocoError> {
        let expected = self.sensors.config().imu_position;
        if config.imu_position != expected {
            let found = config.imu_position;
            return Err(MujocoError::ImuPosition { expected: expected.into(), found: found.into() });
        }
        self.sensors = SensorModel::new(self.readings.joint_position.len(), config, seed);
        self.measure_at_rest();
        Ok(())
    }

    /// Sets the state: `q` and `v` in rcf-dynamics' layout (base velocity in the base frame).
    pub fn set_state(&mut self, q: &[f64], v: &[f64]) -> Result<(), MujocoError> {
        check("q", q, self.model.nq)?;
        check("v", v, self.model.nv)?;
        let rot = base_rotation(q);
        let qpos = self.data.qpos_mut();
        qpos[..3].copy_from_slice(&q[..3]);
        qpos[3..7].copy_from_slice(&[rot.w, rot.i, rot.j, rot.k]);
        qpos[7..].copy_from_slice(&q[7..]);
        let v_world = rot * Vector3::new(v[0], v[1], v[2]);
        let qvel = self.data.qvel_mut();
        qvel[..3].copy_from_slice(v_world.as_slice());
        qvel[3..].copy_from_slice(&v[3..]);
        self.data.forward();
        self.refresh(false)?;
        self.measure_at_rest();
        Ok(())
    }

    /// A measurement filling every delay slot, the accelerometer reading the support of gravity
    /// (as rcf-sim's IMU after a reset).
    fn measure_at_rest(&mut self) {
        let specific_force = -(self.truth.base_orientation.inverse() * self.model.gravity);
        self.measure(specific_force, true);
    }

    /// Measures the current state with the sensor model into the readings.
    fn measure(&mut self, specific_force: Vector3<f64>, prefill: bool) {
        let nj = self.readings.joint_position.len();
        let signals = TrueSignals {
            q_joints: &self.q[7..7 + nj],
            v_joints: &self.v[6..6 + nj],
            tau: &self.truth.joint_torque,
            orientation: self.truth.base_orientation,
            angular_velocity: Vector3::new(self.v[3], self.v[4], self.v[5]),
            specific_force,
        };
        self.sensors.measure(&signals, self.data.ffi().time, prefill, &mut self.readings);
    }

    /// The generated MJCF's contact geoms (the order of [`GroundTruth::contacts`]).
    pub fn contact_geoms(&self) -> &[ContactGeom] {
        &self.geoms
    }

    /// Writes the active disturbances into MuJoCo's applied body forces (at each body's centre of
    /// mass, world axes) and their sum into the ground truth (force, and torque about the world
    /// origin). The bodies' poses are those MuJoCo computed at the start of the last step (a step
    /// late: 1 ms).
    fn apply_pushes(&mut self) {
        let t = self.data.ffi().time;
        let data = &mut self.data;
        for f in data.xfrc_applied_mut().iter_mut() {
            *f = [0.0; 6];
        }
        let (mut total_force, mut torque_origin) = (Vector3::zeros(), Vector3::zeros());
        for p in &self.pushes {
            if !p.start.is_some_and(|s| t >= s - 1e-12 && t < s + p.duration - 1e-12) {
                continue;
            }
            let b = p.body + 1;
            let r = Matrix3::from_row_slice(&data.xmat()[b]);
            let in_world = |v: Vector3<f64>| if p.axes == Axes::Body { r * v } else { v };
            let (force, torque) = match p.kind {
                DisturbanceKind::Force { force, .. } => {
                    let f = in_world(force);
                    let at = Vector3::from(data.xpos()[b]) + r * p.point;
                    (f, (at - Vector3::from(data.xipos()[b])).cross(&f))
                }
                DisturbanceKind::Torque { torque } => (Vector3::zeros(), in_world(torque)),
            };
            total_force += force;
            torque_origin += torque + Vector3::from(data.xipos()[b]).cross(&force);
            let x = &mut data.xfrc_applied_mut()[b];
            for k in 0..3 {
                x[k] += force[k];
                x[3 + k] += torque[k];
            }
        }
        self.truth.disturbance_force = total_force;
        self.truth.disturbance_torque_origin = torque_origin;
    }

    /// Reads MuJoCo's state into rcf's layout: `q`, `v` and the ground truth (its acceleration
    /// when `with_acceleration`: after a step).
    fn refresh(&mut self, with_acceleration: bool) -> Result<(), MujocoError> {
        let t = self.data.ffi().time;
        let qpos = self.data.qpos();
        let qvel = self.data.qvel();
        if qpos.iter().chain(qvel.iter()).any(|x| !x.is_finite()) {
            return Err(MujocoError::Diverged(t));
        }
        let rot = UnitQuaternion::from_quaternion(Quaternion::new(qpos[3], qpos[4], qpos[5], qpos[6]));
        self.q[..3].copy_from_slice(&qpos[..3]);
        self.q[3..7].copy_from_slice(&[rot.i, rot.j, rot.k, rot.w]);
        self.q[7..].copy_from_slice(&qpos[7..]);
        let omega_local = Vector3::new(qvel[3], qvel[4], qvel[5]);
        let v_world = Vector3::new(qvel[0], qvel[1], qvel[2]);
        self.v[..3].copy_from_slice((rot.inverse() * v_world).as_slice());
        self.v[3..].copy_from_slice(&qvel[3..]);
        let nj = self.readings.joint_position.len();
        let tr = &mut self.truth;
        tr.joint_torque.copy_from_slice(&self.data.actuator_force()[..nj]);
        let v_prev = tr.base_linear_velocity;
        tr.base_linear_acceleration = if with_acceleration { (v_world - v_prev) / self.dt } else { Vector3::zeros() };
        tr.time = t;
        tr.base_position = Vector3::new(qpos[0], qpos[1], qpos[2]);
        tr.base_orientation = rot;
        tr.base_linear_velocity = v_world;
        tr.base_angular_velocity = rot * omega_local;
        self.contacts();
        Ok(())
    }

    /// Which robot geoms touch the ground, with the force of the ground on them (world axes).
    fn contacts(&mut self) {
        let n = self.geoms.len();
        for c in self.truth.contacts.iter_mut() {
            c.touching = false;
            c.force = Vector3::zeros();
            c.normal_force = 0.0;
        }
        let (mut total, mut active) = (Vector3::zeros(), 0);
        for (i, c) in self.data.contact().iter().enumerate() {
            // Every contact is between the ground and a robot geom (robot geoms do not collide
            // with each other); the normal points from geom1 to geom2.
            let ground1 = usize::try_from(c.geom1).is_ok_and(|g| self.ground.is_ground(g));
            let (g, sign) = if ground1 { (c.geom2, 1.0) } else { (c.geom1, -1.0) };
            let robot = usize::try_from(g).ok().and_then(|g| self.ground.robot_geom(g));
            let Some(k) = robot.filter(|&k| k < n) else {
                continue;
            };
            let f = self.data.contact_force(i);
            let frame = Matrix3::from_row_slice(&c.frame);
            // contact frame rows: normal (from geom1 to geom2), then the two tangents
            let force_world = sign * (frame.transpose() * Vector3::new(f[0], f[1], f[2]));
            let s = &mut self.truth.contacts[k];
            if f[0] > 0.0 {
                s.touching = true;
                active += 1;
            }
            s.force += force_world;
            s.normal_force += f[0];
            s.point = Vector3::from(c.pos);
            s.penetration = -c.dist;
            total += force_world;
        }
        self.truth.contact_force = total;
        self.truth.active_contacts = active;
    }
}

/// The base orientation of `q` (rcf layout: x y z w at 3..7), normalised.
fn base_rotation(q: &[f64]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]))
}

/// `x` has `n` finite entries.
fn check(what: &'static str, x: &[f64], n: usize) -> Result<(), MujocoError> {
    if x.len() != n {
        return Err(MujocoError::Size { what, expected: n, found: x.len() });
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(MujocoError::NotFinite(what));
    }
    Ok(())
}

impl Engine for MujocoWorld {
    type Error = MujocoError;

    fn model(&self) -> &Model {
        &self.model
    }
    fn dt(&self) -> f64 {
        self.dt
    }
    fn time(&self) -> f64 {
        self.data.ffi().time
    }
    fn q(&self) -> &[f64] {
        &self.q
    }
    fn v(&self) -> &[f64] {
        &self.v
    }
    fn step_count(&self) -> u64 {
        self.steps
    }
    fn ground_height(&self, x: f64, y: f64) -> f64 {
        self.terrain.height_at(x, y)
    }
    fn terrain(&self) -> &Terrain {
        &self.terrain
    }
    fn contact_index(&self, link: &str) -> Option<usize> {
        self.geoms.iter().position(|g| g.link == link)
    }
    fn base_box_contacts(&self) -> Vec<usize> {
        (0..self.geoms.len()).filter(|&k| self.geoms[k].is_box && self.geoms[k].body == 0).collect()
    }
    fn sensors(&self) -> &SensorReadings {
        &self.readings
    }
    fn truth(&self) -> &GroundTruth {
        &self.truth
    }
    fn foot_contact(&self, frame: usize) -> Option<usize> {
        let f = self.model.frames.get(frame)?;
        self.geoms.iter().position(|g| g.sphere && g.link == f.name).or_else(|| {
            let body = f.parent?;
            self.geoms.iter().position(|g| g.sphere && g.body == body && (g.position - f.placement.trans).norm() < 1e-9)
        })
    }
    fn step(&mut self, tau: &[f64]) -> Result<(), MujocoError> {
        check("tau", tau, self.readings.joint_torque.len())?;
        self.data.ctrl_mut().copy_from_slice(tau);
        self.apply_pushes();
        self.data.step();
        self.steps += 1;
        self.refresh(true)?;
        let s = self.data.sensordata();
        self.measure(Vector3::new(s[0], s[1], s[2]), false);
        Ok(())
    }
    fn add_disturbance(&mut self, d: Disturbance) -> Result<DisturbanceId, MujocoError> {
        let frame = self
            .model
            .frames
            .iter()
            .find(|f| f.name == d.body)
            .ok_or_else(|| MujocoError::UnknownBody(d.body.clone()))?;
        let body = frame.parent.ok_or_else(|| MujocoError::UnknownBody(d.body.clone()))?;
        let point = match d.kind {
            DisturbanceKind::Force { point, .. } => frame.placement.rot * point + frame.placement.trans,
            DisturbanceKind::Torque { .. } => Vector3::zeros(),
        };
        let kind = match d.kind {
            DisturbanceKind::Force { force, .. } if d.axes == Axes::Body => {
                DisturbanceKind::Force { force: frame.placement.rot * force, point }
            }
            DisturbanceKind::Torque { torque } if d.axes == Axes::Body => {
                DisturbanceKind::Torque { torque: frame.placement.rot * torque }
            }
            k => k,
        };
        let start = match d.start {
            Start::At(t) => Some(t),
            Start::OnTrigger => None,
        };
        self.pushes.push(Push { body, point, kind, axes: d.axes, start, duration: d.duration });
        Ok(DisturbanceId(self.pushes.len() - 1))
    }
    fn trigger_disturbance(&mut self, id: DisturbanceId) -> Result<(), MujocoError> {
        let t = self.time();
        let p = self.pushes.get_mut(id.0).ok_or(MujocoError::UnknownDisturbance(id.0))?;
        p.start = Some(t);
        Ok(())
    }
}
