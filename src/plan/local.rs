//! The local planner (Section IV-A, eq. 13): at each instant the motion of least kinetic energy.
//!
//! The reactionless motions that move the end-effectors as asked are θ̇ = θ_p + N y (y ∈ R^d, the
//! joint-space law of docs/planners.md), so the planner minimizes KE = ½θ̇ᵀHθ̇ over the whole null
//! space: y* = −(NᵀHN)⁻¹NᵀHθ_p, regular wherever C has full rank, whatever J_ω N does. The `zeta`
//! columns hold the minimum-norm ζ̇ whose law gives that motion: ζ̇ = P_W J_ω θ̇ (P_W the projector
//! onto range(W), W = J_ω N). For d < A that is the paper's minimum-norm minimizer of eq. (13).
//!
//! With `optimal.zeta_bound` or `optimal.joint_rate_limit` it is a small QP (docs/model.md §6) in
//! coordinates v of the motion: v = y, and for d = A − 1 also κ, the component of ζ̇ along the unit
//! vector K ⟂ range(W), which does not move the robot (ζ̇ = P_W J_ω θ_p + W y + K κ):
//! minimize ½vᵀMv + cᵀv subject to |ζ̇_k| ≤ B and |θ̇_i| ≤ L, solved by clarabel, then the
//! minimum-norm ζ̇ is taken along κ. So that θ̈ stays exact, the solution is recomputed from the KKT
//! system of its active set, [[M + s e_κe_κᵀ, Aᵀ], [A, 0]] (or [[M, Aᵀ], [A, 0]] when a ζ̇ bound
//! stopped the minimum-norm shift and pins κ itself), in the scalar of the evaluation (dual numbers
//! carry the derivative); for a fixed active set that is the exact solution map.
//!
//! On a reference null-space basis ([`ControlKind::Basis`], the optimal planner's control when
//! d = A) the reported ζ̇ is the control u with NᵀB u = y, so that the guess it gives is exact.

use std::any::Any;
use std::cell::RefCell;
use std::time::Instant;

use super::metrics::Objective;
use super::{PlanOptions, PlanOutput, Planner, PlannerKind, Written};
use crate::error::Result;
use crate::linalg::Lu;
use crate::model::{Robot, Scalar};
use crate::qp::{Qp, QpStatus};
use crate::reactionless::{
    ControlKind, InertiaScratch, Partition, PartitionFailure, Problem, ZetaLaw,
};
use crate::trajectory::Status;

/// Instantaneous KE minimum.
#[derive(Debug, Clone, Copy, Default)]
pub struct Local;

/// The motion's coordinates v at one configuration: θ̇ = b + G v and ζ̇ = z0 + Z v, with the
/// kinetic energy ½vᵀMv + cᵀv + const.
pub struct Coordinates<D> {
    /// θ̇ at v = 0 (θ_p)
    pub b: Vec<D>,
    /// G's columns ∂θ̇/∂v_j one after the other (n each)
    pub g: Vec<D>,
    /// ζ̇ at v = 0
    pub z0: Vec<D>,
    /// Z's columns ∂ζ̇/∂v_j one after the other (A each)
    pub z: Vec<D>,
    /// the coordinate κ that moves ζ̇ only (d < A)
    pub kernel: Option<usize>,
    /// M, row-major (zero row and column for κ), and c
    pub m: Vec<D>,
    pub c: Vec<D>,
}

impl<D: Scalar> Coordinates<D> {
    /// No coordinates yet: storage for [`Coordinates::refill`].
    fn empty() -> Coordinates<D> {
        let v = Vec::new;
        Coordinates { b: v(), g: v(), z0: v(), z: v(), kernel: None, m: v(), c: v() }
    }

    /// The coordinates of the configuration of `part` (formed with H where `robot` reads it:
    /// [`crate::model::RobotModel::reads_joint_inertia`]).
    pub fn new(robot: &Robot, part: &Partition<D>) -> Coordinates<D> {
        let mut ws = Workspace::empty();
        ws.coords.refill(robot, part, &mut ws.scratch);
        ws.coords
    }

