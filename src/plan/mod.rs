//! The bundled probabilistic planner and the plan validator.
//!
//! Takes: a grounded [`Task`] (`crate::ppddl::task`). Gives: a [`Policy`] over the states the
//! search reached, the probability that it reaches the goal (exact when the search converged
//! and the policy's reachable graph is small enough, else estimated from simulated rounds, and
//! it says which), the plan of its most likely run, IPPC-style rounds ([`run_rounds`]) and the
//! validation of a plan against the model ([`validate()`]). Time limits count CPU time
//! ([`cpu_time`]).
//!
//! Follows mGPT (Bonet & Geffner, JAIR 24, 2005): heuristics over the all-outcomes
//! determinisation ([`heuristic`]: h_max, h_add, h_ff) guiding LRTDP ([`lrtdp`], the
//! default) or improved LAO* ([`ilao`]), over a stochastic shortest path with a finite
//! dead-end penalty ([`space`]) so that the goal probability comes first and the expected
//! cost (steps, or negated rewards under `(:metric maximize (reward))`) second. Where they
//! do not converge in time, [`Planner::act`] determinises and replans ([`replan`],
//! FF-Replan style), which is also an algorithm of its own.

pub mod heuristic;
pub mod horizon;
pub mod ilao;
pub mod ippc;
pub mod lrtdp;
pub mod model;
pub mod policy;
pub mod replan;
pub mod rounds;
pub mod space;
pub mod validate;

pub use heuristic::HeuristicKind;
pub use policy::Policy;
pub use rounds::{run_rounds, RoundsReport};
pub use validate::{validate, Failure, FailureKind, Validation};

use crate::ppddl::task::{State, Task};
use model::Model;
use space::Space;
use std::time::{Duration, Instant};

/// The search algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    /// Labeled RTDP (mGPT's default).
    Lrtdp,
    /// Improved LAO*.
    Ilao,
    /// Determinise (all outcomes) and replan, FF-Replan style.
    Replan,
}

impl Algorithm {
    /// The name the command line and reports use.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Lrtdp => "lrtdp",
            Algorithm::Ilao => "ilao",
            Algorithm::Replan => "replan",
        }
    }
}

/// How the planner searches.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerConfig {
    /// The search algorithm.
    pub algorithm: Algorithm,
    /// The heuristic (over the all-outcomes determinisation) that guides the search.
    pub heuristic: HeuristicKind,
    /// Limit of one search, in CPU time where the system tells it ([`cpu_time`]), else
    /// wall-clock time (None: until converged).
    pub time_limit: Option<Duration>,
    /// Seeds the trials' sampling and the simulated rounds.
    pub seed: u64,
    /// Convergence threshold on Bellman residuals, relative to the typical step cost.
    pub epsilon: f64,
    /// The cost of giving up (a dead end), in typical step costs.
    pub dead_end_penalty: f64,
    /// The longest LRTDP trial.
    pub max_trial_depth: usize,
    /// The largest policy graph evaluated exactly.
    pub exact_limit: usize,
    /// Simulated rounds (and their turn limit) when the policy graph is too large.
    pub estimate_rounds: usize,
    /// The turn limit of each of those rounds.
    pub estimate_turns: usize,
    /// When LRTDP or iLAO* could not solve a state in time, act by determinising and
    /// replanning there instead of following unconverged values.
    pub fallback: bool,
    /// With `fallback`: in a state the search has not labelled solved, search from it within
    /// half the budget first, and replan only when that search does not label it solved; after
    /// the first such search that does not, replan at once (the model is too large). Off by
    /// default; the world's rollouts set it ([`crate::refine::run_in_world`]): their models
    /// are small (a learned domain's reachable states number in the thousands), and the
    /// replanner's greedy paths there chase unlikely outcomes (the stock map, seed 19: at a
    /// lever, a path through the 6 % outcome of a pull that the 83 % one undid, retried until
    /// the rollout's 200 options ran out, in 5 of 50 rollouts).
    pub search_unsolved: bool,
    /// With `fallback`: leave a replanned action that leads to a known dead end more likely
    /// than the greedy action does ([`REFUTE_SHARE`]) for the greedy action. Off by default
    /// (`tsc plan --avoid-dead-ends` sets it): it saves the rounds from the triangle
    /// tireworld's short road and costs them on exploding blocksworld, whose unconverged
    /// greedy choices fare worse than the replanned path (README, section Planner).
    pub avoid_dead_ends: bool,
    /// Under the goal-probability metric, after converging with `dead_end_penalty`, search
    /// again with this (larger) penalty, in typical step costs, and keep the result if it
    /// converges to a higher goal probability (None: do not). A penalty `D` lets the search
    /// trade probability for steps: a policy can lose up to `C / D` of the largest goal
    /// probability, `C` being the expected steps of the best policy that reaches it, so the
    /// second search brings the loss down by a factor of `probability_first / dead_end_penalty`.
    pub probability_first: Option<f64>,
    /// Count the budgets' [`work`] at this many units a second of `time_limit`, the time limit
    /// then only a cap (None: budgets of time alone). Counted budgets give the same plans on
    /// any machine and load.
    pub work_rate: Option<f64>,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        PlannerConfig {
            algorithm: Algorithm::Lrtdp,
            heuristic: HeuristicKind::Ff,
            time_limit: Some(Duration::from_secs(60)),
            seed: 0,
            epsilon: 1e-4,
            dead_end_penalty: 1000.0,
            max_trial_depth: 2000,
            exact_limit: 200_000,
            estimate_rounds: 1000,
            estimate_turns: 1000,
            fallback: true,
            search_unsolved: false,
            avoid_dead_ends: false,
            probability_first: Some(1e6),
            work_rate: None,
        }
    }
}

