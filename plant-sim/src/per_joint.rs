//! Per-joint arrays `[T; N]` in scenario files: serde implements
//! `Deserialize` for arrays of each length up to 32 separately, not for a
//! generic `N`, so the generic sections read them with these functions
//! (`#[serde(deserialize_with = ...)]`). A wrong length is an error naming
//! both lengths; [`crate::scenario::Document::check_arrays`] reports it
//! earlier, at the key's line.

use serde::{Deserialize, Deserializer};

/// `[T; N]` from a sequence of exactly `N` elements.
pub fn array<'de, D, T, const N: usize>(d: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    let v = Vec::<T>::deserialize(d)?;
    let found = v.len();
    v.try_into().map_err(|_| {
        serde::de::Error::custom(format!(
            "has {found} elements: must have {N} (one per joint)"
        ))
    })
}

/// `Some([T; N])` from a sequence of exactly `N` elements (for an optional
/// key with `#[serde(default)]`).
pub fn option_array<'de, D, T, const N: usize>(d: D) -> Result<Option<[T; N]>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    array(d).map(Some)
}

/// `[0.0; N]`, the default of a per-joint key (serde's container
/// `default` does not support const generics, so each key names this).
pub fn zeros<const N: usize>() -> [f64; N] {
    [0.0; N]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Deserialize)]
    struct Three {
        #[serde(deserialize_with = "array")]
        x: [f64; 3],
    }

    #[test]
    fn reads_exactly_n_elements_and_names_both_lengths_otherwise() {
        let t: Three = toml::from_str("x = [1.0, 2.0, 3.0]").unwrap();
        assert_eq!(t.x, [1.0, 2.0, 3.0]);
        let e = toml::from_str::<Three>("x = [1.0, 2.0]").unwrap_err();
        assert!(e.to_string().contains("has 2 elements: must have 3"), "{e}");
    }
}
