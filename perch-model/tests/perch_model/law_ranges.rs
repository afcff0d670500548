//! The laws' input ranges: every check at its edge (a value just inside is accepted, one just
//! outside refused, naming the input), and a seeded campaign of hostile inputs through every law
//! in which no `Ok` value is ever non-finite. `cargo test --release -p perch-model --test
//! perch_model law_ranges` runs 1e5 calls per law and scalar; `-- --ignored` runs 1e6.

use crate::common::{MixedVector, c};
use nalgebra::{Quaternion, RealField, Unit, UnitQuaternion, Vector3};
use perch_model::laws::{
    GripPoint, JointGains, closure_step, contact_force, joint_wrench, release_pulse,
    surface_normal, wraps,
};
use perch_model::{Error, MAX_CLOSURE_FREQUENCY, MAX_KINEMATIC, Perch, RelativeKinematics};
use test_support::SplitMix64;
use test_support::edited;

fn gains<T: RealField + Copy>() -> JointGains<T> {
    JointGains {
        stiffness: c(5.0e3),
        damping: c(40.0),
        torsion_stiffness: c(2.0),
        torsion_damping: c(0.1),
        clamp_stiffness: c(30.0),
        clamp_damping: c(1.0),
    }
}

fn grip<T: RealField + Copy>() -> GripPoint<T> {
    GripPoint {
        anchor: Vector3::new(T::zero(), T::zero(), c(-0.025)),
        normal: -Vector3::z_axis(),
        axis: Vector3::y_axis(),
        attitude: UnitQuaternion::identity(),
    }
}

fn kin<T: RealField + Copy>() -> RelativeKinematics<T> {
    RelativeKinematics {
        perch: Perch::horizontal_y(c(0.05)).unwrap(),
        position: Vector3::new(T::zero(), T::zero(), c(-0.024)),
        velocity: Vector3::new(T::zero(), T::zero(), c(0.5)),
        attitude: UnitQuaternion::identity(),
        angular_velocity: Vector3::zeros(),
    }
}

/// The largest coefficient accepted in `T`: `c·4·MAX_KINEMATIC = T::MAX/1000` exactly, found
/// among the neighbours of the quotient (so the test pins `≤`, not `<`).
fn largest_coefficient<T: RealField + Copy>() -> T {
    let t_max: f64 = T::max_value().unwrap().to_subset().unwrap();
    let margin: T = c(t_max / 1e3);
    let scale: T = c(4.0 * MAX_KINEMATIC);
    let q = margin / scale;
    let eps = T::default_epsilon();
    [q, q * (T::one() - eps), q * (T::one() + eps)]
        .into_iter()
        .find(|v| *v * scale == margin)
        .expect("a coefficient at the exact edge")
}

