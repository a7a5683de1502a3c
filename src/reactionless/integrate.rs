//! Drift-free integration of θ (physics.md §5): classical fixed-step RK4 on
//! θ̇ = J_g⁺ ṫ_e(ṫ^i(θ, t), ζ̇), with ṫ^i carrying the tracking feedback K (x_ref − x_e), so
//! integration error does not accumulate. The step is the output spacing divided into the fewest
//! equal substeps of at most [`MAX_STEP`]. Both singularity measures are checked at every step.

use super::{Problem, SingularityMonitor, ZetaLaw, partition_error};
use crate::error::Result;

/// s, the largest integration step whatever `samples` asks for (physics.md §5).
pub const MAX_STEP: f64 = 0.01;

/// θ at every output sample time, from θ(0) = the scenario's initial joint angles.
pub fn integrate<L: ZetaLaw>(problem: &Problem, law: &L) -> Result<Vec<Vec<f64>>> {
    let samples = problem.samples;
    let dt_out = problem.horizon / (samples - 1) as f64;
    let substeps = (dt_out / MAX_STEP - 1e-9).ceil().max(1.0) as usize;
    let mut theta = problem.scenario.initial.joint_angles.clone();
    let mut out = Vec::with_capacity(samples);
    out.push(theta.clone());
    let n = theta.len();
    let rate = |th: &[f64], t: f64| -> Result<Vec<f64>> {
        problem.rates(law, th, t).map(|(_, _, dq)| dq).map_err(|f| partition_error(f, t))
    };
    let mut tmp = vec![0.0; n];
    let mut monitor = SingularityMonitor::new();
    for i in 0..samples - 1 {
        let t0 = problem.sample_time(i);
        let t1 = problem.sample_time(i + 1);
        let h = (t1 - t0) / substeps as f64;
        for s in 0..substeps {
            let t = t0 + h * s as f64;
            let (affine, _, k1) =
                problem.rates(law, &theta, t).map_err(|f| partition_error(f, t))?;
            monitor.check(problem, &affine, t)?;
            for j in 0..n {
                tmp[j] = theta[j] + 0.5 * h * k1[j];
            }
            let k2 = rate(&tmp, t + 0.5 * h)?;
            for j in 0..n {
                tmp[j] = theta[j] + 0.5 * h * k2[j];
            }
            let k3 = rate(&tmp, t + 0.5 * h)?;
            for j in 0..n {
                tmp[j] = theta[j] + h * k3[j];
            }
            let k4 = rate(&tmp, t + h)?;
            for j in 0..n {
                theta[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
        out.push(theta.clone());
    }
    let t_end = problem.horizon;
    let (affine, _, _) = problem.rates(law, &theta, t_end).map_err(|f| partition_error(f, t_end))?;
    monitor.check(problem, &affine, t_end)?;
    Ok(out)
}
