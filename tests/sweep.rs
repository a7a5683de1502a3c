//! `rpl sweep` against docs/outputs.md: the grid and its order, rows identical to `rpl plan` one
//! point at a time, failed points, range semantics, bad input, and independence from `--jobs`.
//! Drives the real binary in temporary folders, and the library directly.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use rpl::config::VarySpec;
use rpl::output::csv_io::{Table, read_table};
use rpl::plan::{PlanOptions, PlannerKind};
use rpl::scenario::Override;
use rpl::sweep::{self, Sweep};
use rpl::trajectory::Summary;

fn paper() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join("paper.toml")
}

fn rpl(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rpl")).current_dir(dir).args(args).output().expect("rpl runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn code(out: &Output) -> i32 {
    out.status.code().unwrap_or(-1)
}

/// `rpl sweep paper.toml --planner nominal --quiet ARGS…` in `dir`.
fn sweep_cmd(dir: &Path, args: &[&str]) -> Output {
    let scenario = paper();
    let mut all =
        vec!["sweep", scenario.to_str().expect("utf-8 path"), "--planner", "nominal", "--quiet"];
    all.extend_from_slice(args);
    rpl(dir, &all)
}

/// The table without the timing column.
fn untimed(t: &Table) -> Table {
    let keep: Vec<usize> =
        (0..t.headers.len()).filter(|&i| t.headers[i] != "solve_seconds").collect();
    Table {
        headers: keep.iter().map(|&i| t.headers[i].clone()).collect(),
        rows: t.rows.iter().map(|r| keep.iter().map(|&i| r[i].clone()).collect()).collect(),
    }
}

const HORIZON: &str = "plan.horizon=20:40:5";
const TUMBLE: &str = "target.tumble_rate=0.01,0.02,0.03";

#[test]
fn grid_order_jobs_and_rows_identical_to_plan() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let d = tmp.path();

    // --jobs 2 with the default output folder, out/<scenario name>/sweep
    let out = sweep_cmd(d, &["--vary", HORIZON, "--vary", TUMBLE, "--jobs", "2"]);
    assert_eq!(code(&out), 0, "{}", text(&out.stderr));
    let two = read_table(&d.join("out/paper/sweep/summary.csv")).expect("summary.csv");

    let mut header = vec!["plan.horizon".to_string(), "target.tumble_rate".to_string()];
    header.extend(Summary::COLUMNS.iter().map(|c| c.to_string()));
    assert_eq!(two.headers, header);
    assert_eq!(two.rows.len(), 15);
    let horizons = ["20", "25", "30", "35", "40"];
    let rates = ["0.01", "0.02", "0.03"];
    for (i, row) in two.rows.iter().enumerate() {
        assert_eq!(
            row[0],
            horizons[i / 3],
            "row {i}: horizon is the outer loop, written as an integer"
        );
        assert_eq!(row[1], rates[i % 3], "row {i}");
        assert_eq!(row[2], "paper");
        assert_eq!(row[3], "nominal");
        assert_eq!(row[4], "ok", "row {i}");
        assert_eq!(
            row[5].parse::<f64>().ok(),
            horizons[i / 3].parse::<f64>().ok(),
            "summary horizon"
        );
    }

    // --jobs 1 gives the same file (timings aside)
    let out = sweep_cmd(d, &["--vary", HORIZON, "--vary", TUMBLE, "--jobs", "1", "--out", "one"]);
    assert_eq!(code(&out), 0, "{}", text(&out.stderr));
    let one = read_table(&d.join("one/summary.csv")).expect("summary.csv");
    assert_eq!(untimed(&one), untimed(&two));

    // every row equals `rpl plan --set …` for its point
    let scenario = paper();
    let scenario = scenario.to_str().expect("utf-8 path");
    let summary_cols = &two.headers[2..];
    for (i, row) in two.rows.iter().enumerate() {
        let dir = format!("plan{i}");
        let (h, r) = (format!("plan.horizon={}", row[0]), format!("target.tumble_rate={}", row[1]));
        let out = rpl(
            d,
            &[
                "plan",
                scenario,
                "--planner",
                "nominal",
                "--quiet",
                "--set",
                &h,
                "--set",
                &r,
                "--out",
                &dir,
            ],
        );
        assert_eq!(code(&out), 0, "{}", text(&out.stderr));
        let plan = read_table(&d.join(&dir).join("summary.csv")).expect("plan summary.csv");
        assert_eq!(plan.headers, summary_cols);
        assert_eq!(plan.rows.len(), 1);
        for (k, col) in summary_cols.iter().enumerate() {
            if col != "solve_seconds" {
                assert_eq!(row[k + 2], plan.rows[0][k], "point {i} ({h}, {r}), column {col}");
            }
        }
    }
}

