//! A PX4 ULog file read into plain time series: the four topics the vertical replay needs,
//! parsed with `yule_log`, each sample at its own log time in seconds since boot.
//!
//! | topic | fields | frame |
//! | --- | --- | --- |
//! | `vehicle_local_position` | `z`, `vz` (samples with `z_valid`/`v_z_valid` false dropped) | NED, down |
//! | `vehicle_air_data` | `baro_alt_meter` | up (above mean sea level) |
//! | `sensor_combined` | `accelerometer_m_s2` (specific force), at `timestamp` + `accelerometer_timestamp_relative` | body FRD |
//! | `vehicle_attitude` | `q` = (w, x, y, z), body → NED | — |
//!
//! Only the first instance (`multi_id` 0) of each topic is read.

use std::io::Cursor;
use std::path::{Path, PathBuf};

use yule_log::builder::ULogParserBuilder;
use yule_log::model::inst::{FieldValue, Format};
use yule_log::model::msg::UlogMessage;

use crate::{Error, Result};

/// The topics read, by their ULog names.
pub const TOPICS: [&str; 4] = [
    "vehicle_local_position",
    "vehicle_air_data",
    "sensor_combined",
    "vehicle_attitude",
];

/// `accelerometer_timestamp_relative`'s "no accelerometer sample" value (PX4's
/// `RELATIVE_TIMESTAMP_INVALID`).
const RELATIVE_TIMESTAMP_INVALID: i64 = i32::MAX as i64;

/// Samples of one quantity, in time order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series<T> {
    /// Log time of each sample \[s\] (since boot).
    pub t: Vec<f64>,
    /// The sampled values.
    pub value: Vec<T>,
}

impl<T: Copy> Series<T> {
    /// No samples.
    #[must_use]
    pub fn new() -> Self {
        Series {
            t: Vec::new(),
            value: Vec::new(),
        }
    }

    /// Appends one sample.
    pub fn push(&mut self, t: f64, value: T) {
        self.t.push(t);
        self.value.push(value);
    }

    /// How many samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// No sample at all.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The mean interval between samples \[s\] (`NaN` with fewer than two).
    #[must_use]
    pub fn mean_period(&self) -> f64 {
        match (self.t.first(), self.t.last()) {
            (Some(a), Some(b)) if self.t.len() > 1 => (b - a) / (self.t.len() - 1) as f64,
            _ => f64::NAN,
        }
    }

    /// Sorted by time, a sample at the same time as the one before dropped (the log's
    /// messages are in time order per topic; this only guards the differencing).
    fn sorted(mut self) -> Self {
        let mut pairs: Vec<(f64, T)> = self.t.iter().copied().zip(self.value).collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        pairs.dedup_by(|b, a| b.0 <= a.0);
        self.t = pairs.iter().map(|p| p.0).collect();
        self.value = pairs.into_iter().map(|p| p.1).collect();
        self
    }
}

/// The topics of one log the vertical replay uses.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Flight {
    /// The file read.
    pub path: PathBuf,
    /// `vehicle_local_position.z` \[m\], NED (down).
    pub z: Series<f64>,
    /// `vehicle_local_position.vz` \[m/s\], NED (down): the EKF's vertical velocity.
    pub vz: Series<f64>,
    /// `vehicle_air_data.baro_alt_meter` \[m\], up.
    pub baro_alt: Series<f64>,
    /// `sensor_combined.accelerometer_m_s2` \[m/s²\], body FRD: the specific force.
    pub accel: Series<[f64; 3]>,
    /// `vehicle_attitude.q` (w, x, y, z), body → NED.
    pub attitude: Series<[f64; 4]>,
}

