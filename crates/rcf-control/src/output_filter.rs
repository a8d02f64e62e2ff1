//! The touchdown-adaptive output filters of Sec. III-A, Eqs. (7)–(9), in the horizontal frame.
//!
//! During swing the filter output tracks the oscillator's primitive; once the primitive drops
//! below the step depth `z_td` the output moves with the stance velocity `−V` instead, which cuts
//! the ellipse at `z_td` (the paper's Fig. 4, right). Beyond the paper, [`SwingStart`] starts
//! each swing where its foot is (a DEVIATION of Eq. (7)'s catch-up at lift-off).

use nalgebra::Vector3;

/// How `z_td` is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepDepthMode {
    /// `z_td = 0`: the paper's non-adaptive mode (the ellipse is always cut at its origin height).
    Fixed,
    /// `z_td` is set at each detected touchdown (the paper's adaptive mode).
    Adaptive,
}

/// Filter parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterParams {
    /// Tracking gain `K_c` of Eq. (7) \[1/s\] (default 60).
    pub k_c: f64,
    /// Sigmoid sharpness `b_f` of Eqs. (8)–(9), on `(z̄_p − z_td)/H_s` (default 50).
    pub b_f: f64,
    /// Clamp of each component of `Ẋ_f` \[m/s\] (default 10, as the lab used).
    pub max_rate: f64,
    /// With the adaptive step depth: how far below the primitive `z_td` follows a foot that has
    /// found no ground by `z̄_p ≤ −0.4 H_s` \[m\] (`Some(0.005)`: the notes' lab rule, "keep going
    /// down slowly"; default `None`: the stance starts at the ellipse's bottom). Measured on
    /// lateral pushes with the pendulum stance model, `examples/push_table.rs --search-depth`:
    /// neutral.
    pub search_depth: Option<f64>,
    /// Fixed or adaptive step depth (default adaptive).
    pub mode: StepDepthMode,
    /// Each swing starts where its foot is along its travel and rises before it moves forward
    /// ([`SwingStart`]; default on; off: Eq. (7) alone, the paper's).
    pub swing_from_foot: bool,
}

impl Default for FilterParams {
    fn default() -> Self {
        Self {
            k_c: 60.0,
            b_f: 50.0,
            max_rate: 10.0,
            search_depth: None,
            mode: StepDepthMode::Adaptive,
            swing_from_foot: true,
        }
    }
}

/// One leg's filter state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegFilter {
    /// `X_f` \[m\], horizontal frame, relative to the ellipse origin.
    pub pos: Vector3<f64>,
    /// `Ẋ_f` \[m/s\].
    pub vel: Vector3<f64>,
    /// `Ẍ_f` \[m/s²\] (finite difference of `Ẋ_f` over the tick).
    pub acc: Vector3<f64>,
    /// Step depth `z_td` \[m\] relative to the ellipse origin.
    pub z_td: f64,
    /// A touchdown has been accepted in the current step cycle (the leg is in stance).
    pub touched_down: bool,
    /// The current swing has passed its highest point.
    pub descending: bool,
}

impl LegFilter {
    /// A filter at `pos` with `z_td = 0`.
    pub fn new(pos: Vector3<f64>) -> Self {
        Self { pos, vel: Vector3::zeros(), acc: Vector3::zeros(), z_td: 0.0, touched_down: false, descending: false }
    }
}

/// Eq. (8): `σ_f1 = 1 / (1 + e^{−b_f (z̄_p − z_td)/H_s})`. (The paper prints Eq. (8) twice and writes
/// `z_id` in Eq. (9): typos for the same `z̄_p − z_td`.)
#[inline]
pub fn sigma_f1(b_f: f64, z_p: f64, z_td: f64, h_s: f64) -> f64 {
    1.0 / (1.0 + (-b_f * (z_p - z_td) / h_s).exp())
}
/// Eq. (9): `σ_f2 = 1 / (1 + e^{+b_f (z̄_p − z_td)/H_s})`.
#[inline]
pub fn sigma_f2(b_f: f64, z_p: f64, z_td: f64, h_s: f64) -> f64 {
    1.0 / (1.0 + (b_f * (z_p - z_td) / h_s).exp())
}

impl LegFilter {
    /// Advances the filter by `dt` given the primitive `x_p`, its rate `xd_p` (relative to the
    /// ellipse origin), the step height `h_s` and the stance velocity `v` of the trunk over the
    /// ground (horizontal frame; the feet move with `−V`).
    pub fn step(
        &mut self,
        p: &FilterParams,
        dt: f64,
        x_p: &Vector3<f64>,
        xd_p: &Vector3<f64>,
        h_s: f64,
        v: &Vector3<f64>,
    ) {
        let z_td = match p.mode {
            StepDepthMode::Fixed => 0.0,
            StepDepthMode::Adaptive => self.z_td,
        };
        let s1 = sigma_f1(p.b_f, x_p.z, z_td, h_s);
        let s2 = sigma_f2(p.b_f, x_p.z, z_td, h_s);
        // Eq. (7): Ẋ_f = (Ẋ_p + K_c (X_p − X_f)) σ_f1 − V σ_f2.
        let mut xd = (xd_p + (x_p - self.pos) * p.k_c) * s1 - v * s2;
        xd = xd.map(|c| c.clamp(-p.max_rate, p.max_rate));
        self.acc = (xd - self.vel) / dt;
        self.vel = xd;
        self.pos += xd * dt;
    }

