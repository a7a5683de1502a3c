//! Spatial kinematics of the free-floating robot in the simulator's own terms, read straight from
//! the URDF description (`model::description`, docs/scenario.md "URDF scenarios"): every URDF
//! link is a rigid body of its own, fixed joints included, so the simulator neither welds bodies
//! nor shares the planner's body tree (`crate::model::spatial`).
//!
//! Conventions (the URDF standard): a joint's frame is its parent link's frame composed with
//! `<origin>`; the child link's frame is the joint frame turned by θ about `<axis>`. Vectors are
//! in the inertial frame W unless named otherwise.
//!
//! Coordinates: the configuration is the root link frame's origin `r0`, its attitude (a unit
//! quaternion, rotating root-frame vectors into W) and θ. The generalized velocity is
//! `u = (v0, ω0, θ̇)` ∈ R^{6+n}: `v0` the root frame origin's velocity and `ω0` the root link's
//! angular velocity, **both in W**, then the joint rates in θ order (arm 1 root to tip, …).

use nalgebra::{Matrix3, Quaternion, Rotation3, Unit, UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::model::description::{Pose, UrdfRobot};

/// Number of base coordinates in `u`: v0 (3) and ω0 (3).
pub const BASE_DOF: usize = 6;

fn vector(v: [f64; 3]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

fn matrix(m: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| m[r][c])
}

/// One URDF link as the simulator sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct SimLink {
    /// the URDF link name
    pub name: String,
    /// the parent link (index into [`SpatialRobot::links`]); `None` for the root
    pub parent: Option<usize>,
    /// the joint frame in the parent link's frame (the joint's `<origin>`)
    pub origin_rotation: Matrix3<f64>,
    pub origin_translation: Vector3<f64>,
    /// unit rotation axis in the joint frame (movable joints)
    pub axis: Vector3<f64>,
    /// the index in θ of the joint this link hangs from; `None` for the root and fixed joints
    pub coord: Option<usize>,
    /// kg
    pub mass: f64,
    /// m, the CoM in the link frame
    pub com: Vector3<f64>,
    /// kg·m², about the CoM, along the link frame's axes
    pub inertia: Matrix3<f64>,
}

/// One arm's end effector: the tip link and the grasp point in its frame.
#[derive(Debug, Clone, PartialEq)]
pub struct SimArm {
    /// index into [`SpatialRobot::links`]
    pub tip: usize,
    /// m, the grasp point in the tip link's frame (`arms.k.tip_offset`)
    pub grasp: Vector3<f64>,
}

/// The robot the spatial simulator integrates: its links in tree order (every parent before its
/// children, the root first) and its arms.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialRobot {
    pub links: Vec<SimLink>,
    pub arms: Vec<SimArm>,
    /// n, the length of θ
    pub n_joints: usize,
    /// kg
    pub total_mass: f64,
}

impl SpatialRobot {
    /// The robot of a validated URDF description with one grasp point per arm (in the tip
    /// link's frame). A description that does not hang together (which the URDF reader already
    /// refuses) is an [`Error::Invalid`] naming `robot.urdf`.
    pub fn new(robot: &UrdfRobot, tip_offsets: &[[f64; 3]]) -> Result<SpatialRobot> {
        let bad = |message: String| Error::invalid("robot.urdf", message);
        if tip_offsets.len() != robot.arms.len() {
            return Err(bad(format!(
                "has {} arms but {} tip offsets were given",
                robot.arms.len(),
                tip_offsets.len()
            )));
        }
        // θ index of each movable URDF joint: arm 1's joints root to tip, then arm 2's, …
        let mut coord_of = vec![None; robot.joints.len()];
        let mut n_joints = 0;
        for arm in &robot.arms {
            for &j in &arm.joints {
                coord_of[j] = Some(n_joints);
                n_joints += 1;
            }
        }
        // tree order: breadth first from the root
        let mut order = vec![robot.base];
        let mut index_of = vec![None; robot.links.len()];
        index_of[robot.base] = Some(0);
        let mut next = 0;
        while next < order.len() {
            let parent = order[next];
            for joint in robot.joints.iter().filter(|j| j.parent == parent) {
                if index_of[joint.child].is_some() {
                    return Err(bad(format!(
                        "link {} has two parents",
                        robot.links[joint.child].name
                    )));
                }
                index_of[joint.child] = Some(order.len());
                order.push(joint.child);
            }
            next += 1;
        }
        if order.len() != robot.links.len() {
            return Err(bad("has links that do not hang from the root".into()));
        }
        let mut links = Vec::with_capacity(order.len());
        for &l in &order {
            let link = &robot.links[l];
            let (parent, origin, axis, coord) = match link.parent_joint {
                None => (None, Pose::IDENTITY, [1.0, 0.0, 0.0], None),
                Some(j) => {
                    let joint = &robot.joints[j];
                    let coord = if joint.kind.is_movable() {
                        let c = coord_of[j];
                        if c.is_none() {
                            return Err(bad(format!("joint {} is on no arm", joint.name)));
                        }
                        c
                    } else {
                        None
                    };
                    (index_of[joint.parent], joint.origin, joint.axis, coord)
                }
            };
            let inertial = &link.inertial;
            links.push(SimLink {
                name: link.name.clone(),
                parent,
                origin_rotation: matrix(&origin.rotation),
                origin_translation: vector(origin.translation),
                axis: vector(axis).normalize(),
                coord,
                mass: inertial.mass,
                com: vector(inertial.com),
                inertia: matrix(&inertial.inertia),
            });
        }
        let arms = robot
            .arms
            .iter()
            .zip(tip_offsets)
            .map(|(arm, offset)| {
                let tip = index_of[arm.tip].ok_or_else(|| bad("an arm's tip is not a link".into()));
                tip.map(|tip| SimArm { tip, grasp: vector(*offset) })
            })
            .collect::<Result<Vec<_>>>()?;
        let total_mass = links.iter().map(|l| l.mass).sum();
        Ok(SpatialRobot { links, arms, n_joints, total_mass })
    }

