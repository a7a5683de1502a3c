//! `rpl plot`: every expected figure is written, is SVG with one polyline per drawn curve (plus
//! its legend sample), carries its axis labels and legend names; PNG output is a PNG; the robot
//! figure's joint chain follows docs/model.md §1; a spatial plan's robot figure draws three
//! projections of the model's kinematics at the trajectory's base pose and joint angles.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use rpl::config::{PlotConfig, PlotFormat, Verbosity};
use rpl::model::Robot;
use rpl::model::spatial::algebra::rotation_of;
use rpl::model::spatial::{SpatialKinematics, SpatialModel};
use rpl::output::csv_io::{read_trajectory, trajectory_bytes};
use rpl::output::plot::{
    BUCKETS, FULL_SAMPLES, inertia_box, joint_positions, plot_dir, robot_figure, spatial_pose,
    trajectory_figures, trajectory_panels,
};
use rpl::scenario::Scenario;
use rpl::trajectory::{Sample, SampleParts, Trajectory};

/// 2 arms, 3 joints each, 101 samples over 30 s of smooth sines; `phase` tells planners apart.
fn synthetic(phase: f64) -> Trajectory {
    synthetic_rows(phase, 101)
}

/// [`synthetic`] with `rows` samples.
fn synthetic_rows(phase: f64, rows: usize) -> Trajectory {
    let (n, a, horizon) = (6, 2, 30.0);
    let samples = (0..rows)
        .map(|i| {
            let t = horizon * i as f64 / (rows - 1) as f64;
            let w = std::f64::consts::PI / horizon;
            let f = |k: usize, amp: f64| {
                amp * (w * t * (1.0 + 0.2 * k as f64) + phase + k as f64).sin()
            };
            let q: Vec<f64> = (0..n).map(|k| 0.5 + f(k, 0.8)).collect();
            let dq: Vec<f64> = (0..n).map(|k| f(k + 1, 0.05)).collect();
            let power: f64 = (0..n).map(|k| f(k, 0.2) * dq[k]).sum();
            Sample::from(SampleParts {
                t,
                q,
                dq,
                ddq: (0..n).map(|k| f(k + 2, 0.01)).collect(),
                tau: (0..n).map(|k| f(k + 3, 0.2)).collect(),
                zeta: (0..a).map(|k| f(k + 4, 0.03)).collect(),
                base: vec![
                    0.01 * f(0, 1.0),
                    0.01 * f(1, 1.0),
                    0.0,
                    1e-3 * f(2, 1.0),
                    1e-3 * f(3, 1.0),
                    1e-13 * f(4, 1.0),
                ],
                ee: (0..a)
                    .map(|k| {
                        let sgn = if k == 0 { 1.0 } else { -1.0 };
                        vec![
                            1.2 + 0.8 * t / horizon,
                            sgn * (0.9 - 0.4 * t / horizon),
                            f(k, 1.0),
                            f(k + 5, 0.04),
                            f(k + 6, 0.03),
                            f(k + 7, 0.02),
                        ]
                    })
                    .collect(),
                ke: 0.1 * (w * t).sin().powi(2) + 0.01 * phase,
                power,
                energy: 0.03 * t * (1.0 + phase),
            })
        })
        .collect();
    Trajectory { n_joints: n, n_arms: a, space: Default::default(), samples }
}

fn write_traj(dir: &Path, t: &Trajectory) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("trajectory.csv"), trajectory_bytes(t).unwrap()).unwrap();
}

