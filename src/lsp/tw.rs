//! What the language server knows of a `.tw` file: every name it defines or uses (with the
//! stdlib modules it uses), resolved as the checker resolves them, for hover, definition,
//! references, rename, completion and the outline.

use crate::world::ast::{self, Expr, ExprKind, Ident, Item, Stmt};
use crate::world::check::{
    AGENT_FIELDS, BUILTIN_CONSTS, BUILTIN_FNS, BUILTIN_STMTS, OBJECT_FIELDS,
};
use crate::world::parse::parse_all;
use std::collections::HashMap;
use std::ops::Range;

/// What a name is.
#[derive(Debug, Clone, PartialEq)]
pub enum What {
    Tile,
    Kind,
    /// A state or parameter of the kind, of this type.
    Field {
        kind: String,
        ty: String,
    },
    Primitive,
    /// A `let`, global or of a kind.
    Let {
        kind: Option<String>,
    },
    /// A placed object of this kind, at (column, row).
    Object {
        kind: String,
        at: (i64, i64),
    },
    AgentVar,
    /// A state variable of `observe`.
    StateVar,
    /// A stdlib module (defined at the start of its file).
    Module,
}

impl What {
    /// A word for it, as the outline and hover say.
    pub fn word(&self) -> &'static str {
        match self {
            What::Tile => "tile",
            What::Kind => "kind",
            What::Field { .. } => "field",
            What::Primitive => "primitive",
            What::Let { .. } => "let",
            What::Object { .. } => "object",
            What::AgentVar => "agent variable",
            What::StateVar => "state variable",
            What::Module => "module",
        }
    }
}

/// A definition: a name, what it is, where (file index, the name's span) and the whole of its
/// declaration (for hover).
#[derive(Debug, Clone)]
pub struct Def {
    pub name: String,
    pub what: What,
    pub file: usize,
    pub span: Range<usize>,
    pub decl: Range<usize>,
}

/// A use of a definition.
#[derive(Debug, Clone)]
pub struct Ref {
    pub file: usize,
    pub span: Range<usize>,
    pub def: usize,
}

/// A file of the index: the document (0) or a stdlib module.
#[derive(Debug, Clone)]
pub struct File {
    /// `None` for the document, the module's name otherwise.
    pub module: Option<String>,
    pub text: String,
}

/// The names of a document and the modules it uses.
#[derive(Debug, Clone, Default)]
pub struct Index {
    pub files: Vec<File>,
    pub defs: Vec<Def>,
    pub refs: Vec<Ref>,
}

/// Indexes a document that parses; `None` when it does not.
pub fn index(text: &str) -> Option<Index> {
    let doc = parse_all(0, text).ok()?;
    let mut files = vec![File {
        module: None,
        text: text.to_string(),
    }];
    let mut trees = vec![doc];
    // the modules it uses, recursively, each once
    let mut k = 0;
    while k < trees.len() {
        let uses: Vec<String> = trees[k]
            .items
            .iter()
            .filter_map(|it| match it {
                Item::Use(m) => Some(m.name.clone()),
                _ => None,
            })
            .collect();
        for m in uses {
            if files.iter().any(|f| f.module.as_deref() == Some(&m)) {
                continue;
            }
            let Some(src) = crate::world::stdlib_module(&m) else {
                continue;
            };
            let Ok(tree) = parse_all(files.len(), src) else {
                continue;
            };
            files.push(File {
                module: Some(m),
                text: src.to_string(),
            });
            trees.push(tree);
        }
        k += 1;
    }
    let mut b = Builder {
        ix: Index {
            files,
            defs: vec![],
            refs: vec![],
        },
        by_name: HashMap::new(),
        fields: HashMap::new(),
        kind_lets: HashMap::new(),
    };
    for (f, t) in trees.iter().enumerate() {
        b.defs(f, t);
    }
    for (f, t) in trees.iter().enumerate() {
        b.refs(f, t);
    }
    Some(b.ix)
}

