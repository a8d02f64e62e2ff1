//! The report of another engine compared with rcf-sim's: the summary side by side, and every
//! measured quantity where the two engines disagree — one held and the other fell, or the values
//! more than [`DISAGREE_FRACTION`] apart (the rule of `rcf engines-compare`).

use super::results::{Depth, HeldCount, LateralPush, PairScan, Results, RollResponse, YawComparison, CONFIGS};
use super::summary::Row;
use crate::engines_compare::{cell, outcome_disagreement, relative_difference, DISAGREE_FRACTION};
use crate::experiments::PushOutcome;
use serde::Serialize;

/// One summary row on both engines.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SummaryPair {
    /// Experiment and condition.
    pub experiment: String,
    /// The paper's result.
    pub paper: String,
    /// rcf-sim's measurement and whether it matches the paper.
    pub rcf_sim: (String, bool),
    /// The other engine's.
    pub other: (String, bool),
}

/// One measured quantity on both engines.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Item {
    /// What was measured: "Table I LF/RH 100 N·m, PR on".
    pub what: String,
    /// On rcf-sim.
    pub rcf_sim: String,
    /// On the other engine.
    pub other: String,
    /// How they disagree ("held vs fell", "+35 %"), or empty.
    pub disagreement: String,
}

/// The comparison of two runs of the experiments.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// The summary rows, rcf-sim's beside the other engine's.
    pub summary: Vec<SummaryPair>,
    /// Every measured quantity compared.
    pub items: Vec<Item>,
}

impl Comparison {
    /// The comparison of rcf-sim's results `sim` (summary `sim_rows`) with another engine's.
    pub fn of(sim: &Results, sim_rows: &[Row], other: &Results, rows: &[Row]) -> Self {
        let summary = sim_rows
            .iter()
            .zip(rows)
            .map(|(a, b)| SummaryPair {
                experiment: a.experiment.clone(),
                paper: a.paper.clone(),
                rcf_sim: (a.measured.clone(), a.matches),
                other: (b.measured.clone(), b.matches),
            })
            .collect();
        let mut c = Items::default();
        c.table_i(sim, other);
        c.lateral(sim, other);
        c.narrow(sim, other);
        c.roll("Fig. 7", &sim.roll_response, &other.roll_response);
        c.terrain(sim, other);
        c.beyond(sim, other);
        Self { summary, items: c.0 }
    }

    /// The items where the engines disagree.
    pub fn disagreements(&self) -> impl Iterator<Item = &Item> {
        self.items.iter().filter(|i| !i.disagreement.is_empty())
    }

    /// The report's last section; `other` names the engine.
    pub fn markdown(&self, other: &str) -> String {
        let mark = |m: bool| if m { "yes" } else { "**no**" };
        let mut s = format!(
            "## Engines compared: rcf-sim and {other}\n\n\
             The same experiments on rcf-sim, run by the same command. Summary, side by side:\n\n\
             | experiment | paper | rcf-sim | matches | {other} | matches |\n|---|---|---|---|---|---|\n"
        );
        for r in &self.summary {
            s += &format!(
                "| {} | {} | {} | {} | {} | {} |\n",
                r.experiment,
                r.paper,
                r.rcf_sim.0,
                mark(r.rcf_sim.1),
                r.other.0,
                mark(r.other.1)
            );
        }
        let n = self.disagreements().count();
        s += &format!(
            "\n{n} of the {} measured quantities below disagree (one engine held and the other fell, or the values \
             are more than {:.0} % apart):\n\n| measured | rcf-sim | {other} | disagreement |\n|---|---|---|---|\n",
            self.items.len(),
            100.0 * DISAGREE_FRACTION
        );
        for i in self.disagreements() {
            s += &format!("| {} | {} | {} | {} |\n", i.what, i.rcf_sim, i.other, i.disagreement);
        }
        s
    }
}

/// The items as they are compared.
#[derive(Default)]
struct Items(Vec<Item>);

impl Items {
    fn push(&mut self, what: String, rcf_sim: String, other: String, disagreement: String) {
        self.0.push(Item { what, rcf_sim, other, disagreement });
    }

    /// A push trial (a torque when `yaw`). When both fell, a difference is in how far the fallen
    /// robot went (the trial watches on after the fall), and is named so.
    fn outcome(&mut self, what: String, yaw: bool, a: &PushOutcome, b: &PushOutcome) {
        let mut d = outcome_disagreement(yaw, a, b);
        if a.fell && b.fell && !d.is_empty() {
            d = format!("both fell; after the fall {d}");
        }
        self.push(what, cell(yaw, a), cell(yaw, b), d);
    }

