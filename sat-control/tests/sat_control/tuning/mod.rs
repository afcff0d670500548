//! Tuning helpers against closed forms, and the attitude loop with a full inertia matrix.
//!
//! The helpers' refusals at their boundaries are in `boundaries`.

mod boundaries;

use crate::common;

use common::step;
use ehgo::{CascadedEhgo, CascadedEhgoParams, InputGain};
use nalgebra::{Matrix3, Vector3};
use sat_control::{
    LawParams, NominalGain, OutputFeedbackLoop, Reference, SaturatedLaw, SmoothSat, Status, tuning,
};

#[test]
fn pd_gains_from_bandwidth_and_poles() {
    let g = tuning::pd_from_bandwidth(3.0, 0.7).unwrap();
    assert!((g.kp - 9.0).abs() < 1e-15 && (g.kd - 4.2).abs() < 1e-15);
    // The reference test's K = (−6, −5) is the pole pair −2, −3.
    let g = tuning::pd_from_poles(-2.0, -3.0).unwrap();
    assert_eq!((g.kp, g.kd), (6.0, 5.0));
    assert!(tuning::is_hurwitz_pd(g.kp, g.kd));
    assert!(!tuning::is_hurwitz_pd(-6.0, 5.0) && !tuning::is_hurwitz_pd(6.0, 0.0));
}

#[test]
fn routh_hurwitz_matches_known_polynomials() {
    assert!(tuning::is_hurwitz(&[1.0, 5.0, 6.0]));
    assert!(!tuning::is_hurwitz(&[1.0, -5.0, 6.0]));
    // Standard EHGO's fast polynomial p³ + 3p² + 3p + (1 + (r − 1)): Hurwitz iff r < 9.
    for (r, expected) in [(1.0, true), (8.9, true), (9.1, false), (12.0, false)] {
        assert_eq!(tuning::is_hurwitz(&[1.0, 3.0, 3.0, r]), expected, "r = {r}");
    }
    // (s + 1)⁴ and (s + 1)⁸ are Hurwitz; s⁴ + s³ + s² + s + 1 is not (two of its roots,
    // e^(±2πi/5), lie in the right half plane).
    assert!(tuning::is_hurwitz(&[1.0, 4.0, 6.0, 4.0, 1.0]));
    assert!(tuning::is_hurwitz(&[
        1.0, 8.0, 28.0, 56.0, 70.0, 56.0, 28.0, 8.0, 1.0
    ]));
    assert!(!tuning::is_hurwitz(&[1.0, 1.0, 1.0, 1.0, 1.0]));
    // A negative leading coefficient is fine (sign-normalised); garbage is not Hurwitz.
    assert!(tuning::is_hurwitz(&[-1.0, -5.0, -6.0]));
    assert!(!tuning::is_hurwitz(&[]));
    assert!(!tuning::is_hurwitz(&[1.0, f64::NAN, 1.0]));
    assert!(!tuning::is_hurwitz(&[0.0, 1.0, 1.0]));
    assert!(!tuning::is_hurwitz(&[1.0; 10]));
    // The cascaded closed-loop 4th-order polynomial of observer-math §3.4 at r = 1, ε = 0.02.
    let (e, l1, l2, k1, k2) = (0.02_f64, 4.0, 1.0, -6.0, -5.0);
    let r = 1.0;
    let poly = [
        e * e,
        e * l1,
        r * (l1 * l2 - e * k2 * l1 - e * e * k1),
        -r * (e * k1 * (l1 + l2) + k2 * l1 * l2),
        -r * k1 * l1 * l2,
    ];
    assert!(tuning::is_hurwitz(&poly));
}

