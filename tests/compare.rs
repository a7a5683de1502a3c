//! `rpl compare`: the tolerance rule, row alignment, column selection, bad input, folders, and the
//! binary's exit codes and report.

use std::path::{Path, PathBuf};
use std::process::Command;

use rpl::Error;
use rpl::config::{CompareConfig, Verbosity};
use rpl::output::compare::{Alignment, CompareOptions, compare_paths};
use rpl::output::csv_io::{summary_bytes, trajectory_bytes};
use rpl::plan::PlannerKind;
use rpl::trajectory::{Sample, SampleParts, Status, Summary, Trajectory};

fn trajectory(rows: usize) -> Trajectory {
    let (n, a) = (6, 2);
    let samples = (0..rows)
        .map(|i| {
            let t = i as f64 * 0.3;
            let f = |k: usize| (0.1 * t + k as f64).sin();
            Sample::from(SampleParts {
                t,
                q: (0..n).map(f).collect(),
                dq: (0..n).map(|k| f(k + 10)).collect(),
                ddq: (0..n).map(|k| f(k + 20)).collect(),
                tau: (0..n).map(|k| f(k + 30)).collect(),
                zeta: (0..a).map(|k| f(k + 40)).collect(),
                base: vec![f(50), f(51), 0.0, f(53), f(54), 1e-14 * f(55)],
                ee: (0..a)
                    .map(|k| vec![f(60 + k), f(62 + k), f(64 + k), f(66 + k), f(68 + k), f(70 + k)])
                    .collect(),
                ke: 0.1 + 0.01 * f(80),
                power: 0.01 * f(81),
                energy: 0.05 * t,
            })
        })
        .collect();
    Trajectory { n_joints: n, n_arms: a, space: Default::default(), samples }
}

fn summary_rows() -> Vec<Summary> {
    [PlannerKind::Nominal, PlannerKind::Local, PlannerKind::Optimal]
        .iter()
        .enumerate()
        .map(|(i, &planner)| Summary {
            scenario: "paper".into(),
            planner,
            status: if i == 2 { Status::Converged } else { Status::Ok },
            horizon: 30.0,
            objective: Some(2.7 + i as f64 * 0.1),
            ke_integral: Some(2.7 + i as f64 * 0.1),
            actuator_energy: Some(0.9 - i as f64 * 0.1),
            peak_power: Some(0.045),
            final_ke: Some(0.0),
            max_base_rate: Some(3e-14),
            capture_pos_err: Some(1e-12),
            capture_vel_err: Some(2e-12),
            peak_joint_rate: Some(0.3),
            solve_seconds: 0.01 * (i + 1) as f64,
            iterations: if i == 2 { 12 } else { 0 },
        })
        .collect()
}

fn write(path: &Path, bytes: &[u8]) -> PathBuf {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).unwrap();
    }
    std::fs::write(path, bytes).unwrap();
    path.to_path_buf()
}

fn opts() -> CompareOptions {
    CompareOptions::default()
}

/// Rewrites field (`row`, `col`) of a CSV text (row 0 is the header).
fn edit(text: &str, row: usize, col: &str, f: impl Fn(&str) -> String) -> String {
    let mut lines: Vec<Vec<String>> =
        text.lines().map(|l| l.split(',').map(String::from).collect()).collect();
    let c = lines[0].iter().position(|h| h == col).unwrap();
    lines[row][c] = f(&lines[row][c]);
    lines.iter().map(|l| l.join(",")).collect::<Vec<_>>().join("\n") + "\n"
}

fn traj_text() -> String {
    String::from_utf8(trajectory_bytes(&trajectory(101)).unwrap()).unwrap()
}

fn summary_text() -> String {
    String::from_utf8(summary_bytes(&summary_rows()).unwrap()).unwrap()
}

