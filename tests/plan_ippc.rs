//! The planner on the IPPC-2006 corpus and the learned Treasure Game domain.
//!
//! The corpus is not in the repository: it is read from `../shared/ppddl` (or the directory
//! named by `TSC_PPDDL_CORPUS`); when absent these tests say so and return.
//!
//! `ippc2006_table` (ignored: it takes minutes) runs every problem at the competition's
//! settings and prints the table of `docs/ippc2006.md`:
//!
//! ```sh
//! TSC_IPPC_TIME=10 TSC_IPPC_WRITE=docs/ippc2006.md \
//!     cargo test --release --test plan_ippc -- --ignored --nocapture
//! ```

use std::collections::HashMap;
use std::path::Path;
use std::time::Duration;
use tsc::cli::plan::{plan_task, Options, Outcome};
use tsc::plan::PlannerConfig;
use tsc::ppddl::task::Task;

mod corpus;
use corpus::corpus;

/// Loads a problem: alone when its file defines its domain, else with the folder's domain.
fn load(problem: &Path) -> Result<Task, String> {
    let text = std::fs::read_to_string(problem).map_err(|e| e.to_string())?;
    let mut files = Vec::new();
    if !text.contains("(define (domain") {
        let d = problem.with_file_name("domain.pddl");
        files.push((
            d.display().to_string(),
            std::fs::read_to_string(&d).map_err(|e| e.to_string())?,
        ));
    }
    files.push((problem.display().to_string(), text));
    let mut map = tsc::diag::SourceMap::new();
    let ids: Vec<_> = files.into_iter().map(|(n, t)| map.add(n, t)).collect();
    tsc::ppddl::load_task(&map, &ids).map_err(|d| {
        d.first()
            .map(|d| d.message.clone())
            .unwrap_or_else(|| "does not load".into())
    })
}

fn options(time: f64, turns: usize) -> Options {
    let time_limit = Duration::from_secs_f64(time);
    Options {
        config: PlannerConfig {
            time_limit: Some(time_limit.mul_f64(0.6)),
            estimate_rounds: 0,
            ..PlannerConfig::default()
        },
        time_limit,
        rounds: 30,
        turns,
    }
}

fn run(problem: &Path, time: f64, turns: usize) -> Result<(Task, Outcome), String> {
    let task = load(problem)?;
    let o = plan_task(&task, &options(time, turns), false);
    Ok((task, o))
}

#[test]
fn drive_unrolled_p01_has_the_goal_probability_worked_out_by_hand() {
    let Some(dir) = corpus() else { return };
    let (_, o) = run(&dir.join("ippc2006/drive-unrolled/p01.pddl"), 20.0, 200).unwrap();
    // Short road east (survive 49/50), then north on a long road (9/10). Before each: a light
    // seen green with 9/10 (east–west light, heading east) or 1/10 (north–south light), else
    // waits, each surviving with 99/100 and turning green with 1/2 (quick lights).
    let wait = 0.99 * 0.5 / (1.0 - 0.99 * 0.5);
    let expected = (0.9 + 0.1 * wait) * 0.98 * (0.1 + 0.9 * wait) * 0.9;
    assert!(o.result.exact && o.result.converged);
    assert!(
        (o.result.goal_probability - expected).abs() < 1e-6,
        "{} vs {expected}",
        o.result.goal_probability
    );
}

#[test]
fn small_corpus_problems_are_solved() {
    let Some(dir) = corpus() else { return };
    let ippc = dir.join("ippc2006");
    for (p, min_rounds) in [
        ("blocksworld/p01.pddl", 30),
        ("elevators/p01.pddl", 30),
        ("zenotravel/p04.pddl", 30),
        ("random/p03.pddl", 30),
    ] {
        let (task, o) = run(&ippc.join(p), 20.0, 200).unwrap();
        assert!(o.result.solved, "{p}");
        assert!(o.rounds.reached_goal >= min_rounds, "{p}: {:?}", o.rounds);
        let v = tsc::plan::validate(&task, &o.result.plan);
        assert!(
            v.goal_probability > 0.0,
            "{p}: the most likely run must validate"
        );
    }
    // Already solved in the initial state: an empty plan, probability 1.
    for p in ["ex-blocksworld/p05.pddl", "zenotravel/p01.pddl"] {
        let (_, o) = run(&ippc.join(p), 5.0, 200).unwrap();
        assert!(
            o.result.plan.is_empty() && o.result.goal_probability == 1.0,
            "{p}"
        );
        assert_eq!(o.rounds.reached_goal, 30);
    }
}

