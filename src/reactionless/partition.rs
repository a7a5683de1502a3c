//! Coordinate partitioning (eqs. 6–9, 14; physics.md §3–4).
//!
//! Ĩ_be = Ĩ_bm J_g⁺ (eq. 6; J_g⁺ = J_g⁻¹ when square, J_gᵀ(J_gJ_gᵀ)⁻¹ when wide) is split into
//! the independent part Ĩ^i (the 2A end-effector linear velocities) and the dependent part
//! Ĩ^d (the A angular velocities). Eq. (9):
//! ṫ^d = −Ĩ^d⁺ Ĩ^i ṫ^i + (E − Ĩ^d⁺ Ĩ^d) ζ̇, and eq. (14): θ̇ = J_g⁺ ṫ_e.
//! θ̇ is affine in ζ̇: θ̇ = b + G ζ̇, which is what every planner works with.

use crate::linalg::{Lu, gram_rows, mat_t_vec, mat_vec};
use crate::model::momentum::refill;
use crate::model::{Inertia, Kinematics, Model, Scalar, generalized_jacobian_into};

/// The partitioning of one configuration before ζ̇ is chosen: the kinematics, inertia and J_g,
/// the factored J_g (or J_gJ_gᵀ), Ĩ^d and the end-effector velocities for ζ̇ = 0. θ̇ for a given
/// ζ̇ costs one solve ([`Partition::rates`]); the affine map θ̇ = b + Gζ̇ that feedback laws read
/// costs A more ([`Partition::affine`]).
#[derive(Debug, Clone)]
pub struct Partition<D> {
    pub kin: Kinematics<D>,
    pub inertia: Inertia<D>,
    /// J_g, 3A × n row-major
    pub jg: Vec<D>,
    /// LU of J_g (square) or of J_gJ_gᵀ (wide)
    lu: Lu<D>,
    wide: bool,
    /// Ĩ^d (length A) and |Ĩ^d|²
    d: Vec<D>,
    dd: D,
    /// ṫ_e for ζ̇ = 0: the independent velocities and ṫ^d = −Ĩ^d⁺ Ĩ^i ṫ^i
    te0: Vec<D>,
    /// the independent velocities ṫ^i, and Ĩ_be (storage kept for the next update)
    ti: Vec<D>,
    ibe: Vec<D>,
    /// |Ĩ^d| / |Ĩ_be|, the scale-free measure of the dependent singularity
    pub dependent_ratio: f64,
    /// sign of det J_g when J_g is square (a change of sign between two steps means the path
    /// crossed a Jacobian singularity between them); None when J_g is wide
    pub det_sign: Option<f64>,
}

/// The affine joint-rate map θ̇ = b + G ζ̇ at one configuration, and the partitioning it was
/// built from (reached through `Deref`: `affine.kin`, `affine.jg`, …).
#[derive(Debug, Clone)]
pub struct Affine<D> {
    pub part: Partition<D>,
    /// b = θ̇ for ζ̇ = 0 (length n)
    pub b: Vec<D>,
    /// columns of G = ∂θ̇/∂ζ̇, one n-vector per component of ζ̇
    pub g: Vec<Vec<D>>,
    /// Ĩ^d / |Ĩ^d| (length A): the direction of ζ̇ that P removes
    pub d_hat: Vec<D>,
}

impl<D> std::ops::Deref for Affine<D> {
    type Target = Partition<D>;
    fn deref(&self) -> &Partition<D> {
        &self.part
    }
}

/// How much of a partitioning to form: all of it, or what θ̇ needs ([`Partition::rates`] and
/// the singularity measures): the joint inertia matrix H is then not formed (`inertia.h` is
/// left empty), which an integration stage of an open-loop law does not use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extent {
    Full,
    Rates,
}

/// Why the partitioning could not be formed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PartitionFailure {
    /// J_g (or J_g J_gᵀ) has an exactly zero pivot.
    Jacobian,
    /// Ĩ^d vanished.
    Dependent,
}

/// Builds θ̇ = b + G ζ̇ for the independent velocities [v1x, v1y, v2x, v2y, …] that
/// `independent` writes from the configuration's kinematics.
pub fn affine_rates<D: Scalar>(
    model: &Model,
    phi0: D,
    theta: &[D],
    independent: impl FnOnce(&Kinematics<D>, &mut Vec<D>),
) -> Result<Affine<D>, PartitionFailure> {
    Ok(partition(model, phi0, theta, independent)?.affine())
}

