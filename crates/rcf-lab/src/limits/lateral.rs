//! The optimistic lateral model: the centre of mass as a linear inverted pendulum of constant
//! height over a centre of pressure that the stance feet bound, the footholds chosen at the
//! trot's touchdowns, the ground force inside the friction cone.
//!
//! Along the push (`y`, from the standing centre of mass), with the push `F` at height `h` above
//! the centre of mass and zero rate of change of the centroidal angular momentum, moment balance
//! about the centre of mass gives the ground's lateral force for a centre of pressure `p`:
//!
//! `f_y = m ω² (c − p) + h F / z_0`,  `m c̈ = F + f_y`,  `ω² = g / z_0`,  `|f_y| ≤ μ m g`.
//!
//! `p` lies between the stance feet still usable: a foot is lost once the centre of mass has
//! passed it by more than its reach (`y_j − c < lateral_min`; the leading side is not checked).
//! The best policy is then the greedy one, which [`LateralModel::simulate`] runs: every landing
//! foot as far along the push as it reaches (`y_j = c + lateral_max`), the centre of pressure at
//! the furthest usable foot, cut by friction. The deceleration the feet allow depends only on how
//! far the centre of mass has travelled since each of them landed, and shrinks with it; the
//! greedy policy brakes hardest at every instant, so it has the smallest velocity and the
//! smallest travel at every later instant (a comparison argument), hence the most deceleration
//! left, and it keeps every foot longest. The flywheel credit is the centre of mass starting
//! `flywheel_credit` back from the standing footholds, at rest.

use super::trot::{Stance, TrotSchedule};
use super::LimitError;

/// Integration step of the pendulum \[s\] (the regime and the bound are held over a step; the
/// pendulum is integrated exactly within it).
const DT: f64 = 1e-3;
/// Time after the push within which the lateral velocity must reach zero \[s\]. Recovery near
/// the limit can be slow (the capture point near the edge of the support), so this is long; a
/// state that is not captured leaves its support exponentially, with time constant `1/ω`.
pub const CAPTURE_HORIZON: f64 = 10.0;

/// A foot's reachable lateral interval relative to the centre of mass \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Smallest lateral coordinate.
    pub min: f64,
    /// Largest lateral coordinate (along the push).
    pub max: f64,
}

/// Everything the lateral model reads (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct LateralModel {
    /// Mass \[kg\].
    pub mass: f64,
    /// Gravity \[m/s²\].
    pub gravity: f64,
    /// Centre-of-mass height `z_0` \[m\].
    pub com_height: f64,
    /// Friction coefficient `μ`.
    pub friction: f64,
    /// Height of the push point above the centre of mass \[m\].
    pub push_height: f64,
    /// Capture-point credit for the whole-body angular momentum \[m\] (see
    /// [`super::PhysicalLimits::flywheel_credit_m`]).
    pub flywheel_credit: f64,
    /// Each foot's reachable lateral interval relative to the centre of mass (paper leg order).
    pub reach: [Interval; 4],
    /// Each foot's lateral coordinate in the standing pose, relative to the centre of mass: the
    /// footholds of the pair that stands when the push begins.
    pub standing: [f64; 4],
    /// The trot.
    pub schedule: TrotSchedule,
    /// Push duration \[s\].
    pub push_duration: f64,
}

/// How a run of the lateral model ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// The lateral velocity came back to zero after the push.
    Recovered,
    /// No stance foot was within reach of the centre of mass.
    LostSupport,
    /// Still moving along the push at the end of [`CAPTURE_HORIZON`].
    Horizon,
}

/// A run of the lateral model under the best policy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// How it ended.
    pub end: End,
    /// When, from the push start \[s\].
    pub time: f64,
    /// Largest lateral speed along the push \[m/s\].
    pub peak_speed: f64,
    /// Lateral displacement of the centre of mass at the end \[m\].
    pub travel: f64,
    /// Longest step: distance between successive footholds of one foot \[m\].
    pub longest_step: f64,
}

