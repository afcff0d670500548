//! Shared test machinery: the exact sampled plant of `observer-math` §6.1, random
//! piecewise-constant signals, the exact constants of §6.2 and the tolerances of §6.6.
#![allow(dead_code, unreachable_pub)]

use nalgebra::{SMatrix, SVector, convert};
use proptest::prelude::*;

/// The scalars under test, with what their rounding costs (`observer-math` §6.6), and an
/// `f64` in one of them.
pub use test_support::{Scalar, to};

/// One channel's cascaded gains (`l1`, `l2`, `ε`), in the order of their names.
pub fn gains(l1: f64, l2: f64, epsilon: f64) -> ehgo::CascadedGains {
    ehgo::CascadedGains { l1, l2, epsilon }
}

pub fn vec_to<T: Scalar, const N: usize>(v: &[f64; N]) -> SVector<T, N> {
    SVector::from_fn(|i, _| convert(v[i]))
}

pub fn vec_from<T: Scalar, const N: usize>(v: &SVector<T, N>) -> [f64; N] {
    core::array::from_fn(|i| v[i].into())
}

/// A piecewise-constant signal: `(length in samples, level)` segments, repeated to cover
/// any horizon.
#[derive(Debug, Clone)]
pub struct Piecewise(pub Vec<(usize, f64)>);

impl Piecewise {
    pub fn sample(&self, n: usize) -> Vec<f64> {
        let mut out = Vec::with_capacity(n);
        'outer: loop {
            for &(len, level) in &self.0 {
                for _ in 0..len {
                    if out.len() == n {
                        break 'outer;
                    }
                    out.push(level);
                }
            }
            if self.0.is_empty() {
                out.resize(n, 0.0);
                break;
            }
        }
        out
    }
}

pub fn piecewise(max_level: f64) -> impl Strategy<Value = Piecewise> {
    prop::collection::vec((1usize..300, -max_level..max_level), 1..12).prop_map(Piecewise)
}

/// The double integrator whose acceleration `a_k = x3_k + ν_k` is held over each sample:
/// exact in discrete time (`observer-math` §6.1).
#[derive(Debug, Clone, Copy)]
pub struct ExactPlant {
    pub x1: f64,
    pub x2: f64,
}

impl ExactPlant {
    pub fn step(&mut self, a: f64, h: f64) {
        self.x1 += h * self.x2 + 0.5 * h * h * a;
        self.x2 += h * a;
    }

    /// The measurements `y_k = x1_k` of the plant from rest at 0, sampled every `h` and
    /// driven by one acceleration per sample.
    pub fn measurements_from_rest(
        h: f64,
        accelerations: impl IntoIterator<Item = f64>,
    ) -> Vec<f64> {
        let mut plant = ExactPlant { x1: 0.0, x2: 0.0 };
        accelerations
            .into_iter()
            .map(|a| {
                let y = plant.x1;
                plant.step(a, h);
                y
            })
            .collect()
    }
}

/// Flies `observer` (already started) on `plant` with the disturbance `x3` and the known
/// acceleration `nu` per sample, the plant driven by `x3 + ν` with `ν` as the observer
/// received it (rounded to `T`). Returns the errors `(x2 − x̂2, x3 − x̂3)` per sample and the
/// largest |y| the observer saw.
pub fn errors_on_the_exact_plant<T: Scalar, O: ehgo::ChannelObserver<T, 1>>(
    observer: &mut O,
    mut plant: ExactPlant,
    h: f64,
    x3: &[f64],
    nu: &[f64],
) -> (Vec<(f64, f64)>, f64) {
    let mut errors = Vec::with_capacity(x3.len());
    let mut max_y = 0.0f64;
    for (&x3_k, &nu_k) in x3.iter().zip(nu) {
        max_y = max_y.max(plant.x1.abs());
        let estimate = observer
            .observe(&SVector::from([to::<T>(plant.x1)]))
            .unwrap();
        let nu_t = to::<T>(nu_k);
        observer.propagate(&SVector::from([nu_t])).unwrap();
        errors.push((
            plant.x2 - Into::<f64>::into(estimate.rate[0]),
            x3_k - Into::<f64>::into(estimate.disturbance[0]),
        ));
        plant.step(x3_k + Into::<f64>::into(nu_t), h);
    }
    (errors, max_y)
}

/// The exact constants of one channel of the cascaded EHGO.
#[derive(Debug, Clone, Copy)]
pub struct Constants {
    pub h: f64,
    pub beta1: f64,
    pub beta2: f64,
}

impl Constants {
    pub fn new(h: f64, l1: f64, l2: f64, eps: f64, d: ehgo::Discretization) -> Self {
        Constants {
            h,
            beta1: d.beta(h * l1 / eps),
            beta2: d.beta(h * l2 / eps),
        }
    }
    pub fn q1(&self) -> f64 {
        1.0 - self.beta1
    }
    pub fn q2(&self) -> f64 {
        1.0 - self.beta2
    }
    /// `C2 = h(1/β1 − 1/2)`.
    pub fn c2(&self) -> f64 {
        self.h * (1.0 / self.beta1 - 0.5)
    }
    /// `C3x = h/β2`.
    pub fn c3x(&self) -> f64 {
        self.h / self.beta2
    }
    /// Peak-to-peak gain of measurement noise into x̂2: `2β1/h`.
    pub fn g2(&self) -> f64 {
        2.0 * self.beta1 / self.h
    }
    /// Safe peak-to-peak gain of measurement noise into x̂3: `4β1β2/h²`.
    pub fn g3(&self) -> f64 {
        4.0 * self.beta1 * self.beta2 / (self.h * self.h)
    }
    /// `S_k` of P2.
    pub fn s(&self, k: usize) -> f64 {
        let (q1, q2) = (self.q1(), self.q2());
        if (self.beta1 - self.beta2).abs() < 1e-12 {
            if k == 0 {
                0.0
            } else {
                k as f64 * q1.powi(k as i32 - 1)
            }
        } else {
            (q1.powi(k as i32) - q2.powi(k as i32)) / (self.beta2 - self.beta1)
        }
    }
}

/// §6.6: what rounding may add to an exact bound.
pub fn tolerance<T: Scalar>(
    bound: f64,
    max_y: f64,
    gain: f64,
    max_estimate: f64,
    max_nu: f64,
) -> f64 {
    bound * T::RELATIVE
        + 64.0 * 1.110_223_024_625_156_5e-16 * (max_y * gain + max_estimate)
        + T::KAPPA * T::UNIT * (max_y * gain + max_estimate + max_nu)
}

/// `(Σ_k |(Mᵏ v)_{D−2}|, Σ_k |(Mᵏ v)_{D−1}|)`: the ℓ1 norms of the impulse response from
/// `start` of an error system `M` whose last two states are the rate and disturbance errors
/// (the exact peak-to-peak gains). Stops when the state falls below `floor` or after
/// `max_steps`.
pub fn last_two_impulse_sums<const D: usize>(
    m: &SMatrix<f64, D, D>,
    start: SVector<f64, D>,
    max_steps: usize,
    floor: f64,
) -> (f64, f64) {
    let mut v = start;
    let (mut rate, mut disturbance) = (0.0f64, 0.0f64);
    for _ in 0..max_steps {
        rate += v[D - 2].abs();
        disturbance += v[D - 1].abs();
        v = m * v;
        if v.norm() < floor {
            break;
        }
    }
    (rate, disturbance)
}
