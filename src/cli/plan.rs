//! `tsc plan DOMAIN PROBLEM` (PPDDL) or `tsc plan WORLD` (compile, plan, run in the world).
//!
//! The PPDDL path: load and ground the task, search (LRTDP or iLAO*, within the time limit),
//! then run the policy for IPPC-style rounds on the model, replanning from any state the
//! search had not solved, and report. [`plan_task`] and [`render`] are the pieces a caller
//! with a task of its own (the world path) uses.

use super::{read_source, report, Format};
use crate::diag::SourceMap;
use crate::plan::{
    Algorithm, Budget, HeuristicKind, PlanResult, Planner, PlannerConfig, RoundsReport,
};
use crate::ppddl::task::Task;
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// PPDDL domain and problem files, or one `.tw` world
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// The search algorithm
    #[arg(long, value_enum, default_value_t = Algorithm::Lrtdp)]
    pub algorithm: Algorithm,
    /// The heuristic guiding the search
    #[arg(long, value_enum, default_value_t = HeuristicKind::Ff)]
    pub heuristic: HeuristicKind,
    /// Seconds for planning and the rounds together: CPU time where the system tells it; for a
    /// world (and with --deterministic) counted in planner work, capped at that much CPU time
    #[arg(long, default_value_t = 60.0, value_parser = parse_seconds)]
    pub time_limit: f64,
    /// Count the time limit in planner work rather than time (the same plan and rounds on any
    /// machine that does the work within the limit); always on for a world
    #[arg(long)]
    pub deterministic: bool,
    /// Rounds to run the policy for on the model, as the IPPC does
    #[arg(long, default_value_t = 30)]
    pub rounds: usize,
    /// The turn limit of a round
    #[arg(long, default_value_t = 200)]
    pub turns: usize,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// For a world: episodes to run the policy's options in the world itself
    #[arg(long, default_value_t = 200)]
    pub rollouts: usize,
    /// The cost of giving up in a dead end, in typical step costs (larger: the goal
    /// probability weighs more against the expected cost). Default: 1000, then, when the
    /// problem asks for the goal probability, a second search with 10^6 that is kept if it
    /// finds a higher one; given, the one penalty is used as it is
    #[arg(long, value_parser = parse_seconds)]
    pub dead_end_penalty: Option<f64>,
    /// Write the plan (the most likely run) to this file, one action a line, for `tsc validate`
    #[arg(long, value_name = "FILE")]
    pub save_plan: Option<PathBuf>,
    /// Write the policy graph to this file (Graphviz dot)
    #[arg(long, value_name = "FILE.dot")]
    pub emit_policy: Option<PathBuf>,
    /// For a world: write every option run in the world to this file, one JSON object a line
    /// (the symbols before and after, the action, how the option ended, the observation)
    #[arg(long, value_name = "FILE.jsonl")]
    pub trace: Option<PathBuf>,
    /// For a world: rounds of refinement before the final run (plan, run in the world, explore
    /// again where the model was wrong, recompile); 0 switches it off
    #[arg(long, default_value_t = 2, value_name = "N")]
    pub refine: usize,
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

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
    pub config: PlannerConfig,
    /// Planning and rounds together.
    pub time_limit: Duration,
    pub rounds: usize,
    pub turns: usize,
}

impl Options {
    pub fn from_args(a: &Args) -> Options {
        let time_limit = Duration::from_secs_f64(a.time_limit);
        Options {
            config: PlannerConfig {
                algorithm: a.algorithm,
                heuristic: a.heuristic,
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
                ..PlannerConfig::default()
            },
            time_limit,
            rounds: a.rounds,
            turns: a.turns,
        }
    }
}

/// A planning run: the search's result and the rounds.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub result: PlanResult,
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
    let t0 = Instant::now();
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
    let rounds = crate::plan::rounds::run_rounds_turns(
        &model,
        opts.rounds,
        opts.turns,
        opts.config.seed,
        |s, left| {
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
        },
    );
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
        match read_source(&mut map, f) {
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

pub fn run(args: Args) -> u8 {
    if args.files.len() == 1 && args.files[0].extension().is_some_and(|e| e == "tw") {
        return super::plan_world::run(&super::plan_world::WorldArgs {
            world: &args.files[0],
            rollouts: args.rollouts,
            seed: args.seed,
            format: args.format,
            time_limit: args.time_limit,
            max_options: args.turns,
            trace: args.trace.as_deref(),
            refine: args.refine,
        });
    }
    let (_map, task) = match load(&args.files, args.format) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let opts = Options::from_args(&args);
    let outcome = plan_task(&task, &opts, args.emit_policy.is_some());
    if let (Some(path), Some(dot)) = (&args.emit_policy, &outcome.dot) {
        if let Err(e) = std::fs::write(path, dot) {
            return super::fail(format!("cannot write `{}`: {e}", path.display()));
        }
    }
    if let Some(path) = &args.save_plan {
        let mut text = String::new();
        for &a in &outcome.result.plan {
            text.push_str(&task.actions[a].name);
            text.push('\n');
        }
        if let Err(e) = std::fs::write(path, text) {
            return super::fail(format!("cannot write `{}`: {e}", path.display()));
        }
    }
    print!("{}", render(&task, &outcome, args.format));
    if outcome.result.solved {
        0
    } else {
        1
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
