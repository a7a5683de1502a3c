//! Direct transcription of the optimal-control problem of docs/model.md §6 (Section IV-B) into a
//! sparse NLP; kept apart from the solver ([`super::sqp`] only sees [`Nlp`]).
//!
//! * [`layout`]: the mesh, the variables and the bounded rows;
//! * [`point`]: the model at one collocation point (F, r, G, LᵀG and their θ-Jacobians);
//! * [`evaluate`]: the NLP's values and first derivatives (and the Gauss–Newton matrix);
//! * [`sparsity`]: the fixed order of every listed derivative ([`QpStructure`]);
//! * [`hessian`]: the exact Hessian of the Lagrangian.
//!
//! **Mesh.** N intervals of equal length h = T/N, each with the d LGR collocation points of
//! [`Lgr`] mapped by t = t_k + (τ + 1) h/2. Global points p = k d + j (j < d) and the final point
//! p = N d at t = T; interval k's support point τ = +1 is point (k + 1) d, so θ is continuous
//! between intervals by construction.
//!
//! **Variables** x = [θ_1 … θ_{Nd} | z_1 … z_N | u_0 … u_N]: θ at every point but p = 0
//! (θ_0 = θ(0) is fixed), and the cubic Hermite control of [`super::spline`] (z_0 = ζ̇(0) = 0).
//!
//! **Defects** (eqs. 9, 14 with the drift-free feedback of docs/model.md §5), per interval and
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
//! time); the exact Hessian's θθ blocks from one pass of the second-order
//! [`crate::model::Dual2Sym`] (`PointLagrangian`).

mod evaluate;
mod hessian;
mod layout;
mod point;
mod sparsity;

use super::collocation::Lgr;
use super::nlp::{Curvature, Linearization, Nlp, Values};
use super::spline::SplineLaw;
use crate::model::RobotModel;
use crate::qp::QpStructure;
use crate::reactionless::Problem;
use layout::Row;
use point::PointEval;

/// s, the RK4 step of the feasibility restoration (re-simulation of θ under a control).
pub const PROJECTION_STEP: f64 = 0.25;

/// Margins that tighten the bounds the transcription imposes (the planner raises them when the
/// written plan breaks a bound between collocation points).
#[derive(Debug, Clone, Copy, Default)]
pub struct Margins {
    pub angle: f64,
    pub rate: f64,
    /// leave out the joint-rate rows altogether (the planner's rate-free first solve)
    pub without_rates: bool,
}

/// The transcribed problem: its layout and sparsity, fixed at construction. What evaluations
/// keep between calls is in a [`Workspace`].
pub struct Transcription<'a, 'p> {
    pub problem: &'a Problem<'p>,
    pub lgr: Lgr,
    pub mesh: Vec<f64>,
    pub n: usize,
    /// Z, the length of ζ̇ (one component per arm planar, three spatial)
    pub a: usize,
    pub d: usize,
    pub intervals: usize,
    /// w of docs/model.md §6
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
}

/// What a [`Transcription`]'s evaluations keep for later ones at the same point: the SQP asks
/// for the Hessian at the x it has just linearized at, which needs the same point evaluations,
/// and for the convexified Hessian right after the exact one, which needs the same blocks.
#[derive(Default)]
pub struct Workspace {
    /// the points' values and θ-Jacobians of the last linearization, and its x
    jets: Option<(Vec<f64>, Vec<PointEval>)>,
    /// the exact Hessian blocks of the last Hessian, keyed by (x, y, z)
    curvature: Option<(Vec<f64>, Vec<nalgebra::DMatrix<f64>>)>,
}

impl<'a, 'p> Transcription<'a, 'p> {
    pub fn new(
        problem: &'a Problem<'p>,
        intervals: usize,
        degree: usize,
        margins: Margins,
    ) -> Transcription<'a, 'p> {
        let sc = problem.scenario;
        let lgr = Lgr::new(degree);
        let intervals = intervals.max(1);
        let t = problem.horizon;
        let mesh: Vec<f64> = (0..=intervals)
            .map(|k| if k == intervals { t } else { t * k as f64 / intervals as f64 })
            .collect();
        let limits: Vec<Option<(f64, f64)>> = sc
            .joint_limits
            .iter()
            .map(|l| l.map(|(lo, hi)| (lo + margins.angle, hi - margins.angle)))
            .collect();
        let rate_limit = sc
            .optimal
            .joint_rate_limit
            .filter(|_| !margins.without_rates)
            .map(|l| (l - margins.rate).max(0.0));
        let mut tr = Transcription {
            problem,
            d: lgr.degree(),
            lgr,
            mesh,
            n: problem.robot.n_joints(),
            a: problem.zeta_len(),
            intervals,
            smoothing: super::smoothing_weight(problem),
            theta0: sc.initial.joint_angles.clone(),
            zeta_bound: sc.optimal.zeta_bound,
            limits,
            rate_limit,
            rows: Vec::new(),
            structure: sparsity::empty(),
            ke_vars: Vec::new(),
        };
        tr.ke_vars = (0..tr.intervals * tr.d).map(|p| tr.list_ke_block_vars(p)).collect();
        tr.rows = tr.list_rows();
        tr.structure = tr.build_structure();
        tr
    }
}

impl Nlp for Transcription<'_, '_> {
    type Workspace = Workspace;

    fn workspace(&self) -> Workspace {
        Workspace::default()
    }

    fn structure(&self) -> &QpStructure {
        &self.structure
    }

    fn values(&self, x: &[f64], out: &mut Values) -> bool {
        self.evaluate(x, evaluate::Order::Values, out, None).is_some()
    }

    fn linearize(
        &self,
        x: &[f64],
        curvature: Curvature,
        ws: &mut Workspace,
        out: &mut Linearization,
    ) -> bool {
        let order = match curvature {
            Curvature::None => evaluate::Order::First,
            Curvature::GaussNewton => evaluate::Order::GaussNewton,
        };
        let Linearization { values, grad, a_eq, a_in, gauss_newton } = out;
        let derivatives = evaluate::Derivatives { grad, a_eq, a_in, gauss_newton };
        match self.evaluate(x, order, values, Some(derivatives)) {
            Some(evals) => {
                ws.jets = Some((x.to_vec(), evals));
                true
            }
            None => false,
        }
    }

    fn hessian(
        &self,
        x: &[f64],
        y: &[f64],
        z: &[f64],
        convex: bool,
        ws: &mut Workspace,
        out: &mut Vec<f64>,
    ) -> bool {
        self.lagrangian_hessian(x, y, z, convex, ws, out).is_some()
    }

    fn project(&self, x: &[f64]) -> Option<Vec<f64>> {
        let spline = self.spline(x);
        let law = SplineLaw(&spline);
        let thetas =
            super::integrate_with_step(self.problem, &law, &self.times(), PROJECTION_STEP).ok()?;
        Some(self.pack(&spline, &thetas))
    }

    fn describe_inequality(&self, row: usize) -> String {
        let Some(&(r, bound)) = self.rows.get(row / 2) else {
            return format!("inequality {row}");
        };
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
