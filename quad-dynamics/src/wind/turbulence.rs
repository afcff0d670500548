//! Seeded Gauss–Markov turbulence and the normal source it draws from.

use nalgebra::{RealField, Vector3, convert};

use super::WindField;
use crate::Error;
use crate::checks::{finite, finite3};

/// Seeded turbulence: a mean wind plus an independent first-order Gauss–Markov process per world
/// axis, u_{k+1} = a u_k + σ √(1 − a²) n_k with a = exp(−Δt/τ) (exact discretisation of
/// u̇ = −u/τ + noise with stationary standard deviation σ), n_k standard normal from a
/// [`NormalSource`]: by default a [`SplitMix64`] seeded by [`new`](Self::new) (Box–Muller), or
/// any source of your own through [`with_source`](Self::with_source), e.g. a
/// [`BoxMuller`] over your firmware's `rand_core` generator.
///
/// ```
/// use nalgebra::Vector3;
/// use quad_dynamics::{BoxMuller, SplitMix64, Turbulence, WindField};
///
/// let sigma = Vector3::new(0.5, 0.5, 0.2);
/// // Seeded: the workspace's own generator.
/// let mut seeded = Turbulence::<f64>::new(Vector3::zeros(), sigma, 0.3, 1e-2, 7)?;
/// // Or any `rand_core` generator through Box–Muller.
/// let source = BoxMuller::new(SplitMix64::new(7));
/// let mut own = Turbulence::<f64, _>::with_source(Vector3::zeros(), sigma, 0.3, 1e-2, source)?;
/// for _ in 0..100 {
///     seeded.advance();
///     own.advance();
/// }
/// assert!(seeded.velocity(&Vector3::zeros(), 0.0).norm() < 5.0);
/// assert!(own.deviation().iter().all(|v| v.is_finite()));
/// # Ok::<(), quad_dynamics::Error>(())
/// ```
///
/// The field is uniform in space and held constant between calls of [`advance`](Self::advance),
/// which moves it one sample period Δt forward (call it once per Δt of simulated time; `velocity`
/// ignores `t`). Identical seeds and parameters give identical sequences on every platform up to
/// the scalar's rounding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turbulence<T: RealField + Copy, R = SplitMix64> {
    mean: Vector3<T>,
    gain: T,
    decay: T,
    sigma: Vector3<T>,
    state: Vector3<T>,
    normals: R,
}

impl<T: RealField + Copy> Turbulence<T> {
    /// Turbulence around `mean` \[m/s\] with per-axis standard deviation `sigma` \[m/s\],
    /// correlation time `tau` \[s\] and sample period `dt` \[s\], driven by a
    /// [`SplitMix64`] seeded with `seed`; the process starts at the mean.
    ///
    /// # Errors
    /// As [`with_source`](Turbulence::with_source).
    pub fn new(
        mean: Vector3<f64>,
        sigma: Vector3<f64>,
        tau: f64,
        dt: f64,
        seed: u64,
    ) -> Result<Self, Error> {
        Turbulence::with_source(mean, sigma, tau, dt, SplitMix64::new(seed))
    }
}

impl<T: RealField + Copy, R: NormalSource<T>> Turbulence<T, R> {
    /// As [`new`](Turbulence::new), with the standard normal samples drawn from `normals`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] / [`Error::Negative`] / [`Error::NonPositive`] naming the argument,
    /// [`Error::OutOfRange`]`("mean")` / `("sigma")` for a mean, or eight times an intensity,
    /// beyond the range of `T`.
    pub fn with_source(
        mean: Vector3<f64>,
        sigma: Vector3<f64>,
        tau: f64,
        dt: f64,
        normals: R,
    ) -> Result<Self, Error> {
        finite(mean.as_slice(), "mean")?;
        finite(sigma.as_slice(), "sigma")?;
        finite(&[tau], "tau")?;
        finite(&[dt], "dt")?;
        if sigma.iter().any(|&s| s < 0.0) {
            return Err(Error::Negative("sigma"));
        }
        if tau <= 0.0 {
            return Err(Error::NonPositive("tau"));
        }
        if dt <= 0.0 {
            return Err(Error::NonPositive("dt"));
        }
        let a = num_traits::Float::exp(-dt / tau);
        let g = num_traits::Float::sqrt(1.0 - a * a);
        // The coefficients a and √(1 − a²) lie in [0, 1] for every positive τ and Δt; what `T`
        // may not carry is the mean or the intensity (1e39 in f32, f64::MAX in either): the
        // mean must be finite in `T`, and so must 8σ (beyond any draw of the workspace's
        // normal sources), as for `Dryden`.
        let mean_t = mean.map(convert::<f64, T>);
        if !finite3(&mean_t) {
            return Err(Error::OutOfRange("mean"));
        }
        if !finite3(&(sigma * 8.0).map(convert::<f64, T>)) {
            return Err(Error::OutOfRange("sigma"));
        }
        Ok(Self {
            mean: mean_t,
            gain: convert(g),
            decay: convert(a),
            sigma: sigma.map(convert::<f64, T>),
            state: Vector3::zeros(),
            normals,
        })
    }

    /// Moves the process one sample period forward. A non-finite draw counts as 0, and a step
    /// whose deviation or velocity would not be finite (an absurd draw on an intensity near
    /// the scalar's range) leaves the field where it was, so the velocity is always finite.
    pub fn advance(&mut self) {
        let mut draw = || {
            let n: T = self.normals.standard_normal();
            if n.is_finite() { n } else { T::zero() }
        };
        let n = Vector3::new(draw(), draw(), draw());
        let next = self.state * self.decay + self.sigma.component_mul(&n) * self.gain;
        if finite3(&next) & finite3(&(self.mean + next)) {
            self.state = next;
        }
    }

