//! The optimal-control planner (Section IV-B, docs/model.md §6): ζ̇(t) minimizes
//! J = ∫₀ᵀ KE dt + w ∫₀ᵀ ‖ζ̈‖² dt subject to the reactionless kinematics (eqs. 9, 14), θ(0) = θ0,
//! ζ̇(0) = 0, joint limits, ‖ζ̇‖∞ ≤ `zeta_bound` and |θ̇_i| ≤ `joint_rate_limit`.
//!
//! * [`collocation`]: LGR nodes, weights and differentiation matrices;
//! * [`spline`]: the C¹ control (cubic Hermite ζ̇, exact ∫‖ζ̈‖², Bernstein bounds);
//! * [`nlp`]: what an NLP is to the SQP (sizes, sparsity, evaluations into caller-owned storage);
//! * [`transcription`]: hp-LGR direct collocation of the problem as a sparse NLP;
//! * [`sqp`]: SQP with the exact Lagrangian Hessian (convexified by an augmented Lagrangian), an
//!   ℓ1 merit line search and an elastic mode, QPs by clarabel;
//! * [`certificate`]: a proof from the geometry alone that a joint-rate limit cannot be met
//!   (status `infeasible` before any solve).
//!
//! When the initial guess (the local plan) lies far outside the joint limits, the limits are
//! first relaxed to hold at the guess and then tightened to their values in warm-started stages
//! (continuation), so the SQP never starts far from feasibility.
//!
//! The plan written is not the collocation polynomial: θ is re-integrated with the drift-free
//! reactionless kinematics (`integrate` + `sample_plan`) under the optimal spline ζ̇(t), so it is
//! reactionless by construction, and `objective` is J of that written plan (trapezoid ∫KE over the
//! samples + w∫‖ζ̈‖², exact for the spline). When the written plan breaks a joint-angle or
//! joint-rate bound between collocation points, the bound is tightened by the excess and the
//! SQP is resumed (at most [`REFINEMENTS`] times).
//!
//! Settings (`[optimal]`): `intervals` (N, default 30), `degree` (LGR points per interval,
//! default 3), `max_iterations` (default 100), `tolerance` (unscaled KKT tolerance, default 1e-8).

pub mod certificate;
pub mod collocation;
pub mod nlp;
pub mod spline;
pub mod sqp;
pub mod transcription;

use std::any::Any;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use num_dual::Dual64;

use super::local::LocalMin;
use super::metrics::{self, Figures, Objective};
use super::nominal::Constant;
use super::{
    Iteration, Message, PlanOptions, PlanOutput, Planner, PlannerKind, SolveSetup, Written,
};
use crate::error::{Error, Result};
use crate::model::RobotModel;
use crate::reactionless::{
    Control, NullReference, Problem, Stepping, ZetaLaw, integrate_times, partition_error,
};
use crate::trajectory::{
    Collect, RowPreparer, Sample, SampleSink, SinkFactory, Space, Status, Trajectory,
};
use nlp::Nlp;
use spline::{Spline, SplineLaw};
use sqp::{IterInfo, Kkt, SqpSettings, SqpStatus, SqpTimings};
use transcription::{Margins, Transcription};

/// How often the bounds are tightened and the SQP resumed when the written plan breaks one.
pub const REFINEMENTS: usize = 4;

/// Optimal control of ζ̇(t).
#[derive(Debug, Clone, Copy, Default)]
pub struct Optimal;

/// Where one solve's wall time went (seconds).
#[derive(Debug, Clone, Copy, Default)]
pub struct SolveTimings {
    /// the initial guess: the local plan's spline and its states at the points
    pub guess: f64,
    /// the SQP (all refinements), with its own split
    pub sqp: f64,
    pub sqp_detail: SqpTimings,
    /// re-integration and sampling of the written plan (all refinements), including the plans
    /// prepared on the pool while the SQP went on from a likely solution (they overlap the SQP's
    /// time)
    pub output: f64,
}

impl OptimalSolution {
    fn new(
        res: sqp::SqpResult,
        tr: &Transcription,
        spline: Spline,
        written: Written,
        objective: f64,
        iterations: usize,
        timings: SolveTimings,
    ) -> OptimalSolution {
        let (trajectory, rows, figures) = written.into_parts(tr.problem);
        OptimalSolution {
            status: res.status,
            reason: res.reason,
            spline,
            trajectory,
            rows,
            figures,
            objective,
            collocation_objective: res.values.f,
            iterations,
            kkt: res.kkt,
            x: res.x,
            intervals: tr.intervals,
            degree: tr.d,
            timings,
        }
    }
}

