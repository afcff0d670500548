//! The branch as a perch: the spec's table of closed-form figures, the flexibility matrix and
//! its inverse, and the tip body's equations of motion, pose and frame change.

use crate::common;
use nalgebra::{UnitQuaternion, Vector2, Vector3};
use perch_model::{
    Branch, Error, MAX_KINEMATIC, MAX_TIP_LOAD, MechanismWrench, Perch, PerchBody, PerchKind,
    RelativeKinematics, TipPose, TipState,
};
use test_support::edited;

/// The hanging drone's weight, 2.7 kg · 9.81 m/s² \[N\].
const WEIGHT: f64 = 2.7 * 9.81;

/// The spec's table: d, L, k \[N/m\], m_eff \[kg\], f alone, f with the 2.7 kg drone \[Hz\],
/// sag \[mm\], tip slope \[°\], each as printed.
type Row = (
    f64,
    f64,
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    &'static str,
);

/// The spec's rows.
const TABLE: [Row; 5] = [
    (0.035, 0.8, "4316", "0.145", "27.4", "6.2", "6.1", "0.66"),
    (0.035, 1.2, "1279", "0.218", "12.2", "3.3", "20.7", "1.48"),
    (0.050, 1.0, "9204", "0.370", "25.1", "8.7", "2.9", "0.25"),
    (0.050, 1.5, "2727", "0.555", "11.2", "4.6", "9.7", "0.56"),
    (0.085, 1.5, "22777", "1.605", "19.0", "11.6", "1.2", "0.07"),
];

#[test]
fn the_figures_reproduce_the_spec_table_to_its_printed_digits() {
    for (d, l, k, m, f, fd, sag, slope) in TABLE {
        let b = Branch::wooden(d, l).figures().unwrap();
        let row = format!("{d}, {l}");
        assert_eq!(format!("{:.0}", b.bending_stiffness()), k, "k at {row}");
        assert_eq!(format!("{:.3}", b.tip_mass()), m, "m_eff at {row}");
        assert_eq!(format!("{:.1}", b.natural_frequency()), f, "f at {row}");
        let with = b.natural_frequency_with(2.7).unwrap();
        assert_eq!(format!("{with:.1}"), fd, "f with the drone at {row}");
        let s = b.sag(WEIGHT).unwrap() * 1e3;
        assert_eq!(format!("{s:.1}"), sag, "sag at {row}");
        let deg = b.tip_slope(WEIGHT).unwrap().to_degrees();
        assert_eq!(format!("{deg:.2}"), slope, "slope at {row}");
    }
}