/// A grapple point at the edge of arm 1's reach: valid (within reach at t = 0), but the arm ends
/// fully stretched, so the nominal planner meets a Jacobian singularity.
const STRETCHED: &str = "[3.49,0.5]";

#[test]
fn a_failing_point_keeps_its_row_and_exits_1() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let d = tmp.path();
    let grapple = format!("target.grapple.0=[2.0,1.5],{STRETCHED}");
    let out = sweep_cmd(d, &["--vary", &grapple, "--vary", "plan.horizon=20,30", "--out", "s"]);
    assert_eq!(code(&out), 1, "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(err.contains("sweep_failed"), "{err}");
    assert!(
        err.contains(&format!("target.grapple.0={STRETCHED}")),
        "the failed point is named: {err}"
    );

    let t = read_table(&d.join("s/summary.csv")).expect("summary.csv");
    assert_eq!(t.rows.len(), 4);
    let status = t.column("status").expect("status column");
    for row in &t.rows[..2] {
        assert_eq!(row[status], "ok");
    }
    for row in &t.rows[2..] {
        assert_eq!(row[0], STRETCHED);
        assert!(row[status].starts_with("singular_"), "{row:?}");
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
            assert_eq!(row[t.column(col).expect("column")], "", "{col} of a failed point is empty");
        }
    }
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let d = tmp.path();
    let cases: &[(&[&str], &str)] = &[
        (&["--vary", "plan.horizon=20:40:0"], "STEP must be > 0"),
        (&["--vary", "plan.horizon=20:40:-5"], "STEP must be > 0"),
        (&["--vary", "plan.horizon=40:20:5"], "START is greater than STOP"),
        (&["--vary", "plan.horizon=20:40"], "3 parts"),
        (&["--vary", "plan.horizon="], "empty list"),
        (&["--vary", "plan.horizon=20,30", "--vary", "plan.horizon=1,2"], "already varied"),
        (&["--vary", "plan.horizon=20,-1,30"], "plan.horizon=-1"),
        (&["--vary", "plan.horizon=20", "--jobs", "0"], "--jobs"),
        (&["--vary", "target.grapple.0=[2.0,1.5],[9.0,0.5]"], "sweep point 2 of 2"),
        (
            &["--vary", "plan.horizon=20", "--shard", "0/3"],
            "--shard \"0/3\": I must be between 1 and N = 3 (shards are numbered from 1)",
        ),
        (&["--vary", "plan.horizon=20", "--shard", "4/3"], "I must be between 1 and N = 3"),
        (&["--vary", "plan.horizon=20", "--shard", "1/0"], "--shard \"1/0\": N must be at least 1"),
        (
            &["--vary", "plan.horizon=20", "--shard", "2"],
            "--shard \"2\": no '/' (expected I/N with 1 ≤ I ≤ N, e.g. --shard 2/8)",
        ),
        (&["--vary", "plan.horizon=20", "--shard", "one/2"], "I \"one\" is not a whole number"),
        (&["--vary", "plan.horizon=20", "--resume", "--merge", "x"], "cannot be used with"),
    ];
    for (args, message) in cases {
        let out = sweep_cmd(d, &[args, &["--out", "o"][..]].concat());
        let err = text(&out.stderr);
        assert_eq!(code(&out), 2, "{args:?}: {err}");
        assert!(err.contains(message), "{args:?}: {err:?} should contain {message:?}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!d.join("o").exists() && !d.join("out").exists(), "bad input writes nothing");
}

#[test]
fn range_semantics() {
    let values = |spec: &str| sweep::parse_vary(spec).expect("spec parses").values;
    let tenths = values("k=0:1:0.1");
    assert_eq!(tenths.len(), 11, "STOP is included within 1e-9·STEP: {tenths:?}");
    assert_eq!(tenths[0], "0.0");
    assert_eq!(tenths[10], "1.0");
    assert_eq!(
        values("k=0:0.3:0.1").len(),
        4,
        "0 + 3·0.1 = 0.30000000000000004 is within the tolerance"
    );
    assert_eq!(values("k=0:0.35:0.1").len(), 4);
    assert_eq!(values("k=20:40:5"), ["20", "25", "30", "35", "40"], "integers stay integers");
    assert_eq!(
        values("k=20:40:5.0"),
        ["20.0", "25.0", "30.0", "35.0", "40.0"],
        "one float makes floats"
    );
    assert_eq!(values("k=1:10:4"), ["1", "5", "9"]);
    assert_eq!(values("k=a,\"b\",[1, 2]"), ["a", "\"b\"", "[1, 2]"], "lists keep their text");
    for spec in ["k=0:1:0", "k=0:1:-0.1", "k=1:0:1"] {
        assert!(matches!(sweep::parse_vary(spec), Err(rpl::Error::Argument(_))), "{spec}");
        assert_eq!(rpl::Error::Argument(String::new()).exit_code(), 2);
    }
    // START, STOP and STEP are read as a --set VALUE is (TOML numbers)
    assert_eq!(values("k=1_0:20:5"), ["10", "15", "20"]);
    assert_eq!(values("k=0x10:0x20:8"), ["16", "24", "32"]);
    assert_eq!(values("k=+1:2:5e-1"), ["1.0", "1.5", "2.0"]);
    let message = |spec: &str| match sweep::parse_vary(spec) {
        Err(rpl::Error::Argument(m)) => m,
        other => panic!("{spec}: {other:?}"),
    };
    let expected = "(expected KEY=START:STOP:STEP or KEY=V1,V2,…)";
    for (spec, why) in [
        ("k=05:10:1", "START \"05\" is not a number"),
        ("k=1.:2:1", "START \"1.\" is not a number"),
        ("k=0:x:1", "STOP \"x\" is not a number"),
        (
            "k=1:99999999999999999999999:1",
            "STOP \"99999999999999999999999\" is an integer beyond 64 bits (write it as a float, e.g. 1e23)",
        ),
        ("k=0:1e400:1", "STOP \"1e400\" is a number beyond the range of a 64-bit float"),
        ("k=0:inf:1", "STOP \"inf\" is not finite"),
        ("k=0:1:nan", "STEP \"nan\" is not finite"),
        ("k=0:1:[1]", "STEP \"[1]\" is not a number"),
    ] {
        assert_eq!(message(spec), format!("--vary {spec:?}: {why} {expected}"));
    }
}

#[test]
fn the_planners_messages_and_verbose_iterations_go_to_stderr() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let d = tmp.path();
    let scenario = paper();
    // each run in its own folder, so no run replaces another's journal (a note on stderr)
    let args = |verbosity: &'static str, out: &'static str| {
        let mut all = vec![
            "sweep",
            scenario.to_str().expect("utf-8 path"),
            "--planner",
            "optimal",
            "--set",
            "optimal.max_iterations=2",
            "--vary",
            "plan.horizon=30",
            "--out",
            out,
        ];
        all.extend([verbosity].into_iter().filter(|v| !v.is_empty()));
        all
    };
    let why = "optimal: max_iterations: no convergence in 2 SQP iterations (KKT residual ";
    let error = "error: sweep_failed: 1 of 1 points failed: point 1 (plan.horizon=30): optimal: \
                 max_iterations: the plan did not converge";

    // --verbose: the optimal planner's setup and SQP table, then why it did not converge
    let out = rpl(d, &args("--verbose", "v"));
    assert_eq!(code(&out), 1, "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 7, "{stderr}");
    assert_eq!(lines[0], "optimal: 30 intervals x 3 LGR points, tolerance 1.0e-8");
    assert!(lines[1].starts_with(" iter        objective"), "{stderr}");
    for (i, row) in lines[2..5].iter().enumerate() {
        assert_eq!(row.split_whitespace().next(), Some(i.to_string().as_str()), "{row:?}");
    }
    assert!(lines[5].starts_with(why), "{stderr}");
    assert!(lines[6].starts_with(error), "{stderr}");

    // by default only the reason; --quiet only the error
    let out = rpl(d, &args("", "n"));
    let stderr = text(&out.stderr);
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 2, "{stderr}");
    assert!(lines[0].starts_with(why) && lines[1].starts_with(error), "{stderr}");
    let out = rpl(d, &args("--quiet", "q"));
    let stderr = text(&out.stderr);
    assert!(stderr.starts_with(error) && stderr.lines().count() == 1, "{stderr}");
}

