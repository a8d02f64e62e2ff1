//! What `rcf reproduce` measured, one named type per experiment, and the counts and verdicts
//! derived from them (each written once: the summary, the report's prose and the tests read them
//! from here).

use crate::experiments::PushOutcome;
use crate::view::Replay;
use rcf_control::controller::ControllerParams;
use serde::Serialize;
use std::fmt;

/// Everything `rcf reproduce` measured.
#[derive(Debug, Clone, Serialize)]
pub struct Results {
    /// Table I: yaw torques.
    pub table_i: TableI,
    /// Fig. 6: lateral pushes in the three configurations.
    pub lateral: LateralPushes,
    /// The narrow stance, push recovery off.
    pub narrow: NarrowStance,
    /// Fig. 7: the roll response to one lateral push.
    pub roll_response: RollResponse,
    /// Fig. 8: rough terrain, adaptive vs fixed step depth.
    pub rough: RoughTerrain,
    /// Fig. 4: the LF foot's trajectories walking onto a step.
    pub step: StepCurves,
    /// Measurements beyond the paper.
    pub beyond: BeyondThePaper,
    /// The optimistic physical limits the margins are compared with (computed, not measured).
    pub limits: Limits,
}

/// The physical limits of a 1 s push on the robot ([`crate::limits::physical_limits`]): upper
/// bounds from an optimistic model, computed, not measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Limits {
    /// The largest 1 s lateral push any foot placement recovers \[N\] (the better push timing).
    pub lateral_push_1s_n: f64,
    /// The same per push timing: the swing start of LF/RH, of RF/LH \[N\].
    pub lateral_push_by_pair_n: [f64; 2],
    /// An estimate, not a bound: the lateral limit with each pair's centre of pressure on its
    /// diagonal \[N\].
    pub lateral_push_diagonal_n: f64,
    /// The lateral limit with the footholds inside the controller's capture-step workspace (its
    /// clamps), and its diagonal estimate \[N\]: what the block's clamps leave, not physics.
    pub lateral_push_clamped_n: [f64; 2],
    /// The largest 1 s yaw torque whose rotation any foot placement can stop within the push
    /// \[N·m\].
    pub yaw_torque_1s_nm: f64,
}

impl Limits {
    /// `measured` \[N\] as a fraction of the lateral limit for the push timing `pair` (0: LF/RH,
    /// 1: RF/LH; `None`: the better timing).
    pub fn lateral_ratio(&self, measured: f64, pair: Option<usize>) -> f64 {
        measured / pair.map_or(self.lateral_push_1s_n, |k| self.lateral_push_by_pair_n[k])
    }
}

/// Pushes held out of pushes tried.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct HeldCount {
    /// Pushes held.
    pub held: usize,
    /// Pushes tried.
    pub tried: usize,
}

impl HeldCount {
    /// Counts the trials that did not fall.
    pub fn of<'a>(outcomes: impl IntoIterator<Item = &'a PushOutcome>) -> Self {
        outcomes
            .into_iter()
            .fold(Self { held: 0, tried: 0 }, |c, o| Self { held: c.held + usize::from(!o.fell), tried: c.tried + 1 })
    }

    /// More than half of the pushes were held.
    pub fn most_held(&self) -> bool {
        2 * self.held > self.tried
    }
}

impl fmt::Display for HeldCount {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.held, self.tried)
    }
}

/// The largest force of an increasing scan of (force \[N\], held) up to which every push was held
/// (0 if the first fell).
pub fn margin(scan: impl IntoIterator<Item = (f64, bool)>) -> f64 {
    let mut m = 0.0;
    for (f, held) in scan {
        if !held {
            break;
        }
        m = f;
    }
    m
}

/// The step of an evenly spaced scan: the second force less the first (0 with fewer than two).
pub fn scan_step(forces: impl IntoIterator<Item = f64>) -> f64 {
    let mut f = forces.into_iter();
    match (f.next(), f.next()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    }
}

