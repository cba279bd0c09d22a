//! The Skills-to-Symbols abstraction: experience → partitions → preconditions and effects →
//! factors → symbols → operators → init and goal → a checked PPDDL domain.
//!
//! Takes an [`Experience`] (what `explore` gathered with the discovered options) and the
//! world's goal evaluated on observations; gives a [`Model`]: every stage's typed result,
//! from which `emit` builds the PPDDL domain and problem. Follows Konidaris, Kaelbling and
//! Lozano-Pérez, "From Skills to Symbols" (JAIR 61, 2018) and the defaults of its reference
//! implementation; each stage's module says where it departs from them and why.
//! Pure: no I/O, all randomness from the seed (one stream per stage and partition, so the
//! result does not depend on the number of threads).

pub mod closed_loop;
pub mod effect;
pub mod emit;
pub mod explain;
pub mod factor;
pub mod initgoal;
pub mod naming;
pub mod operator;
pub mod partition;
pub mod pipeline;
pub mod precondition;
pub mod scale;
pub mod svm;
pub mod symbol;

use crate::explore::Experience;
use crate::rng::{stream, Stream};
use effect::{Density, DensityParams};
use factor::Factor;
use initgoal::{Goal, GoalParams};
use operator::{Operator, OperatorParams};
use partition::{PartitionParams, Partitioning};
use precondition::{ClassifierParams, Precondition};
use symbol::{SymbolParams, Symbols};

/// Settings of every stage.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Params {
    /// Stage 1: partitions.
    pub partition: PartitionParams,
    /// Stage 2: preconditions.
    pub classifier: ClassifierParams,
    /// Stage 3: effect densities (also the symbols' densities).
    pub density: DensityParams,
    /// Stage 4: symbols.
    pub symbol: SymbolParams,
    /// Stage 5: operators.
    pub operator: OperatorParams,
    /// Stage 6: the goal.
    pub goal: GoalParams,
    /// Worker threads for the per-partition stages (0: as many as the machine has).
    pub threads: usize,
}

/// Wall time of one stage.
#[derive(Debug, Clone, PartialEq)]
pub struct StageTime {
    /// The stage's name: `partition`, `preconditions`, `effects`, `symbols`, `operators`,
    /// `init and goal` (and, for a whole compile, `discover`, `explore`, `emit`).
    pub stage: &'static str,
    /// Its wall time, in seconds.
    pub seconds: f64,
}

/// Everything the pass learned.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Names of the state variables, in order (the experience's).
    pub variables: Vec<String>,
    /// Labels of the options, in order (the experience's).
    pub options: Vec<String>,
    /// Stage 1: the options' transitions in partitions.
    pub partitioning: Partitioning,
    /// Per partition.
    pub preconditions: Vec<Precondition>,
    /// Per partition, per outcome: the density of the next state over the outcome's mask
    /// (`None` for a no-change outcome).
    pub effects: Vec<Vec<Option<Density>>>,
    /// The factors: the state variables grouped by the outcomes that change them.
    pub factors: Vec<Factor>,
    /// The symbols over the factors.
    pub symbols: Symbols,
    /// The operators, in partition order (one option's operators on the same symbols merged
    /// when [`OperatorParams::merge`]).
    pub operators: Vec<Operator>,
    /// The start symbols (one per factor), in increasing order.
    pub init: Vec<usize>,
    /// The goal symbols; `None` when no combination of symbols reaches the goal.
    pub goal: Option<Goal>,
    /// Where the goal test asked a classifier learned from the experience
    /// ([`pipeline::goal_from_data`]): the variables it reads and its cross-validated
    /// accuracy.
    pub goal_from_data: Option<(Vec<usize>, f64)>,
    /// Wall time of each stage, in order.
    pub timings: Vec<StageTime>,
}

/// Reports progress: (stage, done, total).
pub type Progress<'a> = &'a (dyn Fn(&str, usize, usize) + Sync);

