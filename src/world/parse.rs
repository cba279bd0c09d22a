//! `.tw` source → [`ast::File`](super::ast::File), with syntax errors as diagnostics.

use super::ast::*;
use crate::diag::{Diagnostic, FileId};
use pest::iterators::Pair;
use pest::pratt_parser::{Assoc, Op, PrattParser};
use pest::Parser as _;

#[derive(pest_derive::Parser)]
#[grammar = "grammar/tw.pest"]
struct TwParser;

/// What `grammar/tw.pest` guarantees of a parse tree: the children a rule asks for are
/// there, in order. A text that does not match the grammar is a syntax error before any tree
/// is read; a child missing here is a bug in this file or the grammar, not in a user's input
/// (the fuzz target `fuzz/src/bin/tw.rs` runs this on millions of inputs).
#[allow(
    clippy::expect_used,
    reason = "the grammar gives every child asked for"
)]
fn next<'i>(it: &mut impl Iterator<Item = Pair<'i, Rule>>) -> Pair<'i, Rule> {
    it.next().expect("grammar/tw.pest gives this child")
}

/// A part of a rule the grammar always gives (a couple's variable, a handler's block, a
/// legend entry's quoted character), found among its children ([`next`]).
#[allow(clippy::expect_used, reason = "the grammar gives every part asked for")]
fn given<T>(x: Option<T>) -> T {
    x.expect("grammar/tw.pest gives this part")
}

/// A rule's first child ([`next`]).
fn first(p: Pair<'_, Rule>) -> Pair<'_, Rule> {
    next(&mut p.into_inner())
}

/// A rule's child at `k` ([`next`]).
#[allow(
    clippy::expect_used,
    reason = "the grammar gives every child asked for"
)]
fn nth(p: Pair<'_, Rule>, k: usize) -> Pair<'_, Rule> {
    p.into_inner()
        .nth(k)
        .expect("grammar/tw.pest gives this child")
}

/// Parses one file; on syntax errors, gives each of them (at most 20): after an error, the item
/// around it (items start at the beginning of a line) is skipped and the parse goes on.
pub fn parse_all(file: FileId, text: &str) -> Result<File, Vec<Diagnostic>> {
    let (first, mut failure) = match parse_with(file, text, false) {
        Ok(f) => return Ok(f),
        Err(e) => *e,
    };
    let starts = item_starts(text);
    let mut diags = vec![first];
    let mut work = text.to_string();
    for _ in 0..20 {
        let pos = diags
            .last()
            .and_then(|d| d.primary())
            .map_or(0, |l| l.span.start);
        // the item around the error; an error at an item's first word belongs to the one before
        let a = starts
            .iter()
            .rev()
            .find(|&&s| s < pos)
            .copied()
            .unwrap_or(0);
        let b = starts
            .iter()
            .find(|&&s| s > pos)
            .copied()
            .unwrap_or(text.len());
        let b = if starts.contains(&pos) { pos } else { b };
        if a >= b {
            break;
        }
        blank(&mut work, a, b);
        // After the grammar stopped in an item, the items before it were read: the rest is
        // parsed on its own, from the end of the blanked item (one pass over the file in
        // all, not one per error). After a limit, the whole file again.
        let mut from = match failure {
            Failure::Grammar => (b..=work.len())
                .find(|&i| work.is_char_boundary(i))
                .unwrap_or(work.len()),
            Failure::Limit => 0,
        };
        let mut parsed = parse_with(file, &work[from..], true);
        if from > 0 && parsed.is_ok() {
            // The rest reads: the whole file once more, for the limits checked on a parse
            // that succeeds (an over-long expression in an item before).
            from = 0;
            parsed = parse_with(file, &work, false);
        }
        match parsed {
            Ok(_) => break,
            Err(e) => {
                let (mut d, f) = *e;
                failure = f;
                for l in &mut d.labels {
                    l.span = l.span.start + from..l.span.end + from;
                }
                let p = d.primary().map_or(0, |l| l.span.start);
                if p <= pos
                    && diags
                        .iter()
                        .any(|e| e.primary().map(|l| l.span.start) == Some(p))
                {
                    break;
                }
                diags.push(d);
            }
        }
    }
    // In the file's order (an error before a blanked item can be found after the ones
    // behind it).
    diags.sort_by_key(|d| d.primary().map(|l| l.span.start));
    Err(diags)
}

/// Byte offsets of the lines that begin (at column 0) with an item keyword.
fn item_starts(text: &str) -> Vec<usize> {
    let mut out = vec![];
    let mut off = 0;
    for line in text.split_inclusive('\n') {
        let word: String = line
            .chars()
            .take_while(|c| c.is_ascii_lowercase())
            .collect();
        if ITEM_WORDS.contains(&word.as_str()) {
            out.push(off);
        }
        off += line.len();
    }
    out
}

/// Replaces `a..b` with spaces, keeping line breaks (and so every position).
fn blank(text: &mut String, a: usize, b: usize) {
    let mut a = a.min(text.len());
    while !text.is_char_boundary(a) {
        a -= 1;
    }
    let mut b = b.min(text.len());
    while !text.is_char_boundary(b) {
        b += 1;
    }
    let filler: String = text[a..b]
        .chars()
        .flat_map(|c| {
            let n = c.len_utf8();
            std::iter::repeat_n(if c == '\n' { '\n' } else { ' ' }, n)
        })
        .collect();
    text.replace_range(a..b, &filler);
}

/// The grammar's parse tree of a text that parses (the formatter prints from it); `None` on a
/// syntax error.
pub(crate) fn tree(text: &str) -> Option<Pair<'_, Rule>> {
    TwParser::parse(Rule::file, text).ok()?.next()
}