/// The most states the search for the most likely successful run may take.
const PLAN_SEARCH_LIMIT: usize = 20_000;

/// How much more likely than the greedy action's the replanner's action must be to lead
/// to a known dead end, in an unsolved state, for the rounds to leave it ([`Planner::act`]).
pub const REFUTE_SHARE: f64 = 0.05;

/// The CPU time this thread has run (Linux: `/proc/thread-self/schedstat`), when readable.
/// Time limits count it rather than the wall clock, so that a machine shared with other jobs
/// gives the planner the same amount of work as an idle one.
pub fn cpu_time() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}

#[derive(Debug, Clone, Copy)]
enum Mark {
    Cpu(Duration),
    Wall(Instant),
}

impl Mark {
    fn now(cpu: bool) -> Mark {
        match cpu.then(cpu_time).flatten() {
            Some(c) => Mark::Cpu(c),
            None => Mark::Wall(Instant::now()),
        }
    }

    fn left_until(self) -> Duration {
        match self {
            Mark::Cpu(end) => end.saturating_sub(cpu_time().unwrap_or(end)),
            Mark::Wall(end) => end.saturating_duration_since(Instant::now()),
        }
    }
}

/// The planner's work, counted on each thread in units that follow its CPU time: a candidate
/// action tested, an outcome generated, a successor weighed in a backup, an atom or operator
/// the heuristic settles. Budgets that count it ([`Budget::counted`]) stop after the same work
/// on every machine and every load, so the plans they give depend on the seed alone.
pub mod work {
    use std::cell::Cell;

    thread_local! {
        static DONE: Cell<u64> = const { Cell::new(0) };
        static CAPPED: Cell<bool> = const { Cell::new(false) };
    }

    /// Counts `n` units of work on this thread.
    #[inline]
    pub fn add(n: u64) {
        DONE.with(|d| d.set(d.get().wrapping_add(n)));
    }

    /// The weight of each kind of step, in units (a unit is about half a nanosecond of the
    /// reference machine), from a one-off least-squares fit (with per-kind counters not kept
    /// in the code) to the CPU time of 35 searches of the IPPC-2006 corpus and learned
    /// domains. What the rate comes to can be checked with `tsc plan DOMAIN PROBLEM
    /// --deterministic --time-limit 3`, which prints the units and the CPU time: 3.0e9 units
    /// in 1.0–1.7 s of CPU on zenotravel p10, blocksworld p13 and schedule p13.
    pub mod weight {
        /// An element of a linear scan (the heuristic's per-search reset, FF's helpful actions).
        pub const SCAN: u64 = 15;
        /// A heap pop or an operator update of the heuristic's Dijkstra; a relaxed plan step.
        pub const SETTLE: u64 = 3;
        /// A candidate action whose precondition is tested.
        pub const TEST: u64 = 1;
        /// An outcome generated (a successor state built and looked up).
        pub const OUTCOME: u64 = 800;
        /// A successor weighed in a Bellman backup.
        pub const WEIGH: u64 = 85;
        /// A successor weighed in one turn of the finite-horizon value iteration.
        pub const SWEEP: u64 = 10;
        /// A ground action of a planner built (its model and relaxation), from one timing of
        /// a learned twin-vault domain (about 2.8 ms for its 2548 actions).
        pub const BUILD: u64 = 2400;
        /// A heuristic value looked up in, or entered into, a shared cache
        /// ([`super::super::heuristic::Cache`]): a state hashed and compared or cloned, about
        /// a third of an outcome's cost (not fitted: set so that a run whose values come
        /// from the cache still counts its time; twin seed 1's refinement probe stopped on
        /// its time cap with cached lookups uncounted).
        pub const CACHED: u64 = 300;
    }

