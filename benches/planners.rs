//! Planner timings on the paper scenario (3001 samples), release build:
//! `cargo bench --bench planners`. Prints the median and spread of repeated runs; the machine is
//! shared and noisy, so compare medians and ratios, not single runs.

use rpl::reactionless::Problem;

mod support;

fn main() {
    // as the rpl binary does at start-up
    rpl::runtime::keep_freed_memory();
    let repeats: usize =
        std::env::var("RPL_BENCH_REPEATS").ok().and_then(|s| s.parse().ok()).unwrap_or(21);
    let scenario = support::scenario("paper.toml");
    let filter: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    println!("paper scenario, {} samples, {repeats} runs each", scenario.plan.samples);
    println!("{:<8} {:>12} {:>12} {:>12}", "planner", "median_ms", "min_ms", "max_ms");
    for name in ["nominal", "local", "optimal"] {
        if !filter.is_empty() && !filter.iter().any(|f| name.contains(f.as_str())) {
            continue;
        }
        let problem = Problem::new(&scenario);
        let mut times = support::planner_times(&problem, name, repeats);
        if times.is_empty() {
            continue;
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{:<8} {:>12.2} {:>12.2} {:>12.2}",
            name,
            times[times.len() / 2],
            times[0],
            times[times.len() - 1]
        );
    }
}
