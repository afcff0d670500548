//! The paper's saturated, feedback-linearising control law on observer estimates.

use ehgo::Estimate;
use nalgebra::{RealField, SMatrix, SVector, convert};

use crate::checks::{self, divisor, invertible, positive, scalar};
use crate::controller::{ControlOutput, Reference, Status};
use crate::error::Error;
use crate::saturation::{Saturation, SmoothSat};

/// See [`SaturatedLaw::estimate_limit`].
pub const ESTIMATE_LIMIT_FACTOR: f64 = 1e4;

/// The nominal input gain of a loop: what turns a desired acceleration into an input.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NominalGain<const N: usize> {
    /// A nominal mass per channel, `m0_i` \[kg\] (position loop: `u_i = m0_i·a_i`).
    Mass(#[cfg_attr(feature = "serde", serde(with = "ehgo::serde_arrays"))] [f64; N]),
    /// A nominal inertia matrix `M0`, row-major \[kg·m²\] (attitude loop: `u = M0·a`).
    /// Must be non-singular; the observer of the same loop uses
    /// `ehgo::InputGain::InverseOf` with the same rows.
    Inertia(
        #[cfg_attr(feature = "serde", serde(with = "ehgo::serde_arrays::matrix"))] [[f64; N]; N],
    ),
}

/// Parameters of a [`SaturatedLaw`], in `f64`.
///
/// Gains follow the convention most users expect: **positive** `kp`, `kd`, the error is
/// *measured − reference*, and the law pushes against it. The paper writes
/// `u = B·sat(m0(K x̂ − x̂3)/B)` with `K = [k1, k2]` and requires `E = [[0, 1], [k1, k2]]`
/// Hurwitz, i.e. `k1 < 0`, `k2 < 0` (`observer-math` §3.5 #8). The mapping is
/// `k1 = −kp`, `k2 = −kd`, and `E` Hurwitz ⇔ `s² + kd·s + kp` Hurwitz ⇔ `kp > 0`, `kd > 0`,
/// which the constructor checks ([`from_paper_gains`](Self::from_paper_gains) takes the
/// paper's signs).
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawParams<const N: usize> {
    /// Position gain `kp` per channel \[1/s²\] (`= −k1`), `> 0`.
    #[cfg_attr(feature = "serde", serde(with = "ehgo::serde_arrays"))]
    pub kp: [f64; N],
    /// Rate gain `kd` per channel \[1/s\] (`= −k2`), `> 0`.
    #[cfg_attr(feature = "serde", serde(with = "ehgo::serde_arrays"))]
    pub kd: [f64; N],
    /// Saturation level `B` per channel \[N\] or \[N·m\], `> 0`: `|u_i| ≤ B_i·(1 + h_s)`.
    /// Must exceed `max|m0(kp e + kd ė + x3)|` over the operating set, hover thrust included
    /// on a vertical channel (`observer-math` §3.5 #13); see [`tuning`](crate::tuning).
    #[cfg_attr(feature = "serde", serde(with = "ehgo::serde_arrays"))]
    pub bound: [f64; N],
    /// The nominal input gain.
    pub nominal_gain: NominalGain<N>,
    /// Add the reference acceleration as feed-forward (default `true`).
    pub feed_forward: bool,
    /// A known acceleration `κ` per channel \[m/s²\], cancelled by the law (for example
    /// `−g` on a vertical channel); default zero. The observer must use the same `κ` so that
    /// its `x̂3` excludes it (a mismatch `δκ` leaves a steady offset `δκ/kp`):
    /// [`OutputFeedbackLoop::new`](crate::OutputFeedbackLoop::new) sets it for you.
    #[cfg_attr(feature = "serde", serde(with = "ehgo::serde_arrays"))]
    pub known_acceleration: [f64; N],
}

impl<const N: usize> LawParams<N> {
    /// The same gains, bound and nominal mass on every channel, feed-forward on, no known
    /// acceleration.
    #[must_use]
    pub fn uniform(kp: f64, kd: f64, bound: f64, m0: f64) -> Self {
        LawParams {
            kp: [kp; N],
            kd: [kd; N],
            bound: [bound; N],
            nominal_gain: NominalGain::Mass([m0; N]),
            feed_forward: true,
            known_acceleration: [0.0; N],
        }
    }

    /// From the paper's gains `K = [k1, k2]` (`k1 < 0`, `k2 < 0`): `kp = −k1`, `kd = −k2`.
    #[must_use]
    pub fn from_paper_gains(k1: f64, k2: f64, bound: f64, m0: f64) -> Self {
        Self::uniform(-k1, -k2, bound, m0)
    }

