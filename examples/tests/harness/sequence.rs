//! The flight sequence's phases without a mission: `Sequencer::advance` fed synthetic
//! observations at 100 Hz, the drone exactly on its reference unless a test says otherwise.

use nalgebra::Vector3;
use perch_model::State as Grip;
use perching_mission::flight::{AbortReason, Observation, Phase, Plan, Requests, Sequencer};
use perching_mission::scenario::layout;

use crate::{bar, plan};

fn observe(t: f64, at: Vector3<f64>, grip: Grip) -> Observation {
    Observation {
        t,
        measured: at,
        bar: Some(bar()),
        grip,
        holding: grip == Grip::Gripped,
        tilt: 0.0,
    }
}

/// Ticks on the reference from the current phase's start (or `t`) until `phase` begins,
/// with the mechanism in `grip`; returns the time of the first tick in `phase` and the
/// requests of every tick.
fn run_to(seq: &mut Sequencer, t: &mut f64, phase: Phase, grip: Grip) -> Vec<Requests> {
    let mut requests = Vec::new();
    while seq.phase() != phase {
        assert!(
            *t < 80.0,
            "never reached {phase:?}, stuck in {:?}",
            seq.phase()
        );
        let here = seq.reference().position;
        requests.push(seq.advance(&observe(*t, here, grip)));
        *t += 0.01;
    }
    requests
}

/// A sequencer flown on its reference to the start of the final climb; returns the time.
fn at_approach(plan: Plan) -> (Sequencer, f64) {
    let mut seq = Sequencer::new(plan);
    let mut t = 0.0;
    run_to(&mut seq, &mut t, Phase::Approach, Grip::Armed);
    (seq, t)
}

/// A sequencer that gripped the bar and is in `Settle`.
fn gripped() -> (Sequencer, f64) {
    let (mut seq, mut t) = at_approach(plan());
    let req = seq.advance(&observe(t, seq.reference().position, Grip::Gripped));
    assert!(req.contact);
    t += 0.01;
    (seq, t)
}

#[test]
fn a_new_sequencer_waits_on_the_ground_until_the_engage_time() {
    let mut seq = Sequencer::new(plan());
    assert_eq!(seq.phase(), Phase::Grounded);
    assert!(!seq.flying());
    let mut t = 0.0;
    while t < layout::ENGAGE - 0.005 {
        let req = seq.advance(&observe(t, Vector3::zeros(), Grip::Armed));
        assert_eq!(req, Requests::default(), "t = {t}");
        t += 0.01;
    }
    assert_eq!(seq.phase(), Phase::Grounded);
    assert_eq!(seq.reference().position, Vector3::zeros());
    let req = seq.advance(&observe(layout::ENGAGE, Vector3::zeros(), Grip::Armed));
    assert!(req.engage);
    assert!(seq.flying());
    assert_eq!(seq.phase(), Phase::Takeoff);
    assert_eq!(seq.phase_start(), layout::ENGAGE);
}

#[test]
fn the_takeoff_starts_from_where_the_drone_stands() {
    let mut seq = Sequencer::new(plan());
    let standing = Vector3::new(0.01, -0.02, -0.001);
    seq.advance(&observe(layout::ENGAGE, standing, Grip::Armed));
    assert!((seq.reference().position - standing).norm() < 1e-12);
    // …and ends at the cruise altitude above the origin.
    let mut t = layout::ENGAGE + 0.01;
    run_to(&mut seq, &mut t, Phase::ToWindStation, Grip::Armed);
    let r = seq.reference().position;
    assert!(
        (r - Vector3::new(0.0, 0.0, layout::ALTITUDE)).norm() < 1e-3,
        "{r}"
    );
}

#[test]
fn the_phases_before_the_perch_follow_the_schedule() {
    let mut seq = Sequencer::new(plan());
    let mut t = 0.0;
    for (phase, at) in [
        (Phase::Takeoff, layout::ENGAGE),
        (Phase::ToWindStation, layout::TAKEOFF_DONE),
        (Phase::WindHold, layout::AT_WIND_STATION),
        (Phase::ToPerch, layout::LEAVE_WIND_STATION),
        (Phase::Align, layout::BELOW_PERCH),
    ] {
        run_to(&mut seq, &mut t, phase, Grip::Armed);
        assert!(
            (seq.phase_start() - at).abs() < 0.011,
            "{phase:?} began at {} instead of {at}",
            seq.phase_start()
        );
    }
    // Holding at the wind station all through the gust window.
    let mut seq = Sequencer::new(plan());
    let mut t = 0.0;
    run_to(&mut seq, &mut t, Phase::WindHold, Grip::Armed);
    let station = layout::v(layout::WIND_STATION);
    while t < layout::LEAVE_WIND_STATION - 0.01 {
        seq.advance(&observe(t, seq.reference().position, Grip::Armed));
        assert!((seq.reference().position - station).norm() < 1e-9);
        assert_eq!(seq.reference().velocity, Vector3::zeros());
        t += 0.01;
    }
}

