//! Kinematic adjustment, Sec. III-B: foot targets from the horizontal frame to the base frame
//! using the measured trunk roll `φ` and pitch `θ` and their rates.
//!
//! `X^b = R_b^hᵀ (X^h − X_b^h)` with `R_b^h = R_y(θ) R_x(φ)` (the horizontal frame has the trunk's
//! yaw, so yaw does not appear). The floating horizontal frame is attached at the trunk origin, so
//! `X_b^h = 0`. Velocities and accelerations add the `Ṙᵀ` and `R̈ᵀ` terms.
//!
//! DEVIATION (docs/paper-map.md, Sec. III-B): the paper maps every foot with the current attitude.
//! Here a *swing* foot does (its ellipse origin must lie near the ground when it lands, the
//! block's stated purpose), but a *stance* foot is mapped as if the trunk had the attitude the
//! trunk controller asks for (level, or parallel to the estimated ground plane) ([`LegAttitude`]).
//! A planted foot mapped with the current attitude makes its joint PD follow the trunk's rotation
//! instead of resisting it, and in a trot the trunk controller cannot replace that stiffness: two
//! point feet exert no moment about the line through them. So that no target jumps, each phase
//! blends from the attitude the last one ended with, over the first half of the phase
//! ([`liftoff_blend`]): after lift-off toward the measured attitude, after touchdown toward the
//! desired one.
use nalgebra::{Matrix3, Vector3};

/// Roll/pitch attitude and rates used by the adjustment.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Attitude {
    /// Roll φ \[rad\].
    pub roll: f64,
    /// Pitch θ \[rad\].
    pub pitch: f64,
    /// Roll rate φ̇ \[rad/s\].
    pub roll_rate: f64,
    /// Pitch rate θ̇ \[rad/s\].
    pub pitch_rate: f64,
    /// Roll acceleration φ̈ \[rad/s²\] (zero when not estimated).
    pub roll_acc: f64,
    /// Pitch acceleration θ̈ \[rad/s²\].
    pub pitch_acc: f64,
}

/// `R_x(a)`, its first and second derivatives with respect to `a`.
fn rx(a: f64) -> [Matrix3<f64>; 3] {
    let (s, c) = a.sin_cos();
    [
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
        Matrix3::new(0.0, 0.0, 0.0, 0.0, -s, -c, 0.0, c, -s),
        Matrix3::new(0.0, 0.0, 0.0, 0.0, -c, s, 0.0, -s, -c),
    ]
}
/// `R_y(a)`, its first and second derivatives with respect to `a`.
fn ry(a: f64) -> [Matrix3<f64>; 3] {
    let (s, c) = a.sin_cos();
    [
        Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
        Matrix3::new(-s, 0.0, c, 0.0, 0.0, 0.0, -c, 0.0, -s),
        Matrix3::new(-c, 0.0, -s, 0.0, 0.0, 0.0, s, 0.0, -c),
    ]
}

/// `R_b^h` and its first two time derivatives for attitude `a` scaled by `k` ∈ \[0, 1\].
pub fn rotation_and_rates(a: &Attitude, k: f64) -> [Matrix3<f64>; 3] {
    let (phi, th) = (k * a.roll, k * a.pitch);
    let (dphi, dth) = (k * a.roll_rate, k * a.pitch_rate);
    let (ddphi, ddth) = (k * a.roll_acc, k * a.pitch_acc);
    let [x, x1, x2] = rx(phi);
    let [y, y1, y2] = ry(th);
    let r = y * x;
    let rd = y1 * x * dth + y * x1 * dphi;
    let rdd = y2 * x * dth * dth + y1 * x * ddth + y1 * x1 * (2.0 * dth * dphi) + y * x2 * dphi * dphi + y * x1 * ddphi;
    [r, rd, rdd]
}

/// A world-frame vector `v` in the horizontal frame of a trunk with orientation `r` (base → world):
/// turned about the vertical by the trunk's heading, `R`'s first column projected on the ground.
pub fn world_to_horizontal(r: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = r[(1, 0)].atan2(r[(0, 0)]).sin_cos();
    Vector3::new(c * v.x + s * v.y, -s * v.x + c * v.y, v.z)
}