    /// Counts `n` steps of weight `w`.
    #[inline]
    pub fn add_weighed(w: u64, n: u64) {
        add(w.saturating_mul(n));
    }

    /// The units this thread has counted so far.
    pub fn done() -> u64 {
        DONE.with(Cell::get)
    }

    /// Whether a counted budget on this thread has stopped on its time cap (the machine did
    /// not do the budget's work within the time limit) since [`take_capped`] was last called.
    pub fn take_capped() -> bool {
        CAPPED.with(|c| c.replace(false))
    }

    pub(super) fn set_capped() {
        CAPPED.with(|c| c.set(true));
    }
}

/// Units of [`work`] that a counted budget grants per second of its time limit: half of what
/// this project's reference machine (a 2-core Intel Xeon) does in a CPU second (see
/// [`work::weight`]; `tsc plan DOMAIN PROBLEM` prints the units and the CPU time of a run),
/// so that there the work runs out well before the time cap.
pub const WORK_PER_SECOND: f64 = 1e9;

/// A limit on a search: it stops once spent. Its time counts CPU time of the thread where the
/// system tells it (see [`cpu_time`]), else wall-clock time. A counted budget
/// ([`Budget::counted`]) also stops after its units of [`work`], its time limit then only a
/// cap: it gives the same result on any machine that does the work within the cap.
#[derive(Debug, Clone, Copy)]
pub struct Budget {
    end: Option<Mark>,
    /// The [`work::done`] reading at which a counted budget is spent, and its units a second.
    work_end: Option<(u64, f64)>,
}

impl Budget {
    /// A budget of time alone.
    pub fn new(limit: Option<Duration>) -> Self {
        Budget {
            end: limit.map(|d| match Mark::now(true) {
                Mark::Cpu(c) => Mark::Cpu(c + d),
                Mark::Wall(w) => Mark::Wall(w + d),
            }),
            work_end: None,
        }
    }

    /// A budget of `limit × rate` units of [`work`] (None: unlimited), capped at `limit` of
    /// time.
    pub fn counted(limit: Option<Duration>, rate: f64) -> Self {
        let mut b = Budget::new(limit);
        b.work_end = limit.map(|d| (work::done().saturating_add(units(d, rate)), rate));
        b
    }

    /// A budget of `limit × rate` units of [`work`] alone, without a time cap (None:
    /// unlimited); its slices take a cap of their own with [`Budget::capped`].
    pub fn work_only(limit: Option<Duration>, rate: f64) -> Self {
        Budget {
            end: None,
            work_end: limit.map(|d| (work::done().saturating_add(units(d, rate)), rate)),
        }
    }

    /// This budget with a time cap of at most `d` from now.
    pub fn capped(&self, d: Duration) -> Budget {
        let now = Budget::new(Some(d)).end;
        let end = match (self.end, now) {
            (Some(Mark::Cpu(a)), Some(Mark::Cpu(b))) => Some(Mark::Cpu(a.min(b))),
            (Some(Mark::Wall(a)), Some(Mark::Wall(b))) => Some(Mark::Wall(a.min(b))),
            (None, n) => n,
            (e, _) => e,
        };
        Budget {
            end,
            work_end: self.work_end,
        }
    }

    /// A budget of `limit` (None: unlimited), counted when `rate` is given.
    pub fn with_rate(limit: Option<Duration>, rate: Option<f64>) -> Self {
        match rate {
            Some(r) => Budget::counted(limit, r),
            None => Budget::new(limit),
        }
    }

    /// A budget that is never spent.
    pub fn unlimited() -> Self {
        Budget {
            end: None,
            work_end: None,
        }
    }

    /// Whether the budget is spent. A counted budget spent by its time cap rather than its
    /// work records it for [`work::take_capped`].
    pub fn expired(&self) -> bool {
        if let Some((end, _)) = self.work_end {
            if work::done() >= end {
                return true;
            }
        }
        let timed_out = self.end.is_some_and(|m| m.left_until().is_zero());
        if timed_out && self.work_end.is_some() {
            work::set_capped();
        }
        timed_out
    }