    /// [`Coordinates::new`] in place, reusing the storage and `scratch`'s.
    fn refill(&mut self, robot: &Robot, part: &Partition<D>, scratch: &mut Scratch<D>) {
        let Scratch { inner, minor, lu } = scratch;
        let zero = D::c(0.0);
        let (n, a, d) = (part.n_joints(), part.zeta_len(), part.nullity());
        let w = part.hand_null();
        let wtp = part.hand_particular();
        let Coordinates { b, g, z0, z, kernel, m, c } = self;
        // G: N's columns, then a zero column for κ
        g.clear();
        for c in 0..d {
            g.extend(part.null[c..].iter().step_by(d).copied());
        }
        let w_cols = |z: &mut Vec<D>| {
            for c in 0..d {
                z.extend(w[c..].iter().step_by(d).copied());
            }
        };
        z.clear();
        z0.clear();
        *kernel = None;
        match part.control() {
            ControlKind::Basis => {
                // y = y* + NᵀB u, so u = (NᵀB)⁻¹ (y − y*) (d = A)
                let inv = inverse(part.control_gain_matrix(), a);
                let offset = part.control_offset();
                z0.extend(
                    (0..a).map(|k| -(0..d).fold(zero, |s, c| s + inv[k * a + c] * offset[c])),
                );
                for c in 0..d {
                    z.extend((0..a).map(|k| inv[k * a + c]));
                }
            }
            ControlKind::Zeta if d + 1 == a => {
                w_cols(z);
                z.resize(a * (d + 1), zero);
                let k = &mut z[a * d..];
                kernel_vector_into(w, a, d, k, minor, lu);
                let along = k.iter().zip(wtp).fold(zero, |s, (&x, &y)| s + x * y);
                z0.extend(wtp.iter().zip(&*k).map(|(&x, &y)| x - y * along));
                g.resize(n * (d + 1), zero);
                *kernel = Some(d);
            }
            ControlKind::Zeta if d < a => {
                // range(W) has codimension a − d > 1 (a spatial robot with few joints beyond
                // C's rows): ζ̇ at v = 0 is J_ω θ_p projected onto range(W), the minimum-norm
                // ζ̇, and there is no κ coordinate, so a ζ̇ bound binds the minimum-norm ζ̇
                w_cols(z);
                z0.extend(project_onto_range(w, wtp, a, d));
            }
            ControlKind::Zeta => {
                w_cols(z);
                z0.extend_from_slice(wtp);
            }
        }
        b.clear();
        b.extend_from_slice(part.particular_rates());
        // M = GᵀHG and c = GᵀHb: NᵀHN and NᵀHθ_p, zero on κ's row and column
        let Inner { nhn, nhp, storage } = inner;
        part.null_inertia_into(robot, nhn, nhp, storage);
        let nv = g.len() / n.max(1);
        m.clear();
        m.resize(nv * nv, zero);
        c.clear();
        c.resize(nv, zero);
        for r in 0..d {
            m[r * nv..r * nv + d].copy_from_slice(&nhn[r * d..(r + 1) * d]);
            c[r] = nhp[r];
        }
    }

    /// Number of coordinates.
    pub fn len(&self) -> usize {
        self.c.len()
    }

    /// Whether there are none (an arm of three links alone: d = 0 and one arm).
    pub fn is_empty(&self) -> bool {
        self.c.is_empty()
    }

    /// Column j of Z (A entries).
    fn z_column(&self, j: usize) -> &[D] {
        let a = self.z0.len();
        &self.z[j * a..(j + 1) * a]
    }

    /// M + s e_κe_κᵀ with s = tr(M)/len: regular, and equal to M on the coordinates that move
    /// the robot. Minimizing with it in place of M picks, among the minimizers of KE, κ = 0 where
    /// the constraints allow: the minimum-norm ζ̇.
    pub fn regularized(&self) -> Vec<D> {
        let mut out = Vec::new();
        self.regularized_into(&mut out);
        out
    }

