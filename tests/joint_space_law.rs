//! The reactionless law in joint space (docs/planners.md "The reactionless law"): it equals the
//! paper's eqs. (9)/(14) where J_g is invertible, plans straight through det J_g = 0, matches an
//! independent implementation of the same law, and reports only the singularities that are real,
//! each with its measure below its threshold.
mod common;

use std::path::Path;

use nalgebra::{DMatrix, DVector};
use rpl::model::{Inertia, Kinematics, Model, RobotModel};
use rpl::plan::{PlanOptions, PlanOutput, by_name};
use rpl::reactionless::{Problem, constraint_ratio_below, hand_ratio_below};
use rpl::scenario::{Override, Scenario, load};
use rpl::simulate::{SimulationSettings, simulate};

fn scenario(file: &str, sets: &[&str]) -> Scenario {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(file), &overrides).unwrap()
}

fn plan(sc: &Scenario, planner: &str) -> rpl::Result<PlanOutput> {
    by_name(planner).unwrap().plan(&Problem::new(sc), &PlanOptions::default())
}

/// A small deterministic generator (xorshift) for configurations.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// The end-effector linear rows with the attitude held and the CoM fixed, by central
/// differences of the end-effector positions relative to the system CoM (2A × n).
fn attitude_fixed_rows(model: &Model, phi0: f64, theta: &[f64]) -> DMatrix<f64> {
    let (n, a) = (model.n_joints(), model.n_arms());
    let h = 1e-6;
    let mut j = DMatrix::zeros(2 * a, n);
    for c in 0..n {
        let (mut p, mut m) = (theta.to_vec(), theta.to_vec());
        p[c] += h;
        m[c] -= h;
        let (kp, km) =
            (Kinematics::<f64>::new(model, phi0, &p), Kinematics::<f64>::new(model, phi0, &m));
        for k in 0..a {
            for axis in 0..2 {
                let rel = |kin: &Kinematics<f64>| kin.ee[k][axis] - kin.rho_c[axis];
                j[(2 * k + axis, c)] = (rel(&kp) - rel(&km)) / (2.0 * h);
            }
        }
    }
    j
}

/// The hands' angular rows with the attitude held: arm k's hand turns with the sum of its joints.
fn hand_rows(model: &Model) -> DMatrix<f64> {
    let (n, a) = (model.n_joints(), model.n_arms());
    let mut j = DMatrix::zeros(a, n);
    for k in 0..a {
        for c in model.offset(k)..model.offset(k) + model.arms[k].links.len() {
            j[(k, c)] = 1.0;
        }
    }
    j
}

/// σ_min/σ_max of `m` with its rows scaled to unit length.
fn row_scaled_ratio(m: &DMatrix<f64>) -> f64 {
    let mut s = m.clone();
    for mut row in s.row_iter_mut() {
        let norm = row.norm();
        row /= norm;
    }
    let sv = s.singular_values();
    sv.min() / sv.max()
}

/// An orthonormal basis of null(C) (n × (n − m)) from the SVD of C padded to n × n, its right
/// singular vectors sorted by singular value.
fn null_space(c: &DMatrix<f64>) -> DMatrix<f64> {
    let (m, n) = (c.nrows(), c.ncols());
    let svd = c.clone().resize(n, n, 0.0).svd(false, true);
    let v = svd.v_t.unwrap().transpose();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    DMatrix::from_fn(n, n - m, |i, j| v[(i, order[m + j])])
}

