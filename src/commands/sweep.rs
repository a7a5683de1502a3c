//! `rpl sweep`.

use crate::config::SweepConfig;
use crate::error::Result;

pub fn run(config: &SweepConfig) -> Result<()> {
    todo!("rpl sweep: {config:?}")
}
