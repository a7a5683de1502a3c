//! The spatial model behind the robot-model interface ([`RobotModel`], docs/architecture.md
//! "Layers", model): three linear rows per arm (the grasp point's x, y, z), three angular rows
//! per arm (the tip's ω_x, ω_y, ω_z: three ζ̇ components each) and three momentum rows.

use num_dual::Dual64;

use super::SpatialModel;
use super::algebra::{norm, quaternion_of};
use super::by_arms::{self, ArmDual};
use super::dynamics::{inverse_dynamics_from, zero_momentum_twist};
use super::jacobian::{axis_rows_into, generalized_jacobian_into, linear_jacobian_into};
use super::kinematics::SpatialKinematics;
use super::momentum::SpatialInertia;
use crate::model::dual2::Dual2Sym;
use crate::model::robot::{Attitude, Dims, Observation, Rates, RobotModel, seeded};
use crate::model::scalar::Scalar;

/// The spatial model's data: kinematics, inertia, J_g and the attitude-fixed linear task rows.
#[derive(Debug, Clone)]
pub struct SpatialData<D> {
    pub kin: SpatialKinematics<D>,
    pub inertia: SpatialInertia<D>,
    /// J_g, 6A × n row-major (rows per arm: v_x, v_y, v_z, ω_x, ω_y, ω_z)
    pub jg: Vec<D>,
    /// J_v (attitude fixed), 3A × n row-major: C's linear rows
    pub jv: Vec<D>,
}

impl<D: Scalar> SpatialData<D> {
    /// No configuration yet.
    pub fn empty() -> SpatialData<D> {
        SpatialData {
            kin: SpatialKinematics::empty(),
            inertia: SpatialInertia::empty(),
            jg: Vec::new(),
            jv: Vec::new(),
        }
    }
}

impl RobotModel for SpatialModel {
    type Data<D: Scalar> = SpatialData<D>;

    fn n_joints(&self) -> usize {
        SpatialModel::n_joints(self)
    }

    fn n_arms(&self) -> usize {
        SpatialModel::n_arms(self)
    }

    fn dims(&self) -> Dims {
        Dims::SPATIAL
    }

    fn empty_data<D: Scalar>(&self) -> SpatialData<D> {
        SpatialData::empty()
    }

    fn update<D: Scalar>(
        &self,
        data: &mut SpatialData<D>,
        attitude: &Attitude,
        theta: &[D],
        with_h: bool,
    ) {
        let SpatialData { kin, inertia, jg, jv } = data;
        kin.update(self, &attitude.rotation(), theta);
        if with_h {
            inertia.update(self, kin);
        } else {
            inertia.update_coupling(self, kin);
        }
        generalized_jacobian_into(self, kin, inertia, jg);
        linear_jacobian_into(self, kin, inertia, jv);
    }

    /// Kinematics, Ĩ_bm, J_c and J_v only (Ĩ_b⁻¹Ĩ_bm, J_g and H left empty), and the attitude-fixed
    /// angular rows (column j the axis z_j on arm k's chain), which differ from J_g's by
    /// Ĩ_b⁻¹Ĩ_bm θ̇ = 0 on a reactionless motion.
    fn update_law<D: Scalar>(
        &self,
        data: &mut SpatialData<D>,
        attitude: &Attitude,
        theta: &[D],
        hands: &mut Vec<D>,
    ) {
        let SpatialData { kin, inertia, jg, jv } = data;
        kin.update(self, &attitude.rotation(), theta);
        inertia.update_momentum(self, kin);
        linear_jacobian_into(self, kin, inertia, jv);
        jg.clear();
        axis_rows_into(self, kin, hands);
    }

    /// Each arm's own quantities over its own lanes first, then coupled through ρ_c
    /// ([`by_arms`]), when every arm has at most [`by_arms::ARM_LANES`] joints; else the generic
    /// pass.
    fn update_law_second<const N: usize, const H: usize>(
        &self,
        data: &mut SpatialData<Dual2Sym<N, H>>,
        arms: &mut SpatialData<ArmDual>,
        attitude: &Attitude,
        theta: &[f64],
        hands: &mut Vec<Dual2Sym<N, H>>,
    ) {
        if by_arms::serves(self, N) {
            by_arms::update_law(self, data, arms, attitude, theta, hands);
        } else {
            self.update_law(data, attitude, &seeded(theta), hands);
        }
    }

    /// By arms ([`by_arms::joint_ke`]) where [`RobotModel::update_law_second`] went by arms, else
    /// from the bodies' velocities.
    fn joint_ke_second<const N: usize, const H: usize>(
        &self,
        data: &SpatialData<Dual2Sym<N, H>>,
        arms: &SpatialData<ArmDual>,
        theta_dot: &[Dual2Sym<N, H>],
    ) -> Dual2Sym<N, H> {
        if by_arms::serves(self, N) {
            by_arms::joint_ke(self, arms, theta_dot)
        } else {
            self.joint_ke_from_rates(data, theta_dot)
        }
    }

