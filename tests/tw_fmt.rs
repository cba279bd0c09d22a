//! `tsc fmt` on `.tw` files: over every world, module and fixture of the repository and every
//! input of the fuzz corpus that parses, formatting keeps the syntax tree (spans aside), every
//! comment and, for a world that loads, the World IR; formatting the output again changes
//! nothing; and the repository's own examples and stdlib are formatted.

use std::path::{Path, PathBuf};
use tsc::world::format::format_source;
use tsc::world::parse::parse_all;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files_in(dir: &Path, out: &mut Vec<PathBuf>, all: bool) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            files_in(&p, out, all);
        } else if all || p.extension().is_some_and(|e| e == "tw") {
            out.push(p);
        }
    }
}

/// The syntax tree's debug text with every byte range (`12..40`) blanked: what formatting
/// must keep.
fn tree_without_spans(text: &str) -> String {
    let ast = parse_all(0, text).expect("parses");
    let debug = format!("{ast:?}");
    let mut out = String::with_capacity(debug.len());
    let b = debug.as_bytes();
    let mut i = 0;
    while i < b.len() {
        // a range: digits `..` digits
        if b[i].is_ascii_digit() && (i == 0 || !b[i - 1].is_ascii_alphanumeric()) {
            let mut j = i;
            while j < b.len() && b[j].is_ascii_digit() {
                j += 1;
            }
            if debug[j..].starts_with("..") {
                let mut k = j + 2;
                while k < b.len() && b[k].is_ascii_digit() {
                    k += 1;
                }
                if k > j + 2 {
                    out.push('_');
                    i = k;
                    continue;
                }
            }
            out.push_str(&debug[i..j]);
            i = j;
            continue;
        }
        out.push(b[i] as char);
        i += 1;
    }
    out
}

/// The comments of a `.tw` text, trimmed, in order (a lexer of its own: strings and
/// quoted characters skipped).
fn comments(text: &str) -> Vec<String> {
    let mut out = vec![];
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        match c {
            '"' | '\'' => {
                for (_, d) in chars.by_ref() {
                    if d == c || d == '\n' {
                        break;
                    }
                }
            }
            '/' if chars.peek().map(|x| x.1) == Some('/') => {
                let end = text[i..].find('\n').map_or(text.len(), |e| i + e);
                out.push(text[i..end].trim_end().to_string());
                while chars.peek().is_some_and(|&(j, _)| j < end) {
                    chars.next();
                }
            }
            _ => {}
        }
    }
    out
}

/// The IR of a world that loads, its source positions blanked.
fn ir(name: &str, text: &str) -> Option<String> {
    let (mut w, _) = tsc::world::load_str(name, text).ok()?;
    w.observe_at.clear();
    Some(format!("{w:?}"))
}

#[test]
fn formatting_keeps_the_tree_the_comments_and_the_ir_and_is_idempotent() {
    let mut files = vec![];
    for d in ["examples", "stdlib", "tests/fixtures", "docs"] {
        files_in(&root().join(d), &mut files, false);
    }
    let repo_files = files.len();
    files_in(&root().join("fuzz/corpus/tw"), &mut files, true);
    let (mut formatted, mut loaded, mut fuzz_formatted) = (0, 0, 0);
    for (n, p) in files.iter().enumerate() {
        let Ok(text) = String::from_utf8(std::fs::read(p).unwrap()) else {
            continue;
        };
        if parse_all(0, &text).is_err() {
            continue;
        }
        let name = p.display().to_string();
        let once = format_source(&text, 0)
            .unwrap_or_else(|d| panic!("{name}: the formatter failed: {:?}", d[0].message));
        let twice = format_source(&once, 0)
            .unwrap_or_else(|d| panic!("{name}: its output does not format: {:?}", d[0].message));
        assert_eq!(once, twice, "{name}: formatting twice changed it again");
        assert_eq!(
            tree_without_spans(&text),
            tree_without_spans(&once),
            "{name}: the formatted file has another syntax tree"
        );
        assert_eq!(
            comments(&text),
            comments(&once),
            "{name}: a comment changed"
        );
        if let Some(before) = ir(&name, &text) {
            assert_eq!(
                Some(before),
                ir(&name, &once),
                "{name}: the formatted world has another IR"
            );
            loaded += 1;
        }
        formatted += 1;
        if n >= repo_files {
            fuzz_formatted += 1;
        }
    }
    eprintln!(
        "formatted {formatted} files ({fuzz_formatted} of the fuzz corpus); {loaded} loaded as worlds"
    );
    assert!(
        formatted - fuzz_formatted >= 40,
        "only {} repository files formatted",
        formatted - fuzz_formatted
    );
    assert!(loaded >= 30, "only {loaded} worlds loaded");
    assert!(
        fuzz_formatted >= 100,
        "only {fuzz_formatted} fuzz inputs parsed"
    );
}

