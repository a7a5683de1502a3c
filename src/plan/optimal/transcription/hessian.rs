//! The exact Hessian of the Lagrangian ℒ = J + yᵀc_eq + zᵀc_in: a sum over points of
//! ℓ_p(θ_p, ζ̇_p) (KE residual, the nonlinear part of the defect −(h/2)F and the rate rows) plus
//! the exact quadratic smoothing term. Each ℓ_p's (n + A)² Hessian is computed exactly (its θθ
//! block by one second-order forward pass, the blocks with ζ̇, in which F is affine, from first
//! derivatives), optionally made positive semidefinite by clipping negative eigenvalues to zero,
//! and mapped onto the variables through the spline weights, in the order of `build_structure`.

use nalgebra::DMatrix;
use num_dual::HyperDual64;
use rayon::prelude::*;

use super::evaluate::Block;
use super::layout::Row;
use super::point::{PointEval, PointScratch};
use super::{Transcription, Workspace};
use crate::linalg::dot;
use crate::model::{Dual2Sym, RobotModel, Scalar};
use crate::plan::optimal::spline::value_weights;
use crate::reactionless::implicit::ImplicitScratch;
use crate::reactionless::{Extent, Partition, Problem};

/// What one thread reuses from point to point for [`PointLagrangian::hessian`]: the model's
/// data for the implicit route over 6, 9 and 14 lanes, and the partitions of the one-pass routes.
#[derive(Default)]
pub(super) struct HessianScratch {
    implicit6: ImplicitScratch<6, 21>,
    implicit9: ImplicitScratch<9, 45>,
    implicit14: ImplicitScratch<14, 105>,
    six: Partition<Dual2Sym<6, 21>>,
    nine: Partition<Dual2Sym<9, 45>>,
    fourteen: Partition<Dual2Sym<14, 105>>,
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
        let mut v = self.problem.robot.joint_ke_from_rates(&part.data, f) * self.c;
        for (&fi, &m) in f.iter().zip(self.mu) {
            v += fi * m;
        }
        Some(v)
    }

    /// ℓ's exact θθ Hessian (n×n row-major). Under the ζ̇ law with d ≤ Z (every shipped
    /// robot's optimal control but four_links') by implicit differentiation of the law
    /// ([`Problem::rate_hessian`]): one second-order pass through the model alone, over 6, 9 or 14
    /// lanes. Otherwise one second-order pass through the model and the law over as many lanes,
    /// or for n > 14 n(n+1)/2 hyper-dual passes.
    fn hessian(&self, th: &[f64], scratch: &mut HessianScratch) -> Option<Vec<f64>> {
        match th.len() {
            0..=6 => self
                .hessian_implicit(th, &mut scratch.implicit6)
                .or_else(|| self.hessian_lanes(th, &mut scratch.six)),
            7..=9 => self
                .hessian_implicit(th, &mut scratch.implicit9)
                .or_else(|| self.hessian_lanes(th, &mut scratch.nine)),
            10..=14 => self
                .hessian_implicit(th, &mut scratch.implicit14)
                .or_else(|| self.hessian_lanes(th, &mut scratch.fourteen)),
            _ => self.hessian_hyper(th, &mut scratch.hyper),
        }
    }

    /// By implicit differentiation of the law ([`Problem::rate_hessian`]); None where that
    /// does not apply.
    fn hessian_implicit<const N: usize, const H: usize>(
        &self,
        th: &[f64],
        scratch: &mut ImplicitScratch<N, H>,
    ) -> Option<Vec<f64>> {
        self.problem.rate_hessian(th, self.t, self.zeta, self.c, self.mu, scratch)
    }

    /// In one pass of [`Dual2Sym`] over N lanes (n ≤ N): θ seeds the first n, any others stay
    /// zero and are not read.
    fn hessian_lanes<const N: usize, const H: usize>(
        &self,
        th: &[f64],
        part: &mut Partition<Dual2Sym<N, H>>,
    ) -> Option<Vec<f64>> {
        let n = th.len();
        let seeded: Vec<Dual2Sym<N, H>> =
            th.iter().enumerate().map(|(q, &v)| Dual2Sym::variable(v, q)).collect();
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
                    .map(|(q, &v)| {
                        HyperDual64::new(
                            v,
                            if q == i { 1.0 } else { 0.0 },
                            if q == j { 1.0 } else { 0.0 },
                            0.0,
                        )
                    })
                    .collect();
                let v = self.eval(&hd, part, &mut f)?.eps1eps2;
                out[i * n + j] = v;
                out[j * n + i] = v;
            }
        }
        Some(out)
    }
}

