//! MIL-F-8785C Dryden turbulence (low altitude) with exact discrete shaping filters.

use nalgebra::{RealField, Vector3, convert};

use super::{NormalSource, WindField};
use crate::Error;
use crate::checks::{finite, finite3};

/// Scale length and intensity of one Dryden turbulence component.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DrydenAxis {
    /// Scale length L \[m\].
    pub scale_length: f64,
    /// Standard deviation σ \[m/s\].
    pub sigma: f64,
}

/// 1 ft in metres (exact).
const FOOT: f64 = 0.3048;
/// The low-altitude model applies from 10 ft …
const LOW_ALTITUDE_MIN_FT: f64 = 10.0;
/// … to 1000 ft (MIL-F-8785C §3.7.3.2).
const LOW_ALTITUDE_MAX_FT: f64 = 1000.0;

impl DrydenAxis {
    /// MIL-F-8785C (§3.7.3.2, Figs. 10–11) / MIL-HDBK-1797 low-altitude scale lengths and
    /// intensities for the (u, v, w) components at `altitude` \[m\] above ground with
    /// `wind_at_6m` \[m/s\] the mean wind speed at 20 ft (W₂₀; light 15 kt ≈ 7.7 m/s,
    /// moderate 30 kt ≈ 15.4 m/s, severe 45 kt ≈ 23.2 m/s). With h in ft:
    /// L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2, σ_w = 0.1 W₂₀,
    /// σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4.
    ///
    /// Below 10 ft the 10 ft values are used (the handbook's model is not defined there; MATLAB's
    /// Aerospace Blockset does the same), so a drone at 1.5 m gets L_w = 3.05 m, L_u = L_v = 23.1 m.
    /// MIL-HDBK-1797 writes the same spectra with L_v = L_u/2, L_w = h/2 and 2L in the formulas;
    /// these are the MIL-F-8785C lengths that [`Dryden::new`] expects.
    ///
    /// # Errors
    /// [`Error::NonFinite`], [`Error::Negative`] naming the argument, or
    /// [`Error::OutOfRange`]`("altitude")` above 1000 ft (304.8 m; the medium/high-altitude model
    /// is not implemented).
    pub fn low_altitude(altitude: f64, wind_at_6m: f64) -> Result<[Self; 3], Error> {
        finite(&[altitude], "altitude")?;
        finite(&[wind_at_6m], "wind_at_6m")?;
        if altitude < 0.0 {
            return Err(Error::Negative("altitude"));
        }
        if wind_at_6m < 0.0 {
            return Err(Error::Negative("wind_at_6m"));
        }
        let h_ft = altitude / FOOT;
        if h_ft > LOW_ALTITUDE_MAX_FT {
            return Err(Error::OutOfRange("altitude"));
        }
        let h_ft = h_ft.max(LOW_ALTITUDE_MIN_FT);
        let base = 0.177 + 0.000823 * h_ft;
        let l_w = h_ft * FOOT;
        let l_uv = h_ft / num_traits::Float::powf(base, 1.2) * FOOT;
        let sigma_w = 0.1 * wind_at_6m;
        let sigma_uv = sigma_w / num_traits::Float::powf(base, 0.4);
        let uv = Self {
            scale_length: l_uv,
            sigma: sigma_uv,
        };
        Ok([
            uv,
            uv,
            Self {
                scale_length: l_w,
                sigma: sigma_w,
            },
        ])
    }
}

/// The Dryden lateral/vertical form, exactly discretised: a two-state filter with a double pole
/// at −1/T and a zero at −1/(√3 T), its states scaled to unit stationary variance.
#[derive(Debug, Clone, Copy, PartialEq)]
struct DrydenSecondOrder<T: RealField + Copy> {
    /// State transition e^{A Δt} in the scaled states, row-major.
    transition: [[T; 2]; 2],
    /// Lower Cholesky factor of the discrete process-noise covariance, row-major.
    noise: [[T; 2]; 2],
    /// Output row y = c · z.
    output: [T; 2],
    state: [T; 2],
}

