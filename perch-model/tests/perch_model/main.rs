//! The integration tests of `perch-model`, one binary with one module per behaviour:
//! `cargo test -p perch-model --test perch_model <module>` runs one of them.
//!
//! Property tests keep their regression seeds in `tests/proptest-regressions/<module>.txt`
//! (proptest's default place for a module of a binary whose `main.rs` is in
//! `tests/perch_model/`).

#[macro_use]
extern crate test_support;

mod common;

mod branch;
mod capacity;
mod coefficients;
mod contact;
mod edges;
mod grip;
mod hanging;
mod hostile_kinematics;
mod law_ranges;
mod laws;
mod mechanism;
mod mechanism_loads;
#[cfg(feature = "serde")]
mod serde_round_trips;
mod system;
