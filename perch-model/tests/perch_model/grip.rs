//! The grip that slips about the perch: a torsional spring up to the friction slip torque
//! μ·F(d)·d/2, Coulomb sliding beyond it (a Jenkins element: elastic unloading after a slide),
//! and the strips' bending stiffness (not a clamp) about the two normal axes.

use nalgebra::{UnitQuaternion, Vector3};
use perch_model::grip::{GripSlip, SlipGains, slide, slip_excess, slipping_joint_wrench};
use perch_model::laws::{GripPoint, JointGains};
use perch_model::{
    Error, GripCapacity, Material, Mechanism, RelativeKinematics, SlippingGrip, State,
};

const D: f64 = 0.05;

fn gains<T: nalgebra::RealField + Copy>() -> SlipGains<T> {
    let p = SlippingGrip::paper();
    SlipGains {
        torsion_stiffness: crate::common::c(p.torsion_stiffness),
        torsion_damping: crate::common::c(p.torsion_damping),
        bending_stiffness: crate::common::c(p.bending_stiffness),
        bending_damping: crate::common::c(p.bending_damping),
    }
}

/// The paper's slipping grip built up to `build_up` under the slip torque `slip_torque`.
fn law<T: nalgebra::RealField + Copy>(build_up: T, slip_torque: T) -> GripSlip<T> {
    GripSlip {
        gains: gains(),
        build_up,
        slip_torque,
    }
}

fn translation<T: nalgebra::RealField + Copy>() -> JointGains<T> {
    JointGains {
        stiffness: crate::common::c(5e3),
        damping: crate::common::c(50.0),
        torsion_stiffness: crate::common::c(10.0),
        torsion_damping: crate::common::c(0.2),
        clamp_stiffness: crate::common::c(30.0),
        clamp_damping: crate::common::c(1.0),
    }
}

/// The grip on a y-axis bar under the mount point, reference attitude level.
fn grip<T: nalgebra::RealField + Copy>() -> GripPoint<T> {
    GripPoint {
        anchor: Vector3::new(T::zero(), T::zero(), crate::common::c(-0.5 * D)),
        normal: -Vector3::z_axis(),
        axis: Vector3::y_axis(),
        attitude: UnitQuaternion::identity(),
    }
}

/// The mount point at the anchor, turned by `rotation` (axis-angle vector, world) from the
/// reference.
fn turned<T: nalgebra::RealField + Copy>(rotation: Vector3<f64>) -> RelativeKinematics<T> {
    let mut kin = crate::common::below::<T>(D, 0.0);
    kin.attitude = UnitQuaternion::from_scaled_axis(rotation.map(crate::common::c::<T>));
    kin
}

