//! Tuning helpers: one procedure for all three controllers (PID, standard-EHGO loop,
//! cascaded-EHGO loop), plus the checks the theory asks for.
//!
//! The procedure, per axis of a double integrator `m ÿ = u + f`:
//! 1. pick the closed-loop bandwidth `ω` and damping `ζ` (or two real poles);
//! 2. the saturated law gets [`pd_from_bandwidth`] (`kp = ω²`, `kd = 2ζω`, acceleration
//!    gains; the law multiplies by `m0`);
//! 3. the PID gets [`pid_from_bandwidth`] with the **same** `(ω, ζ)` and a third real pole at
//!    `ω/α` for the integral (force gains, `m0` included);
//! 4. the observers get `ε` from [`epsilon_from_bandwidth`] (the observer a fixed ratio faster
//!    than the loop), checked against noise with [`epsilon_star_velocity`] /
//!    [`epsilon_star_disturbance`] and against the mass uncertainty with
//!    [`check_sampled_loop`];
//! 5. `B` per axis from [`min_bound`] plus a margin.
//!
//! Everything here runs at design time in `f64` (transcendental functions allowed).

use num_traits::Float;

use crate::checks::positive;
use crate::error::Error;

/// A derived result, refused when it overflowed (`pd_from_bandwidth(1e300, 1)` would be `∞`)
/// or underflowed to zero where it must be positive.
fn derived(value: f64, name: &'static str) -> Result<f64, Error> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NonFinite(name))
    }
}

/// A derived result that must be finite and strictly positive.
fn derived_positive(value: f64, name: &'static str) -> Result<f64, Error> {
    if derived(value, name)? > 0.0 {
        Ok(value)
    } else {
        Err(Error::OutOfRange(name))
    }
}

/// PD (state-feedback) gains of the saturated law, acceleration units.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdGains {
    /// `kp` \[1/s²\] (`= −k1` in the paper).
    pub kp: f64,
    /// `kd` \[1/s\] (`= −k2` in the paper).
    pub kd: f64,
}

/// PID gains in output (force) units, for a nominal mass `m0`.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidGains {
    /// `kp` \[N/m\].
    pub kp: f64,
    /// `ki` \[N/(m·s)\].
    pub ki: f64,
    /// `kd` \[N·s/m\].
    pub kd: f64,
}

/// `s² + kd·s + kp = s² + 2ζω·s + ω²`: `kp = ω²`, `kd = 2ζω`.
///
/// # Errors
/// [`Error::NonPositive`]/[`Error::NonFinite`] for `omega` \[rad/s\] or `zeta` \[-\].
pub fn pd_from_bandwidth(omega: f64, zeta: f64) -> Result<PdGains, Error> {
    let omega = positive(omega, "omega")?;
    let zeta = positive(zeta, "zeta")?;
    Ok(PdGains {
        kp: derived_positive(omega * omega, "kp")?,
        kd: derived_positive(2.0 * zeta * omega, "kd")?,
    })
}

/// `s² + kd·s + kp = (s − p1)(s − p2)` for two real poles `p1, p2 < 0` \[1/s\]:
/// `kp = p1·p2`, `kd = −(p1 + p2)`. The reference test's `K = (−6, −5)` is poles `−2, −3`.
///
/// # Errors
/// [`Error::NonFinite`]`("pole")`, or [`Error::NotHurwitz`]`("pole")` for a pole `≥ 0`.
pub fn pd_from_poles(p1: f64, p2: f64) -> Result<PdGains, Error> {
    if !(p1.is_finite() && p2.is_finite()) {
        return Err(Error::NonFinite("pole"));
    }
    if !(p1 < 0.0 && p2 < 0.0) {
        return Err(Error::NotHurwitz("pole"));
    }
    Ok(PdGains {
        kp: derived_positive(p1 * p2, "kp")?,
        kd: derived_positive(-(p1 + p2), "kd")?,
    })
}

