//! Hostile inputs at every public entry point, one behaviour in two parts:
//!
//! - [`values`]: NaN, ±∞ and absurd magnitudes in measurements, references, applied inputs,
//!   time steps, estimates and parameters (property tests and typed errors);
//! - [`campaigns`]: absurd finite inputs, one test each, then the seeded campaigns (1e5
//!   hostile calls each optimised, 2e3 unoptimised, 1e6 with `--ignored`).

mod campaigns;
mod values;
