//! Validation of values: the pass over the raw structs (whose shape and types serde has already
//! checked, see `raw.rs`) that applies every rule of docs/scenario.md and builds the typed
//! [`Scenario`]. Each message names the full dotted key (`arms.1.links.2.mass must be > 0`).
//! Degrees become radians here, and every default of docs/scenario.md is filled in here.
//!
//! The values are checked in the order docs/scenario.md gives: `name`, `base`, `arms` (in
//! order, link by link), `target` (including reach), `plan`, `optimal`.
//!
//! A URDF scenario (`spatial.rs`) shares the rules of `name`, `[plan]` (with ζ̇ of 3 values per
//! arm), `[optimal]` and the per-arm counts of `[target]` through the `pub(super)` functions here.

use super::raw::{Count, List, Number, Pair, RawArm, RawBase, RawLink, RawOptimal, RawPlan};
use super::raw::{RawScenario, RawTarget, Vector};
use super::{DEFAULT_DEPENDENT_THRESHOLD, DEFAULT_JACOBIAN_THRESHOLD, DEFAULT_ZETA_LAW_THRESHOLD};
use super::{Initial, OptimalSettings, PlanSettings, Scenario, Target, plural};
use crate::error::{Error, Result};
use crate::model::{Arm, Attitude, Base, Link, Model, Robot};
use crate::output::csv_io::{format_f64, format_fixed};

/// The fewest links an arm may have (docs/scenario.md, `arms.k.links`).
const MIN_LINKS: usize = 3;
/// Upper bound on `plan.samples` (and its default), so no input can ask for an absurd allocation.
pub(super) const MAX_SAMPLES: usize = 1_000_000;
/// The longest horizon (s): 10⁷ integration steps of 0.01 s (docs/scenario.md, `plan.horizon`),
/// about 28 hours of motion. Beyond it a plan would run for hours; the scenario is refused.
pub(super) const MAX_HORIZON: f64 = 1e5;
/// Upper bound on `optimal.intervals`.
pub(super) const MAX_INTERVALS: usize = 100_000;
/// Upper bound on `optimal.max_iterations`.
pub(super) const MAX_ITERATIONS: usize = 1_000_000;
/// The largest |angle| of a planar `_deg` key (docs/scenario.md, "Validation"): a link's absolute
/// angle is the f64 sum φ0 + β_k + θ_1 + … + θ_j (docs/scenario.md, `arms.k.mount_angle_deg`),
/// and beside a far larger term the joint angles round away (at 1e300° all of them do).
const MAX_ANGLE_DEG: f64 = 1e6;
/// m, the longest link (docs/scenario.md, "Validation"): the model squares lengths (inertias,
/// the momentum rows of C), and beyond this they overflow or bury the other links' rows in
/// round-off.
const MAX_LENGTH: f64 = 1e6;

/// Validates the raw scenario into a [`Scenario`]; `source` is left empty for the caller to fill.
pub(super) fn scenario(raw: RawScenario, default_name: &str) -> Result<Scenario> {
    let name = match raw.name {
        Some(name) => file_name(name)?,
        None => default_name.to_string(),
    };
    let (base, base_position, base_attitude) = base(&raw.base)?;
    let arms = arms(raw.arms)?;
    let mut model_arms = Vec::with_capacity(arms.len());
    let mut joint_angles = Vec::new();
    let mut joint_limits = Vec::new();
    for parsed in arms {
        joint_angles.extend(parsed.angles);
        joint_limits.extend(parsed.limits);
        model_arms.push(parsed.arm);
    }
    let target = target(&raw.target, model_arms.len())?;
    check_reach(&model_arms, &target.grapple, base_position, base_attitude)?;
    let plan = plan(&raw.plan, model_arms.len(), 1)?;
    let optimal = optimal(&raw.optimal)?;
    Ok(Scenario {
        name,
        description: raw.description,
        robot: Robot::Planar(Model::new(base, model_arms)),
        initial: Initial {
            base_position: [base_position[0], base_position[1], 0.0],
            attitude: Attitude::Angle(base_attitude),
            joint_angles,
        },
        joint_limits,
        target,
        plan,
        optimal,
        source: String::new(),
    })
}

