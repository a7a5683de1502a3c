//! The simulator of a spatial (URDF) robot: its own kinematics and dynamics, read from the URDF
//! description, and the [`Plant`](super::Plant) the shared sample loop integrates.
//!
//! * [`kinematics`]: every URDF link's frame, CoM and joint axis in W; point Jacobians; the
//!   attitude's rotation-vector chart.
//! * [`dynamics`]: full (6 + n) mass matrix from body Jacobians, bias by recursive Newton–Euler,
//!   Cholesky forward dynamics, momentum and energy.
//!
//! # The state and the attitude on SO(3)
//! The integrated state is `(r0, φ, θ, u, W)`: the root frame's origin r0 (m, W), a rotation
//! vector φ (rad, W), θ, the generalized velocity `u = (v0, ω0, θ̇)` (v0 and ω0 in W) and the work
//! W. The base attitude is `exp(φ) ⊗ q_i`, with `q_i` the attitude at the start of the current
//! sample interval: φ starts each interval at 0 and follows `φ̇ = J_l(φ)⁻¹ ω0`, and at the
//! interval's end the attitude is folded back into `q_{i+1} = exp(φ) ⊗ q_i`, φ = 0. The attitude
//! therefore stays on SO(3) by construction: no quaternion is integrated in R⁴, none drifts off
//! unit norm, and no renormalization error needs reporting (the product of two unit quaternions
//! is renormalized, which changes it at round-off only). Within an interval |φ| ≤ |ω0|·h, far
//! from the chart's singularity at |φ| = 2π.

pub mod dynamics;
pub mod kinematics;

use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector3};

use super::{Plant, SimSample};
use crate::error::{Error, Result};
use crate::trajectory::Space;
use dynamics::{ForwardDynamics, momentum_with};
use kinematics::{BASE_DOF, Column, Config, Frames, SpatialRobot, retract, rotation_vector_rate};

/// The state a spatial simulation starts from.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialStart {
    /// m, the root frame's origin in W
    pub position: [f64; 3],
    /// unit quaternion [w, x, y, z] (Hamilton, rotates root-frame vectors into W)
    pub orientation: [f64; 4],
    /// rad, θ
    pub theta: Vec<f64>,
    /// the generalized velocity u = (v0, ω0, θ̇), v0 and ω0 in W (zeros: at rest)
    pub velocity: Vec<f64>,
}

impl SpatialStart {
    /// The scenario's initial state, at rest: what `rpl simulate` starts a spatial plan from.
    pub fn at_rest(
        scenario: &crate::scenario::SpatialScenario,
        robot: &kinematics::SpatialRobot,
    ) -> SpatialStart {
        SpatialStart {
            position: scenario.initial.base_position,
            orientation: scenario.initial.base_orientation,
            theta: scenario.initial.joint_angles.clone(),
            velocity: vec![0.0; robot.n_coords()],
        }
    }
}

/// The unit quaternion of [w, x, y, z]; a non-finite or zero one is an [`Error::Invalid`] of
/// `base.orientation`.
pub fn unit_quaternion(q: [f64; 4]) -> Result<UnitQuaternion<f64>> {
    let raw = Quaternion::new(q[0], q[1], q[2], q[3]);
    let norm = raw.norm();
    if !(norm > 0.0 && norm.is_finite()) {
        return Err(Error::invalid("base.orientation", format!("{q:?} is not a rotation")));
    }
    Ok(UnitQuaternion::new_normalize(raw))
}

/// [w, x, y, z] of a unit quaternion.
fn wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

fn v3(x: &[f64], k: usize) -> Vector3<f64> {
    Vector3::new(x[k], x[k + 1], x[k + 2])
}

/// The [`Plant`] of a spatial robot; the layout of the state is in the module docs.
pub(crate) struct SpatialPlant<'a> {
    robot: &'a SpatialRobot,
    /// the base attitude at the start of the current sample interval
    q_ref: UnitQuaternion<f64>,
    fd: ForwardDynamics,
    cols: Vec<Column>,
    /// the written quaternions of the previous sample (base, then each arm), for continuity
    prev: Vec<[f64; 4]>,
}

