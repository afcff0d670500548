//! The workloads the workspace's benchmarks measure, shared by the host benches (criterion,
//! iai-callgrind) and by the Cortex-M firmware in `firmware/`, so that every counter measures
//! the same code on the same inputs.
//!
//! ```
//! use benches::{Workload, observers::CascadedUpdate};
//!
//! let mut w = CascadedUpdate::<f32, 3>::new(7);
//! for _ in 0..100 {
//!     let estimate = w.step(); // one observe + propagate of a 3-channel cascaded EHGO
//!     assert!(estimate.rate.iter().all(|v| v.is_finite()));
//! }
//! ```
//!
//! Each workload owns its state and a fixed-seed table of [`SAMPLES`] inputs (a random walk
//! plus noise from [`SplitMix64`]) and [`Workload::step`] runs **one** update of its hot path on
//! the next sample of the table. `step` is `#[inline(never)]`, so a step is a real call in every
//! counter, and it never panics: a refused sample (there are none in these tables) yields the
//! previous estimate. Constructors panic on invalid parameters: they are fixed here.
//!
//! The comparison crates run on the same tables: [`pid`]'s `Pid` next to `sat-control`'s PID,
//! and one [`ladrc_no_std::LadrcSecondOrder`] per channel next to the cascaded EHGO.
//! `ladrc-no-std` is `f32` only and exposes its extended state observer only inside its
//! controller update (ESO, PD law, output clamp), so that is what it is measured with.
#![no_std]
#![forbid(unsafe_code)]

pub mod concrete;
pub mod control;
pub mod observers;
pub mod plant;
pub mod tick;

use nalgebra::{RealField, SVector, convert};

/// Number of samples in every input table (a power of two: the index wraps with a mask).
pub const SAMPLES: usize = 64;

/// Sampling period of every loop here \[s\] (1 kHz).
pub const SAMPLE_PERIOD: f64 = 1e-3;

/// One hot path with its state and inputs.
pub trait Workload {
    /// What one step returns (passed to `black_box` by the benches).
    type Output;
    /// Runs one update on the next sample of the input table.
    fn step(&mut self) -> Self::Output;
}

/// The next index into a table of [`SAMPLES`] entries.
#[inline(always)]
fn advance(k: &mut usize) -> usize {
    let now = *k & (SAMPLES - 1);
    *k = (now + 1) & (SAMPLES - 1);
    now
}

/// The workspace's seeded generator (SplitMix64, from `quad-dynamics`): fixed seeds, identical
/// sequences on every platform.
pub use quad_dynamics::SplitMix64;

/// Uniform in `[-1, 1)` from the top 53 bits of the next output of `rng`.
pub fn next_signed(rng: &mut SplitMix64) -> f64 {
    // 53 random bits → [0, 1), exactly representable.
    let unit = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    2.0 * unit - 1.0
}

/// A table of `N`-channel samples: a random walk with steps up to `step` plus noise up to
/// `noise`, around `offset`, converted to `T`.
pub fn table<T: RealField + Copy, const N: usize>(
    seed: u64,
    offset: f64,
    step: f64,
    noise: f64,
) -> [SVector<T, N>; SAMPLES] {
    let mut rng = SplitMix64::new(seed);
    let mut walk = [offset; N];
    let mut out = [SVector::<T, N>::zeros(); SAMPLES];
    for sample in out.iter_mut() {
        for (i, w) in walk.iter_mut().enumerate() {
            *w += step * next_signed(&mut rng);
            sample[i] = convert(*w + noise * next_signed(&mut rng));
        }
    }
    out
}

/// Does nothing but fetch the next sample: the firmware subtracts its count from every other
/// workload's, so the counts there are the hot path's own (plus the call).
#[derive(Debug, Clone)]
pub struct Baseline<T: RealField + Copy, const N: usize> {
    y: [SVector<T, N>; SAMPLES],
    k: usize,
}

impl<T: RealField + Copy, const N: usize> Baseline<T, N> {
    /// The baseline on the measurement table of seed `seed`.
    pub fn new(seed: u64) -> Self {
        Baseline {
            y: table(seed, 0.0, 0.01, 0.001),
            k: 0,
        }
    }
}

impl<T: RealField + Copy, const N: usize> Workload for Baseline<T, N> {
    type Output = SVector<T, N>;
    #[inline(never)]
    fn step(&mut self) -> SVector<T, N> {
        let k = advance(&mut self.k);
        self.y[k]
    }
}
