//! Concrete `f32` and `f64` instantiations, so that building this crate alone for a
//! `no_std` target code-generates every controller for both scalars. Compiled only with
//! `--cfg instantiate` (CI's `no_std` builds), where CI checks the symbols with `nm`. Not part
//! of the API.

use ehgo::{CascadedEhgo, CascadedEhgoParams, InputGain, StandardEhgo, StandardEhgoParams};
use nalgebra::SVector;

use crate::{
    BoxLimit, ControlOutput, Controller, Error, LawParams, NominalGain, NormBall,
    OutputFeedbackLoop, Pid, PidParams, Reference, SaturatedLaw, Saturation, SmoothSat,
};

macro_rules! instantiate {
    ($position:ident, $attitude:ident, $pid:ident, $sat:ident, $t:ty) => {
        /// One tick of a cascaded position loop and one of a standard one.
        pub fn $position(y: [$t; 3]) -> Result<[ControlOutput<$t, 3>; 2], Error> {
            let law = LawParams::<3>::uniform(6.0, 5.0, 20.0, 1.2);
            let gain = InputGain::NominalMass([1.2; 3]);
            let cascaded = CascadedEhgo::<$t, 3>::new(
                &CascadedEhgoParams::uniform(4.0, 1.0, 0.02, 1e-3).with_input_gain(gain),
            )?;
            let standard = StandardEhgo::<$t, 3>::new(
                &StandardEhgoParams::binomial(0.02, 1e-3).with_input_gain(gain),
            )?;
            let mut a =
                OutputFeedbackLoop::new(cascaded, SaturatedLaw::new(&law, SmoothSat::new(0.5)?)?);
            let mut b =
                OutputFeedbackLoop::new(standard, SaturatedLaw::new(&law, SmoothSat::new(0.5)?)?);
            let r = Reference::zero();
            Ok([a.tick(&SVector::from(y), &r), b.tick(&SVector::from(y), &r)])
        }

        /// One tick of an attitude loop with a full inertia matrix.
        pub fn $attitude(y: [$t; 3]) -> Result<ControlOutput<$t, 3>, Error> {
            let rows = [[0.02, 0.0, 0.001], [0.0, 0.02, 0.0], [0.001, 0.0, 0.04]];
            let law = LawParams::<3>::uniform(30.0, 10.0, 0.5, 1.0)
                .with_nominal_gain(NominalGain::Inertia(rows));
            let observer = CascadedEhgo::<$t, 3>::new(
                &CascadedEhgoParams::uniform(4.0, 1.0, 0.01, 1e-3)
                    .with_input_gain(InputGain::InverseOf(rows)),
            )?;
            let mut attitude =
                OutputFeedbackLoop::new(observer, SaturatedLaw::new(&law, SmoothSat::new(0.2)?)?);
            Ok(Controller::tick(
                &mut attitude,
                &SVector::from(y),
                &Reference::zero(),
            ))
        }

        /// One PID update.
        pub fn $pid(y: [$t; 3], dt: $t) -> Result<ControlOutput<$t, 3>, Error> {
            let mut pid = Pid::<$t, 3>::new(&PidParams::uniform(10.0, 2.0, 4.0, 20.0, 1e-3))?;
            Ok(pid.update(&SVector::from(y), &Reference::zero(), dt))
        }

        /// The vector saturations.
        pub fn $sat(v: [$t; 3]) -> Result<[SVector<$t, 3>; 2], Error> {
            let v = SVector::from(v);
            Ok([
                BoxLimit::<$t, 3>::new([1.0, 2.0, 3.0])?.saturate(&v),
                NormBall::<$t, 3>::new(2.0)?.saturate(&v),
            ])
        }
    };
}

instantiate!(position_f32, attitude_f32, pid_f32, saturations_f32, f32);
instantiate!(position_f64, attitude_f64, pid_f64, saturations_f64, f64);
