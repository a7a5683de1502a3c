//! The scenario layer against docs/scenario.md: the shipped scenarios, defaults, `--set` semantics
//! and the exact message of every validation failure.

use std::path::{Path, PathBuf};

use rpl::Error;
use rpl::scenario::{self, Override, Scenario};

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(format!("{name}.toml"))
}

fn paper_text() -> String {
    std::fs::read_to_string(scenario_path("paper")).expect("scenarios/paper.toml is readable")
}

fn sets(list: &[&str]) -> Vec<Override> {
    list.iter().map(|s| Override::parse(s).expect("test override parses")).collect()
}

fn parse(text: &str, overrides: &[Override]) -> rpl::Result<Scenario> {
    scenario::from_str(text, "test", Path::new("test.toml"), overrides)
}

/// The smallest valid scenario: every optional key left out.
const MINIMAL: &str = r#"
[base]
mass = 500
inertia = 83.61

[[arms]]
mount = [0.5, 0.5]
joint_angles_deg = [80, -30, -30]
links = [
    { mass = 10, length = 1, inertia = 1.05 },
    { mass = 10, length = 1, inertia = 1.05 },
    { mass = 10, length = 1, inertia = 1.05 },
]

[[arms]]
mount = [0.5, -0.5]
joint_angles_deg = [-100, 60, 100]
links = [
    { mass = 10, length = 1, inertia = 1.05 },
    { mass = 10, length = 1, inertia = 1.05 },
    { mass = 10, length = 1, inertia = 1.05 },
]

[target]
center = [2, 1]
grapple = [[2, 1.5], [2, 0.5]]

[plan]
horizon = 30
"#;

#[test]
fn paper_scenario_has_the_exact_values() {
    let s = scenario::load(&scenario_path("paper"), &[]).expect("paper.toml is valid");
    assert_eq!(s.name, "paper");
    assert_eq!(s.robot.planar().unwrap().base.mass, 500.0);
    assert_eq!(s.robot.planar().unwrap().base.inertia, 83.61);
    assert_eq!(s.robot.planar().unwrap().n_arms(), 2);
    assert_eq!(s.robot.planar().unwrap().n_joints(), 6);
    assert_eq!(s.robot.planar().unwrap().total_mass(), 560.0);
    assert_eq!(s.robot.planar().unwrap().arms[0].mount, [0.5, 0.5]);
    assert_eq!(s.robot.planar().unwrap().arms[1].mount, [0.5, -0.5]);
    for arm in &s.robot.planar().unwrap().arms {
        assert_eq!(arm.mount_angle, 0.0);
        assert_eq!(arm.links.len(), 3);
        for link in &arm.links {
            assert_eq!((link.mass, link.length, link.inertia, link.com), (10.0, 1.0, 1.05, 0.5));
        }
    }
    assert_eq!(s.robot.planar().unwrap().arms[0].name, "arm1");
    assert_eq!(s.robot.planar().unwrap().arms[1].name, "arm2");
    assert_eq!(s.initial.base_position, [0.0, 0.0, 0.0]);
    assert_eq!(s.initial.attitude.angle(), 0.0);
    let expected: Vec<f64> =
        [80.0f64, -30.0, -30.0, -100.0, 60.0, 100.0].iter().map(|d| d.to_radians()).collect();
    assert_eq!(s.initial.joint_angles, expected);
    assert!((s.initial.joint_angles[0] - 80.0 * std::f64::consts::PI / 180.0).abs() < 1e-15);
    assert_eq!(s.joint_limits, vec![None; 6]);
    assert_eq!(s.target.center, [2.0, 1.0, 0.0]);
    assert_eq!(s.target.tumble_rate, [0.0, 0.0, 0.02]);
    assert_eq!(s.target.grapple, vec![[2.0, 1.5, 0.0], [2.0, 0.5, 0.0]]);
    let v = &s.target.capture_velocity;
    assert_eq!(v.len(), 2);
    assert!((v[0][0] + 0.01).abs() < 1e-15 && v[0][1].abs() < 1e-15, "{v:?}");
    assert!((v[1][0] - 0.01).abs() < 1e-15 && v[1][1].abs() < 1e-15, "{v:?}");
    assert_eq!(s.plan.horizon, 30.0);
    assert_eq!(s.plan.samples, 3001);
    assert_eq!(s.plan.zeta, vec![0.0, 0.0]);
    assert_eq!(s.plan.feedback_gain, 2.0);
    assert_eq!(s.plan.jacobian_threshold, rpl::scenario::DEFAULT_JACOBIAN_THRESHOLD);
    assert_eq!(s.plan.dependent_threshold, rpl::scenario::DEFAULT_DEPENDENT_THRESHOLD);
    assert_eq!(s.plan.zeta_law_threshold, rpl::scenario::DEFAULT_ZETA_LAW_THRESHOLD);
    assert_eq!(s.optimal.smoothing, Some(10.0));
    assert_eq!(s.optimal.zeta_bound, None);
    assert_eq!(s.optimal.joint_rate_limit, None);
}

