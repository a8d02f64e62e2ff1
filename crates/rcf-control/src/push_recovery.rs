//! Push recovery based on capture points, Sec. IV-B, Eqs. (18)–(29).
//!
//! With two stance legs, massless legs and no roll or pitch, the lateral and yaw motion of the
//! trunk decouple into one linear inverted pendulum per hip (Eqs. 24–25). Zero orbital energy
//! (Eqs. 26–27) gives the instantaneous capture point of each foot, relative to its hip:
//! `Δy_cj = √(−z_0j / g) (ẏ_b ± I_bz/(m_b r) ψ̇_b)`, `+` for the front legs 1, 2 and `−` for the
//! hind legs 3, 4 (Eqs. 28–29).

use nalgebra::Vector3;

/// Push-recovery parameters (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushRecoveryParams {
    /// On/off (default off, see [`PushRecoveryParams::default`]).
    pub enabled: bool,
    /// `I_bz / (m_b r)` \[m\]: the trunk's yaw inertia over mass times the hip lever arm. `None`
    /// (the default): computed by the controller from the model's CRBA at the nominal stance, with
    /// `r` the ellipse origins' longitudinal distance from the centre (`stance_length`, 0.3735 m
    /// for HyQ); the lever comes out at 0.395 m for HyQ (the notes estimate ≈ 0.3 m).
    pub yaw_lever: Option<f64>,
    /// Largest lateral offset \[m\] (default 0.25, the lab's ±0.25 m).
    pub max_offset: f64,
    /// Smallest distance of a foot from the trunk's centre line \[m\] (default 0.03, as the lab kept).
    pub min_midline_distance: f64,
    /// Scale of the offsets (default 1: the capture point of Eqs. 28–29).
    pub gain: f64,
    /// Which pendulum the capture point is computed for (default [`CaptureModel::Lip`], the paper's).
    pub model: CaptureModel,
    /// Lateral stiffness of one stance leg \[N/m\] for [`CaptureModel::StiffStance`]. `None` (the
    /// default): computed by the controller from the stance joint PD gains and the leg Jacobian at
    /// the nominal stance, `(J⁻ᵀ K_p J⁻¹)_yy` (2780 N/m for HyQ at the default 750 N·m/rad).
    pub leg_lateral_stiffness: Option<f64>,
    /// DEVIATION (beyond the paper, whose push recovery is lateral and yaw only): a sagittal
    /// capture point for the swing legs, `Δx_c = √(−z_0j/g) (ẋ_b − V_x,cmd)` plus the sustained
    /// push's `(h_j/g) a_x` ([`Self::disturbance_tau`]) (default on). Without it, forward pushes
    /// let the trot in place's trunk run ahead of its feet, and the lateral capture point
    /// amplified the sideways sway: the robustness map held less forward with push recovery than
    /// without (docs/paper-map.md).
    pub sagittal_capture: bool,
    /// A fixed clamp of the sagittal capture point, ±this \[m\] (default `None`: the legs'
    /// workspace alone bounds it, [`Self::workspace_margin`]; the lab's ±0.2 m in x, notes, is
    /// `Some(0.2)`). Measured: the lab's clamp bound forward pushes that want steps of about
    /// 0.4 m, and the robustness map then held less forward with push recovery than without
    /// (docs/paper-map.md).
    pub sagittal_max_offset: Option<f64>,
    /// DEVIATION (beyond the paper, docs/paper-map.md): the capture point under a sustained push.
    /// With `Some(τ_d)` (the default, `Some(0.2)` s) the controller estimates the robot's external
    /// acceleration (the part of its whole-body momentum rate the ground forces do not explain,
    /// [`external_acceleration`]), low-passed with the time constant `τ_d`, and the offsets add
    /// the foothold that balances it: for a linear inverted pendulum under a constant external
    /// acceleration `a`, the capture point moves by `a h/g` (`τ² a`), and a constant external yaw
    /// acceleration `α` asks the same of `I_bz/(m_b r) α` ([`capture_offsets_with`]). `None`:
    /// the paper's velocity-only capture point of Eqs. (28)–(29). The paper's points resist a push
    /// only once the trunk moves; a 1 s push keeps accelerating it until the velocity alone asks
    /// for the foothold that balances the push. Measured (`rcf reproduce`, Table I, from LF/RH's
    /// swing start): 100 N·m gives 5.4° instead of 27.6° with the velocity-only point.
    /// The time constant: the estimate's own errors (stance switches, fast capture steps) must not
    /// feed back into the steps, and a 1 s push must still be met within its first steps. Measured:
    /// 0.02 s fell at 100 N·m of yaw; 0.1 s held HyQ's pushes as well as 0.2 s but made ANYmal C
    /// fall at one of four phases of its Froude-scaled push (`tests/robots.rs`); 0.2 s holds them
    /// all (`examples/push_table.rs --disturbance-tau`). A chosen number, not a derived one.
    pub disturbance_tau: Option<f64>,
    /// DEVIATION (beyond the paper, docs/paper-map.md): the stance legs balance the sustained yaw
    /// torque (default true; needs [`Self::disturbance_tau`]). A yaw moment about the vertical
    /// is a couple of the stance feet's tangential forces: it needs no shift of the centre of
    /// pressure, only friction, so the inverse dynamics can ask for it directly — its trunk yaw
    /// acceleration gets `−α` (the estimated external yaw acceleration) beside the pendulum's of
    /// Eqs. (18)–(20) — and the yaw capture point then drops its sustained-push term (the
    /// foothold that would balance `α` through the legs' inclination: 0.55 m at 300 N·m, beyond
    /// the ±0.25 m clamp). A lateral push cannot be balanced so: the ground force it needs acts
    /// below the centre of mass, and its moment about a trot's support line needs the centre of
    /// pressure moved, which only the foothold (the capture point) does. Measured (`rcf trace
    /// --contacts`, Table I's 300 N·m from LF/RH's swing start): without it the ground returned
    /// 197 N·m on average during the push with push recovery, 258 N·m without (of about 330–390
    /// N·m friction allows): the capture steps at their clamp cost grip.
    pub stance_yaw_balance: bool,
    /// DEVIATION (beyond the paper, docs/paper-map.md; issue #12): the capture steps kept inside
    /// each leg's workspace. With `Some(m)` a swing leg's lateral and sagittal offsets are scaled
    /// down together until the IK reaches its landing foothold, mapped into the base frame with
    /// the attitude the leg's targets are mapped with (roll and pitch, the kinematic
    /// adjustment), with every joint at least `m` \[rad\] inside its limits; `None`: the fixed
    /// clamps only ([`Self::max_offset`], [`Self::sagittal_max_offset`]), in the horizontal frame
    /// (the sagittal capture point then needs `sagittal_max_offset`: the parameters are refused
    /// without it).
    pub workspace_margin: Option<f64>,
}

