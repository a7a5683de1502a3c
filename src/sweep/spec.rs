//! `--vary` specs: the text of one axis turned into its key and its values (see the forms and
//! rules in [the module docs](super)).
//!
//! The values stay text: each becomes a `--set KEY=VALUE` of its point, so the scenario layer
//! reads every list item as a TOML value (or a bare string) exactly as it reads `--set`. What is
//! parsed here is only what `--set` has no notion of: where a list splits (commas outside
//! brackets, braces and quotes, so an item keeps its text as written) and the values of a range,
//! whose START, STOP and STEP the scenario layer reads as it reads a `--set` VALUE (TOML
//! numbers: `20`, `-5`, `0.5`, `1e-6`).

use super::grid::{MAX_POINTS, grid_len};
use crate::config::VarySpec;
use crate::error::{Error, Result};
use crate::scenario::{self, Number};

/// Relative tolerance on STOP, in units of |STEP| (docs/scripting.md, "rpl sweep").
const STOP_TOLERANCE: f64 = 1e-9;

/// One `--vary` axis: a scenario key and its values as TOML text, ready to be `--set`.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// the dotted key as the user spelled it (trimmed): the column header in summary.csv
    pub key: String,
    /// the values in order, each a `--set` VALUE (`20`, `0.5`, `[1, 2]`, `"x"`)
    pub values: Vec<String>,
}

fn bad_spec(spec: &str, why: impl std::fmt::Display) -> Error {
    Error::Argument(format!("--vary {spec:?}: {why} (expected KEY=START:STOP:STEP or KEY=V1,V2,…)"))
}

/// Byte offsets of `sep` in `text` outside brackets, braces and quotes (TOML's basic strings
/// with their backslash escapes, and literal strings).
fn top_level(text: &str, sep: char) -> Vec<usize> {
    let mut depth = 0i64;
    let mut quote: Option<char> = None;
    let mut escaped = false;
    let mut found = Vec::new();
    for (i, c) in text.char_indices() {
        if let Some(q) = quote {
            if escaped {
                escaped = false;
            } else if c == '\\' && q == '"' {
                escaped = true;
            } else if c == q {
                quote = None;
            }
            continue;
        }
        match c {
            '"' | '\'' => quote = Some(c),
            '[' | '{' => depth += 1,
            ']' | '}' => depth -= 1,
            _ if c == sep && depth == 0 => found.push(i),
            _ => {}
        }
    }
    found
}

/// Splits `text` at the given byte offsets of one-byte separators, trimming each part.
fn split_at(text: &str, at: &[usize]) -> Vec<String> {
    let mut parts = Vec::with_capacity(at.len() + 1);
    let mut start = 0;
    for &i in at {
        parts.push(text[start..i].trim().to_string());
        start = i + 1;
    }
    parts.push(text[start..].trim().to_string());
    parts
}

/// A float as TOML float text: shortest round-trip digits, always with a `.` or an exponent.
fn float_text(x: f64) -> String {
    let s = crate::output::csv_io::format_f64(x);
    if s.contains(['.', 'e', 'E']) { s } else { format!("{s}.0") }
}

fn range_values(spec: &str, parts: &[String]) -> Result<Vec<String>> {
    let [start, stop, step] = parts else {
        return Err(bad_spec(
            spec,
            format!("a range has 3 parts START:STOP:STEP, not {}", parts.len()),
        ));
    };
    let numbers = [start, stop, step].map(|part| scenario::parse_number(part));
    if let [Some(Number::Integer(a)), Some(Number::Integer(b)), Some(Number::Integer(s))] = numbers
    {
        return integer_range(spec, i128::from(a), i128::from(b), i128::from(s));
    }
    let mut nums = [0.0f64; 3];
    for (slot, (number, (part, name))) in nums.iter_mut().zip(
        numbers.into_iter().zip([start, stop, step].into_iter().zip(["START", "STOP", "STEP"])),
    ) {
        // i64 → f64 rounds only beyond 2^53, far past any scenario value
        *slot = match number {
            Some(Number::Integer(i)) => i as f64,
            Some(Number::Float(x)) if x.is_finite() => x,
            Some(Number::Float(_)) => {
                return Err(bad_spec(spec, format!("{name} {part:?} is not finite")));
            }
            None if scenario::is_integer_beyond_64_bits(part) => {
                let why = "is an integer beyond 64 bits (write it as a float, e.g. 1e23)";
                return Err(bad_spec(spec, format!("{name} {part:?} {why}")));
            }
            None if scenario::is_float_beyond_64_bits(part) => {
                let why = "is a number beyond the range of a 64-bit float";
                return Err(bad_spec(spec, format!("{name} {part:?} {why}")));
            }
            None => return Err(bad_spec(spec, format!("{name} {part:?} is not a number"))),
        };
    }
    let [a, b, s] = nums;
    if s <= 0.0 {
        return Err(bad_spec(spec, "STEP must be > 0"));
    }
    let limit = b + STOP_TOLERANCE * s.abs();
    if a > limit {
        return Err(bad_spec(spec, "START is greater than STOP (the range is empty)"));
    }
    let estimate = ((limit - a) / s).floor() + 1.0;
    if !estimate.is_finite() || estimate > MAX_POINTS as f64 {
        return Err(bad_spec(spec, format!("more than {MAX_POINTS} values")));
    }
    // the estimate can be off by one either way from rounding; the loop condition is the rule
    let mut values = Vec::new();
    let mut i = 0u32;
    loop {
        let x = a + f64::from(i) * s;
        if x > limit || values.len() > MAX_POINTS {
            break;
        }
        values.push(float_text(x));
        i += 1;
    }
    Ok(values)
}

