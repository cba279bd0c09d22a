//! `tsc plan DOMAIN PROBLEM` (PPDDL) or `tsc plan WORLD` (compile, plan, run in the world).

use super::Format;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// PPDDL domain and problem files, or one `.tw` world
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

pub fn run(args: Args) -> u8 {
    let _ = args;
    super::not_built("plan")
}
