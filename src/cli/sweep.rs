//! `tsc sweep WORLD... --seeds 0-19`: compile, refine, plan and run every world × seed, in
//! parallel over worker threads, and print one table with a summary per world and overall.
//!
//! Each job is what `tsc plan WORLD --seed S --refine N` does ([`crate::refine::refine`], then
//! [`crate::refine::run_in_world`] on the model kept), without its progress bar: jobs run side
//! by side and report on stderr one line each as they finish. The table is in world × seed
//! order whatever the number of jobs; a job's result depends on its world and seed alone
//! (the pass gives the same domain with any number of threads; the planner counts CPU time).

use super::Format;
use crate::abstraction::naming::{Style, WorldNames};
use crate::abstraction::pipeline::{CompileConfig, CompileError};
use crate::refine::{RefineConfig, RefineError, Round, RunConfig};
use crate::sim::Simulator;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// The most seeds a `--seeds` spec may name.
const MAX_SEEDS: usize = 100_000;

/// A seed's world success at least this counts as reaching the goal reliably.
const RELIABLE: f64 = 0.95;

/// The arguments of `tsc sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The worlds (`.tw`) to sweep
    #[arg(required = true, value_name = "WORLD")]
    pub worlds: Vec<PathBuf>,
    /// The seeds: `0-19`, `3`, `0,2,5-7`
    #[arg(long, value_parser = parse_seeds, value_name = "SPEC")]
    pub seeds: Seeds,
    /// Episodes each job runs the policy's options for in the world
    #[arg(long, default_value_t = 50)]
    pub rollouts: usize,
    /// Worker threads (default: the machine's cores)
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..), value_name = "J")]
    pub jobs: Option<u64>,
    /// Rounds of refinement before the final run (as `tsc plan WORLD --refine N`); 0: none
    #[arg(long, default_value_t = 2, value_name = "N")]
    pub refine: usize,
    /// Seconds of planning per job (the first search and the rollouts' replans), counted in
    /// planner work so that a row is the same on any machine, and capped at that much CPU
    /// time (a row marked `time-capped` hit the cap first)
    #[arg(long, default_value_t = 60.0, value_parser = parse_seconds, value_name = "S")]
    pub time_limit: f64,
    /// Options one rollout may run at most
    #[arg(long, default_value_t = 200)]
    pub turns: usize,
    /// Output: the table and summary lines, or one JSON object (rows and summaries)
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// The seeds of a `--seeds` spec, in the order given.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Seeds(pub Vec<u64>);

fn parse_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("`{s}` is not a positive number")),
    }
}

fn parse_seed(s: &str, part: &str) -> Result<u64, String> {
    let t = s.trim();
    if t.is_empty() {
        return Err(format!(
            "`{part}` is not a seed or a range of seeds (like `3` or `0-19`)"
        ));
    }
    t.parse::<u64>().map_err(|_| {
        format!(
            "`{t}` is not a seed (a whole number from 0 to {})",
            u64::MAX
        )
    })
}

/// Parses `0-19`, `3`, `0,2,5-7`: comma-separated seeds and inclusive ranges, each seed once.
pub fn parse_seeds(spec: &str) -> Result<Seeds, String> {
    let mut seeds: Vec<u64> = Vec::new();
    if spec.trim().is_empty() {
        return Err("no seeds given (write them like `0-19`, `3` or `0,2,5-7`)".into());
    }
    for part in spec.split(',') {
        let (lo, hi) = match part.split_once('-') {
            Some((a, b)) => (parse_seed(a, part)?, parse_seed(b, part)?),
            None => {
                let s = parse_seed(part, part)?;
                (s, s)
            }
        };
        if hi < lo {
            return Err(format!(
                "`{}` is an empty range: its end is below its start",
                part.trim()
            ));
        }
        if hi - lo >= MAX_SEEDS as u64 || seeds.len() + (hi - lo) as usize >= MAX_SEEDS {
            return Err(format!("more than {MAX_SEEDS} seeds"));
        }
        for s in lo..=hi {
            if seeds.contains(&s) {
                return Err(format!("seed {s} is given twice"));
            }
            seeds.push(s);
        }
    }
    Ok(Seeds(seeds))
}