#[test]
fn a_file_against_itself_passes() {
    let d = tempfile::tempdir().unwrap();
    let t = write(&d.path().join("trajectory.csv"), traj_text().as_bytes());
    let s = write(&d.path().join("summary.csv"), summary_text().as_bytes());
    let c = compare_paths(&t, &t, &opts()).unwrap();
    assert!(c.passed());
    assert_eq!(c.files[0].alignment, Alignment::Time);
    assert_eq!(c.files[0].rows, 101);
    assert_eq!(c.files[0].compared.len(), 1 + 24 + 2 + 6 + 12 + 3);
    assert!(c.failure_message().is_none());
    assert!(c.report().contains("all within"));
    let c = compare_paths(&s, &s, &opts()).unwrap();
    assert!(c.passed());
    assert_eq!(c.files[0].alignment, Alignment::Key);
    assert!(!c.files[0].compared.contains(&"solve_seconds".to_string()));
}

#[test]
fn a_relative_change_of_1e_6_in_energy_fails_naming_column_and_row() {
    let d = tempfile::tempdir().unwrap();
    let text = traj_text();
    let g = write(&d.path().join("g/trajectory.csv"), text.as_bytes());
    // data row 41 is line 42 (header is line 1): t = 40 * 0.3 = 12
    let changed = edit(&text, 41, "energy", |v| {
        let x: f64 = v.parse().unwrap();
        format!("{}", x * (1.0 + 1e-6))
    });
    let n = write(&d.path().join("n/trajectory.csv"), changed.as_bytes());
    let c = compare_paths(&g, &n, &CompareOptions { rtol: 1e-9, ..opts() }).unwrap();
    assert!(!c.passed());
    assert_eq!(c.differing_values(), 1);
    assert_eq!(c.differing_columns(), 1);
    let diff = c.diff(None, "energy").unwrap();
    assert_eq!(diff.count, 1);
    assert_eq!(diff.first.row, format!("t={}", 40.0 * 0.3));
    assert!((diff.max_rel - 1e-6).abs() < 1e-9, "{}", diff.max_rel);
    let msg = c.failure_message().unwrap();
    assert!(msg.contains("rtol=1e-9, atol=1e-12"), "{msg}");
    assert!(
        msg.contains("1 values in 1 columns") && msg.contains("energy") && msg.contains("t=12"),
        "{msg}"
    );
    assert!(msg.contains(&diff.first.golden) && msg.contains(&diff.first.new), "{msg}");
    let report = c.report();
    assert!(
        report.lines().count() == 2 && report.contains("energy") && report.contains("t=12"),
        "{report}"
    );
    // within a looser tolerance it passes
    assert!(compare_paths(&g, &n, &CompareOptions { rtol: 1e-5, ..opts() }).unwrap().passed());
    // and a change below the default rtol passes
    let tiny =
        edit(&text, 41, "energy", |v| format!("{}", v.parse::<f64>().unwrap() * (1.0 + 1e-11)));
    let n2 = write(&d.path().join("n2/trajectory.csv"), tiny.as_bytes());
    assert!(compare_paths(&g, &n2, &opts()).unwrap().passed());
}

#[test]
fn atol_covers_values_near_zero() {
    let d = tempfile::tempdir().unwrap();
    let text = traj_text();
    let g = write(&d.path().join("g.csv"), text.as_bytes());
    let n =
        write(&d.path().join("n.csv"), edit(&text, 1, "base_angle", |_| "5e-13".into()).as_bytes());
    assert!(compare_paths(&g, &n, &opts()).unwrap().passed()); // 5e-13 ≤ atol 1e-12
    let n = write(
        &d.path().join("n3.csv"),
        edit(&text, 1, "base_angle", |_| "2e-12".into()).as_bytes(),
    );
    let c = compare_paths(&g, &n, &opts()).unwrap();
    assert_eq!(c.diff(None, "base_angle").unwrap().max_rel, f64::INFINITY);
}

#[test]
fn a_missing_column_is_bad_input_naming_it() {
    let d = tempfile::tempdir().unwrap();
    let text = summary_text();
    let g = write(&d.path().join("g.csv"), text.as_bytes());
    let n = write(&d.path().join("n.csv"), text.replacen("peak_power", "peak_powr", 1).as_bytes());
    let e = compare_paths(&g, &n, &opts()).unwrap_err();
    assert!(e.is_bad_input());
    let m = e.to_string();
    assert!(m.contains("peak_power") && m.contains("n.csv"), "{m}");
    // an extra column in NEW is ignored
    let extra: String = text.lines().map(|l| format!("{l},x\n")).collect();
    let n = write(&d.path().join("extra.csv"), extra.as_bytes());
    assert!(compare_paths(&g, &n, &opts()).unwrap().passed());
}

