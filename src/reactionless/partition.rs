//! The reactionless law in joint space (eqs. 7–9 and 14, computed as docs/planners.md
//! "The reactionless law" states).
//!
//! The task constraint is C θ̇ = [ṫ^i; 0] with C = [J_v; Ĩ_bm]: the lin·A end-effector linear
//! rows (attitude held, base translation for a fixed CoM substituted; lin = 2 planar, 3 spatial)
//! and the mom reactionless rows of eq. (4) (1 planar, 3 spatial). Every solution is
//! θ̇ = θ_p + N y, with θ_p the minimum-norm solution and N an orthonormal basis of null(C)
//! (n × d, d = n − lin·A − mom). The free velocity ζ̇ ∈ R^Z of eq. (9) (Z = ang·A)
//! fixes y as the solution of
//!
//! ```text
//! minimize ‖J_ω θ̇ − ζ̇‖²  subject to  J_v θ̇ = ṫ^i,  Ĩ_bm θ̇ = 0,
//! ```
//!
//! which is eq. (9)/(14) wherever J_g is invertible, and stays regular where J_g is singular as
//! long as C keeps full row rank and W = J_ω N keeps rank min(d, Z). With r = ζ̇ − J_ω θ_p:
//! y = (WᵀW)⁻¹Wᵀ r for d ≤ Z, and y = Wᵀ(WWᵀ)⁻¹ r (the least ‖θ̇‖ among the minimizers) for
//! d > Z. θ̇ is affine in ζ̇, θ̇ = b + Gζ̇, and independent of the choice of N.
//!
//! C is factored as C_sᵀ = Q [R; 0] (Householder) with C_s = C with unit rows: the same null space
//! and solution set, and R carries the singular values of the row-scaled C that the singularity
//! measures read.

use std::sync::Arc;

use super::rows::Rows;
use crate::linalg::{Lu, Size, dot, with_f64_scratch, with_scratch, with_sizes};
use crate::model::momentum::refill;
use crate::model::{Attitude, Dims, Robot, RobotData, RobotModel, Scalar};

/// How the free velocity ζ̇ ∈ R^Z (Z = ang·A) sets the null-space motion y (θ̇ = θ_p + N y).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ControlKind {
    /// The paper's ζ̇ (eq. 9): y minimizes ‖J_ω θ̇ − ζ̇‖ (least ‖θ̇‖ among the minimizers when
    /// d > Z). Degenerates where W = J_ω N loses rank.
    #[default]
    Zeta,
    /// ζ̇ = u are coordinates, on a reference basis B(t), of the null-space motion away from the
    /// motion of least kinetic energy y*: θ̇ = θ_p + N (y* + NᵀB(t) u). Regular wherever C has
    /// full rank and NᵀB stays regular (the optimal planner's control when d = A, where det W
    /// changes sign on ordinary paths). y* needs the kinetic energy's inner products: formed to
    /// [`Extent::Full`] where the robot reads them from H ([`RobotModel::reads_joint_inertia`]).
    Basis,
}

/// The joint-space partitioning of one configuration before ζ̇ is chosen: the kinematics,
/// inertia and J_g, the factored task constraint, the null-space basis N, θ_p and W = J_ω N.
/// θ̇ for a given ζ̇ costs a few small products ([`Partition::rates`]); the affine map
/// θ̇ = b + Gζ̇ costs A more ([`Partition::affine`]).
#[derive(Debug, Clone)]
pub struct Partition<D> {
    /// the robot's data at the configuration: its kinematics, momentum coupling, J_g (L = 0
    /// substituted; the end-effector velocities of the outputs, and J_ω, its angular rows) and H
    pub data: RobotData<D>,
    /// the task's row counts, and n
    dims: Dims,
    n: usize,
    /// the rows of C and J_ω the law uses (docs/spatial.md "Rows dependent by construction");
    /// None until the first update
    rows: Option<Arc<Rows>>,
    control: ControlKind,
    /// C_s, m × n row-major (m the kept rows of lin·A + mom): each arm's attitude-fixed linear
    /// rows, then Ĩ_bm's rows, each scaled to unit length; after the factorization, the
    /// Householder vectors (reflector j in row j, entries j..n)
    qr: Vec<D>,
    /// the Householder scalars β_j (H_j = I − β_j v_j v_jᵀ)
    beta: Vec<D>,
    /// R, m × m upper triangular row-major: C_sᵀ = Q [R; 0]
    r: Vec<D>,
    /// the unit rows' scales 1/‖row‖ (length m)
    scale: Vec<D>,
    /// N, n × d row-major: the last d columns of Q, an orthonormal basis of null(C)
    pub null: Vec<D>,
    /// θ_p, the minimum-norm solution of C θ̇ = [ṫ^i; 0]
    tp: Vec<D>,
    /// W = J_ω N, Z × d row-major (Z the kept rows of J_ω's ang·A, the length of ζ̇)
    w: Vec<D>,
    /// J_ω θ_p (length Z)
    wtp: Vec<D>,
    /// y = offset + gain ζ̇: gain d × Z row-major; `zeta_regular` is false when the ζ̇ law has
    /// an exactly singular W
    gain: Vec<D>,
    offset: Vec<D>,
    wlu: Lu<D>,
    zeta_regular: bool,
    /// the independent velocities ṫ^i, and scratch
    ti: Vec<D>,
    work: Vec<D>,
    /// the full C when rows are dropped
    full: Vec<D>,
    /// the square matrix the control factors (W's Gram matrix, or NᵀHN), and the storage of
    /// the kinetic energy's inner products
    gram: Vec<D>,
    inertia: InertiaScratch<D>,
}

