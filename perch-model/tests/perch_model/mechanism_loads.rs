//! The mechanism under load: impact, joint, hanging, escape, strip reaction, frames (split from
//! `mechanism.rs`).

use crate::common::{MASS, PointMass, W, below, close_on};
use nalgebra::{UnitQuaternion, Vector3};
use perch_model::{
    Error, GripCapacity, MAX_STEP, Mechanism, MechanismParams, MechanismWrench, Perch,
    PinchCapstan, RelativeKinematics, SplitLogNormal, State,
};
use proptest::prelude::*;

for_f32_f64! {
    use num_traits::{One, Zero};
    // ------------------------------------------------------------------ impact

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(12))]

        /// A free 2.7 kg mass rising into the bar at v0: the contact impulse is m (1 + e) v0 and
        /// the rebound e v0 (for a restitution e in 0.15–0.6), the contact lasts the
        /// closed-form time.
        #[test]
        fn impact_impulse_matches_the_restitution_model(v0 in 0.1f64..1.0, e in 0.15f64..0.6) {
            let p = MechanismParams { restitution: e, ..MechanismParams::paper_mechanism() };
            let mut m = Mechanism::<T>::new(&p, PinchCapstan::paper()).unwrap();
            let mut body = PointMass { kin: below::<T>(0.05, 1e-4), mass: c(MASS) };
            body.kin.velocity.z = c(v0);
            let dt = 2e-6 / v0.min(0.5);
            let (mut impulse, mut peak, mut t_on, mut t_off) = (0.0f64, 0.0f64, None, None);
            let mut t = 0.0;
            while t < 0.2 {
                let w = body.step(&mut m, c(dt), Vector3::zeros());
                let fz = f(w.force.z);
                prop_assert!(f(w.force.x).abs() < 1e-9 && fz <= 0.0);
                impulse += fz * dt;
                peak = peak.max(-fz);
                if fz < 0.0 && t_on.is_none() { t_on = Some(t); }
                if fz == 0.0 && t_on.is_some() && t_off.is_none() { t_off = Some(t); }
                t += dt;
            }
            let rebound = -f(body.kin.velocity.z);
            prop_assert!((rebound / (e * v0) - 1.0).abs() < 0.03, "rebound {rebound} vs {}", e * v0);
            prop_assert!((-impulse / (MASS * (1.0 + e) * v0) - 1.0).abs() < 0.01, "impulse {impulse}");
            prop_assert_eq!(m.state(), State::Armed);
            // Contact duration: omega_d t_e = atan2(2 zeta sqrt(1 - zeta^2), 2 zeta^2 - 1).
            let zeta = f(m.contact_damping()) / (2.0 * (2e4f64 * MASS).sqrt());
            let wd = (2e4f64 / MASS).sqrt() * (1.0 - zeta * zeta).sqrt();
            let te = (2.0 * zeta * (1.0 - zeta * zeta).sqrt()).atan2(2.0 * zeta * zeta - 1.0) / wd;
            let dur = t_off.unwrap() - t_on.unwrap();
            prop_assert!((dur - te).abs() < 2e-4, "duration {dur} vs {te}");
            prop_assert!(peak > 0.0);
        }
    }

    #[test]
    fn impact_at_the_spec_approach_speed() {
        // 0.3 m/s: spec 50-85 N peak, ~0.8-1.0 N s.
        let mut m = Mechanism::<T>::paper();
        let mut body = PointMass { kin: below::<T>(0.05, 1e-5), mass: c(MASS) };
        body.kin.velocity.z = c(0.3);
        let (mut impulse, mut peak) = (0.0f64, 0.0f64);
        for _ in 0..20_000 {
            let w = body.step(&mut m, c(5e-6), Vector3::zeros());
            impulse -= f(w.force.z) * 5e-6;
            peak = peak.max(-f(w.force.z));
        }
        assert!((50.0..=85.0).contains(&peak), "peak {peak}");
        assert!((impulse - 2.7 * 1.25 * 0.3).abs() < 0.01, "impulse {impulse}");
    }

    // ------------------------------------------------------------------ joint

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]

        /// A static pull of k x on the built grip: held below the capacity, slips above it.
        #[test]
        fn joint_holds_below_capacity_and_slips_above(
            d_mm in 36.0f64..84.0,
            ratio in prop_oneof![0.2f64..0.97, 1.03f64..3.0],
            axial in any::<bool>(),
        ) {
            let d = d_mm * 1e-3;
            let kin = below::<T>(d, 0.01);
            let mut m = Mechanism::<T>::paper();
            close_on(&mut m, &kin, 1e-3);
            for _ in 0..20 {
                m.step(c(1e-3), &kin).unwrap();
            }
            let cap = f(m.capacity_now());
            prop_assert!((cap - f(m.capacity(c(d)))).abs() < 1e-6 * cap);
            let x = ratio * cap / 5e3;
            let mut pulled = kin;
            if axial { pulled.position.y += c(x) } else { pulled.position.z -= c(x) }
            let w = m.step(c(1e-3), &pulled).unwrap();
            if ratio < 1.0 {
                prop_assert_eq!(m.state(), State::Gripped);
                prop_assert!((f(m.load()) / (ratio * cap) - 1.0).abs() < 1e-3);
                let restoring = if axial { -f(w.force.y) } else { f(w.force.z) };
                prop_assert!((restoring / (ratio * cap) - 1.0).abs() < 1e-3);
            } else {
                prop_assert_eq!(m.state(), State::Slipped);
                prop_assert!(!m.is_holding());
                prop_assert_eq!(f(w.force.norm()), 0.0);
            }
        }
    }

    #[test]
    fn joint_pushes_only_through_the_contact() {
        let kin = below::<T>(0.05, 0.01);
        let mut m = Mechanism::<T>::paper();
        close_on(&mut m, &kin, 1e-3);
        for _ in 0..20 {
            m.step(c(1e-3), &kin).unwrap();
        }
        // Pushed 5 mm toward the bar (still 5 mm short of it): no force from the strips.
        let mut pushed = kin;
        pushed.position.z += c(0.005);
        assert_eq!(f(m.wrench(&pushed).unwrap().force.norm()), 0.0);
        // Pushed 2 mm into the bar: the Kelvin-Voigt contact pushes back, k * 2 mm.
        pushed.position.z += c(0.007);
        let w = m.wrench(&pushed).unwrap();
        assert!((f(w.force.z) + 2e4 * 0.002).abs() < 0.05, "{}", f(w.force.z));
        // Rolled about the perch axis by 0.02 rad: restoring torque -10 N m/rad * angle.
        let mut rolled = kin;
        rolled.attitude = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), c(0.02));
        let w = m.wrench(&rolled).unwrap();
        assert!((f(w.torque.y) + 10.0 * 0.02).abs() < 1e-4, "{}", f(w.torque.y));
        let mut spinning = kin;
        spinning.angular_velocity.y = c(1.0);
        assert!((f(m.wrench(&spinning).unwrap().torque.y) + 0.2).abs() < 1e-5);
        // Yawed (about the vertical, normal to the perch) by 0.02 rad: the wrapped strips
        // clamp it, -30 N m/rad * angle; and a yaw rate is damped, -1 N m s/rad.
        let mut yawed = kin;
        yawed.attitude = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), c(0.02));
        let w = m.wrench(&yawed).unwrap();
        assert!((f(w.torque.z) + 30.0 * 0.02).abs() < 1e-4, "{}", f(w.torque.z));
        assert!(f(w.torque.y).abs() < 1e-6 && f(w.torque.x).abs() < 1e-6);
        let mut yawing = kin;
        yawing.angular_velocity.z = c(1.0);
        assert!((f(m.wrench(&yawing).unwrap().torque.z) + 1.0).abs() < 1e-5);
    }

    /// Hanging under its own weight (rotors spun down over 1 s): held on 37-83 mm perches,
    /// never held outside 35-85 mm; for both capacity models.
    fn hang<C: GripCapacity<T>>(mut m: Mechanism<T, C>, d: f64) -> State {
        let mut body = PointMass { kin: below::<T>(d, 0.005), mass: c(MASS) };
        close_on(&mut m, &body.kin, 1e-3);
        if m.state() != State::Gripped {
            return m.state();
        }
        for i in 0..1500 {
            body.step(&mut m, c(1e-3), spin_down(f64::from(i) * 1e-3));
            if m.state() != State::Gripped {
                break;
            }
        }
        m.state()
    }

    /// Thrust minus weight while the rotors spin down smoothly over 1 s (a cosine ramp, so the
    /// lightly damped joint, zeta ~ 0.2, is loaded quasi-statically).
    fn spin_down(t: f64) -> Vector3<T> {
        let thrust = W * 0.5 * (1.0 + (std::f64::consts::PI * t.min(1.0)).cos());
        Vector3::new(T::zero(), T::zero(), c(thrust - W))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        #[test]
        fn perch_inside_the_range_holds_the_drone(d_mm in 37.0f64..83.0, lognormal in any::<bool>()) {
            let state = if lognormal {
                hang(Mechanism::new(&MechanismParams::paper_mechanism(), SplitLogNormal::<T>::paper_fit()).unwrap(), d_mm * 1e-3)
            } else {
                hang(Mechanism::<T>::paper(), d_mm * 1e-3)
            };
            prop_assert_eq!(state, State::Gripped);
        }

        #[test]
        fn perch_outside_the_range_is_not_held(
            d_mm in prop_oneof![20.0f64..34.8, 85.2f64..130.0],
            lognormal in any::<bool>(),
        ) {
            let state = if lognormal {
                hang(Mechanism::new(&MechanismParams::paper_mechanism(), SplitLogNormal::<T>::paper_fit()).unwrap(), d_mm * 1e-3)
            } else {
                hang(Mechanism::<T>::paper(), d_mm * 1e-3)
            };
            prop_assert!(matches!(state, State::Slipped | State::FreeClosed), "{:?}", state);
        }
    }

    #[test]
    fn hanging_equilibrium_sags_by_weight_over_stiffness() {
        let mut m = Mechanism::<T>::paper();
        let mut body = PointMass { kin: below::<T>(0.05, 0.005), mass: c(MASS) };
        close_on(&mut m, &body.kin, 1e-3);
        let z0 = f(body.kin.position.z);
        for i in 0..4000 {
            body.step(&mut m, c(1e-3), spin_down(f64::from(i) * 1e-3));
        }
        assert_eq!(m.state(), State::Gripped);
        let sag = z0 - f(body.kin.position.z);
        assert!((sag - W / 5e3).abs() < 2e-5, "sag {sag}");
        assert!((f(m.load()) - W).abs() < 0.05);
    }

    // ------------------------------------------------------------------ escape

    #[test]
    fn escape_takes_the_reel_time() {
        let kin = below::<T>(0.06, 0.01);
        let mut m = Mechanism::<T>::paper();
        close_on(&mut m, &kin, 1e-3);
        m.step(c(0.05), &kin).unwrap();
        let full = f(m.capacity_now());
        let closed_on_the_bar = f(m.closure_fraction());
        m.escape().unwrap();
        let reel = 0.03 / (std::f64::consts::PI * 0.0045);
        assert!((f(m.reel_time()) - reel).abs() < 1e-5);
        assert!((reel - 2.122).abs() < 1e-3);
        let mut t = 0.0;
        while m.state() == State::Opening {
            m.step(c(1e-3), &kin).unwrap();
            t += 1e-3;
            if m.state() == State::Opening {
                // Capacity ramps down linearly, the closure fraction with it.
                let expect = full * (1.0 - t / reel);
                assert!((f(m.capacity_now()) - expect).abs() < 1e-3 * full + 1e-4);
                assert!(m.is_holding());
                // The strips open from where they closed on the bar, not from fully coiled.
                let opening = closed_on_the_bar * (1.0 - f(m.time_in_state()) / f(m.reel_time()));
                assert!((f(m.closure_fraction()) - opening).abs() < 1e-5, "{t} s");
            }
        }
        assert_eq!(m.state(), State::Released);
        assert!((t - reel).abs() <= 1.01e-3, "opening took {t} s");
        assert!(!m.is_holding());
        assert_eq!(f(m.capacity_now()), 0.0);
        m.arm().unwrap();
        assert_eq!(m.state(), State::Armed);
    }

    #[test]
    fn escape_under_load_lets_go_when_capacity_falls_below_the_load() {
        let d = 0.05;
        let mut m = Mechanism::<T>::paper();
        let mut body = PointMass { kin: below::<T>(d, 0.005), mass: c(MASS) };
        close_on(&mut m, &body.kin, 1e-3);
        let weight = Vector3::new(T::zero(), T::zero(), c(-W));
        for i in 0..3000 {
            body.step(&mut m, c(1e-3), spin_down(f64::from(i) * 1e-3));
        }
        let full = f(m.capacity(c(d)));
        m.escape().unwrap();
        let mut t = 0.0;
        while m.is_holding() {
            body.step(&mut m, c(1e-3), weight);
            t += 1e-3;
        }
        assert_eq!(m.state(), State::Opening);
        let expect = f(m.reel_time()) * (1.0 - W / full);
        assert!((t - expect).abs() < 0.01, "let go at {t} s, expected {expect} s");
    }

    // ------------------------------------------------------------------ reaction, helpers

    #[test]
    fn strip_reaction_is_a_short_pulse_about_the_hinge() {
        let far = below::<T>(0.05, 1.0);
        let mut m = Mechanism::<T>::paper();
        m.trigger().unwrap();
        assert_eq!(f(m.step(c(0.025), &far).unwrap().torque.norm()), 0.0);
        let mut impulse = 0.0;
        let mut peak = 0.0f64;
        for _ in 0..100 {
            let w = m.step(c(1e-4), &far).unwrap();
            assert_eq!(f(w.torque.x), 0.0);
            assert_eq!(f(w.torque.z), 0.0);
            assert_eq!(f(w.force.norm()), 0.0);
            impulse += f(w.torque.y) * 1e-4;
            peak = peak.max(f(w.torque.y));
        }
        // 0.1 * 0.36 N m, shape 4u(1-u) over 5 ms: peak 0.036 N m, impulse (2/3) 0.036 * 5 ms.
        assert!((peak - 0.036).abs() < 1e-4, "peak {peak}");
        assert!((impulse - 2.0 / 3.0 * 0.036 * 0.005).abs() < 2e-6, "impulse {impulse}");
    }

    #[test]
    fn strip_reaction_does_not_depend_on_the_step_size() {
        // A 1 ms step spans two closure sub-steps; the pulse's clock must advance by the time
        // each one spends, the same as ten 0.1 ms steps.
        let far = below::<T>(0.05, 1.0);
        let mut coarse = Mechanism::<T>::paper();
        let mut fine = Mechanism::<T>::paper();
        coarse.trigger().unwrap();
        fine.trigger().unwrap();
        // The closure is sub-stepped at h ≤ 0.05/ω_n (the `step` docs).
        assert!(0.05 / MechanismParams::paper_mechanism().closure_natural_frequency < 1e-3);
        for k in 0..40 {
            let a = coarse.step(c(1e-3), &far).unwrap().torque;
            let mut b = Vector3::zeros();
            for _ in 0..10 {
                b = fine.step(c(1e-4), &far).unwrap().torque;
            }
            // 0.3 % of the 0.036 N m peak: f32's rounding of the pulse clock near the pulse's
            // end moves it by ~1e-6; a clock advanced by the wrong time, by ~1e-2.
            assert!(f((a - b).norm()) < 1e-4, "{k} ms: {a:?} against {b:?}");
        }
    }

    #[test]
    fn kinematics_and_wrench_frames() {
        let m = Mechanism::<T>::paper();
        let perch = Perch::horizontal_y(c(0.05)).unwrap();
        let q = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), c(0.3));
        let w_b = Vector3::new(c(1.0), c(2.0), c(0.5));
        let k = m.kinematics(perch, Vector3::new(c(0.1), T::zero(), c(-0.2)), Vector3::new(c(0.3), T::zero(), T::zero()), q, w_b);
        let r = Vector3::new(T::zero(), T::zero(), c(0.09));
        let p_expect = Vector3::new(c(0.1), T::zero(), c(-0.2)) + q * r;
        let v_expect = Vector3::new(c(0.3), T::zero(), T::zero()) + q * w_b.cross(&r);
        assert!(f((k.position - p_expect).norm()) < 1e-6);
        assert!(f((k.velocity - v_expect).norm()) < 1e-6);
        // A world +x force at the mount of a level drone: torque about the CoM r x F = +y * 0.09 F.
        let w = MechanismWrench { force: Vector3::new(c(10.0), T::zero(), T::zero()), torque: Vector3::zeros() };
        let b = w.to_body_about_com(&UnitQuaternion::identity(), &m.mount_point());
        assert!((f(b.torque.y) - 0.9).abs() < 1e-6);
        assert!(f((b.force - w.force).norm()) < 1e-6);
        // Rotated: body-frame force is R^T F.
        let b = w.to_body_about_com(&q, &m.mount_point());
        assert!(f((b.force - q.inverse() * w.force).norm()) < 1e-5);
        assert!(f((w + MechanismWrench::zero()).force.x) == 10.0);
    }
}

