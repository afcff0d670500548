//! Grip capacity F(d): the pull-out force the closed strips hold on a perch of diameter d.

use nalgebra::RealField;
use num_traits::Float;

use crate::checks::{conv, float_limits, normal, positive};
use crate::error::Error;
use crate::params::{PAPER_DRONE_MASS, PAPER_GRAVITY};

/// A pull-out capacity model: the largest load \[N\] the fully pinched strips hold on a perch of
/// diameter `diameter` \[m\].
///
/// Implementations return 0 for diameters they cannot grip (at or below the natural coil
/// diameter, non-positive or NaN). The mechanism evaluates the model once per contact, so an
/// implementation may use transcendental functions freely. Bench data can be dropped in by
/// implementing this trait (an interpolating table, say).
pub trait GripCapacity<T> {
    /// Pull-out capacity \[N\] at perch diameter `diameter` \[m\].
    fn capacity(&self, diameter: T) -> T;

    /// The natural coil diameter d₀ \[m\] the model assumes, if it has one: the diameter at and
    /// below which its capacity is zero. [`Mechanism::new`](crate::Mechanism::new) refuses a
    /// model whose d₀ differs from [`MechanismParams::coil_diameter`](crate::MechanismParams::coil_diameter)
    /// (the strips would close on a perch the model says they cannot hold, and grip it with
    /// capacity 0). The default, `None`, is a model without such a zero (a fitted shape, a
    /// bench table), which is not checked.
    fn natural_diameter(&self) -> Option<T> {
        None
    }
}

/// A capacity model's largest capacity must stay below `T::MAX / CAPACITY_MARGIN`, so that
/// the capacity and the loads compared with it are finite in `T`.
pub const CAPACITY_MARGIN: f64 = 1e3;

/// The lower edge of the paper's operating range, 35 mm \[paper\].
pub const PAPER_D_MIN: f64 = 0.035;
/// The upper edge of the paper's operating range, 85 mm \[paper\].
pub const PAPER_D_MAX: f64 = 0.085;

/// The "pinch × capstan" capacity (the default model) \[est\]:
///
/// F(d) = F_s · max(0, 1 − d₀/d) · (e^{β d₀/d} − 1).
///
/// The first factor is the pinch (a strip whose natural coil diameter d₀ is bent open to d presses
/// on the perch in proportion to 1 − d₀/d); the second is the capstan gain of a wrap of angle
/// θ₀ d₀/d at friction μ (β = μ θ₀). It is zero at d ≤ d₀, rises steeply, peaks and decays slowly:
/// monomodal and skewed toward large diameters, as the paper's bench data.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        try_from = "serde_impls::PinchCapstanArgs",
        bound(deserialize = "T: RealField + Copy")
    )
)]
pub struct PinchCapstan<T> {
    stall_force: T,
    coil_diameter: T,
    beta: T,
}

/// g(x) = (1 − x)(e^{βx} − 1), the shape of the pinch × capstan model at x = d₀/d.
fn pinch_capstan_shape(x: f64, beta: f64) -> f64 {
    (1.0 - x) * (Float::exp(beta * x) - 1.0)
}

