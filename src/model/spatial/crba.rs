//! The full free-floating equations of motion `M(q) u̇ + c(q, u) = [f; n; τ]` with
//! u = [v_b; θ̇] (the base twist of [`super::dynamics`]: root origin velocity and base angular
//! velocity, in W), by body Jacobians (Kane's equations). Written apart from the Newton–Euler
//! route of [`super::dynamics`], with its own forward kinematics, so that each checks the other.
//!
//! Body i's CoM velocity is v_i = J_i u with columns e_a (base translation), e_a × c_i (base
//! rotation, c_i relative to the root origin) and z_j × (c_i − p_j) (the joints on its chain);
//! its angular velocity ω_i = Jω_i u with columns 0, e_a and z_j. Then
//! M = Σ m_i J_iᵀJ_i + Jω_iᵀ I_i^W Jω_i and c = Σ J_iᵀ m_i J̇_i u + Jω_iᵀ (I_i^W J̇ω_i u + ω_i ×
//! I_i^W ω_i). The rates J̇_i u are the dual parts of J_i u evaluated with forward-mode dual
//! numbers along the motion: θ + ε θ̇ and base attitude R_0 + ε [ω_0]× R_0.
//! (f, n) is the external wrench on the base: the force and its moment about the root origin.

use num_dual::Dual64;

use super::SpatialModel;
use super::algebra::Mat3;
use super::dynamics::SpatialInverseDynamics;
use crate::linalg::Lu;
use crate::model::scalar::Scalar;

/// M(q) and c(q, u) of one instant; N = 6 + n.
#[derive(Debug, Clone)]
pub struct FullDynamics {
    /// N × N row-major
    pub mass_matrix: Vec<f64>,
    /// length N
    pub bias: Vec<f64>,
}

/// One body's Jacobians (6 + n columns each) and attitude.
struct BodyJacobian<D> {
    lin: Vec<[D; 3]>,
    ang: Vec<[D; 3]>,
    rot: [[D; 3]; 3],
}

fn cross<D: Scalar>(a: [D; 3], b: [D; 3]) -> [D; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn times<D: Scalar>(a: &[[D; 3]; 3], b: &[[D; 3]; 3]) -> [[D; 3]; 3] {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| (0..3).fold(D::c(0.0), |s, k| s + a[i][k] * b[k][j]))
    })
}

fn apply<D: Scalar>(a: &[[D; 3]; 3], v: [D; 3]) -> [D; 3] {
    std::array::from_fn(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

/// Every body's Jacobians at base attitude `base_rot` and joint angles `theta`.
fn body_jacobians<D: Scalar>(
    model: &SpatialModel,
    base_rot: &[[D; 3]; 3],
    theta: &[D],
) -> Vec<BodyJacobian<D>> {
    let n = model.n_joints();
    let zero = D::c(0.0);
    let lift = |m: &Mat3| -> [[D; 3]; 3] { std::array::from_fn(|i| m[i].map(D::c)) };
    // attitudes and origins, parents first; joint positions and axes
    let mut rot = vec![*base_rot];
    let mut origin = vec![[zero; 3]];
    let mut pos = Vec::with_capacity(n);
    let mut axis = Vec::with_capacity(n);
    for (spec, &q) in model.joints.iter().zip(theta) {
        let frame = times(&rot[spec.parent], &lift(&spec.frame.rotation));
        let t = apply(&rot[spec.parent], spec.frame.translation.map(D::c));
        let p: [D; 3] = std::array::from_fn(|i| origin[spec.parent][i] + t[i]);
        // Rot(a, θ) = cos θ 𝟙 + sin θ [a]× + (1 − cos θ) a aᵀ
        let a = spec.axis;
        let (s, c) = q.sin_cos();
        let ax = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]];
        let r: [[D; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let delta = if i == j { c } else { zero };
                delta + s * ax[i][j] + (D::c(1.0) - c) * (a[i] * a[j])
            })
        });
        axis.push(apply(&frame, a.map(D::c)));
        pos.push(p);
        rot.push(times(&frame, &r));
        origin.push(p);
    }
    let mut out = Vec::with_capacity(n + 1);
    for (b, body) in model.bodies.iter().enumerate() {
        let com_offset = apply(&rot[b], body.com.map(D::c));
        let c: [D; 3] = std::array::from_fn(|i| origin[b][i] + com_offset[i]);
        let mut lin = vec![[zero; 3]; 6 + n];
        let mut ang = vec![[zero; 3]; 6 + n];
        for a in 0..3 {
            let mut e = [zero; 3];
            e[a] = D::c(1.0);
            lin[a] = e;
            lin[3 + a] = cross(e, c);
            ang[3 + a] = e;
        }
        // the joints on the chain: walk up the parents
        let mut up = b;
        while up != 0 {
            let j = up - 1;
            let r: [D; 3] = std::array::from_fn(|i| c[i] - pos[j][i]);
            lin[6 + j] = cross(axis[j], r);
            ang[6 + j] = axis[j];
            up = model.joints[j].parent;
        }
        out.push(BodyJacobian { lin, ang, rot: rot[b] });
    }
    out
}

