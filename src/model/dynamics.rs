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
use super::momentum::{Inertia, body_velocity};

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
/// Ṁ (the dual parts of Ĩ_b and Ĩ_bm, and Ḣθ̇ within the dual part of H u, see
/// [`inverse_dynamics_into`]), the body velocities ṡ_i and the rates of the Jacobian columns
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
    let rates: Vec<Dual64> =
        theta_dot.iter().zip(theta_ddot).map(|(&v, &a)| Dual64::new(v, a)).collect();
    let kin = Kinematics::new(model, Dual64::new(phi0, omega0), &th);
    let mut dm = Inertia::empty();
    dm.update_coupling(model, &kin);
    let mut tau = vec![0.0; model.n_joints()];
    let (base_accel, _) = inverse_dynamics_into(model, &kin, &dm, omega0, &rates, &mut tau);
    InverseDynamics { tau, base_accel }
}

/// The torques of [`inverse_dynamics`] from kinematics and inertia already evaluated on dual
/// numbers along the motion, i.e. at (φ0 + ε ω0, θ + ε θ̇) (a planner that computed θ̈ that way
/// reuses them), for the dual rates `rates` = θ̇ + ε θ̈, written into `tau` (n long). Returns
/// ω̇0 and the joint kinetic energy ½ θ̇ᵀHθ̇ (J).
///
/// H is not formed (`dm` may come from [`Inertia::update_coupling`]): the terms H θ̈ + Ḣ θ̇ are
/// the ε part of the generalized momentum H u, u = θ̇ + ε θ̈, taken from the bodies' velocities
/// J_i u as Σ_i m_i J_iᵀ(J_i u) + I_i a_iᵀ(a_i u) − M J_cᵀ(J_c u); its real part gives the KE.
pub fn inverse_dynamics_into(
    model: &Model,
    kin: &Kinematics<Dual64>,
    dm: &Inertia<Dual64>,
    omega0: f64,
    rates: &[Dual64],
    tau: &mut [f64],
) -> (f64, f64) {
    let n = model.n_joints();
    let (ib, dib) = (dm.ib.re, dm.ib.eps);
    let zero = Dual64::from(0.0);
    // ε(H u) − ∂T/∂θ, gathered in `tau` until the torques replace it
    tau.fill(0.0);
    let vc = [kin.rho_c[0].eps, kin.rho_c[1].eps];
    let mut ke = 0.0;
    let mut joint = 0;
    for arm in &model.arms {
        let first = joint;
        let mut omega = zero;
        for link in &arm.links {
            let r = kin.rho[joint + 1];
            // ṡ_i, the body's velocity relative to the system CoM
            let s_dot = [r[0].eps - vc[0], r[1].eps - vc[1]];
            omega += rates[joint];
            let v = body_velocity(model, kin, joint, rates);
            ke += (v[0].re * v[0].re + v[1].re * v[1].re) * link.mass
                + omega.re * omega.re * link.inertia;
            for (j, t) in tau.iter_mut().enumerate().take(joint + 1).skip(first) {
                let col = kin.column(r, j);
                let momentum = (col[0] * v[0] + col[1] * v[1]) * link.mass + omega * link.inertia;
                // ∂T/∂θ_j = Σ_i m_i ṡ_i · d/dt(∂s_i/∂θ_j)
                *t += momentum.eps - link.mass * (s_dot[0] * col[0].eps + s_dot[1] * col[1].eps);
            }
            joint += 1;
        }
    }
    let m_total = model.total_mass();
    let jc = &dm.jc[..n];
    let vcu = jc
        .iter()
        .zip(rates)
        .fold([zero, zero], |acc, (c, &u)| [acc[0] + c[0] * u, acc[1] + c[1] * u]);
    ke = (ke - (vcu[0].re * vcu[0].re + vcu[1].re * vcu[1].re) * m_total) * 0.5;
    for (t, c) in tau.iter_mut().zip(jc) {
        *t -= ((c[0] * vcu[0] + c[1] * vcu[1]) * m_total).eps;
    }
    // Ṁ q̇'s base row (dual parts of Ĩ_b and Ĩ_bm), then ω̇0 and τ
    let mdot_q0 = dib * omega0 + dm.ibm.iter().zip(rates).fold(0.0, |a, (x, u)| a + x.eps * u.re);
    let base_accel =
        -(dm.ibm.iter().zip(rates).fold(0.0, |a, (x, u)| a + x.re * u.eps) + mdot_q0) / ib;
    for (t, x) in tau.iter_mut().zip(&dm.ibm) {
        *t += x.re * base_accel + x.eps * omega0;
    }
    (base_accel, ke)
}
