//! The Hunt–Crossley contact: no force step at touch, its calibration (peak and restitution),
//! the closed-form restitution, friction and the spin couple, and its input ranges.

use crate::common::{self, MixedVector};
use nalgebra::{UnitQuaternion, Vector3};
use perch_model::contact::{ContactGains, hunt_crossley_force, hunt_crossley_wrench};
use perch_model::{ContactExponent, Error, HuntCrossley, MAX_KINEMATIC, Perch, RelativeKinematics};
use test_support::SplitMix64;
use test_support::edited;

/// The restitution of Hunt–Crossley in closed form: `z(1 + e) = ln((1 + z)/(1 − z e))` with
/// `z = α v₀`, for any exponent (from `v dv/(1 + z v) = −xⁿ dx` integrated over the impact),
/// solved by bisection.
fn closed_form_restitution(z: f64) -> f64 {
    let g = |e: f64| ((1.0 + z) / (1.0 - z * e)).ln() - z * (1.0 + e);
    let (mut lo, mut hi) = (1e-12, (1.0 / z).min(1.0) - 1e-12);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) < 0.0 { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

#[test]
fn the_calibration_reaches_its_peak_and_restitution() {
    for exponent in [ContactExponent::Linear, ContactExponent::Hertz] {
        for (v0, e, peak) in [
            (0.3, 0.25, 67.5),
            (0.3, 0.25, 50.0),
            (0.5, 0.6, 85.0),
            (0.1, 0.1, 20.0),
        ] {
            let hc = HuntCrossley::calibrated(exponent, 2.7, v0, e, peak).unwrap();
            let touch = hc.impact(2.7, v0).unwrap();
            assert!(
                (touch.peak_force - peak).abs() < 1e-6 * peak,
                "{exponent:?} {touch:?}"
            );
            assert!(
                (touch.restitution - e).abs() < 1e-6,
                "{exponent:?} {touch:?}"
            );
            assert!(
                (hc.damping_factor * v0 * (1.0 + e)
                    - ((1.0 + hc.damping_factor * v0) / (1.0 - hc.damping_factor * v0 * e)).ln())
                .abs()
                    < 1e-4
            );
            assert_eq!(hc.exponent, exponent);
            assert_eq!((hc.friction_speed, hc.spin_radius), (0.05, 0.005));
        }
    }
}

#[test]
fn the_paper_contact_is_the_calibration_of_the_spec_touch() {
    let hc = HuntCrossley::calibrated(ContactExponent::Linear, 2.7, 0.3, 0.25, 67.5).unwrap();
    let paper = HuntCrossley::paper();
    assert!(
        (paper.stiffness - hc.stiffness).abs() < 1e-6 * hc.stiffness,
        "{hc:?}"
    );
    assert!((paper.damping_factor - hc.damping_factor).abs() < 1e-6 * hc.damping_factor);
    let touch = paper.impact(2.7, 0.3).unwrap();
    assert!((touch.peak_force - 67.5).abs() < 1e-3);
    assert!((touch.restitution - 0.25).abs() < 1e-6);
    assert!(touch.duration > 0.05 && touch.duration < 0.07, "{touch:?}");
}

#[test]
fn the_simulated_restitution_is_the_closed_form_for_either_exponent() {
    for z in [0.1, 1.0, 3.84, 10.0, 50.0] {
        let want = closed_form_restitution(z);
        for exponent in [ContactExponent::Linear, ContactExponent::Hertz] {
            let hc = HuntCrossley {
                damping_factor: z / 0.4,
                exponent,
                ..HuntCrossley::paper()
            };
            let e = hc.impact(1.3, 0.4).unwrap().restitution;
            assert!(
                (e - want).abs() < 1e-5,
                "z = {z}, {exponent:?}: {e} vs {want}"
            );
        }
    }
}

#[test]
fn the_impact_scales_with_mass_speed_and_stiffness() {
    // Undamped linear contact: a half sine of peak v₀√(km) lasting π√(m/k); Hertz: the peak
    // from energy, k x^{5/2}·2/5 = m v₀²/2.
    let linear = edited(HuntCrossley::paper(), |p| {
        p.damping_factor = 0.0;
        p.stiffness = 2e4;
    });
    let t = linear.impact(2.0, 0.5).unwrap();
    assert!(
        (t.peak_force - 0.5 * (2e4f64 * 2.0).sqrt()).abs() < 1e-3,
        "{t:?}"
    );
    assert!(
        (t.duration - std::f64::consts::PI * (2.0f64 / 2e4).sqrt()).abs() < 1e-5,
        "{t:?}"
    );
    assert!((t.restitution - 1.0).abs() < 1e-6);
    let hertz = edited(linear, |p| p.exponent = ContactExponent::Hertz);
    let t = hertz.impact(2.0, 0.5).unwrap();
    let x = (2.0f64 * 0.25 / 2.0 * 2.5 / 2e4).powf(0.4);
    assert!(
        (t.peak_force - 2e4 * x.powf(1.5)).abs() < 1e-4 * t.peak_force,
        "{t:?}"
    );
}

#[test]
fn the_spec_formula_gives_hunt_and_crossleys_damping() {
    let hc = HuntCrossley::from_restitution(1e4, ContactExponent::Hertz, 0.4, 0.5).unwrap();
    assert_eq!(hc.damping_factor, 3.0 * (1.0 - 0.4) / (2.0 * 0.5));
    assert_eq!(hc.stiffness, 1e4);
    assert_eq!(hc.exponent, ContactExponent::Hertz);
    // An approximation for e near 1: it delivers more restitution than asked at e = 0.25.
    let spec = HuntCrossley::from_restitution(1e4, ContactExponent::Linear, 0.25, 0.3).unwrap();
    let e = spec.impact(2.7, 0.3).unwrap().restitution;
    assert!(e > 0.5 && e < 0.6, "{e}");
    assert_eq!(
        HuntCrossley::from_restitution(1e4, ContactExponent::Linear, 0.25, 0.0).err(),
        Some(Error::NonPositive("touch_speed"))
    );
    assert_eq!(
        HuntCrossley::from_restitution(1e4, ContactExponent::Linear, 0.99, 0.3).err(),
        Some(Error::OutOfRange("restitution"))
    );
    assert_eq!(
        HuntCrossley::from_restitution(f64::NAN, ContactExponent::Linear, 0.5, 0.3).err(),
        Some(Error::NonFinite("contact_stiffness"))
    );
}

#[test]
fn contact_parameters_are_refused_by_name() {
    let good = HuntCrossley::paper();
    assert_eq!(good.validate(), Ok(()));
    type Edit = fn(&mut HuntCrossley, f64);
    let fields: [(Edit, &str, f64, f64); 4] = [
        (|h, v| h.stiffness = v, "contact_stiffness", 1e-300, 1e12),
        (|h, v| h.damping_factor = v, "damping_factor", 0.0, 1e3),
        (|h, v| h.friction_speed = v, "friction_speed", 1e-6, 10.0),
        (|h, v| h.spin_radius = v, "spin_radius", 0.0, 1.0),
    ];
    let beyond = |_, hi: f64| vec![hi * (1.0 + 1e-12), 1e300, f64::MAX, -1.0];
    let refusal = |name, v: f64| {
        if name == "contact_stiffness" && v < 0.0 {
            Error::NonPositive(name)
        } else {
            Error::OutOfRange(name)
        }
    };
    common::check_field_edges(good, &fields, HuntCrossley::validate, beyond, refusal);
    let mut zero = good;
    zero.stiffness = 0.0;
    assert_eq!(
        zero.validate(),
        Err(Error::NonPositive("contact_stiffness"))
    );
    let lo = edited(good, |p| p.friction_speed = 0.99e-6);
    assert_eq!(lo.validate(), Err(Error::OutOfRange("friction_speed")));
    // The calibration's and the impact's arguments.
    let cal = |m: f64, v: f64, e: f64, p: f64| {
        HuntCrossley::calibrated(ContactExponent::Linear, m, v, e, p).err()
    };
    assert_eq!(cal(0.0, 0.3, 0.25, 67.5), Some(Error::NonPositive("mass")));
    assert_eq!(
        cal(2.7, f64::NAN, 0.25, 67.5),
        Some(Error::NonFinite("touch_speed"))
    );
    assert_eq!(
        cal(2.7, 0.3, 0.04, 67.5),
        Some(Error::OutOfRange("restitution"))
    );
    assert_eq!(
        cal(2.7, 0.3, 0.96, 67.5),
        Some(Error::OutOfRange("restitution"))
    );
    assert_eq!(
        cal(2.7, 0.3, 0.25, -1.0),
        Some(Error::NonPositive("peak_force"))
    );
    assert_eq!(
        cal(2.7, 0.3, 0.25, 1e300),
        Some(Error::OutOfRange("peak_force"))
    );
    assert_eq!(
        cal(1e-300, 0.3, 0.25, 1e6),
        Some(Error::OutOfRange("peak_force"))
    );
    assert!(HuntCrossley::calibrated(ContactExponent::Linear, 2.7, 0.3, 0.05, 67.5).is_ok());
    assert!(HuntCrossley::calibrated(ContactExponent::Linear, 2.7, 0.3, 0.95, 67.5).is_ok());
    assert_eq!(good.impact(-1.0, 0.3), Err(Error::NonPositive("mass")));
    assert_eq!(
        good.impact(2.7, f64::INFINITY),
        Err(Error::NonFinite("touch_speed"))
    );
    let mut bad = good;
    bad.damping_factor = f64::NAN;
    assert_eq!(
        bad.impact(2.7, 0.3),
        Err(Error::NonFinite("damping_factor"))
    );
}

for_f32_f64! {
    use num_traits::{One, Zero};
    const REL: f64 = crate::common::rel(IS_F32);
    fn gains() -> ContactGains<T> {
        ContactGains {
            stiffness: c(1.1e4),
            exponent: ContactExponent::Linear,
            damping_factor: c(12.8),
            friction: c(0.6),
            friction_speed: c(0.05),
            spin_radius: c(0.005),
        }
    }

    /// The mount point `depth` inside a 50 mm bar along y, from below, moving at `v`.
    fn pressed(depth: f64, v: Vector3<T>, w: Vector3<T>) -> RelativeKinematics<T> {
        RelativeKinematics {
            perch: Perch::horizontal_y(c(0.05)).unwrap(),
            position: Vector3::new(T::zero(), T::zero(), c(-(0.025 - depth))),
            velocity: v,
            attitude: UnitQuaternion::identity(),
            angular_velocity: w,
        }
    }

    #[test]
    fn there_is_no_force_at_touch_whatever_the_rate() {
        for exponent in [ContactExponent::Linear, ContactExponent::Hertz] {
            let g = ContactGains { exponent, ..gains() };
            for rate in [0.0, 0.3, 5.0, -2.0, 1e6] {
                assert_eq!(hunt_crossley_force::<T>(T::zero(), c(rate), &g), Ok(T::zero()));
                assert_eq!(hunt_crossley_force::<T>(c(-1e-3), c(rate), &g), Ok(T::zero()));
            }
            // Just inside, a small force: continuous at δ = 0.
            let f1 = hunt_crossley_force::<T>(c(1e-7), c(0.3), &g).unwrap();
            assert!(f1 > T::zero() && f1 < c(0.01), "{f1}");
        }
        let w = hunt_crossley_wrench(&pressed(0.0, Vector3::new(c(0.2), T::zero(), c(0.3)), Vector3::zeros()), &gains()).unwrap();
        assert_eq!(w.force, Vector3::zeros());
        assert_eq!(w.torque, Vector3::zeros());
    }

    #[test]
    fn the_normal_force_is_the_law() {
        let g = gains();
        let f = |d: f64, r: f64, g: &ContactGains<T>| crate::common::f(hunt_crossley_force::<T>(c(d), c(r), g).unwrap());
        let near = |a: f64, b: f64| assert!((a - b).abs() <= 10.0 * REL * b.abs(), "{a} vs {b}");
        near(f(0.002, 0.3, &g), 1.1e4 * 0.002 * (1.0 + 12.8 * 0.3));
        near(f(0.002, -0.05, &g), 1.1e4 * 0.002 * (1.0 - 12.8 * 0.05));
        let hertz = ContactGains { exponent: ContactExponent::Hertz, ..g };
        near(f(0.004, 0.1, &hertz), 1.1e4 * 0.004f64.powf(1.5) * (1.0 + 1.28));
        // It never pulls: leaving faster than 1/α.
        assert_eq!(f(0.002, -0.1, &g), 0.0);
        assert_eq!(f(0.002, -1.0 / 12.8, &g), 0.0);
    }

    #[test]
    fn a_one_dof_impact_at_a_tenth_of_a_millisecond_has_no_force_step() {
        // The 2.7 kg drone at 0.3 m/s on the paper's contact, RK4 at 0.1 ms.
        let hc = HuntCrossley::paper();
        let g = ContactGains::<T> {
            stiffness: c(hc.stiffness),
            exponent: hc.exponent,
            damping_factor: c(hc.damping_factor),
            friction: T::zero(),
            friction_speed: c(0.05),
            spin_radius: T::zero(),
        };
        let m = 2.7;
        let h = 1e-4;
        let force = |x: f64, v: f64| f(hunt_crossley_force::<T>(c(x), c(v), &g).unwrap());
        let (mut x, mut v) = (-1e-4, 0.3);
        let (mut last, mut peak, mut largest_step) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..20_000 {
            let a1 = -force(x, v) / m;
            let a2 = -force(x + 0.5 * h * v, v + 0.5 * h * a1) / m;
            let a3 = -force(x + 0.5 * h * (v + 0.5 * h * a1), v + 0.5 * h * a2) / m;
            let a4 = -force(x + h * (v + 0.5 * h * a2), v + h * a3) / m;
            x += h * (v + h / 6.0 * (a1 + a2 + a3));
            v += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            let now = force(x, v);
            largest_step = largest_step.max((now - last).abs());
            peak = peak.max(now);
            last = now;
            if x < -1e-3 {
                break;
            }
        }
        // The first step after touch is k·δ(1 + αv) with δ ≤ 0.03 mm: ≲ 1.6 N; a Kelvin–Voigt
        // contact would jump by c·v₀ ≈ 30 N there.
        assert!(largest_step < 0.03 * peak, "largest step {largest_step} N of {peak} N");
        assert!((peak - 67.5).abs() < 0.5, "{peak}");
        assert!((-v / 0.3 - 0.25).abs() < 0.01, "restitution {}", -v / 0.3);
    }

    #[test]
    fn friction_opposes_the_slip_and_is_continuous_at_zero_slip() {
        let g = gains();
        let depth = 0.002;
        let normal = 1.1e4 * depth;
        for slip in [Vector3::new(0.3, 0.0, 0.0), Vector3::new(0.0, -0.02, 0.0), Vector3::new(0.1, 0.1, 0.0)] {
            let v = Vector3::new(c(slip.x), c(slip.y), T::zero());
            let w = hunt_crossley_wrench(&pressed(depth, v, Vector3::zeros()), &g).unwrap();
            let ft = Vector3::new(f(w.force.x), f(w.force.y), 0.0);
            // Opposed to the slip, at most μFₙ, μFₙ·u/√(u² + v_ε²).
            assert!(ft.dot(&slip) < 0.0, "{ft:?} against {slip:?}");
            assert!((ft.normalize() + slip.normalize()).norm() < 1e-3);
            let u = slip.norm();
            let want = 0.6 * normal * u / (u * u + 0.05 * 0.05).sqrt();
            assert!((ft.norm() - want).abs() < 1e-3 * want, "{} vs {want}", ft.norm());
            // The normal force along −z (outward from below).
            assert!((f(w.force.z) + normal).abs() < 1e-3 * normal);
        }
        // Continuous through zero slip: ±1e-9 m/s give forces within 1e-6 N of zero.
        for s in [1e-9, -1e-9, 0.0] {
            let w = hunt_crossley_wrench(&pressed(depth, Vector3::new(c(s), T::zero(), T::zero()), Vector3::zeros()), &g).unwrap();
            assert!(f(w.force.x).abs() < 1e-5, "{s}: {:?}", w.force);
        }
        // No friction without a normal force.
        let w = hunt_crossley_wrench(&pressed(-0.001, Vector3::new(c(1.0), T::zero(), T::zero()), Vector3::zeros()), &g).unwrap();
        assert_eq!(w.force, Vector3::zeros());
    }

    #[test]
    fn a_spinning_touch_feels_a_yaw_couple() {
        let g = gains();
        let depth = 0.002;
        let normal = 1.1e4 * depth;
        for spin in [3.0, -20.0, 0.5] {
            let w = hunt_crossley_wrench(&pressed(depth, Vector3::zeros(), Vector3::new(T::zero(), T::zero(), c(spin))), &g).unwrap();
            // The normal is −z: the couple about it opposes the spin about z.
            let u = spin * 0.005;
            let want = -0.6 * normal * 0.005 * u / (u * u + 0.05 * 0.05).sqrt();
            assert!((f(w.torque.z) - want).abs() < 1e-3 * want.abs(), "{spin}: {:?} vs {want}", w.torque);
            assert!(f(w.torque.x).abs() < 1e-9 && f(w.torque.y).abs() < 1e-9);
        }
        let zero_radius = ContactGains { spin_radius: T::zero(), ..g };
        let w = hunt_crossley_wrench(&pressed(depth, Vector3::zeros(), Vector3::new(T::zero(), T::zero(), c(5.0))), &zero_radius).unwrap();
        assert_eq!(w.torque, Vector3::zeros());
    }

    #[test]
    fn the_contact_laws_refuse_garbage_and_stay_finite() {
        let g = gains();
        let edge: T = c(MAX_KINEMATIC);
        assert!(hunt_crossley_force::<T>(edge, edge, &g).is_ok());
        assert!(hunt_crossley_force::<T>(-edge, -edge, &g).is_ok());
        assert_eq!(hunt_crossley_force::<T>(c(f64::NAN), T::zero(), &g), Err(Error::NonFinite("depth")));
        assert_eq!(hunt_crossley_force::<T>(T::zero(), c(1e30), &g), Err(Error::OutOfRange("rate")));
        assert!(hunt_crossley_force::<T>(T::zero(), c(-1e39), &g).is_err());
        assert_eq!(hunt_crossley_force::<T>(edge * c(1.001), T::zero(), &g), Err(Error::OutOfRange("depth")));
        type Edit<T> = fn(&mut ContactGains<T>, T);
        let fields: [(Edit<T>, &str, f64); 5] = [
            (|g, v| g.stiffness = v, "contact_stiffness", 1e12),
            (|g, v| g.damping_factor = v, "damping_factor", 1e3),
            (|g, v| g.friction = v, "friction", 2.0),
            (|g, v| g.friction_speed = v, "friction_speed", 10.0),
            (|g, v| g.spin_radius = v, "spin_radius", 1.0),
        ];
        for (edit, name, hi) in fields {
            let mut at = g;
            edit(&mut at, c(hi));
            assert_eq!(at.validate(), Ok(()), "{name}");
            for bad in [f64::NAN, f64::INFINITY, -1.0, 1e39, hi * 1.01] {
                let mut b = g;
                edit(&mut b, c(bad));
                let want = if c(bad).is_finite() { Error::OutOfRange(name) } else { Error::NonFinite(name) };
                assert_eq!(b.validate(), Err(want), "{name} = {bad}");
                assert_eq!(hunt_crossley_force::<T>(c(0.001), T::zero(), &b), Err(want));
                assert_eq!(hunt_crossley_wrench(&pressed(0.001, Vector3::zeros(), Vector3::zeros()), &b).map(|w| w.force), Err(want));
            }
        }
        let at_floor = ContactGains { friction_speed: c(1e-6), ..g };
        assert_eq!(at_floor.validate(), Ok(()));
        // A hostile campaign: every Ok is finite, with the largest coefficients.
        let big = ContactGains {
            stiffness: c(1e12),
            exponent: ContactExponent::Hertz,
            damping_factor: c(1e3),
            friction: c(2.0),
            friction_speed: c(1e-6),
            spin_radius: c(1.0),
        };
        let mut rng = SplitMix64::new(0x5eed_c0a7);
        let mut oks = 0;
        for i in 0..20_000 {
            let kin = RelativeKinematics {
                perch: Perch::new(c(1.0 + 99.0 * rng.unit()), Vector3::new(c(rng.unit()), T::one(), c(rng.unit()))).unwrap(),
                position: rng.v3(60.0),
                velocity: rng.v3(1e6),
                attitude: UnitQuaternion::from_euler_angles(c(rng.unit()), c(rng.unit()), c(rng.unit())),
                angular_velocity: rng.v3(1e6),
            };
            let gains = if i % 2 == 0 { big } else { g };
            if let Ok(w) = hunt_crossley_wrench(&kin, &gains) {
                oks += 1;
                assert!(w.is_finite(), "{kin:?} gave {w:?}");
            }
            if let Ok(x) = hunt_crossley_force::<T>(c(rng.mixed(60.0)), c(rng.mixed(1e6)), &gains) {
                assert!(x.is_finite() && x >= T::zero());
            }
        }
        assert!(oks > 100, "{oks}");
    }
}

/// The undamped linear impact is the half sine to the integrator's accuracy: it lasts
/// π√(m/k) (the separation placed inside the last step, not at its end), peaks at v₀√(km) and
/// rebounds at the touch speed.
#[test]
fn the_undamped_impact_separates_at_the_half_period() {
    for (k, m, v) in [(2e4, 2.0, 0.5), (1.1e4, 2.7, 0.3), (5e3, 0.7, 1.2)] {
        let linear = edited(HuntCrossley::paper(), |p| {
            p.damping_factor = 0.0;
            p.stiffness = k;
        });
        let t = linear.impact(m, v).unwrap();
        let duration = std::f64::consts::PI * (m / k).sqrt();
        assert!(
            (t.duration - duration).abs() < 1e-9 * duration,
            "{t:?} against {duration}"
        );
        let peak = v * (k * m).sqrt();
        assert!((t.peak_force - peak).abs() < 1e-9 * peak, "{t:?}");
        assert!((t.restitution - 1.0).abs() < 1e-7, "{t:?}");
    }
}

/// The calibration's bracket reaches every restitution it accepts: at its largest normalised
/// damping α·v₀ = 100 the impact rebounds below 0.05, the smallest restitution accepted (the
/// argument of the `e_of(100) < restitution` exclusion in `.cargo/mutants.toml`).
#[test]
fn the_most_damped_calibration_rebounds_below_the_accepted_range() {
    for exponent in [ContactExponent::Linear, ContactExponent::Hertz] {
        let hc = HuntCrossley {
            damping_factor: 100.0,
            exponent,
            ..HuntCrossley::paper()
        };
        let e = hc.impact(1.0, 1.0).unwrap().restitution;
        eprintln!("{exponent:?}: e at α·v₀ = 100: {e}");
        assert!(e < 0.05, "{exponent:?}: {e}");
    }
    // And the smallest accepted restitution is reached.
    let hc = HuntCrossley::calibrated(ContactExponent::Linear, 2.7, 0.3, 0.05, 60.0).unwrap();
    let e = hc.impact(2.7, 0.3).unwrap().restitution;
    assert!((e - 0.05).abs() < 1e-6, "{e}");
}
