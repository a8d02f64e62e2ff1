//! Scenario files: the examples in `scenarios/` parse and build; each kind of bad input is an
//! error naming the dotted key and its line; a short run writes the expected CSV, bit-identically
//! when repeated.

use rcf_lab::scenario::{trace, Pair, Scenario, ScenarioError, TraceError, TraceOptions};
use std::path::{Path, PathBuf};

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn parse_err(text: &str) -> ScenarioError {
    match Scenario::parse(text, "bad.toml") {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

fn build_err(text: &str) -> ScenarioError {
    let s = Scenario::parse(text, "bad.toml").unwrap_or_else(|e| panic!("parse failed: {e}"));
    match s.build() {
        Ok(_) => panic!("expected a build error for:\n{text}"),
        Err(e) => e,
    }
}

/// The message names the key and the line (`bad.toml:<line>:`), and the error carries both.
#[track_caller]
fn assert_points_at(e: &ScenarioError, key: &str, line: usize, found: &str) {
    let msg = e.to_string();
    eprintln!("{msg}");
    assert_eq!(e.key(), Some(key), "{msg}");
    assert_eq!(e.line(), Some(line), "{msg}");
    assert!(msg.contains(&format!("`{key}`")), "{msg}");
    assert!(msg.contains(&format!("bad.toml:{line}:")), "{msg}");
    assert!(msg.contains("expected"), "{msg}");
    assert!(msg.contains(found), "{msg} should mention {found}");
}

#[test]
fn every_example_scenario_parses_and_builds() {
    let mut n = 0;
    let dirs = [scenarios_dir(), scenarios_dir().join("extra")];
    for entry in dirs.iter().flat_map(|d| std::fs::read_dir(d).unwrap()) {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let s = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.name(), path.file_stem().unwrap().to_str().unwrap(), "name = file stem");
        assert!(!s.description.is_empty(), "{}: no description", path.display());
        s.build().unwrap_or_else(|e| panic!("{e}"));
        n += 1;
    }
    assert!(n >= 7, "only {n} scenarios found");
}

#[test]
fn examples_say_what_the_issue_asks() {
    let load = |n: &str| Scenario::from_file(&scenarios_dir().join(n)).unwrap();
    let push = load("lateral_push_400.toml");
    let d = &push.disturbances[0];
    assert_eq!(d.force, Some([0.0, 400.0, 0.0]));
    assert_eq!(d.point, Some([0.0, -0.17, 0.0]));
    assert_eq!((d.after, d.duration), (Some(5.0), 1.0));
    assert_eq!(push.controller.push_recovery, Some(true));
    let yaw = load("yaw_torque_100.toml");
    assert_eq!(yaw.disturbances[0].torque, Some([0.0, 0.0, 100.0]));
    let rough = load("rough_adaptive.toml");
    assert_eq!(rough.terrain.seed, Some(1));
    assert_eq!(rough.terrain.height_max, Some(0.10));
    assert_eq!(rough.gait.step_height, Some(0.12));
    // L_s = V_f D_f / f = 0.12 m.
    let g = &rough.gait;
    assert!((g.schedule[0].vx * g.duty_factor / g.step_frequency_hz.unwrap() - 0.12).abs() < 1e-12);
    assert_eq!(rough.controller.adaptive_step_depth, Some(true));
    // The debugging case of `rcf trace`: the 100 N lateral push of the push trials.
    let small = load("lateral_push_100.toml");
    let d = &small.disturbances[0];
    assert_eq!(
        (d.force, d.point, d.at_swing_start),
        (Some([0.0, 100.0, 0.0]), Some([0.0, -0.17, 0.0]), Some(Pair::LfRh))
    );
    assert_eq!((d.after, d.duration), (Some(5.0), 1.0));
    assert_eq!(small.controller.push_recovery, Some(true));
}

#[test]
fn the_terrain_suite_cells_as_scenarios_run_with_the_suite_parameter_set() {
    // `rcf trace` of these files must show what `rcf terrain-suite` runs (the stairs file once
    // lacked the ground plane, so its traces were not the suite's walks).
    for (file, adaptive) in [("stairs_15_30.toml", true), ("rough_15cm_fixed.toml", false)] {
        let s = Scenario::from_file(&scenarios_dir().join("extra").join(file)).unwrap();
        let run = s.build().unwrap();
        assert_eq!(run.closed_loop.controller.params(), &rcf_lab::terrain_suite::suite_params(adaptive), "{file}");
    }
}

#[test]
fn a_minimal_file_keeps_every_default() {
    let s = Scenario::parse("", "empty.toml").unwrap();
    assert_eq!(s.duration, 10.0);
    assert_eq!(s.name(), "scenario");
    let run = s.build().unwrap();
    let p = run.closed_loop.controller.params();
    let d = rcf_control::controller::ControllerParams::default();
    assert_eq!(p.push_recovery.enabled, d.push_recovery.enabled);
    assert_eq!(p.kinematic_adjustment, d.kinematic_adjustment);
    assert_eq!(p.trunk.enabled, d.trunk.enabled);
    assert_eq!(p.filter.mode, d.filter.mode);
    assert_eq!(p.stance_width, d.stance_width);
    assert_eq!(run.closed_loop.world.config(), &rcf_sim::SimConfig::default());
    // The same start as the closed-loop tests' `hyq_on_flat_ground`.
    let reference = rcf_lab::closed_loop::hyq_on_flat_ground(d).unwrap();
    assert_eq!(run.closed_loop.world.q(), reference.world.q());
}

/// Largest penetration of the four feet into the terrain at the start \[m\].
fn start_penetration(text: &str) -> (f64, f64) {
    let run = Scenario::parse(text, "t.toml").unwrap().build().unwrap();
    let w = &run.closed_loop.world;
    let pen = rcf_dynamics::hyq::FOOT_FRAMES
        .iter()
        .map(|f| w.truth().contacts[w.contact_index(f).unwrap()].penetration)
        .fold(f64::MIN, f64::max);
    (pen, w.q()[2])
}

#[test]
fn the_robot_starts_resting_on_the_terrain() {
    let (pen_flat, z_flat) = start_penetration("");
    // Same static penetration (about 2.5 mm) as on flat ground, on a 0.1 rad slope, on a raised floor,
    // and with a box under the left-front foot (HyQ's LF foot stands near x 0.37, y 0.33).
    for text in [
        "[terrain]\nkind = \"incline\"\npitch = -0.1\n",
        "[terrain]\nkind = \"flat\"\nheight = 0.3\n",
        "[terrain]\nkind = \"boxes\"\nboxes = [{ x = [0.2, 0.6], y = [0.1, 0.6], height = 0.05 }]\n",
    ] {
        let (pen, z) = start_penetration(text);
        assert!((pen - pen_flat).abs() < 1e-9, "{text}: {pen} vs {pen_flat}");
        assert!(z > z_flat, "{text}: lifted");
    }
    let (_, z_box) =
        start_penetration("[terrain]\nkind = \"boxes\"\nboxes = [{ x = [0.2, 0.6], y = [0.1, 0.6], height = 0.05 }]\n");
    assert!((z_box - z_flat - 0.05).abs() < 1e-9, "on the box: {z_box} vs {z_flat}");
}

#[test]
fn switches_reach_the_controller_and_the_simulator() {
    let s = Scenario::parse(
        "seed = 7\n[controller]\npush_recovery = true\nkinematic_adjustment = false\ntrunk_controller = false\n\
         adaptive_step_depth = false\nstance_width = 0.2\n[sensors]\nnoise = \"typical\"\n",
        "s.toml",
    )
    .unwrap();
    let run = s.build().unwrap();
    let p = run.closed_loop.controller.params();
    assert!(p.push_recovery.enabled && !p.kinematic_adjustment && !p.trunk.enabled);
    assert_eq!(p.filter.mode, rcf_control::output_filter::StepDepthMode::Fixed);
    assert_eq!(p.stance_width, 0.2);
    let c = run.closed_loop.world.config();
    assert_eq!(c.sensors, rcf_sim::SensorConfig::typical());
    assert_eq!(c.seed, 7, "sensors.seed defaults to the scenario's seed");
}

// --- unknown keys -------------------------------------------------------------------------------

#[test]
fn unknown_top_level_key() {
    let e = parse_err("name = \"x\"\n\ndurration = 5.0\n");
    assert_points_at(&e, "durration", 3, "durration");
}

#[test]
fn unknown_key_in_a_section() {
    let e = parse_err("[gait]\nkind = \"trot\"\n# speed is not a key\nspeed = 0.3\n");
    assert_points_at(&e, "gait.speed", 4, "speed");
}

#[test]
fn unknown_key_in_a_disturbance_table() {
    let text = "duration = 3.0\n\n[[disturbance]]\nforce = [0, 1, 0]\nat = 1.0\nduration = 1.0\n\n\
                [[disturbance]]\nforse = [0, 1, 0]\nat = 1.0\nduration = 1.0\n";
    assert_points_at(&parse_err(text), "disturbance[1].forse", 9, "forse");
}

#[test]
fn unknown_key_in_a_schedule_entry() {
    let text = "[gait]\nschedule = [\n  { at = 1.0, vx = 0.1 },\n  { at = 2.0, vz = 0.1 },\n]\n";
    assert_points_at(&parse_err(text), "gait.schedule[1].vz", 4, "vz");
}

#[test]
fn missing_required_key() {
    let text = "[[disturbance]]\nforce = [0, 1, 0]\nat = 1.0\n";
    let e = parse_err(text);
    eprintln!("{e}");
    assert!(e.to_string().contains("duration"), "{e}");
    assert_eq!(e.key().map(|k| k.starts_with("disturbance")), Some(true), "{e}");
    assert_eq!(e.line(), Some(1), "{e}");
}

// --- wrong types --------------------------------------------------------------------------------

#[test]
fn string_for_a_number() {
    let e = parse_err("[gait]\nkind = \"trot\"\nduty_factor = \"high\"\n");
    assert_points_at(&e, "gait.duty_factor", 3, "\"high\"");
    assert!(e.to_string().contains("a number"), "{e}");
}

#[test]
fn number_for_a_boolean() {
    let e = parse_err("[gait]\nschedule = [\n  { at = 0.0, walk = 1 },\n]\n");
    assert_points_at(&e, "gait.schedule[0].walk", 3, "1");
}

#[test]
fn wrong_element_type_in_a_vector() {
    let e = parse_err("[[disturbance]]\nduration = 1.0\nat = 1.0\n\nforce = [0.0, \"x\", 0.0]\n");
    assert_points_at(&e, "disturbance[0].force[1]", 5, "\"x\"");
}

#[test]
fn wrong_vector_length() {
    let e = parse_err("[[disturbance]]\nduration = 1.0\nat = 1.0\nforce = [0.0, 1.0]\n");
    assert_points_at(&e, "disturbance[0].force", 4, "2");
}

#[test]
fn negative_seed() {
    let e = parse_err("seed = -3\n");
    assert_points_at(&e, "seed", 1, "-3");
}

// --- out-of-range values ------------------------------------------------------------------------

#[test]
fn negative_duration() {
    assert_points_at(&parse_err("name = \"a\"\nduration = -1.0\n"), "duration", 2, "-1");
}

#[test]
fn duty_factor_outside_its_range() {
    let e = parse_err("[gait]\nkind = \"trot\"\n\nduty_factor = 1.5\n");
    assert_points_at(&e, "gait.duty_factor", 4, "1.5");
    assert!(e.to_string().contains("[0.2, 0.95]"), "{e}");
}

#[test]
fn nan_step_height() {
    assert_points_at(&parse_err("[gait]\nstep_height = nan\n"), "gait.step_height", 2, "NaN");
}

#[test]
fn infinite_push() {
    let e = parse_err("[[disturbance]]\nforce = [0.0, inf, 0.0]\nat = 1.0\nduration = 1.0\n");
    assert_points_at(&e, "disturbance[0].force", 2, "inf");
}

#[test]
fn schedule_out_of_order() {
    let text = "duration = 5\n[gait]\nschedule = [\n  { at = 2.0 },\n  { at = 1.0 },\n]\n";
    assert_points_at(&parse_err(text), "gait.schedule[1].at", 5, "1");
}

#[test]
fn schedule_before_the_start() {
    let text = "duration = 5\n[gait]\nschedule = [{ at = -1.0 }]\n";
    assert_points_at(&parse_err(text), "gait.schedule[0].at", 3, "-1");
}

#[test]
fn negative_push_duration() {
    let e = parse_err("[[disturbance]]\ntorque = [0, 0, 100]\nat_swing_start = \"RF_LH\"\nduration = -1\n");
    assert_points_at(&e, "disturbance[0].duration", 4, "-1");
}

#[test]
fn rough_terrain_heights_inverted() {
    let e = parse_err("[terrain]\nkind = \"rough\"\nheight_min = 0.2\nheight_max = 0.1\n");
    assert_points_at(&e, "terrain.height_max", 4, "0.1");
}

#[test]
fn box_with_empty_footprint() {
    let text = "[terrain]\nkind = \"boxes\"\nboxes = [\n  { x = [1.0, 1.5], y = [-1, 1], height = 0.05 },\n  \
                { x = [2.0, 1.5], y = [-1, 1], height = 0.05 },\n]\n";
    assert_points_at(&parse_err(text), "terrain.boxes[1].x", 5, "[2, 1.5]");
}

#[test]
fn key_of_another_terrain_kind() {
    let e = parse_err("[terrain]\nkind = \"flat\"\nroll = 0.1\n");
    assert_points_at(&e, "terrain.roll", 3, "roll");
}

#[test]
fn stance_width_out_of_range() {
    let e = parse_err("[controller]\nstance_width = 0.0\n");
    assert_points_at(&e, "controller.stance_width", 2, "0");
}

#[test]
fn both_start_kinds() {
    let e = parse_err("[[disturbance]]\ntorque = [0, 0, 1]\nat = 1.0\nat_swing_start = \"LF_RH\"\nduration = 1\n");
    assert_points_at(&e, "disturbance[0].at_swing_start", 4, "both");
}

#[test]
fn step_too_long_for_the_legs_is_caught_at_build() {
    // |V| D_f / f = 3 · 0.55 / 1.604 = 1.03 m > 0.4 m: refused by the controller, reported at vx.
    let text = "[gait]\nschedule = [\n  { at = 0.0 },\n  { at = 2.0, vx = 3.0 },\n]\n";
    assert_points_at(&build_err(text), "gait.schedule[1].vx", 4, "3");
}

// --- bad names ----------------------------------------------------------------------------------

#[test]
fn unknown_gait() {
    let e = parse_err("[gait]\nkind = \"gallop\"\n");
    assert_points_at(&e, "gait.kind", 2, "gallop");
    assert!(e.to_string().contains("trot"), "lists the valid names: {e}");
}

#[test]
fn unknown_terrain_kind() {
    assert_points_at(&parse_err("\n[terrain]\nkind = \"lava\"\n"), "terrain.kind", 3, "lava");
}

#[test]
fn unknown_pair_name() {
    let e = parse_err("[[disturbance]]\ntorque = [0, 0, 1]\nat_swing_start = \"LF_LH\"\nduration = 1\n");
    assert_points_at(&e, "disturbance[0].at_swing_start", 3, "LF_LH");
    assert!(e.to_string().contains("RF_LH"), "{e}");
}

#[test]
fn unknown_noise_level_and_axes() {
    assert_points_at(&parse_err("[sensors]\nnoise = \"loud\"\n"), "sensors.noise", 2, "loud");
    let e = parse_err("[[disturbance]]\ntorque = [0, 0, 1]\nat = 1\nduration = 1\naxes = \"sideways\"\n");
    assert_points_at(&e, "disturbance[0].axes", 5, "sideways");
}

#[test]
fn unknown_robot_model() {
    assert_points_at(&parse_err("[robot]\nmodel = \"spot\"\n"), "robot.model", 2, "spot");
}

#[test]
fn toml_syntax_error_has_its_line() {
    let e = parse_err("name = \"a\"\n[gait\nkind = \"trot\"\n");
    eprintln!("{e}");
    assert!(matches!(e, ScenarioError::Syntax { .. }), "{e}");
    assert_eq!(e.line(), Some(2), "{e}");
}

// --- robots -------------------------------------------------------------------------------------

#[test]
fn the_hyq_urdf_file_builds() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/hyq/hyq.urdf");
    let text = format!("[robot]\nurdf = {:?}\n", urdf.to_str().unwrap());
    Scenario::parse(&text, "hyq_urdf.toml").unwrap().build().unwrap();
}

