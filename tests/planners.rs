//! Nominal and local plans (docs/model.md §4–8): reactionless to round-off, capture met, outputs
//! consistent with one another, and the paper's figures.
mod common;

use std::path::Path;

use rpl::model::Kinematics;
use rpl::plan::{PlanOptions, PlanOutput, by_name};
use rpl::reactionless::{Problem, Quintic};
use rpl::scenario::{Override, Scenario, load};

fn scenario(file: &str, sets: &[&str]) -> Scenario {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(file), &overrides).unwrap()
}

fn plan(sc: &Scenario, planner: &str) -> PlanOutput {
    by_name(planner).unwrap().plan(&Problem::new(sc), &PlanOptions::default()).unwrap()
}

/// Checks every physics identity a written plan must satisfy.
fn assert_reactionless_plan(sc: &Scenario, out: &PlanOutput) {
    let traj = &out.trajectory;
    let s = &out.summary;
    assert_eq!(traj.samples.len(), sc.plan.samples);
    assert!(s.max_base_rate.unwrap() <= 1e-12, "max |ω0| = {:e}", s.max_base_rate.unwrap());
    assert!(
        s.capture_pos_err.unwrap() <= 1e-9,
        "capture position error {:e}",
        s.capture_pos_err.unwrap()
    );
    assert!(
        s.capture_vel_err.unwrap() <= 1e-8,
        "capture velocity error {:e}",
        s.capture_vel_err.unwrap()
    );
    // θ̇(0) = 0 (start at rest, ζ̇ = 0)
    assert!(traj.samples[0].dq().iter().all(|v| v.abs() < 1e-14));

    let model = &sc.robot.planar().unwrap();
    let mut masses = vec![model.base.mass];
    for arm in &model.arms {
        masses.extend(arm.links.iter().map(|l| l.mass));
    }
    let h = traj.samples[1].t - traj.samples[0].t;
    let peak_power = s.peak_power.unwrap();
    let mut max_ddq_err: f64 = 0.0;
    let peak_ddq =
        traj.samples.iter().flat_map(|x| x.ddq().iter()).fold(0.0f64, |m, v| m.max(v.abs()));
    for (i, x) in traj.samples.iter().enumerate() {
        // linear momentum summed from the body velocities: ṙ_i = ṙ0 + d/ds ρ_i(φ0 + s ω0, θ + s θ̇)
        let eps = 1e-6;
        let fwd: Vec<f64> = x.q().iter().zip(x.dq()).map(|(q, v)| q + eps * v).collect();
        let bwd: Vec<f64> = x.q().iter().zip(x.dq()).map(|(q, v)| q - eps * v).collect();
        let ku = Kinematics::<f64>::new(model, x.base()[2] + eps * x.base()[5], &fwd);
        let kd = Kinematics::<f64>::new(model, x.base()[2] - eps * x.base()[5], &bwd);
        let (mut px, mut py) = (0.0, 0.0);
        for (b, m) in masses.iter().enumerate() {
            px += m * (x.base()[3] + (ku.rho[b][0] - kd.rho[b][0]) / (2.0 * eps));
            py += m * (x.base()[4] + (ku.rho[b][1] - kd.rho[b][1]) / (2.0 * eps));
        }
        // finite differences in ε carry ~1e-10 m/s round-off per body; the momentum itself is exact
        assert!(px.hypot(py) <= 1e-12 + 1e-7, "linear momentum {px:e}, {py:e} at t = {}", x.t);
        // the base position follows from the fixed CoM
        let k0 = Kinematics::<f64>::new(model, x.base()[2], x.q());
        let r_c = Problem::new(sc).r_c;
        assert!(
            (x.base()[0] + k0.rho_c[0] - r_c[0]).abs() < 1e-12
                && (x.base()[1] + k0.rho_c[1] - r_c[1]).abs() < 1e-12
        );

        // an active bound switching on or off is a kink of ζ̇ (ζ̈ jumps): central differences
        // across it are not O(h²), so skip those samples
        let at_bound = |k: usize| -> Vec<i8> {
            let b = sc.optimal.zeta_bound.unwrap_or(f64::INFINITY);
            traj.samples[k]
                .zeta()
                .iter()
                .map(|&z| {
                    if z > b - 1e-6 {
                        1
                    } else if z < -b + 1e-6 {
                        -1
                    } else {
                        0
                    }
                })
                .collect()
        };
        let kink = i > 0
            && i + 1 < traj.samples.len()
            && (at_bound(i - 1) != at_bound(i) || at_bound(i) != at_bound(i + 1));
        if i > 0 && i + 1 < traj.samples.len() && !kink {
            let (a, b) = (&traj.samples[i - 1], &traj.samples[i + 1]);
            // power = dKE/dt (central differences of ke, O(h²))
            let dke = (b.ke - a.ke) / (2.0 * h);
            assert!(
                (dke - x.power).abs() <= 1e-4 * peak_power,
                "power {} vs dKE/dt {dke} at t = {}",
                x.power,
                x.t
            );
            // ddq = d(dq)/dt
            for j in 0..x.dq().len() {
                max_ddq_err =
                    max_ddq_err.max(((b.dq()[j] - a.dq()[j]) / (2.0 * h) - x.ddq()[j]).abs());
            }
        }
    }
    assert!(
        max_ddq_err <= 1e-3 * peak_ddq,
        "ddq vs finite differences of dq: {max_ddq_err:e} (peak {peak_ddq:e})"
    );
}

