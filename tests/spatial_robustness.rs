//! Robustness of the spatial planners (docs/scenario.md "URDF scenarios"): property tests over
//! random spatial robots written as URDF, planned by all three planners through `rpl plan`'s own
//! entry point (`commands::plan::run`), which writes through the output layer into a temporary
//! folder.
//!
//! Each case is a base of 100–1000 kg with a full inertia tensor and 1–3 arms of 3–7 revolute
//! joints mounted at random points of it: random unit axes, joint origins 0.2–1 m apart in
//! random directions and attitudes, random masses and physically valid tensors (random positive
//! second moments ∫x_i² dm, which give principal moments that satisfy the triangle inequality,
//! turned by a random inertial `rpy`), random start angles, base pose, grasp points, tumble
//! rates, horizons and small optimal meshes. Each grapple point lies 0.05–0.4 m from its grasp
//! point's start (half the arms), at 15–80 % of the arm's reach from its joint 1 (three in
//! eight), or beyond that reach (one in eight).
//!
//! Properties: no panic; `rpl plan` either refuses the scenario as bad input with a message and
//! writes nothing, or writes a summary row per planner whose status is one of docs/outputs.md's
//! status words, with a trajectory.csv exactly where that status writes one, a failure message
//! per failed planner naming it and its status, and no NaN or infinity in any file; every plan
//! with status ok or converged is reactionless (every sample's |ω0| ≤ 1e-9 rad/s) and captures
//! (grasp points within 1e-6 m of the grapple points).
//!
//! Run `cargo test --release --test spatial_robustness -- --nocapture` to see the tallies.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::Path;
use std::sync::Mutex;

use proptest::collection::vec;
use proptest::prelude::*;

use rpl::Error;
use rpl::config::{PlanConfig, PlannerChoice, Verbosity};
use rpl::model::spatial::algebra::rotation_of;
use rpl::output::csv_io::{read_summary, read_trajectory};
use rpl::trajectory::{Space, Status};

/// Cases of `random_spatial_robots` (each plans with all three planners).
const CASES: u32 = 40;
/// rad/s, the reactionless tolerance on every sample's base angular speed.
const BASE_RATE_TOL: f64 = 1e-9;
/// m, capture position error at T.
const CAPTURE_TOL: f64 = 1e-6;

/// One body's mass properties.
#[derive(Debug, Clone)]
struct InertialSpec {
    /// kg
    mass: f64,
    /// m, the CoM in the link frame
    com: [f64; 3],
    /// m², the second moments ∫x_i² dm / m about the CoM along the principal axes
    second_moments: [f64; 3],
    /// rad, the principal axes' attitude in the link frame
    rpy: [f64; 3],
}

impl InertialSpec {
    /// The principal moments I_xx = m (s_y + s_z), …: each at most the sum of the other two.
    fn principal(&self) -> [f64; 3] {
        let [x, y, z] = self.second_moments;
        [y + z, x + z, x + y].map(|s| self.mass * s)
    }

    fn urdf(&self) -> String {
        let [ixx, iyy, izz] = self.principal();
        format!(
            "    <inertial>\n      <origin xyz=\"{}\" rpy=\"{}\"/>\n      <mass value=\"{:?}\"/>\n      \
             <inertia ixx=\"{ixx:?}\" ixy=\"0\" ixz=\"0\" iyy=\"{iyy:?}\" iyz=\"0\" izz=\"{izz:?}\"/>\n    \
             </inertial>\n",
            words(&self.com),
            words(&self.rpy),
            self.mass
        )
    }
}

/// One revolute joint and the link it moves.
#[derive(Debug, Clone)]
struct JointSpec {
    /// the axis, as (cos of its polar angle, its azimuth): a uniform unit vector
    axis: (f64, f64),
    /// unit direction and length (m) of the joint's origin in its parent link's frame (for
    /// joint 1, its mount on the base)
    direction: (f64, f64),
    length: f64,
    /// rad, the joint frame's attitude in its parent link's frame
    rpy: [f64; 3],
    link: InertialSpec,
    /// deg, θ(0)
    angle_deg: f64,
}