#[test]
fn a_urdf_that_is_not_a_quadruped_is_refused() {
    let dir = std::env::temp_dir().join(format!("rcf-scenario-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("brick.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="brick"><link name="base"><inertial><mass value="1"/>
           <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>"#,
    )
    .unwrap();
    let scenario = dir.join("brick.toml");
    std::fs::write(&scenario, "# a brick\n[robot]\nurdf = \"brick.urdf\"\n").unwrap();
    let e = Scenario::from_file(&scenario).unwrap().build().err().expect("a brick is not a quadruped");
    let msg = e.to_string();
    eprintln!("{msg}");
    assert_eq!(e.key(), Some("robot.urdf"));
    assert_eq!(e.line(), Some(3));
    assert!(msg.contains("quadruped"), "{msg}");
    // A missing file.
    std::fs::write(&scenario, "[robot]\nurdf = \"nowhere.urdf\"\n").unwrap();
    let e = Scenario::from_file(&scenario).unwrap().build().err().expect("no such file");
    assert_eq!((e.key(), e.line()), (Some("robot.urdf"), Some(2)), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

// --- runs ---------------------------------------------------------------------------------------

fn short_trot_csv() -> Vec<u8> {
    let mut s = Scenario::from_file(&scenarios_dir().join("trot_flat.toml")).unwrap();
    s.duration = 2.5;
    s.sensors.noise = rcf_lab::scenario::NoiseLevel::Typical;
    let mut run = s.build().unwrap();
    let summary = run.run().unwrap();
    assert!((summary.duration - 2.5).abs() < 1e-9);
    assert!(!summary.fell, "{summary}");
    let mut csv = Vec::new();
    run.log().write_csv(&mut csv).unwrap();
    csv
}

#[test]
fn a_short_run_writes_the_expected_csv() {
    let csv = String::from_utf8(short_trot_csv()).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    let mut expected = vec!["time", "base_x", "base_y", "base_z", "roll", "pitch", "yaw", "base_vx", "base_vy"];
    expected.extend(["base_vz", "true_vx_h", "true_vy_h", "est_vx_h", "est_vy_h", "est_vz_h"]);
    let legs = ["lf", "rf", "lh", "rh"];
    let mut named = Vec::new();
    for p in ["q", "qd", "tau"] {
        for l in legs {
            for j in ["haa", "hfe", "kfe"] {
                named.push(format!("{p}_{l}_{j}"));
            }
        }
    }
    for p in ["fz", "contact"] {
        for l in legs {
            named.push(format!("{p}_{l}"));
        }
    }
    named.push("status".into());
    named.push("trunk_active".into());
    for l in legs {
        named.push(format!("dyc_{l}"));
    }
    expected.extend(named.iter().map(String::as_str));
    assert_eq!(lines[0].split(',').collect::<Vec<_>>(), expected);
    // 2.5 s at 1 ms with a row every 10 ms: t = 0, 0.01, ..., 2.5.
    assert_eq!(lines.len(), 1 + 251);
    let col = |name: &str| expected.iter().position(|c| *c == name).unwrap();
    let rows: Vec<Vec<&str>> = lines[1..].iter().map(|l| l.split(',').collect()).collect();
    for (k, cells) in rows.iter().enumerate() {
        assert_eq!(cells.len(), expected.len(), "row {k}");
        let t: f64 = cells[col("time")].parse().unwrap();
        assert!((t - 0.01 * k as f64).abs() < 1e-9, "row {k}: t = {t}");
        assert!(cells.iter().enumerate().all(|(i, c)| i == col("status") || c.parse::<f64>().is_ok()), "row {k}");
    }
    // The controller stands up for 1.5 s; the schedule starts the trot at 2 s.
    let status = |k: usize| rows[k][col("status")];
    assert_eq!((status(0), status(140)), ("standing_up", "standing_up"));
    assert_eq!((status(160), status(199)), ("standing", "standing"));
    assert_eq!((status(201), status(250)), ("walking", "walking"));
    let z: f64 = rows[250][col("base_z")].parse().unwrap();
    assert!(z > 0.5, "walking, z = {z}");
}

#[test]
fn same_scenario_and_seed_give_a_bit_identical_csv() {
    let (a, b) = (short_trot_csv(), short_trot_csv());
    assert!(a == b, "the two logs differ");
}

#[test]
fn a_push_fires_at_the_first_swing_start_after_its_time() {
    let text = "duration = 3.0\n[gait]\nschedule = [{ at = 0.0 }]\n[[disturbance]]\nforce = [0.0, 20.0, 0.0]\n\
                at_swing_start = \"RF_LH\"\nafter = 2.2\nduration = 0.2\n";
    let mut run = Scenario::parse(text, "push.toml").unwrap().build().unwrap();
    let mut prev = run.closed_loop.controller.state.stance[1];
    let mut first_swing_after = None;
    while !run.finished() {
        run.step().unwrap();
        let s = run.closed_loop.controller.state.stance[1];
        if prev && !s && first_swing_after.is_none() && run.time() >= 2.2 {
            first_swing_after = Some(run.time());
        }
        prev = s;
        if let Some(t) = first_swing_after {
            // Acting from the step after the swing start, for 0.2 s.
            let active = run.closed_loop.world.disturbance_active(rcf_sim::DisturbanceId(0));
            let in_window = run.time() < t + 0.2 - 1e-9;
            assert_eq!(active, in_window, "t = {}", run.time());
        }
    }
    let summary = run.run().unwrap();
    let t = first_swing_after.expect("RF swings after 2.2 s");
    assert_eq!(summary.push_times, vec![Some(t)]);
    assert!(!summary.fell, "{summary}");
}

#[test]
fn capture_model_reaches_the_controller_and_a_bad_one_is_named() {
    let s =
        Scenario::parse("[controller]\npush_recovery = true\ncapture_model = \"stiff_stance\"\n", "s.toml").unwrap();
    let run = s.build().unwrap();
    let p = run.closed_loop.controller.params();
    assert_eq!(p.push_recovery.model, rcf_control::push_recovery::CaptureModel::StiffStance);
    let e = parse_err("[controller]\n\ncapture_model = \"spring\"\n");
    assert_points_at(&e, "controller.capture_model", 3, "spring");
}

// --- controller keys ----------------------------------------------------------------------------

#[test]
fn the_sagittal_capture_point_reaches_the_controller_and_a_bad_one_is_named() {
    let params =
        |text: &str| *Scenario::parse(text, "s.toml").unwrap().build().unwrap().closed_loop.controller.params();
    assert_eq!(params("").push_recovery.sagittal_max_offset, None, "the workspace alone by default");
    let on = params("[controller]\npush_recovery = true\npush_recovery_sagittal_offset = 0.15\n");
    assert_eq!(on.push_recovery.sagittal_max_offset, Some(0.15));
    // The sustained-push term: on by default, off for the paper's velocity-only points.
    assert_eq!(params("").push_recovery.disturbance_tau, Some(0.2));
    let paper = params("[controller]\npush_recovery_disturbance = false\n");
    assert_eq!(paper.push_recovery.disturbance_tau, None);
    // The stance's yaw balance: on by default, and a switch.
    assert!(params("").push_recovery.stance_yaw_balance);
    assert!(!params("[controller]\npush_recovery_yaw_balance = false\n").push_recovery.stance_yaw_balance);
    let e = parse_err("[controller]\npush_recovery_sagittal_offset = -0.1\n");
    assert_points_at(&e, "controller.push_recovery_sagittal_offset", 2, "-0.1");
    // The workspace fit of the capture steps: 0.05 rad inside the joint limits by default.
    assert_eq!(params("").push_recovery.workspace_margin, Some(0.05));
    let fit = params("[controller]\npush_recovery_workspace_margin = 0.1\n");
    assert_eq!(fit.push_recovery.workspace_margin, Some(0.1));
    let e = parse_err("[controller]\npush_recovery_workspace_margin = 2.0\n");
    assert_points_at(&e, "controller.push_recovery_workspace_margin", 2, "2");
}

#[test]
fn stance_model_reaches_the_controller_and_a_bad_one_is_named() {
    use rcf_control::controller::StanceModel;
    let params =
        |text: &str| *Scenario::parse(text, "s.toml").unwrap().build().unwrap().closed_loop.controller.params();
    assert_eq!(params("").stance_model, StanceModel::Pendulum, "the paper's model is the default");
    assert_eq!(params("[controller]\nstance_model = \"rigid\"\n").stance_model, StanceModel::Rigid);
    assert_eq!(params("[controller]\nstance_model = \"pendulum\"\n").stance_model, StanceModel::Pendulum);
    let e = parse_err("[controller]\nstance_model = \"stiff\"\n");
    assert_points_at(&e, "controller.stance_model", 2, "stiff");
    assert!(e.to_string().contains("pendulum") && e.to_string().contains("rigid"), "lists the names: {e}");
}

#[test]
fn inverse_dynamics_legs_reaches_the_controller_and_a_bad_one_is_named() {
    let params =
        |text: &str| *Scenario::parse(text, "s.toml").unwrap().build().unwrap().closed_loop.controller.params();
    assert!(!params("").id_loaded_legs_only, "the paper's set is the default");
    assert!(params("[controller]\ninverse_dynamics_legs = \"loaded\"\n").id_loaded_legs_only);
    assert!(!params("[controller]\ninverse_dynamics_legs = \"planned_stance\"\n").id_loaded_legs_only);
    let e = parse_err("[controller]\npush_recovery = true\ninverse_dynamics_legs = \"touching\"\n");
    assert_points_at(&e, "controller.inverse_dynamics_legs", 3, "touching");
    assert!(e.to_string().contains("planned_stance") && e.to_string().contains("loaded"), "lists the names: {e}");
}

#[test]
fn controller_gains_reach_the_controller() {
    let text = "[controller]\ninverse_dynamics = false\nkinematic_adjustment_gain = 0.5\npush_recovery_gain = 0.8\n\
                push_recovery_yaw_lever = 0.0\nkp_stance = 400.0\nkd_stance = 12.0\nkp_swing = 200.0\nkd_swing = 6.0\n\
                trunk_kp_roll = 600.0\ntrunk_kd_roll = 60.0\ntrunk_kp_pitch = 700.0\ntrunk_kd_pitch = 70.0\n\
                trunk_kp_height = 0.0\ntrunk_kd_height = 0.0\n";
    let s = Scenario::parse(text, "s.toml").unwrap();
    let run = s.build().unwrap();
    let p = run.closed_loop.controller.params();
    assert!(!p.inverse_dynamics);
    assert_eq!((p.kinematic_adjustment_gain, p.push_recovery.gain, p.push_recovery.yaw_lever), (0.5, 0.8, Some(0.0)));
    assert_eq!((p.kp_stance, p.kd_stance, p.kp_swing, p.kd_swing), (400.0, 12.0, 200.0, 6.0));
    let t = &p.trunk;
    assert_eq!((t.kp_roll, t.kd_roll, t.kp_pitch, t.kd_pitch), (600.0, 60.0, 700.0, 70.0));
    assert_eq!((t.kp_height, t.kd_height), (0.0, 0.0));
    // Every other parameter keeps its default (the ones the controller computes aside).
    let d = rcf_control::controller::ControllerParams::default();
    assert_eq!((p.stance_width, p.push_recovery.enabled, p.trunk.enabled), (d.stance_width, false, true));
    // The stiff-stance model's leg stiffness follows the stance gain (computed from kp_stance).
    let stiff = |kp: f64| {
        let text = format!("[controller]\nkp_stance = {kp}\n");
        let run = Scenario::parse(&text, "s.toml").unwrap().build().unwrap();
        run.closed_loop.controller.nominal_stance().leg_lateral_stiffness
    };
    assert!((stiff(600.0) / stiff(300.0) - 2.0).abs() < 1e-9);
}

#[test]
fn negative_or_unknown_gains_are_named() {
    let e = parse_err("[controller]\n\ntrunk_kp_roll = -1.0\n");
    assert_points_at(&e, "controller.trunk_kp_roll", 3, "-1");
    let e = parse_err("[controller]\nkp_stance = 300.0\nkp_stanse = 1.0\n");
    assert_points_at(&e, "controller.kp_stanse", 3, "kp_stanse");
    let e = parse_err("[controller]\npush_recovery_gain = nan\n");
    assert_points_at(&e, "controller.push_recovery_gain", 2, "NaN");
}

#[test]
fn a_nested_table_is_an_unknown_key_not_a_syntax_error() {
    // `[controller.gains]` without `[controller]`: a table the span map cannot follow.
    let e = parse_err("duration = 3.0\n[controller.gains]\nkp = 1.0\n");
    assert!(matches!(e, ScenarioError::Invalid { .. }), "{e}");
    assert!(e.to_string().contains("gains") && e.to_string().contains("unknown key"), "{e}");
    assert_eq!(e.line(), Some(2), "{e}");
}

// --- trace --------------------------------------------------------------------------------------

const TRACED: &str = "duration = 3.0\n[gait]\nschedule = [{ at = 1.6 }]\n[[disturbance]]\nforce = [0.0, 50.0, 0.0]\n\
                      at_swing_start = \"LF_RH\"\nafter = 2.0\nduration = 0.3\n";

#[test]
fn trace_prints_the_window_and_every_group_and_leaves_the_run_unchanged() {
    let s = Scenario::parse(TRACED, "trace.toml").unwrap();
    let options =
        TraceOptions { every: 50, from: 2.4, to: Some(2.9), legs: true, contacts: true, joints: true, torques: true };
    let mut out = Vec::new();
    let summary = trace(&mut s.build().unwrap(), &options, &mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let count = |prefix: &str| text.lines().filter(|l| l.starts_with(prefix)).count();
    // Ticks every 50 steps from 2.4 s to 2.9 s (the LF/RH pair swings at about 1.95 s and 2.57 s).
    let ticks: Vec<&str> = text.lines().filter(|l| l.starts_with("t ")).collect();
    assert_eq!(ticks.len(), 11, "{text}");
    assert!(ticks[0].starts_with("t    2.400 |") && ticks[10].starts_with("t    2.900 |"), "{text}");
    assert!(ticks.iter().all(|l| l.contains("walking") && l.contains("stance ") && l.contains("dyc")), "{text}");
    // The run stopped at `to`, as an untraced run stopped there: the trace only reads.
    let mut plain = s.build().unwrap();
    while plain.time() < 2.9 - 1e-9 {
        plain.step().unwrap();
    }
    assert_eq!(plain.summary(), summary);
    assert!((summary.duration - 2.9).abs() < 1e-9);
    // The push start is marked, the summary ends the trace.
    let t_push = summary.push_times[0].expect("the LF/RH pair swings after 2 s");
    assert!(text.contains(&format!("# push 0 starts at t = {t_push:.3} s")), "{text}");
    assert_eq!(text.lines().last(), Some(format!("# {summary}").as_str()));
    // The groups, under every tick.
    for leg in ["LF", "RF", "LH", "RH"] {
        assert_eq!(count(&format!("    {leg} foot (")), 11, "{text}");
    }
    // The ground plane's line (off here: level ground, a level trunk).
    assert_eq!(
        count("    ground plane slope x +0.0° y +0.0° | trunk attitude target roll +0.0° pitch +0.0°"),
        11,
        "{text}"
    );
    for foot in ["lf_foot", "rf_foot", "lh_foot", "rh_foot"] {
        assert_eq!(count(&format!("    contact {foot} at (")), 11, "{text}");
    }
    for row in ["    q ", "    q_err ", "    tau "] {
        assert_eq!(count(row), 11, "{text}");
    }
    // Torque sources for each stance leg: two or four per tick in a trot.
    let sources = text.lines().filter(|l| l.contains("force on the ground asked for by feed-forward (")).count();
    assert!((22..=44).contains(&sources), "{sources}: {text}");
}

#[test]
fn trace_without_groups_prints_one_line_per_tick() {
    let s = Scenario::parse(TRACED, "trace.toml").unwrap();
    let mut out = Vec::new();
    trace(&mut s.build().unwrap(), &TraceOptions { every: 100, to: Some(1.0), ..TraceOptions::default() }, &mut out)
        .unwrap();
    let text = String::from_utf8(out).unwrap();
    assert_eq!(text.lines().filter(|l| l.starts_with("t ")).count(), 10, "{text}");
    assert!(text.lines().all(|l| l.starts_with("t ") || l.starts_with('#')), "{text}");
}

#[test]
fn trace_options_out_of_range_are_errors() {
    let s = Scenario::parse(TRACED, "trace.toml").unwrap();
    let bad = |o: TraceOptions| match trace(&mut s.build().unwrap(), &o, &mut Vec::new()) {
        Err(e @ TraceError::Option { .. }) => e.to_string(),
        other => panic!("expected an option error, got {other:?}"),
    };
    let d = TraceOptions::default();
    assert!(bad(TraceOptions { every: 0, ..d }).contains("`every`"));
    assert!(bad(TraceOptions { from: 3.0, ..d }).contains("`from`"));
    assert!(bad(TraceOptions { from: f64::NAN, ..d }).contains("`from`"));
    let e = bad(TraceOptions { from: 2.0, to: Some(1.0), ..d });
    assert!(e.contains("`to`") && e.contains("found 1"), "{e}");
}
