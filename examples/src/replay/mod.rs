//! `mission replay`: the three observers on the vertical channel of a real PX4 flight log.
//!
//! The altitude measurement (`vehicle_local_position.z` turned up, or the barometric
//! altitude) is observed at its own rate; `ν`, the vertical kinematic acceleration, comes
//! from the logged specific force rotated to NED by the logged attitude, plus gravity, and is
//! held between accelerometer samples. The observers step at a fixed `h` (5 ms, the
//! accelerometer's 200 Hz): at each step an observer observes the latest measurement if one
//! arrived since the previous step, or coasts (propagates only) otherwise.
//!
//! Each estimate is compared with two references, named as what they are:
//! - the **smoothed derivative** of the same measurement: an acausal, zero-phase
//!   Savitzky–Golay fit ([`references::local_fit`]). This is the reference the test uses.
//! - **the EKF's vz** (`vehicle_local_position.vz`, turned up). On the shipped sample it is
//!   *not* the derivative of the logged `z` (the altitude source pulls `z` during the
//!   landing while the accelerometer-integrated velocity follows `vz`), so it is printed for
//!   comparison, not as the truth.
//!
//! and so is a causal finite-difference baseline (consecutive samples, held). The disturbance
//! estimate `σ̂` is compared with the gap between the measurement's second derivative and the
//! logged acceleration `ν`, both smoothed by one operator (the curvature of a local quadratic
//! fit to `y − ∬ν`).

pub mod observers;
pub mod plot;
pub mod references;
pub mod ulog;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

use clap::ValueEnum;

use crate::csv::Csv;
use crate::error::LibraryError;
use crate::{Error, Result};
use observers::{Design, Kind, Vertical};
use references::{Lag, correlation, lag, mean, rms, rms_difference};
use ulog::{Flight, Series};

/// Standard gravity, as PX4 uses it (`CONSTANTS_ONE_G`) \[m/s²\].
pub const GRAVITY: f64 = 9.806_65;

/// Which altitude measurement the observers see.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, ValueEnum)]
pub enum Signal {
    /// `vehicle_local_position.z` (the EKF's altitude, NED down), replayed as `−z` (up).
    Z,
    /// `vehicle_air_data.baro_alt_meter` (the barometric altitude, up).
    Baro,
}

impl Signal {
    /// The source in words.
    #[must_use]
    pub fn describe(self) -> &'static str {
        match self {
            Signal::Z => "vehicle_local_position.z (NED, down), replayed as the altitude −z (up)",
            Signal::Baro => "vehicle_air_data.baro_alt_meter (up)",
        }
    }
}

/// How the replay is run and measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// The measurement.
    pub signal: Signal,
    /// The observers' fixed step `h` \[s\].
    pub step: f64,
    /// The observers' `ε` \[s\].
    pub epsilon: f64,
    /// The cascaded EHGO's `l1`.
    pub l1: f64,
    /// The cascaded EHGO's `l2`.
    pub l2: f64,
    /// Half-width of the smoothed derivative's window \[s\].
    pub half_window: f64,
    /// Half-width of the second derivative's (and the smoothed `ν`'s) window \[s\].
    pub curvature_half_window: f64,
    /// The largest lag searched \[s\].
    pub max_lag: f64,
}

impl Settings {
    /// The defaults for `signal`: `h` = 5 ms; `ε` = 70 ms on the ≈ 100 Hz `z` (seven sample
    /// intervals, a bandwidth `1/ε` ≈ 2.3 Hz), 250 ms on the ≈ 18 Hz, far noisier barometer;
    /// `l1 = 2, l2 = 1` (the mission's tuning); smoothing windows of ±200 ms / ±250 ms (`z`:
    /// the derivative's −3 dB at ≈ 1.4 Hz, below the observers' bandwidth) and ±500 ms /
    /// ±750 ms (`baro`).
    #[must_use]
    pub fn for_signal(signal: Signal) -> Self {
        let (epsilon, half_window, curvature_half_window) = match signal {
            Signal::Z => (0.07, 0.20, 0.25),
            Signal::Baro => (0.25, 0.50, 0.75),
        };
        Settings {
            signal,
            step: 0.005,
            epsilon,
            l1: 2.0,
            l2: 1.0,
            half_window,
            curvature_half_window,
            max_lag: 0.3,
        }
    }