#[test]
fn different_row_counts_are_bad_input() {
    let d = tempfile::tempdir().unwrap();
    let g = write(&d.path().join("g.csv"), traj_text().as_bytes());
    let n = write(&d.path().join("n.csv"), trajectory_bytes(&trajectory(100)).unwrap().as_slice());
    let e = compare_paths(&g, &n, &opts()).unwrap_err();
    assert!(e.is_bad_input());
    assert!(e.to_string().contains("100 data rows") && e.to_string().contains("101"), "{e}");
    // an unparsable file is bad input too
    let bad = write(&d.path().join("bad.csv"), b"t,a\n1,2\n3\n");
    assert!(compare_paths(&g, &bad, &opts()).unwrap_err().is_bad_input());
    let missing = d.path().join("nope.csv");
    assert!(matches!(compare_paths(&g, &missing, &opts()).unwrap_err(), Error::Read { .. }));
}

#[test]
fn a_status_text_mismatch_fails() {
    let d = tempfile::tempdir().unwrap();
    let text = summary_text();
    let g = write(&d.path().join("g.csv"), text.as_bytes());
    let n = write(
        &d.path().join("n.csv"),
        edit(&text, 3, "status", |_| "max_iterations".into()).as_bytes(),
    );
    let c = compare_paths(&g, &n, &opts()).unwrap();
    assert!(!c.passed());
    let diff = c.diff(None, "status").unwrap();
    assert_eq!(diff.first.row, "planner=optimal");
    assert_eq!(
        (diff.first.golden.as_str(), diff.first.new.as_str()),
        ("converged", "max_iterations")
    );
    assert!(diff.first.abs_diff.is_nan());
    assert!(c.failure_message().unwrap().contains("golden converged, new max_iterations"));
}

#[test]
fn empty_fields_must_match_empty_and_inf_nan_match_textually() {
    let d = tempfile::tempdir().unwrap();
    let text = summary_text();
    let failed = edit(&text, 2, "objective", |_| String::new());
    let g = write(&d.path().join("g.csv"), failed.as_bytes());
    assert!(compare_paths(&g, &g, &opts()).unwrap().passed());
    let n = write(&d.path().join("n.csv"), text.as_bytes());
    let c = compare_paths(&g, &n, &opts()).unwrap();
    let diff = c.diff(None, "objective").unwrap();
    assert_eq!((diff.first.row.as_str(), diff.first.golden.as_str()), ("planner=local", ""));
    let special =
        edit(&edit(&text, 1, "final_ke", |_| "NaN".into()), 2, "final_ke", |_| "inf".into());
    let g = write(&d.path().join("special.csv"), special.as_bytes());
    assert!(compare_paths(&g, &g, &opts()).unwrap().passed());
    let c = compare_paths(&g, &n, &opts()).unwrap();
    assert_eq!(c.diff(None, "final_ke").unwrap().count, 2, "{c:#?}");
    assert_eq!(c.diff(None, "final_ke").unwrap().first.abs_diff, f64::INFINITY);
}

#[test]
fn columns_restricts_the_comparison() {
    let d = tempfile::tempdir().unwrap();
    let text = traj_text();
    let g = write(&d.path().join("g.csv"), text.as_bytes());
    let n = write(
        &d.path().join("n.csv"),
        edit(&text, 10, "ke", |v| format!("{}", v.parse::<f64>().unwrap() + 1.0)).as_bytes(),
    );
    assert!(!compare_paths(&g, &n, &opts()).unwrap().passed());
    let only = |cols: &[&str]| CompareOptions {
        columns: Some(cols.iter().map(|c| c.to_string()).collect()),
        ..opts()
    };
    let c = compare_paths(&g, &n, &only(&["energy", "power"])).unwrap();
    assert!(c.passed());
    assert_eq!(c.files[0].compared, ["t", "power", "energy"]); // t always, for alignment
    let c = compare_paths(&g, &n, &only(&["ke"])).unwrap();
    assert!(!c.passed() && c.diff(None, "ke").is_some());
    // a named column that GOLDEN does not have is bad input
    let e = compare_paths(&g, &n, &only(&["kee"])).unwrap_err();
    assert!(e.is_bad_input() && e.to_string().contains("kee"), "{e}");
}

