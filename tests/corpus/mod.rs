//! Where the tests find the PPDDL corpus, which is not in the repository, and the record of
//! the tests that ran without it (`tests/zz_skipped_summary.rs` reports them at the end of
//! `cargo test`).

#![allow(dead_code)] // each test binary uses its own part

use std::path::PathBuf;

/// Where the corpus should be: the directory named by `TSC_PPDDL_CORPUS`, or `../shared/ppddl`.
pub fn corpus_dir() -> PathBuf {
    std::env::var_os("TSC_PPDDL_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/ppddl")))
}

/// [`corpus_dir`] when it holds an `ippc2006` folder; `None` otherwise, with a notice and a
/// record of the calling test as skipped ([`skipped`]).
pub fn corpus() -> Option<PathBuf> {
    let dir = corpus_dir();
    if dir.join("ippc2006").is_dir() {
        Some(dir)
    } else {
        skipped(&format!("the PPDDL corpus is not at `{}`", dir.display()));
        None
    }
}

/// Where skipped tests are recorded, one file each (removed by the summary that reports them).
pub fn skipped_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("skipped-tests")
}

/// Records the calling test (this binary's name and the test's thread name) as having passed
/// without its checks, and why; says so on stderr too (seen with `--nocapture`).
pub fn skipped(why: &str) {
    let test = std::thread::current()
        .name()
        .unwrap_or("main")
        .replace("::", "-");
    let binary = std::env::current_exe()
        .ok()
        .and_then(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .map(|s| s.rsplit_once('-').map_or(s.clone(), |(b, _)| b.to_string()))
        .unwrap_or_else(|| "tests".into());
    eprintln!("notice: {why}; skipping (set TSC_PPDDL_CORPUS)");
    let dir = skipped_dir();
    if std::fs::create_dir_all(&dir).is_ok() {
        let _ = std::fs::write(dir.join(format!("{binary}.{test}")), format!("{why}\n"));
    }
}