    /// Length of `u`: 6 + n.
    pub fn n_coords(&self) -> usize {
        BASE_DOF + self.n_joints
    }

    /// A, the number of arms.
    pub fn n_arms(&self) -> usize {
        self.arms.len()
    }
}

/// A configuration: the root frame's origin and attitude, and θ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config<'a> {
    /// m, in W
    pub position: Vector3<f64>,
    /// rotates root-frame vectors into W
    pub attitude: UnitQuaternion<f64>,
    /// rad
    pub theta: &'a [f64],
}

/// The pose of every link for one configuration, in W, in [`SpatialRobot::links`] order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frames {
    /// link frame → W
    pub rotation: Vec<Matrix3<f64>>,
    /// m, the link frame's origin (for a link on a movable joint: a point of the joint's axis)
    pub origin: Vec<Vector3<f64>>,
    /// m, the link's CoM
    pub com: Vec<Vector3<f64>>,
    /// unit, the axis of the joint the link hangs from (zero for the root)
    pub axis: Vec<Vector3<f64>>,
    /// kg·m², the link's inertia tensor about its CoM along W's axes, R I Rᵀ
    pub inertia: Vec<Matrix3<f64>>,
}

impl Frames {
    /// The frames of `config`.
    pub fn new(robot: &SpatialRobot, config: &Config) -> Frames {
        let mut f = Frames::default();
        f.update(robot, config);
        f
    }

    /// Recomputes the frames for `config` in place.
    pub fn update(&mut self, robot: &SpatialRobot, config: &Config) {
        let nl = robot.links.len();
        self.rotation.resize(nl, Matrix3::identity());
        self.origin.resize(nl, Vector3::zeros());
        self.com.resize(nl, Vector3::zeros());
        self.axis.resize(nl, Vector3::zeros());
        self.inertia.resize(nl, Matrix3::zeros());
        for (i, link) in robot.links.iter().enumerate() {
            let (rot, origin, axis) = match link.parent {
                None => (
                    *config.attitude.to_rotation_matrix().matrix(),
                    config.position,
                    Vector3::zeros(),
                ),
                Some(p) => {
                    let joint_rot = self.rotation[p] * link.origin_rotation;
                    let origin = self.origin[p] + self.rotation[p] * link.origin_translation;
                    let axis = joint_rot * link.axis;
                    let rot = match link.coord {
                        Some(c) => {
                            let turn = Rotation3::from_axis_angle(
                                &Unit::new_unchecked(link.axis),
                                config.theta[c],
                            );
                            joint_rot * turn.matrix()
                        }
                        None => joint_rot,
                    };
                    (rot, origin, axis)
                }
            };
            self.rotation[i] = rot;
            self.origin[i] = origin;
            self.axis[i] = axis;
            self.com[i] = origin + rot * link.com;
            self.inertia[i] = rot * link.inertia * rot.transpose();
        }
    }

    /// m, arm `k`'s grasp point.
    pub fn grasp(&self, robot: &SpatialRobot, k: usize) -> Vector3<f64> {
        let arm = &robot.arms[k];
        self.origin[arm.tip] + self.rotation[arm.tip] * arm.grasp
    }
}

