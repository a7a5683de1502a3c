//! The scenario layer: the TOML file of docs/scenario.md, `--set KEY=VALUE` overrides, and
//! validation into a typed [`Scenario`]. This is the only layer that touches serde and toml.
//!
//! Every error names the offending key in dotted form (`arms.1.links.2.mass must be > 0`).
//! All angles in the typed scenario are radians; only the TOML keys ending in `_deg` hold degrees.
//!
//! A file with a `[robot]` table (`robot.urdf`) is a URDF scenario of a spatial robot
//! (`spatial.rs`, docs/scenario.md "URDF scenarios"), read by [`load_any`] into
//! [`AnyScenario::Spatial`]; any other file is a planar scenario, which [`load`] and [`load_any`]
//! read the same way.
//!
//! Pipeline: read bytes ([`Error::Read`]) → UTF-8 ([`Error::Syntax`]) → TOML table
//! ([`Error::Syntax`], with the parser's line and column) → `--set` overrides on the value tree
//! (`overrides.rs`) → serde deserialization into the raw structs of `raw.rs`, which checks the
//! shape: unknown keys, missing keys and value types (`de.rs` names the dotted key of each
//! error) → validation of the values into the typed scenario (`validate.rs`). Both of the last
//! two report [`Error::Invalid`].
//!
//! Keys docs/scenario.md marks as rpl additions, with their defaults:
//! * `plan.jacobian_threshold` ([`DEFAULT_JACOBIAN_THRESHOLD`]), `plan.dependent_threshold`
//!   ([`DEFAULT_DEPENDENT_THRESHOLD`]) and `plan.zeta_law_threshold`
//!   ([`DEFAULT_ZETA_LAW_THRESHOLD`]), each in (0, 1);
//! * `optimal.intervals` (30, ≥ 1), `optimal.degree` (3, 1..=8), `optimal.max_iterations`
//!   (100, ≥ 1), `optimal.tolerance` (1e-8, > 0).
//!
//! Sanity caps, so no input can ask for an absurd allocation: `plan.samples` (given or defaulted)
//! ≤ 1 000 000, `optimal.intervals` ≤ 100 000, `optimal.max_iterations` ≤ 1 000 000. Integer
//! keys also accept a float with an integral value (`samples = 3001.0`). `name` must be a plain
//! file name (it names the output folder).

mod de;
mod overrides;
mod raw;
pub mod spatial;
pub mod urdf;
mod validate;

use std::path::Path;

use toml::Table;

use crate::error::{Error, Result};
use crate::model::{Attitude, Robot};
pub use overrides::is_float_beyond_64_bits;
pub(crate) use overrides::{
    Number, is_integer_beyond_64_bits, key_segments, parse_number, string_value,
};
pub use spatial::SpatialScenario;

/// Default of `plan.jacobian_threshold`, on the row-scaled σ_min/σ_max of each arm's
/// attitude-fixed linear rows (docs/scenario.md, docs/planners.md "Singularities").
pub const DEFAULT_JACOBIAN_THRESHOLD: f64 = 4e-2;
/// Default of `plan.dependent_threshold`, on the row-scaled σ_min/σ_max of C = [J_v; Ĩ_bm]
/// (docs/scenario.md, docs/planners.md "Singularities").
pub const DEFAULT_DEPENDENT_THRESHOLD: f64 = 2e-3;
/// Default of `plan.zeta_law_threshold`, on the ζ̇ law's degeneracy measure
/// σ_min(J_ω N)/σ_max(J_ω) (docs/scenario.md, docs/planners.md "Singularities").
pub const DEFAULT_ZETA_LAW_THRESHOLD: f64 = 1e-2;

/// The state at t = 0 (the system starts at rest).
#[derive(Debug, Clone, PartialEq)]
pub struct Initial {
    /// m, the base's reference point at t = 0 (`base.position`): a planar base's CoM (z = 0), a
    /// URDF root link frame's origin
    pub base_position: [f64; 3],
    /// the base attitude at t = 0: a planar angle φ0 (`base.attitude_deg`), or a URDF base's
    /// rotation (`base.orientation`)
    pub attitude: Attitude,
    /// rad, θ(0): arm 1's joints base to tip, then arm 2's, …
    pub joint_angles: Vec<f64>,
}

/// The tumbling target (docs/scenario.md `[target]`), inertial coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// m (z = 0 for a planar scenario)
    pub center: [f64; 3],
    /// rad/s, ω_t; its direction is the spin axis (a planar tumble rate, counter-clockwise
    /// positive, is (0, 0, ω))
    pub tumble_rate: [f64; 3],
    /// m, grapple point of each arm at capture time
    pub grapple: Vec<[f64; 3]>,
    /// m/s, velocity of each grapple point at capture: `target.capture_velocity` when given,
    /// otherwise ω_t × (g_k − c).
    pub capture_velocity: Vec<[f64; 3]>,
}

