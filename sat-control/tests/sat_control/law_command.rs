//! The saturated law's command against its documented formula, term by term and with its
//! status: `a_c = ff·r̈ − kp·(y − r) − kd·(x̂2 − ṙ) − x̂3 − κ`, `u = B·sat(m0·a_c/B)`.
//!
//! Every number is a small binary fraction, so `f32` and `f64` compute them exactly.

use crate::common;

use common::{Scalar, to};
use ehgo::Estimate;
use nalgebra::{SVector, Vector1, Vector2};
use sat_control::{Error, LawParams, NominalGain, Reference, SaturatedLaw, SmoothSat, Status};

fn v1<T: Scalar>(v: f64) -> SVector<T, 1> {
    Vector1::new(to(v))
}

/// `kp = 4`, `kd = 2`, `B = 8`, `m0 = 2`, `κ = 1/32`, `h_s = 0.5`.
fn law_with<T: Scalar>(feed_forward: bool) -> SaturatedLaw<T, 1> {
    let p = LawParams::uniform(4.0, 2.0, 8.0, 2.0)
        .with_known_acceleration([0.03125])
        .with_feed_forward(feed_forward);
    SaturatedLaw::new(&p, SmoothSat::new(0.5).unwrap()).unwrap()
}

fn estimate<T: Scalar>(rate: f64, disturbance: f64) -> Estimate<T, 1> {
    Estimate {
        rate: v1(rate),
        disturbance: v1(disturbance),
    }
}

/// `y = 0.5`, `r = 0.25`, `ṙ = 0.25`, `r̈ = 0.125`, `x̂2 = 0.5`, `x̂3 = 0.0625`:
/// `a_c = 0.125 − 4·0.25 − 2·(0.5 − 0.25) − 0.0625 − 0.03125 = −1.46875`, and
/// `m0·a_c/B = −0.3671875` is in the linear region, so `u = 2·a_c = −2.9375`, `Ok`.
/// Without feed-forward `a_c = −1.59375`, `u = −3.1875`. With `ṙ = −0.25` the rate term is
/// `−2·0.75 = −1.5`: `a_c = −2.46875`, `u = −4.9375`.
fn command_is_the_documented_law<T: Scalar>() {
    let y = v1::<T>(0.5);
    let x = estimate::<T>(0.5, 0.0625);
    let r = Reference::new(v1(0.25), v1(0.25), v1(0.125));
    let law = law_with::<T>(true);
    assert_eq!(law.desired_acceleration(&y, &x, &r), v1(-1.46875));
    let cmd = law.command(&y, &x, &r);
    assert_eq!((cmd.u, cmd.status), (v1(-2.9375), Status::Ok));

    let off = law_with::<T>(false);
    assert_eq!(off.desired_acceleration(&y, &x, &r), v1(-1.59375));
    let cmd = off.command(&y, &x, &r);
    assert_eq!((cmd.u, cmd.status), (v1(-3.1875), Status::Ok));

    let backwards = Reference::new(v1(0.25), v1(-0.25), v1(0.125));
    assert_eq!(law.desired_acceleration(&y, &x, &backwards), v1(-2.46875));
    let cmd = law.command(&y, &x, &backwards);
    assert_eq!((cmd.u, cmd.status), (v1(-4.9375), Status::Ok));
}
for_f32_f64!(command_is_the_documented_law);

/// The status says whether the saturation changed its argument `v = m0·a_c/B = a_c/4`. With
/// `x̂3 = −κ` and a zero reference `a_c = −kp·y`:
/// - `v = ±1` exactly (`y = ∓1`) is the identity, `u = ±B = ±8`, `Ok`;
/// - `v = 1.5` (`a_c = 6`) is in the smooth region: `sat = 1.5 − 0.5²/2 = 1.375`,
///   `u = 11`, `Saturated`;
/// - `v = −3` (`a_c = −12`) is beyond the knee `1 + 2h_s = 2`: `u = −B(1 + h_s) = −12`.
fn status_says_whether_the_saturation_acted<T: Scalar>() {
    let law = law_with::<T>(true);
    let r = Reference::zero();
    // x̂3 = −κ: a_c = −kp·y.
    let x = estimate::<T>(0.0, -0.03125);
    for (y, u, status) in [
        (-1.0, 8.0, Status::Ok),
        (1.0, -8.0, Status::Ok),
        (-1.5, 11.0, Status::Saturated),
        (3.0, -12.0, Status::Saturated),
    ] {
        let cmd = law.command(&v1(y), &x, &r);
        assert_eq!((cmd.u, cmd.status), (v1(u), status), "y = {y}");
    }
}
for_f32_f64!(status_says_whether_the_saturation_acted);

/// The inertia must be symmetric to within `1e-9·max|M0|`: with `max|M0| = 4` an
/// asymmetry of exactly `4e-9` (the tolerance, reached, not exceeded) is accepted, twice
/// that is refused.
#[test]
fn inertia_symmetry_tolerance_is_relative_and_inclusive() {
    let inertia = |off: f64| {
        let p = LawParams::<2>::uniform(4.0, 2.0, 8.0, 1.0)
            .with_nominal_gain(NominalGain::Inertia([[4.0, off], [0.0, 4.0]]));
        SaturatedLaw::<f64, 2>::new(&p, SmoothSat::new(0.5).unwrap()).map(|_| ())
    };
    assert_eq!(inertia(4e-9), Ok(()));
    assert_eq!(inertia(8e-9), Err(Error::OutOfRange("M0")));
    // An inertia acts through the full matrix: `u = B·sat(M0·a_c/B)` with `M0 = 4·I`,
    // `a_c = −kp·y = (−0.25, 0.5)` for `y = (1/16, −1/8)`: `u = (−1, 2)`.
    let p = LawParams::<2>::uniform(4.0, 2.0, 8.0, 1.0)
        .with_nominal_gain(NominalGain::Inertia([[4.0, 0.0], [0.0, 4.0]]));
    let law = SaturatedLaw::<f64, 2>::new(&p, SmoothSat::new(0.5).unwrap()).unwrap();
    let cmd = law.command(
        &Vector2::new(0.0625, -0.125),
        &Estimate::zero(),
        &Reference::zero(),
    );
    assert_eq!((cmd.u, cmd.status), (Vector2::new(-1.0, 2.0), Status::Ok));
}
