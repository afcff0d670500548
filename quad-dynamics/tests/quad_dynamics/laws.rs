//! Euler-angle model laws, mixer round trips and saturation, wind fields.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

use nalgebra::{Matrix3, SVector, Vector3};
use proptest::prelude::*;
use quad_dynamics::euler::{
    coriolis_matrix, euler_rate_matrix, euler_rate_matrix_derivative, inertia_matrix,
    inertia_matrix_derivative,
};
use quad_dynamics::{
    Error, FanJet, GustWindow, Mixer, Priority, QuadParams, SplitMix64, ThrustTorque, TimeGated,
    Turbulence, WindField, euler_to_quaternion, quaternion_to_euler,
};

fn j64() -> Matrix3<f64> {
    // A full (non-diagonal) SPD tensor, to exercise the general formulas.
    Matrix3::new(
        0.0125, 0.001, -0.0005, 0.001, 0.0155, 0.0008, -0.0005, 0.0008, 0.021,
    )
}

/// Euler angles `[φ, θ, ψ]` with `|φ|, |ψ| < 3.1` and `|θ| < theta_max` (away from ±90°).
fn euler_angles(theta_max: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-3.1f64..3.1, -theta_max..theta_max, -3.1f64..3.1).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

/// Euler-angle rates with each component below `max` in magnitude \[rad/s\].
fn euler_rates(max: f64) -> impl Strategy<Value = Vector3<f64>> {
    proptest::array::uniform3(-max..max).prop_map(Vector3::from)
}

/// A random SPD inertia tensor `R·diag(d)·Rᵀ` \[kg·m²\]: a random rotation times a positive
/// diagonal (principal moments 0.005–0.05), exactly symmetric.
fn inertias() -> impl Strategy<Value = Matrix3<f64>> {
    (
        proptest::array::uniform3(-3.1f64..3.1),
        proptest::array::uniform3(0.005f64..0.05),
    )
        .prop_map(|(angles, d)| {
            let r = nalgebra::Rotation3::from_euler_angles(angles[0], angles[1], angles[2]);
            let m = r.matrix() * Matrix3::from_diagonal(&Vector3::from(d)) * r.matrix().transpose();
            (m + m.transpose()) * 0.5
        })
}

#[test]
fn splitmix64_golden_value() {
    // Reference output of SplitMix64 seeded with 0 (Vigna's splitmix64.c).
    let mut r = SplitMix64::new(0);
    assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
    assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
}

#[test]
fn coriolis_vector_matches_newton_euler_form() {
    // C η̇ = Wᵀ (J Ẇ η̇ + ω × J ω), ω = W η̇.
    let j = j64();
    let eta = Vector3::new(0.3, -0.7, 1.2);
    let ed = Vector3::new(1.1, -0.4, 0.9);
    let w = euler_rate_matrix(&eta);
    let wd = euler_rate_matrix_derivative(&eta, &ed);
    let om = w * ed;
    let rhs = w.transpose() * (j * wd * ed + om.cross(&(j * om)));
    let lhs = coriolis_matrix(&eta, &ed, &j) * ed;
    assert!((lhs - rhs).amax() < 1e-14, "{lhs} {rhs}");
}

#[test]
fn euler_model_refuses_the_singularity() {
    let m = quad_dynamics::EulerModel::<f64>::new(j64()).unwrap();
    let s = quad_dynamics::EulerState {
        angles: Vector3::new(0.0, core::f64::consts::FRAC_PI_2, 0.0),
        rates: Vector3::zeros(),
    };
    assert_eq!(
        m.acceleration(&s, &Vector3::zeros()),
        Err(Error::Singular("M(eta)"))
    );
    assert!(quad_dynamics::EulerModel::<f64>::new(-j64()).is_err());
    let bad = quad_dynamics::EulerState {
        angles: Vector3::zeros(),
        rates: Vector3::zeros(),
    };
    assert_eq!(
        m.step(
            &bad,
            &quad_dynamics::EulerTorque::Generalized(Vector3::zeros()),
            -1.0
        ),
        Err(Error::NonPositive("dt"))
    );
}

