//! Tests of the verification simulator (`rpl simulate`) without the planner: physics identities
//! of the dynamics, the integrator's tableau, and simulations of plans built here by an
//! inverse-dynamics route (prescribed joint motions, and reactionless motions of the paper robot).

mod common;

use std::f64::consts::PI;
use std::time::Instant;

use rpl::model::{Arm, Attitude, Base, Link, Model};
use rpl::scenario::{Initial, Scenario};
use rpl::simulate::dynamics::{
    self, cholesky, inverse_dynamics_zero_momentum, mass_matrix, mass_matrix_rnea, rnea,
};
use rpl::simulate::integrator::{Dop853, Dop853Settings, tableau};
use rpl::simulate::kinematics::{Frames, n_coords, point_jacobian};
use rpl::simulate::verify::Figures;
use rpl::simulate::{SimulationSettings, integrate, simulate, simulate_scaled};
use rpl::trajectory::{Sample, SampleParts, Trajectory};

// ---------------------------------------------------------------- fixtures

fn link(mass: f64) -> Link {
    Link { mass, length: 1.0, inertia: 1.05, com: 0.5 }
}

/// The paper's robot (docs/model.md §8), with an optional change to one link mass.
fn paper_model_with(mass_change: Option<(usize, usize, f64)>) -> Model {
    let mut arms = vec![
        Arm {
            name: "arm1".into(),
            mount: [0.5, 0.5],
            mount_angle: 0.0,
            links: vec![link(10.0), link(10.0), link(10.0)],
        },
        Arm {
            name: "arm2".into(),
            mount: [0.5, -0.5],
            mount_angle: 0.0,
            links: vec![link(10.0), link(10.0), link(10.0)],
        },
    ];
    if let Some((k, j, m)) = mass_change {
        arms[k].links[j].mass = m;
    }
    Model::new(Base { mass: 500.0, inertia: 83.61 }, arms)
}

fn paper_model() -> Model {
    paper_model_with(None)
}

fn paper_angles() -> Vec<f64> {
    [80.0, -30.0, -30.0, -100.0, 60.0, 100.0].iter().map(|d: &f64| d.to_radians()).collect()
}

/// An unusual robot: 3 arms, unequal links, CoM off centre, mount angles, base rotated.
fn odd_model() -> Model {
    let l = |mass, length, inertia, com| Link { mass, length, inertia, com };
    Model::new(
        Base { mass: 120.0, inertia: 30.0 },
        vec![
            Arm {
                name: "a".into(),
                mount: [0.4, 0.3],
                mount_angle: 0.3,
                links: vec![l(5.0, 0.8, 0.4, 0.3), l(3.0, 1.2, 0.5, 0.7), l(2.0, 0.5, 0.1, 0.25)],
            },
            Arm {
                name: "b".into(),
                mount: [-0.5, 0.1],
                mount_angle: 2.5,
                links: vec![l(4.0, 1.0, 0.3, 0.5), l(4.0, 0.9, 0.3, 0.2), l(1.0, 0.4, 0.05, 0.4)],
            },
            Arm {
                name: "c".into(),
                mount: [0.0, -0.6],
                mount_angle: -1.2,
                links: vec![
                    l(6.0, 0.7, 0.2, 0.35),
                    l(2.0, 0.6, 0.1, 0.0),
                    l(2.0, 0.6, 0.1, 0.6),
                    l(1.0, 0.3, 0.02, 0.15),
                ],
            },
        ],
    )
}

fn scenario(model: Model, initial: Initial, grapple: Vec<[f64; 2]>) -> Scenario {
    common::scenario_for(model, initial, grapple, [2.0, 1.0], 0.0)
}

/// A small deterministic pseudo-random generator (xorshift), values in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn sample(t: f64, q: Vec<f64>, dq: Vec<f64>, ddq: Vec<f64>, tau: Vec<f64>, a: usize) -> Sample {
    Sample::from(SampleParts {
        t,
        q,
        dq,
        ddq,
        tau,
        zeta: vec![0.0; a],
        base: vec![0.0; 6],
        ee: vec![vec![0.0; 6]; a],
        ke: 0.0,
        power: 0.0,
        energy: 0.0,
    })
}

