//! `rpl compare GOLDEN NEW [--rtol R] [--atol A] [--columns C,…]` (docs/scripting.md): the rules
//! are those of [`crate::output::compare`]. Prints a table of the differing columns on stdout,
//! and returns `Failed { status: "differ" }` (exit 1) when any value differs; bad input exits 2.

use crate::config::{CompareConfig, Verbosity};
use crate::error::{Error, Result};
use crate::output::compare::{CompareOptions, compare_paths};

/// Runs the comparison and prints its report (the pass note is silenced by `--quiet`; the table
/// of differences is always printed).
pub fn run(config: &CompareConfig) -> Result<()> {
    let opts =
        CompareOptions { rtol: config.rtol, atol: config.atol, columns: config.columns.clone() };
    let cmp = compare_paths(&config.golden, &config.new, &opts)?;
    match cmp.failure_message() {
        None => {
            if config.verbosity != Verbosity::Quiet {
                crate::commands::print_out(format_args!("{}", cmp.report()));
            }
            Ok(())
        }
        Some(message) => {
            crate::commands::print_out(format_args!("{}", cmp.report()));
            Err(Error::Failed { status: "differ".into(), message })
        }
    }
}
