//! Direct transcription of the optimal-control problem of physics.md §6 (Section IV-B) into a
//! sparse NLP; kept apart from the solver ([`super::sqp`] only sees [`Nlp`]).
//!
//! **Mesh.** N intervals of equal length h = T/N, each with the d LGR collocation points of
//! [`Lgr`] mapped by t = t_k + (τ + 1) h/2. Global points p = k d + j (j < d) and the final point
//! p = N d at t = T; interval k's support point τ = +1 is point (k + 1) d, so θ is continuous
//! between intervals by construction.
//!
//! **Variables** x = [θ_1 … θ_{Nd} | z_1 … z_N | u_0 … u_N]: θ at every point but p = 0
//! (θ_0 = θ(0) is fixed), and the cubic Hermite control of [`super::spline`] (z_0 = ζ̇(0) = 0).
//!
//! **Defects** (eqs. 9, 14 with the drift-free feedback of physics.md §5), per interval and
//! collocation point: Σ_l D_{jl} θ_{kd+l} − (h/2) F(θ_p, t_p, ζ̇(t_p)) = 0, with
//! F = b(θ, t) + G(θ) ζ̇ the reactionless joint rates ([`crate::reactionless::Affine`]).
//!
//! **Cost** J = ∫KE dt + w∫‖ζ̈‖² dt = ½‖r‖², a sum of squares:
//! KE residuals r_p = √(h w_j / 2) Lᵀ F_p (H = L Lᵀ, so ½|r_p|² is the LGR-weighted KE) and
//! smoothing residuals √(2 w h ω_g) ζ̈(s_g) at the 3 Gauss points of each interval (exact).
//! The Gauss–Newton Hessian is JᵣᵀJᵣ (PSD).
//!
//! **Path constraints**: ‖ζ̇‖∞ ≤ `zeta_bound` on the Bernstein coefficients of every interval
//! (so on the whole curve), joint limits on θ at every point, |θ̇_i| = |F_i| ≤ `joint_rate_limit`
//! at every point but p = 0 (where θ̇ = 0).
//!
//! **Derivatives** are exact: ∂F/∂ζ̇ = G, ∂F/∂θ and ∂r/∂θ (and ∂G/∂θ, ∂LᵀG/∂θ for the Hessian)
//! from forward-mode passes of the generic model code on vector duals seeded with the unit
//! directions of θ (`num_dual::DualSVec64<6>`, one pass per point for n ≤ 6, else 8 lanes at a
//! time); the exact Hessian's θθ blocks from one pass of the second-order [`Dual2Sym`]
//! (`PointLagrangian`).

use nalgebra::{Const, U1};
use num_dual::{Derivative, DualSVec64, HyperDual64};
use rayon::prelude::*;

use super::collocation::Lgr;
use super::spline::{GAUSS3, Spline, SplineLaw, slope_weights, value_weights};

/// s, the RK4 step of the feasibility restoration (re-simulation of θ under a control).
pub const PROJECTION_STEP: f64 = 0.25;
use crate::model::{Dual2Sym, Scalar};
use crate::qp::QpStructure;
use crate::reactionless::{Affine, Extent, Partition, Problem};
use crate::trajectory::Trajectory;

/// Objective and constraint values at one point x.
#[derive(Debug, Clone)]
pub struct Values {
    /// ½‖r‖² = J
    pub f: f64,
    /// the ∫KE part of f
    pub ke: f64,
    /// equality residuals (defects), = 0 at a feasible x
    pub c_eq: Vec<f64>,
    /// inequality residuals, ≤ 0 at a feasible x
    pub c_in: Vec<f64>,
}

/// Values and first derivatives at x, with the Gauss–Newton Hessian, all listed in the fixed
/// order of [`Nlp::structure`].
#[derive(Debug, Clone)]
pub struct Linearization {
    pub values: Values,
    pub grad: Vec<f64>,
    /// upper triangle of the QP Hessian: the exact Lagrangian Hessian when multipliers are
    /// given (possibly indefinite), JᵣᵀJᵣ otherwise
    pub p: Vec<f64>,
    /// the same made positive semidefinite block by block (eigenvalues clipped at 0)
    pub p_convex: Vec<f64>,
    pub a_eq: Vec<f64>,
    pub a_in: Vec<f64>,
}

/// What the SQP needs from a transcription.
pub trait Nlp {
    fn structure(&self) -> &QpStructure;
    /// None when the model cannot be evaluated at x (a singular partitioning).
    fn values(&self, x: &[f64]) -> Option<Values>;
    /// Values, first derivatives and the Gauss–Newton Hessian at x.
    fn linearize(&self, x: &[f64]) -> Option<Linearization>;
    /// [`Nlp::linearize`] without the Gauss–Newton Hessian (`p` and `p_convex` may be left
    /// empty), for an SQP that will take the exact Hessian at x.
    fn linearize_first_order(&self, x: &[f64]) -> Option<Linearization> {
        self.linearize(x)
    }
    /// The exact Hessian of the Lagrangian at x for the multipliers y (equalities) and
    /// z (inequalities), or with `convex` the same made positive semidefinite block by block
    /// (eigenvalues clipped at 0), in the order of the structure's P.
    fn hessian(&self, x: &[f64], y: &[f64], z: &[f64], convex: bool) -> Option<Vec<f64>>;
    /// Called beside the linearization at an iterate that is likely the solution: prepare what
    /// the caller will want of it (the transcription writes its plan, see
    /// [`Transcription::written_plan`]). Nothing by default.
    fn anticipate(&self, _x: &[f64]) {}
    /// x with its states replaced by a re-simulation of its control (feasibility restoration);
    /// None when that is impossible.
    fn project(&self, x: &[f64]) -> Option<Vec<f64>>;
    /// A human-readable name of inequality row `row` at x, for infeasibility reports.
    fn describe_inequality(&self, row: usize) -> String;
}

/// What an inequality row bounds.
#[derive(Debug, Clone, Copy)]
enum Row {
    /// ±(Bernstein coefficient q ∈ {1, 2, 3} of ζ̇_c on interval k) ≤ bound (coefficient 0 is
    /// coefficient 3 of the interval before, or z_0 = 0)
    Zeta { k: usize, c: usize, q: usize },
    /// ±θ_i at point p within its limits
    Angle { p: usize, i: usize },
    /// ±θ̇_i at point p ≤ limit
    Rate { p: usize, i: usize },
}

/// Margins that tighten the bounds the transcription imposes (the planner raises them when the
/// written plan breaks a bound between collocation points).
#[derive(Debug, Clone, Copy, Default)]
pub struct Margins {
    pub angle: f64,
    pub rate: f64,
    /// leave out the joint-rate rows altogether (the planner's rate-free first solve)
    pub without_rates: bool,
}