// ---------------------------------------------------------------- integrator

#[test]
fn dop853_tableau_meets_order_conditions() {
    let (c, a, b) = tableau();
    for i in 0..12 {
        let row: f64 = a[i].iter().sum();
        assert!((row - c[i]).abs() < 1e-14, "row {i}: Σa = {row}, c = {}", c[i]);
    }
    // bushy-tree conditions Σ b_i c_i^k = 1/(k+1), k = 0..7
    for k in 0..8 {
        let s: f64 = (0..12).map(|i| b[i] * c[i].powi(k)).sum();
        assert!((s - 1.0 / (k as f64 + 1.0)).abs() < 1e-13, "k = {k}: {s}");
    }
    // a tall-tree condition of order 8: Σ b_i a_ij c_j^6 = 1/56
    let s: f64 = (0..12).map(|i| b[i] * (0..12).map(|j| a[i][j] * c[j].powi(6)).sum::<f64>()).sum();
    assert!((s - 1.0 / 56.0).abs() < 1e-13, "{s}");
}

#[test]
fn dop853_integrates_an_oscillator_to_round_off() {
    // y'' = −y over 20 periods, pieces of 0.01 s like a 100 Hz plan
    let mut f = |_t: f64, y: &[f64], dy: &mut [f64]| -> rpl::Result<()> {
        dy[0] = y[1];
        dy[1] = -y[0];
        Ok(())
    };
    let mut st = Dop853::new(2, Dop853Settings::default());
    let mut y = [1.0, 0.0];
    let t_end = 40.0 * PI;
    let n = 12_567;
    for i in 0..n {
        let (t0, t1) = (t_end * i as f64 / n as f64, t_end * (i + 1) as f64 / n as f64);
        st.integrate(&mut f, t0, t1, &mut y).expect("integrates");
    }
    assert!((y[0] - 1.0).abs() < 1e-11 && y[1].abs() < 1e-11, "{y:?}");
    assert_eq!(st.stats.accepted + st.stats.rejected, n + st.stats.rejected);
}

// ---------------------------------------------------------------- dynamics identities

fn random_state(model: &Model, rng: &mut Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let nc = n_coords(model);
    let q: Vec<f64> = (0..nc).map(|_| 2.0 * rng.next()).collect();
    let v: Vec<f64> = (0..nc).map(|_| rng.next()).collect();
    let a: Vec<f64> = (0..nc).map(|_| rng.next()).collect();
    (q, v, a)
}

#[test]
fn mass_matrix_from_rnea_equals_analytic_and_is_spd() {
    for model in [paper_model(), odd_model()] {
        let nc = n_coords(&model);
        let mut rng = Rng(0x9e3779b97f4a7c15);
        for _ in 0..20 {
            let (q, _, _) = random_state(&model, &mut rng);
            let m = mass_matrix(&model, &q);
            let mr = mass_matrix_rnea(&model, &q);
            let scale = m.iter().fold(0.0f64, |s, x| s.max(x.abs()));
            assert!(
                max_abs_diff(&m, &mr) < 1e-12 * scale,
                "RNEA columns differ: {}",
                max_abs_diff(&m, &mr)
            );
            for r in 0..nc {
                for c in 0..nc {
                    assert!((m[r * nc + c] - m[c * nc + r]).abs() <= 1e-14 * scale);
                }
            }
            let mut l = m.clone();
            cholesky(&mut l, nc).expect("positive definite");
            // and the totals: M_xx = M_yy = total mass
            assert!(
                (m[0] - model.total_mass()).abs() < 1e-12
                    && (m[nc + 1] - model.total_mass()).abs() < 1e-12
            );
        }
    }
}

