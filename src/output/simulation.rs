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

use crate::error::{Error, Result};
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
    c.extend(["angular_momentum", "linear_momentum_x", "linear_momentum_y", "ke", "work"].map(String::from));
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

/// Shortest text that reads back as the same f64 (exponent form for very small or large values).
pub fn format_number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&a) { format!("{x}") } else { format!("{x:e}") }
}

fn csv_bytes(header: &[String], rows: impl Iterator<Item = Vec<String>>, path: &Path) -> Result<Vec<u8>> {
    let err = |e: csv::Error| Error::Write { path: path.to_path_buf(), source: std::io::Error::other(e.to_string()) };
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).map_err(err)?;
    for row in rows {
        w.write_record(&row).map_err(err)?;
    }
    w.into_inner().map_err(|e| Error::Write { path: path.to_path_buf(), source: std::io::Error::other(e.to_string()) })
}

/// The bytes of simulation.csv (`path` only names the file in errors).
pub fn simulation_csv(report: &SimulationReport, path: &Path) -> Result<Vec<u8>> {
    let samples = &report.simulation.samples;
    let (n, a) = samples.first().map_or((0, 0), |s| (s.q.len(), s.ee.len()));
    let rows = samples.iter().map(|s| {
        let mut r = vec![format_number(s.t)];
        r.extend(s.q.iter().chain(&s.dq).chain(&s.base).map(|&x| format_number(x)));
        r.extend(s.ee.iter().flatten().map(|&x| format_number(x)));
        r.extend(
            [s.angular_momentum, s.linear_momentum[0], s.linear_momentum[1], s.ke, s.work].map(format_number),
        );
        r
    });
    csv_bytes(&simulation_columns(n, a), rows, path)
}

/// The bytes of verification.csv (`path` only names the file in errors).
pub fn verification_csv(report: &SimulationReport, path: &Path) -> Result<Vec<u8>> {
    let mut row: Vec<String> = report.figures.named().iter().map(|&(_, v)| format_number(v)).collect();
    row.push(report.passed.to_string());
    let header: Vec<String> = VERIFICATION_COLUMNS.iter().map(|s| s.to_string()).collect();
    csv_bytes(&header, std::iter::once(row), path)
}

/// Writes `dir/simulation.csv` and `dir/verification.csv` together: both appear, or neither.
pub fn write_simulation(dir: &Path, report: &SimulationReport) -> Result<()> {
    let (sim, ver) = (dir.join("simulation.csv"), dir.join("verification.csv"));
    let mut batch = Batch::new();
    batch.add(&sim, simulation_csv(report, &sim)?);
    batch.add(&ver, verification_csv(report, &ver)?);
    batch.commit()
}
