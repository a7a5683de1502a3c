//! Free-floating rigid-body dynamics in the full coordinates `q = (x0, y0, φ0, θ)`:
//!
//! `M(q)·q̈ + b(q, q̇) = (0, 0, 0, τ)` — no external force or torque on the base.
//!
//! * [`mass_matrix`]: the full (3 + n) × (3 + n) mass matrix `M = Σ_i m_i J_viᵀJ_vi + I_i J_ωiᵀJ_ωi`
//!   from the body Jacobians of every body (base included).
//! * [`rnea`]: a recursive Newton–Euler pass (world-frame, planar) giving the generalized force for
//!   given (q, q̇, q̈); with q̈ = 0 it is the bias `b` (Coriolis and centrifugal terms).
//! * [`ForwardDynamics`]: `q̈ = M⁻¹(Q − b)` by a Cholesky factorization.
//!
//! This is a different route from the planner's (a Lagrangian with forward-mode AD on the reduced
//! (φ0, θ) mass matrix with the system CoM fixed): here the base translates freely and linear
//! momentum conservation is an outcome, not an assumption, so a shared bug cannot hide.

use crate::error::{Error, Result};
use crate::model::Model;
use crate::simulate::kinematics::{
    BASE_DOF, Frames, cross, n_coords, perp, point_jacobian, point_velocity, sub, unit,
};

/// Adds `m·(J_xᵀJ_x + J_yᵀJ_y) + I·J_ωᵀJ_ω` of one body to the row-major N × N matrix `m_out`.
fn add_body(nc: usize, jac: &[f64], mass: f64, inertia: f64, m_out: &mut [f64]) {
    let (jx, rest) = jac.split_at(nc);
    let (jy, jw) = rest.split_at(nc);
    for a in 0..nc {
        if jx[a] == 0.0 && jy[a] == 0.0 && jw[a] == 0.0 {
            continue;
        }
        for b in 0..nc {
            m_out[a * nc + b] += mass * (jx[a] * jx[b] + jy[a] * jy[b]) + inertia * jw[a] * jw[b];
        }
    }
}

/// The full mass matrix at `q`, row-major N × N into `out` (N = 3 + n). `frames` and `jac`
/// (length ≥ 3N) are scratch space.
pub fn mass_matrix_with(
    model: &Model,
    q: &[f64],
    frames: &mut Frames,
    jac: &mut [f64],
    out: &mut [f64],
) {
    let nc = n_coords(model);
    frames.update(model, q);
    out[..nc * nc].fill(0.0);
    point_jacobian(model, frames, None, frames.base, jac);
    add_body(nc, jac, model.base.mass, model.base.inertia, out);
    for (k, arm) in model.arms.iter().enumerate() {
        let off = model.offset(k);
        for (j, link) in arm.links.iter().enumerate() {
            point_jacobian(model, frames, Some((k, j)), frames.com[off + j], jac);
            add_body(nc, jac, link.mass, link.inertia, out);
        }
    }
}

/// The full mass matrix at `q` (row-major N × N, N = 3 + n), from the body Jacobians.
pub fn mass_matrix(model: &Model, q: &[f64]) -> Vec<f64> {
    let nc = n_coords(model);
    let mut frames = Frames::default();
    let mut jac = vec![0.0; 3 * nc];
    let mut out = vec![0.0; nc * nc];
    mass_matrix_with(model, q, &mut frames, &mut jac, &mut out);
    out
}

