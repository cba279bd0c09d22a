//! `tsc explore WORLD -o DIR`: experience with the discovered options.

use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world to explore
    pub world: PathBuf,
    #[arg(long, default_value_t = 40)]
    pub episodes: usize,
    #[arg(long, default_value_t = 1000)]
    pub options_per_episode: usize,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Directory to write the experience into
    #[arg(short = 'o', long = "out")]
    pub out: PathBuf,
}

pub fn run(args: Args) -> u8 {
    let _ = args;
    super::not_built("explore")
}
