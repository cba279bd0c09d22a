//! `tsc compile WORLD -o domain.ppddl`: the whole pipeline (discover, explore, abstract, emit).

use super::Format;
use crate::abstraction::naming::{Style, WorldNames};
use crate::abstraction::pipeline::{self, CompileConfig, CompileError, Compiled};
use crate::sim::Simulator;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// How `tsc compile --names` names operators and symbols.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Names {
    /// From the world: `go_left_until_go_up_3` (partition 3 of that option; `_3_0`, `_3_1`, … when it has several operators), `agent_row4_col9_11`; two symbols that would read alike are told apart by `_b`, `_c`, … in the order they were learned (`agent_col9`, `agent_col9_b`)
    Readable,
    /// The reference implementation's: `symbol_17`
    Numeric,
}

/// What `tsc compile --emit` writes beside the domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, clap::ValueEnum)]
pub enum Emit {
    /// The discovered options, one a line (`OUT.options`)
    Options,
    /// The experience as `tsc explore` writes it (`OUT.experience/`)
    Experience,
    /// The partitions with their preconditions (`OUT.partitions.json`)
    Partitions,
    /// The symbols with their factor and where they lie (`OUT.symbols.json`)
    Symbols,
    /// Counts and seconds per stage (`OUT.report.json`)
    Report,
}

/// The arguments of `tsc compile`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world to compile
    pub world: PathBuf,
    /// Where to write the domain (default: standard output)
    #[arg(short = 'o', long = "out")]
    pub out: Option<PathBuf>,
    /// Where to write the problem (default: beside the domain, `domain` → `problem` in its name)
    #[arg(long)]
    pub problem: Option<PathBuf>,
    /// Seed of discovery, exploration and every learning stage (the same seed gives the same
    /// domain, byte for byte)
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Also write these, beside the domain (comma-separated)
    #[arg(long, value_enum, value_delimiter = ',')]
    pub emit: Vec<Emit>,
    /// Learn from the experience `tsc explore` wrote in this directory
    #[arg(long)]
    pub from_experience: Option<PathBuf>,
    /// How operators and symbols are named
    #[arg(long, value_enum, default_value_t = Names::Readable)]
    pub names: Names,
    /// Rounds of refinement: plan, run the plan in the world, explore again where the model
    /// was wrong, recompile (0: none)
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub refine: usize,
    /// Print what each stage chose and why (its settings, and per partition the values
    /// learned from the data), on standard error
    #[arg(long)]
    pub explain: bool,
    /// Format of the diagnostics
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// The problem's path: beside the domain, `domain` → `problem` in the file name, else
/// `NAME.problem.ppddl`.
pub fn problem_path(domain: &Path) -> PathBuf {
    let name = domain
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("domain.ppddl");
    let new = if name.contains("domain") {
        name.replacen("domain", "problem", 1)
    } else {
        let stem = domain
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("domain");
        format!("{stem}.problem.ppddl")
    };
    domain.with_file_name(new)
}

/// How `load_and_compile` refines (none: compile once).
pub struct Refining<'a> {
    /// The refinement loop's budget.
    pub refine: &'a crate::refine::RefineConfig,
    /// How each round plans and runs the compiled world.
    pub run: &'a crate::refine::RunConfig,
}

/// What `load_and_compile` gives: the world, the model kept, and the refinement rounds.
pub struct Loaded {
    /// The world's simulator.
    pub sim: Simulator,
    /// The compiled model kept (when refining, the best round's: see [`crate::refine::refine`]).
    pub compiled: Compiled,
    /// The refinement rounds, round 0 the first compile (empty without refinement).
    pub rounds: Vec<crate::refine::Round>,
    /// Seconds of planning the refinement rounds spent (counted in planner work).
    pub planning_s: f64,
    /// A round's planning stopped on the time cap before its work was done.
    pub time_capped: bool,
}