/// What one job gave.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// It compiled and ran.
    Ran(Ran),
    /// The compile (or the model's grounding) failed: the message.
    Failed(String),
}

/// A job that ran: the model kept and its run in the world.
#[derive(Debug, Clone)]
pub struct Ran {
    /// Rollouts of the final run that reached the world's goal.
    pub successes: usize,
    /// Rollouts of the final run.
    pub rollouts: usize,
    /// The model's goal probability (the final run's first search).
    pub goal_probability: f64,
    /// Whether `goal_probability` is exact (else estimated from simulated rounds).
    pub exact: bool,
    /// The model's policy reaches the goal with positive probability.
    pub solved: bool,
    /// Actions of the plan of the most likely successful run.
    pub plan_length: usize,
    /// Operators of the model kept.
    pub operators: usize,
    /// Options run per rollout of the final run, on average.
    pub mean_options: f64,
    /// The refinement rounds, in order.
    pub rounds: Vec<Round>,
    /// Wall-clock seconds of the compile and the refinement rounds.
    pub compile_s: f64,
    /// Wall-clock seconds of the final run's first search.
    pub plan_s: f64,
    /// Wall-clock seconds of the final run's rollouts.
    pub run_s: f64,
    /// A search stopped on its time cap before its work was done: the row depends on the
    /// machine's speed and load ([`crate::refine::WorldRun::time_capped`]).
    pub time_capped: bool,
    /// Rollouts of the final run that started after its planning time was spent
    /// ([`crate::refine::WorldRun::starved`]).
    pub starved: usize,
    /// The world refutes the model (W0840, [`crate::refine::WorldRun::disagreement`]).
    pub refuted: bool,
}

impl Ran {
    /// The final run's world success rate (0 without rollouts).
    pub fn success(&self) -> f64 {
        if self.rollouts == 0 {
            0.0
        } else {
            self.successes as f64 / self.rollouts as f64
        }
    }
    /// How far the model's goal probability is from the world's success rate.
    pub fn gap(&self) -> f64 {
        (self.goal_probability - self.success()).abs()
    }
}

/// One job's settings.
struct Job<'a> {
    sim: &'a Simulator,
    name: &'a str,
    seed: u64,
    refine: &'a RefineConfig,
    rollouts: usize,
    time_limit: f64,
    turns: usize,
    threads: usize,
}

fn compile_message(e: &CompileError) -> String {
    match e {
        CompileError::Emit(diags) => {
            let first = diags.first().map(|d| d.message.clone()).unwrap_or_default();
            format!(
                "{} ({} diagnostics; first: {first})",
                CompileError::Emit(vec![]),
                diags.len()
            )
        }
        e => e.to_string(),
    }
}

fn run_job(j: &Job) -> Outcome {
    let t0 = Instant::now();
    let mut config = CompileConfig {
        style: Style::Readable,
        ..CompileConfig::default()
    };
    config.params.threads = j.threads;
    let names = WorldNames::new(j.sim.world());
    let run_cfg = RunConfig {
        rollouts: j.rollouts,
        seed: j.seed,
        time_limit: j.time_limit,
        max_options: j.turns,
        emit_policy: false,
    };
    let quiet = |_: &str, _: usize, _: usize| {};
    // With 0 rounds, `refine` compiles and grounds once.
    let (compiled, task, rounds, planning_s, capped) = match crate::refine::refine(
        j.sim, j.name, &names, &config, j.seed, None, j.refine, &run_cfg, &quiet,
    ) {
        Ok(r) => (r.compiled, r.task, r.rounds, r.planning_s, r.time_capped),
        Err(RefineError::Compile(e)) => return Outcome::Failed(compile_message(&e)),
        Err(RefineError::Ground(..)) => {
            return Outcome::Failed(
                "the compiled domain does not ground (a bug of `tsc compile`)".into(),
            )
        }
    };
    let compile_s = t0.elapsed().as_secs_f64();
    // The time limit bounds the job's planning: what the rounds spent is gone.
    let final_cfg = RunConfig {
        time_limit: (j.time_limit - planning_s).max(0.0),
        ..run_cfg.clone()
    };
    let run = crate::refine::run_in_world(
        j.sim,
        &compiled,
        &task,
        &final_cfg,
        &mut |_, _| {},
        &mut |_, _| {},
    );
    Outcome::Ran(Ran {
        successes: run.successes,
        rollouts: run.rollouts,
        goal_probability: run.goal_probability,
        exact: run.exact,
        solved: run.solved,
        plan_length: run.plan.len(),
        operators: compiled.model.operators.len(),
        mean_options: run.mean_options(),
        rounds,
        compile_s,
        plan_s: run.plan_s,
        run_s: run.run_s,
        time_capped: capped || run.time_capped,
        starved: run.starved,
        refuted: run.disagreement().is_some(),
    })
}

