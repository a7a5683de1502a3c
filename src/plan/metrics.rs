//! The figures every run reports (docs/model.md §7): trapezoid integrals over the output samples,
//! peaks over the samples, capture errors at T, and the bound checks of docs/model.md §6.

use super::PlannerKind;
use crate::output::csv_io::format_f64;
use crate::reactionless::Problem;
use crate::trajectory::{Sample, Status, Summary, Trajectory};

/// Which cost the `objective` column holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Objective {
    /// ke_integral (nominal, local)
    KeIntegral,
    /// ke_integral + this extra term (optimal: w ∫‖ζ̈‖² dt)
    Plus(f64),
}

pub use crate::linalg::nan_max;

/// The figures of a plan and its checks, accumulated row by row as the rows pass in time order:
/// the trapezoid ∫KE, the peaks, the last row (capture errors, final KE, actuator energy), the
/// first non-finite value, the first broken bound and the largest excesses over the joint-angle
/// and joint-rate bounds. Every figure is computed with the same floating-point operations in
/// the same order as over the whole [`Trajectory`] ([`summarize`] is this over its samples).
#[derive(Debug, Clone)]
pub struct Figures {
    rows: usize,
    /// Σ of the trapezoids so far (from −0, as `Iterator::sum`)
    ke_integral: f64,
    /// t and KE of the last row
    prev: Option<(f64, f64)>,
    peak_power: f64,
    max_base_rate: f64,
    peak_joint_rate: f64,
    final_ke: f64,
    actuator_energy: f64,
    last_ee: Vec<f64>,
    non_finite: Option<String>,
    violation: Option<String>,
    angle_excess: f64,
    rate_excess: f64,
}

impl Default for Figures {
    fn default() -> Figures {
        Figures {
            rows: 0,
            ke_integral: -0.0,
            prev: None,
            peak_power: 0.0,
            max_base_rate: 0.0,
            peak_joint_rate: 0.0,
            final_ke: 0.0,
            actuator_energy: 0.0,
            last_ee: Vec::new(),
            non_finite: None,
            violation: None,
            angle_excess: 0.0,
            rate_excess: 0.0,
        }
    }
}

impl Figures {
    /// The figures of the samples of `traj`.
    pub fn of(problem: &Problem, traj: &Trajectory) -> Figures {
        let mut f = Figures::default();
        for s in &traj.samples {
            f.add(problem, s);
        }
        f
    }

    /// Takes in the next row.
    pub fn add(&mut self, problem: &Problem, s: &Sample) {
        if let Some((tp, kp)) = self.prev {
            self.ke_integral += 0.5 * (s.t - tp) * (kp + s.ke);
        }
        self.prev = Some((s.t, s.ke));
        self.rows += 1;
        self.peak_power = nan_max(self.peak_power, s.power.abs());
        self.max_base_rate = nan_max(self.max_base_rate, problem.space().angular_speed(s.base()));
        let joint_rate = s.dq().iter().fold(0.0, |m: f64, v| nan_max(m, v.abs()));
        self.peak_joint_rate = nan_max(self.peak_joint_rate, joint_rate);
        self.final_ke = s.ke;
        self.actuator_energy = s.energy;
        self.last_ee.clear();
        self.last_ee.extend_from_slice(s.ee_values());
        if self.non_finite.is_none() {
            self.non_finite = sample_non_finite(s);
        }
        if self.violation.is_none() {
            self.violation = sample_violation(problem, s);
        }
        for (q, lim) in s.q().iter().zip(&problem.scenario.joint_limits) {
            if let Some((lo, hi)) = *lim {
                if q - hi > self.angle_excess {
                    self.angle_excess = q - hi;
                }
                if lo - q > self.angle_excess {
                    self.angle_excess = lo - q;
                }
            }
        }
        if let Some(l) = problem.scenario.optimal.joint_rate_limit {
            for v in s.dq() {
                self.rate_excess = self.rate_excess.max(v.abs() - l);
            }
        }
    }

    /// Rows taken in.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The trapezoid ∫KE dt over the rows (J·s).
    pub fn ke_integral(&self) -> f64 {
        self.ke_integral
    }

    /// The first non-finite value of the rows, described (column group and time).
    pub fn non_finite(&self) -> Option<&str> {
        self.non_finite.as_deref()
    }

    /// The first bound the rows break (as [`bound_violation`]).
    pub fn bound_violation(&self) -> Option<&str> {
        self.violation.as_deref()
    }

