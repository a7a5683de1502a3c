//! The reactionless core shared by every planner (docs/model.md §3–5): the task reference of
//! eqs. (10)–(11), the reactionless law in joint space (eqs. 7–9, 14), the singularity measures,
//! and the drift-free integration that turns a ζ̇ law into a sampled plan.

pub mod implicit;
pub mod integrate;
pub mod null_basis;
pub mod partition;
pub mod reference;
pub mod rows;
pub mod sample;

use crate::error::{Error, Result};
use crate::linalg::{Lu, Size, least_eigen_floor, with_f64_scratch, with_scratch, with_sizes};
use crate::model::{Attitude, Robot, RobotData, RobotModel, Scalar};
use crate::scenario::Scenario;
use crate::trajectory::Space;

pub use integrate::{
    Integrated, MAX_JOINT_STEP, MAX_STEP, Stepping, integrate, integrate_each, integrate_times,
};
pub use null_basis::NullReference;
pub use partition::{Affine, ControlKind, Extent, InertiaScratch, Partition, PartitionFailure};
pub use reference::Quintic;
pub use rows::Rows;
pub use sample::{
    CAPTURE_TOLERANCE, check_capture, plan_law, plan_law_into, sample_integrated, sample_plan,
};

/// How a planner chooses ζ̇ at each instant. Generic in the scalar so the same law yields exact
/// time derivatives (θ̈) when evaluated on dual numbers. `Sync`: the samples of a plan are taken in
/// parallel.
///
/// An open-loop law (the nominal constant, the optimal spline) gives ζ̇ as a function of time
/// ([`ZetaLaw::open_loop_into`]) and θ̇ follows from the partition's ζ̇ law. A feedback law (the
/// local minimum) looks at the configuration and sets θ̇ itself ([`ZetaLaw::feedback`]).
pub trait ZetaLaw: Sync {
    /// ζ̇ at time `t` written into `zeta` for an open-loop law; false (the default, and `zeta`
    /// untouched) for a feedback law.
    fn open_loop_into<D: Scalar>(&self, _t: D, _zeta: &mut Vec<D>) -> bool {
        false
    }

    /// A feedback law's ζ̇ and θ̇ at the configuration of `part` (formed to the caller's extent,
    /// and with H where the model's inner products read it:
    /// [`crate::model::RobotModel::reads_joint_inertia`]).
    /// The default serves open-loop laws: their ζ̇ through the partition's law.
    fn feedback<D: Scalar>(
        &self,
        _problem: &Problem,
        part: &Partition<D>,
        t: D,
        zeta: &mut Vec<D>,
        dq: &mut Vec<D>,
    ) -> std::result::Result<(), PartitionFailure> {
        self.open_loop_into(t, zeta);
        part.rates_into(zeta, dq)
    }

    /// Whether ζ̇ fixes the motion, so that a degenerate ζ̇ law (W = J_ω N losing rank) stops
    /// this law. True for open-loop laws; the local minimum sets the null-space motion directly.
    fn needs_zeta_law(&self) -> bool {
        true
    }
}

/// The partitioning, ζ̇ and θ̇ under a law at one configuration ([`Problem::rates`]).
pub type LawRates<D> = (Partition<D>, Vec<D>, Vec<D>);

/// How ζ̇ sets the null-space motion of a problem (docs/planners.md "The reactionless law").
#[derive(Debug, Clone, Default, PartialEq)]
pub enum Control {
    /// The paper's ζ̇ of eq. (9).
    #[default]
    Zeta,
    /// Coordinates on a reference null-space basis B(t) ([`ControlKind::Basis`]).
    Reference(std::sync::Arc<NullReference>),
}

/// A scenario prepared for planning: the model, the fixed base attitude, the fixed system CoM
/// and the task reference of every end-effector coordinate.
#[derive(Debug, Clone)]
pub struct Problem<'a> {
    pub scenario: &'a Scenario,
    pub robot: &'a Robot,
    /// the base attitude, constant along a reactionless motion
    pub attitude: Attitude,
    /// m, the system CoM (inertial), fixed for all time (z = 0 for a planar robot)
    pub r_c: [f64; 3],
    /// eq. (10) per coordinate: [arm 1 x, arm 1 y, (arm 1 z,) arm 2 x, …], `dims().lin` per arm
    pub reference: Vec<Quintic>,
    /// 1/s, K of the drift-free tracking law
    pub gain: f64,
    /// s
    pub horizon: f64,
    /// output rows
    pub samples: usize,
    /// how ζ̇ sets the null-space motion ([`Control::Zeta`] unless a planner chooses otherwise)
    pub control: Control,
    /// the rows of C and J_ω the law uses, selected once at the start ([`Rows::select`])
    pub rows: std::sync::Arc<Rows>,
}

