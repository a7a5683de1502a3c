//! URDF reading and validation (src/scenario/urdf.rs): a valid two-arm robot, and a bad-input
//! corpus where every error names the file and the element.

use std::path::Path;

use rpl::Error;
use rpl::scenario::urdf::{JointType, Mat3, UrdfRobot, rpy_matrix};

const VALID: &str = include_str!("data/urdf/two_arms.urdf");
const TIPS: [&str; 2] = ["hand1", "hand2"];

fn parse(text: &str, tips: &[&str]) -> Result<UrdfRobot, Error> {
    UrdfRobot::parse(text, Path::new("robot.urdf"), tips)
}

/// VALID with `from` replaced by `to` (exactly once), parsed with `tips`; the error message.
fn error_of(from: &str, to: &str, tips: &[&str]) -> String {
    assert_eq!(VALID.matches(from).count(), 1, "{from}");
    let err = parse(&VALID.replace(from, to), tips).expect_err(to);
    assert!(err.is_bad_input() && err.exit_code() == 2, "{err:?}");
    err.to_string()
}

fn assert_close(a: &Mat3, b: &Mat3, tol: f64) {
    for i in 0..3 {
        for j in 0..3 {
            assert!((a[i][j] - b[i][j]).abs() <= tol, "{a:?} vs {b:?}");
        }
    }
}

fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

#[test]
fn a_valid_two_arm_robot_reads_into_chains_bodies_and_unit_axes() {
    let robot = UrdfRobot::read(Path::new("tests/data/urdf/two_arms.urdf"), &TIPS).unwrap();
    assert_eq!(robot.name, "two_arms");
    assert_eq!(robot.links[robot.base].name, "base");
    let names = |js: &[usize]| js.iter().map(|&j| robot.joints[j].name.clone()).collect::<Vec<_>>();
    assert_eq!(robot.arms.len(), 2);
    assert_eq!(names(&robot.arms[0].joints), ["j1", "j2"]);
    assert_eq!(names(&robot.arms[1].joints), ["k1", "k2"]);
    assert_eq!(names(&robot.joint_order()), ["j1", "j2", "k1", "k2"]);
    assert_eq!(robot.links[robot.arms[0].tip].name, "hand1");
    assert_eq!(robot.links[robot.arms[1].tip].name, "hand2");

    let joint = |n: &str| &robot.joints[robot.joint_index(n).unwrap()];
    assert_eq!(joint("j1").axis, [0.0, 0.0, 1.0]);
    let a = joint("j2").axis;
    assert!((a[0] - 0.0).abs() + (a[1] - 0.6).abs() + (a[2] - 0.8).abs() < 1e-15, "{a:?}");
    assert_eq!(joint("k1").axis, [1.0, 0.0, 0.0]); // the URDF default
    assert_eq!(joint("j1").kind, JointType::Revolute);
    assert_eq!(joint("j2").kind, JointType::Continuous);
    assert_eq!(joint("j2_tool").kind, JointType::Fixed);
    assert_eq!(joint("j1").limits, Some([-1.0, 1.5]));
    assert_eq!(joint("j2").limits, None);
    assert_eq!(joint("j1").origin.translation, [1.0, 0.0, 0.0]);

    // rpy (0.3, -0.2, 0.5) is Rz(0.5)·Ry(-0.2)·Rx(0.3), built here from the elementary rotations
    let (r, p, y) = (0.3f64, -0.2f64, 0.5f64);
    let rx = [[1.0, 0.0, 0.0], [0.0, r.cos(), -r.sin()], [0.0, r.sin(), r.cos()]];
    let ry = [[p.cos(), 0.0, p.sin()], [0.0, 1.0, 0.0], [-p.sin(), 0.0, p.cos()]];
    let rz = [[y.cos(), -y.sin(), 0.0], [y.sin(), y.cos(), 0.0], [0.0, 0.0, 1.0]];
    assert_close(&joint("j1").origin.rotation, &mul(&rz, &mul(&ry, &rx)), 1e-15);
    // by hand: roll 90° turns y into z, then pitch 90° turns z into x, so R·ŷ = x̂
    let h = std::f64::consts::FRAC_PI_2;
    let m = rpy_matrix([h, h, 0.0]);
    assert_close(&[[m[0][1], m[1][1], m[2][1]]; 3], &[[1.0, 0.0, 0.0]; 3], 1e-15);

    // the <inertial> rpy (yaw 90°) swaps ixx and iyy in the link frame; the CoM stays as written
    let l1 = &robot.links[robot.link_index("l1").unwrap()].inertial;
    assert_eq!((l1.mass, l1.com), (2.0, [0.0, 0.2, 0.0]));
    assert_close(&l1.inertia, &[[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.5]], 1e-15);
}

