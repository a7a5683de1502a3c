//! The spatial model (src/model/spatial): kinematics, momentum, Jacobians and inverse dynamics,
//! each checked against an independent computation (finite differences of positions and
//! attitudes, body velocities, a second dynamics route, the planar model).

use std::path::Path;

use num_dual::Dual64;
use rpl::linalg::cholesky;
use rpl::model::spatial::crba::{forward_dynamics, full_dynamics, mass_matrix};
use rpl::model::spatial::{
    SpatialInertia, SpatialKinematics, SpatialModel, generalized_jacobian_into, inverse_dynamics,
    inverse_dynamics_crba, newton_euler, task_jacobians_into, zero_momentum_twist,
};
use rpl::model::{Dual2Sym, Inertia, Kinematics, generalized_jacobian};
use rpl::scenario::urdf::{Mat3, Pose, UrdfRobot, rpy_matrix};

const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Two 7-DOF arms (tests/data/urdf/seven_dof_arms.urdf) with grasp points off the hand origins.
fn seven() -> SpatialModel {
    let path = Path::new("tests/data/urdf/seven_dof_arms.urdf");
    let robot = UrdfRobot::read(path, &["a1_hand", "a2_hand"]).expect("valid URDF");
    SpatialModel::new(&robot, &[[0.03, -0.02, 0.05], [0.0, 0.04, 0.02]])
}

/// The paper robot as URDF (tests/data/urdf/paper.urdf), grasping at the link tips.
fn paper_urdf() -> SpatialModel {
    let path = Path::new("tests/data/urdf/paper.urdf");
    let robot = UrdfRobot::read(path, &["a1_l3", "a2_l3"]).expect("valid URDF");
    SpatialModel::new(&robot, &[[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
}

/// A deterministic uniform generator on [-1, 1) (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
    fn v3(&mut self, scale: f64) -> [f64; 3] {
        [scale * self.next(), scale * self.next(), scale * self.next()]
    }
}

fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn transpose(a: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

fn mv(a: &Mat3, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// exp([w]×) by Rodrigues' formula.
fn exp_so3(w: [f64; 3]) -> Mat3 {
    let t = dot3(w, w).sqrt();
    if t == 0.0 {
        return IDENTITY;
    }
    let a = w.map(|x| x / t);
    let (s, c) = t.sin_cos();
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let k = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]][i][j];
            (if i == j { c } else { 0.0 }) + s * k + (1.0 - c) * a[i] * a[j]
        })
    })
}

/// The rotation vector of a rotation matrix (angle below π).
fn log_so3(r: &Mat3) -> [f64; 3] {
    let cos = ((r[0][0] + r[1][1] + r[2][2] - 1.0) / 2.0).clamp(-1.0, 1.0);
    let t = cos.acos();
    let v = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
    let k = if t < 1e-8 { 0.5 } else { t / (2.0 * t.sin()) };
    v.map(|x| x * k)
}

/// Relative distance ‖a − b‖∞ / max(‖b‖∞, floor).
fn rel(a: &[f64], b: &[f64], floor: f64) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(floor, |m, x| m.max(x.abs()));
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

fn kin(model: &SpatialModel, base_rot: &Mat3, theta: &[f64]) -> SpatialKinematics<f64> {
    SpatialKinematics::new(model, base_rot, theta)
}

fn inertia(model: &SpatialModel, kin: &SpatialKinematics<f64>) -> SpatialInertia<f64> {
    SpatialInertia::new(model, kin)
}

fn add_scaled(x: &[f64], v: &[f64], s: f64) -> Vec<f64> {
    x.iter().zip(v).map(|(a, b)| a + s * b).collect()
}

/// A few configurations of the 7-DOF robot: random joint angles and base attitudes.
fn configurations(model: &SpatialModel, count: usize) -> Vec<(Mat3, Vec<f64>)> {
    let mut rng = Rng(0x5eed_1234_abcd_0001);
    (0..count)
        .map(|i| {
            let rot = if i == 0 { IDENTITY } else { exp_so3(rng.v3(2.0)) };
            (rot, rng.vec(model.n_joints(), 2.5))
        })
        .collect()
}

/// Body velocities by central differences along θ ± hθ̇ with the base attitude exp(±h[ω0])R0:
/// per body the CoM velocity relative to the system CoM and the angular velocity.
fn body_velocities(
    model: &SpatialModel,
    base_rot: &Mat3,
    theta: &[f64],
    omega0: [f64; 3],
    theta_dot: &[f64],
    h: f64,
) -> Vec<([f64; 3], [f64; 3])> {
    let at = |s: f64| {
        let rot = mul(&exp_so3(omega0.map(|w| w * s)), base_rot);
        kin(model, &rot, &add_scaled(theta, theta_dot, s))
    };
    let (kp, km) = (at(h), at(-h));
    (0..model.bodies.len())
        .map(|b| {
            let sp = sub(kp.com[b], kp.rho_c);
            let sm = sub(km.com[b], km.rho_c);
            let v = sub(sp, sm).map(|x| x / (2.0 * h));
            let w = log_so3(&mul(&kp.rot[b], &transpose(&km.rot[b]))).map(|x| x / (2.0 * h));
            (v, w)
        })
        .collect()
}

/// Angular momentum about the system CoM and kinetic energy from body velocities.
fn momentum_and_energy(
    model: &SpatialModel,
    k0: &SpatialKinematics<f64>,
    vel: &[([f64; 3], [f64; 3])],
) -> ([f64; 3], f64) {
    let mut l = [0.0; 3];
    let mut e = 0.0;
    for (b, (body, (v, w))) in model.bodies.iter().zip(vel).enumerate() {
        let iw = mul(&mul(&k0.rot[b], &body.inertia), &transpose(&k0.rot[b]));
        let iw_w = mv(&iw, *w);
        let s = sub(k0.com[b], k0.rho_c);
        let ms = cross(s, *v);
        for a in 0..3 {
            l[a] += body.mass * ms[a] + iw_w[a];
        }
        e += 0.5 * (body.mass * dot3(*v, *v) + dot3(*w, iw_w));
    }
    (l, e)
}

