//! Shards and record files: shards partition a study's missions evenly, every record reads
//! back to the same value bit for bit (NaN and infinities included), and a merge checks the
//! study, the plan, the size and that every mission is there once.

use std::path::PathBuf;

use perching_mission::Error;
use perching_mission::Family;
use perching_mission::scenario::PerchKind;
use perching_mission::study::records::FaultOutcome;
use perching_mission::study::shard::{self, Record, Shard, ShardSpec};
use perching_mission::study::{ImpactCell, PerchCase, Sample};
use proptest::prelude::*;

fn sample(seed: u64) -> Sample {
    Sample {
        seed,
        success: seed.is_multiple_of(2),
        cause: if seed.is_multiple_of(2) {
            "perched"
        } else {
            "lost-tracking"
        },
        gust_error_cm: 0.1 + 0.2,
        position_error_cm: f64::NAN,
        impact_error_deg: f64::INFINITY,
        quiet_error_deg: -0.0,
        rejection_error_deg: 1e-300,
        contact_error_deg: f64::MAX,
        first_attempt: true,
        tilt_noise_deg: 1.0 / 3.0,
        command_noise: 5e-324,
        saturated_s: 12.5,
    }
}

fn same_bits(a: &Sample, b: &Sample) -> bool {
    let bits = |s: &Sample| {
        [
            s.gust_error_cm,
            s.position_error_cm,
            s.impact_error_deg,
            s.quiet_error_deg,
            s.rejection_error_deg,
            s.contact_error_deg,
            s.tilt_noise_deg,
            s.command_noise,
            s.saturated_s,
        ]
        .map(f64::to_bits)
    };
    bits(a) == bits(b)
        && (a.seed, a.success, a.cause, a.first_attempt)
            == (b.seed, b.success, b.cause, b.first_attempt)
}

fn file(records: &[Sample], shard: Shard, total: usize) -> (PathBuf, String) {
    (
        PathBuf::from(format!("shard-{}.csv", shard.index)),
        shard::to_file("pareto", 7, shard, total, records).expect("a file"),
    )
}

#[test]
fn a_sample_reads_back_bit_for_bit() {
    let s = sample(4);
    let fields = s.fields();
    let refs: Vec<&str> = fields.iter().map(String::as_str).collect();
    let back = Sample::parse(&refs).expect("parses");
    assert!(same_bits(&s, &back), "{s:?} → {back:?}");
    assert_eq!(Sample::FIELDS.split(',').count(), fields.len());
    // A wrong field is named.
    let mut bad = refs.clone();
    bad[2] = "exploded";
    assert!(
        Sample::parse(&bad)
            .expect_err("refused")
            .contains("cause `exploded`")
    );
    bad = refs.clone();
    bad[1] = "yes";
    assert!(
        Sample::parse(&bad)
            .expect_err("refused")
            .contains("success `yes`")
    );
    assert!(
        Sample::parse(&refs[1..])
            .expect_err("refused")
            .contains("12 fields where 13")
    );
}

#[test]
fn fault_outcomes_and_impact_cells_read_back() {
    let o = FaultOutcome {
        seed: 9,
        cause: "crashed",
        safe: false,
        finite: true,
    };
    let f = o.fields();
    let r: Vec<&str> = f.iter().map(String::as_str).collect();
    assert_eq!(FaultOutcome::parse(&r).expect("parses"), o);
    let cell = ImpactCell {
        seed: 201,
        family: Family::FilteredCascadedEhgo,
        perch: PerchCase {
            kind: PerchKind::Branch,
            diameter: 0.035,
            length: 1.2,
        },
        offset: 0.01,
        speed: 0.25,
        perched: true,
        first_attempt: false,
        peak_force: 40.5,
        net_impulse: 0.1 + 0.2,
        force_integral: 1.25,
        touch_speed: 0.24,
        capture_gap: f64::NAN,
        after_frozen: [0.1, 0.2, 0.3],
        before_frozen: [f64::NAN; 3],
        live: [1.0, 2.0, 3.0],
        misses: 2,
        slips: 1,
    };
    let f = cell.fields();
    let r: Vec<&str> = f.iter().map(String::as_str).collect();
    let back = ImpactCell::parse(&r).expect("parses");
    assert_eq!(format!("{back:?}"), format!("{cell:?}"));
    assert_eq!(ImpactCell::FIELDS.split(',').count(), f.len());
}

