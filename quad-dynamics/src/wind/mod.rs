//! Wind fields. Wind enters the truth model only through the airspeed v − v_wind (parasitic and
//! rotor drag); a field is evaluated at every RK4 stage's position and time.

use nalgebra::{RealField, Vector3, convert};

use crate::Error;
use crate::checks::finite;

mod dryden;
mod turbulence;

pub use dryden::{Dryden, DrydenAxis};
pub use turbulence::{BoxMuller, NormalSource, SplitMix64, Turbulence};

/// A wind velocity field \[m/s\] in world axes, evaluated at a world position \[m\] and time \[s\].
///
/// `velocity` is pure; a field with internal state (turbulence) changes only through its own
/// explicit stepping method. `Vector3<T>` itself is a constant field; a tuple `(A, B)` is the sum.
pub trait WindField<T: RealField + Copy> {
    /// Wind velocity at `position` and time `t` \[m/s\], world axes.
    fn velocity(&self, position: &Vector3<T>, t: T) -> Vector3<T>;
}

impl<T: RealField + Copy, W: WindField<T> + ?Sized> WindField<T> for &W {
    fn velocity(&self, position: &Vector3<T>, t: T) -> Vector3<T> {
        (**self).velocity(position, t)
    }
}

/// A constant, uniform wind.
impl<T: RealField + Copy> WindField<T> for Vector3<T> {
    fn velocity(&self, _position: &Vector3<T>, _t: T) -> Vector3<T> {
        *self
    }
}

/// No wind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Calm;

impl<T: RealField + Copy> WindField<T> for Calm {
    fn velocity(&self, _position: &Vector3<T>, _t: T) -> Vector3<T> {
        Vector3::zeros()
    }
}

/// The sum of two fields.
impl<T: RealField + Copy, A: WindField<T>, B: WindField<T>> WindField<T> for (A, B) {
    fn velocity(&self, position: &Vector3<T>, t: T) -> Vector3<T> {
        self.0.velocity(position, t) + self.1.velocity(position, t)
    }
}

/// A time window with 1 − cos ramps: 0 before `start`, rising as ½(1 − cos(π s / ramp_up)),
/// 1 for `hold`, falling as ½(1 + cos(π s / ramp_down)), 0 afterwards. Zero-length ramps are steps.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "serde_impls::GustWindowArgs<T>"))]
pub struct GustWindow<T: RealField + Copy> {
    start: T,
    ramp_up: T,
    hold: T,
    ramp_down: T,
}