struct Builder {
    ix: Index,
    /// Global names: (what word, name) → definition.
    by_name: HashMap<(&'static str, String), usize>,
    /// Per kind: its fields by name.
    fields: HashMap<String, HashMap<String, usize>>,
    /// Per kind: its lets by name.
    kind_lets: HashMap<String, HashMap<String, usize>>,
}

fn lines_around(text: &str, span: Range<usize>) -> Range<usize> {
    let a = text[..span.start.min(text.len())]
        .rfind('\n')
        .map_or(0, |i| i + 1);
    let b = text[span.end.min(text.len())..]
        .find('\n')
        .map_or(text.len(), |i| span.end + i);
    a..b
}

impl Builder {
    fn def(&mut self, file: usize, id: &Ident, what: What, decl: Range<usize>) -> usize {
        let decl = lines_around(&self.ix.files[file].text, decl);
        self.ix.defs.push(Def {
            name: id.name.clone(),
            what,
            file,
            span: id.span.clone(),
            decl,
        });
        self.ix.defs.len() - 1
    }

    fn global(&mut self, file: usize, id: &Ident, what: What, decl: Range<usize>) {
        let word = what.word();
        let d = self.def(file, id, what, decl);
        self.by_name.entry((word, id.name.clone())).or_insert(d);
    }

    fn defs(&mut self, f: usize, t: &ast::File) {
        if let Some(m) = self.ix.files[f].module.clone() {
            let id = Ident {
                name: m,
                span: 0..0,
            };
            self.global(f, &id, What::Module, 0..0);
        }
        for it in &t.items {
            match it {
                Item::Tile(t) => {
                    let s = t.name.span.clone();
                    self.global(f, &t.name, What::Tile, s);
                }
                Item::Kind(k) => {
                    self.global(f, &k.name, What::Kind, k.span.clone());
                    let mut fields = HashMap::new();
                    for v in k.states.iter().chain(&k.params) {
                        let end = v.init.as_ref().map_or(v.ty.span.end, |e| e.span.end);
                        let d = self.def(
                            f,
                            &v.name,
                            What::Field {
                                kind: k.name.name.clone(),
                                ty: v.ty.name.clone(),
                            },
                            v.name.span.start..end,
                        );
                        fields.entry(v.name.name.clone()).or_insert(d);
                    }
                    let mut lets = HashMap::new();
                    for l in &k.lets {
                        let d = self.def(
                            f,
                            &l.name,
                            What::Let {
                                kind: Some(k.name.name.clone()),
                            },
                            l.name.span.start..l.value.span.end,
                        );
                        lets.entry(l.name.name.clone()).or_insert(d);
                    }
                    self.fields.insert(k.name.name.clone(), fields);
                    self.kind_lets.insert(k.name.name.clone(), lets);
                }
                Item::Primitive(p) => self.global(f, &p.name, What::Primitive, p.span.clone()),
                Item::Let(l) => {
                    let decl = l.name.span.start..l.value.span.end;
                    self.global(f, &l.name, What::Let { kind: None }, decl);
                }
                Item::Place(p) => {
                    let what = What::Object {
                        kind: p.kind.name.clone(),
                        at: (p.col.0, p.row.0),
                    };
                    self.global(f, &p.name, what, p.span.clone());
                }
                Item::Agent(a) => {
                    for v in &a.vars {
                        let end = v.init.as_ref().map_or(v.ty.span.end, |e| e.span.end);
                        self.global(f, &v.name, What::AgentVar, v.name.span.start..end);
                    }
                }
                Item::Observe(o) => {
                    for (n, e) in &o.entries {
                        self.global(f, n, What::StateVar, n.span.start..e.span.end);
                    }
                }
                _ => {}
            }
        }
    }

    fn find(&self, word: &'static str, name: &str) -> Option<usize> {
        self.by_name.get(&(word, name.to_string())).copied()
    }

    fn r#ref(&mut self, file: usize, id: &Ident, def: Option<usize>) {
        if let Some(def) = def {
            self.ix.refs.push(Ref {
                file,
                span: id.span.clone(),
                def,
            });
        }
    }

