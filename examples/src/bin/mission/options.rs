//! What several commands share: the family list, the scenario flags, the thread pool, and the
//! record of which flag set which configuration field (so that a refused value is reported as
//! the flag the user typed).

use std::fmt::Display;

use clap::Args;
use perching_mission::config::Config;
use perching_mission::flight::{Family, LoopRatios};
use perching_mission::scenario::{
    self as sc, Aim, ObserverInput, PerchKind, PerchMaterial, PositionSensor, TurbulenceModel,
    Window,
};
use perching_mission::{Error, Result};

/// Which configuration field each given flag set, in the order given.
#[derive(Debug, Default)]
pub(crate) struct Given {
    flags: Vec<(&'static str, String)>,
    file: Option<String>,
}

impl Given {
    /// Records that `flag` (shown as `shown`) set `field`.
    pub(crate) fn set(&mut self, field: &'static str, shown: String) {
        self.flags.push((field, shown));
    }

    /// Records the configuration file the values not set by a flag came from.
    pub(crate) fn file(&mut self, path: &std::path::Path) {
        self.file = Some(path.display().to_string());
    }

    /// Writes `value` into `target` if the flag was given, and records it.
    pub(crate) fn put<T: Copy + Display>(
        &mut self,
        target: &mut T,
        value: Option<T>,
        field: &'static str,
        flag: &'static str,
    ) {
        if let Some(v) = value {
            *target = v;
            self.set(field, format!("{flag} {v}"));
        }
    }

    /// Writes a clone of `value` into `target` if the flag was given, and records it.
    pub(crate) fn put_clone<T: Clone + Display>(
        &mut self,
        target: &mut T,
        value: Option<&T>,
        field: &'static str,
        flag: &'static str,
    ) {
        if let Some(v) = value {
            target.clone_from(v);
            self.set(field, format!("{flag} {v}"));
        }
    }