/// START, START + STEP, … ≤ STOP, computed exactly.
fn integer_range(spec: &str, a: i128, b: i128, s: i128) -> Result<Vec<String>> {
    if s <= 0 {
        return Err(bad_spec(spec, "STEP must be > 0"));
    }
    if a > b {
        return Err(bad_spec(spec, "START is greater than STOP (the range is empty)"));
    }
    let count = (b - a) / s + 1;
    if count > MAX_POINTS as i128 {
        return Err(bad_spec(spec, format!("{count} values (more than {MAX_POINTS})")));
    }
    Ok((0..count).map(|i| (a + i * s).to_string()).collect())
}

/// Parses one `--vary` spec (see [the module docs](super) for the forms and what is rejected).
pub fn parse_vary(spec: &str) -> Result<Axis> {
    let Some((key, value)) = spec.split_once('=') else {
        return Err(bad_spec(spec, "no '='"));
    };
    let key = key.trim();
    if key.is_empty() {
        return Err(bad_spec(spec, "empty KEY"));
    }
    if key.split('.').any(|segment| segment.trim().is_empty()) {
        return Err(bad_spec(
            spec,
            format!("KEY {key:?} has an empty segment (use e.g. arms.0.links.2.mass)"),
        ));
    }
    let value = value.trim();
    let colons = top_level(value, ':');
    let commas = top_level(value, ',');
    let values = if !colons.is_empty() {
        if !commas.is_empty() {
            return Err(bad_spec(
                spec,
                "both ':' and ',' (quote a string value that contains ':')",
            ));
        }
        range_values(spec, &split_at(value, &colons))?
    } else {
        let items = split_at(value, &commas);
        if items.len() == 1 && items[0].is_empty() {
            return Err(bad_spec(spec, "empty list of values"));
        }
        if let Some(k) = items.iter().position(String::is_empty) {
            return Err(bad_spec(spec, format!("value {} of the list is empty", k + 1)));
        }
        // a point is keyed by its values' text in summary.csv (and matched by it in rpl compare)
        for (k, item) in items.iter().enumerate() {
            if let Some(j) = items[..k].iter().position(|earlier| earlier == item) {
                let why = format!(
                    "value {} ({item}) repeats value {} (list each value once)",
                    k + 1,
                    j + 1
                );
                return Err(bad_spec(spec, why));
            }
        }
        items
    };
    Ok(Axis { key: key.to_string(), values })
}