impl<'a> SpatialPlant<'a> {
    /// The plant and its initial state vector.
    pub(crate) fn new(robot: &'a SpatialRobot, start: &SpatialStart) -> Result<(Self, Vec<f64>)> {
        let (n, nc) = (robot.n_joints, robot.n_coords());
        if start.theta.len() != n {
            return Err(Error::invalid(
                "initial.joint_angles",
                format!("has {} angles for {n} joints", start.theta.len()),
            ));
        }
        if start.velocity.len() != nc {
            return Err(Error::invalid(
                "initial velocity",
                format!("has {} values for {nc} coordinates", start.velocity.len()),
            ));
        }
        let mut y = vec![0.0; 2 * nc + 1];
        y[..3].copy_from_slice(&start.position);
        y[BASE_DOF..nc].copy_from_slice(&start.theta);
        y[nc..2 * nc].copy_from_slice(&start.velocity);
        let plant = SpatialPlant {
            robot,
            q_ref: unit_quaternion(start.orientation)?,
            fd: ForwardDynamics::new(robot),
            cols: Vec::new(),
            prev: Vec::new(),
        };
        Ok((plant, y))
    }

    fn config<'y>(&self, y: &'y [f64]) -> Config<'y> {
        Config {
            position: v3(y, 0),
            attitude: retract(&self.q_ref, &v3(y, 3)),
            theta: &y[BASE_DOF..self.robot.n_coords()],
        }
    }

    /// Hemisphere-continuous output: qw ≥ 0 at the first sample, then no sign flip between
    /// consecutive samples (docs/outputs.md).
    fn continuous(&mut self, slot: usize, q: [f64; 4]) -> [f64; 4] {
        let flip = match self.prev.get(slot) {
            None => q[0] < 0.0,
            Some(p) => p.iter().zip(&q).map(|(a, b)| a * b).sum::<f64>() < 0.0,
        };
        let q = if flip { q.map(|x| -x) } else { q };
        match self.prev.get_mut(slot) {
            None => self.prev.push(q),
            Some(p) => *p = q,
        }
        q
    }
}

impl Plant for SpatialPlant<'_> {
    fn space(&self) -> Space {
        Space::Spatial
    }

    fn rhs(&mut self, y: &[f64], tau: &[f64], dy: &mut [f64]) -> Result<()> {
        let nc = self.robot.n_coords();
        let u = &y[nc..2 * nc];
        dy[..3].copy_from_slice(&u[..3]);
        let phi_dot = rotation_vector_rate(&v3(y, 3), &v3(u, 3));
        dy[3..6].copy_from_slice(phi_dot.as_slice());
        dy[BASE_DOF..nc].copy_from_slice(&u[BASE_DOF..]);
        let config = self.config(y);
        self.fd.accel(self.robot, &config, u, tau, &mut dy[nc..2 * nc])?;
        dy[2 * nc] = tau.iter().zip(&u[BASE_DOF..]).map(|(a, b)| a * b).sum();
        Ok(())
    }

    fn end_interval(&mut self, y: &mut [f64]) {
        self.q_ref = retract(&self.q_ref, &v3(y, 3));
        y[3..6].fill(0.0);
    }

    fn record(&mut self, t: f64, y: &[f64]) -> SimSample {
        let robot = self.robot;
        let nc = robot.n_coords();
        let u = &y[nc..2 * nc];
        let config = self.config(y);
        let frames = Frames::new(robot, &config);
        let q0 = self.continuous(0, wxyz(&config.attitude));
        let r0 = config.position;
        let mut base = vec![r0[0], r0[1], r0[2]];
        base.extend(q0);
        base.extend(&u[..BASE_DOF]);
        let ee = (0..robot.n_arms())
            .map(|k| {
                let p = frames.grasp(robot, k);
                let rot = Rotation3::from_matrix_unchecked(frames.rotation[robot.arms[k].tip]);
                let q = self.continuous(k + 1, wxyz(&UnitQuaternion::from_rotation_matrix(&rot)));
                let mut e = vec![p[0], p[1], p[2]];
                e.extend(q);
                e
            })
            .collect();
        let mom = momentum_with(robot, &frames, u, &mut self.cols);
        SimSample {
            t,
            q: config.theta.to_vec(),
            dq: u[BASE_DOF..].to_vec(),
            base,
            ee,
            angular_momentum: mom.angular,
            linear_momentum: mom.linear,
            ke: mom.ke,
            work: y[2 * nc],
        }
    }
}
