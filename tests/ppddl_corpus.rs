//! Walks the PPDDL corpus (`../shared/ppddl`, or `TSC_PPDDL_CORPUS`): every file parses and
//! checks, every problem grounds with its domain, and printing then parsing gives the same AST.
//! The one file known to be broken (`ippc2006/elevators/p07.pddl`) must get a precise error.

use std::path::{Path, PathBuf};
use tsc::diag::SourceMap;
use tsc::ppddl;

mod corpus;

/// The corpus directory, if it exists (any layout: every file under it is walked).
fn corpus() -> Option<PathBuf> {
    let dir = corpus::corpus_dir();
    if dir.is_dir() {
        Some(dir)
    } else {
        corpus::skipped(&format!("the PPDDL corpus is not at `{}`", dir.display()));
        None
    }
}

fn is_ppddl(p: &Path) -> bool {
    p.extension().is_some_and(|e| e == "pddl" || e == "ppddl")
        || p.file_name().is_some_and(|n| n == "domain")
}

fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(&d)
            .expect("readable corpus folder")
            .map(|e| e.expect("entry").path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                stack.push(p);
            } else if is_ppddl(&p) {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

fn is_known_broken(p: &Path) -> bool {
    p.ends_with("ippc2006/elevators/p07.pddl")
}

/// The files to read with a problem file: itself, and its folder's domain file when it has none.
fn problem_sets(dir: &Path) -> Vec<Vec<PathBuf>> {
    let mut sets = Vec::new();
    for p in files_under(dir) {
        let text = std::fs::read_to_string(&p).expect("readable file");
        let lower = text.to_ascii_lowercase();
        if !lower.contains("(problem") || is_known_broken(&p) {
            continue;
        }
        if lower.contains("(domain ") && lower.contains(":action") {
            sets.push(vec![p]);
        } else {
            let folder = p.parent().expect("folder");
            let domain = ["domain.pddl", "domain.ppddl", "domain"]
                .iter()
                .map(|n| folder.join(n))
                .find(|d| d.is_file())
                .expect("a domain file beside the problem");
            sets.push(vec![domain, p]);
        }
    }
    sets
}

fn load(paths: &[PathBuf]) -> (SourceMap, Vec<usize>) {
    let mut map = SourceMap::new();
    let ids = paths
        .iter()
        .map(|p| map.add(p.display().to_string(), std::fs::read_to_string(p).unwrap()))
        .collect();
    (map, ids)
}

#[test]
fn every_problem_grounds() {
    let Some(dir) = corpus() else { return };
    let sets = problem_sets(&dir);
    assert!(sets.len() >= 150, "found only {} problems", sets.len());
    let mut failures = Vec::new();
    for set in &sets {
        let (map, ids) = load(set);
        match ppddl::load_task_with_stats(&map, &ids) {
            Ok((task, stats, warnings)) => {
                assert!(!task.init.is_empty(), "{set:?}: no initial state");
                let total: f64 = task.init.iter().map(|(p, _)| p).sum();
                assert!((total - 1.0).abs() < 1e-9, "{set:?}: init sums to {total}");
                for a in &task.actions {
                    if let Some(outs) = &a.static_outcomes {
                        let s: f64 = outs.iter().map(|o| o.prob).sum();
                        assert!((s - 1.0).abs() < 1e-9, "{}: outcomes sum to {s}", a.name);
                    }
                }
                for w in &warnings {
                    println!("{}", tsc::diag::render_plain(&map, std::slice::from_ref(w)));
                }
                println!(
                    "{}: {} atoms, {} actions ({} / {} before pruning), {:.3} s",
                    set.last().unwrap().display(),
                    stats.atoms,
                    stats.actions,
                    stats.atoms_grounded,
                    stats.actions_grounded,
                    stats.seconds
                );
            }
            Err(d) => failures.push(format!("{set:?}:\n{}", tsc::diag::render_plain(&map, &d))),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_broken_elevators_file_gets_a_precise_error() {
    let Some(dir) = corpus() else { return };
    let p = dir.join("ippc2006/elevators/p07.pddl");
    if !p.is_file() {
        corpus::skipped(&format!("`{}` is not in the corpus", p.display()));
        return;
    }
    let (map, ids) = load(&[p]);
    let diags = ppddl::check_sources(&map, &ids);
    assert_eq!(diags.len(), 1, "{}", tsc::diag::render_plain(&map, &diags));
    let d = &diags[0];
    assert!(d.is_error());
    let l = d.primary().unwrap();
    assert_eq!(map.line_col(l.file, l.span.start).0, 33);
    assert_eq!(&map.text(l.file)[l.span.clone()], "07");
}

#[test]
fn print_then_parse_gives_the_same_ast() {
    let Some(dir) = corpus() else { return };
    let mut checked = 0;
    for p in files_under(&dir) {
        if is_known_broken(&p) {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        let parsed = ppddl::parse::parse_file(0, &text)
            .unwrap_or_else(|e| panic!("{}: {:?}", p.display(), e[0].message));
        let mut printed = String::new();
        for d in &parsed.domains {
            printed.push_str(&ppddl::print::domain(d));
        }
        for q in &parsed.problems {
            printed.push_str(&ppddl::print::problem(q));
        }
        let again = ppddl::parse::parse_file(0, &printed).unwrap_or_else(|e| {
            panic!(
                "{}: printed text does not parse: {:?}\n{printed}",
                p.display(),
                e[0]
            )
        });
        assert!(
            again.domains == parsed.domains,
            "{}: domains differ",
            p.display()
        );
        assert!(
            again.problems == parsed.problems,
            "{}: problems differ",
            p.display()
        );
        // the canonical form is a fixed point
        let mut twice = String::new();
        for d in &again.domains {
            twice.push_str(&ppddl::print::domain(d));
        }
        for q in &again.problems {
            twice.push_str(&ppddl::print::problem(q));
        }
        assert_eq!(printed, twice, "{}", p.display());
        // and so is what `tsc fmt` prints
        let fmt = ppddl::format_source(&text, 0).unwrap();
        assert_eq!(
            ppddl::format_source(&fmt, 0).unwrap(),
            fmt,
            "{}",
            p.display()
        );
        checked += 1;
    }
    assert!(checked >= 150, "only {checked} files");
}

#[test]
fn every_file_checks_without_errors() {
    let Some(dir) = corpus() else { return };
    for set in problem_sets(&dir) {
        let (map, ids) = load(&set);
        let diags = ppddl::check_sources(&map, &ids);
        assert!(
            !tsc::diag::has_errors(&diags),
            "{}",
            tsc::diag::render_plain(&map, &diags)
        );
    }
}

/// The fixtures hold forms the corpus lacks (functions, `either`, goal rewards, metrics,
/// probabilistic initial states): they too print and parse back to the same AST.
#[test]
fn fixtures_print_then_parse_to_the_same_ast() {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/ppddl"));
    let mut files = files_under(&dir);
    files.retain(|p| p.extension().is_some_and(|e| e == "ppddl"));
    let mut checked = 0;
    for p in files {
        let text = std::fs::read_to_string(&p).unwrap();
        let Ok(parsed) = ppddl::parse::parse_file(0, &text) else {
            continue; // a syntax-error fixture
        };
        let printed = ppddl::format_source(&text, 0).unwrap();
        let again = ppddl::parse::parse_file(0, &printed)
            .unwrap_or_else(|e| panic!("{}: {:?}\n{printed}", p.display(), e[0]));
        assert!(
            again.domains == parsed.domains,
            "{}: domains differ\n{printed}",
            p.display()
        );
        assert!(
            again.problems == parsed.problems,
            "{}: problems differ\n{printed}",
            p.display()
        );
        assert_eq!(ppddl::format_source(&printed, 0).unwrap(), printed);
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} fixtures parsed");
}
