//! The grounded probabilistic planning task: what the grounder gives and the planner takes.
//!
//! Propositional: atoms are numbered, quantifiers are expanded, nested probabilistic effects
//! without conditions are flattened into outcome lists. Conditional effects stay as ground
//! `when` branches inside an outcome, evaluated in the state the action is applied in (an
//! outcome's condition is a ground formula, so it cannot be compiled into the outcome list
//! without knowing the state); [`Action::outcomes`] gives the flat distribution in a state.

/// A ground atom, an index into [`Task::atoms`].
pub type Atom = u32;

/// A set of true atoms (closed world): a bit set.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct State {
    /// Atom `a` of [`Task::atoms`] is bit `a % 64` of word `a / 64`.
    pub bits: Vec<u64>,
}

impl State {
    /// A state of `num_atoms` atoms, none of which holds.
    pub fn empty(num_atoms: usize) -> Self {
        State {
            bits: vec![0; num_atoms.div_ceil(64)],
        }
    }

    /// A state of `num_atoms` atoms where exactly `atoms` hold.
    pub fn from_atoms(num_atoms: usize, atoms: &[Atom]) -> Self {
        let mut s = Self::empty(num_atoms);
        for &a in atoms {
            s.set(a, true);
        }
        s
    }

    /// Whether atom `a` holds.
    #[inline]
    pub fn get(&self, a: Atom) -> bool {
        (self.bits[(a / 64) as usize] >> (a % 64)) & 1 == 1
    }

    /// Makes atom `a` true or false.
    #[inline]
    pub fn set(&mut self, a: Atom, v: bool) {
        let w = &mut self.bits[(a / 64) as usize];
        if v {
            *w |= 1 << (a % 64);
        } else {
            *w &= !(1 << (a % 64));
        }
    }

    /// The true atoms, in increasing order.
    pub fn atoms(&self) -> impl Iterator<Item = Atom> + '_ {
        self.bits.iter().enumerate().flat_map(|(i, &w)| {
            (0..64u32)
                .filter(move |b| (w >> b) & 1 == 1)
                .map(move |b| i as u32 * 64 + b)
        })
    }
}

/// A ground condition.
#[derive(Debug, Clone, PartialEq)]
pub enum Cond {
    /// Always holds.
    True,
    /// Never holds.
    False,
    /// The atom holds.
    Atom(Atom),
    /// The condition does not hold.
    Not(Box<Cond>),
    /// Every part holds (true when empty).
    And(Vec<Cond>),
    /// Some part holds (false when empty).
    Or(Vec<Cond>),
}

impl Cond {
    /// Whether the condition holds in `s`.
    pub fn eval(&self, s: &State) -> bool {
        match self {
            Cond::True => true,
            Cond::False => false,
            Cond::Atom(a) => s.get(*a),
            Cond::Not(c) => !c.eval(s),
            Cond::And(cs) => cs.iter().all(|c| c.eval(s)),
            Cond::Or(cs) => cs.iter().any(|c| c.eval(s)),
        }
    }
}

/// A ground effect tree, as the domain wrote it after grounding.
#[derive(Debug, Clone, PartialEq)]
pub enum Effect {
    /// Makes the atom true.
    Add(Atom),
    /// Makes the atom false.
    Del(Atom),
    /// Change of `(reward)`: + for increase, − for decrease.
    Reward(f64),
    /// All of the parts.
    And(Vec<Effect>),
    /// The effect where the condition holds in the state the action is applied in.
    When(Cond, Box<Effect>),
    /// Outcomes with probabilities; the rest up to 1 is the empty outcome.
    Prob(Vec<(f64, Effect)>),
}

/// One outcome of an action in a state: the atoms it adds and deletes and the reward.
/// PDDL semantics: deletes first, then adds (an atom both added and deleted ends true).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Outcome {
    /// Its probability.
    pub prob: f64,
    /// The atoms it makes true.
    pub add: Vec<Atom>,
    /// The atoms it makes false.
    pub del: Vec<Atom>,
    /// The change of `(reward)`.
    pub reward: f64,
}

impl Outcome {
    /// The successor of `s` under this outcome.
    pub fn apply(&self, s: &State) -> State {
        let mut t = s.clone();
        for &a in &self.del {
            t.set(a, false);
        }
        for &a in &self.add {
            t.set(a, true);
        }
        t
    }
}

/// A ground action.
#[derive(Debug, Clone, PartialEq)]
pub struct Action {
    /// As PPDDL writes it: `(pick-up b1 b2)`.
    pub name: String,
    /// When the action can be applied.
    pub precondition: Cond,
    /// The ground effect tree.
    pub effect: Effect,
    /// The flat outcome list when the effect has no `when` (so it is the same in every
    /// state): the grounder fills it, and [`Action::outcomes`] uses it.
    pub static_outcomes: Option<Vec<Outcome>>,
}

impl Action {
    /// The name without its parentheses: `pick-up b1 b2` (as plans and traces print it).
    pub fn bare_name(&self) -> &str {
        self.name.trim_start_matches('(').trim_end_matches(')')
    }

    /// Whether the precondition holds in `s`.
    pub fn applicable(&self, s: &State) -> bool {
        self.precondition.eval(s)
    }

    /// The outcome distribution of this action in `s`: probabilities sum to 1 (an implicit
    /// empty outcome is listed), outcomes with the same add, delete and reward are merged.
    pub fn outcomes(&self, s: &State) -> Vec<Outcome> {
        if let Some(o) = &self.static_outcomes {
            return o.clone();
        }
        flatten(&self.effect, Some(s))
    }
}

