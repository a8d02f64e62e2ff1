//! [`World`]: the robot, its state, the terrain, contacts, disturbances and sensors, advanced by
//! [`World::step`].
//!
//! # The step (linearly implicit Euler)
//!
//! With `M`, `h = C v + g` and the contact geometry evaluated at the start-of-step state
//! `(q_k, v_k)`, one step solves for the end-of-step velocity `v⁺`
//!
//! ```text
//! M (v⁺ − v_k) = dt [ τ + τ_dist − h + τ_passive(v⁺) + Σ_c J_cᵀ f_c(v⁺) ]
//! q_{k+1}      = q_k ⊕ dt v⁺                      (SE(3) exponential for the base)
//! ```
//!
//! where every spring–damper force is evaluated at the end of the step, linearised in `v⁺`
//! (backward Euler for the stiff parts): a contact in stick gives
//! `f_c = k δ_k n − k_t s_k − \[(c + dt k) n nᵀ + (c_t + dt k_t)(I − n nᵀ)\] J_c v⁺`, i.e. the
//! penetration `δ_{k+1} = δ_k + dt δ̇⁺` and the tangential stretch `s_{k+1} = s_k + dt u_t⁺` are
//! those reached at the end of the step. A slipping contact keeps its normal spring implicit; its
//! Coulomb force has the magnitude `μ f_n` of the previous pass and the direction of the trial
//! stick force (the return mapping), linearised in the sliding velocity so that the direction turns
//! with the sliding within the solve (`Regime::Slip`); a slip whose direction reverses between
//! passes is tried as stick first.
//! Joint damping, the regularised joint friction and the position-limit springs are implicit in
//! the same way (diagonal terms). The matrix `M + dt Σ Jᵀ B J + dt D` keeps the sparsity of the
//! kinematic tree, so it is factorised as `LᵀDL` without fill-in ([`crate::linalg`]).
//!
//! Which contacts are on, and which of them slip, is found by an active-set iteration: solve,
//! evaluate each candidate's force at `v⁺` (a contact is on if `δ_{k+1} > 0` and
//! `f_n = k δ_{k+1} + c δ̇⁺ > 0`, so it never pulls; it slips if its stick force leaves the cone),
//! and solve again if any changed, or if a slipping contact's force turned or changed size (at most
//! `max_contact_iterations` passes; the regimes of the previous step are the first guess, so one
//! pass is the rule: 1.02 passes per step on average in a trot in place, 1.1–1.3 under 250–400 N
//! pushes, `examples/solver_passes.rs` in rcf-lab). A point that approaches the surface and is
//! switched on stays on while its force pushes, even if that force stops it just short of the
//! surface within the step (otherwise on and off alternate until the cap). No step of a trot in
//! place ends at the cap, 6 of 4000 under a 400 N push; [`crate::GroundTruth::solver_passes`]
//! reports it. Without contacts and passive
//! forces this is semi-implicit (symplectic) Euler. The measured consequences (energy drift,
//! penetration error, stability limit, cost) are in the crate README.

use crate::config::SimConfig;
use crate::contact::{contact_points, ContactMemory, ContactPoint, ContactState};
use crate::disturbance::{Axes, Disturbance, DisturbanceId, DisturbanceKind, DisturbanceSlot};
use crate::error::{Result, SimError};
use crate::linalg::{TreeMatrix, TreeSparsity, NONE};
use crate::sensors::{Gaussian, SensorPipeline, SensorReadings, TrueSignals};
use crate::terrain::Terrain;
use crate::truth::GroundTruth;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rcf_dynamics::{check_configuration, crba, neutral, nonlinear_effects, Data, Model, Motion};

/// Contact points farther than this from the surface \[m\] are not candidates of a step.
const PREDICT_MARGIN: f64 = 0.05;

/// Contact regime during one step's solve.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Regime {
    Off,
    Stick,
    /// Force on the cone: `mag` \[N\] along the unit tangent `dir`, evaluated at the tangential
    /// velocity `u_ref`, linearised about it: `f_t(u) = mag dir − gamma (P_t − dir dirᵀ)(u − u_ref)`
    /// (`P_t` the tangent projector). `gamma = β mag / |g|` is the derivative of the return
    /// mapping `mag g/|g|`, `g = −k_t s − β u_t`, `β = c_t + dt k_t`: the Coulomb force turns with
    /// the sliding velocity within the solve, so the passes converge (0 before the first pass has
    /// evaluated it).
    Slip {
        dir: Vector3<f64>,
        mag: f64,
        gamma: f64,
        u_ref: Vector3<f64>,
    },
}

/// A slipping contact's force is updated between passes when its direction turns by more than
/// this (≈ 0.6°) or its magnitude changes by more than [`SLIP_MAG_TOL`] (relative).
const SLIP_DIR_TOL: f64 = 1e-2;
/// See [`SLIP_DIR_TOL`].
const SLIP_MAG_TOL: f64 = 2e-2;

impl Regime {
    /// Whether `wanted` (evaluated at the latest `v⁺`) differs enough from `self` to solve again:
    /// another kind, or a slip force that turned or changed size. Without the slip check the
    /// Coulomb force would keep the direction of the onset of sliding while the sliding velocity
    /// turns, and could push a sliding point forwards.
    fn differs(&self, wanted: &Regime) -> bool {
        match (self, wanted) {
            (Regime::Off, Regime::Off) | (Regime::Stick, Regime::Stick) => false,
            (Regime::Slip { dir: d0, mag: m0, .. }, Regime::Slip { dir: d1, mag: m1, .. }) => {
                (d1 - d0).norm() > SLIP_DIR_TOL || (m1 - m0).abs() > SLIP_MAG_TOL * m0.max(1.0)
            }
            _ => true,
        }
    }
}

