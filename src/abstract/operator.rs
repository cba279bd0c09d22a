//! Stage 5: operators.
//!
//! Takes the partitions with their preconditions, the factors and the symbols; gives the
//! [`Operator`]s (Skills to Symbols, JAIR 2018, §4.4 and the reference implementation): for
//! each partition, the factors its precondition reads; on each, the candidate symbols; for
//! each combination of candidates, the probability that a state drawn from those symbols lies
//! in the initiation set: the share of [`OperatorParams::samples`] draws that the precondition
//! classifier accepts (probability at least one half). A draw is one of the states a symbol was
//! built from (a kernel centre), not a smoothed sample. The reference averages the
//! classifier's probabilities instead; Platt scaling fitted on a small partition (a gold
//! pickup seen 11 times) gives 0.8 deep inside its region, so every such operator got a
//! failure outcome of 0.2 that the world does not have, and the model's goal probability fell
//! far below the world's success rate (0.84 against 0.99 on the Treasure Game). A combination above [`OperatorParams::threshold`] (0.1)
//! is an operator; below [`OperatorParams::certain`] (0.95) it gets a failure outcome with
//! the remaining probability. Outcomes add the outcome's symbols and delete the other symbols
//! of the factors they change; the reward is the outcome's mean reward.
//!
//! One difference from the reference, which takes every combination of a factor's symbols:
//! a combination is examined only if some start state of the partition lies in the support
//! of all its symbols at once (each symbol's centres' box widened by three bandwidths). The
//! classifier's verdict on a combination far from every start state it was trained on is
//! extrapolation: the agent's column 3 seen on other floors and its floor 8 seen in other
//! columns do not make column 3 of floor 8 a place the option was seen to start from. The
//! pruning also keeps the product small (the paper's 1528 operators are mostly such
//! combinations).

use super::factor::Factor;
use super::partition::Partition;
use super::precondition::Precondition;
use super::symbol::Symbols;
use crate::explore::Experience;
use crate::rng::Rng;

#[derive(Debug, Clone, PartialEq)]
pub struct OperatorParams {
    pub samples: usize,
    pub threshold: f64,
    pub certain: f64,
    /// Bandwidths by which a symbol's support is widened for the candidate test.
    pub support_bandwidths: f64,
    /// Combinations examined per partition at most (those of the first start states, in
    /// the order of the partition's transitions).
    pub max_combinations: usize,
}

