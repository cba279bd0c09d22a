//! The fuzz corpus as a regression test: every input kept under `fuzz/corpus/TARGET` and
//! `fuzz/seeds/TARGET` (and every file the repo gives AFL++ as a start) goes through the fuzz
//! targets' bodies (`fuzz/src/lib.rs`, included here) without a panic. AFL++ itself runs in
//! `fuzz/run`; this needs no fuzzer.

#[allow(dead_code)]
#[path = "../fuzz/src/lib.rs"]
mod targets;

use std::path::{Path, PathBuf};

fn files(dir: &Path) -> Vec<PathBuf> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut out: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    out.sort();
    out
}

fn replay(target: &str, run: fn(&[u8]), extra: &[&str]) -> usize {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut inputs = files(&root.join("fuzz/corpus").join(target));
    inputs.extend(files(&root.join("fuzz/seeds").join(target)));
    for d in extra {
        inputs.extend(files(&root.join(d)));
    }
    for f in &inputs {
        let data = std::fs::read(f).unwrap();
        if std::panic::catch_unwind(|| run(&data)).is_err() {
            panic!("the {target} target panicked on {}", f.display());
        }
    }
    inputs.len()
}

#[test]
fn the_tw_corpus_does_not_panic() {
    let n = replay(
        "tw",
        targets::tw,
        &["examples", "stdlib", "tests/fixtures/tw"],
    );
    assert!(n > 20, "{n} inputs");
}

#[test]
fn the_ppddl_corpus_does_not_panic() {
    let n = replay(
        "ppddl",
        targets::ppddl,
        &[
            "tests/fixtures/ppddl",
            "tests/fixtures/ppddl/ok",
            "tests/fixtures/plan",
        ],
    );
    assert!(n > 20, "{n} inputs");
}

#[test]
fn the_experience_corpus_does_not_panic() {
    let n = replay("experience", targets::experience, &[]);
    assert!(n >= 2, "{n} inputs");
}

#[test]
fn the_plan_corpus_does_not_panic() {
    let n = replay("plan", targets::plan, &["tests/fixtures/plan"]);
    assert!(n >= 3, "{n} inputs");
}

/// The experience target's seeds are real experience: they read back.
#[test]
fn the_experience_seeds_are_read_as_experience() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for f in files(&root.join("fuzz/seeds/experience")) {
        let data = std::fs::read(&f).unwrap();
        let parts: Vec<String> = data
            .split(|&b| b == 0)
            .map(|p| String::from_utf8(p.to_vec()).unwrap())
            .collect();
        assert_eq!(parts.len(), 4, "{}", f.display());
        let exp = tsc::explore::io::read_texts(
            Path::new("seed"),
            &parts[0],
            &parts[1],
            &parts[2],
            &parts[3],
        );
        assert!(exp.is_ok(), "{}: {:?}", f.display(), exp.err());
    }
}
