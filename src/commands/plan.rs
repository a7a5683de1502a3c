//! `rpl plan`.

use crate::config::PlanConfig;
use crate::error::Result;

pub fn run(config: &PlanConfig) -> Result<()> {
    todo!("rpl plan: {config:?}")
}
