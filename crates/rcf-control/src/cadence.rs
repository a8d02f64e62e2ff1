//! The cadence rule: step frequency, duty factor and step height chosen from the commanded speed,
//! so that one command (`V`) gives a gait from standing to a running trot.
//!
//! DEVIATION (beyond the paper): the paper takes `V_f`, `L_s`, `H_s` and `D_f` as separate user
//! inputs (Sec. III-A). Here they may instead follow the speed: the rule interpolates linearly in
//! the speed between [`HYQ_CADENCE`]'s anchors — the paper's trot below 0.35 m/s (the step
//! length shrinking to zero when standing still), the lab's flying trot at 1.3 m/s
//! (D_f 0.45, H_s 0.12 m, L_s 0.28 m) and running trots up to 3 m/s (D_f 0.35) — and holds the
//! last anchor above it. The step length is then `V D_f / f` as for a fixed cadence. Every
//! quantity is continuous in the speed, so a ramped velocity command changes the cadence smoothly.
//! A robot other than HyQ scales the anchors by Froude number (`λ` its stance height over HyQ's:
//! speed `∝ √λ`, frequency `∝ 1/√λ`, step height `∝ λ`).
//!
//! Each gait has its own anchors ([`anchors`]): the trot's above; the walk's and the pair gaits'
//! (pace, bound) from the measured cadence tables of docs/gaits.md, chosen by the support each
//! gives. A pace or a bound stands on one pair, whose feet exert no moment about their own
//! line, for `(1 − D_f)/f` of each half stride, and the trunk tips about that line; at D_f 0.75,
//! 1.8 Hz that phase is 0.14 s (about 4° of tipping from rest, docs/gaits.md) and the four-foot
//! phases between as long. The walk at D_f 0.8, 1 Hz keeps three or four feet down (no lateral
//! two-leg support, which D_f < 0.75 gives) and swings each leg for 0.2 s, below the 0.24 s
//! tipping time constant of the three-leg support. While the gait changes, the controller blends
//! the old gait's cadence into the new one's ([`blend`]).

use crate::cpg::Gait;

/// How a [`crate::controller::Command`]'s cadence is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CadenceMode {
    /// The command's own step frequency, duty factor and step height (the paper's user inputs).
    #[default]
    Fixed,
    /// The rule's ([`cadence_for_speed`]) at the ramped velocity command's speed, every tick; the
    /// command's own cadence fields are replaced.
    FromSpeed,
}

/// The speed the cadence and the step length are chosen for \[m/s\]: the planar speed plus the
/// yaw rate times the lever `yaw_lever_arm` \[m\] (the feet's stance speed from turning; HyQ's
/// 0.5 m, [`crate::controller::CommandLimits::yaw_lever_arm`]).
pub fn command_speed(forward: f64, lateral: f64, yaw_rate: f64, yaw_lever_arm: f64) -> f64 {
    (forward.powi(2) + lateral.powi(2)).sqrt() + yaw_rate.abs() * yaw_lever_arm
}

/// One anchor of the rule: the cadence at a forward speed (HyQ's size).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CadenceAnchor {
    /// Speed \[m/s\].
    pub speed: f64,
    /// Step frequency \[Hz\].
    pub step_frequency_hz: f64,
    /// Duty factor.
    pub duty_factor: f64,
    /// Step height \[m\].
    pub step_height: f64,
    /// The sweep's shift back, a fraction of the step length (`Command::stance_shift`).
    pub stance_shift: f64,
}

impl CadenceAnchor {
    /// The anchor's cadence (HyQ's size).
    pub fn cadence(&self) -> Cadence {
        Cadence {
            step_frequency_hz: self.step_frequency_hz,
            duty_factor: self.duty_factor,
            step_height: self.step_height,
            stance_shift: self.stance_shift,
        }
    }
}

/// A cadence the rule chose: frequency, duty factor and step height (the step length follows from
/// the speed, `V D_f / f`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cadence {
    /// Step frequency \[Hz\].
    pub step_frequency_hz: f64,
    /// Duty factor.
    pub duty_factor: f64,
    /// Step height \[m\].
    pub step_height: f64,
    /// The sweep's shift back, a fraction of the step length (`Command::stance_shift`).
    pub stance_shift: f64,
}

