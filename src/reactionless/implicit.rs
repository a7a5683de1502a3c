//! Second derivatives of a function of the law's rates by implicit differentiation of the law's
//! optimality conditions (docs/planners.md, the optimal planner's "Hessian B").
//!
//! Under the ζ̇ law with d ≤ Z the rates F(θ) are the unique solution of
//!
//! ```text
//! minimize ½‖J_ω F − ζ̇‖²  subject to  C_s F = b_s,
//! ```
//!
//! C_s = S C and b_s = S [ṫ^i; 0] with S the unit-row scales taken at the point and then held
//! fixed (any fixed S gives the same F). With s = (F, λ) that is the linear system
//!
//! ```text
//! R(s, θ) = [J_ωᵀ(J_ω F − ζ̇) + C_sᵀλ; C_s F − b_s] = 0,   K = ∂R/∂s = [J_ωᵀJ_ω  C_sᵀ; C_s  0],
//! ```
//!
//! K regular exactly when C has full row rank and W = J_ω N full column rank. For
//! ℓ(θ) = c·½FᵀH(θ)F + μᵀF take the adjoint p of K p = −[cHF + μ; 0] and
//! Λ(s, θ) = c·½FᵀH(θ)F + μᵀF + pᵀR(s, θ): ℓ(θ) = Λ(s(θ), θ) and ∇_sΛ = 0 there, so
//!
//! ```text
//! ∇²ℓ = [I; s_θ]ᵀ ∇²Λ [I; s_θ],   s_θ = −K⁻¹ R_θ,
//! ```
//!
//! the Hessian at δ = 0 of Λ(s + s_θ δ, θ + δ). One second-order pass through the model alone
//! (kinematics, C, J_ω, ṫ^i and the bodies' velocities) gives it; the factorization, the solves
//! and the adjoint are f64 work done once. The law's own factorization (QR, null basis, the
//! solve for y) is never pushed through second-order numbers.
//!
//! Any J_ω that equals J_g's angular rows on the feasible set gives the same F(θ), since the
//! objective is then the same function there: the model's [`RobotModel::update_law`] hands out
//! the attitude-fixed rows (a spatial robot's joint axes), which differ from J_g's by the base's
//! counter-rotation Ĩ_b⁻¹Ĩ_bm θ̇ = 0, so the pass forms neither Ĩ_b⁻¹Ĩ_bm nor J_g.

use super::{Control, Problem};
use crate::linalg::{Lu, dot};
use crate::model::spatial::by_arms::ArmDual;
use crate::model::{Dual2Sym, RobotData, RobotModel, Scalar};

/// The model's data and the law's rows at f64 (the law's inputs, and H) and at second order,
/// reused from point to point.
#[derive(Debug, Clone, Default)]
pub struct ImplicitScratch<const N: usize, const H: usize> {
    values: Option<RobotData<f64>>,
    inertia: Option<RobotData<f64>>,
    second: Option<RobotData<Dual2Sym<N, H>>>,
    /// the per-arm pass's data of [`RobotModel::update_law_second`]
    arms: Option<RobotData<ArmDual>>,
    rows: LawRows<f64>,
    rows2: LawRows<Dual2Sym<N, H>>,
}

/// All of C (lin·A + mom rows × n, row-major, unscaled), J_ω (ang·A rows, equal to J_g's angular
/// rows on reactionless motions: [`RobotModel::update_law`]) and ṫ^i at one configuration; the
/// law reads its kept rows ([`Problem::rows`]) through [`Law`].
#[derive(Debug, Clone, Default)]
struct LawRows<D> {
    full: Vec<D>,
    hands: Vec<D>,
    ti: Vec<D>,
}

/// The law's inputs at one configuration, restricted to its kept rows: C (m rows), b = [ṫ^i; 0]
/// and J_ω (Z rows), each row n long.
struct Law<'d, D> {
    n: usize,
    problem: &'d Problem<'d>,
    rows: &'d LawRows<D>,
}

impl<D: Scalar> Law<'_, D> {
    fn c(&self, a: usize) -> &[D] {
        let (i, n) = (self.problem.rows.constraint()[a], self.n);
        &self.rows.full[i * n..(i + 1) * n]
    }

    fn b(&self, a: usize) -> D {
        let rows = &self.problem.rows;
        if a < rows.task_len() { self.rows.ti[rows.constraint()[a]] } else { D::c(0.0) }
    }

    fn j(&self, r: usize) -> &[D] {
        let (h, n) = (self.problem.rows.hand()[r], self.n);
        &self.rows.hands[h * n..(h + 1) * n]
    }
}

