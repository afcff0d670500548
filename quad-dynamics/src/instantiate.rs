//! Concrete `f32` and `f64` instantiations, compiled only with `--cfg instantiate` (CI's
//! `no_std` builds for the Cortex-M targets), so that those builds code-generate the model for
//! both scalars; CI checks the symbols with `nm`. Not part of the API.

use nalgebra::{RealField, Vector3, convert};

use crate::{
    Allocation, Calm, Dryden, DrydenAxis, Error, EulerModel, EulerState, EulerTorque, FanJet,
    GustWindow, QuadParams, Quadrotor, RigidBodyState, SplitMix64, StepReport, ThrustTorque,
    TimeGated, Turbulence, WindField,
};

/// What one instantiation computes, returned so that none of it can be optimised away.
pub type Outputs<T> = (
    RigidBodyState<T>,
    StepReport<T>,
    Allocation<T>,
    Vector3<T>,
    EulerState<T>,
);

fn one<T: RealField + Copy>() -> Result<Outputs<T>, Error> {
    let p = QuadParams::paper_drone();
    let q = Quadrotor::<T>::new(p)?;
    let s = q.hover_state(Vector3::zeros(), T::zero());
    let wind = (
        Calm,
        TimeGated {
            inner: FanJet::<T>::new(Vector3::zeros(), Vector3::x(), convert(10.0), convert(3.0))?,
            window: GustWindow::paper_fan(),
        },
    );
    let (state, report) = q.step(&s, &q.hover_inputs(), &wind, T::zero(), convert(1e-3));
    let allocation = q
        .mixer()
        .allocate(&ThrustTorque::new(T::one(), Vector3::zeros()));
    let mut turbulence =
        Turbulence::<T>::new(Vector3::zeros(), Vector3::repeat(1.0), 1.0, 1e-3, 7)?;
    turbulence.advance();
    let mut dryden = Dryden::<T>::new(
        Vector3::zeros(),
        4.0,
        DrydenAxis::low_altitude(1.5, 7.7)?,
        1e-2,
    )?;
    dryden.advance(&mut SplitMix64::new(1));
    let gusts = turbulence.velocity(&Vector3::zeros(), T::zero())
        + dryden.velocity(&Vector3::zeros(), T::zero());
    let euler = EulerModel::<T>::from_params(&p)?.step(
        &EulerState {
            angles: Vector3::zeros(),
            rates: Vector3::zeros(),
        },
        &EulerTorque::Body(Vector3::zeros()),
        convert(1e-3),
    )?;
    Ok((state, report, allocation, gusts, euler))
}

/// One step of the paper's drone in a gated fan jet, a mixer allocation, turbulence, Dryden
/// gusts and an Euler-angle step, in `f32`.
///
/// # Errors
/// None in practice (the paper's parameters); the `Result` keeps the work observable.
pub fn model_f32() -> Result<Outputs<f32>, Error> {
    one::<f32>()
}

/// The same in `f64`.
///
/// # Errors
/// None in practice (the paper's parameters); the `Result` keeps the work observable.
pub fn model_f64() -> Result<Outputs<f64>, Error> {
    one::<f64>()
}