/// Loads the world and compiles it (shared with `tsc plan WORLD`), from the experience in
/// `from_experience` when given, refining when `refining` says so; on failure the
/// diagnostics are reported in `format` and the exit code is the error.
pub fn load_and_compile(
    world_path: &Path,
    seed: u64,
    from_experience: Option<&Path>,
    style: Style,
    format: Format,
    refining: Option<Refining>,
) -> Result<Loaded, u8> {
    let (world, mut map) = match crate::world::load_path(world_path) {
        Ok(x) => x,
        Err((map, diags)) => {
            super::report(&map, &diags, format);
            return Err(1);
        }
    };
    let experience = match from_experience {
        Some(dir) => match crate::explore::read_dir(dir) {
            Ok(e) => Some(e),
            Err(e) => {
                let d = e.to_diagnostic(&mut map);
                super::report(&map, &[d], format);
                return Err(1);
            }
        },
        None => None,
    };
    let sim = Simulator::new(world);
    let reporter = super::progress::Reporter::new();
    let progress = |stage: &str, done: usize, total: usize| reporter.update(stage, done, total);
    let name = world_path.display().to_string();
    match compile_loaded(sim, &name, seed, experience, style, refining, &progress) {
        Ok(l) => Ok(l),
        Err(b) => match *b {
            (_, crate::refine::RefineError::Ground(map, diags)) => {
                eprintln!("error: the compiled domain does not ground (a bug of `tsc compile`)");
                super::report(&map, &diags, format);
                Err(1)
            }
            (sim, crate::refine::RefineError::Compile(e)) => {
                Err(compile_error(&map, sim.world(), e, format))
            }
        },
    }
}

/// Compiles a loaded world named `name` as `tsc compile` and `tsc plan WORLD` do (from
/// `experience` when given, refining when `refining` says so); on failure, the simulator
/// back with the error (its diagnostics need the world). Shared with the Python package.
pub fn compile_loaded(
    sim: Simulator,
    name: &str,
    seed: u64,
    experience: Option<crate::explore::Experience>,
    style: Style,
    refining: Option<Refining>,
    progress: crate::abstraction::Progress,
) -> Result<Loaded, Box<(Simulator, crate::refine::RefineError)>> {
    let config = CompileConfig {
        style,
        ..CompileConfig::default()
    };
    let names = WorldNames::new(sim.world());
    let result = match &refining {
        None => pipeline::compile(&sim, name, &names, &config, seed, experience, progress)
            .map(|c| (c, Vec::new(), 0.0, false))
            .map_err(crate::refine::RefineError::Compile),
        Some(r) => crate::refine::refine(
            &sim, name, &names, &config, seed, experience, r.refine, r.run, progress,
        )
        .map(|r| (r.compiled, r.rounds, r.planning_s, r.time_capped)),
    };
    drop(names);
    match result {
        Ok((c, rounds, planning_s, time_capped)) => Ok(Loaded {
            sim,
            compiled: c,
            rounds,
            planning_s,
            time_capped,
        }),
        Err(e) => Err(Box::new((sim, e))),
    }
}

/// Reports a failed compile; the exit code.
fn compile_error(
    map: &crate::diag::SourceMap,
    world: &crate::world::World,
    e: CompileError,
    format: Format,
) -> u8 {
    match e {
        CompileError::NonFinite(i, ref name, v, n) => {
            let mut d = crate::diag::Diagnostic::error(
                "E0204",
                format!("the state variable `{name}` is not a finite number at run time"),
            );
            if let Some((f, span)) = world.observe_at.get(i) {
                d = d.at(
                    *f,
                    span.clone(),
                    format!("this was {v} in {n} observed states"),
                );
            }
            d = d.with_help(
                "keep every observed value finite (a division by a value that can be 0, a logarithm of 0)",
            );
            super::report(map, &[d], format);
            1
        }
        CompileError::Emit(diags) => {
            eprintln!("error: {}", CompileError::Emit(vec![]));
            super::report(map, &diags, format);
            1
        }
        e @ CompileError::NoGoal(_) => {
            eprintln!("error: {e}");
            1
        }
        e => super::fail(e),
    }
}

