//! The whole compile of a world: discover options, explore with them, abstract, name, emit.
//!
//! Takes a world behind [`Env`] (or an experience already gathered) and a seed; gives a
//! [`Compiled`]: the options, the experience, the model, the names and the checked PPDDL text,
//! with the time of each stage. The seeds are those of `tsc discover --seed S` and
//! `tsc explore --seed S`, so `tsc compile W --seed S` and `tsc explore W --seed S -o D` then
//! `tsc compile W --from-experience D --seed S` give the same domain.

use super::emit::{self, Emitted};
use super::naming::{self, Describe, Names, Style};
use super::scale::Scale;
use super::{Model, Params, Progress, StageTime};
use crate::discover::{DiscoverConfig, Opt};
use crate::explore::{Experience, ExploreConfig, MAX_OPTIONS};
use crate::sim::Env;
use std::time::Instant;

/// Settings of a whole compile.
#[derive(Debug, Clone, PartialEq)]
pub struct CompileConfig {
    /// Option discovery.
    pub discover: DiscoverConfig,
    /// Exploration's budget and rules (per batch).
    pub explore: ExploreConfig,
    /// Batches of `explore`'s budget at most, while no run reaches the goal
    /// ([`crate::explore::explore_until_goal`]).
    pub explore_batches: usize,
    /// How exploration chooses its options ([`Strategy`]).
    pub strategy: Strategy,
    /// The abstraction's stages.
    pub params: Params,
    /// How symbols and operators are named.
    pub style: Style,
}

/// Exploration batches at most while the goal is not reached: four times the reference's
/// budget.
pub const EXPLORE_BATCHES: usize = 4;

/// Batches of novelty-seeking exploration at most, when uniform exploration's
/// [`EXPLORE_BATCHES`] never reached the goal ([`Strategy::Auto`]).
pub const NOVELTY_BATCHES: usize = 10;

/// Runs that reached the goal a novelty-seeking experience should hold when its model has no
/// goal ([`compile`]): then it explores on (the same draws first) until the goal is reached
/// this often or [`NOVELTY_BATCHES`] are spent.
pub const NOVELTY_GOAL_RUNS: usize = 10;

/// How exploration picks the options it runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Strategy {
    /// A uniform choice among the options that can start, in batches until the goal is
    /// reached ([`crate::explore::explore_until_goal`]): the reference's exploration.
    Uniform,
    /// Novelty-seeking: return to rarely seen cells of the observed state
    /// ([`crate::explore::explore_novelty_until_goal`]), in batches until the goal is reached.
    Novelty,
    /// Uniform; when none of its batches reached the goal, novelty-seeking instead (its
    /// experience replaces the uniform one). A compile also turns to novelty-seeking when
    /// the model learned from the uniform experience has no goal or cannot reach it
    /// ([`goal_reachable`]); `tsc explore`, which learns nothing, writes the uniform one then.
    #[default]
    Auto,
}

impl Default for CompileConfig {
    fn default() -> Self {
        CompileConfig {
            discover: DiscoverConfig::default(),
            explore: ExploreConfig::default(),
            explore_batches: EXPLORE_BATCHES,
            strategy: Strategy::default(),
            params: Params::default(),
            style: Style::default(),
        }
    }
}

/// What a compile gives.
#[derive(Debug, Clone)]
pub struct Compiled {
    /// The options, discovered or read back from the given experience.
    pub options: Vec<Opt>,
    /// The discovery run they came from (when each was first found, how many runs ended as
    /// it); `None` when the experience was given.
    pub discovery: Option<crate::discover::Discovery>,
    /// The experience learned from, in the world's units.
    pub experience: Experience,
    /// The model, in the units of [`Compiled::scale`].
    pub model: Model,
    /// How the world's observed values map to the model's ([`super::scale`]).
    pub scale: Scale,
    /// The names of the symbols and operators.
    pub names: Names,
    /// The PPDDL domain and problem, as text and as ASTs.
    pub emitted: Emitted,
    /// Every stage, discovery and exploration included (0 when the experience was given).
    pub timings: Vec<StageTime>,
    /// How the compile explored (`Uniform` or `Novelty`); `None` when the experience was given.
    pub explored_by: Option<Strategy>,
}

