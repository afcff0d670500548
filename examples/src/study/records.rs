//! The studies' outcomes as lines of a shard's record file ([`Record`]): a mission's
//! [`Sample`] (tune's held-out evaluation, pareto, robustness), a fault-matrix mission
//! ([`FaultOutcome`]) and an impact cell ([`ImpactCell`]). Every float is written in Rust's
//! shortest round-trip form, so a merged study reads back the very values it flew.

use super::shard::{Record, flag, float};
use super::{ImpactCell, PerchCase, Sample};
use crate::family::Family;
use crate::mission::CAUSES;
use crate::scenario::PerchKind;

fn cause(text: &str) -> Result<&'static str, String> {
    CAUSES
        .iter()
        .copied()
        .find(|c| *c == text)
        .ok_or_else(|| format!("cause `{text}` is none of {}", CAUSES.join(", ")))
}

fn seed(text: &str) -> Result<u64, String> {
    text.parse()
        .map_err(|_| format!("seed `{text}` is not a number"))
}

fn family(text: &str) -> Result<Family, String> {
    Family::EVERY
        .into_iter()
        .find(|f| f.slug() == text)
        .ok_or_else(|| format!("family `{text}` is not a family's name"))
}

fn count(name: &str, text: &str) -> Result<u32, String> {
    text.parse()
        .map_err(|_| format!("{name} `{text}` is not a count"))
}

/// Checks the number of fields.
fn arity(fields: &[&str], n: usize) -> Result<(), String> {
    if fields.len() == n {
        Ok(())
    } else {
        Err(format!("{} fields where {n} belong", fields.len()))
    }
}

impl Record for Sample {
    const FIELDS: &'static str = "seed,success,cause,gust_error_cm,position_error_cm,impact_error_deg,quiet_error_deg,rejection_error_deg,contact_error_deg,first_attempt,tilt_noise_deg,command_noise,saturated_s";

    fn fields(&self) -> Vec<String> {
        vec![
            self.seed.to_string(),
            u8::from(self.success).to_string(),
            self.cause.to_string(),
            self.gust_error_cm.to_string(),
            self.position_error_cm.to_string(),
            self.impact_error_deg.to_string(),
            self.quiet_error_deg.to_string(),
            self.rejection_error_deg.to_string(),
            self.contact_error_deg.to_string(),
            u8::from(self.first_attempt).to_string(),
            self.tilt_noise_deg.to_string(),
            self.command_noise.to_string(),
            self.saturated_s.to_string(),
        ]
    }

    fn parse(f: &[&str]) -> Result<Self, String> {
        arity(f, 13)?;
        Ok(Sample {
            seed: seed(f[0])?,
            success: flag("success", f[1])?,
            cause: cause(f[2])?,
            gust_error_cm: float("gust_error_cm", f[3])?,
            position_error_cm: float("position_error_cm", f[4])?,
            impact_error_deg: float("impact_error_deg", f[5])?,
            quiet_error_deg: float("quiet_error_deg", f[6])?,
            rejection_error_deg: float("rejection_error_deg", f[7])?,
            contact_error_deg: float("contact_error_deg", f[8])?,
            first_attempt: flag("first_attempt", f[9])?,
            tilt_noise_deg: float("tilt_noise_deg", f[10])?,
            command_noise: float("command_noise", f[11])?,
            saturated_s: float("saturated_s", f[12])?,
        })
    }
}

/// One mission of the fault matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FaultOutcome {
    /// The seed flown.
    pub seed: u64,
    /// How it ended (one of [`CAUSES`]).
    pub cause: &'static str,
    /// Landed and never crashed.
    pub safe: bool,
    /// Every trace row and every defined metric finite.
    pub finite: bool,
}

impl Record for FaultOutcome {
    const FIELDS: &'static str = "seed,cause,safe,finite";

    fn fields(&self) -> Vec<String> {
        vec![
            self.seed.to_string(),
            self.cause.to_string(),
            u8::from(self.safe).to_string(),
            u8::from(self.finite).to_string(),
        ]
    }

    fn parse(f: &[&str]) -> Result<Self, String> {
        arity(f, 4)?;
        Ok(FaultOutcome {
            seed: seed(f[0])?,
            cause: cause(f[1])?,
            safe: flag("safe", f[2])?,
            finite: flag("finite", f[3])?,
        })
    }
}

impl Record for ImpactCell {
    const FIELDS: &'static str = "seed,family,perch,diameter_m,length_m,offset_m,speed_m_s,perched,first_attempt,peak_n,net_impulse_n_s,force_integral_n_s,touch_speed_m_s,capture_gap_m,after_roll,after_pitch,after_yaw,before_roll,before_pitch,before_yaw,live_roll,live_pitch,live_yaw,misses,slips";

