//! The report `DIR/report.md`: one function per section, each writing its prose from the
//! measured [`Results`] (every number in it was measured by the run that writes it; what was
//! found while developing is in `docs/history.md`).

use super::bounds::{push_bounds, PushBounds};
use super::results::{
    BeyondThePaper, Depth, LateralPushes, Limits, NarrowStance, Results, RollResponse, RoughTerrain, StanceFit,
    StepCurves, TableI, YawComparison, CONFIGS, TABLE_I,
};
use super::summary::{held_text, outcome_text, paper_yaw_text, summary_table, yaw_text, Row};
use super::terrain::{rough_walk_command, FIG8_DUTY_FACTOR, FIG8_SPEED, FIG8_STEP};
use crate::closed_loop::{FALL_HEIGHT, FALL_TILT};
use crate::experiments::{PushOutcome, PushSpec, SETTLE_UNTIL_S, STAND_UP_S};
use rcf_control::controller::{Command, ControllerParams};
use rcf_control::push_recovery::capture_time;
use rcf_sim::SimConfig;

/// What the report says about the run besides its results.
#[derive(Debug, Clone, Copy)]
pub struct RunInfo {
    /// Reduced sizes.
    pub quick: bool,
    /// Wall-clock seconds of the experiments.
    pub seconds: f64,
    /// Worker threads.
    pub threads: usize,
    /// The physics engine.
    pub engine: crate::engines::EngineChoice,
}

/// The robot's mass \[kg\] and gravity \[m/s²\], for the physics estimates of the prose.
#[derive(Debug, Clone, Copy)]
struct Robot {
    mass: f64,
    g: f64,
}

/// The whole report.
pub fn markdown(res: &Results, rows: &[Row], run: &RunInfo) -> String {
    let m = rcf_dynamics::hyq::model();
    let robot = Robot { mass: m.total_mass(), g: m.gravity.norm() };
    let p = ControllerParams::default();
    [
        header(rows, run),
        engine_note(run),
        setup(res, robot),
        table_i(&res.table_i),
        fig6(&res.lateral, &res.limits, robot),
        narrow(&res.narrow),
        stances(res),
        fig7(&res.roll_response),
        fig8(&res.rough),
        fig4(&res.step),
        beyond(res, robot),
        format!(
            "## Parameter set\n\n```text\n{p:#?}\n```\n\nGait command (Fig. 8 changes H_s, L_s):\n\n```text\n{:#?}\n```\n",
            Command::default()
        ),
    ]
    .concat()
}

fn header(rows: &[Row], run: &RunInfo) -> String {
    let matched = rows.iter().filter(|r| r.matches).count();
    format!(
        "# rcf: the paper's simulated experiments\n\n\
         Barasuol et al., *A reactive controller framework for quadrupedal locomotion on challenging terrain*, \
         ICRA 2013, Sec. V-A. Written by `rcf reproduce{}` in {:.1} s of wall time ({} threads). Every number in \
         the tables, figures and verdicts was measured in this run (the simulator is deterministic: the same \
         command gives the same report); what was found while developing, and is not measured here, is in `docs/history.md`.\n\n\
         ## Summary: paper vs measured\n\n{}\n\
         {matched} of {} results match the paper. The differences are discussed under each experiment.\n\n",
        command_options(run),
        run.seconds,
        run.threads,
        summary_table(rows),
        rows.len()
    )
}

/// The options of the command that wrote the report: " --quick (reduced sizes)", " --engine mujoco".
fn command_options(run: &RunInfo) -> String {
    use crate::engines::EngineChoice;
    let engine = match run.engine {
        EngineChoice::RcfSim => "",
        EngineChoice::Mujoco(rcf_mujoco::ContactPreset::Matched) => " --engine mujoco",
        EngineChoice::Mujoco(rcf_mujoco::ContactPreset::MujocoDefault) => " --engine mujoco --contact mujoco-default",
    };
    format!("{engine}{}", if run.quick { " --quick (reduced sizes)" } else { "" })
}

