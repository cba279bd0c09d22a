//! Measurements on the stock map (`examples/treasure-stock.tw`): how far the gold is from the
//! start in option executions, by a breadth-first search over option outcomes and by random
//! walks over options (what exploration does). Ignored: they print figures, they assert only
//! what the search proves. `cargo test --release --test explore_stock -- --ignored --nocapture`

use std::collections::{HashMap, VecDeque};
use tsc::discover::{self, DiscoverConfig, Opt};
use tsc::rng;
use tsc::sim::{Env, Simulator, State};
use tsc::world::ir::loc;

fn load(name: &str) -> Simulator {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
    match tsc::world::load_path(&path) {
        Ok((w, _)) => Simulator::new(w),
        Err((map, d)) => panic!("{}", tsc::diag::render_plain(&map, &d)),
    }
}

/// Milestones on the way to the goal, as predicates on the full state.
struct Marks {
    key: usize,
    gold: usize,
    bolt: usize,
}

impl Marks {
    fn new(sim: &Simulator) -> Self {
        Marks {
            key: sim.world().object_index("key").unwrap(),
            gold: sim.world().object_index("gold").unwrap(),
            bolt: sim.slot_index("bolt.locked").unwrap(),
        }
    }
    /// 0 nothing, 1 key in the bag (or used), 2 bolt open, 3 gold in the bag, 4 goal.
    fn level(&self, sim: &Simulator, s: &State) -> usize {
        if sim.goal(s) {
            4
        } else if sim.object_location(s, self.gold) == loc::BAG {
            3
        } else if s.slots[self.bolt] == 0.0 {
            2
        } else if sim.object_location(s, self.key) != loc::MAP {
            1
        } else {
            0
        }
    }
}

const NAMES: [&str; 5] = ["start", "key", "bolt open", "gold", "goal"];

/// A state up to the noise: the agent's place in `q`-pixel squares, every slot except the
/// levers' angles (redrawn on every pull).
fn key_of(s: &State, angle: &[bool], q: i32) -> (i32, i32, Vec<i64>) {
    let slots = s
        .slots
        .iter()
        .zip(angle)
        .filter(|(_, &a)| !a)
        .map(|(v, _)| (v * 1000.0).round() as i64)
        .collect();
    (s.x.div_euclid(q), s.y.div_euclid(q), slots)
}

fn options(sim: &Simulator) -> Vec<Opt> {
    discover::discover(sim, &DiscoverConfig::default(), &mut rng::seeded(0)).opts()
}

#[test]
#[ignore]
fn stock_bfs_over_option_outcomes() {
    let sim = load("examples/treasure-stock.tw");
    let opts = options(&sim);
    let marks = Marks::new(&sim);
    let angle: Vec<bool> = sim
        .world()
        .slot_names
        .iter()
        .map(|n| n.ends_with(".angle"))
        .collect();
    let mut rng = rng::seeded(7);
    let samples = 3;
    let mut seen: HashMap<(i32, i32, Vec<i64>), ()> = HashMap::new();
    // every state reached: (state, depth, parent, option that led here)
    let mut nodes: Vec<(State, usize, usize, Option<Opt>)> = vec![];
    let mut queue = VecDeque::new();
    for _ in 0..8 {
        let s = sim.reset(&mut rng);
        if seen.insert(key_of(&s, &angle, 4), ()).is_none() {
            nodes.push((s, 0, usize::MAX, None));
            queue.push_back(nodes.len() - 1);
        }
    }
    let mut first = [None; 5];
    first[0] = Some(0);
    let mut expanded = 0u64;
    let prims = sim.primitives().to_vec();
    let path = |nodes: &Vec<(State, usize, usize, Option<Opt>)>, mut i: usize| {
        let mut out = vec![];
        while i != usize::MAX {
            let (s, _, p, o) = &nodes[i];
            let (c, r) = sim.agent_cell(s);
            out.push(format!(
                "{} -> ({c},{r}) x={} y={}",
                o.map_or("start".to_string(), |o| o.label(&prims)),
                s.x,
                s.y
            ));
            i = *p;
        }
        out.reverse();
        out
    };
    while let Some(ni) = queue.pop_front() {
        let (s, d) = (nodes[ni].0.clone(), nodes[ni].1);
        expanded += 1;
        for &o in &opts {
            if !discover::can_start(&sim, o, &s) {
                continue;
            }
            for _ in 0..samples {
                let mut t = s.clone();
                discover::execute(&sim, o, &mut t, &mut rng, 1000);
                let l = marks.level(&sim, &t);
                for m in 1..=l {
                    if first[m].is_none() {
                        first[m] = Some(d + 1);
                        println!(
                            "{} first after {} options ({} states expanded)",
                            NAMES[m],
                            d + 1,
                            expanded
                        );
                    }
                }
                if seen.insert(key_of(&t, &angle, 4), ()).is_none() {
                    nodes.push((t, d + 1, ni, Some(o)));
                    queue.push_back(nodes.len() - 1);
                    if l == 4 && first[4] == Some(d + 1) {
                        for line in path(&nodes, nodes.len() - 1) {
                            println!("  {line}");
                        }
                    }
                }
            }
        }
        if first[4].is_some() || seen.len() > 3_000_000 {
            break;
        }
    }
    println!(
        "{} states seen, {} expanded; firsts {:?}",
        seen.len(),
        expanded,
        first
    );
    assert!(
        first[3].is_some(),
        "the gold is not reachable by the options"
    );
}

/// Random walks over options, as `tsc explore` runs them, but long: when each milestone is
/// first reached, in option executions from the start.
#[test]
#[ignore]
fn stock_random_walk_milestones() {
    let sim = load("examples/treasure-stock.tw");
    let opts = options(&sim);
    let marks = Marks::new(&sim);
    let walks = 40;
    let budget = 200_000usize;
    let mut at: Vec<Vec<usize>> = vec![vec![]; 5];
    for w in 0..walks {
        let mut rng = rng::seeded(1000 + w);
        let mut s = sim.reset(&mut rng);
        let mut reached = 0;
        for i in 0..budget {
            let can: Vec<Opt> = opts
                .iter()
                .copied()
                .filter(|&o| discover::can_start(&sim, o, &s))
                .collect();
            let o = can[rng::below(&mut rng, can.len() as u64) as usize];
            discover::execute(&sim, o, &mut s, &mut rng, 1000);
            let l = marks.level(&sim, &s);
            while reached < l {
                reached += 1;
                at[reached].push(i + 1);
            }
            if reached == 4 {
                break;
            }
        }
    }
    for m in 1..5 {
        let mut v = at[m].clone();
        v.sort();
        let med = v.get(v.len() / 2).copied();
        println!(
            "{}: reached in {} of {} walks of {} options; median first at {:?}; all {:?}",
            NAMES[m],
            v.len(),
            walks,
            budget,
            med,
            v
        );
    }
}
