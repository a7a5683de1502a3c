//! The scenario file's shape as serde-derived raw structs: every key of docs/scenario.md, the
//! required ones as plain fields and the optional ones as `Option`s, no other key allowed
//! (`deny_unknown_fields`). Deserializing checks the shape only: which keys, and the type of
//! each value. The values themselves are checked by the separate pass in `validate.rs`.
//!
//! Each struct declares its keys in docs/scenario.md's order, which is the order of the list an
//! unknown key's message gives (`expected one of: mass, length, inertia, com`).
//!
//! The leaf types word their own errors: [`Number`] (`must be a number, got a string`, `must be
//! finite`), [`Count`] (`must be an integer, got …`), [`Vector`] (`must be a pair [x, y], got 3
//! values`, `must be a vector [x, y, z], …`, `must be a quaternion [w, x, y, z], …`) and [`List`]
//! (`must be an array of numbers, got …`).
//!
//! The structs of the planar file are here; a URDF scenario's own tables (docs/scenario.md
//! "URDF scenarios") are in `spatial.rs` and share [`RawTarget`], [`RawPlan`] and [`RawOptimal`].

use std::fmt;
use std::marker::PhantomData;

use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use toml::{Table, Value};

use super::plural;
use crate::error::Result;

/// The tables a planar scenario requires. An absent one reads as an empty table, so the error
/// names its first required key (`plan.horizon is missing`) as it does for a present, empty
/// table.
const REQUIRED_TABLES: &[&str] = &["base", "target", "plan"];

/// Deserializes the (overridden) value tree into its raw structs; the error names the dotted key
/// of the offending value.
pub(super) fn read(root: &Table) -> Result<RawScenario> {
    read_with(root, REQUIRED_TABLES)
}

/// Deserializes `T` from the value tree, with each table of `required` that is absent read as
/// an empty table.
pub(super) fn read_with<T: serde::de::DeserializeOwned>(
    root: &Table,
    required: &[&str],
) -> Result<T> {
    if required.iter().all(|key| root.contains_key(*key)) {
        return super::de::from_table(root);
    }
    let mut filled = root.clone();
    for key in required {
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
    pub target: RawTarget<Pair, Number>,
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

/// `[target]`: points `P` ([`Pair`] planar, [`Triple`] spatial) and a tumble rate `R` (a
/// [`Number`] planar, a [`Triple`] spatial).
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    bound(deserialize = "P: Deserialize<'de> + Element, R: Deserialize<'de>")
)]
pub(super) struct RawTarget<P, R> {
    pub center: P,
    pub tumble_rate: Option<R>,
    pub grapple: List<P>,
    pub capture_velocity: Option<List<P>>,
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

/// `[optimal]`, all absent when the table is. A URDF scenario's (`spatial.rs`) has these keys and
/// `use_urdf_limits`, which a planar scenario refuses before it is read (`super::planar`).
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

/// `N` finite numbers: a point `[x, y]` ([`Pair`]), a vector `[x, y, z]` ([`Triple`]) or a
/// quaternion `[w, x, y, z]` ([`Quaternion`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct Vector<const N: usize>(pub [f64; N]);

/// A point `[x, y]` of a planar scenario.
pub(super) type Pair = Vector<2>;
/// A vector `[x, y, z]` of a URDF scenario.
pub(super) type Triple = Vector<3>;
/// A quaternion `[w, x, y, z]` of a URDF scenario.
pub(super) type Quaternion = Vector<4>;

/// What a [`Vector`] of `n` numbers is called in messages, alone and as a list's element.
const fn vector_words(n: usize) -> (&'static str, &'static str) {
    match n {
        2 => ("a pair [x, y]", "an array of pairs [[x, y], …]"),
        3 => ("a vector [x, y, z]", "an array of vectors [[x, y, z], …]"),
        4 => ("a quaternion [w, x, y, z]", "an array of quaternions [[w, x, y, z], …]"),
        _ => ("an array of numbers", "an array of arrays of numbers"),
    }
}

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

impl<const N: usize> Element for Vector<N> {
    const LIST: &'static str = vector_words(N).1;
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

impl<'de, const N: usize> Deserialize<'de> for Vector<N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Vector<N>, D::Error> {
        struct VectorVisitor<const N: usize>;
        impl<'de, const N: usize> Visitor<'de> for VectorVisitor<N> {
            type Value = Vector<N>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(vector_words(N).0)
            }
            /// The length is checked before the elements when the array's length is known.
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Vector<N>, A::Error> {
                let wrong_length = |n: usize| {
                    let what = vector_words(N).0;
                    de::Error::custom(format!("must be {what}, got {}", plural(n, "value")))
                };
                if let Some(n) = seq.size_hint().filter(|&n| n != N) {
                    return Err(wrong_length(n));
                }
                let mut xs = Vec::with_capacity(N);
                while let Some(Number(x)) = seq.next_element()? {
                    xs.push(x);
                }
                let n = xs.len();
                xs.try_into().map(Vector).map_err(|_| wrong_length(n))
            }
        }
        d.deserialize_seq(VectorVisitor::<N>)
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