impl<T: RealField + Copy> GustWindow<T> {
    /// A window starting at `start` \[s\] with the given ramp and hold durations \[s\].
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::Negative`] naming the offending argument.
    pub fn new(start: T, ramp_up: T, hold: T, ramp_down: T) -> Result<Self, Error> {
        for (name, v) in [
            ("start", start),
            ("ramp_up", ramp_up),
            ("hold", hold),
            ("ramp_down", ramp_down),
        ] {
            finite(&[v], name)?;
        }
        for (name, v) in [
            ("ramp_up", ramp_up),
            ("hold", hold),
            ("ramp_down", ramp_down),
        ] {
            if v < T::zero() {
                return Err(Error::Negative(name));
            }
        }
        Ok(Self {
            start,
            ramp_up,
            hold,
            ramp_down,
        })
    }

    /// The paper's fan schedule: strongest over t = 6–10 s, reached by 1 s ramps (on at 5 s, off
    /// at 11 s) \[est\].
    #[must_use]
    pub fn paper_fan() -> Self {
        let c = convert::<f64, T>;
        Self {
            start: c(5.0),
            ramp_up: c(1.0),
            hold: c(4.0),
            ramp_down: c(1.0),
        }
    }

    /// Time the window opens \[s\].
    #[must_use]
    pub fn start(&self) -> T {
        self.start
    }

    /// Time the window is closed again \[s\].
    #[must_use]
    pub fn end(&self) -> T {
        self.start + self.ramp_up + self.hold + self.ramp_down
    }

    /// The window's factor in \[0, 1\] at time `t` \[s\] (0 for a non-finite `t`).
    #[must_use]
    pub fn factor(&self, t: T) -> T {
        let half = convert::<f64, T>(0.5);
        let pi = T::pi();
        let s = t - self.start;
        if !t.is_finite() || s < T::zero() {
            return T::zero();
        }
        if s < self.ramp_up {
            return half * (T::one() - (pi * s / self.ramp_up).cos());
        }
        let s = s - self.ramp_up;
        if s <= self.hold {
            return T::one();
        }
        let s = s - self.hold;
        if s < self.ramp_down {
            return half * (T::one() + (pi * s / self.ramp_down).cos());
        }
        T::zero()
    }
}

/// A field switched on and off in time: `inner` × [`GustWindow::factor`]. A time-gated gust is
/// `TimeGated { inner: Vector3::new(..), window }`; the paper's fan is a gated [`FanJet`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TimeGated<W, T: RealField + Copy> {
    /// The field being gated.
    pub inner: W,
    /// The time window.
    pub window: GustWindow<T>,
}

impl<T: RealField + Copy, W: WindField<T>> WindField<T> for TimeGated<W, T> {
    fn velocity(&self, position: &Vector3<T>, t: T) -> Vector3<T> {
        let k = self.window.factor(t);
        if k == T::zero() {
            Vector3::zeros()
        } else {
            self.inner.velocity(position, t) * k
        }
    }
}

/// The fan's free jet (`vehicle-perch-mission.md` §3):
/// U(x_a, r) = U₀ · min(1, x_core / x_a) · exp(−(r / (0.1 x_a))²), along the fan axis, where x_a is
/// the distance downstream of the fan along its axis and r the distance from the axis. Zero at and
/// behind the fan plane (x_a ≤ 0).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "serde_impls::FanJetArgs<T>"))]
pub struct FanJet<T: RealField + Copy> {
    origin: Vector3<T>,
    #[cfg_attr(feature = "serde", serde(rename = "direction"))]
    axis: Vector3<T>,
    u0: T,
    x_core: T,
}

impl<T: RealField + Copy> FanJet<T> {
    /// A fan at `origin` (world) \[m\] blowing along `direction` (normalised here), with exit speed
    /// `u0` \[m/s\] and potential-core length `x_core` \[m\] (≈ 5–6 fan diameters).
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite argument, [`Error::NonPositive`] for a zero direction,
    /// `x_core ≤ 0` or `u0 < 0` (`Negative`).
    pub fn new(origin: Vector3<T>, direction: Vector3<T>, u0: T, x_core: T) -> Result<Self, Error> {
        finite(origin.as_slice(), "origin")?;
        finite(direction.as_slice(), "direction")?;
        finite(&[u0], "u0")?;
        finite(&[x_core], "x_core")?;
        // Scaled by its largest component before the norm is taken, whose squares would
        // overflow for a finite direction of 1e200 (refusing a valid direction).
        let largest = direction.amax();
        if largest == T::zero() {
            return Err(Error::NonPositive("direction"));
        }
        let scaled = direction / largest;
        if u0 < T::zero() {
            return Err(Error::Negative("u0"));
        }
        if x_core <= T::zero() {
            return Err(Error::NonPositive("x_core"));
        }
        Ok(Self {
            origin,
            // `scaled` has a component of magnitude 1 and none above it: its norm is in
            // [1, √3], the quotient a finite unit vector.
            axis: scaled / scaled.norm(),
            u0,
            x_core,
        })
    }

    /// Jet speed along the axis at axial distance `x_a` \[m\] and radial distance `r` \[m\]
    /// (its sign ignored); zero behind the fan, and for a non-finite `x_a` or `r`.
    #[must_use]
    pub fn speed(&self, x_a: T, r: T) -> T {
        let r = r.abs();
        if x_a <= T::zero() || !x_a.is_finite() || !r.is_finite() {
            return T::zero();
        }
        let decay = if x_a > self.x_core {
            self.x_core / x_a
        } else {
            T::one()
        };
        // On the axis (r = 0) the Gaussian is 1 whatever x_a (r/x_a would be 0/0 for
        // x_a = 5e-324); far off it (w² ≥ 1e4) it is 0. A NaN `r`, which would skip the first
        // branch and get the on-axis speed, is refused above.
        let w2 = if r > T::zero() {
            let w = r / (convert::<f64, T>(0.1) * x_a);
            w * w
        } else {
            T::zero()
        };
        if !(w2 < convert::<f64, T>(1e4)) {
            return T::zero();
        }
        self.u0 * decay * (-w2).exp()
    }
}

impl<T: RealField + Copy> WindField<T> for FanJet<T> {
    fn velocity(&self, position: &Vector3<T>, _t: T) -> Vector3<T> {
        let d = position - self.origin;
        let x_a = d.dot(&self.axis);
        let r = (d - self.axis * x_a).norm();
        self.axis * self.speed(x_a, r)
    }
}

/// Deserialisation of the validated fields through their constructors (serde's `try_from`):
/// a [`GustWindow`] or [`FanJet`] is written as its fields, which are its constructor's
/// arguments, and read back through the constructor, so a deserialised value has passed the
/// same checks as a constructed one (an invalid one is a deserialisation error carrying the
/// constructor's [`Error`] message).
#[cfg(feature = "serde")]
mod serde_impls {
    use nalgebra::{RealField, Vector3};
    use serde::Deserialize;

    use super::{FanJet, GustWindow};
    use crate::error::Error;

    /// [`GustWindow::new`]'s arguments.
    #[derive(Debug, Deserialize)]
    #[serde(rename = "GustWindow", deny_unknown_fields)]
    pub struct GustWindowArgs<T> {
        start: T,
        ramp_up: T,
        hold: T,
        ramp_down: T,
    }

    /// [`FanJet::new`]'s arguments.
    #[derive(Debug, Deserialize)]
    #[serde(rename = "FanJet", deny_unknown_fields)]
    #[serde(bound(deserialize = "T: RealField + Copy + Deserialize<'de>"))]
    pub struct FanJetArgs<T: RealField + Copy> {
        origin: Vector3<T>,
        direction: Vector3<T>,
        u0: T,
        x_core: T,
    }

    #[doc(hidden)]
    impl<T: RealField + Copy> TryFrom<GustWindowArgs<T>> for GustWindow<T> {
        type Error = Error;
        fn try_from(a: GustWindowArgs<T>) -> Result<Self, Error> {
            Self::new(a.start, a.ramp_up, a.hold, a.ramp_down)
        }
    }

    #[doc(hidden)]
    impl<T: RealField + Copy> TryFrom<FanJetArgs<T>> for FanJet<T> {
        type Error = Error;
        fn try_from(a: FanJetArgs<T>) -> Result<Self, Error> {
            Self::new(a.origin, a.direction, a.u0, a.x_core)
        }
    }
}