/// A folder under the test target dir (kept after the run, for looking at the figures).
fn fresh(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("plot-tests").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The text contents of an SVG written by plotters (each `<text …>` element's content, trimmed).
fn svg_texts(s: &str) -> Vec<String> {
    s.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

/// Coloured polylines: the drawn curves and their legend samples (axis ticks are black).
fn curves(s: &str) -> usize {
    s.split("<polyline")
        .skip(1)
        .filter(|p| !p[..p.find('>').unwrap_or(p.len())].contains("stroke=\"#000000\""))
        .count()
}

/// Checks an SVG figure: well-formed enough, one coloured `<polyline` per curve and one per legend
/// sample, and each expected text (axis labels, legend names) present as a text element.
fn check_svg(p: &Path, n_curves: usize, texts: &[&str]) {
    let s = read(p);
    assert!(s.starts_with("<svg"), "{} does not start with <svg", p.display());
    assert!(s.trim_end().ends_with("</svg>"), "{} is not closed", p.display());
    assert_eq!(s.matches("<text").count(), s.matches("</text>").count());
    assert_eq!(curves(&s), 2 * n_curves, "{}: coloured polylines", p.display());
    let found = svg_texts(&s);
    for t in texts {
        assert!(found.iter().any(|f| f == t), "{}: no text {t:?} in {found:?}", p.display());
    }
}

fn expect_trajectory_figures(dir: &Path) {
    check_svg(
        &dir.join("velocities.svg"),
        4,
        &["t (s)", "velocity (m/s)", "ee1_vx", "ee1_vy", "ee2_vx", "ee2_vy"],
    );
    check_svg(
        &dir.join("zeta.svg"),
        4,
        &["t (s)", "rate (rad/s)", "zeta1", "zeta2", "ee1_rate", "ee2_rate"],
    );
    check_svg(
        &dir.join("base_rate.svg"),
        1,
        &["t (s)", "base rate (1e-14 rad/s)", "base_rate", "10", "0"],
    );
    check_svg(&dir.join("energy.svg"), 2, &["t (s)", "energy (J)", "ke", "energy"]);
    check_svg(&dir.join("power.svg"), 1, &["t (s)", "power (W)", "power"]);
    check_svg(
        &dir.join("joints.svg"),
        12,
        &["t (s)", "joint angle (rad)", "joint rate (rad/s)", "q1", "q6", "dq1", "dq6"],
    );
}

#[test]
fn plots_one_trajectory_folder() {
    let d = fresh("single");
    write_traj(&d, &synthetic(0.0));
    let report = plot_dir(&d, PlotFormat::Svg).unwrap();
    assert_eq!(report.written.len(), 6);
    expect_trajectory_figures(&d);
    // no scenario.toml: robot skipped with a note, no comparison figures
    assert!(report.notes.iter().any(|n| n.contains("robot.svg skipped")), "{:?}", report.notes);
    assert!(!d.join("robot.svg").exists() && !d.join("compare_ke.svg").exists());
    // the panels list names what the figures hold
    let panels = trajectory_panels(&synthetic(0.0));
    let stems: Vec<&str> = panels.iter().map(|p| p.0).collect();
    assert_eq!(stems, ["velocities", "zeta", "base_rate", "energy", "power", "joints"]);
}

#[test]
fn plots_several_planners_with_comparison_figures() {
    let d = fresh("all");
    for (i, p) in ["optimal", "nominal", "local"].iter().enumerate() {
        write_traj(&d.join(p), &synthetic(i as f64 * 0.7));
    }
    std::fs::write(d.join("summary.csv"), "not read by plot\n").unwrap();
    let report = plot_dir(&d, PlotFormat::Svg).unwrap();
    assert_eq!(report.written.len(), 3 * 6 + 3);
    for p in ["nominal", "local", "optimal"] {
        expect_trajectory_figures(&d.join(p));
    }
    check_svg(
        &d.join("compare_ke.svg"),
        3,
        &["kinetic energy (J)", "t (s)", "nominal", "local", "optimal"],
    );
    check_svg(
        &d.join("compare_power.svg"),
        3,
        &["t (s)", "power (W)", "nominal", "local", "optimal"],
    );
    check_svg(
        &d.join("compare_energy.svg"),
        3,
        &["t (s)", "actuator energy (J)", "nominal", "local", "optimal"],
    );
    // planners in their usual order in the legend
    let texts = svg_texts(&read(&d.join("compare_ke.svg")));
    let at = |name: &str| texts.iter().position(|t| t == name).unwrap();
    assert!(at("nominal") < at("local") && at("local") < at("optimal"));
}

#[test]
fn png_output_is_png() {
    let d = fresh("png");
    write_traj(&d.join("nominal"), &synthetic(0.0));
    write_traj(&d.join("local"), &synthetic(1.0));
    let report = plot_dir(&d, PlotFormat::Png).unwrap();
    assert_eq!(report.written.len(), 2 * 6 + 3);
    for p in &report.written {
        assert_eq!(p.extension().unwrap(), "png");
        let bytes = std::fs::read(p).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", p.display());
        assert!(bytes.len() > 5000, "{} looks empty", p.display());
    }
    assert!(d.join("compare_energy.png").exists());
    // leftover temporaries: none
    for e in std::fs::read_dir(&d).unwrap() {
        assert!(!e.unwrap().file_name().to_string_lossy().starts_with('.'));
    }
}

#[test]
fn a_folder_without_trajectories_is_bad_input() {
    let d = fresh("empty");
    std::fs::write(d.join("summary.csv"), "a\n1\n").unwrap();
    let e = plot_dir(&d, PlotFormat::Svg).unwrap_err();
    assert!(e.is_bad_input() && e.to_string().contains("no trajectory.csv"), "{e}");
    assert!(plot_dir(&d.join("missing"), PlotFormat::Svg).unwrap_err().is_bad_input());
    // an unreadable trajectory is bad input and nothing is written
    std::fs::write(d.join("trajectory.csv"), "t,q1\n0,1\n").unwrap();
    assert!(plot_dir(&d, PlotFormat::Svg).unwrap_err().is_bad_input());
    assert!(!d.join("velocities.svg").exists());
    // through the binary: exit 2, no panic
    let out = Command::new(env!("CARGO_BIN_EXE_rpl")).arg("plot").arg(&d).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
}

#[test]
fn the_command_and_binary_plot() {
    let d = fresh("cmd");
    write_traj(&d, &synthetic(0.0));
    let cfg = PlotConfig { dir: d.clone(), format: PlotFormat::Svg, verbosity: Verbosity::Quiet };
    rpl::commands::plot::run(&cfg).unwrap();
    assert!(d.join("joints.svg").exists());
    let out = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(["plot", "--format", "png"])
        .arg(&d)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("velocities.png"));
    assert!(String::from_utf8_lossy(&out.stderr).contains("robot.png skipped"));
}

fn scenario() -> Scenario {
    let mut sc = common::paper();
    sc.name = "paper".into();
    sc.plan.samples = 101;
    sc
}

#[test]
fn joint_chain_follows_physics_section_1() {
    let sc = scenario();
    let mut s = synthetic(0.0).samples[0].clone();
    let half_pi = std::f64::consts::FRAC_PI_2;
    // base at (1, 2) turned by 90°: mount (0.5, 0.5) lands at (0.5, 2.5)
    let row = s.parts_mut();
    row.base[..3].copy_from_slice(&[1.0, 2.0, half_pi]);
    row.q.copy_from_slice(&[0.0, half_pi, 0.0, 0.0, 0.0, 0.0]);
    let j = joint_positions(sc.robot.planar().unwrap(), &s);
    assert_eq!(j.len(), 2);
    assert_eq!(j[0].len(), 4);
    let close =
        |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).abs() < 1e-12 && (p[1] - q[1]).abs() < 1e-12;
    assert!(close(j[0][0], [0.5, 2.5]), "{:?}", j[0]);
    assert!(close(j[0][1], [0.5, 3.5]), "{:?}", j[0]); // link 1 along φ0 = 90°
    assert!(close(j[0][2], [-0.5, 3.5]), "{:?}", j[0]); // link 2 at 180°
    assert!(close(j[0][3], [-1.5, 3.5]), "{:?}", j[0]);
    // arm 2 uses its own joints (offset 3): mount (0.5, -0.5) → (1.5, 2.5), straight up
    assert!(close(j[1][0], [1.5, 2.5]) && close(j[1][3], [1.5, 5.5]), "{:?}", j[1]);
    // a mount angle adds to every link of that arm
    let mut sc2 = sc.clone();
    sc2.robot.planar_mut().unwrap().arms[1].mount_angle = -half_pi;
    let j = joint_positions(sc2.robot.planar().unwrap(), &s);
    assert!(close(j[1][3], [4.5, 2.5]), "{:?}", j[1]);
}

#[test]
fn robot_figure_draws_base_arms_paths_and_target() {
    let d = fresh("robot");
    let sc = scenario();
    let mut t = synthetic(0.0);
    for s in &mut t.samples {
        s.parts_mut().q.copy_from_slice(&sc.initial.joint_angles);
    }
    let path = d.join("robot.svg");
    robot_figure(&sc, &t, &path, PlotFormat::Svg).unwrap();
    // 2 base squares + 2 arms × 2 poses + 2 end-effector paths = 8 curves
    check_svg(
        &path,
        8,
        &[
            "x (m)",
            "y (m)",
            "base t=0",
            "base t=30",
            "arm1 t=0",
            "arm2 t=30",
            "ee1 path",
            "ee2 path",
            "arm1 joints",
            "target centre",
            "grapple points",
        ],
    );
    let s = read(&path);
    // joint markers: 2 arms × 4 joints × 2 poses + 2 legend samples
    assert_eq!(s.matches("<circle").count(), 2 * 4 * 2 + 2);
    robot_figure(&sc, &t, &d.join("robot.png"), PlotFormat::Png).unwrap();
    assert_eq!(&std::fs::read(d.join("robot.png")).unwrap()[..4], b"\x89PNG");
    // a scenario that does not fit the trajectory is bad input
    let mut t3 = t.clone();
    t3.n_joints = 5;
    let e = robot_figure(&sc, &t3, &d.join("bad.svg"), PlotFormat::Svg).unwrap_err();
    assert!(e.is_bad_input() && e.to_string().contains("6 joints"), "{e}");
    assert!(!d.join("bad.svg").exists());
}

#[test]
fn plots_the_paper_scenario_planned_by_rpl() {
    let d = fresh("paper");
    let st = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .arg("plan")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml"))
        .args(["--quiet", "--set", "plan.samples=301", "--out"])
        .arg(&d)
        .status()
        .unwrap();
    assert_eq!(st.code(), Some(0));
    let report = plot_dir(&d, PlotFormat::Svg).unwrap();
    // 7 figures per planner (6 panels + the robot, since rpl plan saved scenario.toml) + 3 comparisons
    assert_eq!(report.written.len(), 3 * 7 + 3, "{:?}", report.written);
    for p in ["nominal", "local", "optimal"] {
        let dir = d.join(p);
        check_svg(&dir.join("velocities.svg"), 4, &["t (s)", "velocity (m/s)", "ee1_vx", "ee2_vy"]);
        check_svg(
            &dir.join("zeta.svg"),
            4,
            &["t (s)", "rate (rad/s)", "zeta1", "zeta2", "ee1_rate", "ee2_rate"],
        );
        // ω0 at round-off: drawn in units of its power of ten
        check_svg(&dir.join("base_rate.svg"), 1, &["t (s)", "base_rate"]);
        let texts = svg_texts(&read(&dir.join("base_rate.svg")));
        let scaled = |t: &&String| t.starts_with("base rate (1e-1") && t.ends_with(" rad/s)");
        assert!(texts.iter().any(|t| scaled(&t)), "{p}: {texts:?}");
        check_svg(&dir.join("energy.svg"), 2, &["t (s)", "energy (J)", "ke", "energy"]);
        check_svg(&dir.join("power.svg"), 1, &["t (s)", "power (W)", "power"]);
        check_svg(
            &dir.join("joints.svg"),
            12,
            &["joint angle (rad)", "joint rate (rad/s)", "q1", "dq6"],
        );
        // Fig. 1: base, both arms at t = 0 and at capture, both end-effector paths
        check_svg(
            &dir.join("robot.svg"),
            8,
            &[
                "x (m)",
                "y (m)",
                "base t=0",
                "arm1 t=30",
                "arm2 t=0",
                "ee1 path",
                "ee2 path",
                "grapple points",
                "target centre",
            ],
        );
    }
    check_svg(&d.join("compare_ke.svg"), 3, &["kinetic energy (J)", "nominal", "local", "optimal"]);
    check_svg(&d.join("compare_power.svg"), 3, &["power (W)", "nominal", "local", "optimal"]);
    check_svg(
        &d.join("compare_energy.svg"),
        3,
        &["actuator energy (J)", "nominal", "local", "optimal"],
    );
}

fn spatial_dual_arm() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/spatial_dual_arm.toml");
    let mut sc = rpl::scenario::load(&path, &[]).unwrap();
    sc.plan.samples = 301;
    sc
}