/// The model behind the capture point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CaptureModel {
    /// The paper's: a linear inverted pendulum on massless legs that push only along their axis,
    /// brought to rest over the foot after an unlimited stance: `Δy = τ v`, `τ = √(−z_0/g)`.
    Lip,
    /// DEVIATION (docs/paper-map.md): the same pendulum with the lateral stiffness `K` of the
    /// position-controlled stance legs (their joint PD anchors the trunk where it was at
    /// touchdown), brought to rest at the end of the stance time `T`, when the other pair lands
    /// and re-anchors: with `λ² = g/h − K/m`, `Δy = v (h/g) λ coth(λT)` (`λ → iω` when the legs are
    /// stiffer than gravity: `ω cot(ωT)`, and 0 once the legs alone stop the trunk within `T`).
    /// With `K = 0` and `T → ∞` it is the paper's `τ v`.
    StiffStance,
}

/// The factor `Δy / v` \[s\] of a capture point: for the pendulum of height `h` \[m\] on gravity `g`
/// \[m/s²\], with `k_over_m` \[1/s²\] the stance legs' lateral stiffness over the robot's mass and
/// a stance of `t_stance` \[s\] (`k_over_m = 0`, `t_stance = ∞`: the paper's `√(h/g)`).
pub fn capture_time(h: f64, g: f64, k_over_m: f64, t_stance: f64) -> f64 {
    if !(h > 0.0 && g > 0.0) {
        return 0.0;
    }
    let l2 = g / h - k_over_m;
    let t = t_stance.max(1e-6);
    let f = if l2 > 1e-9 {
        let l = l2.sqrt();
        // coth(λT) → 1 for long stances.
        let x = l * t;
        let coth = if x > 20.0 { 1.0 } else { 1.0 / x.tanh() };
        h / g * l * coth
    } else if l2 < -1e-9 {
        let w = (-l2).sqrt();
        let x = w * t;
        if x >= std::f64::consts::FRAC_PI_2 {
            0.0
        } else {
            h / g * w / x.tan()
        }
    } else {
        h / g / t
    };
    f.max(0.0)
}