#[test]
fn wind_constructors_validate() {
    assert_eq!(
        GustWindow::new(0.0, -1.0, 1.0, 1.0).err(),
        Some(Error::Negative("ramp_up"))
    );
    assert_eq!(
        GustWindow::new(f64::NAN, 1.0, 1.0, 1.0).err(),
        Some(Error::NonFinite("start"))
    );
    assert_eq!(
        FanJet::new(Vector3::zeros(), Vector3::zeros(), 10.0, 3.0).err(),
        Some(Error::NonPositive("direction"))
    );
    assert_eq!(
        FanJet::new(Vector3::zeros(), Vector3::x(), 10.0, 0.0).err(),
        Some(Error::NonPositive("x_core"))
    );
    // A direction whose squares overflow is a direction too, normalised to the right axis.
    for jet in [
        FanJet::new(
            Vector3::zeros(),
            Vector3::new(0.0, 1e200, -1e200),
            10.0,
            3.0,
        )
        .unwrap(),
        FanJet::new(Vector3::zeros(), Vector3::new(0.0, 1.0, -1.0), 10.0, 3.0).unwrap(),
    ] {
        let on_axis = Vector3::new(0.0, 1.0, -1.0);
        let expected = on_axis.normalize() * jet.speed(on_axis.norm(), 0.0);
        assert!(expected.norm() > 1.0);
        assert!((jet.velocity(&on_axis, 0.0) - expected).norm() < 1e-12);
    }
    let huge = f32::MAX / 4.0;
    let jet = FanJet::<f32>::new(Vector3::zeros(), Vector3::new(huge, huge, 0.0), 10.0, 3.0);
    assert!(jet.is_ok());
    assert_eq!(
        Turbulence::<f64>::new(Vector3::zeros(), Vector3::repeat(1.0), 0.0, 0.01, 1).err(),
        Some(Error::NonPositive("tau"))
    );
    assert_eq!(
        Turbulence::<f64>::new(Vector3::zeros(), Vector3::repeat(-1.0), 1.0, 0.01, 1).err(),
        Some(Error::Negative("sigma"))
    );
}

