//! One snapshot per malformed PPDDL input in `tests/fixtures/ppddl/`: the rendered diagnostics
//! (as `tsc check` prints them) and their JSON form. Each fixture's first line names the code
//! it must produce (`; expect: E0436`), and the test checks that the code is there.
//!
//! Review changed snapshots with `cargo insta review`, or run with `INSTA_UPDATE=always` and
//! read the `.snap` files' diff in git; see `tests/fixtures/ppddl/README.md`.

use tsc::diag::{render_plain, to_json, SourceMap};

#[test]
fn malformed_ppddl_inputs() {
    insta::glob!("fixtures/ppddl/*.ppddl", |path| {
        let text = std::fs::read_to_string(path).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("; expect: "))
            .unwrap_or_else(|| panic!("{}: first line must be `; expect: CODE`", path.display()))
            .trim()
            .to_string();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let mut map = SourceMap::new();
        let id = map.add(name, text);
        let diags = tsc::ppddl::check_sources(&map, &[id]);
        assert!(
            diags.iter().any(|d| d.code == expect),
            "{}: expected {expect}, got {:?}",
            path.display(),
            diags.iter().map(|d| &d.code).collect::<Vec<_>>()
        );
        // an error fixture must fail `tsc check`; a warning fixture fails only when denied
        if expect.starts_with('E') {
            assert!(tsc::diag::has_errors(&diags));
        } else {
            assert!(!tsc::diag::has_errors(&diags));
        }
        let mut out = render_plain(&map, &diags);
        out.push_str("\n-- json --\n");
        for d in &diags {
            out.push_str(&to_json(&map, d).to_string());
            out.push('\n');
        }
        insta::assert_snapshot!(out);
    });
}
