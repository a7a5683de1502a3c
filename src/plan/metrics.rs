//! The figures every run reports (docs/model.md §7): trapezoid integrals over the output samples,
//! peaks over the samples, capture errors at T, and the bound checks of docs/model.md §6.

use super::PlannerKind;
use crate::reactionless::Problem;
use crate::trajectory::{Status, Summary, Trajectory};

/// Which cost the `objective` column holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Objective {
    /// ke_integral (nominal, local)
    KeIntegral,
    /// ke_integral + this extra term (optimal: w ∫‖ζ̈‖² dt)
    Plus(f64),
}

pub use crate::linalg::nan_max;

/// The first non-finite value of a plan or its summary, described (column and time), if any.
pub fn non_finite(out: &super::PlanOutput) -> Option<String> {
    for s in &out.trajectory.samples {
        let groups: [(&str, &[f64]); 7] = [
            ("q", &s.q),
            ("dq", &s.dq),
            ("ddq", &s.ddq),
            ("tau", &s.tau),
            ("zeta", &s.zeta),
            ("base", &s.base),
            ("ke/power/energy", &[s.t, s.ke, s.power, s.energy]),
        ];
        for (name, values) in groups {
            if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                return Some(format!("{name} is {v} at t = {} s", s.t));
            }
        }
        if let Some(v) = s.ee.iter().flatten().find(|v| !v.is_finite()) {
            return Some(format!("an end-effector value is {v} at t = {} s", s.t));
        }
    }
    let r = &out.summary;
    let figures = [
        ("objective", r.objective),
        ("ke_integral", r.ke_integral),
        ("actuator_energy", r.actuator_energy),
        ("peak_power", r.peak_power),
        ("final_ke", r.final_ke),
        ("max_base_rate", r.max_base_rate),
        ("capture_pos_err", r.capture_pos_err),
        ("capture_vel_err", r.capture_vel_err),
        ("peak_joint_rate", r.peak_joint_rate),
    ];
    figures
        .iter()
        .find_map(|(name, v)| v.filter(|x| !x.is_finite()).map(|x| format!("{name} is {x}")))
}

/// Trapezoid integral of `f` over the samples.
pub fn trapezoid(t: &Trajectory, f: impl Fn(&crate::trajectory::Sample) -> f64) -> f64 {
    t.samples.windows(2).map(|w| 0.5 * (w[1].t - w[0].t) * (f(&w[0]) + f(&w[1]))).sum()
}

/// The summary row of a written plan. A plan that breaks a bound has status `limit_violated`
/// whatever its planner's own `status` (when that was a success).
pub fn summarize(
    problem: &Problem,
    planner: PlannerKind,
    status: Status,
    traj: &Trajectory,
    objective: Objective,
    iterations: usize,
    solve_seconds: f64,
) -> Summary {
    let ke_integral = trapezoid(traj, |s| s.ke);
    let actuator_energy = traj.samples.last().map_or(0.0, |s| s.energy);
    let peak = |f: &dyn Fn(&crate::trajectory::Sample) -> f64| {
        traj.samples.iter().map(f).fold(0.0, nan_max)
    };
    let peak_power = peak(&|s| s.power.abs());
    let max_base_rate = peak(&|s| s.base[5].abs());
    let peak_joint_rate = peak(&|s| s.dq.iter().fold(0.0, |m: f64, v| nan_max(m, v.abs())));
    let (mut pos_err, mut vel_err, mut final_ke) = (0.0f64, 0.0f64, 0.0);
    if let Some(last) = traj.samples.last() {
        final_ke = last.ke;
        let target = &problem.scenario.target;
        for (k, ee) in last.ee.iter().enumerate() {
            for axis in 0..2 {
                pos_err = pos_err.max((ee[axis] - target.grapple[k][axis]).abs());
                vel_err = vel_err.max((ee[3 + axis] - target.capture_velocity[k][axis]).abs());
            }
        }
    }
    let objective = match objective {
        Objective::KeIntegral => ke_integral,
        Objective::Plus(extra) => ke_integral + extra,
    };
    let status = match bound_violation(problem, traj) {
        Some(_) if status.is_success() => Status::LimitViolated,
        _ => status,
    };
    Summary {
        scenario: problem.scenario.name.clone(),
        planner,
        status,
        horizon: problem.horizon,
        objective: Some(objective),
        ke_integral: Some(ke_integral),
        actuator_energy: Some(actuator_energy),
        peak_power: Some(peak_power),
        final_ke: Some(final_ke),
        max_base_rate: Some(max_base_rate),
        capture_pos_err: Some(pos_err),
        capture_vel_err: Some(vel_err),
        peak_joint_rate: Some(peak_joint_rate),
        solve_seconds,
        iterations,
    }
}

/// The summary row of a run that produced no plan.
pub fn failed(
    problem: &Problem,
    planner: PlannerKind,
    status: Status,
    iterations: usize,
    solve_seconds: f64,
) -> Summary {
    let name = &problem.scenario.name;
    Summary::failed(name, planner, status, problem.horizon, iterations, solve_seconds)
}

/// Slack allowed on every bound (docs/model.md §6): 1e-9 + 1e-6·bound.
pub fn bound_slack(bound: f64) -> f64 {
    1e-9 + 1e-6 * bound.abs()
}

/// The first bound the plan breaks beyond the slack of docs/model.md §6, described for the user:
/// joint angle limits, `optimal.zeta_bound` and `optimal.joint_rate_limit`, at every sample.
pub fn bound_violation(problem: &Problem, traj: &Trajectory) -> Option<String> {
    let sc = problem.scenario;
    for s in &traj.samples {
        for (j, lim) in sc.joint_limits.iter().enumerate() {
            if let Some((lo, hi)) = *lim {
                let q = s.q[j];
                if q < lo - bound_slack(lo) || q > hi + bound_slack(hi) {
                    return Some(format!(
                        "joint q{} = {:.6}° leaves its limits [{:.3}°, {:.3}°] at t = {:.4} s",
                        j + 1,
                        q.to_degrees(),
                        lo.to_degrees(),
                        hi.to_degrees(),
                        s.t
                    ));
                }
            }
        }
        if let Some(b) = sc.optimal.zeta_bound {
            for (k, z) in s.zeta.iter().enumerate() {
                if z.abs() > b + bound_slack(b) {
                    return Some(format!(
                        "zeta{} = {z:.9} breaks optimal.zeta_bound = {b} at t = {:.4} s",
                        k + 1,
                        s.t
                    ));
                }
            }
        }
        if let Some(b) = sc.optimal.joint_rate_limit {
            for (j, v) in s.dq.iter().enumerate() {
                if v.abs() > b + bound_slack(b) {
                    return Some(format!(
                        "dq{} = {v:.9} rad/s breaks optimal.joint_rate_limit = {b} at t = {:.4} s",
                        j + 1,
                        s.t
                    ));
                }
            }
        }
    }
    None
}
