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
//! is an operator, and one with a symbol of the episodes' start above 0 (the agent is placed
//! there, not led: a start spread over a floor holds the foot of a ladder where only the
//! climb can begin); below [`OperatorParams::certain`] (0.95) it gets a failure outcome with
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

/// Settings of the operator stage.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatorParams {
    /// Draws per combination of symbols, whose accepted share is its applicability.
    pub samples: usize,
    /// A combination whose applicability exceeds this is an operator.
    pub threshold: f64,
    /// An operator whose applicability is below this gets a failure outcome with the rest.
    pub certain: f64,
    /// Bandwidths by which a symbol's support is widened for the candidate test.
    pub support_bandwidths: f64,
    /// Combinations examined per partition at most (those of the first start states, in
    /// the order of the partition's transitions).
    pub max_combinations: usize,
    /// Whether a state the SVM rejects may be accepted on the nearest evidence
    /// (`Evidence`). Off by default: with `merge`, it brought the hunts' spread-start
    /// worlds to the world's success (mean gap 0.135 to 0.012 on the five worst) but moved
    /// the stock map's seeds 3 and 5 from 50 to 43 of 50 rollouts (measured at `d8099df`,
    /// where both were on; README, section Compiling a world).
    pub evidence: bool,
    /// Whether one option's operators on the same symbols become one
    /// ([`merge_same_option`]). Off by default, with `evidence`: measured together only.
    pub merge: bool,
}

impl Default for OperatorParams {
    fn default() -> Self {
        OperatorParams {
            samples: 100,
            threshold: 0.1,
            certain: 0.95,
            support_bandwidths: 3.0,
            max_combinations: 20_000,
            evidence: false,
            merge: false,
        }
    }
}

/// One outcome of an [`Operator`]. Symbols are indices into [`Symbols::symbols`].
#[derive(Debug, Clone, PartialEq)]
pub struct OpOutcome {
    /// Its probability (the partition's outcome's, scaled by the applicability when that is
    /// below [`OperatorParams::certain`]).
    pub probability: f64,
    /// The symbols it makes true, but for those the precondition requires.
    pub add: Vec<usize>,
    /// The symbols it makes false, in increasing order: on each factor the outcome changes,
    /// the required symbol it does not add, or (a factor the precondition does not read)
    /// every symbol of the factor it does not add.
    pub delete: Vec<usize>,
    /// The mean reward of the option's executions with this outcome (0 for failure).
    pub reward: f64,
    /// The failure outcome: `(not (notfailed))`.
    pub failure: bool,
    /// The partition's outcome it stands for (`None` for failure).
    pub source: Option<usize>,
}