#[test]
fn the_model_follows_the_urdf_joint_order_and_welds() {
    let model = seven();
    assert_eq!((model.n_joints(), model.n_arms(), model.bodies.len()), (14, 2, 15));
    assert_eq!((model.offset(0), model.offset(1)), (0, 7));
    assert_eq!(model.joints[7].name, "a2_j1");
    assert_eq!(model.joints[7].parent, 0);
    assert_eq!(model.joints[8].parent, 8);
    assert_eq!((model.arms[0].tip_body, model.arms[1].tip_body), (7, 14));
    // the base welds the mount (12 kg), each last body its tool (0.6 kg)
    assert!((model.bodies[0].mass - 412.0).abs() < 1e-12);
    assert!((model.bodies[7].mass - 1.4).abs() < 1e-12);
    let arm_mass = [3.5, 3.0, 2.6, 2.2, 1.8, 1.2, 0.8].iter().sum::<f64>();
    let expected = 412.0 + arm_mass + 1.1 * arm_mass + 1.2;
    assert!((model.total_mass() - expected).abs() < 1e-10);
    assert!(model.arms[0].limits[0] == Some([-2.9, 2.9]) && model.arms[0].limits[6].is_none());
}

#[test]
fn grasp_points_tip_frames_and_the_com_equal_a_walk_over_the_urdf_links() {
    // every link's world pose composed from the URDF joints directly: parent ∘ origin, then
    // the rotation by θ about the axis for a movable joint
    let path = Path::new("tests/data/urdf/seven_dof_arms.urdf");
    let robot = UrdfRobot::read(path, &["a1_hand", "a2_hand"]).unwrap();
    let offsets = [[0.03, -0.02, 0.05], [0.0, 0.04, 0.02]];
    let model = SpatialModel::new(&robot, &offsets);
    let order = robot.joint_order();
    for (rot, theta) in configurations(&model, 3) {
        let mut pose: Vec<Option<Pose>> = vec![None; robot.links.len()];
        pose[robot.base] = Some(Pose { rotation: rot, translation: [0.0; 3] });
        while pose.iter().any(Option::is_none) {
            for joint in &robot.joints {
                let (Some(parent), None) = (pose[joint.parent], pose[joint.child]) else {
                    continue;
                };
                let mut p = parent.compose(&joint.origin);
                if let Some(j) = order.iter().position(|&o| robot.joints[o].name == joint.name) {
                    let turn = exp_so3(joint.axis.map(|a| a * theta[j]));
                    p = p.compose(&Pose { rotation: turn, translation: [0.0; 3] });
                }
                pose[joint.child] = Some(p);
            }
        }
        let pose: Vec<Pose> = pose.into_iter().map(Option::unwrap).collect();
        let k0 = kin(&model, &rot, &theta);
        for (k, tip) in ["a1_hand", "a2_hand"].iter().enumerate() {
            let t = pose[robot.link_index(tip).unwrap()];
            assert!(rel(&k0.ee[k], &t.apply(offsets[k]), 1.0) < 1e-14);
            let r: Vec<f64> = k0.ee_rot[k].iter().flatten().copied().collect();
            let expected: Vec<f64> = t.rotation.iter().flatten().copied().collect();
            assert!(rel(&r, &expected, 1.0) < 1e-14);
        }
        let mass: f64 = robot.links.iter().map(|l| l.inertial.mass).sum();
        let mut com = [0.0; 3];
        for (link, p) in robot.links.iter().zip(&pose) {
            let c = p.apply(link.inertial.com);
            for a in 0..3 {
                com[a] += link.inertial.mass * c[a] / mass;
            }
        }
        assert!((mass - model.total_mass()).abs() < 1e-12);
        assert!(rel(&k0.rho_c, &com, 1.0) < 1e-14, "{:?} vs {com:?}", k0.rho_c);
    }
}

#[test]
fn task_jacobians_equal_finite_differences_of_grasp_points_and_tip_rotations() {
    let model = seven();
    let n = model.n_joints();
    let h = 1e-6;
    for (rot, theta) in configurations(&model, 4) {
        let k0 = kin(&model, &rot, &theta);
        let mut inertia = SpatialInertia::empty();
        inertia.update_coupling(&model, &k0);
        let (mut jv, mut jw) = (Vec::new(), Vec::new());
        task_jacobians_into(&model, &k0, &inertia, &mut jv, &mut jw);
        let (mut fd_v, mut fd_w) = (vec![0.0; 6 * n], vec![0.0; 6 * n]);
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            let kp = kin(&model, &rot, &add_scaled(&theta, &e, h));
            let km = kin(&model, &rot, &add_scaled(&theta, &e, -h));
            for k in 0..2 {
                let dp = sub(sub(kp.ee[k], kp.rho_c), sub(km.ee[k], km.rho_c));
                let dr = log_so3(&mul(&kp.ee_rot[k], &transpose(&km.ee_rot[k])));
                for r in 0..3 {
                    fd_v[(3 * k + r) * n + j] = dp[r] / (2.0 * h);
                    fd_w[(3 * k + r) * n + j] = dr[r] / (2.0 * h);
                }
            }
        }
        assert!(rel(&jv, &fd_v, 1e-3) < 1e-8, "J_v off by {}", rel(&jv, &fd_v, 1e-3));
        assert!(rel(&jw, &fd_w, 1e-3) < 1e-8, "J_ω off by {}", rel(&jw, &fd_w, 1e-3));
        // J_ω is exactly 0 off the arm and the unit axes on it
        assert!(jw[7..14].iter().all(|&x| x == 0.0));
        let col_norm = (0..3).map(|r| jw[r * n + 3] * jw[r * n + 3]).sum::<f64>();
        assert!((col_norm - 1.0).abs() < 1e-14);
    }
}

