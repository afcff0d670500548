//! The configuration file: every setting of every `mission` command in one TOML document.
//!
//! `mission --print-config` prints the fully resolved [`Config`] (defaults included) and
//! `mission --config FILE` reads one back; flags given on the command line override the file.
//! The file holds values, never rules: [`Config::validate`] checks them through
//! [`Scenario::validate`] and the study options' own ranges, so a bad value in a file is
//! refused exactly like the same value given as a flag, with the field, the value and the range.
//!
//! ```
//! use perching_mission::config::Config;
//! let config = Config::default();
//! let text = config.to_toml()?;
//! assert_eq!(Config::from_toml(&text)?, config);
//! # Ok::<(), perching_mission::Error>(())
//! ```
//!
//! Units are the scenario's own, SI throughout (the perch diameter in metres, where the
//! `--perch-diameter` flag takes millimetres).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::flight::{Family, LoopRatios, PidScales, Tuning};
use crate::scenario::{APPROACH_SPEED, Range, Scenario};
use crate::study::seeds::{self, Seeds, check_disjoint};
use crate::study::{IMPACT_OFFSETS, IMPACT_SPEEDS, ROBUSTNESS_RATIOS, Settle, tune};

/// Everything a `mission` command reads besides where it writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// The families flown, in any order (each once; every command flies them in
    /// [`Family::EVERY`]'s order). Default: all five.
    pub controllers: Vec<Family>,
    /// The observer-to-loop bandwidth ratios per family (default: the tuned values).
    pub ratios: Ratios,
    /// The PID's gains as multiples of the procedure's design, per loop (default: the tuned
    /// values).
    pub pid_gains: PidScales,
    /// The seeds the tuning in use was chosen on: `mission tune` tunes on them, and every
    /// study refuses to report on them unless [`Config::allow_tuning_seeds`].
    pub tuning_seeds: Seeds,
    /// Let a study report on tuning seeds.
    pub allow_tuning_seeds: bool,
    /// `mission tune`.
    pub tune: TuneOptions,
    /// The mission `mission run` flies; the studies fly it with their own seeds.
    pub scenario: Scenario,
    /// `mission sweep`.
    pub sweep: SweepOptions,
    /// `mission pareto`.
    pub pareto: ParetoOptions,
    /// `mission robustness`.
    pub robustness: RobustnessOptions,
    /// `mission faults`.
    pub faults: FaultsOptions,
    /// `mission impact`.
    pub impact: ImpactOptions,
    /// `mission pull-test`.
    pub pull_test: PullTestOptions,
    /// `mission closure`.
    pub closure: ClosureOptions,
}

/// The bandwidth ratios `ρ` of every family, by name.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Ratios {
    /// Classical PID.
    pub pid: LoopRatios,
    /// Standard EHGO.
    pub standard_ehgo: LoopRatios,
    /// Cascaded EHGO.
    pub cascaded_ehgo: LoopRatios,
    /// Filtered cascaded EHGO.
    pub filtered_cascaded_ehgo: LoopRatios,
    /// Low-power EHGO.
    pub low_power_ehgo: LoopRatios,
}

impl Default for Ratios {
    fn default() -> Self {
        Ratios::of(&Tuning::default())
    }
}

impl Ratios {
    /// The ratios of `tuning`.
    #[must_use]
    pub fn of(tuning: &Tuning) -> Self {
        Ratios {
            pid: tuning.ratios_of(Family::Pid),
            standard_ehgo: tuning.ratios_of(Family::StandardEhgo),
            cascaded_ehgo: tuning.ratios_of(Family::CascadedEhgo),
            filtered_cascaded_ehgo: tuning.ratios_of(Family::FilteredCascadedEhgo),
            low_power_ehgo: tuning.ratios_of(Family::LowPowerEhgo),
        }
    }

    /// `family`'s ratios.
    pub fn get_mut(&mut self, family: Family) -> &mut LoopRatios {
        match family {
            Family::Pid => &mut self.pid,
            Family::StandardEhgo => &mut self.standard_ehgo,
            Family::CascadedEhgo => &mut self.cascaded_ehgo,
            Family::FilteredCascadedEhgo => &mut self.filtered_cascaded_ehgo,
            Family::LowPowerEhgo => &mut self.low_power_ehgo,
        }
    }
}

/// `mission tune`'s options (the seeds it tunes on are [`Config::tuning_seeds`]).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TuneOptions {
    /// Parameter vectors each family evaluates, 1–4096.
    pub budget: u64,
    /// The held-out seeds the result is reported on.
    pub seeds: Seeds,
    /// Seeds added per round until every family comparison is settled (0: all at once).
    pub batch: u64,
}

