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
