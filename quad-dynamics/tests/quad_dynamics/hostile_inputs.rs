//! Hostile inputs at every hot-path entry point: the cases that once broke the plant, then the
//! seeded campaigns. Optimised (`--profile ci-test`, `--release`) a campaign runs 1e5 hostile
//! inputs per entry point and scalar, unoptimised (debug assertions on) 2e3; `-- --ignored`
//! runs 1e6.

use nalgebra::{
    Matrix3, Quaternion, RealField, SVector, UnitQuaternion, Vector3, Vector4, convert,
};
use quad_dynamics::{
    Calm, Error, EulerModel, EulerState, EulerTorque, FanJet, Inputs, Mixer, QuadParams, Quadrotor,
    ThrustTorque, WindField,
};

use test_support::SplitMix64 as Rng;

/// Three [`Rng::mixed`] values in `T`.
fn v3<T: RealField + Copy>(rng: &mut Rng, good: f64) -> Vector3<T> {
    Vector3::from(rng.mixed_array::<3>(good).map(convert::<f64, T>))
}

fn finite<T: RealField + Copy, const N: usize>(v: &SVector<T, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Hostile inputs per entry point in the default campaigns: 1e5 optimised (and in the
/// `mutants` profile, which has no debug assertions), 2e3 with debug assertions (unoptimised).
fn quick() -> usize {
    test_support::by_profile(100_000, 2_000)
}
const FULL: usize = 1_000_000;

/// `allocate(26 N, yaw 1e307)` gives finite thrusts and flags the demand out of range.
fn mixer_is_finite<T: RealField + Copy>() {
    let mixer = Mixer::<T>::new(&QuadParams::paper_drone()).unwrap();
    let big: T = convert(if core::mem::size_of::<T>() == 4 {
        1e38
    } else {
        1e307
    });
    let a = mixer.allocate(&ThrustTorque::new(
        convert(26.0),
        Vector3::new(T::zero(), T::zero(), big),
    ));
    assert!(finite(&a.rotor_thrust) && finite(&a.rotor_speed));
    assert!(a.achieved.thrust.is_finite() && finite(&a.achieved.torque));
    assert!(a.clipped.out_of_range && !a.clipped.nonfinite);
    // Within the stated range the yaw is clipped, not refused.
    let a = mixer.allocate(&ThrustTorque::new(
        convert(26.0),
        Vector3::new(T::zero(), T::zero(), mixer.demand_limit()),
    ));
    assert!(a.clipped.yaw && !a.clipped.out_of_range && finite(&a.rotor_thrust));
}
for_f32_f64!(mixer_is_finite, mixer_is_finite);

/// A huge torque with a tiny step is refused (not `Ok` with an infinite rate), an infinite
/// yaw is refused, and an overflow is blamed on the input that caused it, not on `M(eta)`.
#[test]
fn euler_model_refuses_what_it_cannot_step() {
    let model = EulerModel::<f64>::from_params(&QuadParams::paper_drone()).unwrap();
    let rest = EulerState {
        angles: Vector3::zeros(),
        rates: Vector3::zeros(),
    };
    assert_eq!(
        model.step(
            &rest,
            &EulerTorque::Generalized(Vector3::new(1e306, 0.0, 0.0)),
            1e-200
        ),
        Err(Error::OutOfRange("torque"))
    );
    let yaw_inf = EulerState {
        angles: Vector3::new(0.0, 0.0, f64::INFINITY),
        rates: Vector3::zeros(),
    };
    assert_eq!(
        model.step(&yaw_inf, &EulerTorque::Body(Vector3::zeros()), 1e-3),
        Err(Error::NonFinite("angles"))
    );
    let fast = EulerState {
        angles: Vector3::new(0.0, -0.2, 0.0),
        rates: Vector3::new(1e200, 1e200, 0.0),
    };
    assert_eq!(
        model.step(&fast, &EulerTorque::Body(Vector3::zeros()), 1e-3),
        Err(Error::OutOfRange("rates"))
    );
    // Every Ok is finite, for hostile inputs.
    let mut rng = Rng::new(5);
    for _ in 0..quick() {
        let s = EulerState {
            angles: v3(&mut rng, 1.0),
            rates: v3(&mut rng, 10.0),
        };
        let tau = v3(&mut rng, 1.0);
        let dt = if rng.next_u64().is_multiple_of(3) {
            rng.mixed(1e-3)
        } else {
            1e-3
        };
        if let Ok(next) = model.step(&s, &EulerTorque::Body(tau), dt) {
            assert!(
                next.angles
                    .iter()
                    .chain(next.rates.iter())
                    .all(|x| x.is_finite())
            );
        }
    }
}

/// A finite point on the jet axis (and any hostile point) gives a finite velocity.
fn fan_jet_axis<T: RealField + Copy>() {
    let jet =
        FanJet::<T>::new(Vector3::zeros(), Vector3::x(), convert(10.0), convert(3.0)).unwrap();
    let tiny: T = convert(5e-324);
    let v = jet.velocity(&Vector3::new(tiny, T::zero(), T::zero()), T::zero());
    assert!(finite(&v));
    let mut rng = Rng::new(6);
    for _ in 0..quick() {
        assert!(finite(&jet.velocity(&v3(&mut rng, 5.0), T::zero())));
    }
}
for_f32_f64!(fan_jet_axis, fan_jet_axis);

/// A 1e6 m/s wind is refused and reported (not |v| ≈ 1e150 with a clean report); a body rate
/// of 1e200 is refused and the state kept (not a zero quaternion).
fn quadrotor_ranges<T: RealField + Copy>() {
    let quad = Quadrotor::<T>::new(QuadParams::paper_drone()).unwrap();
    let hover = quad.hover_state(Vector3::zeros(), T::zero());
    let wind = Vector3::new(convert::<f64, T>(1e6), T::zero(), T::zero());
    let (next, report) = quad.step(
        &hover,
        &quad.hover_inputs(),
        &wind,
        T::zero(),
        convert(1e-3),
    );
    assert!(report.wind_rejected && !report.state_rejected);
    assert!(next.velocity.norm() < convert(1.0));
    let mut spinning = hover;
    spinning.body_rate = Vector3::new(convert(1e30), T::zero(), T::zero());
    let (next, report) = quad.step(
        &spinning,
        &quad.hover_inputs(),
        &Calm,
        T::zero(),
        convert(1e-3),
    );
    assert!(report.state_rejected && next == spinning);
    // Hostile states, inputs, winds: the result is always finite and a good state is never
    // frozen for good (the hover state steps cleanly after any garbage).
    let mut rng = Rng::new(8);
    for _ in 0..quick() / 10 {
        let mut s = hover;
        match rng.next_u64() % 4 {
            0 => s.velocity = v3(&mut rng, 10.0),
            1 => s.body_rate = v3(&mut rng, 10.0),
            2 => s.position = v3(&mut rng, 10.0),
            _ => {
                let q = Vector4::new(
                    convert(rng.mixed(1.0)),
                    convert(rng.mixed(1.0)),
                    convert(rng.mixed(1.0)),
                    convert(1.0),
                );
                s.attitude = UnitQuaternion::new_unchecked(Quaternion::from(q));
            }
        }
        let cmd = SVector::<T, 4>::from_fn(|_, _| convert(rng.mixed(1200.0)));
        let wind = v3::<T>(&mut rng, 5.0);
        let (next, _) = quad.step(&s, &Inputs::rotors(cmd), &wind, T::zero(), convert(2e-3));
        if s.is_finite() {
            assert!(next.is_finite());
        }
    }
    let (_, report) = quad.step(
        &hover,
        &quad.hover_inputs(),
        &Calm,
        T::zero(),
        convert(1e-3),
    );
    assert!(report.is_clean());
}
for_f32_f64!(quadrotor_ranges, quadrotor_ranges);

/// This crate's constructors refuse parameters the float type cannot represent.
#[test]
fn constructors_refuse_what_they_cannot_represent() {
    let p = QuadParams::paper_drone();
    assert_eq!(
        Quadrotor::<f32>::new(QuadParams { mass: 1e39, ..p }).err(),
        Some(Error::OutOfRange("mass"))
    );
    assert_eq!(
        Quadrotor::<f32>::new(QuadParams {
            inertia: [1e-46, 1e-46, 1e-46],
            ..p
        })
        .err(),
        Some(Error::OutOfRange("inertia"))
    );
    assert!(
        Quadrotor::<f64>::new(QuadParams {
            arm_length: 1e300,
            ..p
        })
        .is_err()
    );
    assert!(
        Mixer::<f64>::new(&QuadParams {
            arm_length: 1e300,
            ..p
        })
        .is_err()
    );
    assert!(
        Quadrotor::<f64>::new(QuadParams {
            mass: f64::MAX,
            ..p
        })
        .is_err()
    );
    assert!(Quadrotor::<f32>::new(p).is_ok() && Quadrotor::<f64>::new(p).is_ok());
    // Non-symmetric and negative-definite inertias.
    let mut j = Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.03));
    j[(0, 1)] = 0.005;
    assert_eq!(
        EulerModel::<f64>::new(j).err(),
        Some(Error::OutOfRange("inertia"))
    );
    assert_eq!(
        EulerModel::<f64>::new(-Matrix3::identity()).err(),
        Some(Error::OutOfRange("inertia"))
    );
    assert_eq!(
        EulerModel::<f32>::new(Matrix3::identity() * 1e-46).err(),
        Some(Error::OutOfRange("inertia"))
    );
}