#[test]
fn paper_nominal_and_local_are_reactionless_and_consistent() {
    let sc = scenario("paper.toml", &[]);
    for p in ["nominal", "local"] {
        assert_reactionless_plan(&sc, &plan(&sc, p));
    }
}

#[test]
fn ddq_matches_finite_differences_of_dq_to_second_order() {
    // halving the sample step divides the central-difference error by about 4
    let err = |samples: usize| {
        let sc = scenario("paper.toml", &[&format!("plan.samples={samples}")]);
        let out = plan(&sc, "local");
        let t = &out.trajectory.samples;
        let h = t[1].t - t[0].t;
        let mut e: f64 = 0.0;
        for i in 1..t.len() - 1 {
            for j in 0..6 {
                e = e
                    .max(((t[i + 1].dq()[j] - t[i - 1].dq()[j]) / (2.0 * h) - t[i].ddq()[j]).abs());
            }
        }
        e
    };
    let (e1, e2) = (err(1501), err(3001));
    let ratio = e1 / e2;
    assert!((3.0..5.0).contains(&ratio), "error {e1:e} → {e2:e}, ratio {ratio} (expected ≈ 4)");
}

#[test]
fn paper_figures_match_the_reference_table() {
    let sc = scenario("paper.toml", &[]);
    let nominal = plan(&sc, "nominal").summary;
    let local = plan(&sc, "local").summary;
    let check = |name: &str, got: Option<f64>, want: f64, tol: f64| {
        let got = got.unwrap();
        assert!(
            common::rel(got, want) <= tol,
            "{name}: {got} vs {want} (rel {:e})",
            common::rel(got, want)
        );
    };
    // the tolerances are 0.2 % (ke_integral) and 1 % (torque figures); rpl meets the
    // six-digit references to 1e-7 and ~3e-5, and is held much closer than the issue asks
    check("nominal ke_integral", nominal.ke_integral, 2.775835, 1e-6);
    check("nominal objective", nominal.objective, 2.775835, 1e-6);
    check("nominal actuator_energy", nominal.actuator_energy, 0.933035, 1e-4);
    check("nominal peak_power", nominal.peak_power, 0.0453533, 1e-4);
    check("local ke_integral", local.ke_integral, 2.986320, 1e-6);
    check("local actuator_energy", local.actuator_energy, 1.108908, 1e-4);
    check("local peak_power", local.peak_power, 0.0530890, 1e-4);
    // the paper's finding: the local optimum uses more energy than the nominal plan
    assert!(local.ke_integral.unwrap() > nominal.ke_integral.unwrap());
    assert!(local.actuator_energy.unwrap() > nominal.actuator_energy.unwrap());
    assert_eq!((nominal.status.as_str(), local.status.as_str()), ("ok", "ok"));
    assert_eq!((nominal.iterations, local.iterations), (0, 0));
}

