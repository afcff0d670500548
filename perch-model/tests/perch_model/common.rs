//! Shared test helpers: conversions, the relative tolerance per scalar, scenario builders, a
//! point-mass integrator standing in for the airframe, and hostile vectors. The generator, the
//! hostile values and the f32/f64 macro are `test_support`'s.
#![allow(dead_code, unreachable_pub)]

use nalgebra::{RealField, UnitQuaternion, Vector3};
use perch_model::{
    Error, GripCapacity, Mechanism, MechanismWrench, Perch, RelativeKinematics, State,
};
use test_support::SplitMix64;

/// The relative tolerance of the closed-form comparisons in `for_f32_f64!` bodies
/// (`const REL: f64 = rel(IS_F32);`): 2e-4 in `f32`, 1e-9 in `f64`.
pub const fn rel(is_f32: bool) -> f64 {
    if is_f32 { 2e-4 } else { 1e-9 }
}

/// An `f64` in `T`.
pub use test_support::to as c;

pub fn f<T: RealField + Copy>(x: T) -> f64 {
    nalgebra::try_convert::<T, f64>(x).expect("representable")
}

pub const MASS: f64 = 2.7;
pub const G: f64 = 9.81;
pub const W: f64 = MASS * G;

/// The mount point `gap` below the surface of a horizontal y-axis bar of diameter `d` (through
/// the origin), level attitude, at rest.
pub fn below<T: RealField + Copy>(d: f64, gap: f64) -> RelativeKinematics<T> {
    RelativeKinematics {
        perch: Perch::horizontal_y(c(d)).unwrap(),
        position: Vector3::new(T::zero(), T::zero(), c(-(0.5 * d + gap))),
        velocity: Vector3::zeros(),
        attitude: UnitQuaternion::identity(),
        angular_velocity: Vector3::zeros(),
    }
}

/// Triggers and steps at `dt` (kinematics held) until `Gripped` or `FreeClosed`, at most 0.5 s.
pub fn close_on<T: RealField + Copy, C: GripCapacity<T>>(
    m: &mut Mechanism<T, C>,
    kin: &RelativeKinematics<T>,
    dt: f64,
) -> f64 {
    m.trigger().unwrap();
    let mut t = 0.0;
    while !matches!(m.state(), State::Gripped | State::FreeClosed) && t < 0.5 {
        m.step(c(dt), kin).unwrap();
        t += dt;
    }
    t
}

/// A translating point mass whose position is the mount point (attitude held level).
#[derive(Debug, Clone, Copy)]
pub struct PointMass<T: RealField + Copy> {
    pub kin: RelativeKinematics<T>,
    pub mass: T,
}

impl<T: RealField + Copy> PointMass<T> {
    /// One semi-implicit Euler step under the mechanism's wrench plus `external` (world, N).
    pub fn step<C: GripCapacity<T>>(
        &mut self,
        m: &mut Mechanism<T, C>,
        dt: T,
        external: Vector3<T>,
    ) -> MechanismWrench<T> {
        let w = m.step(dt, &self.kin).unwrap();
        let a = (w.force + external) / self.mass;
        self.kin.velocity += a * dt;
        self.kin.position += self.kin.velocity * dt;
        w
    }
}

/// The closure fraction's step response s(t) for s̈ = ω²(1 − s) − 2ζω ṡ from rest (closed form).
pub fn step_response(t: f64, wn: f64, zeta: f64) -> f64 {
    let r = (1.0 - zeta * zeta).sqrt();
    let wd = wn * r;
    1.0 - (-zeta * wn * t).exp() * ((wd * t).cos() + zeta / r * (wd * t).sin())
}

/// First time the closed-form response reaches `target` (< 1), by bracketing and bisection.
pub fn first_passage(target: f64, wn: f64, zeta: f64) -> f64 {
    let mut hi = 0.0;
    while step_response(hi, wn, zeta) < target {
        hi += 1e-4;
    }
    let mut lo = hi - 1e-4;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if step_response(mid, wn, zeta) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Hostile vectors: three [`SplitMix64::mixed`] components, each `good·u` or a hostile value.
pub trait MixedVector {
    /// Three mixed components aimed at the range `good`, in `T`.
    fn v3<T: RealField + Copy>(&mut self, good: f64) -> Vector3<T>;
}

impl MixedVector for SplitMix64 {
    fn v3<T: RealField + Copy>(&mut self, good: f64) -> Vector3<T> {
        Vector3::from(self.mixed_array::<3>(good)).map(c)
    }
}

/// A parameter field as the edge checks see it: its setter, its name in the refusals, and
/// its inclusive range `[lo, hi]`.
pub type FieldEdge<P> = (fn(&mut P, f64), &'static str, f64, f64);

/// Each field of `good` at its edges, through `validate`: `lo` and `hi` accepted; NaN and ±∞
/// refused as `NonFinite(name)`; each of `beyond(lo, hi)` refused as `refusal(name, value)`.
pub fn check_field_edges<P: Copy>(
    good: P,
    fields: &[FieldEdge<P>],
    validate: impl Fn(&P) -> Result<(), Error>,
    beyond: impl Fn(f64, f64) -> Vec<f64>,
    refusal: impl Fn(&'static str, f64) -> Error,
) {
    let with = |edit: fn(&mut P, f64), v: f64| {
        let mut p = good;
        edit(&mut p, v);
        validate(&p)
    };
    for &(edit, name, lo, hi) in fields {
        for v in [lo, hi] {
            assert_eq!(with(edit, v), Ok(()), "{name} = {v}");
        }
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(with(edit, v), Err(Error::NonFinite(name)), "{name} = {v}");
        }
        for v in beyond(lo, hi) {
            assert_eq!(with(edit, v), Err(refusal(name, v)), "{name} = {v}");
        }
    }
}