/// `[plan]`: what every planner shares.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSettings {
    /// s, capture time T
    pub horizon: f64,
    /// rows of trajectory.csv (≥ 2), default round(100·T) + 1
    pub samples: usize,
    /// rad/s, the nominal planner's ζ̇, one per arm (default zeros)
    pub zeta: Vec<f64>,
    /// 1/s, drift-free tracking gain K (default 2)
    pub feedback_gain: f64,
    /// threshold on each arm's row-scaled attitude-fixed linear-row σ ratio
    /// (`plan.jacobian_threshold`, default [`DEFAULT_JACOBIAN_THRESHOLD`])
    pub jacobian_threshold: f64,
    /// threshold on the row-scaled σ ratio of C (`plan.dependent_threshold`, default
    /// [`DEFAULT_DEPENDENT_THRESHOLD`])
    pub dependent_threshold: f64,
    /// threshold on σ_min(J_ω N)/σ_max(J_ω) (`plan.zeta_law_threshold`, default
    /// [`DEFAULT_ZETA_LAW_THRESHOLD`])
    pub zeta_law_threshold: f64,
}

/// `[optimal]`: the optimal-control planner's problem and solver settings; the bounds also bind
/// the local planner.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimalSettings {
    /// J·s⁴/rad², weight w of ∫‖ζ̈‖² (> 0) when `optimal.smoothing` is given; None: the
    /// robot-scaled default (10 for planar robots; docs/planners.md "The smoothing weight")
    pub smoothing: Option<f64>,
    /// rad/s, ‖ζ̇‖∞ ≤ bound (default none)
    pub zeta_bound: Option<f64>,
    /// rad/s, |θ̇_i| ≤ limit (default none)
    pub joint_rate_limit: Option<f64>,
    /// collocation intervals (`optimal.intervals`, default 30, ≥ 1)
    pub intervals: usize,
    /// collocation points per interval (`optimal.degree`, default 3, 1..=8)
    pub degree: usize,
    /// SQP iteration limit (`optimal.max_iterations`, default 100, ≥ 1)
    pub max_iterations: usize,
    /// unscaled KKT tolerance (`optimal.tolerance`, default 1e-8, > 0)
    pub tolerance: f64,
}

/// A validated scenario: the robot, its start, the target and the planners' settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// `name`, defaulting to the file stem
    pub name: String,
    /// `description`, when given
    pub description: Option<String>,
    /// the robot: base and arms in scenario order
    pub robot: Robot,
    /// the configuration at t = 0 (at rest)
    pub initial: Initial,
    /// rad, per joint in θ order: `Some((lower, upper))` where `joint_limits_deg` is given
    pub joint_limits: Vec<Option<(f64, f64)>>,
    /// `[target]`
    pub target: Target,
    /// `[plan]`
    pub plan: PlanSettings,
    /// `[optimal]`, all defaults when the table is absent
    pub optimal: OptimalSettings,
    /// The effective TOML text: the file after the overrides were applied, with `name` filled in
    /// when it was defaulted. [`from_str`] of it with no overrides gives this same scenario back,
    /// so a run can be reproduced.
    pub source: String,
}

/// One `--set KEY=VALUE` override.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// dotted path of table keys and 0-based array indices, e.g. `arms.0.links.2.mass`
    pub key: String,
    /// read as a TOML value (`25`, `[-100, 60, 100]`, `"x"`); otherwise a bare string
    pub value: String,
}

impl Override {
    /// Parses `KEY=VALUE` (split at the first `=`). A missing `=` or an empty key is an
    /// [`crate::Error::Argument`].
    ///
    /// The key is trimmed and must not have empty segments (`a..b`); the value is kept as written.
    pub fn parse(text: &str) -> Result<Override> {
        overrides::parse(text)
    }
}

/// Reads, overrides and validates a scenario file. The name defaults to the file stem.
///
/// Errors: [`Error::Read`] when the file cannot be read, [`Error::Syntax`] when it is not UTF-8
/// or not TOML, [`Error::Argument`] for a malformed override key, [`Error::Invalid`] naming the
/// dotted key otherwise.
pub fn load(path: &Path, overrides: &[Override]) -> Result<Scenario> {
    let (text, stem) = read_text(path)?;
    from_str(&text, &stem, path, overrides)
}

/// The text of a scenario file and the name it defaults to (the file stem).
///
/// Errors: [`Error::Read`] when the file cannot be read, [`Error::Syntax`] when it is not UTF-8.
pub fn read_text(path: &Path) -> Result<(String, String)> {
    let bytes =
        std::fs::read(path).map_err(|source| Error::Read { path: path.to_path_buf(), source })?;
    let text = String::from_utf8(bytes).map_err(|e| Error::Syntax {
        path: path.to_path_buf(),
        message: format!("not valid UTF-8 ({})", e.utf8_error()),
    })?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "scenario".to_string());
    Ok((text, stem))
}

