//! `summary.json`: the machine-readable summary of `rcf reproduce` (issue #12's keys; others may
//! be added): the summary rows, Table I from both pairs' swing starts, the lateral margins per
//! configuration and pair, and the physical limits.

use super::results::{Configuration, Results, StanceFit, YawComparison, CONFIGS};
use super::summary::Row;
use serde::Serialize;

/// The summary as written to `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The summary rows "paper vs measured".
    pub rows: Vec<Row>,
    /// Table I: each torque from each pair's swing start, KA on.
    pub yaw: Vec<YawEntry>,
    /// Every 1 s lateral push held up to, per configuration and pair.
    pub lateral: Vec<LateralEntry>,
    /// The same over pushes at several phases of the gait ([`super::results::PhaseScan`]).
    pub lateral_phases: Vec<LateralPhasesEntry>,
    /// The optimistic physical limits.
    pub limits: LimitsEntry,
    /// How the paper's pushes fit each stance.
    pub stances: StancesEntry,
}

/// The fit of each stance ([`StanceFit`]) and the one the evidence points to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StancesEntry {
    /// The SRDF's splayed stance (the summary's).
    pub splayed: StanceFit,
    /// Feet under the hips.
    pub narrow: StanceFit,
    /// `splayed` or `narrow`.
    pub fitting: &'static str,
}

/// One torque of Table I from one pair's swing start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct YawEntry {
    /// The torque \[N·m\], 1 s.
    pub torque_nm: f64,
    /// The pair whose swing start the torque begins at: `LF_RH` or `RF_LH`.
    pub pair: &'static str,
    /// The yaw displacement with push recovery on \[deg\] (absolute).
    pub pr_on_deg: f64,
    /// The same with push recovery off \[deg\].
    pub pr_off_deg: f64,
    /// The robot fell with push recovery on.
    pub fell_on: bool,
    /// The robot fell with push recovery off.
    pub fell_off: bool,
}

/// The lateral margin of one configuration at one pair.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LateralEntry {
    /// `pr_ka`, `pr` or `none`.
    pub config: &'static str,
    /// `LF_RH` or `RF_LH`.
    pub pair: &'static str,
    /// The largest force such that every 1 s push up to it (the scan's steps) was held \[N\].
    pub held_up_to_n: f64,
    /// `held_up_to_n` over the physical limit for this pair's push timing.
    pub ratio_to_limit: f64,
}

/// The lateral margin of one configuration at one pair over pushes at several phases.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LateralPhasesEntry {
    /// `pr_ka`, `pr` or `none`.
    pub config: &'static str,
    /// `LF_RH` or `RF_LH`.
    pub pair: &'static str,
    /// The pushes' phases: the fraction of the gait cycle after the pair's swing start.
    pub phases: Vec<f64>,
    /// Per phase: the largest force such that every push up to it was held \[N\].
    pub held_up_to_per_phase_n: Vec<f64>,
    /// The largest force such that every push up to it was held at every phase \[N\].
    pub held_up_to_n: f64,
    /// `held_up_to_n` over the physical limit for this pair's push timing.
    pub ratio_to_limit: f64,
}

/// The physical limits ([`super::results::Limits`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LimitsEntry {
    /// The largest 1 s lateral push any foot placement recovers \[N\].
    pub lateral_push_1s_n: f64,
    /// The largest 1 s yaw torque whose rotation any foot placement stops within the push \[N·m\].
    pub yaw_torque_1s_nm: f64,
    /// The lateral limit per push timing (LF/RH, RF/LH) \[N\].
    pub lateral_push_by_pair_n: [f64; 2],
    /// An estimate, not a bound: the centre of pressure kept on the diagonals \[N\].
    pub lateral_push_diagonal_n: f64,
    /// The lateral limit with the footholds inside the push-recovery clamps \[N\].
    pub lateral_push_clamped_n: f64,
    /// Its diagonal estimate \[N\].
    pub lateral_push_clamped_diagonal_n: f64,
}

/// The pairs, in the order of the results' per-pair arrays.
pub const PAIRS: [&str; 2] = ["LF_RH", "RF_LH"];

/// The key of a configuration: `pr_ka`, `pr` or `none`.
pub fn config_key(c: &Configuration) -> &'static str {
    match (c.push_recovery, c.kinematic_adjustment) {
        (true, true) => "pr_ka",
        (true, false) => "pr",
        (false, _) => "none",
    }
}

fn yaw_entry(y: &YawComparison, pair: &'static str) -> YawEntry {
    YawEntry {
        torque_nm: y.torque,
        pair,
        pr_on_deg: y.pr_on.yaw_displacement.abs().to_degrees(),
        pr_off_deg: y.pr_off.yaw_displacement.abs().to_degrees(),
        fell_on: y.pr_on.fell,
        fell_off: y.pr_off.fell,
    }
}

/// The summary of `res` with its rows `rows`.
pub fn summary(res: &Results, rows: &[Row]) -> Summary {
    let t = &res.table_i;
    let yaw = t.lf_rh.iter().map(|y| yaw_entry(y, PAIRS[0])).chain(t.rf_lh.iter().map(|y| yaw_entry(y, PAIRS[1])));
    let lim = &res.limits;
    let lateral = CONFIGS
        .iter()
        .zip(&res.lateral.scans)
        .flat_map(|(c, s)| {
            (0..2).map(move |k| LateralEntry {
                config: config_key(c),
                pair: PAIRS[k],
                held_up_to_n: s.margin_per_pair[k],
                ratio_to_limit: lim.lateral_ratio(s.margin_per_pair[k], Some(k)),
            })
        })
        .collect();
    let lateral_phases = CONFIGS
        .iter()
        .zip(&res.lateral.phase_scans)
        .flat_map(|(c, s)| {
            (0..2).map(move |k| LateralPhasesEntry {
                config: config_key(c),
                pair: PAIRS[k],
                phases: s.phases.clone(),
                held_up_to_per_phase_n: s.scans.iter().map(|p| p.margin_per_pair[k]).collect(),
                held_up_to_n: s.margin_per_pair[k],
                ratio_to_limit: lim.lateral_ratio(s.margin_per_pair[k], Some(k)),
            })
        })
        .collect();
    Summary {
        rows: rows.to_vec(),
        yaw: yaw.collect(),
        lateral,
        lateral_phases,
        limits: LimitsEntry {
            lateral_push_1s_n: lim.lateral_push_1s_n,
            yaw_torque_1s_nm: lim.yaw_torque_1s_nm,
            lateral_push_by_pair_n: lim.lateral_push_by_pair_n,
            lateral_push_diagonal_n: lim.lateral_push_diagonal_n,
            lateral_push_clamped_n: lim.lateral_push_clamped_n[0],
            lateral_push_clamped_diagonal_n: lim.lateral_push_clamped_n[1],
        },
        stances: {
            let [splayed, narrow] = res.stance_fits();
            StancesEntry { splayed, narrow, fitting: ["splayed", "narrow"][res.fitting_stance()] }
        },
    }
}