/// The transcribed problem.
pub struct Transcription<'a, 'p> {
    pub problem: &'a Problem<'p>,
    pub lgr: Lgr,
    pub mesh: Vec<f64>,
    pub n: usize,
    pub a: usize,
    pub d: usize,
    pub intervals: usize,
    /// w of physics.md §6
    pub smoothing: f64,
    theta0: Vec<f64>,
    zeta_bound: Option<f64>,
    limits: Vec<Option<(f64, f64)>>,
    rate_limit: Option<f64>,
    rows: Vec<(Row, f64)>,
    structure: QpStructure,
    /// per collocation point: the variables of its KE block (θ_p, then 4 control variables per
    /// component; None where fixed)
    ke_vars: Vec<Vec<Option<usize>>>,
    /// the points' values and θ-Jacobians of the last linearization, and its x: the SQP asks
    /// for the Hessian at the x it has just linearized at, which needs the same evaluations
    jets: std::sync::Mutex<Option<(Vec<f64>, Vec<PointEval>)>>,
    /// the written plan of the last anticipated x
    written: std::sync::Mutex<Option<(Vec<f64>, crate::Result<(Trajectory, f64)>)>>,
    /// the exact Hessian blocks of the last `hessian` call, keyed by (x, y, z)
    curvature: std::sync::Mutex<Option<(Vec<f64>, Vec<nalgebra::DMatrix<f64>>)>>,
}

/// Lower Cholesky factor of a symmetric positive definite n×n row-major matrix (None if not PD).
pub fn cholesky<D: Scalar>(h: &[D], n: usize) -> Option<Vec<D>> {
    let mut l = vec![D::c(0.0); n * n];
    for i in 0..n {
        for j in 0..=i {
            let mut s = h[i * n + j];
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k];
            }
            if i == j {
                if s.val() <= 0.0 || !s.val().is_finite() {
                    return None;
                }
                l[i * n + i] = s.sqrt();
            } else {
                l[i * n + j] = s / l[j * n + j];
            }
        }
    }
    Some(l)
}

/// (F, r, G columns, LᵀG columns) at one point.
type PointParts<D> = (Vec<D>, Vec<D>, Vec<Vec<D>>, Vec<Vec<D>>);

/// F = b + Gζ̇, r = LᵀF, the columns of G and of LᵀG at one point, all in the scalar `D`
/// (ζ̇ a constant).
fn point_parts<D: Scalar>(problem: &Problem, theta: &[D], t: f64, zeta: &[f64], scratch: &mut Partition<D>) -> Option<PointParts<D>> {
    problem.partition_into(scratch, theta, D::c(t), Extent::Full).ok()?;
    let affine = std::mem::take(scratch).affine().ok()?;
    let n = theta.len();
    let z: Vec<D> = zeta.iter().map(|&v| D::c(v)).collect();
    let f = affine.rates(&z);
    let parts = cholesky(&affine.inertia.h, n).map(|l| {
        let lt = |v: &[D]| -> Vec<D> { (0..n).map(|i| (i..n).fold(D::c(0.0), |s, k| s + l[k * n + i] * v[k])).collect() };
        (lt(&f), affine.g.iter().map(|col| lt(col)).collect::<Vec<_>>())
    });
    let Affine { part, g, .. } = affine;
    *scratch = part;
    let (r, ltg) = parts?;
    Some((f, r, g, ltg))
}

/// The partitions one thread reuses from point to point (f64 values, 6- and 8-lane derivatives).
#[derive(Default)]
struct PointScratch {
    values: Partition<f64>,
    six: Partition<DualSVec64<6>>,
    lanes: Partition<Lanes>,
}

/// The partitions one thread reuses from point to point for [`PointLagrangian::hessian`].
#[derive(Default)]
struct HessianScratch {
    six: Partition<Dual2Sym<6, 21>>,
    nine: Partition<Dual2Sym<9, 45>>,
    hyper: Partition<HyperDual64>,
}

/// One point's ℓ(θ) = c·½FᵀHF + μ·F at fixed time and ζ̇ (F = θ̇ of the reactionless map, ½FᵀHF
/// from the bodies' velocities): the part of the Lagrangian whose θθ Hessian needs second
/// derivatives of the model.
struct PointLagrangian<'a> {
    problem: &'a Problem<'a>,
    t: f64,
    zeta: &'a [f64],
    /// the LGR-weighted KE factor h w_j / 2
    c: f64,
    /// the multipliers of F (rate rows and the defects' −(h/2)F)
    mu: &'a [f64],
}

impl PointLagrangian<'_> {
    /// ℓ at θ in the scalar `D` (the partition and F buffers reused).
    fn eval<D: Scalar>(&self, theta: &[D], part: &mut Partition<D>, f: &mut Vec<D>) -> Option<D> {
        self.problem.partition_into(part, theta, D::c(self.t), Extent::Rates).ok()?;
        let z: Vec<D> = self.zeta.iter().map(|&v| D::c(v)).collect();
        part.rates_into(&z, f).ok()?;
        let mut v = part.inertia.joint_ke_from_rates(self.problem.model, &part.kin, f) * self.c;
        for (&fi, &m) in f.iter().zip(self.mu) {
            v += fi * m;
        }
        Some(v)
    }

    /// ℓ's exact θθ Hessian (n×n row-major): one second-order pass over 6 or 9 lanes for n ≤ 9,
    /// n(n+1)/2 hyper-dual passes beyond.
    fn hessian(&self, th: &[f64], scratch: &mut HessianScratch) -> Option<Vec<f64>> {
        match th.len() {
            0..=6 => self.hessian_lanes(th, &mut scratch.six),
            7..=9 => self.hessian_lanes(th, &mut scratch.nine),
            _ => self.hessian_hyper(th, &mut scratch.hyper),
        }
    }

    /// In one pass of [`Dual2Sym`] over N lanes (n ≤ N): θ seeds the first n, any others stay
    /// zero and are not read.
    fn hessian_lanes<const N: usize, const H: usize>(&self, th: &[f64], part: &mut Partition<Dual2Sym<N, H>>) -> Option<Vec<f64>> {
        let n = th.len();
        let seeded: Vec<Dual2Sym<N, H>> = th.iter().enumerate().map(|(q, &v)| Dual2Sym::variable(v, q)).collect();
        let v = self.eval(&seeded, part, &mut Vec::with_capacity(n))?;
        Some((0..n * n).map(|k| v.hess(k / n, k % n)).collect())
    }

    /// For any n: one hyper-dual pass per entry (i ≤ j).
    fn hessian_hyper(&self, th: &[f64], part: &mut Partition<HyperDual64>) -> Option<Vec<f64>> {
        let n = th.len();
        let mut f = Vec::with_capacity(n);
        let mut out = vec![0.0; n * n];
        for i in 0..n {
            for j in i..n {
                let hd: Vec<HyperDual64> = th
                    .iter()
                    .enumerate()
                    .map(|(q, &v)| HyperDual64::new(v, if q == i { 1.0 } else { 0.0 }, if q == j { 1.0 } else { 0.0 }, 0.0))
                    .collect();
                let v = self.eval(&hd, part, &mut f)?.eps1eps2;
                out[i * n + j] = v;
                out[j * n + i] = v;
            }
        }
        Some(out)
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Directions carried by one forward-mode pass of the vector dual numbers: a point's θ-Jacobian
/// takes ⌈n / LANES⌉ evaluations of the model instead of n (robots of up to 6 joints, the
/// paper's among them, take one pass of 6 lanes).
const LANES: usize = 8;
type Lanes = DualSVec64<LANES>;

/// What an evaluation of the whole NLP returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Order {
    /// values only (the line search)
    Values,
    /// values and first derivatives ([`Nlp::linearize_first_order`])
    First,
    /// and the Gauss–Newton Hessian ([`Nlp::linearize`])
    GaussNewton,
}

