//! A policy (state → ground action) and what can be said about it over the model: the exact
//! probability that it reaches the goal when its reachable graph is small enough, the plan of
//! its most likely successful run, and its graph in Graphviz form.

use super::model::Model;
use crate::ppddl::task::{State, Task};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, VecDeque};

/// The action to take in each state the planner reached, and the states where it gives up
/// (dead ends, and states whose expected cost reached the dead-end penalty).
#[derive(Debug, Clone, Default)]
pub struct Policy {
    /// State → action: index into [`Task::actions`].
    pub actions: HashMap<State, usize>,
    /// The states where it gives up.
    pub stops: std::collections::HashSet<State>,
}

impl Policy {
    /// The action for `s` (index into [`Task::actions`]), if the policy has one.
    pub fn action(&self, s: &State) -> Option<usize> {
        self.actions.get(s).copied()
    }

    /// Whether the policy gives up in `s`.
    pub fn stops(&self, s: &State) -> bool {
        self.stops.contains(s)
    }

    /// How many states have an action.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// Whether no state has an action.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    /// Adds (or replaces) the actions of another policy.
    pub fn merge(&mut self, other: Policy) {
        for s in other.actions.keys() {
            self.stops.remove(s);
        }
        self.actions.extend(other.actions);
        self.stops.extend(other.stops);
    }
}

/// The graph of states a policy reaches from the initial distribution: ids in breadth-first
/// order, each with its action (None: goal, or the policy has no applicable action there) and
/// successor distribution.
pub struct Reach {
    /// The states, by id.
    pub states: Vec<State>,
    /// Per id: the state satisfies the goal.
    pub goal: Vec<bool>,
    /// Per id: the policy's action, index into [`Task::actions`].
    pub action: Vec<Option<usize>>,
    /// Per id: successor ids and probabilities under its action (empty without one).
    pub succ: Vec<Vec<(u32, f64)>>,
    /// The initial distribution: ids and probabilities.
    pub roots: Vec<(u32, f64)>,
    /// False when the exploration stopped at the size limit.
    pub complete: bool,
    /// Non-goal states where the policy has no action although some action applies.
    pub open: usize,
}

/// Breadth-first exploration of the policy's reachable graph, up to `limit` states.
pub fn reach(model: &Model, policy: &Policy, init: &[(f64, State)], limit: usize) -> Reach {
    let mut r = Reach {
        states: Vec::new(),
        goal: Vec::new(),
        action: Vec::new(),
        succ: Vec::new(),
        roots: Vec::new(),
        complete: true,
        open: 0,
    };
    let mut acts = Vec::new();
    let mut index: HashMap<State, u32> = HashMap::new();
    let mut queue = VecDeque::new();
    let mut add = |s: &State, r: &mut Reach, q: &mut VecDeque<u32>| -> u32 {
        if let Some(&i) = index.get(s) {
            return i;
        }
        let i = r.states.len() as u32;
        index.insert(s.clone(), i);
        r.states.push(s.clone());
        r.goal.push(model.is_goal(s));
        r.action.push(None);
        r.succ.push(Vec::new());
        q.push_back(i);
        i
    };
    for (p, s) in init {
        let i = add(s, &mut r, &mut queue);
        match r.roots.iter_mut().find(|x| x.0 == i) {
            Some(x) => x.1 += p,
            None => r.roots.push((i, *p)),
        }
    }
    while let Some(i) = queue.pop_front() {
        if r.goal[i as usize] {
            continue;
        }
        if r.states.len() > limit {
            r.complete = false;
            break;
        }
        let s = r.states[i as usize].clone();
        let Some(a) = policy.action(&s).filter(|&a| model.applicable(a, &s)) else {
            model.applicable_actions(&s, &mut acts);
            if !acts.is_empty() && !policy.stops(&s) {
                r.open += 1;
            }
            continue;
        };
        r.action[i as usize] = Some(a);
        let mut succ: Vec<(u32, f64)> = Vec::new();
        let outs = model.outcomes(a, &s);
        super::work::add_weighed(super::work::weight::OUTCOME, outs.len() as u64);
        for o in outs.iter() {
            let t = o.apply(&s);
            let j = add(&t, &mut r, &mut queue);
            match succ.iter_mut().find(|x| x.0 == j) {
                Some(x) => x.1 += o.prob,
                None => succ.push((j, o.prob)),
            }
        }
        r.succ[i as usize] = succ;
    }
    r
}

