//! The optimal-control planner (Section IV-B, docs/model.md §6, §8).
mod common;

use rpl::plan::optimal::nlp::{Curvature, Linearization, Nlp, Values};
use rpl::plan::optimal::transcription::{Margins, Transcription};
use rpl::plan::optimal::{self, Optimal, OptimalSolution, PreparedPlan, spline::Spline};
use rpl::plan::{PlanOptions, Planner, local::Local, nominal::Nominal};
use rpl::reactionless::Problem;
use rpl::scenario::Scenario;

fn quiet() -> PlanOptions {
    PlanOptions::default()
}

fn solve(sc: &Scenario, intervals: usize) -> OptimalSolution {
    let problem = Problem::new(sc);
    optimal::solve(&problem, intervals, sc.optimal.degree, |_| {}).expect("optimal solve")
}

#[test]
fn paper_scenario_beats_nominal_and_local() {
    let sc = common::paper();
    let problem = Problem::new(&sc);
    let opt = Optimal.plan(&problem, &quiet()).expect("optimal plan");
    let nom = Nominal.plan(&problem, &quiet()).expect("nominal");
    let loc = Local.plan(&problem, &quiet()).expect("local");
    let s = &opt.summary;
    eprintln!("{s:?}");
    assert_eq!(s.status, "converged");
    assert!(s.objective.unwrap() <= 2.2662, "{:?}", s.objective);
    assert!(s.ke_integral.unwrap() <= 2.2486, "{:?}", s.ke_integral);
    for other in [&nom.summary, &loc.summary] {
        assert!(s.actuator_energy.unwrap() < other.actuator_energy.unwrap());
        assert!(s.peak_power.unwrap() < other.peak_power.unwrap());
    }
    assert!(opt.trajectory.samples[0].dq().iter().all(|v| v.abs() < 1e-12));
    assert!(opt.trajectory.samples[0].zeta().iter().all(|v| *v == 0.0));
    assert!(s.max_base_rate.unwrap() <= 1e-12);
    assert!(s.capture_pos_err.unwrap() <= 1e-9);
    assert!(s.capture_vel_err.unwrap() <= 1e-8);
    assert!(s.iterations > 0);
}

#[test]
fn kkt_residual_and_objectives_agree() {
    let sc = common::paper();
    let sol = solve(&sc, sc.optimal.intervals);
    eprintln!(
        "kkt {:?} iterations {} J {} J_coll {}",
        sol.kkt, sol.iterations, sol.objective, sol.collocation_objective
    );
    assert_eq!(sol.status, optimal::sqp::SqpStatus::Converged);
    assert!(sol.kkt.max() <= sc.optimal.tolerance);
    assert!(common::rel(sol.objective, sol.collocation_objective) < 1e-3);
}

/// The linearization of `tr` at x (with the Gauss–Newton matrix unless `first_order`).
fn linearize(tr: &Transcription, x: &[f64], first_order: bool) -> Linearization {
    let curvature = if first_order { Curvature::None } else { Curvature::GaussNewton };
    let mut lin = Linearization::default();
    assert!(tr.linearize(x, curvature, &mut tr.workspace(), &mut lin), "linearization");
    lin
}

fn values(tr: &Transcription, x: &[f64]) -> Values {
    let mut v = Values::default();
    assert!(tr.values(x, &mut v), "values");
    v
}

/// A point near the initial guess (the local plan on `tr`'s mesh), shifted off it smoothly so
/// that no constraint is exactly satisfied.
fn perturbed_guess(problem: &Problem, tr: &Transcription) -> Vec<f64> {
    let guess = optimal::local_spline(problem, &tr.mesh).unwrap();
    let law = optimal::spline::SplineLaw(&guess);
    let stepping = rpl::reactionless::Stepping::coarse(rpl::reactionless::MAX_STEP);
    let thetas =
        rpl::reactionless::integrate_times(problem, &law, &tr.times(), stepping).unwrap().theta;
    let mut x = tr.pack(&guess, &thetas);
    for (i, v) in x.iter_mut().enumerate() {
        *v += 1e-3 * (i as f64 * 0.7).sin();
    }
    x
}

