//! Precision near `z = 1`: the DC gain, the ramp errors and the frequency response of a
//! multiple pole close to 1 against factored closed forms (where the expanded polynomials lose
//! up to every digit), and the step summary's settling on its own rounding.

use super::*;
use nalgebra::Complex;

fn modulus(c: Complex<f64>) -> f64 {
    c.re.hypot(c.im)
}

/// The filtered cascade with `l1 = l2 = 1` and `τ = ε`: every pole at `q = e^{−h/ε}` (the two
/// stages, the measurement's low-pass, and the known input's low-pass, which `y` does not
/// drive: a quadruple pole in the expanded polynomials). Its tracking transfers are
/// - `x̂3/x3 = β³(z⁻¹ + z⁻²)/2 / (1 − qz⁻¹)³`, ramp error `h/β + h(1/β − 1/2) + h(1 − β)/β`;
/// - `x̂2/x2 = β²(1 + z⁻¹)/2 / (1 − qz⁻¹)²`, ramp error `h(1/β − 1/2) + h(1 − β)/β`;
///
/// with `β = 1 − q` for the model's own (rounded) `q`. Returns the model, `q`, `h`.
fn quadruple_pole(h_over_eps: f64) -> (ChannelModel, f64, f64) {
    let (eps, h) = (0.05, 0.05 * h_over_eps);
    let d = Discretization::MatchedPole;
    let model = Design::Filtered {
        l1: 1.0,
        l2: 1.0,
        eps,
        h,
        tau: eps,
        d,
    }
    .model();
    (model, 1.0 - d.beta(h_over_eps), h)
}

/// The closed forms of [`quadruple_pole`] at `z = e^{jθ}`, factored (no cancellation):
/// `1 − qe^{−jθ} = β + q(2sin²(θ/2) + j·sin θ)`.
fn closed_form(quantity: Quantity, q: f64, theta: f64) -> Complex<f64> {
    let beta = 1.0 - q;
    let zinv = Complex::new(theta.cos(), -theta.sin());
    let s = (0.5 * theta).sin();
    let pole = Complex::new(beta + q * 2.0 * s * s, q * theta.sin());
    match quantity {
        Quantity::Disturbance => beta.powi(3) * (zinv + zinv * zinv) * 0.5 / (pole * pole * pole),
        Quantity::Rate => beta * beta * (1.0 + zinv) * 0.5 / (pole * pole),
    }
}

fn closed_ramp(quantity: Quantity, q: f64, h: f64) -> f64 {
    let beta = 1.0 - q;
    let rate = h * (1.0 / beta - 0.5) + h * q / beta;
    match quantity {
        Quantity::Disturbance => h / beta + rate,
        Quantity::Rate => rate,
    }
}

/// The polynomials' own DC gain `Σn_k/Σd_k`, the form `dc_gain` does not use (it solves the
/// state space), to show what the polynomials lose near `z = 1`.
fn polynomial_dc_gain(tf: &TransferFunction) -> f64 {
    tf.numerator().iter().sum::<f64>() / tf.denominator().iter().sum::<f64>()
}

/// Measured: the polynomials' DC gain of `x̂3/x3` is off by 1.1e-9 at `h/ε = 0.02` (poles at
/// 0.98), 5.4e-8 at 5e-3, 3.6e-4 at 1e-3 and 0.11 at 2e-4 (the ramp error likewise: 1.1e-9,
/// 5.5e-8, 3.6e-4, 0.11 relative). The state space gives both within 3e-13 everywhere here.
#[test]
fn dc_gains_and_ramp_errors_near_a_quadruple_pole_at_one_are_exact() {
    for &(h_over_eps, polynomial_error) in &[
        (0.4, 0.0),
        (0.1, 0.0),
        (0.02, 5e-10),
        (5e-3, 2e-8),
        (1e-3, 1e-4),
        (2e-4, 1e-2),
    ] {
        let (model, q, h) = quadruple_pole(h_over_eps);
        for quantity in [Quantity::Disturbance, Quantity::Rate] {
            let tf = model.tracking(quantity).unwrap();
            let dc = tf.dc_gain();
            assert!(
                (dc - 1.0).abs() <= 1e-12,
                "h/ε = {h_over_eps} {quantity:?}: dc gain {dc}"
            );
            let ramp = model.ramp_error(quantity).unwrap();
            let closed = closed_ramp(quantity, q, h);
            assert!(
                (ramp / closed - 1.0).abs() <= 1e-12,
                "h/ε = {h_over_eps} {quantity:?}: ramp error {ramp} against {closed}"
            );
            if quantity == Quantity::Disturbance && polynomial_error > 0.0 {
                // The loss the state space removes is there in the polynomials.
                let lost = (polynomial_dc_gain(&tf) - 1.0).abs();
                assert!(
                    lost > polynomial_error,
                    "h/ε = {h_over_eps}: the polynomials lose only {lost}"
                );
            }
        }
    }
}

