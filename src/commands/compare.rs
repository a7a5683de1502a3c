//! `rpl compare`.

use crate::config::CompareConfig;
use crate::error::Result;

pub fn run(config: &CompareConfig) -> Result<()> {
    todo!("rpl compare: {config:?}")
}