    /// [`Coordinates::regularized`] into `out`, reusing its storage.
    fn regularized_into(&self, out: &mut Vec<D>) {
        let nv = self.len();
        out.clone_from(&self.m);
        if let Some(k) = self.kernel {
            let trace: f64 = (0..nv).map(|r| self.m[r * nv + r].val()).sum();
            out[k * nv + k] += D::c(if trace > 0.0 { trace / nv as f64 } else { 1.0 });
        }
    }

    /// The unconstrained minimizer: (M + s e_κe_κᵀ) v = −c.
    pub fn minimizer(&self) -> Vec<D> {
        let mut ws = Workspace::empty();
        self.minimizer_into(&mut ws.reg, &mut ws.scratch.lu, &mut ws.v);
        ws.v
    }

    /// [`Coordinates::minimizer`] into `v`, with the regularized M and its factors in `reg` and
    /// `lu` (their storage reused).
    fn minimizer_into(&self, reg: &mut Vec<D>, lu: &mut Lu<D>, v: &mut Vec<D>) {
        let nv = self.len();
        v.clear();
        v.extend(self.c.iter().map(|&x| -x));
        self.regularized_into(reg);
        if nv > 0 && lu.refactor(reg, nv) {
            lu.solve_in_place(v);
        } else {
            v.iter_mut().for_each(|x| *x = D::c(0.0));
        }
    }

    /// θ̇ and ζ̇ at v.
    pub fn write(&self, v: &[D], zeta: &mut Vec<D>, dq: &mut Vec<D>) {
        affine_into(&self.b, &self.g, v, dq);
        affine_into(&self.z0, &self.z, v, zeta);
    }
}

/// out = base + Σ_j cols[j] v_j, the columns stored one after the other.
fn affine_into<D: Scalar>(base: &[D], cols: &[D], v: &[D], out: &mut Vec<D>) {
    out.clear();
    out.extend_from_slice(base);
    if base.is_empty() {
        return;
    }
    for (col, &x) in cols.chunks_exact(base.len()).zip(v) {
        for (o, &c) in out.iter_mut().zip(col) {
            *o += c * x;
        }
    }
}

/// The unit vector K ⟂ range(W) for W of A × (A − 1): the generalized cross product of W's
/// columns, K_i = (−1)^i det(W without row i), normalized (zero where W loses rank).
/// `minor` and `lu` are storage for the minors and their factors.
fn kernel_vector_into<D: Scalar>(
    w: &[D],
    a: usize,
    d: usize,
    k: &mut [D],
    minor: &mut Vec<D>,
    lu: &mut Lu<D>,
) {
    debug_assert_eq!(d + 1, a);
    debug_assert_eq!(k.len(), a);
    let zero = D::c(0.0);
    for (i, ki) in k.iter_mut().enumerate() {
        let det = match d {
            0 => D::c(1.0),
            // the 1 × 1 minor is its entry (the LU's determinant 1·w, bit for bit)
            1 => {
                let x = w[1 - i];
                if x.val() == 0.0 || !x.val().is_finite() { zero } else { x }
            }
            _ => {
                minor.clear();
                for r in (0..a).filter(|&r| r != i) {
                    minor.extend_from_slice(&w[r * d..(r + 1) * d]);
                }
                if lu.refactor(minor, d) { lu.det() } else { zero }
            }
        };
        *ki = if i % 2 == 0 { det } else { -det };
    }
    let norm2 = k.iter().fold(zero, |s, &x| s + x * x);
    if norm2.val() > 0.0 {
        let inv = norm2.sqrt().recip();
        k.iter_mut().for_each(|x| *x *= inv);
    }
}

