//! Each family's two loops: they build for every family and every ratio pair across the
//! tuning search's range, a refusal names the family and the loop, and the loops push the right way: a loop
//! at rest on its reference asks for the weight, an error is corrected, a refused measurement
//! is held.

use nalgebra::{SVector, Vector3};
use perching_mission::Family;
use perching_mission::error::{Error, LoopKind};
use perching_mission::flight::{FlightController, LoopRatios, Tuning, split};
use perching_mission::study::tune::RATIO_BOUNDS;
use sat_control::{ControlOutput, Reference, Status};

fn build(family: Family, tuning: &Tuning) -> FlightController {
    FlightController::new(family, tuning, 0.01, 0.002).unwrap_or_else(|e| panic!("{family}: {e}"))
}

#[test]
fn every_family_builds_with_the_default_tuning_and_keeps_its_ratios() {
    let tuning = Tuning::default();
    for family in Family::EVERY {
        let c = build(family, &tuning);
        assert_eq!(c.family, family);
        assert_eq!(c.ratios, tuning.ratios_of(family));
        assert!(format!("{c:?}").contains(&format!("{family:?}")));
    }
}

#[test]
fn every_family_builds_at_every_ratio_pair_of_the_tuning_grid() {
    for family in Family::EVERY {
        let grid = [RATIO_BOUNDS.lo, 1.0, 3.0, 8.0, RATIO_BOUNDS.hi];
        for &rp in &grid {
            for &ra in &grid {
                let tuning = Tuning::default().with_ratios(
                    family,
                    LoopRatios {
                        position: rp,
                        attitude: ra,
                    },
                );
                FlightController::new(family, &tuning, 0.01, 0.002)
                    .unwrap_or_else(|e| panic!("{family} at ({rp}, {ra}): {e}"));
            }
        }
    }
}

#[test]
fn a_refused_ratio_names_the_family_and_the_loop() {
    for family in Family::EVERY {
        for (ratios, kind) in [
            (
                LoopRatios {
                    position: 0.0,
                    attitude: 3.0,
                },
                LoopKind::Position,
            ),
            (
                LoopRatios {
                    position: 3.0,
                    attitude: f64::NAN,
                },
                LoopKind::Attitude,
            ),
        ] {
            let tuning = Tuning::default().with_ratios(family, ratios);
            let e = FlightController::new(family, &tuning, 0.01, 0.002).expect_err("refused");
            match &e {
                Error::Build {
                    family: f,
                    loop_kind,
                    ..
                } => {
                    assert_eq!(*f, family);
                    assert_eq!(*loop_kind, kind);
                }
                other => panic!("{family}: {other}"),
            }
            let text = e.to_string();
            assert!(
                text.starts_with(&format!("{family} {kind} loop: ")),
                "{text}"
            );
        }
    }
}

#[test]
fn another_familys_bad_ratio_does_not_stop_a_family_from_building() {
    let tuning = Tuning::default().with_ratios(Family::Pid, LoopRatios::both(-1.0));
    build(Family::CascadedEhgo, &tuning);
    assert!(FlightController::new(Family::Pid, &tuning, 0.01, 0.002).is_err());
}

fn run_position(
    c: &mut FlightController,
    measured: Vector3<f64>,
    target: Vector3<f64>,
    ticks: usize,
) -> ControlOutput<f64, 3> {
    let reference = Reference::hold(target);
    let mut out = c.position.tick(&measured, &reference);
    for _ in 1..ticks {
        c.position.report_applied(&out.u).expect("finite");
        out = c.position.tick(&measured, &reference);
    }
    out
}

#[test]
fn a_position_loop_at_rest_on_its_reference_asks_for_the_weight_and_nothing_sideways() {
    let tuning = Tuning::default();
    let weight = tuning.nominal_mass * tuning.gravity;
    let here = Vector3::new(3.0, 0.0, 1.0);
    for family in Family::EVERY {
        let mut c = build(family, &tuning);
        c.position.reset(&here).expect("reset");
        let out = run_position(&mut c, here, here, 100);
        assert!(out.status.is_fresh(), "{family}");
        assert!(
            (out.u.z - weight).abs() < 0.02 * weight,
            "{family}: {}",
            out.u
        );
        assert!(
            out.u.x.abs() < 0.05 && out.u.y.abs() < 0.05,
            "{family}: {}",
            out.u
        );
    }
}