/// The probability that the policy reaches the goal, when its reachable graph has at most
/// `limit` states and the policy is closed (it has an action in every reachable non-goal
/// state where one applies); None otherwise. States that cannot reach a goal state in the graph get 0;
/// the rest are solved by Gauss–Seidel iteration to a residual of 1e-12.
pub fn goal_probability(
    model: &Model,
    policy: &Policy,
    init: &[(f64, State)],
    limit: usize,
) -> Option<f64> {
    let r = reach(model, policy, init, limit);
    if !r.complete || r.open > 0 {
        return None;
    }
    reach_goal_probability(&r)
}

/// The goal probability over an explored graph (see [`goal_probability`]); None when the
/// iteration did not converge within its sweep budget.
pub fn reach_goal_probability(r: &Reach) -> Option<f64> {
    let n = r.states.len();
    // Backward reachability from the goal states.
    let mut pred: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (i, s) in r.succ.iter().enumerate() {
        for &(j, _) in s {
            pred[j as usize].push(i as u32);
        }
    }
    let mut can = vec![false; n];
    let mut stack: Vec<u32> = (0..n as u32).filter(|&i| r.goal[i as usize]).collect();
    for &i in &stack {
        can[i as usize] = true;
    }
    while let Some(j) = stack.pop() {
        for &i in &pred[j as usize] {
            if !can[i as usize] {
                can[i as usize] = true;
                stack.push(i);
            }
        }
    }
    let mut p: Vec<f64> = (0..n).map(|i| if r.goal[i] { 1.0 } else { 0.0 }).collect();
    // Sweep in reverse breadth-first order: values flow from the goal towards the roots.
    let order: Vec<usize> = (0..n).rev().filter(|&i| can[i] && !r.goal[i]).collect();
    let sweeps = (200_000_000 / order.len().max(1)).clamp(1_000, 1_000_000);
    let mut converged = order.is_empty();
    let weighed: usize = order.iter().map(|&i| r.succ[i].len()).sum();
    for _ in 0..sweeps {
        super::work::add_weighed(super::work::weight::SWEEP, weighed as u64);
        let mut delta: f64 = 0.0;
        for &i in &order {
            let v: f64 = r.succ[i].iter().map(|&(j, q)| q * p[j as usize]).sum();
            delta = delta.max((v - p[i]).abs());
            p[i] = v;
        }
        if delta < 1e-12 {
            converged = true;
            break;
        }
    }
    converged.then(|| r.roots.iter().map(|&(i, q)| q * p[i as usize]).sum())
}

