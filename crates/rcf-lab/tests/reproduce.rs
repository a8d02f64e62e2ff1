//! `rcf reproduce --quick`: every experiment at reduced size. Checks the report's structure and the
//! direction of the results that our implementation reproduces; the ones it does not reproduce yet
//! (push recovery) are checked to be reported as such, from the measured numbers.

use rcf_lab::engines::EngineChoice;
use rcf_lab::reproduce::results::Depth;
use rcf_lab::reproduce::{reproduce, Options};

#[test]
fn quick_reproduce_writes_the_report_and_the_results_point_the_right_way() {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("reproduce-quick");
    let _ = std::fs::remove_dir_all(&out);
    let r =
        reproduce(&Options { quick: true, out: out.clone(), progress: false, engine: EngineChoice::RcfSim }).unwrap();
    eprintln!("{}", rcf_lab::reproduce::summary_table(&r.rows));
    eprintln!("quick reproduce: {:.1} s", r.seconds);

    // Structure: every section, every figure, the summary.
    let md = std::fs::read_to_string(&r.report_path).unwrap();
    for heading in [
        "## Summary: paper vs measured",
        "## Set-up",
        "## Table I: yaw torque for 1 s",
        "## Fig. 6: lateral pushes of 1 s",
        "## Narrow stance, push recovery off",
        "## Which stance the paper pushed in",
        "## Fig. 7: roll response",
        "## Fig. 8: rough terrain",
        "## Fig. 4: the ellipse and the cut ellipse",
        "## Parameter set",
    ] {
        assert!(md.contains(heading), "missing section {heading}");
    }
    for fig in
        ["fig6_lateral_400N.svg", "fig7_roll.svg", "fig8_x.svg", "fig8_y.svg", "fig8_birdseye.svg", "fig4_cpg.svg"]
    {
        let len = std::fs::metadata(out.join(fig)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 5000, "{fig}: {len} bytes");
        assert!(md.contains(&format!("]({fig})")), "{fig} not linked from the report");
    }
    // The 3D replays of the figures' runs: written and linked.
    for replay in ["fig7_pr_on.html", "fig7_pr_off.html", "fig8_rough_adaptive.html", "fig8_rough_fixed.html"] {
        let len = std::fs::metadata(out.join(replay)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 100_000, "{replay}: {len} bytes");
        assert!(md.contains(&format!("]({replay})")), "{replay} not linked from the report");
    }
    // quick: 1 torque, 1 force, 400 N with noise, margin, margin over phases, narrow, Fig. 7,
    // Fig. 8, Fig. 4.
    assert_eq!(r.rows.len(), 9);
    let res = &r.results;

    // summary.json: the required keys, the results' numbers, the limit beside the margins.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["rows"].as_array().unwrap().len(), r.rows.len());
    assert_eq!(json["rows"][0]["matches"].as_bool(), Some(r.rows[0].matches));
    let yaw = json["yaw"].as_array().unwrap();
    let pairs: Vec<&str> = yaw.iter().map(|y| y["pair"].as_str().unwrap()).collect();
    assert_eq!(pairs, ["LF_RH", "RF_LH"], "quick: one torque from each pair's swing start");
    let on = res.table_i.rf_lh[0].pr_on.yaw_displacement.abs().to_degrees();
    assert_eq!(yaw[1]["pr_on_deg"].as_f64(), Some(on));
    assert_eq!(yaw[0]["torque_nm"].as_f64(), Some(100.0));
    let lateral = json["lateral"].as_array().unwrap();
    let keys: Vec<(&str, &str)> =
        lateral.iter().map(|l| (l["config"].as_str().unwrap(), l["pair"].as_str().unwrap())).collect();
    let configs = ["pr_ka", "pr", "none"];
    let expected: Vec<(&str, &str)> = configs.iter().flat_map(|&c| [(c, "LF_RH"), (c, "RF_LH")]).collect();
    assert_eq!(keys, expected);
    assert_eq!(lateral[5]["held_up_to_n"].as_f64(), Some(res.lateral.scans[2].margin_per_pair[1]));
    // The margins over push phases: the swing start's scan is the first phase, so no phase-scan
    // margin exceeds it; each is the lowest of its phases'.
    let phased = json["lateral_phases"].as_array().unwrap();
    let keys: Vec<(&str, &str)> =
        phased.iter().map(|l| (l["config"].as_str().unwrap(), l["pair"].as_str().unwrap())).collect();
    assert_eq!(keys, expected);
    for (k, entry) in phased.iter().enumerate() {
        let (c, pair) = (k / 2, k % 2);
        let s = &res.lateral.phase_scans[c];
        assert_eq!(s.phases, [0.0, 0.25], "quick: the swing start and a quarter cycle");
        assert_eq!(s.scans[0], res.lateral.scans[c]);
        let per_phase: Vec<f64> =
            entry["held_up_to_per_phase_n"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        let lowest = per_phase.iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(entry["held_up_to_n"].as_f64(), Some(lowest), "{entry}");
        assert!(lowest <= res.lateral.scans[c].margin_per_pair[pair]);
    }
    assert!(md.contains("push phases"), "the phase scan's row");
    let limit = json["limits"]["lateral_push_1s_n"].as_f64().unwrap();
    assert_eq!(limit, res.limits.lateral_push_1s_n);
    assert!(json["limits"]["yaw_torque_1s_nm"].as_f64().unwrap() > 0.0);
    // The limit is an upper bound on every margin.
    assert!(res.lateral.scans.iter().all(|s| s.margin < limit), "margins {:?} vs limit {limit}", res.lateral.scans);
    assert!(md.contains("**The physical limit**"));
    // Both stances: the narrow one repeats Table I, Fig. 6 and Fig. 7.
    assert_eq!((res.narrow.table_i.len(), res.narrow.pushes.len()), (1, 1));
    let fitting = json["stances"]["fitting"].as_str().unwrap();
    assert_eq!(fitting, ["splayed", "narrow"][res.fitting_stance()]);
    assert!(json["stances"]["narrow"]["fig6_matching"]["tried"].as_u64() == Some(1));

    let off = &res.table_i.lf_rh[0].pr_off;
    let o = &res.lateral.pushes[0].outcomes;
    // The narrow stance is narrower than the default: feet under the hip joints.
    let default_width = rcf_control::controller::ControllerParams::default().stance_width;
    assert!(res.narrow.stance_width < default_width, "{} vs {default_width}", res.narrow.stance_width);
    assert!((res.narrow.stance_width - 0.207).abs() < 0.001, "{}", res.narrow.stance_width);

    // Directions our implementation reproduces.
    // Without a push, the trot in place stays up in the two KA configurations that matter.
    assert!(
        !res.lateral.control_fell[0] && !res.lateral.control_fell[2],
        "control trials {:?}",
        res.lateral.control_fell
    );
    // A 100 N·m yaw torque for 1 s turns the robot by tens of degrees without PR (paper 31.5°).
    assert!(!off.fell && off.yaw_displacement.to_degrees() > 15.0, "{off:?}");
    // Without push recovery, 400 N is not held (paper: falls), with ideal or noisy sensors.
    assert!(o[2].fell);
    assert_eq!(res.lateral.noisy_400[2].held, 0, "{:?}", res.lateral.noisy_400);
    // Rough terrain: the adaptive step depth goes further on average than the fixed one (the
    // paper's fixed-z_td robot never passes x = 1 m; ours sometimes does — the report says so).
    let mean = |d: Depth| res.rough.seeds.iter().map(|s| s.run(d).max_x).sum::<f64>();
    let (a, f) = (mean(Depth::Adaptive), mean(Depth::Fixed));
    assert!(a > f + 0.2, "adaptive {a} vs fixed {f}");
    // Fig. 4: the ellipse is cut about 5 cm up where LF first lands on the 5 cm step.
    let z = res.step.z_td.expect("LF reached the step");
    assert!((z - 0.05).abs() < 0.02, "z_td {z}");
}

/// The static push limits of the report, by hand: feet 0.33 m from the centre line, ±0.25 m of
/// push recovery, 3 cm from the midline at least, h = 0.58 + foot radius.
#[test]
fn push_bounds_match_a_hand_calculation() {
    let p = rcf_control::controller::ControllerParams::default();
    let (m, g) = (86.8, 9.81);
    let b = rcf_lab::reproduce::push_bounds(&p, m, g);
    let h = 0.58 + rcf_dynamics::hyq::FOOT_RADIUS;
    assert!((b.h - h).abs() < 1e-12);
    // Both feet of a diagonal can shift 0.25 m (the inner one would reach 0.30 m before the midline).
    assert!((b.d_diag - 0.25).abs() < 1e-12, "{b:?}");
    assert!((b.f_static_diag - m * g * 0.25 / h).abs() < 1e-9);
    assert!((b.f_1s_diag - b.f_static_diag * (1.0 + (h / g).sqrt())).abs() < 1e-9);
    assert!((b.d_outer - 0.58).abs() < 1e-12);
    assert!((b.f_static_outer - m * g * 0.58 / h).abs() < 1e-9);
    // A narrow stance: the inner foot is held by the midline.
    let narrow = rcf_control::controller::ControllerParams { stance_width: 0.2, ..p };
    let b = rcf_lab::reproduce::push_bounds(&narrow, m, g);
    assert!((b.d_diag - (0.25 + 0.17) / 2.0).abs() < 1e-12, "{b:?}");
}
