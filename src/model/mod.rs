//! The robot: an immutable [`Model`] of bodies, arms and links (docs/model.md §1), and the
//! per-configuration algorithms that read it. Each algorithm lives in its own file and is a pure
//! function of the model and a configuration.

/// One rigid link of an arm (docs/model.md §1). SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// kg
    pub mass: f64,
    /// m, joint to next joint
    pub length: f64,
    /// kg·m², about the link CoM
    pub inertia: f64,
    /// m, distance of the CoM from the proximal joint along the link (default length/2)
    pub com: f64,
}

/// A serial chain of revolute joints mounted on the base.
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    pub name: String,
    /// m, joint 1 in the base frame
    pub mount: [f64; 2],
    /// rad, β_k of docs/model.md §1
    pub mount_angle: f64,
    pub links: Vec<Link>,
}

/// The base satellite.
#[derive(Debug, Clone, PartialEq)]
pub struct Base {
    /// kg
    pub mass: f64,
    /// kg·m², about the base CoM
    pub inertia: f64,
}

/// The whole free-floating robot. Built once, never changed.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub base: Base,
    pub arms: Vec<Arm>,
    /// index in θ of each arm's first joint
    offsets: Vec<usize>,
    /// per joint: the index in θ of its arm's first joint
    starts: Vec<usize>,
    n_joints: usize,
    total_mass: f64,
}

impl Model {
    pub fn new(base: Base, arms: Vec<Arm>) -> Model {
        let mut offsets = Vec::with_capacity(arms.len());
        let mut starts = Vec::new();
        let mut n = 0;
        let mut total_mass = base.mass;
        for arm in &arms {
            offsets.push(n);
            starts.extend(std::iter::repeat_n(n, arm.links.len()));
            n += arm.links.len();
            total_mass += arm.links.iter().map(|l| l.mass).sum::<f64>();
        }
        Model { base, arms, offsets, starts, n_joints: n, total_mass }
    }

    /// n = Σ n_k, the length of θ.
    pub fn n_joints(&self) -> usize {
        self.n_joints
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
        self.offsets[k]
    }

    /// Index in θ of the first joint of joint `j`'s arm: link body `j + 1` is moved by joints
    /// `arm_start(j) ..= j`.
    pub fn arm_start(&self, j: usize) -> usize {
        self.starts[j]
    }
}

pub mod description;
pub mod dual2;
pub mod dynamics;
pub mod jacobian;
pub mod kinematics;
pub mod momentum;
pub mod robot;
pub mod scalar;
pub mod spatial;

pub use dual2::{Dual2Sym, Dual2Sym6};
pub use dynamics::{InverseDynamics, inverse_dynamics, inverse_dynamics_into};
pub use jacobian::{generalized_jacobian, generalized_jacobian_into};
pub use kinematics::Kinematics;
pub use momentum::Inertia;
pub use robot::{Attitude, Dims, Observation, PlanarData, Rates, Robot, RobotData, RobotModel};
pub use scalar::Scalar;