    /// What is left (None: unlimited): of the work, in seconds at the budget's rate, for a
    /// counted budget (at most what is left of its time cap).
    pub fn remaining(&self) -> Option<Duration> {
        let time = self.end.map(Mark::left_until);
        match self.work_end {
            Some((end, rate)) => {
                let w = Duration::from_secs_f64(end.saturating_sub(work::done()) as f64 / rate);
                Some(time.map_or(w, |t| t.min(w)))
            }
            None => time,
        }
    }

    /// A budget of at most `d` within this one. A counted budget's slice counts `d` of work
    /// (at most what is left) under the same time cap: the cap is a safety net for the whole,
    /// while the work decides how the whole is shared.
    pub fn slice(&self, d: Duration) -> Budget {
        match self.work_end {
            Some((end, rate)) => Budget {
                end: self.end,
                work_end: Some((end.min(work::done().saturating_add(units(d, rate))), rate)),
            },
            None => Budget::new(Some(self.remaining().map_or(d, |r| r.min(d)))),
        }
    }

    /// The units a second of a counted budget (None: a budget of time alone).
    pub fn rate(&self) -> Option<f64> {
        self.work_end.map(|(_, r)| r)
    }
}

fn units(d: Duration, rate: f64) -> u64 {
    (d.as_secs_f64() * rate).min(u64::MAX as f64 / 2.0) as u64
}

/// Seconds of a budget at `rate` that the work since the reading `since` of [`work::done`]
/// took (None: the wall-clock seconds since `t0`).
pub fn spent_seconds(rate: Option<f64>, since: u64, t0: Instant) -> f64 {
    match rate {
        Some(r) => work::done().wrapping_sub(since) as f64 / r,
        None => t0.elapsed().as_secs_f64(),
    }
}

/// What [`solve`] found.
#[derive(Debug, Clone)]
pub struct PlanResult {
    /// The greedy actions and the give-ups of the search (under [`Algorithm::Replan`], the
    /// actions of the paths the replanner found).
    pub policy: Policy,
    /// The probability that the policy reaches the goal from the start.
    pub goal_probability: f64,
    /// Whether `goal_probability` is exact (the policy graph was evaluated) or estimated
    /// from `estimated_from` simulated rounds (acting as [`Planner::act`] does).
    pub exact: bool,
    /// The number of simulated rounds behind an estimated `goal_probability` (0 when exact).
    pub estimated_from: usize,
    /// The most likely successful run's actions (indices into `task.actions`).
    pub plan: Vec<usize>,
    /// The policy reaches the goal with positive probability.
    pub solved: bool,
    /// The search converged (every start state labelled solved) within the time limit.
    pub converged: bool,
    /// The expected cost-to-go of the start under the search's criterion.
    pub value: f64,
    /// The states the search touched.
    pub states: usize,
    /// The wall-clock time of the whole call (search, evaluation and plan).
    pub time: Duration,
    /// The algorithm of the configuration.
    pub algorithm: Algorithm,
    /// The heuristic of the configuration.
    pub heuristic: HeuristicKind,
}

/// A planner that keeps its search graph between calls (for replanning during execution).
pub struct Planner<'t> {
    /// The compiled task.
    pub model: Model<'t>,
    /// The search graph so far.
    pub space: Space,
    /// How it searches.
    pub config: PlannerConfig,
    rng: crate::rng::Rng,
    epsilon: f64,
    replanner: Option<replan::Replanner>,
    /// Heuristic values shared with other planners ([`Planner::share_heuristic`]).
    cache: Option<heuristic::Cache>,
    /// Whether [`PlannerConfig::search_unsolved`] still searches: cleared, for this planner
    /// and every one derived from it ([`Planner::forbidding`]), the first time such a search
    /// stops without labelling its state solved. Where the model is too large for a search
    /// to converge within a replan's budget, each unsolved state would spend the budget's
    /// half again for nothing: random world 2026 (7,766 operators), seed 1, ran out of
    /// planning time after 14 of 20 rollouts.
    search_unsolved: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

