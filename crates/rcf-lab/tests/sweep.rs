//! `rcf sweep`: shard parsing, merging (complete, missing, duplicated, mismatched), determinism
//! across thread counts, and the direction of the physics. Grids are tiny and bisections coarse:
//! one trial is ~4 s of simulated time.

use indicatif::ProgressBar;
use rcf_control::push_recovery::CaptureModel;
use rcf_lab::experiments::{push_point, Warmup};
use rcf_lab::sweep::{
    largest_push_held, largest_push_held_checked, merge, parse_csv, push_trial_from, run_sweep, run_sweep_with, to_csv,
    warmup as sweep_warmup, Bisection, Bracket, Cell, CellResult, PushTrial, Shard, SweepGrid,
};
use std::sync::OnceLock;

/// The warm-up without push recovery, shared by the tests of this file.
fn warmup() -> &'static Warmup {
    static W: OnceLock<Warmup> = OnceLock::new();
    W.get_or_init(|| sweep_warmup(false, CaptureModel::Lip).expect("warm-up"))
}

fn lateral(force: f64) -> PushTrial {
    PushTrial { force, ..PushTrial::default() }
}

fn grid(directions: usize, phases: usize) -> SweepGrid {
    SweepGrid {
        directions,
        phases,
        bisection: Bisection { lo: 0.0, hi: 400.0, tolerance: 100.0 },
        duration: 1.0,
        push_recovery: false,
        capture_model: rcf_control::push_recovery::CaptureModel::Lip,
        checks: 1,
        engine: rcf_lab::engines::EngineChoice::RcfSim,
    }
}

/// A stand-in for the physics: a made-up result per cell, instantly.
fn fake(cell: &Cell) -> anyhow::Result<CellResult> {
    let f = 10.0 + cell.index as f64 * 1.5;
    Ok(CellResult {
        direction_deg: cell.direction_deg,
        phase: cell.phase,
        status: if cell.index % 5 == 4 { Bracket::FellAtMin } else { Bracket::Bracketed },
        largest_force_held: (cell.index % 5 != 4).then_some(f),
        smallest_force_fell: Some(f + 25.0),
        trials: 7,
        restarts: cell.index % 2,
        first_largest_held: Some(f * 3.0),
        max_roll_deg: Some(0.1 * cell.index as f64 + 1.0 / 3.0),
        max_pitch_deg: None,
        lateral_displacement: Some(-0.0123456789),
        displacement_along_push: Some(1e-17),
    })
}

fn shard_csv(g: &SweepGrid, shard: Shard) -> String {
    let rows = run_sweep_with(g, shard, &ProgressBar::hidden(), fake).unwrap();
    to_csv(g, shard, &rows)
}

fn merged_csv(g: &SweepGrid, texts: &[(&str, String)]) -> anyhow::Result<String> {
    let files = texts.iter().map(|(n, t)| parse_csv(n, t)).collect::<anyhow::Result<Vec<_>>>()?;
    let (mg, rows) = merge(&files)?;
    assert_eq!(&mg, g);
    Ok(to_csv(&mg, Shard::ALL, &rows))
}

#[test]
fn shard_parsing() {
    assert_eq!("0/1".parse::<Shard>().unwrap(), Shard::ALL);
    assert_eq!("3/4".parse::<Shard>().unwrap(), Shard { index: 3, count: 4 });
    assert_eq!("1/2".parse::<Shard>().unwrap().to_string(), "1/2");
    let s = Shard { index: 1, count: 3 };
    assert_eq!((0..9).filter(|&i| s.contains(i)).collect::<Vec<_>>(), vec![1, 4, 7]);
    for (bad, says) in [
        ("3/2", "below the count"),
        ("2/2", "below the count"),
        ("0/0", "count N ≥ 1"),
        ("x", "expected a shard i/N"),
        ("", "expected a shard i/N"),
        ("1/", "whole numbers"),
        ("/2", "whole numbers"),
        ("-1/2", "whole numbers"),
        ("1/2/3", "whole numbers"),
        ("a/b", "whole numbers"),
    ] {
        let e = bad.parse::<Shard>().expect_err(bad).to_string();
        assert!(e.contains(says) && e.contains(&format!("'{bad}'")), "{bad}: {e}");
    }
    // A shard built in code is checked before any cell is run.
    for bad in [Shard { index: 0, count: 0 }, Shard { index: 2, count: 2 }] {
        let e = run_sweep(&grid(1, 1), bad, &ProgressBar::hidden()).unwrap_err().to_string();
        assert!(e.contains(&format!("found {bad}")), "{e}");
    }
}

