//! Sensors with seeded noise and latency: the lidar position fix, the IMU attitude, the upward
//! camera's detection of the perch.

use std::collections::VecDeque;

use nalgebra::{UnitQuaternion, Vector3};
use quad_dynamics::SplitMix64;

use crate::scenario::{Faults, Window};

/// A measurement that becomes available `latency` after it was taken.
#[derive(Debug, Clone)]
pub struct Delayed<V: Copy> {
    latency: f64,
    queue: VecDeque<(f64, V)>,
    latest: Option<V>,
}

impl<V: Copy> Delayed<V> {
    /// A line with the given latency \[s\].
    #[must_use]
    pub fn new(latency: f64) -> Self {
        Delayed {
            latency,
            queue: VecDeque::new(),
            latest: None,
        }
    }

    /// Records a sample taken at `t`.
    pub fn push(&mut self, t: f64, value: V) {
        self.queue.push_back((t + self.latency, value));
    }

    /// The newest sample available at `t`, if any has arrived yet.
    pub fn read(&mut self, t: f64) -> Option<V> {
        while let Some(&(ready, value)) = self.queue.front() {
            if ready <= t + 1e-12 {
                self.latest = Some(value);
                self.queue.pop_front();
            } else {
                break;
            }
        }
        self.latest
    }
}

/// Noise and latency of the sensor suite. Defaults: lidar/VIO position 3 mm, 10 ms; IMU
/// attitude 0.02° (the EKF output, gyro-smoothed), 2 ms; camera 5 mm, 40 ms at 30 Hz within 2 m and a 45° cone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSpec {
    /// Position noise, standard deviation per axis \[m\].
    pub position_noise: f64,
    /// Position latency \[s\].
    pub position_latency: f64,
    /// Attitude noise, standard deviation per Euler angle \[rad\].
    pub attitude_noise: f64,
    /// Attitude latency \[s\].
    pub attitude_latency: f64,
    /// Camera noise on the relative perch position \[m\].
    pub camera_noise: f64,
    /// Camera latency \[s\].
    pub camera_latency: f64,
    /// Camera frame period \[s\].
    pub camera_period: f64,
    /// Camera detection range \[m\].
    pub camera_range: f64,
    /// Half-angle of the camera's upward cone \[rad\].
    pub camera_half_angle: f64,
}

impl SensorSpec {
    /// The default suite with every noise multiplied by `scale`.
    #[must_use]
    pub fn scaled(scale: f64) -> Self {
        SensorSpec {
            position_noise: 0.003 * scale,
            position_latency: 0.010,
            attitude_noise: 0.02_f64.to_radians() * scale,
            attitude_latency: 0.002,
            camera_noise: 0.005 * scale,
            camera_latency: 0.040,
            camera_period: 1.0 / 30.0,
            camera_range: 2.0,
            camera_half_angle: 45_f64.to_radians(),
        }
    }
}

/// The LiDAR-inertial odometry model behind [`crate::scenario::PositionSensor::Lio`]. Every
/// number is an estimate \[est\] for a Livox Mid-360 fused with a Pixhawk-class IMU, not a
/// datasheet value: LiDAR fixes at 10 Hz with 1 cm noise per axis (the Mid-360's 2 cm range
/// precision, averaged over a scan registration); accelerometer noise 0.05 m/s² per 100 Hz
/// sample and a constant bias of 0.02 m/s² per axis (drawn once per mission), which the
/// filter does not model and so leaves a small bounded position error behind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LioSpec {
    /// LiDAR fix rate \[Hz\].
    pub lidar_rate: f64,
    /// LiDAR fix noise per axis \[m\].
    pub lidar_noise: f64,
    /// Accelerometer white noise per propagation sample \[m/s²\].
    pub accel_noise: f64,
    /// Accelerometer bias standard deviation (one draw per axis and mission) \[m/s²\].
    pub accel_bias: f64,
}

impl LioSpec {
    /// The defaults, every noise multiplied by `scale`.
    #[must_use]
    pub fn scaled(scale: f64) -> Self {
        LioSpec {
            lidar_rate: 10.0,
            lidar_noise: 0.01 * scale,
            accel_noise: 0.05 * scale,
            accel_bias: 0.02 * scale,
        }
    }
}

/// A per-axis constant-velocity Kalman filter, propagated with the accelerometer at the
/// position-loop rate and corrected by each LiDAR fix: the LIO estimate the position loop
/// reads. Its error is coloured (it moves at the filter's bandwidth, not per sample) and
/// bounded (every fix pulls it back).
#[derive(Debug, Clone)]
pub struct Lio {
    spec: LioSpec,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    /// Per-axis covariance `[[p_pp, p_pv], [p_pv, p_vv]]` (the same for every axis).
    covariance: [[f64; 2]; 2],
    bias: Vector3<f64>,
    last_truth_velocity: Option<Vector3<f64>>,
    next_fix: f64,
}