#[test]
fn a_position_loop_pushes_towards_its_reference() {
    let tuning = Tuning::default();
    let weight = tuning.nominal_mass * tuning.gravity;
    let target = Vector3::new(3.0, 0.0, 1.0);
    for family in Family::EVERY {
        let mut c = build(family, &tuning);
        let measured = target + Vector3::new(0.1, -0.1, -0.1);
        c.position.reset(&measured).expect("reset");
        let out = run_position(&mut c, measured, target, 20);
        assert!(out.u.x < 0.0, "{family}: {}", out.u);
        assert!(out.u.y > 0.0, "{family}: {}", out.u);
        assert!(out.u.z > weight, "{family}: {}", out.u);
    }
}

#[test]
fn an_attitude_loop_rights_a_roll_and_respects_its_bound() {
    let tuning = Tuning::default();
    for family in Family::EVERY {
        let mut c = build(family, &tuning);
        let rolled = Vector3::new(0.1, -0.05, 0.0);
        c.attitude.reset(&rolled).expect("reset");
        let reference = Reference::hold(Vector3::zeros());
        let mut out = c.attitude.tick(&rolled, &reference);
        for _ in 0..20 {
            c.attitude.report_applied(&out.u).expect("finite");
            out = c.attitude.tick(&rolled, &reference);
        }
        assert!(out.u.x < 0.0 && out.u.y > 0.0, "{family}: {}", out.u);
        for i in 0..3 {
            let ceiling = tuning.torque_bound[i] * (1.0 + tuning.overshoot);
            assert!(
                out.u[i].abs() <= ceiling + 1e-9,
                "{family} axis {i}: {}",
                out.u[i]
            );
        }
    }
}

#[test]
fn a_huge_error_saturates_within_the_bound() {
    let tuning = Tuning::default();
    for family in Family::EVERY {
        let mut c = build(family, &tuning);
        let far = Vector3::new(50.0, 0.0, 1.0);
        c.position.reset(&far).expect("reset");
        let out = run_position(&mut c, far, Vector3::new(0.0, 0.0, 1.0), 5);
        let (u, saturated) = split(&out);
        assert!(saturated, "{family}: {:?}", out.status);
        let ceiling = tuning.force_bound[0] * (1.0 + tuning.overshoot);
        assert!(u.x < 0.0 && u.x.abs() <= ceiling + 1e-9, "{family}: {u}");
    }
}

#[test]
fn a_non_finite_measurement_is_held_and_the_loop_carries_on() {
    let tuning = Tuning::default();
    let here = Vector3::new(0.0, 0.0, 1.0);
    for family in Family::EVERY {
        let mut c = build(family, &tuning);
        c.position.reset(&here).expect("reset");
        let good = run_position(&mut c, here, here, 10);
        let reference = Reference::hold(here);
        for bad in [
            Vector3::new(f64::NAN, 0.0, 1.0),
            Vector3::new(0.0, f64::INFINITY, 1.0),
        ] {
            let held = c.position.tick(&bad, &reference);
            assert!(!held.status.is_fresh(), "{family}: {:?}", held.status);
            assert!(held.u.iter().all(|v| v.is_finite()));
            assert!(
                (held.u - good.u).norm() < 1.0,
                "{family}: {} vs {}",
                held.u,
                good.u
            );
        }
        assert!(c.position.reset(&Vector3::repeat(f64::NAN)).is_err());
        assert!(
            c.position
                .report_applied(&Vector3::repeat(f64::NAN))
                .is_err()
        );
        let again = c.position.tick(&here, &reference);
        assert!(again.status.is_fresh(), "{family}");
    }
}

#[test]
fn split_reports_saturation_only_for_a_saturated_command() {
    let u = SVector::<f64, 3>::new(1.0, 2.0, 3.0);
    for (status, saturated) in [
        (Status::Ok, false),
        (Status::Saturated, true),
        (Status::HeldMeasurementRejected, false),
    ] {
        let (v, s) = split(&ControlOutput { u, status });
        assert_eq!(v, u);
        assert_eq!(s, saturated, "{status:?}");
    }
}