/// How much of a point to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Detail {
    /// F and ½|r|² only (one solve, no inertia matrix): what the line search needs
    Lean,
    /// F, r, G and LᵀG
    Parts,
    /// the parts and their θ-Jacobians
    Jacobians,
}

/// Per-point evaluation: F, ½|r|², r = LᵀF, G and LᵀG, and (when asked) their θ-Jacobians, all n×n
/// row-major (entry i·n + m is ∂(·)_i/∂θ_m). A [`Detail::Lean`] evaluation has F and ½|r|² only.
struct PointEval {
    f: Vec<f64>,
    /// ½|r|² = ½FᵀHF
    half_r2: f64,
    r: Vec<f64>,
    /// G columns (A of length n)
    g: Vec<Vec<f64>>,
    /// LᵀG columns
    ltg: Vec<Vec<f64>>,
    /// ∂F/∂θ
    df: Vec<f64>,
    /// ∂r/∂θ
    dr: Vec<f64>,
    /// ∂G_c/∂θ per column c
    dg: Vec<Vec<f64>>,
    /// ∂(LᵀG_c)/∂θ per column c
    dltg: Vec<Vec<f64>>,
}

impl PointEval {
    /// F and ½|r|² only: θ̇ for the given ζ̇ with one solve (J_g⁺(ṫ_e⁰ + Pζ̇), as an integration
    /// stage forms it) and ½FᵀHF from the bodies' velocities, with neither H nor its Cholesky
    /// factor (the same values as [`PointEval::values`] to round-off).
    fn lean(problem: &Problem, th: &[f64], t: f64, zeta: &[f64], scratch: &mut PointScratch) -> Option<PointEval> {
        let part = &mut scratch.values;
        problem.partition_into(part, th, t, Extent::Rates).ok()?;
        let mut f = Vec::with_capacity(th.len());
        part.rates_into(zeta, &mut f).ok()?;
        let half_r2 = part.inertia.joint_ke_from_rates(problem.model, &part.kin, &f);
        (half_r2.is_finite() && f.iter().all(|v| v.is_finite())).then_some(PointEval { f, half_r2, r: vec![], g: vec![], ltg: vec![], df: vec![], dr: vec![], dg: vec![], dltg: vec![] })
    }

    /// Values only (one f64 evaluation).
    fn values(problem: &Problem, th: &[f64], t: f64, zeta: &[f64], scratch: &mut PointScratch) -> Option<PointEval> {
        let (f, r, g, ltg) = point_parts::<f64>(problem, th, t, zeta, &mut scratch.values)?;
        let half_r2 = 0.5 * r.iter().map(|v| v * v).sum::<f64>();
        Some(PointEval { f, half_r2, r, g, ltg, df: vec![], dr: vec![], dg: vec![], dltg: vec![] })
    }

    /// Values and exact θ-Jacobians: forward-mode passes of vector duals seeded with the unit
    /// directions of θ, 6 lanes in one pass for n ≤ 6, else [`LANES`] at a time.
    fn with_jacobians(problem: &Problem, th: &[f64], t: f64, zeta: &[f64], scratch: &mut PointScratch) -> Option<PointEval> {
        if th.len() <= 6 {
            Self::with_lanes::<6>(problem, th, t, zeta, &mut scratch.six)
        } else {
            Self::with_lanes::<LANES>(problem, th, t, zeta, &mut scratch.lanes)
        }
    }

    /// [`PointEval::with_jacobians`] in passes of `L` lanes.
    fn with_lanes<const L: usize>(problem: &Problem, th: &[f64], t: f64, zeta: &[f64], part: &mut Partition<DualSVec64<L>>) -> Option<PointEval> {
        let n = th.len();
        let mut out: Option<PointEval> = None;
        for first in (0..n).step_by(L) {
            let lanes = L.min(n - first);
            let seeded: Vec<DualSVec64<L>> = th
                .iter()
                .enumerate()
                .map(|(i, &v)| {
                    let eps = if (first..first + lanes).contains(&i) {
                        Derivative::derivative_generic(Const::<L>, U1, i - first)
                    } else {
                        Derivative::none()
                    };
                    DualSVec64::<L>::new(v, eps)
                })
                .collect();
            let (f, r, g, ltg) = point_parts(problem, &seeded, t, zeta, part)?;
            let e = out.get_or_insert_with(|| {
                let re = |v: &[DualSVec64<L>]| v.iter().map(|x| x.re).collect::<Vec<f64>>();
                PointEval {
                    f: re(&f),
                    half_r2: 0.5 * r.iter().map(|v| v.re * v.re).sum::<f64>(),
                    r: re(&r),
                    g: g.iter().map(|c| re(c)).collect(),
                    ltg: ltg.iter().map(|c| re(c)).collect(),
                    df: vec![0.0; n * n],
                    dr: vec![0.0; n * n],
                    dg: vec![vec![0.0; n * n]; g.len()],
                    dltg: vec![vec![0.0; n * n]; g.len()],
                }
            });
            let put = |dst: &mut [f64], src: &[DualSVec64<L>]| {
                for (i, v) in src.iter().enumerate() {
                    let d = v.eps.unwrap_generic(Const::<L>, U1);
                    dst[i * n + first..i * n + first + lanes].copy_from_slice(&d.as_slice()[..lanes]);
                }
            };
            put(&mut e.df, &f);
            put(&mut e.dr, &r);
            for c in 0..g.len() {
                put(&mut e.dg[c], &g[c]);
                put(&mut e.dltg[c], &ltg[c]);
            }
        }
        out
    }
}