/// The reference table's actuator energy and peak power (docs/model.md §8) are those of torques
/// from a θ̈ differenced from the sampled θ̇ (central differences inside, one-sided at the ends:
/// numpy's `gradient`). With that θ̈ in place of the exact one, rpl's inverse dynamics gives the
/// reference's digits for both plans; the exact θ̈ gives rpl's figures, a few 1e-6 away
/// (docs/reproduce.md §4).
#[test]
fn the_reference_torque_figures_are_those_of_a_differenced_acceleration() {
    use rpl::model::inverse_dynamics;
    let sc = scenario("paper.toml", &[]);
    let model = sc.robot.planar().unwrap();
    for (planner, energy, peak) in
        [("nominal", 0.933035, 0.0453533), ("local", 1.108908, 0.0530890)]
    {
        let out = plan(&sc, planner);
        let samples = &out.trajectory.samples;
        let last = samples.len() - 1;
        let (mut fd_energy, mut fd_peak, mut prev): (f64, f64, Option<(f64, f64)>) =
            (0.0, 0.0, None);
        for (i, s) in samples.iter().enumerate() {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(last));
            let h = samples[b].t - samples[a].t;
            let ddq: Vec<f64> =
                (0..s.dq().len()).map(|j| (samples[b].dq()[j] - samples[a].dq()[j]) / h).collect();
            let tau = inverse_dynamics(model, s.base()[2], s.q(), 0.0, s.dq(), &ddq).tau;
            let power: f64 = tau.iter().zip(s.dq()).map(|(t, v)| t * v).sum();
            let abs_power: f64 = tau.iter().zip(s.dq()).map(|(t, v)| (t * v).abs()).sum();
            if let Some((t0, p0)) = prev {
                fd_energy += 0.5 * (s.t - t0) * (p0 + abs_power);
            }
            prev = Some((s.t, abs_power));
            fd_peak = fd_peak.max(power.abs());
        }
        // the reference's figures, to the half unit of their last digit
        assert!((fd_energy - energy).abs() <= 5e-7, "{planner}: {fd_energy} vs {energy}");
        assert!((fd_peak - peak).abs() <= 5e-8, "{planner}: {fd_peak} vs {peak}");
        // rpl's own, from the exact θ̈, are not: the difference is the differencing's
        let exact = &out.summary;
        assert!((exact.actuator_energy.unwrap() - energy).abs() > 2e-6, "{planner} energy");
        assert!((exact.peak_power.unwrap() - peak).abs() > 1e-7, "{planner} peak power");
    }
}

#[test]
fn local_minimizes_kinetic_energy_at_every_instant() {
    // at sampled states of the local plan, no other ζ̇ gives a lower KE
    let sc = scenario("paper.toml", &[]);
    let problem = Problem::new(&sc);
    let out = plan(&sc, "local");
    for x in out.trajectory.samples.iter().step_by(250) {
        let affine = problem.affine(x.q(), x.t).unwrap();
        let ke = |z: &[f64]| affine.data.planar().unwrap().inertia.joint_ke(&affine.rates(z));
        let best = ke(x.zeta());
        for dz in [[1e-3, 0.0], [0.0, 1e-3], [-1e-3, 2e-3], [5e-4, -5e-4]] {
            let z = [x.zeta()[0] + dz[0], x.zeta()[1] + dz[1]];
            assert!(ke(&z) >= best - 1e-15, "KE lower off the local minimizer at t = {}", x.t);
        }
        // minimum norm: ζ̇ ⟂ the direction that does not move the robot (G's kernel)
        let g = nalgebra::DMatrix::from_fn(6, 2, |i, c| affine.g[c][i]);
        let svd = g.svd(false, true);
        let v = svd.v_t.unwrap();
        let k = if svd.singular_values[0] < svd.singular_values[1] { 0 } else { 1 };
        assert!(svd.singular_values[k] < 1e-12 * svd.singular_values[1 - k]);
        let along = x.zeta()[0] * v[(k, 0)] + x.zeta()[1] * v[(k, 1)];
        assert!(along.abs() < 1e-12, "ζ̇ along the kernel = {along:e}");
    }
}

#[test]
fn nominal_with_nonzero_zeta_is_reactionless_too() {
    let sc = scenario("paper.toml", &["plan.zeta=[0.01, -0.02]"]);
    let out = plan(&sc, "nominal");
    assert!(out.summary.max_base_rate.unwrap() <= 1e-12);
    assert!(out.summary.capture_pos_err.unwrap() <= 1e-9);
    assert!(out.trajectory.samples.iter().all(|s| s.zeta() == vec![0.01, -0.02]));
    // ζ̇ ≠ 0 starts the arms with a velocity step
    assert!(out.trajectory.samples[0].dq().iter().any(|v| v.abs() > 1e-6));
}

#[test]
fn eq_10_11_reference_end_conditions() {
    let q = Quintic::new(1.3, 2.0, 0.0, -0.01, 30.0);
    assert!((q.position(0.0f64) - 1.3).abs() < 1e-15);
    assert!((q.position(30.0f64) - 2.0).abs() < 1e-14);
    assert!(q.velocity(0.0f64).abs() < 1e-16);
    assert!((q.velocity(30.0f64) + 0.01).abs() < 1e-15);
    assert!(q.acceleration(0.0f64).abs() < 1e-16);
    assert!(q.acceleration(30.0f64).abs() < 1e-15);
    // velocity is the derivative of position, acceleration of velocity
    for t in [3.0f64, 11.0, 26.5] {
        let h = 1e-4;
        assert!(((q.position(t + h) - q.position(t - h)) / (2.0 * h) - q.velocity(t)).abs() < 1e-9);
        assert!(
            ((q.velocity(t + h) - q.velocity(t - h)) / (2.0 * h) - q.acceleration(t)).abs() < 1e-9
        );
    }
    // tumble-derived capture velocities of the paper scenario, and the reference ends on them
    let sc = scenario("paper.toml", &[]);
    assert_eq!(sc.target.capture_velocity, vec![[-0.01, 0.0, 0.0], [0.01, 0.0, 0.0]]);
    let p = Problem::new(&sc);
    let ends: Vec<(f64, f64)> =
        p.reference.iter().map(|r| (r.position(30.0f64), r.velocity(30.0f64))).collect();
    assert_eq!(ends.len(), 4);
    let want = [(2.0, -0.01), (1.5, 0.0), (2.0, 0.01), (0.5, 0.0)];
    for (got, want) in ends.iter().zip(want) {
        assert!(
            (got.0 - want.0).abs() < 1e-14 && (got.1 - want.1).abs() < 1e-15,
            "{got:?} vs {want:?}"
        );
    }
}

