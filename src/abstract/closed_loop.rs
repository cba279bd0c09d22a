//! Running a plan's options in the world itself, closed loop.
//!
//! Takes a compiled world (its model, names and options), the grounded task of the emitted
//! PPDDL and a way to choose an action in an abstract state (the planner's policy, replanning
//! where it has none); gives a [`Rollout`]: whether the world's own goal was reached, and how.
//! After each option the outcome that happened is decided from the observed state: among the
//! operator's outcomes, the one whose symbols best explain the observation (the sum of the
//! log densities, over the factors the operator may change, of the symbol each outcome leaves
//! true there). When no outcome explains it (the observation lies outside the supports of
//! every outcome's symbols), the abstract state is read from the observation afresh: on each
//! factor, the symbol of highest density.

use super::pipeline::Compiled;
use crate::ppddl::task::{State, Task};
use crate::rng::Rng;
use crate::sim::Env;
use std::collections::HashMap;

/// How the symbols and operators of a compiled world map to a grounded task.
pub struct Binding {
    /// Per symbol: its atom in the task (None when the grounder dropped it).
    pub atom_of_symbol: Vec<Option<u32>>,
    /// Per task action: the operator.
    pub operator_of_action: Vec<usize>,
    /// The task's `(notfailed)` atom, if it has one (true in every state [`Binding::state`] builds).
    pub notfailed: Option<u32>,
}

impl Binding {
    /// Matches `c`'s symbol and operator names to `task`'s atoms and actions; an action that is
    /// no operator maps to `usize::MAX`.
    pub fn new(c: &Compiled, task: &Task) -> Binding {
        let atoms: HashMap<&str, u32> = task
            .atoms
            .iter()
            .enumerate()
            .map(|(i, a)| (a.as_str(), i as u32))
            .collect();
        let ops: HashMap<String, usize> = c
            .names
            .operators
            .iter()
            .enumerate()
            .map(|(i, n)| (format!("({n})"), i))
            .collect();
        Binding {
            atom_of_symbol: c
                .names
                .symbols
                .iter()
                .map(|n| atoms.get(format!("({n})").as_str()).copied())
                .collect(),
            operator_of_action: task
                .actions
                .iter()
                .map(|a| ops.get(&a.name).copied().unwrap_or(usize::MAX))
                .collect(),
            notfailed: atoms.get("(notfailed)").copied(),
        }
    }

    /// The task state of a set of true symbols.
    pub fn state(&self, task: &Task, symbols: &[usize]) -> State {
        let mut atoms: Vec<u32> = symbols
            .iter()
            .filter_map(|&s| self.atom_of_symbol[s])
            .collect();
        atoms.extend(self.notfailed);
        State::from_atoms(task.num_atoms(), &atoms)
    }
}

/// Chooses a task action: given the abstract state, whether an action's option can start in
/// the world now, and the surprises so far (see [`rollout`]).
pub type Chooser<'a> =
    dyn FnMut(&State, &dyn Fn(usize) -> bool, &[(State, usize)]) -> Option<usize> + 'a;

/// One run in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct Rollout {
    /// Whether the world's goal held when the run stopped.
    pub reached_goal: bool,
    /// Options run (each counted, whether or not it could start).
    pub options: usize,
    /// Primitive steps taken by all the options together.
    pub primitive_steps: usize,
    /// Times the observation matched no outcome and the state was read afresh.
    pub reread: usize,
    /// Times the chosen option could not start in the world.
    pub could_not_start: usize,
}

/// The symbol of highest density on each factor, for an observation.
pub fn abstract_observation(c: &Compiled, obs: &[f64]) -> Vec<usize> {
    let mut out: Vec<usize> = (0..c.model.factors.len())
        .filter_map(|f| factor_symbol(c, f, obs))
        .collect();
    out.sort_unstable();
    out
}

/// The symbols after operator `op` ran from `symbols` and the world was then observed as
/// `obs`: the model's outcome that explains the observation, else the observation's own
/// symbols ([`abstract_observation`]), as a rollout reads them.
pub fn symbols_after(c: &Compiled, symbols: &[usize], op: usize, obs: &[f64]) -> Vec<usize> {
    next_symbols(c, symbols, op, obs, 4.0).unwrap_or_else(|| abstract_observation(c, obs))
}

