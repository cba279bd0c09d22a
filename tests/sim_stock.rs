//! `examples/treasure-stock.tw`: the stock map with a jump defined in the language.

use tsc::rng;
use tsc::sim::{Env, Simulator, State};

fn stock() -> Simulator {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/treasure-stock.tw");
    match tsc::world::load_path(std::path::Path::new(path)) {
        Ok((w, _)) => Simulator::new(w),
        Err((map, d)) => panic!("{}", tsc::diag::render_plain(&map, &d)),
    }
}

fn on_floor_11(sim: &Simulator, seed: u64, col: i32) -> State {
    let s = sim.reset(&mut rng::seeded(seed));
    sim.with_agent(&s, col * 48 + 24, 528)
}

#[test]
fn a_jump_rises_22_or_23_steps_of_4_px_then_falls_back() {
    let sim = stock();
    let jump = sim.primitive_index("jump").unwrap();
    let left = sim.primitive_index("go_left").unwrap();
    let mut heights = std::collections::BTreeSet::new();
    for seed in 0..40 {
        let mut rng = rng::seeded(seed);
        let mut s = on_floor_11(&sim, seed, 5);
        assert!(sim.is_available(&s, jump));
        sim.step(&mut s, jump, &mut rng);
        let mut top = s.y;
        for _ in 0..60 {
            // any move during the jump: here a wiggle that keeps the agent in column 5
            let p = if sim.is_available(&s, left) && s.x > 250 {
                left
            } else {
                sim.primitive_index("go_right").unwrap()
            };
            sim.step(&mut s, p, &mut rng);
            top = top.min(s.y);
        }
        heights.insert(528 - top);
        assert_eq!(s.y, 526, "back on the floor (the fall stops 2 px above it)");
    }
    assert_eq!(heights.into_iter().collect::<Vec<_>>(), vec![88, 92]);
}

/// The stock game's jump needs headroom and no ladder below, nothing else: pressed again while
/// rising it starts over (gym-treasure-game sets the jump's counter on every press), so the
/// agent rises on until something is overhead (here the floor of row 7, 144 px up).
#[test]
fn a_jump_pressed_again_in_mid_air_starts_over() {
    let sim = stock();
    let jump = sim.primitive_index("jump").unwrap();
    for seed in 0..20 {
        let mut rng = rng::seeded(seed);
        let mut s = on_floor_11(&sim, seed, 5);
        let mut top = s.y;
        for _ in 0..80 {
            if sim.is_available(&s, jump) {
                sim.step(&mut s, jump, &mut rng);
            } else {
                sim.step(&mut s, sim.primitive_index("go_right").unwrap(), &mut rng);
            }
            top = top.min(s.y);
        }
        assert_eq!(top, 384, "risen to the ceiling of row 8, seed {seed}");
    }
}

#[test]
fn with_the_jump_the_lower_half_is_not_a_dead_end() {
    let sim = stock();
    let mut returned = 0;
    for seed in 0..40 {
        let mut rng = rng::seeded(100 + seed);
        let mut s = on_floor_11(&sim, seed, 2);
        'ep: for _ in 0..600 {
            let av = sim.available(&s);
            assert_ne!(av, 0, "no primitive available in {s:?}");
            let n = av.count_ones() as u64;
            let mut m = av;
            for _ in 0..rng::below(&mut rng, n) {
                m &= m - 1;
            }
            let p = m.trailing_zeros() as usize;
            for _ in 0..1 + rng::below(&mut rng, 60) {
                sim.step(&mut s, p, &mut rng);
                if sim.agent_cell(&s).1 <= 4 {
                    returned += 1;
                    break 'ep;
                }
                if !sim.is_available(&s, p) {
                    break;
                }
            }
        }
    }
    assert!(
        returned > 0,
        "no random walk got from floor 11 back to row 4"
    );
}
