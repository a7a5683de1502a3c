//! Free-floating rigid-body dynamics of a spatial robot in the simulator's coordinates
//! (`kinematics`: configuration (r0, attitude, θ), generalized velocity u = (v0, ω0, θ̇) in W):
//!
//! `M(q)·u̇ + b(q, u) = (0, 0, τ)` — no external force or moment on the base.
//!
//! * [`mass_matrix`]: the full (6 + n) × (6 + n) `M = Σ_i m_i J_viᵀJ_vi + J_ωiᵀ I_i J_ωi` over
//!   every URDF link (base included), from the Jacobians of the links' CoMs.
//! * [`rnea`]: a recursive Newton–Euler pass in W giving the generalized force for given
//!   (q, u, u̇); with u̇ = 0 it is the bias `b` (Coriolis, centrifugal and gyroscopic terms).
//!   Its components are Kane's: the force on the base, the moment about the root frame's origin,
//!   and each joint's moment about its axis.
//! * [`ForwardDynamics`]: `u̇ = M⁻¹(Q − b)` by a Cholesky factorization.
//!
//! This shares nothing with the planner's spatial model (`crate::model::spatial`: welded bodies,
//! the attitude-fixed inertia H about the system CoM, Newton–Euler at the zero-momentum base
//! twist): here the base translates and turns freely, and the conservation of linear and angular
//! momentum is an outcome, not an assumption.

use nalgebra::{Matrix3, Vector3};

use super::kinematics::{BASE_DOF, Column, Config, Frames, SpatialRobot, point_jacobian};
use crate::error::Result;
use crate::simulate::dynamics::solve_accelerations;

/// Adds one body's `m·J_vᵀJ_v + J_ωᵀ I J_ω` to the row-major N × N matrix `out` (each pair of
/// columns once, written to both triangles).
fn add_body(nc: usize, cols: &[Column], mass: f64, inertia: &Matrix3<f64>, out: &mut [f64]) {
    for (i, a) in cols.iter().enumerate() {
        let (ma, ia) = (mass * a.linear, inertia * a.angular);
        out[a.coord * nc + a.coord] += ma.dot(&a.linear) + ia.dot(&a.angular);
        for b in &cols[i + 1..] {
            let x = ma.dot(&b.linear) + ia.dot(&b.angular);
            out[a.coord * nc + b.coord] += x;
            out[b.coord * nc + a.coord] += x;
        }
    }
}

/// The full mass matrix (row-major N × N into `out`, N = 6 + n) at the configuration whose
/// frames are `frames`; `cols` is scratch space.
pub fn mass_matrix_with(
    robot: &SpatialRobot,
    frames: &Frames,
    cols: &mut Vec<Column>,
    out: &mut [f64],
) {
    let nc = robot.n_coords();
    out[..nc * nc].fill(0.0);
    for (i, link) in robot.links.iter().enumerate() {
        if link.mass == 0.0 && link.inertia == Matrix3::zeros() {
            continue;
        }
        point_jacobian(robot, frames, i, &frames.com[i], cols);
        add_body(nc, cols, link.mass, &frames.inertia[i], out);
    }
}

/// The full mass matrix at `config` (row-major N × N, N = 6 + n), from the body Jacobians.
pub fn mass_matrix(robot: &SpatialRobot, config: &Config) -> Vec<f64> {
    let nc = robot.n_coords();
    let frames = Frames::new(robot, config);
    let mut out = vec![0.0; nc * nc];
    mass_matrix_with(robot, &frames, &mut Vec::new(), &mut out);
    out
}

/// Scratch space of [`rnea`], one entry per link.
#[derive(Debug, Clone, Default)]
pub struct Rnea {
    omega: Vec<Vector3<f64>>,
    alpha: Vec<Vector3<f64>>,
    /// the link frame origin's acceleration
    acc: Vec<Vector3<f64>>,
    force: Vec<Vector3<f64>>,
    /// about the link frame's origin
    moment: Vec<Vector3<f64>>,
}

