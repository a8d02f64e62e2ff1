//! The force laws of the step, each written once.
//!
//! Every spring–damper of the step is evaluated at the end of the step, linearised in the
//! end-of-step velocity `v⁺` (see [`crate::world`]). A law is therefore used in two forms: its
//! value at a velocity (to decide the active set, and for the forces the step reports), and its
//! constant part and velocity slope (what the linearly implicit solve assembles). Both forms of
//! each law are here, next to each other.

use crate::config::{ContactParams, JointOptions};
use nalgebra::Vector3;

/// The ground-contact law of [`ContactParams`] for one step `dt`, with the springs stretched to
/// the end of the step (backward Euler): the penetration `δ⁺ = δ − dt u_n` and the tangential
/// stretch `s⁺ = s + dt u_t`, for the contact point's velocity `u` at `v⁺` (`u_n = nᵀu`, positive
/// apart; `u_t = u − n u_n`). Then
///
/// - normal: `f_n = k δ⁺ − c u_n = k δ − α u_n` with `α = c + dt k` ([`ContactLaw::normal_force`]);
///   negative means it would pull, and the active set switches the contact off;
/// - stick: `f_t = −k_t s⁺ − c_t u_t = −k_t s − β u_t` with `β = c_t + dt k_t`
///   ([`ContactLaw::stick_force`]);
/// - slip: on the cone `|f_t| = μ f_n` ([`Slip`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ContactLaw {
    /// Normal stiffness `k` \[N/m\].
    pub stiffness: f64,
    /// Implicit normal damping `α = c + dt k` \[N·s/m\]: the slope of `f_n` in `−u_n`.
    pub normal_damping: f64,
    /// Tangential (stick) stiffness `k_t` \[N/m\].
    pub tangential_stiffness: f64,
    /// Implicit tangential damping `β = c_t + dt k_t` \[N·s/m\]: the slope of the stick force in
    /// `−u_t`.
    pub tangential_damping: f64,
    /// Coulomb coefficient `μ` \[-\].
    pub friction: f64,
    /// The time step `dt` \[s\] the springs are stretched over.
    pub dt: f64,
}

impl ContactLaw {
    /// The law of `p` for the step `dt`.
    pub fn new(p: &ContactParams, dt: f64) -> Self {
        Self {
            stiffness: p.stiffness,
            normal_damping: p.damping + dt * p.stiffness,
            tangential_stiffness: p.tangential_stiffness,
            tangential_damping: p.tangential_damping + dt * p.tangential_stiffness,
            friction: p.friction,
            dt,
        }
    }

    /// The normal spring at the start of the step, `k δ` \[N\] (the constant part of `f_n`).
    #[inline]
    pub fn normal_spring(&self, penetration: f64) -> f64 {
        self.stiffness * penetration
    }

    /// The normal force `f_n = k δ − α u_n` \[N\] at the normal velocity `u_n`.
    #[inline]
    pub fn normal_force(&self, penetration: f64, un: f64) -> f64 {
        self.normal_spring(penetration) - self.normal_damping * un
    }

    /// The stick spring at the start of the step, `−k_t s` \[N\] (the constant part of `f_t`).
    #[inline]
    pub fn stick_spring(&self, stretch: &Vector3<f64>) -> Vector3<f64> {
        -self.tangential_stiffness * stretch
    }

    /// The stick force `f_t = −k_t s − β u_t` \[N\] at the tangential velocity `u_t`.
    #[inline]
    pub fn stick_force(&self, stretch: &Vector3<f64>, ut: &Vector3<f64>) -> Vector3<f64> {
        self.stick_spring(stretch) - self.tangential_damping * ut
    }

