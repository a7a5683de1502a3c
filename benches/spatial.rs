//! Planner timings on the 14-DOF spatial dual-arm scenario (`scenarios/spatial_dual_arm.toml`,
//! 3001 samples), release build: `cargo bench --bench spatial` (RPL_BENCH_REPEATS=n sets the
//! repeats, default 5; arguments filter the sections: `planners`, `mesh`).
//!
//! * `planners`: each planner's `plan()` end to end (median, minimum and maximum in ms);
//! * `mesh`: `optimal::solve` at degree 3 on 15, 30 (the default) and 60 intervals (45, 90 and
//!   180 collocation points), split into its parts as `--bench optimal` splits them (ms): the
//!   initial guess, the SQP (linearization with the exact Hessian, QPs, line search with its
//!   restorations) and the written plan, then the growth of the SQP's parts per collocation
//!   point and iteration (1.0 = linear in the mesh). RPL_BENCH_INTERVALS=30,60 sets the meshes.
//!
//! The machine is shared and noisy: compare medians and ratios, not single runs.

use std::path::Path;
use std::time::Instant;

use rpl::model::RobotModel;
use rpl::plan::optimal::{self, sqp::Phase};
use rpl::plan::{PlanOptions, by_name};
use rpl::reactionless::Problem;

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    // as the rpl binary does at start-up
    rpl::runtime::keep_freed_memory();
    let repeats: usize =
        std::env::var("RPL_BENCH_REPEATS").ok().and_then(|s| s.parse().ok()).unwrap_or(5).max(1);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/spatial_dual_arm.toml");
    let scenario = match rpl::scenario::load(&path, &[]) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("cannot load {}: {e}", path.display());
            std::process::exit(2);
        }
    };
    let filter: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    let wanted = |name: &str| filter.is_empty() || filter.iter().any(|f| name.contains(f.as_str()));
    let problem = Problem::new(&scenario);

    if wanted("planners") {
        println!(
            "spatial_dual_arm, {} joints, {} samples, {repeats} runs each",
            scenario.robot.n_joints(),
            scenario.plan.samples
        );
        println!("{:<8} {:>12} {:>12} {:>12}", "planner", "median_ms", "min_ms", "max_ms");
        for name in ["nominal", "local", "optimal"] {
            let Some(planner) = by_name(name) else { continue };
            let mut times = Vec::with_capacity(repeats);
            for _ in 0..repeats {
                let start = Instant::now();
                if let Err(e) = planner.plan(&problem, &PlanOptions::default()) {
                    eprintln!("{name}: {e}");
                    break;
                }
                times.push(start.elapsed().as_secs_f64() * 1e3);
            }
            if times.is_empty() {
                continue;
            }
            let (lo, hi) = (times.iter().copied().fold(f64::INFINITY, f64::min), {
                times.iter().copied().fold(0.0, f64::max)
            });
            println!("{name:<8} {:>12.1} {lo:>12.1} {hi:>12.1}", median(times));
        }
    }

    if wanted("mesh") {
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
        let degree = scenario.optimal.degree;
        let mut per_point = Vec::new();
        let meshes: Vec<usize> = std::env::var("RPL_BENCH_INTERVALS")
            .ok()
            .map(|v| v.split(',').filter_map(|s| s.trim().parse().ok()).collect())
            .unwrap_or_else(|| vec![15, 30, 60]);
        for intervals in meshes {
            let mut cols: Vec<Vec<f64>> = vec![Vec::new(); 7];
            let mut last = None;
            for _ in 0..repeats {
                let t = Instant::now();
                let sol = optimal::solve(&problem, intervals, degree, |_| {});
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
            per_point.push((points, us, m[0]));
            println!(
                "{intervals:>9} {points:>6} {:>9.1} {:>7.1} {:>8.1} {:>7.1} {:>7.1} {:>7.1} \
                 {:>8.1} {it:>5} {j:>13.8} {us:>11.1}",
                m[0], m[1], m[2], m[3], m[4], m[5], m[6]
            );
        }
        if let (Some(a), Some(b)) = (per_point.first(), per_point.last()) {
            println!(
                "from {} to {} points: SQP time per point and iteration {:.2}x, solve time {:.2}x \
                 (points {:.1}x)",
                a.0,
                b.0,
                b.1 / a.1,
                b.2 / a.2,
                b.0 as f64 / a.0 as f64
            );
        }
    }
}