#[allow(clippy::result_large_err)]
/// Parses one file. A syntax error stops the parse: one diagnostic, at the place it was found.
pub fn parse(file: FileId, text: &str) -> Result<File, Diagnostic> {
    parse_with(file, text, false).map_err(|e| e.0)
}

/// How a parse failed: where the grammar stopped, or on a size limit checked around it.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Failure {
    /// The grammar: every item before the one holding the error was read.
    Grammar,
    /// Nesting or operand limits: nothing is known of the rest of the file.
    Limit,
}

/// [`parse`], the parser collecting what it expected from the start when `detailed` (one
/// pass for a text that is likely to fail, as in error recovery; otherwise a failed parse
/// is run again to collect it). Both give the same result.
fn parse_with(
    file: FileId,
    text: &str,
    detailed: bool,
) -> Result<File, Box<(Diagnostic, Failure)>> {
    if let Some(pos) = too_deep(text) {
        return Err(Box::new((
            Diagnostic::error(
                "E0001",
                format!("syntax error: brackets nested more than {MAX_DEPTH} deep"),
            )
            .at(file, pos..pos + 1, "too deep")
            .with_help("split the expression with `let` definitions"),
            Failure::Limit,
        )));
    }
    if detailed {
        pest::set_error_detail(true);
    }
    let parsed = TwParser::parse(Rule::file, text);
    if detailed {
        pest::set_error_detail(false);
    }
    let mut pairs = match parsed {
        Ok(p) => p,
        Err(e) => {
            let detail = if detailed { expected(&e) } else { detail(text) };
            return Err(Box::new((
                syntax_error(file, text, e, detail),
                Failure::Grammar,
            )));
        }
    };
    let root = next(&mut pairs);
    if let Some(sp) = too_long(root.clone()) {
        return Err(Box::new((Diagnostic::error(
            "E0001",
            format!("syntax error: an expression with more than {MAX_OPERANDS} operands or {MAX_PREFIX} signs in a row"),
        )
        .at(file, sp.start..sp.start + 1, "this expression is too long")
        .with_help("split the expression with `let` definitions"), Failure::Limit)));
    }
    let mut items = Vec::new();
    for p in root.into_inner() {
        if p.as_rule() == Rule::EOI {
            break;
        }
        items.push(item(p));
    }
    Ok(File { items })
}

