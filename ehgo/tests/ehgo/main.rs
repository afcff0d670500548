//! The integration tests of `ehgo`, one binary with one module per behaviour:
//! `cargo test -p ehgo --test ehgo <module>` runs one of them.
//!
//! Property tests keep their regression seeds in `tests/proptest-regressions/<module>.txt`
//! (proptest's default place for a module of a binary whose `main.rs` is in `tests/ehgo/`).

#[macro_use]
mod common;

mod analysis;
mod cascaded_error_bounds;
mod cascades_and_parameters;
mod constructors;
mod generic_observer_api;
mod golden_traces;
mod hostile_inputs;
mod noise_robust_observers;
mod robustness;
mod serde_round_trips;
mod standard_ehgo_bounds;