/// The paper robot (n = 6: one vector-dual pass per point) and three arms (n = 9: two passes of
/// 8 directions each).
fn derivative_scenarios() -> Vec<Scenario> {
    let three = rpl::scenario::load(std::path::Path::new("scenarios/three_arms.toml"), &[])
        .expect("three_arms.toml");
    assert!(three.robot.planar().unwrap().n_joints() > 8);
    vec![common::paper(), three]
}

#[test]
fn derivatives_match_finite_differences() {
    for sc in derivative_scenarios() {
        check_derivatives(&sc);
    }
}

fn check_derivatives(sc: &Scenario) {
    let problem = Problem::new(sc);
    let tr = Transcription::new(&problem, 10, 3, Margins::default());
    let x = perturbed_guess(&problem, &tr);
    let lin = linearize(&tr, &x, false);
    let s = tr.structure();
    let mut jeq = vec![vec![0.0; s.n]; s.m_eq];
    for ((&r, &c), &v) in s.eq_rows.iter().zip(&s.eq_cols).zip(&lin.a_eq) {
        jeq[r][c] += v;
    }
    for j in 0..s.n {
        let h = 1e-6;
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[j] += h;
        xm[j] -= h;
        let (vp, vm) = (values(&tr, &xp), values(&tr, &xm));
        for r in 0..s.m_eq {
            let fd = (vp.c_eq[r] - vm.c_eq[r]) / (2.0 * h);
            assert!(
                (fd - jeq[r][j]).abs() < 1e-6 * (1.0 + fd.abs()),
                "defect {r} var {j}: {fd} vs {}",
                jeq[r][j]
            );
        }
        let fd = (vp.f - vm.f) / (2.0 * h);
        assert!(
            (fd - lin.grad[j]).abs() < 1e-6 * (1.0 + fd.abs()),
            "grad {j}: {fd} vs {}",
            lin.grad[j]
        );
    }
}

/// The first-order linearization the SQP takes after its first iteration is the full one without
/// the Gauss–Newton matrix: the same values and derivatives, bit for bit, and no P.
#[test]
fn first_order_linearization_is_the_full_one_without_its_gauss_newton_matrix() {
    let sc = common::paper();
    let problem = Problem::new(&sc);
    let tr = Transcription::new(&problem, 10, 3, Margins::default());
    let x = perturbed_guess(&problem, &tr);
    let full = linearize(&tr, &x, false);
    let first = linearize(&tr, &x, true);
    assert_eq!(full.gauss_newton.len(), tr.structure().p_rows.len());
    assert!(full.gauss_newton.iter().any(|v| *v != 0.0));
    assert!(first.gauss_newton.is_empty());
    assert_eq!(
        (full.values.f, &full.values.c_eq, &full.values.c_in),
        (first.values.f, &first.values.c_eq, &first.values.c_in)
    );
    assert_eq!((&full.grad, &full.a_eq, &full.a_in), (&first.grad, &first.a_eq, &first.a_in));
}

#[test]
fn mesh_doubling_and_smooth_perturbations() {
    let sc = common::paper();
    let problem = Problem::new(&sc);
    let n = sc.optimal.intervals;
    let a = solve(&sc, n);
    let b = solve(&sc, 2 * n);
    let change = (a.objective - b.objective).abs() / b.objective;
    eprintln!("J_N {} J_2N {} change {change:e}", a.objective, b.objective);
    assert!(change < 5e-4);
    let tol = change.max(1e-6);
    let t = problem.horizon;
    type Direction = Box<dyn Fn(f64) -> (f64, f64)>;
    let dirs: Vec<Direction> = vec![
        Box::new(|s: f64| ((std::f64::consts::PI * s).sin(), 0.0)),
        Box::new(|s: f64| (0.0, (2.0 * std::f64::consts::PI * s).sin())),
        Box::new(|s: f64| (s * s, -s)),
        Box::new(|s: f64| ((3.0 * s).sin() * s, (1.0 - s) * s)),
    ];
    for (di, dir) in dirs.iter().enumerate() {
        for eps in [1e-3, -1e-3] {
            // a Hermite spline of the direction on the same mesh (value 0 at t = 0)
            let sp = &a.spline;
            let mut z = sp.z.clone();
            let mut u = sp.u.clone();
            for (k, &tk) in sp.mesh.iter().enumerate() {
                let s = tk / t;
                let (v0, v1) = dir(s);
                let h = 1e-6;
                let (p0, p1) = dir(s + h);
                let (m0, m1) = dir(s - h);
                if k > 0 {
                    z[k][0] += eps * v0;
                    z[k][1] += eps * v1;
                }
                u[k][0] += eps * (p0 - m0) / (2.0 * h * t);
                u[k][1] += eps * (p1 - m1) / (2.0 * h * t);
            }
            let pert = Spline { mesh: sp.mesh.clone(), z, u };
            let (_, j) = optimal::written_plan(&problem, &pert).unwrap();
            eprintln!("direction {di} eps {eps}: J {j} vs {}", a.objective);
            assert!(
                j >= a.objective * (1.0 - tol),
                "direction {di} lowers J: {j} < {}",
                a.objective
            );
        }
    }
}