#[test]
fn every_shipped_scenario_is_valid() {
    for (name, arms, joints) in
        [("paper", 2, 6), ("one_arm", 1, 3), ("three_arms", 3, 9), ("four_links", 2, 7)]
    {
        let s = scenario::load(&scenario_path(name), &[])
            .unwrap_or_else(|e| panic!("scenarios/{name}.toml: {e}"));
        assert_eq!(s.name, name);
        assert_eq!(s.robot.planar().unwrap().n_arms(), arms, "{name}");
        assert_eq!(s.robot.planar().unwrap().n_joints(), joints, "{name}");
        // Grapple points well inside reach: between 1 and 2.5 m from joint 1.
        for (arm, g) in s.robot.planar().unwrap().arms.iter().zip(&s.target.grapple) {
            let d = (g[0] - arm.mount[0]).hypot(g[1] - arm.mount[1]);
            assert!((1.0..=2.5).contains(&d), "{name} {}: {d} m", arm.name);
        }
    }
    let four = scenario::load(&scenario_path("four_links"), &[]).expect("valid");
    assert_eq!(four.robot.planar().unwrap().arms[0].links.len(), 4);
    assert!(four.robot.planar().unwrap().arms[0].links.iter().all(|l| l.length == 0.75));
}

#[test]
fn defaults_fill_every_optional_key() {
    let s = parse(MINIMAL, &[]).expect("minimal scenario is valid");
    assert_eq!(s.name, "test");
    assert_eq!(s.description, None);
    assert_eq!(s.initial.base_position, [0.0, 0.0, 0.0]);
    assert_eq!(s.initial.attitude.angle(), 0.0);
    assert_eq!(s.robot.planar().unwrap().arms[0].name, "arm1");
    assert_eq!(s.robot.planar().unwrap().arms[1].name, "arm2");
    assert_eq!(s.robot.planar().unwrap().arms[1].mount_angle, 0.0);
    assert_eq!(s.robot.planar().unwrap().arms[0].links[2].com, 0.5);
    assert_eq!(s.robot.planar().unwrap().base.mass, 500.0); // a TOML integer where a float is expected
    assert_eq!(s.joint_limits, vec![None; 6]);
    assert_eq!(s.target.tumble_rate, [0.0, 0.0, 0.0]);
    assert_eq!(s.target.capture_velocity, vec![[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]);
    assert_eq!(s.plan.samples, 3001);
    assert_eq!(s.plan.zeta, vec![0.0, 0.0]);
    assert_eq!(s.plan.feedback_gain, 2.0);
    assert_eq!(s.plan.jacobian_threshold, rpl::scenario::DEFAULT_JACOBIAN_THRESHOLD);
    assert_eq!(s.plan.dependent_threshold, rpl::scenario::DEFAULT_DEPENDENT_THRESHOLD);
    assert_eq!(s.plan.zeta_law_threshold, rpl::scenario::DEFAULT_ZETA_LAW_THRESHOLD);
    assert_eq!(
        (s.plan.jacobian_threshold, s.plan.dependent_threshold, s.plan.zeta_law_threshold),
        (
            scenario::DEFAULT_JACOBIAN_THRESHOLD,
            scenario::DEFAULT_DEPENDENT_THRESHOLD,
            scenario::DEFAULT_ZETA_LAW_THRESHOLD
        )
    );
    let o = &s.optimal;
    assert_eq!(o.smoothing, None);
    assert_eq!((o.zeta_bound, o.joint_rate_limit), (None, None));
    assert_eq!((o.intervals, o.degree, o.max_iterations), (30, 3, 100));
    assert_eq!(o.tolerance, 1e-8);

    // samples = round(100·T) + 1
    let s = parse(MINIMAL, &sets(&["plan.horizon=12.3"])).expect("valid");
    assert_eq!(s.plan.samples, 1231);
    let s = parse(MINIMAL, &sets(&["plan.horizon=0.001"])).expect("valid");
    assert_eq!(s.plan.samples, 2);
}

#[test]
fn optional_keys_are_read_and_converted() {
    let s = parse(
        MINIMAL,
        &sets(&[
            "name=custom",
            "description=a test run",
            "base.position=[0.1, -0.2]",
            "base.attitude_deg=90",
            "arms.0.name=\"left\"",
            "arms.1.mount_angle_deg=-45",
            "arms.0.links.1.com=0.25",
            "arms.0.joint_limits_deg=[[-90, 90], [-170, 170], [-45, 45]]",
            "target.tumble_rate=-0.1",
            "target.capture_velocity=[[1, 2], [3, 4]]",
            "plan.samples=11",
            "plan.zeta=[0.5, -0.5]",
            "plan.feedback_gain=0",
            "optimal.zeta_bound=1",
            "optimal.joint_rate_limit=0.5",
            "optimal.intervals=120",
            "optimal.degree=8",
            "optimal.max_iterations=7",
            "optimal.tolerance=1e-10",
            "plan.jacobian_threshold=1e-3",
            "plan.dependent_threshold=1e-5",
            "plan.zeta_law_threshold=2e-2",
        ]),
    )
    .expect("valid");
    assert_eq!(s.name, "custom");
    assert_eq!(s.description.as_deref(), Some("a test run"));
    assert_eq!(s.initial.base_position, [0.1, -0.2, 0.0]);
    assert_eq!(s.initial.attitude.angle(), 90f64.to_radians());
    assert_eq!(s.robot.planar().unwrap().arms[0].name, "left");
    assert_eq!(s.robot.planar().unwrap().arms[1].mount_angle, (-45f64).to_radians());
    assert_eq!(s.robot.planar().unwrap().arms[0].links[1].com, 0.25);
    let r = f64::to_radians;
    assert_eq!(
        s.joint_limits,
        vec![
            Some((r(-90.0), r(90.0))),
            Some((r(-170.0), r(170.0))),
            Some((r(-45.0), r(45.0))),
            None,
            None,
            None
        ]
    );
    assert_eq!(s.target.tumble_rate, [0.0, 0.0, -0.1]);
    assert_eq!(s.target.capture_velocity, vec![[1.0, 2.0, 0.0], [3.0, 4.0, 0.0]]);
    assert_eq!(s.plan.samples, 11);
    assert_eq!(s.plan.zeta, vec![0.5, -0.5]);
    assert_eq!(s.plan.feedback_gain, 0.0);
    assert_eq!(s.plan.jacobian_threshold, 1e-3);
    assert_eq!(s.plan.dependent_threshold, 1e-5);
    assert_eq!(s.plan.zeta_law_threshold, 2e-2);
    let o = &s.optimal;
    assert_eq!((o.zeta_bound, o.joint_rate_limit), (Some(1.0), Some(0.5)));
    assert_eq!((o.intervals, o.degree, o.max_iterations), (120, 8, 7));
    assert_eq!(o.tolerance, 1e-10);
}

#[test]
fn override_parse_splits_at_the_first_equals_sign() {
    assert_eq!(
        Override::parse("plan.horizon=25").expect("valid"),
        Override { key: "plan.horizon".into(), value: "25".into() }
    );
    assert_eq!(
        Override::parse("description=a=b").expect("valid"),
        Override { key: "description".into(), value: "a=b".into() }
    );
    for (text, message) in [
        ("plan.horizon", "--set \"plan.horizon\": expected KEY=VALUE (e.g. plan.horizon=25)"),
        ("=25", "--set: empty KEY in KEY=VALUE (e.g. plan.horizon=25)"),
        (
            "plan..horizon=25",
            "--set plan..horizon: KEY has an empty segment (use e.g. arms.0.links.2.mass)",
        ),
    ] {
        let err = Override::parse(text).expect_err(text);
        assert!(matches!(err, Error::Argument(_)), "{text}: {err:?}");
        assert!(err.is_bad_input());
        assert_eq!(err.to_string(), message);
    }
}

#[test]
fn set_overrides_values_before_validation() {
    let text = paper_text();
    let s = parse(
        &text,
        &sets(&[
            "plan.horizon=25",
            "arms.1.joint_angles_deg=[-100, 60, 90]",
            "arms.0.links.2.mass=12",
            "target.grapple.0.1=1.4",
        ]),
    )
    .expect("valid");
    assert_eq!(s.plan.horizon, 25.0);
    assert_eq!(s.plan.samples, 3001); // given explicitly in paper.toml
    assert_eq!(&s.initial.joint_angles[3..], &[r(-100.0), r(60.0), r(90.0)]);
    assert_eq!(s.robot.planar().unwrap().arms[0].links[2].mass, 12.0);
    assert_eq!(s.robot.planar().unwrap().total_mass(), 562.0);
    assert_eq!(s.target.grapple[0], [2.0, 1.4, 0.0]);
    // the default capture velocity follows the overridden grapple point
    assert!((s.target.capture_velocity[0][0] + 0.02 * 0.4).abs() < 1e-15);

    // a later override wins
    let s = parse(&text, &sets(&["plan.horizon=25", "plan.horizon=20"])).expect("valid");
    assert_eq!(s.plan.horizon, 20.0);
}

fn r(deg: f64) -> f64 {
    deg.to_radians()
}

#[test]
fn set_creates_a_missing_table() {
    // MINIMAL has no [optimal] table
    let s = parse(MINIMAL, &sets(&["optimal.zeta_bound=0.75"])).expect("valid");
    assert_eq!(s.optimal.zeta_bound, Some(0.75));
    assert_eq!(s.optimal.smoothing, None);
    assert!(s.source.contains("[optimal]"), "{}", s.source);
}

#[test]
fn set_takes_an_unparsable_value_as_a_bare_string() {
    let text = paper_text();
    let s =
        parse(&text, &sets(&["name=my_run", "description=not TOML, just words"])).expect("valid");
    assert_eq!(s.name, "my_run");
    assert_eq!(s.description.as_deref(), Some("not TOML, just words"));
    // a quoted value is a TOML string
    let s = parse(&text, &sets(&["arms.0.name=\"left arm\""])).expect("valid");
    assert_eq!(s.robot.planar().unwrap().arms[0].name, "left arm");
    // a bare string where a number is expected is a type error
    let err = parse(&text, &sets(&["plan.horizon=long"])).expect_err("invalid");
    assert_eq!(err.to_string(), "plan.horizon must be a number, got a string");
    // an integer too large for TOML is read as a bare string: the message names the overflow
    for (set, message) in [
        (
            "plan.samples=99999999999999999999",
            "plan.samples must be an integer, got 99999999999999999999: an integer beyond 64 bits",
        ),
        (
            "plan.horizon=-99999999999999999999",
            "plan.horizon must be a number, got -99999999999999999999: an integer beyond 64 bits",
        ),
        (
            "base.mass=1e400",
            "base.mass must be a number, got 1e400: a number beyond the range of a 64-bit float",
        ),
        (
            "plan.horizon=-1_0.5e400",
            "plan.horizon must be a number, got -1_0.5e400: a number beyond the range of a 64-bit \
             float",
        ),
        ("plan.samples=--5", "plan.samples must be an integer, got a string"),
    ] {
        let err = parse(&text, &sets(&[set])).expect_err("invalid");
        assert_eq!(err.to_string(), message);
    }
    // and a string key takes it as its text
    let s = parse(&text, &sets(&["name=123456789012345678901"])).expect("valid");
    assert_eq!(s.name, "123456789012345678901");
    // VALUE holding more than one TOML value stays one bare string
    let s = parse(&text, &sets(&["description=1\nplan.horizon = 5"])).expect("valid");
    assert_eq!(s.plan.horizon, 30.0);
    assert_eq!(s.description.as_deref(), Some("1\nplan.horizon = 5"));
}

#[test]
fn set_errors_name_the_key() {
    let text = paper_text();
    for (set, message) in [
        (
            "target.grapple.2.0=1",
            "target.grapple.2.0 index 2 is past the end of the array (length 2)",
        ),
        ("arms.5.mount=[0, 0]", "arms.5.mount index 5 is past the end of the array (length 2)"),
        ("arms.0.links.3=1", "arms.0.links.3 index 3 is past the end of the array (length 3)"),
        (
            "arms.first.mount=[0, 0]",
            "arms.first.mount cannot be set: arms is an array and `first` is not a 0-based index",
        ),
        (
            "target.capture_velocity.0=[0, 0]",
            "target.capture_velocity.0 cannot be set: target.capture_velocity does not exist, and \
             only an existing array can be indexed (set the whole array: --set \
             'target.capture_velocity=[…]')",
        ),
        (
            "optimal.limits.0.1=2",
            "optimal.limits.0.1 cannot be set: optimal.limits does not exist, and only an \
             existing array can be indexed (set the whole array: --set 'optimal.limits=[…]')",
        ),
        (
            "plan.horizon.value=3",
            "plan.horizon.value cannot be set: plan.horizon is a float, not a table or an array",
        ),
    ] {
        let err = parse(&text, &sets(&[set])).expect_err(set);
        assert!(matches!(err, Error::Invalid { .. }), "{set}: {err:?}");
        assert!(err.is_bad_input());
        assert_eq!(err.to_string(), message, "{set}");
    }
}

#[test]
fn source_reproduces_the_effective_scenario() {
    let overrides = sets(&["plan.horizon=25", "arms.0.links.2.mass=12", "optimal.degree=4"]);
    let s = scenario::load(&scenario_path("paper"), &overrides).expect("valid");
    let again = parse(&s.source, &[]).expect("the source re-reads");
    assert_eq!(again, s);

    // a defaulted name is written into the source
    let s = scenario::from_str(MINIMAL, "stem", Path::new("stem.toml"), &[]).expect("valid");
    let again =
        scenario::from_str(&s.source, "other", Path::new("other.toml"), &[]).expect("valid");
    assert_eq!(again.name, "stem");
    assert_eq!(again, s);
}

#[test]
fn read_and_encoding_errors() {
    let dir = tempfile::tempdir().expect("temporary directory");

    let missing = dir.path().join("missing.toml");
    let err = scenario::load(&missing, &[]).expect_err("missing file");
    assert!(matches!(err, Error::Read { .. }), "{err:?}");
    assert!(err.is_bad_input());
    assert!(err.to_string().starts_with(&format!("cannot read {}: ", missing.display())));

    let latin1 = dir.path().join("latin1.toml");
    let mut bytes = paper_text().into_bytes();
    bytes.extend_from_slice(b"# caf\xe9\n");
    std::fs::write(&latin1, &bytes).expect("write");
    let err = scenario::load(&latin1, &[]).expect_err("non-UTF-8");
    assert!(matches!(err, Error::Syntax { .. }), "{err:?}");
    assert!(err.is_bad_input());
    assert_eq!(
        err.to_string(),
        format!(
            "{}: not valid UTF-8 (invalid utf-8 sequence of 1 bytes from index {})",
            latin1.display(),
            bytes.len() - 2
        )
    );

    // the file stem is the default name
    let renamed = dir.path().join("renamed.toml");
    std::fs::write(&renamed, MINIMAL).expect("write");
    assert_eq!(scenario::load(&renamed, &[]).expect("valid").name, "renamed");
}

/// How one malformed case is made from a valid scenario.
enum Edit {
    /// `--set` overrides on paper.toml
    Set(&'static [&'static str]),
    /// a text edit of paper.toml
    Text(fn(&str) -> String),
}