#[test]
fn library_sweep_matches_run_planner_in_grid_order() {
    let text = std::fs::read_to_string(paper()).expect("paper.toml");
    let specs = [
        VarySpec { text: "plan.samples=201,301".into() },
        VarySpec { text: "plan.zeta.0=0.0:0.02:0.01".into() },
    ];
    let sets = [Override::parse("plan.horizon=10").expect("override")];
    let sweep = Sweep::from_text(&text, "paper", &paper(), &sets, &specs).expect("valid sweep");
    assert_eq!(sweep.len, 6);
    assert_eq!(sweep.name, "paper");
    assert_eq!(sweep.describe(4), "plan.samples=301, plan.zeta.0=0.01");
    let options = PlanOptions::default();
    let counter = std::sync::atomic::AtomicUsize::new(0);
    for jobs in [1, 2] {
        let pool = sweep::thread_pool(Some(jobs), sweep.len).expect("pool");
        let outcomes = sweep
            .run(PlannerKind::Nominal, &options, &pool, &|| {
                counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            })
            .expect("sweep runs");
        assert_eq!(outcomes.len(), 6);
        for (i, o) in outcomes.iter().enumerate() {
            assert_eq!(o.values, sweep::point_values(&sweep.axes, i));
            let scenario = sweep.scenario(i).expect("valid point");
            assert_eq!(scenario.plan.horizon, 10.0, "--set applies to every point");
            let run =
                rpl::commands::plan::run_planner(&scenario, PlannerKind::Nominal, &options, false)
                    .expect("plans");
            let mut expected = run.summary;
            expected.solve_seconds = o.summary.solve_seconds;
            assert_eq!(o.summary, expected, "point {i}");
            assert_eq!(o.failure, run.failure);
        }
    }
    assert_eq!(counter.into_inner(), 12, "progress is called once per point");
}

