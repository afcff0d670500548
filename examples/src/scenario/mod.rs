//! What one mission is: the vehicle, the perch, the wind, the sensors, the schedule, the
//! faults. [`Scenario`] is plain data (serde: the `[scenario]` table of a configuration
//! file); [`Scenario::validate`] is the one place its ranges live ([`RANGES`]).

pub mod layout;
mod trajectory;

use clap::ValueEnum;
use serde::{Deserialize, Serialize};

pub use trajectory::{Leg, Reference, Segment};

use crate::error::{Error, Result};

/// Every number of one mission. `Scenario::nominal(seed)` is the paper's experiment; the CLI
/// and the sweep change fields of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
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
    /// A window in which the position sensor delivers nothing.
    pub position_dropout: Option<Window>,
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
    /// What the perch is: a rigid pipe or a compliant branch, and its material.
    pub perch: PerchSpec,
    /// How the final climb aims at the bar: with the camera's estimate (its error makes the
    /// contact offset a random variable) or exactly at `contact_offset`.
    pub aim: Aim,
}

/// The perch as a body: its kind, free length and material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerchSpec {
    /// Rigid (the paper's steel pipe, fixed) or a wooden branch.
    pub kind: PerchKind,
    /// A branch's free length from the trunk to the grip \[m\] (unused on a rigid perch).
    pub length: f64,
    /// The perch's material (its friction sets the contact friction, the slip torque and the
    /// grip's capacity); `None`: steel pipe on a rigid perch, bark-covered wood on a branch.
    pub material: Option<PerchMaterial>,
}

impl Default for PerchSpec {
    fn default() -> Self {
        PerchSpec {
            kind: PerchKind::Rigid,
            length: 1.2,
            material: None,
        }
    }
}

impl PerchSpec {
    /// The material the perch is made of.
    #[must_use]
    pub fn material(&self) -> perch_model::Material {
        match (self.material, self.kind) {
            (Some(m), _) => m.into(),
            (None, PerchKind::Rigid) => perch_model::Material::SteelPipe,
            (None, PerchKind::Branch) => perch_model::Material::Wood,
        }
    }

    /// The `perch-model` kind of a perch of `diameter` \[m\].
    #[must_use]
    pub fn body(&self, diameter: f64) -> perch_model::PerchKind {
        match self.kind {
            PerchKind::Rigid => perch_model::PerchKind::Rigid { diameter },
            PerchKind::Branch => {
                perch_model::PerchKind::Branch(perch_model::Branch::wooden(diameter, self.length))
            }
        }
    }
}

/// The perch's kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum PerchKind {
    /// A fixed rigid pipe (the paper's construction steel pipe).
    Rigid,
    /// A round wooden cantilever (the paper's tree branches): its tip bends, twists and rings.
    Branch,
}

/// A perch's material (`perch-model`'s table; every friction value is an estimate).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum PerchMaterial {
    /// Wood with its bark, μ 0.60.
    Wood,
    /// Planed wood, μ 0.50 (the pull test's reference).
    PlanedWood,
    /// Galvanised steel pipe, μ 0.45.
    SteelPipe,
    /// Lubricated steel wire rope, μ 0.35.
    SteelWireRope,
    /// PVC pipe, μ 0.40.
    Pvc,
    /// Aluminium tube, μ 0.45.
    Aluminium,
}

impl From<PerchMaterial> for perch_model::Material {
    fn from(m: PerchMaterial) -> Self {
        use perch_model::Material as M;
        match m {
            PerchMaterial::Wood => M::Wood,
            PerchMaterial::PlanedWood => M::PlanedWood,
            PerchMaterial::SteelPipe => M::SteelPipe,
            PerchMaterial::SteelWireRope => M::SteelWireRope,
            PerchMaterial::Pvc => M::Pvc,
            PerchMaterial::Aluminium => M::Aluminium,
        }
    }
}

/// How the final climb aims at the bar.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Aim {
    /// At the camera's estimate of the bar: the camera's per-mission lateral error (≈ 4 mm,
    /// seeded) and its noise make the contact offset a random variable (the default).
    Camera,
    /// Exactly at `contact_offset` from the bar's axis (the controlled impact: like for like).
    Exact,
}

/// Faults a mission can be flown with. Every time is mission time \[s\].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Faults {
    /// The position sensor freezes at its last output over a window (a stuck driver:
    /// finite, plausible, wrong).
    pub frozen_position: Option<Window>,
    /// The position sensor reads a constant bias from a time on (a LiDAR map jump).
    pub position_bias: Option<BiasJump>,
    /// One rotor delivers only a fraction of its thrust from a time on (a damaged propeller:
    /// its speed command is scaled by `√fraction`).
    pub rotor_loss: Option<RotorLoss>,
    /// The mechanism fires this long after the sequence asks \[s\].
    pub trigger_delay: f64,
}

