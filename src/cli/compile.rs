//! `tsc compile WORLD -o domain.ppddl`: the whole pipeline.

use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world to compile
    pub world: PathBuf,
    /// Where to write the domain
    #[arg(short = 'o', long = "out")]
    pub out: Option<PathBuf>,
    /// Where to write the problem
    #[arg(long)]
    pub problem: Option<PathBuf>,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

pub fn run(args: Args) -> u8 {
    let _ = args;
    super::not_built("compile")
}
