//! Cluster-ready sweeps (issue #16): the shards of a sweep run the way Slurm job arrays and
//! Kubernetes Indexed Jobs run them — one process per shard, in parallel, each told its index
//! by the scheduler's environment and given `--shard auto` — and their merge equals the
//! one-process run, byte for byte.

use std::path::{Path, PathBuf};
use std::process::{Child, Command};

const SCHEDULER_VARS: [&str; 5] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_COUNT",
    "JOB_COMPLETION_INDEX",
    "RCF_SHARD_COUNT",
];

/// A small, coarse grid: 3 directions, 1 phase, a 2-step bisection, no checks.
const GRID: [&str; 12] = [
    "--directions",
    "3",
    "--phases",
    "1",
    "--min-force",
    "0",
    "--max-force",
    "400",
    "--tolerance",
    "150",
    "--check-below",
    "0",
];

fn rcf() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rcf"));
    for v in SCHEDULER_VARS {
        c.env_remove(v);
    }
    c
}

fn sweep(out: &Path, env: &[(&str, String)]) -> Child {
    let mut c = rcf();
    c.arg("sweep").args(GRID).args(["--quiet", "--threads", "1", "--out"]).arg(out);
    if !env.is_empty() {
        c.args(["--shard", "auto"]);
    }
    c.envs(env.iter().map(|(k, v)| (k, v.clone()))).spawn().expect("starting rcf sweep")
}

fn wait(children: Vec<Child>) {
    for c in children {
        let out = c.wait_with_output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
}

/// Merges the shard files of `dir` into `dir/merged` and returns the merged CSV.
fn merged(dir: &Path, count: usize) -> String {
    let shards: Vec<PathBuf> = (0..count).map(|i| dir.join(format!("robustness.shard-{i}-of-{count}.csv"))).collect();
    let out =
        rcf().args(["sweep", "merge", "--quiet"]).args(&shards).arg("--out").arg(dir.join("merged")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::read_to_string(dir.join("merged/robustness.csv")).unwrap()
}

#[test]
fn slurm_array_and_kubernetes_indexed_job_shards_merge_to_the_one_process_run() {
    let root = std::env::temp_dir().join(format!("rcf-cluster-{}", std::process::id()));
    std::fs::create_dir_all(&root).unwrap();
    let whole = root.join("whole");
    wait(vec![sweep(&whole, &[])]);
    let expected = std::fs::read_to_string(whole.join("robustness.csv")).unwrap();

    // Slurm: `sbatch --array=1-3`: task ids 1, 2, 3 of a 3-task array starting at 1.
    let slurm = root.join("slurm");
    wait(
        (1..=3)
            .map(|id| {
                sweep(
                    &slurm,
                    &[
                        ("SLURM_ARRAY_TASK_ID", id.to_string()),
                        ("SLURM_ARRAY_TASK_MIN", "1".into()),
                        ("SLURM_ARRAY_TASK_COUNT", "3".into()),
                    ],
                )
            })
            .collect(),
    );
    assert_eq!(merged(&slurm, 3), expected);

    // Kubernetes: an Indexed Job with `completions: 2` and RCF_SHARD_COUNT=2 in the pod template.
    let k8s = root.join("k8s");
    wait(
        (0..2)
            .map(|i| sweep(&k8s, &[("JOB_COMPLETION_INDEX", i.to_string()), ("RCF_SHARD_COUNT", "2".into())]))
            .collect(),
    );
    assert_eq!(merged(&k8s, 2), expected);
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn shard_auto_without_a_scheduler_is_a_clear_error() {
    let out = rcf().args(["sweep", "--quiet", "--shard", "auto", "--out"]).arg(std::env::temp_dir()).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("SLURM_ARRAY_TASK_ID") && err.contains("JOB_COMPLETION_INDEX"), "{err}");
}