impl Lio {
    fn new(spec: LioSpec, rng: &mut SplitMix64) -> Self {
        let bias = Vector3::new(
            rng.normal::<f64>(),
            rng.normal::<f64>(),
            rng.normal::<f64>(),
        ) * spec.accel_bias;
        Lio {
            spec,
            position: Vector3::repeat(f64::NAN),
            velocity: Vector3::zeros(),
            covariance: [[0.0; 2]; 2],
            bias,
            last_truth_velocity: None,
            next_fix: 0.0,
        }
    }

    /// One propagation step of `h` with the true acceleration seen by the IMU (plus its noise
    /// and bias); a fix when one is due. `lidar` is `None` in a dropout.
    fn step(
        &mut self,
        t: f64,
        h: f64,
        truth_velocity: &Vector3<f64>,
        lidar: Option<Vector3<f64>>,
        accel_noise: Vector3<f64>,
    ) -> Vector3<f64> {
        let acceleration = match self.last_truth_velocity {
            Some(v) => (truth_velocity - v) / h,
            None => Vector3::zeros(),
        };
        self.last_truth_velocity = Some(*truth_velocity);
        if self.position.iter().all(|p| p.is_finite()) {
            let measured = acceleration + self.bias + accel_noise;
            self.position += self.velocity * h + measured * (0.5 * h * h);
            self.velocity += measured * h;
            let [[pp, pv], [_, vv]] = self.covariance;
            let q = self.spec.accel_noise.max(1e-6).powi(2);
            let pp = pp + 2.0 * h * pv + h * h * vv + q * h.powi(4) / 4.0;
            let pv = pv + h * vv + q * h.powi(3) / 2.0;
            let vv = vv + q * h * h;
            self.covariance = [[pp, pv], [pv, vv]];
        }
        if t + 1e-12 >= self.next_fix {
            self.next_fix = t + 1.0 / self.spec.lidar_rate;
            if let Some(fix) = lidar {
                if self.position.iter().all(|p| p.is_finite()) {
                    let r = self.spec.lidar_noise.max(1e-6).powi(2);
                    let [[pp, pv], [_, vv]] = self.covariance;
                    let (kp, kv) = (pp / (pp + r), pv / (pp + r));
                    let innovation = fix - self.position;
                    self.position += innovation * kp;
                    self.velocity += innovation * kv;
                    self.covariance = [
                        [(1.0 - kp) * pp, (1.0 - kp) * pv],
                        [(1.0 - kp) * pv, vv - kv * pv],
                    ];
                } else {
                    // The first fix initialises the filter.
                    self.position = fix;
                    self.velocity = *truth_velocity;
                    let r = self.spec.lidar_noise.max(1e-6).powi(2);
                    self.covariance = [[r, 0.0], [0.0, r]];
                }
            }
        }
        self.position
    }
}

/// The whole suite, sampled by the harness at the loops' rates.
#[derive(Debug, Clone)]
pub struct Sensors {
    spec: SensorSpec,
    lio: Option<Lio>,
    rng: SplitMix64,
    /// The LIO's own stream (its initial state and its accelerometer noise).
    lio_rng: SplitMix64,
    position: Delayed<Vector3<f64>>,
    attitude: Delayed<Vector3<f64>>,
    camera: Delayed<Vector3<f64>>,
    /// The camera's per-mission error: lateral offset (world x) \[m\] and depth scale \[-\].
    camera_error: (f64, f64),
    next_frame: f64,
    dropout: Option<Window>,
    faults: Faults,
    last_output: Vector3<f64>,
}

/// The camera's lateral error of the bar's position, per mission (1σ) \[m\]: 3–5 mm at 0.3 m
/// (`vehicle-perch-mission.md`, "Alignment") \[est\].
pub const CAMERA_LATERAL_ERROR: f64 = 0.004;
/// The camera's depth error as a fraction of range, per mission (1σ): ≈ 2 % \[est\].
pub const CAMERA_DEPTH_ERROR: f64 = 0.02;

impl Sensors {
    /// A suite seeded with `seed`; `dropout` blanks the position sensor over its window;
    /// `lio` replaces the white-noise position fix by the LiDAR-inertial estimate.
    #[must_use]
    pub fn new(spec: SensorSpec, lio: Option<LioSpec>, seed: u64, dropout: Option<Window>) -> Self {
        let rng = SplitMix64::new(seed ^ 0x5e45_0a5e);
        // The LIO's own draws come from a separate stream, so that switching the sensor model
        // leaves the attitude and camera noise of a seed unchanged.
        let mut lio_rng = SplitMix64::new(seed ^ 0x11d0_f00d);
        let lio = lio.map(|spec| Lio::new(spec, &mut lio_rng));
        Sensors {
            spec,
            lio,
            rng,
            lio_rng,
            position: Delayed::new(spec.position_latency),
            attitude: Delayed::new(spec.attitude_latency),
            camera: Delayed::new(spec.camera_latency),
            camera_error: (0.0, 0.0),
            next_frame: 0.0,
            dropout,
            faults: Faults::default(),
            last_output: Vector3::repeat(f64::NAN),
        }
    }