#[test]
fn grid_header_round_trips_and_cells_are_found() {
    let g = SweepGrid {
        directions: 7,
        phases: 3,
        bisection: Bisection { lo: 12.5, hi: 987.25, tolerance: 0.1 },
        ..grid(1, 1)
    };
    assert_eq!(SweepGrid::from_header(&g.header()).unwrap(), g);
    let stiff =
        SweepGrid { push_recovery: true, capture_model: rcf_control::push_recovery::CaptureModel::StiffStance, ..g };
    assert_eq!(SweepGrid::from_header(&stiff.header()).unwrap(), stiff);
    assert!(!g.header().contains("engine="), "rcf-sim's grid line is unchanged: {}", g.header());
    let mujoco = SweepGrid { engine: rcf_lab::engines::EngineChoice::Mujoco(rcf_mujoco::ContactPreset::Matched), ..g };
    assert!(mujoco.header().ends_with(" engine=mujoco-matched"), "{}", mujoco.header());
    assert_eq!(SweepGrid::from_header(&mujoco.header()).unwrap(), mujoco);
    let e = SweepGrid::from_header(&(g.header() + " engine=bullet")).unwrap_err().to_string();
    assert!(e.contains("engine=mujoco-matched or mujoco-default") && e.contains("'bullet'"), "{e}");
    let bad = g.header().replace("capture_model=lip", "capture_model=spring");
    let e = SweepGrid::from_header(&bad).unwrap_err().to_string();
    assert!(e.contains("capture_model") && e.contains("spring"), "{e}");
    for i in 0..g.cell_count() {
        let c = g.cell(i);
        assert_eq!(g.find_cell(c.direction_deg, c.phase), Some(c));
    }
    assert_eq!(g.find_cell(10.0, 0.0), None);
    assert_eq!(g.find_cell(0.0, 0.5), None);
    assert_eq!(g.find_cell(360.0, 0.0), None);
    let e = SweepGrid::from_header("# rcf sweep grid: directions=2").unwrap_err().to_string();
    assert!(e.contains("scenario"), "{e}");
    assert!(SweepGrid::from_header("direction_deg,phase").is_err());
}

#[test]
fn merged_shards_equal_the_unsharded_file() {
    let g = grid(5, 3);
    let all = shard_csv(&g, Shard::ALL);
    let shards: Vec<(&str, String)> =
        [("s0", 0), ("s1", 1), ("s2", 2)].map(|(n, i)| (n, shard_csv(&g, Shard { index: i, count: 3 }))).into();
    // In any order.
    let mut reversed = shards.clone();
    reversed.reverse();
    assert_eq!(merged_csv(&g, &shards).unwrap(), all);
    assert_eq!(merged_csv(&g, &reversed).unwrap(), all);
    // The unsharded file is a shard 0/1 of itself.
    assert_eq!(merged_csv(&g, &[("all", all.clone())]).unwrap(), all);
    // Parsing gives back the same bits.
    let rows = run_sweep_with(&g, Shard::ALL, &ProgressBar::hidden(), fake).unwrap();
    let parsed: Vec<CellResult> = parse_csv("all", &all).unwrap().rows.into_iter().map(|r| r.1).collect();
    assert_eq!(parsed, rows);
}