#[test]
fn the_examples_and_the_stdlib_are_formatted() {
    let mut files = vec![];
    for d in ["examples", "stdlib"] {
        files_in(&root().join(d), &mut files, false);
    }
    assert!(files.len() >= 10);
    for p in files {
        let text = std::fs::read_to_string(&p).unwrap();
        let once = format_source(&text, 0).unwrap();
        assert!(
            once == text,
            "{} is not formatted: run `tsc fmt --write {}`",
            p.display(),
            p.display()
        );
    }
}

#[test]
fn a_worked_layout() {
    let src = "use platform ;use objects\n\n\n// the map\nmap { cell 48  legend { '/' = wall ' ' = open }\n rows { \"////\" // top\n \"/  /\"   // middle\n \"////\" } }\nkind k { state on: bool = true; on interact { if on { on = false } else { on = true } } }\nplace a: door at (1,2) { closed = true, }\nstart { agent.x = 1+2*(3-4)  agent.y = -f( 1 ,2 ) }\ngoal !a.closed&&agent.row==0 // done\nobserve { x = agent.x  // left\n}\n";
    let want = "use platform
use objects

// the map
map {
    cell 48
    legend {
        '/' = wall
        ' ' = open
    }
    rows {
        \"////\"  // top
        \"/  /\"  // middle
        \"////\"
    }
}
kind k {
    state on: bool = true
    on interact {
        if on { on = false } else { on = true }
    }
}
place a: door at (1, 2) { closed = true }
start {
    agent.x = 1 + 2 * (3 - 4)
    agent.y = -f(1, 2)
}
goal !a.closed && agent.row == 0  // done
observe {
    x = agent.x  // left
}
";
    let got = format_source(src, 0).unwrap();
    assert_eq!(got, want);
}

#[test]
fn a_comment_inside_an_expression_breaks_the_line_and_stays() {
    let src = "let a = 1 + // one\n 2 * (3 // three\n - 4)\n";
    let got = format_source(src, 0).unwrap();
    assert_eq!(
        got,
        "let a = 1 +  // one\n    2 * (3   // three\n    - 4)\n"
    );
    assert_eq!(format_source(&got, 0).unwrap(), got);
}

#[test]
fn a_syntax_error_gives_the_checks_diagnostics() {
    let src = "map { cell }\n";
    let d = format_source(src, 0).unwrap_err();
    assert_eq!(d[0].code, "E0001");
}

/// The PPDDL files of the repository and of the fuzz corpus that parse: `tsc fmt`'s text parses to the same domains
/// and problems, and formatting it again changes nothing (the corpus is walked the same way
/// in `tests/ppddl_corpus.rs`).
#[test]
fn the_repositorys_ppddl_formats_to_a_fixed_point_with_the_same_definitions() {
    let mut files = vec![];
    files_in(&root().join("tests/fixtures"), &mut files, true);
    files_in(&root().join("examples"), &mut files, true);
    files.retain(|p| p.extension().is_some_and(|e| e == "ppddl" || e == "pddl"));
    let repo = files.len();
    files_in(&root().join("fuzz/corpus/ppddl"), &mut files, true);
    let (mut n, mut fuzz) = (0, 0);
    for (i, p) in files.iter().enumerate() {
        let Ok(text) = String::from_utf8(std::fs::read(p).unwrap()) else {
            continue;
        };
        let Ok(parsed) = tsc::ppddl::parse::parse_file(0, &text) else {
            continue;
        };
        let once = tsc::ppddl::format_source(&text, 0).unwrap();
        let again = tsc::ppddl::parse::parse_file(0, &once).unwrap();
        assert!(
            again.domains == parsed.domains && again.problems == parsed.problems,
            "{}",
            p.display()
        );
        assert_eq!(
            tsc::ppddl::format_source(&once, 0).unwrap(),
            once,
            "{}",
            p.display()
        );
        n += 1;
        fuzz += usize::from(i >= repo);
    }
    eprintln!("formatted {n} PPDDL files ({fuzz} of the fuzz corpus)");
    assert!(
        n - fuzz >= 20,
        "only {} PPDDL files of the repository",
        n - fuzz
    );
    assert!(fuzz >= 100, "only {fuzz} PPDDL fuzz inputs parsed");
}