#[test]
fn active_zeta_bound_holds_everywhere() {
    let sc = common::paper();
    let free = solve(&sc, sc.optimal.intervals);
    let peak = free
        .trajectory
        .samples
        .iter()
        .flat_map(|s| s.zeta().iter().map(|v| v.abs()))
        .fold(0.0, f64::max);
    let bound = 0.6 * peak;
    let mut sc2 = sc.clone();
    sc2.optimal.zeta_bound = Some(bound);
    let problem = Problem::new(&sc2);
    let out = Optimal.plan(&problem, &quiet()).expect("bounded plan");
    let nom = Nominal.plan(&problem, &quiet()).expect("nominal");
    eprintln!("bound {bound}: {:?}", out.summary);
    assert_eq!(out.summary.status, "converged");
    for s in &out.trajectory.samples {
        for v in s.zeta() {
            assert!(v.abs() <= bound + 1e-9 + 1e-6 * bound);
        }
    }
    let j = out.summary.objective.unwrap();
    assert!(j > free.objective && j < nom.summary.objective.unwrap());
}

/// The paper scenario with an upper limit on the joint that travels farthest above its start, at
/// `fraction` of that joint's excursion in the free optimal plan: (scenario, joint, limit).
fn joint_limit_scenario(fraction: f64) -> (Scenario, usize, f64) {
    let sc = common::paper();
    let free = solve(&sc, sc.optimal.intervals);
    // the joint that travels farthest above its start gets an upper limit below its peak
    let start = &sc.initial.joint_angles;
    let (mut best, mut joint) = (0.0, 0);
    for s in &free.trajectory.samples {
        for (j, q) in s.q().iter().enumerate() {
            if q - start[j] > best {
                best = q - start[j];
                joint = j;
            }
        }
    }
    let hi = start[joint] + fraction * best;
    let mut sc2 = sc.clone();
    sc2.joint_limits[joint] = Some((start[joint] - 3.0, hi));
    (sc2, joint, hi)
}

/// The limit of [`joint_limit_scenario`]: the plan must converge and hold it at every sample.
fn joint_limit_case(fraction: f64) {
    let (sc, joint, hi) = joint_limit_scenario(fraction);
    let problem = Problem::new(&sc);
    let out = Optimal.plan(&problem, &quiet()).expect("limited plan");
    eprintln!("q{} <= {hi}: {:?}", joint + 1, out.summary);
    assert_eq!(out.summary.status, "converged");
    for s in &out.trajectory.samples {
        assert!(s.q()[joint] <= hi + 1e-9 + 1e-6 * hi.abs());
    }
}

/// 85 % of the excursion: the local-plan guess lies 0.36 rad beyond the limit, so the solve goes
/// through the joint-limit continuation (J rises from 2.266 to about 5.13).
#[test]
fn joint_limits_that_bind_hold() {
    joint_limit_case(0.85);
}

/// 80 %: J ≈ 9.12, with arm 2 swinging close to its folded configuration (σ_min(J_g)/σ_max ≈
/// 0.018) between t ≈ 10 and 15 s; close to the lowest limit any plan meets (about 80 %: at
/// 78 % the collocation solutions are not resolved by the mesh and their written plans break
/// the limit).
#[test]
fn joint_limits_that_bind_hold_at_80_percent() {
    joint_limit_case(0.8);
}

