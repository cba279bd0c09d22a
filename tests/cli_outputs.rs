//! Nothing lost on failure (issue 11): every file a failing `tsc` run was asked to write is
//! left byte for byte as it was, and no temporary is left beside it; bad output paths are
//! refused before any work.

mod cli;
use cli::tsc;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsc-cli-outputs-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every file under `dir` (recursively) with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut m = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                m.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    m
}

const ROADS_DOMAIN: &str = "(define (domain roads)
  (:requirements :typing :probabilistic-effects)
  (:types town)
  (:predicates (at ?t - town) (road ?from ?to - town))
  (:action drive
    :parameters (?from ?to - town)
    :precondition (and (at ?from) (road ?from ?to))
    :effect (probabilistic 9/10 (and (not (at ?from)) (at ?to)))))
";

/// A goal no action reaches: `tsc plan` exits 1.
const UNSOLVABLE: &str = "(define (problem stuck)
  (:domain roads)
  (:objects a c - town)
  (:init (at a))
  (:goal (at c)))
";

#[test]
fn failing_commands_leave_existing_outputs_byte_identical() {
    let d = scratch("keep");
    let p = |n: &str| d.join(n).display().to_string();
    std::fs::write(d.join("domain.pddl"), ROADS_DOMAIN).unwrap();
    std::fs::write(d.join("stuck.pddl"), UNSOLVABLE).unwrap();
    std::fs::write(d.join("bad.tw"), "use platform\nmap {\n").unwrap();
    let world = "examples/treasure.tw";
    // Each failing command, with the outputs it names (made to exist first, except the
    // directories, which hold a file of their own).
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        (
            vec![
                "plan".into(),
                p("domain.pddl"),
                p("stuck.pddl"),
                "--save-plan".into(),
                p("keep.plan"),
                "--emit-policy".into(),
                p("keep.dot"),
            ],
            vec!["keep.plan", "keep.dot"],
        ),
        (
            vec![
                "compile".into(),
                world.into(),
                "-o".into(),
                p("keep.ppddl"),
                "--problem".into(),
                p("keep.plan/p.ppddl"),
            ],
            vec!["keep.ppddl", "keep.plan"],
        ),
        (
            vec![
                "compile".into(),
                world.into(),
                "-o".into(),
                p("keep.ppddl"),
                "--problem".into(),
                "/proc/p.ppddl".into(),
            ],
            vec!["keep.ppddl"],
        ),
        (
            // The experience's name is taken by a file: the domain must not be written either.
            vec![
                "compile".into(),
                world.into(),
                "-o".into(),
                p("keep.ppddl"),
                "--emit".into(),
                "report,experience".into(),
            ],
            vec![
                "keep.ppddl",
                "keep.problem.ppddl",
                "keep.ppddl.report.json",
                "keep.ppddl.experience",
            ],
        ),
        (
            vec![
                "compile".into(),
                p("bad.tw"),
                "-o".into(),
                p("keep.ppddl"),
                "--emit".into(),
                "options".into(),
            ],
            vec!["keep.ppddl", "keep.problem.ppddl", "keep.ppddl.options"],
        ),
        (
            vec![
                "plan".into(),
                p("bad.tw"),
                "--trace".into(),
                p("keep.jsonl"),
                "--save-plan".into(),
                p("keep.plan"),
            ],
            vec!["keep.jsonl", "keep.plan"],
        ),
        (
            vec![
                "plan".into(),
                world.into(),
                "--trace".into(),
                p("keep.jsonl"),
                "--save-plan".into(),
                p("none/keep.plan"),
            ],
            vec!["keep.jsonl"],
        ),
        (
            vec!["explore".into(), p("bad.tw"), "-o".into(), p("keep.plan")],
            vec!["keep.plan"],
        ),
    ];
    for (k, (args, outputs)) in cases.iter().enumerate() {
        for (i, o) in outputs.iter().enumerate() {
            let path = d.join(o);
            if path.is_dir() {
                continue;
            }
            // Content of its own per case and file, not empty.
            std::fs::write(&path, format!("case {k} file {i}: keep me\n")).unwrap();
        }
        let before = snapshot(&d);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, out, err) = tsc(&args);
        assert_ne!(code, 0, "{args:?} succeeded: {out}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(
            err.contains("error") || err.contains("was not written"),
            "{args:?}: {err}"
        );
        let after = snapshot(&d);
        assert_eq!(
            before.keys().collect::<Vec<_>>(),
            after.keys().collect::<Vec<_>>(),
            "{args:?}: files appeared or went: {err}"
        );
        for (f, bytes) in &before {
            assert!(
                after[f] == *bytes,
                "{args:?} changed {}: {err}",
                f.display()
            );
        }
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_foreign_directory_is_not_replaced_by_an_experience() {
    let d = scratch("dir");
    let exp = d.join("d.ppddl.experience");
    std::fs::create_dir(&exp).unwrap();
    std::fs::write(exp.join("mine.txt"), "mine").unwrap();
    let (code, _, err) = tsc(&[
        "compile",
        "examples/treasure.tw",
        "-o",
        &d.join("d.ppddl").display().to_string(),
        "--emit",
        "experience",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("not written by tsc"), "{err}");
    assert!(!d.join("d.ppddl").exists());
    let (code, _, err) = tsc(&[
        "explore",
        "examples/treasure.tw",
        "-o",
        &exp.display().to_string(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(
        std::fs::read_to_string(exp.join("mine.txt")).unwrap(),
        "mine"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn an_experience_directory_is_replaced_whole() {
    let d = scratch("replace");
    let exp = d.join("exp");
    let out = exp.display().to_string();
    let run = |seed: &str| {
        let (code, _, err) = tsc(&[
            "explore",
            "examples/treasure.tw",
            "--episodes",
            "2",
            "--seed",
            seed,
            "-o",
            &out,
        ]);
        assert_eq!(code, 0, "{err}");
        std::fs::read(exp.join("transitions.csv")).unwrap()
    };
    let first = run("1");
    std::fs::write(exp.join("stray.txt"), "left from before").unwrap();
    let second = run("2");
    assert_ne!(first, second);
    assert!(
        !exp.join("stray.txt").exists(),
        "the old directory is replaced, not merged"
    );
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        1,
        "no temporary is left"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_output_paths_are_refused_before_the_work() {
    let d = scratch("early");
    for (out, says) in [
        (d.join("no/such/dir/d.ppddl"), "does not exist"),
        (d.clone(), "it is a directory"),
    ] {
        let (code, _, err) = tsc(&[
            "compile",
            "examples/vault.tw",
            "-o",
            &out.display().to_string(),
        ]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains(says), "{err}");
        assert!(!err.contains("compiled"), "the compile ran: {err}");
    }
    // The refusals come before the work: no compile ran (it reports on stderr).
    std::fs::remove_dir_all(&d).ok();
}

/// Progress, piped: one line per finished stage on stderr (compile's stages, a PPDDL plan's
/// search and rounds, the refinement's probes, the rollouts), none under `--quiet`; stdout and the outputs are the
/// same either way.
#[test]
fn progress_is_one_line_a_stage_when_piped_and_none_when_quiet() {
    let dir = scratch("progress");
    let d = dir.join("d.ppddl");
    let d = d.to_str().unwrap();
    let (code, _, err) = tsc(&["compile", "examples/lever.tw", "-o", d]);
    assert_eq!(code, 0, "{err}");
    for stage in ["discover: ", "explore: ", "preconditions: ", "emit: "] {
        let n = err.lines().filter(|l| l.starts_with(stage)).count();
        assert_eq!(n, 1, "{stage}: {err}");
    }
    let loud = std::fs::read(d).unwrap();
    let (code, _, quiet) = tsc(&["--quiet", "compile", "examples/lever.tw", "-o", d]);
    assert_eq!(code, 0, "{quiet}");
    assert!(!quiet.contains("preconditions: "), "{quiet}");
    assert!(quiet.starts_with("compiled `examples/lever.tw`"), "{quiet}");
    assert_eq!(std::fs::read(d).unwrap(), loud);
    let problem = dir.join("d.problem.ppddl");
    let (code, _, err) = tsc(&["plan", d, problem.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(err.lines().any(|l| l.starts_with("search: ")), "{err}");
    assert!(
        err.lines().any(|l| l.starts_with("rounds: 30 in ")),
        "{err}"
    );
    let run = |quiet: bool| {
        let mut args = vec![
            "plan",
            "examples/lever.tw",
            "--rollouts",
            "5",
            "--refine",
            "1",
        ];
        if quiet {
            args.push("--quiet");
        }
        tsc(&args)
    };
    let (code, out, err) = run(false);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.lines().any(|l| l.starts_with("probe 0: 59 in ")),
        "{err}"
    );
    assert!(
        err.lines().any(|l| l.starts_with("rollouts: 5 in ")),
        "{err}"
    );
    let (code, out_quiet, err) = run(true);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("rollouts: "), "{err}");
    // The same report but for the seconds.
    let timeless = |s: &str| -> Vec<String> {
        s.lines()
            .filter(|l| !l.starts_with("time: "))
            .map(String::from)
            .collect()
    };
    assert_eq!(timeless(&out), timeless(&out_quiet));
}