#[test]
fn the_figures_are_the_closed_forms() {
    let branch = Branch {
        diameter: 0.04,
        length: 0.9,
        youngs_modulus: 9e9,
        shear_modulus: 0.6e9,
        density: 700.0,
        damping_ratio: 0.07,
    };
    let b = branch.figures().unwrap();
    let pi = core::f64::consts::PI;
    let i = pi * 0.04f64.powi(4) / 64.0;
    let j = pi * 0.04f64.powi(4) / 32.0;
    let ei = 9e9 * i;
    let l = 0.9f64;
    let close = |a: f64, b: f64, what: &str| {
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{what}: {a} vs {b}")
    };
    close(b.second_moment(), i, "I");
    close(b.flexural_rigidity(), ei, "EI");
    close(b.bending_stiffness(), 3.0 * ei / l.powi(3), "k");
    close(b.torsion_stiffness(), 0.6e9 * j / l, "GJ/L");
    let mass = 700.0 * pi * 0.04 * 0.04 / 4.0 * l;
    close(b.tip_mass(), 33.0 / 140.0 * mass, "m_eff");
    close(b.tip_polar_inertia(), 700.0 * j * l / 3.0, "J_tip");
    close(b.damping_ratio(), 0.07, "ζ");
    close(b.length(), l, "L");
    let flex = b.flexibility();
    close(flex[0][0], l.powi(3) / (3.0 * ei), "C11");
    close(flex[0][1], l * l / (2.0 * ei), "C12");
    close(flex[1][0], l * l / (2.0 * ei), "C21");
    close(flex[1][1], l / ei, "C22");
    let stiff = b.tip_stiffness();
    let a = ei / l.powi(3);
    close(stiff[0][0], 12.0 * a, "K11");
    close(stiff[0][1], -6.0 * a * l, "K12");
    close(stiff[1][0], -6.0 * a * l, "K21");
    close(stiff[1][1], 4.0 * a * l * l, "K22");
    let k = b.bending_stiffness();
    close(
        b.natural_frequency(),
        (k / b.tip_mass()).sqrt() / (2.0 * pi),
        "f",
    );
    close(
        b.natural_frequency_with(1.3).unwrap(),
        (k / (b.tip_mass() + 1.3)).sqrt() / (2.0 * pi),
        "f with 1.3 kg",
    );
    close(
        b.bending_damping(),
        2.0 * 0.07 * (k * b.tip_mass()).sqrt(),
        "c",
    );
    let kt = b.torsion_stiffness();
    close(
        b.torsion_damping(),
        2.0 * 0.07 * (kt * b.tip_polar_inertia()).sqrt(),
        "c_t",
    );
    close(
        b.torsion_angular_frequency(),
        (kt / b.tip_polar_inertia()).sqrt(),
        "ω_t",
    );
    let (delta, theta) = b.static_tip(10.0, 2.0).unwrap();
    close(
        delta,
        10.0 * l.powi(3) / (3.0 * ei) + 2.0 * l * l / (2.0 * ei),
        "δ",
    );
    close(theta, 10.0 * l * l / (2.0 * ei) + 2.0 * l / ei, "θ");
    close(b.sag(-4.0).unwrap(), -4.0 / k, "sag");
    close(b.tip_slope(4.0).unwrap(), 4.0 * l * l / (2.0 * ei), "slope");
}

#[test]
#[allow(clippy::needless_range_loop)] // a matrix product reads best indexed
fn the_stiffness_matrix_inverts_the_flexibility() {
    let b = Branch::wooden(0.05, 1.5).figures().unwrap();
    let (c, k) = (b.flexibility(), b.tip_stiffness());
    for i in 0..2 {
        for j in 0..2 {
            let p = c[i][0] * k[0][j] + c[i][1] * k[1][j];
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((p - want).abs() < 1e-9, "C·K [{i}][{j}] = {p}");
        }
    }
}

#[test]
fn branch_parameters_are_refused_by_name_at_their_edges() {
    let good = Branch::wooden(0.035, 0.8);
    assert_eq!(good.validate(), Ok(()));
    type Edit = fn(&mut Branch, f64);
    let fields: [(Edit, &str, f64, f64); 6] = [
        (|b, v| b.diameter = v, "branch_diameter", 0.005, 0.5),
        (|b, v| b.length = v, "branch_length", 0.05, 20.0),
        (|b, v| b.youngs_modulus = v, "youngs_modulus", 1e8, 1e12),
        (|b, v| b.shear_modulus = v, "shear_modulus", 1e7, 1e12),
        (|b, v| b.density = v, "density", 100.0, 2e4),
        (|b, v| b.damping_ratio = v, "damping_ratio", 0.0, 1.0),
    ];
    // The figures agree with the checks wherever the checks pass or find a non-finite field.
    let validate = |b: &Branch| {
        let checked = b.validate();
        if matches!(checked, Ok(()) | Err(Error::NonFinite(_))) {
            assert_eq!(b.figures().map(|_| ()), checked);
        }
        checked
    };
    let beyond = |lo: f64, hi: f64| {
        let below = if lo == 0.0 {
            -1e-12
        } else {
            lo * (1.0 - 1e-12)
        };
        vec![below, hi * (1.0 + 1e-12), -1.0, 1e300, f64::MAX, -f64::MAX]
    };
    common::check_field_edges(good, &fields, validate, beyond, |name, _| {
        Error::OutOfRange(name)
    });
    let b = good.figures().unwrap();
    assert_eq!(
        b.natural_frequency_with(-1.0),
        Err(Error::Negative("attached_mass"))
    );
    assert_eq!(
        b.natural_frequency_with(f64::NAN),
        Err(Error::NonFinite("attached_mass"))
    );
    assert!(b.natural_frequency_with(0.0).unwrap() == b.natural_frequency());
    assert_eq!(b.sag(f64::NAN), Err(Error::NonFinite("load")));
    assert_eq!(b.tip_slope(f64::INFINITY), Err(Error::NonFinite("load")));
    assert_eq!(b.static_tip(f64::NAN, 0.0), Err(Error::NonFinite("load")));
    assert_eq!(b.static_tip(0.0, f64::NAN), Err(Error::NonFinite("moment")));
}