/// Recursive Newton–Euler (planar, world frame): the generalized force `Q = M(q)·a + b(q, v)`
/// needed to give the system the generalized acceleration `a`, written into `out` (length N).
/// `Q[0..2]` is the force and `Q[2]` the moment about the base CoM that the base would need;
/// `Q[3..]` the joint torques (τ_j acts between link j−1, or the base, and link j).
///
/// Forward pass: acceleration of each joint and CoM from its parent's,
/// `a_P = a_O + α ẑ×(P−O) − ω²(P−O)`. Backward pass from the tips:
/// `f_j = m_j a_cj + f_{j+1}`, `n_j = I_j α_j + n_{j+1} − (p_j − c_j)×f_j + (p_{j+1} − c_j)×f_{j+1}`.
pub fn rnea(model: &Model, q: &[f64], v: &[f64], a: &[f64], out: &mut [f64]) {
    let r0 = [q[0], q[1]];
    let phi0 = q[2];
    let (s0, c0) = phi0.sin_cos();
    let (w0, al0) = (v[2], a[2]);
    let a0 = [a[0], a[1]];
    let mut f_base = [model.base.mass * a0[0], model.base.mass * a0[1]];
    let mut n_base = model.base.inertia * al0;
    // Per-link scratch: the longest arm decides the size; stack-friendly small vectors.
    let max_links = model.arms.iter().map(|arm| arm.links.len()).max().unwrap_or(0);
    let mut acc_c = vec![[0.0; 2]; max_links];
    let mut alpha = vec![0.0; max_links];
    let mut pj = vec![[0.0; 2]; max_links + 1];
    let mut cj = vec![[0.0; 2]; max_links];
    for (k, arm) in model.arms.iter().enumerate() {
        let off = model.offset(k);
        let m = arm.mount;
        let d = [c0 * m[0] - s0 * m[1], s0 * m[0] + c0 * m[1]];
        let mut p = [r0[0] + d[0], r0[1] + d[1]];
        let pd = perp(d);
        let mut ap = [a0[0] + al0 * pd[0] - w0 * w0 * d[0], a0[1] + al0 * pd[1] - w0 * w0 * d[1]];
        let (mut phi, mut w, mut al) = (phi0 + arm.mount_angle, w0, al0);
        for (j, link) in arm.links.iter().enumerate() {
            let i = BASE_DOF + off + j;
            phi += q[i];
            w += v[i];
            al += a[i];
            let u = unit(phi);
            let up = perp(u);
            let w2 = w * w;
            pj[j] = p;
            cj[j] = [p[0] + link.com * u[0], p[1] + link.com * u[1]];
            acc_c[j] = [
                ap[0] + link.com * (al * up[0] - w2 * u[0]),
                ap[1] + link.com * (al * up[1] - w2 * u[1]),
            ];
            alpha[j] = al;
            ap = [
                ap[0] + link.length * (al * up[0] - w2 * u[0]),
                ap[1] + link.length * (al * up[1] - w2 * u[1]),
            ];
            p = [p[0] + link.length * u[0], p[1] + link.length * u[1]];
        }
        pj[arm.links.len()] = p;
        let (mut f_next, mut n_next) = ([0.0; 2], 0.0);
        for (j, link) in arm.links.iter().enumerate().rev() {
            let f = [link.mass * acc_c[j][0] + f_next[0], link.mass * acc_c[j][1] + f_next[1]];
            let n = link.inertia * alpha[j] + n_next - cross(sub(pj[j], cj[j]), f)
                + cross(sub(pj[j + 1], cj[j]), f_next);
            out[BASE_DOF + off + j] = n;
            f_next = f;
            n_next = n;
        }
        if !arm.links.is_empty() {
            f_base = [f_base[0] + f_next[0], f_base[1] + f_next[1]];
            n_base += n_next + cross(sub(pj[0], r0), f_next);
        }
    }
    out[0] = f_base[0];
    out[1] = f_base[1];
    out[2] = n_base;
}

/// The bias forces `b(q, v)` (Coriolis and centrifugal): [`rnea`] with zero acceleration.
pub fn bias(model: &Model, q: &[f64], v: &[f64], out: &mut [f64]) {
    let zero = vec![0.0; v.len()];
    rnea(model, q, v, &zero, out);
}