/// P_W x = W (WᵀW)⁻¹ Wᵀ x for W of a × d (row-major, d < a): 0 for d = 0, x itself where WᵀW
/// is exactly singular (as the kernel vector is zero where W loses rank).
fn project_onto_range<D: Scalar>(w: &[D], x: &[D], a: usize, d: usize) -> Vec<D> {
    let zero = D::c(0.0);
    if d == 0 {
        return vec![zero; a];
    }
    let col_dot =
        |c: usize, v: &dyn Fn(usize) -> D| (0..a).fold(zero, |s, k| s + w[k * d + c] * v(k));
    let mut gram = Vec::with_capacity(d * d);
    for r in 0..d {
        gram.extend((0..d).map(|c| col_dot(c, &|k| w[k * d + r])));
    }
    let mut y: Vec<D> = (0..d).map(|c| col_dot(c, &|k| x[k])).collect();
    match Lu::new(gram, d) {
        Some(lu) => {
            lu.solve_in_place(&mut y);
            (0..a).map(|k| (0..d).fold(zero, |s, c| s + w[k * d + c] * y[c])).collect()
        }
        None => x.to_vec(),
    }
}

/// What a law evaluates at each configuration, kept from one evaluation to the next so that an
/// integration stage or a sample does not allocate: the coordinates, the regularized M and the
/// minimizer, and the scratch that forming them needs.
struct Workspace<D> {
    coords: Coordinates<D>,
    scratch: Scratch<D>,
    reg: Vec<D>,
    v: Vec<D>,
}

/// The inner products' storage, a minor of W (the kernel vector's cofactors), and an LU (of a
/// minor, then of the regularized M).
struct Scratch<D> {
    inner: Inner<D>,
    minor: Vec<D>,
    lu: Lu<D>,
}

/// NᵀHN and NᵀHθ_p, and the storage for forming them.
struct Inner<D> {
    nhn: Vec<D>,
    nhp: Vec<D>,
    storage: InertiaScratch<D>,
}

impl<D: Scalar> Workspace<D> {
    fn empty() -> Workspace<D> {
        let inner = Inner { nhn: Vec::new(), nhp: Vec::new(), storage: InertiaScratch::default() };
        let scratch = Scratch { inner, minor: Vec::new(), lu: Lu::empty() };
        Workspace { coords: Coordinates::empty(), scratch, reg: Vec::new(), v: Vec::new() }
    }
}

thread_local! {
    /// Each thread's workspaces, at most one per scalar type (an integration's f64, its samples'
    /// dual numbers, the optimal planner's derivatives): the law is shared by the threads that
    /// integrate and sample, so its storage lives with the thread.
    static WORKSPACES: RefCell<Vec<Box<dyn Any>>> = const { RefCell::new(Vec::new()) };
}

/// Runs `f` on this thread's workspace for the scalar `D` (a fresh one the first time).
fn with_workspace<D: Scalar, R>(f: impl FnOnce(&mut Workspace<D>) -> R) -> R {
    let kept = WORKSPACES.with(|all| {
        let mut all = all.borrow_mut();
        let i = all.iter().position(|w| w.is::<Workspace<D>>())?;
        all.swap_remove(i).downcast::<Workspace<D>>().ok()
    });
    let mut ws = kept.unwrap_or_else(|| Box::new(Workspace::empty()));
    let out = f(&mut ws);
    WORKSPACES.with(|all| all.borrow_mut().push(ws));
    out
}

/// The inverse of a k × k matrix (row-major), zero where it is exactly singular.
fn inverse<D: Scalar>(m: &[D], k: usize) -> Vec<D> {
    let zero = D::c(0.0);
    let mut inv = vec![zero; k * k];
    if let Some(lu) = Lu::new(m.to_vec(), k) {
        for c in 0..k {
            let mut e = vec![zero; k];
            e[c] = D::c(1.0);
            lu.solve_in_place(&mut e);
            for r in 0..k {
                inv[r * k + c] = e[r];
            }
        }
    }
    inv
}

/// The unbounded law: the motion of least KE, the minimum-norm ζ̇ reported.
pub struct LocalMin;

impl ZetaLaw for LocalMin {
    fn feedback<D: Scalar>(
        &self,
        problem: &Problem,
        part: &Partition<D>,
        _: D,
        zeta: &mut Vec<D>,
        dq: &mut Vec<D>,
    ) -> std::result::Result<(), PartitionFailure> {
        with_workspace(|ws: &mut Workspace<D>| {
            let Workspace { coords, scratch, reg, v } = ws;
            coords.refill(problem.robot, part, scratch);
            coords.minimizer_into(reg, &mut scratch.lu, v);
            coords.write(v, zeta, dq);
        });
        Ok(())
    }

