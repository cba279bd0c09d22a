//! `tsc sweep` through the binary, on the two-floor fixture world (a few seeds, few rollouts).

mod cli;
use cli::tsc;

const WORLD: &str = "tests/fixtures/compile/vault.tw";

/// A row of the table (the summary lines start with the world and a colon).
fn is_row(line: &str) -> bool {
    line.strip_prefix(WORLD).is_some_and(|r| r.starts_with(' '))
}

/// The table's rows and summary with the two time columns (the last two of a row that ran)
/// taken out: what must not depend on the number of jobs.
fn without_times(stdout: &str) -> String {
    stdout
        .lines()
        .map(|l| {
            let cols: Vec<&str> = l.split_whitespace().collect();
            if is_row(l) && !l.contains("error:") && cols.len() > 2 {
                cols[..cols.len() - 2].join(" ")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn one_row_per_world_and_seed_in_order_whatever_the_jobs() {
    let args = |jobs: &'static str| {
        vec![
            "sweep",
            WORLD,
            WORLD,
            "--seeds",
            "0,2",
            "--rollouts",
            "3",
            "--refine",
            "1",
            "--jobs",
            jobs,
        ]
    };
    let (code1, out1, err1) = tsc(&args("1"));
    assert_eq!(code1, 0, "{err1}");
    let rows: Vec<&str> = out1.lines().filter(|l| is_row(l)).collect();
    assert_eq!(rows.len(), 4, "{out1}");
    let seeds: Vec<&str> = rows
        .iter()
        .map(|l| l.split_whitespace().nth(1).unwrap())
        .collect();
    assert_eq!(seeds, ["0", "2", "0", "2"], "{out1}");
    // A summary line per world and one overall.
    let summaries = out1.lines().filter(|l| l.contains("min success")).count();
    assert_eq!(summaries, 3, "{out1}");
    assert!(
        out1.lines().any(|l| l.starts_with("overall: 4 seeds")),
        "{out1}"
    );
    // One progress line per finished job on stderr.
    assert_eq!(
        err1.lines().filter(|l| l.starts_with('[')).count(),
        4,
        "{err1}"
    );
    let (code2, out2, err2) = tsc(&args("2"));
    assert_eq!(code2, 0, "{err2}");
    assert_eq!(without_times(&out1), without_times(&out2));
}

#[test]
fn json_has_rows_and_summary() {
    let (code, out, err) = tsc(&[
        "sweep",
        WORLD,
        "--seeds",
        "1",
        "--rollouts",
        "3",
        "--refine",
        "0",
        "--jobs",
        "1",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    let rows = v["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["seed"], 1);
    assert_eq!(rows[0]["ran"], true);
    assert_eq!(rows[0]["rollouts"], 3);
    let s = rows[0]["world_success_rate"].as_f64().unwrap();
    let p = rows[0]["model_goal_probability"].as_f64().unwrap();
    let gap = rows[0]["gap"].as_f64().unwrap();
    assert!((gap - (p - s).abs()).abs() < 1e-9);
    assert_eq!(v["summary"]["overall"]["seeds"], 1);
    assert_eq!(v["summary"]["overall"]["failures"], 0);
    assert_eq!(v["summary"]["worlds"][0]["world"], WORLD);
}

#[test]
fn a_bad_seed_spec_is_a_usage_error() {
    for spec in ["5-3", "x", "1,,2", "1,1"] {
        let (code, out, err) = tsc(&["sweep", WORLD, "--seeds", spec]);
        assert_eq!(code, 2, "{spec}: {err}");
        assert!(out.is_empty());
        assert!(err.contains("--seeds"), "{spec}: {err}");
    }
}

#[test]
fn a_bad_world_is_reported_with_its_place_before_any_work() {
    let dir = std::env::temp_dir().join(format!("tsc-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.tw");
    std::fs::write(
        &bad,
        "use platform\nuse objects\nmap { cell 48 legend { '/' = wall ' ' = open } rows { \"///\" \"/ /\" \"///\" } }\nplace g: nosuchkind at (1, 1)\nstart { agent.x = 72 agent.y = 48 }\ngoal agent.row == 1\nobserve { x = agent.x / width }\n",
    )
    .unwrap();
    let bad = bad.display().to_string();
    let (code, out, err) = tsc(&["sweep", WORLD, &bad, "--seeds", "0-1", "--jobs", "1"]);
    assert_eq!(code, 1, "{err}");
    assert!(out.is_empty(), "{out}");
    assert!(err.contains(&format!("{bad}:4:")), "{err}");
    assert!(err.contains("E0101"), "{err}");
    // No job ran.
    assert!(!err.lines().any(|l| l.starts_with('[')), "{err}");
    let (code, _, err) = tsc(&["sweep", "no/such/world.tw", "--seeds", "0"]);
    assert_eq!(code, 1);
    assert!(err.contains("no/such/world.tw"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_compile_error_is_a_row_not_an_abort() {
    let sealed = "tests/fixtures/worlds/sweep-sealed.tw";
    let (code, out, err) = tsc(&[
        "sweep",
        sealed,
        WORLD,
        "--seeds",
        "0",
        "--rollouts",
        "2",
        "--refine",
        "0",
        "--jobs",
        "2",
    ]);
    assert_eq!(code, 1, "{err}");
    let failed: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with(&format!("{sealed} ")))
        .collect();
    assert_eq!(failed.len(), 1, "{out}");
    assert!(
        failed[0].contains("error: exploration never reached the goal"),
        "{out}"
    );
    // The evidence under it, and the other world's row.
    assert!(out.contains("exploration never reached the goal"), "{out}");
    assert_eq!(out.lines().filter(|l| is_row(l)).count(), 1, "{out}");
    assert!(out.contains("overall: 2 seeds"), "{out}");
    assert!(out.contains("1 failures"), "{out}");
}