/// Parses every `--vary` spec, in order, and checks the grid: at least one axis, no two axes on
/// one value (the same key, also spelled differently, or a key inside another), at most
/// [`MAX_POINTS`] points.
pub fn parse_axes(specs: &[VarySpec]) -> Result<Vec<Axis>> {
    if specs.is_empty() {
        return Err(Error::Argument(
            "rpl sweep needs at least one --vary KEY=START:STOP:STEP|V1,V2,…".into(),
        ));
    }
    let mut axes: Vec<Axis> = Vec::with_capacity(specs.len());
    // each axis's key as `--set` reads it: a point's later value would overwrite an earlier
    // axis's on the same value (or inside it), and its column would show a value not planned
    let mut paths: Vec<Vec<String>> = Vec::with_capacity(specs.len());
    for spec in specs {
        let axis = parse_vary(&spec.text)?;
        let path = scenario::key_segments(&axis.key);
        for (first, earlier) in paths.iter().enumerate() {
            let (key, other) = (&axis.key, &axes[first].key);
            let why = if *earlier == path {
                format!("key {key} is already varied by")
            } else if path.starts_with(earlier) {
                format!("key {key} lies inside {other}, which is varied by")
            } else if earlier.starts_with(&path) {
                format!("key {key} contains {other}, which is varied by")
            } else {
                continue;
            };
            return Err(Error::Argument(format!(
                "--vary {:?}: {why} --vary {:?} (two axes cannot set one value)",
                spec.text, specs[first].text
            )));
        }
        axes.push(axis);
        paths.push(path);
    }
    grid_len(&axes)?;
    Ok(axes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_list_value_given_twice_is_refused() {
        let e = parse_vary("plan.horizon=20, 25,20").unwrap_err();
        let want = "--vary \"plan.horizon=20, 25,20\": value 3 (20) repeats value 1 (list each value \
                    once) (expected KEY=START:STOP:STEP or KEY=V1,V2,…)";
        assert_eq!(e.to_string(), want);
        // spelled apart, the same number is two points with two keys
        assert_eq!(values("plan.horizon=20,20.0"), ["20", "20.0"]);
    }

    fn values(spec: &str) -> Vec<String> {
        match parse_vary(spec) {
            Ok(axis) => axis.values,
            Err(e) => panic!("{spec}: {e}"),
        }
    }

    #[test]
    fn ranges() {
        assert_eq!(values("plan.horizon=20:40:5"), ["20", "25", "30", "35", "40"]);
        assert_eq!(values("k=20:41:5"), ["20", "25", "30", "35", "40"]);
        assert_eq!(values("k=0:1:0.1").len(), 11);
        assert_eq!(values("k=0:0.3:0.1").len(), 4);
        assert_eq!(values("k=0:1:0.5"), ["0.0", "0.5", "1.0"]);
        assert_eq!(values("k=20.0:30:5"), ["20.0", "25.0", "30.0"]);
        assert_eq!(values("k=-1:1:1"), ["-1", "0", "1"]);
        assert_eq!(values("k=5:5:1"), ["5"]);
        assert_eq!(values("k=1e-6:3e-6:1e-6"), ["1e-6", "2e-6", "3e-6"]);
    }

    #[test]
    fn lists() {
        assert_eq!(values("k=0.01, 0.02,0.03"), ["0.01", "0.02", "0.03"]);
        assert_eq!(values("k=[80,-30,-30],[70,-20,-20]"), ["[80,-30,-30]", "[70,-20,-20]"]);
        assert_eq!(values("name=\"a:b\",\"c,d\""), ["\"a:b\"", "\"c,d\""]);
        assert_eq!(values("name='a,b',\"c\\\",d\""), ["'a,b'", "\"c\\\",d\""]);
        assert_eq!(values("k=x"), ["x"]);
    }

    #[test]
    fn rejected() {
        for spec in [
            "k",
            "=1,2",
            "a..b=1",
            "k=",
            "k=1,,2",
            "k=0:1:0",
            "k=0:1:-1",
            "k=0:1:0.0",
            "k=2:1:1",
            "k=1:2",
            "k=1:2:3:4",
            "k=a:b:c",
            "k=0:inf:1",
            "k=0:1e9:1e-9",
            "k=1:2,3",
        ] {
            assert!(matches!(parse_vary(spec), Err(Error::Argument(_))), "{spec}");
        }
        let specs =
            |s: &[&str]| s.iter().map(|t| VarySpec { text: t.to_string() }).collect::<Vec<_>>();
        assert!(parse_axes(&specs(&["a.b=1,2", "a. b=3"])).is_err());
        assert!(parse_axes(&specs(&["a.1.b=1,2", "a.01.b=3"])).is_err());
        assert!(parse_axes(&specs(&["a.1.b=1,2", "a.1=3"])).is_err());
        assert!(parse_axes(&specs(&["a.1=3", "a.+1.b=1,2"])).is_err());
        assert!(parse_axes(&specs(&["a.1.b=1,2", "a.1.bc=3", "a.10=4", "ab=5"])).is_ok());
        assert!(parse_axes(&specs(&[])).is_err());
        assert!(parse_axes(&specs(&["a=0:999:1", "b=0:999:1"])).is_err());
    }
}
