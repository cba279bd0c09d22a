//! Measurements on the stock map (`examples/treasure-stock.tw`): how far the gold is from the
//! start in option executions, by a breadth-first search over option outcomes and by random
//! walks over options (what exploration does), and what exploration gathers at a budget.
//! Ignored: they print figures, they assert only what the search proves.
//! `cargo test --release --test explore_stock -- --ignored --nocapture --test-threads 1`
//! (`TSC_STOCK_WORLD=FILE`: another world with the same objects; `TSC_WALK_BUDGET`,
//! `TSC_EPISODES`, `TSC_OPTIONS_PER_EPISODE`, `TSC_SEGMENT`, `TSC_BINS`: other budgets).

use std::collections::{HashMap, VecDeque};
use tsc::discover::{self, DiscoverConfig, Opt};
use tsc::rng;
use tsc::sim::{Env, Simulator, State};
use tsc::world::ir::loc;

fn load(name: &str) -> Simulator {
    // TSC_STOCK_WORLD: another world with the same objects (an experiment on its rules)
    let name = std::env::var("TSC_STOCK_WORLD").unwrap_or(name.to_string());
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
                        // from each state of the path with the bolt open and no gold yet: how
                        // often a random walk over options picks up the gold within 200 options
                        let mut chain = vec![];
                        let mut i = nodes.len() - 1;
                        while i != usize::MAX {
                            chain.push(i);
                            i = nodes[i].2;
                        }
                        chain.reverse();
                        for &i in &chain {
                            let st = &nodes[i].0;
                            if marks.level(&sim, st) != 2 {
                                continue;
                            }
                            let (walks, mut hit) = (400, 0);
                            let mut r = rng::seeded(99);
                            for _ in 0..walks {
                                let mut t = st.clone();
                                for _ in 0..200 {
                                    let can: Vec<Opt> = opts
                                        .iter()
                                        .copied()
                                        .filter(|&o| discover::can_start(&sim, o, &t))
                                        .collect();
                                    let o = can[rng::below(&mut r, can.len() as u64) as usize];
                                    discover::execute(&sim, o, &mut t, &mut r, 1000);
                                    if marks.level(&sim, &t) >= 3 {
                                        hit += 1;
                                        break;
                                    }
                                }
                            }
                            let (c, rw) = sim.agent_cell(st);
                            println!(
                                "  from ({c},{rw}) x={} y={} (after option {}): gold within 200 options in {hit} of {walks} walks",
                                st.x, st.y, nodes[i].1
                            );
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
    let budget: usize = std::env::var("TSC_WALK_BUDGET").map_or(200_000, |v| v.parse().unwrap());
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

/// Exploration at the default budget (40 episodes × 1000 options), plain and novelty-seeking:
/// how many transitions end with the gold in the bag and at the goal, seeds 0–4; then
/// novelty-seeking exploration in batches of that budget until a batch after the first goal
/// (`TSC_NOVELTY_BATCHES`, default 10). With `TSC_EXPERIENCE_DIR`, each batched novelty run is
/// written there (`DIR/seedS`) for `tsc compile --from-experience`.
#[test]
#[ignore]
fn stock_exploration_plain_and_novelty() {
    use tsc::explore::{self, ExploreConfig, NoveltyConfig};
    let sim = load("examples/treasure-stock.tw");
    let marks = Marks::new(&sim);
    let world = std::env::var("TSC_STOCK_WORLD").unwrap_or("examples/treasure-stock.tw".into());
    for seed in 0..5u64 {
        let opts =
            discover::discover(&sim, &DiscoverConfig::default(), &mut rng::seeded(seed)).opts();
        let env_or = |k: &str, d: usize| std::env::var(k).map_or(d, |v| v.parse().unwrap());
        let config = ExploreConfig {
            episodes: env_or("TSC_EPISODES", 40),
            options_per_episode: env_or("TSC_OPTIONS_PER_EPISODE", 1000),
            ..ExploreConfig::default()
        };
        let novelty = NoveltyConfig {
            segment: env_or("TSC_SEGMENT", NoveltyConfig::default().segment),
            bins: env_or("TSC_BINS", NoveltyConfig::default().bins as usize) as f64,
        };
        let plain = explore::explore(&sim, &opts, &config, &mut rng::seeded(seed));
        let novel =
            explore::explore_novelty(&sim, &opts, &config, &novelty, &mut rng::seeded(seed));
        let var =
            |e: &explore::Experience, n: &str| e.variables.iter().position(|v| v == n).unwrap();
        for (name, e) in [("plain", &plain), ("novelty", &novel)] {
            let (gx, gy) = (var(e, "gold_x"), var(e, "gold_y"));
            let home = (sim.world().objects[marks.gold].home.0 as f64) / 14.0;
            let gold = e
                .transitions
                .iter()
                .filter(|t| t.next_state[gx] != home && t.next_state[gy] > 0.9)
                .count();
            let goal = e.transitions.iter().filter(|t| t.goal).count();
            let (ky, bl) = (var(e, "key_y"), var(e, "bolt_locked"));
            let key = e
                .transitions
                .iter()
                .filter(|t| t.next_state[ky] > 0.9 || t.next_state[ky] < 0.0)
                .count();
            let bolt = e
                .transitions
                .iter()
                .filter(|t| t.next_state[bl] == 0.0)
                .count();
            print!("key held or used after {key}, bolt open after {bolt}; ");
            let eps: std::collections::BTreeSet<u32> = e
                .transitions
                .iter()
                .filter(|t| t.next_state[gy] > 0.9)
                .map(|t| t.episode)
                .collect();
            println!(
                "seed {seed} {name:8}: {} transitions, gold in the bag after {gold}, goal after {goal}, episodes with the gold {}",
                e.transitions.len(),
                eps.len()
            );
            let first = e.transitions.iter().position(|t| t.next_state[gy] > 0.9);
            println!(
                "    first gold at transition {first:?} (episode {:?})",
                first.map(|i| e.transitions[i].episode)
            );
        }
        // Novelty in batches of the same budget, one archive, until a batch after the first
        // goal (at most TSC_NOVELTY_BATCHES, default 10): when the goal first comes.
        let batches = env_or("TSC_NOVELTY_BATCHES", 10);
        let long = explore::explore_novelty_until_goal(
            &sim,
            &opts,
            &config,
            &novelty,
            batches,
            &mut rng::seeded(seed),
        );
        let first_goal = long.transitions.iter().position(|t| t.goal);
        println!(
            "    novelty in up to {batches} batches: {} transitions, first goal at transition {first_goal:?} (episode {:?}), {} goal transitions",
            long.transitions.len(),
            first_goal.map(|i| long.transitions[i].episode),
            long.transitions.iter().filter(|t| t.goal).count()
        );
        if let Ok(dir) = std::env::var("TSC_EXPERIENCE_DIR") {
            let mut novel = long;
            novel.world = world.clone();
            novel.seed = seed;
            explore::write_dir(
                &novel,
                &std::path::Path::new(&dir).join(format!("seed{seed}")),
            )
            .unwrap();
        }
    }
}
