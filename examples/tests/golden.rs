//! The mission's published outputs do not move unless a change means them to: every table,
//! report, record file and trace that `tests/golden/record.sh` collects from the `mission`
//! binary is byte-identical to `tests/data/golden/` (a trace over 64 KiB by its SHA-256).
//!
//! A change that is meant to move the numbers re-blesses them once with
//! `bash examples/tests/golden/record.sh --bless` and says in its commit what moved.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

fn names(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| {
            entry
                .expect("a directory entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect()
}

#[test]
fn the_mission_outputs_are_byte_identical_to_the_golden_record() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let golden = root.join("tests/data/golden");
    let fresh: PathBuf =
        std::env::temp_dir().join(format!("perching-mission-golden-{}", std::process::id()));
    let status = Command::new("bash")
        .arg(root.join("tests/golden/record.sh"))
        .arg(&fresh)
        .env("MISSION_BIN", env!("CARGO_BIN_EXE_mission"))
        .status()
        .expect("bash runs the recording script");
    assert!(status.success(), "the recording script failed: {status}");
    let (expected, got) = (names(&golden), names(&fresh));
    assert_eq!(
        expected, got,
        "the golden record and the fresh one list other files"
    );
    let mut differ = Vec::new();
    for name in &expected {
        let a = std::fs::read(golden.join(name)).expect("a golden file");
        let b = std::fs::read(fresh.join(name)).expect("a fresh file");
        if a != b {
            differ.push(name.clone());
        }
    }
    assert!(
        differ.is_empty(),
        "outputs moved (compare {} with {}): {differ:?}",
        fresh.display(),
        golden.display()
    );
    let _ = std::fs::remove_dir_all(&fresh);
}