/// Everything one optimal solve produced.
#[derive(Debug)]
pub struct OptimalSolution {
    pub status: SqpStatus,
    /// why the solve did not converge
    pub reason: Option<String>,
    pub spline: Spline,
    /// the written plan (re-integrated and sampled; a solve whose plan cannot be integrated
    /// returns an error instead), when its sink collected the rows ([`Collect`])
    pub trajectory: Trajectory,
    /// the sink of the written plan's rows when it was not [`Collect`]'s
    pub rows: Option<Box<dyn Any + Send>>,
    /// the written plan's figures and checks
    pub figures: Figures,
    /// J of the written plan: trapezoid ∫KE + w ∫‖ζ̈‖²
    pub objective: f64,
    /// J of the collocation solution (LGR quadrature)
    pub collocation_objective: f64,
    /// total SQP iterations (all refinements)
    pub iterations: usize,
    pub kkt: Kkt,
    /// the final NLP variables and transcription size
    pub x: Vec<f64>,
    pub intervals: usize,
    pub degree: usize,
    pub timings: SolveTimings,
}

/// θ at each of `times` (increasing, `times[0]` = 0) under `law`, by the reactionless core's RK4
/// with steps of at most `max_step`, singularities watched, no resolution guard (these are
/// guesses and restorations, not written plans).
pub fn integrate_with_step<L: ZetaLaw>(
    problem: &Problem,
    law: &L,
    times: &[f64],
    max_step: f64,
) -> Result<Vec<Vec<f64>>> {
    Ok(integrate_times(problem, law, times, Stepping::coarse(max_step))?.theta)
}

/// The local plan's ζ̇ as a Hermite spline on `mesh`: node values ζ̇_local(t_k) and slopes
/// dζ̇_local/dt along the motion (one dual evaluation along (θ̇, 1)); z_0 = 0 (start at rest).
pub fn local_spline(problem: &Problem, mesh: &[f64]) -> Result<Spline> {
    let thetas = integrate_with_step(problem, &LocalMin, mesh, transcription::PROJECTION_STEP)?;
    law_spline(problem, &LocalMin, mesh, &thetas)
}

/// The initial guess of a transcription: the local plan's spline (as [`local_spline`]) and the
/// local plan's θ at every point, from one integration (the mesh nodes are points). Where the
/// local plan runs into a singular configuration, the nominal plan (ζ̇ = 0, the transcription's
/// start at rest) is the guess instead: the two differ only in ζ̇, and the nominal path may
/// avoid the configuration.
pub fn initial_guess(problem: &Problem, tr: &Transcription) -> Result<(Spline, Vec<Vec<f64>>)> {
    match guess_from(problem, tr, &LocalMin) {
        Err(Error::Singular { .. }) => {
            let zero = vec![0.0; problem.zeta_len()];
            guess_from(problem, tr, &Constant(&zero))
                .or_else(|_| guess_from(problem, tr, &LocalMin))
        }
        other => other,
    }
}

fn guess_from<L: ZetaLaw>(
    problem: &Problem,
    tr: &Transcription,
    law: &L,
) -> Result<(Spline, Vec<Vec<f64>>)> {
    let times = tr.times();
    let thetas = integrate_with_step(problem, law, &times, transcription::PROJECTION_STEP)?;
    let at_nodes: Vec<Vec<f64>> =
        (0..tr.mesh.len()).map(|k| thetas[(k * tr.d).min(thetas.len() - 1)].clone()).collect();
    Ok((law_spline(problem, law, &tr.mesh, &at_nodes)?, thetas))
}

/// A law's ζ̇ as a Hermite spline on `mesh` through the configurations `thetas` at the nodes:
/// node values and slopes along the motion (one dual evaluation along (θ̇, 1)); z_0 = 0.
fn law_spline<L: ZetaLaw>(
    problem: &Problem,
    law: &L,
    mesh: &[f64],
    thetas: &[Vec<f64>],
) -> Result<Spline> {
    let mut z = Vec::with_capacity(mesh.len());
    let mut u = Vec::with_capacity(mesh.len());
    for (k, (th, &t)) in thetas.iter().zip(mesh).enumerate() {
        let (_, zeta, dq) = problem.rates(law, th, t).map_err(|f| partition_error(f, t))?;
        let thd: Vec<Dual64> = th.iter().zip(&dq).map(|(&q, &v)| Dual64::new(q, v)).collect();
        let (_, zd, _) =
            problem.rates(law, &thd, Dual64::new(t, 1.0)).map_err(|f| partition_error(f, t))?;
        z.push(if k == 0 { vec![0.0; zeta.len()] } else { zeta });
        u.push(zd.iter().map(|v| v.eps).collect());
    }
    Ok(Spline { mesh: mesh.to_vec(), z, u })
}

/// w of a planar robot, and of the paper robot at T = 30 s (J·s⁴/rad²).
pub const PAPER_SMOOTHING: f64 = 10.0;

/// λ_min of the paper robot's H(θ0) (Table I, kg·m²): the reference of the robot-scaled
/// smoothing weight.
pub const PAPER_LIGHTEST_INERTIA: f64 = 0.562_231_450_759_838_6;