impl<'a, 'p> Transcription<'a, 'p> {
    pub fn new(problem: &'a Problem<'p>, intervals: usize, degree: usize, margins: Margins) -> Transcription<'a, 'p> {
        let sc = problem.scenario;
        let n = problem.model.n_joints();
        let a = problem.model.n_arms();
        let lgr = Lgr::new(degree);
        let d = lgr.degree();
        let intervals = intervals.max(1);
        let t = problem.horizon;
        let mesh: Vec<f64> =
            (0..=intervals).map(|k| if k == intervals { t } else { t * k as f64 / intervals as f64 }).collect();
        let zeta_bound = sc.optimal.zeta_bound;
        let limits: Vec<Option<(f64, f64)>> = sc
            .joint_limits
            .iter()
            .map(|l| l.map(|(lo, hi)| (lo + margins.angle, hi - margins.angle)))
            .collect();
        let rate_limit = sc.optimal.joint_rate_limit.filter(|_| !margins.without_rates).map(|l| (l - margins.rate).max(0.0));
        let mut tr = Transcription {
            problem,
            lgr,
            mesh,
            n,
            a,
            d,
            intervals,
            smoothing: sc.optimal.smoothing,
            theta0: sc.initial.joint_angles.clone(),
            zeta_bound,
            limits,
            rate_limit,
            rows: Vec::new(),
            structure: QpStructure {
                n: 0,
                p_rows: vec![],
                p_cols: vec![],
                m_eq: 0,
                eq_rows: vec![],
                eq_cols: vec![],
                m_in: 0,
                in_rows: vec![],
                in_cols: vec![],
            },
            ke_vars: Vec::new(),
            jets: std::sync::Mutex::new(None),
            curvature: std::sync::Mutex::new(None),
            written: std::sync::Mutex::new(None),
        };
        tr.ke_vars = (0..tr.intervals * tr.d).map(|p| tr.list_ke_block_vars(p)).collect();
        tr.build_rows();
        tr.structure = tr.build_structure();
        tr
    }

    /// Number of points (N d + 1).
    pub fn points(&self) -> usize {
        self.intervals * self.d + 1
    }

    pub fn n_vars(&self) -> usize {
        self.intervals * self.d * self.n + self.intervals * self.a + (self.intervals + 1) * self.a
    }

    /// Time of point p.
    pub fn time(&self, p: usize) -> f64 {
        let (k, s) = self.locate(p);
        self.mesh[k] + s * (self.mesh[k + 1] - self.mesh[k])
    }

    /// Interval and local coordinate s ∈ [0, 1] of point p (the final point: last interval, s = 1).
    fn locate(&self, p: usize) -> (usize, f64) {
        if p >= self.intervals * self.d {
            (self.intervals - 1, 1.0)
        } else {
            (p / self.d, 0.5 * (self.lgr.points[p % self.d] + 1.0))
        }
    }

    fn h(&self, k: usize) -> f64 {
        self.mesh[k + 1] - self.mesh[k]
    }

    /// Index of θ at point p (None for p = 0).
    fn theta_var(&self, p: usize) -> Option<usize> {
        if p == 0 { None } else { Some((p - 1) * self.n) }
    }

    fn z_var(&self, k: usize, c: usize) -> Option<usize> {
        if k == 0 { None } else { Some(self.intervals * self.d * self.n + (k - 1) * self.a + c) }
    }

    fn u_var(&self, k: usize, c: usize) -> usize {
        self.intervals * self.d * self.n + self.intervals * self.a + k * self.a + c
    }

    /// The control variables (z_k, u_k, z_{k+1}, u_{k+1}) of component c on interval k.
    fn ctrl_vars(&self, k: usize, c: usize) -> [Option<usize>; 4] {
        [self.z_var(k, c), Some(self.u_var(k, c)), self.z_var(k + 1, c), Some(self.u_var(k + 1, c))]
    }

    fn theta<'s>(&'s self, x: &'s [f64], p: usize) -> &'s [f64] {
        match self.theta_var(p) {
            None => &self.theta0,
            Some(v) => &x[v..v + self.n],
        }
    }

    fn ctrl_value(&self, x: &[f64], k: usize, c: usize, w: [f64; 4]) -> f64 {
        self.ctrl_vars(k, c).iter().zip(w).map(|(v, w)| v.map_or(0.0, |i| w * x[i])).sum()
    }

    /// ζ̇ at point p.
    fn zeta_at(&self, x: &[f64], p: usize) -> Vec<f64> {
        let (k, s) = self.locate(p);
        let w = value_weights(s, self.h(k));
        (0..self.a).map(|c| self.ctrl_value(x, k, c, w)).collect()
    }

    /// The written plan of x and its J ([`super::written_plan`]): the one the SQP had prepared
    /// for it when x was anticipated as the solution, else computed now.
    pub fn written_plan(&self, x: &[f64]) -> crate::Result<(Trajectory, f64)> {
        let kept = self.written.lock().ok().and_then(|mut w| w.take()).filter(|(at, _)| at == x);
        match kept {
            Some((_, plan)) => plan,
            None => super::written_plan(self.problem, &self.spline(x)),
        }
    }

    /// The control of x as a spline.
    pub fn spline(&self, x: &[f64]) -> Spline {
        let z = (0..=self.intervals).map(|k| (0..self.a).map(|c| self.z_var(k, c).map_or(0.0, |i| x[i])).collect()).collect();
        let u = (0..=self.intervals).map(|k| (0..self.a).map(|c| x[self.u_var(k, c)]).collect()).collect();
        Spline { mesh: self.mesh.clone(), z, u }
    }

    /// The initial guess x for a control spline and θ at every point.
    pub fn pack(&self, spline: &Spline, thetas: &[Vec<f64>]) -> Vec<f64> {
        let mut x = vec![0.0; self.n_vars()];
        for (p, th) in thetas.iter().enumerate() {
            if let Some(v) = self.theta_var(p) {
                x[v..v + self.n].copy_from_slice(th);
            }
        }
        for k in 0..=self.intervals {
            for c in 0..self.a {
                if let Some(i) = self.z_var(k, c) {
                    x[i] = spline.z[k][c];
                }
                x[self.u_var(k, c)] = spline.u[k][c];
            }
        }
        x
    }

    /// All point times.
    pub fn times(&self) -> Vec<f64> {
        (0..self.points()).map(|p| self.time(p)).collect()
    }