/// On another engine than rcf-sim: which engine, and what differs from rcf-sim's set-up.
fn engine_note(run: &RunInfo) -> String {
    use crate::engines::EngineChoice;
    let contact = match run.engine {
        EngineChoice::RcfSim => return String::new(),
        EngineChoice::Mujoco(rcf_mujoco::ContactPreset::Matched) => {
            "the `matched` contact preset (rcf-sim's law as MuJoCo parameters: elliptic cone, solref (−25105, −150.6), \
             impratio 100)"
        }
        EngineChoice::Mujoco(rcf_mujoco::ContactPreset::MujocoDefault) => {
            "MuJoCo's default contact (pyramidal cone, solref (0.02, 1), impratio 1) with rcf-sim's friction"
        }
    };
    format!(
        "## Physics engine: MuJoCo\n\n\
         Every experiment below ran on MuJoCo 3.17.0 with {contact}: the same HyQ (the MJCF generated from the URDF: \
         foot spheres, shank cylinders, trunk box), the same controller and parameters, the same pushes, rcf-sim's \
         sensor model (noise where an experiment asks for it), the same terrain boxes. Where the set-up below names \
         rcf-sim's contact stiffness and damping, MuJoCo's contact is the preset's. The last section compares every \
         result with rcf-sim's, run by the same command.\n\n"
    )
}

fn setup(res: &Results, robot: Robot) -> String {
    let p = ControllerParams::default();
    let c = Command::default();
    let sim = SimConfig::default();
    let push = PushSpec::lateral(0.0);
    let seeds: Vec<String> = res.rough.seeds.iter().map(|s| s.seed.to_string()).collect();
    format!(
        "## Set-up\n\n\
         * Robot: the embedded HyQ model (`models/hyq/hyq.urdf`), {:.1} kg, on flat ground (contact k {:e} N/m, \
         c {} N·s/m, μ {}), {:.0} kHz control and simulation, no sensor noise.\n\
         * Gait for the pushes: trot in place, {:.3} Hz, D_f {}, H_s {} m; {} s standing, {} s trotting, then the push \
         at the start of swing of LF/RH; outcome read {} s after the push start. Fell = trunk below {} m or \
         |roll| or |pitch| above {:.0}° at any time.\n\
         * Lateral push: +y in world axes at the centre of the trunk's right side (trunk frame (0, −0.17, 0) m), \
         1 s. Yaw disturbance: a pure torque about the vertical, 1 s.\n\
         * Controller: `ControllerParams::default()` for every experiment; an experiment changes only what the \
         paper changes (push recovery, kinematic adjustment, step-depth mode, stance width). Trunk controller \
         roll/pitch PD {}/{} (and height {}/{}), joint PD stance {}/{} swing {}/{}, push recovery clamp ±{} m with \
         the feet ≥ {} m from the midline, yaw lever I_bz/(m r) from the model.\n\
         * Narrow stance: feet under the hip joints, {:.3} m from the centre line instead of {:.2} m (legs parallel), PR off.\n\
         * Rough terrain: `RoughConfig::default()` (boxes 2–10 cm high, 5–40 cm footprints, coverage 0.3, from \
         x = 0.5 m), seeds {}; H_s = L_s = {FIG8_STEP} m, D_f {FIG8_DUTY_FACTOR}, {FIG8_SPEED} m/s ({:.3} Hz), no \
         heading control.\n\n",
        robot.mass,
        sim.contact.stiffness,
        sim.contact.damping,
        sim.contact.friction,
        1e-3 / sim.dt,
        c.step_frequency_hz,
        c.duty_factor,
        c.step_height,
        STAND_UP_S,
        SETTLE_UNTIL_S - STAND_UP_S,
        push.observe,
        FALL_HEIGHT,
        FALL_TILT.to_degrees(),
        p.trunk.kp_roll,
        p.trunk.kd_roll,
        p.trunk.kp_height,
        p.trunk.kd_height,
        p.kp_stance,
        p.kd_stance,
        p.kp_swing,
        p.kd_swing,
        p.push_recovery.max_offset,
        p.push_recovery.min_midline_distance,
        res.narrow.stance_width,
        p.stance_width,
        seeds.join(", "),
        rough_walk_command().step_frequency_hz
    )
}

/// A yaw displacement in the report's tables: "54.9°", "356.6° fell".
fn yaw_cell(o: &PushOutcome) -> String {
    format!("{:.1}°{}", o.yaw_displacement.abs().to_degrees(), if o.fell { " fell" } else { "" })
}

/// The torques at which push recovery reduced the yaw displacement: "200, 300 N·m" or "none".
fn torques_reduced(v: &[YawComparison]) -> String {
    let l: Vec<String> = v.iter().filter(|y| y.pr_reduces_yaw()).map(|y| format!("{:.0}", y.torque)).collect();
    if l.is_empty() {
        "none".to_string()
    } else {
        l.join(", ") + " N·m"
    }
}