#[test]
fn ib_and_ibm_equal_the_angular_momentum_of_body_velocities() {
    let model = seven();
    let mut rng = Rng(77);
    for (rot, theta) in configurations(&model, 4) {
        let k0 = kin(&model, &rot, &theta);
        let inertia = inertia(&model, &k0);
        let omega0 = rng.v3(0.3);
        let theta_dot = rng.vec(model.n_joints(), 0.5);
        let vel = body_velocities(&model, &rot, &theta, omega0, &theta_dot, 1e-5);
        let (l_fd, ke_fd) = momentum_and_energy(&model, &k0, &vel);
        let l = inertia.angular_momentum(omega0, &theta_dot);
        assert!(rel(&l, &l_fd, 1e-3) < 1e-8, "L off by {}", rel(&l, &l_fd, 1e-3));
        // Ĩ_b alone (θ̇ = 0) and Ĩ_bm alone (ω0 = 0)
        let zero = vec![0.0; model.n_joints()];
        let vel_b = body_velocities(&model, &rot, &theta, omega0, &zero, 1e-5);
        let lb = inertia.angular_momentum(omega0, &zero);
        assert!(rel(&lb, &momentum_and_energy(&model, &k0, &vel_b).0, 1e-3) < 1e-8);
        let vel_m = body_velocities(&model, &rot, &theta, [0.0; 3], &theta_dot, 1e-5);
        let lm = inertia.angular_momentum([0.0; 3], &theta_dot);
        assert!(rel(&lm, &momentum_and_energy(&model, &k0, &vel_m).0, 1e-3) < 1e-8);
        // and the kinetic energy with a rotating base
        let ke = inertia.kinetic_energy(omega0, &theta_dot);
        assert!((ke - ke_fd).abs() < 1e-8 * ke_fd, "KE {ke} vs {ke_fd}");
        assert!(ke > 0.0);
    }
}

#[test]
fn h_is_the_kinetic_energy_of_body_velocities_and_symmetric_positive_definite() {
    let model = seven();
    let n = model.n_joints();
    let mut rng = Rng(4242);
    let mut h_identity: Option<Vec<f64>> = None;
    for (rot, theta) in configurations(&model, 5) {
        let k0 = kin(&model, &rot, &theta);
        let inertia = inertia(&model, &k0);
        for _ in 0..3 {
            let theta_dot = rng.vec(n, 0.5);
            let vel = body_velocities(&model, &rot, &theta, [0.0; 3], &theta_dot, 1e-5);
            let (_, ke_fd) = momentum_and_energy(&model, &k0, &vel);
            let ke = inertia.joint_ke(&theta_dot);
            let ke_rates = inertia.joint_ke_from_rates(&model, &k0, &theta_dot);
            assert!(ke > 0.0 && (ke - ke_fd).abs() < 1e-8 * ke_fd, "{ke} vs {ke_fd}");
            assert!((ke_rates - ke).abs() < 1e-13 * ke, "{ke_rates} vs {ke}");
        }
        for r in 0..n {
            for c in 0..n {
                assert_eq!(inertia.h[r * n + c], inertia.h[c * n + r]);
            }
        }
        let mut l = inertia.h.clone();
        assert_eq!(cholesky(&mut l, n), Ok(()));
        // H depends on θ only: the same at every base attitude
        let k_id = kin(&model, &IDENTITY, &theta);
        let h_id = self::inertia(&model, &k_id).h;
        assert!(rel(&inertia.h, &h_id, 0.0) < 1e-13);
        h_identity.get_or_insert(h_id);
    }
    // update_coupling leaves H empty and the rest bit for bit
    let (rot, theta) = &configurations(&model, 2)[1];
    let k0 = kin(&model, rot, theta);
    let full = inertia(&model, &k0);
    let mut coupling = SpatialInertia::empty();
    coupling.update_coupling(&model, &k0);
    assert!(coupling.h.is_empty());
    assert_eq!((coupling.ib, &coupling.ibm, &coupling.spin), (full.ib, &full.ibm, &full.spin));
}

#[test]
fn the_generalized_jacobian_equals_finite_differences_along_a_zero_momentum_motion() {
    let model = seven();
    let n = model.n_joints();
    let mut rng = Rng(99);
    let h = 1e-5;
    for (rot, theta) in configurations(&model, 4) {
        let k0 = kin(&model, &rot, &theta);
        let inertia = inertia(&model, &k0);
        let mut jg = Vec::new();
        generalized_jacobian_into(&model, &k0, &inertia, &mut jg);
        let theta_dot = rng.vec(n, 0.5);
        let omega0 = inertia.base_rate(&theta_dot);
        // zero momentum: L = 0 with this base rate
        let l = inertia.angular_momentum(omega0, &theta_dot);
        assert!(l.iter().all(|x| x.abs() < 1e-13), "{l:?}");
        let at = |s: f64| {
            let r = mul(&exp_so3(omega0.map(|w| w * s)), &rot);
            kin(&model, &r, &add_scaled(&theta, &theta_dot, s))
        };
        let (kp, km) = (at(h), at(-h));
        let mut fd = Vec::new();
        for k in 0..2 {
            // inertial grasp point with the system CoM fixed
            let dp = sub(sub(kp.ee[k], kp.rho_c), sub(km.ee[k], km.rho_c));
            let dr = log_so3(&mul(&kp.ee_rot[k], &transpose(&km.ee_rot[k])));
            fd.extend(dp.iter().chain(&dr).map(|x| x / (2.0 * h)));
        }
        let twist: Vec<f64> =
            (0..12).map(|r| (0..n).map(|j| jg[r * n + j] * theta_dot[j]).sum()).collect();
        assert!(rel(&twist, &fd, 1e-3) < 1e-8, "J_g θ̇ off by {}", rel(&twist, &fd, 1e-3));
    }
}

