//! What the benches share: a shipped scenario, the median, a planner's repeated wall times, and one row of the
//! optimal planner's timings on a mesh, split into its parts.
#![allow(dead_code)]

use std::time::Instant;

use rpl::plan::optimal::{self, sqp::Phase};
use rpl::plan::{PlanOptions, by_name};
use rpl::reactionless::Problem;

/// `scenarios/NAME`, loaded; exits 2 with the loader's message when it cannot be.
pub fn scenario(name: &str) -> rpl::scenario::Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name);
    match rpl::scenario::load(&path, &[]) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("cannot load {}: {e}", path.display());
            std::process::exit(2);
        }
    }
}

/// The median (the upper one of an even count); NaN for no values.
pub fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The wall times (ms) of `repeats` plans by the planner `name` at default options; stops at
/// the first error, which it reports on stderr.
pub fn planner_times(problem: &Problem, name: &str, repeats: usize) -> Vec<f64> {
    let Some(planner) = by_name(name) else { return Vec::new() };
    let mut times = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let start = Instant::now();
        if let Err(e) = planner.plan(problem, &PlanOptions::default()) {
            eprintln!("{name}: {e}");
            break;
        }
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    times
}

/// The header of the rows [`mesh_row`] prints.
pub fn print_mesh_header() {
    println!(
        "{:>9} {:>6} {:>9} {:>7} {:>8} {:>7} {:>7} {:>7} {:>8} {:>5} {:>13} {:>11}",
        "intervals",
        "points",
        "solve_ms",
        "guess",
        "sqp",
        "lin",
        "qp",
        "search",
        "output",
        "iters",
        "objective",
        "sqp_us/pt/it"
    );
}

/// `optimal::solve` on `intervals` × `degree` collocation points, `repeats` times: prints the
/// row of medians (ms: the solve, the initial guess, the SQP with its linearization, QP and line
/// search, the written plan) and returns (points, the SQP's own parts in µs per point and
/// iteration, the solve's median ms). The written plan, prepared beside the SQP's last
/// linearization, is in `output`, not in the per-point figure.
pub fn mesh_row(
    problem: &Problem,
    intervals: usize,
    degree: usize,
    repeats: usize,
) -> (usize, f64, f64) {
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); 7];
    let mut last = None;
    for _ in 0..repeats {
        let t = Instant::now();
        let sol = optimal::solve(problem, intervals, degree, |_| {});
        cols[0].push(t.elapsed().as_secs_f64() * 1e3);
        if let Ok(s) = &sol {
            let t = s.timings;
            for (c, v) in cols[1..].iter_mut().zip([
                t.guess,
                t.sqp,
                t.sqp_detail.seconds(Phase::Linearize),
                t.sqp_detail.seconds(Phase::Qp),
                t.sqp_detail.seconds(Phase::Search),
                t.output,
            ]) {
                c.push(v * 1e3);
            }
        }
        last = sol.ok();
    }
    let (j, it) = last.map_or((f64::NAN, 0), |s| (s.objective, s.iterations));
    let m: Vec<f64> = cols.into_iter().map(median).collect();
    let points = intervals * degree;
    let us = (m[3] + m[4] + m[5]) * 1e3 / (points as f64 * it.max(1) as f64);
    println!(
        "{intervals:>9} {points:>6} {:>9.1} {:>7.1} {:>8.1} {:>7.1} {:>7.1} {:>7.1} {:>8.1} \
         {it:>5} {j:>13.8} {us:>11.1}",
        m[0], m[1], m[2], m[3], m[4], m[5], m[6]
    );
    (points, us, m[0])
}