    /// Adaptive step depth (lab practice, see the implementation notes), called every tick with
    /// the primitive height `z_p`, its rate `zd_p`, `h_s`, and the leg's confirmed contact
    /// events: `touchdown` (the foot has carried load for the confirmation time while it
    /// descends) and `unloaded` (the foot has carried none for that time).
    ///
    /// A small state machine:
    /// - in stance, lift-off happens when the primitive rises back above `z_td`; `z_td` is then
    ///   reset below the ellipse (`−2 H_s`) so that the swing can reach down into a hole;
    /// - a stance whose foot unloads while the primitive still descends was a false touchdown (a
    ///   brush against the ground, or a foot lifted by the trunk's roll): it is rejected, and the
    ///   leg searches on as a swing;
    /// - once the swing has passed its top (the primitive descends), a touchdown sets `z_td` to
    ///   the current primitive height (the stance starts where the ground was found);
    /// - no contact by the bottom of the ellipse: the stance starts there; with `search_depth`
    ///   `Some(d)` (the notes' lab rule, d = 0.005 m), from `z_p ≤ −0.4 H_s` on the foot keeps going
    ///   down slowly, `z_td = z_p − d`, until a touchdown or the bottom.
    pub fn adapt(&mut self, z_p: f64, zd_p: f64, h_s: f64, touchdown: bool, unloaded: bool, search_depth: Option<f64>) {
        if self.touched_down {
            let lift_off = zd_p > 0.0 && z_p > self.z_td;
            let false_touchdown = unloaded && zd_p < 0.0;
            if lift_off || false_touchdown {
                self.touched_down = false;
                self.descending = !lift_off;
                self.z_td = -2.0 * h_s;
            }
            return;
        }
        if zd_p < 0.0 {
            self.descending = true;
        }
        if !self.descending {
            return;
        }
        let bottom_reached = zd_p >= 0.0;
        if (touchdown && z_p < 0.5 * h_s) || bottom_reached {
            self.z_td = z_p;
            self.touched_down = true;
        } else if let Some(d) = search_depth.filter(|_| z_p <= -0.4 * h_s) {
            self.z_td = z_p - d;
        }
    }
}

/// Where a swing starts (DEVIATION, beyond the paper; docs/paper-map.md Sec. III-A): the lag of
/// the filter's output behind the primitive at lift-off, along the leg's travel, spread over the
/// swing's forward progress.
///
/// Eq. (7) catches a lag up at the rate `K_c` (17 ms), in every direction at once. A stance that
/// started away from the primitive's landing point (a touchdown cut early on higher ground, a
/// swing stopped by a face) ends away from its lift-off point, and the next swing then lunges
/// along the ground toward the primitive before it has risen. Here the lag's part along the step
/// direction is added back to the primitive and removed in proportion to the ellipse's forward
/// progress `(1 + u)/2` (the CPG's normalised `u`, [`crate::cpg`]), so that the swing starts
/// where the foot is, rises first (the ellipse leaves its rear end vertically) and lands where the
/// primitive lands. The lateral part is left to Eq. (7): it holds the capture point's steps (the
/// lateral primitive `ȳ` of Eq. 2), which are due at once; a leg that does not travel (stepping in
/// place) is the paper's.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SwingStart {
    /// The filter's output minus the primitive at lift-off, along the step direction \[m\].
    lag: Vector3<f64>,
    /// The forward progress at lift-off and the furthest reached since, in \[0, 1\].
    progress: (f64, f64),
    /// The leg swings (from its lift-off on).
    swinging: bool,
}

