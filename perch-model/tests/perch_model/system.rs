//! The mechanism and the perch as one system: capture only within reach (a property over perch
//! kinds, diameters and approaches), no force step at touch, the calibrated impact on the rigid
//! perch, the branch's bounce, the default model unchanged, and hostile inputs.

use crate::common::{c, f};
use nalgebra::{RealField, UnitQuaternion, Vector3};
use perch_model::{
    Branch, CaptureOutcome, DEFAULT_CAPTURE_REACH, Error, Material, Mechanism, MissReason,
    PerchBody, PerchKind, PerchSystem, State, StepReport, TipState, VehicleState,
};
use proptest::prelude::*;
use test_support::SplitMix64;

const MASS: f64 = 2.7;
/// The mount point in the body frame \[m\] (the paper's preset).
const MOUNT: f64 = 0.09;

/// A translating vehicle (attitude held) and the tip, integrated semi-implicitly at `dt`;
/// `thrust` is the world force besides the perch's (weight compensated by default).
struct Sim<T: RealField + Copy> {
    sys: PerchSystem<T>,
    vehicle: VehicleState<T>,
    extra: Vector3<T>,
}

impl<T: RealField + Copy> Sim<T> {
    fn new(sys: PerchSystem<T>, gap: f64, offset: f64, speed: f64, roll: f64) -> Self {
        let d = f(sys.body().perch().diameter());
        let attitude = UnitQuaternion::from_euler_angles(c(roll), T::zero(), T::zero());
        // The mount point `gap` under the surface (along world z), `offset` along x.
        let mount = attitude * Vector3::new(T::zero(), T::zero(), c::<T>(MOUNT));
        let target = Vector3::new(c::<T>(offset), T::zero(), c::<T>(-(0.5 * d + gap)));
        Self {
            sys,
            vehicle: VehicleState {
                position: target - mount,
                velocity: Vector3::new(T::zero(), T::zero(), c(speed)),
                attitude,
                angular_velocity: Vector3::zeros(),
            },
            extra: Vector3::zeros(),
        }
    }

    fn step(&mut self, dt: f64) -> StepReport<T> {
        let h: T = c(dt);
        let cpl = self.sys.coupling(self.sys.tip(), &self.vehicle).unwrap();
        let mass: T = c(MASS);
        self.vehicle.velocity += (cpl.on_vehicle.force + self.extra) * (h / mass);
        self.vehicle.position += self.vehicle.velocity * h;
        let mut tip: TipState<T> = *self.sys.tip();
        tip.deflection_rate += cpl.tip_rate.deflection_rate * h;
        tip.twist_rate += cpl.tip_rate.twist_rate * h;
        tip.deflection += tip.deflection_rate * h;
        tip.twist += tip.twist_rate * h;
        self.sys.step(h, &tip, &self.vehicle).unwrap()
    }
}

fn kind(d: f64, branch_length: Option<f64>) -> PerchKind {
    match branch_length {
        None => PerchKind::Rigid { diameter: d },
        Some(l) => PerchKind::Branch(Branch::wooden(d, l)),
    }
}

fn physical<T: RealField + Copy>(d: f64, branch_length: Option<f64>) -> PerchSystem<T> {
    PerchSystem::physical(kind(d, branch_length), [0.0, 1.0, 0.0], Material::Wood).unwrap()
}

