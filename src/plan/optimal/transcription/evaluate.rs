//! The NLP's values and first derivatives at x (and the Gauss–Newton matrix JᵣᵀJᵣ): the cost's
//! residual blocks, the defects and the bounded rows, from the point evaluations of
//! [`super::point`].

use rayon::prelude::*;

use super::Transcription;
use super::layout::Row;
use super::point::{Detail, PointEval, PointScratch};
use crate::plan::optimal::nlp::Values;
use crate::plan::optimal::spline::{GAUSS3, slope_weights, value_weights};

/// What an evaluation of the whole NLP returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Order {
    /// values only (the line search)
    Values,
    /// values and first derivatives
    First,
    /// and the Gauss–Newton Hessian
    GaussNewton,
}

/// Where an evaluation with derivatives writes them (the caller's linearization).
pub(super) struct Derivatives<'o> {
    pub(super) grad: &'o mut Vec<f64>,
    pub(super) a_eq: &'o mut Vec<f64>,
    pub(super) a_in: &'o mut Vec<f64>,
    /// filled with [`Order::GaussNewton`] only, else left empty
    pub(super) gauss_newton: &'o mut Vec<f64>,
}

/// One point's share of the cost and, with derivatives, its residual block.
type KeBlock = (f64, Option<Block>);

impl Transcription<'_, '_> {
    /// Everything at x that `order` asks for: the values into `values`, the derivatives into
    /// `derivs` (given exactly when `order` is not [`Order::Values`]). Returns the point
    /// evaluations (None when the model cannot be evaluated at x).
    pub(super) fn evaluate(
        &self,
        x: &[f64],
        order: Order,
        values: &mut Values,
        mut derivs: Option<Derivatives>,
    ) -> Option<Vec<PointEval>> {
        let (evals, ke_blocks) = self.eval_points(x, order)?;
        values.f = 0.0;
        values.ke = 0.0;
        if let Some(d) = derivs.as_mut() {
            d.grad.clear();
            d.grad.resize(self.n_vars(), 0.0);
            d.gauss_newton.clear();
            if order == Order::GaussNewton {
                d.gauss_newton.reserve(self.structure.p_rows.len());
            }
        }
        let mut gn = derivs.as_mut().map(|d| (&mut *d.grad, &mut *d.gauss_newton));
        // KE blocks, in point order
        for (half, block) in ke_blocks.into_iter().take(self.intervals * self.d) {
            values.f += half;
            values.ke += half;
            if let (Some(block), Some((grad, pv))) = (block, gn.as_mut()) {
                block.apply(grad, pv);
            }
        }
        self.smoothing_blocks(x, order == Order::GaussNewton, &mut values.f, gn);
        self.defects(x, &evals, &mut values.c_eq, derivs.as_mut().map(|d| &mut *d.a_eq));
        self.inequalities(x, &evals, &mut values.c_in, derivs.map(|d| d.a_in));
        Some(evals)
    }