for_f32_f64! {
    use num_traits::{One, Zero};
    use super::{gains, grip, law, translation, turned};

    #[test]
    fn below_the_slip_torque_the_grip_is_a_torsion_spring() {
        let slip: T = c(0.5);
        for theta in [-0.04, -0.01, 0.0, 0.02, 0.049] {
            let kin = turned::<T>(Vector3::new(0.0, theta, 0.0));
            let w = slipping_joint_wrench(&kin, &grip(), &translation(), &law(T::one(), slip)).unwrap();
            // 2 sin(θ/2) as the joint measures the angle.
            let measured = 2.0 * (0.5 * theta).sin();
            assert!((f(w.torque.y) + 10.0 * measured).abs() < 1e-5, "θ {theta}: {}", w.torque.y);
            assert!(f(w.torque.x).abs() < 1e-6 && f(w.torque.z).abs() < 1e-6);
            assert_eq!(slip_excess(&kin, &grip(), &law(T::one(), slip)).unwrap(), T::zero());
        }
    }

    #[test]
    fn beyond_the_slip_torque_it_transmits_the_slip_torque_and_slides_by_the_excess() {
        let slip: T = c(0.3);
        for theta in [0.05, 0.2, -0.1] {
            let kin = turned::<T>(Vector3::new(0.0, theta, 0.0));
            let w = slipping_joint_wrench(&kin, &grip(), &translation(), &law(T::one(), slip)).unwrap();
            assert!((f(w.torque.y).abs() - 0.3).abs() < 1e-6, "θ {theta}: {}", w.torque.y);
            assert!(f(w.torque.y) * theta < 0.0, "the torque opposes the twist");
            let excess = slip_excess(&kin, &grip(), &law(T::one(), slip)).unwrap();
            let measured = 2.0 * (0.5 * theta).sin();
            let want = measured - measured.signum() * 0.03;
            assert!((f(excess) - want).abs() < 1e-5, "θ {theta}: excess {excess:?}, want {want}");
            // After the slide the spring sits at the slip limit and slides no further.
            let (slid, angle) = slide(&kin, &grip(), &law(T::one(), slip)).unwrap();
            // (2 sin(Δφ/2): Δφ to third order.)
            let true_excess = 2.0 * (0.5 * (theta - theta.signum() * 2.0 * (0.015f64).asin())).sin();
            assert!((f(angle) - true_excess).abs() < 1e-4 * theta.abs().max(0.1), "slid {angle:?}, want {true_excess}");
            let w2 = slipping_joint_wrench(&kin, &slid, &translation(), &law(T::one(), slip)).unwrap();
            assert!((f(w2.torque.y).abs() - 0.3).abs() < 1e-5, "after the slide: {}", w2.torque.y);
            let again = slip_excess(&kin, &slid, &law(T::one(), slip)).unwrap();
            assert!(f(again).abs() < 1e-5, "slides again by {again:?}");
            // The anchor stays on the surface.
            assert!((f(slid.anchor.norm()) - 0.5 * D).abs() < 1e-6);
        }
    }

    #[test]
    fn about_the_normal_axes_the_strips_bend_instead_of_clamping() {
        for axis in [Vector3::x(), Vector3::z()] {
            let kin = turned::<T>(axis * 0.02);
            let w = slipping_joint_wrench(&kin, &grip(), &translation(), &law(T::one(), c(0.5))).unwrap();
            let about = f(w.torque.dot(&axis.map(c)));
            let measured = 2.0 * 0.01f64.sin();
            // 3 N·m/rad [est], not the clamp's 30.
            assert!((about + 3.0 * measured).abs() < 1e-5, "about {axis:?}: {about}");
            assert!(f(w.torque.y).abs() < 1e-6);
            // The build-up scales it.
            let half = slipping_joint_wrench(&kin, &grip(), &translation(), &law(c(0.5), c(0.5))).unwrap();
            assert!((f(half.torque.dot(&axis.map(c))) - 0.5 * about).abs() < 1e-6);
        }
    }

    #[test]
    fn the_grip_laws_refuse_garbage_by_name() {
        let kin = turned::<T>(Vector3::new(0.0, 0.01, 0.0));
        let call = |build: f64, slip: f64| slipping_joint_wrench(&kin, &grip(), &translation(), &law(c(build), c(slip)));
        assert_eq!(call(f64::NAN, 0.1), Err(Error::NonFinite("build_up")));
        assert_eq!(call(1.5, 0.1), Err(Error::OutOfRange("build_up")));
        assert_eq!(call(1.0, -0.1), Err(Error::OutOfRange("slip_torque")));
        assert_eq!(call(1.0, f64::INFINITY), Err(Error::NonFinite("slip_torque")));
        // Finite and absurd: the largest value of the float type is out of range, not Ok.
        let huge = T::MAX;
        let absurd = |build: T, slip: T| {
            let law = law(build, slip);
            (
                slipping_joint_wrench(&kin, &grip(), &translation(), &law),
                slip_excess(&kin, &grip(), &law).err(),
                slide(&kin, &grip(), &law).err(),
            )
        };
        for (build, slip, name) in [(huge, c(0.1), "build_up"), (T::one(), huge, "slip_torque")] {
            let (wrench, excess, slid) = absurd(build, slip);
            assert_eq!(wrench, Err(Error::OutOfRange(name)));
            assert_eq!((excess, slid), (Some(Error::OutOfRange(name)), Some(Error::OutOfRange(name))));
        }
        let mut g = gains::<T>();
        g.bending_stiffness = c(-1.0);
        assert_eq!(g.validate(), Err(Error::OutOfRange("grip_bending_stiffness")));
        let bent = GripSlip { gains: g, ..law(T::one(), c(0.1)) };
        assert_eq!(bent.validate(), Err(Error::OutOfRange("grip_bending_stiffness")));
        assert_eq!(slide(&kin, &grip(), &bent), Err(Error::OutOfRange("grip_bending_stiffness")));
        let mut bad = SlippingGrip::paper();
        bad.torsion_damping = f64::NAN;
        assert_eq!(bad.validate(), Err(Error::NonFinite("grip_torsion_damping")));
    }

    /// The mechanism held on a 50 mm bar while the airframe turns steadily about the perch
    /// axis: the torque about the axis rises as the spring's, saturates at μ·F(d)·d/2, the grip
    /// slides (Coulomb) by the rotation less the elastic twist, and on reversal unloads
    /// elastically before it slides back (a Jenkins element), never breaking the grip.
    #[test]
    fn the_mechanism_slides_about_the_perch_at_the_slip_torque() {
        let mut m = Mechanism::<T>::physical(Material::PlanedWood).unwrap();
        let mut kin = crate::common::below::<T>(D, 0.0);
        crate::common::close_on(&mut m, &kin, 1e-3);
        for _ in 0..30 {
            m.step(c(1e-3), &kin).unwrap();
        }
        assert_eq!(m.state(), State::Gripped);
        let tau_s = 0.5 * f(m.capacity(c(D))) * 0.5 * D;
        assert!((f(m.slip_torque()) - tau_s).abs() < 1e-4 * tau_s.max(1.0));
        let rate = 0.5; // rad/s about +y
        let (mut angle, mut peak) = (0.0f64, 0.0f64);
        let mut torque = 0.0;
        for _ in 0..400 {
            angle += rate * 1e-3;
            kin.attitude = UnitQuaternion::from_scaled_axis(Vector3::new(T::zero(), c(angle), T::zero()));
            kin.angular_velocity = Vector3::new(T::zero(), c(rate), T::zero());
            torque = f(m.step(c(1e-3), &kin).unwrap().torque.y);
            peak = peak.max(-torque);
        }
        assert_eq!(m.state(), State::Gripped);
        assert!(peak <= tau_s * (1.0 + 1e-5), "peak {peak} over the slip torque {tau_s}");
        assert!((-torque - tau_s).abs() < 1e-3 * tau_s, "sliding torque {torque}");
        // The spring alone reaches the slip torque (the damper's 0.2·ω adds to it, clamped).
        let elastic = 2.0 * (0.5 * tau_s / 10.0).asin();
        eprintln!("τ_s {tau_s:.4} N·m, turned {angle:.4} rad, slid {:?}, last torque {torque:.4}", m.slip_angle());
        assert!((f(m.slip_angle()) - (angle - elastic)).abs() < 2e-3, "slid {:?} of {angle}", m.slip_angle());
        // Reverse: the spring unloads first (no slide within 2·τ_s/k_t of travel back).
        let slid = f(m.slip_angle());
        for _ in 0..20 {
            angle -= rate * 1e-3;
            kin.attitude = UnitQuaternion::from_scaled_axis(Vector3::new(T::zero(), c(angle), T::zero()));
            kin.angular_velocity = Vector3::new(T::zero(), c(-rate), T::zero());
            m.step(c(1e-3), &kin).unwrap();
        }
        assert!((f(m.slip_angle()) - slid).abs() < 1e-6, "slid on unloading");
    }

    #[test]
    fn the_slip_torque_follows_the_material_and_the_diameter() {
        for material in [Material::PlanedWood, Material::Wood, Material::SteelPipe, Material::SteelWireRope, Material::Pvc] {
            for d in [0.035, 0.05, 0.085] {
                let mut m = Mechanism::<T>::physical(material).unwrap();
                let kin = crate::common::below::<T>(d, 0.0);
                crate::common::close_on(&mut m, &kin, 1e-3);
                for _ in 0..30 {
                    m.step(c(1e-3), &kin).unwrap();
                }
                let f_d = f(m.capacity_model().capacity(c(d)));
                let want = material.friction() * f_d * 0.5 * d;
                assert!((f(m.slip_torque()) - want).abs() < 1e-4 * want, "{material:?} {d}");
            }
        }
    }
}

