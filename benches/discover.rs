//! Discovery at the default budget and exploration (40 episodes × 1000 options) on the
//! Treasure Game, and the experience files' write and read. Run: `cargo bench --bench discover`.
//! Prints wall milliseconds and, on Linux, on-CPU milliseconds (a loaded machine shows as a
//! gap between the two, a slow program does not).

use std::time::Instant;
use tsc::discover::{self, DiscoverConfig};
use tsc::explore::{self, ExploreConfig};
use tsc::rng;
use tsc::sim::Simulator;

/// Nanoseconds this thread has run on a CPU: the first field of its schedstat.
fn on_cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// Wall and on-CPU milliseconds of `f`.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, Option<f64>) {
    let c0 = on_cpu_ns();
    let t = Instant::now();
    let out = f();
    let wall = t.elapsed().as_secs_f64() * 1e3;
    let cpu = c0.zip(on_cpu_ns()).map(|(a, b)| (b - a) as f64 / 1e6);
    (out, wall, cpu)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn cpu_text(v: &[Option<f64>]) -> String {
    if v.iter().all(Option::is_some) && !v.is_empty() {
        format!(
            ", on-CPU median {:.1} ms",
            median(v.iter().flatten().copied().collect())
        )
    } else {
        String::new()
    }
}

fn main() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/treasure.tw");
    let (world, _) = tsc::world::load_path(std::path::Path::new(path))
        .unwrap_or_else(|_| panic!("`{path}` does not load"));
    let sim = Simulator::new(world);
    let config = DiscoverConfig::default();

    let (mut walls, mut cpus) = (Vec::new(), Vec::new());
    let mut steps = 0;
    let mut options = 0;
    for seed in 0..20 {
        let (d, wall, cpu) = timed(|| discover::discover(&sim, &config, &mut rng::seeded(seed)));
        walls.push(wall);
        cpus.push(cpu);
        steps += d.steps;
        options += d.options.len();
    }
    let cpu_total: Option<f64> = cpus.iter().copied().sum();
    println!(
        "discover treasure.tw, default budget ({} episodes x {} steps), 20 seeds: wall median {:.1} ms{}; {:.2} M primitive steps per on-CPU second; {:.2} options on average",
        config.episodes,
        config.steps,
        median(walls),
        cpu_text(&cpus),
        cpu_total.map_or(0.0, |c| steps as f64 / c / 1e3),
        options as f64 / 20.0
    );

    let opts = discover::discover(&sim, &config, &mut rng::seeded(0)).opts();
    let config = ExploreConfig::default();
    let (mut walls, mut cpus) = (Vec::new(), Vec::new());
    let mut prim_steps = 0.0;
    for seed in 0..5 {
        let (e, wall, cpu) =
            timed(|| explore::explore(&sim, &opts, &config, &mut rng::seeded(seed)));
        walls.push(wall);
        cpus.push(cpu);
        prim_steps += e.transitions.iter().map(|t| -t.reward).sum::<f64>();
    }
    println!(
        "explore treasure.tw, {} episodes x {} options ({} options), 5 seeds: wall median {:.1} ms{}; {:.2} M primitive steps per run",
        config.episodes,
        config.options_per_episode,
        opts.len(),
        median(walls),
        cpu_text(&cpus),
        prim_steps / 5.0 / 1e6
    );

    let e = explore::explore(&sim, &opts, &config, &mut rng::seeded(0));
    let dir = std::env::temp_dir().join(format!("tsc-bench-explore-{}", std::process::id()));

    // what `tsc explore WORLD -o DIR` does once the world is loaded: discovery, exploration
    // with a fresh stream of the same seed, the files
    let (mut walls, mut cpus) = (Vec::new(), Vec::new());
    for seed in 0..5 {
        let ((), wall, cpu) = timed(|| {
            let d = discover::discover(&sim, &DiscoverConfig::default(), &mut rng::seeded(seed));
            let e = explore::explore(&sim, &d.opts(), &config, &mut rng::seeded(seed));
            explore::write_dir(&e, &dir).expect("write");
        });
        walls.push(wall);
        cpus.push(cpu);
    }
    println!(
        "discover + explore + write_dir (the work of `tsc explore`), 5 seeds: wall median {:.1} ms{}",
        median(walls),
        cpu_text(&cpus)
    );

    let (w, ww, wc) = timed(|| explore::write_dir(&e, &dir));
    w.expect("write");
    let (back, rw, rc) = timed(|| explore::read_dir(&dir));
    assert_eq!(back.expect("read").transitions.len(), e.transitions.len());
    let _ = std::fs::remove_dir_all(&dir);
    println!(
        "write_dir {ww:.1} ms{}, read_dir {rw:.1} ms{} ({} transitions)",
        cpu_text(&[wc]),
        cpu_text(&[rc]),
        e.transitions.len()
    );
}