impl Transcription<'_, '_> {
    /// The exact Hessian of the Lagrangian at (x, y, z) into `out`, or with `convex` its
    /// point blocks made positive semidefinite. The exact blocks at (x, y, z) are kept in `ws`,
    /// so that the convexified Hessian asked for right after the exact one costs only the
    /// eigen-decompositions; the point evaluations of a linearization at this x are reused.
    pub(super) fn lagrangian_hessian(
        &self,
        x: &[f64],
        y: &[f64],
        z: &[f64],
        convex: bool,
        ws: &mut Workspace,
        out: &mut Vec<f64>,
    ) -> Option<()> {
        let key: Vec<f64> = x.iter().chain(y).chain(z).copied().collect();
        if ws.curvature.as_ref().is_none_or(|(at, _)| *at != key) {
            // the jets of the linearization at this same x, when that was the last one
            let cached = ws.jets.as_ref().filter(|(at, _)| at == x).map(|(_, e)| e.as_slice());
            let rate_mult = self.rate_multipliers(z);
            let blocks: Vec<DMatrix<f64>> = (0..self.intervals * self.d)
                .into_par_iter()
                .map_init(HessianScratch::default, |scratch, p| {
                    self.point_curvature(
                        x,
                        y,
                        &rate_mult[p],
                        cached.and_then(|c| c.get(p)),
                        scratch,
                        p,
                    )
                })
                .collect::<Option<_>>()?;
            ws.curvature = Some((key, blocks));
        }
        let hessians = &ws.curvature.as_ref()?.1;
        let blocks: Vec<Vec<f64>> = (0..self.intervals * self.d)
            .into_par_iter()
            .map(|p| self.mapped_block(&hessians[p], p, convex))
            .collect();
        out.clear();
        out.reserve(self.structure.p_rows.len());
        for b in blocks {
            out.extend(b);
        }
        self.smoothing_hessian(out);
        // the final point carries only rate rows; its curvature there is left out (θ_N's
        // block is otherwise absent from the pattern)
        Some(())
    }

    /// The multipliers of the rate rows per point and joint (upper side minus lower side).
    fn rate_multipliers(&self, z: &[f64]) -> Vec<Vec<f64>> {
        let mut rate_mult = vec![vec![0.0; self.n]; self.points()];
        for (r, (row, _)) in self.rows.iter().enumerate() {
            if let Row::Rate { p, i } = *row {
                rate_mult[p][i] += z[2 * r] - z[2 * r + 1];
            }
        }
        rate_mult
    }