/// The distribution of an effect tree as an outcome list. With `state` = None every `when`
/// must be absent (the static case); with a state, `when` conditions are evaluated in it.
pub fn flatten(effect: &Effect, state: Option<&State>) -> Vec<Outcome> {
    let mut out = vec![Outcome {
        prob: 1.0,
        ..Outcome::default()
    }];
    flatten_into(effect, state, &mut out);
    merge_outcomes(out)
}

fn flatten_into(effect: &Effect, state: Option<&State>, out: &mut Vec<Outcome>) {
    match effect {
        Effect::Add(a) => out.iter_mut().for_each(|o| o.add.push(*a)),
        Effect::Del(a) => out.iter_mut().for_each(|o| o.del.push(*a)),
        Effect::Reward(r) => out.iter_mut().for_each(|o| o.reward += r),
        Effect::And(es) => es.iter().for_each(|e| flatten_into(e, state, out)),
        Effect::When(c, e) => {
            let holds = state.is_some_and(|s| c.eval(s));
            if holds {
                flatten_into(e, state, out);
            }
        }
        Effect::Prob(branches) => {
            let rest = 1.0 - branches.iter().map(|(p, _)| p).sum::<f64>();
            let mut next = Vec::new();
            for o in out.iter() {
                for (p, e) in branches {
                    let mut sub = vec![Outcome {
                        prob: o.prob * p,
                        ..o.clone()
                    }];
                    flatten_into(e, state, &mut sub);
                    next.extend(sub);
                }
                if rest > 1e-12 {
                    next.push(Outcome {
                        prob: o.prob * rest,
                        ..o.clone()
                    });
                }
            }
            *out = next;
        }
    }
}

/// Sorts and dedups each outcome's atoms, drops zero-probability outcomes, merges equal ones
/// (the merged list keeps the order in which outcomes first appear).
pub fn merge_outcomes(mut outs: Vec<Outcome>) -> Vec<Outcome> {
    for o in &mut outs {
        o.add.sort_unstable();
        o.add.dedup();
        o.del.sort_unstable();
        o.del.dedup();
    }
    let mut merged: Vec<Outcome> = Vec::new();
    let mut index: std::collections::HashMap<(Vec<Atom>, Vec<Atom>, u64), usize> =
        std::collections::HashMap::new();
    for o in outs.into_iter().filter(|o| o.prob > 0.0) {
        // + 0.0 makes -0 and +0 one key
        let key = (o.add.clone(), o.del.clone(), (o.reward + 0.0).to_bits());
        match index.get(&key) {
            Some(&i) => merged[i].prob += o.prob,
            None => {
                index.insert(key, merged.len());
                merged.push(o);
            }
        }
    }
    merged
}

/// What the problem asks the planner to optimise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Metric {
    /// Maximise the expected reward (`:rewards`, `(:metric maximize (reward))`).
    MaximizeReward,
    /// Maximise the probability of reaching the goal (only `:probabilistic-effects`).
    MaximizeGoalProbability,
    /// Minimise the expected number of steps (deterministic domains, `total-time`).
    MinimizeSteps,
}

/// A grounded planning task.
#[derive(Debug, Clone)]
pub struct Task {
    /// The domain's name.
    pub domain: String,
    /// The problem's name.
    pub problem: String,
    /// Ground atom names, as PPDDL writes them: `(on b1 b2)`.
    pub atoms: Vec<String>,
    /// The ground actions; the planner names an action by its index here.
    pub actions: Vec<Action>,
    /// The initial state distribution (a deterministic `:init` gives one entry with p = 1).
    pub init: Vec<(f64, State)>,
    /// The goal condition.
    pub goal: Cond,
    /// `(:goal-reward c)`, 0 when absent.
    pub goal_reward: f64,
    /// What the planner optimises.
    pub metric: Metric,
}

impl Task {
    /// How many ground atoms the task has.
    pub fn num_atoms(&self) -> usize {
        self.atoms.len()
    }

    /// Whether `s` satisfies the goal.
    pub fn is_goal(&self, s: &State) -> bool {
        self.goal.eval(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_probabilities_flatten_and_merge() {
        // (and (a) (probabilistic 0.5 (b) 0.3 (probabilistic 0.5 (c))))
        let e = Effect::And(vec![
            Effect::Add(0),
            Effect::Prob(vec![
                (0.5, Effect::Add(1)),
                (0.3, Effect::Prob(vec![(0.5, Effect::Add(2))])),
            ]),
        ]);
        let outs = flatten(&e, None);
        let total: f64 = outs.iter().map(|o| o.prob).sum();
        assert!((total - 1.0).abs() < 1e-12);
        let p = |add: &[Atom]| {
            outs.iter()
                .find(|o| o.add == add)
                .map(|o| o.prob)
                .unwrap_or(0.0)
        };
        assert!((p(&[0, 1]) - 0.5).abs() < 1e-12);
        assert!((p(&[0, 2]) - 0.15).abs() < 1e-12);
        // 0.3 * 0.5 (inner rest) + 0.2 (outer rest), merged into one outcome
        assert!((p(&[0]) - 0.35).abs() < 1e-12);
        assert_eq!(outs.len(), 3);
    }

    #[test]
    fn when_is_evaluated_in_the_state() {
        let e = Effect::When(Cond::Atom(0), Box::new(Effect::Add(1)));
        let a = Action {
            name: "(a)".into(),
            precondition: Cond::True,
            effect: e,
            static_outcomes: None,
        };
        let off = State::empty(2);
        let on = State::from_atoms(2, &[0]);
        assert!(a.outcomes(&off)[0].add.is_empty());
        assert_eq!(a.outcomes(&on)[0].add, vec![1]);
        assert!(a.outcomes(&on)[0].apply(&on).get(1));
    }
}
