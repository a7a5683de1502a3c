//! A serde [`Deserializer`] over the (overridden) TOML value tree. It knows the dotted key of
//! every value it hands out (`arms.1.links.2.mass`, `target.grapple.0.1`, the way `--set`
//! spells them), and it keeps serde's error kinds apart (unknown key, missing key, wrong type,
//! a message of the value's own type), so that each error reads as the message docs/scenario.md
//! lists: `plan.foo is not a known key (expected one of: …)`, `base.mass is missing`,
//! `plan.horizon must be a number, got a string`.
//!
//! An error takes the key and the TOML type of the innermost value whose deserialization raised
//! it; the containers it passes through on the way out leave it as it is.
//!
//! A table read as a struct hands out its unknown keys first, then its known keys in the order
//! the struct declares them, which is docs/scenario.md's order (at the top level `name`,
//! `description`, `base`, `arms`, `target`, `plan`, `optimal`). So the first shape error found
//! is the first in that order, not in the table's alphabetical key order.

use std::fmt;

use serde::de::value::BorrowedStrDeserializer;
use serde::de::{self, DeserializeOwned, DeserializeSeed, Expected, MapAccess, SeqAccess};
use serde::de::{Unexpected, Visitor};
use toml::{Table, Value};

use super::overrides::{is_float_beyond_64_bits, is_integer_beyond_64_bits, type_name};
use crate::error::Error;

/// Deserializes `T` from the root table; every error names its dotted key.
pub(super) fn from_table<T: DeserializeOwned>(root: &Table) -> Result<T, Error> {
    T::deserialize(RootDe { table: root }).map_err(|e| e.at("", "a table").into_error())
}

/// What went wrong, before the key is known.
#[derive(Debug)]
enum Kind {
    /// the message after the key, written by the value's own type (`must be finite`)
    Message(String),
    /// a value of the wrong TOML type; `expected` as the visitor words it (`a number`)
    Type { expected: String },
    /// a required key of the table is absent
    Missing(&'static str),
    /// a key the table does not have, and the keys it has (in declaration order)
    Unknown { field: String, expected: &'static [&'static str] },
}

/// A deserialization error: its kind and, once known, the dotted key of the value that raised
/// it with that value's TOML type.
#[derive(Debug)]
pub(super) struct DeError {
    kind: Kind,
    at: Option<(String, &'static str)>,
}

impl DeError {
    fn new(kind: Kind) -> DeError {
        DeError { kind, at: None }
    }

    /// Locates the error at `key` (a value of TOML type `actual`) unless a value inside it
    /// already did.
    fn at(mut self, key: &str, actual: &'static str) -> DeError {
        if self.at.is_none() {
            self.at = Some((key.to_string(), actual));
        }
        self
    }

    /// The library error, in the words of docs/scenario.md.
    fn into_error(self) -> Error {
        let (key, actual) = self.at.unwrap_or_default();
        match self.kind {
            Kind::Message(message) => Error::invalid(key, message),
            Kind::Type { expected } => {
                Error::invalid(key, format!("must be {expected}, got {actual}"))
            }
            Kind::Missing(field) => Error::invalid(join(&key, field), "is missing"),
            Kind::Unknown { field, expected } => Error::invalid(
                join(&key, &field),
                format!("is not a known key (expected one of: {})", expected.join(", ")),
            ),
        }
    }
}

impl fmt::Display for DeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.kind {
            Kind::Message(message) => f.write_str(message),
            Kind::Type { expected } => write!(f, "must be {expected}"),
            Kind::Missing(field) => write!(f, "{field} is missing"),
            Kind::Unknown { field, .. } => write!(f, "{field} is not a known key"),
        }
    }
}

impl std::error::Error for DeError {}

impl de::Error for DeError {
    fn custom<T: fmt::Display>(message: T) -> DeError {
        DeError::new(Kind::Message(message.to_string()))
    }

    /// The TOML type actually found is filled in where the error is located, so `unexpected`
    /// (serde's wording of it) is not used.
    fn invalid_type(_unexpected: Unexpected, expected: &dyn Expected) -> DeError {
        DeError::new(Kind::Type { expected: expected.to_string() })
    }

    fn missing_field(field: &'static str) -> DeError {
        DeError::new(Kind::Missing(field))
    }

    fn unknown_field(field: &str, expected: &'static [&'static str]) -> DeError {
        DeError::new(Kind::Unknown { field: field.to_string(), expected })
    }
}

/// The root table (key "").
struct RootDe<'de> {
    table: &'de Table,
}

impl<'de> de::Deserializer<'de> for RootDe<'de> {
    type Error = DeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        visitor.visit_map(MapDe::new(self.table, "", &[]))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        visitor.visit_map(MapDe::new(self.table, "", fields))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
        ignored_any
    }
}

/// One value of the tree and its dotted key.
struct ValueDe<'de> {
    value: &'de Value,
    key: String,
}