impl Default for PushRecoveryParams {
    fn default() -> Self {
        // Off by default, as in the paper's comparisons (the push scenarios switch it on).
        Self {
            enabled: false,
            yaw_lever: None,
            max_offset: 0.25,
            min_midline_distance: 0.03,
            gain: 1.0,
            model: CaptureModel::Lip,
            leg_lateral_stiffness: None,
            sagittal_capture: true,
            sagittal_max_offset: None,
            disturbance_tau: Some(0.2),
            stance_yaw_balance: true,
            workspace_margin: Some(0.05),
        }
    }
}

/// Eqs. (28)–(29): the capture-point offsets `Δy_c` \[m\] of the four legs (paper order LF, RF, LH,
/// RH) for lateral velocity `vy` \[m/s\] and yaw rate `yaw_rate` \[rad/s\] in the horizontal frame,
/// ellipse-origin heights `z0` \[m\] (negative) and gravity `g` \[m/s²\]. Clamped to ±`max_offset`.
/// A `yaw_lever` of `None` (the default, which the controller resolves from the model) drops the
/// yaw term.
pub fn capture_offsets(vy: f64, yaw_rate: f64, z0: &[f64; 4], g: f64, p: &PushRecoveryParams) -> [f64; 4] {
    let t = z0.map(|z| (-z / g).max(0.0).sqrt());
    let motion = TrunkMotion { lateral_velocity: vy, yaw_rate, ..TrunkMotion::default() };
    capture_offsets_with(&motion, &t, &[0.0; 4], p.yaw_lever.unwrap_or(0.0), p.max_offset)
}

/// The trunk's lateral and yaw motion a capture point is computed from (horizontal frame).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrunkMotion {
    /// Lateral velocity `ẏ_b` \[m/s\].
    pub lateral_velocity: f64,
    /// Yaw rate `ψ̇_b` \[rad/s\].
    pub yaw_rate: f64,
    /// The sustained external lateral acceleration \[m/s²\] ([`PushRecoveryParams::disturbance_tau`]).
    pub lateral_disturbance: f64,
    /// The sustained external yaw acceleration \[rad/s²\].
    pub yaw_disturbance: f64,
}

/// Eqs. (28)–(29) with a given factor `Δy / v` per leg `t` \[s\] (see [`capture_time`]) and yaw
/// lever `I_bz / (m_b r)` \[m\], plus the footholds that balance a sustained external acceleration
/// with the factor `Δy / a` per leg `t_static` \[s²\] (`h_j / g`,
/// [`PushRecoveryParams::disturbance_tau`]; zeros: the paper's points): per leg
/// `t_j (ẏ ± L ψ̇) + t_static,j (a_y ± L α)`, `+` for the front legs. Clamped to ±`max_offset` \[m\].
///
/// Defined fallbacks: a non-finite velocity, yaw rate or factor gives no offset (0), a non-finite
/// `yaw_lever` drops the yaw term, a non-finite disturbance or static factor drops its term.
pub fn capture_offsets_with(
    m: &TrunkMotion,
    t: &[f64; 4],
    t_static: &[f64; 4],
    yaw_lever: f64,
    max_offset: f64,
) -> [f64; 4] {
    let mut out = [0.0; 4];
    if !(m.lateral_velocity.is_finite() && m.yaw_rate.is_finite()) {
        return out;
    }
    let lever = if yaw_lever.is_finite() { yaw_lever } else { 0.0 };
    let disturbed = m.lateral_disturbance.is_finite() && m.yaw_disturbance.is_finite();
    for j in 0..4 {
        if !t[j].is_finite() {
            continue;
        }
        // Legs 1, 2 (front) take +, legs 3, 4 (hind) take − (Eqs. 28, 29).
        let sign = if j < 2 { 1.0 } else { -1.0 };
        let moving = t[j] * (m.lateral_velocity + sign * lever * m.yaw_rate);
        let pushed = if disturbed && t_static[j].is_finite() {
            t_static[j] * (m.lateral_disturbance + sign * lever * m.yaw_disturbance)
        } else {
            0.0
        };
        out[j] = (moving + pushed).clamp(-max_offset, max_offset);
    }
    out
}

