//! Stage 6: the initial state and the goal in symbols.
//!
//! Takes the symbols and the world's own goal, evaluated on an observed state vector
//! (`Env::goal_of_observation`); gives the start symbols (one per factor, from the episodes'
//! first states, as in the reference) and a [`Goal`]: the conjunction of symbols under which
//! a drawn state satisfies the world's goal with the highest probability, reduced to the
//! factors the goal depends on. The reference trains a classifier on the states where the
//! goal held and takes its best symbol combination; here the world itself says whether a
//! state is a goal, so the choice is checked rather than learned. Candidate combinations come
//! from the goal states met in the experience. An experience without a goal state has no
//! goal: a combination of symbols never seen together (the agent's column on one floor, its
//! row on another) may satisfy the world's goal on what the symbols mean while no option
//! ever ends there, and a model that plans for it is confidently wrong (a random world whose
//! goal cell lies mid-way along a floor: model goal probability 1.0, 0 of 20 rollouts).

use super::factor::Factor;
use super::symbol::Symbols;
use crate::explore::Experience;
use crate::rng::{self, Rng};

/// Settings of the goal search.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalParams {
    /// States drawn per estimate of a goal probability.
    pub samples: usize,
    /// A factor is left out of the goal when drawing it freely costs at most this much
    /// goal probability.
    pub drop_tolerance: f64,
}

impl Default for GoalParams {
    fn default() -> Self {
        GoalParams {
            samples: 50,
            drop_tolerance: 0.05,
        }
    }
}

/// The goal in symbols (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// The goal's symbols, in increasing order: the most likely combination.
    pub symbols: Vec<usize>,
    /// Every combination that reaches the goal about as well (within
    /// [`GoalParams::drop_tolerance`] of the best), each reduced like `symbols` and in
    /// increasing order; `symbols` first. Two symbols of one factor can both satisfy the
    /// world's goal (a treasure held in the bag's first or second place), and a goal of
    /// only one of them halves the model's goal probability. Besides the combinations of the
    /// experience's goal states, each alternative with one symbol swapped for another of its
    /// factor that reaches the goal as well (at most [`MAX_ALTERNATIVES`] in all).
    pub alternatives: Vec<Vec<usize>>,
    /// P(goal) of a state drawn from the symbols (the other factors drawn freely).
    pub probability: f64,
    /// How many goal states the experience held.
    pub goal_states: usize,
}

/// The start symbols, one per factor.
pub fn init(symbols: &Symbols) -> Vec<usize> {
    let mut s: Vec<usize> = symbols
        .start
        .iter()
        .copied()
        .filter(|&s| s != usize::MAX)
        .collect();
    s.sort_unstable();
    s
}

/// The symbol on factor `f` that best explains `state`.
fn explain(symbols: &Symbols, factors: &[Factor], f: usize, state: &[f64]) -> usize {
    let x: Vec<f64> = factors[f].variables.iter().map(|&v| state[v]).collect();
    let mut best = (f64::NEG_INFINITY, symbols.by_factor[f][0]);
    for &s in &symbols.by_factor[f] {
        let l = symbols.symbols[s].density.log_density(&x);
        if l > best.0 {
            best = (l, s);
        }
    }
    best.1
}

/// P(goal) with `fixed[f]` = Some(symbol) drawn from that symbol, None drawn from a random
/// symbol of the factor. A symbol's draw is one of the states it was built from, not a
/// smoothed sample: the world's goal is a predicate on real states (`!bolt.locked` means the
/// value 0 exactly, `agent.row == 0` a whole cell), and kernel noise would put every draw of a
/// boolean symbol beside its value.
fn goal_probability(
    symbols: &Symbols,
    nvars: usize,
    fixed: &[Option<usize>],
    goal_of: &dyn Fn(&[f64]) -> Option<bool>,
    samples: usize,
    rng: &mut Rng,
) -> f64 {
    let mut state = vec![0.0; nvars];
    let mut buf = Vec::new();
    let mut hits = 0;
    for _ in 0..samples {
        for (f, fx) in fixed.iter().enumerate() {
            let pool = &symbols.by_factor[f];
            let s = match fx {
                Some(s) => *s,
                None => pool[rng::below(rng, pool.len() as u64) as usize],
            };
            let d = &symbols.symbols[s].density;
            buf.resize(d.variables.len(), 0.0);
            d.sample_centre(rng, &mut buf);
            for (k, &v) in d.variables.iter().enumerate() {
                state[v] = buf[k];
            }
        }
        hits += (goal_of(&state) == Some(true)) as usize;
    }
    hits as f64 / samples.max(1) as f64
}

