//! Planar kinematics of the free-floating robot in the simulator's full coordinates
//! `q = (x0, y0, φ0, θ1 … θn)` (docs/model.md §1).
//!
//! This is the simulator's own implementation, deliberately independent of `crate::model`'s
//! algorithms (which the planner uses), so that a bug in one cannot hide in the other. It reads
//! only the model's data: masses, inertias, lengths, CoM offsets, mounts and mount angles.
//!
//! Conventions: joint 1 of arm k sits at `r0 + R(φ0)·mount_k`; link j of an arm has absolute
//! angle `φ_j = φ0 + β_k + θ_1 + … + θ_j`, CoM at `p_j + c_j·u(φ_j)` and distal joint at
//! `p_{j+1} = p_j + l_j·u(φ_j)`; the end-effector is the tip of the last link.

use crate::model::Model;

/// Number of base coordinates in `q` (x0, y0, φ0).
pub const BASE_DOF: usize = 3;

/// Length of the full coordinate vector `q` (and of `v = q̇`): 3 + n.
pub fn n_coords(model: &Model) -> usize {
    BASE_DOF + model.n_joints()
}

/// `u(a) = (cos a, sin a)`.
#[inline]
pub fn unit(a: f64) -> [f64; 2] {
    [a.cos(), a.sin()]
}

/// `ẑ × d` for a planar vector d: `(−d_y, d_x)`.
#[inline]
pub fn perp(d: [f64; 2]) -> [f64; 2] {
    [-d[1], d[0]]
}

/// z-component of the planar cross product `a × b`.
#[inline]
pub fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

#[inline]
pub(crate) fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

/// Positions and absolute angles of every body for one configuration `q`.
/// Links are stored in θ order (arm 1 base-to-tip, then arm 2, …).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frames {
    /// base CoM (m)
    pub base: [f64; 2],
    /// base attitude φ0 (rad)
    pub base_angle: f64,
    /// per link: proximal joint position p_j (m)
    pub joint: Vec<[f64; 2]>,
    /// per link: CoM position (m)
    pub com: Vec<[f64; 2]>,
    /// per link: absolute angle φ_j (rad)
    pub angle: Vec<f64>,
    /// per arm: end-effector (tip) position (m)
    pub tip: Vec<[f64; 2]>,
    /// per arm: end-effector angle (rad), the last link's absolute angle
    pub tip_angle: Vec<f64>,
}

impl Frames {
    /// The frames of configuration `q` (length [`n_coords`]).
    pub fn new(model: &Model, q: &[f64]) -> Frames {
        let mut f = Frames::default();
        f.update(model, q);
        f
    }

    /// Recomputes the frames for `q` in place (no allocation once sized).
    pub fn update(&mut self, model: &Model, q: &[f64]) {
        let n = model.n_joints();
        self.joint.resize(n, [0.0; 2]);
        self.com.resize(n, [0.0; 2]);
        self.angle.resize(n, 0.0);
        self.tip.resize(model.n_arms(), [0.0; 2]);
        self.tip_angle.resize(model.n_arms(), 0.0);
        let r0 = [q[0], q[1]];
        let phi0 = q[2];
        self.base = r0;
        self.base_angle = phi0;
        let (s0, c0) = phi0.sin_cos();
        for (k, arm) in model.arms.iter().enumerate() {
            let off = model.offset(k);
            let m = arm.mount;
            let mut p = [r0[0] + c0 * m[0] - s0 * m[1], r0[1] + s0 * m[0] + c0 * m[1]];
            let mut phi = phi0 + arm.mount_angle;
            for (j, link) in arm.links.iter().enumerate() {
                let i = off + j;
                phi += q[BASE_DOF + i];
                let u = unit(phi);
                self.joint[i] = p;
                self.angle[i] = phi;
                self.com[i] = [p[0] + link.com * u[0], p[1] + link.com * u[1]];
                p = [p[0] + link.length * u[0], p[1] + link.length * u[1]];
            }
            self.tip[k] = p;
            self.tip_angle[k] = phi;
        }
    }
}

/// The 3 × N Jacobian (rows: ẋ, ẏ, ω; row-major in `out`, N = [`n_coords`]) of a point rigidly
/// attached to a body: the base when `link` is `None`, otherwise link `(arm, j)` (0-based local
/// index j). `point` is the point's current world position.
pub fn point_jacobian(
    model: &Model,
    frames: &Frames,
    link: Option<(usize, usize)>,
    point: [f64; 2],
    out: &mut [f64],
) {
    let nc = n_coords(model);
    out[..3 * nc].fill(0.0);
    out[0] = 1.0;
    out[nc + 1] = 1.0;
    let d = perp(sub(point, frames.base));
    out[2] = d[0];
    out[nc + 2] = d[1];
    out[2 * nc + 2] = 1.0;
    if let Some((k, j)) = link {
        let off = model.offset(k);
        for m in 0..=j {
            let col = BASE_DOF + off + m;
            let d = perp(sub(point, frames.joint[off + m]));
            out[col] = d[0];
            out[nc + col] = d[1];
            out[2 * nc + col] = 1.0;
        }
    }
}

/// Velocity `[ẋ, ẏ, ω]` of a point from its Jacobian (as written by [`point_jacobian`]) and `v`.
pub fn point_velocity(jac: &[f64], v: &[f64]) -> [f64; 3] {
    let nc = v.len();
    let mut r = [0.0; 3];
    for (row, r) in r.iter_mut().enumerate() {
        *r = jac[row * nc..(row + 1) * nc].iter().zip(v).map(|(a, b)| a * b).sum();
    }
    r
}
