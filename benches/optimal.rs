//! Median wall time of the optimal planner on the paper scenario (release build):
//! `cargo bench --bench optimal` (RPL_BENCH_REPEATS=n sets the repeats, default 7).
//!
//! Per mesh (7/13/27/30/53 intervals × 3 LGR points = 21, 39, 81, 90, 159 collocation points)
//! it prints the median of `optimal::solve` and the median of each of its parts: the initial
//! guess, the SQP (split into linearization with the exact Hessian, clarabel QPs, and the line
//! search with its restorations) and the output (re-integration + sampling of the written plan
//! at 3001 samples, mostly prepared beside the SQP's last linearization, so `sqp` + `output` can
//! exceed `solve_ms`), then the growth of the SQP's parts (lin + qp + search) per collocation
//! point and iteration, and the whole planner at default settings.
#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use rpl::plan::optimal::sqp::Phase;
use rpl::plan::optimal::{self, Optimal};
use rpl::plan::{PlanOptions, Planner};
use rpl::reactionless::Problem;

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    // as the rpl binary does at start-up
    rpl::runtime::keep_freed_memory();
    let repeats: usize =
        std::env::var("RPL_BENCH_REPEATS").ok().and_then(|v| v.parse().ok()).unwrap_or(7).max(1);
    let sc = common::paper();
    let problem = Problem::new(&sc);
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
    let mut per_point = Vec::new();
    // about 20, 40, 80 and 160 collocation points (to see how the cost scales), and the default
    // 30 intervals
    for intervals in [7, 13, 27, 30, 53] {
        let mut cols: Vec<Vec<f64>> = vec![Vec::new(); 7];
        let mut last = None;
        for _ in 0..repeats {
            let t = Instant::now();
            let sol = optimal::solve(&problem, intervals, sc.optimal.degree, |_| {});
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
        let points = intervals * sc.optimal.degree;
        // the SQP's own parts (the written plan it prepares beside its last linearization is in
        // `output`)
        let us = (m[3] + m[4] + m[5]) * 1e3 / (points as f64 * it.max(1) as f64);
        per_point.push((points, us));
        println!(
            "{intervals:>9} {points:>6} {:>9.1} {:>7.1} {:>8.1} {:>7.1} {:>7.1} {:>7.1} {:>8.1} {it:>5} {j:>13.8} {us:>11.1}",
            m[0], m[1], m[2], m[3], m[4], m[5], m[6]
        );
    }
    if let (Some(a), Some(b)) = (per_point.first(), per_point.last()) {
        println!(
            "SQP time per point and iteration grows {:.2}x from {} to {} points (1.0 = linear in the points)",
            b.1 / a.1,
            a.0,
            b.0
        );
    }
    let options = PlanOptions::default();
    let mut times = Vec::new();
    for _ in 0..repeats {
        let t = Instant::now();
        let _ = Optimal.plan(&problem, &options);
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    println!(
        "planner (default settings, {} intervals): median {:.1} ms",
        sc.optimal.intervals,
        median(times)
    );
}
