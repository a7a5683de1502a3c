//! Independent verification of a plan: integrate the full free-floating dynamics — base x, y,
//! attitude and all joints — driven open-loop by the plan's joint torques, and measure how far the
//! result is from the plan and from the physics (`rpl simulate`, docs/outputs.md#rpl-simulate).
//!
//! * [`kinematics`]: the simulator's own planar kinematics and body Jacobians.
//! * [`dynamics`]: full (x0, y0, φ0, θ) mass matrix from body Jacobians, bias forces from a
//!   recursive Newton–Euler pass, Cholesky forward dynamics — a different route from the
//!   planner's reduced Lagrangian, so that a shared bug cannot hide.
//! * [`integrator`]: DOP853, an adaptive embedded Runge–Kutta 8(5,3) pair.
//! * [`verify`]: the verification figures and their documented tolerances.
//!
//! The state is `(q, q̇, W)` with `q = (x0, y0, φ0, θ)` and the work `W = ∫ Σ τ_i θ̇_i dt`. It
//! starts from the scenario's initial state at rest. Between the plan's samples the torques are
//! interpolated linearly; the integrator integrates each sample interval as one smooth piece and
//! lands on every sample time exactly, where the state is recorded.

pub mod dynamics;
pub mod integrator;
pub mod kinematics;
pub mod verify;

use crate::error::{Error, Result};
use crate::linalg::nan_max;
use crate::model::Model;
use crate::scenario::{Initial, Scenario};
use crate::trajectory::Trajectory;
use dynamics::ForwardDynamics;
use integrator::{Dop853, Dop853Settings, Stats};
use kinematics::{BASE_DOF, Frames, n_coords, point_jacobian, point_velocity};
use verify::{Check, Figures, Tolerances};

/// Settings of a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SimulationSettings {
    /// integrator tolerances (default rtol 1e-12, atol 1e-14)
    pub integrator: Dop853Settings,
    /// tolerances of the figures; `None` means [`Figures::for_step`] of the plan's sample spacing
    pub tolerances: Option<Tolerances>,
}

/// The simulated state at one sample time.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSample {
    /// s
    pub t: f64,
    /// rad, joint angles θ (n)
    pub q: Vec<f64>,
    /// rad/s, θ̇ (n)
    pub dq: Vec<f64>,
    /// base [x (m), y (m), angle (rad), vx (m/s), vy (m/s), rate (rad/s)]
    pub base: [f64; 6],
    /// per arm: end-effector pose [x (m), y (m), angle (rad)]
    pub ee: Vec<[f64; 3]>,
    /// N·m·s, about the system CoM
    pub angular_momentum: f64,
    /// N·s
    pub linear_momentum: [f64; 2],
    /// J
    pub ke: f64,
    /// J, ∫ Σ τ_i θ̇_i dt since t = 0
    pub work: f64,
}

/// A simulated motion and its integrator statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    pub samples: Vec<SimSample>,
    pub stats: Stats,
}

/// The outcome of [`simulate`]: the simulated motion, its figures and their tolerances.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationReport {
    pub simulation: Simulation,
    pub figures: Figures,
    pub tolerances: Tolerances,
    /// every figure against its tolerance, in verification.csv order
    pub checks: Vec<Check>,
    /// true when every check passed
    pub passed: bool,
}

impl SimulationReport {
    /// The failing checks, e.g. `max_joint_deviation = 1.234e-2 exceeds its tolerance 1.000e-4`,
    /// joined by `; `. Empty when the report passed.
    pub fn failure_message(&self) -> String {
        self.checks
            .iter()
            .filter(|c| !c.passed)
            .map(|c| c.to_string())
            .collect::<Vec<_>>()
            .join("; ")
    }

    /// `Ok(())` when passed, else the `verification_failed` error naming each failing figure.
    pub fn to_result(&self) -> Result<()> {
        if self.passed {
            Ok(())
        } else {
            Err(Error::Failed {
                status: "verification_failed".into(),
                message: format!("verification failed: {}", self.failure_message()),
            })
        }
    }
}

/// Joint torques as a function of time, evaluated on one sample interval at a time.
pub trait TorqueSource {
    /// Writes τ(t) (length n) for `t` in sample interval `interval` = [t_i, t_{i+1}].
    fn torque(&self, interval: usize, t: f64, out: &mut [f64]);
}

/// The plan's torques, linear between samples.
#[derive(Debug, Clone, Copy)]
pub struct LinearTorques<'a> {
    pub plan: &'a Trajectory,
    /// factor applied to every torque (1 for the plan as written)
    pub scale: f64,
}

