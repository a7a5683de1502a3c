//! Robustness (the part 3): property tests over random but valid scenarios, planned through
//! the library, and over random mutations of `scenarios/paper.toml`, planned through the real
//! binary.
//!
//! * `random_valid_scenarios`: 1–4 arms of 3–6 links, masses and lengths over two orders of
//!   magnitude, random mounts, start, grapple points, horizons and tumble rates, written as TOML and
//!   loaded by the real loader. Nominal and local must each either give a plan that is finite,
//!   reactionless and reaches the grapple points, or fail with a planning status (never bad input,
//!   never a panic).
//! * `mutated_paper_toml`: random damage to the paper scenario's text. `rpl plan` must exit 0, 1
//!   or 2, never panic; exit 2 names the file or a key and writes nothing; exit 0/1 writes no
//!   NaN or infinity.
//!
//! Run `cargo test --test robustness -- --nocapture` to see the tallies.

mod common;
use common::files_under;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::sync::Mutex;

use proptest::collection::vec;
use proptest::prelude::*;

use rpl::Error;
use rpl::plan::{PlanOptions, by_name};
use rpl::reactionless::Problem;
use rpl::scenario::{self, Scenario};
use rpl::trajectory::Trajectory;

// ---------------------------------------------------------------------------------------------
// Random valid scenarios
// ---------------------------------------------------------------------------------------------

/// Cases of `random_valid_scenarios` (each plans with nominal and local).
const SCENARIO_CASES: u32 = 150;
/// Cases of `mutated_paper_toml` (each spawns `rpl plan`; most exit 2 at once, so this is cheap).
const MUTATION_CASES: u32 = 300;

/// The reactionless tolerance: |ω0| ≤ 1e-9 rad/s, relative to the peak joint rate when that is
/// above 1 rad/s.
const BASE_RATE_TOL: f64 = 1e-9;
/// m, capture position error at T.
const CAPTURE_TOL: f64 = 1e-6;

#[derive(Debug, Clone)]
struct LinkSpec {
    mass: f64,
    length: f64,
    /// inertia = m·l²/12 × factor
    inertia_factor: f64,
}

#[derive(Debug, Clone)]
struct ArmSpec {
    links: Vec<LinkSpec>,
    angles_deg: Vec<f64>,
    /// grapple distance from joint 1, as a fraction of the arm's reach
    reach_fraction: f64,
    /// rad, direction of the grapple point from joint 1
    direction: f64,
    /// joint limits ±limit_deg around 0 (every initial angle lies inside), or none
    limit_deg: Option<f64>,
}

#[derive(Debug, Clone)]
struct ScenarioSpec {
    base_mass: f64,
    /// base inertia = m·s²/6 for a square base of side s
    base_side: f64,
    base_position: [f64; 2],
    base_attitude_deg: f64,
    /// m, radius of the circle the mounts sit on
    mount_radius: f64,
    /// rad, angle of the first mount on the circle
    mount_phase: f64,
    arms: Vec<ArmSpec>,
    /// m, target center offset from the grapple points' centroid
    center_offset: [f64; 2],
    tumble_rate: f64,
    horizon: f64,
    samples: usize,
    feedback_gain: Option<f64>,
    zeta: Option<Vec<f64>>,
}

/// log-uniform in [lo, hi]
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

fn link_spec() -> impl Strategy<Value = LinkSpec> {
    (log_uniform(1.0, 100.0), log_uniform(0.3, 3.0), 0.5..2.0f64)
        .prop_map(|(mass, length, inertia_factor)| LinkSpec { mass, length, inertia_factor })
}

fn arm_spec() -> impl Strategy<Value = ArmSpec> {
    (3..=6usize).prop_flat_map(|n| {
        (
            vec(link_spec(), n),
            vec(-150.0..150.0f64, n),
            0.3..0.8f64,
            -std::f64::consts::PI..std::f64::consts::PI,
            prop_oneof![3 => Just(None), 1 => (160.0..179.0f64).prop_map(Some)],
        )
            .prop_map(|(links, angles_deg, reach_fraction, direction, limit_deg)| {
                ArmSpec { links, angles_deg, reach_fraction, direction, limit_deg }
            })
    })
}