/// The robot's external acceleration: what of its whole-body momentum rate the ground forces do
/// not explain (a push), from real sensors only.
///
/// Inputs: `base_wrench`, the base rows of RNEA at the measured accelerations (`M q̈ + h`, the
/// wrench \[N, N·m\] in base axes at the trunk origin that the robot's motion and weight need);
/// `ground`, the ground forces' share of it (`Σ J_c,baseᵀ f_j` with the estimated foot forces);
/// `rotation`, the trunk's orientation `R` (base → world); `com`, the centre of mass relative to
/// the trunk origin in world axes \[m\]; `mass` \[kg\] and `yaw_inertia` \[kg·m²\] (the robot's,
/// about the vertical through its CoM). Returns `(a_x, a_y)` \[m/s²\] in the horizontal frame (the
/// trunk's heading) and the yaw acceleration `α` \[rad/s²\] the remaining wrench gives.
pub fn external_acceleration(
    base_wrench: &[f64; 6],
    ground: &[f64; 6],
    rotation: &nalgebra::Rotation3<f64>,
    com: &Vector3<f64>,
    mass: f64,
    yaw_inertia: f64,
) -> Vector3<f64> {
    let rest = |k: usize| base_wrench[k] - ground[k];
    let force = rotation * Vector3::new(rest(0), rest(1), rest(2));
    let moment = rotation * Vector3::new(rest(3), rest(4), rest(5)) - com.cross(&force);
    let f_h = crate::kinematic_adjustment::world_to_horizontal(rotation.matrix(), &force);
    Vector3::new(f_h.x / mass, f_h.y / mass, moment.z / yaw_inertia)
}

