//! The interface both extended high-gain observers implement.

use nalgebra::{RealField, SMatrix, SVector};

use crate::Error;
use crate::discretization::{finite, positive, to_scalar};
use crate::inertia::{NominalInertia, well_conditioned_inverse};

/// A sampled-data state observer, driven the way a real control loop runs:
///
/// ```text
/// every tick k:  estimate = observer.observe(y_k)?     // correct with the new measurement
///                u_k      = control(y_k, estimate)     // compute and apply the command
///                observer.propagate(applied u_k)?      // advance over [t_k, t_{k+1})
/// ```
///
/// The two calls are robust to a loop's irregularities, so that getting them "wrong" still
/// means something: observing twice before propagating replaces the first measurement of
/// that instant; propagating without observing (a dropped or rejected sample) coasts on the
/// model. A failed call changes nothing, so an observer keeps working with the next good
/// sample. Always propagate with the input that was **actually applied** (after any
/// saturation or clipping downstream), not the one requested.
pub trait Observer {
    /// What is measured at each sample.
    type Measurement: Copy;
    /// The applied input the observer is told about.
    type Input: Copy;
    /// What the observer estimates.
    type Estimate: Copy;
    /// What can go wrong in one call.
    type Error;

    /// Takes the measurement of the current sample and returns the estimate at this sample.
    /// A filter form (the cascaded EHGO) uses the measurement in that estimate; a one-step
    /// predictor form (the standard EHGO's discrete design) returns the estimate predicted
    /// from the earlier samples and uses this measurement in the next propagation.
    ///
    /// # Errors
    /// A non-finite measurement, or one beyond the observer's stated range, is refused and the
    /// state is unchanged (this crate's observers:
    /// [`Error::NonFiniteMeasurement`](crate::Error::NonFiniteMeasurement),
    /// [`Error::MeasurementOutOfRange`](crate::Error::MeasurementOutOfRange) beyond
    /// [`ChannelObserver::input_range`]).
    fn observe(&mut self, measurement: &Self::Measurement) -> Result<Self::Estimate, Self::Error>;

    /// Advances one sampling period with the input that was applied over it.
    ///
    /// # Errors
    /// A non-finite input, or one beyond the observer's stated range, is refused and the state is
    /// unchanged (this crate's observers: [`Error::NonFiniteInput`](crate::Error::NonFiniteInput),
    /// [`Error::InputOutOfRange`](crate::Error::InputOutOfRange)).
    fn propagate(&mut self, applied: &Self::Input) -> Result<(), Self::Error>;

    /// The estimate of the last observed (or coasted) sample, without changing anything.
    fn estimate(&self) -> Self::Estimate;

    /// Restarts at rest on `measurement`: zero rates, zero disturbance, no peaking.
    ///
    /// # Errors
    /// A non-finite or out-of-range measurement is refused and the state is unchanged, as in
    /// [`observe`](Observer::observe).
    fn reset_at_rest(&mut self, measurement: &Self::Measurement) -> Result<(), Self::Error>;

    /// Advances one sample with the known acceleration `ν` given directly, bypassing the
    /// input gain and `κ` (for `ν = M0⁻¹u` computed outside, or a model that is not `b0·u`).
    /// What [`propagate`](Observer::propagate) does with `ν = b0·u + κ`.
    ///
    /// ```
    /// use ehgo::{CascadedEhgo, CascadedEhgoParams, Observer};
    /// use nalgebra::Vector1;
    ///
    /// // Generic code can feed ν to any observer.
    /// fn hover<O: Observer<Input = Vector1<f64>>>(o: &mut O, nu: f64) -> Result<(), O::Error> {
    ///     o.propagate_acceleration(&Vector1::new(nu))
    /// }
    /// let mut o = CascadedEhgo::<f64, 1>::new(&CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3))?;
    /// o.reset_at_rest(&Vector1::new(0.0))?;
    /// hover(&mut o, -9.81)?;
    /// # Ok::<(), ehgo::Error>(())
    /// ```
    ///
    /// # Errors
    /// A non-finite or out-of-range `nu` is refused and the state is unchanged; an observer
    /// whose state became unusable restarts and says so.
    fn propagate_acceleration(&mut self, nu: &Self::Input) -> Result<(), Self::Error>;

    /// Sets the known acceleration `κ` added to the model's input every propagation (gravity
    /// on a vertical channel, `−a_d` for a reference acceleration). A controller that cancels
    /// `κ` in its law should set the same value here, so that the disturbance estimate
    /// excludes it.
    ///
    /// # Errors
    /// A non-finite `kappa`, or one beyond the observer's stated range, is refused and the previous
    /// value kept (this crate's observers: [`Error::NonFiniteInput`](crate::Error::NonFiniteInput),
    /// [`Error::InputOutOfRange`](crate::Error::InputOutOfRange) beyond
    /// `input_range().acceleration`).
    fn set_known_acceleration(&mut self, kappa: &Self::Input) -> Result<(), Self::Error>;