/// The smoothing weight w of ∫‖ζ̈‖² (docs/planners.md "The smoothing weight"):
/// `optimal.smoothing` when given; otherwise 10 for a planar robot, and for a spatial robot
/// 10 · (λ_min H(θ0) / λ_min of the paper robot) · (T / 30 s)², to 3 significant digits.
///
/// The smoothing term's share of J grows as w / (λ T²): ζ̇ is a hand angular velocity, and the
/// lightest inertia of H (the wrists, the hands) is what its changes stir; a time scaling of a
/// plan scales ∫KE as 1/T and ∫‖ζ̈‖² as 1/T³. The rule keeps the paper robot's share (under
/// 1 % at T = 30 s) on other robots and horizons, and gives the paper robot written as URDF
/// exactly 10 at T = 30 s.
pub fn smoothing_weight(problem: &Problem) -> f64 {
    if let Some(w) = problem.scenario.optimal.smoothing {
        return w;
    }
    if problem.space() == crate::trajectory::Space::Planar {
        return PAPER_SMOOTHING;
    }
    let robot = problem.robot;
    let mut data = robot.empty_data::<f64>();
    robot.update(&mut data, &problem.attitude, &problem.scenario.initial.joint_angles, true);
    let (lightest, _) =
        crate::reactionless::sym_extremes(robot.joint_inertia(&data), robot.n_joints());
    let w = PAPER_SMOOTHING * lightest / PAPER_LIGHTEST_INERTIA * (problem.horizon / 30.0).powi(2);
    if w.is_finite() && w > 0.0 { significant(w, 3) } else { PAPER_SMOOTHING }
}

/// x to `digits` significant decimal digits.
fn significant(x: f64, digits: i32) -> f64 {
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

/// The share of J above which the smoothing term is reported (docs/planners.md "The optimal
/// planner"): beyond it the weight, not the kinetic energy, shapes the plan.
pub const SMOOTHING_SHARE_WARNING: f64 = 0.05;

/// The warning for a plan whose smoothing term w∫‖ζ̈‖² dt is more than
/// [`SMOOTHING_SHARE_WARNING`] of its J, naming `optimal.smoothing`.
pub fn smoothing_warning(term: f64, objective: Option<f64>, weight: f64) -> Option<String> {
    let share = term / objective?;
    (share > SMOOTHING_SHARE_WARNING).then(|| {
        format!(
            "the smoothing term w*int |zeta''|^2 dt is {:.1} % of J (above {:.0} %): \
             optimal.smoothing = {weight} shapes the plan more than the kinetic energy does; a smaller \
             value lets the plan follow the energy",
            100.0 * share,
            100.0 * SMOOTHING_SHARE_WARNING
        )
    })
}

/// The written plan of a spline control: re-integrated, sampled, and its J.
pub fn written_plan(problem: &Problem, spline: &Spline) -> Result<(Trajectory, f64)> {
    let (written, j) = written_into(problem, spline, &Collect)?;
    Ok((written.into_parts(problem).0, j))
}

/// [`written_plan`] with its rows into a sink of `sinks`.
pub fn written_into(
    problem: &Problem,
    spline: &Spline,
    sinks: &dyn SinkFactory,
) -> Result<WrittenPlan> {
    let written = Written::plan(problem, &SplineLaw(spline), sinks)?;
    let j = written.figures.ke_integral() + smoothing_weight(problem) * spline.slope_energy();
    Ok((written, j))
}

/// Continuation on the joint limits starts when the start point (the initial guess, or the
/// rate-free optimum) lies more than this (rad) outside them: the limits are first relaxed to
/// hold there, then tightened stage by stage (each stage warm-started from the last), with
/// adaptive stage lengths.
const CONTINUATION_START: f64 = 1e-2;
/// KKT tolerance of the intermediate stages.
const STAGE_TOLERANCE: f64 = 1e-5;
/// At most this many continuation stages.
const MAX_STAGES: usize = 40;
/// At most this many SQP iterations per intermediate stage. A stage that starts next to the last
/// one's solution converges in a few (3–15 on the paper scenario); one that does not is retried
/// with half the step rather than iterated on.
const STAGE_ITERATIONS: usize = 30;
/// A continuation whose stage length (a fraction of the starting relaxation) falls below this
/// has stalled.
const MIN_STAGE: f64 = 1e-2;

/// How far θ at the given points lies outside the joint limits (rad, 0 within), and the joint
/// and side ("upper"/"lower") of the worst excess.
fn angle_excess<'t>(
    problem: &Problem,
    thetas: impl IntoIterator<Item = &'t [f64]>,
) -> (f64, usize, &'static str) {
    let mut e = (0.0f64, 0, "upper");
    for th in thetas {
        for (j, (q, lim)) in th.iter().zip(&problem.scenario.joint_limits).enumerate() {
            if let Some((lo, hi)) = *lim {
                if q - hi > e.0 {
                    e = (q - hi, j, "upper");
                }
                if lo - q > e.0 {
                    e = (lo - q, j, "lower");
                }
            }
        }
    }
    e
}

