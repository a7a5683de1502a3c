//! The robot-model interface (docs/architecture.md "Layers", model): what the reactionless
//! core, the planners, the sampling and the metrics read of a robot at one configuration,
//! whatever kind of robot it is.
//!
//! A robot is an immutable model plus scratch data that one configuration's algorithms fill in
//! place ([`RobotModel::update`]). Above this module, the task is counted in rows only
//! ([`Dims`]): `lin` linear rows per arm (the grasp point's coordinates), `ang` angular rows per
//! arm (the components of ζ̇ that belong to it) and `mom` rows of angular momentum. The planar
//! model has (2, 1, 1); a spatial one (3, 3, 3).

use std::fmt;

use num_dual::Dual64;

use super::Model;
use super::dual2::Dual2Sym;
use super::dynamics::inverse_dynamics_into;
use super::jacobian::{constraint_rows_into, generalized_jacobian_into};
use super::kinematics::Kinematics;
use super::momentum::{Inertia, dot, refill};
use super::scalar::Scalar;
use super::spatial::algebra::Mat3;
use super::spatial::by_arms::ArmDual;
use super::spatial::{SpatialData, SpatialModel};

/// The row counts of a robot's task (docs/planners.md "The reactionless law").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dims {
    /// linear task rows per arm: the grasp point's coordinates
    pub lin: usize,
    /// angular rows per arm: the hand's angular velocity components, one ζ̇ component each
    pub ang: usize,
    /// angular-momentum rows: the reactionless constraint Ĩ_bm θ̇ = 0
    pub mom: usize,
}

impl Dims {
    /// The planar robot's rows: x, y per arm; one hand rate per arm; one momentum row.
    pub const PLANAR: Dims = Dims { lin: 2, ang: 1, mom: 1 };
    /// A spatial robot's rows: x, y, z per arm; the hand's ω per arm; three momentum rows.
    pub const SPATIAL: Dims = Dims { lin: 3, ang: 3, mom: 3 };

    /// Rows of J_g per arm: linear, then angular.
    pub fn per_arm(&self) -> usize {
        self.lin + self.ang
    }

    /// Rows of the task constraint C = [J_v; Ĩ_bm] of a robot with `arms` arms: lin·A + mom.
    pub fn constraint_rows(&self, arms: usize) -> usize {
        self.lin * arms + self.mom
    }
}

/// The fixed base attitude a configuration is evaluated at (constant along a reactionless
/// motion).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Attitude {
    /// rad, a planar base's angle φ0
    Angle(f64),
    /// a spatial base's rotation matrix (base frame → inertial)
    Rotation(Mat3),
}

impl Attitude {
    /// The planar angle (for a rotation: its angle about +z, the planar reading of it).
    pub fn angle(&self) -> f64 {
        match *self {
            Attitude::Angle(phi) => phi,
            Attitude::Rotation(r) => r[1][0].atan2(r[0][0]),
        }
    }

    /// The rotation matrix (a planar angle turns about +z).
    pub fn rotation(&self) -> Mat3 {
        match *self {
            Attitude::Angle(phi) => {
                let (s, c) = phi.sin_cos();
                [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
            }
            Attitude::Rotation(r) => r,
        }
    }
}

/// Where [`RobotModel::observe`] writes what a planned instant shows of the robot besides the
/// joints: the rows of trajectory.csv that the model computes (docs/outputs.md), in SI units.
#[derive(Debug)]
pub struct Observation<'a> {
    /// N·m, joint torques of the free-floating inverse dynamics with zero base wrench (n)
    pub tau: &'a mut [f64],
    /// the base frame in the columns of `Space::frame_columns` (docs/outputs.md): planar
    /// [x, y, angle, vx, vy, rate], spatial 13 values (position, quaternion, velocity, ω)
    pub base: &'a mut [f64],
    /// the end-effector frames, arm by arm, in the same columns
    pub ee: &'a mut [f64],
}