    /// The error as the user should read it: a refused field names the flag that set it.
    pub(crate) fn explain(&self, e: &Error) -> String {
        if let Error::Field { field, .. } = e
            && let Some((_, shown)) = self.flags.iter().rev().find(|(f, _)| f == field)
        {
            return format!("{shown}: {e}");
        }
        match (e, &self.file) {
            (Error::Field { .. }, Some(file)) => format!("{file}: {e}"),
            _ => e.to_string(),
        }
    }
}

/// The most worker threads `--threads` may ask for.
pub(crate) const MAX_THREADS: usize = 1024;

/// Builds the global thread pool once, when a size is asked for.
pub(crate) fn build_thread_pool(threads: Option<usize>) -> Result<()> {
    if let Some(threads) = threads {
        if !(1..=MAX_THREADS).contains(&threads) {
            return Err(Error::field("threads", threads, format!("1–{MAX_THREADS}")));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global()
            .map_err(|e| Error::Study(format!("thread pool: {e}")))?;
    }
    Ok(())
}

/// `--controllers`.
#[derive(Args, Debug, Clone)]
pub(crate) struct FamilyArgs {
    /// Controllers, comma separated (default: all five).
    #[arg(long, value_delimiter = ',', ignore_case = true)]
    pub(crate) controllers: Option<Vec<Family>>,
}

impl FamilyArgs {
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) {
        if let Some(families) = &self.controllers {
            config.controllers.clone_from(families);
            given.set("controllers", "--controllers".into());
        }
    }
}

/// The scenario's flags (every one optional: unset, the configuration's value stands). The
/// numeric ones state their range from the rule `Scenario::validate` applies ([`ranged`]).
#[derive(Args, Debug, Clone)]
pub(crate) struct ScenarioArgs {
    /// Seed of the sensor noise and the turbulence (`run`; the studies fly their own seeds).
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) seed: Option<u64>,
    #[arg(long, allow_negative_numbers = true,
        help = ranged("Fan speed at the fan exit", sc::FAN_SPEED, 1.0, "m/s", "10"))]
    pub(crate) fan_speed: Option<f64>,
    #[arg(long, allow_negative_numbers = true,
        help = ranged("Turbulence standard deviation inside the gust", sc::TURBULENCE, 1.0, "m/s", "0.6"))]
    pub(crate) turbulence: Option<f64>,
    /// No sensor noise and no turbulence (`--noise-scale 0 --turbulence 0`; the fan still
    /// blows): the noise-free mission.
    #[arg(long)]
    pub(crate) calm: bool,
    #[arg(long, allow_negative_numbers = true,
        help = ranged("Perch diameter (the mechanism grips 35–85 mm)", sc::PERCH_DIAMETER, 1e3, "mm", "50"))]
    pub(crate) perch_diameter: Option<f64>,
    #[arg(long, allow_negative_numbers = true,
        help = ranged("True mass relative to the nominal 2.7 kg, as a fraction (0.1 = 10 % heavier)", sc::MASS_ERROR, 1.0, "", "0"))]
    pub(crate) mass_error: Option<f64>,
    #[arg(long, allow_negative_numbers = true,
        help = ranged("True inertia relative to the nominal, as a fraction", sc::INERTIA_ERROR, 1.0, "", "0"))]
    pub(crate) inertia_error: Option<f64>,
    #[arg(long, allow_negative_numbers = true,
        help = ranged("Error of the planned approach point along x; the camera corrects it", sc::APPROACH_OFFSET, 1.0, "m", "0.02"))]
    pub(crate) approach_offset: Option<f64>,
    #[arg(long, allow_negative_numbers = true,
        help = ranged("Multiplies every sensor noise (0: none; the turbulence is --turbulence)", sc::NOISE_SCALE, 1.0, "", "1"))]
    pub(crate) noise_scale: Option<f64>,
    /// Blank the position sensor: START:DURATION in seconds (start 0–1000 s, duration 0–10 s).
    #[arg(long, value_parser = parse_window)]
    pub(crate) dropout: Option<Window>,
    #[arg(long, allow_negative_numbers = true,
        help = ranged("The controllers' nominal mass over the true one, m0/m (the truth stays the paper's drone)", sc::NOMINAL_MASS_RATIO, 1.0, "", "1"))]
    pub(crate) nominal_mass_ratio: Option<f64>,
    #[arg(long, allow_negative_numbers = true,
        help = ranged("The controllers' nominal inertia over the true one, M0/M", sc::NOMINAL_INERTIA_RATIO, 1.0, "", "1"))]
    pub(crate) nominal_inertia_ratio: Option<f64>,
    #[arg(long, value_delimiter = ',', value_parser = parse_rho, allow_negative_numbers = true,
        help = format!(
            "Override a family's bandwidth ratio rho (eps = l2/(rho w)): FAMILY=RHO or \
             FAMILY=RHO_POSITION:RHO_ATTITUDE, comma separated; each {}–{} (default: the tuned values)",
            perching_mission::config::RHO.0, perching_mission::config::RHO.1))]
    pub(crate) rho: Vec<(Family, LoopRatios)>,
    /// What the observers are told the applied input was: commanded (the paper's controller)
    /// or achieved (rotor telemetry).
    #[arg(long, ignore_case = true)]
    pub(crate) observer_input: Option<ObserverInput>,
    #[arg(long, allow_negative_numbers = true,
        help = format!(
            "Contact point off the bar's axis along x (mm): within ±min(perch radius, {} mm), \
             the mechanism's reach (default 0)",
            perch_model::MechanismParams::paper_mechanism().capture_reach * 1e3))]
    pub(crate) contact_offset: Option<f64>,
    #[arg(long, allow_negative_numbers = true,
        help = ranged("Speed of the final rise into the bar", sc::APPROACH_SPEED, 1.0, "m/s", "0.25"))]
    pub(crate) approach_speed: Option<f64>,
    #[arg(long, allow_negative_numbers = true,
        help = ranged("Asymmetry of the two strips' release reactions", sc::STRIP_ASYMMETRY, 1.0, "", "0.1"))]
    pub(crate) strip_asymmetry: Option<f64>,
    /// Position sensor: white (3 mm white noise) or lio (LiDAR fixes at 10 Hz fused with the IMU).
    #[arg(long, ignore_case = true)]
    pub(crate) position_sensor: Option<PositionSensor>,
    /// Turbulence model inside the gust: gauss-markov or dryden (MIL-F-8785C low altitude).
    #[arg(long, ignore_case = true)]
    pub(crate) turbulence_model: Option<TurbulenceModel>,
    /// The perch: rigid (the paper's steel pipe, fixed) or branch (a wooden cantilever).
    #[arg(long, ignore_case = true)]
    pub(crate) perch: Option<PerchKind>,
    #[arg(long, allow_negative_numbers = true,
        help = ranged("A branch's free length from the trunk to the grip", sc::PERCH_LENGTH, 1.0, "m", "1.2"))]
    pub(crate) perch_length: Option<f64>,
    /// The perch's material (default: steel pipe on a rigid perch, wood on a branch).
    #[arg(long, ignore_case = true)]
    pub(crate) perch_material: Option<PerchMaterial>,
    /// How the final climb aims: camera (its per-mission error makes the contact offset random;
    /// the default) or exact (at --contact-offset from the bar's axis: the controlled impact).
    #[arg(long, ignore_case = true)]
    pub(crate) aim: Option<Aim>,
}

/// A numeric flag's help: what it sets, the range the configuration accepts (`rule`, shown in
/// the flag's unit: `scale` flag units per unit of the rule) and the default.
pub(crate) fn ranged(what: &str, rule: sc::Range, scale: f64, unit: &str, default: &str) -> String {
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    // "−0.5–1" would read as a subtraction.
    let to = if rule.lo < 0.0 { " to " } else { "–" };
    format!(
        "{what}: {}{to}{}{unit} (default {default})",
        rule.lo * scale,
        rule.hi * scale
    )
}

