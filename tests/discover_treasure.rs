//! Algorithm 1 and the paper's plan on the Treasure Game (`examples/treasure.tw`).

use std::collections::BTreeSet;
use std::path::Path;
use tsc::diag::{render_plain, SourceMap};
use tsc::discover::{self, DiscoverConfig, Opt, DEFAULT_STEP_CAP};
use tsc::execute;
use tsc::rng;
use tsc::sim::{Env, Simulator};

const PAPER_OPTIONS: &str = "(go_up, {}) (go_down, {}) (go_left, {}) (go_left, go_up) \
(go_left, go_down) (go_left, interact) (go_right, {}) (go_right, go_up) (go_right, go_down) \
(go_right, interact) (interact, {})";

fn root(rel: &str) -> String {
    format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"))
}

fn load(rel: &str) -> Simulator {
    match tsc::world::load_path(Path::new(&root(rel))) {
        Ok((world, _)) => Simulator::new(world),
        Err((map, diags)) => panic!("{rel} does not load:\n{}", render_plain(&map, &diags)),
    }
}

fn plan(sim: &Simulator) -> Vec<Opt> {
    let path = root("examples/plans/paper.options");
    let mut map = SourceMap::new();
    let f = map.add(path.clone(), std::fs::read_to_string(&path).unwrap());
    match execute::parse_option_list(&map, f, sim.primitives()) {
        Ok(l) => l.options,
        Err(d) => panic!("{}", render_plain(&map, &d)),
    }
}

fn labels(sim: &Simulator, opts: &[Opt]) -> String {
    opts.iter()
        .map(|o| o.label(sim.primitives()))
        .collect::<Vec<_>>()
        .join(" ")
}

#[test]
fn discovery_finds_the_papers_eleven_options() {
    let sim = load("examples/treasure.tw");
    let mut exact = 0;
    let mut report = String::new();
    for seed in 0..20 {
        let d = discover::discover(&sim, &DiscoverConfig::default(), &mut rng::seeded(seed));
        let got = labels(&sim, &d.opts());
        if got == PAPER_OPTIONS {
            exact += 1;
        } else {
            report.push_str(&format!("seed {seed}: {got}\n"));
        }
    }
    assert!(
        exact >= 19,
        "{exact} of 20 seeds found exactly the paper's options:\n{report}"
    );
}

#[test]
fn discovery_is_seeded() {
    let sim = load("examples/treasure.tw");
    let c = DiscoverConfig {
        episodes: 5,
        ..DiscoverConfig::default()
    };
    let a = discover::discover(&sim, &c, &mut rng::seeded(4));
    let b = discover::discover(&sim, &c, &mut rng::seeded(4));
    assert_eq!(a, b);
    let set: BTreeSet<Opt> = a.opts().into_iter().collect();
    assert_eq!(set.len(), a.options.len());
}

#[test]
fn the_papers_plan_succeeds_when_every_flip_does() {
    let sim = load("tests/fixtures/worlds/treasure-sure-flip.tw");
    let opts = plan(&sim);
    assert_eq!(opts.len(), 33);
    let r = execute::success_rate(&sim, &opts, 1000, 0, DEFAULT_STEP_CAP);
    assert!(r.rate() >= 0.99, "{r:?}");
    // one run in full: every option starts, the last ends at home with the gold
    let mut g = rng::seeded(1);
    let mut s = sim.reset(&mut g);
    let run = execute::run_open_loop(&sim, &opts, &mut s, &mut g, DEFAULT_STEP_CAP);
    assert!(run.goal && run.broke_at.is_none(), "{run:?}");
}

#[test]
fn the_papers_plan_succeeds_as_often_as_three_flips_do() {
    let sim = load("examples/treasure.tw");
    let opts = plan(&sim);
    let r = execute::success_rate(&sim, &opts, 1000, 0, DEFAULT_STEP_CAP);
    // 0.8³ = 0.512; the reference simulation gave 504 of 1000
    assert!((0.45..=0.58).contains(&r.rate()), "{r:?}");
}