/// Why no goal was found: what the experience says of the world's goal.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GoalEvidence {
    /// Option runs in the experience.
    pub transitions: usize,
    /// Option runs that ended where the world's goal holds (the simulator's own test).
    pub reached: usize,
    /// Observed states (starts, and after each run) considered.
    pub states: usize,
    /// Of those, the ones where the goal, evaluated on the observed vector alone, holds.
    pub observed_goal: usize,
    /// Of those, the ones where it cannot be decided from the observed vector.
    pub undecided: usize,
    /// Of the runs that reached the goal, those whose observed state cannot decide it.
    pub reached_undecided: usize,
    /// What the goal reads that `observe` does not give back ([`Env::goal_unobserved`]).
    pub unobserved: Vec<String>,
}

impl GoalEvidence {
    /// What `exp` says of the goal; `goal_of` evaluates it on an observed vector (`None`:
    /// undecided). `unobserved` is left empty.
    pub fn of(exp: &Experience, goal_of: &dyn Fn(&[f64]) -> Option<bool>) -> GoalEvidence {
        let mut e = GoalEvidence {
            transitions: exp.transitions.len(),
            reached: exp.transitions.iter().filter(|t| t.goal).count(),
            states: 0,
            observed_goal: 0,
            undecided: 0,
            reached_undecided: exp
                .transitions
                .iter()
                .filter(|t| t.goal && goal_of(&t.next_state).is_none())
                .count(),
            unobserved: Vec::new(),
        };
        let states = exp
            .starts
            .iter()
            .chain(exp.transitions.iter().map(|t| &t.next_state));
        for s in states {
            e.states += 1;
            match goal_of(s) {
                Some(true) => e.observed_goal += 1,
                Some(false) => {}
                None => e.undecided += 1,
            }
        }
        e
    }
}

/// The least cross-validated accuracy at which [`goal_from_data`] trusts its classifier.
const GOAL_FROM_DATA_ACCURACY: f64 = 0.99;

/// The goal as the observation shows it, learned from the experience, for a goal that reads
/// state the observed vector does not give back by itself but that the observation still
/// tells apart: a lever's `up` where `observe` has its angle (high when up). Only when the
/// world's goal, read back from the vector (`goal_of`), is undecided on some state where
/// exploration reached it; then a precondition classifier (its variable selection, SVM and
/// cross-validation) is fitted on the observed states after every run, the goal's and the
/// others, and kept if its cross-validated accuracy (balanced) is at least
/// `GOAL_FROM_DATA_ACCURACY` (0.99): the goal is then a function of what the agent sees, and the
/// goal test asks the classifier where the vector alone does not decide it. Otherwise, and
/// for every world whose goal the vector decides, `None`: nothing changes.
pub fn goal_from_data(
    exp: &Experience,
    goal_of: &dyn Fn(&[f64]) -> Option<bool>,
    seed: u64,
) -> Option<super::precondition::Precondition> {
    let undecided = exp
        .transitions
        .iter()
        .any(|t| t.goal && goal_of(&t.next_state).is_none());
    if !undecided {
        return None;
    }
    let (pos, neg): (Vec<_>, Vec<_>) = exp.transitions.iter().partition(|t| t.goal);
    let pos: Vec<&[f64]> = pos.iter().map(|t| t.next_state.as_slice()).collect();
    let neg: Vec<&[f64]> = neg.iter().map(|t| t.next_state.as_slice()).collect();
    if neg.is_empty() {
        return None;
    }
    let c = super::precondition::learn(
        &pos,
        &neg,
        &super::precondition::ClassifierParams::default(),
        &mut crate::rng::stream(seed, crate::rng::Stream::GoalFromData),
    );
    (c.cv_score >= GOAL_FROM_DATA_ACCURACY && !c.variables.is_empty()).then_some(c)
}

/// Why a compile gave no domain.
#[derive(Debug, Clone)]
pub enum CompileError {
    /// Discovery found no options.
    NoOptions,
    /// Discovery found more options than an experience holds ([`MAX_OPTIONS`]): how many.
    TooManyOptions(usize),
    /// The experience's options are not the world's.
    Options(String),
    /// No combination of symbols satisfies the world's goal.
    NoGoal(GoalEvidence),
    /// The emitted PPDDL does not check: a bug of the pass.
    Emit(Vec<crate::diag::Diagnostic>),
    /// An observed variable took a value that is not a finite number: (variable index, its
    /// name, the first such value, how many observed vectors had one).
    NonFinite(usize, String, f64, usize),
}

