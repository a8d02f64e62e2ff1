//! The foot workspace at stance height, computed from the model: where each foot can touch the
//! ground with the trunk held in its standing pose, its leg joints anywhere within their URDF
//! limits.
//!
//! For each joint `k` of the leg in turn, the other joints are sampled on a grid spanning their
//! limits, and for each grid point joint `k` is scanned over its range; every value where the
//! foot-sphere centre crosses its standing height is found by regula falsi. Solving each joint in
//! turn matters: the extremes lie where the leg only just reaches the ground, a tangency when
//! the knee is the joint solved (the grid then misses them by centimetres) but a plain crossing
//! when the hip is. The reach is the extreme of those on-plane footholds — lateral extent and
//! horizontal radius, relative to the standing centre of mass — each refined by a local zoom
//! around its best sample. `tests/limits.rs` checks that random joint samples find nothing
//! beyond it.

use super::geometry::StandingGeometry;
use super::LimitError;
use nalgebra::Vector3;
use rcf_dynamics::{JointType, Model, Se3};

/// Grid points over the joints not solved, in all (20 per joint for a three-joint leg).
const GRID_POINTS: usize = 400;
/// Samples of the solved joint's range in which crossings of the stance height are looked for.
const SCAN_POINTS: usize = 128;
/// Regula-falsi (Illinois) steps per crossing, at most.
const ROOT_STEPS: usize = 40;
/// Rounds of the local refinement of each extreme (the step halves each round).
const ZOOM_ROUNDS: usize = 12;

/// Where one foot can stand at stance height, relative to the standing centre of mass
/// (horizontal axes of [`StandingGeometry`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootReach {
    /// Smallest lateral coordinate (along the base y axis) of a reachable foothold \[m\].
    pub lateral_min: f64,
    /// Largest lateral coordinate of a reachable foothold \[m\].
    pub lateral_max: f64,
    /// Forward coordinate of the foothold of largest lateral coordinate \[m\].
    pub forward_at_lateral_max: f64,
    /// Largest horizontal distance of a reachable foothold from the centre of mass \[m\].
    pub radius_max: f64,
    /// Number of on-plane footholds found.
    pub footholds: usize,
}

/// A foot's reach and the on-plane footholds it was computed from.
#[derive(Debug, Clone, PartialEq)]
pub struct Workspace {
    /// The extremes.
    pub reach: FootReach,
    /// Every foothold found, `[forward, lateral]` from the standing centre of mass \[m\].
    pub footholds: Vec<[f64; 2]>,
}

/// A leg as a chain of one-DoF joints from the base to the foot frame.
struct Leg<'m> {
    /// World placement of the body the leg hangs from (the base, standing).
    root: Se3,
    joints: Vec<&'m rcf_dynamics::Joint>,
    /// Ranges swept per joint \[rad or m\].
    ranges: Vec<(f64, f64)>,
    /// The foot frame in the last joint's frame.
    foot: Se3,
}

impl Leg<'_> {
    /// Joint `i`'s frame in its parent's for value `qi`.
    fn joint(&self, i: usize, qi: f64) -> Se3 {
        let j = self.joints[i];
        j.placement.compose(&j.jtype.transform(&[qi]))
    }

    /// The foot as a function of joint `k` with the others at `q`: `(A, b)` with
    /// `foot(q_k) = A · M_k(q_k) · b` (`A` ends with joint `k`'s placement).
    fn split(&self, k: usize, q: &[f64]) -> (Se3, Vector3<f64>) {
        let mut a = self.root;
        for (i, &qi) in q.iter().enumerate().take(k) {
            a = a.compose(&self.joint(i, qi));
        }
        a = a.compose(&self.joints[k].placement);
        let mut b = self.foot.trans;
        for i in (k + 1..self.joints.len()).rev() {
            b = self.joint(i, q[i]).act_point(&b);
        }
        (a, b)
    }
}