impl Default for TuneOptions {
    fn default() -> Self {
        TuneOptions {
            budget: tune::BUDGET as u64,
            seeds: seeds::held_out_seeds(40),
            batch: 8,
        }
    }
}

/// `mission sweep`'s options.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SweepOptions {
    /// The seeds, one randomised mission per seed and family (the sweep draws its own
    /// scenario from each seed, so it is not checked against the tuning seeds).
    pub seeds: Seeds,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            seeds: Seeds::range(1, 100).unwrap_or_else(|_| seeds::tuning_seeds()),
        }
    }
}

/// `mission pareto`'s options.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ParetoOptions {
    /// Ratios per family (geometric from 1 to 12), 2–64.
    pub points: u64,
    /// The seeds every point flies.
    pub seeds: Seeds,
}

impl Default for ParetoOptions {
    fn default() -> Self {
        ParetoOptions {
            points: 12,
            seeds: seeds::held_out_seeds(8),
        }
    }
}

/// `mission robustness`'s options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobustnessOptions {
    /// The seeds a cell may fly, in order.
    pub seeds: Seeds,
    /// Seeds every cell flies first, and added per round to the cells of
    /// [`RobustnessOptions::settle`] until their family comparisons are settled (0: all
    /// seeds at once in every cell).
    pub batch: u64,
    /// Which cells add seeds.
    pub settle: Settle,
    /// Nominal/true mass ratios `m0/m`, each 0.05–20.
    pub mass_ratios: Vec<f64>,
    /// Nominal/true inertia ratios `M0/M`, each 0.05–20.
    pub inertia_ratios: Vec<f64>,
}

impl Default for RobustnessOptions {
    fn default() -> Self {
        RobustnessOptions {
            seeds: seeds::held_out_seeds(40),
            batch: 8,
            settle: Settle::Axes,
            mass_ratios: ROBUSTNESS_RATIOS.to_vec(),
            inertia_ratios: ROBUSTNESS_RATIOS.to_vec(),
        }
    }
}

/// `mission faults`' options.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FaultsOptions {
    /// The seeds every fault and family flies.
    pub seeds: Seeds,
}

impl Default for FaultsOptions {
    fn default() -> Self {
        FaultsOptions {
            seeds: seeds::held_out_seeds(3),
        }
    }
}

/// `mission impact`'s options (the perches are [`crate::study::IMPACT_PERCHES`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImpactOptions {
    /// The seeds every cell flies (sensor noise and turbulence).
    pub seeds: Seeds,
    /// Contact offsets off the bar's axis \[m\], each within ±0.05 (a cell beyond the perch's
    /// reach is skipped, and the study says so).
    pub offsets: Vec<f64>,
    /// Approach speeds \[m/s\], each 0.05–1.
    pub speeds: Vec<f64>,
}

impl Default for ImpactOptions {
    fn default() -> Self {
        ImpactOptions {
            seeds: seeds::held_out_seeds(3),
            offsets: IMPACT_OFFSETS.to_vec(),
            speeds: IMPACT_SPEEDS.to_vec(),
        }
    }
}

/// `mission pull-test`'s options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PullTestOptions {
    /// Seed of the trial-to-trial variation.
    pub seed: u64,
    /// Trials per diameter.
    pub trials: u32,
    /// Gauge speed \[m/s\].
    pub gauge_speed: f64,
    /// Every trial nominal (no trial-to-trial variation).
    pub no_variation: bool,
}

impl Default for PullTestOptions {
    fn default() -> Self {
        PullTestOptions {
            seed: 1,
            trials: 5,
            gauge_speed: 0.005,
            no_variation: false,
        }
    }
}

/// `mission closure`'s options.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ClosureOptions {
    /// Sampled triggers.
    pub samples: u64,
    /// Seed of the sampling.
    pub seed: u64,
    /// Also sample the mechanism's ω_n, ζ and pinch time over their plausible ranges.
    pub mechanism_ranges: bool,
}

impl Default for ClosureOptions {
    fn default() -> Self {
        ClosureOptions {
            samples: 2000,
            seed: 1,
            mechanism_ranges: false,
        }
    }
}