    /// The observers' design.
    #[must_use]
    pub fn design(&self) -> Design {
        Design {
            epsilon: self.epsilon,
            l1: self.l1,
            l2: self.l2,
            step: self.step,
        }
    }

    /// The settling time excluded from the statistics after the observers start at rest:
    /// `10ε`.
    #[must_use]
    pub fn settle(&self) -> f64 {
        10.0 * self.epsilon
    }

    /// Refuses values the replay cannot use.
    ///
    /// # Errors
    /// [`Error::Field`] naming the setting.
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &'static str, v: f64, hi: f64| {
            if v.is_finite() && v > 0.0 && v <= hi {
                Ok(())
            } else {
                Err(Error::field(name, v, format!("(0, {hi}]")))
            }
        };
        positive("replay.step", self.step, 0.1)?;
        positive("replay.epsilon", self.epsilon, 10.0)?;
        positive("replay.half_window", self.half_window, 10.0)?;
        positive(
            "replay.curvature_half_window",
            self.curvature_half_window,
            10.0,
        )?;
        positive("replay.max_lag", self.max_lag, 10.0)
    }
}

/// One observer's replayed estimates on the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Which observer.
    pub kind: Kind,
    /// `x̂2`, the climb rate \[m/s\] (up).
    pub rate: Vec<f64>,
    /// `x̂3`, the disturbance `σ̂` \[m/s²\] (up).
    pub disturbance: Vec<f64>,
    /// The samples observed.
    pub observed: usize,
    /// The library's refusals, by kind (`measurement out of range`, …).
    pub refusals: BTreeMap<String, usize>,
    /// How many times the observer restarted itself at rest.
    pub restarts: u32,
}

/// A replayed flight: the grid, the inputs, the estimates and the references.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    /// How it was run.
    pub settings: Settings,
    /// The log.
    pub path: PathBuf,
    /// Measurement samples used and their mean rate \[Hz\].
    pub measurement_samples: (usize, f64),
    /// Accelerometer samples and their mean rate \[Hz\].
    pub accel_samples: (usize, f64),
    /// Attitude samples.
    pub attitude_samples: usize,
    /// Whether the log has the EKF's vz.
    pub has_ekf_vz: bool,
    /// The grid \[s\] (log time).
    pub t: Vec<f64>,
    /// The measurement held on the grid \[m\] (up).
    pub measurement: Vec<f64>,
    /// `ν` on the grid \[m/s²\] (up).
    pub nu: Vec<f64>,
    /// One per [`Kind::ALL`].
    pub tracks: Vec<Track>,
    /// The smoothed (zero-phase) derivative of the measurement \[m/s\].
    pub smoothed_rate: Vec<f64>,
    /// The EKF's vz, turned up, interpolated \[m/s\] (`NaN` without it).
    pub ekf_rate: Vec<f64>,
    /// The causal finite difference, held \[m/s\].
    pub finite_difference: Vec<f64>,
    /// `ÿ − ν`, smoothed: the curvature of the local quadratic fit to the measurement minus
    /// the double integral of `ν` \[m/s²\].
    pub gap: Vec<f64>,
    /// The first grid index of the statistics (after the settling time).
    pub first: usize,
}

/// An estimate against a reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// RMS of the difference.
    pub rms: f64,
    /// Lag by cross-correlation (`None` without the reference).
    pub lag: Option<Lag>,
    /// Correlation at zero lag.
    pub correlation: f64,
}

/// One row of the rate table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The observer, or the finite-difference baseline.
    pub name: &'static str,
    /// Against the smoothed derivative.
    pub smoothed: Comparison,
    /// Against the EKF's vz.
    pub ekf: Comparison,
}

/// One row of the disturbance table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisturbanceRow {
    /// The observer.
    pub kind: Kind,
    /// RMS of `σ̂ − (ÿ − ν)` \[m/s²\].
    pub rms: f64,
    /// Correlation of `σ̂` with `ÿ − ν`.
    pub correlation: f64,
    /// Mean `σ̂` \[m/s²\].
    pub mean: f64,
}

/// The rows of the finite-difference baseline.
pub const FINITE_DIFFERENCE: &str = "finite difference (causal)";

