//! `tsc fmt` for `.tw`: one canonical layout of a file that parses.
//!
//! The layout:
//! - one item, member, statement or entry a line; blocks indented by four spaces, `{` at the
//!   end of the line that opens them, `}` on a line of its own;
//! - one space around binary operators, after `,` and `:`, around `=` and arrows; none after a
//!   sign (`!x`, `-x`), inside brackets, or before `(` of a call;
//! - a block with one assignment or call (`effect { move(0, -stride) }`), an `if` whose
//!   blocks are such (`if up { a = 1 } else { a = 2 }`), and an object's initial values
//!   (`{ closed = true }`) stay on one line when they hold no comment and fit in
//!   [`WIDTH`] columns;
//! - blank lines: at most one in a row, kept where the source had any between two lines;
//!   none at the start or end of a block or the file;
//! - `;` separators are dropped (the grammar never needs them), and the trailing comma of
//!   one-line initial values; a several-line list has one after every entry.
//!
//! Kept as written: every comment (a comment on a line of its own stays on a line of its own;
//! one after code stays after that code, aligned with the comments of the lines next to it),
//! every number, name and string (map rows verbatim). Expressions are not re-wrapped: an
//! expression stays on one line unless a comment inside it ends one.
//!
//! The printer walks the grammar's parse tree and prints each token in source order; the
//! text between two tokens can hold only white space, `;` and comments, so every comment is
//! found where it was and nothing else can be dropped.

use super::parse::{self, is_infix, Rule};
use crate::diag::{Diagnostic, FileId};
use pest::iterators::Pair;

/// The width that one-line blocks must fit in.
pub const WIDTH: usize = 100;

/// Extra indentation of a line that continues a construct a comment broke.
const CONTINUE: usize = 4;

/// The file in canonical layout; its syntax errors when it does not parse (the same as
/// `tsc check` gives).
pub fn format_source(text: &str, file: FileId) -> Result<String, Vec<Diagnostic>> {
    parse::parse_all(file, text)?;
    let Some(root) = parse::tree(text) else {
        return Err(vec![internal(file, "the file parsed once and not again")]);
    };
    let mut p = Printer::new(text);
    p.file(root);
    match p.broken {
        Some(at) => Err(vec![internal(
            file,
            &format!("the printer lost its place at byte {at}"),
        )]),
        None => Ok(p.finish()),
    }
}

fn internal(file: FileId, what: &str) -> Diagnostic {
    Diagnostic::error("E0008", format!("internal error of the formatter: {what}"))
        .at(file, 0..0, "while formatting this file")
        .with_help("the file is left as it was; please report it with the file attached")
}

/// What comes before the next token.
#[derive(Clone, Copy, PartialEq)]
enum Break {
    /// Nothing: it follows on the line.
    None,
    /// One space.
    Space,
    /// A new line at the block's indentation; `blank` when a blank line of the source
    /// before it is kept.
    Line { blank: bool },
}

/// A line of the output.
enum Out {
    Blank,
    /// Code, and the comment after it.
    Code {
        indent: usize,
        code: String,
        comment: Option<String>,
    },
    /// A comment on a line of its own.
    Comment {
        indent: usize,
        text: String,
    },
}

/// The source between two tokens: its comments (start, end, line breaks before each) and
/// where the next token starts, with the line breaks before it.
struct Gap {
    comments: Vec<(usize, usize, usize)>,
    end: usize,
    breaks: usize,
}

fn scan_gap(src: &str, from: usize) -> Gap {
    let b = src.as_bytes();
    let mut i = from;
    let mut breaks = 0;
    let mut comments = vec![];
    loop {
        match b.get(i) {
            Some(b' ' | b'\t' | b'\r' | b';') => i += 1,
            Some(b'\n') => {
                breaks += 1;
                i += 1;
            }
            Some(b'/') if b.get(i + 1) == Some(&b'/') => {
                let s = i;
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                comments.push((s, i, breaks));
                breaks = 0;
            }
            _ => break,
        }
    }
    Gap {
        comments,
        end: i,
        breaks,
    }
}

