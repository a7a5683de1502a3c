//! Plain option structs, one per command. The binary's clap layer fills them; nothing past
//! `src/cli.rs` sees clap types, so Rust code and tests can drive every command directly.

use std::path::PathBuf;

use crate::scenario::Override;
use crate::sweep::Shard;

/// Which planner(s) `rpl plan` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlannerChoice {
    Nominal,
    Local,
    Optimal,
    All,
}

/// How much a command prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Verbosity {
    /// no progress, no stdout summary
    Quiet,
    #[default]
    Normal,
    /// also solver iterations
    Verbose,
}

/// `rpl plan SCENARIO.toml …`
#[derive(Debug, Clone)]
pub struct PlanConfig {
    pub scenario: PathBuf,
    pub planner: PlannerChoice,
    /// `--out`; None means `out/<scenario name>[/<planner>]`
    pub out: Option<PathBuf>,
    pub overrides: Vec<Override>,
    pub verify: bool,
    pub verbosity: Verbosity,
    pub accept_unconverged: bool,
}

/// `rpl simulate SCENARIO.toml --trajectory FILE …`
#[derive(Debug, Clone)]
pub struct SimulateConfig {
    pub scenario: PathBuf,
    pub trajectory: PathBuf,
    /// None means the trajectory's folder
    pub out: Option<PathBuf>,
    pub overrides: Vec<Override>,
    pub verbosity: Verbosity,
}

/// `rpl compare GOLDEN NEW …`
#[derive(Debug, Clone)]
pub struct CompareConfig {
    pub golden: PathBuf,
    pub new: PathBuf,
    /// default 1e-9
    pub rtol: f64,
    /// default 1e-12
    pub atol: f64,
    /// `--columns`: compare only these (and then timing columns too, when named)
    pub columns: Option<Vec<String>>,
    pub verbosity: Verbosity,
}

/// One `--vary` axis of a sweep, as the user spelled it (`KEY=START:STOP:STEP` or `KEY=V1,V2,…`).
#[derive(Debug, Clone, PartialEq)]
pub struct VarySpec {
    pub text: String,
}

/// `rpl sweep SCENARIO.toml --planner P --vary … `
#[derive(Debug, Clone)]
pub struct SweepConfig {
    pub scenario: PathBuf,
    /// `all` runs nominal, local and optimal on every point (one row each)
    pub planner: PlannerChoice,
    pub vary: Vec<VarySpec>,
    pub overrides: Vec<Override>,
    /// None means `out/<scenario name>/sweep` (`…/sweep/shard-I-of-N` for a shard)
    pub out: Option<PathBuf>,
    /// None means all cores
    pub jobs: Option<usize>,
    pub verbosity: Verbosity,
    /// `--resume`: run only the tasks the output folder's journal lacks
    pub resume: bool,
    /// `--shard I/N`; None means the whole grid
    pub shard: Option<Shard>,
}

/// `rpl sweep --merge DIR…`
#[derive(Debug, Clone)]
pub struct MergeConfig {
    /// the shards' output folders
    pub dirs: Vec<PathBuf>,
    /// None means `out/<scenario name>/sweep`
    pub out: Option<PathBuf>,
    pub verbosity: Verbosity,
}

/// Image format of `rpl plot`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlotFormat {
    #[default]
    Svg,
    Png,
}

/// `rpl plot DIR …`
#[derive(Debug, Clone)]
pub struct PlotConfig {
    pub dir: PathBuf,
    pub format: PlotFormat,
    pub verbosity: Verbosity,
}