#[test]
fn torques_of_newton_euler_equal_those_of_the_mass_matrix_route() {
    let model = seven();
    let n = model.n_joints();
    let mut rng = Rng(1234);
    for (rot, theta) in configurations(&model, 5) {
        let theta_dot = rng.vec(n, 0.6);
        let theta_ddot = rng.vec(n, 0.4);
        let ne = inverse_dynamics(&model, &rot, &theta, &theta_dot, &theta_ddot);
        let cr = inverse_dynamics_crba(&model, &rot, &theta, &theta_dot, &theta_ddot).unwrap();
        assert!(rel(&ne.tau, &cr.tau, 0.0) < 1e-12, "τ off by {}", rel(&ne.tau, &cr.tau, 0.0));
        assert!(rel(&ne.base_twist, &cr.base_twist, 0.0) < 1e-10);
        assert!(rel(&ne.base_accel, &cr.base_accel, 0.0) < 1e-9);
        // the twist carries no momentum, and the base wrench at a_b vanishes
        let k0 = kin(&model, &rot, &theta);
        let m = mass_matrix(&model, &rot, &theta);
        let u: Vec<f64> = ne.base_twist.iter().chain(&theta_dot).copied().collect();
        let size = 6 + n;
        let scale = (0..size).map(|c| (m[c] * u[c]).abs()).fold(0.0, f64::max);
        for r in 0..6 {
            let p: f64 = (0..size).map(|c| m[r * size + c] * u[c]).sum();
            assert!(p.abs() < 1e-12 * scale.max(1.0), "momentum {r}: {p}");
        }
        let (tau, wrench) =
            newton_euler(&model, &k0, &ne.base_twist, &ne.base_accel, &theta_dot, &theta_ddot);
        assert_eq!(tau, ne.tau);
        let big = ne.tau.iter().fold(1.0f64, |a, x| a.max(x.abs()));
        assert!(wrench.iter().all(|w| w.abs() < 1e-11 * big), "{wrench:?}");
        // the zero-momentum twist from the coupling matches
        let mut coupling = SpatialInertia::empty();
        coupling.update_coupling(&model, &k0);
        let z = zero_momentum_twist(&model, &k0, &coupling, &theta_dot);
        assert_eq!(z, ne.base_twist);
    }
}

#[test]
fn newton_euler_and_the_mass_matrix_agree_on_any_base_twist_and_acceleration() {
    let model = seven();
    let n = model.n_joints();
    let mut rng = Rng(555);
    for (rot, theta) in configurations(&model, 3) {
        let twist: [f64; 6] = std::array::from_fn(|_| 0.3 * rng.next());
        let accel: [f64; 6] = std::array::from_fn(|_| 0.3 * rng.next());
        let (theta_dot, theta_ddot) = (rng.vec(n, 0.6), rng.vec(n, 0.4));
        let k0 = kin(&model, &rot, &theta);
        let (tau, wrench) = newton_euler(&model, &k0, &twist, &accel, &theta_dot, &theta_ddot);
        let full = full_dynamics(&model, &rot, &theta, &twist, &theta_dot);
        let size = 6 + n;
        let a: Vec<f64> = accel.iter().chain(&theta_ddot).copied().collect();
        let expected: Vec<f64> = (0..size)
            .map(|r| {
                full.bias[r] + (0..size).map(|c| full.mass_matrix[r * size + c] * a[c]).sum::<f64>()
            })
            .collect();
        let mine: Vec<f64> = wrench.iter().chain(&tau).copied().collect();
        assert!(rel(&mine, &expected, 0.0) < 1e-10, "off by {}", rel(&mine, &expected, 0.0));
    }
}

/// A simulated state: base attitude, θ, base twist, θ̇.
type State = (Mat3, Vec<f64>, [f64; 6], Vec<f64>);

/// RK4 on the free-floating dynamics of the mass-matrix route, the base attitude integrated as
/// exp of the rotation increment.
fn simulate(
    model: &SpatialModel,
    rot: Mat3,
    theta: Vec<f64>,
    theta_dot: Vec<f64>,
    torque: impl Fn(f64) -> Vec<f64>,
    dt: f64,
    steps: usize,
) -> Vec<State> {
    let n = model.n_joints();
    let k0 = kin(model, &rot, &theta);
    let mut coupling = SpatialInertia::empty();
    coupling.update_coupling(model, &k0);
    let twist = zero_momentum_twist(model, &k0, &coupling, &theta_dot);
    // state: θ, u = [v_o, ω0, θ̇]; the attitude is advanced from its stage rates
    let deriv = |r: &Mat3, th: &[f64], u: &[f64], t: f64| -> Vec<f64> {
        let tw: [f64; 6] = std::array::from_fn(|i| u[i]);
        let (a, dd) = forward_dynamics(model, r, th, &tw, &u[6..], &torque(t)).unwrap();
        a.iter().chain(&dd).copied().collect()
    };
    let mut state = (rot, theta, twist, theta_dot);
    let mut out = vec![state.clone()];
    let mut t = 0.0;
    for _ in 0..steps {
        let (r, th, tw, td) = &state;
        let u0: Vec<f64> = tw.iter().chain(td).copied().collect();
        let stage = |c: f64, ku: &[f64], kq: &[f64]| {
            let r_s = mul(&exp_so3([kq[3], kq[4], kq[5]].map(|w| w * c * dt)), r);
            let th_s: Vec<f64> = (0..n).map(|j| th[j] + c * dt * kq[6 + j]).collect();
            let u_s: Vec<f64> = (0..6 + n).map(|i| u0[i] + c * dt * ku[i]).collect();
            (r_s, th_s, u_s)
        };
        let zero = vec![0.0; 6 + n];
        let (r1, th1, u1) = stage(0.0, &zero, &u0);
        let a1 = deriv(&r1, &th1, &u1, t);
        let (r2, th2, u2) = stage(0.5, &a1, &u1);
        let a2 = deriv(&r2, &th2, &u2, t + 0.5 * dt);
        let (r3, th3, u3) = stage(0.5, &a2, &u2);
        let a3 = deriv(&r3, &th3, &u3, t + 0.5 * dt);
        let (r4, th4, u4) = stage(1.0, &a3, &u3);
        let a4 = deriv(&r4, &th4, &u4, t + dt);
        let avg = |x: &[f64], y: &[f64], z: &[f64], w: &[f64]| -> Vec<f64> {
            (0..x.len()).map(|i| (x[i] + 2.0 * y[i] + 2.0 * z[i] + w[i]) / 6.0).collect()
        };
        let du = avg(&a1, &a2, &a3, &a4);
        let dq = avg(&u1, &u2, &u3, &u4);
        let r_new = mul(&exp_so3([dq[3], dq[4], dq[5]].map(|w| w * dt)), r);
        let th_new: Vec<f64> = (0..n).map(|j| th[j] + dt * dq[6 + j]).collect();
        let u_new: Vec<f64> = (0..6 + n).map(|i| u0[i] + dt * du[i]).collect();
        state = (r_new, th_new, std::array::from_fn(|i| u_new[i]), u_new[6..].to_vec());
        out.push(state.clone());
        t += dt;
    }
    out
}

