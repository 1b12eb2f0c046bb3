//! Deterministic shards: a fixed split of a study's items (Monte-Carlo runs,
//! the torques of a sweep, ...) over `count` processes, so that a cluster
//! (Slurm job arrays, Dask, Ray) computes the parts and a merge combines them
//! into exactly what one process computes.
//!
//! Shard `index` of `count` owns the items `i` with `i mod count = index`:
//! strided, not in blocks, so that items whose cost grows along the list
//! (torques, designs) spread evenly. An item's result depends on the item
//! alone (its seed is drawn from the item's index, never from the shard's),
//! so the merged result is the same, bit for bit, whatever `count` is.

use crate::error::{Error, Result};

/// Part `index` of `count` (`index` from 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Shard {
    /// Which part, from 0.
    pub index: usize,
    /// How many parts.
    pub count: usize,
}

impl Shard {
    /// The whole work in one part.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Part `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> Result<Shard> {
        if count == 0 {
            return Err(Error::InvalidOption {
                field: "shard",
                value: 0.0,
                requirement: "the number of shards must be at least 1",
            });
        }
        if index >= count {
            return Err(Error::InvalidOption {
                field: "shard",
                value: index as f64,
                requirement: "the shard index must lie in 0..N-1 (shards are counted from 0)",
            });
        }
        Ok(Shard { index, count })
    }

    /// Parse `I/N` (as `--shard` spells it).
    pub fn parse(text: &str) -> std::result::Result<Shard, String> {
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| format!("'{text}' is not I/N (e.g. 3/64, I counted from 0)"))?;
        let num = |s: &str| {
            s.trim()
                .parse::<usize>()
                .map_err(|_| format!("'{text}': '{s}' is not a whole number"))
        };
        let (i, n) = (num(i)?, num(n)?);
        Shard::new(i, n).map_err(|_| match n {
            0 => format!("'{text}': the number of shards must be at least 1"),
            _ => format!(
                "'{text}': the index must lie in 0..{} (counted from 0)",
                n - 1
            ),
        })
    }

    /// Whether item `item` is this shard's.
    pub fn owns(&self, item: usize) -> bool {
        item % self.count == self.index
    }

    /// This shard's items of `0..items`, ascending.
    pub fn items(&self, items: usize) -> impl Iterator<Item = usize> {
        (self.index..items).step_by(self.count)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// One item of a study with its index, as a shard computes it and a merge
/// collects it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Item<T> {
    /// The item's index in the whole study.
    pub index: usize,
    /// Its result.
    pub value: T,
}

/// The values of `items`, which must hold each of `0..count` once (in any
/// order), in index order; `what` names the items in the error.
pub fn in_order<T>(count: usize, mut items: Vec<Item<T>>, what: &str) -> Result<Vec<T>> {
    check_complete(count, items.iter().map(|i| i.index))
        .map_err(|why| Error::Incomplete(format!("{what}: {why}")))?;
    items.sort_by_key(|i| i.index);
    Ok(items.into_iter().map(|i| i.value).collect())
}

/// Check that `parts` (each the item indices of one part) hold every item of
/// `0..items` exactly once; names the first item missing or repeated.
pub fn check_complete(
    items: usize,
    parts: impl IntoIterator<Item = usize>,
) -> std::result::Result<(), String> {
    let mut seen = vec![false; items];
    for i in parts {
        match seen.get_mut(i) {
            None => return Err(format!("item {i} is outside the study's {items} items")),
            Some(true) => return Err(format!("item {i} is in two parts")),
            Some(s) => *s = true,
        }
    }
    match seen.iter().position(|s| !s) {
        Some(i) => Err(format!("item {i} of {items} is in no part")),
        None => Ok(()),
    }
}

/// serde of numbers as base64 of their little-endian bits: exact (NaN and
/// -0 included) and one string per list, which JSON readers in any language
/// (Python's among them) handle far faster than a list of numbers. For
/// `#[serde(with = "...")]` on `Vec<f64>` ([`packed::values`]) and
/// `Vec<[f64; 2]>` ([`packed::pairs`]).
#[cfg(feature = "serde")]
pub mod packed {
    use base64::engine::general_purpose::STANDARD;
    use base64::Engine;
    use serde::{Deserialize, Deserializer, Serializer};

