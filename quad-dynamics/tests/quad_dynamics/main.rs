//! The integration tests of `quad-dynamics`, one binary with one module per behaviour:
//! `cargo test -p quad-dynamics --test quad_dynamics <module>` runs one of them.
//!
//! Property tests keep their regression seeds in `tests/proptest-regressions/<module>.txt`
//! (proptest's default place for a module of a binary whose `main.rs` is in
//! `tests/quad_dynamics/`).

#[macro_use]
extern crate test_support;

mod contracts;
mod dryden_turbulence;
mod hostile_inputs;
mod laws;
mod rotorpy_golden_traces;
#[cfg(feature = "serde")]
mod serde_round_trips;
mod truth_model;
