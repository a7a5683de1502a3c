//! Momentum and inertia of the CoM-fixed spatial system (docs/model.md §2, read in 3-D).
//!
//! With s_i = c_i − ρ_c, the body Jacobians at a fixed base attitude J_i (columns
//! z_j × (c_i − p_j) for the joints j on body i's chain) and Jω_i (columns z_j), and
//! J_c = Σ m_i J_i / M, body velocities are ṡ_i = ω0 × s_i + (J_i − J_c) θ̇ and
//! ω_i = ω0 + Jω_i θ̇, so the angular momentum about the system CoM is L = Ĩ_b ω0 + Ĩ_bm θ̇ with
//! Ĩ_b = Σ I_i^W + m_i [s_i]×ᵀ[s_i]× and Ĩ_bm = Σ I_i^W Jω_i + m_i [s_i]× J_i (Σ m_i s_i = 0
//! removes J_c), I_i^W = R_i I_i R_iᵀ. The kinetic energy is
//! ½ [ω0; θ̇]ᵀ [[Ĩ_b, Ĩ_bm], [Ĩ_bmᵀ, H]] [ω0; θ̇] with
//! H = Σ m_i J_iᵀJ_i + Jω_iᵀ I_i^W Jω_i − M J_cᵀJ_c.
//!
//! The sums run over composite bodies (the subtree below each joint, accumulated tip to root),
//! so each column costs O(1): for joint j with axis z through q = p_j − ρ_c and composite mass
//! M_j, first moment h_j = Σ m_i s_i and rotational inertia K_j = Σ I_i^W + m_i [s_i]×ᵀ[s_i]×
//! about ρ_c, a unit rate of θ_j alone gives the linear momentum P_j = z × (h_j − M_j q) and
//! the angular momentum about ρ_c L_j = K_j z − h_j × (z × q): L_j is column j of Ĩ_bm,
//! J_c column j is P_j / M, and for joints j ≤ l of one arm
//! H_jl = z_j · L_l − (z_j × q_j) · P_l − P_j · P_l / M (only the last term across arms).

use super::SpatialModel;
use super::algebra::{
    add, add_point_inertia, cross, dot, inverse_sym, mat_add, mat_vec, rotate_tensor, scale,
    scale_f, sub, zero3, zero33,
};
use super::kinematics::SpatialKinematics;
use crate::model::momentum::refill;
use crate::model::scalar::Scalar;

/// How much of [`SpatialInertia`] to fill.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fill {
    /// Ĩ_b, Ĩ_bm, J_c, I_i^W
    Momentum,
    /// and the spin Ĩ_b⁻¹Ĩ_bm
    Coupling,
    /// and H
    Full,
}

/// Inertial quantities at one configuration.
#[derive(Debug, Clone)]
pub struct SpatialInertia<D> {
    pub n: usize,
    /// Ĩ_b (kg·m²), symmetric
    pub ib: [[D; 3]; 3],
    /// Ĩ_bm, 3 × n row-major
    pub ibm: Vec<D>,
    /// H, n × n row-major (empty when only the coupling was computed,
    /// [`SpatialInertia::update_coupling`])
    pub h: Vec<D>,
    /// J_c = ∂ρ_c/∂θ at a fixed base attitude, one 3-vector per joint
    pub jc: Vec<[D; 3]>,
    /// Ĩ_b⁻¹ Ĩ_bm, 3 × n row-major: the base's counter-rotation per unit joint rate (L = 0)
    pub spin: Vec<D>,
    /// I_i^W = R_i I_i R_iᵀ per body
    pub iw: Vec<[[D; 3]; 3]>,
    /// scratch: per body its composite mass, first moment and rotational inertia about ρ_c
    comp_mass: Vec<f64>,
    comp_first: Vec<[D; 3]>,
    comp_k: Vec<[[D; 3]; 3]>,
    /// scratch: P_j per joint
    lin: Vec<[D; 3]>,
}

impl<D: Scalar> SpatialInertia<D> {
    pub fn new(model: &SpatialModel, kin: &SpatialKinematics<D>) -> SpatialInertia<D> {
        let mut inertia = SpatialInertia::empty();
        inertia.update(model, kin);
        inertia
    }

