//! Every study split into shards and merged back writes what the unsharded run writes, byte
//! for byte, for 1, 2, 3 and 7 shards (7 divides none of the studies' sizes, and leaves some
//! shards empty); `--shard env` reads a Slurm array's or a Kubernetes indexed job's index; the
//! merge refuses a missing shard, a shard twice and a shard of another configuration.

#[path = "common/run.rs"]
mod run;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;

fn mission(args: &[&str], env: &[(&str, &str)]) -> Output {
    run::mission_in(None, args, env)
}

fn ok(args: &[&str], env: &[(&str, &str)]) -> String {
    let out = mission(args, env);
    assert!(
        out.status.success(),
        "{args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn refused(args: &[&str], env: &[(&str, &str)], needles: &[&str]) {
    let out = mission(args, env);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} was accepted");
    for n in needles {
        assert!(stderr.contains(n), "{args:?}: no `{n}` in {stderr}");
    }
}

fn temp(name: &str) -> PathBuf {
    run::temp_path("shards", name)
}

/// Every file of `dir` but the record files, by name.
fn outputs(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .expect("an output folder")
        .map(|e| e.expect("an entry").path())
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            !name.starts_with("records-")
        })
        .map(|p| {
            let name = p
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("")
                .to_string();
            (name, std::fs::read(&p).expect("readable"))
        })
        .collect()
}

/// The record files of `dir`, sorted.
fn records(dir: &Path, study: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("a shard folder")
        .map(|e| e.expect("an entry").path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(&format!("records-{study}-")))
        })
        .collect();
    v.sort();
    v
}

