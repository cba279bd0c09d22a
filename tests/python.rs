//! The Python package (`python/`, distribution `tsc-worlds`) under `cargo test`: builds it into a
//! virtual environment under the target directory (`pip install ./python`, the README's
//! install command, with the extension's build cached in `target/python`), then runs
//! `pytest python/tests` against this checkout's `tsc` binary. Without a Python 3.9+ with
//! `venv` and `pip`, or without the package index, it says it skipped, loudly.

mod corpus;

use std::path::{Path, PathBuf};
use std::process::Command;

fn target_dir() -> PathBuf {
    // CARGO_TARGET_TMPDIR is `<target>/tmp`.
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    tmp.parent().map_or(tmp.clone(), Path::to_path_buf)
}

fn skip(why: &str) {
    eprintln!("\n*** SKIPPED: {why}: the Python package's tests (python/tests) did not run ***\n");
    corpus::skipped(why);
}

/// Runs `cmd`, printing its output on failure; whether it succeeded.
fn ok(cmd: &mut Command, what: &str) -> bool {
    match cmd.output() {
        Ok(o) if o.status.success() => true,
        Ok(o) => {
            eprintln!(
                "{what} failed:\n{}\n{}",
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            );
            false
        }
        Err(e) => {
            eprintln!("{what}: {e}");
            false
        }
    }
}

#[test]
fn python_package_tests() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    let new_enough = Command::new(&python)
        .args([
            "-c",
            "import sys, venv; sys.exit(sys.version_info < (3, 9))",
        ])
        .status()
        .is_ok_and(|s| s.success());
    if !new_enough {
        skip("no Python 3.9 or newer with venv (set PYTHON)");
        return;
    }
    let venv = target_dir().join("python-venv");
    let py = venv.join("bin").join("python");
    if !py.exists()
        && !ok(
            Command::new(&python).arg("-m").arg("venv").arg(&venv),
            "venv",
        )
    {
        skip("a virtual environment could not be made");
        return;
    }
    // The test dependencies (and the build backend, for the build without isolation).
    if !ok(
        Command::new(&py).args([
            "-m",
            "pip",
            "install",
            "-q",
            "maturin>=1.7,<2",
            "gymnasium>=0.29",
            "numpy>=1.22",
            "pandas>=1.5",
            "pyarrow>=10",
            "pytest>=7",
        ]),
        "pip install of the test dependencies",
    ) {
        skip("pip could not install maturin, gymnasium, numpy, pandas, pyarrow and pytest (no package index?)");
        return;
    }
    // Ray, for the sweep example's Ray test: optional (it has no wheel for every platform);
    // without it that one test skips, and says so in pytest's summary (`-rs`).
    if !ok(
        Command::new(&py).args(["-m", "pip", "install", "-q", "ray"]),
        "pip install ray",
    ) {
        eprintln!(
            "NOTE: Ray could not be installed; the Ray sweep test is skipped (see pytest's summary)"
        );
    }
    // The venv's `maturin` on PATH: the build backend runs it by name.
    let path = std::env::join_paths(
        std::iter::once(venv.join("bin")).chain(
            std::env::var_os("PATH")
                .map(|p| std::env::split_paths(&p).collect::<Vec<_>>())
                .unwrap_or_default(),
        ),
    )
    .expect("PATH entries join");
    // A build failure is a failure, not a skip: the package is ours.
    let built = ok(
        Command::new(&py)
            .args(["-m", "pip", "install", "-q", "--no-build-isolation"])
            .arg(root.join("python"))
            .env("CARGO_TARGET_DIR", target_dir().join("python"))
            .env("PATH", &path),
        "pip install ./python",
    );
    assert!(built, "the Python package did not build (see above)");
    let status = Command::new(&py)
        .args(["-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider"])
        .arg(root.join("python").join("tests"))
        .current_dir(&root)
        .env("TSC_BIN", env!("CARGO_BIN_EXE_tsc"))
        .status()
        .expect("pytest runs");
    assert!(status.success(), "pytest python/tests failed (see above)");
}
