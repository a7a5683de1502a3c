//! Rows dependent by construction (docs/spatial.md "Rows dependent by construction"): the paper
//! robot written as URDF has C's z task rows, Ĩ_bm's x and y rows and J_ω's x and y rows zero at
//! every configuration. They are found once and dropped, and the spatial code then reproduces
//! the planar figures of the paper scenario. The selection's tolerance is tested on both sides,
//! and a task along a dropped row is refused naming its key.

mod common;

use std::path::{Path, PathBuf};

use rpl::plan::{PlanOptions, PlanOutput, by_name};
use rpl::reactionless::{Problem, Rows};
use rpl::scenario::{self, Override, Scenario};
use tempfile::TempDir;

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)
}

fn load(path: &Path, sets: &[&str]) -> rpl::Result<Scenario> {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    scenario::load(path, &overrides)
}

fn plan(sc: &Scenario, planner: &str) -> PlanOutput {
    let problem = Problem::new(sc);
    problem.check_rows().expect("the task fits the rows");
    by_name(planner).unwrap().plan(&problem, &PlanOptions::default()).expect(planner)
}

/// The paper scenario as URDF in a folder, with arm 1's second joint axis tilted by `tilt` rad
/// about x (0: as shipped).
fn tilted(tilt: f64) -> (TempDir, PathBuf) {
    let dir = TempDir::new().unwrap();
    let urdf = std::fs::read_to_string(scenario_path("paper_urdf.urdf")).unwrap();
    let at = urdf.find("name=\"arm1_joint2\"").unwrap();
    let axis = "<axis xyz=\"0 0 1\"/>";
    let from = at + urdf[at..].find(axis).unwrap();
    let tilted = format!("<axis xyz=\"0 {:e} {:e}\"/>", -tilt.sin(), tilt.cos());
    let urdf = format!("{}{}{}", &urdf[..from], tilted, &urdf[from + axis.len()..]);
    std::fs::write(dir.path().join("paper_urdf.urdf"), urdf).unwrap();
    let toml = std::fs::read_to_string(scenario_path("paper_urdf.toml")).unwrap();
    std::fs::write(dir.path().join("paper_urdf.toml"), toml).unwrap();
    let path = dir.path().join("paper_urdf.toml");
    (dir, path)
}

fn rows_of(sc: &Scenario) -> Rows {
    Problem::new(sc).rows.as_ref().clone()
}

/// The selection: the four rows of C and the four components of ζ̇ that vanish for the paper
/// robot as URDF, and none for the planar paper robot or the 14-DOF spatial robot.
#[test]
fn the_rows_that_vanish_by_construction_are_found() {
    let urdf = load(&scenario_path("paper_urdf.toml"), &[]).unwrap();
    let rows = rows_of(&urdf);
    assert_eq!(rows.constraint(), &[0, 1, 3, 4, 8]);
    assert_eq!(rows.hand(), &[2, 5]);
    assert_eq!(rows.task_len(), 4);
    assert_eq!((rows.arm_rows(0), rows.arm_rows(1)), (0..2, 2..4));
    assert_eq!(
        rows.describe_dropped(),
        "arm 1's z task row, arm 2's z task row, the x row of I_bm, the y row of I_bm, zeta1, zeta2, \
         zeta4, zeta5"
    );
    assert_eq!(rows.expand_zeta(&[0.25, -0.5]), vec![0.0, 0.0, 0.25, 0.0, 0.0, -0.5]);
    assert_eq!(rows.reduce_zeta(&[0.0, 0.0, 0.25, 0.0, 0.0, -0.5]), vec![0.25, -0.5]);
    for name in ["paper.toml", "spatial_dual_arm.toml", "three_arms.toml", "four_links.toml"] {
        let sc = load(&scenario_path(name), &[]).unwrap();
        let rows = rows_of(&sc);
        assert!(rows.is_all(), "{name}: {}", rows.describe_dropped());
        assert_eq!(rows.describe_dropped(), "", "{name}");
    }
}