    fn build_rows(&mut self) {
        let mut rows = Vec::new();
        if let Some(b) = self.zeta_bound {
            for k in 0..self.intervals {
                for c in 0..self.a {
                    for q in 1..4 {
                        rows.push((Row::Zeta { k, c, q }, b));
                    }
                }
            }
        }
        for p in 1..self.points() {
            for i in 0..self.n {
                if self.limits[i].is_some() {
                    rows.push((Row::Angle { p, i }, 0.0));
                }
            }
            if let Some(l) = self.rate_limit {
                for i in 0..self.n {
                    rows.push((Row::Rate { p, i }, l));
                }
            }
        }
        self.rows = rows;
    }

    /// Bernstein weights of interval k's coefficients 0..4 on (z_k, u_k, z_{k+1}, u_{k+1}).
    fn bernstein(&self, k: usize) -> [[f64; 4]; 4] {
        let h = self.h(k);
        [[1.0, 0.0, 0.0, 0.0], [1.0, h / 3.0, 0.0, 0.0], [0.0, 0.0, 1.0, -h / 3.0], [0.0, 0.0, 1.0, 0.0]]
    }

    /// Variables a KE block at point p touches: θ_p (n) then the 4A control variables (None
    /// where fixed), as listed once by `new`.
    fn ke_block_vars(&self, p: usize) -> &[Option<usize>] {
        &self.ke_vars[p]
    }

    /// [`Transcription::ke_block_vars`] listed from the variable layout.
    fn list_ke_block_vars(&self, p: usize) -> Vec<Option<usize>> {
        let (k, _) = self.locate(p);
        let mut v: Vec<Option<usize>> = match self.theta_var(p) {
            Some(t) => (0..self.n).map(|i| Some(t + i)).collect(),
            None => vec![None; self.n],
        };
        for c in 0..self.a {
            v.extend(self.ctrl_vars(k, c));
        }
        v
    }

    /// The fixed order of every listed value (see [`Linearization`]).
    fn build_structure(&self) -> QpStructure {
        let (n, a, d) = (self.n, self.a, self.d);
        let mut s = QpStructure {
            n: self.n_vars(),
            p_rows: vec![],
            p_cols: vec![],
            m_eq: self.intervals * d * n,
            eq_rows: vec![],
            eq_cols: vec![],
            m_in: 2 * self.rows_count(),
            in_rows: vec![],
            in_cols: vec![],
        };
        let push_p = |vars: &[Option<usize>], s: &mut QpStructure| {
            for (x, vx) in vars.iter().enumerate() {
                for vy in &vars[x..] {
                    if let (Some(i), Some(j)) = (vx, vy) {
                        s.p_rows.push(*i.min(j));
                        s.p_cols.push(*i.max(j));
                    }
                }
            }
        };
        // KE blocks at the collocation points
        for p in 0..self.intervals * d {
            push_p(self.ke_block_vars(p), &mut s);
        }
        // smoothing blocks: per interval, component (3 residuals share the 4 variables)
        for k in 0..self.intervals {
            for c in 0..a {
                push_p(&self.ctrl_vars(k, c), &mut s);
            }
        }
        // defects
        for k in 0..self.intervals {
            for j in 0..d {
                let p = k * d + j;
                let row = p * n;
                for l in 0..=d {
                    if let Some(v) = self.theta_var(k * d + l) {
                        for i in 0..n {
                            s.eq_rows.push(row + i);
                            s.eq_cols.push(v + i);
                        }
                    }
                }
                if let Some(v) = self.theta_var(p) {
                    for i in 0..n {
                        for m in 0..n {
                            s.eq_rows.push(row + i);
                            s.eq_cols.push(v + m);
                        }
                    }
                }
                for c in 0..a {
                    for v in self.ctrl_vars(k, c).into_iter().flatten() {
                        for i in 0..n {
                            s.eq_rows.push(row + i);
                            s.eq_cols.push(v);
                        }
                    }
                }
            }
        }
        // inequalities: each bounded quantity q gives rows +q ≤ ub (2r) and −q ≤ −lb (2r + 1)
        for (r, (row, _)) in self.rows.iter().enumerate() {
            let vars = self.row_vars(*row);
            for side in 0..2 {
                for v in &vars {
                    s.in_rows.push(2 * r + side);
                    s.in_cols.push(*v);
                }
            }
        }
        s
    }

    fn rows_count(&self) -> usize {
        self.rows.len()
    }

    /// Variables of a bounded quantity (fixed order).
    fn row_vars(&self, row: Row) -> Vec<usize> {
        match row {
            Row::Zeta { k, c, .. } => self.ctrl_vars(k, c).into_iter().flatten().collect(),
            Row::Angle { p, i } => self.theta_var(p).map(|v| vec![v + i]).unwrap_or_default(),
            Row::Rate { p, .. } => {
                let (k, _) = self.locate(p);
                let mut v: Vec<usize> = self.theta_var(p).map(|t| (0..self.n).map(|m| t + m).collect()).unwrap_or_default();
                for c in 0..self.a {
                    v.extend(self.ctrl_vars(k, c).into_iter().flatten());
                }
                v
            }
        }
    }