    /// The current deviation from the mean \[m/s\].
    #[must_use]
    pub fn deviation(&self) -> Vector3<T> {
        self.state
    }
}

impl<T: RealField + Copy, R> WindField<T> for Turbulence<T, R> {
    fn velocity(&self, _position: &Vector3<T>, _t: T) -> Vector3<T> {
        self.mean + self.state
    }
}

/// SplitMix64 pseudo-random generator (Steele, Lea, Flood 2014): tiny, `no_std`, good enough for
/// simulation noise; not cryptographic.
///
/// It is a [`rand_core`] generator (`rand_core::Rng` through [`rand_core::TryRng`] with an
/// infallible error), so it can drive anything written against `rand_core`, and any other
/// `rand_core` generator can drive this crate's noise through [`BoxMuller`]. Its own
/// [`normal`](Self::normal) keeps the stream every published figure of the workspace was
/// measured with: one Box–Muller pair per sample, the sine half unused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator from a seed (any value, including 0).
    #[must_use]
    pub const fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in the open interval (0, 1), from the top 32 bits.
    pub fn uniform<T: RealField + Copy>(&mut self) -> T {
        let hi = u32::try_from(self.next_u64() >> 32).unwrap_or(u32::MAX);
        convert::<f64, T>((f64::from(hi) + 0.5) * (1.0 / 4_294_967_296.0))
    }

    /// Standard normal (Box–Muller, the cosine half of each pair; see the type's docs).
    pub fn normal<T: RealField + Copy>(&mut self) -> T {
        let u1: T = self.uniform();
        let u2: T = self.uniform();
        let r = (convert::<f64, T>(-2.0) * u1.ln()).sqrt();
        r * (T::two_pi() * u2).cos()
    }
}

impl rand_core::TryRng for SplitMix64 {
    type Error = core::convert::Infallible;

    fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
        // The high half: SplitMix64's best-mixed bits.
        Ok(u32::try_from(self.next_u64() >> 32).unwrap_or(u32::MAX))
    }

    fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
        Ok(self.next_u64())
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Self::Error> {
        for chunk in dst.chunks_mut(8) {
            let bytes = self.next_u64().to_le_bytes();
            chunk.copy_from_slice(&bytes[..chunk.len()]);
        }
        Ok(())
    }
}

/// Standard normal samples from any [`rand_core`] generator, by the Box–Muller transform with
/// both halves of each pair used (one pair of uniforms gives two samples).
///
/// ```
/// use quad_dynamics::{BoxMuller, NormalSource, SplitMix64};
/// // Any `rand_core::Rng` works here; SplitMix64 is one.
/// let mut normals = BoxMuller::new(SplitMix64::new(7));
/// let n = 20_000;
/// let (mut sum, mut sum_sq) = (0.0_f64, 0.0_f64);
/// for _ in 0..n {
///     let x: f64 = normals.standard_normal();
///     sum += x;
///     sum_sq += x * x;
/// }
/// let mean = sum / f64::from(n);
/// assert!(mean.abs() < 0.03 && (sum_sq / f64::from(n) - 1.0).abs() < 0.05);
/// ```
#[derive(Debug, Clone)]
pub struct BoxMuller<R> {
    rng: R,
    /// The sine half of the last pair, not yet returned.
    spare: Option<f64>,
}

impl<R: rand_core::Rng> BoxMuller<R> {
    /// Normal samples drawn from `rng`.
    pub const fn new(rng: R) -> Self {
        Self { rng, spare: None }
    }

    /// The generator back.
    pub fn into_inner(self) -> R {
        self.rng
    }

    /// Uniform in `(0, 1]` from 53 random bits (never 0, so its logarithm is finite).
    fn uniform(&mut self) -> f64 {
        // `bits + 1 ≤ 2^53` is exact in `f64`, and so is the division by 2^53.
        let bits = (self.rng.next_u64() >> 11) + 1;
        bits as f64 * (1.0 / 9_007_199_254_740_992.0)
    }

    /// The next sample in `f64`.
    pub fn next_f64(&mut self) -> f64 {
        if let Some(spare) = self.spare.take() {
            return spare;
        }
        let r = num_traits::Float::sqrt(-2.0 * num_traits::Float::ln(self.uniform()));
        let (sin, cos) = num_traits::Float::sin_cos(core::f64::consts::TAU * self.uniform());
        self.spare = Some(r * sin);
        r * cos
    }
}

impl<T: RealField + Copy, R: rand_core::Rng> NormalSource<T> for BoxMuller<R> {
    fn standard_normal(&mut self) -> T {
        convert(self.next_f64())
    }
}

/// A source of independent standard normal samples (mean 0, variance 1) that drives a shaping
/// filter such as [`Dryden`](super::Dryden). [`SplitMix64`] implements it (Box–Muller); implement it for your
/// own generator to share one stream between sensors and wind, or to replay recorded noise.
pub trait NormalSource<T> {
    /// The next standard normal sample.
    fn standard_normal(&mut self) -> T;
}

impl<T: RealField + Copy> NormalSource<T> for SplitMix64 {
    fn standard_normal(&mut self) -> T {
        self.normal()
    }
}

impl<T, N: NormalSource<T> + ?Sized> NormalSource<T> for &mut N {
    fn standard_normal(&mut self) -> T {
        (**self).standard_normal()
    }
}
