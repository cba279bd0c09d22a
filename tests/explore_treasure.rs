//! Experience on the Treasure Game (`examples/treasure.tw`): what the masks say.

use std::path::Path;
use tsc::discover::{self, DiscoverConfig};
use tsc::explore::{self, ExploreConfig};
use tsc::rng;
use tsc::sim::{Env, Simulator};

#[test]
fn masks_follow_what_the_options_do() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/treasure.tw");
    let (world, _) = tsc::world::load_path(&path).unwrap_or_else(|_| panic!("treasure.tw"));
    let sim = Simulator::new(world);
    let opts = discover::discover(&sim, &DiscoverConfig::default(), &mut rng::seeded(0)).opts();
    assert_eq!(opts.len(), 11);
    let config = ExploreConfig {
        episodes: 10,
        options_per_episode: 500,
        ..ExploreConfig::default()
    };
    let e = explore::explore(&sim, &opts, &config, &mut rng::seeded(1));
    let var = |n: &str| e.variables.iter().position(|v| v == n).unwrap();
    let (px, py) = (var("playerx"), var("playery"));
    let prims = sim.primitives();
    let mut interact_changes = 0;
    for t in &e.transitions {
        let o = opts[t.option];
        let name = &prims[o.primitive].name;
        let moved = t.mask[px] || t.mask[py];
        let others = t
            .mask
            .iter()
            .enumerate()
            .any(|(i, &m)| m && i != px && i != py);
        if name == "interact" {
            assert!(!moved, "{t:?}");
            interact_changes += usize::from(others);
        } else {
            assert!(
                !others,
                "{} changed more than the agent's place: {t:?}",
                o.label(prims)
            );
        }
        // a walk or a climb moves along its axis (a fall may add the other)
        if name == "go_left" || name == "go_right" {
            assert!(t.mask[px], "{t:?}");
        }
    }
    assert!(interact_changes > 0);
    // the goal flag is the world's goal on the observed state
    for t in &e.transitions {
        if let Some(g) = sim.goal_of_observation(&t.next_state) {
            assert_eq!(g, t.goal);
        }
    }
}