/// PID gains placing the closed loop of `m0·ÿ = u` at
/// `(s² + 2ζω·s + ω²)(s + ω/α)`: the PD pair of [`pd_from_bandwidth`] plus a slower real
/// pole `ω/α` for the integral (`α ≥ 1`; `α = 1`, `ζ = 1` is the triple pole `(s + ω)³`).
/// From `m0 s³ + kd s² + kp s + ki`:
/// `kd = m0(2ζω + ω/α)`, `kp = m0(ω² + 2ζω²/α)`, `ki = m0·ω³/α`.
///
/// # Errors
/// [`Error::NonPositive`]/[`Error::NonFinite`] for `m0` \[kg\], `omega`, `zeta`, `alpha`.
pub fn pid_from_bandwidth(m0: f64, omega: f64, zeta: f64, alpha: f64) -> Result<PidGains, Error> {
    let m0 = positive(m0, "m0")?;
    let omega = positive(omega, "omega")?;
    let zeta = positive(zeta, "zeta")?;
    let alpha = positive(alpha, "alpha")?;
    let p3 = omega / alpha;
    Ok(PidGains {
        kp: derived_positive(m0 * (omega * omega + 2.0 * zeta * omega * p3), "kp")?,
        ki: derived_positive(m0 * omega * omega * p3, "ki")?,
        kd: derived_positive(m0 * (2.0 * zeta * omega + p3), "kd")?,
    })
}

/// The triple pole `(s + ω)³`: [`pid_from_bandwidth`]`(m0, ω, 1, 1)`, i.e.
/// `kp = 3m0ω²`, `ki = m0ω³`, `kd = 3m0ω`.
///
/// # Errors
/// As [`pid_from_bandwidth`].
pub fn pid_triple_pole(m0: f64, omega: f64) -> Result<PidGains, Error> {
    pid_from_bandwidth(m0, omega, 1.0, 1.0)
}

/// The observer parameter `ε = l2/(ratio·ω)` \[s\]: the observer's slower open-loop stage
/// pole `l2/ε` sits `ratio` times faster than the loop bandwidth `ω` (separation needs
/// `ratio` well above 1; 5–20 is usual, limited by noise, see [`epsilon_star_disturbance`]).
/// With `l1 = 4·l2` the unsaturated closed-loop fast pair is then a double pole at
/// `−l1/(2ε) = −2·ratio·ω` (`observer-math` §3.4).
///
/// # Errors
/// [`Error::NonPositive`]/[`Error::NonFinite`] for `l2`, `ratio`, `omega`.
pub fn epsilon_from_bandwidth(l2: f64, ratio: f64, omega: f64) -> Result<f64, Error> {
    let l2 = positive(l2, "l2")?;
    let ratio = positive(ratio, "ratio")?;
    let omega = positive(omega, "omega")?;
    positive(l2 / (ratio * omega), "epsilon")
}

/// `true` when `s² + kd·s + kp` is Hurwitz (`kp > 0`, `kd > 0`), i.e. the paper's
/// `E = [[0, 1], [−kp, −kd]]` is Hurwitz.
#[must_use]
pub fn is_hurwitz_pd(kp: f64, kd: f64) -> bool {
    kp.is_finite() && kd.is_finite() && kp > 0.0 && kd > 0.0
}

/// The largest polynomial degree [`is_hurwitz`] handles.
pub const MAX_DEGREE: usize = 8;

