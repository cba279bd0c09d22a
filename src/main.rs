//! The `tsc` command: parses arguments and hands them to the library's CLI layer.

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = tsc::cli::Cli::parse();
    std::process::ExitCode::from(tsc::cli::run(cli))
}