/// The planar-equivalence contract (docs/spatial.md): the paper robot as URDF, planned through
/// the spatial code, gives the planar figures: objective, ∫KE, actuator energy and peak power to
/// 1e-9 relative (nominal, local) and 1e-7 (optimal); the round-off figures to 1e-12 absolute.
/// The joint paths agree too, and the written ζ̇ has zero x and y components.
#[test]
fn the_paper_robot_as_urdf_reproduces_the_planar_figures() {
    let planar = load(&scenario_path("paper.toml"), &[]).unwrap();
    let spatial = load(&scenario_path("paper_urdf.toml"), &[]).unwrap();
    for (name, rtol) in [("nominal", 1e-9), ("local", 1e-9), ("optimal", 1e-7)] {
        let (a, b) = (plan(&planar, name), plan(&spatial, name));
        let (sa, sb) = (&a.summary, &b.summary);
        assert_eq!(sa.status, sb.status, "{name}");
        let rel = |x: Option<f64>, y: Option<f64>| {
            let (x, y) = (x.unwrap(), y.unwrap());
            (x - y).abs() / x.abs()
        };
        for (what, x, y) in [
            ("objective", sa.objective, sb.objective),
            ("ke_integral", sa.ke_integral, sb.ke_integral),
            ("actuator_energy", sa.actuator_energy, sb.actuator_energy),
            ("peak_power", sa.peak_power, sb.peak_power),
        ] {
            assert!(rel(x, y) <= rtol, "{name} {what}: {x:?} vs {y:?}");
        }
        for (what, x, y) in [
            ("max_base_rate", sa.max_base_rate, sb.max_base_rate),
            ("capture_pos_err", sa.capture_pos_err, sb.capture_pos_err),
            ("capture_vel_err", sa.capture_vel_err, sb.capture_vel_err),
        ] {
            assert!((x.unwrap() - y.unwrap()).abs() <= 1e-12, "{name} {what}: {x:?} vs {y:?}");
        }
        let (ra, rb) = (&a.trajectory.samples, &b.trajectory.samples);
        assert_eq!(ra.len(), rb.len());
        for (p, s) in ra.iter().zip(rb) {
            for (x, y) in p.q().iter().zip(s.q()) {
                assert!((x - y).abs() <= 1e-9, "{name} at t = {}: q {x} vs {y}", p.t);
            }
            assert_eq!(s.zeta().len(), 6);
            assert_eq!([s.zeta()[0], s.zeta()[1], s.zeta()[3], s.zeta()[4]], [0.0; 4], "{name}");
            assert!(
                (s.zeta()[2] - p.zeta()[0]).abs() <= 1e-9
                    && (s.zeta()[5] - p.zeta()[1]).abs() <= 1e-9
            );
        }
    }
}

/// The tolerance on both sides: a joint axis tilted by 1e-11 rad leaves rows that vanish to
/// well within it, so the selection is the untilted one and the plan is the planar one; tilted by
/// 1e-7 rad the z rows are real, and the robot, with more such rows of C than joints, is refused.
#[test]
fn the_dependence_tolerance_holds_on_both_sides() {
    let shipped = rows_of(&load(&scenario_path("paper_urdf.toml"), &[]).unwrap());
    let (_dir, path) = tilted(1e-11);
    let sc = load(&path, &[]).unwrap();
    assert_eq!(rows_of(&sc), shipped);
    let planar = plan(&load(&scenario_path("paper.toml"), &[]).unwrap(), "nominal");
    let near = plan(&sc, "nominal");
    let (x, y) = (planar.summary.ke_integral.unwrap(), near.summary.ke_integral.unwrap());
    assert!((x - y).abs() <= 1e-9 * x, "{x} vs {y}");

    let (_dir, path) = tilted(1e-7);
    let sc = load(&path, &[]).unwrap();
    let rows = rows_of(&sc);
    assert_eq!(rows.constraint(), &[0, 1, 2, 3, 4, 5, 6]);
    let err = Problem::new(&sc).check_rows().unwrap_err();
    assert_eq!(
        err.to_string(),
        "robot C = [J_v; I_bm] has 7 rows that are not dependent by construction, more than the robot's 6 \
         joints: C never has full row rank, so no joint motion moves the grasp points as asked and leaves \
         the base attitude alone"
    );
}

/// `rpl plan` refuses a task along a dropped row before planning (exit 2, nothing written),
/// naming the key: a grapple point off the plane the grasp points cannot leave, a capture
/// velocity out of it, a `plan.zeta` component about a vanishing row of J_ω.
#[test]
fn a_task_along_a_dropped_row_is_refused_naming_its_key() {
    let path = scenario_path("paper_urdf.toml");
    let cases = [
        (
            "target.grapple=[[2.0, 1.5, 0.25], [2.0, 0.5, 0.0]]",
            "target.grapple arm 1's grapple point is 2.500000e-1 m from its start along z, but no joint \
             motion moves its grasp point along z: the z task row of C vanishes or depends on the others at \
             every configuration (a row dependent by construction, docs/spatial.md)",
        ),
        (
            "target.capture_velocity=[[0.0, 0.0, 0.0], [0.0, 0.0, -0.01]]",
            "target.capture_velocity arm 2's capture velocity is -1.000000e-2 m/s along z (given, or w_t x \
             (g - c) from target.tumble_rate), but no joint motion moves its grasp point along z (a row \
             dependent by construction, docs/spatial.md)",
        ),
        (
            "plan.zeta=[0.0, 0.001, 0.0, 0.0, 0.0, 0.0]",
            "plan.zeta zeta2 = 0.001 asks hand 1 to turn about y, which no joint motion does (that row of \
             J_w vanishes at every configuration; docs/spatial.md): set it to 0",
        ),
    ];
    for (set, message) in cases {
        let sc = load(&path, &[set]).unwrap();
        let err = Problem::new(&sc).check_rows().unwrap_err();
        assert_eq!(err.to_string(), message, "{set}");
        let dir = TempDir::new().unwrap();
        let out = dir.path().join("out");
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_rpl"))
            .args(["plan", path.to_str().unwrap(), "--set", set, "--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{set}: {stderr}");
        assert_eq!(stderr.trim_end(), format!("error: {message}"), "{set}");
        assert!(common::files_under(&out).is_empty() && !out.exists(), "{set}");
    }
}
