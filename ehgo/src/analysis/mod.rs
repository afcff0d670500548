//! Design by the numbers: what each observer does to noise and to a disturbance, computed
//! exactly from the coefficients the observer itself uses.
//!
//! Every observer in this crate is, per channel, a linear time-invariant discrete system
//! driven by the measurement `y` and the known acceleration `ν`. [`ChannelModel`] is that
//! system, built in `f64` by the same code that builds the observer's coefficients. From it:
//!
//! - [`ChannelModel::from_measurement`], [`ChannelModel::from_known_input`]: the exact
//!   discrete transfer functions (polynomials in `z⁻¹`) from `y` and from `ν` to `x̂2`, `x̂3`;
//! - [`ChannelModel::noise_gain`]: the white-noise RMS gain, `RMS(x̂)/σ(n)` for white
//!   measurement noise, exact from a discrete Lyapunov equation (no truncated sum);
//! - [`ChannelModel::tracking`]: the transfer from the true quantity to its estimate on the
//!   exact sampled plant (`x3 → x̂3`, `x2 → x̂2`), with its [`magnitude`](TransferFunction::magnitude)
//!   at a frequency and its −3 dB [`bandwidth`](ChannelModel::bandwidth);
//! - [`ChannelModel::disturbance_step`]: rise time to 63 % and peak of `x̂3` after a unit step
//!   of `x3`;
//! - [`ChannelModel::ramp_error`]: the steady error of `x̂3` per unit slope of a disturbance
//!   ramp (and of `x̂2` per unit constant acceleration);
//! - [`optimal_epsilon`]: the `ε` that minimises the predicted `x̂3` error (bias + noise) for a
//!   stated measurement noise and disturbance rate.
//!
//! ```
//! use ehgo::analysis::{ChannelModel, Quantity};
//! use ehgo::{CascadedEhgoParams, StandardEhgoParams};
//!
//! // The mission's attitude loop: 500 Hz, ε = 1/36 s, cascaded l = (2, 1).
//! let (h, eps) = (2e-3, 1.0 / 36.0);
//! let cascaded = ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(2.0, 1.0, eps, h), 0)?;
//! let standard = ChannelModel::standard(&StandardEhgoParams::<1>::binomial(eps, h), 0)?;
//! for (name, model) in [("cascaded", cascaded), ("standard", standard)] {
//!     let step = model.disturbance_step()?;
//!     println!(
//!         "{name}: x̂3 noise gain {:.0}, bandwidth {:.1} rad/s, 63 % rise {:.1} ms",
//!         model.noise_gain(Quantity::Disturbance)?,
//!         model.bandwidth(Quantity::Disturbance)?.unwrap_or(f64::NAN),
//!         1e3 * step.rise_time,
//!     );
//! }
//! // The trade-off in one line: the cascade is faster and noisier.
//! assert!(cascaded.noise_gain(Quantity::Disturbance)? > 5.0 * standard.noise_gain(Quantity::Disturbance)?);
//! assert!(cascaded.disturbance_step()?.rise_time < standard.disturbance_step()?.rise_time);
//! # Ok::<(), ehgo::Error>(())
//! ```
//!
//! Conventions: frequencies are in rad/s, times in s, the noise is white with standard
//! deviation `σ` per sample (a one-sided density `n_d` \[unit/√Hz\] sampled at `1/h` gives
//! `σ = n_d/√(2h)`, see [`Noise`]). The tracking transfers assume `ν = 0`, the plant at
//! rest and the observer reset at rest (zero initial state), which is what a disturbance step
//! on a hovering vehicle looks like to the observer.
//!
//! Accuracy: the transfer functions' coefficients are expanded polynomials, whose sums cancel
//! near `z = 1` when the poles there are multiple (`Σd_k = ∏(1 − p_i)`: at a quadruple pole
//! 0.98 the DC gain lost 1e-9, at 0.999 every digit but four). The evaluations do not use
//! them: [`dc_gain`](TransferFunction::dc_gain), [`response`](TransferFunction::response),
//! [`ramp_error`](ChannelModel::ramp_error) and
//! [`disturbance_step`](ChannelModel::disturbance_step) solve the state-space model (the
//! tracking transfers on a realization with the observer's poles only), which is accurate to
//! rounding at every frequency: the tests check them against factored closed forms to 1e-12
//! down to `h/ε = 2e-4`. [`filter`](TransferFunction::filter) and
//! [`impulse_response`](TransferFunction::impulse_response) run the polynomials' difference
//! equation and keep their rounding (fine for `h/ε ≳ 0.05`). The noise gain comes from the
//! state-space model too.

