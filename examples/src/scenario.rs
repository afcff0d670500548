//! What one mission is: the vehicle, the perch, the wind, the sensors, the schedule.

use nalgebra::Vector3;

/// Every number of one mission. `Scenario::nominal(seed)` is the paper's experiment; the CLI
/// and the sweep change fields of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Seed of every random process (sensor noise, turbulence).
    pub seed: u64,
    /// Fan speed at the fan exit \[m/s\] (the paper's fan: 10 m/s maximum).
    pub fan_speed: f64,
    /// Turbulence standard deviation inside the gust, per axis \[m/s\].
    pub turbulence: f64,
    /// Perch diameter \[m\] (the mechanism grips 35–85 mm).
    pub perch_diameter: f64,
    /// True mass relative to the nominal 2.7 kg the controllers assume: `m = m0·(1 + e)`.
    pub mass_error: f64,
    /// True inertia relative to the nominal one: `J = J0·(1 + e)`.
    pub inertia_error: f64,
    /// Error of the pre-planned approach point relative to the true bar, world x \[m\]
    /// (the camera measures and corrects it).
    pub approach_offset: f64,
    /// Multiplies every sensor noise standard deviation.
    pub noise_scale: f64,
    /// A window `(start, duration)` \[s\] in which the position sensor delivers nothing.
    pub position_dropout: Option<(f64, f64)>,
    /// The rates: physics, attitude loop, position loop \[Hz\].
    pub rates: Rates,
    /// The controllers' nominal mass over the true mass, `m0/m` (1: the controllers know the
    /// mass). The truth is untouched; only the model the observers and laws use changes.
    pub nominal_mass_ratio: f64,
    /// The controllers' nominal inertia over the true inertia, `M0/M`, every axis alike.
    pub nominal_inertia_ratio: f64,
    /// Where the strips meet the bar: the final climb aims this far off the bar's axis along
    /// world x \[m\] (0: centred). Bounded by the mechanism's reach, see [`Scenario::validate`].
    pub contact_offset: f64,
    /// Speed of the final rise into the bar \[m/s\] (the impact's approach speed).
    pub approach_speed: f64,
    /// Asymmetry of the two strips' release reactions, 0 (balanced) … 1 (one strip only).
    pub strip_asymmetry: f64,
    /// The position sensor's error model.
    pub position_sensor: PositionSensor,
    /// What the observers are told the applied input was.
    pub observer_input: ObserverInput,
    /// The turbulence model inside the gust.
    pub turbulence_model: TurbulenceModel,
    /// Injected faults (none by default); `mission faults` flies each of them.
    pub faults: Faults,
}

/// Faults a mission can be flown with. Every time is mission time \[s\].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Faults {
    /// The position sensor freezes at its last output over `(start, duration)` (a stuck
    /// driver: finite, plausible, wrong).
    pub frozen_position: Option<(f64, f64)>,
    /// From `start` on, the position sensor reads `bias` \[m\] off (a LiDAR map jump).
    pub position_bias: Option<(f64, [f64; 3])>,
    /// From `start` on, rotor `index` delivers only `fraction` of its thrust (a damaged
    /// propeller: its speed command is scaled by `√fraction`).
    pub rotor_loss: Option<(f64, usize, f64)>,
    /// The mechanism fires this long after the sequence asks \[s\].
    pub trigger_delay: f64,
}

/// The position sensor's error model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PositionSensor {
    /// White noise on every sample (3 mm per axis by default): the worst case for an
    /// observer whose high-frequency gain is flat.
    White,
    /// A LiDAR-inertial odometry estimate: 10 Hz LiDAR fixes fused with IMU propagation by a
    /// per-axis Kalman filter. The error is coloured and bounded (see [`crate::sensors::Lio`]).
    Lio,
}

/// What the observers are told the applied input was.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ObserverInput {
    /// What the flight computer knows: its rotor commands (the mixer's clipping included)
    /// through its nominal motor model (first-order, 40 ms up, 70 ms down), mapped to thrust
    /// and torque by the mixer. No telemetry: the paper's controller has this.
    Commanded,
    /// The wrench the rotors produced, from the ESCs' speed telemetry (an upper bound on what
    /// the controller could know).
    Achieved,
}

