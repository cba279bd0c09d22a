//! `tsc serve` and `tsc plan --server` on loopback: the IPPC protocol as mdpsim 2.2 and mGPT
//! speak it (`../shared/reference/ippc-protocol.md`). A client playing against the server
//! gets the rounds the local planner gets with the same seed; a client that breaks the
//! protocol loses its session while another is served at the same time.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

mod cli;
mod corpus;
use cli::tsc;

const ROADS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/fixtures/plan/roads.ppddl"
);

/// Starts `tsc serve ARGS --port 0`; gives the process, its address and its stdout.
fn serve(args: &[&str]) -> (Child, String, BufReader<std::process::ChildStdout>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_tsc"))
        .arg("serve")
        .args(args)
        .args(["--port", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("tsc serve starts");
    let mut out = BufReader::new(child.stdout.take().expect("its stdout"));
    let mut first = String::new();
    out.read_line(&mut first).expect("the serving line");
    let addr = first
        .split_whitespace()
        .find(|w| w.starts_with("127.0.0.1:"))
        .unwrap_or_else(|| panic!("no address in {first:?}"))
        .to_string();
    (child, addr, out)
}

/// The line `rounds: N of R reached the goal …` of `tsc plan`'s report.
fn rounds_line(out: &str) -> String {
    out.lines()
        .find(|l| l.starts_with("rounds:"))
        .unwrap_or_else(|| panic!("no rounds line in {out}"))
        .to_string()
}

fn same_rounds_as_local(files: &[&str], seed: &str) {
    let mut args: Vec<&str> = files.to_vec();
    args.extend([
        "--rounds",
        "30",
        "--turns",
        "200",
        "--seed",
        seed,
        "--sessions",
        "1",
    ]);
    let (mut child, addr, mut out) = serve(&args);
    let mut plan: Vec<&str> = vec!["plan"];
    plan.extend(files);
    plan.extend(["--seed", seed, "--server", &addr]);
    let (code, remote, err) = tsc(&plan);
    assert_eq!(code, 0, "{err}");
    let mut local: Vec<&str> = vec!["plan"];
    local.extend(files);
    local.extend(["--seed", seed, "--rounds", "30", "--turns", "200"]);
    let (code, here, err) = tsc(&local);
    assert_eq!(code, 0, "{err}");
    assert_eq!(rounds_line(&remote), rounds_line(&here));
    let mut summary = String::new();
    out.read_line(&mut summary).expect("the session's line");
    assert!(summary.contains("30 rounds"), "{summary}");
    assert!(child.wait().expect("the server ends").success());
    // What the server scored is what the client counted.
    let reached: usize = rounds_line(&here)
        .split_whitespace()
        .nth(1)
        .and_then(|n| n.parse().ok())
        .expect("a count");
    assert!(
        remote.contains(&format!("{reached} of 30 rounds reached the goal")),
        "{remote}"
    );
    assert!(
        summary.contains(&format!("{reached} reached the goal")),
        "{summary}"
    );
}

#[test]
fn a_client_gets_the_local_rounds_from_the_server() {
    for seed in ["0", "4"] {
        same_rounds_as_local(&[ROADS], seed);
    }
}

#[test]
fn corpus_problems_play_the_same_remotely() {
    let root = corpus::corpus_dir().join("ippc2006");
    if !root.is_dir() {
        corpus::skipped(&format!(
            "the IPPC-2006 corpus is not at `{}`",
            root.display()
        ));
        return;
    }
    let tire = root.join("tireworld");
    let (d, p) = (tire.join("domain.pddl"), tire.join("p01.pddl"));
    same_rounds_as_local(&[d.to_str().unwrap(), p.to_str().unwrap()], "1");
    // A problem file that holds its domain.
    let p = root.join("elevators").join("p01.pddl");
    same_rounds_as_local(&[p.to_str().unwrap()], "1");
}

fn send(s: &mut TcpStream, m: &str) {
    s.write_all(m.as_bytes()).unwrap();
    s.write_all(b"\n").unwrap();
}

/// Reads until the text holds `want` (or the connection ends).
fn read_until(s: &mut TcpStream, want: &str) -> String {
    let mut got = Vec::new();
    let mut buf = [0u8; 4096];
    while !String::from_utf8_lossy(&got).contains(want) {
        match s.read(&mut buf) {
            Ok(0) | Err(_) => break,
            Ok(n) => got.extend_from_slice(&buf[..n]),
        }
    }
    String::from_utf8_lossy(&got).into_owned()
}

#[test]
fn bad_clients_lose_their_session_and_a_good_one_is_served_meanwhile() {
    let dir = std::env::temp_dir().join(format!("tsc-ippc-log-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (mut child, addr, mut out) = serve(&[
        ROADS,
        "--rounds",
        "2",
        "--sessions",
        "5",
        "--log-dir",
        dir.to_str().unwrap(),
    ]);
    let connect = || {
        let s = TcpStream::connect(&addr).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
        s
    };
    // 1. Not XML at all, then gone.
    let mut a = connect();
    send(&mut a, "<?xml version=\"1.0\"?><session-request/>");
    // 2. An unknown problem: the protocol's answer.
    let mut b = connect();
    send(
        &mut b,
        "<session-request><name>b</name><problem>nope</problem></session-request>",
    );
    assert!(read_until(&mut b, "</error>").contains("<error>bad problem \"nope\"</error>"));
    // 3. A session started, then an unknown action, then a disabled one, then it vanishes.
    let mut c = connect();
    send(
        &mut c,
        "<session-request><name>c</name><problem>roads-1</problem></session-request>",
    );
    assert!(read_until(&mut c, "</session-init>").contains("<rounds>2</rounds>"));
    send(&mut c, "<round-request/>");
    assert!(read_until(&mut c, "</state>").contains("<predicate>at</predicate><term>a</term>"));
    send(
        &mut c,
        "<act><action><name>fly</name><term>a</term></action></act>",
    );
    let got = read_until(&mut c, "</end-round>");
    assert!(
        got.contains("<error>bad action \"(fly a)\"</error>"),
        "{got}"
    );
    send(&mut c, "<round-request/>");
    read_until(&mut c, "</state>");
    send(
        &mut c,
        "<act><action><name>drive</name><term>c</term><term>a</term></action></act>",
    );
    let got = read_until(&mut c, "</end-round>");
    assert!(
        got.contains("<error>bad action") || got.contains("<error>disabled action"),
        "{got}"
    );
    // 4. Meanwhile a well-behaved client plays both rounds.
    let (code, remote, err) = tsc(&["plan", ROADS, "--server", &addr]);
    assert_eq!(code, 0, "{err}");
    assert!(remote.contains("of 2 rounds reached the goal"), "{remote}");
    drop(c);
    // 5. Garbage where a round request is due.
    let mut e = connect();
    send(
        &mut e,
        "<session-request><name>e</name><problem>roads-1</problem></session-request>",
    );
    read_until(&mut e, "</session-init>");
    send(&mut e, "<hello/>");
    drop(a);
    drop(b);
    drop(e);
    let mut lines = Vec::new();
    for _ in 0..5 {
        let mut l = String::new();
        out.read_line(&mut l).unwrap();
        lines.push(l);
    }
    assert!(child.wait().unwrap().success());
    let all = lines.join("");
    assert!(
        all.contains("client `tsc`") && all.contains("2 rounds"),
        "{all}"
    );
    assert_eq!(all.matches("broken off").count(), 2, "{all}");
    let log = std::fs::read_to_string(dir.join("c-roads-1")).unwrap();
    assert!(
        log.contains("<error>bad action \"(fly a)\"</error>"),
        "{log}"
    );
    assert!(log.contains("<end-session>"), "{log}");
    assert!(std::fs::read_to_string(dir.join("tsc-roads-1"))
        .unwrap()
        .contains("<end-session>"));
}

/// A client that starts a round and then never answers: the session's time (here 2 s) ends
/// it, the server closes the connection and says so, and a client playing meanwhile is
/// served in full.
#[test]
fn a_silent_client_loses_its_session_when_the_time_is_spent() {
    let (mut child, addr, mut out) = serve(&[
        ROADS,
        "--rounds",
        "2",
        "--sessions",
        "2",
        "--time-limit",
        "2",
    ]);
    let mut silent = TcpStream::connect(&addr).unwrap();
    silent
        .set_read_timeout(Some(Duration::from_secs(30)))
        .unwrap();
    send(
        &mut silent,
        "<session-request><name>silent</name><problem>roads-1</problem></session-request>",
    );
    read_until(&mut silent, "</session-init>");
    send(&mut silent, "<round-request/>");
    read_until(&mut silent, "</state>");
    let t0 = std::time::Instant::now();
    // Meanwhile a well-behaved client plays both rounds.
    let (code, remote, err) = tsc(&["plan", ROADS, "--server", &addr]);
    assert_eq!(code, 0, "{err}");
    assert!(
        remote.contains("2 of 2 rounds reached the goal"),
        "{remote}"
    );
    // The silent one: the server closes its connection once the session's time is spent.
    let mut rest = Vec::new();
    let _ = silent.read_to_end(&mut rest);
    let waited = t0.elapsed();
    assert!(
        waited >= Duration::from_millis(1500) && waited < Duration::from_secs(20),
        "closed after {waited:?}"
    );
    let mut lines = String::new();
    for _ in 0..2 {
        out.read_line(&mut lines).unwrap();
    }
    assert!(child.wait().unwrap().success());
    assert!(
        lines.contains("client `silent`") && lines.contains("broken off"),
        "{lines}"
    );
    assert!(
        lines.contains("client `tsc`") && lines.contains("complete"),
        "{lines}"
    );
}

/// `tsc serve WORLD.tw`: the rounds run in the world. A client given the domain and problem of
/// `tsc compile WORLD --seed S` plays them; each action runs its option in the simulator, so a
/// round's reward is minus the primitive steps its options took: whole numbers (the model's
/// outcomes carry mean rewards, such as -16.37).
#[test]
fn a_world_is_served_and_its_rounds_run_in_the_world() {
    let dir = std::env::temp_dir().join(format!("tsc-serve-world-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let domain = dir.join("lever.ppddl");
    let d = domain.to_str().expect("a UTF-8 path");
    let (code, _, err) = tsc(&[
        "compile",
        "examples/lever.tw",
        "--seed",
        "2",
        "--quiet",
        "-o",
        d,
    ]);
    assert_eq!(code, 0, "{err}");
    let problem = dir.join("lever.problem.ppddl");
    let (mut child, addr, mut out) = serve(&[
        "examples/lever.tw",
        "--seed",
        "2",
        "--rounds",
        "6",
        "--sessions",
        "1",
    ]);
    let p = problem.to_str().expect("a UTF-8 path");
    let (code, remote, err) = tsc(&["plan", d, p, "--server", &addr]);
    assert_eq!(code, 0, "{err}");
    let line = remote
        .lines()
        .find(|l| l.starts_with("server "))
        .unwrap_or_else(|| panic!("no server line in {remote}"));
    assert!(line.contains("6 of 6 rounds reached the goal"), "{line}");
    let avg: f64 = line
        .rsplit("metric average ")
        .next()
        .and_then(|x| x.trim().parse().ok())
        .unwrap_or_else(|| panic!("no metric in {line}"));
    let total = avg * 6.0;
    // The average is printed to three decimals.
    assert!(avg < 0.0 && (total - total.round()).abs() < 0.01, "{line}");
    let mut summary = String::new();
    out.read_line(&mut summary).expect("the session's line");
    assert!(summary.contains("6 reached the goal"), "{summary}");
    assert!(child.wait().expect("the server ends").success());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn serve_refuses_a_world_among_ppddl_and_a_bad_time_limit() {
    let (code, _, err) = tsc(&["serve", "examples/treasure.tw", ROADS]);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = tsc(&["serve", ROADS, "--time-limit", "0"]);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = tsc(&["plan", ROADS, "--server", "127.0.0.1:1"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("cannot connect"), "{err}");
}

/// 8 clients × 30 rounds at once on one server: every session completes, every round is
/// logged and scored.
#[test]
fn eight_clients_at_once_are_all_served_and_logged() {
    let dir = std::env::temp_dir().join(format!("tsc-ippc-load-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (mut child, addr, mut out) = serve(&[
        ROADS,
        "--rounds",
        "30",
        "--sessions",
        "8",
        "--seed",
        "2",
        "--log-dir",
        dir.to_str().unwrap(),
    ]);
    let clients: Vec<_> = (1..=8)
        .map(|k| {
            Command::new(env!("CARGO_BIN_EXE_tsc"))
                .args(["plan", ROADS, "--server", &addr, "--client-name"])
                .arg(format!("c{k}"))
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .expect("a client starts")
        })
        .collect();
    let mut reached_total = 0usize;
    for c in clients {
        let o = c.wait_with_output().expect("the client ends");
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        assert!(
            o.status.success(),
            "{text}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let line = text
            .lines()
            .find(|l| l.starts_with("server "))
            .unwrap_or_else(|| panic!("no score in {text}"));
        assert!(line.contains("of 30 rounds reached the goal"), "{line}");
        let n: usize = line
            .split(": ")
            .nth(1)
            .and_then(|t| t.split_whitespace().next())
            .and_then(|t| t.parse().ok())
            .expect("a count");
        reached_total += n;
    }
    let mut lines = String::new();
    for _ in 0..8 {
        out.read_line(&mut lines).unwrap();
    }
    assert!(child.wait().unwrap().success());
    assert_eq!(lines.matches("; complete").count(), 8, "{lines}");
    let mut logged = 0usize;
    for k in 1..=8 {
        let log = std::fs::read_to_string(dir.join(format!("c{k}-roads-1"))).unwrap();
        assert_eq!(log.matches("<end-round>").count(), 30, "c{k}");
        assert_eq!(log.matches("<end-session>").count(), 1, "c{k}");
        logged += log.matches("<goal-reached/>").count();
    }
    // What the clients were told is what the logs hold.
    assert_eq!(logged, reached_total);
    assert!(reached_total > 8 * 20, "{reached_total} of 240");
}