fn spatial_model(sc: &Scenario) -> &SpatialModel {
    match &sc.robot {
        Robot::Spatial(model) => model,
        Robot::Planar(_) => panic!("spatial_dual_arm.toml is spatial"),
    }
}

/// The local plan of the shipped 14-DOF capture, 301 samples, through the library.
fn spatial_plan(sc: &Scenario) -> Trajectory {
    let problem = rpl::reactionless::Problem::new(sc);
    let planner = rpl::plan::by_name("local").unwrap();
    planner.plan(&problem, &rpl::plan::PlanOptions::default()).unwrap().trajectory
}

/// The spatial pose is the model's forward kinematics at the sample's base attitude and joint
/// angles, placed at the sample's root frame origin: its last point per arm is the plan's own
/// grasp point column, and at t = 0 joint 1 of each arm sits where the URDF mounts it.
#[test]
fn spatial_pose_is_the_models_kinematics_at_the_samples_base_pose() {
    let sc = spatial_dual_arm();
    let model = spatial_model(&sc);
    let t = spatial_plan(&sc);
    assert_eq!(t.samples.len(), 301);
    for s in [&t.samples[0], &t.samples[150], &t.samples[300]] {
        let pose = spatial_pose(model, s);
        assert_eq!(pose.origin, [s.base()[0], s.base()[1], s.base()[2]]);
        let q = [s.base()[3], s.base()[4], s.base()[5], s.base()[6]];
        let rotation = rotation_of(q);
        for (r, row) in pose.rotation.iter().enumerate() {
            for (c, x) in row.iter().enumerate() {
                assert!((x - rotation[r][c]).abs() < 1e-15, "t = {}: R[{r}][{c}]", s.t);
            }
        }
        let kin = SpatialKinematics::<f64>::new(model, &rotation, s.q());
        assert_eq!(pose.arms.len(), 2);
        for (k, arm) in pose.arms.iter().enumerate() {
            assert_eq!(arm.len(), 7 + 1, "7 joints and the grasp point");
            for (i, p) in arm[..7].iter().enumerate() {
                let want = kin.joint[model.arms[k].offset + i];
                for a in 0..3 {
                    assert!((p[a] - (pose.origin[a] + want[a])).abs() < 1e-15, "joint {i}");
                }
            }
            // the grasp point is the trajectory's ee{k}_x, _y, _z
            for a in 0..3 {
                let (got, want) = (arm[7][a], s.ee(k)[a]);
                assert!(
                    (got - want).abs() < 1e-12,
                    "t = {}: ee{} {a}: {got} vs {want}",
                    s.t,
                    k + 1
                );
            }
        }
    }
    // t = 0: the base at base.position (the origin) unrotated, each joint 1 at the plate's
    // origin (0.6, 0, 0.1) plus the joint's <origin> (0.02, ±0.35, 0.1)
    let start = spatial_pose(model, &t.samples[0]);
    for (k, y) in [(0, 0.35), (1, -0.35)] {
        let p = start.arms[k][0];
        let want = [0.62, y, 0.2];
        assert!((0..3).all(|a| (p[a] - want[a]).abs() < 1e-12), "arm {}: {p:?}", k + 1);
    }
    assert!(start.origin.iter().all(|x| x.abs() < 1e-12), "{:?}", start.origin);
    // the base is reactionless: at capture its attitude is still the identity
    let end = spatial_pose(model, &t.samples[300]);
    for (r, row) in end.rotation.iter().enumerate() {
        for (c, x) in row.iter().enumerate() {
            let want = if r == c { 1.0 } else { 0.0 };
            assert!((x - want).abs() < 1e-12, "R[{r}][{c}] = {x}");
        }
    }
}