impl<T: RealField + Copy> DrydenSecondOrder<T> {
    /// Shape time constant T = L/V, intensity σ and sample period Δt (validated positive).
    ///
    /// ẋ = A x + b ξ with A = [[0, 1], [−a², −2a]], b = (0, 1), a = 1/T and unit white noise ξ;
    /// y = K (a² x₁ + √3 a x₂) has the transfer function K (1 + √3 T s)/(T² (s + a)²), the
    /// Dryden lateral shape. Its stationary covariance is diag(1/(4a³), 1/(4a)), so the scaled
    /// states z = (2a^{3/2} x₁, 2a^{1/2} x₂) are uncorrelated with unit variance and
    /// y = σ (z₁ + √3 z₂)/2 has variance σ². In z, with x = a Δt and e = e^{−x},
    /// Φ = e [[1 + x, x], [−x, 1 − x]], and the discrete noise covariance
    /// ∫₀^Δt e^{Aτ} b bᵀ e^{Aᵀτ} dτ (with e^{Aτ} b = e^{−aτ} (τ, 1 − aτ)) becomes
    /// [[P₃, P₂ − P₃], [P₂ − P₃, 2P₁ − 2P₂ + P₃]], Pₙ = P(n, 2x) the regularised lower incomplete
    /// gamma function: dimensionless, so nothing overflows for any finite positive T and Δt.
    fn new(time_constant: f64, sigma: f64, dt: f64) -> Self {
        use num_traits::Float;
        let x = dt / time_constant;
        let e = Float::exp(-x);
        // e^{−x} x underflows to 0 for x > 745, where e^{−x} x alone would be 0 · inf.
        let transition = if e > 0.0 {
            [[e * (1.0 + x), e * x], [-e * x, e * (1.0 - x)]]
        } else {
            [[0.0; 2]; 2]
        };
        let p1 = regularized_lower_gamma(1, 2.0 * x);
        let p2 = regularized_lower_gamma(2, 2.0 * x);
        let p3 = regularized_lower_gamma(3, 2.0 * x);
        let q11 = p3;
        let q12 = p2 - p3;
        let q22 = 2.0 * p1 - 2.0 * p2 + p3;
        let l11 = Float::sqrt(q11);
        let l21 = if l11 > 0.0 { q12 / l11 } else { 0.0 };
        let l22 = Float::sqrt((q22 - l21 * l21).max(0.0));
        let cv = convert::<f64, T>;
        Self {
            transition: transition.map(|r| r.map(cv)),
            noise: [[cv(l11), T::zero()], [cv(l21), cv(l22)]],
            output: [cv(0.5 * sigma), cv(0.5 * 3.0_f64.sqrt() * sigma)],
            state: [T::zero(); 2],
        }
    }

    fn next_state(&self, n0: T, n1: T) -> [T; 2] {
        let [z0, z1] = self.state;
        let [[p00, p01], [p10, p11]] = self.transition;
        let [[l00, _], [l10, l11]] = self.noise;
        [
            p00 * z0 + p01 * z1 + l00 * n0,
            p10 * z0 + p11 * z1 + l10 * n0 + l11 * n1,
        ]
    }

    fn value(&self) -> T {
        self.output[0] * self.state[0] + self.output[1] * self.state[1]
    }
}

/// The regularised lower incomplete gamma function P(n, x) = 1 − e^{−x} Σ_{k<n} x^k/k! for an
/// integer n ≥ 1 and x ≥ 0; by its series e^{−x} Σ_{k≥n} x^k/k! for x < 1, where the closed
/// form cancels.
fn regularized_lower_gamma(n: u32, x: f64) -> f64 {
    use num_traits::Float;
    if x > 700.0 {
        // e^{−x} x^k/k! < 1e-300 for k ≤ 3 (and x^k alone could overflow).
        return 1.0;
    }
    if x < 1.0 {
        let mut term = 1.0;
        for k in 1..=n {
            term *= x / f64::from(k);
        }
        let mut sum = 0.0;
        let mut k = n;
        // x < 1: the terms fall faster than 1/k!, 40 of them are far below the f64 epsilon.
        while k < n + 40 {
            sum += term;
            k += 1;
            term *= x / f64::from(k);
        }
        Float::exp(-x) * sum
    } else {
        let mut term = 1.0;
        let mut sum = 0.0;
        for k in 0..n {
            if k > 0 {
                term *= x / f64::from(k);
            }
            sum += term;
        }
        1.0 - Float::exp(-x) * sum
    }
}

