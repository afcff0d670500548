//! The mechanism: closure timing, state machine, bad input (impact, joint, escape and frames:
//! `mechanism_loads.rs`).

use crate::common::{W, below, c, close_on, f, first_passage, step_response};
use nalgebra::{RealField, UnitQuaternion, Vector3};
use perch_model::{
    Error, GripCapacity, MAX_STEP, MIN_RESTITUTION, Mechanism, MechanismCommand, MechanismParams,
    PAPER_D_MIN, Perch, PinchCapstan, RelativeKinematics, SplitLogNormal, State,
};
use proptest::prelude::*;
use test_support::edited;

/// The pinch × capstan β of the paper's calibration.
const BETA: f64 = 0.8 * core::f64::consts::PI;

/// Restitution of the no-tension Kelvin–Voigt contact at damping ratio ζ < 1 (closed form).
fn kelvin_voigt_restitution(zeta: f64) -> f64 {
    let wd = (1.0 - zeta * zeta).sqrt();
    let phi = (2.0 * zeta * wd).atan2(2.0 * zeta * zeta - 1.0);
    -(-zeta * phi / wd).exp() * (phi.cos() - zeta / wd * phi.sin())
}

/// A mechanism driven into `target` by legal commands and steps: each state is one legal
/// move (a command, or steps on a perch until the state is reached) from an earlier one.
fn reach<T: RealField + Copy>(target: State) -> Mechanism<T> {
    let grip = below::<T>(0.05, 0.005);
    let far = below::<T>(0.05, 1.0);
    let mut yank = grip;
    yank.position.z -= c::<T>(0.05); // 250 N of spring
    let run = |from: State, k: &RelativeKinematics<T>| {
        let mut m = reach::<T>(from);
        for _ in 0..5000 {
            if m.state() == target {
                return m;
            }
            m.step(c(1e-3), k).unwrap();
        }
        panic!("did not reach {target:?}, stuck in {:?}", m.state());
    };
    let command = |from: State, command: fn(&mut Mechanism<T>) -> Result<(), Error>| {
        let mut m = reach::<T>(from);
        command(&mut m).unwrap();
        m
    };
    let m = match target {
        State::Armed => Mechanism::paper(),
        State::Triggered => command(State::Armed, Mechanism::trigger),
        State::Closing | State::Gripped => run(State::Triggered, &grip),
        State::FreeClosed => run(State::Triggered, &far),
        State::Tensioning => command(State::FreeClosed, Mechanism::tension),
        State::Slipped => run(State::Gripped, &yank),
        State::Opening => command(State::Gripped, Mechanism::escape),
        State::Released => run(State::Opening, &grip),
    };
    assert_eq!(m.state(), target);
    m
}

/// Consistency of the observable state.
fn invariants<T: RealField + Copy, C: GripCapacity<T>>(m: &Mechanism<T, C>) {
    let s = f(m.closure_fraction());
    assert!((0.0..=1.0).contains(&s), "closure fraction {s}");
    let cap = f(m.capacity_now());
    assert!(cap.is_finite() && cap >= 0.0);
    assert!(f(m.load()).is_finite() && f(m.load()) >= 0.0);
    assert!(f(m.time_in_state()).is_finite() && f(m.time_in_state()) >= 0.0);
    match m.state() {
        State::Armed | State::Released => assert_eq!(s, 0.0),
        State::FreeClosed | State::Slipped => assert_eq!(s, 1.0),
        State::Gripped => {
            assert!(m.is_holding());
            assert!(m.grip_diameter().is_some());
            assert!(m.closure_time().is_some());
        }
        _ => {}
    }
    if m.is_holding() {
        assert!(matches!(m.state(), State::Gripped | State::Opening));
    } else {
        assert_eq!(cap, 0.0);
    }
    if let Some(t) = m.closure_time() {
        assert!(f(t) > 0.0 && f(t) < 0.5);
    }
}

