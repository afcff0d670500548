//! The serde round trip of the libraries' `serde` features (JSON, exact float parsing).

use serde::{Serialize, de::DeserializeOwned};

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
