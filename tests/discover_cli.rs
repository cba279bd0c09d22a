//! `tsc discover`, `tsc explore` and `tsc simulate --options` through the built binary.

use std::path::PathBuf;
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn tsc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tsc"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("tsc runs")
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsc-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn discover_prints_the_papers_options() {
    let o = tsc(&["discover", "examples/treasure.tw", "--seed", "1"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}{err}");
    assert!(
        out.starts_with("11 options in `examples/treasure.tw`"),
        "{out}"
    );
    for l in [
        "(go_up, {})",
        "(go_left, go_up)",
        "(go_right, interact)",
        "(interact, {})",
    ] {
        assert!(out.contains(l), "{l} missing:\n{out}");
    }
    // deterministic
    assert_eq!(
        tsc(&["discover", "examples/treasure.tw", "--seed", "1"]).stdout,
        o.stdout
    );
}

#[test]
fn discover_json_has_the_issue_fields() {
    let o = tsc(&[
        "discover",
        "examples/treasure.tw",
        "--format",
        "json",
        "--episodes",
        "20",
        "--steps",
        "500",
        "--seed",
        "3",
    ]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["world"], "examples/treasure.tw");
    assert_eq!(
        (
            v["seed"].as_u64(),
            v["episodes"].as_u64(),
            v["steps"].as_u64()
        ),
        (Some(3), Some(20), Some(500))
    );
    let opts = v["options"].as_array().unwrap();
    assert!(!opts.is_empty());
    for o in opts {
        assert!(o["primitive"].is_string());
        assert!(o["until"].is_string() || o["until"].is_null());
        assert!(o["found"].as_u64().unwrap() >= 1);
        assert!(o["first_step"].as_u64().unwrap() >= 1);
    }
    assert!(v["primitive_steps"].as_u64().unwrap() <= 20 * 500);
}

/// Without `--batches 1`, a budget that never reaches the goal is explored again, up to four
/// batches: 600 options on the Treasure Game never hold the gold at home.
#[test]
fn explore_goes_on_in_batches_while_the_goal_is_not_reached() {
    let dir = tmp("explore-batches");
    let o = tsc(&[
        "explore",
        "examples/treasure.tw",
        "--episodes",
        "3",
        "--options-per-episode",
        "200",
        "--strategy",
        "uniform",
        "-o",
        dir.to_str().unwrap(),
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}{err}");
    let e = tsc::explore::read_dir(&dir).unwrap();
    assert!(e.transitions.iter().all(|t| !t.goal));
    assert_eq!((e.transitions.len(), e.starts.len()), (2400, 12));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn explore_writes_experience_that_reads_back() {
    let dir = tmp("explore");
    let d = dir.to_str().unwrap();
    let o = tsc(&[
        "explore",
        "examples/treasure.tw",
        "--episodes",
        "3",
        "--options-per-episode",
        "200",
        "--seed",
        "2",
        "--batches",
        "1",
        "--strategy",
        "uniform",
        "-o",
        d,
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}{err}");
    assert!(out.starts_with("600 transitions"), "{out}");
    let e = tsc::explore::read_dir(&dir).unwrap();
    assert_eq!((e.transitions.len(), e.starts.len(), e.seed), (600, 3, 2));
    assert_eq!(e.variables.len(), 9);
    let header = std::fs::read_to_string(dir.join("transitions.csv")).unwrap();
    let header = header.lines().next().unwrap();
    assert!(
        header.starts_with("episode,step,option,option_name,reward,goal,s_playerx,"),
        "{header}"
    );
    // the same seed writes the same bytes
    let dir2 = tmp("explore2");
    let o = tsc(&[
        "explore",
        "examples/treasure.tw",
        "--episodes",
        "3",
        "--options-per-episode",
        "200",
        "--seed",
        "2",
        "--batches",
        "1",
        "--strategy",
        "uniform",
        "-o",
        dir2.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    for f in [
        "run.json",
        "transitions.csv",
        "initiation.csv",
        "starts.csv",
    ] {
        assert_eq!(
            std::fs::read(dir.join(f)).unwrap(),
            std::fs::read(dir2.join(f)).unwrap(),
            "{f}"
        );
    }
    let _ = std::fs::remove_dir_all(dir);
    let _ = std::fs::remove_dir_all(dir2);
}

#[test]
fn explore_with_a_bad_option_list_reports_it() {
    let dir = tmp("bad-list");
    std::fs::create_dir_all(&dir).unwrap();
    let list = dir.join("bad.options");
    std::fs::write(&list, "(go_up, {})\n(go_lfet, go_up)\n").unwrap();
    let o = tsc(&[
        "explore",
        "examples/treasure.tw",
        "--options",
        list.to_str().unwrap(),
        "-o",
        dir.join("out").to_str().unwrap(),
    ]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.contains("unknown primitive `go_lfet`") && err.contains(":2:2"),
        "{err}"
    );
    assert!(err.contains("did you mean `go_left`?"), "{err}");
    assert!(!dir.join("out").exists());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn simulate_runs_the_papers_plan() {
    // with the sure flips the plan always reaches the goal
    let o = tsc(&[
        "simulate",
        "tests/fixtures/worlds/treasure-sure-flip.tw",
        "--options",
        "examples/plans/paper.options",
        "--seed",
        "5",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}{err}");
    assert!(out.contains("all 33 options ran"), "{out}");
    assert!(out.trim_end().ends_with("the goal holds"), "{out}");
    let o = tsc(&[
        "simulate",
        "tests/fixtures/worlds/treasure-sure-flip.tw",
        "--options",
        "examples/plans/paper.options",
        "--seed",
        "5",
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["goal"], true);
    assert_eq!(v["options"].as_array().unwrap().len(), 33);
    assert!(v["state"]["playerx"].is_number());
}

#[test]
fn a_missing_world_is_an_error_not_a_panic() {
    let o = tsc(&["discover", "no/such/world.tw"]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.contains("no/such/world.tw") && !err.contains("panicked"),
        "{err}"
    );
}

#[test]
fn simulate_counts_successes_over_many_runs() {
    let o = tsc(&[
        "simulate",
        "examples/treasure.tw",
        "--options",
        "examples/plans/paper.options",
        "--runs",
        "200",
        "--format",
        "json",
    ]);
    // Some runs fail (a flip fails with probability 0.2); a rate was measured and some runs
    // reached the goal, so the exit code is 0.
    assert_eq!(o.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (runs, ok) = (
        v["runs"].as_u64().unwrap(),
        v["successes"].as_u64().unwrap(),
    );
    assert_eq!(runs, 200);
    assert!((60..=140).contains(&ok), "{v}");
    let broke: u64 = v["broke_at"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["runs"].as_u64().unwrap())
        .sum();
    assert!(broke <= runs - ok, "{v}");
}

/// `--runs N` exits 1 only when no run reached the goal, and 0 runs is a usage error.
#[test]
fn simulate_runs_exit_1_only_when_no_run_reached_the_goal() {
    let dir = tmp("runs-exit");
    std::fs::create_dir_all(&dir).unwrap();
    let first = dir.join("first.options");
    let plan = std::fs::read_to_string("examples/plans/paper.options").unwrap();
    let line = plan
        .lines()
        .find(|l| l.trim_start().starts_with('('))
        .unwrap();
    std::fs::write(&first, format!("{line}\n")).unwrap();
    let o = tsc(&[
        "simulate",
        "examples/treasure.tw",
        "--options",
        first.to_str().unwrap(),
        "--runs",
        "5",
    ]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    assert!(out.contains("the goal held in 0 of 5 runs"), "{out}");
    let o = tsc(&[
        "simulate",
        "examples/treasure.tw",
        "--options",
        "examples/plans/paper.options",
        "--runs",
        "0",
    ]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--runs"), "{err}");
}

#[test]
fn bad_explore_flags_are_errors() {
    let dir = tmp("bad-flags");
    let o = tsc(&[
        "explore",
        "examples/treasure.tw",
        "--change-tolerance",
        "NaN",
        "-o",
        dir.to_str().unwrap(),
    ]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains("`--change-tolerance NaN`"), "{err}");
    // an output path that is a file
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("file");
    std::fs::write(&file, "x").unwrap();
    let o = tsc(&[
        "explore",
        "examples/treasure.tw",
        "--episodes",
        "1",
        "--options-per-episode",
        "5",
        "-o",
        file.to_str().unwrap(),
    ]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.contains("cannot write") && !err.contains("panicked"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_world_that_does_not_check_gets_its_diagnostics() {
    let dir = tmp("bad-world");
    std::fs::create_dir_all(&dir).unwrap();
    let w = dir.join("bad.tw");
    let good = std::fs::read_to_string(root().join("examples/treasure.tw")).unwrap();
    let bad = good.replacen("lever at (1, 1)", "levr at (1, 1)", 1);
    assert_ne!(good, bad);
    let line = bad[..bad.find("levr").unwrap()].matches('\n').count() + 1;
    std::fs::write(&w, bad).unwrap();
    for cmd in [
        vec!["discover", w.to_str().unwrap()],
        vec![
            "explore",
            w.to_str().unwrap(),
            "-o",
            dir.join("out").to_str().unwrap(),
        ],
        vec![
            "simulate",
            w.to_str().unwrap(),
            "--options",
            "examples/plans/paper.options",
        ],
    ] {
        let o = tsc(&cmd);
        let (out, err) = text(&o);
        assert_eq!(o.status.code(), Some(1), "{cmd:?}\n{out}{err}");
        assert!(err.contains(&format!("bad.tw:{line}:")), "{cmd:?}\n{err}");
        assert!(err.contains("`levr`"), "{cmd:?}\n{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!dir.join("out").exists());
    let _ = std::fs::remove_dir_all(dir);
}