#[test]
fn merge_errors() {
    let g = grid(4, 2);
    let s = |i| shard_csv(&g, Shard { index: i, count: 3 });
    // A missing shard.
    let e = merged_csv(&g, &[("a", s(0)), ("c", s(2))]).unwrap_err().to_string();
    assert!(e.contains("missing") && e.contains("no file for shard(s) 1/3") && e.contains("found 3 missing"), "{e}");
    // A missing row.
    let cut: String = s(1).lines().filter(|l| !l.starts_with("180,0,")).map(|l| format!("{l}\n")).collect();
    assert_ne!(cut, s(1));
    let e = merged_csv(&g, &[("a", s(0)), ("b", cut), ("c", s(2))]).unwrap_err().to_string();
    assert!(e.contains("found 1 missing: (direction 180°, phase 0)"), "{e}");
    // A duplicated shard, a duplicated row.
    let e = merged_csv(&g, &[("a", s(0)), ("b", s(1)), ("b2", s(1)), ("c", s(2))]).unwrap_err().to_string();
    assert!(e.contains("appears twice") && e.contains("in b line") && e.contains("in b2 line"), "{e}");
    let mut dup = s(2);
    let row = dup.lines().last().unwrap().to_string();
    dup.push_str(&row);
    dup.push('\n');
    let e = merged_csv(&g, &[("a", s(0)), ("b", s(1)), ("c", dup)]).unwrap_err().to_string();
    assert!(e.contains("appears twice"), "{e}");
    // Another grid.
    let other = SweepGrid { bisection: Bisection { tolerance: 50.0, ..g.bisection }, ..g };
    let o1 = shard_csv(&other, Shard { index: 1, count: 3 });
    let e = merged_csv(&g, &[("a", s(0)), ("other", o1), ("c", s(2))]).unwrap_err().to_string();
    assert!(e.contains("other comes from another grid than a") && e.contains("tolerance_N=50"), "{e}");
    // A row that is not in the shard its file declares.
    let wrong = s(1).replace("# shard 1/3", "# shard 0/3");
    let e = merged_csv(&g, &[("a", s(0)), ("b", wrong), ("c", s(2))]).unwrap_err().to_string();
    assert!(e.contains("does not belong to shard 0/3"), "{e}");
    // Not a sweep file; broken rows.
    assert!(parse_csv("x", "").unwrap_err().to_string().contains("empty"));
    assert!(format!("{:#}", parse_csv("x", "a,b\n1,2\n").unwrap_err()).contains("# rcf sweep grid"));
    let bad = s(0).replace("bracketed", "maybe");
    assert!(format!("{:#}", parse_csv("x", &bad).unwrap_err()).contains("found 'maybe'"));
    assert!(merge(&[]).is_err());
}

#[test]
fn push_points_are_where_a_hand_would_push() {
    let close = |d: f64, p: [f64; 3]| {
        let q = push_point(d);
        assert!((q.x - p[0]).abs() < 1e-12 && (q.y - p[1]).abs() < 1e-12 && q.z == p[2], "{d}: {q:?}");
    };
    close(90.0, [0.0, -0.17, 0.0]); // pushed left at the centre of the right side (the paper's)
    close(270.0, [0.0, 0.17, 0.0]);
    close(0.0, [-0.5, 0.0, 0.0]); // pushed forward at the rear face
    close(180.0, [0.5, 0.0, 0.0]);
    close(45.0, [-0.17, -0.17, 0.0]); // a diagonal push meets the long side first
}