/// The position sensor's error model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum PositionSensor {
    /// White noise on every sample (3 mm per axis by default): the worst case for an
    /// observer whose high-frequency gain is flat.
    White,
    /// A LiDAR-inertial odometry estimate: 10 Hz LiDAR fixes fused with IMU propagation by a
    /// per-axis Kalman filter. The error is coloured and bounded (`world::sensors::Lio`).
    Lio,
}

/// What the observers are told the applied input was.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "kebab-case")]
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum TurbulenceModel {
    /// First-order Gauss–Markov per axis (correlation time 0.3 s).
    #[value(alias = "gm")]
    GaussMarkov,
    /// Dryden spectra (MIL-F-8785C, low altitude), from `quad-dynamics`.
    Dryden,
}

/// Loop and physics rates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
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

/// A time window \[s\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Window {
    /// Start \[s\].
    pub start: f64,
    /// Length \[s\].
    pub duration: f64,
}

impl Window {
    /// `t` is inside `[start, start + duration)`.
    #[must_use]
    pub fn contains(&self, t: f64) -> bool {
        t >= self.start && t < self.start + self.duration
    }
}

/// A constant position-sensor bias from `start` on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BiasJump {
    /// When the bias appears \[s\].
    pub start: f64,
    /// The bias, world axes \[m\].
    pub bias: [f64; 3],
}

/// A rotor that delivers only a fraction of its thrust from `start` on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorLoss {
    /// When the damage happens \[s\].
    pub start: f64,
    /// The rotor, 0–3.
    pub rotor: usize,
    /// The fraction of its thrust it still delivers, 0–1.
    pub fraction: f64,
}

/// One range rule: the field (as the configuration file spells it), its bounds and unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// `scenario.<name>`.
    pub field: &'static str,
    /// Smallest accepted value.
    pub lo: f64,
    /// Largest accepted value.
    pub hi: f64,
    /// Unit, for messages and help (empty for a ratio).
    pub unit: &'static str,
}

impl Range {
    /// `value` if it is finite and within `[lo, hi]`, else the field's error.
    ///
    /// # Errors
    /// [`Error::Field`] naming the field, the value and the range.
    pub fn check(&self, value: f64) -> Result<f64> {
        if value.is_finite() && (self.lo..=self.hi).contains(&value) {
            Ok(value)
        } else {
            Err(Error::field(self.field, value, self.describe()))
        }
    }

    /// `[lo, hi] unit`.
    #[must_use]
    pub fn describe(&self) -> String {
        if self.unit.is_empty() {
            format!("[{}, {}]", self.lo, self.hi)
        } else {
            format!("[{}, {}] {}", self.lo, self.hi, self.unit)
        }
    }
}

const fn range(field: &'static str, lo: f64, hi: f64, unit: &'static str) -> Range {
    Range {
        field,
        lo,
        hi,
        unit,
    }
}

/// Fan speed at the fan exit.
pub const FAN_SPEED: Range = range("scenario.fan_speed", 0.0, 40.0, "m/s");
/// Turbulence standard deviation.
pub const TURBULENCE: Range = range("scenario.turbulence", 0.0, 10.0, "m/s");
/// Perch diameter.
pub const PERCH_DIAMETER: Range = range("scenario.perch_diameter", 0.005, 0.5, "m");
/// True mass error.
pub const MASS_ERROR: Range = range("scenario.mass_error", -0.5, 1.0, "");
/// True inertia error.
pub const INERTIA_ERROR: Range = range("scenario.inertia_error", -0.5, 1.0, "");
/// Planned approach point error.
pub const APPROACH_OFFSET: Range = range("scenario.approach_offset", -0.5, 0.5, "m");
/// Sensor noise multiplier.
pub const NOISE_SCALE: Range = range("scenario.noise_scale", 0.0, 100.0, "");
/// `m0/m`.
pub const NOMINAL_MASS_RATIO: Range = range("scenario.nominal_mass_ratio", 0.05, 20.0, "");
/// `M0/M`.
pub const NOMINAL_INERTIA_RATIO: Range = range("scenario.nominal_inertia_ratio", 0.05, 20.0, "");
/// Speed of the final rise.
pub const APPROACH_SPEED: Range = range("scenario.approach_speed", 0.05, 1.0, "m/s");
/// Strip asymmetry.
pub const STRIP_ASYMMETRY: Range = range("scenario.strip_asymmetry", 0.0, 1.0, "");
/// Start of any fault or dropout window.
const FAULT_START: Range = range("scenario.faults.*.start", 0.0, 1e3, "s");
/// The mechanism's trigger delay.
pub const TRIGGER_DELAY: Range = range("scenario.faults.trigger_delay", 0.0, 1.0, "s");