/// Maps a foot target (position, velocity, acceleration in the horizontal frame, relative to the
/// trunk origin) into the base frame. `k` scales the compensated angles (1 = the paper's full
/// compensation; the lab used 0.75). With `k = 0` the base frame is taken as horizontal (KA off).
pub fn horizontal_to_base(
    a: &Attitude,
    k: f64,
    x_h: &Vector3<f64>,
    xd_h: &Vector3<f64>,
    xdd_h: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let [r, rd, rdd] = rotation_and_rates(a, k);
    let (rt, rdt, rddt) = (r.transpose(), rd.transpose(), rdd.transpose());
    // X^b = Rᵀ X^h;  Ẋ^b = Rᵀ Ẋ^h + Ṙᵀ X^h;  Ẍ^b = Rᵀ Ẍ^h + 2 Ṙᵀ Ẋ^h + R̈ᵀ X^h.
    (rt * x_h, rt * xd_h + rdt * x_h, rt * xdd_h + rdt * xd_h * 2.0 + rddt * x_h)
}

/// The same attitude without rates: what a stance leg holds.
pub fn held(a: &Attitude) -> Attitude {
    Attitude { roll: a.roll, pitch: a.pitch, ..Attitude::default() }
}

/// The blend weight `s` ∈ \[0, 1\] and its first two time derivatives at `t` \[s\] into a phase
/// for a blend lasting `duration` \[s\]: the smoothstep `s = 3u² − 2u³`, `u = t / duration`
/// (zero slope at both ends). A non-positive `duration` gives `s = 1` at once.
pub fn liftoff_blend(t: f64, duration: f64) -> [f64; 3] {
    if duration <= 0.0 || t >= duration {
        return [1.0, 0.0, 0.0];
    }
    let u = (t / duration).max(0.0);
    [u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u) / duration, (6.0 - 12.0 * u) / (duration * duration)]
}

/// An attitude blended from `held` (at a phase's start) toward `measured` (the phase's target) by `[s, ṡ, s̈]` of [`liftoff_blend`]. The angle is
/// `a = a_h + s (a_m − a_h)`, so `ȧ = s ȧ_m + ṡ (a_m − a_h)` and
/// `ä = s ä_m + 2 ṡ ȧ_m + s̈ (a_m − a_h)` (`a_h` is constant).
pub fn blend(held: &Attitude, measured: &Attitude, [s, sd, sdd]: [f64; 3]) -> Attitude {
    if [s, sd, sdd] == [1.0, 0.0, 0.0] {
        return *measured; // the blend is over: exactly the paper's adjustment
    }
    let mix = |h: f64, m: f64, md: f64, mdd: f64| {
        let d = m - h;
        (h + s * d, s * md + sd * d, s * mdd + 2.0 * sd * md + sdd * d)
    };
    let (roll, roll_rate, roll_acc) = mix(held.roll, measured.roll, measured.roll_rate, measured.roll_acc);
    let (pitch, pitch_rate, pitch_acc) = mix(held.pitch, measured.pitch, measured.pitch_rate, measured.pitch_acc);
    Attitude { roll, pitch, roll_rate, pitch_rate, roll_acc, pitch_acc }
}

/// Per leg, the attitude its targets were mapped with when its current phase (swing or stance)
/// began (see the module's DEVIATION); each phase blends from it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LegAttitude {
    /// Roll and pitch at the phase's start (rates zero), per leg (level before the first phase
    /// change).
    pub start: [Attitude; 4],
}