/// The reach of the foot `foot_frame` of `model`, standing in configuration `q`: footholds at
/// the foot's standing height with the base fixed, every leg joint within its limits.
pub fn foot_reach(
    model: &Model,
    q: &[f64],
    geometry: &StandingGeometry,
    foot_frame: &str,
) -> Result<Workspace, LimitError> {
    let leg = leg_chain(model, q, foot_frame)?;
    let mut data = rcf_dynamics::Data::new(model);
    rcf_dynamics::forward_kinematics(model, &mut data, q)?;
    let standing = rcf_dynamics::frame_placement(model, &data, model.frame_id(foot_frame)?)?.trans;
    let height = geometry.up.dot(&standing);
    let n = leg.joints.len();
    let per_joint = if n == 1 { 1 } else { ((GRID_POINTS as f64).powf(1.0 / (n - 1) as f64).round() as usize).max(2) };
    let planes: Vec<Plane> = (0..n).map(|k| Plane::new(&leg, k, geometry.up, height)).collect();
    let mut acc = Extremes::new(geometry);
    let mut values = vec![0.0; n];
    for plane in &planes {
        for index in 0..per_joint.pow((n - 1) as u32) {
            let mut rest = index;
            for i in (0..n).filter(|&i| i != plane.solved) {
                values[i] = lerp(leg.ranges[i].0, leg.ranges[i].1, rest % per_joint, per_joint);
                rest /= per_joint;
            }
            acc.visit(plane, &values);
        }
    }
    let steps: Vec<f64> = leg.ranges.iter().map(|&(a, b)| (b - a) / (per_joint.max(2) - 1) as f64).collect();
    for objective in 0..3 {
        zoom(&planes, &mut acc, objective, &steps);
    }
    if acc.reach.footholds == 0 {
        return Err(LimitError::NoFoothold { foot: foot_frame.to_string() });
    }
    Ok(Workspace { reach: acc.reach, footholds: acc.footholds })
}

/// The stance plane with one joint of the leg solved for.
struct Plane<'l> {
    leg: &'l Leg<'l>,
    /// The joint solved for.
    solved: usize,
    up: Vector3<f64>,
    /// The foot-sphere centre's standing height \[m\].
    height: f64,
    /// The solved joint's scan: its values and motions.
    scan: Vec<(f64, Se3)>,
}

impl<'l> Plane<'l> {
    fn new(leg: &'l Leg<'l>, solved: usize, up: Vector3<f64>, height: f64) -> Self {
        let (lo, hi) = leg.ranges[solved];
        let jtype = leg.joints[solved].jtype;
        let scan = (0..SCAN_POINTS).map(|k| lerp(lo, hi, k, SCAN_POINTS)).map(|a| (a, jtype.transform(&[a]))).collect();
        Self { leg, solved, up, height, scan }
    }

    /// The footholds on the plane with the other joints at `q` (world positions): every value of
    /// the solved joint where the foot crosses its standing height.
    fn footholds(&self, q: &[f64], out: &mut Vec<Vector3<f64>>) {
        out.clear();
        let (a, b) = self.leg.split(self.solved, q);
        let jtype = self.leg.joints[self.solved].jtype;
        let foot = |m: &Se3| a.act_point(&m.act_point(&b));
        let h = |p: &Vector3<f64>| self.up.dot(p) - self.height;
        for w in self.scan.windows(2) {
            let (p0, p1) = (foot(&w[0].1), foot(&w[1].1));
            let (h0, h1) = (h(&p0), h(&p1));
            if h0 == 0.0 {
                out.push(p0);
            } else if h0 * h1 < 0.0 {
                let root = illinois(|x| h(&foot(&jtype.transform(&[x]))), (w[0].0, h0), (w[1].0, h1));
                out.push(foot(&jtype.transform(&[root])));
            }
        }
    }
}

/// A root of `f` in the bracket `(a, f(a))`, `(b, f(b))` of opposite signs (the Illinois
/// variant of regula falsi).
fn illinois(f: impl Fn(f64) -> f64, (mut a, mut fa): (f64, f64), (mut b, mut fb): (f64, f64)) -> f64 {
    for _ in 0..ROOT_STEPS {
        let c = b - fb * (b - a) / (fb - fa);
        let fc = f(c);
        if fc == 0.0 || (b - a).abs() < 1e-13 {
            return c;
        }
        if fc * fb < 0.0 {
            (a, fa) = (b, fb);
        } else {
            fa *= 0.5;
        }
        (b, fb) = (c, fc);
    }
    b
}