/// The pendulum's state.
#[derive(Debug, Clone, Copy)]
struct State {
    c: f64,
    v: f64,
}

impl LateralModel {
    /// `ω = √(g / z_0)` \[rad/s\].
    pub fn omega(&self) -> f64 {
        (self.gravity / self.com_height).sqrt()
    }

    /// Whether a push of `force` newtons along +y for [`Self::push_duration`], starting when pair
    /// `first` lifts off, is recovered: under the best foothold and centre-of-pressure policy the
    /// lateral velocity comes back to zero after the push ends, within [`CAPTURE_HORIZON`], with a
    /// stance foot within reach at every instant.
    pub fn recovers(&self, force: f64, first: usize) -> bool {
        self.simulate(force, first).end == End::Recovered
    }

    /// The best policy's run under a push of `force` newtons starting when pair `first` lifts off.
    pub fn simulate(&self, force: f64, first: usize) -> Outcome {
        let until = self.push_duration + CAPTURE_HORIZON;
        let stances = self.schedule.stances(first, until);
        let mut events: Vec<f64> = stances.iter().flat_map(|s| [s.touchdown, s.liftoff]).filter(|&t| t > 0.0).collect();
        events.push(self.push_duration);
        events.push(until);
        events.sort_by(f64::total_cmp);
        let mut footholds: Vec<Option<[f64; 2]>> = vec![None; stances.len()];
        let mut x = State { c: -self.flywheel_credit, v: 0.0 };
        let mut out = Outcome { end: End::Horizon, time: until, peak_speed: 0.0, travel: 0.0, longest_step: 0.0 };
        let mut t = 0.0;
        for &t_next in &events {
            out.longest_step = out.longest_step.max(self.place_landing_feet(&stances, &mut footholds, t, x.c));
            let feet = self.stance_feet(&stances, &footholds, 0.5 * (t + t_next));
            let n = ((t_next - t) / DT).ceil().max(0.0) as usize;
            let push = if t < self.push_duration { force } else { 0.0 };
            for k in 0..n {
                let h = (t_next - t) / n as f64;
                let now = t + (k + 1) as f64 * h;
                // At constant height the weight needs a foot at every instant: none within reach
                // is a fall.
                let Some(bound) = pressure_bound(&feet, x.c) else {
                    return Outcome { end: End::LostSupport, time: now - h, travel: x.c, ..out };
                };
                x = self.step(x, push, bound, h);
                out.peak_speed = out.peak_speed.max(x.v);
                if now >= self.push_duration - 1e-12 && x.v <= 0.0 {
                    return Outcome { end: End::Recovered, time: now, travel: x.c, ..out };
                }
            }
            t = t_next;
        }
        Outcome { travel: x.c, ..out }
    }

    /// Chooses the footholds of the stances that land at time `t` (centre of mass at `c`): as far
    /// along the push as each foot reaches. Stances that stood before the push keep the standing
    /// footholds. Returns the longest step taken (from a foot's previous foothold) \[m\].
    fn place_landing_feet(&self, stances: &[Stance], footholds: &mut [Option<[f64; 2]>], t: f64, c: f64) -> f64 {
        let mut previous: [Option<f64>; 4] = [None; 4];
        let mut longest = 0.0f64;
        for (s, f) in stances.iter().zip(footholds.iter_mut()) {
            let feet = self.schedule.pairs[s.pair];
            if f.is_none() && s.touchdown <= t + 1e-12 {
                *f = Some(if s.touchdown < 0.0 {
                    feet.map(|j| self.standing[j])
                } else {
                    let y = feet.map(|j| c + self.reach[j].max);
                    for (k, &j) in feet.iter().enumerate() {
                        longest = longest.max(previous[j].map_or(0.0, |p| (y[k] - p).abs()));
                    }
                    y
                });
            }
            if let Some(y) = f {
                for (k, &j) in feet.iter().enumerate() {
                    previous[j] = Some(y[k]);
                }
            }
        }
        longest
    }

