//! The stated minimum Rust version is true: `Cargo.toml`'s `rust-version` is at least every
//! locked package's own `rust-version` (what `cargo metadata` reads from the lockfile's
//! crates), and the README states the same version.

use std::process::Command;

/// `1.88` and `1.88.0` alike: three numbers.
fn version(s: &str) -> [u64; 3] {
    let mut v = [0; 3];
    for (slot, p) in v.iter_mut().zip(s.split('.')) {
        *slot = p.parse().unwrap_or(0);
    }
    v
}

#[test]
fn the_stated_minimum_rust_version_covers_every_locked_crate() {
    let root = env!("CARGO_MANIFEST_DIR");
    let ours = env!("CARGO_PKG_RUST_VERSION");
    assert!(!ours.is_empty(), "Cargo.toml states no rust-version");
    let out = Command::new(env!("CARGO"))
        .current_dir(root)
        .args(["metadata", "--format-version", "1", "--locked"])
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let packages = meta["packages"].as_array().unwrap();
    assert!(packages.len() > 10);
    let too_new: Vec<String> = packages
        .iter()
        .filter_map(|p| {
            let v = p["rust_version"].as_str()?;
            (version(v) > version(ours))
                .then(|| format!("{} {} needs {v}", p["name"], p["version"]))
        })
        .collect();
    assert!(
        too_new.is_empty(),
        "rust-version {ours} is below: {too_new:?}"
    );
    let readme = std::fs::read_to_string(format!("{root}/README.md")).unwrap();
    let short = ours.trim_end_matches(".0");
    assert!(
        readme.contains(&format!("Rust toolchain ({short} or newer")),
        "README does not state {short}"
    );
}
