//! Independent verification of real plans (issue: forward-dynamics simulation of every plan):
//! each planner's plan of the paper scenario, replayed open-loop through `rpl simulate`'s
//! free-floating forward dynamics, stays reactionless and reaches the grapple points; a
//! deliberately wrong plan is caught.
mod common;

use std::path::Path;
use std::process::Command;

use rpl::output::csv_io::{read_table, read_trajectory, trajectory_bytes};
use rpl::plan::{PlanOptions, by_name};
use rpl::reactionless::Problem;
use rpl::scenario::{Override, Scenario, load};
use rpl::simulate::{SimulationSettings, simulate};
use tempfile::TempDir;

fn paper(sets: &[&str]) -> Scenario {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml"), &overrides).unwrap()
}

#[test]
fn every_plan_at_1_khz_passes_the_strict_figures() {
    // the figures at 1 kHz: drift ≤ 1e-8 rad, |ω0| ≤ 1e-9 rad/s, L ≤ 1e-10 N·m·s,
    // capture ≤ 1e-6 m, and ∫power dt = ΔKE to 1e-8
    let sc = paper(&["plan.samples=30001"]);
    let problem = Problem::new(&sc);
    for name in ["nominal", "local", "optimal"] {
        let out = by_name(name).unwrap().plan(&problem, &PlanOptions::default()).unwrap();
        let report = simulate(&sc, &out.trajectory, &SimulationSettings::default()).unwrap();
        let f = &report.figures;
        assert!(report.passed, "{name}: {}", report.failure_message());
        assert!(f.attitude_drift <= 1e-8, "{name}: attitude drift {:e}", f.attitude_drift);
        assert!(f.max_base_rate <= 1e-9, "{name}: max |ω0| {:e}", f.max_base_rate);
        assert!(
            f.angular_momentum_drift <= 1e-10,
            "{name}: L drift {:e}",
            f.angular_momentum_drift
        );
        assert!(f.capture_pos_err <= 1e-6, "{name}: capture {:e}", f.capture_pos_err);
        assert!(f.energy_balance_err <= 1e-8, "{name}: energy balance {:e}", f.energy_balance_err);
    }
}

#[test]
fn every_plan_at_100_hz_passes_its_documented_tolerances() {
    let sc = paper(&[]);
    let problem = Problem::new(&sc);
    for name in ["nominal", "local", "optimal"] {
        let out = by_name(name).unwrap().plan(&problem, &PlanOptions::default()).unwrap();
        let report = simulate(&sc, &out.trajectory, &SimulationSettings::default()).unwrap();
        let (f, tol) = (&report.figures, &report.tolerances);
        assert!(report.passed, "{name}: {}", report.failure_message());
        // the documented 100 Hz tolerances are no looser than the issue allows
        assert!(
            tol.max_base_rate <= 5e-8 && tol.attitude_drift <= 5e-7 && tol.capture_pos_err <= 2e-5
        );
        assert!(f.max_base_rate <= tol.max_base_rate && f.attitude_drift <= tol.attitude_drift);
    }
}

fn rpl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rpl"))
}