impl SwingStart {
    /// The offset added to the primitive this tick and its rate, given whether the leg was in
    /// stance last tick, whether its primitive `x_p` now rises above the step depth (`lifting`),
    /// the CPG's `u` and `u̇`, the leg's unit step direction `dir` (horizontal; zero when it does
    /// not travel) and the filter's output `x_f` (all relative to the ellipse origin). Zero in
    /// stance.
    pub fn update(
        &mut self,
        stance: bool,
        lifting: bool,
        u: f64,
        du: f64,
        dir: &Vector3<f64>,
        x_f: &Vector3<f64>,
        x_p: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let progress = (0.5 * (1.0 + u)).clamp(0.0, 1.0);
        if stance {
            self.swinging = lifting;
            let along = (x_f.x - x_p.x) * dir.x + (x_f.y - x_p.y) * dir.y;
            self.lag = Vector3::new(dir.x, dir.y, 0.0) * along;
            self.progress = (progress, progress);
        }
        let (p0, reached) = self.progress;
        // A lift-off at the front end (within 0.1 % of the progress) has no swing left to spread
        // a lag over.
        if !self.swinging || 1.0 - p0 < 1e-3 {
            return (Vector3::zeros(), Vector3::zeros());
        }
        let rate = if progress > reached { 0.5 * du } else { 0.0 };
        self.progress.1 = progress.max(reached);
        let left = (1.0 - self.progress.1) / (1.0 - p0);
        (self.lag * left, -self.lag * (rate / (1.0 - p0)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A filter that has passed its swing's top and descends (the search phase).
    fn descending() -> LegFilter {
        LegFilter { descending: true, z_td: -0.16, ..LegFilter::new(Vector3::zeros()) }
    }

    #[test]
    fn a_swing_starts_at_its_foot_along_its_travel_and_lands_where_its_primitive_lands() {
        let mut a = SwingStart::default();
        let x = Vector3::x();
        let foot = Vector3::new(-0.20, 0.01, 0.07);
        let prim = |u: f64| Vector3::new(0.05 * u, 0.0, 0.1 * (1.0 - u * u).sqrt());
        // In stance nothing is added.
        assert_eq!(a.update(true, false, -1.0, 0.0, &x, &foot, &prim(-1.0)), (Vector3::zeros(), Vector3::zeros()));
        // Lift-off: the target starts at the foot along the travel; sideways and in height it is
        // the primitive's.
        let u0 = -0.9;
        let (off, _) = a.update(true, true, u0, 5.0, &x, &foot, &prim(u0));
        assert!((prim(u0) + off - Vector3::new(foot.x, 0.0, prim(u0).z)).norm() < 1e-12, "{off:?}");
        // The lag shrinks with the forward progress (halfway there at halfway), and the rate is
        // the offset's derivative.
        let (du, dt) = (5.0, 1e-4);
        let (mid, rate) = a.update(false, true, 0.05, du, &x, &foot, &prim(0.05));
        let (next, _) = a.update(false, true, 0.05 + du * dt, du, &x, &foot, &prim(0.05 + du * dt));
        assert!((mid - off * 0.5).norm() < 1e-12, "{mid:?} {off:?}");
        assert!(((next - mid) / dt - rate).norm() < 1e-9, "{rate:?}");
        // It is gone at the ellipse's front end and stays gone while u turns back below it.
        assert_eq!(a.update(false, true, 1.0, 0.0, &x, &foot, &prim(1.0)).0, Vector3::zeros());
        assert_eq!(a.update(false, true, 0.8, -5.0, &x, &foot, &prim(0.8)), (Vector3::zeros(), Vector3::zeros()));
        // A leg stepping in place, or lifting off at the front end, adds nothing (no division by
        // a vanishing progress).
        let mut b = SwingStart::default();
        let none = (Vector3::zeros(), Vector3::zeros());
        assert_eq!(b.update(true, true, u0, 5.0, &Vector3::zeros(), &foot, &prim(u0)), none);
        assert_eq!(b.update(false, true, 0.0, 5.0, &Vector3::zeros(), &foot, &prim(0.0)), none);
        assert_eq!(b.update(true, true, 1.0, 0.0, &x, &foot, &prim(1.0)), none);
    }

    #[test]
    fn a_touchdown_sets_the_step_depth_and_a_bounce_is_rejected() {
        let h = 0.08;
        let mut f = descending();
        f.adapt(0.01, -0.5, h, true, false, None);
        assert!(f.touched_down && f.z_td == 0.01, "{f:?}");
        // Unloaded while the primitive still descends: a false touchdown, the leg searches on.
        f.adapt(0.0, -0.5, h, false, true, None);
        assert!(!f.touched_down && f.descending && f.z_td == -2.0 * h, "{f:?}");
        // A real touchdown after it, then lift-off when the primitive rises above z_td.
        f.adapt(-0.01, -0.5, h, true, false, None);
        assert!(f.touched_down && f.z_td == -0.01);
        f.adapt(-0.02, -0.1, h, false, true, None);
        assert!(!f.touched_down, "an unloaded foot is rejected only by the controller's window");
        let mut g = descending();
        g.adapt(-0.01, -0.5, h, true, false, None);
        g.adapt(0.0, 0.3, h, false, false, None);
        assert!(!g.touched_down && !g.descending && g.z_td == -2.0 * h, "{g:?}");
    }

    #[test]
    fn without_ground_the_foot_keeps_going_down_only_with_a_search_depth() {
        let h = 0.08;
        // Above −0.4 H_s nothing changes; below it z_td follows 5 mm under the primitive.
        let mut f = descending();
        f.adapt(-0.02, -0.5, h, false, false, Some(0.005));
        assert_eq!(f.z_td, -0.16);
        f.adapt(-0.04, -0.5, h, false, false, Some(0.005));
        assert!((f.z_td - (-0.045)).abs() < 1e-15, "{}", f.z_td);
        // Without it, the step depth stays until the bottom, where the stance starts.
        let mut g = descending();
        g.adapt(-0.04, -0.5, h, false, false, None);
        assert_eq!(g.z_td, -0.16);
        g.adapt(-0.08, 0.0, h, false, false, None);
        assert!(g.touched_down && g.z_td == -0.08);
    }
}