/// `response` and `magnitude` of the tracking transfers against the factored closed forms,
/// from `10⁻⁶` of the Nyquist frequency (where the polynomials cancel most) to near Nyquist.
/// Measured: the largest relative error of `x̂3` is 7.5e-13 (h/ε = 2e-4, θ = 3e-3), where the
/// polynomials evaluated directly lose 2.7e-2 at θ = 3e-6; `x̂2`'s largest absolute error is
/// 2.3e-13.
#[test]
fn tracking_responses_near_a_quadruple_pole_at_one_are_exact() {
    for &h_over_eps in &[0.1, 0.02, 5e-3, 1e-3, 2e-4] {
        let (model, q, h) = quadruple_pole(h_over_eps);
        for quantity in [Quantity::Disturbance, Quantity::Rate] {
            let tf = model.tracking(quantity).unwrap();
            for &theta in &[3e-6, 1e-4, 3e-3, 0.05, 0.7, 3.0] {
                let expect = closed_form(quantity, q, theta);
                let (re, im) = tf.response(theta / h);
                let error = modulus(Complex::new(re, im) - expect);
                // Relative 1e-12, and an absolute floor for `x̂2`'s high frequencies, where its
                // feedthrough `d = 1 − c·w/h` (of order 1/β) cancels to a value of order β².
                let tol = 1e-12 * modulus(expect) + 5e-16 / h_over_eps;
                assert!(
                    error <= tol,
                    "h/ε = {h_over_eps} {quantity:?} θ = {theta}: ({re}, {im}) against {expect}"
                );
                let magnitude = tf.magnitude(theta / h);
                assert!(
                    (magnitude - modulus(expect)).abs() <= tol,
                    "h/ε = {h_over_eps} {quantity:?} θ = {theta}: |T| = {magnitude}"
                );
            }
        }
    }
}

/// The step summary on a grid of every kind of observer over `h/ε` from 0.4 to 2e-4 (where a
/// run of the polynomials would never settle into a 1e-12 band, the band being below the
/// response's own rounding, and would report a rounding-noise peak above 1):
/// the final value is 1 to 1e-12, a response whose tracking impulse response is non-negative
/// (monotone) peaks at exactly its final value, which it reaches within 200ε, and one that
/// overshoots reports the sequence's peak.
#[test]
fn the_step_summary_settles_on_its_own_rounding() {
    let d = Discretization::MatchedPole;
    for &h_over_eps in &[0.4, 0.05, 5e-3, 2e-4] {
        let (eps, h) = (0.05, 0.05 * h_over_eps);
        let grid = [
            Design::Cascaded {
                l1: 2.0,
                l2: 1.0,
                eps,
                h,
                d,
            },
            Design::Cascaded {
                l1: 1.0,
                l2: 1.0,
                eps,
                h,
                d,
            },
            Design::Standard {
                eps,
                h,
                filtered: false,
                d,
            },
            Design::Standard {
                eps,
                h,
                filtered: true,
                d,
            },
            Design::Filtered {
                l1: 1.0,
                l2: 1.0,
                eps,
                h,
                tau: eps,
                d,
            },
            Design::LowPower { eps, h },
        ];
        for design in grid {
            let model = design.model();
            let summary = model.disturbance_step().unwrap();
            assert!(
                (summary.final_value - 1.0).abs() <= 1e-12,
                "{design:?}: {summary:?}"
            );
            let tf = model.tracking(Quantity::Disturbance).unwrap();
            // The cascades' responses are monotone (their tracking transfers are products of
            // first-order lags with a positive numerator). The others are judged on their
            // polynomial impulse and step responses where those are accurate, h/ε ≥ 0.05 (at
            // 5e-3 the filtered cascade's polynomial run peaks at 1 + 4e-7, rounding noise); the
            // slowest time constant is at most 2ε, so 200ε covers the response.
            let provably_monotone =
                matches!(design, Design::Cascaded { .. } | Design::Filtered { .. });
            let reference = (h_over_eps >= 0.05).then(|| {
                let n = (200.0 / h_over_eps) as usize;
                let g = impulse(&tf, n);
                let largest = max_abs(&g);
                let mut step = vec![0.0; n];
                tf.filter(&vec![1.0; n], &mut step);
                let peak = step.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v));
                (g.iter().all(|&v| v >= -1e-9 * largest), peak)
            });
            // Where the polynomial responses are accurate, a cascade's is monotone too.
            if let Some((reference_monotone, _)) = reference {
                assert!(reference_monotone || !provably_monotone, "{design:?}");
            }
            let monotone = reference.map_or(provably_monotone, |(monotone, _)| monotone);
            if monotone {
                assert_eq!(
                    summary.peak, summary.final_value,
                    "{design:?}: a monotone response peaks at its final value"
                );
                assert!(
                    summary.peak_time <= 200.0 * eps,
                    "{design:?}: final value reached at {}",
                    summary.peak_time
                );
            } else if reference.is_some() {
                assert!(
                    summary.peak > summary.final_value,
                    "{design:?}: {summary:?}"
                );
            } else {
                assert!(
                    summary.peak >= summary.final_value,
                    "{design:?}: {summary:?}"
                );
            }
            if let Some((_, peak)) = reference {
                assert!(
                    (summary.peak - peak).abs() <= 1e-9,
                    "{design:?}: {summary:?} against {peak}"
                );
            }
            assert!(
                summary.rise_time > 0.0 && summary.rise_time < 10.0 * eps,
                "{design:?}"
            );
            assert!(
                summary.peak_time >= summary.rise_time,
                "{design:?}: {summary:?}"
            );
        }
    }
}