#[test]
fn solve_seconds_is_ignored_unless_named() {
    let d = tempfile::tempdir().unwrap();
    let text = summary_text();
    let g = write(&d.path().join("g.csv"), text.as_bytes());
    let n = write(
        &d.path().join("n.csv"),
        edit(&text, 1, "solve_seconds", |_| "99.5".into()).as_bytes(),
    );
    assert!(compare_paths(&g, &n, &opts()).unwrap().passed());
    let c = compare_paths(
        &g,
        &n,
        &CompareOptions { columns: Some(vec!["solve_seconds".into()]), ..opts() },
    )
    .unwrap();
    assert_eq!(c.diff(None, "solve_seconds").unwrap().first.row, "planner=nominal");
}

#[test]
fn summary_rows_align_by_sweep_keys_and_planner() {
    let d = tempfile::tempdir().unwrap();
    let g = write(
        &d.path().join("g.csv"),
        b"plan.horizon,scenario,planner,status,objective\n25,paper,local,ok,1.5\n30,paper,local,ok,2.5\n",
    );
    // reordered rows and 30.0 spelled differently: still aligned
    let n = write(
        &d.path().join("n.csv"),
        b"plan.horizon,scenario,planner,status,objective\n30.0,paper,local,ok,2.5\n25,paper,local,ok,1.5\n",
    );
    assert!(compare_paths(&g, &n, &opts()).unwrap().passed());
    let n = write(
        &d.path().join("n2.csv"),
        b"plan.horizon,scenario,planner,status,objective\n30,paper,local,ok,2.6\n25,paper,local,ok,1.5\n",
    );
    let c = compare_paths(&g, &n, &opts()).unwrap();
    assert_eq!(c.diff(None, "objective").unwrap().first.row, "plan.horizon=30,planner=local");
    // a key with no partner (same row count): the rows cannot be aligned (exit 2), whatever
    // row is at its position (docs/outputs.md#rpl-compare)
    let n = write(
        &d.path().join("n3.csv"),
        b"plan.horizon,scenario,planner,status,objective\n35,paper,local,ok,2.5\n25,paper,local,ok,1.5\n",
    );
    let e = compare_paths(&g, &n, &opts()).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert_eq!(
        e.to_string(),
        format!(
            "{}: has no row with the key plan.horizon=30,planner=local (row 2 of GOLDEN {}): \
             summary rows are matched by their key",
            n.display(),
            g.display()
        )
    );
    // a key on two rows, in NEW or in GOLDEN (25 and 25.0 are one key): not matched by position
    let twice = write(
        &d.path().join("n4.csv"),
        b"plan.horizon,scenario,planner,status,objective\n25,paper,local,ok,1.5\n25.0,paper,local,ok,2.5\n",
    );
    for (golden, new) in [(&g, &twice), (&twice, &g)] {
        let e = compare_paths(golden, new, &opts()).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert_eq!(
            e.to_string(),
            format!(
                "{}: rows 1 and 2 have the same key plan.horizon=25,planner=local: summary rows \
                 are matched by their key",
                twice.display()
            )
        );
    }
}

#[test]
fn the_binary_exits_2_on_a_sweep_key_without_partner() {
    let d = tempfile::tempdir().unwrap();
    let header = "plan.horizon,target.tumble_rate,scenario,planner,status,objective\n";
    let g = write(
        &d.path().join("g.csv"),
        format!("{header}20,0.01,paper,nominal,ok,4.2\n25,0.01,paper,nominal,ok,3.4\n").as_bytes(),
    );
    let n = write(
        &d.path().join("n.csv"),
        format!("{header}21,0.01,paper,nominal,ok,4.2\n25,0.01,paper,nominal,ok,3.4\n").as_bytes(),
    );
    let out =
        Command::new(env!("CARGO_BIN_EXE_rpl")).arg("compare").args([&g, &n]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&out.stdout), "");
    assert_eq!(
        String::from_utf8_lossy(&out.stderr),
        format!(
            "error: {}: has no row with the key plan.horizon=20,target.tumble_rate=0.01,\
             planner=nominal (row 1 of GOLDEN {}): summary rows are matched by their key\n",
            n.display(),
            g.display()
        )
    );
}

