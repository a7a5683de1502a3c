//! `rpl plot DIR [--format svg|png]` (docs/outputs.md): draws the figures of every plan found under
//! DIR next to its CSVs (see [`crate::output::plot`] for the list). Lists the files written on
//! stdout (silenced by `--quiet`) and notes skipped figures on stderr. DIR without any
//! `trajectory.csv` is bad input (exit 2).

use crate::config::{PlotConfig, Verbosity};
use crate::error::Result;
use crate::output::plot::plot_dir;

/// Runs `rpl plot`.
pub fn run(config: &PlotConfig) -> Result<()> {
    let report = plot_dir(&config.dir, config.format)?;
    for note in &report.notes {
        note!("note: {note}");
    }
    if config.verbosity != Verbosity::Quiet {
        for p in &report.written {
            say!("wrote {}", p.display());
        }
    }
    Ok(())
}
