//! What a PID is configured with: gains, limits, anti-windup and the stated ranges derived
//! from them, checked and converted once.

use nalgebra::{RealField, SVector, convert};

use super::{AntiWindup, PidParams};
use crate::checks::{self, float_limits, non_negative, positive, scalar};
use crate::error::Error;

/// Every term of the PID's request (`kp·e`, `I`, `kd·(ṙ − ẏ_f)`, `bias`, `ff·r̈`) is kept below
/// `T::MAX / HEADROOM`, so their sum (and any difference of two requests) stays finite.
pub(super) const HEADROOM: f64 = 64.0;

/// The stated ranges of a PID, derived from its parameters at construction (and again at
/// [`Pid::set_gains`](crate::Pid::set_gains)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Ranges<T: RealField + Copy> {
    /// `|y|, |r|, |ṙ|, |r̈| ≤ input_limit` per component.
    pub(super) input_limit: T,
    /// Accepted time steps `[dt_min, dt_max]`.
    pub(super) dt_min: T,
    pub(super) dt_max: T,
}

/// The input limit and the time-step range for these gains (see [`Pid::input_limit`](crate::Pid::input_limit)).
pub(super) fn ranges<T: RealField + Copy, const N: usize>(
    kp: &[f64; N],
    ki: &[f64; N],
    kd: &[f64; N],
    feed_forward: &[f64; N],
    sample_period: f64,
) -> Result<Ranges<T>, Error> {
    let (t_max, eps) = float_limits::<T>();
    let dt_min = sample_period * eps;
    let dt_max = sample_period / eps;
    // |e| ≤ 2L, |Δy/dt| ≤ 2L/dt_min, |ṙ − ẏ_f| ≤ 3L/dt_min (dt_min ≪ 1): each term of the
    // request at most M/8 with M = T::MAX/HEADROOM, i.e. L·D ≤ M/16 for D the largest of
    // kp, ki·dt_max, 1.5·kd/dt_min, |ff|/2 and 1/dt_min.
    let mut worst = 1.0 / dt_min;
    for i in 0..N {
        let terms = [
            kp.get(i).copied().unwrap_or(0.0),
            ki.get(i).copied().unwrap_or(0.0) * dt_max,
            1.5 * kd.get(i).copied().unwrap_or(0.0) / dt_min,
            0.5 * feed_forward.get(i).copied().unwrap_or(0.0).abs(),
        ];
        for t in terms {
            // NaN (0·∞ cannot occur: the gains are finite) would be skipped by `>`.
            if !(t <= worst) {
                worst = t;
            }
        }
    }
    let limit = t_max / HEADROOM / 16.0 / worst;
    let r = Ranges {
        input_limit: convert::<f64, T>(limit),
        dt_min: convert::<f64, T>(dt_min),
        dt_max: convert::<f64, T>(dt_max),
    };
    // A PID whose arithmetic cannot carry a unit measurement is refused.
    if !(limit.is_finite() && limit >= 1.0 && r.input_limit >= T::one()) {
        return Err(Error::OutOfRange("input_limit"));
    }
    if !(r.dt_min > T::zero() && r.dt_max.is_finite()) {
        return Err(Error::OutOfRange("sample_period"));
    }
    Ok(r)
}

/// Refuses a `kp` that turns the rounding of a unit measurement into the whole output span:
/// `kp·ε_T > output_max − output_min` on some channel (`ε_T` the machine epsilon of `T`).
/// Such a controller is a relay driven by rounding noise, not a PID, and a bumpless transfer
/// to it (which keeps the request) would have to load the integral to its clamp. (`ki` and
/// `kd` act through the sampling period, whose scale the input limit already bounds them by.)
pub(super) fn check_gain_bounds<T: RealField + Copy, const N: usize>(
    kp: &[f64; N],
    span: &[f64; N],
) -> Result<(), Error> {
    let (_, eps) = float_limits::<T>();
    for (&k, &s) in kp.iter().zip(span.iter()) {
        if !(k * eps <= s) {
            return Err(Error::OutOfRange("kp"));
        }
    }
    Ok(())
}

/// Validated gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Gains<T: RealField + Copy, const N: usize> {
    pub(super) kp: SVector<T, N>,
    pub(super) ki: SVector<T, N>,
    pub(super) kd: SVector<T, N>,
}

pub(super) fn gains<T: RealField + Copy, const N: usize>(
    kp: &[f64; N],
    ki: &[f64; N],
    kd: &[f64; N],
) -> Result<Gains<T, N>, Error> {
    Ok(Gains {
        kp: checks::vector(kp, "kp", |v, n| scalar(non_negative(v, n)?, n))?,
        ki: checks::vector(ki, "ki", |v, n| scalar(non_negative(v, n)?, n))?,
        kd: checks::vector(kd, "kd", |v, n| scalar(non_negative(v, n)?, n))?,
    })
}