/// An independent implementation of the joint-space law with nalgebra's SVD: θ̇ for ζ̇ (or, for
/// `ke_minimum`, the motion of least kinetic energy) at (θ, t).
fn independent_rates(
    problem: &Problem,
    theta: &[f64],
    t: f64,
    zeta: &[f64],
    ke_minimum: bool,
) -> DVector<f64> {
    let model = problem.robot.planar().unwrap();
    let n = model.n_joints();
    let kin = Kinematics::<f64>::new(model, problem.attitude.angle(), theta);
    let inertia = Inertia::new(model, &kin);
    let jv = attitude_fixed_rows(model, problem.attitude.angle(), theta);
    let m = jv.nrows() + 1;
    let mut c = DMatrix::zeros(m, n);
    c.rows_mut(0, m - 1).copy_from(&jv);
    for j in 0..n {
        c[(m - 1, j)] = inertia.ibm[j];
    }
    let mut ti = Vec::new();
    let mut data = problem.robot.empty_data::<f64>();
    problem.robot.update(&mut data, &problem.attitude, theta, false);
    problem.independent(&data, t, &mut ti);
    let mut rhs = DVector::zeros(m);
    rhs.rows_mut(0, m - 1).copy_from(&DVector::from_vec(ti));
    let tp = c.clone().svd(true, true).solve(&rhs, 1e-14).unwrap();
    // C padded with zero rows to n × n: the right singular vectors of its n − m zero singular
    // values span null(C)
    let null = null_space(&c);
    let y = if ke_minimum {
        let h = DMatrix::from_row_slice(n, n, &inertia.h);
        let nhn = null.transpose() * &h * &null;
        -nhn.lu().solve(&(null.transpose() * &h * &tp)).unwrap()
    } else {
        let jw = hand_rows(model);
        let w = &jw * &null;
        let r = DVector::from_column_slice(zeta) - &jw * &tp;
        w.svd(true, true).solve(&r, 1e-14).unwrap()
    };
    tp + null * y
}

/// ∫KE dt (trapezoid over the plan's sample times) of an independent RK4 integration of the law
/// with steps of at most 0.01 s, ζ̇ at each time given by `zeta`.
fn independent_ke_integral(
    problem: &Problem,
    zeta: impl Fn(f64) -> Vec<f64>,
    ke_minimum: bool,
) -> f64 {
    let model = problem.robot.planar().unwrap();
    let times = problem.sample_times();
    let mut theta = DVector::from_vec(problem.scenario.initial.joint_angles.clone());
    let rate = |th: &DVector<f64>, t: f64| {
        independent_rates(problem, th.as_slice(), t, &zeta(t), ke_minimum)
    };
    let ke = |th: &DVector<f64>, t: f64| {
        let dq = rate(th, t);
        Inertia::new(model, &Kinematics::<f64>::new(model, problem.attitude.angle(), th.as_slice()))
            .joint_ke(dq.as_slice())
    };
    let mut integral = 0.0;
    let mut prev = ke(&theta, 0.0);
    for w in times.windows(2) {
        let steps = ((w[1] - w[0]) / 0.01 - 1e-9).ceil().max(1.0) as usize;
        let h = (w[1] - w[0]) / steps as f64;
        for s in 0..steps {
            let t = w[0] + h * s as f64;
            let k1 = rate(&theta, t);
            let k2 = rate(&(&theta + &k1 * (0.5 * h)), t + 0.5 * h);
            let k3 = rate(&(&theta + &k2 * (0.5 * h)), t + 0.5 * h);
            let k4 = rate(&(&theta + &k3 * h), t + h);
            theta += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        let now = ke(&theta, w[1]);
        integral += 0.5 * (w[1] - w[0]) * (prev + now);
        prev = now;
    }
    integral
}

#[test]
fn the_joint_space_law_equals_eqs_9_and_14_where_j_g_is_invertible() {
    // the paper robot: J_g is 6 × 6; eq. (6) Ĩ_be = Ĩ_bm J_g⁻¹, eq. (9) ṫ^d, eq. (14) θ̇ = J_g⁻¹ṫ_e
    let sc = common::paper();
    let problem = Problem::new(&sc);
    let mut rng = Rng(0x51ed2701f3a5c7b9);
    let mut checked = 0;
    while checked < 200 {
        let theta: Vec<f64> = (0..6).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let zeta = [rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)];
        let t = rng.uniform(0.0, 30.0);
        let Ok(part) = problem.partition(&theta, t) else { continue };
        let jg = DMatrix::from_row_slice(6, 6, part.generalized_jacobian());
        let sv = jg.singular_values();
        if sv.max() / sv.min() > 100.0 {
            continue;
        }
        let lu = jg.clone().lu();
        let ibm = DVector::from_column_slice(&part.data.planar().unwrap().inertia.ibm);
        let ibe = jg.transpose().lu().solve(&ibm).unwrap();
        let d = DVector::from_vec(vec![ibe[2], ibe[5]]);
        let mut ti = Vec::new();
        problem.independent(&part.data, t, &mut ti);
        let ii = ibe[0] * ti[0] + ibe[1] * ti[1] + ibe[3] * ti[2] + ibe[4] * ti[3];
        let dd = d.norm_squared();
        let z = DVector::from_column_slice(&zeta);
        let td = -&d * (ii / dd) + (&z - &d * (d.dot(&z) / dd));
        let te = DVector::from_vec(vec![ti[0], ti[1], td[0], ti[2], ti[3], td[1]]);
        let paper = lu.solve(&te).unwrap();
        let ours = DVector::from_vec(part.rates(&zeta).unwrap());
        let err = (&ours - &paper).norm() / paper.norm().max(1e-300);
        assert!(err <= 1e-12, "θ = {theta:?}: relative difference {err:e}");
        checked += 1;
    }
}

