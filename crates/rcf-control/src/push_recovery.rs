//! Push recovery based on capture points, Sec. IV-B, Eqs. (18)–(29).
//!
//! With two stance legs, massless legs and no roll or pitch, the lateral and yaw motion of the
//! trunk decouple into one linear inverted pendulum per hip (Eqs. 24–25). Zero orbital energy
//! (Eqs. 26–27) gives the instantaneous capture point of each foot, relative to its hip:
//! `Δy_cj = √(−z_0j / g) (ẏ_b ± I_bz/(m_b r) ψ̇_b)`, `+` for the front legs 1, 2 and `−` for the
//! hind legs 3, 4 (Eqs. 28–29).

/// Push-recovery parameters (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushRecoveryParams {
    /// On/off.
    pub enabled: bool,
    /// `I_bz / (m_b r)` \[m\]: the trunk's yaw inertia over mass times the hip lever arm. NaN (the
    /// default): computed by the controller from the model's CRBA at the nominal stance, with
    /// `r` = half the hip distance (0.395 m for HyQ; the notes estimate ≈ 0.3 m).
    pub yaw_lever: f64,
    /// Largest lateral offset \[m\] (the lab used ±0.25 m).
    pub max_offset: f64,
    /// Update the offsets of the stance legs too (the capture point of the current velocity,
    /// every tick), not only those of the swing legs (default false: measured worse — with it the
    /// trot falls under a 100 N·m yaw torque that it survives without push recovery).
    pub stance_legs: bool,
    /// Smallest distance of a foot from the trunk's centre line \[m\] (the lab kept 0.03 m).
    pub min_midline_distance: f64,
    /// Scale of the offsets (1: the capture point of Eqs. 28–29).
    pub gain: f64,
}

impl Default for PushRecoveryParams {
    fn default() -> Self {
        // Off by default: in our closed loop push recovery does not yet make the trot more robust
        // (`examples/push_table.rs`; the motion-control issue's notes give the measurements and
        // the diagnosis). The pieces are tested; the loop is not done.
        Self {
            enabled: false,
            yaw_lever: f64::NAN,
            max_offset: 0.25,
            stance_legs: false,
            min_midline_distance: 0.03,
            gain: 1.0,
        }
    }
}

/// Eqs. (28)–(29): the capture-point offsets `Δy_c` \[m\] of the four legs (paper order LF, RF, LH,
/// RH) for lateral velocity `vy` \[m/s\] and yaw rate `yaw_rate` \[rad/s\] in the horizontal frame,
/// ellipse-origin heights `z0` \[m\] (negative) and gravity `g` \[m/s²\]. Clamped to ±`max_offset`.
pub fn capture_offsets(vy: f64, yaw_rate: f64, z0: &[f64; 4], g: f64, p: &PushRecoveryParams) -> [f64; 4] {
    let mut out = [0.0; 4];
    for j in 0..4 {
        // Legs 1, 2 (front) take +, legs 3, 4 (hind) take − (Eqs. 28, 29).
        let sign = if j < 2 { 1.0 } else { -1.0 };
        let t = (-z0[j] / g).max(0.0).sqrt();
        out[j] = (t * (vy + sign * p.yaw_lever * yaw_rate)).clamp(-p.max_offset, p.max_offset);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_match_a_hand_calculation() {
        let p = PushRecoveryParams {
            yaw_lever: 0.3,
            max_offset: 1.0,
            enabled: true,
            stance_legs: false,
            min_midline_distance: 0.03,
        };
        let z0 = [-0.58; 4];
        // √(0.58/9.81) = 0.243153...; vy = 0.2, ψ̇ = 0.5: front 0.243153·(0.2 + 0.15), hind ·(0.2 − 0.15).
        let t = (0.58f64 / 9.81).sqrt();
        let d = capture_offsets(0.2, 0.5, &z0, 9.81, &p);
        assert!((t - 0.243_153).abs() < 1e-6);
        for (j, e) in [0.35 * t, 0.35 * t, 0.05 * t, 0.05 * t].iter().enumerate() {
            assert!((d[j] - e).abs() < 1e-15, "{j}: {} vs {e}", d[j]);
        }
        assert_eq!(capture_offsets(0.0, 0.0, &z0, 9.81, &p), [0.0; 4]);
        // Clamped.
        let p2 = PushRecoveryParams { max_offset: 0.1, ..p };
        assert_eq!(capture_offsets(5.0, 0.0, &z0, 9.81, &p2), [0.1; 4]);
    }
}