fn plan_folder(root: &Path) {
    write(&root.join("summary.csv"), summary_text().as_bytes());
    for p in ["nominal", "local", "optimal"] {
        write(&root.join(p).join("trajectory.csv"), traj_text().as_bytes());
        write(&root.join(p).join("notes.txt"), b"not compared");
    }
}

#[test]
fn folders_compare_file_by_file() {
    let d = tempfile::tempdir().unwrap();
    let (g, n) = (d.path().join("golden"), d.path().join("new"));
    plan_folder(&g);
    plan_folder(&n);
    let c = compare_paths(&g, &n, &opts()).unwrap();
    assert!(c.passed());
    assert_eq!(c.files.len(), 4);
    // one changed value in local/trajectory.csv
    let changed =
        edit(&traj_text(), 5, "tau3", |v| format!("{}", v.parse::<f64>().unwrap() + 1e-3));
    write(&n.join("local/trajectory.csv"), changed.as_bytes());
    let c = compare_paths(&g, &n, &opts()).unwrap();
    assert!(!c.passed());
    assert!(c.diff(Some("local/trajectory.csv"), "tau3").is_some());
    assert!(c.diff(Some("nominal/trajectory.csv"), "tau3").is_none());
    let msg = c.failure_message().unwrap();
    assert!(msg.contains("local/trajectory.csv") && msg.contains("tau3"), "{msg}");
    // --columns in folder mode: a name found in some file is fine
    let only = CompareOptions { columns: Some(vec!["objective".into()]), ..opts() };
    assert!(compare_paths(&g, &n, &only).unwrap().passed());
    // a file missing in NEW is bad input naming it
    std::fs::remove_file(n.join("optimal/trajectory.csv")).unwrap();
    let e = compare_paths(&g, &n, &opts()).unwrap_err();
    assert!(e.is_bad_input() && e.to_string().contains("optimal/trajectory.csv"), "{e}");
    // folder against file
    let e = compare_paths(&g, &n.join("summary.csv"), &opts()).unwrap_err();
    assert!(e.is_bad_input());
    // an empty GOLDEN folder
    std::fs::create_dir_all(d.path().join("empty")).unwrap();
    assert!(compare_paths(&d.path().join("empty"), &n, &opts()).unwrap_err().is_bad_input());
}

#[test]
fn a_text_mismatch_reports_text_as_its_difference() {
    let d = tempfile::tempdir().unwrap();
    let text = traj_text();
    let g = write(&d.path().join("g.csv"), text.as_bytes());
    let n = write(&d.path().join("n.csv"), edit(&text, 5, "q1", |_| "abc".into()).as_bytes());
    let c = compare_paths(&g, &n, &opts()).unwrap();
    let d = c.diff(None, "q1").expect("q1 differs");
    assert_eq!((d.count, d.worst.new.as_str()), (1, "abc"));
    // the numeric pairs all match, so no number measures the difference
    let line = c.report().lines().find(|l| l.contains(" q1 ")).expect("a line for q1").to_string();
    let cells: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(&cells[1..5], ["q1", "1/101", "text", "text"], "{line}");
    assert!(line.ends_with(" abc"), "{line}");
}

#[test]
fn a_column_name_twice_is_bad_input() {
    let d = tempfile::tempdir().unwrap();
    let g = write(&d.path().join("g.csv"), b"t,x,x\n0,1,2\n");
    let n = write(&d.path().join("n.csv"), b"t,x,y\n0,1,9\n");
    let e =
        compare_paths(&g, &n, &CompareOptions { rtol: 0.0, atol: 0.0, columns: None }).unwrap_err();
    assert!(e.is_bad_input(), "{e}");
    assert!(
        e.to_string().contains("x is the name of two columns of GOLDEN")
            && e.to_string().contains("g.csv (column 3 again)"),
        "{e}"
    );
    let e = compare_paths(&n, &g, &opts()).unwrap_err();
    assert!(e.to_string().contains("x is the name of two columns of NEW"), "{e}");
    // a column not compared may be there twice
    let only_t = CompareOptions { columns: Some(vec!["t".into()]), ..opts() };
    assert!(compare_paths(&g, &g, &only_t).unwrap().passed());
}