impl<'a> Problem<'a> {
    pub fn new(scenario: &'a Scenario) -> Problem<'a> {
        let robot = &scenario.robot;
        let attitude = scenario.initial.attitude;
        let mut data = robot.empty_data::<f64>();
        robot.update(&mut data, &attitude, &scenario.initial.joint_angles, false);
        let p0 = scenario.initial.base_position;
        let com = robot.system_com(&data);
        let r_c = [p0[0] + com[0], p0[1] + com[1], p0[2] + com[2]];
        let rows =
            std::sync::Arc::new(Rows::select(robot, &attitude, &scenario.initial.joint_angles));
        let horizon = scenario.plan.horizon;
        let lin = robot.dims().lin;
        let mut reference = Vec::with_capacity(lin * robot.n_arms());
        for k in 0..robot.n_arms() {
            let grasp = robot.grasp_point(&data, k);
            for axis in 0..lin {
                reference.push(Quintic::new(
                    p0[axis] + grasp[axis],
                    scenario.target.grapple[k][axis],
                    0.0,
                    scenario.target.capture_velocity[k][axis],
                    horizon,
                ));
            }
        }
        Problem {
            scenario,
            robot,
            attitude,
            r_c,
            reference,
            gain: scenario.plan.feedback_gain,
            horizon,
            samples: scenario.plan.samples,
            control: Control::Zeta,
            rows,
        }
    }

    /// Refuses a task the law's rows cannot carry out (exit 2, naming the key): motion asked
    /// along a task row of C that is dependent by construction, or a `plan.zeta` component on a
    /// vanishing row of J_ω ([`Rows::check_task`]).
    pub fn check_rows(&self) -> Result<()> {
        if self.rows.is_all() {
            return Ok(());
        }
        let sc = self.scenario;
        // each grasp point's start: the task reference at t = 0 (eq. 10's x_i)
        let lin = self.robot.dims().lin;
        let start: Vec<[f64; 3]> = self
            .reference
            .chunks_exact(lin)
            .map(|arm| {
                let mut p = [0.0; 3];
                p.iter_mut().zip(arm).for_each(|(x, q)| *x = q.position(0.0));
                p
            })
            .collect();
        self.rows.check_task(
            &start,
            &sc.target.grapple,
            &sc.target.capture_velocity,
            &sc.plan.zeta,
            CAPTURE_TOLERANCE,
        )
    }

    /// The same problem with ζ̇ setting the null-space motion as `control` says.
    pub fn with_control(&self, control: Control) -> Problem<'a> {
        Problem { control, ..self.clone() }
    }

    /// Output sample times t_i = i·T/(samples − 1).
    pub fn sample_time(&self, i: usize) -> f64 {
        if i + 1 == self.samples {
            self.horizon
        } else {
            self.horizon * i as f64 / (self.samples - 1) as f64
        }
    }

    /// All output sample times.
    pub fn sample_times(&self) -> Vec<f64> {
        (0..self.samples).map(|i| self.sample_time(i)).collect()
    }

    /// Independent velocities ṫ^i = ẋ_ref(t) + K (x_ref(t) − x_e(θ)) (docs/model.md §5).
    pub fn independent<D: Scalar>(&self, data: &RobotData<D>, t: D, v: &mut Vec<D>) {
        v.clear();
        let lin = self.robot.dims().lin;
        let com = self.robot.system_com(data);
        for (k, arm) in self.reference.chunks_exact(lin).enumerate() {
            let grasp = self.robot.grasp_point(data, k);
            for (axis, q) in arm.iter().enumerate() {
                let x_e = grasp[axis] - com[axis] + self.r_c[axis];
                v.push(q.velocity(t) + (q.position(t) - x_e) * self.gain);
            }
        }
    }

    /// The kind of frame columns the plan's rows have.
    pub fn space(&self) -> Space {
        if self.robot.dims().ang == 1 { Space::Planar } else { Space::Spatial }
    }

    /// Z, the length of the law's ζ̇: the robot's angular rows per arm times the arms, less
    /// the rows of J_ω that vanish by construction ([`Rows`]).
    pub fn zeta_len(&self) -> usize {
        self.rows.zeta_len()
    }

