//! Forward kinematics (docs/model.md §1): body CoM positions relative to the base CoM, absolute
//! angles, joint positions, end-effector poses, and the body Jacobians they imply.

use super::Model;
use super::scalar::{Scalar, perp};

/// Positions are relative to the base CoM, in inertial axes; angles are absolute.
/// Bodies are numbered 0 = base, then every link of arm 1 base to tip, then arm 2, …
/// (so link body `b ≥ 1` drives joint column `b − 1` of θ).
#[derive(Debug, Clone)]
pub struct Kinematics<D> {
    /// ρ_i: CoM of body i relative to the base CoM
    pub rho: Vec<[D; 2]>,
    /// φ_i: absolute angle of body i
    pub angle: Vec<D>,
    /// proximal joint of each link (index = joint index in θ), relative to the base CoM
    pub joint: Vec<[D; 2]>,
    /// end-effector (tip of the last link) of each arm, relative to the base CoM
    pub ee: Vec<[D; 2]>,
    /// end-effector angle of each arm
    pub ee_angle: Vec<D>,
    /// ρ_c = Σ m_i ρ_i / M: system CoM relative to the base CoM
    pub rho_c: [D; 2],
}

impl<D: Scalar> Kinematics<D> {
    /// Forward kinematics at base attitude `phi0` and joint angles `theta` (length n).
    pub fn new(model: &Model, phi0: D, theta: &[D]) -> Kinematics<D> {
        let mut kin = Kinematics::empty();
        kin.update(model, phi0, theta);
        kin
    }

    /// No bodies yet: storage for [`Kinematics::update`] to fill.
    pub fn empty() -> Kinematics<D> {
        let zero = D::c(0.0);
        Kinematics {
            rho: Vec::new(),
            angle: Vec::new(),
            joint: Vec::new(),
            ee: Vec::new(),
            ee_angle: Vec::new(),
            rho_c: [zero, zero],
        }
    }

    /// Recomputes the kinematics at (`phi0`, `theta`) in place, reusing the storage (the values
    /// are those of [`Kinematics::new`], bit for bit).
    pub fn update(&mut self, model: &Model, phi0: D, theta: &[D]) {
        let n = model.n_joints();
        debug_assert_eq!(theta.len(), n);
        let zero = D::c(0.0);
        let Kinematics { rho, angle, joint, ee, ee_angle, rho_c } = self;
        // every entry is written below
        let a = model.n_arms();
        rho.resize(n + 1, [zero, zero]);
        angle.resize(n + 1, zero);
        joint.resize(n, [zero, zero]);
        ee.resize(a, [zero, zero]);
        ee_angle.resize(a, zero);
        rho[0] = [zero, zero];
        angle[0] = phi0;
        let (s0, c0) = phi0.sin_cos();
        let m_total = model.total_mass();
        let mut mc = [zero, zero];
        let mut i = 0;
        for (k, arm) in model.arms.iter().enumerate() {
            let [mx, my] = arm.mount;
            let mut p = [c0 * mx - s0 * my, s0 * mx + c0 * my];
            let mut phi = phi0 + arm.mount_angle;
            for link in &arm.links {
                phi += theta[i];
                let (s, c) = phi.sin_cos();
                joint[i] = p;
                let r = [p[0] + c * link.com, p[1] + s * link.com];
                mc[0] += r[0] * link.mass;
                mc[1] += r[1] * link.mass;
                rho[i + 1] = r;
                angle[i + 1] = phi;
                p = [p[0] + c * link.length, p[1] + s * link.length];
                i += 1;
            }
            ee[k] = p;
            ee_angle[k] = phi;
        }
        *rho_c = [mc[0] / m_total, mc[1] / m_total];
    }

    /// Column `m` (a joint of the same arm, at or before the body's own joint) of the Jacobian of
    /// point `point` on the chain: ∂point/∂θ_m = ẑ × (point − p_m). The caller guarantees that
    /// joint m moves the point.
    #[inline]
    pub fn column(&self, point: [D; 2], m: usize) -> [D; 2] {
        let p = self.joint[m];
        perp([point[0] - p[0], point[1] - p[1]])
    }
}
