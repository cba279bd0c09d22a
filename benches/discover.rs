//! Discovery at the default budget and exploration (40 episodes × 1000 options) on the
//! Treasure Game. Run: `cargo bench --bench discover`. Prints milliseconds per run.

use std::time::Instant;
use tsc::discover::{self, DiscoverConfig};
use tsc::explore::{self, ExploreConfig};
use tsc::rng;
use tsc::sim::Simulator;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/treasure.tw");
    let (world, _) = tsc::world::load_path(std::path::Path::new(path))
        .unwrap_or_else(|_| panic!("`{path}` does not load"));
    let sim = Simulator::new(world);
    let config = DiscoverConfig::default();

    let mut times = Vec::new();
    let mut steps = 0;
    let mut options = 0;
    for seed in 0..20 {
        let t = Instant::now();
        let d = discover::discover(&sim, &config, &mut rng::seeded(seed));
        times.push(t.elapsed().as_secs_f64() * 1e3);
        steps += d.steps;
        options += d.options.len();
    }
    let m = median(times.clone());
    println!(
        "discover treasure.tw, default budget ({} episodes x {} steps): median {:.2} ms, min {:.2} ms over 20 seeds; {:.1} M primitive steps/s; {:.2} options on average",
        config.episodes,
        config.steps,
        m,
        times.iter().copied().fold(f64::INFINITY, f64::min),
        steps as f64 / times.iter().sum::<f64>() / 1e3,
        options as f64 / 20.0
    );

    let opts = discover::discover(&sim, &config, &mut rng::seeded(0)).opts();
    let config = ExploreConfig::default();
    let mut times = Vec::new();
    let mut transitions = 0;
    for seed in 0..5 {
        let t = Instant::now();
        let e = explore::explore(&sim, &opts, &config, &mut rng::seeded(seed));
        times.push(t.elapsed().as_secs_f64() * 1e3);
        transitions += e.transitions.len();
    }
    println!(
        "explore treasure.tw, {} episodes x {} options ({} options): median {:.1} ms over 5 seeds ({} transitions per run)",
        config.episodes,
        config.options_per_episode,
        opts.len(),
        median(times),
        transitions / 5
    );

    let e = explore::explore(&sim, &opts, &config, &mut rng::seeded(0));
    let dir = std::env::temp_dir().join(format!("tsc-bench-explore-{}", std::process::id()));
    let t = Instant::now();
    explore::write_dir(&e, &dir).expect("write");
    let w = t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let back = explore::read_dir(&dir).expect("read");
    let r = t.elapsed().as_secs_f64() * 1e3;
    assert_eq!(back.transitions.len(), e.transitions.len());
    let _ = std::fs::remove_dir_all(&dir);
    println!(
        "write_dir {w:.1} ms, read_dir {r:.1} ms ({} transitions)",
        e.transitions.len()
    );
}