/// A contact that may touch during the step.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    point: usize,
    regime: Regime,
    normal: Vector3<f64>,
    contact_point: Vector3<f64>,
    penetration: f64,
    stretch: Vector3<f64>,
    // Results.
    normal_force: f64,
    force: Vector3<f64>,
    new_stretch: Vector3<f64>,
}

/// A joint near one of its position limits.
#[derive(Debug, Clone, Copy)]
struct LimitCandidate {
    joint: usize,
    limit: f64,
    lower: bool,
    on: bool,
}

/// A saved state of a [`World`]: configuration, velocity, time, contact springs, disturbance
/// timers, the noise generator and the sensor delay lines. [`World::restore`] resumes from it
/// bit for bit.
#[derive(Debug, Clone)]
pub struct Snapshot {
    q: Vec<f64>,
    v: Vec<f64>,
    step_count: u64,
    mem: Vec<ContactMemory>,
    dist_start: Vec<Option<u64>>,
    gauss: Gaussian,
    pipeline: SensorPipeline,
    readings: SensorReadings,
    truth: GroundTruth,
}

impl Snapshot {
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
}

/// The simulated world: one floating-base robot on a terrain.
///
/// ```
/// use rcf_sim::{SimConfig, Terrain, World};
/// let model = rcf_dynamics::hyq::model();
/// let mut q = rcf_dynamics::hyq::standing(&model);
/// q[2] += rcf_dynamics::hyq::FOOT_RADIUS; // foot spheres on the ground
/// let mut world = World::new(model, Terrain::default(), SimConfig::default()).unwrap();
/// world.set_state(&q, &[0.0; 18]).unwrap();
/// world.step(&[0.0; 12]).unwrap();
/// assert!(world.truth().contacts[0].touching);
/// ```
#[derive(Debug, Clone)]
pub struct World {
    model: Model,
    data: Data,
    terrain: Terrain,
    config: SimConfig,
    // Static description.
    points: Vec<ContactPoint>,
    body_dofs: Vec<Vec<usize>>,
    tree: TreeSparsity,
    dof_joint_name: Vec<usize>,
    nj: usize,
    damping: Vec<f64>,
    friction: Vec<f64>,
    effort: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    total_mass: f64,
    dist: Vec<DisturbanceSlot>,
    // State.
    q: Vec<f64>,
    v: Vec<f64>,
    step_count: u64,
    mem: Vec<ContactMemory>,
    dist_start: Vec<Option<u64>>,
    gauss: Gaussian,
    pipeline: SensorPipeline,
    readings: SensorReadings,
    truth: GroundTruth,
    // Cache of the current state (recomputed from q, v by `refresh`).
    jcol: Vec<Motion>,
    m_tree: TreeMatrix,
    mv: Vec<f64>,
    twist_world: Vec<Motion>,
    touching: Vec<usize>,
    // Scratch.
    tau_applied: Vec<f64>,
    gen: Vec<f64>,
    a0: TreeMatrix,
    rhs0: Vec<f64>,
    a: TreeMatrix,
    v_new: Vec<f64>,
    v_step: Vec<f64>,
    q_new: Vec<f64>,
    jac: Vec<Vector3<f64>>,
    bj: Vec<Vector3<f64>>,
    cands: Vec<Candidate>,
    lims: Vec<LimitCandidate>,
}

impl World {
    /// Builds a world for `model` (which must have a free-flyer root) on `terrain`. Validates the
    /// configuration and the terrain. The robot starts at the model's neutral configuration at
    /// rest: call [`World::set_state`] to place it.
    pub fn new(model: Model, terrain: Terrain, config: SimConfig) -> Result<World> {
        config.validate()?;
        if !model.has_floating_base() {
            return Err(SimError::NoFloatingBase { model: model.name.clone() });
        }
        check_terrain(&terrain)?;
        let nv = model.nv;
        let nj = nv - 6;
        let points = contact_points(&model, &config.collision);
        let mut dof_parent = vec![NONE; nv];
        for j in &model.joints {
            for k in 0..j.nv() {
                let dof = j.idx_v + k;
                dof_parent[dof] = if k > 0 {
                    dof - 1
                } else {
                    match j.parent {
                        Some(p) => model.joints[p].idx_v + model.joints[p].nv() - 1,
                        None => NONE,
                    }
                };
            }
        }
        let tree = TreeSparsity::new(&dof_parent);
        // Each body's supporting dofs, deepest first: the body's last dof, then its ancestors.
        let body_dofs: Vec<Vec<usize>> = model
            .joints
            .iter()
            .map(|j| {
                let leaf = j.idx_v + j.nv() - 1;
                std::iter::once(leaf).chain(tree.ancestors(leaf).iter().copied()).collect()
            })
            .collect();
        let dof_joint_name = model.v_joint.clone();
        let jo = &config.joints;
        let act = &model.joints[1..];
        let damping = act.iter().map(|j| jo.damping.unwrap_or(j.damping)).collect();
        let friction = act.iter().map(|j| jo.friction.unwrap_or(j.friction)).collect();
        let effort = act.iter().map(|j| j.limits.effort).collect();
        let lower = act.iter().map(|j| j.limits.lower).collect();
        let upper = act.iter().map(|j| j.limits.upper).collect();
        let total_mass = model.joints.iter().map(|j| j.inertia.mass).sum();
        let np = points.len();
        let mut w = World {
            data: Data::new(&model),
            terrain,
            points,
            body_dofs,
            dof_joint_name,
            nj,
            damping,
            friction,
            effort,
            lower,
            upper,
            total_mass,
            dist: Vec::new(),
            q: neutral(&model),
            v: vec![0.0; nv],
            step_count: 0,
            mem: vec![ContactMemory::default(); np],
            dist_start: Vec::new(),
            gauss: Gaussian { rng: ChaCha8Rng::seed_from_u64(config.seed), spare: None },
            pipeline: SensorPipeline::new(nj, &config.sensors),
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
            jcol: vec![Motion::zero(); nv],
            m_tree: tree.zeros(),
            a0: tree.zeros(),
            a: tree.zeros(),
            tree,
            mv: vec![0.0; nv],
            twist_world: vec![Motion::zero(); model.njoints()],
            touching: Vec::with_capacity(np),
            tau_applied: vec![0.0; nj],
            gen: vec![0.0; nv],
            rhs0: vec![0.0; nv],
            v_new: vec![0.0; nv],
            v_step: vec![0.0; nv],
            q_new: vec![0.0; model.nq],
            jac: vec![Vector3::zeros(); np.max(1) * nv],
            bj: vec![Vector3::zeros(); nv],
            cands: Vec::with_capacity(np),
            lims: Vec::with_capacity(2 * nj),
            model,
            config,
        };
        let (q0, v0) = (w.q.clone(), w.v.clone());
        w.set_state(&q0, &v0)?;
        Ok(w)
    }

