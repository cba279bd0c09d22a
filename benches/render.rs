//! Benchmarks of the pictures (`cargo bench --bench render`): on `examples/treasure.tw`, seed
//! 0, after its compile: the map as SVG and as PNG, the pool of states the symbols are drawn
//! with and its grounding, every symbol's picture, and the report page.

use std::time::Instant;
use tsc::sim::env::Env;

fn main() {
    let root = env!("CARGO_MANIFEST_DIR");
    let (w, _) = tsc::world::load_path(std::path::Path::new(&format!(
        "{root}/examples/treasure.tw"
    )))
    .unwrap();
    let sim = tsc::sim::Simulator::new(w);
    let names = tsc::abstraction::naming::WorldNames::new(sim.world());
    let config = tsc::abstraction::pipeline::CompileConfig::default();
    let t = Instant::now();
    let c = tsc::abstraction::pipeline::compile(
        &sim,
        "treasure.tw",
        &names,
        &config,
        0,
        None,
        &|_, _, _| {},
    )
    .unwrap();
    let compile = t.elapsed().as_secs_f64();
    let s = sim.reset(&mut tsc::rng::seeded(0));
    let layers = tsc::render::Layers {
        title: Some("treasure".into()),
        starts: tsc::render::starts(&sim, 0, 200),
        overlay: String::new(),
    };
    let t = Instant::now();
    let svg = tsc::render::map_svg(&sim, &s, &layers);
    let map_svg = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let png = tsc::render::png(&svg).unwrap();
    let map_png = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let pool = tsc::render::pool(
        &sim,
        &c.options,
        0,
        tsc::render::POOL_EPISODES,
        tsc::render::POOL_OPTIONS,
    );
    let pool_s = t.elapsed().as_secs_f64();
    let states = pool.states.len();
    let t = Instant::now();
    let g = tsc::render::ground(&sim, &c, pool);
    let ground_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let mut bytes = 0;
    for sym in 0..c.model.symbols.symbols.len() {
        bytes += tsc::render::symbol_svg(&sim, &c, &g, sym).len();
    }
    let symbols_s = t.elapsed().as_secs_f64();
    let facts = tsc::report::Facts {
        world: "examples/treasure.tw",
        command: "bench",
        seed: 0,
        plan: &[],
        goal_probability: 1.0,
        rollouts: (0, 0),
        rollout: &[],
        start: &s,
        timings: &[],
        discovery: (&[], 1),
        rounds: &[],
    };
    let t = Instant::now();
    let page = tsc::report::html(&sim, &c, &g, &facts);
    let page_s = t.elapsed().as_secs_f64();
    println!(
        "render: examples/treasure.tw, seed 0 (compile {compile:.2} s, {} symbols, {} operators)",
        c.model.symbols.symbols.len(),
        c.model.operators.len()
    );
    println!(
        "  map: SVG {:.1} ms ({} bytes), PNG {:.1} ms ({} bytes)",
        map_svg * 1e3,
        svg.len(),
        map_png * 1e3,
        png.len()
    );
    println!("  symbols: pool of {states} states {pool_s:.2} s, grounding {ground_s:.2} s, pictures {symbols_s:.2} s ({bytes} bytes)");
    println!(
        "  report page {page_s:.2} s ({} bytes); beyond the compile in all {:.2} s",
        page.len(),
        map_svg + pool_s + ground_s + page_s
    );
}