/// One force of a scan at the start of swing of both diagonal pairs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairPush {
    /// Force \[N\].
    pub force: f64,
    /// Held from the start of swing of LF/RH and of RF/LH.
    pub held: [bool; 2],
}

/// A scan of 1 s lateral pushes, each from the start of swing of both diagonal pairs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairScan {
    /// The pushes in increasing force.
    pub pushes: Vec<PairPush>,
    /// Pushes held over the scan, both pairs.
    pub held: HeldCount,
    /// Every push held at both pairs up to this force \[N\] ([`margin`]).
    pub margin: f64,
    /// Per pair (LF/RH, RF/LH): every push held up to \[N\].
    pub margin_per_pair: [f64; 2],
}

impl PairScan {
    /// The scan of `forces` from its trials' outcomes, in order: for each force, LF/RH then RF/LH.
    pub fn new(forces: &[f64], outcomes: &[PushOutcome]) -> Self {
        assert_eq!(outcomes.len(), 2 * forces.len(), "a pair scan has two trials per force");
        let pushes: Vec<PairPush> = forces
            .iter()
            .zip(outcomes.chunks_exact(2))
            .map(|(&force, o)| PairPush { force, held: [!o[0].fell, !o[1].fell] })
            .collect();
        let margin_at = |pair: usize| margin(pushes.iter().map(|p| (p.force, p.held[pair])));
        Self {
            held: HeldCount::of(outcomes),
            margin: margin(pushes.iter().map(|p| (p.force, p.held[0] && p.held[1]))),
            margin_per_pair: [margin_at(0), margin_at(1)],
            pushes,
        }
    }

    /// The forces of the scan \[N\].
    pub fn forces(&self) -> impl Iterator<Item = f64> + '_ {
        self.pushes.iter().map(|p| p.force)
    }
}

/// The same scan with the pushes starting at several phases of the gait: a trot in place is
/// periodic, and a push may come at any instant of it (the paper's came by hand). A scan at the
/// swing start alone reads one instant: a configuration's margin there moves by 50–100 N from one
/// phase to the next (docs/history.md).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PhaseScan {
    /// The pushes' phases: the fraction of the gait cycle after their pair's swing start.
    pub phases: Vec<f64>,
    /// The scan at each phase.
    pub scans: Vec<PairScan>,
    /// Every push held at every phase and both pairs up to this force \[N\].
    pub margin: f64,
    /// Per pair (LF/RH, RF/LH): every push held at every phase up to \[N\].
    pub margin_per_pair: [f64; 2],
    /// The median over phases and pairs of the force every push was held up to \[N\].
    pub median: f64,
}

impl PhaseScan {
    /// The scans `scans` at the phases `phases` (one each, of the same forces).
    pub fn new(phases: Vec<f64>, scans: Vec<PairScan>) -> Self {
        assert_eq!(phases.len(), scans.len(), "one scan per phase");
        // The lowest margin over the phases (0 without any scan).
        let margin_at = |k: usize| scans.iter().map(|s| s.margin_per_pair[k]).reduce(f64::min).unwrap_or(0.0);
        let mut cells: Vec<f64> = scans.iter().flat_map(|s| s.margin_per_pair).collect();
        cells.sort_by(f64::total_cmp);
        let median = match cells.len() {
            0 => 0.0,
            n if n % 2 == 1 => cells[n / 2],
            n => 0.5 * (cells[n / 2 - 1] + cells[n / 2]),
        };
        let margin_per_pair = [margin_at(0), margin_at(1)];
        Self { margin: margin_per_pair[0].min(margin_per_pair[1]), margin_per_pair, median, phases, scans }
    }
}

/// The paper's Table I (yaw displacement \[deg\], PR on / off) for 100, 200, 300 N·m.
pub const TABLE_I: [(f64, f64, f64); 3] = [(100.0, 23.5, 31.5), (200.0, 47.0, 60.2), (300.0, 60.7, 85.4)];

