//! `tsc check` (for `.tw`) and `tsc simulate` through the built binary: exit codes, output
//! formats, determinism.

mod cli;
use cli::tsc;

#[test]
fn check_is_silent_and_exits_0_on_the_shipped_worlds() {
    let (code, out, err) = tsc(&[
        "check",
        "examples/treasure.tw",
        "examples/treasure-stock.tw",
        "examples/vault.tw",
        "stdlib/platform.tw",
        "stdlib/objects.tw",
    ]);
    assert_eq!((code, out.as_str(), err.as_str()), (0, "", ""));
}

/// A goal on what `observe` does not give back is a warning at `check`, at the goal, naming
/// what is missing, with the fix; `--deny-warnings` makes it an error.
#[test]
fn a_goal_the_observation_does_not_give_back_is_a_warning() {
    let w = "tests/fixtures/worlds/lever-unobserved.tw";
    let (code, out, err) = tsc(&["check", w]);
    assert_eq!((code, out.as_str()), (0, ""), "{err}");
    assert!(err.contains("W0205"), "{err}");
    assert!(err.contains("`d.closed`"), "{err}");
    assert!(err.contains("lever-unobserved.tw:"), "{err}");
    assert!(err.contains("observe it"), "{err}");
    let (code, _, _) = tsc(&["check", "--deny-warnings", w]);
    assert_eq!(code, 1);
}