impl Default for OperatorParams {
    fn default() -> Self {
        OperatorParams {
            samples: 100,
            threshold: 0.1,
            certain: 0.95,
            support_bandwidths: 3.0,
            max_combinations: 20_000,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct OpOutcome {
    pub probability: f64,
    pub add: Vec<usize>,
    pub delete: Vec<usize>,
    /// The mean reward of the option's executions with this outcome (0 for failure).
    pub reward: f64,
    /// The failure outcome: `(not (notfailed))`.
    pub failure: bool,
    /// The partition's outcome it stands for (`None` for failure).
    pub source: Option<usize>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Operator {
    pub partition: usize,
    /// Its rank among the partition's operators.
    pub index: usize,
    /// Symbols required, in increasing order.
    pub precondition: Vec<usize>,
    /// P(the state drawn from the precondition's symbols is in the initiation set).
    pub applicability: f64,
    pub outcomes: Vec<OpOutcome>,
}

/// Fills `state`'s entries of factor `f` with one of the states symbol `s` was built from.
fn draw(symbols: &Symbols, s: usize, state: &mut [f64], rng: &mut Rng, buf: &mut Vec<f64>) {
    let d = &symbols.symbols[s].density;
    buf.resize(d.variables.len(), 0.0);
    d.sample_centre(rng, buf);
    for (k, &v) in d.variables.iter().enumerate() {
        state[v] = buf[k];
    }
}

/// The operators of one partition.
#[allow(clippy::too_many_arguments)]
pub fn operators_of(
    p: usize,
    part: &Partition,
    pre: &Precondition,
    exp: &Experience,
    factors: &[Factor],
    symbols: &Symbols,
    params: &OperatorParams,
    rng: &mut Rng,
) -> Vec<Operator> {
    let nvars = exp.variables.len();
    let of = super::factor::factor_of_variable(factors, nvars);
    let mut pre_factors: Vec<usize> = pre.variables.iter().map(|&v| of[v]).collect();
    pre_factors.sort_unstable();
    pre_factors.dedup();
    let starts: Vec<&[f64]> = part
        .transitions()
        .iter()
        .map(|&t| exp.transitions[t].state.as_slice())
        .collect();
    // Each candidate symbol's support, computed once.
    let mut support: std::collections::HashMap<usize, super::effect::Support> = Default::default();
    for &f in &pre_factors {
        for &s in &symbols.by_factor[f] {
            support.insert(
                s,
                symbols.symbols[s]
                    .density
                    .support(params.support_bandwidths),
            );
        }
    }
    // Candidates per factor: symbols whose support holds a start state.
    let mut cands: Vec<Vec<usize>> = Vec::new();
    let mut v = Vec::new();
    for &f in &pre_factors {
        let vars = &factors[f].variables;
        let mut c: Vec<usize> = symbols.by_factor[f]
            .iter()
            .copied()
            .filter(|&s| {
                starts.iter().any(|st| {
                    v.clear();
                    v.extend(vars.iter().map(|&u| st[u]));
                    support[&s].covers(&v)
                })
            })
            .collect();
        c.sort_unstable();
        cands.push(c);
    }
    if cands.iter().any(|c| c.is_empty()) {
        return Vec::new();
    }
    // Combinations: those whose symbols all hold one start state at once (on each factor,
    // the candidates covering it; their product), as indices into `cands`.
    let mut combos: std::collections::BTreeSet<Vec<usize>> = Default::default();
    let mut x = Vec::new();
    'starts: for st in &starts {
        let mut per: Vec<Vec<usize>> = Vec::with_capacity(cands.len());
        for (c, &f) in cands.iter().zip(&pre_factors) {
            x.clear();
            x.extend(factors[f].variables.iter().map(|&u| st[u]));
            let here: Vec<usize> = (0..c.len())
                .filter(|&i| support[&c[i]].covers(&x))
                .collect();
            if here.is_empty() {
                continue 'starts;
            }
            per.push(here);
        }
        let mut idx = vec![0usize; per.len()];
        loop {
            if combos.len() >= params.max_combinations {
                break 'starts;
            }
            combos.insert(idx.iter().enumerate().map(|(k, &i)| per[k][i]).collect());
            let mut k = 0;
            while k < idx.len() {
                idx[k] += 1;
                if idx[k] < per[k].len() {
                    break;
                }
                idx[k] = 0;
                k += 1;
            }
            if k == idx.len() {
                break;
            }
        }
    }
    let mut ops = Vec::new();
    let mut state = vec![0.0; nvars];
    let mut buf = Vec::new();
    for idx in &combos {
        let combo: Vec<usize> = idx.iter().enumerate().map(|(k, &i)| cands[k][i]).collect();
        let mut total = 0.0;
        for _ in 0..params.samples {
            for &s in &combo {
                draw(symbols, s, &mut state, rng, &mut buf);
            }
            total += f64::from(u8::from(pre.accepts(&state)));
        }
        let prob = if params.samples == 0 {
            0.0
        } else {
            total / params.samples as f64
        };
        if prob > params.threshold {
            ops.push(build(
                p,
                part,
                &combo,
                &pre_factors,
                prob,
                exp,
                factors,
                symbols,
                params,
                ops.len(),
            ));
        }
    }
    ops
}

#[allow(clippy::too_many_arguments)]
fn build(
    p: usize,
    part: &Partition,
    combo: &[usize],
    pre_factors: &[usize],
    prob: f64,
    exp: &Experience,
    factors: &[Factor],
    symbols: &Symbols,
    params: &OperatorParams,
    index: usize,
) -> Operator {
    let mut outcomes: Vec<OpOutcome> = Vec::new();
    let scale = if prob < params.certain { prob } else { 1.0 };
    for (o, out) in part.outcomes.iter().enumerate() {
        let add = symbols.effects[p][o].clone();
        let mut delete = Vec::new();
        for (fi, f) in factors.iter().enumerate() {
            if !f.variables.iter().all(|v| out.mask.contains(v)) || out.mask.is_empty() {
                continue;
            }
            match pre_factors.iter().position(|&g| g == fi) {
                Some(k) => {
                    if !add.contains(&combo[k]) {
                        delete.push(combo[k]);
                    }
                }
                None => delete.extend(
                    symbols.by_factor[fi]
                        .iter()
                        .copied()
                        .filter(|s| !add.contains(s)),
                ),
            }
        }
        // A symbol both required and added stays; it is neither added nor deleted.
        let add: Vec<usize> = add.into_iter().filter(|s| !combo.contains(s)).collect();
        delete.sort_unstable();
        let reward = out
            .transitions
            .iter()
            .map(|&t| exp.transitions[t].reward)
            .sum::<f64>()
            / out.transitions.len().max(1) as f64;
        let probability = out.probability * scale;
        match outcomes
            .iter_mut()
            .find(|c| c.add == add && c.delete == delete)
        {
            Some(c) => {
                c.reward = (c.reward * c.probability + reward * probability)
                    / (c.probability + probability);
                c.probability += probability;
            }
            None => outcomes.push(OpOutcome {
                probability,
                add,
                delete,
                reward,
                failure: false,
                source: Some(o),
            }),
        }
    }
    if prob < params.certain {
        outcomes.push(OpOutcome {
            probability: 1.0 - prob,
            add: vec![],
            delete: vec![],
            reward: 0.0,
            failure: true,
            source: None,
        });
    }
    let mut precondition = combo.to_vec();
    precondition.sort_unstable();
    Operator {
        partition: p,
        index,
        precondition,
        applicability: prob,
        outcomes,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::abstraction::effect::Density;
    use crate::abstraction::partition::tests::{experience, transition};
    use crate::abstraction::partition::Outcome;
    use crate::abstraction::precondition::Classifier;
    use crate::abstraction::symbol::{Origin, Symbol};
    use crate::rng;

    fn point(v: usize, x: f64) -> Density {
        Density {
            variables: vec![v],
            points: vec![x - 0.002, x, x + 0.002],
            bandwidth: 0.001,
        }
    }

    /// One factor x (variable 0), symbols at 0.2, 0.5, 0.8; a lever (variable 1) up or down.
    /// The partition starts at x = 0.5 only; it moves to 0.8 with 0.7, else stays.
    #[test]
    fn combinations_above_the_threshold_become_operators() {
        let factors = vec![
            Factor {
                variables: vec![0],
                changed_by: vec![(0, 0)],
            },
            Factor {
                variables: vec![1],
                changed_by: vec![],
            },
        ];
        let sym = |f, d| Symbol {
            factor: f,
            density: d,
            origins: vec![Origin::Start],
        };
        let symbols = Symbols {
            symbols: vec![
                sym(0, point(0, 0.2)),
                sym(0, point(0, 0.5)),
                sym(0, point(0, 0.8)),
                sym(1, point(1, 0.0)),
                sym(1, point(1, 1.0)),
            ],
            effects: vec![vec![vec![2], vec![]]],
            start: vec![0, 3],
            by_factor: vec![vec![0, 1, 2], vec![3, 4]],
        };
        let tr = |x: f64, nx: f64| transition(vec![x, 0.0], vec![nx, 0.0], -3.0);
        let exp = experience(
            &["x", "lever"],
            "(go, {})",
            vec![tr(0.5, 0.8), tr(0.5, 0.8), tr(0.501, 0.5), tr(0.5, 0.8)],
        );
        let part = Partition {
            option: 0,
            index: 0,
            outcomes: vec![
                Outcome {
                    mask: vec![0],
                    transitions: vec![0, 1, 3],
                    probability: 0.75,
                },
                Outcome {
                    mask: vec![],
                    transitions: vec![2],
                    probability: 0.25,
                },
            ],
        };
        // A precondition on x alone that a hand-made classifier answers: inside |x − 0.5| < 0.05.
        let svm = crate::abstraction::svm::Svm {
            gamma: 400.0,
            support: vec![0.5],
            dim: 1,
            coef: vec![1.0],
            rho: 0.5,
        };
        let platt = crate::abstraction::svm::Platt { a: -30.0, b: 0.0 };
        let pre = Precondition {
            variables: vec![0],
            model: Classifier::Svm { svm, platt },
            cv_score: 1.0,
            c: 1.0,
            gamma: 400.0,
        };
        let ops = operators_of(
            0,
            &part,
            &pre,
            &exp,
            &factors,
            &symbols,
            &OperatorParams::default(),
            &mut rng::seeded(1),
        );
        // Only the symbol at 0.5 covers a start state, and it is inside: one operator.
        assert_eq!(ops.len(), 1);
        let op = &ops[0];
        assert_eq!(op.precondition, vec![1]);
        assert!(op.applicability > 0.95);
        assert_eq!(op.outcomes.len(), 2);
        assert_eq!(op.outcomes[0].add, vec![2]);
        assert_eq!(op.outcomes[0].delete, vec![1]);
        assert!((op.outcomes[0].probability - 0.75).abs() < 1e-12);
        assert_eq!(op.outcomes[0].reward, -3.0);
        assert!(op.outcomes[1].add.is_empty() && op.outcomes[1].delete.is_empty());
    }

    /// Two factors, x and y, each with symbols at 0.2 and 0.8; the partition was seen to start
    /// at (0.2, 0.2) and (0.8, 0.8) only, and its classifier says yes everywhere. The two
    /// combinations no start state shows, (0.2, 0.8) and (0.8, 0.2), are no operators: each
    /// symbol holds a start state, but not together.
    #[test]
    fn combinations_need_a_start_state_in_all_their_symbols_at_once() {
        let factors: Vec<Factor> = (0..2)
            .map(|v| Factor {
                variables: vec![v],
                changed_by: vec![],
            })
            .collect();
        let sym = |f: usize, x: f64| Symbol {
            factor: f,
            density: point(f, x),
            origins: vec![Origin::Start],
        };
        let symbols = Symbols {
            symbols: vec![sym(0, 0.2), sym(0, 0.8), sym(1, 0.2), sym(1, 0.8)],
            effects: vec![vec![vec![]]],
            start: vec![0, 2],
            by_factor: vec![vec![0, 1], vec![2, 3]],
        };
        let tr = |x: f64| transition(vec![x, x], vec![x, x], -1.0);
        let exp = experience(&["x", "y"], "(go, {})", vec![tr(0.2), tr(0.8), tr(0.2)]);
        let part = Partition {
            option: 0,
            index: 0,
            outcomes: vec![Outcome {
                mask: vec![],
                transitions: vec![0, 1, 2],
                probability: 1.0,
            }],
        };
        let pre = Precondition {
            variables: vec![0, 1],
            model: Classifier::Constant(1.0),
            cv_score: 1.0,
            c: 0.0,
            gamma: 0.0,
        };
        let ops = operators_of(
            0,
            &part,
            &pre,
            &exp,
            &factors,
            &symbols,
            &OperatorParams::default(),
            &mut rng::seeded(1),
        );
        let pres: Vec<Vec<usize>> = ops.iter().map(|o| o.precondition.clone()).collect();
        assert_eq!(pres, vec![vec![0, 2], vec![1, 3]]);
    }

    /// A classifier that is sure of the region but soft in its probabilities (Platt scaling
    /// on a small partition gives 0.7 inside): the operator's applicability is the share of
    /// the symbols' states the classifier accepts (all of them), not its mean probability,
    /// so the model gets no failure outcome the world does not have.
    #[test]
    fn applicability_is_the_share_of_states_accepted_not_the_mean_probability() {
        let factors = vec![Factor {
            variables: vec![0],
            changed_by: vec![(0, 0)],
        }];
        let symbols = Symbols {
            symbols: vec![
                Symbol {
                    factor: 0,
                    density: point(0, 0.5),
                    origins: vec![Origin::Start],
                },
                Symbol {
                    factor: 0,
                    density: point(0, 0.8),
                    origins: vec![Origin::Start],
                },
            ],
            effects: vec![vec![vec![1]]],
            start: vec![0],
            by_factor: vec![vec![0, 1]],
        };
        let tr = |x: f64| transition(vec![x], vec![0.8], -1.0);
        let exp = experience(&["x"], "(go, {})", vec![tr(0.5), tr(0.5)]);
        let part = Partition {
            option: 0,
            index: 0,
            outcomes: vec![Outcome {
                mask: vec![0],
                transitions: vec![0, 1],
                probability: 1.0,
            }],
        };
        let svm = crate::abstraction::svm::Svm {
            gamma: 400.0,
            support: vec![0.5],
            dim: 1,
            coef: vec![1.0],
            rho: 0.5,
        };
        let platt = crate::abstraction::svm::Platt { a: -1.5, b: 0.0 };
        let pre = Precondition {
            variables: vec![0],
            model: Classifier::Svm { svm, platt },
            cv_score: 1.0,
            c: 1.0,
            gamma: 400.0,
        };
        assert!(pre.probability(&[0.5]) < 0.75);
        let ops = operators_of(
            0,
            &part,
            &pre,
            &exp,
            &factors,
            &symbols,
            &OperatorParams::default(),
            &mut rng::seeded(1),
        );
        assert_eq!(ops.len(), 1);
        assert_eq!(ops[0].applicability, 1.0);
        assert!(ops[0].outcomes.iter().all(|o| !o.failure), "{:?}", ops[0]);
    }
}
