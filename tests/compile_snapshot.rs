//! The compiled domain of each small world in `tests/fixtures/compile/` is an insta snapshot,
//! so that a change in the abstraction pass shows up as a diff (review with `cargo insta
//! review`, or `INSTA_UPDATE=always cargo test --test compile_snapshot` and read the diff).
//! Each world compiles with `tsc compile WORLD -o OUT --seed 1`.

use std::process::Command;

#[test]
fn compiled_domains() {
    insta::glob!("fixtures/compile/*.tw", |path| {
        let dir = std::env::temp_dir().join(format!(
            "tsc-compile-snapshot-{}-{}",
            std::process::id(),
            path.file_stem().unwrap().to_string_lossy()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("domain.ppddl");
        // Run from the crate root with a relative path, so the header does not name this machine.
        let rel = path.strip_prefix(env!("CARGO_MANIFEST_DIR")).unwrap();
        let run = Command::new(env!("CARGO_BIN_EXE_tsc"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(["compile", rel.to_str().unwrap(), "-o"])
            .arg(&out)
            .args(["--seed", "1"])
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let domain = std::fs::read_to_string(&out).unwrap();
        let problem = std::fs::read_to_string(dir.join("problem.ppddl")).unwrap();
        insta::assert_snapshot!(format!("{domain}\n{problem}"));
        std::fs::remove_dir_all(&dir).ok();
    });
}