    /// The tangential force of a touching contact in `regime` (not [`Regime::Off`]) as the solve
    /// assembles it: `f_t(u) = force0 − B_t u` (see [`TangentialSlope`]).
    pub fn tangential_slope(&self, regime: &Regime, normal: &Vector3<f64>, stretch: &Vector3<f64>) -> TangentialSlope {
        match regime {
            Regime::Slip(s) => TangentialSlope {
                beta: s.gamma,
                gamma: s.gamma,
                dir: s.dir,
                force0: s.dir * s.mag + s.offset(normal) * s.gamma,
            },
            _ => TangentialSlope {
                beta: self.tangential_damping,
                gamma: 0.0,
                dir: Vector3::zeros(),
                force0: self.stick_spring(stretch),
            },
        }
    }

    /// The regime a contact wants at the velocity `u` of its point at the latest `v⁺`, given the
    /// regime the solve assumed (`current`), its start-of-step penetration `δ` and its stretch
    /// `s` (the return mapping of the stick–slip law):
    ///
    /// - off if `f_n ≤ 0` (it would pull) or if it ends the step apart (`δ⁺ ≤ 0`); but a point
    ///   that approaches (`δ ≤ 0`) and is on stays on while it pushes, even if its force stops it
    ///   just short of the surface (otherwise on and off alternate until the pass cap);
    /// - stick if the stick force lies in the cone `|f_t| ≤ μ f_n`;
    /// - else slip along the stick force, with `|f_t| = μ f_n`; a slip whose direction reverses
    ///   against `current`'s is tried as stick first (the linearisation about the old direction
    ///   cannot follow a reversal).
    pub fn wanted_regime(
        &self,
        current: &Regime,
        normal: &Vector3<f64>,
        penetration: f64,
        stretch: &Vector3<f64>,
        u: &Vector3<f64>,
    ) -> Regime {
        let (un, ut) = split(normal, u);
        let pen1 = penetration - self.dt * un;
        let fnorm = self.normal_force(penetration, un);
        let approaching_on = penetration <= 0.0 && !matches!(current, Regime::Off);
        if fnorm <= 0.0 || (pen1 <= 0.0 && !approaching_on) {
            return Regime::Off;
        }
        let ft = self.stick_force(stretch, &ut);
        let (nft, cone) = (ft.norm(), self.friction * fnorm);
        if nft <= cone {
            return Regime::Stick;
        }
        let dir = ft / nft;
        match current {
            Regime::Slip(s) if s.dir.dot(&dir) < 0.0 => Regime::Stick,
            _ => Regime::Slip(Slip { dir, mag: cone, gamma: self.tangential_damping * cone / nft, u_ref: ut }),
        }
    }

    /// The contact's forces at the velocity `u` of its point at `v⁺` in `regime`: the normal
    /// force `f_n` \[N\], the tangential force `f_t` \[N\] and the stretch `s⁺` \[m\] of the
    /// tangential spring at the end of the step (in slip the anchor is dragged so that
    /// `k_t s⁺ = −f_t`). All zero when off.
    pub fn forces(
        &self,
        regime: &Regime,
        normal: &Vector3<f64>,
        penetration: f64,
        stretch: &Vector3<f64>,
        u: &Vector3<f64>,
    ) -> (f64, Vector3<f64>, Vector3<f64>) {
        if *regime == Regime::Off {
            return (0.0, Vector3::zeros(), Vector3::zeros());
        }
        let (un, ut) = split(normal, u);
        let fnorm = self.normal_force(penetration, un);
        match regime {
            Regime::Slip(s) => {
                let ft = s.force(normal, &ut);
                (fnorm, ft, -ft / self.tangential_stiffness)
            }
            _ => (fnorm, self.stick_force(stretch, &ut), stretch + ut * self.dt),
        }
    }
}

/// `(u_n, u_t)`: the normal and tangential parts of `u` for the unit normal `n`.
#[inline]
fn split(n: &Vector3<f64>, u: &Vector3<f64>) -> (f64, Vector3<f64>) {
    let un = n.dot(u);
    (un, u - n * un)
}