    /// A number, shown with `unit` and `digits` decimals.
    fn value(&mut self, what: String, unit: &str, digits: usize, a: f64, b: f64) {
        let d = if a == 0.0 && b != 0.0 {
            "zero on rcf-sim".to_string()
        } else {
            relative_difference(a, b).map(|r| format!("{:+.0} %", 100.0 * r)).unwrap_or_default()
        };
        self.push(what, format!("{a:.digits$} {unit}"), format!("{b:.digits$} {unit}"), d);
    }

    /// Pushes held of pushes tried: a disagreement when most held on one engine only, or the
    /// counts are more than [`DISAGREE_FRACTION`] of the trials apart.
    fn count(&mut self, what: String, a: HeldCount, b: HeldCount) {
        let apart = a.held.abs_diff(b.held) as f64 > DISAGREE_FRACTION * a.tried.max(1) as f64;
        let d = if a.most_held() != b.most_held() || apart { format!("{a} vs {b} held") } else { String::new() };
        self.push(what, format!("{a} held"), format!("{b} held"), d);
    }

    fn yaw_rows(&mut self, what: &str, a: &[YawComparison], b: &[YawComparison]) {
        for (x, y) in a.iter().zip(b) {
            self.outcome(format!("{what} {:.0} N·m, PR on", x.torque), true, &x.pr_on, &y.pr_on);
            self.outcome(format!("{what} {:.0} N·m, PR off", x.torque), true, &x.pr_off, &y.pr_off);
        }
    }

    fn table_i(&mut self, a: &Results, b: &Results) {
        self.yaw_rows("Table I LF/RH (KA on)", &a.table_i.lf_rh, &b.table_i.lf_rh);
        self.yaw_rows("Table I LF/RH (KA off)", &a.table_i.ka_off, &b.table_i.ka_off);
        self.yaw_rows("Table I RF/LH (KA on)", &a.table_i.rf_lh, &b.table_i.rf_lh);
    }

    fn lateral_rows(&mut self, what: &str, a: &[LateralPush], b: &[LateralPush]) {
        for (x, y) in a.iter().zip(b) {
            for (c, conf) in CONFIGS.iter().enumerate() {
                let w = format!("{what} {:.0} N, {}", x.force, conf.label);
                self.outcome(w, false, &x.outcomes[c], &y.outcomes[c]);
            }
        }
    }

    fn scan(&mut self, what: &str, a: &PairScan, b: &PairScan) {
        self.value(format!("{what}: margin, both pairs"), "N", 0, a.margin, b.margin);
        for (k, pair) in ["LF/RH", "RF/LH"].iter().enumerate() {
            let w = format!("{what}: margin, {pair}");
            self.value(w, "N", 0, a.margin_per_pair[k], b.margin_per_pair[k]);
        }
    }

    fn lateral(&mut self, a: &Results, b: &Results) {
        let (l, m) = (&a.lateral, &b.lateral);
        self.lateral_rows("Fig. 6", &l.pushes, &m.pushes);
        for (c, conf) in CONFIGS.iter().enumerate() {
            let w = format!("Fig. 6 unpushed control, {}", conf.label);
            let word = |fell: bool| if fell { "fell" } else { "held" }.to_string();
            let (x, y) = (l.control_fell[c], m.control_fell[c]);
            let d = if x != y { format!("{} vs {}", word(x), word(y)) } else { String::new() };
            self.push(w, word(x), word(y), d);
            self.scan(&format!("lateral scan, {}", conf.label), &l.scans[c], &m.scans[c]);
            self.count(format!("400 N, noisy sensors, {}", conf.label), l.noisy_400[c], m.noisy_400[c]);
        }
    }

    fn roll(&mut self, what: &str, a: &RollResponse, b: &RollResponse) {
        let deg = |o: &PushOutcome| o.max_roll.to_degrees();
        for (pr, x, y) in [("on", &a.pr_on, &b.pr_on), ("off", &a.pr_off, &b.pr_off)] {
            let w = format!("{what} {:.0} N, PR {pr}: largest roll", a.force);
            let d = if x.fell != y.fell {
                outcome_disagreement(false, x, y)
            } else {
                relative_difference(deg(x), deg(y)).map(|r| format!("{:+.0} %", 100.0 * r)).unwrap_or_default()
            };
            let text = |o: &PushOutcome| format!("{}, {:.1}°", if o.fell { "fell" } else { "held" }, deg(o));
            self.push(w, text(x), text(y), d);
        }
    }

