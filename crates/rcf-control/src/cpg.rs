//! CPG-inspired trajectory generation, Sec. III-A: four coupled oscillators (Eqs. 1–6) and the
//! touchdown-adaptive output filters (Eqs. 7–9), in the horizontal frame.
//!
//! The oscillators are integrated in normalised coordinates `u = 2 x̄ / L_s`, `w = z̄ / H_s`
//! (and `ȳ` as is). Substituting `x̄ = u L_s / 2`, `z̄ = w H_s` into Eqs. (1) and (3) gives exactly
//! `u̇ = α r u + ω w`, `ẇ = γ r w − ω u + Σ_j C_ij w_j` with `r = 1 − u² − w²` (the `H_i / H_j`
//! factor of the coupling term is what makes this exact), so this is the paper's system, not an
//! approximation — and it stays well defined when `L_s = 0` (stepping in place) or when `L_s`,
//! `H_s` change between ticks. The test `normalised_form_is_eqs_1_and_3` checks the equivalence.

use thiserror::Error;

/// Leg order of the paper (coupling matrix, capture points): 1 = LF, 2 = RF, 3 = LH, 4 = RH.
pub const LEGS: [&str; 4] = ["LF", "RF", "LH", "RH"];

/// A gait: the coupling matrix ℂ of Eq. (3) (Righetti & Ijspeert 2008, the paper's ref. \[21\]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gait {
    /// Diagonal pairs (LF+RH, RF+LH) in phase, the pairs in anti-phase.
    Trot,
    /// Lateral sequence walk (quarter phases).
    Walk,
    /// Lateral pairs (LF+LH, RF+RH) in phase.
    Pace,
    /// Front pair and hind pair in phase.
    Bound,
}

/// Bad CPG parameters.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CpgError {
    /// A gait name that does not exist.
    #[error("unknown gait '{0}': expected trot, walk, pace or bound")]
    UnknownGait(String),
    /// A parameter outside its range.
    #[error("CPG parameter {name} = {value}: expected {expected}")]
    OutOfRange {
        /// The parameter.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The valid range.
        expected: &'static str,
    },
}

impl Gait {
    /// Parses `trot`, `walk`, `pace`, `bound`.
    pub fn from_name(name: &str) -> Result<Self, CpgError> {
        match name.to_ascii_lowercase().as_str() {
            "trot" => Ok(Gait::Trot),
            "walk" => Ok(Gait::Walk),
            "pace" => Ok(Gait::Pace),
            "bound" => Ok(Gait::Bound),
            _ => Err(CpgError::UnknownGait(name.to_string())),
        }
    }

    /// The gait's phase pattern: how far each leg's cycle lags LF's, in cycles (LF, RF, LH, RH).
    /// Trot, pace and bound are Righetti & Ijspeert's pairs; the walk is the lateral-sequence walk
    /// LF → RH → RF → LH a quarter cycle apart.
    pub fn phase_lags(&self) -> [f64; 4] {
        match self {
            Gait::Trot => [0.0, 0.5, 0.5, 0.0],
            Gait::Pace => [0.0, 0.5, 0.0, 0.5],
            Gait::Bound => [0.0, 0.0, 0.5, 0.5],
            Gait::Walk => [0.0, 0.5, 0.75, 0.25],
        }
    }

    /// The in-phase part ℂ of the gait's coupling (rows and columns LF, RF, LH, RH), before the
    /// coupling gain: `cos 2π(ψ_j − ψ_i)` of [`Self::phase_lags`]. For trot, pace and bound this
    /// is exactly the notes' ±1 matrix (and their whole coupling); see [`Coupling`].
    pub fn coupling(&self) -> [[f64; 4]; 4] {
        Coupling::from_lags(&self.phase_lags()).in_phase
    }
}

