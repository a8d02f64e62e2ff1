//! The speed table's walks (the cadence following the speed) and the terrain suite's terrains and
//! walks, at reduced sizes.

use rcf_control::cadence::CadenceMode;
use rcf_control::controller::{Command, ControllerParams};
use rcf_lab::closed_loop::hyq_on_flat_ground;
use rcf_lab::speed::{speed_command, speed_run};
use rcf_lab::terrain_suite::{run_suite, suite_params, suite_table, suite_walk_with, SuiteRun, SuiteTerrain, GOAL_X};

/// One walk of the suite (adaptive step depth) on `terrain`'s variant `seed` for `walk_time`
/// seconds with the suite's parameters, and one with `switch_off` applied to them.
fn with_and_without(
    terrain: SuiteTerrain,
    seed: u64,
    walk_time: f64,
    switch_off: impl Fn(&mut ControllerParams),
) -> (SuiteRun, SuiteRun) {
    let with = suite_walk_with(terrain, seed, suite_params(true), walk_time).unwrap();
    let mut p = suite_params(true);
    switch_off(&mut p);
    (with, suite_walk_with(terrain, seed, p, walk_time).unwrap())
}

#[test]
fn the_flying_and_the_running_trot_track_their_commands_within_ten_percent() {
    // 1.3 m/s (the flying trot's anchor) and 2.5 m/s: the ramp takes 2.6 s and 5 s, then 2 s of
    // settling before the measurement.
    for (v, walk) in [(1.3, 7.0), (2.5, 10.0)] {
        let r = speed_run(v, walk).unwrap();
        assert!(!r.fell && r.measured > 2.0, "{r:?}");
        assert!(r.tracking_error().abs() < 0.1, "{v} m/s: {r:?}");
        assert!(r.max_roll_pitch.iter().all(|&a| a < 5.0), "{v} m/s: {r:?}");
        assert!(r.cost_of_transport > 0.0 && r.cost_of_transport < 1.0, "{r:?}");
    }
}

#[test]
fn the_default_speed_command_walks_with_the_paper_cadence_and_a_fast_one_is_accepted() {
    let mut cl = hyq_on_flat_ground(Default::default()).unwrap();
    cl.controller.set_command(speed_command(0.35)).unwrap();
    let c = *cl.controller.command();
    let d = Command::default();
    assert_eq!(
        (c.step_frequency_hz, c.duty_factor, c.step_height, c.stance_shift),
        (d.step_frequency_hz, d.duty_factor, d.step_height, 0.0)
    );
    // 3 m/s at the paper's fixed cadence needs a 0.65 m step (refused); following the speed, 0.35 m.
    let fixed = Command { walk: true, forward_velocity: 3.0, ..Command::default() };
    assert!(cl.controller.set_command(fixed).is_err());
    cl.controller.set_command(Command { cadence: CadenceMode::FromSpeed, ..fixed }).unwrap();
}

#[test]
fn every_suite_terrain_builds_flat_under_the_standing_robot() {
    for t in SuiteTerrain::ALL {
        assert_eq!(SuiteTerrain::from_id(t.id()).unwrap(), t);
        for seed in [1, 2] {
            let g = t.build(seed).unwrap();
            for (x, y) in [(0.4, 0.33), (-0.4, -0.33), (0.0, 0.0)] {
                assert!(g.height_at(x, y).abs() < 1e-9, "{} seed {seed} at ({x}, {y})", t.name());
            }
        }
    }
    assert!(SuiteTerrain::from_id("moon").unwrap_err().to_string().contains("rough10"));
}

#[test]
fn a_short_suite_on_the_heightfield_and_the_step_down_runs_and_tabulates() {
    let cells = run_suite(&[SuiteTerrain::Heightfield, SuiteTerrain::StepDown10], 1, 6.0).unwrap();
    assert_eq!(cells.len(), 4);
    for c in &cells {
        assert_eq!(c.runs.len(), 1);
        let r = c.runs[0];
        // 6 s at 0.35 m/s cannot reach the goal.
        assert!(!r.success && r.distance < GOAL_X && r.peak_foot_force > 0.0, "{c:?}");
    }
    let table = suite_table(&cells);
    assert!(
        table.contains("| random heightfield | adaptive |") && table.contains("| step down 10 cm | fixed |"),
        "{table}"
    );
}

