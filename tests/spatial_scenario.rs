//! URDF scenarios (docs/scenario.md "URDF scenarios", src/scenario/spatial.rs): the two shipped
//! spatial scenarios load with the robots their files describe, and a bad-input corpus where
//! every error is exact, names its key or file, and makes `rpl plan` exit 2 writing nothing.

mod common;
use common::files_under;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use rpl::Error;
use rpl::model::Kinematics;
use rpl::scenario::spatial::quaternion_matrix;
use rpl::scenario::urdf::{Mat3, Pose, UrdfRobot};
use rpl::scenario::{self, AnyScenario, Override, Scenario, SpatialScenario};
use tempfile::TempDir;

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)
}

fn spatial(name: &str, sets: &[&str]) -> SpatialScenario {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    match scenario::load_any(&scenario_path(name), &overrides).unwrap() {
        AnyScenario::Spatial(s) => s,
        AnyScenario::Planar(s) => panic!("{name} loaded as planar: {}", s.name),
    }
}

fn planar(name: &str) -> Scenario {
    scenario::load(&scenario_path(name), &[]).unwrap()
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The rotation by `angle` about the unit `axis` (Rodrigues).
fn axis_rotation(axis: [f64; 3], angle: f64) -> Mat3 {
    let [x, y, z] = axis;
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    [
        [c + x * x * t, x * y * t - z * s, x * z * t + y * s],
        [y * x * t + z * s, c + y * y * t, y * z * t - x * s],
        [z * x * t - y * s, z * y * t + x * s, c + z * z * t],
    ]
}

/// Forward kinematics from the URDF's own joints (independent of the scenario layer's reach
/// check): the frame of every link in W, at base pose `base` and joint angles `theta` (θ order).
fn link_frames(robot: &UrdfRobot, base: Pose, theta: &[f64]) -> Vec<Pose> {
    let order = robot.joint_order();
    let mut frames = vec![None; robot.links.len()];
    frames[robot.base] = Some(base);
    while frames.iter().any(Option::is_none) {
        for (j, joint) in robot.joints.iter().enumerate() {
            if let (Some(parent), None) = (frames[joint.parent], frames[joint.child]) {
                let mut frame = parent.compose(&joint.origin);
                if let Some(i) = order.iter().position(|&o| o == j) {
                    let turn =
                        Pose { rotation: axis_rotation(joint.axis, theta[i]), ..Pose::IDENTITY };
                    frame = frame.compose(&turn);
                }
                frames[joint.child] = Some(frame);
            }
        }
    }
    frames.into_iter().map(Option::unwrap).collect()
}

fn base_pose(s: &SpatialScenario) -> Pose {
    Pose {
        rotation: quaternion_matrix(s.initial.base_orientation),
        translation: s.initial.base_position,
    }
}

/// Each arm's grasp point at t = 0.
fn grasp_points(s: &SpatialScenario) -> Vec<[f64; 3]> {
    let frames = link_frames(&s.robot, base_pose(s), &s.initial.joint_angles);
    s.robot.arms.iter().zip(&s.tip_offsets).map(|(arm, off)| frames[arm.tip].apply(*off)).collect()
}

/// Each arm's reach: its joint-to-joint segments and the grasp point's distance from its last
/// joint, summed (measured on the link frames at θ = 0, which leaves the lengths unchanged).
fn reaches(s: &SpatialScenario) -> Vec<f64> {
    let theta = vec![0.0; s.initial.joint_angles.len()];
    let frames = link_frames(&s.robot, Pose::IDENTITY, &theta);
    let joint_at = |j: usize| frames[s.robot.joints[j].child].translation;
    s.robot
        .arms
        .iter()
        .zip(&s.tip_offsets)
        .map(|(arm, off)| {
            let mut points: Vec<[f64; 3]> = arm.joints.iter().map(|&j| joint_at(j)).collect();
            points.push(frames[arm.tip].apply(*off));
            points.windows(2).map(|w| norm(sub(w[1], w[0]))).sum()
        })
        .collect()
}

fn joint1(s: &SpatialScenario, k: usize) -> [f64; 3] {
    let frames = link_frames(&s.robot, base_pose(s), &s.initial.joint_angles);
    frames[s.robot.joints[s.robot.arms[k].joints[0]].child].translation
}

#[test]
fn paper_urdf_is_the_planar_paper_robot_and_scenario() {
    let s = spatial("paper_urdf.toml", &[]);
    let p = planar("paper.toml");
    let model = p.robot.planar().expect("paper.toml is planar");
    let robot = &s.robot;
    assert_eq!(s.name, "paper_urdf");
    assert_eq!(s.urdf, scenario_path("paper_urdf.urdf"));
    assert_eq!(robot.links[robot.base].name, "base");
    assert_eq!(robot.joint_order().len(), 6);
    assert_eq!(robot.arms.iter().map(|a| a.joints.len()).collect::<Vec<_>>(), [3, 3]);
    assert_eq!(robot.bodies.len(), 7);

    // the base: mass, izz = the planar inertia, its CoM at the root frame's origin
    let base = &robot.bodies[0].inertial;
    assert_eq!(base.mass, model.base.mass);
    assert_eq!(base.inertia[2][2], model.base.inertia);
    assert_eq!(base.com, [0.0; 3]);
    // the arms: every axis +z, mount = joint 1's origin, link j's CoM and length along x
    for (k, (arm, planar_arm)) in robot.arms.iter().zip(&model.arms).enumerate() {
        for (i, (&j, link)) in arm.joints.iter().zip(&planar_arm.links).enumerate() {
            let joint = &robot.joints[j];
            assert_eq!(joint.axis, [0.0, 0.0, 1.0], "{}", joint.name);
            assert_eq!(joint.limits, None);
            let expected = if i == 0 {
                [planar_arm.mount[0], planar_arm.mount[1], 0.0]
            } else {
                [1.0, 0.0, 0.0]
            };
            assert_eq!(joint.origin.translation, expected, "{}", joint.name);
            assert_eq!(joint.origin.rotation, Pose::IDENTITY.rotation);
            let body = &robot.bodies[robot.links[joint.child].body].inertial;
            assert_eq!((body.mass, body.com), (link.mass, [link.com, 0.0, 0.0]));
            assert_eq!(body.inertia[2][2], link.inertia);
            let (ixx, iyy) = (body.inertia[0][0], body.inertia[1][1]);
            assert!(ixx + iyy >= link.inertia && ixx == iyy, "arm {k} link {i}");
        }
        assert_eq!(s.tip_offsets[k], [planar_arm.links[2].length, 0.0, 0.0]);
        assert_eq!(planar_arm.mount_angle, 0.0);
    }
    assert_eq!(reaches(&s), [3.0, 3.0]);

    // the start: planar angles, position, attitude 0 as a yaw quaternion
    assert_eq!(s.initial.joint_angles, p.initial.joint_angles);
    let [x, y, _] = p.initial.base_position;
    assert_eq!(s.initial.base_position, [x, y, 0.0]);
    let half = p.initial.attitude.angle() / 2.0;
    assert_eq!(s.initial.base_orientation, [half.cos(), 0.0, 0.0, half.sin()]);
    // the grasp points at t = 0 are the planar end-effectors
    let kin = Kinematics::<f64>::new(model, p.initial.attitude.angle(), &p.initial.joint_angles);
    for (g, ee) in grasp_points(&s).iter().zip(&kin.ee) {
        let planar_ee = [ee[0] + x, ee[1] + y, 0.0];
        assert!(norm(sub(*g, planar_ee)) < 1e-14, "{g:?} vs {planar_ee:?}");
    }

    // the target, with z = 0, and the default capture velocity ω_t × (g − c)
    let t = &s.target;
    assert_eq!(t.center, [p.target.center[0], p.target.center[1], 0.0]);
    assert_eq!(t.tumble_rate, p.target.tumble_rate);
    for k in 0..2 {
        assert_eq!(t.grapple[k], p.target.grapple[k]);
        assert_eq!(t.capture_velocity[k], p.target.capture_velocity[k]);
    }
    assert_eq!(t.capture_velocity, [[-0.01, 0.0, 0.0], [0.01, 0.0, 0.0]]);

    // the planners' settings: ζ̇ = [0, 0, ζ1, 0, 0, ζ2], everything else as planar
    let zeta: Vec<f64> = p.plan.zeta.iter().flat_map(|&z| [0.0, 0.0, z]).collect();
    assert_eq!(s.plan.zeta, zeta);
    assert_eq!(s.plan.clone(), rpl::scenario::PlanSettings { zeta, ..p.plan.clone() });
    assert_eq!(s.optimal, p.optimal);
    assert!(!s.use_urdf_limits);
    assert_eq!(s.joint_limits, vec![None; 6]);
}

#[test]
fn spatial_dual_arm_is_two_7_dof_arms_on_a_500_kg_base() {
    let s = spatial("spatial_dual_arm.toml", &[]);
    let robot = &s.robot;
    assert_eq!(robot.joint_order().len(), 14);
    assert_eq!(robot.arms.iter().map(|a| a.joints.len()).collect::<Vec<_>>(), [7, 7]);
    // S-R-S: roll, pitch, roll, elbow pitch, roll, pitch, roll
    for arm in &robot.arms {
        let axes: Vec<[f64; 3]> = arm.joints.iter().map(|&j| robot.joints[j].axis).collect();
        let (z, y) = ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0]);
        assert_eq!(axes, [z, y, z, y, z, y, z]);
        assert!(arm.joints.iter().all(|&j| robot.joints[j].limits.is_some()));
    }
    // the base body: bus and welded interface plate, with a full inertia tensor
    let base = &robot.bodies[0].inertial;
    assert_eq!(base.mass, 500.0);
    let i = base.inertia;
    assert!(i[0][1] != 0.0 && i[0][2] != 0.0 && i[1][2] != 0.0, "{i:?}");
    // each arm: 40 kg with its gripper welded to the last link
    for arm in &robot.arms {
        let body = |j: usize| &robot.bodies[robot.links[robot.joints[j].child].body];
        let mass: f64 = arm.joints.iter().map(|&j| body(j).inertial.mass).sum();
        assert!((mass - 40.0).abs() < 1e-12, "{mass}");
        assert_eq!(robot.links[arm.tip].body, robot.links[robot.joints[arm.joints[6]].child].body);
    }
    let total: f64 = robot.bodies.iter().map(|b| b.inertial.mass).sum();
    assert!((total - 580.0).abs() < 1e-12, "{total}");

    // reach 2.25 m, the grasp point 0.45 m past joint 7; each grapple point well inside the
    // reach (under 60 %) and a real move from the start (0.2 m to 0.6 m); the shoulders, elbows
    // and wrists bent, away from their singularities (joints 2, 4 and 6 at least 45° from
    // straight), and no two of an arm's roll axes (joints 1, 3, 5, 7) within 35° of parallel:
    // with ζ̇ = 0 holding the hands' orientation, two nearly parallel rolls would turn against
    // each other almost freely and spin up the nominal plan
    let reach = reaches(&s);
    assert!(reach.iter().all(|r| (r - 2.25).abs() < 1e-12), "{reach:?}");
    assert_eq!(s.tip_offsets, [[0.0, 0.0, 0.35]; 2]);
    let starts = grasp_points(&s);
    let frames = link_frames(&s.robot, base_pose(&s), &s.initial.joint_angles);
    for k in 0..2 {
        let g = s.target.grapple[k];
        let from_joint1 = norm(sub(g, joint1(&s, k)));
        assert!(from_joint1 < 0.6 * reach[k], "arm {k}: {from_joint1}");
        let travel = norm(sub(g, starts[k]));
        assert!((0.2..0.6).contains(&travel), "arm {k}: {travel}");
        let angles = &s.initial.joint_angles[7 * k..7 * k + 7];
        for i in [1, 3, 5] {
            assert!(angles[i].abs() >= 45f64.to_radians(), "arm {k} joint {}", i + 1);
        }
        // each roll axis in W: the child frame's rotation applied to the joint's unit axis
        let rolls: Vec<[f64; 3]> = [0, 2, 4, 6]
            .iter()
            .map(|&i| {
                let joint = &s.robot.joints[s.robot.arms[k].joints[i]];
                let r = frames[joint.child].rotation;
                let a = joint.axis;
                [0, 1, 2].map(|row| (0..3).map(|c| r[row][c] * a[c]).sum::<f64>())
            })
            .collect();
        for a in 0..4 {
            for b in a + 1..4 {
                let cos: f64 = (0..3).map(|c| rolls[a][c] * rolls[b][c]).sum();
                let apart = cos.abs().min(1.0).acos().to_degrees();
                assert!(apart >= 35.0, "arm {k}: roll axes {a} and {b} are {apart:.1}° apart");
            }
        }
    }
    // an oblique spin axis, and the default capture velocity ω_t × (g − c)
    let w = s.target.tumble_rate;
    assert!(w.iter().all(|c| *c != 0.0), "{w:?}");
    for (g, v) in s.target.grapple.iter().zip(&s.target.capture_velocity) {
        let r = sub(*g, s.target.center);
        let cross =
            [w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0]];
        assert!(norm(sub(*v, cross)) < 1e-15, "{v:?} vs {cross:?}");
    }
    assert_eq!(s.plan.zeta, vec![0.0; 6]);
    assert_eq!((s.plan.samples, s.joint_limits.clone()), (3001, vec![None; 14]));

    // with optimal.use_urdf_limits the URDF limits bind, in θ order
    let limited = spatial("spatial_dual_arm.toml", &["optimal.use_urdf_limits=true"]);
    assert!(limited.use_urdf_limits);
    let elbow = 135f64.to_radians();
    assert_eq!(limited.joint_limits.len(), 14);
    let (lower, upper) = limited.joint_limits[3].unwrap();
    assert!((lower + elbow).abs() < 1e-6 && (upper - elbow).abs() < 1e-6, "{lower} {upper}");
}

