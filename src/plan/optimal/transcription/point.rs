//! The model at one collocation point: the reactionless rates F = b + Gζ̇, the KE residual
//! r = LᵀF (H = L Lᵀ), the columns of G and LᵀG, and their exact θ-Jacobians from forward-mode
//! passes of vector duals.

use nalgebra::{Const, U1};
use num_dual::{Derivative, DualSVec64};

use super::Transcription;
use crate::linalg::cholesky;
use crate::model::{RobotModel, Scalar};
use crate::reactionless::{Affine, Extent, Partition, Problem};

/// (F, r, G columns, LᵀG columns) at one point.
type PointParts<D> = (Vec<D>, Vec<D>, Vec<Vec<D>>, Vec<Vec<D>>);

/// F = b + Gζ̇, r = LᵀF, the columns of G and of LᵀG at one point, all in the scalar `D`
/// (ζ̇ a constant).
fn point_parts<D: Scalar>(
    problem: &Problem,
    theta: &[D],
    t: f64,
    zeta: &[f64],
    scratch: &mut Partition<D>,
) -> Option<PointParts<D>> {
    problem.partition_into(scratch, theta, D::c(t), Extent::Full).ok()?;
    let affine = std::mem::take(scratch).affine().ok()?;
    let n = theta.len();
    let z: Vec<D> = zeta.iter().map(|&v| D::c(v)).collect();
    let f = affine.rates(&z);
    let mut l = affine.joint_inertia().to_vec();
    let parts = cholesky(&mut l, n).ok().map(|()| {
        let lt = |v: &[D]| -> Vec<D> {
            (0..n).map(|i| (i..n).fold(D::c(0.0), |s, k| s + l[k * n + i] * v[k])).collect()
        };
        (lt(&f), affine.g.iter().map(|col| lt(col)).collect::<Vec<_>>())
    });
    let Affine { part, g, .. } = affine;
    *scratch = part;
    let (r, ltg) = parts?;
    Some((f, r, g, ltg))
}

/// The partitions one thread reuses from point to point (f64 values, 6-, 8- and 14-lane
/// derivatives).
#[derive(Default)]
pub(super) struct PointScratch {
    values: Partition<f64>,
    six: Partition<DualSVec64<6>>,
    lanes: Partition<Lanes>,
    fourteen: Partition<DualSVec64<14>>,
}

/// Directions carried by one forward-mode pass of the vector dual numbers: a point's θ-Jacobian
/// takes ⌈n / LANES⌉ evaluations of the model instead of n (robots of up to 6 joints, the
/// paper's among them, take one pass of 6 lanes).
const LANES: usize = 8;
type Lanes = DualSVec64<LANES>;

/// How much of a point to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Detail {
    /// F and ½|r|² only (one solve, no inertia matrix): what the line search needs
    Lean,
    /// F, r, G and LᵀG
    Parts,
    /// the parts and their θ-Jacobians
    Jacobians,
}

/// Per-point evaluation: F, ½|r|², r = LᵀF, G and LᵀG, and (when asked) their θ-Jacobians, all n×n
/// row-major (entry i·n + m is ∂(·)_i/∂θ_m). A [`Detail::Lean`] evaluation has F and ½|r|² only.
pub(super) struct PointEval {
    pub(super) f: Vec<f64>,
    /// ½|r|² = ½FᵀHF
    pub(super) half_r2: f64,
    pub(super) r: Vec<f64>,
    /// G columns (A of length n)
    pub(super) g: Vec<Vec<f64>>,
    /// LᵀG columns
    pub(super) ltg: Vec<Vec<f64>>,
    /// ∂F/∂θ
    pub(super) df: Vec<f64>,
    /// ∂r/∂θ
    pub(super) dr: Vec<f64>,
    /// ∂G_c/∂θ per column c
    pub(super) dg: Vec<Vec<f64>>,
    /// ∂(LᵀG_c)/∂θ per column c
    pub(super) dltg: Vec<Vec<f64>>,
}

