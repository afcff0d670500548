//! The Venus-flytrap perching mechanism of the paper: two bistable strips held open by a rope,
//! released by a servo, snapping closed on a perch; its timing, its grip limits and the wrench it
//! puts on the airframe.
//!
//! ```
//! use nalgebra::{UnitQuaternion, Vector3};
//! use perch_model::{Mechanism, Perch, State};
//!
//! let mut mech = Mechanism::<f64>::paper();
//! // A 50 mm bar along the world y axis through the origin; the drone hovers level below it with
//! // its mount point (body [0, 0, 0.09] m) 10 mm under the bar's surface.
//! let perch = Perch::horizontal_y(0.050)?;
//! let com = Vector3::new(0.0, 0.0, -(0.025 + 0.010) - 0.09);
//! let kin = mech.kinematics(perch, com, Vector3::zeros(), UnitQuaternion::identity(), Vector3::zeros());
//!
//! mech.trigger()?;
//! let dt = 1e-3;
//! for _ in 0..100 {
//!     let _wrench = mech.step(dt, &kin)?; // world-frame force at the mount point + couple
//! }
//! assert_eq!(mech.state(), State::Gripped);
//! let closure = mech.closure_time().ok_or(perch_model::Error::NoSolution("no contact"))?;
//! assert!(closure < 0.1); // trigger latency included
//! // After the 15 ms pinch build-up the full capacity F(50 mm) is available.
//! assert!(mech.capacity_now() > mech.weight());
//! println!(
//!     "closed in {:.1} ms; holds {:.1} N against a weight of {:.1} N",
//!     closure * 1e3,
//!     mech.capacity_now(),
//!     mech.weight()
//! );
//! # Ok::<(), perch_model::Error>(())
//! ```
//!
//! **Model.** A state machine ([`State`]) driven by commands ([`MechanismCommand`]; an illegal command is
//! refused with [`Error::IllegalCommand`] and changes nothing) and by [`Mechanism::step`]. After
//! `trigger()` the servo latency runs, then the closure fraction s ∈ \[0, 1\] follows
//! s̈ = ω_n²(1 − s) − 2ζω_n ṡ from rest at 0 (RK4 sub-steps inside `step`). When s reaches d₀/d
//! (only for d > d₀) with the perch within the capture reach, on the strips' side (body +z) and
//! aligned with the hinge axis, the strips grip (`Gripped`); otherwise they close to s = 1
//! (`FreeClosed`). The grip capacity F(d) comes from a [`GripCapacity`] model ([`PinchCapstan`] by
//! default, [`SplitLogNormal`] as the fitted alternative, both calibrated to m g at 35 and 85 mm)
//! and builds linearly over the pinch time; in `Opening` it ramps linearly to zero over the reel
//! time (take-up / (reel speed · radius) ≈ 2.12 s). The wrench on the airframe sums: a
//! Kelvin–Voigt contact of the mount point with the perch surface (no tension; damping solved
//! from the restitution, active in every state), the strips' release reaction (a 4u(1−u) pulse of
//! asymmetry × strip torque about the hinge axis over the reaction time), and while holding a
//! joint: a spring–damper from the mount point to the grip point captured at contact (it pulls but
//! never pushes along the perch normal; the contact does that) and a torsion spring–damper about
//! the perch axis (angle 2·sign(w)·(q_rel.v · axis), exact to first order) with a stiffer clamp
//! spring–damper about the two axes normal to it (the wrapped strips stop the hanging drone from
//! yawing or rolling on the bar). When the joint force's
//! magnitude exceeds the current capacity the grip breaks (`Slipped`; in `Opening` the drone is
//! let go early). Each of these laws is a pure function in [`laws`], tested alone against
//! closed forms and hand-derived vectors; [`Mechanism`] only sequences them.
//!
//! **The physical model (opt-in).** [`Mechanism::new`] and [`Mechanism::paper`] build
//! the model above. [`Mechanism::physical`] (or [`Mechanism::with_physics`]
//! with a [`PerchPhysics`]) replaces the Kelvin–Voigt contact by Hunt–Crossley with regularised
//! Coulomb friction ([`contact`]: no force step at touch), captures only within a 5 mm reach with
//! the anchor on the surface (otherwise a reported miss: [`CaptureOutcome`], [`MissReason`]), and
//! holds with a grip that slips about the perch axis beyond μ·F(d)·d/2 and bends about the other
//! two ([`grip`]); the perch [`Material`] sets μ for all three and scales the capacity. A
//! [`PerchSystem`] couples the mechanism to a [`PerchBody`] (a rigid bar or a [`Branch`]'s
//! compliant tip, [`tip`]) for a simulator that integrates the tip with the vehicle: see
//! [`system`] and the README.
//!
//! **Frames, units, signs.** SI units. [`RelativeKinematics`]: the world frame is any inertial
//! frame in which the perch is at rest; `position` and `velocity` are the mount point's,
//! relative to a fixed point on the perch axis, in the world frame; `attitude` maps body vectors
//! to world vectors; `angular_velocity` is in the body frame. [`MechanismWrench`]: world frame, the force
//! on the airframe applied at the mount point, the torque a pure couple;
//! [`MechanismWrench::to_body_about_com`] moves it to the centre of mass in the body frame. `T` is `f32` or
//! `f64` (`T: nalgebra::RealField + Copy`); parameters are f64 and validated once.
#![no_std]
#![forbid(unsafe_code)]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
// `!(x <= limit)` is the range check that NaN fails too: deliberate, not a typo.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod branch;
mod capacity;
mod checks;
mod coefficients;
pub mod contact;
mod error;
mod geometry;
pub mod grip;
#[cfg(instantiate)]
pub mod instantiate;
pub mod laws;
pub mod materials;
mod mechanism;
mod outcome;
mod params;
mod physics;
mod state;
pub mod system;
pub mod tip;

pub use branch::{Branch, BranchFigures, TIP_MASS_FRACTION, TIP_POLAR_INERTIA_FRACTION};
pub use capacity::{
    CAPACITY_MARGIN, GripCapacity, PAPER_D_MAX, PAPER_D_MIN, PinchCapstan, SplitLogNormal,
};
pub use checks::{ATTITUDE_NORM_TOLERANCE, MAX_KINEMATIC, MAX_TIP_LOAD};
pub use contact::{ContactExponent, HuntCrossley, ImpactFigures};
pub use error::Error;
pub use geometry::{MAX_DIAMETER, MechanismWrench, Perch, RelativeKinematics};
pub use grip::SlippingGrip;
pub use materials::{Material, REFERENCE_FRICTION};
pub use mechanism::{MAX_STEP, Mechanism};
pub use outcome::{CaptureOutcome, MissReason};
pub use params::{
    MAX_CLOSURE_FREQUENCY, MIN_RESTITUTION, MechanismParams, PAPER_DRONE_MASS, PAPER_GRAVITY,
};
pub use physics::{CaptureRule, ContactLaw, DEFAULT_CAPTURE_REACH, GripJoint, PerchPhysics};
pub use state::{MechanismCommand, State};
pub use system::{Coupling, PerchSystem, StepReport, VehicleState};
pub use tip::{PerchBody, PerchKind, TipPose, TipState};

// The README's examples are compiled and run with the doc-tests, so they stay true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
