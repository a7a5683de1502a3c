//! `rpl plot`.

use crate::config::PlotConfig;
use crate::error::Result;

pub fn run(config: &PlotConfig) -> Result<()> {
    todo!("rpl plot: {config:?}")
}