#[test]
fn perch_bodies_refuse_bad_kinds_and_axes_by_name() {
    let rigid = |d: f64| PerchBody::<f64>::new(PerchKind::Rigid { diameter: d }, [0.0, 1.0, 0.0]);
    assert!(rigid(0.05).is_ok());
    assert!(rigid(perch_model::MAX_DIAMETER).is_ok());
    assert_eq!(rigid(0.0).err(), Some(Error::NonPositive("diameter")));
    assert_eq!(rigid(f64::NAN).err(), Some(Error::NonFinite("diameter")));
    assert_eq!(rigid(100.0001).err(), Some(Error::OutOfRange("diameter")));
    let branch = PerchKind::Branch(Branch::wooden(0.035, 0.8));
    let axis = |a: [f64; 3]| PerchBody::<f32>::new(branch, a);
    assert_eq!(
        axis([0.0, 0.0, 0.0]).err(),
        Some(Error::ZeroVector("perch_axis"))
    );
    assert_eq!(
        axis([0.0, f64::NAN, 0.0]).err(),
        Some(Error::NonFinite("perch_axis"))
    );
    assert_eq!(
        axis([0.0, f64::INFINITY, 0.0]).err(),
        Some(Error::NonFinite("perch_axis"))
    );
    let huge = axis([0.0, 3e300, 4e300]).unwrap();
    assert!((huge.axis().into_inner() - Vector3::new(0.0, 0.6, 0.8)).norm() < 1e-6);
    let bad = PerchKind::Branch(Branch::wooden(0.6, 0.8));
    assert_eq!(
        PerchBody::<f64>::new(bad, [0.0, 1.0, 0.0]).err(),
        Some(Error::OutOfRange("branch_diameter"))
    );
    assert_eq!(PerchKind::Rigid { diameter: 0.05 }.diameter(), 0.05);
    assert_eq!(branch.diameter(), 0.035);
}

