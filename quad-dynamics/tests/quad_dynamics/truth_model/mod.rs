//! Truth-model tests: equilibria, closed forms, conservation, signs, wind coupling, bad input.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

use nalgebra::{Matrix3, SVector, UnitQuaternion, Vector3};
use proptest::prelude::*;
use quad_dynamics::{
    Calm, Error, EulerModel, EulerState, EulerTorque, Inputs, ParasiticDragLaw, QuadParams,
    Quadrotor, RigidBodyState, Wrench, quaternion_to_euler,
};
use test_support::edited;

mod per_scalar_laws;

fn no_drag() -> QuadParams {
    edited(QuadParams::paper_drone(), |p| {
        p.parasitic_drag = [0.0; 3];
        p.rotor_drag = 0.0;
    })
}

fn wrap(a: f64) -> f64 {
    let mut x = a % core::f64::consts::TAU;
    if x > core::f64::consts::PI {
        x -= core::f64::consts::TAU;
    }
    if x < -core::f64::consts::PI {
        x += core::f64::consts::TAU;
    }
    x
}

#[test]
fn paper_preset_numbers() {
    let p = QuadParams::paper_drone();
    p.validate().unwrap();
    let w = p.hover_rotor_speed();
    assert!((w - 1066.7).abs() < 0.5, "{w}");
    let per_motor = p.thrust_coefficient * w * w;
    assert!((per_motor - 6.62).abs() < 0.01);
    let max_thrust = p.thrust_coefficient * p.rotor_speed_max.powi(2);
    assert!((max_thrust - 10.45).abs() < 0.1, "{max_thrust}");
    assert!((4.0 * max_thrust / (p.mass * p.gravity) - 1.58).abs() < 0.02);
}

#[test]
fn parameter_validation_names_the_field() {
    let ok = QuadParams::paper_drone();
    let e = |p: QuadParams| Quadrotor::<f64>::new(p).err();
    assert_eq!(
        e(QuadParams { mass: 0.0, ..ok }),
        Some(Error::NonPositive("mass"))
    );
    assert_eq!(
        e(QuadParams { mass: -1.0, ..ok }),
        Some(Error::NonPositive("mass"))
    );
    assert_eq!(
        e(edited(ok, |p| p.inertia = [0.01, f64::NAN, 0.02])),
        Some(Error::NonFinite("inertia"))
    );
    assert_eq!(
        e(edited(ok, |p| p.inertia = [0.01, -0.01, 0.02])),
        Some(Error::NonPositive("inertia"))
    );
    assert_eq!(
        e(edited(ok, |p| p.inertia = [0.01, 0.01, 0.05])),
        Some(Error::OutOfRange("inertia"))
    );
    assert_eq!(
        e(edited(ok, |p| p.rotor_speed_min = 1400.0)),
        Some(Error::EmptyRange("rotor_speed_min"))
    );
    assert_eq!(
        e(edited(ok, |p| p.rotor_speed_min = -1.0)),
        Some(Error::Negative("rotor_speed_min"))
    );
    assert_eq!(
        e(edited(ok, |p| p.motor_efficiency = 1.2)),
        Some(Error::OutOfRange("motor_efficiency"))
    );
    assert_eq!(
        e(edited(ok, |p| p.max_step = 0.03)),
        Some(Error::OutOfRange("max_step"))
    );
    assert_eq!(
        e(edited(ok, |p| p.thrust_coefficient = f64::INFINITY)),
        Some(Error::NonFinite("thrust_coefficient"))
    );
    assert_eq!(
        e(edited(ok, |p| p.parasitic_drag = [0.1, -0.1, 0.1])),
        Some(Error::Negative("parasitic_drag"))
    );
    assert!(e(ok).is_none());
    // Display names the field.
    let msg = format!("{}", Error::NonPositive("mass"));
    assert!(msg.contains("mass"));
}