/// The tangential force of a touching contact as the linearly implicit solve assembles it:
/// `f_t(u) = force0 − B_t u` with `B_t = β P_t − γ d dᵀ` (`P_t = I − n nᵀ`). Stick:
/// `β = c_t + dt k_t`, `γ = 0`, `force0 = −k_t s`. Slip: `β = γ` (see [`Slip`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TangentialSlope {
    /// `β` \[N·s/m\].
    pub beta: f64,
    /// `γ` \[N·s/m\].
    pub gamma: f64,
    /// `d`, the unit slip direction (zero in stick).
    pub dir: Vector3<f64>,
    /// `force0` \[N\].
    pub force0: Vector3<f64>,
}

/// A slipping contact's Coulomb force, linearised in the tangential velocity `u` about `u_ref`:
/// `f_t(u) = mag dir − γ (P_t − dir dirᵀ)(u − u_ref)`, `P_t` the tangent projector.
/// `γ = β mag / |g|` is the derivative of the return mapping `mag g/|g|` of the trial stick force
/// `g = −k_t s − β u_t`, `β = c_t + dt k_t`: the force turns with the sliding velocity within the
/// solve, so the passes converge (`γ = 0` before the first pass has evaluated it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Slip {
    /// Unit direction of the force (tangent).
    pub dir: Vector3<f64>,
    /// Magnitude `μ f_n` \[N\] (of the previous pass, or of the previous step's normal force).
    pub mag: f64,
    /// `γ` \[N·s/m\].
    pub gamma: f64,
    /// The tangential velocity `u_ref` \[m/s\] the force is linearised about.
    pub u_ref: Vector3<f64>,
}

impl Slip {
    /// The part of `u_ref` across the slip, `(P_t − dir dirᵀ) u_ref` \[m/s\]: with it,
    /// `f_t(u) = mag dir + γ offset − γ (P_t − dir dirᵀ) u`.
    #[inline]
    fn offset(&self, n: &Vector3<f64>) -> Vector3<f64> {
        self.u_ref - n * n.dot(&self.u_ref) - self.dir * self.dir.dot(&self.u_ref)
    }

    /// The force `f_t(u_t)` \[N\] at the tangential velocity `u_t`.
    #[inline]
    fn force(&self, n: &Vector3<f64>, ut: &Vector3<f64>) -> Vector3<f64> {
        let du = ut - self.u_ref + n * n.dot(&self.u_ref);
        self.dir * self.mag - (du - self.dir * self.dir.dot(&du)) * self.gamma
    }
}

/// A slipping contact's force is updated between passes when its direction turns by more than
/// this (≈ 0.6°) or its magnitude changes by more than [`SLIP_MAG_TOL`] (relative).
const SLIP_DIR_TOL: f64 = 1e-2;
/// See [`SLIP_DIR_TOL`].
const SLIP_MAG_TOL: f64 = 2e-2;

/// Contact regime during one step's solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Regime {
    /// No force.
    Off,
    /// Normal spring–damper and tangential stick spring–damper.
    Stick,
    /// Normal spring–damper and the Coulomb force on the cone.
    Slip(Slip),
}

impl Regime {
    /// Whether `wanted` (evaluated at the latest `v⁺`) differs enough from `self` to solve again:
    /// another kind, or a slip force that turned or changed size. Without the slip check the
    /// Coulomb force would keep the direction of the onset of sliding while the sliding velocity
    /// turns, and could push a sliding point forwards.
    pub fn differs(&self, wanted: &Regime) -> bool {
        match (self, wanted) {
            (Regime::Off, Regime::Off) | (Regime::Stick, Regime::Stick) => false,
            (Regime::Slip(a), Regime::Slip(b)) => {
                (b.dir - a.dir).norm() > SLIP_DIR_TOL || (b.mag - a.mag).abs() > SLIP_MAG_TOL * a.mag.max(1.0)
            }
            _ => true,
        }
    }
}