const MAX_DEPTH: usize = 32;
const MAX_OPERANDS: usize = 256;
const MAX_PREFIX: usize = 16;

/// The position of the first bracket nested deeper than `MAX_DEPTH` (outside quotes and
/// comments), which would make the parser and the checker recurse too far.
fn too_deep(text: &str) -> Option<usize> {
    let b = text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'"' | b'\'' => {
                let q = b[i];
                i += 1;
                while i < b.len() && b[i] != q && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'(' | b'{' | b'[' => {
                depth += 1;
                if depth > MAX_DEPTH {
                    return Some(i);
                }
            }
            b')' | b'}' | b']' => depth = depth.saturating_sub(1),
            _ => {}
        }
        i += 1;
    }
    None
}

/// The span of the first expression with too many operands or prefix signs in a row.
fn too_long(p: Pair<Rule>) -> Option<Span> {
    let mut stack = vec![p];
    while let Some(p) = stack.pop() {
        if p.as_rule() == Rule::expr {
            let mut operands = 0;
            let mut run = 0;
            for q in p.clone().into_inner() {
                match q.as_rule() {
                    Rule::not_op | Rule::neg_op => {
                        run += 1;
                        if run > MAX_PREFIX {
                            return Some(span(&p));
                        }
                    }
                    _ => {
                        run = 0;
                        operands += 1;
                    }
                }
            }
            if operands > 2 * MAX_OPERANDS {
                return Some(span(&p));
            }
        }
        stack.extend(p.into_inner());
    }
    None
}

fn human(rule: &Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::ident => "a name",
        Rule::number => "a number",
        Rule::int => "a whole number",
        Rule::string => "a quoted map row",
        Rule::char_lit => "a quoted character like `'L'`",
        Rule::bool_lit => "`true` or `false`",
        Rule::expr | Rule::if_expr | Rule::call | Rule::path => "an expression",
        Rule::use_decl => "`use`",
        Rule::tile_decl => "`tile`",
        Rule::kind_decl => "`kind`",
        Rule::prim_decl => "`primitive`",
        Rule::let_decl => "`let`",
        Rule::map_decl => "`map`",
        Rule::agent_decl => "`agent`",
        Rule::place_decl => "`place`",
        Rule::couple_decl => "`couple`",
        Rule::set_decl => "`set`",
        Rule::start_decl => "`start`",
        Rule::goal_decl => "`goal`",
        Rule::observe_decl => "`observe`",
        Rule::gravity_decl => "`gravity`",
        Rule::every_decl => "`every`",
        Rule::EOI => "the end of the file",
        Rule::state_decl | Rule::kw_state => "`state`",
        Rule::param_decl | Rule::kw_param => "`param`",
        Rule::radius_decl | Rule::kw_radius => "`radius`",
        Rule::solid_decl | Rule::kw_solid => "`solid`",
        Rule::kw_empty => "`empty`",
        Rule::on_decl | Rule::kw_on => "`on`",
        Rule::event | Rule::kw_init | Rule::kw_interact | Rule::change_event | Rule::kw_change => {
            "an event (`init`, `interact`, `change(VAR)`)"
        }
        Rule::kw_when => "`when`",
        Rule::reverse_clause | Rule::kw_reverse => "`reverse`",
        Rule::kw_once => "`once`",
        Rule::draw_decl | Rule::kw_draw => "`draw`",
        Rule::kw_glyph => "`glyph`",
        Rule::kw_hand => "`hand`",
        Rule::available_clause | Rule::kw_available => "`available`",
        Rule::effect_clause | Rule::kw_effect => "`effect`",
        Rule::cell_decl | Rule::kw_cell => "`cell`",
        Rule::legend_decl | Rule::kw_legend => "`legend`",
        Rule::legend_entry => "a legend entry like `'L' = ladder`",
        Rule::rows_decl | Rule::kw_rows => "`rows`",
        Rule::size_decl | Rule::kw_size => "`size`",
        Rule::var_decl | Rule::kw_var => "`var`",
        Rule::kw_at => "`at`",
        Rule::kw_step => "`step`",
        Rule::inits => "`{`",
        Rule::init | Rule::observe_entry => "`NAME = EXPR`",
        Rule::couple_source | Rule::couple_target | Rule::var_path => "`object.variable`",
        Rule::couple_arrow | Rule::one_way | Rule::two_way => "`->` or `=>`",
        Rule::block => "`{`",
        Rule::if_stmt | Rule::assign_stmt | Rule::call_stmt => "a statement",
        Rule::not_op => "`!`",
        Rule::neg_op => "`-`",
        r if is_infix(*r) => "an operator",
        Rule::type_name => "a type (`bool`, `num` or a kind)",
        _ => return None,
    })
}