fn replace(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "paper.toml contains {from:?}");
    text.replacen(from, to, 1)
}

#[test]
fn malformed_scenarios_are_rejected_with_exact_messages() {
    use Edit::{Set, Text};
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "TOML syntax",
            Text(|t| replace(t, "horizon = 30.0", "horizon = = 30.0")),
            "test.toml: TOML parse error at line 46, column 11\n   |\n46 | horizon = = 30.0\n   |           ^\nextra `=`, expected nothing",
        ),
        (
            "wrong type",
            Set(&["plan.horizon=\"30\""]),
            "plan.horizon must be a number, got a string",
        ),
        ("wrong type for a table", Set(&["plan=3"]), "plan must be a table, got an integer"),
        (
            "unknown top-level key",
            Set(&["plans.horizon=3"]),
            "plans is not a known key (expected one of: name, description, base, arms, target, plan, optimal)",
        ),
        (
            "unknown nested key",
            Text(|t| replace(t, "joint_angles_deg = [80.0", "linkz = 1\njoint_angles_deg = [80.0")),
            "arms.0.linkz is not a known key (expected one of: name, mount, mount_angle_deg, joint_angles_deg, joint_limits_deg, links)",
        ),
        (
            "unknown key in [optimal]: the URDF-only use_urdf_limits is not listed",
            Set(&["optimal.foo=1"]),
            "optimal.foo is not a known key (expected one of: smoothing, zeta_bound, joint_rate_limit, intervals, degree, max_iterations, tolerance)",
        ),
        (
            "unknown key in a link",
            Set(&["arms.1.links.0.colour=\"red\""]),
            "arms.1.links.0.colour is not a known key (expected one of: mass, length, inertia, com)",
        ),
        ("missing base.mass", Text(|t| replace(t, "mass = 500.0\n", "")), "base.mass is missing"),
        (
            "missing [plan]",
            Text(|t| replace(t, "[plan]\nhorizon = 30.0\n", "[plan]\n")),
            "plan.horizon is missing",
        ),
        (
            "missing link inertia",
            Text(|t| {
                replace(
                    t,
                    "{ mass = 10.0, length = 1.0, inertia = 1.05 },\n]",
                    "{ mass = 10.0, length = 1.0 },\n]",
                )
            }),
            "arms.0.links.2.inertia is missing",
        ),
        (
            "missing arms",
            Text(|t| {
                let start = t.find("# Arm 1").unwrap_or(0);
                let end = t.find("# Target").unwrap_or(0);
                format!("{}{}", &t[..start], &t[end..])
            }),
            "arms is missing",
        ),
        (
            "unknown array of tables",
            Text(|t| t.replace("[[arms]]", "[[robots]]")),
            "robots is not a known key (expected one of: name, description, base, arms, target, plan, optimal)",
        ),
        ("zero mass", Set(&["arms.1.links.2.mass=0"]), "arms.1.links.2.mass must be > 0"),
        ("negative base mass", Set(&["base.mass=-500"]), "base.mass must be > 0"),
        (
            "negative length",
            Set(&["arms.0.links.1.length=-1"]),
            "arms.0.links.1.length must be > 0",
        ),
        ("zero inertia", Set(&["base.inertia=0"]), "base.inertia must be > 0"),
        (
            "zero link inertia",
            Set(&["arms.0.links.0.inertia=0.0"]),
            "arms.0.links.0.inertia must be > 0",
        ),
        ("zero horizon", Set(&["plan.horizon=0"]), "plan.horizon must be > 0"),
        ("negative smoothing", Set(&["optimal.smoothing=-1"]), "optimal.smoothing must be > 0"),
        ("zero zeta_bound", Set(&["optimal.zeta_bound=0"]), "optimal.zeta_bound must be > 0"),
        (
            "negative joint_rate_limit",
            Set(&["optimal.joint_rate_limit=-0.5"]),
            "optimal.joint_rate_limit must be > 0",
        ),
        (
            "negative feedback_gain",
            Set(&["plan.feedback_gain=-2"]),
            "plan.feedback_gain must be ≥ 0",
        ),
        ("NaN", Set(&["arms.0.links.1.length=nan"]), "arms.0.links.1.length must be finite"),
        ("inf", Set(&["base.mass=inf"]), "base.mass must be finite"),
        ("-inf in a point", Set(&["target.center.1=-inf"]), "target.center.1 must be finite"),
        (
            "joint count differs from link count",
            Set(&["arms.1.joint_angles_deg=[-100, 60]"]),
            "arms.1.joint_angles_deg has 2 values but the arm has 3 links",
        ),
        (
            "grapple count differs from arm count",
            Set(&["target.grapple=[[2, 1.5]]"]),
            "target.grapple has 1 point but there are 2 arms",
        ),
        (
            "capture_velocity count differs from arm count",
            Set(&["target.capture_velocity=[[0, 0], [0, 0], [0, 0]]"]),
            "target.capture_velocity has 3 velocities but there are 2 arms",
        ),
        (
            "zeta length",
            Set(&["plan.zeta=[0, 0, 0]"]),
            "plan.zeta has 3 values but there are 2 arms",
        ),
        ("samples = 1", Set(&["plan.samples=1"]), "plan.samples must be an integer ≥ 2, got 1"),
        (
            "samples = 2.5",
            Set(&["plan.samples=2.5"]),
            "plan.samples must be an integer ≥ 2, got 2.5",
        ),
        (
            "samples a string",
            Set(&["plan.samples=many"]),
            "plan.samples must be an integer, got a string",
        ),
        (
            "samples absurdly large",
            Set(&["plan.samples=100000000000"]),
            "plan.samples must be at most 1000000, got 100000000000",
        ),
        (
            "degree out of range",
            Set(&["optimal.degree=9"]),
            "optimal.degree must be an integer from 1 to 8, got 9",
        ),
        (
            "zero intervals",
            Set(&["optimal.intervals=0"]),
            "optimal.intervals must be an integer ≥ 1, got 0",
        ),
        (
            "threshold not below 1",
            Set(&["plan.jacobian_threshold=1"]),
            "plan.jacobian_threshold must be > 0 and < 1",
        ),
        (
            "com > length",
            Set(&["arms.0.links.1.com=1.5"]),
            "arms.0.links.1.com = 1.5 is outside [0, length] = [0, 1]",
        ),
        (
            "negative com",
            Set(&["arms.1.links.0.com=-0.1"]),
            "arms.1.links.0.com = -0.1 is outside [0, length] = [0, 1]",
        ),
        (
            "lower limit ≥ upper limit",
            Set(&["arms.0.joint_limits_deg=[[-170, 170], [10, -10], [-170, 170]]"]),
            "arms.0.joint_limits_deg.1 lower limit 10° must be below the upper limit -10°",
        ),
        (
            "equal limits",
            Set(&["arms.1.joint_limits_deg=[[-170, 170], [60, 60], [-170, 170]]"]),
            "arms.1.joint_limits_deg.1 lower limit 60° must be below the upper limit 60°",
        ),
        (
            "limit count differs from link count",
            Set(&["arms.0.joint_limits_deg=[[-170, 170]]"]),
            "arms.0.joint_limits_deg has 1 limit but the arm has 3 links",
        ),
        (
            "initial angle outside its limits",
            Set(&[
                "arms.0.joint_angles_deg=[80, -30, 175]",
                "arms.0.joint_limits_deg=[[-170, 170], [-170, 170], [-170, 170]]",
            ]),
            "arms.0.joint_angles_deg.2 = 175° is outside joint_limits_deg.2 [-170°, 170°]",
        ),
        (
            "an arm with 2 links",
            Text(|t| replace(t, "    { mass = 10.0, length = 1.0, inertia = 1.05 },\n]", "]")),
            "arms.0.links has 2 links but an arm needs at least 3",
        ),
        (
            "no arms",
            Text(|t| {
                let start = t.find("# Arm 1").unwrap_or(0);
                let end = t.find("# Target").unwrap_or(0);
                format!("arms = []\n{}{}", &t[..start], &t[end..])
            }),
            "arms must hold at least one arm",
        ),
        (
            "unreachable grapple point",
            Set(&["target.grapple.1=[4, -2]"]),
            "target.grapple.1 = [4, -2] is 3.8079 m from joint 1 of arms.1 at t = 0, farther than the arm's total length 3 m",
        ),
        (
            "unreachable after a base offset",
            Set(&["base.position=[-1.5, 0]"]),
            "target.grapple.0 = [2, 1.5] is 3.1623 m from joint 1 of arms.0 at t = 0, farther than the arm's total length 3 m",
        ),
        (
            "a grapple point far out of reach: compact numbers",
            Set(&["base.position=[1e308, 0]"]),
            "target.grapple.0 = [2, 1.5] is 1e308 m from joint 1 of arms.0 at t = 0, farther than the arm's total length 3 m",
        ),
        (
            "a point that is not a pair",
            Set(&["target.grapple.0=[2, 1.5, 0]"]),
            "target.grapple.0 must be a pair [x, y], got 3 values",
        ),
        (
            "a mount that is a number",
            Set(&["arms.0.mount=0.5"]),
            "arms.0.mount must be a pair [x, y], got a float",
        ),
        (
            "unknown key in [plan]",
            Set(&["plan.foo=1"]),
            "plan.foo is not a known key (expected one of: horizon, samples, zeta, feedback_gain, jacobian_threshold, dependent_threshold, zeta_law_threshold)",
        ),
        (
            "zeta_law_threshold not above 0",
            Set(&["plan.zeta_law_threshold=0"]),
            "plan.zeta_law_threshold must be > 0 and < 1",
        ),
        (
            "zeta_law_threshold not below 1",
            Set(&["plan.zeta_law_threshold=1.5"]),
            "plan.zeta_law_threshold must be > 0 and < 1",
        ),
        (
            "zeta_law_threshold a string",
            Set(&["plan.zeta_law_threshold=small"]),
            "plan.zeta_law_threshold must be a number, got a string",
        ),
        (
            "a link mass that is a string",
            Set(&["arms.1.links.2.mass=\"heavy\""]),
            "arms.1.links.2.mass must be a number, got a string",
        ),
        (
            "a coordinate that is a boolean",
            Set(&["target.grapple.0.1=true"]),
            "target.grapple.0.1 must be a number, got a boolean",
        ),
        (
            "a date-time",
            Set(&["base.mass=1979-05-27T07:32:00Z"]),
            "base.mass must be a number, got a date-time",
        ),
        (
            "no [base] table",
            Text(|t| {
                replace(
                    t,
                    "[base]\nmass = 500.0\ninertia = 83.61\nposition = [0.0, 0.0]\nattitude_deg = 0.0\n",
                    "",
                )
            }),
            "base.mass is missing",
        ),
        (
            "unknown keys come before the table's other errors",
            Set(&["base.mass=\"heavy\"", "base.zzz=1"]),
            "base.zzz is not a known key (expected one of: mass, inertia, position, attitude_deg)",
        ),
        (
            "tables are read in the documented order (base before arms)",
            Set(&["arms.0.mount=1", "base.mass=\"heavy\""]),
            "base.mass must be a number, got a string",
        ),
        (
            "a table's keys are read in the documented order (zeta before feedback_gain)",
            Set(&["plan.feedback_gain=\"high\"", "plan.zeta=1"]),
            "plan.zeta must be an array of numbers, got an integer",
        ),
        (
            "a name that is a path",
            Set(&["name=\"../escape\""]),
            "name must be a plain, non-empty file name (no / or \\), got \"../escape\"",
        ),
    ];
    assert!(cases.len() >= 18);

    let text = paper_text();
    for (description, edit, expected) in cases {
        let result = match edit {
            Set(list) => parse(&text, &sets(list)),
            Text(f) => parse(&f(&text), &[]),
        };
        let err = match result {
            Ok(_) => panic!("{description}: accepted"),
            Err(err) => err,
        };
        assert!(err.is_bad_input(), "{description}: {err:?}");
        if description == "TOML syntax" {
            assert!(matches!(err, Error::Syntax { .. }), "{description}: {err:?}");
        } else {
            assert!(matches!(err, Error::Invalid { .. }), "{description}: {err:?}");
        }
        assert_eq!(err.to_string(), expected, "{description}");
    }
}