/// The capacity scales with the material through β = 0.8π·μ/μ_ref; planed wood is the paper's
/// model itself, and its slip torques at 35 and 85 mm (0.23 and 0.56 N·m) lie about the
/// spec's ≈ 0.3–0.7 N·m.
#[test]
fn the_material_capacity_and_the_spec_slip_torques() {
    let paper = perch_model::PinchCapstan::<f64>::paper();
    let planed = Material::PlanedWood.capacity::<f64>().unwrap();
    assert_eq!(planed, paper);
    for d in [0.035, 0.085] {
        let tau = 0.5 * paper.capacity(d) * 0.5 * d;
        eprintln!(
            "planed wood, {:.0} mm: F {:.2} N, slip torque {tau:.3} N·m",
            d * 1e3,
            paper.capacity(d)
        );
        assert!((0.2..0.7).contains(&tau));
    }
    for m in Material::TABLE {
        let cap = m.capacity::<f64>().unwrap();
        let (lo, hi) = m.friction_range();
        assert!(lo <= m.friction() && m.friction() <= hi, "{m:?}");
        assert!(m.provenance().starts_with("[est]"));
        let more = m.friction() > perch_model::REFERENCE_FRICTION;
        assert_eq!(cap.capacity(0.05) > paper.capacity(0.05), more, "{m:?}");
        eprintln!(
            "{m:?}: μ {:.2}, F(35/50/85 mm) {:.1}/{:.1}/{:.1} N (weight 26.5 N)",
            m.friction(),
            cap.capacity(0.035),
            cap.capacity(0.05),
            cap.capacity(0.085)
        );
    }
    assert_eq!(
        Material::Custom(0.0).validate(),
        Err(Error::OutOfRange("friction"))
    );
    assert_eq!(
        Material::Custom(f64::NAN).validate(),
        Err(Error::NonFinite("friction"))
    );
    assert!(Mechanism::<f64>::physical(Material::Custom(2.5)).is_err());
}