/// Storage for [`Partition::null_inertia_into`]: N's columns and θ_p one after the other,
/// their inner products under H, and the robot's scratch for forming them.
#[derive(Debug, Clone)]
pub struct InertiaScratch<D> {
    vectors: Vec<D>,
    products: Vec<D>,
    scratch: Vec<D>,
}

impl<D> Default for InertiaScratch<D> {
    fn default() -> Self {
        InertiaScratch { vectors: Vec::new(), products: Vec::new(), scratch: Vec::new() }
    }
}

/// The affine joint-rate map θ̇ = b + G ζ̇ at one configuration, and the partitioning it was
/// built from (reached through `Deref`: `affine.data`, `affine.nullity()`, …).
#[derive(Debug, Clone)]
pub struct Affine<D> {
    pub part: Partition<D>,
    /// b = θ̇ for ζ̇ = 0 (length n)
    pub b: Vec<D>,
    /// columns of G = ∂θ̇/∂ζ̇, one n-vector per component of ζ̇
    pub g: Vec<Vec<D>>,
}

impl<D> std::ops::Deref for Affine<D> {
    type Target = Partition<D>;
    fn deref(&self) -> &Partition<D> {
        &self.part
    }
}

/// How much of a partitioning to form: all of it, or what θ̇ needs ([`Partition::rates`] and
/// the singularity measures): the joint inertia matrix H is then not formed
/// ([`Partition::joint_inertia`] is empty), which an integration stage of an open-loop law does
/// not use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extent {
    Full,
    Rates,
}