/// The summary: counts and seconds per stage.
pub fn report_json(c: &Compiled, world: &str, seed: u64) -> Value {
    let m = &c.model;
    let total: f64 = c.timings.iter().map(|t| t.seconds).sum();
    let probabilistic = m
        .operators
        .iter()
        .filter(|o| o.outcomes.iter().filter(|x| !x.failure).count() > 1)
        .count();
    let with_failure = m
        .operators
        .iter()
        .filter(|o| o.outcomes.iter().any(|x| x.failure))
        .count();
    json!({
        "world": world,
        "seed": seed,
        "counts": {
            "options": c.experience.options.len(),
            "transitions": c.experience.transitions.len(),
            "partitions": m.partitioning.partitions.len(),
            "probabilistic_partitions": m.partitioning.partitions.iter().filter(|p| p.outcomes.len() > 1).count(),
            "factors": m.factors.len(),
            "symbols": m.symbols.symbols.len(),
            "operators": m.operators.len(),
            "probabilistic_operators": probabilistic,
            "operators_with_failure": with_failure,
        },
        "stages": c.timings.iter().map(|t| json!({"stage": t.stage, "seconds": t.seconds})).collect::<Vec<_>>(),
        "total_s": total,
        "scale": m.variables.iter().zip(&c.scale.divisor).map(|(v, d)| json!({"variable": v, "divisor": d})).collect::<Vec<_>>(),
        "hidden": crate::explore::hidden_causes(&c.experience).iter().map(|h| json!({
            "variable": h.variable,
            "states": h.states,
            "pairs": h.pairs,
            "share": h.share,
            "chance": h.chance,
            "options": h.options,
        })).collect::<Vec<_>>(),
        "init": m.init.iter().map(|&s| c.names.symbols[s].clone()).collect::<Vec<_>>(),
        "goal": m.goal.as_ref().map(|g| json!({
            "symbols": g.symbols.iter().map(|&s| c.names.symbols[s].clone()).collect::<Vec<_>>(),
            "probability": g.probability,
            "goal_states_in_experience": g.goal_states,
        })),
    })
}

fn partitions_json(c: &Compiled) -> Value {
    let m = &c.model;
    let var = |v: &usize| m.variables[*v].clone();
    Value::Array(
        m.partitioning
            .partitions
            .iter()
            .zip(&m.preconditions)
            .map(|(p, pre)| {
                json!({
                    "option": m.options[p.option],
                    "index": p.index,
                    "transitions": p.len(),
                    "outcomes": p.outcomes.iter().map(|o| json!({
                        "probability": o.probability,
                        "changes": o.mask.iter().map(var).collect::<Vec<_>>(),
                        "transitions": o.transitions.len(),
                    })).collect::<Vec<_>>(),
                    "precondition": {
                        "variables": pre.variables.iter().map(var).collect::<Vec<_>>(),
                        "cv_balanced_accuracy": pre.cv_score,
                        "c": pre.c,
                        "gamma": pre.gamma,
                        "bounds": pre.bounds.iter().map(|&(v, lo, hi)| json!({
                            "variable": var(&v),
                            "low": lo.is_finite().then_some(lo),
                            "high": hi.is_finite().then_some(hi),
                        })).collect::<Vec<_>>(),
                    },
                })
            })
            .collect(),
    )
}

fn symbols_json(c: &Compiled) -> Value {
    let m = &c.model;
    Value::Array(
        m.symbols
            .symbols
            .iter()
            .enumerate()
            .map(|(i, s)| {
                // In the world's units; the bandwidth in the model's (`scale`).
                let vars = &m.factors[s.factor].variables;
                let w = |k: usize, x: f64| c.scale.to_world(vars[k], x);
                let summary: Vec<(f64, f64, f64)> = s
                    .density
                    .summary()
                    .iter()
                    .enumerate()
                    .map(|(k, x)| (w(k, x.0), w(k, x.1), w(k, x.2)))
                    .collect();
                json!({
                    "name": c.names.symbols[i],
                    "factor": m.factors[s.factor].variables.iter().map(|&v| m.variables[v].clone()).collect::<Vec<_>>(),
                    "mean": summary.iter().map(|x| x.0).collect::<Vec<_>>(),
                    "min": summary.iter().map(|x| x.1).collect::<Vec<_>>(),
                    "max": summary.iter().map(|x| x.2).collect::<Vec<_>>(),
                    "bandwidth": s.density.bandwidth,
                    "points": s.density.len(),
                    "sources": s.origins.iter().map(|o| match o {
                        crate::abstraction::symbol::Origin::Start => "start".to_string(),
                        crate::abstraction::symbol::Origin::Effect { partition, outcome } => format!("partition {partition} outcome {outcome}"),
                    }).collect::<Vec<_>>(),
                })
            })
            .collect(),
    )
}

