//! The harness's one error type: every fallible function of `perching-mission` returns
//! [`Result<T>`](Result), and each variant says where to look.

use std::fmt;
use std::path::PathBuf;

use crate::family::Family;

/// Which of a family's two loops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LoopKind {
    /// The world-frame position loop (force out).
    Position,
    /// The attitude loop (generalised torque out).
    Attitude,
}

impl fmt::Display for LoopKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            LoopKind::Position => "position",
            LoopKind::Attitude => "attitude",
        })
    }
}

/// An error of one of the four libraries, kept as the library's own typed value.
#[derive(Debug, Clone, PartialEq)]
pub enum LibraryError {
    /// From `ehgo` (an observer's parameters).
    Ehgo(ehgo::Error),
    /// From `sat-control` (a law, a PID, a loop, a tuning helper).
    SatControl(sat_control::Error),
    /// From `quad-dynamics` (the airframe, the wind).
    QuadDynamics(quad_dynamics::Error),
    /// From `perch-model` (the mechanism, the perch).
    PerchModel(perch_model::Error),
}

impl fmt::Display for LibraryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LibraryError::Ehgo(e) => write!(f, "ehgo: {e}"),
            LibraryError::SatControl(e) => write!(f, "sat-control: {e}"),
            LibraryError::QuadDynamics(e) => write!(f, "quad-dynamics: {e}"),
            LibraryError::PerchModel(e) => write!(f, "perch-model: {e}"),
        }
    }
}

impl From<ehgo::Error> for LibraryError {
    fn from(e: ehgo::Error) -> Self {
        LibraryError::Ehgo(e)
    }
}
impl From<sat_control::Error> for LibraryError {
    fn from(e: sat_control::Error) -> Self {
        LibraryError::SatControl(e)
    }
}
impl From<quad_dynamics::Error> for LibraryError {
    fn from(e: quad_dynamics::Error) -> Self {
        LibraryError::QuadDynamics(e)
    }
}
impl From<perch_model::Error> for LibraryError {
    fn from(e: perch_model::Error) -> Self {
        LibraryError::PerchModel(e)
    }
}

/// Everything that can go wrong in the harness.
#[derive(Debug)]
#[non_exhaustive]
pub enum Error {
    /// A scenario or study field outside its range (or not finite). `field` is the name in
    /// the configuration file; the CLI prints the flag that set it.
    Field {
        /// The field, as spelled in the configuration file (`scenario.fan_speed`).
        field: &'static str,
        /// The refused value, as given.
        value: String,
        /// The accepted range or set, in words (`[0, 40] m/s`).
        range: String,
    },
    /// A library refused a parameter while a family's loops were built.
    Build {
        /// The family being built.
        family: Family,
        /// The loop being built.
        loop_kind: LoopKind,
        /// The library's refusal.
        source: LibraryError,
    },
    /// A library refused a parameter of the simulated world (vehicle, mechanism, wind, a
    /// mechanism-lab experiment).
    Model {
        /// What was being built (`vehicle`, `mechanism`, `fan`, `turbulence`, …).
        what: &'static str,
        /// The library's refusal.
        source: LibraryError,
    },
    /// A harness bug met in flight: a command the mechanism refused although the sequence
    /// believed it legal, or a loop that could not be restarted.
    Harness {
        /// Mission time \[s\].
        t: f64,
        /// What happened.
        what: String,
        /// The library's refusal, if one caused it.
        source: Option<LibraryError>,
    },
    /// A study that cannot answer: no grid point succeeded, an empty seed list, …
    Study(String),
    /// A file of records or a configuration file that does not parse.
    Parse {
        /// The file (or `<input>`).
        path: PathBuf,
        /// The line, 1-based, when known.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// Reading or writing a file.
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A flight log that `mission replay` cannot replay: the sample flight not found, a topic
    /// or a field the replay needs missing.
    Replay(String),
    /// A figure could not be drawn.
    Figure {
        /// The figure's file.
        path: PathBuf,
        /// The plotting library's message.
        message: String,
    },
}

/// The harness's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// A field outside its range.
    pub fn field(field: &'static str, value: impl fmt::Display, range: impl Into<String>) -> Self {
        Error::Field {
            field,
            value: value.to_string(),
            range: range.into(),
        }
    }

    /// A library refusal while building part of the world.
    pub fn model(what: &'static str, source: impl Into<LibraryError>) -> Self {
        Error::Model {
            what,
            source: source.into(),
        }
    }

    /// A library refusal while building a family's loop.
    pub fn build(family: Family, loop_kind: LoopKind, source: impl Into<LibraryError>) -> Self {
        Error::Build {
            family,
            loop_kind,
            source: source.into(),
        }
    }

    /// A harness bug at mission time `t`.
    pub fn harness(t: f64, what: impl Into<String>, source: Option<LibraryError>) -> Self {
        Error::Harness {
            t,
            what: what.into(),
            source,
        }
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// A figure error on `path`.
    pub fn figure(path: impl Into<PathBuf>, message: impl fmt::Display) -> Self {
        Error::Figure {
            path: path.into(),
            message: message.to_string(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Field {
                field,
                value,
                range,
            } => write!(f, "{field} = {value} is outside {range}"),
            Error::Build {
                family,
                loop_kind,
                source,
            } => write!(f, "{family} {loop_kind} loop: {source}"),
            Error::Model { what, source } => write!(f, "{what}: {source}"),
            Error::Harness { t, what, source } => {
                write!(f, "t = {t:.3} s: {what}")?;
                match source {
                    Some(e) => write!(f, ": {e}"),
                    None => Ok(()),
                }
            }
            Error::Study(what) | Error::Replay(what) => f.write_str(what),
            Error::Parse {
                path,
                line,
                message,
            } => match line {
                Some(line) => write!(f, "{}:{line}: {message}", path.display()),
                None => write!(f, "{}: {message}", path.display()),
            },
            Error::Io { path, source } => write!(f, "{}: {source}", path.display()),
            Error::Figure { path, message } => write!(f, "{}: {message}", path.display()),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}
