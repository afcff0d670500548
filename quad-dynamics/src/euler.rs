//! The paper's Euler-angle attitude model M(η) η̈ + C(η, η̇) η̇ = τ, with ZYX angles
//! η = \[φ, θ, ψ\] (roll about body x, pitch about y, yaw about world z; R = R_z(ψ) R_y(θ) R_x(φ)).
//!
//! * W(η) maps Euler rates to body rates, ω = W η̇.
//! * M(η) = Wᵀ J W is the kinetic-energy metric (T = ½ η̇ᵀ M η̇).
//! * C(η, η̇) is built from the Christoffel symbols of M, so Ṁ − 2C is skew-symmetric.
//! * τ is the generalised torque conjugate to η: τ = Wᵀ τ_body (see [`generalized_torque`]).
//!
//! The model is singular at θ = ±90° (det W = cos θ).

use nalgebra::{Matrix3, RealField, UnitQuaternion, Vector3, convert};

use crate::Error;
use crate::checks::finite;
use crate::integrator::{Integrable, rk4_step};

/// ZYX Euler angles \[φ, θ, ψ\] \[rad\] → attitude (body → world).
#[must_use]
pub fn euler_to_quaternion<T: RealField + Copy>(eta: &Vector3<T>) -> UnitQuaternion<T> {
    UnitQuaternion::from_euler_angles(eta.x, eta.y, eta.z)
}

/// Attitude → ZYX Euler angles \[φ, θ, ψ\] \[rad\], with θ ∈ \[−π/2, π/2\] and φ, ψ ∈ (−π, π].
#[must_use]
pub fn quaternion_to_euler<T: RealField + Copy>(q: &UnitQuaternion<T>) -> Vector3<T> {
    let (r, p, y) = q.euler_angles();
    Vector3::new(r, p, y)
}

/// W(η): body rates ω = W(η) η̇.
#[must_use]
pub fn euler_rate_matrix<T: RealField + Copy>(eta: &Vector3<T>) -> Matrix3<T> {
    let (sp, cp) = eta.x.sin_cos();
    let (st, ct) = eta.y.sin_cos();
    let z = T::zero();
    let o = T::one();
    Matrix3::new(o, z, -st, z, cp, sp * ct, z, -sp, cp * ct)
}

/// ∂W/∂φ and ∂W/∂θ (W does not depend on ψ).
fn euler_rate_partials<T: RealField + Copy>(eta: &Vector3<T>) -> (Matrix3<T>, Matrix3<T>) {
    let (sp, cp) = eta.x.sin_cos();
    let (st, ct) = eta.y.sin_cos();
    let z = T::zero();
    let d_phi = Matrix3::new(z, z, z, z, -sp, cp * ct, z, -cp, -sp * ct);
    let d_theta = Matrix3::new(z, z, -ct, z, z, -sp * st, z, z, -cp * st);
    (d_phi, d_theta)
}

/// Ẇ = ∂W/∂φ φ̇ + ∂W/∂θ θ̇.
#[must_use]
pub fn euler_rate_matrix_derivative<T: RealField + Copy>(
    eta: &Vector3<T>,
    eta_dot: &Vector3<T>,
) -> Matrix3<T> {
    let (dp, dt) = euler_rate_partials(eta);
    dp * eta_dot.x + dt * eta_dot.y
}

/// M(η) = Wᵀ J W for the body inertia tensor `j` \[kg·m²\].
#[must_use]
pub fn inertia_matrix<T: RealField + Copy>(eta: &Vector3<T>, j: &Matrix3<T>) -> Matrix3<T> {
    let w = euler_rate_matrix(eta);
    w.transpose() * j * w
}

/// ∂M/∂η_k for k = φ, θ, ψ.
fn inertia_partials<T: RealField + Copy>(eta: &Vector3<T>, j: &Matrix3<T>) -> [Matrix3<T>; 3] {
    let w = euler_rate_matrix(eta);
    let (dp, dt) = euler_rate_partials(eta);
    let sym = |d: Matrix3<T>| {
        let a = d.transpose() * j * w;
        a + a.transpose()
    };
    [sym(dp), sym(dt), Matrix3::zeros()]
}