impl ValueDe<'_> {
    fn locate<T>(&self, result: Result<T, DeError>) -> Result<T, DeError> {
        result.map_err(|mut e| {
            // a `--set` number too large for TOML arrives as a bare string: say so
            let overflow = match (&e.kind, self.value, &e.at) {
                (Kind::Type { expected }, Value::String(s), None) => {
                    let why = if is_integer_beyond_64_bits(s) {
                        Some("an integer beyond 64 bits")
                    } else if is_float_beyond_64_bits(s) {
                        Some("a number beyond the range of a 64-bit float")
                    } else {
                        None
                    };
                    why.map(|why| format!("must be {expected}, got {}: {why}", s.trim()))
                }
                _ => None,
            };
            if let Some(message) = overflow {
                e.kind = Kind::Message(message);
            }
            e.at(&self.key, type_name(self.value))
        })
    }
}

impl<'de> de::Deserializer<'de> for ValueDe<'de> {
    type Error = DeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let result = match self.value {
            Value::String(s) => visitor.visit_borrowed_str(s),
            Value::Integer(i) => visitor.visit_i64(*i),
            Value::Float(x) => visitor.visit_f64(*x),
            Value::Boolean(b) => visitor.visit_bool(*b),
            // no scenario key holds a date-time, so every visitor refuses one
            Value::Datetime(_) => {
                Err(de::Error::invalid_type(Unexpected::Other("a date-time"), &visitor))
            }
            Value::Array(items) => {
                visitor.visit_seq(SeqDe { items: items.iter().enumerate(), key: &self.key })
            }
            Value::Table(table) => visitor.visit_map(MapDe::new(table, &self.key, &[])),
        };
        self.locate(result)
    }

    /// A present key holds `Some`; an absent one never reaches the deserializer.
    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        visitor.visit_some(self)
    }

    /// A struct is a TOML table, its entries in the struct's order; anything else is refused
    /// here, before the struct's visitor.
    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        match self.value {
            Value::Table(table) => {
                let result = visitor.visit_map(MapDe::new(table, &self.key, fields));
                self.locate(result)
            }
            _ => self.locate(Err(DeError::new(Kind::Type { expected: "a table".to_string() }))),
        }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, DeError> {
        visitor.visit_newtype_struct(self)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        unit unit_struct seq tuple tuple_struct map enum identifier ignored_any
    }
}

/// The entries of a TOML array; element i of `key` is `key.i`.
struct SeqDe<'a, 'de> {
    items: std::iter::Enumerate<std::slice::Iter<'de, Value>>,
    key: &'a str,
}

impl<'de> SeqAccess<'de> for SeqDe<'_, 'de> {
    type Error = DeError;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, DeError> {
        let Some((i, value)) = self.items.next() else {
            return Ok(None);
        };
        let key = join(self.key, &i.to_string());
        seed.deserialize(ValueDe { value, key }).map(Some)
    }

    /// Exact, so a fixed-length value (a pair) can check its length before its elements.
    fn size_hint(&self) -> Option<usize> {
        Some(self.items.len())
    }
}

/// The entries of a TOML table; entry `name` of `key` is `key.name`.
struct MapDe<'a, 'de> {
    entries: std::vec::IntoIter<(&'de String, &'de Value)>,
    /// the entry whose key was handed out last, until its value is asked for
    current: Option<(&'de String, &'de Value)>,
    key: &'a str,
}

impl<'a, 'de> MapDe<'a, 'de> {
    /// The entries of `table`: the keys not in `fields` first (in the table's order), then those
    /// in `fields`, in that order.
    fn new(table: &'de Table, key: &'a str, fields: &[&str]) -> MapDe<'a, 'de> {
        let known = |name: &str| fields.iter().position(|f| *f == name);
        let mut entries: Vec<(&'de String, &'de Value)> = table.iter().collect();
        // stable: unknown keys (None sorts first) keep the table's order
        entries.sort_by_key(|(name, _)| known(name));
        MapDe { entries: entries.into_iter(), current: None, key }
    }
}

impl<'de> MapAccess<'de> for MapDe<'_, 'de> {
    type Error = DeError;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, DeError> {
        let Some((name, value)) = self.entries.next() else {
            return Ok(None);
        };
        self.current = Some((name, value));
        seed.deserialize(BorrowedStrDeserializer::new(name)).map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, DeError> {
        let Some((name, value)) = self.current.take() else {
            return Err(de::Error::custom("a table value was read before its key"));
        };
        let key = join(self.key, name);
        seed.deserialize(ValueDe { value, key })
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.entries.len())
    }
}

/// `prefix.segment`, or `segment` at the root.
fn join(prefix: &str, segment: &str) -> String {
    if prefix.is_empty() { segment.to_string() } else { format!("{prefix}.{segment}") }
}