/// The configuration and rates of a sampled instant: θ, the rates as dual numbers (θ̇ + ε θ̈)
/// and apart.
#[derive(Debug, Clone, Copy)]
pub struct Rates<'a> {
    pub q: &'a [f64],
    pub dual: &'a [Dual64],
    pub dq: &'a [f64],
    pub ddq: &'a [f64],
}

/// A robot model: its dimensions, and the algorithms of one configuration, each reading the
/// immutable model and the data [`RobotModel::update`] filled.
pub trait RobotModel: Sync {
    /// The scratch one configuration's algorithms fill (reused from configuration to
    /// configuration: its storage is allocated once).
    type Data<D: Scalar>: Clone + fmt::Debug;

    /// n, the length of θ.
    fn n_joints(&self) -> usize;

    /// A, the number of arms.
    fn n_arms(&self) -> usize;

    /// The task's row counts.
    fn dims(&self) -> Dims;

    /// No configuration yet: storage for [`RobotModel::update`].
    fn empty_data<D: Scalar>(&self) -> Self::Data<D>;

    /// Kinematics, momentum coupling and J_g at θ with the base at `attitude`; the joint inertia
    /// H too when `with_h` (otherwise [`RobotModel::joint_inertia`] is empty).
    fn update<D: Scalar>(
        &self,
        data: &mut Self::Data<D>,
        attitude: &Attitude,
        theta: &[D],
        with_h: bool,
    );

    /// The model at θ for the reactionless law's inputs alone ([`RobotModel::constraint_into`],
    /// [`RobotModel::grasp_point`], [`RobotModel::system_com`],
    /// [`RobotModel::joint_ke_from_rates`]), and into `hands` (ang·A × n row-major) rows of J_ω
    /// that equal J_g's angular rows on every reactionless motion (Ĩ_bm θ̇ = 0). J_g and H may be
    /// left unformed. By default the full update (without H) and J_g's angular rows.
    fn update_law<D: Scalar>(
        &self,
        data: &mut Self::Data<D>,
        attitude: &Attitude,
        theta: &[D],
        hands: &mut Vec<D>,
    ) {
        self.update(data, attitude, theta, false);
        let (n, dims) = (self.n_joints(), self.dims());
        let jg = self.generalized_jacobian(data);
        hands.clear();
        for arm in jg.chunks_exact((dims.lin + dims.ang) * n) {
            hands.extend_from_slice(&arm[dims.lin * n..]);
        }
    }

    /// [`RobotModel::update_law`] in second-order numbers over N ≥ n lanes, θ_q the variable of
    /// lane q. `arms` is scratch for a model that forms each arm's own quantities over that
    /// arm's lanes first (the spatial model: `model::spatial::by_arms`). By default the generic
    /// pass over the seeded numbers.
    fn update_law_second<const N: usize, const H: usize>(
        &self,
        data: &mut Self::Data<Dual2Sym<N, H>>,
        arms: &mut Self::Data<ArmDual>,
        attitude: &Attitude,
        theta: &[f64],
        hands: &mut Vec<Dual2Sym<N, H>>,
    ) {
        let _ = arms;
        self.update_law(data, attitude, &seeded(theta), hands);
    }

    /// [`RobotModel::joint_ke_from_rates`] in second-order numbers, `data` and `arms` as
    /// [`RobotModel::update_law_second`] filled them at this configuration. By default from
    /// `data` alone.
    fn joint_ke_second<const N: usize, const H: usize>(
        &self,
        data: &Self::Data<Dual2Sym<N, H>>,
        arms: &Self::Data<ArmDual>,
        theta_dot: &[Dual2Sym<N, H>],
    ) -> Dual2Sym<N, H> {
        let _ = arms;
        self.joint_ke_from_rates(data, theta_dot)
    }

    /// m, arm `k`'s grasp point relative to the base's reference point (the planar base's
    /// CoM), inertial axes (z = 0 for a planar robot).
    fn grasp_point<D: Scalar>(&self, data: &Self::Data<D>, k: usize) -> [D; 3];

