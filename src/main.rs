//! The `rpl` binary: parse arguments, run the library command, map errors to exit codes
//! (0 success, 1 failed work, 2 bad input; docs/outputs.md#exit-codes).

mod cli;

use std::process::ExitCode;

use clap::Parser;
use cli::{Cli, Config};

fn run(config: Config) -> rpl::Result<()> {
    match config {
        Config::Plan(c) => rpl::commands::plan::run(&c),
        Config::Simulate(c) => rpl::commands::simulate::run(&c),
        Config::Compare(c) => rpl::commands::compare::run(&c),
        Config::Sweep(c) => rpl::commands::sweep::run(&c),
        Config::Merge(c) => rpl::commands::sweep::merge(&c),
        Config::Plot(c) => rpl::commands::plot::run(&c),
        Config::Completions(shell) => {
            let mut script = Vec::new();
            cli::completions(shell, &mut script);
            rpl::commands::print_out(format_args!("{}", String::from_utf8_lossy(&script)));
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    rpl::runtime::keep_freed_memory();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // clap prints help/version to stdout (exit 0) and usage errors to stderr (exit 2).
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result = cli.command.into_config().and_then(run);
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let e = anyhow::Error::from(e);
            rpl::commands::print_err(format_args!("error: {e}\n"));
            let code = e.downcast_ref::<rpl::Error>().map_or(1, rpl::Error::exit_code);
            ExitCode::from(code as u8)
        }
    }
}