/// The furthest position the parser reached in a failed parse, and what it expected there
/// (literal tokens included). Pest collects this only when asked (a process-wide switch), so
/// it is asked only while a failed file is parsed again.
fn detail(text: &str) -> Option<(usize, Vec<String>)> {
    pest::set_error_detail(true);
    let r = TwParser::parse(Rule::file, text);
    pest::set_error_detail(false);
    expected(&r.err()?)
}

/// What [`detail`] gives, from a failed parse that collected it.
fn expected(e: &pest::error::Error<Rule>) -> Option<(usize, Vec<String>)> {
    let a = e.parse_attempts()?;
    let mut out = vec![];
    for t in a.expected_tokens() {
        let token = t.to_string();
        let ok = !token.trim().is_empty()
            && token != "//"
            && !token.contains("..")
            && token != "_"
            && token
                .chars()
                .all(|c| c.is_ascii_punctuation() || c.is_ascii_lowercase());
        if ok {
            out.push(format!("`{token}`"));
        }
    }
    if out.is_empty() {
        return None;
    }
    Some((a.max_position, out))
}

fn syntax_error(
    file: FileId,
    text: &str,
    e: pest::error::Error<Rule>,
    detail: Option<(usize, Vec<String>)>,
) -> Diagnostic {
    use pest::error::{ErrorVariant, InputLocation};
    let mut pos = match e.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    let mut extra = vec![];
    if let Some((p, tokens)) = detail {
        if p > pos && p <= text.len() {
            pos = p;
            extra = tokens;
        }
    }
    let pos = pos.min(text.len());
    // The span: the word (or character) at the position.
    let rest = &text[pos..];
    let len = match rest.chars().next() {
        None => 0,
        Some(first) if first.is_alphanumeric() || first == '_' => rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(rest.len()),
        Some(first) => first.len_utf8(),
    };
    let found = if rest.is_empty() {
        "the end of the file".to_string()
    } else {
        format!("`{}`", crate::diag::shown(&rest[..len], 40))
    };
    let mut expected: Vec<&str> = if !extra.is_empty() {
        extra.iter().map(String::as_str).collect()
    } else {
        match &e.variant {
            ErrorVariant::ParsingError { positives, .. } => {
                positives.iter().filter_map(human).collect()
            }
            ErrorVariant::CustomError { .. } => Vec::new(),
        }
    };
    expected.sort();
    expected.dedup();
    // the parts of an expression say less than "an expression"
    if expected.contains(&"an expression") {
        expected.retain(|e| {
            !matches!(
                *e,
                "`!`" | "`-`" | "`true` or `false`" | "a name" | "a number"
            )
        });
    }
    let label = if expected.is_empty() {
        "not expected here".to_string()
    } else {
        format!("expected {}", join_or(&expected))
    };
    let mut d = Diagnostic::error("E0001", format!("syntax error: unexpected {found}")).at(
        file,
        pos..pos + len,
        label,
    );
    if rest.starts_with('"') || rest.starts_with('\'') {
        d = d.with_help("a quoted text must end on the same line");
    } else if ITEM_WORDS.contains(&&rest[..len]) && expected.contains(&"an expression") {
        d = d.with_help("the expression before it is not finished");
    } else if ITEM_WORDS.contains(&&rest[..len]) && pos > 0 {
        d = d.with_help(format!(
            "`{}` starts a new item here; is a `}}` or `)` missing before it?",
            &rest[..len]
        ));
    }
    d
}