impl std::fmt::Display for CompileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CompileError::NoOptions => write!(f, "discovery found no options"),
            CompileError::NonFinite(_, name, v, n) => write!(
                f,
                "the state variable `{name}` was observed as {v} ({n} observed states): the abstraction needs finite numbers"
            ),
            CompileError::TooManyOptions(n) => write!(
                f,
                "{n} options found, an experience holds at most {MAX_OPTIONS}"
            ),
            CompileError::Options(e) => {
                write!(f, "the experience's options do not fit the world: {e}")
            }
            CompileError::NoGoal(e) => {
                let unobservable = e.undecided == e.states
                    || (e.reached > 0 && e.reached_undecided == e.reached);
                if e.reached == 0 && !unobservable {
                    // No goal state met: a goal of symbols never seen together would be a
                    // guess (see `initgoal`).
                    return write!(
                        f,
                        "exploration never reached the goal, so the learned model has none\n  note: 0 of {} option runs ended in a goal state; a goal made of learned symbols that were never seen together would be a guess\n  note: one cause: an option runs its primitive until another becomes available or it can no longer run, so a goal the agent only passes through (mid-way along a floor, at no ladder, wall, door or object) is never where an option ends\n  help: a larger budget (`tsc explore --episodes`, `--options-per-episode`), or a goal where the agent can stop",
                        e.transitions
                    );
                }
                write!(
                    f,
                    "no combination of the learned symbols satisfies the world's goal"
                )?;
                if unobservable {
                    let what = if e.unobserved.is_empty() {
                        "state that `observe` does not show".to_string()
                    } else {
                        format!("{}, which `observe` does not show", e.unobserved.join(", "))
                    };
                    write!(
                        f,
                        "\n  note: the goal is not observable: it reads {what} (exploration reached the goal in {} of {} option runs, and on every one of those states the observed vector cannot decide it)\n  help: add the state the goal reads to the world's `observe` block",
                        e.reached, e.transitions
                    )?;
                    return Ok(());
                } else {
                    write!(
                        f,
                        "\n  note: exploration reached the goal in {} of {} option runs; {} of {} observed states satisfy the goal on what `observe` shows",
                        e.reached, e.transitions, e.observed_goal, e.states
                    )?;
                }
                if e.undecided > 0 && e.undecided < e.states {
                    write!(
                        f,
                        "\n  note: on {} of {} observed states the goal reads state that `observe` does not show",
                        e.undecided, e.states
                    )?;
                }
                Ok(())
            }
            CompileError::Emit(_) => write!(
                f,
                "the emitted domain does not check (a bug of `tsc compile`)"
            ),
        }
    }
}

/// The first variable of `exp` observed as NaN or infinite, as an error.
fn non_finite(exp: &Experience) -> Option<CompileError> {
    let mut first: Option<(usize, f64)> = None;
    let mut count = 0usize;
    exp.each_observed(|v| {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            count += 1;
            first.get_or_insert((i, v[i]));
        }
    });
    let (i, v) = first?;
    let name = exp
        .variables
        .get(i)
        .cloned()
        .unwrap_or_else(|| format!("#{i}"));
    Some(CompileError::NonFinite(i, name, v, count))
}

/// States the goal-reachability test of a compile ([`goal_reachable`]) expands at most.
pub const REACHABILITY_STATES: usize = 100_000;

/// Whether the emitted task's goal is reachable in its all-outcomes determinisation
/// ([`crate::plan::model::Model::goal_reachable`]); `None` when undecided within
/// [`REACHABILITY_STATES`] or when the emission does not load.
pub fn goal_reachable(emitted: &Emitted) -> Option<bool> {
    let mut map = crate::diag::SourceMap::new();
    let fd = map.add("domain.ppddl", emitted.domain.clone());
    let fp = map.add("problem.ppddl", emitted.problem.clone());
    let task = crate::ppddl::load_task(&map, &[fd, fp]).ok()?;
    crate::plan::model::Model::new(&task).goal_reachable(REACHABILITY_STATES)
}

/// Exploration as a compile runs it: `batches` batches of `config` at most while no run
/// reaches the goal, the options chosen by `strategy`; gives the experience and the strategy
/// that collected it (`Uniform` or `Novelty`). `tsc explore` runs the same.
pub fn explore_by<E: Env>(
    env: &E,
    opts: &[Opt],
    config: &ExploreConfig,
    batches: usize,
    strategy: Strategy,
    seed: u64,
) -> (Experience, Strategy) {
    let novelty = |env: &E| {
        crate::explore::explore_novelty_until_goal(
            env,
            opts,
            config,
            &crate::explore::NoveltyConfig::default(),
            NOVELTY_BATCHES,
            &mut crate::rng::seeded(seed),
        )
    };
    if strategy == Strategy::Novelty {
        return (novelty(env), Strategy::Novelty);
    }
    let exp = crate::explore::explore_until_goal(env, opts, config, batches, seed);
    if strategy == Strategy::Auto && !exp.transitions.iter().any(|t| t.goal) {
        return (novelty(env), Strategy::Novelty);
    }
    (exp, Strategy::Uniform)
}