/// `ν` (up) from one specific-force sample `f` (body FRD) and attitude `q` (w, x, y, z, body →
/// NED): `−((R(q)·f)_down + g)`. At hover `f ≈ (0, 0, −g)` and `ν ≈ 0`.
#[must_use]
pub fn vertical_acceleration(f: [f64; 3], q: [f64; 4]) -> f64 {
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    let [w, x, y, z] = q.map(|v| v / norm);
    let down = 2.0 * (x * z - w * y) * f[0]
        + 2.0 * (y * z + w * x) * f[1]
        + (w * w - x * x - y * y + z * z) * f[2];
    -(down + GRAVITY)
}

fn missing(path: &std::path::Path, what: &str) -> Error {
    Error::Replay(format!("{}: {what}", path.display()))
}

/// Replays `flight` with `settings`.
///
/// # Errors
/// [`Error::Replay`] when the log lacks the measurement, the accelerometer or the attitude,
/// or they do not overlap in time; [`Error::Model`] when `ehgo` refuses the design.
pub fn run(flight: &Flight, settings: &Settings) -> Result<Replay> {
    settings.validate()?;
    let path = &flight.path;
    let measured: Series<f64> = match settings.signal {
        Signal::Z => Series {
            t: flight.z.t.clone(),
            value: flight.z.value.iter().map(|z| -z).collect(),
        },
        Signal::Baro => flight.baro_alt.clone(),
    };
    if measured.len() < 8 {
        return Err(missing(
            path,
            &format!(
                "{} has {} valid samples, the replay needs at least 8",
                settings.signal.describe(),
                measured.len()
            ),
        ));
    }
    if flight.accel.is_empty() {
        return Err(missing(
            path,
            "no sensor_combined.accelerometer_m_s2 samples: ν cannot be formed",
        ));
    }
    if flight.attitude.is_empty() {
        return Err(missing(
            path,
            "no vehicle_attitude.q samples: the attitude is needed to rotate the accelerometer to NED",
        ));
    }
    // ν at each accelerometer sample, with the attitude held at that time.
    let attitude_at = references::hold(&flight.attitude.t, &flight.attitude.value, &flight.accel.t);
    let mut nu_samples = Series::new();
    for ((&t, &f), q) in flight
        .accel
        .t
        .iter()
        .zip(&flight.accel.value)
        .zip(attitude_at)
    {
        if let Some(q) = q {
            nu_samples.push(t, vertical_acceleration(f, q));
        }
    }
    let start = measured.t[0].max(nu_samples.t.first().copied().unwrap_or(f64::INFINITY));
    let end = measured.t[measured.len() - 1].min(flight.accel.t[flight.accel.len() - 1]);
    if end - start <= settings.settle() + 2.0 * settings.half_window || end.is_nan() {
        return Err(missing(
            path,
            "the measurement, the accelerometer and the attitude overlap too briefly to replay",
        ));
    }
    let h = settings.step;
    let steps = ((end - start) / h).floor() as usize + 1;
    let t: Vec<f64> = (0..steps).map(|k| start + k as f64 * h).collect();
    let nu: Vec<f64> = references::hold(&nu_samples.t, &nu_samples.value, &t)
        .into_iter()
        .map(|v| v.unwrap_or(0.0))
        .collect();
    // The index of the latest measurement sample at or before each step.
    let latest: Vec<usize> = t
        .iter()
        .map(|&at| measured.t.partition_point(|&s| s <= at).saturating_sub(1))
        .collect();
    let measurement: Vec<f64> = latest.iter().map(|&k| measured.value[k]).collect();

    let design = settings.design();
    let mut tracks = Vec::new();
    for kind in Kind::ALL {
        let mut observer = Vertical::new(kind, &design).map_err(|e| Error::Model {
            what: "replay observer",
            source: LibraryError::Ehgo(e),
        })?;
        let mut track = Track {
            kind,
            rate: Vec::with_capacity(steps),
            disturbance: Vec::with_capacity(steps),
            observed: 0,
            refusals: BTreeMap::new(),
            restarts: 0,
        };
        let mut refused = |e: ehgo::Error| {
            *track.refusals.entry(observers::refusal(&e)).or_insert(0) += 1;
        };
        observer
            .reset_at_rest(measurement[0])
            .map_err(|e| Error::Model {
                what: "replay observer's first measurement",
                source: LibraryError::Ehgo(e),
            })?;
        let mut last = latest[0];
        let mut estimates = Vec::with_capacity(steps);
        for k in 0..steps {
            if latest[k] != last {
                last = latest[k];
                track.observed += 1;
                if let Err(e) = observer.observe(measured.value[last]) {
                    refused(e);
                }
            }
            estimates.push(observer.estimate());
            if let Err(e) = observer.propagate(nu[k]) {
                refused(e);
            }
        }
        track.restarts = observer.restarts();
        track.rate = estimates.iter().map(|e| e.0).collect();
        track.disturbance = estimates.iter().map(|e| e.1).collect();
        tracks.push(track);
    }

    let fits = references::smoothed(&measured.t, &measured.value, &t, settings.half_window);
    let smoothed_rate = fits.iter().map(|f| f.rate).collect();
    // ÿ − ν through one operator: the second derivative of the fit to y − ∬ν (the double
    // integral's unknown constant and slope, and a constant bias of ν, are exactly what a
    // quadratic fit absorbs), so that both terms are smoothed alike.
    let position = references::double_integral(&nu_samples.t, &nu_samples.value);
    let from_nu = references::interpolate(&nu_samples.t, &position, &measured.t);
    let residual: Vec<f64> = measured
        .value
        .iter()
        .zip(&from_nu)
        .map(|(y, p)| y - p)
        .collect();
    let gap = references::smoothed(&measured.t, &residual, &t, settings.curvature_half_window)
        .iter()
        .map(|f| f.curvature)
        .collect();
    let ekf_rate = if flight.vz.is_empty() {
        vec![f64::NAN; steps]
    } else {
        let up: Vec<f64> = flight.vz.value.iter().map(|v| -v).collect();
        references::interpolate(&flight.vz.t, &up, &t)
    };
    let finite_difference = references::causal_difference(&measured.t, &measured.value, &t);
    let first = t.partition_point(|&s| s < start + settings.settle());
    Ok(Replay {
        settings: *settings,
        path: path.clone(),
        measurement_samples: (measured.len(), 1.0 / measured.mean_period()),
        accel_samples: (flight.accel.len(), 1.0 / flight.accel.mean_period()),
        attitude_samples: flight.attitude.len(),
        has_ekf_vz: !flight.vz.is_empty(),
        t,
        measurement,
        nu,
        tracks,
        smoothed_rate,
        ekf_rate,
        finite_difference,
        gap,
        first,
    })
}