impl LegAttitude {
    /// The attitude leg `leg` is mapped with `time` \[s\] into its phase: in swing the blend from the
    /// phase's start toward `measured`, in stance toward `desired` (the trunk controller's target:
    /// level, or parallel to the estimated ground), each over `blend_time` \[s\].
    pub fn of(
        &self,
        leg: usize,
        stance: bool,
        time: f64,
        blend_time: f64,
        measured: &Attitude,
        desired: &Attitude,
    ) -> Attitude {
        let target = if stance { *desired } else { *measured };
        blend(&self.start[leg], &target, liftoff_blend(time, blend_time))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_finite_differences() {
        let a = Attitude { roll: 0.1, pitch: -0.2, roll_rate: 0.7, pitch_rate: -0.4, roll_acc: 2.0, pitch_acc: -1.0 };
        let x = Vector3::new(0.37, 0.32, -0.58);
        let xd = Vector3::new(-0.35, 0.05, 0.2);
        let xdd = Vector3::new(0.0, 0.0, 0.0);
        let h = 1e-5;
        let at = |t: f64| Attitude {
            roll: a.roll + a.roll_rate * t + 0.5 * a.roll_acc * t * t,
            pitch: a.pitch + a.pitch_rate * t + 0.5 * a.pitch_acc * t * t,
            roll_rate: a.roll_rate + a.roll_acc * t,
            pitch_rate: a.pitch_rate + a.pitch_acc * t,
            ..a
        };
        let xt = |t: f64| x + xd * t;
        let (_, v0, acc0) = horizontal_to_base(&a, 1.0, &x, &xd, &xdd);
        let (pp, vp, _) = horizontal_to_base(&at(h), 1.0, &xt(h), &xd, &xdd);
        let (pm, vm, _) = horizontal_to_base(&at(-h), 1.0, &xt(-h), &xd, &xdd);
        assert!(((pp - pm) / (2.0 * h) - v0).amax() < 1e-8);
        assert!(((vp - vm) / (2.0 * h) - acc0).amax() < 1e-6);
        // Level trunk: identity.
        let (p, _, _) = horizontal_to_base(&Attitude::default(), 1.0, &x, &xd, &xdd);
        assert_eq!(p, x);
    }

    #[test]
    fn a_rolled_trunk_sees_the_ground_target_rotated_back() {
        // Trunk rolled by φ = 0.1 rad about x: a target straight below the trunk in the horizontal
        // frame lies, in base coordinates, at R_x(φ)ᵀ (0, 0, −h) = (0, −h sin φ, −h cos φ).
        let a = Attitude { roll: 0.1, ..Default::default() };
        let (p, _, _) =
            horizontal_to_base(&a, 1.0, &Vector3::new(0.0, 0.0, -0.6), &Vector3::zeros(), &Vector3::zeros());
        assert!((p - Vector3::new(0.0, -0.6 * 0.1f64.sin(), -0.6 * 0.1f64.cos())).amax() < 1e-12);
    }

    #[test]
    fn the_liftoff_blend_is_smooth_and_its_derivatives_are_right() {
        let d = 0.1;
        assert_eq!(liftoff_blend(0.0, d)[0], 0.0);
        assert_eq!(liftoff_blend(d, d), [1.0, 0.0, 0.0]);
        assert_eq!(liftoff_blend(0.05, 0.0), [1.0, 0.0, 0.0]);
        assert!(liftoff_blend(0.0, d)[1].abs() < 1e-15 && liftoff_blend(d * (1.0 - 1e-12), d)[1].abs() < 1e-9);
        let h = 1e-6;
        for t in [0.01, 0.03, 0.05, 0.09] {
            let [s, sd, sdd] = liftoff_blend(t, d);
            let (p, m) = (liftoff_blend(t + h, d), liftoff_blend(t - h, d));
            assert!(((p[0] - m[0]) / (2.0 * h) - sd).abs() < 1e-6, "{t}");
            assert!(((p[1] - m[1]) / (2.0 * h) - sdd).abs() < 1e-4, "{t}");
            assert!((0.0..=1.0).contains(&s));
        }
    }

    #[test]
    fn a_blended_attitude_moves_from_the_held_one_to_the_measured_one_with_consistent_rates() {
        let held_a = held(&Attitude { roll: 0.05, pitch: -0.02, roll_rate: 3.0, ..Default::default() });
        assert_eq!((held_a.roll_rate, held_a.pitch_rate), (0.0, 0.0));
        // The measured attitude moves at constant acceleration; the blend lasts 0.1 s.
        let meas = |t: f64| Attitude {
            roll: -0.1 + 0.4 * t + 0.5 * 2.0 * t * t,
            pitch: 0.03 - 0.2 * t,
            roll_rate: 0.4 + 2.0 * t,
            pitch_rate: -0.2,
            roll_acc: 2.0,
            pitch_acc: 0.0,
        };
        let at = |t: f64| blend(&held_a, &meas(t), liftoff_blend(t, 0.1));
        assert_eq!(at(0.0).roll, held_a.roll);
        assert_eq!(at(0.2), meas(0.2));
        let h = 1e-6;
        for t in [0.02, 0.05, 0.08] {
            let (a, p, m) = (at(t), at(t + h), at(t - h));
            assert!(((p.roll - m.roll) / (2.0 * h) - a.roll_rate).abs() < 1e-6);
            assert!(((p.pitch - m.pitch) / (2.0 * h) - a.pitch_rate).abs() < 1e-6);
            assert!(((p.roll_rate - m.roll_rate) / (2.0 * h) - a.roll_acc).abs() < 1e-4);
            assert!(((p.pitch_rate - m.pitch_rate) / (2.0 * h) - a.pitch_acc).abs() < 1e-4);
        }
        // A swing leg ends at the measured attitude, a stance leg at level.
        let legs = LegAttitude { start: [held_a; 4] };
        let level = Attitude::default();
        let start = legs.of(2, true, 0.0, 0.1, &meas(0.0), &level);
        assert_eq!((start.roll, start.pitch, start.roll_rate, start.pitch_rate), (held_a.roll, held_a.pitch, 0.0, 0.0));
        assert_eq!(legs.of(2, true, 0.5, 0.1, &meas(0.0), &level), level);
        assert_eq!(legs.of(2, false, 0.5, 0.1, &meas(0.0), &level), meas(0.0));
    }
}
