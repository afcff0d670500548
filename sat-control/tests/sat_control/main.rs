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
mod loop_kappa_and_status;
mod loop_self_reset;
mod norm_ball_components;
mod pid;
mod pid_one_step;
mod pid_ranges;
mod saturation;
mod serde_round_trips;
mod smooth_sat_knee;
mod tuning_and_attitude;
mod tuning_boundaries;