/// The mass matrix built column by column from [`rnea`] with v = 0 and unit accelerations
/// (a cross-check of [`mass_matrix`]; row-major N × N).
pub fn mass_matrix_rnea(model: &Model, q: &[f64]) -> Vec<f64> {
    let nc = n_coords(model);
    let zero = vec![0.0; nc];
    let mut e = vec![0.0; nc];
    let mut col = vec![0.0; nc];
    let mut m = vec![0.0; nc * nc];
    for c in 0..nc {
        e.fill(0.0);
        e[c] = 1.0;
        rnea(model, q, &zero, &e, &mut col);
        for r in 0..nc {
            m[r * nc + c] = col[r];
        }
    }
    m
}

/// In-place Cholesky factorization `A = L·Lᵀ` of a row-major n × n SPD matrix (lower triangle
/// overwritten with L, [`crate::linalg::cholesky`]). Fails with `numerical_error` when a pivot is
/// not positive and finite.
pub fn cholesky(a: &mut [f64], n: usize) -> Result<()> {
    crate::linalg::cholesky(a, n).map_err(|(j, d)| Error::Failed {
        status: "numerical_error".into(),
        message: format!(
            "simulation: the mass matrix is not positive definite (pivot {j} = {d:e})"
        ),
    })
}

/// Solves `L·Lᵀ·x = b` in place (`b` becomes x) with the factor of [`cholesky`].
pub use crate::linalg::cholesky_solve;

/// The accelerations M(q) q̈ = Q − b of a free-floating system into `a`: the generalized forces
/// Q are zero on the `base_dof` base coordinates and the joint torques `tau` on the rest, `b` the
/// bias; `m` (nc × nc row-major) is factored in place.
pub fn solve_accelerations(
    m: &mut [f64],
    b: &[f64],
    tau: &[f64],
    base_dof: usize,
    a: &mut [f64],
) -> Result<()> {
    let nc = b.len();
    for i in 0..nc {
        let applied = if i < base_dof { 0.0 } else { tau[i - base_dof] };
        a[i] = applied - b[i];
    }
    cholesky(m, nc)?;
    cholesky_solve(m, nc, a);
    Ok(())
}

/// Scratch space for allocation-free forward dynamics.
#[derive(Debug, Clone)]
pub struct ForwardDynamics {
    frames: Frames,
    jac: Vec<f64>,
    m: Vec<f64>,
    b: Vec<f64>,
    zero: Vec<f64>,
}

impl ForwardDynamics {
    pub fn new(model: &Model) -> ForwardDynamics {
        let nc = n_coords(model);
        ForwardDynamics {
            frames: Frames::default(),
            jac: vec![0.0; 3 * nc],
            m: vec![0.0; nc * nc],
            b: vec![0.0; nc],
            zero: vec![0.0; nc],
        }
    }

    /// Generalized acceleration `a = M(q)⁻¹((0, 0, 0, τ) − b(q, v))` into `a` (length N).
    pub fn accel(
        &mut self,
        model: &Model,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        a: &mut [f64],
    ) -> Result<()> {
        mass_matrix_with(model, q, &mut self.frames, &mut self.jac, &mut self.m);
        rnea(model, q, v, &self.zero, &mut self.b);
        solve_accelerations(&mut self.m, &self.b, tau, BASE_DOF, a)
    }
}

/// Momentum and energy of the whole system at (q, v), summed body by body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Momentum {
    /// N·s, total linear momentum p = Σ m_i ṙ_i
    pub linear: [f64; 2],
    /// N·m·s, angular momentum about the system CoM, Σ I_i φ̇_i + m_i (r_i − r_c) × (ṙ_i − v_c)
    pub angular: f64,
    /// m, system CoM r_c
    pub com: [f64; 2],
    /// J, KE = ½ Σ (m_i |ṙ_i|² + I_i φ̇_i²)
    pub ke: f64,
}