#[test]
fn jacobians_match_finite_differences() {
    let model = odd_model();
    let nc = n_coords(&model);
    let mut rng = Rng(12345);
    let (q, _, _) = random_state(&model, &mut rng);
    let fr = Frames::new(&model, &q);
    let mut jac = vec![0.0; 3 * nc];
    let eps = 1e-6;
    for k in 0..model.n_arms() {
        let nk = model.arms[k].links.len();
        point_jacobian(&model, &fr, Some((k, nk - 1)), fr.tip[k], &mut jac);
        for c in 0..nc {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[c] += eps;
            qm[c] -= eps;
            let (fp, fm) = (Frames::new(&model, &qp), Frames::new(&model, &qm));
            let dx = (fp.tip[k][0] - fm.tip[k][0]) / (2.0 * eps);
            let dy = (fp.tip[k][1] - fm.tip[k][1]) / (2.0 * eps);
            let dw = (fp.tip_angle[k] - fm.tip_angle[k]) / (2.0 * eps);
            assert!(
                (dx - jac[c]).abs() < 1e-8
                    && (dy - jac[nc + c]).abs() < 1e-8
                    && (dw - jac[2 * nc + c]).abs() < 1e-8
            );
        }
    }
}

#[test]
fn rnea_bias_matches_the_lagrangian_christoffel_form() {
    // b_i = Σ_jk (∂M_ij/∂q_k − ½ ∂M_jk/∂q_i) v_j v_k, with ∂M by central differences
    let model = odd_model();
    let nc = n_coords(&model);
    let mut rng = Rng(777);
    for _ in 0..5 {
        let (q, v, _) = random_state(&model, &mut rng);
        let eps = 1e-5;
        let dm: Vec<Vec<f64>> = (0..nc)
            .map(|k| {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[k] += eps;
                qm[k] -= eps;
                let (mp, mm) = (mass_matrix(&model, &qp), mass_matrix(&model, &qm));
                mp.iter().zip(&mm).map(|(a, b)| (a - b) / (2.0 * eps)).collect()
            })
            .collect();
        let mut lag = vec![0.0; nc];
        for (i, li) in lag.iter_mut().enumerate() {
            for j in 0..nc {
                for k in 0..nc {
                    *li += (dm[k][i * nc + j] - 0.5 * dm[i][j * nc + k]) * v[j] * v[k];
                }
            }
        }
        let mut b = vec![0.0; nc];
        dynamics::bias(&model, &q, &v, &mut b);
        let scale = b.iter().fold(1.0f64, |s, x| s.max(x.abs()));
        assert!(max_abs_diff(&b, &lag) < 1e-7 * scale, "bias {b:?} vs Lagrangian {lag:?}");
        // and RNEA is affine in a: Q(a) = M a + b
        let (_, _, a) = random_state(&model, &mut rng);
        let m = mass_matrix(&model, &q);
        let mut qf = vec![0.0; nc];
        rnea(&model, &q, &v, &a, &mut qf);
        for i in 0..nc {
            let ma: f64 = (0..nc).map(|j| m[i * nc + j] * a[j]).sum();
            assert!((qf[i] - ma - b[i]).abs() < 1e-11 * scale.max(1.0) * 10.0);
        }
    }
}

// ---------------------------------------------------------------- simulations of simple inputs

fn paper_initial() -> Initial {
    Initial {
        base_position: [0.0; 3],
        attitude: Attitude::Angle(0.0),
        joint_angles: paper_angles(),
    }
}

#[test]
fn zero_torques_nothing_moves() {
    let model = paper_model();
    let init = Initial {
        base_position: [0.3, -0.2, 0.0],
        attitude: Attitude::Angle(0.4),
        joint_angles: paper_angles(),
    };
    let times: Vec<f64> = (0..=300).map(|i| i as f64 * 0.01).collect();
    let zero = |_t: f64, out: &mut [f64]| out.fill(0.0);
    let sim =
        integrate(&model, &init, &times, &zero, &Dop853Settings::default()).expect("simulates");
    for s in &sim.samples {
        assert_eq!(s.q, init.joint_angles);
        assert!(s.dq.iter().all(|&x| x == 0.0));
        assert_eq!(&s.base[..3], &[0.3, -0.2, 0.4]);
        assert!(s.base[3..].iter().all(|&x| x == 0.0));
        assert_eq!((s.ke, s.work, s.angular_momentum), (0.0, 0.0, [0.0; 3]));
    }
}