#[derive(Debug, Clone)]
struct ArmSpec {
    joints: Vec<JointSpec>,
    /// m, the grasp point in the tip link's frame
    tip_offset: [f64; 3],
    /// where the grapple point is
    grapple: Grapple,
    /// its direction from the grasp point or joint 1, as (cos of the polar angle, azimuth)
    grapple_direction: (f64, f64),
}

/// Where an arm's grapple point lies.
#[derive(Debug, Clone)]
enum Grapple {
    /// this far (m) from the grasp point's start
    Near(f64),
    /// this fraction of the arm's reach from its joint 1 at t = 0 (above 1: out of reach)
    Reach(f64),
}

#[derive(Debug, Clone)]
struct RobotSpec {
    base: InertialSpec,
    /// m, the root frame's origin at t = 0
    base_position: [f64; 3],
    /// the base attitude at t = 0 as a rotation vector (rad)
    base_rotation: [f64; 3],
    arms: Vec<ArmSpec>,
    /// m, the target centre's offset from the grapple points' centroid
    center_offset: [f64; 3],
    /// rad/s, ω_t
    tumble_rate: [f64; 3],
    horizon: f64,
    samples: usize,
    /// the optimal planner's mesh and iteration limit
    intervals: usize,
    degree: usize,
    max_iterations: usize,
}

/// log-uniform in [lo, hi]
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

fn unit((cos_polar, azimuth): (f64, f64)) -> [f64; 3] {
    let s = (1.0 - cos_polar * cos_polar).max(0.0).sqrt();
    [s * azimuth.cos(), s * azimuth.sin(), cos_polar]
}

fn direction() -> impl Strategy<Value = (f64, f64)> {
    (-1.0..1.0f64, -PI..PI)
}

fn angles() -> impl Strategy<Value = [f64; 3]> {
    [-PI..PI, -PI..PI, -PI..PI]
}

fn inertial(
    mass: (f64, f64),
    com: f64,
    moments: (f64, f64),
) -> impl Strategy<Value = InertialSpec> {
    (
        log_uniform(mass.0, mass.1),
        [-com..com, -com..com, -com..com],
        [
            log_uniform(moments.0, moments.1),
            log_uniform(moments.0, moments.1),
            log_uniform(moments.0, moments.1),
        ],
        angles(),
    )
        .prop_map(|(mass, com, second_moments, rpy)| InertialSpec {
            mass,
            com,
            second_moments,
            rpy,
        })
}

fn joint_spec(first: bool) -> impl Strategy<Value = JointSpec> {
    // joint 1 sits on the base, 0.3–1 m from its origin; the others 0.2–1 m from the previous
    let length = if first { 0.3..1.0f64 } else { 0.2..1.0f64 };
    (
        direction(),
        direction(),
        length,
        angles(),
        inertial((1.0, 50.0), 0.3, (1e-3, 0.1)),
        -150.0..150.0f64,
    )
        .prop_map(|(axis, direction, length, rpy, link, angle_deg)| JointSpec {
            axis,
            direction,
            length,
            rpy,
            link,
            angle_deg,
        })
}

fn arm_spec() -> impl Strategy<Value = ArmSpec> {
    // arms of 6–7 joints three times as often as of 3–5, so that most robots have at least as
    // many joints as C has rows
    prop_oneof![1 => 3..=5usize, 3 => 6..=7usize].prop_flat_map(|n| {
        (
            joint_spec(true),
            vec(joint_spec(false), n - 1),
            [-0.3..0.3f64, -0.3..0.3f64, -0.3..0.3f64],
            prop_oneof![
                4 => (0.05..0.4f64).prop_map(Grapple::Near),
                3 => (0.15..0.8f64).prop_map(Grapple::Reach),
                1 => (1.05..1.5f64).prop_map(Grapple::Reach),
            ],
            direction(),
        )
            .prop_map(|(first, rest, tip_offset, grapple, grapple_direction)| {
                let joints = std::iter::once(first).chain(rest).collect();
                ArmSpec { joints, tip_offset, grapple, grapple_direction }
            })
    })
}