/// The gap between the mount point and the surface the mechanism saw at the end of a step.
fn seen_gap<T: RealField + Copy>(r: &StepReport<T>, d: f64) -> f64 {
    let p = r.coupling.relative.position;
    let axis = r.coupling.relative.perch.axis();
    let radial = p - axis.into_inner() * axis.dot(&p);
    f(radial.norm()) - 0.5 * d
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// No capture beyond reach: for a rigid perch and branches, diameters 20–120 mm (inside
    /// and beyond the 35–85 mm range), approaches from 0 to 0.5 m/s starting 0–40 mm under the
    /// surface with lateral offsets and a roll, the strips grip only when the gap the mechanism
    /// saw at the strips' arrival is within the 5 mm reach, the anchor is on the surface, and
    /// every other closure is a reported miss (closed on air).
    #[test]
    fn no_capture_beyond_reach(
        d_mm in 20.0f64..120.0,
        branch in prop::option::of(0.6f64..2.0),
        gap_mm in 0.0f64..40.0,
        offset_mm in -12.0f64..12.0,
        speed in 0.0f64..0.5,
        roll in -0.15f64..0.15,
    ) {
        let d = d_mm * 1e-3;
        let mut sim = Sim::<f64>::new(physical(d, branch), gap_mm * 1e-3, offset_mm * 1e-3, speed, roll);
        sim.sys.mechanism_mut().trigger().unwrap();
        let (mut closure, mut missed_at) = (None, None);
        for _ in 0..2500 {
            let r = sim.step(1e-4);
            if missed_at.is_none() && sim.sys.mechanism().missed_perch() {
                // The gap the mechanism saw when the strips passed the perch.
                missed_at = Some(seen_gap(&r, d));
            }
            if let Some(o) = r.closure {
                prop_assert!(closure.is_none(), "one closure per trigger");
                // The reported gap is the one the mechanism saw at the strips' arrival.
                let seen = match o {
                    CaptureOutcome::Missed { reason: MissReason::TooThin, .. }
                    | CaptureOutcome::Captured { .. } => seen_gap(&r, d),
                    _ => missed_at.unwrap(),
                };
                prop_assert!((o.gap() - seen).abs() < 1e-12);
                if let (CaptureOutcome::Captured { .. }, Some(g)) = (o, sim.sys.mechanism().grip_point()) {
                    // The anchor is on the surface.
                    let a = g.anchor;
                    prop_assert!((Vector3::new(a.x, 0.0, a.z).norm() - 0.5 * d).abs() < 1e-12);
                }
                closure = Some(o);
            }
            prop_assert!(r.coupling.on_vehicle.is_finite());
        }
        let m = sim.sys.mechanism();
        let outcome = closure.expect("the strips closed within 0.25 s");
        prop_assert_eq!(Some(outcome), m.capture_outcome());
        match outcome {
            CaptureOutcome::Captured { gap } => {
                prop_assert!(gap <= DEFAULT_CAPTURE_REACH, "captured {gap} m from the surface");
                prop_assert!(d > m.capacity_model().coil_diameter());
                prop_assert!(matches!(m.state(), State::Gripped | State::Slipped));
            }
            CaptureOutcome::Missed { gap, reason } => {
                prop_assert!(m.grip_point().is_none());
                prop_assert!(!m.is_holding());
                prop_assert!(matches!(m.state(), State::FreeClosed));
                match reason {
                    MissReason::OutOfReach => prop_assert!(gap > DEFAULT_CAPTURE_REACH),
                    MissReason::TooThin => prop_assert!(d <= m.capacity_model().coil_diameter()),
                    _ => {}
                }
            }
            _ => prop_assert!(false, "unknown outcome"),
        }
    }
}

#[test]
fn hovering_within_reach_captures_and_beyond_misses() {
    for branch in [None, Some(1.2)] {
        for d in [0.035, 0.05, 0.085] {
            for (gap, captured) in [(0.0, true), (0.004, true), (0.006, false), (0.03, false)] {
                let mut sim = Sim::<f64>::new(physical(d, branch), gap, 0.0, 0.0, 0.0);
                sim.sys.mechanism_mut().trigger().unwrap();
                let mut outcome = None;
                for _ in 0..1500 {
                    outcome = sim.step(1e-4).closure.or(outcome);
                }
                let o = outcome.unwrap();
                assert_eq!(
                    !o.is_miss(),
                    captured,
                    "d {d}, gap {gap}, {branch:?}: {o:?}"
                );
                if !captured {
                    assert!(matches!(
                        o,
                        CaptureOutcome::Missed {
                            reason: MissReason::OutOfReach,
                            ..
                        }
                    ));
                    assert!(sim.sys.mechanism().missed_perch());
                }
            }
        }
    }
    // A perch no thicker than d₀ is a miss too, reported as such.
    let mut sim = Sim::<f64>::new(physical(0.030, None), 0.0, 0.0, 0.0, 0.0);
    sim.sys.mechanism_mut().trigger().unwrap();
    for _ in 0..1500 {
        sim.step(1e-4);
    }
    assert!(matches!(
        sim.sys.mechanism().capture_outcome(),
        Some(CaptureOutcome::Missed {
            reason: MissReason::TooThin,
            ..
        })
    ));
    // A branch beyond the validated diameters is refused.
    assert_eq!(
        PerchSystem::<f64>::physical(kind(0.6, Some(1.0)), [0.0, 1.0, 0.0], Material::Wood),
        Err(Error::OutOfRange("branch_diameter"))
    );
}