#[test]
fn random_smooth_torques_conserve_momentum_and_energy() {
    for model in [paper_model(), odd_model()] {
        let n = model.n_joints();
        let mut rng = Rng(4242);
        let coef: Vec<[f64; 4]> =
            (0..n).map(|_| [rng.next(), rng.next(), rng.next(), rng.next()]).collect();
        let torque = move |t: f64, out: &mut [f64]| {
            for (o, c) in out.iter_mut().zip(&coef) {
                *o = 0.5
                    * (c[0] * (0.7 * t + c[1]).sin() + c[2] * (1.9 * t + c[3]).cos()
                        - c[2] * c[3].cos());
            }
        };
        let init = Initial {
            base_position: [0.1, 0.2, 0.0],
            attitude: Attitude::Angle(-0.3),
            joint_angles: (0..n).map(|_| rng.next()).collect(),
        };
        let times: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.01).collect();
        let sim = integrate(&model, &init, &times, &torque, &Dop853Settings::default())
            .expect("simulates");
        let ke_peak = sim.samples.iter().fold(0.0f64, |m, s| m.max(s.ke));
        let mut max_rate = 0.0f64;
        for s in &sim.samples {
            assert!(
                s.angular_momentum[2].abs() < 1e-12 * ke_peak.max(1.0),
                "L = {}",
                s.angular_momentum[2]
            );
            assert!(s.linear_momentum[0].hypot(s.linear_momentum[1]) < 1e-12 * ke_peak.max(1.0));
            assert!((s.work - s.ke).abs() < 1e-10 * ke_peak, "W = {} KE = {}", s.work, s.ke);
            max_rate = max_rate.max(s.base[5].abs());
        }
        assert!(
            ke_peak > 1e-2 && max_rate > 1e-4,
            "the test must move the robot: KE {ke_peak}, ω0 {max_rate}"
        );
        // the system CoM stays put
        let c0 = dynamics::momentum(
            &model,
            &[0.1, 0.2, -0.3].iter().copied().chain(init.joint_angles.clone()).collect::<Vec<_>>(),
            &vec![0.0; n_coords(&model)],
        )
        .com;
        let last = sim.samples.last().expect("samples");
        let q: Vec<f64> = last.base[..3].iter().copied().chain(last.q.clone()).collect();
        let c1 = dynamics::momentum(&model, &q, &vec![0.0; n_coords(&model)]).com;
        assert!((c0[0] - c1[0]).abs() < 1e-12 && (c0[1] - c1[1]).abs() < 1e-12, "{c0:?} {c1:?}");
    }
}

// ---------------------------------------------------------------- prescribed joint motion

/// θ(t) = θ0 + Δ·s(t/T), s the quintic smoothstep (rest to rest).
fn quintic(theta0: &[f64], delta: &[f64], t_end: f64, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let x = (t / t_end).clamp(0.0, 1.0);
    let s = x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
    let ds = 30.0 * x * x * (1.0 - x) * (1.0 - x) / t_end;
    let dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (t_end * t_end);
    let f = |k: f64| -> Vec<f64> { delta.iter().map(|d| d * k).collect() };
    (theta0.iter().zip(f(s)).map(|(a, b)| a + b).collect(), f(ds), f(dds))
}

