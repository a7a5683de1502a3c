//! Shared test fixtures: the paper scenario of docs/model.md §8 built in code (independent of the
//! TOML loader), and small numeric helpers.
#![allow(dead_code)]

use rpl::model::{Arm, Base, Link, Model};
use rpl::scenario::{
    DEFAULT_DEPENDENT_THRESHOLD, DEFAULT_JACOBIAN_THRESHOLD, DEFAULT_ZETA_LAW_THRESHOLD,
};
use rpl::scenario::{Initial, OptimalSettings, PlanSettings, Scenario, Target};

pub fn link() -> Link {
    Link { mass: 10.0, length: 1.0, inertia: 1.05, com: 0.5 }
}

/// Builds a scenario from arms given as (mount, initial joint angles in degrees, links).
pub fn scenario_with(
    arms: Vec<([f64; 2], Vec<f64>, Vec<Link>)>,
    grapple: Vec<[f64; 2]>,
    center: [f64; 2],
    tumble: f64,
) -> Scenario {
    let mut angles = Vec::new();
    let mut model_arms = Vec::new();
    for (k, (mount, deg, links)) in arms.into_iter().enumerate() {
        angles.extend(deg.iter().map(|d| d.to_radians()));
        model_arms.push(Arm { name: format!("arm{}", k + 1), mount, mount_angle: 0.0, links });
    }
    let model = Model::new(Base { mass: 500.0, inertia: 83.61 }, model_arms);
    let initial = Initial {
        base_position: [0.0; 3],
        attitude: rpl::model::Attitude::Angle(0.0),
        joint_angles: angles,
    };
    scenario_for(model, initial, grapple, center, tumble)
}

/// A scenario for `model` starting at `initial`, with the default settings of docs/scenario.md
/// (T = 30 s, 3001 samples, ζ̇ = 0, K = 2, no bounds) and tumble-derived capture velocities.
pub fn scenario_for(
    model: Model,
    initial: Initial,
    grapple: Vec<[f64; 2]>,
    center: [f64; 2],
    tumble: f64,
) -> Scenario {
    let n = model.n_joints();
    let a = model.n_arms();
    let capture_velocity = grapple
        .iter()
        .map(|g| [-tumble * (g[1] - center[1]), tumble * (g[0] - center[0]), 0.0])
        .collect();
    let grapple = grapple.into_iter().map(|[x, y]| [x, y, 0.0]).collect();
    Scenario {
        name: "test".into(),
        description: None,
        source: String::new(),
        robot: rpl::model::Robot::Planar(model),
        initial,
        joint_limits: vec![None; n],
        target: Target {
            center: [center[0], center[1], 0.0],
            tumble_rate: [0.0, 0.0, tumble],
            grapple,
            capture_velocity,
        },
        plan: PlanSettings {
            horizon: 30.0,
            samples: 3001,
            zeta: vec![0.0; a],
            feedback_gain: 2.0,
            jacobian_threshold: DEFAULT_JACOBIAN_THRESHOLD,
            dependent_threshold: DEFAULT_DEPENDENT_THRESHOLD,
            zeta_law_threshold: DEFAULT_ZETA_LAW_THRESHOLD,
        },
        optimal: OptimalSettings {
            smoothing: Some(10.0),
            zeta_bound: None,
            joint_rate_limit: None,
            intervals: 30,
            degree: 3,
            max_iterations: 100,
            tolerance: 1e-8,
        },
    }
}

/// The paper's scenario (docs/model.md §8).
pub fn paper() -> Scenario {
    scenario_with(
        vec![
            ([0.5, 0.5], vec![80.0, -30.0, -30.0], vec![link(), link(), link()]),
            ([0.5, -0.5], vec![-100.0, 60.0, 100.0], vec![link(), link(), link()]),
        ],
        vec![[2.0, 1.5], [2.0, 0.5]],
        [2.0, 1.0],
        0.02,
    )
}

pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Every file under `dir`, recursively (nothing when it does not exist).
pub fn files_under(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(files_under(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}