#[test]
fn the_align_hover_centres_on_the_bar_the_camera_sees_plus_the_offset() {
    for offset in [0.0, 0.01, -0.015] {
        let mut p = plan();
        p.contact_offset = offset;
        let mut seq = Sequencer::new(p);
        let mut t = 0.0;
        run_to(&mut seq, &mut t, Phase::Align, Grip::Armed);
        // The planned point (2 cm off the bar) is what the transit flew to.
        assert!((seq.reference().position.x - (7.02 + offset)).abs() < 1e-3);
        let (seq, _) = {
            let mut t2 = t;
            run_to(&mut seq, &mut t2, Phase::Approach, Grip::Armed);
            (seq, t2)
        };
        let aim = seq.reference().position;
        assert!(
            (aim.x - (bar().x + offset)).abs() < 5e-4,
            "offset {offset}: climbs from x = {}",
            aim.x
        );
        assert!((aim.z - (p.contact_height - layout::APPROACH_DEPTH)).abs() < 1e-3);
    }
}

#[test]
fn the_climb_never_starts_while_the_strips_are_not_armed() {
    let mut seq = Sequencer::new(plan());
    let mut t = 0.0;
    run_to(&mut seq, &mut t, Phase::Align, Grip::Armed);
    while t < layout::BELOW_PERCH + 20.0 {
        seq.advance(&observe(t, seq.reference().position, Grip::Tensioning));
        t += 0.01;
    }
    assert_eq!(seq.phase(), Phase::Align);
    assert_eq!(seq.attempts(), 0);
    // Once armed it climbs at the next tick (the wait limit has long passed).
    seq.advance(&observe(t, seq.reference().position, Grip::Armed));
    assert_eq!(seq.phase(), Phase::Approach);
    assert_eq!(seq.attempts(), 1);
}

#[test]
fn a_blind_hover_climbs_only_at_the_wait_limit() {
    let mut seq = Sequencer::new(plan());
    let mut t = 0.0;
    run_to(&mut seq, &mut t, Phase::Align, Grip::Armed);
    let start = seq.phase_start();
    let blind = Vector3::repeat(f64::NAN);
    while seq.phase() == Phase::Align {
        assert!(t < start + 30.0);
        seq.advance(&observe(t, blind, Grip::Armed));
        t += 0.01;
    }
    let waited = t - 0.01 - start;
    assert!((14.99..15.02).contains(&waited), "climbed after {waited} s");
    // In the dropout the sequence flew on its reference: no lost-tracking abort.
    assert_eq!(seq.abort(), None);
}

#[test]
fn a_retry_waits_at_most_four_seconds_for_a_steady_hover() {
    let (mut seq, mut t) = at_approach(plan());
    seq.advance(&observe(t, seq.reference().position, Grip::FreeClosed));
    assert_eq!(seq.phase(), Phase::Retry);
    t += 0.01;
    run_to(&mut seq, &mut t, Phase::Align, Grip::Armed);
    let start = seq.phase_start();
    // Hovering 2 cm off the aim point: never steady.
    while seq.phase() == Phase::Align {
        let off = seq.reference().position + Vector3::new(0.02, 0.0, 0.0);
        seq.advance(&observe(t, off, Grip::Armed));
        t += 0.01;
    }
    let waited = t - 0.01 - start;
    assert!(
        (3.99..4.02).contains(&waited),
        "second climb after {waited} s"
    );
    assert_eq!(seq.attempts(), 2);
}