fn robot_spec() -> impl Strategy<Value = RobotSpec> {
    (1..=3usize).prop_flat_map(|a| {
        (
            (inertial((100.0, 1000.0), 0.1, (0.02, 0.3)), [-1.0..1.0f64, -1.0..1.0, -1.0..1.0]),
            [-PI..PI, -PI..PI, -PI..PI],
            vec(arm_spec(), a),
            ([-0.5..0.5f64, -0.5..0.5, -0.5..0.5], [-0.03..0.03f64, -0.03..0.03, -0.03..0.03]),
            (4.0..12.0f64, 41..=121usize),
            (2..=5usize, 2..=3usize, 10..=25usize),
        )
            .prop_map(
                |(
                    (base, base_position),
                    base_rotation,
                    arms,
                    (center_offset, tumble_rate),
                    (horizon, samples),
                    (intervals, degree, max_iterations),
                )| RobotSpec {
                    base,
                    base_position,
                    base_rotation,
                    arms,
                    center_offset,
                    tumble_rate,
                    horizon,
                    samples,
                    intervals,
                    degree,
                    max_iterations,
                },
            )
    })
}

/// Space-separated URDF numbers, each in full precision.
fn words(xs: &[f64]) -> String {
    xs.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(" ")
}

/// A TOML array of floats.
fn list(xs: &[f64]) -> String {
    format!("[{}]", xs.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(", "))
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

type Mat3 = [[f64; 3]; 3];

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn mat_vec(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    m.map(|row| row[0] * v[0] + row[1] * v[1] + row[2] * v[2])
}

fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            *x = (0..3).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    out
}

/// The rotation by `angle` about the unit `axis` (Rodrigues).
fn axis_rotation([x, y, z]: [f64; 3], angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    [
        [c + x * x * t, x * y * t - z * s, x * z * t + y * s],
        [y * x * t + z * s, c + y * y * t, y * z * t - x * s],
        [z * x * t - y * s, z * y * t + x * s, c + z * z * t],
    ]
}

/// URDF's rpy: R = Rz(yaw)·Ry(pitch)·Rx(roll).
fn rpy_matrix([roll, pitch, yaw]: [f64; 3]) -> Mat3 {
    let rz = axis_rotation([0.0, 0.0, 1.0], yaw);
    let ry = axis_rotation([0.0, 1.0, 0.0], pitch);
    let rx = axis_rotation([1.0, 0.0, 0.0], roll);
    mat_mul(&rz, &mat_mul(&ry, &rx))
}

impl RobotSpec {
    /// The arm's grasp point at t = 0 in inertial coordinates (`base` the base attitude), by
    /// the URDF's own frames: each joint frame is its parent link's frame composed with its
    /// origin, and its link's frame that turned by θ about the axis.
    fn grasp_point(&self, arm: &ArmSpec, base: &Mat3) -> [f64; 3] {
        let (mut rot, mut pos) = (*base, self.base_position);
        for joint in &arm.joints {
            pos = add(pos, mat_vec(&rot, unit(joint.direction).map(|v| v * joint.length)));
            let turn = axis_rotation(unit(joint.axis), joint.angle_deg.to_radians());
            rot = mat_mul(&rot, &mat_mul(&rpy_matrix(joint.rpy), &turn));
        }
        add(pos, mat_vec(&rot, arm.tip_offset))
    }

    /// The unit quaternion [w, x, y, z] of the base's rotation vector.
    fn base_quaternion(&self) -> [f64; 4] {
        let angle = norm(self.base_rotation);
        if angle == 0.0 {
            return [1.0, 0.0, 0.0, 0.0];
        }
        let (s, c) = (angle / 2.0).sin_cos();
        let [x, y, z] = self.base_rotation.map(|v| v / angle * s);
        [c, x, y, z]
    }