#[test]
fn the_measures_equal_an_independent_svd_and_flag_a_stretched_arm() {
    let sc = common::paper();
    let problem = Problem::new(&sc);
    let mut rng = Rng(0x9e3779b97f4a7c15);
    for _ in 0..100 {
        let theta: Vec<f64> = (0..6).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let Ok(part) = problem.partition(&theta, 0.0) else { continue };
        let jv = attitude_fixed_rows(sc.robot.planar().unwrap(), 0.0, &theta);
        for k in 0..2 {
            let want = row_scaled_ratio(&jv.rows(2 * k, 2).into_owned());
            assert!(
                (part.arm_ratio(k) - want).abs() <= 1e-7 * want.max(1e-3),
                "arm {k}: {} vs {want}",
                part.arm_ratio(k)
            );
        }
        let mut c = DMatrix::zeros(5, 6);
        c.rows_mut(0, 4).copy_from(&jv);
        for j in 0..6 {
            c[(4, j)] = part.data.planar().unwrap().inertia.ibm[j];
        }
        let want = row_scaled_ratio(&c);
        let got = constraint_ratio_below(&part, 1.0).unwrap();
        assert!((got - want).abs() <= 1e-7 * want.max(1e-3), "C: {got} vs {want}");
        // the cheap bound never hides a ratio below the threshold
        for threshold in [1e-3, 1e-2, 3e-2, 0.1] {
            if (want - threshold).abs() > 1e-6 {
                assert_eq!(
                    constraint_ratio_below(&part, threshold).is_some(),
                    want < threshold,
                    "{want} vs {threshold}"
                );
                assert_eq!(
                    hand_ratio_below(&part, threshold).is_some(),
                    hand_ratio_below(&part, 1.0).unwrap() < threshold
                );
            }
        }
        // σ_min(J_ω N)/σ_max(J_ω), N from the SVD of C; σ_max of J_g's angular (L = 0) rows
        let null = null_space(&c);
        let jw = hand_rows(sc.robot.planar().unwrap());
        let jg = DMatrix::from_row_slice(6, 6, part.generalized_jacobian());
        let jw_g = DMatrix::from_fn(2, 6, |k, j| jg[(3 * k + 2, j)]);
        let want = (&jw * &null).norm() / jw_g.singular_values().max();
        let got = hand_ratio_below(&part, 1.0).unwrap();
        assert!((got - want).abs() <= 1e-7 * want.max(1e-3), "zeta law: {got} vs {want}");
    }
    // arm 1 fully stretched: its rows keep only the rank that the base translation lends them
    let sc = scenario("paper.toml", &["arms.0.joint_angles_deg=[80, 0, 0]"]);
    let problem = Problem::new(&sc);
    let part = problem.partition(&sc.initial.joint_angles, 0.0).unwrap();
    let ratio = part.arm_ratio(0);
    assert!(ratio < sc.plan.jacobian_threshold && ratio > 1e-2, "{ratio}");
    for p in ["nominal", "local", "optimal"] {
        let err = plan(&sc, p).unwrap_err().to_string();
        assert!(err.starts_with("singular_jacobian at t = 0.0000 s: arm 1:"), "{p}: {err}");
    }
}

