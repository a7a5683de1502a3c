//! TEMPORARY minimal writer, replaced by the output layer's csv_io at merge.
use crate::error::Result;
use crate::trajectory::{Summary, Trajectory, trajectory_columns};

pub fn trajectory_bytes(t: &Trajectory) -> Result<Vec<u8>> {
    let mut s = trajectory_columns(t.n_joints, t.n_arms).join(",");
    s.push('\n');
    for r in &t.samples {
        let mut v = vec![r.t];
        for p in [&r.q, &r.dq, &r.ddq, &r.tau, &r.zeta] { v.extend(p.iter()); }
        v.extend(r.base);
        for e in &r.ee { v.extend(e); }
        v.extend([r.ke, r.power, r.energy]);
        s.push_str(&v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(","));
        s.push('\n');
    }
    Ok(s.into_bytes())
}

pub fn summary_bytes(rows: &[Summary]) -> Result<Vec<u8>> {
    let mut s = Summary::COLUMNS.join(",");
    s.push('\n');
    let f = |x: Option<f64>| x.map(|v| v.to_string()).unwrap_or_default();
    for r in rows {
        s.push_str(&format!("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.scenario, r.planner, r.status, r.horizon,
            f(r.objective), f(r.ke_integral), f(r.actuator_energy), f(r.peak_power), f(r.final_ke), f(r.max_base_rate),
            f(r.capture_pos_err), f(r.capture_vel_err), f(r.peak_joint_rate), r.solve_seconds, r.iterations));
    }
    Ok(s.into_bytes())
}
