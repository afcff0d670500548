//! The stated input range of each observer: the magnitudes its arithmetic is built for.

use nalgebra::{RealField, SVector};

use crate::Error;

/// How far below the scalar's largest finite value the observers' states are designed to
/// stay: `2^-32`. The range of every input is the headroom `H = T::MAX·2^-32` divided by
/// the largest factor by which the observer's gains can multiply that input on its way to
/// a state or an output, so that a sequence of in-range values, however hostile, leaves a
/// margin of `2^32` (about 4·10⁹, what the worst `ℓ1` gain of a reasonable design and
/// billions of coasted samples use up) before anything overflows.
pub(crate) const HEADROOM: f64 = 2.328_306_436_538_696_3e-10; // 2^-32

/// The magnitudes, per channel, that an observer accepts; derived from its parameters at
/// construction (see [`InputRange`]'s fields for the formulas of each observer in the
/// README). A value beyond its range is refused exactly like a NaN, with its own error
/// ([`Error::MeasurementOutOfRange`], [`Error::InputOutOfRange`],
/// [`Error::EstimateOutOfRange`]), and the state is unchanged; within it no `Ok` output is
/// ever non-finite.
///
/// ```
/// use ehgo::{CascadedEhgo, CascadedEhgoParams, Error, Observer};
/// use nalgebra::Vector1;
/// let mut observer = CascadedEhgo::<f32, 1>::new(&CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3))?;
/// let range = observer.input_range();
/// assert!(range.measurement > 1e20); // far beyond any physical position in metres
/// assert_eq!(observer.observe(&Vector1::new(1e37)), Err(Error::MeasurementOutOfRange));
/// assert!(observer.observe(&Vector1::new(0.5)).is_ok());
/// # Ok::<(), ehgo::Error>(())
/// ```
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputRange<T> {
    /// `|y_i|` accepted by `observe`, `reset_at_rest` and `reset_to`.
    pub measurement: T,
    /// `|u_i|` accepted by `propagate` (the applied input, before the input gain).
    pub input: T,
    /// `|κ_i|` (`set_known_acceleration`), `|ν_i|` (`propagate_acceleration`) and the
    /// disturbance estimate given to `reset_to`.
    pub acceleration: T,
    /// The rate estimate given to `reset_to`.
    pub rate: T,
}

/// The largest finite value of `T`, in `f64`.
pub(crate) fn largest<T: RealField + Copy>() -> f64 {
    T::max_value()
        .and_then(|m| nalgebra::try_convert::<T, f64>(m))
        .filter(|m| m.is_finite())
        .unwrap_or(f64::MAX)
}

impl<T: RealField + Copy> InputRange<T> {
    /// From the amplifications, in `f64`: `H/measurement_gain` etc. (every gain ≥ 1).
    pub(crate) fn from_gains(
        measurement_gain: f64,
        rate_gain: f64,
        acceleration_gain: f64,
        input_gain_norm: f64,
    ) -> Result<Self, Error> {
        let headroom = largest::<T>() * HEADROOM;
        let limit = |gain: f64, name: &'static str| -> Result<T, Error> {
            // Finite and at most `headroom` (< T::MAX) for any gain: `max` maps NaN to 1 and
            // an infinite gain gives 0, so the conversion is finite too.
            let value = headroom / gain.max(1.0);
            // A design so extreme that nothing is representable: refuse it at construction.
            let converted: T = nalgebra::convert(value);
            if converted > T::one() {
                Ok(converted)
            } else {
                Err(Error::NonFinite(name))
            }
        };
        let acceleration = limit(acceleration_gain, "input range (acceleration)")?;
        Ok(InputRange {
            measurement: limit(measurement_gain, "input range (measurement)")?,
            input: limit(
                acceleration_gain * input_gain_norm.max(1.0),
                "input range (input)",
            )?,
            acceleration,
            rate: limit(rate_gain, "input range (rate)")?,
        })
    }
}

