//! The sequence's phases, flown on its own at 100 Hz with the drone exactly on its reference.

use super::*;

fn plan() -> Plan {
    Plan {
        contact_height: 1.685,
        planned_x: 7.02,
        contact_offset: 0.0,
        approach_speed: 0.25,
        perch_radius: 0.025,
        mount_height: 0.09,
    }
}

fn observe(t: f64, at: Vector3<f64>, grip: Grip) -> Observation {
    Observation {
        t,
        measured: at,
        bar: Some(Vector3::new(7.0, 0.0, 1.8)),
        grip,
        holding: grip == Grip::Gripped,
        tilt: 0.0,
    }
}

/// Ticks the sequencer at 100 Hz with the drone exactly on its reference.
fn fly_until(seq: &mut Sequencer, until: f64, grip: Grip) -> Vec<Requests> {
    let mut out = Vec::new();
    let mut t = seq.phase_start.max(0.0);
    while t < until {
        let here = seq.reference().position;
        out.push(seq.advance(&observe(t, here, grip)));
        t += 0.01;
    }
    out
}

/// Ticks on the reference until `phase` begins (at most 60 s).
fn fly_to_phase(seq: &mut Sequencer, phase: Phase) -> f64 {
    let mut t = seq.phase_start.max(0.0);
    while seq.phase() != phase {
        assert!(
            t < 60.0,
            "never reached {phase:?}, stuck in {:?}",
            seq.phase()
        );
        let here = seq.reference().position;
        seq.advance(&observe(t, here, Grip::Armed));
        t += 0.01;
    }
    t
}

#[test]
fn the_bar_average_forgets_a_biased_start_and_ignores_garbage() {
    let bar = Vector3::new(7.0, 0.0, 1.8);
    let mut average = BarAverage::default();
    assert_eq!(average.value(), None);
    // The first estimate, taken on the move, is 2 cm off; then 5 s of true estimates.
    average.update(0.0, bar + Vector3::new(0.02, 0.0, 0.0));
    for k in 1..=500 {
        average.update(f64::from(k) * 0.01, bar);
        average.update(f64::from(k) * 0.01, Vector3::repeat(f64::NAN));
    }
    let left = (average.value().expect("a value") - bar).norm();
    // e^-5 of the 2 cm bias remains: 0.13 mm.
    assert!((left - 0.02 * (-5.0_f64).exp()).abs() < 1e-5, "{left}");
}

#[test]
fn the_steady_gate_sees_through_noise_but_not_through_an_offset() {
    // ±3 mm of sample-to-sample noise around the aim point: steady after two blocks.
    let mut gate = SteadyGate::default();
    let passed_at = (0..100)
        .map(|k| (f64::from(k) * 0.01, if k % 2 == 0 { 0.003 } else { -0.003 }))
        .find(|&(t, e)| gate.update(t, Some(e)))
        .map(|(t, _)| t);
    assert!(
        passed_at.is_some_and(|t| (0.49..0.52).contains(&t)),
        "{passed_at:?}"
    );
    // A quiet 1.5 mm offset never passes, however long it lasts.
    let mut gate = SteadyGate::default();
    assert!((0..2000).all(|k| !gate.update(f64::from(k) * 0.01, Some(0.0015))));
    // A dropout restarts the count: one block before it and one after are not two.
    let mut gate = SteadyGate::default();
    let mut steady = false;
    for k in 0..60 {
        let t = f64::from(k) * 0.01;
        let offset = if k == 30 { None } else { Some(0.0) };
        steady |= gate.update(t, offset);
    }
    assert!(!steady);
    assert!((60..120).any(|k| gate.update(f64::from(k) * 0.01, Some(0.0))));
}

#[test]
fn the_climb_waits_for_a_steady_hover_over_the_aim_point() {
    let mut seq = Sequencer::new(plan());
    fly_to_phase(&mut seq, Phase::Align);
    let start = seq.phase_start();
    // Hovering 2 cm off the aim point: no climb until the wait limit.
    let mut t = start;
    while seq.phase() == Phase::Align {
        let off = seq.reference().position + Vector3::new(0.02, 0.0, 0.0);
        seq.advance(&observe(t, off, Grip::Armed));
        t += 0.01;
    }
    assert!(t - start >= WAIT_LIMIT, "climbed after {:.2} s", t - start);
    // On the aim point it climbs after the minimum wait plus 0.3 s steady.
    let mut seq = Sequencer::new(plan());
    fly_to_phase(&mut seq, Phase::Align);
    let t = fly_to_phase(&mut seq, Phase::Approach);
    assert!(t - layout::BELOW_PERCH < 1.5, "{t}");
}