fn table_i(t: &TableI) -> String {
    let mut s = String::from(
        "## Table I: yaw torque for 1 s\n\nThe summary uses the full controller (KA on) with the torque from the \
         start of swing of LF/RH; the next columns repeat the trials with the kinematic adjustment off, then \
         from the start of swing of RF/LH (the paper does not say which pair it used). **Calibration:** the \
         stance joint stiffness, which the paper does not give, was chosen once so that the push-recovery-off \
         column at 100 and 200 N·m from LF/RH comes near the paper's (`ControllerParams::kp_stance`, \
         docs/paper-map.md); that column is therefore not evidence, the others are.\n\n| torque [N·m] | \
         paper PR on | paper PR off | PR on | PR off | PR on, KA off | PR off, KA off | PR on, RF/LH | \
         PR off, RF/LH |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for ((y, k), r) in t.lf_rh.iter().zip(&t.ka_off).zip(&t.rf_lh) {
        let (paper_on, paper_off) = paper_yaw_text(y);
        s += &format!(
            "| {:.0} | {paper_on} | {paper_off} | {} | {} | {} | {} | {} | {} |\n",
            y.torque,
            yaw_cell(&y.pr_on),
            yaw_cell(&y.pr_off),
            yaw_cell(&k.pr_on),
            yaw_cell(&k.pr_off),
            yaw_cell(&r.pr_on),
            yaw_cell(&r.pr_off)
        );
    }
    if !t.lf_rh.iter().all(YawComparison::pr_reduces_yaw) {
        let in_part = t.lf_rh.iter().any(YawComparison::pr_reduces_yaw);
        let ratio = match t.lf_rh.first().filter(|y| !y.pr_off.fell).and_then(|y| Some((y, y.paper()?.1))) {
            Some((y, paper_off)) => format!(
                " Without push recovery our displacement is {:.1}× the paper's at {:.0} N·m.",
                y.pr_off.yaw_displacement.abs().to_degrees() / paper_off,
                y.torque
            ),
            None => String::new(),
        };
        s += &format!(
            "\n**Does not match**{}. With the full controller, push recovery reduces the yaw \
             displacement at: {}; with the kinematic adjustment off, at: {}; from the other pair's swing \
             start, at: {}.{ratio}\n",
            if in_part { " (in part)" } else { "" },
            torques_reduced(&t.lf_rh),
            torques_reduced(&t.ka_off),
            torques_reduced(&t.rf_lh),
        );
    }
    s
}

fn fig6(l: &LateralPushes, limits: &Limits, robot: Robot) -> String {
    let mut s = String::from(
        "\n## Fig. 6: lateral pushes of 1 s\n\n| force [N] | PR + KA | PR only | neither |\n|---|---|---|---|\n",
    );
    let cell = |o: &PushOutcome| format!("{} (max roll {:.0}°)", outcome_text(o), o.max_roll.to_degrees());
    for p in &l.pushes {
        let [a, b, c] = &p.outcomes;
        s += &format!("| {:.0} | {} | {} | {} |\n", p.force, cell(a), cell(b), cell(c));
    }
    let control: Vec<String> = CONFIGS
        .iter()
        .zip(l.control_fell)
        .map(|(c, f)| format!("{} {}", c.label, if f { "fell" } else { "stayed up" }))
        .collect();
    let forces: Vec<String> = l.scans[0].forces().map(|f| format!("{f:.0}")).collect();
    let [a, b, c] = &l.scans;
    s += &format!(
        "\nUnpushed control trials (same warm-up, no force): {}.\n\nScan of 1 s pushes ({} N), each at the \
         start of swing of LF/RH and of RF/LH: held {} (PR + KA), {} (PR only), {} (neither); every push held up \
         to PR + KA {:.0} N, PR only {:.0} N, neither {:.0} N.\n\n",
        control.join(", "),
        forces.join(", "),
        a.held,
        b.held,
        c.held,
        a.margin,
        b.margin,
        c.margin
    );
    s += &phase_scan_table(l);
    for p in &l.pushes {
        s += &format!("![lateral push {f:.0} N](fig6_lateral_{f:.0}N.svg)\n\n", f = p.force);
        let links: Vec<String> = p
            .replays
            .iter()
            .enumerate()
            .filter(|(_, r)| r.is_some())
            .map(|(c, _)| format!("[{}]({})", CONFIGS[c].label, super::replays::fig6_file(p.force, c)))
            .collect();
        if !links.is_empty() {
            s += &format!("3D replays of the {:.0} N pushes (open in a browser): {}.\n\n", p.force, links.join(", "));
        }
    }
    let bounds = push_bounds(&ControllerParams::default(), robot.mass, robot.g);
    s += &physics_allows(&bounds);
    s += &physical_limit(l, limits);
    if !l.fig6_matches_paper() {
        s += &fig6_differences(l, &bounds);
    }
    s
}