/// The paper's mechanism closed in free air (0.5 m below a 50 mm bar) and told to tension: the
/// reel has started. Returns it and the kinematics it was stepped with.
fn reeling_in_free_air() -> (Mechanism<f64>, RelativeKinematics<f64>) {
    let mut m = Mechanism::<f64>::paper();
    let far = crate::common::below::<f64>(0.05, 0.5);
    m.trigger().unwrap();
    while m.state() != State::FreeClosed {
        m.step(1e-3, &far).unwrap();
    }
    m.tension().unwrap();
    (m, far)
}

/// Time left over in a step after the reel finishes is spent in the next state.
#[test]
fn time_after_the_reel_finishes_is_spent_in_the_next_state() {
    let (mut m, far) = reeling_in_free_air();
    let reel = m.reel_time();
    while m.time_in_state() < reel - 0.005 {
        m.step(1e-3, &far).unwrap();
    }
    let left = reel - m.time_in_state();
    m.step(0.015, &far).unwrap();
    assert_eq!(m.state(), State::Armed);
    assert!(
        (m.time_in_state() - (0.015 - left)).abs() < 1e-12,
        "{} against {}",
        m.time_in_state(),
        0.015 - left
    );
}

/// A capacity model that returns a fixed value, whatever the diameter.
struct Fixed(f64);

