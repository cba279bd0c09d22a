//! The registry of diagnostic codes (`src/codes.rs`), the codes the sources use, and
//! `docs/errors.md` stay in step; `tsc explain` prints an entry.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Every `"E0123"` / `"W0123"` string literal outside `#[cfg(test)]` modules and the
/// registry itself, with the file it is in.
fn codes_in_sources() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    files.sort();
    let mut out = Vec::new();
    for f in files {
        if f.ends_with("codes.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        // Unit tests below `#[cfg(test)]` may name codes they expect; they are not uses.
        let text = match text.find("#[cfg(test)]") {
            Some(k) => &text[..k],
            None => &text[..],
        };
        let b = text.as_bytes();
        for i in 0..b.len().saturating_sub(6) {
            if b[i] == b'"'
                && (b[i + 1] == b'E' || b[i + 1] == b'W')
                && b[i + 2..i + 6].iter().all(u8::is_ascii_digit)
                && b[i + 6] == b'"'
            {
                out.push((text[i + 1..i + 6].to_string(), f.display().to_string()));
            }
        }
    }
    out
}

#[test]
fn every_code_the_sources_use_is_in_the_registry_and_every_entry_is_used() {
    let used = codes_in_sources();
    assert!(used.len() > 50, "the scan found only {} codes", used.len());
    let registry: BTreeSet<&str> = tsc::codes::CODES.iter().map(|c| c.code).collect();
    for (code, file) in &used {
        assert!(
            registry.contains(code.as_str()),
            "{file} uses {code}, which `src/codes.rs` does not list"
        );
    }
    let used: BTreeSet<&str> = used.iter().map(|(c, _)| c.as_str()).collect();
    for code in &registry {
        assert!(
            used.contains(code),
            "`src/codes.rs` lists {code}, which no diagnostic uses"
        );
    }
}

#[test]
fn docs_errors_md_is_the_registry() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/errors.md");
    let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        on_disk == tsc::codes::markdown(),
        "docs/errors.md is not the registry: run `tsc explain --markdown > docs/errors.md`"
    );
    for c in tsc::codes::CODES {
        assert!(on_disk.contains(&format!("### {}: ", c.code)), "{}", c.code);
    }
}

fn tsc(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_tsc"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn explain_prints_an_entry_and_rejects_unknown_codes() {
    let (code, out, _) = tsc(&["explain", "e0412"]);
    assert_eq!(code, 0);
    assert!(
        out.starts_with("E0412: a problem whose domain is not given (error, PPDDL)"),
        "{out}"
    );
    let (code, _, err) = tsc(&["explain", "E0413"]);
    assert_eq!(code, 1);
    assert!(err.contains("no diagnostic has the code `E0413`"), "{err}");
    assert!(err.contains("did you mean"), "{err}");
    let (code, _, err) = tsc(&["explain", "0412"]);
    assert_eq!(code, 2);
    assert!(err.contains("is not a diagnostic code"), "{err}");
    let (code, out, _) = tsc(&["explain"]);
    assert_eq!(code, 0);
    assert_eq!(out.lines().count(), tsc::codes::CODES.len());
}

/// The PPDDL front end and the world language no longer share a code: a world's object off
/// the map and a PPDDL syntax error carry different codes, each explained as itself.
#[test]
fn a_code_means_one_thing_in_both_languages() {
    let (_, out, _) = tsc(&["explain", "E0351"]);
    assert!(out.contains("off the map"), "{out}");
    let (_, out, _) = tsc(&["explain", "E0401"]);
    assert!(out.contains("PPDDL syntax error"), "{out}");
}
