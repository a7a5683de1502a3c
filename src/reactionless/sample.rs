//! Turns integrated joint angles into the rows of trajectory.csv (docs/model.md §7): rates,
//! exact accelerations, torques, base and end-effector motion, energy and power.
//!
//! Each sample costs one forward-mode dual evaluation of the law at (θ + ε θ̇, t + ε): its real
//! parts are the configuration's values (bit for bit those of an f64 evaluation), its dual parts
//! θ̈ = ∂θ̇/∂θ·θ̇ + ∂θ̇/∂t (the law's ζ̈ included) and every time derivative the inverse dynamics
//! needs (Ṁ, body velocities, Jacobian-column rates). The torques are those of the planned,
//! reactionless motion (ω0 = 0); the reported base rate is ω0 = −Ĩ_bm θ̇/Ĩ_b, at round-off.

use std::sync::{Condvar, Mutex};

use num_dual::Dual64;
use rayon::prelude::*;

use super::{
    Extent, Integrated, Partition, Problem, Stepping, ZetaLaw, integrate_each, partition_error,
};
use crate::error::Result;
use crate::model::momentum::dot;
use crate::model::{Observation, Rates, RobotModel};
use crate::trajectory::{RowPreparer, Sample, Space, Trajectory};

/// One block of sampled rows (each with Σ|τ_i θ̇_i| and what the sink's preparer made of it),
/// filled by the thread that samples it.
type SampledBlock = Mutex<Option<Result<Vec<(Sample, f64, Option<Vec<u8>>)>>>>;

/// Integrates `law` and samples the plan at the output times: the whole planning pipeline
/// shared by every planner, its rows collected ([`plan_law_into`]).
pub fn plan_law<L: ZetaLaw>(problem: &Problem, law: &L) -> Result<Trajectory> {
    let robot = problem.robot;
    let mut trajectory = Trajectory::empty(robot.n_joints(), robot.n_arms(), problem.space());
    plan_law_into(problem, law, None, &mut |s, _| {
        trajectory.samples.push(s);
        Ok(())
    })?;
    Ok(trajectory)
}

/// Integrates `law` and samples the plan at the output times, handing each row to `emit` in
/// time order as soon as it and every row before it are known (the running actuator energy
/// filled in): the whole planning pipeline shared by every planner.
///
/// The integration is sequential, the samples are not: while one thread integrates, finished
/// blocks of [`PIPELINE_BLOCK`] output times are sampled on the others, and the integrating
/// thread hands on the blocks that are done, in order. At most [`BLOCKS_AHEAD`] blocks are in
/// flight (the integrating thread helps with the sampling, or waits, beyond that), so the memory
/// is bounded whatever the number of samples. The rows are those of integrating first and
/// sampling afterwards ([`sample_integrated`]), bit for bit.
///
/// Each row is handed on with what `prepare` made of it on the thread that sampled it (the
/// sink's [`RowPreparer`]: the row's text, formatted beside the integration instead of on it).
///
/// The error is the integration's, else the first of the samples' or `emit`'s in time order;
/// nothing is handed on after an error, and the integration stops at the next output time. Rows
/// handed on before an error stand: a sink that must appear whole or not at all is committed only
/// on `Ok`.
pub fn plan_law_into<L: ZetaLaw>(
    problem: &Problem,
    law: &L,
    prepare: Option<&dyn RowPreparer>,
    emit: &mut Emit<'_>,
) -> Result<()> {
    let times = problem.sample_times();
    let blocks = times.len().div_ceil(PIPELINE_BLOCK);
    let sampled: Vec<SampledBlock> = (0..blocks).map(|_| Mutex::new(None)).collect();
    let ready = Ready::default();
    let times = &times[..];
    let n = problem.robot.n_joints();
    let mut rows = InOrder { space: problem.space(), ..InOrder::default() };
    let integrated = rayon::scope(|scope| {
        let (sampled, ready) = (&sampled, &ready);
        // a block: the index of its first output time, then θ and θ̇ of each of its times, one
        // after the other (n values each)
        let fresh = || {
            (0usize, Vec::with_capacity(PIPELINE_BLOCK * n), Vec::with_capacity(PIPELINE_BLOCK * n))
        };
        let mut block = fresh();
        let mut sent = 0usize;
        let send = &|(first, thetas, rates): (usize, Vec<f64>, Vec<f64>)| {
            scope.spawn(move |_| {
                let rows = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    let mut scratch = Scratch::default();
                    thetas
                        .chunks(n)
                        .zip(rates.chunks(n))
                        .enumerate()
                        .map(|(j, (theta, rates))| {
                            let t = times[first + j];
                            let (row, abs_power) =
                                sample_one(problem, law, theta, rates, t, &mut scratch)?;
                            let prepared = prepare.and_then(|p| p.prepare(&row));
                            Ok((row, abs_power, prepared))
                        })
                        .collect()
                }));
                let slot = &sampled[first / PIPELINE_BLOCK];
                match rows {
                    Ok(rows) => {
                        *lock(slot) = Some(rows);
                        ready.notify();
                    }
                    Err(panic) => {
                        *lock(slot) = Some(Err(lost()));
                        ready.notify();
                        std::panic::resume_unwind(panic);
                    }
                }
            });
        };
        let done = integrate_each(problem, law, times, Stepping::PLAN, |i, theta, rates| {
            if block.1.is_empty() {
                block.0 = i;
            }
            block.1.extend_from_slice(theta);
            block.2.extend_from_slice(rates);
            if block.1.len() == PIPELINE_BLOCK * n {
                send(std::mem::replace(&mut block, fresh()));
                sent += 1;
                rows.hand_on(sampled, ready, sent, BLOCKS_AHEAD, emit);
            }
            // nothing more is handed on after an error: stop integrating
            rows.error.is_none()
        });
        if done.is_ok() {
            if !block.1.is_empty() {
                send(block);
                sent += 1;
            }
            rows.hand_on(sampled, ready, sent, 0, emit);
        }
        done
    });
    integrated?;
    if let Some(e) = rows.error {
        return Err(e);
    }
    if rows.next != blocks {
        return Err(lost());
    }
    capture_check(problem, &rows.last_ee)
}

