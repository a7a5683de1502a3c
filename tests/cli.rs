//! `rpl plan` end to end through the real binary, in temporary folders (docs/outputs.md): every
//! validation failure exits 2 naming its key and writes nothing; the output layout, headers,
//! `--quiet` and the default output folder; the singular scenario (docs/model.md §4.5); what the
//! planners report on stderr; `rpl completions`.

mod common;
use common::files_under;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use tempfile::TempDir;

fn rpl() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rpl"));
    c.env_remove("RUST_BACKTRACE");
    c
}

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(format!("{name}.toml"))
}

fn paper_text() -> String {
    std::fs::read_to_string(scenario("paper")).unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Runs `rpl plan FILE --out TMP/out ARGS…`.
fn plan(file: &Path, out: &Path, args: &[&str]) -> Output {
    rpl().arg("plan").arg(file).arg("--out").arg(out).args(args).output().unwrap()
}

/// Asserts a bad-input run: exit 2, `needle` (a key or the file) in the `error:` message, no
/// panic, and no file in the output folder.
fn assert_bad_input(file: &Path, args: &[&str], needle: &str) {
    let tmp = TempDir::new().unwrap();
    let out = tmp.path().join("out");
    let res = plan(file, &out, args);
    let stderr = text(&res.stderr);
    assert_eq!(res.status.code(), Some(2), "args {args:?}: stderr {stderr}");
    assert!(stderr.starts_with("error: "), "args {args:?}: stderr {stderr:?}");
    assert!(stderr.contains(needle), "args {args:?}: stderr {stderr:?} does not name {needle:?}");
    assert!(!stderr.contains("panicked") && !stderr.contains("RUST_BACKTRACE"), "{stderr}");
    assert!(files_under(&out).is_empty(), "args {args:?}: wrote {:?}", files_under(&out));
    assert!(!out.exists(), "args {args:?}: created the output folder");
}

/// A bad `--set KEY=VALUE` on the paper scenario.
fn bad_set(set: &str, key: &str) {
    assert_bad_input(&scenario("paper"), &["--planner", "nominal", "--set", set], key);
}

/// A bad scenario text, written to a temporary file.
fn bad_text(body: &str, needle_is_key: Option<&str>) {
    let tmp = TempDir::new().unwrap();
    let file = tmp.path().join("bad.toml");
    std::fs::write(&file, body).unwrap();
    let needle = needle_is_key.map_or_else(|| file.display().to_string(), str::to_string);
    assert_bad_input(&file, &["--planner", "nominal"], &needle);
}

// --- the validation rules of docs/scenario.md: exit 2, the key named, nothing written ------

#[test]
fn syntax_error_names_the_file() {
    bad_text("[base\nmass = 500.0\n", None);
}

#[test]
fn non_utf8_file_names_the_file() {
    let tmp = TempDir::new().unwrap();
    let file = tmp.path().join("latin1.toml");
    let mut bytes = paper_text().into_bytes();
    bytes.splice(0..0, [0xff, 0xfe, b'\n']);
    std::fs::write(&file, bytes).unwrap();
    assert_bad_input(&file, &["--planner", "nominal"], &file.display().to_string());
}

#[test]
fn missing_file_names_the_file() {
    let tmp = TempDir::new().unwrap();
    let file = tmp.path().join("nowhere.toml");
    assert_bad_input(&file, &["--planner", "nominal"], &file.display().to_string());
}

#[test]
fn wrong_type_names_the_key() {
    bad_set("base.mass=\"heavy\"", "base.mass");
    bad_set("arms.0.links=3", "arms.0.links");
}

#[test]
fn unknown_key_names_the_key() {
    bad_set("base.colour=\"grey\"", "base.colour");
    bad_set("arms.1.links.0.density=2.7", "arms.1.links.0.density");
}

#[test]
fn missing_key_names_the_key() {
    let body: String = paper_text()
        .lines()
        .filter(|l| !l.starts_with("horizon"))
        .map(|l| format!("{l}\n"))
        .collect();
    bad_text(&body, Some("plan.horizon"));
    let body: String = paper_text()
        .lines()
        .filter(|l| !l.starts_with("center"))
        .map(|l| format!("{l}\n"))
        .collect();
    bad_text(&body, Some("target.center"));
}

#[test]
fn non_positive_mass_names_the_key() {
    bad_set("arms.0.links.1.mass=0", "arms.0.links.1.mass");
    bad_set("base.mass=-500", "base.mass");
}

#[test]
fn non_positive_length_names_the_key() {
    bad_set("arms.1.links.0.length=-1.0", "arms.1.links.0.length");
}

#[test]
fn non_positive_inertia_names_the_key() {
    bad_set("base.inertia=0", "base.inertia");
    bad_set("arms.0.links.2.inertia=-1.05", "arms.0.links.2.inertia");
}

#[test]
fn nan_and_inf_name_the_key() {
    bad_set("arms.0.links.2.inertia=nan", "arms.0.links.2.inertia");
    bad_set("target.tumble_rate=inf", "target.tumble_rate");
    bad_set("target.grapple.0.1=-inf", "target.grapple.0.1");
}

#[test]
fn joint_count_not_link_count_names_the_key() {
    bad_set("arms.0.joint_angles_deg=[80.0, -30.0]", "arms.0.joint_angles_deg");
}

#[test]
fn grapple_count_not_arm_count_names_the_key() {
    bad_set("target.grapple=[[2.0, 1.5]]", "target.grapple");
    bad_set("plan.zeta=[0.0]", "plan.zeta");
}

#[test]
fn horizon_not_positive_names_the_key() {
    bad_set("plan.horizon=0", "plan.horizon");
    bad_set("plan.horizon=-30", "plan.horizon");
}

#[test]
fn unreachable_grapple_names_the_key() {
    bad_set("target.grapple.1=[10.0, 10.0]", "target.grapple.1");
}

#[test]
fn initial_angle_outside_limits_names_the_key() {
    // arms.0 starts at [80, -30, -30]: joint 2 lies outside [-20, 20]
    bad_set(
        "arms.0.joint_limits_deg=[[-170, 170], [-20, 20], [-170, 170]]",
        "arms.0.joint_angles_deg.1",
    );
    bad_set(
        "arms.1.joint_limits_deg=[[10, 10], [-170, 170], [-170, 170]]",
        "arms.1.joint_limits_deg.0",
    );
}

#[test]
fn two_link_arm_names_the_key() {
    let body = paper_text().replacen(
        "joint_angles_deg = [80.0, -30.0, -30.0]\nlinks = [\n    { mass = 10.0, length = 1.0, inertia = 1.05 },\n",
        "joint_angles_deg = [80.0, -30.0]\nlinks = [\n",
        1,
    );
    assert_ne!(body, paper_text(), "the paper scenario's arm 1 text changed; update this test");
    bad_text(&body, Some("arms.0.links"));
}

#[test]
fn set_past_the_end_of_an_array_names_the_key() {
    bad_set("arms.2.mount=[0.0, 0.0]", "arms.2.mount");
    bad_set("arms.0.links.3.mass=1.0", "arms.0.links.3.mass");
}

#[test]
fn samples_and_gain_name_the_key() {
    bad_set("plan.samples=2.5", "plan.samples");
    bad_set("plan.samples=1", "plan.samples");
    bad_set("plan.feedback_gain=-1", "plan.feedback_gain");
}

// --- outputs -------------------------------------------------------------------------------

fn expected_trajectory_header(n: usize, a: usize) -> String {
    let mut c = vec!["t".to_string()];
    for p in ["q", "dq", "ddq", "tau"] {
        c.extend((1..=n).map(|i| format!("{p}{i}")));
    }
    c.extend((1..=a).map(|k| format!("zeta{k}")));
    c.extend(
        ["base_x", "base_y", "base_angle", "base_vx", "base_vy", "base_rate"].map(String::from),
    );
    for k in 1..=a {
        c.extend(["x", "y", "angle", "vx", "vy", "rate"].map(|s| format!("ee{k}_{s}")));
    }
    c.extend(["ke", "power", "energy"].map(String::from));
    c.join(",")
}

const SUMMARY_HEADER: &str = "scenario,planner,status,horizon,objective,ke_integral,actuator_energy,peak_power,final_ke,\
max_base_rate,capture_pos_err,capture_vel_err,peak_joint_rate,solve_seconds,iterations";

/// summary.csv as (header, rows of fields).
fn read_summary(path: &Path) -> (String, Vec<Vec<String>>) {
    let body = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = body.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
    (header, rows)
}

fn column(name: &str) -> usize {
    SUMMARY_HEADER.split(',').position(|c| c == name).unwrap()
}

#[test]
fn nominal_on_paper_writes_trajectory_and_summary() {
    let tmp = TempDir::new().unwrap();
    let out = tmp.path().join("out");
    let res = plan(&scenario("paper"), &out, &["--planner", "nominal"]);
    assert_eq!(res.status.code(), Some(0), "{}", text(&res.stderr));
    assert!(!text(&res.stdout).is_empty(), "the stdout summary is missing");

    let traj = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = traj.lines();
    assert_eq!(lines.next().unwrap(), expected_trajectory_header(6, 2));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 3001, "plan.samples rows");
    let first: Vec<f64> = rows[0].split(',').map(|x| x.parse().unwrap()).collect();
    let last: Vec<f64> = rows[3000].split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!((first[0], last[0]), (0.0, 30.0), "t runs from 0 to T");
    assert_eq!(first.len(), expected_trajectory_header(6, 2).split(',').count());

    let (header, summary) = read_summary(&out.join("summary.csv"));
    assert_eq!(header, SUMMARY_HEADER);
    assert_eq!(header.split(',').count(), 15);
    assert_eq!(summary.len(), 1);
    assert_eq!(summary[0][column("scenario")], "paper");
    assert_eq!(summary[0][column("planner")], "nominal");
    assert_eq!(summary[0][column("status")], "ok");
    assert_eq!(summary[0][column("iterations")], "0");
    let capture: f64 = summary[0][column("capture_pos_err")].parse().unwrap();
    assert!(capture < 1e-9, "capture_pos_err {capture}");
}

