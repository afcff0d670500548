//! Golden traces: the estimates of a fixed scenario every 10 samples over 2 s, recorded from
//! this implementation in f64 into `tests/data/golden.csv` and checked on every change
//! (behaviour regressions); the f32 build is checked against the same values. The file states
//! its tolerances in its header. After a deliberate change of behaviour, re-record it with
//!
//! ```text
//! cargo test --profile ci-test -p ehgo --test ehgo -- --ignored golden_traces::bless
//! ```
//!
//! and review the diff of the CSV.

#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

use crate::common;

use common::*;
use ehgo::{
    CascadedEhgo, CascadedEhgoParams, ChannelObserver, InputGain, StandardEhgo, StandardEhgoParams,
};
use nalgebra::Vector1;

/// The scenario: a 2.7 kg mass at 1 kHz, pushed by `d(t) = 1 + 0.8 sin 1.5t` N/kg, with the
/// known input `u = 2 sin 3t` N; observers at rest on y(0) = 0.2 m.
fn trace<T: Scalar, O>(mut observer: O) -> Vec<(usize, f64, f64)>
where
    O: ChannelObserver<T, 1>,
{
    let (h, mass) = (1e-3, 2.7);
    let mut plant = ExactPlant { x1: 0.2, x2: 0.0 };
    observer
        .reset_at_rest(&Vector1::new(to::<T>(plant.x1)))
        .unwrap();
    let mut out = Vec::new();
    for k in 0..=2000 {
        let t = k as f64 * h;
        let est = observer.observe(&Vector1::new(to::<T>(plant.x1))).unwrap();
        if k % 10 == 0 || k == 1 {
            out.push((
                k,
                Into::<f64>::into(est.rate[0]),
                Into::<f64>::into(est.disturbance[0]),
            ));
        }
        let u = 2.0 * (3.0 * t).sin();
        observer.propagate(&Vector1::new(to::<T>(u))).unwrap();
        plant.step(1.0 + 0.8 * (1.5 * t).sin() + u / mass, h);
    }
    out
}

fn cascaded<T: Scalar>() -> Vec<(usize, f64, f64)> {
    let p = CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-3)
        .with_input_gain(InputGain::NominalMass([2.7]));
    trace::<T, _>(CascadedEhgo::<T, 1>::new(&p).unwrap())
}

fn standard<T: Scalar>(filtered: bool) -> Vec<(usize, f64, f64)> {
    let mut p = StandardEhgoParams::<1>::binomial(0.02, 1e-3)
        .with_input_gain(InputGain::NominalMass([2.7]));
    p.filtered = filtered;
    trace::<T, _>(StandardEhgo::<T, 1>::new(&p).unwrap())
}

/// The recorded traces, read at compile time.
const GOLDEN: &str = include_str!("../data/golden.csv");

/// Tolerances `(rel, abs_rate, abs_disturbance)` for the scalar `T`, from the file's header
/// (`# tolerance <scalar> <rel> <abs rate> <abs disturbance>`).
fn tolerance(scalar: &str) -> (f64, f64, f64) {
    GOLDEN
        .lines()
        .filter_map(|l| l.strip_prefix("# tolerance "))
        .find_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (f[0] == scalar).then(|| {
                (
                    f[1].parse().unwrap(),
                    f[2].parse().unwrap(),
                    f[3].parse().unwrap(),
                )
            })
        })
        .expect("a tolerance line for the scalar")
}

/// The rows `(k, rate, disturbance)` recorded for `observer`.
fn recorded(observer: &str) -> Vec<(usize, f64, f64)> {
    GOLDEN
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("observer"))
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0] == observer).then(|| {
                (
                    f[1].parse().unwrap(),
                    f[2].parse().unwrap(),
                    f[3].parse().unwrap(),
                )
            })
        })
        .collect()
}

/// `(k, x̂2, x̂3)` at the recorded samples.
type Trace = Vec<(usize, f64, f64)>;

fn traces<T: Scalar>() -> [(&'static str, Trace); 3] {
    [
        ("cascaded", cascaded::<T>()),
        ("standard", standard::<T>(false)),
        ("standard_filtered", standard::<T>(true)),
    ]
}

fn check<T: Scalar>(scalar: &str) {
    let (rel, abs_rate, abs_disturbance) = tolerance(scalar);
    for (name, got) in traces::<T>() {
        let golden = recorded(name);
        assert_eq!(got.len(), golden.len(), "{name}: rows");
        assert!(golden.len() > 200, "{name}: {} rows recorded", golden.len());
        for (g, w) in got.iter().zip(&golden) {
            assert_eq!(g.0, w.0);
            for (a, b, abs, what) in [
                (g.1, w.1, abs_rate, "rate"),
                (g.2, w.2, abs_disturbance, "disturbance"),
            ] {
                assert!(
                    (a - b).abs() <= rel * b.abs() + abs,
                    "{name} ({scalar}) k {}: {what} {a:e}, golden {b:e}",
                    g.0
                );
            }
        }
    }
}

#[test]
fn f64_traces_match_the_recorded_ones() {
    check::<f64>("f64");
}

/// f32 follows the same trace within its rounding (|y| ≤ 4 m, §6.6 noise model with
/// κ = 8: 8·2⁻²⁴·4·(2β1/h) ≈ 1e-3 on x̂2 and 8·2⁻²⁴·4·(4β1β2/h²) ≈ 0.03 on x̂3 at ε = 0.02).
#[test]
fn f32_traces_follow_the_f64_ones() {
    check::<f32>("f32");
}

/// Re-records `tests/data/golden.csv` from the f64 build (run on purpose only, see the module
/// docs).
#[test]
#[ignore = "re-records the golden traces: cargo test --profile ci-test -p ehgo --test ehgo -- --ignored golden_traces::bless"]
fn bless() {
    let mut out = String::from(
        "# Golden traces of tests/ehgo/golden_traces.rs: a 2.7 kg mass at 1 kHz, d(t) = 1 + 0.8 sin 1.5t N/kg,\n\
         # u = 2 sin 3t N, observers at rest on y(0) = 0.2 m; the estimates (x̂2, x̂3) at sample k.\n\
         # Written by `cargo test --profile ci-test -p ehgo --test ehgo -- --ignored golden_traces::bless` (f64).\n\
         # tolerance f64 1e-12 1e-15 1e-15\n\
         # tolerance f32 1e-4 2e-3 0.03\n\
         observer,k,rate,disturbance\n",
    );
    for (name, rows) in traces::<f64>() {
        for (k, rate, disturbance) in rows {
            out.push_str(&format!("{name},{k},{rate:e},{disturbance:e}\n"));
        }
    }
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/golden.csv");
    std::fs::write(path, out).unwrap();
}