    /// The reference closed-loop test setup of `observer-math` §6.5 \[peer\]:
    /// `K = (−6, −5)` (`kp = 6`, `kd = 5`), `B = 6`, `m0 = 1`. Use with
    /// [`SmoothSat::closed_loop_test`] (`h_s = 0.5`).
    #[must_use]
    pub fn closed_loop_test() -> Self {
        Self::uniform(6.0, 5.0, 6.0, 1.0)
    }

    /// The paper's `K = [k1, k2] = [−kp, −kd]` per channel.
    #[must_use]
    pub fn paper_gains(&self) -> ([f64; N], [f64; N]) {
        (self.kp.map(|k| -k), self.kd.map(|k| -k))
    }

    /// The same parameters with another nominal gain.
    #[must_use]
    pub fn with_nominal_gain(mut self, nominal_gain: NominalGain<N>) -> Self {
        self.nominal_gain = nominal_gain;
        self
    }

    /// The same parameters with a known acceleration `κ`.
    #[must_use]
    pub fn with_known_acceleration(mut self, kappa: [f64; N]) -> Self {
        self.known_acceleration = kappa;
        self
    }

    /// The same parameters with feed-forward switched on or off.
    #[must_use]
    pub fn with_feed_forward(mut self, on: bool) -> Self {
        self.feed_forward = on;
        self
    }
}

/// How a desired acceleration becomes the saturation's argument, `B` folded in.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Scale<T: RealField + Copy, const N: usize> {
    /// `m0_i/B_i`.
    Diagonal(SVector<T, N>),
    /// `diag(1/B)·M0`.
    Full(SMatrix<T, N, N>),
}

/// The saturated law of the paper, per channel (`observer-math` §3.1, §3.6):
///
/// ```text
/// a_c = −kp ⊙ (y − r) − kd ⊙ (x̂2 − ṙ) + r̈ − x̂3 − κ          desired acceleration
/// u   = B ⊙ sat( M0·a_c ⊘ B )                                   (M0 = diag(m0) or the inertia)
/// ```
///
/// The `kp` term uses the **measured** `y`, not the observer's `ξ1` (`observer-math` §3.5 #7:
/// `ξ1` lags by `τ1·velocity` and would turn `kd` into `kd + kp·τ1`). `M0/B` is folded into
/// one precomputed scale. With [`SmoothSat`] the command obeys `|u_i| ≤ B_i(1 + h_s)`
/// whatever the estimate does (peaking included), and NaN in the argument gives 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SaturatedLaw<T: RealField + Copy, const N: usize, S = SmoothSat<T>> {
    kp: SVector<T, N>,
    kd: SVector<T, N>,
    bound: SVector<T, N>,
    scale: Scale<T, N>,
    feed_forward: T,
    known_acceleration: SVector<T, N>,
    /// The stated range of every input component (see [`SaturatedLaw::input_limit`]).
    input_limit: T,
    /// Per channel, `ESTIMATE_LIMIT_FACTOR` times the desired acceleration that alone
    /// saturates the channel (see [`SaturatedLaw::estimate_limit`]).
    estimate_limit: SVector<T, N>,
    saturation: S,
}