/// The symbol of highest density on factor `f` for an observation (`None`: the factor has
/// none); it reads only the factor's variables of `obs`.
pub fn factor_symbol(c: &Compiled, f: usize, obs: &[f64]) -> Option<usize> {
    let m = &c.model;
    let x: Vec<f64> = m.factors[f]
        .variables
        .iter()
        .map(|&v| c.scale.to_model(v, obs[v]))
        .collect();
    let best = m.symbols.by_factor[f]
        .iter()
        .copied()
        .map(|s| (m.symbols.symbols[s].density.log_density(&x), s))
        .fold((f64::NEG_INFINITY, usize::MAX), |a, b| {
            if b.0 > a.0 {
                b
            } else {
                a
            }
        });
    (best.1 != usize::MAX).then_some(best.1)
}

/// The true symbols after operator `op` was run and `obs` observed (see the module docs);
/// `None` when no outcome explains the observation.
pub fn next_symbols(
    c: &Compiled,
    current: &[usize],
    op: usize,
    obs: &[f64],
    support: f64,
) -> Option<Vec<usize>> {
    let m = &c.model;
    let operator = &m.operators[op];
    let syms = &m.symbols.symbols;
    let on_factor = |set: &[usize], f: usize| set.iter().copied().find(|&s| syms[s].factor == f);
    // The factors any outcome changes.
    let mut factors: Vec<usize> = operator
        .outcomes
        .iter()
        .flat_map(|o| o.add.iter().chain(&o.delete).map(|&s| syms[s].factor))
        .collect();
    factors.sort_unstable();
    factors.dedup();
    let mut best: Option<(f64, Vec<usize>)> = None;
    for o in operator.outcomes.iter().filter(|o| !o.failure) {
        let mut next: Vec<usize> = current
            .iter()
            .copied()
            .filter(|s| !o.delete.contains(s))
            .collect();
        next.extend(o.add.iter().copied());
        next.sort_unstable();
        next.dedup();
        let mut score = 0.0;
        let mut inside = true;
        for &f in &factors {
            let Some(s) = on_factor(&next, f) else {
                inside = false;
                break;
            };
            let d = &syms[s].density;
            let x: Vec<f64> = m.factors[f]
                .variables
                .iter()
                .map(|&v| c.scale.to_model(v, obs[v]))
                .collect();
            inside &= d.covers(&x, support);
            score += d.log_density(&x);
        }
        if inside && best.as_ref().is_none_or(|(b, _)| score > *b) {
            best = Some((score, next));
        }
    }
    best.map(|(_, n)| n)
}

/// One option run in the world, as [`rollout`] reports it to its observer.
pub struct Step<'a, S> {
    /// The world's state before the option ran (where the refinement loop explores again).
    pub state_before: &'a S,
    /// The world's state after it.
    pub state_after: &'a S,
    /// 1 for the rollout's first option.
    pub index: usize,
    /// The true symbols before the option ran.
    pub before: &'a [usize],
    /// The task action chosen.
    pub action: usize,
    /// Why the option stopped.
    pub ended: crate::discover::Ended,
    /// Primitive steps it took.
    pub primitive_steps: usize,
    /// The observed state after it.
    pub observation: &'a [f64],
    /// The true symbols after it (as decided from the observation).
    pub after: &'a [usize],
    /// Whether the run surprised the model (the caller then plans around it).
    pub surprise: bool,
}

/// Runs of one action from one abstract state, not counting immediate retries, beyond which
/// the policy counts as going round a cycle the model does not see (the option's cannot-start
/// cases sent back by a fallback, say, or the stock map's ledges: the agent went round a jump,
/// a walk and a fall, landing a few pixels apart each time, for the rest of its 200 options).
const MAX_REPEATS: u32 = 5;

/// The chance, over runs of one action from one abstract state, below which the model's chance
/// of what they did counts as refuted. A refutation forbids the action there for the rest of
/// the rollout, so a false one can cost the goal: at 0.05, two failed pulls of a lever (q = 0.18
/// in the model, 0.2 in the world) refuted the pull, and 3 of 50 Treasure Game rollouts (seed 8)
/// then walked back and forth before a closed door until no option was left. At 10⁻³ that takes
/// four failures in a row (0.2⁴ = 0.0016 in the world), and a result the model calls unlikely
/// (q = 0.1) is still refuted on its third repeat.
const REFUTED: f64 = 1e-3;