/// Solves g(d₀/d_lo) = g(d₀/d_hi) for d₀ in (0, d_lo) by bisection (f64, construction time).
fn solve_coil_diameter(beta: f64, d_lo: f64, d_hi: f64) -> f64 {
    let mut lo = 0.0;
    let mut hi = d_lo;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let h = pinch_capstan_shape(mid / d_lo, beta) - pinch_capstan_shape(mid / d_hi, beta);
        if h > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

impl<T: RealField + Copy> PinchCapstan<T> {
    /// The model with explicit coefficients.
    ///
    /// `stall_force` F_s \[N\], `coil_diameter` d₀ \[m\], `beta` β = μθ₀ \[-\].
    ///
    /// The capacity is below F_s · e^β at every diameter; that bound must stay within
    /// `T::MAX / CAPACITY_MARGIN` ([`CAPACITY_MARGIN`] = 1e3), so that every capacity, and the
    /// loads compared with it, is finite (F_s e^β ≤ 3.4e35 N in `f32`, 1.8e305 N in `f64`:
    /// β ≤ 78 in `f32` and ≤ 699 in `f64` for the paper's F_s).
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::NonPositive`] naming the offending argument,
    /// [`Error::OutOfRange`] naming an argument `T` cannot hold (zero or subnormal in it, or
    /// beyond its range), and [`Error::OutOfRange`]`("stall_force")` or `("beta")` when
    /// F_s · e^β exceeds `T::MAX / 1e3` (`beta` when the paper's stall force would fit with
    /// this β, else `stall_force`).
    pub fn new(stall_force: f64, coil_diameter: f64, beta: f64) -> Result<Self, Error> {
        positive(stall_force, "stall_force")?;
        positive(coil_diameter, "coil_diameter")?;
        positive(beta, "beta")?;
        Self::checked(stall_force, coil_diameter, beta)
    }

    /// The model of positive, finite coefficients, refused when `T` cannot hold one of them or
    /// the bound F_s · e^β of its capacity (see [`new`](Self::new)).
    fn checked(stall_force: f64, coil_diameter: f64, beta: f64) -> Result<Self, Error> {
        normal(conv::<T>(stall_force), "stall_force")?;
        normal(conv::<T>(coil_diameter), "coil_diameter")?;
        normal(conv::<T>(beta), "beta")?;
        let (t_max, _) = float_limits::<T>();
        // ln(F_s · e^β) = ln F_s + β, in f64 (e^β alone overflows for β > 709).
        let ln_bound = Float::ln(t_max / CAPACITY_MARGIN);
        if Float::ln(stall_force) + beta > ln_bound {
            let paper_stall = Self::paper_coefficients().0;
            let name = if Float::ln(paper_stall) + beta > ln_bound {
                "beta"
            } else {
                "stall_force"
            };
            return Err(Error::OutOfRange(name));
        }
        Ok(Self::from_f64(stall_force, coil_diameter, beta))
    }

    fn from_f64(stall_force: f64, coil_diameter: f64, beta: f64) -> Self {
        Self {
            stall_force: conv(stall_force),
            coil_diameter: conv(coil_diameter),
            beta: conv(beta),
        }
    }

    /// The paper's F_s, d₀ and β (see [`paper`](Self::paper)).
    fn paper_coefficients() -> (f64, f64, f64) {
        let beta = 0.8 * core::f64::consts::PI;
        let weight = PAPER_DRONE_MASS * PAPER_GRAVITY;
        let d0 = solve_coil_diameter(beta, PAPER_D_MIN, PAPER_D_MAX);
        let g = pinch_capstan_shape(d0 / PAPER_D_MIN, beta);
        (weight / g, d0, beta)
    }

    /// Calibrates d₀ and F_s so that F(d_lo) = F(d_hi) = `weight` for the given β: d₀ solves
    /// g(d₀/d_lo) = g(d₀/d_hi) with g(x) = (1 − x)(e^{βx} − 1) (bisection, in f64, once), then
    /// F_s = weight / g(d₀/d_lo). Between the two diameters F > weight, outside F < weight.
    ///
    /// # Errors
    /// [`Error::NonFinite`]/[`Error::NonPositive`] for a bad argument,
    /// [`Error::OutOfRange`]`("d_hi")` unless d_lo < d_hi,
    /// [`Error::NoSolution`] if the solved shape is degenerate, and what [`new`](Self::new)
    /// refuses of the calibrated coefficients.
    pub fn calibrated(beta: f64, d_lo: f64, d_hi: f64, weight: f64) -> Result<Self, Error> {
        positive(beta, "beta")?;
        positive(d_lo, "d_lo")?;
        positive(d_hi, "d_hi")?;
        positive(weight, "weight")?;
        if d_hi <= d_lo {
            return Err(Error::OutOfRange("d_hi"));
        }
        let d0 = solve_coil_diameter(beta, d_lo, d_hi);
        let g = pinch_capstan_shape(d0 / d_lo, beta);
        if !(d0 > 0.0 && d0 < d_lo && g > 0.0) {
            return Err(Error::NoSolution("pinch_capstan"));
        }
        // A shape that overflows (β = 1e4 gives e^{βx} = ∞) would give a zero stall force, a
        // mechanism that holds nothing: β is at fault.
        if !g.is_finite() {
            return Err(Error::OutOfRange("beta"));
        }
        let stall = positive(weight / g, "stall_force")?;
        Self::checked(stall, d0, beta)
    }

    /// The model for a given natural coil diameter d₀ (for example
    /// [`MechanismParams::coil_diameter`](crate::MechanismParams::coil_diameter)), with F_s set
    /// so that F(`d_lo`) = `weight` (say the drone's weight at the smallest perch).
    ///
    /// # Errors
    /// [`Error::NonFinite`]/[`Error::NonPositive`] for a bad argument,
    /// [`Error::OutOfRange`]`("d_lo")` unless d₀ < d_lo, and what [`new`](Self::new) refuses
    /// of the resulting coefficients.
    pub fn with_coil_diameter(
        beta: f64,
        coil_diameter: f64,
        d_lo: f64,
        weight: f64,
    ) -> Result<Self, Error> {
        positive(beta, "beta")?;
        positive(coil_diameter, "coil_diameter")?;
        positive(d_lo, "d_lo")?;
        positive(weight, "weight")?;
        if d_lo <= coil_diameter {
            return Err(Error::OutOfRange("d_lo"));
        }
        let g = pinch_capstan_shape(coil_diameter / d_lo, beta);
        if !g.is_finite() {
            // e^{β d₀/d_lo} overflows f64: β is far beyond what any scalar's capacity holds.
            return Err(Error::OutOfRange("beta"));
        }
        let stall = positive(weight / g, "stall_force")?;
        Self::checked(stall, coil_diameter, beta)
    }

    /// The paper's mechanism: β = 0.8π, calibrated to F = m g = 2.7 kg · 9.81 m/s² = 26.49 N at
    /// 35 and 85 mm \[paper\] range and mass, \[est\] shape. Gives d₀ ≈ 30.95 mm, F_s ≈ 27.82 N,
    /// peak ≈ 40.3 N at ≈ 45.8 mm (the spec rounds d₀ to 31.0 mm and F_s to 27.8 N).
    pub fn paper() -> Self {
        let (stall, d0, beta) = Self::paper_coefficients();
        Self::from_f64(stall, d0, beta)
    }

    /// Stall force F_s \[N\].
    pub fn stall_force(&self) -> T {
        self.stall_force
    }

    /// Natural coil diameter d₀ \[m\].
    pub fn coil_diameter(&self) -> T {
        self.coil_diameter
    }

    /// Capstan exponent β = μθ₀ \[-\].
    pub fn beta(&self) -> T {
        self.beta
    }
}

impl<T: RealField + Copy> GripCapacity<T> for PinchCapstan<T> {
    fn capacity(&self, diameter: T) -> T {
        if diameter > self.coil_diameter {
            let x = self.coil_diameter / diameter;
            self.stall_force * (T::one() - x) * ((self.beta * x).exp() - T::one())
        } else {
            T::zero()
        }
    }

    fn natural_diameter(&self) -> Option<T> {
        Some(self.coil_diameter)
    }
}

/// The split log-normal capacity, a phenomenological shape for fitting bench data \[est\]:
///
/// F(d) = F_p · exp(−ln²(d/d*) / (2σ²)), with σ = σ_L for d < d* and σ = σ_R for d ≥ d*.
///
/// Peak F_p at d*, steep on the left (small σ_L), long tail on the right (large σ_R).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        try_from = "serde_impls::SplitLogNormalArgs",
        bound(deserialize = "T: RealField + Copy")
    )
)]
pub struct SplitLogNormal<T> {
    peak_force: T,
    peak_diameter: T,
    sigma_left: T,
    sigma_right: T,
}

impl<T: RealField + Copy> SplitLogNormal<T> {
    /// The shape with explicit coefficients: `peak_force` F_p \[N\] at `peak_diameter` d* \[m\],
    /// log-widths `sigma_left` σ_L and `sigma_right` σ_R \[-\].
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::NonPositive`] naming the offending argument, and
    /// [`Error::OutOfRange`] naming an argument `T` cannot hold (zero or subnormal in it, or
    /// beyond its range; `peak_force` above `T::MAX / 1e3`).
    pub fn new(
        peak_force: f64,
        peak_diameter: f64,
        sigma_left: f64,
        sigma_right: f64,
    ) -> Result<Self, Error> {
        positive(peak_force, "peak_force")?;
        positive(peak_diameter, "peak_diameter")?;
        positive(sigma_left, "sigma_left")?;
        positive(sigma_right, "sigma_right")?;
        // The capacity is at most F_p: every argument must be one `T` holds, F_p with the
        // capacity's margin.
        normal(conv::<T>(peak_force), "peak_force")?;
        normal(conv::<T>(peak_diameter), "peak_diameter")?;
        normal(conv::<T>(sigma_left), "sigma_left")?;
        normal(conv::<T>(sigma_right), "sigma_right")?;
        if peak_force > float_limits::<T>().0 / CAPACITY_MARGIN {
            return Err(Error::OutOfRange("peak_force"));
        }
        Ok(Self::from_f64(
            peak_force,
            peak_diameter,
            sigma_left,
            sigma_right,
        ))
    }

    fn from_f64(peak_force: f64, peak_diameter: f64, sigma_left: f64, sigma_right: f64) -> Self {
        Self {
            peak_force: conv(peak_force),
            peak_diameter: conv(peak_diameter),
            sigma_left: conv(sigma_left),
            sigma_right: conv(sigma_right),
        }
    }

    fn widths_through(
        d_lo: f64,
        d_hi: f64,
        weight: f64,
        peak_diameter: f64,
        peak_force: f64,
    ) -> (f64, f64) {
        let q = Float::sqrt(2.0 * Float::ln(peak_force / weight));
        (
            Float::ln(peak_diameter / d_lo) / q,
            Float::ln(d_hi / peak_diameter) / q,
        )
    }

    /// The shape through F(d_lo) = F(d_hi) = `weight` with the given peak: keeps F_p and d*, and
    /// solves σ_L = ln(d*/d_lo)/√(2 ln(F_p/W)), σ_R = ln(d_hi/d*)/√(2 ln(F_p/W)) (closed form).
    ///
    /// # Errors
    /// [`Error::NonFinite`]/[`Error::NonPositive`] for a bad argument;
    /// [`Error::OutOfRange`]`("peak_diameter")` unless d_lo < d* < d_hi;
    /// [`Error::OutOfRange`]`("peak_force")` unless F_p > weight.
    pub fn through(
        d_lo: f64,
        d_hi: f64,
        weight: f64,
        peak_diameter: f64,
        peak_force: f64,
    ) -> Result<Self, Error> {
        positive(d_lo, "d_lo")?;
        positive(d_hi, "d_hi")?;
        positive(weight, "weight")?;
        positive(peak_diameter, "peak_diameter")?;
        positive(peak_force, "peak_force")?;
        if !(d_lo < peak_diameter && peak_diameter < d_hi) {
            return Err(Error::OutOfRange("peak_diameter"));
        }
        if peak_force <= weight {
            return Err(Error::OutOfRange("peak_force"));
        }
        let (sl, sr) = Self::widths_through(d_lo, d_hi, weight, peak_diameter, peak_force);
        Self::new(peak_force, peak_diameter, sl, sr)
    }

    /// The spec's fit, F_p = 40 N at d* = 47 mm \[est\], with σ_L, σ_R solved so that the curve
    /// crosses m g = 26.49 N exactly at 35 and 85 mm ([`Self::through`]): σ_L ≈ 0.3247,
    /// σ_R ≈ 0.6525 (the spec's rounded 0.325 and 0.653).
    pub fn paper_fit() -> Self {
        let weight = PAPER_DRONE_MASS * PAPER_GRAVITY;
        let (sl, sr) = Self::widths_through(PAPER_D_MIN, PAPER_D_MAX, weight, 0.047, 40.0);
        Self::from_f64(40.0, 0.047, sl, sr)
    }

    /// Peak force F_p \[N\].
    pub fn peak_force(&self) -> T {
        self.peak_force
    }

    /// Diameter of the peak d* \[m\].
    pub fn peak_diameter(&self) -> T {
        self.peak_diameter
    }

    /// Log-width below the peak σ_L \[-\].
    pub fn sigma_left(&self) -> T {
        self.sigma_left
    }

    /// Log-width above the peak σ_R \[-\].
    pub fn sigma_right(&self) -> T {
        self.sigma_right
    }
}