/// Ṁ(η, η̇) = Σ_k ∂M/∂η_k η̇_k.
#[must_use]
pub fn inertia_matrix_derivative<T: RealField + Copy>(
    eta: &Vector3<T>,
    eta_dot: &Vector3<T>,
    j: &Matrix3<T>,
) -> Matrix3<T> {
    let [d0, d1, _] = inertia_partials(eta, j);
    d0 * eta_dot.x + d1 * eta_dot.y
}

/// C(η, η̇) from the Christoffel symbols of M:
/// C_ij = Σ_k ½ (∂M_ij/∂η_k + ∂M_ik/∂η_j − ∂M_jk/∂η_i) η̇_k, i.e. C = ½ (Ṁ + G − Gᵀ) with
/// G = \[∂M/∂φ η̇, ∂M/∂θ η̇, ∂M/∂ψ η̇\] (columns). Hence Ṁ − 2C = Gᵀ − G is skew-symmetric, and
/// C η̇ = Wᵀ (J Ẇ η̇ + ω × J ω) with ω = W η̇.
#[must_use]
pub fn coriolis_matrix<T: RealField + Copy>(
    eta: &Vector3<T>,
    eta_dot: &Vector3<T>,
    j: &Matrix3<T>,
) -> Matrix3<T> {
    let [d0, d1, d2] = inertia_partials(eta, j);
    let m_dot = d0 * eta_dot.x + d1 * eta_dot.y + d2 * eta_dot.z;
    let g = Matrix3::from_columns(&[d0 * eta_dot, d1 * eta_dot, d2 * eta_dot]);
    (m_dot + g - g.transpose()) * convert::<f64, T>(0.5)
}

/// The generalised torque conjugate to η for a body torque τ_body \[N·m\]: τ = W(η)ᵀ τ_body.
#[must_use]
pub fn generalized_torque<T: RealField + Copy>(
    eta: &Vector3<T>,
    tau_body: &Vector3<T>,
) -> Vector3<T> {
    euler_rate_matrix(eta).transpose() * tau_body
}

/// Euler angles and their rates.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EulerState<T: RealField + Copy> {
    /// η = \[φ, θ, ψ\] \[rad\].
    pub angles: Vector3<T>,
    /// η̇ \[rad/s\].
    pub rates: Vector3<T>,
}

impl<T: RealField + Copy> Integrable<T> for EulerState<T> {
    fn axpy(&self, h: T, k: &Self) -> Self {
        EulerState {
            angles: self.angles + k.angles * h,
            rates: self.rates + k.rates * h,
        }
    }
}

/// The torque driving an [`EulerModel`] step, held constant over the step.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum EulerTorque<T: RealField + Copy> {
    /// A generalised torque τ (the paper's right-hand side).
    Generalized(Vector3<T>),
    /// A body-axes torque τ_body \[N·m\]; τ = W(η)ᵀ τ_body is re-evaluated at every stage (this is
    /// what matches the quaternion model with a constant body torque).
    Body(Vector3<T>),
}

/// The stated range of the angles given to [`EulerModel::step`]: `|η_i| ≤ 1e4` rad.
pub const ANGLE_LIMIT: f64 = 1e4;
/// The stated range of the rates: `|η̇_i| ≤ 1e4` rad/s.
pub const RATE_LIMIT: f64 = 1e4;
/// The stated range of the torque components: `|τ_i| ≤ 1e6` N·m.
pub const TORQUE_LIMIT: f64 = 1e6;
/// The longest step: 1 s.
pub const MAX_STEP: f64 = 1.0;

/// `Err(OutOfRange(name))` unless every component is within `±limit` (NaN fails too).
fn in_range<T: RealField + Copy>(
    v: &Vector3<T>,
    limit: f64,
    name: &'static str,
) -> Result<(), Error> {
    let limit: T = convert(limit);
    if v.iter().all(|x| x.abs() <= limit) {
        Ok(())
    } else if v.iter().all(|x| x.is_finite()) {
        Err(Error::OutOfRange(name))
    } else {
        Err(Error::NonFinite(name))
    }
}

