//! An independent check of the planner's optimality on small IPPC-2006 problems.
//!
//! The check does not use the planner's search space or its policy evaluation: it enumerates
//! every state reachable from the initial distribution under any action (through the grounded
//! task's own `applicable` and `outcomes`), then computes by value iteration
//!
//! - the MAXPROB optimum: the largest probability of ever reaching the goal (no costs), from 0
//!   upwards so that it converges to the least fixed point, which is the optimum;
//! - the finite-horizon optimum: the largest probability of reaching the goal within the turn
//!   limit (the IPPC scores a round only if it reaches the goal within that many actions);
//! - the planner's policy, followed over the same graph: its probability of ever reaching the
//!   goal and of reaching it within the turn limit.
//!
//! The corpus is not in the repository: it is read from `../shared/ppddl` (or the directory
//! named by `TSC_PPDDL_CORPUS`); when absent these tests say so and return.
//!
//! `optimum_table` (ignored) prints the comparison for the problems named in `TSC_OPT_PROBLEMS`
//! (`drive/p01,ex-blocksworld/p04`, default: the nine where the table was below mGPT's count).

use std::collections::{HashMap, VecDeque};
use std::path::Path;
use tsc::plan::{PlannerConfig, Policy};
use tsc::ppddl::task::{State, Task};

mod corpus;
use corpus::corpus;

/// Loads a problem: alone when its file defines its domain, else with the folder's domain.
fn load(problem: &Path) -> Task {
    let text = std::fs::read_to_string(problem).unwrap();
    let mut files = Vec::new();
    if !text.contains("(define (domain") {
        let d = problem.with_file_name("domain.pddl");
        files.push((
            d.display().to_string(),
            std::fs::read_to_string(&d).unwrap(),
        ));
    }
    files.push((problem.display().to_string(), text));
    let mut map = tsc::diag::SourceMap::new();
    let ids: Vec<_> = files.into_iter().map(|(n, t)| map.add(n, t)).collect();
    tsc::ppddl::load_task(&map, &ids).unwrap_or_else(|_| panic!("{} loads", problem.display()))
}

/// An applicable action and its successor distribution.
type Edge = (usize, Vec<(usize, f64)>);

/// The full reachable MDP: every state reachable under any action, with every applicable
/// action's successor distribution.
struct Mdp {
    states: Vec<State>,
    goal: Vec<bool>,
    /// Per state: (action, [(successor, probability)]).
    edges: Vec<Vec<Edge>>,
    roots: Vec<(usize, f64)>,
}

fn explore(task: &Task, limit: usize) -> Option<Mdp> {
    let mut index: HashMap<State, usize> = HashMap::new();
    let mut m = Mdp {
        states: Vec::new(),
        goal: Vec::new(),
        edges: Vec::new(),
        roots: Vec::new(),
    };
    let mut queue = VecDeque::new();
    let mut id = |s: &State, m: &mut Mdp, q: &mut VecDeque<usize>| -> usize {
        if let Some(&i) = index.get(s) {
            return i;
        }
        let i = m.states.len();
        index.insert(s.clone(), i);
        m.states.push(s.clone());
        m.goal.push(task.is_goal(s));
        m.edges.push(Vec::new());
        q.push_back(i);
        i
    };
    for (p, s) in &task.init {
        let i = id(s, &mut m, &mut queue);
        m.roots.push((i, *p));
    }
    while let Some(i) = queue.pop_front() {
        if m.states.len() > limit {
            return None;
        }
        if m.goal[i] {
            continue;
        }
        let s = m.states[i].clone();
        let mut edges = Vec::new();
        for (a, act) in task.actions.iter().enumerate() {
            if !act.applicable(&s) {
                continue;
            }
            let outs = act.outcomes(&s);
            let total: f64 = outs.iter().map(|o| o.prob).sum();
            assert!(
                (total - 1.0).abs() < 1e-9,
                "{}: outcome probabilities sum to {total}",
                act.name
            );
            let mut succ: Vec<(usize, f64)> = Vec::new();
            for o in &outs {
                let t = id(&o.apply(&s), &mut m, &mut queue);
                match succ.iter_mut().find(|x| x.0 == t) {
                    Some(x) => x.1 += o.prob,
                    None => succ.push((t, o.prob)),
                }
            }
            edges.push((a, succ));
        }
        m.edges[i] = edges;
    }
    Some(m)
}

