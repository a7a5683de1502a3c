//! The validated description of a URDF robot (docs/scenario.md "URDF scenarios"): links, joints,
//! the rigid bodies that fixed joints weld, and the arms' chains, in the URDF standard's
//! conventions. The scenario layer reads and validates a file into a [`UrdfRobot`]
//! (`crate::scenario::urdf`); the spatial model is built from it.

pub use super::spatial::algebra::Mat3;
use super::spatial::algebra::{IDENTITY, mat_mul, mat_vec_f};

/// A rigid transform: `p_parent = rotation · p_child + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub rotation: Mat3,
    pub translation: [f64; 3],
}

impl Pose {
    pub const IDENTITY: Pose = Pose { rotation: IDENTITY, translation: [0.0; 3] };

    /// The URDF `<origin xyz rpy>`: R = Rz(yaw)·Ry(pitch)·Rx(roll).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
        Pose { rotation: rpy_matrix(rpy), translation: xyz }
    }

    /// `self ∘ other`: the pose of `other`'s frame in `self`'s parent frame.
    pub fn compose(&self, other: &Pose) -> Pose {
        let t = mat_vec_f(&self.rotation, &other.translation);
        Pose {
            rotation: mat_mul(&self.rotation, &other.rotation),
            translation: [
                t[0] + self.translation[0],
                t[1] + self.translation[1],
                t[2] + self.translation[2],
            ],
        }
    }

    /// A point given in the child frame, in the parent frame.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let t = mat_vec_f(&self.rotation, &p);
        [t[0] + self.translation[0], t[1] + self.translation[1], t[2] + self.translation[2]]
    }
}

/// Mass properties: mass, CoM and inertia tensor about the CoM, in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// kg
    pub mass: f64,
    /// m, the CoM in the frame
    pub com: [f64; 3],
    /// kg·m², about the CoM, along the frame's axes
    pub inertia: Mat3,
}

/// A URDF `<link>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    pub name: String,
    /// In the link frame (zero when the link has no `<inertial>`).
    pub inertial: Inertial,
    /// The joint whose child this link is; `None` for the root.
    pub parent_joint: Option<usize>,
    /// The body this link is welded into ([`UrdfRobot::bodies`]).
    pub body: usize,
    /// The link frame in its body's frame (identity for the body's own link).
    pub in_body: Pose,
}

/// The joint types rpl accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointType {
    Revolute,
    Continuous,
    Fixed,
}

impl JointType {
    /// Revolute and continuous joints move; fixed joints weld.
    pub fn is_movable(self) -> bool {
        self != JointType::Fixed
    }
}

/// A URDF `<joint>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointType,
    /// link indices
    pub parent: usize,
    pub child: usize,
    /// The joint frame in the parent link's frame (`<origin>`).
    pub origin: Pose,
    /// Unit rotation axis in the joint frame (`<axis>`, default (1, 0, 0)).
    pub axis: [f64; 3],
    /// rad, `<limit lower upper>` of a revolute joint that has one; `None` otherwise
    /// (continuous joints have no limits).
    pub limits: Option<[f64; 2]>,
}

/// A rigid body: the links welded together by fixed joints, in the frame of its first link.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// The link whose frame is the body frame (the welded link nearest the root).
    pub link: usize,
    /// The movable joint the body hangs from; `None` for the base.
    pub joint: Option<usize>,
    /// The welded mass properties in the body frame.
    pub inertial: Inertial,
}

/// One arm: the movable joints from the root to the tip link.
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    /// link index of the tip
    pub tip: usize,
    /// joint indices, root to tip (revolute and continuous only)
    pub joints: Vec<usize>,
}

/// A validated robot description. Built only by [`UrdfRobot::read`] or [`UrdfRobot::parse`].
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfRobot {
    /// `<robot name>`
    pub name: String,
    /// link index of the root link (the base)
    pub base: usize,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    /// bodies\[0\] is the base
    pub bodies: Vec<Body>,
    /// in the order of the tips given
    pub arms: Vec<Arm>,
}

impl UrdfRobot {
    /// The joint vector θ: arm 1's movable joints root to tip, then arm 2's, …
    pub fn joint_order(&self) -> Vec<usize> {
        self.arms.iter().flat_map(|a| a.joints.iter().copied()).collect()
    }

    /// The index of the link named `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// The index of the joint named `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
}

/// R = Rz(yaw)·Ry(pitch)·Rx(roll), the URDF convention for `rpy = [roll, pitch, yaw]`.
pub fn rpy_matrix(rpy: [f64; 3]) -> Mat3 {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}
