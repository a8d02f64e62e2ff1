//! `rcf reproduce --quick`: every experiment at reduced size. Checks the report's structure and the
//! direction of the results that our implementation reproduces; the ones it does not reproduce yet
//! (push recovery) are checked to be reported as such, from the measured numbers.

use rcf_lab::reproduce::{reproduce, Options};

#[test]
fn quick_reproduce_writes_the_report_and_the_results_point_the_right_way() {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("reproduce-quick");
    let _ = std::fs::remove_dir_all(&out);
    let r = reproduce(&Options { quick: true, out: out.clone(), progress: false }).unwrap();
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
    // quick: 1 torque, 1 force, margin, narrow, Fig. 7, Fig. 8, Fig. 4.
    assert_eq!(r.rows.len(), 7);
    let res = &r.results;

    // The verdicts follow from the numbers.
    let (_, on, off) = &res.yaw[0];
    let yaw_row = &r.rows[0];
    assert_eq!(yaw_row.matches, !on.fell && (off.fell || on.yaw_displacement.abs() < off.yaw_displacement.abs()));
    let (_, o) = &res.lateral[0];
    assert_eq!(r.rows[1].matches, !o[0].fell && !o[1].fell && o[2].fell);

    // Directions our implementation reproduces.
    // Without a push, the trot in place stays up in the two KA configurations that matter.
    assert!(!res.control_fell[0] && !res.control_fell[2], "control trials {:?}", res.control_fell);
    // A 100 N·m yaw torque for 1 s turns the robot by tens of degrees without PR (paper 31.5°).
    assert!(!off.fell && off.yaw_displacement.to_degrees() > 15.0, "{off:?}");
    // Without push recovery, 400 N is not held (paper: falls).
    assert!(o[2].fell);
    // Rough terrain: the adaptive step depth goes further on average than the fixed one (the
    // paper's fixed-z_td robot never passes x = 1 m; ours sometimes does — the report says so).
    let mean = |a: bool| res.rough.iter().map(|r| if a { r.1.max_x } else { r.2.max_x }).sum::<f64>();
    assert!(mean(true) > mean(false) + 0.2, "adaptive {} vs fixed {}", mean(true), mean(false));
    // Fig. 4: the ellipse is cut about 5 cm up where LF first lands on the 5 cm step.
    let z = res.step_z_td.expect("LF reached the step");
    assert!((z - 0.05).abs() < 0.02, "z_td {z}");
}
