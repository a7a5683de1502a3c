//! Sequential quadratic programming for the transcribed problem ([`Nlp`]).
//!
//! Each iteration linearizes the constraints and solves, with clarabel, the QP subproblem
//! min ½ pᵀBp + ∇fᵀp + ½ρ‖A_eq p + c_eq‖² s.t. c_eq + A_eq p = 0, c_in + A_in p ≤ 0
//! on a [`QpSolver`] whose sparsity pattern is fixed for all iterations. B is the Gauss–Newton
//! matrix JᵣᵀJᵣ (J = ½‖r‖²) on the first iteration of a cold start, and the exact Hessian of the
//! Lagrangian (residual and constraint curvature included, [`Nlp::hessian`]) on every other one.
//! The augmented-Lagrangian term vanishes on the linearized constraints, so it leaves the QP's
//! solution unchanged while making it convex (ρ starts at a tenth of the last ρ that worked; when
//! clarabel rejects the QP, ρ = 1e4 is tried once; when that fails too, the reduced Hessian is
//! indefinite, which no ρ mends, and B is replaced by its block-wise PSD part). The step is globalized by a
//! backtracking (Armijo) line search on the ℓ1 merit φ = f + ν(‖c_eq‖₁ + ‖max(0, c_in)‖₁),
//! ν ≥ 1.5·max|multiplier|, with a second-order correction of the full step and a feasibility
//! restoration (the states re-simulated under the trial control, [`Nlp::project`]). When a
//! linearization is infeasible the iteration switches to the elastic QP (nonnegative slacks v
//! on every inequality, ρ Σ v added to the model, ρ = the merit weight): its step decreases
//! the ℓ1 infeasibility. If the elastic problem becomes stationary while a constraint is still
//! violated, the bounds cannot all be met: status `infeasible`, naming the worst constraint.
//!
//! **Termination** on the unscaled KKT residuals at the iterate, with multipliers y (defects) and
//! z ≥ 0 (inequalities) from the last QP:
//! stationarity ‖∇f + A_eqᵀy + A_inᵀz‖∞ ≤ tol, primal max(‖c_eq‖∞, ‖max(0, c_in)‖∞) ≤ tol,
//! complementarity max_i |z_i c_in,i| ≤ tol (tol = `optimal.tolerance`, default 1e-8).

use super::transcription::{Linearization, Nlp, Values};
use crate::qp::{QpSolver, QpStatus, QpStructure};

/// How often the elastic weight is raised tenfold when the ℓ1 violation stalls at it before the
/// bounds are declared infeasible.
const ELASTIC_RAISES: usize = 2;

/// How the SQP ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SqpStatus {
    Converged,
    MaxIterations,
    Infeasible,
    NumericalError,
}

impl SqpStatus {
    /// The summary.csv status word.
    pub fn word(self) -> &'static str {
        match self {
            SqpStatus::Converged => "converged",
            SqpStatus::MaxIterations => "max_iterations",
            SqpStatus::Infeasible => "infeasible",
            SqpStatus::NumericalError => "numerical_error",
        }
    }
}

/// The unscaled KKT residuals at an iterate.
#[derive(Debug, Clone, Copy, Default)]
pub struct Kkt {
    pub stationarity: f64,
    pub primal: f64,
    pub complementarity: f64,
}

impl Kkt {
    pub fn max(&self) -> f64 {
        self.stationarity.max(self.primal).max(self.complementarity)
    }
}

/// One row of the iteration table.
#[derive(Debug, Clone, Copy)]
pub struct IterInfo {
    pub iter: usize,
    /// the last step re-simulated the states (feasibility restoration)
    pub restored: bool,
    /// the last step took a second-order correction
    pub corrected: bool,
    pub objective: f64,
    pub kkt: Kkt,
    /// step length α of the last step (0 before the first)
    pub step: f64,
    pub merit: f64,
    pub elastic: bool,
    pub qp_iterations: u32,
}

/// The SQP settings.
#[derive(Debug, Clone, Copy)]
pub struct SqpSettings {
    pub max_iterations: usize,
    pub tolerance: f64,
}

/// Where the SQP's wall time went (seconds) and how many QPs it solved.
#[derive(Debug, Clone, Copy, Default)]
pub struct SqpTimings {
    /// values, derivatives and QP Hessians ([`Nlp::linearize`])
    pub linearize: f64,
    /// clarabel solves (subproblems, retries, second-order corrections)
    pub qp: f64,
    /// line-search trial points and restorations
    pub search: f64,
    pub qp_solves: usize,
    /// restorations tried (re-simulations of the states)
    pub projections: usize,
    /// the written plan prepared beside the last linearization ([`Nlp::anticipate`]); it
    /// overlaps `linearize`, so the parts add up to more than the SQP's wall time
    pub anticipated: f64,
}

