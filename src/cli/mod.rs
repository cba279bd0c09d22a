//! The command line: one module per subcommand, each with its clap `Args` and a `run` that
//! returns the exit code (0 success, 1 errors in the input or a failed goal, 2 usage errors).

use clap::{Parser, Subcommand, ValueEnum};

pub mod check;
pub mod compile;
pub mod discover;
pub mod explore;
pub mod fmt;
pub mod ground;
pub mod plan;
pub mod plan_world;
pub mod simulate;
pub mod simulate_options;
pub mod sweep;
pub mod validate;

/// tsc: compile a described world into symbolic knowledge (PPDDL) an agent can plan with.
#[derive(Debug, Parser)]
#[command(name = "tsc", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Check `.tw` worlds and PPDDL files (`.ppddl`, `.pddl`) and report every problem found
    Check(check::Args),
    /// Print a PPDDL file in canonical form
    Fmt(fmt::Args),
    /// Run a world's primitives and print the state vector at each step
    Simulate(simulate::Args),
    /// Discover options by curiosity (the seed paper's Algorithm 1)
    Discover(discover::Args),
    /// Collect experience with the discovered options and write it to a directory
    Explore(explore::Args),
    /// Compile a world into a PPDDL domain (discovery, exploration, abstraction)
    Compile(compile::Args),
    /// Ground a PPDDL domain and problem into a propositional probabilistic task
    Ground(ground::Args),
    /// Plan for a PPDDL problem, or for a world (compile, plan, run in the world)
    Plan(plan::Args),
    /// Compute the probability that a plan reaches the goal, and where it breaks
    Validate(validate::Args),
    /// Compile, plan and run every world × seed in parallel; one table and a summary
    Sweep(sweep::Args),
}

/// Output format of a subcommand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum Format {
    #[default]
    Text,
    Json,
}

pub fn run(cli: Cli) -> u8 {
    match cli.command {
        Command::Check(a) => check::run(a),
        Command::Fmt(a) => fmt::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Discover(a) => discover::run(a),
        Command::Explore(a) => explore::run(a),
        Command::Compile(a) => compile::run(a),
        Command::Ground(a) => ground::run(a),
        Command::Plan(a) => plan::run(a),
        Command::Validate(a) => validate::run(a),
        Command::Sweep(a) => sweep::run(a),
    }
}

/// Reads a file into the source map, or reports why it cannot be read (exit code 1).
pub fn read_source(
    map: &mut crate::diag::SourceMap,
    path: &std::path::Path,
) -> Result<crate::diag::FileId, String> {
    let bytes =
        std::fs::read(path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    let text = match String::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let valid = e.utf8_error().valid_up_to();
            let text = String::from_utf8_lossy(e.as_bytes()).into_owned();
            let (line, col) = {
                let mut m = crate::diag::SourceMap::new();
                let f = m.add("", text.clone());
                m.line_col(f, valid)
            };
            return Err(format!(
                "{}:{line}:{col}: error: the file is not valid UTF-8",
                path.display()
            ));
        }
    };
    Ok(map.add(path.display().to_string(), text))
}

/// Prints diagnostics on stderr (text) or as JSON lines on stdout.
pub fn report(map: &crate::diag::SourceMap, diags: &[crate::diag::Diagnostic], format: Format) {
    match format {
        Format::Text => crate::diag::emit_stderr(map, diags),
        Format::Json => {
            for d in diags {
                println!("{}", crate::diag::to_json(map, d));
            }
        }
    }
}

/// An error of the command itself (not of an input's content): one line on stderr, exit 1.
pub fn fail(message: impl std::fmt::Display) -> u8 {
    eprintln!("error: {message}");
    1
}