/// The regularised Coulomb joint friction `τ_f(q̇) = −f tanh(q̇/ε)` linearised about the
/// start-of-step rate `q̇_k`:
///
/// ```text
/// τ_f(q̇⁺) ≈ τ_k − σ (q̇⁺ − q̇_k),   τ_k = −f tanh(q̇_k/ε),   σ = f/ε sech²(q̇_k/ε)
/// ```
///
/// (`ε` = [`JointOptions::friction_velocity`]). The solve adds `σ` to the joint's damping and
/// `τ_k + σ q̇_k` ([`FrictionLinearisation::offset`]) to its explicit torque; the ground truth
/// reports [`FrictionLinearisation::at`] `q̇⁺`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FrictionLinearisation {
    /// `τ_k` \[N·m\].
    pub torque: f64,
    /// `σ` \[N·m·s/rad\].
    pub slope: f64,
    /// `q̇_k` \[rad/s\].
    pub about: f64,
}

impl FrictionLinearisation {
    /// The linearisation for the friction `f` \[N·m\] about `qd` \[rad/s\]; `None` without friction
    /// (`f = 0`).
    #[inline]
    pub fn new(friction: f64, opts: &JointOptions, qd: f64) -> Option<Self> {
        if friction > 0.0 {
            let th = (qd / opts.friction_velocity).tanh();
            let slope = friction / opts.friction_velocity * (1.0 - th * th);
            Some(Self { torque: -friction * th, slope, about: qd })
        } else {
            None
        }
    }

    /// The constant part `τ_k + σ q̇_k` \[N·m\] of the affine torque `τ_k + σ q̇_k − σ q̇⁺`.
    #[inline]
    pub fn offset(&self) -> f64 {
        self.torque + self.slope * self.about
    }

    /// The linearised torque \[N·m\] at `qd`.
    #[inline]
    pub fn at(&self, qd: f64) -> f64 {
        self.torque - self.slope * (qd - self.about)
    }
}

/// A position limit as a one-sided spring–damper for one step `dt`, stretched to the end of the
/// step like the contacts: `τ = k (q_lim − q) − (c + dt k) q̇⁺` ([`LimitLaw::torque`]), on while
/// the joint ends the step beyond the limit and the torque pushes it back
/// ([`LimitLaw::wants_on`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LimitLaw {
    /// Stiffness `k` \[N·m/rad\] ([`JointOptions::limit_stiffness`]).
    pub stiffness: f64,
    /// Implicit damping `c + dt k` \[N·m·s/rad\] (`c` = [`JointOptions::limit_damping`]).
    pub damping: f64,
    /// The time step `dt` \[s\].
    pub dt: f64,
}

impl LimitLaw {
    /// The law of `opts` for the step `dt`.
    pub fn new(opts: &JointOptions, dt: f64) -> Self {
        Self { stiffness: opts.limit_stiffness, damping: opts.limit_damping + dt * opts.limit_stiffness, dt }
    }

    /// The limit torque \[N·m\] for the limit `limit` at the start-of-step position `q` and the
    /// end-of-step rate `qd`.
    #[inline]
    pub fn torque(&self, limit: f64, q: f64, qd: f64) -> f64 {
        self.stiffness * (limit - q) - self.damping * qd
    }