/// Dryden turbulence (MIL-F-8785C §3.7.2.2 / MIL-HDBK-1797 continuous Dryden form): a mean wind
/// plus three independent components with the one-sided spectra (temporal frequency ω \[rad/s\],
/// T = L/V, ∫₀^∞ Φ dω = σ²)
///
/// ```text
/// Φ_u(ω) = σ_u² (2 T_u/π) / (1 + (T_u ω)²)
/// Φ_v(ω) = σ_v² (T_v/π) (1 + 3 (T_v ω)²) / (1 + (T_v ω)²)²      (Φ_w likewise with T_w, σ_w)
/// ```
///
/// i.e. the shaping filters σ_u √(2T_u/π)/(1 + T_u s) and σ √(T/π)(1 + √3 T s)/(1 + T s)² on unit
/// white noise, with V the speed at which the frozen turbulence field is carried past the vehicle
/// (Taylor's hypothesis; for a hovering drone, its speed relative to the mean wind). Each filter
/// is discretised **exactly** for the sample period Δt (the samples have the continuous process's
/// covariance at every lag, whatever Δt), driven by the caller's [`NormalSource`]: one normal for u,
/// two each for v and w per [`advance`](Self::advance).
///
/// Axes: u is along the horizontal direction of the mean wind (world x when the mean wind is
/// vertical or zero), v horizontal to its left (w × u), w along world z (up). Like
/// [`Turbulence`](super::Turbulence), the field is uniform in space, held between calls of `advance` and starts at
/// the mean (zero deviation), so discard ≈ 5 max(T) of samples for stationary statistics.
///
/// ```
/// use nalgebra::Vector3;
/// use quad_dynamics::{Dryden, DrydenAxis, SplitMix64, WindField};
///
/// // 4 m/s mean wind along world +x, drone at 1.5 m, light turbulence (W₂₀ = 15 kt).
/// let axes = DrydenAxis::low_altitude(1.5, 7.7)?;
/// let mut gust = Dryden::<f64>::new(Vector3::new(4.0, 0.0, 0.0), 4.0, axes, 0.01)?;
/// let mut rng = SplitMix64::new(7);
/// for _ in 0..1000 {
///     gust.advance(&mut rng);
/// }
/// let w = gust.velocity(&Vector3::zeros(), 10.0);
/// assert!((w - Vector3::new(4.0, 0.0, 0.0)).norm() < 10.0 * axes[0].sigma);
/// # Ok::<(), quad_dynamics::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dryden<T: RealField + Copy> {
    mean: Vector3<T>,
    /// World directions of the u and v components.
    axis_u: Vector3<T>,
    axis_v: Vector3<T>,
    u_decay: T,
    u_gain: T,
    u_sigma: T,
    /// Unit-variance state of the u filter.
    u: T,
    v: DrydenSecondOrder<T>,
    w: DrydenSecondOrder<T>,
    axes: [DrydenAxis; 3],
    airspeed: f64,
}