/// The same scan with the pushes at several phases of the gait: every push held up to, per
/// configuration, phase and pair, and over all of them.
fn phase_scan_table(l: &LateralPushes) -> String {
    let phases = &l.phase_scans[0].phases;
    let head: Vec<String> = phases.iter().map(|p| format!("{p:.4}")).collect();
    let mut s = format!(
        "The same scan with each push starting at {} phases of the gait (the fraction of the cycle after its pair's \
         swing start): a trot in place is periodic, and a push can come at any instant of it. Every push held up \
         to, in N, LF/RH / RF/LH:\n\n| configuration | {} | every phase | median |\n|---|{}---|---|\n",
        phases.len(),
        head.join(" | "),
        "---|".repeat(phases.len())
    );
    for (c, p) in CONFIGS.iter().zip(&l.phase_scans) {
        let cells: Vec<String> =
            p.scans.iter().map(|x| format!("{:.0} / {:.0}", x.margin_per_pair[0], x.margin_per_pair[1])).collect();
        s += &format!("| {} | {} | {:.0} | {:.0} |\n", c.label, cells.join(" | "), p.margin, p.median);
    }
    let order = if l.phase_margins_in_paper_order() { "holds" } else { "does not hold" };
    s += &format!("\nOver every phase the paper's order neither < PR only ≤ PR + KA {order}.\n\n");
    s
}

/// "What the push-recovery workspace allows": the static push limits of the workspace.
fn physics_allows(b: &PushBounds) -> String {
    let pr = ControllerParams::default().push_recovery;
    format!(
        "**What the push-recovery workspace allows.** With two diagonal feet (a trot) the ground forces have no moment about \
         the line through the feet, so a sustained lateral push F at the trunk's height h = {:.3} m is balanced \
         only if the support line lies d = F h / (m g) beside the CoM. The push-recovery workspace (±{:.2} m, \
         feet ≥ {:.2} m from the midline) shifts the middle of a diagonal pair by at most {:.3} m, which balances \
         {:.0} N; a 1 s push can then be caught afterwards up to about {:.0} N (a linear-inverted-pendulum \
         estimate, `push_bounds`). Four feet with the outer pair stepped out fully ({:.3} m from the centre \
         line) balance {:.0} N.\n\n",
        b.h,
        pr.max_offset,
        pr.min_midline_distance,
        b.d_diag,
        b.f_static_diag,
        b.f_1s_diag,
        b.d_outer,
        b.f_static_outer
    )
}

/// The optimistic physical limit beside each configuration's margin.
fn physical_limit(l: &LateralPushes, limits: &Limits) -> String {
    let ratios: Vec<String> = CONFIGS
        .iter()
        .zip(&l.scans)
        .map(|(c, s)| {
            let per_pair = [0, 1].map(|k| format!("{:.2}", limits.lateral_ratio(s.margin_per_pair[k], Some(k))));
            format!("{} {:.2} (LF/RH, RF/LH: {})", c.label, limits.lateral_ratio(s.margin, None), per_pair.join(", "))
        })
        .collect();
    format!(
        "**The physical limit** (`rcf_lab::limits`, an optimistic model: centroidal dynamics with the trot's \
         timing, footholds anywhere within the joint limits at stance height, friction μ, the push at the \
         trunk's side centre): no controller on this robot and trot can recover a 1 s lateral push above \
         {:.0} N (from LF/RH's swing start {:.0} N, from RF/LH's {:.0} N; with each pair's centre of pressure \
         kept on its diagonal, an estimate and not a bound, {:.0} N), nor stop within the push the rotation of \
         a 1 s yaw torque above {:.0} N·m. The same model with every foothold inside the push-recovery \
         block's clamps (`PushRecoveryParams`: max_offset, sagittal_max_offset, min_midline_distance) gives \
         {:.0} N, and its diagonal estimate {:.0} N: the clamps cost the bound little, the diagonal a lot. \
         Measured margins over the limit: {}.\n\n",
        limits.lateral_push_1s_n,
        limits.lateral_push_by_pair_n[0],
        limits.lateral_push_by_pair_n[1],
        limits.lateral_push_diagonal_n,
        limits.yaw_torque_1s_nm,
        limits.lateral_push_clamped_n[0],
        limits.lateral_push_clamped_n[1],
        ratios.join("; ")
    )
}

