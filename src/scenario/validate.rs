//! Validation: walks the (overridden) TOML value tree by hand, so that every message names the
//! full dotted key of interface.md (`arms.1.links.2.mass must be > 0`), and builds the typed
//! [`Scenario`]. Degrees become radians here; every default of interface.md is filled in here.

use toml::{Table, Value};

use super::overrides::type_name;
use super::{Initial, OptimalSettings, PlanSettings, Scenario, Target};
use crate::error::{Error, Result};
use crate::model::{Arm, Base, Link, Model};

/// Keys allowed at each level, in the order they are validated.
const TOP_KEYS: &[&str] = &[
    "name",
    "description",
    "base",
    "arms",
    "target",
    "plan",
    "optimal",
];
const BASE_KEYS: &[&str] = &["mass", "inertia", "position", "attitude_deg"];
const ARM_KEYS: &[&str] = &[
    "name",
    "mount",
    "mount_angle_deg",
    "joint_angles_deg",
    "joint_limits_deg",
    "links",
];
const LINK_KEYS: &[&str] = &["mass", "length", "inertia", "com"];
const TARGET_KEYS: &[&str] = &["center", "tumble_rate", "grapple", "capture_velocity"];
const PLAN_KEYS: &[&str] = &[
    "horizon",
    "samples",
    "zeta",
    "feedback_gain",
    "jacobian_threshold",
    "dependent_threshold",
    "zeta_law_threshold",
];
const OPTIMAL_KEYS: &[&str] = &[
    "smoothing",
    "zeta_bound",
    "joint_rate_limit",
    "intervals",
    "degree",
    "max_iterations",
    "tolerance",
];

/// The fewest links an arm may have (physics.md §3).
const MIN_LINKS: usize = 3;
/// Upper bound on `plan.samples` (and its default), so no input can ask for an absurd allocation.
pub(super) const MAX_SAMPLES: usize = 1_000_000;
/// The longest horizon (s): 10⁷ integration steps of 0.01 s (physics.md §5), about 28 hours of
/// motion. Beyond it a plan would run for hours; the scenario is refused instead.
pub(super) const MAX_HORIZON: f64 = 1e5;
/// Upper bound on `optimal.intervals`.
pub(super) const MAX_INTERVALS: usize = 100_000;
/// Upper bound on `optimal.max_iterations`.
pub(super) const MAX_ITERATIONS: usize = 1_000_000;

/// Validates the whole tree into a [`Scenario`]; `source` is left empty for the caller to fill.
pub(super) fn scenario(root: &Table, default_name: &str) -> Result<Scenario> {
    let top = Fields::of_table(root, "", TOP_KEYS)?;

    let name = match top.get("name") {
        Some(v) => file_name(v, &top.key("name"))?,
        None => default_name.to_string(),
    };
    let description = top
        .get("description")
        .map(|v| string(v, &top.key("description")))
        .transpose()?;

    let empty = Value::Table(Table::new());
    let base = Fields::of_value(top.get("base").unwrap_or(&empty), "base", BASE_KEYS)?;
    let base_mass = positive(base.req("mass")?, &base.key("mass"))?;
    let base_inertia = positive(base.req("inertia")?, &base.key("inertia"))?;
    let base_position = match base.get("position") {
        Some(v) => pair(v, &base.key("position"))?,
        None => [0.0, 0.0],
    };
    let base_attitude = match base.get("attitude_deg") {
        Some(v) => number(v, &base.key("attitude_deg"))?.to_radians(),
        None => 0.0,
    };

    let arms_value = top.req("arms")?;
    let arms_list = match arms_value {
        Value::Array(list) => list,
        other => {
            return Err(Error::invalid(
                "arms",
                format!(
                    "must be an array of tables ([[arms]]), got {}",
                    type_name(other)
                ),
            ));
        }
    };
    if arms_list.is_empty() {
        return Err(Error::invalid("arms", "must hold at least one arm"));
    }
    let mut arms = Vec::with_capacity(arms_list.len());
    let mut joint_angles = Vec::new();
    let mut joint_limits = Vec::new();
    for (k, value) in arms_list.iter().enumerate() {
        let parsed = arm(value, k)?;
        joint_angles.extend(parsed.angles);
        joint_limits.extend(parsed.limits);
        arms.push(parsed.arm);
    }
    let n_arms = arms.len();

    let target = Fields::of_value(top.get("target").unwrap_or(&empty), "target", TARGET_KEYS)?;
    let center = pair(target.req("center")?, &target.key("center"))?;
    let tumble_rate = match target.get("tumble_rate") {
        Some(v) => number(v, &target.key("tumble_rate"))?,
        None => 0.0,
    };
    let grapple_key = target.key("grapple");
    let grapple = pairs(target.req("grapple")?, &grapple_key)?;
    per_arm(grapple.len(), n_arms, &grapple_key, "point")?;
    let capture_velocity = match target.get("capture_velocity") {
        Some(v) => {
            let key = target.key("capture_velocity");
            let velocities = pairs(v, &key)?;
            per_arm(velocities.len(), n_arms, &key, "velocity")?;
            velocities
        }
        None => grapple
            .iter()
            .map(|g| {
                [
                    -tumble_rate * (g[1] - center[1]),
                    tumble_rate * (g[0] - center[0]),
                ]
            })
            .collect(),
    };
    check_reach(&arms, &grapple, base_position, base_attitude, &grapple_key)?;

    let plan_fields = Fields::of_value(top.get("plan").unwrap_or(&empty), "plan", PLAN_KEYS)?;
    let plan = plan(&plan_fields, n_arms)?;
    let optimal_fields = Fields::of_value(
        top.get("optimal").unwrap_or(&empty),
        "optimal",
        OPTIMAL_KEYS,
    )?;
    let optimal = optimal(&optimal_fields)?;

    Ok(Scenario {
        name,
        description,
        model: Model::new(
            Base {
                mass: base_mass,
                inertia: base_inertia,
            },
            arms,
        ),
        initial: Initial {
            base_position,
            base_attitude,
            joint_angles,
        },
        joint_limits,
        target: Target {
            center,
            tumble_rate,
            grapple,
            capture_velocity,
        },
        plan,
        optimal,
        source: String::new(),
    })
}

