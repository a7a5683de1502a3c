//! The local planner (Section IV-A, eq. 13): at each instant ζ̇ minimizes the kinetic energy.
//! θ̇ = b + Gζ̇ is affine in ζ̇, so KE = ½ζ̇ᵀMζ̇ + cᵀζ̇ + const (M = GᵀHG, c = GᵀHb) and the
//! minimizer has a closed form, the minimum-norm one. With `optimal.zeta_bound` or
//! `optimal.joint_rate_limit` it is a small QP (docs/model.md §6):
//! minimize ½ζ̇ᵀMζ̇ + cᵀζ̇ subject to |ζ̇_k| ≤ B and |b_i + (Gζ̇)_i| ≤ L, solved by clarabel,
//! then the minimum-norm minimizer is taken along d̂ (the only direction that leaves KE and θ̇
//! unchanged). So that θ̈ stays exact, the solution is recomputed from the KKT system of its
//! active set, [[M + s d̂d̂ᵀ, Aᵀ], [A, 0]] (or [[M, Aᵀ], [A, 0]] when a ζ̇ bound stopped the
//! minimum-norm shift and pins the d̂ component itself), in the scalar of the evaluation (dual
//! numbers carry the derivative); for a fixed active set that is the exact solution map.

use std::time::Instant;

use super::metrics::{self, Objective};
use super::{PlanOptions, PlanOutput, Planner, PlannerKind};
use crate::error::Result;
use crate::linalg::Lu;
use crate::model::Scalar;
use crate::qp::{Qp, QpStatus};
use crate::reactionless::{Affine, Problem, ZetaLaw, plan_law};
use crate::trajectory::Status;

/// Instantaneous KE minimum.
#[derive(Debug, Clone, Copy, Default)]
pub struct Local;

/// The unbounded law: ζ̇ = argmin ½ θ̇ᵀHθ̇, minimum norm.
pub struct LocalMin;

impl ZetaLaw for LocalMin {
    fn zeta<D: Scalar>(&self, _: &Problem, affine: &Affine<D>, _: D) -> Vec<D> {
        affine.local_minimizer()
    }
}

/// The bounded law: the instantaneous QP with `zeta_bound` and/or `joint_rate_limit`.
pub struct LocalBounded {
    pub zeta_bound: Option<f64>,
    pub joint_rate_limit: Option<f64>,
}

/// One linear constraint row·ζ̇ ≤ rhs, generic in the scalar.
struct Row<D> {
    coef: Vec<D>,
    rhs: D,
}

impl LocalBounded {
    fn rows<D: Scalar>(&self, affine: &Affine<D>) -> Vec<Row<D>> {
        let a = affine.g.len();
        let mut rows = Vec::new();
        if let Some(b) = self.zeta_bound {
            for k in 0..a {
                for sign in [1.0, -1.0] {
                    let mut coef = vec![D::c(0.0); a];
                    coef[k] = D::c(sign);
                    rows.push(Row { coef, rhs: D::c(b) });
                }
            }
        }
        if let Some(l) = self.joint_rate_limit {
            for i in 0..affine.b.len() {
                for sign in [1.0, -1.0] {
                    // sign·(b_i + Σ_k G_ik ζ_k) ≤ L
                    let coef = affine.g.iter().map(|col| col[i] * sign).collect();
                    rows.push(Row { coef, rhs: D::c(l) - affine.b[i] * sign });
                }
            }
        }
        rows
    }
}

