//! Primitive steps per second on `examples/treasure.tw` (one core).
//!
//! `cargo bench --bench sim` prints three figures: a random walk (each step: `available`, a
//! uniform choice among the available primitives, `step`), the same walk through
//! `step_and_available` (what discovery and exploration call), and `step` alone.

use std::hint::black_box;
use std::time::Instant;

/// Nanoseconds this thread has spent on a CPU (Linux), to tell a loaded machine from a slow
/// program: the figures are given per wall second and per on-CPU second.
fn cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn report(what: &str, n: u64, t: Instant, c0: Option<u64>) {
    let dt = t.elapsed().as_secs_f64();
    let cpu = c0.and_then(|c0| cpu_ns().map(|c1| (c1 - c0) as f64 / 1e9));
    print!(
        "{what}: {n} steps in {dt:.3} s = {:.2} M steps/s",
        n as f64 / dt / 1e6
    );
    if let Some(c) = cpu {
        print!(
            " ({:.2} M steps per on-CPU second; on a CPU {:.0}% of the time)",
            n as f64 / c / 1e6,
            100.0 * c / dt
        );
    }
    println!();
}
use tsc::rng;
use tsc::sim::{Env, Simulator};

fn main() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/treasure.tw");
    let (w, _) = tsc::world::load_path(std::path::Path::new(path)).expect("treasure.tw loads");
    let sim = Simulator::new(w);
    let n: u64 = std::env::var("TSC_BENCH_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000_000);

    // random walk: available + choice + step, restarting every 10 000 steps
    let mut rng = rng::seeded(1);
    let mut s = sim.reset(&mut rng);
    let c0 = cpu_ns();
    let t = Instant::now();
    for i in 0..n {
        if i % 10_000 == 0 {
            s = sim.reset(&mut rng);
        }
        let av = sim.available(&s);
        let k = rng::below(&mut rng, av.count_ones() as u64) as u32;
        let mut m = av;
        for _ in 0..k {
            m &= m - 1;
        }
        sim.step(&mut s, m.trailing_zeros() as usize, &mut rng);
    }
    black_box(&s);
    report("random walk (available + step)", n, t, c0);

    // the same walk, one call a step: the step, then what is available after it
    let mut rng = rng::seeded(1);
    let mut s = sim.reset(&mut rng);
    let mut av = sim.available(&s);
    let c0 = cpu_ns();
    let t = Instant::now();
    for i in 0..n {
        if i % 10_000 == 0 {
            s = sim.reset(&mut rng);
            av = sim.available(&s);
        }
        let k = rng::below(&mut rng, av.count_ones() as u64) as u32;
        let mut m = av;
        for _ in 0..k {
            m &= m - 1;
        }
        av = sim.step_and_available(&mut s, m.trailing_zeros() as usize, &mut rng);
    }
    black_box(&s);
    report("random walk (step_and_available)", n, t, c0);

    // step alone: go_left / go_right in the corridor of floor 1, turning at the walls
    let mut rng = rng::seeded(2);
    let mut s = sim.reset(&mut rng);
    let down = sim.primitive_index("go_down").unwrap();
    while sim.is_available(&s, down) {
        sim.step(&mut s, down, &mut rng);
    }
    let left = sim.primitive_index("go_left").unwrap();
    let right = sim.primitive_index("go_right").unwrap();
    let c0 = cpu_ns();
    let t = Instant::now();
    let mut p = left;
    for i in 0..n {
        if i % 64 == 0 {
            p = if s.x < 200 { right } else { left };
        }
        sim.step(&mut s, p, &mut rng);
    }
    black_box(&s);
    report("step alone", n, t, c0);
}
