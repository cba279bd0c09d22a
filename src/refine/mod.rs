//! Planning a compiled world and running the plan in the world; the refinement loop.
//!
//! Takes a world behind [`Env`] and its [`Compiled`] model; gives a [`WorldRun`]: the plan,
//! the model's goal probability and how often the world's own goal was reached when the
//! policy's options run in the world closed loop ([`run_in_world`]), with the places where the
//! model was wrong (its surprises). [`refine`] is the seed paper's future work, done: plan, run,
//! collect new experience aimed at the surprises (the surprising option again from the state
//! where it surprised, then a short walk of options from where it led), recompile from the
//! merged experience, and repeat until the model predicts the world or the rounds are spent.
//! Pure but for the planner's time limits; all randomness from the seed.

use crate::abstraction::closed_loop::{self, Binding, Step};
use crate::abstraction::pipeline::{self, CompileConfig, CompileError, Compiled};
use crate::abstraction::Progress;
use crate::discover::Opt;
use crate::explore::{can_start_set, Experience, InitiationSample, Transition};
use crate::plan::{spent_seconds, work, Budget, Planner, PlannerConfig, WORK_PER_SECOND};
use crate::ppddl::task::{State, Task};
use crate::rng::Rng;
use crate::sim::Env;
use std::cell::Cell;
use std::time::{Duration, Instant};

/// How a compiled world is planned and run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    /// Runs of the policy's options in the world, each from a reset.
    pub rollouts: usize,
    /// Seeds the planner and each rollout's stream.
    pub seed: u64,
    /// Seconds of planning in all: the first search, then every replan of the rollouts.
    pub time_limit: f64,
    /// Options one rollout may run at most.
    pub max_options: usize,
    /// Keep the first search's policy graph in dot ([`WorldRun::policy_dot`]).
    pub emit_policy: bool,
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            rollouts: 200,
            seed: 0,
            time_limit: 30.0,
            max_options: 200,
            emit_policy: false,
        }
    }
}

/// A place where the world did what the model did not foresee.
#[derive(Debug, Clone)]
pub struct Surprise<S> {
    /// The world's state before the option ran.
    pub state: S,
    /// The option (index into the compiled options).
    pub option: usize,
    /// The first surprise of its rollout: where the rollout left the model (what follows
    /// is often the agent lost in places the plan never meant to visit).
    pub first: bool,
}

/// What planning and running a compiled world gave.
#[derive(Debug, Clone)]
pub struct WorldRun<S> {
    /// The plan of the most likely successful run, one action name each.
    pub plan: Vec<String>,
    /// The same plan, as the task's ground actions.
    pub plan_actions: Vec<usize>,
    /// The first search's policy graph in dot, when [`RunConfig::emit_policy`] asked for it.
    pub policy_dot: Option<String>,
    /// The first search's policy reaches the goal with positive probability in the model.
    pub solved: bool,
    /// The model's probability that the first search's policy reaches the goal.
    pub goal_probability: f64,
    /// Whether `goal_probability` is exact (else estimated from simulated rounds).
    pub exact: bool,
    /// Rollouts run in the world.
    pub rollouts: usize,
    /// Rollouts that reached the world's goal.
    pub successes: usize,
    /// Rollouts that started after the run's planning budget was spent and missed the goal:
    /// they acted on what had been planned by then, so that their failure says how long the
    /// search ran, not what the model knows (a success says what it says).
    pub starved: usize,
    /// Options run over all rollouts.
    pub options: usize,
    /// Times an observation was read afresh.
    pub rereads: usize,
    /// Wall-clock seconds of building the planner and the first search.
    pub plan_s: f64,
    /// Seconds of the time limit the rollouts' replans spent (within what the first search left
    /// of it), counted in work ([`crate::plan::work`]) at [`WORK_PER_SECOND`].
    pub replan_s: f64,
    /// Seconds of the time limit the first search and the replans spent, counted in work.
    pub budget_s: f64,
    /// Units of planner work, first search and replans.
    pub work: u64,
    /// Some budget stopped on its time cap before its work was done: the run depends on the
    /// machine's speed (on this project's machine the work runs out first).
    pub time_capped: bool,
    /// Wall-clock seconds of the rollouts, their replans included.
    pub run_s: f64,
    /// Every surprise of every rollout, in order.
    pub surprises: Vec<Surprise<S>>,
    /// Per task action the rollouts ran: its runs, how many could not start in the world, how
    /// many surprised the model otherwise (an outcome it does not have, or an unlikely one
    /// repeated); in action order.
    pub tally: Vec<ActionTally>,
}