/// Why the partitioning, or θ̇ under a law, could not be formed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PartitionFailure {
    /// An arm's attitude-fixed linear rows are exactly rank-deficient (a stretched or folded arm).
    Jacobian,
    /// C is exactly rank-deficient while the arms' rows are not.
    Dependent,
    /// W = J_ω N is exactly rank-deficient, so ζ̇ does not fix the motion.
    ZetaLaw,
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
        Partition {
            data: RobotData::default(),
            dims: Dims::PLANAR,
            n: 0,
            rows: None,
            control: ControlKind::Zeta,
            qr: Vec::new(),
            beta: Vec::new(),
            r: Vec::new(),
            scale: Vec::new(),
            null: Vec::new(),
            tp: Vec::new(),
            w: Vec::new(),
            wtp: Vec::new(),
            gain: Vec::new(),
            offset: Vec::new(),
            wlu: Lu::empty(),
            zeta_regular: false,
            ti: Vec::new(),
            work: Vec::new(),
            full: Vec::new(),
            gram: Vec::new(),
            inertia: InertiaScratch::default(),
        }
    }

    /// Z, the length of the law's ζ̇: the kept rows of J_ω (ang·A unless rows are dropped).
    pub fn zeta_len(&self) -> usize {
        self.wtp.len()
    }

    /// n, the length of θ.
    pub fn n_joints(&self) -> usize {
        self.n
    }

    /// Rows of C the law uses (lin·A + mom unless rows are dropped).
    fn m(&self) -> usize {
        self.scale.len()
    }

    /// The task's row counts.
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// d = dim null(C) = n − m.
    pub fn nullity(&self) -> usize {
        self.n - self.m()
    }

    /// J_g (L = 0 substituted), per arm `lin` linear then `ang` angular rows, each n long.
    pub fn generalized_jacobian(&self) -> &[D] {
        self.data.generalized_jacobian()
    }

    /// H, n × n row-major (empty unless formed to [`Extent::Full`]).
    pub fn joint_inertia(&self) -> &[D] {
        self.data.joint_inertia()
    }

    /// The rows of C and J_ω the partition uses.
    pub fn rows(&self) -> &Rows {
        static NONE: Rows = Rows::NONE;
        self.rows.as_deref().unwrap_or(&NONE)
    }

    /// The number of task rows the partition uses (the first rows of C).
    fn task_len(&self) -> usize {
        self.rows.as_deref().map_or(0, Rows::task_len)
    }

    /// The control the partition was formed for.
    pub fn control(&self) -> ControlKind {
        self.control
    }

    /// Re-partitions at θ in place, to the given extent, using the rows `rows` of C and J_ω,
    /// for the paper's ζ̇ law (`basis` None) or for coordinates on the reference basis B (n × Z
    /// row-major). On failure the contents are unusable until the next successful update.
    // the independent velocities and the rows are the problem's, the rest the configuration's
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        robot: &Robot,
        attitude: &Attitude,
        rows: &Arc<Rows>,
        theta: &[D],
        independent: impl FnOnce(&RobotData<D>, &mut Vec<D>),
        extent: Extent,
        basis: Option<&[D]>,
    ) -> Result<(), PartitionFailure> {
        let n = robot.n_joints();
        let dims = robot.dims();
        let m = rows.constraint_len();
        (self.dims, self.n) = (dims, n);
        if !self.rows.as_ref().is_some_and(|r| Arc::ptr_eq(r, rows)) {
            self.rows = Some(Arc::clone(rows));
        }
        self.control = if basis.is_some() { ControlKind::Basis } else { ControlKind::Zeta };
        robot.update(&mut self.data, attitude, theta, extent == Extent::Full);
        independent(&self.data, &mut self.ti);
        with_sizes!(n, m, self.law(robot, rows, n, m, basis))
    }

    /// The law's kernels after the model's update: C_s, its QR, θ_p, N, W and the gain.
    #[inline(always)]
    fn law(
        &mut self,
        robot: &Robot,
        rows: &Rows,
        n: impl Size,
        m: impl Size,
        basis: Option<&[D]>,
    ) -> Result<(), PartitionFailure> {
        self.fill_constraint(robot, rows, n, m);
        self.factor(n, m)?;
        self.particular(n, m);
        self.null_basis(n, m);
        self.hand_rows(n, m, rows);
        self.control_gain(robot, n, m, rows.zeta_len(), basis);
        Ok(())
    }

    /// C_s: the kept rows of C = [J_v; Ĩ_bm] from the robot, each scaled to unit length, and
    /// the independent velocities of the kept task rows.
    #[inline(always)]
    fn fill_constraint(&mut self, robot: &Robot, rows: &Rows, n: impl Size, m: impl Size) {
        let (n, m) = (n.get(), m.get());
        let zero = D::c(0.0);
        let Partition { data, qr, scale, full, ti, .. } = self;
        // every entry is written before it is read
        qr.resize(m * n, zero);
        scale.resize(m, zero);
        if rows.is_all() {
            robot.constraint_into(data, qr);
        } else {
            let dims = robot.dims();
            full.resize(dims.constraint_rows(robot.n_arms()) * n, zero);
            robot.constraint_into(data, full);
            for (out, &i) in qr.chunks_exact_mut(n).zip(rows.constraint()) {
                out.copy_from_slice(&full[i * n..(i + 1) * n]);
            }
            for (j, &i) in rows.constraint()[..rows.task_len()].iter().enumerate() {
                ti[j] = ti[i];
            }
            ti.truncate(rows.task_len());
        }
        for (row, s) in qr[..m * n].chunks_exact_mut(n).zip(&mut scale[..m]) {
            let norm2 = dot(row, row);
            *s = if norm2.val() > 0.0 { norm2.sqrt().recip() } else { D::c(1.0) };
            row.iter_mut().for_each(|x| *x *= *s);
        }
    }

    /// Householder QR of C_sᵀ (its columns are the rows of `qr`): R into `r`, the reflectors into
    /// `qr`'s rows. An exactly zero pivot is an exactly rank-deficient C.
    #[inline(always)]
    fn factor(&mut self, n_size: impl Size, m_size: impl Size) -> Result<(), PartitionFailure> {
        let (n, m) = (n_size.get(), m_size.get());
        let zero = D::c(0.0);
        // R's strict lower triangle stays zero: only the upper one is written below
        if self.r.len() != m * m {
            refill(&mut self.r, m * m, zero);
        }
        self.beta.resize(m, zero);
        let task = self.task_len();
        let Partition { qr, r, beta, .. } = self;
        let (qr, r, beta) = (&mut qr[..m * n], &mut r[..m * m], &mut beta[..m]);
        m_size.try_each(
            #[inline(always)]
            |j| {
                let (done, rest) = qr.split_at_mut((j + 1) * n);
                let v = &mut done[j * n..];
                let norm2 = v[j..].iter().fold(zero, |acc, &x| acc + x * x);
                if !(norm2.val() > 0.0) {
                    return Err(rank_failure(j, task));
                }
                let norm = norm2.sqrt();
                // α = −sign(x₀)‖x‖ avoids cancellation in v₀ = x₀ − α
                let alpha = if v[j].val() >= 0.0 { -norm } else { norm };
                let v0 = v[j] - alpha;
                v[j] = v0;
                // vᵀv = ‖x‖² − 2αx₀ + α² = 2(‖x‖² − αx₀)
                let b = (norm2 - alpha * (v0 + alpha)).recip();
                beta[j] = b;
                r[j * m + j] = alpha;
                let v = &v[j..];
                for (k, col) in rest.chunks_exact_mut(n).enumerate() {
                    let col = &mut col[j..];
                    let s = dot(v, col) * b;
                    col.iter_mut().zip(v).for_each(|(c, &vi)| *c -= s * vi);
                    r[j * m + j + 1 + k] = col[0];
                }
                Ok(())
            },
        )
    }

    /// x ← H_j x for the reflector j.
    #[inline(always)]
    fn reflect(&self, j: usize, x: &mut [D], n: impl Size) {
        let n = n.get();
        let (v, x) = (&self.qr[j * n + j..(j + 1) * n], &mut x[j..n]);
        let s = dot(v, x) * self.beta[j];
        x.iter_mut().zip(v).for_each(|(xi, &vi)| *xi -= s * vi);
    }

    /// x ← Q x.
    #[inline(always)]
    fn apply_q(&self, x: &mut [D], n: impl Size, m: impl Size) {
        m.each_rev(
            #[inline(always)]
            |j| self.reflect(j, x, n),
        );
    }

    /// θ_p = Q [u; 0] with Rᵀu = the scaled right-hand side [ṫ^i; 0] (zero on the momentum
    /// rows).
    #[inline(always)]
    fn particular(&mut self, n_size: impl Size, m_size: impl Size) {
        let (n, m) = (n_size.get(), m_size.get());
        let zero = D::c(0.0);
        let mut tp = std::mem::take(&mut self.tp);
        refill(&mut tp, n, zero);
        let task = self.task_len();
        m_size.each(
            #[inline(always)]
            |j| {
                let rhs = if j < task { self.ti[j] * self.scale[j] } else { zero };
                let col = self.r[j..].iter().step_by(m);
                let s = col.zip(&tp[..j]).fold(rhs, |acc, (&r, &x)| acc - r * x);
                tp[j] = s / self.r[j * m + j];
            },
        );
        self.apply_q(&mut tp, n_size, m_size);
        self.tp = tp;
    }

    /// N = Q [0; I_d].
    #[inline(always)]
    fn null_basis(&mut self, n_size: impl Size, m_size: impl Size) {
        let (n, m) = (n_size.get(), m_size.get());
        let zero = D::c(0.0);
        let d = n - m;
        let mut null = std::mem::take(&mut self.null);
        let mut col = std::mem::take(&mut self.work);
        refill(&mut null, n * d, zero);
        for c in 0..d {
            refill(&mut col, n, zero);
            col[m + c] = D::c(1.0);
            self.apply_q(&mut col, n_size, m_size);
            for i in 0..n {
                null[i * d + c] = col[i];
            }
        }
        self.null = null;
        self.work = col;
    }

    /// W = J_ω N and J_ω θ_p, J_ω the kept angular rows of J_g.
    #[inline(always)]
    fn hand_rows(&mut self, n: impl Size, m: impl Size, rows: &Rows) {
        let (n, d) = (n.get(), n.get() - m.get());
        let zero = D::c(0.0);
        let z = rows.zeta_len();
        let dims = self.dims;
        let Partition { data, null, tp, w, wtp, .. } = self;
        let jg = data.generalized_jacobian();
        refill(w, z * d, zero);
        refill(wtp, z, zero);
        let hand_rows = rows.hand().iter().map(|&h| {
            let at = hand_row(dims, h) * n;
            &jg[at..at + n]
        });
        let (null, tp) = (&null[..n * d], &tp[..n]);
        for (k, row) in hand_rows.enumerate() {
            for c in 0..d {
                let col = null[c..].iter().step_by(d);
                w[k * d + c] = row.iter().zip(col).fold(zero, |acc, (&x, &y)| acc + x * y);
            }
            wtp[k] = dot(row, tp);
        }
    }

    /// The gain and offset of y = offset + gain ζ̇: Nᵀ B and 0 on a reference basis; for the ζ̇
    /// law S = (WᵀW)⁻¹Wᵀ (d ≤ Z) or Wᵀ(WWᵀ)⁻¹ (d > Z) and −S J_ω θ_p.
    #[inline(always)]
    fn control_gain(
        &mut self,
        robot: &Robot,
        n: impl Size,
        m: impl Size,
        a: usize,
        basis: Option<&[D]>,
    ) {
        let zero = D::c(0.0);
        let (n, d) = (n.get(), n.get() - m.get());
        refill(&mut self.gain, d * a, zero);
        refill(&mut self.offset, d, zero);
        if let Some(b) = basis {
            for r in 0..d {
                for c in 0..a {
                    self.gain[r * a + c] =
                        (0..n).fold(zero, |acc, i| acc + self.null[i * d + r] * b[i * a + c]);
                }
            }
            // the offset: the motion of least kinetic energy, y* = −(NᵀHN)⁻¹NᵀHθ_p
            let (mut nhn, mut nhp) =
                (std::mem::take(&mut self.gram), std::mem::take(&mut self.work));
            let mut inertia = std::mem::take(&mut self.inertia);
            self.null_inertia_into(robot, &mut nhn, &mut nhp, &mut inertia);
            self.inertia = inertia;
            self.zeta_regular = self.wlu.refactor(&nhn, d);
            if self.zeta_regular {
                self.offset.iter_mut().zip(&nhp).for_each(|(o, &x)| *o = -x);
                self.wlu.solve_in_place(&mut self.offset);
            }
            (self.gram, self.work) = (nhn, nhp);
            return;
        }
        let size = w_gram_into(&self.w, a, d, &mut self.gram);
        let Partition { w, wlu, gain, offset, wtp, gram, zeta_regular, .. } = self;
        if d == 1 {
            // one null direction: (WᵀW)⁻¹Wᵀ = Wᵀ/|W|² (the 1 × 1 LU's division, bit for bit)
            let g = gram[0];
            *zeta_regular = g.val() != 0.0 && g.val().is_finite();
            if *zeta_regular {
                gain.iter_mut().zip(w.iter()).for_each(|(x, &wc)| *x = wc / g);
                offset[0] = -(0..a).fold(zero, |acc, c| acc + gain[c] * wtp[c]);
            }
            return;
        }
        *zeta_regular = size == 0 || wlu.refactor(gram, size);
        if !*zeta_regular {
            return;
        }
        with_scratch(size, zero, |col| {
            for c in 0..a {
                // S e_c: (WᵀW)⁻¹ (row c of W)ᵀ, or Wᵀ (WWᵀ)⁻¹ e_c
                if d <= a {
                    col.iter_mut().enumerate().for_each(|(r, x)| *x = w[c * d + r]);
                    if d > 0 {
                        wlu.solve_in_place(col);
                    }
                    for r in 0..d {
                        gain[r * a + c] = col[r];
                    }
                } else {
                    col.iter_mut()
                        .enumerate()
                        .for_each(|(k, x)| *x = if k == c { D::c(1.0) } else { zero });
                    wlu.solve_in_place(col);
                    for r in 0..d {
                        gain[r * a + c] = (0..a).fold(zero, |acc, k| acc + w[k * d + r] * col[k]);
                    }
                }
            }
        });
        for r in 0..d {
            offset[r] = -(0..a).fold(zero, |acc, c| acc + gain[r * a + c] * wtp[c]);
        }
    }

    /// NᵀHN (d × d, row-major) into `nhn` and NᵀHθ_p into `nhp`: the kinetic energy
    /// ½yᵀ(NᵀHN)y + yᵀNᵀHθ_p + const of the motions θ_p + N y, from the robot's inner products
    /// of N's columns and θ_p ([`RobotModel::inertia_products`]: formed to [`Extent::Full`]
    /// where the robot reads them from H, [`RobotModel::reads_joint_inertia`]).
    #[inline]
    pub fn null_inertia_into(
        &self,
        robot: &Robot,
        nhn: &mut Vec<D>,
        nhp: &mut Vec<D>,
        storage: &mut InertiaScratch<D>,
    ) {
        let (n, d) = (self.n, self.nullity());
        let zero = D::c(0.0);
        let InertiaScratch { vectors, products, scratch } = storage;
        vectors.clear();
        for c in 0..d {
            vectors.extend(self.null[c..].iter().step_by(d).copied());
        }
        vectors.extend_from_slice(&self.tp[..n]);
        robot.inertia_products(&self.data, vectors, d + 1, scratch, products);
        refill(nhn, d * d, zero);
        refill(nhp, d, zero);
        for r in 0..d {
            nhn[r * d..(r + 1) * d].copy_from_slice(&products[r * (d + 1)..r * (d + 1) + d]);
            nhp[r] = products[d * (d + 1) + r];
        }
    }
}