impl<T: RealField + Copy, const N: usize, S: Saturation<T, N>> SaturatedLaw<T, N, S> {
    /// Builds the law.
    ///
    /// # Errors
    /// [`Error::NonPositive`]/[`Error::NonFinite`] naming `kp`, `kd` (wrong sign: the
    /// closed loop would not be Hurwitz, §3.5 #8), `bound` or `m0`;
    /// [`Error::NonFinite`]`("M0")` or [`Error::Singular`]`("M0")` for the inertia,
    /// [`Error::OutOfRange`]`("M0")` when it is not symmetric positive definite;
    /// [`Error::OutOfRange`]`("input_limit")`/`("known_acceleration")` for gains, scales or
    /// `κ` the law's arithmetic cannot carry (see [`SaturatedLaw::input_limit`]);
    /// [`Error::NonFinite`]`("known_acceleration")`.
    ///
    /// The parameters are validated in `f64`, then every coefficient is checked again in
    /// `T`: one that overflows `T`, and a gain, bound or scale that underflows (zero, or a
    /// reciprocal that overflows, like `m0 = 1e-40` in `f32`), is [`Error::OutOfRange`]
    /// naming it (`"kp"`, `"kd"`, `"bound"`, `"known_acceleration"`, `"m0/bound"`,
    /// `"M0/bound"`), instead of a loop that never pushes.
    pub fn new(params: &LawParams<N>, saturation: S) -> Result<Self, Error> {
        let kp = checks::vector::<T, N>(&params.kp, "kp", divisor)?;
        let kd = checks::vector::<T, N>(&params.kd, "kd", divisor)?;
        let bound64 = checks::vector::<f64, N>(&params.bound, "bound", positive)?;
        let bound = checks::vector::<T, N>(&params.bound, "bound", divisor)?;
        let known_acceleration =
            checks::vector::<T, N>(&params.known_acceleration, "known_acceleration", scalar)?;
        let scale = match params.nominal_gain {
            NominalGain::Mass(m0) => {
                let m0 = checks::vector::<f64, N>(&m0, "m0", positive)?;
                let g = m0.component_div(&bound64);
                // A quotient of two positive finite numbers: positive, but it may overflow
                // or underflow `f64` itself.
                if !g.iter().all(|v| v.is_finite() && *v > 0.0) {
                    return Err(Error::OutOfRange("m0/bound"));
                }
                Scale::Diagonal(checks::vector::<T, N>(&g.into(), "m0/bound", divisor)?)
            }
            NominalGain::Inertia(rows) => {
                let m0 = inertia(&rows)?;
                let w = SMatrix::<f64, N, N>::from_diagonal(&bound64.map(|b| 1.0 / b)) * m0;
                let mut scaled = SMatrix::<T, N, N>::zeros();
                for (t, &v) in scaled.iter_mut().zip(w.iter()) {
                    *t =
                        checks::scalar(v, "M0/bound").map_err(|_| Error::OutOfRange("M0/bound"))?;
                }
                let w = scaled;
                // `M0` is non-singular, so every row has a non-zero entry; in `T` its largest
                // one must stay usable (not flushed to zero or subnormal).
                for row in w.row_iter() {
                    invertible(row.amax(), "M0/bound")?;
                }
                Scale::Full(w)
            }
        };
        // The stated input range: with |y|, |r|, |ṙ|, |r̈|, |x̂2|, |x̂3| ≤ L, |a_c| ≤ 6·g·L + |κ|
        // (g = max(kp, kd, 1)) and the saturation's argument at most S·|a_c| (S the largest
        // row sum of the scale): L = T::MAX/64 / (8·g·S) keeps it below T::MAX/64.
        let (t_max, _) = checks::float_limits::<T>();
        let margin = t_max / 64.0;
        let g = params
            .kp
            .iter()
            .chain(params.kd.iter())
            .fold(1.0_f64, |m, &k| if k > m { k } else { m });
        let scale_sum = match &scale {
            Scale::Diagonal(d) => d.amax(),
            Scale::Full(w) => w.abs().column_sum().amax(),
        };
        let scale_sum: f64 = scale_sum.to_subset().unwrap_or(f64::INFINITY);
        let scale_sum = if scale_sum > 1.0 { scale_sum } else { 1.0 };
        let limit = margin / (8.0 * g * scale_sum);
        let input_limit: T = convert(limit);
        if !(limit.is_finite() && limit >= 1.0 && input_limit >= T::one()) {
            return Err(Error::OutOfRange("input_limit"));
        }
        // κ enters a_c unscaled: keep S·|κ| below the margin too.
        if params
            .known_acceleration
            .iter()
            .any(|k| !(k.abs() * scale_sum <= margin / 8.0))
        {
            return Err(Error::OutOfRange("known_acceleration"));
        }
        let saturating = match &scale {
            Scale::Diagonal(d) => *d,
            Scale::Full(w) => SVector::from_fn(|i, _| w.row(i).amax()),
        };
        let factor: T = convert(ESTIMATE_LIMIT_FACTOR);
        let estimate_limit = saturating.map(|s| (factor / s).min(input_limit));
        Ok(SaturatedLaw {
            input_limit,
            estimate_limit,
            kp,
            kd,
            bound,
            scale,
            feed_forward: if params.feed_forward {
                T::one()
            } else {
                T::zero()
            },
            known_acceleration,
            saturation,
        })
    }

    /// The stated input range: the law's arithmetic is exact enough (every intermediate
    /// below `T::MAX/64`) when every component of the measurement, of the reference
    /// (position, velocity, acceleration) and of the estimate satisfies `|x| ≤ input_limit`,
    /// `input_limit = T::MAX/64 / (8·max(kp, kd, 1)·max(S, 1))`, `S` the largest row sum of
    /// `M0/B`. The [`OutputFeedbackLoop`](crate::OutputFeedbackLoop) refuses measurements and
    /// references beyond it. `T::MAX/512` for unit gains: about 3.5·10³⁰⁵ in `f64` and
    /// 6.6·10³⁵ in `f32`.
    #[must_use]
    pub fn input_limit(&self) -> T {
        self.input_limit
    }