/// Alternatives a goal lists at most (a disjunct each in the problem's goal).
pub const MAX_ALTERNATIVES: usize = 64;

/// Finds the goal symbols; `None` when no combination of symbols reaches the goal.
pub fn goal(
    exp: &Experience,
    factors: &[Factor],
    symbols: &Symbols,
    goal_of: &dyn Fn(&[f64]) -> Option<bool>,
    params: &GoalParams,
    rng: &mut Rng,
) -> Option<Goal> {
    let nvars = exp.variables.len();
    if symbols.by_factor.iter().any(|b| b.is_empty()) {
        return None;
    }
    let goal_states: Vec<&[f64]> = exp
        .transitions
        .iter()
        .filter(|t| t.goal || goal_of(&t.next_state) == Some(true))
        .map(|t| t.next_state.as_slice())
        .chain(
            exp.starts
                .iter()
                .filter(|s| goal_of(s) == Some(true))
                .map(|s| s.as_slice()),
        )
        .collect();
    // Each goal state's symbol on each factor, found once per distinct value of the factor's
    // variables: goal states repeat their values (a lever's angle stays put between pulls, a
    // position is a whole pixel), and random world 2004's 20,000 goal states took 11 s
    // explained one by one, each against every symbol's kernels.
    let mut seen: Vec<std::collections::HashMap<Vec<u64>, usize>> =
        vec![Default::default(); factors.len()];
    let mut cands: Vec<Vec<usize>> = goal_states
        .iter()
        .map(|s| {
            (0..factors.len())
                .map(|f| {
                    let key: Vec<u64> = factors[f]
                        .variables
                        .iter()
                        .map(|&v| s[v].to_bits())
                        .collect();
                    *seen[f]
                        .entry(key)
                        .or_insert_with(|| explain(symbols, factors, f, s))
                })
                .collect()
        })
        .collect();
    cands.sort();
    cands.dedup();
    if cands.is_empty() {
        return None;
    }
    let scored: Vec<(f64, &Vec<usize>)> = cands
        .iter()
        .map(|c| {
            let fixed: Vec<Option<usize>> = c.iter().map(|&s| Some(s)).collect();
            let p = goal_probability(symbols, nvars, &fixed, goal_of, params.samples, rng);
            (p, c)
        })
        .collect();
    let best = scored
        .iter()
        .fold(None::<(f64, &Vec<usize>)>, |b, &(p, c)| match b {
            Some((bp, _)) if p <= bp => b,
            _ => Some((p, c)),
        })?;
    if best.0 == 0.0 {
        return None;
    }
    // The best combination first, then the others about as good, each reduced to the
    // factors the goal depends on; none that holds another.
    let mut alternatives: Vec<(Vec<usize>, f64)> = Vec::new();
    let near = std::iter::once(best.1).chain(
        scored
            .iter()
            .filter(|&&(p, c)| c != best.1 && p >= best.0 - params.drop_tolerance)
            .map(|&(_, c)| c),
    );
    for combo in near {
        if alternatives
            .iter()
            .any(|(a, _)| a.iter().all(|s| combo.contains(s)))
        {
            continue;
        }
        let (syms, p) = reduce(symbols, nvars, combo, goal_of, params, rng);
        if !alternatives
            .iter()
            .any(|(a, _)| a.iter().all(|s| syms.contains(s)))
        {
            alternatives.retain(|(a, _)| !syms.iter().all(|s| a.contains(s)));
            alternatives.push((syms, p));
        }
    }
    // A goal region may be several symbols of one factor, and the experience's goal states
    // may all be best explained by one of them (basement seed 15: the floor's east end is
    // two symbols of the agent's column, the goal states all in the first, while the last
    // walk ends in the second with probability 0.38, so the model said 0.62 for a world at
    // 1.00). An alternative with one symbol swapped for another of its factor is an
    // alternative too when it reaches the goal about as often as the best.
    let mut k = 0;
    while k < alternatives.len() {
        let (alt, _) = alternatives[k].clone();
        k += 1;
        for (i, &s) in alt.iter().enumerate() {
            let f = symbols.symbols[s].factor;
            for &t in &symbols.by_factor[f] {
                if t == s {
                    continue;
                }
                let mut swapped = alt.clone();
                swapped[i] = t;
                swapped.sort_unstable();
                if alternatives
                    .iter()
                    .any(|(a, _)| a.iter().all(|x| swapped.contains(x)))
                {
                    continue;
                }
                let mut fixed: Vec<Option<usize>> = vec![None; factors.len()];
                for &x in &swapped {
                    fixed[symbols.symbols[x].factor] = Some(x);
                }
                let p = goal_probability(symbols, nvars, &fixed, goal_of, params.samples, rng);
                if p >= best.0 - params.drop_tolerance && alternatives.len() < MAX_ALTERNATIVES {
                    alternatives.push((swapped, p));
                }
            }
        }
    }
    let (first, probability) = alternatives[0].clone();
    Some(Goal {
        symbols: first,
        probability,
        alternatives: alternatives.into_iter().map(|(a, _)| a).collect(),
        goal_states: goal_states.len(),
    })
}