    /// Restarts so that observing `measurement` returns `estimate`.
    ///
    /// # Errors
    /// Non-finite or out-of-range values are refused and the state is unchanged (this crate's
    /// observers: also [`Error::EstimateOutOfRange`](crate::Error::EstimateOutOfRange) for the
    /// estimate).
    fn reset_to(
        &mut self,
        measurement: &Self::Measurement,
        estimate: &Self::Estimate,
    ) -> Result<(), Self::Error>;
}

/// An [`Observer`] of `N` channels of `x1' = x2`, `x2' = x3 + ν` (every observer of this
/// crate): the one bound generic code needs, with what such an observer accepts and how
/// often it restarted itself.
///
/// ```
/// use ehgo::{CascadedEhgo, CascadedEhgoParams, ChannelObserver, StandardEhgo, StandardEhgoParams};
/// use nalgebra::SVector;
///
/// // One function for every observer: refuse what it would refuse, before asking it.
/// fn accepts<O: ChannelObserver<f64, N>, const N: usize>(o: &O, y: &SVector<f64, N>) -> bool {
///     let limit = o.input_range().measurement;
///     y.iter().all(|v| v.abs() <= limit)
/// }
/// let cascaded = CascadedEhgo::<f64, 1>::new(&CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3))?;
/// let standard = StandardEhgo::<f64, 1>::new(&StandardEhgoParams::binomial(0.02, 1e-3))?;
/// assert!(accepts(&cascaded, &SVector::from([0.5])));
/// assert!(!accepts(&standard, &SVector::from([f64::NAN])));
/// assert_eq!(cascaded.restarts(), 0);
/// # Ok::<(), ehgo::Error>(())
/// ```
pub trait ChannelObserver<T: RealField + Copy, const N: usize>:
    Observer<
        Measurement = SVector<T, N>,
        Input = SVector<T, N>,
        Estimate = Estimate<T, N>,
        Error = Error,
    >
{
    /// The magnitudes the observer accepts (see [`InputRange`](crate::InputRange)); a value
    /// beyond them is refused like a NaN, with the state unchanged.
    fn input_range(&self) -> crate::InputRange<T>;

    /// `true` when every number in the state is finite: always, since every update that
    /// would leave a non-finite number is refused or restarts; for tests and health monitors.
    fn is_finite(&self) -> bool;

    /// How many times the observer has restarted itself at rest (wrapping at `u32::MAX`)
    /// because its state had become unusable: an in-range measurement or input that the
    /// state could not take without overflowing. Such a call succeeds (it returns the
    /// estimate at rest, zero rate and disturbance), and this count tells that the estimate
    /// jumped, as PX4's estimator reset counters do. Resets asked for by the caller
    /// (`reset_at_rest`, `reset_to`) and the start on the first measurement do not count.
    fn restarts(&self) -> u32;
}

/// The estimate of an extended high-gain observer of a relative-degree-two plant
/// `x1' = x2`, `x2' = x3 + ν`, per channel.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate<T: RealField + Copy, const N: usize> {
    /// `x̂2`: the rate of the measured output (a velocity, or an angular rate) \[unit/s\].
    pub rate: SVector<T, N>,
    /// `x̂3`: the lumped disturbance, everything in `x2'` that the known input `ν` does not
    /// explain \[unit/s²\].
    pub disturbance: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> Estimate<T, N> {
    /// Zero rate, zero disturbance.
    #[must_use]
    pub fn zero() -> Self {
        Estimate {
            rate: SVector::zeros(),
            disturbance: SVector::zeros(),
        }
    }

    pub(crate) fn all_finite(&self) -> bool {
        self.rate
            .iter()
            .chain(self.disturbance.iter())
            .all(|v| v.is_finite())
    }
}

/// How the applied input `u` becomes the known acceleration `ν = b0·u` the observer's
/// model predicts (`observer-math` §3.6), given in `f64` and converted once.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InputGain<const N: usize> {
    /// The input already is an acceleration: `ν = u`.
    Acceleration,
    /// A nominal mass per channel: `ν_i = u_i/m0_i` (the position loop, `u` a force).
    NominalMass(#[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays"))] [f64; N]),
    /// A signed gain per channel: `ν_i = b0_i·u_i`, `b0_i ≠ 0`. Use a negative gain when the
    /// measured output is defined with the opposite sign to the input.
    PerChannel(#[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays"))] [f64; N]),
    /// A nominal inertia matrix (row-major): `ν = M0⁻¹u` (the attitude loop, `u` a torque).
    /// Inverted once, in `f64`, at construction.
    InverseOf(
        #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays::matrix"))] [[f64; N]; N],
    ),
    /// A matrix applied as given (row-major): `ν = G·u`, for `G = M0⁻¹` computed elsewhere.
    Matrix(
        #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays::matrix"))] [[f64; N]; N],
    ),
}

/// [`InputGain`] converted to the observer's scalar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum InputMap<T: RealField + Copy, const N: usize> {
    Identity,
    Diagonal(SVector<T, N>),
    Full(SMatrix<T, N, N>),
}