/// The planners `all` runs, in the order of docs/outputs.md#rpl-plan.
fn all_planners() -> Vec<&'static str> {
    rpl::plan::PlannerKind::ALL.iter().map(|k| k.as_str()).collect()
}

#[test]
fn all_writes_the_folder_layout() {
    let planners = all_planners();
    assert!(planners.starts_with(&["nominal", "local"]), "{planners:?}");
    let tmp = TempDir::new().unwrap();
    let out = tmp.path().join("out");
    let res = plan(&scenario("paper"), &out, &["--planner", "all", "--quiet"]);
    assert_eq!(res.status.code(), Some(0), "{}", text(&res.stderr));
    let (header, rows) = read_summary(&out.join("summary.csv"));
    assert_eq!(header, SUMMARY_HEADER);
    let names: Vec<&str> = rows.iter().map(|r| r[column("planner")].as_str()).collect();
    assert_eq!(names, planners, "one row per planner, in order");
    for (p, row) in planners.iter().zip(&rows) {
        let traj = std::fs::read_to_string(out.join(p).join("trajectory.csv")).unwrap();
        assert_eq!(traj.lines().next().unwrap(), expected_trajectory_header(6, 2), "{p}");
        let (h, own) = read_summary(&out.join(p).join("summary.csv"));
        assert_eq!(h, SUMMARY_HEADER, "{p}");
        assert_eq!(own.len(), 1, "{p}");
        assert_eq!(
            own[0][..column("solve_seconds")],
            row[..column("solve_seconds")],
            "{p}: its row matches the combined one"
        );
    }
    // nothing else but the files docs/outputs.md names (the effective scenario.toml among them)
    let mut files: Vec<String> = files_under(&out)
        .iter()
        .map(|p| p.strip_prefix(&out).unwrap().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let mut expected = vec!["scenario.toml".to_string(), "summary.csv".to_string()];
    for p in &planners {
        expected.push(format!("{p}/summary.csv"));
        expected.push(format!("{p}/trajectory.csv"));
    }
    expected.sort();
    assert_eq!(files, expected);
}

#[test]
fn quiet_prints_nothing_on_stdout() {
    let tmp = TempDir::new().unwrap();
    let res =
        plan(&scenario("paper"), &tmp.path().join("out"), &["--planner", "nominal", "--quiet"]);
    assert_eq!(res.status.code(), Some(0), "{}", text(&res.stderr));
    assert!(res.stdout.is_empty(), "stdout: {:?}", text(&res.stdout));
    assert!(res.stderr.is_empty(), "stderr: {:?}", text(&res.stderr));
    // and a failing run stays quiet on stdout too
    let res =
        plan(&scenario("singular"), &tmp.path().join("out2"), &["--planner", "nominal", "--quiet"]);
    assert_eq!(res.status.code(), Some(1));
    assert!(res.stdout.is_empty(), "stdout: {:?}", text(&res.stdout));
}

#[test]
fn default_output_folder_is_out_name_planner() {
    let tmp = TempDir::new().unwrap();
    let res = rpl()
        .args(["plan", "--planner", "nominal", "--quiet"])
        .arg(scenario("paper"))
        .current_dir(tmp.path())
        .output()
        .unwrap();
    assert_eq!(res.status.code(), Some(0), "{}", text(&res.stderr));
    assert!(tmp.path().join("out/paper/nominal/trajectory.csv").is_file());
    assert!(tmp.path().join("out/paper/nominal/summary.csv").is_file());

    let res = rpl()
        .args(["plan", "--quiet"])
        .arg(scenario("paper"))
        .current_dir(tmp.path())
        .output()
        .unwrap();
    assert_eq!(res.status.code(), Some(0), "{}", text(&res.stderr));
    assert!(
        tmp.path().join("out/paper/summary.csv").is_file(),
        "the default planner is all, in out/<name>"
    );
    for p in all_planners() {
        assert!(tmp.path().join("out/paper").join(p).join("trajectory.csv").is_file(), "{p}");
    }
}

// --- the singular scenario -------------------------------------------------------------------

/// `t = … s` from a singularity message.
fn singular_time(stderr: &str) -> f64 {
    let at = stderr.find("t = ").unwrap_or_else(|| panic!("no `t = ` in {stderr:?}")) + 4;
    let rest = &stderr[at..];
    let end = rest.find(' ').unwrap();
    rest[..end].parse().unwrap_or_else(|_| panic!("no time in {stderr:?}"))
}

fn assert_failed_row(row: &[String], planner: &str) {
    assert_eq!(row[column("planner")], planner);
    let status = row[column("status")].as_str();
    assert!(
        matches!(status, "singular_jacobian" | "singular_dependent" | "degenerate_zeta_law"),
        "{row:?}"
    );
    assert_eq!(row[column("horizon")], "30");
    for col in [
        "objective",
        "ke_integral",
        "actuator_energy",
        "peak_power",
        "final_ke",
        "max_base_rate",
        "capture_pos_err",
        "capture_vel_err",
        "peak_joint_rate",
    ] {
        assert_eq!(row[column(col)], "", "{planner}: {col} should be empty for a failed plan");
    }
}

#[test]
fn singular_nominal_fails_cleanly_with_time_and_kind() {
    let tmp = TempDir::new().unwrap();
    let out = tmp.path().join("out");
    let res = plan(&scenario("singular"), &out, &["--planner", "nominal"]);
    let stderr = text(&res.stderr);
    assert_eq!(res.status.code(), Some(1), "{stderr}");
    // ζ̇ = 0 stops where the null-space motion barely turns the hands (docs/model.md §4.5)
    assert!(stderr.contains("degenerate_zeta_law at t = "), "{stderr}");
    let t = singular_time(&stderr);
    assert!(t > 0.0 && t < 30.0, "partway along the 30 s plan, got t = {t}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let (header, rows) = read_summary(&out.join("summary.csv"));
    assert_eq!(header, SUMMARY_HEADER);
    assert_eq!(rows.len(), 1);
    assert_failed_row(&rows[0], "nominal");
    assert!(stderr.contains(&rows[0][column("status")]), "the message names the status of the row");
    assert!(!out.join("trajectory.csv").exists(), "no plan is written for a failed planner");
}

#[test]
fn singular_all_gives_every_planner_its_row_and_exits_1() {
    let tmp = TempDir::new().unwrap();
    let out = tmp.path().join("out");
    let res = plan(&scenario("singular"), &out, &["--planner", "all"]);
    let stderr = text(&res.stderr);
    assert_eq!(res.status.code(), Some(1), "nominal fails, so the run exits 1: {stderr}");
    let (_, rows) = read_summary(&out.join("summary.csv"));
    let planners = all_planners();
    let names: Vec<&str> = rows.iter().map(|r| r[column("planner")].as_str()).collect();
    assert_eq!(names, planners);
    assert_failed_row(&rows[0], "nominal");
    assert!(!out.join("nominal/trajectory.csv").exists());
    assert!(out.join("nominal/summary.csv").is_file());
    for (p, row) in planners.iter().zip(&rows).skip(1) {
        let status = &row[column("status")];
        let traj = out.join(p).join("trajectory.csv");
        if status == "ok" || status == "converged" {
            assert!(traj.is_file(), "{p}: status {status} but no trajectory.csv");
            let capture: f64 = row[column("capture_pos_err")].parse().unwrap();
            assert!(capture < 1e-9, "{p}: status {status} but capture_pos_err {capture}");
        } else {
            assert!(
                stderr.contains(&format!("{p}: ")),
                "{p}: status {status} not reported on stderr: {stderr}"
            );
        }
    }
}

/// What the singular scenario is for: the ζ̇ law degenerates on the nominal path, and the local
/// planner, which sets the null-space motion directly, plans through: a reactionless plan that
/// reaches both grapple points.
#[test]
fn singular_local_steers_around_it() {
    let tmp = TempDir::new().unwrap();
    let out = tmp.path().join("out");
    let res = plan(&scenario("singular"), &out, &["--planner", "local", "--quiet"]);
    assert_eq!(res.status.code(), Some(0), "{}", text(&res.stderr));
    let (_, rows) = read_summary(&out.join("summary.csv"));
    assert_eq!(rows[0][column("status")], "ok");
    let capture: f64 = rows[0][column("capture_pos_err")].parse().unwrap();
    let base_rate: f64 = rows[0][column("max_base_rate")].parse().unwrap();
    assert!(capture < 1e-9, "capture_pos_err {capture}");
    assert!(base_rate < 1e-9, "max_base_rate {base_rate}");
    assert!(out.join("trajectory.csv").is_file());
}

// --- regressions: bugs the property tests found ------------------------------------------------

/// docs/model.md §5 expects capture errors below 1e-9 m and §4.5 says a singularity must never be
/// silently integrated through. With arm 1 of the paper starting at [28, −7, −8]° the local plan
/// crosses a J_g singularity between two steps (without the crossing check: a peak joint rate of
/// ≈ 500 rad/s and a 0.54 m capture miss): it must fail, not be written with status `ok`.
#[test]
fn local_status_ok_only_when_it_reaches_the_grapple_points() {
    let tmp = TempDir::new().unwrap();
    let out = tmp.path().join("out");
    let res = plan(
        &scenario("paper"),
        &out,
        &["--planner", "local", "--quiet", "--set", "arms.0.joint_angles_deg=[28, -7, -8]"],
    );
    let (_, rows) = read_summary(&out.join("summary.csv"));
    let status = &rows[0][column("status")];
    if res.status.code() == Some(0) {
        let capture: f64 = rows[0][column("capture_pos_err")].parse().unwrap();
        assert!(capture < 1e-9, "exit 0, status {status}, but capture_pos_err = {capture} m");
    } else {
        assert_eq!(res.status.code(), Some(1));
        assert!(status.starts_with("singular_"), "{status}");
    }
}

// --- what the planners report on stderr ----------------------------------------------------------

const ZETA_WARNING: &str =
    "warning: plan.zeta is not zero: the nominal plan starts the arms with a velocity step\n";

#[test]
fn nominal_with_a_non_zero_zeta_warns_on_stderr_unless_quiet() {
    let tmp = TempDir::new().unwrap();
    let out = tmp.path().join("out");
    let zeta = |args: &[&str]| {
        let args = [args, &["--set", "plan.zeta=[0.001, 0.0]"]].concat();
        plan(&scenario("paper"), &out, &args)
    };
    let res = zeta(&["--planner", "nominal"]);
    assert_eq!(res.status.code(), Some(0), "{}", text(&res.stderr));
    assert_eq!(text(&res.stderr), ZETA_WARNING);
    let quiet = zeta(&["--planner", "nominal", "--quiet"]);
    assert_eq!(quiet.status.code(), Some(0));
    assert!(quiet.stderr.is_empty(), "{}", text(&quiet.stderr));
    // the local planner follows no plan.zeta: no warning
    let local = zeta(&["--planner", "local"]);
    assert_eq!(local.status.code(), Some(0));
    assert!(local.stderr.is_empty(), "{}", text(&local.stderr));
}

#[test]
fn verbose_prints_the_sqp_table_then_why_it_did_not_converge() {
    let tmp = TempDir::new().unwrap();
    let args = [
        "--planner",
        "optimal",
        "--verbose",
        "--accept-unconverged",
        "--set",
        "optimal.max_iterations=2",
    ];
    let res = plan(&scenario("paper"), &tmp.path().join("out"), &args);
    assert_eq!(res.status.code(), Some(0), "{}", text(&res.stderr));
    let stderr = text(&res.stderr);
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 6, "{stderr}");
    assert_eq!(lines[0], "optimal: 30 intervals x 3 LGR points, tolerance 1.0e-8");
    assert_eq!(
        lines[1],
        " iter        objective      primal        dual       compl     step            merit"
    );
    for (i, row) in lines[2..5].iter().enumerate() {
        let (table, notes) = row.split_at(lines[1].len().min(row.len()));
        assert_eq!(table.split_whitespace().next(), Some(i.to_string().as_str()), "{row:?}");
        // the notes on how the step was taken: the paper's first two are restorations
        // (docs/planners.md, the iteration table)
        assert_eq!(notes, if i == 0 { "" } else { " restored" }, "{row:?}");
    }
    assert!(
        lines[5].starts_with(
            "optimal: max_iterations: no convergence in 2 SQP iterations (KKT residual "
        ),
        "{stderr}"
    );
    // without --verbose only the reason
    let res = plan(
        &scenario("paper"),
        &tmp.path().join("out"),
        &args.map(|a| if a == "--verbose" { "--quiet" } else { a }),
    );
    assert!(res.stderr.is_empty(), "{}", text(&res.stderr));
}

// --- completions -------------------------------------------------------------------------------

#[test]
fn completions_print_a_script_for_each_shell() {
    let res = rpl().args(["completions", "bash"]).output().unwrap();
    assert_eq!(res.status.code(), Some(0), "{}", text(&res.stderr));
    let script = text(&res.stdout);
    assert!(script.contains("complete -F _rpl"), "not a bash completion script: {script:.200}");
    for word in
        ["plan", "simulate", "compare", "sweep", "plot", "--planner", "nominal local optimal all"]
    {
        assert!(script.contains(word), "the script does not mention {word:?}");
    }
    let zsh = rpl().args(["completions", "zsh"]).output().unwrap();
    assert_eq!(zsh.status.code(), Some(0));
    assert!(text(&zsh.stdout).starts_with("#compdef rpl"), "{:.100}", text(&zsh.stdout));
}

#[test]
fn completions_for_an_unknown_shell_exit_2() {
    let res = rpl().args(["completions", "tcsh"]).output().unwrap();
    assert_eq!(res.status.code(), Some(2));
    assert!(res.stdout.is_empty(), "{}", text(&res.stdout));
    let stderr = text(&res.stderr);
    assert!(stderr.starts_with("error: invalid value 'tcsh' for '<SHELL>'"), "{stderr}");
    assert!(stderr.contains("[possible values: bash, elvish, fish, powershell, zsh]"), "{stderr}");
    assert_eq!(
        rpl().arg("completions").output().unwrap().status.code(),
        Some(2),
        "the shell is required"
    );
}

#[test]
fn a_sweep_warns_once_for_all_its_points() {
    let tmp = TempDir::new().unwrap();
    let res = rpl()
        .args(["sweep"])
        .arg(scenario("paper"))
        .args([
            "--planner",
            "nominal",
            "--vary",
            "plan.horizon=20,25,30",
            "--set",
            "plan.zeta=[0.001, 0.0]",
            "--out",
        ])
        .arg(tmp.path().join("sweep"))
        .output()
        .unwrap();
    assert_eq!(res.status.code(), Some(0), "{}", text(&res.stderr));
    assert_eq!(text(&res.stderr), ZETA_WARNING);
}

// --- a reader that stopped reading ---------------------------------------------------------------

/// `rpl ARGS` with stdout and stderr a pipe whose reading end is already closed (as after
/// `rpl … | head -1` once head has exited): every write to either fails with a broken pipe.
fn with_closed_pipes(args: &[&str]) -> std::process::ExitStatus {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let err = writer.try_clone().unwrap();
    rpl().args(args).stdout(writer).stderr(err).status().unwrap()
}

#[test]
fn a_closed_stdout_drops_the_report_but_not_the_work() {
    let dir = TempDir::new().unwrap();
    let out = dir.path().join("plan");
    let out_s = out.to_str().unwrap();
    // the summary table goes to a closed stdout; the plan is still written, exit 0 (a panic
    // would exit 101)
    let args = ["plan", "scenarios/paper.toml", "--planner", "nominal", "--out", out_s];
    let status = with_closed_pipes(&[&args[..], &["--set", "plan.samples=101"]].concat());
    assert_eq!(status.code(), Some(0));
    assert!(out.join("trajectory.csv").is_file() && out.join("summary.csv").is_file());
    // the error line goes to a closed stderr: still exit 2
    let status = with_closed_pipes(&["plan", "scenarios/paper.toml", "--set", "plan.samples=0"]);
    assert_eq!(status.code(), Some(2));
    for shell in ["bash", "fish", "zsh", "elvish", "powershell"] {
        assert_eq!(with_closed_pipes(&["completions", shell]).code(), Some(0), "{shell}");
    }
}

// --- what a new plan leaves in its folder -------------------------------------------------------

#[test]
fn a_new_plan_takes_the_old_plans_verification_with_it() {
    let tmp = TempDir::new().unwrap();
    let out = tmp.path().join("sv");
    let out_s = out.to_str().unwrap();
    let plan = |extra: &[&str]| {
        let args = ["plan", "scenarios/paper.toml", "--planner", "nominal", "--out", out_s];
        rpl()
            .args(args)
            .args(["--set", "plan.samples=301", "--quiet"])
            .args(extra)
            .output()
            .unwrap()
    };
    assert_eq!(plan(&["--verify"]).status.code(), Some(0));
    assert!(out.join("verification.csv").is_file() && out.join("simulation.csv").is_file());
    // a new plan without --verify: the old plan's verification is gone with it
    let res = plan(&["--set", "plan.horizon=25"]);
    assert_eq!(res.status.code(), Some(0), "{}", text(&res.stderr));
    assert!(out.join("trajectory.csv").is_file());
    assert!(!out.join("verification.csv").exists() && !out.join("simulation.csv").exists());
    // and a failed one (a grapple point out of reach) leaves neither plan nor verification
    assert_eq!(plan(&["--verify"]).status.code(), Some(0));
    let res = plan(&["--set", "target.grapple.0=[3.4999,0.5]", "--set", "target.tumble_rate=0"]);
    assert_eq!(res.status.code(), Some(1), "{}", text(&res.stderr));
    for f in ["trajectory.csv", "verification.csv", "simulation.csv"] {
        assert!(!out.join(f).exists(), "{f} outlived its plan");
    }
}

#[test]
fn an_out_folder_holding_the_scenario_being_planned_is_bad_input() {
    let tmp = TempDir::new().unwrap();
    let input = tmp.path().join("scenario.toml");
    let original = std::fs::read_to_string("scenarios/paper.toml").unwrap();
    std::fs::write(&input, &original).unwrap();
    for out in [tmp.path().to_path_buf(), tmp.path().join(".")] {
        let res = rpl()
            .args(["plan", input.to_str().unwrap(), "--set", "plan.horizon=25", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(res.status.code(), Some(2));
        let want = format!(
            "error: --out: {} is the scenario being planned, which rpl would replace with the \
             scenario as planned (choose another --out)\n",
            out.join("scenario.toml").display()
        );
        assert_eq!(text(&res.stderr), want);
        assert_eq!(std::fs::read_to_string(&input).unwrap(), original, "the input is untouched");
        assert!(!tmp.path().join("summary.csv").exists());
    }
}
