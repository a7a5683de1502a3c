//! Independent verification of a plan: integrate the full free-floating dynamics — base
//! position, attitude and all joints — driven open-loop by the plan's joint torques, and measure
//! how far the result is from the plan and from the physics (`rpl simulate`,
//! docs/verification.md).
//!
//! * [`kinematics`]: the simulator's own planar kinematics and body Jacobians.
//! * [`dynamics`]: full (x0, y0, φ0, θ) mass matrix from body Jacobians, bias forces from a
//!   recursive Newton–Euler pass, Cholesky forward dynamics — a different route from the
//!   planner's reduced Lagrangian, so that a shared bug cannot hide.
//! * [`spatial`]: the same for a spatial (URDF) robot, read from its URDF description: full
//!   (6 + n) mass matrix, Newton–Euler bias, the base attitude kept on SO(3).
//! * [`integrator`]: DOP853, an adaptive embedded Runge–Kutta 8(5,3) pair.
//! * [`verify`]: the verification figures and their documented tolerances.
//!
//! Both kinds of robot are a [`Plant`]: its state vector, right-hand side and recorded sample.
//! One sample loop ([`drive`]) integrates either, one torque interpolation ([`LinearTorques`])
//! drives it, and one set of figures ([`figures`]) measures it. The planar state is `(q, q̇, W)`
//! with `q = (x0, y0, φ0, θ)` and the work `W = ∫ Σ τ_i θ̇_i dt`; the spatial one is in
//! [`spatial`]'s docs. A plan's simulation starts from the scenario's initial state at rest.
//! Between the plan's samples the torques are interpolated linearly; the integrator integrates
//! each sample interval as one smooth piece and lands on every sample time exactly, where the
//! state is recorded.

pub mod dynamics;
pub mod integrator;
pub mod kinematics;
pub mod spatial;
pub mod verify;

use crate::error::{Error, Result};
use crate::linalg::nan_max;
use crate::model::Model;
use crate::scenario::{AnyScenario, Initial, Scenario, SpatialScenario};
use crate::trajectory::{Space, Trajectory};
use dynamics::ForwardDynamics;
use integrator::{Dop853, Dop853Settings, Stats};
use kinematics::{BASE_DOF, Frames, n_coords, point_jacobian, point_velocity};
use spatial::kinematics::{SpatialRobot, rotation_angle};
use spatial::{SpatialPlant, SpatialStart};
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
    /// the base's frame, in the columns of [`Space::frame_columns`]: planar [x (m), y (m),
    /// angle (rad), vx (m/s), vy (m/s), rate (rad/s)] of its CoM; spatial [x, y, z (m), qw, qx,
    /// qy, qz, vx, vy, vz (m/s), wx, wy, wz (rad/s)] of the root frame, velocities in W
    pub base: Vec<f64>,
    /// per arm, the end-effector's pose: planar [x (m), y (m), angle (rad)]; spatial [x, y, z (m)
    /// of the grasp point, qw, qx, qy, qz of the tip link]
    pub ee: Vec<Vec<f64>>,
    /// N·m·s, about the system CoM (planar: (0, 0, L))
    pub angular_momentum: [f64; 3],
    /// N·s (planar: z = 0)
    pub linear_momentum: [f64; 3],
    /// J
    pub ke: f64,
    /// J, ∫ Σ τ_i θ̇_i dt since t = 0
    pub work: f64,
}

/// A simulated motion and its integrator statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// the kind of robot, which decides the layout of [`SimSample::base`] and [`SimSample::ee`]
    pub space: Space,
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
            *o = self.scale * (a.tau()[i] + w * (b.tau()[i] - a.tau()[i]));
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
    check_plan_for(Space::Planar, model.n_joints(), model.n_arms(), plan)
}