/// Compiles `env`; `experience` given: skip discovery and exploration and learn from it.
pub fn compile<E: Env + Sync>(
    env: &E,
    world: &str,
    describe: &dyn Describe,
    config: &CompileConfig,
    seed: u64,
    experience: Option<Experience>,
    progress: Progress,
) -> Result<Compiled, CompileError> {
    let mut timings = Vec::new();
    // Whether the experience is uniform exploration's that `Strategy::Auto` kept because
    // it reached the goal: if no learned symbols hold the goal, novelty-seeking exploration
    // gets its turn (below).
    let mut may_retry = false;
    let mut explored_by = None;
    let mut discovery = None;
    let (options, mut experience) = match experience {
        Some(exp) => {
            let opts = crate::explore::options_of(&exp, env.primitives())
                .map_err(|e| CompileError::Options(e.to_string()))?;
            timings.push(StageTime {
                stage: "discover",
                seconds: 0.0,
            });
            timings.push(StageTime {
                stage: "explore",
                seconds: 0.0,
            });
            (opts, exp)
        }
        None => {
            let t = Instant::now();
            progress("discover", 0, 1);
            let found =
                crate::discover::discover(env, &config.discover, &mut crate::rng::seeded(seed));
            let opts = found.opts();
            discovery = Some(found);
            timings.push(StageTime {
                stage: "discover",
                seconds: t.elapsed().as_secs_f64(),
            });
            if opts.is_empty() {
                return Err(CompileError::NoOptions);
            }
            if opts.len() > MAX_OPTIONS {
                return Err(CompileError::TooManyOptions(opts.len()));
            }
            let t = Instant::now();
            progress("explore", 0, 1);
            let (mut exp, by) = explore_by(
                env,
                &opts,
                &config.explore,
                config.explore_batches,
                config.strategy,
                seed,
            );
            explored_by = Some(by);
            exp.world = world.to_string();
            exp.seed = seed;
            timings.push(StageTime {
                stage: "explore",
                seconds: t.elapsed().as_secs_f64(),
            });
            may_retry = config.strategy == Strategy::Auto && exp.transitions.iter().any(|t| t.goal);
            (opts, exp)
        }
    };
    if let Some(e) = non_finite(&experience) {
        return Err(e);
    }
    let goal_of = |obs: &[f64]| env.goal_of_observation(obs);
    let learn = |experience: &Experience| {
        // The abstraction learns in its own units; the goal test reads the world's.
        let scale = Scale::of(experience);
        let scaled = scale.experience_to_model(experience);
        let from_data = goal_from_data(
            &scaled,
            &|x: &[f64]| goal_of(&scale.vector_to_world(x)),
            seed,
        );
        let goal_of_model = |x: &[f64]| {
            goal_of(&scale.vector_to_world(x))
                .or_else(|| from_data.as_ref().map(|c| c.probability(x) > 0.5))
        };
        let mut model =
            super::abstract_experience(&scaled, &goal_of_model, &config.params, seed, progress);
        model.goal_from_data = from_data
            .as_ref()
            .map(|c| (c.variables.clone(), c.cv_score));
        (scale, model)
    };
    let (mut scale, mut model) = learn(&experience);
    // Novelty-seeking exploration ([`Strategy::Novelty`]) with the same options, its
    // experience learned; its seconds go to the stages they were spent in.
    let retry = |timings: &mut Vec<StageTime>,
                 goal_runs: usize|
     -> Result<(Experience, Scale, Model), CompileError> {
        let t = Instant::now();
        progress("explore", 0, 1);
        // As `explore_by` with `Strategy::Novelty` when `goal_runs` is 1.
        let mut exp = crate::explore::explore_novelty_until_goals(
            env,
            &options,
            &config.explore,
            &crate::explore::NoveltyConfig::default(),
            NOVELTY_BATCHES,
            goal_runs,
            &mut crate::rng::seeded(seed),
        );
        exp.world = world.to_string();
        exp.seed = seed;
        if let Some(e) = non_finite(&exp) {
            return Err(e);
        }
        if let Some(st) = timings.iter_mut().find(|st| st.stage == "explore") {
            st.seconds += t.elapsed().as_secs_f64();
        }
        let (scale, model) = learn(&exp);
        Ok((exp, scale, model))
    };
    // The stages' seconds of `model` count those of `first` too.
    let add_seconds = |model: &mut Model, first: &[StageTime]| {
        for st in &mut model.timings {
            st.seconds += first
                .iter()
                .filter(|f| f.stage == st.stage)
                .map(|f| f.seconds)
                .sum::<f64>();
        }
    };
    // Uniform exploration can reach the goal too seldom to learn the way there: on the stock
    // map (seed 12) it picked up the gold once in 40,000 option runs, one transition, too
    // few for a partition, so no learned symbol holds the gold. Novelty-seeking exploration
    // returns to such rare places; its experience replaces the uniform one, as when uniform
    // exploration never reaches the goal.
    if model.goal.is_none() && may_retry {
        let (exp, s2, mut m2) = retry(&mut timings, 1)?;
        add_seconds(&mut m2, &model.timings);
        (experience, scale, model) = (exp, s2, m2);
        may_retry = false;
        explored_by = Some(Strategy::Novelty);
    }
    // Novelty-seeking exploration stops a batch after the one that first reached the goal:
    // random world 709 `--vary` (seed 1) reached it 3 times in 80,000 runs, too few for a
    // symbol of the gold held at home, and the compile said no symbols satisfy the goal.
    // It explores on, with the same draws first, until the goal has been reached
    // [`NOVELTY_GOAL_RUNS`] times or its batches are spent.
    let goal_runs = experience.transitions.iter().filter(|t| t.goal).count();
    if model.goal.is_none()
        && explored_by == Some(Strategy::Novelty)
        && (1..NOVELTY_GOAL_RUNS).contains(&goal_runs)
    {
        let (exp, s2, mut m2) = retry(&mut timings, NOVELTY_GOAL_RUNS)?;
        add_seconds(&mut m2, &model.timings);
        (experience, scale, model) = (exp, s2, m2);
    }
    if model.goal.is_none() {
        timings.extend(model.timings.iter().cloned());
        return Err(CompileError::NoGoal(GoalEvidence {
            unobserved: env.goal_unobserved(),
            ..GoalEvidence::of(&experience, &goal_of)
        }));
    }
    let t = Instant::now();
    progress("emit", 0, 1);
    let emit_model = |scale: &Scale, model: &Model, experience: &Experience| {
        let describe = super::scale::Described {
            inner: describe,
            scale,
        };
        let names = naming::names(model, config.style, &describe);
        let header = format!(
            "Compiled by tsc {} from `{}` (seed {seed}): {} options, {} transitions, {} partitions, {} factors, {} symbols, {} operators.",
            env!("CARGO_PKG_VERSION"),
            world,
            experience.options.len(),
            experience.transitions.len(),
            model.partitioning.partitions.len(),
            model.factors.len(),
            model.symbols.symbols.len(),
            model.operators.len()
        );
        let emitted = emit::emit(model, &names, world, &header).map_err(CompileError::Emit)?;
        Ok::<_, CompileError>((names, emitted))
    };
    let (mut names, mut emitted) = emit_model(&scale, &model, &experience)?;
    let mut emit_s = t.elapsed().as_secs_f64();
    // A goal that exploration reached but that no sequence of the learned operators reaches
    // (the all-outcomes determinisation of the emitted task): an effect on the way was seen
    // too seldom to be learned. Random world 329 of `tools/random-world.py` (a key picked
    // up before a one-way drop, the drop taken soon in most episodes): uniform exploration
    // picked up the key twice in 40,000 option runs, too few for a partition, and no plan
    // reached the gold; novelty-seeking exploration's model reaches it in 20 of 20 rollouts
    // on seeds 0 and 2. Its model is kept when its goal is reachable; else the first stays.
    if may_retry && goal_reachable(&emitted) == Some(false) {
        let (exp, s2, mut m2) = retry(&mut timings, 1)?;
        if m2.goal.is_some() {
            let t = Instant::now();
            let (n2, e2) = emit_model(&s2, &m2, &exp)?;
            emit_s += t.elapsed().as_secs_f64();
            if goal_reachable(&e2) != Some(false) {
                add_seconds(&mut m2, &model.timings);
                (experience, scale, model, names, emitted) = (exp, s2, m2, n2, e2);
                explored_by = Some(Strategy::Novelty);
            }
        }
    }
    timings.extend(model.timings.iter().cloned());
    timings.push(StageTime {
        stage: "emit",
        seconds: emit_s,
    });
    Ok(Compiled {
        explored_by,
        options,
        discovery,
        experience,
        model,
        scale,
        names,
        emitted,
        timings,
    })
}