/// The footholds found so far, their extremes, and where the best one for each objective
/// (0: lateral max, 1: lateral min, 2: radius) was found: its plane and joint values.
struct Extremes<'g> {
    geometry: &'g StandingGeometry,
    reach: FootReach,
    footholds: Vec<[f64; 2]>,
    best: [(f64, usize, Vec<f64>); 3],
    scratch: Vec<Vector3<f64>>,
}

impl<'g> Extremes<'g> {
    fn new(geometry: &'g StandingGeometry) -> Self {
        let reach = FootReach {
            lateral_min: f64::INFINITY,
            lateral_max: f64::NEG_INFINITY,
            forward_at_lateral_max: f64::NAN,
            radius_max: 0.0,
            footholds: 0,
        };
        let none = || (f64::NEG_INFINITY, 0, Vec::new());
        Self { geometry, reach, footholds: Vec::new(), best: [none(), none(), none()], scratch: Vec::new() }
    }

    /// Records the footholds of `plane` with the other joints at `q`.
    fn visit(&mut self, plane: &Plane, q: &[f64]) {
        let mut points = std::mem::take(&mut self.scratch);
        plane.footholds(q, &mut points);
        for p in &points {
            let (x, y) = self.geometry.horizontal(p);
            self.footholds.push([x, y]);
            let r = &mut self.reach;
            r.footholds += 1;
            r.lateral_min = r.lateral_min.min(y);
            if y > r.lateral_max {
                r.lateral_max = y;
                r.forward_at_lateral_max = x;
            }
            r.radius_max = r.radius_max.max(x.hypot(y));
            for (best, value) in self.best.iter_mut().zip([y, -y, x.hypot(y)]) {
                if value > best.0 {
                    *best = (value, plane.solved, q.to_vec());
                }
            }
        }
        self.scratch = points;
    }
}

/// Refines one objective around its best sample, on the plane it was found on: [`ZOOM_ROUNDS`]
/// rounds of a 5-point pattern per joint not solved (±1, ±½, 0 steps), recentred on the best and
/// halved each round.
fn zoom(planes: &[Plane], acc: &mut Extremes, objective: usize, steps: &[f64]) {
    let (solved, mut q) = (acc.best[objective].1, acc.best[objective].2.clone());
    if q.is_empty() {
        return;
    }
    let plane = &planes[solved];
    let free: Vec<usize> = (0..steps.len()).filter(|&i| i != solved).collect();
    let mut step = steps.to_vec();
    for _ in 0..ZOOM_ROUNDS {
        let centre = acc.best[objective].2.clone();
        for index in 0..5usize.pow(free.len() as u32) {
            let mut rest = index;
            for &i in &free {
                let (lo, hi) = plane.leg.ranges[i];
                q[i] = (centre[i] + 0.5 * (rest % 5) as f64 * step[i] - step[i]).clamp(lo, hi);
                rest /= 5;
            }
            acc.visit(plane, &q);
        }
        step.iter_mut().for_each(|s| *s *= 0.5);
    }
}

/// The furthest point along the push (largest lateral coordinate) at forward coordinate 0 (the
/// centre of mass) on a segment between a foothold of `a` and one of `b`: where a diagonal
/// pair's centre of pressure can be without pitching the robot. `None` if no segment crosses.
/// Seen from a fixed end, the crossings of the other end's convex hull form an interval bounded
/// by crossings of its vertices, so only the two hulls' vertices are paired.
pub fn diagonal_crossing(a: &[[f64; 2]], b: &[[f64; 2]]) -> Option<f64> {
    let (a, b) = (convex_hull(a), convex_hull(b));
    let mut best: Option<f64> = None;
    for p in &a {
        for q in &b {
            if (p[0] >= 0.0) != (q[0] >= 0.0) {
                let y = p[1] + (q[1] - p[1]) * p[0] / (p[0] - q[0]);
                best = Some(best.map_or(y, |v| v.max(y)));
            }
        }
    }
    best
}