/// θ at the points p ≥ 1 of `x` (the first block of the variables, point by point).
fn point_thetas<'x>(tr: &Transcription, x: &'x [f64]) -> impl Iterator<Item = &'x [f64]> {
    x[..tr.intervals * tr.d * tr.n].chunks(tr.n.max(1))
}

/// The written plan of an iterate prepared ahead (beside the SQP's linearization of a likely
/// solution), kept for that iterate only. The rows go to sinks of its factory ([`Collect`] by
/// default).
pub struct PreparedPlan {
    plan: Option<(Vec<f64>, Result<WrittenPlan>)>,
    sinks: Arc<dyn SinkFactory>,
}

impl Default for PreparedPlan {
    fn default() -> PreparedPlan {
        PreparedPlan::new(Arc::new(Collect))
    }
}

/// A written plan and its J.
pub type WrittenPlan = (Written, f64);

impl PreparedPlan {
    /// Nothing prepared; the plans' rows will go to sinks of `sinks`.
    pub fn new(sinks: Arc<dyn SinkFactory>) -> PreparedPlan {
        PreparedPlan { plan: None, sinks }
    }

    /// Writes the plan of x ([`written_into`] of its spline) in place of any other.
    pub fn prepare(&mut self, tr: &Transcription, x: &[f64]) {
        self.plan = None;
        self.plan = Some((x.to_vec(), written_into(tr.problem, &tr.spline(x), &*self.sinks)));
    }

    /// The written plan of x and its J: the prepared one when it was prepared for x, else
    /// computed now. Nothing stays prepared.
    pub fn take(&mut self, tr: &Transcription, x: &[f64]) -> Result<WrittenPlan> {
        match self.plan.take().filter(|(at, _)| at == x) {
            Some((_, plan)) => plan,
            None => written_into(tr.problem, &tr.spline(x), &*self.sinks),
        }
    }
}

/// The written plans prepared during one SQP solve: the latest-issued one finished (its issue
/// number and its iterate), and the time all of them took.
struct Latest<P> {
    order: usize,
    plan: Option<(Vec<f64>, P)>,
    seconds: f64,
}

impl<P> Latest<P> {
    fn new() -> Latest<P> {
        Latest { order: 0, plan: None, seconds: 0.0 }
    }

    /// A finished preparation: the plan of iterate `x`, issued `order`-th, which took
    /// `seconds`. Kept unless a later-issued one is already there.
    fn offer(&mut self, order: usize, x: Vec<f64>, plan: P, seconds: f64) {
        self.seconds += seconds;
        if order > self.order {
            (self.order, self.plan) = (order, Some((x, plan)));
        }
    }
}

/// The sinks of the written plan prepared `order`-th: they refuse rows once a later one has
/// been issued (`issued` counts the preparations), so that a plan [`Latest`] would drop stops.
struct Superseded {
    sinks: Arc<dyn SinkFactory>,
    order: usize,
    issued: Arc<AtomicUsize>,
}

/// A sink of [`Superseded`].
struct UnlessSuperseded {
    sink: Box<dyn SampleSink>,
    order: usize,
    issued: Arc<AtomicUsize>,
}

impl SinkFactory for Superseded {
    fn open(&self, n_joints: usize, n_arms: usize, space: Space) -> Result<Box<dyn SampleSink>> {
        let sink = self.sinks.open(n_joints, n_arms, space)?;
        let (order, issued) = (self.order, Arc::clone(&self.issued));
        Ok(Box::new(UnlessSuperseded { sink, order, issued }))
    }
}

impl UnlessSuperseded {
    /// Refuses more rows once a later written plan was issued.
    fn check(&self) -> Result<()> {
        if self.issued.load(Ordering::Relaxed) > self.order {
            return Err(Error::failed(
                Status::NumericalError,
                "a later written plan superseded this one",
            ));
        }
        Ok(())
    }
}

impl SampleSink for UnlessSuperseded {
    fn push(&mut self, sample: Sample) -> Result<()> {
        self.check()?;
        self.sink.push(sample)
    }

    fn preparer(&self) -> Option<Arc<dyn RowPreparer>> {
        self.sink.preparer()
    }

    fn push_prepared(&mut self, sample: Sample, prepared: Vec<u8>) -> Result<()> {
        self.check()?;
        self.sink.push_prepared(sample, prepared)
    }

    fn into_any(self: Box<Self>) -> Box<dyn Any + Send> {
        self.sink.into_any()
    }
}