    /// Point p's exact (n + A)² Hessian block of the Lagrangian in (θ_p, ζ̇_p); `jet` is its
    /// evaluation at x when a linearization has it, `rate_mult` its rate rows' multipliers.
    fn point_curvature(
        &self,
        x: &[f64],
        y: &[f64],
        rate_mult: &[f64],
        jet: Option<&PointEval>,
        scratch: &mut HessianScratch,
        p: usize,
    ) -> Option<DMatrix<f64>> {
        let (n, a, d) = (self.n, self.a, self.d);
        let m = n + a;
        let (k, _) = self.locate(p);
        let h = self.h(k);
        let c = 0.5 * h * self.lgr.weights[p % d];
        let th = self.theta(x, p);
        let zeta = self.zeta_at(x, p);
        let t = self.time(p);
        // μ: the multipliers of F at this point (rate rows and the defects' −(h/2)F)
        let mu: Vec<f64> = (0..n).map(|i| rate_mult[i] - 0.5 * h * y[p * n + i]).collect();
        let mut hess = DMatrix::<f64>::zeros(m, m);
        // ζ̇ enters F = b + Gζ̇ linearly, so every block but θθ needs first derivatives only:
        // ∂²ℓ/∂ζ_c∂ζ_e = c (LᵀG_c)·(LᵀG_e),
        // ∂²ℓ/∂θ_j∂ζ_e = c [∂_j r·LᵀG_e + r·∂_j(LᵀG_e)] + μ·∂_j G_e,
        // and the θθ block is ℓ's exact Hessian at fixed ζ̇ (one pass of a second-order
        // number over θ, `PointLagrangian::hessian`).
        let fresh;
        let jet = match jet {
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
                        v += c * (jet.dr[ij] * jet.ltg[e][i] + jet.r[i] * jet.dltg[e][ij])
                            + mu[i] * jet.dg[e][ij];
                    }
                    hess[(j, n + e)] = v;
                    hess[(n + e, j)] = v;
                }
            }
            // ℓ = c·½|r|² + μ·F with ½|r|² = ½|LᵀF|² = ½FᵀHF, from the bodies' velocities:
            // neither H nor its Cholesky factor is formed here
            let block = PointLagrangian { problem: self.problem, t, zeta: &zeta, c, mu: &mu }
                .hessian(th, scratch)?;
            for i in 0..n {
                for j in 0..n {
                    hess[(i, j)] = block[i * n + j];
                }
            }
        }
        Some(hess)
    }

    /// Point p's block `hess` (clipped to its positive semidefinite part with `convex`) mapped to
    /// the QP's variables (θ_p, then 4 control variables per component), upper triangle.
    fn mapped_block(&self, hess: &DMatrix<f64>, p: usize, convex: bool) -> Vec<f64> {
        let n = self.n;
        let (k, s) = self.locate(p);
        let h = self.h(k);
        let clipped;
        let hess = if convex {
            let eig = hess.clone().symmetric_eigen();
            let mut vals = eig.eigenvalues.clone();
            vals.iter_mut().for_each(|v| *v = v.max(0.0));
            clipped =
                &eig.eigenvectors * DMatrix::from_diagonal(&vals) * eig.eigenvectors.transpose();
            &clipped
        } else {
            hess
        };
        // block variable x is θ_p,x (weight 1) or control variable q of component c, which
        // enters ζ̇_p,c with weight w[q]: entry (x, y) of TᵀHT is w_x H[r_x][r_y] w_y
        let vars = self.ke_block_vars(p);
        let w = value_weights(s, h);
        let role = |x: usize| {
            if x < n { (x, 1.0) } else { (n + (x - n) / 4, w[(x - n) % 4]) }
        };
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
    }

    /// The smoothing term's Hessian appended to `pv`: exact, it is quadratic (its Gauss–Newton
    /// Hessian is its Hessian).
    fn smoothing_hessian(&self, pv: &mut Vec<f64>) {
        for k in 0..self.intervals {
            for c in 0..self.a {
                let (_, jac) = self.smoothing_residuals(None, k, c);
                pv.extend(Block::new(&self.ctrl_vars(k, c), &jac, &[0.0; 3], 3, true).pv);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ℓ's θθ Hessian by both routes against n(n+1)/2 hyper-dual passes through the law: the
    /// one second-order pass through model and law (6 lanes for the paper robot and one_arm's 3
    /// joints, 9 for four_links' 7 and three_arms' 9, 14 for the spatial dual arm's 14), and the
    /// implicit differentiation of the law, on every robot under the ζ̇ law and over 14 lanes (the
    /// first n seeded) as well as the robot's own; under the optimal planner's control (the
    /// reference basis for four_links, d = A) the planner's Hessian takes the one pass. Entrywise
    /// to 3e-12 relative (measured: at most 1.1e-12, four_links, whose reference itself differs
    /// from the one pass by 5.7e-13), away from a common configuration.
    #[test]
    fn theta_hessian_matches_hyper_dual_passes() {
        for (file, n) in [
            ("paper.toml", 6),
            ("one_arm.toml", 3),
            ("four_links.toml", 7),
            ("three_arms.toml", 9),
            ("spatial_dual_arm.toml", 14),
        ] {
            let path =
                std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(file);
            let sc = crate::scenario::load(&path, &[]).expect("scenario");
            let zeta_law = Problem::new(&sc);
            let planner = crate::plan::optimal::with_control(&zeta_law);
            assert_eq!(sc.robot.n_joints(), n);
            assert_eq!(
                matches!(planner.control, crate::reactionless::Control::Zeta),
                file != "four_links.toml"
            );
            let theta: Vec<f64> = sc
                .initial
                .joint_angles
                .iter()
                .enumerate()
                .map(|(i, a)| a + 0.05 * (i as f64 - 2.5))
                .collect();
            let zeta: Vec<f64> =
                (0..zeta_law.zeta_len()).map(|c| 0.004 - 0.011 * c as f64).collect();
            let mu: Vec<f64> = (0..n).map(|i| (1.7 * i as f64 + 0.3).sin()).collect();
            let (t, c) = (11.3, 0.37);
            for problem in [&zeta_law, &planner] {
                let ell = PointLagrangian { problem, t, zeta: &zeta, c, mu: &mu };
                let mut scratch = HessianScratch::default();
                let reference = ell.hessian_hyper(&theta, &mut scratch.hyper).expect("partition");
                let one_pass = match n {
                    0..=6 => ell.hessian_lanes(&theta, &mut scratch.six),
                    7..=9 => ell.hessian_lanes(&theta, &mut scratch.nine),
                    _ => ell.hessian_lanes(&theta, &mut scratch.fourteen),
                };
                let mut routes = vec![
                    ("one pass", one_pass.expect("partition")),
                    ("planner's", ell.hessian(&theta, &mut scratch).expect("partition")),
                ];
                if matches!(problem.control, crate::reactionless::Control::Zeta) {
                    let wide =
                        ell.hessian_implicit(&theta, &mut ImplicitScratch::<14, 105>::default());
                    routes.push(("implicit, 14 lanes", wide.expect("the zeta law, d <= Z")));
                } else {
                    let none = ell.hessian_implicit(&theta, &mut scratch.implicit14);
                    assert!(none.is_none(), "{file}: no implicit route under the reference basis");
                }
                let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                assert!(scale > 0.0, "{file}");
                for (route, values) in &routes {
                    for (k, (a, b)) in values.iter().zip(&reference).enumerate() {
                        assert!(
                            (a - b).abs() <= 3e-12 * b.abs().max(1e-3 * scale),
                            "{file}, {route}: entry ({}, {}) {a} vs {b}",
                            k / n,
                            k % n
                        );
                    }
                }
            }
        }
    }
}