/// The vertices of the convex hull of `points` (Andrew's monotone chain; all of them if fewer
/// than three).
fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p = points.to_vec();
    p.sort_by(|u, v| u[0].total_cmp(&v[0]).then(u[1].total_cmp(&v[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross =
        |o: &[f64; 2], a: &[f64; 2], b: &[f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let chain = |pts: &mut dyn Iterator<Item = &[f64; 2]>| {
        let mut c: Vec<[f64; 2]> = Vec::new();
        for &pt in pts {
            while c.len() >= 2 && cross(&c[c.len() - 2], &c[c.len() - 1], &pt) <= 0.0 {
                c.pop();
            }
            c.push(pt);
        }
        c.pop();
        c
    };
    let mut hull = chain(&mut p.iter());
    hull.extend(chain(&mut p.iter().rev()));
    hull
}

/// Point `k` of `n` evenly spaced from `a` to `b` (both included).
fn lerp(a: f64, b: f64, k: usize, n: usize) -> f64 {
    if n < 2 {
        0.5 * (a + b)
    } else {
        a + (b - a) * k as f64 / (n - 1) as f64
    }
}

/// The joints from the base to `foot_frame`, with the ranges to sweep (the URDF limits;
/// `[−π, π]` for an unlimited revolute joint).
fn leg_chain<'m>(model: &'m Model, q: &[f64], foot_frame: &str) -> Result<Leg<'m>, LimitError> {
    let frame = &model.frames[model.frame_id(foot_frame)?];
    let parent = frame.parent.ok_or_else(|| LimitError::NoLeg { foot: foot_frame.to_string() })?;
    let chain: Vec<usize> = model.supports(parent).filter(|&j| model.joints[j].parent.is_some()).collect();
    let first = *chain.first().ok_or_else(|| LimitError::NoLeg { foot: foot_frame.to_string() })?;
    let mut data = rcf_dynamics::Data::new(model);
    rcf_dynamics::forward_kinematics(model, &mut data, q)?;
    let root = model.joints[first].parent.map(|p| data.world_x_joint[p]).unwrap_or_default();
    let mut joints = Vec::new();
    let mut ranges = Vec::new();
    for &j in &chain {
        let joint = &model.joints[j];
        let (lo, hi) = (joint.limits.lower, joint.limits.upper);
        let range = match joint.jtype {
            _ if lo.is_finite() && hi.is_finite() && lo <= hi => (lo, hi),
            JointType::Revolute { .. } => (-std::f64::consts::PI, std::f64::consts::PI),
            _ => return Err(LimitError::UnboundedJoint { joint: joint.name.clone() }),
        };
        joints.push(joint);
        ranges.push(range);
    }
    Ok(Leg { root, joints, ranges, foot: frame.placement })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hull_keeps_the_corners() {
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5], [0.2, 0.7]];
        let mut h = convex_hull(&pts);
        h.sort_by(|u, v| u[0].total_cmp(&v[0]).then(u[1].total_cmp(&v[1])));
        assert_eq!(h, vec![[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0]]);
    }

    #[test]
    fn the_diagonal_crossing_matches_all_pairs() {
        // A front foot's cloud and a hind foot's; the hull shortcut equals the brute force.
        let mut s = 7u64;
        let mut r = move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let front: Vec<[f64; 2]> = (0..300).map(|_| [0.1 + 0.6 * r(), 0.1 + 0.5 * r()]).collect();
        let hind: Vec<[f64; 2]> = (0..300).map(|_| [-0.7 + 0.6 * r(), -0.6 + 0.5 * r()]).collect();
        let mut brute = f64::NEG_INFINITY;
        for p in &front {
            for q in &hind {
                brute = brute.max(p[1] + (q[1] - p[1]) * p[0] / (p[0] - q[0]));
            }
        }
        let fast = diagonal_crossing(&front, &hind).unwrap();
        assert!((fast - brute).abs() < 1e-12, "{fast} vs {brute}");
        // A symmetric diagonal through the centre crosses it at the centre.
        assert!(diagonal_crossing(&[[0.4, 0.3]], &[[-0.4, -0.3]]).unwrap().abs() < 1e-15);
    }
}
