//! One module per command. Each takes its plain config (crate::config), prints its report and
//! returns `Err` for a non-zero exit: bad input (exit 2) or failed work (exit 1).

pub mod compare;
pub mod plan;
pub mod plot;
pub mod progress;
pub mod simulate;
pub mod sweep;
