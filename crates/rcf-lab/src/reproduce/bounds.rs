//! Static limits of a sustained lateral push for the push-recovery workspace (the report's "What
//! the push-recovery workspace allows"; the physical limit of any foot placement is
//! [`crate::limits`]).

use rcf_control::controller::ControllerParams;
use serde::Serialize;

/// Static limits of a sustained lateral push for the push-recovery workspace (see the report's
/// "What the push-recovery workspace allows").
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PushBounds {
    /// Height of the push and of the CoM above the ground \[m\].
    pub h: f64,
    /// Largest shift of the middle of a diagonal pair toward the push \[m\].
    pub d_diag: f64,
    /// The push the shifted diagonal balances statically, `m g d / h` \[N\].
    pub f_static_diag: f64,
    /// Estimated largest 1 s push that can still be caught afterwards with that shift,
    /// `F_static (1 + τ / T)`, `τ = √(h/g)`, `T` = 1 s (a LIP estimate) \[N\].
    pub f_1s_diag: f64,
    /// The outer feet stepped out fully: their distance from the centre line \[m\].
    pub d_outer: f64,
    /// The push four feet with the outer pair stepped out balance statically \[N\].
    pub f_static_outer: f64,
}

/// [`PushBounds`] for controller parameters `p`, robot mass `m` \[kg\] and gravity `g` \[m/s²\]. Two
/// diagonal feet cannot make a moment about the line through them: a sustained lateral push F at
/// height h needs the support line `F h / (m g)` beside the CoM. The outer foot can step out by
/// `max_offset`, the inner one in by `max_offset` or until it is `min_midline_distance` from the
/// centre line.
pub fn push_bounds(p: &ControllerParams, m: f64, g: f64) -> PushBounds {
    let pr = &p.push_recovery;
    let h = p.stance_height + rcf_dynamics::hyq::FOOT_RADIUS;
    let outer = pr.max_offset;
    let inner = pr.max_offset.min((p.stance_width - pr.min_midline_distance).max(0.0));
    let d_diag = (outer + inner) / 2.0;
    let f_static_diag = m * g * d_diag / h;
    let tau = (h / g).sqrt();
    let d_outer = p.stance_width + pr.max_offset;
    PushBounds {
        h,
        d_diag,
        f_static_diag,
        f_1s_diag: f_static_diag * (1.0 + tau / 1.0),
        d_outer,
        f_static_outer: m * g * d_outer / h,
    }
}