#[test]
fn fixed_joints_weld_their_child_inertia_into_the_parent_body() {
    let robot = parse(VALID, &TIPS).unwrap();
    // bodies: base (+ mount), l1, l2 (+ hand1), m1, hand2
    assert_eq!(robot.bodies.len(), 5);
    let body_of = |n: &str| robot.links[robot.link_index(n).unwrap()].body;
    assert_eq!(body_of("mount"), 0);
    assert_eq!(body_of("hand1"), body_of("l2"));
    assert_ne!(body_of("l2"), body_of("l1"));
    // a welded tip keeps its own frame: hand1 sits 0.3 m along l2's x axis
    let hand1 = &robot.links[robot.link_index("hand1").unwrap()];
    assert_eq!(hand1.in_body.translation, [0.3, 0.0, 0.0]);
    let mount = &robot.links[robot.link_index("mount").unwrap()];
    assert_eq!(mount.in_body.translation, [0.0, 0.0, 0.5]);

    // base: 500 kg at (0.1, 0, 0); mount: 10 kg at (0, 0, 0.5), diag(1, 2, 3) yawed 90° →
    // diag(2, 1, 3). Composite CoM (50, 0, 5)/510; the parallel-axis terms are
    // μ (|r|² E − r rᵀ) with μ = 500·10/510 and r = (−0.1, 0, 0.5).
    let base = &robot.bodies[0].inertial;
    assert_eq!(base.mass, 510.0);
    let com = [50.0 / 510.0, 0.0, 5.0 / 510.0];
    for k in 0..3 {
        assert!((base.com[k] - com[k]).abs() < 1e-15, "{:?}", base.com);
    }
    let mu = 5000.0 / 510.0;
    let expected = [
        [102.0 + mu * 0.25, 5.0, mu * 0.05],
        [5.0, 121.0 + mu * 0.26, 0.0],
        [mu * 0.05, 0.0, 143.0 + mu * 0.01],
    ];
    assert_close(&base.inertia, &expected, 1e-12);
    // a body of massless links stays massless
    assert_eq!(robot.bodies[body_of("l2")].inertial.mass, 0.0);
}

#[test]
fn a_missing_file_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nope.urdf");
    let err = UrdfRobot::read(&path, &TIPS).unwrap_err();
    assert!(matches!(err, Error::Read { .. }) && err.exit_code() == 2);
    assert_eq!(
        err.to_string(),
        format!("cannot read {}: No such file or directory (os error 2)", path.display())
    );
}

#[test]
fn malformed_and_empty_files_are_syntax_errors_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty.urdf");
    std::fs::write(&path, "").unwrap();
    let err = UrdfRobot::read(&path, &TIPS).unwrap_err();
    assert!(matches!(err, Error::Syntax { .. }) && err.exit_code() == 2);
    assert_eq!(
        err.to_string(),
        format!("{}: malformed XML: the document does not have a root node", path.display())
    );
    let err = parse("<robot name=\"r\"><link name=\"a\"></robot>", &TIPS).unwrap_err();
    assert_eq!(
        err.to_string(),
        "robot.urdf: malformed XML: expected 'link' tag, not 'robot' at 1:32"
    );
    std::fs::write(&path, b"<robot>\xff</robot>").unwrap();
    let err = UrdfRobot::read(&path, &TIPS).unwrap_err();
    assert!(err.to_string().starts_with(&format!("{}: not UTF-8", path.display())), "{err}");
    let err = parse("<sdf/>", &TIPS).unwrap_err();
    assert_eq!(err.to_string(), "robot.urdf: <sdf> is not a URDF file's root (<robot>)");
    let err = parse("<robot/>", &TIPS).unwrap_err();
    assert_eq!(err.to_string(), "robot.urdf: <robot> has no <link>");
}