/// The largest angular momentum about the CoM and linear momentum along a simulated motion of
/// 2 s at step `dt` driven by joint torques, relative to the angular momentum the arms' motion
/// alone carries at t = 0 (|Ĩ_bm θ̇|), and the largest base rate.
fn momentum_drift(model: &SpatialModel, dt: f64) -> (f64, f64, f64) {
    let n = model.n_joints();
    let mut rng = Rng(31);
    let theta = rng.vec(n, 1.5);
    let theta_dot = rng.vec(n, 0.4);
    let gains = rng.vec(n, 0.05);
    let torque = move |t: f64| gains.iter().map(|g| g * (0.7 * t).sin()).collect::<Vec<_>>();
    let k0 = kin(model, &IDENTITY, &theta);
    let arms_alone = inertia(model, &k0).angular_momentum([0.0; 3], &theta_dot);
    let scale = dot3(arms_alone, arms_alone).sqrt();
    let steps = (2.0 / dt).round() as usize;
    let rot = rpy_matrix([0.2, -0.4, 0.9]);
    let path = simulate(model, rot, theta, theta_dot, torque, dt, steps);
    let (mut max_l, mut max_p, mut max_w) = (0.0f64, 0.0f64, 0.0f64);
    for (r, th, tw, td) in &path {
        let k0 = kin(model, r, th);
        let inertia = inertia(model, &k0);
        let omega0 = [tw[3], tw[4], tw[5]];
        let l = inertia.angular_momentum(omega0, td);
        // the system CoM's velocity: v_o + ω0 × r_c + J_c θ̇
        let mut vc = [tw[0], tw[1], tw[2]];
        let wr = cross(omega0, k0.rho_c);
        for a in 0..3 {
            vc[a] += wr[a] + (0..n).map(|j| inertia.jc[j][a] * td[j]).sum::<f64>();
        }
        max_l = max_l.max(dot3(l, l).sqrt());
        max_p = max_p.max(dot3(vc, vc).sqrt() * model.total_mass());
        max_w = max_w.max(dot3(omega0, omega0).sqrt());
    }
    (max_l / scale, max_p / scale, max_w)
}

#[test]
fn momentum_stays_zero_along_a_simulated_free_motion() {
    // RK4 conserves the (nonlinear in the state) momentum to its truncation error, O(dt⁴)
    let model = seven();
    let (l1, p1, w1) = momentum_drift(&model, 0.02);
    let (l2, p2, w2) = momentum_drift(&model, 0.01);
    // the motion is real: the base turns
    assert!(w1 > 1e-3 && w2 > 1e-3, "base rate {w1}, {w2}");
    assert!(l2 < 1e-7 && p2 < 1e-7, "momentum {l2}, {p2}");
    assert!(l1 / l2 > 12.0, "angular momentum drift {l1} → {l2} is not O(dt⁴)");
    assert!(p1 / p2 > 12.0 || p2 < 1e-14, "linear momentum drift {p1} → {p2} is not O(dt⁴)");
}

#[test]
fn joint_power_equals_the_rate_of_kinetic_energy_with_zero_base_wrench() {
    let model = seven();
    let n = model.n_joints();
    let mut rng = Rng(8080);
    let (q0, amp, freq) = (rng.vec(n, 1.5), rng.vec(n, 0.6), rng.vec(n, 1.0));
    let motion = |t: f64| {
        let q: Vec<f64> = (0..n).map(|j| q0[j] + amp[j] * (freq[j] * t).sin()).collect();
        let v: Vec<f64> = (0..n).map(|j| amp[j] * freq[j] * (freq[j] * t).cos()).collect();
        let a: Vec<f64> =
            (0..n).map(|j| -amp[j] * freq[j] * freq[j] * (freq[j] * t).sin()).collect();
        (q, v, a)
    };
    // KE at zero momentum does not depend on the base attitude
    let ke = |t: f64| {
        let (q, v, _) = motion(t);
        let k0 = kin(&model, &IDENTITY, &q);
        let inertia = inertia(&model, &k0);
        inertia.kinetic_energy(inertia.base_rate(&v), &v)
    };
    let h = 1e-4;
    for t in [0.0, 0.4, 1.3, 2.7] {
        let (q, v, a) = motion(t);
        let id = inverse_dynamics(&model, &rpy_matrix([0.3, 0.1, -0.5]), &q, &v, &a);
        let power: f64 = id.tau.iter().zip(&v).map(|(x, y)| x * y).sum();
        let dke = (ke(t + h) - ke(t - h)) / (2.0 * h);
        let scale = id.tau.iter().zip(&v).map(|(x, y)| (x * y).abs()).sum::<f64>();
        assert!((power - dke).abs() < 1e-7 * scale, "t = {t}: {power} vs {dke}");
    }
}