#[test]
fn shards_merge_in_any_order_and_a_gap_or_a_repeat_is_refused() {
    let all: Vec<Sample> = (0..7).map(sample).collect();
    let files: Vec<(PathBuf, String)> = (0..3)
        .map(|i| {
            let s = Shard::new(i, 3).expect("a shard");
            let r = s.range(7);
            file(&all[r.start as usize..r.end as usize], s, 7)
        })
        .rev()
        .collect();
    let merged: Vec<Sample> = shard::merge("pareto", 7, 7, &files).expect("merges");
    assert!(merged.iter().zip(&all).all(|(a, b)| same_bits(a, b)));
    let missing = shard::merge::<Sample>("pareto", 7, 7, &files[..2]).expect_err("a gap");
    assert!(matches!(missing, Error::Study(_)), "{missing}");
    let twice = [files.clone(), files[..1].to_vec()].concat();
    let e = shard::merge::<Sample>("pareto", 7, 7, &twice).expect_err("a repeat");
    assert!(e.to_string().contains("appears twice"), "{e}");
    for (study, plan, total) in [("faults", 7, 7), ("pareto", 8, 7), ("pareto", 7, 8)] {
        let e = shard::merge::<Sample>(study, plan, total, &files).expect_err("another run");
        assert!(matches!(e, Error::Parse { line: Some(1), .. }), "{e}");
    }
    // A shard file must hold exactly its share.
    assert!(shard::to_file("pareto", 7, Shard::new(0, 3).expect("a shard"), 7, &all).is_err());
    // A malformed line names the file and the line.
    let (path, text) = &files[0];
    let broken = text.replace(",perched,", ",exploded,");
    let e = shard::merge::<Sample>("pareto", 7, 7, &[(path.clone(), broken)]).expect_err("bad");
    assert!(matches!(e, Error::Parse { line: Some(_), .. }), "{e}");
    assert!(e.to_string().contains("exploded"), "{e}");
}

#[test]
fn a_shard_spec_is_i_of_n_or_env_and_env_needs_an_index() {
    assert_eq!(
        ShardSpec::parse("2/5").expect("valid"),
        ShardSpec::Fixed(Shard { index: 2, count: 5 })
    );
    assert_eq!(ShardSpec::parse("env").expect("valid"), ShardSpec::Env);
    for bad in ["5/5", "1/0", "x/3", "3", "envy"] {
        assert!(ShardSpec::parse(bad).is_err(), "{bad}");
    }
    let vars = |pairs: &'static [(&'static str, &'static str)]| {
        move |name: &str| {
            pairs
                .iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| (*v).to_string())
        }
    };
    let slurm = vars(&[
        ("SLURM_ARRAY_TASK_ID", "7"),
        ("SLURM_ARRAY_TASK_MIN", "5"),
        ("SLURM_ARRAY_TASK_COUNT", "3"),
    ]);
    assert_eq!(
        ShardSpec::Env.resolve(None, slurm).expect("valid"),
        Shard { index: 2, count: 3 }
    );
    assert!(ShardSpec::Env.resolve(Some(3), slurm).is_ok());
    let field = |e: Error| match e {
        Error::Field { field, .. } => field,
        other => panic!("{other}"),
    };
    assert_eq!(
        field(
            ShardSpec::Env
                .resolve(Some(4), slurm)
                .expect_err("disagrees")
        ),
        "--shard-count"
    );
    let below = vars(&[
        ("SLURM_ARRAY_TASK_ID", "4"),
        ("SLURM_ARRAY_TASK_MIN", "5"),
        ("SLURM_ARRAY_TASK_COUNT", "3"),
    ]);
    assert_eq!(
        field(ShardSpec::Env.resolve(None, below).expect_err("below")),
        "SLURM_ARRAY_TASK_ID"
    );
    let k8s = vars(&[("JOB_COMPLETION_INDEX", "3")]);
    assert_eq!(
        ShardSpec::Env.resolve(Some(4), k8s).expect("valid"),
        Shard { index: 3, count: 4 }
    );
    assert_eq!(
        field(ShardSpec::Env.resolve(None, k8s).expect_err("no count")),
        "--shard-count"
    );
    assert_eq!(
        field(ShardSpec::Env.resolve(Some(3), k8s).expect_err("past")),
        "JOB_COMPLETION_INDEX"
    );
    assert_eq!(
        field(ShardSpec::Env.resolve(None, vars(&[])).expect_err("none")),
        "shard"
    );
    // A fixed shard ignores the environment.
    assert_eq!(
        ShardSpec::Fixed(Shard { index: 0, count: 2 })
            .resolve(None, slurm)
            .expect("valid"),
        Shard { index: 0, count: 2 }
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The shards of a study cover its missions once each, in order, with sizes within one.
    #[test]
    fn shards_partition_every_study(total in 0u64..1_000_000, count in 1u64..500) {
        let mut next = 0;
        let mut sizes = Vec::new();
        for index in 0..count {
            let r = Shard { index, count }.range(total);
            prop_assert_eq!(r.start, next);
            next = r.end;
            sizes.push(r.end - r.start);
        }
        prop_assert_eq!(next, total);
        let (lo, hi) = (sizes.iter().min().copied().unwrap_or(0), sizes.iter().max().copied().unwrap_or(0));
        prop_assert!(hi - lo <= 1);
    }
}