    /// The feet standing at time `t` (between two events): their footholds and reaches.
    fn stance_feet(&self, stances: &[Stance], footholds: &[Option<[f64; 2]>], t: f64) -> Vec<(f64, Interval)> {
        let mut feet = Vec::new();
        for (s, f) in stances.iter().zip(footholds) {
            if let (Some(y), true) = (f, s.touchdown <= t && t < s.liftoff) {
                feet.extend(y.iter().zip(&self.schedule.pairs[s.pair]).map(|(&yj, &j)| (yj, self.reach[j])));
            }
        }
        feet
    }

    /// One step of length `h` with the push `push` and the centre of pressure at `p`, the
    /// furthest usable foot (friction-limited: the ground force on the cone, constant
    /// acceleration; kinematically limited: the pendulum about `p`, exact).
    fn step(&self, x: State, push: f64, p: f64, h: f64) -> State {
        let (m, w) = (self.mass, self.omega());
        let cone = self.friction * m * self.gravity;
        let moment = self.push_height * push / self.com_height;
        let f_kin = m * w * w * (x.c - p) + moment;
        if f_kin.abs() <= cone {
            // c̈ = ω² (c − p_eff): the pendulum about the push-shifted centre of pressure.
            let p_eff = p - (push + moment) / (m * w * w);
            let (sh, ch) = ((w * h).sinh(), (w * h).cosh());
            let d = x.c - p_eff;
            State { c: p_eff + d * ch + x.v / w * sh, v: d * w * sh + x.v * ch }
        } else {
            // On the cone's edge; past the furthest foot the cone's edge is credited (the feet
            // would slide and the trunk tip over).
            let a = (push + f_kin.clamp(-cone, cone)) / m;
            State { c: x.c + x.v * h + 0.5 * a * h * h, v: x.v + a * h }
        }
    }

