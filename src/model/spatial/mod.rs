//! The spatial (3-D) free-floating robot (docs/model.md, read in 3-D): an immutable
//! [`SpatialModel`] built from a validated [`UrdfRobot`], and per-configuration algorithms, one
//! per file, each with scratch data updated in place and generic over the scalar (f64 or a dual
//! number) so that exact derivatives carry over:
//! * [`kinematics`]: body attitudes and CoMs, joint axes, grasp points, system CoM;
//! * [`momentum`]: Ĩ_b, Ĩ_bm, J_c, the attitude-fixed joint inertia H, kinetic energy;
//! * [`jacobian`]: the task Jacobians J_v, J_ω and the generalized Jacobian J_g (L = 0);
//! * [`by_arms`]: the reactionless law's inputs in second-order numbers, each arm's own
//!   quantities over its own lanes, coupled through ρ_c;
//! * [`dynamics`]: free-floating inverse dynamics by Newton–Euler (f64);
//! * [`crba`]: the full (6 + n) mass matrix and bias by body Jacobians (Kane's equations), a
//!   second, independently written route to the same torques.
//!
//! Bodies: 0 is the base (the URDF root and everything welded to it), body j + 1 the body that
//! hangs from θ_j, with θ in [`UrdfRobot::joint_order`] (arm 1 root to tip, then arm 2, …).
//! Every body's parent is the base or the body of the previous joint of the same arm, because
//! the URDF reader refuses joints shared between arms.

pub mod algebra;
pub mod by_arms;
pub mod crba;
pub mod dynamics;
pub mod jacobian;
pub mod kinematics;
pub mod momentum;
pub mod robot;

pub use crba::{FullDynamics, forward_dynamics, full_dynamics, inverse_dynamics_crba, mass_matrix};
pub use dynamics::{
    SpatialInverseDynamics, inverse_dynamics, inverse_dynamics_from, newton_euler,
    zero_momentum_twist,
};
pub use jacobian::{generalized_jacobian_into, linear_jacobian_into, task_jacobians_into};
pub use kinematics::SpatialKinematics;
pub use momentum::SpatialInertia;
pub use robot::SpatialData;

use crate::model::description::{Body, Pose, UrdfRobot};
use algebra::Mat3;

/// One rigid body's mass properties, in its body frame. SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialBody {
    /// kg
    pub mass: f64,
    /// m, the CoM in the body frame
    pub com: [f64; 3],
    /// kg·m², about the CoM, along the body frame's axes
    pub inertia: Mat3,
}

/// One movable joint: body `j + 1` hangs from joint `j`.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialJoint {
    /// the URDF joint name
    pub name: String,
    /// the parent body: 0 or the body of the previous joint of the same arm
    pub parent: usize,
    /// the joint frame in the parent body's frame (the parent link's pose in its body composed
    /// with the joint `<origin>`); the child body frame is this frame rotated by θ about `axis`
    pub frame: Pose,
    /// unit rotation axis in the joint frame
    pub axis: [f64; 3],
    /// the axis in the parent body frame, `frame.rotation · axis`
    pub axis_in_parent: [f64; 3],
    /// `frame.rotation · [axis]×` and `frame.rotation · [axis]×²`: with them the child's attitude
    /// in the parent body is `frame.rotation + sin θ · A1 + (1 − cos θ) · A2` (Rodrigues)
    pub rodrigues: [Mat3; 2],
}

/// One arm: a contiguous range of θ and its grasp point.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialArm {
    /// index in θ of the arm's first joint
    pub offset: usize,
    /// number of movable joints, root to tip
    pub len: usize,
    /// the body of the tip link (the body of the arm's last joint)
    pub tip_body: usize,
    /// m, the grasp point in the tip body's frame
    pub grasp: [f64; 3],
    /// the tip link frame's attitude in its body frame (a welded tip keeps its own frame)
    pub tip_rotation: Mat3,
    /// rad, URDF `<limit>` lower/upper of each joint that has one (arm order)
    pub limits: Vec<Option<[f64; 2]>>,
}

