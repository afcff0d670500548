//! The smooth saturation at its knee `|v| = 1 + 2h_s`: the documented piecewise law puts
//! the knee itself on the plateau, so `sat(±knee) = ±(1 + h_s)` and `sat′(±knee) = 0`
//! **exactly**, not the quadratic piece evaluated there (equal in exact arithmetic, off by
//! rounding for most `h_s`: for `h_s = 0.249` the quadratic gives `1 + h_s` ± 1 ulp in both
//! `f32` and `f64`, and its derivative is a rounding residue for `h_s = 0.01`).

use crate::common;

use common::{Scalar, to};
use sat_control::SmoothSat;

fn the_knee_is_on_the_plateau<T: Scalar>() {
    for h_s in [0.01, 0.1, 0.249, 0.445, 0.5, 1.0] {
        let sat = SmoothSat::<T>::new(h_s).unwrap();
        let knee: T = to(1.0 + 2.0 * h_s);
        let ceiling = T::one() + to::<T>(h_s);
        assert_eq!(sat.ceiling(), ceiling);
        assert_eq!(sat.apply(knee), ceiling, "h_s = {h_s}");
        assert_eq!(sat.apply(-knee), -ceiling, "h_s = {h_s}");
        assert_eq!(sat.derivative(knee), T::zero(), "h_s = {h_s}");
        assert_eq!(sat.derivative(-knee), T::zero(), "h_s = {h_s}");
    }
}
for_f32_f64!(the_knee_is_on_the_plateau);