fn world_inertia(rot: &[[f64; 3]; 3], i: &Mat3) -> Mat3 {
    let ri = times(rot, i);
    std::array::from_fn(|a| std::array::from_fn(|b| (0..3).map(|k| ri[a][k] * rot[b][k]).sum()))
}

/// M(q) alone, N × N row-major.
pub fn mass_matrix(model: &SpatialModel, base_rot: &Mat3, theta: &[f64]) -> Vec<f64> {
    let size = 6 + model.n_joints();
    let mut m = vec![0.0; size * size];
    for (jac, body) in body_jacobians::<f64>(model, base_rot, theta).iter().zip(&model.bodies) {
        let iw = world_inertia(&jac.rot, &body.inertia);
        for r in 0..size {
            let iw_r = apply(&iw, jac.ang[r]);
            for c in 0..size {
                let lin: f64 = (0..3).map(|a| jac.lin[r][a] * jac.lin[c][a]).sum();
                let ang: f64 = (0..3).map(|a| iw_r[a] * jac.ang[c][a]).sum();
                m[r * size + c] += body.mass * lin + ang;
            }
        }
    }
    m
}

/// M(q) and c(q, u) at base attitude `base_rot`, joint angles `theta`, base twist `twist` and
/// joint rates `theta_dot`.
pub fn full_dynamics(
    model: &SpatialModel,
    base_rot: &Mat3,
    theta: &[f64],
    twist: &[f64; 6],
    theta_dot: &[f64],
) -> FullDynamics {
    let size = 6 + model.n_joints();
    let u: Vec<f64> = twist.iter().chain(theta_dot).copied().collect();
    let w = [twist[3], twist[4], twist[5]];
    let wx = [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]];
    let r_dot = times(&wx, base_rot);
    let rot_d: [[Dual64; 3]; 3] =
        std::array::from_fn(|i| std::array::from_fn(|j| Dual64::new(base_rot[i][j], r_dot[i][j])));
    let th: Vec<Dual64> = theta.iter().zip(theta_dot).map(|(&q, &v)| Dual64::new(q, v)).collect();
    let jacs = body_jacobians(model, &rot_d, &th);
    let mut mass = vec![0.0; size * size];
    let mut bias = vec![0.0; size];
    let re = |v: [Dual64; 3]| v.map(|x| x.re);
    for (jac, body) in jacs.iter().zip(&model.bodies) {
        let rot = jac.rot.map(|row| row.map(|x| x.re));
        let iw = world_inertia(&rot, &body.inertia);
        let combine = |cols: &[[Dual64; 3]]| -> [Dual64; 3] {
            cols.iter().zip(&u).fold([Dual64::from(0.0); 3], |acc, (col, &x)| {
                std::array::from_fn(|a| acc[a] + col[a] * x)
            })
        };
        let v = combine(&jac.lin);
        let om = combine(&jac.ang);
        let a0 = v.map(|x| x.eps);
        let alpha0 = om.map(|x| x.eps);
        let om = re(om);
        let iw_om = apply(&iw, om);
        let gyro = cross(om, iw_om);
        let iw_alpha = apply(&iw, alpha0);
        let torque: [f64; 3] = std::array::from_fn(|a| iw_alpha[a] + gyro[a]);
        for r in 0..size {
            let (lr, ar) = (re(jac.lin[r]), re(jac.ang[r]));
            bias[r] += (0..3).map(|a| body.mass * lr[a] * a0[a] + ar[a] * torque[a]).sum::<f64>();
            let iw_r = apply(&iw, ar);
            for c in 0..size {
                let (lc, ac) = (re(jac.lin[c]), re(jac.ang[c]));
                let lin: f64 = (0..3).map(|a| lr[a] * lc[a]).sum();
                let ang: f64 = (0..3).map(|a| iw_r[a] * ac[a]).sum();
                mass[r * size + c] += body.mass * lin + ang;
            }
        }
    }
    FullDynamics { mass_matrix: mass, bias }
}

