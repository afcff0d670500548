//! Shared test helpers: the f32/f64 macro, conversions, scenario builders and a point-mass
//! integrator standing in for the airframe.
#![allow(dead_code, unreachable_pub)]

use nalgebra::{RealField, UnitQuaternion, Vector3};
use perch_model::{GripCapacity, Mechanism, MechanismWrench, Perch, RelativeKinematics, State};

/// Runs the items once with `T = f32` (module `f32_tests`) and once with `T = f64` (`f64_tests`);
/// `REL` is a relative tolerance suited to the scalar.
#[allow(unused_macros)]
macro_rules! for_f32_f64 {
    ($($body:tt)*) => {
        mod f32_tests {
            #[allow(unused_imports)]
            use super::*;
            #[allow(unused_imports)]
            use num_traits::{One, Zero};
            #[allow(dead_code)]
            type T = f32;
            #[allow(dead_code)]
            const REL: f64 = 2e-4;
            $($body)*
        }
        mod f64_tests {
            #[allow(unused_imports)]
            use super::*;
            #[allow(unused_imports)]
            use num_traits::{One, Zero};
            #[allow(dead_code)]
            type T = f64;
            #[allow(dead_code)]
            const REL: f64 = 1e-9;
            $($body)*
        }
    };
}

pub fn c<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert::<f64, T>(x)
}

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

/// SplitMix64 with a hostile-value generator: NaN, ±∞, ±f64::MAX, 1e300 … 1e39, subnormals,
/// −0.0 and log-uniform magnitudes (11 draws in 24), mixed with good values in `±good`.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn hostile(&mut self, good: f64) -> f64 {
        let s = if self.next() & 1 == 0 { 1.0 } else { -1.0 };
        match self.next() % 24 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => s * f64::MAX,
            4 => s * 1e300,
            5 => s * 1e305,
            6 => s * 1e39,
            7 => s * 1e6,
            8 => s * 5e-324 * (1 + self.next() % 1000) as f64,
            9 => -0.0,
            10 => s * 10f64.powf(-320.0 + 628.0 * self.unit()),
            _ => good * (2.0 * self.unit() - 1.0),
        }
    }
    pub fn v3<T: RealField + Copy>(&mut self, good: f64) -> Vector3<T> {
        Vector3::new(
            c(self.hostile(good)),
            c(self.hostile(good)),
            c(self.hostile(good)),
        )
    }
}