struct Printer<'a> {
    src: &'a str,
    /// Where the source has been read to.
    cursor: usize,
    out: Vec<Out>,
    /// The line being printed: its indentation, code and comment.
    indent_of_line: usize,
    line: String,
    comment: Option<String>,
    /// The indentation of the block being printed.
    indent: usize,
    next: Break,
    /// A comment ended the line: the next token starts a new one (continuing the construct).
    must_break: bool,
    /// Nothing printed yet in this block (no blank line before the first line).
    fresh: bool,
    /// Where the printer found a token other than the one it expected (a bug).
    broken: Option<usize>,
}

impl<'a> Printer<'a> {
    fn new(src: &'a str) -> Printer<'a> {
        Printer {
            src,
            cursor: 0,
            out: vec![],
            indent_of_line: 0,
            line: String::new(),
            comment: None,
            indent: 0,
            next: Break::Line { blank: false },
            must_break: false,
            fresh: true,
            broken: None,
        }
    }

    fn end_line(&mut self) {
        if !self.line.is_empty() || self.comment.is_some() {
            self.out.push(Out::Code {
                indent: self.indent_of_line,
                code: std::mem::take(&mut self.line),
                comment: self.comment.take(),
            });
        }
    }

    fn blank_line(&mut self) {
        if !matches!(self.out.last(), None | Some(Out::Blank)) {
            self.out.push(Out::Blank);
        }
    }

    /// Prints the comments of a gap: one on the line of the token before it after that
    /// token, the others on lines of their own (at the block's indentation when the next
    /// token starts a line, else continuing the construct).
    fn comments(&mut self, comments: &[(usize, usize, usize)]) {
        let at_line = matches!(self.next, Break::Line { .. });
        for &(s, e, breaks) in comments {
            let text = self.src[s..e].trim_end().to_string();
            if breaks == 0 && !self.line.is_empty() {
                self.comment = Some(text);
            } else {
                self.end_line();
                if breaks >= 2 && !self.fresh {
                    self.blank_line();
                }
                let indent = if at_line {
                    self.indent
                } else {
                    self.indent + CONTINUE
                };
                self.out.push(Out::Comment { indent, text });
                self.fresh = false;
            }
            self.must_break = true;
        }
    }

    /// Prints the comments before the next token, at the block's indentation (those before a
    /// block's `}` belong inside it).
    fn flush_comments(&mut self) {
        let gap = scan_gap(self.src, self.cursor);
        self.next = Break::Line { blank: false };
        self.comments(&gap.comments);
        if let Some(&(_, e, _)) = gap.comments.last() {
            self.cursor = e;
        }
    }

    /// Prints the source's token at `start..end`.
    fn put(&mut self, start: usize, end: usize) {
        if self.broken.is_some() {
            return;
        }
        let gap = scan_gap(self.src, self.cursor);
        if gap.end != start {
            self.broken = Some(gap.end);
            return;
        }
        self.comments(&gap.comments);
        match self.next {
            Break::Line { blank } => {
                self.end_line();
                if blank && !self.fresh && gap.breaks >= 2 {
                    self.blank_line();
                }
                self.indent_of_line = self.indent;
            }
            _ if self.must_break => {
                self.end_line();
                self.indent_of_line = self.indent + CONTINUE;
            }
            Break::Space => self.line.push(' '),
            Break::None => {}
        }
        self.must_break = false;
        self.fresh = false;
        self.next = Break::None;
        self.line.push_str(&self.src[start..end]);
        self.cursor = end;
    }

    fn tok(&mut self, p: &Pair<'_, Rule>) {
        let s = p.as_span();
        // `sub_op` is `"-" ~ !">"`: its span runs on over the blank space (and comments)
        // before the look-ahead.
        let end = if p.as_rule() == Rule::sub_op {
            s.start() + 1
        } else {
            s.end()
        };
        self.put(s.start(), end);
    }

    /// Prints the literal `lit`, the source's next token.
    fn lit(&mut self, lit: &str) {
        let at = scan_gap(self.src, self.cursor).end;
        if self.src[at..].starts_with(lit) {
            self.put(at, at + lit.len());
        } else if self.broken.is_none() {
            self.broken = Some(at);
        }
    }

    /// A `,` the source may or may not have: read when it is there, printed when `print`.
    fn comma(&mut self, print: bool) {
        let at = scan_gap(self.src, self.cursor).end;
        if self.src[at..].starts_with(',') {
            if print {
                self.put(at, at + 1);
            } else {
                let gap = scan_gap(self.src, self.cursor);
                self.comments(&gap.comments);
                self.cursor = at + 1;
            }
        } else if print {
            self.line.push(',');
        }
    }

    fn sp(&mut self) {
        if self.next == Break::None {
            self.next = Break::Space;
        }
    }

    fn line_break(&mut self) {
        self.next = Break::Line { blank: true };
    }

    /// The column the next token would start at, on this line.
    fn column(&self) -> usize {
        let base = if self.line.is_empty() {
            self.indent
        } else {
            self.indent_of_line + self.line.chars().count()
        };
        base + usize::from(self.next == Break::Space)
    }

    fn has_comment(&self, p: &Pair<'_, Rule>) -> bool {
        // Inside statements, expressions and initial values `//` is only ever a comment
        // (no strings there).
        p.as_str().contains("//")
    }

    fn finish(mut self) -> String {
        let gap = scan_gap(self.src, self.cursor);
        self.next = Break::Line { blank: false };
        self.comments(&gap.comments);
        self.end_line();
        while matches!(self.out.last(), Some(Out::Blank)) {
            self.out.pop();
        }
        render(&self.out)
    }

    // ---- items ----------------------------------------------------------------------

    fn file(&mut self, root: Pair<'_, Rule>) {
        for item in root.into_inner() {
            if item.as_rule() == Rule::EOI {
                continue;
            }
            self.line_break();
            self.item(item);
        }
    }

    fn item(&mut self, p: Pair<'_, Rule>) {
        let rule = p.as_rule();
        let kids: Vec<Pair<'_, Rule>> = p.into_inner().collect();
        match rule {
            Rule::use_decl => {
                self.lit("use");
                self.words(&kids);
            }
            Rule::tile_decl => {
                self.lit("tile");
                self.sp();
                self.tok(&kids[0]);
                if let Some(body) = kids.get(1) {
                    self.sp();
                    self.lit("{");
                    let words: Vec<Pair<'_, Rule>> = body.clone().into_inner().collect();
                    for w in &words {
                        self.sp();
                        if w.as_rule() == Rule::draw_decl {
                            self.draw(w);
                        } else {
                            self.tok(w);
                        }
                    }
                    if !words.is_empty() {
                        self.sp();
                    }
                    self.lit("}");
                }
            }
            Rule::kind_decl => {
                self.lit("kind");
                self.sp();
                self.tok(&kids[0]);
                self.sp();
                self.members(&kids[1..], Self::member);
            }
            Rule::prim_decl => {
                self.lit("primitive");
                self.sp();
                self.tok(&kids[0]);
                let mut rest = 1;
                while let Some(k) = kids.get(rest) {
                    match k.as_rule() {
                        Rule::reverse_clause => {
                            let w: Vec<_> = k.clone().into_inner().collect();
                            self.words(&w);
                        }
                        Rule::kw_once => {
                            self.sp();
                            self.tok(k);
                        }
                        _ => break,
                    }
                    rest += 1;
                }
                self.sp();
                self.members(&kids[rest..], Self::member);
            }
            Rule::let_decl => {
                self.lit("let");
                self.sp();
                self.tok(&kids[0]);
                self.equals_expr(&kids[1]);
            }
            Rule::map_decl => {
                self.lit("map");
                self.sp();
                self.members(&kids, Self::member);
            }
            Rule::agent_decl => {
                self.lit("agent");
                self.sp();
                self.members(&kids, Self::member);
            }
            Rule::place_decl => {
                self.lit("place");
                self.sp();
                self.tok(&kids[0]);
                self.lit(":");
                self.sp();
                self.tok(&kids[1]);
                self.sp();
                self.tok(&kids[2]);
                self.sp();
                self.lit("(");
                self.tok(&kids[3]);
                self.lit(",");
                self.sp();
                self.tok(&kids[4]);
                self.lit(")");
                if let Some(inits) = kids.get(5) {
                    self.sp();
                    self.inits(inits);
                }
            }
            Rule::couple_decl => {
                self.lit("couple");
                for (i, k) in kids.iter().enumerate() {
                    if i > 2 {
                        self.lit(",");
                    }
                    self.sp();
                    match k.as_rule() {
                        Rule::couple_arrow => {
                            let arrow: Vec<_> = k.clone().into_inner().collect();
                            self.tok(&arrow[0]);
                        }
                        _ => self.signed_path(k),
                    }
                }
            }
            Rule::set_decl => {
                self.lit("set");
                self.sp();
                self.var_path(&kids[0]);
                self.equals_expr(&kids[1]);
            }
            Rule::start_decl => {
                self.lit("start");
                self.sp();
                self.block(&kids[0]);
            }
            Rule::goal_decl => {
                self.lit("goal");
                self.sp();
                self.expr(&kids[0]);
            }
            Rule::observe_decl => {
                self.lit("observe");
                self.sp();
                self.members(&kids, Self::member);
            }
            Rule::gravity_decl => {
                self.lit("gravity");
                self.sp();
                self.expr(&kids[0]);
                self.sp();
                self.tok(&kids[1]);
                self.sp();
                self.expr(&kids[2]);
            }
            Rule::every_decl => {
                self.lit("every");
                self.words(&kids[..1]);
                self.sp();
                self.block(&kids[1]);
            }
            _ => self.broken = Some(self.cursor),
        }
    }

    /// Words, each after a space.
    fn words(&mut self, words: &[Pair<'_, Rule>]) {
        for w in words {
            self.sp();
            self.tok(w);
        }
    }

    /// ` = EXPR`.
    fn equals_expr(&mut self, e: &Pair<'_, Rule>) {
        self.sp();
        self.lit("=");
        self.sp();
        self.expr(e);
    }

    /// `{`, each member on a line of its own, `}`; `{}` when there is none and no comment.
    fn members<'i>(&mut self, items: &[Pair<'i, Rule>], each: fn(&mut Self, Pair<'i, Rule>)) {
        self.lit("{");
        if items.is_empty() && scan_gap(self.src, self.cursor).comments.is_empty() {
            self.lit("}");
            return;
        }
        self.indent += 4;
        self.fresh = true;
        for it in items {
            self.line_break();
            each(self, it.clone());
        }
        self.flush_comments();
        self.indent -= 4;
        self.next = Break::Line { blank: false };
        self.lit("}");
    }

    /// A member of a kind, primitive, map, legend, rows, agent or observe block; or a
    /// statement.
    fn member(&mut self, p: Pair<'_, Rule>) {
        let rule = p.as_rule();
        let kids: Vec<Pair<'_, Rule>> = p.clone().into_inner().collect();
        match rule {
            Rule::state_decl | Rule::param_decl | Rule::var_decl => {
                self.tok(&kids[0]);
                self.sp();
                self.tok(&kids[1]);
                self.lit(":");
                self.sp();
                self.tok(&kids[2]);
                if let Some(e) = kids.get(3) {
                    self.equals_expr(e);
                }
            }
            Rule::radius_decl | Rule::available_clause => {
                self.tok(&kids[0]);
                self.sp();
                self.expr(&kids[1]);
            }
            Rule::solid_decl => {
                self.tok(&kids[0]);
                self.words(&kids[1..2]);
                self.sp();
                self.expr(&kids[2]);
            }
            Rule::let_decl => self.item(p),
            Rule::on_decl => {
                self.tok(&kids[0]);
                let mut first = true;
                for k in &kids[1..] {
                    match k.as_rule() {
                        Rule::event => {
                            if !first {
                                self.lit(",");
                            }
                            first = false;
                            self.sp();
                            self.event(k);
                        }
                        Rule::kw_when => {
                            self.sp();
                            self.tok(k);
                        }
                        Rule::expr => {
                            self.sp();
                            self.expr(k);
                        }
                        _ => {
                            self.sp();
                            self.block(k);
                        }
                    }
                }
            }
            Rule::effect_clause => {
                self.tok(&kids[0]);
                self.sp();
                self.block(&kids[1]);
            }
            Rule::cell_decl | Rule::size_decl => {
                self.tok(&kids[0]);
                self.words(&kids[1..]);
            }
            Rule::legend_decl | Rule::rows_decl => {
                self.tok(&kids[0]);
                self.sp();
                self.members(&kids[1..], Self::member);
            }
            Rule::legend_entry => {
                self.tok(&kids[0]);
                self.sp();
                self.lit("=");
                self.sp();
                self.tok(&kids[1]);
            }
            Rule::string => self.tok(&p),
            Rule::draw_decl => self.draw(&p),
            Rule::observe_entry => {
                self.tok(&kids[0]);
                self.equals_expr(&kids[1]);
            }
            Rule::if_stmt | Rule::assign_stmt | Rule::call_stmt => self.stmt(&p),
            _ => self.broken = Some(self.cursor),
        }
    }

    /// `draw SHAPE "#colour" [glyph "G"] [hand NUMBER] [when CONDITION]`.
    fn draw(&mut self, p: &Pair<'_, Rule>) {
        for (i, k) in p.clone().into_inner().enumerate() {
            if i > 0 {
                self.sp();
            }
            if k.as_rule() == Rule::expr {
                self.expr(&k);
            } else {
                self.tok(&k);
            }
        }
    }

    fn event(&mut self, p: &Pair<'_, Rule>) {
        let kids: Vec<_> = p.clone().into_inner().collect();
        let k = &kids[0];
        if k.as_rule() == Rule::change_event {
            let c: Vec<_> = k.clone().into_inner().collect();
            self.tok(&c[0]);
            self.lit("(");
            self.tok(&c[1]);
            self.lit(")");
        } else {
            self.tok(k);
        }
    }

    /// An object's initial values: on one line when they hold no comment and fit.
    fn inits(&mut self, p: &Pair<'_, Rule>) {
        let kids: Vec<_> = p.clone().into_inner().collect();
        let flat = kids.iter().map(flat_init).collect::<Vec<_>>().join(", ");
        let one_line = !self.has_comment(p) && self.column() + flat.len() + 4 <= WIDTH;
        if kids.is_empty() && !self.has_comment(p) {
            self.lit("{");
            self.lit("}");
        } else if one_line {
            self.lit("{");
            for (i, k) in kids.iter().enumerate() {
                if i > 0 {
                    self.lit(",");
                }
                self.sp();
                self.init(k);
            }
            self.comma(false);
            self.sp();
            self.lit("}");
        } else {
            self.lit("{");
            self.indent += 4;
            self.fresh = true;
            for k in &kids {
                self.line_break();
                self.init(k);
                self.comma(true);
            }
            self.flush_comments();
            self.indent -= 4;
            self.next = Break::Line { blank: false };
            self.lit("}");
        }
    }

    fn init(&mut self, p: &Pair<'_, Rule>) {
        let kids: Vec<_> = p.clone().into_inner().collect();
        self.tok(&kids[0]);
        self.equals_expr(&kids[1]);
    }

    fn var_path(&mut self, p: &Pair<'_, Rule>) {
        let kids: Vec<_> = p.clone().into_inner().collect();
        self.tok(&kids[0]);
        self.lit(".");
        self.tok(&kids[1]);
    }

    /// A couple's source or target: `[!]object.variable`.
    fn signed_path(&mut self, p: &Pair<'_, Rule>) {
        for k in p.clone().into_inner() {
            match k.as_rule() {
                Rule::not_op => self.tok(&k),
                _ => self.var_path(&k),
            }
        }
    }

    // ---- statements -----------------------------------------------------------------

    /// A statement block: on one line when it holds one assignment or call, no comment,
    /// and fits.
    fn block(&mut self, p: &Pair<'_, Rule>) {
        let stmts: Vec<_> = p.clone().into_inner().collect();
        let one_line = stmts.len() == 1
            && simple(&stmts[0])
            && !self.has_comment(p)
            && self.column() + flat_stmt(&stmts[0]).len() + 4 <= WIDTH;
        if one_line {
            self.lit("{");
            self.sp();
            self.stmt(&stmts[0]);
            self.sp();
            self.lit("}");
        } else {
            self.members(&stmts, |s, p| s.stmt(&p));
        }
    }

    fn stmt(&mut self, p: &Pair<'_, Rule>) {
        let kids: Vec<_> = p.clone().into_inner().collect();
        match p.as_rule() {
            Rule::assign_stmt => {
                self.path(&kids[0]);
                self.equals_expr(&kids[1]);
            }
            Rule::call_stmt => self.call(&kids[0]),
            Rule::if_stmt => {
                let flat = one_line_if(p)
                    && !self.has_comment(p)
                    && self.column() + flat_stmt(p).len() <= WIDTH;
                self.if_stmt(p, flat);
            }
            _ => self.broken = Some(self.cursor),
        }
    }

    fn if_stmt(&mut self, p: &Pair<'_, Rule>, flat: bool) {
        let kids: Vec<_> = p.clone().into_inner().collect();
        self.lit("if");
        self.sp();
        self.expr(&kids[0]);
        self.sp();
        self.branch(&kids[1], flat);
        if let Some(other) = kids.get(2) {
            self.sp();
            self.lit("else");
            self.sp();
            if other.as_rule() == Rule::if_stmt {
                self.if_stmt(other, flat);
            } else {
                self.branch(other, flat);
            }
        }
    }

    fn branch(&mut self, block: &Pair<'_, Rule>, flat: bool) {
        let stmts: Vec<_> = block.clone().into_inner().collect();
        if flat {
            self.lit("{");
            self.sp();
            self.stmt(&stmts[0]);
            self.sp();
            self.lit("}");
        } else {
            self.members(&stmts, |s, p| s.stmt(&p));
        }
    }

    // ---- expressions ----------------------------------------------------------------

    fn expr(&mut self, p: &Pair<'_, Rule>) {
        for k in p.clone().into_inner() {
            match k.as_rule() {
                Rule::not_op | Rule::neg_op => self.tok(&k),
                r if is_infix(r) => {
                    self.sp();
                    self.tok(&k);
                    self.sp();
                }
                _ => self.primary(&k),
            }
        }
    }

    fn primary(&mut self, p: &Pair<'_, Rule>) {
        match p.as_rule() {
            Rule::expr => {
                self.lit("(");
                self.expr(p);
                self.lit(")");
            }
            Rule::call => self.call(p),
            Rule::path => self.path(p),
            Rule::if_expr => {
                let kids: Vec<_> = p.clone().into_inner().collect();
                self.lit("if");
                self.sp();
                self.expr(&kids[0]);
                self.sp();
                self.braced_expr(&kids[1]);
                self.sp();
                self.lit("else");
                self.sp();
                if kids[2].as_rule() == Rule::if_expr {
                    self.primary(&kids[2]);
                } else {
                    self.braced_expr(&kids[2]);
                }
            }
            _ => self.tok(p),
        }
    }

    fn braced_expr(&mut self, e: &Pair<'_, Rule>) {
        self.lit("{");
        self.sp();
        self.expr(e);
        self.sp();
        self.lit("}");
    }

    fn call(&mut self, p: &Pair<'_, Rule>) {
        let kids: Vec<_> = p.clone().into_inner().collect();
        self.tok(&kids[0]);
        self.lit("(");
        for (i, a) in kids[1..].iter().enumerate() {
            if i > 0 {
                self.lit(",");
                self.sp();
            }
            self.expr(a);
        }
        self.lit(")");
    }

    fn path(&mut self, p: &Pair<'_, Rule>) {
        let kids: Vec<_> = p.clone().into_inner().collect();
        self.tok(&kids[0]);
        if let Some(field) = kids.get(1) {
            self.lit(".");
            self.tok(field);
        }
    }
}

/// An assignment or a call: what a one-line block holds.
fn simple(stmt: &Pair<'_, Rule>) -> bool {
    matches!(stmt.as_rule(), Rule::assign_stmt | Rule::call_stmt)
}

/// An `if` statement whose every block holds one assignment or call.
fn one_line_if(p: &Pair<'_, Rule>) -> bool {
    p.clone().into_inner().skip(1).all(|k| match k.as_rule() {
        Rule::if_stmt => one_line_if(&k),
        _ => {
            let stmts: Vec<_> = k.into_inner().collect();
            stmts.len() == 1 && simple(&stmts[0])
        }
    })
}

// ---- one-line forms, to measure -----------------------------------------------------

fn flat_stmt(p: &Pair<'_, Rule>) -> String {
    let kids: Vec<_> = p.clone().into_inner().collect();
    match p.as_rule() {
        Rule::assign_stmt => format!("{} = {}", flat_expr(&kids[0]), flat_expr(&kids[1])),
        Rule::call_stmt => flat_expr(&kids[0]),
        Rule::if_stmt => {
            let mut s = format!("if {} {}", flat_expr(&kids[0]), flat_block(&kids[1]));
            if let Some(other) = kids.get(2) {
                s.push_str(" else ");
                s.push_str(&if other.as_rule() == Rule::if_stmt {
                    flat_stmt(other)
                } else {
                    flat_block(other)
                });
            }
            s
        }
        _ => p.as_str().to_string(),
    }
}

fn flat_block(p: &Pair<'_, Rule>) -> String {
    let stmts: Vec<String> = p.clone().into_inner().map(|s| flat_stmt(&s)).collect();
    format!("{{ {} }}", stmts.join(" "))
}

fn flat_init(p: &Pair<'_, Rule>) -> String {
    let kids: Vec<_> = p.clone().into_inner().collect();
    format!("{} = {}", kids[0].as_str(), flat_expr(&kids[1]))
}

/// An expression, a path or a call on one line, as the printer lays it out.
fn flat_expr(p: &Pair<'_, Rule>) -> String {
    let kids: Vec<_> = p.clone().into_inner().collect();
    match p.as_rule() {
        Rule::expr => {
            let mut s = String::new();
            for k in &kids {
                match k.as_rule() {
                    Rule::not_op | Rule::neg_op => s.push_str(k.as_str()),
                    r if is_infix(r) => {
                        s.push(' ');
                        s.push_str(k.as_str().trim_end());
                        s.push(' ');
                    }
                    Rule::expr => {
                        s.push('(');
                        s.push_str(&flat_expr(k));
                        s.push(')');
                    }
                    _ => s.push_str(&flat_expr(k)),
                }
            }
            s
        }
        Rule::call => {
            let args: Vec<String> = kids[1..].iter().map(flat_expr).collect();
            format!("{}({})", kids[0].as_str(), args.join(", "))
        }
        Rule::path => kids
            .iter()
            .map(|k| k.as_str())
            .collect::<Vec<_>>()
            .join("."),
        Rule::if_expr => {
            let other = if kids[2].as_rule() == Rule::if_expr {
                flat_expr(&kids[2])
            } else {
                format!("{{ {} }}", flat_expr(&kids[2]))
            };
            format!(
                "if {} {{ {} }} else {other}",
                flat_expr(&kids[0]),
                flat_expr(&kids[1])
            )
        }
        _ => p.as_str().to_string(),
    }
}

/// The lines as text: comments after code aligned over each run of lines that have one, two
/// spaces after the longest code.
fn render(out: &[Out]) -> String {
    let mut text = String::new();
    let mut i = 0;
    while i < out.len() {
        // A run of code lines with comments.
        let mut j = i;
        let mut width = 0;
        while let Some(Out::Code {
            indent,
            code,
            comment: Some(_),
        }) = out.get(j)
        {
            width = width.max(indent + code.chars().count());
            j += 1;
        }
        if j > i {
            for line in &out[i..j] {
                if let Out::Code {
                    indent,
                    code,
                    comment: Some(c),
                } = line
                {
                    let w = indent + code.chars().count();
                    text.push_str(&" ".repeat(*indent));
                    text.push_str(code);
                    if !code.is_empty() {
                        text.push_str(&" ".repeat(width - w + 2));
                    }
                    text.push_str(c);
                    text.push('\n');
                }
            }
            i = j;
            continue;
        }
        match &out[i] {
            Out::Blank => {}
            Out::Code { indent, code, .. } => {
                text.push_str(&" ".repeat(*indent));
                text.push_str(code);
            }
            Out::Comment { indent, text: c } => {
                text.push_str(&" ".repeat(*indent));
                text.push_str(c);
            }
        }
        text.push('\n');
        i += 1;
    }
    text
}
