//! A proof, before any solve, that `optimal.joint_rate_limit` cannot be met.
//!
//! Along a reactionless plan the end-effectors follow the task reference of eqs. (10)–(11)
//! (the drift-free tracking of docs/model.md §5 starts on it and stays on it), so at every t the
//! linear velocity of end-effector k is v_k(t) = ẋ_ref,k(t), whatever ζ̇ the planner picks.
//! That velocity is J_g θ̇ (eq. 5) with the system CoM fixed and ω0 = 0:
//! x_e,k = r_c + e_k(θ) − Σ_i (m_i/M) ρ_i(θ), all relative to the base CoM, so
//! ∂x_e,k/∂θ_j = ẑ × [ [j on arm k] (e_k − p_j) − Σ_{i distal of j} (m_i/M)(ρ_i − p_j) ],
//! p_j the position of joint j. With the triangle inequality,
//! |∂x_e,k/∂θ_j| ≤ K_kj = [j on arm k] Σ_{l ≥ j} l_l + Σ_{i ≥ j} (m_i/M) (Σ_{j ≤ l < i} l_l + c_i)
//! for every configuration, hence |v_k| ≤ Σ_j K_kj |θ̇_j| ≤ L Σ_j K_kj whenever |θ̇_j| ≤ L.
//! If max_t |ẋ_ref,k(t)| exceeds that bound, no choice of ζ̇(t) can keep every joint rate
//! within L: the problem is infeasible (status `infeasible`), proved from the geometry alone.

use crate::reactionless::Problem;

/// K_kj summed over j: the largest end-effector speed (m/s) of arm k per rad/s of joint-rate
/// bound, over all configurations.
pub fn speed_per_rate(problem: &Problem, k: usize) -> f64 {
    let model = problem.model;
    let m_total = model.total_mass();
    let mut sum = 0.0;
    for (a, arm) in model.arms.iter().enumerate() {
        let links = &arm.links;
        for j in 0..links.len() {
            let mut kj = 0.0;
            if a == k {
                kj += links[j..].iter().map(|l| l.length).sum::<f64>();
            }
            for i in j..links.len() {
                let reach = links[j..i].iter().map(|l| l.length).sum::<f64>() + links[i].com.abs();
                kj += links[i].mass / m_total * reach;
            }
            sum += kj;
        }
    }
    sum
}

/// Number of sample times of the reference speed (the quintic's speed is smooth; the sampled
/// maximum is a valid lower bound of the true one, so sampling cannot produce a false proof).
const SAMPLES: usize = 2001;

/// Some(reason) when the joint-rate limit is provably impossible (see the module docs).
pub fn rate_limit_infeasible(problem: &Problem) -> Option<String> {
    let limit = problem.scenario.optimal.joint_rate_limit?;
    let arms = problem.model.n_arms();
    for k in 0..arms {
        let (mut best, mut at) = (0.0f64, 0.0);
        for s in 0..SAMPLES {
            let t = problem.horizon * s as f64 / (SAMPLES - 1) as f64;
            let vx: f64 = problem.reference[2 * k].velocity(t);
            let vy: f64 = problem.reference[2 * k + 1].velocity(t);
            let v = vx.hypot(vy);
            if v > best {
                best = v;
                at = t;
            }
        }
        let reach = limit * speed_per_rate(problem, k);
        if best > reach * (1.0 + 1e-9) {
            return Some(format!(
                "optimal.joint_rate_limit = {limit} rad/s cannot be met: end-effector {} must move at {best:.4e} m/s at \
                 t = {at:.3} s (eqs. 10-11), but joint rates within the limit move it at most {reach:.4e} m/s in any \
                 configuration",
                k + 1
            ));
        }
    }
    None
}
