//! The sensors' statistics with fixed seeds: noise standard deviations, latencies, the camera's
//! range, cone and frame rate, dropouts and injected faults, and the LIO's coloured, bounded
//! error.

use nalgebra::{UnitQuaternion, Vector3};
use perching_mission::scenario::{BiasJump, Faults, Window};
use perching_mission::world::sensors::{Delayed, LioSpec, SensorSpec, Sensors};

const H: f64 = 0.01;

fn sensors(scale: f64, seed: u64) -> Sensors {
    Sensors::new(SensorSpec::scaled(scale), None, seed, None)
}

/// Position readings at 100 Hz for `n` samples of a still truth at `at`.
fn still_readings(s: &mut Sensors, n: usize, at: Vector3<f64>) -> Vec<Vector3<f64>> {
    (0..n)
        .map(|i| s.position(i as f64 * H, H, &at, &Vector3::zeros()))
        .collect()
}

fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

#[test]
fn a_delayed_line_delivers_each_sample_after_its_latency_and_keeps_the_newest() {
    let mut line = Delayed::new(0.01);
    assert_eq!(line.read(0.0), None);
    line.push(0.0, 1.0);
    line.push(0.005, 2.0);
    assert_eq!(line.read(0.009), None);
    assert_eq!(line.read(0.01), Some(1.0));
    assert_eq!(line.read(0.0149), Some(1.0));
    assert_eq!(line.read(0.015), Some(2.0));
    // Nothing new: the newest stays.
    assert_eq!(line.read(1.0), Some(2.0));
    let mut instant = Delayed::new(0.0);
    instant.push(3.0, 7);
    assert_eq!(instant.read(3.0), Some(7));
}

#[test]
fn the_position_noise_is_three_millimetres_per_axis_times_the_scale() {
    for scale in [1.0, 2.5] {
        let mut s = sensors(scale, 11);
        let at = Vector3::new(1.0, 2.0, 3.0);
        let samples: Vec<Vector3<f64>> = still_readings(&mut s, 20_001, at)
            .into_iter()
            .skip(1)
            .collect();
        for axis in 0..3 {
            let e: Vec<f64> = samples.iter().map(|p| p[axis] - at[axis]).collect();
            let (mean, std) = mean_std(&e);
            let sigma = 0.003 * scale;
            assert!(
                (std / sigma - 1.0).abs() < 0.03,
                "scale {scale} axis {axis}: {std}"
            );
            assert!(mean.abs() < 4.0 * sigma / (e.len() as f64).sqrt(), "{mean}");
        }
    }
}

#[test]
fn noise_scale_zero_reads_the_truth_exactly_after_the_latency() {
    let mut s = sensors(0.0, 3);
    // A truth moving at 1 m/s along x, sampled at 100 Hz: each reading is the truth of 10 ms
    // before.
    let mut out = Vec::new();
    for i in 0..50 {
        let t = i as f64 * H;
        out.push(s.position(t, H, &Vector3::new(t, 0.0, 0.0), &Vector3::x()));
    }
    assert!(out[0].x.is_nan(), "nothing has arrived at t = 0");
    for (i, p) in out.iter().enumerate().skip(1) {
        let t = i as f64 * H;
        assert!((p.x - (t - 0.01)).abs() < 1e-12, "t = {t}: {}", p.x);
    }
}

#[test]
fn the_attitude_noise_is_two_hundredths_of_a_degree_and_two_milliseconds_late() {
    let mut s = sensors(1.0, 5);
    let truth = UnitQuaternion::from_euler_angles(0.1, -0.05, 0.3);
    let mut errors = [Vec::new(), Vec::new(), Vec::new()];
    for i in 0..20_000 {
        let t = i as f64 * 0.002;
        let e = s.attitude(t, &truth);
        if i == 0 {
            assert!(
                e.iter().all(|v| v.is_nan()),
                "the first estimate is not out yet"
            );
            continue;
        }
        let reference = [0.1, -0.05, 0.3];
        for axis in 0..3 {
            errors[axis].push(e[axis] - reference[axis]);
        }
    }
    for (axis, e) in errors.iter().enumerate() {
        let (mean, std) = mean_std(e);
        let sigma = 0.02_f64.to_radians();
        assert!((std / sigma - 1.0).abs() < 0.03, "axis {axis}: {std}");
        assert!(mean.abs() < 1e-5);
    }
    // The latency: an estimate taken at 0 is out at 2 ms, not at 1 ms.
    let mut s = sensors(0.0, 5);
    assert!(s.attitude(0.0, &truth).x.is_nan());
    assert!(s.attitude(0.001, &truth).x.is_nan());
    assert!((s.attitude(0.002, &truth).x - 0.1).abs() < 1e-12);
}

