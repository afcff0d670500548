//! Seed sets: the list-and-range syntax both ways, the refusals with their reasons, the
//! configuration's form of a set, and the rule that held-out seeds are not tuning seeds.

use perching_mission::Error;
use perching_mission::config::Config;
use perching_mission::study::Seeds;
use perching_mission::study::seeds::check_disjoint;

fn refused(text: &str) -> String {
    match text.parse::<Seeds>() {
        Err(Error::Field { field, range, .. }) => {
            assert_eq!(field, "seeds");
            range
        }
        other => panic!("{text:?} gave {other:?}"),
    }
}

#[test]
fn lists_and_ranges_parse_in_the_order_written() {
    let s: Seeds = "9001-9004, 17,9100".parse().expect("valid");
    assert_eq!(s.as_slice(), &[9001, 9002, 9003, 9004, 17, 9100]);
    assert_eq!(s.len(), 6);
    assert_eq!(s.first(2), &[9001, 9002]);
    assert_eq!(s.first(100).len(), 6);
    let one: Seeds = "0".parse().expect("valid");
    assert_eq!(one.as_slice(), &[0]);
    let top: Seeds = format!("{}-{}", u64::MAX - 1, u64::MAX)
        .parse()
        .expect("valid");
    assert_eq!(top.as_slice(), &[u64::MAX - 1, u64::MAX]);
}

#[test]
fn a_set_prints_as_its_shortest_list_of_runs_and_reads_back() {
    for (text, shown) in [
        ("1,2,3,5", "1-3,5"),
        ("9001-9040,9100", "9001-9040,9100"),
        ("7", "7"),
        ("5,4,3", "5,4,3"),
        ("10-12,13", "10-13"),
    ] {
        let s: Seeds = text.parse().expect("valid");
        assert_eq!(s.to_string(), shown, "{text}");
        assert_eq!(shown.parse::<Seeds>().expect("reads back"), s);
    }
}

#[test]
fn bad_sets_are_refused_with_the_reason() {
    assert!(refused("").contains("an empty item"));
    assert!(refused("1,,2").contains("an empty item"));
    assert!(refused("x").contains("`x` is not a seed"));
    assert!(refused("-3").contains("is not a seed"));
    assert!(refused("9-3").contains("runs backwards"));
    assert!(refused("1-5,3").contains("seed 3 is given twice"));
    assert!(refused("0-2000000").contains("at most 1000000 seeds"));
    assert!(refused(&format!("0-{}", u64::MAX)).contains("at most"));
    assert!(Seeds::new(Vec::new()).is_err());
    assert!(Seeds::range(u64::MAX, 2).is_err());
    assert!(Seeds::range(5, 0).is_err());
    assert_eq!(
        Seeds::range(201, 3).expect("valid").as_slice(),
        &[201, 202, 203]
    );
}

#[test]
fn a_set_is_a_string_in_the_configuration_file() {
    let c = Config::from_toml("[pareto]\nseeds = \"9001-9003,9100\"\n").expect("valid");
    assert_eq!(c.pareto.seeds.as_slice(), &[9001, 9002, 9003, 9100]);
    let text = c.to_toml().expect("prints");
    assert!(text.contains("seeds = \"9001-9003,9100\""), "{text}");
    assert!(matches!(
        Config::from_toml("[pareto]\nseeds = \"3-1\"\n"),
        Err(Error::Parse { .. })
    ));
}

#[test]
fn held_out_seeds_that_meet_the_tuning_seeds_are_refused_unless_allowed() {
    let tuning: Seeds = "101-106".parse().expect("valid");
    let held_out: Seeds = "100-102,300".parse().expect("valid");
    let e = check_disjoint("pareto.seeds", &held_out, &tuning, false).expect_err("refused");
    let text = e.to_string();
    assert!(
        text.contains("pareto.seeds") && text.contains("shared: 101-102"),
        "{text}"
    );
    assert!(text.contains("--allow-tuning-seeds"), "{text}");
    assert!(check_disjoint("pareto.seeds", &held_out, &tuning, true).is_ok());
    let apart: Seeds = "201-240".parse().expect("valid");
    assert!(check_disjoint("tune.seeds", &apart, &tuning, false).is_ok());
    // Every study of the configuration is checked, with the tuning seeds it names.
    let mut c = Config {
        tuning_seeds: "201".parse().expect("valid"),
        ..Config::default()
    };
    assert!(matches!(
        c.validate(),
        Err(Error::Field {
            field: "tune.seeds",
            ..
        })
    ));
    c.allow_tuning_seeds = true;
    assert!(c.validate().is_ok());
}