impl<'p> Problem<'p> {
    /// The model at θ for the law ([`RobotModel::update_law`]) into `data`, its rows at time `t`
    /// into `rows`, and the law's view of them.
    fn law<'d, D: Scalar>(
        &'d self,
        data: &mut RobotData<D>,
        theta: &[D],
        t: D,
        rows: &'d mut LawRows<D>,
    ) -> Law<'d, D>
    where
        'p: 'd,
    {
        self.robot.update_law(data, &self.attitude, theta, &mut rows.hands);
        self.law_rows(data, t, rows)
    }

    /// [`Problem::law`] in second-order numbers over N lanes, θ_q on lane q
    /// ([`RobotModel::update_law_second`], `arms` its scratch).
    fn law_second<'d, const N: usize, const H: usize>(
        &'d self,
        data: &mut RobotData<Dual2Sym<N, H>>,
        arms: &mut RobotData<ArmDual>,
        theta: &[f64],
        t: f64,
        rows: &'d mut LawRows<Dual2Sym<N, H>>,
    ) -> Law<'d, Dual2Sym<N, H>>
    where
        'p: 'd,
    {
        self.robot.update_law_second(data, arms, &self.attitude, theta, &mut rows.hands);
        self.law_rows(data, Dual2Sym::c(t), rows)
    }

    /// The rows of C and ṫ^i at time `t` of the model `data` holds, into `rows` (its J_ω rows
    /// already there), and the law's view of them.
    fn law_rows<'d, D: Scalar>(
        &'d self,
        data: &RobotData<D>,
        t: D,
        rows: &'d mut LawRows<D>,
    ) -> Law<'d, D>
    where
        'p: 'd,
    {
        let n = self.robot.n_joints();
        let dims = self.robot.dims();
        rows.full.resize(dims.constraint_rows(self.robot.n_arms()) * n, D::c(0.0));
        self.robot.constraint_into(data, &mut rows.full);
        self.independent(data, t, &mut rows.ti);
        Law { n, problem: self, rows }
    }

    /// The θθ Hessian (n × n row-major) of ℓ(θ) = c·½FᵀH(θ)F + μᵀF at fixed t and ζ̇, F = θ̇ of
    /// the ζ̇ law, by implicit differentiation (module docs) in one pass of N ≥ n lanes. None
    /// when the problem's control is not the ζ̇ law, when d > Z (F is then the least-norm rate
    /// among the minimizers, a different system), or when K is singular.
    #[allow(clippy::too_many_arguments)]
    pub fn rate_hessian<const N: usize, const H: usize>(
        &self,
        theta: &[f64],
        t: f64,
        zeta: &[f64],
        c: f64,
        mu: &[f64],
        scratch: &mut ImplicitScratch<N, H>,
    ) -> Option<Vec<f64>> {
        let n = theta.len();
        let (m, z) = (self.rows.constraint_len(), self.rows.zeta_len());
        if !matches!(self.control, Control::Zeta) || n > N || m > n || n - m > z {
            return None;
        }
        let size = n + m;
        let robot = self.robot;
        let ImplicitScratch { values, inertia, second, arms, rows, rows2 } = scratch;

        // f64: the rows, K, s = (F, λ) and the adjoint p
        let values = values.get_or_insert_with(|| robot.empty_data());
        let law = self.law(values, theta, t, rows);
        let scale: Vec<f64> = (0..m)
            .map(|a| {
                let norm2 = dot(law.c(a), law.c(a));
                if norm2 > 0.0 { norm2.sqrt().recip() } else { 1.0 }
            })
            .collect();
        let mut k = vec![0.0; size * size];
        for r in 0..z {
            let row = law.j(r);
            for i in 0..n {
                for l in 0..n {
                    k[i * size + l] += row[i] * row[l];
                }
            }
        }
        for (a, &s) in scale.iter().enumerate() {
            for (l, &x) in law.c(a).iter().enumerate() {
                k[(n + a) * size + l] = s * x;
                k[l * size + n + a] = s * x;
            }
        }
        let lu = Lu::new(k, size)?;
        let mut s0 = vec![0.0; size];
        for (r, &zr) in zeta.iter().enumerate() {
            s0[..n].iter_mut().zip(law.j(r)).for_each(|(x, &j)| *x += j * zr);
        }
        for (a, &s) in scale.iter().enumerate() {
            s0[n + a] = s * law.b(a);
        }
        lu.solve_in_place(&mut s0);
        let (f0, l0) = s0.split_at(n);
        let inertia = inertia.get_or_insert_with(|| robot.empty_data());
        robot.update(inertia, &self.attitude, theta, true);
        let hmat = robot.joint_inertia(inertia);
        let mut p = vec![0.0; size];
        for (i, x) in p[..n].iter_mut().enumerate() {
            *x = -(c * dot(&hmat[i * n..(i + 1) * n], f0) + mu[i]);
        }
        lu.solve_in_place(&mut p);
        // the hands' residual J_ω F − ζ̇ at s
        let hand: Vec<f64> = (0..z).map(|r| dot(law.j(r), f0) - zeta[r]).collect();
        if !s0.iter().chain(&p).all(|v| v.is_finite()) {
            return None;
        }

        // second order: the model at θ + δ
        let second = second.get_or_insert_with(|| robot.empty_data());
        let arms = arms.get_or_insert_with(|| robot.empty_data());
        let law2 = self.law_second(second, arms, theta, t, rows2);

        // s_θ = −K⁻¹R_θ, R_θ from the rows' first derivatives at s:
        // ∂R_F = Σ_r ∂J_r (J_r·F − ζ̇_r) + J_r (∂J_r·F) + Σ_a s_a ∂C_a λ_a, ∂R_λ,a = s_a (∂C_a·F − ∂b_a)
        let mut s_theta = vec![[0.0; N]; size];
        let mut col = vec![0.0; size];
        for lane in 0..n {
            col.iter_mut().for_each(|x| *x = 0.0);
            for (r, &hr) in hand.iter().enumerate() {
                let (j2, j) = (law2.j(r), law.j(r));
                let djf: f64 = j2.iter().zip(f0).map(|(x, &f)| x.g[lane] * f).sum();
                for i in 0..n {
                    col[i] -= j2[i].g[lane] * hr + j[i] * djf;
                }
            }
            for (a, &s) in scale.iter().enumerate() {
                let c2 = law2.c(a);
                for i in 0..n {
                    col[i] -= s * c2[i].g[lane] * l0[a];
                }
                let dcf: f64 = c2.iter().zip(f0).map(|(x, &f)| x.g[lane] * f).sum();
                col[n + a] = -s * (dcf - law2.b(a).g[lane]);
            }
            lu.solve_in_place(&mut col);
            for (row, &v) in s_theta.iter_mut().zip(&col) {
                row[lane] = v;
            }
        }
        let s: Vec<Dual2Sym<N, H>> =
            s0.iter().zip(&s_theta).map(|(&v, g)| Dual2Sym::new(v, *g, [0.0; H])).collect();
        let (f, lambda) = s.split_at(n);
        let (pf, pl) = p.split_at(n);

        // Λ(s + s_θδ, θ + δ) = c·½FᵀHF + μᵀF + pᵀR, pᵀR = Σ_r (J_r·p_F)(J_r·F − ζ̇_r)
        //   + Σ_a s_a [(C_a·p_F) λ_a + p_λ,a (C_a·F − b_a)]
        let mut out = robot.joint_ke_second(second, arms, f) * c;
        for (&fi, &m) in f.iter().zip(mu) {
            out += fi * m;
        }
        let zero = Dual2Sym::c(0.0);
        for (r, &zr) in zeta.iter().enumerate() {
            let row = law2.j(r);
            let jp = row.iter().zip(pf).fold(zero, |acc, (&x, &v)| acc + x * v);
            out += jp * (dot(row, f) - zr);
        }
        for (a, &s) in scale.iter().enumerate() {
            let row = law2.c(a);
            let cp = row.iter().zip(pf).fold(zero, |acc, (&x, &v)| acc + x * v);
            out += (cp * lambda[a] + (dot(row, f) - law2.b(a)) * pl[a]) * s;
        }
        Some((0..n * n).map(|e| out.hess(e / n, e % n)).collect())
    }
}