    fn narrow(&mut self, a: &Results, b: &Results) {
        let (n, m) = (&a.narrow, &b.narrow);
        self.value("narrow stance: lateral margin, PR off".into(), "N", 0, n.margin, m.margin);
        self.yaw_rows("narrow stance: Table I", &n.table_i, &m.table_i);
        self.lateral_rows("narrow stance: Fig. 6", &n.pushes, &m.pushes);
        self.roll("narrow stance: Fig. 7", &n.roll_response, &m.roll_response);
    }

    fn terrain(&mut self, a: &Results, b: &Results) {
        let (r, s) = (&a.rough, &b.rough);
        for (d, name) in [(Depth::Adaptive, "adaptive"), (Depth::Fixed, "fixed")] {
            let n = r.seeds.len();
            let count = |past: usize| HeldCount { held: past, tried: n };
            self.count(format!("Fig. 8 {name}: walks past 1 m"), count(r.past_1m(d)), count(s.past_1m(d)));
            self.count(format!("Fig. 8 {name}: walks without a fall"), count(n - r.falls(d)), count(n - s.falls(d)));
            let w = format!("Fig. 8 {name}: mean furthest x");
            self.value(w, "m", 2, r.mean_furthest(d), s.mean_furthest(d));
        }
        match (a.step.z_td, b.step.z_td) {
            (Some(x), Some(y)) => self.value("Fig. 4: z_td on the step".into(), "cm", 1, 100.0 * x, 100.0 * y),
            (x, y) => {
                let text = |z: Option<f64>| z.map_or("no touchdown".into(), |z| format!("{:.1} cm", 100.0 * z));
                let d = if x.is_some() != y.is_some() { "touchdown on one engine only".into() } else { String::new() };
                self.push("Fig. 4: z_td on the step".into(), text(x), text(y), d);
            }
        }
    }

    fn beyond(&mut self, a: &Results, b: &Results) {
        let (x, y) = (&a.beyond, &b.beyond);
        for (i, j) in x.impulses.iter().zip(&y.impulses) {
            let labels = ["PR off", "PR on", "stiff-stance PR"];
            for (k, label) in labels.iter().enumerate() {
                let word = |h: bool| if h { "held" } else { "fell" }.to_string();
                let d = if i.held[k] != j.held[k] {
                    format!("{} vs {}", word(i.held[k]), word(j.held[k]))
                } else {
                    String::new()
                };
                self.push(format!("impulse {:.0} N·s, {label}", i.impulse), word(i.held[k]), word(j.held[k]), d);
            }
        }
        self.scan("stiff-stance PR lateral scan", &x.stiff_scan, &y.stiff_scan);
        self.outcome("stiff-stance PR, 100 N·m yaw".into(), true, &x.stiff_yaw_100, &y.stiff_yaw_100);
        self.scan("paper's capture point lateral scan", &x.paper_scan, &y.paper_scan);
        for ((t, o), (_, p)) in x.paper_yaw.iter().zip(&y.paper_yaw) {
            self.outcome(format!("paper's capture point, {t:.0} N·m yaw"), true, o, p);
        }
        for (k, pr) in ["PR off", "PR on"].iter().enumerate() {
            self.scan(&format!("lateral scan at μ = 2, {pr}"), &x.grippy[k], &y.grippy[k]);
        }
        let w = "standing lateral stiffness (50 N)".to_string();
        self.value(w, "kN/m", 1, x.standing_stiffness / 1e3, y.standing_stiffness / 1e3);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_a_fifth_apart_and_held_counts_on_either_side_of_half_disagree() {
        let mut i = Items::default();
        i.value("close".into(), "N", 0, 300.0, 350.0);
        i.value("far".into(), "N", 0, 200.0, 300.0);
        i.value("from zero".into(), "N", 0, 0.0, 50.0);
        i.value("both zero".into(), "N", 0, 0.0, 0.0);
        let c = |held| HeldCount { held, tried: 20 };
        i.count("most held on both".into(), c(20), c(17));
        i.count("most held on one".into(), c(11), c(9));
        i.count("many apart".into(), c(20), c(15));
        let d: Vec<&str> = i.0.iter().map(|x| x.disagreement.as_str()).collect();
        assert_eq!(d, ["", "+50 %", "zero on rcf-sim", "", "", "11/20 vs 9/20 held", "20/20 vs 15/20 held"]);
        let c = Comparison { summary: Vec::new(), items: i.0 };
        assert_eq!(c.disagreements().count(), 4);
        let md = c.markdown("MuJoCo");
        assert!(md.contains("4 of the 7 measured quantities below disagree"), "{md}");
        assert!(md.contains("| far | 200 N | 300 N | +50 % |") && !md.contains("| close |"), "{md}");
    }
}