/// An action of the learned domain: a partition of an option, on one combination of
/// symbols.
#[derive(Debug, Clone, PartialEq)]
pub struct Operator {
    /// Its partition: index into
    /// [`Partitioning::partitions`](super::partition::Partitioning::partitions).
    pub partition: usize,
    /// Its rank among the partition's operators.
    pub index: usize,
    /// Symbols required, in increasing order.
    pub precondition: Vec<usize>,
    /// P(the state drawn from the precondition's symbols is in the initiation set).
    pub applicability: f64,
    /// Its outcomes: one per distinct change of the partition's outcomes, then the failure
    /// outcome, if any.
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

/// How much nearer (in squared distance) the nearest own start must be than every negative
/// for the evidence to overrule the classifier: half the distance. Where a partition's
/// starts and the option's other outcomes interleave (the stock map's jumps, whose outcome
/// the observation does not decide), a start one spread nearer than a negative says
/// nothing: "strictly nearer" there accepted states at 0.97 of a negative's distance, and
/// go_right from a floor got an operator the world's runs from there never follow (seed 6:
/// 47 of 50 rollouts, 674 surprises; 50 of 50 and 394 without the evidence, 50 of 50 and
/// 452 with this margin).
const MARGIN: f64 = 4.0;

/// What the experience says about a state the classifier rejects: whether, on the
/// precondition's variables, the state's nearest experienced start of the option is one of
/// the partition's own, at most half as far as every state where it did not start (the
/// classifier's negatives; [`MARGIN`]), and within one kernel width (1/√γ) of it. "Nearest" is measured
/// as the model tells states apart: each variable in units of the spread of the symbol the
/// state's value was drawn from ([`spread`]); within a symbol, states are one to the model.
///
/// An RBF classifier cannot draw a boundary sharper than its kernel, and its sample keeps
/// the bulk of a partition, not its rare edge: go_right run 4,589 times, 7 of them from the
/// last column before the wall, beside 4,000 states at the wall where it cannot start, was
/// rejected there and from the start states beside it, so the operator from a start spread
/// over the floor got a failure outcome of 0.11 the world does not have (it reaches the
/// wall from everywhere on the floor). Within the kernel's width the classifier cannot tell
/// such states apart; the nearest evidence can. Beyond it, the classifier's verdict stands,
/// and a state where a negative lies nearly as near as the nearest own start (a stochastic
/// option's other partition, the same place) is not overruled. In raw units a lever's
/// angle, spread over its symbol's whole range, outweighs the agent's column, which its
/// symbol pins to a few thousandths: a start two columns away with the levers' angles a
/// little nearer was "nearer" than the partition's own start in the same column (random
/// world 626 `--big --vary`, seed 0: a failure of 0.48, the model at 0.52 for a world at
/// 1.0). The kernel bandwidth is no such unit: on a column the agent stands at in steps of
/// a few pixels it is the smallest tried, and a row's two heights, a step apart, weighed
/// as twelve bandwidths.
struct Evidence {
    variables: Vec<usize>,
    /// The partition's distinct start states on `variables`, row after row.
    own: Vec<f64>,
    /// The distinct negatives on `variables`, row after row, sorted on column `key`.
    other: Vec<f64>,
    /// The column (of `variables`) with the most distinct values among the negatives.
    key: usize,
    /// The squared kernel width, 1/γ.
    reach: f64,
}

impl Evidence {
    fn new(pre: &Precondition, starts: &[&[f64]], negatives: &[Vec<&[f64]>]) -> Evidence {
        let variables = pre.variables.clone();
        let distinct = |rows: &mut dyn Iterator<Item = &[f64]>| {
            let mut seen = std::collections::HashSet::new();
            let mut out = Vec::new();
            for r in rows {
                let key: Vec<u64> = variables.iter().map(|&v| r[v].to_bits()).collect();
                if seen.insert(key) {
                    out.extend(variables.iter().map(|&v| r[v]));
                }
            }
            out
        };
        let own = distinct(&mut starts.iter().copied());
        let other = distinct(&mut negatives.iter().flatten().copied());
        let d = variables.len().max(1);
        let key = (0..variables.len())
            .max_by_key(|&k| {
                let mut col: Vec<u64> = other.chunks_exact(d).map(|r| r[k].to_bits()).collect();
                col.sort_unstable();
                col.dedup();
                (col.len(), std::cmp::Reverse(k))
            })
            .unwrap_or(0);
        let mut rows: Vec<&[f64]> = other.chunks_exact(d).collect();
        rows.sort_by(|a, b| a[key].total_cmp(&b[key]));
        let other = rows.concat();
        let reach = if pre.gamma > 0.0 {
            1.0 / pre.gamma
        } else {
            0.0
        };
        Evidence {
            variables,
            own,
            other,
            key,
            reach,
        }
    }