    /// The robot as URDF: the base link, then each arm's chain of links `a{k}_l{j}`.
    fn urdf(&self) -> String {
        let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"random\">\n");
        s += "  <link name=\"base\">\n";
        s += &self.base.urdf();
        s += "  </link>\n";
        for (k, arm) in self.arms.iter().enumerate() {
            for (j, joint) in arm.joints.iter().enumerate() {
                let parent = if j == 0 { "base".to_string() } else { format!("a{k}_l{}", j - 1) };
                let xyz = unit(joint.direction).map(|v| v * joint.length);
                s += &format!(
                    "  <joint name=\"a{k}_j{j}\" type=\"revolute\">\n    \
                     <origin xyz=\"{}\" rpy=\"{}\"/>\n    <parent link=\"{parent}\"/>\n    \
                     <child link=\"a{k}_l{j}\"/>\n    <axis xyz=\"{}\"/>\n    \
                     <limit lower=\"-6.2\" upper=\"6.2\" effort=\"100\" velocity=\"1\"/>\n  \
                     </joint>\n",
                    words(&xyz),
                    words(&joint.rpy),
                    words(&unit(joint.axis)),
                );
                s += &format!("  <link name=\"a{k}_l{j}\">\n{}  </link>\n", joint.link.urdf());
            }
        }
        s += "</robot>\n";
        s
    }

    /// The scenario naming `robot.urdf` (docs/scenario.md "URDF scenarios").
    fn toml(&self) -> String {
        let q = self.base_quaternion();
        let r = rotation_of(q);
        let mut s = String::from("name = \"random\"\n\n[robot]\nurdf = \"robot.urdf\"\n\n[base]\n");
        s += &format!("position = {}\norientation = {}\n", list(&self.base_position), list(&q));
        let mut grapple = Vec::new();
        for (k, arm) in self.arms.iter().enumerate() {
            s += &format!("\n[[arms]]\ntip = \"a{k}_l{}\"\n", arm.joints.len() - 1);
            s += &format!("tip_offset = {}\n", list(&arm.tip_offset));
            let angles: Vec<f64> = arm.joints.iter().map(|j| j.angle_deg).collect();
            s += &format!("joint_angles_deg = {}\n", list(&angles));
            // joint 1 in inertial coordinates, and the reach: the joint-to-joint segments and
            // the grasp point's distance from the last joint
            let (from, distance) = match arm.grapple {
                Grapple::Near(distance) => (self.grasp_point(arm, &r), distance),
                Grapple::Reach(fraction) => {
                    let mount = unit(arm.joints[0].direction).map(|v| v * arm.joints[0].length);
                    let j1 = add(self.base_position, mat_vec(&r, mount));
                    let reach: f64 = arm.joints[1..].iter().map(|j| j.length).sum::<f64>()
                        + norm(arm.tip_offset);
                    (j1, fraction * reach)
                }
            };
            grapple.push(add(from, unit(arm.grapple_direction).map(|v| v * distance)));
        }
        let a = grapple.len() as f64;
        let center: Vec<f64> = (0..3)
            .map(|i| grapple.iter().map(|g| g[i]).sum::<f64>() / a + self.center_offset[i])
            .collect();
        s += &format!("\n[target]\ncenter = {}\n", list(&center));
        s += &format!("tumble_rate = {}\n", list(&self.tumble_rate));
        let g: Vec<String> = grapple.iter().map(|g| list(g)).collect();
        s += &format!("grapple = [{}]\n", g.join(", "));
        s += &format!("\n[plan]\nhorizon = {:?}\nsamples = {}\n", self.horizon, self.samples);
        s += &format!(
            "\n[optimal]\nintervals = {}\ndegree = {}\nmax_iterations = {}\n",
            self.intervals, self.degree, self.max_iterations
        );
        s
    }
}

/// The first non-finite number in a CSV file's cells, if any.
fn non_finite_cell(path: &Path) -> Option<String> {
    let text = std::fs::read_to_string(path).ok()?;
    for (line, row) in text.lines().enumerate() {
        for cell in row.split(',') {
            if cell.trim().parse::<f64>().is_ok_and(|v| !v.is_finite()) {
                return Some(format!("{}:{}: {cell}", path.display(), line + 1));
            }
        }
    }
    None
}

/// Every file under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() { stack.push(p) } else { out.push(p) }
        }
    }
    out
}