impl<T: RealField + Copy> Dryden<T> {
    /// Turbulence around `mean` (world) \[m/s\] swept past at `airspeed` V \[m/s\], with the
    /// (u, v, w) scale lengths and intensities `axes` (e.g. [`DrydenAxis::low_altitude`]) and
    /// sample period `dt` \[s\].
    ///
    /// # Errors
    /// [`Error::NonFinite`] / [`Error::Negative`] / [`Error::NonPositive`] naming the argument
    /// (`scale_length` and `sigma` for the axes).
    pub fn new(
        mean: Vector3<f64>,
        airspeed: f64,
        axes: [DrydenAxis; 3],
        dt: f64,
    ) -> Result<Self, Error> {
        use num_traits::Float;
        finite(mean.as_slice(), "mean")?;
        for (name, v) in [("airspeed", airspeed), ("dt", dt)] {
            finite(&[v], name)?;
            if v <= 0.0 {
                return Err(Error::NonPositive(name));
            }
        }
        for a in &axes {
            finite(&[a.scale_length], "scale_length")?;
            finite(&[a.sigma], "sigma")?;
            if a.scale_length <= 0.0 {
                return Err(Error::NonPositive("scale_length"));
            }
            if a.sigma < 0.0 {
                return Err(Error::Negative("sigma"));
            }
        }
        let [ax_u, ax_v, ax_w] = axes;
        let horizontal = Float::hypot(mean.x, mean.y);
        let (ux, uy) = if horizontal > 0.0 {
            (mean.x / horizontal, mean.y / horizontal)
        } else {
            (1.0, 0.0)
        };
        let t_u = ax_u.scale_length / airspeed;
        // z_{k+1} = a z_k + √(1 − a²) n_k, a = e^{−Δt/T_u}, u = σ_u z: exact for the first-order
        // form, with a unit-variance state.
        let decay = Float::exp(-dt / t_u);
        let gain = Float::sqrt(-Float::exp_m1(-2.0 * dt / t_u));
        let cv = convert::<f64, T>;
        let gust = Self {
            mean: mean.map(cv),
            axis_u: Vector3::new(cv(ux), cv(uy), T::zero()),
            axis_v: Vector3::new(cv(-uy), cv(ux), T::zero()),
            u_decay: cv(decay),
            u_gain: cv(gain),
            u_sigma: cv(ax_u.sigma),
            u: T::zero(),
            v: DrydenSecondOrder::new(ax_v.scale_length / airspeed, ax_v.sigma, dt),
            w: DrydenSecondOrder::new(ax_w.scale_length / airspeed, ax_w.sigma, dt),
            axes,
            airspeed,
        };
        // Only an intensity or mean beyond the scalar's range can fail here (e.g. 1e39 in f32).
        // The filters' other coefficients are dimensionless and bounded whatever T and Δt:
        // e^{−x}, √(1 − e^{−2x}), e^{−x}(1 ± x), e^{−x}x and the square roots of the
        // regularised gammas all lie in [−1, 1] (x = Δt/T is 0 or +∞ at worst, never NaN), and
        // the outputs are σ/2 and σ√3/2, below the 8σ checked here
        // (tests/quad_dynamics/dryden_turbulence.rs, `absurd_draws_never_enter_the_state`).
        let mean_ok = gust.mean.iter().all(|x| x.is_finite());
        let sigma_ok = axes.iter().all(|a| cv(8.0 * a.sigma).is_finite());
        if !mean_ok {
            return Err(Error::OutOfRange("mean"));
        }
        if !sigma_ok {
            return Err(Error::OutOfRange("sigma"));
        }
        Ok(gust)
    }

    /// Moves the filters one sample period forward, drawing five standard normals from `normal`
    /// (u, then two for v, then two for w). A non-finite draw counts as 0, and a step whose
    /// result would not be finite (absurd draws) leaves the field where it was, so NaN or inf
    /// never enters the state.
    pub fn advance<N: NormalSource<T> + ?Sized>(&mut self, normal: &mut N) {
        let mut draw = || {
            let n = normal.standard_normal();
            if n.is_finite() { n } else { T::zero() }
        };
        let nu = draw();
        let (nv0, nv1) = (draw(), draw());
        let (nw0, nw1) = (draw(), draw());
        let u = self.u * self.u_decay + self.u_gain * nu;
        let v = self.v.next_state(nv0, nv1);
        let w = self.w.next_state(nw0, nw1);
        let mut next = *self;
        next.u = u;
        next.v.state = v;
        next.w.state = w;
        let ok = [u, v[0], v[1], w[0], w[1]].iter().all(|x| x.is_finite())
            && next.components().iter().all(|x| x.is_finite())
            && finite3(&next.velocity_now());
        if ok {
            *self = next;
        }
    }

    /// The current (u, v, w) components \[m/s\] along the turbulence axes (see the type docs).
    #[must_use]
    pub fn components(&self) -> Vector3<T> {
        Vector3::new(self.u_sigma * self.u, self.v.value(), self.w.value())
    }

