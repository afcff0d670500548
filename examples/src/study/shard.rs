//! Studies that outgrow one machine: a study's missions split into shards (`--shard i/n`, or
//! `--shard env` from a batch scheduler's array index), each shard's outcomes written as a
//! record file, and the files merged back into exactly the report the unsharded run writes.
//!
//! ```
//! use perching_mission::study::shard::Shard;
//! let shard = Shard::parse("1/3")?;
//! // 10 missions: shard 1 of 3 flies missions 3, 4 and 5.
//! assert_eq!(shard.range(10), 3..6);
//! # Ok::<(), perching_mission::Error>(())
//! ```
//!
//! A record file names its study, the fingerprint of the configuration it was planned from,
//! its shard and the study's number of missions; merging refuses files of another study or
//! configuration, a mission present twice and a mission missing.

use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Which part of a study to run: shard `index` of `count` (0-based), as contiguous ranges of
/// the study's missions in plan order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0 ≤ index < count`.
    pub index: u64,
    /// How many shards.
    pub count: u64,
}

impl Shard {
    /// The whole study.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parses `i/n`.
    ///
    /// # Errors
    /// [`Error::Field`] saying what is wrong.
    pub fn parse(text: &str) -> Result<Self> {
        let refused = |why: &str| Error::field("shard", text, why.to_string());
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| refused("the form i/n, or env"))?;
        let index: u64 = i
            .trim()
            .parse()
            .map_err(|_| refused("i/n with whole numbers i and n"))?;
        let count: u64 = n
            .trim()
            .parse()
            .map_err(|_| refused("i/n with whole numbers i and n"))?;
        Shard::new(index, count).map_err(|_| refused("i/n with 0 ≤ i < n"))
    }

    /// Shard `index` of `count`.
    ///
    /// # Errors
    /// [`Error::Field`] unless `0 ≤ index < count`.
    pub fn new(index: u64, count: u64) -> Result<Self> {
        if count == 0 || index >= count {
            return Err(Error::field(
                "shard",
                format!("{index}/{count}"),
                "i/n with 0 ≤ i < n",
            ));
        }
        Ok(Shard { index, count })
    }

    /// The missions of this shard out of `total`: an even share (sizes differ by at most one),
    /// every mission in exactly one shard.
    #[must_use]
    pub fn range(&self, total: u64) -> Range<u64> {
        let share = |k: u64| (u128::from(total) * u128::from(k) / u128::from(self.count)) as u64;
        share(self.index)..share(self.index + 1)
    }

    /// The record file's name for `study`: `records-<study>-i-of-n.csv`.
    #[must_use]
    pub fn file_name(&self, study: &str) -> String {
        format!("records-{study}-{}-of-{}.csv", self.index, self.count)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What `--shard` was given: a shard, or `env` (read it from the scheduler).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardSpec {
    /// `--shard i/n`.
    Fixed(Shard),
    /// `--shard env`: a Slurm job array or a Kubernetes indexed job.
    Env,
}

impl ShardSpec {
    /// Parses `i/n` or `env`.
    ///
    /// # Errors
    /// As [`Shard::parse`].
    pub fn parse(text: &str) -> Result<Self> {
        if text.trim() == "env" {
            Ok(ShardSpec::Env)
        } else {
            Shard::parse(text).map(ShardSpec::Fixed)
        }
    }

    /// The shard, reading the scheduler's variables through `var` for `env`; `count` is
    /// `--shard-count` (required with `JOB_COMPLETION_INDEX`, and it must agree with
    /// `SLURM_ARRAY_TASK_COUNT` when both are given).
    ///
    /// # Errors
    /// [`Error::Field`] naming the variable (or flag) and its value when one is missing, not
    /// a number, inconsistent or out of range.
    pub fn resolve(
        &self,
        count: Option<u64>,
        var: impl Fn(&str) -> Option<String>,
    ) -> Result<Shard> {
        match self {
            ShardSpec::Fixed(shard) => Ok(*shard),
            ShardSpec::Env => from_env(count, var),
        }
    }
}

/// Reads a whole-number variable.
fn number(name: &'static str, value: &str) -> Result<u64> {
    value
        .trim()
        .parse()
        .map_err(|_| Error::field(name, value, "a whole number"))
}

fn from_env(count: Option<u64>, var: impl Fn(&str) -> Option<String>) -> Result<Shard> {
    if let Some(id) = var("SLURM_ARRAY_TASK_ID") {
        let id_value = number("SLURM_ARRAY_TASK_ID", &id)?;
        let min = match var("SLURM_ARRAY_TASK_MIN") {
            Some(m) => number("SLURM_ARRAY_TASK_MIN", &m)?,
            None => {
                return Err(Error::field(
                    "SLURM_ARRAY_TASK_MIN",
                    "unset",
                    "set by sbatch --array with SLURM_ARRAY_TASK_ID",
                ));
            }
        };
        let slurm_count = match var("SLURM_ARRAY_TASK_COUNT") {
            Some(c) => Some(number("SLURM_ARRAY_TASK_COUNT", &c)?),
            None => None,
        };
        let n = match (slurm_count, count) {
            (Some(a), Some(b)) if a != b => {
                return Err(Error::field(
                    "--shard-count",
                    b,
                    format!("SLURM_ARRAY_TASK_COUNT = {a}, or leave --shard-count out"),
                ));
            }
            (Some(a), _) => a,
            (None, Some(b)) => b,
            (None, None) => {
                return Err(Error::field(
                    "SLURM_ARRAY_TASK_COUNT",
                    "unset",
                    "set by sbatch --array, or --shard-count",
                ));
            }
        };
        if id_value < min || id_value - min >= n {
            return Err(Error::field(
                "SLURM_ARRAY_TASK_ID",
                id_value,
                format!(
                    "SLURM_ARRAY_TASK_MIN ({min}) to SLURM_ARRAY_TASK_MIN + SLURM_ARRAY_TASK_COUNT − 1 ({}): one task per shard, a contiguous array such as --array=0-{}",
                    min.saturating_add(n).saturating_sub(1),
                    n.saturating_sub(1)
                ),
            ));
        }
        return Shard::new(id_value - min, n);
    }
    if let Some(index) = var("JOB_COMPLETION_INDEX") {
        let index_value = number("JOB_COMPLETION_INDEX", &index)?;
        let n = count.ok_or_else(|| {
            Error::field(
                "--shard-count",
                "unset",
                "the indexed job's completions, with JOB_COMPLETION_INDEX",
            )
        })?;
        if index_value >= n {
            return Err(Error::field(
                "JOB_COMPLETION_INDEX",
                index_value,
                format!("0 to --shard-count − 1 ({})", n.saturating_sub(1)),
            ));
        }
        return Shard::new(index_value, n);
    }
    Err(Error::field(
        "shard",
        "env",
        "SLURM_ARRAY_TASK_ID (a Slurm job array) or JOB_COMPLETION_INDEX (a Kubernetes indexed job) set",
    ))
}

/// One mission's outcome as a line of a record file: its fields, written so that they read
/// back to the same value bit for bit (floats in Rust's shortest round-trip form).
pub trait Record: Sized {
    /// The names of the fields, comma separated.
    const FIELDS: &'static str;
    /// The fields, in [`Record::FIELDS`]' order.
    fn fields(&self) -> Vec<String>;
    /// The record of `fields`; the message says which field is wrong.
    ///
    /// # Errors
    /// A field that does not parse.
    fn parse(fields: &[&str]) -> std::result::Result<Self, String>;
}

/// FNV-1a of `text`: the fingerprint of the configuration a study was planned from.
#[must_use]
pub fn fingerprint(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn first_line(study: &str, plan: u64, shard: Shard, total: usize) -> String {
    format!("# perching-mission {study} records: plan {plan:016x}, shard {shard}, missions {total}")
}

/// The record file of shard `shard` of a study of `total` missions: the missions of
/// [`Shard::range`], each with its index in the plan.
///
/// # Errors
/// [`Error::Study`] if `records` is not the shard's share.
pub fn to_file<R: Record>(
    study: &str,
    plan: u64,
    shard: Shard,
    total: usize,
    records: &[R],
) -> Result<String> {
    let range = shard.range(total as u64);
    if records.len() as u64 != range.end - range.start {
        return Err(Error::Study(format!(
            "{study}: shard {shard} holds {} missions of {total}, not {}",
            records.len(),
            range.end - range.start
        )));
    }
    let mut out = first_line(study, plan, shard, total);
    out.push('\n');
    out.push_str("mission,");
    out.push_str(R::FIELDS);
    out.push('\n');
    for (k, r) in range.zip(records) {
        out.push_str(&k.to_string());
        for f in r.fields() {
            out.push(',');
            out.push_str(&f);
        }
        out.push('\n');
    }
    Ok(out)
}

/// Merges record files of one study planned from one configuration into the outcomes of its
/// `total` missions, in plan order.
///
/// # Errors
/// [`Error::Parse`] naming the file and line of a malformed record or of a file of another
/// study, plan or size; [`Error::Study`] for a mission present twice or missing.
pub fn merge<R: Record>(
    study: &str,
    plan: u64,
    total: usize,
    files: &[(PathBuf, String)],
) -> Result<Vec<R>> {
    let mut slots: Vec<Option<R>> = (0..total).map(|_| None).collect();
    let expected = format!("mission,{}", R::FIELDS);
    for (path, text) in files {
        let at = |line: usize, message: String| Error::Parse {
            path: path.clone(),
            line: Some(line),
            message,
        };
        let mut lines = text.lines();
        let head = lines.next().unwrap_or("");
        let prefix = format!("# perching-mission {study} records: plan {plan:016x}, shard ");
        let rest = head.strip_prefix(&prefix).ok_or_else(|| {
            at(
                1,
                format!(
                    "not a record file of this {study} run (plan {plan:016x}): `{head}`; merge with the configuration and flags the shards ran with"
                ),
            )
        })?;
        if !rest.ends_with(&format!(", missions {total}")) {
            return Err(at(1, format!("not a study of {total} missions: `{head}`")));
        }
        if lines.next() != Some(expected.as_str()) {
            return Err(at(2, "not the record header".into()));
        }
        for (n, line) in lines.enumerate().filter(|(_, l)| !l.is_empty()) {
            let fields: Vec<&str> = line.split(',').collect();
            let k: usize = fields[0]
                .parse()
                .map_err(|_| at(n + 3, format!("mission `{}` is not a number", fields[0])))?;
            let slot = slots
                .get_mut(k)
                .ok_or_else(|| at(n + 3, format!("mission {k} of {total}")))?;
            if slot.is_some() {
                return Err(Error::Study(format!(
                    "{study}: mission {k} appears twice ({}, line {}; overlapping shards?)",
                    path.display(),
                    n + 3
                )));
            }
            *slot = Some(R::parse(&fields[1..]).map_err(|m| at(n + 3, m))?);
        }
    }
    let missing: Vec<usize> = slots
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(k, _)| k)
        .collect();
    if let Some(first) = missing.first() {
        return Err(Error::Study(format!(
            "{study}: {} of {total} missions have no record (the first: {first}); is a shard missing?",
            missing.len()
        )));
    }
    Ok(slots.into_iter().flatten().collect())
}

/// Reads the record files at `paths`.
///
/// # Errors
/// [`Error::Io`] naming the file.
pub fn read(paths: &[PathBuf]) -> Result<Vec<(PathBuf, String)>> {
    paths
        .iter()
        .map(|p| {
            std::fs::read_to_string(p)
                .map(|t| (p.clone(), t))
                .map_err(|e| Error::io(p, e))
        })
        .collect()
}

/// Parses a float field written with `{}` (NaN and infinities included).
///
/// # Errors
/// A message naming the field.
pub fn float(name: &str, text: &str) -> std::result::Result<f64, String> {
    text.parse()
        .map_err(|_| format!("{name} `{text}` is not a number"))
}

/// Parses a flag field written as 0 or 1.
///
/// # Errors
/// A message naming the field.
pub fn flag(name: &str, text: &str) -> std::result::Result<bool, String> {
    match text {
        "1" => Ok(true),
        "0" => Ok(false),
        _ => Err(format!("{name} `{text}` is not 0 or 1")),
    }
}

/// The path of shard `shard`'s record file for `study` in `out`.
#[must_use]
pub fn path(out: &Path, study: &str, shard: Shard) -> PathBuf {
    out.join(shard.file_name(study))
}