    /// How far the rows exceed the joint-angle limits (rad) and `optimal.joint_rate_limit`
    /// (rad/s): 0 when within.
    pub fn excess(&self) -> (f64, f64) {
        (self.angle_excess, self.rate_excess)
    }

    /// The summary row of the plan. A plan that breaks a bound has status `limit_violated`
    /// whatever its planner's own `status` (when that was a success).
    pub fn summary(
        &self,
        problem: &Problem,
        planner: PlannerKind,
        status: Status,
        objective: Objective,
        iterations: usize,
        solve_seconds: f64,
    ) -> Summary {
        let ke_integral = self.ke_integral;
        let (mut pos_err, mut vel_err) = (0.0f64, 0.0f64);
        let target = &problem.scenario.target;
        let space = problem.space();
        for (k, ee) in self.last_ee.chunks_exact(space.frame_len()).enumerate() {
            for (x, g) in space.position(ee).iter().zip(&target.grapple[k]) {
                pos_err = pos_err.max((x - g).abs());
            }
            for (v, c) in space.velocity(ee).iter().zip(&target.capture_velocity[k]) {
                vel_err = vel_err.max((v - c).abs());
            }
        }
        let objective = match objective {
            Objective::KeIntegral => ke_integral,
            Objective::Plus(extra) => ke_integral + extra,
        };
        let status = match self.violation {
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
            actuator_energy: Some(self.actuator_energy),
            peak_power: Some(self.peak_power),
            final_ke: Some(self.final_ke),
            max_base_rate: Some(self.max_base_rate),
            capture_pos_err: Some(pos_err),
            capture_vel_err: Some(vel_err),
            peak_joint_rate: Some(self.peak_joint_rate),
            solve_seconds,
            iterations,
        }
    }
}

/// The first non-finite value of one row, described (column group and time), if any.
fn sample_non_finite(s: &Sample) -> Option<String> {
    let groups: [(&str, &[f64]); 7] = [
        ("q", s.q()),
        ("dq", s.dq()),
        ("ddq", s.ddq()),
        ("tau", s.tau()),
        ("zeta", s.zeta()),
        ("base", s.base()),
        ("ke/power/energy", &[s.t, s.ke, s.power, s.energy]),
    ];
    for (name, values) in groups {
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Some(format!("{name} is {v} at t = {} s", s.t));
        }
    }
    if let Some(v) = s.ee_values().iter().find(|v| !v.is_finite()) {
        return Some(format!("an end-effector value is {v} at t = {} s", s.t));
    }
    None
}

/// The first non-finite value of a plan's rows or its summary, described (column and time), if
/// any.
pub fn non_finite(out: &super::PlanOutput) -> Option<String> {
    if let Some(what) = out.figures.non_finite() {
        return Some(what.to_string());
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
pub fn trapezoid(t: &Trajectory, f: impl Fn(&Sample) -> f64) -> f64 {
    t.samples.windows(2).map(|w| 0.5 * (w[1].t - w[0].t) * (f(&w[0]) + f(&w[1]))).sum()
}

/// The summary row of a plan held whole ([`Figures::summary`] of its samples).
pub fn summarize(
    problem: &Problem,
    planner: PlannerKind,
    status: Status,
    traj: &Trajectory,
    objective: Objective,
    iterations: usize,
    solve_seconds: f64,
) -> Summary {
    Figures::of(problem, traj).summary(
        problem,
        planner,
        status,
        objective,
        iterations,
        solve_seconds,
    )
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
    traj.samples.iter().find_map(|s| sample_violation(problem, s))
}

/// The first bound one row breaks ([`bound_violation`]).
fn sample_violation(problem: &Problem, s: &Sample) -> Option<String> {
    let sc = problem.scenario;
    for (j, lim) in sc.joint_limits.iter().enumerate() {
        if let Some((lo, hi)) = *lim {
            let q = s.q()[j];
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
        for (k, z) in s.zeta().iter().enumerate() {
            if z.abs() > b + bound_slack(b) {
                return Some(format!(
                    "zeta{} = {z:.9} breaks optimal.zeta_bound = {} at t = {:.4} s",
                    k + 1,
                    format_f64(b),
                    s.t
                ));
            }
        }
    }
    if let Some(b) = sc.optimal.joint_rate_limit {
        for (j, v) in s.dq().iter().enumerate() {
            if v.abs() > b + bound_slack(b) {
                return Some(format!(
                    "dq{} = {v:.9} rad/s breaks optimal.joint_rate_limit = {} at t = {:.4} s",
                    j + 1,
                    format_f64(b),
                    s.t
                ));
            }
        }
    }
    None
}