/// `true` when the polynomial `c[0]·sⁿ + c[1]·sⁿ⁻¹ + … + c[n]` (descending powers, `n ≤ 8`)
/// has all its roots in the open left half plane (Routh–Hurwitz, strict: every entry of the
/// first column has the sign of `c[0]`). `false` for non-finite coefficients, a zero leading
/// coefficient, an empty slice or a degree above [`MAX_DEGREE`].
#[must_use]
pub fn is_hurwitz(coefficients: &[f64]) -> bool {
    let n = coefficients.len();
    if n == 0 || n > MAX_DEGREE + 1 || !coefficients.iter().all(|c| c.is_finite()) {
        return false;
    }
    let lead = coefficients.first().copied().unwrap_or(0.0);
    if lead == 0.0 {
        return false;
    }
    let sign = lead.signum();
    // The two current rows of the Routh array, normalised so the leading coefficient is > 0.
    let mut upper = [0.0_f64; MAX_DEGREE / 2 + 2];
    let mut lower = [0.0_f64; MAX_DEGREE / 2 + 2];
    for (i, c) in coefficients.iter().enumerate() {
        let row = if i % 2 == 0 { &mut upper } else { &mut lower };
        if let Some(slot) = row.get_mut(i / 2) {
            *slot = sign * c;
        }
    }
    // n − 1 more rows after the first.
    for _ in 1..n {
        let pivot = lower.first().copied().unwrap_or(0.0);
        if pivot.is_nan() || pivot <= 0.0 {
            return false;
        }
        let head = upper.first().copied().unwrap_or(0.0);
        let mut next = [0.0_f64; MAX_DEGREE / 2 + 2];
        for (j, slot) in next.iter_mut().enumerate() {
            let a = upper.get(j + 1).copied().unwrap_or(0.0);
            let b = lower.get(j + 1).copied().unwrap_or(0.0);
            *slot = (pivot * a - head * b) / pivot;
        }
        upper = lower;
        lower = next;
    }
    true
}

/// The sampled cascaded loop's margin `r·β2` with `r = m0/m` and `β2 = 1 − e^(−h·l2/ε)`
/// (matched pole); stable iff it is below 2 (`observer-math` §4.2, Jury test of the
/// unsaturated error subsystem).
///
/// # Errors
/// [`Error::NonPositive`]/[`Error::NonFinite`] naming the parameter.
pub fn sampled_loop_margin(
    mass_ratio: f64,
    l2: f64,
    epsilon: f64,
    sample_period: f64,
) -> Result<f64, Error> {
    let r = positive(mass_ratio, "mass_ratio")?;
    let l2 = positive(l2, "l2")?;
    let eps = positive(epsilon, "epsilon")?;
    let h = positive(sample_period, "sample_period")?;
    derived(
        r * ehgo::Discretization::MatchedPole.beta(derived(h * l2 / eps, "h·l2/epsilon")?),
        "margin",
    )
}

/// The largest `m0/m` the sampled cascaded loop tolerates: `2/β2`.
///
/// # Errors
/// As [`sampled_loop_margin`].
pub fn max_mass_ratio(l2: f64, epsilon: f64, sample_period: f64) -> Result<f64, Error> {
    derived_positive(
        2.0 / sampled_loop_margin(1.0, l2, epsilon, sample_period)?,
        "max_mass_ratio",
    )
}

/// Checks `(m0/m)·β2 < 2` for the worst expected mass ratio. The same check at observer
/// construction: `ehgo::CascadedEhgoParams::with_max_gain_ratio`.
///
/// # Errors
/// [`Error::SampledLoopUnstable`], or a parameter error.
pub fn check_sampled_loop(
    mass_ratio: f64,
    l2: f64,
    epsilon: f64,
    sample_period: f64,
) -> Result<(), Error> {
    if sampled_loop_margin(mass_ratio, l2, epsilon, sample_period)? < 2.0 {
        Ok(())
    } else {
        Err(Error::SampledLoopUnstable)
    }
}