/// The turbulence model inside the gust.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TurbulenceModel {
    /// First-order Gauss–Markov per axis (correlation time 0.3 s).
    GaussMarkov,
    /// Dryden spectra (MIL-F-8785C, low altitude), from `quad-dynamics`.
    Dryden,
}

/// Loop and physics rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    /// Truth model and mechanism \[Hz\].
    pub physics: u32,
    /// Attitude loop (the paper's Pixhawk) \[Hz\]; must divide `physics`.
    pub attitude: u32,
    /// Position loop (the paper's NUC) \[Hz\]; must divide `physics`.
    pub position: u32,
}

impl Default for Rates {
    fn default() -> Self {
        Rates {
            physics: 1000,
            attitude: 500,
            position: 100,
        }
    }
}

impl Scenario {
    /// The paper's experiment: 10 m/s fan, a 50 mm perch, no model error, nominal sensors.
    #[must_use]
    pub fn nominal(seed: u64) -> Self {
        Scenario {
            seed,
            fan_speed: 10.0,
            turbulence: 0.6,
            perch_diameter: 0.050,
            mass_error: 0.0,
            inertia_error: 0.0,
            approach_offset: 0.02,
            noise_scale: 1.0,
            position_dropout: None,
            rates: Rates::default(),
            nominal_mass_ratio: 1.0,
            nominal_inertia_ratio: 1.0,
            contact_offset: 0.0,
            approach_speed: layout::APPROACH_SPEED,
            strip_asymmetry: 0.1,
            position_sensor: PositionSensor::White,
            observer_input: ObserverInput::Commanded,
            turbulence_model: TurbulenceModel::GaussMarkov,
            faults: Faults::default(),
        }
    }

    /// The largest contact offset the mechanism reaches on this perch \[m\]: the mount point
    /// must land on the bar's upper half and within the strips' capture reach (3 cm).
    #[must_use]
    pub fn max_contact_offset(&self) -> f64 {
        (0.5 * self.perch_diameter)
            .min(perch_model::MechanismParams::paper_mechanism().capture_reach)
    }

    /// Checks what the CLI or a sweep may have set.
    ///
    /// # Errors
    /// A message naming the field.
    pub fn validate(&self) -> Result<(), String> {
        let finite_in = |v: f64, lo: f64, hi: f64, name: &str| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(format!("{name} = {v} is outside [{lo}, {hi}]"))
            }
        };
        finite_in(self.fan_speed, 0.0, 40.0, "fan speed [m/s]")?;
        finite_in(self.turbulence, 0.0, 10.0, "turbulence [m/s]")?;
        finite_in(self.perch_diameter, 0.005, 0.5, "perch diameter [m]")?;
        finite_in(self.mass_error, -0.5, 1.0, "mass error")?;
        finite_in(self.inertia_error, -0.5, 1.0, "inertia error")?;
        finite_in(self.approach_offset, -0.5, 0.5, "approach offset [m]")?;
        finite_in(self.noise_scale, 0.0, 100.0, "noise scale")?;
        finite_in(
            self.nominal_mass_ratio,
            0.05,
            20.0,
            "nominal mass ratio m0/m",
        )?;
        finite_in(
            self.nominal_inertia_ratio,
            0.05,
            20.0,
            "nominal inertia ratio M0/M",
        )?;
        let reach = self.max_contact_offset();
        finite_in(self.contact_offset, -reach, reach, "contact offset [m]")?;
        finite_in(self.approach_speed, 0.05, 1.0, "approach speed [m/s]")?;
        finite_in(self.strip_asymmetry, 0.0, 1.0, "strip asymmetry")?;
        let f = self.faults;
        if let Some((start, duration)) = f.frozen_position {
            finite_in(start, 0.0, 1e3, "frozen-position start [s]")?;
            finite_in(duration, 0.0, 60.0, "frozen-position duration [s]")?;
        }
        if let Some((start, bias)) = f.position_bias {
            finite_in(start, 0.0, 1e3, "position-bias start [s]")?;
            for b in bias {
                finite_in(b, -5.0, 5.0, "position bias [m]")?;
            }
        }
        if let Some((start, index, fraction)) = f.rotor_loss {
            finite_in(start, 0.0, 1e3, "rotor-loss start [s]")?;
            if index > 3 {
                return Err(format!("rotor-loss rotor {index} is not 0–3"));
            }
            finite_in(fraction, 0.0, 1.0, "rotor-loss thrust fraction")?;
        }
        finite_in(f.trigger_delay, 0.0, 1.0, "trigger delay [s]")?;
        if let Some((start, duration)) = self.position_dropout {
            finite_in(start, 0.0, 1e3, "dropout start [s]")?;
            finite_in(duration, 0.0, 10.0, "dropout duration [s]")?;
        }
        let r = self.rates;
        if r.physics == 0 || r.attitude == 0 || r.position == 0 {
            return Err("rates must be positive".into());
        }
        if !r.physics.is_multiple_of(r.attitude) || !r.physics.is_multiple_of(r.position) {
            return Err(format!(
                "the attitude ({}) and position ({}) rates must divide the physics rate ({})",
                r.attitude, r.position, r.physics
            ));
        }
        if !(1000..=2000).contains(&r.physics) {
            return Err(format!("physics rate {} Hz is outside 1–2 kHz", r.physics));
        }
        Ok(())
    }
}

