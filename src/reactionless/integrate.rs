//! Drift-free integration of θ (docs/model.md §5): classical fixed-step RK4 on
//! θ̇ = θ̇(θ, ṫ^i(θ, t), ζ̇) of the joint-space law, with ṫ^i carrying the tracking feedback K (x_ref − x_e), so
//! integration error does not accumulate. Between two output times the step is their spacing
//! divided into the fewest equal substeps of at most `max_step` ([`MAX_STEP`] for written plans).
//! The singularity measures are checked at every stage, the determinant signs at every step
//! ([`SingularityMonitor`]).

use super::{Extent, Partition, Problem, SingularityMonitor, ZetaLaw, partition_error};
use crate::error::{Error, Result};

/// s, the largest integration step of a written plan whatever `samples` asks for
/// (docs/model.md §5).
pub const MAX_STEP: f64 = 0.01;

/// rad, the largest change of any joint angle over one RK4 step. Beyond it the fixed step no
/// longer resolves the motion (it happens when a path passes through or close to a singular
/// configuration between two steps, with joint rates of hundreds of rad/s): the plan is refused
/// with status `numerical_error` rather than written.
pub const MAX_JOINT_STEP: f64 = 0.3;

/// How finely an integration steps, and how far one step may move a joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stepping {
    /// s, the largest RK4 step
    pub max_step: f64,
    /// rad, the largest change of a joint angle over one step before the integration is refused
    pub max_joint_step: f64,
}

impl Stepping {
    /// Written plans: steps of at most [`MAX_STEP`], joints moving at most [`MAX_JOINT_STEP`].
    pub const PLAN: Stepping = Stepping { max_step: MAX_STEP, max_joint_step: MAX_JOINT_STEP };

    /// Guesses and restorations (the optimal planner's): steps of at most `max_step`, no
    /// resolution guard.
    pub fn coarse(max_step: f64) -> Stepping {
        Stepping { max_step, max_joint_step: f64::INFINITY }
    }
}

/// θ and θ̇ at each output time.
#[derive(Debug, Clone, Default)]
pub struct Integrated {
    pub times: Vec<f64>,
    pub theta: Vec<Vec<f64>>,
    /// the law's θ̇ at each output time (the first RK4 stage of the step that starts there)
    pub rates: Vec<Vec<f64>>,
}

/// θ at every output sample time, from θ(0) = the scenario's initial joint angles.
pub fn integrate<L: ZetaLaw>(problem: &Problem, law: &L) -> Result<Vec<Vec<f64>>> {
    Ok(integrate_times(problem, law, &problem.sample_times(), Stepping::PLAN)?.theta)
}

/// θ and θ̇ at each of `times` (increasing, `times[0]` = 0), RK4 with steps as `stepping` says.
pub fn integrate_times<L: ZetaLaw>(
    problem: &Problem,
    law: &L,
    times: &[f64],
    stepping: Stepping,
) -> Result<Integrated> {
    let mut out = Integrated {
        times: times.to_vec(),
        theta: Vec::with_capacity(times.len()),
        rates: Vec::with_capacity(times.len()),
    };
    integrate_each(problem, law, times, stepping, |_, theta, rates| {
        out.theta.push(theta.to_vec());
        out.rates.push(rates.to_vec());
        true
    })?;
    Ok(out)
}

