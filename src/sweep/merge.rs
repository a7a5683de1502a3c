//! `rpl sweep --merge DIR…`: the journals of one sweep's shards joined into the whole grid.
//!
//! The journals must be of one sweep (same planner, grid and scenario hash), split the same way
//! (the same N), and cover the grid exactly once: no shard twice (an overlap), none missing and
//! none unfinished (a gap). Shards with no points (I beyond the grid's size) may be left out.
//! Every refusal is an [`Error::Argument`] naming the folders and the shard or point concerned.

use std::collections::BTreeMap;
use std::path::Path;

use super::grid::{Shard, describe};
use super::journal::{Identity, Journal, Row};
use crate::error::{Error, Result};
use crate::plan::PlannerKind;

/// Missing shards or points listed by name in a message; the rest are counted.
const LISTED: usize = 10;

/// The whole grid, merged.
#[derive(Debug, Clone)]
pub struct Merged {
    /// the shards' identity, for the whole grid (`1/1`)
    pub identity: Identity,
    /// every row, in summary.csv order
    pub rows: Vec<Row>,
}

fn folder(journal: &Journal) -> String {
    journal.path.parent().unwrap_or(Path::new(".")).display().to_string()
}

fn refuse(message: String) -> Error {
    Error::Argument(format!("--merge: {message}"))
}

fn listed(items: &[String]) -> String {
    let mut text = items.iter().take(LISTED).cloned().collect::<Vec<_>>().join(", ");
    if items.len() > LISTED {
        text.push_str(&format!(" and {} more", items.len() - LISTED));
    }
    text
}

/// Merges the journals of the shards of one sweep (see the module docs).
pub fn merge(journals: &[Journal]) -> Result<Merged> {
    let Some(first) = journals.first() else {
        return Err(refuse("no folder to merge".into()));
    };
    let count = first.identity.shard.count();
    for journal in &journals[1..] {
        if let Some(why) = first.identity.sweep_mismatch(&journal.identity) {
            return Err(refuse(format!(
                "{} is not a shard of the sweep in {}: {why}",
                folder(journal),
                folder(first)
            )));
        }
        if journal.identity.shard.count() != count {
            return Err(refuse(format!(
                "{} is shard {} but {} is shard {}: the shards of a sweep split it into the \
                 same number of parts",
                folder(journal),
                journal.identity.shard,
                folder(first),
                first.identity.shard
            )));
        }
    }

    let mut by_index: BTreeMap<usize, &Journal> = BTreeMap::new();
    for journal in journals {
        let shard = journal.identity.shard;
        if let Some(earlier) = by_index.insert(shard.index(), journal) {
            return Err(refuse(format!(
                "shard {shard} is given twice: {} and {}",
                folder(earlier),
                folder(journal)
            )));
        }
    }
    let len = first.identity.grid_len();
    let missing: Vec<String> = (1..=count.min(len))
        .filter(|i| !by_index.contains_key(i))
        .map(|i| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        let given: Vec<String> = by_index.values().map(|j| j.identity.shard.to_string()).collect();
        return Err(refuse(format!(
            "{} {} {} missing: no folder given holds {} (the folders hold {} {})",
            if missing.len() == 1 { "shard" } else { "shards" },
            listed(&missing),
            if missing.len() == 1 { "is" } else { "are" },
            if missing.len() == 1 { "it" } else { "them" },
            if given.len() == 1 { "shard" } else { "shards" },
            given.join(", ")
        )));
    }
    for journal in by_index.values() {
        let id = &journal.identity;
        if journal.rows.len() != id.rows() {
            let lacking = lacking(journal);
            return Err(refuse(format!(
                "{} (shard {}) is unfinished: it has {} of its {} rows and lacks {} {} \
                 (finish it with the same rpl sweep … --shard {} --resume)",
                folder(journal),
                id.shard,
                journal.rows.len(),
                id.rows(),
                match (id.planners.len() > 1, lacking.len() == 1) {
                    (false, true) => "point",
                    (false, false) => "points",
                    (true, true) => "plan",
                    (true, false) => "plans",
                },
                listed(&lacking),
                id.shard
            )));
        }
    }

    let mut identity = first.identity.clone();
    identity.shard = Shard::WHOLE;
    let mut rows: Vec<Row> = journals.iter().flat_map(|j| j.rows.iter().cloned()).collect();
    identity.sort(&mut rows);
    Ok(Merged { identity, rows })
}

/// The tasks a journal lacks, as `5 (plan.horizon=20, …; nominal)`, in grid order.
fn lacking(journal: &Journal) -> Vec<String> {
    let id = &journal.identity;
    let done: std::collections::HashSet<(usize, PlannerKind)> =
        journal.rows.iter().map(|r| (r.point, r.planner)).collect();
    let mut out = Vec::new();
    for point in id.shard.points(id.grid_len()) {
        for &planner in &id.planners {
            if !done.contains(&(point, planner)) {
                out.push(format!("{} ({}; {planner})", point + 1, describe(&id.axes, point)));
            }
        }
    }
    out
}