/// 70 % is, as far as we know, infeasible: the continuation's branch ends near 76 % with J
/// climbing past 40 (from 0.5, 0.6 and 0.7 alike), and a sampled search of the reachable set
/// (any reactionless motion, the self-motion traversed arbitrarily fast, J_g kept on its branch
/// with σ_min/σ_max ≥ 1e-2 or 1e-4) keeps q3 below 70 % only until t ≈ 22 s (the search
/// under-approximates the set: at 80 % it loses the plan this planner finds in the last second).
/// The planner must say so, naming the joint and how close it got, and never panic or write a
/// plan that breaks the limit.
#[test]
fn joint_limit_that_cannot_be_met_fails_cleanly() {
    let (sc, joint, hi) = joint_limit_scenario(0.7);
    let problem = Problem::new(&sc);
    match Optimal.plan(&problem, &quiet()) {
        Err(e) => {
            eprintln!("{e}");
            assert!(matches!(e.status(), Some("max_iterations" | "infeasible")), "{e}");
            assert!(e.to_string().contains(&format!("q{}", joint + 1)), "{e}");
        }
        Ok(out) => {
            // should a plan ever be found, it must hold the limit
            assert_eq!(out.summary.status, "converged", "{:?}", out.summary);
            assert!(
                out.trajectory.samples.iter().all(|s| s.q()[joint] <= hi + 1e-9 + 1e-6 * hi.abs())
            );
        }
    }
}

#[test]
fn impossible_rate_limit_is_infeasible() {
    let mut sc = common::paper();
    sc.optimal.joint_rate_limit = Some(1e-4);
    let problem = Problem::new(&sc);
    match Optimal.plan(&problem, &quiet()) {
        Err(e) => {
            eprintln!("{e}");
            assert_eq!(e.status(), Some("infeasible"));
            assert!(e.to_string().contains("joint_rate_limit"));
        }
        Ok(out) => panic!("expected infeasible, got {:?}", out.summary),
    }
}

/// The certificate's message prints the limit compactly, as every message prints a number
/// (1e-300, not 300 zeros).
#[test]
fn impossible_rate_limit_message_prints_the_limit_compactly() {
    let mut sc = common::paper();
    sc.optimal.joint_rate_limit = Some(1e-300);
    let e = Optimal.plan(&Problem::new(&sc), &quiet()).expect_err("infeasible");
    assert_eq!(
        e.to_string(),
        "infeasible: optimal.joint_rate_limit = 1e-300 rad/s cannot be met: end-effector 1 must \
         move at 6.9291e-2 m/s at t = 15.075 s (eqs. 10-11), but joint rates within the limit \
         move it at most 6.2500e-300 m/s in any configuration"
    );
}

/// 0.12 rad/s on the paper scenario: the direct solve from the rate-free optimum (peak 0.1366)
/// finds its linearizations infeasible, and a continuation on the limit meets it only down to
/// about 0.124 rad/s (J rises steeply below 0.125: 2.2816 there, 2.331 at 0.124 on a 60-interval
/// mesh). The status is infeasible, with the binding row and how low the limit got.
#[test]
fn rate_limit_below_the_reachable_peak_is_infeasible() {
    let mut sc = common::paper();
    sc.optimal.joint_rate_limit = Some(0.12);
    let problem = Problem::new(&sc);
    match Optimal.plan(&problem, &quiet()) {
        Err(e) => {
            eprintln!("{e}");
            assert_eq!(e.status(), Some("infeasible"), "{e}");
            assert!(
                e.to_string().contains("joint_rate_limit")
                    && e.to_string().contains("met it only down to"),
                "{e}"
            );
        }
        Ok(out) => panic!("expected infeasible, got {:?}", out.summary),
    }
}

#[test]
fn active_zeta_bound_written_and_collocation_objectives_agree() {
    let sc = common::paper();
    let free = solve(&sc, sc.optimal.intervals);
    let peak = free.spline.bernstein_max();
    let mut sc2 = sc.clone();
    sc2.optimal.zeta_bound = Some(0.6 * peak);
    let sol = solve(&sc2, sc.optimal.intervals);
    eprintln!(
        "bound {}: J {} J_coll {} iterations {}",
        0.6 * peak,
        sol.objective,
        sol.collocation_objective,
        sol.iterations
    );
    assert_eq!(sol.status, optimal::sqp::SqpStatus::Converged);
    // the bound is active: the bounded plan costs more than the free one
    assert!(sol.objective > free.objective * (1.0 + 1e-6));
    assert!(sol.spline.bernstein_max() <= 0.6 * peak * (1.0 + 1e-6) + 1e-9);
    assert!(common::rel(sol.objective, sol.collocation_objective) < 1e-3);
}

