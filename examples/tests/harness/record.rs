//! What the recorder computes: the statistics of an error window, the noise of a signal from
//! its differences, the trace's CSV form and the one-word outcome of a mission.

use perching_mission::Family;
use perching_mission::flight::{AbortReason, Phase};
use perching_mission::mission::Outcome;
use perching_mission::record::{Stat, difference_noise, trace_csv};
use proptest::prelude::*;

#[test]
fn the_statistics_of_a_square_wave() {
    let s = Stat::of([1.0, -1.0, 1.0, -1.0].into_iter(), 0.01);
    assert_eq!(s.mean, 0.0);
    assert_eq!(s.mean_abs, 1.0);
    assert_eq!(s.std, 1.0);
    assert_eq!(s.std_abs, 0.0);
    assert_eq!(s.rms, 1.0);
    assert_eq!(s.max_abs, 1.0);
    assert_eq!(s.count, 4);
    crate::close(s.window_s, 0.04, 1e-15, "window");
}

#[test]
fn the_statistics_of_an_offset_signal() {
    let s = Stat::of([3.0, 4.0, -5.0].into_iter(), 0.002);
    crate::close(s.mean, 2.0 / 3.0, 1e-12, "mean");
    crate::close(s.mean_abs, 4.0, 1e-12, "mean |e|");
    crate::close(s.rms, (50.0_f64 / 3.0).sqrt(), 1e-12, "rms");
    crate::close(s.max_abs, 5.0, 0.0, "max");
    let var = ((3.0 - 2.0 / 3.0_f64).powi(2)
        + (4.0 - 2.0 / 3.0_f64).powi(2)
        + (-5.0 - 2.0 / 3.0_f64).powi(2))
        / 3.0;
    crate::close(s.std, var.sqrt(), 1e-12, "std");
    crate::close(s.std_abs, (2.0_f64 / 3.0).sqrt(), 1e-12, "std |e|");
}

#[test]
fn an_empty_window_has_nan_statistics_and_no_length() {
    let s = Stat::of(std::iter::empty(), 0.01);
    assert_eq!(s.count, 0);
    assert_eq!(s.window_s, 0.0);
    for v in [s.mean, s.mean_abs, s.std, s.std_abs, s.rms, s.max_abs] {
        assert!(v.is_nan());
    }
}

#[test]
fn difference_noise_ignores_slow_content_and_sees_alternation() {
    let ramp: Vec<f64> = (0..1000).map(|i| f64::from(i) * 1e-6).collect();
    assert!(difference_noise(&ramp) < 1e-6);
    let alternating: Vec<f64> = (0..1000)
        .map(|i| if i % 2 == 0 { 0.5 } else { -0.5 })
        .collect();
    crate::close(
        difference_noise(&alternating),
        2.0_f64.sqrt() / 2.0,
        1e-12,
        "alternating",
    );
    assert!(difference_noise(&[1.0]).is_nan());
    assert!(difference_noise(&[]).is_nan());
}

#[test]
fn difference_noise_measures_white_noise_on_a_slow_signal() {
    let mut rng = quad_dynamics::SplitMix64::new(5);
    let signal: Vec<f64> = (0..40_000)
        .map(|i| (f64::from(i) * 1e-3).sin() + 0.01 * rng.normal::<f64>())
        .collect();
    let n = difference_noise(&signal);
    assert!((n / 0.01 - 1.0).abs() < 0.03, "{n}");
}

#[test]
fn the_trace_csv_has_one_header_and_one_row_of_twenty_three_fields_per_sample() {
    let r = crate::synthetic_result(Family::Pid, 1.0, crate::success());
    let csv = trace_csv(&r.trace[..3]);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 4);
    assert!(lines[0].starts_with("t,phase,x,y,z,"));
    assert!(lines[0].ends_with(",grip,closure"));
    for line in &lines {
        assert_eq!(line.split(',').count(), 23, "{line}");
    }
    assert!(
        lines[1].starts_with("0.000,WindHold,0.000000,"),
        "{}",
        lines[1]
    );
    assert!(lines[2].starts_with("0.010,WindHold,"), "{}", lines[2]);
    assert!(lines[1].ends_with(",Armed,0.0000"), "{}", lines[1]);
    assert!(lines[1].contains(",500.000,500.000,500.000,500.000,0.0000,3.0000,0.0000,"));
    assert_eq!(trace_csv(&[]).lines().count(), 1);
}

#[test]
fn equal_traces_give_equal_bytes() {
    let a = crate::synthetic_result(Family::Pid, 1.0, crate::success());
    let b = crate::synthetic_result(Family::Pid, 1.0, crate::success());
    assert_eq!(trace_csv(&a.trace), trace_csv(&b.trace));
    let mut c = b.trace.clone();
    c[7].phase = Phase::Abort;
    assert_ne!(trace_csv(&a.trace), trace_csv(&c));
}

fn outcome(success: bool, crashed: bool, abort: Option<AbortReason>) -> Outcome {
    Outcome {
        success,
        landed: !crashed,
        crashed,
        abort,
        attempts: 1,
        refusals: 0,
    }
}

#[test]
fn the_cause_of_a_mission_is_one_word_and_a_crash_overrides_the_rest() {
    assert_eq!(outcome(true, false, None).cause(), "perched");
    assert_eq!(outcome(false, false, None).cause(), "incomplete");
    for (reason, word) in [
        (AbortReason::PerchMissed, "missed"),
        (AbortReason::Slipped, "slipped"),
        (AbortReason::LostTracking, "lost-tracking"),
        (AbortReason::ExcessiveTilt, "tilt"),
    ] {
        assert_eq!(outcome(false, false, Some(reason)).cause(), word);
        assert_eq!(outcome(false, true, Some(reason)).cause(), "crashed");
    }
    assert_eq!(outcome(false, true, None).cause(), "crashed");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn the_statistics_obey_their_identities(values in prop::collection::vec(-100.0f64..100.0, 1..200)) {
        let s = Stat::of(values.iter().copied(), 0.01);
        let tol = 1e-9 * (1.0 + s.rms * s.rms);
        // rms² = mean² + std² and rms² = mean|e|² + std|e|².
        prop_assert!((s.rms * s.rms - (s.mean * s.mean + s.std * s.std)).abs() < tol);
        prop_assert!((s.rms * s.rms - (s.mean_abs * s.mean_abs + s.std_abs * s.std_abs)).abs() < tol);
        prop_assert!(s.max_abs + 1e-12 >= s.mean_abs && s.mean_abs + 1e-12 >= s.mean.abs());
        prop_assert_eq!(s.count, values.len());
    }

    #[test]
    fn difference_noise_is_blind_to_an_added_constant(
        values in prop::collection::vec(-1.0f64..1.0, 2..100),
        offset in -1e3f64..1e3,
    ) {
        let shifted: Vec<f64> = values.iter().map(|v| v + offset).collect();
        let a = difference_noise(&values);
        let b = difference_noise(&shifted);
        prop_assert!((a - b).abs() < 1e-9);
    }
}