/// Same as [`load`] from TOML text; `default_name` stands in for the file stem and `origin` names
/// the source in syntax errors.
///
/// Overrides are applied in order, so a later one wins.
pub fn from_str(
    text: &str,
    default_name: &str,
    origin: &Path,
    overrides: &[Override],
) -> Result<Scenario> {
    from_str_any(text, default_name, origin, overrides).map(AnyScenario::into_scenario)
}

/// A validated scenario of either kind.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyScenario {
    /// a planar scenario (docs/scenario.md)
    Planar(Scenario),
    /// a URDF scenario of a spatial robot (docs/scenario.md "URDF scenarios")
    Spatial(SpatialScenario),
}

impl AnyScenario {
    /// The scenario the planners take: a URDF scenario's robot becomes a
    /// [`crate::model::SpatialModel`] with its grasp points, its vectors stay 3-D and its base
    /// orientation becomes the rotation it describes.
    pub fn into_scenario(self) -> Scenario {
        match self {
            AnyScenario::Planar(scenario) => scenario,
            AnyScenario::Spatial(s) => Scenario {
                name: s.name,
                description: s.description,
                robot: Robot::Spatial(crate::model::spatial::SpatialModel::new(
                    &s.robot,
                    &s.tip_offsets,
                )),
                initial: Initial {
                    base_position: s.initial.base_position,
                    attitude: Attitude::Rotation(spatial::quaternion_matrix(
                        s.initial.base_orientation,
                    )),
                    joint_angles: s.initial.joint_angles,
                },
                joint_limits: s.joint_limits,
                target: s.target,
                plan: s.plan,
                optimal: s.optimal,
                source: s.source,
            },
        }
    }
}

/// Reads, overrides and validates a scenario file of either kind: a URDF scenario when the
/// (overridden) file has a `[robot]` table, a planar one otherwise. `robot.urdf` is resolved
/// against the folder of `path`.
///
/// Errors: those of [`load`]; for a URDF scenario also the URDF reader's [`Error::Read`],
/// [`Error::Syntax`] and [`Error::Urdf`], naming the URDF file.
pub fn load_any(path: &Path, overrides: &[Override]) -> Result<AnyScenario> {
    let (text, stem) = read_text(path)?;
    from_str_any(&text, &stem, path, overrides)
}

/// Same as [`load_any`] from TOML text; `default_name` stands in for the file stem, and `origin`
/// names the source in syntax errors and is the file against whose folder `robot.urdf` is
/// resolved.
pub fn from_str_any(
    text: &str,
    default_name: &str,
    origin: &Path,
    overrides: &[Override],
) -> Result<AnyScenario> {
    let table = table_of(text, origin, overrides)?;
    if table.contains_key("robot") {
        spatial::from_table(table, default_name, origin).map(AnyScenario::Spatial)
    } else {
        planar(table, default_name, origin).map(AnyScenario::Planar)
    }
}

/// The TOML table of `text` after the overrides, in order.
fn table_of(text: &str, origin: &Path, overrides: &[Override]) -> Result<Table> {
    let mut table: Table = text.parse().map_err(|e: toml::de::Error| Error::Syntax {
        path: origin.to_path_buf(),
        message: e.to_string().trim_end().to_string(),
    })?;
    for ov in overrides {
        overrides::apply(&mut table, ov)?;
    }
    Ok(table)
}

/// Validates the (overridden) table of a planar scenario.
fn planar(table: Table, default_name: &str, origin: &Path) -> Result<Scenario> {
    // a key of URDF scenarios only, which the planar tables do not list among their keys
    if let Some(toml::Value::Table(optimal)) = table.get("optimal")
        && optimal.contains_key("use_urdf_limits")
    {
        return Err(Error::invalid(
            "optimal.use_urdf_limits",
            "is a key of URDF scenarios (robot.urdf) only; a planar scenario's joint limits are \
             arms.k.joint_limits_deg",
        ));
    }
    let mut scenario = validate::scenario(raw::read(&table)?, default_name)?;
    scenario.source = effective_source(table, &scenario.name, origin)?;
    Ok(scenario)
}

/// The effective TOML text of a validated scenario's table, with `name` filled in when the file
/// has none.
fn effective_source(mut table: Table, name: &str, origin: &Path) -> Result<String> {
    if !table.contains_key("name") {
        table.insert("name".to_string(), toml::Value::String(name.to_string()));
    }
    toml::to_string(&table).map_err(|e| Error::Syntax {
        path: origin.to_path_buf(),
        message: format!("cannot write the effective scenario back as TOML: {e}"),
    })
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
