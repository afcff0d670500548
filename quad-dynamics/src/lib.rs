//! A `no_std` 6-DoF plant for an X-layout quadrotor: the paper's 2.7 kg perching drone as a
//! quaternion rigid body with rotor lag, thrust and yaw moments, parasitic and rotor drag, wind
//! fields, an external wrench and electrical power; plus the paper's Euler-angle model and an X
//! mixer with prioritised saturation.
//!
//! ```
//! use nalgebra::Vector3;
//! use quad_dynamics::{QuadParams, Quadrotor, Calm};
//!
//! let quad = Quadrotor::<f64>::new(QuadParams::paper_drone())?;
//! let mut state = quad.hover_state(Vector3::new(0.0, 0.0, 1.5), 0.0);
//! let inputs = quad.hover_inputs(); // all rotors at √(m g / 4 k_T) ≈ 1066.7 rad/s
//! let (dt, mut t, mut energy) = (1e-3, 0.0, 0.0);
//! for _ in 0..1000 {
//!     let (next, report) = quad.step(&state, &inputs, &Calm, t, dt);
//!     assert!(report.is_clean());
//!     energy += report.energy;
//!     state = next;
//!     t += dt;
//! }
//! // Hover is an equilibrium: one second later the drone is where it was, having drawn ≈ 500 J.
//! assert!((state.position - Vector3::new(0.0, 0.0, 1.5)).norm() < 1e-9);
//! assert!((energy - 500.0).abs() < 25.0);
//! # Ok::<(), quad_dynamics::Error>(())
//! ```
//!
//! **Model, frames, units, signs.** SI units throughout (m, s, kg, N, N·m, rad, W, J). The world
//! frame has z **up**, gravity is −g e₃. The body frame has x forward, y left, z up along the
//! thrust (FLU). The attitude `q` is a unit quaternion rotating body vectors into the world frame
//! (v_w = q v_b, R = R_z(ψ) R_y(θ) R_x(φ) for ZYX angles); the body rate ω is in body axes, so
//! q̇ = ½ q ⊗ (0, ω). Positive roll raises the left side; positive pitch (about y = left)
//! lowers the nose; positive yaw turns the nose left (counter-clockwise seen from above). The
//! truth model is
//! ṗ = v, m v̇ = R (T e₃ + F_drag + F_ext,b) − m g e₃, J ω̇ = τ_rotors + τ_ext − ω × J ω,
//! ω̇_i = (ω_cmd,i − ω_i)/τ_up|down, with rotor thrust k_T ω_i², yaw reaction ∓k_Q ω_i² (rotors 0
//! and 1 spin counter-clockwise, 2 and 3 clockwise; numbering in [`mixer`]), parasitic drag
//! −‖v_a‖ C v_a at the centre of mass (or per axis, [`ParasiticDragLaw`]) on the body-axes
//! airspeed v_a = Rᵀ (v − v_wind) (wind acts only through it), rotor drag
//! F_i = −|ω_i| (k_d v_hub,i,⊥ + k_z v_hub,i,z e₃) at each hub r_i on the hub airspeed
//! v_hub,i = v_a + ω × r_i (moment r_i × F_i: the vehicle's aerodynamic yaw damping), and an
//! external [`Wrench`] whose force acts at a body point. [`Quadrotor::step`] holds the inputs over `dt`, splits it into equal RK4 sub-steps
//! no longer than [`QuadParams::max_step`], renormalises the quaternion and clamps rotor speeds.
//! Bad inputs are clamped or dropped and reported in a [`StepReport`], never integrated.
//! The [`euler`] module has the paper's M(η) = WᵀJW, C(η, η̇) and an integrator for
//! M η̈ + C η̇ = τ with τ = Wᵀ τ_body. Electrical power per motor is k_Q ω³/η + P_idle.

#![no_std]
#![forbid(unsafe_code)]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
// `!(x <= limit)` is the range check that NaN fails too: deliberate, not a typo.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod checks;
mod error;
pub mod euler;
#[cfg(instantiate)]
pub mod instantiate;
mod integrator;
pub mod mixer;
mod model;
mod params;
mod state;
pub mod wind;

pub use error::Error;
pub use euler::{EulerModel, EulerState, EulerTorque, euler_to_quaternion, quaternion_to_euler};
pub use mixer::{Allocation, Clipping, DEMAND_LIMIT_FACTOR, Mixer, Priority, ThrustTorque};
pub use model::{MAX_SUBSTEPS, POSITION_LIMIT, Quadrotor, RATE_CAP, SPEED_CAP};
pub use params::{ParasiticDragLaw, QuadParams};
pub use state::{Frame, Inputs, RigidBodyState, StepReport, Wrench};
pub use wind::{
    BoxMuller, Calm, Dryden, DrydenAxis, FanJet, GustWindow, NormalSource, SplitMix64, TimeGated,
    Turbulence, WindField,
};

// The README's examples are compiled and run with the doc-tests, so they stay true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