/// The coupling of Eq. (3) for a phase pattern `ψ` (each leg's lag behind LF in cycles):
/// `ẇ_i += k Σ_j (ℂ_ij w_j + 𝕊_ij u_j)` with `ℂ_ij = cos Δ_ij`, `𝕊_ij = −sin Δ_ij`,
/// `Δ_ij = 2π(ψ_j − ψ_i)` the angle by which leg `j` should lead leg `i`.
///
/// Why: on the unit cycle (`u = −cos θ`, `w = sin θ`) a term `k X` in `ẇ_i` turns leg `i` at
/// `θ̇_i += k cos θ_i X`; with `X = sin(θ_j − Δ_ij)` (leg `j`'s state moved back by the offset
/// it should have) the cycle average is `(k/2) sin(θ_j − θ_i − Δ_ij)`, a Kuramoto pull to the
/// pattern whose stiffness is the same for every offset. The notes' ±1 matrices are the case
/// `Δ ∈ {0, π}` (`𝕊 = 0`): a pure `w`-coupling only produces `(k/2) ℂ_ij sin(θ_j − θ_i)`,
/// which has no stiffness at a quarter-phase offset (`cos(±π/2) = 0`) — why the notes' walk
/// matrix leaves the front pair's phase against the hind pair's free and locks elsewhere.
/// DEVIATION (beyond the paper): the quadrature part `𝕊` and patterns other than the four gaits
/// (used while a gait changes, see [`step_lags_toward`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupling {
    /// `ℂ_ij`, multiplying `w_j` (the paper's coupling matrix).
    pub in_phase: [[f64; 4]; 4],
    /// `𝕊_ij`, multiplying `u_j` (zero for trot, pace and bound).
    pub quadrature: [[f64; 4]; 4],
}

impl Coupling {
    /// The coupling that locks the pattern `lags` (cycles behind LF, per leg).
    pub fn from_lags(lags: &[f64; 4]) -> Self {
        let mut k = Coupling { in_phase: [[0.0; 4]; 4], quadrature: [[0.0; 4]; 4] };
        for i in 0..4 {
            for j in 0..4 {
                if i != j {
                    let (c, s) = cycle_cos_sin(lags[j] - lags[i]);
                    k.in_phase[i][j] = c;
                    k.quadrature[i][j] = -s;
                }
            }
        }
        k
    }
}

/// `(cos 2πx, sin 2πx)`, exact at quarter cycles (so the gaits' matrices are exactly ±1 and 0).
fn cycle_cos_sin(x: f64) -> (f64, f64) {
    let q = 4.0 * x.rem_euclid(1.0);
    if q.fract() == 0.0 {
        return [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][q as usize % 4];
    }
    let (s, c) = (std::f64::consts::TAU * x).sin_cos();
    (c, s)
}

/// One tick of a gait change: each lag moves toward `target`'s by at most `max_step` cycles, the
/// shorter way round; a lag half a cycle away is delayed (moves up), so that between trot, pace
/// and bound every leg passes through a pattern with four distinct footfall times (trot → pace
/// passes the walk). A lag within `max_step` of its target takes it exactly.
pub fn step_lags_toward(lags: &[f64; 4], target: &[f64; 4], max_step: f64) -> [f64; 4] {
    let mut out = *target;
    for i in 0..4 {
        // The signed way to go, in (−½, ½].
        let d = 0.5 - (0.5 - (target[i] - lags[i])).rem_euclid(1.0);
        if d.abs() > max_step {
            out[i] = (lags[i] + max_step.copysign(d)).rem_euclid(1.0);
        }
    }
    out
}

/// The largest of the legs' lag differences between two patterns, each the shorter way round
/// the cycle \[cycles, in \[0, ½\]\].
pub fn pattern_distance(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    (0..4).map(|i| (0.5 - (0.5 - (b[i] - a[i])).rem_euclid(1.0)).abs()).fold(0.0, f64::max)
}

/// Parameters of the oscillator network (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CpgParams {
    /// The phase pattern the coupling locks: each leg's lag behind LF in cycles
    /// ([`Gait::phase_lags`]; in between two gaits while the gait changes).
    pub lags: [f64; 4],
    /// Step length `L_s` \[m\] (≥ 0; 0 = stepping in place).
    pub step_length: f64,
    /// Step height `H_s` per leg \[m\] (> 0).
    pub step_height: [f64; 4],
    /// Duty factor `D_f` ∈ (0, 1).
    pub duty_factor: f64,
    /// Step frequency \[Hz\] (> 0). Eq. (4)'s `π V_f / L_s` is `π f / D_f`; see [`CpgParams::from_speed`].
    pub step_frequency_hz: f64,
    /// Convergence gain `α` of Eq. (1) \[1/s\] (default 40, the lab's).
    pub alpha: f64,
    /// Convergence gain `β` of Eq. (2) \[1/s\] (default 40; used with the stable sign, see the
    /// DEVIATION).
    pub beta: f64,
    /// Convergence gain `γ` of Eq. (3) \[1/s\] (default 40, the lab's).
    pub gamma: f64,
    /// Sigmoid sharpness `b_p` of Eqs. (5)–(6), on `z̄ / H_s` (default 50).
    pub b_p: f64,
    /// Coupling gain multiplying ℂ \[1/s\] (default 0.5).
    pub coupling_gain: f64,
}