impl Default for Config {
    fn default() -> Self {
        Config {
            controllers: Family::EVERY.to_vec(),
            ratios: Ratios::default(),
            pid_gains: PidScales::default(),
            tuning_seeds: seeds::tuning_seeds(),
            allow_tuning_seeds: false,
            tune: TuneOptions::default(),
            scenario: Scenario::default(),
            sweep: SweepOptions::default(),
            pareto: ParetoOptions::default(),
            robustness: RobustnessOptions::default(),
            faults: FaultsOptions::default(),
            impact: ImpactOptions::default(),
            pull_test: PullTestOptions::default(),
            closure: ClosureOptions::default(),
        }
    }
}

/// Smallest and largest accepted PID gain multiple.
pub const PID_GAIN: (f64, f64) = (1e-3, 1e3);
/// Smallest and largest accepted `ρ`.
pub const RHO: (f64, f64) = (0.1, 100.0);
/// Smallest and largest accepted robustness ratio.
pub const MODEL_RATIO: (f64, f64) = (0.05, 20.0);

fn within(field: &'static str, value: f64, (lo, hi): (f64, f64), unit: &'static str) -> Result<()> {
    Range {
        field,
        lo,
        hi,
        unit,
    }
    .check(value)
    .map(|_| ())
}

fn count(field: &'static str, value: u64, lo: u64, hi: u64) -> Result<()> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(Error::field(field, value, format!("{lo}–{hi}")))
    }
}

impl Config {
    /// Reads a configuration from TOML; missing fields take their defaults.
    ///
    /// # Errors
    /// [`Error::Parse`] for a malformed document or an unknown field, or the first value
    /// [`Config::validate`] refuses.
    pub fn from_toml(text: &str) -> Result<Self> {
        let config = Config::parse_toml(text)?;
        config.validate()?;
        Ok(config)
    }