    /// No joints yet: storage for [`SpatialInertia::update`] to fill.
    pub fn empty() -> SpatialInertia<D> {
        SpatialInertia {
            n: 0,
            ib: zero33(),
            ibm: Vec::new(),
            h: Vec::new(),
            jc: Vec::new(),
            spin: Vec::new(),
            iw: Vec::new(),
            comp_mass: Vec::new(),
            comp_first: Vec::new(),
            comp_k: Vec::new(),
            lin: Vec::new(),
        }
    }

    /// Recomputes the inertial quantities of `kin` in place, reusing the storage.
    pub fn update(&mut self, model: &SpatialModel, kin: &SpatialKinematics<D>) {
        self.fill(model, kin, Fill::Full);
    }

    /// [`SpatialInertia::update`] without H (left empty): Ĩ_b, Ĩ_bm, J_c and the spin, all that
    /// the generalized Jacobian and the base rate need.
    pub fn update_coupling(&mut self, model: &SpatialModel, kin: &SpatialKinematics<D>) {
        self.fill(model, kin, Fill::Coupling);
    }

    /// Ĩ_b, Ĩ_bm, J_c and I_i^W only (the spin and H left empty): what C and the link velocities
    /// need.
    pub fn update_momentum(&mut self, model: &SpatialModel, kin: &SpatialKinematics<D>) {
        self.fill(model, kin, Fill::Momentum);
    }

    fn fill(&mut self, model: &SpatialModel, kin: &SpatialKinematics<D>, level: Fill) {
        let n = model.n_joints();
        let zero = D::c(0.0);
        let m_total = model.total_mass();
        let rho_c = kin.rho_c;
        let SpatialInertia {
            n: n_out,
            ib,
            ibm,
            h,
            jc,
            spin,
            iw,
            comp_mass,
            comp_first,
            comp_k,
            lin,
        } = self;
        *n_out = n;
        // every entry of these is written below
        ibm.resize(3 * n, zero);
        spin.resize(3 * n, zero);
        jc.resize(n, zero3());
        lin.resize(n, zero3());
        iw.resize(n + 1, zero33());
        comp_mass.resize(n + 1, 0.0);
        comp_first.resize(n + 1, zero3());
        comp_k.resize(n + 1, zero33());

        for (b, body) in model.bodies.iter().enumerate() {
            let s = sub(kin.com[b], rho_c);
            let i_w = rotate_tensor(&kin.rot[b], &body.inertia);
            let mut k = i_w;
            add_point_inertia(&mut k, s, body.mass);
            iw[b] = i_w;
            comp_k[b] = k;
            comp_first[b] = scale_f(s, body.mass);
            comp_mass[b] = body.mass;
        }
        // tip to root: body j + 1's composite is complete once the joints after j are folded in
        for (j, spec) in model.joints.iter().enumerate().rev() {
            let b = j + 1;
            let z = kin.axis[j];
            let q = sub(kin.joint[j], rho_c);
            let first = comp_first[b];
            let p = cross(z, sub(first, scale_f(q, comp_mass[b])));
            let l = sub(mat_vec(&comp_k[b], z), cross(first, cross(z, q)));
            for (r, &v) in l.iter().enumerate() {
                ibm[r * n + j] = v;
            }
            lin[j] = p;
            jc[j] = scale_f(p, 1.0 / m_total);
            let parent = spec.parent;
            let kb = comp_k[b];
            mat_add(&mut comp_k[parent], &kb);
            comp_first[parent] = add(comp_first[parent], first);
            comp_mass[parent] += comp_mass[b];
        }
        *ib = comp_k[0];
        if level == Fill::Momentum {
            spin.clear();
            h.clear();
            return;
        }

        let inv = inverse_sym(ib);
        for j in 0..n {
            let col = [ibm[j], ibm[n + j], ibm[2 * n + j]];
            let w = mat_vec(&inv, col);
            for (r, &v) in w.iter().enumerate() {
                spin[r * n + j] = v;
            }
        }

        let with_h = level == Fill::Full;
        refill(h, if with_h { n * n } else { 0 }, zero);
        if !with_h {
            return;
        }
        let inv_m = 1.0 / m_total;
        for j in 0..n {
            let pj = lin[j];
            let zj = kin.axis[j];
            let wj = cross(zj, sub(kin.joint[j], rho_c));
            let arm = &model.arms[model.arm_of(j)];
            let arm_end = arm.offset + arm.len;
            for l in j..n {
                let pl = lin[l];
                let mut v = -(dot(pj, pl) * inv_m);
                if l < arm_end {
                    let ll = [ibm[l], ibm[n + l], ibm[2 * n + l]];
                    v += dot(zj, ll) - dot(wj, pl);
                }
                h[j * n + l] = v;
                h[l * n + j] = v;
            }
        }
    }

