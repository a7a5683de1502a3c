//! URDF scenarios (docs/scenario.md "URDF scenarios"): a scenario whose `robot.urdf` names a
//! URDF file describing a spatial robot. The file holds the robot (bodies, joints, inertia); the
//! scenario holds the start, the arms' tips, the target and the planners' settings.
//!
//! The pipeline is the planar one (`mod.rs`) after the `--set` overrides: the planar keys a URDF
//! scenario must not have are refused first, naming the key and what holds that fact instead;
//! then serde reads the shape into the raw structs below (`deny_unknown_fields`, `[plan]` and
//! `[optimal]` shared with planar files); then the values are checked in the order
//! docs/scenario.md gives: `name`, `base`, `arms` (reading the URDF with their tips), `target`
//! (including reach), `plan` (ζ̇ of 3 values per arm), `optimal`, and the URDF joint limits when
//! `optimal.use_urdf_limits` is true.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::{Table, Value};

use super::raw::{self, Count, Element, List, Number, Quaternion, RawOptimal, RawPlan};
use super::raw::{RawTarget, Triple};
use super::urdf::{self, Pose, UrdfRobot};
use super::validate;
use super::{OptimalSettings, PlanSettings, Target, plural};
use crate::error::{Error, Result};

/// m: the farthest a grasp point may be from its tip link's origin (`arms.k.tip_offset`). The
/// longest arm in orbit (the ISS's Canadarm2) is 17.6 m; a larger offset is a typo or a unit
/// mix-up, and would otherwise surface later as a reach or task message about another key.
const MAX_TIP_OFFSET: f64 = 100.0;
/// The rotation of a unit quaternion [w, x, y, z] (Hamilton, scalar first).
pub use crate::model::spatial::algebra::rotation_of as quaternion_matrix;
use crate::model::spatial::algebra::{cross, norm};
use crate::output::csv_io::{format_f64, format_fixed};

/// How far the norm of `base.orientation` may be from 1 before it is refused rather than
/// normalized (docs/scenario.md).
pub const ORIENTATION_NORM_TOLERANCE: f64 = 1e-6;

/// The state at t = 0 (the system starts at rest).
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialInitial {
    /// m, the root link frame's origin in W (`base.position`, default 0)
    pub base_position: [f64; 3],
    /// unit quaternion [w, x, y, z] (Hamilton, rotates base-frame vectors into W), the
    /// normalized `base.orientation` with the sign as written (default identity)
    pub base_orientation: [f64; 4],
    /// rad, θ(0): arm 1's movable joints root to tip, then arm 2's, …
    pub joint_angles: Vec<f64>,
}

/// A validated URDF scenario: the robot of its URDF file, its start, the target and the
/// planners' settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialScenario {
    /// `name`, defaulting to the file stem
    pub name: String,
    /// `description`, when given
    pub description: Option<String>,
    /// The URDF file: `robot.urdf` resolved against the scenario file's folder, made absolute.
    pub urdf: PathBuf,
    /// The robot, with one arm per `[[arms]]` entry in order (`arms.k.tip`).
    pub robot: UrdfRobot,
    /// the configuration at t = 0 (at rest)
    pub initial: SpatialInitial,
    /// m, per arm: the grasp point in the tip link's frame (`arms.k.tip_offset`, default 0)
    pub tip_offsets: Vec<[f64; 3]>,
    /// rad, per joint in θ order: the URDF `<limit>` of a revolute joint when
    /// `optimal.use_urdf_limits` is true; `None` otherwise and for continuous joints
    pub joint_limits: Vec<Option<(f64, f64)>>,
    /// `[target]`
    pub target: Target,
    /// `[plan]`; `plan.zeta` holds 3 values per arm, [ω_1x, ω_1y, ω_1z, ω_2x, …]
    pub plan: PlanSettings,
    /// `[optimal]`, all defaults when the table is absent
    pub optimal: OptimalSettings,
    /// `optimal.use_urdf_limits` (default false)
    pub use_urdf_limits: bool,
    /// The effective TOML text: the file after the overrides, with `name` filled in when it was
    /// defaulted and `robot.urdf` made absolute, so that the text read from any folder gives
    /// this same scenario back.
    pub source: String,
}

/// The tables a URDF scenario requires; an absent one reads as empty, so the error names its
/// first required key (`target.center is missing`).
const REQUIRED_TABLES: &[&str] = &["robot", "target", "plan"];