impl Default for CpgParams {
    /// The paper's trot: L_s 0.12 m, H_s 0.08 m, D_f 0.55, V_f 0.35 m/s (f = 1.604 Hz).
    fn default() -> Self {
        Self::from_speed(Gait::Trot, 0.35, 0.12, 0.08, 0.55)
    }
}

impl CpgParams {
    /// Parameters from the paper's user inputs (`V_f`, `L_s`, `H_s`, `D_f`). The period of
    /// Eq. (4)'s limit cycle is `L_s / (V_f D_f)`, so `f = V_f D_f / L_s`.
    pub fn from_speed(gait: Gait, forward_velocity: f64, step_length: f64, step_height: f64, duty_factor: f64) -> Self {
        Self {
            lags: gait.phase_lags(),
            step_length,
            step_height: [step_height; 4],
            duty_factor,
            step_frequency_hz: forward_velocity * duty_factor / step_length,
            alpha: 40.0,
            beta: 40.0,
            gamma: 40.0,
            b_p: 50.0,
            coupling_gain: 0.5,
        }
    }

    /// Checks every range; the error names the parameter.
    pub fn validate(&self) -> Result<(), CpgError> {
        let check = |name, value: f64, ok: bool, expected| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(CpgError::OutOfRange { name, value, expected })
            }
        };
        check("step_length", self.step_length, self.step_length >= 0.0, "≥ 0 m")?;
        for h in self.step_height {
            check("step_height", h, h > 0.0, "> 0 m")?;
        }
        check("duty_factor", self.duty_factor, self.duty_factor > 0.0 && self.duty_factor < 1.0, "in (0, 1)")?;
        check("step_frequency_hz", self.step_frequency_hz, self.step_frequency_hz > 0.0, "> 0 Hz")?;
        check("alpha", self.alpha, self.alpha > 0.0, "> 0")?;
        check("beta", self.beta, self.beta >= 0.0, "≥ 0")?;
        check("gamma", self.gamma, self.gamma > 0.0, "> 0")?;
        check("b_p", self.b_p, self.b_p >= 0.0, "≥ 0")?;
        for l in self.lags {
            check("lags", l, true, "finite, in cycles")?;
        }
        check("coupling_gain", self.coupling_gain, self.coupling_gain >= 0.0, "≥ 0")?;
        Ok(())
    }

    /// Stance angular rate `π f / D_f` = Eq. (4)'s `π V_f / L_s` \[rad/s\].
    pub fn omega_stance(&self) -> f64 {
        std::f64::consts::PI * self.step_frequency_hz / self.duty_factor
    }
    /// Swing angular rate `π f / (1 − D_f)` = Eq. (4)'s `π V_f / L_s · D_f / (1 − D_f)` \[rad/s\].
    pub fn omega_swing(&self) -> f64 {
        std::f64::consts::PI * self.step_frequency_hz / (1.0 - self.duty_factor)
    }
}

/// Eq. (5): `σ_p1 = 1 / (1 + e^{−b_p z̄/H_s})` (normalised by the step height, see the notes).
#[inline]
pub fn sigma_1(b: f64, zn: f64) -> f64 {
    1.0 / (1.0 + (-b * zn).exp())
}
/// Eq. (6): `σ_p2 = 1 / (1 + e^{+b_p z̄/H_s})`.
#[inline]
pub fn sigma_2(b: f64, zn: f64) -> f64 {
    1.0 / (1.0 + (b * zn).exp())
}

/// The oscillators' state: normalised `u = 2x̄/L_s`, `w = z̄/H_s`, and `ȳ` \[m\], per leg.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CpgState {
    /// `2 x̄ / L_s` per leg.
    pub u: [f64; 4],
    /// `z̄ / H_s` per leg.
    pub w: [f64; 4],
    /// `ȳ` per leg \[m\].
    pub y: [f64; 4],
}

