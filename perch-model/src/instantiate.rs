//! Concrete `f32` and `f64` instantiations, compiled only with `--cfg instantiate` (CI's
//! `no_std` builds for the Cortex-M targets), so that those builds code-generate the mechanism
//! for both scalars; CI checks the symbols with `nm`. Not part of the API.

use nalgebra::{RealField, UnitQuaternion, Vector3, convert};

use crate::{
    Error, Mechanism, MechanismParams, MechanismWrench, Perch, PinchCapstan, SplitLogNormal,
};

fn one<T: RealField + Copy>() -> Result<(MechanismWrench<T>, MechanismWrench<T>), Error> {
    let params = MechanismParams::paper_mechanism();
    let mut m = Mechanism::<T>::new(&params, PinchCapstan::paper())?;
    let mut fitted = Mechanism::<T, SplitLogNormal<T>>::new(&params, SplitLogNormal::paper_fit())?;
    let perch = Perch::horizontal_y(convert::<f64, T>(0.05))?;
    let kin = m.kinematics(
        perch,
        Vector3::zeros(),
        Vector3::zeros(),
        UnitQuaternion::identity(),
        Vector3::zeros(),
    );
    m.trigger()?;
    fitted.trigger()?;
    let w = m.step(convert(1e-3), &kin)?;
    let fitted_w = fitted.step(convert(1e-3), &kin)?;
    Ok((w + m.wrench(&kin)?, fitted_w))
}

/// Trigger and one step of the paper's mechanism (both capacity models) in `f32`.
///
/// # Errors
/// None in practice (the paper's parameters); the `Result` keeps the work observable.
pub fn mechanism_f32() -> Result<(MechanismWrench<f32>, MechanismWrench<f32>), Error> {
    one::<f32>()
}

/// Trigger and one step of the paper's mechanism (both capacity models) in `f64`.
///
/// # Errors
/// None in practice (the paper's parameters); the `Result` keeps the work observable.
pub fn mechanism_f64() -> Result<(MechanismWrench<f64>, MechanismWrench<f64>), Error> {
    one::<f64>()
}