for_f32_f64! {
    use num_traits::{One, Zero};
    // ------------------------------------------------------------------ closure timing

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]

        /// Contact (trigger latency included) within 100 ms for every diameter in 35-85 mm and
        /// every parameter in the spec's ranges; it matches the closed-form step response.
        #[test]
        fn closure_under_100_ms_across_ranges(
            d_mm in 35.0f64..85.0,
            latency in 0.010f64..0.040,
            wn in 60.0f64..120.0,
            zeta in 0.4f64..0.7,
            d0 in 0.029f64..0.032,
            gap in 0.0f64..0.03,
            dt in prop::sample::select(vec![2.5e-4, 5e-4, 1e-3, 2e-3]),
        ) {
            let p = edited(MechanismParams::paper_mechanism(), |p| { p.trigger_latency = latency; p.closure_natural_frequency = wn; p.closure_damping = zeta; p.coil_diameter = d0; });
            // The paper's calibration has its own d₀: refused for another coil diameter.
            if (d0 / PinchCapstan::<f64>::paper().coil_diameter() - 1.0).abs() > 1e-6 {
                prop_assert_eq!(
                    Mechanism::<T>::new(&p, PinchCapstan::paper()).err(),
                    Some(Error::Mismatch("coil_diameter"))
                );
            }
            let model = PinchCapstan::with_coil_diameter(BETA, d0, PAPER_D_MIN, W).unwrap();
            let mut m = Mechanism::<T>::new(&p, model).unwrap();
            let d = d_mm * 1e-3;
            close_on(&mut m, &below::<T>(d, gap), dt);
            prop_assert_eq!(m.state(), State::Gripped);
            // Grip consistency: a perch the strips close on is one the model can hold.
            prop_assert!(f(m.capacity(c(d))) > 0.0, "gripped {d} m with zero capacity");
            let tc = f(m.closure_time().unwrap());
            prop_assert!(tc < 0.1, "closure {tc} s");
            let expect = latency + first_passage(d0 / d, wn, zeta);
            prop_assert!((tc - expect).abs() < 1e-4, "closure {tc} vs closed form {expect}");
            prop_assert!((f(m.closure_fraction()) - d0 / d).abs() < 1e-5);
        }

        /// Just above the natural coil diameter (where a capacity model with another d₀ would give
        /// zero), the strips grip and the pinch builds a positive capacity, for any d₀.
        #[test]
        fn grip_is_consistent_just_above_the_coil_diameter(
            d0 in 0.029f64..0.032,
            over in 0.0005f64..0.005,
        ) {
            let p = MechanismParams { coil_diameter: d0, ..MechanismParams::paper_mechanism() };
            let model = PinchCapstan::with_coil_diameter(BETA, d0, PAPER_D_MIN, W).unwrap();
            let mut m = Mechanism::<T>::new(&p, model).unwrap();
            let d = d0 + over;
            close_on(&mut m, &below::<T>(d, 0.005), 1e-3);
            prop_assert_eq!(m.state(), State::Gripped);
            for _ in 0..100 {
                m.step(c(1e-3), &below::<T>(d, 0.005)).unwrap();
            }
            prop_assert_eq!(m.state(), State::Gripped);
            prop_assert!(f(m.capacity_now()) > 0.0, "{d} m gripped with capacity {}", f(m.capacity_now()));
        }

        /// At the defaults the pinch has built (full capacity) within 100 ms of the trigger too.
        #[test]
        fn full_grip_under_100_ms_at_defaults(d_mm in 35.0f64..85.0) {
            let mut m = Mechanism::<T>::paper();
            let kin = below::<T>(d_mm * 1e-3, 0.01);
            m.trigger().unwrap();
            for _ in 0..100 {
                m.step(c(1e-3), &kin).unwrap();
            }
            prop_assert_eq!(m.state(), State::Gripped);
            let full = f(m.capacity(c(d_mm * 1e-3)));
            prop_assert!((f(m.capacity_now()) - full).abs() <= 1e-6 * full);
        }
    }

    #[test]
    fn first_contact_in_the_spec_window() {
        // Spec: first contact 38-51 ms after the command across 35-85 mm.
        for d_mm in [35.0, 40.0, 50.0, 60.0, 70.0, 85.0] {
            let mut m = Mechanism::<T>::paper();
            close_on(&mut m, &below::<T>(d_mm * 1e-3, 0.01), 1e-3);
            let tc = f(m.closure_time().unwrap());
            assert!((0.0375..0.0515).contains(&tc), "{d_mm} mm: {tc} s");
        }
        // Golden value at 50 mm (closed form 43.98 ms).
        let mut m = Mechanism::<T>::paper();
        close_on(&mut m, &below::<T>(0.05, 0.01), 1e-3);
        let expect = 0.025 + first_passage(0.030_951_842_935 / 0.05, 80.0, 0.5);
        assert!((f(m.closure_time().unwrap()) - expect).abs() < 2e-5);
        assert!((expect - 0.043_98).abs() < 1e-4);
    }

    #[test]
    fn closure_does_not_depend_on_the_step_size() {
        let kin = below::<T>(0.06, 0.01);
        let mut times = Vec::new();
        for dt in [1e-4, 1e-3, 7e-3, 0.2] {
            let mut m = Mechanism::<T>::paper();
            close_on(&mut m, &kin, dt);
            times.push(f(m.closure_time().unwrap()));
        }
        for t in &times {
            assert!((t - times[0]).abs() < 2e-5, "{times:?}");
        }
    }

    #[test]
    fn closure_fraction_follows_the_step_response() {
        let mut m = Mechanism::<T>::paper();
        let far = below::<T>(0.05, 1.0);
        m.trigger().unwrap();
        m.step(c(0.025), &far).unwrap();
        assert_eq!(m.state(), State::Closing);
        let mut t = 0.0;
        for _ in 0..15 {
            m.step(c(1e-3), &far).unwrap();
            t += 1e-3;
            let s = step_response(t, 80.0, 0.5);
            assert!((f(m.closure_fraction()) - s).abs() < 1e-4, "t {t}");
        }
    }

    // ------------------------------------------------------------------ misses

    #[test]
    fn nothing_to_grip_closes_free() {
        // Out of reach below, above the mount, a thin perch, a misaligned bar.
        let mut yawed = below::<T>(0.05, 0.01);
        yawed.attitude = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), c(1.2));
        let mut above = below::<T>(0.05, 0.01);
        above.position = -above.position;
        for kin in [below::<T>(0.05, 0.05), above, below::<T>(0.03, 0.0), yawed] {
            let mut m = Mechanism::<T>::paper();
            close_on(&mut m, &kin, 1e-3);
            assert_eq!(m.state(), State::FreeClosed);
            assert_eq!(m.closure_time(), None);
            assert_eq!(f(m.closure_fraction()), 1.0);
            assert!(!m.is_holding());
            invariants(&m);
        }
        // Within the misalignment (yaw 0.5 rad < pi/4) it still grips.
        let mut m = Mechanism::<T>::paper();
        let mut kin = below::<T>(0.05, 0.01);
        kin.attitude = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), c(0.5));
        close_on(&mut m, &kin, 1e-3);
        assert_eq!(m.state(), State::Gripped);
    }

    // ------------------------------------------------------------------ the state machine

    #[test]
    fn every_command_in_every_state() {
        for state in State::ALL {
            for command in MechanismCommand::ALL {
                let mut m = reach::<T>(state);
                let before = m.clone();
                let r = m.command(command);
                if command.is_legal_in(state) {
                    assert_eq!(r, Ok(()));
                    let expect = match command {
                        MechanismCommand::Trigger => State::Triggered,
                        MechanismCommand::Escape => State::Opening,
                        MechanismCommand::Tension => State::Tensioning,
                        MechanismCommand::Arm => State::Armed,
                    };
                    assert_eq!(m.state(), expect);
                } else {
                    assert_eq!(r, Err(Error::IllegalCommand { command, state }));
                    assert_eq!(m, before);
                }
                invariants(&m);
            }
        }
        // The spec's table, spelled out.
        let legal: Vec<(MechanismCommand, State)> = MechanismCommand::ALL
            .iter()
            .flat_map(|&cmd| State::ALL.iter().map(move |&s| (cmd, s)))
            .filter(|(cmd, s)| cmd.is_legal_in(*s))
            .collect();
        assert_eq!(
            legal,
            vec![
                (MechanismCommand::Trigger, State::Armed),
                (MechanismCommand::Escape, State::Gripped),
                (MechanismCommand::Tension, State::FreeClosed),
                (MechanismCommand::Tension, State::Slipped),
                (MechanismCommand::Arm, State::Released),
            ]
        );
    }

    #[test]
    fn full_cycle_tension_arm_trigger() {
        let mut m = reach::<T>(State::FreeClosed);
        m.tension().unwrap();
        let far = below::<T>(0.05, 1.0);
        let mut t = 0.0;
        while m.state() == State::Tensioning {
            m.step(c(1e-3), &far).unwrap();
            t += 1e-3;
            invariants(&m);
        }
        assert_eq!(m.state(), State::Armed);
        assert!((t - 0.03 / (std::f64::consts::PI * 0.0045)).abs() < 1.5e-3, "{t}");
        m.trigger().unwrap();
        assert_eq!(m.state(), State::Triggered);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Random commands, steps, bad steps and random poses: never a panic, never an
        /// inconsistent state; refused commands and failed steps change nothing.
        #[test]
        fn random_sequences_stay_defined(
            ops in prop::collection::vec(
                (0u8..10, 0usize..4, -0.06f64..0.06, -0.12f64..0.0, -1.0f64..1.0, 0usize..12, -0.6f64..0.6),
                1..120,
            ),
            pick_model in any::<bool>(),
        ) {
            fn run<C: GripCapacity<T> + Clone + PartialEq + core::fmt::Debug>(
                mut m: Mechanism<T, C>,
                ops: &[(u8, usize, f64, f64, f64, usize, f64)],
            ) -> Result<(), TestCaseError> {
                for &(op, cmd, x, z, v, bad, yaw) in ops {
                    let before = m.clone();
                    if op < 3 {
                        let command = MechanismCommand::ALL[cmd];
                        match m.command(command) {
                            Ok(()) => prop_assert!(command.is_legal_in(before.state())),
                            Err(e) => {
                                prop_assert_eq!(e, Error::IllegalCommand { command, state: before.state() });
                                prop_assert_eq!(&m, &before);
                            }
                        }
                    } else {
                        let mut kin = below::<T>(0.05, 0.0);
                        kin.position = Vector3::new(c(x), c(0.01 * v), c(z));
                        kin.velocity = Vector3::new(c(0.3 * v), T::zero(), c(-v));
                        kin.attitude = UnitQuaternion::from_euler_angles(c(0.2 * v), T::zero(), c(yaw));
                        kin.angular_velocity = Vector3::new(c(v), c(-v), T::zero());
                        let mut dt: f64 = if op == 9 { 0.05 } else { 1e-3 * (1.0 + v.abs()) };
                        let poison = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e30];
                        match bad {
                            0 => dt = 0.0,
                            1 => dt = -1e-3,
                            2 => dt = poison[cmd],
                            3 => dt = 2.0 * MAX_STEP,
                            4 => kin.position.x = c(poison[cmd]),
                            5 => kin.velocity.z = c(poison[cmd]),
                            6 => kin.angular_velocity.y = c(poison[cmd]),
                            _ => {}
                        }
                        match m.step(c(dt), &kin) {
                            Ok(w) => prop_assert!(w.is_finite()),
                            Err(e) => {
                                prop_assert!(matches!(e, Error::NonFinite(_) | Error::NonPositive(_) | Error::OutOfRange(_)));
                                prop_assert_eq!(&m, &before);
                            }
                        }
                    }
                    invariants(&m);
                }
                Ok(())
            }
            if pick_model {
                run(Mechanism::<T>::paper(), &ops)?;
            } else {
                let m = Mechanism::<T, SplitLogNormal<T>>::new(
                    &MechanismParams::paper_mechanism(), SplitLogNormal::paper_fit()).unwrap();
                run(m, &ops)?;
            }
        }
    }

    // ------------------------------------------------------------------ bad input

    #[test]
    fn bad_input_is_refused_and_changes_nothing() {
        let mut m = reach::<T>(State::Closing);
        let kin = below::<T>(0.05, 0.01);
        let before = m.clone();
        assert_eq!(m.step(T::zero(), &kin), Err(Error::NonPositive("dt")));
        assert_eq!(m.step(c(-1e-3), &kin), Err(Error::NonPositive("dt")));
        assert_eq!(m.step(c(f64::NAN), &kin), Err(Error::NonFinite("dt")));
        assert_eq!(m.step(c(f64::INFINITY), &kin), Err(Error::NonFinite("dt")));
        assert_eq!(m.step(c(1.5), &kin), Err(Error::OutOfRange("dt")));
        let mut k = kin;
        k.position.y = c(f64::NAN);
        assert_eq!(m.step(c(1e-3), &k), Err(Error::NonFinite("position")));
        let mut k = kin;
        k.position.x = c(2.0 * perch_model::MAX_KINEMATIC);
        assert_eq!(m.step(c(1e-3), &k), Err(Error::OutOfRange("position")));
        let mut k = kin;
        k.velocity.x = c(f64::NEG_INFINITY);
        assert_eq!(m.step(c(1e-3), &k), Err(Error::NonFinite("velocity")));
        let mut k = kin;
        k.attitude = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(c(f64::NAN), T::zero(), T::zero(), T::zero()));
        assert_eq!(m.step(c(1e-3), &k), Err(Error::NonFinite("attitude")));
        assert_eq!(m.wrench(&k), Err(Error::NonFinite("attitude")));
        let mut k = kin;
        k.angular_velocity.z = c(f64::INFINITY);
        assert_eq!(m.step(c(1e-3), &k), Err(Error::NonFinite("angular_velocity")));
        assert_eq!(m, before);

        assert_eq!(Perch::<T>::new(T::zero(), Vector3::y()), Err(Error::NonPositive("diameter")));
        assert_eq!(Perch::<T>::new(c(-0.05), Vector3::y()), Err(Error::NonPositive("diameter")));
        assert_eq!(Perch::<T>::new(c(f64::NAN), Vector3::y()), Err(Error::NonFinite("diameter")));
        assert_eq!(Perch::<T>::new(c(0.05), Vector3::zeros()), Err(Error::ZeroVector("perch_axis")));
        assert_eq!(
            Perch::<T>::new(c(0.05), Vector3::new(c(f64::NAN), T::one(), T::zero())),
            Err(Error::NonFinite("perch_axis"))
        );
        let p = Perch::<T>::new(c(0.05), Vector3::new(T::zero(), c(3.0), T::zero())).unwrap();
        assert!((f(p.axis().norm()) - 1.0).abs() < 1e-6);
        // An axis whose squares overflow `T` is a direction too, and its unit vector is right.
        let huge = T::max_value().unwrap() / c(4.0);
        let p = Perch::<T>::new(c(0.05), Vector3::new(huge, -huge, T::zero())).unwrap();
        let half = core::f64::consts::FRAC_1_SQRT_2;
        assert!((f(p.axis().x) - half).abs() < 1e-6 && (f(p.axis().y) + half).abs() < 1e-6);
        assert_eq!(
            Perch::<T>::new(c(0.05), Vector3::new(c(1e-7), T::zero(), T::zero())),
            Err(Error::ZeroVector("perch_axis"))
        );
        // The length compared with 1e-6 is the axis's norm, not its largest component.
        assert!(Perch::<T>::new(c(0.05), Vector3::new(c(8e-7), c(8e-7), T::zero())).is_ok());
    }

    #[test]
    fn bad_parameters_are_refused() {
        let base = MechanismParams::paper_mechanism();
        let cases: Vec<(MechanismParams, Error)> = vec![
            (MechanismParams { drone_mass: 0.0, ..base }, Error::NonPositive("drone_mass")),
            (MechanismParams { drone_mass: f64::NAN, ..base }, Error::NonFinite("drone_mass")),
            (MechanismParams { trigger_latency: -0.01, ..base }, Error::Negative("trigger_latency")),
            (MechanismParams { closure_damping: 1.0, ..base }, Error::OutOfRange("closure_damping")),
            (MechanismParams { closure_natural_frequency: -80.0, ..base }, Error::NonPositive("closure_natural_frequency")),
            (MechanismParams { coil_diameter: 0.0, ..base }, Error::NonPositive("coil_diameter")),
            (MechanismParams { restitution: 1.2, ..base }, Error::OutOfRange("restitution")),
            (MechanismParams { strip_asymmetry: 1.5, ..base }, Error::OutOfRange("strip_asymmetry")),
            (MechanismParams { strip_hinge_axis: [0.0; 3], ..base }, Error::ZeroVector("strip_hinge_axis")),
            (MechanismParams { mount_point: [0.0, f64::INFINITY, 0.0], ..base }, Error::NonFinite("mount_point")),
            (MechanismParams { max_misalignment: 2.0, ..base }, Error::OutOfRange("max_misalignment")),
            (MechanismParams { joint_damping: -1.0, ..base }, Error::Negative("joint_damping")),
            (MechanismParams { reel_speed: 0.0, ..base }, Error::NonPositive("reel_speed")),
            (MechanismParams { take_up: f64::INFINITY, ..base }, Error::NonFinite("take_up")),
        ];
        for (p, e) in cases {
            assert_eq!(Mechanism::<T>::new(&p, PinchCapstan::paper()).err(), Some(e));
        }
        assert!(Mechanism::<T>::new(&base, PinchCapstan::paper()).is_ok());
        assert_eq!(MechanismParams::default(), base);
        // The capacity model's natural diameter must be the parameters' coil diameter.
        let narrow = MechanismParams { coil_diameter: 0.029, ..base };
        assert_eq!(
            Mechanism::<T>::new(&narrow, PinchCapstan::paper()).err(),
            Some(Error::Mismatch("coil_diameter"))
        );
        let model = PinchCapstan::with_coil_diameter(BETA, 0.029, PAPER_D_MIN, W).unwrap();
        let mut m = Mechanism::<T>::new(&narrow, model).unwrap();
        // A 30 mm perch, 1 mm above this d₀: gripped, and held.
        close_on(&mut m, &below::<T>(0.030, 0.005), 1e-3);
        assert_eq!(m.state(), State::Gripped);
        assert!(f(m.capacity(c(0.030))) > 0.0);
        // A model without a natural diameter (a fitted shape) is not checked.
        assert!(Mechanism::<T, SplitLogNormal<T>>::new(&narrow, SplitLogNormal::paper_fit()).is_ok());
        assert_eq!(
            PinchCapstan::<T>::with_coil_diameter(BETA, 0.036, PAPER_D_MIN, W).err(),
            Some(Error::OutOfRange("d_lo"))
        );
    }

    /// The contact model delivers restitutions above e⁻² only; at and below the bound the
    /// parameter is refused, just above it the solved damping gives the requested value.
    #[test]
    fn restitution_is_refused_where_the_contact_cannot_deliver_it() {
        let base = MechanismParams::paper_mechanism();
        assert!(MIN_RESTITUTION > (-2.0f64).exp() && MIN_RESTITUTION < (-2.0f64).exp() + 1e-4);
        for e in [0.05, 0.1, (-2.0f64).exp(), 0.1353, MIN_RESTITUTION] {
            let p = MechanismParams { restitution: e, ..base };
            assert_eq!(p.validate(), Err(Error::OutOfRange("restitution")), "{e}");
            assert_eq!(Mechanism::<T>::new(&p, PinchCapstan::paper()).err(), Some(Error::OutOfRange("restitution")));
        }
        for e in [MIN_RESTITUTION + 1e-4, 0.14, 0.25, 0.9] {
            let p = MechanismParams { restitution: e, ..base };
            let m = Mechanism::<T>::new(&p, PinchCapstan::paper()).unwrap();
            let zeta = f(m.contact_damping()) / (2.0 * (p.contact_stiffness * p.drone_mass).sqrt());
            assert!(zeta < 1.0);
            let delivered = kelvin_voigt_restitution(zeta);
            let tol = if core::mem::size_of::<T>() == 4 { 2e-5 } else { 1e-9 };
            assert!((delivered - e).abs() < tol, "asked {e}, delivered {delivered} (ζ = {zeta})");
        }
    }
}