#[test]
fn prescribed_motion_is_reproduced_and_wrong_torques_deviate() {
    let model = paper_model();
    let init = paper_initial();
    let delta = [0.4, -0.3, 0.35, -0.45, 0.3, 0.25];
    let t_end = 30.0;
    let th0 = init.joint_angles.clone();
    let tau_at = |t: f64| -> Vec<f64> {
        let (q, dq, ddq) = quintic(&th0, &delta, t_end, t);
        inverse_dynamics_zero_momentum(&model, &q, &dq, &ddq).expect("inverse dynamics")
    };
    let deviation = |sim: &rpl::simulate::Simulation| {
        sim.samples
            .iter()
            .map(|s| max_abs_diff(&s.q, &quintic(&th0, &delta, t_end, s.t).0))
            .fold(0.0, f64::max)
    };
    let settings = Dop853Settings::default();
    // exact torques as a continuous function
    let times: Vec<f64> = (0..=3000).map(|i| i as f64 * 0.01).collect();
    let exact = |t: f64, out: &mut [f64]| out.copy_from_slice(&tau_at(t));
    let sim = integrate(&model, &init, &times, &exact, &settings).expect("simulates");
    let dev_exact = deviation(&sim);
    // the prescribed motion is not reactionless: the base turns
    let turn = sim.samples.iter().fold(0.0f64, |m, s| m.max(s.base[2].abs()));
    // sampled torques, linear between samples, at 100 Hz and 1 kHz; and ×1.01
    let sampled = |hz: usize, scale: f64| {
        let ts: Vec<f64> = (0..=30 * hz).map(|i| i as f64 / hz as f64).collect();
        let taus: Vec<Vec<f64>> = ts.iter().map(|&t| tau_at(t)).collect();
        let src = move |t: f64, out: &mut [f64]| {
            let i = ((t * hz as f64).floor() as usize).min(ts.len() - 2);
            let w = (t * hz as f64 - i as f64).clamp(0.0, 1.0);
            for (j, o) in out.iter_mut().enumerate() {
                *o = scale * (taus[i][j] + w * (taus[i + 1][j] - taus[i][j]));
            }
        };
        deviation(&integrate(&model, &init, &times, &src, &settings).expect("simulates"))
    };
    let (d100, d1k, wrong) = (sampled(100, 1.0), sampled(1000, 1.0), sampled(100, 1.01));
    println!(
        "prescribed motion: base turn {turn:.3e} rad; joint deviation exact {dev_exact:.3e}, 100 Hz {d100:.3e}, 1 kHz {d1k:.3e}, ×1.01 {wrong:.3e}"
    );
    assert!(turn > 1e-3);
    assert!(dev_exact < 1e-10, "{dev_exact:e}");
    assert!(d100 < 1e-5 && d1k < d100 / 50.0, "h² convergence: {d100:e} {d1k:e}");
    assert!(wrong > 1e-3, "{wrong:e}");
}

// ---------------------------------------------------------------- reactionless plans

/// Ĩ_b and Ĩ_bm (docs/model.md §2) from the full mass matrix with p = 0 eliminated.
fn reduced_inertia(model: &Model, theta: &[f64]) -> (f64, Vec<f64>) {
    let nc = n_coords(model);
    let mut q = vec![0.0; nc];
    q[3..].copy_from_slice(theta);
    let m = mass_matrix(model, &q);
    let mt = model.total_mass();
    let ib = m[2 * nc + 2] - (m[2] * m[2] + m[nc + 2] * m[nc + 2]) / mt;
    let ibm = (3..nc).map(|j| m[2 * nc + j] - (m[2] * m[j] + m[nc + 2] * m[nc + j]) / mt).collect();
    (ib, ibm)
}

/// θ̇ = N(θ)·u(t): u projected onto the null space of Ĩ_bm (reactionless).
fn reactionless_rate(model: &Model, theta: &[f64], u: &[f64]) -> Vec<f64> {
    let (_, a) = reduced_inertia(model, theta);
    let aa: f64 = a.iter().map(|x| x * x).sum();
    let au: f64 = a.iter().zip(u).map(|(x, y)| x * y).sum();
    u.iter().zip(&a).map(|(ui, ai)| ui - ai * au / aa).collect()
}