/// Tallies across the cases: outcome → count.
static TALLY: Mutex<BTreeMap<String, usize>> = Mutex::new(BTreeMap::new());
static CASES_RUN: Mutex<(u32, f64)> = Mutex::new((0, 0.0));

fn record(key: String) {
    *TALLY.lock().unwrap().entry(key).or_default() += 1;
}

/// A short name for a bad-input refusal, for the tally.
fn refusal_kind(message: &str) -> &'static str {
    if message.contains("farther than the arm's reach") {
        "grapple point out of reach"
    } else if message.contains("vanishes") {
        "a row of C vanishes"
    } else {
        "other"
    }
}

/// `rpl plan SCENARIO --planner all --out OUT --quiet`, through the library.
fn plan_all(scenario: std::path::PathBuf, out: &Path) -> rpl::error::Result<()> {
    let config = PlanConfig {
        scenario,
        planner: PlannerChoice::All,
        out: Some(out.to_path_buf()),
        overrides: Vec::new(),
        verify: false,
        verbosity: Verbosity::Quiet,
        accept_unconverged: false,
    };
    rpl::commands::plan::run(&config)
}

/// Plans the case with `rpl plan --planner all` and checks what it wrote; `Err` describes a
/// broken property.
fn check_case(spec: &RobotSpec, dir: &Path) -> Result<(), String> {
    let (urdf, toml) = (spec.urdf(), spec.toml());
    std::fs::write(dir.join("robot.urdf"), &urdf).map_err(|e| e.to_string())?;
    let scenario = dir.join("random.toml");
    std::fs::write(&scenario, &toml).map_err(|e| e.to_string())?;
    let out = dir.join("out");
    let result = plan_all(scenario, &out);
    if let Err(e) = &result {
        let message = e.to_string();
        if message.trim().is_empty() {
            return Err(format!("an error without a message: {e:?}"));
        }
        if e.is_bad_input() {
            if out.exists() {
                return Err(format!("bad input ({message}) but {} was written", out.display()));
            }
            record(format!("bad input: {}", refusal_kind(&message)));
            if refusal_kind(&message) == "other" {
                eprintln!("bad input: {message}");
            }
            return Ok(());
        }
        if !matches!(e, Error::Runs(_)) {
            return Err(format!("failed work outside the planner runs: {e:?}"));
        }
    }
    for path in files_under(&out) {
        if let Some(cell) = non_finite_cell(&path) {
            return Err(format!("a non-finite number in {cell}"));
        }
    }
    let rows = read_summary(&out.join("summary.csv")).map_err(|e| format!("summary.csv: {e}"))?;
    if rows.len() != 3 {
        return Err(format!("{} summary rows", rows.len()));
    }
    let failures = match &result {
        Err(Error::Runs(failures)) => failures.clone(),
        _ => Vec::new(),
    };
    if std::env::var_os("SPATIAL_ROBUSTNESS_VERBOSE").is_some() {
        let n: usize = spec.arms.iter().map(|a| a.joints.len()).sum();
        eprintln!("n = {n}, rows of C = {}: {failures:?}", 3 * spec.arms.len() + 3);
    }
    if std::env::var("SPATIAL_DEBUG").is_ok() {
        let n: usize = spec.arms.iter().map(|a| a.joints.len()).sum();
        eprintln!("n = {n}, rows = {}: {failures:?}", 3 * spec.arms.len() + 3);
    }
    for row in &rows {
        let (planner, status) = (row.planner.as_str(), row.status);
        if !Status::ALL.contains(&status) {
            return Err(format!("{planner}: status {status} is not documented"));
        }
        record(format!("{planner} {status}"));
        let trajectory = out.join(planner).join("trajectory.csv");
        let written = status.is_success() || status == Status::LimitViolated;
        if trajectory.exists() != written {
            return Err(format!(
                "{planner}: status {status}, trajectory.csv written: {}",
                !written
            ));
        }
        let named = failures.iter().any(|f| f.starts_with(&format!("{planner}: {status}")));
        if named == status.is_success() {
            return Err(format!("{planner}: status {status}, failure messages {failures:?}"));
        }
        if !status.is_success() {
            continue;
        }
        let t = read_trajectory(&trajectory).map_err(|e| format!("{planner}: {e}"))?;
        if t.space != Space::Spatial || t.samples.len() != spec.samples {
            return Err(format!("{planner}: {:?}, {} samples", t.space, t.samples.len()));
        }
        let max_rate =
            t.samples.iter().map(|s| Space::Spatial.angular_speed(s.base())).fold(0.0, f64::max);
        if !(max_rate <= BASE_RATE_TOL) {
            return Err(format!("{planner}: status {status} but max |ω0| = {max_rate:e} rad/s"));
        }
        let capture = row.capture_pos_err.unwrap_or(f64::NAN);
        if !(capture <= CAPTURE_TOL) || !(row.max_base_rate.unwrap_or(f64::NAN) <= BASE_RATE_TOL) {
            return Err(format!("{planner}: status {status} but {row:?}"));
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: CASES,
        max_shrink_iters: 100,
        ..ProptestConfig::default()
    })]

    /// A random spatial robot: `rpl plan --planner all` refuses it as bad input or writes a
    /// documented status per planner, never a panic or a non-finite number, and its ok and
    /// converged plans are reactionless and capture.
    #[test]
    fn random_spatial_robots(spec in robot_spec()) {
        let start = std::time::Instant::now();
        let dir = tempfile::tempdir().unwrap();
        let checked = check_case(&spec, dir.path());
        prop_assert!(checked.is_ok(), "{}\n{}\n{}", checked.unwrap_err(), spec.toml(), spec.urdf());
        let mut cases = CASES_RUN.lock().unwrap();
        cases.0 += 1;
        cases.1 += start.elapsed().as_secs_f64();
        if cases.0 == CASES {
            eprintln!("random_spatial_robots: {} cases, {:.1} s", cases.0, cases.1);
            for (k, v) in TALLY.lock().unwrap().iter() {
                eprintln!("  {k}: {v}");
            }
        }
    }
}