    fn field(&self, kind: &str, name: &str) -> Option<usize> {
        self.fields.get(kind)?.get(name).copied()
    }

    /// The kind of an object.
    fn kind_of_object(&self, def: usize) -> Option<String> {
        match &self.ix.defs[def].what {
            What::Object { kind, .. } => Some(kind.clone()),
            _ => None,
        }
    }

    fn refs(&mut self, f: usize, t: &ast::File) {
        for it in &t.items {
            match it {
                Item::Use(m) => {
                    let d = self.find("module", &m.name);
                    self.r#ref(f, m, d);
                }
                Item::Kind(k) => {
                    let kind = Some(k.name.name.as_str());
                    for v in k.states.iter().chain(&k.params) {
                        let d = self.find("kind", &v.ty.name);
                        self.r#ref(f, &v.ty, d);
                        if let Some(e) = &v.init {
                            self.expr(f, e, kind);
                        }
                    }
                    for e in k.radius.iter().chain(&k.solid) {
                        self.expr(f, e, kind);
                    }
                    for l in &k.lets {
                        self.expr(f, &l.value, kind);
                    }
                    for d in &k.draws {
                        if let Some(w) = &d.when {
                            self.expr(f, w, kind);
                        }
                    }
                    for h in &k.handlers {
                        for ev in &h.events {
                            if let ast::Event::Change(id) = ev {
                                let d = self.field(&k.name.name, &id.name);
                                self.r#ref(f, id, d);
                            }
                        }
                        if let Some(g) = &h.guard {
                            self.expr(f, g, kind);
                        }
                        self.block(f, &h.body, kind);
                    }
                }
                Item::Primitive(p) => {
                    if let Some(r) = &p.reverse {
                        let d = self.find("primitive", &r.name);
                        self.r#ref(f, r, d);
                    }
                    for e in &p.available {
                        self.expr(f, e, None);
                    }
                    for b in &p.effect {
                        self.block(f, b, None);
                    }
                }
                Item::Let(l) => self.expr(f, &l.value, None),
                Item::Map(m) => {
                    for e in &m.legend {
                        let d = self.find("tile", &e.tile.name);
                        self.r#ref(f, &e.tile, d);
                    }
                }
                Item::Agent(a) => {
                    for v in &a.vars {
                        if let Some(e) = &v.init {
                            self.expr(f, e, None);
                        }
                    }
                }
                Item::Place(p) => {
                    let d = self.find("kind", &p.kind.name);
                    self.r#ref(f, &p.kind, d);
                    for (n, e) in &p.inits {
                        let d = self.field(&p.kind.name, &n.name);
                        self.r#ref(f, n, d);
                        self.expr(f, e, None);
                    }
                }
                Item::Couple(c) => {
                    self.var_path(f, &c.source);
                    for (_, t) in &c.targets {
                        self.var_path(f, t);
                    }
                }
                Item::Set(s) => {
                    self.var_path(f, &s.path);
                    self.expr(f, &s.value, None);
                }
                Item::Start(b) | Item::Every(b) => self.block(f, b, None),
                Item::Goal(e) => self.expr(f, e, None),
                Item::Observe(o) => {
                    for (_, e) in &o.entries {
                        self.expr(f, e, None);
                    }
                }
                Item::Gravity(g) => {
                    self.expr(f, &g.amount, None);
                    self.expr(f, &g.when, None);
                }
                Item::Tile(_) => {}
            }
        }
    }

    /// `object.field` (couple, set) or `kind.param` (set).
    fn var_path(&mut self, f: usize, p: &ast::VarPath) {
        if let Some(o) = self.find("object", &p.object.name) {
            self.r#ref(f, &p.object, Some(o));
            let k = self.kind_of_object(o);
            let d = k.and_then(|k| self.field(&k, &p.field.name));
            self.r#ref(f, &p.field, d);
        } else if let Some(k) = self.find("kind", &p.object.name) {
            self.r#ref(f, &p.object, Some(k));
            let d = self.field(&p.object.name, &p.field.name);
            self.r#ref(f, &p.field, d);
        }
    }

