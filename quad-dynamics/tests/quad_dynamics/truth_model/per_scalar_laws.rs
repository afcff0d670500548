//! The truth model's laws for `f32` and `f64` alike: equilibria, closed forms, conservation, signs and the wind's coupling.

use super::*;

for_f32_f64! {
    fn quad(p: QuadParams) -> Quadrotor<T> {
        Quadrotor::<T>::new(p).unwrap()
    }

    fn v3(x: f64, y: f64, z: f64) -> Vector3<T> {
        Vector3::new(c(x), c(y), c(z))
    }

    fn run(q: &Quadrotor<T>, s: RigidBodyState<T>, u: &Inputs<T>, dt: f64, n: usize) -> RigidBodyState<T> {
        let mut s = s;
        for k in 0..n {
            let (next, r) = q.step(&s, u, &Calm, c(dt * k as f64), c(dt));
            assert!(r.is_clean(), "{r:?}");
            s = next;
        }
        s
    }

    #[test]
    fn hover_is_an_exact_equilibrium() {
        let q = quad(QuadParams::paper_drone());
        for yaw in [0.0, 0.7, -2.5] {
            let s0 = q.hover_state(v3(1.0, -2.0, 3.0), c(yaw));
            let (s1, r) = q.step(&s0, &q.hover_inputs(), &Calm, c(0.0), c(1e-3));
            assert!(r.is_clean());
            assert!((s1.position - s0.position).amax() <= c(tol(1e-15, 1e-6)), "{:?}", s1.position - s0.position);
            assert!(s1.velocity.amax() <= c(tol(1e-15, 1e-7)), "{:?}", s1.velocity);
            assert!(s1.attitude.angle_to(&s0.attitude) <= c(tol(1e-15, 1e-6)));
            assert!(s1.body_rate.amax() <= c(tol(1e-15, 1e-7)));
            assert!((s1.rotor_speed - s0.rotor_speed).amax() <= c(0.0));
            // And it stays there for 2 s.
            let s = run(&q, s0, &q.hover_inputs(), 1e-3, 2000);
            assert!((s.position - s0.position).amax() <= c(tol(1e-10, 1e-3)));
        }
    }

    #[test]
    fn free_fall_matches_closed_form() {
        let q = quad(no_drag());
        let v0 = v3(1.0, -0.5, 2.0);
        let mut s = RigidBodyState::at_rest(v3(0.0, 0.0, 10.0));
        s.velocity = v0;
        let s = run(&q, s, &Inputs::rotors(SVector::zeros()), 1e-3, 1000);
        let g = 9.81;
        let expect = [1.0, -0.5, 10.0 + 2.0 - 0.5 * g];
        for i in 0..3 {
            assert!((f(s.position[i]) - expect[i]).abs() < tol(1e-9, 2e-3), "{i}: {}", s.position[i]);
        }
        assert!((f(s.velocity.z) - (2.0 - g)).abs() < tol(1e-9, 1e-3));
    }

    #[test]
    fn vertical_fall_with_quadratic_drag_matches_tanh() {
        // Rotors stopped: only parasitic drag c_z v|v| acts; v(t) = −v_t tanh(g t / v_t).
        let p = QuadParams::paper_drone();
        let q = quad(p);
        let s = run(&q, RigidBodyState::at_rest(v3(0.0, 0.0, 100.0)), &Inputs::rotors(SVector::zeros()), 1e-3, 3000);
        let vt = (p.mass * p.gravity / p.parasitic_drag[2]).sqrt();
        let v = -vt * (p.gravity * 3.0 / vt).tanh();
        let z = 100.0 - vt * vt / p.gravity * (p.gravity * 3.0 / vt).cosh().ln();
        assert!((f(s.velocity.z) - v).abs() < tol(1e-8, 1e-3), "{} vs {v}", s.velocity.z);
        assert!((f(s.position.z) - z).abs() < tol(1e-8, 5e-3), "{} vs {z}", s.position.z);
    }

    #[test]
    fn rotor_lag_is_first_order_with_up_and_down_constants() {
        let p = QuadParams::paper_drone();
        let q = quad(p);
        let up = Inputs::rotors(SVector::repeat(c(1000.0)));
        let n_up = (p.motor_time_constant_up / 1e-3).round() as usize;
        let s = run(&q, RigidBodyState::at_rest(Vector3::zeros()), &up, 1e-3, n_up);
        let expect = 1000.0 * (1.0 - (-1.0f64).exp());
        assert!((f(s.rotor_speed[0]) - expect).abs() < tol(1e-5, 1e-2), "{}", s.rotor_speed[0]);
        let mut hi = RigidBodyState::at_rest(Vector3::zeros());
        hi.rotor_speed = SVector::repeat(c(1000.0));
        let n_down = (p.motor_time_constant_down / 1e-3).round() as usize;
        let s = run(&q, hi, &Inputs::rotors(SVector::zeros()), 1e-3, n_down);
        let expect = 1000.0 * (-1.0f64).exp();
        assert!((f(s.rotor_speed[2]) - expect).abs() < tol(1e-5, 1e-2), "{}", s.rotor_speed[2]);
    }

    #[test]
    fn rotor_commands_are_clamped_to_the_speed_limits() {
        let q = quad(QuadParams::paper_drone());
        let mut s = q.hover_state(Vector3::zeros(), c(0.0));
        let u = Inputs::rotors(SVector::from([c(5000.0), c(-10.0), c(1000.0), c(1340.0)]));
        for k in 0..2000 {
            let (next, r) = q.step(&s, &u, &Calm, c(k as f64 * 1e-3), c(1e-3));
            assert_eq!(r.command_clamped, [true, true, false, false]);
            s = next;
            assert!(s.rotor_speed.iter().all(|&w| w >= c(0.0) && w <= c(1340.0)));
        }
        assert!((f(s.rotor_speed[0]) - 1340.0).abs() < 1e-2);
        assert!(f(s.rotor_speed[1]).abs() < 1e-2);
    }

    #[test]
    fn constant_thrust_matches_closed_form_at_any_fixed_tilt() {
        let q = quad(no_drag());
        let w = 1200.0;
        for (roll, pitch, yaw) in [(0.0, 0.0, 0.0), (0.3, -0.2, 1.0), (-0.5, 0.4, -2.0)] {
            let att = UnitQuaternion::from_euler_angles(c(roll), c(pitch), c(yaw));
            let mut s = RigidBodyState::at_rest(Vector3::zeros());
            s.attitude = att;
            s.rotor_speed = SVector::repeat(c(w));
            let s1 = run(&q, s, &Inputs::rotors(SVector::repeat(c(w))), 1e-3, 1000);
            let p = no_drag();
            let thrust = 4.0 * p.thrust_coefficient * w * w;
            let dir = att.cast::<f64>() * Vector3::z();
            let a = dir * (thrust / p.mass) - Vector3::z() * p.gravity;
            for i in 0..3 {
                assert!((f(s1.position[i]) - 0.5 * a[i]).abs() < tol(1e-9, 2e-3), "{i}");
                assert!((f(s1.velocity[i]) - a[i]).abs() < tol(1e-9, 1e-3));
            }
            assert!(s1.attitude.angle_to(&att) < c(tol(1e-12, 1e-5)));
        }
    }

    #[test]
    fn yaw_torque_sign_and_lever_arms_per_rotor() {
        // Rotor i alone: yaw reaction −k_Q ω² for the counter-clockwise rotors 0, 1 and +k_Q ω² for
        // 2, 3; roll τx = y_i T, pitch τy = −x_i T.
        let p = QuadParams::paper_drone();
        let q = quad(p);
        let w = 1000.0;
        let a = p.arm_length / 2f64.sqrt();
        let t = p.thrust_coefficient * w * w;
        let yaw_sign = [-1.0, -1.0, 1.0, 1.0];
        let pos = [(a, -a), (-a, a), (a, a), (-a, -a)];
        for i in 0..4 {
            let mut s = RigidBodyState::at_rest(Vector3::zeros());
            s.rotor_speed[i] = c(w);
            let (_, alpha) = q.accelerations(&s, &Wrench::zero(), &Vector3::zeros());
            let tau = [f(alpha.x) * p.inertia[0], f(alpha.y) * p.inertia[1], f(alpha.z) * p.inertia[2]];
            let expect = [pos[i].1 * t, -pos[i].0 * t, yaw_sign[i] * p.torque_coefficient * w * w];
            for k in 0..3 {
                assert!((tau[k] - expect[k]).abs() < tol(1e-12, 1e-6), "rotor {i} axis {k}: {tau:?} vs {expect:?}");
            }
            assert!(expect[2].signum() == yaw_sign[i]);
            // The mixer agrees with the truth model.
            let mut sp = SVector::<T, 4>::zeros();
            sp[i] = c(w);
            let m = q.mixer().from_speeds(&sp);
            assert!((f(m.torque.z) - expect[2]).abs() < tol(1e-12, 1e-6));
            assert!((f(m.thrust) - t).abs() < tol(1e-9, 1e-4));
        }
    }

    #[test]
    fn moving_with_the_wind_feels_no_drag() {
        let q = quad(QuadParams::paper_drone());
        let v = v3(6.0, -3.0, 1.0);
        let mut s = q.hover_state(Vector3::zeros(), c(0.3));
        s.velocity = v;
        let (with_wind, r) = q.step(&s, &q.hover_inputs(), &v, c(0.0), c(1e-3));
        assert!(r.is_clean());
        assert!((with_wind.velocity - v).amax() < c(tol(1e-12, 1e-5)));
        assert!(with_wind.body_rate.amax() < c(tol(1e-12, 1e-6)));
        // Same ground speed in still air decelerates, along −v.
        let (still, _) = q.step(&s, &q.hover_inputs(), &Calm, c(0.0), c(1e-3));
        let dv = still.velocity - v;
        assert!(dv.dot(&v) < c(0.0));
        // At rest in a wind: pushed downwind.
        let rest = q.hover_state(Vector3::zeros(), c(0.0));
        let (acc, _) = q.accelerations(&rest, &Wrench::zero(), &v);
        assert!(acc.dot(&v) > c(0.0));
        let (pushed, _) = q.step(&rest, &q.hover_inputs(), &v, c(0.0), c(1e-3));
        assert!(pushed.velocity.dot(&v) > c(0.0));
    }

    #[test]
    fn drag_magnitude_at_hover_in_a_crosswind() {
        // Level hover in a 10 m/s wind along +y (world = body at yaw 0).
        let p = QuadParams::paper_drone();
        let q = quad(p);
        let s = q.hover_state(Vector3::zeros(), c(0.0));
        let (acc, _) = q.accelerations(&s, &Wrench::zero(), &v3(0.0, 10.0, 0.0));
        let wh = p.hover_rotor_speed();
        let force = p.parasitic_drag[1] * 100.0 + p.rotor_drag * 4.0 * wh * 10.0;
        assert!((f(acc.y) * p.mass - force).abs() < tol(1e-9, 1e-4), "{} vs {force}", f(acc.y) * p.mass);
        // ≈ 10 N of side force, as §1 says.
        assert!((force - 10.2).abs() < 0.3);
        assert!(f(acc.x).abs() < 1e-9 && f(acc.z).abs() < tol(1e-9, 1e-5));
    }

    #[test]
    fn rotor_drag_at_the_hubs_damps_yaw() {
        // Hovering with a yaw rate r in still air: each hub moves at r × r_i (in plane, speed
        // r |r_i|), its drag −k_d ω_h r × r_i has the moment −k_d ω_h |r_i|² r about z, so
        // τ_z = −4 k_d ω_h L² r (≈ 0.0207 N·m·s/rad), and no net force.
        let p = QuadParams::paper_drone();
        let q = quad(p);
        let mut s = q.hover_state(Vector3::zeros(), c(0.0));
        s.body_rate = v3(0.0, 0.0, 0.8);
        let (acc, alpha) = q.accelerations(&s, &Wrench::zero(), &Vector3::zeros());
        let damping = 4.0 * p.rotor_drag * p.hover_rotor_speed() * p.arm_length * p.arm_length;
        assert!((damping - 0.0207).abs() < 1e-4, "{damping}");
        assert!((f(alpha.z) * p.inertia[2] + damping * 0.8).abs() < tol(1e-12, 1e-6), "{alpha:?}");
        assert!(f(alpha.x).abs() < tol(1e-12, 1e-6) && f(alpha.y).abs() < tol(1e-12, 1e-6));
        assert!(f(acc.x).abs() < tol(1e-12, 1e-6) && f(acc.y).abs() < tol(1e-12, 1e-6));
        // Roll and pitch rates move the hubs vertically only: no in-plane drag, and without
        // the inflow term no damping; with k_z the roll moment is −4 k_z ω_h (L²/2) p.
        s.body_rate = v3(1.0, 0.0, 0.0);
        let (_, alpha) = q.accelerations(&s, &Wrench::zero(), &Vector3::zeros());
        assert!(f(alpha.x).abs() < tol(1e-12, 1e-6));
        let kz = 2.32e-4;
        let qz = quad(QuadParams { rotor_inflow_drag: kz, ..p });
        let (acc, alpha) = qz.accelerations(&s, &Wrench::zero(), &Vector3::zeros());
        let roll_damping = 4.0 * kz * p.hover_rotor_speed() * 0.5 * p.arm_length * p.arm_length;
        assert!((f(alpha.x) * p.inertia[0] + roll_damping).abs() < tol(1e-12, 1e-6), "{alpha:?}");
        assert!(f(acc.z).abs() < tol(1e-12, 1e-5));
    }

    #[test]
    fn unequal_rotors_in_a_crosswind_feel_a_hub_moment() {
        // A 5 m/s airspeed along body +x with only rotor 2 (front left, r = (a, a, 0)) spinning:
        // its drag F = (−k_d ω 5, 0, 0) at the hub has the moment r × F = (0, 0, a k_d ω 5), a
        // positive yaw moment on top of the rotor's +k_Q ω² reaction. Applied at the centre of
        // mass instead, the drag would have none.
        let p = QuadParams::paper_drone();
        let q = quad(p);
        let mut s = q.hover_state(Vector3::zeros(), c(0.0));
        let w = 1000.0;
        s.rotor_speed = SVector::from([c(0.0), c(0.0), c(w), c(0.0)]);
        let wind = v3(-5.0, 0.0, 0.0); // airspeed +5 m/s along x
        let (_, alpha) = q.accelerations(&s, &Wrench::zero(), &wind);
        let a = p.arm_length * core::f64::consts::FRAC_1_SQRT_2;
        let drag = p.rotor_drag * w * 5.0;
        let yaw_reaction = p.torque_coefficient * w * w;
        let expect = a * drag + yaw_reaction;
        assert!((f(alpha.z) * p.inertia[2] - expect).abs() < tol(1e-12, 1e-6), "{alpha:?} {expect}");
    }

    #[test]
    fn parasitic_drag_laws() {
        // Rotors stopped, level, airspeed (3, 4, 0) m/s in body axes: ‖v‖ C v = 5 (c_x 3, c_y 4);
        // per axis (c_x 9, c_y 16). They agree along one axis.
        let p = QuadParams { rotor_drag: 0.0, ..QuadParams::paper_drone() };
        let s = RigidBodyState::at_rest(Vector3::zeros());
        let wind = v3(-3.0, -4.0, 0.0);
        let (speed_scaled, _) = quad(p).accelerations(&s, &Wrench::zero(), &wind);
        let per_axis_params = QuadParams { parasitic_drag_law: ParasiticDragLaw::PerAxis, ..p };
        let (per_axis, _) = quad(per_axis_params).accelerations(&s, &Wrench::zero(), &wind);
        let m = p.mass;
        let [cx, cy, _] = p.parasitic_drag;
        let close = |x: T, y: f64| (f(x) * m - y).abs() < tol(1e-12, 1e-5);
        assert!(close(speed_scaled.x, -5.0 * cx * 3.0) && close(speed_scaled.y, -5.0 * cy * 4.0));
        assert!(close(per_axis.x, -cx * 9.0) && close(per_axis.y, -cy * 16.0));
        let along_x = v3(-3.0, 0.0, 0.0);
        let (a1, _) = quad(p).accelerations(&s, &Wrench::zero(), &along_x);
        let (a2, _) = quad(per_axis_params).accelerations(&s, &Wrench::zero(), &along_x);
        assert!((a1 - a2).amax() < c(tol(1e-14, 1e-6)));
    }

    #[test]
    fn external_wrench_frames_and_lever_arm() {
        let p = QuadParams::paper_drone();
        let q = quad(p);
        let s = q.hover_state(Vector3::zeros(), c(core::f64::consts::FRAC_PI_2)); // nose along +y world
        // World force at the CoM: pure translation.
        let (a, alpha) = q.accelerations(&s, &Wrench::world(v3(2.7, 0.0, 0.0), Vector3::zeros()), &Vector3::zeros());
        assert!((f(a.x) - 1.0).abs() < tol(1e-12, 1e-5) && alpha.amax() < c(tol(1e-12, 1e-5)));
        // Body force +x (forward = world +y) at the top mount [0, 0, 0.09]: torque r × F = +y·0.09·F.
        let w = Wrench::body(v3(1.0, 0.0, 0.0), Vector3::zeros()).at_point(v3(0.0, 0.0, 0.09));
        let (a, alpha) = q.accelerations(&s, &w, &Vector3::zeros());
        assert!((f(a.y) - 1.0 / p.mass).abs() < tol(1e-12, 1e-5));
        assert!((f(alpha.y) * p.inertia[1] - 0.09).abs() < tol(1e-12, 1e-6));
        // World couple about world x = body −y at this heading.
        let (_, alpha) = q.accelerations(&s, &Wrench::world(Vector3::zeros(), v3(0.5, 0.0, 0.0)), &Vector3::zeros());
        assert!((f(alpha.y) * p.inertia[1] + 0.5).abs() < tol(1e-12, 1e-5), "{alpha:?}");
        // The step uses the same wrench.
        let (s1, r) = q.step(&s, &Inputs { rotor_command: q.hover_inputs().rotor_command, external: w }, &Calm, c(0.0), c(1e-3));
        assert!(r.is_clean() && s1.body_rate.y > c(0.0) && s1.velocity.y > c(0.0));
    }

    /// Each component of an external force and couple, in either frame, at a lever arm, adds
    /// exactly its own acceleration: `R·F_b/m` or `F_w/m`, and `J⁻¹(τ_b + r × F_b)` with
    /// `F_b = Rᵀ F_w`, `τ_b = Rᵀ τ_w` for a world load, on a tilted, rotating airframe (where
    /// the two frames differ on every axis).
    #[test]
    fn each_load_component_adds_its_own_acceleration() {
        let p = QuadParams::paper_drone();
        let q = quad(p);
        let mut s = q.hover_state(v3(0.5, -0.2, 3.0), c(0.7));
        s.attitude = UnitQuaternion::from_euler_angles(c(0.3), c(-0.2), c(0.7));
        s.body_rate = v3(0.4, -0.3, 0.2);
        let rot = s.attitude.to_rotation_matrix();
        let (a0, alpha0) = q.accelerations(&s, &Wrench::zero(), &Vector3::zeros());
        let lever = v3(0.02, -0.03, 0.09);
        let inertia = Vector3::from(p.inertia.map(c));
        for axis in 0..3 {
            let mut unit = Vector3::<T>::zeros();
            unit[axis] = c(1.5);
            for body in [false, true] {
                let (force_body, couple_body) = if body {
                    (unit, unit * c(0.2))
                } else {
                    (rot.inverse() * unit, rot.inverse() * (unit * c(0.2)))
                };
                let wrench = if body {
                    Wrench::body(unit, unit * c(0.2))
                } else {
                    Wrench::world(unit, unit * c(0.2))
                }
                .at_point(lever);
                let (a, alpha) = q.accelerations(&s, &wrench, &Vector3::zeros());
                let expected_a = rot * force_body / c(p.mass);
                let expected_alpha = (couple_body + lever.cross(&force_body)).component_div(&inertia);
                let tolerance = c(tol(1e-12, 2e-5));
                assert!(((a - a0) - expected_a).amax() < tolerance, "axis {axis}, body {body}: {a:?}");
                assert!(
                    ((alpha - alpha0) - expected_alpha).amax() < tolerance,
                    "axis {axis}, body {body}: {alpha:?}"
                );
            }
        }
    }

    #[test]
    fn torque_free_body_conserves_energy_and_momentum() {
        let p = no_drag();
        let q = quad(p);
        let j = Matrix3::from_diagonal(&Vector3::from(p.inertia));
        let mut s = RigidBodyState::at_rest(Vector3::zeros());
        s.body_rate = v3(3.0, -2.0, 4.0);
        let energy = |s: &RigidBodyState<T>| {
            let w = s.body_rate.map(f);
            0.5 * w.dot(&(j * w))
        };
        let momentum = |s: &RigidBodyState<T>| {
            let w = s.body_rate.map(f);
            s.attitude.cast::<f64>() * (j * w)
        };
        let (e0, l0) = (energy(&s), momentum(&s));
        let s1 = run(&q, s, &Inputs::rotors(SVector::zeros()), 1e-3, 2000);
        assert!(((energy(&s1) - e0) / e0).abs() < tol(1e-10, 1e-4));
        assert!((momentum(&s1) - l0).norm() / l0.norm() < tol(1e-10, 1e-4));
        // The rotation really happened (the test is not vacuous).
        assert!(s1.attitude.angle() > c(0.5));
    }

    #[test]
    fn euler_model_agrees_with_quaternion_model() {
        let p = no_drag();
        let q = quad(p);
        let em = EulerModel::<T>::from_params(&p).unwrap();
        let mut s = RigidBodyState::at_rest(Vector3::zeros());
        s.attitude = quad_dynamics::euler_to_quaternion(&v3(0.1, -0.2, 0.3));
        s.body_rate = v3(0.5, -0.3, 0.8);
        let mut e = EulerModel::state_from_body(&s.attitude, &s.body_rate).unwrap();
        let dt = 1e-3;
        let mut max_theta: f64 = 0.0;
        for k in 0..2000 {
            let t = k as f64 * dt;
            let tau = v3(0.05 * (3.0 * t).sin(), 0.06 * (2.0 * t).cos(), 0.02 * (1.5 * t).sin());
            let u = Inputs { rotor_command: SVector::zeros(), external: Wrench::body(Vector3::zeros(), tau) };
            let (next, r) = q.step(&s, &u, &Calm, c(t), c(dt));
            assert!(r.is_clean());
            s = next;
            e = em.step(&e, &EulerTorque::Body(tau), c(dt)).unwrap();
            let eq = quaternion_to_euler(&s.attitude);
            max_theta = max_theta.max(f(eq.y).abs());
            for i in 0..3 {
                let d = wrap(f(eq[i]) - f(e.angles[i]));
                assert!(d.abs() < tol(1e-8, 2e-3), "k {k} axis {i}: {d}");
            }
        }
        assert!(max_theta < 1.35 && max_theta > 0.2, "{max_theta}");
        let back = EulerModel::state_from_body(&s.attitude, &s.body_rate).unwrap();
        assert!((back.rates - e.rates).amax() < c(tol(1e-7, 2e-2)));
    }

    #[test]
    fn energy_is_power_times_time() {
        let q = quad(QuadParams::paper_drone());
        let s = q.hover_state(Vector3::zeros(), c(0.0));
        let (_, r) = q.step(&s, &q.hover_inputs(), &Calm, c(0.0), c(2e-3));
        let p = q.total_power(&s.rotor_speed);
        assert!((f(r.energy) - f(p) * 2e-3).abs() < tol(1e-9, 1e-5));
        // Paper drone: ≈ 125 W per motor at hover, idle 0.5 W per motor with props stopped.
        assert!((f(p) / 4.0 - 125.0).abs() < 3.0, "{p}");
        let idle = q.total_power(&SVector::zeros());
        assert!((f(idle) - 2.0).abs() < 1e-6);
        let per = q.electrical_power(&SVector::from([c(0.0), c(500.0), c(1000.0), c(1340.0)]));
        assert!(per[0] < per[1] && per[1] < per[2] && per[2] < per[3]);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]

        #[test]
        fn quaternion_stays_unit_over_random_manoeuvres(
            segments in proptest::collection::vec(
                (proptest::array::uniform4(0.0f64..1340.0), proptest::array::uniform3(-0.5f64..0.5)), 10),
            w0 in proptest::array::uniform3(-6.0f64..6.0),
        ) {
            let q = quad(QuadParams::paper_drone());
            let mut s = q.hover_state(Vector3::zeros(), c(0.0));
            s.body_rate = v3(w0[0], w0[1], w0[2]);
            let mut t = 0.0;
            for (cmd, tau) in &segments {
                let u = Inputs {
                    rotor_command: SVector::from(cmd.map(c)),
                    external: Wrench::body(Vector3::zeros(), v3(tau[0], tau[1], tau[2])),
                };
                for _ in 0..40 {
                    let (next, r) = q.step(&s, &u, &Calm, c(t), c(1e-3));
                    prop_assert!(r.is_clean());
                    s = next;
                    t += 1e-3;
                    let n = f(s.attitude.as_ref().norm());
                    prop_assert!((n - 1.0).abs() < tol(1e-12, 1e-6), "{n}");
                    prop_assert!(s.is_finite());
                }
            }
        }

        #[test]
        fn garbage_commands_and_wrenches_leave_the_state_finite(
            seq in proptest::collection::vec(
                (0usize..4, 0usize..7, 0usize..4, 0usize..7, 0usize..5, any::<bool>()), 60),
        ) {
            let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e30, -1e30, 1e6, 0.0];
            let q = quad(QuadParams::paper_drone());
            let mut s = q.hover_state(Vector3::zeros(), c(0.0));
            let mut t = 0.0;
            for &(ci, cv, wi, wv, dtk, body) in &seq {
                let mut cmd = q.hover_inputs().rotor_command;
                cmd[ci] = c(bad[cv]);
                let mut force = Vector3::<T>::zeros();
                force[wi % 3] = c(bad[wv]);
                let w = if body { Wrench::body(force, force) } else { Wrench::world(force, -force) }
                    .at_point(v3(0.0, 0.0, 0.09));
                let dt = [1e-3, f64::NAN, -1e-3, 0.0, 2.5e-3][dtk];
                let (next, r) = q.step(&s, &Inputs { rotor_command: cmd, external: w }, &Calm, c(t), c(dt));
                prop_assert!(next.is_finite());
                prop_assert!(next.rotor_speed.iter().all(|&x| x >= c(0.0) && x <= c(1340.0)));
                if !bad[cv].is_finite() { prop_assert!(r.command_nonfinite[ci]); }
                if bad[cv].abs() > 1340.0 && bad[cv].is_finite() { prop_assert!(r.command_clamped[ci]); }
                if !bad[wv].is_finite() || bad[wv].abs() > 1e4 { prop_assert!(r.wrench_rejected); }
                if (1..=3).contains(&dtk) { prop_assert!(r.dt_rejected && next == s); }
                prop_assert!(f(r.energy).is_finite() && r.energy >= c(0.0));
                s = next;
                t += 1e-3;
            }
            // It recovers: clean inputs give a clean step.
            let (_, r) = q.step(&s, &q.hover_inputs(), &Calm, c(t), c(1e-3));
            prop_assert!(r.is_clean());
        }

        #[test]
        fn non_finite_wind_is_replaced_by_calm(k in 0usize..3) {
            let q = quad(QuadParams::paper_drone());
            let s = q.hover_state(Vector3::zeros(), c(0.0));
            let mut wind = Vector3::<T>::zeros();
            wind[k] = c(f64::NAN);
            let (next, r) = q.step(&s, &q.hover_inputs(), &wind, c(0.0), c(1e-3));
            prop_assert!(r.wind_rejected && next.is_finite());
            let (calm, _) = q.step(&s, &q.hover_inputs(), &Calm, c(0.0), c(1e-3));
            prop_assert_eq!(next, calm);
        }
    }
}