#[test]
fn bad_tolerances_are_bad_input() {
    let d = tempfile::tempdir().unwrap();
    let g = write(&d.path().join("g.csv"), traj_text().as_bytes());
    for (rtol, atol) in [(-1.0, 0.0), (f64::NAN, 0.0), (0.0, f64::INFINITY)] {
        let e = compare_paths(&g, &g, &CompareOptions { rtol, atol, columns: None }).unwrap_err();
        assert!(matches!(e, Error::Argument(_)), "{e}");
    }
    // a tolerance beyond the range of a 64-bit float is named as such, not as inf (exit 2)
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(["compare", "--rtol", "1e400"])
        .args([&g, &g])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).lines().next(),
        Some(
            "error: invalid value '1e400' for '--rtol <RTOL>': 1e400 is a number beyond the \
             range of a 64-bit float"
        )
    );
}

#[test]
fn the_command_returns_differ_as_failed_work() {
    let d = tempfile::tempdir().unwrap();
    let text = traj_text();
    let g = write(&d.path().join("g.csv"), text.as_bytes());
    let n = write(&d.path().join("n.csv"), edit(&text, 7, "ke", |_| "1".into()).as_bytes());
    let cfg = |new: &Path| CompareConfig {
        golden: g.clone(),
        new: new.to_path_buf(),
        rtol: 1e-9,
        atol: 1e-12,
        columns: None,
        verbosity: Verbosity::Quiet,
    };
    assert!(rpl::commands::compare::run(&cfg(&g)).is_ok());
    let e = rpl::commands::compare::run(&cfg(&n)).unwrap_err();
    assert_eq!(e.status(), Some("differ"));
    assert_eq!(e.exit_code(), 1);
}

#[test]
fn the_binary_exits_0_1_2() {
    let bin = env!("CARGO_BIN_EXE_rpl");
    let d = tempfile::tempdir().unwrap();
    let text = traj_text();
    let g = write(&d.path().join("g.csv"), text.as_bytes());
    let n = write(&d.path().join("n.csv"), edit(&text, 7, "ke", |_| "1".into()).as_bytes());
    let short =
        write(&d.path().join("s.csv"), trajectory_bytes(&trajectory(3)).unwrap().as_slice());
    let run = |args: &[&Path], extra: &[&str]| {
        Command::new(bin).arg("compare").args(args).args(extra).output().unwrap()
    };
    let ok = run(&[&g, &g], &[]);
    assert_eq!(ok.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&ok.stdout).contains("all within"));
    let differ = run(&[&g, &n], &[]);
    assert_eq!(differ.status.code(), Some(1));
    let out = String::from_utf8_lossy(&differ.stdout);
    assert!(out.contains("column") && out.contains("ke") && out.contains("t=1.79"), "{out}");
    let err = String::from_utf8_lossy(&differ.stderr);
    assert!(err.contains("differ") && err.contains("column ke"), "{err}");
    assert_eq!(run(&[&g, &n], &["--columns", "energy,power"]).status.code(), Some(0));
    let bad = run(&[&g, &short], &[]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(!String::from_utf8_lossy(&bad.stderr).contains("panicked"));
}

// Trajectory-like and index-aligned files are read in lockstep, record by record: what that
// could break is the end of a file (counts, the last row), a ragged row, and which of two errors
// is reported.

#[test]
fn a_longer_golden_or_a_longer_new_is_reported_with_both_full_counts() {
    let d = tempfile::tempdir().unwrap();
    let long = write(&d.path().join("long.csv"), traj_text().as_bytes());
    let short =
        write(&d.path().join("short.csv"), trajectory_bytes(&trajectory(37)).unwrap().as_slice());
    for (g, n, n_rows, g_rows) in [(&long, &short, 37, 101), (&short, &long, 101, 37)] {
        let e = compare_paths(g, n, &opts()).unwrap_err();
        assert!(e.is_bad_input(), "{e}");
        assert_eq!(
            e.to_string(),
            format!("{}: has {n_rows} data rows, GOLDEN {} has {g_rows}", n.display(), g.display())
        );
    }
    // an index-aligned file (no `t`, no `planner`) too, one data row against none
    let one = write(&d.path().join("one.csv"), b"a,b\n1,2\n");
    let none = write(&d.path().join("none.csv"), b"a,b\n");
    let e = compare_paths(&none, &one, &opts()).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("{}: has 1 data rows, GOLDEN {} has 0", one.display(), none.display())
    );
    let e = compare_paths(&one, &none, &opts()).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("{}: has 0 data rows, GOLDEN {} has 1", none.display(), one.display())
    );
}