    /// Reads a configuration from TOML without checking its values (the command line checks
    /// them once its flags are applied, so that a flag can override a bad value in a file).
    ///
    /// # Errors
    /// [`Error::Parse`] for a malformed document or an unknown field.
    pub fn parse_toml(text: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| Error::Parse {
            path: "configuration".into(),
            line: None,
            message: e.to_string(),
        })
    }

    /// Reads the configuration file at `path` (its values unchecked: see
    /// [`Config::parse_toml`]; call [`Config::validate`] once everything is applied).
    ///
    /// # Errors
    /// [`Error::Io`], or the errors of [`Config::parse_toml`] with the path.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Config::parse_toml(&text).map_err(|e| match e {
            Error::Parse { line, message, .. } => Error::Parse {
                path: path.into(),
                line,
                message,
            },
            other => other,
        })
    }

    /// The configuration as TOML, every field present.
    ///
    /// # Errors
    /// [`Error::Study`] if a value has no TOML form.
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::Study(format!("configuration: {e}")))
    }

    /// Checks every value: the scenario through [`Scenario::validate`], the rest here.
    ///
    /// # Errors
    /// [`Error::Field`] naming the first field outside its range.
    pub fn validate(&self) -> Result<()> {
        if self.controllers.is_empty() {
            return Err(Error::field("controllers", "[]", "at least one family"));
        }
        self.scenario.validate()?;
        for family in Family::EVERY {
            let r = self.tuning().ratios_of(family);
            within("ratios.*.position", r.position, RHO, "")?;
            within("ratios.*.attitude", r.attitude, RHO, "")?;
        }
        for (field, s) in [
            ("pid_gains.position", self.pid_gains.position),
            ("pid_gains.attitude", self.pid_gains.attitude),
        ] {
            for x in [s.kp, s.ki, s.kd] {
                within(field, x, PID_GAIN, "")?;
            }
        }
        count("tune.budget", self.tune.budget, 1, 4096)?;
        count("pareto.points", self.pareto.points, 2, 64)?;
        let allow = self.allow_tuning_seeds;
        let tuning = &self.tuning_seeds;
        check_disjoint("tune.seeds", &self.tune.seeds, tuning, allow)?;
        check_disjoint("pareto.seeds", &self.pareto.seeds, tuning, allow)?;
        check_disjoint("robustness.seeds", &self.robustness.seeds, tuning, allow)?;
        check_disjoint("faults.seeds", &self.faults.seeds, tuning, allow)?;
        check_disjoint("impact.seeds", &self.impact.seeds, tuning, allow)?;
        for &m in &self.robustness.mass_ratios {
            within("robustness.mass_ratios", m, MODEL_RATIO, "")?;
        }
        for &m in &self.robustness.inertia_ratios {
            within("robustness.inertia_ratios", m, MODEL_RATIO, "")?;
        }
        within(
            "pull_test.gauge_speed",
            self.pull_test.gauge_speed,
            (1e-6, 10.0),
            "m/s",
        )?;
        if self.pull_test.trials == 0 {
            return Err(Error::field("pull_test.trials", 0, "[1, ∞)"));
        }
        if self.impact.offsets.is_empty() || self.impact.speeds.is_empty() {
            return Err(Error::field(
                "impact",
                "[]",
                "at least one offset and one speed",
            ));
        }
        for &v in &self.impact.speeds {
            Range {
                field: "impact.speeds",
                ..APPROACH_SPEED
            }
            .check(v)?;
        }
        for &x in &self.impact.offsets {
            // A cell beyond the reach on its perch is skipped by the study (and said so).
            within("impact.offsets", x, (-0.05, 0.05), "m")?;
        }
        if self.closure.samples == 0 {
            return Err(Error::field("closure.samples", 0, "[1, ∞)"));
        }
        Ok(())
    }

    /// The families to fly, each once, in [`Family::EVERY`]'s order.
    #[must_use]
    pub fn families(&self) -> Vec<Family> {
        Family::EVERY
            .into_iter()
            .filter(|f| self.controllers.contains(f))
            .collect()
    }

    /// The tuning: the tuned defaults with [`Config::ratios`].
    #[must_use]
    pub fn tuning(&self) -> Tuning {
        let r = self.ratios;
        Tuning::default()
            .with_ratios(Family::Pid, r.pid)
            .with_ratios(Family::StandardEhgo, r.standard_ehgo)
            .with_ratios(Family::CascadedEhgo, r.cascaded_ehgo)
            .with_ratios(Family::FilteredCascadedEhgo, r.filtered_cascaded_ehgo)
            .with_ratios(Family::LowPowerEhgo, r.low_power_ehgo)
            .with_pid(self.pid_gains)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_round_trips_through_toml() {
        let config = Config::default();
        let text = config.to_toml().unwrap();
        assert_eq!(Config::from_toml(&text).unwrap(), config);
    }

    #[test]
    fn an_empty_document_is_the_default() {
        assert_eq!(Config::from_toml("").unwrap(), Config::default());
    }

    #[test]
    fn a_changed_field_survives_the_round_trip_bit_for_bit() {
        let mut config = Config::default();
        config.scenario.fan_speed = 0.1 + 0.2;
        config.scenario.seed = 77;
        config.ratios.pid = LoopRatios {
            position: 1.0 / 3.0,
            attitude: 7.25,
        };
        config.controllers = vec![Family::LowPowerEhgo, Family::Pid];
        let back = Config::from_toml(&config.to_toml().unwrap()).unwrap();
        assert_eq!(back.scenario.fan_speed.to_bits(), (0.1_f64 + 0.2).to_bits());
        assert_eq!(back, config);
        assert_eq!(back.families(), vec![Family::Pid, Family::LowPowerEhgo]);
    }

    #[test]
    fn a_bad_value_names_the_field_the_value_and_the_range() {
        let err = Config::from_toml("[scenario]\nfan_speed = 400.0\n").unwrap_err();
        let text = err.to_string();
        assert!(
            matches!(
                err,
                Error::Field {
                    field: "scenario.fan_speed",
                    ..
                }
            ),
            "{text}"
        );
        assert!(
            text.contains("400") && text.contains("[0, 40] m/s"),
            "{text}"
        );
        let err = Config::from_toml("[pareto]\npoints = 1\n").unwrap_err();
        assert!(matches!(
            err,
            Error::Field {
                field: "pareto.points",
                ..
            }
        ));
        let err = Config::from_toml("[ratios.pid]\nposition = 0.0\nattitude = 1.0\n").unwrap_err();
        assert!(matches!(
            err,
            Error::Field {
                field: "ratios.*.position",
                ..
            }
        ));
    }

    #[test]
    fn an_unknown_field_or_a_malformed_document_is_refused() {
        for text in [
            "[scenario]\nfan_sped = 1.0\n",
            "speed = ",
            "controllers = [\"pidd\"]",
        ] {
            assert!(
                matches!(Config::from_toml(text), Err(Error::Parse { .. })),
                "{text}"
            );
        }
    }

    #[test]
    fn no_family_is_refused() {
        let err = Config::from_toml("controllers = []\n").unwrap_err();
        assert!(matches!(
            err,
            Error::Field {
                field: "controllers",
                ..
            }
        ));
    }
}