impl<T: RealField + Copy> GripCapacity<T> for SplitLogNormal<T> {
    fn capacity(&self, diameter: T) -> T {
        if !diameter.is_finite() || diameter <= T::zero() {
            return T::zero();
        }
        let l = (diameter / self.peak_diameter).ln();
        let sigma = if diameter < self.peak_diameter {
            self.sigma_left
        } else {
            self.sigma_right
        };
        let two: T = conv(2.0);
        self.peak_force * (-(l * l) / (two * sigma * sigma)).exp()
    }
}

/// Deserialisation of the capacity models through [`PinchCapstan::new`] and
/// [`SplitLogNormal::new`] (serde's `try_from`): a model is written as its fields, which are
/// its constructor's coefficients, and read back through the constructor, so a deserialised
/// model has passed the same checks as a constructed one (an invalid one is a
/// deserialisation error carrying the constructor's [`Error`] message). The coefficients are
/// read as `f64`, the constructors' type, and converted to `T` as they are.
#[cfg(feature = "serde")]
mod serde_impls {
    use nalgebra::RealField;
    use serde::Deserialize;

    use super::{PinchCapstan, SplitLogNormal};
    use crate::error::Error;

    /// [`PinchCapstan::new`]'s arguments.
    #[derive(Debug, Deserialize)]
    #[serde(rename = "PinchCapstan", deny_unknown_fields)]
    pub struct PinchCapstanArgs {
        stall_force: f64,
        coil_diameter: f64,
        beta: f64,
    }

    #[doc(hidden)]
    impl<T: RealField + Copy> TryFrom<PinchCapstanArgs> for PinchCapstan<T> {
        type Error = Error;
        fn try_from(a: PinchCapstanArgs) -> Result<Self, Error> {
            Self::new(a.stall_force, a.coil_diameter, a.beta)
        }
    }

    /// [`SplitLogNormal::new`]'s arguments.
    #[derive(Debug, Deserialize)]
    #[serde(rename = "SplitLogNormal", deny_unknown_fields)]
    pub struct SplitLogNormalArgs {
        peak_force: f64,
        peak_diameter: f64,
        sigma_left: f64,
        sigma_right: f64,
    }

    #[doc(hidden)]
    impl<T: RealField + Copy> TryFrom<SplitLogNormalArgs> for SplitLogNormal<T> {
        type Error = Error;
        fn try_from(a: SplitLogNormalArgs) -> Result<Self, Error> {
            Self::new(a.peak_force, a.peak_diameter, a.sigma_left, a.sigma_right)
        }
    }
}