    fn block(&mut self, f: usize, b: &ast::Block, kind: Option<&str>) {
        for s in &b.stmts {
            match s {
                Stmt::Assign { target, value, .. } => {
                    self.path(f, target, kind);
                    self.expr(f, value, kind);
                }
                Stmt::Call { args, .. } => {
                    for a in args {
                        self.expr(f, a, kind);
                    }
                }
                Stmt::If {
                    cond, then, els, ..
                } => {
                    self.expr(f, cond, kind);
                    self.block(f, then, kind);
                    if let Some(e) = els {
                        self.block(f, e, kind);
                    }
                }
            }
        }
    }

    fn expr(&mut self, f: usize, e: &Expr, kind: Option<&str>) {
        match &e.kind {
            ExprKind::Path(p) => self.path(f, p, kind),
            ExprKind::Call(_, args) => {
                for a in args {
                    self.expr(f, a, kind);
                }
            }
            ExprKind::Unary(_, x) => self.expr(f, x, kind),
            ExprKind::Binary(_, x, y) => {
                self.expr(f, x, kind);
                self.expr(f, y, kind);
            }
            ExprKind::If(c, x, y) => {
                self.expr(f, c, kind);
                self.expr(f, x, kind);
                self.expr(f, y, kind);
            }
            ExprKind::Num(_) | ExprKind::Bool(_) => {}
        }
    }

    /// A name or `a.b` as the checker reads it: in a kind, its own fields and lets first;
    /// then the global lets, objects, kinds and tiles.
    fn path(&mut self, f: usize, p: &[Ident], kind: Option<&str>) {
        let Some(first) = p.first() else { return };
        let second = p.get(1);
        let n = first.name.as_str();
        if n == "agent" {
            if let Some(s) = second {
                let d = self.find("agent variable", &s.name);
                self.r#ref(f, s, d);
            }
            return;
        }
        if n == "self" {
            if let (Some(k), Some(s)) = (kind, second) {
                let d = self.field(k, &s.name);
                self.r#ref(f, s, d);
            }
            return;
        }
        if let Some(k) = kind {
            if let Some(d) = self.field(k, n) {
                self.r#ref(f, first, Some(d));
                // a parameter of a kind's type: `key.x`
                if let (Some(s), What::Field { ty, .. }) = (second, self.ix.defs[d].what.clone()) {
                    let d2 = self.field(&ty, &s.name);
                    self.r#ref(f, s, d2);
                }
                return;
            }
            if let Some(d) = self.kind_lets.get(k).and_then(|l| l.get(n)).copied() {
                self.r#ref(f, first, Some(d));
                return;
            }
        }
        if let Some(d) = self.find("let", n) {
            self.r#ref(f, first, Some(d));
        } else if let Some(o) = self.find("object", n) {
            self.r#ref(f, first, Some(o));
            if let Some(s) = second {
                let d = self.kind_of_object(o).and_then(|k| self.field(&k, &s.name));
                self.r#ref(f, s, d);
            }
        } else if let Some(k) = self.find("kind", n) {
            self.r#ref(f, first, Some(k));
            if let Some(s) = second {
                let d = self.field(n, &s.name);
                self.r#ref(f, s, d);
            }
        } else if let Some(t) = self.find("tile", n) {
            self.r#ref(f, first, Some(t));
        }
    }
}

impl Index {
    /// The definition named at `offset` of the document: a use or the definition itself.
    pub fn def_at(&self, offset: usize) -> Option<usize> {
        let hit = |s: &Range<usize>| s.start <= offset && offset <= s.end && s.end > s.start;
        self.refs
            .iter()
            .find(|r| r.file == 0 && hit(&r.span))
            .map(|r| r.def)
            .or_else(|| self.defs.iter().position(|d| d.file == 0 && hit(&d.span)))
    }

