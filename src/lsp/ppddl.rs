//! What the language server knows of a PPDDL file: the names its domain declares (types,
//! constants, predicates, functions, actions) and its problem's objects, and every word of
//! the text that names one of them.

use crate::ppddl::parse::{parse_file, Parsed};
use std::ops::Range;

/// A declared name: what it is, in which file (0 the document, 1 its domain's file when that
/// is another), the name's span and its declaration's.
#[derive(Debug, Clone)]
pub struct Def {
    pub name: String,
    pub what: &'static str,
    pub file: usize,
    pub span: Range<usize>,
    pub decl: Range<usize>,
}

/// The names of a document (and of its domain when that is in another file).
#[derive(Debug, Clone, Default)]
pub struct Index {
    /// The texts: the document, then its domain's file when that is another.
    pub texts: Vec<String>,
    pub defs: Vec<Def>,
}

/// The name of the domain a problem text is for, read without a full parse (so that a
/// problem being typed still finds its domain).
pub fn problem_domain(text: &str) -> Option<String> {
    let lower = text.to_ascii_lowercase();
    let at = lower.find("(:domain")?;
    let rest = &lower[at + "(:domain".len()..];
    let name: String = rest
        .trim_start()
        .chars()
        .take_while(|c| !c.is_whitespace() && *c != ')' && *c != '(' && *c != ';')
        .collect();
    (!name.is_empty()).then_some(name)
}

/// The names of the domains a text defines, read without a full parse.
pub fn defined_domains(text: &str) -> Vec<String> {
    let lower = text.to_ascii_lowercase();
    let mut out = vec![];
    let mut from = 0;
    while let Some(i) = lower[from..].find("(domain") {
        let rest = &lower[from + i + "(domain".len()..];
        if rest.starts_with(|c: char| c.is_whitespace()) {
            let name: String = rest
                .trim_start()
                .chars()
                .take_while(|c| !c.is_whitespace() && *c != ')' && *c != '(')
                .collect();
            if !name.is_empty() {
                out.push(name);
            }
        }
        from += i + 1;
    }
    out
}

fn add_domain_defs(defs: &mut Vec<Def>, p: &Parsed, file: usize) {
    for d in &p.domains {
        defs.push(def(
            &d.name.text,
            "domain",
            file,
            d.name.span.range(),
            d.span.range(),
        ));
        for t in &d.types {
            let s = t.name.span.range();
            defs.push(def(&t.name.text, "type", file, s.clone(), s));
        }
        for c in &d.constants {
            let s = c.name.span.range();
            defs.push(def(&c.name.text, "constant", file, s.clone(), s));
        }
        for s in &d.predicates {
            defs.push(def(
                &s.name.text,
                "predicate",
                file,
                s.name.span.range(),
                s.span.range(),
            ));
        }
        for s in &d.functions {
            defs.push(def(
                &s.name.text,
                "function",
                file,
                s.name.span.range(),
                s.span.range(),
            ));
        }
        for a in &d.actions {
            defs.push(def(
                &a.name.text,
                "action",
                file,
                a.name.span.range(),
                a.span.range(),
            ));
        }
    }
}

fn def(name: &str, what: &'static str, file: usize, span: Range<usize>, decl: Range<usize>) -> Def {
    Def {
        name: name.to_ascii_lowercase(),
        what,
        file,
        span,
        decl,
    }
}

/// Indexes a document that parses, with the text of its domain's file when the domain is
/// elsewhere; `None` when the document does not parse.
pub fn index(text: &str, domain_text: Option<&str>) -> Option<Index> {
    let parsed = parse_file(0, text).ok()?;
    let mut ix = Index {
        texts: vec![text.to_string()],
        defs: vec![],
    };
    add_domain_defs(&mut ix.defs, &parsed, 0);
    if parsed.domains.is_empty() {
        if let Some(dt) = domain_text {
            if let Ok(dp) = parse_file(1, dt) {
                ix.texts.push(dt.to_string());
                add_domain_defs(&mut ix.defs, &dp, 1);
            }
        }
    }
    for p in &parsed.problems {
        ix.defs.push(def(
            &p.name.text,
            "problem",
            0,
            p.name.span.range(),
            p.span.range(),
        ));
        for o in &p.objects {
            let s = o.name.span.range();
            ix.defs.push(def(&o.name.text, "object", 0, s.clone(), s));
        }
    }
    Some(ix)
}

/// The words of a PPDDL text with their spans (names, variables, keywords; comments skipped).
pub fn words(text: &str) -> Vec<Range<usize>> {
    let b = text.as_bytes();
    let mut out = vec![];
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b';' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'(' | b')' => i += 1,
            c if c.is_ascii_whitespace() => i += 1,
            _ => {
                let s = i;
                while i < b.len() && !b[i].is_ascii_whitespace() && !b"();".contains(&b[i]) {
                    i += 1;
                }
                out.push(s..i);
            }
        }
    }
    out
}