    /// The QP Hessian with the constraints' curvature: the Lagrangian
    /// ℒ = J + yᵀc_eq + zᵀc_in is a sum over points of ℓ_p(θ_p, ζ̇_p) (KE residual, the
    /// nonlinear part of the defect −(h/2)F and the rate rows) plus the exact quadratic
    /// smoothing term. Each ℓ_p's (n + A)² Hessian is computed exactly (its θθ block by one
    /// second-order forward pass, the blocks with ζ̇, in which F is affine, from first derivatives),
    /// made positive semidefinite by clipping negative eigenvalues to zero, and mapped onto the
    /// variables through the spline weights; the result is listed in the order of `build_structure`.
    fn lagrangian_hessian(&self, x: &[f64], y: &[f64], z: &[f64], convex: bool) -> Option<Vec<f64>> {
        let (n, a, d) = (self.n, self.a, self.d);
        let m = n + a;
        // rate multipliers per point
        let mut rate_mult = vec![vec![0.0; n]; self.points()];
        for (r, (row, _)) in self.rows.iter().enumerate() {
            if let Row::Rate { p, i } = *row {
                rate_mult[p][i] += z[2 * r] - z[2 * r + 1];
            }
        }
        // the jets of the linearization at this same x, when that was the last one
        let guard = self.jets.lock().ok();
        let cached: Option<&Vec<PointEval>> = guard.as_ref().and_then(|g| g.as_ref()).filter(|(at, _)| at == x).map(|(_, e)| e);
        // point p's exact (n + A)² Hessian block of the Lagrangian in (θ_p, ζ̇_p)
        let curvature = |scratch: &mut HessianScratch, p: usize| -> Option<nalgebra::DMatrix<f64>> {
            let (k, _) = self.locate(p);
            let h = self.h(k);
            let c = 0.5 * h * self.lgr.weights[p % d];
            let th = self.theta(x, p);
            let zeta = self.zeta_at(x, p);
            let t = self.time(p);
            // μ: the multipliers of F at this point (rate rows and the defects' −(h/2)F)
            let mu: Vec<f64> = (0..n).map(|i| rate_mult[p][i] - 0.5 * h * y[p * n + i]).collect();
            let mut hess = nalgebra::DMatrix::<f64>::zeros(m, m);
            // ζ̇ enters F = b + Gζ̇ linearly, so every block but θθ needs first derivatives only:
            // ∂²ℓ/∂ζ_c∂ζ_e = c (LᵀG_c)·(LᵀG_e),
            // ∂²ℓ/∂θ_j∂ζ_e = c [∂_j r·LᵀG_e + r·∂_j(LᵀG_e)] + μ·∂_j G_e,
            // and the θθ block is ℓ's exact Hessian at fixed ζ̇ (one pass of a second-order
            // number over θ, `PointLagrangian::hessian`).
            let fresh;
            let jet = match cached.and_then(|c| c.get(p)) {
                Some(e) => e,
                None => {
                    let mut scratch = PointScratch::default();
                    fresh = if p > 0 {
                        PointEval::with_jacobians(self.problem, th, t, &zeta, &mut scratch)?
                    } else {
                        PointEval::values(self.problem, th, t, &zeta, &mut scratch)?
                    };
                    &fresh
                }
            };
            for ci in 0..a {
                for ce in ci..a {
                    let v = c * dot(&jet.ltg[ci], &jet.ltg[ce]);
                    hess[(n + ci, n + ce)] = v;
                    hess[(n + ce, n + ci)] = v;
                }
            }
            if p > 0 {
                for j in 0..n {
                    for e in 0..a {
                        let mut v = 0.0;
                        for i in 0..n {
                            let ij = i * n + j;
                            v += c * (jet.dr[ij] * jet.ltg[e][i] + jet.r[i] * jet.dltg[e][ij]) + mu[i] * jet.dg[e][ij];
                        }
                        hess[(j, n + e)] = v;
                        hess[(n + e, j)] = v;
                    }
                }
                // ℓ = c·½|r|² + μ·F with ½|r|² = ½|LᵀF|² = ½FᵀHF, from the bodies' velocities:
                // neither H nor its Cholesky factor is formed here
                let block = PointLagrangian { problem: self.problem, t, zeta: &zeta, c, mu: &mu }.hessian(th, scratch)?;
                for i in 0..n {
                    for j in 0..n {
                        hess[(i, j)] = block[i * n + j];
                    }
                }
            }
            Some(hess)
        };
        // the exact blocks at (x, y, z) are kept, so that the convexified Hessian asked for
        // right after the exact one costs only the eigen-decompositions
        let key: Vec<f64> = x.iter().chain(y).chain(z).copied().collect();
        let mut kept = self.curvature.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if kept.as_ref().is_none_or(|(at, _)| *at != key) {
            let blocks: Vec<_> = (0..self.intervals * d).into_par_iter().map_init(HessianScratch::default, curvature).collect::<Option<_>>()?;
            *kept = Some((key, blocks));
        }
        drop(guard);
        let hessians = &kept.as_ref()?.1;
        // the blocks mapped to the QP's variables (θ_p, then 4 control variables per component)
        let block = |p: usize| -> Vec<f64> {
            let (k, s) = self.locate(p);
            let h = self.h(k);
            let clipped;
            let hess = if convex {
                let eig = hessians[p].clone().symmetric_eigen();
                let mut vals = eig.eigenvalues.clone();
                vals.iter_mut().for_each(|v| *v = v.max(0.0));
                clipped = &eig.eigenvectors * nalgebra::DMatrix::from_diagonal(&vals) * eig.eigenvectors.transpose();
                &clipped
            } else {
                &hessians[p]
            };
            // block variable x is θ_p,x (weight 1) or control variable q of component c, which
            // enters ζ̇_p,c with weight w[q]: entry (x, y) of TᵀHT is w_x H[r_x][r_y] w_y
            let vars = self.ke_block_vars(p);
            let w = value_weights(s, h);
            let role = |x: usize| if x < n { (x, 1.0) } else { (n + (x - n) / 4, w[(x - n) % 4]) };
            let mut pv = Vec::with_capacity(vars.len() * (vars.len() + 1) / 2);
            for (xi, vx) in vars.iter().enumerate() {
                let (rx, wx) = role(xi);
                for (y0, vy) in vars[xi..].iter().enumerate() {
                    if vx.is_some() && vy.is_some() {
                        let (ry, wy) = role(xi + y0);
                        pv.push(wx * hess[(rx, ry)] * wy);
                    }
                }
            }
            pv
        };
        let blocks: Vec<Vec<f64>> = (0..self.intervals * d).into_par_iter().map(block).collect();
        let mut pv = Vec::with_capacity(self.structure.p_rows.len());
        for b in blocks {
            pv.extend(b);
        }
        // smoothing: exact quadratic (its Gauss–Newton Hessian is its Hessian)
        for k in 0..self.intervals {
            let h = self.h(k);
            for c in 0..a {
                let mut jac = [[0.0; 4]; 3];
                for (g, &(s, om)) in GAUSS3.iter().enumerate() {
                    let sc = (2.0 * self.smoothing * h * om).sqrt();
                    let w = slope_weights(s, h);
                    for q in 0..4 {
                        jac[g][q] = sc * w[q];
                    }
                }
                let flat: Vec<f64> = jac.iter().flat_map(|r| r.iter().copied()).collect();
                pv.extend(Block::new(&self.ctrl_vars(k, c), &flat, &[0.0; 3], 3, true).pv);
            }
        }
        // the final point carries only rate rows; its curvature there is left out (θ_N's
        // block is otherwise absent from the pattern)
        Some(pv)
    }

    fn eval_point(&self, x: &[f64], p: usize, detail: Detail, scratch: &mut PointScratch) -> Option<PointEval> {
        let th = self.theta(x, p);
        let t = self.time(p);
        let zeta = self.zeta_at(x, p);
        match detail {
            Detail::Lean => PointEval::lean(self.problem, th, t, &zeta, scratch),
            Detail::Parts => PointEval::values(self.problem, th, t, &zeta, scratch),
            Detail::Jacobians => PointEval::with_jacobians(self.problem, th, t, &zeta, scratch),
        }
    }

