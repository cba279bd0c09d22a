//! The explicit part of the MDP the search has touched: states by id, their values, and for
//! expanded states every applicable action with its cost and successor distribution.
//!
//! The criterion is a stochastic shortest path with a finite dead-end penalty (fSSPUDE,
//! Kolobov, Mausam & Weld, UAI 2012): each step costs 1 (or the negated reward under the
//! reward metric), a goal state costs nothing more (or the goal reward negated), and from any
//! state the planner may give up for the penalty `D`, so `V(s) = min(D, min_a Q(s, a))`.
//! With `D` much larger than any plan's cost the policy maximises the probability of reaching
//! the goal first and the expected cost second. States the relaxation cannot bring to the goal
//! and states without applicable actions are dead ends, valued `D` at once.

use super::heuristic::Relaxed;
use super::model::Model;
use crate::ppddl::task::State;
use std::collections::HashMap;

/// [`Node::best`] of a node without a greedy action.
pub const NO_ACTION: u32 = u32::MAX;

/// An applicable action of an expanded state.
#[derive(Debug, Clone)]
pub struct Edge {
    /// The action: index into [`Task::actions`](crate::ppddl::task::Task::actions).
    pub action: u32,
    /// Its expected step cost: the outcomes' costs weighed by their probabilities.
    pub cost: f64,
    /// Successor ids and probabilities (distinct successors, summing to 1).
    pub succ: Vec<(u32, f64)>,
}

/// A state the search has touched.
#[derive(Debug, Clone)]
pub struct Node {
    /// The state.
    pub state: State,
    /// The current estimate of `V(s)`: the heuristic's at first, then backed up; at most `D`.
    pub value: f64,
    /// It satisfies the goal.
    pub goal: bool,
    /// Known dead end: no applicable action, or the goal is relaxed-unreachable.
    pub dead: bool,
    /// Its edges have been generated ([`Space::expand`]).
    pub expanded: bool,
    /// Its value has converged: labelled by LRTDP or iLAO*, or terminal.
    pub solved: bool,
    /// Index into `edges` of the greedy action, or `NO_ACTION`.
    pub best: u32,
    /// Its applicable actions, except those that always leave the state as it is.
    pub edges: Vec<Edge>,
}

impl Node {
    /// A goal or a known dead end: its value is final.
    pub fn terminal(&self) -> bool {
        self.goal || self.dead
    }
}

/// The touched states, by id.
#[derive(Debug)]
pub struct Space {
    /// State → id.
    pub index: HashMap<State, u32>,
    /// The nodes, indexed by id.
    pub nodes: Vec<Node>,
    /// Gives a new state its first value.
    pub heuristic: Relaxed,
    /// The give-up value `D`.
    pub dead_value: f64,
    /// The value of a goal state.
    pub goal_value: f64,
    /// How many times the heuristic was evaluated.
    pub evaluations: u64,
    scratch: Vec<u32>,
}

impl Space {
    /// An empty space with give-up value `dead_value` (`D`).
    pub fn new(model: &Model, heuristic: Relaxed, dead_value: f64) -> Self {
        Space {
            index: HashMap::new(),
            nodes: Vec::new(),
            heuristic,
            dead_value,
            goal_value: model.goal_cost(),
            evaluations: 0,
            scratch: Vec::new(),
        }
    }

    /// The id of `s`, adding it (with its heuristic value) when new.
    pub fn node(&mut self, model: &Model, s: &State) -> u32 {
        if let Some(&id) = self.index.get(s) {
            return id;
        }
        let id = self.nodes.len() as u32;
        let goal = model.is_goal(s);
        let (value, dead) = if goal {
            (self.goal_value, false)
        } else {
            self.evaluations += 1;
            let h = self.heuristic.eval_cached(s);
            if h.is_finite() {
                ((h + self.goal_value).min(self.dead_value), false)
            } else {
                (self.dead_value, true)
            }
        };
        self.nodes.push(Node {
            state: s.clone(),
            value,
            goal,
            dead,
            expanded: false,
            solved: goal || dead,
            best: NO_ACTION,
            edges: Vec::new(),
        });
        self.index.insert(s.clone(), id);
        id
    }

