//! The command line (clap derive), turned into the library's plain config structs.
//! No clap type leaves this file.

use std::path::PathBuf;

use clap::{CommandFactory, Parser, Subcommand, ValueEnum};
use clap_complete::Shell;
use rpl::config::{
    CompareConfig, MergeConfig, PlanConfig, PlannerChoice, PlotConfig, PlotFormat, SimulateConfig,
    SweepConfig, VarySpec, Verbosity,
};
use rpl::scenario::Override;
use rpl::sweep::Shard;

#[derive(Parser, Debug)]
#[command(
    name = "rpl",
    version,
    about = "Reactionless, energy-optimal path planning for free-floating multi-arm space robots"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum FormatArg {
    Svg,
    Png,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Plan reactionless capture trajectories and write trajectory.csv and summary.csv
    Plan {
        /// scenario file (TOML)
        scenario: PathBuf,
        /// which planner to run
        #[arg(long, value_enum, default_value = "all")]
        planner: PlannerChoice,
        /// output folder (default out/<scenario name>[/<planner>])
        #[arg(long)]
        out: Option<PathBuf>,
        /// override one scenario value before validation, e.g. --set plan.horizon=25
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// re-simulate each written plan with the full free-floating dynamics
        #[arg(long)]
        verify: bool,
        /// no progress and no summary on stdout
        #[arg(long, conflicts_with = "verbose")]
        quiet: bool,
        /// print solver iterations
        #[arg(long)]
        verbose: bool,
        /// write an optimal plan that did not converge, with its status, and exit 0
        #[arg(long)]
        accept_unconverged: bool,
    },
    /// Re-simulate a written plan with the free-floating forward dynamics driven by its torques
    Simulate {
        scenario: PathBuf,
        /// the plan's trajectory.csv
        #[arg(long)]
        trajectory: PathBuf,
        /// output folder (default: the trajectory's folder)
        #[arg(long)]
        out: Option<PathBuf>,
        /// override one scenario value before validation, e.g. --set plan.horizon=25
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// no report on stdout
        #[arg(long, conflicts_with = "verbose")]
        quiet: bool,
        /// accepted as by the other commands; the report is the same
        #[arg(long)]
        verbose: bool,
    },
    /// Compare two summary.csv / trajectory.csv files (or folders) within tolerances
    Compare {
        golden: PathBuf,
        new: PathBuf,
        /// relative tolerance
        #[arg(long, default_value_t = 1e-9, value_parser = float)]
        rtol: f64,
        /// absolute tolerance
        #[arg(long, default_value_t = 1e-12, value_parser = float)]
        atol: f64,
        /// compare only these columns (comma separated)
        #[arg(long, value_delimiter = ',')]
        columns: Option<Vec<String>>,
        /// no note when every value passes (a table of differences is always printed)
        #[arg(long, conflicts_with = "verbose")]
        quiet: bool,
        /// accepted as by the other commands; the report is the same
        #[arg(long)]
        verbose: bool,
    },
    /// Run planners over a grid of scenario values, in parallel, journaling each finished point
    Sweep {
        /// scenario file (TOML)
        #[arg(required_unless_present = "merge")]
        scenario: Option<PathBuf>,
        /// which planner; all: one row per point and planner (nominal, local, optimal)
        #[arg(long, value_enum, required_unless_present = "merge")]
        planner: Option<PlannerChoice>,
        /// KEY=START:STOP:STEP or KEY=V1,V2,… (repeatable; the first is the outermost loop)
        #[arg(long, value_name = "KEY=RANGE", required_unless_present = "merge")]
        vary: Vec<String>,
        /// override one scenario value of every point, e.g. --set plan.samples=301
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// output folder (default out/<scenario name>/sweep, …/sweep/shard-I-of-N for a shard)
        #[arg(long)]
        out: Option<PathBuf>,
        /// parallel jobs (default: all cores)
        #[arg(long)]
        jobs: Option<usize>,
        /// run only the points the output folder's journal (summary.csv.journal) lacks
        #[arg(long)]
        resume: bool,
        /// run shard I of N: the points whose 0-based index i has i mod N = I-1 (I from 1)
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// join the output folders of the shards of one sweep into one summary.csv
        #[arg(
            long,
            value_name = "DIR",
            num_args = 1..,
            conflicts_with_all = ["scenario", "planner", "vary", "set", "jobs", "resume", "shard"]
        )]
        merge: Vec<PathBuf>,
        /// no progress bar, no notes and no report on stdout
        #[arg(long, conflicts_with = "verbose")]
        quiet: bool,
        /// print the planners' iterations of every point
        #[arg(long)]
        verbose: bool,
    },
    /// Draw the paper's figures from the CSVs found under DIR
    Plot {
        dir: PathBuf,
        #[arg(long, value_enum, default_value = "svg")]
        format: FormatArg,
        #[arg(long)]
        quiet: bool,
    },
    /// Print a shell completion script for rpl on stdout
    Completions {
        /// the shell to complete for
        #[arg(value_enum)]
        shell: Shell,
    },
}

