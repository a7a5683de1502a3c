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
mod support;

use std::time::Instant;

use rpl::plan::optimal::Optimal;
use rpl::plan::{PlanOptions, Planner};
use rpl::reactionless::Problem;

fn main() {
    // as the rpl binary does at start-up
    rpl::runtime::keep_freed_memory();
    let repeats: usize =
        std::env::var("RPL_BENCH_REPEATS").ok().and_then(|v| v.parse().ok()).unwrap_or(7).max(1);
    let sc = common::paper();
    let problem = Problem::new(&sc);
    support::print_mesh_header();
    let mut per_point = Vec::new();
    // about 20, 40, 80 and 160 collocation points (to see how the cost scales), and the default
    // 30 intervals
    for intervals in [7, 13, 27, 30, 53] {
        let (points, us, _) = support::mesh_row(&problem, intervals, sc.optimal.degree, repeats);
        per_point.push((points, us));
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
        support::median(times)
    );
}
