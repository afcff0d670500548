//! The reference path's legs: minimum-jerk segments, constant-speed climbs, holds.

use nalgebra::Vector3;

/// A minimum-jerk segment from `p0` at `t0` to `p1` at `t1` (rest to rest).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Start time \[s\].
    pub t0: f64,
    /// End time \[s\].
    pub t1: f64,
    /// Start point \[m\].
    pub p0: Vector3<f64>,
    /// End point \[m\].
    pub p1: Vector3<f64>,
}

/// Position, velocity and acceleration of a reference: `sat-control`'s own type, so the
/// sequence's legs feed the loops without conversion.
pub type Reference = sat_control::Reference<f64, 3>;

impl Segment {
    /// The reference at time `t` (held at the ends).
    #[must_use]
    pub fn at(&self, t: f64) -> Reference {
        let span = (self.t1 - self.t0).max(1e-9);
        let s = ((t - self.t0) / span).clamp(0.0, 1.0);
        let inside = t > self.t0 && t < self.t1;
        let shape = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
        let rate = if inside {
            30.0 * s * s * (1.0 - s) * (1.0 - s) / span
        } else {
            0.0
        };
        let curvature = if inside {
            60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (span * span)
        } else {
            0.0
        };
        let d = self.p1 - self.p0;
        Reference {
            position: self.p0 + d * shape,
            velocity: d * rate,
            acceleration: d * curvature,
        }
    }
}

/// One leg of the reference path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Leg {
    /// Rest to rest along a minimum-jerk profile.
    MinJerk(Segment),
    /// A vertical climb at constant `speed` \[m/s\] from `p0` at `t0`, the speed reached
    /// linearly over `blend` \[s\] (so that contact with the bar happens at a steady speed).
    Climb {
        /// Start time \[s\].
        t0: f64,
        /// Start point \[m\].
        p0: Vector3<f64>,
        /// Climb speed \[m/s\] (negative descends).
        speed: f64,
        /// Time to reach the speed \[s\].
        blend: f64,
    },
    /// Standing still.
    Hold(Vector3<f64>),
}

impl Leg {
    /// A minimum-jerk leg from `p0` at `t0` to `p1` at `t1`.
    #[must_use]
    pub fn min_jerk(t0: f64, t1: f64, p0: Vector3<f64>, p1: Vector3<f64>) -> Self {
        Leg::MinJerk(Segment { t0, t1, p0, p1 })
    }

    /// The reference at time `t`.
    #[must_use]
    pub fn at(&self, t: f64) -> Reference {
        match *self {
            Leg::MinJerk(segment) => segment.at(t),
            Leg::Hold(p) => Reference::hold(p),
            Leg::Climb {
                t0,
                p0,
                speed,
                blend,
            } => {
                let tau = (t - t0).max(0.0);
                let e3 = Vector3::z();
                if tau < blend {
                    Reference {
                        position: p0 + e3 * (speed * tau * tau / (2.0 * blend)),
                        velocity: e3 * (speed * tau / blend),
                        acceleration: e3 * (speed / blend),
                    }
                } else {
                    Reference {
                        position: p0 + e3 * (speed * (blend / 2.0 + tau - blend)),
                        velocity: e3 * speed,
                        acceleration: Vector3::zeros(),
                    }
                }
            }
        }
    }
}