#[test]
fn hessian_matches_finite_differences_of_the_lagrangian_gradient() {
    for sc in derivative_scenarios() {
        check_hessian(&sc);
    }
}

fn check_hessian(sc: &Scenario) {
    let problem = Problem::new(sc);
    let tr = Transcription::new(&problem, 3, 3, Margins::default());
    let x = perturbed_guess(&problem, &tr);
    let s = tr.structure().clone();
    let y: Vec<f64> = (0..s.m_eq).map(|i| (i as f64 * 1.3).cos()).collect();
    let z = vec![0.0; s.m_in];
    let grad_l = |x: &[f64]| -> Vec<f64> {
        let lin = linearize(&tr, x, false);
        let mut g = lin.grad.clone();
        for ((&r, &c), &v) in s.eq_rows.iter().zip(&s.eq_cols).zip(&lin.a_eq) {
            g[c] += v * y[r];
        }
        g
    };
    let mut ws = tr.workspace();
    let hessian = |convex: bool, ws: &mut _| {
        let mut p = Vec::new();
        assert!(tr.hessian(&x, &y, &z, convex, ws, &mut p), "Hessian");
        p
    };
    let p = hessian(false, &mut ws);
    let mut hess = vec![vec![0.0; s.n]; s.n];
    for ((&r, &c), &v) in s.p_rows.iter().zip(&s.p_cols).zip(&p) {
        hess[r][c] += v;
        if r != c {
            hess[c][r] += v;
        }
    }
    for j in 0..s.n {
        let h = 1e-5;
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[j] += h;
        xm[j] -= h;
        let (gp, gm) = (grad_l(&xp), grad_l(&xm));
        for i in 0..s.n {
            let fd = (gp[i] - gm[i]) / (2.0 * h);
            assert!(
                (fd - hess[i][j]).abs() < 1e-5 * (1.0 + fd.abs()),
                "H[{i}][{j}]: {fd} vs {}",
                hess[i][j]
            );
        }
    }
    // the convexified Hessian (blocks with their negative eigenvalues clipped) is positive
    // semidefinite, and it differs from the exact one: that one is indefinite here
    let full = |p: &[f64]| {
        let mut m = nalgebra::DMatrix::<f64>::zeros(s.n, s.n);
        for ((&r, &c), &v) in s.p_rows.iter().zip(&s.p_cols).zip(p) {
            m[(r, c)] += v;
            if r != c {
                m[(c, r)] += v;
            }
        }
        m
    };
    let exact = full(&p).symmetric_eigenvalues();
    let convex = full(&hessian(true, &mut ws)).symmetric_eigenvalues();
    let scale = convex.amax();
    assert!(
        convex.min() >= -1e-10 * scale,
        "convexified Hessian: smallest eigenvalue {:e} of {scale:e}",
        convex.min()
    );
    assert!(exact.min() < -1e-6 * scale, "exact Hessian: smallest eigenvalue {:e}", exact.min());
}

#[test]
fn joint_rate_limits_that_do_not_bind_or_just_bind_converge() {
    // the unbounded optimum peaks at about 0.1366 rad/s; the local plan (the guess) at 0.214
    let base = common::paper();
    let problem = Problem::new(&base);
    let free =
        optimal::solve(&problem, base.optimal.intervals, base.optimal.degree, |_| {}).unwrap();
    for limit in [0.3, 0.2, 0.15, 0.13] {
        let mut sc = common::paper();
        sc.optimal.joint_rate_limit = Some(limit);
        let problem = Problem::new(&sc);
        let sol =
            optimal::solve(&problem, sc.optimal.intervals, sc.optimal.degree, |_| {}).unwrap();
        assert_eq!(sol.status, optimal::sqp::SqpStatus::Converged, "limit {limit}");
        let peak = sol
            .trajectory
            .samples
            .iter()
            .flat_map(|s| s.dq().iter())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(peak <= limit + 1e-9 + 1e-6 * limit, "limit {limit}: peak joint rate {peak}");
        if limit > 0.137 {
            // not binding: the same optimum as without the limit
            assert!(
                common::rel(sol.objective, free.objective) < 1e-9,
                "limit {limit}: {} vs {}",
                sol.objective,
                free.objective
            );
        } else {
            // binding: dearer than the unbounded optimum, cheaper than the nominal plan
            assert!(
                sol.objective > free.objective && sol.objective < 2.775835,
                "limit {limit}: {}",
                sol.objective
            );
        }
    }
}

