//! Momentum and inertia of the CoM-fixed system (docs/model.md §2): Ĩ_b, Ĩ_bm (eq. 2), the joint
//! inertia matrix H of the attitude-fixed system, and the CoM Jacobian J_c.
//!
//! With s_i = ρ_i − ρ_c (body CoM relative to the system CoM), body velocities are
//! ṡ_i = ẑ×s_i·ω0 + (J_i − J_c)·θ̇ and φ̇_i = ω0 + a_i·θ̇, so
//! L = Σ I_i φ̇_i + m_i s_i × ṡ_i = Ĩ_b ω0 + Ĩ_bm θ̇ with
//! Ĩ_b = Σ I_i + m_i |s_i|²,  Ĩ_bm = Σ I_i a_i + m_i s_i × J_i   (Σ m_i s_i = 0 removes J_c),
//! and KE = ½ [ω0 θ̇ᵀ] [[Ĩ_b, Ĩ_bm], [Ĩ_bmᵀ, H]] [ω0; θ̇] with
//! H = Σ m_i J_iᵀ J_i + I_i a_iᵀ a_i − M J_cᵀ J_c.

use super::kinematics::Kinematics;
use super::scalar::{Scalar, cross, perp};
use super::{Dims, Model};
use crate::linalg::{Fixed, Size, with_sizes};

/// Inertial quantities at one configuration.
#[derive(Debug, Clone)]
pub struct Inertia<D> {
    pub n: usize,
    /// Ĩ_b (kg·m²)
    pub ib: D,
    /// Ĩ_bm, length n
    pub ibm: Vec<D>,
    /// H, n×n row-major (empty when only the coupling was computed, [`Inertia::update_coupling`])
    pub h: Vec<D>,
    /// J_c = ∂ρ_c/∂θ, one 2-vector per joint
    pub jc: Vec<[D; 2]>,
    /// Ĩ_bm/Ĩ_b, length n: the base's counter-rotation per unit joint rate (L = 0)
    pub spin: Vec<D>,
    /// scratch: one body's Jacobian columns
    cols: Vec<[D; 2]>,
}

impl<D: Scalar> Inertia<D> {
    pub fn new(model: &Model, kin: &Kinematics<D>) -> Inertia<D> {
        let mut inertia = Inertia::empty();
        inertia.update(model, kin);
        inertia
    }

    /// No joints yet: storage for [`Inertia::update`] to fill.
    pub fn empty() -> Inertia<D> {
        Inertia {
            n: 0,
            ib: D::c(0.0),
            ibm: Vec::new(),
            h: Vec::new(),
            jc: Vec::new(),
            spin: Vec::new(),
            cols: Vec::new(),
        }
    }

    /// Recomputes the inertial quantities of `kin` in place, reusing the storage (the values are
    /// those of [`Inertia::new`], bit for bit).
    pub fn update(&mut self, model: &Model, kin: &Kinematics<D>) {
        self.fill::<true>(model, kin);
    }

    /// [`Inertia::update`] without H (left empty): Ĩ_b, Ĩ_bm and J_c, all that the generalized
    /// Jacobian and the joint rates need. About a third of the work.
    pub fn update_coupling(&mut self, model: &Model, kin: &Kinematics<D>) {
        self.fill::<false>(model, kin);
    }

    /// The body of [`Inertia::update`] (with H) and [`Inertia::update_coupling`] (without),
    /// compiled apart for each.
    fn fill<const WITH_H: bool>(&mut self, model: &Model, kin: &Kinematics<D>) {
        let n = model.n_joints();
        let m = Dims::PLANAR.constraint_rows(model.n_arms());
        with_sizes!(n, m, {
            let _ = m;
            self.fill_sized::<WITH_H>(model, kin, n)
        })
    }

