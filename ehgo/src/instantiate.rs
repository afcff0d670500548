//! Concrete `f32` and `f64` instantiations, so that building this crate alone for a
//! `no_std` target (as CI does for `thumbv7em-none-eabihf` and `thumbv6m-none-eabi`) compiles
//! and code-generates every observer for both scalars. Compiled only with `--cfg instantiate`
//! (CI's `no_std` builds), where CI checks the symbols with `nm`. Not part of the API.

use nalgebra::{RealField, SVector};

use crate::{
    CascadedEhgo, CascadedEhgoParams, Error, Estimate, FilteredCascadedEhgo,
    FilteredCascadedEhgoParams, LowPowerEhgo, LowPowerEhgoParams, Observer, StandardEhgo,
    StandardEhgoParams,
};

/// One observe of `y`, then one propagate of `u`, through the trait as firmware would call it.
fn observe_and_propagate<T, O>(
    mut observer: O,
    y: [T; 3],
    u: [T; 3],
) -> Result<Estimate<T, 3>, Error>
where
    T: RealField + Copy,
    O: Observer<
            Measurement = SVector<T, 3>,
            Input = SVector<T, 3>,
            Estimate = Estimate<T, 3>,
            Error = Error,
        >,
{
    let estimate = observer.observe(&SVector::from(y))?;
    observer.propagate(&SVector::from(u))?;
    Ok(estimate)
}

macro_rules! instantiate {
    ($cascaded:ident, $standard:ident, $filtered:ident, $low_power:ident, $t:ty) => {
        /// One observe/propagate of a 3-channel low-pass-filtered cascaded EHGO.
        pub fn $filtered(y: [$t; 3], u: [$t; 3]) -> Result<Estimate<$t, 3>, Error> {
            let observer = FilteredCascadedEhgo::<$t, 3>::new(&FilteredCascadedEhgoParams::new(
                CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3),
                0.005,
            ))?;
            observe_and_propagate(observer, y, u)
        }

        /// One observe/propagate of a 3-channel limited-gain-power EHGO.
        pub fn $low_power(y: [$t; 3], u: [$t; 3]) -> Result<Estimate<$t, 3>, Error> {
            let observer = LowPowerEhgo::<$t, 3>::new(&LowPowerEhgoParams::binomial(0.02, 1e-3))?;
            observe_and_propagate(observer, y, u)
        }

        /// One observe/propagate of a 3-channel cascaded EHGO.
        pub fn $cascaded(y: [$t; 3], u: [$t; 3]) -> Result<Estimate<$t, 3>, Error> {
            let observer =
                CascadedEhgo::<$t, 3>::new(&CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3))?;
            observe_and_propagate(observer, y, u)
        }

        /// One observe/propagate of a 3-channel standard EHGO.
        pub fn $standard(y: [$t; 3], u: [$t; 3]) -> Result<Estimate<$t, 3>, Error> {
            let observer = StandardEhgo::<$t, 3>::new(&StandardEhgoParams::binomial(0.02, 1e-3))?;
            observe_and_propagate(observer, y, u)
        }
    };
}

instantiate!(cascaded_f32, standard_f32, filtered_f32, low_power_f32, f32);
instantiate!(cascaded_f64, standard_f64, filtered_f64, low_power_f64, f64);