/// Runs the SQP and books its time and iterations.
struct Runner<F> {
    report: F,
    timings: SolveTimings,
    iterations: usize,
    /// the SQP's structure-only work, done ahead for the first solve whose structure it fits
    prepared: Option<sqp::Prepared>,
    /// the written plan of the last solve's likely solution
    written: PreparedPlan,
}

impl<F: FnMut(&IterInfo)> Runner<F> {
    fn run(
        &mut self,
        tr: &Transcription,
        x: Vec<f64>,
        warm: Option<(Vec<f64>, Vec<f64>)>,
        settings: SqpSettings,
    ) -> sqp::SqpResult {
        let clock = Instant::now();
        let prepared = self.prepared.take_if(|p| p.matches(tr.structure()));
        let mut ws = tr.workspace();
        // a new iterate that is feasible to tolerance is likely the solution: its written plan
        // is prepared on the pool while the SQP goes on (neither the linearization that decides
        // nor a later iteration waits for it; the solve waits for the preparations in flight
        // only at its end). The plan of the latest likely solution is kept.
        let latest = Mutex::new(Latest::new());
        let issued = Arc::new(AtomicUsize::new(0));
        let (sinks, report) = (&self.written.sinks, &mut self.report);
        let res = rayon::in_place_scope(|scope| {
            let (latest, issued) = (&latest, &issued);
            let beside = |x: &[f64]| {
                let order = issued.fetch_add(1, Ordering::Relaxed) + 1;
                let x = x.to_vec();
                // a preparation that a later one supersedes stops (its plan would be dropped)
                let sinks =
                    Superseded { sinks: Arc::clone(sinks), order, issued: Arc::clone(issued) };
                scope.spawn(move |_| {
                    let clock = Instant::now();
                    let plan = written_into(tr.problem, &tr.spline(&x), &sinks);
                    let seconds = clock.elapsed().as_secs_f64();
                    let mut l = latest.lock().unwrap_or_else(PoisonError::into_inner);
                    l.offer(order, x, plan, seconds);
                });
            };
            sqp::solve(tr, &mut ws, x, warm, settings, prepared, report, beside)
        });
        let latest = latest.into_inner().unwrap_or_else(PoisonError::into_inner);
        self.written.plan = latest.plan;
        self.timings.sqp += clock.elapsed().as_secs_f64();
        self.timings.sqp_detail.accumulate(&res.timings);
        self.timings.output += latest.seconds;
        self.iterations += res.iterations;
        res
    }
}

/// How far a continuation starts relaxed: the joint limits by `angle` (rad), the joint-rate limit
/// by `rate` (rad/s). Stage s imposes them relaxed by λ_s·angle and λ_s·rate, λ from 1 to 0.
#[derive(Debug, Clone, Copy, Default)]
struct Relaxation {
    angle: f64,
    rate: f64,
}

/// Where a continuation stalled: at relaxation λ (of 1) after `stages` stages and `iterations`
/// SQP iterations; `objective` is J of the last stage that converged.
struct Stall {
    lambda: f64,
    stages: usize,
    iterations: usize,
    objective: Option<f64>,
}

impl Stall {
    fn describe(&self) -> String {
        let last = self
            .objective
            .map_or("no stage converged".to_string(), |j| format!("J = {j:.4} there"));
        format!("after {} stages and {} SQP iterations ({last})", self.stages, self.iterations)
    }
}

/// Tightens the bounds from `relax` to their values in warm-started stages; `x` and `warm` end at
/// the last stage that converged.
fn continuation<F: FnMut(&IterInfo)>(
    runner: &mut Runner<F>,
    problem: &Problem,
    (intervals, degree): (usize, usize),
    relax: Relaxation,
    x: &mut Vec<f64>,
    warm: &mut Option<(Vec<f64>, Vec<f64>)>,
    settings: SqpSettings,
) -> std::result::Result<(), Stall> {
    let stage = SqpSettings {
        tolerance: settings.tolerance.max(STAGE_TOLERANCE),
        max_iterations: settings.max_iterations.min(STAGE_ITERATIONS),
    };
    let (mut lambda, mut step, mut stages) = (1.0f64, 0.25f64, 0usize);
    let mut objective = None;
    let first = runner.iterations;
    while lambda > 0.0 {
        let target = if lambda - step < 0.1 * step { 0.0 } else { lambda - step };
        stages += 1;
        let margins = Margins {
            angle: -target * relax.angle,
            rate: -target * relax.rate,
            without_rates: false,
        };
        let tr = Transcription::new(problem, intervals, degree, margins);
        let res = runner.run(&tr, x.clone(), warm.clone(), stage);
        if res.status == SqpStatus::Converged {
            lambda = target;
            *x = res.x;
            *warm = Some((res.y, res.z));
            objective = Some(res.values.f);
            step *= 1.5;
        } else {
            step *= 0.5;
        }
        if lambda > 0.0 && (step < MIN_STAGE || stages >= MAX_STAGES) {
            return Err(Stall { lambda, stages, iterations: runner.iterations - first, objective });
        }
    }
    Ok(())
}

