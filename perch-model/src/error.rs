//! The crate's one error type.

use core::fmt;

use crate::state::{MechanismCommand, State};

/// Everything that can go wrong in this crate.
///
/// Parameter errors name the offending field; [`Error::IllegalCommand`] names the refused command
/// and the state that refused it (the mechanism is unchanged).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum Error {
    /// A parameter or input is NaN or infinite.
    NonFinite(&'static str),
    /// A parameter or input must be strictly positive.
    NonPositive(&'static str),
    /// A parameter must not be negative.
    Negative(&'static str),
    /// A parameter or input lies outside its admissible range.
    OutOfRange(&'static str),
    /// A direction vector has (almost) zero length.
    ZeroVector(&'static str),
    /// A calibration has no solution for the given data.
    NoSolution(&'static str),
    /// Two descriptions of the same quantity disagree (the capacity model's natural coil
    /// diameter and the parameters' `coil_diameter`); names the parameter.
    Mismatch(&'static str),
    /// The command is not allowed in the current state; nothing was changed.
    IllegalCommand {
        /// The refused command.
        command: MechanismCommand,
        /// The state the mechanism was (and still is) in.
        state: State,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite(name) => write!(f, "`{name}` is not finite"),
            Self::NonPositive(name) => write!(f, "`{name}` must be strictly positive"),
            Self::Negative(name) => write!(f, "`{name}` must not be negative"),
            Self::OutOfRange(name) => write!(f, "`{name}` is outside its admissible range"),
            Self::ZeroVector(name) => write!(f, "`{name}` has zero length"),
            Self::NoSolution(name) => write!(f, "calibration `{name}` has no solution"),
            Self::Mismatch(name) => {
                write!(f, "`{name}` disagrees with the capacity model's value")
            }
            Self::IllegalCommand { command, state } => {
                write!(f, "command {command:?} is illegal in state {state:?}")
            }
        }
    }
}

impl core::error::Error for Error {}
