//! The 3D replays of the figures' trials: `fig6_lateral_<F>N_<config>.html` per Fig. 6 push and
//! configuration, `fig7_pr_on.html` and `fig7_pr_off.html`, each from the push start, and
//! `fig8_rough_adaptive.html` / `fig8_rough_fixed.html`, the first terrain seed's walks.

use super::results::{Results, CONFIGS};
use crate::view::write_replay;
use anyhow::Result;
use std::path::Path;

/// A configuration's label as a file-name part (`PR + KA` → `pr_ka`).
fn slug(label: &str) -> String {
    label
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| !w.is_empty())
        .collect::<Vec<_>>()
        .join("_")
        .to_lowercase()
}

/// The replay file of Fig. 6's push of `force` \[N\] in configuration `config` (index into
/// [`CONFIGS`]).
pub fn fig6_file(force: f64, config: usize) -> String {
    format!("fig6_lateral_{force:.0}N_{}.html", slug(CONFIGS[config].label))
}

/// The replay file of Fig. 7's trial with push recovery on or off.
pub fn fig7_file(pr_on: bool) -> String {
    format!("fig7_pr_{}.html", if pr_on { "on" } else { "off" })
}

/// The replay file of Fig. 8's first-seed walk with the adaptive or the fixed step depth.
pub fn fig8_file(adaptive: bool) -> String {
    format!("fig8_rough_{}.html", if adaptive { "adaptive" } else { "fixed" })
}

/// Writes every recorded replay of Figs. 6, 7 and 8 into `out`.
pub fn write_replays(out: &Path, res: &Results) -> Result<()> {
    for p in &res.lateral.pushes {
        for (c, r) in p.replays.iter().enumerate() {
            if let Some(r) = r {
                let name = format!("Fig. 6: {:.0} N lateral push, {}", p.force, CONFIGS[c].label);
                write_replay(&out.join(fig6_file(p.force, c)), &r.clone().named(&name))?;
            }
        }
    }
    let rr = &res.roll_response;
    for (r, on) in rr.replays.iter().zip([true, false]) {
        if let Some(r) = r {
            let name = format!("Fig. 7: {:.0} N lateral push, PR {}", rr.force, if on { "on" } else { "off" });
            write_replay(&out.join(fig7_file(on)), &r.clone().named(&name))?;
        }
    }
    for (r, adaptive) in res.rough.replays.iter().zip([true, false]) {
        if let Some(r) = r {
            write_replay(&out.join(fig8_file(adaptive)), r)?;
        }
    }
    Ok(())
}