/// One validated `[[arms]]` entry with its initial angles and limits (radians).
struct ParsedArm {
    arm: Arm,
    angles: Vec<f64>,
    limits: Vec<Option<(f64, f64)>>,
}

fn arm(value: &Value, k: usize) -> Result<ParsedArm> {
    let fields = Fields::of_value(value, &format!("arms.{k}"), ARM_KEYS)?;
    let name = match fields.get("name") {
        Some(v) => string(v, &fields.key("name"))?,
        None => format!("arm{}", k + 1),
    };
    let mount = pair(fields.req("mount")?, &fields.key("mount"))?;
    let mount_angle = match fields.get("mount_angle_deg") {
        Some(v) => number(v, &fields.key("mount_angle_deg"))?.to_radians(),
        None => 0.0,
    };

    let links_key = fields.key("links");
    let links_list = match fields.req("links")? {
        Value::Array(list) => list,
        other => {
            return Err(Error::invalid(
                &links_key,
                format!(
                    "must be an array of tables ({{ mass, length, inertia }}), got {}",
                    type_name(other)
                ),
            ));
        }
    };
    if links_list.len() < MIN_LINKS {
        return Err(Error::invalid(
            &links_key,
            format!(
                "has {} but an arm needs at least {MIN_LINKS}",
                plural(links_list.len(), "link")
            ),
        ));
    }
    let links = links_list
        .iter()
        .enumerate()
        .map(|(j, v)| link(v, &format!("{links_key}.{j}")))
        .collect::<Result<Vec<Link>>>()?;
    let n_links = links.len();

    let angles_key = fields.key("joint_angles_deg");
    let angles_deg = numbers(fields.req("joint_angles_deg")?, &angles_key)?;
    if angles_deg.len() != n_links {
        return Err(Error::invalid(
            &angles_key,
            format!(
                "has {} but the arm has {}",
                plural(angles_deg.len(), "value"),
                plural(n_links, "link")
            ),
        ));
    }

    let limits = match fields.get("joint_limits_deg") {
        None => vec![None; n_links],
        Some(v) => {
            let limits_key = fields.key("joint_limits_deg");
            let limits_deg = pairs(v, &limits_key)?;
            if limits_deg.len() != n_links {
                return Err(Error::invalid(
                    &limits_key,
                    format!(
                        "has {} but the arm has {}",
                        plural(limits_deg.len(), "limit"),
                        plural(n_links, "link")
                    ),
                ));
            }
            for (j, [lower, upper]) in limits_deg.iter().copied().enumerate() {
                if lower >= upper {
                    return Err(Error::invalid(
                        format!("{limits_key}.{j}"),
                        format!("lower limit {lower}° must be below the upper limit {upper}°"),
                    ));
                }
            }
            for (j, (angle, [lower, upper])) in angles_deg
                .iter()
                .copied()
                .zip(limits_deg.iter().copied())
                .enumerate()
            {
                if angle < lower || angle > upper {
                    return Err(Error::invalid(
                        format!("{angles_key}.{j}"),
                        format!("= {angle}° is outside joint_limits_deg.{j} [{lower}°, {upper}°]"),
                    ));
                }
            }
            limits_deg
                .iter()
                .map(|[lower, upper]| Some((lower.to_radians(), upper.to_radians())))
                .collect()
        }
    };

    Ok(ParsedArm {
        arm: Arm {
            name,
            mount,
            mount_angle,
            links,
        },
        angles: angles_deg.iter().map(|a| a.to_radians()).collect(),
        limits,
    })
}