/// Each material's μ, its range and its provenance are the module table's, and a custom μ is
/// its own range.
#[test]
fn the_material_table_is_the_documented_one() {
    let table = [
        (
            Material::Wood,
            0.60,
            0.5,
            0.8,
            "[est] rubber on dry bark [1, 2]",
        ),
        (
            Material::PlanedWood,
            0.50,
            0.4,
            0.8,
            "[est] planed wood, the reference [2]",
        ),
        (
            Material::SteelPipe,
            0.45,
            0.4,
            0.6,
            "[est] rubber on dry galvanised steel [1, 2]",
        ),
        (
            Material::SteelWireRope,
            0.35,
            0.25,
            0.45,
            "[est] rubber on lubricated steel wire [2]; grooves not modelled",
        ),
        (
            Material::Pvc,
            0.40,
            0.3,
            0.5,
            "[est] rubber on smooth PVC [2]",
        ),
        (
            Material::Aluminium,
            0.45,
            0.4,
            0.6,
            "[est] rubber on dry aluminium [2]",
        ),
        (
            Material::Cardboard,
            0.55,
            0.5,
            0.7,
            "[est] rubber on dry cardboard [2]",
        ),
        (Material::Ptfe, 0.15, 0.1, 0.2, "[est] rubber on PTFE [2]"),
    ];
    assert_eq!(table.len(), Material::TABLE.len());
    for ((m, mu, lo, hi, provenance), listed) in table.into_iter().zip(Material::TABLE) {
        assert_eq!(m, listed);
        assert_eq!(m.friction(), mu, "{m:?}");
        assert_eq!(m.friction_range(), (lo, hi), "{m:?}");
        assert_eq!(m.provenance(), provenance, "{m:?}");
        assert_eq!(
            m.capacity_scale(),
            mu / perch_model::REFERENCE_FRICTION,
            "{m:?}"
        );
    }
    let custom = Material::Custom(0.7);
    assert_eq!(custom.friction(), 0.7);
    assert_eq!(custom.friction_range(), (0.7, 0.7));
    assert_eq!(custom.provenance(), "given");
}

