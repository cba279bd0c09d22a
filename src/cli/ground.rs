//! `tsc ground DOMAIN PROBLEM`: the propositional task and its size.

use super::Format;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// PPDDL files holding the domain and the problem (one file may hold both)
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

pub fn run(args: Args) -> u8 {
    let _ = args;
    super::not_built("ground")
}