/// Where [`plan_law_into`] hands each row, in time order, with what the sink's preparer made of
/// it (if anything).
pub type Emit<'a> = dyn FnMut(Sample, Option<Vec<u8>>) -> Result<()> + Send + 'a;

fn lost() -> crate::Error {
    crate::Error::Failed {
        status: "numerical_error".into(),
        message: "a block of samples was lost".into(),
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Blocks in flight at most in [`plan_law_into`] (sent for sampling, not yet handed on).
pub const BLOCKS_AHEAD: usize = 32;

/// Tells the integrating thread that a block was sampled.
#[derive(Default)]
struct Ready(Mutex<()>, Condvar);

impl Ready {
    fn notify(&self) {
        drop(lock(&self.0));
        self.1.notify_all();
    }

    /// Returns once `slot` is filled, or soon after; runs pending work of the pool meanwhile
    /// (the block may be waiting in this thread's own queue).
    fn wait(&self, slot: &SampledBlock) {
        if let Some(rayon::Yield::Executed) = rayon::yield_now() {
            return;
        }
        let guard = lock(&self.0);
        if lock(slot).is_none() {
            let _ = self.1.wait_timeout(guard, std::time::Duration::from_millis(5));
        }
    }
}

/// The rows handed on so far: the next block due, the running actuator energy, the last row's
/// end-effectors (for the capture check) and the first error.
#[derive(Default)]
struct InOrder {
    next: usize,
    energy: f64,
    prev_abs_power: Option<(f64, f64)>,
    last_ee: Vec<f64>,
    /// the rows' frame layout, and the frames' quaternions of the last row (spatial rows)
    space: Space,
    quaternions: Vec<[f64; 4]>,
    error: Option<crate::Error>,
}

impl InOrder {
    /// Hands on the sampled blocks due, in order, until the next one is not done yet and no
    /// more than `ahead` of the `sent` blocks are in flight (`ahead` = 0: all of them).
    fn hand_on(
        &mut self,
        sampled: &[SampledBlock],
        ready: &Ready,
        sent: usize,
        ahead: usize,
        emit: &mut Emit<'_>,
    ) {
        while self.next < sent {
            let slot = &sampled[self.next];
            let Some(block) = lock(slot).take() else {
                if sent - self.next > ahead {
                    ready.wait(slot);
                    continue;
                }
                break;
            };
            self.next += 1;
            match block {
                Err(e) => {
                    self.error.get_or_insert(e);
                }
                Ok(rows) if self.error.is_none() => {
                    for (mut sample, abs_power, prepared) in rows {
                        if let Some((tp, pp)) = self.prev_abs_power {
                            self.energy += 0.5 * (sample.t - tp) * (pp + abs_power);
                        }
                        self.prev_abs_power = Some((sample.t, abs_power));
                        sample.energy = self.energy;
                        sample.continue_quaternions(self.space, &mut self.quaternions);
                        self.last_ee.clear();
                        self.last_ee.extend_from_slice(sample.ee_values());
                        if let Err(e) = emit(sample, prepared) {
                            self.error = Some(e);
                            break;
                        }
                    }
                }
                Ok(_) => {}
            }
        }
    }
}

/// Output times per block of the pipelined sampling in [`plan_law`].
pub const PIPELINE_BLOCK: usize = 64;

/// m, the largest end-effector position error at capture a written plan may have. The
/// drift-free integration reaches 1e-12 m on smooth plans (docs/model.md §5 expects < 1e-9 m); a
/// larger error means the fixed step could not follow the motion.
pub const CAPTURE_TOLERANCE: f64 = 1e-6;

/// m/s, the largest end-effector velocity error at capture a written plan may have (smooth
/// plans reach 1e-12 m/s).
pub const CAPTURE_VELOCITY_TOLERANCE: f64 = 1e-6;

/// Refuses a plan whose end-effectors miss the grapple points by more than
/// [`CAPTURE_TOLERANCE`], or their capture velocities by more than
/// [`CAPTURE_VELOCITY_TOLERANCE`] (status `numerical_error`).
pub fn check_capture(problem: &Problem, trajectory: &Trajectory) -> Result<()> {
    trajectory.samples.last().map_or(Ok(()), |last| capture_check(problem, last.ee_values()))
}

/// [`check_capture`] of the end-effector frames `last_ee` at T, one after the other (none:
/// nothing to check).
fn capture_check(problem: &Problem, last_ee: &[f64]) -> Result<()> {
    let target = &problem.scenario.target;
    let space = problem.space();
    // the largest coordinate difference
    let off = |a: &[f64], b: &[f64]| a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    for (k, (ee, v)) in
        last_ee.chunks_exact(space.frame_len()).zip(&target.capture_velocity).enumerate()
    {
        let err = off(space.velocity(ee), v);
        if !(err <= CAPTURE_VELOCITY_TOLERANCE) {
            return Err(crate::Error::Failed {
                status: "numerical_error".into(),
                message: format!(
                    "arm {} reaches its grapple point {err:.3e} m/s off the capture velocity (tolerance \
                     {CAPTURE_VELOCITY_TOLERANCE:e} m/s): the integration could not follow the reference",
                    k + 1
                ),
            });
        }
    }
    for (k, (ee, g)) in last_ee.chunks_exact(space.frame_len()).zip(&target.grapple).enumerate() {
        let err = off(space.position(ee), g);
        if !(err <= CAPTURE_TOLERANCE) {
            return Err(crate::Error::Failed {
                status: "numerical_error".into(),
                message: format!(
                    "arm {} ends {err:.3e} m from its grapple point (tolerance {CAPTURE_TOLERANCE:e} m): the \
                     integration could not follow the reference; more plan.samples (a finer step) may help",
                    k + 1
                ),
            });
        }
    }
    Ok(())
}

/// Samples a plan whose joint angles at the output times are `thetas`.
pub fn sample_plan<L: ZetaLaw>(
    problem: &Problem,
    law: &L,
    thetas: &[Vec<f64>],
) -> Result<Trajectory> {
    let times = problem.sample_times();
    let mut rates = Vec::with_capacity(thetas.len());
    for (theta, &t) in thetas.iter().zip(&times) {
        rates.push(problem.rates(law, theta, t).map_err(|f| partition_error(f, t))?.2);
    }
    sample_integrated(problem, law, &Integrated { times, theta: thetas.to_vec(), rates })
}

/// Samples an integrated plan (θ and θ̇ at the output times). The samples are independent of
/// one another, so they are computed in parallel; only the running actuator energy (a trapezoid
/// sum) is accumulated afterwards, in time order.
pub fn sample_integrated<L: ZetaLaw>(
    problem: &Problem,
    law: &L,
    integrated: &Integrated,
) -> Result<Trajectory> {
    let rows: Vec<(Sample, f64)> = (0..integrated.theta.len())
        .into_par_iter()
        .map_init(Scratch::default, |scratch, i| {
            sample_one(
                problem,
                law,
                &integrated.theta[i],
                &integrated.rates[i],
                integrated.times[i],
                scratch,
            )
        })
        .collect::<Result<_>>()?;
    Ok(accumulate_energy(problem, rows))
}

/// The trajectory of sampled rows in time order, with the running actuator energy (a trapezoid
/// sum of Σ|τ_i θ̇_i|) filled in.
fn accumulate_energy(problem: &Problem, rows: Vec<(Sample, f64)>) -> Trajectory {
    let (n, a) = (problem.robot.n_joints(), problem.robot.n_arms());
    let mut samples = Vec::with_capacity(rows.len());
    let mut energy = 0.0;
    let mut prev_abs_power: Option<(f64, f64)> = None;
    let mut quaternions = Vec::new();
    for (mut sample, abs_power) in rows {
        if let Some((tp, pp)) = prev_abs_power {
            energy += 0.5 * (sample.t - tp) * (pp + abs_power);
        }
        prev_abs_power = Some((sample.t, abs_power));
        sample.energy = energy;
        sample.continue_quaternions(problem.space(), &mut quaternions);
        samples.push(sample);
    }
    Trajectory { n_joints: n, n_arms: a, space: problem.space(), samples }
}

/// Storage one sampling thread reuses from row to row: the partitioning and the dual θ, θ̇.
#[derive(Default)]
struct Scratch {
    part: Partition<Dual64>,
    theta: Vec<Dual64>,
    rates: Vec<Dual64>,
    zeta: Vec<Dual64>,
}

/// One output row at time `t` (its `energy` left at 0), and Σ|τ_i θ̇_i| there.
fn sample_one<L: ZetaLaw>(
    problem: &Problem,
    law: &L,
    theta: &[f64],
    dq: &[f64],
    t: f64,
    scratch: &mut Scratch,
) -> Result<(Sample, f64)> {
    let Scratch { part: affine, theta: th_d, rates: dq_d, zeta: zeta_d } = scratch;
    th_d.clear();
    th_d.extend(theta.iter().zip(dq).map(|(&q, &v)| Dual64::new(q, v)));
    let robot = problem.robot;
    // the torques and the KE read H only where the model forms them from it
    let extent = if robot.reads_joint_inertia() { Extent::Full } else { Extent::Rates };
    problem
        .rates_into(law, th_d, Dual64::new(t, 1.0), affine, dq_d, zeta_d, extent)
        .map_err(|f| partition_error(f, t))?;
    let mut sample = Sample::zeroed(t, robot.n_joints(), robot.n_arms(), problem.space());
    let row = sample.parts_mut();
    row.q.copy_from_slice(theta);
    // θ̇ and θ̈: the real and dual parts of the law's rates. The configuration's values come
    // through the model's own formulas as real parts of dual evaluations, which depend on the
    // real parts of their inputs only
    for ((v, a), x) in row.dq.iter_mut().zip(row.ddq.iter_mut()).zip(dq_d.iter()) {
        (*v, *a) = (x.re, x.eps);
    }
    // the full ζ̇ of `plan.zeta`'s order: zero on the rows of J_ω that vanish
    problem.rows.expand_zeta_into(zeta_d.iter().map(|z| z.re), row.zeta);
    let (dq, ddq) = (&*row.dq, &*row.ddq);
    let rates = Rates { q: theta, dual: dq_d, dq, ddq };
    let seen = Observation { tau: row.tau, base: row.base, ee: row.ee };
    let ke = robot.observe(&affine.data, &problem.attitude, &problem.r_c, rates, seen);
    sample.ke = ke;
    sample.power = dot(sample.tau(), sample.dq());
    let abs_power: f64 = sample.tau().iter().zip(sample.dq()).map(|(x, y)| (x * y).abs()).sum();
    Ok((sample, abs_power))
}
