//! A planned (or simulated) motion sampled on the output grid, and the per-run summary figures.
//! Planners fill these; the output layer writes them as `trajectory.csv` and `summary.csv`
//! (docs/outputs.md), and reads them back for `compare`, `plot` and `simulate`.

/// One row of trajectory.csv. SI units: s, rad, rad/s, rad/s², N·m, m, m/s, J, W.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// s
    pub t: f64,
    /// rad, joint angles θ (n)
    pub q: Vec<f64>,
    /// rad/s, θ̇ (n)
    pub dq: Vec<f64>,
    /// rad/s², θ̈, the exact time derivative of the planned rates (n)
    pub ddq: Vec<f64>,
    /// N·m, joint torques from the free-floating inverse dynamics (n)
    pub tau: Vec<f64>,
    /// rad/s, the ζ̇ the planner used (A)
    pub zeta: Vec<f64>,
    /// base [x (m), y (m), angle (rad), vx (m/s), vy (m/s), rate ω0 (rad/s)]
    pub base: [f64; 6],
    /// per arm: end-effector [x, y, angle, vx, vy, rate]
    pub ee: Vec<[f64; 6]>,
    /// J, system kinetic energy
    pub ke: f64,
    /// W, Σ τ_i θ̇_i
    pub power: f64,
    /// J, cumulative ∫ Σ|τ_i θ̇_i| dt (trapezoid)
    pub energy: f64,
}

/// A whole sampled motion: `samples` rows evenly spaced from t = 0 to t = T inclusive.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    pub n_joints: usize,
    pub n_arms: usize,
    pub samples: Vec<Sample>,
}

/// One row of summary.csv (docs/outputs.md#summarycsv). Numeric fields are `None` for a run that
/// failed before it produced a plan; they are written as empty fields, never as NaN.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub scenario: String,
    pub planner: String,
    /// `ok`, `converged`, `max_iterations`, `infeasible`, `numerical_error`, `singular_jacobian`,
    /// `singular_dependent` or `limit_violated`
    pub status: String,
    /// s
    pub horizon: f64,
    /// the planner's cost: J of docs/model.md §6 for optimal, ke_integral otherwise
    pub objective: Option<f64>,
    /// J·s
    pub ke_integral: Option<f64>,
    /// J
    pub actuator_energy: Option<f64>,
    /// W
    pub peak_power: Option<f64>,
    /// J
    pub final_ke: Option<f64>,
    /// rad/s
    pub max_base_rate: Option<f64>,
    /// m
    pub capture_pos_err: Option<f64>,
    /// m/s
    pub capture_vel_err: Option<f64>,
    /// rad/s
    pub peak_joint_rate: Option<f64>,
    /// s, wall time of the planner
    pub solve_seconds: f64,
    /// SQP iterations (0 for planners without iterations)
    pub iterations: usize,
}

impl Summary {
    /// The row of a run that produced no figures: its status, empty numeric fields.
    pub fn failed(scenario: &str, planner: &str, status: &str, horizon: f64, iterations: usize, solve_seconds: f64) -> Summary {
        Summary {
            scenario: scenario.to_string(),
            planner: planner.to_string(),
            status: status.to_string(),
            horizon,
            objective: None,
            ke_integral: None,
            actuator_energy: None,
            peak_power: None,
            final_ke: None,
            max_base_rate: None,
            capture_pos_err: None,
            capture_vel_err: None,
            peak_joint_rate: None,
            solve_seconds,
            iterations,
        }
    }

    /// The column names of summary.csv, in order.
    pub const COLUMNS: [&'static str; 15] = [
        "scenario",
        "planner",
        "status",
        "horizon",
        "objective",
        "ke_integral",
        "actuator_energy",
        "peak_power",
        "final_ke",
        "max_base_rate",
        "capture_pos_err",
        "capture_vel_err",
        "peak_joint_rate",
        "solve_seconds",
        "iterations",
    ];
}

/// The column names of trajectory.csv for `n` joints and `a` arms, in order
/// (docs/outputs.md#trajectorycsv).
pub fn trajectory_columns(n: usize, a: usize) -> Vec<String> {
    let mut c = vec!["t".to_string()];
    for p in ["q", "dq", "ddq", "tau"] {
        c.extend((1..=n).map(|i| format!("{p}{i}")));
    }
    c.extend((1..=a).map(|k| format!("zeta{k}")));
    for s in ["x", "y", "angle", "vx", "vy", "rate"] {
        c.push(format!("base_{s}"));
    }
    for k in 1..=a {
        for s in ["x", "y", "angle", "vx", "vy", "rate"] {
            c.push(format!("ee{k}_{s}"));
        }
    }
    c.extend(["ke", "power", "energy"].map(String::from));
    c
}