#[test]
fn substeps_cover_dt_exactly() {
    let q = Quadrotor::<f64>::new(QuadParams::paper_drone()).unwrap();
    let s = q.hover_state(Vector3::zeros(), 0.0);
    let u = q.hover_inputs();
    assert_eq!(q.step(&s, &u, &Calm, 0.0, 1e-3).1.substeps, 1);
    assert_eq!(q.step(&s, &u, &Calm, 0.0, 5e-4).1.substeps, 1);
    assert_eq!(q.step(&s, &u, &Calm, 0.0, 2.5e-3).1.substeps, 3);
    assert_eq!(q.step(&s, &u, &Calm, 0.0, 0.1).1.substeps, 100);
    let (same, r) = q.step(&s, &u, &Calm, 0.0, 1e9);
    assert!(r.dt_rejected && same == s);
}

#[test]
fn torque_free_error_has_fourth_order() {
    // Larger steps make the RK4 error visible: halving h divides the energy drift by ≈ 16.
    let p = edited(no_drag(), |p| {
        p.motor_time_constant_up = 1.0;
        p.motor_time_constant_down = 1.0;
        p.max_step = 0.04;
    });
    let q = Quadrotor::<f64>::new(p).unwrap();
    let j = Matrix3::from_diagonal(&Vector3::from(p.inertia));
    let drift = |h: f64| {
        let mut s = RigidBodyState::at_rest(Vector3::zeros());
        s.body_rate = Vector3::new(3.0, -2.0, 4.0);
        let e0 = 0.5 * s.body_rate.dot(&(j * s.body_rate));
        let n = (1.6 / h).round() as usize;
        for k in 0..n {
            s = q
                .step(
                    &s,
                    &Inputs::rotors(SVector::zeros()),
                    &Calm,
                    k as f64 * h,
                    h,
                )
                .0;
        }
        (0.5 * s.body_rate.dot(&(j * s.body_rate)) - e0).abs() / e0
    };
    let (d1, d2) = (drift(0.04), drift(0.02));
    assert!(d1 > 1e-9, "{d1}");
    let ratio = d1 / d2;
    assert!(ratio > 10.0 && ratio < 40.0, "{d1} {d2} {ratio}");
}

#[test]
fn euler_state_from_body_is_w_inverse() {
    let st = EulerState {
        angles: Vector3::new(0.2, 0.3, -0.1),
        rates: Vector3::new(0.4, -0.5, 0.6),
    };
    let q = quad_dynamics::euler_to_quaternion(&st.angles);
    let w = quad_dynamics::euler::euler_rate_matrix(&st.angles) * st.rates;
    let back = EulerModel::<f64>::state_from_body(&q, &w).unwrap();
    assert!((back.angles - st.angles).amax() < 1e-12);
    assert!((back.rates - st.rates).amax() < 1e-12);
}

#[test]
fn golden_trace_of_a_fixed_manoeuvre() {
    // Regression: 1 s of a fixed, slightly asymmetric command from hover in a crosswind, paper
    // drone, f64 (values recorded from this implementation; a change means the dynamics changed).
    // With rotor drag at the hubs and the ‖v‖ C v parasitic law the heading reaches 0.0057 rad,
    // the hub forces of the unequal rotors having a yaw moment; the agreement with a peer is
    // `rotorpy_golden_traces`.
    let q = Quadrotor::<f64>::new(QuadParams::paper_drone()).unwrap();
    let mut s = q.hover_state(Vector3::new(0.0, 0.0, 2.0), 0.0);
    let u = Inputs::rotors(SVector::from([1068.0, 1066.0, 1067.5, 1066.5]));
    let wind = Vector3::new(0.0, 3.0, 0.0);
    let mut energy = 0.0;
    for k in 0..1000 {
        let (next, r) = q.step(&s, &u, &wind, k as f64 * 1e-3, 1e-3);
        energy += r.energy;
        s = next;
    }
    let eta = quaternion_to_euler(&s.attitude);
    let golden = GOLDEN;
    let got = [
        s.position.x,
        s.position.y,
        s.position.z,
        eta.x,
        eta.y,
        eta.z,
        energy,
    ];
    for (g, x) in golden.iter().zip(got.iter()) {
        assert!((g - x).abs() <= 1e-8 * (1.0 + g.abs()), "{got:?}");
    }
}

/// x, y, z \[m\], φ, θ, ψ \[rad\], energy \[J\] after the manoeuvre above.
const GOLDEN: [f64; 7] = [
    -0.09110735972542904,
    0.4494798608369068,
    1.9979280277134175,
    -0.05281292003069697,
    -0.1284972567320657,
    0.005722736369200264,
    500.8547310182275,
];