/// `[base]`: the body, its position and its attitude (radians) at t = 0.
fn base(raw: &RawBase) -> Result<(Base, [f64; 2], f64)> {
    let body = Base {
        mass: positive(raw.mass, "base.mass")?,
        inertia: positive(raw.inertia, "base.inertia")?,
    };
    let position = raw.position.map_or([0.0, 0.0], |p| p.0);
    let attitude = raw.attitude_deg.map_or(Ok(0.0), |a| angle(a, "base.attitude_deg"))?;
    Ok((body, position, attitude))
}

/// One validated `[[arms]]` entry with its initial angles and limits (radians).
struct ParsedArm {
    arm: Arm,
    angles: Vec<f64>,
    limits: Vec<Option<(f64, f64)>>,
}

/// `arms`: at least one arm, each validated in order.
fn arms(raw: List<RawArm>) -> Result<Vec<ParsedArm>> {
    if raw.0.is_empty() {
        return Err(Error::invalid("arms", "must hold at least one arm"));
    }
    raw.0.into_iter().enumerate().map(|(k, arm)| self::arm(arm, k)).collect()
}

/// `arms.k`: its links, then its initial joint angles and their limits.
fn arm(raw: RawArm, k: usize) -> Result<ParsedArm> {
    let key = format!("arms.{k}");
    let links_key = format!("{key}.links");
    if raw.links.0.len() < MIN_LINKS {
        return Err(Error::invalid(
            &links_key,
            format!(
                "has {} but an arm needs at least {MIN_LINKS}",
                plural(raw.links.0.len(), "link")
            ),
        ));
    }
    let links = raw
        .links
        .0
        .iter()
        .enumerate()
        .map(|(j, l)| link(l, &format!("{links_key}.{j}")))
        .collect::<Result<Vec<Link>>>()?;

    let angles_key = format!("{key}.joint_angles_deg");
    let angles_deg = numbers(&raw.joint_angles_deg);
    if angles_deg.len() != links.len() {
        return Err(Error::invalid(
            &angles_key,
            format!(
                "has {} but the arm has {}",
                plural(angles_deg.len(), "value"),
                plural(links.len(), "link")
            ),
        ));
    }
    for (j, &a) in raw.joint_angles_deg.0.iter().enumerate() {
        angle(a, &format!("{angles_key}.{j}"))?;
    }
    let limits = match &raw.joint_limits_deg {
        None => vec![None; links.len()],
        Some(limits) => joint_limits(&vectors(limits), &angles_deg, &key)?,
    };
    let mount_angle = match raw.mount_angle_deg {
        Some(a) => angle(a, &format!("{key}.mount_angle_deg"))?,
        None => 0.0,
    };
    Ok(ParsedArm {
        arm: Arm {
            name: raw.name.unwrap_or_else(|| format!("arm{}", k + 1)),
            mount: raw.mount.0,
            mount_angle,
            links,
        },
        angles: angles_deg.iter().map(|a| a.to_radians()).collect(),
        limits,
    })
}

/// `arms.k.links.j`: mass, length and inertia > 0, the CoM on the link.
fn link(raw: &RawLink, key: &str) -> Result<Link> {
    let mass = positive(raw.mass, &format!("{key}.mass"))?;
    let length = positive(raw.length, &format!("{key}.length"))?;
    if length > MAX_LENGTH {
        return Err(Error::invalid(
            format!("{key}.length"),
            format!(
                "= {} m is longer than {} m, the longest link the model computes with (its \
                 squares would overflow or drown the other links in round-off)",
                format_f64(length),
                format_f64(MAX_LENGTH)
            ),
        ));
    }
    let inertia = positive(raw.inertia, &format!("{key}.inertia"))?;
    let com = match raw.com {
        Some(Number(com)) if !(0.0..=length).contains(&com) => {
            return Err(Error::invalid(
                format!("{key}.com"),
                format!(
                    "= {} is outside [0, length] = [0, {}]",
                    format_f64(com),
                    format_f64(length)
                ),
            ));
        }
        Some(Number(com)) => com,
        None => length / 2.0,
    };
    Ok(Link { mass, length, inertia, com })
}

