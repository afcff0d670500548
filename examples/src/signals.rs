//! The only wires between the world and the flight computer: what the sensors report
//! ([`Readings`], from `World::sense`) and what the flight computer sends back
//! ([`Commands`], to `World::step`). The flight computer reads nothing else,
//! which is the paper's premise in types: the controllers know the nominal model and what the
//! sensors report, never the truth.

use nalgebra::{SVector, Vector3};
use perch_model::State as Grip;

/// What the flight computer's sensors report at one physics step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readings {
    /// Physics step index.
    pub k: u64,
    /// Mission time \[s\].
    pub t: f64,
    /// The attitude estimate (ZYX Euler angles \[rad\]), on attitude-loop ticks only.
    pub euler: Option<Vector3<f64>>,
    /// What the position-loop tick reads, on position-loop ticks only.
    pub position: Option<PositionReadings>,
    /// The ESCs' rotor-speed telemetry \[rad/s\].
    pub rotor_speed: SVector<f64, 4>,
}

/// The readings of a position-loop tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionReadings {
    /// The position fix \[m\] (NaN in a dropout).
    pub position: Vector3<f64>,
    /// The upward camera's newest detection of the bar, if it has one.
    pub camera: Option<CameraReading>,
    /// The mechanism's state (its limit switches).
    pub grip: Grip,
    /// The mechanism holds the drone.
    pub holding: bool,
    /// Tilt from vertical \[rad\]: the IMU's tilt switch, taken as exact (a safety net).
    pub tilt: f64,
}

/// One camera detection of the bar, in world axes \[m\]: the bar's world position is the
/// measured position `+ lever + bar_from_camera`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraReading {
    /// The camera's lever arm from the centre of mass, rotated into world axes by the
    /// attitude (the AHRS's, taken as exact).
    pub lever: Vector3<f64>,
    /// The bar point above the camera, relative to the camera.
    pub bar_from_camera: Vector3<f64>,
}

/// What the flight computer sends to the world at one physics step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Commands {
    /// Rotor speed commands \[rad/s\].
    pub rotor_command: SVector<f64, 4>,
    /// Requests to the mechanism, on position-loop ticks only.
    pub mechanism: Option<MechanismRequests>,
}

/// The mechanism's three commands, as the sequence asked for them at a position-loop tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MechanismRequests {
    /// Fire the strips.
    pub trigger: bool,
    /// Re-tension (re-arm) the strips.
    pub tension: bool,
    /// Open the strips and let go.
    pub escape: bool,
}
