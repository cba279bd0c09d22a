//! `tsc simulate WORLD`: runs primitives (random, scripted) and prints the state vector.

use super::Format;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world to run
    pub world: PathBuf,
    /// Seed of the run's random stream
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Number of primitive steps
    #[arg(long, default_value_t = 100)]
    pub steps: usize,
    /// How primitives are chosen when no script is given
    #[arg(long, default_value = "random")]
    pub policy: String,
    /// Follow a list of primitives, one per line
    #[arg(long)]
    pub script: Option<PathBuf>,
    /// Run a list of options `(p, t)`, one per line, and say where it ended
    #[arg(long)]
    pub options: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

pub fn run(args: Args) -> u8 {
    let _ = args;
    super::not_built("simulate")
}
