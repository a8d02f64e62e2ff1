//! The summary "paper vs measured": one [`Row`] per result, its verdict from [`super::results`].

use super::results::{
    scan_step, Depth, LateralPushes, Limits, NarrowStance, Results, RollResponse, RoughTerrain, StepCurves, TableI,
    YawComparison, CONFIGS,
};
use crate::experiments::PushOutcome;
use serde::Serialize;

/// One row of the summary: what the paper reports, what we measured, whether they agree.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Experiment and condition.
    pub experiment: String,
    /// The paper's result.
    pub paper: String,
    /// Ours.
    pub measured: String,
    /// The paper's claim holds in our measurement.
    pub matches: bool,
}

/// "held" or "fell".
pub(super) fn held_text(held: bool) -> &'static str {
    if held {
        "held"
    } else {
        "fell"
    }
}

/// "held" or "fell" for a trial.
pub(super) fn outcome_text(o: &PushOutcome) -> &'static str {
    held_text(!o.fell)
}

/// A yaw displacement in the prose and the summary: "54.9°", "356.6° (fell)".
pub(super) fn yaw_text(o: &PushOutcome) -> String {
    format!("{:.1}°{}", o.yaw_displacement.abs().to_degrees(), if o.fell { " (fell)" } else { "" })
}

/// The paper's yaw displacements (PR on, PR off) at a torque of Table I: "23.5°", "31.5°" (a
/// dash for a torque the paper did not try).
pub(super) fn paper_yaw_text(y: &YawComparison) -> (String, String) {
    match y.paper() {
        Some((on, off)) => (format!("{on:.1}°"), format!("{off:.1}°")),
        None => ("—".into(), "—".into()),
    }
}

/// The summary rows of every experiment (`quick`: the run had reduced sizes).
pub fn summary_rows(res: &Results, quick: bool) -> Vec<Row> {
    let mut rows = table_i_rows(&res.table_i);
    rows.extend(lateral_rows(&res.lateral, &res.limits, quick));
    rows.push(narrow_row(&res.narrow));
    rows.push(roll_row(&res.roll_response));
    rows.push(rough_row(&res.rough));
    rows.push(step_row(&res.step));
    rows
}

fn table_i_rows(t: &TableI) -> Vec<Row> {
    t.lf_rh
        .iter()
        .map(|y| {
            let (paper_on, paper_off) = paper_yaw_text(y);
            Row {
                experiment: format!("Table I: yaw torque {:.0} N·m, PR on / off", y.torque),
                paper: format!("{paper_on} / {paper_off}"),
                measured: format!("{} / {}", yaw_text(&y.pr_on), yaw_text(&y.pr_off)),
                matches: y.pr_reduces_yaw(),
            }
        })
        .collect()
}

/// "PR + KA held, PR only fell, neither fell".
fn configs_text(held: [bool; 3]) -> String {
    CONFIGS.iter().zip(held).map(|(c, h)| format!("{} {}", c.label, held_text(h))).collect::<Vec<_>>().join(", ")
}

fn lateral_rows(l: &LateralPushes, limits: &Limits, quick: bool) -> Vec<Row> {
    let mut rows: Vec<Row> = l
        .pushes
        .iter()
        .map(|p| Row {
            experiment: format!("Fig. 6: lateral push {:.0} N, 1 s", p.force),
            paper: configs_text(p.paper_held()),
            measured: configs_text(p.held()),
            matches: p.matches_paper(),
        })
        .collect();
    let [a, b, c] = l.noisy_400;
    rows.push(Row {
        experiment: format!("Fig. 6: lateral push 400 N, 1 s, noisy sensors ({} trials: seeds × both pairs)", a.tried),
        paper: "PR + KA held, PR only held, neither fell".into(),
        measured: format!("held: PR + KA {a}, PR only {b}, neither {c}"),
        matches: l.noisy_matches_paper(),
    });
    // "PR + KA 250 N (13/24 held; 0.31 × limit), PR only 300 N (13/24; 0.38), …"
    let margins: Vec<String> = CONFIGS
        .iter()
        .zip(&l.scans)
        .enumerate()
        .map(|(i, (c, s))| {
            let (held, ratio) = if i == 0 { (" held", " × limit") } else { ("", "") };
            format!(
                "{} {:.0} N ({}{held}; {:.2}{ratio})",
                c.label,
                s.margin,
                s.held,
                limits.lateral_ratio(s.margin, None)
            )
        })
        .collect();
    rows.push(Row {
        experiment: format!(
            "Lateral push, 1 s, both pairs: every push held up to ({:.0} N steps)",
            scan_step(l.scans[0].forces())
        ),
        paper: "PR + KA ≥ 600 N, PR only ≥ 500 N, neither < 400 N".into(),
        measured: format!(
            "{}{}; physical limit {:.0} N",
            margins.join(", "),
            if quick { " (quick scan)" } else { "" },
            limits.lateral_push_1s_n
        ),
        matches: l.margins_match_paper(),
    });
    rows.push(phase_scan_row(l, limits, quick));
    rows
}

