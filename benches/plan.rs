//! Planner timings: `cargo bench --bench plan`. For a few problems of each IPPC-2006 domain
//! and the learned Treasure Game domain: the median wall time of `solve` (LRTDP and iLAO*
//! with h_ff; 5 runs), the states it touched and the goal probability; then the heuristics'
//! evaluation rate on the largest blocksworld problem, and the finite-horizon optimum's time
//! (`plan::horizon::solve`, 200 turns) on a few problems. Needs the corpus (`../shared/ppddl`
//! or `TSC_PPDDL_CORPUS`); without it, it says so and stops.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use tsc::plan::{heuristic::Relaxed, model::Model, Algorithm, HeuristicKind, PlannerConfig};
use tsc::ppddl::task::Task;

fn load(files: &[PathBuf]) -> Option<Task> {
    let mut map = tsc::diag::SourceMap::new();
    let ids: Vec<_> = files
        .iter()
        .map(|f| {
            map.add(
                f.display().to_string(),
                std::fs::read_to_string(f).unwrap_or_default(),
            )
        })
        .collect();
    tsc::ppddl::load_task(&map, &ids).ok()
}

fn problem(ippc: &Path, d: &str, p: &str) -> Vec<PathBuf> {
    let f = ippc.join(d).join(p);
    let text = std::fs::read_to_string(&f).unwrap_or_default();
    if text.contains("(define (domain") {
        vec![f]
    } else {
        vec![ippc.join(d).join("domain.pddl"), f]
    }
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    let root = std::env::var_os("TSC_PPDDL_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/ppddl")));
    let ippc = root.join("ippc2006");
    if !ippc.is_dir() {
        println!(
            "notice: no PPDDL corpus at `{}`; nothing to measure",
            root.display()
        );
        return;
    }
    let mut cases: Vec<(String, Vec<PathBuf>)> = Vec::new();
    for (d, ps) in [
        ("blocksworld", ["p01.pddl", "p05.pddl"]),
        ("drive", ["p05.pddl", "p15.pddl"]),
        ("elevators", ["p05.pddl", "p10.pddl"]),
        ("ex-blocksworld", ["p03.pddl", "p07.pddl"]),
        ("pitchcatch", ["p01.pddl", "p05.pddl"]),
        ("random", ["p03.pddl", "p06.pddl"]),
        ("schedule", ["p02.pddl", "p04.pddl"]),
        ("tireworld", ["p05.pddl", "p14.pddl"]),
        ("zenotravel", ["p02.pddl", "p04.pddl"]),
    ] {
        for p in ps {
            cases.push((format!("{d}/{p}"), problem(&ippc, d, p)));
        }
    }
    let s2s = root.join("learned/s2s-treasure");
    cases.push((
        "learned/s2s-treasure".into(),
        vec![s2s.join("domain.pddl"), s2s.join("problem.pddl")],
    ));
    println!(
        "{:<28} {:>9} {:>8} {:>11} {:>9} {:>8} {:>11}",
        "problem", "lrtdp ms", "states", "goal prob", "ilao ms", "states", "goal prob"
    );
    for (name, files) in cases {
        let Some(task) = load(&files) else {
            println!("{name:<28} does not load");
            continue;
        };
        let mut cells = Vec::new();
        for algorithm in [Algorithm::Lrtdp, Algorithm::Ilao] {
            let config = PlannerConfig {
                algorithm,
                time_limit: Some(Duration::from_secs(30)),
                ..PlannerConfig::default()
            };
            let mut times = Vec::new();
            let mut last = None;
            for _ in 0..5 {
                let t = Instant::now();
                let r = tsc::plan::solve(&task, &config);
                times.push(t.elapsed());
                last = Some(r);
            }
            let r = last.expect("five runs");
            cells.push(format!(
                "{:>9.2} {:>8} {:>9.4}{}",
                median(times).as_secs_f64() * 1e3,
                r.states,
                r.goal_probability,
                if r.exact { " x" } else { " ~" }
            ));
        }
        println!("{name:<28} {} {}", cells[0], cells[1]);
    }
    println!("(x: exact goal probability; ~: estimated; median of 5 runs, 30 s limit)");
    // The finite-horizon optimum over the whole reachable space (200 turns), where the turn
    // limit bites (pitchcatch) and where it does not (drive).
    for (d, p) in [
        ("pitchcatch", "p05.pddl"),
        ("pitchcatch", "p08.pddl"),
        ("drive", "p15.pddl"),
    ] {
        let Some(task) = load(&problem(&ippc, d, p)) else {
            continue;
        };
        let model = Model::new(&task);
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..5 {
            let t = Instant::now();
            let h = tsc::plan::horizon::solve(
                &model,
                &task.init,
                200,
                |_| None,
                300_000,
                &tsc::plan::Budget::unlimited(),
            );
            times.push(t.elapsed());
            last = h;
        }
        if let Some(h) = last {
            println!(
                "horizon optimum {d}/{p}: {:.2} ms, {} states, goal probability within 200 turns {:.4}",
                median(times).as_secs_f64() * 1e3,
                h.states,
                h.goal_probability
            );
        }
    }
    // Heuristic evaluation rate on the largest blocksworld problem.
    if let Some(task) = load(&problem(&ippc, "blocksworld", "p15.pddl")) {
        let model = Model::new(&task);
        let s = &task.init[0].1;
        for kind in [HeuristicKind::Max, HeuristicKind::Add, HeuristicKind::Ff] {
            let mut h = Relaxed::new(&model, kind);
            let n = 200;
            let t = Instant::now();
            let mut v = 0.0;
            for _ in 0..n {
                v = h.eval(s);
            }
            let per = t.elapsed().as_secs_f64() / n as f64;
            println!(
                "h_{:<3} on blocksworld/p15 ({} operators): {:.1} µs an evaluation, value {v:.2}",
                kind.name(),
                h.num_ops(),
                per * 1e6
            );
        }
    }
}
