//! The Treasure Game in `examples/treasure.tw`: a scripted walk, the paper's 33-step option
//! plan, Algorithm 1's eleven options, and consistency of availability under random play.
//!
//! The option runner and the discovery loop here are small test-only versions, written to
//! check the physics; the real ones live in `src/discover`.

use std::collections::BTreeMap;
use tsc::rng::{self, Rng};
use tsc::sim::{Env, Simulator, State};

fn treasure() -> Simulator {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/treasure.tw");
    match tsc::world::load_path(std::path::Path::new(path)) {
        Ok((w, _)) => Simulator::new(w),
        Err((map, d)) => panic!("{}", tsc::diag::render_plain(&map, &d)),
    }
}

fn sure_flip() -> Simulator {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/treasure.tw");
    let text = std::fs::read_to_string(path).unwrap() + "\nset lever.flip = 1\n";
    match tsc::world::load_str("treasure-sure.tw", &text) {
        Ok((w, _)) => Simulator::new(w),
        Err((map, d)) => panic!("{}", tsc::diag::render_plain(&map, &d)),
    }
}

fn p(sim: &Simulator, name: &str) -> usize {
    sim.primitive_index(name).unwrap()
}

/// Runs option (p, t): repeat p while available; stop when t becomes newly available.
/// Returns the number of steps.
fn run_option(sim: &Simulator, s: &mut State, p: usize, t: Option<usize>, rng: &mut Rng) -> usize {
    let cap = 2000;
    let mut steps = 0;
    let mut t_was = t.is_some_and(|t| sim.available(s) & (1 << t) != 0);
    while steps < cap && sim.available(s) & (1 << p) != 0 {
        sim.step(s, p, rng);
        steps += 1;
        if sim.primitives()[p].once {
            break;
        }
        let av = sim.available(s);
        if let Some(t) = t {
            let now = av & (1 << t) != 0;
            if now && !t_was {
                break;
            }
            t_was = now;
        }
    }
    steps
}

const PLAN: &str =
    "(go_down,{}) (go_left,interact) i (go_right,{}) (go_down,{}) (go_right,interact) i
(go_left,interact) i (go_right,go_down) (go_down,{}) (go_left,go_down) (go_down,{})
(go_left,interact) i (go_right,{}) (go_up,{}) (go_right,interact) i (go_left,go_down)
(go_down,{}) (go_left,{}) (go_right,go_up) (go_up,{}) (go_right,{}) (go_left,go_up) (go_up,{})
(go_right,interact) i (go_left,go_up) (go_up,{}) (go_left,go_up) (go_up,{})";

fn plan(sim: &Simulator) -> Vec<(usize, Option<usize>)> {
    let mut out = vec![];
    for tok in PLAN.split_whitespace() {
        if tok == "i" {
            out.push((p(sim, "interact"), None));
            continue;
        }
        let inner = tok.trim_start_matches('(').trim_end_matches(')');
        let (a, b) = inner.split_once(',').unwrap();
        let t = if b == "{}" { None } else { Some(p(sim, b)) };
        out.push((p(sim, a), t));
    }
    assert_eq!(out.len(), 33);
    out
}

/// Runs the plan open-loop; true when the goal holds at the end.
fn run_plan(sim: &Simulator, seed: u64) -> bool {
    let mut rng = rng::seeded(seed);
    let mut s = sim.reset(&mut rng);
    for (p, t) in plan(sim) {
        if sim.available(&s) & (1 << p) == 0 {
            return false;
        }
        run_option(sim, &mut s, p, t, &mut rng);
    }
    sim.goal(&s)
}

#[test]
fn paper_plan_always_succeeds_when_flips_are_sure() {
    let sim = sure_flip();
    let ok = (0..300).filter(|&seed| run_plan(&sim, seed)).count();
    assert_eq!(ok, 300);
}

#[test]
fn paper_plan_succeeds_about_as_often_as_three_flips() {
    let sim = treasure();
    let n = 1000;
    let ok = (0..n).filter(|&seed| run_plan(&sim, seed)).count();
    let rate = ok as f64 / n as f64;
    eprintln!("paper plan: {ok} of {n}");
    assert!((0.45..=0.58).contains(&rate), "success rate {rate}");
}