#[test]
fn a_short_row_in_either_file_is_reported_with_its_line() {
    let d = tempfile::tempdir().unwrap();
    let text = traj_text();
    let g = write(&d.path().join("g.csv"), text.as_bytes());
    // line 31 (data row 30) loses its last field
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let cut = lines[30].rfind(',').unwrap();
    lines[30].truncate(cut);
    let ragged = write(&d.path().join("ragged.csv"), (lines.join("\n") + "\n").as_bytes());
    let fields = lines[0].split(',').count();
    let message = |p: &Path| {
        format!("{}: line 31: {} fields, but the header has {fields}", p.display(), fields - 1)
    };
    for (a, b) in [(&g, &ragged), (&ragged, &g)] {
        let e = compare_paths(a, b, &opts()).unwrap_err();
        assert!(e.is_bad_input(), "{e}");
        assert_eq!(e.to_string(), message(&ragged));
    }
    // GOLDEN's error is reported before NEW's, wherever each is: NEW's at line 3, GOLDEN's at 31
    let mut early: Vec<String> = text.lines().map(String::from).collect();
    early[2].push_str(",9");
    let early = write(&d.path().join("early.csv"), (early.join("\n") + "\n").as_bytes());
    let e = compare_paths(&ragged, &early, &opts()).unwrap_err();
    assert_eq!(e.to_string(), message(&ragged));
    let e = compare_paths(&early, &ragged, &opts()).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("{}: line 3: {} fields, but the header has {fields}", early.display(), fields + 1)
    );
    // and an unreadable file's error comes before a row count that differs
    let short = trajectory_bytes(&trajectory(20)).unwrap();
    let short = write(&d.path().join("short.csv"), &short);
    let e = compare_paths(&short, &ragged, &opts()).unwrap_err();
    assert_eq!(e.to_string(), message(&ragged));
    // and before a column missing in NEW
    let renamed = write(&d.path().join("renamed.csv"), text.replacen(",ke,", ",kE,", 1).as_bytes());
    let e = compare_paths(&ragged, &renamed, &opts()).unwrap_err();
    assert_eq!(e.to_string(), message(&ragged));
    let e = compare_paths(&renamed, &ragged, &opts()).unwrap_err();
    assert_eq!(e.to_string(), message(&ragged));
    // a NEW that does not exist: GOLDEN's error first
    let e = compare_paths(&ragged, &d.path().join("nope.csv"), &opts()).unwrap_err();
    assert_eq!(e.to_string(), message(&ragged));
}

#[test]
fn a_difference_in_the_very_last_row_is_found_and_labelled() {
    let d = tempfile::tempdir().unwrap();
    let text = traj_text();
    let g = write(&d.path().join("g.csv"), text.as_bytes());
    let last = text.lines().count() - 1; // data row 100, t = 30
    let changed = edit(&text, last, "ke", |_| "7".into());
    let n = write(&d.path().join("n.csv"), changed.as_bytes());
    let c = compare_paths(&g, &n, &opts()).unwrap();
    assert_eq!(c.files[0].rows, 101);
    let diff = c.diff(None, "ke").unwrap();
    assert_eq!((diff.count, diff.first.row.as_str()), (1, "t=30"));
    assert_eq!(diff.first, diff.worst);
    assert_eq!(diff.first.new, "7");
    assert_eq!(c.differing_values(), 1);
    // as the last row of an index-aligned file
    let g = write(&d.path().join("gi.csv"), b"a,b\n1,2\n3,4\n5,6\n");
    let n = write(&d.path().join("ni.csv"), b"a,b\n1,2\n3,4\n5,6.5\n");
    let c = compare_paths(&g, &n, &opts()).unwrap();
    assert_eq!(c.files[0].alignment, Alignment::Index);
    let diff = c.diff(None, "b").unwrap();
    assert_eq!((diff.count, diff.first.row.as_str(), diff.max_abs), (1, "row 3", 0.5));
    assert_eq!(
        c.failure_message().unwrap(),
        format!(
            "1 values in 1 columns differ beyond rtol=1e-9, atol=1e-12: first {}: column b, \
             row 3: golden 6, new 6.5",
            n.display()
        )
    );
}