    /// The span (in the document) of the name at `offset`, if it names a definition.
    pub fn name_at(&self, offset: usize) -> Option<Range<usize>> {
        let hit = |s: &Range<usize>| s.start <= offset && offset <= s.end && s.end > s.start;
        self.refs
            .iter()
            .filter(|r| r.file == 0)
            .map(|r| &r.span)
            .chain(self.defs.iter().filter(|d| d.file == 0).map(|d| &d.span))
            .find(|s| hit(s))
            .cloned()
    }

    /// Every place (file, span) that names `def`: its definition first, then its uses.
    pub fn occurrences(&self, def: usize) -> Vec<(usize, Range<usize>)> {
        let d = &self.defs[def];
        let mut out = vec![(d.file, d.span.clone())];
        out.extend(
            self.refs
                .iter()
                .filter(|r| r.def == def)
                .map(|r| (r.file, r.span.clone())),
        );
        out
    }

    /// Markdown for a hover on `def`: what it is, its declaration, the comment above it.
    pub fn hover(&self, def: usize) -> String {
        let d = &self.defs[def];
        let text = &self.files[d.file].text;
        let head = match &d.what {
            What::Field { kind, ty } => format!("field `{}` of kind `{kind}`: `{ty}`", d.name),
            What::Object { kind, at } => {
                format!("object `{}`: kind `{kind}` at ({}, {})", d.name, at.0, at.1)
            }
            What::Let { kind: Some(k) } => format!("`let {}` of kind `{k}`", d.name),
            w => format!("{} `{}`", w.word(), d.name),
        };
        let place = match &self.files[d.file].module {
            Some(m) => format!(" (stdlib `{m}`)"),
            None => String::new(),
        };
        let mut out = format!("{head}{place}\n");
        if d.what != What::Module {
            let decl: Vec<&str> = text[d.decl.clone()].lines().collect();
            let shown: Vec<&str> = decl.iter().take(14).copied().collect();
            out.push_str("\n```tw\n");
            out.push_str(&dedent(&shown));
            if decl.len() > shown.len() {
                out.push_str("\n    …");
            }
            out.push_str("\n```\n");
        }
        if let What::Object { kind, .. } = &d.what {
            if let Some(k) = self.kind_def(kind) {
                let fields = self.fields_of(kind);
                if !fields.is_empty() {
                    out.push_str(&format!("\nkind `{kind}`: "));
                    let f: Vec<String> = fields
                        .iter()
                        .map(|&i| {
                            let fd = &self.defs[i];
                            self.files[fd.file].text[fd.decl.clone()].trim().to_string()
                        })
                        .collect();
                    out.push_str(&f.join("; "));
                    out.push('\n');
                }
                let doc = doc_comment(&self.files[self.defs[k].file].text, self.defs[k].decl.start);
                if !doc.is_empty() {
                    out.push('\n');
                    out.push_str(&doc);
                    out.push('\n');
                }
            }
        }
        let doc = doc_comment(text, d.decl.start);
        if !doc.is_empty() {
            out.push('\n');
            out.push_str(&doc);
            out.push('\n');
        }
        out
    }

    /// The definition of kind `name`.
    pub fn kind_def(&self, name: &str) -> Option<usize> {
        self.defs
            .iter()
            .position(|d| d.what == What::Kind && d.name == name)
    }

    /// The fields of kind `name`, in order.
    pub fn fields_of(&self, name: &str) -> Vec<usize> {
        (0..self.defs.len())
            .filter(|&i| matches!(&self.defs[i].what, What::Field { kind, .. } if kind == name))
            .collect()
    }