/// Two hard cases: a 35 s horizon (without the step cap, an exact-Hessian step of 43 rad blows
/// the merit weight up and the SQP stalls at max_iterations) and a tumble of 0.03 rad/s, where the
/// local plan — the initial guess — crosses det J_g = 0 at 12.6 s, which the joint-space law
/// plans through. Both must converge, reactionless, and cost less than the nominal plan.
#[test]
fn long_horizon_and_singular_local_plan_converge() {
    for (horizon, tumble) in [(35.0, 0.02), (30.0, 0.03)] {
        let sets = [format!("plan.horizon={horizon}"), format!("target.tumble_rate={tumble}")];
        let overrides: Vec<_> =
            sets.iter().map(|s| rpl::scenario::Override::parse(s).expect("override")).collect();
        let sc = rpl::scenario::load(std::path::Path::new("scenarios/paper.toml"), &overrides)
            .expect("paper.toml");
        let problem = Problem::new(&sc);
        let local = Local.plan(&problem, &quiet());
        assert!(local.is_ok(), "the local plan crosses det J_g = 0 and plans through");
        let out = Optimal.plan(&problem, &quiet()).expect("optimal plan");
        let nom = Nominal.plan(&problem, &quiet()).expect("nominal");
        eprintln!("T {horizon} tumble {tumble}: {:?}", out.summary);
        assert_eq!(out.summary.status, "converged");
        assert!(out.summary.max_base_rate.unwrap() < 1e-12);
        assert!(out.summary.objective.unwrap() < nom.summary.objective.unwrap());
    }
}

#[test]
fn a_prepared_written_plan_serves_only_the_iterate_it_was_prepared_for() {
    let sc = common::paper();
    let problem = Problem::new(&sc);
    let tr = Transcription::new(&problem, 6, 3, Margins::default());
    let x1 = perturbed_guess(&problem, &tr);
    let mut x2 = x1.clone();
    let last = x2.len() - 1;
    x2[last] += 1e-3; // a control slope: a different spline, hence a different plan
    let fresh = |x: &[f64]| optimal::written_plan(&problem, &tr.spline(x)).unwrap();
    let (plan1, j1) = fresh(&x1);
    let (plan2, j2) = fresh(&x2);
    assert_ne!(j1, j2);
    let mut prepared = PreparedPlan::default();
    // prepared for x1, asked for x2: written afresh for x2
    prepared.prepare(&tr, &x1);
    let (p, j) = prepared.take(&tr, &x2).unwrap();
    let p = p.into_parts(&problem).0;
    assert_eq!((j, p.samples.len()), (j2, plan2.samples.len()));
    // prepared for x1, asked for x1: the same plan, bit for bit
    prepared.prepare(&tr, &x1);
    let (p, j) = prepared.take(&tr, &x1).unwrap();
    let p = p.into_parts(&problem).0;
    assert_eq!(j, j1);
    assert!(
        p.samples
            .iter()
            .zip(&plan1.samples)
            .all(|(a, b)| a.q() == b.q() && a.tau() == b.tau() && a.energy == b.energy)
    );
}

/// A 20 s horizon at a tumble of 0.04 rad/s: iteration 1 takes a 3.7 rad step whose multipliers
/// reach 120, so the merit weight ν reaches 180 while the later multipliers stay near 5. Held
/// there, ν would make the line search refuse the restorations and accept steps of 1/64 and 1/128
/// until max_iterations; coming back down towards the multipliers (docs/planners.md,
/// Globalization), it lets the SQP converge in 9 iterations.
#[test]
fn merit_weight_comes_back_down_after_a_wild_step() {
    let overrides: Vec<_> = ["plan.horizon=20", "target.tumble_rate=0.04"]
        .iter()
        .map(|s| rpl::scenario::Override::parse(s).expect("override"))
        .collect();
    let path = std::path::Path::new("scenarios/paper.toml");
    let sc = rpl::scenario::load(path, &overrides).expect("paper.toml");
    let problem = Problem::new(&sc);
    let out = Optimal.plan(&problem, &quiet()).expect("optimal plan");
    let nom = Nominal.plan(&problem, &quiet()).expect("nominal");
    assert_eq!(out.summary.status, "converged");
    assert!(out.summary.iterations <= 15, "{} SQP iterations", out.summary.iterations);
    assert!(out.summary.max_base_rate.unwrap() < 1e-12);
    assert!(out.summary.objective.unwrap() < nom.summary.objective.unwrap());
}