use nalgebra::{SMatrix, SVector};
use num_traits::Float;

use crate::{CascadedEhgoParams, Error, StandardEhgoParams};

mod epsilon;
mod models;
#[cfg(test)]
mod tests;
mod transfer;

pub use epsilon::{EpsilonChoice, Noise, optimal_epsilon};
pub use transfer::TransferFunction;
use transfer::{Realization, deflate_unit_root, multiply};

use models::cascaded_model;

/// The largest number of states per channel a [`ChannelModel`] holds.
pub const MAX_STATES: usize = 6;
/// Coefficient slots of a [`TransferFunction`] (degree ≤ `MAX_STATES + 2` in `z⁻¹`).
const SLOTS: usize = MAX_STATES + 3;
/// The coefficients of a multiplicand of `multiply` that can be non-zero: `i + j < SLOTS` for
/// every `j < 3`. A literal checked below (an expression here would be a mutation target
/// whose equivalent variants no test could kill).
const MULTIPLICAND_SLOTS: usize = 7;
const _: () = assert!(MULTIPLICAND_SLOTS + 2 == SLOTS);

pub(crate) type StateMatrix = SMatrix<f64, MAX_STATES, MAX_STATES>;
pub(crate) type StateColumn = SVector<f64, MAX_STATES>;
type Matrix = StateMatrix;
type Column = StateColumn;

/// Which estimate of a channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// `x̂2`, the rate of the measured output.
    Rate,
    /// `x̂3`, the lumped disturbance.
    Disturbance,
}

impl Quantity {
    fn index(self) -> usize {
        match self {
            Quantity::Rate => 0,
            Quantity::Disturbance => 1,
        }
    }
}

/// The response of `x̂3` to a unit step of the disturbance `x3` (plant and observer at rest,
/// `ν = 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepResponse {
    /// The first sample time at which `x̂3` reaches 63 % (`1 − e⁻¹`) of its final value \[s\].
    pub rise_time: f64,
    /// The largest `x̂3` (1 = no overshoot).
    pub peak: f64,
    /// When the peak occurs \[s\]. Meaningful for a response that overshoots; one that
    /// approaches its final value from below has its largest value in the settled tail,
    /// where samples differ from the final value only by rounding, and so does this time.
    pub peak_time: f64,
    /// The final value (1 for an unbiased observer).
    pub final_value: f64,
}

/// One channel of an observer as an exact discrete state-space system in `f64`:
/// `s_{k+1} = A s_k + b_y y_k + b_ν ν_k`, `x̂_k = c s_k + d_y y_k` (the estimate at sample `k`
/// never depends on `ν_k`, which is applied after it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelModel {
    states: usize,
    a: Matrix,
    b_y: Column,
    b_nu: Column,
    /// Output rows for `x̂2` and `x̂3`.
    c: [Column; 2],
    d_y: [f64; 2],
    sample_period: f64,
}

/// Channel `channel`'s entry of a per-channel parameter; [`Error::ChannelOutOfRange`] when
/// there is no such channel.
pub(crate) fn channel_value<const N: usize>(
    values: &[f64; N],
    channel: usize,
) -> Result<f64, Error> {
    values
        .get(channel)
        .copied()
        .ok_or(Error::ChannelOutOfRange {
            channel,
            channels: N,
        })
}