#[test]
fn dual_numbers_carry_the_f64_values_and_the_directional_derivative() {
    let model = seven();
    let n = model.n_joints();
    let mut rng = Rng(2718);
    let (rot, theta) = configurations(&model, 3)[2].clone();
    let dir = rng.vec(n, 1.0);
    let th: Vec<Dual64> = theta.iter().zip(&dir).map(|(&q, &d)| Dual64::new(q, d)).collect();
    let kd = SpatialKinematics::new(&model, &rot, &th);
    let id = SpatialInertia::new(&model, &kd);
    let mut jg_d = Vec::new();
    generalized_jacobian_into(&model, &kd, &id, &mut jg_d);
    let quantities = |k: &SpatialKinematics<f64>, i: &SpatialInertia<f64>| {
        let mut jg = Vec::new();
        generalized_jacobian_into(&model, k, i, &mut jg);
        let mut v: Vec<f64> = i.ib.iter().flatten().copied().collect();
        v.extend(&i.ibm);
        v.extend(&i.h);
        v.extend(&jg);
        v.extend(k.ee.iter().flatten());
        v
    };
    let mut dual: Vec<Dual64> = id.ib.iter().flatten().copied().collect();
    dual.extend(&id.ibm);
    dual.extend(&id.h);
    dual.extend(&jg_d);
    dual.extend(kd.ee.iter().flatten());
    let k0 = kin(&model, &rot, &theta);
    let f64_values = quantities(&k0, &inertia(&model, &k0));
    let re: Vec<f64> = dual.iter().map(|x| x.re).collect();
    assert!(rel(&re, &f64_values, 0.0) < 1e-15, "real parts off by {}", rel(&re, &f64_values, 0.0));
    let h = 1e-6;
    let kp = kin(&model, &rot, &add_scaled(&theta, &dir, h));
    let km = kin(&model, &rot, &add_scaled(&theta, &dir, -h));
    let (vp, vm) = (quantities(&kp, &inertia(&model, &kp)), quantities(&km, &inertia(&model, &km)));
    let fd: Vec<f64> = vp.iter().zip(&vm).map(|(a, b)| (a - b) / (2.0 * h)).collect();
    let eps: Vec<f64> = dual.iter().map(|x| x.eps).collect();
    assert!(rel(&eps, &fd, 1e-3) < 1e-7, "dual parts off by {}", rel(&eps, &fd, 1e-3));
}

#[test]
fn second_order_duals_agree_with_first_order_ones() {
    // Dual2Sym over two directions d0, d1 in θ: value and gradient of H's entries and of the
    // kinetic energy equal the f64 value and the Dual64 directional derivatives
    type D2 = Dual2Sym<2, 3>;
    let model = seven();
    let n = model.n_joints();
    let mut rng = Rng(161);
    let (rot, theta) = configurations(&model, 2)[1].clone();
    let (d0, d1, rates) = (rng.vec(n, 1.0), rng.vec(n, 1.0), rng.vec(n, 0.5));
    let th: Vec<D2> = (0..n).map(|j| D2::new(theta[j], [d0[j], d1[j]], [0.0; 3])).collect();
    let k2 = SpatialKinematics::new(&model, &rot, &th);
    let i2 = SpatialInertia::new(&model, &k2);
    let v2: Vec<D2> = rates.iter().map(|&v| D2::from_re(v)).collect();
    let mut got: Vec<D2> = i2.h.clone();
    got.push(i2.joint_ke_from_rates(&model, &k2, &v2));
    got.push(i2.kinetic_energy(i2.base_rate(&v2), &v2));
    for (lane, d) in [&d0, &d1].into_iter().enumerate() {
        let th1: Vec<Dual64> = (0..n).map(|j| Dual64::new(theta[j], d[j])).collect();
        let k1 = SpatialKinematics::new(&model, &rot, &th1);
        let i1 = SpatialInertia::new(&model, &k1);
        let v1: Vec<Dual64> = rates.iter().map(|&v| Dual64::from(v)).collect();
        let mut want: Vec<Dual64> = i1.h.clone();
        want.push(i1.joint_ke_from_rates(&model, &k1, &v1));
        want.push(i1.kinetic_energy(i1.base_rate(&v1), &v1));
        let re2: Vec<f64> = got.iter().map(|x| x.re).collect();
        let re1: Vec<f64> = want.iter().map(|x| x.re).collect();
        assert!(rel(&re2, &re1, 0.0) < 1e-14);
        let g2: Vec<f64> = got.iter().map(|x| x.g[lane]).collect();
        let g1: Vec<f64> = want.iter().map(|x| x.eps).collect();
        assert!(rel(&g2, &g1, 0.0) < 1e-12, "lane {lane} off by {}", rel(&g2, &g1, 0.0));
    }
}

#[test]
fn the_paper_robot_as_urdf_reproduces_the_planar_model() {
    let scenario = rpl::scenario::load(Path::new("scenarios/paper.toml"), &[]).unwrap();
    let planar = scenario.robot.planar().unwrap();
    let spatial = paper_urdf();
    let n = planar.n_joints();
    assert_eq!(spatial.n_joints(), n);
    let mut rng = Rng(1001);
    for i in 0..6 {
        let phi0 = if i == 0 { 0.0 } else { rng.next() * 3.0 };
        let theta = if i == 0 { scenario.initial.joint_angles.clone() } else { rng.vec(n, 3.0) };
        let rot = rpy_matrix([0.0, 0.0, phi0]);
        let kp = Kinematics::<f64>::new(planar, phi0, &theta);
        let ip = Inertia::new(planar, &kp);
        let ks = kin(&spatial, &rot, &theta);
        let is = inertia(&spatial, &ks);

        // momentum: the z row of Ĩ_bm and Ĩ_b[z][z]; the x and y rows vanish
        assert!(rel(&is.ibm[2 * n..], &ip.ibm, 0.0) < 1e-12);
        assert!((is.ib[2][2] - ip.ib).abs() < 1e-12 * ip.ib);
        assert!(is.ibm[..2 * n].iter().all(|x| x.abs() < 1e-13 * ip.ib));
        assert!(rel(&is.h, &ip.h, 0.0) < 1e-12, "H off by {}", rel(&is.h, &ip.h, 0.0));

        // Jacobians: x, y rows of J_v and the z rows of J_ω; the z rows of J_v vanish
        let (mut jv, mut jw) = (Vec::new(), Vec::new());
        task_jacobians_into(&spatial, &ks, &is, &mut jv, &mut jw);
        let jg_planar = generalized_jacobian(planar, &kp, &ip);
        let mut jg = Vec::new();
        generalized_jacobian_into(&spatial, &ks, &is, &mut jg);
        for k in 0..2 {
            let planar_rows = |r: usize| &jg_planar[(3 * k + r) * n..(3 * k + r + 1) * n];
            let rows = |m: &[f64], r: usize| m[(3 * k + r) * n..(3 * k + r + 1) * n].to_vec();
            let g_rows = |r: usize| jg[(6 * k + r) * n..(6 * k + r + 1) * n].to_vec();
            // attitude-fixed: the planar J_g minus its base-rotation part, ẑ×s_e·spin
            let se = sub(ks.ee[k], ks.rho_c);
            for r in 0..2 {
                let sign = if r == 0 { -1.0 } else { 1.0 };
                let expected: Vec<f64> =
                    (0..n).map(|j| planar_rows(r)[j] + sign * se[1 - r] * ip.spin[j]).collect();
                assert!(rel(&rows(&jv, r), &expected, 1.0) < 1e-12);
                assert!(rel(&g_rows(r), planar_rows(r), 1.0) < 1e-12);
            }
            let jw_z = rows(&jw, 2);
            let a_e: Vec<f64> = (0..n).map(|j| planar_rows(2)[j] + ip.spin[j]).collect();
            assert!(rel(&jw_z, &a_e, 1.0) < 1e-12);
            assert!(rel(&g_rows(5), planar_rows(2), 1.0) < 1e-12);
            assert!(rows(&jv, 2).iter().all(|x| x.abs() < 1e-13));
            for r in [2, 3, 4] {
                assert!(g_rows(r).iter().all(|x| x.abs() < 1e-13), "J_g row {r}");
            }
        }

        // torques at the zero-momentum base rate
        let theta_dot = rng.vec(n, 0.1);
        let theta_ddot = rng.vec(n, 0.01);
        let omega0 = ip.base_rate(&theta_dot);
        let tp =
            rpl::model::inverse_dynamics(planar, phi0, &theta, omega0, &theta_dot, &theta_ddot);
        let ts = inverse_dynamics(&spatial, &rot, &theta, &theta_dot, &theta_ddot);
        assert!(rel(&ts.tau, &tp.tau, 0.0) < 1e-12, "τ off by {}", rel(&ts.tau, &tp.tau, 0.0));
        assert!((ts.base_twist[5] - omega0).abs() < 1e-12 * omega0.abs().max(1e-12));
        assert!((ts.base_accel[5] - tp.base_accel).abs() < 1e-12 * tp.base_accel.abs());
        assert!(ts.base_twist[3..5].iter().chain(&ts.base_accel[3..5]).all(|x| x.abs() < 1e-15));
    }
}

