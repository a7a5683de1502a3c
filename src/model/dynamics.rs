//! Free-floating inverse dynamics (docs/model.md §7): the joint torques that produce θ̈ with zero
//! external base wrench, valid for any base rate ω0.
//!
//! With the system CoM fixed, the motion is Lagrangian in q = (φ0, θ) with
//! T = ½ q̇ᵀ M(θ) q̇, M = [[Ĩ_b, Ĩ_bm], [Ĩ_bmᵀ, H]] (independent of φ0). The equations
//! M q̈ + Ṁ q̇ − ∂T/∂q = (0, τ) give, from the first row, ω̇0 = −(Ĩ_bm θ̈ + (Ṁq̇)_0)/Ĩ_b and then τ.
//! The partial derivatives ∂M/∂θ_j come exactly from forward-mode dual numbers.
//! (The simulator of `rpl simulate` uses a different, Newton–Euler route.)

use num_dual::Dual64;

use super::Model;
use super::kinematics::Kinematics;
use super::momentum::Inertia;

/// Torques and base acceleration of one instant.
#[derive(Debug, Clone)]
pub struct InverseDynamics {
    /// N·m, joint torques
    pub tau: Vec<f64>,
    /// rad/s², ω̇0
    pub base_accel: f64,
}

/// Joint torques for joint accelerations `theta_ddot` at (θ, θ̇) and base rate `omega0`.
///
/// One dual evaluation along the motion q̇ = (ω0, θ̇) yields every time derivative needed:
/// Ṁ (the dual part of M), the body velocities ṡ_i and the rates of the Jacobian columns
/// d/dt ∂s_i/∂θ_j, whence ∂T/∂θ_j = Σ_i m_i ṡ_i · d/dt(∂s_i/∂θ_j) (the J_c terms cancel since
/// Σ m_i ṡ_i = 0, and φ̇_i does not depend on θ).
pub fn inverse_dynamics(
    model: &Model,
    phi0: f64,
    theta: &[f64],
    omega0: f64,
    theta_dot: &[f64],
    theta_ddot: &[f64],
) -> InverseDynamics {
    let th: Vec<Dual64> = theta.iter().zip(theta_dot).map(|(&q, &v)| Dual64::new(q, v)).collect();
    let kin = Kinematics::new(model, Dual64::new(phi0, omega0), &th);
    let dm = Inertia::new(model, &kin);
    let mut tau = vec![0.0; model.n_joints()];
    let base_accel =
        inverse_dynamics_into(model, &kin, &dm, omega0, theta_dot, theta_ddot, &mut tau);
    InverseDynamics { tau, base_accel }
}

/// The torques of [`inverse_dynamics`] from kinematics and inertia already evaluated on dual
/// numbers along the motion, i.e. at (φ0 + ε ω0, θ + ε θ̇) (a planner that computed θ̈ that way
/// reuses them), written into `tau` (n long); returns ω̇0.
pub fn inverse_dynamics_into(
    model: &Model,
    kin: &Kinematics<Dual64>,
    dm: &Inertia<Dual64>,
    omega0: f64,
    theta_dot: &[f64],
    theta_ddot: &[f64],
    tau: &mut [f64],
) -> f64 {
    let n = model.n_joints();
    let (ib, dib) = (dm.ib.re, dm.ib.eps);

    // ∂T/∂θ_j, gathered in `tau` until the torques replace it
    let grad_t = &mut *tau;
    grad_t.fill(0.0);
    let vc = [kin.rho_c[0].eps, kin.rho_c[1].eps];
    let mut body = 1;
    let mut joint = 0;
    for arm in &model.arms {
        let first = joint;
        for link in &arm.links {
            let r = kin.rho[body];
            let v = [r[0].eps - vc[0], r[1].eps - vc[1]];
            for (j, g) in grad_t.iter_mut().enumerate().take(joint + 1).skip(first) {
                let col = kin.column(r, j);
                *g += link.mass * (v[0] * col[0].eps + v[1] * col[1].eps);
            }
            body += 1;
            joint += 1;
        }
    }
    // Ṁ q̇ (dual parts of Ĩ_b, Ĩ_bm and H), then ω̇0 and τ from the real parts
    let dot_with = |part: fn(&Dual64) -> f64, v: &[f64]| {
        dm.ibm.iter().zip(v).fold(0.0, |acc, (x, y)| acc + part(x) * y)
    };
    let mdot_q0 = dib * omega0 + dot_with(|x| x.eps, theta_dot);
    let base_accel = -(dot_with(|x| x.re, theta_ddot) + mdot_q0) / ib;
    for (r, t) in tau.iter_mut().enumerate().take(n) {
        let row = &dm.h[r * n..(r + 1) * n];
        let mdot_q =
            dm.ibm[r].eps * omega0 + row.iter().zip(theta_dot).map(|(h, v)| h.eps * v).sum::<f64>();
        let h_ddot: f64 = row.iter().zip(theta_ddot).map(|(h, a)| h.re * a).sum();
        *t = dm.ibm[r].re * base_accel + h_ddot + mdot_q - *t;
    }
    base_accel
}