#[test]
fn a_zeta_bound_beyond_any_motion_is_refused_naming_the_way_to_have_none() {
    let s = parse(MINIMAL, &sets(&["optimal.zeta_bound=1e6"])).expect("the largest bound");
    assert_eq!(s.optimal.zeta_bound, Some(1e6));
    let e = parse(MINIMAL, &sets(&["optimal.zeta_bound=1e15"])).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert_eq!(
        e.to_string(),
        "optimal.zeta_bound must be at most 1e6 rad/s, got 1e15 (leave the key out for no bound)"
    );
}

/// An angle or a link length too large to compute with is refused naming its key, not later as
/// a row of C dependent by construction (docs/scenario.md, "Validation").
#[test]
fn angles_and_lengths_beyond_what_the_model_computes_with_are_refused() {
    let text = paper_text();
    for (set, message) in [
        (
            "base.attitude_deg=1e300",
            "base.attitude_deg = 1e300° is beyond ±1000000°, the largest angle the model computes \
             with (the joint angles added to it would round away)",
        ),
        (
            "arms.1.mount_angle_deg=-2e6",
            "arms.1.mount_angle_deg = -2000000° is beyond ±1000000°, the largest angle the model \
             computes with (the joint angles added to it would round away)",
        ),
        (
            "arms.0.joint_angles_deg.2=1e300",
            "arms.0.joint_angles_deg.2 = 1e300° is beyond ±1000000°, the largest angle the model \
             computes with (the joint angles added to it would round away)",
        ),
        (
            "arms.0.links.0.length=1e300",
            "arms.0.links.0.length = 1e300 m is longer than 1000000 m, the longest link the model \
             computes with (its squares would overflow or drown the other links in round-off)",
        ),
    ] {
        let err = parse(&text, &sets(&[set])).expect_err(set);
        assert!(matches!(err, Error::Invalid { .. }), "{set}: {err:?}");
        assert_eq!(err.to_string(), message, "{set}");
    }
    // at the bounds, the scenario is valid
    for set in ["base.attitude_deg=-1e6", "arms.0.links.0.length=1e6"] {
        parse(&text, &sets(&[set])).expect(set);
    }
}
