//! The command line: one module per subcommand, each with its clap `Args` and a `run` that
//! returns the exit code (0 success, 1 errors in the input or a failed goal, 2 usage errors).

use clap::{Parser, Subcommand, ValueEnum};

pub mod check;
pub mod choices;
pub mod compile;
pub mod discover;
pub mod explain;
pub mod explore;
pub mod fmt;
pub mod ground;
pub mod lsp;
pub mod output;
pub mod plan;
pub mod plan_world;
pub mod progress;
pub mod render;
pub mod report;
pub mod serve;
pub mod simulate;
pub mod simulate_options;
pub mod sweep;
pub mod validate;

/// tsc: compile a described world into symbolic knowledge (PPDDL) an agent can plan with.
#[derive(Debug, Parser)]
#[command(name = "tsc", version, about, long_about = None)]
pub struct Cli {
    /// No progress on stderr (a bar at a terminal, one line per stage elsewhere)
    #[arg(long, global = true)]
    pub quiet: bool,
    /// Do not show these warnings (comma-separated codes, e.g. `--allow W0409,W0410` for the
    /// lenient PPDDL forms that mdpsim reads); errors cannot be allowed
    #[arg(long, global = true, value_delimiter = ',', value_name = "CODE")]
    pub allow: Vec<String>,
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The examples under each subcommand's `--help`: every line parses (`tests/cli_flags.rs`).
const EX_CHECK: &str = "Examples:\n  tsc check examples/treasure.tw\n  tsc check examples/vault.tw stdlib/platform.tw --format json\n  tsc check --deny-warnings examples/lever.tw";
const EX_FMT: &str = "Examples:\n  tsc fmt examples/treasure.tw\n  tsc fmt --check examples/*.tw stdlib/*.tw\n  tsc fmt --write world.tw\n  tsc fmt domain.ppddl";
const EX_SIMULATE: &str = "Examples:\n  tsc simulate examples/treasure.tw --seed 1 --steps 20\n  tsc simulate examples/treasure.tw --script walk.txt --format json\n  tsc simulate examples/treasure.tw --options examples/plans/paper.options --runs 1000";
const EX_DISCOVER: &str = "Examples:\n  tsc discover examples/treasure.tw --seed 3\n  tsc discover examples/vault.tw --episodes 20 --format json";
const EX_EXPLORE: &str = "Examples:\n  tsc explore examples/treasure.tw --seed 0 -o exp\n  tsc explore examples/treasure-stock.tw --strategy novelty -o stock-exp";
const EX_COMPILE: &str = "Examples:\n  tsc compile examples/treasure.tw -o domain.ppddl\n  tsc compile examples/vault.tw --seed 2 --emit report,partitions -o vault.ppddl\n  tsc compile examples/treasure.tw --from-experience exp --explain -o domain.ppddl";
const EX_GROUND: &str = "Examples:\n  tsc ground domain.ppddl problem.ppddl";
const EX_PLAN: &str = "Examples:\n  tsc plan examples/treasure.tw\n  tsc plan examples/treasure.tw --seed 5 --rollouts 50 --trace t.jsonl --save-plan t.plan\n  tsc plan domain.ppddl problem.ppddl --algorithm ilao --time-limit 10";
const EX_VALIDATE: &str = "Examples:\n  tsc validate domain.ppddl problem.ppddl t.plan\n  tsc validate domain.ppddl problem.ppddl t.plan --format json";
const EX_SWEEP: &str = "Examples:\n  tsc sweep examples/treasure.tw examples/vault.tw --seeds 0-4 --rollouts 50\n  tsc sweep examples/lever.tw --seeds 0,2,5-7 --jobs 2 --format json";
const EX_SERVE: &str = "Examples:\n  tsc serve domain.pddl p01.pddl p02.pddl --port 2323 --rounds 30\n  tsc serve tireworld.pddl --port 0 --seed 1 --log-dir logs --sessions 1";
const EX_LSP: &str = "Examples:\n  tsc lsp                     # an editor starts it; it speaks the Language Server Protocol on stdin/stdout";
const EX_RENDER: &str = "Examples:\n  tsc render examples/treasure.tw -o treasure.svg\n  tsc render examples/treasure.tw -o treasure.png --seed 1\n  tsc render examples/treasure.tw --state door0.closed=0,agent.x=500 -o open.svg";
const EX_REPORT: &str = "Examples:\n  tsc report examples/treasure.tw -o report.html\n  tsc report examples/vault.tw -o vault.html --seed 3 --rollouts 100";
const EX_EXPLAIN: &str = "Examples:\n  tsc explain E0412\n  tsc explain\n  tsc explain --markdown";

/// A subcommand of `tsc`, with its arguments.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Check `.tw` worlds and PPDDL files (`.ppddl`, `.pddl`) and report every problem found
    #[command(after_help = EX_CHECK)]
    Check(check::Args),
    /// Print `.tw` worlds and PPDDL files in canonical form, check that they are, or rewrite them
    #[command(after_help = EX_FMT)]
    Fmt(fmt::Args),
    /// Run a world's primitives and print the state vector at each step
    #[command(after_help = EX_SIMULATE)]
    Simulate(simulate::Args),
    /// Discover options by curiosity (the seed paper's Algorithm 1)
    #[command(after_help = EX_DISCOVER)]
    Discover(discover::Args),
    /// Collect experience with the discovered options and write it to a directory
    #[command(after_help = EX_EXPLORE)]
    Explore(explore::Args),
    /// Compile a world into a PPDDL domain (discovery, exploration, abstraction)
    #[command(after_help = EX_COMPILE)]
    Compile(compile::Args),
    /// Ground a PPDDL domain and problem into a propositional probabilistic task
    #[command(after_help = EX_GROUND)]
    Ground(ground::Args),
    /// Plan for a PPDDL problem, or for a world (compile, plan, run in the world)
    #[command(after_help = EX_PLAN)]
    Plan(plan::Args),
    /// Compute the probability that a plan reaches the goal, and where it breaks
    #[command(after_help = EX_VALIDATE, override_usage = "tsc validate [OPTIONS] <DOMAIN> <PROBLEM> <PLAN>\n       tsc validate [OPTIONS] <DOMAIN_AND_PROBLEM> <PLAN>")]
    Validate(validate::Args),
    /// Compile, plan and run every world × seed in parallel; one table and a summary
    #[command(after_help = EX_SWEEP)]
    Sweep(sweep::Args),
    /// Serve PPDDL problems over the IPPC protocol (as mdpsim does), for any IPPC client
    #[command(after_help = EX_SERVE)]
    Serve(serve::Args),
    /// Draw a world's map (tiles and objects as their `draw` declarations say, the agent, the
    /// start region) as SVG or PNG
    #[command(after_help = EX_RENDER)]
    Render(render::Args),
    /// Compile, plan and run a world, and write one self-contained HTML page of it (the map,
    /// options, symbols, operators, plan, success rate, timings)
    #[command(after_help = EX_REPORT)]
    Report(report::Args),
    /// A language server for `.tw` worlds and PPDDL over stdio, for editors
    #[command(after_help = EX_LSP)]
    Lsp(lsp::Args),
    /// Explain a diagnostic code (`tsc explain E0412`), or list them all
    #[command(after_help = EX_EXPLAIN)]
    Explain(explain::Args),
}

