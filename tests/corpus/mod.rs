//! Where the tests find the PPDDL corpus, which is not in the repository.

use std::path::PathBuf;

/// `../shared/ppddl`, or the directory named by `TSC_PPDDL_CORPUS`; `None` (with a notice)
/// when it holds no `ippc2006` folder.
pub fn corpus() -> Option<PathBuf> {
    let dir = std::env::var_os("TSC_PPDDL_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/ppddl")));
    if dir.join("ippc2006").is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "notice: the PPDDL corpus is not at `{}` (set TSC_PPDDL_CORPUS); skipping",
            dir.display()
        );
        None
    }
}