/// A reactionless rest-to-rest plan of `model` from `theta0`: θ̇ = N(θ)·u0·sin²(πt/T), integrated
/// with DOP853 at 1e-13; θ̈ = d/dt of that with a central difference of N along θ̇; torques from
/// the free-floating inverse dynamics. Returns the plan and the end-effector positions at T.
fn reactionless_plan(
    model: &Model,
    init: &Initial,
    u0: &[f64],
    t_end: f64,
    hz: usize,
) -> (Trajectory, Vec<[f64; 2]>) {
    let n = model.n_joints();
    let a = model.n_arms();
    let u = |t: f64| -> (Vec<f64>, Vec<f64>) {
        let s = (PI * t / t_end).sin();
        let ds = PI / t_end * (2.0 * PI * t / t_end).sin();
        (u0.iter().map(|x| x * s * s).collect(), u0.iter().map(|x| x * ds).collect())
    };
    let mut f = |t: f64, y: &[f64], dy: &mut [f64]| -> rpl::Result<()> {
        dy.copy_from_slice(&reactionless_rate(model, y, &u(t).0));
        Ok(())
    };
    let mut stepper =
        Dop853::new(n, Dop853Settings { rtol: 1e-13, atol: 1e-15, ..Default::default() });
    let mut theta = init.joint_angles.clone();
    let count = (t_end * hz as f64).round() as usize;
    let mut samples = Vec::with_capacity(count + 1);
    for i in 0..=count {
        let t = t_end * i as f64 / count as f64;
        if i > 0 {
            stepper
                .integrate(&mut f, t_end * (i - 1) as f64 / count as f64, t, &mut theta)
                .expect("integrates");
        }
        let (ut, dut) = u(t);
        let dq = reactionless_rate(model, &theta, &ut);
        // θ̈ = (∂N/∂θ·θ̇)·u + N·u̇
        let eps = 1e-5;
        let shifted = |sign: f64| -> Vec<f64> {
            let th: Vec<f64> = theta.iter().zip(&dq).map(|(x, d)| x + sign * eps * d).collect();
            reactionless_rate(model, &th, &ut)
        };
        let (p, m) = (shifted(1.0), shifted(-1.0));
        let ndu = reactionless_rate(model, &theta, &dut);
        let ddq: Vec<f64> = (0..n).map(|j| (p[j] - m[j]) / (2.0 * eps) + ndu[j]).collect();
        let tau =
            inverse_dynamics_zero_momentum(model, &theta, &dq, &ddq).expect("inverse dynamics");
        samples.push(sample(t, theta.clone(), dq, ddq, tau, a));
    }
    // end-effectors at T: attitude unchanged, base placed so that the system CoM stays put
    let nc = n_coords(model);
    let mut q0 = vec![init.base_position[0], init.base_position[1], init.attitude.angle()];
    q0.extend(&init.joint_angles);
    let c0 = dynamics::momentum(model, &q0, &vec![0.0; nc]).com;
    let mut q1 = vec![0.0, 0.0, init.attitude.angle()];
    q1.extend(&theta);
    let c1 = dynamics::momentum(model, &q1, &vec![0.0; nc]).com;
    q1[0] = c0[0] - c1[0];
    q1[1] = c0[1] - c1[1];
    let fr = Frames::new(model, &q1);
    (Trajectory { n_joints: n, n_arms: a, space: Default::default(), samples }, fr.tip.clone())
}

const U0: [f64; 6] = [0.05, -0.04, 0.06, -0.05, 0.04, 0.05];

fn show(label: &str, f: &Figures) {
    println!(
        "{label}: drift {:.2e} rate {:.2e} L {:.2e} p {:.2e} energy {:.2e} capture {:.2e} joints {:.2e}",
        f.attitude_drift,
        f.max_base_rate,
        f.angular_momentum_drift,
        f.linear_momentum_drift,
        f.energy_balance_err,
        f.capture_pos_err,
        f.max_joint_deviation
    );
}

