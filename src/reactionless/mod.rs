//! The reactionless core shared by every planner (physics.md §3–5): the task reference of
//! eqs. (10)–(11), coordinate partitioning (eqs. 7–9, 14), the singularity measures, and the
//! drift-free integration that turns a ζ̇ law into a sampled plan.

pub mod integrate;
pub mod partition;
pub mod reference;
pub mod sample;

use crate::error::{Error, Result};
use crate::model::{Kinematics, Model, Scalar};
use crate::scenario::Scenario;

pub use integrate::{Integrated, MAX_JOINT_STEP, MAX_STEP, Stepping, integrate, integrate_each, integrate_times};
pub use partition::{Affine, Extent, Partition, PartitionFailure, affine_rates, jacobian_ratio, partition};
pub use reference::Quintic;
pub use sample::{CAPTURE_TOLERANCE, check_capture, plan_law, sample_integrated, sample_plan};

/// How a planner chooses ζ̇ at each instant. Generic in the scalar so the same law yields exact
/// time derivatives (θ̈) when evaluated on dual numbers. `Sync`: the samples of a plan are taken in
/// parallel.
pub trait ZetaLaw: Sync {
    /// ζ̇ at time `t` for the configuration whose affine rate map is `affine`.
    fn zeta<D: Scalar>(&self, problem: &Problem, affine: &Affine<D>, t: D) -> Vec<D>;

    /// ζ̇ at time `t` written into `zeta` when the law does not look at the configuration
    /// (open-loop laws: the nominal constant, the optimal spline); the core then forms θ̇ for that
    /// ζ̇ directly, one solve with J_g instead of the affine map's 1 + A. False (the default, and
    /// `zeta` untouched) for feedback laws.
    fn open_loop_into<D: Scalar>(&self, _t: D, _zeta: &mut Vec<D>) -> bool {
        false
    }
}

/// A scenario prepared for planning: the model, the fixed base attitude, the fixed system CoM
/// and the task reference of every end-effector coordinate.
#[derive(Debug, Clone)]
pub struct Problem<'a> {
    pub scenario: &'a Scenario,
    pub model: &'a Model,
    /// rad, the base attitude, constant along a reactionless motion
    pub phi0: f64,
    /// m, the system CoM (inertial), fixed for all time
    pub r_c: [f64; 2],
    /// eq. (10) per coordinate: [arm 1 x, arm 1 y, arm 2 x, …]
    pub reference: Vec<Quintic>,
    /// 1/s, K of the drift-free tracking law
    pub gain: f64,
    /// s
    pub horizon: f64,
    /// output rows
    pub samples: usize,
}