/// The action sequence of the policy's most likely run that reaches the goal (Dijkstra on
/// −log probability over at most `limit` states), or, when no run reaches it, of the run
/// that follows the most likely outcome until it repeats a state or stops.
pub fn most_likely_plan(
    model: &Model,
    policy: &Policy,
    init: &[(f64, State)],
    limit: usize,
) -> Vec<usize> {
    let mut index: HashMap<State, u32> = HashMap::new();
    let mut states: Vec<State> = Vec::new();
    let mut dist: Vec<f64> = Vec::new();
    let mut parent: Vec<Option<(u32, usize)>> = Vec::new();
    let mut heap: BinaryHeap<Reverse<(u64, u32)>> = BinaryHeap::new();
    for (p, s) in init {
        if *p <= 0.0 {
            continue;
        }
        let d = -p.ln();
        let d = d.max(0.0);
        let i = *index.entry(s.clone()).or_insert_with(|| {
            states.push(s.clone());
            dist.push(f64::INFINITY);
            parent.push(None);
            states.len() as u32 - 1
        });
        if d < dist[i as usize] {
            dist[i as usize] = d;
            heap.push(Reverse((d.to_bits(), i)));
        }
    }
    let mut done = vec![false; states.len()];
    let mut popped = 0usize;
    while let Some(Reverse((bits, i))) = heap.pop() {
        let d = f64::from_bits(bits);
        if done.get(i as usize).copied().unwrap_or(false) || d > dist[i as usize] {
            continue;
        }
        if done.len() <= i as usize {
            done.resize(i as usize + 1, false);
        }
        done[i as usize] = true;
        let s = states[i as usize].clone();
        if model.is_goal(&s) {
            let mut plan = Vec::new();
            let mut cur = i;
            while let Some((prev, a)) = parent[cur as usize] {
                plan.push(a);
                cur = prev;
            }
            plan.reverse();
            return plan;
        }
        popped += 1;
        if popped > limit {
            break;
        }
        let Some(a) = policy.action(&s).filter(|&a| model.applicable(a, &s)) else {
            continue;
        };
        for o in model.outcomes(a, &s).iter() {
            if o.prob <= 0.0 {
                continue;
            }
            let t = o.apply(&s);
            let nd = d + (-o.prob.ln()).max(0.0);
            let j = *index.entry(t.clone()).or_insert_with(|| {
                states.push(t);
                dist.push(f64::INFINITY);
                parent.push(None);
                states.len() as u32 - 1
            });
            if nd < dist[j as usize] {
                dist[j as usize] = nd;
                parent[j as usize] = Some((i, a));
                heap.push(Reverse((nd.to_bits(), j)));
            }
        }
    }
    // No successful run found: follow the most likely outcomes.
    let mut plan = Vec::new();
    let Some((_, mut s)) = init.iter().max_by(|a, b| a.0.total_cmp(&b.0)).cloned() else {
        return plan;
    };
    let mut seen = std::collections::HashSet::new();
    while seen.insert(s.clone()) && plan.len() < limit {
        let Some(a) = policy.action(&s).filter(|&a| model.applicable(a, &s)) else {
            break;
        };
        plan.push(a);
        let outs = model.outcomes(a, &s);
        let Some(o) = outs.iter().max_by(|x, y| x.prob.total_cmp(&y.prob)) else {
            break;
        };
        s = o.apply(&s);
    }
    plan
}

/// The policy's reachable graph (up to `limit` states) in Graphviz dot: states as nodes
/// (labelled with their true atoms), edges labelled with the action and the probability.
pub fn to_dot(model: &Model, policy: &Policy, init: &[(f64, State)], limit: usize) -> String {
    use petgraph::graph::DiGraph;
    let task: &Task = model.task;
    let r = reach(model, policy, init, limit);
    let mut g: DiGraph<String, String> = DiGraph::new();
    let ids: Vec<_> = r
        .states
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let atoms: Vec<&str> = s.atoms().map(|a| task.atoms[a as usize].as_str()).collect();
            let mut label = format!("s{i}");
            if r.goal[i] {
                label.push_str(" (goal)");
            } else if r.action[i].is_none() {
                label.push_str(" (stop)");
            }
            label.push('\n');
            label.push_str(&atoms.join(" "));
            g.add_node(label)
        })
        .collect();
    for (i, s) in r.succ.iter().enumerate() {
        if let Some(a) = r.action[i] {
            for &(j, p) in s {
                g.add_edge(
                    ids[i],
                    ids[j as usize],
                    format!("{} p={}", task.actions[a].name, fmt_prob(p)),
                );
            }
        }
    }
    format!("{}", petgraph::dot::Dot::new(&g))
}

fn fmt_prob(p: f64) -> String {
    let s = format!("{p:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() {
        "0".into()
    } else {
        s.into()
    }
}