    /// The current deviation from the mean in world axes \[m/s\].
    #[must_use]
    pub fn deviation(&self) -> Vector3<T> {
        let c = self.components();
        self.axis_u * c.x + self.axis_v * c.y + Vector3::z() * c.z
    }

    fn velocity_now(&self) -> Vector3<T> {
        self.mean + self.deviation()
    }

    /// The analytic one-sided spectrum of component `axis` (0 = u, 1 = v, 2 = w) at temporal
    /// frequency `omega` \[rad/s\], in (m/s)²/(rad/s); 0 for another index.
    #[must_use]
    pub fn spectrum(&self, axis: usize, omega: f64) -> f64 {
        let Some(a) = self.axes.get(axis) else {
            return 0.0;
        };
        let t = a.scale_length / self.airspeed;
        let x2 = (t * omega) * (t * omega);
        let s2 = a.sigma * a.sigma;
        if axis == 0 {
            s2 * 2.0 * t / core::f64::consts::PI / (1.0 + x2)
        } else {
            s2 * t / core::f64::consts::PI * (1.0 + 3.0 * x2) / ((1.0 + x2) * (1.0 + x2))
        }
    }
}

impl<T: RealField + Copy> WindField<T> for Dryden<T> {
    fn velocity(&self, _position: &Vector3<T>, _t: T) -> Vector3<T> {
        self.velocity_now()
    }
}

#[cfg(test)]
mod tests {
    use num_traits::Float;

    use super::regularized_lower_gamma;

    /// `P(n, x)` against closed forms where they do not cancel (x ≥ 1) and a long series with
    /// the exact first term where they do (x < 1), for n = 1, 2, 3 on both sides of the switch.
    #[test]
    fn the_regularised_lower_gamma_matches_its_closed_forms_and_series() {
        fn series(n: u32, x: f64) -> f64 {
            let mut term = (1..=n).fold(1.0, |t, k| t * x / f64::from(k));
            let mut sum = 0.0;
            for k in n + 1..n + 80 {
                sum += term;
                term *= x / f64::from(k);
            }
            Float::exp(-x) * sum
        }
        for x in [1.0_f64, 1.5, 2.5, 8.0, 50.0, 300.0] {
            let e = Float::exp(-x);
            let closed = [
                1.0 - e,
                1.0 - e * (1.0 + x),
                1.0 - e * (1.0 + x + 0.5 * x * x),
            ];
            for (n, want) in (1..=3).zip(closed) {
                let got = regularized_lower_gamma(n, x);
                assert!(
                    Float::abs(got - want) <= 1e-14 * want,
                    "P({n}, {x}) = {got}, want {want}"
                );
            }
        }
        for x in [1e-6_f64, 1e-3, 0.3, 0.999] {
            for n in 1..=3 {
                let (got, want) = (regularized_lower_gamma(n, x), series(n, x));
                assert!(
                    Float::abs(got - want) <= 1e-14 * want,
                    "P({n}, {x}) = {got}, want {want}"
                );
            }
        }
        // x = 1 takes the closed form (the series is for x < 1; at x = 1 the two differ in the
        // last bits): equal to the last bit.
        let e1 = Float::exp(-1.0_f64);
        assert_eq!(regularized_lower_gamma(1, 1.0), 1.0 - e1);
        assert_eq!(regularized_lower_gamma(2, 1.0), 1.0 - e1 * 2.0);
        assert_eq!(regularized_lower_gamma(3, 1.0), 1.0 - e1 * 2.5);
        assert_eq!(regularized_lower_gamma(3, 0.0), 0.0);
        assert_eq!(regularized_lower_gamma(2, 701.0), 1.0);
        // Far beyond it, where `x^k` would overflow, and at infinity (a zero time constant).
        for n in 1..=3 {
            assert_eq!(regularized_lower_gamma(n, 1e300), 1.0);
            assert_eq!(regularized_lower_gamma(n, f64::INFINITY), 1.0);
        }
        // Just below the cut-off the closed form is 1 to rounding too.
        assert!(Float::abs(regularized_lower_gamma(3, 699.0) - 1.0) < 1e-15);
    }
}