#[test]
fn observer_epsilon_and_noise_trade_off() {
    let eps = tuning::epsilon_from_bandwidth(1.0, 10.0, 5.0).unwrap();
    assert!((eps - 0.02).abs() < 1e-15);
    // c3 closed forms (observer-math §5.1): c3(1,1) = 2 + 2e⁻², c3(4,1)·4 = 8.7937, c3(2,1)·2 = 4.5.
    assert!((tuning::noise_constant_c3(1.0, 1.0).unwrap() - 2.270_670_566).abs() < 1e-8);
    assert!((tuning::noise_constant_c3(4.0, 1.0).unwrap() * 4.0 - 8.7937).abs() < 1e-3);
    assert!((tuning::noise_constant_c3(2.0, 1.0).unwrap() * 2.0 - 4.5).abs() < 1e-9);
    assert!((tuning::noise_constant_c3(1.0, 4.0).unwrap() * 4.0 - 8.7937).abs() < 1e-3);
    // ε* minimises the bounds: a small step either way increases them.
    let (l1, l2, n, a, d) = (4.0, 1.0, 1e-4, 5.0, 3.0);
    let e2 = |e: f64| e / l1 * a + 2.0 * l1 * n / e;
    let star = tuning::epsilon_star_velocity(l1, n, a).unwrap();
    assert!(e2(star) < e2(star * 1.01) && e2(star) < e2(star * 0.99));
    let c3 = tuning::noise_constant_c3(l1, l2).unwrap();
    let e3 = |e: f64| e * (1.0 / l1 + 1.0 / l2) * d + c3 * l1 * l2 * n / (e * e);
    let star = tuning::epsilon_star_disturbance(l1, l2, n, d).unwrap();
    assert!(e3(star) < e3(star * 1.01) && e3(star) < e3(star * 0.99));
}

#[test]
fn bound_for_an_axis_includes_hover_thrust() {
    let g = tuning::pd_from_bandwidth(2.0, 1.0).unwrap();
    let xy = tuning::min_bound(1.5, g, 0.5, 1.0, 0.0, 2.0).unwrap();
    let z = tuning::min_bound(1.5, g, 0.5, 1.0, 0.0, 2.0 + 9.81).unwrap();
    assert!((xy - 1.5 * (4.0 * 0.5 + 4.0 + 2.0)).abs() < 1e-12);
    assert!((z - xy - 1.5 * 9.81).abs() < 1e-12);
}

/// The attitude loop: three channels coupled through a full inertia matrix, `ν = M0⁻¹u`.
/// The plant's inertia is 30 % off the nominal one; the loop converges, the command stays
/// within `B(1 + h_s)` per channel.
#[test]
fn attitude_loop_with_full_inertia_converges() {
    let rows = [
        [0.020, 0.001, 0.002],
        [0.001, 0.025, 0.0],
        [0.002, 0.0, 0.040],
    ];
    let m0 = Matrix3::from_fn(|i, j| rows[i][j]);
    let plant_inverse = (m0 * 1.3).try_inverse().unwrap();
    let h = 1e-3;
    let eps = tuning::epsilon_from_bandwidth(1.0, 10.0, 6.0).unwrap();
    let observer = CascadedEhgo::<f64, 3>::new(
        &CascadedEhgoParams::uniform(4.0, 1.0, eps, h).with_input_gain(InputGain::InverseOf(rows)),
    )
    .unwrap();
    let pd = tuning::pd_from_bandwidth(6.0, 1.0).unwrap();
    let law = SaturatedLaw::new(
        &LawParams::<3>::uniform(pd.kp, pd.kd, 0.3, 1.0)
            .with_nominal_gain(NominalGain::Inertia(rows)),
        SmoothSat::new(0.2).unwrap(),
    )
    .unwrap();
    let mut attitude = OutputFeedbackLoop::new(observer, law);
    let mut x = [[0.3, 0.0], [-0.2, 0.5], [0.1, 0.0]];
    let disturbance = Vector3::new(0.01, -0.005, 0.02); // a torque [N·m]
    let target = Vector3::new(0.05, 0.0, -0.1);
    let mut saturated = false;
    for _ in 0..5000 {
        let y = Vector3::new(x[0][0], x[1][0], x[2][0]);
        let cmd = attitude.tick(&y, &Reference::hold(target));
        saturated |= cmd.status == Status::Saturated;
        assert!(cmd.u.iter().all(|u| u.abs() <= 0.3 * 1.2 + 1e-12));
        let a = plant_inverse * (cmd.u + disturbance);
        for (i, s) in x.iter_mut().enumerate() {
            step(s, a[i], h);
        }
    }
    assert!(saturated, "the initial error should saturate the torque");
    for (i, s) in x.iter().enumerate() {
        assert!(
            (s[0] - target[i]).abs() < 2e-3 && s[1].abs() < 1e-2,
            "axis {i}: {s:?}"
        );
    }
}