/// The planar keys of `[base]` a URDF scenario refuses, and what holds that fact instead.
const PLANAR_BASE_KEYS: &[(&str, &str)] = &[
    ("mass", "the root link's <inertial> in the URDF holds the base's mass"),
    ("inertia", "the root link's <inertial> in the URDF holds the base's inertia tensor"),
    ("attitude_deg", "the base's attitude is base.orientation = [w, x, y, z]"),
];

/// The planar keys of an `[[arms]]` entry a URDF scenario refuses, and what holds that fact.
const PLANAR_ARM_KEYS: &[(&str, &str)] = &[
    ("mount", "the arm's first joint's <origin> in the URDF holds its mount"),
    ("mount_angle_deg", "the arm's first joint's <origin> in the URDF holds its mount"),
    ("links", "the URDF holds the arm's links (<link> <inertial>, <joint> <origin>)"),
    (
        "joint_limits_deg",
        "the URDF holds the joint limits (each revolute joint's <limit>), used when \
         optimal.use_urdf_limits = true",
    ),
];

/// The top level of a URDF scenario.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpatialScenario {
    name: Option<String>,
    description: Option<String>,
    robot: RawRobot,
    #[serde(default)]
    base: RawSpatialBase,
    arms: List<RawSpatialArm>,
    target: RawTarget<Triple, Triple>,
    plan: RawPlan,
    #[serde(default)]
    optimal: RawSpatialOptimal,
}

/// `[optimal]` of a URDF scenario, all absent when the table is: the keys of [`RawOptimal`],
/// in its order, then `use_urdf_limits`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpatialOptimal {
    smoothing: Option<Number>,
    zeta_bound: Option<Number>,
    joint_rate_limit: Option<Number>,
    intervals: Option<Count>,
    degree: Option<Count>,
    max_iterations: Option<Count>,
    tolerance: Option<Number>,
    use_urdf_limits: Option<bool>,
}

impl RawSpatialOptimal {
    /// The keys a planar scenario shares, and `use_urdf_limits` (default false).
    fn split(self) -> (RawOptimal, bool) {
        let RawSpatialOptimal {
            smoothing,
            zeta_bound,
            joint_rate_limit,
            intervals,
            degree,
            max_iterations,
            tolerance,
            use_urdf_limits,
        } = self;
        let shared = RawOptimal {
            smoothing,
            zeta_bound,
            joint_rate_limit,
            intervals,
            degree,
            max_iterations,
            tolerance,
        };
        (shared, use_urdf_limits.unwrap_or(false))
    }
}

/// `[robot]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRobot {
    urdf: String,
}

/// `[base]`, all absent when the table is.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpatialBase {
    position: Option<Triple>,
    orientation: Option<Quaternion>,
}

/// One `[[arms]]` entry of a URDF scenario.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpatialArm {
    tip: String,
    tip_offset: Option<Triple>,
    joint_angles_deg: List<Number>,
}

impl Element for RawSpatialArm {
    const LIST: &'static str = "an array of tables ([[arms]])";
}

/// Validates the (overridden) value tree of a URDF scenario; `origin` is the scenario file,
/// against whose folder `robot.urdf` is resolved.
pub(super) fn from_table(
    mut table: Table,
    default_name: &str,
    origin: &Path,
) -> Result<SpatialScenario> {
    refuse_planar_keys(&table)?;
    let raw: RawSpatialScenario = raw::read_with(&table, REQUIRED_TABLES)?;
    let mut scenario = validate(raw, default_name, origin)?;
    if let Some(Value::Table(robot)) = table.get_mut("robot") {
        let urdf = scenario.urdf.to_string_lossy().into_owned();
        robot.insert("urdf".to_string(), Value::String(urdf));
    }
    scenario.source = super::effective_source(table, &scenario.name, origin)?;
    Ok(scenario)
}