#[test]
fn one_arm_three_arms_and_four_links_plan_reactionless() {
    for file in ["one_arm.toml", "three_arms.toml", "four_links.toml"] {
        let sc = scenario(file, &[]);
        for p in ["nominal", "local"] {
            if file == "four_links.toml" && p == "nominal" {
                // d = A: ζ̇ = 0 meets the degenerate ζ̇ law (tests/joint_space_law.rs)
                continue;
            }
            let out = plan(&sc, p);
            assert_eq!(out.summary.status, "ok", "{file} {p}");
            assert_reactionless_plan(&sc, &out);
        }
    }
}

#[test]
fn one_arm_has_no_free_degree_of_freedom() {
    // P = 0 for A = 1: local and nominal give the same motion
    let sc = scenario("one_arm.toml", &[]);
    let (n, l) = (plan(&sc, "nominal"), plan(&sc, "local"));
    for (a, b) in n.trajectory.samples.iter().zip(&l.trajectory.samples) {
        for j in 0..3 {
            assert!((a.q()[j] - b.q()[j]).abs() < 1e-13 && (a.tau()[j] - b.tau()[j]).abs() < 1e-12);
        }
    }
}

#[test]
fn four_link_arm_local_plan_has_the_least_kinetic_energy_over_the_whole_null_space() {
    // J_g is 6 × 7 and d = dim null(C) = 2: no reactionless motion that moves the hands as the
    // reference asks has less kinetic energy than the local plan's at any instant
    let sc = scenario("four_links.toml", &[]);
    assert_eq!(sc.robot.planar().unwrap().n_joints(), 7);
    let problem = Problem::new(&sc);
    let out = plan(&sc, "local");
    for x in out.trajectory.samples.iter().step_by(500).skip(1) {
        let part = problem.partition(x.q(), x.t).unwrap();
        assert_eq!(part.nullity(), 2);
        let ke = |dq: &[f64]| part.data.planar().unwrap().inertia.joint_ke(dq);
        let best = ke(x.dq());
        for (c, eps) in [(0, 1e-3), (1, 1e-3), (0, -2e-3), (1, -5e-4)] {
            let dq: Vec<f64> = (0..7).map(|i| x.dq()[i] + eps * part.null[i * 2 + c]).collect();
            assert!(ke(&dq) > best, "KE lower along the null space at t = {}", x.t);
        }
    }
}

#[test]
fn bounded_local_keeps_zeta_within_its_bound_and_stays_consistent() {
    let sc = scenario("paper.toml", &["optimal.zeta_bound=0.02"]);
    let out = plan(&sc, "local");
    assert_eq!(out.summary.status, "ok");
    let worst = out
        .trajectory
        .samples
        .iter()
        .flat_map(|s| s.zeta().iter())
        .fold(0.0f64, |m, z| m.max(z.abs()));
    assert!(worst <= 0.02 + 1e-9 + 1e-6 * 0.02, "max |ζ̇| = {worst}");
    // the bound is active (the unbounded local plan reaches 0.055 rad/s)
    assert!(worst > 0.02 - 1e-9);
    // ddq from the active-set KKT map is exact: power = dKE/dt and ddq = d(dq)/dt still hold
    assert_reactionless_plan(&sc, &out);
}

#[test]
fn unmeetable_joint_rate_limit_is_reported_as_limit_violated() {
    let sc = scenario("paper.toml", &["optimal.joint_rate_limit=0.05"]);
    let out = plan(&sc, "local");
    assert_eq!(out.summary.status, "limit_violated");
    let problem = Problem::new(&sc);
    let why = rpl::plan::metrics::bound_violation(&problem, &out.trajectory).unwrap();
    assert!(why.contains("optimal.joint_rate_limit = 0.05"), "{why}");
    // the nominal planner ignores the bound but reports it
    assert_eq!(plan(&sc, "nominal").summary.status, "limit_violated");
}
