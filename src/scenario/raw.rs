//! The scenario file's shape as serde-derived raw structs: every key of docs/scenario.md, the
//! required ones as plain fields and the optional ones as `Option`s, no other key allowed
//! (`deny_unknown_fields`). Deserializing checks the shape only: which keys, and the type of
//! each value. The values themselves are checked by the separate pass in `validate.rs`.
//!
//! Each struct declares its keys in docs/scenario.md's order, which is the order of the list an
//! unknown key's message gives (`expected one of: mass, length, inertia, com`).
//!
//! The leaf types word their own errors: [`Number`] (`must be a number, got a string`, `must be
//! finite`), [`Count`] (`must be an integer, got …`), [`Pair`] (`must be a pair [x, y], got 3
//! values`) and [`List`] (`must be an array of numbers, got …`).

use std::fmt;
use std::marker::PhantomData;

use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use toml::{Table, Value};

use super::plural;
use crate::error::Result;

/// The tables a scenario requires. An absent one reads as an empty table, so the error names
/// its first required key (`plan.horizon is missing`) as it does for a present, empty table.
const REQUIRED_TABLES: &[&str] = &["base", "target", "plan"];

/// Deserializes the (overridden) value tree into its raw structs; the error names the dotted key
/// of the offending value.
pub(super) fn read(root: &Table) -> Result<RawScenario> {
    if REQUIRED_TABLES.iter().all(|key| root.contains_key(*key)) {
        return super::de::from_table(root);
    }
    let mut filled = root.clone();
    for key in REQUIRED_TABLES {
        filled.entry(key.to_string()).or_insert_with(|| Value::Table(Table::new()));
    }
    super::de::from_table(&filled)
}

/// The top level of the file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawScenario {
    pub name: Option<String>,
    pub description: Option<String>,
    pub base: RawBase,
    pub arms: List<RawArm>,
    pub target: RawTarget,
    pub plan: RawPlan,
    #[serde(default)]
    pub optimal: RawOptimal,
}

/// `[base]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBase {
    pub mass: Number,
    pub inertia: Number,
    pub position: Option<Pair>,
    pub attitude_deg: Option<Number>,
}

/// One `[[arms]]` entry.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawArm {
    pub name: Option<String>,
    pub mount: Pair,
    pub mount_angle_deg: Option<Number>,
    pub joint_angles_deg: List<Number>,
    pub joint_limits_deg: Option<List<Pair>>,
    pub links: List<RawLink>,
}

/// One entry of `arms.k.links`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLink {
    pub mass: Number,
    pub length: Number,
    pub inertia: Number,
    pub com: Option<Number>,
}

/// `[target]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTarget {
    pub center: Pair,
    pub tumble_rate: Option<Number>,
    pub grapple: List<Pair>,
    pub capture_velocity: Option<List<Pair>>,
}

/// `[plan]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPlan {
    pub horizon: Number,
    pub samples: Option<Count>,
    pub zeta: Option<List<Number>>,
    pub feedback_gain: Option<Number>,
    pub jacobian_threshold: Option<Number>,
    pub dependent_threshold: Option<Number>,
    pub zeta_law_threshold: Option<Number>,
}

/// `[optimal]`, all absent when the table is.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawOptimal {
    pub smoothing: Option<Number>,
    pub zeta_bound: Option<Number>,
    pub joint_rate_limit: Option<Number>,
    pub intervals: Option<Count>,
    pub degree: Option<Count>,
    pub max_iterations: Option<Count>,
    pub tolerance: Option<Number>,
}

/// A finite number. A TOML integer is read as the float it names (`mass = 500`).
#[derive(Debug, Clone, Copy)]
pub(super) struct Number(pub f64);

/// A number meant as an integer, and its text for messages: a TOML integer, or a finite float
/// (`samples = 3001.0`; validation refuses a fractional one).
#[derive(Debug)]
pub(super) struct Count {
    pub value: f64,
    pub shown: String,
}

/// A point `[x, y]` of two finite numbers.
#[derive(Debug, Clone, Copy)]
pub(super) struct Pair(pub [f64; 2]);

/// A TOML array of `T`s.
#[derive(Debug)]
pub(super) struct List<T>(pub Vec<T>);

/// A type that can be the element of a [`List`].
pub(super) trait Element {
    /// The list's type in messages (`an array of numbers`).
    const LIST: &'static str;
}

impl Element for Number {
    const LIST: &'static str = "an array of numbers";
}

impl Element for Pair {
    const LIST: &'static str = "an array of pairs [[x, y], …]";
}

impl Element for RawArm {
    const LIST: &'static str = "an array of tables ([[arms]])";
}

impl Element for RawLink {
    const LIST: &'static str = "an array of tables ({ mass, length, inertia })";
}

/// A float that is not NaN or an infinity.
fn finite<E: de::Error>(x: f64) -> std::result::Result<f64, E> {
    if x.is_finite() { Ok(x) } else { Err(E::custom("must be finite")) }
}

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Number, D::Error> {
        struct NumberVisitor;
        impl Visitor<'_> for NumberVisitor {
            type Value = Number;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_i64<E: de::Error>(self, i: i64) -> std::result::Result<Number, E> {
                Ok(Number(i as f64))
            }
            fn visit_f64<E: de::Error>(self, x: f64) -> std::result::Result<Number, E> {
                finite(x).map(Number)
            }
        }
        d.deserialize_f64(NumberVisitor)
    }
}

impl<'de> Deserialize<'de> for Count {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Count, D::Error> {
        struct CountVisitor;
        impl Visitor<'_> for CountVisitor {
            type Value = Count;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an integer")
            }
            fn visit_i64<E: de::Error>(self, i: i64) -> std::result::Result<Count, E> {
                Ok(Count { value: i as f64, shown: i.to_string() })
            }
            fn visit_f64<E: de::Error>(self, x: f64) -> std::result::Result<Count, E> {
                Ok(Count { value: finite(x)?, shown: x.to_string() })
            }
        }
        d.deserialize_i64(CountVisitor)
    }
}

impl<'de> Deserialize<'de> for Pair {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Pair, D::Error> {
        struct PairVisitor;
        impl<'de> Visitor<'de> for PairVisitor {
            type Value = Pair;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a pair [x, y]")
            }
            /// The length is checked before the elements when the array's length is known.
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Pair, A::Error> {
                let not_a_pair = |n: usize| {
                    de::Error::custom(format!("must be a pair [x, y], got {}", plural(n, "value")))
                };
                if let Some(n) = seq.size_hint().filter(|&n| n != 2) {
                    return Err(not_a_pair(n));
                }
                let mut xs = Vec::with_capacity(2);
                while let Some(Number(x)) = seq.next_element()? {
                    xs.push(x);
                }
                match xs.as_slice() {
                    &[x, y] => Ok(Pair([x, y])),
                    other => Err(not_a_pair(other.len())),
                }
            }
        }
        d.deserialize_seq(PairVisitor)
    }
}

impl<'de, T: Deserialize<'de> + Element> Deserialize<'de> for List<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<List<T>, D::Error> {
        struct ListVisitor<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de> + Element> Visitor<'de> for ListVisitor<T> {
            type Value = List<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(T::LIST)
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<List<T>, A::Error> {
                let mut items = Vec::with_capacity(seq.size_hint().unwrap_or(0));
                while let Some(item) = seq.next_element()? {
                    items.push(item);
                }
                Ok(List(items))
            }
        }
        d.deserialize_seq(ListVisitor(PhantomData))
    }
}
