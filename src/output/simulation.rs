//! Writing `rpl simulate`'s outputs: `simulation.csv` (the simulated motion at the plan's sample
//! times) and `verification.csv` (one row of figures and `passed`), both atomically, together.
//!
//! simulation.csv columns (SI units): `t, q1..qn, dq1..dqn, base_x, base_y, base_angle, base_vx,
//! base_vy, base_rate, ee1_x, ee1_y, ee1_angle, … (each arm), angular_momentum (N·m·s, about the
//! system CoM), linear_momentum_x, linear_momentum_y (N·s), ke (J), work (J, ∫ Σ τ_i θ̇_i dt)`.
//!
//! verification.csv columns: `attitude_drift, max_base_rate, angular_momentum_drift,
//! linear_momentum_drift, energy_balance_err, capture_pos_err, max_joint_deviation, passed`
//! (`passed` is `true` or `false`). Numbers round-trip f64.

use std::path::Path;

use crate::error::Result;
use crate::output::atomic::Batch;
use crate::simulate::SimulationReport;

/// The column names of simulation.csv for `n` joints and `a` arms.
pub fn simulation_columns(n: usize, a: usize) -> Vec<String> {
    let mut c = vec!["t".to_string()];
    for p in ["q", "dq"] {
        c.extend((1..=n).map(|i| format!("{p}{i}")));
    }
    for s in ["x", "y", "angle", "vx", "vy", "rate"] {
        c.push(format!("base_{s}"));
    }
    for k in 1..=a {
        for s in ["x", "y", "angle"] {
            c.push(format!("ee{k}_{s}"));
        }
    }
    c.extend(
        ["angular_momentum", "linear_momentum_x", "linear_momentum_y", "ke", "work"]
            .map(String::from),
    );
    c
}

/// The column names of verification.csv.
pub const VERIFICATION_COLUMNS: [&str; 8] = [
    "attitude_drift",
    "max_base_rate",
    "angular_momentum_drift",
    "linear_momentum_drift",
    "energy_balance_err",
    "capture_pos_err",
    "max_joint_deviation",
    "passed",
];

use super::csv_io::{format_f64 as format_number, table_bytes};

/// The bytes of simulation.csv.
pub fn simulation_csv(report: &SimulationReport) -> Result<Vec<u8>> {
    let samples = &report.simulation.samples;
    let (n, a) = samples.first().map_or((0, 0), |s| (s.q.len(), s.ee.len()));
    let rows = samples.iter().map(|s| {
        let mut r = vec![format_number(s.t)];
        r.extend(s.q.iter().chain(&s.dq).chain(&s.base).map(|&x| format_number(x)));
        r.extend(s.ee.iter().flatten().map(|&x| format_number(x)));
        r.extend(
            [s.angular_momentum, s.linear_momentum[0], s.linear_momentum[1], s.ke, s.work]
                .map(format_number),
        );
        r
    });
    table_bytes(&simulation_columns(n, a), &rows.collect::<Vec<_>>())
}

/// The bytes of verification.csv.
pub fn verification_csv(report: &SimulationReport) -> Result<Vec<u8>> {
    let mut row: Vec<String> =
        report.figures.named().iter().map(|&(_, v)| format_number(v)).collect();
    row.push(report.passed.to_string());
    let header: Vec<String> = VERIFICATION_COLUMNS.iter().map(|s| s.to_string()).collect();
    table_bytes(&header, &[row])
}

/// Writes `dir/simulation.csv` and `dir/verification.csv` together: both appear, or neither.
pub fn write_simulation(dir: &Path, report: &SimulationReport) -> Result<()> {
    let (sim, ver) = (dir.join("simulation.csv"), dir.join("verification.csv"));
    let mut batch = Batch::new();
    batch.add(&sim, simulation_csv(report)?);
    batch.add(&ver, verification_csv(report)?);
    batch.commit()
}
