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
            let value = headroom / gain.max(1.0);
            // A design so extreme that nothing is representable: refuse it at construction.
            let converted: T = nalgebra::convert(value);
            if value.is_finite() && converted.is_finite() && converted > T::one() {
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

/// The magnitude below which a decaying residual is set to zero: `2^32/T::MAX`, the mirror
/// of the headroom above (`f32` ≈ 1.3·10⁻²⁹, `f64` ≈ 2.4·10⁻²⁹⁹).
///
/// Why: an observer fed a constant measurement (a hovering drone, a quantised sensor) lets
/// its residuals decay geometrically, by `1 − β` per sample, into the subnormal range, where
/// they stick at a few multiples of the smallest subnormal; there every update that touches
/// them runs 20× slower on x86-64 (microcode assists) and much slower on soft float. The
/// threshold sits `2^32` above the smallest normal number, so that the products a residual
/// goes through (by `h`, `β`, `1 − β`) stay normal too, and far below anything a residual
/// means: it is added to `w − w_prev`, and for it to change an estimate by one ulp the signal
/// itself would have to be below ~10⁻²² (`f32`). Flushing changes no result above it, bit for
/// bit.
pub(crate) fn flush_threshold<T: RealField + Copy>() -> T {
    nalgebra::convert(1.0 / (largest::<T>() * HEADROOM))
}

/// `v` with every component smaller in magnitude than `threshold` set to zero (a select per
/// channel, no branch). A NaN stays NaN, so the finiteness check after it still sees it.
#[inline]
pub(crate) fn flushed<T: RealField + Copy, const N: usize>(
    v: SVector<T, N>,
    threshold: T,
) -> SVector<T, N> {
    v.map(|x| if x.abs() < threshold { T::zero() } else { x })
}

/// `|v_i| ≤ limit` for every channel; `false` for NaN. The one range check per call.
#[inline]
pub(crate) fn within<T: RealField + Copy, const N: usize>(v: &SVector<T, N>, limit: T) -> bool {
    // `&`, not `&&`: one branch for all channels, not one per channel.
    v.iter().fold(true, |ok, x| ok & (x.abs() <= limit))
}

/// Which error a measurement outside its range gets.
#[cold]
pub(crate) fn measurement_error<T: RealField + Copy, const N: usize>(v: &SVector<T, N>) -> Error {
    if v.iter().all(|x| x.is_finite()) {
        Error::MeasurementOutOfRange
    } else {
        Error::NonFiniteMeasurement
    }
}

/// Which error an input outside its range gets.
#[cold]
pub(crate) fn input_error<T: RealField + Copy, const N: usize>(v: &SVector<T, N>) -> Error {
    if v.iter().all(|x| x.is_finite()) {
        Error::InputOutOfRange
    } else {
        Error::NonFiniteInput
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
    /// The checks of `reset_at_rest` (`estimate = None`) and `reset_to`.
    pub(crate) fn check_reset<const N: usize>(
        &self,
        measurement: &SVector<T, N>,
        estimate: Option<&crate::Estimate<T, N>>,
    ) -> Result<(), Error> {
        if !within(measurement, self.measurement) {
            return Err(measurement_error(measurement));
        }
        match estimate {
            Some(e)
                if !(within(&e.rate, self.rate) && within(&e.disturbance, self.acceleration)) =>
            {
                Err(Error::EstimateOutOfRange)
            }
            _ => Ok(()),
        }
    }

    /// The check of `observe`.
    #[inline]
    pub(crate) fn check_measurement<const N: usize>(
        &self,
        measurement: &SVector<T, N>,
    ) -> Result<(), Error> {
        if within(measurement, self.measurement) {
            Ok(())
        } else {
            Err(measurement_error(measurement))
        }
    }

    /// The check of `propagate`.
    #[inline]
    pub(crate) fn check_input<const N: usize>(&self, applied: &SVector<T, N>) -> Result<(), Error> {
        if within(applied, self.input) {
            Ok(())
        } else {
            Err(input_error(applied))
        }
    }

    /// The check of `set_known_acceleration` and `propagate_acceleration`.
    #[inline]
    pub(crate) fn check_acceleration<const N: usize>(
        &self,
        acceleration: &SVector<T, N>,
    ) -> Result<(), Error> {
        if within(acceleration, self.acceleration) {
            Ok(())
        } else {
            Err(input_error(acceleration))
        }
    }
}

/// Every number an observer keeps as state, for the tests that inspect them all.
#[cfg(test)]
pub(crate) trait StateWords<T> {
    /// Calls `visit` on every state word (not the coefficients).
    fn state_words(&self, visit: &mut dyn FnMut(T));
}

#[cfg(test)]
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

#[cfg(test)]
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
/// would run many times slower (`flush_threshold`).
#[cfg(test)]
mod constant_measurement {
    use super::StateWords;
    use crate::{
        CascadedEhgo, CascadedEhgoParams, FilteredCascadedEhgo, FilteredCascadedEhgoParams,
        InputGain, LowPowerEhgo, LowPowerEhgoParams, Observer, StandardEhgo, StandardEhgoParams,
    };
    use nalgebra::{SVector, Vector3};

    /// Enough ticks for the slowest decay here (`1 − β2 = e^−0.02` per tick) to cross the
    /// whole `f64` range, subnormals included (`e^−745` is below the smallest subnormal).
    const TICKS: usize = 40_000;

    /// Flies `observer` on a constant `y` and `u`; counts the state words for which
    /// `acceptable` fails, over every tick.
    fn fly<T, O>(
        mut observer: O,
        (start, y, u): (Vector3<T>, Vector3<T>, Vector3<T>),
        acceptable: fn(T) -> bool,
    ) -> usize
    where
        T: nalgebra::RealField + Copy,
        O: Observer<Measurement = Vector3<T>, Input = Vector3<T>> + StateWords<T>,
        O::Error: core::fmt::Debug,
    {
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
                assert!(is_normal_or_zero(super::flush_threshold::<$t>()));
                let (h, eps) = (1e-3, 0.05);
                let mass = InputGain::NominalMass([2.7; 3]);
                let start = Vector3::<$t>::new(0.4, -1.0, 79.0);
                let y = Vector3::<$t>::new(0.5, -1.25, 80.0);
                for u in [SVector::zeros(), Vector3::<$t>::new(1.0, -2.0, 0.0)] {
                    let cascaded =
                        CascadedEhgoParams::<3>::uniform(4.0, 1.0, eps, h).with_input_gain(mass);
                    let counts = [
                        fly(
                            CascadedEhgo::<$t, 3>::new(&cascaded).unwrap(),
                            (start, y, u),
                            is_normal_or_zero,
                        ),
                        fly(
                            FilteredCascadedEhgo::<$t, 3>::new(&FilteredCascadedEhgoParams::new(
                                cascaded,
                                eps / 4.0,
                            ))
                            .unwrap(),
                            (start, y, u),
                            is_normal_or_zero,
                        ),
                        fly(
                            StandardEhgo::<$t, 3>::new(
                                &StandardEhgoParams::binomial(eps, h).with_input_gain(mass),
                            )
                            .unwrap(),
                            (start, y, u),
                            is_normal_or_zero,
                        ),
                        fly(
                            StandardEhgo::<$t, 3>::new(
                                &StandardEhgoParams::binomial(eps, h)
                                    .with_input_gain(mass)
                                    .with_filtered_estimate(),
                            )
                            .unwrap(),
                            (start, y, u),
                            is_normal_or_zero,
                        ),
                        fly(
                            LowPowerEhgo::<$t, 3>::new(
                                &LowPowerEhgoParams::binomial(eps, h).with_input_gain(mass),
                            )
                            .unwrap(),
                            (start, y, u),
                            is_normal_or_zero,
                        ),
                    ];
                    assert_eq!(counts, [0; 5], "subnormal state words (u = {u:?})");
                }
            }
        };
    }

    constant_measurement_stays_normal!(f32_state_words_stay_normal_or_zero, f32);
    constant_measurement_stays_normal!(f64_state_words_stay_normal_or_zero, f64);
}