    fn needs_zeta_law(&self) -> bool {
        false
    }
}

/// The bounded law: the instantaneous QP with `zeta_bound` and/or `joint_rate_limit`.
pub struct LocalBounded {
    pub zeta_bound: Option<f64>,
    pub joint_rate_limit: Option<f64>,
}

/// One linear constraint row·v ≤ rhs, generic in the scalar.
struct Row<D> {
    coef: Vec<D>,
    rhs: D,
}

impl LocalBounded {
    fn rows<D: Scalar>(&self, coords: &Coordinates<D>) -> Vec<Row<D>> {
        let mut rows = Vec::new();
        // sign·(base_i + Σ_j cols[j]_i v_j) ≤ limit
        let mut push = |base: &[D], cols: &[D], limit: f64| {
            for i in 0..base.len() {
                for sign in [1.0, -1.0] {
                    let coef = cols[i..].iter().step_by(base.len()).map(|&x| x * sign).collect();
                    rows.push(Row { coef, rhs: D::c(limit) - base[i] * sign });
                }
            }
        };
        if let Some(b) = self.zeta_bound {
            push(&coords.z0, &coords.z, b);
        }
        if let Some(l) = self.joint_rate_limit {
            push(&coords.b, &coords.g, l);
        }
        rows
    }

    /// The QP's solution on the real parts, shifted along κ to the minimum-norm ζ̇ the bounds
    /// allow, and whether a ζ̇ bound stopped that shift. None when no v meets the bounds.
    fn solve_values<D: Scalar>(
        &self,
        coords: &Coordinates<D>,
        rows: &[Row<D>],
    ) -> Option<(Vec<f64>, bool)> {
        let nv = coords.len();
        let mut qp = Qp { n: nv, q: coords.c.iter().map(|x| x.val()).collect(), ..Qp::default() };
        for r in 0..nv {
            for k in r..nv {
                qp.p.push(r, k, coords.m[r * nv + k].val());
            }
        }
        for (j, row) in rows.iter().enumerate() {
            for (k, v) in row.coef.iter().enumerate() {
                qp.a_in.push(j, k, v.val());
            }
            qp.b_in.push(row.rhs.val());
        }
        let sol = qp.solve();
        if !matches!(sol.status, QpStatus::Solved | QpStatus::AlmostSolved) {
            return None;
        }
        let mut v = sol.x;
        let Some(kappa) = coords.kernel else { return Some((v, false)) };
        // the minimum-norm ζ̇ along κ (the zeta rows are the only ones κ moves)
        let along = v[kappa];
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        if let Some(b) = self.zeta_bound {
            let a = coords.z0.len();
            for (k, dk) in coords.z_column(kappa).iter().map(|x| x.val()).enumerate() {
                if dk.abs() > 1e-14 {
                    let zk = coords.z0[k].val()
                        + coords.z[k..]
                            .iter()
                            .step_by(a)
                            .zip(&v)
                            .map(|(col, x)| col.val() * x)
                            .sum::<f64>();
                    let (p, q) = ((-b - zk) / dk, (b - zk) / dk);
                    lo = lo.max(p.min(q));
                    hi = hi.min(p.max(q));
                }
            }
        }
        let alpha = if lo <= hi { (-along).clamp(lo, hi) } else { 0.0 };
        v[kappa] += alpha;
        Some((v, alpha != -along))
    }
}

impl ZetaLaw for LocalBounded {
    fn feedback<D: Scalar>(
        &self,
        problem: &Problem,
        part: &Partition<D>,
        _: D,
        zeta: &mut Vec<D>,
        dq: &mut Vec<D>,
    ) -> std::result::Result<(), PartitionFailure> {
        with_workspace(|ws: &mut Workspace<D>| {
            ws.coords.refill(problem.robot, part, &mut ws.scratch);
            let v = self.exact(&ws.coords);
            ws.coords.write(&v, zeta, dq);
        });
        Ok(())
    }

    fn needs_zeta_law(&self) -> bool {
        false
    }
}

