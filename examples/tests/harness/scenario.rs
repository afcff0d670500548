//! The scenario's ranges: every rule of `scenario::RANGES` at, inside and just outside its
//! bounds, non-finite and absurd values, the contact offset against the mechanism's reach,
//! the fault windows and the rates; each refusal names the field, the value and the range.

use perching_mission::Error;
use perching_mission::scenario::{BiasJump, RANGES, Range, Rates, RotorLoss, Scenario, Window};
use proptest::prelude::*;

/// Sets the field a range rule names.
fn set(s: &mut Scenario, field: &str, v: f64) {
    match field {
        "scenario.fan_speed" => s.fan_speed = v,
        "scenario.turbulence" => s.turbulence = v,
        "scenario.perch_diameter" => s.perch_diameter = v,
        "scenario.mass_error" => s.mass_error = v,
        "scenario.inertia_error" => s.inertia_error = v,
        "scenario.approach_offset" => s.approach_offset = v,
        "scenario.noise_scale" => s.noise_scale = v,
        "scenario.nominal_mass_ratio" => s.nominal_mass_ratio = v,
        "scenario.nominal_inertia_ratio" => s.nominal_inertia_ratio = v,
        "scenario.approach_speed" => s.approach_speed = v,
        "scenario.strip_asymmetry" => s.strip_asymmetry = v,
        "scenario.faults.trigger_delay" => s.faults.trigger_delay = v,
        "scenario.perch.length" => {
            // A branch's length is checked only on a branch.
            s.perch.kind = perching_mission::scenario::PerchKind::Branch;
            s.perch.length = v;
        }
        other => panic!("no setter for {other}"),
    }
}

/// The refusal of `s`, as (field, value, range); `None` when it validates.
fn refusal(s: &Scenario) -> Option<(&'static str, String, String)> {
    match s.validate() {
        Ok(()) => None,
        Err(Error::Field {
            field,
            value,
            range,
        }) => Some((field, value, range)),
        Err(other) => panic!("not a field error: {other}"),
    }
}

fn with(field: &str, v: f64) -> Scenario {
    let mut s = Scenario::nominal(1);
    set(&mut s, field, v);
    s
}

#[test]
fn the_nominal_scenario_and_the_default_validate() {
    assert_eq!(refusal(&Scenario::nominal(1)), None);
    assert_eq!(refusal(&Scenario::default()), None);
    assert_eq!(Scenario::default(), Scenario::nominal(1));
}

#[test]
fn every_range_accepts_its_bounds_and_its_interior() {
    for r in RANGES {
        for v in [r.lo, r.hi, 0.5 * (r.lo + r.hi), r.lo + 0.1 * (r.hi - r.lo)] {
            assert_eq!(refusal(&with(r.field, v)), None, "{} = {v}", r.field);
        }
    }
}

#[test]
fn every_range_refuses_just_outside_naming_the_field_the_value_and_the_range() {
    for r in RANGES {
        let step = (r.hi - r.lo) * 1e-6;
        for v in [r.lo - step, r.hi + step] {
            let (field, value, range) = refusal(&with(r.field, v))
                .unwrap_or_else(|| panic!("{} = {v} was accepted", r.field));
            assert_eq!(field, r.field);
            assert_eq!(value, v.to_string());
            assert_eq!(range, r.describe());
        }
    }
}

#[test]
fn every_range_refuses_non_finite_and_absurd_values() {
    for r in RANGES {
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300] {
            let (field, value, _) = refusal(&with(r.field, v))
                .unwrap_or_else(|| panic!("{} = {v} was accepted", r.field));
            assert_eq!(field, r.field, "{v}");
            assert_eq!(value, v.to_string());
        }
    }
}

#[test]
fn the_message_reads_field_equals_value_is_outside_range() {
    let e = with("scenario.fan_speed", 41.0).validate().unwrap_err();
    assert_eq!(
        e.to_string(),
        "scenario.fan_speed = 41 is outside [0, 40] m/s"
    );
    let e = with("scenario.strip_asymmetry", -0.5)
        .validate()
        .unwrap_err();
    // A ratio has no unit.
    assert_eq!(
        e.to_string(),
        "scenario.strip_asymmetry = -0.5 is outside [0, 1]"
    );
}

#[test]
fn the_first_bad_field_in_validation_order_is_the_one_named() {
    let mut s = Scenario::nominal(1);
    s.turbulence = -1.0;
    s.fan_speed = 99.0;
    s.strip_asymmetry = 7.0;
    assert_eq!(refusal(&s).map(|r| r.0), Some("scenario.fan_speed"));
    s.fan_speed = 1.0;
    assert_eq!(refusal(&s).map(|r| r.0), Some("scenario.turbulence"));
    s.turbulence = 0.0;
    assert_eq!(refusal(&s).map(|r| r.0), Some("scenario.strip_asymmetry"));
}