/// One configuration of tests/data/urdf/pinocchio_reference.txt: the robot, its tips, and the
/// values Pinocchio gives (scripts/pinocchio_model_check.py says which).
struct PinocchioCase {
    urdf: String,
    tips: Vec<String>,
    values: std::collections::HashMap<String, Vec<f64>>,
}

fn pinocchio_cases() -> Vec<PinocchioCase> {
    let text = std::fs::read_to_string("tests/data/urdf/pinocchio_reference.txt").unwrap();
    let mut cases: Vec<PinocchioCase> = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let mut words = line.split_whitespace();
        let key = words.next().unwrap();
        if key == "robot" {
            let urdf = words.next().unwrap().to_string();
            let tips = words.map(str::to_string).collect();
            cases.push(PinocchioCase { urdf, tips, values: Default::default() });
        } else {
            let values = words.map(|w| w.parse().unwrap()).collect();
            cases.last_mut().unwrap().values.insert(key.to_string(), values);
        }
    }
    cases
}

#[test]
fn com_h_the_centroidal_momentum_matrix_and_torques_equal_pinocchio() {
    let cases = pinocchio_cases();
    assert_eq!(cases.len(), 6);
    for case in &cases {
        let tips: Vec<&str> = case.tips.iter().map(String::as_str).collect();
        let robot = UrdfRobot::read(Path::new(&case.urdf), &tips).unwrap();
        let model = SpatialModel::new(&robot, &vec![[0.0; 3]; tips.len()]);
        let n = model.n_joints();
        let v = |key: &str| case.values[key].as_slice();
        let rpy = v("rpy");
        let k0 = kin(&model, &rpy_matrix([rpy[0], rpy[1], rpy[2]]), v("theta"));
        let inertia = inertia(&model, &k0);
        let what = format!("{} at rpy {rpy:?}", case.urdf);
        assert!(rel(&k0.rho_c, v("com"), 1.0) < 1e-14, "CoM of {what}");
        assert!(
            rel(&inertia.h, v("h"), 0.0) < 1e-13,
            "H of {what}: {}",
            rel(&inertia.h, v("h"), 0.0)
        );
        let ib: Vec<f64> = inertia.ib.iter().flatten().copied().collect();
        assert!(rel(&ib, v("ib"), 0.0) < 1e-13, "Ĩ_b of {what}");
        assert!(rel(&inertia.ibm, v("ibm"), 0.0) < 1e-13, "Ĩ_bm of {what}");
        let lin: Vec<f64> =
            (0..3 * n).map(|k| inertia.jc[k % n][k / n] * model.total_mass()).collect();
        assert!(rel(&lin, v("lin"), 0.0) < 1e-13, "M J_c of {what}");
        let id = inverse_dynamics(
            &model,
            &rpy_matrix([rpy[0], rpy[1], rpy[2]]),
            v("theta"),
            v("theta_dot"),
            v("theta_ddot"),
        );
        assert!(
            rel(&id.tau, v("tau"), 0.0) < 1e-12,
            "τ of {what}: {}",
            rel(&id.tau, v("tau"), 0.0)
        );
    }
}