impl ZetaLaw for LocalBounded {
    fn zeta<D: Scalar>(&self, _: &Problem, affine: &Affine<D>, _: D) -> Vec<D> {
        let a = affine.g.len();
        if a == 1 {
            return vec![D::c(0.0)];
        }
        let (mm, c) = affine.ke_quadratic();
        let rows = self.rows(affine);
        // 1. the QP on the real parts
        let mut qp = Qp { n: a, q: c.iter().map(|x| x.val()).collect(), ..Qp::default() };
        for r in 0..a {
            for k in r..a {
                qp.p.push(r, k, mm[r * a + k].val());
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
            // no ζ̇ meets the bounds here: take the unbounded minimizer; the written plan's
            // bound check then reports limit_violated
            return affine.local_minimizer();
        }
        // 2. the minimum-norm minimizer along d̂ (the zeta rows are the only ones d̂ moves)
        let d: Vec<f64> = affine.d_hat.iter().map(|x| x.val()).collect();
        let mut z = sol.x.clone();
        let along: f64 = z.iter().zip(&d).map(|(x, y)| x * y).sum();
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        if let Some(b) = self.zeta_bound {
            for k in 0..a {
                if d[k].abs() > 1e-14 {
                    let (p, q) = ((-b - z[k]) / d[k], (b - z[k]) / d[k]);
                    lo = lo.max(p.min(q));
                    hi = hi.min(p.max(q));
                }
            }
        }
        let alpha = if lo <= hi { (-along).clamp(lo, hi) } else { 0.0 };
        // when the bounds stop the minimum-norm shift, a ζ̇ bound pins the d̂ component and the
        // regularization would no longer be neutral
        let clamped = alpha != -along;
        for k in 0..a {
            z[k] += alpha * d[k];
        }
        // 3. the same point from the KKT system of its active set, in D
        let active: Vec<&Row<D>> = rows
            .iter()
            .filter(|row| {
                let lhs: f64 = row.coef.iter().zip(&z).map(|(c, x)| c.val() * x).sum();
                let rhs = row.rhs.val();
                (lhs - rhs).abs() <= 1e-7 * (1.0 + rhs.abs())
            })
            .collect();
        let m = a + active.len();
        let reg = if clamped { mm.clone() } else { affine.regularized(&mm) };
        let mut kkt = vec![D::c(0.0); m * m];
        let mut rhs = vec![D::c(0.0); m];
        for r in 0..a {
            for k in 0..a {
                kkt[r * m + k] = reg[r * a + k];
            }
            rhs[r] = -c[r];
        }
        for (j, row) in active.iter().enumerate() {
            for k in 0..a {
                kkt[(a + j) * m + k] = row.coef[k];
                kkt[k * m + a + j] = row.coef[k];
            }
            rhs[a + j] = row.rhs;
        }
        match Lu::new(kkt, m) {
            Some(lu) => {
                let x = lu.solve(&rhs);
                let exact: Vec<D> = x[..a].to_vec();
                // trust the KKT point where it is feasible and reproduces the QP's (a
                // degenerate or misidentified active set makes it differ); otherwise keep the
                // QP's values
                let feasible = rows.iter().all(|row| {
                    let lhs = row.coef.iter().zip(&exact).fold(0.0, |s, (c, x)| s + c.val() * x.val());
                    lhs <= row.rhs.val() + 1e-10 * (1.0 + row.rhs.val().abs())
                });
                let close = exact.iter().zip(&z).all(|(e, q)| (e.val() - q).abs() <= 1e-6 * (1.0 + q.abs()));
                if feasible && close {
                    exact
                } else {
                    z.iter().map(|&v| D::c(v)).collect()
                }
            }
            None => z.iter().map(|&v| D::c(v)).collect(),
        }
    }
}

impl Local {
    fn run<L: ZetaLaw>(&self, problem: &Problem, law: &L) -> Result<PlanOutput> {
        let start = Instant::now();
        let trajectory = plan_law(problem, law)?;
        let seconds = start.elapsed().as_secs_f64();
        let summary = metrics::summarize(problem, self.kind(), Status::Ok, &trajectory, Objective::KeIntegral, 0, seconds);
        Ok(PlanOutput { trajectory, summary })
    }
}

impl Planner for Local {
    fn kind(&self) -> PlannerKind {
        PlannerKind::Local
    }

    fn plan(&self, problem: &Problem, _options: &PlanOptions) -> Result<PlanOutput> {
        let opt = &problem.scenario.optimal;
        if opt.zeta_bound.is_some() || opt.joint_rate_limit.is_some() {
            self.run(problem, &LocalBounded { zeta_bound: opt.zeta_bound, joint_rate_limit: opt.joint_rate_limit })
        } else {
            self.run(problem, &LocalMin)
        }
    }
}