/// The constant `C` that flushes decayed state words: `2^32·MIN_POSITIVE/EPSILON` of `T`
/// (`f32`: `2^-71` ≈ 4.2·10⁻²²; `f64`: `2^-938` ≈ 2.6·10⁻²⁸³).
///
/// Why: an observer fed a constant measurement (a hovering drone, a quantised sensor) lets
/// its residuals decay geometrically, by `1 − β` per sample, into the subnormal range, where
/// they stick at a few multiples of the smallest subnormal; there every update that touches
/// them runs 20× slower on x86-64 (microcode assists; measured 155 ns instead of 7 ns) and
/// far slower in soft float. A state word `r` is therefore stored as `(r + C) − C`: two
/// additions, no comparison. Its spacing near `C` is `ulp(C) = 2^32·MIN_POSITIVE`, so the
/// result is zero or at least `2^32` times the smallest normal number (a residual decaying by
/// `1 − β > ½` per sample settles on that spacing, where it stays normal) (the products it then
/// goes through, by `h`, `β` or `1 − β`, stay normal too); it is `r` exactly, bit for bit,
/// for `|r| ≥ 2^(p+1)·C` (`f32`: `1.4·10⁻¹⁴`; `f64`: `2^-885`), and within `ulp(C)/2`
/// (`f32`: `2.5·10⁻²⁹`) of `r` below: far under anything a residual means, since it is added
/// to `w − w_prev`, whose own rounding is an ulp of the signal.
pub(crate) fn flush_constant<T: RealField + Copy>() -> T {
    let epsilon = nalgebra::try_convert::<T, f64>(T::default_epsilon()).unwrap_or(f64::EPSILON);
    // The smallest normal number of `T` is `4/T::MAX` to within rounding (2^-126, 2^-1022).
    let smallest_normal = 4.0 / largest::<T>();
    nalgebra::convert(smallest_normal / epsilon / HEADROOM)
}

/// `v` with every state word passed through `(x + C) − C` (see [`flush_constant`]): decayed
/// words become zero or the spacing `ulp(C)` (a normal number) instead of subnormals; the
/// rest are unchanged. Two additions per word,
/// no branch; a NaN or ±∞ passes through, so the finiteness check after it still sees it.
#[inline(always)]
pub(crate) fn flushed<T: RealField + Copy, const N: usize>(
    v: SVector<T, N>,
    constant: T,
) -> SVector<T, N> {
    v.map(|x| (x + constant) - constant)
}

/// `|v_i| ≤ limit` for every channel; `false` for NaN. The one range check per call.
#[inline]
pub(crate) fn within<T: RealField + Copy, const N: usize>(v: &SVector<T, N>, limit: T) -> bool {
    // `&`, not `&&`: one branch for all channels, not one per channel.
    v.iter().fold(true, |ok, x| ok & (x.abs() <= limit))
}

/// The two refusals of a value outside its range: out of range if every component is
/// finite, not finite otherwise.
pub(crate) type Refusals = [Error; 2];

/// A measurement's refusals.
pub(crate) const MEASUREMENT: Refusals =
    [Error::MeasurementOutOfRange, Error::NonFiniteMeasurement];

/// An applied input's, a known acceleration's or a `ν`'s refusals.
pub(crate) const INPUT: Refusals = [Error::InputOutOfRange, Error::NonFiniteInput];

/// Which of `refusals` a value outside its range gets.
#[cold]
#[inline(always)]
fn refusal<T: RealField + Copy, const N: usize>(
    v: &SVector<T, N>,
    [beyond, non_finite]: Refusals,
) -> Error {
    if v.iter().all(|x| x.is_finite()) {
        beyond
    } else {
        non_finite
    }
}

/// `N > 0` and a valid sampling period, checked before any per-channel loop (which would not
/// run for `N = 0`).
pub(crate) fn check_channels_and_period<const N: usize>(sample_period: f64) -> Result<f64, Error> {
    if N == 0 {
        return Err(Error::NoChannels);
    }
    crate::discretization::positive(sample_period, "sample_period")
}

impl<T: RealField + Copy> InputRange<T> {
    /// The checks of `reset_at_rest` (no estimate) and `reset_to` (its rate and disturbance).
    pub(crate) fn check_reset<const N: usize>(
        &self,
        measurement: &SVector<T, N>,
        estimate: Option<(&SVector<T, N>, &SVector<T, N>)>,
    ) -> Result<(), Error> {
        self.check_measurement(measurement)?;
        match estimate {
            Some((rate, disturbance))
                if !(within(rate, self.rate) && within(disturbance, self.acceleration)) =>
            {
                Err(Error::EstimateOutOfRange)
            }
            _ => Ok(()),
        }
    }

    /// The check of a measurement (`observe`, the resets).
    #[inline]
    pub(crate) fn check_measurement<const N: usize>(&self, y: &SVector<T, N>) -> Result<(), Error> {
        refuse_beyond(y, self.measurement, MEASUREMENT)
    }

    /// The check of `set_known_acceleration` and `propagate_acceleration`.
    #[inline]
    pub(crate) fn check_acceleration<const N: usize>(
        &self,
        a: &SVector<T, N>,
    ) -> Result<(), Error> {
        refuse_beyond(a, self.acceleration, INPUT)
    }
}

/// `Ok` when every component of `v` is within `limit`; otherwise its [`refusal`].
#[inline(always)]
pub(crate) fn refuse_beyond<T: RealField + Copy, const N: usize>(
    v: &SVector<T, N>,
    limit: T,
    refusals: Refusals,
) -> Result<(), Error> {
    if within(v, limit) {
        Ok(())
    } else {
        Err(refusal(v, refusals))
    }
}