/// Half built up, the spring is half as stiff: it slips at twice the twist, and the slide
/// leaves it at that limit (the spring is `k_t·build_up`, not `k_t/build_up`).
#[test]
fn half_built_up_the_grip_slips_at_twice_the_twist() {
    let (build, slip, theta) = (0.5, 0.3, 0.2);
    let kin = turned::<f64>(Vector3::new(0.0, theta, 0.0));
    let measured = 2.0 * (0.5 * theta).sin();
    // The limit twist: 0.3 N·m / (10 N·m/rad · 0.5) = 0.06 rad.
    let limit = slip / (10.0 * build);
    let excess = slip_excess(&kin, &grip(), &law(build, slip)).unwrap();
    assert!(
        (excess - (measured - limit)).abs() < 1e-12,
        "excess {excess}"
    );
    let (slid, angle) = slide(&kin, &grip(), &law(build, slip)).unwrap();
    let true_excess = 2.0 * (0.5 * (theta - 2.0 * (0.5 * limit).asin())).sin();
    assert!(
        (angle - true_excess).abs() < 1e-4,
        "slid {angle}, want {true_excess}"
    );
    let w = slipping_joint_wrench(&kin, &slid, &translation(), &law(build, slip)).unwrap();
    assert!(
        (w.torque.y + slip).abs() < 1e-9,
        "after the slide: {}",
        w.torque.y
    );
    assert!(slip_excess(&kin, &slid, &law(build, slip)).unwrap().abs() < 1e-9);
    // Below the limit (half the stiffness, the same twist) it does not slide.
    let small = turned::<f64>(Vector3::new(0.0, 0.05, 0.0));
    assert_eq!(slip_excess(&small, &grip(), &law(build, slip)), Ok(0.0));
    let (same, none) = slide(&small, &grip(), &law(build, slip)).unwrap();
    assert_eq!((same, none), (grip(), 0.0));
    let w = slipping_joint_wrench(&small, &grip(), &translation(), &law(build, slip)).unwrap();
    let m = 2.0 * 0.025f64.sin();
    assert!(
        (w.torque.y + 10.0 * build * m).abs() < 1e-12,
        "{}",
        w.torque.y
    );
    // The other sign slides the other way by the same excess.
    let back = turned::<f64>(Vector3::new(0.0, -theta, 0.0));
    let excess = slip_excess(&back, &grip(), &law(build, slip)).unwrap();
    assert!(
        (excess + (measured - limit)).abs() < 1e-12,
        "excess {excess}"
    );
    let (slid, angle) = slide(&back, &grip(), &law(build, slip)).unwrap();
    assert!((angle + true_excess).abs() < 1e-4, "slid {angle}");
    let w = slipping_joint_wrench(&back, &slid, &translation(), &law(build, slip)).unwrap();
    assert!(
        (w.torque.y - slip).abs() < 1e-9,
        "after the slide: {}",
        w.torque.y
    );
}