/// A planar key in a URDF scenario names the key and what holds that fact instead.
fn refuse_planar_keys(table: &Table) -> Result<()> {
    let refuse = |key: String, fact: &str| {
        Err(Error::invalid(key, format!("is a planar key; in a URDF scenario {fact}")))
    };
    if let Some(Value::Table(base)) = table.get("base")
        && let Some((key, fact)) = PLANAR_BASE_KEYS.iter().find(|(key, _)| base.contains_key(*key))
    {
        return refuse(format!("base.{key}"), fact);
    }
    if let Some(Value::Array(arms)) = table.get("arms") {
        for (k, arm) in arms.iter().enumerate() {
            if let Value::Table(arm) = arm
                && let Some((key, fact)) =
                    PLANAR_ARM_KEYS.iter().find(|(key, _)| arm.contains_key(*key))
            {
                return refuse(format!("arms.{k}.{key}"), fact);
            }
        }
    }
    Ok(())
}

fn validate(raw: RawSpatialScenario, default_name: &str, origin: &Path) -> Result<SpatialScenario> {
    let name = match raw.name {
        Some(name) => validate::file_name(name)?,
        None => default_name.to_string(),
    };
    let base_position = raw.base.position.map_or([0.0; 3], |p| p.0);
    let base_orientation = orientation(raw.base.orientation)?;

    let arms = raw.arms.0;
    if arms.is_empty() {
        return Err(Error::invalid("arms", "must hold at least one arm"));
    }
    let urdf = urdf_path(&raw.robot.urdf, origin)?;
    let tips: Vec<&str> = arms.iter().map(|a| a.tip.as_str()).collect();
    let robot = UrdfRobot::read(&urdf, &tips).map_err(|e| tip_key(e, &tips))?;
    let mut joint_angles_deg = Vec::with_capacity(robot.joints.len());
    let mut tip_offsets = Vec::with_capacity(arms.len());
    for (k, (arm, chain)) in arms.iter().zip(&robot.arms).enumerate() {
        let angles = validate::numbers(&arm.joint_angles_deg);
        if angles.len() != chain.joints.len() {
            let names: Vec<&str> =
                chain.joints.iter().map(|&j| robot.joints[j].name.as_str()).collect();
            return Err(Error::invalid(
                format!("arms.{k}.joint_angles_deg"),
                format!(
                    "has {} but the chain to tip '{}' has {} ({})",
                    plural(angles.len(), "value"),
                    arm.tip,
                    plural(chain.joints.len(), "movable joint"),
                    names.join(", ")
                ),
            ));
        }
        joint_angles_deg.extend(angles);
        let offset = arm.tip_offset.map_or([0.0; 3], |t| t.0);
        let length = scaled_norm(offset);
        if length > MAX_TIP_OFFSET {
            return Err(Error::invalid(
                format!("arms.{k}.tip_offset"),
                format!(
                    "puts the grasp point {} m from its tip link '{}', more than \
                     {MAX_TIP_OFFSET} m (the grasp point is on the hand)",
                    format_f64(length),
                    arm.tip
                ),
            ));
        }
        tip_offsets.push(offset);
    }
    let theta0: Vec<f64> = joint_angles_deg.iter().map(|d| d.to_radians()).collect();
    check_inertia(&robot, &tip_offsets, &theta0, &urdf)?;

    let target = target(&raw.target, arms.len())?;
    let base = Pose { rotation: quaternion_matrix(base_orientation), translation: base_position };
    check_reach(&robot, &tip_offsets, &target.grapple, &base)?;
    let plan = validate::plan(&raw.plan, arms.len(), 3)?;
    let (raw_optimal, use_urdf_limits) = raw.optimal.split();
    let optimal = validate::optimal(&raw_optimal)?;
    let joint_limits = if use_urdf_limits {
        urdf_limits(&robot, &joint_angles_deg)?
    } else {
        vec![None; joint_angles_deg.len()]
    };

    Ok(SpatialScenario {
        name,
        description: raw.description,
        urdf: std::path::absolute(&urdf).unwrap_or(urdf),
        robot,
        initial: SpatialInitial {
            base_position,
            base_orientation,
            joint_angles: joint_angles_deg.iter().map(|a| a.to_radians()).collect(),
        },
        tip_offsets,
        joint_limits,
        target,
        plan,
        optimal,
        use_urdf_limits,
        source: String::new(),
    })
}

/// `base.orientation`: a quaternion of norm 1 within [`ORIENTATION_NORM_TOLERANCE`],
/// normalized; its sign is kept.
fn orientation(raw: Option<Quaternion>) -> Result<[f64; 4]> {
    let Some(raw) = raw else {
        return Ok([1.0, 0.0, 0.0, 0.0]);
    };
    let q = raw.0;
    let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !((norm - 1.0).abs() <= ORIENTATION_NORM_TOLERANCE) {
        return Err(Error::invalid(
            "base.orientation",
            format!(
                "= [{}, {}, {}, {}] has norm {norm}; a rotation quaternion [w, x, y, z] has \
                 norm 1 (within {ORIENTATION_NORM_TOLERANCE})",
                q[0], q[1], q[2], q[3]
            ),
        ));
    }
    Ok(q.map(|x| x / norm))
}

