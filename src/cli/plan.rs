//! `tsc plan DOMAIN PROBLEM` (PPDDL) or `tsc plan WORLD` (compile, plan, run in the world).
//!
//! The PPDDL path: load and ground the task, search (LRTDP or iLAO*, within the time limit),
//! then run the policy for IPPC-style rounds on the model, replanning from any state the
//! search had not solved, and report. [`plan_task`] and [`render`] are the pieces a caller
//! with a task of its own (the world path) uses.

use super::{report, Format};
use crate::diag::SourceMap;
use crate::plan::{
    Algorithm, Budget, HeuristicKind, PlanResult, Planner, PlannerConfig, RoundsReport,
};
use crate::ppddl::task::Task;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The arguments of `tsc plan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// PPDDL domain and problem files, or one `.tw` world
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// For PPDDL: the search algorithm [default: lrtdp]
    #[arg(long, value_enum)]
    pub algorithm: Option<super::choices::AlgorithmArg>,
    /// For PPDDL: the heuristic guiding the search [default: ff]
    #[arg(long, value_enum)]
    pub heuristic: Option<super::choices::HeuristicArg>,
    /// Seconds for planning and the rounds together: CPU time where the system tells it; for a
    /// world (and with --deterministic) counted in planner work, capped at that much CPU time
    #[arg(long, default_value_t = 60.0, value_parser = parse_seconds)]
    pub time_limit: f64,
    /// Count the time limit in planner work rather than time (the same plan and rounds on any
    /// machine that does the work within the limit); always on for a world
    #[arg(long)]
    pub deterministic: bool,
    /// For PPDDL: rounds to run the policy for on the model, as the IPPC does [default: 30]
    #[arg(long, value_name = "N")]
    pub rounds: Option<usize>,
    /// The turn limit of a round (for a world: the options one rollout may run)
    #[arg(long, default_value_t = 200)]
    pub turns: usize,
    /// Seed of the search's tie-breaks and the rounds (for a world: of the whole compile and
    /// the rollouts too)
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// For a world: episodes to run the policy's options in the world itself [default: 200]
    #[arg(long, value_name = "N")]
    pub rollouts: Option<usize>,
    /// For PPDDL: the cost of giving up in a dead end, in typical step costs (larger: the goal
    /// probability weighs more against the expected cost). Default: 1000, then, when the
    /// problem asks for the goal probability, a second search with 10^6 that is kept if it
    /// finds a higher one; given, the one penalty is used as it is
    #[arg(long, value_parser = parse_seconds)]
    pub dead_end_penalty: Option<f64>,
    /// For PPDDL: where the search did not solve a state, do not follow a replanned action
    /// that leads to a known dead end more likely (by 0.05) than the greedy action does; take
    /// the greedy one (for problems whose shortest determinised path is a trap, such as the
    /// triangle tireworld)
    #[arg(long)]
    pub avoid_dead_ends: bool,
    /// Write the plan (the most likely run) to this file, one action a line, for `tsc validate`
    /// (for a world: on the domain and problem `tsc compile` writes with the same seed and
    /// --refine). Written only when the run succeeds
    #[arg(long, value_name = "FILE")]
    pub save_plan: Option<PathBuf>,
    /// Write the policy graph to this file (Graphviz dot). Written only when the run succeeds
    #[arg(long, value_name = "FILE.dot")]
    pub emit_policy: Option<PathBuf>,
    /// For a world: write every option run in the world to this file, one JSON object a line
    /// (the symbols before and after, the action, how the option ended, the observation),
    /// whether or not the rollouts reach the goal
    #[arg(long, value_name = "FILE.jsonl")]
    pub trace: Option<PathBuf>,
    /// For a world: rounds of refinement before the final run (plan, run in the world, explore
    /// again where the model was wrong, recompile); 0 switches it off [default: 2]
    #[arg(long, value_name = "N")]
    pub refine: Option<usize>,
    /// For a world: learn from the experience `tsc explore` (or `tsc compile --emit
    /// experience`) wrote in this directory instead of discovering and exploring
    #[arg(long, value_name = "DIR")]
    pub from_experience: Option<PathBuf>,
    /// For PPDDL: play the rounds against an IPPC server (mdpsim, `tsc serve`) at HOST:PORT
    /// instead of on the model: the server sets the rounds and the turn limit, samples the
    /// outcomes and scores the session; its score is printed beside the model's estimate
    #[arg(long, value_name = "HOST:PORT")]
    pub server: Option<String>,
    /// The label the client gives the server (`--server`)
    #[arg(long, default_value = "tsc", value_name = "NAME")]
    pub client_name: String,
    /// Output: the report as text, or one JSON object
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Plays the rounds against a server: `run(model, choose)` gives the rounds.
pub type Runner<'a> = &'a mut dyn FnMut(
    &crate::plan::model::Model,
    &mut dyn FnMut(&crate::ppddl::task::State, usize) -> Option<usize>,
) -> RoundsReport;