/// Exactly a half turn about the perch (w = 0) is taken the way a turn just short of it goes
/// (w → 0⁺, θ = +2): the slipping grip's torque is −slip_torque and it slides forward.
#[test]
fn a_half_turn_about_the_perch_is_taken_from_below() {
    let slip = 0.3;
    let mut kin = turned::<f64>(Vector3::zeros());
    kin.attitude = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(0.0, 0.0, 1.0, 0.0));
    let w = slipping_joint_wrench(&kin, &grip(), &translation(), &law(1.0, slip)).unwrap();
    assert!(
        (w.torque - Vector3::new(0.0, -slip, 0.0)).norm() < 1e-12,
        "{}",
        w.torque
    );
    let excess = slip_excess(&kin, &grip(), &law(1.0, slip)).unwrap();
    assert!((excess - (2.0 - slip / 10.0)).abs() < 1e-12, "{excess}");
    let (_, slid) = slide(&kin, &grip(), &law(1.0, slip)).unwrap();
    assert!(slid > 0.0, "{slid}");
    let mut short = kin;
    short.attitude =
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), core::f64::consts::PI - 1e-6);
    let just_short =
        slipping_joint_wrench(&short, &grip(), &translation(), &law(1.0, slip)).unwrap();
    assert!((just_short.torque - w.torque).norm() < 1e-9);
    let short_excess = slip_excess(&short, &grip(), &law(1.0, slip)).unwrap();
    assert!((short_excess - excess).abs() < 1e-6);
}

/// A rotation and its negated quaternion (the same attitude, `w < 0`) give the same torque
/// and the same slide: the twist is measured the short way round.
#[test]
fn a_negated_quaternion_is_the_same_twist() {
    let slip = 0.3;
    for theta in [0.02, -0.03, 0.2, -0.25] {
        let kin = turned::<f64>(Vector3::new(0.0, theta, 0.0));
        let mut neg = kin;
        neg.attitude = UnitQuaternion::new_unchecked(-kin.attitude.into_inner());
        assert!(neg.attitude.w < 0.0);
        for build in [1.0, 0.5] {
            let a =
                slipping_joint_wrench(&kin, &grip(), &translation(), &law(build, slip)).unwrap();
            let b =
                slipping_joint_wrench(&neg, &grip(), &translation(), &law(build, slip)).unwrap();
            assert!(
                (a.torque - b.torque).norm() < 1e-12,
                "θ {theta}: {} against {}",
                a.torque,
                b.torque
            );
            assert!(a.torque.y * theta < 0.0);
            let ea = slip_excess(&kin, &grip(), &law(build, slip)).unwrap();
            let eb = slip_excess(&neg, &grip(), &law(build, slip)).unwrap();
            assert!((ea - eb).abs() < 1e-12);
            let (_, sa) = slide(&kin, &grip(), &law(build, slip)).unwrap();
            let (_, sb) = slide(&neg, &grip(), &law(build, slip)).unwrap();
            assert!((sa - sb).abs() < 1e-12);
        }
    }
    // About a normal axis too (the bending part).
    let kin = turned::<f64>(Vector3::new(0.03, 0.0, 0.0));
    let mut neg = kin;
    neg.attitude = UnitQuaternion::new_unchecked(-kin.attitude.into_inner());
    let a = slipping_joint_wrench(&kin, &grip(), &translation(), &law(1.0, slip)).unwrap();
    let b = slipping_joint_wrench(&neg, &grip(), &translation(), &law(1.0, slip)).unwrap();
    assert!((a.torque - b.torque).norm() < 1e-12 && a.torque.x < 0.0);
}

/// `rotated_about_axis(a)` turns the anchor, the normal and the reference attitude together
/// about the perch axis by 2·atan(a/2) (the normalised quaternion `(1, axis·a/2)`).
#[test]
fn rotated_about_axis_turns_the_grip_by_twice_the_half_angle() {
    let g = grip::<f64>();
    for a in [0.1, -0.3, 1.0] {
        let turned = g.rotated_about_axis(a);
        let phi = 2.0 * (0.5 * a).atan();
        let want = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), phi);
        assert!(
            (turned.anchor - want * g.anchor).norm() < 1e-12,
            "{a}: {}",
            turned.anchor
        );
        assert!((turned.normal.into_inner() - want * g.normal.into_inner()).norm() < 1e-12);
        assert!(turned.attitude.angle_to(&(want * g.attitude)) < 1e-9);
        assert_eq!(turned.axis, g.axis);
    }
}