impl LocalBounded {
    /// The bounded minimizer in the scalar `D`.
    fn exact<D: Scalar>(&self, coords: &Coordinates<D>) -> Vec<D> {
        let nv = coords.len();
        if nv == 0 {
            return Vec::new();
        }
        let rows = self.rows(coords);
        // no v meets the bounds here: take the unbounded minimizer; the written plan's bound
        // check then reports limit_violated
        let Some((z, clamped)) = self.solve_values(coords, &rows) else {
            return coords.minimizer();
        };
        // the same point from the KKT system of its active set, in D
        let active: Vec<&Row<D>> = rows
            .iter()
            .filter(|row| {
                let lhs: f64 = row.coef.iter().zip(&z).map(|(c, x)| c.val() * x).sum();
                let rhs = row.rhs.val();
                (lhs - rhs).abs() <= 1e-7 * (1.0 + rhs.abs())
            })
            .collect();
        let m = nv + active.len();
        // when a ζ̇ bound stopped the minimum-norm shift it pins κ, and the regularization would
        // no longer be neutral
        let reg = if clamped { coords.m.clone() } else { coords.regularized() };
        let mut kkt = vec![D::c(0.0); m * m];
        let mut rhs = vec![D::c(0.0); m];
        for r in 0..nv {
            for k in 0..nv {
                kkt[r * m + k] = reg[r * nv + k];
            }
            rhs[r] = -coords.c[r];
        }
        for (j, row) in active.iter().enumerate() {
            for k in 0..nv {
                kkt[(nv + j) * m + k] = row.coef[k];
                kkt[k * m + nv + j] = row.coef[k];
            }
            rhs[nv + j] = row.rhs;
        }
        let fallback = || z.iter().map(|&v| D::c(v)).collect();
        let Some(lu) = Lu::new(kkt, m) else { return fallback() };
        let x = lu.solve(&rhs);
        let exact: Vec<D> = x[..nv].to_vec();
        // trust the KKT point where it is feasible and reproduces the QP's (a degenerate or
        // misidentified active set makes it differ); otherwise keep the QP's values
        let feasible = rows.iter().all(|row| {
            let lhs = row.coef.iter().zip(&exact).fold(0.0, |s, (c, x)| s + c.val() * x.val());
            lhs <= row.rhs.val() + 1e-10 * (1.0 + row.rhs.val().abs())
        });
        let close =
            exact.iter().zip(&z).all(|(e, q)| (e.val() - q).abs() <= 1e-6 * (1.0 + q.abs()));
        if feasible && close { exact } else { fallback() }
    }
}

impl Local {
    fn run<L: ZetaLaw>(
        &self,
        problem: &Problem,
        law: &L,
        options: &PlanOptions,
    ) -> Result<PlanOutput> {
        let start = Instant::now();
        let written = Written::plan(problem, law, &*options.sinks)?;
        let seconds = start.elapsed().as_secs_f64();
        let ke = Objective::KeIntegral;
        let summary = written.figures.summary(problem, self.kind(), Status::Ok, ke, 0, seconds);
        Ok(PlanOutput::new(problem, written, summary))
    }
}

impl Planner for Local {
    fn kind(&self) -> PlannerKind {
        PlannerKind::Local
    }

    fn plan(&self, problem: &Problem, options: &PlanOptions) -> Result<PlanOutput> {
        let opt = &problem.scenario.optimal;
        if opt.zeta_bound.is_some() || opt.joint_rate_limit.is_some() {
            self.run(
                problem,
                &LocalBounded {
                    zeta_bound: opt.zeta_bound,
                    joint_rate_limit: opt.joint_rate_limit,
                },
                options,
            )
        } else {
            self.run(problem, &LocalMin, options)
        }
    }
}

#[cfg(test)]
mod tests {
    use num_dual::Dual64;

    use super::*;
    use crate::model::RobotModel;

    fn bits<D: Scalar>(v: &[D]) -> Vec<u64> {
        v.iter().map(|x| x.val().to_bits()).collect()
    }