/// The partitioning at θ for the independent velocities that `independent` writes.
pub fn partition<D: Scalar>(
    model: &Model,
    phi0: D,
    theta: &[D],
    independent: impl FnOnce(&Kinematics<D>, &mut Vec<D>),
) -> Result<Partition<D>, PartitionFailure> {
    let mut part = Partition::empty();
    part.update(model, phi0, theta, independent, Extent::Full)?;
    Ok(part)
}

impl<D: Scalar> Default for Partition<D> {
    fn default() -> Self {
        Partition::empty()
    }
}

impl<D: Scalar> Partition<D> {
    /// No configuration yet: storage for [`Partition::update`] to fill. Loops that partition
    /// many configurations (an integration's steps, the Hessian's passes) keep one and update it,
    /// so the model's vectors are allocated once.
    pub fn empty() -> Partition<D> {
        let zero = D::c(0.0);
        Partition {
            kin: Kinematics::empty(),
            inertia: Inertia::empty(),
            jg: Vec::new(),
            lu: Lu::empty(),
            wide: false,
            d: Vec::new(),
            dd: zero,
            te0: Vec::new(),
            ti: Vec::new(),
            ibe: Vec::new(),
            dependent_ratio: 0.0,
            det_sign: None,
        }
    }

    /// Re-partitions at θ in place (the values are those of [`partition`], bit for bit), to the
    /// given extent. On failure the contents are unusable until the next successful update.
    pub fn update(
        &mut self,
        model: &Model,
        phi0: D,
        theta: &[D],
        independent: impl FnOnce(&Kinematics<D>, &mut Vec<D>),
        extent: Extent,
    ) -> Result<(), PartitionFailure> {
        let n = model.n_joints();
        let a = model.n_arms();
        let m = 3 * a;
        self.kin.update(model, phi0, theta);
        independent(&self.kin, &mut self.ti);
        match extent {
            Extent::Full => self.inertia.update(model, &self.kin),
            Extent::Rates => self.inertia.update_coupling(model, &self.kin),
        }
        generalized_jacobian_into(model, &self.kin, &self.inertia, &mut self.jg);
        let Partition { inertia, jg, lu, wide, d, dd, te0, ti, ibe, dependent_ratio, det_sign, .. } = self;

        // J_g⁺ applied to task vectors, and Ĩ_be.
        *wide = n != m;
        let factored = if *wide { lu.refactor(&gram_rows(jg, m, n), m) } else { lu.refactor(jg, n) };
        if !factored {
            return Err(PartitionFailure::Jacobian);
        }
        *det_sign = (!*wide).then(|| lu.det().val().signum());
        if *wide {
            lu.solve_into(&mat_vec(jg, m, n, &inertia.ibm), ibe);
        } else {
            lu.solve_transpose_into(&inertia.ibm, ibe);
        }

        let zero = D::c(0.0);
        d.clear();
        d.extend((0..a).map(|k| ibe[3 * k + 2]));
        *dd = d.iter().fold(zero, |s, &x| s + x * x);
        let be2 = ibe.iter().fold(0.0, |s, x| s + x.val() * x.val());
        *dependent_ratio = if be2 > 0.0 { (dd.val() / be2).sqrt() } else { 0.0 };
        if dd.val() == 0.0 || !dd.val().is_finite() {
            return Err(PartitionFailure::Dependent);
        }
        let mut ii = zero;
        for k in 0..a {
            ii += ibe[3 * k] * ti[2 * k] + ibe[3 * k + 1] * ti[2 * k + 1];
        }
        // ṫ_e for ζ̇ = 0
        refill(te0, m, zero);
        for k in 0..a {
            te0[3 * k] = ti[2 * k];
            te0[3 * k + 1] = ti[2 * k + 1];
            te0[3 * k + 2] = -d[k] * ii / *dd;
        }
        Ok(())
    }
}

impl<D: Scalar> Partition<D> {
    /// J_g⁺ v (eq. 14): J_g⁻¹ v when square, J_gᵀ(J_gJ_gᵀ)⁻¹ v when wide.
    fn pinv(&self, v: &[D]) -> Vec<D> {
        let (m, n) = (self.te0.len(), self.inertia.n);
        if self.wide { mat_t_vec(&self.jg, m, n, &self.lu.solve(v)) } else { self.lu.solve(v) }
    }

