//! Runs last of `cargo test`'s test binaries (they run in the order of their names) and says,
//! where it cannot be missed, which tests passed without their checks because the PPDDL corpus
//! was not found, and how to run them. Its own harness: what it prints is not captured.

mod corpus;

fn main() {
    let dir = corpus::skipped_dir();
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return;
    };
    let mut skipped: Vec<(String, String)> = entries
        .flatten()
        .map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let why = std::fs::read_to_string(e.path()).unwrap_or_default();
            (name, why.trim().to_string())
        })
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    // Recorded by a run before the corpus was put in place: not skipped any more.
    if corpus::corpus_dir().join("ippc2006").is_dir() {
        return;
    }
    if skipped.is_empty() {
        return;
    }
    skipped.sort();
    let rule = "=".repeat(78);
    println!("\n{rule}");
    println!(
        "NOTICE: {} tests passed WITHOUT their PPDDL-corpus checks (skipped):",
        skipped.len()
    );
    for (name, why) in &skipped {
        println!("  {name}: {why}");
    }
    println!(
        "Put the corpus (the IPPC-2006 problems, `ippc2006/…`) at `{}`, or run\n  TSC_PPDDL_CORPUS=/path/to/ppddl cargo test",
        corpus::corpus_dir().display()
    );
    println!("{rule}\n");
}