/// Runs `f(i)` for i in 0..n on `threads` threads; results in index order.
#[expect(
    clippy::expect_used,
    reason = "every worker fills its slot before the scope ends"
)]
pub fn parallel_map<T: Send>(
    n: usize,
    threads: usize,
    progress: &(dyn Fn(usize) + Sync),
    f: &(dyn Fn(usize) -> T + Sync),
) -> Vec<T> {
    let threads = threads.clamp(1, n.max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let slots: Vec<std::sync::Mutex<Option<T>>> =
        (0..n).map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                if i >= n {
                    break;
                }
                let r = f(i);
                *slots[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(d);
            });
        }
    });
    slots
        .into_iter()
        .map(|m| {
            m.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .expect("every slot is filled")
        })
        .collect()
}

/// Noise transitions of one option that the precondition stage considers at most.
const MAX_NOISE: usize = 2000;

/// Per state variable: the width of the values it takes in the experience's states.
fn variable_ranges(exp: &Experience) -> Vec<f64> {
    let dim = exp.variables.len();
    let mut lo = vec![f64::INFINITY; dim];
    let mut hi = vec![f64::NEG_INFINITY; dim];
    for t in &exp.transitions {
        for x in [&t.state, &t.next_state] {
            for v in 0..dim.min(x.len()) {
                lo[v] = lo[v].min(x[v]);
                hi[v] = hi[v].max(x[v]);
            }
        }
    }
    lo.iter()
        .zip(&hi)
        .map(|(l, h)| if h > l { h - l } else { 0.0 })
        .collect()
}