    /// The partitioning at (θ, t).
    pub fn partition<D: Scalar>(
        &self,
        theta: &[D],
        t: D,
    ) -> std::result::Result<Partition<D>, PartitionFailure> {
        let mut part = Partition::empty();
        self.partition_into(&mut part, theta, t, Extent::Full)?;
        Ok(part)
    }

    /// The partitioning at (θ, t) in place of `part`'s (its storage reused), to the given extent.
    pub fn partition_into<D: Scalar>(
        &self,
        part: &mut Partition<D>,
        theta: &[D],
        t: D,
        extent: Extent,
    ) -> std::result::Result<(), PartitionFailure> {
        match &self.control {
            Control::Zeta => self.partition_into_for(part, theta, t, extent, None),
            Control::Reference(reference) => {
                // the offset of this control is the motion of least kinetic energy, whose inner
                // products need H where the model reads them from it
                let basis = reference.at(t);
                let extent = if self.robot.reads_joint_inertia() { Extent::Full } else { extent };
                self.partition_into_for(part, theta, t, extent, Some(&basis))
            }
        }
    }

    /// [`Problem::partition_into`] for the paper's ζ̇ law (`basis` None) or a given basis B.
    pub fn partition_into_for<D: Scalar>(
        &self,
        part: &mut Partition<D>,
        theta: &[D],
        t: D,
        extent: Extent,
        basis: Option<&[D]>,
    ) -> std::result::Result<(), PartitionFailure> {
        part.update(
            self.robot,
            &self.attitude,
            &self.rows,
            theta,
            |data, v| self.independent(data, t, v),
            extent,
            basis,
        )
    }

    /// The affine rate map at (θ, t).
    pub fn affine<D: Scalar>(
        &self,
        theta: &[D],
        t: D,
    ) -> std::result::Result<Affine<D>, PartitionFailure> {
        self.partition(theta, t)?.affine()
    }

    /// The partitioning, ζ̇ and θ̇ under a law at (θ, t).
    pub fn rates<D: Scalar, L: ZetaLaw>(
        &self,
        law: &L,
        theta: &[D],
        t: D,
    ) -> std::result::Result<LawRates<D>, PartitionFailure> {
        let mut part = Partition::empty();
        let (mut dq, mut zeta) = (Vec::new(), Vec::new());
        self.rates_into(law, theta, t, &mut part, &mut dq, &mut zeta, Extent::Full)?;
        Ok((part, zeta, dq))
    }

    /// [`Problem::rates`] in place of `part`, `dq` and `zeta` (their storage reused). With
    /// [`Extent::Rates`] the partition is formed for the rates only (an integration stage),
    /// but for a feedback law on a model whose kinetic-energy inner products read H.
    // the workspace and the two output buffers are separate arguments so that callers keep
    // each where it lives (an RK4 stage's rates, a sample's dual buffers)
    #[allow(clippy::too_many_arguments)]
    pub fn rates_into<D: Scalar, L: ZetaLaw>(
        &self,
        law: &L,
        theta: &[D],
        t: D,
        part: &mut Partition<D>,
        dq: &mut Vec<D>,
        zeta: &mut Vec<D>,
        extent: Extent,
    ) -> std::result::Result<(), PartitionFailure> {
        if law.open_loop_into(t, zeta) {
            self.partition_into(part, theta, t, extent)?;
            return part.rates_into(zeta, dq);
        }
        // a feedback law (the local minimum) reads the KE's inner products, formed from H where
        // the model reads it
        let extent = if self.robot.reads_joint_inertia() { Extent::Full } else { extent };
        self.partition_into(part, theta, t, extent)?;
        law.feedback(self, part, t, zeta, dq)
    }
}