    /// Base rate from L = 0: ω0 = −Ĩ_b⁻¹ Ĩ_bm θ̇.
    pub fn base_rate(&self, theta_dot: &[D]) -> [D; 3] {
        let w = rows_times(&self.spin, self.n, theta_dot);
        [-w[0], -w[1], -w[2]]
    }

    /// Angular momentum about the system CoM: Ĩ_b ω0 + Ĩ_bm θ̇.
    pub fn angular_momentum(&self, omega0: [D; 3], theta_dot: &[D]) -> [D; 3] {
        add(mat_vec(&self.ib, omega0), rows_times(&self.ibm, self.n, theta_dot))
    }

    /// ½ θ̇ᵀ H θ̇ (ω0 = 0). Needs H ([`SpatialInertia::update`]).
    pub fn joint_ke(&self, theta_dot: &[D]) -> D {
        let n = self.n;
        let mut e = D::c(0.0);
        for (row, &vr) in self.h.chunks_exact(n).zip(theta_dot) {
            let hv = row.iter().zip(theta_dot).fold(D::c(0.0), |acc, (&h, &v)| acc + h * v);
            e += hv * vr;
        }
        e * 0.5
    }

    /// System kinetic energy with base rate ω0, the CoM fixed:
    /// ½ ω0ᵀĨ_b ω0 + ω0ᵀĨ_bm θ̇ + ½ θ̇ᵀHθ̇. Needs H.
    pub fn kinetic_energy(&self, omega0: [D; 3], theta_dot: &[D]) -> D {
        let coupling = rows_times(&self.ibm, self.n, theta_dot);
        let ib_w = mat_vec(&self.ib, omega0);
        self.joint_ke(theta_dot) + dot(omega0, add(scale_f(ib_w, 0.5), coupling))
    }

    /// ½ θ̇ᵀHθ̇ (ω0 = 0) from the bodies' velocities, without H:
    /// ½ Σ (m_i |v_i|² + ω_iᵀ I_i^W ω_i) − ½ M |v_c|² with v_c = Σ m_i v_i / M, the velocities
    /// propagated along each arm (O(n)). Serves a partition formed by
    /// [`SpatialInertia::update_coupling`] too (it reads only I_i^W).
    pub fn joint_ke_from_rates(
        &self,
        model: &SpatialModel,
        kin: &SpatialKinematics<D>,
        theta_dot: &[D],
    ) -> D {
        let zero = D::c(0.0);
        let mut e = zero;
        let mut momentum = zero3::<D>();
        for arm in &model.arms {
            // the base does not move: the first joint's body starts from rest
            let mut omega = zero3::<D>();
            let mut v_origin = zero3::<D>();
            let mut prev_origin = kin.origin[0];
            for j in arm.offset..arm.offset + arm.len {
                let b = j + 1;
                let o = kin.origin[b];
                v_origin = add(v_origin, cross(omega, sub(o, prev_origin)));
                omega = add(omega, scale(kin.axis[j], theta_dot[j]));
                let v = add(v_origin, cross(omega, sub(kin.com[b], o)));
                let m = model.bodies[b].mass;
                e += dot(v, v) * m + dot(omega, mat_vec(&self.iw[b], omega));
                momentum = add(momentum, scale_f(v, m));
                prev_origin = o;
            }
        }
        (e - dot(momentum, momentum) * (1.0 / model.total_mass())) * 0.5
    }
}

/// A x for a 3 × n row-major A.
fn rows_times<D: Scalar>(a: &[D], n: usize, x: &[D]) -> [D; 3] {
    let row =
        |r: usize| a[r * n..(r + 1) * n].iter().zip(x).fold(D::c(0.0), |acc, (&v, &w)| acc + v * w);
    [row(0), row(1), row(2)]
}