impl CpgState {
    /// The small anti-phase seed that locks a trot: LF, RH at (+ε, −ε), RF, LH at (−ε, +ε).
    pub fn seed() -> Self {
        Self::seed_on(&Gait::Trot.phase_lags())
    }

    /// A small seed already in the pattern `lags`: LF at (+ε, −ε), each other leg that point
    /// turned back by its lag (exact at quarter cycles: the trot's seed is [`Self::seed`]). A
    /// seed in another gait's pattern can stay there: trot is an equilibrium of the pace and
    /// bound networks (every leg's coupling input is then ∓ its own `w`).
    pub fn seed_on(lags: &[f64; 4]) -> Self {
        let (e, mut s) = (1e-4, Self::default());
        for i in 0..4 {
            // θ_i = θ_LF − 2πψ_i with u = −cos θ, w = sin θ.
            let (c, sn) = cycle_cos_sin(lags[i]);
            s.u[i] = e * c + e * sn;
            s.w[i] = -e * c + e * sn;
        }
        s
    }

    fn axpy(&self, k: f64, d: &CpgState) -> CpgState {
        let mut s = *self;
        for i in 0..4 {
            s.u[i] += k * d.u[i];
            s.w[i] += k * d.w[i];
            s.y[i] += k * d.y[i];
        }
        s
    }
}

/// Time derivative of the oscillator network. `dy_c` are the capture-point offsets `Δy_c` \[m\].
pub fn derivative(p: &CpgParams, s: &CpgState, dy_c: &[f64; 4]) -> CpgState {
    derivative_with(p, &Coupling::from_lags(&p.lags), s, dy_c)
}

/// [`derivative`] with the coupling of `p.lags` already built.
fn derivative_with(p: &CpgParams, k: &Coupling, s: &CpgState, dy_c: &[f64; 4]) -> CpgState {
    let (ws, wf) = (p.omega_stance(), p.omega_swing());
    let mut d = CpgState::default();
    for i in 0..4 {
        let (u, w) = (s.u[i], s.w[i]);
        let r = 1.0 - u * u - w * w;
        // Eq. (4): ω = π V_f/L_s (D_f/(1−D_f) σ_p1 + σ_p2), with Eqs. (5)–(6).
        let omega = wf * sigma_1(p.b_p, w) + ws * sigma_2(p.b_p, w);
        let mut coupling = 0.0;
        for j in 0..4 {
            coupling += k.in_phase[i][j] * s.w[j] + k.quadrature[i][j] * s.u[j];
        }
        // Eq. (1) in normalised form.
        d.u[i] = p.alpha * r * u + omega * w;
        // Eq. (3) in normalised form: the coupling Σ ℂ_ij (H_i/H_j) z̄_j divided by H_i (plus the
        // quadrature part of [`Coupling`], zero for trot, pace and bound).
        d.w[i] = p.gamma * r * w - omega * u + p.coupling_gain * coupling;
        // DEVIATION from Eq. (2): ẏ = β(ȳ + Δy_c) with β > 0 diverges; we use the stable
        // first-order convergence ẏ = −|β|(ȳ − Δy_c) to the capture-point offset.
        d.y[i] = -p.beta.abs() * (s.y[i] - dy_c[i]);
    }
    d
}

/// The oscillator network of Eqs. (1)–(6).
#[derive(Debug, Clone, PartialEq)]
pub struct Cpg {
    /// Parameters (validated on construction and on [`Cpg::set_params`]).
    params: CpgParams,
    /// The coupling of `params.lags`, rebuilt when they change.
    coupling: Coupling,
    /// State, carried between ticks.
    pub state: CpgState,
    /// RK4 sub-steps per tick (the limit cycle is stiff for large α and b_p).
    pub substeps: usize,
}

