//! The crate's one error type.

use core::fmt;

/// Everything that can go wrong in this crate.
///
/// Parameter errors come from constructors (they name the offending parameter); the
/// sample errors come from [`Observer::observe`](crate::Observer::observe) and
/// [`Observer::propagate`](crate::Observer::propagate), which leave the observer's state
/// exactly as it was when they fail.
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A parameter that must be strictly positive is zero or negative.
    NonPositive(&'static str),
    /// A parameter is NaN or infinite, or a derived coefficient overflowed.
    NonFinite(&'static str),
    /// A parameter that must be non-zero (an input gain `b0`) is zero.
    Zero(&'static str),
    /// The nominal input matrix (for example the inertia `M0`) is singular.
    Singular(&'static str),
    /// A nominal inertia is not symmetric or not positive definite (it would turn the
    /// input's push into a pull on some axis).
    NotPositiveDefinite(&'static str),
    /// Forward Euler would diverge in one first-order stage (a high-gain stage or the
    /// low-pass filter): `h·l/ε ≥ 2` for the gain `gain` on channel `channel` (counted from 0;
    /// the first such channel is named).
    UnstableStage {
        /// The gain or time constant whose stage is refused (`"l"` for a bare
        /// [`HighGainStage`](crate::HighGainStage), `"l1"`, `"l2"`, `"filter_time_constant"`).
        gain: &'static str,
        /// The first channel whose stage is refused.
        channel: usize,
        /// Its step `h·l/ε` (`h/τ` for the filter), the value that must stay below 2.
        step: f64,
    },
    /// A pole of the discretised standard EHGO (or of a model the analysis builds) lies on or
    /// outside the unit circle.
    UnstableDiscretization(&'static str),
    /// The standard EHGO's `s³ + α1 s² + α2 s + α3` is not Hurwitz.
    NotHurwitz(&'static str),
    /// The requested plant-to-nominal input-gain ratio `r_max` would destabilise the
    /// sampled cascaded loop: `r_max·β2 ≥ 2` (`observer-math` §4.2).
    GainRatioTooLarge {
        /// The first channel where it does.
        channel: usize,
        /// Its product `r_max·β2`, the value that must stay below 2.
        product: f64,
    },
    /// A measurement contained NaN or ±∞; the sample was ignored.
    NonFiniteMeasurement,
    /// An applied input (or known acceleration) contained NaN or ±∞; it was ignored.
    NonFiniteInput,
    /// The update would have overflowed the state; the input was ignored. Only
    /// [`Stage::propagate`](crate::Stage::propagate) and
    /// [`Stage::reset_to`](crate::Stage::reset_to) on a bare stage or cascade, for a finite
    /// known input or reset value so large that even a stage at rest cannot absorb it, and
    /// coasting (propagating without observing) for an absurd number of samples, still return
    /// it: the observers refuse such values first with
    /// [`MeasurementOutOfRange`](Self::MeasurementOutOfRange) or
    /// [`InputOutOfRange`](Self::InputOutOfRange).
    Overflow,
    /// A finite measurement beyond the observer's stated range
    /// ([`InputRange::measurement`](crate::InputRange::measurement)); the sample was ignored
    /// like a NaN.
    MeasurementOutOfRange,
    /// A finite applied input, known acceleration or `ν` beyond the observer's stated range
    /// ([`InputRange::input`](crate::InputRange::input),
    /// [`InputRange::acceleration`](crate::InputRange::acceleration)); it was ignored like a NaN.
    InputOutOfRange,
    /// The estimate given to `reset_to` is NaN, infinite or beyond the stated range
    /// ([`InputRange::rate`](crate::InputRange::rate),
    /// [`InputRange::acceleration`](crate::InputRange::acceleration)); nothing changed.
    EstimateOutOfRange,
    /// A channel index beyond the observer's `N` channels (the analysis of one channel).
    ChannelOutOfRange {
        /// The channel asked for.
        channel: usize,
        /// How many channels there are (valid: `0..channels`).
        channels: usize,
    },
    /// A model the analysis builds would need more states than it holds.
    TooManyStates {
        /// The states the model would need.
        states: usize,
        /// The most the analysis holds.
        max: usize,
    },
    /// A search interval `[min, max]` that is empty (`max ≤ min`).
    EmptyRange {
        /// What the interval is of (`"epsilon"`).
        name: &'static str,
        /// Its lower end.
        min: f64,
        /// Its upper end.
        max: f64,
    },
    /// A parameter whose effect the scalar type cannot represent: its value, and the bound
    /// it must stay on the right side of (a filter time constant so long that its retain
    /// factor `e^(−h/τ)` rounds to 1 in `f32`, and the filter would never pass anything).
    Unrepresentable {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The largest (or smallest) value the scalar type can represent the effect of.
        bound: f64,
    },
    /// `N = 0`: an observer or stage needs at least one channel.
    NoChannels,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NonPositive(name) => write!(f, "parameter `{name}` must be strictly positive"),
            Error::NonFinite(name) => write!(f, "parameter `{name}` must be finite"),
            Error::Zero(name) => write!(f, "parameter `{name}` must be non-zero"),
            Error::Singular(name) => write!(f, "matrix `{name}` is singular"),
            Error::NotPositiveDefinite(name) => {
                write!(f, "`{name}` is not symmetric positive definite")
            }
            Error::UnstableStage {
                gain,
                channel,
                step,
            } => write!(
                f,
                "forward Euler is unstable for `{gain}` on channel {channel}: its step h·l/ε \
                 is {step}, and must stay below 2; use the matched-pole discretisation or a \
                 shorter sampling period"
            ),
            Error::UnstableDiscretization(name) => write!(
                f,
                "`{name}`: a pole of the discretised observer lies on or outside the unit \
                 circle; use the matched-pole discretisation or a shorter sampling period"
            ),
            Error::NotHurwitz(name) => write!(f, "`{name}` is not Hurwitz"),
            Error::GainRatioTooLarge { channel, product } => write!(
                f,
                "on channel {channel}, `max_gain_ratio`·β2 is {product}, and the sampled \
                 cascaded loop needs it below 2; lower `max_gain_ratio` or raise ε"
            ),
            Error::NonFiniteMeasurement => write!(f, "measurement is not finite; sample ignored"),
            Error::NonFiniteInput => write!(f, "input is not finite; sample ignored"),
            Error::Overflow => write!(
                f,
                "update would overflow the observer state; sample ignored"
            ),
            Error::MeasurementOutOfRange => write!(
                f,
                "measurement beyond the observer's stated range; sample ignored"
            ),
            Error::InputOutOfRange => write!(
                f,
                "input or known acceleration beyond the observer's stated range; ignored"
            ),
            Error::EstimateOutOfRange => write!(
                f,
                "estimate is not finite or beyond the observer's stated range; reset refused"
            ),
            Error::ChannelOutOfRange { channel, channels } => write!(
                f,
                "channel {channel} does not exist: there are {channels} (0..{channels})"
            ),
            Error::TooManyStates { states, max } => write!(
                f,
                "the analysed model would need {states} states; the analysis holds at most {max}"
            ),
            Error::EmptyRange { name, min, max } => write!(
                f,
                "the interval of `{name}` is empty: max {max} is not above min {min}"
            ),
            Error::Unrepresentable { name, value, bound } => write!(
                f,
                "parameter `{name}` = {value:e} is beyond what the scalar type represents \
                 (bound {bound:e})"
            ),
            Error::NoChannels => write!(f, "an observer needs at least one channel (N > 0)"),
        }
    }
}

impl core::error::Error for Error {}