/// The result: the last iterate (always returned), its status and figures.
#[derive(Debug, Clone)]
pub struct SqpResult {
    pub timings: SqpTimings,
    pub x: Vec<f64>,
    /// the multipliers of the last QP (equalities, inequalities), for a warm start
    pub y: Vec<f64>,
    pub z: Vec<f64>,
    pub status: SqpStatus,
    pub iterations: usize,
    pub kkt: Kkt,
    pub values: Values,
    /// why the solve did not converge, for the user
    pub reason: Option<String>,
}

fn violation(v: &Values) -> f64 {
    v.c_eq.iter().map(|c| c.abs()).sum::<f64>() + v.c_in.iter().map(|c| c.max(0.0)).sum::<f64>()
}

fn primal(v: &Values) -> f64 {
    v.c_eq.iter().fold(0.0f64, |m, c| m.max(c.abs())).max(v.c_in.iter().fold(0.0f64, |m, c| m.max(*c)))
}

/// y ↦ Aᵀy for a matrix listed as (rows, cols, vals).
fn add_transpose_times(out: &mut [f64], rows: &[usize], cols: &[usize], vals: &[f64], y: &[f64]) {
    for ((&r, &c), &v) in rows.iter().zip(cols).zip(vals) {
        out[c] += v * y[r];
    }
}

fn kkt(s: &QpStructure, lin: &Linearization, y: &[f64], z: &[f64]) -> Kkt {
    let mut g = lin.grad.clone();
    add_transpose_times(&mut g, &s.eq_rows, &s.eq_cols, &lin.a_eq, y);
    add_transpose_times(&mut g, &s.in_rows, &s.in_cols, &lin.a_in, z);
    let stationarity = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let complementarity = lin.values.c_in.iter().zip(z).fold(0.0f64, |m, (c, z)| m.max((c * z).abs()));
    Kkt { stationarity, primal: primal(&lin.values), complementarity }
}

/// Whether pᵀPp ≥ 0 (to round-off) for the symmetric P listed by its upper triangle
/// (`s.p_rows`, `s.p_cols`, `vals`): the QP model does not curve downwards along p.
fn convex_along(s: &QpStructure, vals: &[f64], p: &[f64]) -> bool {
    let (mut sum, mut scale) = (0.0, 0.0);
    for ((&r, &c), &v) in s.p_rows.iter().zip(&s.p_cols).zip(vals) {
        let term = if r == c { v * p[r] * p[r] } else { 2.0 * v * p[r] * p[c] };
        sum += term;
        scale += term.abs();
    }
    sum >= -1e-12 * scale
}

/// The elastic QP's structure: the inequality rows get slacks v ≥ 0 (rows −v ≤ 0 appended).
fn elastic_structure(s: &QpStructure) -> QpStructure {
    let mut e = s.clone();
    let n = s.n;
    e.n = n + s.m_in;
    for r in 0..s.m_in {
        e.in_rows.push(r);
        e.in_cols.push(n + r);
    }
    for r in 0..s.m_in {
        e.in_rows.push(s.m_in + r);
        e.in_cols.push(n + r);
    }
    e.m_in = 2 * s.m_in;
    e
}

/// The augmented-Lagrangian term ½ρ‖A_eq p + c‖² of the QP objective: its Hessian ρA_eqᵀA_eq,
/// listed as extra upper-triangle entries of P, one per distinct pair of columns that share a row
/// (rows repeat the same pairs: each of a collocation point's n defect rows holds the same θ and
/// control columns, so listing every row's pairs would list most entries n times over).
///
/// Both the pattern and the values are formed column by column (the sparse product AᵀA with a
/// dense marker per column), so nothing is stored per (row, pair) term.
struct Augment {
    /// per equality row: its distinct columns, stored row after row (merged A_eq in CSR)
    cols: Vec<usize>,
    /// start of each row's columns in `cols` (length m_eq + 1)
    start: Vec<usize>,
    /// per listed A_eq entry: its slot in `cols` (repeated entries of a row share a slot)
    slot: Vec<usize>,
    /// per column: the slots of `cols` that hold it, in row order (merged A_eq in CSC)
    col_start: Vec<usize>,
    col_slots: Vec<usize>,
    /// the row of each slot
    slot_row: Vec<usize>,
    /// each row's slots sorted by column (same layout as `cols`), their columns, and each
    /// slot's position in its sorted row: the columns lo ≤ hi of a row are a prefix
    sorted: Vec<usize>,
    sorted_cols: Vec<usize>,
    rank: Vec<usize>,
    /// the distinct pairs (row ≤ col of P), column after column; `pair_start[c]` is the first
    /// pair of column c
    pair_rows: Vec<usize>,
    pair_cols: Vec<usize>,
    pair_start: Vec<usize>,
    /// number of listed pairs (the length of `values`)
    pairs: usize,
}