/// `c3(l1, l2)`: the peak-to-peak gain of noise into `x̂3` is `c3·l1·l2/ε²`
/// (`observer-math` §5.1; `c3(1, 1) = 2 + 2e⁻²`).
///
/// # Errors
/// [`Error::NonPositive`]/[`Error::NonFinite`] for `l1`, `l2`.
pub fn noise_constant_c3(l1: f64, l2: f64) -> Result<f64, Error> {
    let p1 = positive(l1, "l1")?;
    let p2 = positive(l2, "l2")?;
    if ((p2 - p1) / p1).abs() < 1e-9 {
        return Ok(2.0 + 2.0 * Float::exp(-2.0));
    }
    let t = 2.0 * Float::ln(p2 / p1) / (p2 - p1);
    let r = 1.0 + (p1 * Float::exp(-p1 * t) - p2 * Float::exp(-p2 * t)) / (p2 - p1);
    derived_positive(2.0 * r, "c3")
}

/// The `ε` minimising the velocity error bound `(ε/l1)·A + 2·l1·N/ε`:
/// `ε* = l1·√(2N/A)`, for noise amplitude `N` \[m\] and acceleration bound `A` \[m/s²\]
/// (`observer-math` §5.2).
///
/// # Errors
/// [`Error::NonPositive`]/[`Error::NonFinite`] naming the parameter.
pub fn epsilon_star_velocity(l1: f64, noise: f64, acceleration: f64) -> Result<f64, Error> {
    let l1 = positive(l1, "l1")?;
    let noise = positive(noise, "noise")?;
    let acceleration = positive(acceleration, "acceleration")?;
    derived_positive(l1 * Float::sqrt(2.0 * noise / acceleration), "epsilon")
}

/// The `ε` minimising the disturbance error bound `ε(1/l1 + 1/l2)·D + c3·l1·l2·N/ε²`:
/// `ε* = (2·c3·l1·l2·N / ((1/l1 + 1/l2)·D))^(1/3)`, for noise amplitude `N` \[m\] and a bound
/// `D` on the disturbance rate `|ẋ3|` \[m/s³\] (`observer-math` §5.2). The usual HGO rule
/// `ε ∝ N^(1/(ρ+1))`.
///
/// # Errors
/// [`Error::NonPositive`]/[`Error::NonFinite`] naming the parameter.
pub fn epsilon_star_disturbance(
    l1: f64,
    l2: f64,
    noise: f64,
    disturbance_rate: f64,
) -> Result<f64, Error> {
    let c3 = noise_constant_c3(l1, l2)?;
    let noise = positive(noise, "noise")?;
    let d = positive(disturbance_rate, "disturbance_rate")?;
    derived_positive(
        Float::cbrt(2.0 * c3 * l1 * l2 * noise / ((1.0 / l1 + 1.0 / l2) * d)),
        "epsilon",
    )
}

/// The smallest saturation level `B` \[N\] of an axis that leaves the law unsaturated over
/// the operating set (`observer-math` §3.5 #13): `m0·(kp·|e|max + kd·|ė|max + |r̈|max + |x3|max)`,
/// where `x3` includes everything the law cancels: the disturbance and, on a vertical axis
/// without a known acceleration, gravity (hover thrust `m0·g`). Add a margin (×1.2–1.5) and
/// keep the result within the actuator's authority.
///
/// # Errors
/// [`Error::NonPositive`]/[`Error::NonFinite`] for `m0`, `kp`, `kd`; [`Error::NonFinite`]
/// for a range (their signs are ignored); [`Error::NonFinite`]`("bound")` when the bound
/// overflows.
pub fn min_bound(
    m0: f64,
    gains: PdGains,
    position_error: f64,
    velocity_error: f64,
    reference_acceleration: f64,
    disturbance: f64,
) -> Result<f64, Error> {
    let m0 = positive(m0, "m0")?;
    let kp = positive(gains.kp, "kp")?;
    let kd = positive(gains.kd, "kd")?;
    let e = crate::checks::non_negative(position_error.abs(), "position_error")?;
    let v = crate::checks::non_negative(velocity_error.abs(), "velocity_error")?;
    let a = crate::checks::non_negative(reference_acceleration.abs(), "reference_acceleration")?;
    let d = crate::checks::non_negative(disturbance.abs(), "disturbance")?;
    derived(m0 * (kp * e + kd * v + a + d), "bound")
}
