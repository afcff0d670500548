//! The integration tests of `sat-control`, one binary with one module per behaviour:
//! `cargo test -p sat-control --test sat_control <module>` runs one of them.

#[macro_use]
extern crate test_support;

mod common;

mod closed_loop;
mod errors_and_reference;
mod golden_traces;
mod hostile_inputs;
mod law_command;
mod output_feedback_loop;
mod pid;
mod saturation;
mod serde_round_trips;
mod tuning;
