//! The error type's messages name what went wrong, and `Reference::is_finite` looks at every
//! component.

use crate::common;

use common::{Scalar, to};
use nalgebra::Vector2;
use sat_control::{Error, Reference};

/// Every message is a sentence about the named parameter or input, distinct per variant.
#[test]
fn error_messages_name_the_parameter() {
    let cases = [
        (Error::NonPositive("kp"), ["`kp`", "positive"].as_slice()),
        (Error::Negative("ki"), &["`ki`", "negative"]),
        (Error::NonFinite("bias"), &["`bias`", "finite"]),
        (Error::OutOfRange("h_s"), &["`h_s`", "range"]),
        (Error::EmptyRange("output"), &["`output`", "lower", "upper"]),
        (Error::Singular("M0"), &["`M0`", "singular"]),
        (Error::NotHurwitz("pole"), &["`pole`", "Hurwitz"]),
        (Error::SampledLoopUnstable, &["β2 < 2"]),
        (Error::NonFiniteInput, &["not finite"]),
        (Error::InputOutOfRange("applied"), &["`applied`", "range"]),
        (
            Error::Observer(ehgo::Error::NonFiniteMeasurement),
            &["observer: "],
        ),
    ];
    let mut seen = Vec::new();
    for (error, words) in cases {
        let message = error.to_string();
        for word in words {
            assert!(message.contains(word), "{error:?}: {message:?}");
        }
        assert!(!seen.contains(&message), "{error:?}: {message:?} twice");
        seen.push(message);
    }
    // The observer's own message follows the prefix.
    let inner = ehgo::Error::NonFiniteMeasurement.to_string();
    assert!(!inner.is_empty());
    assert_eq!(
        Error::from(ehgo::Error::NonFiniteMeasurement).to_string(),
        format!("observer: {inner}")
    );
}

/// `is_finite` is `true` for a finite reference and `false` as soon as any one component of
/// the position, velocity or acceleration is NaN or infinite.
fn reference_is_finite_checks_every_component<T: Scalar>() {
    let ok = Vector2::new(to::<T>(1.0), to(-2.0));
    assert!(Reference::new(ok, ok, ok).is_finite());
    assert!(Reference::<T, 2>::zero().is_finite());
    let nan = T::zero() / T::zero();
    let inf = T::one() / T::zero();
    for bad in [nan, inf, -inf] {
        for i in 0..2 {
            let mut v = ok;
            v[i] = bad;
            assert!(!Reference::new(v, ok, ok).is_finite());
            assert!(!Reference::new(ok, v, ok).is_finite());
            assert!(!Reference::new(ok, ok, v).is_finite());
            assert!(!Reference::hold(v).is_finite());
        }
    }
}
for_f32_f64!(reference_is_finite_checks_every_component);