    fn fields(&self) -> Vec<String> {
        let mut v = vec![
            self.seed.to_string(),
            self.family.slug().to_string(),
            match self.perch.kind {
                PerchKind::Rigid => "rigid",
                PerchKind::Branch => "branch",
            }
            .to_string(),
            self.perch.diameter.to_string(),
            self.perch.length.to_string(),
            self.offset.to_string(),
            self.speed.to_string(),
            u8::from(self.perched).to_string(),
            u8::from(self.first_attempt).to_string(),
            self.peak_force.to_string(),
            self.net_impulse.to_string(),
            self.force_integral.to_string(),
            self.touch_speed.to_string(),
            self.capture_gap.to_string(),
        ];
        for a in [self.after_frozen, self.before_frozen, self.live] {
            v.extend(a.iter().map(f64::to_string));
        }
        v.push(self.misses.to_string());
        v.push(self.slips.to_string());
        v
    }

    fn parse(f: &[&str]) -> Result<Self, String> {
        arity(f, 25)?;
        let kind = match f[2] {
            "rigid" => PerchKind::Rigid,
            "branch" => PerchKind::Branch,
            other => return Err(format!("perch `{other}` is neither rigid nor branch")),
        };
        let three = |k: usize, name: &str| -> Result<[f64; 3], String> {
            Ok([
                float(name, f[k])?,
                float(name, f[k + 1])?,
                float(name, f[k + 2])?,
            ])
        };
        Ok(ImpactCell {
            seed: seed(f[0])?,
            family: family(f[1])?,
            perch: PerchCase {
                kind,
                diameter: float("diameter_m", f[3])?,
                length: float("length_m", f[4])?,
            },
            offset: float("offset_m", f[5])?,
            speed: float("speed_m_s", f[6])?,
            perched: flag("perched", f[7])?,
            first_attempt: flag("first_attempt", f[8])?,
            peak_force: float("peak_n", f[9])?,
            net_impulse: float("net_impulse_n_s", f[10])?,
            force_integral: float("force_integral_n_s", f[11])?,
            touch_speed: float("touch_speed_m_s", f[12])?,
            capture_gap: float("capture_gap_m", f[13])?,
            after_frozen: three(14, "after")?,
            before_frozen: three(17, "before")?,
            live: three(20, "live")?,
            misses: count("misses", f[23])?,
            slips: count("slips", f[24])?,
        })
    }
}

/// One family's share of a tuning run: what the search chose and the held-out missions of
/// its choice (a sharded `mission tune` splits by family).
#[derive(Debug, Clone, PartialEq)]
pub struct TunedFamily {
    /// What the search found.
    pub tuned: super::Tuned,
    /// Its held-out missions, in seed order.
    pub held_out: Vec<Sample>,
}

fn samples_field(samples: &[Sample]) -> String {
    samples
        .iter()
        .map(|s| s.fields().join(";"))
        .collect::<Vec<_>>()
        .join("|")
}

fn parse_samples(text: &str) -> Result<Vec<Sample>, String> {
    if text.is_empty() {
        return Ok(Vec::new());
    }
    text.split('|')
        .map(|s| Sample::parse(&s.split(';').collect::<Vec<_>>()))
        .collect()
}

fn floats(name: &str, text: &str) -> Result<Vec<f64>, String> {
    text.split(';').map(|x| float(name, x)).collect()
}

impl Record for TunedFamily {
    const FIELDS: &'static str = "family,evaluations,missions,values,trail,on_tuning,held_out";

    fn fields(&self) -> Vec<String> {
        let t = &self.tuned;
        let join = |v: &[f64]| v.iter().map(f64::to_string).collect::<Vec<_>>().join(";");
        vec![
            t.family.slug().to_string(),
            t.evaluations.to_string(),
            t.missions.to_string(),
            join(&t.values),
            t.trail
                .iter()
                .map(|(v, c)| format!("{}:{c}", join(v)))
                .collect::<Vec<_>>()
                .join("|"),
            samples_field(&t.on_tuning_samples),
            samples_field(&self.held_out),
        ]
    }

    fn parse(f: &[&str]) -> Result<Self, String> {
        arity(f, 7)?;
        let number = |name: &str, text: &str| -> Result<usize, String> {
            text.parse()
                .map_err(|_| format!("{name} `{text}` is not a count"))
        };
        let trail = f[4]
            .split('|')
            .filter(|e| !e.is_empty())
            .map(|e| {
                let (v, c) = e
                    .split_once(':')
                    .ok_or_else(|| format!("trail entry `{e}` is not values:cost"))?;
                Ok((floats("trail", v)?, float("trail cost", c)?))
            })
            .collect::<Result<Vec<_>, String>>()?;
        let on_tuning_samples = parse_samples(f[5])?;
        let held_out = parse_samples(f[6])?;
        Ok(TunedFamily {
            tuned: super::Tuned {
                family: family(f[0])?,
                values: floats("values", f[3])?,
                on_tuning: super::Summary::of(&on_tuning_samples),
                on_tuning_samples,
                evaluations: number("evaluations", f[1])?,
                missions: number("missions", f[2])?,
                trail,
            },
            held_out,
        })
    }
}