/// What the rollouts' runs of one task action did (see [`WorldRun::tally`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ActionTally {
    /// The task action (index into the task's actions).
    pub action: usize,
    /// Its runs in all the rollouts.
    pub runs: usize,
    /// Runs whose option could not start in the world where the model said it could.
    pub could_not_start: usize,
    /// Runs that started and then surprised the model.
    pub surprised: usize,
    /// Rollouts in which this action's run was the first the world contradicted (where
    /// the rollout left the model; what follows is often the policy going round the
    /// consequences).
    pub first: usize,
}

/// The model's goal probability against the world's rollouts, when they disagree beyond
/// chance and by more than [`DISAGREE_GAP`]: the model is then wrong for this world
/// (see [`WorldRun::disagreement`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Disagreement {
    /// The model's goal probability.
    pub model: f64,
    /// Rollouts that reached the goal, of `judged`.
    pub successes: usize,
    /// Rollouts judged (those that had planning time left).
    pub judged: usize,
    /// The chance of a count this far out (on its side) if the model were right.
    pub chance: f64,
}

/// The chance below which a rollout count counts as refuting the model's goal probability.
pub const DISAGREE_CHANCE: f64 = 1e-3;

/// The least gap between the model's goal probability and the world's success rate that is
/// reported, however many rollouts make a smaller one significant.
pub const DISAGREE_GAP: f64 = 0.1;

/// The chance of `k` or a count further out on its side, in `n` draws at probability `p`:
/// P(X ≤ k) when `k` is below the mean n·p, P(X ≥ k) otherwise (summed in logarithms, so
/// that a thousand rollouts do not underflow a term).
pub fn binomial_tail(p: f64, k: usize, n: usize) -> f64 {
    let p = p.clamp(0.0, 1.0);
    if n == 0 {
        return 1.0;
    }
    let (lo, hi) = if (k as f64) < n as f64 * p {
        (0, k)
    } else {
        (k, n)
    };
    let mut ln_fact = vec![0.0f64; n + 1];
    for i in 1..=n {
        ln_fact[i] = ln_fact[i - 1] + (i as f64).ln();
    }
    let term = |i: usize| -> f64 {
        // p^i (1 - p)^(n - i), with 0^0 = 1.
        let a = if i == 0 { 0.0 } else { i as f64 * p.ln() };
        let b = if i == n {
            0.0
        } else {
            (n - i) as f64 * (1.0 - p).ln()
        };
        (ln_fact[n] - ln_fact[i] - ln_fact[n - i] + a + b).exp()
    };
    (lo..=hi).map(term).sum::<f64>().min(1.0)
}

impl<S> WorldRun<S> {
    /// The share of rollouts that reached the goal (0 without rollouts).
    pub fn success_rate(&self) -> f64 {
        if self.rollouts == 0 {
            0.0
        } else {
            self.successes as f64 / self.rollouts as f64
        }
    }

    /// The success rate over the rollouts that were not [`WorldRun::starved`]: what a
    /// refinement round judges its model by (0 when every one was).
    pub fn judged_success_rate(&self) -> f64 {
        let judged = self.judged();
        if judged == 0 {
            0.0
        } else {
            self.successes as f64 / judged as f64
        }
    }
    /// The rollouts that were not [`WorldRun::starved`] (a refinement round and
    /// [`WorldRun::disagreement`] judge the model by these).
    pub fn judged(&self) -> usize {
        self.rollouts - self.starved
    }

    /// Whether the world refutes the model: the judged rollouts' successes lie where the
    /// model's goal probability puts them with a chance below [`DISAGREE_CHANCE`], and the
    /// rate differs from it by more than [`DISAGREE_GAP`]. `None` when they agree (or no
    /// rollout was judged).
    pub fn disagreement(&self) -> Option<Disagreement> {
        let judged = self.judged();
        if judged == 0 || !self.solved {
            return None;
        }
        let model = self.goal_probability.clamp(0.0, 1.0);
        let chance = binomial_tail(model, self.successes, judged);
        let gap = (self.judged_success_rate() - model).abs();
        (chance < DISAGREE_CHANCE && gap > DISAGREE_GAP).then_some(Disagreement {
            model,
            successes: self.successes,
            judged,
            chance,
        })
    }

    /// The actions of [`WorldRun::tally`] that the world contradicted most: by the rollouts
    /// in which they were the first contradicted, then by runs that could not start or
    /// surprised (then in action order), at most `n`.
    pub fn most_refuted(&self, n: usize) -> Vec<&ActionTally> {
        let mut t: Vec<&ActionTally> = self
            .tally
            .iter()
            .filter(|t| t.could_not_start + t.surprised > 0)
            .collect();
        t.sort_by_key(|t| std::cmp::Reverse((t.first, t.could_not_start + t.surprised)));
        t.truncate(n);
        t
    }

