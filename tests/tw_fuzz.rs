//! No byte string panics the front end: thousands of mutated worlds and random inputs go
//! through `check_source`; those that load are also simulated for a few hundred steps.

#[allow(dead_code)]
#[path = "../fuzz/src/lib.rs"]
mod targets;

use tsc::rng::{self, Rng};

const TOKENS: &[&str] = &[
    "{",
    "}",
    "(",
    ")",
    "\"",
    "'",
    ",",
    ".",
    "=",
    "==",
    "->",
    "=>",
    "!",
    "-",
    "+",
    "*",
    "/",
    "&&",
    "||",
    "<",
    ">=",
    "use",
    "map",
    "place",
    "kind",
    "primitive",
    "let",
    "couple",
    "set",
    "start",
    "goal",
    "observe",
    "gravity",
    "every",
    "step",
    "if",
    "else",
    "true",
    "false",
    "state",
    "param",
    "on",
    "when",
    "change",
    "interact",
    "once",
    "reverse",
    "available",
    "effect",
    "agent",
    "self",
    "x",
    "y",
    "move",
    "take",
    "consume",
    "at",
    "any_at",
    "solid",
    "empty",
    "uniform",
    "normal",
    "chance",
    "round",
    "0",
    "1",
    "-1",
    "48",
    "1e9",
    "999999999999",
    "\n",
    " ",
    "é",
    "🙂",
    "\t",
    "//",
    "ladder",
    "wall",
    "door0",
    "gold",
    "lever",
    "bolt",
];

fn seeds() -> Vec<String> {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut out = vec![];
    for dir in ["examples", "stdlib", "tests/fixtures/tw"] {
        let mut files: Vec<_> = std::fs::read_dir(format!("{root}/{dir}"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "tw"))
            .collect();
        files.sort();
        for f in files {
            out.push(std::fs::read_to_string(f).unwrap());
        }
    }
    out
}

fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut b: Vec<u8> = text.as_bytes().to_vec();
    let n = 1 + rng::below(rng, 4);
    for _ in 0..n {
        let len = b.len().max(1) as u64;
        let at = rng::below(rng, len) as usize;
        match rng::below(rng, 6) {
            0 => {
                let end = (at + rng::below(rng, 40) as usize).min(b.len());
                b.drain(at.min(b.len())..end);
            }
            1 | 2 => {
                let t = TOKENS[rng::below(rng, TOKENS.len() as u64) as usize];
                let at = at.min(b.len());
                b.splice(at..at, t.bytes());
            }
            3 => {
                let at = at.min(b.len());
                b.insert(at, rng::below(rng, 256) as u8);
            }
            4 => {
                // duplicate a chunk
                let end = (at + rng::below(rng, 80) as usize).min(b.len());
                let chunk: Vec<u8> = b[at.min(end)..end].to_vec();
                let to = (rng::below(rng, len) as usize).min(b.len());
                b.splice(to..to, chunk);
            }
            _ => {
                // replace a digit run with another number
                if let Some(i) = b[at.min(b.len())..].iter().position(u8::is_ascii_digit) {
                    let i = at + i;
                    let t = ["0", "99", "-3", "7", "100000", "13"][rng::below(rng, 6) as usize];
                    b.splice(i..i + 1, t.bytes());
                }
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// The fuzz target's body (`fuzz/src/lib.rs`): check, render, load, simulate 300 steps.
fn exercise(text: &str) {
    targets::tw(text.as_bytes());
}

fn run(text: &str) {
    let t = text.to_string();
    if std::panic::catch_unwind(|| exercise(&t)).is_err() {
        let path = std::env::temp_dir().join("tsc-fuzz-panic.tw");
        std::fs::write(&path, text).unwrap();
        panic!(
            "the front end panicked; input written to {}",
            path.display()
        );
    }
}

#[test]
fn mutated_worlds_do_not_panic() {
    let seeds = seeds();
    let mut rng = rng::seeded(2026);
    for i in 0..3000 {
        let s = &seeds[i % seeds.len()];
        run(&mutate(s, &mut rng));
    }
}

#[test]
fn random_bytes_and_pathological_inputs_do_not_panic() {
    let mut rng = rng::seeded(7);
    for _ in 0..1000 {
        let n = rng::below(&mut rng, 300) as usize;
        let bytes: Vec<u8> = (0..n).map(|_| rng::below(&mut rng, 256) as u8).collect();
        run(&String::from_utf8_lossy(&bytes));
        let toks: String = (0..n / 3)
            .map(|_| TOKENS[rng::below(&mut rng, TOKENS.len() as u64) as usize])
            .collect::<Vec<_>>()
            .join(" ");
        run(&toks);
    }
    run(&"(".repeat(100_000));
    run(&format!("goal {}true", "!".repeat(100_000)));
    run(&format!("goal {}1 == 1", "1 + ".repeat(100_000)));
    run(&format!("let a = {}", "-".repeat(50_000)));
    run("");
    run("\u{feff}use platform");
}
