//! The controller families the harness flies: the paper's three and `ehgo`'s two
//! noise-robust observers, by one name everywhere (CLI, configuration files, records).

use std::fmt;

use clap::ValueEnum;
use serde::{Deserialize, Serialize};

/// Which controller family flies.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    /// Classical PID (the paper's "well-tuned" baseline).
    Pid,
    /// Khalil's extended high-gain observer with the saturated law.
    #[value(alias = "standard", alias = "std")]
    #[serde(alias = "standard")]
    StandardEhgo,
    /// The paper's cascaded extended high-gain observer with the saturated law.
    #[value(alias = "cascaded", alias = "casc")]
    #[serde(alias = "cascaded")]
    CascadedEhgo,
    /// The cascaded EHGO behind a first-order low-pass filter of the measurement (and of the
    /// known input), `τ_f = ε/l1`: `ehgo`'s noise-robust variant of the paper's observer.
    #[value(alias = "filtered", alias = "filtered-cascaded")]
    #[serde(alias = "filtered")]
    FilteredCascadedEhgo,
    /// The Astolfi–Marconi limited-gain-power observer (`ehgo::LowPowerEhgo`, binomial gains,
    /// `ε = l2/(ρω)`), with the saturated law.
    #[value(alias = "low-power", alias = "lowpower")]
    #[serde(alias = "low-power")]
    LowPowerEhgo,
}

impl Family {
    /// The paper's three, in its column order (Table I).
    pub const ALL: [Family; 3] = [Family::Pid, Family::StandardEhgo, Family::CascadedEhgo];
    /// Every family the harness can fly: the paper's three and `ehgo`'s noise-robust
    /// observers (the studies' default).
    pub const EVERY: [Family; 5] = [
        Family::Pid,
        Family::StandardEhgo,
        Family::CascadedEhgo,
        Family::FilteredCascadedEhgo,
        Family::LowPowerEhgo,
    ];

    /// Position in [`Family::EVERY`].
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }

    /// A short name for files and columns.
    #[must_use]
    pub fn slug(self) -> &'static str {
        match self {
            Family::Pid => "pid",
            Family::StandardEhgo => "standard-ehgo",
            Family::CascadedEhgo => "cascaded-ehgo",
            Family::FilteredCascadedEhgo => "filtered-cascaded-ehgo",
            Family::LowPowerEhgo => "low-power-ehgo",
        }
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Family::Pid => "PID",
            Family::StandardEhgo => "standard EHGO",
            Family::CascadedEhgo => "cascaded EHGO",
            Family::FilteredCascadedEhgo => "filtered casc.",
            Family::LowPowerEhgo => "low-power EHGO",
        })
    }
}