/// Every number an observer keeps as state, for the tests that inspect them all.
#[cfg(test)]
pub(crate) trait StateWords<T> {
    /// Calls `visit` on every state word (not the coefficients).
    fn state_words(&self, visit: &mut dyn FnMut(T));
}

/// The range module's tests, after everything they test; they use the observers and the
/// stages, which the range module itself does not.
#[cfg(test)]
mod tests {
    use super::{HEADROOM, InputRange, StateWords, largest};
    use nalgebra::{RealField, SVector};

    fn visit_vectors<T: RealField + Copy, const N: usize>(
        vectors: &[&SVector<T, N>],
        visit: &mut dyn FnMut(T),
    ) {
        for v in vectors {
            for &x in v.iter() {
                visit(x);
            }
        }
    }

    mod state_word_impls {
        use super::{StateWords, visit_vectors};
        use crate::stage::chain::Chain;
        use crate::{CascadedEhgo, FilteredCascadedEhgo, LowPowerEhgo, Observer, StandardEhgo};
        use nalgebra::RealField;

        impl<T: RealField + Copy, const N: usize> StateWords<T> for CascadedEhgo<T, N> {
            fn state_words(&self, visit: &mut dyn FnMut(T)) {
                let (head, tail) = self.stages().state();
                head.state_words(visit);
                tail.state_words(visit);
            }
        }

        impl<T: RealField + Copy, const N: usize> StateWords<T> for FilteredCascadedEhgo<T, N> {
            fn state_words(&self, visit: &mut dyn FnMut(T)) {
                let (filter, (head, tail)) = self.stages().state();
                filter.state_words(visit);
                head.state_words(visit);
                tail.state_words(visit);
                visit_vectors(&[&self.filtered_input_state()], visit);
            }
        }

        impl<T: RealField + Copy, const N: usize> StateWords<T> for StandardEhgo<T, N> {
            fn state_words(&self, visit: &mut dyn FnMut(T)) {
                self.visit_state(visit);
                let e = self.estimate();
                visit_vectors(&[&e.rate, &e.disturbance], visit);
            }
        }

        impl<T: RealField + Copy, const N: usize> StateWords<T> for LowPowerEhgo<T, N> {
            fn state_words(&self, visit: &mut dyn FnMut(T)) {
                self.visit_state(visit);
                let e = self.estimate();
                visit_vectors(&[&e.rate, &e.disturbance], visit);
            }
        }
    }

    /// A constant measurement (a hovering drone, a quantised sensor) keeps every state word of
    /// every observer normal or zero: nothing decays into the subnormal range, where each update
    /// would run many times slower (`flush_constant`).
    mod constant_measurement {
        use super::StateWords;
        use crate::{
            CascadedEhgo, CascadedEhgoParams, FilteredCascadedEhgo, FilteredCascadedEhgoParams,
            InputGain, LowPowerEhgo, LowPowerEhgoParams, Observer, StandardEhgo,
            StandardEhgoParams,
        };
        use nalgebra::{SVector, Vector3};

        /// Enough ticks for the slowest decay here (`1 − β2 = e^−0.02` per tick) to cross the
        /// whole `f64` range, subnormals included (`e^−745` is below the smallest subnormal).
        const TICKS: usize = 40_000;

        /// Flies `observer` (built, or the construction fails the test) on a constant `y` and
        /// `u`; counts the state words for which `acceptable` fails, over every tick.
        fn fly<T, O>(
            observer: Result<O, crate::Error>,
            (start, y, u): (Vector3<T>, Vector3<T>, Vector3<T>),
            acceptable: fn(T) -> bool,
        ) -> usize
        where
            T: nalgebra::RealField + Copy,
            O: Observer<Measurement = Vector3<T>, Input = Vector3<T>> + StateWords<T>,
            O::Error: core::fmt::Debug,
        {
            let mut observer = observer.unwrap_or_else(|e| panic!("{e:?}"));
            let mut abnormal = 0;
            observer
                .reset_at_rest(&start)
                .unwrap_or_else(|e| panic!("{e:?}"));
            for _ in 0..TICKS {
                observer.observe(&y).unwrap_or_else(|e| panic!("{e:?}"));
                observer.propagate(&u).unwrap_or_else(|e| panic!("{e:?}"));
                observer.state_words(&mut |x: T| {
                    if !acceptable(x) {
                        abnormal += 1;
                    }
                });
            }
            abnormal
        }