/// The words that start an item.
pub(crate) const ITEM_WORDS: &[&str] = &[
    "use",
    "tile",
    "kind",
    "primitive",
    "let",
    "map",
    "agent",
    "place",
    "couple",
    "set",
    "start",
    "goal",
    "observe",
    "gravity",
    "every",
];

fn join_or(items: &[&str]) -> String {
    match items.len() {
        0 => String::new(),
        1 => items[0].to_string(),
        n => format!("{} or {}", items[..n - 1].join(", "), items[n - 1]),
    }
}

fn span(p: &Pair<Rule>) -> Span {
    let s = p.as_span();
    s.start()..s.end()
}

fn ident(p: Pair<Rule>) -> Ident {
    Ident {
        name: p.as_str().to_string(),
        span: span(&p),
    }
}

/// A quoted string's text without its quotes, and the text's span.
fn unquoted(p: &Pair<Rule>) -> (String, Span) {
    let s = span(p);
    let t = p.as_str();
    (t[1..t.len() - 1].to_string(), s.start + 1..s.end - 1)
}

fn draw_decl(p: Pair<Rule>) -> DrawDecl {
    let sp = span(&p);
    let mut it = p.into_inner();
    let _ = next(&mut it); // `draw`
    let shape = ident(next(&mut it));
    let colour = unquoted(&next(&mut it));
    let mut d = DrawDecl {
        shape,
        colour,
        glyph: None,
        hand: None,
        when: None,
        span: sp,
    };
    while let Some(k) = it.next() {
        match k.as_rule() {
            Rule::kw_glyph => d.glyph = Some(unquoted(&next(&mut it))),
            Rule::kw_hand => d.hand = Some(expr(next(&mut it))),
            _ => d.when = Some(expr(next(&mut it))),
        }
    }
    d
}