/// Nanoseconds per update on two 7-DOF arms (`cargo test --release --test spatial_model --
/// --ignored --nocapture`).
#[test]
#[ignore]
fn timing_of_the_updates_on_two_seven_dof_arms() {
    use std::time::Instant;
    let model = seven();
    let n = model.n_joints();
    let mut rng = Rng(3);
    let thetas: Vec<Vec<f64>> = (0..64).map(|_| rng.vec(n, 2.0)).collect();
    let rot = rpy_matrix([0.1, 0.2, 0.3]);
    let mut k = SpatialKinematics::empty();
    let mut i = SpatialInertia::empty();
    let mut jg = Vec::new();
    // the fastest of 20 batches: the least disturbed by other load on the machine
    // (under callgrind, the difference of two counts of one kernel, SPATIAL_TIMING_ONLY=label,
    // at two SPATIAL_TIMING_REPS, gives its instructions per call)
    let reps = std::env::var("SPATIAL_TIMING_REPS").ok().and_then(|r| r.parse().ok());
    let reps: usize = reps.unwrap_or(2_000);
    let only = std::env::var("SPATIAL_TIMING_ONLY").ok();
    let time = |label: &str, f: &mut dyn FnMut(&[f64])| {
        if only.as_deref().is_some_and(|o| o != label) {
            return;
        }
        let mut best = f64::INFINITY;
        for _ in 0..20 {
            let start = Instant::now();
            for r in 0..reps {
                f(&thetas[r % thetas.len()]);
            }
            best = best.min(start.elapsed().as_nanos() as f64 / reps as f64);
        }
        println!("{label}: {best:.0} ns");
    };
    time("kinematics f64", &mut |th| k.update(&model, &rot, th));
    time("kinematics + coupling f64", &mut |th| {
        k.update(&model, &rot, th);
        i.update_coupling(&model, &k);
    });
    time("kinematics + inertia (H) f64", &mut |th| {
        k.update(&model, &rot, th);
        i.update(&model, &k);
    });
    time("kinematics + coupling + J_g f64", &mut |th| {
        k.update(&model, &rot, th);
        i.update_coupling(&model, &k);
        generalized_jacobian_into(&model, &k, &i, &mut jg);
    });
    let mut kd = SpatialKinematics::<Dual64>::empty();
    let mut id = SpatialInertia::<Dual64>::empty();
    time("kinematics + inertia (H) Dual64", &mut |th| {
        let t: Vec<Dual64> = th.iter().map(|&q| Dual64::new(q, 1.0)).collect();
        kd.update(&model, &rot, &t);
        id.update(&model, &kd);
    });
    let v = rng.vec(n, 0.5);
    let a = rng.vec(n, 0.5);
    time("inverse dynamics (Newton-Euler)", &mut |th| {
        std::hint::black_box(inverse_dynamics(&model, &rot, th, &v, &a));
    });
    // for scale: the planar model on the paper robot (6 joints)
    let scenario = rpl::scenario::load(Path::new("scenarios/paper.toml"), &[]).unwrap();
    let planar = scenario.robot.planar().unwrap();
    let mut kp = Kinematics::<f64>::empty();
    let mut ip = Inertia::<f64>::empty();
    time("planar paper kinematics + inertia (H) f64", &mut |th| {
        kp.update(planar, 0.1, &th[..6]);
        ip.update(planar, &kp);
    });
    std::hint::black_box((&k, &i, &jg, &kd, &id, &kp, &ip));
}

/// `RobotModel::update_law` of the spatial robot: C, the grasp points, the CoM and the link
/// velocities' kinetic energy equal the full update's, and its attitude-fixed angular rows (the
/// joint axes) equal J_g's angular rows on every rate with Ĩ_bm θ̇ = 0 (to 1e-14), and not off
/// it (the base's counter-rotation Ĩ_b⁻¹Ĩ_bm θ̇ they leave out).
#[test]
fn the_law_update_equals_the_full_one_on_reactionless_rates() {
    use rpl::model::RobotModel;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/spatial_dual_arm.toml");
    let sc = rpl::scenario::load(&path, &[]).expect("scenario");
    let (robot, attitude) = (&sc.robot, &sc.initial.attitude);
    let n = robot.n_joints();
    let mut rng = Rng(0x05ee_d1a3);
    for _ in 0..5 {
        let theta: Vec<f64> =
            sc.initial.joint_angles.iter().map(|a| a + 0.4 * rng.next()).collect();
        let (mut full, mut law) = (robot.empty_data::<f64>(), robot.empty_data::<f64>());
        robot.update(&mut full, attitude, &theta, false);
        let mut hands = Vec::new();
        robot.update_law(&mut law, attitude, &theta, &mut hands);
        assert_eq!(hands.len(), 6 * n);
        let (mut c_full, mut c_law) = (vec![0.0; 9 * n], vec![0.0; 9 * n]);
        robot.constraint_into(&full, &mut c_full);
        robot.constraint_into(&law, &mut c_law);
        assert_eq!(c_full, c_law);
        for k in 0..2 {
            assert_eq!(robot.grasp_point(&full, k), robot.grasp_point(&law, k));
        }
        assert_eq!(robot.system_com(&full), robot.system_com(&law));
        // a rate with Ĩ_bm θ̇ = 0: a random one less its part in the row space of Ĩ_bm
        let ibm = &c_full[6 * n..];
        let mut rate: Vec<f64> = (0..n).map(|_| rng.next()).collect();
        let gram: Vec<f64> = (0..9)
            .map(|e| (0..n).map(|i| ibm[(e / 3) * n + i] * ibm[(e % 3) * n + i]).sum())
            .collect();
        let proj: Vec<f64> =
            (0..3).map(|r| (0..n).map(|i| ibm[r * n + i] * rate[i]).sum()).collect();
        let mut l = gram.clone();
        cholesky(&mut l, 3).expect("Ĩ_bm has full row rank");
        let mut y = proj.clone();
        rpl::linalg::cholesky_solve(&l, 3, &mut y);
        for (i, r) in rate.iter_mut().enumerate() {
            *r -= (0..3).map(|a| ibm[a * n + i] * y[a]).sum::<f64>();
        }
        let free: Vec<f64> = (0..n).map(|_| rng.next()).collect();
        assert_eq!(robot.joint_ke_from_rates(&full, &rate), robot.joint_ke_from_rates(&law, &rate));
        let jg = robot.generalized_jacobian(&full);
        for arm in 0..2 {
            for axis in 0..3 {
                let own = &hands[(3 * arm + axis) * n..][..n];
                let g = &jg[(6 * arm + 3 + axis) * n..][..n];
                let on = |v: &[f64]| -> (f64, f64) {
                    let a: f64 = own.iter().zip(v).map(|(x, y)| x * y).sum();
                    let b: f64 = g.iter().zip(v).map(|(x, y)| x * y).sum();
                    (a, b)
                };
                let (a, b) = on(&rate);
                assert!((a - b).abs() <= 1e-14, "arm {arm} axis {axis}: {a} vs {b}");
                let (a, b) = on(&free);
                assert!(
                    (a - b).abs() > 1e-6,
                    "arm {arm} axis {axis}: {a} vs {b} off the constraint"
                );
            }
        }
    }
}