/// One summary line per stage and the counts, on stderr.
pub fn print_summary(c: &Compiled, world: &str) {
    let m = &c.model;
    eprintln!(
        "compiled `{world}`: {} options, {} transitions, {} partitions, {} factors, {} symbols, {} operators",
        c.experience.options.len(),
        c.experience.transitions.len(),
        m.partitioning.partitions.len(),
        m.factors.len(),
        m.symbols.symbols.len(),
        m.operators.len()
    );
    let total: f64 = c.timings.iter().map(|t| t.seconds).sum();
    let stages: Vec<String> = c
        .timings
        .iter()
        .map(|t| format!("{} {:.2}", t.stage, t.seconds))
        .collect();
    eprintln!("  seconds: {} (total {total:.2})", stages.join(", "));
    for w in hidden_warnings(&crate::explore::hidden_causes(&c.experience)) {
        eprintln!("{w}");
    }
}

/// One warning per variable the observation leaves out and the outcomes depend on
/// ([`crate::explore::hidden_causes`]).
pub fn hidden_warnings(causes: &[crate::explore::HiddenCause]) -> Vec<String> {
    causes
        .iter()
        .map(|h| {
            let mut opts: Vec<&str> = h.options.iter().take(3).map(|s| s.as_str()).collect();
            if h.options.len() > 3 {
                opts.push("…");
            }
            format!(
                "warning: the options' outcomes depend on `{}`, which the observation does not determine: runs of one option from one observed state ended differently in {:.0} % of the pairs with it different, against {:.0} % with it the same ({} pairs, from {} observed states; {}). A model of these observations cannot predict those runs; `observe` it if the agent should see it.",
                h.variable,
                100.0 * h.share,
                100.0 * h.chance,
                h.pairs,
                h.states,
                opts.join(", ")
            )
        })
        .collect()
}

/// The refinement rounds, one line each, on stderr.
pub fn print_rounds(rounds: &[crate::refine::Round]) {
    for r in rounds {
        let starved = if r.starved == 0 {
            String::new()
        } else {
            format!(
                " (of {} rollouts; {} more missed the goal, having started after the round's planning time was spent)",
                r.rollouts - r.starved,
                r.starved
            )
        };
        eprintln!(
            "  refine round {}: +{} transitions ({} in all), {} operators, model goal probability {:.3}, world {:.3}{starved}, {} surprises, compile {:.2} s",
            r.round,
            r.new_transitions,
            r.transitions,
            r.operators,
            r.goal_probability,
            r.world_success,
            r.surprises,
            r.compile_s
        );
    }
}

/// The rounds as JSON.
pub fn rounds_json(rounds: &[crate::refine::Round]) -> Value {
    Value::Array(
        rounds
            .iter()
            .map(|r| {
                json!({
                    "round": r.round,
                    "new_transitions": r.new_transitions,
                    "transitions": r.transitions,
                    "operators": r.operators,
                    "model_goal_probability": r.goal_probability,
                    "world_success_rate": r.world_success,
                    "rollouts": r.rollouts,
                    "successes": r.successes,
                    "starved_rollouts": r.starved,
                    "surprises": r.surprises,
                    "compile_s": r.compile_s,
                })
            })
            .collect(),
    )
}

/// Every file and directory `tsc compile` writes, from its arguments: the domain (None:
/// standard output), the problem (None: standard output), and each `--emit` entry.
struct Paths {
    domain: Option<PathBuf>,
    problem: Option<PathBuf>,
    emits: Vec<(Emit, PathBuf)>,
}

