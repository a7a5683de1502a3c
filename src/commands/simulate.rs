//! `rpl simulate SCENARIO.toml --trajectory FILE [--out DIR] [--set KEY=VALUE]…`: re-simulate a
//! written plan with the full free-floating dynamics driven by its torques, write
//! `DIR/simulation.csv` and `DIR/verification.csv` (DIR defaults to the trajectory's folder), and
//! fail (exit 1, `verification_failed`) when a figure is outside its tolerance, naming each.

use std::path::{Path, PathBuf};

use crate::config::{SimulateConfig, Verbosity};
use crate::error::Result;
use crate::output::{csv_io, simulation};
use crate::scenario::{self, AnyScenario};
use crate::simulate::{self, SimulationSettings};
use crate::trajectory::Trajectory;

pub fn run(config: &SimulateConfig) -> Result<()> {
    let scenario = scenario::load_any(&config.scenario, &config.overrides)?;
    let plan = csv_io::read_trajectory(&config.trajectory)?;
    let dir = config.out.clone().unwrap_or_else(|| match config.trajectory.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    });
    super::check_outputs(&simulation::paths(&dir))?;
    verify(&scenario, &plan, &dir, config.verbosity)
}

/// Simulates `plan` (planar or spatial, as the scenario's robot), writes `dir/simulation.csv` and
/// `dir/verification.csv`, prints the checks (unless quiet) and fails when one does not pass.
/// `rpl plan --verify` calls this on each plan.
pub fn verify(
    scenario: &AnyScenario,
    plan: &Trajectory,
    dir: &Path,
    verbosity: Verbosity,
) -> Result<()> {
    let start = std::time::Instant::now();
    let report = simulate::simulate_any(scenario, plan, &SimulationSettings::default())?;
    let seconds = start.elapsed().as_secs_f64();
    simulation::write_simulation(dir, &report)?;
    if verbosity != Verbosity::Quiet {
        let st = report.simulation.stats;
        say!(
            "simulate {}: {} samples in {seconds:.3} s ({} steps, {} rejected, {} evaluations)",
            match scenario {
                AnyScenario::Planar(s) => &s.name,
                AnyScenario::Spatial(s) => &s.name,
            },
            plan.samples.len(),
            st.accepted,
            st.rejected,
            st.evaluations
        );
        for c in &report.checks {
            say!("  {} {c}", if c.passed { "ok  " } else { "FAIL" });
        }
        say!("  {}: {}", if report.passed { "passed" } else { "failed" }, dir.display());
    }
    report.to_result()
}