/// The touch at the spec's 0.3 m/s on the rigid perch, stepped at 0.1 ms: no force step at
/// touch (the idealised Kelvin–Voigt law jumps by c·v), and the calibrated peak and restitution.
#[test]
fn the_touch_has_no_force_step_and_the_calibrated_peak() {
    let run = |sys: PerchSystem<f64>| {
        let mut sim = Sim::new(sys, 0.002, 0.0, 0.3, 0.0);
        let (mut last, mut jump, mut peak, mut rebound) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0);
        for _ in 0..2000 {
            let r = sim.step(1e-4);
            let fz = r.coupling.on_vehicle.force.norm();
            jump = jump.max((fz - last).abs());
            peak = peak.max(fz);
            last = fz;
            rebound = sim.vehicle.velocity.z;
        }
        (jump, peak, -rebound / 0.3)
    };
    let (jump, peak, e) = run(physical(0.05, None));
    eprintln!(
        "Hunt–Crossley, rigid 50 mm, 0.3 m/s: peak {peak:.1} N, e {e:.3}, largest 0.1 ms step {jump:.2} N"
    );
    assert!(jump < 0.03 * peak, "step {jump} N of a {peak} N peak");
    assert!((50.0..85.0).contains(&peak));
    assert!((e - 0.25).abs() < 0.02, "restitution {e}");
    let idealised = PerchSystem::new(
        Mechanism::<f64>::paper(),
        PerchBody::new(PerchKind::Rigid { diameter: 0.05 }, [0.0, 1.0, 0.0]).unwrap(),
    );
    let (kv_jump, kv_peak, _) = run(idealised);
    eprintln!("Kelvin–Voigt (idealised): peak {kv_peak:.1} N, largest 0.1 ms step {kv_jump:.2} N");
    assert!(kv_jump > 0.5 * kv_peak);
}

/// The drone hanging from a 35 mm × 1.2 m branch bounces at the coupled frequency: the vehicle
/// on the joint spring in series with the branch, ≈ the spec's 3.3 Hz (the drone rigidly on the
/// tip) within 15 %.
#[test]
fn the_hanging_drone_bounces_on_the_branch_at_the_spec_frequency() {
    let mut sim = Sim::<f64>::new(physical(0.035, Some(1.2)), 0.0, 0.0, 0.0, 0.0);
    sim.sys.mechanism_mut().trigger().unwrap();
    for _ in 0..1000 {
        sim.step(1e-4);
    }
    assert_eq!(sim.sys.mechanism().state(), State::Gripped);
    // The props spin down over 1 s (the weight moves onto the grip), the drone settles for
    // 0.5 s, then a 5 N push up for 20 ms sets it bouncing.
    let weight = MASS * 9.81;
    for i in 0..15_000 {
        sim.extra = Vector3::new(0.0, 0.0, -weight * (i as f64 / 10_000.0).min(1.0));
        sim.step(1e-4);
    }
    sim.extra.z += 5.0;
    for _ in 0..200 {
        sim.step(1e-4);
    }
    sim.extra.z -= 5.0;
    let (mut t, mut last, mut crossings) = (0.0, 0.0, Vec::new());
    let mut sum = 0.0;
    let n = 20_000;
    let mut zs = Vec::with_capacity(n);
    for _ in 0..n {
        sim.step(1e-4);
        zs.push(sim.vehicle.position.z);
        sum += sim.vehicle.position.z;
    }
    let mean = sum / n as f64;
    for z in zs {
        let x = z - mean;
        if last < 0.0 && x >= 0.0 {
            crossings.push(t);
        }
        last = x;
        t += 1e-4;
    }
    assert_eq!(sim.sys.mechanism().state(), State::Gripped);
    let periods = (crossings.len() - 1) as f64;
    let freq = periods / (crossings[crossings.len() - 1] - crossings[0]);
    let spec = Branch::wooden(0.035, 1.2)
        .figures()
        .unwrap()
        .natural_frequency_with(MASS)
        .unwrap();
    eprintln!(
        "hanging on 35 mm × 1.2 m: bounce {freq:.2} Hz (spec, drone rigid on the tip: {spec:.2} Hz)"
    );
    assert!(
        (freq / spec - 1.0).abs() < 0.15,
        "{freq} Hz against {spec} Hz"
    );
    // The sag: the weight over branch and joint springs in series, ≈ 20.7 + 5.3 mm.
    let sag = -sim.sys.tip().deflection.x;
    assert!((sag - 0.0207).abs() < 0.002, "tip sag {sag}");
}