#[test]
fn source_reproduces_the_scenario_from_any_folder() {
    for name in ["paper_urdf.toml", "spatial_dual_arm.toml"] {
        let s = spatial(name, &["plan.horizon=25"]);
        assert!(s.source.contains(&format!("urdf = {:?}", s.urdf.display().to_string())));
        let again = scenario::from_str_any(&s.source, "other", Path::new("/elsewhere/x.toml"), &[])
            .unwrap();
        assert_eq!(again, AnyScenario::Spatial(s.clone()));
    }
    // the name is filled in when defaulted, as for planar scenarios
    let text = std::fs::read_to_string(scenario_path("paper_urdf.toml")).unwrap();
    let text = text.replace("name = \"paper_urdf\"\n", "");
    let origin = scenario_path("copy.toml");
    let AnyScenario::Spatial(s) = scenario::from_str_any(&text, "copy", &origin, &[]).unwrap()
    else {
        panic!("planar")
    };
    assert_eq!(s.name, "copy");
    assert!(s.source.contains("name = \"copy\""), "{}", s.source);
}

#[test]
fn overrides_reach_the_urdf_path_and_the_tips() {
    // robot.urdf resolves against the scenario file's folder; an absolute path stays
    let urdf = scenario_path("spatial_dual_arm.urdf");
    let set = format!("robot.urdf={}", urdf.display());
    let dir = TempDir::new().unwrap();
    let text = std::fs::read_to_string(scenario_path("spatial_dual_arm.toml")).unwrap();
    let file = dir.path().join("moved.toml");
    std::fs::write(&file, &text).unwrap();
    let err = scenario::load_any(&file, &[]).unwrap_err();
    assert!(matches!(err, Error::Read { .. }), "{err}");
    let overrides = [Override::parse(&set).unwrap()];
    let AnyScenario::Spatial(s) = scenario::load_any(&file, &overrides).unwrap() else {
        panic!("planar")
    };
    assert_eq!(s.urdf, urdf);
    // the tip: arm 1 grasping with its flange link instead of the gripper welded to it
    let s = spatial("spatial_dual_arm.toml", &["arms.0.tip=arm1_link7"]);
    assert_eq!(s.robot.links[s.robot.arms[0].tip].name, "arm1_link7");
    assert_eq!(s.robot.arms[0].joints.len(), 7);
    // a tip nearer the root leaves the joints beyond it on no arm's chain
    let err = load_err("spatial_dual_arm.toml", &["arms.0.tip=arm1_link4"]);
    assert!(err.ends_with("joint 'arm1_forearm_roll' is on no arm's chain"), "{err}");
}