/// One torque of Table I with push recovery on and off.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct YawComparison {
    /// Torque about the vertical for 1 s \[N·m\].
    pub torque: f64,
    /// Push recovery on.
    pub pr_on: PushOutcome,
    /// Push recovery off.
    pub pr_off: PushOutcome,
}

impl YawComparison {
    /// The paper's yaw displacements (PR on, PR off) \[deg\] at this torque (`None` if not in
    /// Table I).
    pub fn paper(&self) -> Option<(f64, f64)> {
        TABLE_I.iter().find(|r| r.0 == self.torque).map(|r| (r.1, r.2))
    }

    /// The paper's claim: push recovery reduces the yaw displacement (held with it, and fell or
    /// turned further without it).
    pub fn pr_reduces_yaw(&self) -> bool {
        !self.pr_on.fell && (self.pr_off.fell || self.pr_on.yaw_displacement.abs() < self.pr_off.yaw_displacement.abs())
    }
}

/// Table I: 1 s yaw torques, push recovery on and off.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableI {
    /// The full controller (KA on), from the start of swing of LF/RH (the summary's).
    pub lf_rh: Vec<YawComparison>,
    /// The kinematic adjustment off, from LF/RH.
    pub ka_off: Vec<YawComparison>,
    /// KA on, from the start of swing of RF/LH.
    pub rf_lh: Vec<YawComparison>,
}

/// A controller configuration of Fig. 6.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Configuration {
    /// Its name in the report.
    pub label: &'static str,
    /// Push recovery on.
    pub push_recovery: bool,
    /// Kinematic adjustment on.
    pub kinematic_adjustment: bool,
}

impl Configuration {
    /// The default controller parameters with this configuration's switches.
    pub fn params(&self) -> ControllerParams {
        params(self.push_recovery, self.kinematic_adjustment)
    }
}

/// The default controller parameters with push recovery and the kinematic adjustment on or off.
pub fn params(push_recovery: bool, kinematic_adjustment: bool) -> ControllerParams {
    let mut p = ControllerParams::default();
    p.push_recovery.enabled = push_recovery;
    p.kinematic_adjustment = kinematic_adjustment;
    p
}

/// The three configurations of Fig. 6.
pub const CONFIGS: [Configuration; 3] = [
    Configuration { label: "PR + KA", push_recovery: true, kinematic_adjustment: true },
    Configuration { label: "PR only", push_recovery: true, kinematic_adjustment: false },
    Configuration { label: "neither", push_recovery: false, kinematic_adjustment: false },
];

/// One lateral push of Fig. 6 in the three configurations.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LateralPush {
    /// Force \[N\] (1 s).
    pub force: f64,
    /// The outcome per configuration ([`CONFIGS`]), with traces.
    pub outcomes: [PushOutcome; 3],
    /// The 3D replay of each trial, when recorded (not in the JSON).
    #[serde(skip)]
    pub replays: [Option<Replay>; 3],
}

impl LateralPush {
    /// Held, per configuration.
    pub fn held(&self) -> [bool; 3] {
        self.outcomes.each_ref().map(|o| !o.fell)
    }

    /// Held according to the paper, per configuration: PR + KA always, PR only up to 500 N,
    /// neither never.
    pub fn paper_held(&self) -> [bool; 3] {
        [true, self.force <= 500.0, false]
    }

    /// Our outcome is the paper's in every configuration.
    pub fn matches_paper(&self) -> bool {
        self.held() == self.paper_held()
    }
}

/// Fig. 6: lateral pushes, their control trials, force scans and the noisy 400 N count.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LateralPushes {
    /// The paper's pushes (400, 500, 600 N).
    pub pushes: Vec<LateralPush>,
    /// Per configuration: the unpushed control trial fell.
    pub control_fell: [bool; 3],
    /// Per configuration: the force scan at both pairs.
    pub scans: [PairScan; 3],
    /// Per configuration: the force scan at both pairs and several push phases (the first the
    /// swing start, `scans`).
    pub phase_scans: [PhaseScan; 3],
    /// Per configuration: 400 N with typical sensor noise over several seeds at both pairs.
    pub noisy_400: [HeldCount; 3],
}

