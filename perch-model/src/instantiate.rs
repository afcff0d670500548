//! Concrete `f32` and `f64` instantiations, compiled only with `--cfg instantiate` (CI's
//! `no_std` builds for the Cortex-M targets), so that those builds code-generate the mechanism
//! and the perch system for both scalars; CI checks the symbols with `nm`. Not part of the API.

use nalgebra::{RealField, UnitQuaternion, Vector3, convert};

use crate::{
    Branch, Error, Material, Mechanism, MechanismParams, MechanismWrench, Perch, PerchKind,
    PerchSystem, PinchCapstan, SplitLogNormal, TipState, VehicleState,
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

fn system<T: RealField + Copy>() -> Result<MechanismWrench<T>, Error> {
    let kind = PerchKind::Branch(Branch::wooden(0.035, 1.2));
    let mut sys = PerchSystem::<T>::physical(kind, [0.0, 1.0, 0.0], Material::Wood)?;
    let vehicle = VehicleState {
        position: Vector3::new(T::zero(), T::zero(), convert(-0.11)),
        velocity: Vector3::zeros(),
        attitude: UnitQuaternion::identity(),
        angular_velocity: Vector3::zeros(),
    };
    sys.mechanism_mut().trigger()?;
    let c = sys.coupling(&TipState::rest(), &vehicle)?;
    let tip = TipState::rest().add_scaled(&c.tip_rate, convert(1e-3));
    Ok(sys.step(convert(1e-3), &tip, &vehicle)?.coupling.on_vehicle)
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

/// One coupled step of the physical mechanism on a 35 mm × 1.2 m branch in `f32`.
///
/// # Errors
/// None in practice; the `Result` keeps the work observable.
pub fn system_f32() -> Result<MechanismWrench<f32>, Error> {
    system::<f32>()
}

/// One coupled step of the physical mechanism on a 35 mm × 1.2 m branch in `f64`.
///
/// # Errors
/// None in practice; the `Result` keeps the work observable.
pub fn system_f64() -> Result<MechanismWrench<f64>, Error> {
    system::<f64>()
}