#[test]
fn the_trot_stands_up_on_a_20_degree_incline_and_climbs_it_with_the_ground_plane() {
    use rcf_lab::scenario::Scenario;
    let path = format!("{}/../../scenarios/extra/incline_up_20.toml", env!("CARGO_MANIFEST_DIR"));
    let mut run = Scenario::from_file(path.as_ref()).unwrap().build().unwrap();
    let s = run.run().unwrap();
    // 12 s of walking at 0.35 m/s: 4.2 m commanded; the trunk parallel to the slope (20°).
    assert!(!s.fell, "{s}");
    assert!(s.displacement[0] > 3.0 && s.displacement[1].abs() < 1.0, "{s}");
    assert!((s.max_pitch.to_degrees() - 20.0).abs() < 8.0 && s.max_roll.to_degrees() < 8.0, "{s}");
}

#[test]
fn the_suite_walks_up_and_down_10_degree_ramps_with_the_ground_plane() {
    // Both step depths: without the ground plane all four fell (docs/terrain-suite.md, before).
    let cells = run_suite(&[SuiteTerrain::InclineUp10, SuiteTerrain::InclineDown10], 1, 20.0).unwrap();
    assert_eq!(cells.len(), 4);
    for c in &cells {
        assert!(c.runs[0].success, "{c:?}");
    }
}

#[test]
fn the_stumble_reflex_climbs_the_15_cm_step_that_stops_the_trot_without_it() {
    // Blind, adaptive step depth, three variants of the step (its edge at 0.8–1.1 m). Without
    // the side-strike check and the reflex (the paper's load-only touchdown) every walk stays
    // at the riser: its face is taken for a touchdown and the foot slides off (main before the
    // reflex: 0/20).
    for seed in 1..=3 {
        let (with, without) = with_and_without(SuiteTerrain::StepUp15, seed, 18.0, |p| p.stumble.enabled = false);
        assert!(with.success, "seed {seed} with the reflex: {with:?}");
        assert!(!without.success && without.distance < 1.2, "seed {seed} without the reflex: {without:?}");
    }
}

#[test]
fn the_careful_gait_climbs_the_stairs_on_which_the_trot_falls_without_it() {
    // The suite's stairs cell (five 15 cm stairs of 30 cm, blind, adaptive step depth), four
    // variants of the first stair's x: with the careful gait after strikes every walk reaches
    // x = 4 m within 20 s; without it (the Fig. 8 cadence throughout) each falls on the stairs.
    for seed in [2, 3, 5, 6] {
        let (with, without) = with_and_without(SuiteTerrain::Stairs, seed, 20.0, |p| p.careful_gait.enabled = false);
        assert!(with.success, "seed {seed} with the careful gait: {with:?}");
        assert!(without.fell, "seed {seed} without the careful gait: {without:?}");
    }
}

#[test]
fn a_swing_that_starts_at_its_foot_climbs_the_stairs_where_a_lunging_swing_stalls() {
    // The same stairs cell: with each swing starting where its foot is along its travel (the
    // lift-off lag spread over the swing, `FilterParams::swing_from_foot`) these walks reach
    // x = 4 m within 20 s; with Eq. (7)'s catch-up alone the swing after a stance cut short by a
    // riser lunges into the next riser's face before it rises, and the walk does not get there.
    for seed in [10, 14, 15, 18] {
        let (with, without) = with_and_without(SuiteTerrain::Stairs, seed, 20.0, |p| p.filter.swing_from_foot = false);
        assert!(with.success, "seed {seed} with the swing from the foot: {with:?}");
        assert!(!without.success, "seed {seed} with Eq. (7) alone: {without:?}");
    }
}