#[test]
fn reactionless_plans_pass_and_wrong_plans_fail() {
    let settings = SimulationSettings::default();
    let init = paper_initial();
    for hz in [100, 1000] {
        let model = paper_model();
        let start = Instant::now();
        let (plan, tips) = reactionless_plan(&model, &init, &U0, 30.0, hz);
        let built = start.elapsed().as_secs_f64();
        let sc = scenario(model, init.clone(), tips);
        let start = Instant::now();
        let report = simulate(&sc, &plan, &settings).expect("simulates");
        let secs = start.elapsed().as_secs_f64();
        let st = report.simulation.stats;
        println!(
            "{hz} Hz: plan built in {built:.3} s, simulated in {secs:.3} s ({} steps, {} rejected, {} evaluations)",
            st.accepted, st.rejected, st.evaluations
        );
        show(&format!("{hz} Hz correct"), &report.figures);
        show(&format!("{hz} Hz tolerance"), &report.tolerances);
        assert!(report.passed, "{}", report.failure_message());
        assert!(report.to_result().is_ok());
        let ke_peak = report.simulation.samples.iter().fold(0.0f64, |m, s| m.max(s.ke));
        assert!(ke_peak > 1e-3, "the plan must move the arms: KE {ke_peak}");

        // torques × 1.01
        let wrong = simulate_scaled(&sc, &plan, 1.01, &settings).expect("simulates");
        show(&format!("{hz} Hz torques ×1.01"), &wrong.figures);
        assert!(!wrong.passed);
        let msg = wrong.failure_message();
        assert!(msg.contains("max_joint_deviation") && msg.contains("capture_pos_err"), "{msg}");
        match wrong.to_result() {
            Err(rpl::Error::Failed { status, message }) => {
                assert_eq!(status, "verification_failed");
                assert!(message.contains("exceeds its tolerance"), "{message}");
            }
            other => panic!("expected verification_failed, got {other:?}"),
        }
        // the distal link of arm 1 made 1 % heavier after planning
        let mut sc_mass = sc.clone();
        sc_mass.robot = rpl::model::Robot::Planar(paper_model_with(Some((0, 2, 10.1))));
        let heavy = simulate(&sc_mass, &plan, &settings).expect("simulates");
        show(&format!("{hz} Hz link mass +1 %"), &heavy.figures);
        assert!(!heavy.passed);
        let msg = heavy.failure_message();
        assert!(msg.contains("max_base_rate") && msg.contains("attitude_drift"), "{msg}");
        // momentum and energy figures stay at round-off even for wrong plans
        for r in [&wrong, &heavy] {
            assert!(
                r.figures.angular_momentum_drift < 1e-10 && r.figures.energy_balance_err < 1e-8
            );
        }
    }
}

#[test]
fn a_plan_that_does_not_fit_the_robot_is_bad_input() {
    let model = paper_model();
    let sc = scenario(model, paper_initial(), vec![[2.0, 1.5], [2.0, 0.5]]);
    let plan = Trajectory {
        n_joints: 5,
        n_arms: 2,
        space: Default::default(),
        samples: (0..3)
            .map(|i| sample(i as f64, vec![0.0; 5], vec![0.0; 5], vec![0.0; 5], vec![0.0; 5], 2))
            .collect(),
    };
    let err = simulate(&sc, &plan, &SimulationSettings::default()).expect_err("rejected");
    assert_eq!(err.exit_code(), 2, "{err}");
    let mut plan6 = Trajectory {
        n_joints: 6,
        n_arms: 2,
        space: Default::default(),
        samples: (0..3)
            .map(|i| sample(i as f64, vec![0.0; 6], vec![0.0; 6], vec![0.0; 6], vec![0.0; 6], 2))
            .collect(),
    };
    // rows are named by their line of trajectory.csv (the header is line 1), as the CSV reader
    // names them
    plan6.samples[2].t = 1.0;
    let err = simulate(&sc, &plan6, &SimulationSettings::default()).expect_err("rejected");
    assert_eq!(err.exit_code(), 2);
    assert_eq!(err.to_string(), "trajectory line 4: times must increase strictly (t = 1)");
    plan6.samples[2].t = 2.0;
    plan6.samples[1].parts_mut().tau[3] = f64::NAN;
    let err = simulate(&sc, &plan6, &SimulationSettings::default()).expect_err("rejected");
    assert_eq!(err.exit_code(), 2);
    assert_eq!(err.to_string(), "trajectory line 3: t, q and tau must be finite");
}

// ---------------------------------------------------------------- files

/// Writes a plan as trajectory.csv (the columns of docs/outputs.md#trajectorycsv) for the reader
/// under test.
fn write_trajectory_csv(plan: &Trajectory, path: &std::path::Path) {
    let cols = rpl::trajectory::trajectory_columns(plan.n_joints, plan.n_arms, plan.space);
    let mut text = cols.join(",") + "\n";
    for s in &plan.samples {
        let mut row = vec![s.t];
        for v in [s.q(), s.dq(), s.ddq(), s.tau(), s.zeta()] {
            row.extend(v.iter());
        }
        row.extend(s.base());
        row.extend(s.ee_values());
        row.extend([s.ke, s.power, s.energy]);
        text += &row.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(",");
        text += "\n";
    }
    std::fs::write(path, text).expect("write trajectory");
}