impl GripCapacity<f64> for Fixed {
    fn capacity(&self, _diameter: f64) -> f64 {
        self.0
    }
}

/// A user's capacity model that returns ∞ or NaN grips with no capacity: the grip holds
/// while nothing pulls (a load of 0 does not exceed a capacity of 0) and lets go at the first
/// pull; the capacity reported stays finite.
#[test]
fn a_non_finite_capacity_model_grips_with_no_capacity() {
    for model_capacity in [f64::INFINITY, f64::NAN, 0.0] {
        let params = MechanismParams::paper_mechanism();
        let mut m = Mechanism::new(&params, Fixed(model_capacity)).unwrap();
        let at_rest = crate::common::below::<f64>(0.05, 0.005);
        close_on(&mut m, &at_rest, 1e-3);
        assert_eq!(m.state(), State::Gripped, "capacity {model_capacity}");
        for _ in 0..100 {
            let w = m.step(1e-3, &at_rest).unwrap();
            assert_eq!(m.capacity_now(), 0.0, "capacity {model_capacity}");
            assert_eq!(m.load(), 0.0);
            assert!(w.is_finite());
        }
        assert_eq!(m.state(), State::Gripped, "capacity {model_capacity}");
        let mut pulled = at_rest;
        pulled.position.z -= 0.001;
        m.step(1e-3, &pulled).unwrap();
        assert_eq!(m.state(), State::Slipped, "capacity {model_capacity}");
    }
}