/// Algorithm 1 (test version): a new primitive is one unavailable before the step and available
/// after, other than p and its reverse. When p stops being available the option is (p, {}),
/// even if something new appeared in the same step.
fn discover(sim: &Simulator, seed: u64, episodes: usize, steps: usize) -> BTreeMap<String, usize> {
    let mut rng = rng::seeded(seed);
    let prims = sim.primitives();
    let mut found = BTreeMap::new();
    for _ in 0..episodes {
        let mut s = sim.reset(&mut rng);
        let mut used = 0;
        while used < steps {
            let av = sim.available(&s);
            if av == 0 {
                panic!("no primitive available in {s:?}");
            }
            let choices: Vec<usize> = (0..prims.len()).filter(|i| av & (1 << i) != 0).collect();
            let p = choices[rng::below(&mut rng, choices.len() as u64) as usize];
            let start = s.clone();
            let mut before = av;
            let mut newp = None;
            let mut n = 0;
            loop {
                sim.step(&mut s, p, &mut rng);
                n += 1;
                used += 1;
                let after = sim.available(&s);
                if prims[p].once || after & (1 << p) == 0 {
                    newp = None;
                    break;
                }
                let mut ignore = 1u64 << p;
                if let Some(r) = prims[p].reverse {
                    ignore |= 1 << r;
                }
                let new = after & !before & !ignore;
                if new != 0 {
                    newp = Some(new.trailing_zeros() as usize);
                    break;
                }
                before = after;
                if n >= 1000 || used >= steps {
                    break;
                }
            }
            if s != start {
                let label = format!(
                    "({}, {})",
                    prims[p].name,
                    newp.map_or("{}".to_string(), |t| prims[t].name.clone())
                );
                *found.entry(label).or_insert(0) += 1;
            }
        }
    }
    found
}

const PAPER_OPTIONS: [&str; 11] = [
    "(go_down, {})",
    "(go_left, go_down)",
    "(go_left, go_up)",
    "(go_left, interact)",
    "(go_left, {})",
    "(go_right, go_down)",
    "(go_right, go_up)",
    "(go_right, interact)",
    "(go_right, {})",
    "(go_up, {})",
    "(interact, {})",
];

#[test]
fn algorithm_1_finds_the_papers_eleven_options() {
    let sim = treasure();
    for seed in 0..5 {
        let found = discover(&sim, seed, 40, 4000);
        let names: Vec<&str> = found.keys().map(String::as_str).collect();
        assert_eq!(names, PAPER_OPTIONS, "seed {seed}: {found:?}");
    }
}

#[test]
fn random_play_never_leaves_the_agent_without_a_primitive() {
    let sim = treasure();
    let mut rng = rng::seeded(11);
    let mut visited_rows = std::collections::BTreeSet::new();
    for _ in 0..200 {
        let mut s = sim.reset(&mut rng);
        // bursts: a random available primitive, repeated a random number of times while it
        // stays available, so that the walk gets beyond the first corridor
        for _ in 0..300 {
            let av = sim.available(&s);
            assert_ne!(av, 0, "no primitive available in {s:?}");
            let choices: Vec<usize> = (0..5).filter(|i| av & (1 << i) != 0).collect();
            let p = choices[rng::below(&mut rng, choices.len() as u64) as usize];
            let burst = 1 + rng::below(&mut rng, 150);
            for _ in 0..burst {
                sim.step(&mut s, p, &mut rng);
                visited_rows.insert(sim.agent_cell(&s).1);
                let av = sim.available(&s);
                assert_ne!(av, 0, "no primitive available in {s:?}");
                if av & (1 << p) == 0 {
                    break;
                }
            }
        }
    }
    // the walk got around: every floor (rows 1, 4, 6, 8, 11) was reached
    for r in [0, 1, 4, 6, 8, 11] {
        assert!(
            visited_rows.contains(&r),
            "row {r} never reached: {visited_rows:?}"
        );
    }
}

#[test]
fn same_seed_gives_the_same_trajectory() {
    let sim = treasure();
    let walk = |seed| {
        let mut rng = rng::seeded(seed);
        let mut s = sim.reset(&mut rng);
        let mut obs = vec![];
        let mut all = vec![];
        for _ in 0..3000 {
            let av = sim.available(&s);
            let choices: Vec<usize> = (0..5).filter(|i| av & (1 << i) != 0).collect();
            let p = choices[rng::below(&mut rng, choices.len() as u64) as usize];
            sim.step(&mut s, p, &mut rng);
            sim.observe(&s, &mut obs);
            all.extend(obs.iter().map(|v| v.to_bits()));
        }
        all
    };
    assert_eq!(walk(5), walk(5));
    assert_ne!(walk(5), walk(6));
}