for_f32_f64! {
    use num_traits::{One, Zero};
    #[test]
    fn the_closure_step_refuses_each_input_by_name_at_its_edge() {
        let ok = |s: f64, rate: f64, h: f64, wn: f64, zeta: f64| {
            closure_step::<T>(c(s), c(rate), c(h), c(wn), c(zeta))
        };
        // Inside, at every edge: ω_n = MAX, ω_n·h = 1 exactly, ζ = 0 and 10, |s| = 1e6,
        // |ṡ| = 1e6·ω_n.
        assert!(ok(0.0, 0.0, 1.0 / MAX_CLOSURE_FREQUENCY, MAX_CLOSURE_FREQUENCY, 1.0).is_ok());
        assert!(ok(0.0, 0.0, 0.5, 2.0, 0.0).is_ok());
        assert!(ok(0.0, 0.0, 0.5, 2.0, 10.0).is_ok());
        assert!(ok(MAX_KINEMATIC, -2.0 * MAX_KINEMATIC, 0.5, 2.0, 1.0).is_ok());
        assert!(ok(-MAX_KINEMATIC, 2.0 * MAX_KINEMATIC, 0.5, 2.0, 1.0).is_ok());
        // Outside, named.
        let nan = f64::NAN;
        assert_eq!(ok(0.0, 0.0, 0.5, nan, 1.0), Err(Error::NonFinite("natural_frequency")));
        assert_eq!(ok(0.0, 0.0, 0.5, 0.0, 1.0), Err(Error::OutOfRange("natural_frequency")));
        assert_eq!(ok(0.0, 0.0, 0.5, -1.0, 1.0), Err(Error::OutOfRange("natural_frequency")));
        assert_eq!(
            ok(0.0, 0.0, 1e-6, MAX_CLOSURE_FREQUENCY * 1.001, 1.0),
            Err(Error::OutOfRange("natural_frequency"))
        );
        assert_eq!(ok(0.0, 0.0, f64::INFINITY, 2.0, 1.0), Err(Error::NonFinite("h")));
        assert_eq!(ok(0.0, 0.0, 0.0, 2.0, 1.0), Err(Error::NonPositive("h")));
        assert_eq!(ok(0.0, 0.0, -0.1, 2.0, 1.0), Err(Error::NonPositive("h")));
        assert_eq!(ok(0.0, 0.0, 0.5001, 2.0, 1.0), Err(Error::OutOfRange("h")));
        // ω_n·h, not h/ω_n nor h alone: h = 0.6 at ω_n = 2 is beyond, h = 0.9 at 1 inside.
        assert_eq!(ok(0.0, 0.0, 0.6, 2.0, 1.0), Err(Error::OutOfRange("h")));
        assert!(ok(0.0, 0.0, 0.9, 1.0, 1.0).is_ok());
        assert_eq!(ok(0.0, 0.0, 0.5, 2.0, nan), Err(Error::NonFinite("damping")));
        assert_eq!(ok(0.0, 0.0, 0.5, 2.0, -1e-3), Err(Error::Negative("damping")));
        assert_eq!(ok(0.0, 0.0, 0.5, 2.0, 10.01), Err(Error::OutOfRange("damping")));
        assert_eq!(ok(nan, 0.0, 0.5, 2.0, 1.0), Err(Error::NonFinite("s")));
        assert_eq!(ok(1.001 * MAX_KINEMATIC, 0.0, 0.5, 2.0, 1.0), Err(Error::OutOfRange("s")));
        assert_eq!(ok(-1.001 * MAX_KINEMATIC, 0.0, 0.5, 2.0, 1.0), Err(Error::OutOfRange("s")));
        assert_eq!(ok(0.0, nan, 0.5, 2.0, 1.0), Err(Error::NonFinite("rate")));
        assert_eq!(
            ok(0.0, 2.002 * MAX_KINEMATIC, 0.5, 2.0, 1.0),
            Err(Error::OutOfRange("rate"))
        );
        assert_eq!(
            ok(0.0, -2.002 * MAX_KINEMATIC, 0.5, 2.0, 1.0),
            Err(Error::OutOfRange("rate"))
        );
    }

    #[test]
    fn the_contact_law_refuses_each_input_by_name() {
        let k = kin::<T>();
        let call = |p: Vector3<T>, v: Vector3<T>, stiffness: T, damping: T| {
            contact_force(&k.perch, &p, &v, stiffness, damping)
        };
        let (p, v) = (k.position, k.velocity);
        let (ks, cs): (T, T) = (c(2.0e4), c(100.0));
        assert!(call(p, v, ks, cs).is_ok());
        // Zero coefficients are allowed (a contact that does nothing).
        assert_eq!(call(p, v, T::zero(), T::zero()), Ok(Vector3::zeros()));
        let big = Vector3::new(T::zero(), c(1.001 * MAX_KINEMATIC), T::zero());
        let edge = Vector3::new(T::zero(), c(MAX_KINEMATIC), c(-MAX_KINEMATIC));
        assert!(call(edge, edge, ks, cs).is_ok());
        assert_eq!(call(big, v, ks, cs), Err(Error::OutOfRange("position")));
        assert_eq!(call(-big, v, ks, cs), Err(Error::OutOfRange("position")));
        assert_eq!(call(p, big, ks, cs), Err(Error::OutOfRange("velocity")));
        let nan = Vector3::new(T::zero(), T::zero(), c(f64::NAN));
        assert_eq!(call(nan, v, ks, cs), Err(Error::NonFinite("position")));
        assert_eq!(call(p, nan, ks, cs), Err(Error::NonFinite("velocity")));
        assert_eq!(call(p, v, c(f64::NAN), cs), Err(Error::NonFinite("stiffness")));
        assert_eq!(call(p, v, c(-1.0), cs), Err(Error::Negative("stiffness")));
        assert_eq!(call(p, v, ks, c(f64::INFINITY)), Err(Error::NonFinite("damping")));
        assert_eq!(call(p, v, ks, c(-1.0)), Err(Error::Negative("damping")));
        // The largest coefficient `T` carries is accepted, one 0.1 % above is not; 1e300 (f64)
        // and 1e30 (f32) are far beyond it.
        let largest = largest_coefficient::<T>();
        assert!(call(p, v, largest, largest).map(|f| f.iter().all(|x| x.is_finite())) == Ok(true));
        assert_eq!(
            call(p, v, largest * c(1.001), cs),
            Err(Error::OutOfRange("stiffness"))
        );
        let huge: T = c(if core::mem::size_of::<T>() == 4 { 1e30 } else { 1e300 });
        assert_eq!(call(p, v, ks, huge), Err(Error::OutOfRange("damping")));
    }

    #[test]
    fn the_normal_and_the_capture_test_refuse_non_unit_directions() {
        let k = kin::<T>();
        let axis = k.perch.axis();
        assert!(surface_normal(&axis, &k.position).is_ok());
        let long = Unit::new_unchecked(Vector3::new(T::zero(), c(1.01), T::zero()));
        let short = Unit::new_unchecked(Vector3::new(T::zero(), c(0.99), T::zero()));
        let nan = Unit::new_unchecked(Vector3::new(c(f64::NAN), T::one(), T::zero()));
        assert_eq!(surface_normal(&long, &k.position), Err(Error::OutOfRange("axis")));
        assert_eq!(surface_normal(&short, &k.position), Err(Error::OutOfRange("axis")));
        assert_eq!(surface_normal(&nan, &k.position), Err(Error::NonFinite("axis")));
        let far = Vector3::new(c(2.0 * MAX_KINEMATIC), T::zero(), T::zero());
        assert_eq!(surface_normal(&axis, &far), Err(Error::OutOfRange("position")));

        let hinge = Vector3::y_axis();
        let reach: T = c(0.005);
        let cos: T = c(0.9);
        let below = edited(k, |p| p.position = Vector3::new(T::zero(), T::zero(), c(-0.028)));
        assert_eq!(wraps(&below, &hinge, reach, cos), Ok(true));
        assert_eq!(wraps(&below, &hinge, T::zero(), cos), Ok(false));
        assert_eq!(wraps(&below, &hinge, c(MAX_KINEMATIC), c(1.0)), Ok(true));
        assert_eq!(wraps(&below, &hinge, reach, c(-1.0)), Ok(true));
        assert_eq!(wraps(&below, &long, reach, cos), Err(Error::OutOfRange("hinge")));
        assert_eq!(wraps(&below, &nan, reach, cos), Err(Error::NonFinite("hinge")));
        assert_eq!(wraps(&below, &hinge, c(-1e-3), cos), Err(Error::Negative("reach")));
        assert_eq!(wraps(&below, &hinge, c(f64::NAN), cos), Err(Error::NonFinite("reach")));
        assert_eq!(
            wraps(&below, &hinge, c(1.001 * MAX_KINEMATIC), cos),
            Err(Error::OutOfRange("reach"))
        );
        assert_eq!(wraps(&below, &hinge, reach, c(1.001)), Err(Error::OutOfRange("cos_misalignment")));
        assert_eq!(wraps(&below, &hinge, reach, c(-1.001)), Err(Error::OutOfRange("cos_misalignment")));
        assert_eq!(
            wraps(&below, &hinge, reach, c(f64::INFINITY)),
            Err(Error::NonFinite("cos_misalignment"))
        );
        let spinning = edited(below, |p| p.angular_velocity = Vector3::new(c(f64::NAN), T::zero(), T::zero()));
        assert_eq!(wraps(&spinning, &hinge, reach, cos), Err(Error::NonFinite("angular_velocity")));
    }

    #[test]
    fn the_release_pulse_is_zero_outside_its_window_and_refuses_non_finite() {
        for (u, expected) in [(-0.5, 0.0), (-1e30, 0.0), (1.5, 0.0), (3e38, 0.0), (0.5, 1.0)] {
            assert_eq!(release_pulse::<T>(c(u)), Ok(c(expected)), "u = {u}");
        }
        assert!((release_pulse::<T>(c(0.25)).unwrap() - c(0.75)).abs() < c(1e-6));
        assert_eq!(release_pulse::<T>(c(f64::NAN)), Err(Error::NonFinite("u")));
        assert_eq!(release_pulse::<T>(c(f64::NEG_INFINITY)), Err(Error::NonFinite("u")));
    }

    #[test]
    fn the_joint_refuses_each_field_by_name() {
        let (k, g, j) = (kin::<T>(), grip::<T>(), gains::<T>());
        assert!(joint_wrench(&k, &g, &j, T::zero()).is_ok());
        assert!(joint_wrench(&k, &g, &j, T::one()).is_ok());
        assert_eq!(joint_wrench(&k, &g, &j, c(1.001)), Err(Error::OutOfRange("build_up")));
        assert_eq!(joint_wrench(&k, &g, &j, c(-1e-3)), Err(Error::OutOfRange("build_up")));
        assert_eq!(joint_wrench(&k, &g, &j, c(f64::NAN)), Err(Error::NonFinite("build_up")));
        let far = Vector3::new(c(1.001 * MAX_KINEMATIC), T::zero(), T::zero());
        let off = |grip: GripPoint<T>| joint_wrench(&k, &grip, &j, T::one());
        assert_eq!(off(GripPoint { anchor: far, ..g }), Err(Error::OutOfRange("anchor")));
        let tilted = Unit::new_unchecked(Vector3::new(T::zero(), T::zero(), c(-1.01)));
        assert_eq!(off(GripPoint { normal: tilted, ..g }), Err(Error::OutOfRange("normal")));
        assert_eq!(off(GripPoint { axis: tilted, ..g }), Err(Error::OutOfRange("axis")));
        let q = UnitQuaternion::new_unchecked(Quaternion::new(c(1.01), T::zero(), T::zero(), T::zero()));
        assert_eq!(off(GripPoint { attitude: q, ..g }), Err(Error::OutOfRange("attitude")));
        type Field = fn(&mut JointGains<T>) -> &mut T;
        let fields: [(&str, Field); 6] = [
            ("joint_stiffness", |j| &mut j.stiffness),
            ("joint_damping", |j| &mut j.damping),
            ("joint_torsion_stiffness", |j| &mut j.torsion_stiffness),
            ("joint_torsion_damping", |j| &mut j.torsion_damping),
            ("joint_clamp_stiffness", |j| &mut j.clamp_stiffness),
            ("joint_clamp_damping", |j| &mut j.clamp_damping),
        ];
        for (name, field) in fields {
            for (value, error) in [
                (f64::NAN, Error::NonFinite(name)),
                (-1.0, Error::Negative(name)),
                (1e38, Error::OutOfRange(name)),
            ] {
                let mut bad = j;
                *field(&mut bad) = c(value);
                if value == 1e38 && core::mem::size_of::<T>() == 8 {
                    *field(&mut bad) = c(1e300);
                }
                assert_eq!(joint_wrench(&k, &g, &bad, T::one()), Err(error), "{name} = {value}");
                assert_eq!(bad.validate(), Err(error));
            }
        }
        assert_eq!(g.validate(), Ok(()));
        assert_eq!(j.validate(), Ok(()));
    }
}