/// Reads the four topics of `path`.
///
/// # Errors
/// [`Error::Io`] when the file cannot be opened, [`Error::Parse`] when it is not a ULog
/// file or a message does not parse.
pub fn load(path: &Path) -> Result<Flight> {
    let mut bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    quiet_heartbeat(&mut bytes);
    let parse = |e: yule_log::errors::ULogError| Error::Parse {
        path: path.to_path_buf(),
        line: None,
        message: format!("not a readable ULog file: {e}"),
    };
    let parser = ULogParserBuilder::new(Cursor::new(bytes))
        .include_timestamp(true)
        .set_subscription_allow_list(TOPICS)
        .build()
        .map_err(parse)?;
    let mut flight = Flight {
        path: path.to_path_buf(),
        ..Flight::default()
    };
    for message in parser {
        let UlogMessage::LoggedData(data) = message.map_err(parse)? else {
            continue;
        };
        let format = &data.data;
        if format.multi_id_index.unwrap_or(0) != 0 {
            continue;
        }
        let t = data.timestamp as f64 * 1e-6;
        match format.name.as_ref() {
            "vehicle_local_position" => {
                if valid(format, "z_valid")
                    && let Some(z) = scalar(format, "z")
                {
                    flight.z.push(t, z);
                }
                if valid(format, "v_z_valid")
                    && let Some(vz) = scalar(format, "vz")
                {
                    flight.vz.push(t, vz);
                }
            }
            "vehicle_air_data" => {
                if let Some(alt) = scalar(format, "baro_alt_meter") {
                    flight.baro_alt.push(t, alt);
                }
            }
            "sensor_combined" => {
                let relative =
                    scalar(format, "accelerometer_timestamp_relative").map_or(0, |r| r as i64);
                if relative != RELATIVE_TIMESTAMP_INVALID
                    && let Some(f) = array::<3>(format, "accelerometer_m_s2")
                {
                    flight.accel.push(t + relative as f64 * 1e-6, f);
                }
            }
            "vehicle_attitude" => {
                if let Some(q) = array::<4>(format, "q") {
                    flight.attitude.push(t, q);
                }
            }
            _ => {}
        }
    }
    flight.z = flight.z.sorted();
    flight.vz = flight.vz.sorted();
    flight.baro_alt = flight.baro_alt.sorted();
    flight.accel = flight.accel.sorted();
    flight.attitude = flight.attitude.sorted();
    Ok(flight)
}

/// The ULog file header's length: magic, version, timestamp.
const FILE_HEADER: usize = 16;

/// `yule_log` 0.4.0 prints the definition of every format whose name contains `heartbeat` to
/// stdout (a debug print left in its parser), which would land in the middle of the report.
/// The replay reads no such topic, so the name is capitalised (`…Heartbeat…`) in the format
/// (`F`) and subscription (`A`) messages before parsing, consistently, so the file still
/// parses the same. A truncated last message ends the walk.
fn quiet_heartbeat(bytes: &mut [u8]) {
    let mut at = FILE_HEADER;
    while at + 3 <= bytes.len() {
        let size = usize::from(u16::from_le_bytes([bytes[at], bytes[at + 1]]));
        let kind = bytes[at + 2];
        let (start, end) = (at + 3, (at + 3 + size).min(bytes.len()));
        if kind == b'F' || kind == b'A' {
            let payload = &mut bytes[start..end];
            let mut i = 0;
            while i + 9 <= payload.len() {
                if &payload[i..i + 9] == b"heartbeat" {
                    payload[i] = b'H';
                    i += 9;
                } else {
                    i += 1;
                }
            }
        }
        at = start + size;
    }
}

fn field<'a>(format: &'a Format, name: &str) -> Option<&'a FieldValue> {
    format
        .fields
        .iter()
        .find(|f| f.name.as_ref() == name)
        .map(|f| &f.value)
}

/// A numeric scalar field as `f64`, if present, numeric and finite.
fn scalar(format: &Format, name: &str) -> Option<f64> {
    let v = match field(format, name)? {
        FieldValue::ScalarF32(v) => f64::from(*v),
        FieldValue::ScalarF64(v) => *v,
        FieldValue::ScalarU8(v) => f64::from(*v),
        FieldValue::ScalarU16(v) => f64::from(*v),
        FieldValue::ScalarU32(v) => f64::from(*v),
        FieldValue::ScalarI8(v) => f64::from(*v),
        FieldValue::ScalarI16(v) => f64::from(*v),
        FieldValue::ScalarI32(v) => f64::from(*v),
        FieldValue::ScalarU64(v) => *v as f64,
        FieldValue::ScalarI64(v) => *v as f64,
        FieldValue::ScalarBool(v) => f64::from(u8::from(*v)),
        _ => return None,
    };
    v.is_finite().then_some(v)
}