    fn same<D: Scalar>(a: &Coordinates<D>, b: &Coordinates<D>, what: &str) {
        assert_eq!(a.kernel, b.kernel, "{what}");
        for (x, y, part) in [
            (&a.b, &b.b, "b"),
            (&a.g, &b.g, "G"),
            (&a.z0, &b.z0, "z0"),
            (&a.z, &b.z, "Z"),
            (&a.m, &b.m, "M"),
            (&a.c, &b.c, "c"),
        ] {
            assert_eq!(bits(x), bits(y), "{what}: {part}");
        }
    }

    /// One thread's workspace refilled for robots of every shape in turn (d = 0, 1, 2 and 5
    /// with a kernel vector, d = A on a reference basis), in f64 and in dual numbers, gives
    /// bit for bit the coordinates and minimizer of a fresh evaluation; so does the law itself.
    #[test]
    fn a_refilled_workspace_equals_a_fresh_evaluation_whatever_came_before() {
        let mut problems = Vec::new();
        let mut scenarios = Vec::new();
        for file in ["paper", "one_arm", "four_links", "three_arms", "spatial_dual_arm", "paper"] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scenarios")
                .join(format!("{file}.toml"));
            scenarios.push((file, crate::scenario::load(&path, &[]).expect("scenario")));
        }
        for (file, sc) in &scenarios {
            let problem = Problem::new(sc);
            let basis = crate::plan::optimal::with_control(&problem);
            problems.push((*file, problem));
            problems.push((*file, basis));
        }
        let mut ws = Workspace::<f64>::empty();
        let mut ws_d = Workspace::<Dual64>::empty();
        let mut kinds = Vec::new();
        for (file, problem) in &problems {
            let theta: Vec<f64> = problem.scenario.initial.joint_angles.clone();
            let dq: Vec<f64> = (0..theta.len()).map(|i| 0.01 * (i as f64 - 1.5)).collect();
            let part = problem.partition(&theta, 3.0).expect("regular start");
            let fresh = Coordinates::new(problem.robot, &part);
            ws.coords.refill(problem.robot, &part, &mut ws.scratch);
            same(&ws.coords, &fresh, file);
            ws.coords.minimizer_into(&mut ws.reg, &mut ws.scratch.lu, &mut ws.v);
            assert_eq!(bits(&ws.v), bits(&fresh.minimizer()), "{file}: minimizer");
            kinds.push((part.control(), part.nullity(), part.zeta_len(), problem.robot.n_joints()));

            let theta_d: Vec<Dual64> =
                theta.iter().zip(&dq).map(|(&q, &v)| Dual64::new(q, v)).collect();
            let part_d = problem.partition(&theta_d, Dual64::new(3.0, 1.0)).expect("regular");
            let fresh_d = Coordinates::new(problem.robot, &part_d);
            ws_d.coords.refill(problem.robot, &part_d, &mut ws_d.scratch);
            same(&ws_d.coords, &fresh_d, file);
            let eps = |v: &[Dual64]| v.iter().map(|x| x.eps.to_bits()).collect::<Vec<_>>();
            assert_eq!(eps(&ws_d.coords.m), eps(&fresh_d.m), "{file}: M's dual parts");

            // the law through this thread's workspace against a fresh evaluation
            let (mut zeta, mut rates) = (Vec::new(), Vec::new());
            LocalMin.feedback(problem, &part, 3.0, &mut zeta, &mut rates).expect("law");
            let (mut zeta_f, mut rates_f) = (Vec::new(), Vec::new());
            fresh.write(&fresh.minimizer(), &mut zeta_f, &mut rates_f);
            assert_eq!((bits(&zeta), bits(&rates)), (bits(&zeta_f), bits(&rates_f)), "{file}");
        }
        // the shapes the list was meant to cover
        use ControlKind::{Basis, Zeta};
        for want in
            [(Zeta, 1, 2, 6), (Zeta, 0, 1, 3), (Basis, 2, 2, 7), (Zeta, 2, 3, 9), (Zeta, 5, 6, 14)]
        {
            assert!(kinds.contains(&want), "{want:?} not in {kinds:?}");
        }
    }
}