impl<'t> Planner<'t> {
    /// A planner for `task`, with an empty search space.
    pub fn new(task: &'t Task, config: &PlannerConfig) -> Self {
        // Building the model and the relaxation is planning work too (a rollout that replans
        // around its surprises builds one planner per surprise).
        work::add_weighed(work::weight::BUILD, task.actions.len() as u64);
        let model = Model::new(task);
        let unit = model.typical_cost();
        let relaxed = heuristic::Relaxed::new(&model, config.heuristic);
        let dead = config.dead_end_penalty * unit + model.goal_cost().max(0.0);
        let space = Space::new(&model, relaxed, dead);
        Planner {
            model,
            space,
            rng: crate::rng::seeded(config.seed),
            epsilon: config.epsilon * unit,
            config: config.clone(),
            replanner: None,
            cache: None,
            search_unsolved: std::sync::Arc::new(std::sync::atomic::AtomicBool::new(
                config.search_unsolved,
            )),
        }
    }

    /// A planner for this planner's task with each action of `pairs` forbidden in the states
    /// that hold every atom of its state ([`Model::forbidding`]): what a planner built for the
    /// task with `(not (and atoms…))` added to those preconditions finds, without building the
    /// model and the relaxation again (the relaxation drops negative conditions, so it is
    /// this one's). It starts with an empty search space and shares this planner's heuristic
    /// cache.
    pub fn forbidding(&mut self, pairs: &[(State, usize)]) -> Planner<'t> {
        // Copying a relaxation is linear in the task; the model's core is shared.
        work::add_weighed(work::weight::SCAN, self.model.task.actions.len() as u64);
        let model = self.model.forbidding(pairs);
        // The determinise-and-replan fallback's relaxation, built here once for all the
        // planners forbidding actions, when the fallback can run.
        let replanner =
            (self.config.fallback || self.config.algorithm == Algorithm::Replan).then(|| {
                work::add_weighed(work::weight::SCAN, self.model.task.actions.len() as u64);
                let (m, cache) = (&self.model, self.cache.as_ref());
                self.replanner
                    .get_or_insert_with(|| replan::Replanner::new(m, cache))
                    .fresh()
            });
        let space = Space::new(&model, self.space.heuristic.clone(), self.space.dead_value);
        Planner {
            model,
            space,
            rng: crate::rng::seeded(self.config.seed),
            epsilon: self.epsilon,
            config: self.config.clone(),
            replanner,
            cache: self.cache.clone(),
            search_unsolved: self.search_unsolved.clone(),
        }
    }

    /// Shares heuristic values with the other planners holding `cache`. Only for tasks that
    /// differ from theirs in negative conditions alone (a rollout's replanners, each forbidding
    /// actions where they surprised): those have the same relaxation
    /// ([`heuristic::Cache`]). The plans are the same as without the cache but for the work a
    /// budget counts, which a cached value does not cost.
    pub fn share_heuristic(&mut self, cache: &heuristic::Cache) {
        self.space.heuristic.share(cache);
        self.cache = Some(cache.clone());
    }

    /// Searches from a distribution of start states until solved or the budget runs out.
    pub fn search(&mut self, starts: &[(f64, State)], budget: &Budget) -> bool {
        let mut roots: Vec<(u32, f64)> = Vec::new();
        for (p, s) in starts {
            let id = self.space.node(&self.model, s);
            match roots.iter_mut().find(|r| r.0 == id) {
                Some(r) => r.1 += p,
                None => roots.push((id, *p)),
            }
        }
        match self.config.algorithm {
            Algorithm::Lrtdp => lrtdp::Lrtdp {
                epsilon: self.epsilon,
                max_depth: self.config.max_trial_depth,
            }
            .run(&self.model, &mut self.space, &roots, &mut self.rng, budget),
            Algorithm::Ilao => ilao::Ilao {
                epsilon: self.epsilon,
            }
            .run(&self.model, &mut self.space, &roots, budget),
            Algorithm::Replan => {
                let mut all = true;
                for (_, s) in starts {
                    all &= self.replan_act(s, budget).is_some() || self.model.is_goal(s);
                }
                all
            }
        }
    }

    fn replan_act(&mut self, s: &State, budget: &Budget) -> Option<usize> {
        let model = &self.model;
        let cache = self.cache.as_ref();
        self.replanner
            .get_or_insert_with(|| replan::Replanner::new(model, cache))
            .act(model, s, budget)
    }

    /// How many deterministic searches the replanner has run.
    pub fn replans(&self) -> usize {
        self.replanner.as_ref().map_or(0, |r| r.searches)
    }

    /// The action in `s`: the greedy one where the search labelled `s` solved; elsewhere
    /// that of determinise-and-replan (with `fallback`; with `search_unsolved` too, only where
    /// a search from `s` within `budget` does not label it solved), or the greedy one after
    /// searching from `s` within `budget`. None at a goal or a dead end.
    pub fn act(&mut self, s: &State, budget: &Budget) -> Option<usize> {
        if self.config.algorithm == Algorithm::Replan {
            return self.replan_act(s, budget);
        }
        let id = self.space.node(&self.model, s);
        if !self.space.nodes[id as usize].solved {
            // Half the budget for the search, so that the replanner has the rest.
            let relaxed = std::sync::atomic::Ordering::Relaxed;
            let solved_here = self.config.fallback
                && self.search_unsolved.load(relaxed)
                && !self.space.nodes[id as usize].terminal()
                && {
                    let solved = self.search(
                        &[(1.0, s.clone())],
                        &budget.remaining().map_or(*budget, |r| budget.slice(r / 2)),
                    );
                    if !solved {
                        self.search_unsolved.store(false, relaxed);
                    }
                    solved
                };
            if solved_here {
                // The greedy action below, on values the search converged.
            } else if self.config.fallback && !self.space.nodes[id as usize].terminal() {
                if let Some(a) = self.replan_act(s, budget) {
                    return Some(if self.config.avoid_dead_ends {
                        self.unless_refuted(id, a)
                    } else {
                        a
                    });
                }
            } else {
                self.search(&[(1.0, s.clone())], budget);
            }
        }
        self.space.expand(&self.model, id);
        if self.space.nodes[id as usize].terminal() {
            return None;
        }
        let (best, _) = self.space.greedy(id);
        self.space.nodes[id as usize]
            .edges
            .get(best as usize)
            .map(|e| e.action as usize)
    }

    /// The replanner's action `a` in the unsolved state `id`, unless what the search has
    /// learned there refutes it: when `a`'s outcomes lead to states known to be dead ends
    /// (a dead end of the heuristic, one step ahead where the search never went, or a state
    /// whose value the search has raised to the dead-end penalty) with a probability more than
    /// [`REFUTE_SHARE`] above the greedy action's, the greedy action is taken: the best policy
    /// found so far, where the determinisation's shortest path is the trap (the triangle
    /// tireworld's short road, a flat tyre with no spare half the time). Where no dead end is
    /// in sight the replanned path stands: on large problems an unconverged search's greedy
    /// choice is worse than a coherent path to the goal.
    fn unless_refuted(&mut self, id: u32, a: usize) -> usize {
        // First `a`'s own outcomes, which is cheap: most replanned actions lead to no dead
        // end, and the state is not expanded for them (on a large problem an expansion at
        // every step of the rounds costs more than the rounds have).
        let state = self.space.nodes[id as usize].state.clone();
        let outs = self.model.outcomes(a, &state);
        let mut risk = 0.0;
        for o in outs.iter() {
            let t = self.space.node(&self.model, &o.apply(&state));
            if t != id && self.space.known_dead(t) {
                risk += o.prob;
            }
        }
        if risk <= REFUTE_SHARE {
            return a;
        }
        self.space.expand(&self.model, id);
        if self.space.nodes[id as usize].terminal() {
            return a;
        }
        let (best, _) = self.space.greedy(id);
        let n = &self.space.nodes[id as usize];
        let (Some(g), Some(e)) = (
            n.edges.get(best as usize),
            n.edges.iter().find(|e| e.action as usize == a),
        ) else {
            return a;
        };
        if self.space.dead_mass(id, e) > self.space.dead_mass(id, g) + REFUTE_SHARE {
            g.action as usize
        } else {
            a
        }
    }

    /// The action in `s` from what the planner already knows, without searching or
    /// generating states (for when the time is up): the greedy action of a solved or
    /// expanded state, or the action of a replanned path through `s`.
    pub fn act_cached(&self, s: &State) -> Option<usize> {
        let node = self.space.index.get(s).copied();
        let greedy = |id: u32| {
            let n = &self.space.nodes[id as usize];
            if n.terminal() || !n.expanded {
                return None;
            }
            let (best, _) = self.space.greedy(id);
            n.edges.get(best as usize).map(|e| e.action as usize)
        };
        if let Some(id) = node {
            if self.space.nodes[id as usize].solved {
                return greedy(id);
            }
        }
        if let Some(a) = self
            .replanner
            .as_ref()
            .and_then(|r| r.path_actions.get(s).copied())
        {
            return Some(a);
        }
        node.and_then(greedy)
    }

    /// The greedy policy over every expanded state; it gives up at dead ends and at states
    /// whose value reached the dead-end penalty.
    pub fn policy(&self) -> Policy {
        let mut p = Policy::default();
        if self.config.algorithm == Algorithm::Replan {
            if let Some(r) = &self.replanner {
                p.actions = r.path_actions.clone();
            }
            return p;
        }
        for (i, n) in self.space.nodes.iter().enumerate() {
            if n.goal {
                continue;
            }
            if self.space.hopeless(i as u32) {
                p.stops.insert(n.state.clone());
            } else if n.expanded {
                let (best, _) = self.space.greedy(i as u32);
                if let Some(e) = n.edges.get(best as usize) {
                    p.actions.insert(n.state.clone(), e.action as usize);
                }
            }
        }
        p
    }

    /// The expected cost-to-go of a distribution of states (as the search values them).
    pub fn value(&mut self, starts: &[(f64, State)]) -> f64 {
        starts
            .iter()
            .map(|(p, s)| {
                let id = self.space.node(&self.model, s);
                p * self.space.nodes[id as usize].value
            })
            .sum()
    }

    /// The fraction of simulated rounds (acting with [`Planner::act`], so replanning where
    /// the search did not converge) that reach the goal, and how many rounds ran: up to
    /// `estimate_rounds`, as many as fit in the time limit (at least one).
    pub fn estimate(&mut self, starts: &[(f64, State)]) -> (f64, usize) {
        let n = self.config.estimate_rounds;
        if n == 0 || starts.is_empty() {
            return (0.0, 0);
        }
        let limit = self.config.time_limit.unwrap_or(Duration::from_secs(60));
        let total = Budget::with_rate(Some(limit), self.config.work_rate);
        let slice = limit.mul_f64(0.05);
        let task = Task {
            init: starts.to_vec(),
            ..self.model.task.clone()
        };
        let m = Model::new(&task);
        let mut reached = 0;
        let mut ran = 0;
        for k in 0..n {
            if k > 0 && total.expired() {
                break;
            }
            let seed = self.config.seed ^ 0x5eed ^ (k as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
            let r = rounds::run_rounds_with(&m, 1, self.config.estimate_turns, seed, |s| {
                if total.expired() {
                    self.act_cached(s)
                } else {
                    self.act(s, &total.slice(slice))
                }
            });
            reached += r.reached_goal;
            ran += 1;
        }
        (reached as f64 / ran as f64, ran)
    }

    /// The second search of [`PlannerConfig::probability_first`], after a converged first
    /// one, to the same relative precision: from the first search's values (a lower bound of the new ones, as values grow with
    /// the penalty), with every label cleared. Its result is kept only when it converges within
    /// the budget to a higher exact goal probability; otherwise the search space is put back
    /// as the first search left it. Returns whether the result was kept.
    fn probability_first(&mut self, starts: &[(f64, State)], budget: &Budget) -> bool {
        let Some(big) = self.config.probability_first else {
            return false;
        };
        let unit = self.model.typical_cost();
        let new_dead = big * unit + self.model.goal_cost().max(0.0);
        if self.model.task.metric != crate::ppddl::task::Metric::MaximizeGoalProbability
            || new_dead <= self.space.dead_value
            || self.config.algorithm == Algorithm::Replan
        {
            return false;
        }
        let limit = self.config.exact_limit;
        let Some(before) = policy::goal_probability(&self.model, &self.policy(), starts, limit)
        else {
            return false;
        };
        if before >= 1.0 - 1e-9 {
            return false;
        }
        // What to put back: the nodes so far, and per node what the search changes.
        let n = self.space.nodes.len();
        let saved: Vec<(f64, u32, bool, bool, bool)> = self
            .space
            .nodes
            .iter()
            .map(|x| (x.value, x.best, x.solved, x.expanded, x.dead))
            .collect();
        let old_dead = self.space.dead_value;
        self.space.dead_value = new_dead;
        for x in &mut self.space.nodes {
            if x.dead {
                x.value = new_dead;
            }
            x.solved = x.goal || x.dead;
        }
        // The same relative precision as the first search: residuals of ε in steps there
        // are residuals of ε · D'/D here (goal probabilities to ε / D either way).
        let epsilon = self.epsilon;
        self.epsilon = epsilon * new_dead / old_dead;
        let converged = self.search(starts, budget);
        self.epsilon = epsilon;
        let after = converged
            .then(|| policy::goal_probability(&self.model, &self.policy(), starts, limit))
            .flatten();
        if after.is_some_and(|p| p > before + 1e-9) {
            return true;
        }
        for x in self.space.nodes.drain(n..) {
            self.space.index.remove(&x.state);
        }
        self.space.dead_value = old_dead;
        for (x, &(value, best, solved, expanded, dead)) in self.space.nodes.iter_mut().zip(&saved) {
            x.value = value;
            x.best = best;
            x.solved = solved;
            x.dead = dead;
            if !expanded {
                x.expanded = false;
                x.edges.clear();
            }
        }
        false
    }

    /// Searches from `starts` and sums up the result.
    pub fn solve_starts(&mut self, starts: &[(f64, State)]) -> PlanResult {
        let t0 = Instant::now();
        let w0 = work::done();
        let budget = Budget::with_rate(self.config.time_limit, self.config.work_rate);
        let converged = self.search(starts, &budget);
        if converged {
            // With a time limit, at most twice as long as the first search (and half a
            // second): proving a large region hopeless takes about D' / D times as many
            // backups as with D.
            let first = Duration::from_secs_f64(spent_seconds(budget.rate(), w0, t0));
            let second = match self.config.time_limit {
                Some(_) => budget.slice((first * 2).max(Duration::from_millis(500))),
                None => budget,
            };
            self.probability_first(starts, &second);
        }
        let policy = self.policy();
        // Exact only for a converged search: elsewhere [`Planner::act`] does not follow the
        // policy's unconverged greedy actions (it replans), so the estimate says what it does.
        let exact = match self.config.algorithm {
            Algorithm::Lrtdp | Algorithm::Ilao if converged => {
                policy::goal_probability(&self.model, &policy, starts, self.config.exact_limit)
            }
            _ => None,
        };
        let (goal_probability, exact, estimated_from) = match exact {
            Some(p) => (p, true, 0),
            None => {
                let (p, n) = self.estimate(starts);
                (p, false, n)
            }
        };
        let plan = policy::most_likely_plan(&self.model, &policy, starts, PLAN_SEARCH_LIMIT);
        let policy = if self.config.algorithm == Algorithm::Replan {
            self.policy()
        } else {
            policy
        };
        PlanResult {
            goal_probability,
            exact,
            estimated_from,
            plan,
            solved: goal_probability > 0.0,
            converged,
            value: self.value(starts),
            states: self.space.nodes.len(),
            time: t0.elapsed(),
            algorithm: self.config.algorithm,
            heuristic: self.config.heuristic,
            policy,
        }
    }
}