for_f32_f64! {
    use num_traits::{One, Zero};
    use perch_model::{MechanismParams, PerchPhysics, PinchCapstan};

    /// With the idealised physics a rigid-perch system is the bare mechanism bit for bit, and so is
    /// `with_physics(idealised)`.
    #[test]
    fn the_default_model_is_unchanged_bit_for_bit() {
        let body = PerchBody::<T>::new(PerchKind::Rigid { diameter: 0.05 }, [0.0, 1.0, 0.0]).unwrap();
        let mut sys = PerchSystem::new(Mechanism::<T>::paper(), body);
        let mut bare = Mechanism::<T>::paper();
        let mut via = Mechanism::<T>::with_physics(&MechanismParams::paper_mechanism(), PinchCapstan::paper(), &PerchPhysics::idealised()).unwrap();
        let mut rng = SplitMix64::new(7);
        sys.mechanism_mut().trigger().unwrap();
        bare.trigger().unwrap();
        via.trigger().unwrap();
        for i in 0..3000 {
            let t = i as f64 * 1e-3;
            let v = VehicleState {
                position: Vector3::new(c(0.01 * (t * 3.0).sin()), T::zero(), c(-0.025 - MOUNT - 0.004 + 0.01 * (t * 5.0).sin() + 0.001 * rng.unit())),
                velocity: Vector3::new(c(0.03 * (t * 3.0).cos()), c(0.01 * rng.unit()), c(0.05 * (t * 5.0).cos())),
                attitude: UnitQuaternion::from_euler_angles(c(0.1 * (t * 2.0).sin()), c(0.05 * rng.unit()), T::zero()),
                angular_velocity: Vector3::new(c(0.2 * (t * 2.0).cos()), T::zero(), c(0.1 * rng.unit())),
            };
            let kin = bare.kinematics(sys.body().perch(), v.position, v.velocity, v.attitude, v.angular_velocity);
            let r = sys.step(c(1e-3), &TipState::rest(), &v).unwrap();
            let w = bare.step(c(1e-3), &kin).unwrap();
            let w2 = via.step(c(1e-3), &kin).unwrap();
            assert_eq!(r.coupling.on_vehicle, w, "step {i}");
            assert_eq!(w2, w, "step {i}");
            assert_eq!(sys.mechanism(), &bare);
            if i == 1500 {
                let _ = sys.mechanism_mut().escape();
                let _ = bare.escape();
                let _ = via.escape();
            }
        }
    }

    /// NaN, ±∞ and huge values in the vehicle state, the tip state or `dt` are refused by name
    /// and change nothing; the system stays finite and keeps working.
    #[test]
    fn hostile_inputs_never_enter_the_state() {
        for branch in [None, Some(1.2)] {
            let mut sim = Sim::<T>::new(physical(0.04, branch), 0.002, 0.0, 0.1, 0.0);
            sim.sys.mechanism_mut().trigger().unwrap();
            let mut rng = SplitMix64::new(11);
            let poison = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, 1e30, -1e7];
            for i in 0..3000 {
                if i % 3 == 0 {
                    let before = sim.sys.clone();
                    let mut v = sim.vehicle;
                    let mut tip = *sim.sys.tip();
                    let mut dt = 1e-4;
                    let bad = poison[(rng.next_u64() % 6) as usize];
                    // The names a refusal may give: the vehicle's are checked on the mount
                    // point's kinematics, which every vehicle field enters.
                    let vehicle: &[&str] = &["position", "velocity", "attitude", "angular_velocity"];
                    let names: &[&str] = match rng.next_u64() % 8 {
                        7 => {
                            v.attitude = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(c(bad), T::zero(), T::zero(), T::zero()));
                            vehicle
                        }
                        0 => { v.position.x = c(bad); vehicle }
                        1 => { v.velocity.z = c(bad); vehicle }
                        2 => { v.angular_velocity.y = c(bad); vehicle }
                        3 => { tip.deflection.x = c(bad); &["tip_state"] }
                        4 => { tip.twist_rate = c(bad); &["tip_state"] }
                        5 => { dt = bad; &["dt"] }
                        _ => { tip.deflection_rate.y = c(bad); &["tip_state"] }
                    };
                    let r = sim.sys.step(c(dt), &tip, &v);
                    let c2 = sim.sys.coupling(&tip, &v);
                    // A huge but finite dt or value may be inside the ranges; anything accepted
                    // must be finite.
                    match r {
                        Err(e) => {
                            use perch_model::Error::{NonFinite, NonPositive, OutOfRange};
                            let named = match e {
                                NonFinite(n) | OutOfRange(n) | NonPositive(n) => names.contains(&n),
                                _ => false,
                            };
                            assert!(named, "{e:?} for a poisoned {names:?}");
                            assert_eq!(sim.sys, before);
                        }
                        Ok(r) => {
                            assert!(r.coupling.on_vehicle.is_finite());
                            sim.sys = before;
                        }
                    }
                    if let Ok(cp) = c2 {
                        assert!(cp.on_vehicle.is_finite());
                    }
                }
                let r = sim.step(1e-4);
                assert!(r.coupling.on_vehicle.is_finite());
                assert!(sim.sys.tip().to_vector().iter().all(|x| x.is_finite()));
            }
            assert_eq!(sim.sys.mechanism().state(), perch_model::State::Gripped);
        }
    }
}

