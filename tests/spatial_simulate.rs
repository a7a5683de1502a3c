//! The spatial simulator (src/simulate/spatial/, docs/verification.md): its mass matrix and bias
//! against independent checks, the paper robot as URDF against the planar simulator, `--verify`
//! of the 14-DOF dual-arm plans, and the bad input it adds.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rpl::scenario::{self, AnyScenario, SpatialScenario};
use rpl::simulate::integrator::Dop853Settings;
use rpl::simulate::spatial::SpatialStart;
use rpl::simulate::spatial::dynamics::{mass_matrix, mass_matrix_rnea, momentum, rnea};
use rpl::simulate::spatial::kinematics::{
    Config, Frames, SpatialRobot, exp_map, retract, rotation_angle, rotation_vector_rate,
};
use rpl::simulate::verify::Figures;
use rpl::simulate::{TorqueSource, integrate, integrate_spatial};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn spatial(name: &str) -> SpatialScenario {
    match scenario::load_any(&root().join("scenarios").join(name), &[]).expect("loads") {
        AnyScenario::Spatial(s) => s,
        AnyScenario::Planar(_) => panic!("{name} is a URDF scenario"),
    }
}

fn robot_of(s: &SpatialScenario) -> SpatialRobot {
    SpatialRobot::new(&s.robot, &s.tip_offsets).expect("robot")
}

/// A small deterministic pseudo-random generator, values in [-0.5, 0.5).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
    fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
    fn v3(&mut self, scale: f64) -> Vector3<f64> {
        Vector3::new(self.next(), self.next(), self.next()) * scale
    }
}

