//! Hostile inputs at every hot-path entry point: absurd finite cases, one test each, then the
//! seeded campaigns. Optimised (`--profile ci-test`, `--release`) a campaign runs 1e5 hostile
//! inputs per entry point and scalar, unoptimised (debug assertions on) 2e3; `-- --ignored`
//! runs 1e6.

use nalgebra::{
    Matrix3, Quaternion, RealField, SVector, UnitQuaternion, Vector3, Vector4, convert,
};
use quad_dynamics::{
    Calm, Error, EulerModel, EulerState, EulerTorque, FanJet, Inputs, Mixer, NormalSource,
    QuadParams, Quadrotor, ThrustTorque, Turbulence, WindField, Wrench,
};
use test_support::edited;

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
for_f32_f64!(mixer_is_finite);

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
    // Every Ok is finite, for hostile inputs (and some are Ok: the check ran).
    let mut rng = Rng::new(5);
    let mut accepted = 0;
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
            accepted += 1;
            assert!(
                next.angles
                    .iter()
                    .chain(next.rates.iter())
                    .all(|x| x.is_finite())
            );
        }
    }
    assert!(accepted > quick() / 100, "{accepted} accepted");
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
for_f32_f64!(fan_jet_axis);

/// A 1e6 m/s wind is refused and reported (zero wind, `wind_rejected`); a body rate of 1e200
/// is refused and the state kept.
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
    // Hostile states, inputs, winds, one after another on the state they leave: a finite
    // state always steps to a finite one, and the chain's last state flies on finitely.
    let mut rng = Rng::new(8);
    let mut carried = hover;
    let mut stepped = 0;
    for _ in 0..quick() / 10 {
        let mut s = carried;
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
        let (next, report) = quad.step(&s, &Inputs::rotors(cmd), &wind, T::zero(), convert(2e-3));
        if s.is_finite() {
            assert!(next.is_finite());
        }
        // A refused state is left as it was; the chain goes on from hover then.
        carried = if report.state_rejected { hover } else { next };
        stepped += usize::from(!report.state_rejected);
    }
    assert!(stepped > quick() / 100, "{stepped} steps taken");
    for _ in 0..100 {
        let (next, _) = quad.step(
            &carried,
            &quad.hover_inputs(),
            &Calm,
            T::zero(),
            convert(1e-3),
        );
        assert!(next.is_finite());
        carried = next;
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
for_f32_f64!(quadrotor_ranges);

/// This crate's constructors refuse parameters the float type cannot represent.
#[test]
fn constructors_refuse_what_they_cannot_represent() {
    let p = QuadParams::paper_drone();
    assert_eq!(
        Quadrotor::<f32>::new(QuadParams { mass: 1e39, ..p }).err(),
        Some(Error::OutOfRange("mass"))
    );
    assert_eq!(
        Quadrotor::<f32>::new(edited(p, |p| p.inertia = [1e-46, 1e-46, 1e-46])).err(),
        Some(Error::OutOfRange("inertia"))
    );
    assert!(Quadrotor::<f64>::new(edited(p, |p| p.arm_length = 1e300)).is_err());
    assert!(Mixer::<f64>::new(&edited(p, |p| p.arm_length = 1e300)).is_err());
    assert!(Quadrotor::<f64>::new(edited(p, |p| p.mass = f64::MAX)).is_err());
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

/// The largest finite value of `T`, in `f64`.
fn scalar_max<T: RealField + Copy>() -> f64 {
    to_f64(T::max_value().unwrap())
}

/// `x` in `f64`.
fn to_f64<T: RealField + Copy>(x: T) -> f64 {
    nalgebra::try_convert::<T, f64>(x).unwrap()
}

/// A hostile `f64` aimed at `good`, for the scalar `T` (its `MAX` among the kinds).
fn hostile_for<T: RealField + Copy>(rng: &mut Rng, good: f64) -> f64 {
    test_support::mixed(rng, good, scalar_max::<T>())
}

/// A quaternion of absurd but finite size gives the Euler state of its direction, the zero
/// and non-finite quaternions are refused by name, and for hostile attitudes and body rates
/// every `Ok` is finite.
fn euler_state_of_any_quaternion_is_finite<T: RealField + Copy>() {
    let big: T = convert(if core::mem::size_of::<T>() == 4 {
        1e30
    } else {
        1e300
    });
    let rate = Vector3::new(convert(0.4), convert(-0.5), convert(0.6));
    let angles = Vector3::new(convert(0.2), convert(0.3), convert(-0.1));
    let unit = quad_dynamics::euler_to_quaternion(&angles);
    let huge = UnitQuaternion::new_unchecked(Quaternion::from(unit.coords * big));
    let s = EulerModel::<T>::state_from_body(&huge, &rate).unwrap();
    let reference = EulerModel::<T>::state_from_body(&unit, &rate).unwrap();
    let tol: T = convert(1e-5);
    assert!((s.angles - reference.angles).amax() < tol, "{s:?}");
    assert!((s.rates - reference.rates).amax() < tol, "{s:?}");
    // A body at rest has zero Euler rates (the rate's scale is then 1, not 0).
    let resting = EulerModel::<T>::state_from_body(&unit, &Vector3::zeros()).unwrap();
    assert_eq!(resting.rates, Vector3::zeros());
    assert!((resting.angles - reference.angles).amax() < tol);
    // A body rate far beyond the unit scale gives the Euler rates of its direction, scaled.
    let fast = EulerModel::<T>::state_from_body(&unit, &(rate * big)).unwrap();
    assert!(
        ((fast.rates / big) - reference.rates).amax() < tol,
        "{fast:?}"
    );
    let zero = UnitQuaternion::new_unchecked(Quaternion::from(Vector4::zeros()));
    assert_eq!(
        EulerModel::<T>::state_from_body(&zero, &rate),
        Err(Error::NonPositive("attitude"))
    );
    let mut nan = unit.coords;
    nan.x = convert(f64::NAN);
    let nan = UnitQuaternion::new_unchecked(Quaternion::from(nan));
    assert_eq!(
        EulerModel::<T>::state_from_body(&nan, &rate),
        Err(Error::NonFinite("attitude"))
    );
    let mut rng = Rng::new(30);
    let mut accepted = 0;
    for _ in 0..quick() {
        let q = Vector4::from_fn(|_, _| convert::<f64, T>(hostile_for::<T>(&mut rng, 1.0)));
        let w = Vector3::from_fn(|_, _| convert::<f64, T>(hostile_for::<T>(&mut rng, 10.0)));
        let q = UnitQuaternion::new_unchecked(Quaternion::from(q));
        if let Ok(e) = EulerModel::<T>::state_from_body(&q, &w) {
            accepted += 1;
            assert!(finite(&e.angles) && finite(&e.rates), "{q:?} {w:?}: {e:?}");
        }
    }
    assert!(accepted > quick() / 100, "{accepted} accepted");
}
for_f32_f64!(euler_state_of_any_quaternion_is_finite);

/// A force applied at a lever whose squared norm overflows the scalar (1e30 m in f32) is
/// accepted when its moment |r|·|F| is within the torque limit and refused beyond it; a
/// force, couple or lever of absurd size is judged by its magnitude, not by its square.
fn a_far_lever_within_the_limits_is_accepted<T: RealField + Copy>() {
    let quad = Quadrotor::<T>::new(QuadParams::paper_drone()).unwrap();
    let start = quad.hover_state(Vector3::zeros(), T::zero());
    let refused = |external: Wrench<T>| {
        let inputs = Inputs {
            external,
            ..quad.hover_inputs()
        };
        quad.step(&start, &inputs, &Calm, T::zero(), convert(1e-3))
            .1
            .wrench_rejected
    };
    let (lever, small) = if core::mem::size_of::<T>() == 4 {
        (1e30, 1e-30)
    } else {
        (1e300, 1e-300)
    };
    let point = Vector3::new(convert(lever), convert(lever), T::zero());
    let force = |f: f64| {
        Wrench::body(
            Vector3::new(T::zero(), T::zero(), convert(f)),
            Vector3::zeros(),
        )
    };
    // |r| = √2·lever; the moment √2·lever·small·k against the 1e3 N·m limit.
    assert!(!refused(force(0.0).at_point(point)));
    assert!(!refused(force(small * 700.0).at_point(point)));
    assert!(refused(force(small * 710.0).at_point(point)));
    // Forces and couples just below and beyond their limits with a big lever's worth of
    // components: squares of 1e30 overflow f32, magnitudes do not.
    let p = QuadParams::paper_drone();
    let at = |x: f64| Vector3::new(convert(x), convert(x), T::zero());
    let sqrt_half = core::f64::consts::FRAC_1_SQRT_2;
    assert!(!refused(Wrench::body(
        at(0.99 * p.max_external_force * sqrt_half),
        Vector3::zeros()
    )));
    assert!(refused(Wrench::body(
        at(1.01 * p.max_external_force * sqrt_half),
        Vector3::zeros()
    )));
    assert!(refused(Wrench::body(at(1e30), Vector3::zeros())));
    assert!(refused(Wrench::body(Vector3::zeros(), at(1e30))));
    let mut rng = Rng::new(31);
    for _ in 0..quick() / 10 {
        let w = Wrench::body(v3::<T>(&mut rng, 10.0), v3::<T>(&mut rng, 1.0))
            .at_point(v3::<T>(&mut rng, 0.1));
        let inputs = edited(quad.hover_inputs(), |p| p.external = w);
        let (next, report) = quad.step(&start, &inputs, &Calm, T::zero(), convert(1e-3));
        assert!(next.is_finite());
        let nine = w.force.iter().chain(w.torque.iter()).chain(w.point.iter());
        let fm: f64 = w.force.map(to_f64).norm();
        let tm: f64 = w.torque.map(to_f64).norm();
        let rm: f64 = w.point.map(to_f64).norm();
        let within = nine.clone().all(|x| x.is_finite())
            && fm <= 0.999 * p.max_external_force
            && tm <= 0.999 * p.max_external_torque
            && rm * fm <= 0.999 * p.max_external_torque;
        if within {
            assert!(!report.wrench_rejected, "{w:?}");
        }
    }
}
for_f32_f64!(a_far_lever_within_the_limits_is_accepted);

/// `(name, read, write)` for each named field of `QuadParams`, the name as the refusals give
/// it (an array field by one element).
macro_rules! param_fields {
    ($($field:ident $([$i:literal])?),* $(,)?) => {
        [$((
            stringify!($field),
            (|q| q.$field$([$i])?) as fn(&QuadParams) -> f64,
            (|q, v| q.$field$([$i])? = v) as fn(&mut QuadParams, f64),
        )),*]
    };
}

/// The name a refusal gives.
fn named(e: Error) -> &'static str {
    match e {
        Error::NonPositive(n)
        | Error::Negative(n)
        | Error::NonFinite(n)
        | Error::OutOfRange(n)
        | Error::EmptyRange(n)
        | Error::Singular(n) => n,
        _ => "?",
    }
}

/// The paper drone with one field hostile is built, and steps hover finitely, or refused
/// naming that field (a speed range in the wrong order names its lower end, as `EmptyRange`
/// does): a thrust coefficient of 1e-46 in f32 names `thrust_coefficient`, not the
/// `torque_coefficient` its ratio k_Q/k_T overflows, and a maximum rotor speed of 1e39 names
/// `rotor_speed_max`, not `arm_length`.
fn each_refusal_names_the_field_at_fault<T: RealField + Copy>() {
    let p = QuadParams::paper_drone();
    if core::mem::size_of::<T>() == 4 {
        for (q, name) in [
            (
                edited(p, |p| p.thrust_coefficient = 1e-46),
                "thrust_coefficient",
            ),
            (edited(p, |p| p.rotor_speed_max = 1e39), "rotor_speed_max"),
        ] {
            assert_eq!(Quadrotor::<T>::new(q).err(), Some(Error::OutOfRange(name)));
            assert_eq!(Mixer::<T>::new(&q).err(), Some(Error::OutOfRange(name)));
        }
    }
    let mut rng = Rng::new(32);
    let fields = param_fields![
        mass,
        gravity,
        inertia[0],
        arm_length,
        thrust_coefficient,
        torque_coefficient,
        rotor_speed_min,
        rotor_speed_max,
        motor_time_constant_up,
        motor_time_constant_down,
        parasitic_drag[2],
        rotor_drag,
        rotor_inflow_drag,
        motor_efficiency,
        idle_power,
        max_step,
        max_external_force,
        max_external_torque,
    ];
    for _ in 0..quick() / 10 {
        let (field, read, write) = fields[rng.below(fields.len())];
        // The paper's minimum speed and inflow drag are zero: the hostile values scale
        // around a typical non-zero value instead.
        let reference = match field {
            "rotor_speed_min" => 100.0,
            "rotor_inflow_drag" => 1e-4,
            _ => read(&p),
        };
        let mut q = p;
        let v = hostile_for::<T>(&mut rng, reference);
        write(&mut q, v);
        match Quadrotor::<T>::new(q) {
            Ok(quad) => {
                let s = quad.hover_state(Vector3::zeros(), T::zero());
                let (next, _) =
                    quad.step(&s, &quad.hover_inputs(), &Calm, T::zero(), convert(1e-3));
                assert!(next.is_finite(), "{field} = {v:e}");
            }
            Err(e) => {
                let speeds = matches!(e, Error::EmptyRange("rotor_speed_min"))
                    && (field == "rotor_speed_min" || field == "rotor_speed_max");
                assert!(named(e) == field || speeds, "{field} = {v:e}: {e:?}");
            }
        }
        if let Err(e) = Mixer::<T>::new(&q) {
            let speeds = matches!(e, Error::EmptyRange("rotor_speed_min"))
                && (field == "rotor_speed_min" || field == "rotor_speed_max");
            assert!(named(e) == field || speeds, "mixer, {field} = {v:e}: {e:?}");
        }
    }
}
for_f32_f64!(each_refusal_names_the_field_at_fault);

/// Draws a fixed value, whatever it is.
struct Always(f64);

impl<T: RealField + Copy> NormalSource<T> for Always {
    fn standard_normal(&mut self) -> T {
        convert(self.0)
    }
}

/// Turbulence refuses a mean or an intensity the scalar cannot carry (σ = `MAX`, of the
/// scalar or of f64, whose wind would be infinite) and keeps its velocity finite for the
/// largest intensity it accepts, whatever its normal source draws.
fn turbulence_velocity_is_always_finite<T: RealField + Copy>() {
    let max = scalar_max::<T>();
    for sigma in [f64::MAX, max, max / 4.0] {
        assert_eq!(
            Turbulence::<T>::new(
                Vector3::zeros(),
                Vector3::new(sigma, 0.0, 0.0),
                1.0,
                0.01,
                1
            )
            .err(),
            Some(Error::OutOfRange("sigma")),
            "σ = {sigma:e}"
        );
    }
    if core::mem::size_of::<T>() == 4 {
        assert_eq!(
            Turbulence::<T>::new(
                Vector3::new(0.0, 1e39, 0.0),
                Vector3::repeat(1.0),
                1.0,
                0.01,
                1
            )
            .err(),
            Some(Error::OutOfRange("mean"))
        );
    }
    let largest = max / 16.0;
    let mut rng = Rng::new(33);
    for draw in [1.0, 8.0, 1e30, f64::MAX, f64::NAN, f64::NEG_INFINITY] {
        for tau in [1e-3, 1.0, 1e300] {
            let mut w = Turbulence::<T, _>::with_source(
                Vector3::new(largest, -largest, max),
                Vector3::new(largest, largest, 1.0),
                tau,
                0.01,
                Always(draw),
            )
            .unwrap();
            for _ in 0..100 {
                w.advance();
                assert!(
                    finite(&w.velocity(&Vector3::zeros(), T::zero())),
                    "draw {draw:e}"
                );
            }
        }
    }
    for _ in 0..quick() / 100 {
        let mean = rng
            .mixed_array::<3>(5.0)
            .map(|x| x.clamp(-largest, largest));
        let sigma = rng.mixed_array::<3>(2.0).map(|x| x.abs().min(largest));
        let Ok(mut w) =
            Turbulence::<T>::new(Vector3::from(mean), Vector3::from(sigma), 0.5, 0.01, 7)
        else {
            continue;
        };
        for _ in 0..10 {
            w.advance();
            assert!(
                finite(&w.velocity(&Vector3::zeros(), T::zero())),
                "{mean:?} {sigma:?}"
            );
        }
    }
}
for_f32_f64!(turbulence_velocity_is_always_finite);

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

test_support::hostile_campaign!(campaign_mixer, mixer_campaign, quick: quick(),
    seeds: [44, 44, 4444, 4445],
    run: "1e6 hostile inputs: cargo test --profile ci-test -p quad-dynamics --test quad_dynamics -- --ignored hostile_inputs");