    /// Options run per rollout, on average (0 without rollouts).
    pub fn mean_options(&self) -> f64 {
        if self.rollouts == 0 {
            0.0
        } else {
            self.options as f64 / self.rollouts as f64
        }
    }
}

/// The grounded task of a compiled world's emitted domain and problem.
pub fn ground(
    c: &Compiled,
) -> Result<Task, (crate::diag::SourceMap, Vec<crate::diag::Diagnostic>)> {
    let mut map = crate::diag::SourceMap::new();
    let fd = map.add("domain.ppddl", c.emitted.domain.clone());
    let fp = map.add("problem.ppddl", c.emitted.problem.clone());
    crate::ppddl::load_task(&map, &[fd, fp]).map_err(|d| (map, d))
}

/// Surprises a rollout replans around at most.
const MAX_SURPRISES: usize = 64;

/// Seconds one replan of a rollout may take at most.
const REPLAN_SECONDS: f64 = 0.5;

/// The most states of a policy graph in dot (as `tsc plan DOMAIN PROBLEM --emit-policy`).
const DOT_STATES: usize = 2000;

/// Plans the task of `c` and runs the policy's options in the world for `cfg.rollouts`
/// rollouts (each with its own stream of the seed), replanning around surprises. `observe`
/// sees every option run: (rollout, step); `finished` every rollout's end.
#[expect(clippy::expect_used, reason = "set the line before")]
pub fn run_in_world<E: Env>(
    env: &E,
    c: &Compiled,
    task: &Task,
    cfg: &RunConfig,
    observe: &mut dyn FnMut(usize, &Step<E::State>),
    finished: &mut dyn FnMut(usize, &closed_loop::Rollout),
) -> WorldRun<E::State> {
    let t1 = Instant::now();
    work::take_capped();
    let w1 = work::done();
    let config = PlannerConfig {
        seed: cfg.seed,
        time_limit: Some(Duration::from_secs_f64(cfg.time_limit.max(0.0))),
        work_rate: Some(WORK_PER_SECOND),
        search_unsolved: true,
        ..PlannerConfig::default()
    };
    // The whole run's budget: the first search's own is the same, and what it leaves pays
    // for the rollouts' replans, counted in work so that the rollouts do the same on any
    // machine. The time limit caps the planning time itself (the first search and each
    // replan, not the world's simulation between them).
    let total = match config.work_rate {
        Some(r) => Budget::work_only(config.time_limit, r),
        None => Budget::new(config.time_limit),
    };
    let clock = || crate::plan::cpu_time().unwrap_or_else(|| t1.elapsed());
    let c1 = clock();
    let mut planner = Planner::new(task, &config);
    // One cache of heuristic values for the run: the rollouts' replanners forbid actions with
    // negative conditions, which the relaxation drops, so every planner here has its values.
    let cache = crate::plan::heuristic::Cache::new(config.heuristic);
    planner.share_heuristic(&cache);
    let result = planner.solve_starts(&task.init);
    let plan_s = t1.elapsed().as_secs_f64();
    let mut time_left =
        Duration::from_secs_f64(cfg.time_limit.max(0.0)).saturating_sub(clock() - c1);
    let w_replans = work::done();
    let plan: Vec<String> = result
        .plan
        .iter()
        .map(|&i| task.actions[i].bare_name().to_string())
        .collect();
    let policy_dot = cfg.emit_policy.then(|| {
        crate::plan::policy::to_dot(&planner.model, &result.policy, &task.init, DOT_STATES)
    });
    let binding = Binding::new(c, task);
    let t2 = Instant::now();
    let mut run = WorldRun {
        plan,
        plan_actions: result.plan.clone(),
        policy_dot,
        solved: result.solved,
        goal_probability: result.goal_probability,
        exact: result.exact,
        rollouts: cfg.rollouts,
        successes: 0,
        starved: 0,
        options: 0,
        rereads: 0,
        plan_s,
        replan_s: 0.0,
        budget_s: 0.0,
        work: 0,
        time_capped: false,
        run_s: 0.0,
        surprises: Vec::new(),
        tally: Vec::new(),
    };
    let tally: std::cell::RefCell<std::collections::BTreeMap<usize, ActionTally>> =
        Default::default();
    // One action's run, or a choice of the policy whose option could not start (`cannot`),
    // or whose run surprised the model, in the tally; `contradicted`: whether the rollout
    // has left the model already.
    let count =
        |action: usize, ran: bool, cannot: bool, surprise: bool, contradicted: &Cell<bool>| {
            let mut tally = tally.borrow_mut();
            let t = tally.entry(action).or_insert(ActionTally {
                action,
                runs: 0,
                could_not_start: 0,
                surprised: 0,
                first: 0,
            });
            t.runs += usize::from(ran);
            if cannot {
                t.could_not_start += 1;
            } else if surprise {
                t.surprised += 1;
            }
            if (cannot || surprise) && !contradicted.get() {
                contradicted.set(true);
                t.first += 1;
            }
        };
    let step_cap = crate::discover::DEFAULT_STEP_CAP;
    for r in 0..cfg.rollouts {
        let mut rng = crate::rng::stream(cfg.seed, crate::rng::Stream::Rollout(r));
        let starved = total.expired();
        // Replanning around surprises: the task with each surprising action forbidden in
        // the abstract state where it surprised ([`Planner::forbidding`]).
        let mut replanner: Option<(usize, Planner)> = None;
        // The rollout's surprises and, interleaved in the order they happened, the
        // (abstract state, action) pairs the policy chose whose option could not start in the
        // world there: planned around like surprises, or the fallback below may go round in a
        // cycle of abstract states back to the one the policy is stuck in.
        let mut all: Vec<(State, usize)> = Vec::new();
        let mut seen = 0usize;
        let contradicted = Cell::new(false);
        let mut act =
            |s: &State, startable: &dyn Fn(usize) -> bool, surprises: &[(State, usize)]| {
                all.extend(surprises[seen..].iter().cloned());
                seen = surprises.len();
                let a = loop {
                    let c = clock();
                    let replan = Duration::from_secs_f64(REPLAN_SECONDS);
                    // The cap is a safety net: four times the replan's work at the rate.
                    let budget = total.slice(replan).capped((replan * 4).min(time_left));
                    let k = all.len().min(MAX_SURPRISES);
                    let a = if k == 0 {
                        planner.act(s, &budget)
                    } else {
                        if replanner.as_ref().map(|r| r.0) != Some(k) {
                            replanner = Some((k, planner.forbidding(&all[..k])));
                        }
                        let p = &mut replanner.as_mut().expect("just set").1;
                        p.act(s, &budget)
                    };
                    time_left = time_left.saturating_sub(clock().saturating_sub(c));
                    match a {
                        Some(b) if !startable(b) && all.len() < MAX_SURPRISES => {
                            count(b, false, true, false, &contradicted);
                            all.push((s.clone(), b));
                        }
                        _ => break a,
                    }
                };
                if let Some(a) = a.filter(|&a| startable(a)) {
                    return Some(a);
                }
                // No choice that can start here: of the actions the model allows whose options
                // can, the one whose outcomes lead to the lowest expected cost-to-go.
                let mut best: Option<(f64, usize)> = None;
                for (i, action) in task.actions.iter().enumerate() {
                    if !action.applicable(s)
                        || !startable(i)
                        || all.iter().any(|(q, b)| q == s && *b == i)
                    {
                        continue;
                    }
                    let q: f64 = action
                        .outcomes(s)
                        .iter()
                        .map(|o| o.prob * planner.value(&[(1.0, o.apply(s))]))
                        .sum();
                    if best.is_none_or(|(b, _)| q < b) {
                        best = Some((q, i));
                    }
                }
                best.map(|(_, i)| i)
            };
        let surprises = &mut run.surprises;
        let mut first = true;
        let mut on_step = |step: &Step<E::State>| {
            let cannot = step.ended == crate::discover::Ended::CannotStart;
            count(
                step.action,
                true,
                cannot,
                step.surprise && !cannot,
                &contradicted,
            );
            if step.surprise {
                let op = binding.operator_of_action[step.action];
                let option =
                    c.model.partitioning.partitions[c.model.operators[op].partition].option;
                surprises.push(Surprise {
                    state: step.state_before.clone(),
                    option,
                    first,
                });
                first = false;
            }
            observe(r, step);
        };
        let out = closed_loop::rollout(
            env,
            c,
            task,
            &binding,
            &mut act,
            cfg.max_options,
            step_cap,
            &mut rng,
            &mut on_step,
        );
        finished(r, &out);
        run.successes += out.reached_goal as usize;
        run.starved += (starved && !out.reached_goal) as usize;
        run.options += out.options;
        run.rereads += out.reread;
    }
    run.tally = tally.into_inner().into_values().collect();
    run.run_s = t2.elapsed().as_secs_f64();
    run.replan_s = spent_seconds(config.work_rate, w_replans, t2);
    run.budget_s = spent_seconds(config.work_rate, w1, t1);
    run.work = work::done().wrapping_sub(w1);
    run.time_capped = work::take_capped();
    run
}