    /// m, the system CoM relative to the base's reference point, inertial axes.
    fn system_com<D: Scalar>(&self, data: &Self::Data<D>) -> [D; 3];

    /// J_g with L = 0 and the system CoM fixed substituted: per arm `lin` linear then `ang`
    /// angular rows, each n long (row-major).
    fn generalized_jacobian<'a, D: Scalar>(&self, data: &'a Self::Data<D>) -> &'a [D];

    /// C = [J_v; Ĩ_bm] unscaled into `out` (m × n row-major, m = lin·A + mom): each arm's
    /// attitude-fixed linear rows, then the momentum rows.
    fn constraint_into<D: Scalar>(&self, data: &Self::Data<D>, out: &mut [D]);

    /// H, n × n row-major: the joint inertia of the attitude-fixed, CoM-fixed system (empty
    /// unless the update asked for it).
    fn joint_inertia<'a, D: Scalar>(&self, data: &'a Self::Data<D>) -> &'a [D];

    /// ½ θ̇ᵀ H θ̇ from the bodies' velocities, without H (needs no `with_h`).
    fn joint_ke_from_rates<D: Scalar>(&self, data: &Self::Data<D>, theta_dot: &[D]) -> D;

    /// Whether [`RobotModel::inertia_products`] and [`RobotModel::observe`] read H, so that the
    /// data they are given must come from an update with `with_h`. By default they do.
    fn reads_joint_inertia(&self) -> bool {
        true
    }

    /// u_pᵀ H u_q for the `k` rate vectors of `vectors` (n each, one after another) into `out`
    /// (k × k row-major): the kinetic energy's inner products, twice the KE on the diagonal.
    /// `scratch` is storage. By default from H (data updated with `with_h`): out[p·k + q] =
    /// u_p · (H u_q).
    fn inertia_products<D: Scalar>(
        &self,
        data: &Self::Data<D>,
        vectors: &[D],
        k: usize,
        scratch: &mut Vec<D>,
        out: &mut Vec<D>,
    ) {
        let n = self.n_joints();
        let h = self.joint_inertia(data);
        let zero = D::c(0.0);
        refill(out, k * k, zero);
        refill(scratch, n, zero);
        for (q, uq) in vectors.chunks_exact(n).enumerate() {
            for (x, hr) in scratch.iter_mut().zip(h.chunks_exact(n)) {
                *x = dot(hr, uq);
            }
            for (p, up) in vectors.chunks_exact(n).enumerate() {
                out[p * k + q] = dot(up, scratch);
            }
        }
    }

    /// The torques, base and end-effector motion and kinetic energy of the planned instant
    /// whose data was updated along the motion, at (θ + ε θ̇): `rates` are its dual rates
    /// (real part θ̇, dual part θ̈), `dq` and `ddq` the same apart; `r_c` the fixed system CoM.
    /// Writes the torques and frames into `out` (each slice of its length: n, one frame, A
    /// frames) and returns the kinetic energy (J).
    fn observe(
        &self,
        data: &Self::Data<Dual64>,
        attitude: &Attitude,
        r_c: &[f64],
        rates: Rates,
        out: Observation<'_>,
    ) -> f64;

    /// An upper bound, over all configurations, of arm `k`'s grasp-point speed (m/s) per rad/s
    /// of a bound on every joint rate (docs/planners.md "SQP", the infeasibility certificate).
    fn speed_per_rate(&self, k: usize) -> f64;
}

/// θ as second-order numbers, θ_q the variable of lane q.
pub fn seeded<const N: usize, const H: usize>(theta: &[f64]) -> Vec<Dual2Sym<N, H>> {
    theta.iter().enumerate().map(|(q, &v)| Dual2Sym::variable(v, q)).collect()
}