/// A step of exactly [`MAX_STEP`] is accepted (the bound is inclusive), the next float above
/// it is refused.
#[test]
fn a_step_of_max_step_is_accepted() {
    let far = crate::common::below::<f64>(0.05, 1.0);
    let mut m = Mechanism::<f64>::paper();
    m.trigger().unwrap();
    assert!(m.step(MAX_STEP, &far).is_ok());
    assert_eq!(m.state(), State::FreeClosed);
    let above = f64::from_bits(MAX_STEP.to_bits() + 1);
    assert_eq!(m.step(above, &far), Err(Error::OutOfRange("dt")));
}

/// A step that ends exactly at the end of the reel finishes it: the strips are latched open.
#[test]
fn a_step_to_the_exact_end_of_the_reel_finishes_it() {
    let (mut m, far) = reeling_in_free_air();
    while m.reel_time() - m.time_in_state() > 0.5 {
        m.step(0.25, &far).unwrap();
    }
    let left = m.reel_time() - m.time_in_state();
    assert!(left > 0.0 && left <= 0.5);
    m.step(left, &far).unwrap();
    assert_eq!(m.state(), State::Armed);
    assert_eq!(m.time_in_state(), 0.0);
}

/// A perch of exactly the natural coil diameter cannot be gripped (the capacity is zero
/// there): the strips coil fully and close free.
#[test]
fn a_perch_of_the_coil_diameter_is_not_gripped() {
    let d0 = MechanismParams::paper_mechanism().coil_diameter;
    let mut m = Mechanism::<f64>::paper();
    let kin = crate::common::below::<f64>(d0, 0.002);
    close_on(&mut m, &kin, 1e-3);
    assert_eq!(m.state(), State::FreeClosed);
    assert_eq!(m.closure_fraction(), 1.0);
    assert_eq!(m.closure_time(), None);
}

