//! Determinise and replan, in the style of FF-Replan (Yoon, Fern & Givan, ICAPS 2007): every
//! outcome of every action becomes a deterministic action (the all-outcomes determinisation),
//! a deterministic planner finds a path to the goal, the agent follows it while the world
//! does what the path expected, and plans again from wherever it lands otherwise.
//!
//! The deterministic planner is weighted A* (f = g + 2h) guided by h_ff. Unlike FF-Replan,
//! an outcome of probability p costs c / p, so the paths it finds lean on likely outcomes
//! (FF-Replan's paths may hinge on a one-in-ten success). It does not reason about dead ends
//! beyond pruning relaxed-unreachable states, so it is the scalable fallback, not the default.

use super::heuristic::{HeuristicKind, Relaxed};
use super::model::Model;
use super::Budget;
use crate::ppddl::task::State;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

pub struct Replanner {
    heuristic: Relaxed,
    /// The action to take in each state on a path found so far.
    pub path_actions: HashMap<State, usize>,
    /// The most states one search may generate.
    pub max_nodes: usize,
    pub searches: usize,
}

const WEIGHT: f64 = 2.0;

impl Replanner {
    pub fn new(model: &Model) -> Self {
        Replanner {
            heuristic: Relaxed::new(model, HeuristicKind::Ff),
            path_actions: HashMap::new(),
            max_nodes: 500_000,
            searches: 0,
        }
    }

    /// The action for `s`: along a known path, or from a new search. None when the goal
    /// holds, no path was found (within the budget), or no action applies.
    pub fn act(&mut self, model: &Model, s: &State, budget: &Budget) -> Option<usize> {
        if model.is_goal(s) {
            return None;
        }
        if let Some(&a) = self.path_actions.get(s) {
            return Some(a);
        }
        let path = self.search(model, s, budget)?;
        for (state, a) in path {
            self.path_actions.insert(state, a);
        }
        self.path_actions.get(s).copied()
    }

    /// Weighted A* in the all-outcomes determinisation; the path as (state, action) pairs.
    pub fn search(
        &mut self,
        model: &Model,
        start: &State,
        budget: &Budget,
    ) -> Option<Vec<(State, usize)>> {
        self.searches += 1;
        let h0 = self.heuristic.eval(start);
        if !h0.is_finite() {
            return None;
        }
        // node: state, parent, action from parent, g
        let mut states: Vec<State> = vec![start.clone()];
        let mut parent: Vec<(u32, usize)> = vec![(u32::MAX, usize::MAX)];
        let mut g: Vec<f64> = vec![0.0];
        let mut closed: Vec<bool> = vec![false];
        let mut hv: Vec<f64> = vec![h0];
        let mut index: HashMap<State, u32> = HashMap::new();
        index.insert(start.clone(), 0);
        let mut open: BinaryHeap<Reverse<(u64, u64, u32)>> = BinaryHeap::new();
        let mut tick: u64 = 0;
        open.push(Reverse((key(WEIGHT * h0), tick, 0)));
        let mut acts = Vec::new();
        while let Some(Reverse((_, _, i))) = open.pop() {
            if closed[i as usize] {
                continue;
            }
            closed[i as usize] = true;
            let s = states[i as usize].clone();
            if model.is_goal(&s) {
                let mut path = Vec::new();
                let mut cur = i;
                while parent[cur as usize].0 != u32::MAX {
                    let (p, a) = parent[cur as usize];
                    path.push((states[p as usize].clone(), a));
                    cur = p;
                }
                path.reverse();
                return Some(path);
            }
            if states.len() > self.max_nodes || (tick % 64 == 0 && budget.expired()) {
                return None;
            }
            model.applicable_actions(&s, &mut acts);
            for &a in &acts {
                let outs = model.outcomes(a as usize, &s);
                for o in outs.iter() {
                    if o.prob <= 0.0 {
                        continue;
                    }
                    let t = o.apply(&s);
                    if t == s {
                        continue;
                    }
                    let ng = g[i as usize] + model.outcome_cost(o) / o.prob;
                    let j = match index.get(&t) {
                        Some(&j) => {
                            if ng >= g[j as usize] - 1e-12 || closed[j as usize] {
                                continue;
                            }
                            g[j as usize] = ng;
                            parent[j as usize] = (i, a as usize);
                            j
                        }
                        None => {
                            let j = states.len() as u32;
                            index.insert(t.clone(), j);
                            states.push(t);
                            parent.push((i, a as usize));
                            g.push(ng);
                            let h = self.heuristic.eval(&states[j as usize]);
                            closed.push(!h.is_finite());
                            hv.push(h);
                            if !h.is_finite() {
                                continue;
                            }
                            j
                        }
                    };
                    let h = hv[j as usize];
                    tick += 1;
                    open.push(Reverse((key(ng + WEIGHT * h), tick, j)));
                }
            }
        }
        None
    }
}

fn key(f: f64) -> u64 {
    f.max(0.0).to_bits()
}