/// Watches the singularities that are real (docs/planners.md "Singularities"), each through its
/// scale-free measure against its threshold:
/// * `singular_jacobian`: an arm's attitude-fixed linear rows, row-scaled, σ_min/σ_max below
///   `plan.jacobian_threshold` (a stretched or folded arm);
/// * `singular_dependent`: the row-scaled C = [J_v; Ĩ_bm], σ_min/σ_max below
///   `plan.dependent_threshold` while the arms' rows are not;
/// * `degenerate_zeta_law`: σ_min(J_ω N)/σ_max(J_ω) below `plan.zeta_law_threshold`, only for
///   a law whose ζ̇ fixes the motion under [`ControlKind::Zeta`].
///
/// [`SingularityMonitor::check_stage`] checks the measures (every integration stage);
/// [`SingularityMonitor::check`] also follows the signs of the determinants that change sign on
/// ordinary paths (every step): det(J_ω N) when W is square (d = A), with N carried continuously
/// (the orientation of each new basis against the last one's), and det C when C is square (d = 0).
#[derive(Debug, Clone)]
pub struct SingularityMonitor {
    /// the last step's basis N (d = A only; empty before the first) and the sign of det(J_ω N)
    /// for the continuous basis
    null: Vec<f64>,
    orientation: f64,
    hand_sign: Option<f64>,
    constraint_sign: Option<f64>,
    /// storage: this step's basis, and the factors of the small determinants
    now: Vec<f64>,
    lu: Lu<f64>,
}

impl Default for SingularityMonitor {
    fn default() -> SingularityMonitor {
        SingularityMonitor {
            null: Vec::new(),
            orientation: 1.0,
            hand_sign: None,
            constraint_sign: None,
            now: Vec::new(),
            lu: Lu::empty(),
        }
    }
}

impl SingularityMonitor {
    pub fn new() -> SingularityMonitor {
        SingularityMonitor::default()
    }

    /// The three measures at the configuration of `part`, reached at time `t`.
    pub fn check_stage<D: Scalar>(
        problem: &Problem,
        part: &Partition<D>,
        t: f64,
        zeta_law: bool,
    ) -> Result<()> {
        let (n, m) = (part.n_joints(), part.constraint_factor().1);
        with_sizes!(n, m, Self::check_stage_sized(problem, part, t, zeta_law, n, m))
    }

    #[inline(always)]
    fn check_stage_sized<D: Scalar>(
        problem: &Problem,
        part: &Partition<D>,
        t: f64,
        zeta_law: bool,
        n: impl Size,
        m: impl Size,
    ) -> Result<()> {
        use crate::SingularKind::{Dependent, Jacobian, ZetaLaw};
        let plan = &problem.scenario.plan;
        for k in 0..problem.robot.n_arms() {
            if let Some(ratio) = part.arm_ratio_below_sized(k, m, plan.jacobian_threshold) {
                let detail = format!(
                    "arm {}: sigma_min/sigma_max of its attitude-fixed linear rows = {ratio:.3e} is below \
                     plan.jacobian_threshold = {} (the arm is stretched or folded)",
                    k + 1,
                    threshold_text(plan.jacobian_threshold)
                );
                return Err(Error::Singular { kind: Jacobian, t, detail });
            }
        }
        if let Some(ratio) = constraint_ratio_below_sized(part, m, plan.dependent_threshold) {
            let detail = format!(
                "sigma_min/sigma_max of the row-scaled C = [J_v; I_bm] = {ratio:.3e} is below \
                 plan.dependent_threshold = {} (no joint motion that moves the end-effectors as asked is reactionless)",
                threshold_text(plan.dependent_threshold)
            );
            return Err(Error::Singular { kind: Dependent, t, detail });
        }
        if zeta_law
            && part.control() == ControlKind::Zeta
            && let Some(ratio) = hand_ratio_below_sized(part, n, plan.zeta_law_threshold)
        {
            let detail = format!(
                "sigma_min(J_w N)/sigma_max(J_w) = {ratio:.3e} is below plan.zeta_law_threshold = {}: \
                     the null-space motion barely turns the hands, so zeta no longer fixes the motion \
                     (this stops the planners that set the motion through zeta; the local planner is unaffected)",
                threshold_text(plan.zeta_law_threshold)
            );
            return Err(Error::Singular { kind: ZetaLaw, t, detail });
        }
        Ok(())
    }