#[test]
fn a_retry_backs_off_thirty_centimetres_and_re_aligns_after_a_second_and_a_half() {
    let (mut seq, mut t) = at_approach(plan());
    // Let the climb rise a little first.
    for _ in 0..50 {
        seq.advance(&observe(t, seq.reference().position, Grip::Armed));
        t += 0.01;
    }
    let before = seq.reference().position;
    seq.advance(&observe(t, before, Grip::FreeClosed));
    assert_eq!(seq.phase(), Phase::Retry);
    let retry_start = t;
    t += 0.01;
    // The strips re-arm; the back-off completes.
    let mut last = before;
    while t < retry_start + 1.49 {
        seq.advance(&observe(t, seq.reference().position, Grip::Armed));
        last = seq.reference().position;
        t += 0.01;
    }
    assert_eq!(seq.phase(), Phase::Retry);
    assert!(
        (before.z - last.z - 0.3).abs() < 0.01,
        "backed off {}",
        before.z - last.z
    );
    seq.advance(&observe(retry_start + 1.5, last, Grip::Armed));
    assert_eq!(seq.phase(), Phase::Align);
}

#[test]
fn a_successful_perch_runs_through_every_phase_to_the_landing() {
    let (mut seq, mut t) = gripped();
    assert_eq!(seq.phase(), Phase::Settle);
    assert!(seq.flying());
    let mut seen: Vec<(Phase, Requests)> = Vec::new();
    fn step(seq: &mut Sequencer, t: &mut f64, grip: Grip, seen: &mut Vec<(Phase, Requests)>) {
        let req = seq.advance(&observe(*t, seq.reference().position, grip));
        seen.push((seq.phase(), req));
        *t += 0.01;
    }
    while seq.phase() == Phase::Settle {
        step(&mut seq, &mut t, Grip::Gripped, &mut seen);
    }
    assert_eq!(seq.phase(), Phase::SpinDown);
    assert!(!seq.flying());
    let (_, req) = seen.last().copied().expect("a tick");
    assert!(req.release_rotors);
    while seq.phase() == Phase::SpinDown {
        step(&mut seq, &mut t, Grip::Gripped, &mut seen);
    }
    assert_eq!(seq.phase(), Phase::Perched);
    assert!(seq.reached_perched());
    assert_eq!(seen.last().map(|s| s.1.perched), Some(Some(true)));
    let perched_at = seq.phase_start();
    while seq.phase() == Phase::Perched {
        step(&mut seq, &mut t, Grip::Gripped, &mut seen);
    }
    assert!((seq.phase_start() - perched_at - layout::HANG).abs() < 0.011);
    assert_eq!(seq.phase(), Phase::SpinUp);
    let (_, req) = seen.last().copied().expect("a tick");
    assert_eq!(req.perched, Some(false));
    assert!(req.release_rotors);
    while seq.phase() == Phase::SpinUp {
        step(&mut seq, &mut t, Grip::Gripped, &mut seen);
    }
    assert_eq!(seq.phase(), Phase::Escape);
    let (_, req) = seen.last().copied().expect("a tick");
    assert!(req.engage && req.escape);
    assert!(seq.flying());
    // The strips open over the reel time: still Escape until they are released.
    for _ in 0..20 {
        step(&mut seq, &mut t, Grip::Opening, &mut seen);
    }
    assert_eq!(seq.phase(), Phase::Escape);
    assert!(!seq.released());
    step(&mut seq, &mut t, Grip::Released, &mut seen);
    assert_eq!(seq.phase(), Phase::Descend);
    assert!(seq.released());
    let mut t_guard = 0;
    while seq.phase() != Phase::Landed {
        step(&mut seq, &mut t, Grip::Released, &mut seen);
        t_guard += 1;
        assert!(t_guard < 4000, "stuck in {:?}", seq.phase());
    }
    assert!(seq.landed());
    assert!(!seq.flying());
    assert_eq!(seq.abort(), None);
    let order: Vec<Phase> = seen.iter().map(|s| s.0).fold(Vec::new(), |mut v, p| {
        if v.last() != Some(&p) {
            v.push(p);
        }
        v
    });
    assert_eq!(
        order,
        [
            Phase::Settle,
            Phase::SpinDown,
            Phase::Perched,
            Phase::SpinUp,
            Phase::Escape,
            Phase::Descend,
            Phase::ToLanding,
            Phase::Landing,
            Phase::Landed
        ]
    );
    // The landing point is the layout's.
    let end = seq.reference().position;
    assert!((end.x - layout::LANDING[0]).abs() < 1e-6 && (end.y - layout::LANDING[1]).abs() < 1e-6);
    // The engage request came once, at the escape; no trigger, no tension.
    assert_eq!(seen.iter().filter(|s| s.1.engage).count(), 1);
    assert!(seen.iter().all(|s| !s.1.trigger && !s.1.tension));
}