    fn grasp_point<D: Scalar>(&self, data: &SpatialData<D>, k: usize) -> [D; 3] {
        data.kin.ee[k]
    }

    fn system_com<D: Scalar>(&self, data: &SpatialData<D>) -> [D; 3] {
        data.kin.rho_c
    }

    fn generalized_jacobian<'a, D: Scalar>(&self, data: &'a SpatialData<D>) -> &'a [D] {
        &data.jg
    }

    fn constraint_into<D: Scalar>(&self, data: &SpatialData<D>, out: &mut [D]) {
        let rows = data.jv.len();
        out[..rows].copy_from_slice(&data.jv);
        out[rows..rows + data.inertia.ibm.len()].copy_from_slice(&data.inertia.ibm);
    }

    fn joint_inertia<'a, D: Scalar>(&self, data: &'a SpatialData<D>) -> &'a [D] {
        &data.inertia.h
    }

    fn joint_ke_from_rates<D: Scalar>(&self, data: &SpatialData<D>, theta_dot: &[D]) -> D {
        data.inertia.joint_ke_from_rates(self, &data.kin, theta_dot)
    }

    /// The configuration's values in f64 (the Newton–Euler inverse dynamics is written for
    /// f64): τ at the zero-momentum base twist with zero base wrench, the root frame's origin
    /// r_c − ρ_c, its attitude and twist, each grasp point with its tip's attitude, the velocity
    /// J_g θ̇ and the tip's angular velocity, and the kinetic energy.
    fn observe(
        &self,
        _data: &SpatialData<Dual64>,
        attitude: &Attitude,
        r_c: &[f64],
        rates: Rates,
        out: Observation<'_>,
    ) -> f64 {
        let Rates { q, dq, ddq, .. } = rates;
        let kin = SpatialKinematics::new(self, &attitude.rotation(), q);
        let mut inertia = SpatialInertia::empty();
        inertia.update(self, &kin);
        let id = inverse_dynamics_from(self, &kin, &inertia, dq, ddq);
        out.tau.copy_from_slice(&id.tau);
        let mut jg = Vec::new();
        generalized_jacobian_into(self, &kin, &inertia, &mut jg);
        let n = q.len();
        let at = |p: [f64; 3]| [0, 1, 2].map(|i| r_c[i] + p[i] - kin.rho_c[i]);
        let twist = zero_momentum_twist(self, &kin, &inertia, dq);
        let omega0 = [twist[3], twist[4], twist[5]];
        let frame =
            |out: &mut [f64], p: [f64; 3], rot: &_, motion: &mut dyn Iterator<Item = f64>| {
                out[..3].copy_from_slice(&at(p));
                out[3..7].copy_from_slice(&quaternion_of(rot));
                out[7..].iter_mut().zip(motion).for_each(|(o, v)| *o = v);
            };
        frame(out.base, [0.0; 3], &attitude.rotation(), &mut twist.iter().copied());
        let row = |r: usize| jg[r * n..(r + 1) * n].iter().zip(dq).map(|(j, v)| j * v).sum::<f64>();
        for (k, ee) in out.ee.chunks_exact_mut(13).enumerate() {
            frame(ee, kin.ee[k], &kin.ee_rot[k], &mut (0..6).map(|r| row(6 * k + r)));
        }
        inertia.kinetic_energy(omega0, dq)
    }

    /// Along a reactionless motion with the system CoM fixed and ω0 = 0, grasp point k moves
    /// by ∂x_e,k/∂θ_j = [j on arm k] z_j × (e_k − p_j) − Σ_{i distal of j} (m_i/M) z_j × (c_i − p_j).
    /// Every distance from p_j to a point of a distal body is at most the sum of the
    /// configuration-independent segments |p_{l+1} − p_l| to that body plus the point's distance
    /// from the body's origin; the bound sums these over j.
    fn speed_per_rate(&self, k: usize) -> f64 {
        let m_total = self.total_mass();
        let mut sum = 0.0;
        for (a, arm) in self.arms.iter().enumerate() {
            let range = arm.offset..arm.offset + arm.len;
            // |p_{l+1} − p_l|: the translation of joint l + 1's frame in body l + 1
            let segment = |l: usize| norm(self.joints[l + 1].frame.translation);
            let reach = |j: usize, body: usize, point: [f64; 3]| {
                (j + 1..body).map(|l| segment(l - 1)).sum::<f64>() + norm(point)
            };
            for j in range.clone() {
                let mut kj = 0.0;
                if a == k {
                    kj += reach(j, arm.tip_body, arm.grasp);
                }
                for i in j..range.end {
                    let body = &self.bodies[i + 1];
                    kj += body.mass / m_total * reach(j, i + 1, body.com);
                }
                sum += kj;
            }
        }
        sum
    }
}