        macro_rules! constant_measurement_stays_normal {
            ($name:ident, $t:ty) => {
                #[test]
                fn $name() {
                    fn is_normal_or_zero(x: $t) -> bool {
                        x == 0.0 || x.is_normal()
                    }
                    assert!(is_normal_or_zero(crate::range::flush_constant::<$t>()));
                    // Its spacing is normal with room to spare.
                    let spacing = crate::range::flush_constant::<$t>() * <$t>::EPSILON;
                    assert!(spacing >= <$t>::MIN_POSITIVE * 2.0_f32.powi(31) as $t);
                    let (h, eps) = (1e-3, 0.05);
                    let mass = InputGain::NominalMass([2.7; 3]);
                    let start = Vector3::<$t>::new(0.4, -1.0, 79.0);
                    let y = Vector3::<$t>::new(0.5, -1.25, 80.0);
                    for u in [SVector::zeros(), Vector3::<$t>::new(1.0, -2.0, 0.0)] {
                        let cascaded = CascadedEhgoParams::<3>::uniform(4.0, 1.0, eps, h)
                            .with_input_gain(mass);
                        let filtered = FilteredCascadedEhgoParams::new(cascaded, eps / 4.0);
                        let standard = StandardEhgoParams::binomial(eps, h).with_input_gain(mass);
                        let low_power = LowPowerEhgoParams::binomial(eps, h).with_input_gain(mass);
                        let run = (start, y, u);
                        let ok = is_normal_or_zero;
                        let counts = [
                            fly(CascadedEhgo::<$t, 3>::new(&cascaded), run, ok),
                            fly(FilteredCascadedEhgo::<$t, 3>::new(&filtered), run, ok),
                            fly(StandardEhgo::<$t, 3>::new(&standard), run, ok),
                            fly(
                                StandardEhgo::<$t, 3>::new(&standard.with_filtered_estimate()),
                                run,
                                ok,
                            ),
                            fly(LowPowerEhgo::<$t, 3>::new(&low_power), run, ok),
                        ];
                        assert_eq!(counts, [0; 5], "subnormal state words (u = {u:?})");
                    }
                    // At rest with no input every residual ends on zero or on the flush's spacing
                    // `q = ulp(C)` (where `q·(1 − β)` rounds back to `q`): the estimate is then at
                    // most `(β/h)·q`, far below anything, and no longer changes (an inexact flush
                    // would leave a drift `~C/β` instead, 10⁶ times larger).
                    let params = CascadedEhgoParams::<3>::uniform(4.0, 1.0, eps, h);
                    let mut o = CascadedEhgo::<$t, 3>::new(&params).unwrap();
                    o.reset_at_rest(&start).unwrap();
                    for _ in 0..TICKS {
                        o.observe(&y).unwrap();
                        o.propagate(&SVector::zeros()).unwrap();
                    }
                    let settled = o.estimate();
                    let spacing = crate::range::flush_constant::<$t>() * <$t>::EPSILON;
                    let bound = 100.0 * spacing / (h as $t);
                    for v in settled.rate.iter().chain(settled.disturbance.iter()) {
                        assert!(v.abs() <= bound, "{v:e} > {bound:e}");
                    }
                    o.observe(&y).unwrap();
                    o.propagate(&SVector::zeros()).unwrap();
                    assert_eq!(o.estimate(), settled);
                    // The flush is exact for anything a residual means, and zeroes what decayed.
                    let c = crate::range::flush_constant::<$t>();
                    for x in [1.0, -3.5e-3, 1e-10, 2.5e-12, -80.0, <$t>::MAX] {
                        let v = Vector3::<$t>::new(x, -x, x * 0.75);
                        assert_eq!(crate::range::flushed(v, c), v);
                    }
                    for x in [
                        c * <$t>::EPSILON / 4.0,
                        <$t>::MIN_POSITIVE / 8.0,
                        -<$t>::MIN_POSITIVE,
                    ] {
                        assert_eq!(
                            crate::range::flushed(Vector3::repeat(x), c),
                            Vector3::zeros()
                        );
                    }
                }
            };
        }

        constant_measurement_stays_normal!(f32_state_words_stay_normal_or_zero, f32);
        constant_measurement_stays_normal!(f64_state_words_stay_normal_or_zero, f64);
    }

    mod range_floor {
        use super::{HEADROOM, InputRange, largest};

        /// A range must exceed one unit of the signal: a design whose amplification leaves a
        /// range of exactly 1 is refused, and one a float above it is not (in both `T`).
        #[test]
        fn a_range_of_exactly_one_is_refused() {
            fn check<T: nalgebra::RealField + Copy>() {
                let headroom = largest::<T>() * HEADROOM;
                assert!(InputRange::<T>::from_gains(headroom, 1.0, 1.0, 1.0).is_err());
                assert!(InputRange::<T>::from_gains(1.0, headroom, 1.0, 1.0).is_err());
                assert!(InputRange::<T>::from_gains(headroom / 2.0, 1.0, 1.0, 1.0).is_ok());
            }
            check::<f32>();
            check::<f64>();
        }
    }
}