impl Augment {
    fn new(s: &QpStructure) -> Augment {
        let (m, n) = (s.m_eq, s.n);
        // the listed entries row by row (counting sort, stable)
        let mut count = vec![0usize; m + 1];
        for &r in &s.eq_rows {
            count[r + 1] += 1;
        }
        for r in 0..m {
            count[r + 1] += count[r];
        }
        let mut by_row = vec![0usize; s.eq_rows.len()];
        let mut next = count.clone();
        for (e, &r) in s.eq_rows.iter().enumerate() {
            by_row[next[r]] = e;
            next[r] += 1;
        }
        // each row's distinct columns in order of first appearance; `mark[c]` = 1 + the slot of
        // column c in the row being read (valid while `owner[c]` is that row)
        let mut owner = vec![usize::MAX; n];
        let mut mark = vec![0usize; n];
        let mut start = Vec::with_capacity(m + 1);
        let mut cols = Vec::with_capacity(s.eq_rows.len());
        let mut slot_row = Vec::with_capacity(s.eq_rows.len());
        let mut slot = vec![0usize; s.eq_rows.len()];
        for r in 0..m {
            start.push(cols.len());
            for &e in &by_row[count[r]..count[r + 1]] {
                let c = s.eq_cols[e];
                if owner[c] != r {
                    owner[c] = r;
                    mark[c] = cols.len();
                    cols.push(c);
                    slot_row.push(r);
                }
                slot[e] = mark[c];
            }
        }
        start.push(cols.len());
        let mut sorted: Vec<usize> = (0..cols.len()).collect();
        let mut rank = vec![0usize; cols.len()];
        for r in 0..m {
            let row = &mut sorted[start[r]..start[r + 1]];
            row.sort_unstable_by_key(|&k| cols[k]);
            for (q, &k) in row.iter().enumerate() {
                rank[k] = q;
            }
        }
        let sorted_cols: Vec<usize> = sorted.iter().map(|&k| cols[k]).collect();
        // the slots column by column, in row order
        let mut col_start = vec![0usize; n + 1];
        for &c in &cols {
            col_start[c + 1] += 1;
        }
        for c in 0..n {
            col_start[c + 1] += col_start[c];
        }
        let mut col_slots = vec![0usize; cols.len()];
        let mut next = col_start.clone();
        for (k, &c) in cols.iter().enumerate() {
            col_slots[next[c]] = k;
            next[c] += 1;
        }
        // the pairs (lo ≤ hi) of each column hi: every column lo that shares a row with it
        let mut seen = vec![usize::MAX; n];
        let (mut pair_rows, mut pair_cols) = (Vec::new(), Vec::new());
        let mut pair_start = Vec::with_capacity(n + 1);
        for hi in 0..n {
            pair_start.push(pair_rows.len());
            for &k in &col_slots[col_start[hi]..col_start[hi + 1]] {
                let r = slot_row[k];
                for &lo in &sorted_cols[start[r]..start[r] + rank[k] + 1] {
                    if seen[lo] != hi {
                        seen[lo] = hi;
                        pair_rows.push(lo);
                        pair_cols.push(hi);
                    }
                }
            }
        }
        pair_start.push(pair_rows.len());
        let pairs = pair_rows.len();
        Augment { cols, start, slot, col_start, col_slots, slot_row, sorted, sorted_cols, rank, pair_rows, pair_cols, pair_start, pairs }
    }

    /// Appends the pattern of A_eqᵀA_eq to P's.
    fn extend(&self, s: &mut QpStructure) {
        s.p_rows.extend_from_slice(&self.pair_rows);
        s.p_cols.extend_from_slice(&self.pair_cols);
    }