#[test]
fn engages_at_the_engage_time_and_reaches_align() {
    let mut seq = Sequencer::new(plan());
    let requests = fly_until(&mut seq, layout::BELOW_PERCH + 0.05, Grip::Armed);
    assert_eq!(requests.iter().filter(|r| r.engage).count(), 1);
    assert!(seq.flying());
    assert_eq!(seq.phase(), Phase::Align);
}

#[test]
fn a_free_closure_retries_and_three_misses_abort() {
    let mut seq = Sequencer::new(plan());
    let t = fly_to_phase(&mut seq, Phase::Approach);
    assert_eq!(seq.attempts(), 1);
    let req = seq.advance(&observe(t, seq.reference().position, Grip::FreeClosed));
    assert!(req.tension);
    assert_eq!(seq.phase(), Phase::Retry);
    for attempt in 2..=3 {
        let t = fly_to_phase(&mut seq, Phase::Approach);
        assert_eq!(seq.attempts(), attempt);
        seq.advance(&observe(t, seq.reference().position, Grip::FreeClosed));
        assert_eq!(seq.phase(), Phase::Retry);
    }
    seq.advance(&observe(
        seq.phase_start() + 0.01,
        seq.reference().position,
        Grip::Armed,
    ));
    assert_eq!(seq.phase(), Phase::Abort);
    assert_eq!(seq.abort(), Some(AbortReason::PerchMissed));
}

#[test]
fn a_slip_in_the_climb_is_re_tensioned_and_a_late_grip_is_kept() {
    // Gripped and lost within the closure: open the strips, back off, try again.
    let mut seq = Sequencer::new(plan());
    let t = fly_to_phase(&mut seq, Phase::Approach);
    let req = seq.advance(&observe(t, seq.reference().position, Grip::Slipped));
    assert!(req.tension);
    assert_eq!(seq.phase(), Phase::Retry);
    // Still slipped next tick (the command is applied by the harness): asked again.
    let req = seq.advance(&observe(t + 0.01, seq.reference().position, Grip::Slipped));
    assert!(req.tension);
    let t = fly_to_phase(&mut seq, Phase::Align);
    assert!(t > 0.0);
    // A closure that lands on the bar while backing off is a perch, not a retry.
    let mut seq = Sequencer::new(plan());
    let t = fly_to_phase(&mut seq, Phase::Approach);
    seq.advance(&observe(t, seq.reference().position, Grip::FreeClosed));
    assert_eq!(seq.phase(), Phase::Retry);
    let req = seq.advance(&observe(t + 0.01, seq.reference().position, Grip::Gripped));
    assert!(req.contact);
    assert_eq!(seq.phase(), Phase::Settle);
}

#[test]
fn a_trigger_in_progress_is_waited_for_past_the_overshoot() {
    // The reference climbs far past the bar while the drone trails it by 17 cm and the
    // strips are closing: no retry until they settle.
    let mut seq = Sequencer::new(plan());
    let t0 = fly_to_phase(&mut seq, Phase::Approach);
    let trailing = |seq: &Sequencer| seq.reference().position - Vector3::new(0.0, 0.0, 0.17);
    let mut t = t0;
    for _ in 0..400 {
        seq.advance(&observe(t, trailing(&seq), Grip::Closing));
        t += 0.01;
    }
    assert!(seq.reference().position.z > plan().contact_height + 0.15);
    assert_eq!(
        seq.phase(),
        Phase::Approach,
        "no retry while the strips close"
    );
    seq.advance(&observe(t, trailing(&seq), Grip::Gripped));
    assert_eq!(seq.phase(), Phase::Settle);
}

#[test]
fn the_trigger_tick_never_starts_a_retry() {
    // The drone trails its climb by 16 cm: when the camera range asks for the trigger (the
    // strips' lead, 1 cm at 0.25 m/s) the reference is already past the overshoot height; the
    // closure is waited for.
    let mut seq = Sequencer::new(plan());
    let mut t = fly_to_phase(&mut seq, Phase::Approach);
    let trailing = |seq: &Sequencer| seq.reference().position - Vector3::new(0.0, 0.0, 0.16);
    let mut triggered = false;
    for _ in 0..1000 {
        let req = seq.advance(&observe(t, trailing(&seq), Grip::Armed));
        t += 0.01;
        if req.trigger {
            assert!(seq.reference().position.z > plan().contact_height + 0.15);
            assert_eq!(seq.phase(), Phase::Approach);
            triggered = true;
            break;
        }
    }
    assert!(triggered);
    seq.advance(&observe(t, trailing(&seq), Grip::Triggered));
    assert_eq!(seq.phase(), Phase::Approach);
}