    /// The measures and the determinant signs at the configuration of `part`, the first stage of
    /// the step that starts at time `t`.
    pub fn check<D: Scalar>(
        &mut self,
        problem: &Problem,
        part: &Partition<D>,
        t: f64,
        zeta_law: bool,
    ) -> Result<()> {
        Self::check_stage(problem, part, t, zeta_law)?;
        if let Some(now) = part.constraint_det_sign() {
            if self.constraint_sign.is_some_and(|prev| prev != now) {
                let detail = "det(C) changed sign within the step ending here: the path crossed a configuration \
                              where no joint motion that moves the end-effector as asked is reactionless"
                    .to_string();
                return Err(Error::Singular { kind: crate::SingularKind::Dependent, t, detail });
            }
            self.constraint_sign = Some(now);
        }
        if zeta_law
            && part.control() == ControlKind::Zeta
            && let Some(det) = part.hand_det_sign(&mut self.lu)
        {
            part.null_values_into(&mut self.now);
            if !self.null.is_empty() {
                self.orientation *=
                    basis_orientation(&self.null, &self.now, part.nullity(), &mut self.lu);
            }
            let now = det * self.orientation;
            if self.hand_sign.is_some_and(|prev| prev != now) {
                let detail = "det(J_w N) changed sign within the step ending here (N carried continuously): \
                                  zeta no longer fixes the motion there (this stops the planners that set the \
                                  motion through zeta; the local planner is unaffected)"
                        .to_string();
                return Err(Error::Singular { kind: crate::SingularKind::ZetaLaw, t, detail });
            }
            std::mem::swap(&mut self.null, &mut self.now);
            self.hand_sign = Some(now);
        }
        Ok(())
    }
}

/// sign det(N_prevᵀ N): +1 when the new basis keeps the last one's orientation (the bases of
/// nearby configurations differ by a near-orthogonal d × d matrix).
fn basis_orientation(prev: &[f64], now: &[f64], d: usize, lu: &mut Lu<f64>) -> f64 {
    let n = now.len() / d.max(1);
    with_scratch(d * d, 0.0, |m| {
        for r in 0..d {
            for c in 0..d {
                m[r * d + c] = (0..n).map(|i| prev[i * d + r] * now[i * d + c]).sum();
            }
        }
        if lu.refactor(m, d) && lu.det() < 0.0 { -1.0 } else { 1.0 }
    })
}

/// σ_min/σ_max of the row-scaled C when it may be below `threshold`, None when it certainly is
/// not. C_s has R's singular values; σ_max ≤ ‖R‖_F and σ_min ≥ 1/‖R⁻¹‖_F settle almost every
/// stage, and only below the threshold is the exact ratio computed.
pub fn constraint_ratio_below<D: Scalar>(part: &Partition<D>, threshold: f64) -> Option<f64> {
    constraint_ratio_below_sized(part, part.constraint_factor().1, threshold)
}

/// [`constraint_ratio_below`] with C's row count `m` as a [`Size`].
#[inline(always)]
pub(crate) fn constraint_ratio_below_sized<D: Scalar>(
    part: &Partition<D>,
    size: impl Size,
    threshold: f64,
) -> Option<f64> {
    let m = size.get();
    let factor = &part.constraint_factor().0[..m * m];
    let r = |i: usize, j: usize| factor[i * m + j].val();
    let hi2: f64 = factor.iter().map(|x| x.val() * x.val()).sum();
    // the closures take the size itself, so that a fixed one stays known inside them
    let inv2 = with_f64_scratch(2 * m, |buf| {
        let (x, inv_diag) = buf.split_at_mut(size.get());
        inverse_frobenius2(factor, size, x, inv_diag)
    });
    let lower = 1.0 / (inv2 * hi2).sqrt();
    if lower >= threshold {
        return None;
    }
    let rr = nalgebra::DMatrix::from_fn(m, m, r);
    let (lo, hi) = sym_extremes((rr.transpose() * &rr).as_slice(), m);
    let ratio = if hi > 0.0 { (lo.max(0.0) / hi).sqrt() } else { 0.0 };
    (!(ratio >= threshold)).then_some(ratio)
}

/// ‖R⁻¹‖_F² of the upper triangular m × m `r` (row-major) by back substitution on the columns of
/// I (column c of R⁻¹ is zero below row c); `x` and `inv_diag` are m-long scratch.
#[inline(always)]
fn inverse_frobenius2<D: Scalar>(
    r: &[D],
    size: impl Size,
    x: &mut [f64],
    inv_diag: &mut [f64],
) -> f64 {
    let m = size.get();
    let (r, x, inv_diag) = (&r[..m * m], &mut x[..m], &mut inv_diag[..m]);
    for (i, d) in inv_diag.iter_mut().enumerate() {
        *d = r[i * m + i].val().recip();
    }
    let mut inv2 = 0.0;
    for c in 0..m {
        x[c] = inv_diag[c];
        inv2 += x[c] * x[c];
        for i in (0..c).rev() {
            let row = &r[i * m + i + 1..=i * m + c];
            let s = row.iter().zip(&x[i + 1..=c]).fold(0.0, |acc, (rij, &xj)| acc - rij.val() * xj);
            x[i] = s * inv_diag[i];
            inv2 += x[i] * x[i];
        }
    }
    inv2
}