/// Where Fig. 6 differs from the paper.
fn fig6_differences(l: &LateralPushes, b: &PushBounds) -> String {
    let held_list = |k: usize| l.pushes.iter().map(|p| held_text(!p.outcomes[k].fell)).collect::<Vec<_>>().join(" / ");
    let forces = l.pushes.iter().map(|p| format!("{:.0}", p.force)).collect::<Vec<_>>().join(" / ");
    let (with_ka, without_ka) = (l.scans[0].margin, l.scans[1].margin);
    let ka_effect = match with_ka.partial_cmp(&without_ka) {
        Some(std::cmp::Ordering::Greater) => "raises the margin, as in the paper",
        Some(std::cmp::Ordering::Less) => "lowers the margin, unlike the paper",
        _ => "leaves the margin unchanged",
    };
    let beyond: Vec<String> =
        l.pushes.iter().filter(|p| p.force > b.f_1s_diag).map(|p| format!("{:.0}", p.force)).collect();
    let beyond = if beyond.is_empty() {
        String::new()
    } else {
        format!(
            " {} N for 1 s lie beyond the {:.0} N estimate above for our workspace.",
            beyond.join(" and "),
            b.f_1s_diag
        )
    };
    let [n0, n1, n2] = l.noisy_400;
    format!(
        "**Does not match** (in part). With ideal sensors, held at {forces} N: PR + KA {}; PR only {}; neither {}. \
         With typical sensor noise the 400 N push is held in {n0} trials with PR + KA, {n1} with PR only and {n2} \
         without push recovery: near the limit the outcome depends on small differences. Over the scan the \
         kinematic adjustment {ka_effect} (every push held up to {with_ka:.0} N with it, {without_ka:.0} N without).{beyond}\n\n",
        held_list(0),
        held_list(1),
        held_list(2),
    )
}

fn narrow(n: &NarrowStance) -> String {
    let mut s = String::from("## Narrow stance, push recovery off\n\n| force [N] | outcome |\n|---|---|\n");
    for p in &n.scan {
        s += &format!("| {:.0} | {} |\n", p.force, held_text(p.held));
    }
    s + &format!(
        "\nLargest force up to which every push was held: **{:.0} N** (paper: 120 N).{}\n\n",
        n.margin,
        if n.not_monotonic() {
            " The outcome is not monotonic in the force (a larger push is held after a smaller one fell; \
             we have not analysed why), so a bisection would not be meaningful and the report gives the scan."
        } else {
            ""
        }
    )
}

/// Table I, Fig. 6 and Fig. 7 in both stances, and which one the evidence points to.
fn stances(res: &Results) -> String {
    let n = &res.narrow;
    let fits = res.stance_fits();
    let yaw = |t: &[YawComparison], torque: f64, on: bool| {
        t.iter().find(|y| y.torque == torque).map_or("–".to_string(), |y| {
            let o = if on { &y.pr_on } else { &y.pr_off };
            format!("{:.1}°{}", o.yaw_displacement.abs().to_degrees(), if o.fell { " (fell)" } else { "" })
        })
    };
    let mut s = format!(
        "## Which stance the paper pushed in

The summary's pushes are in the SRDF's splayed stance (feet \
         {:.3} m from the centre line). The paper ties its push-recovery-off falls to a narrow stance, so Table I \
         (LF/RH, KA on), Fig. 6 and Fig. 7 were run again with the feet under the hips ({:.3} m).\n\n\
         | | paper | splayed | narrow |\n|---|---|---|---|\n",
        ControllerParams::default().stance_width,
        n.stance_width
    );
    for (torque, paper_on, paper_off) in TABLE_I {
        s += &format!(
            "| Table I {torque:.0} N·m, PR on / off | {paper_on:.1}° / {paper_off:.1}° | {} / {} | {} / {} |\n",
            yaw(&res.table_i.lf_rh, torque, true),
            yaw(&res.table_i.lf_rh, torque, false),
            yaw(&n.table_i, torque, true),
            yaw(&n.table_i, torque, false)
        );
    }
    let err =
        |f: &StanceFit| f.table_i_pr_off_error.map_or("– (a trial fell)".into(), |e| format!("{:.0} %", 100.0 * e));
    s += &format!(
        "| Table I PR off, mean error at 100 and 200 N·m | – | {} | {} |\n| Fig. 6 pushes matching the paper | – | {} | {} |\n\
         | Fig. 7 matches the paper | – | {} | {} |\n\n",
        err(&fits[0]),
        err(&fits[1]),
        fits[0].fig6_matching,
        fits[1].fig6_matching,
        if fits[0].fig7_matches { "yes" } else { "no" },
        if fits[1].fig7_matches { "yes" } else { "no" }
    );
    let (name, other) = if res.fitting_stance() == 0 { ("splayed", "narrow") } else { ("narrow", "splayed") };
    s + &format!(
        "The evidence points to the **{name}** stance (Table I's push-recovery-off column first, then Fig. 6 and \
         Fig. 7; the stance gain was calibrated in the splayed stance, which favours it on that column). The \
         summary's verdicts are the splayed stance's{}.\n\n",
        if name == "narrow" {
            format!("; read the {name} column above for the {name} stance's, not the {other}")
        } else {
            String::new()
        }
    )
}