impl Replay {
    /// The statistics' part of a grid series.
    fn window<'a>(&self, v: &'a [f64]) -> &'a [f64] {
        &v[self.first..]
    }

    /// The time span of the statistics \[s\]: from the settled start to the last grid time
    /// where the smoothed reference exists.
    #[must_use]
    pub fn statistics_span(&self) -> (f64, f64) {
        let last = self
            .smoothed_rate
            .iter()
            .rposition(|v| v.is_finite())
            .unwrap_or(self.t.len() - 1);
        let first = (self.first..self.t.len())
            .find(|&k| self.smoothed_rate[k].is_finite())
            .unwrap_or(self.first);
        (self.t[first], self.t[last])
    }

    fn compare(&self, estimate: &[f64], reference: &[f64]) -> Comparison {
        let (e, r) = (self.window(estimate), self.window(reference));
        Comparison {
            rms: rms_difference(e, r),
            lag: lag(e, r, self.settings.step, self.settings.max_lag),
            correlation: correlation(e, r),
        }
    }

    /// The rate table: each observer, then the finite-difference baseline, against both
    /// references.
    #[must_use]
    pub fn rows(&self) -> Vec<Row> {
        let mut rows: Vec<Row> = self
            .tracks
            .iter()
            .map(|track| Row {
                name: track.kind.name(),
                smoothed: self.compare(&track.rate, &self.smoothed_rate),
                ekf: self.compare(&track.rate, &self.ekf_rate),
            })
            .collect();
        rows.push(Row {
            name: FINITE_DIFFERENCE,
            smoothed: self.compare(&self.finite_difference, &self.smoothed_rate),
            ekf: self.compare(&self.finite_difference, &self.ekf_rate),
        });
        rows
    }

    /// The disturbance table: each observer's `σ̂` against `ÿ − ν`.
    #[must_use]
    pub fn disturbance_rows(&self) -> Vec<DisturbanceRow> {
        let gap = self.window(&self.gap);
        self.tracks
            .iter()
            .map(|track| {
                let d = self.window(&track.disturbance);
                DisturbanceRow {
                    kind: track.kind,
                    rms: rms_difference(d, gap),
                    correlation: correlation(d, gap),
                    mean: mean(d),
                }
            })
            .collect()
    }

    /// The printed report.
    #[must_use]
    pub fn report(&self) -> String {
        let s = &self.settings;
        let mut out = String::new();
        let (n, rate) = self.measurement_samples;
        let (na, rate_a) = self.accel_samples;
        let _ = writeln!(out, "Replaying {}", self.path.display());
        let _ = writeln!(
            out,
            "  measurement: {}, {n} samples at {rate:.1} Hz",
            s.signal.describe()
        );
        let _ = writeln!(
            out,
            "  ν: sensor_combined.accelerometer_m_s2 ({na} samples at {rate_a:.1} Hz, body FRD) \
             rotated to NED by vehicle_attitude.q ({} samples), plus g = {GRAVITY} m/s²: the \
             vertical acceleration (up), held between samples",
            self.attitude_samples
        );
        let (t0, t1) = (self.t[0], self.t[self.t.len() - 1]);
        let _ = writeln!(
            out,
            "  grid: h = {} ms, t = {t0:.2}–{t1:.2} s (log time, {:.2} s); each observer starts \
             at rest on the first measurement, observes each new sample at the first step at or \
             after it and coasts (propagates only) between samples",
            s.step * 1e3,
            t1 - t0
        );
        let _ = writeln!(
            out,
            "  observers (ν given directly, InputGain::Acceleration):"
        );
        for kind in Kind::ALL {
            let _ = writeln!(out, "    {:<16}{}", kind.name(), s.design().describe(kind));
        }
        let _ = writeln!(out, "  references:");
        let _ = writeln!(
            out,
            "    smoothed derivative: Savitzky–Golay, a quadratic fitted over ±{:.0} ms on the \
             measurement's own samples (acausal, zero phase, −3 dB at ≈ {:.1} Hz): the \
             reference the test uses",
            s.half_window * 1e3,
            references::cutoff(s.half_window)
        );
        let _ = writeln!(
            out,
            "    the EKF's vz: vehicle_local_position.vz turned up, linearly interpolated{}",
            if self.has_ekf_vz {
                ""
            } else {
                " (not in this log)"
            }
        );
        let _ = writeln!(
            out,
            "  baseline: the causal finite difference of consecutive measurement samples, held \
             until the next"
        );
        let (a, b) = self.statistics_span();
        let _ = writeln!(
            out,
            "  statistics over t = {a:.2}–{b:.2} s: the whole log after 10ε = {:.2} s of observer \
             settling, where the smoothed reference exists; lag = the delay maximising the \
             cross-correlation (searched over ±{:.0} ms, positive = behind the reference), \
             corr = the correlation at zero lag",
            s.settle(),
            s.max_lag * 1e3
        );
        let _ = writeln!(out);
        let _ = writeln!(
            out,
            "{:<28}{:^32}{:^32}",
            "climb rate", "vs smoothed derivative", "vs the EKF's vz"
        );
        let _ = writeln!(
            out,
            "{:<28}{:>12}{:>10}{:>10}{:>12}{:>10}{:>10}",
            "", "RMS [m/s]", "lag [ms]", "corr", "RMS [m/s]", "lag [ms]", "corr"
        );
        let mut bounded = false;
        for row in self.rows() {
            let _ = write!(out, "{:<28}", row.name);
            for c in [row.smoothed, row.ekf] {
                let lag = match c.lag {
                    Some(l) => {
                        bounded |= l.at_bound;
                        format!(
                            "{:.1}{}",
                            l.seconds * 1e3,
                            if l.at_bound { "*" } else { "" }
                        )
                    }
                    None => "n/a".into(),
                };
                let _ = write!(
                    out,
                    "{:>12}{lag:>10}{:>10}",
                    number(c.rms, 4),
                    number(c.correlation, 3)
                );
            }
            let _ = writeln!(out);
        }
        let _ = writeln!(
            out,
            "  RMS: of the estimate minus the reference; lag: the delay of the reference that best \
             correlates with the estimate (positive: the estimate comes later); corr: the correlation \
             at zero lag"
        );
        if bounded {
            let _ = writeln!(
                out,
                "  * at the edge of the searched range: the best alignment lies beyond it"
            );
        }
        let gap = self.window(&self.gap);
        let _ = writeln!(out);
        let _ = writeln!(
            out,
            "disturbance σ̂ against ÿ − ν (the curvature of a quadratic fitted over ±{:.0} ms to \
             the measurement minus the double integral of ν): mean {} m/s², RMS {} m/s²",
            s.curvature_half_window * 1e3,
            number(mean(gap), 3),
            number(rms(gap), 3)
        );
        let _ = writeln!(
            out,
            "{:<28}{:>22}{:>10}{:>16}",
            "", "RMS(σ̂ − gap) [m/s²]", "corr", "mean σ̂ [m/s²]"
        );
        for row in self.disturbance_rows() {
            let _ = writeln!(
                out,
                "{:<28}{:>22}{:>10}{:>16}",
                row.kind.name(),
                number(row.rms, 3),
                number(row.correlation, 3),
                number(row.mean, 3)
            );
        }
        let _ = writeln!(out);
        for track in &self.tracks {
            let mut refusals = if track.refusals.is_empty() {
                "no refusal".to_string()
            } else {
                track
                    .refusals
                    .iter()
                    .map(|(k, n)| format!("{n} × {k}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            refusals.push_str(
                match track.restarts {
                    0 => ", no restart".into(),
                    n => format!(", {n} restarts"),
                }
                .as_str(),
            );
            let _ = writeln!(
                out,
                "{}: {} samples observed, {refusals}",
                track.kind.name(),
                track.observed
            );
        }
        if self.has_ekf_vz {
            let agreement = correlation(
                self.window(&self.smoothed_rate),
                self.window(&self.ekf_rate),
            );
            let sample = self.path.ends_with(ulog::SAMPLE_FILE);
            let _ = writeln!(
                out,
                "\nThe EKF's vz is not the truth: it is the filter's velocity state, and its \
                 correlation with the smoothed derivative of the measurement is {} here{}. It is \
                 printed for comparison; the smoothed derivative of the same measurement is the \
                 reference.",
                number(agreement, 2),
                if sample {
                    " (on this sample flight the accelerometer-integrated velocity follows vz \
                     while the altitude source pulls z during the landing)"
                } else {
                    ""
                }
            );
        }
        out
    }

    /// The grid series as CSV: `t`, the measurement, `ν`, each observer's rate and
    /// disturbance, the references, the baseline and `ÿ − ν`.
    #[must_use]
    pub fn csv(&self) -> String {
        let mut header: Vec<String> = vec!["t".into(), "measurement_up".into(), "nu_up".into()];
        for track in &self.tracks {
            header.push(format!("{}_rate", track.kind.key()));
            header.push(format!("{}_disturbance", track.kind.key()));
        }
        for name in [
            "smoothed_rate",
            "ekf_vz_up",
            "finite_difference_rate",
            "accel_gap",
        ] {
            header.push(name.into());
        }
        let header: Vec<&str> = header.iter().map(String::as_str).collect();
        let mut csv = Csv::new(&header);
        for k in 0..self.t.len() {
            let mut row = vec![
                format!("{:.4}", self.t[k]),
                format!("{:.4}", self.measurement[k]),
                format!("{:.4}", self.nu[k]),
            ];
            for track in &self.tracks {
                row.push(format!("{:.5}", track.rate[k]));
                row.push(format!("{:.5}", track.disturbance[k]));
            }
            for v in [
                self.smoothed_rate[k],
                self.ekf_rate[k],
                self.finite_difference[k],
                self.gap[k],
            ] {
                row.push(if v.is_finite() {
                    format!("{v:.5}")
                } else {
                    String::new()
                });
            }
            csv.row(row);
        }
        csv.finish()
    }
}

/// A number with `digits` decimals, or `n/a`.
fn number(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "n/a".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nu_is_zero_at_hover_and_up_when_the_thrust_exceeds_gravity() {
        let level = [1.0, 0.0, 0.0, 0.0];
        assert!(vertical_acceleration([0.0, 0.0, -GRAVITY], level).abs() < 1e-12);
        assert!((vertical_acceleration([0.0, 0.0, -GRAVITY - 1.0], level) - 1.0).abs() < 1e-12);
        // Rolled 90° about x: the body-z force is horizontal, gravity is all that is left.
        let half = std::f64::consts::FRAC_1_SQRT_2;
        let rolled = [half, half, 0.0, 0.0];
        assert!((vertical_acceleration([0.0, 0.0, -GRAVITY], rolled) + GRAVITY).abs() < 1e-9);
        // Rolled 90°, the body-y axis points down: a specific force along −y (up) holds it.
        assert!(vertical_acceleration([0.0, -GRAVITY, 0.0], rolled).abs() < 1e-9);
    }

    /// A synthetic flight: altitude `a·sin(ωt)` measured at 100 Hz, its exact acceleration
    /// from a level accelerometer at 200 Hz.
    fn synthetic() -> Flight {
        let omega = 2.0 * std::f64::consts::PI * 0.5;
        let mut flight = Flight::default();
        for k in 0..600 {
            let t = 10.0 + k as f64 * 0.01;
            flight.z.push(t, -(0.5 * (omega * t).sin()));
            flight.vz.push(t, -(0.5 * omega * (omega * t).cos()));
        }
        for k in 0..1200 {
            let t = 10.0 + k as f64 * 0.005;
            let a_up = -0.5 * omega * omega * (omega * t).sin();
            flight.accel.push(t, [0.0, 0.0, -GRAVITY - a_up]);
            flight.attitude.push(t, [1.0, 0.0, 0.0, 0.0]);
        }
        flight
    }

    #[test]
    fn on_a_clean_synthetic_flight_every_observer_tracks_the_rate_and_sees_no_disturbance() {
        let replay = run(&synthetic(), &Settings::for_signal(Signal::Z)).expect("replays");
        let epsilon = replay.settings.epsilon;
        for row in replay.rows() {
            assert!(row.smoothed.correlation > 0.99, "{row:?}");
            let lag = row.ekf.lag.expect("a lag").seconds;
            match row.name {
                // With the exact ν, the model-based observers have (almost) nothing to lag.
                "standard EHGO" | "low-power EHGO" => {
                    assert!(row.ekf.rms < 0.02 && lag.abs() < 0.005, "{row:?}");
                }
                // The cascaded EHGO's velocity stage is a dirty derivative: τ1 = ε/l1, plus
                // up to one step before a sample is observed.
                "cascaded EHGO" => {
                    let tau1 = epsilon / replay.settings.l1;
                    assert!((lag - tau1).abs() < 0.01, "{row:?}");
                }
                _ => assert!(lag > 0.0 && lag < 0.02, "{row:?}"),
            }
        }
        for row in replay.disturbance_rows() {
            assert!(row.mean.abs() < 0.05, "{row:?}");
            // The cascaded EHGO's disturbance stage differentiates its lagging x̂2, so its σ̂
            // carries that lag's acceleration error; the others see the exact ν.
            if row.kind != Kind::Cascaded {
                assert!(row.rms < 0.1, "{row:?}");
            }
        }
        for track in &replay.tracks {
            assert!(track.refusals.is_empty(), "{track:?}");
            assert!(track.observed > 500);
        }
        let report = replay.report();
        assert!(report.contains("cascaded EHGO") && report.contains(FINITE_DIFFERENCE));
        let csv = replay.csv();
        assert_eq!(csv.lines().count(), replay.t.len() + 1);
    }

    #[test]
    fn a_log_without_attitude_is_refused_saying_so() {
        let mut flight = synthetic();
        flight.attitude = Series::new();
        let e = run(&flight, &Settings::for_signal(Signal::Z)).expect_err("refused");
        assert!(e.to_string().contains("vehicle_attitude"), "{e}");
        let e = run(&flight, &Settings::for_signal(Signal::Baro)).expect_err("refused");
        assert!(e.to_string().contains("baro_alt_meter"), "{e}");
    }
}