#[test]
fn range_check_passes_the_value_through() {
    let r = Range {
        field: "scenario.x",
        lo: -1.0,
        hi: 2.0,
        unit: "m",
    };
    assert_eq!(r.check(1.5).unwrap(), 1.5);
    assert_eq!(r.check(-1.0).unwrap(), -1.0);
    assert!(r.check(2.0 + 1e-12).is_err());
    assert_eq!(r.describe(), "[-1, 2] m");
}

#[test]
fn the_contact_offset_is_bounded_by_the_reach_on_this_perch() {
    let capture = perch_model::MechanismParams::paper_mechanism().capture_reach;
    // A thin bar: half its diameter; a thick one: the strips' capture reach.
    let mut s = Scenario::nominal(1);
    s.perch_diameter = 0.030;
    assert!((s.max_contact_offset() - 0.015).abs() < 1e-15);
    s.perch_diameter = 0.2;
    assert!((s.max_contact_offset() - capture).abs() < 1e-15);
    for d in [0.03, 0.05, 0.08, 0.2] {
        let mut s = Scenario::nominal(1);
        s.perch_diameter = d;
        let reach = s.max_contact_offset();
        for offset in [-reach, 0.0, reach, 0.5 * reach] {
            s.contact_offset = offset;
            assert_eq!(refusal(&s), None, "d = {d}, offset {offset}");
        }
        for offset in [reach * 1.001, -reach * 1.001, f64::NAN] {
            s.contact_offset = offset;
            let (field, _, range) = refusal(&s).expect("refused");
            assert_eq!(field, "scenario.contact_offset");
            assert!(range.contains("reach"), "{range}");
        }
    }
    // The same offset is out of reach on a thin bar and within it on a thick one.
    let mut s = Scenario::nominal(1);
    s.contact_offset = 0.022;
    s.perch_diameter = 0.04;
    assert!(refusal(&s).is_some());
    s.perch_diameter = 0.06;
    assert_eq!(refusal(&s), None);
}

#[test]
fn the_frozen_position_window_is_checked_on_its_start_and_length() {
    let field = "scenario.faults.frozen_position";
    for (start, duration, ok) in [
        (0.0, 0.0, true),
        (1000.0, 60.0, true),
        (7.0, 1.0, true),
        (-0.1, 1.0, false),
        (1000.1, 1.0, false),
        (7.0, 60.1, false),
        (7.0, -1.0, false),
        (f64::NAN, 1.0, false),
        (7.0, f64::INFINITY, false),
    ] {
        let mut s = Scenario::nominal(1);
        s.faults.frozen_position = Some(Window { start, duration });
        match refusal(&s) {
            None => assert!(ok, "{start}:{duration} accepted"),
            Some((f, _, _)) => {
                assert!(!ok, "{start}:{duration} refused");
                assert_eq!(f, field);
            }
        }
    }
}

#[test]
fn the_position_dropout_is_at_most_ten_seconds() {
    let mut s = Scenario::nominal(1);
    s.position_dropout = Some(Window {
        start: 5.0,
        duration: 10.0,
    });
    assert_eq!(refusal(&s), None);
    s.position_dropout = Some(Window {
        start: 5.0,
        duration: 10.5,
    });
    let (field, value, range) = refusal(&s).expect("refused");
    assert_eq!(field, "scenario.position_dropout");
    assert_eq!(value, "10.5");
    assert_eq!(range, "[0, 10] s");
    s.position_dropout = Some(Window {
        start: -1.0,
        duration: 1.0,
    });
    assert_eq!(refusal(&s).map(|r| r.0), Some("scenario.position_dropout"));
}

#[test]
fn a_bias_jump_is_checked_on_its_start_and_every_component() {
    let mut s = Scenario::nominal(1);
    s.faults.position_bias = Some(BiasJump {
        start: 12.0,
        bias: [5.0, -5.0, 0.0],
    });
    assert_eq!(refusal(&s), None);
    for axis in 0..3 {
        let mut bias = [0.0; 3];
        bias[axis] = 5.01;
        s.faults.position_bias = Some(BiasJump { start: 12.0, bias });
        let (field, value, _) = refusal(&s).expect("refused");
        assert_eq!(field, "scenario.faults.position_bias.bias");
        assert_eq!(value, "5.01");
    }
    s.faults.position_bias = Some(BiasJump {
        start: f64::NAN,
        bias: [0.0; 3],
    });
    assert_eq!(
        refusal(&s).map(|r| r.0),
        Some("scenario.faults.position_bias.start")
    );
}