/// The failure for a zero pivot at column `j` of C_sᵀ, the first `task` columns the arms'
/// linear rows: a stretched arm when that column is one of them (they are then parallel); C
/// otherwise.
fn rank_failure(j: usize, task: usize) -> PartitionFailure {
    if j < task { PartitionFailure::Jacobian } else { PartitionFailure::Dependent }
}

/// The row of J_g (per arm `lin` linear then `ang` angular rows) of component `z` of the full ζ̇.
fn hand_row(dims: Dims, z: usize) -> usize {
    z / dims.ang * (dims.lin + dims.ang) + dims.lin + z % dims.ang
}

/// WᵀW (d ≤ Z, d × d) or WWᵀ (d > Z, Z × Z), row-major, of W (Z × d row-major) into `g`;
/// returns its size min(d, A).
fn w_gram_into<D: Scalar>(w: &[D], a: usize, d: usize, g: &mut Vec<D>) -> usize {
    let size = d.min(a);
    refill(g, size * size, D::c(0.0));
    gram_of(|k, c| w[k * d + c], a, d, D::c(0.0), g)
}

/// The Gram matrix of the A × d matrix with entries `w(k, c)` into `g` (row-major): WᵀW when
/// d ≤ Z, WWᵀ otherwise, each entry summed in order from a zero; returns its size min(d, Z).
fn gram_of<T>(w: impl Fn(usize, usize) -> T, a: usize, d: usize, zero: T, g: &mut [T]) -> usize
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Mul<Output = T>,
{
    let size = d.min(a);
    for r in 0..size {
        for c in 0..size {
            g[r * size + c] = if d <= a {
                (0..a).fold(zero, |acc, k| acc + w(k, r) * w(k, c))
            } else {
                (0..d).fold(zero, |acc, i| acc + w(r, i) * w(c, i))
            };
        }
    }
    size
}