/// A panic's message.
fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic".to_string()
    }
}

/// The summary of some rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Rows summarised (one per world and seed).
    pub seeds: usize,
    /// Rows that ran.
    pub ran: usize,
    /// Rows that failed.
    pub failures: usize,
    /// The lowest world success of the rows that ran (None: none ran).
    pub min_success: Option<f64>,
    /// The mean world success of the rows that ran (None: none ran).
    pub mean_success: Option<f64>,
    /// The mean [`Ran::gap`] of the rows that ran (None: none ran).
    pub mean_gap: Option<f64>,
    /// Rows that ran with a world success of at least 0.95.
    pub reliable: usize,
    /// Rows whose planning stopped on the time cap ([`Ran::time_capped`]).
    pub time_capped: usize,
    /// Rows whose world refutes the model ([`Ran::refuted`]).
    pub refuted: usize,
}

/// The summary of `outcomes`.
pub fn summarise<'a>(outcomes: impl IntoIterator<Item = &'a Outcome>) -> Summary {
    let mut s = Summary {
        seeds: 0,
        ran: 0,
        failures: 0,
        min_success: None,
        mean_success: None,
        mean_gap: None,
        reliable: 0,
        time_capped: 0,
        refuted: 0,
    };
    let (mut sum, mut gaps) = (0.0, 0.0);
    for o in outcomes {
        s.seeds += 1;
        match o {
            Outcome::Failed(_) => s.failures += 1,
            Outcome::Ran(r) => {
                s.ran += 1;
                let x = r.success();
                sum += x;
                gaps += r.gap();
                s.min_success = Some(s.min_success.map_or(x, |m: f64| m.min(x)));
                if x >= RELIABLE {
                    s.reliable += 1;
                }
                s.time_capped += usize::from(r.time_capped);
                s.refuted += usize::from(r.refuted);
            }
        }
    }
    if s.ran > 0 {
        s.mean_success = Some(sum / s.ran as f64);
        s.mean_gap = Some(gaps / s.ran as f64);
    }
    s
}

fn r3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

fn summary_json(s: &Summary) -> Value {
    json!({
        "seeds": s.seeds,
        "ran": s.ran,
        "failures": s.failures,
        "min_success": s.min_success,
        "mean_success": s.mean_success,
        "mean_gap": s.mean_gap,
        "seeds_at_least_0_95": s.reliable,
        "time_capped": s.time_capped,
        "refuted": s.refuted,
    })
}

fn summary_line(label: &str, s: &Summary) -> String {
    let f = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3}"));
    let mut notes = if s.time_capped > 0 {
        format!(", {} time-capped", s.time_capped)
    } else {
        String::new()
    };
    if s.refuted > 0 {
        notes.push_str(&format!(
            ", {} where the world refutes the model (W0840)",
            s.refuted
        ));
    }
    format!(
        "{label}: {} seeds, min success {}, mean success {}, mean gap {}, {} of {} seeds >= {RELIABLE}, {} failures{notes}",
        s.seeds,
        f(s.min_success),
        f(s.mean_success),
        f(s.mean_gap),
        s.reliable,
        s.seeds,
        s.failures
    )
}