for_f32_f64! {
    fn j() -> Matrix3<T> {
        j64().map(c)
    }

    fn mixer() -> Mixer<T> {
        Mixer::new(&QuadParams::paper_drone()).unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]

        /// The independent check of C: the Newton–Euler identity
        /// `C(η, η̇)·η̇ = Wᵀ(J·Ẇ·η̇ + ω × J·ω)`, `ω = W·η̇`, for random attitudes away from
        /// θ = ±90°, random rates and random SPD inertia tensors (not only the fixture's).
        /// ("Ṁ − 2C is skew" holds by construction of C; this does not.)
        #[test]
        fn coriolis_satisfies_newton_euler_everywhere(
            eta in euler_angles(1.3), ed in euler_rates(5.0), jj in inertias(),
        ) {
            let scale = 0.05 * (1.0 + ed.norm()).powi(2);
            let (eta, edv, jj) = (eta.map(c), ed.map(c), jj.map(c));
            let w = euler_rate_matrix(&eta);
            let wd = euler_rate_matrix_derivative(&eta, &edv);
            let om = w * edv;
            let rhs = w.transpose() * (jj * wd * edv + om.cross(&(jj * om)));
            let lhs = coriolis_matrix(&eta, &edv, &jj) * edv;
            // Every term is a product of J, two rates and bounded trigonometric factors:
            // `scale` above.
            let err = f((lhs - rhs).amax());
            prop_assert!(err <= tol(1e-13, 2e-5) * scale, "{err} (scale {scale}): {lhs} vs {rhs}");
        }

        /// And C against the Lagrangian itself, in f64 by central differences (independent of
        /// how `coriolis_matrix` is assembled): `C·η̇ = Ṁ·η̇ − ½·∂(η̇ᵀM(η)η̇)/∂η`.
        #[test]
        fn coriolis_matches_the_lagrangian(
            eta in euler_angles(1.3), edv in euler_rates(5.0), jj in inertias(),
        ) {
            let h = 1e-6;
            let kinetic = |e: &Vector3<f64>| (edv.transpose() * inertia_matrix(e, &jj) * edv)[0];
            let grad = Vector3::from_fn(|i, _| {
                let mut dp = eta;
                let mut dm = eta;
                dp[i] += h;
                dm[i] -= h;
                (kinetic(&dp) - kinetic(&dm)) / (2.0 * h)
            });
            let expected = inertia_matrix_derivative(&eta, &edv, &jj) * edv - grad * 0.5;
            let got = coriolis_matrix(&eta, &edv, &jj) * edv;
            let scale = 0.05 * (1.0 + edv.norm()).powi(2);
            prop_assert!((got - expected).amax() <= 1e-7 * scale, "{got} vs {expected}");
        }

        #[test]
        fn m_dot_minus_two_c_is_skew(eta in euler_angles(1.4), ed in euler_rates(5.0)) {
            let (eta, ed) = (eta.map(c), ed.map(c));
            let jj = j();
            let n = inertia_matrix_derivative(&eta, &ed, &jj) - coriolis_matrix(&eta, &ed, &jj) * c(2.0);
            let s = n + n.transpose();
            prop_assert!(s.amax() <= c(tol(1e-14, 1e-6)), "{s}");
            // The M in it is WᵀJW, symmetric positive definite away from θ = ±90°.
            let m = inertia_matrix(&eta, &jj);
            prop_assert!((m - m.transpose()).amax() <= c(tol(1e-16, 1e-8)));
            prop_assert!(m.cast::<f64>().cholesky().is_some());
        }

        #[test]
        fn m_dot_is_the_time_derivative_of_m(eta in euler_angles(1.3), edv in euler_rates(2.0)) {
            // Central difference in f64 (the analytic form is checked at the generic precision).
            let h = 1e-6;
            let jj = j64();
            let fd = (inertia_matrix(&(eta + edv * h), &jj) - inertia_matrix(&(eta - edv * h), &jj)) / (2.0 * h);
            let an = inertia_matrix_derivative(&eta.map(c), &edv.map(c), &j()).cast::<f64>();
            prop_assert!((fd - an).amax() < tol(1e-8, 1e-6), "{fd} {an}");
        }

        #[test]
        fn w_maps_euler_rates_to_body_rates(
            phi in -3.0f64..3.0, theta in -1.3f64..1.3, psi in -3.0f64..3.0,
            ed in proptest::array::uniform3(-2.0f64..2.0),
        ) {
            // Rᵀ Ṙ = [ω]× by central differences of the rotation along η̇.
            let eta = Vector3::new(phi, theta, psi);
            let edv = Vector3::from(ed);
            let h = 1e-6;
            let r = euler_to_quaternion(&eta).to_rotation_matrix().into_inner();
            let rp = euler_to_quaternion(&(eta + edv * h)).to_rotation_matrix().into_inner();
            let rm = euler_to_quaternion(&(eta - edv * h)).to_rotation_matrix().into_inner();
            let om = r.transpose() * (rp - rm) / (2.0 * h);
            let omega = Vector3::new(om[(2, 1)], om[(0, 2)], om[(1, 0)]);
            let w = euler_rate_matrix(&eta.map(c)).cast::<f64>() * edv;
            prop_assert!((omega - w).amax() < tol(1e-7, 1e-5), "{omega} {w}");
        }

        #[test]
        fn euler_quaternion_round_trip(
            phi in -3.1f64..3.1, theta in -1.5f64..1.5, psi in -3.1f64..3.1,
        ) {
            let eta = Vector3::new(c(phi), c(theta), c(psi));
            let back = quaternion_to_euler(&euler_to_quaternion(&eta));
            // Near gimbal lock φ and ψ trade accuracy as 1/cos θ.
            let slack = 1.0 / theta.cos();
            prop_assert!((back - eta).amax() <= c(tol(1e-12, 1e-5) * slack), "{eta} {back}");
            let q = euler_to_quaternion(&eta);
            let q2 = euler_to_quaternion(&back);
            prop_assert!(q.angle_to(&q2) <= c(tol(1e-12, 1e-5)));
        }

        #[test]
        fn mixer_round_trip_from_rotor_speeds(sp in proptest::array::uniform4(0.0f64..1340.0)) {
            let m = mixer();
            let speeds = SVector::<T, 4>::from(sp.map(c));
            let wrench = m.from_speeds(&speeds);
            let a = m.allocate(&wrench);
            prop_assert!(!a.clipped.any(), "{:?}", a.clipped);
            // Speeds are recovered (√ loses relative precision near 0 in f32; compare thrusts).
            let t0 = speeds.map(|w| w * w * c(5.82e-6));
            prop_assert!((a.rotor_thrust - t0).amax() <= c(tol(1e-9, 2e-4)), "{} {}", a.rotor_thrust, t0);
            prop_assert!((a.achieved.thrust - wrench.thrust).abs() <= c(tol(1e-9, 1e-3)));
            prop_assert!((a.achieved.torque - wrench.torque).amax() <= c(tol(1e-10, 1e-4)));
        }

        #[test]
        fn mixer_unconstrained_inverse_round_trip(
            f in -50.0f64..50.0, tau in proptest::array::uniform3(-3.0f64..3.0),
        ) {
            let m = mixer();
            let d = ThrustTorque::new(c(f), Vector3::new(c(tau[0]), c(tau[1]), c(tau[2])));
            let back = m.from_thrusts(&m.thrusts_for(&d));
            prop_assert!((back.thrust - d.thrust).abs() <= c(tol(1e-10, 1e-4)));
            prop_assert!((back.torque - d.torque).amax() <= c(tol(1e-12, 1e-5)));
        }

        #[test]
        fn allocation_respects_limits_and_priorities(
            f in -20.0f64..80.0, tau in proptest::array::uniform3(-6.0f64..6.0), thrust_first in any::<bool>(),
        ) {
            let prio = if thrust_first { Priority::ThrustOverRollPitch } else { Priority::RollPitchOverThrust };
            let m = mixer().with_priority(prio);
            let d = ThrustTorque::new(c(f), Vector3::new(c(tau[0]), c(tau[1]), c(tau[2])));
            let a = m.allocate(&d);
            prop_assert!(a.rotor_speed.iter().all(|&w| w >= c(0.0) && w <= c(1340.0)));
            // Achieved is what the rotors really produce.
            let fwd = m.from_speeds(&a.rotor_speed);
            prop_assert!((fwd.thrust - a.achieved.thrust).abs() <= c(tol(1e-9, 1e-3)));
            prop_assert!((fwd.torque - a.achieved.torque).amax() <= c(tol(1e-10, 1e-4)));
            let (tol_f, tol_t) = (c(tol(1e-9, 1e-3)), c(tol(1e-10, 1e-4)));
            // Whatever is not flagged is delivered exactly.
            if !a.clipped.thrust { prop_assert!((a.achieved.thrust - d.thrust).abs() <= tol_f); }
            if !a.clipped.roll_pitch {
                prop_assert!((a.achieved.torque.x - d.torque.x).abs() <= tol_t);
                prop_assert!((a.achieved.torque.y - d.torque.y).abs() <= tol_t);
            } else {
                // Scaled, never reversed: same direction in the roll/pitch plane.
                let cross = a.achieved.torque.x * d.torque.y - a.achieved.torque.y * d.torque.x;
                prop_assert!(cross.abs() <= c(tol(1e-8, 1e-3)));
                prop_assert!(a.achieved.torque.x * d.torque.x >= -tol_t * d.torque.x.abs());
            }
            if !a.clipped.yaw { prop_assert!((a.achieved.torque.z - d.torque.z).abs() <= tol_t); }
            else {
                prop_assert!(a.achieved.torque.z * d.torque.z >= -tol_t * d.torque.z.abs());
                prop_assert!(a.achieved.torque.z.abs() < d.torque.z.abs());
            }
            // Yaw gives way first, so a yaw demand never costs thrust or roll/pitch. Two cases:
            let no_yaw = m.allocate(&ThrustTorque::new(d.thrust, Vector3::new(d.torque.x, d.torque.y, c(0.0))));
            let (lo, hi) = m.thrust_limits();
            let exact = m.thrusts_for(&d);
            let margin = c(tol(1e-9, 1e-3));
            if exact.iter().any(|&t| t < lo - margin || t > hi + margin) {
                // The cascade ran: thrust and roll/pitch are settled before yaw is looked at, so
                // they are the same as without yaw.
                prop_assert!((no_yaw.achieved.thrust - a.achieved.thrust).abs() <= tol_f);
                prop_assert!((no_yaw.achieved.torque.xy() - a.achieved.torque.xy()).amax() <= tol_t);
            } else if exact.iter().all(|&t| t > lo + margin && t < hi - margin) {
                // Feasible with its yaw: met exactly, although without the yaw it may not be (a
                // yaw demand can relieve a saturated rotor; `a_yaw_demand_can_relieve_a_saturated_rotor`).
                prop_assert!(!a.clipped.any(), "{:?}", a.clipped);
                prop_assert!((a.achieved.thrust - d.thrust).abs() <= tol_f);
                prop_assert!((a.achieved.torque - d.torque).amax() <= tol_t);
            }
            // Either way, never farther from the thrust and roll/pitch demand than without yaw.
            prop_assert!((a.achieved.thrust - d.thrust).abs() <= (no_yaw.achieved.thrust - d.thrust).abs() + tol_f);
            prop_assert!(
                (a.achieved.torque.xy() - d.torque.xy()).amax()
                    <= (no_yaw.achieved.torque.xy() - d.torque.xy()).amax() + tol_t
            );
        }
    }

    /// A case of the property above, kept as a fixed vector: the exact inverse of this demand
    /// is within the rotor limits, but without its yaw rotor 0 would need 10.68 N of its
    /// 10.45 N. The yaw demand is met exactly, and so is the thrust that the yaw-free demand
    /// could not get.
    #[test]
    fn a_yaw_demand_can_relieve_a_saturated_rotor() {
        let m = mixer();
        let roll_pitch = Vector3::new(c(-0.326_304_828_220_199_85), c(-1.876_343_198_988_913_9), c(0.0));
        let with_yaw = ThrustTorque::new(c(24.001_929_207_233_484), roll_pitch + Vector3::z() * c(0.049_271_531_712_022_75));
        let without = ThrustTorque::new(with_yaw.thrust, roll_pitch);
        let (_, hi) = m.thrust_limits();
        assert!(m.thrusts_for(&with_yaw).max() < hi && m.thrusts_for(&without).max() > hi);
        let a = m.allocate(&with_yaw);
        assert!(!a.clipped.any(), "{:?}", a.clipped);
        assert!((a.achieved.thrust - with_yaw.thrust).abs() <= c(tol(1e-12, 1e-4)));
        assert!((a.achieved.torque - with_yaw.torque).amax() <= c(tol(1e-12, 1e-5)));
        let b = m.allocate(&without);
        assert!(b.clipped.thrust && !b.clipped.roll_pitch, "{:?}", b.clipped);
        assert!(b.achieved.thrust < with_yaw.thrust - c(0.5));
    }

    #[test]
    fn saturation_scenarios() {
        let m = mixer();
        let hover = c(2.7 * 9.81);
        // Large yaw at hover: yaw gives way, thrust and roll/pitch kept.
        let a = m.allocate(&ThrustTorque::new(hover, Vector3::new(c(0.5), c(-0.3), c(1.0))));
        assert!(a.clipped.yaw && !a.clipped.thrust && !a.clipped.roll_pitch, "{:?}", a.clipped);
        assert!((a.achieved.thrust - hover).abs() < c(tol(1e-9, 1e-3)));
        assert!(a.achieved.torque.z > c(0.0) && a.achieved.torque.z < c(1.0));
        // Roll demand near full collective: roll kept, thrust reduced (default priority) ...
        let d = ThrustTorque::new(c(40.0), Vector3::new(c(1.5), c(0.0), c(0.0)));
        let a = m.allocate(&d);
        assert!(a.clipped.thrust && !a.clipped.roll_pitch);
        assert!((a.achieved.torque.x - c(1.5)).abs() < c(tol(1e-9, 1e-4)) && a.achieved.thrust < c(40.0));
        // ... or thrust kept, roll scaled.
        let a = m.with_priority(Priority::ThrustOverRollPitch).allocate(&d);
        assert!(!a.clipped.thrust && a.clipped.roll_pitch);
        assert!((a.achieved.thrust - c(40.0)).abs() < c(tol(1e-9, 1e-3)) && a.achieved.torque.x < c(1.5));
        // Roll/pitch authority at hover ≈ 1.8 N·m per §1 (a·2·(T_max − T_hover)·... order of magnitude).
        let a = m.allocate(&ThrustTorque::new(hover, Vector3::new(c(10.0), c(0.0), c(0.0))));
        assert!(a.clipped.roll_pitch);
        assert!(a.achieved.torque.x > c(1.2) && a.achieved.torque.x < c(2.5), "{}", a.achieved.torque.x);
        // Non-finite demand.
        let a = m.allocate(&ThrustTorque::new(c(f64::NAN), Vector3::new(c(0.0), c(f64::INFINITY), c(0.0))));
        assert!(a.clipped.nonfinite && a.rotor_speed.iter().all(|w| w.is_finite()));
    }

    #[test]
    fn gust_window_timing() {
        let g = GustWindow::<T>::new(c(6.0), c(1.0), c(4.0), c(2.0)).unwrap();
        let fac = |t: f64| f(g.factor(c(t)));
        assert_eq!(fac(0.0), 0.0);
        assert_eq!(fac(5.999), 0.0);
        assert_eq!(fac(6.0), 0.0);
        assert!((fac(6.5) - 0.5).abs() < 1e-6);
        assert!((fac(7.0) - 1.0).abs() < 1e-6);
        assert_eq!(fac(9.0), 1.0);
        assert_eq!(fac(11.0), 1.0);
        assert!((fac(12.0) - 0.5).abs() < 1e-6);
        assert!(fac(12.999) < 1e-5);
        assert_eq!(fac(13.0), 0.0);
        assert_eq!(fac(100.0), 0.0);
        assert_eq!(fac(f64::NAN), 0.0);
        assert!((f(g.end()) - 13.0).abs() < 1e-6);
        // Monotone up the first ramp, down the second, continuous.
        let mut prev = 0.0;
        for k in 0..=1000 {
            let x = fac(6.0 + k as f64 * 1e-3);
            assert!(x >= prev - 1e-7 && x - prev < 2e-3);
            prev = x;
        }
        for k in 0..=2000 {
            let x = fac(11.0 + k as f64 * 1e-3);
            assert!(x <= prev + 1e-7 && prev - x < 2e-3);
            prev = x;
        }
        // The paper's fan: full over 6–10 s.
        let p = GustWindow::<T>::paper_fan();
        assert_eq!(f(p.factor(c(6.0))), 1.0);
        assert_eq!(f(p.factor(c(10.0))), 1.0);
        assert_eq!(f(p.factor(c(4.9))), 0.0);
        // Gated gust field.
        let gust = TimeGated { inner: Vector3::new(c(0.0), c(10.0), c(0.0)), window: g };
        assert_eq!(gust.velocity(&Vector3::zeros(), c(8.0)), Vector3::new(c(0.0), c(10.0), c(0.0)));
        assert_eq!(gust.velocity(&Vector3::zeros(), c(2.0)), Vector3::zeros());
        // Zero-length ramps are steps.
        let step = GustWindow::<T>::new(c(1.0), c(0.0), c(1.0), c(0.0)).unwrap();
        assert_eq!(f(step.factor(c(0.99))), 0.0);
        assert_eq!(f(step.factor(c(1.0))), 1.0);
        assert_eq!(f(step.factor(c(2.01))), 0.0);
    }

    #[test]
    fn fan_jet_profile() {
        let origin = Vector3::new(c(1.0), c(-4.0), c(1.5));
        let jet = FanJet::<T>::new(origin, Vector3::new(c(0.0), c(2.0), c(0.0)), c(10.0), c(3.0)).unwrap();
        let at = |x_a: f64, r: f64| jet.velocity(&(origin + Vector3::new(c(r), c(x_a), c(0.0))), c(0.0));
        // On the axis inside the core: U0 along the axis.
        assert!((at(2.0, 0.0) - Vector3::new(c(0.0), c(10.0), c(0.0))).amax() < c(1e-5));
        // Beyond the core: U0 x_core / x_a.
        assert!((f(at(6.0, 0.0).y) - 5.0).abs() < 1e-5);
        // At r = 0.1 x_a: a factor e⁻¹.
        assert!((f(at(2.0, 0.2).y) - 10.0 * (-1.0f64).exp()).abs() < 1e-4);
        assert!((f(at(6.0, 0.6).y) - 5.0 * (-1.0f64).exp()).abs() < 1e-4);
        // Behind the fan and at the fan plane: nothing.
        assert_eq!(at(-1.0, 0.0), Vector3::zeros());
        assert_eq!(at(0.0, 0.0), Vector3::zeros());
        // Direction is always the axis.
        let v = at(4.0, 0.3);
        assert!(v.x == c(0.0) && v.z == c(0.0) && v.y > c(0.0));
        // Sum combinator.
        let both = (jet, Vector3::new(c(1.0), c(0.0), c(0.0)));
        let s = both.velocity(&(origin + Vector3::new(c(0.0), c(2.0), c(0.0))), c(0.0));
        assert!((s - Vector3::new(c(1.0), c(10.0), c(0.0))).amax() < c(1e-5));
    }

    #[test]
    fn turbulence_is_reproducible_from_its_seed() {
        let mk = |seed| Turbulence::<T>::new(Vector3::new(1.0, 0.0, 0.0), Vector3::new(1.0, 2.0, 0.5), 0.5, 0.01, seed).unwrap();
        let (mut a, mut b, mut other) = (mk(42), mk(42), mk(43));
        let mut differs = false;
        for _ in 0..2000 {
            a.advance();
            b.advance();
            other.advance();
            assert_eq!(a.velocity(&Vector3::zeros(), c(0.0)), b.velocity(&Vector3::zeros(), c(0.0)));
            differs |= a.deviation() != other.deviation();
        }
        assert!(differs);
        // velocity is pure: asking does not advance it, position and time do not matter.
        let v = a.velocity(&Vector3::zeros(), c(0.0));
        assert_eq!(a.velocity(&Vector3::new(c(5.0), c(1.0), c(2.0)), c(9.0)), v);
    }

    #[test]
    fn turbulence_has_the_stated_statistics() {
        // Fixed seed: a deterministic regression on mean, σ and the lag-τ correlation e⁻¹.
        let (tau, dt) = (0.2, 0.01);
        let mut w = Turbulence::<T>::new(Vector3::new(3.0, 0.0, 0.0), Vector3::new(1.0, 2.0, 0.5), tau, dt, 2024).unwrap();
        let n = 40_000;
        let lag = (tau / dt) as usize;
        let mut hist = vec![Vector3::<f64>::zeros(); n];
        for h in hist.iter_mut() {
            w.advance();
            *h = w.velocity(&Vector3::zeros(), c(0.0)).cast::<f64>();
        }
        let mean = hist.iter().fold(Vector3::zeros(), |a, v| a + v) / n as f64;
        let var = hist.iter().fold(Vector3::zeros(), |a, v| a + (v - mean).component_mul(&(v - mean))) / n as f64;
        let sd = var.map(f64::sqrt);
        assert!((mean.x - 3.0).abs() < 0.1 && mean.y.abs() < 0.2, "{mean}");
        for (s, expect) in sd.iter().zip([1.0, 2.0, 0.5]) {
            assert!((s / expect - 1.0).abs() < 0.08, "{sd}");
        }
        let corr = (0..n - lag).map(|k| (hist[k].y - mean.y) * (hist[k + lag].y - mean.y)).sum::<f64>()
            / (n - lag) as f64 / var.y;
        assert!((corr - (-1.0f64).exp()).abs() < 0.08, "{corr}");
    }
}