/// A random configuration (position, a general attitude, θ) of `robot`.
fn random_pose(
    robot: &SpatialRobot,
    rng: &mut Rng,
) -> (Vector3<f64>, UnitQuaternion<f64>, Vec<f64>) {
    let attitude = UnitQuaternion::from_scaled_axis(rng.v3(4.0));
    (rng.v3(2.0), attitude, rng.vec(robot.n_joints, 4.0))
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// ω from two attitudes a short time 2ε apart: R₊R₋ᵀ ≈ exp([ω]·2ε).
fn angular_velocity(plus: &Matrix3<f64>, minus: &Matrix3<f64>, eps: f64) -> Vector3<f64> {
    let d = plus * minus.transpose();
    let s = (d - d.transpose()) * 0.5;
    Vector3::new(s[(2, 1)], s[(0, 2)], s[(1, 0)]) / (2.0 * eps)
}

/// M from the CoM Jacobians equals M built column by column from Newton–Euler, is symmetric and
/// positive definite, and ½ uᵀMu is the kinetic energy ½ Σ m|v|² + ωᵀIω of every link, with v and
/// ω taken by central differences of the link frames along u (no Jacobian involved).
#[test]
fn mass_matrix_is_newton_euler_and_the_kinetic_energy_of_finite_differences() {
    for name in ["spatial_dual_arm.toml", "paper_urdf.toml"] {
        let sc = spatial(name);
        let robot = robot_of(&sc);
        let nc = robot.n_coords();
        let mut rng = Rng(11);
        for _ in 0..4 {
            let (r0, att, theta) = random_pose(&robot, &mut rng);
            let config = Config { position: r0, attitude: att, theta: &theta };
            let m = mass_matrix(&robot, &config);
            let m_ne = mass_matrix_rnea(&robot, &config);
            let scale = m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            assert!(max_abs_diff(&m, &m_ne) < 1e-12 * scale, "{name}: M vs Newton–Euler");
            for r in 0..nc {
                for c in 0..nc {
                    assert!((m[r * nc + c] - m[c * nc + r]).abs() <= 1e-13 * scale);
                }
            }
            let mut chol = m.clone();
            assert!(rpl::simulate::dynamics::cholesky(&mut chol, nc).is_ok(), "{name}: SPD");

            let u = rng.vec(nc, 0.6);
            let ke_m: f64 = 0.5
                * (0..nc)
                    .map(|r| u[r] * (0..nc).map(|c| m[r * nc + c] * u[c]).sum::<f64>())
                    .sum::<f64>();
            let eps = 1e-5;
            let at = |s: f64| {
                let th: Vec<f64> = theta.iter().zip(&u[6..]).map(|(a, b)| a + s * b).collect();
                let w0 = Vector3::new(u[3], u[4], u[5]);
                let config = Config {
                    position: r0 + Vector3::new(u[0], u[1], u[2]) * s,
                    attitude: UnitQuaternion::from_scaled_axis(w0 * s) * att,
                    theta: &th,
                };
                Frames::new(&robot, &config)
            };
            let (fp, fm) = (at(eps), at(-eps));
            let mut ke_fd = 0.0;
            for (i, link) in robot.links.iter().enumerate() {
                let v = (fp.com[i] - fm.com[i]) / (2.0 * eps);
                let w = angular_velocity(&fp.rotation[i], &fm.rotation[i], eps);
                let frames = at(0.0);
                ke_fd += 0.5 * (link.mass * v.norm_squared() + w.dot(&(frames.inertia[i] * w)));
            }
            assert!(
                (ke_m - ke_fd).abs() < 1e-8 * ke_m,
                "{name}: ½uᵀMu = {ke_m} vs finite differences {ke_fd}"
            );
            assert!((momentum(&robot, &config, &u).ke - ke_m).abs() < 1e-12 * ke_m);
        }
    }
}

/// The bias b(q, u) = rnea(q, u, 0) makes a free motion (zero torques, from a nonzero velocity)
/// keep its linear and angular momentum and its energy, and the system CoM move uniformly; a
/// torque-driven motion keeps its momentum zero and satisfies W = ΔKE (∫ τ·θ̇ dt = ΔKE).
#[test]
fn free_and_driven_motions_conserve_momentum_and_balance_energy() {
    let sc = spatial("spatial_dual_arm.toml");
    let robot = robot_of(&sc);
    let (n, nc) = (robot.n_joints, robot.n_coords());
    let mut rng = Rng(5);
    let times: Vec<f64> = (0..=200).map(|i| i as f64 * 0.01).collect();
    let settings = Dop853Settings::default();

    // free motion from a nonzero velocity, the base turning at ~0.1 rad/s
    let start = SpatialStart {
        position: [0.3, -0.1, 0.2],
        orientation: [0.9, 0.1, -0.3, 0.2],
        theta: sc.initial.joint_angles.clone(),
        velocity: rng.vec(nc, 0.4),
    };
    let zero = |_t: f64, out: &mut [f64]| out.fill(0.0);
    let sim = integrate_spatial(&robot, &start, &times, &zero, &settings).expect("simulates");
    let s0 = &sim.samples[0];
    let config0 = Config {
        position: Vector3::from(start.position),
        attitude: rpl::simulate::spatial::unit_quaternion(start.orientation).expect("unit"),
        theta: &start.theta,
    };
    let mom0 = momentum(&robot, &config0, &start.velocity);
    let (p0, l0) = (Vector3::from(s0.linear_momentum), Vector3::from(s0.angular_momentum));
    assert!(p0.norm() > 1.0 && l0.norm() > 1.0 && s0.ke > 1.0, "the motion must be lively");
    let mut turn = 0.0f64;
    for s in &sim.samples {
        let (p, l) = (Vector3::from(s.linear_momentum), Vector3::from(s.angular_momentum));
        assert!((p - p0).norm() < 1e-12 * p0.norm(), "p drifts at t = {}", s.t);
        assert!((l - l0).norm() < 1e-12 * l0.norm(), "L drifts at t = {}", s.t);
        assert!((s.ke - s0.ke).abs() < 1e-12 * s0.ke, "KE drifts at t = {}", s.t);
        assert_eq!(s.work, 0.0);
        // the CoM moves at p/M
        let theta = s.q.clone();
        let config = Config {
            position: Vector3::new(s.base[0], s.base[1], s.base[2]),
            attitude: UnitQuaternion::new_normalize(nalgebra::Quaternion::new(
                s.base[3], s.base[4], s.base[5], s.base[6],
            )),
            theta: &theta,
        };
        let u: Vec<f64> = s.base[7..13].iter().chain(&s.dq).copied().collect();
        let com = Vector3::from(momentum(&robot, &config, &u).com);
        let expected = Vector3::from(mom0.com) + p0 / robot.total_mass * s.t;
        assert!((com - expected).norm() < 1e-11, "CoM off its line at t = {}", s.t);
        let unit = s.base[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((unit - 1.0).abs() < 1e-15, "unit quaternion: |q| − 1 = {:e}", unit - 1.0);
        turn = turn.max(rotation_angle(&config0.attitude, &config.attitude));
    }
    assert!(turn > 0.05, "the base must turn: {turn}");

    // driven from rest by smooth torques: momentum stays zero, W = ΔKE
    let coef: Vec<[f64; 2]> = (0..n).map(|_| [rng.next(), rng.next()]).collect();
    let torque = move |t: f64, out: &mut [f64]| {
        for (o, c) in out.iter_mut().zip(&coef) {
            *o = c[0] * (1.3 * t + 6.0 * c[1]).sin();
        }
    };
    let rest = SpatialStart { velocity: vec![0.0; nc], ..start };
    let sim = integrate_spatial(&robot, &rest, &times, &torque, &settings).expect("simulates");
    let ke_peak = sim.samples.iter().fold(0.0f64, |m, s| m.max(s.ke));
    assert!(ke_peak > 1e-2, "the test must move the robot: KE {ke_peak}");
    for s in &sim.samples {
        let bound = 1e-12 * ke_peak.max(1.0);
        assert!(Vector3::from(s.linear_momentum).norm() < bound, "p at t = {}", s.t);
        assert!(Vector3::from(s.angular_momentum).norm() < bound, "L at t = {}", s.t);
        assert!((s.work - s.ke).abs() < 1e-11 * ke_peak, "W = {} KE = {}", s.work, s.ke);
    }
    // and power: τ·θ̇ = dKE/dt at one state, by Newton–Euler's own generalized force
    let (r0, att, theta) = random_pose(&robot, &mut rng);
    let u = rng.vec(nc, 0.5);
    let a = rng.vec(nc, 0.5);
    let q = rnea(&robot, &Config { position: r0, attitude: att, theta: &theta }, &u, &a);
    let eps = 1e-5;
    let ke_at = |s: f64| {
        let th: Vec<f64> = theta
            .iter()
            .zip(u[6..].iter().zip(&a[6..]))
            .map(|(x, (v, w))| x + s * v + 0.5 * s * s * w)
            .collect();
        let w0 = Vector3::new(u[3], u[4], u[5]);
        let dw0 = Vector3::new(a[3], a[4], a[5]);
        let config = Config {
            position: r0 + Vector3::new(u[0], u[1], u[2]) * s,
            // ω0(s) = ω0 + s·ω̇0 to first order: exp of ∫ω0 in W
            attitude: exp_map(&(w0 * s + dw0 * (0.5 * s * s))) * att,
            theta: &th,
        };
        let us: Vec<f64> = u.iter().zip(&a).map(|(v, w)| v + s * w).collect();
        momentum(&robot, &config, &us).ke
    };
    let dke = (ke_at(eps) - ke_at(-eps)) / (2.0 * eps);
    let power: f64 = q.iter().zip(&u).map(|(f, v)| f * v).sum();
    assert!((dke - power).abs() < 1e-7 * power.abs().max(1.0), "dKE/dt {dke} vs Q·u {power}");
}

/// The rotation-vector chart: φ̇ = J_l(φ)⁻¹ω makes exp(φ(t)) ⊗ q turn at ω (in W), for small and
/// large φ, and exp_map keeps rotations far below nalgebra's identity cut-off.
#[test]
fn the_attitude_chart_turns_at_the_angular_velocity() {
    let mut rng = Rng(3);
    let q_ref = UnitQuaternion::from_scaled_axis(Vector3::new(0.3, -1.1, 0.7));
    for scale in [1e-9, 1e-3, 0.5, 2.5] {
        let phi = rng.v3(2.0 * scale);
        let omega = rng.v3(2.0);
        let phi_dot = rotation_vector_rate(&phi, &omega);
        let eps = 1e-6;
        let plus = retract(&q_ref, &(phi + phi_dot * eps)).to_rotation_matrix();
        let minus = retract(&q_ref, &(phi - phi_dot * eps)).to_rotation_matrix();
        let w = angular_velocity(plus.matrix(), minus.matrix(), eps);
        assert!((w - omega).norm() < 1e-8, "|φ| = {}: ω {w} vs {omega}", phi.norm());
    }
    let tiny = Vector3::new(1e-17, -2e-17, 3e-17);
    let q = exp_map(&tiny);
    assert_eq!([q.i, q.j, q.k], [5e-18, -1e-17, 1.5e-17]);
    let angle = rotation_angle(&UnitQuaternion::identity(), &q);
    assert!((angle - tiny.norm()).abs() < 1e-32, "{angle:e}");
}

/// The paper robot written as URDF (every joint about +z, docs/scenario.md "URDF scenarios")
/// driven by the same torques from the same state moves as the planar simulator's paper robot,
/// sample by sample, to ~1e-10.
#[test]
fn the_paper_robot_as_urdf_moves_as_the_planar_simulator_says() {
    let sc = spatial("paper_urdf.toml");
    let robot = robot_of(&sc);
    let planar = scenario::load(&root().join("scenarios/paper.toml"), &[]).expect("paper");
    let model = planar.robot.planar().expect("planar").clone();
    let n = model.n_joints();
    assert_eq!(robot.n_joints, n);
    let times: Vec<f64> = (0..=300).map(|i| i as f64 * 0.01).collect();
    let torque = |t: f64, out: &mut [f64]| {
        for (i, o) in out.iter_mut().enumerate() {
            let k = i as f64;
            *o = (0.8 - 0.25 * k) * (0.9 * t + k).sin() + 0.3 * (2.1 * t - k).cos();
        }
    };
    let settings = Dop853Settings::default();
    let flat = integrate(&model, &planar.initial, &times, &torque, &settings).expect("planar");
    let start = SpatialStart {
        position: sc.initial.base_position,
        orientation: sc.initial.base_orientation,
        theta: sc.initial.joint_angles.clone(),
        velocity: vec![0.0; robot.n_coords()],
    };
    assert_eq!(start.theta, planar.initial.joint_angles);
    let space = integrate_spatial(&robot, &start, &times, &torque, &settings).expect("spatial");
    let (mut dq, mut dbase, mut dee) = (0.0f64, 0.0f64, 0.0f64);
    let mut moved = 0.0f64;
    for (a, b) in flat.samples.iter().zip(&space.samples) {
        assert_eq!(a.t, b.t);
        dq = dq.max(max_abs_diff(&a.q, &b.q)).max(max_abs_diff(&a.dq, &b.dq));
        // base: x, y, yaw, vx, vy, rate against x, y, the quaternion's yaw, vx, vy, wz; and
        // nothing leaves the plane
        let yaw = 2.0 * b.base[6].atan2(b.base[3]);
        let planar_like = [b.base[0], b.base[1], yaw, b.base[7], b.base[8], b.base[12]];
        dbase = dbase.max(max_abs_diff(&a.base, &planar_like));
        for z in [b.base[2], b.base[4], b.base[5], b.base[9], b.base[10], b.base[11]] {
            assert!(z.abs() < 1e-14, "out of the plane: {z:e}");
        }
        for (ea, eb) in a.ee.iter().zip(&b.ee) {
            let tip_yaw = 2.0 * eb[6].atan2(eb[3]);
            let wrapped = (ea[2] - tip_yaw + std::f64::consts::PI)
                .rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
            dee = dee.max((ea[0] - eb[0]).abs()).max((ea[1] - eb[1]).abs()).max(wrapped.abs());
        }
        assert!((a.ke - b.ke).abs() < 1e-12 * a.ke.max(1.0));
        assert!((a.angular_momentum[2] - b.angular_momentum[2]).abs() < 1e-12);
        moved = moved.max(max_abs_diff(&a.q, &planar.initial.joint_angles));
    }
    assert!(moved > 0.05, "the arms must move: {moved}");
    assert!(dq < 1e-10 && dbase < 1e-10 && dee < 1e-10, "θ {dq:e} base {dbase:e} ee {dee:e}");
}

fn rpl(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_rpl")).args(args).output().unwrap()
}

fn verification(dir: &Path) -> (Vec<String>, Vec<f64>) {
    let text = std::fs::read_to_string(dir.join("verification.csv")).expect("verification.csv");
    let mut lines = text.lines();
    let header = lines.next().expect("header").split(',').map(String::from).collect();
    let row: Vec<&str> = lines.next().expect("row").split(',').collect();
    let mut values: Vec<f64> = row[..7].iter().map(|x| x.parse().expect("number")).collect();
    values.push(if row[7] == "true" { 1.0 } else { 0.0 });
    (header, values)
}

/// A 4-point Lagrange cubic through the plan's torques (a test-only interpolant: rpl simulate
/// interpolates linearly, docs/verification.md).
struct CubicTorques<'a>(&'a rpl::trajectory::Trajectory);

impl TorqueSource for CubicTorques<'_> {
    fn torque(&self, interval: usize, t: f64, out: &mut [f64]) {
        let s = &self.0.samples;
        let j0 = interval.saturating_sub(1).min(s.len() - 4);
        for (i, o) in out.iter_mut().enumerate() {
            *o = (0..4)
                .map(|m| {
                    let l: f64 = (0..4)
                        .filter(|&r| r != m)
                        .map(|r| (t - s[j0 + r].t) / (s[j0 + m].t - s[j0 + r].t))
                        .product();
                    l * s[j0 + m].tau()[i]
                })
                .sum();
        }
    }
}

