//! `tsc fmt FILE`: prints a PPDDL file in canonical form.

use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The PPDDL file to print
    pub file: PathBuf,
}

pub fn run(args: Args) -> u8 {
    let _ = args;
    super::not_built("fmt")
}