impl Rnea {
    /// Recursive Newton–Euler in W: the generalized force `Q = M(q)·a + b(q, u)` that gives the
    /// system the generalized acceleration `a`, written into `out` (length N).
    ///
    /// Forward pass from the root (link i, parent p, d = o_i − o_p, joint axis s):
    /// `ω_i = ω_p + s θ̇`, `α_i = α_p + s θ̈ + ω_p × s θ̇`,
    /// `a_oi = a_op + α_p × d + ω_p × (ω_p × d)`, CoM `a_ci = a_oi + α_i × e + ω_i × (ω_i × e)`
    /// (e = c_i − o_i). Backward pass from the tips: `f_i = m_i a_ci + Σ f_child`,
    /// `n_i = I_i α_i + ω_i × I_i ω_i + e × m_i a_ci + Σ (n_child + (o_child − o_i) × f_child)`
    /// about o_i; `Q_θ = s · n_i`, and at the root `Q = (f_0, n_0)`.
    pub fn run(
        &mut self,
        robot: &SpatialRobot,
        frames: &Frames,
        u: &[f64],
        a: &[f64],
        out: &mut [f64],
    ) {
        let nl = robot.links.len();
        for v in
            [&mut self.omega, &mut self.alpha, &mut self.acc, &mut self.force, &mut self.moment]
        {
            v.resize(nl, Vector3::zeros());
        }
        let v3 = |x: &[f64], k: usize| Vector3::new(x[k], x[k + 1], x[k + 2]);
        for (i, link) in robot.links.iter().enumerate() {
            let (omega, alpha, acc) = match link.parent {
                None => (v3(u, 3), v3(a, 3), v3(a, 0)),
                Some(p) => {
                    let (wp, ap) = (self.omega[p], self.alpha[p]);
                    let d = frames.origin[i] - frames.origin[p];
                    let acc = self.acc[p] + ap.cross(&d) + wp.cross(&wp.cross(&d));
                    match link.coord {
                        Some(c) => {
                            let s = frames.axis[i];
                            let (rate, accel) = (u[BASE_DOF + c], a[BASE_DOF + c]);
                            (wp + s * rate, ap + s * accel + wp.cross(&(s * rate)), acc)
                        }
                        None => (wp, ap, acc),
                    }
                }
            };
            let e = frames.com[i] - frames.origin[i];
            let acc_c = acc + alpha.cross(&e) + omega.cross(&omega.cross(&e));
            let inertia = &frames.inertia[i];
            let f = link.mass * acc_c;
            self.omega[i] = omega;
            self.alpha[i] = alpha;
            self.acc[i] = acc;
            self.force[i] = f;
            self.moment[i] = inertia * alpha + omega.cross(&(inertia * omega)) + e.cross(&f);
        }
        for (i, link) in robot.links.iter().enumerate().rev() {
            let (f, n) = (self.force[i], self.moment[i]);
            match link.parent {
                None => {
                    out[..3].copy_from_slice(f.as_slice());
                    out[3..6].copy_from_slice(n.as_slice());
                }
                Some(p) => {
                    if let Some(c) = link.coord {
                        out[BASE_DOF + c] = frames.axis[i].dot(&n);
                    }
                    let d = frames.origin[i] - frames.origin[p];
                    self.force[p] += f;
                    self.moment[p] += n + d.cross(&f);
                }
            }
        }
    }
}

/// [`Rnea::run`] with fresh scratch space.
pub fn rnea(robot: &SpatialRobot, config: &Config, u: &[f64], a: &[f64]) -> Vec<f64> {
    let frames = Frames::new(robot, config);
    let mut out = vec![0.0; robot.n_coords()];
    Rnea::default().run(robot, &frames, u, a, &mut out);
    out
}

/// The bias forces `b(q, u)`: [`rnea`] with zero acceleration.
pub fn bias(robot: &SpatialRobot, config: &Config, u: &[f64]) -> Vec<f64> {
    rnea(robot, config, u, &vec![0.0; u.len()])
}