fn fig7(r: &RollResponse) -> String {
    let links: Vec<String> = r
        .replays
        .iter()
        .zip([true, false])
        .filter(|(replay, _)| replay.is_some())
        .map(|(_, on)| format!("[PR {}]({})", if on { "on" } else { "off" }, super::replays::fig7_file(on)))
        .collect();
    let links = if links.is_empty() {
        String::new()
    } else {
        format!("3D replays (open in a browser): {}.\n\n", links.join(", "))
    };
    format!(
        "## Fig. 7: roll response to a {:.0} N push\n\nThe paper's Fig. 7 is a hardware experiment; this is its \
         simulated counterpart at a fixed force. PR on: {} (max roll {:.1}°); PR off: {} (max roll {:.1}°).\n\n\
         ![roll response](fig7_roll.svg)\n\n{links}",
        r.force,
        outcome_text(&r.pr_on),
        r.pr_on.max_roll.to_degrees(),
        outcome_text(&r.pr_off),
        r.pr_off.max_roll.to_degrees()
    )
}

fn fig8(r: &RoughTerrain) -> String {
    let mut s = String::from(
        "## Fig. 8: rough terrain, adaptive vs fixed step depth\n\n| seed | adaptive: furthest x [m] | fixed: furthest x [m] |\n|---|---|---|\n",
    );
    for seed in &r.seeds {
        let cell = |d: Depth| {
            let run = seed.run(d);
            format!("{:.2}{}", run.max_x, if run.fell { " (fell)" } else { "" })
        };
        s += &format!("| {} | {} | {} |\n", seed.seed, cell(Depth::Adaptive), cell(Depth::Fixed));
    }
    s + &format!(
        "\nThe obstacle field starts at x = 0.5 m (the front feet are 0.37 m ahead of the trunk origin). \
         The paper's fixed-z_td robot never passes x = 1 m.{}\n\n![x(t)](fig8_x.svg)\n\n![y(t)](fig8_y.svg)\n\n\
         ![bird's-eye](fig8_birdseye.svg)\n\n{}",
        fig8_differences(r),
        fig8_replay_links(r)
    )
}

/// The links to Fig. 8's 3D replays (the first seed's walks), if recorded.
fn fig8_replay_links(r: &RoughTerrain) -> String {
    let links: Vec<String> = r
        .replays
        .iter()
        .zip([true, false])
        .filter(|(replay, _)| replay.is_some())
        .map(|(_, adaptive)| {
            let depth = if adaptive { "adaptive" } else { "fixed" };
            format!("[{depth} step depth]({})", super::replays::fig8_file(adaptive))
        })
        .collect();
    match (links.is_empty(), r.seeds.first()) {
        (false, Some(seed)) => {
            format!("3D replays of seed {} (open in a browser): {}.\n\n", seed.seed, links.join(", "))
        }
        _ => String::new(),
    }
}