fn start_value(m: &Mdp, v: &[f64]) -> f64 {
    m.roots.iter().map(|&(i, p)| p * v[i]).sum()
}

/// MAXPROB by Gauss–Seidel value iteration from 0 (the least fixed point).
fn maxprob(m: &Mdp) -> Vec<f64> {
    let mut v: Vec<f64> = m.goal.iter().map(|&g| if g { 1.0 } else { 0.0 }).collect();
    for _ in 0..1_000_000 {
        let mut res = 0.0f64;
        for i in 0..v.len() {
            if m.goal[i] {
                continue;
            }
            let best = m.edges[i]
                .iter()
                .map(|(_, succ)| succ.iter().map(|&(t, p)| p * v[t]).sum::<f64>())
                .fold(0.0, f64::max);
            res = res.max(best - v[i]);
            v[i] = best;
        }
        if res < 1e-13 {
            break;
        }
    }
    v
}

/// The largest probability of reaching the goal within `turns` actions.
fn horizon(m: &Mdp, turns: usize) -> Vec<f64> {
    let mut v: Vec<f64> = m.goal.iter().map(|&g| if g { 1.0 } else { 0.0 }).collect();
    for _ in 0..turns {
        v = (0..v.len())
            .map(|i| {
                if m.goal[i] {
                    1.0
                } else {
                    m.edges[i]
                        .iter()
                        .map(|(_, succ)| succ.iter().map(|&(t, p)| p * v[t]).sum::<f64>())
                        .fold(0.0, f64::max)
                }
            })
            .collect();
    }
    v
}

/// The policy's action per state of the MDP (an index into that state's edges).
fn policy_edges(m: &Mdp, policy: &Policy) -> Vec<Option<usize>> {
    m.states
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let a = policy.action(s)?;
            m.edges[i].iter().position(|(b, _)| *b == a)
        })
        .collect()
}

/// The policy's probability of ever reaching the goal (iteration from 0).
fn policy_value(m: &Mdp, pe: &[Option<usize>]) -> Vec<f64> {
    let mut v: Vec<f64> = m.goal.iter().map(|&g| if g { 1.0 } else { 0.0 }).collect();
    for _ in 0..1_000_000 {
        let mut res = 0.0f64;
        for i in 0..v.len() {
            let Some(e) = pe[i].filter(|_| !m.goal[i]) else {
                continue;
            };
            let x: f64 = m.edges[i][e].1.iter().map(|&(t, p)| p * v[t]).sum();
            res = res.max(x - v[i]);
            v[i] = x;
        }
        if res < 1e-13 {
            break;
        }
    }
    v
}

/// The policy's probability of reaching the goal within `turns` actions.
fn policy_horizon(m: &Mdp, pe: &[Option<usize>], turns: usize) -> Vec<f64> {
    let mut v: Vec<f64> = m.goal.iter().map(|&g| if g { 1.0 } else { 0.0 }).collect();
    for _ in 0..turns {
        v = (0..v.len())
            .map(|i| match pe[i] {
                _ if m.goal[i] => 1.0,
                Some(e) => m.edges[i][e].1.iter().map(|&(t, p)| p * v[t]).sum(),
                None => 0.0,
            })
            .collect();
    }
    v
}

