//! Free-floating inverse dynamics of the spatial robot with the base wrench zero:
//! `[H_bb H_bm; H_mb H_mm] [a_b; θ̈] + [c_b; c_m] = [0; τ]`, solved for a_b and τ, with the bias
//! evaluated at the zero-momentum base twist v_b = −H_bb⁻¹ H_bm θ̇.
//!
//! **Base twist representation**: v_b = [v_x, v_y, v_z, ω_x, ω_y, ω_z], the velocity of the
//! root link frame's origin and the base angular velocity, both in W; a_b = [a_x, …, ω̇_z] is
//! its time derivative (the origin's acceleration and the angular acceleration, in W).
//!
//! Route: a Newton–Euler pass (forward: body rates and accelerations; backward: the force and
//! moment each joint transmits, τ_j = z_j · n_j) gives, for a trial a_b, the base wrench it
//! needs. That wrench is affine in a_b, with the whole system as one rigid body: a force
//! f = M (a_o + ω̇ × r_c) and a moment about the CoM Ĩ_b ω̇. A first pass at a_b = 0 yields the
//! wrench (f_0, n_0) about the root origin, so the a_b that cancels it is
//! ω̇ = −Ĩ_b⁻¹ (n_0 − r_c × f_0), a_o = −f_0 / M − ω̇ × r_c, and a second pass at that a_b gives
//! τ (and a base wrench at round-off).

use super::SpatialModel;
use super::algebra::{
    Mat3, add, cross, dot, inverse_sym, mat_vec, rotate_tensor, scale, sub, zero3,
};
use super::kinematics::SpatialKinematics;
use super::momentum::SpatialInertia;

/// Torques and base motion of one instant.
#[derive(Debug, Clone)]
pub struct SpatialInverseDynamics {
    /// N·m, joint torques
    pub tau: Vec<f64>,
    /// a_b = [a_x, a_y, a_z, ω̇_x, ω̇_y, ω̇_z]: the root origin's acceleration (m/s²) and the
    /// base angular acceleration (rad/s²), in W
    pub base_accel: [f64; 6],
    /// v_b = [v_x, v_y, v_z, ω_x, ω_y, ω_z]: the zero-momentum base twist (m/s, rad/s), in W
    pub base_twist: [f64; 6],
}

/// Joint torques for `theta_ddot` at (θ, θ̇), base attitude `base_rot`, at the zero-momentum
/// base twist and with zero base wrench.
pub fn inverse_dynamics(
    model: &SpatialModel,
    base_rot: &Mat3,
    theta: &[f64],
    theta_dot: &[f64],
    theta_ddot: &[f64],
) -> SpatialInverseDynamics {
    let kin = SpatialKinematics::new(model, base_rot, theta);
    let mut inertia = SpatialInertia::empty();
    inertia.update_coupling(model, &kin);
    inverse_dynamics_from(model, &kin, &inertia, theta_dot, theta_ddot)
}

/// [`inverse_dynamics`] from kinematics and inertia already evaluated at the configuration
/// (the coupling, [`SpatialInertia::update_coupling`], suffices).
pub fn inverse_dynamics_from(
    model: &SpatialModel,
    kin: &SpatialKinematics<f64>,
    inertia: &SpatialInertia<f64>,
    theta_dot: &[f64],
    theta_ddot: &[f64],
) -> SpatialInverseDynamics {
    let twist = zero_momentum_twist(model, kin, inertia, theta_dot);
    let (_, wrench) = newton_euler(model, kin, &twist, &[0.0; 6], theta_dot, theta_ddot);
    let f0 = [wrench[0], wrench[1], wrench[2]];
    let n0 = [wrench[3], wrench[4], wrench[5]];
    let r_c = kin.rho_c;
    let w_dot = mat_vec(&inverse_sym(&inertia.ib), sub(cross(r_c, f0), n0));
    let a_o = sub(scale(f0, -1.0 / model.total_mass()), cross(w_dot, r_c));
    let base_accel = [a_o[0], a_o[1], a_o[2], w_dot[0], w_dot[1], w_dot[2]];
    let (tau, _) = newton_euler(model, kin, &twist, &base_accel, theta_dot, theta_ddot);
    SpatialInverseDynamics { tau, base_accel, base_twist: twist }
}