/// The default of `--rollouts` (a world).
pub const ROLLOUTS: usize = 200;
/// The default of `--refine` (a world).
pub const REFINE: usize = 2;
/// The default of `--rounds` (PPDDL).
pub const ROUNDS: usize = 30;

/// A probability to six places, never `-0.000000` (a sum of rounded terms can fall a hair
/// below 0 or above 1).
pub fn probability(p: f64) -> String {
    format!("{:.6}", p.clamp(0.0, 1.0) + 0.0)
}

fn parse_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("`{s}` is not a positive number")),
    }
}

/// What `tsc plan` asks of the planner.
#[derive(Debug, Clone)]
pub struct Options {
    /// The planner's settings (its own time limit: 0.6 of [`Options::time_limit`]).
    pub config: PlannerConfig,
    /// Planning and rounds together.
    pub time_limit: Duration,
    /// IPPC-style rounds to run the policy for on the model.
    pub rounds: usize,
    /// The turn limit of a round: actions it may take.
    pub turns: usize,
}

impl Options {
    /// The options `a` gives, the planner defaults for what it leaves out.
    pub fn from_args(a: &Args) -> Options {
        let time_limit = Duration::from_secs_f64(a.time_limit);
        Options {
            config: PlannerConfig {
                algorithm: a.algorithm.map_or(Algorithm::Lrtdp, Algorithm::from),
                heuristic: a.heuristic.map_or(HeuristicKind::Ff, HeuristicKind::from),
                // The first search may take most of the time; the rest is for replanning.
                time_limit: Some(time_limit.mul_f64(0.6)),
                seed: a.seed,
                dead_end_penalty: a
                    .dead_end_penalty
                    .unwrap_or(PlannerConfig::default().dead_end_penalty),
                probability_first: match a.dead_end_penalty {
                    Some(_) => None,
                    None => PlannerConfig::default().probability_first,
                },
                // The rounds below estimate the goal probability when it cannot be exact.
                estimate_rounds: 0,
                work_rate: a.deterministic.then_some(crate::plan::WORK_PER_SECOND),
                avoid_dead_ends: a.avoid_dead_ends,
                ..PlannerConfig::default()
            },
            time_limit,
            rounds: a.rounds.unwrap_or(ROUNDS),
            turns: a.turns,
        }
    }
}

/// A planning run: the search's result and the rounds.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The search's result.
    pub result: PlanResult,
    /// What the rounds gave.
    pub rounds: RoundsReport,
    /// How many deterministic searches determinise-and-replan ran (planning and rounds).
    pub replans: usize,
    /// The policy graph in dot, when asked for.
    pub dot: Option<String>,
    /// The exact probability that the rounds' policy reaches the goal within the turn limit
    /// (None when it could not be computed).
    pub goal_probability_within_turns: Option<f64>,
    /// The rounds followed the finite-horizon optimum ([`crate::plan::horizon`]), whose
    /// actions depend on the turns left, because it scores more within the turn limit than
    /// the search's policy.
    pub turn_aware: bool,
    /// Wall-clock time, and the CPU time the limit counts (when the system tells it).
    pub time: Duration,
    /// CPU time of the run, when the system tells it.
    pub cpu: Option<Duration>,
    /// Units of planner work ([`crate::plan::work`]) of the search and the rounds.
    pub work: u64,
    /// With a counted budget: the time cap stopped it before its work was done.
    pub time_capped: bool,
    /// The budget was counted in work ([`PlannerConfig::work_rate`]).
    pub deterministic: bool,
}

/// Plans for `task`, then runs the rounds (replanning on the way within the time limit).
pub fn plan_task(task: &Task, opts: &Options, want_dot: bool) -> Outcome {
    plan_task_with(task, opts, want_dot, &|_, _, _| {}, None)
}