fn item(p: Pair<Rule>) -> Item {
    let sp = span(&p);
    match p.as_rule() {
        Rule::use_decl => Item::Use(ident(first(p))),
        Rule::tile_decl => {
            let mut it = p.into_inner();
            let name = ident(next(&mut it));
            let (mut solid, mut empty) = (false, false);
            let mut draws = vec![];
            if let Some(body) = it.next() {
                for f in body.into_inner() {
                    match f.as_rule() {
                        Rule::kw_solid => solid = true,
                        Rule::draw_decl => draws.push(draw_decl(f)),
                        _ => empty = true,
                    }
                }
            }
            Item::Tile(TileDecl {
                name,
                draws,
                solid,
                empty,
            })
        }
        Rule::kind_decl => {
            let mut it = p.into_inner();
            let name = ident(next(&mut it));
            let mut k = KindDecl {
                name,
                states: vec![],
                params: vec![],
                radius: None,
                solid: None,
                lets: vec![],
                handlers: vec![],
                draws: vec![],
                span: sp,
            };
            for ki in it {
                match ki.as_rule() {
                    Rule::state_decl => k.states.push(var_decl(ki)),
                    Rule::param_decl => k.params.push(var_decl(ki)),
                    Rule::radius_decl => k.radius = Some(expr(nth(ki, 1))),
                    Rule::solid_decl => k.solid = Some(expr(nth(ki, 2))),
                    Rule::let_decl => k.lets.push(let_decl(ki)),
                    Rule::on_decl => k.handlers.push(handler(ki)),
                    Rule::draw_decl => k.draws.push(draw_decl(ki)),
                    r => unreachable!("kind item {r:?}"),
                }
            }
            Item::Kind(k)
        }
        Rule::prim_decl => {
            let mut it = p.into_inner();
            let name = ident(next(&mut it));
            let mut pd = PrimDecl {
                name,
                reverse: None,
                once: false,
                available: vec![],
                effect: vec![],
                span: sp,
            };
            for x in it {
                match x.as_rule() {
                    Rule::reverse_clause => pd.reverse = Some(ident(nth(x, 1))),
                    Rule::kw_once => pd.once = true,
                    Rule::available_clause => pd.available.push(expr(nth(x, 1))),
                    Rule::effect_clause => pd.effect.push(block(nth(x, 1))),
                    r => unreachable!("primitive item {r:?}"),
                }
            }
            Item::Primitive(pd)
        }
        Rule::let_decl => Item::Let(let_decl(p)),
        Rule::map_decl => {
            let mut m = MapDecl {
                cell: None,
                legend: vec![],
                rows: vec![],
                has_rows: false,
                span: sp,
            };
            for x in p.into_inner() {
                match x.as_rule() {
                    Rule::cell_decl => {
                        let n = nth(x, 1);
                        m.cell = Some((n.as_str().parse().unwrap_or(0.0), span(&n)));
                    }
                    Rule::legend_decl => {
                        for e in x.into_inner().skip(1) {
                            let mut it = e.into_inner();
                            let c = next(&mut it);
                            let ch = given(c.as_str()[1..].chars().next());
                            m.legend.push(LegendEntry {
                                ch,
                                ch_span: span(&c),
                                tile: ident(next(&mut it)),
                            });
                        }
                    }
                    Rule::rows_decl => {
                        m.has_rows = true;
                        for s in x.into_inner().skip(1) {
                            let sp = span(&s);
                            let t = s.as_str();
                            m.rows
                                .push((t[1..t.len() - 1].to_string(), sp.start + 1..sp.end - 1));
                        }
                    }
                    r => unreachable!("map item {r:?}"),
                }
            }
            Item::Map(m)
        }
        Rule::agent_decl => {
            let mut a = AgentDecl {
                size: None,
                vars: vec![],
            };
            for x in p.into_inner() {
                match x.as_rule() {
                    Rule::size_decl => {
                        let xs = span(&x);
                        let mut it = x.into_inner().skip(1);
                        let w = next(&mut it).as_str().parse().unwrap_or(0.0);
                        let h = next(&mut it).as_str().parse().unwrap_or(0.0);
                        a.size = Some((w, h, xs));
                    }
                    _ => a.vars.push(var_decl(x)),
                }
            }
            Item::Agent(a)
        }
        Rule::place_decl => {
            let mut it = p.into_inner();
            let name = ident(next(&mut it));
            let kind = ident(next(&mut it));
            it.next(); // at
            let c = next(&mut it);
            let r = next(&mut it);
            let num = |p: &Pair<Rule>| p.as_str().parse::<i64>().unwrap_or(i64::MAX);
            let mut inits = vec![];
            if let Some(b) = it.next() {
                for i in b.into_inner() {
                    let mut ii = i.into_inner();
                    let n = ident(next(&mut ii));
                    inits.push((n, expr(next(&mut ii))));
                }
            }
            Item::Place(PlaceDecl {
                name,
                kind,
                col: (num(&c), span(&c)),
                row: (num(&r), span(&r)),
                inits,
                span: sp,
            })
        }
        Rule::couple_decl => {
            let mut it = p.into_inner();
            let mut source_not = None;
            let mut source = None;
            for x in next(&mut it).into_inner() {
                match x.as_rule() {
                    Rule::not_op => source_not = Some(span(&x)),
                    _ => source = Some(var_path(x)),
                }
            }
            let arrow = next(&mut it);
            let one_way = first(arrow.clone()).as_rule() == Rule::one_way;
            let arrow = span(&arrow);
            let targets = it
                .map(|t| {
                    let mut neg = false;
                    let mut path = None;
                    for x in t.into_inner() {
                        match x.as_rule() {
                            Rule::not_op => neg = true,
                            _ => path = Some(var_path(x)),
                        }
                    }
                    (neg, given(path))
                })
                .collect();
            Item::Couple(CoupleDecl {
                source: given(source),
                source_not,
                one_way,
                arrow,
                targets,
            })
        }
        Rule::set_decl => {
            let mut it = p.into_inner();
            let path = var_path(next(&mut it));
            Item::Set(SetDecl {
                path,
                value: expr(next(&mut it)),
            })
        }
        Rule::start_decl => Item::Start(block(first(p))),
        Rule::goal_decl => Item::Goal(expr(first(p))),
        Rule::observe_decl => Item::Observe(ObserveDecl {
            entries: p
                .into_inner()
                .map(|e| {
                    let mut it = e.into_inner();
                    let n = ident(next(&mut it));
                    (n, expr(next(&mut it)))
                })
                .collect(),
            span: sp,
        }),
        Rule::gravity_decl => {
            let mut it = p.into_inner();
            let amount = expr(next(&mut it));
            it.next();
            Item::Gravity(GravityDecl {
                amount,
                when: expr(next(&mut it)),
                span: sp,
            })
        }
        Rule::every_decl => Item::Every(block(nth(p, 1))),
        r => unreachable!("item {r:?}"),
    }
}