impl LateralPushes {
    /// The paper's outcome at 400 N holds over the noisy trials: most held with push recovery,
    /// none without.
    pub fn noisy_matches_paper(&self) -> bool {
        let [a, b, c] = self.noisy_400;
        a.most_held() && b.most_held() && c.held == 0
    }

    /// The paper's margins: PR + KA holds 600 N, PR only 500 N.
    pub fn margins_match_paper(&self) -> bool {
        paper_margins([self.scans[0].margin, self.scans[1].margin])
    }

    /// The paper's margins over the phase scans.
    pub fn phase_margins_match_paper(&self) -> bool {
        paper_margins([self.phase_scans[0].margin, self.phase_scans[1].margin])
    }

    /// The paper's order of the margins over the phase scans, neither < PR only ≤ PR + KA.
    pub fn phase_margins_in_paper_order(&self) -> bool {
        let [ka, pr, none] = self.phase_scans.each_ref().map(|s| s.margin);
        none < pr && pr <= ka
    }

    /// Every Fig. 6 verdict matches (each push, and the noisy count).
    pub fn fig6_matches_paper(&self) -> bool {
        self.pushes.iter().all(LateralPush::matches_paper) && self.noisy_matches_paper()
    }
}

/// The paper's margins (Fig. 6): PR + KA (`m[0]`) holds 600 N, PR only (`m[1]`) 500 N.
fn paper_margins(m: [f64; 2]) -> bool {
    m[0] >= 600.0 && m[1] >= 500.0
}

/// One push of a scan at one pair.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ScanPoint {
    /// Force \[N\].
    pub force: f64,
    /// Held.
    pub held: bool,
}

/// The narrow stance (feet under the hip joints), push recovery off.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NarrowStance {
    /// Each foot's distance from the centre line \[m\].
    pub stance_width: f64,
    /// The scan of 1 s lateral pushes from LF/RH.
    pub scan: Vec<ScanPoint>,
    /// Every push of the scan held up to \[N\].
    pub margin: f64,
    /// Table I's torques in this stance from LF/RH's swing start (KA on).
    pub table_i: Vec<YawComparison>,
    /// Fig. 6's pushes in this stance in the three configurations.
    pub pushes: Vec<LateralPush>,
    /// Fig. 7's push in this stance.
    pub roll_response: RollResponse,
}

impl NarrowStance {
    /// The scan points of `forces` and their `outcomes`, and the largest force up to which every
    /// push was held.
    pub fn scan(forces: &[f64], outcomes: &[PushOutcome]) -> (Vec<ScanPoint>, f64) {
        let scan: Vec<ScanPoint> =
            forces.iter().zip(outcomes).map(|(&force, o)| ScanPoint { force, held: !o.fell }).collect();
        let m = margin(scan.iter().map(|p| (p.force, p.held)));
        (scan, m)
    }

    /// The paper's 120 N within 40 N.
    pub fn matches_paper(&self) -> bool {
        (self.margin - 120.0).abs() <= 40.0
    }

    /// A larger push was held after a smaller one fell.
    pub fn not_monotonic(&self) -> bool {
        self.scan.windows(2).any(|w| !w[0].held && w[1].held)
    }
}

/// Which stance the paper's pushes fit: the same experiments in two stances, compared with the
/// paper by the mean relative error of Table I's push-recovery-off column (100 and 200 N·m, from
/// LF/RH) and by how many of Fig. 6's pushes and Fig. 7's outcome match.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StanceFit {
    /// Mean of |measured − paper| / paper over Table I's PR-off 100 and 200 N·m (`None` without
    /// them, or when a trial fell).
    pub table_i_pr_off_error: Option<f64>,
    /// Fig. 6 pushes whose three outcomes are the paper's, of those run.
    pub fig6_matching: HeldCount,
    /// Fig. 7's outcome is the paper's.
    pub fig7_matches: bool,
}