#[test]
fn outputs_have_the_documented_columns_and_round_trip() {
    let dir = tempfile::tempdir().expect("tempdir");
    let init = paper_initial();
    let model = paper_model();
    let (plan, tips) = reactionless_plan(&model, &init, &U0, 10.0, 100);
    let sc = scenario(model, init, tips);
    let path = dir.path().join("trajectory.csv");
    write_trajectory_csv(&plan, &path);
    let read = rpl::output::csv_io::read_trajectory(&path).expect("reads");
    assert_eq!(read, plan, "trajectory.csv must round-trip");

    for (scale, passed) in [(1.0, "true"), (1.01, "false")] {
        let report =
            simulate_scaled(&sc, &read, scale, &SimulationSettings::default()).expect("simulates");
        let out = dir.path().join(format!("out{scale}"));
        rpl::output::simulation::write_simulation(&out, &report).expect("writes");
        let ver = std::fs::read_to_string(out.join("verification.csv")).expect("verification.csv");
        let mut lines = ver.lines();
        assert_eq!(
            lines.next(),
            Some(
                "attitude_drift,max_base_rate,angular_momentum_drift,linear_momentum_drift,energy_balance_err,capture_pos_err,max_joint_deviation,passed"
            )
        );
        let row: Vec<&str> = lines.next().expect("one row").split(',').collect();
        assert_eq!(row.len(), 8);
        assert_eq!(row[7], passed);
        for (field, (_, value)) in row.iter().zip(report.figures.named()) {
            assert_eq!(field.parse::<f64>().expect("number"), value, "figures round-trip");
        }
        assert!(lines.next().is_none());
        let sim = std::fs::read_to_string(out.join("simulation.csv")).expect("simulation.csv");
        let header = sim.lines().next().expect("header");
        assert!(header.starts_with("t,q1,q2,q3,q4,q5,q6,dq1,"), "{header}");
        assert!(header.contains(",base_x,base_y,base_angle,base_vx,base_vy,base_rate,ee1_x,ee1_y,ee1_angle,ee2_x,ee2_y,ee2_angle,"));
        assert!(
            header.ends_with(",angular_momentum,linear_momentum_x,linear_momentum_y,ke,work"),
            "{header}"
        );
        assert_eq!(sim.lines().count(), plan.samples.len() + 1);
        let leftovers: Vec<_> = std::fs::read_dir(&out)
            .expect("dir")
            .filter_map(|e| e.ok())
            .map(|e| e.file_name())
            .collect();
        assert_eq!(leftovers.len(), 2, "no temporaries left: {leftovers:?}");
    }
}

#[test]
fn reading_a_broken_trajectory_is_bad_input() {
    let dir = tempfile::tempdir().expect("tempdir");
    let missing = rpl::output::csv_io::read_trajectory(&dir.path().join("none.csv"))
        .expect_err("missing file");
    assert_eq!(missing.exit_code(), 2);
    let path = dir.path().join("t.csv");
    std::fs::write(&path, "t,q1\n0,1\n").expect("write");
    assert_eq!(
        rpl::output::csv_io::read_trajectory(&path).expect_err("columns missing").exit_code(),
        2
    );
    let plan = Trajectory {
        n_joints: 1,
        n_arms: 1,
        space: Default::default(),
        samples: vec![sample(0.0, vec![0.0], vec![0.0], vec![0.0], vec![0.0], 1)],
    };
    write_trajectory_csv(&plan, &path);
    let text = std::fs::read_to_string(&path).expect("read").replace("0e0\n", "x\n");
    std::fs::write(&path, text).expect("write");
    let err = rpl::output::csv_io::read_trajectory(&path).expect_err("not a number");
    assert_eq!(err.exit_code(), 2);
    assert!(err.to_string().contains("energy"), "{err}");
}
