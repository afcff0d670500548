//! What a mission is judged by: the paper's Table I statistics, closure time, time spent
//! saturated, energy; and the rows of the 100 Hz trace.

use nalgebra::{SVector, Vector3};
use perch_model::State as Grip;

use crate::flight::Phase;

/// Statistics of an error signal `e` over a window: what each number is, since papers differ.
///
/// The paper's Table I reports "mean" and "STD" of the error; its STD exceeds its mean in
/// every position row, which the standard deviation of `|e|` can hardly do and the signed
/// standard deviation of `e` does whenever the error swings about zero. The mission's
/// Table I therefore prints `mean_abs` / `std`; both standard deviations are kept.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stat {
    /// Mean of |e| (the paper's "mean").
    pub mean_abs: f64,
    /// Signed mean of e.
    pub mean: f64,
    /// Standard deviation of e (signed; what the paper's "STD" most likely is).
    pub std: f64,
    /// Standard deviation of |e|.
    pub std_abs: f64,
    /// Root mean square of e.
    pub rms: f64,
    /// Largest |e|.
    pub max_abs: f64,
    /// How many samples.
    pub count: usize,
    /// The window the samples cover \[s\] (count × sample period).
    pub window_s: f64,
}

impl Stat {
    /// Statistics of `samples`, taken every `period` seconds. An empty window gives NaNs.
    #[must_use]
    pub fn of(samples: impl Iterator<Item = f64> + Clone, period: f64) -> Self {
        let count = samples.clone().count();
        if count == 0 {
            return Stat {
                mean_abs: f64::NAN,
                mean: f64::NAN,
                std: f64::NAN,
                std_abs: f64::NAN,
                rms: f64::NAN,
                max_abs: f64::NAN,
                count,
                window_s: 0.0,
            };
        }
        let n = count as f64;
        let mean_abs = samples.clone().map(f64::abs).sum::<f64>() / n;
        let mean = samples.clone().sum::<f64>() / n;
        let square = samples.clone().map(|x| x * x).sum::<f64>() / n;
        let variance_abs = samples
            .clone()
            .map(|x| (x.abs() - mean_abs).powi(2))
            .sum::<f64>()
            / n;
        let variance = samples.clone().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
        let max_abs = samples.map(f64::abs).fold(0.0, f64::max);
        Stat {
            mean_abs,
            mean,
            std: variance.sqrt(),
            std_abs: variance_abs.sqrt(),
            rms: square.sqrt(),
            max_abs,
            count,
            window_s: n * period,
        }
    }
}

/// The noise a signal carries, from its sample-to-sample differences: `√(mean(Δx²)/2)`, the
/// standard deviation of white noise on `x`, insensitive to its slow content (the gust, the
/// reference).
#[must_use]
pub fn difference_noise(samples: &[f64]) -> f64 {
    if samples.len() < 2 {
        return f64::NAN;
    }
    let sum: f64 = samples.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum();
    (sum / (2.0 * (samples.len() - 1) as f64)).sqrt()
}

/// The perch impact of the first attempt, as the mechanism delivered it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impact {
    /// When the mechanism first pushed on the airframe \[s\].
    pub first_touch: f64,
    /// Largest mechanism force on the airframe in the 150 ms after the first touch \[N\].
    pub peak_force: f64,
    /// `∫|F| dt` over those 150 ms \[N·s\]: the contact's push and the joint's pull added (not
    /// an impulse).
    pub force_integral: f64,
    /// The net impulse `|∫F dt|` over those 150 ms \[N·s\].
    pub net_impulse: f64,
    /// The strips' mount point relative to the bar's axis at the first touch, world x and z \[m\].
    pub contact_point: [f64; 2],
    /// The vehicle's climb speed at the first touch \[m/s\].
    pub touch_speed: f64,
}

/// A frozen set-point is the mean of the set-points over this long before the freeze (yaw's the
/// circular mean) \[s\].
pub const FREEZE_AVERAGE: f64 = 0.1;

/// How long the impact is integrated after the first touch \[s\].
pub const IMPACT_PULSE: f64 = 0.15;

