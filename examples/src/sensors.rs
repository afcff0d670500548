//! Sensors with seeded noise and latency: the lidar position fix, the IMU attitude, the upward
//! camera's detection of the perch.

use std::collections::VecDeque;

use nalgebra::{UnitQuaternion, Vector3};
use quad_dynamics::SplitMix64;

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

/// The whole suite, sampled by the harness at the loops' rates.
#[derive(Debug, Clone)]
pub struct Sensors {
    spec: SensorSpec,
    rng: SplitMix64,
    position: Delayed<Vector3<f64>>,
    attitude: Delayed<Vector3<f64>>,
    camera: Delayed<Vector3<f64>>,
    next_frame: f64,
    dropout: Option<(f64, f64)>,
}

impl Sensors {
    /// A suite seeded with `seed`; `dropout` blanks the position sensor over `(start, length)`.
    #[must_use]
    pub fn new(spec: SensorSpec, seed: u64, dropout: Option<(f64, f64)>) -> Self {
        Sensors {
            spec,
            rng: SplitMix64::new(seed ^ 0x5e45_0a5e),
            position: Delayed::new(spec.position_latency),
            attitude: Delayed::new(spec.attitude_latency),
            camera: Delayed::new(spec.camera_latency),
            next_frame: 0.0,
            dropout,
        }
    }

    fn noise(&mut self, sigma: f64) -> Vector3<f64> {
        Vector3::new(
            self.rng.normal::<f64>() * sigma,
            self.rng.normal::<f64>() * sigma,
            self.rng.normal::<f64>() * sigma,
        )
    }

    /// Samples the position sensor at `t`; returns what the position loop reads now. During a
    /// dropout the sensor delivers NaN (what a failed fix looks like on a bus).
    pub fn position(&mut self, t: f64, truth: &Vector3<f64>) -> Vector3<f64> {
        let noise = self.noise(self.spec.position_noise);
        let blanked = self
            .dropout
            .is_some_and(|(start, length)| t >= start && t < start + length);
        let sample = if blanked {
            Vector3::repeat(f64::NAN)
        } else {
            truth + noise
        };
        self.position.push(t, sample);
        self.position.read(t).unwrap_or(Vector3::repeat(f64::NAN))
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
                self.camera.push(t, to_bar + noise);
            }
        }
        self.camera.read(t)
    }
}
