//! What the observation leaves out: state the simulator has, the agent does not see, and the
//! options' outcomes depend on.
//!
//! A learner sees the `observe` block's vector; the simulator runs on its full state (the
//! agent's pixels, every agent variable and object slot). When the vector is not a sufficient
//! statistic of the full state, runs of one option from one observed state end differently for
//! a reason no model of the observations can know: the stock map's jump counter (`agent.jump`)
//! decides whether an agent in mid-air is still rising or already falling. Chance does that
//! too (a lever's pull fails one time in five), but then the full states before are the same.
//!
//! [`hidden_causes`] takes the runs exploration recorded with their full states
//! ([`super::Hidden`]), groups them by option and by observed start (bit for bit), and within
//! each group compares every pair of runs: whether they ended alike (every observed variable
//! within the change tolerance of its range) and which full-state variables differed before.
//! Chance ends pairs differently too (the platform's moves are noisy), and so may another
//! variable: each variable's baseline is the share of the pairs with it the same that ended
//! differently. A variable is a cause when at least [`MIN_PAIRS`] pairs with it different
//! ended differently, at least [`MIN_PAIRS`] pairs had it the same, the share of its pairs
//! that ended differently is at least [`RATIO`] times its baseline, and their count lies
//! [`Z`] standard deviations above a binomial count at the baseline's rate (pairs share runs,
//! so the count's true spread is wider; the bar is set high for that). A variable that differs
//! whatever happens (a counter of no consequence) ends its pairs differently as often as the
//! rest; one that always differs has no baseline and is not named. On the stock map (seed 7),
//! the pairs with `agent.jump` different ended
//! differently in 21 % of 1,735, chance in 1.8 % of 66,666.

use super::Experience;
use std::collections::{BTreeMap, HashMap};

/// Pairs of differently ending runs a cause must have differed before.
pub const MIN_PAIRS: usize = 10;
/// How many times as often as chance alone a cause's pairs must end differently.
pub const RATIO: f64 = 2.0;
/// And by how many standard deviations of a binomial count at chance's rate.
pub const Z: f64 = 5.0;
/// Runs of one group compared pairwise, at most (the first, in order).
const MAX_GROUP: usize = 40;
/// Outcomes are alike when every observed variable is within this share of its range.
const ALIKE: f64 = 0.01;

/// An option and an observed start state (its values' bits).
type Start = (usize, Vec<u64>);

/// A full-state variable the observation does not determine and the outcomes depend on.
#[derive(Debug, Clone, PartialEq)]
pub struct HiddenCause {
    /// Its name in the world (`agent.jump`, `door2.closed`).
    pub variable: String,
    /// Observed start states (option and vector) from which runs ended differently with it
    /// different.
    pub states: usize,
    /// Pairs of runs from one observed state that ended differently with it different.
    pub pairs: usize,
    /// Of the pairs of runs from one observed state with it different, the share that ended
    /// differently.
    pub share: f64,
    /// Of the pairs of runs from one observed state with it the same, the share that ended
    /// differently (chance, and whatever else differed).
    pub chance: f64,
    /// The options concerned (their labels), by the number of such pairs, most first.
    pub options: Vec<String>,
}