#[test]
fn joint_types_other_than_revolute_continuous_fixed_and_mimic_are_refused() {
    assert_eq!(
        error_of(r#""j2" type="continuous""#, r#""j2" type="prismatic""#, &TIPS),
        "robot.urdf: joint 'j2' has type `prismatic`; only revolute, continuous and fixed joints \
         are supported"
    );
    assert_eq!(
        error_of(r#""k1" type="revolute">"#, r#""k1" type="floating">"#, &TIPS),
        "robot.urdf: joint 'k1' has type `floating`; only revolute, continuous and fixed joints \
         are supported"
    );
    assert_eq!(
        error_of(r#""k1" type="revolute">"#, r#""k1">"#, &TIPS),
        "robot.urdf: joint 'k1' has no `type` attribute"
    );
    assert_eq!(
        error_of(r#"<child link="hand2"/>"#, r#"<child link="hand2"/><mimic joint="k1"/>"#, &TIPS),
        "robot.urdf: joint 'k2' has a <mimic>; mimic joints are not supported"
    );
}

#[test]
fn axes_and_numbers_are_checked() {
    assert_eq!(
        error_of(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#, &TIPS),
        "robot.urdf: joint 'k2' has a zero axis"
    );
    assert_eq!(
        error_of(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 x 1 0"/>"#, &TIPS),
        "robot.urdf: joint 'k2' <axis xyz=\"0 x 1 0\">: expected 3 finite numbers"
    );
    assert_eq!(
        error_of(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 1"/>"#, &TIPS),
        "robot.urdf: joint 'k2' <axis xyz=\"0 1\">: expected 3 finite numbers"
    );
    assert_eq!(
        error_of(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 1 0 0"/>"#, &TIPS),
        "robot.urdf: joint 'k2' <axis xyz=\"0 1 0 0\">: expected 3 finite numbers"
    );
    assert_eq!(
        error_of(r#"xyz="0.5 0 0""#, r#"xyz="0.5 NaN 0""#, &TIPS),
        "robot.urdf: joint 'k2' <origin xyz=\"0.5 NaN 0\">: expected 3 finite numbers"
    );
    assert_eq!(
        error_of(r#"<mass value="10"/>"#, r#"<mass value="-10"/>"#, &TIPS),
        "robot.urdf: link 'mount' has a negative mass -10 kg"
    );
    assert_eq!(
        error_of(r#"<mass value="10"/>"#, r#"<mass value="inf"/>"#, &TIPS),
        "robot.urdf: link 'mount' <mass value=\"inf\">: expected a finite number"
    );
    assert_eq!(
        error_of(r#"<mass value="10"/>"#, r#"<mass/>"#, &TIPS),
        "robot.urdf: link 'mount' <mass> has no `value` attribute"
    );
    assert_eq!(
        error_of(r#"lower="-1" upper="1.5""#, r#"lower="1" upper="-1.5""#, &TIPS),
        "robot.urdf: joint 'j1' <limit> has lower 1 > upper -1.5"
    );
}

#[test]
fn inertia_tensors_must_be_psd_and_obey_the_triangle_inequality() {
    let l1 = r#"<inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="2.5"/>"#;
    assert_eq!(
        error_of(l1, r#"<inertia ixx="-1" ixy="0" ixz="0" iyy="2" iyz="0" izz="2"/>"#, &TIPS),
        "robot.urdf: link 'l1' inertia tensor is not positive semidefinite (principal moments \
         -1, 2, 2 kg·m²)"
    );
    // an off-diagonal term that makes an eigenvalue negative (1 − 2 = −1)
    let err = error_of(l1, r#"<inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="2"/>"#, &TIPS);
    assert!(
        err.starts_with("robot.urdf: link 'l1' inertia tensor is not positive semidefinite"),
        "{err}"
    );
    assert_eq!(
        error_of(l1, r#"<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/>"#, &TIPS),
        "robot.urdf: link 'l1' inertia tensor breaks the triangle inequality (principal moments \
         1 + 1 < 3 kg·m²)"
    );
    // the relative tolerance INERTIA_TOLERANCE, on both sides: 1 + 1 < 2 + 1e-12 is rounding
    let near = r#"<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="2.000000000001"/>"#;
    assert!(parse(&VALID.replace(l1, near), &TIPS).is_ok());
    let over = r#"<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="2.000001"/>"#;
    assert_eq!(
        error_of(l1, over, &TIPS),
        "robot.urdf: link 'l1' inertia tensor breaks the triangle inequality (principal moments \
         1 + 1 < 2.000001 kg·m²)"
    );
    let tiny = r#"<inertia ixx="0" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#;
    assert!(parse(&VALID.replace(l1, tiny), &TIPS).is_ok());
    let negative = r#"<inertia ixx="-1e-6" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#;
    assert!(error_of(l1, negative, &TIPS).contains("not positive semidefinite"));
    let huge =
        r#"<inertia ixx="1e308" ixy="1e308" ixz="1e308" iyy="1e308" iyz="1e308" izz="1e308"/>"#;
    assert!(parse(&VALID.replace(l1, huge), &TIPS).is_err());
    // the equality case (a thin plate) and a massless, inertia-free link are physical
    let plate = VALID.replace(l1, r#"<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="2"/>"#);
    assert!(parse(&plate, &TIPS).is_ok());
    let zero = VALID.replace(l1, r#"<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>"#);
    assert!(parse(&zero, &TIPS).is_ok());
}

#[test]
fn arms_must_cover_every_movable_joint_once() {
    assert_eq!(
        parse(VALID, &["hand1", "hand9"]).unwrap_err().to_string(),
        "robot.urdf: arm 2 tip 'hand9' is not a link of the robot"
    );
    assert_eq!(
        parse(VALID, &["hand1"]).unwrap_err().to_string(),
        "robot.urdf: joint 'k1' is on no arm's chain"
    );
    assert_eq!(
        parse(VALID, &["hand1", "l1", "hand2"]).unwrap_err().to_string(),
        "robot.urdf: joint 'j1' is shared by arms 1 and 2"
    );
    assert_eq!(
        parse(VALID, &["hand1", "hand2", "hand2"]).unwrap_err().to_string(),
        "robot.urdf: joint 'k1' is shared by arms 2 and 3"
    );
    assert_eq!(
        parse(VALID, &["mount", "hand1", "hand2"]).unwrap_err().to_string(),
        "robot.urdf: arm 1 tip 'mount' has no movable joint between it and the root"
    );
}

#[test]
fn the_links_must_form_one_tree() {
    let extra = r#"<joint name="extra" type="fixed"><parent link="base"/><child link="l2"/></joint>
</robot>"#;
    assert_eq!(
        error_of("</robot>", extra, &TIPS),
        "robot.urdf: link 'l2' has two parents (joints 'j2' and 'extra')"
    );
    assert_eq!(
        error_of(r#"<link name="l2"/>"#, r#"<link name="l2"/><link name="stray"/>"#, &TIPS),
        "robot.urdf: link 'stray' is a second root (the first is 'base')"
    );
    assert_eq!(
        error_of(r#"<child link="hand2"/>"#, r#"<child link="ghost"/>"#, &TIPS),
        "robot.urdf: joint 'k2' <child> names link 'ghost', which does not exist"
    );
    assert_eq!(
        error_of(r#"<parent link="m1"/>"#, r#"<parent/>"#, &TIPS),
        "robot.urdf: joint 'k2' <parent> has no `link` attribute"
    );
    assert_eq!(
        error_of(r#"<parent link="m1"/>"#, "", &TIPS),
        "robot.urdf: joint 'k2' has no <parent>"
    );
    assert_eq!(
        error_of(r#"<link name="l2"/>"#, r#"<link name="l2"/><link name="l1"/>"#, &TIPS),
        "robot.urdf: link 'l1' is defined twice"
    );
    assert_eq!(
        error_of(r#"<joint name="k2""#, r#"<joint name="k1""#, &TIPS),
        "robot.urdf: joint 'k1' is defined twice"
    );
    assert_eq!(
        error_of(r#"<link name="m1"/>"#, r#"<link/>"#, &TIPS),
        "robot.urdf: <link> at line 28 has no `name` attribute"
    );
    // a cycle: the base hangs from l1, so no link is a root
    let cycle = r#"<joint name="loop" type="fixed"><parent link="l1"/><child link="base"/></joint>
</robot>"#;
    assert_eq!(
        error_of("</robot>", cycle, &TIPS),
        "robot.urdf: link 'base' lies on a cycle of joints"
    );
}

#[test]
fn no_prefix_of_a_valid_file_panics() {
    // every truncation is either an error or (at the full length) the valid robot
    let mut ok = 0;
    for (i, _) in VALID.char_indices() {
        if let Ok(robot) = parse(&VALID[..i], &TIPS) {
            assert_eq!(robot.joints.len(), 6);
            ok += 1;
        }
    }
    assert_eq!(ok, 1); // only the cut of the final newline
    assert!(parse(VALID, &TIPS).is_ok());
}
