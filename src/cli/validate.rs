//! `tsc validate DOMAIN PROBLEM PLAN`: the probability that a plan reaches the goal.

use super::Format;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// PPDDL files (domain and problem), then the plan file, one ground action per line
    #[arg(required = true, num_args = 2..)]
    pub files: Vec<PathBuf>,
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

pub fn run(args: Args) -> u8 {
    let _ = args;
    super::not_built("validate")
}