fn scenario_spec() -> impl Strategy<Value = ScenarioSpec> {
    (1..=4usize).prop_flat_map(|a| {
        (
            (
                log_uniform(50.0, 5000.0),
                0.5..3.0f64,
                [-1.0..1.0f64, -1.0..1.0f64],
                -180.0..180.0f64,
            ),
            (0.3..1.5f64, -std::f64::consts::PI..std::f64::consts::PI),
            vec(arm_spec(), a),
            ([-1.0..1.0f64, -1.0..1.0f64], -0.05..0.05f64),
            (5.0..60.0f64, 201..=601usize),
            prop_oneof![Just(None), (0.5..5.0f64).prop_map(Some)],
            prop_oneof![3 => Just(None), 1 => vec(-0.05..0.05f64, a).prop_map(Some)],
        )
            .prop_map(
                |(
                    (base_mass, base_side, base_position, base_attitude_deg),
                    (mount_radius, mount_phase),
                    arms,
                    (center_offset, tumble_rate),
                    (horizon, samples),
                    feedback_gain,
                    zeta,
                )| ScenarioSpec {
                    base_mass,
                    base_side,
                    base_position,
                    base_attitude_deg,
                    mount_radius,
                    mount_phase,
                    arms,
                    center_offset,
                    tumble_rate,
                    horizon,
                    samples,
                    feedback_gain,
                    zeta,
                },
            )
    })
}

/// TOML float: `{:?}` always has a decimal point or an exponent.
fn f(x: f64) -> String {
    format!("{x:?}")
}

fn list(xs: &[f64]) -> String {
    format!("[{}]", xs.iter().map(|&x| f(x)).collect::<Vec<_>>().join(", "))
}

impl ScenarioSpec {
    /// The scenario as TOML (docs/scenario.md).
    fn toml(&self) -> String {
        let mut s = String::from("name = \"random\"\n\n[base]\n");
        s += &format!("mass = {}\n", f(self.base_mass));
        s += &format!("inertia = {}\n", f(self.base_mass * self.base_side * self.base_side / 6.0));
        s += &format!("position = {}\n", list(&self.base_position));
        s += &format!("attitude_deg = {}\n", f(self.base_attitude_deg));
        let a = self.arms.len();
        let (sin_b, cos_b) = self.base_attitude_deg.to_radians().sin_cos();
        let mut grapple = Vec::with_capacity(a);
        for (k, arm) in self.arms.iter().enumerate() {
            let phi = self.mount_phase + 2.0 * std::f64::consts::PI * k as f64 / a as f64;
            let mount = [self.mount_radius * phi.cos(), self.mount_radius * phi.sin()];
            s += "\n[[arms]]\n";
            s += &format!("mount = {}\n", list(&mount));
            s += &format!("mount_angle_deg = {}\n", f(phi.to_degrees()));
            s += &format!("joint_angles_deg = {}\n", list(&arm.angles_deg));
            if let Some(lim) = arm.limit_deg {
                let pairs: Vec<String> =
                    arm.links.iter().map(|_| format!("[{}, {}]", f(-lim), f(lim))).collect();
                s += &format!("joint_limits_deg = [{}]\n", pairs.join(", "));
            }
            s += "links = [\n";
            for l in &arm.links {
                s += &format!(
                    "    {{ mass = {}, length = {}, inertia = {} }},\n",
                    f(l.mass),
                    f(l.length),
                    f(l.mass * l.length * l.length / 12.0 * l.inertia_factor)
                );
            }
            s += "]\n";
            // joint 1 in inertial coordinates at t = 0
            let j1 = [
                self.base_position[0] + cos_b * mount[0] - sin_b * mount[1],
                self.base_position[1] + sin_b * mount[0] + cos_b * mount[1],
            ];
            let reach: f64 = arm.links.iter().map(|l| l.length).sum();
            let d = arm.reach_fraction * reach;
            grapple.push([j1[0] + d * arm.direction.cos(), j1[1] + d * arm.direction.sin()]);
        }
        let centroid = [
            grapple.iter().map(|g| g[0]).sum::<f64>() / a as f64,
            grapple.iter().map(|g| g[1]).sum::<f64>() / a as f64,
        ];
        let center = [centroid[0] + self.center_offset[0], centroid[1] + self.center_offset[1]];
        s += "\n[target]\n";
        s += &format!("center = {}\n", list(&center));
        s += &format!("tumble_rate = {}\n", f(self.tumble_rate));
        let g: Vec<String> = grapple.iter().map(|g| list(g)).collect();
        s += &format!("grapple = [{}]\n", g.join(", "));
        s += "\n[plan]\n";
        s += &format!("horizon = {}\n", f(self.horizon));
        s += &format!("samples = {}\n", self.samples);
        if let Some(k) = self.feedback_gain {
            s += &format!("feedback_gain = {}\n", f(k));
        }
        if let Some(z) = &self.zeta {
            s += &format!("zeta = {}\n", list(z));
        }
        s
    }
}