#[test]
fn the_orientation_is_normalized_within_its_tolerance_and_keeps_its_sign() {
    let s = spatial("paper_urdf.toml", &["base.orientation=[-1, 0, 0, 1e-4]"]);
    let q = s.initial.base_orientation;
    let n = (1.0f64 + 1e-8).sqrt();
    assert_eq!(q, [-1.0 / n, 0.0, 0.0, 1e-4 / n]);
    assert_eq!(
        load_err("paper_urdf.toml", &["base.orientation=[1, 0, 0, 2e-3]"]),
        "base.orientation = [1, 0, 0, 0.002] has norm 1.0000019999979999; a rotation quaternion \
         [w, x, y, z] has norm 1 (within 0.000001)"
    );
    let half = std::f64::consts::FRAC_1_SQRT_2;
    let s = spatial("paper_urdf.toml", &[&format!("base.orientation=[{half}, 0, 0, {half}]")]);
    // a quarter turn about z moves joint 1 of arm 1 from (0.5, 0.5) to (−0.5, 0.5)
    let j = joint1(&s, 0);
    assert!(norm(sub(j, [-0.5, 0.5, 0.0])) < 1e-15, "{j:?}");
}

// --- the bad-input corpus --------------------------------------------------------------------

/// The error of loading a shipped scenario with `sets`, as displayed.
fn load_err(name: &str, sets: &[&str]) -> String {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let err = scenario::load_any(&scenario_path(name), &overrides).unwrap_err();
    assert_eq!(err.exit_code(), 2, "{err:?}");
    err.to_string()
}