/// A gait change under way with the cadence following the speed: the cadence it began with and
/// how far the phase pattern then was from the new gait's ([`crate::cpg::pattern_distance`]).
/// The cadence in force is [`blend`]ed from `from` toward the new gait's rule by the share of
/// that distance the pattern has covered, so that it arrives with the pattern.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CadenceChange {
    /// The cadence when the change was commanded.
    pub from: Cadence,
    /// The pattern's distance from the new gait's then \[cycles\].
    pub distance: f64,
}

impl CadenceChange {
    /// The cadence in force when the pattern is `left` \[cycles\] from the new gait's and the new
    /// gait's rule gives `to`.
    pub fn cadence(&self, to: &Cadence, left: f64) -> Cadence {
        let done = if self.distance > 0.0 { 1.0 - left / self.distance } else { 1.0 };
        blend(&self.from, to, done)
    }
}

/// HyQ's stance height, the size the anchors are given for \[m\] (`ControllerParams::stance_height`'s
/// default).
pub const HYQ_STANCE_HEIGHT: f64 = 0.58;

/// The anchors of the rule for HyQ, by increasing speed. The first is the paper's trot
/// (L_s 0.12 m at 0.35 m/s, so that the default command's cadence is exactly the paper's); the
/// second the lab's flying trot (L_s = 0.28 m at 1.3 m/s); the others running trots whose step
/// length stays within the legs' ±0.2 m (0.33 m at 2 m/s, 0.35 m at 3 m/s). The stance shifts
/// (0 at the paper's trot, 0.2 at 1.3 m/s, 0.1 at 2 m/s, 0 at 3 m/s) were chosen with the speed
/// table of docs/speed.md (`rcf speed`): 0.1 and 0.2 everywhere were measured first.
pub const HYQ_CADENCE: [CadenceAnchor; 4] = [
    CadenceAnchor {
        speed: 0.35,
        step_frequency_hz: 0.35 * 0.55 / 0.12,
        duty_factor: 0.55,
        step_height: 0.08,
        stance_shift: 0.0,
    },
    CadenceAnchor {
        speed: 1.3,
        step_frequency_hz: 1.3 * 0.45 / 0.28,
        duty_factor: 0.45,
        step_height: 0.12,
        stance_shift: 0.2,
    },
    CadenceAnchor {
        speed: 2.0,
        step_frequency_hz: 2.0 * 0.4 / 0.33,
        duty_factor: 0.4,
        step_height: 0.12,
        stance_shift: 0.1,
    },
    CadenceAnchor {
        speed: 3.0,
        step_frequency_hz: 3.0 * 0.35 / 0.35,
        duty_factor: 0.35,
        step_height: 0.12,
        stance_shift: 0.0,
    },
];

/// The walk's anchor for HyQ (one: held at every speed): D_f 0.8 at 1 Hz, H_s 0.08 m; the step
/// length `V D_f / f` reaches the legs' 0.4 m at 0.5 m/s. Measured (`rcf walk --gait walk`):
/// 0.11, 0.21, 0.37, 0.52 m/s for 0.1, 0.2, 0.35, 0.5, roll and pitch below 0.5°.
pub const HYQ_WALK_CADENCE: [CadenceAnchor; 1] =
    [CadenceAnchor { speed: 0.0, step_frequency_hz: 1.0, duty_factor: 0.8, step_height: 0.08, stance_shift: 0.0 }];

/// The pace's and the bound's anchor for HyQ (one: held at every speed): D_f 0.75 at 1.8 Hz,
/// H_s 0.08 m (step length 0.4 m at 0.96 m/s). Measured (`rcf walk --gait pace|bound`, 0.1, 0.3,
/// 0.5 m/s): pace 0.11, 0.30, 0.50 m/s, roll ≤ 2.2°; bound 0.085, 0.27, 0.47 m/s, pitch ≤ 2.3°.
/// At the trot's cadence both fall or tip 30–50°; 2.5 Hz with D_f 0.6 (the gait-change tests')
/// paces well but bounds backward.
pub const HYQ_PAIR_CADENCE: [CadenceAnchor; 1] =
    [CadenceAnchor { speed: 0.0, step_frequency_hz: 1.8, duty_factor: 0.75, step_height: 0.08, stance_shift: 0.0 }];

