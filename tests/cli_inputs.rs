//! Wrong diagnoses of issue 11: a forgotten plan file, a world where PPDDL is expected (and
//! PPDDL where a world is), an empty world, a PPDDL file without an extension.

mod cli;
use cli::tsc;
use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsc-cli-inputs-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

const ROADS: &str = "tests/fixtures/plan/roads.ppddl";
const DOMAIN: &str = "tests/fixtures/ppddl/ok/rooms-domain.ppddl";
const PROBLEM: &str = "tests/fixtures/ppddl/ok/rooms-problem.ppddl";

#[test]
fn validate_without_the_plan_says_the_plan_is_missing() {
    let (code, _, err) = tsc(&["validate", DOMAIN, PROBLEM]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("the plan file is missing"), "{err}");
    assert!(err.contains("rooms-problem.ppddl"), "{err}");
    assert!(!err.contains("no problem"), "{err}");
    // A world in the plan's place, too.
    let (code, _, err) = tsc(&["validate", ROADS, "examples/treasure.tw"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is a `.tw` world, not a plan"), "{err}");
}

#[test]
fn a_world_where_ppddl_is_expected_is_named_as_such() {
    for args in [
        vec!["plan", "examples/treasure.tw", "examples/vault.tw"],
        vec!["plan", DOMAIN, "examples/treasure.tw"],
        vec!["ground", DOMAIN, "examples/treasure.tw"],
        vec![
            "validate",
            "examples/treasure.tw",
            PROBLEM,
            "tests/fixtures/plan/roads.plan",
        ],
    ] {
        let (code, _, err) = tsc(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains("is a `.tw` world, not PPDDL"),
            "{args:?}: {err}"
        );
        assert!(!err.contains("unexpected"), "{args:?}: {err}");
    }
}

#[test]
fn ppddl_where_a_world_is_expected_is_named_as_such() {
    for args in [
        vec!["compile", ROADS],
        vec!["simulate", ROADS],
        vec!["discover", ROADS],
        vec!["explore", ROADS, "-o", "/tmp/never-written"],
        vec!["sweep", ROADS, "--seeds", "0"],
    ] {
        let (code, _, err) = tsc(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("is PPDDL, not a world"), "{args:?}: {err}");
    }
}

#[test]
fn an_empty_world_is_an_error_at_its_start() {
    let d = scratch("empty");
    for (name, text) in [("empty.tw", ""), ("comments.tw", "// nothing yet\n\n")] {
        let f = d.join(name);
        std::fs::write(&f, text).unwrap();
        let (code, _, err) = tsc(&["check", &f.display().to_string()]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("error[E0007]"), "{err}");
        assert!(err.contains(&format!("{name}:1:1")), "{err}");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn ppddl_without_an_extension_is_checked_as_ppddl() {
    let d = scratch("noext");
    let f = d.join("domain");
    std::fs::write(&f, std::fs::read(ROADS).unwrap()).unwrap();
    let (code, out, err) = tsc(&["check", &f.display().to_string()]);
    assert_eq!((code, out.as_str(), err.as_str()), (0, "", ""));
    let bad = d.join("broken");
    std::fs::write(&bad, "; a comment\n(define (domain x) (:predicates (p))\n  (:action a :parameters () :precondition (q) :effect (p)))\n").unwrap();
    let (code, _, err) = tsc(&["check", &bad.display().to_string()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("broken:3:44"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}