/// Integrator for M(η) η̈ + C(η, η̇) η̇ = τ (classic RK4), the cross-check of the quaternion model's
/// attitude and the attitude controller's nominal model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerModel<T: RealField + Copy> {
    inertia: Matrix3<T>,
}

impl<T: RealField + Copy> EulerModel<T> {
    /// A model with body inertia tensor `inertia` \[kg·m²\] (symmetric positive definite).
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] (`"inertia"`: not symmetric or not positive
    /// definite).
    pub fn new(inertia: Matrix3<f64>) -> Result<Self, Error> {
        finite(inertia.as_slice(), "inertia")?;
        if (inertia - inertia.transpose()).amax() > 1e-12 * inertia.amax() {
            return Err(Error::OutOfRange("inertia"));
        }
        if inertia.cholesky().is_none() {
            return Err(Error::OutOfRange("inertia"));
        }
        // Checked in T as well: 1e-46 is zero in f32, 1e39 is infinite.
        let mut j = Matrix3::<T>::zeros();
        for (o, &v) in j.iter_mut().zip(inertia.iter()) {
            *o = crate::checks::in_type::<T>(v, "inertia")?;
        }
        if j.cholesky().is_none() {
            return Err(Error::OutOfRange("inertia"));
        }
        // The largest angular acceleration the stated ranges allow must be finite in T.
        let (t_max, _) = crate::checks::float_limits::<T>();
        let inverse = inertia.try_inverse().ok_or(Error::OutOfRange("inertia"))?;
        let worst = inverse.amax() * (TORQUE_LIMIT + inertia.amax() * RATE_LIMIT * RATE_LIMIT);
        if !(worst.is_finite() && worst <= t_max / 1e12) {
            return Err(Error::OutOfRange("inertia"));
        }
        Ok(Self { inertia: j })
    }

    /// A model with the diagonal inertia of `params`.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn from_params(params: &crate::QuadParams) -> Result<Self, Error> {
        let [a, b, c] = params.inertia;
        Self::new(Matrix3::from_diagonal(&Vector3::new(a, b, c)))
    }

    /// The inertia tensor J.
    #[must_use]
    pub fn inertia(&self) -> &Matrix3<T> {
        &self.inertia
    }

    /// η̈ = M⁻¹ (τ − C η̇).
    ///
    /// # Errors
    /// [`Error::OutOfRange`]`("rates")` when `τ − C η̇` is not finite (a non-finite or absurd
    /// torque or rate), [`Error::Singular`] when M(η) is not positive definite (θ at or
    /// numerically near ±90°) or the solution is not finite.
    pub fn acceleration(
        &self,
        state: &EulerState<T>,
        tau: &Vector3<T>,
    ) -> Result<Vector3<T>, Error> {
        let m = inertia_matrix(&state.angles, &self.inertia);
        let c = coriolis_matrix(&state.angles, &state.rates, &self.inertia);
        let rhs = tau - c * state.rates;
        if !rhs.iter().all(|x| x.is_finite()) {
            // τ − C η̇ overflowed: the rates or the torque are too large, M is fine.
            return Err(Error::OutOfRange("rates"));
        }
        let acc = m.cholesky().ok_or(Error::Singular("M(eta)"))?.solve(&rhs);
        if acc.iter().all(|x| x.is_finite()) {
            Ok(acc)
        } else {
            Err(Error::Singular("M(eta)"))
        }
    }

    fn deriv(&self, s: &EulerState<T>, torque: &EulerTorque<T>) -> Result<EulerState<T>, Error> {
        let tau = match torque {
            EulerTorque::Generalized(t) => *t,
            EulerTorque::Body(tb) => generalized_torque(&s.angles, tb),
        };
        Ok(EulerState {
            angles: s.rates,
            rates: self.acceleration(s, &tau)?,
        })
    }

    /// One RK4 step of length `dt` \[s\].
    ///
    /// Stated ranges: `|η_i| ≤` [`ANGLE_LIMIT`], `|η̇_i| ≤` [`RATE_LIMIT`], `|τ_i| ≤`
    /// [`TORQUE_LIMIT`] (for [`EulerTorque::Body`] the body torque), `0 < dt ≤` [`MAX_STEP`].
    /// An `Ok` result is always finite and within the angle and rate ranges.
    ///
    /// # Errors
    /// [`Error::Singular`] near θ = ±90° (the state is not advanced), [`Error::NonPositive`] /
    /// [`Error::NonFinite`] / [`Error::OutOfRange`] naming `"dt"`, `"angles"`, `"rates"` or
    /// `"torque"` for an input outside its range, and [`Error::OutOfRange`]`("dt")` when the
    /// step would leave the state ranges (the step is too long for this state: split it).
    pub fn step(
        &self,
        state: &EulerState<T>,
        torque: &EulerTorque<T>,
        dt: T,
    ) -> Result<EulerState<T>, Error> {
        finite(&[dt], "dt")?;
        if dt <= T::zero() {
            return Err(Error::NonPositive("dt"));
        }
        if dt > convert(MAX_STEP) {
            return Err(Error::OutOfRange("dt"));
        }
        in_range(&state.angles, ANGLE_LIMIT, "angles")?;
        in_range(&state.rates, RATE_LIMIT, "rates")?;
        match torque {
            EulerTorque::Generalized(t) | EulerTorque::Body(t) => {
                in_range(t, TORQUE_LIMIT, "torque")?
            }
        }
        let next = rk4_step(state, T::zero(), dt, |s, _| self.deriv(s, torque))?;
        if in_range(&next.angles, ANGLE_LIMIT, "dt").is_ok()
            && in_range(&next.rates, RATE_LIMIT, "dt").is_ok()
        {
            Ok(next)
        } else {
            Err(Error::OutOfRange("dt"))
        }
    }

    /// Euler state of a quaternion-model attitude and body rate (η̇ = W⁻¹ ω).
    ///
    /// The attitude's coordinates are normalised first (scaled by their largest magnitude, so
    /// that no square overflows or underflows): any finite non-zero quaternion, of any norm,
    /// gives the angles of its direction. An `Ok` state is always finite.
    ///
    /// # Errors
    /// [`Error::NonFinite`]`("attitude")` / `("body_rate")` for a NaN or ±∞ component,
    /// [`Error::NonPositive`]`("attitude")` for the zero quaternion, [`Error::Singular`] at
    /// θ = ±90° (W(η) not invertible, or W⁻¹ ω not finite for a body rate of unit size), and
    /// [`Error::OutOfRange`]`("body_rate")` when η̇ = W⁻¹ ω is finite for the body rate's
    /// direction but overflows at its magnitude.
    pub fn state_from_body(
        q: &UnitQuaternion<T>,
        body_rate: &Vector3<T>,
    ) -> Result<EulerState<T>, Error> {
        let coords = q.coords;
        finite(coords.as_slice(), "attitude")?;
        finite(body_rate.as_slice(), "body_rate")?;
        let m = coords.iter().fold(T::zero(), |m, x| m.max(x.abs()));
        if !(m > T::zero()) {
            return Err(Error::NonPositive("attitude"));
        }
        let scaled = coords / m;
        let unit =
            UnitQuaternion::new_unchecked(nalgebra::Quaternion::from(scaled / scaled.norm()));
        let angles = quaternion_to_euler(&unit);
        let w = euler_rate_matrix(&angles);
        // W⁻¹ ω = s·W⁻¹(ω/s) with s the largest rate magnitude: a non-finite W⁻¹(ω/s) is W's
        // fault (θ near ±90°), an overflow of the product the rate's.
        let s = body_rate.iter().fold(T::zero(), |m, x| m.max(x.abs()));
        let s = if s > T::zero() { s } else { T::one() };
        let direction = w
            .lu()
            .solve(&(body_rate / s))
            .ok_or(Error::Singular("W(eta)"))?;
        if !direction.iter().all(|x| x.is_finite()) {
            return Err(Error::Singular("W(eta)"));
        }
        let rates = direction * s;
        if rates.iter().all(|x| x.is_finite()) {
            Ok(EulerState { angles, rates })
        } else {
            Err(Error::OutOfRange("body_rate"))
        }
    }
}