fn link(value: &Value, key: &str) -> Result<Link> {
    let fields = Fields::of_value(value, key, LINK_KEYS)?;
    let mass = positive(fields.req("mass")?, &fields.key("mass"))?;
    let length = positive(fields.req("length")?, &fields.key("length"))?;
    let inertia = positive(fields.req("inertia")?, &fields.key("inertia"))?;
    let com = match fields.get("com") {
        Some(v) => {
            let com = number(v, &fields.key("com"))?;
            if !(0.0..=length).contains(&com) {
                return Err(Error::invalid(
                    fields.key("com"),
                    format!("= {com} is outside [0, length] = [0, {length}]"),
                ));
            }
            com
        }
        None => length / 2.0,
    };
    Ok(Link {
        mass,
        length,
        inertia,
        com,
    })
}

/// Each grapple point must lie within its arm's total length of the arm's joint 1 at t = 0
/// (joint 1 at `base.position + R(attitude)·mount`).
fn check_reach(
    arms: &[Arm],
    grapple: &[[f64; 2]],
    base_position: [f64; 2],
    base_attitude: f64,
    grapple_key: &str,
) -> Result<()> {
    let (sin, cos) = base_attitude.sin_cos();
    for (k, (arm, g)) in arms.iter().zip(grapple).enumerate() {
        let [mx, my] = arm.mount;
        let joint1 = [
            base_position[0] + cos * mx - sin * my,
            base_position[1] + sin * mx + cos * my,
        ];
        let distance = (g[0] - joint1[0]).hypot(g[1] - joint1[1]);
        let reach: f64 = arm.links.iter().map(|l| l.length).sum();
        if distance > reach {
            return Err(Error::invalid(
                format!("{grapple_key}.{k}"),
                format!(
                    "= [{}, {}] is {distance:.4} m from joint 1 of arms.{k} at t = 0, \
                     farther than the arm's total length {reach} m",
                    g[0], g[1]
                ),
            ));
        }
    }
    Ok(())
}

fn plan(fields: &Fields, n_arms: usize) -> Result<PlanSettings> {
    let horizon = positive(fields.req("horizon")?, &fields.key("horizon"))?;
    if horizon > MAX_HORIZON {
        return Err(Error::invalid(
            fields.key("horizon"),
            format!("= {horizon} s is longer than {MAX_HORIZON} s (10^7 integration steps of 0.01 s)"),
        ));
    }
    let samples = match fields.get("samples") {
        Some(v) => integer(v, &fields.key("samples"), 2, MAX_SAMPLES)?,
        None => {
            let samples = (100.0 * horizon).round() + 1.0;
            if samples > MAX_SAMPLES as f64 {
                return Err(Error::invalid(
                    fields.key("samples"),
                    format!(
                        "defaults to round(100·horizon) + 1 = {samples}, above the limit \
                         {MAX_SAMPLES}; give plan.samples explicitly"
                    ),
                ));
            }
            // Within [2, MAX_SAMPLES] here: horizon > 0 gives at least 1 + round(>0) ≥ 1, and
            // the max below keeps a tiny horizon at 2 samples.
            (samples as usize).max(2)
        }
    };
    let zeta = match fields.get("zeta") {
        Some(v) => {
            let key = fields.key("zeta");
            let zeta = numbers(v, &key)?;
            per_arm(zeta.len(), n_arms, &key, "value")?;
            zeta
        }
        None => vec![0.0; n_arms],
    };
    let feedback_gain = match fields.get("feedback_gain") {
        Some(v) => {
            let key = fields.key("feedback_gain");
            let gain = number(v, &key)?;
            if gain < 0.0 {
                return Err(Error::invalid(key, "must be ≥ 0"));
            }
            gain
        }
        None => 2.0,
    };
    let jacobian_threshold = fraction(fields, "jacobian_threshold", super::DEFAULT_JACOBIAN_THRESHOLD)?;
    let dependent_threshold = fraction(fields, "dependent_threshold", super::DEFAULT_DEPENDENT_THRESHOLD)?;
    let zeta_law_threshold = fraction(fields, "zeta_law_threshold", super::DEFAULT_ZETA_LAW_THRESHOLD)?;
    Ok(PlanSettings {
        horizon,
        samples,
        zeta,
        feedback_gain,
        jacobian_threshold,
        dependent_threshold,
        zeta_law_threshold,
    })
}