impl<D: Scalar> Partition<D> {
    /// θ_p, the minimum-norm reactionless θ̇ that moves the end-effectors as asked.
    pub fn particular_rates(&self) -> &[D] {
        &self.tp
    }

    /// W = J_ω N, A × d row-major.
    pub fn hand_null(&self) -> &[D] {
        &self.w
    }

    /// J_ω θ_p.
    pub fn hand_particular(&self) -> &[D] {
        &self.wtp
    }

    /// θ_p + N y.
    pub fn null_motion_into(&self, y: &[D], dq: &mut Vec<D>) {
        self.null_motion_sized(y, dq, self.n, self.m());
    }

    #[inline(always)]
    fn null_motion_sized(&self, y: &[D], dq: &mut Vec<D>, n: impl Size, m: impl Size) {
        let (n, d) = (n.get(), n.get() - m.get());
        debug_assert!(y.len() >= d);
        dq.clear();
        dq.extend_from_slice(&self.tp);
        for i in 0..n {
            for (c, &yc) in y.iter().enumerate().take(d) {
                dq[i] += self.null[i * d + c] * yc;
            }
        }
    }

    /// y = offset + gain ζ̇ for the free velocity ζ̇ under the partition's control, into `y`
    /// (length d).
    fn null_coordinates(&self, zeta: &[D], y: &mut [D]) -> Result<(), PartitionFailure> {
        if !self.zeta_regular {
            return Err(PartitionFailure::ZetaLaw);
        }
        let a = self.zeta_len();
        for (r, (yr, &o)) in y.iter_mut().zip(&self.offset).enumerate() {
            *yr = (0..a).fold(o, |acc, c| acc + self.gain[r * a + c] * zeta[c]);
        }
        Ok(())
    }