/// `arms.k.joint_limits_deg` (degrees), one pair per joint with lower < upper, each holding the
/// joint's initial angle; returned in radians.
fn joint_limits(
    limits_deg: &[[f64; 2]],
    angles_deg: &[f64],
    arm_key: &str,
) -> Result<Vec<Option<(f64, f64)>>> {
    let limits_key = format!("{arm_key}.joint_limits_deg");
    if limits_deg.len() != angles_deg.len() {
        return Err(Error::invalid(
            &limits_key,
            format!(
                "has {} but the arm has {}",
                plural(limits_deg.len(), "limit"),
                plural(angles_deg.len(), "link")
            ),
        ));
    }
    for (j, &[lower, upper]) in limits_deg.iter().enumerate() {
        if lower >= upper {
            return Err(Error::invalid(
                format!("{limits_key}.{j}"),
                format!(
                    "lower limit {}° must be below the upper limit {}°",
                    format_f64(lower),
                    format_f64(upper)
                ),
            ));
        }
    }
    for (j, (&angle, &[lower, upper])) in angles_deg.iter().zip(limits_deg).enumerate() {
        if angle < lower || angle > upper {
            return Err(Error::invalid(
                format!("{arm_key}.joint_angles_deg.{j}"),
                format!(
                    "= {}° is outside joint_limits_deg.{j} [{}°, {}°]",
                    format_f64(angle),
                    format_f64(lower),
                    format_f64(upper)
                ),
            ));
        }
    }
    Ok(limits_deg
        .iter()
        .map(|[lower, upper]| Some((lower.to_radians(), upper.to_radians())))
        .collect())
}

/// `[target]`: one grapple point (and capture velocity) per arm. A capture velocity not given is
/// the target's rigid rotation at the grapple point, ω_t·(−(g_y − c_y), g_x − c_x).
fn target(raw: &RawTarget<Pair, Number>, n_arms: usize) -> Result<Target> {
    let center = raw.center.0;
    let tumble_rate = raw.tumble_rate.map_or(0.0, |r| r.0);
    let (grapple, capture_velocity) = grapple_points(raw, n_arms, |g| {
        [-tumble_rate * (g[1] - center[1]), tumble_rate * (g[0] - center[0])]
    })?;
    let lift = |v: Vec<[f64; 2]>| v.into_iter().map(|[x, y]| [x, y, 0.0]).collect();
    Ok(Target {
        center: [center[0], center[1], 0.0],
        tumble_rate: [0.0, 0.0, tumble_rate],
        grapple: lift(grapple),
        capture_velocity: lift(capture_velocity),
    })
}

/// One `N`-vector per arm.
type PerArm<const N: usize> = Vec<[f64; N]>;

/// `target.grapple` and `target.capture_velocity`, one per arm each; a capture velocity not
/// given is `rotation(g)` at each grapple point g.
pub(super) fn grapple_points<const N: usize, R>(
    raw: &RawTarget<Vector<N>, R>,
    n_arms: usize,
    rotation: impl Fn(&[f64; N]) -> [f64; N],
) -> Result<(PerArm<N>, PerArm<N>)> {
    let grapple = vectors(&raw.grapple);
    per_arm(grapple.len(), n_arms, "target.grapple", "point")?;
    let capture_velocity = match &raw.capture_velocity {
        Some(velocities) => {
            let velocities = vectors(velocities);
            per_arm(velocities.len(), n_arms, "target.capture_velocity", "velocity")?;
            velocities
        }
        None => grapple.iter().map(rotation).collect(),
    };
    Ok((grapple, capture_velocity))
}

/// Each grapple point must lie within its arm's total length of the arm's joint 1 at t = 0
/// (joint 1 at `base.position + R(attitude)·mount`).
fn check_reach(
    arms: &[Arm],
    grapple: &[[f64; 3]],
    base_position: [f64; 2],
    base_attitude: f64,
) -> Result<()> {
    let (sin, cos) = base_attitude.sin_cos();
    for (k, (arm, g)) in arms.iter().zip(grapple).enumerate() {
        let [mx, my] = arm.mount;
        let joint1 =
            [base_position[0] + cos * mx - sin * my, base_position[1] + sin * mx + cos * my];
        let distance = (g[0] - joint1[0]).hypot(g[1] - joint1[1]);
        let reach: f64 = arm.links.iter().map(|l| l.length).sum();
        if distance > reach {
            return Err(Error::invalid(
                format!("target.grapple.{k}"),
                format!(
                    "= [{}, {}] is {} m from joint 1 of arms.{k} at t = 0, farther than the \
                     arm's total length {} m",
                    format_f64(g[0]),
                    format_f64(g[1]),
                    format_fixed(distance, 4),
                    format_f64(reach)
                ),
            ));
        }
    }
    Ok(())
}