/// One non-zero column of a point's Jacobian: the coordinate, and the point's velocity and its
/// body's angular velocity per unit rate of that coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Column {
    pub coord: usize,
    pub linear: Vector3<f64>,
    pub angular: Vector3<f64>,
}

/// The non-zero columns of the 6 × (6 + n) Jacobian of a point `x` (in W) fixed on link `link`:
/// `ẋ = Σ linear·u_c`, `ω_link = Σ angular·u_c`. The base's columns are
/// `v0`: (e_k, 0) and `ω0`: (e_k × (x − r0), e_k); a movable joint on the path from the root
/// with axis s through p contributes (s × (x − p), s). Written into `out` (cleared first).
pub fn point_jacobian(
    robot: &SpatialRobot,
    frames: &Frames,
    link: usize,
    x: &Vector3<f64>,
    out: &mut Vec<Column>,
) {
    out.clear();
    let d0 = x - frames.origin[0];
    for k in 0..3 {
        let e = Vector3::ith(k, 1.0);
        out.push(Column { coord: k, linear: e, angular: Vector3::zeros() });
    }
    for k in 0..3 {
        let e = Vector3::ith(k, 1.0);
        out.push(Column { coord: 3 + k, linear: e.cross(&d0), angular: e });
    }
    let mut at = Some(link);
    while let Some(i) = at {
        let l = &robot.links[i];
        if let Some(c) = l.coord {
            let s = frames.axis[i];
            out.push(Column {
                coord: BASE_DOF + c,
                linear: s.cross(&(x - frames.origin[i])),
                angular: s,
            });
        }
        at = l.parent;
    }
}

/// The velocity of a point and the angular velocity of its body from the point's Jacobian.
pub fn point_velocity(columns: &[Column], u: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
    columns.iter().fold((Vector3::zeros(), Vector3::zeros()), |(v, w), c| {
        (v + c.linear * u[c.coord], w + c.angular * u[c.coord])
    })
}

/// `[x]×`, the matrix of `x × ·`.
pub fn hat(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -x[2], x[1], x[2], 0.0, -x[0], -x[1], x[0], 0.0)
}

/// `exp(φ)`, the unit quaternion `(cos(a/2), sin(a/2)·φ/a)` of the rotation vector φ (a = |φ|),
/// exact for every size of φ (below a = 1e-4 by the series `sin(a/2)/a = ½ − a²/48`; nalgebra's
/// own exp rounds rotations below 2.2e-16 rad to the identity, which would lose the tiny
/// per-interval turns of a reactionless base).
pub fn exp_map(phi: &Vector3<f64>) -> UnitQuaternion<f64> {
    let a2 = phi.norm_squared();
    let a = a2.sqrt();
    let s = if a < 1e-4 { 0.5 - a2 / 48.0 } else { (0.5 * a).sin() / a };
    UnitQuaternion::new_unchecked(Quaternion::from_parts((0.5 * a).cos(), phi * s))
}

/// The attitude `exp(φ) ⊗ q_ref`: `q_ref` turned by the rotation vector φ (in W), renormalized
/// (a round-off correction: both factors are unit).
pub fn retract(q_ref: &UnitQuaternion<f64>, phi: &Vector3<f64>) -> UnitQuaternion<f64> {
    let mut q = exp_map(phi) * q_ref;
    q.renormalize();
    q
}

/// `φ̇ = J_l(φ)⁻¹ ω` for the attitude `exp(φ) ⊗ q_ref` turning at ω (in W): the inverse left
/// Jacobian of SO(3), `J_l⁻¹(φ) ω = ω − ½ φ × ω + c(|φ|) φ × (φ × ω)` with
/// `c(a) = 1/a² − (1 + cos a)/(2a sin a)` (its series `1/12 + a²/720 + a⁴/30240` below
/// a = 1e-2, where the closed form loses digits).
pub fn rotation_vector_rate(phi: &Vector3<f64>, omega: &Vector3<f64>) -> Vector3<f64> {
    let a2 = phi.norm_squared();
    let c = if a2 < 1e-4 {
        1.0 / 12.0 + a2 / 720.0 + a2 * a2 / 30240.0
    } else {
        let a = a2.sqrt();
        1.0 / a2 - (1.0 + a.cos()) / (2.0 * a * a.sin())
    };
    let pw = phi.cross(omega);
    omega - 0.5 * pw + c * phi.cross(&pw)
}

/// rad, the angle of the rotation between two attitudes, `2·atan2(‖v‖, |w|)` of
/// `a⁻¹ ⊗ b` = (w, v): accurate for small angles and blind to the quaternions' signs.
pub fn rotation_angle(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    let d = a.inverse() * b;
    2.0 * d.imag().norm().atan2(d.w.abs())
}