/// The base twist of zero total momentum (linear and angular) at joint rates θ̇:
/// ω0 = −Ĩ_b⁻¹Ĩ_bm θ̇ and the root origin's velocity −ω0 × ρ_c − J_c θ̇ (ρ_c the system CoM
/// relative to the root origin), so that the system CoM
/// stands still. Reads only the coupling of `inertia`.
pub fn zero_momentum_twist(
    model: &SpatialModel,
    kin: &SpatialKinematics<f64>,
    inertia: &SpatialInertia<f64>,
    theta_dot: &[f64],
) -> [f64; 6] {
    debug_assert_eq!(theta_dot.len(), model.n_joints());
    let w = inertia.base_rate(theta_dot);
    let vc = inertia.jc.iter().zip(theta_dot).fold(zero3(), |acc, (c, &v)| add(acc, scale(*c, v)));
    let v = sub(scale(cross(w, kin.rho_c), -1.0), vc);
    [v[0], v[1], v[2], w[0], w[1], w[2]]
}

/// One Newton–Euler pass at base twist `twist` and base acceleration `accel` (the
/// representation of this module): the joint torques and the base wrench
/// [f_x, f_y, f_z, n_x, n_y, n_z] (N, N·m; the moment about the root origin, in W) that
/// together produce the motion (θ̇, θ̈).
pub fn newton_euler(
    model: &SpatialModel,
    kin: &SpatialKinematics<f64>,
    twist: &[f64; 6],
    accel: &[f64; 6],
    theta_dot: &[f64],
    theta_ddot: &[f64],
) -> (Vec<f64>, [f64; 6]) {
    let n = model.n_joints();
    let nb = n + 1;
    let split = |x: &[f64; 6]| ([x[0], x[1], x[2]], [x[3], x[4], x[5]]);
    // the origin's velocity enters no acceleration (each offset r below is fixed in its
    // parent, ṙ = ω_p × r): only the angular rate is read
    let (_, w0) = split(twist);
    let (a0, wd0) = split(accel);
    let mut omega = vec![w0; nb];
    let mut omega_dot = vec![wd0; nb];
    let mut acc_origin = vec![a0; nb];
    for (j, spec) in model.joints.iter().enumerate() {
        let (b, p) = (j + 1, spec.parent);
        let r = sub(kin.origin[b], kin.origin[p]);
        let (wp, wdp) = (omega[p], omega_dot[p]);
        acc_origin[b] = add(acc_origin[p], add(cross(wdp, r), cross(wp, cross(wp, r))));
        let z = kin.axis[j];
        omega[b] = add(wp, scale(z, theta_dot[j]));
        omega_dot[b] = add(add(wdp, scale(z, theta_ddot[j])), cross(wp, scale(z, theta_dot[j])));
    }
    // per body: the force and the moment about its origin that its parent applies
    let mut force = vec![zero3(); nb];
    let mut moment = vec![zero3(); nb];
    for (b, body) in model.bodies.iter().enumerate() {
        let d = sub(kin.com[b], kin.origin[b]);
        let (w, wd) = (omega[b], omega_dot[b]);
        let a_c = add(acc_origin[b], add(cross(wd, d), cross(w, cross(w, d))));
        let f = scale(a_c, body.mass);
        let i_w = rotate_tensor(&kin.rot[b], &body.inertia);
        let nc = add(mat_vec(&i_w, wd), cross(w, mat_vec(&i_w, w)));
        force[b] = f;
        moment[b] = add(nc, cross(d, f));
    }
    let mut tau = vec![0.0; n];
    for (j, spec) in model.joints.iter().enumerate().rev() {
        let (b, p) = (j + 1, spec.parent);
        tau[j] = dot(kin.axis[j], moment[b]);
        let (f, m) = (force[b], moment[b]);
        force[p] = add(force[p], f);
        moment[p] = add(moment[p], add(m, cross(sub(kin.origin[b], kin.origin[p]), f)));
    }
    let (f, m) = (force[0], moment[0]);
    (tau, [f[0], f[1], f[2], m[0], m[1], m[2]])
}