    /// The offset of y = offset + gain ζ̇ (length d).
    pub fn control_offset(&self) -> &[D] {
        &self.offset
    }

    /// The gain of y = offset + gain ζ̇ (d × A row-major).
    pub fn control_gain_matrix(&self) -> &[D] {
        &self.gain
    }

    /// θ̇ for the free velocity ζ̇ under the partition's control.
    pub fn rates(&self, zeta: &[D]) -> Result<Vec<D>, PartitionFailure> {
        let mut dq = Vec::with_capacity(self.n);
        self.rates_into(zeta, &mut dq)?;
        Ok(dq)
    }

    /// [`Partition::rates`] into `dq`, reusing its storage.
    pub fn rates_into(&self, zeta: &[D], dq: &mut Vec<D>) -> Result<(), PartitionFailure> {
        let (n, m) = (self.n, self.m());
        with_sizes!(n, m, self.rates_into_sized(zeta, dq, n, m))
    }

    #[inline(always)]
    fn rates_into_sized(
        &self,
        zeta: &[D],
        dq: &mut Vec<D>,
        n: impl Size,
        m: impl Size,
    ) -> Result<(), PartitionFailure> {
        with_scratch(n.get() - m.get(), D::c(0.0), |y| {
            self.null_coordinates(zeta, y)?;
            self.null_motion_sized(y, dq, n, m);
            Ok(())
        })
    }

    /// The affine map θ̇ = b + Gζ̇: G's columns N·y(e_c) − N·y(0) and b = θ̇(ζ̇ = 0).
    pub fn affine(self) -> Result<Affine<D>, PartitionFailure> {
        let a = self.zeta_len();
        let zero = D::c(0.0);
        let b = self.rates(&vec![zero; a])?;
        let mut g = Vec::with_capacity(a);
        let mut e = vec![zero; a];
        for c in 0..a {
            e.iter_mut().for_each(|x| *x = zero);
            e[c] = D::c(1.0);
            let mut col = self.rates(&e)?;
            col.iter_mut().zip(&b).for_each(|(x, &y)| *x -= y);
            g.push(col);
        }
        Ok(Affine { part: self, b, g })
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
}

/// The singularity measures of one configuration (docs/planners.md "Singularities"), read from
/// the real parts of a partition. Each is scale-free, in [0, 1].
impl<D: Scalar> Partition<D> {
    /// σ_min/σ_max of arm k's attitude-fixed linear rows, row-scaled. Rows i of C_s have the
    /// Gram products of columns i of R (C_s = Rᵀ Q₁ᵀ), read in place. With two unit rows of
    /// cosine c the Gram matrix has eigenvalues 1 ± |c|; with more, its extreme eigenvalues.
    pub fn arm_ratio(&self, k: usize) -> f64 {
        self.arm_ratio_sized(k, self.m())
    }

