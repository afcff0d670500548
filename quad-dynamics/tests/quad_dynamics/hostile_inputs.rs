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

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn hostile(&mut self, good: f64) -> f64 {
        let s = if self.next() & 1 == 0 { 1.0 } else { -1.0 };
        match self.next() % 24 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => s * f64::MAX,
            4 => s * 1e300,
            5 => s * 1e307,
            6 => s * 1e39,
            7 => s * 1e38,
            8 => s * 5e-324 * (1 + self.next() % 1000) as f64,
            9 => -0.0,
            10 => s * 10f64.powf(-320.0 + 628.0 * self.unit()),
            11 => s * 1e6,
            _ => good * (2.0 * self.unit() - 1.0),
        }
    }
    fn v3<T: RealField + Copy>(&mut self, good: f64) -> Vector3<T> {
        Vector3::new(
            convert(self.hostile(good)),
            convert(self.hostile(good)),
            convert(self.hostile(good)),
        )
    }
}

fn finite<T: RealField + Copy, const N: usize>(v: &SVector<T, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Hostile inputs per entry point in the default campaigns: 1e5 optimised (and in the
/// `mutants` profile, which has no debug assertions), 2e3 with debug assertions (unoptimised).
fn quick() -> usize {
    if cfg!(debug_assertions) {
        2_000
    } else {
        100_000
    }
}
const FULL: usize = 1_000_000;

macro_rules! for_f32_f64 {
    ($name:ident, $body:ident) => {
        mod $name {
            #[test]
            fn f32() {
                super::$body::<f32>();
            }
            #[test]
            fn f64() {
                super::$body::<f64>();
            }
        }
    };
}

/// Reproducer 4: `allocate(26 N, yaw 1e307)` used to return NaN thrusts.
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
for_f32_f64!(reproducer_4_mixer, mixer_is_finite);

/// Reproducer 5: a huge torque with a tiny step used to be `Ok` with an infinite rate; an
/// infinite yaw was `Ok`; an overflow was blamed on `M(eta)`.
#[test]
fn reproducer_5_euler_model() {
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
    let mut rng = Rng(5);
    for _ in 0..quick() {
        let s = EulerState {
            angles: rng.v3(1.0),
            rates: rng.v3(10.0),
        };
        let tau = rng.v3(1.0);
        let dt = if rng.next().is_multiple_of(3) {
            rng.hostile(1e-3)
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

/// Reproducer 6: a finite point on the jet axis used to give NaN.
fn fan_jet_axis<T: RealField + Copy>() {
    let jet =
        FanJet::<T>::new(Vector3::zeros(), Vector3::x(), convert(10.0), convert(3.0)).unwrap();
    let tiny: T = convert(5e-324);
    let v = jet.velocity(&Vector3::new(tiny, T::zero(), T::zero()), T::zero());
    assert!(finite(&v));
    let mut rng = Rng(6);
    for _ in 0..quick() {
        assert!(finite(&jet.velocity(&rng.v3(5.0), T::zero())));
    }
}
for_f32_f64!(reproducer_6_fan_jet, fan_jet_axis);

/// Reproducer 8: a 1e6 m/s wind used to give |v| ≈ 1e150 with a clean report; a body rate of
/// 1e200 a zero quaternion.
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
    let mut rng = Rng(8);
    for _ in 0..quick() / 10 {
        let mut s = hover;
        match rng.next() % 4 {
            0 => s.velocity = rng.v3(10.0),
            1 => s.body_rate = rng.v3(10.0),
            2 => s.position = rng.v3(10.0),
            _ => {
                let q = Vector4::new(
                    convert(rng.hostile(1.0)),
                    convert(rng.hostile(1.0)),
                    convert(rng.hostile(1.0)),
                    convert(1.0),
                );
                s.attitude = UnitQuaternion::new_unchecked(Quaternion::from(q));
            }
        }
        let cmd = SVector::<T, 4>::from_fn(|_, _| convert(rng.hostile(1200.0)));
        let wind = rng.v3::<T>(5.0);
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
for_f32_f64!(reproducer_8_quadrotor, quadrotor_ranges);

/// Reproducer 9, this crate's constructors.
#[test]
fn reproducer_9_constructors() {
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
    let mut rng = Rng(seed);
    for _ in 0..inputs {
        let d = ThrustTorque::new(convert(rng.hostile(40.0)), rng.v3(2.0));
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
