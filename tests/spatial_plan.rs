//! The reactionless core on a spatial robot, through the robot-model interface: the joint-space
//! law's rates meet the task and the reactionless rows at random configurations, and every
//! planner plans the shipped 14-DOF scenario.

use rpl::model::RobotModel;
use rpl::reactionless::Problem;
use rpl::scenario;

fn spatial_dual_arm() -> rpl::scenario::Scenario {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/spatial_dual_arm.toml");
    scenario::load(&path, &[]).expect("loads")
}

/// Uniform numbers in [−0.5, 0.5) from a linear congruential generator seeded with `seed`.
fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

/// θ̇ of the ζ̇ law at a configuration near the start: Ĩ_bm θ̇ = 0 (no base rotation), the
/// attitude-fixed linear rows give the independent velocities, and the base rate of L = 0 is 0.
#[test]
fn spatial_rates_are_reactionless_and_track_the_task() {
    let sc = spatial_dual_arm();
    let problem = Problem::new(&sc);
    let robot = problem.robot;
    assert_eq!(robot.dims(), rpl::model::Dims::SPATIAL);
    assert_eq!(problem.zeta_len(), 6);
    let n = robot.n_joints();
    assert_eq!(n, 14);
    let mut rand = uniform(7);
    let mut checked = 0;
    for trial in 0..20 {
        let theta: Vec<f64> = sc.initial.joint_angles.iter().map(|q| q + 0.6 * rand()).collect();
        let t = 1.5 * trial as f64;
        let Ok(part) = problem.partition(&theta, t) else { continue };
        let zeta: Vec<f64> = (0..6).map(|_| 0.05 * rand()).collect();
        let dq = part.rates(&zeta).expect("regular");
        let data = part.data.spatial().expect("spatial data");
        // Ĩ_bm θ̇ = 0, relative to |Ĩ_bm| |θ̇|
        let ibm = &data.inertia.ibm;
        let scale: f64 = ibm.iter().map(|x| x * x).sum::<f64>().sqrt()
            * dq.iter().map(|x| x * x).sum::<f64>().sqrt();
        for r in 0..3 {
            let l: f64 = (0..n).map(|j| ibm[r * n + j] * dq[j]).sum();
            assert!(l.abs() <= 1e-12 * scale, "trial {trial}: L_{r} = {l:e}");
        }
        let w0 = data.inertia.base_rate(&dq);
        assert!(w0.iter().all(|w| w.abs() <= 1e-12 * scale.max(1e-300) / 1e-3), "{w0:?}");
        // J_v θ̇ = ṫ^i
        let mut ti = Vec::new();
        problem.independent(&part.data, t, &mut ti);
        for (row, want) in ti.iter().enumerate() {
            let got: f64 = (0..n).map(|j| data.jv[row * n + j] * dq[j]).sum();
            assert!((got - want).abs() <= 1e-12 * (1.0 + want.abs()), "row {row}: {got} vs {want}");
        }
        checked += 1;
    }
    assert!(checked >= 15, "only {checked} regular configurations");
}

/// The singularity measures' certificates (an arm's three linear rows, and W = J_ω N with
/// min(d, Z) = 5) never hide a ratio below the threshold, nor flag one above it: at random
/// configurations and thresholds on both sides of the exact ratios, a measure is reported
/// exactly when the exact ratio is below.
#[test]
fn spatial_measures_are_reported_exactly_below_their_thresholds() {
    use rpl::reactionless::hand_ratio_below;
    let sc = spatial_dual_arm();
    let problem = Problem::new(&sc);
    let mut rand = uniform(3);
    let mut checked = 0;
    for _ in 0..40 {
        let theta: Vec<f64> = sc.initial.joint_angles.iter().map(|q| q + 2.0 * rand()).collect();
        let Ok(part) = problem.partition(&theta, 0.0) else { continue };
        let hand = hand_ratio_below(&part, 1.0).expect("exact below 1");
        for k in 0..2 {
            let exact = part.arm_ratio(k);
            for f in [0.3, 0.9, 0.999, 1.001, 1.1, 3.0] {
                let t = exact * f;
                assert_eq!(part.arm_ratio_below(k, t), (exact < t).then_some(exact), "arm {k}");
            }
        }
        for f in [0.3, 0.9, 0.999, 1.001, 1.1, 3.0] {
            let t = hand * f;
            assert_eq!(hand_ratio_below(&part, t), (hand < t).then_some(hand), "{hand} vs {t}");
        }
        checked += 1;
    }
    assert!(checked >= 30, "only {checked} regular configurations");
}