/// The base's box has the base body's mass and the diagonal of its inertia tensor: the bus of
/// spatial_dual_arm.urdf ("about 1.2 m × 1.0 m × 1.2 m") with its interface plate.
#[test]
fn the_base_box_has_the_base_bodys_inertia() {
    let sc = spatial_dual_arm();
    let base = &spatial_model(&sc).bodies[0];
    let b = inertia_box(base);
    assert_eq!(b.center, base.com);
    let m = base.mass;
    assert_eq!(m, 500.0);
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let moment = m * (b.sides[j].powi(2) + b.sides[k].powi(2)) / 12.0;
        assert!((moment - base.inertia[i][i]).abs() < 1e-9 * moment, "I_{i}{i}");
    }
    let want = [1.2, 1.0, 1.2];
    assert!((0..3).all(|i| (b.sides[i] - want[i]).abs() < 0.1), "{:?}", b.sides);
}

/// Coloured polylines of one stroke colour (`#RRGGBB`) in an SVG.
fn polylines_of(s: &str, colour: &str) -> usize {
    let stroke = format!("stroke=\"{colour}\"");
    s.split("<polyline")
        .skip(1)
        .filter(|p| p[..p.find('>').unwrap_or(p.len())].contains(&stroke))
        .count()
}

/// `rpl plot` of a spatial plan folder draws the robot figure next to the time-series ones: the
/// three projections with their axes, every legend entry, the base box's visible edges, each
/// arm in every panel and every joint marker.
#[test]
fn plots_a_spatial_plan_in_three_projections() {
    let d = fresh("spatial");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/spatial_dual_arm.toml");
    let st = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .arg("plan")
        .arg(&file)
        .args(["--quiet", "--planner", "local", "--set", "plan.samples=301", "--out"])
        .arg(&d)
        .status()
        .unwrap();
    assert_eq!(st.code(), Some(0));
    let report = plot_dir(&d, PlotFormat::Svg).unwrap();
    assert!(report.notes.is_empty(), "{:?}", report.notes);
    assert_eq!(report.written.len(), 7, "{:?}", report.written);
    let path = d.join("robot.svg");
    assert!(report.written.contains(&path));
    let s = read(&path);
    assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
    assert!(s.len() > 40_000, "{} bytes", s.len());
    let texts = svg_texts(&s);
    for t in [
        "Robot and target: spatial_dual_arm",
        "x–y (along −z)",
        "x–z (along +y)",
        "y–z (along −x)",
        "x (m)",
        "y (m)",
        "z (m)",
        "base t=0",
        "base t=30",
        "base x axis",
        "base y axis",
        "base z axis",
        "base origin",
        "arm1 t=0",
        "arm1 t=30",
        "arm2 t=0",
        "arm2 t=30",
        "arm1 joints",
        "arm2 joints",
        "ee1 path",
        "ee2 path",
        "target centre",
        "grapple points",
    ] {
        assert!(texts.iter().any(|f| f == t), "no text {t:?} in {texts:?}");
    }
    // the base box at capture (#3C3C3C): the base stays unrotated, so in each panel the 4 edges
    // along the viewing direction project to points and 8 are drawn; plus the legend sample
    assert_eq!(polylines_of(&s, "#3C3C3C"), 3 * 8 + 1);
    // each arm at capture in all three panels (a fold seen edge-on splits it) and the legend
    assert!(polylines_of(&s, "#1F77B4") >= 4 && polylines_of(&s, "#FF7F0E") >= 4);
    // joint markers: 2 arms × (7 joints + grasp point) × 2 poses, and the base origin at both
    // times, in 3 panels, and 3 legend dots
    assert_eq!(s.matches("<circle").count(), 3 * (2 * 8 * 2 + 2) + 3);
    // a PNG of the same
    let sc = rpl::scenario::from_str(&read(&d.join("scenario.toml")), "x", &path, &[]).unwrap();
    let t = rpl::output::csv_io::read_trajectory(&d.join("trajectory.csv")).unwrap();
    robot_figure(&sc, &t, &d.join("robot.png"), PlotFormat::Png).unwrap();
    let png = std::fs::read(d.join("robot.png")).unwrap();
    assert!(&png[..4] == b"\x89PNG" && png.len() > 40_000, "{} bytes", png.len());
    // a scenario that does not fit the trajectory is bad input, and nothing is written
    let e = robot_figure(&sc, &synthetic(0.0), &d.join("bad.svg"), PlotFormat::Svg).unwrap_err();
    let want = "describes a spatial robot, but the trajectory has the columns of a planar one";
    assert!(e.is_bad_input() && e.to_string().contains(want), "{e}");
    let mut t7 = t.clone();
    t7.n_joints = 7;
    let e = robot_figure(&sc, &t7, &d.join("bad.svg"), PlotFormat::Svg).unwrap_err();
    assert!(e.is_bad_input() && e.to_string().contains("describes 14 joints on 2 arms"), "{e}");
    let e = robot_figure(&scenario(), &t, &d.join("bad.svg"), PlotFormat::Svg).unwrap_err();
    assert!(e.to_string().contains("describes a planar robot"), "{e}");
    assert!(!d.join("bad.svg").exists());
}

