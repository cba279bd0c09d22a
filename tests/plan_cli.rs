//! `tsc plan` and `tsc validate` through the built binary, on a small PPDDL fixture whose
//! answers are known: the safe route reaches the goal surely (retrying each drive), the
//! plan of two drives executed blindly reaches it with 0.9 · 0.9.

use std::path::PathBuf;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/plan")
        .join(name)
}

mod cli;
use cli::tsc;

fn path(name: &str) -> String {
    fixture(name).display().to_string()
}

#[test]
fn plan_prints_the_plan_probability_and_rounds_as_json() {
    let (code, out, err) = tsc(&[
        "plan",
        &path("roads.ppddl"),
        "--format",
        "json",
        "--seed",
        "4",
    ]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    assert_eq!(j["solved"], true);
    assert_eq!(j["exact"], true);
    assert!((j["goal_probability"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert_eq!(j["rounds"], 30);
    assert_eq!(j["rounds_reaching_goal"], 30);
    assert_eq!(j["plan"], serde_json::json!(["(drive a b)", "(drive b c)"]));
    assert_eq!(j["algorithm"], "lrtdp");
    assert_eq!(j["heuristic"], "ff");
    let mt = j["mean_turns"].as_f64().unwrap();
    assert!((2.0..4.0).contains(&mt), "{mt}");
    assert!(j["time_s"].as_f64().is_some());
}

#[test]
fn plan_text_lists_one_action_a_line_that_validate_reads_back() {
    let (code, out, _) = tsc(&[
        "plan",
        &path("roads.ppddl"),
        "--algorithm",
        "ilao",
        "--heuristic",
        "add",
    ]);
    assert_eq!(code, 0);
    assert!(out.contains("goal probability: 1.000000 (exact"), "{out}");
    assert!(
        out.contains("rounds:           30 of 30 reached the goal"),
        "{out}"
    );
    let plan: Vec<&str> = out
        .lines()
        .skip_while(|l| !l.starts_with("plan "))
        .skip(1)
        .collect();
    assert_eq!(plan, ["(drive a b)", "(drive b c)"]);
    let dir = std::env::temp_dir().join(format!("tsc-plan-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("roads.plan");
    std::fs::write(&file, plan.join("\n")).unwrap();
    let (code, out, _) = tsc(&[
        "validate",
        &path("roads.ppddl"),
        &file.display().to_string(),
    ]);
    assert_eq!(code, 0);
    assert!(out.contains("goal probability: 0.81 over 2 steps"), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plans_repeat_byte_for_byte_with_the_seed() {
    let run = || {
        let (_, out, _) = tsc(&[
            "plan",
            &path("roads.ppddl"),
            "--seed",
            "9",
            "--rounds",
            "50",
        ]);
        out.lines()
            .filter(|l| !l.starts_with("time:") && !l.starts_with("search:"))
            .map(String::from)
            .collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
}

#[test]
fn validate_reports_each_failing_branch_at_its_line() {
    let (code, out, err) = tsc(&[
        "validate",
        &path("roads.ppddl"),
        &path("roads.plan"),
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert!((j["goal_probability"].as_f64().unwrap() - 0.81).abs() < 1e-12);
    let f = j["failures"].as_array().unwrap();
    assert_eq!(f.len(), 2);
    // The first drive failed (p 0.1): the second needs `(at b)`, on line 3 of the plan.
    assert_eq!(f[0]["step"], 2);
    assert_eq!(f[0]["line"], 3);
    assert_eq!(f[0]["unmet"], "(at b)");
    assert_eq!(f[0]["action"], "(drive b c)");
    assert!((f[0]["probability"].as_f64().unwrap() - 0.1).abs() < 1e-12);
    // The second drive failed (p 0.9 · 0.1): the goal does not hold at the end.
    assert_eq!(f[1]["kind"], "goal_not_reached");
    assert!((f[1]["probability"].as_f64().unwrap() - 0.09).abs() < 1e-12);
    // As text: warnings that point into the plan file.
    let (_, _, err) = tsc(&["validate", &path("roads.ppddl"), &path("roads.plan")]);
    assert!(err.contains("step 2 fails with probability 0.1"), "{err}");
    assert!(err.contains("roads.plan:3:1"), "{err}");
}

#[test]
fn validate_exits_1_when_no_branch_reaches_the_goal() {
    let (code, out, err) = tsc(&["validate", &path("roads.ppddl"), &path("roads-ditch.plan")]);
    assert_eq!(
        code, 0,
        "the shortcut alone reaches the goal half the time: {out}{err}"
    );
    assert!(out.contains("goal probability: 0.5 over 2 steps"), "{out}");
    let dir = std::env::temp_dir().join(format!("tsc-plan-cli-b-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("never.plan");
    std::fs::write(&file, "(drive b c)\n").unwrap();
    let (code, out, err) = tsc(&[
        "validate",
        &path("roads.ppddl"),
        &file.display().to_string(),
    ]);
    assert_eq!(code, 1);
    assert!(out.contains("the plan never reaches the goal"), "{out}");
    assert!(err.contains("`(at b)` does not hold here"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_unknown_action_in_a_plan_is_a_diagnostic_with_a_suggestion() {
    let (code, _, err) = tsc(&["validate", &path("roads.ppddl"), &path("roads-typo.plan")]);
    assert_eq!(code, 1);
    assert!(
        err.contains("error[E0902]: no ground action `(drve b c)` in the task"),
        "{err}"
    );
    assert!(err.contains("roads-typo.plan:2:1"), "{err}");
    assert!(err.contains("did you mean `(drive b c)`?"), "{err}");
    assert!(!err.contains("panicked"));
}

#[test]
fn emit_policy_writes_a_graphviz_graph() {
    let dir = std::env::temp_dir().join(format!("tsc-plan-cli-c-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let dot = dir.join("policy.dot");
    let plan = dir.join("roads.plan");
    let (code, _, _) = tsc(&[
        "plan",
        &path("roads.ppddl"),
        "--emit-policy",
        &dot.display().to_string(),
        "--save-plan",
        &plan.display().to_string(),
    ]);
    assert_eq!(code, 0);
    assert_eq!(
        std::fs::read_to_string(&plan).unwrap(),
        "(drive a b)\n(drive b c)\n"
    );
    let text = std::fs::read_to_string(&dot).unwrap();
    assert!(text.starts_with("digraph {"));
    assert!(text.contains("(drive a b) p=0.9"));
    assert!(text.contains("(drive a b) p=0.1"));
    assert!(text.contains("(goal)"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_inputs_get_messages_not_panics() {
    let (code, _, err) = tsc(&["plan", &path("roads.ppddl"), "--time-limit=0"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is not a positive number"), "{err}");
    let (code, _, err) = tsc(&["plan", "world.tw"]);
    assert_eq!(code, 1);
    assert!(err.contains("cannot read `world.tw`"), "{err}");
    let (code, _, err) = tsc(&["plan", &path("missing.ppddl")]);
    assert_eq!(code, 1);
    assert!(err.contains("cannot read"), "{err}");
    let (code, _, err) = tsc(&["plan", &path("roads.plan")]);
    assert_eq!(code, 1);
    assert!(!err.contains("panicked"), "{err}");
}

/// Branches that end without the goal, each missing another goal atom, are one warning at the
/// plan's end (their probabilities summed, the atoms named), not one warning per atom.
#[test]
fn branches_that_miss_the_goal_are_one_warning() {
    let dir = std::env::temp_dir().join(format!("tsc-plan-cli-w-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let d = dir.join("coins.ppddl");
    std::fs::write(
        &d,
        "(define (domain coins) (:requirements :probabilistic-effects)
           (:predicates (a) (b) (c) (done))
           (:action toss :parameters () :precondition (not (done))
             :effect (and (done) (probabilistic 0.25 (and (a) (b)) 0.25 (and (a) (c))
                                               0.25 (and (b) (c)) 0.25 (and (a) (b) (c))))))
         (define (problem p) (:domain coins) (:init) (:goal (and (a) (b) (c))))",
    )
    .unwrap();
    let plan = dir.join("toss.plan");
    std::fs::write(&plan, "(toss)\n").unwrap();
    let (code, out, err) = tsc(&[
        "validate",
        &d.display().to_string(),
        &plan.display().to_string(),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("goal probability: 0.25 over 1 step\n"),
        "{out}"
    );
    assert_eq!(err.matches("W0902").count(), 1, "{err}");
    assert!(err.contains("with probability 0.75"), "{err}");
    for atom in ["`(a)`", "`(b)`", "`(c)`"] {
        assert!(err.contains(atom), "{atom}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