    /// Point p's share of the cost, ½|r_p|² with the LGR weight, and (with `derivs`) the
    /// gradient and Gauss–Newton terms of its residual block.
    fn ke_block(&self, e: &PointEval, p: usize, derivs: bool, gauss_newton: bool) -> (f64, Option<Block>) {
        let (n, a, d) = (self.n, self.a, self.d);
        let (k, s) = self.locate(p);
        let h = self.h(k);
        let scale = (0.5 * h * self.lgr.weights[p % d]).sqrt();
        if !derivs {
            return (scale * scale * e.half_r2, None);
        }
        let r: Vec<f64> = e.r.iter().map(|v| v * scale).collect();
        let half = 0.5 * r.iter().map(|v| v * v).sum::<f64>();
        let vars = self.ke_block_vars(p);
        let w = value_weights(s, h);
        // residual Jacobian, n × (n + 4A)
        let cols = vars.len();
        let mut jac = vec![0.0; n * cols];
        for i in 0..n {
            if p > 0 {
                for m in 0..n {
                    jac[i * cols + m] = scale * e.dr[i * n + m];
                }
            }
            for c in 0..a {
                for q in 0..4 {
                    jac[i * cols + n + 4 * c + q] = scale * e.ltg[c][i] * w[q];
                }
            }
        }
        (half, Some(Block::new(vars, &jac, &r, n, gauss_newton)))
    }

    /// Everything at x that `order` asks for.
    fn evaluate(&self, x: &[f64], order: Order) -> Option<(Values, Option<Linearization>)> {
        let gauss_newton = order == Order::GaussNewton;
        let derivs = order != Order::Values;
        let (n, a, d) = (self.n, self.a, self.d);
        let np = self.points();
        // the points are independent: evaluated in parallel (values alone too: the line search
        // evaluates every trial point)
        // each point's KE block (its residual's Jacobian products) is formed in the same task
        let ke_points = self.intervals * d;
        let (evals, ke_blocks): (Vec<PointEval>, Vec<(f64, Option<Block>)>) = (0..np)
            .into_par_iter()
            .map_init(PointScratch::default, |scratch, p| {
                // the first point's θ is fixed: its parts without Jacobians (the Hessian's
                // control blocks there need LᵀG)
                let detail = match (derivs, p) {
                    (false, _) => Detail::Lean,
                    (true, 0) => Detail::Parts,
                    (true, _) => Detail::Jacobians,
                };
                let e = self.eval_point(x, p, detail, scratch)?;
                let block = if p < ke_points { self.ke_block(&e, p, derivs, gauss_newton) } else { (0.0, None) };
                Some((e, block))
            })
            .collect::<Option<Vec<_>>>()?
            .into_iter()
            .unzip();
        let nv = self.n_vars();
        let mut f = 0.0;
        let mut ke = 0.0;
        let mut grad = vec![0.0; if derivs { nv } else { 0 }];
        let mut pv = Vec::with_capacity(if gauss_newton { self.structure.p_rows.len() } else { 0 });
        // KE blocks, in point order
        for (half, block) in ke_blocks.into_iter().take(ke_points) {
            f += half;
            ke += half;
            if let Some(block) = block {
                block.apply(&mut grad, &mut pv);
            }
        }
        // smoothing blocks
        let wgt = self.smoothing;
        for k in 0..self.intervals {
            let h = self.h(k);
            for c in 0..a {
                let mut res = [0.0; 3];
                let mut jac = [[0.0; 4]; 3];
                for (g, &(s, om)) in GAUSS3.iter().enumerate() {
                    let sc = (2.0 * wgt * h * om).sqrt();
                    let w = slope_weights(s, h);
                    res[g] = sc * self.ctrl_value(x, k, c, w);
                    for q in 0..4 {
                        jac[g][q] = sc * w[q];
                    }
                    f += 0.5 * res[g] * res[g];
                }
                if derivs {
                    let vars = self.ctrl_vars(k, c);
                    let flat: Vec<f64> = jac.iter().flat_map(|r| r.iter().copied()).collect();
                    Block::new(&vars, &flat, &res, 3, gauss_newton).apply(&mut grad, &mut pv);
                }
            }
        }
        // defects
        let mut c_eq = vec![0.0; self.intervals * d * n];
        let mut aeq = Vec::new();
        for k in 0..self.intervals {
            let h = self.h(k);
            for j in 0..d {
                let p = k * d + j;
                let row = p * n;
                for l in 0..=d {
                    let th = self.theta(x, k * d + l);
                    let dl = self.lgr.diff[j][l];
                    for i in 0..n {
                        c_eq[row + i] += dl * th[i];
                    }
                    if derivs && self.theta_var(k * d + l).is_some() {
                        aeq.extend(std::iter::repeat_n(dl, n));
                    }
                }
                let e = &evals[p];
                for i in 0..n {
                    c_eq[row + i] -= 0.5 * h * e.f[i];
                }
                if derivs {
                    if p > 0 {
                        for i in 0..n {
                            for m in 0..n {
                                aeq.push(-0.5 * h * e.df[i * n + m]);
                            }
                        }
                    }
                    let (_, s) = self.locate(p);
                    let w = value_weights(s, h);
                    for c in 0..a {
                        for (q, v) in self.ctrl_vars(k, c).iter().enumerate() {
                            if v.is_some() {
                                for i in 0..n {
                                    aeq.push(-0.5 * h * e.g[c][i] * w[q]);
                                }
                            }
                        }
                    }
                }
            }
        }
        // inequalities
        let mut c_in = Vec::with_capacity(2 * self.rows.len());
        let mut ain = Vec::new();
        for &(row, bound) in &self.rows {
            let (val, lb, ub, jac) = self.row_value(x, row, bound, &evals, derivs);
            c_in.push(val - ub);
            c_in.push(lb - val);
            if derivs {
                ain.extend_from_slice(&jac);
                ain.extend(jac.iter().map(|v| -v));
            }
        }
        let values = Values { f, ke, c_eq, c_in };
        if derivs {
            if let Ok(mut jets) = self.jets.lock() {
                *jets = Some((x.to_vec(), evals));
            }
            let lin = Linearization { values: values.clone(), grad, p_convex: pv.clone(), p: pv, a_eq: aeq, a_in: ain };
            Some((values, Some(lin)))
        } else {
            Some((values, None))
        }
    }

