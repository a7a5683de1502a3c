//! Median wall time of the optimal planner on the paper scenario (release build):
//! `cargo bench --bench optimal`. Prints, per mesh, the SQP solve alone (`optimal::solve`,
//! which includes the final re-integration at 3001 samples) and the whole planner.
#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use rpl::plan::optimal::{self, Optimal};
use rpl::plan::{PlanOptions, Planner};
use rpl::reactionless::Problem;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    let repeats: usize = std::env::var("REPEATS").ok().and_then(|v| v.parse().ok()).unwrap_or(5);
    let sc = common::paper();
    let problem = Problem::new(&sc);
    println!("{:>9} {:>7} {:>11} {:>14} {:>6}", "intervals", "points", "solve_ms", "objective", "iters");
    for intervals in [7, 10, 13, 20, 27, 40, 53, 80] {
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..repeats {
            let t = Instant::now();
            let sol = optimal::solve(&problem, intervals, sc.optimal.degree, |_| {});
            times.push(t.elapsed().as_secs_f64() * 1e3);
            last = sol.ok();
        }
        let (j, it) = last.map_or((f64::NAN, 0), |s| (s.objective, s.iterations));
        println!("{intervals:>9} {:>7} {:>11.1} {j:>14.8} {it:>6}", intervals * sc.optimal.degree, median(times));
    }
    let options = PlanOptions { verbosity: rpl::config::Verbosity::Quiet };
    let mut times = Vec::new();
    for _ in 0..repeats {
        let t = Instant::now();
        let _ = Optimal.plan(&problem, &options);
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    println!("planner (default settings, {} intervals): median {:.1} ms", sc.optimal.intervals, median(times));
    let mut times = Vec::new();
    for _ in 0..repeats {
        let t = Instant::now();
        let _ = optimal::written_plan(&problem, &optimal::local_spline(&problem, &[0.0, problem.horizon]).unwrap_or_else(|_| std::process::exit(1)));
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    println!("of which the output re-integration + sampling at 3001 samples: median {:.1} ms", median(times));
}