/// [`check_plan`] for a robot of kind `space` with `n` joints and `arms` arms.
pub fn check_plan_for(space: Space, n: usize, arms: usize, plan: &Trajectory) -> Result<()> {
    if plan.space != space {
        let kind = |s: Space| match s {
            Space::Planar => "planar",
            Space::Spatial => "spatial",
        };
        return Err(bad_plan(format!(
            "is a {} plan (base_{} columns) but the scenario's robot is {}",
            kind(plan.space),
            if plan.space == Space::Planar { "angle" } else { "qw" },
            kind(space)
        )));
    }
    if plan.n_joints != n {
        return Err(bad_plan(format!(
            "has {} joints but the scenario's robot has {n}",
            plan.n_joints
        )));
    }
    if plan.n_arms != arms {
        return Err(bad_plan(format!(
            "has {} arms but the scenario's robot has {arms}",
            plan.n_arms
        )));
    }
    if plan.samples.len() < 2 {
        return Err(bad_plan(format!("has {} samples; at least 2 are needed", plan.samples.len())));
    }
    for (r, s) in plan.samples.iter().enumerate() {
        // sample r is on line r + 2 of trajectory.csv, its header being line 1, as the CSV
        // reader numbers lines (docs/outputs.md, trajectory.csv)
        let line = r + 2;
        if s.q().len() != n || s.tau().len() != n {
            return Err(bad_plan(format!("line {line}: expected {n} joint angles and torques")));
        }
        if !s.t.is_finite() || s.q().iter().chain(s.tau()).any(|x| !x.is_finite()) {
            return Err(bad_plan(format!("line {line}: t, q and tau must be finite")));
        }
        if r > 0 && s.t <= plan.samples[r - 1].t {
            return Err(bad_plan(format!(
                "line {line}: times must increase strictly (t = {})",
                crate::output::csv_io::format_f64(s.t)
            )));
        }
    }
    Ok(())
}

/// A free-floating robot as the sample loop sees it: a state vector `y` (whose last entry is the
/// work W), its time derivative for given joint torques, and the sample recorded from it.
pub(crate) trait Plant {
    /// The kind of robot, which decides the layout of the recorded frames.
    fn space(&self) -> Space;

    /// `dy = f(y, τ)`.
    fn rhs(&mut self, y: &[f64], tau: &[f64], dy: &mut [f64]) -> Result<()>;

    /// Called at the end of every sample interval, before the sample is recorded: a plant whose
    /// state uses a local chart moves it here (the spatial attitude).
    fn end_interval(&mut self, _y: &mut [f64]) {}

    /// The sample at time `t` from state `y`.
    fn record(&mut self, t: f64, y: &[f64]) -> SimSample;
}

/// The sample loop: integrates `plant` from state `y` at `times[0]`, driven by `torques` (n
/// joints), recording the state at each of `times` (strictly increasing).
fn drive(
    plant: &mut dyn Plant,
    mut y: Vec<f64>,
    n: usize,
    times: &[f64],
    torques: &dyn TorqueSource,
    settings: &Dop853Settings,
) -> Result<Simulation> {
    let mut tau = vec![0.0; n];
    let mut stepper = Dop853::new(y.len(), *settings);
    let mut samples = Vec::with_capacity(times.len());
    if let Some(&t0) = times.first() {
        samples.push(plant.record(t0, &y));
    }
    for (i, w) in times.windows(2).enumerate() {
        let mut rhs = |t: f64, y: &[f64], dy: &mut [f64]| -> Result<()> {
            torques.torque(i, t, &mut tau);
            plant.rhs(y, &tau, dy)
        };
        stepper.integrate(&mut rhs, w[0], w[1], &mut y)?;
        plant.end_interval(&mut y);
        samples.push(plant.record(w[1], &y));
    }
    Ok(Simulation { space: plant.space(), samples, stats: stepper.stats })
}

/// The [`Plant`] of a planar robot: `y = (q, q̇, W)`, `q = (x0, y0, φ0, θ)`.
struct PlanarPlant<'a> {
    model: &'a Model,
    fd: ForwardDynamics,
    frames: Frames,
    jac: Vec<f64>,
}