    /// [`Partition::arm_ratio`] with C's row count `m` as a [`Size`].
    #[inline(always)]
    fn arm_ratio_sized(&self, k: usize, m: impl Size) -> f64 {
        let m = m.get();
        let rmat = &self.r[..m * m];
        let arm = self.rows().arm_rows(k);
        let (first, lin) = (arm.start, arm.len());
        let r = |j: usize, i: usize| rmat[j * m + i].val();
        if lin == 2 {
            let (x, y) = (first, first + 1);
            let dot: f64 = (0..=x).map(|j| r(j, x) * r(j, y)).sum();
            let nx: f64 = (0..=x).map(|j| r(j, x) * r(j, x)).sum::<f64>().sqrt();
            let ny: f64 = (0..=y).map(|j| r(j, y) * r(j, y)).sum::<f64>().sqrt();
            let c = (dot / (nx * ny)).abs().min(1.0);
            return ((1.0 - c) / (1.0 + c)).sqrt();
        }
        with_f64_scratch(lin * lin, |g| {
            self.arm_gram_into(k, g);
            let (lo, hi) = super::sym_extremes(g, lin);
            if hi > 0.0 { (lo.max(0.0) / hi).sqrt() } else { 0.0 }
        })
    }

    /// [`Partition::arm_ratio`] when it may be below `threshold`, None when it certainly is not.
    /// With three or more rows, the Gram matrix G of the unit rows has λ_max ≤ its largest
    /// absolute row sum and λ_min ≥ 1/trace(G⁻¹) ([`super::ratio_floor`]): these settle almost
    /// every stage, and only below the threshold is the eigen-decomposition computed.
    pub fn arm_ratio_below(&self, k: usize, threshold: f64) -> Option<f64> {
        self.arm_ratio_below_sized(k, self.m(), threshold)
    }

    /// [`Partition::arm_ratio_below`] with C's row count `m` as a [`Size`].
    #[inline(always)]
    pub(crate) fn arm_ratio_below_sized(
        &self,
        k: usize,
        m: impl Size,
        threshold: f64,
    ) -> Option<f64> {
        let lin = self.rows().arm_rows(k).len();
        if lin > 2 {
            let floor = with_f64_scratch(lin * lin, |g| {
                self.arm_gram_into(k, g);
                let hi = g
                    .chunks_exact(lin)
                    .map(|r| r.iter().map(|x| x.abs()).sum())
                    .fold(0.0, f64::max);
                super::ratio_floor(g, lin, hi)
            });
            if floor >= threshold {
                return None;
            }
        }
        let ratio = self.arm_ratio_sized(k, m);
        (!(ratio >= threshold)).then_some(ratio)
    }

    /// The Gram matrix of arm k's unit linear rows of C_s (lin × lin, row-major) into `g`: rows i
    /// of C_s have the products of columns i of R (C_s = Rᵀ Q₁ᵀ), summed where both can be
    /// non-zero (R is upper triangular).
    fn arm_gram_into(&self, k: usize, g: &mut [f64]) {
        let m = self.m();
        let arm = self.rows().arm_rows(k);
        let (first, lin) = (arm.start, arm.len());
        let r = |j: usize, i: usize| self.r[j * m + i].val();
        let gram = |x: usize, y: usize| (0..=x.min(y)).map(|j| r(j, x) * r(j, y)).sum::<f64>();
        for a in 0..lin {
            for b in 0..lin {
                g[a * lin + b] = gram(first + a, first + b);
            }
        }
    }

    /// R (m × m upper triangular row-major, C_sᵀ = Q [R; 0]) and m: C_s has R's singular values.
    pub fn constraint_factor(&self) -> (&[D], usize) {
        (&self.r, self.m())
    }

    /// The Gram matrix of W = J_ω N, real parts: WᵀW when d ≤ Z, WWᵀ otherwise, into `g`
    /// (row-major, at least min(d, A)² long); returns its size min(d, A).
    pub fn hand_gram_into(&self, g: &mut [f64]) -> usize {
        let (a, d) = (self.zeta_len(), self.nullity());
        gram_of(|k, c| self.w[k * d + c].val(), a, d, 0.0, g)
    }

    /// Entry (r, c) of J_ωJ_ωᵀ (Z × Z, the kept rows), real parts.
    pub fn hand_rate_gram(&self, r: usize, c: usize) -> f64 {
        self.hand_rate_gram_sized(r, c, self.n)
    }

    /// [`Partition::hand_rate_gram`] with the joint count `n` as a [`Size`].
    #[inline(always)]
    pub(crate) fn hand_rate_gram_sized(&self, r: usize, c: usize, n: impl Size) -> f64 {
        let n = n.get();
        let hand = self.rows().hand();
        let row = |z: usize| hand_row(self.dims, hand[z]) * n;
        let jg = self.generalized_jacobian();
        let (r, c) = (row(r), row(c));
        (0..n).map(|i| jg[r + i].val() * jg[c + i].val()).sum()
    }

    /// det W's sign when W is square (d = A), None otherwise; `lu` is storage for the factors.
    pub fn hand_det_sign(&self, lu: &mut Lu<f64>) -> Option<f64> {
        let (a, d) = (self.zeta_len(), self.nullity());
        (d == a && a > 0).then(|| {
            with_scratch(a * a, 0.0, |w| {
                w.iter_mut().zip(&self.w).for_each(|(x, v)| *x = v.val());
                if lu.refactor(w, a) { lu.det().signum() } else { 0.0 }
            })
        })
    }