/// The mass matrix column by column from [`rnea`] with u = 0 and unit accelerations (a
/// cross-check of [`mass_matrix`]; row-major N × N).
pub fn mass_matrix_rnea(robot: &SpatialRobot, config: &Config) -> Vec<f64> {
    let nc = robot.n_coords();
    let zero = vec![0.0; nc];
    let mut e = vec![0.0; nc];
    let mut m = vec![0.0; nc * nc];
    for c in 0..nc {
        e.fill(0.0);
        e[c] = 1.0;
        let col = rnea(robot, config, &zero, &e);
        for r in 0..nc {
            m[r * nc + c] = col[r];
        }
    }
    m
}

/// Scratch space for allocation-free forward dynamics.
#[derive(Debug, Clone)]
pub struct ForwardDynamics {
    pub frames: Frames,
    cols: Vec<Column>,
    rnea: Rnea,
    m: Vec<f64>,
    b: Vec<f64>,
    zero: Vec<f64>,
}

impl ForwardDynamics {
    pub fn new(robot: &SpatialRobot) -> ForwardDynamics {
        let nc = robot.n_coords();
        ForwardDynamics {
            frames: Frames::default(),
            cols: Vec::new(),
            rnea: Rnea::default(),
            m: vec![0.0; nc * nc],
            b: vec![0.0; nc],
            zero: vec![0.0; nc],
        }
    }

    /// The generalized acceleration `a = M⁻¹((0, 0, τ) − b)` at (`config`, `u`) into `a`
    /// (length N).
    pub fn accel(
        &mut self,
        robot: &SpatialRobot,
        config: &Config,
        u: &[f64],
        tau: &[f64],
        a: &mut [f64],
    ) -> Result<()> {
        self.frames.update(robot, config);
        mass_matrix_with(robot, &self.frames, &mut self.cols, &mut self.m);
        self.rnea.run(robot, &self.frames, u, &self.zero, &mut self.b);
        solve_accelerations(&mut self.m, &self.b, tau, BASE_DOF, a)
    }
}

/// Momentum and energy of the whole system, summed link by link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Momentum {
    /// N·s, p = Σ m_i v_ci
    pub linear: [f64; 3],
    /// N·m·s, about the system CoM: Σ I_i ω_i + m_i (c_i − r_c) × (v_ci − v_c)
    pub angular: [f64; 3],
    /// m, the system CoM r_c
    pub com: [f64; 3],
    /// J, ½ Σ (m_i |v_ci|² + ω_iᵀ I_i ω_i)
    pub ke: f64,
}

/// [`Momentum`] at the configuration whose frames are `frames`, velocity `u`; `cols` is scratch.
pub fn momentum_with(
    robot: &SpatialRobot,
    frames: &Frames,
    u: &[f64],
    cols: &mut Vec<Column>,
) -> Momentum {
    let (mut p, mut l_o, mut mr, mut ke) =
        (Vector3::zeros(), Vector3::zeros(), Vector3::zeros(), 0.0);
    for (i, link) in robot.links.iter().enumerate() {
        let c = frames.com[i];
        point_jacobian(robot, frames, i, &c, cols);
        let (v, w) = super::kinematics::point_velocity(cols, u);
        let iw = frames.inertia[i] * w;
        p += link.mass * v;
        l_o += iw + link.mass * c.cross(&v);
        mr += link.mass * c;
        ke += 0.5 * (link.mass * v.norm_squared() + w.dot(&iw));
    }
    let com = mr / robot.total_mass;
    let l = l_o - com.cross(&p);
    Momentum { linear: p.into(), angular: l.into(), com: com.into(), ke }
}

/// [`Momentum`] of the system at (`config`, `u`).
pub fn momentum(robot: &SpatialRobot, config: &Config, u: &[f64]) -> Momentum {
    let frames = Frames::new(robot, config);
    momentum_with(robot, &frames, u, &mut Vec::new())
}