    /// The names completion offers after `word.`: an object's, a kind's or `agent`'s fields,
    /// with what each is.
    pub fn members(&self, word: &str, offset: usize) -> Vec<(String, String)> {
        let named = |w: &str| {
            self.defs
                .iter()
                .find(|d| d.name == word && d.what.word() == w)
        };
        let mut out: Vec<(String, String)> = vec![];
        let kind_fields = |k: &str, out: &mut Vec<(String, String)>| {
            for i in self.fields_of(k) {
                let d = &self.defs[i];
                if let What::Field { ty, .. } = &d.what {
                    out.push((d.name.clone(), format!("{ty} (field of {k})")));
                }
            }
        };
        if word == "agent" {
            for f in AGENT_FIELDS {
                out.push((f.to_string(), "the agent's".into()));
            }
            for d in self.defs.iter().filter(|d| d.what == What::AgentVar) {
                out.push((d.name.clone(), "agent variable".into()));
            }
        } else if word == "self" {
            // the kind whose declaration holds the cursor
            if let Some(k) = self
                .defs
                .iter()
                .find(|d| d.what == What::Kind && d.file == 0 && d.decl.contains(&offset))
            {
                kind_fields(&k.name.clone(), &mut out);
                for f in OBJECT_FIELDS {
                    out.push((f.to_string(), "every object's".into()));
                }
            }
        } else if let Some(o) = named("object") {
            if let What::Object { kind, .. } = &o.what {
                kind_fields(kind, &mut out);
            }
            for f in OBJECT_FIELDS {
                out.push((f.to_string(), "every object's".into()));
            }
        } else if named("kind").is_some() {
            kind_fields(word, &mut out);
        }
        out
    }

    /// The names completion offers where an expression or item goes: keywords, builtins and
    /// every definition, with what each is.
    pub fn names(&self) -> Vec<(String, String)> {
        let mut out: Vec<(String, String)> = vec![];
        for k in keywords() {
            out.push((k.to_string(), "keyword".into()));
        }
        for f in BUILTIN_FNS {
            out.push((f.to_string(), "function".into()));
        }
        for s in BUILTIN_STMTS {
            out.push((s.to_string(), "statement".into()));
        }
        for c in BUILTIN_CONSTS {
            out.push((c.to_string(), "constant".into()));
        }
        for d in &self.defs {
            if matches!(d.what, What::Field { .. } | What::StateVar | What::AgentVar) {
                continue;
            }
            if out.iter().any(|(n, _)| *n == d.name) {
                continue;
            }
            let detail = match &d.what {
                What::Object { kind, .. } => format!("object ({kind})"),
                w => w.word().to_string(),
            };
            out.push((d.name.clone(), detail));
        }
        out
    }

    /// The legend of the document's map: (character, tile).
    pub fn legend(&self) -> Vec<(char, String)> {
        let Ok(f) = parse_all(0, &self.files[0].text) else {
            return vec![];
        };
        f.items
            .iter()
            .filter_map(|it| match it {
                Item::Map(m) => Some(m),
                _ => None,
            })
            .flat_map(|m| m.legend.iter().map(|e| (e.ch, e.tile.name.clone())))
            .collect()
    }
}

/// The words of the language besides those that start items ([`crate::world::parse`]'s):
/// members, clauses, statements and expressions.
const MEMBER_WORDS: &[&str] = &[
    "if",
    "else",
    "true",
    "false",
    "state",
    "param",
    "radius",
    "solid",
    "empty",
    "when",
    "on",
    "init",
    "interact",
    "change",
    "reverse",
    "once",
    "available",
    "effect",
    "cell",
    "legend",
    "rows",
    "size",
    "var",
    "at",
    "step",
    "draw",
    "glyph",
    "hand",
    "self",
];

/// The words of the language: those that start items, members, statements and expressions.
pub fn keywords() -> impl Iterator<Item = &'static str> {
    crate::world::parse::ITEM_WORDS
        .iter()
        .chain(MEMBER_WORDS)
        .copied()
}

/// The `//` lines right above the line at `start`, without their slashes.
fn doc_comment(text: &str, start: usize) -> String {
    let before = &text[..start.min(text.len())];
    let mut lines: Vec<&str> = vec![];
    for l in before.lines().rev() {
        let t = l.trim();
        if let Some(c) = t.strip_prefix("//") {
            lines.push(c.strip_prefix(' ').unwrap_or(c));
        } else {
            break;
        }
    }
    lines.reverse();
    lines.join("\n")
}