/// The coefficients of one update over a span `Δ` of time: the derivative filter
/// `rate ← retain·rate + rate_gain·Δy` (`retain = T_f/(T_f + Δ)`, `rate_gain = 1/(T_f + Δ)`,
/// the same filter as `a·rate + (1 − a)·Δy/Δ` without the division by `Δ`) and the
/// back-calculation gain `tracking = Δ/(T_t + Δ)` (0 without back-calculation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct StepCoefficients<T: RealField + Copy> {
    pub(super) span: T,
    pub(super) retain: T,
    pub(super) rate_gain: T,
    pub(super) tracking: T,
}

impl<T: RealField + Copy> StepCoefficients<T> {
    /// The coefficients for `span`: the nominal ones when it is one sample period (no
    /// division), else [`for_span`](Self::for_span)'s.
    #[inline]
    pub(super) fn select(nominal: &Self, span: T, filter: T, tracking_time: Option<T>) -> Self {
        if span == nominal.span {
            *nominal
        } else {
            Self::for_span(span, filter, tracking_time)
        }
    }

    /// For a span other than the nominal sample period (a skipped sample, an irregular
    /// `dt`): computed in `T` at the update, two divisions. Out of line: the nominal span's
    /// coefficients are computed once, at construction.
    #[cold]
    #[inline(never)]
    pub(super) fn for_span(span: T, filter: T, tracking_time: Option<T>) -> Self {
        let inverse = T::one() / (filter + span);
        StepCoefficients {
            span,
            retain: filter * inverse,
            rate_gain: inverse,
            tracking: tracking_time.map_or(T::zero(), |tt| span / (tt + span)),
        }
    }

    /// For the nominal sample period `h`, in `f64` (then converted once).
    fn nominal(h: f64, filter: f64, tracking_time: Option<f64>) -> Result<Self, Error> {
        let inverse = 1.0 / (filter + h);
        Ok(StepCoefficients {
            span: scalar(h, "sample_period")?,
            retain: scalar(filter * inverse, "derivative_filter")?,
            rate_gain: scalar(inverse, "derivative_filter")?,
            tracking: scalar(
                tracking_time.map_or(0.0, |tt| h / (tt + h)),
                "tracking_time",
            )?,
        })
    }
}