/// [`plan_task`], reporting `progress(stage, done, total)`: the search, then each round as
/// it starts.
pub fn plan_task_with(
    task: &Task,
    opts: &Options,
    want_dot: bool,
    progress: crate::abstraction::Progress,
    server: Option<Runner>,
) -> Outcome {
    let t0 = Instant::now();
    progress("search", 0, 1);
    let c0 = crate::plan::cpu_time();
    crate::plan::work::take_capped();
    let w0 = crate::plan::work::done();
    let total = Budget::with_rate(Some(opts.time_limit), opts.config.work_rate);
    let mut planner = Planner::new(task, &opts.config);
    let result = planner.solve_starts(&task.init);
    let dot = want_dot
        .then(|| crate::plan::policy::to_dot(&planner.model, &result.policy, &task.init, 2000));
    let slice = opts.time_limit.mul_f64(0.05);
    let model = crate::plan::model::Model::new(task);
    let (horizon, stationary_within) = turn_limit_policy(&planner, &result, task, opts, &total);
    let turn_aware = horizon.is_some();
    let goal_probability_within_turns = horizon
        .as_ref()
        .map(|h| h.goal_probability)
        .or(stationary_within);
    let mut started = 0usize;
    let mut choose = |s: &crate::ppddl::task::State, left: usize| {
        // A round's first choice is made with every turn left.
        if left == opts.turns {
            progress("rounds", started, opts.rounds);
            started += 1;
        }
        if let Some(h) = &horizon {
            return h.action(s, left);
        }
        // Once the time is up, only what the planner already knows: as at the IPPC,
        // a round that needs more planning then fails.
        if total.expired() {
            planner.act_cached(s)
        } else {
            planner.act(s, &total.slice(slice))
        }
    };
    let rounds = match server {
        Some(run) => run(&model, &mut choose),
        None => crate::plan::rounds::run_rounds_turns(
            &model,
            opts.rounds,
            opts.turns,
            opts.config.seed,
            choose,
        ),
    };
    let mut result = result;
    if !result.exact && rounds.rounds > 0 {
        result.goal_probability = rounds.reached_goal as f64 / rounds.rounds as f64;
        result.estimated_from = rounds.rounds;
        result.solved = rounds.reached_goal > 0;
    }
    Outcome {
        result,
        rounds,
        replans: planner.replans(),
        dot,
        goal_probability_within_turns,
        turn_aware,
        time: t0.elapsed(),
        cpu: c0.and_then(|c| Some(crate::plan::cpu_time()?.saturating_sub(c))),
        work: crate::plan::work::done().wrapping_sub(w0),
        time_capped: crate::plan::work::take_capped(),
        deterministic: opts.config.work_rate.is_some(),
    }
}

/// The most states of the whole reachable space for the finite-horizon optimum.
const HORIZON_STATES: usize = 300_000;

/// When the metric is the goal probability and the rounds have a turn limit: the
/// finite-horizon optimum over the whole reachable space, if that space is small enough and
/// there is time, and if it scores more within the turn limit than the search's policy; and
/// the search's policy's exact probability within the limit, where it can be computed (when
/// it cannot, neither is given).
fn turn_limit_policy(
    planner: &Planner,
    result: &PlanResult,
    task: &Task,
    opts: &Options,
    total: &Budget,
) -> (Option<crate::plan::horizon::HorizonPolicy>, Option<f64>) {
    use crate::plan::horizon;
    if planner.model.reward_metric || opts.rounds == 0 || opts.turns == 0 {
        return (None, None);
    }
    let limit = planner.config.exact_limit;
    let stationary = (result.exact && result.converged)
        .then(|| {
            horizon::within_turns(
                &planner.model,
                &result.policy,
                &task.init,
                opts.turns,
                limit,
            )
        })
        .flatten();
    // Only where the turn limit bites on a converged search's policy: it cannot bite on the
    // optimum where it does not bite on a policy whose probability of ever reaching the goal
    // is the largest (up to what the search leaves, see `PlannerConfig::probability_first`);
    // and an unconverged search's space is too large to be explored whole in time.
    match stationary {
        Some(p) if p < result.goal_probability - 1e-6 => {}
        _ => return (None, stationary),
    }
    // At most a fifth of the time limit and half of what is left, so the rounds keep time
    // to replan if it gives up.
    let budget = total
        .slice(opts.time_limit.mul_f64(0.2))
        .slice(total.remaining().map_or(Duration::MAX, |r| r / 2));
    let prefer = |s: &crate::ppddl::task::State| {
        let a = planner.act_cached(s);
        a.or_else(|| result.policy.action(s))
    };
    let h = horizon::solve(
        &planner.model,
        &task.init,
        opts.turns,
        prefer,
        HORIZON_STATES,
        &budget,
    );
    match h {
        Some(h) if stationary.is_none_or(|p| h.goal_probability > p + 1e-9) => {
            (Some(h), stationary)
        }
        _ => (None, stationary),
    }
}