#[test]
fn a_small_push_is_held_and_a_huge_one_falls() {
    let w = warmup();
    let small = push_trial_from(w, &lateral(25.0)).unwrap();
    assert!(!small.fell && small.time_to_fall.is_none(), "{small:?}");
    // Pushed to the left, the robot moves to the left and stays upright.
    assert!(small.lateral_displacement() > 0.01 && small.displacement_along(90.0) > 0.01, "{small:?}");
    assert!(small.max_roll.to_degrees() < 10.0, "{small:?}");
    let huge = push_trial_from(w, &lateral(3000.0)).unwrap();
    assert!(huge.fell && huge.time_to_fall.unwrap() < 1.0, "{huge:?}");
    // Forward too.
    let forward = push_trial_from(w, &PushTrial { force: 3000.0, direction_deg: 0.0, ..lateral(0.0) }).unwrap();
    assert!(forward.fell && forward.displacement_along(0.0) > 0.0, "{forward:?}");
    // The warm-up must match the trial.
    let e = push_trial_from(w, &PushTrial { push_recovery: true, ..lateral(25.0) }).unwrap_err().to_string();
    assert!(e.contains("push recovery on") && e.contains("push recovery off"), "{e}");
    assert!(push_trial_from(w, &PushTrial { phase: 1.0, ..lateral(25.0) }).is_err());
    assert!(push_trial_from(w, &PushTrial { force: -1.0, ..lateral(0.0) }).is_err());
}

#[test]
fn a_warm_up_advanced_to_the_phase_gives_the_same_trial() {
    let w = warmup();
    let t = PushTrial { phase: 0.5, ..lateral(25.0) };
    let advanced = w.advanced_to(0.5).unwrap();
    assert_eq!(push_trial_from(w, &t).unwrap(), push_trial_from(&advanced, &t).unwrap());
    let e = push_trial_from(&advanced, &PushTrial { phase: 0.25, ..t }).unwrap_err().to_string();
    assert!(e.contains("already"), "{e}");
}

#[test]
fn bisection_brackets_and_reports_its_bounds() {
    let w = warmup();
    let (d, p, dur) = (90.0, 0.0, 1.0);
    // The lower bound already falls.
    let r = largest_push_held(w, d, p, dur, &Bisection { lo: 3000.0, hi: 4000.0, tolerance: 100.0 }).unwrap();
    assert_eq!((r.status, r.largest_held, r.smallest_fell, r.trials), (Bracket::FellAtMin, None, Some(3000.0), 2));
    // The upper bound is held.
    let r = largest_push_held(w, d, p, dur, &Bisection { lo: 0.0, hi: 20.0, tolerance: 5.0 }).unwrap();
    assert_eq!((r.status, r.largest_held, r.smallest_fell, r.trials), (Bracket::HeldAtMax, Some(20.0), None, 1));
    assert!(largest_push_held(w, d, p, dur, &Bisection { lo: 10.0, hi: 5.0, tolerance: 1.0 }).is_err());
    // Checked: every check below the result holds, the result holds, the bracket's top falls.
    let b = Bisection { lo: 0.0, hi: 800.0, tolerance: 50.0 };
    let c = largest_push_held_checked(w, 0.0, 0.0, dur, &b, 2).unwrap();
    let (held, fell) = (c.result.largest_held.unwrap(), c.result.smallest_fell.unwrap());
    assert_eq!(c.result.status, Bracket::Bracketed);
    assert!(fell - held <= b.tolerance && held <= c.first_largest_held.unwrap(), "{c:?}");
    let run = |force| push_trial_from(w, &PushTrial { force, direction_deg: 0.0, ..lateral(0.0) }).unwrap();
    assert!(!run(held).fell && run(fell).fell);
    assert!(!run(held / 3.0).fell && !run(2.0 * held / 3.0).fell);
    if c.restarts == 0 {
        assert_eq!(Some(held), c.first_largest_held);
    }
    eprintln!("checked bisection forward: {c:?}");
}

