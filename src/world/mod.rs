//! The `.tw` world language: grammar (`grammar/tw.pest`), typed AST with spans, checker, and
//! the resolved World IR that the simulator runs. The stdlib (`stdlib/*.tw`) is compiled in.

use crate::diag::{Diagnostic, FileId, SourceMap};

/// Checks one `.tw` file (loading the stdlib modules it uses into `map`); all its diagnostics.
pub fn check_source(map: &mut SourceMap, file: FileId) -> Vec<Diagnostic> {
    let _ = (map, file);
    vec![Diagnostic::error(
        "E9999",
        "the world checker is not built yet",
    )]
}