/// What [`Pid::new`](crate::Pid::new) derives from the parameters (and
/// [`Pid::set_gains`](crate::Pid::set_gains) replaces): every coefficient, limit and range,
/// never touched by an update or a reset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct PidConfig<T: RealField + Copy, const N: usize> {
    pub(super) gains: Gains<T, N>,
    pub(super) filter: T,
    pub(super) conditional: bool,
    pub(super) tracking_time: Option<T>,
    pub(super) output_min: SVector<T, N>,
    pub(super) output_max: SVector<T, N>,
    pub(super) bias: SVector<T, N>,
    /// `output_min − bias` and `output_max − bias`: the integrator clamp, precomputed.
    pub(super) integral_min: SVector<T, N>,
    pub(super) integral_max: SVector<T, N>,
    pub(super) feed_forward: SVector<T, N>,
    /// `output_max − output_min` in `f64`, for the gain bounds at `set_gains`.
    pub(super) span64: [f64; N],
    /// `feed_forward` in `f64`, for re-deriving the ranges at `set_gains`.
    pub(super) feed_forward64: [f64; N],
    pub(super) sample_period: T,
    pub(super) sample_period64: f64,
    /// The coefficients of an update over exactly one sample period.
    pub(super) nominal: StepCoefficients<T>,
    pub(super) ranges: Ranges<T>,
    /// The accepted applied outputs: `[output_min − span, output_max + span]`, `span =
    /// output_max − output_min`.
    pub(super) applied_min: SVector<T, N>,
    pub(super) applied_max: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> PidConfig<T, N> {
    /// Every check of [`Pid::new`](crate::Pid::new), and the coefficients and ranges it derives.
    pub(super) fn new(params: &PidParams<N>) -> Result<Self, Error> {
        let gains = gains(&params.kp, &params.ki, &params.kd)?;
        let filter = scalar(
            non_negative(params.derivative_filter, "derivative_filter")?,
            "derivative_filter",
        )?;
        let (conditional, tracking_time) = match params.anti_windup {
            AntiWindup::None => (false, None),
            AntiWindup::ConditionalIntegration => (true, None),
            AntiWindup::BackCalculation { tracking_time } => {
                (false, Some(positive(tracking_time, "tracking_time")?))
            }
            AntiWindup::Both { tracking_time } => {
                (true, Some(positive(tracking_time, "tracking_time")?))
            }
        };
        let tracking_time64 = tracking_time;
        let tracking_time = match tracking_time {
            Some(tt) => Some(scalar::<T>(tt, "tracking_time")?),
            None => None,
        };
        let output_min: SVector<T, N> = checks::vector(&params.output_min, "output_min", scalar)?;
        let output_max: SVector<T, N> = checks::vector(&params.output_max, "output_max", scalar)?;
        // Checked in `T`: limits distinct in `f64` may round to the same `f32`.
        if output_min
            .iter()
            .zip(output_max.iter())
            .any(|(lo, hi)| lo >= hi)
        {
            return Err(Error::EmptyRange("output"));
        }
        let sample_period: T = scalar(
            positive(params.sample_period, "sample_period")?,
            "sample_period",
        )?;
        if sample_period <= T::zero() {
            // Underflowed: every `tick` would be refused as an invalid time step.
            return Err(Error::OutOfRange("sample_period"));
        }
        let bias: SVector<T, N> = checks::vector(&params.bias, "bias", scalar)?;
        let feed_forward: SVector<T, N> =
            checks::vector(&params.feed_forward, "feed_forward", scalar)?;
        let (t_max, _) = float_limits::<T>();
        let largest: T = convert(t_max / HEADROOM / 8.0);
        for i in 0..N {
            if !(output_min[i].abs() <= largest) {
                return Err(Error::OutOfRange("output_min"));
            }
            if !(output_max[i].abs() <= largest) {
                return Err(Error::OutOfRange("output_max"));
            }
            // A bias outside the limits would start the integral clamp empty-sided.
            if !(bias[i] >= output_min[i] && bias[i] <= output_max[i]) {
                return Err(Error::OutOfRange("bias"));
            }
        }
        let ranges = ranges::<T, N>(
            &params.kp,
            &params.ki,
            &params.kd,
            &params.feed_forward,
            params.sample_period,
        )?;
        let mut span64 = [0.0; N];
        for (s, (lo, hi)) in span64
            .iter_mut()
            .zip(params.output_min.iter().zip(params.output_max.iter()))
        {
            *s = hi - lo;
        }
        check_gain_bounds::<T, N>(&params.kp, &span64)?;
        let span = output_max - output_min;
        let (integral_min, integral_max) = if conditional || tracking_time.is_some() {
            (output_min - bias, output_max - bias)
        } else {
            // `AntiWindup::None`: unprotected, but kept finite (a term of the request).
            (SVector::repeat(-largest), SVector::repeat(largest))
        };
        Ok(PidConfig {
            gains,
            filter,
            conditional,
            tracking_time,
            output_min,
            output_max,
            bias,
            integral_min,
            integral_max,
            feed_forward,
            span64,
            feed_forward64: params.feed_forward,
            sample_period,
            sample_period64: params.sample_period,
            nominal: StepCoefficients::nominal(
                params.sample_period,
                params.derivative_filter,
                tracking_time64,
            )?,
            ranges,
            applied_min: output_min - span,
            applied_max: output_max + span,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::StepCoefficients;

    /// The coefficients of any span are the stated formulas; those of the nominal span,
    /// computed in `f64` at construction, are the same numbers (bit for bit in `f64`).
    #[test]
    fn step_coefficients_are_the_stated_formulas() {
        let (h, filter, tt) = (1e-3, 0.01, 0.5);
        for span in [h, 3e-3, 0.25] {
            let c = StepCoefficients::<f64>::for_span(span, filter, Some(tt));
            assert_eq!(c.span, span);
            assert_eq!(c.rate_gain, 1.0 / (filter + span));
            assert_eq!(c.retain, filter * (1.0 / (filter + span)));
            assert_eq!(c.tracking, span / (tt + span));
            let plain = StepCoefficients::<f64>::for_span(span, filter, None);
            assert_eq!(plain.tracking, 0.0);
            assert_eq!(plain.rate_gain, c.rate_gain);
        }
        let nominal = StepCoefficients::<f64>::nominal(h, filter, Some(tt)).unwrap();
        assert_eq!(nominal, StepCoefficients::for_span(h, filter, Some(tt)));
        // `select` takes the nominal coefficients for the nominal span and computes the rest.
        let other = StepCoefficients::select(&nominal, 2.0 * h, filter, Some(tt));
        assert_eq!(other, StepCoefficients::for_span(2.0 * h, filter, Some(tt)));
        let mut marked = nominal;
        marked.tracking = 0.125; // not what `for_span` would compute: proves which was taken
        assert_eq!(
            StepCoefficients::select(&marked, h, filter, Some(tt)),
            marked
        );
    }
}
