//! The scenario layer: the TOML file of interface.md, `--set KEY=VALUE` overrides, and validation
//! into a typed [`Scenario`]. This is the only layer that touches serde and toml.
//!
//! Every error names the offending key in dotted form (`arms.1.links.2.mass must be > 0`).
//! All angles in the typed scenario are radians; only the TOML keys ending in `_deg` hold degrees.

use std::path::Path;

use crate::error::Result;
use crate::model::Model;

/// The state at t = 0 (the system starts at rest).
#[derive(Debug, Clone, PartialEq)]
pub struct Initial {
    /// m, base CoM at t = 0 (`base.position`)
    pub base_position: [f64; 2],
    /// rad, base attitude φ0 at t = 0 (`base.attitude_deg`)
    pub base_attitude: f64,
    /// rad, θ(0): arm 1's joints base to tip, then arm 2's, …
    pub joint_angles: Vec<f64>,
}

/// The tumbling target (physics.md §5), inertial coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// m
    pub center: [f64; 2],
    /// rad/s, counter-clockwise positive
    pub tumble_rate: f64,
    /// m, grapple point of each arm at capture time
    pub grapple: Vec<[f64; 2]>,
    /// m/s, velocity of each grapple point at capture: `target.capture_velocity` when given,
    /// otherwise ω_t·(−(g_y − c_y), g_x − c_x).
    pub capture_velocity: Vec<[f64; 2]>,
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
    /// threshold on σ_min(J_g)/σ_max(J_g) (`plan.jacobian_threshold`, default 1e-4)
    pub jacobian_threshold: f64,
    /// threshold on |Ĩ^d|/|Ĩ_be| (`plan.dependent_threshold`, default 1e-6)
    pub dependent_threshold: f64,
}

/// `[optimal]`: the optimal-control planner's problem and solver settings; the bounds also bind
/// the local planner.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimalSettings {
    /// J·s⁴/rad², weight w of ∫‖ζ̈‖² (default 10, > 0)
    pub smoothing: f64,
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
    pub description: Option<String>,
    pub model: Model,
    pub initial: Initial,
    /// rad, per joint in θ order: `Some((lower, upper))` where `joint_limits_deg` is given
    pub joint_limits: Vec<Option<(f64, f64)>>,
    pub target: Target,
    pub plan: PlanSettings,
    pub optimal: OptimalSettings,
}

/// One `--set KEY=VALUE` override.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    pub key: String,
    pub value: String,
}

impl Override {
    /// Parses `KEY=VALUE` (split at the first `=`). A missing `=` or an empty key is an
    /// [`crate::Error::Argument`].
    pub fn parse(text: &str) -> Result<Override> {
        todo!("scenario layer: {text}")
    }
}

/// Reads, overrides and validates a scenario file. The name defaults to the file stem.
pub fn load(path: &Path, overrides: &[Override]) -> Result<Scenario> {
    todo!("scenario layer: {} {}", path.display(), overrides.len())
}

/// Same as [`load`] from TOML text; `default_name` stands in for the file stem and `origin` names
/// the source in syntax errors.
pub fn from_str(text: &str, default_name: &str, origin: &Path, overrides: &[Override]) -> Result<Scenario> {
    todo!("scenario layer: {} {} {} {}", text.len(), default_name, origin.display(), overrides.len())
}