impl TorqueSource for LinearTorques<'_> {
    fn torque(&self, interval: usize, t: f64, out: &mut [f64]) {
        let s = &self.plan.samples;
        let (a, b) = (&s[interval], &s[interval + 1]);
        let w = ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0);
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.scale * (a.tau[i] + w * (b.tau[i] - a.tau[i]));
        }
    }
}

impl<F: Fn(f64, &mut [f64])> TorqueSource for F {
    fn torque(&self, _interval: usize, t: f64, out: &mut [f64]) {
        self(t, out)
    }
}

fn bad_plan(message: String) -> Error {
    Error::invalid("trajectory", message)
}

/// Checks that `plan` fits `model`: n joints, at least 2 samples, finite strictly increasing
/// times, finite joint angles and torques of the right length.
pub fn check_plan(model: &Model, plan: &Trajectory) -> Result<()> {
    let n = model.n_joints();
    if plan.n_joints != n {
        return Err(bad_plan(format!(
            "has {} joints but the scenario's robot has {n}",
            plan.n_joints
        )));
    }
    if plan.n_arms != model.n_arms() {
        return Err(bad_plan(format!(
            "has {} arms but the scenario's robot has {}",
            plan.n_arms,
            model.n_arms()
        )));
    }
    if plan.samples.len() < 2 {
        return Err(bad_plan(format!("has {} samples; at least 2 are needed", plan.samples.len())));
    }
    for (r, s) in plan.samples.iter().enumerate() {
        if s.q.len() != n || s.tau.len() != n {
            return Err(bad_plan(format!("row {r}: expected {n} joint angles and torques")));
        }
        if !s.t.is_finite() || s.q.iter().chain(&s.tau).any(|x| !x.is_finite()) {
            return Err(bad_plan(format!("row {r}: t, q and tau must be finite")));
        }
        if r > 0 && s.t <= plan.samples[r - 1].t {
            return Err(bad_plan(format!("row {r}: times must increase strictly (t = {})", s.t)));
        }
    }
    Ok(())
}

/// Integrates the free-floating dynamics of `model` from `initial` at rest, driven by `torques`,
/// recording the state at each of `times` (strictly increasing, the first is the start time).
pub fn integrate(
    model: &Model,
    initial: &Initial,
    times: &[f64],
    torques: &dyn TorqueSource,
    settings: &Dop853Settings,
) -> Result<Simulation> {
    let n = model.n_joints();
    let nc = n_coords(model);
    if initial.joint_angles.len() != n {
        return Err(Error::invalid(
            "initial.joint_angles",
            format!("has {} angles for {n} joints", initial.joint_angles.len()),
        ));
    }
    let mut y = vec![0.0; 2 * nc + 1];
    y[0] = initial.base_position[0];
    y[1] = initial.base_position[1];
    y[2] = initial.attitude.angle();
    y[BASE_DOF..nc].copy_from_slice(&initial.joint_angles);
    let mut fd = ForwardDynamics::new(model);
    let mut tau = vec![0.0; n];
    let mut stepper = Dop853::new(y.len(), *settings);
    let mut samples = Vec::with_capacity(times.len());
    let mut frames = Frames::default();
    let mut jac = vec![0.0; 3 * nc];
    if let Some(&t0) = times.first() {
        samples.push(record(model, t0, &y, &mut frames, &mut jac));
    }
    for (i, w) in times.windows(2).enumerate() {
        let mut rhs = |t: f64, y: &[f64], dy: &mut [f64]| -> Result<()> {
            torques.torque(i, t, &mut tau);
            let (q, rest) = y.split_at(nc);
            let v = &rest[..nc];
            dy[..nc].copy_from_slice(v);
            fd.accel(model, q, v, &tau, &mut dy[nc..2 * nc])?;
            dy[2 * nc] = tau.iter().zip(&v[BASE_DOF..]).map(|(a, b)| a * b).sum();
            Ok(())
        };
        stepper.integrate(&mut rhs, w[0], w[1], &mut y)?;
        samples.push(record(model, w[1], &y, &mut frames, &mut jac));
    }
    Ok(Simulation { samples, stats: stepper.stats })
}