impl Results {
    /// The fit of the default (splayed) stance and of the narrow stance ([`StanceFit`]).
    pub fn stance_fits(&self) -> [StanceFit; 2] {
        let n = &self.narrow;
        [
            StanceFit::of(&self.table_i.lf_rh, &self.lateral.pushes, &self.roll_response),
            StanceFit::of(&n.table_i, &n.pushes, &n.roll_response),
        ]
    }

    /// The stance the evidence points to: 0 the default (splayed), 1 the narrow one; by Table I's
    /// PR-off error (a stance where a trial fell loses), then by the Fig. 6 and Fig. 7 matches.
    pub fn fitting_stance(&self) -> usize {
        let [a, b] = self.stance_fits();
        let score = |f: &StanceFit| f.fig6_matching.held + f.fig7_matches as usize;
        match (a.table_i_pr_off_error, b.table_i_pr_off_error) {
            (Some(x), Some(y)) if (x - y).abs() > 0.05 => (y < x) as usize,
            (Some(_), None) => 0,
            (None, Some(_)) => 1,
            _ => (score(&b) > score(&a)) as usize,
        }
    }
}

impl StanceFit {
    /// The fit of Table I's rows `table_i`, Fig. 6's `pushes` and Fig. 7's `roll`.
    pub fn of(table_i: &[YawComparison], pushes: &[LateralPush], roll: &RollResponse) -> Self {
        let errors: Vec<Option<f64>> = table_i
            .iter()
            .filter(|y| y.torque <= 200.0)
            .map(|y| {
                let paper_off = y.paper()?.1;
                (!y.pr_off.fell).then(|| (y.pr_off.yaw_displacement.abs().to_degrees() - paper_off).abs() / paper_off)
            })
            .collect();
        let table_i_pr_off_error = if errors.is_empty() || errors.iter().any(Option::is_none) {
            None
        } else {
            Some(errors.iter().flatten().sum::<f64>() / errors.len() as f64)
        };
        let held = pushes.iter().filter(|p| p.matches_paper()).count();
        Self {
            table_i_pr_off_error,
            fig6_matching: HeldCount { held, tried: pushes.len() },
            fig7_matches: roll.matches_paper(),
        }
    }
}

/// Fig. 7: one lateral push with push recovery on and off (KA on), with traces.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RollResponse {
    /// Force \[N\] (1 s).
    pub force: f64,
    /// Push recovery on.
    pub pr_on: PushOutcome,
    /// Push recovery off.
    pub pr_off: PushOutcome,
    /// The 3D replays of the two trials, PR on then off (not in the JSON).
    #[serde(skip)]
    pub replays: [Option<Replay>; 2],
}

impl RollResponse {
    /// The paper's: the roll recovers with push recovery, grows (falls) without.
    pub fn matches_paper(&self) -> bool {
        !self.pr_on.fell && self.pr_off.fell
    }
}

/// A point of a rough-terrain walk's trunk path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PathPoint {
    /// Time since the walk command \[s\].
    pub t: f64,
    /// Trunk x \[m\].
    pub x: f64,
    /// Trunk y \[m\].
    pub y: f64,
}

/// One rough-terrain walk.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RoughRun {
    /// The trunk fell.
    pub fell: bool,
    /// Largest forward position of the trunk reached \[m\].
    pub max_x: f64,
    /// The trunk every 50 ms.
    pub path: Vec<PathPoint>,
}

/// The step-depth mode of a rough-terrain walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Depth {
    /// The adaptive step depth (the paper's filter).
    Adaptive,
    /// A fixed step depth.
    Fixed,
}

/// The two walks over one terrain seed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoughSeed {
    /// Terrain seed.
    pub seed: u64,
    /// With the adaptive step depth.
    pub adaptive: RoughRun,
    /// With a fixed step depth.
    pub fixed: RoughRun,
}