/// P(X >= k) for X ~ Binomial(n, p).
fn binomial_tail(n: u64, k: u64, p: f64) -> f64 {
    let mut total = 0.0;
    for x in k..=n {
        let mut c = 1.0f64;
        for j in 0..x {
            c = c * (n - j) as f64 / (j + 1) as f64;
        }
        total += c * p.powi(x as i32) * (1.0 - p).powi((n - x) as i32);
    }
    total
}

struct Comparison {
    states: usize,
    maxprob: f64,
    horizon: f64,
    ours: f64,
    ours_horizon: f64,
    reported: f64,
    converged: bool,
}

fn compare(task: &Task, turns: usize) -> Option<Comparison> {
    let limit = std::env::var("TSC_OPT_LIMIT")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2_000_000);
    let m = explore(task, limit)?;
    let r = tsc::plan::solve(task, &PlannerConfig::default());
    let pe = policy_edges(&m, &r.policy);
    Some(Comparison {
        states: m.states.len(),
        maxprob: start_value(&m, &maxprob(&m)),
        horizon: start_value(&m, &horizon(&m, turns)),
        ours: start_value(&m, &policy_value(&m, &pe)),
        ours_horizon: start_value(&m, &policy_horizon(&m, &pe, turns)),
        reported: r.goal_probability,
        converged: r.converged,
    })
}

#[test]
fn binomial_tail_is_right() {
    assert!((binomial_tail(30, 0, 0.3) - 1.0).abs() < 1e-12);
    assert!((binomial_tail(30, 30, 0.5) - 0.5f64.powi(30)).abs() < 1e-18);
    // P(X >= 1) = 1 - (1 - p)^n
    assert!((binomial_tail(10, 1, 0.2) - (1.0 - 0.8f64.powi(10))).abs() < 1e-12);
}

/// On the problems where the table fell below mGPT's count, the planner's policy reaches the
/// optimum of both criteria (within 1e-6): the probability of ever reaching the goal and that
/// of reaching it within 200 turns.
#[test]
fn the_planner_is_optimal_on_small_ippc_problems() {
    let Some(dir) = corpus() else { return };
    for p in ["drive/p01", "drive-unrolled/p05", "ex-blocksworld/p04"] {
        let task = load(&dir.join(format!("ippc2006/{p}.pddl")));
        let c = compare(&task, 200).expect("a small state space");
        assert!(
            c.ours >= c.maxprob - 1e-6,
            "{p}: policy {} < MAXPROB optimum {}",
            c.ours,
            c.maxprob
        );
        assert!(
            c.ours_horizon >= c.horizon - 1e-6,
            "{p}: policy within 200 turns {} < optimum {}",
            c.ours_horizon,
            c.horizon
        );
        assert!((c.reported - c.ours).abs() < 1e-6, "{p}");
    }
}

#[test]
#[ignore = "prints the optimum table; see the module doc"]
fn optimum_table() {
    let Some(dir) = corpus() else { return };
    let list = std::env::var("TSC_OPT_PROBLEMS").unwrap_or_else(|_| {
        "drive/p01:25,drive/p02:24,drive/p03:23,drive/p05:28,drive-unrolled/p01:27,\
         drive-unrolled/p03:25,drive-unrolled/p04:26,drive-unrolled/p05:27,ex-blocksworld/p04:21"
            .into()
    });
    println!("| problem | states | MAXPROB optimum | optimum within 200 turns | ours | ours within 200 turns | converged | mGPT | P(X >= mGPT) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for item in list.split(',') {
        let (p, k) = item.split_once(':').unwrap_or((item, "0"));
        let k: u64 = k.parse().unwrap_or(0);
        let task = load(&dir.join(format!("ippc2006/{p}.pddl")));
        match compare(&task, 200) {
            Some(c) => println!(
                "| {p} | {} | {:.4} | {:.4} | {:.4} | {:.4} | {} | {k} | {:.3} |",
                c.states,
                c.maxprob,
                c.horizon,
                c.ours,
                c.ours_horizon,
                if c.converged { "yes" } else { "no" },
                binomial_tail(30, k, c.ours_horizon)
            ),
            None => println!("| {p} | too many | | | | | | {k} | |"),
        }
    }
}

