//! `serde` for the parameter arrays `[f64; N]` and `[[f64; N]; N]` of a const-generic `N`
//! (serde itself implements arrays only up to 32 elements, and not for a generic `N`): a
//! sequence of `N` numbers, and a sequence of `N` such rows. Used with
//! `#[serde(with = "...")]`; shared with `sat-control`, hence public but hidden.

use core::fmt;
use core::marker::PhantomData;

use serde::de::{Error as _, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// `[T; N]` as a sequence of `N` elements.
pub fn serialize<S: Serializer, T: Serialize, const N: usize>(
    array: &[T; N],
    serializer: S,
) -> Result<S::Ok, S::Error> {
    let mut tuple = serializer.serialize_tuple(N)?;
    for element in array {
        tuple.serialize_element(element)?;
    }
    tuple.end()
}

/// `[T; N]` from a sequence of exactly `N` elements.
pub fn deserialize<'de, D, T, const N: usize>(deserializer: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de> + Copy + Default,
{
    struct Elements<T, const N: usize>(PhantomData<T>);
    impl<'de, T: Deserialize<'de> + Copy + Default, const N: usize> Visitor<'de> for Elements<T, N> {
        type Value = [T; N];
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "a sequence of {N} elements")
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
            let mut out = [T::default(); N];
            for (i, slot) in out.iter_mut().enumerate() {
                *slot = seq
                    .next_element()?
                    .ok_or_else(|| A::Error::invalid_length(i, &self))?;
            }
            if seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                return Err(A::Error::invalid_length(N + 1, &self));
            }
            Ok(out)
        }
    }
    deserializer.deserialize_tuple(N, Elements::<T, N>(PhantomData))
}

/// One row of a square matrix, for [`matrix`].
#[derive(Clone, Copy)]
struct Row<const N: usize>([f64; N]);

impl<const N: usize> Default for Row<N> {
    fn default() -> Self {
        Row([0.0; N])
    }
}

impl<const N: usize> Serialize for Row<N> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serialize(&self.0, serializer)
    }
}

impl<'de, const N: usize> Deserialize<'de> for Row<N> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserialize(deserializer).map(Row)
    }
}

/// `[[f64; N]; N]` (row-major) as a sequence of `N` rows of `N` numbers.
pub mod matrix {
    use super::{Deserializer, Row, Serializer};

    /// Serialises the rows.
    pub fn serialize<S: Serializer, const N: usize>(
        rows: &[[f64; N]; N],
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        super::serialize(&rows.map(Row), serializer)
    }

    /// Deserialises exactly `N` rows of `N` numbers.
    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(
        deserializer: D,
    ) -> Result<[[f64; N]; N], D::Error> {
        super::deserialize::<D, Row<N>, N>(deserializer).map(|rows| rows.map(|r| r.0))
    }
}