/// `robot.urdf` against the scenario file's folder (an absolute path stays as it is).
fn urdf_path(urdf: &str, origin: &Path) -> Result<PathBuf> {
    if urdf.trim().is_empty() {
        return Err(Error::invalid("robot.urdf", "must name a URDF file, got an empty string"));
    }
    let folder = origin.parent().unwrap_or(Path::new(""));
    Ok(folder.join(urdf))
}

/// The URDF reader's error about arm k's tip, as an error of the key `arms.k.tip`; any other
/// error as it is.
fn tip_key(error: Error, tips: &[&str]) -> Error {
    if let Error::Urdf { path, element, message } = &error
        && let Some(k) = (0..tips.len()).find(|&k| *element == urdf::tip_element(k, tips[k]))
    {
        return Error::invalid(
            format!("arms.{k}.tip"),
            format!("= {:?} {message} ({})", tips[k], path.display()),
        );
    }
    error
}

/// `[target]`: one grapple point and capture velocity per arm; a capture velocity not given is
/// ω_t × (g_k − c).
fn target(raw: &RawTarget<Triple, Triple>, n_arms: usize) -> Result<Target> {
    let center = raw.center.0;
    let tumble_rate = raw.tumble_rate.map_or([0.0; 3], |w| w.0);
    let (grapple, capture_velocity) = validate::grapple_points(raw, n_arms, |g| {
        cross(tumble_rate, [g[0] - center[0], g[1] - center[1], g[2] - center[2]])
    })?;
    Ok(Target { center, tumble_rate, grapple, capture_velocity })
}

/// Each grapple point must lie within its arm's reach of the arm's joint 1 at t = 0. The reach
/// is an upper bound on how far the grasp point can get from joint 1: the lengths of the
/// chain's joint-to-joint segments (each joint's origin to the next one's, fixed in the body
/// between them) and of the last joint's origin to the grasp point, summed.
fn check_reach(
    robot: &UrdfRobot,
    tip_offsets: &[[f64; 3]],
    grapple: &[[f64; 3]],
    base: &Pose,
) -> Result<()> {
    // a point fixed in a link, in the frame of the link's body
    let in_body = |link: usize, p: [f64; 3]| robot.links[link].in_body.apply(p);
    for (k, ((arm, offset), g)) in robot.arms.iter().zip(tip_offsets).zip(grapple).enumerate() {
        let first = &robot.joints[arm.joints[0]];
        // every joint before the first movable one is fixed: joint 1 is in the base body
        let joint1 = base.apply(in_body(first.parent, first.origin.translation));
        let segments = arm.joints[1..].iter().map(|&j| {
            let joint = &robot.joints[j];
            norm(in_body(joint.parent, joint.origin.translation))
        });
        let reach: f64 = segments.sum::<f64>() + norm(in_body(arm.tip, *offset));
        let distance = scaled_norm([g[0] - joint1[0], g[1] - joint1[1], g[2] - joint1[2]]);
        if distance > reach {
            return Err(Error::invalid(
                format!("target.grapple.{k}"),
                format!(
                    "= [{}, {}, {}] is {} m from joint 1 ('{}') of arms.{k} at t = 0, farther \
                     than the arm's reach {} m (its joint-to-joint segments and the grasp \
                     point's distance from its last joint, summed)",
                    format_f64(g[0]),
                    format_f64(g[1]),
                    format_f64(g[2]),
                    format_fixed(distance, 4),
                    first.name,
                    format_fixed(reach, 4)
                ),
            ));
        }
    }
    Ok(())
}

/// |v|, scaled by its largest component so that no square overflows (a `--set` of 1e300).
fn scaled_norm(v: [f64; 3]) -> f64 {
    let big = v.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if big > 0.0 && big.is_finite() { big * norm(v.map(|c| c / big)) } else { big }
}