/// How one planner run on a valid scenario ended.
#[derive(Debug)]
enum Outcome {
    /// a plan that is finite, reactionless and reaches the grapple points (status ok or limit_violated)
    Plan(String),
    /// a clean planning failure with its status word
    Failed(String),
    /// a plan whose status claims success but whose end-effectors miss the grapple points by this
    /// many metres (the bug `random_valid_scenarios_reach_grapple` asserts against)
    Missed(String, f64),
}

fn all_finite(t: &Trajectory) -> Option<String> {
    for s in &t.samples {
        let scalars = [s.t, s.ke, s.power, s.energy];
        let vectors = [s.q(), s.dq(), s.ddq(), s.tau(), s.zeta()];
        if scalars
            .iter()
            .chain(vectors.iter().flat_map(|v| v.iter()))
            .chain(s.base().iter())
            .chain(s.ee_values())
            .any(|x| !x.is_finite())
        {
            return Some(format!("non-finite value in the sample at t = {}", s.t));
        }
    }
    None
}

/// Plans `scenario` with planner `name` and checks the outcome; `Err` describes a broken property.
fn check_planner(scenario: &Scenario, name: &str) -> Result<Outcome, String> {
    let problem = Problem::new(scenario);
    let planner = by_name(name).ok_or_else(|| format!("no planner {name}"))?;
    match planner.plan(&problem, &PlanOptions::default()) {
        Ok(out) => {
            let t = &out.trajectory;
            let status = out.summary.status.to_string();
            if !["ok", "limit_violated"].contains(&status.as_str()) {
                return Err(format!("{name}: unexpected status {status} for a written plan"));
            }
            if t.samples.len() != scenario.plan.samples {
                return Err(format!(
                    "{name}: {} samples, expected {}",
                    t.samples.len(),
                    scenario.plan.samples
                ));
            }
            if let Some(e) = all_finite(t) {
                return Err(format!("{name}: {e}"));
            }
            let last = t.samples.last().expect("at least 2 samples");
            if t.samples[0].t != 0.0 || last.t != scenario.plan.horizon {
                return Err(format!(
                    "{name}: samples span {} … {}, expected 0 … {}",
                    t.samples[0].t, last.t, scenario.plan.horizon
                ));
            }
            let peak_rate =
                t.samples.iter().flat_map(|s| s.dq().iter()).fold(0.0f64, |m, v| m.max(v.abs()));
            let max_base_rate = t.samples.iter().fold(0.0f64, |m, s| m.max(s.base()[5].abs()));
            if max_base_rate > BASE_RATE_TOL * peak_rate.max(1.0) {
                return Err(format!(
                    "{name}: not reactionless: max |base_rate| = {max_base_rate:e} (peak joint rate {peak_rate:e})"
                ));
            }
            let mut capture = 0.0f64;
            for (k, ee) in last.ees().enumerate() {
                let g = scenario.target.grapple[k];
                capture = capture.max((ee[0] - g[0]).hypot(ee[1] - g[1]));
            }
            rpl::output::csv_io::trajectory_bytes(t)
                .map_err(|e| format!("{name}: the plan cannot be written: {e}"))?;
            rpl::output::csv_io::summary_bytes(std::slice::from_ref(&out.summary))
                .map_err(|e| format!("{name}: the summary cannot be written: {e}"))?;
            if capture > CAPTURE_TOL {
                return Ok(Outcome::Missed(status, capture));
            }
            Ok(Outcome::Plan(status))
        }
        Err(e) if e.is_bad_input() => {
            Err(format!("{name}: a valid scenario was refused as bad input: {e}"))
        }
        Err(e @ Error::Singular { .. }) => {
            let Error::Singular { t, ref detail, .. } = e else { unreachable!() };
            if !(t.is_finite() && (0.0..=scenario.plan.horizon).contains(&t)) {
                return Err(format!("{name}: singularity reported at t = {t}, outside [0, T]"));
            }
            // the reason is either a measure below its threshold or a crossing between steps
            if !(detail.contains("is below plan.")
                || detail.contains("changed sign")
                || detail.contains("exactly singular")
                || detail.contains("vanished"))
            {
                return Err(format!("{name}: singularity reported without a reason: {detail}"));
            }
            Ok(Outcome::Failed(e.status().expect("a singularity has a status").to_string()))
        }
        Err(e @ Error::Failed { .. }) => {
            Ok(Outcome::Failed(e.status().expect("Failed has a status").to_string()))
        }
        Err(e) => Err(format!("{name}: unexpected error {e:?}")),
    }
}