/// The step report's events come once each, in the step they happen: the closure's end, the
/// overload that breaks the grip (`slipped`), the opening grip letting go (`let_go`), and the
/// angle slid about the perch (`slid`, summing to the mechanism's slip angle); every other step
/// reports none of them.
#[test]
fn the_step_report_flags_each_event_once_in_its_step() {
    let weight = MASS * 9.81;
    // Capture, then the weight onto the grip, then a turn about the perch axis, then an escape.
    let mut sim = Sim::<f64>::new(physical(0.05, None), 0.0, 0.0, 0.0, 0.0);
    sim.sys.mechanism_mut().trigger().unwrap();
    let (mut closures, mut slid) = (0, 0.0);
    for i in 0..3000 {
        sim.extra = Vector3::new(0.0, 0.0, -weight * (i as f64 / 2000.0).min(1.0));
        let r = sim.step(1e-4);
        closures += usize::from(r.closure.is_some());
        assert!(!r.slipped && !r.let_go, "step {i}: {r:?}");
        assert_eq!(r.slid, 0.0, "step {i}");
    }
    assert_eq!(closures, 1);
    assert_eq!(sim.sys.mechanism().state(), State::Gripped);
    // Turning about the perch axis (+y) at 2 rad/s about the mount point (held where it hangs)
    // slides the grip past the slip torque.
    let r = Vector3::new(0.0, 0.0, MOUNT);
    let mount = sim.vehicle.position + sim.vehicle.attitude * r;
    let mut angle = 0.0;
    for _ in 0..2000 {
        angle += 2.0 * 1e-4;
        let w = Vector3::new(0.0, 2.0, 0.0);
        let attitude = UnitQuaternion::from_scaled_axis(Vector3::new(0.0, angle, 0.0));
        sim.vehicle = VehicleState {
            position: mount - attitude * r,
            velocity: -(attitude * w.cross(&r)),
            attitude,
            angular_velocity: w,
        };
        let rep = sim.sys.step(1e-4, &TipState::rest(), &sim.vehicle).unwrap();
        assert!(!rep.slipped && !rep.let_go && rep.closure.is_none());
        slid += rep.slid;
    }
    assert_eq!(sim.sys.mechanism().state(), State::Gripped);
    let total = sim.sys.mechanism().slip_angle();
    assert!(total > 0.1, "slid {total}");
    assert!((slid - total).abs() < 1e-12, "{slid} against {total}");
    sim.vehicle.velocity = Vector3::zeros();
    sim.vehicle.angular_velocity = Vector3::zeros();
    // The escape: the grip lets go of the hanging drone once, while opening.
    sim.sys.mechanism_mut().escape().unwrap();
    let mut let_go = 0;
    let steps = (sim.sys.mechanism().reel_time() / 1e-4) as usize + 10;
    for _ in 0..steps {
        let r = sim.step(1e-4);
        let_go += usize::from(r.let_go);
        assert!(!r.slipped && r.closure.is_none());
        if r.let_go {
            assert_eq!(r.state, State::Opening);
            assert!(!sim.sys.mechanism().is_holding());
        }
    }
    assert_eq!(let_go, 1);
    assert_eq!(sim.sys.mechanism().state(), State::Released);

    // An overload breaks the grip once: `slipped` in that step only.
    let mut sim = Sim::<f64>::new(physical(0.05, None), 0.0, 0.0, 0.0, 0.0);
    sim.sys.mechanism_mut().trigger().unwrap();
    for _ in 0..2000 {
        sim.step(1e-4);
    }
    assert_eq!(sim.sys.mechanism().state(), State::Gripped);
    sim.extra = Vector3::new(0.0, 0.0, -20.0 * weight);
    let mut slipped = 0;
    for _ in 0..2000 {
        let r = sim.step(1e-4);
        slipped += usize::from(r.slipped);
        if r.slipped {
            assert_eq!(r.state, State::Slipped);
        }
        assert!(!r.let_go && r.closure.is_none());
    }
    assert_eq!(slipped, 1);
    assert_eq!(sim.sys.mechanism().state(), State::Slipped);
}