#[test]
fn report_on_stdout_and_no_progress_bar_off_a_terminal() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let scenario = paper();
    let out = rpl(
        tmp.path(),
        &[
            "sweep",
            scenario.to_str().expect("utf-8"),
            "--planner",
            "local",
            "--vary",
            "plan.horizon=20,30",
            "--out",
            "s",
        ],
    );
    assert_eq!(code(&out), 0, "{}", text(&out.stderr));
    assert_eq!(text(&out.stderr), "", "stderr is not a terminal: no progress bar");
    let stdout = text(&out.stdout);
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
    assert!(stdout.contains("2 points, 0 failed"), "{stdout}");
    let t = read_table(&tmp.path().join("s/summary.csv")).expect("summary.csv");
    assert!(t.rows.iter().all(|r| r[t.column("planner").expect("planner")] == "local"));
}

#[test]
fn the_pool_has_no_more_threads_than_tasks_or_cores() {
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let threads = |n: usize| format!("{n} thread{}", if n == 1 { "" } else { "s" });
    let tmp = tempfile::tempdir().expect("temp dir");
    let d = tmp.path();
    let scenario = paper();
    let run = |planner: &str, vary: &str, jobs: Option<&str>, env: Option<&str>| {
        let mut args = vec!["sweep", scenario.to_str().expect("utf-8"), "--planner", planner];
        args.extend(["--set", "plan.samples=101", "--vary", vary, "--out", "o"]);
        if let Some(jobs) = jobs {
            args.extend(["--jobs", jobs]);
        }
        let mut command = Command::new(env!("CARGO_BIN_EXE_rpl"));
        command.current_dir(d).args(&args).env_remove("RAYON_NUM_THREADS");
        if let Some(env) = env {
            command.env("RAYON_NUM_THREADS", env);
        }
        let out = command.output().expect("rpl runs");
        assert_eq!(code(&out), 0, "{}", text(&out.stderr));
        text(&out.stdout)
    };
    // 2 points: 2 tasks at once (validation of the grid, then the plans)
    let two = format!(" wall on {}; wrote o/summary.csv\n", threads(cores.max(2)));
    let stdout = run("nominal", "plan.horizon=20,30", Some("100000"), None);
    assert!(stdout.starts_with("sweep paper (nominal): 2 points, 0 failed, "), "{stdout}");
    assert!(stdout.ends_with(&two), "{stdout:?} should end with {two:?}");
    // RAYON_NUM_THREADS is capped alike
    let stdout = run("nominal", "plan.horizon=20,30", None, Some("100000"));
    assert!(stdout.ends_with(&two), "{stdout:?} should end with {two:?}");
    // --planner all: 3 plans of 1 point at once
    let three = format!(" wall on {}; wrote o/summary.csv\n", threads(cores.max(3)));
    let stdout = run("all", "plan.horizon=20", Some("100000"), None);
    assert!(stdout.starts_with("sweep paper (all): 1 point, 3 plans, 0 failed, "), "{stdout}");
    assert!(stdout.ends_with(&three), "{stdout:?} should end with {three:?}");
    // fewer jobs than tasks: as asked
    let stdout = run("nominal", "plan.horizon=20,25,30", Some("1"), None);
    assert!(stdout.ends_with(" wall on 1 thread; wrote o/summary.csv\n"), "{stdout:?}");

    let pool = sweep::thread_pool(Some(100_000), 5).expect("pool");
    assert_eq!(pool.current_num_threads(), cores.max(5));
}