/// Appends what a continuation could not do to a failed solve's reason.
fn with_note(result: Result<OptimalSolution>, note: &str) -> Result<OptimalSolution> {
    match result {
        Ok(mut sol) if sol.status != SqpStatus::Converged => {
            sol.reason = Some(format!("{}; {note}", sol.reason.unwrap_or_default()));
            Ok(sol)
        }
        Err(Error::Failed { status, message }) => {
            Err(Error::Failed { status, message: format!("{message}; {note}") })
        }
        other => other,
    }
}

/// Solves the problem with `intervals` × `degree` collocation; `report` sees every SQP iteration.
///
/// The order of the solves: with a joint-rate limit, first without the rate rows (a limit that
/// does not bind returns that optimum); then, when the start point lies outside the joint
/// limits, a continuation on them (a stall is a `max_iterations` error saying how close it
/// got); then the bounded problem, with refinement rounds when the written plan breaks a bound
/// between points. When that fails and a rate limit binds, a continuation on the rate limit
/// from the rate-free optimum and the bounded problem from its end; if that continuation
/// stalls, the first failure is returned with a note on how low the limit got.
///
/// The whole solve runs on a worker thread of rayon's pool (the caller waits): its parallel
/// point evaluations and joins are then pushed to that worker's own queue, with the worker
/// taking part, so that a parallel section starts without a sleeping thread having to be woken
/// for work injected from outside the pool.
pub fn solve(
    problem: &Problem,
    intervals: usize,
    degree: usize,
    report: impl FnMut(&IterInfo) + Send,
) -> Result<OptimalSolution> {
    solve_into(problem, intervals, degree, report, Arc::new(Collect))
}

/// [`solve`] with the written plans' rows into sinks of `sinks` (one per plan written; the
/// solution keeps the last).
pub fn solve_into(
    problem: &Problem,
    intervals: usize,
    degree: usize,
    report: impl FnMut(&IterInfo) + Send,
    sinks: Arc<dyn SinkFactory>,
) -> Result<OptimalSolution> {
    let problem = &with_control(problem);
    rayon::scope(|_| solve_here(problem, intervals, degree, report, sinks))
}

/// Intervals of the grid on which the reference null-space basis is taken.
const REFERENCE_INTERVALS: usize = 60;

/// The problem with the optimal planner's control (docs/planners.md "The optimal planner's
/// control"): the paper's ζ̇ where J_ω N cannot lose rank on ordinary paths (d ≠ A); where it is
/// square (d = A), so that det(J_ω N) = 0 lies on ordinary paths, coordinates on a reference
/// null-space basis taken along the local plan ([`Control::Reference`]). When the local plan
/// cannot be integrated, the paper's ζ̇.
pub fn with_control<'a>(problem: &Problem<'a>) -> Problem<'a> {
    // d = n − m against Z, both counted in the law's rows
    let (robot, z) = (problem.robot, problem.zeta_len());
    if robot.n_joints() != problem.rows.constraint_len() + z {
        return problem.clone();
    }

    let times: Vec<f64> = (0..=REFERENCE_INTERVALS)
        .map(|i| problem.horizon * i as f64 / REFERENCE_INTERVALS as f64)
        .collect();
    let reference = integrate_with_step(problem, &LocalMin, &times, transcription::PROJECTION_STEP)
        .ok()
        .and_then(|thetas| NullReference::through(problem, &times, &thetas).ok());
    match reference {
        Some(reference) => problem.with_control(Control::Reference(std::sync::Arc::new(reference))),
        None => problem.clone(),
    }
}