    /// `weight[k]`: 1 / [`spread`]² of the symbol `state`'s value of `variables[k]` was
    /// drawn from.
    fn accepts(&self, state: &[f64], weight: &[f64]) -> bool {
        let d = self.variables.len();
        if d == 0 {
            return false;
        }
        let dist = |row: &[f64], weighted: bool| -> f64 {
            self.variables
                .iter()
                .zip(row)
                .zip(weight)
                .map(|((&v, &y), &w)| {
                    (state[v] - y) * (state[v] - y) * if weighted { w } else { 1.0 }
                })
                .sum()
        };
        let Some((near, raw)) = self
            .own
            .chunks_exact(d)
            .map(|r| (dist(r, true), r))
            .min_by(|a, b| a.0.total_cmp(&b.0))
        else {
            return false;
        };
        if dist(raw, false) > self.reach {
            return false;
        }
        // Only the negatives within `near` on the key column can be as near (the window
        // a little wider than its square root, for rounding).
        let (k, x, r) = (
            self.key,
            state[self.variables[self.key]],
            (MARGIN * near / weight[self.key]).sqrt() * (1.0 + 1e-9),
        );
        let rows = self.other.len() / d;
        let row = |i: usize| &self.other[i * d..(i + 1) * d];
        let (mut lo, mut hi) = (0, rows);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if row(mid)[k] < x - r {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        (lo..rows)
            .map(row)
            .take_while(|q| q[k] <= x + r)
            .all(|q| dist(q, true) > MARGIN * near)
    }
}

/// How far apart a symbol's states lie on variable `v` (`None` where the symbol does not
/// cover it): the standard deviation of its kernel centres there, and at least its
/// bandwidth (a value it always takes, a door's 0 or 1, is resolved to the kernel's width).
fn spread(d: &super::effect::Density, v: usize) -> Option<f64> {
    let k = d.variables.iter().position(|&u| u == v)?;
    let m = d.variables.len();
    let col = d.points.iter().skip(k).step_by(m);
    let n = (d.points.len() / m).max(1) as f64;
    let mean = col.clone().sum::<f64>() / n;
    let var = col.map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
    Some(var.sqrt().max(d.bandwidth))
}

/// The operators of one partition. `negatives` gives the groups of states the
/// precondition was learned to reject (asked for only when it rejects a drawn state).
#[allow(clippy::too_many_arguments)]
pub fn operators_of<'a>(
    p: usize,
    part: &Partition,
    pre: &Precondition,
    exp: &'a Experience,
    factors: &[Factor],
    symbols: &Symbols,
    params: &OperatorParams,
    negatives: &dyn Fn() -> Vec<Vec<&'a [f64]>>,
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
    let evidence: std::cell::OnceCell<Evidence> = std::cell::OnceCell::new();
    // The evidence's verdict per rejected state (on the precondition's variables), for
    // the combination at hand (the weights are its symbols').
    let mut verdict: std::collections::HashMap<Vec<u64>, bool> = Default::default();
    let svm = params.evidence && matches!(pre.model, super::precondition::Classifier::Svm { .. });
    for idx in &combos {
        let combo: Vec<usize> = idx.iter().enumerate().map(|(k, &i)| cands[k][i]).collect();
        // The evidence's weights, for this combination's symbols (none without evidence).
        let weight: Vec<f64> = if svm {
            verdict.clear();
            pre.variables
                .iter()
                .map(|&v| {
                    combo
                        .iter()
                        .map(|&s| &symbols.symbols[s].density)
                        .find_map(|d| spread(d, v))
                        .map_or(1.0, |sd| 1.0 / (sd * sd).max(1e-18))
                })
                .collect()
        } else {
            Vec::new()
        };
        let mut total = 0.0;
        for _ in 0..params.samples {
            for &s in &combo {
                draw(symbols, s, &mut state, rng, &mut buf);
            }
            let ok = pre.accepts(&state)
                || (svm && pre.within(&state) && {
                    let key: Vec<u64> = pre.variables.iter().map(|&v| state[v].to_bits()).collect();
                    *verdict.entry(key).or_insert_with(|| {
                        evidence
                            .get_or_init(|| Evidence::new(pre, &starts, &negatives()))
                            .accepts(&state, &weight)
                    })
                });
            total += f64::from(u8::from(ok));
        }
        let prob = if params.samples == 0 {
            0.0
        } else {
            total / params.samples as f64
        };
        // A start symbol's states are where an episode places the agent, not where an
        // option leads: a combination with one keeps every share the precondition accepts,
        // so that a start where little else can begin (the foot of a ladder, on a floor the
        // start spreads over) still has the options that can.
        let floor = if combo.iter().any(|&s| {
            symbols.symbols[s]
                .origins
                .iter()
                .all(|o| matches!(o, super::symbol::Origin::Start))
        }) {
            0.0
        } else {
            params.threshold
        };
        if prob > floor {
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

/// One operator per option and precondition: the operators of one option's partitions
/// that require the same symbols become one, each member's outcomes weighted by its
/// applicability (the share of the symbols' states in its partition's initiation set), so
/// that the mass one member gives to failure is the others' where they start. A start
/// spread over a floor is one symbol; go_right from it ends at the wall from most of the
/// floor and at a ladder from its left end, two partitions: as two operators the model
/// gave the first a failure outcome of 0.18 (a dead end the world does not have, from the
/// states the other covers) and let the planner choose the other's outcome at will. When
/// the members' applicabilities sum to more than one (their classifiers overlap), they are
/// divided by the sum; below [`OperatorParams::certain`] the rest is the failure outcome.
/// The merged operator keeps the first member's partition and rank, and its place.
pub fn merge_same_option(ops: Vec<Operator>, parts: &[Partition], certain: f64) -> Vec<Operator> {
    let mut first: std::collections::HashMap<(usize, &[usize]), usize> = Default::default();
    let mut members: Vec<Vec<usize>> = Vec::new();
    let mut group_of = vec![usize::MAX; ops.len()];
    for (i, op) in ops.iter().enumerate() {
        let key = (parts[op.partition].option, op.precondition.as_slice());
        let g = *first.entry(key).or_insert_with(|| {
            members.push(Vec::new());
            members.len() - 1
        });
        members[g].push(i);
        group_of[i] = g;
    }
    let mut out = Vec::with_capacity(members.len());
    let mut ops: Vec<Option<Operator>> = ops.into_iter().map(Some).collect();
    for i in 0..ops.len() {
        let g = group_of[i];
        if members[g][0] != i {
            continue;
        }
        if members[g].len() == 1 {
            out.extend(ops[i].take());
            continue;
        }
        let group: Vec<Operator> = members[g].iter().filter_map(|&m| ops[m].take()).collect();
        out.push(merge(group, certain));
    }
    out
}

/// The members of one group of [`merge_same_option`], in order.
fn merge(group: Vec<Operator>, certain: f64) -> Operator {
    let total: f64 = group.iter().map(|op| op.applicability).sum();
    let norm = total.max(1.0);
    let applicability = total / norm;
    let mut outcomes: Vec<OpOutcome> = Vec::new();
    for op in &group {
        let a = op.applicability;
        // The member's outcomes were scaled by its applicability when it was uncertain.
        let unscale = if a < certain { a } else { 1.0 };
        for o in op.outcomes.iter().filter(|o| !o.failure) {
            let mut p = o.probability / unscale * (a / norm);
            if applicability >= certain {
                p /= applicability;
            }
            match outcomes
                .iter_mut()
                .find(|c| c.add == o.add && c.delete == o.delete)
            {
                Some(c) => {
                    c.reward = (c.reward * c.probability + o.reward * p) / (c.probability + p);
                    c.probability += p;
                }
                None => outcomes.push(OpOutcome {
                    probability: p,
                    ..o.clone()
                }),
            }
        }
    }
    if applicability < certain {
        outcomes.push(OpOutcome {
            probability: 1.0 - applicability,
            add: vec![],
            delete: vec![],
            reward: 0.0,
            failure: true,
            source: None,
        });
    }
    let head = &group[0];
    Operator {
        partition: head.partition,
        index: head.index,
        precondition: head.precondition.clone(),
        applicability,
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

    /// A precondition on `variables` answered by a hand-made RBF machine with one support
    /// vector: it accepts where `exp(-γ |x - support|²) > rho`.
    fn rbf(variables: Vec<usize>, support: Vec<f64>, gamma: f64, rho: f64, a: f64) -> Precondition {
        let svm = crate::abstraction::svm::Svm {
            gamma,
            dim: support.len(),
            support,
            coef: vec![1.0],
            rho,
        };
        let platt = crate::abstraction::svm::Platt { a, b: 0.0 };
        Precondition {
            variables,
            model: Classifier::Svm { svm, platt },
            cv_score: 1.0,
            c: 1.0,
            gamma,
            bounds: Vec::new(),
        }
    }

    /// A partition of option 0 with one outcome that changes nothing.
    fn unchanging(transitions: Vec<usize>) -> Partition {
        Partition {
            option: 0,
            index: 0,
            outcomes: vec![Outcome {
                mask: vec![],
                transitions,
                probability: 1.0,
            }],
        }
    }

    /// [`operators_of`] for partition 0, seeded.
    fn run<'a>(
        part: &Partition,
        pre: &Precondition,
        exp: &'a Experience,
        factors: &[Factor],
        symbols: &Symbols,
        params: &OperatorParams,
        negatives: &dyn Fn() -> Vec<Vec<&'a [f64]>>,
    ) -> Vec<Operator> {
        let mut rng = rng::seeded(1);
        operators_of(
            0, part, pre, exp, factors, symbols, params, negatives, &mut rng,
        )
    }

    fn with_evidence() -> OperatorParams {
        OperatorParams {
            evidence: true,
            ..OperatorParams::default()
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
        let pre = rbf(vec![0], vec![0.5], 400.0, 0.5, -30.0);
        let ops = run(
            &part,
            &pre,
            &exp,
            &factors,
            &symbols,
            &OperatorParams::default(),
            &Vec::new,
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

    /// A start spread over a floor (one symbol, 20 states from 0.0 to 0.95) and an option
    /// that starts only at the foot of a ladder (|x − 0.5| < 0.03): 1 in 20 of the symbol's
    /// states, below the threshold. As the episodes' start, the combination is still an
    /// operator (an episode may begin there, and nothing else may start); as an effect's
    /// symbol, it is not.
    #[test]
    fn a_start_keeps_the_options_that_start_from_a_small_share_of_it() {
        let factors = vec![Factor {
            variables: vec![0],
            changed_by: vec![(0, 0)],
        }];
        let floor = Density {
            variables: vec![0],
            points: (0..20).map(|k| 0.05 * f64::from(k)).collect(),
            bandwidth: 0.01,
        };
        let symbols = |origin: Origin| Symbols {
            symbols: vec![
                Symbol {
                    factor: 0,
                    density: floor.clone(),
                    origins: vec![origin],
                },
                Symbol {
                    factor: 0,
                    density: point(0, 0.0),
                    origins: vec![Origin::Effect {
                        partition: 0,
                        outcome: 0,
                    }],
                },
            ],
            effects: vec![vec![vec![1]]],
            start: vec![0],
            by_factor: vec![vec![0, 1]],
        };
        let tr = |x: f64| transition(vec![x], vec![0.0], -1.0);
        let exp = experience(&["x"], "(up, {})", vec![tr(0.5), tr(0.501), tr(0.499)]);
        let part = Partition {
            option: 0,
            index: 0,
            outcomes: vec![Outcome {
                mask: vec![0],
                transitions: vec![0, 1, 2],
                probability: 1.0,
            }],
        };
        let pre = rbf(vec![0], vec![0.5], 2000.0, 0.5, -30.0);
        let params = OperatorParams::default();
        let start = run(
            &part,
            &pre,
            &exp,
            &factors,
            &symbols(Origin::Start),
            &params,
            &Vec::new,
        );
        let from_start: Vec<&Operator> =
            start.iter().filter(|o| o.precondition == vec![0]).collect();
        assert_eq!(from_start.len(), 1);
        let share = from_start[0].applicability;
        assert!(share > 0.0 && share < params.threshold, "{share}");
        let effect = Origin::Effect {
            partition: 0,
            outcome: 0,
        };
        let landed = run(
            &part,
            &pre,
            &exp,
            &factors,
            &symbols(effect),
            &params,
            &Vec::new,
        );
        assert!(landed.iter().all(|o| o.precondition != vec![0]));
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
        let part = unchanging(vec![0, 1, 2]);
        let pre = Precondition {
            variables: vec![0, 1],
            model: Classifier::Constant(1.0),
            cv_score: 1.0,
            c: 0.0,
            gamma: 0.0,
            bounds: Vec::new(),
        };
        let ops = run(
            &part,
            &pre,
            &exp,
            &factors,
            &symbols,
            &OperatorParams::default(),
            &Vec::new,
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
        let pre = rbf(vec![0], vec![0.5], 400.0, 0.5, -1.5);
        assert!(pre.probability(&[0.5]) < 0.75);
        let ops = run(
            &part,
            &pre,
            &exp,
            &factors,
            &symbols,
            &OperatorParams::default(),
            &Vec::new,
        );
        assert_eq!(ops.len(), 1);
        assert_eq!(ops[0].applicability, 1.0);
        assert!(ops[0].outcomes.iter().all(|o| !o.failure), "{:?}", ops[0]);
    }

    /// One factor x; symbols at 0.5 (the partition's bulk: three starts), 0.9 (its rare
    /// edge: one start, beside the wall at 1.0 where the option cannot run) and 0.97 (one
    /// start, where the option also failed to start). The classifier, an RBF as wide as
    /// γ = 4 allows, accepts only around 0.5. The evidence accepts the edge at 0.9, whose
    /// nearest experienced start is the partition's own and nearer than every negative; it
    /// does not overrule the classifier at 0.97, where a negative lies as near.
    #[test]
    fn a_rejected_edge_state_is_accepted_where_the_partitions_own_start_is_nearest() {
        let factors = vec![Factor {
            variables: vec![0],
            changed_by: vec![],
        }];
        let sym = |x| Symbol {
            factor: 0,
            density: point(0, x),
            origins: vec![Origin::Start],
        };
        let symbols = Symbols {
            symbols: vec![sym(0.5), sym(0.9), sym(0.97)],
            effects: vec![vec![vec![]]],
            start: vec![0],
            by_factor: vec![vec![0, 1, 2]],
        };
        let tr = |x: f64| transition(vec![x], vec![x], -1.0);
        let exp = experience(
            &["x"],
            "(go, {})",
            vec![tr(0.5), tr(0.5), tr(0.5), tr(0.9), tr(0.97)],
        );
        let part = unchanging(vec![0, 1, 2, 3, 4]);
        let pre = rbf(vec![0], vec![0.5], 4.0, 0.6, -30.0);
        assert!(pre.accepts(&[0.5]) && !pre.accepts(&[0.9]) && !pre.accepts(&[0.97]));
        let wall: Vec<f64> = vec![1.0, 0.97];
        let negatives = || vec![vec![&wall[0..1]; 40], vec![&wall[1..2]]];
        let ops = run(
            &part,
            &pre,
            &exp,
            &factors,
            &symbols,
            &with_evidence(),
            &negatives,
        );
        let by_symbol: Vec<(Vec<usize>, f64)> = ops
            .iter()
            .map(|o| (o.precondition.clone(), o.applicability))
            .collect();
        assert_eq!(by_symbol, vec![(vec![0], 1.0), (vec![1], 1.0)]);
        assert!(ops.iter().all(|o| o.outcomes.iter().all(|c| !c.failure)));
    }

    /// A column x (its symbol spread over 0.596–0.6) and a lever's angle a (its symbol
    /// spread over the high angles, 0.95–0.999). The partition started at (0.6, 0.85); the
    /// option did not start at (0.52, 0.9), two columns away. The states drawn from the
    /// symbols are nearer that negative in raw units (the angle outweighs the column) but
    /// nearer the partition's own start in units of the symbols' spreads: accepted,
    /// applicability 1.
    #[test]
    fn the_evidence_measures_each_variable_in_its_symbols_spread() {
        let factors: Vec<Factor> = (0..2)
            .map(|v| Factor {
                variables: vec![v],
                changed_by: vec![],
            })
            .collect();
        let symbols = Symbols {
            symbols: vec![
                Symbol {
                    factor: 0,
                    density: point(0, 0.598),
                    origins: vec![Origin::Start],
                },
                Symbol {
                    factor: 1,
                    density: Density {
                        variables: vec![1],
                        points: vec![0.95, 0.97, 0.999],
                        bandwidth: 0.05,
                    },
                    origins: vec![Origin::Start],
                },
            ],
            effects: vec![vec![vec![]]],
            start: vec![0, 1],
            by_factor: vec![vec![0], vec![1]],
        };
        let exp = experience(
            &["x", "a"],
            "(go, {})",
            vec![transition(vec![0.6, 0.85], vec![0.6, 0.85], -1.0)],
        );
        let part = unchanging(vec![0]);
        let pre = rbf(vec![0, 1], vec![0.3, 0.5], 4.0, 0.9, -30.0);
        assert!(!pre.accepts(&[0.598, 0.97]));
        let negative = [0.52, 0.9];
        let negatives = || vec![vec![&negative[..]]];
        let ops = run(
            &part,
            &pre,
            &exp,
            &factors,
            &symbols,
            &with_evidence(),
            &negatives,
        );
        assert_eq!(ops.len(), 1);
        assert_eq!(
            (ops[0].precondition.clone(), ops[0].applicability),
            (vec![0, 1], 1.0)
        );
    }

    /// The partition started at x = 0.5, the option failed to start at 0.54; the classifier
    /// rejects both symbols. About 0.505 the own start is a seventh of the negative's
    /// distance: accepted. About 0.518 it is nearer, but not half as far (0.016–0.02
    /// against 0.02–0.024): the classifier's verdict stands, and the symbol gets no operator.
    #[test]
    fn the_evidence_overrules_the_classifier_only_by_a_clear_margin() {
        let factors = vec![Factor {
            variables: vec![0],
            changed_by: vec![],
        }];
        let sym = |x: f64| Symbol {
            factor: 0,
            density: Density {
                variables: vec![0],
                points: vec![x - 0.002, x, x + 0.002],
                bandwidth: 0.006,
            },
            origins: vec![Origin::Start],
        };
        let symbols = Symbols {
            symbols: vec![sym(0.505), sym(0.518)],
            effects: vec![vec![vec![]]],
            start: vec![0],
            by_factor: vec![vec![0, 1]],
        };
        let exp = experience(
            &["x"],
            "(go, {})",
            vec![transition(vec![0.5], vec![0.5], -1.0)],
        );
        let part = unchanging(vec![0]);
        let pre = rbf(vec![0], vec![0.0], 4.0, 0.9, -30.0);
        assert!(!pre.accepts(&[0.505]) && !pre.accepts(&[0.518]));
        let negative = [0.54];
        let negatives = || vec![vec![&negative[..]]];
        let ops = run(
            &part,
            &pre,
            &exp,
            &factors,
            &symbols,
            &with_evidence(),
            &negatives,
        );
        let got: Vec<(Vec<usize>, f64)> = ops
            .iter()
            .map(|o| (o.precondition.clone(), o.applicability))
            .collect();
        assert_eq!(got, vec![(vec![0], 1.0)]);
    }

    fn op(partition: usize, pre: Vec<usize>, applicability: f64, add: usize) -> Operator {
        let certain = OperatorParams::default().certain;
        let scale = if applicability < certain {
            applicability
        } else {
            1.0
        };
        let mut outcomes = vec![OpOutcome {
            probability: scale,
            add: vec![add],
            delete: vec![],
            reward: -(add as f64),
            failure: false,
            source: Some(0),
        }];
        if applicability < certain {
            outcomes.push(OpOutcome {
                probability: 1.0 - applicability,
                add: vec![],
                delete: vec![],
                reward: 0.0,
                failure: true,
                source: None,
            });
        }
        Operator {
            partition,
            index: 0,
            precondition: pre,
            applicability,
            outcomes,
        }
    }

    /// Partitions 0 and 1 of option 0 start from the same symbol 3, one from 80 % of its
    /// states, one from the rest; partition 2 (option 1) too. Option 0's two become one
    /// operator with both outcomes and no failure; option 1's stays apart. Two operators
    /// of option 0 that cover only half of symbol 4 between them keep a failure of 0.5.
    #[test]
    fn one_options_operators_on_the_same_symbols_merge_their_outcomes() {
        let parts: Vec<Partition> = [0, 0, 1]
            .iter()
            .enumerate()
            .map(|(i, &option)| Partition {
                option,
                index: i,
                outcomes: vec![],
            })
            .collect();
        let ops = vec![
            op(0, vec![3], 0.8, 10),
            op(2, vec![3], 0.2, 12),
            op(1, vec![3], 0.2, 11),
            op(0, vec![4], 0.3, 10),
            op(1, vec![4], 0.2, 11),
        ];
        let merged = merge_same_option(ops, &parts, OperatorParams::default().certain);
        assert_eq!(merged.len(), 3);
        let a = &merged[0];
        assert_eq!((a.partition, a.applicability), (0, 1.0));
        let got: Vec<(Vec<usize>, f64, bool)> = a
            .outcomes
            .iter()
            .map(|o| {
                (
                    o.add.clone(),
                    (o.probability * 1e9).round() / 1e9,
                    o.failure,
                )
            })
            .collect();
        assert_eq!(got, vec![(vec![10], 0.8, false), (vec![11], 0.2, false)]);
        assert_eq!(merged[1].partition, 2);
        assert_eq!(merged[1].outcomes, op(2, vec![3], 0.2, 12).outcomes);
        let b = &merged[2];
        assert!((b.applicability - 0.5).abs() < 1e-12);
        let p: Vec<f64> = b.outcomes.iter().map(|o| o.probability).collect();
        assert_eq!(b.outcomes.len(), 3);
        assert!((p[0] - 0.3).abs() < 1e-12 && (p[1] - 0.2).abs() < 1e-12);
        assert!(b.outcomes[2].failure && (p[2] - 0.5).abs() < 1e-12);
    }
}