/// Where the turn limit bites (pitchcatch: the search's policy maximises the probability of
/// ever reaching the goal, 0.988 on p06, but reaches it within 200 turns only with 0.551),
/// `tsc plan`'s rounds follow the finite-horizon optimum, and its exact probability within
/// the limit is the one the independent check computes. Where it does not bite (drive), the
/// rounds keep the search's policy.
#[test]
fn the_rounds_reach_the_optimum_within_the_turn_limit() {
    let Some(dir) = corpus() else { return };
    for (p, bites) in [
        ("pitchcatch/p04", true),
        ("pitchcatch/p06", true),
        ("drive/p02", false),
    ] {
        let task = load(&dir.join(format!("ippc2006/{p}.pddl")));
        let m = explore(&task, 100_000).expect("a small state space");
        let optimum = start_value(&m, &horizon(&m, 200));
        let r = tsc::plan::solve(&task, &PlannerConfig::default());
        let pe = policy_edges(&m, &r.policy);
        let stationary = start_value(&m, &policy_horizon(&m, &pe, 200));
        assert_eq!(stationary < optimum - 1e-3, bites, "{p}");
        let opts = tsc::cli::plan::Options {
            config: PlannerConfig {
                estimate_rounds: 0,
                ..PlannerConfig::default()
            },
            time_limit: std::time::Duration::from_secs(60),
            rounds: 30,
            turns: 200,
        };
        let o = tsc::cli::plan::plan_task(&task, &opts, false);
        assert_eq!(o.turn_aware, bites, "{p}");
        let within = o.goal_probability_within_turns.expect("exact");
        assert!(
            (within - optimum).abs() < 1e-9,
            "{p}: {within} against the optimum {optimum}"
        );
    }
}

fn atom(task: &Task, name: &str) -> u32 {
    task.atoms
        .iter()
        .position(|a| a == name)
        .unwrap_or_else(|| panic!("no atom `{name}`")) as u32
}

fn action(task: &Task, name: &str) -> usize {
    task.actions
        .iter()
        .position(|a| a.name == name)
        .unwrap_or_else(|| panic!("no action `{name}`"))
}