/// The causes, most pairs first (module docs). Empty when the experience has no full states
/// (read back from disk, or a world that does not name them).
pub fn hidden_causes(exp: &Experience) -> Vec<HiddenCause> {
    let hidden = &exp.hidden;
    let n = hidden.starts.len().min(exp.transitions.len());
    if n == 0 || hidden.names.is_empty() {
        return Vec::new();
    }
    let nv = exp.variables.len();
    // The observed variables' ranges, for "ended alike".
    let mut lo = vec![f64::INFINITY; nv];
    let mut hi = vec![f64::NEG_INFINITY; nv];
    exp.each_observed(|s| {
        for (v, &x) in s.iter().enumerate().take(nv) {
            lo[v] = lo[v].min(x);
            hi[v] = hi[v].max(x);
        }
    });
    let tol: Vec<f64> = (0..nv).map(|v| (hi[v] - lo[v]).max(0.0) * ALIKE).collect();
    let mut groups: HashMap<Start, Vec<usize>> = HashMap::new();
    for (i, t) in exp.transitions[..n].iter().enumerate() {
        let key = (t.option, t.state.iter().map(|x| x.to_bits()).collect());
        let g = groups.entry(key).or_default();
        if g.len() < MAX_GROUP {
            g.push(i);
        }
    }
    // In a fixed order, so that the options' order does not depend on the hash.
    let mut keyed: Vec<(&Start, &Vec<usize>)> =
        groups.iter().filter(|(_, g)| g.len() >= 2).collect();
    keyed.sort();
    let m = hidden.names.len();
    // Every pair: how many ended differently and alike.
    let (mut all_differ, mut all_alike) = (0usize, 0usize);
    let mut differ = vec![0usize; m];
    let mut alike = vec![0usize; m];
    let mut states = vec![0usize; m];
    let mut by_option: Vec<BTreeMap<usize, usize>> = vec![BTreeMap::new(); m];
    let mut seen = vec![false; m];
    for ((option, _), members) in keyed {
        seen.iter_mut().for_each(|s| *s = false);
        for (a, &i) in members.iter().enumerate() {
            for &j in &members[a + 1..] {
                let (ti, tj) = (&exp.transitions[i], &exp.transitions[j]);
                let ended_alike = ti
                    .next_state
                    .iter()
                    .zip(&tj.next_state)
                    .zip(&tol)
                    .all(|((x, y), t)| (x - y).abs() <= *t);
                if ended_alike {
                    all_alike += 1;
                } else {
                    all_differ += 1;
                }
                let (hi_, hj) = (&hidden.starts[i], &hidden.starts[j]);
                if hi_ == hj {
                    continue;
                }
                for v in 0..m.min(hi_.len()).min(hj.len()) {
                    if hi_[v] == hj[v] {
                        continue;
                    }
                    if ended_alike {
                        alike[v] += 1;
                    } else {
                        differ[v] += 1;
                        *by_option[v].entry(*option).or_default() += 1;
                        if !seen[v] {
                            seen[v] = true;
                            states[v] += 1;
                        }
                    }
                }
            }
        }
    }
    let rate = |d: usize, a: usize| d as f64 / (d + a).max(1) as f64;
    // Per variable, the pairs with it the same: how often the rest (chance, and whatever else
    // differed) ends them differently.
    let same = |v: usize| (all_differ - differ[v], all_alike - alike[v]);
    let mut causes: Vec<HiddenCause> = (0..m)
        .filter(|&v| {
            let (sd, sa) = same(v);
            let (d, n) = (differ[v] as f64, (differ[v] + alike[v]) as f64);
            // The rate seen at least once in the pairs counted, so that a world without
            // noise still needs a count, not one pair.
            let p = rate(sd, sa).max(1.0 / (sd + sa + 1) as f64);
            let z = (d - n * p) / (n * p * (1.0 - p)).sqrt().max(1e-12);
            differ[v] >= MIN_PAIRS
                && sd + sa >= MIN_PAIRS
                && rate(differ[v], alike[v]) >= RATIO * rate(sd, sa)
                && z >= Z
        })
        .map(|v| {
            let mut opts: Vec<(usize, usize)> =
                by_option[v].iter().map(|(&o, &c)| (o, c)).collect();
            opts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
            HiddenCause {
                variable: hidden.names[v].clone(),
                states: states[v],
                pairs: differ[v],
                share: rate(differ[v], alike[v]),
                chance: rate(same(v).0, same(v).1),
                options: opts
                    .iter()
                    .map(|&(o, _)| exp.options.get(o).cloned().unwrap_or_default())
                    .collect(),
            }
        })
        .collect();
    causes.sort_by(|a, b| b.pairs.cmp(&a.pairs).then(a.variable.cmp(&b.variable)));
    causes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::explore::{Hidden, Transition};
    use crate::rng::{self, Rng};

    /// Runs of one option from a few observed states: each ends at `x + 1` or, by chance (one
    /// time in `noise`), at `x + 2`; where `counter` says so (`depends`), at `x − 1` whenever
    /// the unobserved counter is odd. A second unobserved variable, `clock`, differs from run
    /// to run and decides nothing.
    fn experience(depends: bool, noise: u64, rng: &mut Rng) -> Experience {
        let mut transitions = Vec::new();
        let mut starts = Vec::new();
        for k in 0..600u32 {
            let x = f64::from(k % 5);
            let counter = rng::below(rng, 4) as f64;
            let clock = f64::from(k);
            let next = if depends && counter as u64 % 2 == 1 {
                x - 1.0
            } else if rng::below(rng, noise) == 0 {
                x + 2.0
            } else {
                x + 1.0
            };
            transitions.push(Transition {
                episode: 0,
                step: k,
                state: vec![x],
                option: 0,
                reward: -1.0,
                next_state: vec![next],
                mask: vec![true],
                goal: false,
                next_can_start: 1,
            });
            starts.push(vec![x as f32, counter as f32, clock as f32]);
        }
        Experience {
            world: "toy".into(),
            seed: 0,
            variables: vec!["x".into()],
            options: vec!["(right, {})".into()],
            transitions,
            initiation: Vec::new(),
            starts: vec![vec![0.0]],
            hidden: Hidden {
                names: vec!["agent.x".into(), "counter".into(), "clock".into()],
                starts,
            },
        }
    }

    #[test]
    fn a_variable_the_outcomes_depend_on_is_named_and_chance_is_not() {
        for noise in [3, 1_000_000] {
            let exp = experience(true, noise, &mut rng::seeded(1));
            let causes = hidden_causes(&exp);
            let names: Vec<&str> = causes.iter().map(|c| c.variable.as_str()).collect();
            assert_eq!(names, vec!["counter"], "noise 1/{noise}");
            assert_eq!(causes[0].options, vec!["(right, {})".to_string()]);
            assert!(causes[0].share > 2.0 * causes[0].chance, "{causes:?}");
            // Chance alone, however often: nothing.
            let exp = experience(false, noise, &mut rng::seeded(1));
            assert_eq!(hidden_causes(&exp), vec![], "noise 1/{noise}");
        }
    }

    #[test]
    fn an_experience_without_full_states_says_nothing() {
        let mut exp = experience(true, 3, &mut rng::seeded(2));
        exp.hidden = Hidden::default();
        assert!(hidden_causes(&exp).is_empty());
    }
}
