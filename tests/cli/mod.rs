//! Running the `tsc` binary from the integration tests.

use std::process::Command;

/// Runs `tsc ARGS` in the repository's root: its exit code (-1 when killed by a signal), its
/// standard output and its standard error (both must be UTF-8).
pub fn tsc(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_tsc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("tsc runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).expect("stdout is UTF-8"),
        String::from_utf8(out.stderr).expect("stderr is UTF-8"),
    )
}