/// `rpl plan spatial_dual_arm.toml --verify` (3001 samples, 100 Hz): all three plans pass, each
/// interpolation figure (attitude, base rate, capture, joint deviation) inside half its
/// tolerance and the conservation figures at round-off. What is left is the linear torque
/// interpolation's h² error: driven by a cubic through the same torque samples, the nominal plan
/// turns its base at least 100× less (1.2e-11 rad against 4.7e-9).
///
/// Measured (docs/verification.md): attitude drift 4.7e-9, 1.2e-9 and 7.2e-8 rad for nominal,
/// local and optimal at 100 Hz; at 1 kHz (`--set plan.samples=30001`) every interpolation figure
/// falls by h² (×100).
#[test]
fn verify_passes_every_dual_arm_plan_and_its_misses_are_the_interpolations() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let sc_path = root().join("scenarios/spatial_dual_arm.toml");
    let run = rpl(&["plan", sc_path.to_str().unwrap(), "--verify", "--out", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert_eq!(run.status.code(), Some(0), "{stdout}{stderr}");
    assert!(!stderr.contains("verification_failed"), "{stderr}");
    let tol = Figures::for_step(0.01);
    let tol: Vec<f64> = tol.named().iter().map(|(_, v)| *v).collect();
    for planner in ["nominal", "local", "optimal"] {
        let (header, v) = verification(&out.join(planner));
        assert_eq!(header[0], "attitude_drift");
        assert_eq!(v[7], 1.0, "{planner} passed");
        // attitude_drift, max_base_rate, capture_pos_err, max_joint_deviation
        for i in [0, 1, 5, 6] {
            assert!(v[i] < 0.5 * tol[i], "{planner}: interpolation figure {i}: {:e}", v[i]);
        }
        for i in [2, 3, 4] {
            assert!(v[i] < tol[i] * 1e-3, "{planner}: conservation figure {i}: {:e}", v[i]);
        }
    }

    // the same nominal samples, a cubic between them: the attitude drift falls at least 100-fold
    let sc = spatial("spatial_dual_arm.toml");
    let robot = robot_of(&sc);
    let (_, linear) = verification(&out.join("nominal"));
    let plan =
        rpl::output::csv_io::read_trajectory(&out.join("nominal/trajectory.csv")).expect("reads");
    let start = SpatialStart::at_rest(&sc, &robot);
    let times: Vec<f64> = plan.samples.iter().map(|s| s.t).collect();
    let settings = Dop853Settings::default();
    let sim = integrate_spatial(&robot, &start, &times, &CubicTorques(&plan), &settings)
        .expect("simulates");
    let f = rpl::simulate::figures(&sim, &plan, &sc.target.grapple);
    let checks = f.checks(&Figures::for_step(0.01));
    assert!(checks.iter().all(|c| c.passed), "{checks:?}");
    assert!(f.attitude_drift < linear[0] / 100.0, "cubic: {:e}", f.attitude_drift);
}

/// `rpl simulate SIMULATED --trajectory` of `planner`'s plan (101 samples) of PLANNED exits 2 with
/// `message` and writes nothing.
fn refuses_a_plan_of(planned: &str, planner: &str, simulated: &str, message: &str) {
    let dir = tempfile::tempdir().unwrap();
    let (planned, simulated) = (root().join(planned), root().join(simulated));
    let plan_dir = dir.path().join("plan");
    let plan = rpl(&[
        "plan",
        planned.to_str().unwrap(),
        "--planner",
        planner,
        "--set",
        "plan.samples=101",
        "--out",
        plan_dir.to_str().unwrap(),
    ]);
    assert!(plan.status.success(), "{}", String::from_utf8_lossy(&plan.stderr));
    let out = dir.path().join("sim");
    let traj = plan_dir.join("trajectory.csv");
    let run = rpl(&[
        "simulate",
        simulated.to_str().unwrap(),
        "--trajectory",
        traj.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(message), "{stderr}");
    assert!(!out.exists());
}

/// A plan of the other kind of robot is bad input (exit 2), naming the trajectory, and nothing is
/// written: a planar plan simulated on the spatial robot, and a spatial plan on the planar one.
#[test]
fn a_plan_of_the_other_kind_is_bad_input() {
    refuses_a_plan_of(
        "scenarios/paper.toml",
        "nominal",
        "scenarios/spatial_dual_arm.toml",
        "trajectory is a planar plan (base_angle columns) but the scenario's robot is spatial",
    );
    refuses_a_plan_of(
        "scenarios/spatial_dual_arm.toml",
        "local",
        "scenarios/paper.toml",
        "trajectory is a spatial plan (base_qw columns) but the scenario's robot is planar",
    );
}