#[test]
fn a_rotor_loss_names_a_rotor_of_four_and_a_fraction_of_one() {
    let mut s = Scenario::nominal(1);
    for rotor in 0..4 {
        s.faults.rotor_loss = Some(RotorLoss {
            start: 8.0,
            rotor,
            fraction: 0.0,
        });
        assert_eq!(refusal(&s), None, "rotor {rotor}");
    }
    s.faults.rotor_loss = Some(RotorLoss {
        start: 8.0,
        rotor: 4,
        fraction: 0.5,
    });
    assert_eq!(
        refusal(&s),
        Some((
            "scenario.faults.rotor_loss.rotor",
            "4".to_string(),
            "0–3".to_string()
        ))
    );
    for fraction in [-0.01, 1.01, f64::NAN] {
        s.faults.rotor_loss = Some(RotorLoss {
            start: 8.0,
            rotor: 1,
            fraction,
        });
        assert_eq!(
            refusal(&s).map(|r| r.0),
            Some("scenario.faults.rotor_loss.fraction")
        );
    }
    s.faults.rotor_loss = Some(RotorLoss {
        start: -3.0,
        rotor: 1,
        fraction: 0.5,
    });
    assert_eq!(
        refusal(&s).map(|r| r.0),
        Some("scenario.faults.rotor_loss.start")
    );
}

#[test]
fn the_physics_rate_is_one_to_two_kilohertz_and_the_loops_divide_it() {
    let rates = |physics, attitude, position| {
        let mut s = Scenario::nominal(1);
        s.rates = Rates {
            physics,
            attitude,
            position,
        };
        refusal(&s)
    };
    assert_eq!(rates(1000, 500, 100), None);
    assert_eq!(rates(2000, 500, 100), None);
    assert_eq!(rates(1500, 500, 100), None);
    assert_eq!(rates(1000, 1000, 1000), None);
    assert_eq!(
        rates(999, 333, 111).map(|r| r.0),
        Some("scenario.rates.physics")
    );
    let (field, value, range) = rates(2001, 500, 100).expect("refused");
    assert_eq!(field, "scenario.rates.physics");
    assert_eq!(value, "2001");
    assert_eq!(range, "1000–2000 Hz");
    let (field, value, range) = rates(1000, 300, 100).expect("refused");
    assert_eq!(field, "scenario.rates.attitude");
    assert_eq!(value, "300");
    assert!(range.contains("1000 Hz"), "{range}");
    assert_eq!(
        rates(1000, 0, 100).map(|r| r.0),
        Some("scenario.rates.attitude")
    );
    assert_eq!(
        rates(1000, 500, 0).map(|r| r.0),
        Some("scenario.rates.position")
    );
    assert_eq!(
        rates(1200, 500, 100).map(|r| r.0),
        Some("scenario.rates.attitude")
    );
    assert_eq!(
        rates(1200, 400, 70).map(|r| r.0),
        Some("scenario.rates.position")
    );
}

#[test]
fn a_window_is_closed_at_its_start_and_open_at_its_end() {
    let w = Window {
        start: 2.0,
        duration: 0.5,
    };
    assert!(!w.contains(1.999_999));
    assert!(w.contains(2.0));
    assert!(w.contains(2.499_999));
    assert!(!w.contains(2.5));
    let empty = Window {
        start: 2.0,
        duration: 0.0,
    };
    assert!(!empty.contains(2.0));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn a_value_inside_a_range_is_accepted_and_one_outside_refused(
        which in 0..RANGES.len(),
        s in 0.0f64..=1.0,
        beyond in 1e-6f64..1e6,
        below in any::<bool>(),
    ) {
        let r = RANGES[which];
        let inside = r.lo + s * (r.hi - r.lo);
        prop_assert_eq!(r.check(inside).ok(), Some(inside));
        prop_assert!(refusal(&with(r.field, inside)).is_none());
        let outside = if below { r.lo - beyond } else { r.hi + beyond };
        prop_assert!(r.check(outside).is_err());
        let refused = refusal(&with(r.field, outside));
        prop_assert_eq!(refused.map(|x| x.0), Some(r.field));
    }

    #[test]
    fn a_window_contains_exactly_the_times_of_its_interval(
        start in 0.0f64..100.0,
        duration in 0.0f64..10.0,
        t in -10.0f64..120.0,
    ) {
        let w = Window { start, duration };
        prop_assert_eq!(w.contains(t), t >= start && t < start + duration);
    }
}