fn var_decl(p: Pair<Rule>) -> VarDecl {
    let mut it = p.into_inner().skip(1);
    let name = ident(next(&mut it));
    let ty = ident(first(next(&mut it)));
    VarDecl {
        name,
        ty,
        init: it.next().map(expr),
    }
}

fn let_decl(p: Pair<Rule>) -> LetDecl {
    let mut it = p.into_inner();
    LetDecl {
        name: ident(next(&mut it)),
        value: expr(next(&mut it)),
    }
}

fn var_path(p: Pair<Rule>) -> VarPath {
    let mut it = p.into_inner();
    VarPath {
        object: ident(next(&mut it)),
        field: ident(next(&mut it)),
    }
}

fn handler(p: Pair<Rule>) -> Handler {
    let mut events = vec![];
    let mut guard = None;
    let mut body = None;
    for x in p.into_inner() {
        match x.as_rule() {
            Rule::kw_on | Rule::kw_when => {}
            Rule::event => {
                let e = first(x);
                events.push(match e.as_rule() {
                    Rule::kw_init => Event::Init(span(&e)),
                    Rule::kw_interact => Event::Interact(span(&e)),
                    _ => Event::Change(ident(nth(e, 1))),
                });
            }
            Rule::expr => guard = Some(expr(x)),
            Rule::block => body = Some(block(x)),
            r => unreachable!("handler {r:?}"),
        }
    }
    Handler {
        events,
        guard,
        body: given(body),
    }
}

fn block(p: Pair<Rule>) -> Block {
    let sp = span(&p);
    Block {
        stmts: p.into_inner().map(stmt).collect(),
        span: sp,
    }
}

fn stmt(p: Pair<Rule>) -> Stmt {
    let sp = span(&p);
    match p.as_rule() {
        Rule::if_stmt => {
            let mut it = p.into_inner();
            let cond = expr(next(&mut it));
            let then = block(next(&mut it));
            let els = it.next().map(|e| match e.as_rule() {
                Rule::block => block(e),
                _ => {
                    let s = span(&e);
                    Block {
                        stmts: vec![stmt(e)],
                        span: s,
                    }
                }
            });
            Stmt::If {
                cond,
                then,
                els,
                span: sp,
            }
        }
        Rule::assign_stmt => {
            let mut it = p.into_inner();
            let target = next(&mut it).into_inner().map(ident).collect();

            Stmt::Assign {
                target,
                value: expr(next(&mut it)),
                span: sp,
            }
        }
        Rule::call_stmt => {
            let c = first(p);
            let mut it = c.into_inner();
            let name = ident(next(&mut it));
            Stmt::Call {
                name,
                args: it.map(expr).collect(),
                span: sp,
            }
        }
        r => unreachable!("stmt {r:?}"),
    }
}