    /// Appends ρ A_eqᵀA_eq values, in the order of `extend`, to `out`. Each pair's sum runs over
    /// its rows in increasing order, each term ρ·a·b with a the entry that comes first in its row.
    fn append_values(&self, a_eq: &[f64], rho: f64, out: &mut Vec<f64>) {
        let mut merged = vec![0.0; self.cols.len()];
        for (&k, &v) in self.slot.iter().zip(a_eq) {
            merged[k] += v;
        }
        let base = out.len();
        out.resize(base + self.pairs, 0.0);
        let sums = &mut out[base..];
        // place[lo]: the index in `sums` of pair (lo, hi) for the column hi being formed
        let n = self.col_start.len() - 1;
        let mut place = vec![0usize; n];
        for hi in 0..n {
            let pairs = self.pair_start[hi]..self.pair_start[hi + 1];
            for k in pairs.clone() {
                place[self.pair_rows[k]] = k;
            }
            for &kh in &self.col_slots[self.col_start[hi]..self.col_start[hi + 1]] {
                let lows = self.start[self.slot_row[kh]]..self.start[self.slot_row[kh]] + self.rank[kh] + 1;
                let vh = merged[kh];
                for (&kl, &lo) in self.sorted[lows.clone()].iter().zip(&self.sorted_cols[lows]) {
                    let vl = merged[kl];
                    let (a, b) = if kl <= kh { (vl, vh) } else { (vh, vl) };
                    sums[place[lo]] += rho * a * b;
                }
            }
        }
    }
}

/// The work of an SQP solve that depends only on the problem's structure: the
/// augmented-Lagrangian pattern and the QP solver's patterns. (The KKT ordering and symbolic
/// factorization, [`QpSolver::prepare`], the longest part, is left to [`solve`], which does it
/// beside the first linearization.)
pub struct Prepared {
    /// the structure it was prepared for
    structure: QpStructure,
    /// the same with the augmented-Lagrangian pairs in P
    augmented: QpStructure,
    aug: Augment,
    qp: QpSolver,
}

impl Prepared {
    pub fn new(s: &QpStructure) -> Prepared {
        let aug = Augment::new(s);
        let mut augmented = s.clone();
        aug.extend(&mut augmented);
        let qp = QpSolver::new(&augmented);
        Prepared { structure: s.clone(), augmented, aug, qp }
    }

    /// Whether it was prepared for the structure `s`.
    pub fn matches(&self, s: &QpStructure) -> bool {
        self.structure == *s
    }
}

/// f's result and the seconds it took.
fn timed_alone<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t0 = std::time::Instant::now();
    let r = f();
    (r, t0.elapsed().as_secs_f64())
}

/// The smallest and largest weight ρ of the augmented-Lagrangian term.
const RHO_MIN: f64 = 1e-2;
const RHO_MAX: f64 = 1e4;

/// The largest component (rad, rad/s) an exact-Hessian step may have before the convex model's
/// step replaces it.
const STEP_CAP: f64 = 5.0;