#[test]
fn simulate_catches_scaled_torques_and_a_changed_link_mass() {
    let tmp = TempDir::new().unwrap();
    let dir = tmp.path().join("nominal");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
    let st = rpl()
        .arg("plan")
        .arg(&scenario)
        .args(["--planner", "nominal", "--quiet", "--out"])
        .arg(&dir)
        .status()
        .unwrap();
    assert_eq!(st.code(), Some(0));
    let traj = dir.join("trajectory.csv");

    // the plan as written passes
    let ok = rpl()
        .arg("simulate")
        .arg(&scenario)
        .arg("--trajectory")
        .arg(&traj)
        .arg("--quiet")
        .output()
        .unwrap();
    assert_eq!(ok.status.code(), Some(0), "{}", String::from_utf8_lossy(&ok.stderr));
    let v = read_table(&dir.join("verification.csv")).unwrap();
    assert_eq!(
        v.headers,
        [
            "attitude_drift",
            "max_base_rate",
            "angular_momentum_drift",
            "linear_momentum_drift",
            "energy_balance_err",
            "capture_pos_err",
            "max_joint_deviation",
            "passed"
        ]
    );
    assert_eq!(v.rows.len(), 1);
    assert_eq!(v.rows[0][7], "true");

    // a link 1 % heavier than the plan assumed
    let heavier = rpl()
        .arg("simulate")
        .arg(&scenario)
        .arg("--trajectory")
        .arg(&traj)
        .args(["--quiet", "--set", "arms.0.links.1.mass=10.1", "--out"])
        .arg(tmp.path().join("heavier"))
        .output()
        .unwrap();
    assert_eq!(heavier.status.code(), Some(1));
    let err = String::from_utf8_lossy(&heavier.stderr);
    assert!(err.contains("verification_failed") && err.contains("exceeds its tolerance"), "{err}");

    // torques scaled by 1.01
    let mut plan = read_trajectory(&traj).unwrap();
    for s in &mut plan.samples {
        for t in s.parts_mut().tau.iter_mut() {
            *t *= 1.01;
        }
    }
    let scaled = tmp.path().join("scaled");
    std::fs::create_dir_all(&scaled).unwrap();
    std::fs::write(scaled.join("trajectory.csv"), trajectory_bytes(&plan).unwrap()).unwrap();
    let bad = rpl()
        .arg("simulate")
        .arg(&scenario)
        .arg("--trajectory")
        .arg(scaled.join("trajectory.csv"))
        .arg("--quiet")
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    let v = read_table(&scaled.join("verification.csv")).unwrap();
    assert_eq!(v.rows[0][7], "false");
}

#[test]
fn plan_verify_simulates_each_written_plan() {
    let tmp = TempDir::new().unwrap();
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
    let out = rpl()
        .arg("plan")
        .arg(&scenario)
        .args(["--verify", "--out"])
        .arg(tmp.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    for p in ["nominal", "local", "optimal"] {
        let v = read_table(&tmp.path().join(p).join("verification.csv")).unwrap();
        assert_eq!(v.rows[0][7], "true", "{p}");
        assert!(tmp.path().join(p).join("simulation.csv").exists());
    }
}

#[test]
fn simulate_and_plan_refuse_a_bad_out_before_any_work() {
    let tmp = TempDir::new().unwrap();
    let d = tmp.path();
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
    let planned = rpl()
        .current_dir(d)
        .arg("plan")
        .arg(&scenario)
        .args(["--planner", "nominal", "--quiet", "--set", "plan.samples=101", "--out", "p"])
        .status()
        .unwrap();
    assert_eq!(planned.code(), Some(0));
    std::fs::write(d.join("afile"), "not a folder").unwrap();
    std::fs::create_dir_all(d.join("sim/simulation.csv")).unwrap();
    std::os::unix::fs::symlink(d.join("nowhere"), d.join("dangle")).unwrap();
    let cases = [
        ("afile", "--out: afile is a file, where rpl needs a folder (choose another --out)"),
        (
            "sim",
            "--out: sim/simulation.csv is a folder, where rpl writes a file (remove it or choose \
             another --out)",
        ),
        (
            "dangle",
            "--out: dangle is a symbolic link to nothing, where rpl needs a folder (choose \
             another --out)",
        ),
    ];
    for (out, message) in cases {
        let simulated = rpl()
            .current_dir(d)
            .arg("simulate")
            .arg(&scenario)
            .args(["--trajectory", "p/trajectory.csv", "--quiet", "--out", out])
            .output()
            .unwrap();
        assert_eq!(simulated.status.code(), Some(2), "{out}");
        assert_eq!(String::from_utf8_lossy(&simulated.stderr), format!("error: {message}\n"));
    }
    assert!(!d.join("sim/verification.csv").exists() && !d.join("nowhere").exists());
    // `rpl plan` checks its outputs the same way
    let plan = rpl()
        .current_dir(d)
        .arg("plan")
        .arg(&scenario)
        .args(["--planner", "nominal", "--quiet", "--out", "dangle"])
        .output()
        .unwrap();
    assert_eq!(plan.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&plan.stderr), format!("error: {}\n", cases[2].1));
}
