//! Planner timings on the paper scenario (3001 samples), release build:
//! `cargo bench --bench planners`. Prints the median and spread of repeated runs; the machine is
//! shared and noisy, so compare medians and ratios, not single runs.

use std::path::Path;
use std::time::Instant;

use rpl::plan::{PlanOptions, by_name};
use rpl::reactionless::Problem;

fn main() {
    // as the rpl binary does at start-up
    rpl::runtime::keep_freed_memory();
    let repeats: usize =
        std::env::var("RPL_BENCH_REPEATS").ok().and_then(|s| s.parse().ok()).unwrap_or(21);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
    let scenario = match rpl::scenario::load(&path, &[]) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("cannot load {}: {e}", path.display());
            std::process::exit(2);
        }
    };
    let filter: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    println!("paper scenario, {} samples, {repeats} runs each", scenario.plan.samples);
    println!("{:<8} {:>12} {:>12} {:>12}", "planner", "median_ms", "min_ms", "max_ms");
    for name in ["nominal", "local", "optimal"] {
        if !filter.is_empty() && !filter.iter().any(|f| name.contains(f.as_str())) {
            continue;
        }
        let Some(planner) = by_name(name) else { continue };
        let problem = Problem::new(&scenario);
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
