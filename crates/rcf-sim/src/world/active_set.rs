//! The contact and limit stages of the step: which contacts and joint limits may act
//! ([`contact_candidates`], [`limit_candidates`]), the active-set iteration of the linearly
//! implicit solve ([`solve_active_set`]), and the forces of its last pass ([`final_forces`]).

use super::cache::StateCache;
use super::laws::{Regime, Slip};
use super::model::WorldModel;
use super::stages::{PassSystem, SmoothSystem};
use crate::contact::ContactMemory;
use nalgebra::Vector3;

/// Contact points farther than this from the surface \[m\] are not candidates of a step.
const PREDICT_MARGIN: f64 = 0.05;

/// A contact that may touch during the step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Candidate {
    /// Index of the contact point ([`WorldModel::points`]).
    pub point: usize,
    /// Body (joint) carrying it.
    pub body: usize,
    /// Regime of the current pass.
    pub regime: Regime,
    /// Terrain normal at the start of the step, world.
    pub normal: Vector3<f64>,
    /// Surface point at the start of the step, world \[m\].
    pub contact_point: Vector3<f64>,
    /// Penetration `δ` at the start of the step \[m\].
    pub penetration: f64,
    /// Tangential stretch `s` of the stick spring at the start of the step \[m\] (projected on
    /// the current tangent plane; zero for a new contact).
    pub stretch: Vector3<f64>,
    /// Result: normal force `f_n` of the final solve \[N\].
    pub normal_force: f64,
    /// Result: total force of the ground on the robot, world \[N\].
    pub force: Vector3<f64>,
    /// Result: stretch `s⁺` at the end of the step \[m\].
    pub new_stretch: Vector3<f64>,
}

/// A joint near one of its position limits.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LimitCandidate {
    /// Actuated joint index (dof `6 + joint`).
    pub joint: usize,
    /// The limit \[rad or m\].
    pub limit: f64,
    /// A lower limit (else upper).
    pub lower: bool,
    /// Acting in the current pass.
    pub on: bool,
}

/// The candidates of a step and their contact Jacobians.
#[derive(Debug, Clone)]
pub(crate) struct ActiveSet {
    /// Contact candidates, in the order of the contact points.
    pub contacts: Vec<Candidate>,
    /// Candidate `i`'s translational Jacobian `J` at its surface point, restricted to the dofs of
    /// [`WorldModel::body_dofs`] of its body: the entries `i · stride ..` (world axes).
    jac: Vec<Vector3<f64>>,
    /// Row stride of `jac` (nv).
    stride: usize,
    /// Joint-limit candidates.
    pub limits: Vec<LimitCandidate>,
}

impl ActiveSet {
    /// Room for `points` contact candidates and `2 nj` limit candidates, for `nv` dofs.
    pub fn new(nv: usize, points: usize, nj: usize) -> Self {
        Self {
            contacts: Vec::with_capacity(points),
            jac: vec![Vector3::zeros(); points.max(1) * nv],
            stride: nv,
            limits: Vec::with_capacity(2 * nj),
        }
    }

    /// Candidate `ci`'s Jacobian on the `nd` dofs supporting its body.
    #[inline]
    fn jacobian(&self, ci: usize, nd: usize) -> &[Vector3<f64>] {
        &self.jac[ci * self.stride..ci * self.stride + nd]
    }

    /// Candidate `ci`'s velocity `u = J v` \[m/s\] at the dof velocity `v`.
    #[inline]
    fn velocity(&self, model: &WorldModel, ci: usize, v: &[f64]) -> Vector3<f64> {
        let dofs = &model.body_dofs[self.contacts[ci].body];
        let mut u = Vector3::zeros();
        for (j, &k) in self.jacobian(ci, dofs.len()).iter().zip(dofs) {
            u += j * v[k];
        }
        u
    }
}