/// How the refinement loop spends its budget.
#[derive(Debug, Clone, PartialEq)]
pub struct RefineConfig {
    /// Rounds of plan, run, collect, recompile (0: none).
    pub rounds: usize,
    /// Rollouts of each round's run (the surprises come from them); by default
    /// [`rollouts_to_see`]`(tolerance, 0.05)`: 59.
    pub rollouts: usize,
    /// Distinct surprise places explored again per round, at most.
    pub places: usize,
    /// Runs of the surprising option from each place.
    pub repeats: usize,
    /// Options of the walk that follows each run.
    pub walk: usize,
    /// The loop stops when the model's goal probability is within this of the world's
    /// success rate, the success rate is at least `1 - tolerance`, and fewer options than
    /// rollouts surprised the model.
    pub tolerance: f64,
}

/// The rollouts a round needs so that a world reaching the goal in less than `1 - tolerance`
/// of them shows at least one failure with probability `1 - risk`: the least n with
/// `(1 - tolerance)^n <= risk`. At 20 (the default before), a world at 0.86 passed a probe
/// with no failure and no surprise one time in twenty (the twin vaults, seed 1: 20 of 20 in
/// the probe, 43 of 50 in the end).
pub fn rollouts_to_see(tolerance: f64, risk: f64) -> usize {
    if !(tolerance > 0.0 && tolerance < 1.0 && risk > 0.0 && risk < 1.0) {
        return 1;
    }
    (risk.ln() / (1.0 - tolerance).ln()).ceil().max(1.0) as usize
}