    /// The robot model.
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// The terrain.
    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }
    /// The configuration the world was built with.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }
    /// Time step \[s\].
    pub fn dt(&self) -> f64 {
        self.config.dt
    }
    /// Simulated time \[s\] (`step_count · dt`).
    pub fn time(&self) -> f64 {
        self.step_count as f64 * self.config.dt
    }
    /// Number of steps taken.
    pub fn step_count(&self) -> u64 {
        self.step_count
    }
    /// Configuration `q` (nq): `[x y z qx qy qz qw, joints]`.
    pub fn q(&self) -> &[f64] {
        &self.q
    }
    /// Velocity `v` (nv): `[v_lin (base frame), ω (base frame), joint rates]`.
    pub fn v(&self) -> &[f64] {
        &self.v
    }
    /// Number of actuated joints (`nv − 6`): the length of a torque command.
    pub fn num_joints(&self) -> usize {
        self.nj
    }
    /// The contact points (static description), in the order of [`GroundTruth::contacts`].
    pub fn contact_points(&self) -> &[ContactPoint] {
        &self.points
    }
    /// Index of the first contact point of `link` (e.g. `"lf_foot"`).
    pub fn contact_index(&self, link: &str) -> Option<usize> {
        self.points.iter().position(|p| p.link == link)
    }
    /// What the robot's sensors read after the last step: the only input a controller gets.
    pub fn sensors(&self) -> &SensorReadings {
        &self.readings
    }
    /// Ground truth after the last step, for metrics only.
    pub fn truth(&self) -> &GroundTruth {
        &self.truth
    }

    /// Sets the state (time is unchanged). `q` is checked (size, finite, unit quaternion within
    /// 1e-6, then renormalised) and `v` too. The tangential contact springs are released (a
    /// contact touching now is anchored where it is), and the sensor delay lines are filled with
    /// a measurement of the new state (taken at rest: the IMU reads `−Rᵀ g`).
    pub fn set_state(&mut self, q: &[f64], v: &[f64]) -> Result<()> {
        check_configuration(&self.model, q)?;
        if v.len() != self.model.nv {
            return Err(SimError::SizeMismatch { what: "v", expected: self.model.nv, found: v.len() });
        }
        if let Some((index, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(SimError::NonFiniteInput { what: "v", index, value });
        }
        self.q.copy_from_slice(q);
        let n = self.q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
        for x in &mut self.q[3..7] {
            *x /= n;
        }
        self.v.copy_from_slice(v);
        for m in &mut self.mem {
            *m = ContactMemory::default();
        }
        self.tau_applied.fill(0.0);
        for cs in &mut self.truth.contacts {
            *cs = ContactState::default();
        }
        self.touching.clear();
        self.refresh()?;
        // No step has acted yet: no contact, disturbance or passive forces.
        self.cands.clear();
        self.lims.clear();
        self.truth.disturbance_force = Vector3::zeros();
        self.truth.disturbance_torque_origin = Vector3::zeros();
        self.truth.joint_passive_torque.fill(0.0);
        self.update_truth(Vector3::zeros(), 0);
        let g = self.model.gravity;
        let r = self.base_rotation();
        self.measure(r.inverse() * (-g), true);
        Ok(())
    }

    /// Registers a disturbance; checks its body exists and its numbers are valid.
    pub fn add_disturbance(&mut self, d: Disturbance) -> Result<DisturbanceId> {
        let (slot, start) = DisturbanceSlot::new(&self.model, &d, self.config.dt)?;
        self.dist.push(slot);
        self.dist_start.push(start);
        Ok(DisturbanceId(self.dist.len() - 1))
    }

    /// Starts disturbance `id` now: it acts from the next step for its duration (also re-starts
    /// a timed one).
    pub fn trigger_disturbance(&mut self, id: DisturbanceId) -> Result<()> {
        if id.0 >= self.dist.len() {
            return Err(SimError::UnknownDisturbance { id: id.0, count: self.dist.len() });
        }
        self.dist_start[id.0] = Some(self.step_count);
        Ok(())
    }

    /// True when disturbance `id` acts during the next step.
    pub fn disturbance_active(&self, id: DisturbanceId) -> bool {
        id.0 < self.dist.len() && self.dist[id.0].active(self.dist_start[id.0], self.step_count)
    }

    /// A snapshot of the whole mutable state, for [`World::restore`].
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            q: self.q.clone(),
            v: self.v.clone(),
            step_count: self.step_count,
            mem: self.mem.clone(),
            dist_start: self.dist_start.clone(),
            gauss: self.gauss.clone(),
            pipeline: self.pipeline.clone(),
            readings: self.readings.clone(),
            truth: self.truth.clone(),
        }
    }

    /// Resumes from `s` (taken from this world, or from one built with the same model,
    /// configuration and disturbances): the following steps are bit-identical to those that
    /// followed the snapshot.
    pub fn restore(&mut self, s: &Snapshot) -> Result<()> {
        if s.q.len() != self.q.len()
            || s.v.len() != self.v.len()
            || s.mem.len() != self.mem.len()
            || s.dist_start.len() != self.dist.len()
            || !self.pipeline.same_shape(&s.pipeline)
        {
            return Err(SimError::SnapshotMismatch {
                message: format!(
                    "sizes (nq {}, nv {}, contacts {}, disturbances {}) vs the world's ({}, {}, {}, {}), or other sensor delays",
                    s.q.len(),
                    s.v.len(),
                    s.mem.len(),
                    s.dist_start.len(),
                    self.q.len(),
                    self.v.len(),
                    self.mem.len(),
                    self.dist.len()
                ),
            });
        }
        self.q.copy_from_slice(&s.q);
        self.v.copy_from_slice(&s.v);
        self.step_count = s.step_count;
        self.mem.copy_from_slice(&s.mem);
        self.dist_start.copy_from_slice(&s.dist_start);
        self.gauss = s.gauss.clone();
        self.pipeline.copy_from(&s.pipeline);
        self.readings = s.readings.clone();
        self.truth = s.truth.clone();
        self.touching.clear();
        for (i, cs) in self.truth.contacts.iter().enumerate() {
            if cs.touching {
                self.touching.push(i);
            }
        }
        self.tau_applied.copy_from_slice(&s.truth.joint_torque);
        self.refresh()
    }

    /// Advances the world by one step `dt` with the joint torque commands `tau_cmd` \[N·m\]
    /// (length [`World::num_joints`], model joint order; saturated at the effort limits).
    ///
    /// On error (wrong size, non-finite command, or a non-finite result, reported with the
    /// body and quantity) the world keeps the state it had before the call.
    pub fn step(&mut self, tau_cmd: &[f64]) -> Result<()> {
        let nv = self.model.nv;
        let nj = self.nj;
        let dt = self.config.dt;
        if tau_cmd.len() != nj {
            return Err(SimError::SizeMismatch { what: "tau_cmd", expected: nj, found: tau_cmd.len() });
        }
        if let Some((index, &value)) = tau_cmd.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(SimError::NonFiniteInput { what: "tau_cmd", index, value });
        }
        // A state whose dynamics overflow (e.g. absurd velocities): name the body where the
        // non-finite number arose in the RNEA of `refresh`. Accelerations pass root to leaves, so
        // the first non-finite one in tree order; else forces pass leaves to root, so the last
        // non-finite body force.
        if let Some(&value) = self.data.nle.iter().find(|x| !x.is_finite()) {
            let n = self.model.njoints();
            let i = (0..n)
                .find(|&i| !self.data.a_gf[i].is_finite())
                .or_else(|| (0..n).rev().find(|&i| !self.data.f[i].is_finite()))
                .unwrap_or(0);
            return Err(SimError::NonFinite {
                time: self.time(),
                quantity: "bias force C(q, v) v + g",
                body: self.model.joints[i].name.clone(),
                value,
            });
        }
        let cp = self.config.contact;
        let jo = self.config.joints;
        let (kn, cn, kt, ct, mu) =
            (cp.stiffness, cp.damping, cp.tangential_stiffness, cp.tangential_damping, cp.friction);

        // Actuator torques, saturated at the effort limits.
        for j in 0..nj {
            let t = tau_cmd[j];
            let e = self.effort[j];
            self.tau_applied[j] = if jo.saturate_torques { t.clamp(-e, e) } else { t };
        }
        // Explicit generalised forces: actuators and disturbances.
        self.gen.fill(0.0);
        self.gen[6..].copy_from_slice(&self.tau_applied);
        let mut dist_f = Vector3::zeros();
        let mut dist_n = Vector3::zeros();
        for (s, start) in self.dist.iter().zip(&self.dist_start) {
            if !s.active(*start, self.step_count) {
                continue;
            }
            let x = self.data.world_x_joint[s.joint].compose(&s.joint_x_frame);
            let axes = |vec: Vector3<f64>| if s.axes == Axes::World { vec } else { x.rot * vec };
            let (f, n) = match s.kind {
                DisturbanceKind::Force { force, point } => {
                    let fw = axes(force);
                    (fw, x.act_point(&point).cross(&fw))
                }
                DisturbanceKind::Torque { torque } => (Vector3::zeros(), axes(torque)),
            };
            dist_f += f;
            dist_n += n;
            for &k in &self.body_dofs[s.joint] {
                self.gen[k] += self.jcol[k].lin.dot(&f) + self.jcol[k].ang.dot(&n);
            }
        }
        // A0 = M + dt D, rhs0 = M v + dt (τ − h) (+ the linearised joint friction); M and M v
        // from `refresh`.
        {
            self.a0.copy_from(&self.m_tree);
            let nle = self.data.nle.as_slice();
            for r in 0..nv {
                self.rhs0[r] = self.mv[r] + dt * (self.gen[r] - nle[r]);
            }
        }
        for j in 0..nj {
            let k = 6 + j;
            let mut d = self.damping[j];
            let f = self.friction[j];
            if f > 0.0 {
                // τ_f(q̇⁺) ≈ −f tanh(q̇/ε) − f/ε sech²(q̇/ε) (q̇⁺ − q̇)
                let th = (self.v[k] / jo.friction_velocity).tanh();
                let slope = f / jo.friction_velocity * (1.0 - th * th);
                self.rhs0[k] += dt * (-f * th + slope * self.v[k]);
                d += slope;
            }
            self.a0.diag[k] += dt * d;
        }

        // Contact candidates: touching now, or predicted to touch within the step.
        self.cands.clear();
        for p in 0..self.points.len() {
            let g = &self.truth.contacts[p];
            // A point this far from the surface cannot touch within one step (it would need
            // PREDICT_MARGIN / dt, e.g. 50 m/s at 1 ms): skip it without computing its velocity.
            if g.penetration <= -PREDICT_MARGIN {
                continue;
            }
            let body = self.points[p].body;
            let tw = self.twist_world[body];
            let u = tw.lin + tw.ang.cross(&g.point);
            let predicted = g.penetration - dt * g.normal.dot(&u);
            if g.penetration <= 0.0 && predicted <= 0.0 {
                continue;
            }
            let mem = self.mem[p];
            let stretch =
                if mem.active { mem.stretch - g.normal * g.normal.dot(&mem.stretch) } else { Vector3::zeros() };
            let regime = if g.penetration <= 0.0 {
                Regime::Off
            } else if mem.active && mem.slipping && stretch.norm() > 0.0 {
                Regime::Slip {
                    dir: -stretch.normalize(),
                    mag: mu * mem.normal_force,
                    gamma: 0.0,
                    u_ref: Vector3::zeros(),
                }
            } else {
                Regime::Stick
            };
            let ci = self.cands.len();
            for (t, &k) in self.body_dofs[body].iter().enumerate() {
                self.jac[ci * nv + t] = self.jcol[k].lin + self.jcol[k].ang.cross(&g.point);
            }
            self.cands.push(Candidate {
                point: p,
                regime,
                normal: g.normal,
                contact_point: g.point,
                penetration: g.penetration,
                stretch,
                normal_force: 0.0,
                force: Vector3::zeros(),
                new_stretch: Vector3::zeros(),
            });
        }
        // Joint-limit candidates.
        self.lims.clear();
        if jo.position_limits {
            for j in 0..nj {
                let qj = self.q[7 + j];
                let pred = qj + dt * self.v[6 + j];
                for (limit, lower) in [(self.lower[j], true), (self.upper[j], false)] {
                    if !limit.is_finite() {
                        continue;
                    }
                    let beyond = |x: f64| if lower { x < limit } else { x > limit };
                    if beyond(qj) || beyond(pred) {
                        self.lims.push(LimitCandidate { joint: j, limit, lower, on: beyond(qj) });
                    }
                }
            }
        }
        let (kl, cl) = (jo.limit_stiffness, jo.limit_damping);

        // Active-set iteration of the linearly implicit solve.
        let mut passes = 0;
        loop {
            passes += 1;
            self.a.copy_from(&self.a0);
            self.v_new.copy_from_slice(&self.rhs0);
            for (ci, c) in self.cands.iter().enumerate() {
                // Tangential force `ft0 − B_t u`: stick `B_t = β P_t`; slip
                // `B_t = γ (P_t − d dᵀ)` (the linearised Coulomb force, see `Regime::Slip`).
                let n = c.normal;
                let (beta, gamma_d, d, ft0) = match c.regime {
                    Regime::Off => continue,
                    Regime::Stick => (ct + dt * kt, 0.0, Vector3::zeros(), -kt * c.stretch),
                    Regime::Slip { dir, mag, gamma, u_ref } => {
                        let u_perp = u_ref - n * n.dot(&u_ref) - dir * dir.dot(&u_ref);
                        (gamma, gamma, dir, dir * mag + u_perp * gamma)
                    }
                };
                let alpha = cn + dt * kn;
                let f0 = n * (kn * c.penetration) + ft0;
                // dt Jᵀ B J and dt Jᵀ f0 over the body's dofs (deepest first: the entries of
                // row dofs[ia] for its ancestors dofs[ia + 1..] are contiguous in `low`).
                let dofs = &self.body_dofs[self.points[c.point].body];
                let nd = dofs.len();
                let jac = &self.jac[ci * nv..ci * nv + nd];
                for (bj, jv) in self.bj[..nd].iter_mut().zip(jac) {
                    *bj = jv * beta + n * ((alpha - beta) * n.dot(jv)) - d * (gamma_d * d.dot(jv));
                }
                for (ia, &ka) in dofs.iter().enumerate() {
                    let ja = jac[ia];
                    self.v_new[ka] += dt * ja.dot(&f0);
                    self.a.diag[ka] += dt * ja.dot(&self.bj[ia]);
                    let off = self.tree.offset(ka);
                    for (l, bj) in self.a.low[off..off + nd - ia - 1].iter_mut().zip(&self.bj[ia + 1..nd]) {
                        *l += dt * ja.dot(bj);
                    }
                }
            }
            for l in &self.lims {
                if l.on {
                    let k = 6 + l.joint;
                    self.a.diag[k] += dt * (cl + dt * kl);
                    self.v_new[k] += dt * kl * (l.limit - self.q[7 + l.joint]);
                }
            }
            if !self.tree.ltdl_factor(&mut self.a) {
                self.v_new.fill(f64::NAN);
                break;
            }
            self.tree.ltdl_solve(&self.a, &mut self.v_new);
            if passes >= self.config.max_contact_iterations {
                break;
            }
            // Evaluate every candidate at v⁺; switch regimes that are inconsistent.
            let mut changed = false;
            for ci in 0..self.cands.len() {
                let c = self.cands[ci];
                let u = contact_velocity(
                    &self.jac[ci * nv..(ci + 1) * nv],
                    &self.body_dofs[self.points[c.point].body],
                    &self.v_new,
                );
                let un = c.normal.dot(&u);
                let pen1 = c.penetration - dt * un;
                let fnorm = kn * c.penetration - (kn * dt + cn) * un;
                // An approaching point (not yet penetrating at the start of the step) that the
                // previous pass switched on stays on while its force pushes: on, its force may
                // stop it just short of the surface (pen1 ≤ 0), off it would penetrate, and
                // switching on that test alone alternates forever.
                let approaching_on = c.penetration <= 0.0 && !matches!(c.regime, Regime::Off);
                let wanted = if fnorm <= 0.0 || (pen1 <= 0.0 && !approaching_on) {
                    Regime::Off
                } else {
                    let ut = u - c.normal * un;
                    let ft = -kt * c.stretch - (ct + dt * kt) * ut;
                    let (nft, cone) = (ft.norm(), mu * fnorm);
                    if nft <= cone {
                        Regime::Stick
                    } else {
                        let dir = ft / nft;
                        match c.regime {
                            // The sliding reversed within the step: try sticking first (the
                            // linearisation about the old direction cannot follow a reversal).
                            Regime::Slip { dir: d0, .. } if d0.dot(&dir) < 0.0 => Regime::Stick,
                            _ => Regime::Slip { dir, mag: cone, gamma: (ct + dt * kt) * cone / nft, u_ref: ut },
                        }
                    }
                };
                if c.regime.differs(&wanted) {
                    self.cands[ci].regime = wanted;
                    changed = true;
                }
            }
            for l in &mut self.lims {
                let k = 6 + l.joint;
                let qd = self.v_new[k];
                let q1 = self.q[7 + l.joint] + dt * qd;
                let tau = kl * (l.limit - self.q[7 + l.joint]) - (cl + dt * kl) * qd;
                let want = if l.lower { q1 < l.limit && tau > 0.0 } else { q1 > l.limit && tau < 0.0 };
                if want != l.on {
                    l.on = want;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }

        // Forces of the final solve.
        for ci in 0..self.cands.len() {
            let c = self.cands[ci];
            let (fnorm, ft, new_stretch) = match c.regime {
                Regime::Off => (0.0, Vector3::zeros(), Vector3::zeros()),
                _ => {
                    let u = contact_velocity(
                        &self.jac[ci * nv..(ci + 1) * nv],
                        &self.body_dofs[self.points[c.point].body],
                        &self.v_new,
                    );
                    let un = c.normal.dot(&u);
                    let ut = u - c.normal * un;
                    let fnorm = kn * c.penetration - (kn * dt + cn) * un;
                    match c.regime {
                        Regime::Slip { dir, mag, gamma, u_ref } => {
                            // The linearised Coulomb force the solve applied (see `Regime::Slip`).
                            let du = ut - u_ref + c.normal * c.normal.dot(&u_ref);
                            let ft = dir * mag - (du - dir * dir.dot(&du)) * gamma;
                            (fnorm, ft, -ft / kt)
                        }
                        _ => (fnorm, -kt * c.stretch - (ct + dt * kt) * ut, c.stretch + ut * dt),
                    }
                }
            };
            let cm = &mut self.cands[ci];
            cm.normal_force = fnorm;
            cm.force = c.normal * fnorm + ft;
            cm.new_stretch = new_stretch;
        }

        // Configuration update, then the finite checks before anything is committed.
        for k in 0..nv {
            self.v_step[k] = dt * self.v_new[k];
        }
        integrate_config(&self.q, &self.v_step, &mut self.q_new);
        let time = self.time();
        if let Some((k, &value)) = self.v_new.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            let body = self.model.joints[self.dof_joint_name[k]].name.clone();
            return Err(SimError::NonFinite { time, quantity: "velocity", body, value });
        }
        if let Some((i, &value)) = self.q_new.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            let j = self.model.joints.iter().position(|j| i >= j.idx_q && i < j.idx_q + j.nq()).unwrap_or(0);
            return Err(SimError::NonFinite {
                time,
                quantity: "configuration",
                body: self.model.joints[j].name.clone(),
                value,
            });
        }
        if let Some(c) = self.cands.iter().find(|c| !(c.force.iter().all(|x| x.is_finite()))) {
            let value = c.force.iter().copied().find(|x| !x.is_finite()).unwrap_or(f64::NAN);
            return Err(SimError::NonFinite {
                time,
                quantity: "contact force",
                body: self.points[c.point].link.clone(),
                value,
            });
        }

        // Passive joint torques at v⁺ (for the ground truth).
        for j in 0..nj {
            let k = 6 + j;
            let qd = self.v_new[k];
            let mut t = -self.damping[j] * qd;
            let f = self.friction[j];
            if f > 0.0 {
                let th = (self.v[k] / jo.friction_velocity).tanh();
                let slope = f / jo.friction_velocity * (1.0 - th * th);
                t += -f * th - slope * (qd - self.v[k]);
            }
            self.truth.joint_passive_torque[j] = t;
        }
        for l in &self.lims {
            if l.on {
                let qd = self.v_new[6 + l.joint];
                self.truth.joint_passive_torque[l.joint] += kl * (l.limit - self.q[7 + l.joint]) - (cl + dt * kl) * qd;
            }
        }

        // Commit.
        let r = self.config.sensors.imu_position;
        let rot_old = self.base_rotation();
        let w_old = Vector3::new(self.v[3], self.v[4], self.v[5]);
        let vb_old = Vector3::new(self.v[0], self.v[1], self.v[2]);
        let vel_base_old = rot_old * vb_old;
        let vel_imu_old = rot_old * (vb_old + w_old.cross(&r));
        self.q.copy_from_slice(&self.q_new);
        self.v.copy_from_slice(&self.v_new);
        self.step_count += 1;
        // The contacts that touched in the previous step (the only active memories).
        for &i in &self.touching {
            self.mem[i] = ContactMemory::default();
        }
        for c in &self.cands {
            if c.regime != Regime::Off {
                self.mem[c.point] = ContactMemory {
                    active: true,
                    slipping: matches!(c.regime, Regime::Slip { .. }),
                    stretch: c.new_stretch,
                    normal_force: c.normal_force,
                };
            }
        }
        self.refresh()?;

        // Ground truth and sensors of the new state.
        let rot = self.base_rotation();
        let w = Vector3::new(self.v[3], self.v[4], self.v[5]);
        let vb = Vector3::new(self.v[0], self.v[1], self.v[2]);
        let acc_base = (rot * vb - vel_base_old) / dt;
        let acc_imu = (rot * (vb + w.cross(&r)) - vel_imu_old) / dt;
        self.truth.disturbance_force = dist_f;
        self.truth.disturbance_torque_origin = dist_n;
        self.update_truth(acc_base, passes);
        let g = self.model.gravity;
        self.measure(rot.inverse() * (acc_imu - g), false);
        Ok(())
    }

    fn base_rotation(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::new_unchecked(Quaternion::new(self.q[6], self.q[3], self.q[4], self.q[5]))
    }

    /// Recomputes the cache of the current state: mass matrix, bias forces, world Jacobian
    /// columns, body twists and contact geometry.
    fn refresh(&mut self) -> Result<()> {
        crba(&self.model, &mut self.data, &self.q)?;
        // World placements from the parent placements crba wrote.
        for (i, j) in self.model.joints.iter().enumerate() {
            let px = self.data.parent_x_joint[i];
            let x = match j.parent {
                Some(p) => self.data.world_x_joint[p].compose(&px),
                None => px,
            };
            self.data.world_x_joint[i] = x;
            for k in 0..j.nv() {
                self.jcol[j.idx_v + k] = x.act_motion(&j.jtype.subspace_column(k));
            }
        }
        // M in the tree format, and the generalised momentum M v. M has the sparsity of the
        // tree: only the (dof, ancestor) entries are non-zero. Column-major and symmetric:
        // m[c * nv + r] = M[r][c] = M[c][r].
        {
            let nv = self.model.nv;
            let m = self.data.mass_matrix.as_slice();
            for r in 0..nv {
                let mrr = m[r * nv + r];
                self.m_tree.diag[r] = mrr;
                self.mv[r] = mrr * self.v[r];
            }
            for r in 0..nv {
                let off = self.tree.offset(r);
                for (t, &c) in self.tree.ancestors(r).iter().enumerate() {
                    let mrc = m[r * nv + c];
                    self.m_tree.low[off + t] = mrc;
                    self.mv[r] += mrc * self.v[c];
                    self.mv[c] += mrc * self.v[r];
                }
            }
        }
        nonlinear_effects(&self.model, &mut self.data, &self.q, &self.v)?;
        for i in 0..self.model.njoints() {
            self.twist_world[i] = self.data.world_x_joint[i].act_motion(&self.data.v[i]);
        }
        let flat = match self.terrain {
            Terrain::Flat { height } => Some(height),
            _ => None,
        };
        for (p, cs) in self.points.iter().zip(self.truth.contacts.iter_mut()) {
            let centre = self.data.world_x_joint[p.body].act_point(&p.position);
            // The flat ground inline (the same answer as `Terrain::query`), else the query.
            let (point, normal, distance) = match flat {
                Some(h) => (Vector3::new(centre.x, centre.y, h), Vector3::z(), centre.z - h),
                None => {
                    let s = self.terrain.query(&centre);
                    (s.point, s.normal, s.distance)
                }
            };
            cs.point = point;
            cs.normal = normal;
            cs.penetration = p.radius - distance;
            cs.anchor = point;
        }
        Ok(())
    }

    /// Fills the ground truth from the cache and the last solve.
    fn update_truth(&mut self, base_acc_world: Vector3<f64>, passes: usize) {
        let t = &mut self.truth;
        t.time = self.step_count as f64 * self.config.dt;
        let rot = UnitQuaternion::new_unchecked(Quaternion::new(self.q[6], self.q[3], self.q[4], self.q[5]));
        t.base_position = Vector3::new(self.q[0], self.q[1], self.q[2]);
        t.base_orientation = rot;
        t.base_linear_velocity = rot * Vector3::new(self.v[0], self.v[1], self.v[2]);
        t.base_angular_velocity = rot * Vector3::new(self.v[3], self.v[4], self.v[5]);
        t.base_linear_acceleration = base_acc_world;
        // The base rows of M v are the whole robot's spatial momentum in the base frame (about
        // its origin); the root's composite inertia (CRBA) holds the total mass and centre of mass.
        let mv = &self.mv;
        let h_lin = rot * Vector3::new(mv[0], mv[1], mv[2]);
        let h_ang = rot * Vector3::new(mv[3], mv[4], mv[5]) + t.base_position.cross(&h_lin);
        let m = self.total_mass;
        t.com = rot * self.data.ycrb[0].com() + t.base_position;
        t.linear_momentum = h_lin;
        t.com_velocity = h_lin / m;
        t.angular_momentum_origin = h_ang;
        t.angular_momentum_com = h_ang - t.com.cross(&h_lin);
        t.kinetic_energy = 0.5 * self.v.iter().zip(mv).map(|(a, b)| a * b).sum::<f64>();
        t.potential_energy = -m * self.model.gravity.dot(&t.com);
        t.joint_torque.copy_from_slice(&self.tau_applied);
        t.solver_passes = passes;
        // Contacts that touched during the previous step and may not any more (the geometry
        // fields were written by `refresh`).
        for &i in &self.touching {
            let cs = &mut t.contacts[i];
            cs.touching = false;
            cs.slipping = false;
            cs.force = Vector3::zeros();
            cs.normal_force = 0.0;
        }
        self.touching.clear();
        let mut fsum = Vector3::zeros();
        let mut nsum = Vector3::zeros();
        let mut active = 0;
        for c in &self.cands {
            if c.regime == Regime::Off {
                continue;
            }
            let cs = &mut t.contacts[c.point];
            cs.touching = true;
            cs.slipping = matches!(c.regime, Regime::Slip { .. });
            cs.force = c.force;
            cs.normal_force = c.normal_force;
            cs.anchor = cs.point - c.new_stretch;
            fsum += c.force;
            nsum += c.contact_point.cross(&c.force);
            active += 1;
            self.touching.push(c.point);
        }
        t.active_contacts = active;
        t.contact_force = fsum;
        t.contact_torque_origin = nsum;
    }

    /// Takes a measurement of the current state into the sensor pipeline.
    fn measure(&mut self, specific_force: Vector3<f64>, prefill: bool) {
        let signals = TrueSignals {
            q_joints: &self.q[7..],
            v_joints: &self.v[6..],
            tau: &self.tau_applied,
            orientation: UnitQuaternion::new_unchecked(Quaternion::new(self.q[6], self.q[3], self.q[4], self.q[5])),
            angular_velocity: Vector3::new(self.v[3], self.v[4], self.v[5]),
            specific_force,
        };
        let time = self.step_count as f64 * self.config.dt;
        self.pipeline.measure(&self.config.sensors, &mut self.gauss, &signals, time, prefill, &mut self.readings);
    }
}

