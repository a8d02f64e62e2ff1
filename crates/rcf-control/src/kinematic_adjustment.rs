//! Kinematic adjustment, Sec. III-B: foot targets from the horizontal frame to the base frame
//! using the measured trunk roll `φ` and pitch `θ` and their rates.
//!
//! `X^b = R_b^hᵀ (X^h − X_b^h)` with `R_b^h = R_y(θ) R_x(φ)` (the horizontal frame has the trunk's
//! yaw, so yaw does not appear). The floating horizontal frame is attached at the trunk origin, so
//! `X_b^h = 0`. Velocities and accelerations add the `Ṙᵀ` and `R̈ᵀ` terms.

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
}