impl RoughSeed {
    /// The walk with step depth `d`.
    pub fn run(&self, d: Depth) -> &RoughRun {
        match d {
            Depth::Adaptive => &self.adaptive,
            Depth::Fixed => &self.fixed,
        }
    }
}

/// Fig. 8: rough terrain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoughTerrain {
    /// Length of each walk \[s\].
    pub walk_time: f64,
    /// One entry per terrain seed.
    pub seeds: Vec<RoughSeed>,
    /// The 3D replays of the first seed's walks, adaptive then fixed step depth (not in the JSON).
    #[serde(skip)]
    pub replays: [Option<Replay>; 2],
}

impl RoughTerrain {
    /// Walks with step depth `d` that got past x = 1 m.
    pub fn past_1m(&self, d: Depth) -> usize {
        self.seeds.iter().filter(|s| s.run(d).max_x > 1.0).count()
    }

    /// Walks with step depth `d` that fell.
    pub fn falls(&self, d: Depth) -> usize {
        self.seeds.iter().filter(|s| s.run(d).fell).count()
    }

    /// The mean over the seeds of the furthest x reached with step depth `d` \[m\].
    pub fn mean_furthest(&self, d: Depth) -> f64 {
        self.seeds.iter().map(|s| s.run(d).max_x).sum::<f64>() / self.seeds.len().max(1) as f64
    }

    /// The paper's: most adaptive runs cross, no fixed one passes x = 1 m.
    pub fn matches_paper(&self) -> bool {
        2 * self.past_1m(Depth::Adaptive) > self.seeds.len() && self.past_1m(Depth::Fixed) == 0
    }
}

/// Fig. 4: the LF foot's primitive (x̄, z̄) and filtered trajectories \[m\], and its step depth at
/// its first touchdown on the step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepCurves {
    /// The CPG primitive (the ellipse), (x, z).
    pub primitive: Vec<(f64, f64)>,
    /// The filter output (the cut ellipse), (x, z).
    pub filtered: Vec<(f64, f64)>,
    /// LF's z_td at its first touchdown on the step \[m\] (`None`: never reached).
    pub z_td: Option<f64>,
}

impl StepCurves {
    /// The ellipse is cut about 5 cm up, on the 5 cm step.
    pub fn matches_paper(&self) -> bool {
        self.z_td.map(|z| (z - 0.05).abs() < 0.02).unwrap_or(false)
    }
}

/// A short lateral impulse (0.1 s from the start of swing of LF/RH).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Impulse {
    /// Impulse \[N·s\].
    pub impulse: f64,
    /// Held with \[PR off, PR with the default capture point, PR with the stiff-stance one\] (KA on).
    pub held: [bool; 3],
}

/// Measurements beyond the paper.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BeyondThePaper {
    /// Short lateral impulses.
    pub impulses: Vec<Impulse>,
    /// The lateral scan with the stiff-stance capture point and KA.
    pub stiff_scan: PairScan,
    /// 100 N·m of yaw torque with the stiff-stance capture point.
    pub stiff_yaw_100: PushOutcome,
    /// The lateral scan with the paper's capture point alone (velocity-only, no sagittal point;
    /// KA on).
    pub paper_scan: PairScan,
    /// Table I's torques \[N·m\] from LF/RH's swing start with the paper's capture point alone.
    pub paper_yaw: Vec<(f64, PushOutcome)>,
    /// The lateral scan at μ = 2: \[PR off, PR + KA\] (KA on in both).
    pub grippy: [PairScan; 2],
    /// The standing robot's net lateral stiffness (four feet) \[N/m\].
    pub standing_stiffness: f64,
    /// One stance leg's lateral stiffness \[N/m\] that the default controller derives from its
    /// stance PD and the leg Jacobian at the nominal stance
    /// ([`NominalStance::leg_lateral_stiffness`](rcf_control::controller::NominalStance::leg_lateral_stiffness)).
    pub leg_lateral_stiffness: f64,
}