/// The time of a step is not lost or counted twice at the contact: the closure time (from the
/// trigger to the contact) plus the time gripped is the time since the trigger, for steps
/// that place the contact inside them.
#[test]
fn the_step_containing_the_contact_spends_the_rest_of_it_gripped() {
    for dt in [1e-3, 2.5e-3, 7e-3] {
        let mut m = Mechanism::<f64>::paper();
        let kin = crate::common::below::<f64>(0.05, 0.005);
        let elapsed = close_on(&mut m, &kin, dt);
        assert_eq!(m.state(), State::Gripped);
        let closure = m.closure_time().unwrap();
        assert!(
            (closure + m.time_in_state() - elapsed).abs() < 1e-9,
            "dt {dt}: {closure} + {} against {elapsed}",
            m.time_in_state()
        );
        assert!(m.time_in_state() > 0.0 && m.time_in_state() < dt);
    }
}

/// The pinch builds up linearly over the pinch time after the contact: the capacity and the
/// joint's pull are `t/t_pinch` of their full values at `t` into the grip, and full after.
#[test]
fn the_grip_builds_up_over_the_pinch_time() {
    let pinch = MechanismParams::paper_mechanism().pinch_time;
    let d = 0.05;
    let mut m = Mechanism::<f64>::paper();
    let at_rest = crate::common::below::<f64>(d, 0.005);
    close_on(&mut m, &at_rest, 1e-4);
    assert_eq!(m.state(), State::Gripped);
    // 1 mm further from the bar: the joint pulls back, the contact is not touched.
    let mut pulled = at_rest;
    pulled.position.z -= 0.001;
    let full_capacity = m.capacity(d);
    let mut early = None;
    while m.time_in_state() < 2.0 * pinch {
        let t = m.time_in_state();
        let build_up = (t / pinch).min(1.0);
        assert!((m.capacity_now() - full_capacity * build_up).abs() <= 1e-9 * full_capacity);
        let pull = m.wrench(&pulled).unwrap().force;
        if early.is_none() && t > 0.2 * pinch && t < 0.8 * pinch {
            early = Some((t, pull));
        }
        m.step(1e-3, &at_rest).unwrap();
    }
    let full_pull = m.wrench(&pulled).unwrap().force;
    assert!(full_pull.z > 1.0, "the joint pulls back up: {full_pull:?}");
    let (t, pull) = early.expect("a sample inside the build-up");
    assert!(
        (pull - full_pull * (t / pinch)).norm() <= 1e-9 * full_pull.norm(),
        "{pull:?} at {t} s against {full_pull:?}"
    );
}