/// σ_min(J_ω N)/σ_max(J_ω) when it may be below `threshold`, None when it certainly is not (or
/// when there is no null space, d = 0). λ_max(J_ωJ_ωᵀ) ≤ its trace settles almost every stage.
pub fn hand_ratio_below<D: Scalar>(part: &Partition<D>, threshold: f64) -> Option<f64> {
    hand_ratio_below_sized(part, part.n_joints(), threshold)
}

/// [`hand_ratio_below`] with the joint count `n` as a [`Size`].
#[inline(always)]
pub(crate) fn hand_ratio_below_sized<D: Scalar>(
    part: &Partition<D>,
    n: impl Size,
    threshold: f64,
) -> Option<f64> {
    let ratio = |upper: f64, gw: &[f64], s: usize| {
        let (lo, _) = sym_extremes(gw, s);
        if upper > 0.0 { (lo.max(0.0) / upper).sqrt() } else { 0.0 }
    };
    let (a, d) = (part.zeta_len(), part.nullity());
    let s = d.min(a);
    if s == 0 {
        return None;
    }
    with_f64_scratch(s * s, |gw| {
        part.hand_gram_into(gw);
        let trace: f64 = (0..a).map(|k| part.hand_rate_gram_sized(k, k, n)).sum();
        // beyond 2 × 2, a floor on λ_min first
        if s > 2 && ratio_floor(gw, s, trace) >= threshold {
            return None;
        }
        if ratio(trace, gw, s) >= threshold {
            return None;
        }
        let gj: Vec<f64> = (0..a * a).map(|k| part.hand_rate_gram(k / a, k % a)).collect();
        let exact = ratio(sym_extremes(&gj, a).1, gw, s);
        (!(exact >= threshold)).then_some(exact)
    })
}

/// A floor on a measure √(λ_min(G)/λ): `g` the k × k Gram matrix G (row-major) whose least
/// eigenvalue the measure takes, `hi` a ceiling on the λ it divides by. √(0.999 · 1/tr(G⁻¹) / hi)
/// ([`least_eigen_floor`]; the margin covers the floor's own rounding), 0 when `hi` is not positive.
pub(crate) fn ratio_floor(g: &[f64], k: usize, hi: f64) -> f64 {
    if hi > 0.0 { (0.999 * least_eigen_floor(g, k) / hi).sqrt() } else { 0.0 }
}

/// A threshold as the singularity messages print it: `2.0e-3`, or with all its digits where one
/// decimal would round it (`9.99e-1`, not `1.0e0`).
fn threshold_text(x: f64) -> String {
    let short = format!("{x:.1e}");
    if short.parse::<f64>() == Ok(x) { short } else { format!("{x:e}") }
}

/// The extreme eigenvalues (min, max) of a symmetric k × k matrix (row-major): closed form for
/// k ≤ 2, nalgebra's symmetric eigen-decomposition beyond.
pub(crate) fn sym_extremes(g: &[f64], k: usize) -> (f64, f64) {
    match k {
        0 => (0.0, 0.0),
        1 => (g[0], g[0]),
        2 => {
            let (mean, half) = (0.5 * (g[0] + g[3]), 0.5 * (g[0] - g[3]));
            let rad = (half * half + g[1] * g[2]).max(0.0).sqrt();
            (mean - rad, mean + rad)
        }
        _ => {
            let ev = nalgebra::DMatrix::from_row_slice(k, k, g).symmetric_eigenvalues();
            (ev.min(), ev.max())
        }
    }
}

/// The error for a partitioning, or a ζ̇ law, that could not be formed at all at time `t` (an
/// exactly rank-deficient C or W).
pub fn partition_error(failure: PartitionFailure, t: f64) -> Error {
    use crate::SingularKind::{Dependent, Jacobian, ZetaLaw};
    let (kind, detail) = match failure {
        PartitionFailure::Jacobian => {
            (Jacobian, "an arm's attitude-fixed linear rows are exactly rank-deficient")
        }
        PartitionFailure::Dependent => (Dependent, "C = [J_v; I_bm] is exactly rank-deficient"),
        PartitionFailure::ZetaLaw => {
            (ZetaLaw, "J_w N is exactly rank-deficient: zeta does not fix the motion")
        }
    };
    Error::Singular { kind, t, detail: detail.to_string() }
}
