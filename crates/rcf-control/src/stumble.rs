//! Side strikes of a swing foot and the stumble reflex, beyond the paper.
//!
//! DEVIATION (beyond the paper, docs/paper-map.md Sec. III-A): the paper recognises a touchdown
//! from the foot's load alone. A swing foot that hits the *side* of an obstacle (a riser taller
//! than the swing's apex, a box's face) is loaded too, but mostly horizontally and against the
//! swing's motion; taken as a touchdown, the stance starts on the obstacle's edge or face and the
//! foot slides off (measured on the 15 cm step: every run stuck at the riser). Here:
//!
//! 1. [`is_side_strike`] and a tracking check: a swing foot that lags its target along its step
//!    direction by more than `min_lag` (encoders) and whose estimated ground force (from the joint torques,
//!    [`crate::touchdown::foot_force_from_torques`]) pushes it back against its step direction
//!    by more than the touchdown threshold and by more than `side_ratio` times its vertical part
//!    (with `side_ratio` ≥ the friction coefficient, a landing on level ground, whose friction is
//!    at most μ times its load, never qualifies) is *not* a touchdown. A foot that moves *backward
//!    over the ground* faster than [`StumbleParams::max_recoil`] is not pressed against a face
//!    ([`recedes_from_a_face`]): a face can stop a foot and make it rebound a little, not throw it
//!    back; such a foot is being flung by its own leg (a lift-off whose feed-forward saturates the
//!    joints), and the torque-based force estimate then reads the leg's own acceleration;
//! 2. [`StumbleReflex`]: on such a strike (lasting `confirm_time`) the swing foot's task-space
//!    target is held `retract` behind where it was and raised by `raise`, then the backward part
//!    is released and the foot continues forward over the obstacle — the stumble (or elevator) reflex of animals, used on legged
//!    robots (e.g. HyQ's step reflex, Focchi et al.). The offset is added to the CPG's primitive
//!    before the output filter (Eq. 7) and follows its target through a critically damped
//!    second-order filter, so the foot target's position and velocity stay continuous. It goes
//!    back to zero in stance.

use nalgebra::Vector3;

/// Stumble-reflex parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StumbleParams {
    /// Detect side strikes and react to them (default on; off: the paper's touchdown detection).
    pub enabled: bool,
    /// A loaded swing foot is struck from the side when the backward part of its ground force is
    /// more than this times the vertical part (default 1.0: the force leans back more than 45°;
    /// at least the contact's friction coefficient, 0.8 in rcf-sim, so that the friction of a
    /// landing on level ground is never taken for a strike).
    pub side_ratio: f64,
    /// A foot pushed back is struck only if it also lags its target along the step direction by
    /// more than this \[m\] (default 0.02: a foot blocked by a face falls behind its target
    /// within a few milliseconds, by 5–10 cm in the traces; a free swing tracks its target within
    /// millimetres, while its force estimate can read ±200 N from the trunk's accelerations on a
    /// step down).
    pub min_lag: f64,
    /// How long a strike must last before the reflex answers it \[s\] (default 0.005: the
    /// estimate of a swing leg's force reads its own accelerations for a few milliseconds when
    /// it starts or stops quickly — measured, a single-sample rule fired in the air). A single
    /// sample is enough to refuse a touchdown.
    pub confirm_time: f64,
    /// How far behind its target at the strike the reflex holds the foot \[m\] (default 0.04).
    pub retract: f64,
    /// How far it raises the foot above the swing's path \[m\] (default 0.10: the apex of a
    /// 12 cm swing then clears a 20 cm obstacle).
    pub raise: f64,
    /// How long the foot is held back before it continues forward \[s\] (default 0.06).
    pub retract_time: f64,
    /// A swing foot moving backward over the ground (along its step direction, from the
    /// encoders and the trunk's estimated velocity) faster than this \[m/s\] is not struck, whatever
    /// its force estimate reads (default 0.3). A foot blocked by a face moves with the ground:
    /// rcf-sim's contact returns about 6 % of an impact's speed (damping ratio 0.67), and the
    /// velocity estimate errs by a few cm/s; the false strikes this rule removes were feet flung
    /// backward at 1.0–2.9 m/s just after lift-off (ANYmal C walking with push recovery, whose
    /// capture offsets step at lift-off and saturate the light leg's joints: 25 false strikes in 9
    /// s and a fall after a 100 N push, none and no fall with the rule; docs/paper-map.md).
    pub max_recoil: f64,
    /// Natural frequency of the offset's critically damped filter \[rad/s\] (default 60: 90 % of
    /// a change in 65 ms, a quarter of the trot's swing).
    pub omega: f64,
}