/// `q_out = q ⊕ dq` for a free-flyer root followed by one-DoF joints: the base moves by the
/// SE(3) exponential of its local twist `dq\[..6\]` (as `rcf_dynamics::integrate`), its quaternion
/// updated by the quaternion exponential and renormalised (cheaper than converting the rotation
/// matrix back to a quaternion).
fn integrate_config(q: &[f64], dq: &[f64], q_out: &mut [f64]) {
    let quat = Quaternion::new(q[6], q[3], q[4], q[5]);
    let rot = UnitQuaternion::new_unchecked(quat);
    let v = Vector3::new(dq[0], dq[1], dq[2]);
    let w = Vector3::new(dq[3], dq[4], dq[5]);
    let th2 = w.norm_squared();
    let th = th2.sqrt();
    let (sh, ch) = (0.5 * th).sin_cos();
    // exp6 translation V(ω) v with V = I + b [ω]× + c [ω]×², b = (1 − cos θ)/θ², c = (θ − sin θ)/θ³;
    // quaternion exponential with k = sin(θ/2)/θ. Taylor series near θ = 0.
    let (b, c, k) = if th2 < 1e-8 {
        (0.5 - th2 / 24.0, 1.0 / 6.0 - th2 / 120.0, 0.5 - th2 / 48.0)
    } else {
        let (sin_t, cos_t) = (2.0 * sh * ch, 1.0 - 2.0 * sh * sh);
        ((1.0 - cos_t) / th2, (th - sin_t) / (th2 * th), sh / th)
    };
    let wv = w.cross(&v);
    let trans = v + wv * b + w.cross(&wv) * c;
    let p = Vector3::new(q[0], q[1], q[2]) + rot * trans;
    let qn = quat * Quaternion::new(ch, k * w.x, k * w.y, k * w.z);
    let n = qn.norm();
    q_out[..3].copy_from_slice(p.as_slice());
    q_out[3..7].copy_from_slice(&[qn.i / n, qn.j / n, qn.k / n, qn.w / n]);
    for i in 7..q.len() {
        q_out[i] = q[i] + dq[i - 1];
    }
}

