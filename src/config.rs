//! Plain option structs, one per command. The binary's clap layer fills them; no clap parser
//! type gets past `src/cli.rs`, so Rust code and tests can drive every command directly. The
//! choices the command line offers ([`PlannerKind`], [`PlannerChoice`]) implement clap's
//! `ValueEnum` here, so their names are those of the planner registry.

use std::path::PathBuf;

use clap::builder::PossibleValue;

pub use crate::plan::PlannerKind;
use crate::scenario::Override;
use crate::sweep::Shard;

/// Which planner(s) a command runs: `--planner NAME`, or `--planner all`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlannerChoice {
    /// one planner
    One(PlannerKind),
    /// every planner, in [`PlannerKind::ALL`] order
    All,
}

impl PlannerChoice {
    /// The planners chosen, in the order they run.
    pub fn kinds(self) -> Vec<PlannerKind> {
        match self {
            PlannerChoice::One(kind) => vec![kind],
            PlannerChoice::All => PlannerKind::ALL.to_vec(),
        }
    }

    /// The `--planner` value: the planner's name, or `all`.
    pub fn as_str(self) -> &'static str {
        match self {
            PlannerChoice::One(kind) => kind.as_str(),
            PlannerChoice::All => "all",
        }
    }

    /// The choice whose `--planner` value is `name`, if there is one.
    pub fn parse(name: &str) -> Option<PlannerChoice> {
        CHOICES.iter().copied().find(|c| c.as_str() == name)
    }
}

/// `--planner` values in help order: every planner, then `all`.
static CHOICES: [PlannerChoice; PlannerKind::ALL.len() + 1] = {
    let mut out = [PlannerChoice::All; PlannerKind::ALL.len() + 1];
    let mut i = 0;
    while i < PlannerKind::ALL.len() {
        out[i] = PlannerChoice::One(PlannerKind::ALL[i]);
        i += 1;
    }
    out
};

impl clap::ValueEnum for PlannerChoice {
    fn value_variants<'a>() -> &'a [Self] {
        &CHOICES
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.as_str()))
    }
}

impl clap::ValueEnum for PlannerKind {
    fn value_variants<'a>() -> &'a [Self] {
        PlannerKind::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.as_str()))
    }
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
    /// `all` runs every planner ([`PlannerKind::ALL`]) on every point (one row each)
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

#[cfg(test)]
mod tests {
    use clap::ValueEnum;

    use super::*;

    #[test]
    fn planner_values_are_the_registry_names_then_all() {
        let names: Vec<String> = PlannerChoice::value_variants()
            .iter()
            .filter_map(|c| c.to_possible_value().map(|v| v.get_name().to_string()))
            .collect();
        assert_eq!(names, ["nominal", "local", "optimal", "all"]);
        assert_eq!(PlannerChoice::from_str("all", false), Ok(PlannerChoice::All));
        let local = PlannerChoice::from_str("local", false);
        assert_eq!(local, Ok(PlannerChoice::One(PlannerKind::Local)));
        assert!(PlannerChoice::from_str("newton", false).is_err());
        assert_eq!(PlannerChoice::parse("all"), Some(PlannerChoice::All));
        let optimal = PlannerChoice::parse("optimal");
        assert_eq!(optimal, Some(PlannerChoice::One(PlannerKind::Optimal)));
        assert_eq!(PlannerChoice::parse("newton"), None);
        assert_eq!(PlannerChoice::All.kinds(), PlannerKind::ALL);
        assert_eq!(PlannerChoice::One(PlannerKind::Optimal).kinds(), [PlannerKind::Optimal]);
        assert_eq!(PlannerKind::value_variants(), PlannerKind::ALL);
        assert_eq!(PlannerKind::from_str("optimal", false), Ok(PlannerKind::Optimal));
    }
}