/// The anchors of `gait`'s rule (HyQ's size, by increasing speed).
pub fn anchors(gait: Gait) -> &'static [CadenceAnchor] {
    match gait {
        Gait::Trot => &HYQ_CADENCE,
        Gait::Walk => &HYQ_WALK_CADENCE,
        Gait::Pace | Gait::Bound => &HYQ_PAIR_CADENCE,
    }
}

/// The cadence a fraction `t` ∈ \[0, 1\] of the way from `a` to `b`, each quantity linearly (the
/// step frequency, the duty factor, the step height and the stance shift).
pub fn blend(a: &Cadence, b: &Cadence, t: f64) -> Cadence {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 1.0 };
    let lerp = |x: f64, y: f64| x + t * (y - x);
    Cadence {
        step_frequency_hz: lerp(a.step_frequency_hz, b.step_frequency_hz),
        duty_factor: lerp(a.duty_factor, b.duty_factor),
        step_height: lerp(a.step_height, b.step_height),
        stance_shift: lerp(a.stance_shift, b.stance_shift),
    }
}

/// The rule's cadence for `gait` at `speed` \[m/s\] for a robot whose stance height is
/// `stance_height` \[m\]: the gait's [`anchors`] interpolated linearly at the Froude-matched
/// speed, held constant outside the anchors' range. A negative or non-finite speed is taken as
/// zero.
pub fn cadence_for_speed(gait: Gait, speed: f64, stance_height: f64) -> Cadence {
    let anchors = anchors(gait);
    let lambda = stance_height / HYQ_STANCE_HEIGHT;
    let root = lambda.sqrt();
    let v = if speed.is_finite() { speed.max(0.0) / root } else { 0.0 };
    let c = match anchors.iter().position(|a| v < a.speed) {
        Some(0) => anchors[0].cadence(),
        None => anchors[anchors.len() - 1].cadence(),
        Some(k) => {
            let (a, b) = (&anchors[k - 1], &anchors[k]);
            blend(&a.cadence(), &b.cadence(), (v - a.speed) / (b.speed - a.speed))
        }
    };
    Cadence { step_frequency_hz: c.step_frequency_hz / root, step_height: c.step_height * lambda, ..c }
}

/// The careful gait: after a swing foot strikes an obstacle's side, the cadence in force moves
/// toward a higher, more supported and quicker one, and back once the strikes stop.
///
/// DEVIATION (beyond the paper; docs/paper-map.md Sec. III-A): the paper's cadence is the user's.
/// A strike confirmed by the stumble reflex ([`crate::stumble`]) is the blind robot's evidence
/// that the ground ahead stands higher than its swing; from it the controller changes three
/// things, each measured on the terrain suite's stairs (docs/terrain-suite.md, "The careful
/// gait"; the counts below with the careful gait alone, before the swing's slope clearance and
/// the trunk's pitch share of [`crate::ground_plane`] were added to it):
/// - the step height rises to the command limit (`CommandLimits::max_step_height`, HyQ's 0.2 m),
///   the highest swing the legs are allowed: a 12 cm swing is below a 15 cm riser;
/// - the duty factor is at least [`CarefulGaitParams::duty_factor`]: the trot then has two
///   four-foot phases per cycle, so a foot that lands short or on a nose does not leave the trunk
///   on one diagonal;
/// - the steps are at most [`CarefulGaitParams::step_length`] long: the step frequency rises to
///   `V D_f / L` (at most the command limit), so that the swings are short too and a raised foot
///   is in the air for less time than the trunk takes to tip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarefulGaitParams {
    /// Change the cadence after strikes (default on; off: the cadence is the command's or the
    /// speed rule's only).
    pub enabled: bool,
    /// How long after the last strike the careful cadence is held \[s\] (default 5, about eight
    /// trot cycles; measured on the terrain suite's stairs with the values below, seeds 1–80
    /// crossed: 2 s 34/80, 5 s 48/80, 10 s 49/80).
    pub hold_time: f64,
    /// The time the cadence takes to move between the commanded and the careful one \[s\]
    /// (default 0.3, half a trot cycle: the CPG's frequency and the ellipse's height then change
    /// within a cycle without a jump).
    pub blend_time: f64,
    /// The lowest duty factor of the careful gait (default 0.70; measured on the stairs, seeds
    /// 1–80 crossed, with the other two changes: 0.60 15/80, 0.65 32/80, 0.70 48/80, 0.75
    /// 32/80). A gait that already stands longer keeps its own.
    pub duty_factor: f64,
    /// The longest step of the careful gait \[m\] (default 0.105, HyQ's; ∝ the stance height for
    /// other robots). Measured on the stairs at 0.35 m/s with D_f 0.70, seeds 1–80 crossed:
    /// 0.09 m 25/80, 0.095 m 42/80, 0.10 m 38/80, 0.102 m 50/80, 0.105 m 48/80, 0.11 m 42/80,
    /// 0.115 m 32/80, 0.125 m 15/80 (without the careful gait: 2/80). The middle of the range
    /// that crosses most, not its best point: three steps of 0.10 m are exactly one 0.30 m
    /// tread, and the feet then meet every riser at the same phase.
    pub step_length: f64,
}

