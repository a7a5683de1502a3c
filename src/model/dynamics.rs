//! Free-floating inverse dynamics (physics.md §7): the joint torques that produce θ̈ with zero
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
use super::momentum::{Inertia, dot};

/// Torques and base acceleration of one instant.
#[derive(Debug, Clone)]
pub struct InverseDynamics {
    /// N·m, joint torques
    pub tau: Vec<f64>,
    /// rad/s², ω̇0
    pub base_accel: f64,
}

/// Joint torques for joint accelerations `theta_ddot` at (θ, θ̇) and base rate `omega0`.
pub fn inverse_dynamics(
    model: &Model,
    phi0: f64,
    theta: &[f64],
    omega0: f64,
    theta_dot: &[f64],
    theta_ddot: &[f64],
) -> InverseDynamics {
    let n = model.n_joints();
    let inertia = Inertia::new(model, &Kinematics::new(model, phi0, theta));
    // Ṁq̇ and ∂T/∂θ from the n partial derivatives ∂M/∂θ_j.
    let mut mdot_q0 = 0.0; // (Ṁ q̇)_0
    let mut mdot_q = vec![0.0; n]; // (Ṁ q̇)_θ
    let mut grad_t = vec![0.0; n];
    let phi0_d = Dual64::from_re(phi0);
    let mut th: Vec<Dual64> = theta.iter().map(|&v| Dual64::from_re(v)).collect();
    let qd: Vec<Dual64> = theta_dot.iter().map(|&v| Dual64::from_re(v)).collect();
    let w0 = Dual64::from_re(omega0);
    for j in 0..n {
        th[j].eps = 1.0;
        let dm = Inertia::new(model, &Kinematics::new(model, phi0_d, &th));
        th[j].eps = 0.0;
        grad_t[j] = dm.kinetic_energy(w0, &qd).eps;
        let v = theta_dot[j];
        if v != 0.0 {
            // Ṁ = Σ_j θ̇_j ∂M/∂θ_j
            let dibm: Vec<f64> = dm.ibm.iter().map(|x| x.eps).collect();
            mdot_q0 += v * (dm.ib.eps * omega0 + dot(&dibm, theta_dot));
            for r in 0..n {
                let mut row = dibm[r] * omega0;
                for c in 0..n {
                    row += dm.h[r * n + c].eps * theta_dot[c];
                }
                mdot_q[r] += v * row;
            }
        }
    }
    let base_accel = -(dot(&inertia.ibm, theta_ddot) + mdot_q0) / inertia.ib;
    let h_ddot = inertia.h_times(theta_ddot);
    let tau = (0..n)
        .map(|r| inertia.ibm[r] * base_accel + h_ddot[r] + mdot_q[r] - grad_t[r])
        .collect();
    InverseDynamics { tau, base_accel }
}
