//! Hostile kinematics: finite absurd values (a non-unit attitude, an absurd perch) and the
//! seeded campaign of `Mechanism::step` / `wrench`. `cargo test --release -p
//! perch-model --test perch_model hostile_kinematics` runs 1e5 hostile kinematics per scalar; `-- --ignored` runs 1e6.

use nalgebra::{Quaternion, RealField, UnitQuaternion, Vector3, convert};
use test_support::SplitMix64;
use test_support::edited;

use crate::common::{MixedVector, below, close_on};
use perch_model::{
    Error, Mechanism, MechanismParams, Perch, PinchCapstan, RelativeKinematics, State,
};

/// A perch of 1e305 m and a finite non-unit attitude are refused.
#[test]
fn an_absurd_perch_and_a_non_unit_attitude_are_refused() {
    assert_eq!(
        Perch::<f64>::horizontal_y(1e305).err(),
        Some(Error::OutOfRange("diameter"))
    );
    let mech = Mechanism::<f64>::paper();
    let perch = Perch::horizontal_y(0.05).unwrap();
    let bad = UnitQuaternion::new_unchecked(Quaternion::new(1.0, 1e200, 0.0, 0.0));
    let kin = RelativeKinematics {
        perch,
        position: Vector3::new(0.0, 0.0, -0.03),
        velocity: Vector3::zeros(),
        attitude: bad,
        angular_velocity: Vector3::zeros(),
    };
    assert_eq!(kin.validate(), Err(Error::OutOfRange("attitude")));
    assert_eq!(mech.wrench(&kin).err(), Some(Error::OutOfRange("attitude")));
}

/// Constructors refuse what they cannot represent, in T.
#[test]
fn mechanism_constructors_refuse_what_the_float_type_cannot_hold() {
    let p = MechanismParams::paper_mechanism();
    let stiff = edited(p, |p| p.contact_stiffness = 1e39);
    assert_eq!(
        Mechanism::<f32>::new(&stiff, PinchCapstan::paper()).err(),
        Some(Error::OutOfRange("contact_stiffness"))
    );
    let fast = edited(p, |p| p.closure_natural_frequency = 1e300);
    assert_eq!(
        Mechanism::<f64>::new(&fast, PinchCapstan::paper()).err(),
        Some(Error::OutOfRange("closure_natural_frequency"))
    );
    assert!(Mechanism::<f32>::new(&p, PinchCapstan::paper()).is_ok());
}

/// Hostile kinematics and time steps through trigger–grip–escape cycles: every `Ok` wrench
/// is finite, `load()` is finite, the cycles grip, and the mechanism still grips afterwards.
fn campaign<T: RealField + Copy>(inputs: usize, seed: u64) {
    let mut rng = SplitMix64::new(seed);
    let (mut stepped, mut gripped) = (0, 0);
    let mut mech = Mechanism::<T>::paper();
    let perch = Perch::horizontal_y(convert::<f64, T>(0.05)).unwrap();
    let at = Vector3::new(T::zero(), T::zero(), convert::<f64, T>(-0.035));
    for k in 0..inputs {
        if k.is_multiple_of(500) {
            let _ = mech.trigger();
            let _ = mech.escape();
            let _ = mech.tension();
            let _ = mech.arm();
        }
        let q = UnitQuaternion::new_unchecked(Quaternion::new(
            convert(1.0 + 1e-4 * rng.mixed(1.0)),
            convert(rng.mixed(0.01)),
            convert(0.0),
            convert(0.0),
        ));
        let kin = RelativeKinematics {
            perch,
            position: if rng.next_u64().is_multiple_of(2) {
                at
            } else {
                rng.v3(0.1)
            },
            velocity: rng.v3(1.0),
            attitude: q,
            angular_velocity: rng.v3(1.0),
        };
        let dt: T = convert(if rng.next_u64().is_multiple_of(4) {
            rng.mixed(1e-3)
        } else {
            1e-3
        });
        if let Ok(w) = mech.step(dt, &kin) {
            assert!(w.is_finite(), "{w:?} for {kin:?}");
            stepped += 1;
        }
        gripped += usize::from(mech.state() == State::Gripped);
        assert!(mech.load().is_finite() && mech.capacity_now().is_finite());
    }
    // Most hostile kinematics are refused (each field is hostile with its own odds): a few
    // per cent of the steps are taken, and the cycles reach `Gripped`.
    assert!(
        stepped > inputs / 100 && gripped > 0,
        "{stepped} steps, {gripped} gripped"
    );
    // Back to `Armed` through the legal commands on clean kinematics, then a clean grip.
    let clean = below::<T>(0.05, 0.01);
    for _ in 0..20_000 {
        match mech.state() {
            State::Armed => break,
            State::Gripped => mech.escape().unwrap(),
            State::FreeClosed | State::Slipped => mech.tension().unwrap(),
            State::Released => mech.arm().unwrap(),
            _ => {}
        }
        mech.step(convert(1e-3), &clean).unwrap();
    }
    assert_eq!(mech.state(), State::Armed);
    close_on(&mut mech, &clean, 1e-3);
    assert_eq!(mech.state(), State::Gripped);
}

test_support::hostile_campaign!(campaign_mechanism, campaign, quick: 100_000,
    seeds: [77, 77, 7777, 7778],
    run: "1e6 hostile inputs: cargo test --release -p perch-model --test perch_model hostile_kinematics -- --ignored");