#[test]
fn the_settle_waits_for_the_mechanism_to_hold() {
    let (mut seq, mut t) = gripped();
    // Gripped but not (yet) holding the weight: no spin-down, however long.
    while t < 30.0 {
        let mut obs = observe(t, seq.reference().position, Grip::Gripped);
        obs.holding = false;
        assert!(!seq.advance(&obs).release_rotors);
        t += 0.01;
    }
    assert_eq!(seq.phase(), Phase::Settle);
}

#[test]
fn a_slip_while_hanging_aborts_and_re_engages_the_loops() {
    let (mut seq, mut t) = gripped();
    run_to(&mut seq, &mut t, Phase::Perched, Grip::Gripped);
    assert!(!seq.flying());
    let req = seq.advance(&observe(t, seq.reference().position, Grip::Slipped));
    assert!(req.engage, "the loops must catch the falling drone");
    assert_eq!(seq.phase(), Phase::Abort);
    assert_eq!(seq.abort(), Some(AbortReason::Slipped));
    assert!(seq.flying());
}

#[test]
fn a_slip_in_the_settle_aborts_without_a_second_engage() {
    let (mut seq, t) = gripped();
    let req = seq.advance(&observe(t, seq.reference().position, Grip::Slipped));
    assert!(!req.engage, "the loops were flying already");
    assert_eq!(seq.phase(), Phase::Abort);
    assert_eq!(seq.abort(), Some(AbortReason::Slipped));
}

#[test]
fn a_slip_during_the_escape_counts_as_let_go() {
    let (mut seq, mut t) = gripped();
    run_to(&mut seq, &mut t, Phase::Escape, Grip::Gripped);
    seq.advance(&observe(t, seq.reference().position, Grip::Slipped));
    assert_eq!(seq.phase(), Phase::Descend);
    assert!(seq.released());
    assert_eq!(seq.abort(), None);
}

#[test]
fn excessive_tilt_aborts_a_flying_drone_only() {
    // On the ground the tilt switch is ignored.
    let mut seq = Sequencer::new(plan());
    let mut obs = observe(0.1, Vector3::zeros(), Grip::Armed);
    obs.tilt = 80_f64.to_radians();
    seq.advance(&obs);
    assert_eq!(seq.abort(), None);
    // In flight 70° is the limit.
    let mut seq = Sequencer::new(plan());
    let mut t = 0.0;
    run_to(&mut seq, &mut t, Phase::WindHold, Grip::Armed);
    let mut obs = observe(t, seq.reference().position, Grip::Armed);
    obs.tilt = 69_f64.to_radians();
    seq.advance(&obs);
    assert_eq!(seq.phase(), Phase::WindHold);
    obs.t += 0.01;
    obs.tilt = 71_f64.to_radians();
    seq.advance(&obs);
    assert_eq!(seq.phase(), Phase::Abort);
    assert_eq!(seq.abort(), Some(AbortReason::ExcessiveTilt));
}

#[test]
fn the_first_abort_reason_is_kept() {
    let mut seq = Sequencer::new(plan());
    let mut t = 0.0;
    run_to(&mut seq, &mut t, Phase::WindHold, Grip::Armed);
    let far = seq.reference().position + Vector3::new(2.0, 0.0, 0.0);
    seq.advance(&observe(t, far, Grip::Armed));
    assert_eq!(seq.abort(), Some(AbortReason::LostTracking));
    let mut obs = observe(t + 0.01, far, Grip::Armed);
    obs.tilt = 1.5;
    seq.advance(&obs);
    assert_eq!(seq.abort(), Some(AbortReason::LostTracking));
    assert_eq!(seq.phase(), Phase::Abort);
}

#[test]
fn sitting_on_the_ground_is_tolerated_in_the_takeoff_but_not_after_it() {
    let mut seq = Sequencer::new(plan());
    let mut t = 0.0;
    while t < layout::TAKEOFF_DONE - 0.005 {
        seq.advance(&observe(t, Vector3::zeros(), Grip::Armed));
        t += 0.01;
    }
    assert_eq!(seq.phase(), Phase::Takeoff);
    assert_eq!(seq.abort(), None);
    while seq.abort().is_none() && t < layout::AT_WIND_STATION {
        seq.advance(&observe(t, Vector3::zeros(), Grip::Armed));
        t += 0.01;
    }
    assert_eq!(seq.abort(), Some(AbortReason::LostTracking));
    assert!(t < layout::TAKEOFF_DONE + 0.05, "aborted at {t}");
}