impl Index {
    /// The word of the document at `offset`.
    pub fn word_at(&self, offset: usize) -> Option<Range<usize>> {
        words(&self.texts[0])
            .into_iter()
            .find(|w| w.start <= offset && offset <= w.end)
    }

    /// The definitions a word of the document names, the likeliest first: right after `(`
    /// a predicate, function or action; after `-` a type; else a constant, object or type.
    pub fn defs_of(&self, span: Range<usize>) -> Vec<usize> {
        let text = &self.texts[0];
        let name = text[span.clone()].to_ascii_lowercase();
        if name.starts_with('?') || name.starts_with(':') {
            return vec![];
        }
        let before = text[..span.start].trim_end();
        let rank = |what: &str| -> usize {
            let after_paren = before.ends_with('(');
            let after_dash =
                before.ends_with(" -") || before.ends_with("\t-") || before.ends_with("\n-");
            match what {
                "predicate" | "function" | "action" if after_paren => 0,
                "type" if after_dash => 0,
                "constant" | "object" | "type" | "domain" | "problem" if !after_paren => 1,
                _ => 2,
            }
        };
        let mut hits: Vec<usize> = (0..self.defs.len())
            .filter(|&i| self.defs[i].name == name)
            .collect();
        hits.sort_by_key(|&i| rank(self.defs[i].what));
        hits
    }

    /// Every span of file `file` whose word is `def`'s name (spelled in any case).
    pub fn occurrences(&self, def: usize) -> Vec<(usize, Range<usize>)> {
        let name = &self.defs[def].name;
        let mut out = vec![];
        for (f, text) in self.texts.iter().enumerate() {
            for w in words(text) {
                if text[w.clone()].eq_ignore_ascii_case(name) {
                    out.push((f, w));
                }
            }
        }
        out
    }

    /// Markdown for a hover on `def`: what it is and its declaration.
    pub fn hover(&self, def: usize) -> String {
        let d = &self.defs[def];
        let text = &self.texts[d.file];
        let decl = &text[d.decl.clone()];
        let shown: Vec<&str> = decl.lines().take(12).collect();
        let more = if decl.lines().count() > shown.len() {
            "\n  …"
        } else {
            ""
        };
        let place = if d.file == 1 {
            " (in the domain's file)"
        } else {
            ""
        };
        format!(
            "{} `{}`{place}\n\n```ppddl\n{}{more}\n```\n",
            d.what,
            d.name,
            shown.join("\n")
        )
    }
}

/// The words completion offers in PPDDL besides the declared names.
pub const KEYWORDS: &[&str] = &[
    "define",
    "domain",
    "problem",
    ":domain",
    ":requirements",
    ":types",
    ":constants",
    ":predicates",
    ":functions",
    ":action",
    ":parameters",
    ":precondition",
    ":effect",
    ":objects",
    ":init",
    ":goal",
    ":goal-reward",
    ":metric",
    "and",
    "or",
    "not",
    "imply",
    "exists",
    "forall",
    "when",
    "probabilistic",
    "increase",
    "decrease",
    "assign",
    "scale-up",
    "scale-down",
    "reward",
    "either",
    "maximize",
    "minimize",
];

#[cfg(test)]
mod tests {
    use super::*;

    const D: &str = "(define (domain d) (:requirements :typing) (:types loc)\n (:predicates (at ?l - loc))\n (:action go :parameters (?a ?b - loc) :precondition (at ?a) :effect (and (not (at ?a)) (at ?b))))\n";
    const P: &str =
        "(define (problem p) (:domain d) (:objects x y - loc)\n (:init (at x)) (:goal (at y)))\n";

    #[test]
    fn a_problem_finds_its_domain_and_names_resolve() {
        assert_eq!(problem_domain(P).as_deref(), Some("d"));
        assert_eq!(defined_domains(D), vec!["d".to_string()]);
        let ix = index(P, Some(D)).unwrap();
        let at = P.find("(at x)").unwrap() + 1;
        let w = ix.word_at(at).unwrap();
        let d = ix.defs_of(w)[0];
        assert_eq!((ix.defs[d].what, ix.defs[d].file), ("predicate", 1));
        assert!(ix.hover(d).contains("(at ?l - loc)"));
        let x = ix.word_at(P.find("x y").unwrap()).unwrap();
        assert_eq!(ix.defs[ix.defs_of(x)[0]].what, "object");
        // `at` in the problem and in the domain's file: declaration, precondition, effect ×2
        assert_eq!(ix.occurrences(d).len(), 2 + 4);
        let loc = ix.word_at(P.find("loc").unwrap()).unwrap();
        assert_eq!(ix.defs[ix.defs_of(loc)[0]].what, "type");
    }
}