impl ChannelModel {
    /// Channel `channel` of a [`CascadedEhgo`](crate::CascadedEhgo) built from `params`.
    ///
    /// States `(ξ1, ξ2)`: `x̂2 = g1(y − ξ1)`, `x̂3 = g2(x̂2 − ξ2)`, `ξ1 += h·x̂2`,
    /// `ξ2 += h(x̂3 + ν)`, with `g_i = β_i/h` from the observer's own discretisation.
    ///
    /// # Errors
    /// What [`CascadedEhgo::new`](crate::CascadedEhgo::new) refuses, and
    /// [`Error::ChannelOutOfRange`] when `channel ≥ N`.
    pub fn cascaded<const N: usize>(
        params: &CascadedEhgoParams<N>,
        channel: usize,
    ) -> Result<Self, Error> {
        let l1 = channel_value(&params.l1, channel)?;
        let l2 = channel_value(&params.l2, channel)?;
        let eps = channel_value(&params.epsilon, channel)?;
        let h = params.sample_period;
        let d = params.discretization;
        let (_, beta1) = d.checked_beta(l1, eps, h, "l1", channel)?;
        let (_, beta2) = d.checked_beta(l2, eps, h, "l2", channel)?;
        Ok(cascaded_model(beta1, beta2, h))
    }