    /// Value, bounds and Jacobian (in `row_vars` order) of one bounded quantity.
    fn row_value(&self, x: &[f64], row: Row, bound: f64, evals: &[PointEval], derivs: bool) -> (f64, f64, f64, Vec<f64>) {
        match row {
            Row::Zeta { k, c, q } => {
                let w = self.bernstein(k)[q];
                let jac = self.ctrl_vars(k, c).iter().zip(w).filter(|(v, _)| v.is_some()).map(|(_, w)| w).collect();
                (self.ctrl_value(x, k, c, w), -bound, bound, jac)
            }
            Row::Angle { p, i } => {
                let (lo, hi) = self.limits[i].unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
                (self.theta(x, p)[i], lo, hi, vec![1.0])
            }
            Row::Rate { p, i } => {
                let n = self.n;
                let e = &evals[p];
                let mut jac = Vec::new();
                if derivs {
                    let (k, s) = self.locate(p);
                    let w = value_weights(s, self.h(k));
                    if p > 0 {
                        jac.extend_from_slice(&e.df[i * n..(i + 1) * n]);
                    }
                    for c in 0..self.a {
                        for (q, v) in self.ctrl_vars(k, c).iter().enumerate() {
                            if v.is_some() {
                                jac.push(e.g[c][i] * w[q]);
                            }
                        }
                    }
                }
                (e.f[i], -bound, bound, jac)
            }
        }
    }
}

/// One residual block's contributions (rows × vars Jacobian `jac`, residuals `r`): the gradient
/// Jᵀr per present variable, and the JᵀJ upper-triangle values in the order `build_structure`
/// listed them.
struct Block {
    grad: Vec<(usize, f64)>,
    pv: Vec<f64>,
}

impl Block {
    /// The gradient terms, and with `pairs` the JᵀJ values (else `pv` stays empty).
    fn new(vars: &[Option<usize>], jac: &[f64], r: &[f64], rows: usize, pairs: bool) -> Block {
        let cols = vars.len();
        let mut grad = Vec::with_capacity(cols);
        let mut pv = Vec::with_capacity(if pairs { cols * (cols + 1) / 2 } else { 0 });
        for (x, vx) in vars.iter().enumerate() {
            if let Some(i) = vx {
                grad.push((*i, (0..rows).map(|q| jac[q * cols + x] * r[q]).sum::<f64>()));
            }
            if !pairs {
                continue;
            }
            for (y0, vy) in vars[x..].iter().enumerate() {
                let y = x + y0;
                if vx.is_some() && vy.is_some() {
                    let mut s: f64 = (0..rows).map(|q| jac[q * cols + x] * jac[q * cols + y]).sum();
                    // a diagonal entry listed for i == j once; an off-diagonal pair whose two
                    // variables coincide cannot occur (variables are distinct within a block)
                    if x != y && vx == vy {
                        s *= 2.0;
                    }
                    pv.push(s);
                }
            }
        }
        Block { grad, pv }
    }

    fn apply(&self, grad: &mut [f64], pv: &mut Vec<f64>) {
        for &(i, g) in &self.grad {
            grad[i] += g;
        }
        pv.extend_from_slice(&self.pv);
    }
}


impl Nlp for Transcription<'_, '_> {
    fn structure(&self) -> &QpStructure {
        &self.structure
    }

    fn values(&self, x: &[f64]) -> Option<Values> {
        self.evaluate(x, Order::Values).map(|(v, _)| v)
    }

    fn linearize(&self, x: &[f64]) -> Option<Linearization> {
        self.evaluate(x, Order::GaussNewton)?.1
    }

    fn linearize_first_order(&self, x: &[f64]) -> Option<Linearization> {
        self.evaluate(x, Order::First)?.1
    }

    fn hessian(&self, x: &[f64], y: &[f64], z: &[f64], convex: bool) -> Option<Vec<f64>> {
        self.lagrangian_hessian(x, y, z, convex)
    }

    fn anticipate(&self, x: &[f64]) {
        let plan = super::written_plan(self.problem, &self.spline(x));
        if let Ok(mut w) = self.written.lock() {
            *w = Some((x.to_vec(), plan));
        }
    }

    fn project(&self, x: &[f64]) -> Option<Vec<f64>> {
        let spline = self.spline(x);
        let thetas = super::integrate_with_step(self.problem, &SplineLaw(&spline), &self.times(), PROJECTION_STEP).ok()?;
        Some(self.pack(&spline, &thetas))
    }

    fn describe_inequality(&self, row: usize) -> String {
        let Some(&(r, bound)) = self.rows.get(row / 2) else { return format!("inequality {row}") };
        match r {
            Row::Zeta { k, c, .. } => format!(
                "optimal.zeta_bound = {bound} on zeta{} over [{:.4}, {:.4}] s",
                c + 1,
                self.mesh[k],
                self.mesh[k + 1]
            ),
            Row::Angle { p, i } => match self.problem.scenario.joint_limits[i] {
                Some((lo, hi)) => format!(
                    "joint limits [{:.3}°, {:.3}°] of q{} at t = {:.4} s",
                    lo.to_degrees(),
                    hi.to_degrees(),
                    i + 1,
                    self.time(p)
                ),
                None => format!("joint limits of q{}", i + 1),
            },
            Row::Rate { p, i } => format!(
                "optimal.joint_rate_limit = {} rad/s on dq{} at t = {:.4} s",
                self.problem.scenario.optimal.joint_rate_limit.unwrap_or(bound),
                i + 1,
                self.time(p)
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ℓ's θθ Hessian from the planner's one second-order pass (6 lanes for the paper robot and
    /// one_arm's 3 joints, 9 for four_links' 7 and three_arms' 9) against n(n+1)/2 hyper-dual
    /// passes: entrywise to 1e-12 relative, away from a common configuration.
    #[test]
    fn theta_hessian_matches_hyper_dual_passes() {
        for (file, n) in [("paper.toml", 6), ("one_arm.toml", 3), ("four_links.toml", 7), ("three_arms.toml", 9)] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(file);
            let sc = crate::scenario::load(&path, &[]).expect("scenario");
            let problem = Problem::new(&sc);
            assert_eq!(sc.model.n_joints(), n);
            let theta: Vec<f64> = sc.initial.joint_angles.iter().enumerate().map(|(i, a)| a + 0.05 * (i as f64 - 2.5)).collect();
            let zeta: Vec<f64> = (0..sc.model.n_arms()).map(|c| 0.004 - 0.011 * c as f64).collect();
            let mu: Vec<f64> = (0..n).map(|i| (1.7 * i as f64 + 0.3).sin()).collect();
            let (t, c) = (11.3, 0.37);
            let ell = PointLagrangian { problem: &problem, t, zeta: &zeta, c, mu: &mu };
            let mut scratch = HessianScratch::default();
            let fast = ell.hessian(&theta, &mut scratch).expect("partition");
            let reference = ell.hessian_hyper(&theta, &mut scratch.hyper).expect("partition");
            let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(scale > 0.0, "{file}");
            for (k, (a, b)) in fast.iter().zip(&reference).enumerate() {
                assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-3 * scale), "{file}: entry ({}, {}) {a} vs {b}", k / n, k % n);
            }
        }
    }
}