    /// [`Inertia::fill`] with the joint count as a [`Size`].
    #[inline(always)]
    fn fill_sized<const WITH_H: bool>(&mut self, model: &Model, kin: &Kinematics<D>, n: impl Size) {
        let with_h = WITH_H;
        let n = n.get();
        let zero = D::c(0.0);
        let m_total = model.total_mass();
        let rc = kin.rho_c;
        let (rho, joint) = (&kin.rho[..n + 1], &kin.joint[..n]);
        let s = |r: [D; 2]| [r[0] - rc[0], r[1] - rc[1]];
        let Inertia { n: n_out, ib, ibm, h, jc, spin, cols } = self;
        *n_out = n;
        refill(ibm, n, zero);
        refill(h, if with_h { n * n } else { 0 }, zero);
        refill(jc, n, [zero, zero]);

        // base: at ρ_0 = 0
        let s0 = s(rho[0]);
        *ib = D::c(model.base.inertia) + (s0[0] * s0[0] + s0[1] * s0[1]) * model.base.mass;
        // H is symmetric: the upper triangle (row ≤ col) is summed, then mirrored
        let mut b = 0;
        for arm in &model.arms {
            // the arm's first joint: link body b + 1 is moved by joints first ..= b
            let first = b;
            for link in &arm.links {
                let body = b + 1;
                let (m, inertia) = (link.mass, link.inertia);
                let r = rho[body];
                let si = s(r);
                *ib += D::c(inertia) + (si[0] * si[0] + si[1] * si[1]) * m;
                let share = m / m_total;
                // the body's Jacobian columns ∂ρ_i/∂θ_j so far (j = first ..= col), for H
                cols.clear();
                let moved =
                    ibm[first..=b].iter_mut().zip(&mut jc[first..=b]).zip(&joint[first..=b]);
                for (col, ((ibm_c, jc_c), p)) in (first..).zip(moved) {
                    // ∂ρ_i/∂θ_col = ẑ × (ρ_i − p_col) (Kinematics::column)
                    let jx = perp([r[0] - p[0], r[1] - p[1]]);
                    *ibm_c += cross(si, jx) * m + inertia;
                    jc_c[0] += jx[0] * share;
                    jc_c[1] += jx[1] * share;
                    if !with_h {
                        continue;
                    }
                    cols.push(jx);
                    let h_col = h[first * n + col..].iter_mut().step_by(n);
                    for (hv, jy) in h_col.zip(cols.iter()) {
                        *hv += (jx[0] * jy[0] + jx[1] * jy[1]) * m + inertia;
                    }
                }
                b += 1;
            }
        }
        refill(spin, n, zero);
        spin.iter_mut().zip(ibm.iter()).for_each(|(w, &x)| *w = x / *ib);
        let (jc, h) = (&jc[..n], &mut h[..if with_h { n * n } else { 0 }]);
        for row in (0..n).filter(|_| with_h) {
            let jr = jc[row];
            for (col, jcc) in jc.iter().enumerate().skip(row) {
                let v = h[row * n + col] - (jr[0] * jcc[0] + jr[1] * jcc[1]) * m_total;
                h[row * n + col] = v;
                h[col * n + row] = v;
            }
        }
    }

    /// Base rate from L = 0: ω0 = −Ĩ_bm·θ̇ / Ĩ_b.
    pub fn base_rate(&self, theta_dot: &[D]) -> D {
        -dot(&self.ibm, theta_dot) / self.ib
    }

    /// Angular momentum about the system CoM: Ĩ_b ω0 + Ĩ_bm θ̇.
    pub fn angular_momentum(&self, omega0: D, theta_dot: &[D]) -> D {
        self.ib * omega0 + dot(&self.ibm, theta_dot)
    }

    /// ½ θ̇ᵀ H θ̇ (ω0 = 0).
    #[inline]
    pub fn joint_ke(&self, theta_dot: &[D]) -> D {
        let n = self.n;
        let mut e = D::c(0.0);
        for r in 0..n {
            let mut row = D::c(0.0);
            for c in 0..n {
                row += self.h[r * n + c] * theta_dot[c];
            }
            e += row * theta_dot[r];
        }
        e * 0.5
    }

    /// ½ θ̇ᵀ H θ̇ (ω0 = 0) from the bodies' velocities, without H: ½ Σ_links (m_i |J_i θ̇|² +
    /// I_i (a_i θ̇)²) − ½ M |J_c θ̇|² (the same quantity as [`Inertia::joint_ke`], to round-off, at
    /// a fraction of the work). Needs only J_c, so it also serves a partition formed for the
    /// rates ([`Inertia::update_coupling`]).
    pub fn joint_ke_from_rates(&self, model: &Model, kin: &Kinematics<D>, theta_dot: &[D]) -> D {
        let zero = D::c(0.0);
        let mut e = zero;
        let mut b = 0;
        for arm in &model.arms {
            let mut omega = zero;
            for link in &arm.links {
                omega += theta_dot[b];
                let v = body_velocity(model, kin, b, theta_dot);
                e += (v[0] * v[0] + v[1] * v[1]) * link.mass + omega * omega * link.inertia;
                b += 1;
            }
        }
        let vc = [dot_col(&self.jc, 0, theta_dot), dot_col(&self.jc, 1, theta_dot)];
        (e - (vc[0] * vc[0] + vc[1] * vc[1]) * model.total_mass()) * 0.5
    }

    /// u_pᵀ H u_q for the `k` rate vectors of `vectors` (n each, one after another) into `out`
    /// (k × k row-major, symmetric), without H: from the bodies' velocities under each vector,
    /// Σ_links m_i (J_i u_p)·(J_i u_q) + I_i (a_i u_p)(a_i u_q) − M (J_c u_p)·(J_c u_q).
    /// Needs only J_c, like [`Inertia::joint_ke_from_rates`]. Along an arm the velocities go by
    /// a recursion on vectors of link length: J_i u = ẑ × ((ρ_i − p_i) Ω_i + Q_i) with
    /// Ω_i = Σ_{j ≤ i} u_j and Q_i = Σ_{j ≤ i} (p_i − p_j) u_j = Q_{i−1} + (p_i − p_{i−1}) Ω_{i−1}
    /// (p_j the joint positions), O(n) per vector. `rates` is storage.
    pub fn products_from_rates(
        &self,
        model: &Model,
        kin: &Kinematics<D>,
        vectors: &[D],
        k: usize,
        rates: &mut Vec<D>,
        out: &mut Vec<D>,
    ) {
        match (self.n, k) {
            // the paper robot's local law: N's one column and θ_p
            (6, 2) => self.products_sized(model, kin, vectors, Fixed::<6>, Fixed::<2>, rates, out),
            (n, k) => self.products_sized(model, kin, vectors, n, k, rates, out),
        }
    }

