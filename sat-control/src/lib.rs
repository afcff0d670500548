//! Saturated output-feedback control for `no_std`: the smooth saturation and the saturated
//! extended-high-gain-observer law of the perching-drone paper, a classical PID baseline,
//! and the output-feedback loop that ties an observer to a law and feeds it the applied input.
//!
//! A position loop on three disturbed double integrators, tuned by the crate's one procedure:
//!
//! ```
//! use ehgo::{CascadedEhgo, CascadedEhgoParams, InputGain};
//! use nalgebra::Vector3;
//! use sat_control::{tuning, LawParams, OutputFeedbackLoop, Reference, SaturatedLaw, SmoothSat};
//!
//! let (m, h) = (1.5_f64, 1e-3); // mass [kg], sampling period [s]
//! let pd = tuning::pd_from_bandwidth(3.0, 1.0)?; // ω = 3 rad/s, ζ = 1: kp = 9, kd = 6
//! let eps = tuning::epsilon_from_bandwidth(1.0, 10.0, 3.0)?; // observer 10× faster: ε = 1/30 s
//! tuning::check_sampled_loop(2.0, 1.0, eps, h)?; // tolerates m0/m up to 2 (and far beyond)
//!
//! let observer = CascadedEhgo::<f64, 3>::new(
//!     &CascadedEhgoParams::uniform(4.0, 1.0, eps, h).with_input_gain(InputGain::NominalMass([m; 3])),
//! )?;
//! let law = SaturatedLaw::new(&LawParams::uniform(pd.kp, pd.kd, 15.0, m), SmoothSat::new(0.5)?)?;
//! let mut position_loop = OutputFeedbackLoop::new(observer, law);
//!
//! let (mut x, mut v) = (Vector3::new(0.5, -0.3, 0.2), Vector3::zeros());
//! let target = Reference::hold(Vector3::zeros());
//! for k in 0..6000 {
//!     let t = k as f64 * h;
//!     let command = position_loop.tick(&x, &target); // propagate, observe, compute
//!     assert!(command.u.iter().all(|u| u.abs() <= 15.0 * 1.5)); // |u| ≤ B(1 + h_s), always
//!     // The plant: an unknown force of 2 N plus a slow 1 N oscillation on every axis.
//!     let a = (command.u + Vector3::repeat(2.0 + t.sin())) / m;
//!     x += v * h + a * (0.5 * h * h);
//!     v += a * h;
//! }
//! assert!(x.amax() < 5e-3); // the disturbance is estimated and cancelled
//! # Ok::<(), sat_control::Error>(())
//! ```
//!
//! # The model and the sign conventions
//!
//! Each channel is a double integrator `x1' = x2`, `x2' = x3 + u/m0` measured as
//! `y = x1` (position \[m\] and force \[N\] in a position loop, in the world frame; angle
//! \[rad\] and torque \[N·m\] with `ν = M0⁻¹u` across the three channels of an attitude loop),
//! where `x3` lumps the unknown disturbance and the model error `(1/m − 1/m0)u`. The law
//! ([`SaturatedLaw`]) is the paper's `u = B·sat(m0(K x̂ − x̂3)/B)` written with the signs most
//! users expect: error = **measured − reference**, **positive** gains `kp`, `kd`, and
//! `u = B ⊙ sat(M0·(−kp⊙(y − r) − kd⊙(x̂2 − ṙ) + r̈ − x̂3 − κ) ⊘ B)`. The paper's
//! `K = [k1, k2] = [−kp, −kd]`; its "`E` Hurwitz" is `kp, kd > 0` (`observer-math` §3.5 #8),
//! which constructors check. The `kp` term uses the measured `y`, not `ξ1` (§3.5 #7). The
//! [`Pid`] keeps the PID convention `e = r − y` with non-negative gains (the same direction of
//! action). The observers come from the [`ehgo`] crate and are discretised there; this crate
//! adds nothing transcendental per step. The const parameter `N` is the number of channels.
//!
//! A known acceleration `κ` (gravity on a vertical channel) is configured **once, on the
//! law** ([`LawParams::with_known_acceleration`]): [`OutputFeedbackLoop::new`] gives the
//! law's `κ` to the observer, so the observer's `x̂3` excludes exactly what the law cancels
//! (two different values would leave a silent steady offset `(κ_obs − κ_law)/kp`).
//!
//! One intentional difference from the paper: the [`OutputFeedbackLoop`]'s observer
//! observes the measurement `s`, not the tracking error `s − s_d`; the reference enters only
//! the law (see the type's docs). For constant references the two are the same.
//!
//! # The controllers and the one shape they share
//!
//! - [`OutputFeedbackLoop`] with `ehgo::CascadedEhgo` (the paper's controller) or
//!   `ehgo::StandardEhgo` (Khalil's, the paper's observer baseline);
//! - [`Pid`]: explicit `dt`, derivative on the filtered measurement, anti-windup by
//!   back-calculation or conditional integration driven by the **applied** output, limits,
//!   reset, bumpless gain changes (the paper's classical baseline);
//! - all three implement [`Controller`]: `tick(measurement, reference) -> ControlOutput`,
//!   `report_applied(u)`, `reset(measurement)`. A [`ControlOutput`] is always finite and within
//!   its bound; its [`Status`] says whether it is fresh, saturated or held after a
//!   rejected sample.
//! - [`Saturation`]s: [`SmoothSat`] (the paper's C¹ `sat`), [`HardClamp`], [`BoxLimit`],
//!   [`NormBall`] (keeps a thrust vector's direction).
//!
//! # Tuning guide
//!
//! The [`tuning`] module implements one procedure for all three controllers: pick the loop
//! bandwidth `ω` and damping `ζ`; the law gets `kp = ω²`, `kd = 2ζω`; the PID the same pair
//! plus an integral pole at `ω/α`; the observers `ε = l2/(ratio·ω)`.
//!
//! - **`l1 = 4·l2`.** In the unsaturated closed loop the cascaded observer's stage-2
//!   self-feedback cancels and its fast poles are the roots of `ε²s² + ε·l1·s + (1+Δ)·l1·l2`
//!   with `1 + Δ = 1 + sat′·(m0/m − 1)` (`observer-math` §3.4). `l1 = l2` gives `ζ = 0.5`
//!   (16 % overshoot of the estimate); `l1 = 4·l2` a critically damped double pole at
//!   `−l1/(2ε)` at nominal mass. A heavier-than-nominal plant (`m0/m < 1`) slows one fast pole
//!   to about `(m0/m)·l2/ε`; a lighter one makes the pair oscillatory but stays stable in
//!   continuous time, for any `m0/m > 0`.
//! - **Sampling.** The sampled cascaded loop needs `(m0/m)·β2 < 2`, `β2 = 1 − e^(−h·l2/ε)`
//!   (`observer-math` §4.2): check it with [`tuning::check_sampled_loop`] or at observer
//!   construction (`ehgo::CascadedEhgoParams::with_max_gain_ratio`). The standard EHGO with
//!   `α = (3, 3, 1)` needs `m0/m < 9` even in continuous time (§2.3).
//! - **ε against noise.** Smaller `ε` shrinks the errors (`O(ε)`) but amplifies a
//!   measurement noise of amplitude `N` like `2·l1·N/ε` in `x̂2` and `c3·l1·l2·N/ε²` in `x̂3`
//!   (§5.1). The bounds `(ε/l1)·A + 2l1N/ε` and `ε(1/l1 + 1/l2)·D + c3·l1·l2·N/ε²` are
//!   minimised at `ε* = l1·√(2N/A)` ([`tuning::epsilon_star_velocity`]) and
//!   `ε* = (2c3·l1·l2·N/((1/l1 + 1/l2)·D))^(1/3)` ([`tuning::epsilon_star_disturbance`]),
//!   `A` an acceleration bound, `D` a bound on the disturbance rate, `c3(1, 1) = 2 + 2e⁻²`
//!   (§5.2). Take `ε` near the larger `ε*` that still leaves the observer several times
//!   faster than the loop.
//! - **`B` per axis** (§3.5 #13): `B` must exceed `max|m0(kp·e + kd·ė + r̈ − x3)|` over the
//!   operating set, so that the saturation is inactive once the observer has converged, and
//!   stay within the actuator's authority ([`tuning::min_bound`]). On `z`, `x3` includes
//!   gravity unless it is passed to the law as a known acceleration: add the hover thrust `m0·g`
//!   (typically `B_z ≈ 1.3·m0·g + …`, much larger than `B_x`, `B_y`). Peaking of `x̂3`
//!   (`∝ 1/ε²` after a velocity mismatch) is then clipped to `B(1 + h_s)`, and the plant
//!   moves only `O(ε)` during it.
//!
//! No allocation, no panics, no `unsafe`; every constructor validates its parameters and
//! returns a typed [`Error`].
#![no_std]
#![forbid(unsafe_code)]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
// `!(x <= limit)` is the range check that NaN fails too: deliberate, not a typo.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod checks;
mod controller;
mod error;
#[cfg(instantiate)]
pub mod instantiate;
mod law;
mod output_feedback;
mod pid;
mod saturation;
pub mod tuning;

pub use controller::{ControlOutput, Controller, Reference, Status};
pub use error::Error;
pub use law::{ESTIMATE_LIMIT_FACTOR, LawParams, NominalGain, SaturatedLaw};
pub use output_feedback::{APPLIED_LIMIT_FACTOR, OutputFeedbackLoop, SELF_RESET_AFTER};
pub use pid::{AntiWindup, Pid, PidParams};
pub use saturation::{BoxLimit, HardClamp, NormBall, Saturation, SmoothSat};

// The README's examples are compiled and run with the doc-tests, so they stay true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