/// The whole spatial free-floating robot. Built once, never changed.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialModel {
    /// bodies\[0\] is the base, bodies\[j + 1\] hangs from θ_j
    pub bodies: Vec<SpatialBody>,
    /// in θ order
    pub joints: Vec<SpatialJoint>,
    pub arms: Vec<SpatialArm>,
    /// per joint: the index of its arm
    arm_of: Vec<usize>,
    total_mass: f64,
}

impl SpatialModel {
    /// The model of `robot`, with one grasp point per arm (`tip_offsets[k]`, in the tip link's
    /// frame). Panics when `tip_offsets` does not have one entry per arm (a caller's bug: the
    /// scenario layer gives one per arm).
    pub fn new(robot: &UrdfRobot, tip_offsets: &[[f64; 3]]) -> SpatialModel {
        assert_eq!(tip_offsets.len(), robot.arms.len(), "one tip offset per arm");
        let order = robot.joint_order();
        // URDF body index → model body index
        let mut body_of = vec![0; robot.bodies.len()];
        for (j, &uj) in order.iter().enumerate() {
            body_of[robot.links[robot.joints[uj].child].body] = j + 1;
        }
        let body = |b: &Body| SpatialBody {
            mass: b.inertial.mass,
            com: b.inertial.com,
            inertia: b.inertial.inertia,
        };
        let mut bodies = vec![body(&robot.bodies[0])];
        let mut joints = Vec::with_capacity(order.len());
        for &uj in &order {
            let joint = &robot.joints[uj];
            let child = &robot.links[joint.child];
            bodies.push(body(&robot.bodies[child.body]));
            let parent_link = &robot.links[joint.parent];
            let frame = parent_link.in_body.compose(&joint.origin);
            let a = joint.axis;
            let ax = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]];
            let a1 = algebra::mat_mul(&frame.rotation, &ax);
            let a2 = algebra::mat_mul(&a1, &ax);
            let r = &frame.rotation;
            let axis_in_parent =
                [0, 1, 2].map(|i| r[i][0] * a[0] + r[i][1] * a[1] + r[i][2] * a[2]);
            joints.push(SpatialJoint {
                name: joint.name.clone(),
                parent: body_of[parent_link.body],
                frame,
                axis: a,
                axis_in_parent,
                rodrigues: [a1, a2],
            });
        }
        let mut arms = Vec::with_capacity(robot.arms.len());
        let mut arm_of = Vec::with_capacity(order.len());
        let mut offset = 0;
        for (arm, tip_offset) in robot.arms.iter().zip(tip_offsets) {
            let len = arm.joints.len();
            for (i, joint) in joints[offset..offset + len].iter().enumerate() {
                let expected = if i == 0 { 0 } else { offset + i };
                assert_eq!(joint.parent, expected, "an arm is a chain of bodies");
            }
            arm_of.extend(std::iter::repeat_n(arms.len(), len));
            let tip = &robot.links[arm.tip];
            arms.push(SpatialArm {
                offset,
                len,
                tip_body: body_of[tip.body],
                grasp: tip.in_body.apply(*tip_offset),
                tip_rotation: tip.in_body.rotation,
                limits: arm.joints.iter().map(|&j| robot.joints[j].limits).collect(),
            });
            offset += len;
        }
        let total_mass = bodies.iter().map(|b| b.mass).sum();
        SpatialModel { bodies, joints, arms, arm_of, total_mass }
    }

    /// n, the length of θ.
    pub fn n_joints(&self) -> usize {
        self.joints.len()
    }

    /// A, the number of arms.
    pub fn n_arms(&self) -> usize {
        self.arms.len()
    }

    /// M, the total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }

    /// Index in θ of arm `k`'s first joint.
    pub fn offset(&self, k: usize) -> usize {
        self.arms[k].offset
    }

    /// Index in θ of the first joint of joint `j`'s arm: body `j + 1` is moved by joints
    /// `arm_start(j) ..= j`.
    pub fn arm_start(&self, j: usize) -> usize {
        self.arms[self.arm_of[j]].offset
    }

    /// The index of joint `j`'s arm.
    pub fn arm_of(&self, j: usize) -> usize {
        self.arm_of[j]
    }
}