    /// The plausible range of an estimate per channel: `|x̂2_i|, |x̂3_i| ≤ 1e4·B_i/m0_i` (for
    /// an inertia, `1e4` over the largest entry of row `i` of `M0/B`), ten thousand times the
    /// acceleration that alone saturates the channel, capped at
    /// [`input_limit`](Self::input_limit). An estimate beyond it cannot describe a plant this
    /// law controls: the [`OutputFeedbackLoop`](crate::OutputFeedbackLoop) restarts its
    /// observer then ([`Status::ObserverReset`](crate::Status::ObserverReset)).
    #[must_use]
    pub fn estimate_limit(&self) -> SVector<T, N> {
        self.estimate_limit
    }

    /// The saturation level `B` per channel.
    #[must_use]
    pub fn bound(&self) -> SVector<T, N> {
        self.bound
    }

    /// The known acceleration `κ` per channel that the law cancels (zero unless set with
    /// [`LawParams::with_known_acceleration`]). [`OutputFeedbackLoop::new`](crate::OutputFeedbackLoop::new)
    /// gives the same `κ` to its observer.
    #[must_use]
    pub fn known_acceleration(&self) -> SVector<T, N> {
        self.known_acceleration
    }

    /// The gains `(kp, kd)` per channel.
    #[must_use]
    pub fn gains(&self) -> (SVector<T, N>, SVector<T, N>) {
        (self.kp, self.kd)
    }

    /// The saturation.
    #[must_use]
    pub fn saturation(&self) -> &S {
        &self.saturation
    }

    /// The desired acceleration `a_c` before the input gain and the saturation.
    #[must_use]
    pub fn desired_acceleration(
        &self,
        measurement: &SVector<T, N>,
        estimate: &Estimate<T, N>,
        reference: &Reference<T, N>,
    ) -> SVector<T, N> {
        let e = measurement - reference.position;
        let e_rate = estimate.rate - reference.velocity;
        reference.acceleration * self.feed_forward
            - self.kp.component_mul(&e)
            - self.kd.component_mul(&e_rate)
            - estimate.disturbance
            - self.known_acceleration
    }

    /// The command `u = B ⊙ sat(M0·a_c ⊘ B)`, with [`Status::Saturated`] when the
    /// saturation changed its argument and [`Status::Ok`] otherwise. Finite and bounded for
    /// every input.
    #[must_use]
    pub fn command(
        &self,
        measurement: &SVector<T, N>,
        estimate: &Estimate<T, N>,
        reference: &Reference<T, N>,
    ) -> ControlOutput<T, N> {
        let a_c = self.desired_acceleration(measurement, estimate, reference);
        self.saturated(&a_c)
    }

    /// [`command`](Self::command), or `None` when the desired acceleration is not finite
    /// (with a finite measurement and estimate: a NaN, ∞ or absurd reference). One check per
    /// channel instead of checking the three reference vectors. Always inlined: the loop's
    /// tick calls it on every sample, and without LTO (a dependent crate's default release
    /// build) a call here costs ~18 instructions of argument moves and frame.
    #[inline(always)]
    pub(crate) fn checked_command(
        &self,
        measurement: &SVector<T, N>,
        estimate: &Estimate<T, N>,
        reference: &Reference<T, N>,
    ) -> Option<ControlOutput<T, N>> {
        let a_c = self.desired_acceleration(measurement, estimate, reference);
        a_c.iter()
            .all(|v| v.is_finite())
            .then(|| self.saturated(&a_c))
    }

    #[inline(always)]
    fn saturated(&self, a_c: &SVector<T, N>) -> ControlOutput<T, N> {
        let v = match &self.scale {
            Scale::Diagonal(g) => g.component_mul(a_c),
            Scale::Full(w) => w * a_c,
        };
        let s = self.saturation.saturate(&v);
        let status = if s == v {
            Status::Ok
        } else {
            Status::Saturated
        };
        ControlOutput {
            u: self.bound.component_mul(&s),
            status,
        }
    }
}

/// `M0` from rows, checked by [`ehgo::NominalInertia`] (finite, well conditioned, symmetric
/// positive definite: a non-symmetric or negative-definite `M0` would turn the law's push into
/// a pull on some axis), with the errors in this crate's terms.
pub(crate) fn inertia<const N: usize>(rows: &[[f64; N]; N]) -> Result<SMatrix<f64, N, N>, Error> {
    ehgo::NominalInertia::new(rows)
        .map(|m0| m0.matrix())
        .map_err(|e| match e {
            ehgo::Error::NonFinite(_) => Error::NonFinite("M0"),
            ehgo::Error::NotPositiveDefinite(_) => Error::OutOfRange("M0"),
            _ => Error::Singular("M0"),
        })
}