/// `combo` (one symbol per factor) without the factors the goal does not depend on: a
/// factor goes when drawing it freely costs at most [`GoalParams::drop_tolerance`]. Gives
/// the symbols left, in increasing order, and their goal probability.
fn reduce(
    symbols: &Symbols,
    nvars: usize,
    combo: &[usize],
    goal_of: &dyn Fn(&[f64]) -> Option<bool>,
    params: &GoalParams,
    rng: &mut Rng,
) -> (Vec<usize>, f64) {
    let mut fixed: Vec<Option<usize>> = combo.iter().map(|&s| Some(s)).collect();
    let mut current = goal_probability(symbols, nvars, &fixed, goal_of, params.samples, rng);
    for f in 0..combo.len() {
        let keep = fixed[f];
        fixed[f] = None;
        let q = goal_probability(symbols, nvars, &fixed, goal_of, params.samples, rng);
        if q >= current - params.drop_tolerance {
            current = q;
        } else {
            fixed[f] = keep;
        }
    }
    let mut syms: Vec<usize> = fixed.iter().flatten().copied().collect();
    syms.sort_unstable();
    (syms, current)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::abstraction::effect::Density;
    use crate::abstraction::symbol::{Origin, Symbol};

    fn point(v: usize, x: f64) -> Density {
        Density {
            variables: vec![v],
            points: vec![x],
            bandwidth: 0.001,
        }
    }

    /// Three factors: position (0.1, 0.5, 0.9), gold (on the floor 0.3, held 0.9), lever (0, 1).
    /// The goal: gold held and position 0.1; the lever does not matter.
    fn setup() -> (Experience, Vec<Factor>, Symbols) {
        let factors: Vec<Factor> = (0..3)
            .map(|v| Factor {
                variables: vec![v],
                changed_by: vec![],
            })
            .collect();
        let sym = |f, x| Symbol {
            factor: f,
            density: point(f, x),
            origins: vec![Origin::Start],
        };
        let symbols = Symbols {
            symbols: vec![
                sym(0, 0.1),
                sym(0, 0.5),
                sym(0, 0.9),
                sym(1, 0.3),
                sym(1, 0.9),
                sym(2, 0.0),
                sym(2, 1.0),
            ],
            effects: vec![],
            start: vec![1, 3, 5],
            by_factor: vec![vec![0, 1, 2], vec![3, 4], vec![5, 6]],
        };
        let exp = Experience {
            world: "t".into(),
            seed: 0,
            variables: vec!["x".into(), "gold".into(), "lever".into()],
            options: vec![],
            transitions: vec![],
            initiation: vec![],
            starts: vec![vec![0.5, 0.3, 0.0]],
            hidden: Default::default(),
        };
        (exp, factors, symbols)
    }

    fn world_goal(s: &[f64]) -> Option<bool> {
        Some(s[0] < 0.2 && s[1] > 0.6)
    }

    /// No goal state in the experience, no goal: the symbols could be combined into one
    /// that satisfies the world's goal, but nothing the agent did was seen to reach it.
    #[test]
    fn no_goal_without_a_goal_state_in_the_experience() {
        let (exp, factors, symbols) = setup();
        let g = goal(
            &exp,
            &factors,
            &symbols,
            &world_goal,
            &GoalParams::default(),
            &mut rng::seeded(1),
        );
        assert!(g.is_none(), "{g:?}");
        assert_eq!(init(&symbols), vec![1, 3, 5]);
    }

    #[test]
    fn goal_from_experience_goal_states() {
        let (mut exp, factors, symbols) = setup();
        exp.starts.push(vec![0.1, 0.9, 1.0]);
        let g = goal(
            &exp,
            &factors,
            &symbols,
            &world_goal,
            &GoalParams::default(),
            &mut rng::seeded(1),
        )
        .unwrap();
        assert_eq!(g.symbols, vec![0, 4]);
        assert_eq!(g.goal_states, 1);
    }

    /// A goal on an exact value (a false boolean) is found although the symbols' kernels are
    /// wide: the goal is tested on the states the symbols hold, not on noisy draws.
    #[test]
    fn goal_on_an_exact_value_under_wide_kernels() {
        let (mut exp, factors, mut symbols) = setup();
        for s in &mut symbols.symbols {
            s.density.bandwidth = 0.05;
        }
        // One goal state met (the lever exactly down, as an observed boolean is).
        exp.starts.push(vec![0.1, 0.3, 0.0]);
        let exact = |s: &[f64]| Some(s[0] < 0.2 && s[2] == 0.0);
        let g = goal(
            &exp,
            &factors,
            &symbols,
            &exact,
            &GoalParams::default(),
            &mut rng::seeded(1),
        )
        .unwrap();
        assert_eq!(g.symbols, vec![0, 5]);
        assert!(g.probability > 0.95);
    }

    /// The goal of [`setup`] with one more symbol, 7, on factor `f` at `x`, and `starts` as
    /// the experience's further start states.
    fn goal_with_symbol(f: usize, x: f64, starts: &[Vec<f64>]) -> Goal {
        let (mut exp, factors, mut symbols) = setup();
        symbols.symbols.push(Symbol {
            factor: f,
            density: point(f, x),
            origins: vec![Origin::Start],
        });
        symbols.by_factor[f].push(7);
        exp.starts.extend(starts.iter().cloned());
        goal(
            &exp,
            &factors,
            &symbols,
            &world_goal,
            &GoalParams::default(),
            &mut rng::seeded(1),
        )
        .expect("a goal")
    }

    /// Two symbols of the gold factor both mean "held" (0.9 and 0.95, the bag's two places):
    /// the goal is either, not the one a few more goal states happened to show.
    #[test]
    fn every_symbol_combination_that_reaches_the_goal_is_an_alternative() {
        let g = goal_with_symbol(1, 0.95, &[vec![0.1, 0.9, 1.0], vec![0.1, 0.95, 0.0]]);
        let mut alts = g.alternatives.clone();
        alts.sort();
        assert_eq!(alts, vec![vec![0, 4], vec![0, 7]]);
        assert_eq!(g.alternatives[0], g.symbols);
    }

    #[test]
    fn an_unreachable_goal_gives_none() {
        let (exp, factors, symbols) = setup();
        let never = |_: &[f64]| Some(false);
        assert!(goal(
            &exp,
            &factors,
            &symbols,
            &never,
            &GoalParams::default(),
            &mut rng::seeded(1)
        )
        .is_none());
    }

    /// The goal's position is two symbols (0.1 and 0.15, one floor end learned twice), and
    /// the experience's one goal state is best explained by the first: the second is an
    /// alternative too, though no goal state named it.
    #[test]
    fn a_sibling_symbol_of_a_goal_symbol_that_holds_the_goal_is_an_alternative() {
        let g = goal_with_symbol(0, 0.15, &[vec![0.1, 0.9, 1.0]]);
        assert_eq!(g.symbols, vec![0, 4]);
        let mut alts = g.alternatives.clone();
        alts.sort();
        assert_eq!(alts, vec![vec![0, 4], vec![4, 7]]);
    }
}