impl Default for CarefulGaitParams {
    fn default() -> Self {
        Self { enabled: true, hold_time: 5.0, blend_time: 0.3, duty_factor: 0.70, step_length: 0.105 }
    }
}

/// The careful gait's cadence at the speed `speed` \[m/s\] ([`command_speed`]) for the cadence
/// `base` in force without it, with the command limits `max_step_height` \[m\] and
/// `max_step_frequency_hz` \[Hz\] ([`CarefulGaitParams`]; a non-finite speed is taken as zero). It
/// never lowers a step height, a duty factor or a frequency; the stance shift is `base`'s.
pub fn careful_cadence(
    base: &Cadence,
    speed: f64,
    p: &CarefulGaitParams,
    max_step_height: f64,
    max_step_frequency_hz: f64,
) -> Cadence {
    let duty_factor = base.duty_factor.max(p.duty_factor);
    let speed = if speed.is_finite() { speed.abs() } else { 0.0 };
    let frequency = (speed * duty_factor / p.step_length).min(max_step_frequency_hz);
    Cadence {
        step_frequency_hz: frequency.max(base.step_frequency_hz),
        duty_factor,
        step_height: base.step_height.max(max_step_height),
        stance_shift: base.stance_shift,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_trot_below_its_speed_and_the_flying_trot_at_its_anchor() {
        for v in [0.0, 0.2, 0.35] {
            let c = cadence_for_speed(Gait::Trot, v, HYQ_STANCE_HEIGHT);
            assert_eq!(
                c,
                Cadence {
                    step_frequency_hz: 0.35 * 0.55 / 0.12,
                    duty_factor: 0.55,
                    step_height: 0.08,
                    stance_shift: 0.0
                }
            );
        }
        let c = cadence_for_speed(Gait::Trot, 1.3, HYQ_STANCE_HEIGHT);
        assert!((1.3 * c.duty_factor / c.step_frequency_hz - 0.28).abs() < 1e-12, "{c:?}");
        assert_eq!((c.duty_factor, c.step_height), (0.45, 0.12));
    }

    #[test]
    fn the_cadence_is_continuous_and_the_step_length_fits_the_legs() {
        let mut last = cadence_for_speed(Gait::Trot, 0.0, HYQ_STANCE_HEIGHT);
        for k in 1..=3500 {
            let v = k as f64 * 1e-3;
            let c = cadence_for_speed(Gait::Trot, v, HYQ_STANCE_HEIGHT);
            assert!((c.step_frequency_hz - last.step_frequency_hz).abs() < 2e-3, "{v}: {c:?}");
            assert!((c.duty_factor - last.duty_factor).abs() < 2e-4, "{v}: {c:?}");
            assert!((c.step_height - last.step_height).abs() < 1e-4, "{v}: {c:?}");
            assert!((c.stance_shift - last.stance_shift).abs() < 3e-4, "{v}: {c:?}");
            if v <= 3.0 {
                assert!(v * c.duty_factor / c.step_frequency_hz <= 0.375 + 1e-12, "{v}: {c:?}");
            }
            last = c;
        }
    }

    #[test]
    fn a_smaller_robot_gets_the_froude_scaled_cadence() {
        let (hyq, small) = (
            cadence_for_speed(Gait::Trot, 1.3, HYQ_STANCE_HEIGHT),
            cadence_for_speed(Gait::Trot, 0.65, 0.25 * HYQ_STANCE_HEIGHT),
        );
        assert!((small.step_frequency_hz - 2.0 * hyq.step_frequency_hz).abs() < 1e-12);
        assert!((small.step_height - 0.25 * hyq.step_height).abs() < 1e-12);
        assert_eq!(small.duty_factor, hyq.duty_factor);
    }

    #[test]
    fn each_gait_has_its_own_cadence_and_the_pair_gaits_stand_on_one_pair_briefly() {
        let h = HYQ_STANCE_HEIGHT;
        assert_eq!(cadence_for_speed(Gait::Trot, 0.35, h), HYQ_CADENCE[0].cadence());
        for v in [0.0, 0.3, 2.0] {
            assert_eq!(cadence_for_speed(Gait::Walk, v, h), HYQ_WALK_CADENCE[0].cadence());
            let (pace, bound) = (cadence_for_speed(Gait::Pace, v, h), cadence_for_speed(Gait::Bound, v, h));
            assert_eq!(pace, bound);
            // One pair alone for (1 − D_f)/f of each half stride: 0.14 s, against 0.28 s at the trot's cadence.
            let single = (1.0 - pace.duty_factor) / pace.step_frequency_hz;
            assert!((single - 0.25 / 1.8).abs() < 1e-12, "{pace:?}");
        }
        // The walk keeps three feet down: no two legs swing at once below D_f 0.75.
        assert!(HYQ_WALK_CADENCE[0].duty_factor >= 0.75);
        // Froude scaling applies to every gait.
        let small = cadence_for_speed(Gait::Pace, 0.1, 0.25 * h);
        assert!((small.step_frequency_hz - 2.0 * 1.8).abs() < 1e-12 && (small.step_height - 0.02).abs() < 1e-12);
    }

    #[test]
    fn a_cadence_change_starts_at_its_cadence_and_arrives_with_the_pattern() {
        let (from, to) = (HYQ_CADENCE[0].cadence(), HYQ_PAIR_CADENCE[0].cadence());
        let change = CadenceChange { from, distance: 0.5 };
        assert_eq!(change.cadence(&to, 0.5), from);
        assert_eq!(change.cadence(&to, 0.0), to);
        let half = change.cadence(&to, 0.25);
        assert!((half.step_frequency_hz - 0.5 * (from.step_frequency_hz + to.step_frequency_hz)).abs() < 1e-12);
        assert!((half.duty_factor - 0.5 * (from.duty_factor + to.duty_factor)).abs() < 1e-12);
        // Nothing to cover, or a non-finite share: the new gait's cadence.
        assert_eq!(CadenceChange { from, distance: 0.0 }.cadence(&to, 0.0), to);
        assert_eq!(blend(&from, &to, f64::NAN), to);
    }

    #[test]
    fn the_careful_cadence_raises_supports_and_quickens_but_never_lowers() {
        let p = CarefulGaitParams::default();
        let trot = Cadence { step_frequency_hz: 1.6, duty_factor: 0.55, step_height: 0.12, stance_shift: 0.1 };
        let c = careful_cadence(&trot, 0.35, &p, 0.2, 4.0);
        assert_eq!(
            c,
            Cadence { step_frequency_hz: 0.35 * 0.7 / 0.105, duty_factor: 0.70, step_height: 0.2, stance_shift: 0.1 }
        );
        assert!((0.35 * c.duty_factor / c.step_frequency_hz - p.step_length).abs() < 1e-12);
        // Slower than the short steps need: the commanded frequency stays (so do standing and
        // a non-finite speed).
        for v in [0.0, 0.1, f64::NAN] {
            assert_eq!(careful_cadence(&trot, v, &p, 0.2, 4.0).step_frequency_hz, 1.6);
        }
        // The frequency stops at the command limit; a walk keeps its longer stance and a swing
        // above the limit stays.
        let walk = Cadence { step_frequency_hz: 1.0, duty_factor: 0.8, step_height: 0.25, stance_shift: 0.0 };
        let c = careful_cadence(&walk, 1.0, &p, 0.2, 4.0);
        assert_eq!((c.step_frequency_hz, c.duty_factor, c.step_height), (4.0, 0.8, 0.25));
        let fast = Cadence { step_frequency_hz: 4.5, ..walk };
        assert_eq!(careful_cadence(&fast, 1.0, &p, 0.2, 4.0).step_frequency_hz, 4.5);
    }
}