/// The planar model's data: kinematics, inertia and J_g.
#[derive(Debug, Clone)]
pub struct PlanarData<D> {
    pub kin: Kinematics<D>,
    pub inertia: Inertia<D>,
    /// J_g, 3A × n row-major (rows per arm: v_x, v_y, ω)
    pub jg: Vec<D>,
}

impl RobotModel for Model {
    type Data<D: Scalar> = PlanarData<D>;

    fn n_joints(&self) -> usize {
        Model::n_joints(self)
    }

    fn n_arms(&self) -> usize {
        Model::n_arms(self)
    }

    fn dims(&self) -> Dims {
        Dims::PLANAR
    }

    fn empty_data<D: Scalar>(&self) -> PlanarData<D> {
        PlanarData { kin: Kinematics::empty(), inertia: Inertia::empty(), jg: Vec::new() }
    }

    fn update<D: Scalar>(
        &self,
        data: &mut PlanarData<D>,
        attitude: &Attitude,
        theta: &[D],
        with_h: bool,
    ) {
        data.kin.update(self, D::c(attitude.angle()), theta);
        if with_h {
            data.inertia.update(self, &data.kin);
        } else {
            data.inertia.update_coupling(self, &data.kin);
        }
        generalized_jacobian_into(self, &data.kin, &data.inertia, &mut data.jg);
    }

    fn grasp_point<D: Scalar>(&self, data: &PlanarData<D>, k: usize) -> [D; 3] {
        let [x, y] = data.kin.ee[k];
        [x, y, D::c(0.0)]
    }

    fn system_com<D: Scalar>(&self, data: &PlanarData<D>) -> [D; 3] {
        let [x, y] = data.kin.rho_c;
        [x, y, D::c(0.0)]
    }

