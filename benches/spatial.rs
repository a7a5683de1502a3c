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

use rpl::model::RobotModel;
use rpl::reactionless::Problem;

mod support;

fn main() {
    // as the rpl binary does at start-up
    rpl::runtime::keep_freed_memory();
    let repeats: usize =
        std::env::var("RPL_BENCH_REPEATS").ok().and_then(|s| s.parse().ok()).unwrap_or(5).max(1);
    let scenario = support::scenario("spatial_dual_arm.toml");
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
            let times = support::planner_times(&problem, name, repeats);
            if times.is_empty() {
                continue;
            }
            let (lo, hi) = (times.iter().copied().fold(f64::INFINITY, f64::min), {
                times.iter().copied().fold(0.0, f64::max)
            });
            println!("{name:<8} {:>12.1} {lo:>12.1} {hi:>12.1}", support::median(times));
        }
    }

    if wanted("mesh") {
        support::print_mesh_header();
        let degree = scenario.optimal.degree;
        let mut per_point = Vec::new();
        let meshes: Vec<usize> = std::env::var("RPL_BENCH_INTERVALS")
            .ok()
            .map(|v| v.split(',').filter_map(|s| s.trim().parse().ok()).collect())
            .unwrap_or_else(|| vec![15, 30, 60]);
        for intervals in meshes {
            per_point.push(support::mesh_row(&problem, intervals, degree, repeats));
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
