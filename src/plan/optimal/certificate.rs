//! A proof, before any solve, that `optimal.joint_rate_limit` cannot be met.
//!
//! Along a reactionless plan the end-effectors follow the task reference of eqs. (10)–(11)
//! (the drift-free tracking of docs/model.md §5 starts on it and stays on it), so at every t the
//! linear velocity of end-effector k is v_k(t) = ẋ_ref,k(t), whatever ζ̇ the planner picks.
//! That velocity is J_g θ̇ (eq. 5) with the system CoM fixed and ω0 = 0. The robot model bounds
//! each column, |∂x_e,k/∂θ_j| ≤ K_kj for every configuration
//! ([`crate::model::RobotModel::speed_per_rate`] gives Σ_j K_kj), hence
//! |v_k| ≤ Σ_j K_kj |θ̇_j| ≤ L Σ_j K_kj whenever |θ̇_j| ≤ L.
//! If max_t |ẋ_ref,k(t)| exceeds that bound, no choice of ζ̇(t) can keep every joint rate
//! within L: the problem is infeasible (status `infeasible`), proved from the geometry alone.

use crate::model::RobotModel;
use crate::reactionless::Problem;

/// Number of sample times of the reference speed (the quintic's speed is smooth; the sampled
/// maximum is a valid lower bound of the true one, so sampling cannot produce a false proof).
const SAMPLES: usize = 2001;

/// Some(reason) when the joint-rate limit is provably impossible (see the module docs).
pub fn rate_limit_infeasible(problem: &Problem) -> Option<String> {
    let limit = problem.scenario.optimal.joint_rate_limit?;
    let lin = problem.robot.dims().lin;
    for (k, arm) in problem.reference.chunks_exact(lin).enumerate() {
        let (mut best, mut at) = (0.0f64, 0.0);
        for s in 0..SAMPLES {
            let t = problem.horizon * s as f64 / (SAMPLES - 1) as f64;
            let v = speed(arm.iter().map(|q| q.velocity(t)));
            if v > best {
                best = v;
                at = t;
            }
        }
        let reach = limit * problem.robot.speed_per_rate(k);
        if best > reach * (1.0 + 1e-9) {
            return Some(format!(
                "optimal.joint_rate_limit = {} rad/s cannot be met: end-effector {} must move at {best:.4e} m/s at \
                 t = {at:.3} s (eqs. 10-11), but joint rates within the limit move it at most {reach:.4e} m/s in any \
                 configuration",
                crate::output::csv_io::format_f64(limit),
                k + 1
            ));
        }
    }
    None
}

/// |v| of a velocity's components: hypot for two (the planar case, as exact as it gets), the
/// root of the sum of squares otherwise.
fn speed(v: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.collect();
    match v[..] {
        [x, y] => x.hypot(y),
        _ => v.iter().map(|x| x * x).sum::<f64>().sqrt(),
    }
}