/// [`Momentum`] of the system at (q, v).
pub fn momentum(model: &Model, q: &[f64], v: &[f64]) -> Momentum {
    let nc = n_coords(model);
    let frames = Frames::new(model, q);
    let mut jac = vec![0.0; 3 * nc];
    let (mut p, mut l_o, mut ke, mut mr) = ([0.0; 2], 0.0, 0.0, [0.0; 2]);
    let mut body = |m: f64, inertia: f64, r: [f64; 2], vel: [f64; 3]| {
        p[0] += m * vel[0];
        p[1] += m * vel[1];
        l_o += inertia * vel[2] + m * cross(r, [vel[0], vel[1]]);
        ke += 0.5 * (m * (vel[0] * vel[0] + vel[1] * vel[1]) + inertia * vel[2] * vel[2]);
        mr[0] += m * r[0];
        mr[1] += m * r[1];
    };
    point_jacobian(model, &frames, None, frames.base, &mut jac);
    body(model.base.mass, model.base.inertia, frames.base, point_velocity(&jac, v));
    for (k, arm) in model.arms.iter().enumerate() {
        let off = model.offset(k);
        for (j, link) in arm.links.iter().enumerate() {
            let c = frames.com[off + j];
            point_jacobian(model, &frames, Some((k, j)), c, &mut jac);
            body(link.mass, link.inertia, c, point_velocity(&jac, v));
        }
    }
    let total = model.total_mass();
    let com = [mr[0] / total, mr[1] / total];
    Momentum { linear: p, angular: l_o - cross(com, p), com, ke }
}

/// Free-floating inverse dynamics from rest-momentum: the joint torques τ that produce joint
/// accelerations `ddtheta` at joint state (`theta`, `dtheta`) when the system's linear and angular
/// momentum are zero and no wrench acts on the base. The base velocity follows from zero momentum
/// (`M_bb v_b = −M_bθ θ̇`), the base acceleration from a zero base wrench
/// (`M_bb a_b = −M_bθ θ̈ − b_b`), and τ from one [`rnea`] pass with the full acceleration.
/// The result does not depend on the base pose (no gravity), which is set to the origin.
///
/// Used to build reference plans in tests; not part of the simulation itself.
pub fn inverse_dynamics_zero_momentum(
    model: &Model,
    theta: &[f64],
    dtheta: &[f64],
    ddtheta: &[f64],
) -> Result<Vec<f64>> {
    let nc = n_coords(model);
    let mut q = vec![0.0; nc];
    q[BASE_DOF..].copy_from_slice(theta);
    let m = mass_matrix(model, &q);
    let mut mbb = [0.0; 9];
    for r in 0..3 {
        for c in 0..3 {
            mbb[r * 3 + c] = m[r * nc + c];
        }
    }
    cholesky(&mut mbb, 3)?;
    let coupling = |x: &[f64]| -> [f64; 3] {
        let mut s = [0.0; 3];
        for (r, s) in s.iter_mut().enumerate() {
            *s = (0..x.len()).map(|j| m[r * nc + BASE_DOF + j] * x[j]).sum();
        }
        s
    };
    let mut vb = coupling(dtheta).map(|x| -x);
    cholesky_solve(&mbb, 3, &mut vb);
    let mut v = vec![0.0; nc];
    v[..3].copy_from_slice(&vb);
    v[BASE_DOF..].copy_from_slice(dtheta);
    let mut b = vec![0.0; nc];
    bias(model, &q, &v, &mut b);
    let c = coupling(ddtheta);
    let mut ab = [-(c[0] + b[0]), -(c[1] + b[1]), -(c[2] + b[2])];
    cholesky_solve(&mbb, 3, &mut ab);
    let mut a = vec![0.0; nc];
    a[..3].copy_from_slice(&ab);
    a[BASE_DOF..].copy_from_slice(ddtheta);
    let mut qf = vec![0.0; nc];
    rnea(model, &q, &v, &a, &mut qf);
    Ok(qf[BASE_DOF..].to_vec())
}