/// Tallies across the cases of `random_valid_scenarios`: (planner, outcome) → count.
static TALLY: Mutex<BTreeMap<String, usize>> = Mutex::new(BTreeMap::new());
static CASES_RUN: Mutex<(u32, f64)> = Mutex::new((0, 0.0));

fn record(key: String) {
    *TALLY.lock().unwrap().entry(key).or_default() += 1;
}

fn tally_key(name: &str, outcome: &Outcome) -> String {
    match outcome {
        Outcome::Plan(s) => format!("{name} plan {s}"),
        Outcome::Failed(s) => format!("{name} failed {s}"),
        Outcome::Missed(s, miss) => {
            format!("{name} BUG status {s} but capture missed by 1e{} m", miss.log10().floor())
        }
    }
}

/// Loads the generated TOML with the real loader; a refusal breaks the property.
fn load_valid(spec: &ScenarioSpec) -> Result<(String, Scenario), TestCaseError> {
    let text = spec.toml();
    match scenario::from_str(&text, "random", Path::new("random.toml"), &[]) {
        Ok(sc) => Ok((text, sc)),
        Err(e) => Err(TestCaseError::fail(format!("valid scenario refused: {e}\n{text}"))),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: SCENARIO_CASES, max_shrink_iters: 200, ..ProptestConfig::default() })]

    /// A random valid scenario: the loader accepts it, and nominal and local each give a finite,
    /// reactionless, writable plan or a clean planning failure (a singularity at a time in [0, T]
    /// with its measure below its threshold, or another planning status), never bad input.
    /// Plans that claim success but miss the grapple points are counted here (see the tally) and
    /// asserted against in `random_valid_scenarios_reach_grapple`.
    #[test]
    fn random_valid_scenarios(spec in scenario_spec()) {
        let start = std::time::Instant::now();
        let (text, sc) = load_valid(&spec)?;
        for name in ["nominal", "local"] {
            let outcome = check_planner(&sc, name);
            prop_assert!(outcome.is_ok(), "{}\n{text}", outcome.unwrap_err());
            let o = outcome.unwrap();
            record(tally_key(name, &o));
        }
        let mut cases = CASES_RUN.lock().unwrap();
        cases.0 += 1;
        cases.1 += start.elapsed().as_secs_f64();
        if cases.0 == SCENARIO_CASES {
            eprintln!("random_valid_scenarios: {} cases, {:.1} s planning", cases.0, cases.1);
            for (k, v) in TALLY.lock().unwrap().iter() {
                eprintln!("  {k}: {v}");
            }
        }
    }

    /// The same scenarios, asserting the capture part of the property: a plan
    /// whose status says ok reaches its grapple points within 1e-6 m.
    #[test]
    fn random_valid_scenarios_reach_grapple(spec in scenario_spec()) {
        let (text, sc) = load_valid(&spec)?;
        for name in ["nominal", "local"] {
            match check_planner(&sc, name) {
                Err(e) => prop_assert!(false, "{}\n{}", e, text),
                Ok(Outcome::Missed(status, miss)) => {
                    prop_assert!(false, "{name}: status {status} but the plan misses the grapple points by {miss:e} m\n{text}")
                }
                Ok(_) => {}
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Random mutations of scenarios/paper.toml, through the real binary
// ---------------------------------------------------------------------------------------------

/// One way to damage the scenario text.
#[derive(Debug, Clone)]
enum Mutation {
    /// delete line `i` (mod the line count)
    DeleteLine(usize),
    /// replace the value of the `i`-th `key = value` line with this TOML text
    ReplaceValue(usize, &'static str),
    /// replace the `j`-th number of the `i`-th `key = value` line with this TOML text
    ReplaceNumber(usize, usize, &'static str),
    /// duplicate the `i`-th `key = value` line
    DuplicateKey(usize),
    /// keep only the first `fraction` of the bytes
    Truncate(f64),
    /// insert bytes that are not UTF-8 at `fraction` of the length
    NonUtf8(f64, Vec<u8>),
    /// rename the key of the `i`-th `key = value` line
    RenameKey(usize, &'static str),
}

const VALUES: &[&str] = &[
    "\"x\"",
    "true",
    "[]",
    "[1.0, 2.0, 3.0]",
    "{}",
    "{ a = 1 }",
    "1979-05-27T07:32:00Z",
    "[[1.0, 2.0]]",
    "\"\"",
];
const NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "1e-308",
    "-1e-308",
    "-1.0",
    "0",
    "0.0",
    "-0.0",
    "nan",
    "+nan",
    "-nan",
    "inf",
    "-inf",
    "9223372036854775807",
    "-9223372036854775808",
    "5e-324",
    "1.7976931348623157e308",
    "1e400",
    "2.5",
    "-3",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        1 => any::<usize>().prop_map(Mutation::DeleteLine),
        2 => (any::<usize>(), proptest::sample::select(VALUES)).prop_map(|(i, v)| Mutation::ReplaceValue(i, v)),
        4 => (any::<usize>(), any::<usize>(), proptest::sample::select(NUMBERS))
            .prop_map(|(i, j, v)| Mutation::ReplaceNumber(i, j, v)),
        1 => any::<usize>().prop_map(Mutation::DuplicateKey),
        1 => (0.0..1.0f64).prop_map(Mutation::Truncate),
        1 => (0.0..1.0f64, proptest::sample::select(vec![vec![0xff], vec![0xc3], vec![0xfe, 0xff], vec![0x80, 0x80], vec![0xed, 0xa0, 0x80]]))
            .prop_map(|(p, b)| Mutation::NonUtf8(p, b)),
        1 => (any::<usize>(), proptest::sample::select(vec!["massx", "Mass", "horizon2", "links ", "x", "arms", "name"]))
            .prop_map(|(i, k)| Mutation::RenameKey(i, k)),
    ]
}

/// Byte ranges of the lines of `text` that look like `key = value` (not comments or headers).
fn assignment_lines(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, &b) in text.iter().enumerate() {
        if b == b'\n' || i + 1 == text.len() {
            let end = if b == b'\n' { i } else { i + 1 };
            let line = &text[start..end];
            let trimmed: Vec<u8> =
                line.iter().copied().skip_while(|c| c.is_ascii_whitespace()).collect();
            if !trimmed.is_empty()
                && trimmed[0] != b'#'
                && trimmed[0] != b'['
                && line.contains(&b'=')
            {
                out.push((start, end));
            }
            start = i + 1;
        }
    }
    out
}

fn apply(text: &mut Vec<u8>, m: &Mutation) {
    let lines = assignment_lines(text);
    let pick = |i: usize| lines[i % lines.len()];
    let needs_line = matches!(
        m,
        Mutation::ReplaceValue(..)
            | Mutation::ReplaceNumber(..)
            | Mutation::DuplicateKey(_)
            | Mutation::RenameKey(..)
    );
    if needs_line && lines.is_empty() {
        return; // an earlier mutation left no `key = value` line
    }
    match m {
        Mutation::DeleteLine(i) => {
            let all: Vec<&[u8]> = text.split(|&b| b == b'\n').collect();
            let i = i % all.len();
            let kept: Vec<&[u8]> =
                all.iter().enumerate().filter(|&(k, _)| k != i).map(|(_, l)| *l).collect();
            *text = kept.join(&b'\n');
        }
        Mutation::ReplaceValue(i, v) => {
            let (s, e) = pick(*i);
            let eq = s + text[s..e].iter().position(|&b| b == b'=').unwrap();
            // a value that runs over several lines (`links = [`) loses only its first line's part
            text.splice(eq + 1..e, format!(" {v}").into_bytes());
        }
        Mutation::ReplaceNumber(i, j, v) => {
            let (s, e) = pick(*i);
            let eq = s + text[s..e].iter().position(|&b| b == b'=').unwrap();
            let line = &text[eq + 1..e];
            // numbers: maximal runs of [0-9.eE+-] that hold a digit
            let mut runs = Vec::new();
            let mut k = 0;
            while k < line.len() {
                if line[k].is_ascii_digit() || line[k] == b'-' || line[k] == b'.' {
                    let st = k;
                    while k < line.len()
                        && (line[k].is_ascii_alphanumeric() || b"+-.".contains(&line[k]))
                    {
                        k += 1;
                    }
                    if line[st..k].iter().any(u8::is_ascii_digit) {
                        runs.push((eq + 1 + st, eq + 1 + k));
                    }
                } else {
                    k += 1;
                }
            }
            if let Some(&(a, b)) = runs.get(j % runs.len().max(1)) {
                text.splice(a..b, v.bytes());
            } else {
                text.splice(eq + 1..e, format!(" {v}").into_bytes());
            }
        }
        Mutation::DuplicateKey(i) => {
            let (s, e) = pick(*i);
            let mut line = text[s..e].to_vec();
            line.push(b'\n');
            text.splice(s..s, line);
        }
        Mutation::Truncate(p) => {
            let n = (*p * text.len() as f64) as usize;
            text.truncate(n);
        }
        Mutation::NonUtf8(p, bytes) => {
            let n = (*p * text.len() as f64) as usize;
            text.splice(n..n, bytes.iter().copied());
        }
        Mutation::RenameKey(i, k) => {
            let (s, e) = pick(*i);
            let eq = s + text[s..e].iter().position(|&b| b == b'=').unwrap();
            let key_start =
                s + text[s..eq].iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(0);
            text.splice(key_start..eq, format!("{k} ").into_bytes());
        }
    }
}

fn paper_bytes() -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml"))
        .expect("paper.toml")
}

/// A field that reads as a NaN or an infinity (`NaN`, `inf`, `-inf`, `infinity`, …).
fn non_finite_field(csv_text: &str) -> Option<String> {
    csv_text
        .lines()
        .flat_map(|l| l.split(','))
        .find(|f| f.trim().parse::<f64>().is_ok_and(|x| !x.is_finite()))
        .map(str::to_string)
}

/// The first word of an `error:` message is the file or a dotted key (`arms.0.links.2.mass`).
fn names_key_or_file(stderr: &str, file: &Path) -> bool {
    let Some(msg) = stderr.lines().find_map(|l| l.strip_prefix("error: ")) else { return false };
    if msg.starts_with(&*file.to_string_lossy()) {
        return true;
    }
    let word = msg.split_whitespace().next().unwrap_or("");
    !word.is_empty()
        && word.split('.').all(|seg| {
            !seg.is_empty() && seg.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        })
}

static MUTATION_TALLY: Mutex<BTreeMap<String, usize>> = Mutex::new(BTreeMap::new());
static MUTATION_RUN: Mutex<(u32, f64)> = Mutex::new((0, 0.0));

proptest! {
    #![proptest_config(ProptestConfig { cases: MUTATION_CASES, max_shrink_iters: 100, ..ProptestConfig::default() })]

    /// 1–2 random mutations of the paper scenario: `rpl plan --planner nominal` exits 0, 1 or 2,
    /// never panics; exit 2 has a message naming the file or a key and leaves the output folder
    /// empty; exit 0 or 1 writes no NaN or infinity in any CSV.
    #[test]
    fn mutated_paper_toml(mutations in vec(mutation(), 1..=2)) {
        let start = std::time::Instant::now();
        let mut text = paper_bytes();
        for m in &mutations {
            apply(&mut text, m);
        }
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("mutant.toml");
        std::fs::write(&file, &text).unwrap();
        let out = dir.path().join("out");
        let res = Command::new(env!("CARGO_BIN_EXE_rpl"))
            .args(["plan", "--planner", "nominal", "--quiet", "--out"])
            .arg(&out)
            .arg(&file)
            .env_remove("RUST_BACKTRACE")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&res.stderr).into_owned();
        let shown = String::from_utf8_lossy(&text).into_owned();
        let code = res.status.code();
        prop_assert!(matches!(code, Some(0..=2)), "exit {:?} (signal or panic)\nstderr: {stderr}\n{shown}", res.status);
        prop_assert!(!stderr.contains("panicked") && !stderr.contains("RUST_BACKTRACE"), "panic: {stderr}\n{shown}");
        prop_assert!(res.stdout.is_empty(), "--quiet printed on stdout: {}", String::from_utf8_lossy(&res.stdout));
        let written = files_under(&out);
        match code {
            Some(2) => {
                prop_assert!(names_key_or_file(&stderr, &file), "exit 2 without a key or the file: {stderr:?}\n{shown}");
                prop_assert!(written.is_empty(), "exit 2 but files were written: {written:?}\n{stderr}");
            }
            Some(c) => {
                if c == 1 {
                    prop_assert!(stderr.starts_with("error: "), "exit 1 without a reason: {stderr:?}");
                }
                // a planning run, failed or not, always leaves its summary row
                // (docs/outputs.md#failed-planners)
                let summary = std::fs::read_to_string(out.join("summary.csv"));
                prop_assert!(summary.is_ok(), "exit {c} without summary.csv\n{stderr}\n{shown}");
                let summary = summary.unwrap_or_default();
                let rows: Vec<&str> = summary.lines().skip(1).collect();
                prop_assert!(rows.len() == 1 && rows[0].contains(",nominal,"), "summary rows {rows:?}");
                prop_assert_eq!(c == 0, rows[0].contains(",nominal,ok,"), "exit {} with row {}", c, rows[0]);
                for p in written.iter().filter(|p| p.extension().is_some_and(|e| e == "csv")) {
                    let csv = std::fs::read_to_string(p).unwrap();
                    prop_assert!(non_finite_field(&csv).is_none(), "{} holds {:?}\n{shown}", p.display(), non_finite_field(&csv));
                }
            }
            None => unreachable!(),
        }
        *MUTATION_TALLY.lock().unwrap().entry(format!("exit {}", code.unwrap())).or_default() += 1;
        let mut run = MUTATION_RUN.lock().unwrap();
        run.0 += 1;
        run.1 += start.elapsed().as_secs_f64();
        if run.0 == MUTATION_CASES {
            eprintln!("mutated_paper_toml: {} cases, {:.1} s", run.0, run.1);
            for (k, v) in MUTATION_TALLY.lock().unwrap().iter() {
                eprintln!("  {k}: {v}");
            }
        }
    }
}