/// `u = J v` for one contact (only the supporting dofs are non-zero).
#[inline]
fn contact_velocity(jac: &[Vector3<f64>], dofs: &[usize], v: &[f64]) -> Vector3<f64> {
    let mut u = Vector3::zeros();
    for (j, &k) in jac.iter().zip(dofs) {
        u += j * v[k];
    }
    u
}

/// A terrain must answer with finite numbers and a unit normal.
fn check_terrain(t: &Terrain) -> Result<()> {
    let s = t.query(&Vector3::zeros());
    let finite = s.distance.is_finite() && s.normal.iter().chain(s.point.iter()).all(|x| x.is_finite());
    if !finite || (s.normal.norm() - 1.0).abs() > 1e-9 {
        return Err(SimError::InvalidTerrain {
            message: format!(
                "query at the origin gave distance {}, normal {:?}, point {:?}",
                s.distance, s.normal, s.point
            ),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The simulator's configuration update agrees with `rcf_dynamics::integrate` (SE(3)
    /// exponential; the quaternion path differs only by round-off).
    #[test]
    fn integrate_config_matches_dynamics_integrate() {
        let model = rcf_dynamics::hyq::model();
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for scale in [1e-6, 1e-3, 0.1, 1.0] {
            let q = rcf_dynamics::random_configuration(&model, &mut rnd);
            let dq: Vec<f64> = (0..model.nv).map(|_| scale * (2.0 * rnd() - 1.0)).collect();
            let mut a = vec![0.0; model.nq];
            let mut b = vec![0.0; model.nq];
            rcf_dynamics::integrate(&model, &q, &dq, &mut a).unwrap();
            integrate_config(&q, &dq, &mut b);
            for i in 0..model.nq {
                assert!((a[i] - b[i]).abs() < 1e-13, "scale {scale} q[{i}]: {} vs {}", a[i], b[i]);
            }
        }
    }
}