#[test]
fn the_learned_treasure_domain_is_solved_at_least_as_often_as_mgpt() {
    let Some(dir) = corpus() else { return };
    let d = dir.join("learned/s2s-treasure");
    let mut map = tsc::diag::SourceMap::new();
    let ids: Vec<_> = ["domain.pddl", "problem.pddl"]
        .iter()
        .map(|f| map.add(*f, std::fs::read_to_string(d.join(f)).unwrap()))
        .collect();
    let task = tsc::ppddl::load_task(&map, &ids).unwrap();
    let r = tsc::plan::solve(&task, &PlannerConfig::default());
    assert!(r.converged && r.exact);
    // mGPT reached the goal in 20 of 30 rounds (the reference figures).
    assert!(r.goal_probability >= 20.0 / 30.0, "{}", r.goal_probability);
    let v = tsc::plan::validate(&task, &r.plan);
    assert!(v.goal_probability > 0.0);
}

/// mGPT's rounds on p01–p05 (the reference figures; None: timeout, crash, out of memory).
fn mgpt() -> HashMap<(&'static str, usize), Option<u32>> {
    let rows: [(&str, [Option<u32>; 5]); 10] = [
        (
            "blocksworld",
            [Some(30), Some(30), Some(30), Some(30), Some(30)],
        ),
        ("drive", [Some(25), Some(24), Some(23), Some(19), Some(28)]),
        (
            "drive-unrolled",
            [Some(27), Some(21), Some(25), Some(26), Some(27)],
        ),
        (
            "elevators",
            [Some(30), Some(30), Some(30), Some(30), Some(30)],
        ),
        (
            "ex-blocksworld",
            [Some(30), Some(30), Some(30), Some(21), Some(30)],
        ),
        ("pitchcatch", [Some(0), Some(0), Some(0), Some(0), Some(0)]),
        ("random", [None, None, Some(30), None, Some(30)]),
        ("schedule", [Some(30), Some(30), None, None, None]),
        (
            "tireworld",
            [Some(8), Some(30), Some(30), Some(30), Some(30)],
        ),
        ("zenotravel", [Some(30), Some(30), None, Some(30), None]),
    ];
    let mut m = HashMap::new();
    for (d, v) in rows {
        for (i, x) in v.into_iter().enumerate() {
            m.insert((d, i + 1), x);
        }
    }
    m
}

/// P(X >= k) for X ~ Binomial(n, p).
fn binomial_tail(n: u64, k: u64, p: f64) -> f64 {
    (k..=n)
        .map(|x| {
            let c = (0..x).fold(1.0f64, |c, j| c * (n - j) as f64 / (j + 1) as f64);
            c * p.powi(x as i32) * (1.0 - p).powi((n - x) as i32)
        })
        .sum()
}

#[test]
fn binomial_tail_sums_the_upper_terms() {
    assert!((binomial_tail(30, 0, 0.4) - 1.0).abs() < 1e-12);
    assert!((binomial_tail(4, 3, 0.5) - 5.0 / 16.0).abs() < 1e-12);
}