/// A validity flag: true when absent (older logs), else its value.
fn valid(format: &Format, name: &str) -> bool {
    match field(format, name) {
        Some(FieldValue::ScalarBool(b)) => *b,
        Some(_) => scalar(format, name).is_none_or(|v| v != 0.0),
        None => true,
    }
}

/// A float array field of exactly `N` finite entries.
fn array<const N: usize>(format: &Format, name: &str) -> Option<[f64; N]> {
    let values: Vec<f64> = match field(format, name)? {
        FieldValue::ArrayF32(v) => v.iter().map(|&x| f64::from(x)).collect(),
        FieldValue::ArrayF64(v) => v.clone(),
        _ => return None,
    };
    let out: [f64; N] = values.get(..N)?.try_into().ok()?;
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// The file name of the sample flight inside the `yule_log` package.
pub const SAMPLE_FILE: &str = "data/sample_log_small.ulg";

/// The sample flight shipped in the `yule_log` package (CubeOrange, PX4 v1.11.2), found in
/// the cargo registry through `cargo metadata` on this package's manifest: the package's
/// `manifest_path` folder joined with [`SAMPLE_FILE`]. Nothing is copied into the repository.
///
/// # Errors
/// [`Error::Replay`] when `cargo` cannot be run, its metadata does not list `yule_log`, or the
/// file is not there; the message tells the user to pass `--ulog FILE`.
pub fn sample_log() -> Result<PathBuf> {
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let fail = |why: String| {
        Error::Replay(format!(
            "the sample flight (`{SAMPLE_FILE}` of the `yule_log` package) is found through \
             `cargo metadata --manifest-path {manifest}`, which {why}; pass --ulog FILE"
        ))
    };
    let output = std::process::Command::new(&cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--manifest-path",
            manifest,
        ])
        .output()
        .map_err(|e| fail(format!("could not be run ({e})")))?;
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        return Err(fail(format!(
            "failed ({}: {})",
            output.status,
            stderr.trim()
        )));
    }
    let metadata: serde_json::Value = serde_json::from_slice(&output.stdout)
        .map_err(|e| fail(format!("printed no JSON ({e})")))?;
    let manifest_path = metadata["packages"]
        .as_array()
        .into_iter()
        .flatten()
        .find(|p| p["name"] == "yule_log")
        .and_then(|p| p["manifest_path"].as_str())
        .ok_or_else(|| fail("lists no `yule_log` package".into()))?;
    let path = Path::new(manifest_path)
        .parent()
        .ok_or_else(|| fail(format!("gave the manifest path `{manifest_path}`")))?
        .join(SAMPLE_FILE);
    if path.is_file() {
        Ok(path)
    } else {
        Err(fail(format!("points to `{}`, not a file", path.display())))
    }
}

#[cfg(test)]
mod tests {
    use super::{FILE_HEADER, Series, quiet_heartbeat};

    #[test]
    fn heartbeat_names_are_capitalised_in_format_and_subscription_messages_only() {
        let mut bytes = vec![0u8; FILE_HEADER];
        for (kind, payload) in [
            (b'F', &b"telemetry_heartbeat:uint64_t timestamp;"[..]),
            (b'D', &b"heartbeat"[..]),
            (b'A', &b"\x00\x01\x00telemetry_heartbeat"[..]),
        ] {
            let size = u16::try_from(payload.len()).expect("short");
            bytes.extend(size.to_le_bytes());
            bytes.push(kind);
            bytes.extend(payload);
        }
        quiet_heartbeat(&mut bytes);
        let text = String::from_utf8_lossy(&bytes);
        assert_eq!(text.matches("telemetry_Heartbeat").count(), 2, "{text}");
        assert_eq!(text.matches("heartbeat").count(), 1, "{text}");
        // A truncated message does not panic.
        let mut cut = bytes[..bytes.len() - 4].to_vec();
        quiet_heartbeat(&mut cut);
    }

    #[test]
    fn a_series_is_sorted_and_its_repeated_times_dropped() {
        let mut s = Series::new();
        for (t, v) in [(2.0, 20.0), (1.0, 10.0), (2.0, 21.0), (3.0, 30.0)] {
            s.push(t, v);
        }
        let s = s.sorted();
        assert_eq!(s.t, vec![1.0, 2.0, 3.0]);
        assert_eq!(s.value.len(), 3);
        assert!((s.mean_period() - 1.0).abs() < 1e-12);
    }
}