/// The whole pass.
pub fn abstract_experience(
    exp: &Experience,
    goal_of: &(dyn Fn(&[f64]) -> Option<bool> + Sync),
    params: &Params,
    seed: u64,
    progress: Progress,
) -> Model {
    let threads = if params.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        params.threads
    };
    let mut timings = Vec::new();
    let mut clock = std::time::Instant::now();
    let mut lap = |stage: &'static str, timings: &mut Vec<StageTime>| {
        let now = std::time::Instant::now();
        timings.push(StageTime {
            stage,
            seconds: (now - clock).as_secs_f64(),
        });
        clock = now;
    };

    // 1. Partitions.
    progress("partition", 0, 1);
    let partitioning =
        partition::partition(exp, &params.partition, &mut stream(seed, Stream::Partition));
    let parts = &partitioning.partitions;
    lap("partition", &mut timings);

    // 2. Preconditions.
    // The noise each partition's negatives may draw on: at most `MAX_NOISE` of an option's,
    // evenly spaced (the grouping is quadratic in it; an option with that much noise has an
    // effect DBSCAN does not resolve, not a few rare runs).
    let noise: Vec<Vec<usize>> = partitioning
        .noise
        .iter()
        .map(|n| {
            let step = n.len().div_ceil(MAX_NOISE).max(1);
            n.iter().step_by(step).copied().collect()
        })
        .collect();
    // The experience's ranges (1 where a variable takes one value), for the noise rule.
    let span = partition::ranges(exp);
    let radius: Vec<f64> = variable_ranges(exp)
        .iter()
        .map(|r| r * params.partition.unlike_noise)
        .collect();
    // Per option with partitions: the states where it cannot start (once, not once per
    // partition).
    let cannot: Vec<Vec<&[f64]>> = (0..exp.options.len())
        .map(|o| {
            if !parts.iter().any(|p| p.option == o) {
                return Vec::new();
            }
            exp.initiation
                .iter()
                .filter(|s| (s.can_start >> o) & 1 == 0)
                .map(|s| s.state.as_slice())
                .collect()
        })
        .collect();
    // Partition p's negatives but for where its option cannot start (`cannot`), in
    // groups: each other partition of the option (inert ones included), then the noise.
    let others_of = |p: usize| -> Vec<Vec<&[f64]>> {
        let part = &parts[p];
        let o = part.option;
        let mut others: Vec<Vec<&[f64]>> = Vec::new();
        let all = parts
            .iter()
            .map(|x| (true, x))
            .chain(partitioning.inert.iter().map(|x| (false, x)));
        for (q, (active, other)) in all.enumerate() {
            if other.option == o && !(active && q == p) {
                others.push(
                    other
                        .transitions()
                        .iter()
                        .map(|&t| exp.transitions[t].state.as_slice())
                        .collect(),
                );
            }
        }
        // And, one group per effect, the option's noise transitions (too few alike to
        // form a partition) whose effect is not this partition's, but for those that
        // started where the partition's own runs did (on every variable at once): a
        // lever's redraw that landed within the change tolerance of the old angle
        // "changed nothing" from amid the pulls that flipped it. That is the option's
        // chance there, not where it cannot run; as negatives (each group weighs as
        // much as a partition) they cut holes in the precondition.
        let groups = part.unexplained_noise(exp, &noise[o], &radius);
        if !groups.is_empty() {
            let own = partition::Starts::of(exp, &part.transitions(), &span, &params.partition);
            for g in groups {
                let g: Vec<&[f64]> = g
                    .iter()
                    .map(|&t| exp.transitions[t].state.as_slice())
                    .filter(|s| !own.contains(s))
                    .collect();
                if !g.is_empty() {
                    others.push(g);
                }
            }
        }
        others
    };
    let preconditions = parallel_map(
        parts.len(),
        threads,
        &|d| progress("preconditions", d, parts.len()),
        &|p| {
            let part = &parts[p];
            let pos: Vec<&[f64]> = part
                .transitions()
                .iter()
                .map(|&t| exp.transitions[t].state.as_slice())
                .collect();
            // Negatives in groups: where the option cannot start, then the others.
            let others = others_of(p);
            let mut neg: Vec<&[&[f64]]> = vec![&cannot[part.option]];
            neg.extend(others.iter().map(|g| g.as_slice()));
            precondition::learn_grouped(
                &pos,
                &neg,
                &params.classifier,
                &mut stream(seed, Stream::Precondition(p)),
            )
        },
    );
    lap("preconditions", &mut timings);

    // 3. Effects.
    let effects: Vec<Vec<Option<Density>>> = parallel_map(
        parts.len(),
        threads,
        &|d| progress("effects", d, parts.len()),
        &|p| {
            parts[p]
                .outcomes
                .iter()
                .enumerate()
                .map(|(o, out)| {
                    if out.mask.is_empty() {
                        return None;
                    }
                    let rows: Vec<Vec<f64>> = out
                        .transitions
                        .iter()
                        .map(|&t| {
                            out.mask
                                .iter()
                                .map(|&v| exp.transitions[t].next_state[v])
                                .collect()
                        })
                        .collect();
                    Some(Density::fit(
                        out.mask.clone(),
                        &rows,
                        &params.density,
                        &mut stream(seed, Stream::Effect(p, o)),
                    ))
                })
                .collect()
        },
    );
    lap("effects", &mut timings);

    progress("symbols", 0, 1);
    // 4. Factors and symbols.
    let factors = factor::factors(parts, exp.variables.len());
    let symbols = symbol::symbols(
        &effects,
        &factors,
        &exp.starts,
        &params.symbol,
        &params.density,
        &mut stream(seed, Stream::Symbols),
    );
    lap("symbols", &mut timings);

    // 5. Operators.
    let per_part = parallel_map(
        parts.len(),
        threads,
        &|d| progress("operators", d, parts.len()),
        &|p| {
            operator::operators_of(
                p,
                &parts[p],
                &preconditions[p],
                exp,
                &factors,
                &symbols,
                &params.operator,
                &|| {
                    let mut groups = vec![cannot[parts[p].option].clone()];
                    groups.extend(others_of(p));
                    groups
                },
                &mut stream(seed, Stream::Operators(p)),
            )
        },
    );
    let operators: Vec<Operator> = per_part.into_iter().flatten().collect();
    let operators = if params.operator.merge {
        operator::merge_same_option(operators, parts, params.operator.certain)
    } else {
        operators
    };
    lap("operators", &mut timings);

    progress("init and goal", 0, 1);
    // 6. Init and goal.
    let init = initgoal::init(&symbols);
    let goal = initgoal::goal(
        exp,
        &factors,
        &symbols,
        goal_of,
        &params.goal,
        &mut stream(seed, Stream::InitGoal),
    );
    lap("init and goal", &mut timings);

    Model {
        variables: exp.variables.clone(),
        options: exp.options.clone(),
        partitioning,
        preconditions,
        effects,
        factors,
        symbols,
        operators,
        init,
        goal,
        goal_from_data: None,
        timings,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng;

    #[test]
    fn parallel_map_keeps_order_and_streams_are_independent() {
        let r = parallel_map(50, 3, &|_| {}, &|i| i * i);
        assert_eq!(r, (0..50).map(|i| i * i).collect::<Vec<_>>());
        let mut a = stream(1, Stream::Precondition(3));
        let mut b = stream(1, Stream::Precondition(4));
        let mut c = stream(1, Stream::Precondition(3));
        let (x, y, z) = (rng::unit(&mut a), rng::unit(&mut b), rng::unit(&mut c));
        assert_ne!(x, y);
        assert_eq!(x, z);
    }

    /// A pull sets a lever low from high (it cannot run from low); one run in a hundred its
    /// angle is drawn again so near the old one that nothing counts as changed, too sparse
    /// for a cluster: noise amid the pulls' own start states. It is the pull's chance, not a place where the
    /// pull cannot run: the operator keeps applicability 1 (as negatives, the runs cut
    /// holes in the precondition and the model said 0.8 to 0.9).
    #[test]
    fn stray_runs_amid_a_partitions_starts_are_not_its_negatives() {
        let mut r = rng::seeded(8);
        let mut exp = partition::tests::experience(&["x", "lever"], "pull", Vec::new());
        for i in 0..1500 {
            let x = [0.2, 0.21, 0.22][i % 3];
            let a = rng::uniform(&mut r, 0.85, 1.0);
            let next = if i % 100 == 7 {
                a
            } else {
                rng::uniform(&mut r, 0.0, 0.15)
            };
            exp.transitions.push(partition::tests::transition(
                vec![x, a],
                vec![x, next],
                -1.0,
            ));
            exp.initiation.push(crate::explore::InitiationSample {
                episode: 0,
                step: i as u32,
                state: vec![x, rng::uniform(&mut r, 0.0, 0.15)],
                can_start: 0,
            });
            if i % 30 == 0 {
                exp.starts.push(vec![x, a]);
            }
        }
        let goal = |s: &[f64]| Some(s[1] < 0.5);
        let m = abstract_experience(&exp, &goal, &Params::default(), 3, &|_, _, _| {});
        assert!(!m.partitioning.noise[0].is_empty(), "the strays are noise");
        let pulls: Vec<&operator::Operator> = m.operators.iter().collect();
        assert!(!pulls.is_empty());
        for op in pulls {
            assert!(op.applicability >= 0.95, "{}", op.applicability);
        }
    }

    #[test]
    fn the_line_world_abstracts_end_to_end() {
        let exp = partition::tests::line_world(1500, 4);
        let goal = |s: &[f64]| Some(s[0] > 0.85 && s[1] > 0.5);
        let m = abstract_experience(&exp, &goal, &Params::default(), 7, &|_, _, _| {});
        // Factors: x and the lever.
        assert_eq!(m.factors.len(), 2);
        // Operators: right from either side, pull from lever up and from lever down.
        assert!(m.operators.len() >= 4, "{}", m.operators.len());
        let g = m.goal.as_ref().unwrap();
        assert_eq!(g.symbols.len(), 2);
        // The same seed gives the same model (timings aside).
        let mut n = abstract_experience(
            &exp,
            &goal,
            &Params {
                threads: 1,
                ..Params::default()
            },
            7,
            &|_, _, _| {},
        );
        n.timings = m.timings.clone();
        assert_eq!(m, n);
    }
}