/// Whether a refusal names the input it refuses (every law's refusals do).
fn names_an_input(e: Error) -> bool {
    match e {
        Error::NonFinite(n)
        | Error::NonPositive(n)
        | Error::Negative(n)
        | Error::OutOfRange(n)
        | Error::ZeroVector(n) => !n.is_empty(),
        _ => false,
    }
}

/// `n` hostile calls of every law: NaN, ±∞, ±f64::MAX … subnormals mixed with good values,
/// in positions, velocities, coefficients, directions, fractions and steps. Every `Ok` value
/// is finite; every refusal names an input; every law accepts some of the calls.
fn campaign<T: RealField + Copy>(n: usize, seed: u64) {
    let mut rng = SplitMix64::new(seed);
    let perch = Perch::<T>::horizontal_y(c(0.05)).unwrap();
    let direction = |rng: &mut SplitMix64| {
        let v = Vector3::new(c::<T>(rng.mixed(1.0)), c(rng.mixed(1.0)), c(rng.mixed(1.0)));
        if rng.next_u64().is_multiple_of(2) {
            Unit::try_new(v, c(1e-6)).unwrap_or(Vector3::y_axis())
        } else {
            Unit::new_unchecked(v)
        }
    };
    let finite = |v: &[T]| v.iter().all(|x| x.is_finite());
    // Accepted calls per law: closure, contact, normal, wraps, pulse, joint.
    let mut accepted = [0usize; 6];
    // What the joint refused most, for the message when it accepts nothing.
    let mut joint_refusals = std::collections::BTreeMap::<String, usize>::new();
    let mut judge = |law: usize, result: Result<bool, Error>| match result {
        Ok(is_finite) => {
            assert!(is_finite, "law {law}: a non-finite Ok");
            accepted[law] += 1;
        }
        Err(e) => {
            assert!(names_an_input(e), "law {law}: {e:?}");
            if law == 5 {
                *joint_refusals.entry(format!("{e:?}")).or_default() += 1;
            }
        }
    };
    for _ in 0..n {
        let kin = RelativeKinematics {
            perch,
            position: rng.v3(0.1),
            velocity: rng.v3(2.0),
            attitude: UnitQuaternion::new_unchecked(Quaternion::new(
                c(1.0 + 1e-4 * rng.mixed(1.0)),
                c(rng.mixed(0.02)),
                c(rng.mixed(0.02)),
                T::zero(),
            )),
            angular_velocity: rng.v3(5.0),
        };
        let coefficient = |rng: &mut SplitMix64| c::<T>(rng.mixed(1e4).abs());
        let step = closure_step::<T>(
            c(rng.mixed(1.0)),
            c(rng.mixed(100.0)),
            c(rng.mixed(1e-4)),
            c(rng.mixed(2e3)),
            c(rng.mixed(2.0)),
        );
        judge(0, step.map(|(s, rate)| finite(&[s, rate])));
        let force = contact_force(
            &perch,
            &kin.position,
            &kin.velocity,
            coefficient(&mut rng),
            coefficient(&mut rng),
        );
        judge(1, force.map(|f| finite(f.as_slice())));
        let normal = surface_normal(&direction(&mut rng), &kin.position);
        judge(2, normal.map(|n| finite(n.as_slice())));
        let wrapped = wraps(
            &kin,
            &direction(&mut rng),
            c(rng.mixed(0.01)),
            c(rng.mixed(1.0)),
        );
        judge(3, wrapped.map(|_| true));
        judge(
            4,
            release_pulse::<T>(c(rng.mixed(1.0))).map(|p| p.is_finite()),
        );
        let grip = GripPoint {
            anchor: rng.v3(0.1),
            normal: direction(&mut rng),
            axis: direction(&mut rng),
            attitude: kin.attitude,
        };
        let gains = JointGains {
            stiffness: coefficient(&mut rng),
            damping: coefficient(&mut rng),
            torsion_stiffness: coefficient(&mut rng),
            torsion_damping: coefficient(&mut rng),
            clamp_stiffness: coefficient(&mut rng),
            clamp_damping: coefficient(&mut rng),
        };
        // The joint takes the most inputs: with every kinematic field hostile at once it would
        // almost never see valid ones (in f32 not once in 1e5). One hostile kinematic field
        // per call instead, the others good.
        let good = |rng: &mut SplitMix64, scale: f64| {
            Vector3::new(
                c::<T>(scale * rng.symmetric()),
                c(scale * rng.symmetric()),
                c(scale * rng.symmetric()),
            )
        };
        let mut joint_kin = RelativeKinematics {
            perch,
            position: good(&mut rng, 0.05),
            velocity: good(&mut rng, 1.0),
            attitude: UnitQuaternion::identity(),
            angular_velocity: good(&mut rng, 2.0),
        };
        match rng.next_u64() % 4 {
            0 => joint_kin.position = kin.position,
            1 => joint_kin.velocity = kin.velocity,
            2 => joint_kin.attitude = kin.attitude,
            _ => joint_kin.angular_velocity = kin.angular_velocity,
        }
        let wrench = joint_wrench(&joint_kin, &grip, &gains, c(rng.mixed(1.0)));
        judge(5, wrench.map(|w| w.is_finite()));
    }
    assert!(
        accepted.iter().all(|&a| a > 0),
        "accepted per law: {accepted:?}; the joint's refusals: {joint_refusals:?}"
    );
}

test_support::hostile_campaign!(hostile_inputs_never_give_a_non_finite_value, campaign,
    quick: 100_000, seeds: [41, 41, 4141, 4142],
    run: "1e6 calls per law and scalar: cargo test --release -p perch-model --test perch_model law_ranges -- --ignored");