impl Cpg {
    /// A network at the seed state.
    pub fn new(params: CpgParams) -> Result<Self, CpgError> {
        params.validate()?;
        let coupling = Coupling::from_lags(&params.lags);
        Ok(Self { params, coupling, state: CpgState::seed_on(&params.lags), substeps: 4 })
    }
    /// The parameters.
    pub fn params(&self) -> &CpgParams {
        &self.params
    }
    /// Changes the parameters (validated; on error the old ones stay).
    pub fn set_params(&mut self, p: CpgParams) -> Result<(), CpgError> {
        p.validate()?;
        if p.lags != self.params.lags {
            self.coupling = Coupling::from_lags(&p.lags);
        }
        self.params = p;
        Ok(())
    }
    /// Locks the network to `gait`'s pattern from now on (a gait that starts, not a change).
    pub fn set_pattern(&mut self, gait: Gait) {
        self.params.lags = gait.phase_lags();
        self.coupling = Coupling::from_lags(&self.params.lags);
    }
    /// Advances by `dt` \[s\] with RK4 sub-steps.
    pub fn step(&mut self, dt: f64, dy_c: &[f64; 4]) {
        let h = dt / self.substeps as f64;
        let (p, k) = (&self.params, &self.coupling);
        for _ in 0..self.substeps {
            let s = self.state;
            let k1 = derivative_with(p, k, &s, dy_c);
            let k2 = derivative_with(p, k, &s.axpy(0.5 * h, &k1), dy_c);
            let k3 = derivative_with(p, k, &s.axpy(0.5 * h, &k2), dy_c);
            let k4 = derivative_with(p, k, &s.axpy(h, &k3), dy_c);
            let mut n = s;
            for i in 0..4 {
                n.u[i] += h / 6.0 * (k1.u[i] + 2.0 * k2.u[i] + 2.0 * k3.u[i] + k4.u[i]);
                n.w[i] += h / 6.0 * (k1.w[i] + 2.0 * k2.w[i] + 2.0 * k3.w[i] + k4.w[i]);
                n.y[i] += h / 6.0 * (k1.y[i] + 2.0 * k2.y[i] + 2.0 * k3.y[i] + k4.y[i]);
            }
            self.state = n;
        }
    }
    /// The network's time derivative at its state ([`derivative`] with the cached coupling).
    pub fn derivative(&self, dy_c: &[f64; 4]) -> CpgState {
        derivative_with(&self.params, &self.coupling, &self.state, dy_c)
    }
    /// Leg `i`'s primitive relative to its ellipse origin: `(x̄, ȳ, z̄)` \[m\] and its rate.
    pub fn primitive(&self, i: usize, dy_c: &[f64; 4]) -> ([f64; 3], [f64; 3]) {
        let p = &self.params;
        let d = self.derivative(dy_c);
        let (hl, hs) = (0.5 * p.step_length, p.step_height[i]);
        ([self.state.u[i] * hl, self.state.y[i], self.state.w[i] * hs], [d.u[i] * hl, d.y[i], d.w[i] * hs])
    }
    /// Puts the network on its locked limit cycle: integrates it from the small seed (offline:
    /// the oscillators do not depend on the robot) for at least `settle` seconds, then on until
    /// leg 1 (LF) reaches its touchdown point (phase π), so that a gait starts with one set of legs
    /// planted and the other about to lift off, instead of spiralling out from zero amplitude
    /// with every leg undecided between swing and stance. Bounded; allocation-free.
    pub fn start_on_cycle(&mut self, dt: f64, settle: f64) {
        self.state = CpgState::seed_on(&self.params.lags);
        let zero = [0.0; 4];
        let n_settle = (settle / dt).ceil() as usize;
        for _ in 0..n_settle {
            self.step(dt, &zero);
        }
        let period = 1.0 / self.params.step_frequency_hz;
        let n_max = (2.0 * period / dt).ceil() as usize;
        let mut last = self.phase(0);
        for _ in 0..n_max {
            self.step(dt, &zero);
            let ph = self.phase(0);
            if last < std::f64::consts::PI && ph >= std::f64::consts::PI {
                break;
            }
            last = ph;
        }
    }

    /// True while leg `i`'s oscillator is in its swing half (`z̄ > 0`).
    pub fn in_swing(&self, i: usize) -> bool {
        self.state.w[i] > 0.0
    }
    /// Phase of leg `i` on its limit cycle \[rad\], 0 at lift-off (u = −1, w = 0), π/2 at the top.
    pub fn phase(&self, i: usize) -> f64 {
        let (u, w) = (self.state.u[i], self.state.w[i]);
        // At lift-off the foot is at the back (u = −1) and rises; the cycle runs clockwise in (u, w).
        (w).atan2(-u).rem_euclid(std::f64::consts::TAU)
    }
}