#[test]
fn an_abort_holds_for_two_seconds_then_descends_at_forty_centimetres_a_second() {
    let mut seq = Sequencer::new(plan());
    let mut t = 0.0;
    run_to(&mut seq, &mut t, Phase::WindHold, Grip::Armed);
    let far = seq.reference().position + Vector3::new(0.0, 1.6, 0.0);
    seq.advance(&observe(t, far, Grip::Armed));
    assert_eq!(seq.phase(), Phase::Abort);
    let start = t;
    // It stops where the drone is, not where the reference was.
    assert!((seq.reference().position - far).norm() < 1e-9);
    t += 0.01;
    while t < start + 1.99 {
        seq.advance(&observe(t, seq.reference().position, Grip::Armed));
        assert!((seq.reference().position - far).norm() < 1e-9);
        t += 0.01;
    }
    for _ in 0..200 {
        seq.advance(&observe(t, seq.reference().position, Grip::Armed));
        t += 0.01;
    }
    let v = seq.reference().velocity.z;
    assert!((v + 0.4).abs() < 1e-9, "descends at {v} m/s");
    assert!(seq.flying());
}

#[test]
fn three_missed_attempts_are_the_most_and_then_it_lands() {
    let (mut seq, mut t) = at_approach(plan());
    for attempt in 1..=3 {
        assert_eq!(seq.attempts(), attempt);
        seq.advance(&observe(t, seq.reference().position, Grip::FreeClosed));
        t += 0.01;
        if attempt < 3 {
            run_to(&mut seq, &mut t, Phase::Approach, Grip::Armed);
        }
    }
    run_to(&mut seq, &mut t, Phase::Landed, Grip::Armed);
    assert_eq!(seq.attempts(), 3);
    assert_eq!(seq.abort(), Some(AbortReason::PerchMissed));
    assert!(seq.landed());
    assert!(!seq.reached_perched());
}

#[test]
fn the_trigger_comes_earlier_on_a_faster_climb() {
    // The lead is the strips' 40 ms at the climb speed: 1 cm at 0.25 m/s, 2 cm at 0.5 m/s.
    for (speed, lead) in [(0.25, 0.01), (0.5, 0.02)] {
        let mut p = plan();
        p.approach_speed = speed;
        let (mut seq, t) = at_approach(p);
        let gap_below =
            |gap: f64| Vector3::new(7.0, 0.0, bar().z - p.perch_radius - p.mount_height - gap);
        let outside = seq.advance(&observe(t, gap_below(lead + 0.001), Grip::Armed));
        assert!(
            !outside.trigger,
            "{speed} m/s: triggered {} cm early",
            lead + 0.001
        );
        let inside = seq.advance(&observe(t + 0.01, gap_below(lead - 0.001), Grip::Armed));
        assert!(
            inside.trigger,
            "{speed} m/s: no trigger {} cm out",
            lead - 0.001
        );
    }
}

#[test]
fn the_trigger_is_asked_for_only_while_the_strips_are_armed() {
    let (mut seq, t) = at_approach(plan());
    let near = Vector3::new(7.0, 0.0, plan().contact_height - 0.01);
    for grip in [Grip::Triggered, Grip::Closing, Grip::Tensioning] {
        assert!(!seq.advance(&observe(t, near, grip)).trigger, "{grip:?}");
    }
    assert_eq!(seq.phase(), Phase::Approach);
}

#[test]
fn phase_codes_are_distinct() {
    let phases = [
        Phase::Grounded,
        Phase::Takeoff,
        Phase::ToWindStation,
        Phase::WindHold,
        Phase::ToPerch,
        Phase::Align,
        Phase::Approach,
        Phase::Settle,
        Phase::SpinDown,
        Phase::Perched,
        Phase::SpinUp,
        Phase::Escape,
        Phase::Descend,
        Phase::ToLanding,
        Phase::Landing,
        Phase::Landed,
        Phase::Retry,
        Phase::Abort,
    ];
    let mut codes: Vec<u8> = phases.iter().map(|p| p.code()).collect();
    codes.sort_unstable();
    codes.dedup();
    assert_eq!(codes.len(), phases.len());
}