impl Default for RefineConfig {
    fn default() -> Self {
        let tolerance = 0.05;
        RefineConfig {
            rounds: 3,
            rollouts: rollouts_to_see(tolerance, 0.05),
            places: 40,
            repeats: 8,
            walk: 12,
            tolerance,
        }
    }
}

/// One round of the refinement loop, as reported.
#[derive(Debug, Clone, PartialEq)]
pub struct Round {
    /// 0 for the first compile.
    pub round: usize,
    /// Transitions added this round (0 in round 0).
    pub new_transitions: usize,
    /// Transitions of the experience the round's model was learned from.
    pub transitions: usize,
    /// Operators of the round's model.
    pub operators: usize,
    /// The round's model's goal probability (its probe's first search).
    pub goal_probability: f64,
    /// The probe's success rate over the rollouts not starved of planning time
    /// ([`WorldRun::judged_success_rate`]).
    pub world_success: f64,
    /// The probe's rollouts, those that reached the goal, and those that missed it having
    /// started after the probe's planning time was spent ([`WorldRun::starved`]).
    pub rollouts: usize,
    /// Of the probe's rollouts, those that reached the goal.
    pub successes: usize,
    /// Of the probe's rollouts, those that missed the goal starved of planning time.
    pub starved: usize,
    /// Surprises over the probe's rollouts.
    pub surprises: usize,
    /// Wall-clock seconds of the compile that gave the round's model.
    pub compile_s: f64,
}

/// `k` of `list`'s items spread evenly over it, in order (all of them when it has no more).
fn spread<T: Copy>(list: Vec<T>, k: usize) -> Vec<T> {
    let n = list.len();
    if n <= k {
        return list;
    }
    (0..k).map(|i| list[i * n / k]).collect()
}

/// New experience aimed at `surprises`: from each distinct place (at most `cfg.places`: the
/// rollouts' first surprises first, each kind evenly spread over its list), the surprising
/// option `cfg.repeats` times, each run followed by a walk of `cfg.walk` options chosen
/// uniformly among those that can start. Episodes are numbered from `first_episode`; each
/// place's state is also an initiation sample (where the model thought an option could start
/// and it could not, that is the evidence).
pub fn collect_at<E: Env>(
    env: &E,
    options: &[Opt],
    surprises: &[Surprise<E::State>],
    cfg: &RefineConfig,
    first_episode: u32,
    rng: &mut Rng,
) -> (Vec<Transition>, Vec<InitiationSample>) {
    // Distinct places, in order of first surprise: the places where a rollout first left
    // the model, then the others, each kind spread evenly over its list when there are more
    // than `cfg.places`. Random world 2004, seed 3: every rollout left the model at one
    // option run mid-fall, then walked to and fro where it landed, 9 surprises for each
    // first one; spread over all of them, the 40 places held 4 first ones, whose runs did
    // not outweigh the experience that misled the precondition.
    let distinct = |first: bool| {
        let mut out: Vec<&Surprise<E::State>> = Vec::new();
        for s in surprises.iter().filter(|s| s.first == first) {
            if !out
                .iter()
                .any(|p| p.option == s.option && p.state == s.state)
            {
                out.push(s);
            }
        }
        out
    };
    let mut places = distinct(true);
    let mut later = distinct(false);
    later.retain(|s| {
        !places
            .iter()
            .any(|p| p.option == s.option && p.state == s.state)
    });
    places = spread(places, cfg.places);
    let left = cfg.places - places.len();
    places.extend(spread(later, left));
    let mut transitions = Vec::new();
    let mut initiation = Vec::new();
    let mut obs = Vec::new();
    let mut episode = first_episode;
    for p in places.iter().take(cfg.places) {
        for _ in 0..cfg.repeats.max(1) {
            let mut s = p.state.clone();
            let mut step = 0u32;
            let mut o = p.option;
            loop {
                env.observe(&s, &mut obs);
                let can = can_start_set(env, options, &s);
                initiation.push(InitiationSample {
                    episode,
                    step,
                    state: obs.clone(),
                    can_start: can,
                });
                if can & (1u64 << o) == 0 {
                    break;
                }
                let t = crate::explore::run_option(
                    env,
                    options,
                    o,
                    &mut s,
                    &mut obs,
                    (episode, step),
                    crate::discover::DEFAULT_STEP_CAP,
                    rng,
                );
                let next_can = t.next_can_start;
                transitions.push(t);
                step += 1;
                if step as usize > cfg.walk || next_can == 0 {
                    break;
                }
                o = crate::explore::pick(next_can, rng);
            }
            episode = episode.saturating_add(1);
        }
    }
    (transitions, initiation)
}