impl ScenarioArgs {
    /// Writes the given flags onto `config`; the values are checked by `Config::validate`.
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) {
        let s = &mut config.scenario;
        given.put(&mut s.seed, self.seed, "scenario.seed", "--seed");
        given.put(
            &mut s.fan_speed,
            self.fan_speed,
            "scenario.fan_speed",
            "--fan-speed",
        );
        given.put(
            &mut s.turbulence,
            self.turbulence,
            "scenario.turbulence",
            "--turbulence",
        );
        if let Some(mm) = self.perch_diameter {
            s.perch_diameter = mm / 1000.0;
            given.set(
                "scenario.perch_diameter",
                format!("--perch-diameter {mm} (mm)"),
            );
        }
        given.put(
            &mut s.mass_error,
            self.mass_error,
            "scenario.mass_error",
            "--mass-error",
        );
        given.put(
            &mut s.inertia_error,
            self.inertia_error,
            "scenario.inertia_error",
            "--inertia-error",
        );
        given.put(
            &mut s.approach_offset,
            self.approach_offset,
            "scenario.approach_offset",
            "--approach-offset",
        );
        if self.calm {
            (s.noise_scale, s.turbulence) = (0.0, 0.0);
            given.set("scenario.noise_scale", "--calm".into());
            given.set("scenario.turbulence", "--calm".into());
        }
        given.put(
            &mut s.noise_scale,
            self.noise_scale,
            "scenario.noise_scale",
            "--noise-scale",
        );
        if let Some(w) = self.dropout {
            s.position_dropout = Some(w);
            given.set(
                "scenario.position_dropout",
                format!("--dropout {}:{}", w.start, w.duration),
            );
        }
        given.put(
            &mut s.nominal_mass_ratio,
            self.nominal_mass_ratio,
            "scenario.nominal_mass_ratio",
            "--nominal-mass-ratio",
        );
        given.put(
            &mut s.nominal_inertia_ratio,
            self.nominal_inertia_ratio,
            "scenario.nominal_inertia_ratio",
            "--nominal-inertia-ratio",
        );
        if let Some(o) = self.observer_input {
            s.observer_input = o;
        }
        if let Some(mm) = self.contact_offset {
            s.contact_offset = mm / 1000.0;
            given.set(
                "scenario.contact_offset",
                format!("--contact-offset {mm} (mm)"),
            );
        }
        given.put(
            &mut s.approach_speed,
            self.approach_speed,
            "scenario.approach_speed",
            "--approach-speed",
        );
        given.put(
            &mut s.strip_asymmetry,
            self.strip_asymmetry,
            "scenario.strip_asymmetry",
            "--strip-asymmetry",
        );
        if let Some(p) = self.position_sensor {
            s.position_sensor = p;
        }
        if let Some(t) = self.turbulence_model {
            s.turbulence_model = t;
        }
        if let Some(kind) = self.perch {
            s.perch.kind = kind;
        }
        given.put(
            &mut s.perch.length,
            self.perch_length,
            "scenario.perch.length",
            "--perch-length",
        );
        if let Some(m) = self.perch_material {
            s.perch.material = Some(m);
        }
        if let Some(aim) = self.aim {
            s.aim = aim;
        }
        for &(family, ratios) in &self.rho {
            *config.ratios.get_mut(family) = ratios;
            let shown = format!(
                "--rho {}={}:{}",
                family.slug(),
                ratios.position,
                ratios.attitude
            );
            given.set("ratios.*.position", shown.clone());
            given.set("ratios.*.attitude", shown);
        }
    }
}

/// A finite number, or the refusal of `what` (clap names the flag).
fn finite(text: &str, what: &'static str) -> Result<f64> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(Error::field(what, format!("`{text}`"), "a finite number")),
    }
}

/// `START:DURATION` in seconds (ranges checked by the scenario).
fn parse_window(text: &str) -> Result<Window> {
    let (a, b) = text
        .split_once(':')
        .ok_or_else(|| Error::field("dropout", text, "START:DURATION in seconds"))?;
    Ok(Window {
        start: finite(a, "dropout start")?,
        duration: finite(b, "dropout duration")?,
    })
}

/// `FAMILY=RHO` or `FAMILY=RHO_P:RHO_A` (ranges checked by the configuration).
fn parse_rho(text: &str) -> Result<(Family, LoopRatios)> {
    use clap::ValueEnum;
    let (family, value) = text
        .split_once('=')
        .ok_or_else(|| Error::field("rho", text, "FAMILY=RHO or FAMILY=RHO_P:RHO_A"))?;
    let family = Family::from_str(family.trim(), true).map_err(|_| {
        Error::field(
            "rho family",
            family,
            "pid, standard-ehgo, cascaded-ehgo, filtered-cascaded-ehgo, low-power-ehgo",
        )
    })?;
    let ratios = match value.split_once(':') {
        Some((p, a)) => LoopRatios {
            position: finite(p, "rho")?,
            attitude: finite(a, "rho")?,
        },
        None => LoopRatios::both(finite(value, "rho")?),
    };
    Ok((family, ratios))
}