    fn encode(values: impl Iterator<Item = f64>) -> String {
        let bytes: Vec<u8> = values.flat_map(f64::to_le_bytes).collect();
        STANDARD.encode(bytes)
    }

    fn decode<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let text = String::deserialize(d)?;
        let bytes = STANDARD
            .decode(text.as_bytes())
            .map_err(|e| serde::de::Error::custom(format!("packed numbers: {e}")))?;
        if bytes.len() % 8 != 0 {
            return Err(serde::de::Error::custom(
                "packed numbers: a length that is not a whole number of f64",
            ));
        }
        Ok(bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect())
    }

    /// `Vec<f64>`.
    pub mod values {
        use super::*;

        /// Serialize.
        pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
            s.serialize_str(&encode(v.iter().copied()))
        }

        /// Deserialize.
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
            decode(d)
        }
    }

    /// `Vec<[f64; 2]>`.
    pub mod pairs {
        use super::*;

        /// Serialize.
        pub fn serialize<S: Serializer>(v: &[[f64; 2]], s: S) -> Result<S::Ok, S::Error> {
            s.serialize_str(&encode(v.iter().flatten().copied()))
        }

        /// Deserialize.
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<[f64; 2]>, D::Error> {
            let flat = decode(d)?;
            if flat.len() % 2 != 0 {
                return Err(serde::de::Error::custom(
                    "packed pairs: an odd count of numbers",
                ));
            }
            Ok(flat.chunks_exact(2).map(|c| [c[0], c[1]]).collect())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shards_split_the_items_once_each_whatever_their_number() {
        for items in [0, 1, 7, 50, 64, 100] {
            for count in [1, 2, 3, 8, 64, 101] {
                let all = (0..count).flat_map(|i| Shard::new(i, count).unwrap().items(items));
                check_complete(items, all).unwrap();
                for i in 0..count {
                    let s = Shard::new(i, count).unwrap();
                    assert!(s.items(items).all(|k| s.owns(k)));
                    // Balanced: sizes differ by at most one.
                    let n = s.items(items).count();
                    assert!(n == items / count || n == items / count + 1);
                }
            }
        }
    }

    #[test]
    fn i_of_n_is_parsed_and_bad_text_is_named() {
        assert_eq!(
            Shard::parse("3/64"),
            Ok(Shard {
                index: 3,
                count: 64
            })
        );
        assert_eq!(Shard::parse(" 0 / 1 "), Ok(Shard::WHOLE));
        for (bad, says) in [
            ("3", "not I/N"),
            ("a/4", "'a' is not a whole number"),
            ("-1/4", "'-1' is not a whole number"),
            ("4/4", "0..3"),
            ("0/0", "at least 1"),
        ] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[cfg(feature = "serde")]
    #[test]
    fn packed_numbers_read_back_with_every_bit() {
        #[derive(serde::Serialize, serde::Deserialize)]
        struct P {
            #[serde(with = "packed::values")]
            v: Vec<f64>,
            #[serde(with = "packed::pairs")]
            p: Vec<[f64; 2]>,
        }
        let v = vec![0.1 + 0.2, -0.0, f64::NAN, f64::INFINITY, 5e-324, -1.0 / 3.0];
        let p = vec![[1.0, f64::NAN], [f64::MIN_POSITIVE, -2.5]];
        let text = serde_json::to_string(&P {
            v: v.clone(),
            p: p.clone(),
        })
        .unwrap();
        let back: P = serde_json::from_str(&text).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back.v), bits(&v));
        assert_eq!(bits(back.p.as_flattened()), bits(p.as_flattened()));
        assert!(serde_json::from_str::<P>(r#"{"v": "AAAA", "p": ""}"#).is_err());
    }

    #[test]
    fn a_missing_or_repeated_item_is_named() {
        assert_eq!(
            check_complete(4, [0, 1, 3]),
            Err("item 2 of 4 is in no part".into())
        );
        assert_eq!(
            check_complete(4, [0, 1, 1, 2, 3]),
            Err("item 1 is in two parts".into())
        );
        assert_eq!(
            check_complete(2, [0, 1, 2]),
            Err("item 2 is outside the study's 2 items".into())
        );
    }
}