/// The fixed geometry and schedule of the mission (the paper's Fig. 6 sequence).
pub mod layout {
    use super::Vector3;

    /// Cruise and wind-station altitude \[m\].
    pub const ALTITUDE: f64 = 1.0;
    /// Where the drone holds while the fan blows (the paper's wind test) \[m\].
    pub const WIND_STATION: [f64; 3] = [3.0, 0.0, ALTITUDE];
    /// The fan: position and blowing direction (across the path, +y).
    pub const FAN_ORIGIN: [f64; 3] = [3.0, -4.0, ALTITUDE];
    /// Core length of the free jet (about 5 fan diameters of 0.5 m) \[m\].
    pub const FAN_CORE: f64 = 2.5;
    /// The perch: a horizontal bar along world y through this point \[m\].
    pub const PERCH: [f64; 3] = [7.0, 0.0, 1.8];
    /// Final approach: start this far below contact and rise at this speed \[m, m/s\].
    pub const APPROACH_DEPTH: f64 = 0.5;
    /// Rise speed of the final approach \[m/s\].
    pub const APPROACH_SPEED: f64 = 0.25;
    /// Landing point \[m\].
    pub const LANDING: [f64; 3] = [7.0, -1.0, 0.0];

    /// Time marks \[s\]: controllers on, take-off done, at the wind station, leave it, below the
    /// perch, start of the final rise.
    pub const ENGAGE: f64 = 0.5;
    /// Take-off complete.
    pub const TAKEOFF_DONE: f64 = 3.0;
    /// At the wind station.
    pub const AT_WIND_STATION: f64 = 5.0;
    /// Leave the wind station.
    pub const LEAVE_WIND_STATION: f64 = 10.5;
    /// Below the perch.
    pub const BELOW_PERCH: f64 = 14.5;
    /// Start the final rise (contact follows about 2 s later, as in the paper at 17.5 s).
    pub const START_APPROACH: f64 = 15.5;
    /// How long the hang lasts before the escape command \[s\].
    pub const HANG: f64 = 6.0;
    /// Spin-down and spin-up durations \[s\].
    pub const SPIN_DOWN: f64 = 1.0;
    /// Spin-up before opening \[s\].
    pub const SPIN_UP: f64 = 0.5;
    /// The mission ends at the latest here \[s\] (room for three perch attempts, the hang,
    /// the escape and the landing).
    pub const END: f64 = 70.0; // the first attempt may wait 15 s for a steady hover

    /// The window of the paper's position-under-wind statistics \[s\].
    pub const WIND_WINDOW: (f64, f64) = (6.0, 10.0);
    /// The paper-style attitude window around contact \[s before, s after\].
    pub const IMPACT_WINDOW: (f64, f64) = (0.25, 0.75);
    /// The impact-rejection window after contact (the loops keep flying at least this long)
    /// \[s\].
    pub const REJECTION_WINDOW: f64 = 1.0;
    /// The quiet comparison window ends this long before contact \[s\].
    pub const QUIET_GAP: f64 = 0.25;
    /// How long the loops keep flying on the gripped bar before the spin-down \[s\].
    pub const SETTLE: f64 = 1.2;

    /// A const array as a vector.
    #[must_use]
    pub fn v(a: [f64; 3]) -> Vector3<f64> {
        Vector3::new(a[0], a[1], a[2])
    }
}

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
