//! PPDDL 1.0: grammar (`grammar/ppddl.pest`), typed AST with spans, checker, canonical
//! printer, and grounding into a propositional probabilistic [`task::Task`].
//!
//! Takes: PPDDL source files (domains and problems, several to a file, in any split).
//! Gives: the AST ([`ast`]), diagnostics ([`check_sources`]), canonical text ([`print`]) and
//! the grounded task ([`ground::ground`], [`load_task`]). Follows PPDDL 1.0 (Younes & Littman,
//! CMU-CS-04-167, 2004) and is at least as strict as mdpsim, the IPPC's reference parser.

pub mod ast;
pub mod ground;
pub mod parse;
pub mod task;

use crate::diag::{Diagnostic, FileId, SourceMap};
use ast::{Domain, Problem};

/// Parses every file; returns the domains and problems of the files that parsed, and the
/// syntax errors of the others.
pub fn parse_sources(
    map: &SourceMap,
    files: &[FileId],
) -> (Vec<Domain>, Vec<Problem>, Vec<Diagnostic>) {
    let mut domains = Vec::new();
    let mut problems = Vec::new();
    let mut diags = Vec::new();
    for &f in files {
        match parse::parse_file(f, map.text(f)) {
            Ok(p) => {
                domains.extend(p.domains);
                problems.extend(p.problems);
            }
            Err(d) => diags.extend(d),
        }
    }
    (domains, problems, diags)
}

/// Parses and checks PPDDL files together (a problem may name a domain of another file).
pub fn check_sources(map: &SourceMap, files: &[FileId]) -> Vec<Diagnostic> {
    let (_, _, diags) = parse_sources(map, files);
    diags
}

/// Parses and checks the files, picks the problem (there must be exactly one) and its domain,
/// and grounds them.
pub fn load_task(map: &SourceMap, files: &[FileId]) -> Result<task::Task, Vec<Diagnostic>> {
    load_task_with_stats(map, files).map(|(t, _)| t)
}

/// [`load_task`], with the grounder's counts.
pub fn load_task_with_stats(
    map: &SourceMap,
    files: &[FileId],
) -> Result<(task::Task, ground::Stats), Vec<Diagnostic>> {
    let (domains, problems, diags) = parse_sources(map, files);
    if crate::diag::has_errors(&diags) {
        return Err(diags);
    }
    let (domain, problem) = pick(&domains, &problems, map, files)?;
    ground::ground_with_stats(domain, problem)
}

/// The one problem of the files and the domain it names.
fn pick<'a>(
    domains: &'a [Domain],
    problems: &'a [Problem],
    map: &SourceMap,
    files: &[FileId],
) -> Result<(&'a Domain, &'a Problem), Vec<Diagnostic>> {
    let names: Vec<&str> = files.iter().map(|&f| map.name(f)).collect();
    let problem = match problems {
        [p] => p,
        [] => {
            return Err(vec![Diagnostic::error(
                "E0410",
                format!("no problem in {}", quote_list(&names)),
            )
            .with_help("give a file with a `(define (problem ...))` to ground")])
        }
        [first, second, ..] => {
            return Err(vec![Diagnostic::error(
                "E0411",
                "more than one problem to ground",
            )
            .at(
                second.name.span.file,
                second.name.span.range(),
                "second problem",
            )
            .also(
                first.name.span.file,
                first.name.span.range(),
                "first problem",
            )
            .with_help("give one problem at a time")])
        }
    };
    let wanted = &problem.domain;
    match domains
        .iter()
        .find(|d| d.name.text.eq_ignore_ascii_case(&wanted.text))
    {
        Some(d) => Ok((d, problem)),
        None => {
            let mut d = Diagnostic::error(
                "E0412",
                format!(
                    "problem `{}` needs domain `{}`, which is not given",
                    problem.name.text, wanted.text
                ),
            )
            .at(
                wanted.span.file,
                wanted.span.range(),
                "no domain of this name",
            );
            let cands: Vec<&str> = domains.iter().map(|d| d.name.text.as_str()).collect();
            d = match crate::diag::did_you_mean(&wanted.text, cands.iter().copied()) {
                Some(c) => d.with_help(format!("did you mean `{c}`?")),
                None => d.with_help("give the file that defines this domain too"),
            };
            Err(vec![d])
        }
    }
}

fn quote_list(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}
