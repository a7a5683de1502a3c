//! `--set KEY=VALUE`: parsing one override and applying it to the raw TOML value tree, before
//! deserialization and validation (docs/scenario.md "`--set KEY=VALUE`").

use toml::{Table, Value};

use super::Override;
use crate::error::{Error, Result};

/// Splits `KEY=VALUE` at the first `=`; the key is trimmed, the value kept as written.
pub(super) fn parse(text: &str) -> Result<Override> {
    let Some((key, value)) = text.split_once('=') else {
        return Err(Error::Argument(format!(
            "--set {text:?}: expected KEY=VALUE (e.g. plan.horizon=25)"
        )));
    };
    let key = key.trim();
    check_key(key)?;
    Ok(Override { key: key.to_string(), value: value.to_string() })
}

/// A key must be non-empty and made of non-empty dot-separated segments.
fn check_key(key: &str) -> Result<()> {
    if key.is_empty() {
        return Err(Error::Argument(
            "--set: empty KEY in KEY=VALUE (e.g. plan.horizon=25)".to_string(),
        ));
    }
    if key.split('.').any(|segment| segment.trim().is_empty()) {
        return Err(Error::Argument(format!(
            "--set {key}: KEY has an empty segment (use e.g. arms.0.links.2.mass)"
        )));
    }
    Ok(())
}

/// Reads VALUE as a TOML value (`25`, `[-100, 60, 100]`, `"x"`, `inf`); anything that does not
/// parse as exactly one TOML value is taken as a bare string.
pub(super) fn parse_value(text: &str) -> Value {
    let document = format!("v = {text}");
    if let Ok(mut table) = document.parse::<Table>()
        && table.len() == 1
        && let Some(value) = table.remove("v")
    {
        return value;
    }
    Value::String(text.to_string())
}

/// The text a `--set` VALUE gives a string key: a TOML string's contents (`"left arm"` is
/// `left arm`), or the value as written.
pub(crate) fn string_value(text: &str) -> String {
    match parse_value(text) {
        Value::String(s) => s,
        _ => text.to_string(),
    }
}

/// A number as a `--set` VALUE reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Number {
    /// a TOML integer (`20`, `-5`, `1_000`, `0x10`)
    Integer(i64),
    /// a TOML float (`0.5`, `1e-6`, `inf`, `nan`)
    Float(f64),
}

/// `text` read as [`parse_value`] reads a `--set` VALUE, when that gives a number; `None` for
/// anything else (a bare string, an array, a boolean, …). `rpl sweep` reads the START, STOP
/// and STEP of a `--vary` range with it, so a range's numbers are read like `--set` values.
pub(crate) fn parse_number(text: &str) -> Option<Number> {
    match parse_value(text) {
        Value::Integer(i) => Some(Number::Integer(i)),
        Value::Float(x) => Some(Number::Float(x)),
        _ => None,
    }
}

/// Whether `text` is spelled as a TOML integer (an optional sign, then digits without a leading
/// zero) too large for 64 bits: TOML cannot read it, so a `--set` VALUE takes it as a string.
pub(crate) fn is_integer_beyond_64_bits(text: &str) -> bool {
    let text = text.trim();
    let digits = text.strip_prefix(['+', '-']).unwrap_or(text);
    !digits.is_empty()
        && digits.chars().all(|c| c.is_ascii_digit())
        && !(digits.len() > 1 && digits.starts_with('0'))
        && text.parse::<i64>().is_err()
}

/// Whether `text` is spelled as a finite TOML float (digits, sign, `.`, exponent, `_`) too large
/// for a 64-bit float (beyond ±1.8e308, `1e400`): TOML cannot read it, so a `--set` VALUE takes
/// it as a string, and Rust's own parsing would make it inf.
pub fn is_float_beyond_64_bits(text: &str) -> bool {
    let text = text.trim();
    text.chars().all(|c| c.is_ascii_digit() || "+-._eE".contains(c))
        && text.replace('_', "").parse::<f64>().is_ok_and(f64::is_infinite)
}