for_f32_f64! {
    use num_traits::{One, Zero};
    const REL: f64 = crate::common::rel(IS_F32);
    /// A tip state: deflection (vertical, horizontal) \[m\], twist \[rad\] and their rates.
    fn tip(deflection: [f64; 2], twist: f64, rate: [f64; 2], twist_rate: f64) -> TipState<T> {
        TipState {
            deflection: Vector2::new(c(deflection[0]), c(deflection[1])),
            twist: c(twist),
            deflection_rate: Vector2::new(c(rate[0]), c(rate[1])),
            twist_rate: c(twist_rate),
        }
    }

    fn branch_body(d: f64, l: f64, axis: [f64; 3]) -> PerchBody<T> {
        PerchBody::new(PerchKind::Branch(Branch::wooden(d, l)), axis).unwrap()
    }

    #[test]
    fn the_bending_directions_are_vertical_first_then_horizontal() {
        let body = branch_body(0.035, 0.8, [0.0, 2.0, 0.0]);
        let [b1, b2] = body.bending_directions();
        let tol: T = c(1e-6);
        assert!((b1.into_inner() - Vector3::z()).norm() < tol);
        assert!((b2.into_inner() - Vector3::y().cross(&Vector3::z())).norm() < tol);
        assert!((body.axis().into_inner() - Vector3::y()).norm() < tol);
        assert_eq!(body.perch().diameter(), c(0.035));
        assert!(body.is_compliant());
        // A tilted branch: b₁ is the vertical's component normal to the axis.
        let tilted = branch_body(0.035, 0.8, [0.0, 0.8, 0.6]);
        let [t1, _] = tilted.bending_directions();
        let want = Vector3::new(0.0, -0.48, 0.64) / c(0.8);
        assert!((t1.into_inner() - want).norm() < tol, "{t1:?}");
        // A vertical branch: world x.
        let vertical = branch_body(0.035, 0.8, [0.0, 0.0, -1.0]);
        let [v1, v2] = vertical.bending_directions();
        assert!((v1.into_inner() - Vector3::x()).norm() < tol);
        assert!((v2.into_inner() - Vector3::new(0.0, -1.0, 0.0)).norm() < tol, "{v2:?}");
    }

    #[test]
    fn a_rigid_perch_never_moves() {
        let body = PerchBody::<T>::new(PerchKind::Rigid { diameter: 0.05 }, [0.0, 1.0, 0.0]).unwrap();
        assert!(!body.is_compliant());
        assert_eq!(body.kind(), PerchKind::Rigid { diameter: 0.05 });
        let state = tip([0.01, -0.02], 0.1, [1.0, 2.0], 3.0);
        let load = Vector3::new(c(1.0), c(-30.0), c(5.0));
        assert_eq!(body.derivative(&state, &load, &load).unwrap(), TipState::rest());
        assert_eq!(body.pose(&state, &load).unwrap(), TipPose::fixed());
    }

    #[test]
    fn the_tip_accelerates_under_load_against_stiffness_and_damping() {
        let body = branch_body(0.035, 0.8, [0.0, 1.0, 0.0]);
        let fig = Branch::wooden(0.035, 0.8).figures().unwrap();
        let (k, m, cb) = (fig.bending_stiffness(), fig.tip_mass(), fig.bending_damping());
        let (kt, jt, ct) = (fig.torsion_stiffness(), fig.tip_polar_inertia(), fig.torsion_damping());
        let state = tip([0.002, -0.001], 0.003, [0.1, 0.2], -0.5);
        // Force along z (b₁) and x (b₂ = y × z = x), a moment about x (a × b₁ = y × z = x,
        // turning the tip toward +b₁), about −z (a × b₂ = y × x = −z) and about y (the axis).
        let force = Vector3::new(c(3.0), c(7.0), c(-20.0));
        let moment = Vector3::new(c(0.4), c(1.5), c(-0.2));
        let rate = body.derivative(&state, &force, &moment).unwrap();
        let l = 0.8;
        let want1 = (-20.0 + 1.5 / l * 0.4 - k * 0.002 - cb * 0.1) / m;
        let want2 = (3.0 + 1.5 / l * 0.2 - k * -0.001 - cb * 0.2) / m;
        let want_t = (1.5 - kt * 0.003 - ct * -0.5) / jt;
        let near = |a: T, b: f64| (crate::common::f(a) - b).abs() <= 10.0 * REL * b.abs().max(1.0);
        assert!(near(rate.deflection_rate.x, want1), "{rate:?} vs {want1}");
        assert!(near(rate.deflection_rate.y, want2), "{rate:?} vs {want2}");
        assert!(near(rate.twist_rate, want_t), "{rate:?} vs {want_t}");
        assert_eq!(rate.deflection, state.deflection_rate);
        assert_eq!(rate.twist, state.twist_rate);
    }

    #[test]
    fn the_static_tip_under_a_moment_is_the_flexibility_matrix() {
        // Where the derivative vanishes under (P, M), the deflection and pose's slope are
        // C·(P, M): δ = PL³/3EI + ML²/2EI, θ = PL²/2EI + ML/EI.
        let body = branch_body(0.05, 1.0, [0.0, 1.0, 0.0]);
        let fig = Branch::wooden(0.05, 1.0).figures().unwrap();
        let (p, m) = (-26.5, 1.2);
        let (delta, theta) = fig.static_tip(p, m).unwrap();
        let state = edited(TipState::rest(), |p| p.deflection = Vector2::new(c(delta), T::zero()));
        let force = Vector3::new(T::zero(), T::zero(), c(p));
        let moment = Vector3::new(c(m), T::zero(), T::zero());
        let rate = body.derivative(&state, &force, &moment).unwrap();
        let scale = 26.5 / fig.tip_mass();
        assert!(crate::common::f(rate.deflection_rate.x).abs() < 1e3 * REL * scale, "{rate:?}");
        let pose = body.pose(&state, &moment).unwrap();
        // The slope turns the tip about a × b₁ = x.
        let rot = pose.attitude().scaled_axis();
        assert!((crate::common::f(rot.x) - theta).abs() < 1e-3 * theta.abs() + 1e-7, "{rot:?} vs {theta}");
        assert!(crate::common::f(pose.position().z) == crate::common::f(state.deflection.x));
        // The other plane: b₂ = a × b₁ = x, the moment turning the tip toward +b₂ along
        // a × b₂ = −z; the same flexibility (a round section).
        let state = edited(TipState::rest(), |p| p.deflection = Vector2::new(T::zero(), c(delta)));
        let force = Vector3::new(c(p), T::zero(), T::zero());
        let moment = Vector3::new(T::zero(), T::zero(), c(-m));
        let rate = body.derivative(&state, &force, &moment).unwrap();
        assert!(crate::common::f(rate.deflection_rate.y).abs() < 1e3 * REL * scale, "{rate:?}");
        assert!(crate::common::f(rate.deflection_rate.x).abs() < 1e3 * REL * scale, "{rate:?}");
        let pose = body.pose(&state, &moment).unwrap();
        let rot = pose.attitude().scaled_axis();
        assert!((crate::common::f(-rot.z) - theta).abs() < 1e-3 * theta.abs() + 1e-7, "{rot:?} vs {theta}");
        assert!(crate::common::f(pose.position().x) == crate::common::f(state.deflection.y));
    }

    #[test]
    fn the_tip_rings_at_the_spec_frequency() {
        // Free vibration from a deflection, RK4 at 0.1 ms: the zero crossings' spacing is the
        // damped half period, √(k/m)·√(1 − ζ²).
        let body = branch_body(0.035, 1.2, [0.0, 1.0, 0.0]);
        let fig = Branch::wooden(0.035, 1.2).figures().unwrap();
        let mut s = TipState { deflection: Vector2::new(c(0.01), T::zero()), ..TipState::rest() };
        let h: T = c(1e-4);
        let zero = Vector3::zeros();
        let mut crossings = Vec::new();
        for i in 0..5000 {
            let k1 = body.derivative(&s, &zero, &zero).unwrap();
            let k2 = body.derivative(&s.add_scaled(&k1, h * c(0.5)), &zero, &zero).unwrap();
            let k3 = body.derivative(&s.add_scaled(&k2, h * c(0.5)), &zero, &zero).unwrap();
            let k4 = body.derivative(&s.add_scaled(&k3, h), &zero, &zero).unwrap();
            let sum = k1.to_vector() + (k2.to_vector() + k3.to_vector()) * c(2.0) + k4.to_vector();
            let next = TipState::from_vector(&(s.to_vector() + sum * (h / c(6.0))));
            if (s.deflection.x > T::zero()) != (next.deflection.x > T::zero()) {
                crossings.push(i as f64 * 1e-4);
            }
            s = next;
        }
        let half_period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        let f = 1.0 / (2.0 * half_period);
        let zeta = fig.damping_ratio();
        let want = fig.natural_frequency() * (1.0 - zeta * zeta).sqrt();
        assert!((f - want).abs() < 0.01 * want, "{f} Hz vs {want} Hz");
        // And it decays.
        assert!(s.deflection.x.abs() < c(0.01));
    }

    #[test]
    fn the_pose_follows_the_state() {
        let body = branch_body(0.035, 0.8, [0.0, 1.0, 0.0]);
        let state = tip([-0.004, 0.002], 0.01, [0.3, -0.1], 0.7);
        let pose = body.pose(&state, &Vector3::zeros()).unwrap();
        let tol: T = c(1e-6);
        assert!((pose.position() - Vector3::new(c(0.002), T::zero(), c(-0.004))).norm() < tol);
        assert!((pose.velocity() - Vector3::new(c(-0.1), T::zero(), c(0.3))).norm() < tol);
        let slope = 1.5 / 0.8;
        // About x: the slope in the z plane; about −z: in the x plane; about y: the twist.
        let w = Vector3::new(c(slope * 0.3), c(0.7), c(-slope * -0.1));
        assert!((pose.angular_velocity() - w).norm() < tol, "{:?}", pose.angular_velocity());
        let r = Vector3::new(c(slope * -0.004), c(0.01), c(-slope * 0.002));
        let rot = pose.attitude().scaled_axis();
        assert!((rot - r).norm() < c(1e-5), "{rot:?} vs {r:?}");
    }

    #[test]
    fn the_frame_change_makes_the_tip_a_perch_at_rest() {
        let body = branch_body(0.035, 0.8, [0.0, 1.0, 0.0]);
        let state = tip([-0.01, 0.003], 0.02, [-0.2, 0.05], 0.4);
        let pose = body.pose(&state, &Vector3::zeros()).unwrap();
        let q = UnitQuaternion::from_euler_angles(c(0.1), c(-0.05), c(0.2));
        let world = RelativeKinematics {
            perch: body.perch(),
            position: Vector3::new(c(0.001), c(0.01), c(-0.03)),
            velocity: Vector3::new(c(0.0), c(0.1), c(0.25)),
            attitude: q,
            angular_velocity: Vector3::new(c(0.5), c(-0.2), c(0.1)),
        };
        let rel = pose.relative(&world).unwrap();
        let tol: T = c(1e-5);
        let r = world.position - pose.position();
        assert!((pose.attitude() * rel.position - r).norm() < tol);
        let v = world.velocity - pose.velocity() - pose.angular_velocity().cross(&r);
        assert!((pose.attitude() * rel.velocity - v).norm() < tol);
        assert!(((pose.attitude() * rel.attitude).angle_to(&q)) < c(1e-5));
        let w_world = q * world.angular_velocity - pose.angular_velocity();
        assert!((q * rel.angular_velocity - w_world).norm() < tol);
        // A wrench back to the world, and its reaction on the tip.
        let w = MechanismWrench {
            force: Vector3::new(c(1.0), c(2.0), c(-30.0)),
            torque: Vector3::new(c(0.1), c(0.2), c(0.3)),
        };
        let out = pose.to_world(&w).unwrap();
        assert!((out.force - pose.attitude() * w.force).norm() < tol);
        assert!((out.torque - pose.attitude() * w.torque).norm() < tol);
        let (f, m) = pose.reaction(&out, &world.position).unwrap();
        assert_eq!(f, -out.force);
        assert!((m + out.torque + r.cross(&out.force)).norm() < tol);
        // At rest, the frame change is the identity.
        let fixed = TipPose::fixed();
        assert_eq!(fixed.relative(&world).unwrap(), world);
    }

    #[test]
    fn tip_laws_refuse_garbage_by_name() {
        let body = branch_body(0.035, 0.8, [0.0, 1.0, 0.0]);
        let zero = Vector3::<T>::zeros();
        let ok = TipState::<T>::rest();
        let limit: T = c(MAX_KINEMATIC);
        let mut edge = ok;
        edge.twist_rate = limit;
        edge.deflection.x = -limit;
        assert!(body.derivative(&edge, &zero, &zero).is_ok());
        let load_edge = Vector3::new(c(MAX_TIP_LOAD), c(-MAX_TIP_LOAD), T::zero());
        assert!(body.derivative(&ok, &load_edge, &load_edge).is_ok());
        for bad in [f64::NAN, f64::INFINITY, 1e39, 1e300, -f64::MAX] {
            let b: T = c(bad);
            let state_error = if b.is_finite() { Error::OutOfRange("tip_state") } else { Error::NonFinite("tip_state") };
            for i in 0..6 {
                let mut v = ok.to_vector();
                v[i] = b;
                let s = TipState::from_vector(&v);
                assert_eq!(body.derivative(&s, &zero, &zero), Err(state_error));
                assert_eq!(body.pose(&s, &zero), Err(state_error));
            }
            let load = Vector3::new(T::zero(), b, T::zero());
            let load_error = |n| if b.is_finite() { Error::OutOfRange(n) } else { Error::NonFinite(n) };
            assert_eq!(body.derivative(&ok, &load, &zero), Err(load_error("force")));
            assert_eq!(body.derivative(&ok, &zero, &load), Err(load_error("moment")));
            assert_eq!(body.pose(&ok, &load), Err(load_error("moment")));
            let pose = TipPose::<T>::fixed();
            let w = MechanismWrench { force: load, torque: zero };
            assert_eq!(pose.to_world(&w), Err(load_error("force")));
            assert_eq!(pose.reaction(&w, &zero), Err(load_error("force")));
            let w = MechanismWrench { force: zero, torque: load };
            assert_eq!(pose.to_world(&w), Err(load_error("moment")));
            assert_eq!(pose.reaction(&w, &zero), Err(load_error("moment")));
            assert!(pose.reaction(&MechanismWrench::zero(), &load).is_err());
        }
        // Just beyond the edges.
        let beyond: T = c(MAX_KINEMATIC * 1.001);
        let mut s = ok;
        s.twist = beyond;
        assert_eq!(body.derivative(&s, &zero, &zero), Err(Error::OutOfRange("tip_state")));
        let over = Vector3::new(c(MAX_TIP_LOAD * 1.001), T::zero(), T::zero());
        assert_eq!(body.derivative(&ok, &over, &zero), Err(Error::OutOfRange("force")));
        // The frame change refuses bad kinematics.
        let mut world = RelativeKinematics {
            perch: Perch::horizontal_y(c(0.035)).unwrap(),
            position: zero,
            velocity: zero,
            attitude: UnitQuaternion::identity(),
            angular_velocity: zero,
        };
        world.velocity.x = c(f64::NAN);
        assert_eq!(TipPose::<T>::fixed().relative(&world), Err(Error::NonFinite("velocity")));
        // A result beyond the range (a far mount seen from a displaced tip) is refused too.
        world.velocity.x = limit;
        let fast = body
            .pose(&TipState { deflection_rate: Vector2::new(T::zero(), c(-1.0)), ..ok }, &zero)
            .unwrap();
        assert_eq!(fast.relative(&world), Err(Error::OutOfRange("velocity")));
    }

    #[test]
    fn add_scaled_is_an_integrator_stage() {
        let a = TipState::<T> {
            deflection: Vector2::new(c(1.0), c(2.0)),
            twist: c(3.0),
            deflection_rate: Vector2::new(c(4.0), c(5.0)),
            twist_rate: c(6.0),
        };
        let b = a.add_scaled(&a, c(0.5));
        assert_eq!(b.to_vector(), a.to_vector() * c(1.5));
        assert_eq!(TipState::from_vector(&a.to_vector()), a);
    }
}
