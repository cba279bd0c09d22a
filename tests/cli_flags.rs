//! `tsc plan`'s flags for a world and for PPDDL files (issue 11): a world's `--save-plan` and
//! `--emit-policy` write what they write for a domain and problem, and a flag that applies to
//! the other kind of input is a usage error (exit 2) rather than silently ignored.

mod cli;
use cli::tsc;
use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsc-cli-flags-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &std::path::Path) -> String {
    p.display().to_string()
}

const ROADS: &str = "tests/fixtures/plan/roads.ppddl";

#[test]
fn a_worlds_plan_and_policy_are_written_and_validate_on_the_compiled_domain() {
    let d = scratch("world");
    let (plan, dot) = (d.join("w.plan"), d.join("w.dot"));
    let (code, _, err) = tsc(&[
        "plan",
        "examples/treasure.tw",
        "--refine",
        "0",
        "--rollouts",
        "5",
        "--save-plan",
        &s(&plan),
        "--emit-policy",
        &s(&dot),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&plan).expect("the plan is written");
    assert!(text.lines().count() > 5, "{text}");
    assert!(
        text.lines().all(|l| l.starts_with('(') && l.ends_with(')')),
        "{text}"
    );
    let graph = std::fs::read_to_string(&dot).expect("the policy is written");
    assert!(graph.starts_with("digraph {"), "{graph}");
    // The same seed and refinement give the same domain: `tsc validate` reads the plan back.
    let domain = d.join("d.ppddl");
    let (code, _, err) = tsc(&["compile", "examples/treasure.tw", "-o", &s(&domain)]);
    assert_eq!(code, 0, "{err}");
    let problem = d.join("d.problem.ppddl");
    let (code, out, err) = tsc(&["validate", &s(&domain), &s(&problem), &s(&plan)]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("the plan reaches the goal"), "{out}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn world_only_flags_on_ppddl_files_are_usage_errors() {
    let d = scratch("ppddl");
    let t = d.join("t.jsonl");
    for flags in [
        vec!["--trace", t.to_str().unwrap()],
        vec!["--rollouts", "7"],
        vec!["--refine", "0"],
        vec!["--from-experience", "tests/fixtures"],
    ] {
        let mut args = vec!["plan", ROADS];
        args.extend(&flags);
        let (code, out, err) = tsc(&args);
        assert_eq!(code, 2, "{flags:?}: {err}");
        assert_eq!(out, "", "{flags:?}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(flags[0]), "{err}");
        assert!(err.contains("to a world"), "{err}");
        assert!(err.contains("only"), "{err}");
    }
    assert!(!t.exists());
    let (code, _, err) = tsc(&["plan", ROADS, "--trace", &s(&t), "--rollouts", "7"]);
    assert_eq!(code, 2);
    assert!(err.contains("`--trace`, `--rollouts` apply"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn ppddl_only_flags_on_a_world_are_usage_errors() {
    for flags in [
        ["--algorithm", "ilao"],
        ["--heuristic", "add"],
        ["--rounds", "3"],
        ["--dead-end-penalty", "50"],
    ] {
        let (code, out, err) = tsc(&["plan", "examples/treasure.tw", flags[0], flags[1]]);
        assert_eq!(code, 2, "{flags:?}: {err}");
        assert_eq!(out, "");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(flags[0]), "{err}");
        assert!(err.contains("PPDDL files only"), "{err}");
    }
    // And the PPDDL path still takes them.
    let (code, _, err) = tsc(&["plan", ROADS, "--algorithm", "ilao", "--rounds", "3"]);
    assert_eq!(code, 0, "{err}");
}

/// A count of 0 where a run needs at least one (episodes, steps, options an episode) is a
/// usage error naming the flag, not a run that does nothing.
#[test]
fn a_count_of_zero_is_a_usage_error() {
    let d = scratch("zero");
    let out = d.join("e");
    for args in [
        vec!["explore", "examples/lever.tw", "--episodes", "0", "-o"],
        vec![
            "explore",
            "examples/lever.tw",
            "--options-per-episode",
            "0",
            "-o",
        ],
        vec!["explore", "examples/lever.tw", "--step-cap", "0", "-o"],
    ] {
        let mut a = args.clone();
        a.push(out.to_str().unwrap());
        let (code, _, err) = tsc(&a);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(args[2]) && err.contains("at least 1"), "{err}");
    }
    assert!(!out.exists());
    for flag in ["--episodes", "--steps", "--step-cap"] {
        let (code, _, err) = tsc(&["discover", "examples/lever.tw", flag, "0"]);
        assert_eq!(code, 2, "{flag}: {err}");
        assert!(err.contains("at least 1"), "{err}");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// `check --format json` on a file it cannot read prints one JSON object, as for any other
/// diagnostic, naming the file (not a line of text).
#[test]
fn check_json_reports_an_unreadable_file_as_json() {
    let (code, out, err) = tsc(&["check", "--format", "json", "no/such/world.tw"]);
    assert_eq!(code, 1);
    assert_eq!(err, "");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    assert_eq!(v["file"], "no/such/world.tw");
    assert_eq!(v["level"], "error");
    assert!(
        v["message"].as_str().unwrap().contains("cannot read"),
        "{v}"
    );
}

/// Every option of every subcommand says what it is in `--help` (on its line, or the next).
#[test]
fn every_option_has_a_description() {
    let subcommands = [
        "check", "fmt", "ground", "simulate", "discover", "explore", "compile", "plan", "validate",
        "sweep", "serve", "lsp",
    ];
    for sub in subcommands {
        let (code, out, err) = tsc(&[sub, "--help"]);
        assert_eq!(code, 0, "{sub}: {err}");
        // Help is for a terminal: no rustdoc links (`[`crate::…`]`) from the library's docs.
        assert!(
            !out.contains("[`"),
            "{sub}: a rustdoc link in --help:\n{out}"
        );
        let lines: Vec<&str> = out.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            let t = l.trim_start();
            let is_option =
                (l.starts_with("  -") || l.starts_with("      --")) && t.starts_with('-');
            if !is_option {
                continue;
            }
            // The text after the flag and its value name, if on the same line.
            let rest = t
                .split_whitespace()
                .skip_while(|w| w.starts_with('-') || w.starts_with('<'))
                .collect::<Vec<_>>()
                .join(" ");
            let same_line = !rest.is_empty() && !rest.starts_with('[');
            let next_line = lines
                .get(i + 1)
                .is_some_and(|n| n.starts_with("          ") && !n.trim().is_empty());
            assert!(same_line || next_line, "{sub}: `{}` has no description", t);
        }
    }
}

/// Every subcommand's `--help` ends with examples, and every example is a command line the
/// parser accepts (its flags exist and their values parse).
#[test]
fn every_help_has_examples_that_parse() {
    use clap::Parser;
    let subcommands = [
        "check", "fmt", "ground", "simulate", "discover", "explore", "compile", "plan", "validate",
        "sweep", "explain",
    ];
    for sub in subcommands {
        let (code, out, err) = tsc(&[sub, "--help"]);
        assert_eq!(code, 0, "{sub}: {err}");
        let (_, examples) = out
            .split_once("\nExamples:\n")
            .unwrap_or_else(|| panic!("{sub}: no examples in\n{out}"));
        let lines: Vec<&str> = examples.lines().filter(|l| !l.trim().is_empty()).collect();
        assert!(!lines.is_empty(), "{sub}");
        for l in lines {
            let words: Vec<&str> = l.split_whitespace().collect();
            assert_eq!(words[..2], ["tsc", sub], "{sub}: `{l}`");
            if let Err(e) = tsc::cli::Cli::try_parse_from(&words) {
                panic!("{sub}: `{l}` does not parse: {e}");
            }
        }
    }
}