impl Default for StumbleParams {
    fn default() -> Self {
        Self {
            enabled: true,
            side_ratio: 1.0,
            min_lag: 0.02,
            confirm_time: 0.005,
            retract: 0.04,
            raise: 0.10,
            retract_time: 0.06,
            max_recoil: 0.3,
            omega: 60.0,
        }
    }
}

/// A swing foot's estimated ground force `force` (horizontal frame) \[N\] strikes it from the side
/// (module docs): pushed back against the unit step direction `dir` (horizontal; zero when the
/// foot does not travel) by more than `threshold` and more than `side_ratio` times the vertical
/// force.
pub fn is_side_strike(force: &Vector3<f64>, dir: &Vector3<f64>, threshold: f64, side_ratio: f64) -> bool {
    let back = -(force.x * dir.x + force.y * dir.y);
    back > threshold && force.z.abs() < side_ratio * back
}

/// A swing foot whose velocity over the ground `v_ground` \[m/s\] (horizontal frame) points back
/// along the unit step direction `dir` faster than `max_recoil` \[m/s\] recedes from anything in
/// front of it: it cannot be pressed against a face (module docs). Never with no step direction.
pub fn recedes_from_a_face(v_ground: &Vector3<f64>, dir: &Vector3<f64>, max_recoil: f64) -> bool {
    v_ground.x * dir.x + v_ground.y * dir.y < -max_recoil
}

/// What the reflex of one leg reads each tick (horizontal frame, relative to the leg's ellipse
/// origin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReflexInput {
    /// The leg's unit step direction (zero when it does not travel).
    pub dir: Vector3<f64>,
    /// The leg is in stance (last tick).
    pub stance: bool,
    /// Its foot was struck from the side for the confirmation window (last tick).
    pub strike: bool,
    /// The output filter's foot target \[m\].
    pub foot: Vector3<f64>,
    /// The primitive before the reflex's offset \[m\].
    pub primitive: Vector3<f64>,
    /// Its rate \[m/s\].
    pub primitive_rate: Vector3<f64>,
}

/// One leg's reflex: the offset added to the swing foot's primitive (horizontal frame).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StumbleReflex {
    /// Offset \[m\].
    pub offset: Vector3<f64>,
    /// Its rate \[m/s\].
    pub rate: Vector3<f64>,
    /// Where the foot is held back during the retraction: `retract` behind the foot target at the
    /// strike (relative to the ellipse origin; its height unused) \[m\].
    hold: Vector3<f64>,
    /// Time since the last strike of this swing \[s\]; `None` when the reflex is not engaged.
    since_strike: Option<f64>,
}

impl StumbleReflex {
    /// Not engaged and at rest at zero: the primitive passes unchanged.
    pub fn is_idle(&self) -> bool {
        self.since_strike.is_none() && self.offset == Vector3::zeros() && self.rate == Vector3::zeros()
    }