/// A row's notes after its columns: time-capped, rollouts starved of planning time.
fn notes(r: &Ran) -> String {
    let mut n = String::new();
    if r.time_capped {
        n.push_str("  time-capped");
    }
    if r.starved > 0 {
        n.push_str(&format!("  {} starved", r.starved));
    }
    if r.refuted {
        n.push_str("  refuted (W0840)");
    }
    n
}

/// The rounds' world success, `0.800>1.000` (each round's probe).
fn rounds_cell(rounds: &[Round]) -> String {
    if rounds.is_empty() {
        return "-".into();
    }
    rounds
        .iter()
        .map(|r| format!("{:.2}", r.world_success))
        .collect::<Vec<_>>()
        .join(">")
}

fn first_line(s: &str) -> &str {
    s.lines().next().unwrap_or("")
}

#[expect(
    clippy::expect_used,
    reason = "a thread that cannot start is a fatal resource error"
)]
/// Runs `tsc sweep`; returns the exit code (0 when every job ran).
pub fn run(args: Args) -> u8 {
    // Every world is read and checked before any work.
    let mut sims: Vec<(String, Simulator)> = Vec::new();
    let mut bad = false;
    for path in &args.worlds {
        if let Err(code) = super::expect_world(path, "sweep") {
            return code;
        }
        match crate::world::load_path(path) {
            Ok((world, _map)) => sims.push((path.display().to_string(), Simulator::new(world))),
            Err((map, diags)) => {
                super::report(&map, &diags, args.format);
                bad = true;
            }
        }
    }
    if bad {
        eprintln!("error: no job was run: a world does not load");
        return 1;
    }
    let seeds = &args.seeds.0;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let n = sims.len() * seeds.len();
    let jobs = args.jobs.map_or(cores, |j| j as usize).clamp(1, n.max(1));
    // The pass's own threads share what the jobs leave of the machine.
    let threads = (cores / jobs).max(1);
    let refine = RefineConfig {
        rounds: args.refine,
        ..RefineConfig::default()
    };
    eprintln!(
        "sweep: {} worlds × {} seeds = {n} jobs on {jobs} worker threads",
        sims.len(),
        seeds.len()
    );
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<Outcome>>> = (0..n).map(|_| Mutex::new(None)).collect();
    let t0 = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..jobs {
            let worker = || loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= n {
                    break;
                }
                let (name, sim) = &sims[i / seeds.len()];
                let seed = seeds[i % seeds.len()];
                let job = Job {
                    sim,
                    name,
                    seed,
                    refine: &refine,
                    rollouts: args.rollouts,
                    time_limit: args.time_limit,
                    turns: args.turns,
                    threads,
                };
                let t = Instant::now();
                let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_job(&job)))
                    .unwrap_or_else(|p| {
                        Outcome::Failed(format!("tsc panicked: {}", panic_message(p.as_ref())))
                    });
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                let what = match &out {
                    Outcome::Ran(r) => format!(
                        "{} of {} rollouts reached the goal, model goal probability {:.3}",
                        r.successes, r.rollouts, r.goal_probability
                    ),
                    Outcome::Failed(e) => format!("error: {}", first_line(e)),
                };
                eprintln!(
                    "[{d}/{n}] {name} seed {seed}: {what} ({:.1} s)",
                    t.elapsed().as_secs_f64()
                );
                *slots[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(out);
            };
            // The pipeline runs on the main thread elsewhere: give workers a main-sized stack.
            std::thread::Builder::new()
                .stack_size(8 << 20)
                .spawn_scoped(s, worker)
                .expect("a worker thread starts");
        }
    });
    eprintln!("sweep: {n} jobs in {:.1} s", t0.elapsed().as_secs_f64());
    let outcomes: Vec<Outcome> = slots
        .into_iter()
        .map(|m| {
            m.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .expect("every job is run")
        })
        .collect();
    let per_world: Vec<(&str, Summary)> = sims
        .iter()
        .enumerate()
        .map(|(w, (name, _))| {
            (
                name.as_str(),
                summarise(&outcomes[w * seeds.len()..(w + 1) * seeds.len()]),
            )
        })
        .collect();
    let overall = summarise(&outcomes);
    match args.format {
        Format::Json => {
            let rows: Vec<Value> = outcomes
                .iter()
                .enumerate()
                .map(|(i, o)| {
                    let world = &sims[i / seeds.len()].0;
                    let seed = seeds[i % seeds.len()];
                    match o {
                        Outcome::Failed(e) => json!({
                            "world": world,
                            "seed": seed,
                            "ran": false,
                            "error": e,
                        }),
                        Outcome::Ran(r) => json!({
                            "world": world,
                            "seed": seed,
                            "ran": true,
                            "successes": r.successes,
                            "rollouts": r.rollouts,
                            "world_success_rate": r.success(),
                            "model_goal_probability": r.goal_probability,
                            "model_goal_probability_exact": r.exact,
                            "gap": r.gap(),
                            "solved": r.solved,
                            "plan_length": r.plan_length,
                            "operators": r.operators,
                            "mean_options": r.mean_options,
                            "refine": super::compile::rounds_json(&r.rounds),
                            "compile_s": r3(r.compile_s),
                            "plan_s": r3(r.plan_s),
                            "rollouts_s": r3(r.run_s),
                            "time_capped": r.time_capped,
                            "starved_rollouts": r.starved,
                            "refuted": r.refuted,
                        }),
                    }
                })
                .collect();
            let v = json!({
                "rows": rows,
                "summary": {
                    "worlds": per_world.iter().map(|(w, s)| {
                        let mut v = summary_json(s);
                        v["world"] = json!(w);
                        v
                    }).collect::<Vec<_>>(),
                    "overall": summary_json(&overall),
                },
            });
            println!("{v}");
        }
        Format::Text => {
            let width = sims
                .iter()
                .map(|(w, _)| w.chars().count())
                .max()
                .unwrap_or(5)
                .max(5);
            println!(
                "{:<width$} {:>6} {:>15} {:>7} {:>6} {:>9} {:>5}  {:<16} {:>9} {:>7}",
                "world",
                "seed",
                "world success",
                "model p",
                "gap",
                "operators",
                "plan",
                "refine rounds",
                "compile s",
                "plan s"
            );
            for (i, o) in outcomes.iter().enumerate() {
                let world = &sims[i / seeds.len()].0;
                let seed = seeds[i % seeds.len()];
                match o {
                    Outcome::Failed(e) => {
                        println!("{world:<width$} {seed:>6} error: {}", first_line(e));
                        // The error's notes (the evidence), indented under its row.
                        for l in e.lines().skip(1) {
                            println!("{:width$} {:>6}   {}", "", "", l.trim_start());
                        }
                    }
                    Outcome::Ran(r) => println!(
                        "{world:<width$} {seed:>6} {:>15} {:>7.3} {:>6.3} {:>9} {:>5}  {:<16} {:>9.2} {:>7.2}{}",
                        format!("{}/{} {:.3}", r.successes, r.rollouts, r.success()),
                        r.goal_probability,
                        r.gap(),
                        r.operators,
                        r.plan_length,
                        rounds_cell(&r.rounds),
                        r.compile_s,
                        r.plan_s,
                        notes(r)
                    ),
                }
            }
            println!();
            for (w, s) in &per_world {
                println!("{}", summary_line(w, s));
            }
            println!("{}", summary_line("overall", &overall));
        }
    }
    if overall.failures == 0 {
        0
    } else {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_specs() {
        assert_eq!(parse_seeds("0-3").unwrap().0, vec![0, 1, 2, 3]);
        assert_eq!(parse_seeds("3").unwrap().0, vec![3]);
        assert_eq!(parse_seeds("0,2,5-7").unwrap().0, vec![0, 2, 5, 6, 7]);
        assert_eq!(parse_seeds(" 1 , 4 - 5 ").unwrap().0, vec![1, 4, 5]);
        for bad in [
            "", "a", "1-", "-3", "5-3", "1,,2", "1,1", "0-2,2", "1.5", "0-999999",
        ] {
            assert!(parse_seeds(bad).is_err(), "{bad:?} is accepted");
        }
    }
}
