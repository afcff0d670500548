//! Shared test machinery: the reference disturbance, the exact sampled double integrator
//! (`observer-math` §6.1), a log-log slope and a proptest runner.
#![allow(dead_code, unreachable_pub)]

/// The scalars under test and an `f64` in one of them.
pub use test_support::{Scalar, to};

/// The reference disturbance of `observer-math` §3.3/§6.5 \[m/s²\].
pub fn reference_disturbance(t: f64) -> f64 {
    1.0 + 0.8 * (1.5 * t).sin() + 0.5 * (4.0 * (t - 3.0)).tanh()
}

/// One exact ZOH step of `x1' = x2`, `x2' = a` over `h`.
pub fn step(x: &mut [f64; 2], a: f64, h: f64) {
    x[0] += h * x[1] + 0.5 * h * h * a;
    x[1] += h * a;
}

/// Least-squares slope of log(y) against log(x).
pub fn log_slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// A proptest runner with `cases` cases and no failure files.
pub fn runner(cases: u32) -> proptest::test_runner::TestRunner {
    proptest::test_runner::TestRunner::new(proptest::test_runner::Config {
        cases,
        failure_persistence: None,
        ..proptest::test_runner::Config::default()
    })
}