    /// The same suite with sensor faults injected (a frozen or biased position sensor).
    #[must_use]
    pub fn with_faults(mut self, faults: Faults) -> Self {
        self.faults = faults;
        self
    }

    /// The same suite with the camera's per-mission error drawn from `seed` (its own stream, so
    /// the other sensors' noise is unchanged): a lateral offset of [`CAMERA_LATERAL_ERROR`] and
    /// a depth scale error of [`CAMERA_DEPTH_ERROR`] of range (standard deviations), times
    /// `scale`. The final climb aims with this estimate, so the contact offset is its error.
    #[must_use]
    pub fn with_camera_error(mut self, seed: u64, scale: f64) -> Self {
        let mut rng = SplitMix64::new(seed ^ 0xca3e_7a00);
        self.camera_error = (
            rng.normal::<f64>() * CAMERA_LATERAL_ERROR * scale,
            rng.normal::<f64>() * CAMERA_DEPTH_ERROR * scale,
        );
        self
    }

    fn noise(&mut self, sigma: f64) -> Vector3<f64> {
        Vector3::new(
            self.rng.normal::<f64>() * sigma,
            self.rng.normal::<f64>() * sigma,
            self.rng.normal::<f64>() * sigma,
        )
    }

    /// Samples the position sensor at `t` (every `h` seconds); returns what the position loop
    /// reads now. During a dropout the sensor delivers NaN (what a failed fix looks like on a
    /// bus); the LIO coasts on its IMU through it and reports NaN as well.
    pub fn position(
        &mut self,
        t: f64,
        h: f64,
        truth: &Vector3<f64>,
        truth_velocity: &Vector3<f64>,
    ) -> Vector3<f64> {
        let noise = self.noise(self.spec.position_noise);
        let blanked = self.dropout.is_some_and(|w| w.contains(t));
        let sample = match self.lio.as_mut() {
            None if blanked => Vector3::repeat(f64::NAN),
            None => truth + noise,
            Some(lio) => {
                let unit = noise / self.spec.position_noise.max(f64::MIN_POSITIVE);
                let lidar_noise = unit * lio.spec.lidar_noise;
                let accel_noise = Vector3::new(
                    self.lio_rng.normal::<f64>(),
                    self.lio_rng.normal::<f64>(),
                    self.lio_rng.normal::<f64>(),
                ) * lio.spec.accel_noise;
                let fix = (!blanked).then(|| truth + lidar_noise);
                let estimate = lio.step(t, h, truth_velocity, fix, accel_noise);
                if blanked {
                    Vector3::repeat(f64::NAN)
                } else {
                    estimate
                }
            }
        };
        let sample = match self.faults.position_bias {
            Some(jump) if t >= jump.start => sample + Vector3::from(jump.bias),
            _ => sample,
        };
        self.position.push(t, sample);
        let out = self.position.read(t).unwrap_or(Vector3::repeat(f64::NAN));
        let frozen = self.faults.frozen_position.is_some_and(|w| w.contains(t));
        if frozen {
            return self.last_output;
        }
        self.last_output = out;
        out
    }

    /// Samples the attitude estimate (ZYX Euler angles) at `t`.
    pub fn attitude(&mut self, t: f64, truth: &UnitQuaternion<f64>) -> Vector3<f64> {
        let noise = self.noise(self.spec.attitude_noise);
        self.attitude
            .push(t, quad_dynamics::quaternion_to_euler(truth) + noise);
        self.attitude.read(t).unwrap_or(Vector3::repeat(f64::NAN))
    }

    /// Runs the upward camera: takes a frame when one is due and returns the newest detection of
    /// the bar, as the bar point above the camera relative to the drone (world axes, m).
    pub fn camera(
        &mut self,
        t: f64,
        camera_position: &Vector3<f64>,
        attitude: &UnitQuaternion<f64>,
        bar_point: &Vector3<f64>,
    ) -> Option<Vector3<f64>> {
        if t + 1e-12 >= self.next_frame {
            self.next_frame = t + self.spec.camera_period;
            // The bar is a line along world y: its closest point to the camera.
            let to_bar = Vector3::new(
                bar_point.x - camera_position.x,
                0.0,
                bar_point.z - camera_position.z,
            );
            let up = attitude * Vector3::z();
            let distance = to_bar.norm();
            let in_cone = distance > 1e-6
                && (to_bar.dot(&up) / distance) >= self.spec.camera_half_angle.cos();
            if distance <= self.spec.camera_range && in_cone {
                let noise = self.noise(self.spec.camera_noise);
                // The mission's own error: a lateral offset and a depth scale, fixed per mission.
                let error = Vector3::new(self.camera_error.0, 0.0, to_bar.z * self.camera_error.1);
                self.camera.push(t, to_bar + noise + error);
            }
        }
        self.camera.read(t)
    }
}