/// Lines without the indentation they share.
fn dedent(lines: &[&str]) -> String {
    let cut = lines
        .iter()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.len() - l.trim_start().len())
        .min()
        .unwrap_or(0);
    lines
        .iter()
        .map(|l| l.get(cut..).unwrap_or(l.trim_start()))
        .collect::<Vec<_>>()
        .join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    const W: &str = "use platform\nuse objects\nmap {\n    cell 48\n    legend {\n        '/' = wall\n        ' ' = open\n    }\n    rows {\n        \"////\"\n        \"/  /\"\n        \"////\"\n    }\n}\nplace h: lever at (1, 1) { up = true }\nplace d: door at (2, 1)\ncouple h.up -> d.closed\nstart {\n    agent.x = 72\n    agent.y = 48\n}\ngoal !d.closed && h.up\nobserve {\n    x = agent.x / width\n}\n";

    fn at(text: &str, needle: &str, nth: usize) -> usize {
        text.match_indices(needle).nth(nth).unwrap().0
    }

    #[test]
    fn uses_resolve_to_their_definitions_across_the_stdlib() {
        let ix = index(W).unwrap();
        // `h` in the goal is the object
        let d = ix.def_at(at(W, "h.up", 1)).unwrap();
        assert_eq!(ix.defs[d].name, "h");
        assert!(matches!(ix.defs[d].what, What::Object { .. }));
        // `up` in the goal is the lever's field, defined in the stdlib
        let d = ix.def_at(at(W, "h.up", 1) + 2).unwrap();
        assert_eq!(ix.defs[d].name, "up");
        assert_eq!(ix.files[ix.defs[d].file].module.as_deref(), Some("objects"));
        // the kind `lever` of `place h`
        let d = ix.def_at(at(W, "lever", 0)).unwrap();
        assert_eq!(ix.defs[d].what, What::Kind);
        // `wall` in the legend is the platform's tile
        let d = ix.def_at(at(W, "wall", 0)).unwrap();
        assert_eq!(ix.defs[d].what, What::Tile);
        // every use of `h`: its place, the couple, the goal
        let h = ix.def_at(at(W, "place h", 0) + 6).unwrap();
        assert_eq!(ix.occurrences(h).len(), 3);
        // a kind's own field inside a handler (`up = !up` in the lever) resolves in the stdlib
        let objects = ix
            .files
            .iter()
            .position(|f| f.module.as_deref() == Some("objects"))
            .unwrap();
        assert!(ix
            .refs
            .iter()
            .any(|r| r.file == objects
                && r.def == ix.defs.iter().position(|x| x.name == "up").unwrap()));
    }

    #[test]
    fn hover_says_what_a_name_is_with_its_declaration_and_comment() {
        let ix = index(W).unwrap();
        let h = ix.def_at(at(W, "h.up", 1)).unwrap();
        let s = ix.hover(h);
        assert!(s.contains("object `h`: kind `lever` at (1, 1)"), "{s}");
        assert!(s.contains("state up: bool = true"), "{s}");
        assert!(s.contains("A lever"), "{s}");
        let up = ix.def_at(at(W, "h.up", 1) + 2).unwrap();
        assert!(ix.hover(up).contains("field `up` of kind `lever`: `bool`"));
    }

    #[test]
    fn members_after_a_dot() {
        let ix = index(W).unwrap();
        let names: Vec<String> = ix.members("h", 0).into_iter().map(|m| m.0).collect();
        assert!(names.contains(&"up".to_string()) && names.contains(&"angle".to_string()));
        assert!(names.contains(&"x".to_string()));
        let names: Vec<String> = ix.members("agent", 0).into_iter().map(|m| m.0).collect();
        assert!(names.contains(&"row".to_string()));
        assert!(ix.members("nothing", 0).is_empty());
    }
}