/// Every planner plans the shipped 14-DOF scenario through the spatial code: exactly
/// reactionless (max ‖ω0‖ ≤ 1e-12 rad/s), capturing to 1e-9 m, and the optimal plan spends less
/// actuator energy than both closed-form plans, with a lower ∫KE than the local one and the
/// smoothing term under 2 % of J at the default weight, in at most 10 SQP iterations.
#[test]
fn spatial_planners_plan_the_dual_arm_capture() {
    let sc = spatial_dual_arm();
    let problem = Problem::new(&sc);
    let mut summaries = Vec::new();
    for name in ["nominal", "local", "optimal"] {
        let planner = rpl::plan::by_name(name).expect("planner");
        let out = planner.plan(&problem, &rpl::plan::PlanOptions::default()).expect(name);
        let s = out.summary;
        let want = if name == "optimal" { "converged" } else { "ok" };
        assert_eq!(s.status, want, "{name}: {s:?}");
        // the watchdog ends the crawl of short steps after iteration 4 (docs/planners.md,
        // Watchdog): 8 SQP iterations, against 17 with the plain line search
        assert!(name != "optimal" || s.iterations <= 10, "{} SQP iterations", s.iterations);
        assert!(s.max_base_rate.unwrap() <= 1e-12, "{name}: {s:?}");
        assert!(s.capture_pos_err.unwrap() <= 1e-9, "{name}: {s:?}");
        assert!(s.capture_vel_err.unwrap() <= 1e-9, "{name}: {s:?}");
        let rows = &out.trajectory.samples;
        assert_eq!(rows.len(), sc.plan.samples, "{name}");
        // quaternions stay unit and hemisphere-continuous (docs/outputs.md)
        for pair in rows.windows(2) {
            for (a, b) in std::iter::once((pair[0].base(), pair[1].base()))
                .chain(pair[0].ees().zip(pair[1].ees()))
            {
                let dot: f64 = (3..7).map(|i| a[i] * b[i]).sum();
                let norm: f64 = (3..7).map(|i| b[i] * b[i]).sum::<f64>().sqrt();
                assert!(dot > 0.0 && (norm - 1.0).abs() < 1e-12, "{name} at t = {}", pair[1].t);
            }
        }
        summaries.push(s);
    }
    let energy = |k: usize| summaries[k].actuator_energy.unwrap();
    assert!(energy(2) < energy(0) && energy(2) < energy(1), "{summaries:?}");
    assert!(summaries[2].ke_integral.unwrap() < summaries[1].ke_integral.unwrap());
    // the default smoothing weight keeps its term under 2 % of J (docs/planners.md)
    let (j, ke) = (summaries[2].objective.unwrap(), summaries[2].ke_integral.unwrap());
    assert!((j - ke) / j < 0.02, "smoothing share {}", (j - ke) / j);
}

/// On twice the default mesh (60 intervals) the optimal plan converges to the default mesh's
/// plan within the transcription's error: J within 2e-5 relative (the mesh-converged figure
/// is 0.0370869, the default mesh's 0.0370873). Its early iterations meet an indefinite reduced
/// Hessian, and at one of them the PSD part's KKT system is singular at ρ = 0, so the
/// subproblem is solved again with the iteration's ρ (docs/planners.md, Hessian B).
#[test]
fn spatial_optimal_plan_converges_on_a_finer_mesh() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/spatial_dual_arm.toml");
    let sets = ["optimal.intervals=60", "plan.samples=301"];
    let overrides: Vec<scenario::Override> =
        sets.iter().map(|s| scenario::Override::parse(s).expect("override")).collect();
    let fine = scenario::load(&path, &overrides).expect("loads");
    let default = scenario::load(&path, &overrides[1..]).expect("loads");
    let plan = |sc: &rpl::scenario::Scenario| {
        let planner = rpl::plan::by_name("optimal").expect("planner");
        let out = planner.plan(&Problem::new(sc), &rpl::plan::PlanOptions::default());
        out.expect("optimal").summary
    };
    let (f, d) = (plan(&fine), plan(&default));
    assert_eq!((f.status.as_str(), d.status.as_str()), ("converged", "converged"), "{f:?}");
    let (jf, jd) = (f.objective.unwrap(), d.objective.unwrap());
    assert!((jf - jd).abs() <= 2e-5 * jd, "J {jf} on 60 intervals, {jd} on 30");
    assert!(f.max_base_rate.unwrap() <= 1e-12 && f.capture_pos_err.unwrap() <= 1e-9, "{f:?}");
}

fn rpl(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_rpl")).args(args).output().unwrap()
}

