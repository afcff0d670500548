//! The fixed geometry and schedule of the mission (the paper's Fig. 6 sequence).

use nalgebra::Vector3;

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