/// The trunk's lateral and yaw acceleration on its stance legs by the paper's simplified model
/// (Fig. 5, Eqs. 18–23), generalised from two to `n ≥ 2` stance legs: massless legs that push
/// only along the line from the foot to the hip, each carrying the weight share `m g / n`, so leg
/// `j` pushes the trunk sideways with `(m g / n) (y_hip − y_foot) / h_j` (`h_j` the hip's height
/// above the foot; Eq. 18 with Eq. 19 balanced) and turns it with that force times the hip's
/// longitudinal distance from the centre of mass (Eq. 20).
///
/// Inputs, in the horizontal frame relative to the trunk origin \[m\]: the feet `feet`, the
/// legs' pivots `hips` (the paper's hips; the controller passes points above the nominal
/// footholds at the hips' height, see [`crate::controller::StanceModel::Pendulum`]), the centre
/// of mass `com`; `stance` selects the legs; `mass` \[kg\] is `m_b` and `yaw_inertia` \[kg·m²\]
/// `I_bz`; `g` \[m/s²\]. Returns `(ÿ_b \[m/s²\], ψ̈_b \[rad/s²\])`, or `None` with fewer than
/// two stance legs (the model needs a support line) or a leg whose pivot is not above its foot.
///
/// With the feet under the hips both are zero; a foot placed out toward the trunk's motion (the
/// capture point of Eqs. 28–29) decelerates it. This is the restoring effect the capture point
/// relies on (Eqs. 24–27 are these equations per hip).
pub fn pendulum_acceleration(
    feet: &[Vector3<f64>; 4],
    hips: &[Vector3<f64>; 4],
    stance: &[bool; 4],
    com: &Vector3<f64>,
    mass: f64,
    yaw_inertia: f64,
    g: f64,
) -> Option<(f64, f64)> {
    let n = stance.iter().filter(|&&s| s).count();
    if n < 2 || yaw_inertia.is_nan() || yaw_inertia <= 0.0 {
        return None;
    }
    let (mut lateral, mut yaw) = (0.0, 0.0);
    for j in (0..4).filter(|&j| stance[j]) {
        let h = hips[j].z - feet[j].z;
        if h.is_nan() || h <= 0.0 {
            return None;
        }
        // Per unit mass: the lateral force of Eq. (18) over m.
        let a_j = g / n as f64 * (hips[j].y - feet[j].y) / h;
        lateral += a_j;
        yaw += (hips[j].x - com.x) * a_j;
    }
    // Eq. (20): I_bz ψ̈ = Σ (x_hip − x_com) m a_j.
    Some((lateral, mass * yaw / yaw_inertia))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_match_a_hand_calculation() {
        let p = PushRecoveryParams { yaw_lever: Some(0.3), max_offset: 1.0, enabled: true, ..Default::default() };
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

    #[test]
    fn the_pendulum_matches_eqs_22_and_23_by_hand() {
        // Two stance legs (LF, RH) on pivots at (±0.37, ±0.2, 0); LF's foot 0.05 m left of its
        // pivot, RH's under its pivot; 0.58 m below; the CoM at the origin.
        let (g, m, izz, h) = (9.81, 80.0, 10.0, 0.58);
        let pivots = [
            Vector3::new(0.37, 0.2, 0.0),
            Vector3::new(0.37, -0.2, 0.0),
            Vector3::new(-0.37, 0.2, 0.0),
            Vector3::new(-0.37, -0.2, 0.0),
        ];
        let mut feet = pivots.map(|p| p - Vector3::new(0.0, 0.0, h));
        feet[0].y += 0.05;
        let stance = [true, false, false, true];
        let (ay, yaw) = pendulum_acceleration(&feet, &pivots, &stance, &Vector3::zeros(), m, izz, g).unwrap();
        // Eq. (22): ÿ = g/2 (Δy_1/z_01 + Δy_4/z_04) with Δy = foot − pivot, z_0 = −h: the trunk is
        // pushed away from the foot.
        let ay_eq22 = g / 2.0 * (0.05 / -h + 0.0);
        assert!((ay - ay_eq22).abs() < 1e-15, "{ay} vs {ay_eq22}");
        // Eq. (23) with r = 0.37: I_bz/(m r) ψ̈ = g/2 (Δy_1/z_01 − Δy_4/z_04).
        let yaw_eq23 = g / 2.0 * (0.05 / -h) * m * 0.37 / izz;
        assert!((yaw - yaw_eq23).abs() < 1e-12, "{yaw} vs {yaw_eq23}");
        // Feet under their pivots: no acceleration; fewer than two legs or a pivot below its
        // foot: no model.
        let under = pivots.map(|p| p - Vector3::new(0.0, 0.0, h));
        assert_eq!(pendulum_acceleration(&under, &pivots, &[true; 4], &Vector3::zeros(), m, izz, g), Some((0.0, 0.0)));
        assert_eq!(
            pendulum_acceleration(&feet, &pivots, &[true, false, false, false], &Vector3::zeros(), m, izz, g),
            None
        );
        assert_eq!(pendulum_acceleration(&pivots, &feet, &stance, &Vector3::zeros(), m, izz, g), None);
    }

    #[test]
    fn capture_time_reduces_to_the_paper_and_shrinks_with_stiff_legs() {
        let (h, g) = (0.58f64, 9.81f64);
        let tau = (h / g).sqrt();
        // No stiffness, long stance: the paper's τ.
        assert!((capture_time(h, g, 0.0, 1e3) - tau).abs() < 1e-12);
        // Finite stance, no stiffness: τ coth(T/τ) (a LIP stopped at T needs a larger step).
        let t = 0.34;
        assert!((capture_time(h, g, 0.0, t) - tau / (t / tau).tanh()).abs() < 1e-12);
        // Continuous through λ² = 0: h/(g T).
        let k0 = g / h;
        let c0 = capture_time(h, g, k0, t);
        assert!((c0 - h / g / t).abs() < 1e-12);
        assert!((capture_time(h, g, k0 * (1.0 - 1e-6), t) - c0).abs() < 1e-6);
        assert!((capture_time(h, g, k0 * (1.0 + 1e-6), t) - c0).abs() < 1e-6);
        // Stiffer legs need smaller steps; legs that stop the trunk alone within T need none.
        assert!(capture_time(h, g, 2.0 * k0, t) < c0);
        assert_eq!(capture_time(h, g, 1e4, t), 0.0);
        // Check the closed form against a direct integration of ẍ = λ² x − (g/h) Δy from x = 0,
        // ẋ = v: the velocity is zero at T.
        let (k, v) = (32.0, 0.4);
        let dy = capture_time(h, g, k, t) * v;
        let (mut x, mut xd, n) = (0.0f64, v, 200_000);
        let dt = t / n as f64;
        for _ in 0..n {
            let a = (g / h - k) * x - g / h * dy;
            xd += a * dt;
            x += xd * dt;
        }
        assert!(xd.abs() < 1e-4, "velocity at T: {xd}");
    }

    #[test]
    fn a_sustained_push_moves_the_capture_point_by_its_balancing_foothold() {
        // A LIP of height h under a constant external acceleration a stands still over a foot
        // a h/g beyond the CoM: ÿ = g/h (y − p) + a = 0 at y − p = −a h/g.
        let (h, g, lever) = (0.58f64, 9.81f64, 0.4);
        let ts = [h / g; 4];
        let t = [(h / g).sqrt(); 4];
        let m = TrunkMotion { lateral_disturbance: 3.0, ..TrunkMotion::default() };
        let d = capture_offsets_with(&m, &t, &ts, lever, 1.0);
        assert!(d.iter().all(|x| (x - 3.0 * h / g).abs() < 1e-15), "{d:?}");
        // A yaw disturbance α: front feet one way, hind feet the other, by L α h/g.
        let m = TrunkMotion { yaw_disturbance: 2.0, ..TrunkMotion::default() };
        let d = capture_offsets_with(&m, &t, &ts, lever, 1.0);
        let e = lever * 2.0 * h / g;
        assert!((d[0] - e).abs() < 1e-15 && (d[1] - e).abs() < 1e-15, "{d:?}");
        assert!((d[2] + e).abs() < 1e-15 && (d[3] + e).abs() < 1e-15, "{d:?}");
        // The velocity term adds; the clamp applies to the sum.
        let m = TrunkMotion { lateral_velocity: 0.5, lateral_disturbance: 3.0, ..TrunkMotion::default() };
        let d = capture_offsets_with(&m, &t, &ts, lever, 1.0);
        assert!((d[0] - (0.5 * t[0] + 3.0 * h / g)).abs() < 1e-15);
        assert_eq!(capture_offsets_with(&m, &t, &ts, lever, 0.1), [0.1; 4]);
    }

    #[test]
    fn the_external_acceleration_is_what_the_ground_forces_leave_unexplained() {
        use nalgebra::Rotation3;
        let (m, izz) = (80.0, 12.0);
        // The trunk turned 90° left: the horizontal frame's x is world y.
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
        let com = Vector3::new(0.0, 0.05, 0.0); // world axes
                                                // Ground forces carry the weight only; the motion needs 160 N more along the base x axis
                                                // (world y) and 24 N·m of yaw about the trunk origin.
        let ground = [0.0, 0.0, 784.8, 0.0, 0.0, 0.0];
        let wrench = [160.0, 0.0, 784.8, 0.0, 0.0, 24.0];
        let a = external_acceleration(&wrench, &ground, &r, &com, m, izz);
        // Forward in the horizontal frame 2 m/s²; the force through the CoM line (parallel to
        // the offset) adds no moment: α = 24 / 12.
        assert!((a.x - 2.0).abs() < 1e-12 && a.y.abs() < 1e-12, "{a}");
        assert!((a.z - 2.0).abs() < 1e-12, "{a}");
        // A lateral force with the CoM ahead of the origin: the moment about the CoM is less.
        let r0 = Rotation3::identity();
        let com = Vector3::new(0.04, 0.0, 0.0);
        let wrench = [0.0, 400.0, 784.8, 0.0, 0.0, 0.0];
        let a = external_acceleration(&wrench, &ground, &r0, &com, m, izz);
        assert!((a.y - 5.0).abs() < 1e-12 && (a.z + 0.04 * 400.0 / izz).abs() < 1e-12, "{a}");
        // All explained by the ground: nothing external.
        assert_eq!(external_acceleration(&ground, &ground, &r, &com, m, izz), Vector3::zeros());
    }

    #[test]
    fn non_finite_inputs_give_defined_offsets() {
        let p = PushRecoveryParams::default();
        // The unset lever drops the yaw term; so does a non-finite one.
        let d = capture_offsets(0.2, 0.5, &[-0.58; 4], 9.81, &p);
        let t = (0.58f64 / 9.81).sqrt();
        assert!(d.iter().all(|x| (x - 0.2 * t).abs() < 1e-15), "{d:?}");
        assert_eq!(capture_offsets(f64::NAN, 0.0, &[-0.58; 4], 9.81, &p), [0.0; 4]);
        assert_eq!(capture_offsets(0.1, f64::INFINITY, &[-0.58; 4], 9.81, &p), [0.0; 4]);
        let m = TrunkMotion { lateral_velocity: 0.1, ..TrunkMotion::default() };
        assert_eq!(capture_offsets_with(&m, &[f64::NAN; 4], &[0.0; 4], 0.3, p.max_offset), [0.0; 4]);
        let pushed = TrunkMotion { lateral_disturbance: f64::NAN, ..m };
        let t = [0.2; 4];
        assert_eq!(
            capture_offsets_with(&pushed, &t, &[0.06; 4], 0.3, 1.0),
            capture_offsets_with(&m, &t, &[0.0; 4], 0.3, 1.0)
        );
        let nan_lever = PushRecoveryParams { yaw_lever: Some(f64::NAN), ..p };
        assert_eq!(capture_offsets(0.2, 0.5, &[-0.58; 4], 9.81, &nan_lever), d);
    }
}
