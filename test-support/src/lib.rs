//! Dev-only support for the integration tests of the workspace's libraries (`publish = false`;
//! the libraries name it only as a path `[dev-dependencies]` entry, which `cargo publish`
//! strips):
//!
//! - [`SplitMix64`], the one seeded generator of the tests (the `rand_core` one the libraries
//!   ship is `quad_dynamics::SplitMix64`; the campaigns need only its draws);
//! - [`hostile`] and [`mixed`], the one hostile-value generator (NaN, ±∞, ±0, subnormals,
//!   `MAX` of the scalar and of `f64`, values that overflow only in `f32`, values at and just
//!   beyond a stated range);
//! - [`for_f32_f64!`], which runs a test body for `f32` and for `f64`, and
//!   [`hostile_campaign!`], a campaign's quick tests and its full (ignored) one;
//! - [`Scalar`], the scalars under test with their rounding and the tolerances built on it;
//! - [`edited`], a value with one field changed;
//! - [`by_profile`], a campaign's size in the optimised test runs and in the unoptimised one;
//! - with the `serde` feature, `round_trip` and `assert_round_trip`, the JSON round trip of
//!   the libraries' serde tests, `assert_written_as` and `assert_serialises_as`, their pinned
//!   formats, and `config_number`/`config_vector`, the values they send.
//!
//! ```
//! use test_support::{SplitMix64, hostile};
//! let mut rng = SplitMix64::new(16);
//! let v = hostile(&mut rng, 1.0, f64::from(f32::MAX));
//! assert!(v.is_nan() || v.abs() >= 0.0);
//! ```

#![forbid(unsafe_code)]

mod hostile;
#[cfg(feature = "serde")]
mod json;
mod macros;
mod rng;
mod scalar;

pub use hostile::{hostile, mixed};
#[cfg(feature = "serde")]
pub use json::{
    assert_round_trip, assert_serialises_as, assert_written_as, config_number, config_vector,
    round_trip,
};
pub use rng::SplitMix64;
pub use scalar::{Scalar, to};

/// `value` after `edit`: a parameter set with one field changed, written on one line
/// (`edited(ok, |p| p.kd = [f64::NAN; 3])`) where a struct update takes five.
pub fn edited<P>(mut value: P, edit: impl FnOnce(&mut P)) -> P {
    edit(&mut value);
    value
}

/// Inputs per entry point and scalar in a full (ignored) hostile campaign.
pub const FULL_CAMPAIGN: usize = 1_000_000;

/// A campaign's size by build profile: `optimised` where debug assertions are off (the README's
/// `--profile ci-test`, `--release`, and the `mutants` profile), `unoptimised` where they are on
/// (`cargo test -p <crate>`, so that a developer's loop takes minutes). This crate is built
/// with the profile of the tests that call it.
#[must_use]
pub const fn by_profile<T: Copy>(optimised: T, unoptimised: T) -> T {
    if cfg!(debug_assertions) {
        unoptimised
    } else {
        optimised
    }
}