/// Where Fig. 8 differs from the paper (empty if no fixed-z_td run got past x = 1 m).
fn fig8_differences(r: &RoughTerrain) -> String {
    let n = r.seeds.len();
    let fixed_past = r.past_1m(Depth::Fixed);
    if fixed_past == 0 {
        return String::new();
    }
    let adaptive_past = r.past_1m(Depth::Adaptive);
    let (fell, wt) = (r.falls(Depth::Fixed), r.walk_time);
    let falls = if fell == 0 {
        format!("our trot survives that: none of the {n} fixed-z_td runs fell within the {wt:.0} s.")
    } else {
        format!("{fell} of the {n} fixed-z_td runs fell within the {wt:.0} s.")
    };
    let (mean_a, mean_f) = (r.mean_furthest(Depth::Adaptive), r.mean_furthest(Depth::Fixed));
    let direction = if mean_a > mean_f {
        format!(
            " The direction of the paper's result holds: the adaptive filter goes further on \
             average ({mean_a:.2} m vs {mean_f:.2} m)."
        )
    } else {
        String::new()
    };
    format!(
        " **Differs in part:** {fixed_past} of our {n} fixed-z_td runs get past x = 1 m (adaptive: \
         {adaptive_past} of {n}). With a fixed step depth the foot target keeps descending to the \
         floor's height even where the foot has met an obstacle (by construction, Fig. 4); {falls}{direction}"
    )
}

fn fig4(s: &StepCurves) -> String {
    format!(
        "## Fig. 4: the ellipse and the cut ellipse\n\nLF walking at 0.2 m/s onto a 5 cm step (riser at x = 0.75 m). \
         LF's z_td at its first touchdown on the step: {}.\n\n![CPG trajectories](fig4_cpg.svg)\n\n",
        match s.z_td {
            Some(z) => format!("{z:.3} m"),
            None => "never reached".into(),
        }
    )
}

fn beyond(res: &Results, robot: Robot) -> String {
    [
        "## Beyond the paper: what we found\n\n".to_string(),
        kinematic_adjustment_per_pair(&res.lateral),
        stiff_stance(&res.beyond, robot),
        impulses(&res.beyond, robot),
        scans_beyond(&res.beyond, &res.lateral),
        yaw_beyond(&res.beyond, &res.table_i),
        paper_capture_point(&res.beyond, &res.table_i, &res.lateral),
    ]
    .concat()
}

/// The paper's capture point alone against the default one (the sustained-push term and the
/// sagittal point, docs/paper-map.md).
fn paper_capture_point(b: &BeyondThePaper, t: &TableI, l: &LateralPushes) -> String {
    let yaw: Vec<String> = b
        .paper_yaw
        .iter()
        .map(|(torque, o)| {
            let ours = t.lf_rh.iter().find(|y| y.torque == *torque);
            let full = ours.map_or_else(|| "not run".to_string(), |y| yaw_text(&y.pr_on));
            let off = ours.map_or_else(|| "not run".to_string(), |y| yaw_text(&y.pr_off));
            format!("{torque:.0} N·m: {} (default PR {full}, PR off {off})", yaw_text(o))
        })
        .collect();
    let (paper, full) = (&b.paper_scan, &l.scans[0]);
    format!(
        "**The paper's capture point alone.** The default push recovery adds two things to Eqs. (28)–(29): \
         the foothold that balances the sustained push the controller estimates from its sensors (the part \
         of the whole-body momentum rate the estimated foot forces leave unexplained), and the sagittal \
         capture point of the lab's ±0.2 m. With the paper's velocity-only lateral and yaw points alone (KA \
         on), from LF/RH's swing start: {}. The lateral scan: held {}, every push held up to {:.0} N \
         (default PR + KA: held {}, up to {:.0} N).\n\n",
        yaw.join("; "),
        paper.held,
        paper.margin,
        full.held,
        full.margin,
    )
}

/// The kinematic adjustment's margins per pair, and the paper's 600 N.
fn kinematic_adjustment_per_pair(l: &LateralPushes) -> String {
    let (ka, no_ka) = (l.scans[0].margin_per_pair, l.scans[1].margin_per_pair);
    let at_600 = match l.pushes.iter().find(|p| p.force == 600.0).map(|p| [!p.outcomes[0].fell, !p.outcomes[1].fell]) {
        Some([false, false]) => ", which our trot does not hold either way",
        Some([true, true]) => ", which our trot holds either way",
        Some([true, false]) => ", which our trot holds only with it",
        Some([false, true]) => ", which our trot holds only without it",
        None => "",
    };
    format!(
        "**Kinematic adjustment.** Per pair (LF/RH / RF/LH), every push of the scan held up to: PR + KA \
         {:.0} / {:.0} N, PR only {:.0} / {:.0} N. The paper found the adjustment decisive at 600 N{at_600}.\n\n",
        ka[0], ka[1], no_ka[0], no_ka[1]
    )
}