    /// Whether the limit should act: the joint ends the step beyond it (`q + dt q̇⁺`) and its
    /// torque pushes the joint back (never pulls it into the limit).
    #[inline]
    pub fn wants_on(&self, limit: f64, lower: bool, q: f64, qd: f64) -> bool {
        let q1 = q + self.dt * qd;
        let tau = self.torque(limit, q, qd);
        if lower {
            q1 < limit && tau > 0.0
        } else {
            q1 > limit && tau < 0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> ContactLaw {
        ContactLaw::new(&ContactParams::default(), 1e-3)
    }

    /// The normal force is the spring at the end of the step plus the damper: `k δ⁺ − c u_n`.
    #[test]
    fn normal_force_is_the_end_of_step_spring_damper() {
        let (l, p) = (law(), ContactParams::default());
        let (pen, un) = (2e-3, -0.1);
        let expected = p.stiffness * (pen - 1e-3 * un) - p.damping * un;
        assert!((l.normal_force(pen, un) - expected).abs() < 1e-9);
    }

    /// Pulling, inside and outside the cone, a reversal: the four outcomes of the return mapping.
    #[test]
    fn wanted_regime_follows_the_stick_slip_law() {
        let l = law();
        let n = Vector3::z();
        let pen = 2e-3;
        let zero = Vector3::zeros();
        // Separating fast: would pull.
        assert_eq!(l.wanted_regime(&Regime::Stick, &n, pen, &zero, &Vector3::new(0.0, 0.0, 1.0)), Regime::Off);
        // At rest, no stretch: sticks.
        assert_eq!(l.wanted_regime(&Regime::Stick, &n, pen, &zero, &zero), Regime::Stick);
        // Sliding fast along x: slips against the sliding, on the cone.
        let u = Vector3::new(1.0, 0.0, 0.0);
        let Regime::Slip(s) = l.wanted_regime(&Regime::Stick, &n, pen, &zero, &u) else { panic!("slip") };
        assert!((s.dir - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-12);
        assert!((s.mag - l.friction * l.normal_force(pen, 0.0)).abs() < 1e-9);
        // The same sliding seen from a slip the other way: tried as stick first.
        let back = Regime::Slip(Slip { dir: Vector3::x(), ..s });
        assert_eq!(l.wanted_regime(&back, &n, pen, &zero, &u), Regime::Stick);
    }

    /// The slip force at `u_ref` is `mag dir`, whatever `γ`; the assembled form agrees with it.
    #[test]
    fn slip_force_forms_agree() {
        let n = Vector3::z();
        let s = Slip { dir: Vector3::new(0.6, 0.8, 0.0), mag: 100.0, gamma: 50.0, u_ref: Vector3::new(0.3, -0.2, 0.0) };
        assert!((s.force(&n, &s.u_ref) - s.dir * s.mag).norm() < 1e-12);
        let t = law().tangential_slope(&Regime::Slip(s), &n, &Vector3::zeros());
        let u = Vector3::new(-0.1, 0.4, 0.0);
        let b_u = u * t.beta - n * (t.beta * n.dot(&u)) - t.dir * (t.gamma * t.dir.dot(&u));
        assert!((t.force0 - b_u - s.force(&n, &u)).norm() < 1e-9);
    }

    /// The linearised friction has the value and slope of `−f tanh(q̇/ε)` at `q̇_k`.
    #[test]
    fn friction_linearisation_is_tangent() {
        let opts = JointOptions::default();
        assert!(FrictionLinearisation::new(0.0, &opts, 0.1).is_none());
        let (f, qd) = (2.0, 0.004);
        let fl = FrictionLinearisation::new(f, &opts, qd).unwrap();
        let tau = |x: f64| -f * (x / opts.friction_velocity).tanh();
        assert_eq!(fl.at(qd), tau(qd));
        let h = 1e-7;
        let numeric = (tau(qd + h) - tau(qd - h)) / (2.0 * h);
        assert!((fl.at(qd + 1.0) - fl.at(qd) - numeric).abs() < 1e-5);
        assert!((fl.offset() - fl.slope * 1.0 - fl.at(1.0)).abs() < 1e-12);
    }

    /// A limit pushes back only beyond the limit and never pulls.
    #[test]
    fn limit_acts_beyond_and_pushes_back() {
        let l = LimitLaw::new(&JointOptions::default(), 1e-3);
        // Lower limit 0: at −1 mrad at rest it pushes up; moving away fast it would pull.
        assert!(l.wants_on(0.0, true, -1e-3, 0.0));
        assert!(!l.wants_on(0.0, true, -1e-3, 10.0));
        assert!(!l.wants_on(0.0, true, 1e-3, 0.0));
        assert!(l.wants_on(0.0, false, 1e-3, 0.0));
        assert!((l.torque(0.0, -1e-3, 0.0) - 20.0).abs() < 1e-12);
    }
}