/// The paper scenario with `sets` applied, planned by the optimal and local planners.
/// The optimal plan's iteration rows as an observer sees them.
#[derive(Default)]
struct Rows(std::sync::Mutex<Vec<rpl::plan::Iteration>>);

impl rpl::plan::Observer for Rows {
    fn iteration(&self, _planner: rpl::plan::PlannerKind, row: &rpl::plan::Iteration) {
        self.0.lock().expect("rows").push(*row);
    }
}

/// The optimal and local plans of the paper scenario with `sets`, and the optimal plan's rows.
fn optimal_and_local(
    sets: &[&str],
) -> (rpl::trajectory::Summary, rpl::trajectory::Summary, Vec<rpl::plan::Iteration>) {
    let overrides: Vec<_> =
        sets.iter().map(|s| rpl::scenario::Override::parse(s).expect("override")).collect();
    let path = std::path::Path::new("scenarios/paper.toml");
    let sc = rpl::scenario::load(path, &overrides).expect("paper.toml");
    let problem = Problem::new(&sc);
    let rows = std::sync::Arc::new(Rows::default());
    let out = Optimal.plan(&problem, &PlanOptions::observed(rows.clone())).expect("optimal plan");
    let local = Local.plan(&problem, &quiet()).expect("local plan");
    let rows = rows.0.lock().expect("rows").clone();
    (out.summary, local.summary, rows)
}

/// A crawl of short steps ends with the watchdog's relaxed step (docs/planners.md, Watchdog).
/// At T = 36 s and a tumble of 0.04 rad/s the plain line search cuts the steps to 1/16 and less
/// for tens of iterations (54 in all); the restored full step taken there converges in 15. At
/// T = 34 s and 0.045 rad/s the relaxed step fails its test, and the SQP goes back to the iterate
/// before it and converges from there (taking the same relaxed step again would cycle to
/// max_iterations).
#[test]
fn the_watchdog_ends_a_crawl_and_goes_back_when_its_step_fails() {
    for (sets, most, back) in [
        (["plan.horizon=36", "target.tumble_rate=0.04"], 20, false),
        (["plan.horizon=38", "target.tumble_rate=0.05"], 20, false),
        (["plan.horizon=34", "target.tumble_rate=0.045"], 50, true),
    ] {
        let (s, local, rows) = optimal_and_local(&sets);
        // the rows say so: relaxed steps (one per crawl), and where one fails a return to the
        // iterate before it, whose row repeats the row before the relaxed step
        let relaxed: Vec<usize> = rows.iter().filter(|r| r.relaxed).map(|r| r.iter).collect();
        let returned: Vec<&rpl::plan::Iteration> = rows.iter().filter(|r| r.returned).collect();
        assert!(!relaxed.is_empty(), "{sets:?}: no relaxed step");
        assert_eq!(returned.len(), usize::from(back), "{sets:?}: relaxed steps at {relaxed:?}");
        if let Some(r) = returned.first() {
            assert!(relaxed.contains(&(r.iter - 1)), "{sets:?}: back at {}, {relaxed:?}", r.iter);
            let before = &rows[r.iter - 2];
            assert_eq!(
                (r.objective, r.merit.to_bits()),
                (before.objective, before.merit.to_bits())
            );
        }
        assert_eq!(s.status, "converged", "{sets:?}");
        assert!(s.iterations <= most, "{sets:?}: {} SQP iterations", s.iterations);
        assert!(s.max_base_rate.unwrap() < 1e-12, "{sets:?}");
        assert!(s.capture_pos_err.unwrap() <= 1e-9, "{sets:?}");
        assert!(s.ke_integral.unwrap() < local.ke_integral.unwrap(), "{sets:?}");
    }
}
