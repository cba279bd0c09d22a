//! `tsc compile` and `tsc plan WORLD` through the binary: determinism, seeds, the Treasure
//! Game's success rate in the world, and bad inputs.

use std::path::PathBuf;
use std::process::{Command, Output};

fn tsc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tsc"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .unwrap()
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsc-compile-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const VAULT: &str = "tests/fixtures/compile/vault.tw";

/// `tsc plan WORLD --seed S --rollouts N [EXTRA…] --format json`: its report, after checking
/// it succeeded.
fn plan_json(world: &str, seed: &str, rollouts: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["plan", world, "--seed", seed, "--rollouts", rollouts];
    args.extend_from_slice(extra);
    args.extend(["--format", "json"]);
    let r = tsc(&args);
    assert!(
        r.status.success(),
        "{world} seed {seed}: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    serde_json::from_slice(&r.stdout).unwrap()
}

/// [`plan_json`] with the default refinement.
fn plan_world(world: &str, seed: &str, rollouts: &str) -> serde_json::Value {
    plan_json(world, seed, rollouts, &[])
}

#[test]
fn same_seed_same_domain_and_experience_round_trip() {
    let d = temp("det");
    let a = d.join("a.ppddl");
    let b = d.join("b.ppddl");
    let c = d.join("c.ppddl");
    let r = tsc(&[
        "compile",
        VAULT,
        "-o",
        a.to_str().unwrap(),
        "--seed",
        "5",
        "--emit",
        "experience,report",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let r = tsc(&["compile", VAULT, "-o", b.to_str().unwrap(), "--seed", "5"]);
    assert!(r.status.success());
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // Learning again from the written experience gives the same domain.
    let exp = d.join("a.ppddl.experience");
    let r = tsc(&[
        "compile",
        VAULT,
        "-o",
        c.to_str().unwrap(),
        "--seed",
        "5",
        "--from-experience",
        exp.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&c).unwrap());
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("a.ppddl.report.json")).unwrap()).unwrap();
    assert_eq!(report["counts"]["options"], 10);
    assert!(report["counts"]["operators"].as_u64().unwrap() > 0);
    // Numeric names: same structure, the reference's names.
    let n = d.join("n.ppddl");
    let r = tsc(&[
        "compile",
        VAULT,
        "-o",
        n.to_str().unwrap(),
        "--seed",
        "5",
        "--names",
        "numeric",
    ]);
    assert!(r.status.success());
    let text = std::fs::read_to_string(&n).unwrap();
    assert!(text.contains("(symbol_0)"));
    assert!(text.contains("_option-partition-"));
    let readable = std::fs::read_to_string(&a).unwrap();
    assert_eq!(
        text.matches("(:action").count(),
        readable.matches("(:action").count()
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn different_seeds_all_plan_to_the_goal_in_the_world() {
    for seed in ["1", "2", "3"] {
        let v = plan_world(VAULT, seed, "50");
        assert!(
            v["world_success_rate"].as_f64().unwrap() >= 0.9,
            "seed {seed}: {v}"
        );
        assert!(!v["plan"].as_array().unwrap().is_empty());
    }
}

/// Seeds 1 and 3 once planned to the goal in the model but reached it in the world in 6 and
/// 4 of 50 rollouts (the door's bolt mattered in a handful of runs only, and operators
/// combined a floor and a column no run had started from); seed 10 had no symbol for the
/// gold in the bag (4 pickups in 40,000 runs, DBSCAN noise).
#[test]
fn the_treasure_game_plans_to_the_goal_from_other_seeds() {
    for seed in ["1", "3", "10"] {
        let v = plan_world("examples/treasure.tw", seed, "30");
        assert!(
            v["world_success_rate"].as_f64().unwrap() >= 0.9,
            "seed {seed}: {v}"
        );
    }
}

#[test]
fn the_trace_has_a_line_per_option_run_and_per_rollout() {
    let d = temp("trace");
    let path = d.join("t.jsonl");
    let r = tsc(&[
        "plan",
        VAULT,
        "--rollouts",
        "5",
        "--format",
        "json",
        "--trace",
        path.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let ends: Vec<&serde_json::Value> = lines
        .iter()
        .filter(|l| l.get("reached_goal").is_some())
        .collect();
    assert_eq!(ends.len(), 5);
    let runs = lines.len() - ends.len();
    let total: u64 = ends.iter().map(|e| e["options"].as_u64().unwrap()).sum();
    assert_eq!(runs as u64, total);
    let mean = v["mean_options"].as_f64().unwrap();
    assert!((mean - total as f64 / 5.0).abs() < 1e-9, "{mean} {total}");
    let reached = ends.iter().filter(|e| e["reached_goal"] == true).count() as f64;
    assert_eq!(reached / 5.0, v["world_success_rate"].as_f64().unwrap());
    let first = &lines[0];
    assert_eq!(first["rollout"], 0);
    assert_eq!(first["option"], 1);
    let obs = first["observation"].as_object().unwrap();
    assert!(
        !obs.is_empty() && obs.values().all(|x| x.is_number()),
        "{first}"
    );
    // An unwritable trace is an error before any work.
    let r = tsc(&["plan", VAULT, "--trace", "/nonexistent/dir/t.jsonl"]);
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("cannot write"));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn the_treasure_game_is_fetched_and_brought_home() {
    let v = plan_world("examples/treasure.tw", "0", "200");
    assert_eq!(v["rollouts"], 200);
    let rate = v["world_success_rate"].as_f64().unwrap();
    assert!(rate >= 0.9, "{v}");
    let plan: Vec<&str> = v["plan"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_str().unwrap())
        .collect();
    // The plan pulls a lever, takes the key, opens the bolt and picks up the gold: four kinds
    // of interaction (its names say which option and partition each step runs).
    assert!(
        plan.iter().filter(|p| p.starts_with("interact_")).count() >= 4,
        "{plan:?}"
    );
    assert!(v["model_goal_probability"].as_f64().unwrap() > 0.5);
}

#[test]
fn bad_inputs_get_diagnostics_not_panics() {
    let r = tsc(&["compile", "no/such/world.tw"]);
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("no/such/world.tw"), "{err}");
    assert!(!err.contains("panicked"));
    let d = temp("bad");
    std::fs::write(d.join("run.json"), "{ not json").unwrap();
    let r = tsc(&["compile", VAULT, "--from-experience", d.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(1));
    assert!(!String::from_utf8_lossy(&r.stderr).contains("panicked"));
    let r = tsc(&["compile", VAULT, "--emit", "everything"]);
    assert_eq!(r.status.code(), Some(2));
    std::fs::remove_dir_all(&d).ok();
}

/// The README's example: the goal is a false boolean (`!d.closed`). It was never found while
/// the goal was tested on noisy draws of the symbols (a draw of the open door's symbol was
/// never exactly 0).
#[test]
fn a_goal_on_a_false_boolean_compiles_and_plans() {
    let v = plan_world("examples/lever.tw", "0", "20");
    assert!(v["world_success_rate"].as_f64().unwrap() >= 0.95, "{v}");
    assert!(v["model_goal_probability"].as_f64().unwrap() >= 0.95, "{v}");
}

/// Uniform exploration of the stock map, seed 12, picks up the gold once in 40,000 option
/// runs: too few transitions for a partition, so no learned symbol holds the gold and the
/// goal. The compile then explores again, novelty-seeking, and learns from that.
#[test]
fn a_goal_reached_too_seldom_to_learn_gets_novelty_seeking_exploration() {
    let out = temp("seldom");
    let d = out.join("d.ppddl");
    let r = tsc(&[
        "compile",
        "examples/treasure-stock.tw",
        "--seed",
        "12",
        "-o",
        d.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(0), "{err}");
    let domain = std::fs::read_to_string(&d).unwrap();
    let header = domain.lines().next().unwrap();
    let n: usize = header
        .split(" transitions")
        .next()
        .and_then(|h| h.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{header}"));
    assert!(n > 40_000, "{header}");
    let problem = std::fs::read_to_string(out.join("d.problem.ppddl")).unwrap();
    assert!(problem.contains(":goal"), "{problem}");
    let _ = std::fs::remove_dir_all(&out);
}

/// A goal that reads state the learner does not observe: the compile says so, with the
/// evidence, instead of "try another seed".
#[test]
fn an_unobservable_goal_is_named_as_such() {
    let r = tsc(&[
        "compile",
        "tests/fixtures/worlds/lever-unobserved.tw",
        "-o",
        "/dev/null",
    ]);
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("the goal is not observable"), "{err}");
    assert!(
        err.contains("it reads `d.closed`, which `observe` does not show"),
        "{err}"
    );
    assert!(err.contains("exploration reached the goal in"), "{err}");
    assert!(!err.contains("another `--seed`"), "{err}");
}

/// `tsc explore WORLD --strategy uniform EXTRA… -o D/exp` (which must succeed), then
/// `tsc compile WORLD --from-experience D/exp -o OUT`: the compile's output.
fn compile_uniform(
    world: &str,
    d: &std::path::Path,
    extra: &[&str],
    out: &std::path::Path,
) -> Output {
    let exp = d.join("exp");
    let mut args = vec!["explore", world, "--strategy", "uniform"];
    args.extend_from_slice(extra);
    args.extend(["-o", exp.to_str().unwrap()]);
    let r = tsc(&args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    tsc(&[
        "compile",
        world,
        "--from-experience",
        exp.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ])
}

/// A goal cell the agent only passes through: its column is a symbol (where options end on
/// the upper floor) and its row another (the lower floor), so the symbols can be combined
/// into the goal, but no run ended there. The compile says exploration never reached the
/// goal rather than emitting a goal that is a guess.
#[test]
fn a_goal_never_reached_is_not_made_up_from_symbols() {
    let world = "tests/fixtures/unlearnable/goal-passed-through.tw";
    let d = temp("passed-through");
    let r = compile_uniform(world, &d, &["--batches", "1"], &d.join("d.ppddl"));
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{err}");
    assert!(
        err.contains("exploration never reached the goal, so the learned model has none"),
        "{err}"
    );
    assert!(
        err.contains("0 of 40000 option runs ended in a goal state"),
        "{err}"
    );
    assert!(!d.join("d.ppddl").exists());
}

/// The goal probability `tsc plan DOMAIN PROBLEM` finds for a compiled domain.
fn model_goal_probability(domain: &std::path::Path) -> f64 {
    let problem = domain.with_file_name(
        domain
            .file_name()
            .unwrap()
            .to_str()
            .unwrap()
            .replace("domain", "problem"),
    );
    let r = tsc(&[
        "plan",
        domain.to_str().unwrap(),
        problem.to_str().unwrap(),
        "--rounds",
        "1",
        "--format",
        "json",
    ]);
    // Exit 1 when the goal cannot be reached: the report is printed all the same.
    assert!(
        matches!(r.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    v["goal_probability"].as_f64().unwrap()
}

/// A goal that uniform exploration reached but that its model cannot: the key before a
/// one-way drop was picked up twice, too few for a partition. The compile tests the emitted
/// task's reachability and explores again, seeking novelty; without that test it emits the
/// uniform model, whose goal probability is 0.
#[test]
fn a_model_that_cannot_reach_a_goal_exploration_reached_is_learned_again() {
    let world = "tests/fixtures/worlds/oneway-drop.tw";
    let d = temp("oneway-drop");
    let uniform = d.join("uniform-domain.ppddl");
    let r = compile_uniform(world, &d, &[], &uniform);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(model_goal_probability(&uniform), 0.0);
    let domain = d.join("domain.ppddl");
    let r = tsc(&["compile", world, "-o", domain.to_str().unwrap()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(&domain).unwrap();
    assert!(!text.contains(" 40000 transitions"), "{}", &text[..200]);
    assert!(model_goal_probability(&domain) > 0.9);
}

/// Novelty-seeking exploration that reached the goal too few times for its symbols explores
/// on: `few-goals.tw` seed 1 reached it 3 times in 80,000 runs and the compile failed (no
/// learned symbols satisfy the goal); now it compiles, from more runs, to a model that
/// reaches the goal.
#[test]
fn novelty_that_reached_the_goal_too_seldom_explores_on() {
    let d = temp("few-goals");
    let domain = d.join("domain.ppddl");
    let r = tsc(&[
        "compile",
        "tests/fixtures/novelty/few-goals.tw",
        "--seed",
        "1",
        "-o",
        domain.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(&domain).unwrap();
    assert!(!text.contains(" 80000 transitions"), "{}", &text[..200]);
    assert!(model_goal_probability(&domain) > 0.1);
}

/// A model that says the goal can be reached and a probe in which no rollout reaches it: on
/// `oneway-drop.tw`, seed 6, uniform exploration unlocked the bolt past the one-way drop
/// once, and the door it opens became a rare outcome the plans retried forever (model 1.0,
/// world 0 of 50). Refinement then explores seeking novelty (its 80,000 runs join the
/// experience) rather than only at the surprises, and the model kept reaches the goal.
#[test]
fn a_model_lost_in_the_world_is_refined_by_exploring_for_novelty() {
    let v = plan_json(
        "tests/fixtures/worlds/oneway-drop.tw",
        "6",
        "20",
        &["--refine", "1"],
    );
    let rounds = v["refine"].as_array().unwrap();
    assert_eq!(rounds.len(), 2, "{v}");
    assert_eq!(rounds[0]["world_success_rate"], 0.0, "{v}");
    assert!(rounds[0]["model_goal_probability"].as_f64().unwrap() > 0.5);
    assert!(
        rounds[1]["new_transitions"].as_u64().unwrap() >= 40_000,
        "{v}"
    );
    assert!(v["world_success_rate"].as_f64().unwrap() >= 0.95, "{v}");
}

/// Refinement: the rounds are reported, each adds the experience it collected, and the model
/// kept still plans to the goal in the world.
#[test]
fn refinement_rounds_add_experience_and_keep_a_model_that_plans() {
    let v = plan_json("examples/treasure.tw", "6", "20", &["--refine", "1"]);
    let rounds = v["refine"].as_array().unwrap();
    assert!(!rounds.is_empty() && rounds.len() <= 2, "{v}");
    assert_eq!(rounds[0]["round"], 0);
    assert_eq!(rounds[0]["new_transitions"], 0);
    if let Some(r1) = rounds.get(1) {
        let added = r1["new_transitions"].as_u64().unwrap();
        assert!(added > 0);
        assert_eq!(
            r1["transitions"].as_u64().unwrap(),
            rounds[0]["transitions"].as_u64().unwrap() + added
        );
    }
    assert!(v["world_success_rate"].as_f64().unwrap() >= 0.9, "{v}");
}

/// A refinement probe judges its model by the rollouts that had planning time or reached the
/// goal: those that missed it having started after the probe's share of the time limit was
/// spent are counted apart (the smallest limits here starve every probe rollout).
#[test]
fn a_probe_out_of_planning_time_judges_only_the_rollouts_that_had_it() {
    let mut starved_some = false;
    for limit in ["0.02", "0.04", "0.12"] {
        let r = tsc(&[
            "plan",
            "examples/treasure.tw",
            "--refine",
            "1",
            "--rollouts",
            "3",
            "--time-limit",
            limit,
            "--format",
            "json",
        ]);
        // A limit this small can leave the final run without a plan (exit 1); the report
        // is printed all the same.
        assert!(r.status.code().is_some_and(|c| c <= 1), "{r:?}");
        let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
        for round in v["refine"].as_array().unwrap() {
            let n = |k: &str| round[k].as_u64().unwrap() as f64;
            let (rollouts, successes) = (n("rollouts"), n("successes"));
            let starved = n("starved_rollouts");
            assert!(starved + successes <= rollouts, "{limit}: {round}");
            let judged = if starved < rollouts {
                successes / (rollouts - starved)
            } else {
                0.0
            };
            let rate = round["world_success_rate"].as_f64().unwrap();
            assert!((rate - judged).abs() < 1e-9, "{limit}: {round}");
            starved_some |= starved > 0.0;
        }
    }
    assert!(starved_some, "no limit starved a probe");
}

/// `--explain` says what each stage chose: its settings, and per partition the precondition's
/// variables and (C, γ) and each outcome's bandwidth, one line per partition.
#[test]
fn explain_shows_what_was_chosen_per_partition() {
    let d = temp("explain");
    let out = d.join("v.ppddl");
    let r = tsc(&[
        "compile",
        VAULT,
        "-o",
        out.to_str().unwrap(),
        "--explain",
        "--emit",
        "report",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let err = String::from_utf8_lossy(&r.stderr);
    for stage in [
        "partitions:",
        "preconditions:",
        "effects:",
        "symbols:",
        "operators:",
    ] {
        assert!(err.contains(stage), "{stage}: {err}");
    }
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("v.ppddl.report.json")).unwrap()).unwrap();
    let partitions = report["counts"]["partitions"].as_u64().unwrap() as usize;
    let lines = err
        .lines()
        .filter(|l| l.contains("runs; precondition on"))
        .count();
    assert_eq!(lines, partitions, "{err}");
    std::fs::remove_dir_all(&d).ok();
}

/// The courier observed in pixels and degrees learns what the courier observed in shares of
/// the map learns (the abstraction works in its own units, `abstract::scale`): before, the
/// pixel world had 65 symbols and 5305 operators to the courier's 18 and 207, and its model
/// said 0.66 where the world reached the goal every time.
#[test]
fn a_world_observed_in_pixels_learns_what_it_learns_in_shares_of_the_map() {
    let d = temp("units");
    let counts = |world: &str, seed: &str| -> serde_json::Value {
        let out = d.join(format!("{seed}.ppddl"));
        let r = tsc(&[
            "compile",
            world,
            "--seed",
            seed,
            "-o",
            out.to_str().unwrap(),
            "--emit",
            "report",
        ]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let text = std::fs::read_to_string(d.join(format!("{seed}.ppddl.report.json"))).unwrap();
        serde_json::from_str::<serde_json::Value>(&text).unwrap()["counts"].clone()
    };
    for seed in ["0", "1"] {
        let a = counts("examples/courier.tw", seed);
        let b = counts("tests/fixtures/worlds/courier-pixels.tw", seed);
        for k in ["partitions", "factors", "symbols"] {
            assert_eq!(a[k], b[k], "seed {seed}, {k}: {a} {b}");
        }
        let (x, y) = (
            a["operators"].as_f64().unwrap(),
            b["operators"].as_f64().unwrap(),
        );
        assert!(
            (x - y).abs() <= 0.1 * x,
            "seed {seed}: {x} and {y} operators"
        );
    }
    std::fs::remove_dir_all(&d).ok();
}

/// An observed value that is infinite at run time (`h.angle / 0`) is a located error, not a
/// panic and not a silent domain.
#[test]
fn a_state_variable_that_is_not_finite_is_a_located_error() {
    let d = temp("inf");
    let src = std::fs::read_to_string("examples/lever.tw")
        .unwrap()
        .replace("lever = h.angle", "lever = h.angle / 0");
    assert!(src.contains("/ 0"));
    let w = d.join("inf.tw");
    std::fs::write(&w, &src).unwrap();
    let r = tsc(&[
        "compile",
        w.to_str().unwrap(),
        "-o",
        d.join("x.ppddl").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{err}");
    assert!(err.contains("E0204") && err.contains("`lever`"), "{err}");
    let line = src.lines().position(|l| l.contains("/ 0")).unwrap() + 1;
    assert!(err.contains(&format!("inf.tw:{line}:")), "{err}");
    assert!(!err.contains("panicked"));
    assert!(!d.join("x.ppddl").exists());
    std::fs::remove_dir_all(&d).ok();
}

/// Where uniform exploration's budget never reaches the goal, `auto` (the compile's default)
/// explores novelty-seeking instead and gets there; `uniform` alone does not.
#[test]
fn exploration_falls_back_to_novelty_when_uniform_choice_never_reaches_the_goal() {
    let d = temp("strategy");
    let budget = [
        "--episodes",
        "1",
        "--options-per-episode",
        "6",
        "--batches",
        "1",
    ];
    let mut runs = Vec::new();
    for strategy in ["uniform", "auto", "novelty"] {
        let out = d.join(strategy);
        let _ = std::fs::remove_dir_all(&out);
        let mut args = vec!["explore", "examples/lever.tw", "-o", out.to_str().unwrap()];
        args.extend(budget);
        args.extend(["--strategy", strategy]);
        let r = tsc(&args);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let e = tsc::explore::read_dir(&out).unwrap();
        runs.push((
            e.transitions.iter().filter(|t| t.goal).count(),
            e.transitions,
        ));
    }
    assert_eq!(
        runs[0].0, 0,
        "uniform choice reached the goal on this budget"
    );
    assert!(runs[1].0 > 0, "auto never reached the goal");
    assert_eq!(
        runs[1].1, runs[2].1,
        "auto's fallback is novelty-seeking exploration"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// The observation leaves out what decides an outcome (a jump's counter: rising or falling
/// from the same observed place): the compile names the variable; the Treasure Game, whose
/// observation tells everything but chance, gets no such warning.
#[test]
fn an_outcome_that_depends_on_unobserved_state_is_named() {
    let out = temp("hidden-jump");
    let r = tsc(&[
        "compile",
        "tests/fixtures/worlds/hidden-jump.tw",
        "-o",
        out.join("d.ppddl").to_str().unwrap(),
        "--emit",
        "report",
    ]);
    assert_eq!(
        r.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("warning: the options' outcomes depend on `agent.jump`"),
        "{err}"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("d.ppddl.report.json")).unwrap())
            .unwrap();
    let hidden = report["hidden"].as_array().unwrap();
    assert_eq!(hidden.len(), 1, "{report}");
    assert_eq!(hidden[0]["variable"], "agent.jump");
    let r = tsc(&["compile", "examples/treasure.tw", "-o", "/dev/null"]);
    assert_eq!(r.status.code(), Some(0));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!err.contains("warning"), "{err}");
    // The device is written in place, never replaced by a file (which, as root, broke every
    // later reader of /dev/null), and nothing is derived beside it.
    use std::os::unix::fs::FileTypeExt as _;
    let null = std::fs::metadata("/dev/null").unwrap();
    assert!(null.file_type().is_char_device());
    assert!(!std::path::Path::new("/dev/null.problem.ppddl").exists());
    let _ = std::fs::remove_dir_all(&out);
}

/// A goal on state the observed vector does not give back but that what it shows tells apart
/// (the door, through the angle of the lever coupled to it): learned from the experience,
/// planned, and reached in the world.
#[test]
fn a_goal_the_observation_tells_apart_is_learned_from_the_experience() {
    let r = tsc(&[
        "plan",
        "tests/fixtures/worlds/door-by-lever.tw",
        "--rollouts",
        "20",
        "--refine",
        "0",
    ]);
    let out = String::from_utf8_lossy(&r.stdout);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(0), "{out}\n{err}");
    assert!(out.contains("20 of 20 rollouts reached the goal"), "{out}");
    // `--explain` says where the goal came from, and what the classifier reads.
    let r = tsc(&[
        "compile",
        "tests/fixtures/worlds/door-by-lever.tw",
        "-o",
        "/dev/null",
        "--explain",
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(0), "{err}");
    let line = err
        .lines()
        .find(|l| {
            l.contains(
                "the goal read from the experience where the observed vector does not decide it",
            )
        })
        .unwrap_or_else(|| panic!("{err}"));
    // The door is seen through the lever's angle: the classifier reads it.
    assert!(
        line.contains("a classifier on") && line.contains("lever"),
        "{line}"
    );
}

/// A model learned in the Treasure Game and run in a copy where the bolt opens nothing (the
/// gold's door stays shut): the model still says the goal is certain, the world never gets
/// there, and `tsc plan` says so (W0840, at the goal, with the actions the world
/// contradicted), in JSON as `disagreement`. The same experience in its own world agrees.
#[test]
fn a_model_the_world_refutes_is_reported_with_its_evidence() {
    let d = temp("refuted");
    let exp = d.join("exp");
    let r = tsc(&[
        "explore",
        "examples/treasure.tw",
        "--seed",
        "0",
        "-o",
        exp.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string("examples/treasure.tw").unwrap();
    let line = "couple bolt.locked -> door2.closed";
    assert!(text.contains(line));
    let stuck = d.join("stuck.tw");
    std::fs::write(&stuck, text.replace(line, "// the bolt opens nothing")).unwrap();
    let args = |world: &str, format: &str| -> Vec<String> {
        [
            "plan",
            world,
            "--from-experience",
            exp.to_str().unwrap(),
            "--refine",
            "0",
            "--rollouts",
            "10",
            "--format",
            format,
        ]
        .map(String::from)
        .to_vec()
    };
    let run = |a: Vec<String>| {
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        tsc(&a)
    };
    let r = run(args(stuck.to_str().unwrap(), "text"));
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("warning[W0840]"), "{err}");
    let goal_line = 1 + text
        .lines()
        .position(|l| l.starts_with("goal "))
        .expect("a goal line");
    assert!(err.contains(&format!("stuck.tw:{goal_line}:6")), "{err}");
    assert!(err.contains("0 of 10 times"), "{err}");
    assert!(err.contains("the first contradiction in"), "{err}");
    let r = run(args(stuck.to_str().unwrap(), "json"));
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let dis = &v["disagreement"];
    assert_eq!(dis["successes"], 0);
    assert_eq!(dis["judged_rollouts"], 10);
    assert!(dis["chance"].as_f64().unwrap() < 1e-3);
    assert!(!dis["most_refuted"].as_array().unwrap().is_empty());
    let r = run(args("examples/treasure.tw", "json"));
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert!(v["world_success_rate"].as_f64().unwrap() >= 0.9, "{v}");
    assert!(v["disagreement"].is_null(), "{v}");
    let r = run(args("examples/treasure.tw", "text"));
    assert!(!String::from_utf8_lossy(&r.stderr).contains("W0840"));
    let _ = std::fs::remove_dir_all(&d);
}
