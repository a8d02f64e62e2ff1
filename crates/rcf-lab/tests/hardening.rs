//! Regression tests of issue #16 for the lab and the CLI: every reproducer of the issue gives a
//! clear one-line error (naming the input, what was expected and what was found) or a correct
//! result, quickly — never a panic, an abort, a hang or a silently wrong run.

use rcf_control::push_recovery::CaptureModel;
use rcf_lab::scenario::{ExpectSpec, RunSummary, Scenario, ScenarioError};
use rcf_lab::sweep::{merge, parse_csv, Bisection, Shard, SweepGrid, CSV_COLUMNS};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn rcf(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rcf")).args(args).output().expect("running rcf")
}

/// Exit code 1 or 2 and one line on stderr containing every `words`.
#[track_caller]
fn assert_clear_error(out: &Output, words: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(matches!(out.status.code(), Some(1 | 2)), "status {:?}: {err}", out.status);
    if out.status.code() == Some(1) {
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
    for w in words {
        assert!(err.contains(w), "{err} should mention {w}");
    }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rcf-hardening-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn parse_err(text: &str) -> String {
    match Scenario::parse(text, "bad.toml") {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => {
            let m = e.to_string();
            assert!(!m.contains('\n') && m.contains("expected") && m.contains("found"), "{m}");
            m
        }
    }
}

fn grid_line(directions: &str, phases: &str) -> String {
    format!("# rcf sweep grid: scenario=trot-in-place-v1 directions={directions} phases={phases} min_force_N=0 max_force_N=1000 tolerance_N=25 push_duration_s=1 push_recovery=off capture_model=lip checks_below=4")
}

// ---------------------------------------------------------------------------------------------
// Sweep shards.

#[test]
fn merge_rejects_a_grid_line_whose_cell_count_overflows_or_is_huge() {
    for (d, p) in [("4294967296", "4294967296"), ("100000000000", "100000"), ("3601", "1"), ("1", "1001")] {
        let text = format!("{}\n{CSV_COLUMNS}\n", grid_line(d, p));
        let e = parse_csv("s.csv", &text).unwrap_err();
        let m = format!("{e:#}");
        assert!(m.contains("s.csv") && m.contains("expected") || m.contains("needs 1 to"), "{m}");
    }
}

#[test]
fn merge_rejects_rows_with_forces_outside_the_grid_range() {
    let head = format!("{}\n{CSV_COLUMNS}\n", grid_line("1", "1"));
    for (row, word) in [
        ("0,0,-5,100,bracketed,5,0,-5,1,1,0,0", "largest_force_held_N"),
        ("0,0,1e308,,held_at_max,5,0,1e308,1,1,0,0", "largest_force_held_N"),
        ("0,0,600,500,bracketed,5,0,600,1,1,0,0", "below"),
        ("0,0,100,125,bracketed,0,0,100,1,1,0,0", "trials"),
        ("0,0,100,125,bracketed,5,0,100,inf,1,0,0", "max_roll_deg"),
    ] {
        let f = parse_csv("s.csv", &format!("{head}{row}\n")).unwrap();
        let m = format!("{:#}", merge(&[f]).unwrap_err());
        assert!(m.contains("s.csv line 3") && m.contains(word), "{row}: {m}");
    }
    let ok = parse_csv("s.csv", &format!("{head}0,0,100,125,bracketed,5,0,100,1,1,0,0\n")).unwrap();
    assert_eq!(merge(&[ok]).unwrap().1.len(), 1);
}

fn grid() -> SweepGrid {
    SweepGrid {
        directions: 4,
        phases: 1,
        bisection: Bisection { lo: 0.0, hi: 1000.0, tolerance: 25.0 },
        duration: 1.0,
        push_recovery: false,
        capture_model: CaptureModel::Lip,
        checks: 4,
        engine: rcf_lab::engines::EngineChoice::RcfSim,
    }
}

#[test]
fn sweep_grids_that_would_run_for_ever_are_rejected() {
    assert!(grid().validate().is_ok());
    let long = SweepGrid { duration: 1e9, ..grid() };
    assert!(long.validate().unwrap_err().to_string().contains("at most 60 s"));
    let fine = SweepGrid { bisection: Bisection { tolerance: 1e-300, ..grid().bisection }, ..grid() };
    assert!(fine.validate().unwrap_err().to_string().contains("tolerance"));
    let checks = SweepGrid { checks: 1_000_000_000, ..grid() };
    assert!(checks.validate().unwrap_err().to_string().contains("check pushes"));
    let t0 = std::time::Instant::now();
    assert_clear_error(&rcf(&["sweep", "--quiet", "--push-duration", "1e9", "--out", "/nonexistent"]), &["60 s"]);
    assert!(t0.elapsed().as_secs_f64() < 20.0);
}

#[test]
fn shard_auto_reads_slurm_and_kubernetes_environments() {
    let env = |vars: &'static [(&'static str, &'static str)]| {
        move |k: &str| vars.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
    };
    let slurm = env(&[("SLURM_ARRAY_TASK_ID", "5"), ("SLURM_ARRAY_TASK_MIN", "1"), ("SLURM_ARRAY_TASK_COUNT", "8")]);
    assert_eq!(Shard::from_env(&slurm).unwrap(), Shard { index: 4, count: 8 });
    let k8s = env(&[("JOB_COMPLETION_INDEX", "2"), ("RCF_SHARD_COUNT", "3")]);
    assert_eq!(Shard::from_env(&k8s).unwrap(), Shard { index: 2, count: 3 });
    for (vars, word) in [
        (env(&[]), "found neither"),
        (env(&[("SLURM_ARRAY_TASK_ID", "3")]), "SLURM_ARRAY_TASK_COUNT"),
        (env(&[("JOB_COMPLETION_INDEX", "3"), ("RCF_SHARD_COUNT", "3")]), "i < N"),
        (env(&[("JOB_COMPLETION_INDEX", "x")]), "JOB_COMPLETION_INDEX"),
    ] {
        let m = format!("{:#}", Shard::from_env(&vars).unwrap_err());
        assert!(m.contains(word), "{m}");
    }
}

// ---------------------------------------------------------------------------------------------
// Scenario files.

#[test]
fn vectors_longer_than_three_are_rejected_not_truncated() {
    let m = parse_err("[[disturbance]]\nforce = [0, 400, 0, 99999]\nat = 1.0\nduration = 1.0\n");
    assert!(m.contains("bad.toml:2") && m.contains("disturbance[0].force") && m.contains("3 numbers"), "{m}");
    let m = parse_err("[terrain]\nkind = \"boxes\"\nboxes = [{ x = [0, 1, 2], y = [0, 1], height = 0.1 }]\n");
    assert!(m.contains("2 numbers"), "{m}");
}

#[test]
fn gait_parameters_that_never_walk_or_hang_are_rejected() {
    let m = parse_err("[gait]\nduty_factor = 1e-4\n");
    assert!(m.contains("gait.duty_factor") && m.contains("0.0001"), "{m}");
    let t0 = std::time::Instant::now();
    let m = parse_err("[gait]\nstep_frequency_hz = 1e-6\n");
    assert!(m.contains("gait.step_frequency_hz") && m.contains("≥ 0.1 Hz"), "{m}");
    assert!(t0.elapsed().as_secs_f64() < 1.0);
    let entries: String = (0..10_001).map(|k| format!("{{ at = {k}.0 }},")).collect();
    let m = parse_err(&format!("[gait]\nschedule = [{entries}]\n"));
    assert!(m.contains("gait.schedule") && m.contains("at most 10000"), "{m}");
}

#[test]
fn terrain_heights_far_beyond_the_robot_are_rejected() {
    let m = parse_err("[terrain]\nheight = 1e300\n");
    assert!(m.contains("terrain.height") && m.contains("[-100, 100]"), "{m}");
    let m = parse_err("[terrain]\nkind = \"boxes\"\nboxes = [{ x = [0.5, 1], y = [-1, 1], height = 30.0 }]\n");
    assert!(m.contains("terrain.boxes[0].height") && m.contains("(0, 2]"), "{m}");
}

#[test]
fn misleading_messages_now_name_the_right_thing() {
    let m = parse_err("[[gait]]\nkind = \"trot\"\n");
    assert!(m.contains("`gait`") && m.contains("a table `[gait]`") && m.contains("array of tables"), "{m}");
    let m = parse_err("duration = 1979-05-27T07:32:00Z\n");
    assert!(m.contains("`duration`") && m.contains("datetime") && !m.contains("$__toml"), "{m}");
    let m = parse_err("[terrain]\nkind = \"rough\"\nx_min = -1e300\nx_max = 1e300\n");
    assert!(!m.contains("terrain.coverage") && m.contains("region"), "{m}");
}

#[test]
fn oversized_scenario_robot_or_shard_files_are_errors_not_hangs() {
    let t0 = std::time::Instant::now();
    let e = Scenario::from_file(Path::new("/dev/zero")).unwrap_err();
    assert!(matches!(e, ScenarioError::Io { .. }) && e.to_string().contains("at most"), "{e}");
    let s = Scenario::parse("[robot]\nurdf = \"/dev/zero\"\n", "bad.toml").unwrap();
    let e = s.build().err().expect("an error").to_string();
    assert!(e.contains("robot.urdf") && e.contains("at most"), "{e}");
    let out = tmp("zero-merge");
    let merged = rcf(&["sweep", "merge", "/dev/zero", "--out", out.to_str().unwrap()]);
    assert_clear_error(&merged, &["/dev/zero", "at most"]);
    std::fs::remove_dir_all(&out).ok();
    assert!(t0.elapsed().as_secs_f64() < 20.0);
}

#[test]
fn expect_upright_reports_a_fall() {
    let mut s = RunSummary {
        name: "x".into(),
        duration: 3.0,
        fell: true,
        fell_at: Some(1.25),
        displacement: [0.0; 2],
        max_roll: 0.0,
        max_pitch: 0.0,
        yaw_change: 0.0,
        push_times: vec![],
        stopped_after_fall: None,
    };
    let upright = ExpectSpec { upright: Some(true) };
    assert!(upright.unmet(&s).unwrap().contains("fell at t = 1.25 s"));
    assert!(ExpectSpec::default().unmet(&s).is_none());
    s.fell_at = None;
    assert!(upright.unmet(&s).is_none());
    assert!(ExpectSpec { upright: Some(false) }.unmet(&s).is_some());
}

// ---------------------------------------------------------------------------------------------
// Library calls and the CLI.

#[test]
fn measurement_rejects_readings_that_are_not_a_12_joint_robot() {
    let s = rcf_sim::SensorReadings { joint_position: vec![0.0; 3], ..Default::default() };
    let e = rcf_lab::closed_loop::measurement(&s).unwrap_err().to_string();
    assert!(e.contains("expected 12 joints") && e.contains("found 3"), "{e}");
}

#[test]
fn outputs_are_not_written_through_symbolic_links() {
    let d = tmp("symlink");
    let victim = d.join("victim.txt");
    std::fs::write(&victim, "keep").unwrap();
    let link = d.join("out.csv");
    std::fs::remove_file(&link).ok();
    std::os::unix::fs::symlink(&victim, &link).unwrap();
    let e = rcf_lab::output::write(&link, b"x").unwrap_err().to_string();
    assert!(e.contains("symbolic link"), "{e}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep");
    // A regular file of the same name is replaced (a run repeated into its own folder).
    let plain = d.join("plain.csv");
    std::fs::write(&plain, "old").unwrap();
    rcf_lab::output::write(&plain, b"new").unwrap();
    assert_eq!(std::fs::read_to_string(&plain).unwrap(), "new");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn walk_durations_outside_the_measured_range_are_rejected() {
    for d in ["1", "NaN", "inf", "1e9", "-3"] {
        let d = &format!("--duration={d}");
        assert_clear_error(&rcf(&["walk", d]), &["--duration", "(2, 3600]"]);
    }
}

#[test]
fn model_fixed_base_needs_a_urdf() {
    assert_clear_error(&rcf(&["model", "--fixed-base"]), &["--urdf"]);
}

/// `rcf run` of a 0.05 s scenario with its standard output read by `reader` (which takes the pipe
/// and drops it, as a reader that goes away): returns what `reader` read, and asserts that the
/// run ended successfully without a panic.
fn run_with_a_reader_that_goes_away(name: &str, reader: impl FnOnce(std::process::ChildStdout) -> String) -> String {
    let d = tmp(name);
    let scenario = d.join("short.toml");
    std::fs::write(&scenario, "duration = 0.05\n").unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_rcf"))
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(d.join("out"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let read = reader(child.stdout.take().unwrap());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && !err.contains("panicked"), "{name}: {:?}: {err}", out.status);
    std::fs::remove_dir_all(&d).ok();
    read
}

#[test]
fn a_closed_stdout_is_not_a_panic() {
    // The reader goes away at once, as with `| true`.
    run_with_a_reader_that_goes_away("pipe", |_| String::new());
}

/// The reader takes the first line and goes away (`rcf run … | head -1`): the lines written after
/// it (the last is the 3D replay's path, written after the replay file) end the run quietly.
#[test]
fn a_stdout_closed_after_the_first_line_is_not_a_panic() {
    use std::io::BufRead;
    let first = run_with_a_reader_that_goes_away("pipe-head", |stdout| {
        let mut line = String::new();
        std::io::BufReader::new(stdout).read_line(&mut line).unwrap();
        line
    });
    assert!(!first.is_empty());
}

#[test]
fn run_exits_non_zero_when_an_expectation_fails() {
    let d = tmp("expect");
    let scenario = d.join("topple.toml");
    std::fs::write(
        &scenario,
        "duration = 3.0\n[[disturbance]]\nforce = [0, 3000, 0]\nat = 0.5\nduration = 1.0\n[expect]\nupright = true\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_rcf"))
        .arg("run")
        .arg(&scenario)
        .args(["--quiet", "--out"])
        .arg(d.join("out"))
        .output()
        .unwrap();
    assert_clear_error(&out, &["topple.toml", "expect.upright", "fell at"]);
    std::fs::remove_dir_all(&d).ok();
}

/// Without the `mujoco` feature, `--engine mujoco` says how to build with it; with it, a scenario
/// on rough ground is refused naming what MuJoCo runs support.
#[test]
fn engine_mujoco_is_a_clear_error_where_it_cannot_run() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let trot = root.join("scenarios/trot_flat.toml");
    let rough = root.join("scenarios/rough_adaptive.toml");
    let out = tmp("engine");
    let out = out.to_str().unwrap();
    if cfg!(feature = "mujoco") {
        let o = rcf(&["run", rough.to_str().unwrap(), "--engine", "mujoco", "--out", out, "--quiet"]);
        assert_clear_error(&o, &["--engine mujoco", "flat ground"]);
    } else {
        let o = rcf(&["run", trot.to_str().unwrap(), "--engine", "mujoco", "--out", out, "--quiet"]);
        assert_clear_error(&o, &["--engine mujoco", "scripts/setup-mujoco.sh", "--features mujoco"]);
        let o = rcf(&["engines-compare"]);
        assert_clear_error(&o, &["engines-compare:", "scripts/setup-mujoco.sh", "--features mujoco"]);
    }
}

// ---------------------------------------------------------------------------------------------
// Second hardening review: robot files, starts after the end, implicit tables, output folders.

/// HyQ's shipped robot file with `edit` applied (its URDF the shipped one), loaded from a file.
fn robot_err(name: &str, edit: impl Fn(&str) -> String) -> String {
    let text = edit(rcf_lab::robot::Robot::shipped_text("hyq"));
    let dir = tmp(&format!("robot-{name}"));
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let e = rcf_lab::robot::Robot::from_file(&path).err().unwrap_or_else(|| panic!("{name}: expected an error"));
    std::fs::remove_dir_all(&dir).ok();
    let m = e.to_string();
    assert!(!m.contains('\n') && m.contains("expected") && m.contains("found"), "{name}: {m}");
    m
}

#[test]
fn robot_files_with_a_pose_height_or_base_the_robot_cannot_have_are_errors() {
    let pose = "lf = [-0.2, 0.75, -1.5]";
    let m = robot_err("nan_pose", |t| t.replacen(pose, "lf = [nan, 0.75, -1.5]", 1));
    assert!(m.contains("standing.lf[0]") && m.contains("lf_haa_joint") && m.contains("NaN"), "{m}");
    let m = robot_err("pose_beyond_limits", |t| t.replacen(pose, "lf = [-0.2, 0.75, 100.0]", 1));
    assert!(m.contains("standing.lf[2]") && m.contains("within the joint's limits") && m.contains("100"), "{m}");
    for (h, shown) in [("nan", "NaN"), ("0.0", "0 m"), ("-0.5", "-0.5"), ("1e9", "1000000000")] {
        let m = robot_err("base_height", |t| t.replacen("base_height = 0.5775", &format!("base_height = {h}"), 1));
        assert!(m.contains("standing.base_height") && m.contains(shown) && m.contains("[0.5558, 1.1550]"), "{m}");
    }
    let m = robot_err("foot_as_base", |t| t.replacen("base_link = \"trunk\"", "base_link = \"lf_foot\"", 1));
    assert!(m.contains("base_link = 'lf_foot'") && m.contains("free-flyer") && m.contains("lf_kfe_joint"), "{m}");
    let m = robot_err("no_name", |t| t.replacen("name = \"hyq\"", "name = \"\"", 1));
    assert!(m.contains("non-empty name"), "{m}");
    let m = robot_err("swapped_joints", |t| {
        t.replacen(
            "haa = \"lf_haa_joint\", hfe = \"lf_hfe_joint\"",
            "haa = \"lf_hfe_joint\", hfe = \"lf_haa_joint\"",
            1,
        )
    });
    assert!(m.contains("hfe 'lf_haa_joint' moved by haa 'lf_hfe_joint', found it moved by joint 'root_joint'"), "{m}");
    let m = robot_err("missing_name_key", |t| t.replacen("name = \"hyq\"", "", 1));
    assert!(m.contains("`(top level)`") && m.contains("`name`"), "{m}");
    // The shipped robots are unchanged by the checks.
    for name in rcf_lab::robot::shipped_names() {
        rcf_lab::robot::Robot::shipped(name).unwrap();
    }
}

#[test]
fn robot_files_and_their_urdfs_are_read_up_to_a_limit_and_named_right() {
    let t0 = std::time::Instant::now();
    let m = rcf_lab::robot::Robot::from_file(Path::new("/dev/zero")).unwrap_err().to_string();
    assert!(m.contains("/dev/zero") && m.contains("at most"), "{m}");
    let m = robot_err("zero_urdf", |t| t.replacen("urdf = \"hyq\"", "urdf = \"/dev/zero\"", 1));
    assert!(m.contains("cannot read the URDF /dev/zero") && m.contains("at most"), "{m}");
    let dir = tmp("robot-reads");
    let m = rcf_lab::robot::Robot::from_file(&dir.join("x.toml")).unwrap_err().to_string();
    assert!(m.contains("cannot read robot file"), "{m}");
    let path = dir.join("missing_urdf.toml");
    std::fs::write(
        &path,
        rcf_lab::robot::Robot::shipped_text("hyq").replacen("urdf = \"hyq\"", "urdf = \"no.urdf\"", 1),
    )
    .unwrap();
    let m = rcf_lab::robot::Robot::from_file(&path).unwrap_err().to_string();
    assert!(m.contains("cannot read the URDF") && m.contains("no.urdf") && m.contains("missing_urdf.toml"), "{m}");
    std::fs::remove_dir_all(&dir).ok();
    assert!(t0.elapsed().as_secs_f64() < 20.0);
}

#[test]
fn pushes_and_faults_that_start_after_the_end_of_the_run_are_errors() {
    let push = "duration = 3.0\n[[disturbance]]\nforce = [0.0, 100.0, 0.0]\nduration = 1.0\n";
    let m = parse_err(&format!("{push}at = 50.0\n"));
    assert!(m.contains("bad.toml:5") && m.contains("disturbance[0].at") && m.contains("duration = 3 s"), "{m}");
    let m = parse_err(&format!("{push}at_swing_start = \"LF_RH\"\nafter = 3.0\n"));
    assert!(m.contains("disturbance[0].after") && m.contains("found 3"), "{m}");
    let m = parse_err("duration = 2.0\n[sensors]\nfault = [{ kind = \"stuck\", at = 5.0, duration = 0.1 }]\n");
    assert!(m.contains("sensors.fault[0].at") && m.contains("before the end of the run"), "{m}");
    // A start within the run is fine, and a shorter duration set in code is not checked (`rcf
    // run --duration`, `rcf trace --to` may stop a run before its push on purpose).
    let mut s = Scenario::parse(&format!("{push}at = 2.5\n"), "ok.toml").unwrap();
    s.duration = 1.0;
    s.validate().unwrap();
}

#[test]
fn an_output_path_that_is_a_file_is_an_error_before_any_work() {
    let dir = tmp("out-file");
    let file = dir.join("a-file");
    std::fs::write(&file, "mine").unwrap();
    let f = file.to_str().unwrap();
    let scenario = dir.join("s.toml");
    std::fs::write(&scenario, "name = \"s\"\nduration = 600.0\n").unwrap();
    let t0 = std::time::Instant::now();
    for args in [
        vec!["run", scenario.to_str().unwrap(), "--out", f],
        vec!["speed", "--speeds", "0.2", "--duration", "600", "--out", f],
        vec!["terrain-suite", "--seeds", "1", "--only", "up10", "--duration", "600", "--out", f],
        vec!["sweep", "--directions", "8", "--phases", "4", "--out", f],
    ] {
        assert_clear_error(&rcf(&args), &["a-file", "expected an output directory", "found a file"]);
    }
    assert!(t0.elapsed().as_secs_f64() < 10.0, "the runs should not have started");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
    std::fs::remove_dir_all(&dir).ok();
}

/// `rcf speed` checks every speed before it runs any: a refused one used to end the command after
/// the others' runs (minutes), losing them.
#[test]
fn refused_speeds_are_errors_before_any_run() {
    let out = tmp("speeds");
    let t0 = std::time::Instant::now();
    let o = rcf(&["speed", "--speeds", "0.2,1e9", "--duration", "600", "--out", out.to_str().unwrap()]);
    assert_clear_error(&o, &["--speeds", "1000000000", "step length"]);
    let o = rcf(&["speed", "--speeds", "0.2,nan", "--duration", "600", "--out", out.to_str().unwrap()]);
    assert_clear_error(&o, &["--speeds", "NaN"]);
    assert!(t0.elapsed().as_secs_f64() < 10.0);
    std::fs::remove_dir_all(&out).ok();
}