    /// Angular slots of column c of P = E − Ĩ^d⁺Ĩ^d: e_c − d d_c / |d|² (zero for one arm, where
    /// P vanishes exactly).
    fn projector_column(&self, c: usize) -> impl Iterator<Item = D> + '_ {
        let a = self.d.len();
        (0..a).map(move |k| {
            if a == 1 {
                D::c(0.0)
            } else {
                let e = if k == c { D::c(1.0) } else { D::c(0.0) };
                e - self.d[k] * self.d[c] / self.dd
            }
        })
    }

    /// θ̇ for the free velocity ζ̇ (eqs. 9, 14) with a single solve: J_g⁺ (ṫ_e⁰ + P ζ̇).
    pub fn rates(&self, zeta: &[D]) -> Vec<D> {
        let mut dq = Vec::with_capacity(self.inertia.n);
        self.rates_into(zeta, &mut dq);
        dq
    }

    /// [`Partition::rates`] into `dq`, reusing its storage.
    pub fn rates_into(&self, zeta: &[D], dq: &mut Vec<D>) {
        dq.clear();
        dq.extend_from_slice(&self.te0);
        for (c, &z) in zeta.iter().enumerate() {
            for (k, p) in self.projector_column(c).enumerate() {
                dq[3 * k + 2] += p * z;
            }
        }
        if self.wide {
            let (m, n) = (self.te0.len(), self.inertia.n);
            *dq = mat_t_vec(&self.jg, m, n, &self.lu.solve(dq));
        } else {
            self.lu.solve_in_place(dq);
        }
    }

    /// For one arm, the sign of the scalar Ĩ^d (a change between two steps means the path
    /// crossed a dependent singularity); None for several arms.
    pub fn dependent_sign(&self) -> Option<f64> {
        (self.d.len() == 1).then(|| self.d[0].val().signum())
    }

    /// The affine map θ̇ = b + Gζ̇: b = J_g⁺ṫ_e⁰ and G's columns J_g⁺ P_c.
    pub fn affine(self) -> Affine<D> {
        let (m, n, a) = (self.te0.len(), self.inertia.n, self.d.len());
        let zero = D::c(0.0);
        let b = self.pinv(&self.te0);
        let mut g = Vec::with_capacity(a);
        if a == 1 {
            // P = 1 − d d/|d|² = 0 exactly: one arm has no free degree of freedom
            g.push(vec![zero; n]);
        }
        for c in (0..a).filter(|_| a > 1) {
            let mut col = vec![zero; m];
            for (k, p) in self.projector_column(c).enumerate() {
                col[3 * k + 2] = p;
            }
            g.push(self.pinv(&col));
        }
        let norm = self.dd.sqrt();
        let d_hat = self.d.iter().map(|&x| x / norm).collect();
        Affine { part: self, b, g, d_hat }
    }
}

impl<D: Scalar> Affine<D> {
    /// θ̇ = b + G ζ̇.
    pub fn rates(&self, zeta: &[D]) -> Vec<D> {
        let mut r = self.b.clone();
        for (col, &z) in self.g.iter().zip(zeta) {
            for (ri, &gi) in r.iter_mut().zip(col) {
                *ri += gi * z;
            }
        }
        r
    }

    /// KE as a quadratic in ζ̇: KE = ½ ζ̇ᵀ M ζ̇ + cᵀ ζ̇ + const with M = GᵀHG (A×A, row-major)
    /// and c = GᵀHb.
    pub fn ke_quadratic(&self) -> (Vec<D>, Vec<D>) {
        let a = self.g.len();
        let hg: Vec<Vec<D>> = self.g.iter().map(|c| self.inertia.h_times(c)).collect();
        let hb = self.inertia.h_times(&self.b);
        let dotv = |x: &[D], y: &[D]| x.iter().zip(y).fold(D::c(0.0), |s, (&p, &q)| s + p * q);
        let mut mm = vec![D::c(0.0); a * a];
        let mut c = vec![D::c(0.0); a];
        for r in 0..a {
            for k in 0..a {
                mm[r * a + k] = dotv(&self.g[r], &hg[k]);
            }
            c[r] = dotv(&self.g[r], &hb);
        }
        (mm, c)
    }

    /// M + s·d̂d̂ᵀ with s = tr(M)/A: regular, and equal to M on range(P). Minimizing with it in
    /// place of M picks, among the minimizers of KE, the one with d̂ᵀζ̇ = 0 where the
    /// constraints allow, which is the minimum-norm one (|ζ*+αd̂|² = |ζ*|² + 2α d̂ᵀζ* + α²).
    pub fn regularized(&self, mm: &[D]) -> Vec<D> {
        let a = self.g.len();
        let trace: f64 = (0..a).map(|r| mm[r * a + r].val()).sum();
        let s = if trace > 0.0 { trace / a as f64 } else { 1.0 };
        let mut out = mm.to_vec();
        for r in 0..a {
            for k in 0..a {
                out[r * a + k] += self.d_hat[r] * self.d_hat[k] * s;
            }
        }
        out
    }