/// The mixer campaign: every allocation finite, within the rotor limits.
fn mixer_campaign<T: RealField + Copy>(inputs: usize, seed: u64) {
    let mixer = Mixer::<T>::new(&QuadParams::paper_drone()).unwrap();
    let (lo, hi) = mixer.thrust_limits();
    let mut rng = Rng::new(seed);
    for _ in 0..inputs {
        let d = ThrustTorque::new(convert(rng.mixed(40.0)), v3(&mut rng, 2.0));
        let a = mixer.allocate(&d);
        assert!(a.rotor_thrust.iter().all(|t| *t >= lo && *t <= hi));
        assert!(
            finite(&a.rotor_speed) && a.achieved.thrust.is_finite() && finite(&a.achieved.torque)
        );
    }
}

fn mixer_campaign_quick<T: RealField + Copy>() {
    mixer_campaign::<T>(quick(), 44);
}
for_f32_f64!(campaign_mixer, mixer_campaign_quick);

#[test]
#[ignore = "1e6 hostile inputs: cargo test --profile ci-test -p quad-dynamics --test quad_dynamics -- --ignored hostile_inputs"]
fn campaign_full() {
    mixer_campaign::<f32>(FULL, 4444);
    mixer_campaign::<f64>(FULL, 4445);
}
