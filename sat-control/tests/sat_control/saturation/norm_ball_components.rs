//! The norm ball on vectors with NaN or infinite components, and just inside its radius:
//! NaN counts as 0 (the finite components are kept), an infinite component gives the
//! direction of the infinite components alone (with their signs), and a vector whose norm
//! is at most the radius is returned as it is.

use crate::common;

use common::{Scalar, to};
use nalgebra::Vector3;
use sat_control::{NormBall, Saturation};

fn v3<T: Scalar>(x: f64, y: f64, z: f64) -> Vector3<T> {
    Vector3::new(to(x), to(y), to(z))
}

fn nan_and_infinite_components<T: Scalar>() {
    let ball = NormBall::<T, 3>::new(5.0).unwrap();
    let nan = T::zero() / T::zero();
    let inf = T::one() / T::zero();
    // NaN alone counts as 0: (3, NaN, −4) has norm 5 = radius, kept.
    assert_eq!(
        ball.saturate(&Vector3::new(to(3.0), nan, to(-4.0))),
        v3(3.0, 0.0, -4.0)
    );
    // (1, NaN, 2) is well inside.
    assert_eq!(
        ball.saturate(&Vector3::new(to(1.0), nan, to(2.0))),
        v3(1.0, 0.0, 2.0)
    );
    // +∞ points along +x whatever the finite components: (5, 0, 0); −∞ along −x.
    assert_eq!(
        ball.saturate(&Vector3::new(inf, to(1.0), to(-2.0))),
        v3(5.0, 0.0, 0.0)
    );
    assert_eq!(
        ball.saturate(&Vector3::new(-inf, to(1.0), nan)),
        v3(-5.0, 0.0, 0.0)
    );
    // Two infinite components of opposite signs: the diagonal (1, 0, −1)·5/√2.
    let u = ball.saturate(&Vector3::new(inf, to(3.0), -inf));
    let d: f64 = 5.0 / 2.0_f64.sqrt();
    let tol = 4.0 * f64::from(f32::EPSILON) * 5.0;
    let (x, y, z): (f64, f64, f64) = (u[0].into(), u[1].into(), u[2].into());
    assert!(
        (x - d).abs() < tol && y == 0.0 && (z + d).abs() < tol,
        "{u:?}"
    );
}
for_f32_f64!(nan_and_infinite_components);

/// Inside the ball means `‖v‖ ≤ radius`, whatever the largest component: `(1.5, 0, 0)` and
/// `(0, −1.75, 0)` in the ball of radius 2 are kept (their norms, 1.5 and 1.75, are within
/// one of the radius), `(2.5, 0, 0)` becomes `(2, 0, 0)`, and `(0, 3, 4)` (norm 5) becomes
/// `(0, 1.2, 1.6)`.
fn inside_means_norm_within_radius<T: Scalar>() {
    let ball = NormBall::<T, 3>::new(2.0).unwrap();
    assert_eq!(ball.saturate(&v3(1.5, 0.0, 0.0)), v3(1.5, 0.0, 0.0));
    assert_eq!(ball.saturate(&v3(0.0, -1.75, 0.0)), v3(0.0, -1.75, 0.0));
    assert_eq!(ball.saturate(&v3(2.5, 0.0, 0.0)), v3(2.0, 0.0, 0.0));
    let u = ball.saturate(&v3(0.0, 3.0, 4.0));
    let (y, z): (f64, f64) = (u[1].into(), u[2].into());
    let tol = 4.0 * f64::from(f32::EPSILON);
    assert!(
        u[0] == T::zero() && (y - 1.2).abs() < tol && (z - 1.6).abs() < tol,
        "{u:?}"
    );
}
for_f32_f64!(inside_means_norm_within_radius);
