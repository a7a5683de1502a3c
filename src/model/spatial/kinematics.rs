//! Forward kinematics of the spatial robot at a fixed base attitude.
//!
//! Positions are relative to the root link frame's origin, in inertial (W) axes. The child
//! frame of joint j is its joint frame rotated by θ_j about the joint axis, so its origin is the
//! joint's position p_j and its attitude R_{j+1} = R_parent · (R_frame · Rot(a, θ_j)), with
//! Rodrigues' formula Rot(a, θ) = 𝟙 + sin θ [a]× + (1 − cos θ) [a]×².

use super::SpatialModel;
use super::algebra::{Mat3, add, lift33, mat_mul, mat_mul_f, mat_vec_f, scale_f, zero3, zero33};
use crate::model::scalar::Scalar;

/// The kinematics of one configuration. Bodies are numbered as in [`SpatialModel`].
#[derive(Debug, Clone)]
pub struct SpatialKinematics<D> {
    /// R_i: attitude of body i (body frame → W)
    pub rot: Vec<[[D; 3]; 3]>,
    /// o_i: origin of body i's frame
    pub origin: Vec<[D; 3]>,
    /// c_i: CoM of body i
    pub com: Vec<[D; 3]>,
    /// p_j: position of joint j (the origin of body j + 1)
    pub joint: Vec<[D; 3]>,
    /// z_j: unit axis of joint j, in W
    pub axis: Vec<[D; 3]>,
    /// e_k: grasp point of arm k
    pub ee: Vec<[D; 3]>,
    /// attitude of arm k's tip link frame
    pub ee_rot: Vec<[[D; 3]; 3]>,
    /// ρ_c = Σ m_i c_i / M: the system CoM
    pub rho_c: [D; 3],
}

impl<D: Scalar> SpatialKinematics<D> {
    /// Forward kinematics at base attitude `base_rot` and joint angles `theta`.
    pub fn new(model: &SpatialModel, base_rot: &Mat3, theta: &[D]) -> SpatialKinematics<D> {
        let mut kin = SpatialKinematics::empty();
        kin.update(model, base_rot, theta);
        kin
    }

    /// No bodies yet: storage for [`SpatialKinematics::update`] to fill.
    pub fn empty() -> SpatialKinematics<D> {
        SpatialKinematics {
            rot: Vec::new(),
            origin: Vec::new(),
            com: Vec::new(),
            joint: Vec::new(),
            axis: Vec::new(),
            ee: Vec::new(),
            ee_rot: Vec::new(),
            rho_c: zero3(),
        }
    }

    /// Recomputes the kinematics at (`base_rot`, `theta`) in place, reusing the storage.
    pub fn update(&mut self, model: &SpatialModel, base_rot: &Mat3, theta: &[D]) {
        let n = model.n_joints();
        debug_assert_eq!(theta.len(), n);
        let SpatialKinematics { rot, origin, com, joint, axis, ee, ee_rot, rho_c } = self;
        // every entry is written below, parents before children
        rot.resize(n + 1, zero33());
        origin.resize(n + 1, zero3());
        com.resize(n + 1, zero3());
        joint.resize(n, zero3());
        axis.resize(n, zero3());
        ee.resize(model.n_arms(), zero3());
        ee_rot.resize(model.n_arms(), zero33());

        rot[0] = lift33(base_rot);
        origin[0] = zero3();
        let base = &model.bodies[0];
        com[0] = mat_vec_f(&rot[0], &base.com);
        let mut mc = scale_f(com[0], base.mass);
        for (j, (spec, &q)) in model.joints.iter().zip(theta).enumerate() {
            let parent = spec.parent;
            let rp = rot[parent];
            let p = add(origin[parent], mat_vec_f(&rp, &spec.frame.translation));
            let (s, c) = q.sin_cos();
            let one_minus_c = D::c(1.0) - c;
            let [a1, a2] = &spec.rodrigues;
            let f = &spec.frame.rotation;
            let mut local = zero33::<D>();
            for r in 0..3 {
                for k in 0..3 {
                    local[r][k] = s * a1[r][k] + one_minus_c * a2[r][k] + f[r][k];
                }
            }
            let r = mat_mul(&rp, &local);
            let body = &model.bodies[j + 1];
            let ci = add(p, mat_vec_f(&r, &body.com));
            mc = add(mc, scale_f(ci, body.mass));
            joint[j] = p;
            axis[j] = mat_vec_f(&rp, &spec.axis_in_parent);
            origin[j + 1] = p;
            rot[j + 1] = r;
            com[j + 1] = ci;
        }
        for (k, arm) in model.arms.iter().enumerate() {
            let r = &rot[arm.tip_body];
            ee[k] = add(origin[arm.tip_body], mat_vec_f(r, &arm.grasp));
            ee_rot[k] = mat_mul_f(r, &arm.tip_rotation);
        }
        *rho_c = scale_f(mc, 1.0 / model.total_mass());
    }
}