/// Whether `runs` runs of one action from one abstract state, whose results were all among
/// outcomes the model gives probability `q` together, and of which `cycle_runs` came back to
/// the state by other options (not an immediate retry), refute the model: `q` to the number of
/// runs is below [`REFUTED`], or the policy went round a cycle more than [`MAX_REPEATS`] times.
///
/// Retries in place are judged by the chance alone. A lever that flips with probability 0.3
/// fails six pulls in a row with chance 0.7⁶ = 0.12; a cap of five repeats forbade the pull
/// then, and a rollout that failed six pulls at each of the two places it could pull from never
/// opened its door (4 of 50 rollouts of a world with such a lever; at 10⁻³ the pull is refuted
/// after 20 failures).
fn refuted(q: f64, runs: u32, cycle_runs: u32) -> bool {
    cycle_runs > MAX_REPEATS || (q > 0.0 && q.powi(runs as i32) < REFUTED)
}

/// What the runs of one (abstract state, action) pair in a rollout did: the runs, those that
/// came back to the state by other options, and the distinct states they led to.
#[derive(Default)]
struct Repeats {
    runs: u32,
    cycle_runs: u32,
    results: Vec<State>,
}

/// A rollout's runs so far: what each (abstract state, action) pair's runs did, and where the
/// previous run started and with which option.
#[derive(Default)]
struct History {
    repeats: HashMap<(State, usize), Repeats>,
    previous: Option<(State, usize)>,
}

impl History {
    /// Notes a run of `option` from `state`; whether it is a retry in place: the same option
    /// again from the state its previous run started from (and so came back to). The same
    /// option from another state is none: a lever pulled up in one state and down in the
    /// next is a cycle of two states (the stock map, seed 10: 40 pulls in a row, each
    /// counted as a retry by a rule that looked at the option alone).
    fn start(&mut self, state: &State, option: usize) -> bool {
        let retry = self
            .previous
            .as_ref()
            .is_some_and(|(s, o)| *o == option && s == state);
        self.previous = Some((state.clone(), option));
        retry
    }
}

/// Whether the run of action `a` from `state` to `next`, with the earlier runs of the same
/// action from the same state in `history`, refutes the model ([`refuted`]): q is the model's
/// probability of the outcomes that led to the states the runs led to, so that runs that all
/// did what the model calls unlikely (a door the exploration saw open and rarely closed, which
/// the policy would otherwise walk into forever) are counted as a surprise, and the caller
/// plans around it. `retry`: the rollout's previous option run was the same option from the
/// same state (and ended where this one starts).
fn repeated_unlikely(
    task: &Task,
    state: &State,
    a: usize,
    next: &State,
    retry: bool,
    history: &mut History,
) -> bool {
    let e = history.repeats.entry((state.clone(), a)).or_default();
    e.runs += 1;
    e.cycle_runs += (!retry) as u32;
    if !e.results.contains(next) {
        e.results.push(next.clone());
    }
    let q: f64 = task.actions[a]
        .outcomes(state)
        .iter()
        .filter(|o| e.results.contains(&o.apply(state)))
        .map(|o| o.prob)
        .sum();
    refuted(q.min(1.0), e.runs, e.cycle_runs)
}