impl PointEval {
    /// F and ½|r|² only: θ̇ for the given ζ̇ with one solve (J_g⁺(ṫ_e⁰ + Pζ̇), as an integration
    /// stage forms it) and ½FᵀHF from the bodies' velocities, with neither H nor its Cholesky
    /// factor (the same values as [`PointEval::values`] to round-off).
    pub(super) fn lean(
        problem: &Problem,
        th: &[f64],
        t: f64,
        zeta: &[f64],
        scratch: &mut PointScratch,
    ) -> Option<PointEval> {
        let part = &mut scratch.values;
        problem.partition_into(part, th, t, Extent::Rates).ok()?;
        let mut f = Vec::with_capacity(th.len());
        part.rates_into(zeta, &mut f).ok()?;
        let half_r2 = problem.robot.joint_ke_from_rates(&part.data, &f);
        (half_r2.is_finite() && f.iter().all(|v| v.is_finite())).then_some(PointEval {
            f,
            half_r2,
            r: vec![],
            g: vec![],
            ltg: vec![],
            df: vec![],
            dr: vec![],
            dg: vec![],
            dltg: vec![],
        })
    }

    /// Values only (one f64 evaluation).
    pub(super) fn values(
        problem: &Problem,
        th: &[f64],
        t: f64,
        zeta: &[f64],
        scratch: &mut PointScratch,
    ) -> Option<PointEval> {
        let (f, r, g, ltg) = point_parts::<f64>(problem, th, t, zeta, &mut scratch.values)?;
        let half_r2 = 0.5 * r.iter().map(|v| v * v).sum::<f64>();
        Some(PointEval { f, half_r2, r, g, ltg, df: vec![], dr: vec![], dg: vec![], dltg: vec![] })
    }

    /// Values and exact θ-Jacobians: forward-mode passes of vector duals seeded with the unit
    /// directions of θ, 6 lanes in one pass for n ≤ 6, 14 in one pass for 10 ≤ n ≤ 14 (the
    /// spatial dual arm: one pass through the model instead of two), else [`LANES`] at a time.
    /// Each lane's derivatives are computed apart from the other lanes', so the figures do not
    /// depend on the pass width.
    pub(super) fn with_jacobians(
        problem: &Problem,
        th: &[f64],
        t: f64,
        zeta: &[f64],
        scratch: &mut PointScratch,
    ) -> Option<PointEval> {
        if th.len() <= 6 {
            Self::with_lanes::<6>(problem, th, t, zeta, &mut scratch.six)
        } else if (10..=14).contains(&th.len()) {
            Self::with_lanes::<14>(problem, th, t, zeta, &mut scratch.fourteen)
        } else {
            Self::with_lanes::<LANES>(problem, th, t, zeta, &mut scratch.lanes)
        }
    }

    /// [`PointEval::with_jacobians`] in passes of `L` lanes.
    fn with_lanes<const L: usize>(
        problem: &Problem,
        th: &[f64],
        t: f64,
        zeta: &[f64],
        part: &mut Partition<DualSVec64<L>>,
    ) -> Option<PointEval> {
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
                    dst[i * n + first..i * n + first + lanes]
                        .copy_from_slice(&d.as_slice()[..lanes]);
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

impl Transcription<'_, '_> {
    /// Point p of x evaluated to `detail`.
    pub(super) fn eval_point(
        &self,
        x: &[f64],
        p: usize,
        detail: Detail,
        scratch: &mut PointScratch,
    ) -> Option<PointEval> {
        let th = self.theta(x, p);
        let t = self.time(p);
        let zeta = self.zeta_at(x, p);
        match detail {
            Detail::Lean => PointEval::lean(self.problem, th, t, &zeta, scratch),
            Detail::Parts => PointEval::values(self.problem, th, t, &zeta, scratch),
            Detail::Jacobians => PointEval::with_jacobians(self.problem, th, t, &zeta, scratch),
        }
    }
}