fn optimal(fields: &Fields) -> Result<OptimalSettings> {
    let smoothing = match fields.get("smoothing") {
        Some(v) => positive(v, &fields.key("smoothing"))?,
        None => 10.0,
    };
    let zeta_bound = fields
        .get("zeta_bound")
        .map(|v| positive(v, &fields.key("zeta_bound")))
        .transpose()?;
    let joint_rate_limit = fields
        .get("joint_rate_limit")
        .map(|v| positive(v, &fields.key("joint_rate_limit")))
        .transpose()?;
    let intervals = match fields.get("intervals") {
        Some(v) => integer(v, &fields.key("intervals"), 1, MAX_INTERVALS)?,
        None => 30,
    };
    let degree = match fields.get("degree") {
        Some(v) => integer_in(v, &fields.key("degree"), 1, 8)?,
        None => 3,
    };
    let max_iterations = match fields.get("max_iterations") {
        Some(v) => integer(v, &fields.key("max_iterations"), 1, MAX_ITERATIONS)?,
        None => 100,
    };
    let tolerance = match fields.get("tolerance") {
        Some(v) => positive(v, &fields.key("tolerance"))?,
        None => 1e-8,
    };
    Ok(OptimalSettings {
        smoothing,
        zeta_bound,
        joint_rate_limit,
        intervals,
        degree,
        max_iterations,
        tolerance,
    })
}

/// A table being validated: its dotted key and its entries, all known.
struct Fields<'a> {
    prefix: String,
    table: &'a Table,
}

impl<'a> Fields<'a> {
    /// `value` must be a table whose keys are all in `allowed`.
    fn of_value(value: &'a Value, prefix: &str, allowed: &[&str]) -> Result<Fields<'a>> {
        match value {
            Value::Table(table) => Fields::of_table(table, prefix, allowed),
            other => Err(Error::invalid(
                prefix,
                format!("must be a table, got {}", type_name(other)),
            )),
        }
    }

    fn of_table(table: &'a Table, prefix: &str, allowed: &[&str]) -> Result<Fields<'a>> {
        let fields = Fields {
            prefix: prefix.to_string(),
            table,
        };
        if let Some(unknown) = table.keys().find(|k| !allowed.contains(&k.as_str())) {
            return Err(Error::invalid(
                fields.key(unknown),
                format!(
                    "is not a known key (expected one of: {})",
                    allowed.join(", ")
                ),
            ));
        }
        Ok(fields)
    }

    /// The full dotted key of entry `name`.
    fn key(&self, name: &str) -> String {
        if self.prefix.is_empty() {
            name.to_string()
        } else {
            format!("{}.{name}", self.prefix)
        }
    }

    fn get(&self, name: &str) -> Option<&'a Value> {
        self.table.get(name)
    }

    /// A required entry.
    fn req(&self, name: &str) -> Result<&'a Value> {
        self.get(name)
            .ok_or_else(|| Error::invalid(self.key(name), "is missing"))
    }
}

/// A finite number; TOML integers are accepted wherever a float is expected.
fn number(value: &Value, key: &str) -> Result<f64> {
    let x = match value {
        Value::Float(x) => *x,
        Value::Integer(i) => *i as f64,
        other => {
            return Err(Error::invalid(
                key,
                format!("must be a number, got {}", type_name(other)),
            ));
        }
    };
    if !x.is_finite() {
        return Err(Error::invalid(key, "must be finite"));
    }
    Ok(x)
}

/// A finite number > 0.
fn positive(value: &Value, key: &str) -> Result<f64> {
    let x = number(value, key)?;
    if x <= 0.0 {
        return Err(Error::invalid(key, "must be > 0"));
    }
    Ok(x)
}

/// An optional `plan.NAME` in (0, 1), with its default.
fn fraction(fields: &Fields, name: &str, default: f64) -> Result<f64> {
    let Some(value) = fields.get(name) else {
        return Ok(default);
    };
    let key = fields.key(name);
    let x = number(value, &key)?;
    if x <= 0.0 || x >= 1.0 {
        return Err(Error::invalid(key, "must be > 0 and < 1"));
    }
    Ok(x)
}

