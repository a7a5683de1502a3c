//! `rpl simulate`.

use crate::config::SimulateConfig;
use crate::error::Result;

pub fn run(config: &SimulateConfig) -> Result<()> {
    todo!("rpl simulate: {config:?}")
}