#[test]
fn a_path_across_det_j_g_equal_zero_plans_reactionless_and_verifies() {
    // the local plan at tumble 0.03 crosses det J_g = 0 near t = 12.58 s with C well conditioned
    let sc = scenario("paper.toml", &["target.tumble_rate=0.03"]);
    let out = plan(&sc, "local").unwrap();
    assert_eq!(out.summary.status, "ok");
    assert!(out.summary.max_base_rate.unwrap() <= 1e-12);
    assert!(out.summary.capture_pos_err.unwrap() <= 1e-9);
    let problem = Problem::new(&sc);
    let signs: Vec<(f64, f64)> = out
        .trajectory
        .samples
        .iter()
        .map(|s| {
            (
                s.t,
                DMatrix::from_row_slice(
                    6,
                    6,
                    problem.partition(s.q(), s.t).unwrap().generalized_jacobian(),
                )
                .determinant(),
            )
        })
        .collect();
    let crossings: Vec<f64> =
        signs.windows(2).filter(|w| w[0].1.signum() != w[1].1.signum()).map(|w| w[1].0).collect();
    assert!(
        crossings.iter().any(|t| (t - 12.58).abs() < 0.1),
        "det J_g crossings at {crossings:?}"
    );
    let peak_rate = out
        .trajectory
        .samples
        .iter()
        .flat_map(|s| s.dq().iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak_rate < 0.5, "peak joint rate {peak_rate}");
    let report = simulate(&sc, &out.trajectory, &SimulationSettings::default()).unwrap();
    assert!(report.passed, "{}", report.failure_message());
}

#[test]
fn other_starts_plan_with_every_planner_and_match_an_independent_integration() {
    let starts = [
        ["arms.0.joint_angles_deg=[85, -35, -25]", "arms.1.joint_angles_deg=[-95, 55, 105]"],
        ["arms.0.joint_angles_deg=[95, -25, -45]", "arms.1.joint_angles_deg=[-90, 70, 110]"],
        ["arms.0.joint_angles_deg=[75, -20, -40]", "arms.1.joint_angles_deg=[-105, 65, 95]"],
    ];
    for sets in starts {
        let sc = scenario("paper.toml", &sets);
        let problem = Problem::new(&sc);
        for p in ["nominal", "local", "optimal"] {
            let out = plan(&sc, p).unwrap_or_else(|e| panic!("{sets:?} {p}: {e}"));
            assert!(matches!(out.summary.status.as_str(), "ok" | "converged"), "{sets:?} {p}");
            let samples = &out.trajectory.samples;
            let zeta = |t: f64| -> Vec<f64> {
                // the plan's ζ̇, linear between samples
                let h = samples[1].t - samples[0].t;
                let i = ((t / h) as usize).min(samples.len() - 2);
                let s = (t - samples[i].t) / h;
                (0..2)
                    .map(|c| samples[i].zeta()[c] * (1.0 - s) + samples[i + 1].zeta()[c] * s)
                    .collect()
            };
            let independent = independent_ke_integral(&problem, zeta, p == "local");
            let ke = out.summary.ke_integral.unwrap();
            assert!(common::rel(ke, independent) <= 2e-3, "{sets:?} {p}: {ke} vs {independent}");
            let report = simulate(&sc, &out.trajectory, &SimulationSettings::default()).unwrap();
            assert!(report.passed, "{sets:?} {p}: {}", report.failure_message());
        }
    }
}