#[test]
fn the_same_seed_gives_the_same_noise_and_another_seed_other_noise() {
    let at = Vector3::zeros();
    let a = still_readings(&mut sensors(1.0, 42), 200, at);
    let b = still_readings(&mut sensors(1.0, 42), 200, at);
    let c = still_readings(&mut sensors(1.0, 43), 200, at);
    let bits = |v: &[Vector3<f64>]| -> Vec<u64> {
        v.iter()
            .flat_map(|p| p.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(bits(&a[1..]), bits(&c[1..]));
}

#[test]
fn a_dropout_blanks_the_fixes_taken_in_its_window() {
    let window = Window {
        start: 0.2,
        duration: 0.1,
    };
    let mut s = Sensors::new(SensorSpec::scaled(1.0), None, 1, Some(window));
    let out = still_readings(&mut s, 60, Vector3::zeros());
    for (i, p) in out.iter().enumerate().skip(1) {
        // A reading at t is the fix taken at t − 10 ms.
        let taken = (i as f64 - 1.0) * H;
        assert_eq!(p.x.is_nan(), window.contains(taken), "t = {}", i as f64 * H);
    }
}

#[test]
fn a_frozen_sensor_repeats_its_last_output_and_then_recovers() {
    let faults = Faults {
        frozen_position: Some(Window {
            start: 0.3,
            duration: 0.2,
        }),
        ..Faults::default()
    };
    let mut s = Sensors::new(SensorSpec::scaled(1.0), None, 1, None).with_faults(faults);
    let mut out = Vec::new();
    for i in 0..80 {
        let t = i as f64 * H;
        out.push(s.position(t, H, &Vector3::new(t, 0.0, 0.0), &Vector3::x()));
    }
    let frozen = out[29];
    for (i, p) in out.iter().enumerate().take(50).skip(30) {
        assert_eq!(*p, frozen, "i = {i}");
    }
    // Out of the window it follows the moving truth again.
    assert!((out[60].x - 0.59).abs() < 0.02, "{}", out[60].x);
}

#[test]
fn a_bias_jump_shifts_every_fix_from_its_start_on() {
    let faults = Faults {
        position_bias: Some(BiasJump {
            start: 0.2,
            bias: [0.2, -0.2, 0.1],
        }),
        ..Faults::default()
    };
    let mut s = Sensors::new(SensorSpec::scaled(0.0), None, 1, None).with_faults(faults);
    let out = still_readings(&mut s, 50, Vector3::zeros());
    assert_eq!(
        out[20],
        Vector3::zeros(),
        "the fix taken at 0.19 s is clean"
    );
    for p in &out[21..] {
        assert!((p - Vector3::new(0.2, -0.2, 0.1)).norm() < 1e-12, "{p}");
    }
}

fn camera(
    s: &mut Sensors,
    t: f64,
    at: Vector3<f64>,
    attitude: &UnitQuaternion<f64>,
) -> Option<Vector3<f64>> {
    s.camera(t, &at, attitude, &crate::bar())
}

#[test]
fn the_camera_sees_the_bar_within_two_metres_after_forty_milliseconds() {
    let level = UnitQuaternion::identity();
    let below = Vector3::new(6.9, 0.3, 1.0);
    let mut s = sensors(0.0, 1);
    assert_eq!(camera(&mut s, 0.0, below, &level), None);
    assert_eq!(camera(&mut s, 0.039, below, &level), None);
    let seen = camera(&mut s, 0.040, below, &level).expect("a detection");
    // The bar point closest to the camera, in world axes: the y offset is not seen.
    assert!(
        (seen - Vector3::new(0.1, 0.0, 0.8)).norm() < 1e-12,
        "{seen}"
    );
    // Out of range: nothing new, the old detection stays.
    let far = Vector3::new(7.0, 0.0, -0.5);
    let mut s = sensors(0.0, 1);
    for i in 0..30 {
        assert_eq!(camera(&mut s, i as f64 * H, far, &level), None);
    }
}

#[test]
fn the_camera_sees_only_inside_its_upward_cone() {
    let mut s = sensors(0.0, 1);
    // 1 m below and 1.2 m aside: 50° off the vertical, outside the 45° cone.
    let aside = Vector3::new(5.8, 0.0, 0.8);
    for i in 0..30 {
        assert_eq!(
            camera(&mut s, i as f64 * H, aside, &UnitQuaternion::identity()),
            None
        );
    }
    // Tilted 50° towards the bar, the same place sees it.
    let tilted = UnitQuaternion::from_euler_angles(0.0, 50_f64.to_radians(), 0.0);
    let mut s = sensors(0.0, 1);
    let mut seen = None;
    for i in 0..30 {
        seen = seen.or(camera(&mut s, i as f64 * H, aside, &tilted));
    }
    assert!(seen.is_some());
}

#[test]
fn the_camera_takes_thirty_frames_a_second() {
    let mut s = sensors(1.0, 9);
    let below = Vector3::new(7.0, 0.0, 1.2);
    let level = UnitQuaternion::identity();
    let mut changes = 0;
    let mut last = None;
    for i in 0..=1000 {
        let seen = camera(&mut s, i as f64 * 0.001, below, &level);
        if seen.is_some() && seen != last {
            changes += 1;
        }
        last = seen;
    }
    // Frames at 0, 1/30, 2/30 … delivered 40 ms later: 29 of them by t = 1 s.
    assert!(
        (28..=30).contains(&changes),
        "{changes} new detections in a second"
    );
}

#[test]
fn the_lio_error_is_bounded_and_coloured() {
    let mut s = Sensors::new(
        SensorSpec::scaled(1.0),
        Some(LioSpec::scaled(1.0)),
        21,
        None,
    );
    let mut errors = Vec::new();
    for i in 0..3000 {
        let t = i as f64 * H;
        let truth = Vector3::new(0.5 * t.sin(), 0.0, 1.0);
        let velocity = Vector3::new(0.5 * t.cos(), 0.0, 0.0);
        let p = s.position(t, H, &truth, &velocity);
        if i > 2 {
            // The reading is 10 ms old.
            let then = t - 0.01;
            errors.push(p.x - 0.5 * then.sin());
        }
    }
    assert!(
        errors.iter().all(|e| e.is_finite() && e.abs() < 0.05),
        "unbounded"
    );
    let (mean, std) = mean_std(&errors);
    // Lag-one autocorrelation: white noise has none, the filter's error a lot.
    let rho = errors
        .windows(2)
        .map(|w| (w[0] - mean) * (w[1] - mean))
        .sum::<f64>()
        / (errors.len() as f64 * std * std);
    assert!(rho > 0.8, "lag-one correlation {rho}");
    let mut white = sensors(1.0, 21);
    let w = still_readings(&mut white, 3000, Vector3::zeros());
    let wx: Vec<f64> = w[1..].iter().map(|p| p.x).collect();
    let (wm, ws) = mean_std(&wx);
    let rho_white = wx
        .windows(2)
        .map(|v| (v[0] - wm) * (v[1] - wm))
        .sum::<f64>()
        / (wx.len() as f64 * ws * ws);
    assert!(rho_white.abs() < 0.1, "white noise correlated: {rho_white}");
}

#[test]
fn a_lio_dropout_reads_nan_and_the_filter_recovers_after_it() {
    let window = Window {
        start: 1.0,
        duration: 0.5,
    };
    let mut s = Sensors::new(
        SensorSpec::scaled(1.0),
        Some(LioSpec::scaled(1.0)),
        4,
        Some(window),
    );
    let mut out = Vec::new();
    for i in 0..300 {
        let t = i as f64 * H;
        out.push(s.position(t, H, &Vector3::new(0.0, 0.0, 1.0), &Vector3::zeros()));
    }
    assert!(out[120].x.is_nan(), "blind in the dropout");
    assert!(out[250].iter().all(|v| v.is_finite()));
    assert!(
        (out[250] - Vector3::new(0.0, 0.0, 1.0)).norm() < 0.05,
        "{}",
        out[250]
    );
}

/// The attitude noise a seed draws, with position samples interleaved as the world does.
fn attitude_noise(lio: Option<LioSpec>) -> Vec<u64> {
    let mut s = Sensors::new(SensorSpec::scaled(1.0), lio, 77, None);
    let q = UnitQuaternion::identity();
    let mut out = Vec::new();
    for i in 0..50 {
        let t = i as f64 * H;
        s.position(t, H, &Vector3::zeros(), &Vector3::zeros());
        out.push(s.attitude(t, &q).x.to_bits());
    }
    out
}

/// `Sensors::new` says the LIO draws from its own stream "so that switching the sensor model
/// leaves the attitude and camera noise of a seed unchanged"; its accelerometer noise is drawn
/// from the shared stream, so the claim does not hold (reported, not fixed: fixing it moves
/// the golden LIO outputs).
#[test]

fn switching_to_the_lio_leaves_the_attitude_noise_of_a_seed_unchanged() {
    assert_eq!(
        attitude_noise(None),
        attitude_noise(Some(LioSpec::scaled(1.0)))
    );
}