    fn generalized_jacobian<'a, D: Scalar>(&self, data: &'a PlanarData<D>) -> &'a [D] {
        &data.jg
    }

    /// The attitude-fixed linear rows are J_g's linear rows with the base-rate term
    /// −ẑ×s_e Ĩ_bm/Ĩ_b taken back out.
    fn constraint_into<D: Scalar>(&self, data: &PlanarData<D>, out: &mut [D]) {
        constraint_rows_into(self, &data.kin, &data.inertia, &data.jg, out);
    }

    fn joint_inertia<'a, D: Scalar>(&self, data: &'a PlanarData<D>) -> &'a [D] {
        &data.inertia.h
    }

    fn joint_ke_from_rates<D: Scalar>(&self, data: &PlanarData<D>, theta_dot: &[D]) -> D {
        data.inertia.joint_ke_from_rates(self, &data.kin, theta_dot)
    }

    /// The inner products and the torques come from the bodies' velocities.
    fn reads_joint_inertia(&self) -> bool {
        false
    }

    fn inertia_products<D: Scalar>(
        &self,
        data: &PlanarData<D>,
        vectors: &[D],
        k: usize,
        scratch: &mut Vec<D>,
        out: &mut Vec<D>,
    ) {
        data.inertia.products_from_rates(self, &data.kin, vectors, k, scratch, out)
    }

    /// The torques are those of the planned, reactionless motion (ω0 = 0); the reported base
    /// rate is ω0 = −Ĩ_bm θ̇/Ĩ_b, at round-off. Base: r0 = r_c − ρ_c, ṙ0 = −ẑ×ρ_c ω0 − J_c θ̇;
    /// end-effector velocities ṫ_e = J_g θ̇, angular rates ω0 + a_e θ̇.
    fn observe(
        &self,
        data: &PlanarData<Dual64>,
        attitude: &Attitude,
        r_c: &[f64],
        rates: Rates,
        out: Observation<'_>,
    ) -> f64 {
        let n = Model::n_joints(self);
        let PlanarData { kin, inertia, jg } = data;
        let Rates { dual: theta_dot, dq, .. } = rates;
        let omega0_d = inertia.base_rate(theta_dot);
        let omega0 = omega0_d.re;
        let (_, joint_ke) = inverse_dynamics_into(self, kin, inertia, 0.0, theta_dot, out.tau);
        let rho_c = [kin.rho_c[0].re, kin.rho_c[1].re];
        let jc_dq = [
            inertia.jc.iter().zip(dq).map(|(c, v)| c[0].re * v).sum::<f64>(),
            inertia.jc.iter().zip(dq).map(|(c, v)| c[1].re * v).sum::<f64>(),
        ];
        out.base.copy_from_slice(&[
            r_c[0] - rho_c[0],
            r_c[1] - rho_c[1],
            attitude.angle(),
            rho_c[1] * omega0 - jc_dq[0],
            -rho_c[0] * omega0 - jc_dq[1],
            omega0,
        ]);
        let te = |row: usize| {
            jg[row * n..(row + 1) * n].iter().zip(dq).fold(0.0, |acc, (j, v)| acc + j.re * v)
        };
        for (k, frame) in out.ee.chunks_exact_mut(6).enumerate() {
            let first = self.offset(k);
            let nk = self.arms[k].links.len();
            let rate = omega0 + dq[first..first + nk].iter().sum::<f64>();
            frame.copy_from_slice(&[
                r_c[0] + kin.ee[k][0].re - rho_c[0],
                r_c[1] + kin.ee[k][1].re - rho_c[1],
                kin.ee_angle[k].re,
                te(3 * k),
                te(3 * k + 1),
                rate,
            ]);
        }
        let coupling = inertia.ibm.iter().zip(dq).fold(0.0, |acc, (x, v)| acc + x.re * v);
        joint_ke + omega0 * (inertia.ib.re * omega0 * 0.5 + coupling)
    }

    /// Along a reactionless motion with the system CoM fixed and ω0 = 0,
    /// x_e,k = r_c + e_k(θ) − Σ_i (m_i/M) ρ_i(θ), all relative to the base CoM, so
    /// ∂x_e,k/∂θ_j = ẑ × [ [j on arm k] (e_k − p_j) − Σ_{i distal of j} (m_i/M)(ρ_i − p_j) ],
    /// p_j the position of joint j. With the triangle inequality,
    /// |∂x_e,k/∂θ_j| ≤ K_kj = [j on arm k] Σ_{l ≥ j} l_l + Σ_{i ≥ j} (m_i/M) (Σ_{j ≤ l < i} l_l + c_i),
    /// summed here over j.
    fn speed_per_rate(&self, k: usize) -> f64 {
        let m_total = self.total_mass();
        let mut sum = 0.0;
        for (a, arm) in self.arms.iter().enumerate() {
            let links = &arm.links;
            for j in 0..links.len() {
                let mut kj = 0.0;
                if a == k {
                    kj += links[j..].iter().map(|l| l.length).sum::<f64>();
                }
                for i in j..links.len() {
                    let reach =
                        links[j..i].iter().map(|l| l.length).sum::<f64>() + links[i].com.abs();
                    kj += links[i].mass / m_total * reach;
                }
                sum += kj;
            }
        }
        sum
    }
}

/// Any robot rpl plans for: the one interface the layers above the model use.
#[derive(Debug, Clone, PartialEq)]
pub enum Robot {
    /// A planar robot of the paper's kind (docs/model.md §1).
    Planar(Model),
    /// A spatial robot read from URDF (docs/spatial.md).
    Spatial(SpatialModel),
}

/// A [`Robot`]'s data.
#[derive(Debug, Clone)]
pub enum RobotData<D> {
    Planar(PlanarData<D>),
    Spatial(SpatialData<D>),
}

impl Robot {
    /// The planar model, when the robot is planar.
    pub fn planar(&self) -> Option<&Model> {
        match self {
            Robot::Planar(model) => Some(model),
            Robot::Spatial(_) => None,
        }
    }