fn record(model: &Model, t: f64, y: &[f64], frames: &mut Frames, jac: &mut [f64]) -> SimSample {
    let nc = n_coords(model);
    let (q, rest) = y.split_at(nc);
    let v = &rest[..nc];
    frames.update(model, q);
    let ee = (0..model.n_arms())
        .map(|k| [frames.tip[k][0], frames.tip[k][1], frames.tip_angle[k]])
        .collect();
    // (the Jacobian of the base CoM is the identity on its own coordinates)
    point_jacobian(model, frames, None, frames.base, jac);
    let vb = point_velocity(jac, v);
    let mom = dynamics::momentum(model, q, v);
    SimSample {
        t,
        q: q[BASE_DOF..].to_vec(),
        dq: v[BASE_DOF..].to_vec(),
        base: [q[0], q[1], q[2], vb[0], vb[1], vb[2]],
        ee,
        angular_momentum: mom.angular,
        linear_momentum: mom.linear,
        ke: mom.ke,
        work: rest[nc],
    }
}

/// The figures of a simulation against its plan and the grapple points (one per arm).
pub fn figures(
    sim: &Simulation,
    plan: &Trajectory,
    initial: &Initial,
    grapple: &[[f64; 3]],
) -> Figures {
    let s = &sim.samples;
    let fold = |f: &dyn Fn(&SimSample) -> f64| s.iter().map(f).fold(0.0, nan_max);
    let ke0 = s.first().map_or(0.0, |x| x.ke);
    let l0 = s.first().map_or(0.0, |x| x.angular_momentum);
    let ke_peak = fold(&|x| x.ke.abs());
    let capture = match s.last() {
        Some(last) => last
            .ee
            .iter()
            .zip(grapple)
            .flat_map(|(e, g)| [(e[0] - g[0]).abs(), (e[1] - g[1]).abs()])
            .fold(0.0, nan_max),
        None => f64::NAN,
    };
    let deviation = s
        .iter()
        .zip(&plan.samples)
        .flat_map(|(a, b)| a.q.iter().zip(&b.q).map(|(x, y)| (x - y).abs()))
        .fold(0.0, nan_max);
    Figures {
        attitude_drift: fold(&|x| (x.base[2] - initial.attitude.angle()).abs()),
        max_base_rate: fold(&|x| x.base[5].abs()),
        angular_momentum_drift: fold(&|x| (x.angular_momentum - l0).abs()),
        linear_momentum_drift: fold(&|x| x.linear_momentum[0].hypot(x.linear_momentum[1])),
        energy_balance_err: fold(&|x| (x.work - (x.ke - ke0)).abs()) / ke_peak.max(1e-300),
        capture_pos_err: capture,
        max_joint_deviation: deviation,
    }
}

/// Simulates `plan` on `scenario`'s robot from its initial state at rest, driven by the plan's
/// torques (linear between samples) scaled by `torque_scale` (1 for verification), and checks the
/// figures against their tolerances. Errors: a plan that does not fit the robot (bad input), or a
/// numerical breakdown (`numerical_error`). A plan that fails its checks is *not* an error here:
/// see [`SimulationReport::passed`] and [`SimulationReport::to_result`].
pub fn simulate_scaled(
    scenario: &Scenario,
    plan: &Trajectory,
    torque_scale: f64,
    settings: &SimulationSettings,
) -> Result<SimulationReport> {
    let model = scenario.robot.planar_for("rpl simulate")?;
    check_plan(model, plan)?;
    if scenario.target.grapple.len() != model.n_arms() {
        return Err(Error::invalid(
            "target.grapple",
            format!("has {} points for {} arms", scenario.target.grapple.len(), model.n_arms()),
        ));
    }
    let times: Vec<f64> = plan.samples.iter().map(|s| s.t).collect();
    let source = LinearTorques { plan, scale: torque_scale };
    let simulation = integrate(model, &scenario.initial, &times, &source, &settings.integrator)?;
    let figures = figures(&simulation, plan, &scenario.initial, &scenario.target.grapple);
    // the largest sample spacing decides the interpolation error
    let h = times.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    let tolerances = settings.tolerances.unwrap_or_else(|| Figures::for_step(h));
    let checks = figures.checks(&tolerances);
    let passed = checks.iter().all(|c| c.passed);
    Ok(SimulationReport { simulation, figures, tolerances, checks, passed })
}

/// [`simulate_scaled`] with the plan's torques as written: what `rpl simulate` and
/// `rpl plan --verify` run.
pub fn simulate(
    scenario: &Scenario,
    plan: &Trajectory,
    settings: &SimulationSettings,
) -> Result<SimulationReport> {
    simulate_scaled(scenario, plan, 1.0, settings)
}