    /// The minimum-norm ζ̇ that minimizes KE = ½ θ̇ᵀ H θ̇ (Section IV-A, eq. 13):
    /// (GᵀHG + s·d̂d̂ᵀ) ζ̇ = −GᵀH b. GᵀHG is singular exactly along d̂ (G d̂ = 0), so adding
    /// s·d̂d̂ᵀ makes the system regular without changing its solution in range(P), and forces
    /// d̂ᵀζ̇ = 0: the minimum-norm minimizer.
    pub fn local_minimizer(&self) -> Vec<D> {
        let a = self.g.len();
        if a == 1 {
            return vec![D::c(0.0)];
        }
        let (mm, c) = self.ke_quadratic();
        let rhs: Vec<D> = c.iter().map(|&x| -x).collect();
        match Lu::new(self.regularized(&mm), a) {
            Some(lu) => lu.solve(&rhs),
            None => vec![D::c(0.0); a],
        }
    }

    /// End-effector positions relative to the system CoM, [x1, y1, x2, y2, …].
    pub fn ee_relative(&self) -> Vec<D> {
        let mut out = Vec::with_capacity(2 * self.kin.ee.len());
        for e in &self.kin.ee {
            out.push(e[0] - self.kin.rho_c[0]);
            out.push(e[1] - self.kin.rho_c[1]);
        }
        out
    }
}

/// σ_min(J_g)/σ_max(J_g) when it may be below `threshold`, None when it certainly is not.
///
/// The exact ratio needs an eigen-decomposition; a cheap lower bound ([`singular_value_bounds`])
/// settles almost every step. Only when that bound is below the threshold is the exact ratio
/// computed.
pub fn jacobian_ratio_below(jg: &[f64], rows: usize, cols: usize, threshold: f64) -> Option<f64> {
    match singular_value_bounds(jg, rows, cols) {
        Some((lo, hi)) if lo / hi >= threshold => None,
        _ => Some(jacobian_ratio(jg, rows, cols)),
    }
}

/// Bounds (σ_lo, σ_hi) with σ_lo ≤ σ_min(J_g) and σ_max(J_g) ≤ σ_hi, or None when J_g J_gᵀ cannot
/// be factored. With G = J_g J_gᵀ (3A × 3A, symmetric positive definite unless singular),
/// λ_max ≤ ‖G‖_F and λ_min = 1/‖G⁻¹‖₂ ≥ 1/‖G⁻¹‖_F, so σ_hi = ‖G‖_F^½ and σ_lo = ‖G⁻¹‖_F^−½.
pub fn singular_value_bounds(jg: &[f64], rows: usize, cols: usize) -> Option<(f64, f64)> {
    let gram = gram_rows(jg, rows, cols);
    let g2: f64 = gram.iter().map(|x| x * x).sum();
    let lu = Lu::new(gram, rows)?;
    let mut inv2 = 0.0;
    let mut e = vec![0.0; rows];
    for c in 0..rows {
        e.iter_mut().for_each(|x| *x = 0.0);
        e[c] = 1.0;
        lu.solve_in_place(&mut e);
        inv2 += e.iter().map(|x| x * x).sum::<f64>();
    }
    let (lo, hi) = (1.0 / inv2.sqrt().sqrt(), g2.sqrt().sqrt());
    (lo.is_finite() && hi.is_finite() && hi > 0.0).then_some((lo, hi))
}

/// σ_min(J_g)/σ_max(J_g), the scale-free measure of the Jacobian singularity: the square root
/// of the extreme eigenvalues of the symmetric J_g J_gᵀ (3A × 3A, and 3A ≤ n).
pub fn jacobian_ratio(jg: &[f64], rows: usize, cols: usize) -> f64 {
    let gram = nalgebra::DMatrix::from_row_slice(rows, rows, &gram_rows(jg, rows, cols));
    let ev = gram.symmetric_eigenvalues();
    let (min, max) = (ev.min(), ev.max());
    if max > 0.0 && min.is_finite() { (min.max(0.0) / max).sqrt() } else { 0.0 }
}