/// The numbers of one mission.
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    /// Position − reference per world axis over the gust window \[cm\] (Table I, lower half).
    pub position_error_cm: [Stat; 3],
    /// Attitude − live set-point per Euler axis over the paper-style window around contact
    /// ([`layout::IMPACT_WINDOW`](crate::scenario::layout::IMPACT_WINDOW)) \[deg\] (Table I, upper half).
    pub attitude_error_deg: [Stat; 3],
    /// The rejection of the impact itself: attitude − the set-point frozen at contact (its
    /// mean over the [`FREEZE_AVERAGE`] before), over
    /// the [`layout::REJECTION_WINDOW`](crate::scenario::layout::REJECTION_WINDOW) after contact \[deg\]. `None` without a first-attempt grip.
    pub impact_rejection_deg: Option<[Stat; 3]>,
    /// The same measure after the contact of whichever attempt gripped (the tuning cost's
    /// impact term: every successful mission has one) \[deg\]. `None` without a grip.
    pub grip_rejection_deg: Option<[Stat; 3]>,
    /// The same measure over a quiet window of the same length ending
    /// [`layout::QUIET_GAP`](crate::scenario::layout::QUIET_GAP) before contact: what noise and tracking alone give \[deg\].
    pub quiet_rejection_deg: Option<[Stat; 3]>,
    /// The first attempt's impact (`None` when it never touched the bar).
    pub impact: Option<Impact>,
    /// The first attempt gripped (an impact comparable across controllers).
    pub first_attempt_gripped: bool,
    /// Noise of the tilt set-point (roll and pitch pooled) over the gust window, from its
    /// differences \[deg\]: how much sensor noise the position loop passes on.
    pub tilt_setpoint_noise_deg: f64,
    /// Noise of the horizontal force command per unit nominal mass over the gust window \[m/s²\].
    pub command_noise: f64,
    /// When the strips closed on the bar \[s\].
    pub contact_time: Option<f64>,
    /// The gap between the mount and the perch surface when the strips arrived, on the first
    /// capture \[m\] (within the reach by construction).
    pub capture_gap: Option<f64>,
    /// Closures that missed the perch (closed on air).
    pub misses: u32,
    /// Grips that broke under overload.
    pub slips: u32,
    /// Trigger command to contact, servo latency included \[ms\].
    pub closure_time_ms: Option<f64>,
    /// Largest force the mechanism put on the airframe \[N\].
    pub peak_grip_force: f64,
    /// Time the position law was saturated (or the tilt limit active) \[s\].
    pub position_saturated_s: f64,
    /// Time the attitude law was saturated \[s\].
    pub attitude_saturated_s: f64,
    /// Time the mixer clipped a request \[s\].
    pub mixer_clipped_s: f64,
    /// Time a loop held its command because a sample was rejected \[s\].
    pub held_s: f64,
    /// Electrical energy drawn over the mission \[J\].
    pub energy_j: f64,
    /// Time hanging with the propellers off \[s\].
    pub perched_s: f64,
    /// Energy drawn while hanging \[J\].
    pub perched_energy_j: f64,
    /// Hovering for the same time would have drawn this much more \[J\].
    pub energy_saved_j: f64,
    /// Electrical power at hover \[W\].
    pub hover_power_w: f64,
    /// Simulated time \[s\].
    pub duration_s: f64,
}

/// One row of the 100 Hz trace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceRow {
    /// Time \[s\].
    pub t: f64,
    /// Mission phase.
    pub phase: Phase,
    /// True position \[m\].
    pub position: Vector3<f64>,
    /// Reference position \[m\].
    pub reference: Vector3<f64>,
    /// True ZYX Euler angles \[deg\].
    pub euler_deg: Vector3<f64>,
    /// Attitude set-point \[deg\].
    pub euler_setpoint_deg: Vector3<f64>,
    /// Rotor speed commands \[rad/s\].
    pub rotor_command: SVector<f64, 4>,
    /// Wind at the drone \[m/s\].
    pub wind: Vector3<f64>,
    /// Mechanism state.
    pub grip: Grip,
    /// Closure fraction of the strips.
    pub closure: f64,
}