/// `[plan]`: the horizon and what every planner shares; `plan.zeta` holds `per_arm` values per
/// arm (1 planar, 3 in a URDF scenario).
pub(super) fn plan(raw: &RawPlan, n_arms: usize, per_arm: usize) -> Result<PlanSettings> {
    let horizon = positive(raw.horizon, "plan.horizon")?;
    if horizon > MAX_HORIZON {
        return Err(Error::invalid(
            "plan.horizon",
            format!(
                "= {} s is longer than {MAX_HORIZON} s (10^7 integration steps of 0.01 s)",
                format_f64(horizon)
            ),
        ));
    }
    let samples = match &raw.samples {
        Some(samples) => integer(samples, "plan.samples", 2, MAX_SAMPLES)?,
        None => default_samples(horizon)?,
    };
    let zeta = match &raw.zeta {
        Some(zeta) => {
            let zeta = numbers(zeta);
            zeta_count(zeta.len(), n_arms, per_arm)?;
            zeta
        }
        None => vec![0.0; n_arms * per_arm],
    };
    let feedback_gain = match raw.feedback_gain {
        Some(Number(gain)) if gain < 0.0 => {
            return Err(Error::invalid("plan.feedback_gain", "must be ≥ 0"));
        }
        Some(Number(gain)) => gain,
        None => 2.0,
    };
    Ok(PlanSettings {
        horizon,
        samples,
        zeta,
        feedback_gain,
        jacobian_threshold: fraction(
            raw.jacobian_threshold,
            "plan.jacobian_threshold",
            DEFAULT_JACOBIAN_THRESHOLD,
        )?,
        dependent_threshold: fraction(
            raw.dependent_threshold,
            "plan.dependent_threshold",
            DEFAULT_DEPENDENT_THRESHOLD,
        )?,
        zeta_law_threshold: fraction(
            raw.zeta_law_threshold,
            "plan.zeta_law_threshold",
            DEFAULT_ZETA_LAW_THRESHOLD,
        )?,
    })
}

/// `plan.zeta`'s length: one value per arm, or `per_arm` values per arm.
fn zeta_count(len: usize, n_arms: usize, per_arm: usize) -> Result<()> {
    if per_arm == 1 {
        return self::per_arm(len, n_arms, "plan.zeta", "value");
    }
    if len != n_arms * per_arm {
        return Err(Error::invalid(
            "plan.zeta",
            format!(
                "has {} but needs {}: {per_arm} per arm for {}",
                plural(len, "value"),
                n_arms * per_arm,
                plural(n_arms, "arm")
            ),
        ));
    }
    Ok(())
}

/// `plan.samples` when not given: round(100·horizon) + 1, at least 2 and at most
/// [`MAX_SAMPLES`].
fn default_samples(horizon: f64) -> Result<usize> {
    let samples = (100.0 * horizon).round() + 1.0;
    if samples > MAX_SAMPLES as f64 {
        return Err(Error::invalid(
            "plan.samples",
            format!(
                "defaults to round(100·horizon) + 1 = {samples}, above the limit \
                 {MAX_SAMPLES}; give plan.samples explicitly"
            ),
        ));
    }
    // Within [2, MAX_SAMPLES] here: horizon > 0 gives at least 1 + round(>0) ≥ 1, and the max
    // below keeps a tiny horizon at 2 samples.
    Ok((samples as usize).max(2))
}

/// rad/s, the largest `optimal.zeta_bound`. No plan comes near it (a hand turning at 1e6 rad/s),
/// and the SQP's QP rows of a bound far beyond every ζ̇ (1e10 rad/s) no longer let it converge:
/// a user after no bound leaves the key out.
pub const MAX_ZETA_BOUND: f64 = 1e6;

