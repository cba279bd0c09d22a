//! PPDDL 1.0: grammar (`grammar/ppddl.pest`), typed AST with spans, checker, canonical
//! printer, and grounding into a propositional probabilistic [`task::Task`].

pub mod task;

use crate::diag::{Diagnostic, FileId, SourceMap};

/// Parses and checks PPDDL files together (a problem may name a domain of another file).
pub fn check_sources(map: &SourceMap, files: &[FileId]) -> Vec<Diagnostic> {
    let _ = (map, files);
    vec![Diagnostic::error(
        "E9999",
        "the PPDDL checker is not built yet",
    )]
}
