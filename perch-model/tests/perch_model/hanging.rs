//! The hanging drone as a rigid body (RK4, attitude included) on the physical grip: on the rigid
//! perch it swings about the grip at the pendulum's frequency stiffened by the grip's torsion
//! spring, and the whole stacked integration (vehicle + tip) stays on the surface and finite.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use perch_model::{Material, PerchKind, PerchSystem, State, StepReport, TipState, VehicleState};

const M: f64 = 2.7;
const G: f64 = 9.81;
/// The paper drone's inertia \[kg·m²\] (spec §1, [est]).
const INERTIA: [f64; 3] = [0.0125, 0.0155, 0.021];

type S = (VehicleState<f64>, TipState<f64>);

fn deriv(sys: &PerchSystem<f64>, (v, tip): &S, thrust: f64) -> S {
    let inertia = Vector3::from(INERTIA);
    let mount = sys.mechanism().mount_point();
    let c = sys.coupling(tip, v).unwrap();
    let body = c.on_vehicle.to_body_about_com(&v.attitude, &mount);
    let lift = v.attitude * Vector3::new(0.0, 0.0, thrust);
    let accel = (c.on_vehicle.force + lift) / M - Vector3::new(0.0, 0.0, G);
    let w = v.angular_velocity;
    let wdot = (body.torque - w.cross(&inertia.component_mul(&w))).component_div(&inertia);
    let qdot = v.attitude.quaternion() * Quaternion::from_parts(0.0, w) * 0.5;
    let rate = VehicleState {
        position: v.velocity,
        velocity: accel,
        attitude: UnitQuaternion::new_unchecked(qdot),
        angular_velocity: wdot,
    };
    (rate, c.tip_rate)
}

fn stage((v, tip): &S, (r, tr): &S, h: f64) -> S {
    let q = v.attitude.quaternion() + r.attitude.quaternion() * h;
    let vehicle = VehicleState {
        position: v.position + r.position * h,
        velocity: v.velocity + r.velocity * h,
        attitude: UnitQuaternion::new_normalize(q),
        angular_velocity: v.angular_velocity + r.angular_velocity * h,
    };
    (vehicle, tip.add_scaled(tr, h))
}

fn rk4(sys: &mut PerchSystem<f64>, s: &S, dt: f64, thrust: f64) -> (S, StepReport<f64>) {
    let k1 = deriv(sys, s, thrust);
    let k2 = deriv(sys, &stage(s, &k1, 0.5 * dt), thrust);
    let k3 = deriv(sys, &stage(s, &k2, 0.5 * dt), thrust);
    let k4 = deriv(sys, &stage(s, &k3, dt), thrust);
    let mut next = *s;
    for (k, w) in [(k1, 1.0), (k2, 2.0), (k3, 2.0), (k4, 1.0)] {
        next = stage(&next, &k, w * dt / 6.0);
    }
    let report = sys.step(dt, &next.1, &next.0).unwrap();
    (next, report)
}

/// Hung from a 50 mm steel pipe (props spun down), kicked in pitch (about the perch axis): the
/// swing is the pendulum about the grip point, m g h + k_t over I_yy + m h² (h = 0.09 m, the
/// grip's torsion k_t = 10 N·m/rad below the slip torque): 2.90 Hz, within 10 % (the joint's
/// translational spring softens it); the bare pendulum m g h alone would be 1.27 Hz.
#[test]
fn the_hanging_drone_swings_about_the_grip() {
    let kind = PerchKind::Rigid { diameter: 0.05 };
    let mut sys = PerchSystem::<f64>::physical(kind, [0.0, 1.0, 0.0], Material::SteelPipe).unwrap();
    let mount = sys.mechanism().mount_point();
    let start = VehicleState {
        position: Vector3::new(0.0, 0.0, -0.025 - 0.001 - mount.z),
        velocity: Vector3::zeros(),
        attitude: UnitQuaternion::identity(),
        angular_velocity: Vector3::zeros(),
    };
    let mut s: S = (start, TipState::rest());
    sys.mechanism_mut().trigger().unwrap();
    let dt = 5e-4;
    let mut pitch = Vec::new();
    for i in 0..10_000 {
        let t = i as f64 * dt;
        let thrust = M * G * (1.0 - (t - 0.3).max(0.0) / 0.5).max(0.0);
        if i == 4_000 {
            s.0.angular_velocity.y += 0.3;
        }
        s = rk4(&mut sys, &s, dt, thrust).0;
        if i > 4_000 {
            pitch.push((t, s.0.attitude.euler_angles().1));
        }
        // The mount stays on the surface (the joint pulls it there, the pad pushes back).
        if i > 2_000 {
            let p = s.0.position + s.0.attitude * mount;
            let r = (p.x * p.x + p.z * p.z).sqrt();
            assert!(
                (r - 0.025).abs() < 0.008,
                "mount {r} m from the axis at t {t}"
            );
        }
    }
    assert_eq!(sys.mechanism().state(), State::Gripped);
    let mean = pitch.iter().map(|p| p.1).sum::<f64>() / pitch.len() as f64;
    let crossings: Vec<f64> = pitch
        .windows(2)
        .filter(|w| w[0].1 < mean && w[1].1 >= mean)
        .map(|w| w[1].0)
        .collect();
    let freq = (crossings.len() - 1) as f64 / (crossings[crossings.len() - 1] - crossings[0]);
    let h = mount.z;
    let two_pi = 2.0 * core::f64::consts::PI;
    let about_grip = INERTIA[1] + M * h * h;
    let pendulum = (M * G * h / about_grip).sqrt() / two_pi;
    let with_torsion = ((M * G * h + 10.0) / about_grip).sqrt() / two_pi;
    eprintln!(
        "rigid hang: swing {freq:.2} Hz; pendulum about the grip {pendulum:.2} Hz, with the grip's torsion {with_torsion:.2} Hz"
    );
    assert!((freq / with_torsion - 1.0).abs() < 0.10, "{freq} Hz");
    // Small swings stay below the slip torque: no slide.
    assert!(sys.mechanism().slip_angle().abs() < 1e-9);
}