/// Runs the SQP from x0. `report` sees every iteration.
///
/// The QP Hessian is the Gauss–Newton matrix JᵣᵀJᵣ at the first iteration; afterwards it is the
/// exact Hessian of the Lagrangian (Gauss–Newton part plus residual and constraint curvature),
/// made convex by the augmented-Lagrangian term ½ρ‖A_eq p + c_eq‖², which vanishes on the
/// linearized constraints, so the QP's solution and multipliers are those of the exact-Hessian
/// QP (ρ = a tenth of the last working ρ, then once 1e4, while clarabel rejects the QP or returns a
/// step along which the model curves downwards, a sign that it was nonconvex). When neither works, the
/// block-wise convexified Hessian (negative eigenvalues clipped) is used.
/// `warm` gives starting multipliers (y, z) from an earlier solve of a problem of the same
/// structure; without them the first QP uses the Gauss–Newton Hessian.
///
/// `prepared` is the structure-only work of [`Prepared::new`] done ahead (for example beside
/// the initial guess); when it is None or was prepared for another structure, it is done here.
/// The QP ordering is done beside the first linearization.
pub fn solve<N: Nlp + Sync>(
    nlp: &N,
    x0: Vec<f64>,
    warm: Option<(Vec<f64>, Vec<f64>)>,
    settings: SqpSettings,
    prepared: Option<Prepared>,
    mut report: impl FnMut(&IterInfo),
) -> SqpResult {
    let s0 = nlp.structure();
    let prepared = prepared.filter(|p| p.matches(s0));
    let Prepared { aug, qp: ready, augmented: s, .. } = prepared.unwrap_or_else(|| Prepared::new(s0));
    let mut rho = 1.0f64;
    let mut elastic_qp: Option<QpSolver> = None;
    let mut x = x0;
    let (mut y, mut z) = match warm {
        Some((y, z)) if y.len() == s.m_eq && z.len() == s.m_in => (y, z),
        _ => (vec![0.0; s.m_eq], vec![0.0; s.m_in]),
    };
    let warm_started = y.iter().chain(&z).any(|v| *v != 0.0);
    let mut nu = 1.0f64;
    let tol = settings.tolerance;
    let tm = std::cell::Cell::new(SqpTimings::default());
    macro_rules! timed {
        ($field:ident, $e:expr) => {{
            let t0 = std::time::Instant::now();
            let r = $e;
            let mut c = tm.get();
            c.$field += t0.elapsed().as_secs_f64();
            if stringify!($field) == "qp" {
                c.qp_solves += 1;
            }
            if stringify!($e).contains("project") {
                c.projections += 1;
            }
            tm.set(c);
            r
        }};
    }
    let fail = |x: Vec<f64>, values: Values, status, iterations, kkt, reason: &str| SqpResult {
        timings: tm.get(),
        y: vec![],
        z: vec![],
        x,
        status,
        iterations,
        kkt,
        values,
        reason: Some(reason.to_string()),
    };
    // the QP's symbolic factorization (an ordering of the KKT matrix, which depends only on its
    // pattern) beside the first linearization
    let (mut qp, first) = rayon::join(
        || {
            let mut q = ready;
            q.prepare();
            q
        },
        || timed_alone(|| nlp.linearize(&x)),
    );
    let (first, t_first) = first;
    let mut c = tm.get();
    c.linearize += t_first;
    tm.set(c);
    let Some(mut lin) = first else {
        let values = Values { f: f64::NAN, ke: f64::NAN, c_eq: vec![], c_in: vec![] };
        return fail(x, values, SqpStatus::NumericalError, 0, Kkt::default(), "the model cannot be evaluated at the initial guess");
    };
    let mut step = 0.0;
    let mut last_restored = false;
    let mut last_corrected = false;
    let mut elastic_stall = 0usize;
    // the elastic weight, fixed once elastic mode starts and raised tenfold (at most
    // ELASTIC_RAISES times) only when the violation stalls at it; raising it at every elastic
    // iteration made the merit and the QP's linear cost explode until clarabel failed
    let mut rho_el: Option<f64> = None;
    let mut elastic_raises = 0usize;
    let mut last_kkt = Kkt { stationarity: f64::INFINITY, primal: primal(&lin.values), complementarity: 0.0 };
    for iter in 0..=settings.max_iterations {
        let k = if iter == 0 { last_kkt } else { kkt(&s, &lin, &y, &z) };
        last_kkt = k;
        let merit = lin.values.f + nu * violation(&lin.values);
        report(&IterInfo { iter, restored: last_restored, corrected: last_corrected, objective: lin.values.f, kkt: k, step, merit, elastic: elastic_qp.is_some(), qp_iterations: 0 });
        if iter > 0 && k.stationarity <= tol && k.primal <= tol && k.complementarity <= tol {
            return SqpResult { timings: tm.get(), x, y, z, status: SqpStatus::Converged, iterations: iter, kkt: k, values: lin.values, reason: None };
        }
        if iter == settings.max_iterations {
            break;
        }
        // QP subproblem
        let b_eq: Vec<f64> = lin.values.c_eq.iter().map(|c| -c).collect();
        let b_in: Vec<f64> = lin.values.c_in.iter().map(|c| -c).collect();
        // the exact Hessian every iteration but the first of a cold start (a frozen or
        // Gauss–Newton Hessian was tried: it needs tens to hundreds of iterations here)
        let exact = iter > 0 || warm_started;
        // the ρ the QP tries first: the last one that worked, relaxed tenfold (exact Hessian),
        // or none (the convex Gauss–Newton model)
        let rho_first = if exact { (rho / 10.0).max(RHO_MIN) } else { 0.0 };
        let aug_values = |rho: f64| {
            let mut v = Vec::with_capacity(aug.pairs);
            aug.append_values(&lin.a_eq, rho, &mut v);
            v
        };
        // ρ_first A_eqᵀA_eq beside the Hessian (it needs the linearization only)
        let aug_first = if exact {
            let ((hessian, seconds), values) =
                rayon::join(|| timed_alone(|| nlp.hessian(&x, &y, &z, false)), || aug_values(rho_first));
            let mut t = tm.get();
            t.linearize += seconds;
            tm.set(t);
            match hessian {
                Some(p) => lin.p = p,
                None => return fail(x, lin.values, SqpStatus::NumericalError, iter, k, "the model's curvature cannot be evaluated"),
            }
            values
        } else {
            // the convex model takes no augmentation (ρ = 0)
            vec![0.0; aug.pairs]
        };
        // the convexified exact Hessian, formed only when a QP needs it (a capped step, or no
        // ρ that makes the exact QP convex: rare, and its eigen-decompositions cost a tenth of
        // the Hessian); should it fail, the Gauss–Newton matrix at x serves (the linearizations
        // after the first leave it out: it is formed here, only then)
        let convex_exact = std::cell::OnceCell::new();
        let convex_b = || -> &Vec<f64> {
            if !exact {
                return &lin.p_convex;
            }
            convex_exact.get_or_init(|| {
                let (c, seconds) = timed_alone(|| nlp.hessian(&x, &y, &z, true));
                let mut t = tm.get();
                t.linearize += seconds;
                tm.set(t);
                c.or_else(|| if lin.p_convex.is_empty() { nlp.linearize(&x).map(|l| l.p_convex) } else { Some(lin.p_convex.clone()) })
                    .unwrap_or_else(|| vec![0.0; lin.p.len()])
            })
        };
        // the QP's P = B + ρA_eqᵀA_eq (B exact or convexified) and q = ∇f + ρA_eqᵀc
        let qp_hessian = |rho: f64, convex: bool| -> Vec<f64> {
            let mut p = Vec::with_capacity(lin.p.len() + aug.pairs);
            p.extend_from_slice(if convex { convex_b() } else { &lin.p });
            if rho == rho_first {
                p.extend_from_slice(&aug_first);
            } else {
                p.extend(aug_values(rho));
            }
            p
        };
        let qp_linear = |rho: f64, c_eq: &[f64]| -> Vec<f64> {
            let mut q = lin.grad.clone();
            for ((&r, &c), &v) in s0.eq_rows.iter().zip(&s0.eq_cols).zip(&lin.a_eq) {
                q[c] += rho * v * c_eq[r];
            }
            q
        };
        // the P of the step taken (hess_mode = (ρ, convex)), kept for the second-order
        // correction and elastic mode, which solve with the same P
        let mut hess_mode = (0.0, true);
        let mut hess_p = None;
        let convex_solve = |qp: &mut QpSolver, r: f64, hess_p: &mut Option<Vec<f64>>| {
            let p = qp_hessian(r, true);
            let q = qp_linear(r, &lin.values.c_eq);
            let sol = timed!(qp, qp.solve(&p, &q, &lin.a_eq, &b_eq, &lin.a_in, &b_in));
            *hess_p = Some(p);
            sol
        };
        let mut sol = if exact {
            // the last ρ that worked, relaxed tenfold, then once the largest: a reduced
            // Hessian that is indefinite on the linearized constraints is beyond any ρ, and
            // every rejected attempt costs clarabel a whole factorization
            let mut found = None;
            let mut infeasible = None;
            for r in [rho_first, RHO_MAX].into_iter().filter(|&r| r == rho_first || rho_first < RHO_MAX) {
                let p = qp_hessian(r, false);
                let q = qp_linear(r, &lin.values.c_eq);
                let sol = timed!(qp, qp.solve(&p, &q, &lin.a_eq, &b_eq, &lin.a_in, &b_in));
                // clarabel does not check convexity: on a nonconvex QP it can return a
                // stationary point that is no minimizer (an uphill step with huge
                // multipliers, which then inflate the merit weight for good). A step along
                // which the model curves downwards reveals that: counted as rejected.
                if matches!(sol.status, QpStatus::Solved | QpStatus::AlmostSolved) && convex_along(&s, &p, &sol.x) {
                    found = Some((r, sol, p));
                    break;
                }
                if sol.status == QpStatus::Infeasible {
                    // the linearized constraints are infeasible whatever P is: elastic mode
                    infeasible = Some(sol);
                    break;
                }
            }
            // a step beyond STEP_CAP means the exact model is barely convex along it (its
            // multipliers explode with it and the merit weight never recovers): take the
            // convex model's step instead
            let capped = |sol: &crate::qp::QpSolution| sol.x.iter().all(|v| v.abs() <= STEP_CAP);
            match (found, infeasible) {
                (Some((r, sol, p)), _) if capped(&sol) => {
                    rho = r;
                    hess_mode = (r, false);
                    hess_p = Some(p);
                    sol
                }
                (Some((r, _, _)), _) => {
                    rho = r;
                    hess_mode = (r, true);
                    convex_solve(&mut qp, r, &mut hess_p)
                }
                (None, Some(sol)) => sol,
                (None, None) => convex_solve(&mut qp, 0.0, &mut hess_p),
            }
        } else {
            convex_solve(&mut qp, 0.0, &mut hess_p)
        };
        let hess_p = hess_p.unwrap_or_else(|| qp_hessian(hess_mode.0, hess_mode.1));
        let mut elastic = false;
        if sol.status == QpStatus::Infeasible {
            // elastic mode: A_in p − v ≤ −c_in, −v ≤ 0, cost + ρ Σ v
            let rho_el = *rho_el.get_or_insert(nu.max(1.0) * 10.0);
            let eqp = elastic_qp.get_or_insert_with(|| QpSolver::new(&elastic_structure(&s)));
            let p_el = &hess_p;
            let mut q = qp_linear(hess_mode.0, &lin.values.c_eq);
            q.extend(std::iter::repeat_n(rho_el, s.m_in));
            let mut ain = lin.a_in.clone();
            ain.extend(std::iter::repeat_n(-1.0, s.m_in));
            ain.extend(std::iter::repeat_n(-1.0, s.m_in));
            let mut bin = b_in.clone();
            bin.extend(std::iter::repeat_n(0.0, s.m_in));
            let mut es_sol = timed!(qp, eqp.solve(p_el, &q, &lin.a_eq, &b_eq, &ain, &bin));
            es_sol.x.truncate(s.n);
            es_sol.z.truncate(s.m_in);
            sol = es_sol;
            elastic = true;
            nu = nu.max(rho_el);
        }
        match sol.status {
            QpStatus::Solved | QpStatus::AlmostSolved => {}
            QpStatus::Infeasible => {
                return fail(x, lin.values, SqpStatus::Infeasible, iter, k, "the linearized constraints are infeasible");
            }
            _ => {
                return fail(x, lin.values, SqpStatus::NumericalError, iter, k, "the QP subproblem could not be solved");
            }
        }
        let p = &sol.x;
        let lam_max = sol.y.iter().chain(&sol.z).fold(0.0f64, |m, v| m.max(v.abs()));
        if !elastic {
            nu = nu.max(1.5 * lam_max);
        }
        // ℓ1 merit line search
        let viol0 = violation(&lin.values);
        let phi0 = lin.values.f + nu * viol0;
        let gp: f64 = lin.grad.iter().zip(p).map(|(g, p)| g * p).sum();
        let dphi = (gp - nu * viol0).min(0.0);
        let mut alpha = 1.0;
        let mut accepted = None;
        let mut restored = false;
        let mut corrected = false;
        // after a restored step the next trials are usually restored too: the restoration (a
        // sequential re-simulation) then runs on one core while the plain trial and its
        // correction run on the other. The decisions are those of trying them in turn.
        let speculate = iter == 0 || last_restored;
        for _ in 0..40 {
            let trial: Vec<f64> = x.iter().zip(p).map(|(x, p)| x + alpha * p).collect();
            let ok = |v: &Values| {
                let phi = v.f + nu * violation(v);
                phi <= phi0 + 1e-4 * alpha * dphi || (phi - phi0).abs() <= 1e-14 * phi0.abs().max(1.0)
            };
            // the plain trial, then (full step only) the second-order correction: the same QP
            // with the constraints' values at the trial point, c(x + p) − A p, which counters
            // the Maratos effect. Returns the accepted point, whether it is the corrected one,
            // and the seconds spent on values and on the QP.
            let plain_then_corrected = |qp: &mut QpSolver| -> (Option<(Vec<f64>, f64)>, bool, f64, f64) {
                let (vt, mut t_search) = timed_alone(|| nlp.values(&trial));
                if let Some(v) = vt.as_ref().filter(|v| ok(v)) {
                    return (Some((trial.clone(), primal(v))), false, t_search, 0.0);
                }
                let mut t_qp = 0.0;
                if alpha == 1.0 && !elastic && let Some(vt) = vt {
                    let mut beq = vt.c_eq.clone();
                    for ((&r, &c), &v) in s.eq_rows.iter().zip(&s.eq_cols).zip(&lin.a_eq) {
                        beq[r] -= v * p[c];
                    }
                    let mut bin = vt.c_in.clone();
                    for ((&r, &c), &v) in s.in_rows.iter().zip(&s.in_cols).zip(&lin.a_in) {
                        bin[r] -= v * p[c];
                    }
                    beq.iter_mut().for_each(|v| *v = -*v);
                    bin.iter_mut().for_each(|v| *v = -*v);
                    let c_hat: Vec<f64> = beq.iter().map(|v| -v).collect();
                    let qq = qp_linear(hess_mode.0, &c_hat);
                    // the step's QP (P = hess_p, A) was the last one `qp` solved
                    let soc;
                    (soc, t_qp) = timed_alone(|| qp.resolve(&qq, &beq, &bin));
                    if matches!(soc.status, QpStatus::Solved | QpStatus::AlmostSolved) {
                        let t2: Vec<f64> = x.iter().zip(&soc.x).map(|(x, p)| x + p).collect();
                        let (good, t) = timed_alone(|| nlp.values(&t2).filter(|v| ok(v)).map(|v| primal(&v)));
                        t_search += t;
                        if let Some(pr) = good {
                            return (Some((t2, pr)), true, t_search, t_qp);
                        }
                    }
                }
                (None, false, t_search, t_qp)
            };
            // restoration: keep the control step, re-simulate the states
            let restore = || {
                let proj = nlp.project(&trial)?;
                let pr = nlp.values(&proj).filter(|v| ok(v)).map(|v| primal(&v))?;
                Some((proj, pr))
            };
            let t0 = std::time::Instant::now();
            let ((found, soc, t_search, t_qp), speculative) = if speculate {
                let (a, b) = rayon::join(|| plain_then_corrected(&mut qp), restore);
                (a, Some(b))
            } else {
                (plain_then_corrected(&mut qp), None)
            };
            let restored_trial = match found {
                Some(_) => None,
                None => Some(speculative.unwrap_or_else(restore)),
            };
            // the restoration's time (beside the trial when speculative) is the search's
            let mut c = tm.get();
            c.qp += t_qp;
            c.search += (t0.elapsed().as_secs_f64() - t_qp).max(t_search);
            c.projections += usize::from(speculate || restored_trial.is_some());
            tm.set(c);
            if let Some(trial) = found {
                accepted = Some(trial);
                corrected = soc;
                break;
            }
            if let Some(proj) = restored_trial.flatten() {
                accepted = Some(proj);
                restored = true;
                break;
            }
            alpha *= 0.5;
        }
        let pmax = p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let Some((trial, trial_primal)) = accepted else {
            if pmax <= 1e-12 {
                break;
            }
            return fail(x, lin.values, SqpStatus::NumericalError, iter, k, "the line search found no decrease of the merit function");
        };
        x = trial;
        for (yi, qi) in y.iter_mut().zip(&sol.y) {
            *yi += alpha * (qi - *yi);
        }
        for (zi, qi) in z.iter_mut().zip(&sol.z) {
            *zi += alpha * (qi - *zi);
        }
        step = alpha;
        last_restored = restored;
        last_corrected = corrected;
        let viol_before = viol0;
        // a new iterate that is feasible to tolerance is likely the solution: the NLP prepares
        // what the caller will want of it (the written plan) beside the linearization that
        // decides; a wasted preparation costs only the core the linearization leaves idle
        let anticipate = !elastic && trial_primal <= tol;
        let linearized = {
            let ((l, t_lin), ((), t_ant)) = rayon::join(
                // the next iteration takes the exact Hessian: no Gauss–Newton matrix
                || timed_alone(|| nlp.linearize_first_order(&x)),
                || timed_alone(|| if anticipate { nlp.anticipate(&x) }),
            );
            let mut c = tm.get();
            c.linearize += t_lin;
            c.anticipated += t_ant;
            tm.set(c);
            l
        };
        match linearized {
            Some(l) => lin = l,
            None => {
                let values = timed!(search, nlp.values(&x)).unwrap_or(Values { f: f64::NAN, ke: f64::NAN, c_eq: vec![], c_in: vec![] });
                return fail(x, values, SqpStatus::NumericalError, iter + 1, k, "the model cannot be evaluated at the new iterate");
            }
        }
        if elastic {
            // stationary in the elastic problem but still violated: the bounds cannot all hold
            let viol = violation(&lin.values);
            if primal(&lin.values) > tol && (viol_before - viol) <= 1e-6 * viol_before.max(1e-12) {
                elastic_stall += 1;
            } else {
                elastic_stall = 0;
            }
            let stalled = elastic_stall >= 3 || (pmax * alpha <= 1e-10 && primal(&lin.values) > tol);
            if stalled && elastic_raises < ELASTIC_RAISES {
                rho_el = rho_el.map(|w| 10.0 * w);
                elastic_raises += 1;
                elastic_stall = 0;
            } else if stalled {
                let worst = lin
                    .values
                    .c_in
                    .iter()
                    .enumerate()
                    .fold((0, f64::NEG_INFINITY), |b, (i, &c)| if c > b.1 { (i, c) } else { b });
                let reason = format!(
                    "the bounds cannot all be met: {} is still exceeded by {:.3e} where the elastic iterations stalled",
                    nlp.describe_inequality(worst.0),
                    worst.1
                );
                let k = kkt(&s, &lin, &y, &z);
                return SqpResult {
                    timings: tm.get(),
                    x,
                    y,
                    z,
                    status: SqpStatus::Infeasible,
                    iterations: iter + 1,
                    kkt: k,
                    values: lin.values,
                    reason: Some(reason),
                };
            }
        }
    }
    let k = kkt(&s, &lin, &y, &z);
    SqpResult {
        timings: tm.get(),
        x,
        y,
        z,
        status: SqpStatus::MaxIterations,
        iterations: settings.max_iterations,
        kkt: k,
        values: lin.values,
        reason: Some(format!("no convergence in {} SQP iterations (KKT residual {:.3e})", settings.max_iterations, k.max())),
    }
}