/// A branch's free length.
pub const PERCH_LENGTH: Range = range("scenario.perch.length", 0.3, 3.0, "m");

/// Every fixed range rule of a scenario (the contact offset's depends on the perch: see
/// [`Scenario::max_contact_offset`]).
pub const RANGES: [Range; 13] = [
    FAN_SPEED,
    TURBULENCE,
    PERCH_DIAMETER,
    MASS_ERROR,
    INERTIA_ERROR,
    APPROACH_OFFSET,
    NOISE_SCALE,
    NOMINAL_MASS_RATIO,
    NOMINAL_INERTIA_RATIO,
    APPROACH_SPEED,
    STRIP_ASYMMETRY,
    TRIGGER_DELAY,
    PERCH_LENGTH,
];

impl Default for Scenario {
    /// The paper's experiment with seed 1 (what `mission` flies).
    fn default() -> Self {
        Scenario::nominal(1)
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
            perch: PerchSpec::default(),
            aim: Aim::Camera,
        }
    }

    /// The largest contact offset the mechanism reaches on this perch \[m\]: the mount point
    /// must land on the bar's upper half and within the strips' capture reach (3 cm).
    #[must_use]
    pub fn max_contact_offset(&self) -> f64 {
        (0.5 * self.perch_diameter)
            .min(perch_model::MechanismParams::paper_mechanism().capture_reach)
    }

    /// Checks every field against its range ([`RANGES`], the contact offset against
    /// [`Scenario::max_contact_offset`], the fault windows, the rates).
    ///
    /// # Errors
    /// [`Error::Field`] naming the first field outside its range, with the value and range.
    pub fn validate(&self) -> Result<()> {
        FAN_SPEED.check(self.fan_speed)?;
        TURBULENCE.check(self.turbulence)?;
        PERCH_DIAMETER.check(self.perch_diameter)?;
        MASS_ERROR.check(self.mass_error)?;
        INERTIA_ERROR.check(self.inertia_error)?;
        APPROACH_OFFSET.check(self.approach_offset)?;
        NOISE_SCALE.check(self.noise_scale)?;
        NOMINAL_MASS_RATIO.check(self.nominal_mass_ratio)?;
        NOMINAL_INERTIA_RATIO.check(self.nominal_inertia_ratio)?;
        let reach = self.max_contact_offset();
        range(
            "scenario.contact_offset",
            -reach,
            reach,
            "m (the mechanism's reach on this perch)",
        )
        .check(self.contact_offset)?;
        APPROACH_SPEED.check(self.approach_speed)?;
        STRIP_ASYMMETRY.check(self.strip_asymmetry)?;
        let f = self.faults;
        let window = |w: Option<Window>, field: &'static str, longest: f64| -> Result<()> {
            if let Some(w) = w {
                Range {
                    field,
                    ..FAULT_START
                }
                .check(w.start)?;
                range(field, 0.0, longest, "s").check(w.duration)?;
            }
            Ok(())
        };
        window(f.frozen_position, "scenario.faults.frozen_position", 60.0)?;
        if let Some(jump) = f.position_bias {
            Range {
                field: "scenario.faults.position_bias.start",
                ..FAULT_START
            }
            .check(jump.start)?;
            for b in jump.bias {
                range("scenario.faults.position_bias.bias", -5.0, 5.0, "m").check(b)?;
            }
        }
        if let Some(loss) = f.rotor_loss {
            Range {
                field: "scenario.faults.rotor_loss.start",
                ..FAULT_START
            }
            .check(loss.start)?;
            if loss.rotor > 3 {
                return Err(Error::field(
                    "scenario.faults.rotor_loss.rotor",
                    loss.rotor,
                    "0–3",
                ));
            }
            range("scenario.faults.rotor_loss.fraction", 0.0, 1.0, "").check(loss.fraction)?;
        }
        TRIGGER_DELAY.check(f.trigger_delay)?;
        if self.perch.kind == PerchKind::Branch {
            PERCH_LENGTH.check(self.perch.length)?;
        }
        window(self.position_dropout, "scenario.position_dropout", 10.0)?;
        let r = self.rates;
        if !(1000..=2000).contains(&r.physics) {
            return Err(Error::field(
                "scenario.rates.physics",
                r.physics,
                "1000–2000 Hz",
            ));
        }
        for (field, rate) in [
            ("scenario.rates.attitude", r.attitude),
            ("scenario.rates.position", r.position),
        ] {
            if rate == 0 || !r.physics.is_multiple_of(rate) {
                return Err(Error::field(
                    field,
                    rate,
                    format!("the divisors of the physics rate ({} Hz)", r.physics),
                ));
            }
        }
        Ok(())
    }
}