impl<'a> Problem<'a> {
    pub fn new(scenario: &'a Scenario) -> Problem<'a> {
        let model = &scenario.model;
        let phi0 = scenario.initial.base_attitude;
        let kin = Kinematics::<f64>::new(model, phi0, &scenario.initial.joint_angles);
        let p0 = scenario.initial.base_position;
        let r_c = [p0[0] + kin.rho_c[0], p0[1] + kin.rho_c[1]];
        let horizon = scenario.plan.horizon;
        let mut reference = Vec::with_capacity(2 * model.n_arms());
        for k in 0..model.n_arms() {
            for axis in 0..2 {
                reference.push(Quintic::new(
                    p0[axis] + kin.ee[k][axis],
                    scenario.target.grapple[k][axis],
                    0.0,
                    scenario.target.capture_velocity[k][axis],
                    horizon,
                ));
            }
        }
        Problem {
            scenario,
            model,
            phi0,
            r_c,
            reference,
            gain: scenario.plan.feedback_gain,
            horizon,
            samples: scenario.plan.samples,
        }
    }

    /// Output sample times t_i = i·T/(samples − 1).
    pub fn sample_time(&self, i: usize) -> f64 {
        if i + 1 == self.samples { self.horizon } else { self.horizon * i as f64 / (self.samples - 1) as f64 }
    }

    /// All output sample times.
    pub fn sample_times(&self) -> Vec<f64> {
        (0..self.samples).map(|i| self.sample_time(i)).collect()
    }

    /// Independent velocities ṫ^i = ẋ_ref(t) + K (x_ref(t) − x_e(θ)) (physics.md §5).
    pub fn independent<D: Scalar>(&self, kin: &Kinematics<D>, t: D, v: &mut Vec<D>) {
        v.clear();
        for (j, q) in self.reference.iter().enumerate() {
            let (k, axis) = (j / 2, j % 2);
            let x_e = kin.ee[k][axis] - kin.rho_c[axis] + self.r_c[axis];
            v.push(q.velocity(t) + (q.position(t) - x_e) * self.gain);
        }
    }

    /// The partitioning at (θ, t).
    pub fn partition<D: Scalar>(&self, theta: &[D], t: D) -> std::result::Result<Partition<D>, PartitionFailure> {
        partition(self.model, D::c(self.phi0), theta, |kin, v| self.independent(kin, t, v))
    }

    /// The partitioning at (θ, t) in place of `part`'s (its storage reused), to the given extent.
    pub fn partition_into<D: Scalar>(
        &self,
        part: &mut Partition<D>,
        theta: &[D],
        t: D,
        extent: Extent,
    ) -> std::result::Result<(), PartitionFailure> {
        part.update(self.model, D::c(self.phi0), theta, |kin, v| self.independent(kin, t, v), extent)
    }

    /// The affine rate map at (θ, t).
    pub fn affine<D: Scalar>(&self, theta: &[D], t: D) -> std::result::Result<Affine<D>, PartitionFailure> {
        Ok(self.partition(theta, t)?.affine())
    }

    /// The partitioning, ζ̇ and θ̇ under a law at (θ, t). An open-loop law's θ̇ is
    /// J_g⁺(ṫ_e⁰ + Pζ̇) ([`Partition::rates`]); a feedback law's is b + Gζ̇ from the affine map it
    /// chose ζ̇ on (the two agree to round-off).
    pub fn rates<D: Scalar, L: ZetaLaw>(
        &self,
        law: &L,
        theta: &[D],
        t: D,
    ) -> std::result::Result<(Partition<D>, Vec<D>, Vec<D>), PartitionFailure> {
        let mut part = Partition::empty();
        let (mut dq, mut zeta) = (Vec::new(), Vec::new());
        self.rates_into(law, theta, t, &mut part, &mut dq, &mut zeta, Extent::Full)?;
        Ok((part, zeta, dq))
    }

    /// [`Problem::rates`] in place of `part`, `dq` and `zeta` (their storage reused). With
    /// [`Extent::Rates`] an open-loop law's partition is formed for the rates only (an
    /// integration stage); a feedback law, which chooses ζ̇ on the affine map and the inertia,
    /// always gets the whole one.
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
            part.rates_into(zeta, dq);
            return Ok(());
        }
        self.partition_into(part, theta, t, Extent::Full)?;
        let affine = std::mem::take(part).affine();
        *zeta = law.zeta(self, &affine, t);
        *dq = affine.rates(zeta);
        *part = affine.part;
        Ok(())
    }
}

/// Watches both singularities of physics.md §4 along an integration: the scale-free measures
/// σ_min(J_g)/σ_max(J_g) and |Ĩ^d|/|Ĩ_be| against `plan.jacobian_threshold` and
/// `plan.dependent_threshold` at every step, and — because a path can cross a singularity
/// between two steps while both measures stay well above any threshold at the steps — a change
/// of sign of det J_g (square J_g) or of the scalar Ĩ^d (one arm) between consecutive steps.
///
/// The Jacobian measure is bounded, not computed, at almost every step: bounds σ_lo ≤ σ_min and
/// σ_max ≤ σ_hi are taken at an anchor configuration J_a ([`partition::singular_value_bounds`]),
/// and by Weyl's inequality (|σ_i(J) − σ_i(J_a)| ≤ ‖J − J_a‖₂ ≤ ‖J − J_a‖_F) a later J has
/// σ_min/σ_max ≥ (σ_lo − Δ)/(σ_hi + Δ) with Δ = ‖J − J_a‖_F, which costs one pass over J. Only
/// when that falls below the threshold are the bounds re-taken at the present J (and, if they
/// are still too low, the exact ratio computed), so the verdict is the exact ratio's, always.
#[derive(Debug, Clone, Default)]
pub struct SingularityMonitor {
    det_sign: Option<f64>,
    dep_sign: Option<f64>,
    /// J_a and its singular-value bounds (σ_lo, σ_hi)
    anchor: Option<(Vec<f64>, f64, f64)>,
}

impl SingularityMonitor {
    pub fn new() -> SingularityMonitor {
        SingularityMonitor::default()
    }

    /// σ_min(J_g)/σ_max(J_g) when it may be below `threshold`, None when it certainly is not
    /// (the same verdict as [`partition::jacobian_ratio_below`], mostly from the anchor's bounds).
    fn jacobian_ratio_below(&mut self, jg: &[f64], rows: usize, cols: usize, threshold: f64) -> Option<f64> {
        if let Some((ja, lo, hi)) = &self.anchor {
            let delta = ja.iter().zip(jg).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
            if (lo - delta) / (hi + delta) >= threshold {
                return None;
            }
        }
        match partition::singular_value_bounds(jg, rows, cols) {
            Some((lo, hi)) if lo / hi >= threshold => {
                self.anchor = Some((jg.to_vec(), lo, hi));
                None
            }
            _ => {
                self.anchor = None;
                Some(jacobian_ratio(jg, rows, cols))
            }
        }
    }

