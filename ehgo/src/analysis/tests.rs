//! The model's own checks on models no public constructor builds (those are always stable and
//! unbiased): unstable, non-finite, nilpotent, biased and overflowing channels.

use super::{ChannelModel, Column, Matrix, Quantity, cascaded_model};

/// A diagonal model `x ← r·x + y` on `states` states, the rate read from the first.
fn diagonal(states: usize, r: f64) -> ChannelModel {
    let mut a = Matrix::zeros();
    let mut b_y = Column::zeros();
    for i in 0..states {
        a[(i, i)] = r;
        b_y[i] = 1.0;
    }
    let mut c = [Column::zeros(); 2];
    c[0][0] = 1.0;
    c[1][0] = 1.0;
    ChannelModel {
        states,
        a,
        b_y,
        b_nu: Column::zeros(),
        c,
        d_y: [0.0; 2],
        sample_period: 0.01,
    }
}

#[test]
fn the_instability_check_tells_growth_from_decay() {
    assert!(!cascaded_model(0.5, 0.3, 0.01).spectral_radius_bound_exceeded());
    assert!(!diagonal(2, 0.9).spectral_radius_bound_exceeded());
    // Fast growth passes the 1e12 bound within a few squarings.
    assert!(diagonal(2, 1.5).spectral_radius_bound_exceeded());
    // Slow growth: (1 + 4.2e-11)^(2^40) ≈ 1e20 is past the bound but never infinite, so only
    // the bound (not the finiteness test) sees it.
    assert!(diagonal(1, 1.0 + 4.2e-11).spectral_radius_bound_exceeded());
    // A rotation neither grows nor shrinks: not counted as unstable.
    let mut rotation = diagonal(2, 0.0);
    rotation.a[(0, 1)] = 1.0;
    rotation.a[(1, 0)] = -1.0;
    assert!(!rotation.spectral_radius_bound_exceeded());
    // A non-finite entry counts as unstable.
    let mut broken = diagonal(2, 0.5);
    broken.a[(1, 1)] = f64::NAN;
    assert!(broken.spectral_radius_bound_exceeded());
}

/// A nilpotent model whose square has norm exactly 1e12 and whose fourth power is zero: the
/// bound is strict, and the zero power ends the check as stable.
#[test]
fn the_instability_bound_is_strict() {
    let mut model = diagonal(3, 0.0);
    model.a[(0, 1)] = 1.0;
    model.a[(1, 2)] = 1e12;
    assert!(!model.spectral_radius_bound_exceeded());
    assert!(model.noise_gain(Quantity::Rate).is_ok());
}

#[test]
fn an_unstable_model_has_no_noise_gain() {
    assert!(diagonal(2, 1.5).noise_gain(Quantity::Rate).is_err());
    assert!(diagonal(2, 0.5).noise_gain(Quantity::Rate).is_ok());
}

/// A stable model whose output gain is so large that the variance overflows has no noise
/// gain either (rather than an infinite one).
#[test]
fn an_overflowing_variance_is_refused() {
    let mut model = diagonal(1, 0.5);
    model.c[0][0] = 1e200;
    assert!(model.noise_gain(Quantity::Rate).is_err());
    model.c[0][0] = 1e100;
    let gain = model.noise_gain(Quantity::Rate).unwrap();
    assert!(gain.is_finite() && gain > 1e100);
}

/// `tracking` needs the zeros at z = 1 of an unbiased observer: a leak of 1 % in the first
/// stage removes the rate's, one in the second stage the disturbance's second zero.
#[test]
fn tracking_refuses_a_biased_observer() {
    let unbiased = cascaded_model(0.5, 0.3, 0.01);
    assert!(unbiased.tracking(Quantity::Rate).is_ok());
    assert!(unbiased.tracking(Quantity::Disturbance).is_ok());
    let mut leaky_rate = unbiased;
    leaky_rate.a[(0, 0)] -= 0.01;
    assert!(leaky_rate.tracking(Quantity::Rate).is_err());
    let mut leaky_disturbance = unbiased;
    leaky_disturbance.a[(1, 1)] -= 0.01;
    assert!(leaky_disturbance.tracking(Quantity::Rate).is_ok());
    assert!(leaky_disturbance.tracking(Quantity::Disturbance).is_err());
}

/// A low-pass adds two states: a four-state model (the low-power EHGO's size) still fits the
/// six slots, a five-state one does not.
#[test]
fn the_low_pass_fits_up_to_the_slot_count() {
    assert_eq!(diagonal(4, 0.5).behind_low_pass(0.5).unwrap().states(), 6);
    assert!(diagonal(5, 0.5).behind_low_pass(0.5).is_err());
}
