//! The serde round trip of the libraries' `serde` features (JSON, exact float parsing), and
//! the numbers a configuration file may hold.

use proptest::prelude::*;
use serde::{Serialize, de::DeserializeOwned};

/// A finite value of either sign across many decades, or zero: what a configuration file may
/// hold.
pub fn config_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e3..1e3f64,
        (-30.0..30.0f64).prop_map(|e| 10f64.powf(e)),
        Just(0.0)
    ]
}

/// Three [`config_number`]s.
pub fn config_vector() -> impl Strategy<Value = [f64; 3]> {
    [config_number(), config_number(), config_number()]
}

/// `value` → JSON → value, with `serde_json`'s exact float parsing, so that a round trip is
/// value for value. Panics with the JSON text when it does not deserialise.
pub fn round_trip<V: Serialize + DeserializeOwned>(value: &V) -> V {
    let json = serde_json::to_string(value).unwrap_or_else(|e| panic!("serialise: {e}"));
    serde_json::from_str(&json).unwrap_or_else(|e| panic!("{json}: {e}"))
}

/// Asserts that `value` comes back from its [`round_trip`] equal, with the JSON text in the
/// message.
pub fn assert_round_trip<V: Serialize + DeserializeOwned + PartialEq + core::fmt::Debug>(
    value: &V,
) {
    let back = round_trip(value);
    if back != *value {
        let json = serde_json::to_string(value).unwrap_or_default();
        panic!("{json}: {back:?} != {value:?}");
    }
}

/// Asserts that `value` is written as exactly `json` and that `json` reads back as `value`:
/// the format is pinned, so a file an earlier version wrote still reads.
pub fn assert_written_as<V: Serialize + DeserializeOwned + PartialEq + core::fmt::Debug>(
    value: &V,
    json: &str,
) {
    assert_serialises_as(value, json);
    let back: V = serde_json::from_str(json).unwrap_or_else(|e| panic!("{json}: {e}"));
    assert_eq!(back, *value, "{json} reads back as another value");
}

/// Asserts that `value` is written as exactly `json` (for a type that is only written, such
/// as an error).
pub fn assert_serialises_as<V: Serialize>(value: &V, json: &str) {
    let written = serde_json::to_string(value).unwrap_or_else(|e| panic!("serialise: {e}"));
    assert_eq!(written, json);
}