    /// The planar model, mutable, when the robot is planar.
    pub fn planar_mut(&mut self) -> Option<&mut Model> {
        match self {
            Robot::Planar(model) => Some(model),
            Robot::Spatial(_) => None,
        }
    }
}

impl<D> RobotData<D> {
    /// The planar data, when the robot is planar.
    pub fn planar(&self) -> Option<&PlanarData<D>> {
        match self {
            RobotData::Planar(data) => Some(data),
            RobotData::Spatial(_) => None,
        }
    }

    /// The spatial data, when the robot is spatial.
    pub fn spatial(&self) -> Option<&SpatialData<D>> {
        match self {
            RobotData::Spatial(data) => Some(data),
            RobotData::Planar(_) => None,
        }
    }

    /// [`RobotModel::generalized_jacobian`].
    pub fn generalized_jacobian(&self) -> &[D] {
        match self {
            RobotData::Planar(data) => &data.jg,
            RobotData::Spatial(data) => &data.jg,
        }
    }

    /// [`RobotModel::joint_inertia`].
    pub fn joint_inertia(&self) -> &[D] {
        match self {
            RobotData::Planar(data) => &data.inertia.h,
            RobotData::Spatial(data) => &data.inertia.h,
        }
    }
}

impl<D: Scalar> Default for RobotData<D> {
    /// Empty planar data: [`RobotModel::update`] of any robot takes it over.
    fn default() -> Self {
        RobotData::Planar(PlanarData {
            kin: Kinematics::empty(),
            inertia: Inertia::empty(),
            jg: Vec::new(),
        })
    }
}

/// Data updated by one kind of robot and read by another: a bug of the caller, which
/// [`RobotModel::update`] of the robot itself rules out.
fn foreign() -> ! {
    unreachable!("robot data read by a robot of another kind before its update")
}

/// Dispatches `$body` to the model and data of the robot's kind (`$m`, `$d`).
macro_rules! dispatch {
    ($robot:expr, $data:expr, |$m:ident, $d:ident| $body:expr) => {
        match ($robot, $data) {
            (Robot::Planar($m), RobotData::Planar($d)) => $body,
            (Robot::Spatial($m), RobotData::Spatial($d)) => $body,
            _ => foreign(),
        }
    };
}

impl Robot {
    /// Data of another kind (a workspace's default) replaced by this robot's.
    fn fit<D: Scalar>(&self, data: &mut RobotData<D>) {
        let fits = matches!(
            (self, &*data),
            (Robot::Planar(_), RobotData::Planar(_)) | (Robot::Spatial(_), RobotData::Spatial(_))
        );
        if !fits {
            *data = self.empty_data();
        }
    }
}

impl RobotModel for Robot {
    type Data<D: Scalar> = RobotData<D>;

    fn n_joints(&self) -> usize {
        match self {
            Robot::Planar(m) => RobotModel::n_joints(m),
            Robot::Spatial(m) => RobotModel::n_joints(m),
        }
    }

    fn n_arms(&self) -> usize {
        match self {
            Robot::Planar(m) => RobotModel::n_arms(m),
            Robot::Spatial(m) => RobotModel::n_arms(m),
        }
    }

    fn dims(&self) -> Dims {
        match self {
            Robot::Planar(m) => m.dims(),
            Robot::Spatial(m) => m.dims(),
        }
    }

    fn empty_data<D: Scalar>(&self) -> RobotData<D> {
        match self {
            Robot::Planar(m) => RobotData::Planar(m.empty_data()),
            Robot::Spatial(m) => RobotData::Spatial(m.empty_data()),
        }
    }

    /// Data of another kind (a workspace's default) is replaced by this robot's first.
    fn update<D: Scalar>(
        &self,
        data: &mut RobotData<D>,
        attitude: &Attitude,
        theta: &[D],
        with_h: bool,
    ) {
        self.fit(data);
        dispatch!(self, data, |m, d| m.update(d, attitude, theta, with_h))
    }