/// Output format of a subcommand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum Format {
    #[default]
    Text,
    Json,
}

/// Runs the subcommand `cli` names, after checking the `--allow` codes; returns the exit code
/// (0 success, 1 errors in the input or a failed goal, 2 usage errors).
pub fn run(cli: Cli) -> u8 {
    progress::set_quiet(cli.quiet);
    for c in &cli.allow {
        match crate::codes::lookup(c) {
            Some(k) if k.code.starts_with('W') => {}
            Some(k) => return usage(format!("--allow {}: an error cannot be allowed", k.code)),
            None => {
                return usage(format!(
                    "--allow {c}: no warning has this code (`tsc explain` lists them)"
                ));
            }
        }
    }
    let codes = cli.allow.iter().map(|c| c.to_ascii_uppercase()).collect();
    // The only setter, before any command runs.
    let _ = ALLOWED.set(codes);
    match cli.command {
        Command::Check(a) => check::run(a),
        Command::Fmt(a) => fmt::run(a),
        Command::Lsp(a) => lsp::run(a),
        Command::Render(a) => render::run(a),
        Command::Report(a) => report::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Discover(a) => discover::run(a),
        Command::Explore(a) => explore::run(a),
        Command::Compile(a) => compile::run(a),
        Command::Ground(a) => ground::run(a),
        Command::Plan(a) => plan::run(a),
        Command::Validate(a) => validate::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Serve(a) => serve::run(a),
        Command::Explain(a) => explain::run(a),
    }
}

/// The warnings `--allow` silences.
static ALLOWED: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();

/// Removes the warnings that `--allow` names (before `--deny-warnings` makes the rest errors).
pub fn drop_allowed(diags: &mut Vec<crate::diag::Diagnostic>) {
    if let Some(allowed) = ALLOWED.get().filter(|a| !a.is_empty()) {
        diags.retain(|d| d.is_error() || !allowed.contains(&d.code));
    }
}