    /// [`Inertia::products_from_rates`] with the joint and vector counts as [`Size`]s.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn products_sized(
        &self,
        model: &Model,
        kin: &Kinematics<D>,
        vectors: &[D],
        n: impl Size,
        k: impl Size,
        rates: &mut Vec<D>,
        out: &mut Vec<D>,
    ) {
        let (n, k) = (n.get(), k.get());
        let zero = D::c(0.0);
        let vectors = &vectors[..n * k];
        refill(out, k * k, zero);
        let out = &mut out[..k * k];
        // per vector: Ω and Q along the current arm, then the link's v_x, v_y
        refill(rates, 5 * k, zero);
        let rates = &mut rates[..5 * k];
        let (rho, joint) = (&kin.rho[..n + 1], &kin.joint[..n]);
        let mut b = 0;
        for arm in &model.arms {
            rates.iter_mut().for_each(|x| *x = zero);
            let first = b;
            for link in &arm.links {
                let (r, pj) = (rho[b + 1], joint[b]);
                // the step from the last joint, and the CoM from this one
                let step = if b == first {
                    [zero, zero]
                } else {
                    [pj[0] - joint[b - 1][0], pj[1] - joint[b - 1][1]]
                };
                let arm_to_com = [r[0] - pj[0], r[1] - pj[1]];
                for (x, u) in rates.chunks_exact_mut(5).zip(vectors.chunks_exact(n)) {
                    x[1] += step[0] * x[0];
                    x[2] += step[1] * x[0];
                    x[0] += u[b];
                    let w = [arm_to_com[0] * x[0] + x[1], arm_to_com[1] * x[0] + x[2]];
                    x[3] = -w[1];
                    x[4] = w[0];
                }
                for p in 0..k {
                    let xp = &rates[5 * p..5 * p + 5];
                    for q in p..k {
                        let xq = &rates[5 * q..5 * q + 5];
                        out[p * k + q] += (xp[3] * xq[3] + xp[4] * xq[4]) * link.mass
                            + xp[0] * xq[0] * link.inertia;
                    }
                }
                b += 1;
            }
        }
        // the system CoM's velocity under each vector
        for (x, u) in rates.chunks_exact_mut(5).zip(vectors.chunks_exact(n)) {
            x[3] = dot_col(&self.jc[..n], 0, u);
            x[4] = dot_col(&self.jc[..n], 1, u);
        }
        let m_total = model.total_mass();
        for p in 0..k {
            let (px, py) = (rates[5 * p + 3], rates[5 * p + 4]);
            for q in p..k {
                let (qx, qy) = (rates[5 * q + 3], rates[5 * q + 4]);
                let v = out[p * k + q] - (px * qx + py * qy) * m_total;
                out[p * k + q] = v;
                out[q * k + p] = v;
            }
        }
    }

    /// System kinetic energy with base rate ω0: ½(Ĩ_b ω0² + 2 ω0 Ĩ_bm θ̇ + θ̇ᵀHθ̇).
    #[inline]
    pub fn kinetic_energy(&self, omega0: D, theta_dot: &[D]) -> D {
        self.joint_ke(theta_dot) + omega0 * (self.ib * omega0 * 0.5 + dot(&self.ibm, theta_dot))
    }
}

/// Sets `v` to `len` copies of `value`, keeping its allocation.
#[inline]
pub(crate) fn refill<T: Copy>(v: &mut Vec<T>, len: usize, value: T) {
    if v.len() == len {
        // the usual case, storage reused at the same size: no call into Vec's resizing
        v.fill(value);
    } else {
        v.clear();
        v.resize(len, value);
    }
}

/// J_i u for link body `b + 1` (the joint of column `b` is its own): the velocity of its CoM
/// relative to the base CoM under the joint rates `u`, the attitude held.
#[inline(always)]
pub(crate) fn body_velocity<D: Scalar>(
    model: &Model,
    kin: &Kinematics<D>,
    b: usize,
    u: &[D],
) -> [D; 2] {
    let zero = D::c(0.0);
    let mut v = [zero, zero];
    for j in model.arm_start(b)..b + 1 {
        let col = kin.column(kin.rho[b + 1], j);
        v[0] += col[0] * u[j];
        v[1] += col[1] * u[j];
    }
    v
}

/// Σ_j J[j][axis] v_j
fn dot_col<D: Scalar>(j: &[[D; 2]], axis: usize, v: &[D]) -> D {
    j.iter().zip(v).fold(D::c(0.0), |acc, (c, &x)| acc + c[axis] * x)
}

pub use crate::linalg::dot;