    /// det C_s's sign when C is square (d = 0): sign ∏ R_jj (Q is a product of a fixed number of
    /// reflectors, so its determinant does not change along a path).
    pub fn constraint_det_sign(&self) -> Option<f64> {
        let m = self.m();
        (self.nullity() == 0).then(|| (0..m).fold(1.0, |s, j| s * self.r[j * m + j].val().signum()))
    }

    /// N's real parts, n × d row-major.
    pub fn null_values(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.null.len());
        self.null_values_into(&mut out);
        out
    }

    /// [`Partition::null_values`] into `out`, reusing its storage.
    pub fn null_values_into(&self, out: &mut Vec<f64>) {
        out.clear();
        out.extend(self.null.iter().map(|x| x.val()));
    }
}

#[cfg(test)]
mod tests {
    use num_dual::Dual64;

    use super::{Extent, Partition};
    use crate::linalg::Fixed;
    use crate::model::{RobotModel, Scalar};
    use crate::reactionless::{Problem, constraint_ratio_below_sized, hand_ratio_below_sized};

    /// A scalar's parts as bits.
    trait Bits: Scalar {
        fn bits(&self) -> [u64; 2];
    }

    impl Bits for f64 {
        fn bits(&self) -> [u64; 2] {
            [self.to_bits(), 0]
        }
    }

    impl Bits for Dual64 {
        fn bits(&self) -> [u64; 2] {
            [self.re.to_bits(), self.eps.to_bits()]
        }
    }

    fn of<D: Bits>(v: &[D]) -> Vec<[u64; 2]> {
        v.iter().map(Bits::bits).collect()
    }

    /// Every value the law leaves, as bits.
    fn bits<D: Bits>(p: &Partition<D>) -> Vec<Vec<[u64; 2]>> {
        [&p.qr, &p.beta, &p.r, &p.scale, &p.null, &p.tp, &p.w, &p.wtp, &p.gain, &p.offset]
            .iter()
            .map(|v| of(v))
            .collect()
    }

    /// The paper robot's kernels compiled with fixed sizes (`with_sizes!`) give, bit for bit,
    /// what the same kernels give with run-time sizes: the law's factors, θ_p, N, W, the gain
    /// and the rates, in f64 and on dual numbers, and the three measures, at configurations
    /// around the paper's start.
    #[test]
    fn fixed_sizes_are_bit_for_bit_the_run_time_sizes() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
        let sc = crate::scenario::load(&path, &[]).expect("scenario");
        let problem = Problem::new(&sc);
        let (n, m) = (problem.robot.n_joints(), problem.rows.constraint_len());
        assert_eq!((n, m), (6, 5), "the sizes compiled apart");
        let zeta = [0.013, -0.021];
        for k in 0..25 {
            let theta: Vec<f64> = (0..n)
                .map(|i| sc.initial.joint_angles[i] + 0.4 * ((7 * k + 3 * i) as f64).sin())
                .collect();
            let t = 0.7 * k as f64;
            check::<f64>(&problem, &theta, |&q, _| q, t, &zeta);
            check::<Dual64>(
                &problem,
                &theta,
                |&q, i| Dual64::new(q, 0.1 * i as f64 - 0.2),
                t,
                &zeta,
            );
        }

        fn check<D: Bits>(
            problem: &Problem,
            theta: &[f64],
            lift: impl Fn(&f64, usize) -> D,
            t: f64,
            zeta: &[f64],
        ) {
            let theta: Vec<D> = theta.iter().enumerate().map(|(i, q)| lift(q, i)).collect();
            let zeta: Vec<D> = zeta.iter().map(|&z| D::c(z)).collect();
            let mut fixed = Partition::<D>::empty();
            problem
                .partition_into(&mut fixed, &theta, D::c(t), Extent::Full)
                .expect("a regular configuration");
            // the same model data, the law's kernels again with run-time sizes
            let mut run_time = fixed.clone();
            let (n, m) = (6usize, 5usize);
            run_time.law(problem.robot, &problem.rows, n, m, None).expect("regular");
            assert_eq!(bits(&fixed), bits(&run_time));
            let (mut a, mut b) = (Vec::new(), Vec::new());
            fixed.rates_into_sized(&zeta, &mut a, Fixed::<6>, Fixed::<5>).expect("rates");
            fixed.rates_into_sized(&zeta, &mut b, n, m).expect("rates");
            assert_eq!(of(&a), of(&b));
            for threshold in [1.0, 0.0] {
                let same = |x: Option<f64>, y: Option<f64>| {
                    assert_eq!(x.map(f64::to_bits), y.map(f64::to_bits), "threshold {threshold}")
                };
                same(
                    constraint_ratio_below_sized(&fixed, Fixed::<5>, threshold),
                    constraint_ratio_below_sized(&fixed, m, threshold),
                );
                same(
                    hand_ratio_below_sized(&fixed, Fixed::<6>, threshold),
                    hand_ratio_below_sized(&fixed, n, threshold),
                );
                for k in 0..2 {
                    same(
                        fixed.arm_ratio_below_sized(k, Fixed::<5>, threshold),
                        fixed.arm_ratio_below_sized(k, m, threshold),
                    );
                }
            }
        }
    }
}