#[test]
#[ignore = "runs the whole corpus (minutes); see the module doc"]
fn ippc2006_table() {
    let Some(dir) = corpus() else { return };
    let ippc = dir.join("ippc2006");
    let time: f64 = std::env::var("TSC_IPPC_TIME")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(30.0);
    // final.cfg: problem name → (time ms, rounds, turns)
    let cfg: HashMap<String, usize> = std::fs::read_to_string(ippc.join("final.cfg"))
        .unwrap_or_default()
        .lines()
        .filter_map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (w.len() == 4).then(|| (w[0].to_string(), w[3].parse().unwrap_or(200)))
        })
        .collect();
    let domains = [
        "blocksworld",
        "drive",
        "drive-unrolled",
        "elevators",
        "ex-blocksworld",
        "pitchcatch",
        "random",
        "schedule",
        "tireworld",
        "zenotravel",
    ];
    let mg = mgpt();
    let mut rows = String::new();
    let (mut ours_15, mut mgpt_15, mut ours_all) = (0usize, 0u32, 0usize);
    let (mut solved_all, mut solved_15, mut solved_mgpt) = (0, 0, 0);
    let mut expected_15 = 0.0;
    let mut below = Vec::new();
    let started = std::time::Instant::now();
    for d in domains {
        // p_map: problem name → file
        let names: HashMap<String, String> = std::fs::read_to_string(ippc.join(d).join("p_map"))
            .unwrap_or_default()
            .lines()
            .filter_map(|l| {
                let mut w = l.split_whitespace();
                Some((w.next()?.to_string(), w.next()?.to_string()))
            })
            .map(|(n, f)| (f, n))
            .collect();
        for i in 1..=15 {
            let file = format!("p{i:02}.pddl");
            let turns = names
                .get(&file)
                .and_then(|n| cfg.get(n))
                .copied()
                .unwrap_or(200);
            let reference = mg.get(&(d, i)).map(|x| match x {
                Some(n) => n.to_string(),
                None => "–".to_string(),
            });
            let cell = match run(&ippc.join(d).join(&file), time, turns) {
                Err(e) => format!("does not load: {e} | | | | | |"),
                Ok((_, o)) => {
                    let r = &o.result;
                    let n = o.rounds.reached_goal;
                    ours_all += n;
                    if n > 0 {
                        solved_all += 1;
                    }
                    // What a round scores on average: the exact probability within the
                    // turn limit where known, else the goal probability.
                    let p_turns = o
                        .goal_probability_within_turns
                        .unwrap_or(r.goal_probability);
                    if i <= 5 {
                        ours_15 += n;
                        expected_15 += 30.0 * p_turns;
                        if n > 0 {
                            solved_15 += 1;
                        }
                        if let Some(Some(m)) = mg.get(&(d, i)) {
                            mgpt_15 += m;
                            if *m > 0 {
                                solved_mgpt += 1;
                            }
                            if (n as u32) < *m {
                                let within = o.goal_probability_within_turns;
                                below.push(format!(
                                    "{d} p{i:02}: {n} rounds against {m} (goal probability {:.3}{}{})",
                                    r.goal_probability,
                                    if r.exact { ", exact" } else { "" },
                                    within.map_or(String::new(), |p| format!(
                                        "; {p:.3} within {turns} turns, where 30 rounds reach \
                                         {m} or more with probability {:.2}",
                                        binomial_tail(30, u64::from(*m), p)
                                    ))
                                ));
                            }
                        }
                    }
                    format!(
                        "{n} | {:.3} {} | {} | {} | {} | {:.2}",
                        r.goal_probability,
                        if r.exact { "exact" } else { "est." },
                        o.goal_probability_within_turns
                            .map_or(String::new(), |p| format!(
                                "{p:.3}{}",
                                if o.turn_aware { " (turn-aware)" } else { "" }
                            )),
                        if r.converged { "yes" } else { "no" },
                        o.cpu
                            .map_or("–".into(), |c| format!("{:.2}", c.as_secs_f64())),
                        o.time.as_secs_f64()
                    )
                }
            };
            let line = format!(
                "| {d} | p{i:02} | {turns} | {cell} | {} |\n",
                reference.unwrap_or_default()
            );
            eprint!("{line}");
            rows.push_str(&line);
        }
    }
    let total = started.elapsed().as_secs_f64();
    let mut doc = String::new();
    doc.push_str(&format!(
        "| domain | problem | turn limit | rounds reaching the goal (of 30) | goal probability | \
         within the turn limit | converged | CPU (s) | wall (s) | mGPT |\n\
         |---|---|---|---|---|---|---|---|---|---|\n{rows}\n"
    ));
    doc.push_str(&format!(
        "p01–p05: {ours_15} of 1500 rounds (mGPT: {mgpt_15}); {solved_15} of 50 problems with a \
         round reaching the goal (mGPT: {solved_mgpt}); expected rounds from the goal \
         probabilities (within the turn limit where exact): {expected_15:.0}.\n\
         All 150: {ours_all} of 4500 rounds, {solved_all} problems with a round reaching the goal.\n\
         Time limit {time} s of CPU per problem (planning and rounds), whole run {total:.0} s \
         of wall-clock time.\n"
    ));
    if !below.is_empty() {
        doc.push_str("\nBelow mGPT's count on:\n");
        for b in &below {
            doc.push_str(&format!("- {b}\n"));
        }
    }
    println!("{doc}");
    if let Ok(path) = std::env::var("TSC_IPPC_WRITE") {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
        let old = std::fs::read_to_string(&path).unwrap_or_default();
        // Keep what precedes the generated table (the document's prose).
        let marker = "<!-- table: generated by tests/plan_ippc.rs -->";
        let head = old.split(marker).next().unwrap_or("").to_string();
        std::fs::write(&path, format!("{head}{marker}\n\n{doc}")).unwrap();
    }
}