/// A short description of a TOML value's type, for messages (`a string`, `an array`, …).
pub(super) fn type_name(value: &Value) -> &'static str {
    match value {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date-time",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

/// Applies one override to the value tree. The path walks table keys and 0-based array indices;
/// a missing table on the path is created, an index into a key that does not exist or past the
/// end of an array is an [`Error::Invalid`] naming the override's key.
pub(super) fn apply(root: &mut Table, ov: &Override) -> Result<()> {
    let key = ov.key.trim();
    check_key(key)?;
    let segments: Vec<&str> = key.split('.').map(str::trim).collect();
    let Some((last, path)) = segments.split_last() else {
        return Err(Error::Argument("--set: empty KEY".to_string()));
    };
    let value = parse_value(&ov.value);

    // `node` is the container reached so far; `walked` is its dotted key.
    let mut node = Node::Table(root);
    let mut walked = String::new();
    for (i, segment) in path.iter().enumerate() {
        node = node.child(segment, segments[i + 1], key, &walked)?;
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(segment);
    }
    node.set(last, value, key, &walked)
}

/// A container on the override path.
enum Node<'a> {
    Table(&'a mut Table),
    Array(&'a mut Vec<Value>),
}

impl<'a> Node<'a> {
    /// Steps into `segment`, creating a missing table; a missing key followed by an index
    /// (`after`) is refused, as only an array that exists can be indexed.
    fn child(self, segment: &str, after: &str, key: &str, walked: &str) -> Result<Node<'a>> {
        let next: &'a mut Value = match self {
            Node::Table(table) => {
                if !table.contains_key(segment) && as_index(after).is_some() {
                    let missing = join(walked, segment);
                    return Err(Error::invalid(
                        key,
                        format!(
                            "cannot be set: {missing} does not exist, and only an existing array \
                             can be indexed (set the whole array: --set '{missing}=[…]')"
                        ),
                    ));
                }
                table.entry(segment.to_string()).or_insert_with(|| Value::Table(Table::new()))
            }
            Node::Array(array) => {
                let index = index(segment, key, walked)?;
                let len = array.len();
                array.get_mut(index).ok_or_else(|| past_end(key, index, len))?
            }
        };
        match next {
            Value::Table(table) => Ok(Node::Table(table)),
            Value::Array(array) => Ok(Node::Array(array)),
            other => Err(Error::invalid(
                key,
                format!(
                    "cannot be set: {} is {}, not a table or an array",
                    join(walked, segment),
                    type_name(other)
                ),
            )),
        }
    }

    /// Sets `segment` of this container to `value`.
    fn set(self, segment: &str, value: Value, key: &str, walked: &str) -> Result<()> {
        match self {
            Node::Table(table) => {
                table.insert(segment.to_string(), value);
                Ok(())
            }
            Node::Array(array) => {
                let index = index(segment, key, walked)?;
                let len = array.len();
                let slot = array.get_mut(index).ok_or_else(|| past_end(key, index, len))?;
                *slot = value;
                Ok(())
            }
        }
    }
}

/// A segment read as a 0-based array index (`1`, and `01` too).
fn as_index(segment: &str) -> Option<usize> {
    segment.parse::<usize>().ok()
}

/// The segments of a KEY as [`apply`] reads them: trimmed, and a segment that reads as an array
/// index written as that index (`arms.01.mass` → `arms`, `1`, `mass`), so that two spellings of
/// one value compare equal (`rpl sweep` refuses two axes on one value, docs/outputs.md).
pub(crate) fn key_segments(key: &str) -> Vec<String> {
    key.trim()
        .split('.')
        .map(|segment| {
            let segment = segment.trim();
            as_index(segment).map_or_else(|| segment.to_string(), |i| i.to_string())
        })
        .collect()
}

fn index(segment: &str, key: &str, walked: &str) -> Result<usize> {
    as_index(segment).ok_or_else(|| {
        Error::invalid(
            key,
            format!("cannot be set: {walked} is an array and `{segment}` is not a 0-based index"),
        )
    })
}

fn past_end(key: &str, index: usize, len: usize) -> Error {
    Error::invalid(key, format!("index {index} is past the end of the array (length {len})"))
}

fn join(prefix: &str, segment: &str) -> String {
    if prefix.is_empty() { segment.to_string() } else { format!("{prefix}.{segment}") }
}