#[test]
fn the_worst_and_first_mismatches_of_a_streamed_column() {
    let d = tempfile::tempdir().unwrap();
    let g = write(&d.path().join("g.csv"), b"t,x\n0,1\n1,1\n2,1\n3,1\n");
    let n = write(&d.path().join("n.csv"), b"t,x\n0,1.5\n1,word\n2,4\n3,1\n");
    let c = compare_paths(&g, &n, &opts()).unwrap();
    let diff = c.diff(None, "x").unwrap();
    assert_eq!(diff.count, 3);
    assert_eq!((diff.first.row.as_str(), diff.first.new.as_str()), ("t=0", "1.5"));
    // text ranks first
    assert_eq!((diff.worst.row.as_str(), diff.worst.new.as_str()), ("t=1", "word"));
    assert_eq!((diff.max_abs, diff.max_rel), (3.0, 3.0));
    assert_eq!(c.files[0].values(), 8);
}

#[test]
fn empty_data_sections_compare_as_zero_values() {
    let d = tempfile::tempdir().unwrap();
    let header = traj_text().lines().next().unwrap().to_string() + "\n";
    let g = write(&d.path().join("g/trajectory.csv"), header.as_bytes());
    let n = write(&d.path().join("n/trajectory.csv"), header.as_bytes());
    let c = compare_paths(&g, &n, &opts()).unwrap();
    assert!(c.passed());
    assert_eq!((c.files[0].rows, c.files[0].values()), (0, 0));
    assert_eq!(c.report(), "1 file(s), 0 values compared: all within rtol=1e-9, atol=1e-12\n");
    // a missing column is still found from the header alone
    let n =
        write(&d.path().join("m/trajectory.csv"), header.replacen(",ke,", ",kE,", 1).as_bytes());
    let e = compare_paths(&g, &n, &opts()).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("ke is a column of GOLDEN {} but missing in NEW {}", g.display(), n.display())
    );
}

/// A GOLDEN that can be read only once (a pipe: `rpl compare <(git show main:summary.csv) …`)
/// compares as its file does, summary-like (its rows matched by key) and trajectory-like.
#[test]
fn a_golden_read_from_a_pipe_compares_as_its_file() {
    use std::io::Write as _;
    use std::process::Stdio;
    let bin = env!("CARGO_BIN_EXE_rpl");
    let d = tempfile::tempdir().unwrap();
    let summary = summary_text();
    let trajectory = traj_text();
    // a summary longer than a reader's buffer, so a second open would start mid-file
    let mut long = String::from("planner,a,b\n");
    for i in 0..2000 {
        long.push_str(&format!("p{i},{i}.1,{i}.2\n"));
    }
    for (name, text, changed) in [
        ("summary.csv", &summary, edit(&summary, 1, "ke_integral", |_| "9".into())),
        ("long.csv", &long, long.replace("p1999,1999.1", "p1999,1999.5")),
        ("trajectory.csv", &trajectory, edit(&trajectory, 7, "ke", |_| "1".into())),
    ] {
        let same = write(&d.path().join(format!("same-{name}")), text.as_bytes());
        let other = write(&d.path().join(format!("other-{name}")), changed.as_bytes());
        for (new, code) in [(&same, 0), (&other, 1)] {
            let mut child = Command::new(bin)
                .args(["compare", "/dev/stdin"])
                .arg(new)
                .stdin(Stdio::piped())
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            child.stdin.take().unwrap().write_all(text.as_bytes()).unwrap();
            let out = child.wait_with_output().unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(code), "{name} against {}: {err}", new.display());
        }
    }
}