    /// Checks the configuration of `affine`, reached at time `t`.
    pub fn check(&mut self, problem: &Problem, affine: &Partition<f64>, t: f64) -> Result<()> {
        use crate::SingularKind::{Dependent, Jacobian};
        let plan = &problem.scenario.plan;
        let n = problem.model.n_joints();
        let ratio = self.jacobian_ratio_below(&affine.jg, 3 * problem.model.n_arms(), n, plan.jacobian_threshold);
        if let Some(ratio) = ratio.filter(|&r| r < plan.jacobian_threshold) {
            let detail = format!(
                "sigma_min(J_g)/sigma_max(J_g) = {ratio:.3e} is below plan.jacobian_threshold = {:.1e}",
                plan.jacobian_threshold
            );
            return Err(Error::Singular { kind: Jacobian, t, detail });
        }
        if affine.dependent_ratio < plan.dependent_threshold {
            let detail = format!(
                "|I_d|/|I_be| = {:.3e} is below plan.dependent_threshold = {:.1e}",
                affine.dependent_ratio, plan.dependent_threshold
            );
            return Err(Error::Singular { kind: Dependent, t, detail });
        }
        if let (Some(prev), Some(now)) = (self.det_sign, affine.det_sign)
            && prev != now
        {
            let detail = "det(J_g) changed sign within the step ending here: the path crossed a singular configuration".to_string();
            return Err(Error::Singular { kind: Jacobian, t, detail });
        }
        let dep_sign = affine.dependent_sign();
        if let (Some(prev), Some(now)) = (self.dep_sign, dep_sign)
            && prev != now
        {
            let detail = "I_d changed sign within the step ending here: the path crossed a dependent singularity".to_string();
            return Err(Error::Singular { kind: Dependent, t, detail });
        }
        self.det_sign = affine.det_sign;
        self.dep_sign = dep_sign;
        Ok(())
    }
}

/// The error for a partitioning that could not be formed at all at time `t` (an exactly
/// singular J_g or a vanished Ĩ^d).
pub fn partition_error(failure: PartitionFailure, t: f64) -> Error {
    let (kind, detail) = match failure {
        PartitionFailure::Jacobian => (crate::SingularKind::Jacobian, "J_g is exactly singular"),
        PartitionFailure::Dependent => (crate::SingularKind::Dependent, "I_d vanished"),
    };
    Error::Singular { kind, t, detail: detail.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Along paths of matrices that drift slowly, jump, and run into a singular matrix, the
    /// anchored Weyl bound gives the verdict of the direct bound-then-exact check at every step.
    #[test]
    fn the_anchored_jacobian_bound_gives_the_direct_verdict_at_every_step() {
        let mut seed = 0x9e3779b97f4a7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for (rows, cols) in [(6, 6), (6, 7), (3, 3)] {
            let len = rows * cols;
            let start: Vec<f64> = (0..len).map(|_| next()).collect();
            // the end matrix has its last row equal to its first: exactly singular
            let mut end: Vec<f64> = (0..len).map(|_| next()).collect();
            for c in 0..cols {
                end[(rows - 1) * cols + c] = end[c];
            }
            for threshold in [1e-4, 1e-2, 0.1] {
                let mut monitor = SingularityMonitor::new();
                let (mut carried, mut below) = (0, 0);
                for step in 0..=2000 {
                    let s = step as f64 / 2000.0;
                    let mut j: Vec<f64> = start.iter().zip(&end).map(|(a, b)| a + s * (b - a)).collect();
                    if step % 500 == 250 {
                        // a jump the anchor must not survive
                        j.iter_mut().for_each(|x| *x *= -3.0);
                    }
                    let direct = partition::jacobian_ratio_below(&j, rows, cols, threshold).filter(|&r| r < threshold);
                    let via = monitor.jacobian_ratio_below(&j, rows, cols, threshold).filter(|&r| r < threshold);
                    assert_eq!(via.is_some(), direct.is_some(), "{rows}x{cols}, threshold {threshold:e}, step {step}");
                    if let (Some(a), Some(b)) = (via, direct) {
                        assert_eq!(a, b);
                        below += 1;
                    }
                    // carried: the anchor was not re-taken here
                    carried += usize::from(monitor.anchor.as_ref().is_some_and(|(ja, _, _)| *ja != j));
                }
                // the path ends singular, so the check must fire; and far above the threshold
                // (ratios 0.01 to 0.12 here) the anchor carries most steps
                assert!(below > 0, "{rows}x{cols}: never below {threshold:e}");
                if threshold == 1e-4 {
                    assert!(carried > 1000, "{rows}x{cols}: the anchor carried {carried} steps only");
                }
            }
        }
    }
}