/// An integer ≥ `min` and at most `cap` (a sanity cap); a float with an integral value is accepted.
fn integer(value: &Value, key: &str, min: usize, cap: usize) -> Result<usize> {
    let (x, shown) = integral(value, key)?;
    if x.fract() != 0.0 || x < min as f64 {
        return Err(Error::invalid(
            key,
            format!("must be an integer ≥ {min}, got {shown}"),
        ));
    }
    if x > cap as f64 {
        return Err(Error::invalid(
            key,
            format!("must be at most {cap}, got {shown}"),
        ));
    }
    // Integral and within [min, cap], so the conversion is exact.
    Ok(x as usize)
}

/// An integer in `min..=max`; a float with an integral value is accepted.
fn integer_in(value: &Value, key: &str, min: usize, max: usize) -> Result<usize> {
    let (x, shown) = integral(value, key)?;
    if x.fract() != 0.0 || x < min as f64 || x > max as f64 {
        return Err(Error::invalid(
            key,
            format!("must be an integer from {min} to {max}, got {shown}"),
        ));
    }
    Ok(x as usize)
}

/// A finite number meant as an integer, and its text for messages.
fn integral(value: &Value, key: &str) -> Result<(f64, String)> {
    match value {
        Value::Integer(i) => Ok((*i as f64, i.to_string())),
        Value::Float(x) if !x.is_finite() => Err(Error::invalid(key, "must be finite")),
        Value::Float(x) => Ok((*x, x.to_string())),
        other => Err(Error::invalid(
            key,
            format!("must be an integer, got {}", type_name(other)),
        )),
    }
}

fn string(value: &Value, key: &str) -> Result<String> {
    match value {
        Value::String(s) => Ok(s.clone()),
        other => Err(Error::invalid(
            key,
            format!("must be a string, got {}", type_name(other)),
        )),
    }
}

/// The scenario name names the output folder `out/<name>`, so it must be a plain file name.
fn file_name(value: &Value, key: &str) -> Result<String> {
    let name = string(value, key)?;
    if name.trim().is_empty()
        || name == "."
        || name == ".."
        || name.contains(['/', '\\'])
        || name.chars().any(char::is_control)
    {
        return Err(Error::invalid(
            key,
            format!("must be a plain, non-empty file name (no / or \\), got {name:?}"),
        ));
    }
    Ok(name)
}

/// An array of finite numbers.
fn numbers(value: &Value, key: &str) -> Result<Vec<f64>> {
    match value {
        Value::Array(list) => list
            .iter()
            .enumerate()
            .map(|(i, v)| number(v, &format!("{key}.{i}")))
            .collect(),
        other => Err(Error::invalid(
            key,
            format!("must be an array of numbers, got {}", type_name(other)),
        )),
    }
}

/// A point `[x, y]` of two finite numbers.
fn pair(value: &Value, key: &str) -> Result<[f64; 2]> {
    match value {
        Value::Array(list) => match list.as_slice() {
            [x, y] => Ok([
                number(x, &format!("{key}.0"))?,
                number(y, &format!("{key}.1"))?,
            ]),
            other => Err(Error::invalid(
                key,
                format!(
                    "must be a pair [x, y], got {}",
                    plural(other.len(), "value")
                ),
            )),
        },
        other => Err(Error::invalid(
            key,
            format!("must be a pair [x, y], got {}", type_name(other)),
        )),
    }
}

/// An array of pairs.
fn pairs(value: &Value, key: &str) -> Result<Vec<[f64; 2]>> {
    match value {
        Value::Array(list) => list
            .iter()
            .enumerate()
            .map(|(i, v)| pair(v, &format!("{key}.{i}")))
            .collect(),
        other => Err(Error::invalid(
            key,
            format!(
                "must be an array of pairs [[x, y], …], got {}",
                type_name(other)
            ),
        )),
    }
}

/// A list that holds one `what` per arm.
fn per_arm(len: usize, n_arms: usize, key: &str, what: &str) -> Result<()> {
    if len != n_arms {
        return Err(Error::invalid(
            key,
            format!(
                "has {} but there {} {}",
                plural(len, what),
                if n_arms == 1 { "is" } else { "are" },
                plural(n_arms, "arm")
            ),
        ));
    }
    Ok(())
}

/// `1 link`, `3 links`, `2 velocities`.
fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("{n} {word}")
    } else if let Some(stem) = word.strip_suffix('y') {
        format!("{n} {stem}ies")
    } else {
        format!("{n} {word}s")
    }
}