    /// Every point evaluated (in parallel: values alone too, since the line search evaluates
    /// every trial point), each collocation point's KE block formed in the same task.
    fn eval_points(&self, x: &[f64], order: Order) -> Option<(Vec<PointEval>, Vec<KeBlock>)> {
        let derivs = order != Order::Values;
        let gauss_newton = order == Order::GaussNewton;
        let ke_points = self.intervals * self.d;
        let evaluated = (0..self.points())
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
                let block = if p < ke_points {
                    self.ke_block(&e, p, derivs, gauss_newton)
                } else {
                    (0.0, None)
                };
                Some((e, block))
            })
            .collect::<Option<Vec<_>>>()?;
        Some(evaluated.into_iter().unzip())
    }

    /// Point p's share of the cost, ½|r_p|² with the LGR weight, and (with `derivs`) the
    /// gradient and Gauss–Newton terms of its residual block.
    fn ke_block(&self, e: &PointEval, p: usize, derivs: bool, gauss_newton: bool) -> KeBlock {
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

    /// The residuals and Jacobian (3 × 4, row-major) of the smoothing term of component c on
    /// interval k: √(2 w h ω_g) ζ̈(s_g) at the 3 Gauss points.
    pub(super) fn smoothing_residuals(
        &self,
        x: Option<&[f64]>,
        k: usize,
        c: usize,
    ) -> ([f64; 3], [f64; 12]) {
        let h = self.h(k);
        let mut res = [0.0; 3];
        let mut jac = [0.0; 12];
        for (g, &(s, om)) in GAUSS3.iter().enumerate() {
            let sc = (2.0 * self.smoothing * h * om).sqrt();
            let w = slope_weights(s, h);
            if let Some(x) = x {
                res[g] = sc * self.ctrl_value(x, k, c, w);
            }
            for q in 0..4 {
                jac[4 * g + q] = sc * w[q];
            }
        }
        (res, jac)
    }

    /// The smoothing term's share of f and, with `derivs` (gradient, Gauss–Newton values), its
    /// blocks' terms.
    fn smoothing_blocks(
        &self,
        x: &[f64],
        gauss_newton: bool,
        f: &mut f64,
        mut derivs: Option<(&mut Vec<f64>, &mut Vec<f64>)>,
    ) {
        for k in 0..self.intervals {
            for c in 0..self.a {
                let (res, jac) = self.smoothing_residuals(Some(x), k, c);
                for r in res {
                    *f += 0.5 * r * r;
                }
                if let Some((grad, pv)) = derivs.as_mut() {
                    let vars = self.ctrl_vars(k, c);
                    Block::new(&vars, &jac, &res, 3, gauss_newton).apply(grad, pv);
                }
            }
        }
    }

    /// The defects Σ_l D_jl θ_l − (h/2)F_p at every collocation point into `c_eq` and, when
    /// given, their Jacobian in the order of `list_defects` into `a_eq`.
    fn defects(
        &self,
        x: &[f64],
        evals: &[PointEval],
        c_eq: &mut Vec<f64>,
        mut a_eq: Option<&mut Vec<f64>>,
    ) {
        let (n, a, d) = (self.n, self.a, self.d);
        c_eq.clear();
        c_eq.resize(self.intervals * d * n, 0.0);
        if let Some(aeq) = a_eq.as_mut() {
            aeq.clear();
        }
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
                    if let Some(aeq) = a_eq.as_mut()
                        && self.theta_var(k * d + l).is_some()
                    {
                        aeq.extend(std::iter::repeat_n(dl, n));
                    }
                }
                let e = &evals[p];
                for i in 0..n {
                    c_eq[row + i] -= 0.5 * h * e.f[i];
                }
                let Some(aeq) = a_eq.as_mut() else { continue };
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

    /// Both sides of every bounded row (value − ub ≤ 0, lb − value ≤ 0) into `c_in` and, when
    /// given, their Jacobian into `a_in`.
    fn inequalities(
        &self,
        x: &[f64],
        evals: &[PointEval],
        c_in: &mut Vec<f64>,
        mut a_in: Option<&mut Vec<f64>>,
    ) {
        c_in.clear();
        c_in.reserve(2 * self.rows.len());
        if let Some(ain) = a_in.as_mut() {
            ain.clear();
        }
        for &(row, bound) in &self.rows {
            let (val, lb, ub, jac) = self.row_value(x, row, bound, evals, a_in.is_some());
            c_in.push(val - ub);
            c_in.push(lb - val);
            if let Some(ain) = a_in.as_mut() {
                ain.extend_from_slice(&jac);
                ain.extend(jac.iter().map(|v| -v));
            }
        }
    }

    /// Value, bounds and Jacobian (in `row_vars` order) of one bounded quantity.
    fn row_value(
        &self,
        x: &[f64],
        row: Row,
        bound: f64,
        evals: &[PointEval],
        derivs: bool,
    ) -> (f64, f64, f64, Vec<f64>) {
        match row {
            Row::Zeta { k, c, q } => {
                let w = self.bernstein(k)[q];
                let jac = self
                    .ctrl_vars(k, c)
                    .iter()
                    .zip(w)
                    .filter(|(v, _)| v.is_some())
                    .map(|(_, w)| w)
                    .collect();
                (self.ctrl_value(x, k, c, w), -bound, bound, jac)
            }
            Row::Angle { p, i } => {
                let (lo, hi) = self.limits_of(i);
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
pub(super) struct Block {
    grad: Vec<(usize, f64)>,
    pub(super) pv: Vec<f64>,
}

impl Block {
    /// The gradient terms, and with `pairs` the JᵀJ values (else `pv` stays empty).
    pub(super) fn new(
        vars: &[Option<usize>],
        jac: &[f64],
        r: &[f64],
        rows: usize,
        pairs: bool,
    ) -> Block {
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