/// [`solve`] on the calling thread.
fn solve_here(
    problem: &Problem,
    intervals: usize,
    degree: usize,
    report: impl FnMut(&IterInfo),
    sinks: Arc<dyn SinkFactory>,
) -> Result<OptimalSolution> {
    let opt = &problem.scenario.optimal;
    let settings =
        SqpSettings { max_iterations: opt.max_iterations.max(1), tolerance: opt.tolerance };
    if let Some(reason) = certificate::rate_limit_infeasible(problem) {
        return Err(Error::Failed { status: "infeasible".into(), message: reason });
    }
    let mut runner = Runner {
        report,
        timings: SolveTimings::default(),
        iterations: 0,
        prepared: None,
        written: PreparedPlan::new(sinks),
    };
    let clock = Instant::now();
    let tr = Transcription::new(problem, intervals, degree, Margins::default());
    // the SQP's structure-only work beside the initial guess (its QP ordering goes beside the
    // first linearization)
    let (guess, prepared) =
        rayon::join(|| initial_guess(problem, &tr), || sqp::Prepared::new(tr.structure()));
    runner.prepared = Some(prepared);
    let (guess, thetas) = guess?;
    let mut x = tr.pack(&guess, &thetas);
    runner.timings.guess = clock.elapsed().as_secs_f64();
    // with a joint-rate limit, first solve without the rate rows (they make the SQP fragile far
    // from the solution). When that optimum's written plan keeps the limit at every sample, the
    // limit does not bind and it is the optimum of the bounded problem too; otherwise the
    // bounded solve starts from it.
    let mut rate_free = None;
    if opt.joint_rate_limit.is_some() {
        let free = Transcription::new(
            problem,
            intervals,
            degree,
            Margins { without_rates: true, ..Margins::default() },
        );
        let res = runner.run(&free, x.clone(), None, settings);
        if res.status == SqpStatus::Converged {
            let spline = free.spline(&res.x);
            // a plan that cannot be written (a full disk, a folder without permission) stops
            // here; one that cannot be integrated falls through to the bounded solve
            let written = match written_into(problem, &spline, &*runner.written.sinks) {
                Err(e @ Error::Write { .. }) => return Err(e),
                other => other,
            };
            if let Ok((written, objective)) = written {
                let (_, rate) = written.figures.excess();
                if written.figures.bound_violation().is_none() {
                    let iterations = runner.iterations;
                    return Ok(OptimalSolution::new(
                        res,
                        &free,
                        spline,
                        written,
                        objective,
                        iterations,
                        runner.timings,
                    ));
                }
                rate_free = Some((res.x.clone(), rate));
            }
            // the same variables (only the constraint rows differ): start the bounded solve there
            x = res.x;
        }
    }
    let mut warm = None;
    // continuation on the joint limits when the start point lies far outside them
    let (angle, joint, side) = angle_excess(problem, point_thetas(&tr, &x));
    if angle > CONTINUATION_START {
        let relax = Relaxation { angle, rate: 0.0 };
        if let Err(stall) = continuation(
            &mut runner,
            problem,
            (intervals, degree),
            relax,
            &mut x,
            &mut warm,
            settings,
        ) {
            return Err(Error::Failed {
                status: SqpStatus::MaxIterations.word().into(),
                message: format!(
                    "the joint limits could not be reached: a continuation from the start point ({angle:.3e} rad beyond \
                     the {side} limit of q{}) met them only to within {:.3e} rad, {}",
                    joint + 1,
                    stall.lambda * angle,
                    stall.describe()
                ),
            });
        }
    }
    let result = bounded(&mut runner, problem, (intervals, degree), x, warm, settings, Some(tr));
    let converged = matches!(&result, Ok(sol) if sol.status == SqpStatus::Converged);
    // a binding rate limit that the direct solve could not meet: continuation on it from the
    // rate-free optimum (relaxed to hold there, with a tenth to spare), then the bounded
    // problem from there; when the continuation stalls, the direct solve's failure stands
    if let (false, Some((x_free, rate))) = (converged, rate_free)
        && rate > 0.0
    {
        let (mut x, mut warm) = (x_free, None);
        let relax = Relaxation { angle: 0.0, rate: 1.1 * rate + 1e-4 };
        return match continuation(
            &mut runner,
            problem,
            (intervals, degree),
            relax,
            &mut x,
            &mut warm,
            settings,
        ) {
            Ok(()) => bounded(&mut runner, problem, (intervals, degree), x, warm, settings, None),
            Err(stall) => {
                let note = format!(
                    "a continuation on optimal.joint_rate_limit from the rate-free optimum ({rate:.3e} rad/s over it) met \
                     it only down to {:.5} rad/s, {}",
                    opt.joint_rate_limit.unwrap_or(0.0) + stall.lambda * relax.rate,
                    stall.describe()
                );
                with_note(result, &note)
            }
        };
    }
    result
}

