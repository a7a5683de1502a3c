//! Writing `rpl simulate`'s outputs: `simulation.csv` (the simulated motion at the plan's sample
//! times) and `verification.csv` (one row of figures and `passed`), both atomically, together.
//!
//! simulation.csv columns (SI units, docs/outputs.md): `t, q1..qn, dq1..dqn`, then for a planar
//! robot `base_x, base_y, base_angle, base_vx, base_vy, base_rate, ee1_x, ee1_y, ee1_angle, …
//! (each arm), angular_momentum (N·m·s, about the system CoM), linear_momentum_x,
//! linear_momentum_y (N·s)`, and for a spatial robot `base_x, base_y, base_z, base_qw, base_qx,
//! base_qy, base_qz, base_vx, base_vy, base_vz, base_wx, base_wy, base_wz, ee1_x, ee1_y, ee1_z,
//! ee1_qw, ee1_qx, ee1_qy, ee1_qz, … (each arm), angular_momentum_x, _y, _z,
//! linear_momentum_x, _y, _z`; last `ke (J), work (J, ∫ Σ τ_i θ̇_i dt)`.
//!
//! verification.csv columns: `attitude_drift, max_base_rate, angular_momentum_drift,
//! linear_momentum_drift, energy_balance_err, capture_pos_err, max_joint_deviation, passed`
//! (`passed` is `true` or `false`). Numbers round-trip f64.

use std::path::{Path, PathBuf};

use crate::error::Result;
use crate::output::atomic::Batch;
use crate::simulate::SimulationReport;
use crate::trajectory::Space;

/// The column names of simulation.csv for `n` joints and `a` arms of a robot of kind `space`.
pub fn simulation_columns(n: usize, a: usize, space: Space) -> Vec<String> {
    let mut c = vec!["t".to_string()];
    for p in ["q", "dq"] {
        c.extend((1..=n).map(|i| format!("{p}{i}")));
    }
    c.extend(space.frame_columns().iter().map(|s| format!("base_{s}")));
    let ee: &[&str] = match space {
        Space::Planar => &["x", "y", "angle"],
        Space::Spatial => &["x", "y", "z", "qw", "qx", "qy", "qz"],
    };
    for k in 1..=a {
        c.extend(ee.iter().map(|s| format!("ee{k}_{s}")));
    }
    let momentum: &[&str] = match space {
        Space::Planar => &["angular_momentum", "linear_momentum_x", "linear_momentum_y"],
        Space::Spatial => &[
            "angular_momentum_x",
            "angular_momentum_y",
            "angular_momentum_z",
            "linear_momentum_x",
            "linear_momentum_y",
            "linear_momentum_z",
        ],
    };
    c.extend(momentum.iter().map(|s| s.to_string()));
    c.extend(["ke", "work"].map(String::from));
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
    let sim = &report.simulation;
    let (n, a) = sim.samples.first().map_or((0, 0), |s| (s.q.len(), s.ee.len()));
    let rows = sim.samples.iter().map(|s| {
        let mut r = vec![format_number(s.t)];
        r.extend(s.q.iter().chain(&s.dq).chain(&s.base).map(|&x| format_number(x)));
        r.extend(s.ee.iter().flatten().map(|&x| format_number(x)));
        let (l, p) = (s.angular_momentum, s.linear_momentum);
        let momentum = match sim.space {
            Space::Planar => vec![l[2], p[0], p[1]],
            Space::Spatial => vec![l[0], l[1], l[2], p[0], p[1], p[2]],
        };
        r.extend(momentum.into_iter().chain([s.ke, s.work]).map(format_number));
        r
    });
    table_bytes(&simulation_columns(n, a, sim.space), &rows.collect::<Vec<_>>())
}

/// The bytes of verification.csv.
pub fn verification_csv(report: &SimulationReport) -> Result<Vec<u8>> {
    let mut row: Vec<String> =
        report.figures.named().iter().map(|&(_, v)| format_number(v)).collect();
    row.push(report.passed.to_string());
    let header: Vec<String> = VERIFICATION_COLUMNS.iter().map(|s| s.to_string()).collect();
    table_bytes(&header, &[row])
}

/// `dir/simulation.csv` and `dir/verification.csv`, the files [`write_simulation`] writes.
pub fn paths(dir: &Path) -> [PathBuf; 2] {
    [dir.join("simulation.csv"), dir.join("verification.csv")]
}

/// Writes `dir/simulation.csv` and `dir/verification.csv` together: both appear, or neither.
pub fn write_simulation(dir: &Path, report: &SimulationReport) -> Result<()> {
    let [sim, ver] = paths(dir);
    let mut batch = Batch::new();
    batch.add(&sim, simulation_csv(report)?);
    batch.add(&ver, verification_csv(report)?);
    batch.commit()
}