/// The successor distribution of `name` in `s`, as (probability, sorted true atoms).
fn successors(task: &Task, name: &str, s: &State) -> Vec<(f64, Vec<String>)> {
    let a = &task.actions[action(task, name)];
    assert!(a.applicable(s), "{name} applies");
    let mut out: Vec<(f64, Vec<String>)> = a
        .outcomes(s)
        .iter()
        .map(|o| {
            let t = o.apply(s);
            let mut names: Vec<String> =
                t.atoms().map(|x| task.atoms[x as usize].clone()).collect();
            names.sort();
            (o.prob, names)
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// The grounding of the two domains behind the nine problems, against the PPDDL text read by
/// hand (mdpsim's semantics): effect conditions read the state before the action, a
/// `probabilistic` summing to less than 1 leaves the rest as no change, deletes come before
/// adds, independent `probabilistic` effects multiply.
#[test]
fn drive_and_exploding_blocks_ground_as_the_text_says() {
    let Some(dir) = corpus() else { return };
    let ippc = dir.join("ippc2006");
    // exploding-blocksworld p04: b5 is held; putting it down destroys the table with 2/5
    // while b5 has not detonated, and never once it has.
    let t = load(&ippc.join("ex-blocksworld/p04.pddl"));
    let mut s = t.init[0].1.clone();
    let pick = &t.actions[action(&t, "(pick-up b5 b4)")];
    assert_eq!(pick.outcomes(&s).len(), 1);
    s = pick.outcomes(&s)[0].apply(&s);
    let outs = successors(&t, "(put-down b5)", &s);
    assert_eq!(outs.len(), 2);
    assert!((outs[0].0 - 0.4).abs() < 1e-12 && (outs[1].0 - 0.6).abs() < 1e-12);
    let destroyed = &outs[0].1;
    for gone in ["(no-destroyed-table)", "(no-detonated b5)", "(holding b5)"] {
        assert!(!destroyed.iter().any(|a| a == gone), "{gone}");
    }
    assert!(destroyed.iter().any(|a| a == "(on-table b5)"));
    assert!(outs[1].1.iter().any(|a| a == "(no-destroyed-table)"));
    let mut detonated = s.clone();
    detonated.set(atom(&t, "(no-detonated b5)"), false);
    let outs = successors(&t, "(put-down b5)", &detonated);
    assert_eq!(outs.len(), 1);
    assert!(outs[0].1.iter().any(|a| a == "(no-destroyed-table)"));
    // Putting b5 back on b4: b4 is destroyed with 1/10.
    let outs = successors(&t, "(put-on-block b5 b4)", &s);
    assert!((outs[0].0 - 0.1).abs() < 1e-12);
    assert!(!outs[0].1.iter().any(|a| a == "(no-destroyed b4)"));

    // drive p01: at (c0, c0) heading east, an east–west light is green with 9/10 ...
    let t = load(&ippc.join("drive/p01.pddl"));
    let s = t.init[0].1.clone();
    let outs = successors(&t, "(look_at_light c0 c0)", &s);
    assert_eq!(outs.len(), 2);
    assert!((outs[0].0 - 0.1).abs() < 1e-12 && (outs[1].0 - 0.9).abs() < 1e-12);
    assert!(outs[1].1.iter().any(|a| a == "(light_color green)"));
    assert!(!outs[1].1.iter().any(|a| a == "(light_color unknown)"));
    // ... then going straight east on a short road: heading east is deleted and added (it
    // stays), and the car dies with 1/50 (the medium and long roads' `when`s do not hold).
    let mut green = s.clone();
    green.set(atom(&t, "(light_color unknown)"), false);
    green.set(atom(&t, "(light_color green)"), true);
    let outs = successors(&t, "(proceed c0 c0 c1 c0 east east short straight)", &green);
    assert_eq!(outs.len(), 2);
    assert!((outs[0].0 - 0.02).abs() < 1e-12);
    for (_, atoms) in &outs {
        assert!(atoms.iter().any(|a| a == "(heading east)"));
        assert!(atoms.iter().any(|a| a == "(at c1 c0)"));
        assert!(atoms.iter().any(|a| a == "(light_color unknown)"));
    }
    assert!(!outs[0].1.iter().any(|a| a == "(alive)"));
    // Waiting at a red quick light: dies with 1/100, turns green with 1/2, independently.
    let mut red = s.clone();
    red.set(atom(&t, "(light_color unknown)"), false);
    red.set(atom(&t, "(light_color red)"), true);
    let outs = successors(&t, "(wait_on_light c0 c0)", &red);
    let p: Vec<f64> = outs.iter().map(|o| o.0).collect();
    assert_eq!(outs.len(), 4, "{p:?}");
    for (want, got) in [0.005, 0.005, 0.495, 0.495].iter().zip(&p) {
        assert!((want - got).abs() < 1e-12, "{p:?}");
    }
}

/// The triangle tireworld of size `n` as `tools/triangle-tireworld.py N` writes it (flat
/// tyres with probability 0.5, the goal reward), built here so that the test needs no Python;
/// [`the_generator_writes_what_the_test_builds`] checks the two agree.
fn triangle_text(n: usize) -> String {
    let rows = 2 * n + 1;
    let len = |r: usize| rows + 1 - r;
    let name = |(r, c): (usize, usize)| format!("l-{r}-{c}");
    let locations: Vec<(usize, usize)> = (1..=rows)
        .flat_map(|r| (1..=len(r)).map(move |c| (r, c)))
        .collect();
    let mut roads = Vec::new();
    for r in 1..=rows {
        if r % 2 == 1 {
            roads.extend((1..len(r)).map(|c| ((r, c), (r, c + 1))));
            if r < rows {
                for c in 1..=len(r + 1) {
                    roads.push(((r, c), (r + 1, c)));
                    roads.push(((r + 1, c), (r, c + 1)));
                }
            }
        } else if r < rows {
            for c in (1..=len(r + 1)).step_by(2) {
                roads.push(((r, c), (r + 1, c)));
                roads.push(((r + 1, c), (r, c + 1)));
            }
        }
    }
    let spares: Vec<(usize, usize)> = locations
        .iter()
        .copied()
        .filter(|&(r, c)| r % 2 == 0 || (r > 1 && (c == 1 || c == len(r))))
        .collect();
    let header = [
        format!("; Triangle tireworld of size {n} (tools/triangle-tireworld.py {n}): {rows} rows, the short"),
        format!("; road 2N = {} moves long with no spare, the long road with spares all the way.", 2 * n),
        "(define (domain triangle-tire)".into(),
        "  (:requirements :typing :strips :probabilistic-effects :rewards)".into(),
        "  (:types location)".into(),
        "  (:predicates (vehicle-at ?loc - location) (spare-in ?loc - location)".into(),
        "               (road ?from - location ?to - location) (not-flattire) (hasspare))".into(),
        "  (:action move-car".into(),
        "    :parameters (?from - location ?to - location)".into(),
        "    :precondition (and (vehicle-at ?from) (road ?from ?to) (not-flattire))".into(),
        "    :effect (and (vehicle-at ?to) (not (vehicle-at ?from))".into(),
        "                 (probabilistic 0.5 (not (not-flattire)))))".into(),
        "  (:action loadtire".into(),
        "    :parameters (?loc - location)".into(),
        "    :precondition (and (vehicle-at ?loc) (spare-in ?loc))".into(),
        "    :effect (and (hasspare) (not (spare-in ?loc))))".into(),
        "  (:action changetire".into(),
        "    :precondition (hasspare)".into(),
        "    :effect (and (not (hasspare)) (not-flattire))))".into(),
        String::new(),
        format!("(define (problem triangle-tire-{n})"),
        "  (:domain triangle-tire)".into(),
        format!(
            "  (:objects {} - location)",
            locations.iter().map(|&l| name(l)).collect::<Vec<_>>().join(" ")
        ),
        "  (:init (vehicle-at l-1-1) (not-flattire)".into(),
    ];
    let mut lines = header.to_vec();
    lines.extend(
        roads
            .iter()
            .map(|&(a, b)| format!("    (road {} {})", name(a), name(b))),
    );
    lines.extend(
        spares
            .iter()
            .map(|&l| format!("    (spare-in {})", name(l))),
    );
    if let Some(last) = lines.last_mut() {
        last.push(')');
    }
    lines.push(format!("  (:goal (vehicle-at l-1-{rows}))"));
    lines.push("  (:goal-reward 100)".into());
    lines.push("  (:metric maximize (reward)))".into());
    lines.join("\n") + "\n"
}

/// [`triangle_text`], grounded.
fn triangle(n: usize) -> Task {
    let mut map = tsc::diag::SourceMap::new();
    let id = map.add(format!("triangle-tire-{n}.pddl"), triangle_text(n));
    tsc::ppddl::load_task(&map, &[id]).unwrap_or_else(|_| panic!("triangle {n} loads"))
}

/// The generator users run writes, byte for byte, what the tests here plan (where there is
/// a Python to run it: it is the one test of this file that needs one, and says so when it
/// cannot).
#[test]
fn the_generator_writes_what_the_test_builds() {
    let root = env!("CARGO_MANIFEST_DIR");
    for n in 1..=4 {
        let out = std::process::Command::new("python3")
            .arg(format!("{root}/tools/triangle-tireworld.py"))
            .arg(n.to_string())
            .output();
        let Ok(out) = out else {
            corpus::skipped("no python3 to run tools/triangle-tireworld.py");
            return;
        };
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(
            String::from_utf8(out.stdout).unwrap(),
            triangle_text(n),
            "n = {n}"
        );
    }
}

/// The probability of reaching the goal by the short road alone (row 1, no spare), over the
/// full MDP: the policy that always takes the move along row 1, and nothing where it has none.
fn short_road(task: &Task, m: &Mdp) -> f64 {
    let along: Vec<bool> = task
        .actions
        .iter()
        .map(|a| {
            let parts: Vec<&str> = a.bare_name().split(' ').collect();
            parts.len() == 3
                && parts[0] == "move-car"
                && parts[1].starts_with("l-1-")
                && parts[2].starts_with("l-1-")
        })
        .collect();
    let pe: Vec<Option<usize>> = m
        .edges
        .iter()
        .map(|e| e.iter().position(|(a, _)| along[*a]))
        .collect();
    start_value(m, &policy_value(m, &pe))
}

/// The "probabilistically interesting" family (Little and Thiébaux 2007, IPPC-2008): on the
/// sizes whose whole MDP is enumerated here, its optimum is 1 (the long road has spares all the
/// way), the short road alone reaches the goal with 0.5^(2n − 1), and the planner's policy
/// reaches the optimum of both criteria (ever, and within 200 turns) and reports what it is.
#[test]
fn the_planner_is_optimal_on_triangle_tireworlds() {
    for n in 1..=3 {
        let task = triangle(n);
        let m = explore(&task, 2_000_000).expect("a small state space");
        let short = short_road(&task, &m);
        let want = 0.5f64.powi(2 * n as i32 - 1);
        assert!(
            (short - want).abs() < 1e-12,
            "n = {n}: short road {short} ≠ {want}"
        );
        let c = compare(&task, 200).expect("a small state space");
        assert!(
            (c.maxprob - 1.0).abs() < 1e-9,
            "n = {n}: optimum {}",
            c.maxprob
        );
        assert!(
            c.ours >= c.maxprob - 1e-6,
            "n = {n}: policy {} < optimum {} ({} states)",
            c.ours,
            c.maxprob,
            c.states
        );
        assert!(c.ours_horizon >= c.horizon - 1e-6, "n = {n}");
        assert!((c.reported - c.ours).abs() < 1e-6, "n = {n}");
    }
}

/// Where the search has not solved a state, the rounds act by determinising and replanning,
/// whose shortest path in a triangle tireworld is the short road, the trap; one step of the
/// search's values (here: the heuristic's, no search having run) shows its flat-tyre outcome is
/// a dead end half the time, and with `avoid_dead_ends` the planner takes the greedy action
/// instead: down to the first spare. Determinise-and-replan alone, and the default, take the
/// short road.
#[test]
fn an_unsolved_state_does_not_follow_the_determinisation_into_a_trap() {
    use tsc::plan::{Algorithm, Budget, Planner};
    let task = triangle(2);
    let (_, start) = &task.init[0];
    let name = |a: usize| task.actions[a].name.clone();
    let replan = PlannerConfig {
        algorithm: Algorithm::Replan,
        ..PlannerConfig::default()
    };
    let a = Planner::new(&task, &replan)
        .act(start, &Budget::unlimited())
        .expect("an action");
    assert_eq!(name(a), "(move-car l-1-1 l-1-2)");
    let a = Planner::new(&task, &PlannerConfig::default())
        .act(start, &Budget::unlimited())
        .expect("an action");
    assert_eq!(name(a), "(move-car l-1-1 l-1-2)", "the default replans");
    let avoid = PlannerConfig {
        avoid_dead_ends: true,
        ..PlannerConfig::default()
    };
    let a = Planner::new(&task, &avoid)
        .act(start, &Budget::unlimited())
        .expect("an action");
    assert_eq!(name(a), "(move-car l-1-1 l-2-1)");
}
