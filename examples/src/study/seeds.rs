//! Seed sets: which missions a study flies, written as a list of seeds and inclusive ranges
//! (`9001-9040,9100`), the way a user names the seeds a finding should be checked on.
//!
//! ```
//! use perching_mission::study::Seeds;
//! let seeds: Seeds = "9001-9003,9100".parse()?;
//! assert_eq!(seeds.as_slice(), &[9001, 9002, 9003, 9100]);
//! assert_eq!(seeds.to_string(), "9001-9003,9100");
//! # Ok::<(), perching_mission::Error>(())
//! ```
//!
//! A set keeps the order it was written in (a study flies its seeds in that order, and a study
//! that adds seeds in batches takes them from the front), refuses a seed written twice and
//! holds at most [`Seeds::MAX`] seeds.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// An ordered set of mission seeds, each once.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Seeds(Vec<u64>);

impl Seeds {
    /// The most seeds one set may hold.
    pub const MAX: usize = 1_000_000;

    /// The set of `seeds`, in that order.
    ///
    /// # Errors
    /// [`Error::Field`] (field `seeds`) for an empty list, a repeated seed or more than
    /// [`Seeds::MAX`] seeds.
    pub fn new(seeds: Vec<u64>) -> Result<Self> {
        let text = || compact(&seeds);
        if seeds.is_empty() {
            return Err(Error::field("seeds", "", "at least one seed"));
        }
        if seeds.len() > Self::MAX {
            return Err(Error::field(
                "seeds",
                text(),
                format!("at most {} seeds", Self::MAX),
            ));
        }
        let mut sorted = seeds.clone();
        sorted.sort_unstable();
        if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
            return Err(Error::field(
                "seeds",
                text(),
                format!("each seed once (seed {} is given twice)", w[0]),
            ));
        }
        Ok(Seeds(seeds))
    }

    /// The `count` seeds from `first` on.
    ///
    /// # Errors
    /// As [`Seeds::new`], and a range that would pass `u64::MAX`.
    pub fn range(first: u64, count: u64) -> Result<Self> {
        let last = first
            .checked_add(count.saturating_sub(1))
            .filter(|_| count as usize <= Self::MAX && count > 0)
            .ok_or_else(|| {
                Error::field(
                    "seeds",
                    format!("{count} seeds from {first}"),
                    format!("1 to {} seeds, none past {}", Self::MAX, u64::MAX),
                )
            })?;
        Seeds::new((first..=last).collect())
    }

    /// The seeds, in order.
    #[must_use]
    pub fn as_slice(&self) -> &[u64] {
        &self.0
    }

    /// How many.
    #[must_use]
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Never true (a set holds at least one seed); for clippy's `len_without_is_empty`.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The seeds this set shares with `other`, in this set's order.
    #[must_use]
    pub fn shared_with(&self, other: &Seeds) -> Vec<u64> {
        self.0
            .iter()
            .copied()
            .filter(|s| other.0.contains(s))
            .collect()
    }

    /// The first `n` seeds (all of them when `n` is larger), as written.
    #[must_use]
    pub fn first(&self, n: usize) -> &[u64] {
        &self.0[..n.min(self.0.len())]
    }
}

/// Any list of seeds as a set is written (`9001-9040,9100`), `empty` for none: how the reports
/// name the seeds they flew.
#[must_use]
pub fn written(seeds: &[u64], empty: &str) -> String {
    if seeds.is_empty() {
        empty.to_string()
    } else {
        compact(seeds)
    }
}

/// `9001-9040,9100`: runs of consecutive seeds as ranges, in the set's order.
fn compact(seeds: &[u64]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < seeds.len() {
        let mut j = i;
        while j + 1 < seeds.len() && seeds[j].checked_add(1) == Some(seeds[j + 1]) {
            j += 1;
        }
        parts.push(if j == i {
            seeds[i].to_string()
        } else {
            format!("{}-{}", seeds[i], seeds[j])
        });
        i = j + 1;
    }
    parts.join(",")
}

impl fmt::Display for Seeds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&compact(&self.0))
    }
}

impl FromStr for Seeds {
    type Err = Error;

    /// Parses `a`, `a-b` (inclusive, `a ≤ b`) and comma-separated lists of them; spaces are
    /// ignored.
    fn from_str(text: &str) -> Result<Self> {
        let refused = |why: String| Error::field("seeds", text, why);
        let form = "seeds and inclusive ranges, e.g. 9001-9040,9100";
        let number = |s: &str| {
            s.trim()
                .parse::<u64>()
                .map_err(|_| refused(format!("{form} (`{}` is not a seed)", s.trim())))
        };
        let mut seeds = Vec::new();
        for part in text.split(',') {
            let part = part.trim();
            if part.is_empty() {
                return Err(refused(format!("{form} (an empty item)")));
            }
            match part.split_once('-') {
                None => seeds.push(number(part)?),
                Some((a, b)) => {
                    let (a, b) = (number(a)?, number(b)?);
                    if a > b {
                        return Err(refused(format!(
                            "{form} (the range {a}-{b} runs backwards)"
                        )));
                    }
                    if (b - a) as usize >= Seeds::MAX
                        || seeds.len() + ((b - a) as usize) >= Seeds::MAX
                    {
                        return Err(refused(format!("at most {} seeds", Seeds::MAX)));
                    }
                    seeds.extend(a..=b);
                }
            }
        }
        Seeds::new(seeds).map_err(|e| match e {
            Error::Field { range, .. } => refused(range),
            other => other,
        })
    }
}

impl TryFrom<String> for Seeds {
    type Error = Error;
    fn try_from(text: String) -> Result<Self> {
        text.parse()
    }
}

impl From<Seeds> for String {
    fn from(seeds: Seeds) -> String {
        seeds.to_string()
    }
}

/// The seeds the tuning protocol tunes on by default.
#[must_use]
pub fn tuning_seeds() -> Seeds {
    Seeds(super::TUNING_SEEDS.to_vec())
}

/// The default held-out seeds, `count` of them from 201 on (never a default tuning seed).
#[must_use]
pub fn held_out_seeds(count: u64) -> Seeds {
    Seeds((201..201 + count.max(1)).collect())
}

/// Refuses report seeds that were tuned on, unless the user allows it.
///
/// # Errors
/// [`Error::Field`] naming `field`, the shared seeds and how to allow them.
pub fn check_disjoint(
    field: &'static str,
    seeds: &Seeds,
    tuning: &Seeds,
    allow_overlap: bool,
) -> Result<()> {
    let shared = seeds.shared_with(tuning);
    if shared.is_empty() || allow_overlap {
        return Ok(());
    }
    Err(Error::field(
        field,
        seeds,
        format!(
            "seeds disjoint from the tuning seeds {tuning} (shared: {}; allow with --allow-tuning-seeds)",
            compact(&shared)
        ),
    ))
}