/// What the refinement loop gave: the model kept and every round.
pub struct Refined {
    /// The model kept.
    pub compiled: Compiled,
    /// Its grounded task.
    pub task: Task,
    /// Every round, in order.
    pub rounds: Vec<Round>,
    /// Seconds of the time limit the rounds' planning spent (at most half of it), counted in
    /// work ([`WorldRun::budget_s`]).
    pub planning_s: f64,
    /// Some round's planning stopped on its time cap ([`WorldRun::time_capped`]).
    pub time_capped: bool,
}

/// Why the refinement loop stopped without a model.
#[derive(Debug)]
pub enum RefineError {
    /// The compile, or a round's recompile, failed.
    Compile(CompileError),
    /// The emitted domain does not ground: a bug of the pass.
    Ground(crate::diag::SourceMap, Vec<crate::diag::Diagnostic>),
}

/// The start states of `more`'s episodes join `exp`'s (its transitions and initiation
/// samples the caller adds, renumbered); the hidden starts only when both have one for every
/// transition, else none.
fn join_episodes(exp: &mut Experience, more: &Experience) {
    exp.starts.extend(more.starts.iter().cloned());
    if exp.hidden.starts.len() == exp.transitions.len()
        && more.hidden.starts.len() == more.transitions.len()
    {
        exp.hidden.starts.extend(more.hidden.starts.iter().cloned());
    } else {
        exp.hidden.starts.clear();
    }
}

