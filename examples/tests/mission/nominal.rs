//! The paper's experiment: every family perches, hangs with the propellers off, escapes and
//! lands; the strips close in under 100 ms; the same seed gives the same bytes.

use perching_mission::flight::Phase;
use perching_mission::record::trace_csv;
use perching_mission::scenario::layout;
use perching_mission::{Family, Scenario};

use crate::{assert_finite, assert_landed_safely, fly, nominal};

#[test]
fn nominal_mission_succeeds_for_every_family() {
    let results = nominal();
    assert_eq!(results.len(), Family::ALL.len());
    for r in results {
        let o = &r.outcome;
        let m = &r.metrics;
        assert!(o.success, "{}: {o:?}", r.family);
        assert_eq!(o.abort, None, "{}", r.family);
        assert!(o.attempts >= 1, "{}", r.family);
        assert_landed_safely(r, "nominal");
        assert_finite(r, "nominal");

        // Contact after the final rise began, closure (trigger → contact) under 100 ms.
        let contact = m.contact_time.expect("contact");
        assert!(
            contact > layout::START_APPROACH && contact < layout::END,
            "{}: contact at {contact} s",
            r.family
        );
        let closure = m.closure_time_ms.expect("closure time");
        assert!(
            closure > 0.0 && closure < 100.0,
            "{}: closure {closure} ms",
            r.family
        );
        eprintln!(
            "nominal {:<14} contact at {contact:.2} s (attempt {}), closure {closure:.1} ms",
            r.family.to_string(),
            o.attempts
        );

        // The hang: the scheduled 6 s with every rotor command at zero, drawing (almost)
        // nothing, so perching saved energy against hovering.
        assert!(
            (m.perched_s - layout::HANG).abs() < 0.02,
            "{}: perched {} s",
            r.family,
            m.perched_s
        );
        let hanging: Vec<_> = r
            .trace
            .iter()
            .filter(|row| row.phase == Phase::Perched)
            .collect();
        assert!(!hanging.is_empty(), "{}", r.family);
        for row in hanging {
            assert!(
                row.rotor_command.iter().all(|w| *w == 0.0),
                "{}: rotors on at {}",
                r.family,
                row.t
            );
            assert_eq!(row.grip, perch_model::State::Gripped, "{}", r.family);
        }
        assert!(
            m.energy_saved_j > 0.9 * m.hover_power_w * m.perched_s,
            "{}: {m:?}",
            r.family
        );
        // The attitude statistics around the impact exist (there was an impact).
        for s in m.attitude_error_deg {
            assert!(s.count > 0 && s.mean.is_finite(), "{}: {s:?}", r.family);
        }
    }
}

#[test]
fn same_seed_same_bytes_different_seed_different_bytes() {
    for (i, &family) in Family::ALL.iter().enumerate() {
        let first = trace_csv(&nominal()[i].trace);
        let again = trace_csv(&fly(family, &Scenario::nominal(1)).trace);
        assert!(
            first == again,
            "{family}: seed 1 flown twice gave different CSV"
        );
        assert!(first.starts_with("t,phase,x,y,z,"), "{family}: header");
        let other = trace_csv(&fly(family, &Scenario::nominal(2)).trace);
        assert!(first != other, "{family}: seeds 1 and 2 gave the same CSV");
    }
}

/// Fig. 7's window: every physics step from 1 s before the first contact to 1.5 s after it,
/// its attitude the trace's where both sample the same instant.
#[test]
fn the_contact_window_holds_every_physics_step_around_the_first_contact() {
    let (before, after) = perching_mission::record::CONTACT_WINDOW;
    for r in nominal() {
        let tc = r
            .metrics
            .contact_time
            .expect("the nominal mission touches the bar");
        let w = &r.contact_window;
        let dt = 1.0 / f64::from(r.scenario.rates.physics);
        let (first, last) = (w.first().expect("samples").t, w.last().expect("samples").t);
        assert!(
            (first - (tc - before)).abs() <= 1.5 * dt,
            "{}: starts {first}",
            r.family
        );
        assert!(
            (last - (tc + after)).abs() <= 1.5 * dt,
            "{}: ends {last}",
            r.family
        );
        assert!(
            w.windows(2).all(|p| (p[1].t - p[0].t - dt).abs() < 1e-9),
            "{}: a step is missing",
            r.family
        );
        let mut matched = 0;
        for row in r.trace.iter().filter(|row| row.t >= first && row.t <= last) {
            let s = w
                .iter()
                .find(|s| (s.t - row.t).abs() < 1e-9)
                .expect("the trace's instant is in the window");
            assert!((s.euler_deg - row.euler_deg).norm() < 1e-9, "{}", r.family);
            matched += 1;
        }
        assert!(
            matched > 200,
            "{}: {matched} trace rows in the window",
            r.family
        );
    }
}
