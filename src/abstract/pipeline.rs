//! The whole compile of a world: discover options, explore with them, abstract, name, emit.
//!
//! Takes a world behind [`Env`] (or an experience already gathered) and a seed; gives a
//! [`Compiled`]: the options, the experience, the model, the names and the checked PPDDL text,
//! with the time of each stage. The seeds are those of `tsc discover --seed S` and
//! `tsc explore --seed S`, so `tsc compile W --seed S` and `tsc explore W --seed S -o D` then
//! `tsc compile W --from-experience D --seed S` give the same domain.

use super::emit::{self, Emitted};
use super::naming::{self, Describe, Names, Style};
use super::{Model, Params, Progress, StageTime};
use crate::discover::{DiscoverConfig, Opt};
use crate::explore::{Experience, ExploreConfig, MAX_OPTIONS};
use crate::sim::Env;
use std::time::Instant;

#[derive(Debug, Clone, PartialEq, Default)]
pub struct CompileConfig {
    pub discover: DiscoverConfig,
    pub explore: ExploreConfig,
    pub params: Params,
    pub style: Style,
}

#[derive(Debug, Clone)]
pub struct Compiled {
    pub options: Vec<Opt>,
    pub experience: Experience,
    pub model: Model,
    pub names: Names,
    pub emitted: Emitted,
    /// Every stage, discovery and exploration included (0 when the experience was given).
    pub timings: Vec<StageTime>,
}

#[derive(Debug, Clone)]
pub enum CompileError {
    NoOptions,
    TooManyOptions(usize),
    /// The experience's options are not the world's.
    Options(String),
    /// No combination of symbols satisfies the world's goal.
    NoGoal,
    /// The emitted PPDDL does not check: a bug of the pass.
    Emit(Vec<crate::diag::Diagnostic>),
}

impl std::fmt::Display for CompileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CompileError::NoOptions => write!(f, "discovery found no options"),
            CompileError::TooManyOptions(n) => write!(
                f,
                "{n} options found, an experience holds at most {MAX_OPTIONS}"
            ),
            CompileError::Options(e) => {
                write!(f, "the experience's options do not fit the world: {e}")
            }
            CompileError::NoGoal => write!(
                f,
                "no combination of the learned symbols satisfies the world's goal"
            ),
            CompileError::Emit(_) => write!(
                f,
                "the emitted domain does not check (a bug of `tsc compile`)"
            ),
        }
    }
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
    let (options, experience) = match experience {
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
            let opts =
                crate::discover::discover(env, &config.discover, &mut crate::rng::seeded(seed))
                    .opts();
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
            let mut exp =
                crate::explore::explore(env, &opts, &config.explore, &mut crate::rng::seeded(seed));
            exp.world = world.to_string();
            exp.seed = seed;
            timings.push(StageTime {
                stage: "explore",
                seconds: t.elapsed().as_secs_f64(),
            });
            (opts, exp)
        }
    };
    let goal_of = |obs: &[f64]| env.goal_of_observation(obs);
    let model = super::abstract_experience(&experience, &goal_of, &config.params, seed, progress);
    timings.extend(model.timings.iter().cloned());
    if model.goal.is_none() {
        return Err(CompileError::NoGoal);
    }
    let t = Instant::now();
    let names = naming::names(&model, config.style, describe);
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
    let emitted = emit::emit(&model, &names, world, &header).map_err(CompileError::Emit)?;
    timings.push(StageTime {
        stage: "emit",
        seconds: t.elapsed().as_secs_f64(),
    });
    Ok(Compiled {
        options,
        experience,
        model,
        names,
        emitted,
        timings,
    })
}
