//! The perching mission of the cascaded-EHGO paper, as a tested library: the simulated
//! [`world`] (the truth model of `quad-dynamics` and the mechanism of `perch-model`, stepped
//! together at 1 kHz, with sensors of seeded noise and latency), the [`flight`] computer that
//! sees only those sensors (the sequence, the position loop at 100 Hz, the attitude loop at
//! 500 Hz, five controller families from `sat-control` + `ehgo` tuned by one procedure), one
//! [`mission`] loop between them, the [`record`] it keeps, the [`study`] runs built on it and
//! the [`report`] a reader sees; [`replay`] runs the observers on a real PX4 flight log.
//!
//! ```no_run
//! use perching_mission::{Family, Scenario, Tuning, mission};
//! let result = mission::run(Family::CascadedEhgo, &Scenario::nominal(1), &Tuning::default())?;
//! assert!(result.outcome.success);
//! # Ok::<(), perching_mission::Error>(())
//! ```

pub mod config;
pub mod csv;
pub mod error;
pub mod family;
pub mod flight;
pub mod mechanism_lab;
pub mod mission;
pub mod record;
pub mod replay;
pub mod report;
pub mod scenario;
pub mod signals;
pub mod stats;
pub mod study;
pub mod world;

pub use error::{Error, Result};
pub use flight::{Family, FlightController, Tuning};
pub use scenario::Scenario;