/// The (x, y) pixels of the polylines stroked in `colour` (e.g. `#1F77B4`), the longest first.
fn polyline_points(svg: &str, colour: &str) -> Vec<Vec<(i64, i64)>> {
    let mut out: Vec<Vec<(i64, i64)>> = svg
        .split("<polyline")
        .skip(1)
        .filter(|p| p[..p.find('>').unwrap_or(p.len())].contains(&format!("stroke=\"{colour}\"")))
        .map(|p| {
            let at = p.find("points=\"").unwrap() + 8;
            let pts = &p[at..at + p[at..].find('"').unwrap()];
            pts.split_whitespace()
                .map(|xy| {
                    let (x, y) = xy.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect()
        })
        .collect();
    out.sort_by_key(|p| std::cmp::Reverse(p.len()));
    out
}

#[test]
fn up_to_full_samples_the_figures_are_those_of_the_whole_trajectory() {
    let d = fresh("full-samples");
    let t = synthetic_rows(0.3, FULL_SAMPLES);
    write_traj(&d, &t);
    plot_dir(&d, PlotFormat::Svg).unwrap();
    let whole = trajectory_figures(
        &read_trajectory(&d.join("trajectory.csv")).unwrap(),
        &d,
        PlotFormat::Svg,
    )
    .unwrap();
    assert_eq!(whole.len(), 6);
    for f in whole {
        assert!(std::fs::read(&f.path).unwrap() == f.bytes, "{} differs", f.path.display());
    }
}

#[test]
fn a_long_plan_is_drawn_as_envelopes_that_keep_a_one_sample_peak() {
    let d = fresh("long-plan");
    let rows = 3 * FULL_SAMPLES + 1;
    let mut spiky = synthetic_rows(0.0, rows);
    spiky.samples[7777].ke = 5.0;
    write_traj(&d.join("nominal"), &spiky);
    write_traj(&d.join("local"), &synthetic_rows(0.5, rows));
    plot_dir(&d, PlotFormat::Svg).unwrap();
    for dir in [d.join("nominal"), d.join("local")] {
        expect_trajectory_figures(&dir);
    }
    // the ke curve (the first colour) of the spiky plan, and the nominal curve of compare_ke
    for (file, colour) in [("nominal/energy.svg", "#1F77B4"), ("compare_ke.svg", "#1F77B4")] {
        let svg = read(&d.join(file));
        let curve = &polyline_points(&svg, colour)[0];
        assert!(curve.len() > BUCKETS / 2 && curve.len() <= 4 * BUCKETS, "{file}: {}", curve.len());
        let top = curve.iter().map(|p| p.1).min().unwrap();
        let mut ys: Vec<i64> = curve.iter().map(|p| p.1).collect();
        ys.sort();
        let median = ys[ys.len() / 2];
        // the peak is drawn, by its own point only: one sample of 12289 reaches it
        assert!(median - top > 300, "{file}: top {top}, median {median}");
        assert_eq!(curve.iter().filter(|p| p.1 < median - 300).count(), 1, "{file}");
        // t runs over the whole plan: the curve starts and ends where the time axis does
        let (x0, x1) = (curve[0].0, curve[curve.len() - 1].0);
        assert!(curve.iter().all(|p| p.0 >= x0 && p.0 <= x1) && x1 - x0 > 800, "{file}");
    }
    // the other plan has no peak, and both are in compare_ke
    let svg = read(&d.join("compare_ke.svg"));
    assert!(svg_texts(&svg).iter().any(|t| t == "local"));
}

#[test]
fn a_long_plans_bad_field_is_reported_as_when_read_whole() {
    let d = fresh("long-bad");
    let t = synthetic_rows(0.0, 2 * FULL_SAMPLES);
    let text = String::from_utf8(trajectory_bytes(&t).unwrap()).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let last = lines.len() - 1;
    lines[last] = lines[last].replacen(',', ",x", 1);
    std::fs::write(d.join("trajectory.csv"), lines.join("\n") + "\n").unwrap();
    let whole = read_trajectory(&d.join("trajectory.csv")).unwrap_err().to_string();
    assert!(whole.contains(&format!("line {}, column q1", last + 1)), "{whole}");
    assert_eq!(plot_dir(&d, PlotFormat::Svg).unwrap_err().to_string(), whole);
    // a ragged row after it is reported first, by both
    lines.push("1,2".into());
    std::fs::write(d.join("trajectory.csv"), lines.join("\n") + "\n").unwrap();
    let whole = read_trajectory(&d.join("trajectory.csv")).unwrap_err().to_string();
    assert!(whole.contains("fields, but the header has"), "{whole}");
    assert_eq!(plot_dir(&d, PlotFormat::Svg).unwrap_err().to_string(), whole);
}

/// [`synthetic_rows`] with 3,001 samples whose base rate is round-off noise of about 1e-17 rad/s,
/// alternating in sign from sample to sample, as a planned reactionless base rate is.
fn roundoff_base_rate() -> Trajectory {
    let mut t = synthetic_rows(0.0, 3001);
    for (i, s) in t.samples.iter_mut().enumerate() {
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        s.parts_mut().base[5] = sign * 3e-17 * (1.0 + (0.37 * i as f64).sin());
    }
    t
}

/// The y-axis tick labels of a one-panel figure: the right-aligned texts left of the plotting area.
fn y_ticks(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter(|t| t[..t.find('>').unwrap_or(0)].contains("text-anchor=\"end\""))
        .filter_map(|t| {
            let x: f64 = t.split("x=\"").nth(1)?.split('"').next()?.parse().ok()?;
            let body = &t[t.find('>')? + 1..];
            let text = body[..body.find("</text>")?].trim().to_string();
            (x < 100.0).then_some(text)
        })
        .collect()
}

#[test]
fn a_base_rate_at_round_off_is_drawn_in_units_of_its_power_of_ten() {
    let d = fresh("roundoff-svg");
    write_traj(&d.join("nominal"), &roundoff_base_rate());
    plot_dir(&d, PlotFormat::Svg).unwrap();
    let svg = read(&d.join("nominal/base_rate.svg"));
    // plotters gives an axis spanning less than f64::EPSILON a single tick; in units of 1e-17
    // the axis has its ticks again, at whole numbers
    assert!(svg_texts(&svg).iter().any(|t| t == "base rate (1e-17 rad/s)"));
    let ticks = y_ticks(&svg);
    assert!(ticks.len() >= 5, "y ticks {ticks:?}");
    assert!(ticks.iter().any(|t| t == "0"), "y ticks {ticks:?}");
    for t in &ticks {
        assert!(t.parse::<i64>().is_ok(), "y tick {t:?} of {ticks:?}");
    }
    // values that are not tiny keep their unit
    let power = read(&d.join("nominal/power.svg"));
    assert!(svg_texts(&power).iter().any(|t| t == "power (W)"));
    assert!(y_ticks(&power).len() >= 3);
}

#[test]
fn a_png_curve_that_zigzags_at_round_off_stays_inside_its_chart() {
    let d = fresh("roundoff-png");
    write_traj(&d.join("nominal"), &roundoff_base_rate());
    plot_dir(&d, PlotFormat::Png).unwrap();
    let bytes = std::fs::read(d.join("nominal/base_rate.png")).unwrap();
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height, info.color_type), (1000, 520, png::ColorType::Rgb));
    // the curve's colour (the first of tab10) outside the plotting area: above it is the caption
    // band, below it the x axis's ticks and label, left of it the y axis's. The plotting area of a
    // 1000 × 520 panel (margin 12, caption 22 px, label areas 48 and 90 px) is x 102..988,
    // y 39..460.
    let blue = |x: usize, y: usize| {
        let p = &buf[(y * 1000 + x) * 3..][..3];
        p == [31, 119, 180]
    };
    let mut inside = 0;
    for y in 0..520 {
        for x in 0..1000 {
            if blue(x, y) {
                let within = (100..=990).contains(&x) && (37..=462).contains(&y);
                assert!(within, "a curve pixel at ({x}, {y}), outside the plotting area");
                inside += 1;
            }
        }
    }
    assert!(inside > 10_000, "the curve is drawn ({inside} pixels)");
}