/// Plans from the task's initial state distribution.
pub fn solve(task: &Task, config: &PlannerConfig) -> PlanResult {
    Planner::new(task, config).solve_starts(&task.init)
}

/// Plans from one state (the closed-loop executor replans from where it landed).
pub fn solve_from(task: &Task, state: &State, config: &PlannerConfig) -> PlanResult {
    Planner::new(task, config).solve_starts(&[(1.0, state.clone())])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_counted_budget_is_spent_by_work_not_by_time() {
        let b = Budget::counted(Some(Duration::from_secs(100)), 1.0);
        assert!(!b.expired());
        work::add(99);
        assert!(!b.expired(), "99 of 100 units");
        work::add(1);
        assert!(b.expired(), "100 of 100 units");
        assert!(!work::take_capped(), "the work ran out, not the time");
        // A slice counts its own work under the whole's time cap.
        let whole = Budget::counted(Some(Duration::from_secs(100)), 1.0);
        let part = whole.slice(Duration::from_secs(10));
        work::add_weighed(2, 5);
        assert!(part.expired() && !whole.expired());
        assert_eq!(whole.remaining(), Some(Duration::from_secs(90)));
        // A slice never outlasts the whole.
        work::add(85);
        assert_eq!(
            whole.slice(Duration::from_secs(10)).remaining(),
            Some(Duration::from_secs(5))
        );
    }

    #[test]
    fn a_counted_budget_stops_on_its_time_cap_and_says_so() {
        // A nanosecond of CPU time, and more work than that nanosecond could do.
        let b = Budget::counted(Some(Duration::from_nanos(1)), 1e15);
        work::take_capped();
        while !b.expired() {}
        assert!(work::take_capped());
        assert!(!work::take_capped(), "taken once");
        // A budget of work alone has no cap until a slice takes one.
        let w = Budget::work_only(Some(Duration::from_secs(1)), 1e15);
        assert!(!w.expired() && w.remaining().is_some());
        let c = w
            .slice(Duration::from_secs(1))
            .capped(Duration::from_nanos(1));
        while !c.expired() {}
        assert!(work::take_capped() && !w.expired());
        // A budget of time alone is not a cap.
        assert!(Budget::new(Some(Duration::ZERO)).expired());
        assert!(!work::take_capped());
    }
}