    /// Generates the actions and successors of `id` (once).
    pub fn expand(&mut self, model: &Model, id: u32) {
        let n = &self.nodes[id as usize];
        if n.expanded || n.terminal() {
            return;
        }
        let state = n.state.clone();
        let mut acts = std::mem::take(&mut self.scratch);
        model.applicable_actions(&state, &mut acts);
        let mut edges = Vec::with_capacity(acts.len());
        for &a in &acts {
            let outs = model.outcomes(a as usize, &state);
            super::work::add_weighed(super::work::weight::OUTCOME, outs.len() as u64);
            let mut succ: Vec<(u32, f64)> = Vec::with_capacity(outs.len());
            let mut cost = 0.0;
            for o in outs.iter() {
                cost += o.prob * model.outcome_cost(o);
                let t = o.apply(&state);
                let sid = self.node(model, &t);
                match succ.iter_mut().find(|(x, _)| *x == sid) {
                    Some(e) => e.1 += o.prob,
                    None => succ.push((sid, o.prob)),
                }
            }
            // An action that always leaves the state as it is can never be worth taking.
            if succ.iter().all(|&(x, _)| x == id) {
                continue;
            }
            edges.push(Edge {
                action: a,
                cost,
                succ,
            });
        }
        self.scratch = acts;
        let node = &mut self.nodes[id as usize];
        node.expanded = true;
        if edges.is_empty() {
            node.dead = true;
            node.solved = true;
            node.value = self.dead_value;
        }
        node.edges = edges;
    }

    /// Q(s, a), with the self-loop solved in closed form: with probability `p` of staying in
    /// `s`, `Q = (c + Σ_{t≠s} p_t V(t)) / (1 − p)` (the value of retrying until it leaves), so
    /// one backup does what many would.
    #[inline]
    pub fn q(&self, id: u32, e: &Edge) -> f64 {
        let mut stay = 0.0;
        let mut rest = 0.0;
        for &(t, p) in &e.succ {
            if t == id {
                stay += p;
            } else {
                rest += p * self.nodes[t as usize].value;
            }
        }
        if stay > 0.0 {
            (e.cost + rest) / (1.0 - stay).max(1e-12)
        } else {
            e.cost + rest
        }
    }

    /// The greedy edge of an expanded node and its Q-value (ties: the lowest action index).
    pub fn greedy(&self, id: u32) -> (u32, f64) {
        let mut best = NO_ACTION;
        let mut bq = f64::INFINITY;
        let mut weighed = 0;
        for (i, e) in self.nodes[id as usize].edges.iter().enumerate() {
            weighed += e.succ.len();
            let q = self.q(id, e);
            if q < bq - 1e-12 {
                bq = q;
                best = i as u32;
            }
        }
        super::work::add_weighed(super::work::weight::WEIGH, weighed as u64);
        (best, bq)
    }

    /// The probability that edge `e` of node `id` leads to a state known to be a dead end:
    /// a terminal non-goal state, or one whose value is the dead-end penalty (an unexpanded
    /// state the heuristic cannot bring to the goal, or one the search's backups raised to
    /// the penalty).
    pub fn dead_mass(&self, id: u32, e: &Edge) -> f64 {
        e.succ
            .iter()
            .filter(|&&(t, _)| t != id && self.known_dead(t))
            .map(|&(_, p)| p)
            .sum()
    }

    /// Whether node `t` is known to be a dead end: a non-goal whose value is the dead-end
    /// penalty (a dead end of the heuristic or of the model is given it, and backups cap at it).
    pub fn known_dead(&self, t: u32) -> bool {
        let n = &self.nodes[t as usize];
        !n.goal && n.value >= self.dead_value
    }

    /// Bellman backup of an expanded, non-terminal node; returns the residual.
    pub fn backup(&mut self, id: u32) -> f64 {
        self.backup_changed(id).0
    }

    /// Bellman backup; returns the residual and whether the greedy action changed.
    pub fn backup_changed(&mut self, id: u32) -> (f64, bool) {
        let n = &self.nodes[id as usize];
        if n.terminal() || !n.expanded {
            return (0.0, false);
        }
        let (best, q) = self.greedy(id);
        let v = q.min(self.dead_value);
        let n = &mut self.nodes[id as usize];
        let r = (v - n.value).abs();
        let changed = n.best != best;
        n.value = v;
        n.best = best;
        (r, changed)
    }

    /// The residual a backup would have, without changing anything.
    pub fn residual(&self, id: u32) -> f64 {
        let n = &self.nodes[id as usize];
        if n.terminal() || !n.expanded {
            return 0.0;
        }
        let (_, q) = self.greedy(id);
        (q.min(self.dead_value) - n.value).abs()
    }

    /// Whether the planner gives up at this node (its value reached the penalty).
    pub fn hopeless(&self, id: u32) -> bool {
        let n = &self.nodes[id as usize];
        n.dead || n.value >= self.dead_value
    }

    /// The greedy action of a node, if it is expanded and has one.
    pub fn best_edge(&self, id: u32) -> Option<&Edge> {
        let n = &self.nodes[id as usize];
        if n.best == NO_ACTION {
            None
        } else {
            n.edges.get(n.best as usize)
        }
    }
}