#[test]
fn random_starts_fail_only_with_a_real_singularity_and_its_measure_below_its_threshold() {
    let mut rng = Rng(0x2545f4914f6cdd1d);
    let (mut planned, mut failed) = (0, 0);
    for _ in 0..40 {
        let a1: Vec<f64> = (0..3).map(|_| rng.uniform(-170.0, 170.0)).collect();
        let a2: Vec<f64> = (0..3).map(|_| rng.uniform(-170.0, 170.0)).collect();
        let sets = [
            format!("arms.0.joint_angles_deg=[{}, {}, {}]", a1[0], a1[1], a1[2]),
            format!("arms.1.joint_angles_deg=[{}, {}, {}]", a2[0], a2[1], a2[2]),
        ];
        let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        // starts from which a grapple point is out of reach are bad input, not planning failures
        let Ok(sc) =
            load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml"), &overrides)
        else {
            continue;
        };
        for p in ["nominal", "local"] {
            match plan(&sc, p) {
                Ok(out) => {
                    planned += 1;
                    assert!(out.summary.max_base_rate.unwrap() <= 1e-12, "{sets:?} {p}");
                }
                Err(e) => {
                    failed += 1;
                    let msg = e.to_string();
                    let status = e.status().map(|s| s.to_string()).unwrap_or_default();
                    let key = match status.trim() {
                        "singular_jacobian" => "plan.jacobian_threshold",
                        "singular_dependent" => "plan.dependent_threshold",
                        "degenerate_zeta_law" => {
                            assert_eq!(
                                p, "nominal",
                                "{sets:?}: the local planner does not use the ζ̇ law: {msg}"
                            );
                            "plan.zeta_law_threshold"
                        }
                        other => panic!("{sets:?} {p}: not a real singularity: {other}: {msg}"),
                    };
                    // "… = 1.234e-3 is below plan.KEY = 1.0e-2 …"
                    let (before, after) = msg
                        .split_once(&format!(" is below {key} = "))
                        .unwrap_or_else(|| panic!("{msg}"));
                    let measure: f64 = before.rsplit("= ").next().unwrap().parse().unwrap();
                    let threshold: f64 = after
                        .split_whitespace()
                        .next()
                        .unwrap()
                        .trim_end_matches(':')
                        .parse()
                        .unwrap();
                    assert!(measure < threshold, "{msg}");
                    assert!(msg.contains(" at t = "), "{msg}");
                }
            }
        }
    }
    assert!(planned > 10 && failed > 0, "planned {planned}, failed {failed}");
}

#[test]
fn redundant_arm_nominal_reports_the_zeta_law_local_and_optimal_plan_through() {
    // four_links.toml: d = A = 2, so det(J_ω N) changes sign on the nominal path
    let sc = scenario("four_links.toml", &[]);
    let err = plan(&sc, "nominal").unwrap_err().to_string();
    assert!(err.starts_with("degenerate_zeta_law at t = 25.99"), "{err}");
    // with the measure's threshold out of the way, the sign of det(J_ω N) finds the crossing
    let low = scenario("four_links.toml", &["plan.zeta_law_threshold=1e-6"]);
    let err = plan(&low, "nominal").unwrap_err().to_string();
    assert!(err.contains("det(J_w N) changed sign"), "{err}");
    let local = plan(&sc, "local").unwrap();
    assert_eq!(local.summary.status, "ok");
    let optimal = plan(&sc, "optimal").unwrap();
    assert_eq!(optimal.summary.status, "converged");
    for out in [&local, &optimal] {
        assert!(out.summary.max_base_rate.unwrap() <= 1e-12);
        assert!(out.summary.capture_pos_err.unwrap() <= 1e-9);
    }
    assert!(optimal.summary.ke_integral.unwrap() < local.summary.ke_integral.unwrap());
}

#[test]
fn singular_scenario_reports_the_zeta_law_where_the_hands_stop_turning() {
    let sc = scenario("singular.toml", &[]);
    let err = plan(&sc, "nominal").unwrap_err().to_string();
    assert!(err.starts_with("degenerate_zeta_law at t = 22.56"), "{err}");
    for p in ["local", "optimal"] {
        let out = plan(&sc, p).unwrap();
        assert!(out.summary.max_base_rate.unwrap() <= 1e-12, "{p}");
    }
}

/// The sweep users hit the paper's false singularities with: 11 horizons × 11 tumble rates.
fn sweep_statuses(planner: &str) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rpl"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["sweep", "scenarios/paper.toml", "--planner", planner, "--quiet", "--out"])
        .arg(dir.path())
        .args(["--vary", "plan.horizon=20:40:2", "--vary", "target.tumble_rate=0:0.05:0.005"])
        .output()
        .unwrap();
    let text = std::fs::read_to_string(dir.path().join("summary.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|c| *c == "status").unwrap();
    let statuses: Vec<String> = lines.map(|l| l.split(',').nth(col).unwrap().to_string()).collect();
    assert_eq!(statuses.len(), 121, "{}", String::from_utf8_lossy(&out.stderr));
    statuses
}

#[test]
fn the_121_point_sweep_plans_every_point_with_every_planner() {
    for (planner, want) in [("nominal", "ok"), ("local", "ok"), ("optimal", "converged")] {
        let statuses = sweep_statuses(planner);
        let bad: Vec<(usize, &String)> =
            statuses.iter().enumerate().filter(|(_, s)| *s != want).collect();
        assert!(bad.is_empty(), "{planner}: {bad:?}");
    }
}