/// A spatial plan's folder plots its time-series figures and its robot figure.
/// (`--verify` of spatial plans: tests/spatial_simulate.rs.)
#[test]
fn spatial_plans_plot_their_time_series_and_robot() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let scenario =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/spatial_dual_arm.toml");
    let (sc, out_s) = (scenario.to_str().unwrap(), out.to_str().unwrap());
    let plan = rpl(&["plan", sc, "--planner", "local", "--out", out_s]);
    assert!(plan.status.success(), "{}", String::from_utf8_lossy(&plan.stderr));
    let plot = rpl(&["plot", out_s]);
    let text =
        String::from_utf8_lossy(&plot.stdout).to_string() + &String::from_utf8_lossy(&plot.stderr);
    assert!(plot.status.success(), "{text}");
    assert!(!text.contains("skipped"), "{text}");
    for stem in ["velocities", "zeta", "base_rate", "energy", "power", "joints", "robot"] {
        assert!(out.join(format!("{stem}.svg")).exists(), "{stem}");
    }
    let velocities = std::fs::read_to_string(out.join("velocities.svg")).unwrap();
    assert!(velocities.contains("ee2_vz"), "the spatial velocity columns are drawn");
}

/// The smoothing term is reported above 5 % of J, naming `optimal.smoothing`.
#[test]
fn a_large_smoothing_share_is_reported() {
    use rpl::plan::optimal::smoothing_warning;
    let text = smoothing_warning(0.168, Some(1.0), 10.0).expect("16.8 % is reported");
    assert!(text.contains("16.8 % of J") && text.contains("optimal.smoothing = 10"), "{text}");
    assert_eq!(smoothing_warning(0.008, Some(1.0), 10.0), None);
    assert_eq!(smoothing_warning(0.5, None, 10.0), None);
}

/// `optimal.use_urdf_limits = true` makes the URDF `<limit>`s bind: with arm 2's forearm roll
/// (q12, from −1.54 rad at the start) limited to −0.8 rad, which the local plan (instantaneous,
/// it cannot look ahead to a limit) passes on its way to −0.40 rad, the local plan reports
/// `limit_violated` and the optimal plan, which goes to −0.67 rad without the limit, keeps the
/// joint within it; without the key the same file's limit is ignored.
#[test]
fn urdf_limits_bind_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    let shipped = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let urdf = std::fs::read_to_string(shipped.join("spatial_dual_arm.urdf")).unwrap();
    let at = urdf.find("<joint name=\"arm2_forearm_roll\"").unwrap();
    let from = "upper=\"2.967060\"";
    let from_at = at + urdf[at..].find(from).unwrap();
    let mut edited = urdf.clone();
    edited.replace_range(from_at..from_at + from.len(), "upper=\"-0.8\"");
    std::fs::write(dir.path().join("spatial_dual_arm.urdf"), edited).unwrap();
    let toml = std::fs::read_to_string(shipped.join("spatial_dual_arm.toml")).unwrap();
    std::fs::write(dir.path().join("spatial_dual_arm.toml"), toml).unwrap();
    let path = dir.path().join("spatial_dual_arm.toml");
    let run = |planner: &str, sets: &[&str]| {
        let overrides: Vec<scenario::Override> =
            sets.iter().map(|s| scenario::Override::parse(s).unwrap()).collect();
        let sc = scenario::load(&path, &overrides).unwrap();
        let planner = rpl::plan::by_name(planner).unwrap();
        let out = planner.plan(&Problem::new(&sc), &rpl::plan::PlanOptions::default()).unwrap();
        let peak = out.trajectory.samples.iter().map(|s| s.q()[11]).fold(f64::MIN, f64::max);
        (out.summary.status.to_string(), peak, out)
    };
    let (status, free, _) = run("local", &[]);
    assert_eq!(status, "ok");
    assert!(free > -0.45, "the local plan turns joint 12 to {free}");
    let limits = ["optimal.use_urdf_limits=true"];
    let (status, _, out) = run("local", &limits);
    assert_eq!(status, "limit_violated");
    let violation = out.figures.bound_violation().unwrap_or_default();
    assert!(violation.contains("q12"), "{violation}");
    let (status, bound, out) = run("optimal", &limits);
    assert_eq!(status, "converged", "{:?}", out.summary);
    assert!(bound <= -0.8 + 1e-9 && bound > -0.9, "joint 12 peaks at {bound}");
    let s = &out.summary;
    assert!(s.max_base_rate.unwrap() <= 1e-12 && s.capture_pos_err.unwrap() <= 1e-9, "{s:?}");
}
