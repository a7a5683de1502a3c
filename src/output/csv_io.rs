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

use std::path::Path;

use crate::error::Error;
use crate::trajectory::Sample;

/// Reads a trajectory.csv written by `rpl plan`: the joint and arm counts follow from the `q*`
/// and `zeta*` columns, and every column of interface.md must be present.
pub fn read_trajectory(path: &Path) -> Result<Trajectory> {
    let syntax = |message: String| Error::Syntax { path: path.to_path_buf(), message };
    let bytes = std::fs::read(path).map_err(|source| Error::Read { path: path.to_path_buf(), source })?;
    let mut reader = csv::ReaderBuilder::new().has_headers(true).trim(csv::Trim::All).from_reader(&bytes[..]);
    let headers: Vec<String> = reader.headers().map_err(|e| syntax(e.to_string()))?.iter().map(String::from).collect();
    let count = |prefix: &str| (1..).take_while(|i| headers.iter().any(|h| *h == format!("{prefix}{i}"))).count();
    let (n, a) = (count("q"), count("zeta"));
    let col = |name: &str| -> Result<usize> {
        headers.iter().position(|h| h == name).ok_or_else(|| syntax(format!("missing column {name}")))
    };
    let cols = |prefix: &str, m: usize| -> Result<Vec<usize>> { (1..=m).map(|i| col(&format!("{prefix}{i}"))).collect() };
    let (iq, idq, iddq, itau, izeta) = (cols("q", n)?, cols("dq", n)?, cols("ddq", n)?, cols("tau", n)?, cols("zeta", a)?);
    let ibase: Vec<usize> =
        ["x", "y", "angle", "vx", "vy", "rate"].iter().map(|s| col(&format!("base_{s}"))).collect::<Result<_>>()?;
    let iee: Vec<Vec<usize>> = (1..=a)
        .map(|k| ["x", "y", "angle", "vx", "vy", "rate"].iter().map(|s| col(&format!("ee{k}_{s}"))).collect())
        .collect::<Result<_>>()?;
    let (it, ike, ipow, ien) = (col("t")?, col("ke")?, col("power")?, col("energy")?);
    let mut samples = Vec::new();
    for (r, record) in reader.records().enumerate() {
        let record = record.map_err(|e| syntax(e.to_string()))?;
        let get = |c: usize| -> Result<f64> {
            let field = record.get(c).unwrap_or("");
            field.parse::<f64>().map_err(|_| syntax(format!("row {}: column {} is not a number: {field:?}", r + 1, headers[c])))
        };
        let many = |cs: &[usize]| -> Result<Vec<f64>> { cs.iter().map(|&c| get(c)).collect() };
        let six = |cs: &[usize]| -> Result<[f64; 6]> {
            let v = many(cs)?;
            Ok([v[0], v[1], v[2], v[3], v[4], v[5]])
        };
        samples.push(Sample {
            t: get(it)?,
            q: many(&iq)?,
            dq: many(&idq)?,
            ddq: many(&iddq)?,
            tau: many(&itau)?,
            zeta: many(&izeta)?,
            base: six(&ibase)?,
            ee: iee.iter().map(|cs| six(cs)).collect::<Result<_>>()?,
            ke: get(ike)?,
            power: get(ipow)?,
            energy: get(ien)?,
        });
    }
    Ok(Trajectory { n_joints: n, n_arms: a, samples })
}