#[test]
fn two_axes_on_one_value_exit_2_naming_both() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let d = tmp.path();
    let links = "arms.0.links=[{mass=10,length=1,inertia=1.05},{mass=10,length=1,inertia=1.05},\
                 {mass=10,length=1,inertia=1.05}]";
    let cases: &[(&[&str], String)] = &[
        (
            &["arms.1.mount_angle_deg=0,1", "arms.01.mount_angle_deg=2"],
            "--vary \"arms.01.mount_angle_deg=2\": key arms.01.mount_angle_deg is already varied \
             by --vary \"arms.1.mount_angle_deg=0,1\" (two axes cannot set one value)"
                .into(),
        ),
        (
            &["arms.0.links.0.mass=10,20", links],
            format!(
                "--vary {links:?}: key arms.0.links contains arms.0.links.0.mass, which is varied \
                 by --vary \"arms.0.links.0.mass=10,20\" (two axes cannot set one value)"
            ),
        ),
        (
            &[links, "arms.0.links. 00 .mass=10,20"],
            format!(
                "--vary \"arms.0.links. 00 .mass=10,20\": key arms.0.links. 00 .mass lies inside \
                 arms.0.links, which is varied by --vary {links:?} (two axes cannot set one value)"
            ),
        ),
    ];
    for (specs, message) in cases {
        let mut args = Vec::new();
        for spec in *specs {
            args.extend(["--vary", spec]);
        }
        args.extend(["--out", "o"]);
        let out = sweep_cmd(d, &args);
        assert_eq!(code(&out), 2, "{specs:?}: {}", text(&out.stderr));
        assert_eq!(text(&out.stderr), format!("error: {message}\n"), "{specs:?}");
    }
    assert!(!d.join("o").exists(), "bad input writes nothing");
}

#[test]
fn a_bad_out_exits_2_before_any_point_runs() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let d = tmp.path();
    std::fs::write(d.join("afile"), "not a folder").expect("file");
    std::fs::create_dir_all(d.join("swd/summary.csv")).expect("folder");
    #[cfg(unix)]
    std::os::unix::fs::symlink(d.join("nowhere"), d.join("dangle")).expect("symlink");
    let file = "error: --out: afile is a file, where rpl needs a folder (choose another --out)\n";
    let folder = "error: --out: swd/summary.csv is a folder, where rpl writes a file (remove it or \
                  choose another --out)\n";
    let dangle = "error: --out: dangle is a symbolic link to nothing, where rpl needs a folder \
                  (choose another --out)\n";
    let mut cases = vec![("afile", file), ("swd", folder)];
    if cfg!(unix) {
        cases.push(("dangle", dangle));
    }
    for &(out, message) in &cases {
        let run = sweep_cmd(d, &["--vary", "plan.horizon=20,30", "--out", out]);
        assert_eq!(code(&run), 2, "{out}: {}", text(&run.stderr));
        assert_eq!(text(&run.stderr), message, "{out}");
    }
    assert!(!d.join("swd/summary.csv.journal").exists(), "nothing ran, no journal");
    assert!(!d.join("nowhere").exists());

    // --merge's output folder alike
    let shard =
        sweep_cmd(d, &["--set", "plan.samples=101", "--vary", "plan.horizon=20", "--out", "s"]);
    assert_eq!(code(&shard), 0, "{}", text(&shard.stderr));
    for &(out, message) in &cases {
        let run = rpl(d, &["sweep", "--merge", "s", "--out", out, "--quiet"]);
        assert_eq!(code(&run), 2, "{out}: {}", text(&run.stderr));
        assert_eq!(text(&run.stderr), message, "{out}");
    }
    assert!(!d.join("swd/summary.csv.journal").exists() && !d.join("nowhere").exists());
}