/// [`integrate_times`], handing θ and θ̇ at each output time to `sink` (with the time's index)
/// as soon as they are known, so that the samples can be processed while the integration goes on.
/// The integration stops, with `Ok`, where `sink` returns false (its user no longer wants the
/// plan).
pub fn integrate_each<L: ZetaLaw>(
    problem: &Problem,
    law: &L,
    times: &[f64],
    stepping: Stepping,
    mut sink: impl FnMut(usize, &[f64], &[f64]) -> bool,
) -> Result<()> {
    let Stepping { max_step, max_joint_step } = stepping;
    let mut theta = problem.scenario.initial.joint_angles.clone();
    let n = theta.len();
    // one partition for the first stage (the monitor reads it), one reused by the other three
    let mut first = Partition::empty();
    let mut stage = Partition::empty();
    let (mut k1, mut k2, mut k3, mut k4) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut zeta, mut zeta_stage) = (Vec::new(), Vec::new());
    let zeta_law = law.needs_zeta_law();
    let mut rate = |th: &[f64], t: f64, k: &mut Vec<f64>| -> Result<()> {
        problem
            .rates_into(law, th, t, &mut stage, k, &mut zeta_stage, Extent::Rates)
            .map_err(|f| partition_error(f, t))?;
        SingularityMonitor::check_stage(problem, &stage, t, zeta_law)
    };
    let mut monitor = SingularityMonitor::new();
    let mut tmp = vec![0.0; n];
    for (i, &t0) in times.iter().enumerate() {
        let t1 = times.get(i + 1).copied();
        let substeps = t1.map_or(1, |t1| ((t1 - t0) / max_step - 1e-9).ceil().max(1.0) as usize);
        let h = t1.map_or(0.0, |t1| (t1 - t0) / substeps as f64);
        for s in 0..substeps {
            let t = t0 + h * s as f64;
            problem
                .rates_into(law, &theta, t, &mut first, &mut k1, &mut zeta, Extent::Rates)
                .map_err(|f| partition_error(f, t))?;
            monitor.check(problem, &first, t, zeta_law)?;
            if s == 0 && !sink(i, &theta, &k1) {
                return Ok(());
            }
            if t1.is_none() {
                break;
            }
            for j in 0..n {
                tmp[j] = theta[j] + 0.5 * h * k1[j];
            }
            rate(&tmp, t + 0.5 * h, &mut k2)?;
            for j in 0..n {
                tmp[j] = theta[j] + 0.5 * h * k2[j];
            }
            rate(&tmp, t + 0.5 * h, &mut k3)?;
            for j in 0..n {
                tmp[j] = theta[j] + h * k3[j];
            }
            rate(&tmp, t + h, &mut k4)?;
            for j in 0..n {
                let step = h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
                if !(step.abs() <= max_joint_step) {
                    // a narrow dip of a measure between the stages shows as a jump in the rates:
                    // look for it inside the step before calling the step unresolved
                    locate_singularity(problem, law, &theta, t, h, zeta_law, REFINE_DEPTH)?;
                    return Err(Error::Failed {
                        status: "numerical_error".into(),
                        message: format!(
                            "joint q{} moves {:.3} rad in one {} s step at t = {t:.4} s (more than {max_joint_step} rad): \
                             the path passes through or near a singular configuration between steps",
                            j + 1,
                            step.abs(),
                            step_text(h)
                        ),
                    });
                }
                theta[j] += step;
            }
        }
    }
    Ok(())
}

/// s, a step as messages print it: to the microsecond, trailing zeros dropped (`0.01`, where
/// the step is 0.00999999999999801 after the division of the output interval); below 1 ms to four
/// significant digits (`2.500e-4`).
fn step_text(h: f64) -> String {
    if h < 1e-3 {
        return format!("{h:.3e}");
    }
    crate::output::csv_io::format_trimmed(h, 6)
}

/// Pieces a step is cut into when looking for a singularity inside it, and how many times a
/// piece that still moves a joint too far is cut again.
const REFINE_PIECES: usize = 64;
const REFINE_DEPTH: usize = 2;

/// Integrates the step [t, t + h] from θ again in [`REFINE_PIECES`] RK4 pieces with every stage's
/// measures checked (a piece that still moves a joint by more than [`MAX_JOINT_STEP`] / pieces
/// is cut again, `depth` more times), so that a measure that dips below its threshold between
/// the stages of the step is reported with its status, time and value. Ok when none does.
fn locate_singularity<L: ZetaLaw>(
    problem: &Problem,
    law: &L,
    theta: &[f64],
    t: f64,
    h: f64,
    zeta_law: bool,
    depth: usize,
) -> Result<()> {
    let n = theta.len();
    let mut theta = theta.to_vec();
    let mut part = Partition::empty();
    let mut zeta = Vec::new();
    let mut rate = |th: &[f64], t: f64| -> Result<Vec<f64>> {
        let mut k = Vec::with_capacity(n);
        problem
            .rates_into(law, th, t, &mut part, &mut k, &mut zeta, Extent::Rates)
            .map_err(|f| partition_error(f, t))?;
        SingularityMonitor::check_stage(problem, &part, t, zeta_law)?;
        Ok(k)
    };
    let dt = h / REFINE_PIECES as f64;
    let along = |th: &[f64], k: &[f64], s: f64| -> Vec<f64> {
        th.iter().zip(k).map(|(a, b)| a + s * b).collect()
    };
    for piece in 0..REFINE_PIECES {
        let tp = t + dt * piece as f64;
        let k1 = rate(&theta, tp)?;
        let k2 = rate(&along(&theta, &k1, 0.5 * dt), tp + 0.5 * dt)?;
        let k3 = rate(&along(&theta, &k2, 0.5 * dt), tp + 0.5 * dt)?;
        let k4 = rate(&along(&theta, &k3, dt), tp + dt)?;
        let inc: Vec<f64> =
            (0..n).map(|j| dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])).collect();
        if depth > 0 && inc.iter().any(|x| !(x.abs() <= MAX_JOINT_STEP / REFINE_PIECES as f64)) {
            locate_singularity(problem, law, &theta, tp, dt, zeta_law, depth - 1)?;
        }
        theta.iter_mut().zip(&inc).for_each(|(a, b)| *a += b);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_step_is_printed_to_the_microsecond_or_four_digits() {
        let cases = [(0.00999999999999801, "0.01"), (0.02, "0.02"), (1.0 / 3.0, "0.333333")];
        for (h, want) in cases.into_iter().chain([(2.5e-4, "2.500e-4"), (1.0, "1")]) {
            assert_eq!(super::step_text(h), want, "{h}");
        }
    }
}