/// The stance legs' lateral stiffness and the stiff-stance capture point.
fn stiff_stance(b: &BeyondThePaper, robot: Robot) -> String {
    let p = ControllerParams::default();
    let c = Command::default();
    let k_leg = b.leg_lateral_stiffness;
    let (h0, g, mass) = (p.stance_height, robot.g, robot.mass);
    let t_st = c.duty_factor / c.step_frequency_hz;
    let f_stiff = capture_time(h0, g, 2.0 * k_leg / mass, t_st);
    format!(
        "**Stance stiffness and the stiff-stance capture point.** The stance joint PD ({:.0} N·m/rad) \
         through the leg Jacobian at the nominal stance gives each stance leg a lateral stiffness of \
         {k_leg:.0} N/m; standing on four legs, the robot's measured net lateral stiffness is {:.0} N/m (50 N at \
         the trunk, `standing_lateral_stiffness`). Two stance legs ({:.0} N/m) compare with gravity's \
         m g / h = {:.0} N/m. `CaptureModel::StiffStance` (ours, an option) solves the pendulum of Eqs. 18–29 \
         with that stiffness for zero velocity when the other pair lands ({t_st:.3} s later): \
         Δy = v (h/g) λ coth(λT), λ² = g/h − K/m, Δy/v = {f_stiff:.3} s instead of τ = √(h/g) = {:.3} s. Its \
         premise, a trunk that translates without rolling, braked by the legs, ignores that two diagonal feet \
         cannot resist toppling about the line through them whatever the legs' stiffness. The scan below \
         compares it with the default capture point, which stays the default.\n\n",
        p.kp_stance,
        b.standing_stiffness,
        2.0 * k_leg,
        mass * g / h0,
        (h0 / g).sqrt()
    )
}

/// The table of short impulses.
fn impulses(b: &BeyondThePaper, robot: Robot) -> String {
    let mut s = String::from(
        "**Short impulses** (a lateral force for 0.1 s at the trunk's side, from the start of swing of \
         LF/RH; held or fell):\n\n| impulse [N·s] | Δv [m/s] | PR off | PR, default capture point | PR, stiff-stance capture point |\n|---|---|---|---|---|\n",
    );
    for i in &b.impulses {
        let [off, lip, stiff] = i.held.map(held_text);
        s += &format!("| {:.0} | {:.2} | {off} | {lip} | {stiff} |\n", i.impulse, i.impulse / robot.mass);
    }
    s
}

/// The lateral scan with the stiff-stance capture point, and on grippier ground.
fn scans_beyond(b: &BeyondThePaper, l: &LateralPushes) -> String {
    let (stiff, lip, neither) = (&b.stiff_scan, &l.scans[0], &l.scans[2]);
    let [g_off, g_on] = &b.grippy;
    format!(
        "\nThe 1 s lateral-push scan (both pairs) with the stiff-stance capture point and KA: held {}, every push \
         held up to **{:.0} N** (the default capture point with KA: held {}, up to {:.0} N; PR off, KA off: held {}, \
         up to {:.0} N). On grippier ground (μ = 2 instead of 0.8) the same scan holds {} with PR off (every \
         push up to {:.0} N) and {} with PR + KA (up to {:.0} N): friction matters, and the paper does not give \
         its simulator's.\n\n",
        stiff.held,
        stiff.margin,
        lip.held,
        lip.margin,
        neither.held,
        neither.margin,
        g_off.held,
        g_off.margin,
        g_on.held,
        g_on.margin
    )
}

/// Yaw with the capture points at 100 N·m.
fn yaw_beyond(b: &BeyondThePaper, t: &TableI) -> String {
    let first = t.lf_rh.first();
    let show = |o: Option<&PushOutcome>| o.map(yaw_text).unwrap_or_else(|| "not run".into());
    format!(
        "**Yaw.** Gravity has no moment about the vertical, so a foot placed at the yaw capture point resists \
         yaw only through the horizontal force the stance leg then exerts. In the paper's model that force is \
         the leg's axial force tilted by the offset; the controller's inverse dynamics asks for the trunk \
         acceleration of that model (`StanceModel::Pendulum`, docs/paper-map.md), with the zero acceleration \
         of the rigid model the force came only from the stance PD's error and push recovery did not change \
         the yaw displacement. At 100 N·m (KA on): PR off {}, the default capture point {}, stiff-stance capture point {}.\n\n",
        show(first.map(|y| &y.pr_off)),
        show(first.map(|y| &y.pr_on)),
        show(Some(&b.stiff_yaw_100)),
    )
}