/// Runs one episode: reset, then options chosen by `act` until the world's goal holds, `act`
/// gives none, or `max_options` were run. `act` gets the abstract state and a test of whether
/// an action's option can start in the world where the agent stands (a symbol may hold states
/// where it can and states where it cannot, the foot of a ladder and the floor beside it), and
/// the surprises so far: the (abstract state, action) pairs whose run the model did not
/// foresee (the option could not start, or no outcome explained what followed), so that the
/// caller can plan around them. `observe` sees each option run.
#[allow(clippy::too_many_arguments)]
pub fn rollout<E: Env>(
    env: &E,
    c: &Compiled,
    task: &Task,
    binding: &Binding,
    act: &mut Chooser,
    max_options: usize,
    step_cap: usize,
    rng: &mut Rng,
    observe: &mut dyn FnMut(&Step<E::State>),
) -> Rollout {
    let mut s = env.reset(rng);
    let mut obs = Vec::new();
    env.observe(&s, &mut obs);
    // The plan starts from the model's start symbols (the problem's init).
    let mut symbols = c.model.init.clone();
    // (abstract state, action) pairs whose run the model did not foresee.
    let mut surprises: Vec<(State, usize)> = Vec::new();
    // What the runs so far did.
    let mut history = History::default();
    let mut r = Rollout {
        reached_goal: false,
        options: 0,
        primitive_steps: 0,
        reread: 0,
        could_not_start: 0,
    };
    while r.options < max_options {
        if env.goal(&s) {
            r.reached_goal = true;
            break;
        }
        let state = binding.state(task, &symbols);
        // Whether task action `a`'s option can start in the world now.
        let startable = |a: usize| {
            let op = binding.operator_of_action[a];
            op != usize::MAX && {
                let part = &c.model.partitioning.partitions[c.model.operators[op].partition];
                crate::discover::can_start(env, c.options[part.option], &s)
            }
        };
        let Some(a) = act(&state, &startable, &surprises) else {
            break;
        };
        let op = binding.operator_of_action[a];
        if op == usize::MAX {
            break;
        }
        let part = &c.model.partitioning.partitions[c.model.operators[op].partition];
        let opt = c.options[part.option];
        let start = s.clone();
        let run = crate::discover::execute(env, opt, &mut s, rng, step_cap);
        let retry = history.start(&state, part.option);
        r.options += 1;
        r.primitive_steps += run.steps;
        env.observe(&s, &mut obs);
        let before = symbols.clone();
        let surprised = surprises.len();
        if run.ended == crate::discover::Ended::CannotStart {
            r.could_not_start += 1;
            r.reread += 1;
            surprises.push((state.clone(), a));
            symbols = abstract_observation(c, &obs);
        } else {
            symbols = advance(
                c,
                task,
                binding,
                &state,
                a,
                &symbols,
                &obs,
                retry,
                &mut history,
                &mut surprises,
                &mut r,
            );
        }
        observe(&Step {
            state_before: &start,
            state_after: &s,
            index: r.options,
            before: &before,
            action: a,
            ended: run.ended,
            primitive_steps: run.steps,
            observation: &obs,
            after: &symbols,
            surprise: surprises.len() > surprised,
        });
    }
    if !r.reached_goal && env.goal(&s) {
        r.reached_goal = true;
    }
    r
}