#[test]
fn values_beyond_any_span_are_drawn_in_units_and_far_positions_are_bad_input() {
    // q1 alternating ±9e307 rad: the span overflows f64 (plotters' tick layout would never end)
    let mut t = synthetic(0.0);
    for (i, s) in t.samples.iter_mut().enumerate() {
        s.parts_mut().q[0] = if i % 2 == 0 { 9e307 } else { -9e307 };
    }
    let d = fresh("huge");
    write_traj(&d.join("nominal"), &t);
    plot_dir(&d, PlotFormat::Svg).unwrap();
    let joints = read(&d.join("nominal/joints.svg"));
    assert!(svg_texts(&joints).iter().any(|t| t == "joint angle (1e307 rad)"));
    // an end-effector 9e307 m away: the robot figure cannot be drawn at one scale; exit 2
    let mut t = synthetic(0.0);
    t.samples[7].parts_mut().ee[0] = 9e307;
    let d = fresh("far");
    write_traj(&d, &t);
    std::fs::write(d.join("scenario.toml"), read(Path::new("scenarios/paper.toml"))).unwrap();
    let e = plot_dir(&d, PlotFormat::Png).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    let want = format!(
        "{}: the robot figure would draw a point 9.0e307 m from the origin (more than 1e15 m): \
         its positions are not a robot's",
        d.join("trajectory.csv").display()
    );
    assert_eq!(e.to_string(), want);
}

#[test]
fn a_time_that_goes_back_is_bad_input_naming_its_line() {
    for rows in [101, FULL_SAMPLES + 10] {
        let mut t = synthetic_rows(0.0, rows);
        // sample 4 (line 6 of trajectory.csv) at the time of sample 2
        t.samples[4].t = t.samples[2].t;
        let d = fresh(&format!("backwards-{rows}"));
        write_traj(&d.join("nominal"), &t);
        let e = plot_dir(&d, PlotFormat::Svg).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        let path = d.join("nominal/trajectory.csv");
        let t2 = rpl::output::csv_io::format_f64(t.samples[2].t);
        let want = format!("{}: line 6: times must increase strictly (t = {t2})", path.display());
        assert_eq!(e.to_string(), want);
        assert!(!d.join("nominal/energy.svg").exists(), "nothing written");
    }
}
