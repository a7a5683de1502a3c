//! Durable sweeps (docs/scripting.md): the journal, `--resume` after a SIGKILL, `--shard` and
//! `--merge`, and `--planner all`. Drives the real binary in temporary folders; the points are
//! nominal plans of the paper's robot over short horizons, so a grid of 120 runs in about a
//! second and a kill lands midway.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use rpl::config::{PlannerChoice, PlannerKind};
use rpl::output::csv_io::{Table, read_table};
use rpl::sweep::Journal;
use rpl::trajectory::Summary;

fn paper() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join("paper.toml")
        .to_string_lossy()
        .into_owned()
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

/// `rpl sweep paper.toml ARGS…` in `dir`, asserting exit `expected`; returns (stdout, stderr).
fn sweep(dir: &Path, args: &[&str], expected: i32) -> (String, String) {
    let scenario = paper();
    let mut all = vec!["sweep", scenario.as_str()];
    all.extend_from_slice(args);
    let out = rpl(dir, &all);
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert_eq!(code(&out), expected, "{args:?}\nstdout: {stdout}\nstderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    (stdout, stderr)
}

/// `rpl sweep --merge ARGS…` in `dir`, asserting exit `expected`; returns (stdout, stderr).
fn merge(dir: &Path, args: &[&str], expected: i32) -> (String, String) {
    let mut all = vec!["sweep", "--merge"];
    all.extend_from_slice(args);
    let out = rpl(dir, &all);
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert_eq!(code(&out), expected, "{args:?}\nstdout: {stdout}\nstderr: {stderr}");
    (stdout, stderr)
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

fn summary(dir: &Path) -> Table {
    read_table(&dir.join("summary.csv")).expect("summary.csv")
}

fn journal_path(dir: &Path) -> PathBuf {
    dir.join("summary.csv.journal")
}

/// The complete (newline-terminated) rows of the journal in `dir` so far; 0 before its header
/// exists.
fn finished_rows(dir: &Path) -> usize {
    let Ok(bytes) = std::fs::read(journal_path(dir)) else {
        return 0;
    };
    let text = String::from_utf8_lossy(&bytes);
    let Some(header) = text.find("\npoint,") else {
        return 0;
    };
    let after = &text[header + 1..];
    after.matches('\n').count().saturating_sub(1)
}

/// 120 fast points: T = 10 s, 11 output samples, tumble rates 0, 0.0005, …, 0.0595.
const FAST: [&str; 6] = [
    "--set",
    "plan.horizon=10",
    "--set",
    "plan.samples=11",
    "--vary",
    "target.tumble_rate=0:0.0595:0.0005",
];

#[test]
fn a_killed_sweep_resumes_to_the_uninterrupted_summary() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let d = tmp.path();
    let killed = d.join("killed");
    let scenario = paper();
    let mut args = vec!["sweep", scenario.as_str(), "--planner", "nominal", "--quiet"];
    args.extend_from_slice(&FAST);
    args.extend_from_slice(&["--jobs", "1", "--out", "killed"]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .current_dir(d)
        .args(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("rpl starts");
    let started = Instant::now();
    while finished_rows(&killed) < 5 {
        assert!(
            child.try_wait().expect("child status").is_none(),
            "the sweep finished before it could be killed"
        );
        assert!(started.elapsed() < Duration::from_secs(60), "no progress");
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().expect("SIGKILL");
    child.wait().expect("reaped");
    let done = finished_rows(&killed);
    assert!((5..120).contains(&done), "killed midway: {done} rows");
    assert!(!killed.join("summary.csv").exists(), "summary.csv is written only at the end");
    // a write cut short by the kill: a torn last line is dropped and its point run again
    let mut bytes = std::fs::read(journal_path(&killed)).expect("journal");
    if bytes.last() == Some(&b'\n') {
        bytes.extend_from_slice(b"120,0.0595,paper,nomi");
        std::fs::write(journal_path(&killed), &bytes).expect("tears the last line");
    }

    let mut resume: Vec<&str> = vec!["--planner", "nominal"];
    resume.extend_from_slice(&FAST);
    resume.extend_from_slice(&["--jobs", "2", "--out", "killed", "--resume"]);
    let (stdout, stderr) = sweep(d, &resume, 0);
    let ran = 120 - done;
    assert!(
        stdout.starts_with(&format!(
            "sweep paper (nominal): 120 points, 0 failed \
             ({ran} planned now, {done} from the journal)"
        )),
        "{stdout}"
    );
    assert!(stderr.contains("was cut short"), "{stderr}");

    let mut whole: Vec<&str> = vec!["--planner", "nominal", "--quiet"];
    whole.extend_from_slice(&FAST);
    whole.extend_from_slice(&["--out", "whole"]);
    sweep(d, &whole, 0);
    let (resumed, uninterrupted) = (summary(&killed), summary(&d.join("whole")));
    assert_eq!(resumed.rows.len(), 120);
    assert_eq!(untimed(&resumed), untimed(&uninterrupted), "row for row");

    let journal = Journal::read(&journal_path(&killed)).expect("a valid journal").expect("kept");
    assert_eq!((journal.rows.len(), journal.torn), (120, None));

    // a finished journal resumes to nothing to do
    let (stdout, _) = sweep(d, &resume, 0);
    assert!(stdout.contains("(0 planned now, 120 from the journal)"), "{stdout}");
    assert_eq!(untimed(&summary(&killed)), untimed(&uninterrupted));
}

/// 10 points: T = 8 … 12 s × two tumble rates.
fn grid_args(rates: &str) -> Vec<String> {
    [
        "--set",
        "plan.samples=11",
        "--vary",
        "plan.horizon=8:12:1",
        "--vary",
        &format!("target.tumble_rate={rates}"),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

#[test]
fn shards_merge_to_the_unsharded_summary_and_merge_refuses_overlaps_gaps_and_other_sweeps() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let d = tmp.path();
    let scenario = paper();
    let grid = grid_args("0.01,0.02");
    let args = |extra: &[&str]| {
        let mut all: Vec<String> = vec!["sweep".into(), scenario.clone()];
        all.extend(["--planner", "nominal", "--quiet", "--jobs", "1"].map(String::from));
        all.extend(grid.iter().cloned());
        all.extend(extra.iter().map(|s| s.to_string()));
        all
    };
    // the three shards as three processes at once, and the whole grid
    let children: Vec<_> = (1..=3)
        .map(|i| {
            Command::new(env!("CARGO_BIN_EXE_rpl"))
                .current_dir(d)
                .args(args(&["--shard", &format!("{i}/3"), "--out", &format!("s{i}")]))
                .output()
        })
        .collect();
    for c in children {
        let c = c.expect("shard runs");
        assert_eq!(code(&c), 0, "{}", text(&c.stderr));
    }
    let whole = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .current_dir(d)
        .args(args(&["--out", "whole"]))
        .output()
        .expect("runs");
    assert_eq!(code(&whole), 0, "{}", text(&whole.stderr));

    // shard 2/3 holds points 2, 5, 8 (0-based 1, 4, 7), in grid order
    let s2 = summary(&d.join("s2"));
    let keys: Vec<(&str, &str)> = s2.rows.iter().map(|r| (r[0].as_str(), r[1].as_str())).collect();
    assert_eq!(keys, [("8", "0.02"), ("10", "0.01"), ("11", "0.02")]);

    let (stdout, _) = merge(d, &["s1", "s2", "s3", "--out", "merged"], 0);
    assert!(
        stdout.starts_with("merged 3 shards of sweep paper (nominal): 10 points, 0 failed"),
        "{stdout}"
    );
    let expected = untimed(&summary(&d.join("whole")));
    assert_eq!(untimed(&summary(&d.join("merged"))), expected);
    merge(d, &["s3", "s1", "s2", "--out", "merged2", "--quiet"], 0);
    assert_eq!(untimed(&summary(&d.join("merged2"))), expected, "in any order");
    // the merged folder is a whole-grid sweep: resuming it has nothing to do
    let mut resume: Vec<&str> = vec!["--planner", "nominal", "--out", "merged", "--resume"];
    let grid_refs: Vec<&str> = grid.iter().map(String::as_str).collect();
    resume.extend_from_slice(&grid_refs);
    let (stdout, _) = sweep(d, &resume, 0);
    assert!(stdout.contains("(0 planned now, 10 from the journal)"), "{stdout}");

    // a shard of another grid, of another planner, and an unfinished shard
    let other = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .current_dir(d)
        .args(args(&["--shard", "2/3", "--out", "t2"]))
        .args(["--vary", "target.center.0=2.2"])
        .output()
        .expect("runs");
    assert_eq!(code(&other), 0, "{}", text(&other.stderr));
    let mut local = args(&["--shard", "2/3", "--out", "l2"]);
    local[3] = "local".into();
    assert_eq!(
        code(
            &Command::new(env!("CARGO_BIN_EXE_rpl"))
                .current_dir(d)
                .args(&local)
                .output()
                .expect("runs")
        ),
        0
    );
    std::fs::create_dir(d.join("u2")).expect("mkdir");
    let journal = std::fs::read_to_string(journal_path(&d.join("s2"))).expect("journal");
    let unfinished = &journal[..journal.trim_end().rfind('\n').expect("rows") + 1];
    std::fs::write(journal_path(&d.join("u2")), unfinished).expect("writes");
    let last = journal.trim_end().rsplit('\n').next().expect("a row");
    let lacking = last.split(',').next().expect("point");

    for (dirs, message) in [
        (&["s1", "s1", "s2", "s3"][..], "--merge: shard 1/3 is given twice: s1 and s1"),
        (&["s1", "s3"][..], "--merge: shard 2/3 is missing: no folder given holds it"),
        (
            &["s1", "t2", "s3"][..],
            "--merge: t2 is not a shard of the sweep in s1: journal grid differs: it varies \
             3 keys (plan.horizon, target.tumble_rate, target.center.0), not 2",
        ),
        (
            &["s1", "l2", "s3"][..],
            "--merge: l2 is not a shard of the sweep in s1: journal was written for --planner \
             local, not nominal",
        ),
        (&["s1", "u2", "s3"][..], "--merge: u2 (shard 2/3) is unfinished: it has 2 of its 3 rows"),
        (&["s1", "whole"][..], "--merge: whole is shard 1/1 but s1 is shard 1/3"),
        (&["s1", "nowhere"][..], "--merge: nowhere has no sweep journal"),
    ] {
        let mut all = dirs.to_vec();
        all.extend_from_slice(&["--out", "refused"]);
        let (_, stderr) = merge(d, &all, 2);
        assert!(stderr.contains(message), "{dirs:?}: {stderr:?} should contain {message:?}");
        assert!(!d.join("refused").exists(), "{dirs:?}: a refused merge writes nothing");
    }
    let (_, stderr) = merge(d, &["s1", "u2", "s3"], 2);
    assert!(stderr.contains(&format!("lacks point {lacking} (")), "{stderr}");

    // a grid that differs in one value
    let other_rates = grid_args("0.01,0.03");
    let mut t = vec![
        "sweep".to_string(),
        scenario.clone(),
        "--planner".into(),
        "nominal".into(),
        "--quiet".into(),
    ];
    t.extend(other_rates);
    t.extend(["--shard", "2/3", "--out", "v2"].map(String::from));
    assert_eq!(
        code(
            &Command::new(env!("CARGO_BIN_EXE_rpl"))
                .current_dir(d)
                .args(&t)
                .output()
                .expect("runs")
        ),
        0
    );
    let (_, stderr) = merge(d, &["s1", "v2", "s3", "--out", "refused"], 2);
    assert!(
        stderr
            .contains("journal grid differs at axis target.tumble_rate: value 2 is 0.03, not 0.02"),
        "{stderr}"
    );
}

#[test]
fn resume_refuses_the_journal_of_another_sweep_and_a_fresh_run_replaces_it() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let d = tmp.path();
    let base = ["--set", "plan.horizon=10", "--set", "plan.samples=11", "--out", "r"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        let mut all = base.to_vec();
        all.extend_from_slice(extra);
        all
    };
    let rates = ["--vary", "target.tumble_rate=0.01,0.02"];
    let nominal = ["--planner", "nominal"];
    let (_, stderr) = sweep(d, &with(&[&nominal[..], &rates[..], &["--resume"]].concat()), 0);
    assert!(
        stderr.contains(
            "note: --resume: there is no journal r/summary.csv.journal; running every point"
        ),
        "{stderr}"
    );
    let journal = std::fs::read(journal_path(&d.join("r"))).expect("journal");

    let cases: &[(&[&str], &str)] = &[
        (
            &["--planner", "local", "--vary", "target.tumble_rate=0.01,0.02"],
            "--resume: journal was written for --planner nominal, not local \
             (r/summary.csv.journal; run without --resume to start over)",
        ),
        (
            &["--planner", "all", "--vary", "target.tumble_rate=0.01,0.02"],
            "journal was written for --planner nominal, not all",
        ),
        (
            &["--planner", "nominal", "--vary", "target.tumble_rate=0.01,0.03"],
            "journal grid differs at axis target.tumble_rate: value 2 is 0.02, not 0.03",
        ),
        (
            &["--planner", "nominal", "--vary", "target.tumble_rate=0.01:0.03:0.01"],
            "journal grid differs at axis target.tumble_rate: 2 values 0.01 … 0.02, \
             not 3 values 0.01 … 0.03",
        ),
        (
            &["--planner", "nominal", "--vary", "plan.zeta.0=0.01,0.02"],
            "journal grid differs at axis 1: target.tumble_rate, not plan.zeta.0",
        ),
        (
            &[
                "--planner",
                "nominal",
                "--vary",
                "target.tumble_rate=0.01,0.02",
                "--vary",
                "plan.zeta.0=0",
            ],
            "journal grid differs: it varies 1 key (target.tumble_rate), not 2 \
             (target.tumble_rate, plan.zeta.0)",
        ),
        (
            &[
                "--planner",
                "nominal",
                "--vary",
                "target.tumble_rate=0.01,0.02",
                "--set",
                "plan.feedback_gain=3",
            ],
            "journal was written for another scenario: paper fnv1a64:",
        ),
        (
            &["--planner", "nominal", "--vary", "target.tumble_rate=0.01,0.02", "--shard", "1/2"],
            "journal was written for the whole grid, not --shard 1/2",
        ),
    ];
    for (args, message) in cases {
        let (_, stderr) = sweep(d, &with(&[args, &["--resume"][..]].concat()), 2);
        assert!(stderr.contains(message), "{args:?}: {stderr:?} should contain {message:?}");
        let now = std::fs::read(journal_path(&d.join("r"))).expect("journal");
        assert!(now == journal, "{args:?}: a refused resume leaves the journal alone");
    }

    // a journal whose rows are not the grid's is refused, naming the line
    let tampered =
        String::from_utf8(journal.clone()).expect("utf-8").replace("\n1,0.01,", "\n1,0.05,");
    std::fs::write(journal_path(&d.join("r")), tampered).expect("writes");
    let (_, stderr) = sweep(d, &with(&[&nominal[..], &rates[..], &["--resume"]].concat()), 2);
    assert!(
        stderr.contains(
            ": point 1 has target.tumble_rate=0.05, but the grid's point 1 has \
             target.tumble_rate=0.01 (run without --resume to start over)"
        ),
        "{stderr}"
    );
    // so are a figure that is not a finite number and a whole line that is not a row
    let text = String::from_utf8(journal.clone()).expect("utf-8");
    let row = text.lines().find(|l| l.starts_with("2,0.02,paper,nominal,ok,")).expect("row 2");
    let fields: Vec<&str> = row.split(',').collect();
    let edit = |k: usize, to: &str| {
        let mut fields = fields.clone();
        fields[k] = to;
        text.replace(row, &fields.join(","))
    };
    let line = 1 + text.lines().position(|l| l == row).expect("its line");
    for (tampered, message) in [
        (edit(6, "NaN"), format!("line {line}: column objective: `NaN` is not a finite number")),
        // and a row that is not this planner's, or not this point's
        (
            edit(4, "converged"),
            format!("line {line}: column status: the nominal planner does not write `converged`"),
        ),
        (
            edit(5, "25"),
            format!("line {line}: column horizon: `25` is not point 2's plan.horizon, 10"),
        ),
        (
            format!("{text}garbage\n"),
            format!("line {}: 1 fields, not 18", text.lines().count() + 1),
        ),
    ] {
        std::fs::write(journal_path(&d.join("r")), tampered).expect("writes");
        let (_, stderr) = sweep(d, &with(&[&nominal[..], &rates[..], &["--resume"]].concat()), 2);
        assert!(stderr.contains(&message), "{stderr:?} should contain {message:?}");
    }
    std::fs::write(journal_path(&d.join("r")), "plan.horizon,scenario\n").expect("writes");
    let (_, stderr) = sweep(d, &with(&[&nominal[..], &rates[..], &["--resume"]].concat()), 2);
    assert!(stderr.contains("not an rpl sweep journal"), "{stderr}");

    // without --resume, a journal is replaced: the sweep starts over
    let (stdout, stderr) = sweep(d, &with(&["--planner", "local", "--vary", "plan.zeta.0=0"]), 0);
    assert!(stdout.starts_with("sweep paper (local): 1 point, 0 failed, "), "{stdout}");
    assert!(
        stderr.contains("note: replacing the journal of an earlier sweep, r/summary.csv.journal"),
        "{stderr}"
    );
    let journal = Journal::read(&journal_path(&d.join("r"))).expect("valid").expect("exists");
    assert_eq!(journal.identity.planner, PlannerChoice::One(PlannerKind::Local));
    assert_eq!(journal.identity.planners, [PlannerKind::Local]);
    assert_eq!(journal.rows.len(), 1);
}

#[test]
fn planner_all_has_a_row_per_point_and_planner_in_grid_then_planner_order() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let d = tmp.path();
    let grid = [
        "--set",
        "plan.samples=101",
        "--vary",
        "plan.horizon=20,30",
        "--vary",
        "target.tumble_rate=0.01,0.02",
    ];
    let mut args = vec!["--planner", "all", "--out", "all"];
    args.extend_from_slice(&grid);
    let (stdout, _) = sweep(d, &args, 0);
    assert!(stdout.starts_with("sweep paper (all): 4 points, 12 plans, 0 failed, "), "{stdout}");
    let t = summary(&d.join("all"));
    let mut header = vec!["plan.horizon".to_string(), "target.tumble_rate".to_string()];
    header.extend(Summary::COLUMNS.iter().map(|c| c.to_string()));
    assert_eq!(t.headers, header, "the varied keys, then the summary columns");
    let planner = t.column("planner").expect("a planner column");
    let planners = ["nominal", "local", "optimal"];
    let points = [("20", "0.01"), ("20", "0.02"), ("30", "0.01"), ("30", "0.02")];
    assert_eq!(t.rows.len(), 12);
    for (i, row) in t.rows.iter().enumerate() {
        assert_eq!((row[0].as_str(), row[1].as_str()), points[i / 3], "row {i}");
        assert_eq!(row[planner], planners[i % 3], "row {i}");
    }

    // point 3's rows are what `rpl plan --planner all` writes for it
    let scenario = paper();
    let out = rpl(
        d,
        &[
            "plan",
            &scenario,
            "--quiet",
            "--set",
            "plan.samples=101",
            "--set",
            "plan.horizon=30",
            "--set",
            "target.tumble_rate=0.01",
            "--out",
            "plan",
        ],
    );
    assert_eq!(code(&out), 0, "{}", text(&out.stderr));
    let plan = untimed(&summary(&d.join("plan")));
    let swept = untimed(&t);
    let point3: Vec<Vec<String>> = swept.rows[6..9].iter().map(|r| r[2..].to_vec()).collect();
    assert_eq!(point3, plan.rows);

    // sharded and merged, the same table
    for i in ["1/2", "2/2"] {
        let out_dir = format!("all{}", &i[..1]);
        let mut args = vec!["--planner", "all", "--quiet", "--shard", i, "--out", &out_dir];
        args.extend_from_slice(&grid);
        sweep(d, &args, 0);
    }
    let (stdout, _) = merge(d, &["all1", "all2", "--out", "merged"], 0);
    assert!(
        stdout.starts_with("merged 2 shards of sweep paper (all): 4 points, 12 plans, 0 failed"),
        "{stdout}"
    );
    assert_eq!(untimed(&summary(&d.join("merged"))), swept);
    // merged again into the same folder: the earlier merge is replaced, with a note
    let (_, stderr) = merge(d, &["all1", "all2", "--out", "merged"], 0);
    assert!(
        stderr.contains(
            "note: replacing the journal of an earlier sweep, merged/summary.csv.journal"
        ),
        "{stderr}"
    );

    // the shell loop of scripts/sweep_loop.sh, one `rpl plan` per point: the same table
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts").join("sweep_loop.sh");
    let out = Command::new("bash")
        .arg(&script)
        .current_dir(d)
        .env("RPL", env!("CARGO_BIN_EXE_rpl"))
        .env("SCENARIO", &scenario)
        .env("PLANNER", "all")
        .env("OUT", "loop")
        .env("VALUES1", "20 30")
        .env("VALUES2", "0.01 0.02")
        .env("SETS", "plan.samples=101")
        .output()
        .expect("bash runs");
    assert_eq!(code(&out), 0, "{}", text(&out.stderr));
    assert_eq!(text(&out.stdout), "4 points, 0 failed; wrote loop/summary.csv\n");
    assert_eq!(untimed(&summary(&d.join("loop"))), swept);
}