/// The real physics on 2 directions × 1 phase: bit-identical on 1 and 2 threads, and the merged
/// shards equal the unsharded run.
#[test]
fn sweep_is_deterministic_across_threads_and_shards() {
    let g = grid(2, 1);
    let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
    let hidden = ProgressBar::hidden();
    let one = pool(1).install(|| run_sweep(&g, Shard::ALL, &hidden)).unwrap();
    let two = pool(2).install(|| run_sweep(&g, Shard::ALL, &hidden)).unwrap();
    assert_eq!(one, two);
    eprintln!("{}", to_csv(&g, Shard::ALL, &one));
    assert!(one.iter().all(|r| r.trials >= 2));
    let shards: Vec<(&str, String)> = [("s0", 0), ("s1", 1)]
        .map(|(n, i)| {
            let s = Shard { index: i, count: 2 };
            (n, to_csv(&g, s, &pool(2).install(|| run_sweep(&g, s, &hidden)).unwrap()))
        })
        .into();
    assert_eq!(merged_csv(&g, &shards).unwrap(), to_csv(&g, Shard::ALL, &one));
}

#[test]
fn heatmap_is_written() {
    let g = grid(6, 3);
    let rows = run_sweep_with(&g, Shard::ALL, &ProgressBar::hidden(), fake).unwrap();
    let path = std::env::temp_dir().join(format!("rcf-sweep-test-{}.svg", std::process::id()));
    rcf_lab::sweep::write_heatmap(&path, &g, &rows).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_file(&path).ok();
    assert!(svg.starts_with("<svg") && svg.contains("Largest push held") && svg.contains("largest push held (N)"));
    assert!(svg.contains("push direction (deg") && svg.contains("&lt;0"), "grey cells labelled");
}

#[test]
fn cli_rejects_bad_shards_and_reports_merge_errors() {
    let rcf = env!("CARGO_BIN_EXE_rcf");
    for bad in ["3/2", "0/0", "x"] {
        let out = std::process::Command::new(rcf).args(["sweep", "--quiet", "--shard", bad]).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(bad) && err.contains("expected"), "{bad}: {err}");
    }
    let dir = std::env::temp_dir().join(format!("rcf-sweep-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let g = grid(3, 2);
    let p0 = dir.join("s0.csv");
    std::fs::write(&p0, shard_csv(&g, Shard { index: 0, count: 2 })).unwrap();
    let out = std::process::Command::new(rcf)
        .args(["sweep", "merge"])
        .arg(&p0)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("missing") && err.contains("1/2"), "{err}");
    let p1 = dir.join("s1.csv");
    std::fs::write(&p1, shard_csv(&g, Shard { index: 1, count: 2 })).unwrap();
    let out = std::process::Command::new(rcf)
        .args(["sweep", "merge", "--quiet"])
        .args([&p0, &p1])
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let merged = std::fs::read_to_string(dir.join("out/robustness.csv")).unwrap();
    assert_eq!(merged, shard_csv(&g, Shard::ALL));
    assert!(dir.join("out/robustness.svg").exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// Issue #12: the robustness map of `rcf sweep`'s defaults (8 directions × 2 phases, 0–1000 N to
/// 25 N, 4 check pushes) holds at least as much with push recovery as without in every cell, and
/// its median rises well above the one without.
#[test]
fn push_recovery_holds_at_least_as_much_in_every_cell_of_the_robustness_map() {
    let map = |push_recovery: bool| {
        let g = SweepGrid {
            directions: 8,
            phases: 2,
            bisection: Bisection { lo: 0.0, hi: 1000.0, tolerance: 25.0 },
            push_recovery,
            checks: 4,
            ..grid(8, 2)
        };
        let rows = run_sweep(&g, Shard::ALL, &ProgressBar::hidden()).unwrap();
        eprintln!("{}", to_csv(&g, Shard::ALL, &rows));
        rows.iter().map(|r| r.largest_force_held.unwrap_or(0.0)).collect::<Vec<f64>>()
    };
    let (on, off) = (map(true), map(false));
    for (k, (a, b)) in on.iter().zip(&off).enumerate() {
        assert!(a >= b, "cell {k}: {a} N held with push recovery, {b} N without ({on:?} vs {off:?})");
    }
    let median = |v: &[f64]| {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        0.5 * (s[s.len() / 2 - 1] + s[s.len() / 2])
    };
    assert!(median(&on) > 1.5 * median(&off), "medians {} vs {}", median(&on), median(&off));
}