/// A float argument; a number beyond the range of a 64-bit float (`1e400`, which f64 parsing
/// turns into inf) is refused as such.
fn float(text: &str) -> Result<f64, String> {
    if rpl::scenario::is_float_beyond_64_bits(text) {
        return Err(format!("{text} is a number beyond the range of a 64-bit float"));
    }
    text.parse::<f64>().map_err(|e| e.to_string())
}

fn verbosity(quiet: bool, verbose: bool) -> Verbosity {
    if quiet {
        Verbosity::Quiet
    } else if verbose {
        Verbosity::Verbose
    } else {
        Verbosity::Normal
    }
}

fn overrides(set: &[String]) -> rpl::Result<Vec<Override>> {
    set.iter().map(|s| Override::parse(s)).collect()
}

/// A parsed command, as the library's plain config.
pub enum Config {
    Plan(PlanConfig),
    Simulate(SimulateConfig),
    Compare(CompareConfig),
    Sweep(SweepConfig),
    Merge(MergeConfig),
    Plot(PlotConfig),
    /// `rpl completions SHELL`: handled by the binary, as it needs the clap command itself
    Completions(Shell),
}

/// Writes the completion script of `rpl` for `shell` to `out`.
pub fn completions(shell: Shell, out: &mut dyn std::io::Write) {
    clap_complete::generate(shell, &mut Cli::command(), "rpl", out);
}

impl Command {
    pub fn into_config(self) -> rpl::Result<Config> {
        Ok(match self {
            Command::Plan {
                scenario,
                planner,
                out,
                set,
                verify,
                quiet,
                verbose,
                accept_unconverged,
            } => Config::Plan(PlanConfig {
                scenario,
                planner,
                out,
                overrides: overrides(&set)?,
                verify,
                verbosity: verbosity(quiet, verbose),
                accept_unconverged,
            }),
            Command::Simulate { scenario, trajectory, out, set, quiet, verbose } => {
                Config::Simulate(SimulateConfig {
                    scenario,
                    trajectory,
                    out,
                    overrides: overrides(&set)?,
                    verbosity: verbosity(quiet, verbose),
                })
            }
            Command::Compare { golden, new, rtol, atol, columns, quiet, verbose } => {
                Config::Compare(CompareConfig {
                    golden,
                    new,
                    rtol,
                    atol,
                    columns,
                    verbosity: verbosity(quiet, verbose),
                })
            }
            Command::Sweep {
                scenario,
                planner,
                vary,
                set,
                out,
                jobs,
                resume,
                shard,
                merge,
                quiet,
                verbose,
            } => {
                let verbosity = verbosity(quiet, verbose);
                if !merge.is_empty() {
                    return Ok(Config::Merge(MergeConfig { dirs: merge, out, verbosity }));
                }
                let needs = |what: &str| {
                    rpl::Error::Argument(format!("rpl sweep needs {what} (or --merge DIR…)"))
                };
                Config::Sweep(SweepConfig {
                    scenario: scenario.ok_or_else(|| needs("a SCENARIO file"))?,
                    planner: planner.ok_or_else(|| needs("--planner"))?,
                    vary: vary.into_iter().map(|text| VarySpec { text }).collect(),
                    overrides: overrides(&set)?,
                    out,
                    jobs,
                    verbosity,
                    resume,
                    shard: shard.as_deref().map(Shard::parse).transpose()?,
                })
            }
            Command::Plot { dir, format, quiet } => Config::Plot(PlotConfig {
                dir,
                format: match format {
                    FormatArg::Svg => PlotFormat::Svg,
                    FormatArg::Png => PlotFormat::Png,
                },
                verbosity: verbosity(quiet, false),
            }),
            Command::Completions { shell } => Config::Completions(shell),
        })
    }
}