/// The URDF `<limit>` of each joint in θ order (`optimal.use_urdf_limits = true`); each must
/// hold its joint's initial angle.
fn urdf_limits(robot: &UrdfRobot, angles_deg: &[f64]) -> Result<Vec<Option<(f64, f64)>>> {
    let mut limits = Vec::with_capacity(angles_deg.len());
    let mut angles = angles_deg.iter();
    for (k, arm) in robot.arms.iter().enumerate() {
        for (i, &j) in arm.joints.iter().enumerate() {
            let joint = &robot.joints[j];
            let Some(&angle) = angles.next() else { break };
            if let Some([lower, upper]) = joint.limits
                && !(lower..=upper).contains(&angle.to_radians())
            {
                return Err(Error::invalid(
                    format!("arms.{k}.joint_angles_deg.{i}"),
                    format!(
                        "= {angle}° is outside the URDF <limit> of joint '{}', [{lower}, \
                         {upper}] rad = [{:.4}°, {:.4}°] (optimal.use_urdf_limits = true)",
                        joint.name,
                        lower.to_degrees(),
                        upper.to_degrees()
                    ),
                ));
            }
            limits.push(joint.limits.map(|[lower, upper]| (lower, upper)));
        }
    }
    Ok(limits)
}

/// The scale-free bound below which a pivot of H(θ0) scaled to a unit diagonal counts as zero.
pub const INERTIA_PIVOT_TOLERANCE: f64 = 1e-12;

/// H(θ0) must be positive definite (docs/spatial.md "The robot: URDF conventions", massless
/// links): every joint's motion, beyond the motions of the joints before it in θ, must move some
/// inertia. Tested scale-free by the Cholesky pivots of D^-1/2 H D^-1/2 (D = diag H), each
/// against [`INERTIA_PIVOT_TOLERANCE`]; a diagonal entry at most that times the largest one is a
/// joint that moves no mass at all. The error names the joint.
fn check_inertia(robot: &UrdfRobot, tips: &[[f64; 3]], theta0: &[f64], urdf: &Path) -> Result<()> {
    use crate::model::{Attitude, Robot, RobotModel};
    let model = Robot::Spatial(crate::model::spatial::SpatialModel::new(robot, tips));
    let mut data = model.empty_data::<f64>();
    model.update(
        &mut data,
        &Attitude::Rotation(quaternion_matrix([1.0, 0.0, 0.0, 0.0])),
        theta0,
        true,
    );
    let h = model.joint_inertia(&data);
    let n = theta0.len();
    let names: Vec<&str> =
        robot.arms.iter().flat_map(|a| &a.joints).map(|&j| robot.joints[j].name.as_str()).collect();
    let err = |i: usize, message: String| Error::Urdf {
        path: urdf.to_path_buf(),
        element: format!("joint '{}'", names[i]),
        message,
    };
    let largest = (0..n).map(|i| h[i * n + i]).fold(0.0, f64::max);
    for i in 0..n {
        if !(h[i * n + i] > INERTIA_PIVOT_TOLERANCE * largest) {
            return Err(err(
                i,
                format!(
                    "moves no mass at the start: its diagonal entry of H(theta0) is {:.3e} kg m^2 against the \
                     largest {largest:.3e} (massless links are allowed, but every joint must carry inertia)",
                    h[i * n + i]
                ),
            ));
        }
    }
    // Cholesky of the unit-diagonal S = D^-1/2 H D^-1/2, lower factor row by row
    let s = |i: usize, j: usize| h[i * n + j] / (h[i * n + i] * h[j * n + j]).sqrt();
    let mut l = vec![0.0; n * n];
    for j in 0..n {
        let pivot = s(j, j) - (0..j).map(|k| l[j * n + k] * l[j * n + k]).sum::<f64>();
        if !(pivot > INERTIA_PIVOT_TOLERANCE) {
            return Err(err(
                j,
                format!(
                    "carries no inertia of its own at the start: its motion moves only what the joints before it \
                     in theta move, so H(theta0) is not positive definite (pivot {pivot:.3e} of H scaled to a unit \
                     diagonal, at most {INERTIA_PIVOT_TOLERANCE:e})"
                ),
            ));
        }
        let d = pivot.sqrt();
        l[j * n + j] = d;
        for i in j + 1..n {
            let x = s(i, j) - (0..j).map(|k| l[i * n + k] * l[j * n + k]).sum::<f64>();
            l[i * n + j] = x / d;
        }
    }
    Ok(())
}