/// Flies `study` whole, then as `n` shards merged, for each `n`, and compares the outputs.
fn shards_merge_to_the_whole(study: &str, args: &[&str]) {
    let whole = temp(&format!("{study}-whole"));
    let mut all = vec![study];
    all.extend_from_slice(args);
    let w = whole.to_str().expect("utf-8");
    ok(&[&all[..], &["--out", w]].concat(), &[]);
    let expected = outputs(&whole);
    assert!(!expected.is_empty(), "{study} wrote nothing");
    for n in [1u64, 2, 3, 7] {
        let dir = temp(&format!("{study}-{n}"));
        let d = dir.to_str().expect("utf-8");
        for i in 0..n {
            let spec = format!("{i}/{n}");
            let text = ok(&[&all[..], &["--shard", &spec, "--out", d]].concat(), &[]);
            assert!(
                text.contains(&format!("{study} shard {i}/{n} of ")),
                "{text}"
            );
        }
        let files = records(&dir, study);
        assert_eq!(files.len() as u64, n);
        // Merged in reverse order: the order of the files does not matter.
        let names: Vec<String> = files
            .iter()
            .rev()
            .map(|p| p.to_string_lossy().into_owned())
            .collect();
        let merged = temp(&format!("{study}-{n}-merged"));
        let m = merged.to_str().expect("utf-8");
        let mut merge_args: Vec<&str> = all.clone();
        merge_args.extend(["--out", m, "--merge"]);
        merge_args.extend(names.iter().map(String::as_str));
        ok(&merge_args, &[]);
        let got = outputs(&merged);
        assert_eq!(
            got.keys().collect::<Vec<_>>(),
            expected.keys().collect::<Vec<_>>(),
            "{study}, {n} shards"
        );
        for (name, bytes) in &expected {
            assert!(
                got[name] == *bytes,
                "{study}, {n} shards: {name} differs from the unsharded run"
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
        let _ = std::fs::remove_dir_all(&merged);
    }
    let _ = std::fs::remove_dir_all(&whole);
}

#[test]
fn pareto_shards_merge_to_the_unsharded_run() {
    shards_merge_to_the_whole(
        "pareto",
        &[
            "--controllers",
            "pid,cascaded",
            "--points",
            "2",
            "--seeds",
            "1,2",
        ],
    );
}

#[test]
fn robustness_shards_merge_to_the_unsharded_run() {
    shards_merge_to_the_whole(
        "robustness",
        &[
            "--controllers",
            "pid,standard",
            "--seeds",
            "1-2",
            "--batch",
            "0",
            "--mass-ratios",
            "1,2.5",
            "--inertia-ratios",
            "1",
        ],
    );
}

#[test]
fn fault_matrix_shards_merge_to_the_unsharded_run() {
    shards_merge_to_the_whole("faults", &["--controllers", "pid", "--seeds", "1"]);
}

#[test]
fn impact_shards_merge_to_the_unsharded_run() {
    shards_merge_to_the_whole(
        "impact",
        &[
            "--controllers",
            "standard",
            "--offsets",
            "0",
            "--speeds",
            "0.25",
            "--seeds",
            "201",
        ],
    );
}

#[test]
fn tune_shards_by_family_and_merges_to_the_unsharded_run() {
    shards_merge_to_the_whole(
        "tune",
        &[
            "--controllers",
            "pid,cascaded",
            "--budget",
            "3",
            "--seeds",
            "201-203",
            "--batch",
            "0",
        ],
    );
}

#[test]
fn a_merge_refuses_a_missing_shard_a_shard_twice_and_another_configuration() {
    let dir = temp("refusals");
    let d = dir.to_str().expect("utf-8");
    let study = ["faults", "--controllers", "pid", "--seeds", "1"];
    for i in 0..2 {
        ok(
            &[&study[..], &["--shard", &format!("{i}/2"), "--out", d]].concat(),
            &[],
        );
    }
    let files = records(&dir, "faults");
    let f: Vec<&str> = files.iter().map(|p| p.to_str().expect("utf-8")).collect();
    let out = temp("refusals-out");
    let o = out.to_str().expect("utf-8");
    refused(
        &[&study[..], &["--out", o, "--merge", f[0]]].concat(),
        &[],
        &["have no record", "is a shard missing?"],
    );
    refused(
        &[&study[..], &["--out", o, "--merge", f[0], f[0], f[1]]].concat(),
        &[],
        &["appears twice"],
    );
    // Another configuration (a different seed set) is another plan.
    refused(
        &[
            "faults",
            "--controllers",
            "pid",
            "--seeds",
            "2",
            "--out",
            o,
            "--merge",
            f[0],
            f[1],
        ],
        &[],
        &[
            "not a record file of this faults run",
            "the configuration and flags the shards ran with",
        ],
    );
    // A record file of another study.
    refused(
        &[
            "pareto",
            "--controllers",
            "pid",
            "--points",
            "2",
            "--seeds",
            "1",
            "--out",
            o,
            "--merge",
            f[0],
        ],
        &[],
        &["not a record file of this pareto run"],
    );
    // A settling robustness run cannot be sharded.
    refused(
        &[
            "robustness",
            "--seeds",
            "1-16",
            "--batch",
            "8",
            "--shard",
            "0/2",
            "--out",
            o,
        ],
        &[],
        &["robustness.batch", "0 with --shard or --merge"],
    );
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn shard_env_reads_the_slurm_array_or_the_kubernetes_index() {
    let sweep = ["sweep", "--controllers", "pid", "--missions", "8"];
    let by_flag = temp("env-flag");
    ok(
        &[
            &sweep[..],
            &["--shard", "2/4", "--out", by_flag.to_str().expect("utf-8")],
        ]
        .concat(),
        &[],
    );
    let expected = std::fs::read(by_flag.join("records-2-of-4.csv")).expect("records");
    let slurm = temp("env-slurm");
    ok(
        &[
            &sweep[..],
            &["--shard", "env", "--out", slurm.to_str().expect("utf-8")],
        ]
        .concat(),
        &[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ],
    );
    assert_eq!(
        std::fs::read(slurm.join("records-2-of-4.csv")).expect("records"),
        expected
    );
    // An array numbered from 1: task 3 of 1-4 is shard 2 of 4.
    let slurm1 = temp("env-slurm-1");
    ok(
        &[
            &sweep[..],
            &["--shard", "env", "--out", slurm1.to_str().expect("utf-8")],
        ]
        .concat(),
        &[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ],
    );
    assert_eq!(
        std::fs::read(slurm1.join("records-2-of-4.csv")).expect("records"),
        expected
    );
    let k8s = temp("env-k8s");
    ok(
        &[
            &sweep[..],
            &[
                "--shard",
                "env",
                "--shard-count",
                "4",
                "--out",
                k8s.to_str().expect("utf-8"),
            ],
        ]
        .concat(),
        &[("JOB_COMPLETION_INDEX", "2")],
    );
    assert_eq!(
        std::fs::read(k8s.join("records-2-of-4.csv")).expect("records"),
        expected
    );
    let o = temp("env-refused");
    let o = o.to_str().expect("utf-8");
    let with = |extra: &[&'static str]| -> Vec<&str> {
        [&sweep[..], &["--shard", "env", "--out", o], extra].concat()
    };
    refused(
        &with(&[]),
        &[
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ],
        &["SLURM_ARRAY_TASK_ID = 4"],
    );
    refused(
        &with(&[]),
        &[
            ("SLURM_ARRAY_TASK_ID", "x"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ],
        &["SLURM_ARRAY_TASK_ID = x", "a whole number"],
    );
    refused(
        &with(&[]),
        &[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ],
        &["SLURM_ARRAY_TASK_MIN"],
    );
    refused(
        &with(&["--shard-count", "3"]),
        &[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ],
        &["--shard-count = 3", "SLURM_ARRAY_TASK_COUNT = 4"],
    );
    refused(
        &with(&[]),
        &[("JOB_COMPLETION_INDEX", "1")],
        &["--shard-count"],
    );
    refused(
        &with(&["--shard-count", "2"]),
        &[("JOB_COMPLETION_INDEX", "2")],
        &["JOB_COMPLETION_INDEX = 2"],
    );
    refused(
        &with(&[]),
        &[],
        &["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"],
    );
    for d in [by_flag, slurm, slurm1, k8s] {
        let _ = std::fs::remove_dir_all(d);
    }
}