fn pratt() -> &'static PrattParser<Rule> {
    use std::sync::OnceLock;
    static P: OnceLock<PrattParser<Rule>> = OnceLock::new();
    P.get_or_init(|| {
        PrattParser::new()
            .op(Op::infix(Rule::or_op, Assoc::Left))
            .op(Op::infix(Rule::and_op, Assoc::Left))
            .op(Op::infix(Rule::eq_op, Assoc::Left)
                | Op::infix(Rule::ne_op, Assoc::Left)
                | Op::infix(Rule::lt_op, Assoc::Left)
                | Op::infix(Rule::le_op, Assoc::Left)
                | Op::infix(Rule::gt_op, Assoc::Left)
                | Op::infix(Rule::ge_op, Assoc::Left))
            .op(Op::infix(Rule::add_op, Assoc::Left) | Op::infix(Rule::sub_op, Assoc::Left))
            .op(Op::infix(Rule::mul_op, Assoc::Left) | Op::infix(Rule::div_op, Assoc::Left))
            .op(Op::prefix(Rule::not_op) | Op::prefix(Rule::neg_op))
    })
}

fn expr(p: Pair<Rule>) -> Expr {
    debug_assert_eq!(p.as_rule(), Rule::expr);
    pratt()
        .map_primary(primary)
        .map_prefix(|op, e| {
            let s = op.as_span().start()..e.span.end;
            let o = if op.as_rule() == Rule::not_op {
                UnOp::Not
            } else {
                UnOp::Neg
            };
            Expr {
                kind: ExprKind::Unary(o, Box::new(e)),
                span: s,
            }
        })
        .map_infix(|l, op, r| {
            let o = match op.as_rule() {
                Rule::or_op => BinOp::Or,
                Rule::and_op => BinOp::And,
                Rule::eq_op => BinOp::Eq,
                Rule::ne_op => BinOp::Ne,
                Rule::lt_op => BinOp::Lt,
                Rule::le_op => BinOp::Le,
                Rule::gt_op => BinOp::Gt,
                Rule::ge_op => BinOp::Ge,
                Rule::add_op => BinOp::Add,
                Rule::sub_op => BinOp::Sub,
                Rule::mul_op => BinOp::Mul,
                _ => BinOp::Div,
            };
            let s = l.span.start..r.span.end;
            Expr {
                kind: ExprKind::Binary(o, Box::new(l), Box::new(r)),
                span: s,
            }
        })
        .parse(p.into_inner())
}

fn primary(p: Pair<Rule>) -> Expr {
    let mut sp = span(&p);
    if p.as_rule() == Rule::path {
        // `x` alone: the rule's span holds the blank space its optional `.field` skipped.
        if let Some(last) = p.clone().into_inner().last() {
            sp.end = last.as_span().end();
        }
    }
    let kind = match p.as_rule() {
        Rule::number => ExprKind::Num(p.as_str().parse().unwrap_or(f64::NAN)),
        Rule::bool_lit => ExprKind::Bool(p.as_str() == "true"),
        Rule::path => ExprKind::Path(p.into_inner().map(ident).collect()),
        Rule::call => {
            let mut it = p.into_inner();
            let name = ident(next(&mut it));
            ExprKind::Call(name, it.map(expr).collect())
        }
        Rule::if_expr => {
            let mut it = p.into_inner();
            let c = expr(next(&mut it));
            let a = expr(next(&mut it));
            let e = next(&mut it);
            let b = if e.as_rule() == Rule::if_expr {
                primary(e)
            } else {
                expr(e)
            };
            ExprKind::If(Box::new(c), Box::new(a), Box::new(b))
        }
        Rule::expr => return expr(p),
        r => unreachable!("primary {r:?}"),
    };
    Expr { kind, span: sp }
}

/// Whether a rule is a binary operator of an expression.
pub(crate) fn is_infix(r: Rule) -> bool {
    matches!(
        r,
        Rule::or_op
            | Rule::and_op
            | Rule::eq_op
            | Rule::ne_op
            | Rule::le_op
            | Rule::ge_op
            | Rule::lt_op
            | Rule::gt_op
            | Rule::add_op
            | Rule::sub_op
            | Rule::mul_op
            | Rule::div_op
    )
}