/// The true symbols after action `a` ran from `state` (its symbols `symbols`) and `obs` was
/// observed; records the surprises (see [`rollout`]).
#[allow(clippy::too_many_arguments)]
fn advance(
    c: &Compiled,
    task: &Task,
    binding: &Binding,
    state: &State,
    a: usize,
    symbols: &[usize],
    obs: &[f64],
    retry: bool,
    history: &mut History,
    surprises: &mut Vec<(State, usize)>,
    r: &mut Rollout,
) -> Vec<usize> {
    let op = binding.operator_of_action[a];
    let option = c.model.partitioning.partitions[c.model.operators[op].partition].option;
    match next_symbols(c, symbols, op, obs, 4.0) {
        Some(n) => {
            let next = binding.state(task, &n);
            if repeated_unlikely(task, state, a, &next, retry, history) {
                surprises.push((state.clone(), a));
            }
            n
        }
        None => {
            r.reread += 1;
            // Every action of the same option from here would have done the same: those
            // whose outcomes do not explain it either are surprises too.
            for (b, &ob) in binding.operator_of_action.iter().enumerate() {
                if ob == usize::MAX || !task.actions[b].applicable(state) {
                    continue;
                }
                let same = c.model.partitioning.partitions[c.model.operators[ob].partition].option
                    == option;
                if b == a || (same && next_symbols(c, symbols, ob, obs, 4.0).is_none()) {
                    surprises.push((state.clone(), b));
                }
            }
            abstract_observation(c, obs)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{refuted, repeated_unlikely, History, MAX_REPEATS};
    use crate::ppddl::task::{Action, Cond, Effect, Metric, State, Task};

    /// One lever: atom 0 holds when it is up; `pull up` (when down) and `pull down` (when up)
    /// flip it with probability 0.8 and leave it otherwise.
    fn lever() -> Task {
        let pull = |name: &str, pre: Cond, e: Effect| Action {
            name: format!("({name})"),
            precondition: pre,
            effect: Effect::Prob(vec![(0.8, e)]),
            static_outcomes: None,
        };
        Task {
            domain: "lever".into(),
            problem: "lever".into(),
            atoms: vec!["(up)".into()],
            actions: vec![
                pull(
                    "pull up",
                    Cond::Not(Box::new(Cond::Atom(0))),
                    Effect::Add(0),
                ),
                pull("pull down", Cond::Atom(0), Effect::Del(0)),
            ],
            init: vec![(1.0, State::from_atoms(1, &[]))],
            goal: Cond::Atom(0),
            goal_reward: 0.0,
            metric: Metric::MaximizeGoalProbability,
        }
    }

    /// The lever pulled up and down by one option, round and round, every pull doing what the
    /// model says: no run is a retry in place, and the pull up is refuted on its return past
    /// [`MAX_REPEATS`]. Counted as retries (the previous run's option alone), 0.8 to the
    /// number of runs falls below 10⁻³ only at the 31st pull up.
    #[test]
    fn one_option_from_two_states_in_turn_is_a_cycle_not_a_retry() {
        let task = lever();
        let (down, up) = (State::from_atoms(1, &[]), State::from_atoms(1, &[0]));
        let mut h = History::default();
        let mut refuted_at = None;
        for i in 0..40 {
            let (s, a, next) = if i % 2 == 0 {
                (&down, 0, &up)
            } else {
                (&up, 1, &down)
            };
            let retry = h.start(s, 7);
            assert!(!retry, "run {i} came from the other state");
            if repeated_unlikely(&task, s, a, next, retry, &mut h) {
                refuted_at = Some(i);
                break;
            }
        }
        assert_eq!(refuted_at, Some(2 * MAX_REPEATS as usize));
    }

    /// Failed pulls in place are retries: the same option from the state it left and came
    /// back to. Another option in between ends the run of retries.
    #[test]
    fn the_same_option_again_from_where_it_started_is_a_retry() {
        let down = State::from_atoms(1, &[]);
        let mut h = History::default();
        assert!(!h.start(&down, 7));
        assert!(h.start(&down, 7));
        assert!(h.start(&down, 7));
        assert!(!h.start(&down, 3));
        assert!(!h.start(&down, 7));
    }

    /// Coming back to a state by other options and choosing the same action, whatever the
    /// results, is a cycle past [`MAX_REPEATS`] runs.
    #[test]
    fn a_state_left_the_same_way_too_often_is_a_cycle() {
        assert!(!refuted(1.0, 1, 1));
        assert!(!refuted(1.0, MAX_REPEATS, MAX_REPEATS));
        assert!(refuted(1.0, MAX_REPEATS + 1, MAX_REPEATS + 1));
    }

    /// Two failed lever pulls in a row (the model: 0.18 each; the world: 0.2) are no
    /// refutation; four of an outcome the model calls rare (0.1) are.
    #[test]
    fn a_likely_failure_repeated_is_not_a_refutation() {
        assert!(!refuted(0.18, 2, 0));
        assert!(!refuted(0.18, 3, 0));
        assert!(refuted(0.1, 4, 0));
        assert!(!refuted(0.0, 10, 0));
        assert!(!refuted(1.0, 5, 0));
    }

    /// A lever that flips with probability 0.3 pulled in place: twelve failures (chance
    /// 0.7^12 = 0.014) are no refutation, however many repeats the cap allows a cycle; twenty
    /// (0.0008) are.
    #[test]
    fn retries_in_place_are_judged_by_their_chance_alone() {
        assert!(!refuted(0.7, 12, 1));
        assert!(!refuted(0.7, 19, 1));
        assert!(refuted(0.7, 20, 1));
        // The same twelve runs, each back by other options, are a cycle.
        assert!(refuted(0.7, 12, 12));
    }
}
