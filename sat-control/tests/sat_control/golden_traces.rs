//! Golden trace: the commands of the three controller shapes on a fixed disturbed double
//! integrator every 10 samples over 3 s, recorded from this implementation in f64 into
//! `tests/data/golden.csv` (tolerance in its header) and checked on every change. After a
//! deliberate change of behaviour, re-record it with
//!
//! ```text
//! cargo test --profile ci-test -p sat-control --test sat_control -- --ignored golden_traces::bless
//! ```
//!
//! and review the diff of the CSV.

use ehgo::{CascadedEhgo, CascadedEhgoParams, InputGain, StandardEhgo, StandardEhgoParams};
use nalgebra::Vector1;
use sat_control::{
    AntiWindup, Controller, LawParams, OutputFeedbackLoop, Pid, PidParams, Reference, SaturatedLaw,
    SmoothSat,
};

/// `m ẍ = u + m·d(t)`, `d = 1 + 0.8 sin 1.5t`, m = m0 = 1, x(0) = (0.5, 1), 1 kHz, reference 0.
fn commands(mut controller: Box<dyn Controller<f64, 1>>) -> Vec<(usize, f64)> {
    let h = 1e-3;
    let (mut x, mut v) = (0.5f64, 1.0f64);
    let mut out = Vec::new();
    for k in 0..=3000 {
        let t = k as f64 * h;
        let u = controller
            .tick(&Vector1::new(x), &Reference::hold(Vector1::new(0.0)))
            .u[0];
        if k % 10 == 0 || k == 1 {
            out.push((k, u));
        }
        let a = u + 1.0 + 0.8 * (1.5 * t).sin();
        x += h * v + 0.5 * h * h * a;
        v += h * a;
    }
    out
}

fn law() -> SaturatedLaw<f64, 1> {
    SaturatedLaw::new(
        &LawParams::closed_loop_test(),
        SmoothSat::closed_loop_test(),
    )
    .unwrap()
}

fn controllers() -> [(&'static str, Box<dyn Controller<f64, 1>>); 3] {
    let c = CascadedEhgo::<f64, 1>::new(
        &CascadedEhgoParams::uniform(1.0, 1.0, 0.02, 1e-3)
            .with_input_gain(InputGain::NominalMass([1.0])),
    )
    .unwrap();
    let s = StandardEhgo::<f64, 1>::new(
        &StandardEhgoParams::binomial(0.02, 1e-3).with_input_gain(InputGain::NominalMass([1.0])),
    )
    .unwrap();
    let pid = Pid::<f64, 1>::new(
        &PidParams::uniform(6.0, 2.0, 5.0, 9.0, 1e-3)
            .with_derivative_filter(0.01)
            .with_anti_windup(AntiWindup::BackCalculation { tracking_time: 0.5 }),
    )
    .unwrap();
    [
        ("cascaded", Box::new(OutputFeedbackLoop::new(c, law()))),
        ("standard", Box::new(OutputFeedbackLoop::new(s, law()))),
        ("pid", Box::new(pid)),
    ]
}

/// The recorded traces, read at compile time.
const GOLDEN: &str = include_str!("../data/golden.csv");

/// `rel` of the header line `# tolerance f64 <rel>`: `|u − golden| ≤ rel·(1 + |golden|)`.
fn tolerance() -> f64 {
    GOLDEN
        .lines()
        .find_map(|l| l.strip_prefix("# tolerance f64 "))
        .expect("a tolerance line")
        .trim()
        .parse()
        .unwrap()
}

fn recorded(controller: &str) -> Vec<(usize, f64)> {
    GOLDEN
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("controller"))
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0] == controller).then(|| (f[1].parse().unwrap(), f[2].parse().unwrap()))
        })
        .collect()
}

#[test]
fn commands_match_the_recorded_trace() {
    let rel = tolerance();
    for (name, controller) in controllers() {
        let got = commands(controller);
        let golden = recorded(name);
        assert!(golden.len() > 300, "{name}: {} rows recorded", golden.len());
        assert_eq!(got.len(), golden.len(), "{name}: rows");
        for (g, w) in got.iter().zip(&golden) {
            assert_eq!(g.0, w.0);
            assert!(
                (g.1 - w.1).abs() <= rel * (1.0 + w.1.abs()),
                "{name} k {}: u = {:e}, golden {:e}",
                g.0,
                g.1,
                w.1
            );
        }
    }
}

/// Re-records `tests/data/golden.csv` (run on purpose only, see the module docs).
#[test]
#[ignore = "re-records the golden trace: cargo test --profile ci-test -p sat-control --test sat_control -- --ignored golden_traces::bless"]
fn bless() {
    let mut out = String::from(
        "# Golden trace of tests/sat_control/golden_traces.rs: m x'' = u + m d(t), d = 1 + 0.8 sin 1.5t, m = m0 = 1,\n\
         # x(0) = (0.5, 1), 1 kHz, reference 0; the command u at sample k.\n\
         # Written by `cargo test --profile ci-test -p sat-control --test sat_control -- --ignored golden_traces::bless`.\n\
         # tolerance f64 1e-12\n\
         controller,k,u\n",
    );
    for (name, controller) in controllers() {
        for (k, u) in commands(controller) {
            out.push_str(&format!("{name},{k},{u:e}\n"));
        }
    }
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/golden.csv");
    std::fs::write(path, out).unwrap();
}