fn rpl() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rpl"));
    c.env_remove("RUST_BACKTRACE");
    c
}

/// `rpl ARGS… --out TMP/out`: exit 2 with `error: MESSAGE` and nothing written.
fn assert_cli_refuses(args: &[&str], message: &str) -> Output {
    let tmp = TempDir::new().unwrap();
    let out = tmp.path().join("out");
    let res = rpl().args(args).arg("--out").arg(&out).output().unwrap();
    let stderr = String::from_utf8_lossy(&res.stderr).into_owned();
    assert_eq!(res.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(stderr.starts_with(&format!("error: {message}")), "{args:?}: {stderr:?}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(files_under(&out).is_empty() && !out.exists(), "{args:?} wrote {out:?}");
    res
}

/// A scenario folder: the paper's URDF scenario with its `.toml` and `.urdf` texts edited
/// (`from` replaced by `to`, each found exactly once).
struct Case {
    dir: TempDir,
}

impl Case {
    fn new(toml_edit: Option<(&str, &str)>, urdf_edit: Option<(&str, &str)>) -> Case {
        let dir = TempDir::new().unwrap();
        let edit = |name: &str, e: Option<(&str, &str)>| {
            let text = std::fs::read_to_string(scenario_path(name)).unwrap();
            let text = match e {
                Some((from, to)) => {
                    assert_eq!(text.matches(from).count(), 1, "{from}");
                    text.replace(from, to)
                }
                None => text,
            };
            std::fs::write(dir.path().join(name), text).unwrap();
        };
        edit("paper_urdf.toml", toml_edit);
        edit("paper_urdf.urdf", urdf_edit);
        Case { dir }
    }

    fn toml(&self) -> PathBuf {
        self.dir.path().join("paper_urdf.toml")
    }

    fn urdf(&self) -> String {
        self.dir.path().join("paper_urdf.urdf").display().to_string()
    }

    /// The error, which `rpl plan` must also give (exit 2, nothing written).
    fn error(&self, sets: &[&str]) -> Error {
        let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        let err = scenario::load_any(&self.toml(), &overrides).unwrap_err();
        let file = self.toml().display().to_string();
        let mut args = vec!["plan", file.as_str()];
        let set_args: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        for s in &set_args {
            args.extend(["--set", s.as_str()]);
        }
        assert_cli_refuses(&args, &err.to_string());
        err
    }
}

#[test]
fn a_missing_or_malformed_urdf_is_the_readers_error_naming_the_file() {
    let case = Case::new(Some(("urdf = \"paper_urdf.urdf\"", "urdf = \"nope.urdf\"")), None);
    let err = case.error(&[]);
    let nope = case.dir.path().join("nope.urdf");
    assert!(matches!(err, Error::Read { .. }));
    assert_eq!(
        err.to_string(),
        format!("cannot read {}: No such file or directory (os error 2)", nope.display())
    );

    let case = Case::new(None, Some(("</robot>", "</robt>")));
    let err = case.error(&[]);
    assert!(matches!(err, Error::Syntax { .. }));
    assert!(err.to_string().starts_with(&format!("{}: malformed XML: ", case.urdf())), "{err}");

    let case = Case::new(None, None);
    assert_eq!(
        case.error(&["robot.urdf="]).to_string(),
        "robot.urdf must name a URDF file, got an empty string"
    );
    assert_eq!(
        case.error(&["robot.urdf=3"]).to_string(),
        "robot.urdf must be a string, got an integer"
    );
}

#[test]
fn urdf_errors_name_the_file_and_the_element() {
    // a prismatic joint
    let case = Case::new(
        None,
        Some((r#""arm1_joint2" type="continuous""#, r#""arm1_joint2" type="prismatic""#)),
    );
    let err = case.error(&[]);
    assert!(matches!(err, Error::Urdf { .. }));
    assert_eq!(
        err.to_string(),
        format!(
            "{}: joint 'arm1_joint2' has type `prismatic`; only revolute, continuous and fixed \
             joints are supported",
            case.urdf()
        )
    );
    // a tensor that is not positive semidefinite
    let base = r#"<inertia ixx="83.61" ixy="0" ixz="0" iyy="83.61" iyz="0" izz="83.61"/>"#;
    let bad = r#"<inertia ixx="83.61" ixy="90" ixz="0" iyy="83.61" iyz="0" izz="83.61"/>"#;
    let case = Case::new(None, Some((base, bad)));
    let err = case.error(&[]).to_string();
    assert!(
        err.starts_with(&format!(
            "{}: link 'base' inertia tensor is not positive semidefinite (principal \
             moments -6.38999",
            case.urdf()
        )),
        "{err}"
    );
    // a movable joint on no arm, and a joint shared by two arms
    let case = Case::new(None, None);
    assert_eq!(
        case.error(&["arms.0.tip=arm1_link2"]).to_string(),
        format!("{}: joint 'arm1_joint3' is on no arm's chain", case.urdf())
    );
    assert_eq!(
        case.error(&["arms.1.tip=arm1_link3"]).to_string(),
        format!("{}: joint 'arm1_joint1' is shared by arms 1 and 2", case.urdf())
    );
}

#[test]
fn an_unknown_tip_names_its_key() {
    let case = Case::new(None, None);
    let err = case.error(&["arms.1.tip=hand9"]);
    assert!(matches!(err, Error::Invalid { .. }));
    assert_eq!(
        err.to_string(),
        format!("arms.1.tip = \"hand9\" is not a link of the robot ({})", case.urdf())
    );
    assert_eq!(
        case.error(&["arms.0.tip=base"]).to_string(),
        format!(
            "arms.0.tip = \"base\" has no movable joint between it and the root ({})",
            case.urdf()
        )
    );
}

#[test]
fn planar_keys_name_the_key_and_what_holds_that_fact() {
    let case = Case::new(None, None);
    let cases = [
        (
            "base.mass=500",
            "base.mass is a planar key; in a URDF scenario the root link's <inertial> in the \
             URDF holds the base's mass",
        ),
        (
            "base.inertia=83.61",
            "base.inertia is a planar key; in a URDF scenario the root link's <inertial> in the \
             URDF holds the base's inertia tensor",
        ),
        (
            "base.attitude_deg=0",
            "base.attitude_deg is a planar key; in a URDF scenario the base's attitude is \
             base.orientation = [w, x, y, z]",
        ),
        (
            "arms.1.mount=[0.5, -0.5]",
            "arms.1.mount is a planar key; in a URDF scenario the arm's first joint's <origin> in \
             the URDF holds its mount",
        ),
        (
            "arms.0.mount_angle_deg=0",
            "arms.0.mount_angle_deg is a planar key; in a URDF scenario the arm's first joint's \
             <origin> in the URDF holds its mount",
        ),
        (
            "arms.0.links=[]",
            "arms.0.links is a planar key; in a URDF scenario the URDF holds the arm's links \
             (<link> <inertial>, <joint> <origin>)",
        ),
        (
            "arms.0.joint_limits_deg=[[-1, 1]]",
            "arms.0.joint_limits_deg is a planar key; in a URDF scenario the URDF holds the joint \
             limits (each revolute joint's <limit>), used when optimal.use_urdf_limits = true",
        ),
    ];
    for (set, message) in cases {
        let err = case.error(&[set]);
        assert!(matches!(err, Error::Invalid { .. }));
        assert_eq!(err.to_string(), message);
    }
    // the planar key is named before any other problem of the file
    assert!(
        case.error(&["base.mass=-1", "plan.horizon=-1"]).to_string().starts_with("base.mass is")
    );
    // and a key of URDF scenarios in a planar one
    assert_eq!(
        load_err("paper.toml", &["optimal.use_urdf_limits=true"]),
        "optimal.use_urdf_limits is a key of URDF scenarios (robot.urdf) only; a planar \
         scenario's joint limits are arms.k.joint_limits_deg"
    );
}

#[test]
fn shapes_counts_and_values_name_the_key() {
    let case = Case::new(None, None);
    let cases: [(&[&str], &str); 16] = [
        (
            &["base.orientation=[1, 0, 0, 0.01]"],
            "base.orientation = [1, 0, 0, 0.01] has norm 1.0000499987500624; a rotation \
             quaternion [w, x, y, z] has norm 1 (within 0.000001)",
        ),
        (
            &["base.orientation=[1, 0, 0]"],
            "base.orientation must be a quaternion [w, x, y, z], got 3 values",
        ),
        (
            &["arms.0.joint_angles_deg=[80, -30]"],
            "arms.0.joint_angles_deg has 2 values but the chain to tip 'arm1_link3' has 3 \
             movable joints (arm1_joint1, arm1_joint2, arm1_joint3)",
        ),
        (
            &["target.grapple.0=[2, 3.9, 0]"],
            "target.grapple.0 = [2, 3.9, 0] is 3.7162 m from joint 1 ('arm1_joint1') of arms.0 \
             at t = 0, farther than the arm's reach 3.0000 m (its joint-to-joint segments and \
             the grasp point's distance from its last joint, summed)",
        ),
        (
            &["target.grapple.1=[2, 0.5, 2.6]"],
            "target.grapple.1 = [2, 0.5, 2.6] is 3.1639 m from joint 1 ('arm2_joint1') of arms.1 \
             at t = 0, farther than the arm's reach 3.0000 m (its joint-to-joint segments and \
             the grasp point's distance from its last joint, summed)",
        ),
        (
            // the distance without overflow, and the numbers compact (docs/scenario.md)
            &["target.grapple.0.2=1e300"],
            "target.grapple.0 = [2, 1.5, 1e300] is 1e300 m from joint 1 ('arm1_joint1') of \
             arms.0 at t = 0, farther than the arm's reach 3.0000 m (its joint-to-joint segments \
             and the grasp point's distance from its last joint, summed)",
        ),
        (
            &["optimal.foo=1"],
            "optimal.foo is not a known key (expected one of: smoothing, zeta_bound, \
             joint_rate_limit, intervals, degree, max_iterations, tolerance, use_urdf_limits)",
        ),
        (&["plan.zeta=[0, 0]"], "plan.zeta has 2 values but needs 6: 3 per arm for 2 arms"),
        (&["target.grapple=[[2, 1.5, 0]]"], "target.grapple has 1 point but there are 2 arms"),
        (
            &["target.grapple.0=[2, 1.5]"],
            "target.grapple.0 must be a vector [x, y, z], got 2 values",
        ),
        (
            &["target.capture_velocity=[[0, 0, 0]]"],
            "target.capture_velocity has 1 velocity but there are 2 arms",
        ),
        (
            &["target.tumble_rate=0.02"],
            "target.tumble_rate must be a vector [x, y, z], got a float",
        ),
        (
            &["arms.0.foo=1"],
            "arms.0.foo is not a known key (expected one of: tip, tip_offset, joint_angles_deg)",
        ),
        (&["robot.mesh=\"x\""], "robot.mesh is not a known key (expected one of: urdf)"),
        (
            &["arms.1.tip_offset=[0, 120, 0]"],
            "arms.1.tip_offset puts the grasp point 120 m from its tip link 'arm2_link3', more \
             than 100 m (the grasp point is on the hand)",
        ),
        (&["arms=[]"], "arms must hold at least one arm"),
    ];
    for (sets, message) in cases {
        let err = case.error(sets);
        assert!(matches!(err, Error::Invalid { .. }), "{err:?}");
        assert_eq!(err.to_string(), message);
    }
    // the tolerance of the reach check is its upper bound, on both sides: the grasp point at
    // full stretch along x from joint 1 (0.5, 0.5) is reachable, 1 mm beyond is not
    assert!(
        scenario::load_any(
            &case.toml(),
            &[Override::parse("target.grapple.0=[3.5, 0.5, 0]").unwrap()]
        )
        .is_ok()
    );
    assert!(case.error(&["target.grapple.0=[3.501, 0.5, 0]"]).to_string().contains("3.0010 m"));
    // [plan] and [optimal] are the planar rules
    assert_eq!(case.error(&["plan.horizon=0"]).to_string(), "plan.horizon must be > 0");
    assert_eq!(
        case.error(&["optimal.degree=9"]).to_string(),
        "optimal.degree must be an integer from 1 to 8, got 9"
    );
    assert_eq!(
        case.error(&["optimal.use_urdf_limits=1"]).to_string(),
        "optimal.use_urdf_limits must be a boolean, got an integer"
    );
}

#[test]
fn urdf_limits_must_hold_the_start() {
    let err = load_err(
        "spatial_dual_arm.toml",
        &["optimal.use_urdf_limits=true", "arms.1.joint_angles_deg.3=-140"],
    );
    assert_eq!(
        err,
        "arms.1.joint_angles_deg.3 = -140° is outside the URDF <limit> of joint 'arm2_elbow', \
         [-2.356194, 2.356194] rad = [-135.0000°, 135.0000°] (optimal.use_urdf_limits = true)"
    );
    // without the key the limits do not bind
    assert!(
        scenario::load_any(
            &scenario_path("spatial_dual_arm.toml"),
            &[Override::parse("arms.1.joint_angles_deg.3=-140").unwrap()]
        )
        .is_ok()
    );
}

/// `rpl sweep` sweeps URDF scenarios: the paper robot as URDF over three horizons gives the
/// planar sweep's figures (1e-9 relative; the shipped file keeps the paper's smoothing weight), and
/// a sweep of a bad URDF scenario gives its own error.
#[test]
fn rpl_sweep_sweeps_a_spatial_scenario() {
    let tmp = TempDir::new().unwrap();
    let sweep = |name: &str| {
        let out = tmp.path().join(name);
        let file = scenario_path(&format!("{name}.toml"));
        let args = [
            "sweep",
            file.to_str().unwrap(),
            "--planner",
            "all",
            "--vary",
            "plan.horizon=20:40:10",
        ];
        let res = rpl().args(args).arg("--out").arg(&out).output().unwrap();
        assert!(res.status.success(), "{name}: {}", String::from_utf8_lossy(&res.stderr));
        let text = std::fs::read_to_string(out.join("summary.csv")).unwrap();
        let rows: Vec<Vec<String>> =
            text.lines().map(|l| l.split(',').map(str::to_string).collect()).collect();
        rows
    };
    let (planar, spatial) = (sweep("paper"), sweep("paper_urdf"));
    assert_eq!(planar.len(), 10);
    assert_eq!(planar[0], spatial[0]);
    let col = |name: &str| planar[0].iter().position(|c| c == name).unwrap();
    for (p, s) in planar[1..].iter().zip(&spatial[1..]) {
        assert_eq!(
            (&p[col("planner")], &p[col("status")]),
            (&s[col("planner")], &s[col("status")])
        );
        assert_eq!(s[col("scenario")], "paper_urdf");
        for figure in ["objective", "ke_integral", "actuator_energy", "peak_power"] {
            let (x, y): (f64, f64) =
                (p[col(figure)].parse().unwrap(), s[col(figure)].parse().unwrap());
            assert!((x - y).abs() <= 1e-9 * x.abs(), "{figure}: {x} vs {y} ({p:?})");
        }
    }
    // a sweep of a bad URDF scenario gives its own error
    let case = Case::new(None, None);
    let file = case.toml().display().to_string();
    assert_cli_refuses(
        &[
            "sweep",
            &file,
            "--planner",
            "nominal",
            "--vary",
            "plan.horizon=20:30:10",
            "--set",
            "base.mass=1",
        ],
        "base.mass is a planar key",
    );
}

/// The paper's URDF scenario with `edits` applied to the URDF, each `(anchor, from, to)`
/// replacing the first `from` after `anchor`; returns the folder and the scenario path.
fn urdf_edited(edits: &[(&str, &str, &str)]) -> (TempDir, PathBuf) {
    let dir = TempDir::new().unwrap();
    let mut urdf = std::fs::read_to_string(scenario_path("paper_urdf.urdf")).unwrap();
    for (anchor, from, to) in edits {
        let at = urdf.find(anchor).unwrap();
        let from_at = at + urdf[at..].find(from).unwrap();
        urdf.replace_range(from_at..from_at + from.len(), to);
    }
    std::fs::write(dir.path().join("paper_urdf.urdf"), urdf).unwrap();
    std::fs::copy(scenario_path("paper_urdf.toml"), dir.path().join("paper_urdf.toml")).unwrap();
    let path = dir.path().join("paper_urdf.toml");
    (dir, path)
}

/// Massless links are allowed while H(θ0) stays positive definite (a massless middle link);
/// a joint whose motion moves no mass (a massless last link), or only what an earlier joint
/// moves (a massless link between two coincident parallel joints), exits 2 naming the joint.
#[test]
fn a_joint_that_carries_no_inertia_is_refused_naming_it() {
    let massless = "<mass value=\"0.0\"/>\n      <inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/>";
    let link = "<mass value=\"10.0\"/>\n      <inertia ixx=\"1.05\" ixy=\"0\" ixz=\"0\" iyy=\"1.05\" iyz=\"0\" izz=\"1.05\"/>";
    let (_dir, path) = urdf_edited(&[("name=\"arm1_link2\"", link, massless)]);
    scenario::load_any(&path, &[]).expect("a massless middle link leaves H positive definite");

    let (_dir, path) = urdf_edited(&[("name=\"arm1_link3\"", link, massless)]);
    let err = scenario::load_any(&path, &[]).unwrap_err();
    let urdf = path.with_extension("urdf").display().to_string();
    let want = format!(
        "{urdf}: joint 'arm1_joint3' moves no mass at the start: its diagonal entry of H(theta0) is 0.000e0 kg \
         m^2 against the largest 4.272e1 (massless links are allowed, but every joint must carry inertia)"
    );
    assert_eq!(err.to_string(), want);
    assert_cli_refuses(&["plan", path.to_str().unwrap()], &want);

    let (_dir, path) = urdf_edited(&[
        ("name=\"arm1_link2\"", link, massless),
        ("name=\"arm1_joint3\"", "<origin xyz=\"1.0 0 0\"", "<origin xyz=\"0 0 0\""),
    ]);
    let err = scenario::load_any(&path, &[]).unwrap_err().to_string();
    assert!(
        err.starts_with(&format!(
            "{}: joint 'arm1_joint3' carries no inertia of its own at the start",
            path.with_extension("urdf").display()
        )),
        "{err}"
    );
}
