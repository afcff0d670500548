//! Concrete `f32` and `f64` instantiations, so that building this crate alone for a
//! `no_std` target (as CI does for `thumbv7em-none-eabihf` and `thumbv6m-none-eabi`) compiles
//! and code-generates every observer for both scalars. Compiled only with `--cfg instantiate`
//! (CI's `no_std` builds), where CI checks the symbols with `nm`. Not part of the API.

use nalgebra::SVector;

use crate::{
    CascadedEhgo, CascadedEhgoParams, Error, Estimate, FilteredCascadedEhgo,
    FilteredCascadedEhgoParams, LowPowerEhgo, LowPowerEhgoParams, Observer, StandardEhgo,
    StandardEhgoParams,
};

macro_rules! instantiate {
    ($cascaded:ident, $standard:ident, $filtered:ident, $low_power:ident, $t:ty) => {
        /// One observe/propagate of a 3-channel low-pass-filtered cascaded EHGO.
        pub fn $filtered(y: [$t; 3], u: [$t; 3]) -> Result<Estimate<$t, 3>, Error> {
            let mut observer =
                FilteredCascadedEhgo::<$t, 3>::new(&FilteredCascadedEhgoParams::new(
                    CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3),
                    0.005,
                ))?;
            let estimate = observer.observe(&SVector::from(y))?;
            observer.propagate(&SVector::from(u))?;
            Ok(estimate)
        }

        /// One observe/propagate of a 3-channel limited-gain-power EHGO.
        pub fn $low_power(y: [$t; 3], u: [$t; 3]) -> Result<Estimate<$t, 3>, Error> {
            let mut observer =
                LowPowerEhgo::<$t, 3>::new(&LowPowerEhgoParams::binomial(0.02, 1e-3))?;
            let estimate = observer.observe(&SVector::from(y))?;
            observer.propagate(&SVector::from(u))?;
            Ok(estimate)
        }

        /// One observe/propagate of a 3-channel cascaded EHGO.
        pub fn $cascaded(y: [$t; 3], u: [$t; 3]) -> Result<Estimate<$t, 3>, Error> {
            let mut observer =
                CascadedEhgo::<$t, 3>::new(&CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3))?;
            let estimate = observer.observe(&SVector::from(y))?;
            observer.propagate(&SVector::from(u))?;
            Ok(estimate)
        }

        /// One observe/propagate of a 3-channel standard EHGO.
        pub fn $standard(y: [$t; 3], u: [$t; 3]) -> Result<Estimate<$t, 3>, Error> {
            let mut observer =
                StandardEhgo::<$t, 3>::new(&StandardEhgoParams::binomial(0.02, 1e-3))?;
            let estimate = observer.observe(&SVector::from(y))?;
            observer.propagate(&SVector::from(u))?;
            Ok(estimate)
        }
    };
}

instantiate!(cascaded_f32, standard_f32, filtered_f32, low_power_f32, f32);
instantiate!(cascaded_f64, standard_f64, filtered_f64, low_power_f64, f64);