/// The lateral margins over pushes at several phases of the gait ([`super::results::PhaseScan`]).
fn phase_scan_row(l: &LateralPushes, limits: &Limits, quick: bool) -> Row {
    let s = &l.phase_scans;
    let margins: Vec<String> = CONFIGS
        .iter()
        .zip(s)
        .enumerate()
        .map(|(i, (c, p))| {
            let (median, ratio) = if i == 0 { ("median ", " × limit") } else { ("", "") };
            let r = limits.lateral_ratio(p.margin, None);
            format!("{} {:.0} N ({median}{:.0} N; {r:.2}{ratio})", c.label, p.margin, p.median)
        })
        .collect();
    let order = if l.phase_margins_in_paper_order() { "holds" } else { "does not hold" };
    Row {
        experiment: format!(
            "Lateral push, 1 s, both pairs × {} push phases (every {:.4} cycle from each pair's swing start): every push held up to ({:.0} N steps)",
            s[0].phases.len(),
            scan_step(s[0].phases.iter().copied()),
            scan_step(l.scans[0].forces())
        ),
        paper: "PR + KA ≥ 600 N, PR only ≥ 500 N, neither < 400 N".into(),
        measured: format!(
            "{}; the paper's order neither < PR only ≤ PR + KA {order}{}",
            margins.join(", "),
            if quick { " (quick scan)" } else { "" }
        ),
        matches: l.phase_margins_match_paper(),
    }
}

fn narrow_row(n: &NarrowStance) -> Row {
    Row {
        experiment: "Narrow stance, PR off: largest lateral push held".into(),
        paper: "120 N".into(),
        measured: format!(
            "{:.0} N (all pushes up to it held; scan step {:.0} N)",
            n.margin,
            scan_step(n.scan.iter().map(|p| p.force))
        ),
        matches: n.matches_paper(),
    }
}

fn roll_row(r: &RollResponse) -> Row {
    Row {
        experiment: format!("Fig. 7: roll under a {:.0} N push, PR on vs off", r.force),
        paper: "PR on: roll recovers; PR off: roll grows (falls)".into(),
        measured: format!(
            "PR on {} (max roll {:.1}°), PR off {} (max roll {:.1}°)",
            outcome_text(&r.pr_on),
            r.pr_on.max_roll.to_degrees(),
            outcome_text(&r.pr_off),
            r.pr_off.max_roll.to_degrees()
        ),
        matches: r.matches_paper(),
    }
}

fn rough_row(r: &RoughTerrain) -> Row {
    let n = r.seeds.len();
    Row {
        experiment: format!("Fig. 8: rough terrain, {n} seeds: runs past x = 1 m, adaptive / fixed z_td"),
        paper: "adaptive crosses; fixed never passes x = 1 m (match: most adaptive runs cross, no fixed run)".into(),
        measured: format!(
            "adaptive {}/{n} (mean furthest x {:.2} m), fixed {}/{n} (mean {:.2} m)",
            r.past_1m(Depth::Adaptive),
            r.mean_furthest(Depth::Adaptive),
            r.past_1m(Depth::Fixed),
            r.mean_furthest(Depth::Fixed)
        ),
        matches: r.matches_paper(),
    }
}

fn step_row(s: &StepCurves) -> Row {
    Row {
        experiment: "Fig. 4: step depth z_td at LF's first touchdown on a 5 cm step".into(),
        paper: "the ellipse is cut where the foot meets the obstacle".into(),
        measured: match s.z_td {
            Some(z) => format!("z_td = {z:.3} m"),
            None => "LF never reached the step".into(),
        },
        matches: s.matches_paper(),
    }
}

/// The summary as a Markdown table.
pub fn summary_table(rows: &[Row]) -> String {
    let mut s = String::from("| experiment | paper | measured | matches |\n|---|---|---|---|\n");
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {} |\n",
            r.experiment,
            r.paper,
            r.measured,
            if r.matches { "yes" } else { "**no**" }
        );
    }
    s
}