/// One 7-joint arm (arm 1 of spatial_dual_arm.urdf, the other arm cut off): C has 6 rows, so the
/// null space has d = 1 dimension while ζ̇ has 3 components. The local planner's coordinates
/// took the one vector ⟂ range(J_ω N) that exists when d = 3A − 1 (here there are two), and
/// indexed out of bounds. Every planner plans it (the grapple point 0.24 m from the grasp
/// point), reactionless and capturing.
#[test]
fn one_seven_joint_arm_plans_with_every_planner() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let urdf = std::fs::read_to_string(root.join("spatial_dual_arm.urdf")).unwrap();
    let (start, end) = (urdf.find("  <!-- arm2").unwrap(), urdf.find("</robot>").unwrap());
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("one_arm.urdf"), format!("{}{}", &urdf[..start], &urdf[end..]))
        .unwrap();
    let toml = "name = \"one_arm\"\n[robot]\nurdf = \"one_arm.urdf\"\n\n[[arms]]\n\
                tip = \"arm1_gripper\"\ntip_offset = [0.0, 0.0, 0.35]\n\
                joint_angles_deg = [50.0, 70.0, 10.0, -125.0, 20.0, 55.0, 0.0]\n\n\
                [target]\ncenter = [2.2, 0.05, 0.5]\ntumble_rate = [0.006, -0.010, 0.016]\n\
                grapple = [[1.9, 0.42, 0.3]]\n\n[plan]\nhorizon = 30.0\nsamples = 301\n";
    let scenario = dir.path().join("one_arm.toml");
    std::fs::write(&scenario, toml).unwrap();
    let out = dir.path().join("out");
    let result = plan_all(scenario, &out);
    let rows = read_summary(&out.join("summary.csv")).unwrap();
    let statuses: Vec<String> = rows.iter().map(|r| r.status.to_string()).collect();
    assert_eq!(statuses, ["ok", "ok", "converged"], "{result:?}");
    for row in &rows {
        assert!(row.max_base_rate.unwrap() <= BASE_RATE_TOL, "{row:?}");
        assert!(row.capture_pos_err.unwrap() <= CAPTURE_TOL, "{row:?}");
    }
}