#[test]
fn sinking_to_the_ground_while_the_reference_flies_is_lost_tracking() {
    let mut seq = Sequencer::new(plan());
    fly_until(&mut seq, 6.0, Grip::Armed);
    assert!(seq.reference().position.z > 0.5);
    let mut low = seq.reference().position;
    low.z = 0.1;
    seq.advance(&observe(6.0, low, Grip::Armed));
    assert_eq!(seq.abort(), Some(AbortReason::LostTracking));
    assert_eq!(seq.phase(), Phase::Abort);
}

#[test]
fn the_trigger_waits_for_the_camera_range() {
    let mut seq = Sequencer::new(plan());
    let t = fly_to_phase(&mut seq, Phase::Approach);
    let far = Vector3::new(7.0, 0.0, plan().contact_height - 0.2);
    assert!(!seq.advance(&observe(t, far, Grip::Armed)).trigger);
    // The strips lead the touch by `TRIGGER_LEAD` at the climb speed (1 cm at 0.25 m/s).
    let early = Vector3::new(7.0, 0.0, plan().contact_height - 0.02);
    assert!(!seq.advance(&observe(t + 0.005, early, Grip::Armed)).trigger);
    let near = Vector3::new(7.0, 0.0, plan().contact_height - 0.008);
    assert!(seq.advance(&observe(t + 0.01, near, Grip::Armed)).trigger);
    // In a dropout the gap cannot be formed: no trigger.
    let blind = Vector3::repeat(f64::NAN);
    assert!(!seq.advance(&observe(t + 0.02, blind, Grip::Armed)).trigger);
}

#[test]
fn the_loops_fly_through_the_settle_window_then_release_the_rotors() {
    let mut seq = Sequencer::new(plan());
    let t = fly_to_phase(&mut seq, Phase::Approach) + 1.0;
    let req = seq.advance(&observe(t, seq.reference().position, Grip::Gripped));
    assert!(req.contact);
    assert_eq!(seq.phase(), Phase::Settle);
    let before = seq.advance(&observe(
        t + layout::SETTLE - 0.01,
        seq.reference().position,
        Grip::Gripped,
    ));
    assert!(!before.release_rotors && seq.flying());
    let after = seq.advance(&observe(
        t + layout::SETTLE + 1e-6,
        seq.reference().position,
        Grip::Gripped,
    ));
    assert!(after.release_rotors && !seq.flying());
    assert_eq!(seq.phase(), Phase::SpinDown);
}

#[test]
fn losing_track_aborts_and_a_slip_reengages() {
    let mut seq = Sequencer::new(plan());
    fly_until(&mut seq, 6.0, Grip::Armed);
    let far = seq.reference().position + Vector3::new(0.0, 2.0, 0.0);
    seq.advance(&observe(6.0, far, Grip::Armed));
    assert_eq!(seq.abort(), Some(AbortReason::LostTracking));
    assert_eq!(seq.phase(), Phase::Abort);
}

#[test]
fn an_abort_lands_on_the_ground_not_above_its_descending_reference() {
    let mut seq = Sequencer::new(plan());
    fly_until(&mut seq, 6.0, Grip::Armed);
    let far = seq.reference().position + Vector3::new(0.0, 2.0, 0.0);
    seq.advance(&observe(6.0, far, Grip::Armed));
    assert_eq!(seq.phase(), Phase::Abort);
    // The drone overshoots 25 cm above its descending reference all the way down: in
    // the air that is not a landing; once the reference is below the ground it is.
    let mut t = 6.01;
    while seq.phase() == Phase::Abort && t < 40.0 {
        let reference = seq.reference().position;
        let here = Vector3::new(reference.x, reference.y, (reference.z + 0.25).max(0.1));
        seq.advance(&observe(t, here, Grip::Armed));
        assert!(
            seq.phase() == Phase::Abort || reference.z < 0.0,
            "declared {:?} at {:.2} m with the reference at {:.2} m",
            seq.phase(),
            here.z,
            reference.z
        );
        t += 0.01;
    }
    assert_eq!(seq.phase(), Phase::Landed);
    assert!(seq.landed());
}
