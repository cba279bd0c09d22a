//! `examples/oneway.tw`: the goal needs its one-way coupling. A breadth-first search over
//! option outcomes reaches the goal; with the coupling written two-way, the two doors are never
//! open together and the search runs out of states without the gold.

use std::collections::{HashSet, VecDeque};
use tsc::discover::{self, DiscoverConfig};
use tsc::rng;
use tsc::sim::{Env, Simulator, State};

const ONE_WAY: &str = "couple !h.up => !d1.closed";

fn world(text: &str) -> Simulator {
    match tsc::world::load_str("oneway.tw", text) {
        Ok((w, _)) => Simulator::new(w),
        Err((map, d)) => panic!("{}", tsc::diag::render_plain(&map, &d)),
    }
}

/// What the search saw: the goal, the gold in the bag, both doors open at once; and whether
/// it ran out of new states.
struct Seen {
    goal: bool,
    gold: bool,
    both_open: bool,
    exhausted: bool,
}

fn search(sim: &Simulator) -> Seen {
    let opts = discover::discover(sim, &DiscoverConfig::default(), &mut rng::seeded(0)).opts();
    let gold = sim.world().object_index("gold").unwrap();
    let d1 = sim.slot_index("d1.closed").unwrap();
    let d2 = sim.slot_index("d2.closed").unwrap();
    let angle: Vec<bool> = sim
        .world()
        .slot_names
        .iter()
        .map(|n| n.ends_with(".angle"))
        .collect();
    let key = |s: &State| {
        let slots: Vec<i64> = s
            .slots
            .iter()
            .zip(&angle)
            .filter(|(_, &a)| !a)
            .map(|(v, _)| (v * 1000.0).round() as i64)
            .collect();
        (s.x / 4, s.y / 4, slots)
    };
    let mut rng = rng::seeded(1);
    let mut seen = HashSet::new();
    let mut queue = VecDeque::new();
    let mut out = Seen {
        goal: false,
        gold: false,
        both_open: false,
        exhausted: false,
    };
    for _ in 0..4 {
        let s = sim.reset(&mut rng);
        if seen.insert(key(&s)) {
            queue.push_back(s);
        }
    }
    while let Some(s) = queue.pop_front() {
        for &o in &opts {
            if !discover::can_start(sim, o, &s) {
                continue;
            }
            for _ in 0..2 {
                let mut t = s.clone();
                discover::execute(sim, o, &mut t, &mut rng, 1000);
                out.goal |= sim.goal(&t);
                out.gold |= sim.object_location(&t, gold) == tsc::world::ir::loc::BAG;
                out.both_open |= t.slots[d1] == 0.0 && t.slots[d2] == 0.0;
                if seen.insert(key(&t)) {
                    queue.push_back(t);
                }
            }
        }
        if out.goal || seen.len() > 200_000 {
            return out;
        }
    }
    out.exhausted = true;
    out
}

fn source() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/oneway.tw")).unwrap()
}

#[test]
fn the_goal_is_reached_through_the_one_way_trigger() {
    let text = source();
    assert!(text.contains(ONE_WAY));
    let seen = search(&world(&text));
    assert!(seen.both_open && seen.gold && seen.goal);
}

#[test]
fn written_two_way_the_doors_are_never_open_together() {
    let text = source().replace(ONE_WAY, "couple h.up -> d1.closed");
    let seen = search(&world(&text));
    assert!(seen.exhausted, "the search ran out of new states");
    assert!(!seen.both_open && !seen.gold && !seen.goal);
}