impl Plant for PlanarPlant<'_> {
    fn space(&self) -> Space {
        Space::Planar
    }

    fn rhs(&mut self, y: &[f64], tau: &[f64], dy: &mut [f64]) -> Result<()> {
        let nc = n_coords(self.model);
        let (q, rest) = y.split_at(nc);
        let v = &rest[..nc];
        dy[..nc].copy_from_slice(v);
        self.fd.accel(self.model, q, v, tau, &mut dy[nc..2 * nc])?;
        dy[2 * nc] = tau.iter().zip(&v[BASE_DOF..]).map(|(a, b)| a * b).sum();
        Ok(())
    }

    fn record(&mut self, t: f64, y: &[f64]) -> SimSample {
        let (model, frames, jac) = (self.model, &mut self.frames, &mut self.jac);
        let nc = n_coords(model);
        let (q, rest) = y.split_at(nc);
        let v = &rest[..nc];
        frames.update(model, q);
        let ee = (0..model.n_arms())
            .map(|k| vec![frames.tip[k][0], frames.tip[k][1], frames.tip_angle[k]])
            .collect();
        // (the Jacobian of the base CoM is the identity on its own coordinates)
        point_jacobian(model, frames, None, frames.base, jac);
        let vb = point_velocity(jac, v);
        let mom = dynamics::momentum(model, q, v);
        SimSample {
            t,
            q: q[BASE_DOF..].to_vec(),
            dq: v[BASE_DOF..].to_vec(),
            base: vec![q[0], q[1], q[2], vb[0], vb[1], vb[2]],
            ee,
            angular_momentum: [0.0, 0.0, mom.angular],
            linear_momentum: [mom.linear[0], mom.linear[1], 0.0],
            ke: mom.ke,
            work: rest[nc],
        }
    }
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
    let mut plant = PlanarPlant {
        model,
        fd: ForwardDynamics::new(model),
        frames: Frames::default(),
        jac: vec![0.0; 3 * nc],
    };
    drive(&mut plant, y, n, times, torques, settings)
}

/// Integrates the free-floating dynamics of the spatial `robot` from `start`, driven by
/// `torques`, recording the state at each of `times` (strictly increasing, the first is the
/// start time).
pub fn integrate_spatial(
    robot: &SpatialRobot,
    start: &SpatialStart,
    times: &[f64],
    torques: &dyn TorqueSource,
    settings: &Dop853Settings,
) -> Result<Simulation> {
    let (mut plant, y) = SpatialPlant::new(robot, start)?;
    drive(&mut plant, y, robot.n_joints, times, torques, settings)
}

/// rad, the rotation between two base frames of kind `space`: |Δφ0| planar, the angle of the
/// relative rotation of the quaternions spatial.
fn attitude_change(space: Space, a: &[f64], b: &[f64]) -> f64 {
    match space {
        Space::Planar => (b[2] - a[2]).abs(),
        Space::Spatial => {
            let q = |f: &[f64]| {
                nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(
                    f[3], f[4], f[5], f[6],
                ))
            };
            rotation_angle(&q(a), &q(b))
        }
    }
}

/// ‖x‖ by `hypot`, exact when components are zero (planar vectors have z = 0).
fn norm3(x: [f64; 3]) -> f64 {
    x[0].hypot(x[1]).hypot(x[2])
}

/// The figures of a simulation against its plan and the grapple points (one per arm).
pub fn figures(sim: &Simulation, plan: &Trajectory, grapple: &[[f64; 3]]) -> Figures {
    let s = &sim.samples;
    let space = sim.space;
    let fold = |f: &dyn Fn(&SimSample) -> f64| s.iter().map(f).fold(0.0, nan_max);
    let ke0 = s.first().map_or(0.0, |x| x.ke);
    let l0 = s.first().map_or([0.0; 3], |x| x.angular_momentum);
    let ke_peak = fold(&|x| x.ke.abs());
    let capture = match s.last() {
        Some(last) => last
            .ee
            .iter()
            .zip(grapple)
            .flat_map(|(e, g)| space.position(e).iter().zip(g).map(|(a, b)| (a - b).abs()))
            .fold(0.0, nan_max),
        None => f64::NAN,
    };
    let deviation = s
        .iter()
        .zip(&plan.samples)
        .flat_map(|(a, b)| a.q.iter().zip(b.q()).map(|(x, y)| (x - y).abs()))
        .fold(0.0, nan_max);
    let attitude = match s.first() {
        Some(first) => fold(&|x| attitude_change(space, &first.base, &x.base)),
        None => f64::NAN,
    };
    let drift = |x: &SimSample| [0, 1, 2].map(|i| x.angular_momentum[i] - l0[i]);
    Figures {
        attitude_drift: attitude,
        max_base_rate: fold(&|x| space.angular_speed(&x.base)),
        angular_momentum_drift: fold(&|x| norm3(drift(x))),
        linear_momentum_drift: fold(&|x| norm3(x.linear_momentum)),
        energy_balance_err: fold(&|x| (x.work - (x.ke - ke0)).abs()) / ke_peak.max(1e-300),
        capture_pos_err: capture,
        max_joint_deviation: deviation,
    }
}

