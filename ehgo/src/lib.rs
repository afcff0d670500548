//! Extended high-gain observers for sampled-data control, `no_std` and allocation-free.
//!
//! Estimate a plant's velocity and the lumped disturbance acting on it from position
//! measurements alone, then cancel the disturbance:
//!
//! ```
//! use ehgo::{CascadedEhgo, CascadedEhgoParams, InputGain, Observer};
//! use nalgebra::Vector1;
//!
//! // A 2 kg mass on a 1 kHz loop, pushed by an unknown 3 N force.
//! let (mass, h, force) = (2.0_f64, 1e-3, 3.0);
//! let params = CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, h)
//!     .with_input_gain(InputGain::NominalMass([mass]));
//! let mut observer = CascadedEhgo::<f64, 1>::new(&params)?;
//!
//! let (mut position, mut velocity) = (0.5, 0.0);
//! observer.reset_at_rest(&Vector1::new(position))?;
//! for _ in 0..5000 {
//!     // 1. observe y_k, 2. compute and apply u_k, 3. propagate with the applied u_k.
//!     let estimate = observer.observe(&Vector1::new(position))?;
//!     let acceleration_command = -4.0 * position - 4.0 * estimate.rate[0] - estimate.disturbance[0];
//!     let u = (mass * acceleration_command).clamp(-20.0, 20.0);
//!     let a = (u + force) / mass;
//!     position += h * velocity + 0.5 * h * h * a;
//!     velocity += h * a;
//!     observer.propagate(&Vector1::new(u))?;
//! }
//! let estimate = observer.estimate();
//! assert!((estimate.disturbance[0] - force / mass).abs() < 0.02); // x̂3 → F/m
//! assert!(position.abs() < 1e-2);
//! # Ok::<(), ehgo::Error>(())
//! ```
//!
//! # The model, the paper's symbols and the sign conventions
//!
//! Each channel is `x1' = x2`, `x2' = x3 + ν`, `y = x1`, where `ν = b0·u + κ` is the
//! acceleration the nominal model predicts for the **applied** input `u` (`b0 = 1/m0` in a
//! position loop, `M0⁻¹` across the three channels of an attitude loop, see [`InputGain`];
//! `κ` an optional known acceleration such as gravity), and `x3` is everything else: the
//! external disturbance plus the model error `(b − b0)u`. The paper's `x_p2, x_p3` (and
//! `x_a2, x_a3`) are this crate's [`Estimate::rate`] and [`Estimate::disturbance`];
//! its `l_p1, l_p2, ε` are [`CascadedEhgoParams`]'s `l1, l2, epsilon`, per channel.
//!
//! Where this crate differs from the paper's text, and why (`observer-math` §3.5):
//! - The measured output is `y = s − s_d` (measured minus reference). The paper defines
//!   `x_p1 = s_d − s` but writes a model that only holds for `s − s_d`; with its sign `b0`
//!   would have to be `−1/m0`. [`InputGain::PerChannel`] accepts a negative `b0` if you keep
//!   the paper's sign.
//! - Gravity (the paper's `−g e3` inside `x_p3`) can be passed as a known acceleration
//!   ([`Observer::set_known_acceleration`]) instead of being estimated from `x̂3 = 0`,
//!   which would start the vertical channel 9.81 m/s² wrong and peak hard.
//! - The paper's `x̂3' = (l2/ε)(x̂2' − μ̇p2)` is a typo for `ξ̇p2`; implemented is the
//!   observer of its equations (new EHGOp), which is unambiguous.
//!
//! # Discretisation
//!
//! Each first-order stage uses the *consistent matched-pole form* by default
//! ([`Discretization`]): `β = 1 − e^(−h·l/ε)` computed once in `f64`, then
//! `rate_k = (β/h)(w_k − ξ_k)`, `ξ_{k+1} = ξ_k + h(rate_k + ν_k)`. It is stable and monotone
//! for every sampling period, has unit DC gain on backward differences (ramps give the exact
//! velocity, a constant acceleration with known `ν` the exact `x̂3`), and costs the same as
//! forward Euler, which is available and refused when `h·l/ε ≥ 2`. The stages store a small
//! residual instead of `ξ` (see [`HighGainStage`]), which keeps `f32` accurate at large `|y|`.
//! The standard EHGO uses the discrete matched-pole design of `observer-math` §4.2.
//!
//! # What the tests prove
//!
//! With `q_i = 1 − β_i`, `C2 = h(1/β1 − 1/2)` and `C3x = h/β2`, at **every** sample of a plant
//! whose acceleration `a = x3 + ν` is held over each sample (`observer-math` §6.2):
//! `|e2_k| ≤ q1^k|e2_0| + C2·max|a|`, and
//! `|e3_k| ≤ q2^k|e3_0| + (β2/h)|δ0|S_k + C3x·max|Δx3|/h + C2·max|Δa|/h`. Both are tight (`e2 → C2·a` for constant `a`, `e3 → C3x·ẋ3` on a ramp), and
//! both constants are `O(ε)`: `C2 → ε/l1`, `C3x → ε/l2` as `h/ε → 0`. The standard EHGO's
//! error does not depend on the known input at all.
//!
//! # Crate layout
//!
//! - [`HighGainStage`], [`Cascade`] and the [`Stage`] trait: the building blocks, composable
//!   to any depth (a chain of `ρ` integrators takes `ρ` stages).
//! - [`CascadedEhgo`]: the paper's observer (two stages plus the input map).
//! - [`StandardEhgo`]: Khalil's observer, the paper's baseline.
//! - [`FilteredCascadedEhgo`] (with [`LowPassStage`]): the cascade behind a low-pass filter
//!   of the measurement, for noisy sensors.
//! - [`LowPowerEhgo`]: Astolfi and Marconi's observer with limited gain power (no gain above
//!   `1/ε²`), for the noisiest sensors.
//! - [`Observer`]: what they all implement and what controllers consume.
//! - [`analysis`]: each observer's exact transfer functions, noise gains, bandwidth, step and
//!   ramp responses, and the `ε` that minimises the predicted disturbance error for a stated
//!   noise; start there to choose an observer (the README has the table for the perching
//!   mission).
//!
//! No allocation, no panics, no `unsafe`; every constructor validates its parameters and
//! returns a typed [`Error`]; a NaN or infinite sample is refused and leaves the state as it
//! was.
#![no_std]
#![forbid(unsafe_code)]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

pub mod analysis;
mod cascaded;
mod discretization;
mod error;
mod filtered;
mod gate;
mod inertia;
#[cfg(instantiate)]
pub mod instantiate;
mod low_power;
mod observer;
mod predictor;
mod range;
#[cfg(feature = "serde")]
#[doc(hidden)]
pub mod serde_arrays;
mod stage;
mod standard;

pub use cascaded::{CascadedEhgo, CascadedEhgoParams, CascadedGains};
pub use discretization::{Advisories, Discretization};
pub use error::Error;
pub use filtered::{FilteredCascadedEhgo, FilteredCascadedEhgoParams, LowPassStage};
pub use inertia::{MAX_CONDITION, NominalInertia};
pub use low_power::{LowPowerEhgo, LowPowerEhgoParams, low_power_gains};
pub use observer::{ChannelObserver, Estimate, InputGain, Observer};
pub use range::InputRange;
pub use stage::{Cascade, HighGainStage, Stage};
pub use standard::{StandardEhgo, StandardEhgoParams, discrete_gains};

// The README's examples are compiled and run with the doc-tests, so they stay true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