/// Compiles `env` (or learns from `experience`), then refines it for up to `rcfg.rounds`
/// rounds (the caller runs the model kept with [`run_in_world`]). Each round plans and runs
/// `rcfg.rollouts` rollouts, collects experience at their surprises ([`collect_at`]) and
/// recompiles from the merged experience. The model kept is the round's with the highest world
/// success less its gap to the model's goal probability (a model that reaches the goal and
/// says how often), then the fewest surprises;
/// the loop stops when the model predicts the world (see [`RefineConfig::tolerance`]) or
/// nothing surprised it.
#[allow(clippy::too_many_arguments)]
pub fn refine<E: Env + Sync>(
    env: &E,
    name: &str,
    names: &dyn crate::abstraction::naming::Describe,
    config: &CompileConfig,
    seed: u64,
    experience: Option<Experience>,
    rcfg: &RefineConfig,
    run: &RunConfig,
    progress: Progress,
) -> Result<Refined, RefineError> {
    let t0 = Instant::now();
    let mut compiled = pipeline::compile(env, name, names, config, seed, experience, progress)
        .map_err(RefineError::Compile)?;
    let mut compile_s = t0.elapsed().as_secs_f64();
    let mut task = ground(&compiled).map_err(|(m, d)| RefineError::Ground(m, d))?;
    let mut rounds: Vec<Round> = Vec::new();
    let mut rng = crate::rng::stream(seed, crate::rng::Stream::Refine);
    let mut best: Option<(Compiled, Task, f64, f64, usize)> = None;
    let mut added = 0usize;
    let mut round = 0usize;
    let mut planning_s = 0.0;
    let mut time_capped = false;
    let mut novelty_tried = compiled.explored_by == Some(pipeline::Strategy::Novelty);
    while rcfg.rounds > 0 && round <= rcfg.rounds {
        // Each round is judged on rollouts of its own, apart from the final measurement's.
        // The rounds' runs share half of the time limit; the final run has the rest.
        let probe = RunConfig {
            rollouts: rcfg.rollouts,
            seed: seed.wrapping_add(1_000_003 * (round as u64 + 1)),
            time_limit: run.time_limit / (2.0 * (rcfg.rounds + 1) as f64),
            emit_policy: false,
            ..run.clone()
        };
        let stage = format!("probe {round}");
        let r = run_in_world(
            env,
            &compiled,
            &task,
            &probe,
            &mut |_, _| {},
            &mut |i, _| progress(&stage, i + 1, probe.rollouts),
        );
        planning_s += r.budget_s;
        time_capped |= r.time_capped;
        // Judged on the rollouts that had planning time: on the stock map a probe's share of
        // the limit ran out after 17 of its 59 rollouts, and the 42 after them, acting on the
        // policy as it was, failed; every round then read 0.000, and the model kept was the
        // one with the fewest surprises.
        let success = r.judged_success_rate();
        let gap = (r.goal_probability - success).abs();
        rounds.push(Round {
            round,
            new_transitions: added,
            transitions: compiled.experience.transitions.len(),
            operators: compiled.model.operators.len(),
            goal_probability: r.goal_probability,
            world_success: success,
            rollouts: r.rollouts,
            successes: r.successes,
            starved: r.starved,
            surprises: r.surprises.len(),
            compile_s,
        });
        let surprises = r.surprises.len();
        if best.as_ref().is_none_or(|(_, _, bs, bg, bn)| {
            (success - gap, -(surprises as f64)) > (*bs - *bg, -(*bn as f64))
        }) {
            best = Some((compiled.clone(), task.clone(), success, gap, surprises));
        }
        // Predicted: the goal as often as the model says, and on the way few options that
        // did what the model did not foresee (fewer than one a rollout).
        let predicted = success >= 1.0 - rcfg.tolerance
            && gap <= rcfg.tolerance
            && r.surprises.len() as f64 <= rcfg.tolerance * rcfg.rollouts as f64;
        // Lost: the model says the goal can be reached and no judged rollout reached it.
        // Where uniform exploration reached the goal seldom, the model can hold the way
        // there only as chance: on `oneway-drop.tw`, seed 6, the door past a one-way drop
        // opened in 8 of 365 runs (the bolt unlocked, once in 40,000 runs), a 0.008 outcome
        // the plans retried forever (model 1.0, world 0 of 50), and the surprises lie where
        // the door stayed shut. Novelty-seeking exploration (once) goes where uniform
        // exploration went seldom; its episodes join the experience.
        let judged = r.rollouts.saturating_sub(r.starved);
        let lost = judged > 0 && success == 0.0 && r.goal_probability > rcfg.tolerance;
        let seek = lost && !novelty_tried;
        if predicted || (r.surprises.is_empty() && !seek) || round == rcfg.rounds {
            break;
        }
        let mut exp = compiled.experience.clone();
        let first = exp
            .transitions
            .iter()
            .map(|t| t.episode)
            .chain(exp.initiation.iter().map(|i| i.episode))
            .max()
            .map_or(0, |e| e.saturating_add(1));
        let (ts, is) = if seek {
            novelty_tried = true;
            let (more, _) = pipeline::explore_by(
                env,
                &compiled.options,
                &config.explore,
                config.explore_batches,
                pipeline::Strategy::Novelty,
                seed,
            );
            join_episodes(&mut exp, &more);
            (more.transitions, more.initiation)
        } else {
            // Collect at the surprises, merge, recompile.
            collect_at(env, &compiled.options, &r.surprises, rcfg, first, &mut rng)
        };
        if ts.is_empty() {
            break;
        }
        added = ts.len();
        let renumber = |e: u32| if seek { e.saturating_add(first) } else { e };
        exp.transitions.extend(ts.into_iter().map(|mut t| {
            t.episode = renumber(t.episode);
            t
        }));
        exp.initiation.extend(is.into_iter().map(|mut i| {
            i.episode = renumber(i.episode);
            i
        }));
        crate::explore::change_masks(&mut exp, config.explore.change_tolerance);
        let t = Instant::now();
        let discovery = compiled.discovery.take();
        compiled = pipeline::compile(env, name, names, config, seed, Some(exp), progress)
            .map_err(RefineError::Compile)?;
        // The options are the first compile's: so is the run that found them.
        compiled.discovery = discovery;
        compile_s = t.elapsed().as_secs_f64();
        task = ground(&compiled).map_err(|(m, d)| RefineError::Ground(m, d))?;
        round += 1;
    }
    if let Some((c, t, ..)) = best {
        compiled = c;
        task = t;
    }
    Ok(Refined {
        compiled,
        task,
        rounds,
        planning_s,
        time_capped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_probe_has_enough_rollouts_to_see_a_failing_world_fail() {
        let n = rollouts_to_see(0.05, 0.05);
        assert_eq!(n, 59);
        // A world at 0.95 passes n rollouts without a failure at most 5 % of the time, and
        // n − 1 would not do.
        assert!(0.95f64.powi(n as i32) <= 0.05);
        assert!(0.95f64.powi(n as i32 - 1) > 0.05);
        assert_eq!(RefineConfig::default().rollouts, n);
        assert_eq!(rollouts_to_see(0.0, 0.05), 1);
    }

    /// A run whose planning time ran out after 17 rollouts (1 reached the goal), and of whose
    /// 42 rollouts after that 5 reached it: judged by the 22 that had the time or reached the
    /// goal without it, 6/22.
    #[test]
    fn rollouts_starved_of_planning_time_are_not_judged() {
        let mut run = run_of(1.0, 6, 59);
        run.starved = 37;
        assert!((run.judged_success_rate() - 6.0 / 22.0).abs() < 1e-12);
        assert!((run.success_rate() - 6.0 / 59.0).abs() < 1e-12);
        run.starved = 59;
        run.successes = 0;
        assert_eq!(run.judged_success_rate(), 0.0);
    }

    /// The tails against sums written out: n = 4, p = 0.5 (1, 4, 6, 4, 1 sixteenths); the
    /// certain model refuted by any miss; a count at the mean is no evidence.
    #[test]
    fn binomial_tails_sum_the_far_side() {
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(binomial_tail(0.5, 0, 4), 1.0 / 16.0));
        assert!(close(binomial_tail(0.5, 1, 4), 5.0 / 16.0));
        assert!(close(binomial_tail(0.5, 3, 4), 5.0 / 16.0));
        assert!(close(binomial_tail(0.5, 4, 4), 1.0 / 16.0));
        assert_eq!(binomial_tail(1.0, 19, 20), 0.0);
        assert_eq!(binomial_tail(1.0, 20, 20), 1.0);
        assert_eq!(binomial_tail(0.0, 0, 20), 1.0);
        assert!(close(binomial_tail(0.9, 0, 1000), 0.1f64.powi(1000)));
        assert!(binomial_tail(0.3, 300, 1000) > 0.5);
    }

    fn run_of(p: f64, successes: usize, rollouts: usize) -> WorldRun<()> {
        WorldRun {
            plan: Vec::new(),
            plan_actions: Vec::new(),
            policy_dot: None,
            solved: true,
            goal_probability: p,
            exact: true,
            rollouts,
            successes,
            starved: 0,
            options: 0,
            rereads: 0,
            plan_s: 0.0,
            replan_s: 0.0,
            budget_s: 0.0,
            work: 0,
            time_capped: false,
            run_s: 0.0,
            surprises: Vec::new(),
            tally: Vec::new(),
        }
    }

    /// A model at 1.0 with 0 of 20 in the world is refuted; at 0.98 with 48 of 50 it is not;
    /// 0.7 against 0.95 of 1000 is refuted, 0.9 against 0.95 of 1000 is beyond chance but
    /// within the gap; a model below the world is refuted too (0.2 against 20 of 20).
    #[test]
    fn the_world_refutes_a_model_beyond_chance_and_the_gap() {
        let d = run_of(1.0, 0, 20).disagreement().expect("refuted");
        assert_eq!((d.successes, d.judged), (0, 20));
        assert_eq!(d.chance, 0.0);
        assert!(run_of(0.98, 48, 50).disagreement().is_none());
        assert!(run_of(0.7, 950, 1000).disagreement().is_some());
        assert!(binomial_tail(0.9, 950, 1000) < DISAGREE_CHANCE);
        assert!(run_of(0.9, 950, 1000).disagreement().is_none());
        assert!(run_of(0.2, 20, 20).disagreement().is_some());
        let mut unsolved = run_of(1.0, 0, 20);
        unsolved.solved = false;
        assert!(unsolved.disagreement().is_none());
    }

    /// The first contradiction of a rollout ranks above the many that follow it.
    #[test]
    fn the_most_refuted_actions_come_first() {
        let mut run = run_of(1.0, 0, 20);
        let t = |action, runs, could_not_start, surprised, first| ActionTally {
            action,
            runs,
            could_not_start,
            surprised,
            first,
        };
        run.tally = vec![
            t(0, 40, 0, 0, 0),
            t(1, 20, 18, 0, 0),
            t(2, 30, 0, 19, 0),
            t(3, 5, 1, 1, 2),
        ];
        let top: Vec<usize> = run.most_refuted(2).iter().map(|t| t.action).collect();
        assert_eq!(top, vec![3, 2]);
        assert_eq!(run.most_refuted(10).len(), 3);
    }
}
