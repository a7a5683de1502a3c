//! # rpl — reactionless, energy-optimal path planning for free-floating multi-arm space robots
//!
//! Data flows one way: [`scenario`] (TOML, `--set`, validation) → [`model`] (bodies, kinematics,
//! momentum, dynamics) → [`reactionless`] (task reference, coordinate partitioning, drift-free
//! integration) → [`plan`] (nominal, local, optimal planners behind one trait) → [`output`]
//! (CSV, summaries, plots). [`simulate`] re-checks a written plan with independent forward dynamics.

pub mod commands;
pub mod config;
pub mod error;
pub mod linalg;
pub mod model;
pub mod output;
pub mod plan;
pub mod qp;
pub mod reactionless;
pub mod runtime;
pub mod scenario;
pub mod simulate;
pub mod sweep;
pub mod trajectory;

pub use error::{Error, Result, SingularKind};
