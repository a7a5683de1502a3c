//! Golden regression of the paper scenario: regenerate every planner's plan and compare it with
//! `tests/golden/` through the library's `rpl compare`. Refresh deliberately with
//! `scripts/refresh_golden.sh` (docs/scripting.md).
//!
//! Tolerances (measured, docs/scripting.md): nominal and local are closed-form laws integrated
//! by a fixed-step RK4, reproducible to round-off, so they are held to the default
//! rtol 1e-9 / atol 1e-12. The optimal plan is an iterate of an SQP stopped at a KKT residual of
//! 1e-8: across machines (other libm, other floating-point summation order in the QP solver) it
//! may land elsewhere inside that tolerance, so its rows are held to rtol 1e-6 / atol 1e-9.
mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use rpl::output::compare::{CompareOptions, compare_paths};
use tempfile::TempDir;

const CLOSED_FORM: (f64, f64) = (1e-9, 1e-12);
const ITERATIVE: (f64, f64) = (1e-6, 1e-9);

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn plan(out: &Path, sets: &[&str]) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rpl"));
    cmd.arg("plan").arg(root().join("scenarios/paper.toml")).arg("--quiet").arg("--out").arg(out);
    for s in sets {
        cmd.arg("--set").arg(s);
    }
    let st = cmd.status().unwrap();
    assert_eq!(st.code(), Some(0));
}

fn assert_matches(
    golden: &Path,
    new: &Path,
    (rtol, atol): (f64, f64),
    columns: Option<Vec<String>>,
) {
    let opts = CompareOptions { rtol, atol, columns };
    let cmp =
        compare_paths(golden, new, &opts).unwrap_or_else(|e| panic!("{}: {e}", golden.display()));
    assert!(cmp.passed(), "{} differs from its golden file:\n{}", new.display(), cmp.report());
}

#[test]
fn paper_plans_match_the_golden_files() {
    let tmp = TempDir::new().unwrap();
    for (golden, sets) in [("paper", vec![]), ("paper_301", vec!["plan.samples=301"])] {
        let new = tmp.path().join(golden);
        plan(&new, &sets);
        let g = root().join("tests/golden").join(golden);
        for p in ["nominal", "local"] {
            assert_matches(&g.join(p), &new.join(p), CLOSED_FORM, None);
        }
        assert_matches(&g.join("optimal"), &new.join("optimal"), ITERATIVE, None);
        // the combined summary: every row at the iterative tolerance, and the closed-form
        // planners' rows are also checked above at theirs
        assert_matches(&g.join("summary.csv"), &new.join("summary.csv"), ITERATIVE, None);
    }
}

#[test]
fn golden_files_hold_the_reference_figures() {
    // the golden summary is itself checked against the contract, so a refresh cannot silently
    // move it away from the paper's figures
    let t =
        rpl::output::csv_io::read_summary(&root().join("tests/golden/paper/summary.csv")).unwrap();
    let want = [
        ("nominal", 2.775835, 0.933035),
        ("local", 2.986320, 1.108908),
        ("optimal", 2.248168, 0.559015),
    ];
    assert_eq!(t.len(), 3);
    for (row, (planner, ke, energy)) in t.iter().zip(want) {
        assert_eq!(row.planner, planner);
        assert!(common::rel(row.ke_integral.unwrap(), ke) < 2e-3, "{planner} ke_integral");
        assert!(
            common::rel(row.actuator_energy.unwrap(), energy) < 1e-2,
            "{planner} actuator_energy"
        );
    }
}

fn compare(golden: &Path, new: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rpl"))
        .arg("compare")
        .arg(golden)
        .arg(new)
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn compare_on_the_golden_summary_exits_0_1_2() {
    let golden = root().join("tests/golden/paper/summary.csv");
    let text = std::fs::read_to_string(&golden).unwrap();
    let tmp = TempDir::new().unwrap();

    // against itself: 0
    assert_eq!(compare(&golden, &golden, &[]).status.code(), Some(0));

    // one energy value changed by 1e-6 relative, tolerance 1e-9: 1, naming the column and row
    let table = rpl::output::csv_io::read_table(&golden).unwrap();
    let col = table.headers.iter().position(|h| h == "actuator_energy").unwrap();
    let old = &table.rows[1][col];
    let changed_value = old.parse::<f64>().unwrap() * (1.0 + 1e-6);
    let mut rows = table.rows.clone();
    rows[1][col] = rpl::output::csv_io::format_f64(changed_value);
    let changed = tmp.path().join("changed.csv");
    std::fs::write(&changed, rpl::output::csv_io::table_bytes(&table.headers, &rows).unwrap())
        .unwrap();
    let out = compare(&golden, &changed, &["--rtol", "1e-9"]);
    assert_eq!(out.status.code(), Some(1));
    let said =
        format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(said.contains("actuator_energy") && said.contains("local"), "{said}");

    // a column missing: 2
    let mut lines: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    for l in &mut lines {
        l.remove(col);
    }
    let missing = tmp.path().join("missing.csv");
    std::fs::write(
        &missing,
        lines.iter().map(|l| l.join(",")).collect::<Vec<_>>().join("\n") + "\n",
    )
    .unwrap();
    assert_eq!(compare(&golden, &missing, &[]).status.code(), Some(2));
}