/// The bounded problem from `x`, with refinement rounds: when the written plan breaks a
/// joint-angle or joint-rate bound between points, that bound is tightened by twice the excess
/// and the SQP resumes (at most [`REFINEMENTS`] times). `first` is the transcription without
/// margins when the caller has it already.
fn bounded<'a, 'p, F: FnMut(&IterInfo)>(
    runner: &mut Runner<F>,
    problem: &'a Problem<'p>,
    (intervals, degree): (usize, usize),
    mut x: Vec<f64>,
    mut warm: Option<(Vec<f64>, Vec<f64>)>,
    settings: SqpSettings,
    first: Option<Transcription<'a, 'p>>,
) -> Result<OptimalSolution> {
    let mut margins = Margins::default();
    let mut tr = first.unwrap_or_else(|| Transcription::new(problem, intervals, degree, margins));
    let mut round = 0;
    loop {
        let res = runner.run(&tr, x, warm.take(), settings);
        x = res.x;
        warm = Some((res.y.clone(), res.z.clone()));
        let spline = tr.spline(&x);
        if res.status == SqpStatus::Infeasible {
            return Err(Error::Failed {
                status: "infeasible".into(),
                message: res.reason.unwrap_or_else(|| "the bounds cannot all be met".into()),
            });
        }
        // prepared beside the SQP's last linearization when x was likely the solution (its time
        // is then part of the SQP's)
        let clock = Instant::now();
        let written = runner.written.take(&tr, &x);
        runner.timings.output += clock.elapsed().as_secs_f64();
        let (written, objective) = match written {
            Ok(p) => p,
            Err(e @ Error::Write { .. }) => return Err(e),
            Err(e) if res.status != SqpStatus::Converged => {
                return Err(Error::Failed {
                    status: res.status.word().into(),
                    message: format!(
                        "{}; its plan cannot be integrated: {e}",
                        res.reason.unwrap_or_default()
                    ),
                });
            }
            Err(e) => return Err(e),
        };
        let (angle, rate) = written.figures.excess();
        let tight = |b: f64| b > metrics::bound_slack(0.0);
        if res.status == SqpStatus::Converged
            && round < REFINEMENTS
            && (tight(angle) || tight(rate))
        {
            if tight(angle) {
                margins.angle += 2.0 * angle;
            }
            if tight(rate) {
                margins.rate += 2.0 * rate;
            }
            round += 1;
            tr = Transcription::new(problem, intervals, degree, margins);
            continue;
        }
        let res = sqp::SqpResult { x, ..res };
        let iterations = runner.iterations;
        return Ok(OptimalSolution::new(
            res,
            &tr,
            spline,
            written,
            objective,
            iterations,
            runner.timings,
        ));
    }
}

/// The summary.csv status of an SQP outcome.
impl From<SqpStatus> for Status {
    fn from(s: SqpStatus) -> Status {
        match s {
            SqpStatus::Converged => Status::Converged,
            SqpStatus::MaxIterations => Status::MaxIterations,
            SqpStatus::Infeasible => Status::Infeasible,
            SqpStatus::NumericalError => Status::NumericalError,
        }
    }
}

/// The observer's row of an SQP iteration.
fn iteration(info: &IterInfo) -> Iteration {
    Iteration {
        iter: info.iter,
        objective: info.objective,
        primal: info.kkt.primal,
        dual: info.kkt.stationarity,
        complementarity: info.kkt.complementarity,
        step: info.step,
        merit: info.merit,
        elastic: info.elastic,
        restored: info.restored,
        corrected: info.corrected,
        relaxed: info.relaxed,
        returned: info.returned,
        kkt: info.kkt.max(),
    }
}

impl Planner for Optimal {
    fn kind(&self) -> PlannerKind {
        PlannerKind::Optimal
    }

    fn plan(&self, problem: &Problem, options: &PlanOptions) -> Result<PlanOutput> {
        let start = Instant::now();
        let opt = &problem.scenario.optimal;
        let (kind, observer) = (self.kind(), &options.observer);
        let (intervals, degree, tolerance) = (opt.intervals, opt.degree, opt.tolerance);
        observer.solve_started(kind, &SolveSetup { intervals, degree, tolerance });
        let report = |info: &IterInfo| observer.iteration(kind, &iteration(info));
        let sinks = options.sinks.clone();
        let sol = solve_into(problem, opt.intervals, opt.degree, report, sinks)?;
        let status = Status::from(sol.status);
        if let Some(reason) = &sol.reason {
            observer.message(kind, &Message::Unconverged { status, reason });
        }
        let seconds = start.elapsed().as_secs_f64();
        let weight = smoothing_weight(problem);
        let extra = weight * sol.spline.slope_energy();
        let summary = sol.figures.summary(
            problem,
            kind,
            status,
            Objective::Plus(extra),
            sol.iterations,
            seconds,
        );
        if let Some(text) = smoothing_warning(extra, summary.objective, weight) {
            observer.message(kind, &Message::Warning(&text));
        }
        let OptimalSolution { trajectory, rows, figures, .. } = sol;
        Ok(PlanOutput { trajectory, rows, figures, summary })
    }
}

#[cfg(test)]
mod tests {
    use super::Latest;

    /// Plans prepared on the pool may finish out of order: the latest-issued one is kept
    /// whatever the order of finishing, and every preparation's time is counted.
    #[test]
    fn the_latest_issued_preparation_is_kept() {
        let mut l = Latest::new();
        l.offer(2, vec![2.0], "second", 0.5);
        l.offer(1, vec![1.0], "first", 0.25);
        assert_eq!(l.plan, Some((vec![2.0], "second")));
        l.offer(3, vec![3.0], "third", 0.25);
        assert_eq!(l.plan, Some((vec![3.0], "third")));
        assert_eq!(l.seconds, 1.0);
    }
}
