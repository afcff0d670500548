//! Golden traces: the estimates of a fixed scenario at fixed samples, recorded from this
//! implementation in f64 and checked on every change (behaviour regressions), and the f32
//! build checked against the same values.

#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

mod common;

use common::*;
use ehgo::{
    CascadedEhgo, CascadedEhgoParams, InputGain, Observer, StandardEhgo, StandardEhgoParams,
};
use nalgebra::Vector1;

/// The scenario: a 2.7 kg mass at 1 kHz, pushed by `d(t) = 1 + 0.8 sin 1.5t` N/kg, with the
/// known input `u = 2 sin 3t` N; observers at rest on y(0) = 0.2 m.
fn trace<T: Scalar, O>(mut observer: O) -> Vec<(usize, f64, f64)>
where
    O: Observer<
            Measurement = Vector1<T>,
            Input = Vector1<T>,
            Estimate = ehgo::Estimate<T, 1>,
            Error = ehgo::Error,
        >,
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
        if [1, 10, 100, 500, 1000, 2000].contains(&k) {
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

fn check(
    name: &str,
    got: &[(usize, f64, f64)],
    golden: &[(usize, f64, f64)],
    rel: f64,
    abs: (f64, f64),
) {
    assert_eq!(got.len(), golden.len(), "{name}");
    for (g, w) in got.iter().zip(golden) {
        assert_eq!(g.0, w.0);
        for (a, b, abs, what) in [(g.1, w.1, abs.0, "rate"), (g.2, w.2, abs.1, "disturbance")] {
            assert!(
                (a - b).abs() <= rel * b.abs() + abs,
                "{name} k {}: {what} {a:e}, golden {b:e}",
                g.0
            );
        }
    }
}

const CASCADED: [(usize, f64, f64); 6] = [
    (1, 9.06346234585841e-5, 0.004420302746236233),
    (10, 0.005726484503140859, 0.23429108694654302),
    (100, 0.11022487122540464, 1.0696339511487594),
    (500, 0.8604752928817285, 1.5206319172911156),
    (1000, 1.9769087950908244, 1.8057296118335309),
    (2000, 3.0666919032372975, 1.1326339401538796),
];
const STANDARD: [(usize, f64, f64); 6] = [
    (1, 0.0, 0.0),
    (10, 0.0008901200074682614, 0.012526853267851988),
    (100, 0.11134875246411789, 0.9241660388877623),
    (500, 0.8707475488358373, 1.4888899960401147),
    (1000, 1.986288253663144, 1.7884235207410495),
    (2000, 3.072649261792986, 1.1845345246442256),
];
const STANDARD_FILTERED: [(usize, f64, f64); 6] = [
    (1, 3.4808504161950367e-6, 5.8002090337890615e-5),
    (10, 0.0011180895132757926, 0.016325553668366934),
    (100, 0.11166424638759809, 0.9294231757545505),
    (500, 0.8708043961080699, 1.489837253240297),
    (1000, 1.9862998206808202, 1.788616264215769),
    (2000, 3.072579276233516, 1.1833683415977287),
];

#[test]
fn f64_traces_match_the_recorded_ones() {
    check(
        "cascaded",
        &cascaded::<f64>(),
        &CASCADED,
        1e-12,
        (1e-15, 1e-15),
    );
    check(
        "standard",
        &standard::<f64>(false),
        &STANDARD,
        1e-12,
        (1e-15, 1e-15),
    );
    check(
        "standard filtered",
        &standard::<f64>(true),
        &STANDARD_FILTERED,
        1e-12,
        (1e-15, 1e-15),
    );
}

/// f32 follows the same trace within its rounding (|y| ≤ 4 m, §6.6 noise model with
/// κ = 8: 8·2⁻²⁴·4·(2β1/h) ≈ 1e-3 on x̂2 and 8·2⁻²⁴·4·(4β1β2/h²) ≈ 0.03 on x̂3 at ε = 0.02).
#[test]
fn f32_traces_follow_the_f64_ones() {
    check(
        "cascaded f32",
        &cascaded::<f32>(),
        &CASCADED,
        1e-4,
        (2e-3, 0.03),
    );
    check(
        "standard f32",
        &standard::<f32>(false),
        &STANDARD,
        1e-4,
        (2e-3, 0.03),
    );
    check(
        "standard filtered f32",
        &standard::<f32>(true),
        &STANDARD_FILTERED,
        1e-4,
        (2e-3, 0.03),
    );
}