    /// The largest push (N) recovered when pair `first` lifts off at the push start, by
    /// bisection to 0.01 N. An error if even a push of 10⁶ N is recovered.
    pub fn largest_push(&self, first: usize) -> Result<f64, LimitError> {
        let mut hi = (self.friction * self.mass * self.gravity).max(1.0);
        while self.recovers(hi, first) {
            hi *= 2.0;
            if hi > 1e6 {
                return Err(LimitError::Unbounded { what: "lateral push" });
            }
        }
        let mut lo = 0.0;
        while hi - lo > 0.01 {
            let mid = 0.5 * (lo + hi);
            if self.recovers(mid, first) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(lo)
    }
}

/// The furthest centre of pressure along the push: the furthest stance foot that the centre of
/// mass at `c` has not passed by more than the foot's reach (`None`: no foot can bear load).
fn pressure_bound(feet: &[(f64, Interval)], c: f64) -> Option<f64> {
    feet.iter().filter(|(y, r)| y - c >= r.min).map(|&(y, _)| y).reduce(f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pendulum on one fixed foothold at `p` (the stance that stood before the push lasts past
    /// the horizon, no other foot lands), friction unlimited.
    fn one_foothold(p: f64) -> LateralModel {
        let wide = Interval { min: -100.0, max: 100.0 };
        LateralModel {
            mass: 80.0,
            gravity: 9.81,
            com_height: 0.6,
            friction: 1e3,
            push_height: 0.0,
            flywheel_credit: 0.0,
            reach: [wide; 4],
            standing: [p, -p, p, -p],
            // Period 100 s, D_f 0.6: the pair standing at the push start lifts off at 50 s, the
            // other lands at 40 s, after the horizon.
            schedule: TrotSchedule::new(0.01, 0.6).unwrap(),
            push_duration: 1.0,
        }
    }

    /// On one foothold `p` ahead, the capture point `ξ = c + ċ/ω` must end the push inside it:
    /// with `p` held at the foot, `ξ − p + F/(mω²)` grows as `e^{ωt}` from `F/(mω²) − p`, so
    /// `F* = m g p / z_0 / (1 − e^{−ω D})`.
    #[test]
    fn one_foothold_matches_the_capture_point_by_hand() {
        let model = one_foothold(0.2);
        let w = model.omega();
        let expected = model.mass * model.gravity * 0.2 / model.com_height / (1.0 - (-w).exp());
        let got = model.largest_push(0).unwrap();
        assert!((got - expected).abs() / expected < 2e-3, "{got} vs {expected} N");
    }

    #[test]
    fn the_push_height_adds_its_moment() {
        // A push h above the centre of mass acts on the pendulum as F (1 + h / z_0).
        let low = one_foothold(0.2);
        let high = LateralModel { push_height: 0.06, ..low.clone() };
        let (a, b) = (low.largest_push(0).unwrap(), high.largest_push(0).unwrap());
        assert!((b * (1.0 + 0.06 / 0.6) - a).abs() / a < 2e-3, "{a} vs {b}");
    }

    #[test]
    fn friction_caps_the_push_it_can_stop_on_the_spot() {
        // A very wide foothold with μ = 0.3: the push is held only while friction bounds it...
        let mut m = one_foothold(5.0);
        m.friction = 0.3;
        let f = m.largest_push(0).unwrap();
        // ... yet, with the foot 5 m ahead, it can overshoot μ m g during 1 s and still stop.
        assert!(f > 0.3 * m.mass * m.gravity, "{f}");
        m.friction = 0.6;
        assert!(m.largest_push(0).unwrap() > f);
    }

    /// HyQ-like numbers: a trot at 1.6 Hz, D_f 0.55, feet reaching 0.69 m along the push and
    /// 0.08 m across the midline, μ = 0.8.
    fn trot_like() -> LateralModel {
        let (left, right) = (Interval { min: -0.08, max: 0.69 }, Interval { min: -0.72, max: 0.05 });
        LateralModel {
            mass: 86.8,
            gravity: 9.81,
            com_height: 0.554,
            friction: 0.8,
            push_height: 0.045,
            flywheel_credit: 0.067,
            reach: [left, right, left, right],
            standing: [0.33, -0.33, 0.33, -0.33],
            schedule: TrotSchedule::new(1.604, 0.55).unwrap(),
            push_duration: 1.0,
        }
    }

    #[test]
    fn the_limit_grows_with_reach() {
        let base = trot_like();
        let mut last = 0.0;
        for scale in [0.6, 0.8, 1.0, 1.2, 1.5] {
            let mut m = base.clone();
            m.reach = m.reach.map(|r| Interval { min: r.min * scale, max: r.max * scale });
            let f = m.largest_push(0).unwrap();
            assert!(f > last, "reach × {scale}: {f} N, not above {last} N");
            last = f;
        }
    }

    #[test]
    fn recovery_is_monotone_in_the_push() {
        // Every push below the limit is recovered, every push above it is not (10 N steps): the
        // bisection's premise.
        let m = trot_like();
        let limit = m.largest_push(1).unwrap();
        for k in 0..120 {
            let f = 10.0 * k as f64;
            assert_eq!(m.recovers(f, 1), f <= limit, "{f} N (limit {limit} N)");
        }
    }

    #[test]
    fn beyond_the_limit_the_support_is_lost() {
        let m = trot_like();
        let limit = m.largest_push(0).unwrap();
        let at = m.simulate(limit, 0);
        assert_eq!(at.end, End::Recovered);
        assert!(at.time > m.push_duration && at.travel > 0.0 && at.peak_speed > 0.0, "{at:?}");
        let above = m.simulate(1.01 * limit, 0);
        assert_eq!(above.end, End::LostSupport, "{above:?}");
    }
}