/// The report of `simulation` against `plan`: its figures, and their tolerances (the settings',
/// or [`Figures::for_step`] of the plan's largest sample spacing).
fn report(
    simulation: Simulation,
    plan: &Trajectory,
    grapple: &[[f64; 3]],
    settings: &SimulationSettings,
) -> SimulationReport {
    let figures = figures(&simulation, plan, grapple);
    // the largest sample spacing decides the interpolation error
    let h = plan.samples.windows(2).map(|w| w[1].t - w[0].t).fold(0.0, f64::max);
    let tolerances = settings.tolerances.unwrap_or_else(|| Figures::for_step(h));
    let checks = figures.checks(&tolerances);
    let passed = checks.iter().all(|c| c.passed);
    SimulationReport { simulation, figures, tolerances, checks, passed }
}

fn check_grapple(grapple: &[[f64; 3]], arms: usize) -> Result<()> {
    if grapple.len() != arms {
        return Err(Error::invalid(
            "target.grapple",
            format!("has {} points for {arms} arms", grapple.len()),
        ));
    }
    Ok(())
}

/// Simulates `plan` on `scenario`'s planar robot from its initial state at rest, driven by the
/// plan's torques (linear between samples) scaled by `torque_scale` (1 for verification), and
/// checks the figures against their tolerances. Errors: a spatial robot (which
/// [`simulate_spatial_scaled`] simulates from its URDF scenario), a plan that does not fit the
/// robot (bad input), or a numerical breakdown (`numerical_error`). A plan that fails its
/// checks is *not* an error here: see [`SimulationReport::passed`] and
/// [`SimulationReport::to_result`].
pub fn simulate_scaled(
    scenario: &Scenario,
    plan: &Trajectory,
    torque_scale: f64,
    settings: &SimulationSettings,
) -> Result<SimulationReport> {
    let model = scenario.robot.planar().ok_or_else(|| {
        Error::invalid(
            "robot.urdf",
            "names a spatial robot: simulate it from its URDF scenario \
             (simulate::simulate_any or simulate::simulate_spatial_scaled)",
        )
    })?;
    check_plan(model, plan)?;
    check_grapple(&scenario.target.grapple, model.n_arms())?;
    let times: Vec<f64> = plan.samples.iter().map(|s| s.t).collect();
    let source = LinearTorques { plan, scale: torque_scale };
    let simulation = integrate(model, &scenario.initial, &times, &source, &settings.integrator)?;
    Ok(report(simulation, plan, &scenario.target.grapple, settings))
}

/// [`simulate_scaled`] for a URDF scenario's spatial robot: the simulator builds its own
/// [`SpatialRobot`] from the URDF description and integrates from the scenario's initial state
/// at rest.
pub fn simulate_spatial_scaled(
    scenario: &SpatialScenario,
    plan: &Trajectory,
    torque_scale: f64,
    settings: &SimulationSettings,
) -> Result<SimulationReport> {
    let robot = SpatialRobot::new(&scenario.robot, &scenario.tip_offsets)?;
    check_plan_for(Space::Spatial, robot.n_joints, robot.n_arms(), plan)?;
    check_grapple(&scenario.target.grapple, robot.n_arms())?;
    let start = SpatialStart::at_rest(scenario, &robot);
    let times: Vec<f64> = plan.samples.iter().map(|s| s.t).collect();
    let source = LinearTorques { plan, scale: torque_scale };
    let simulation = integrate_spatial(&robot, &start, &times, &source, &settings.integrator)?;
    Ok(report(simulation, plan, &scenario.target.grapple, settings))
}

/// [`simulate_scaled`] with the plan's torques as written: what `rpl simulate` and
/// `rpl plan --verify` run on a planar scenario.
pub fn simulate(
    scenario: &Scenario,
    plan: &Trajectory,
    settings: &SimulationSettings,
) -> Result<SimulationReport> {
    simulate_scaled(scenario, plan, 1.0, settings)
}

/// The plan's torques as written on a scenario of either kind: what `rpl simulate` and
/// `rpl plan --verify` run.
pub fn simulate_any(
    scenario: &AnyScenario,
    plan: &Trajectory,
    settings: &SimulationSettings,
) -> Result<SimulationReport> {
    match scenario {
        AnyScenario::Planar(s) => simulate_scaled(s, plan, 1.0, settings),
        AnyScenario::Spatial(s) => simulate_spatial_scaled(s, plan, 1.0, settings),
    }
}