    /// Channel `channel` of a [`StandardEhgo`](crate::StandardEhgo) built from `params`
    /// (predictor or filtered estimate, as `params.filtered` says).
    ///
    /// # Errors
    /// What [`discrete_gains`](crate::discrete_gains) refuses, and [`Error::ChannelOutOfRange`]
    /// when `channel ≥ N`.
    pub fn standard<const N: usize>(
        params: &StandardEhgoParams<N>,
        channel: usize,
    ) -> Result<Self, Error> {
        let eps = channel_value(&params.epsilon, channel)?;
        let h = params.sample_period;
        let [l1, l2, l3] = crate::discrete_gains(params.alpha, eps, h, params.discretization)?;
        let half_h2 = match params.discretization {
            crate::Discretization::MatchedPole => 0.5 * h * h,
            crate::Discretization::ForwardEuler => 0.0,
        };
        // x̂_{k+1} = A_d x̂_k + B_d ν_k + L(y_k − x̂1_k); the predictor's output is x̂2, x̂3.
        let a = [[1.0 - l1, h, half_h2], [-l2, 1.0, h], [-l3, 0.0, 1.0]];
        let mut c = [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let mut d_y = [0.0; 2];
        if params.filtered {
            // x̂_k|k = x̂_k|k−1 + L_f(y_k − x̂1_k|k−1), rows 2 and 3 of L_f = A_d⁻¹L.
            let lf = [l2 - h * l3, l3];
            for i in 0..2 {
                c[i][0] = -lf[i];
                d_y[i] = lf[i];
            }
        }
        let b_nu = [half_h2, h, 0.0];
        Ok(ChannelModel::from_rows(a, [l1, l2, l3], b_nu, c, d_y, h))
    }

    /// The number of states of the channel.
    #[must_use]
    pub fn states(&self) -> usize {
        self.states
    }

    /// The sampling period `h` \[s\].
    #[must_use]
    pub fn sample_period(&self) -> f64 {
        self.sample_period
    }

    /// The exact discrete transfer function from the measurement `y` to `quantity`.
    #[must_use]
    pub fn from_measurement(&self, quantity: Quantity) -> TransferFunction {
        self.transfer(&self.b_y, self.d_y[quantity.index()], quantity)
    }

    /// The exact discrete transfer function from the known acceleration `ν` to `quantity`.
    #[must_use]
    pub fn from_known_input(&self, quantity: Quantity) -> TransferFunction {
        self.transfer(&self.b_nu, 0.0, quantity)
    }

    /// `c(zI − A)⁻¹b + d` by Faddeev–LeVerrier: `det(zI − A) = Σ c_k z^{n−k}`,
    /// `adj(zI − A) = Σ_{k≥1} M_k z^{n−k}` with `M_1 = I`, `M_{k+1} = A M_k + c_k I`.
    fn transfer(&self, b: &Column, d: f64, quantity: Quantity) -> TransferFunction {
        let c = &self.c[quantity.index()];
        let mut numerator = [0.0; SLOTS];
        let mut denominator = [0.0; SLOTS];
        denominator[0] = 1.0;
        numerator[0] = d;
        let mut m = Matrix::identity();
        for k in 1..=self.states {
            let am = self.a * m;
            let ck = -am.trace() / k as f64;
            denominator[k] = ck;
            numerator[k] = c.dot(&(m * b)) + d * ck;
            m = am + Matrix::identity() * ck;
        }
        TransferFunction {
            numerator,
            denominator,
            sample_period: self.sample_period,
            realization: Some(Realization {
                a: self.a,
                b: *b,
                c: *c,
                d,
            }),
        }
    }

    /// The state-space form of [`tracking`](Self::tracking), with the observer's poles only.
    ///
    /// The sampled plant `x_p = (x1, x2)`, `x_p ← A_p x_p + B_p x3` (`A_p = [[1, h], [0, 1]]`,
    /// `B_p = (h²/2, h)`, `y = c_p x_p`, `c_p = (1, 0)`), drives the observer; with `M` the
    /// solution of `M A_p = A M + b_y c_p` (the observer's state on the plant's free motion),
    /// the deviation `e = s − M x_p` obeys `e ← A e − w x3`, `w = M B_p`, and the estimate is
    /// `x̂ = c e + (c M + d c_p) x_p`. An unbiased observer (the zeros at 1 `tracking` checks)
    /// has `c M + d c_p = 0` for `x̂3` and `(0, 1)` for `x̂2`, so
    /// - `x̂3/x3 = −c(zI − A)⁻¹w`;
    /// - `x̂2/x2`, with `x3 = (z − 1)x2/h`, is `1 − c·w/h + c(zI − A)⁻¹(I − A)w/h`.
    ///
    /// The columns of `M` are `m1 = (I − A)⁻¹b_y` and `m2 = −h(I − A)⁻¹m1`. `None` when
    /// `I − A` is singular.
    fn tracking_realization(&self, quantity: Quantity) -> Option<Realization> {
        let h = self.sample_period;
        let one_minus_a = Matrix::identity() - self.a;
        let lu = one_minus_a.lu();
        let m1 = lu.solve(&self.b_y)?;
        let m2 = lu.solve(&(m1 * -h))?;
        let w = m1 * (0.5 * h * h) + m2 * h;
        let c = self.c[quantity.index()];
        Some(match quantity {
            Quantity::Rate => Realization {
                a: self.a,
                b: one_minus_a * w / h,
                c,
                d: 1.0 - c.dot(&w) / h,
            },
            Quantity::Disturbance => Realization {
                a: self.a,
                b: -w,
                c,
                d: 0.0,
            },
        })
    }

    /// The steady-state covariance `P = A P Aᵀ + b bᵀ` of the state driven by unit white
    /// noise on `y`, solved exactly as `(I − A⊗A) vec P = vec(b bᵀ)`.
    fn noise_covariance(&self) -> Result<Matrix, Error> {
        const K: usize = MAX_STATES * MAX_STATES;
        let n = self.states;
        let mut system = SMatrix::<f64, K, K>::identity();
        let mut rhs = SVector::<f64, K>::zeros();
        for i in 0..n {
            for j in 0..n {
                let row = i * MAX_STATES + j;
                rhs[row] = self.b_y[i] * self.b_y[j];
                for p in 0..n {
                    for q in 0..n {
                        system[(row, p * MAX_STATES + q)] -= self.a[(i, p)] * self.a[(j, q)];
                    }
                }
            }
        }
        let solution = system
            .lu()
            .solve(&rhs)
            .ok_or(Error::UnstableDiscretization("noise covariance"))?;
        let p = Matrix::from_fn(|i, j| solution[i * MAX_STATES + j]);
        if p.iter().all(|v| v.is_finite()) {
            Ok(p)
        } else {
            Err(Error::NonFinite("noise covariance"))
        }
    }

    /// The white-noise RMS gain of `quantity`: its standard deviation per unit standard
    /// deviation of white noise on `y`, exactly (`√(c P cᵀ + d²)`).
    ///
    /// # Errors
    /// [`Error::UnstableDiscretization`] when the observer is not asymptotically stable (the
    /// variance is unbounded).
    pub fn noise_gain(&self, quantity: Quantity) -> Result<f64, Error> {
        if self.spectral_radius_bound_exceeded() {
            return Err(Error::UnstableDiscretization("noise covariance"));
        }
        let p = self.noise_covariance()?;
        let c = &self.c[quantity.index()];
        let d = self.d_y[quantity.index()];
        let variance = c.dot(&(p * c)) + d * d;
        if variance.is_finite() && variance >= 0.0 {
            Ok(Float::sqrt(variance))
        } else {
            Err(Error::UnstableDiscretization("noise covariance"))
        }
    }

    /// A cheap instability check: `A^(2^m)` does not shrink.
    fn spectral_radius_bound_exceeded(&self) -> bool {
        let mut power = self.a;
        for _ in 0..40 {
            power = power * power;
            let norm = power.abs().row_sum().max();
            if !norm.is_finite() || norm > 1e12 {
                return true;
            }
            if norm < 1e-3 {
                return false;
            }
        }
        false
    }

    /// The transfer from the true quantity to its estimate on the exact sampled plant
    /// (`observer-math` §6.1, `ν = 0`): `x3 → x̂3` for the disturbance, `x2 → x̂2` for the
    /// rate. Unit gain at DC for an unbiased observer.
    ///
    /// The plant `y = (h²/2)(z⁻¹ + z⁻²)/(1 − z⁻¹)²·x3` has a double pole at 1, which the
    /// observer's double zero at 1 cancels; the cancellation is done exactly on the
    /// polynomials. Its evaluations ([`dc_gain`](TransferFunction::dc_gain),
    /// [`response`](TransferFunction::response)) solve the state-space form instead, which has
    /// only the observer's poles (the plant's are removed exactly, not by cancelling
    /// polynomials).
    ///
    /// # Errors
    /// [`Error::NonFinite`] when the observer does not have the zeros at 1 that an unbiased
    /// estimate needs.
    pub fn tracking(&self, quantity: Quantity) -> Result<TransferFunction, Error> {
        let h = self.sample_period;
        let mut tf = self.from_measurement(quantity);
        let scale = tf.numerator.iter().map(|v| v.abs()).sum::<f64>();
        let (deflated, remainder) = deflate_unit_root(&tf.numerator);
        if remainder.abs() > 1e-7 * scale {
            return Err(Error::NonFinite("tracking: no zero at z = 1"));
        }
        tf.numerator = match quantity {
            // x̂2/x2 with x2 = h z⁻¹/(1 − z⁻¹)·a: H_y·(h/2)(1 + z⁻¹)/(1 − z⁻¹).
            Quantity::Rate => multiply(&deflated, [0.5 * h, 0.5 * h, 0.0]),
            Quantity::Disturbance => {
                let (twice, remainder) = deflate_unit_root(&deflated);
                if remainder.abs() > 1e-7 * scale {
                    return Err(Error::NonFinite("tracking: no double zero at z = 1"));
                }
                multiply(&twice, [0.0, 0.5 * h * h, 0.5 * h * h])
            }
        };
        tf.realization = self.tracking_realization(quantity);
        Ok(tf)
    }

    /// The −3 dB bandwidth of [`tracking`](Self::tracking) \[rad/s\]: the lowest frequency at
    /// which `|T(e^{jωh})|` falls to `1/√2` of its DC gain; `None` if it never does below
    /// the Nyquist frequency `π/h`. The scan starts at `10⁻⁶` of the Nyquist frequency: a
    /// crossing below it is reported as that frequency.
    ///
    /// # Errors
    /// As [`tracking`](Self::tracking).
    pub fn bandwidth(&self, quantity: Quantity) -> Result<Option<f64>, Error> {
        let tf = self.tracking(quantity)?;
        let target = tf.dc_gain().abs() * core::f64::consts::FRAC_1_SQRT_2;
        let nyquist = core::f64::consts::PI / self.sample_period;
        // Scan on a logarithmic grid from 1e-6 of Nyquist, then bisect the first crossing.
        let points = 2000;
        let mut low = nyquist * 1e-6;
        if tf.magnitude(low) < target {
            return Ok(Some(low));
        }
        for i in 1..=points {
            let high = nyquist * Float::powf(10.0, -6.0 * (1.0 - i as f64 / points as f64));
            if tf.magnitude(high) < target {
                let (mut lo, mut hi) = (low, high);
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if tf.magnitude(mid) < target {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return Ok(Some(0.5 * (lo + hi)));
            }
            low = high;
        }
        Ok(None)
    }

    /// The response of `x̂3` to a unit step of `x3` (`ν = 0`, everything at rest before).
    ///
    /// Run sample by sample on the state-space form of the tracking transfer function, as the
    /// deviation `δ_k = e_k − e*` from the steady state `e* = (I − A)⁻¹b` (`δ ← Aδ`, from
    /// `δ_0 = −e*`), so that `x̂3_k = final + c·δ_k` approaches the final value with a rounding
    /// error relative to the remaining deviation, without a floor. It stops once the response
    /// has rounded to exactly its final value for more samples than the transfer function has
    /// coefficients (the deviation is then below the final value's rounding, in every state the
    /// output sees), at most 10⁷ samples. A response that approaches from below never exceeds
    /// its final value: its peak is the final value.
    ///
    /// # Errors
    /// As [`tracking`](Self::tracking), and [`Error::UnstableDiscretization`] for a pole at
    /// `z = 1` (or a non-finite response).
    pub fn disturbance_step(&self) -> Result<StepResponse, Error> {
        self.tracking(Quantity::Disturbance)?;
        let realization = self
            .tracking_realization(Quantity::Disturbance)
            .ok_or(Error::UnstableDiscretization("step response"))?;
        let steady = realization
            .solve_at_one(&realization.b)
            .ok_or(Error::UnstableDiscretization("step response"))?;
        let final_value = realization.c.dot(&steady) + realization.d;
        let mut deviation = -steady;
        let h = self.sample_period;
        let (mut peak, mut peak_k, mut rise_k) = (f64::NEG_INFINITY, 0usize, None);
        let mut settled = 0usize;
        let threshold = (1.0 - Float::exp(-1.0)) * final_value;
        for k in 0..10_000_000usize {
            let out = final_value + realization.c.dot(&deviation);
            if !out.is_finite() {
                return Err(Error::UnstableDiscretization("step response"));
            }
            if out > peak {
                peak = out;
                peak_k = k;
            }
            if rise_k.is_none() && out >= threshold {
                rise_k = Some(k);
            }
            // The settle band is the output's own rounding: the sample is the final value.
            if out == final_value {
                settled += 1;
                if settled > SLOTS {
                    break;
                }
            } else {
                settled = 0;
            }
            deviation = realization.a * deviation;
        }
        Ok(StepResponse {
            rise_time: rise_k.map_or(f64::INFINITY, |k| k as f64 * h),
            peak,
            peak_time: peak_k as f64 * h,
            final_value,
        })
    }

    /// The steady error of `quantity` per unit of the signal that keeps it finite, from the
    /// final-value theorem on the tracking transfer function `T`:
    /// - [`Quantity::Disturbance`]: `x3 − x̂3 → c·ramp_error` for a disturbance ramp
    ///   `x3 = c·t` (`ν = 0`);
    /// - [`Quantity::Rate`]: `x2 − x̂2 → a·ramp_error` for a constant acceleration `a`.
    ///
    /// Both are `h·R(1)/D(1)` with `1 − T = (1 − z⁻¹)R/D`, i.e. `−h·dT/dz` at `z = 1`
    /// (`T(1) = 1`), computed on the state-space form `T = c(zI − A)⁻¹b + d` of the tracking
    /// transfer function as `h·c(I − A)⁻²b` (two solves; the polynomials' sums cancel when the
    /// poles are near 1). Cascaded EHGO: `C3x + C2 = h/β2 + h(1/β1 − 1/2)` and `C2`
    /// (`observer-math` §6.2).
    ///
    /// # Errors
    /// As [`tracking`](Self::tracking), and [`Error::NonFinite`] for a biased estimate.
    pub fn ramp_error(&self, quantity: Quantity) -> Result<f64, Error> {
        let tf = self.tracking(quantity)?;
        let mut difference = [0.0; SLOTS];
        for (k, d) in difference.iter_mut().enumerate() {
            *d = tf.denominator[k] - tf.numerator[k];
        }
        let scale = tf.denominator.iter().map(|v| v.abs()).sum::<f64>();
        let (_, remainder) = deflate_unit_root(&difference);
        if remainder.abs() > 1e-7 * scale {
            return Err(Error::NonFinite("ramp error: biased estimate"));
        }
        let value = tf
            .realization
            .and_then(|r| {
                let lu = (Matrix::identity() - r.a).lu();
                lu.solve(&r.b)
                    .and_then(|x| lu.solve(&x))
                    .map(|y| r.c.dot(&y))
            })
            .map_or(f64::NAN, |v| self.sample_period * v);
        if value.is_finite() {
            Ok(value)
        } else {
            Err(Error::NonFinite("ramp error"))
        }
    }
}