    fn update_law<D: Scalar>(
        &self,
        data: &mut RobotData<D>,
        attitude: &Attitude,
        theta: &[D],
        hands: &mut Vec<D>,
    ) {
        self.fit(data);
        dispatch!(self, data, |m, d| m.update_law(d, attitude, theta, hands))
    }

    fn update_law_second<const N: usize, const H: usize>(
        &self,
        data: &mut RobotData<Dual2Sym<N, H>>,
        arms: &mut RobotData<ArmDual>,
        attitude: &Attitude,
        theta: &[f64],
        hands: &mut Vec<Dual2Sym<N, H>>,
    ) {
        self.fit(data);
        self.fit(arms);
        match (self, data, arms) {
            (Robot::Planar(m), RobotData::Planar(d), RobotData::Planar(a)) => {
                m.update_law_second(d, a, attitude, theta, hands)
            }
            (Robot::Spatial(m), RobotData::Spatial(d), RobotData::Spatial(a)) => {
                m.update_law_second(d, a, attitude, theta, hands)
            }
            _ => foreign(),
        }
    }

    fn joint_ke_second<const N: usize, const H: usize>(
        &self,
        data: &RobotData<Dual2Sym<N, H>>,
        arms: &RobotData<ArmDual>,
        theta_dot: &[Dual2Sym<N, H>],
    ) -> Dual2Sym<N, H> {
        match (self, data, arms) {
            (Robot::Planar(m), RobotData::Planar(d), RobotData::Planar(a)) => {
                m.joint_ke_second(d, a, theta_dot)
            }
            (Robot::Spatial(m), RobotData::Spatial(d), RobotData::Spatial(a)) => {
                m.joint_ke_second(d, a, theta_dot)
            }
            _ => foreign(),
        }
    }

    fn grasp_point<D: Scalar>(&self, data: &RobotData<D>, k: usize) -> [D; 3] {
        dispatch!(self, data, |m, d| m.grasp_point(d, k))
    }

    fn system_com<D: Scalar>(&self, data: &RobotData<D>) -> [D; 3] {
        dispatch!(self, data, |m, d| m.system_com(d))
    }

    fn generalized_jacobian<'a, D: Scalar>(&self, data: &'a RobotData<D>) -> &'a [D] {
        data.generalized_jacobian()
    }

    fn constraint_into<D: Scalar>(&self, data: &RobotData<D>, out: &mut [D]) {
        dispatch!(self, data, |m, d| m.constraint_into(d, out))
    }

    fn joint_inertia<'a, D: Scalar>(&self, data: &'a RobotData<D>) -> &'a [D] {
        data.joint_inertia()
    }

    fn joint_ke_from_rates<D: Scalar>(&self, data: &RobotData<D>, theta_dot: &[D]) -> D {
        dispatch!(self, data, |m, d| m.joint_ke_from_rates(d, theta_dot))
    }

    fn reads_joint_inertia(&self) -> bool {
        match self {
            Robot::Planar(m) => m.reads_joint_inertia(),
            Robot::Spatial(m) => m.reads_joint_inertia(),
        }
    }

    fn inertia_products<D: Scalar>(
        &self,
        data: &RobotData<D>,
        vectors: &[D],
        k: usize,
        scratch: &mut Vec<D>,
        out: &mut Vec<D>,
    ) {
        dispatch!(self, data, |m, d| m.inertia_products(d, vectors, k, scratch, out))
    }

    fn observe(
        &self,
        data: &RobotData<Dual64>,
        attitude: &Attitude,
        r_c: &[f64],
        rates: Rates,
        out: Observation<'_>,
    ) -> f64 {
        dispatch!(self, data, |m, d| m.observe(d, attitude, r_c, rates, out))
    }

    fn speed_per_rate(&self, k: usize) -> f64 {
        match self {
            Robot::Planar(m) => m.speed_per_rate(k),
            Robot::Spatial(m) => m.speed_per_rate(k),
        }
    }
}