    /// Advances the reflex by `dt` (module docs) and returns the change of the offset's height
    /// over the tick \[m\]. In stance the offset returns to zero. In swing the first strike holds the foot `retract` behind where its target was,
    /// against the primitive's forward motion, for `retract_time`, and raises it `raise` above the
    /// primitive; then the foot continues forward with the primitive, still raised, until its
    /// stance.
    pub fn update(&mut self, p: &StumbleParams, dt: f64, input: &ReflexInput) -> f64 {
        if input.stance {
            self.since_strike = None;
        } else if input.strike && self.since_strike.is_none() {
            self.hold = input.foot - input.dir * p.retract;
            self.since_strike = Some(0.0);
        } else if let Some(t) = self.since_strike.as_mut() {
            *t += dt;
        }
        let z = self.offset.z;
        let holding = self.since_strike.is_some_and(|t| t < p.retract_time);
        let raise = if self.since_strike.is_some() { p.raise } else { 0.0 };
        // Critically damped, ẍ = ω² (target − x) − 2 ω ẋ (semi-implicit Euler): the height and,
        // after the hold, the horizontal offset toward their targets relative to the primitive;
        // while holding, the foot target itself (primitive plus offset) toward the hold point,
        // so that it stops from the primitive's speed instead of lagging it.
        let (w2, w) = (p.omega * p.omega, 2.0 * p.omega);
        let mut acc = Vector3::new(-self.offset.x, -self.offset.y, raise - self.offset.z) * w2 - self.rate * w;
        if holding {
            for k in 0..2 {
                let (pos, vel) = (input.primitive[k] + self.offset[k], input.primitive_rate[k] + self.rate[k]);
                acc[k] = (self.hold[k] - pos) * w2 - vel * w;
            }
        }
        self.rate += acc * dt;
        self.offset += self.rate * dt;
        self.offset.z - z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_force_leaning_back_against_the_step_is_a_strike_and_a_landing_is_not() {
        let (dir, th, ratio) = (Vector3::x(), 50.0, 1.0);
        // A riser's face: pushed straight back, a little friction up.
        assert!(is_side_strike(&Vector3::new(-200.0, 0.0, 40.0), &dir, th, ratio));
        // A landing on level ground that slides forward: friction at μ = 0.8 of the load.
        assert!(!is_side_strike(&Vector3::new(-160.0, 0.0, 200.0), &dir, th, ratio));
        // The lift-off transient of a fast swing: a "pull" no contact can give.
        assert!(!is_side_strike(&Vector3::new(-200.0, 0.0, -476.0), &dir, th, ratio));
        // A push forward (a foot struck from behind) and a small backward force are no strikes.
        assert!(!is_side_strike(&Vector3::new(200.0, 0.0, 10.0), &dir, th, ratio));
        assert!(!is_side_strike(&Vector3::new(-40.0, 0.0, 0.0), &dir, th, ratio));
        // Sideways steps: backward along the step direction, whatever the axes.
        let side = Vector3::y();
        assert!(is_side_strike(&Vector3::new(0.0, -120.0, 20.0), &side, th, ratio));
        assert!(!is_side_strike(&Vector3::new(-120.0, 0.0, 20.0), &side, th, ratio));
        // No step direction (stepping in place): never.
        assert!(!is_side_strike(&Vector3::new(-500.0, 0.0, 0.0), &Vector3::zeros(), th, ratio));
    }

    #[test]
    fn a_foot_flung_backward_is_not_against_a_face_and_a_blocked_one_may_be() {
        let dir = Vector3::x();
        // Flung back over the ground just after lift-off (measured: −1.0 to −2.9 m/s).
        assert!(recedes_from_a_face(&Vector3::new(-2.1, 0.3, 1.3), &dir, 0.3));
        // Blocked by a riser: moving with the ground, or rebounding a little.
        assert!(!recedes_from_a_face(&Vector3::new(0.0, 0.0, 0.2), &dir, 0.3));
        assert!(!recedes_from_a_face(&Vector3::new(-0.1, 0.0, 0.0), &dir, 0.3));
        // A free swing moves forward.
        assert!(!recedes_from_a_face(&Vector3::new(1.2, 0.0, 0.5), &dir, 0.3));
        // Sideways steps: along the step direction only; no step direction: never.
        assert!(recedes_from_a_face(&Vector3::new(0.0, -1.0, 0.0), &Vector3::y(), 0.3));
        assert!(!recedes_from_a_face(&Vector3::new(-1.0, 0.0, 0.0), &Vector3::y(), 0.3));
        assert!(!recedes_from_a_face(&Vector3::new(-5.0, 0.0, 0.0), &Vector3::zeros(), 0.3));
    }

    #[test]
    fn the_reflex_holds_back_raises_continues_and_returns_smoothly_in_stance() {
        let (p, dt) = (StumbleParams::default(), 0.001);
        // A primitive moving forward at 0.5 m/s; the foot on it.
        let at = |k: usize, stance: bool, strike: bool| {
            let x = 0.5 * k as f64 * dt;
            let (foot, rate) = (Vector3::new(x, 0.0, 0.1), Vector3::new(0.5, 0.0, 0.0));
            ReflexInput { dir: Vector3::x(), stance, strike, foot, primitive: foot, primitive_rate: rate }
        };
        let mut r = StumbleReflex::default();
        assert_eq!(r.update(&p, dt, &at(0, false, false)), 0.0, "idle without a strike");
        assert!(r.is_idle());
        r.update(&p, dt, &at(0, false, true));
        let mut last = r;
        let mut most_back = f64::INFINITY;
        for k in 1..300 {
            // The strike goes on for a while: it does not restart the retraction.
            let input = at(k, false, k < 20);
            r.update(&p, dt, &input);
            // Continuous: no step in the offset or its rate (the rate changes by at most
            // (ω² |(retract, raise)| + 2 ω v) dt ≈ 0.45 m/s per tick, at the strike).
            assert!((r.offset - last.offset).norm() < 0.01 && (r.rate - last.rate).norm() < 0.5, "tick {k}");
            most_back = most_back.min(input.primitive.x + r.offset.x);
            last = r;
        }
        assert!(most_back < -0.5 * p.retract, "held back behind the strike: {most_back}");
        assert!(r.offset.x.abs() < 1e-3 && (r.offset.z - p.raise).abs() < 1e-3, "forward again, raised: {r:?}");
        let mut dz = 0.0;
        for k in 300..600 {
            dz += r.update(&p, dt, &at(k, true, false));
        }
        assert!(r.offset.norm() < 1e-3 && (dz + p.raise).abs() < 1e-3, "back to zero in stance: {r:?}");
    }
}
