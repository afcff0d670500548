//! The Monte Carlo sweep: shards merge into the unsharded report byte for byte; overlapping
//! shards and malformed shard specifications are refused.

use std::path::Path;

use perching_mission::study::sweep::{self, Shard};
use perching_mission::{Family, Tuning};
use proptest::prelude::*;

/// Merges record texts, each under the name `shard.csv`.
fn merge(texts: &[String]) -> perching_mission::Result<Vec<sweep::Record>> {
    let named: Vec<(&Path, String)> = texts
        .iter()
        .map(|t| (Path::new("shard.csv"), t.clone()))
        .collect();
    sweep::merge(&named)
}

const MISSIONS: u64 = 6;
/// Not consecutive, so that a shard is a share of the list, not of a seed range.
const SEEDS: [u64; 6] = [11, 12, 13, 40, 41, 9001];

fn run(shard: Shard) -> Vec<sweep::Record> {
    sweep::run(&SEEDS, shard, &Family::ALL, &Tuning::default(), false).expect("sweep")
}

#[test]
fn shards_merge_to_the_unsharded_report() {
    let whole = run(Shard::WHOLE);
    assert_eq!(whole.len() as u64, MISSIONS * Family::ALL.len() as u64);
    let files: Vec<String> = (0..3)
        .map(|index| sweep::to_file(&run(Shard { index, count: 3 })))
        .collect();
    // The merge order of the files does not matter.
    let reversed: Vec<String> = files.iter().rev().cloned().collect();
    let merged = merge(&reversed).expect("merge");
    assert_eq!(
        sweep::to_file(&merged),
        sweep::to_file(&whole),
        "record files differ"
    );
    let report = sweep::report(&whole);
    assert_eq!(sweep::report(&merged), report, "reports differ");
    assert!(
        report
            .to_string()
            .contains("6 missions per controller (seeds 11-13,40-41,9001)"),
        "{report}"
    );
    for family in Family::ALL {
        assert!(report.contains(&family.to_string()), "{report}");
    }
    // The whole file survives a round trip through text.
    let reread = merge(&[sweep::to_file(&whole)]).expect("reread");
    assert_eq!(sweep::to_file(&reread), sweep::to_file(&whole));
}

#[test]
fn overlapping_or_malformed_shard_files_are_refused() {
    let half = sweep::to_file(&run(Shard { index: 0, count: 2 }));
    let third = sweep::to_file(&run(Shard { index: 0, count: 3 }));
    let twice = merge(&[half.clone(), half.clone()]).expect_err("the same shard twice");
    assert!(twice.to_string().contains("twice"), "{twice}");
    let overlap = merge(&[half.clone(), third]).expect_err("0/2 and 0/3 overlap");
    assert!(overlap.to_string().contains("twice"), "{overlap}");
    let headless =
        merge(&[half.lines().skip(1).collect::<Vec<_>>().join("\n")]).expect_err("no header");
    assert!(headless.to_string().contains("header"), "{headless}");
    let truncated = format!("{}\n1,pid,1,1,0\n", sweep::HEADER);
    assert!(merge(&[truncated]).is_err());
    let unknown = half.replacen("pid", "pd", 1);
    assert!(
        merge(&[unknown])
            .expect_err("unknown controller")
            .to_string()
            .contains("pd")
    );
}

#[test]
fn shard_parse_accepts_i_of_n_and_rejects_the_rest() {
    assert_eq!(Shard::parse("0/1").ok(), Some(Shard::WHOLE));
    assert_eq!(Shard::parse("2/8").ok(), Some(Shard { index: 2, count: 8 }));
    assert_eq!(
        Shard::parse(" 1 / 3 ").ok(),
        Some(Shard { index: 1, count: 3 })
    );
    for bad in [
        "3/2", "2/2", "0/0", "a/2", "1/b", "-1/2", "1", "", "/", "1/2/3", "1.5/3",
    ] {
        assert!(Shard::parse(bad).is_err(), "`{bad}` was accepted");
    }
    assert!(Shard::parse("3/2").unwrap_err().to_string().contains("3/2"));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The shards of any split are disjoint, contiguous and cover every mission once.
    #[test]
    fn shards_partition_the_missions(total in 0u64..100_000, count in 1u64..64) {
        let mut next = 0;
        for index in 0..count {
            let range = Shard { index, count }.range(total);
            prop_assert_eq!(range.start, next);
            prop_assert!(range.end >= range.start);
            next = range.end;
        }
        prop_assert_eq!(next, total);
    }
}