/// The report, as text or as one JSON object.
pub fn render(task: &Task, o: &Outcome, format: Format) -> String {
    let r = &o.result;
    let plan: Vec<&str> = r
        .plan
        .iter()
        .map(|&a| task.actions[a].name.as_str())
        .collect();
    match format {
        Format::Json => {
            let v = serde_json::json!({
                "domain": task.domain,
                "problem": task.problem,
                "solved": r.solved,
                "goal_probability": r.goal_probability,
                "exact": r.exact,
                "converged": r.converged,
                "rounds": o.rounds.rounds,
                "turns": o.rounds.turn_limit,
                "rounds_reaching_goal": o.rounds.reached_goal,
                "goal_probability_within_turns": o.goal_probability_within_turns,
                "turn_aware": o.turn_aware,
                "mean_turns": o.rounds.mean_turns,
                "dead_ends": o.rounds.dead_ends,
                "mean_reward": o.rounds.mean_reward,
                "replans": o.replans,
                "plan": plan,
                "algorithm": r.algorithm.name(),
                "heuristic": r.heuristic.name(),
                "states": r.states,
                "policy_states": r.policy.len(),
                "time_s": round3(o.time.as_secs_f64()),
                "cpu_s": o.cpu.map(|c| round3(c.as_secs_f64())),
                "work_units": o.work,
                "deterministic": o.deterministic,
                "time_capped": o.time_capped,
            });
            format!("{v}\n")
        }
        Format::Text => {
            let mut s = String::new();
            s.push_str(&format!(
                "problem `{}` of domain `{}`: {} atoms, {} actions\n",
                task.problem,
                task.domain,
                task.atoms.len(),
                task.actions.len()
            ));
            s.push_str(&format!(
                "solved:           {}\n",
                if r.solved { "yes" } else { "no" }
            ));
            s.push_str(&format!(
                "goal probability: {} ({})\n",
                probability(r.goal_probability),
                if r.exact {
                    "exact, over the policy's reachable graph".to_string()
                } else {
                    format!("estimated from the {} rounds", r.estimated_from)
                }
            ));
            s.push_str(&format!(
                "search:           {} with h_{}, {} in {:.2} s, {} states\n",
                r.algorithm.name(),
                r.heuristic.name(),
                if r.converged {
                    "converged"
                } else {
                    "stopped at the time limit"
                },
                r.time.as_secs_f64(),
                r.states
            ));
            if let Some(p) = o.goal_probability_within_turns {
                s.push_str(&format!(
                    "within {} turns: {} (exact{})\n",
                    o.rounds.turn_limit,
                    probability(p),
                    if o.turn_aware {
                        "; the rounds follow the finite-horizon optimum, whose actions depend on the turns left"
                    } else {
                        ", the search's policy"
                    }
                ));
            }
            let mt = o
                .rounds
                .mean_turns
                .map(|m| format!(", {m:.1} turns on average"))
                .unwrap_or_default();
            s.push_str(&format!(
                "rounds:           {} of {} reached the goal (turn limit {}){}\n",
                o.rounds.reached_goal, o.rounds.rounds, o.rounds.turn_limit, mt
            ));
            if o.replans > 0 {
                s.push_str(&format!(
                    "replanned:        {} deterministic searches\n",
                    o.replans
                ));
            }
            s.push_str(&format!(
                "time:             {:.2} s{}, {} units of planner work{}\n",
                o.time.as_secs_f64(),
                o.cpu
                    .map(|c| format!(" ({:.2} s CPU)", c.as_secs_f64()))
                    .unwrap_or_default(),
                o.work,
                if o.time_capped {
                    " (stopped by the time cap before the work was done: depends on this machine)"
                } else {
                    ""
                }
            ));
            s.push_str(&format!(
                "plan (the most likely run, {} steps):\n",
                plan.len()
            ));
            for a in plan {
                s.push_str(a);
                s.push('\n');
            }
            s
        }
    }
}

fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// Reads and grounds PPDDL files, reporting diagnostics (None then).
pub fn load(files: &[PathBuf], format: Format) -> Result<(SourceMap, Task), u8> {
    let mut map = SourceMap::new();
    let mut ids = Vec::new();
    for f in files {
        match map.read(f) {
            Ok(id) => ids.push(id),
            Err(e) => return Err(super::fail(e)),
        }
    }
    match crate::ppddl::load_task(&map, &ids) {
        Ok(t) => Ok((map, t)),
        Err(d) => {
            report(&map, &d, format);
            Err(1)
        }
    }
}

/// The flags that apply to a world only, with whether each was given.
fn world_only(a: &Args) -> [(&'static str, bool); 4] {
    [
        ("--trace", a.trace.is_some()),
        ("--from-experience", a.from_experience.is_some()),
        ("--rollouts", a.rollouts.is_some()),
        ("--refine", a.refine.is_some()),
    ]
}

/// The flags that apply to PPDDL files only, with whether each was given.
fn ppddl_only(a: &Args) -> [(&'static str, bool); 5] {
    [
        ("--algorithm", a.algorithm.is_some()),
        ("--heuristic", a.heuristic.is_some()),
        ("--rounds", a.rounds.is_some()),
        ("--dead-end-penalty", a.dead_end_penalty.is_some()),
        ("--avoid-dead-ends", a.avoid_dead_ends),
    ]
}

/// The flags given among `flags`, with the verb: "`--a` applies", "`--a`, `--b` apply".
fn given(flags: &[(&str, bool)]) -> Option<String> {
    let on: Vec<String> = flags
        .iter()
        .filter(|f| f.1)
        .map(|f| format!("`{}`", f.0))
        .collect();
    match on.len() {
        0 => None,
        1 => Some(format!("{} applies", on[0])),
        _ => Some(format!("{} apply", on.join(", "))),
    }
}

/// Runs `tsc plan` on PPDDL files or on a world; returns the exit code.
pub fn run(args: Args) -> u8 {
    if args.files.len() == 1 && super::input_kind(&args.files[0]) == super::InputKind::World {
        if let Some(flags) = given(&ppddl_only(&args)) {
            return super::usage(format!(
                "{flags} to PPDDL files only, not to a world (`{}`)",
                args.files[0].display()
            ));
        }
        let (save, dot, trace) = (
            args.save_plan.as_deref(),
            args.emit_policy.as_deref(),
            args.trace.as_deref(),
        );
        let outputs: Vec<_> = [save, dot, trace]
            .into_iter()
            .flatten()
            .map(|p| (p, super::output::Kind::File))
            .collect();
        if let Err(code) = super::check_outputs(&[&args.files[0]], &outputs) {
            return code;
        }
        return super::plan_world::run(&super::plan_world::WorldArgs {
            world: &args.files[0],
            rollouts: args.rollouts.unwrap_or(ROLLOUTS),
            seed: args.seed,
            format: args.format,
            time_limit: args.time_limit,
            max_options: args.turns,
            trace,
            refine: args.refine.unwrap_or(REFINE),
            save_plan: save,
            emit_policy: dot,
            from_experience: args.from_experience.as_deref(),
        });
    }
    if let Err(code) = super::expect_ppddl(&args.files, "plan") {
        return code;
    }
    if let Some(flags) = given(&world_only(&args)) {
        return super::usage(format!(
            "{flags} to a world (`tsc plan WORLD.tw`) only, not to PPDDL files"
        ));
    }
    let inputs: Vec<&std::path::Path> = args.files.iter().map(|p| p.as_path()).collect();
    let outputs: Vec<_> = [args.save_plan.as_deref(), args.emit_policy.as_deref()]
        .into_iter()
        .flatten()
        .map(|p| (p, super::output::Kind::File))
        .collect();
    if let Err(code) = super::check_outputs(&inputs, &outputs) {
        return code;
    }
    let (_map, task) = match load(&args.files, args.format) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let mut opts = Options::from_args(&args);
    // With a server: connect first (as mGPT does: its clock runs from the session's start),
    // then plan for its rounds and turn limit.
    let mut client = None;
    if let Some(addr) = &args.server {
        let stream = match std::net::TcpStream::connect(addr) {
            Ok(s) => s,
            Err(e) => return super::fail(format!("cannot connect to the server {addr}: {e}")),
        };
        let _ = stream.set_nodelay(true);
        match crate::plan::ippc::Client::connect(stream, &task.problem, &args.client_name) {
            Ok(c) => {
                opts.rounds = c.rounds;
                opts.turns = c.turns;
                client = Some(c);
            }
            Err(e) => return super::fail(format!("the server {addr}: {e}")),
        }
    }
    let reporter = super::progress::Reporter::new();
    let progress = |stage: &str, done: usize, total: usize| reporter.update(stage, done, total);
    let mut score: Option<Result<crate::plan::ippc::ServerScore, String>> = None;
    let mut run_remote =
        |model: &crate::plan::model::Model,
         choose: &mut dyn FnMut(&crate::ppddl::task::State, usize) -> Option<usize>| {
            let Some(c) = client.as_mut() else {
                return RoundsReport::default();
            };
            match c.play(model, choose) {
                Ok((rep, s)) => {
                    score = Some(Ok(s));
                    rep
                }
                Err(e) => {
                    score = Some(Err(e.to_string()));
                    RoundsReport::default()
                }
            }
        };
    let remote: Option<Runner> = if args.server.is_some() {
        Some(&mut run_remote)
    } else {
        None
    };
    let outcome = plan_task_with(&task, &opts, args.emit_policy.is_some(), &progress, remote);
    if opts.rounds > 0 {
        reporter.update("rounds", opts.rounds, opts.rounds);
    }
    reporter.finish();
    let solved = outcome.result.solved;
    if solved {
        let mut out = super::output::Outputs::new();
        if let (Some(path), Some(dot)) = (&args.emit_policy, &outcome.dot) {
            if let Err(e) = out.file(path, dot.as_bytes()) {
                return super::fail(e);
            }
        }
        if let Some(path) = &args.save_plan {
            let names = outcome
                .result
                .plan
                .iter()
                .map(|&a| task.actions[a].name.as_str());
            if let Err(e) = out.file(path, plan_text(names).as_bytes()) {
                return super::fail(e);
            }
        }
        if let Err(e) = out.commit() {
            return super::fail(e);
        }
    }
    print!("{}", render(&task, &outcome, args.format));
    if let (Some(addr), Some(score)) = (&args.server, score) {
        match score {
            Ok(s) => {
                let metric = s
                    .metric_average
                    .map_or(String::new(), |m| format!(", metric average {m}"));
                println!(
                    "server {addr}, session {}: {} of {} rounds reached the goal{metric}{}",
                    s.session,
                    s.successes,
                    s.rounds,
                    if s.errors > 0 {
                        format!(", {} actions rejected", s.errors)
                    } else {
                        String::new()
                    }
                );
            }
            Err(e) => return super::fail(format!("the session with {addr} broke off: {e}")),
        }
    }
    if solved {
        0
    } else {
        not_written(
            &[args.save_plan.as_deref(), args.emit_policy.as_deref()],
            "no plan reaches the goal",
        );
        1
    }
}

/// A plan file's text: one ground action a line, as `tsc validate` reads it.
pub fn plan_text<'a>(actions: impl IntoIterator<Item = &'a str>) -> String {
    let mut text = String::new();
    for a in actions {
        text.push_str(a);
        text.push('\n');
    }
    text
}

/// Says on stderr which of the asked-for files a failed run left as they were.
pub fn not_written(paths: &[Option<&std::path::Path>], why: &str) {
    for p in paths.iter().flatten() {
        eprintln!("note: `{}` was not written: {why}", p.display());
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_probability_prints_without_a_minus_zero() {
        assert_eq!(super::probability(-1e-17), "0.000000");
        assert_eq!(super::probability(-0.0), "0.000000");
        assert_eq!(super::probability(1.0 + 1e-15), "1.000000");
        assert_eq!(super::probability(0.8385), "0.838500");
    }
}