impl<const N: usize> InputGain<N> {
    /// The map in `T` and its `∞`-norm `max_i Σ_j |G_ij|` (in `f64`), from which the range
    /// of the applied input is derived.
    pub(crate) fn converted<T: RealField + Copy>(self) -> Result<(InputMap<T, N>, f64), Error> {
        match self {
            InputGain::Acceleration => Ok((InputMap::Identity, 1.0)),
            InputGain::NominalMass(m0) => {
                let mut gains = SVector::<T, N>::zeros();
                let mut norm = 0.0_f64;
                for (g, &m) in gains.iter_mut().zip(m0.iter()) {
                    let b = 1.0 / positive(m, "m0")?;
                    *g = to_scalar(b, "m0", true)?;
                    norm = norm.max(b);
                }
                Ok((InputMap::Diagonal(gains), norm))
            }
            InputGain::PerChannel(b0) => {
                let mut gains = SVector::<T, N>::zeros();
                let mut norm = 0.0_f64;
                for (g, &b) in gains.iter_mut().zip(b0.iter()) {
                    if finite(b, "b0")? == 0.0 {
                        return Err(Error::Zero("b0"));
                    }
                    *g = to_scalar(b, "b0", true)?;
                    norm = norm.max(b.abs());
                }
                Ok((InputMap::Diagonal(gains), norm))
            }
            InputGain::InverseOf(rows) => {
                let m0 = NominalInertia::new(&rows)?;
                full_map(&m0.inverse(), "M0")
            }
            // The same refusal as `PerChannel(0)`: a singular (or numerically singular)
            // input gain makes some input invisible to the observer.
            InputGain::Matrix(rows) => {
                let g = matrix_from_rows(&rows, "input_gain")?;
                well_conditioned_inverse(&g, "input_gain")?;
                full_map(&g, "input_gain")
            }
        }
    }
}

/// A full map in `T`, checked invertible **in `T`** too (entries that underflow in `f32` can
/// make it singular), with its `∞`-norm.
fn full_map<T: RealField + Copy, const N: usize>(
    m: &SMatrix<f64, N, N>,
    name: &'static str,
) -> Result<(InputMap<T, N>, f64), Error> {
    let converted = matrix_to_scalar::<T, N>(m, name)?;
    if converted.try_inverse().is_none() {
        return Err(Error::Singular(name));
    }
    // `column_sum` adds the columns: its entries are the row sums, so this is `‖m‖∞`.
    let norm = m.abs().column_sum().max();
    if !norm.is_finite() {
        return Err(Error::NonFinite(name));
    }
    Ok((InputMap::Full(converted), norm))
}

fn matrix_to_scalar<T: RealField + Copy, const N: usize>(
    m: &SMatrix<f64, N, N>,
    name: &'static str,
) -> Result<SMatrix<T, N, N>, Error> {
    let mut out = SMatrix::<T, N, N>::zeros();
    for (o, &v) in out.iter_mut().zip(m.iter()) {
        *o = to_scalar(v, name, false)?;
    }
    Ok(out)
}

fn matrix_from_rows<const N: usize>(
    rows: &[[f64; N]; N],
    name: &'static str,
) -> Result<SMatrix<f64, N, N>, Error> {
    let mut m = SMatrix::<f64, N, N>::zeros();
    for (i, row) in rows.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            m[(i, j)] = finite(v, name)?;
        }
    }
    Ok(m)
}

impl<T: RealField + Copy, const N: usize> InputMap<T, N> {
    #[inline]
    pub(crate) fn apply(&self, input: &SVector<T, N>) -> SVector<T, N> {
        match self {
            InputMap::Identity => *input,
            InputMap::Diagonal(gains) => gains.component_mul(input),
            InputMap::Full(matrix) => matrix * input,
        }
    }
}

/// The setters every observer's parameters share, for use inside their `impl`: the input
/// gain always, the discretisation where the observer offers a choice.
macro_rules! params_setters {
    (input_gain) => {
        /// The same parameters with another input gain.
        #[must_use]
        pub fn with_input_gain(mut self, input_gain: crate::InputGain<N>) -> Self {
            self.input_gain = input_gain;
            self
        }
    };
    (input_gain, discretization) => {
        crate::observer::params_setters!(input_gain);

        /// The same parameters with another discretisation.
        #[must_use]
        pub fn with_discretization(mut self, discretization: crate::Discretization) -> Self {
            self.discretization = discretization;
            self
        }
    };
}

pub(crate) use params_setters;