/// The base block M_bb (6 × 6) of `m` (N × N) factored, and M_bm x for a joint-space x.
fn base_block(m: &[f64], size: usize) -> Option<Lu<f64>> {
    let bb: Vec<f64> = (0..36).map(|k| m[(k / 6) * size + k % 6]).collect();
    Lu::new(bb, 6)
}

fn bm_times(m: &[f64], size: usize, x: &[f64]) -> Vec<f64> {
    (0..6).map(|r| (0..x.len()).map(|j| m[r * size + 6 + j] * x[j]).sum()).collect()
}

/// The inverse dynamics of [`super::dynamics::inverse_dynamics`] from M and c: the
/// zero-momentum twist v_b = −M_bb⁻¹ M_bm θ̇, then a_b = −M_bb⁻¹ (M_bm θ̈ + c_b) and
/// τ = M_mb a_b + M_mm θ̈ + c_m. `None` when M_bb is singular (a robot without mass).
pub fn inverse_dynamics_crba(
    model: &SpatialModel,
    base_rot: &Mat3,
    theta: &[f64],
    theta_dot: &[f64],
    theta_ddot: &[f64],
) -> Option<SpatialInverseDynamics> {
    let n = model.n_joints();
    let size = 6 + n;
    let m = mass_matrix(model, base_rot, theta);
    let lu = base_block(&m, size)?;
    let v = lu.solve(&bm_times(&m, size, theta_dot));
    let twist: [f64; 6] = std::array::from_fn(|i| -v[i]);
    let full = full_dynamics(model, base_rot, theta, &twist, theta_dot);
    let mut rhs = bm_times(&full.mass_matrix, size, theta_ddot);
    for (r, c) in rhs.iter_mut().zip(&full.bias) {
        *r += c;
    }
    let a = lu.solve(&rhs);
    let base_accel: [f64; 6] = std::array::from_fn(|i| -a[i]);
    let tau = (0..n)
        .map(|j| {
            let row = &full.mass_matrix[(6 + j) * size..(7 + j) * size];
            let mut t = full.bias[6 + j];
            for (i, &x) in base_accel.iter().enumerate() {
                t += row[i] * x;
            }
            for (k, &x) in theta_ddot.iter().enumerate() {
                t += row[6 + k] * x;
            }
            t
        })
        .collect();
    Some(SpatialInverseDynamics { tau, base_accel, base_twist: twist })
}

/// The forward dynamics u̇ = M⁻¹([f; n; τ] − c) with the base wrench zero: the base
/// acceleration and θ̈ for torques `tau`. `None` when M is singular.
pub fn forward_dynamics(
    model: &SpatialModel,
    base_rot: &Mat3,
    theta: &[f64],
    twist: &[f64; 6],
    theta_dot: &[f64],
    tau: &[f64],
) -> Option<([f64; 6], Vec<f64>)> {
    let size = 6 + model.n_joints();
    let full = full_dynamics(model, base_rot, theta, twist, theta_dot);
    let rhs: Vec<f64> =
        (0..size).map(|r| if r < 6 { 0.0 } else { tau[r - 6] } - full.bias[r]).collect();
    let acc = Lu::new(full.mass_matrix, size)?.solve(&rhs);
    let base: [f64; 6] = std::array::from_fn(|i| acc[i]);
    Some((base, acc[6..].to_vec()))
}