/// Stage 3a: the contact candidates of the step, into `set.contacts` with their Jacobians.
///
/// A point is a candidate if it penetrates now, or if moving with its start-of-step velocity
/// (`cache.twist_world`) it would penetrate by the end of the step (points farther than
/// [`PREDICT_MARGIN`] are skipped without computing it). Its first regime comes from its memory
/// `mem` of the last step: off if not yet penetrating, slip if it slipped (along its stretch,
/// with the last normal force), else stick. Reads the geometry and Jacobian columns of `cache`.
pub(crate) fn contact_candidates(model: &WorldModel, cache: &StateCache, mem: &[ContactMemory], set: &mut ActiveSet) {
    let dt = model.config.dt;
    set.contacts.clear();
    for (p, g) in cache.geometry.iter().enumerate() {
        // A point this far from the surface cannot touch within one step (it would need
        // PREDICT_MARGIN / dt, e.g. 50 m/s at 1 ms): skip it without computing its velocity.
        if g.penetration <= -PREDICT_MARGIN {
            continue;
        }
        let body = model.points[p].body;
        let tw = cache.twist_world[body];
        let u = tw.lin + tw.ang.cross(&g.point);
        let predicted = g.penetration - dt * g.normal.dot(&u);
        if g.penetration <= 0.0 && predicted <= 0.0 {
            continue;
        }
        let mem = mem[p];
        let stretch = if mem.active { mem.stretch - g.normal * g.normal.dot(&mem.stretch) } else { Vector3::zeros() };
        let regime = if g.penetration <= 0.0 {
            Regime::Off
        } else if mem.active && mem.slipping && stretch.norm() > 0.0 {
            Regime::Slip(Slip {
                dir: -stretch.normalize(),
                mag: model.contact_law.friction * mem.normal_force,
                gamma: 0.0,
                u_ref: Vector3::zeros(),
            })
        } else {
            Regime::Stick
        };
        let row = set.contacts.len() * set.stride;
        for (t, &k) in model.body_dofs[body].iter().enumerate() {
            set.jac[row + t] = cache.jcol[k].lin + cache.jcol[k].ang.cross(&g.point);
        }
        set.contacts.push(Candidate {
            point: p,
            body,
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
}

/// Stage 3b: the joint-limit candidates of the step, into `limits`: every finite limit the
/// joint is beyond at `q`, or would pass moving with its rate in `v` for a step (on if already
/// beyond). None when [`crate::JointOptions::position_limits`] is off.
pub(crate) fn limit_candidates(model: &WorldModel, q: &[f64], v: &[f64], limits: &mut Vec<LimitCandidate>) {
    limits.clear();
    if !model.config.joints.position_limits {
        return;
    }
    let dt = model.config.dt;
    for j in 0..model.nj {
        let qj = q[7 + j];
        let pred = qj + dt * v[6 + j];
        for (limit, lower) in [(model.joints.lower[j], true), (model.joints.upper[j], false)] {
            if !limit.is_finite() {
                continue;
            }
            let beyond = |x: f64| if lower { x < limit } else { x > limit };
            if beyond(qj) || beyond(pred) {
                limits.push(LimitCandidate { joint: j, limit, lower, on: beyond(qj) });
            }
        }
    }
}

/// Stage 4: the active-set iteration. Each pass assembles the system of the current regimes
/// ([`assemble`]) on the smooth part `smooth`, factorises and solves it for `v⁺`
/// (`pass.v_new`), and re-evaluates every candidate at `v⁺` ([`update_regimes`]); it stops when
/// no regime changed or after [`crate::SimConfig::max_contact_iterations`] passes. A matrix that
/// is not positive definite gives `v⁺ = NaN` (reported by the checks stage). `q` is the
/// start-of-step configuration. Returns the number of passes.
pub(crate) fn solve_active_set(
    model: &WorldModel,
    q: &[f64],
    smooth: &SmoothSystem,
    set: &mut ActiveSet,
    pass: &mut PassSystem,
) -> usize {
    let mut passes = 0;
    loop {
        passes += 1;
        assemble(model, q, smooth, set, pass);
        if !model.tree.ltdl_factor(&mut pass.a) {
            pass.v_new.fill(f64::NAN);
            break;
        }
        model.tree.ltdl_solve(&pass.a, &mut pass.v_new);
        if passes >= model.config.max_contact_iterations {
            break;
        }
        if !update_regimes(model, q, set, &pass.v_new) {
            break;
        }
    }
    passes
}

/// The linear system of one pass into `pass` (`a`, and the right-hand side in `v_new`): the
/// smooth part plus, for each contact that is on, `dt Jᵀ B J` and `dt Jᵀ f0` (its force
/// `f(u) = f0 − B u`, normal and tangential, see [`super::laws::ContactLaw`]), and for each
/// limit that is on its implicit damping and spring.
fn assemble(model: &WorldModel, q: &[f64], smooth: &SmoothSystem, set: &ActiveSet, pass: &mut PassSystem) {
    let dt = model.config.dt;
    let law = &model.contact_law;
    pass.a.copy_from(&smooth.a0);
    pass.v_new.copy_from_slice(&smooth.rhs0);
    for (ci, c) in set.contacts.iter().enumerate() {
        if c.regime == Regime::Off {
            continue;
        }
        let n = c.normal;
        let t = law.tangential_slope(&c.regime, &n, &c.stretch);
        let alpha = law.normal_damping;
        let f0 = n * law.normal_spring(c.penetration) + t.force0;
        // dt Jᵀ B J and dt Jᵀ f0 over the body's dofs (deepest first: the entries of row
        // dofs[ia] for its ancestors dofs[ia + 1..] are contiguous in `low`).
        let dofs = &model.body_dofs[c.body];
        let nd = dofs.len();
        let jac = set.jacobian(ci, nd);
        for (bj, jv) in pass.bj[..nd].iter_mut().zip(jac) {
            *bj = jv * t.beta + n * ((alpha - t.beta) * n.dot(jv)) - t.dir * (t.gamma * t.dir.dot(jv));
        }
        for (ia, &ka) in dofs.iter().enumerate() {
            let ja = jac[ia];
            pass.v_new[ka] += dt * ja.dot(&f0);
            pass.a.diag[ka] += dt * ja.dot(&pass.bj[ia]);
            let off = model.tree.offset(ka);
            for (l, bj) in pass.a.low[off..off + nd - ia - 1].iter_mut().zip(&pass.bj[ia + 1..nd]) {
                *l += dt * ja.dot(bj);
            }
        }
    }
    let law = &model.limit_law;
    for l in &set.limits {
        if l.on {
            let k = 6 + l.joint;
            pass.a.diag[k] += dt * law.damping;
            pass.v_new[k] += dt * law.stiffness * (l.limit - q[7 + l.joint]);
        }
    }
}

/// Re-evaluates every candidate at `v_new` and switches the regimes that are inconsistent with
/// it ([`super::laws::ContactLaw::wanted_regime`], [`super::laws::LimitLaw::wants_on`]).
/// Returns whether any changed (then the pass is repeated).
fn update_regimes(model: &WorldModel, q: &[f64], set: &mut ActiveSet, v_new: &[f64]) -> bool {
    let mut changed = false;
    for ci in 0..set.contacts.len() {
        let u = set.velocity(model, ci, v_new);
        let c = &mut set.contacts[ci];
        let wanted = model.contact_law.wanted_regime(&c.regime, &c.normal, c.penetration, &c.stretch, &u);
        if c.regime.differs(&wanted) {
            c.regime = wanted;
            changed = true;
        }
    }
    for l in &mut set.limits {
        let want = model.limit_law.wants_on(l.limit, l.lower, q[7 + l.joint], v_new[6 + l.joint]);
        if want != l.on {
            l.on = want;
            changed = true;
        }
    }
    changed
}

/// Stage 5: each contact candidate's forces at the final `v⁺` (`v_new`), into its result
/// fields ([`super::laws::ContactLaw::forces`]).
pub(crate) fn final_forces(model: &WorldModel, set: &mut ActiveSet, v_new: &[f64]) {
    for ci in 0..set.contacts.len() {
        let off = set.contacts[ci].regime == Regime::Off;
        let u = if off { Vector3::zeros() } else { set.velocity(model, ci, v_new) };
        let c = &mut set.contacts[ci];
        let (fnorm, ft, new_stretch) = model.contact_law.forces(&c.regime, &c.normal, c.penetration, &c.stretch, &u);
        c.normal_force = fnorm;
        c.force = c.normal * fnorm + ft;
        c.new_stretch = new_stretch;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::SimConfig;
    use crate::terrain::Terrain;

    /// HyQ standing with its foot spheres `sink` \[m\] into flat ground, the base moving down at
    /// `vz`: the model, the refreshed cache, `q` and `v`.
    fn standing(sink: f64, vz: f64) -> (WorldModel, StateCache, Vec<f64>, Vec<f64>) {
        let model = WorldModel::new(rcf_dynamics::hyq::model(), Terrain::default(), SimConfig::default()).unwrap();
        let mut q = rcf_dynamics::hyq::standing(&model.robot);
        q[2] += rcf_dynamics::hyq::FOOT_RADIUS - sink;
        let mut v = vec![0.0; model.robot.nv];
        v[2] = -vz;
        let mut cache = StateCache::new(&model);
        cache.refresh(&model, &q, &v).unwrap();
        (model, cache, q, v)
    }

    /// Stages 2 to 5 with zero torques: the regimes, forces and passes of the step.
    fn solve(model: &WorldModel, cache: &StateCache, q: &[f64], v: &[f64]) -> (ActiveSet, usize) {
        let nv = model.robot.nv;
        let mut smooth = SmoothSystem { a0: model.tree.zeros(), rhs0: vec![0.0; nv] };
        super::super::stages::smooth_dynamics(model, cache, &vec![0.0; nv], v, &mut smooth);
        let mut set = ActiveSet::new(nv, model.points.len(), model.nj);
        let mem = vec![ContactMemory::default(); model.points.len()];
        contact_candidates(model, cache, &mem, &mut set);
        let mut pass = PassSystem { a: model.tree.zeros(), v_new: vec![0.0; nv], bj: vec![Vector3::zeros(); nv] };
        let passes = solve_active_set(model, q, &smooth, &mut set, &mut pass);
        final_forces(model, &mut set, &pass.v_new);
        (set, passes)
    }

    /// The feet are candidates when they penetrate (stick: no memory) or will within the step
    /// (off until a pass switches them on), not when they stay apart.
    #[test]
    fn candidates_are_the_points_touching_or_about_to_touch() {
        let mem = |m: &WorldModel| vec![ContactMemory::default(); m.points.len()];
        let (model, cache, ..) = standing(1e-3, 0.0);
        let mut set = ActiveSet::new(model.robot.nv, model.points.len(), model.nj);
        contact_candidates(&model, &cache, &mem(&model), &mut set);
        assert_eq!(set.contacts.iter().map(|c| c.point).collect::<Vec<_>>(), [0, 1, 2, 3]);
        for c in &set.contacts {
            assert!(c.regime == Regime::Stick && c.penetration > 0.0, "{c:?}");
        }
        let (model, cache, ..) = standing(-1e-3, 0.0);
        contact_candidates(&model, &cache, &mem(&model), &mut set);
        assert!(set.contacts.is_empty());
        let (model, cache, ..) = standing(-1e-3, 2.0);
        contact_candidates(&model, &cache, &mem(&model), &mut set);
        assert_eq!(set.contacts.len(), 4);
        assert!(set.contacts.iter().all(|c| c.regime == Regime::Off));
    }

    /// Penetrating feet push (one pass: the first guess holds); feet landing within the step
    /// are switched on by the second pass; no contact pulls.
    #[test]
    fn the_solve_switches_landing_feet_on_and_never_pulls() {
        let (model, cache, q, v) = standing(2e-3, 0.0);
        let (set, passes) = solve(&model, &cache, &q, &v);
        assert_eq!(passes, 1);
        assert!(set.contacts.iter().all(|c| c.regime == Regime::Stick && c.normal_force > 0.0));
        let (model, cache, q, v) = standing(-1e-4, 0.5);
        let (set, passes) = solve(&model, &cache, &q, &v);
        assert!(passes >= 2 && passes < model.config.max_contact_iterations, "{passes} passes");
        assert!(set.contacts.iter().all(|c| c.regime != Regime::Off && c.normal_force > 0.0));
    }

    /// A joint beyond its lower limit is a candidate that acts; one that would pass it within
    /// the step is a candidate that does not act yet; one far inside is none.
    #[test]
    fn limit_candidates_are_the_limits_within_a_step() {
        let model = WorldModel::new(rcf_dynamics::hyq::model(), Terrain::default(), SimConfig::default()).unwrap();
        let mut q = rcf_dynamics::hyq::standing(&model.robot);
        let mut v = vec![0.0; model.robot.nv];
        let mut limits = Vec::new();
        limit_candidates(&model, &q, &v, &mut limits);
        assert!(limits.is_empty());
        let lower = model.joints.lower[0];
        q[7] = lower - 1e-3;
        v[6] = 0.5;
        v[6 + 1] = -1e4; // joint 1 passes its lower limit within the step
        limit_candidates(&model, &q, &v, &mut limits);
        assert_eq!(limits.len(), 2);
        assert!(limits[0].joint == 0 && limits[0].lower && limits[0].on);
        assert!(limits[1].joint == 1 && limits[1].lower && !limits[1].on);
    }
}