/// `[optimal]`: the optimal planner's problem and solver settings (`use_urdf_limits` is the
/// caller's).
pub(super) fn optimal(raw: &RawOptimal) -> Result<OptimalSettings> {
    let optional = |x: Option<Number>, key: &str| x.map(|x| positive(x, key)).transpose();
    Ok(OptimalSettings {
        smoothing: optional(raw.smoothing, "optimal.smoothing")?,
        zeta_bound: match optional(raw.zeta_bound, "optimal.zeta_bound")? {
            Some(b) if b > MAX_ZETA_BOUND => {
                return Err(Error::invalid(
                    "optimal.zeta_bound",
                    format!(
                        "must be at most {MAX_ZETA_BOUND:e} rad/s, got {b:e} (leave the key out for no bound)"
                    ),
                ));
            }
            b => b,
        },
        joint_rate_limit: optional(raw.joint_rate_limit, "optimal.joint_rate_limit")?,
        intervals: match &raw.intervals {
            Some(n) => integer(n, "optimal.intervals", 1, MAX_INTERVALS)?,
            None => 30,
        },
        degree: match &raw.degree {
            Some(n) => integer_in(n, "optimal.degree", 1, 8)?,
            None => 3,
        },
        max_iterations: match &raw.max_iterations {
            Some(n) => integer(n, "optimal.max_iterations", 1, MAX_ITERATIONS)?,
            None => 100,
        },
        tolerance: optional(raw.tolerance, "optimal.tolerance")?.unwrap_or(1e-8),
    })
}

/// An angle in degrees of at most [`MAX_ANGLE_DEG`] in size, in radians.
fn angle(Number(deg): Number, key: &str) -> Result<f64> {
    if deg.abs() > MAX_ANGLE_DEG {
        return Err(Error::invalid(
            key,
            format!(
                "= {}° is beyond ±{}°, the largest angle the model computes with (the joint \
                 angles added to it would round away)",
                format_f64(deg),
                format_f64(MAX_ANGLE_DEG)
            ),
        ));
    }
    Ok(deg.to_radians())
}

/// A number > 0.
fn positive(Number(x): Number, key: &str) -> Result<f64> {
    if x <= 0.0 {
        return Err(Error::invalid(key, "must be > 0"));
    }
    Ok(x)
}

/// An optional number in (0, 1), with its default.
fn fraction(x: Option<Number>, key: &str, default: f64) -> Result<f64> {
    match x {
        None => Ok(default),
        Some(Number(x)) if x <= 0.0 || x >= 1.0 => Err(Error::invalid(key, "must be > 0 and < 1")),
        Some(Number(x)) => Ok(x),
    }
}

/// An integer ≥ `min` and at most `cap` (a sanity cap); a float with an integral value passes.
fn integer(n: &Count, key: &str, min: usize, cap: usize) -> Result<usize> {
    let x = n.value;
    if x.fract() != 0.0 || x < min as f64 {
        return Err(Error::invalid(key, format!("must be an integer ≥ {min}, got {}", n.shown)));
    }
    if x > cap as f64 {
        return Err(Error::invalid(key, format!("must be at most {cap}, got {}", n.shown)));
    }
    // Integral and within [min, cap], so the conversion is exact.
    Ok(x as usize)
}

/// An integer in `min..=max`; a float with an integral value is accepted.
fn integer_in(n: &Count, key: &str, min: usize, max: usize) -> Result<usize> {
    let x = n.value;
    if x.fract() != 0.0 || x < min as f64 || x > max as f64 {
        return Err(Error::invalid(
            key,
            format!("must be an integer from {min} to {max}, got {}", n.shown),
        ));
    }
    Ok(x as usize)
}

/// The scenario name names the output folder `out/<name>`, so it must be a plain file name.
pub(super) fn file_name(name: String) -> Result<String> {
    if name.trim().is_empty()
        || name == "."
        || name == ".."
        || name.contains(['/', '\\'])
        || name.chars().any(char::is_control)
    {
        return Err(Error::invalid(
            "name",
            format!("must be a plain, non-empty file name (no / or \\), got {name:?}"),
        ));
    }
    Ok(name)
}

pub(super) fn numbers(list: &List<Number>) -> Vec<f64> {
    list.0.iter().map(|n| n.0).collect()
}

pub(super) fn vectors<const N: usize>(list: &List<Vector<N>>) -> Vec<[f64; N]> {
    list.0.iter().map(|p| p.0).collect()
}

/// A list that holds one `what` per arm.
pub(super) fn per_arm(len: usize, n_arms: usize, key: &str, what: &str) -> Result<()> {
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
