//! Running the `mission` binary, and the temporary folders the tests write into (included by
//! path by each test binary that needs them; each uses its share).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicU32, Ordering};

/// The variables a batch scheduler sets for an array task (`--shard env` reads them): removed
/// from every run, so that the tests behave the same inside a Slurm or Kubernetes job.
const SCHEDULER_VARIABLES: [&str; 4] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_COUNT",
    "JOB_COMPLETION_INDEX",
];

/// `mission args` in `dir` (this process's folder for `None`), with `env` set.
pub(crate) fn mission_in(dir: Option<&Path>, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_mission"));
    command.args(args);
    for variable in SCHEDULER_VARIABLES {
        command.env_remove(variable);
    }
    command.envs(env.iter().copied());
    if let Some(dir) = dir {
        command.current_dir(dir);
    }
    command.output().expect("the mission binary runs")
}

/// `mission args`.
pub(crate) fn mission(args: &[&str]) -> Output {
    mission_in(None, args, &[])
}

/// A command's output as text.
pub(crate) fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A folder under the system temp dir named for the test binary (`prefix`), `name`, this
/// process and this call, so that no two tests share one: absent (an earlier run's is
/// removed), for a command to create.
pub(crate) fn temp_path(prefix: &str, name: &str) -> PathBuf {
    static CALLS: AtomicU32 = AtomicU32::new(0);
    let dir = std::env::temp_dir().join(format!(
        "perching-mission-{prefix}-{}-{name}-{}",
        std::process::id(),
        CALLS.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The same folder, created empty.
pub(crate) fn temp_dir(prefix: &str, name: &str) -> PathBuf {
    let dir = temp_path(prefix, name);
    std::fs::create_dir_all(&dir).expect("a temp folder");
    dir
}