/// A one-way trigger whose target `observe` does not give back, from a source that can change
/// back (a lever), is a warning at the coupling with the fix; observing the target, or a
/// source that never changes back (a bolt, `examples/treasure-stock.tw`), is clean.
#[test]
fn a_one_way_trigger_on_unobserved_state_is_a_warning() {
    let w = "tests/fixtures/unlearnable/oneway-unobserved.tw";
    let (code, _, err) = tsc(&["check", w]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains(
            "warning[W0605]: `door0.closed` follows `lever0.up` one way only, and the `observe` block does not give it back"
        ),
        "{err}"
    );
    assert!(err.contains("oneway-unobserved.tw:32:22"), "{err}");
    assert!(err.contains("door0_closed = door0.closed"), "{err}");
    // Only the lever's trigger: the bolt's two-way coupling is not one.
    assert_eq!(err.matches("W0605").count(), 1, "{err}");
    let text = std::fs::read_to_string(w).unwrap().replace(
        "    lever0_angle = lever0.angle\n",
        "    lever0_angle = lever0.angle\n    door0_closed = door0.closed\n",
    );
    let dir = std::env::temp_dir().join(format!("tsc-w0605-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let seen = dir.join("seen.tw");
    std::fs::write(&seen, text).unwrap();
    let (code, _, err) = tsc(&["check", seen.to_str().unwrap()]);
    assert_eq!((code, err.as_str()), (0, ""));
}

#[test]
fn check_reports_errors_with_file_line_column_and_exits_1() {
    let (code, _, err) = tsc(&["check", "tests/fixtures/tw/many_errors.tw"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("error[E0101]: unknown kind `treasre`"),
        "{err}"
    );
    assert!(
        err.contains("tests/fixtures/tw/many_errors.tw:16:14"),
        "{err}"
    );
    assert!(err.contains("help: did you mean `treasure`?"), "{err}");
}

#[test]
fn check_json_gives_one_object_per_diagnostic() {
    let (code, out, _) = tsc(&[
        "check",
        "--format",
        "json",
        "tests/fixtures/tw/many_errors.tw",
    ]);
    assert_eq!(code, 1);
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(lines.len() >= 6);
    for j in &lines {
        for k in ["file", "line", "column", "end", "level", "code", "message"] {
            assert!(j.get(k).is_some(), "{k} missing in {j}");
        }
    }
    assert_eq!(lines[0]["code"], "E0101");
    assert_eq!(lines[0]["line"], 16);
}

#[test]
fn usage_errors_exit_2() {
    assert_eq!(tsc(&["check"]).0, 2);
    assert_eq!(tsc(&["check", "README.md"]).0, 2);
    assert_eq!(
        tsc(&["simulate", "examples/treasure.tw", "--policy", "greedy"]).0,
        2
    );
    assert_eq!(
        tsc(&["simulate", "examples/treasure.tw", "--steps", "many"]).0,
        2
    );
}

#[test]
fn simulate_prints_a_table_and_is_deterministic() {
    let a = tsc(&[
        "simulate",
        "examples/treasure.tw",
        "--seed",
        "4",
        "--steps",
        "50",
    ]);
    let b = tsc(&[
        "simulate",
        "examples/treasure.tw",
        "--seed",
        "4",
        "--steps",
        "50",
    ]);
    let c = tsc(&[
        "simulate",
        "examples/treasure.tw",
        "--seed",
        "5",
        "--steps",
        "50",
    ]);
    assert_eq!(a.0, 0);
    assert_eq!(a, b, "same seed, same bytes");
    assert_ne!(a.1, c.1);
    let lines: Vec<&str> = a.1.lines().collect();
    assert_eq!(lines.len(), 52, "header, step 0, 50 steps");
    assert!(
        lines[0].contains("playerx") && lines[0].contains("gold_y"),
        "{}",
        lines[0]
    );
}

#[test]
fn simulate_json_lines_name_the_state_variables_in_order() {
    let (code, out, _) = tsc(&[
        "simulate",
        "examples/treasure.tw",
        "--steps",
        "3",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 4);
    let j: serde_json::Value = serde_json::from_str(lines[1]).unwrap();
    assert_eq!(j["step"], 1);
    assert!(j["primitive"].is_string());
    let pos = |k: &str| lines[1].find(&format!("\"{k}\"")).unwrap();
    assert!(pos("playerx") < pos("playery") && pos("playery") < pos("handle0_angle"));
    assert!(pos("bolt_locked") < pos("gold_x"));
    let j0: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
    assert!(j0["primitive"].is_null());
    assert_eq!(j0["state"]["key_x"], 1.0 / 14.0);
}

#[test]
fn simulate_follows_a_script_and_reports_its_faults() {
    let dir = std::env::temp_dir().join(format!("tsc-world-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("down.txt");
    std::fs::write(
        &good,
        "# down from home\ngo_down\ngo_down  # again\n\ngo_down\n",
    )
    .unwrap();
    let (code, out, _) = tsc(&[
        "simulate",
        "examples/treasure.tw",
        "--script",
        good.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    assert_eq!(out.lines().filter(|l| l.contains("go_down")).count(), 3);
    let bad = dir.join("bad.txt");
    std::fs::write(&bad, "go_down\ngo_dwon\n").unwrap();
    let (code, _, err) = tsc(&[
        "simulate",
        "examples/treasure.tw",
        "--script",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(
        err.contains("unknown primitive `go_dwon`") && err.contains(":2:1"),
        "{err}"
    );
    assert!(err.contains("did you mean `go_down`?"), "{err}");
    let blocked = dir.join("blocked.txt");
    std::fs::write(&blocked, "go_down\ninteract\n").unwrap();
    let (code, _, err) = tsc(&[
        "simulate",
        "examples/treasure.tw",
        "--script",
        blocked.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(
        err.contains("`interact` is not available at step 2"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn simulate_on_a_broken_world_gives_its_diagnostics() {
    let (code, _, err) = tsc(&["simulate", "tests/fixtures/tw/unknown_kind.tw"]);
    assert_eq!(code, 1);
    assert!(err.contains("E0101"), "{err}");
    let (code, _, err) = tsc(&["simulate", "stdlib/objects.tw"]);
    assert_eq!(code, 1);
    assert!(err.contains("is a module, not a world"), "{err}");
}

/// A short unknown name gets a suggestion when exactly one name is one edit away and shares a
/// character with it (`hh` → `h`), and none when several are (`x` among `h` and `d`).
#[test]
fn a_short_name_gets_a_suggestion_when_one_name_is_near() {
    let dir = std::env::temp_dir().join(format!("tsc-short-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let world = |source: &str| {
        format!(
            "use platform\nuse objects\nmap {{ cell 48  legend {{ '/' = wall  'L' = ladder  ' ' = open }}  rows {{ \"////L///\" \"/      /\" \"////////\" }} }}\nplace h: lever at (1, 1) {{ up = true }}\nplace d: door at (5, 1)\ncouple {source}.up -> d.closed\nstart {{ agent.x = 216  agent.y = 0 }}\ngoal !d.closed && agent.row == 0\nobserve {{ x = agent.x / width  y = agent.y / height  lever = h.angle  door = d.closed }}\n"
        )
    };
    let near = dir.join("near.tw");
    std::fs::write(&near, world("hh")).unwrap();
    let (code, _, err) = tsc(&["check", near.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("unknown object `hh`"), "{err}");
    assert!(err.contains("did you mean `h`?"), "{err}");
    let far = dir.join("far.tw");
    std::fs::write(&far, world("x")).unwrap();
    let (code, _, err) = tsc(&["check", far.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("unknown object `x`"), "{err}");
    assert!(!err.contains("did you mean"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `simulate`'s table names every variable in full, each value right-aligned under its name.
#[test]
fn simulate_columns_carry_whole_names_over_their_values() {
    let (code, out, err) = tsc(&["simulate", "examples/treasure-stock.tw", "--steps", "1"]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    let ends = |l: &str| -> Vec<usize> {
        let b = l.as_bytes();
        (0..b.len())
            .filter(|&i| b[i] != b' ' && (i + 1 == b.len() || b[i + 1] == b' '))
            .map(|i| i + 1)
            .collect()
    };
    assert!(lines[0].contains(" handle0_angle ") && lines[0].contains(" bolt_locked "));
    assert!(!lines[0].contains('…'), "{}", lines[0]);
    // Step 1's row: step, primitive, then one value per variable; the header: "step",
    // "primitive", then the names. The values end where their names do.
    let (head, row) = (ends(lines[0]), ends(lines[2]));
    assert_eq!(head.len(), row.len(), "{out}");
    assert_eq!(head[2..], row[2..], "{out}");
}

/// A start inside a wall is an error at the `start` block, naming the cell, for `check` and
/// for `plan` alike (which said only that discovery found no options).
#[test]
fn a_start_inside_a_wall_is_an_error_at_the_start() {
    let dir = std::env::temp_dir().join(format!("tsc-wall-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let w = dir.join("wall.tw");
    std::fs::write(
        &w,
        "use platform\nuse objects\nmap { cell 48  legend { '/' = wall  'L' = ladder  ' ' = open }  rows { \"////L///\" \"/      /\" \"////////\" } }\nplace d: door at (5, 1)\nstart { agent.x = 24  agent.y = 48 + round(normal(0, 2)) }\ngoal agent.row == 0\nobserve { x = agent.x / width  y = agent.y / height }\n",
    )
    .unwrap();
    let wall = w.to_str().unwrap();
    for cmd in ["check", "plan"] {
        let (code, _, err) = tsc(&[cmd, wall]);
        assert_eq!(code, 1, "{cmd}: {err}");
        assert!(err.contains("E0354"), "{cmd}: {err}");
        assert!(err.contains("inside a solid cell: (0, 1)"), "{cmd}: {err}");
        assert!(err.contains("wall.tw:5:7"), "{cmd}: {err}");
        assert!(!err.contains("no options"), "{cmd}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `;` may end every item, member, entry and statement: a world written with one after each
/// checks clean and runs step for step as the same text without them.
#[test]
fn a_semicolon_may_end_anything_and_changes_nothing() {
    let with = "tests/fixtures/semicolons/everywhere.tw";
    let text = std::fs::read_to_string(with).unwrap();
    assert!(text.matches(';').count() > 30);
    let dir = std::env::temp_dir().join(format!("tsc-semicolons-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let without = dir.join("without.tw");
    std::fs::write(&without, text.replace(';', "")).unwrap();
    let without = without.to_str().unwrap();
    let (code, out, err) = tsc(&["check", with, without]);
    assert_eq!((code, out.as_str(), err.as_str()), (0, "", ""));
    let run = |w: &str| {
        let (code, out, err) = tsc(&[
            "simulate", w, "--seed", "3", "--steps", "60", "--format", "json",
        ]);
        assert_eq!(code, 0, "{err}");
        out
    };
    let a = run(with);
    assert!(a.lines().count() >= 60, "{a}");
    assert_eq!(a, run(without));
}

/// A ladder whose foot stands on a solid tile (an `L` in the row the agent walks on) is a
/// warning at that map character: closed at both ends it leads nowhere, open at the top it
/// cuts the floor. The shipped worlds' ladders, which fill wall rows, are clean.
#[test]
fn a_ladder_standing_on_a_solid_tile_is_a_warning() {
    let lever = std::fs::read_to_string("examples/lever.tw").unwrap();
    let (r0, r1) = ("\"////L///\"", "\"/      /\"");
    assert!(lever.contains(r0) && lever.contains(r1));
    let dir = std::env::temp_dir().join(format!("tsc-w0305-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let check = |name: &str, with: (&str, &str)| {
        let p = dir.join(name);
        std::fs::write(&p, lever.replace(r0, with.0).replace(r1, with.1)).unwrap();
        let (code, _, err) = tsc(&["check", p.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
        let (denied, _, _) = tsc(&["check", "--deny-warnings", p.to_str().unwrap()]);
        assert_eq!(denied, 1);
        err
    };
    let line = lever.lines().position(|l| l.contains(r1)).unwrap() + 1;
    let nowhere = "\"/  L   /\"";
    let err = check("nowhere.tw", (r0, nowhere));
    assert!(
        err.contains("warning[W0305]: the ladder at column 3, row 1 leads nowhere"),
        "{err}"
    );
    let l = lever.lines().nth(line - 1).unwrap().replace(r1, nowhere);
    let at = format!("nowhere.tw:{line}:{}", l.find("/  L").unwrap() + 4);
    assert!(err.contains(&at), "{at}: {err}");
    assert!(err.contains("put the `L` in the wall row"), "{err}");
    let err = check("cut.tw", ("\"//L/L///\"", "\"/ L    /\""));
    assert!(
        err.contains("the ladder at column 2 stands on a solid tile in row 1"),
        "{err}"
    );
    assert_eq!(err.matches("W0305").count(), 1, "{err}");
    let (code, _, err) = tsc(&["check", "examples/lever.tw", "examples/treasure.tw"]);
    assert_eq!((code, err.as_str()), (0, ""));
}

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("tsc-twfmt-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `tsc fmt --check` passes on the shipped worlds and modules; on a file that would change it
/// names it and exits 1, leaving it alone; `--write` rewrites it, after which `--check` passes
/// and the world simulates as before.
#[test]
fn fmt_check_and_write_on_worlds() {
    let (code, out, err) = tsc(&[
        "fmt",
        "--check",
        "examples/treasure.tw",
        "examples/vault.tw",
        "examples/lever.tw",
        "stdlib/platform.tw",
        "stdlib/objects.tw",
    ]);
    assert_eq!((code, out.as_str(), err.as_str()), (0, "", ""));
    let d = scratch("write");
    let w = d.join("w.tw");
    let messy = std::fs::read_to_string("examples/lever.tw")
        .unwrap()
        .replace("\n    ", "\n  ")
        .replace(" = ", "=");
    std::fs::write(&w, &messy).unwrap();
    let ws = w.to_str().unwrap();
    let (code, out, _) = tsc(&["fmt", "--check", ws]);
    assert_eq!((code, out.trim()), (1, ws));
    assert_eq!(std::fs::read_to_string(&w).unwrap(), messy);
    let (code, printed, err) = tsc(&["fmt", ws]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        printed,
        std::fs::read_to_string("examples/lever.tw").unwrap()
    );
    let (code, _, err) = tsc(&["fmt", "--write", ws]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(&w).unwrap(), printed);
    assert_eq!(tsc(&["fmt", "--check", ws]).0, 0);
    let sim = |p: &str| tsc(&["simulate", p, "--seed", "3", "--steps", "50"]).1;
    assert_eq!(sim(ws), sim("examples/lever.tw"));
}

/// A world with a syntax error: the check's diagnostic (file, line, column), exit 1, and
/// `--write` leaves the file as it was. A file that is neither a world nor PPDDL is a usage
/// error; a PPDDL file with comments is printed but not rewritten (its printer drops them).
#[test]
fn fmt_of_broken_or_unknown_files() {
    let d = scratch("bad");
    let w = d.join("bad.tw");
    std::fs::write(&w, "use platform\nmap { cell }\n").unwrap();
    let ws = w.to_str().unwrap();
    let (code, _, err) = tsc(&["fmt", "--write", ws]);
    assert_eq!(code, 1);
    assert!(err.contains("E0001") && err.contains("bad.tw:2:"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&w).unwrap(),
        "use platform\nmap { cell }\n"
    );
    let t = d.join("notes.txt");
    std::fs::write(&t, "# notes\n").unwrap();
    let (code, _, err) = tsc(&["fmt", t.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    let p = d.join("d.ppddl");
    let text = "; a comment\n(define (domain d) (:requirements :strips) (:predicates (p)) (:action a :effect (p)))\n";
    std::fs::write(&p, text).unwrap();
    let (code, _, err) = tsc(&["fmt", "--write", p.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("comments"), "{err}");
    assert_eq!(std::fs::read_to_string(&p).unwrap(), text);
}

/// `tsc fmt -` formats standard input to standard output, as editors' format commands want.
#[test]
fn fmt_of_standard_input() {
    use std::io::Write;
    let run = |input: &str| {
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_tsc"))
            .args(["fmt", "-"])
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        child
            .stdin
            .take()
            .unwrap()
            .write_all(input.as_bytes())
            .unwrap();
        let out = child.wait_with_output().unwrap();
        (
            out.status.code().unwrap(),
            String::from_utf8(out.stdout).unwrap(),
            String::from_utf8(out.stderr).unwrap(),
        )
    };
    let lever = std::fs::read_to_string("examples/lever.tw").unwrap();
    let (code, out, err) = run(&lever.replace("\n    ", "\n "));
    assert_eq!((code, out.as_str()), (0, lever.as_str()), "{err}");
    let (code, out, err) = run("map {\n");
    assert_eq!((code, out.as_str()), (1, ""));
    assert!(err.contains("<stdin>:2:"), "{err}");
}
