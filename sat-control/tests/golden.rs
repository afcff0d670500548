//! Golden trace: the commands of the three controller shapes on a fixed disturbed double
//! integrator, recorded from this implementation in f64 and checked on every change.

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
        if [0, 1, 10, 100, 1000, 3000].contains(&k) {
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

fn check(name: &str, got: &[(usize, f64)], golden: &[(usize, f64)]) {
    assert_eq!(got.len(), golden.len());
    for (g, w) in got.iter().zip(golden) {
        assert_eq!(g.0, w.0);
        assert!(
            (g.1 - w.1).abs() <= 1e-12 * (1.0 + w.1.abs()),
            "{name} k {}: u = {:e}, golden {:e}",
            g.0,
            g.1,
            w.1
        );
    }
}

#[test]
fn commands_match_the_recorded_trace() {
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
    check(
        "cascaded",
        &commands(Box::new(OutputFeedbackLoop::new(c, law()))),
        &[
            (0, -3.0),
            (1, -5.772105216613742),
            (10, -9.0),
            (100, -7.620744106590269),
            (1000, -1.3753167340692103),
            (3000, -0.18849259253851086),
        ],
    );
    check(
        "standard",
        &commands(Box::new(OutputFeedbackLoop::new(s, law()))),
        &[
            (0, -3.0),
            (1, -2.9909939999999997),
            (10, -7.296111164617171),
            (100, -8.814531607245534),
            (1000, -1.3757869076506473),
            (3000, -0.17699228527216004),
        ],
    );
    check(
        "pid",
        &commands(Box::new(pid)),
        &[
            (0, -3.0),
            (1, -3.4610869070908956),
            (10, -6.08487152383808),
            (100, -6.022636226857745),
            (1000, -1.521383320844043),
            (3000, -0.07462690810100236),
        ],
    );
}