/// Prints diagnostics on stderr (text) or as JSON lines on stdout, but for the warnings that
/// `--allow` names.
pub fn report(map: &crate::diag::SourceMap, diags: &[crate::diag::Diagnostic], format: Format) {
    // A copy only when `--allow` has something to take out.
    let kept;
    let diags = if ALLOWED.get().is_some_and(|a| !a.is_empty()) {
        let mut d = diags.to_vec();
        drop_allowed(&mut d);
        kept = d;
        &kept[..]
    } else {
        diags
    };
    match format {
        Format::Text => crate::diag::emit_stderr(map, diags),
        Format::Json => {
            for d in diags {
                println!("{}", crate::diag::to_json(map, d));
            }
        }
    }
}

/// A count that must be at least 1 (`--episodes`, `--steps`, …): 0 is a usage error (exit 2)
/// rather than a run that does nothing.
pub fn at_least_one(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("it must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(format!("not a whole number ({e})")),
    }
}

/// An error of the command itself (not of an input's content): one line on stderr, exit 1.
pub fn fail(message: impl std::fmt::Display) -> u8 {
    eprintln!("error: {message}");
    1
}

/// A usage error (the command was given the wrong things): one line on stderr, exit 2.
pub fn usage(message: impl std::fmt::Display) -> u8 {
    eprintln!("error: {message}");
    2
}

/// What an input file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputKind {
    /// A `.tw` world (or module).
    World,
    /// PPDDL (`.ppddl`, `.pddl`).
    Ppddl,
    /// Neither by its name nor by its first characters (or unreadable).
    Unknown,
}

/// What `path` holds: by its extension (`.tw`; `.ppddl`, `.pddl`), else PPDDL when its
/// content starts as PPDDL does ([`sniff`]; a world is known by its name only).
pub fn input_kind(path: &std::path::Path) -> InputKind {
    match path.extension().and_then(|e| e.to_str()) {
        Some("tw") => InputKind::World,
        Some("ppddl" | "pddl") => InputKind::Ppddl,
        _ => match std::fs::read(path) {
            Ok(bytes) if sniff(&String::from_utf8_lossy(&bytes)) == InputKind::Ppddl => {
                InputKind::Ppddl
            }
            _ => InputKind::Unknown,
        },
    }
}

/// What a text is by its first characters: PPDDL starts with `(` (after blank space and `;`
/// comments), a world with a `//` comment or a word (`use`, `map`, `kind`).
pub fn sniff(text: &str) -> InputKind {
    let mut rest = text.trim_start_matches('\u{feff}');
    loop {
        rest = rest.trim_start();
        if rest.starts_with(';') {
            rest = rest.split_once('\n').map_or("", |x| x.1);
            continue;
        }
        return match rest.chars().next() {
            Some('(') => InputKind::Ppddl,
            Some(c) if c.is_alphabetic() => InputKind::World,
            Some('/') if rest.starts_with("//") => InputKind::World,
            _ => InputKind::Unknown,
        };
    }
}

/// A usage error unless `path` may be a world (exit 2 for PPDDL given where a world is
/// needed).
pub fn expect_world(path: &std::path::Path, command: &str) -> Result<(), u8> {
    if input_kind(path) == InputKind::Ppddl {
        return Err(usage(format!(
            "`{}` is PPDDL, not a world: `tsc {command}` takes a `.tw` world",
            path.display()
        )));
    }
    Ok(())
}

/// A usage error if one of `paths` is a world where PPDDL is needed (exit 2).
pub fn expect_ppddl(paths: &[std::path::PathBuf], command: &str) -> Result<(), u8> {
    for p in paths {
        if input_kind(p) == InputKind::World {
            return Err(usage(format!(
                "`{}` is a `.tw` world, not PPDDL: `tsc {command}` takes PPDDL files{}",
                p.display(),
                if command == "plan" {
                    " (a domain and a problem), or one world alone"
                } else {
                    ""
                }
            )));
        }
    }
    Ok(())
}

/// Checks the output paths before any work ([`output::check_all`]): the exit code on error.
pub fn check_outputs(
    inputs: &[&std::path::Path],
    outputs: &[(&std::path::Path, output::Kind)],
) -> Result<(), u8> {
    output::check_all(inputs, outputs).map_err(|(code, message)| {
        eprintln!("error: {message}");
        code
    })
}

#[cfg(test)]
mod tests {
    use super::{sniff, InputKind};

    #[test]
    fn ppddl_and_worlds_are_told_apart_by_their_first_characters() {
        assert_eq!(
            sniff("; a comment\n\n  (define (domain d))"),
            InputKind::Ppddl
        );
        assert_eq!(sniff("// a world\nuse platform\n"), InputKind::World);
        assert_eq!(sniff("use platform"), InputKind::World);
        assert_eq!(sniff(""), InputKind::Unknown);
        assert_eq!(sniff("; only a comment"), InputKind::Unknown);
        assert_eq!(sniff("#!"), InputKind::Unknown);
    }
}