impl Paths {
    fn of(args: &Args) -> Paths {
        // A device or pipe as `-o` (`/dev/null`, `/dev/stdout`) takes the problem after the
        // domain, as standard output does, and the `--emit` files go where they go without
        // `-o`: nothing is derived beside it (`/dev/null.problem.ppddl` would land in /dev).
        let special = args.out.as_deref().is_some_and(super::output::is_special);
        let base: PathBuf = match &args.out {
            Some(p) if !special => p.clone(),
            _ => PathBuf::from(
                args.world
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "world".into()),
            ),
        };
        let beside = |ext: &str| {
            let name = base
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            base.with_file_name(format!("{name}.{ext}"))
        };
        let mut emits = args.emit.clone();
        emits.sort();
        emits.dedup();
        Paths {
            domain: args.out.clone(),
            problem: args.problem.clone().or_else(|| match &args.out {
                Some(p) if special => Some(p.clone()),
                Some(p) => Some(problem_path(p)),
                None => None,
            }),
            emits: emits
                .into_iter()
                .map(|e| {
                    let p = beside(match e {
                        Emit::Options => "options",
                        Emit::Experience => "experience",
                        Emit::Partitions => "partitions.json",
                        Emit::Symbols => "symbols.json",
                        Emit::Report => "report.json",
                    });
                    (e, p)
                })
                .collect(),
        }
    }

    /// Every path with what it is to be.
    fn all(&self) -> Vec<(&Path, super::output::Kind)> {
        use super::output::Kind;
        let files = self.domain.iter().chain(&self.problem);
        let mut v: Vec<(&Path, Kind)> = files.map(|p| (p.as_path(), Kind::File)).collect();
        for (e, p) in &self.emits {
            let kind = match e {
                Emit::Experience => Kind::Dir {
                    marker: crate::explore::RUN,
                },
                _ => Kind::File,
            };
            v.push((p.as_path(), kind));
        }
        v
    }
}

/// Runs `tsc compile`: writes the domain and problem (and what `--emit` asks for); returns
/// the exit code.
pub fn run(args: Args) -> u8 {
    if let Err(code) = super::expect_world(&args.world, "compile") {
        return code;
    }
    let paths = Paths::of(&args);
    let mut inputs = vec![args.world.as_path()];
    inputs.extend(args.from_experience.as_deref());
    if let Err(code) = super::check_outputs(&inputs, &paths.all()) {
        return code;
    }
    let style = match args.names {
        Names::Readable => Style::Readable,
        Names::Numeric => Style::Numeric,
    };
    let rcfg = crate::refine::RefineConfig {
        rounds: args.refine,
        ..crate::refine::RefineConfig::default()
    };
    let run_cfg = crate::refine::RunConfig {
        seed: args.seed,
        ..crate::refine::RunConfig::default()
    };
    let loaded = match load_and_compile(
        &args.world,
        args.seed,
        args.from_experience.as_deref(),
        style,
        args.format,
        (args.refine > 0).then_some(Refining {
            refine: &rcfg,
            run: &run_cfg,
        }),
    ) {
        Ok(x) => x,
        Err(code) => return code,
    };
    print_rounds(&loaded.rounds);
    let c = loaded.compiled;
    if args.explain {
        eprintln!(
            "{}",
            crate::abstraction::explain::scale_line(&c.model, &c.scale)
        );
        eprint!(
            "{}",
            crate::abstraction::explain::explain(&c.model, &CompileConfig::default().params)
        );
    }
    let world = args.world.display().to_string();
    // Everything is staged first and renamed into place at the end: a failure on the way
    // leaves every target as it was.
    let mut out = super::output::Outputs::new();
    let mut stdout = String::new();
    match &paths.domain {
        Some(p) => {
            if let Err(e) = out.file(p, c.emitted.domain.as_bytes()) {
                return super::fail(e);
            }
        }
        None => stdout.push_str(&c.emitted.domain),
    }
    match &paths.problem {
        Some(p) => {
            if let Err(e) = out.file(p, c.emitted.problem.as_bytes()) {
                return super::fail(e);
            }
        }
        None => {
            stdout.push('\n');
            stdout.push_str(&c.emitted.problem);
        }
    }
    for (e, path) in &paths.emits {
        let r = match e {
            Emit::Options => out.file(
                path,
                c.experience
                    .options
                    .iter()
                    .map(|o| format!("{o}\n"))
                    .collect::<String>()
                    .as_bytes(),
            ),
            Emit::Experience => out.dir(path, |dir| crate::explore::write_dir(&c.experience, dir)),
            Emit::Partitions => out.file(path, format!("{:#}\n", partitions_json(&c)).as_bytes()),
            Emit::Symbols => out.file(path, format!("{:#}\n", symbols_json(&c)).as_bytes()),
            Emit::Report => out.file(
                path,
                format!("{:#}\n", report_json(&c, &world, args.seed)).as_bytes(),
            ),
        };
        if let Err(e) = r {
            return super::fail(e);
        }
    }
    if let Err(e) = out.commit() {
        return super::fail(e);
    }
    print!("{stdout}");
    print_summary(&c, &world);
    0
}
