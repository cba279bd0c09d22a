//! The checker: resolves the names and types of a world and its modules and lowers them to the
//! [World IR](super::ir). Every error of every file is collected; none stops the others.

use super::ast::{self, BinOp, Event, ExprKind, Ident, Item, Span, Stmt, UnOp};
use super::ir::{self, slot, Fn1, Fn2, Object, Primitive, Tile, World, E, S};
use crate::diag::{did_you_mean, Diagnostic, FileId};
use std::collections::HashMap;

/// A parsed file and whether it is the world itself (not a module).
pub struct Parsed {
    /// The file's id in the source map.
    pub file: FileId,
    /// Its syntax tree.
    pub ast: ast::File,
    /// Whether it is the world itself (not a module).
    pub is_world: bool,
    /// Length of the source text (missing items are reported at its end).
    pub len: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ty {
    Bool,
    Num,
    /// An object of a kind (compile-time only).
    Obj(usize),
    /// Already reported.
    Error,
}

#[derive(Debug, Clone, Copy)]
struct Val {
    id: ir::ExprId,
    ty: Ty,
    /// For `Ty::Obj`: which object.
    obj: usize,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Ctx {
    World,
    Obj(usize),
}

/// Which statements a block may hold.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Where {
    Start,
    Effect,
    Every,
    Handler,
}

struct KindRef<'a> {
    file: FileId,
    decl: &'a ast::KindDecl,
    /// Its `draw` declarations, each checked (`None`: reported as wrong).
    draws: Vec<Option<ir::Draw>>,
}

#[derive(Default)]
struct LoweredObject {
    object: Option<Object>,
    init: Vec<S>,
    init_handlers: Vec<S>,
    changes: Vec<(u32, Vec<S>)>,
}

struct ObjInfo<'a> {
    kind: usize,
    place: &'a ast::PlaceDecl,
    base: u32,
}

enum LetState {
    InProgress,
    Done(Val),
}

struct Ck<'a> {
    diags: Vec<Diagnostic>,
    world_file: FileId,
    /// The end of the world file: where a missing item would go.
    world_end: Span,
    exprs: Vec<E>,
    tiles: Vec<Tile>,
    tile_names: HashMap<String, u8>,
    kinds: Vec<KindRef<'a>>,
    kind_names: HashMap<String, usize>,
    lets: HashMap<String, (FileId, &'a ast::LetDecl)>,
    let_state: HashMap<String, LetState>,
    kind_let_state: HashMap<(usize, String), LetState>,
    param_cache: HashMap<(usize, String), Val>,
    objects: Vec<ObjInfo<'a>>,
    object_names: HashMap<String, usize>,
    /// Objects whose placement failed (unknown kind): their uses are not reported again.
    poisoned: std::collections::HashSet<String>,
    agent_vars: Vec<(String, Ty)>,
    agent_var_names: HashMap<String, usize>,
    kind_sets: HashMap<(usize, String), (FileId, &'a ast::Expr)>,
    /// How many `let`s are being lowered inside each other.
    let_depth: usize,
    cell: i32,
    cols: i32,
    rows: i32,
    agent_w: i32,
    agent_h: i32,
    n_slots: u32,
    grid: Vec<u8>,
}

/// The functions an expression may call.
pub const BUILTIN_FNS: &[&str] = &[
    "uniform",
    "normal",
    "chance",
    "round",
    "floor",
    "abs",
    "min",
    "max",
    "at",
    "any_at",
    "solid",
    "empty",
    "all_empty",
    "interactable",
    "has",
    "on_map",
    "gone",
];
/// A colour `#rgb` or `#rrggbb` as red, green, blue.
pub fn parse_colour(s: &str) -> Option<[u8; 3]> {
    let h = s.strip_prefix('#')?;
    if !h.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    let digit = |i: usize| u8::from_str_radix(&h[i..i + 1], 16).ok();
    match h.len() {
        3 => Some([digit(0)? * 17, digit(1)? * 17, digit(2)? * 17]),
        6 => {
            let byte = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
            Some([byte(0)?, byte(2)?, byte(4)?])
        }
        _ => None,
    }
}

/// The statements a block may call.
pub const BUILTIN_STMTS: &[&str] = &["move", "interact", "take", "consume"];
/// The names every expression can read.
pub const BUILTIN_CONSTS: &[&str] = &["width", "height", "cell", "cols", "rows"];
/// The agent's own fields (besides its `var`s).
pub const AGENT_FIELDS: &[&str] = &["x", "y", "row", "col", "w", "h"];
/// Every object's fields (besides its kind's states and params).
pub const OBJECT_FIELDS: &[&str] = &["x", "y", "col", "row"];

fn dup(file: FileId, what: &str, name: &Ident, prev: Option<(FileId, Span)>) -> Diagnostic {
    let mut d = Diagnostic::error("E0003", format!("{what} `{}` is defined twice", name.name)).at(
        file,
        name.span.clone(),
        "defined again here",
    );
    if let Some((f, s)) = prev {
        d = d.also(f, s, "first defined here");
    }
    d.with_help("give one of them another name, or remove one")
}

/// A near name: within the edit distance of `did_you_mean`, or one swap of neighbouring letters
/// away. Names of one or two letters get no suggestion (every short name is near them).
fn suggest<'c>(name: &str, candidates: &[&'c str]) -> Option<&'c str> {
    if name.chars().count() <= 2 {
        // A short name is one edit from many: suggest only the one candidate one edit away
        // that shares a character with it (`hh` → `h`; `x` among `h` and `d`: none).
        let near: Vec<&'c str> = candidates
            .iter()
            .copied()
            .filter(|c| *c != name && crate::diag::edit_distance_within(name, c, 1) == Some(1))
            .filter(|c| c.chars().any(|x| name.contains(x)))
            .collect();
        return match near.as_slice() {
            [one] => Some(one),
            _ => None,
        };
    }
    if let Some(c) = candidates.iter().find(|c| {
        let (a, b): (Vec<char>, Vec<char>) = (name.chars().collect(), c.chars().collect());
        a.len() == b.len()
            && (0..a.len().saturating_sub(1)).any(|i| {
                let mut t = a.clone();
                t.swap(i, i + 1);
                t == b
            })
    }) {
        return Some(c);
    }
    did_you_mean(name, candidates.iter().copied())
}

fn unknown(
    code: &str,
    what: &str,
    file: FileId,
    name: &Ident,
    candidates: Vec<&str>,
    label: &str,
) -> Diagnostic {
    let mut d = Diagnostic::error(code, format!("unknown {what} `{}`", name.name)).at(
        file,
        name.span.clone(),
        label,
    );
    if let Some(c) = suggest(&name.name, &candidates) {
        d = d.with_help(format!("did you mean `{c}`?"));
    }
    d
}

/// `OWNER has no WHAT `NAME``, with a "did you mean".
fn no_member(
    code: &str,
    owner: &str,
    what: &str,
    file: FileId,
    name: &Ident,
    candidates: Vec<&str>,
    label: &str,
) -> Diagnostic {
    let mut d = Diagnostic::error(code, format!("{owner} has no {what} `{}`", name.name)).at(
        file,
        name.span.clone(),
        label,
    );
    if let Some(c) = suggest(&name.name, &candidates) {
        d = d.with_help(format!("did you mean `{c}`?"));
    }
    d
}

/// Checks parsed files (the world first) and lowers them. Errors come back all together.
pub fn check(files: &[Parsed]) -> (Option<World>, Vec<Diagnostic>) {
    // a stand-in placement of every kind, to check the kinds no object uses
    let synth: Vec<ast::PlaceDecl> = files
        .iter()
        .flat_map(|p| p.ast.items.iter())
        .filter_map(|it| match it {
            Item::Kind(k) => Some(ast::PlaceDecl {
                name: k.name.clone(),
                kind: k.name.clone(),
                col: (0, k.name.span.clone()),
                row: (0, k.name.span.clone()),
                inits: vec![],
                span: k.name.span.clone(),
            }),
            _ => None,
        })
        .collect();
    let world_file = files.iter().find(|p| p.is_world).map_or(0, |p| p.file);
    let end = files.iter().find(|p| p.is_world).map_or(0, |p| p.len);
    let mut ck = Ck {
        diags: vec![],
        world_file,
        world_end: end..end,
        exprs: vec![],
        tiles: vec![],
        tile_names: HashMap::new(),
        kinds: vec![],
        kind_names: HashMap::new(),
        lets: HashMap::new(),
        let_state: HashMap::new(),
        kind_let_state: HashMap::new(),
        param_cache: HashMap::new(),
        objects: vec![],
        object_names: HashMap::new(),
        poisoned: Default::default(),
        agent_vars: vec![],
        agent_var_names: HashMap::new(),
        kind_sets: HashMap::new(),
        let_depth: 0,
        cell: 48,
        cols: 0,
        rows: 0,
        agent_w: 24,
        agent_h: 48,
        n_slots: 0,
        grid: vec![],
    };
    let world = ck.run(files, &synth);
    // a kind's error shows once, however many objects of the kind the world places
    let mut seen = Vec::new();
    ck.diags.retain(|d| {
        let key = (
            d.code.clone(),
            d.message.clone(),
            d.primary().map(|l| (l.file, l.span.clone())),
        );
        if seen.contains(&key) {
            false
        } else {
            seen.push(key);
            true
        }
    });
    let errors = ck.diags.iter().any(Diagnostic::is_error);
    (if errors { None } else { world }, ck.diags)
}

impl<'a> Ck<'a> {
    fn err(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    fn push(&mut self, e: E) -> ir::ExprId {
        self.exprs.push(e);
        (self.exprs.len() - 1) as ir::ExprId
    }

    fn konst(&mut self, v: f64) -> Val {
        let id = self.push(E::Const(v));
        Val {
            id,
            ty: Ty::Num,
            obj: 0,
        }
    }

    fn error_val(&mut self) -> Val {
        let id = self.push(E::Const(0.0));
        Val {
            id,
            ty: Ty::Error,
            obj: 0,
        }
    }

    #[expect(
        clippy::expect_used,
        reason = "a primitive whose reverse is set declares one"
    )]
    fn run(&mut self, files: &'a [Parsed], synth: &'a [ast::PlaceDecl]) -> Option<World> {
        // ---- pass 1: declarations -------------------------------------------------------
        let mut prim_decls: Vec<(FileId, &'a ast::PrimDecl)> = vec![];
        let mut prim_names: HashMap<String, usize> = HashMap::new();
        let mut map: Option<(FileId, &'a ast::MapDecl)> = None;
        let mut start: Option<(FileId, &'a ast::Block)> = None;
        let mut goal: Option<(FileId, &'a ast::Expr)> = None;
        let mut observe: Option<(FileId, &'a ast::ObserveDecl)> = None;
        let mut gravity_world: Option<(FileId, &'a ast::GravityDecl)> = None;
        let mut gravity_module: Option<(FileId, &'a ast::GravityDecl)> = None;
        let mut every: Vec<(FileId, &'a ast::Block)> = vec![];
        let mut places: Vec<(FileId, &'a ast::PlaceDecl)> = vec![];
        let mut couples: Vec<(FileId, &'a ast::CoupleDecl)> = vec![];
        let mut sets: Vec<(FileId, &'a ast::SetDecl)> = vec![];
        let mut agent_decls: Vec<(FileId, &'a ast::AgentDecl)> = vec![];
        let mut tile_spans: HashMap<String, (FileId, Span)> = HashMap::new();
        let mut let_spans: HashMap<String, (FileId, Span)> = HashMap::new();
        let mut prim_spans: HashMap<String, (FileId, Span)> = HashMap::new();
        let mut kind_spans: HashMap<String, (FileId, Span)> = HashMap::new();
        let mut singles: HashMap<&'static str, (FileId, Span)> = HashMap::new();

        for pf in files {
            let f = pf.file;
            for it in &pf.ast.items {
                let world_only = matches!(
                    it,
                    Item::Map(_)
                        | Item::Place(_)
                        | Item::Couple(_)
                        | Item::Set(_)
                        | Item::Start(_)
                        | Item::Goal(_)
                        | Item::Observe(_)
                );
                if world_only && !pf.is_world {
                    let sp = item_span(it);
                    self.err(
                        Diagnostic::error(
                            "E0004",
                            format!("`{}` belongs in a world, not in a module", it.keyword()),
                        )
                        .at(f, sp, "not allowed in a module")
                        .with_help("modules declare tiles, kinds, primitives and lets; the world places them"),
                    );
                    continue;
                }
                match it {
                    Item::Use(_) => {}
                    Item::Tile(t) => {
                        if ["bool", "num"].contains(&t.name.name.as_str()) {
                            self.reserved_type(f, &t.name);
                        }
                        if let Some(prev) = tile_spans.get(&t.name.name) {
                            let d = dup(f, "tile", &t.name, Some(prev.clone()));
                            self.err(d);
                            continue;
                        }
                        tile_spans.insert(t.name.name.clone(), (f, t.name.span.clone()));
                        self.tile_names
                            .insert(t.name.name.clone(), self.tiles.len() as u8);
                        for d in t.draws.iter().skip(1) {
                            self.err(
                                Diagnostic::error(
                                    "E0360",
                                    "a tile is drawn one way: a second `draw`",
                                )
                                .at(f, d.span.clone(), "a second `draw` of this tile")
                                .with_help("keep one `draw` in the tile"),
                            );
                        }
                        let draw = t.draws.first().and_then(|d| {
                            if let Some(h) = &d.hand {
                                self.err(
                                    Diagnostic::error(
                                        "E0360",
                                        "a tile has no state: its `draw` cannot have `hand`",
                                    )
                                    .at(f, h.span.clone(), "a hand on a tile")
                                    .with_help("draw an object of a kind for something that turns"),
                                );
                            }
                            if let Some(w) = &d.when {
                                self.err(
                                    Diagnostic::error(
                                        "E0360",
                                        "a tile has no state: its `draw` cannot have `when`",
                                    )
                                    .at(f, w.span.clone(), "a condition on a tile")
                                    .with_help(
                                        "draw an object of a kind for something that changes",
                                    ),
                                );
                            }
                            self.draw(f, d)
                        });
                        self.tiles.push(Tile {
                            name: t.name.name.clone(),
                            solid: t.solid,
                            empty: t.empty,
                            draw,
                        });
                    }
                    Item::Kind(k) => {
                        if ["bool", "num"].contains(&k.name.name.as_str()) {
                            self.reserved_type(f, &k.name);
                            continue;
                        }
                        if let Some(prev) = kind_spans.get(&k.name.name) {
                            let d = dup(f, "kind", &k.name, Some(prev.clone()));
                            self.err(d);
                            continue;
                        }
                        kind_spans.insert(k.name.name.clone(), (f, k.name.span.clone()));
                        self.kind_names
                            .insert(k.name.name.clone(), self.kinds.len());
                        let draws = k.draws.iter().map(|d| self.draw(f, d)).collect();
                        self.kinds.push(KindRef {
                            file: f,
                            decl: k,
                            draws,
                        });
                    }
                    Item::Primitive(p) => {
                        if let Some(prev) = prim_spans.get(&p.name.name) {
                            let d = dup(f, "primitive", &p.name, Some(prev.clone()));
                            self.err(d);
                            continue;
                        }
                        prim_spans.insert(p.name.name.clone(), (f, p.name.span.clone()));
                        prim_names.insert(p.name.name.clone(), prim_decls.len());
                        prim_decls.push((f, p));
                    }
                    Item::Let(l) => {
                        if let Some(prev) = let_spans.get(&l.name.name) {
                            let d = dup(f, "name", &l.name, Some(prev.clone()));
                            self.err(d);
                            continue;
                        }
                        if BUILTIN_CONSTS.contains(&l.name.name.as_str())
                            || l.name.name == "agent"
                            || l.name.name == "self"
                        {
                            self.err(
                                Diagnostic::error(
                                    "E0003",
                                    format!("`{}` is a built-in name", l.name.name),
                                )
                                .at(f, l.name.span.clone(), "already means something")
                                .with_help("choose another name"),
                            );
                            continue;
                        }
                        let_spans.insert(l.name.name.clone(), (f, l.name.span.clone()));
                        self.lets.insert(l.name.name.clone(), (f, l));
                    }
                    Item::Map(m) => {
                        if self.single(&mut singles, "map", f, m.span.clone()) {
                            map = Some((f, m));
                        }
                    }
                    Item::Agent(a) => agent_decls.push((f, a)),
                    Item::Place(p) => places.push((f, p)),
                    Item::Couple(c) => couples.push((f, c)),
                    Item::Set(s) => sets.push((f, s)),
                    Item::Start(b) => {
                        if self.single(&mut singles, "start", f, b.span.clone()) {
                            start = Some((f, b));
                        }
                    }
                    Item::Goal(e) => {
                        if self.single(&mut singles, "goal", f, e.span.clone()) {
                            goal = Some((f, e));
                        }
                    }
                    Item::Observe(o) => {
                        if self.single(&mut singles, "observe", f, o.span.clone()) {
                            observe = Some((f, o));
                        }
                    }
                    Item::Gravity(g) => {
                        let slot = if pf.is_world {
                            &mut gravity_world
                        } else {
                            &mut gravity_module
                        };
                        if let Some((pf2, prev)) = slot {
                            let d = Diagnostic::error("E0005", "`gravity` is given twice")
                                .at(f, g.span.clone(), "given again here")
                                .also(*pf2, prev.span.clone(), "first given here")
                                .with_help("a world's own `gravity` replaces its modules'; give at most one per world and one among its modules");
                            self.err(d);
                        } else {
                            *slot = Some((f, g));
                        }
                    }
                    Item::Every(b) => every.push((f, b)),
                }
            }
        }

        let has_world = files.iter().any(|p| p.is_world);
        if !has_world {
            self.check_unplaced(synth);
            return self.check_modules(&prim_decls, &every, gravity_module);
        }
        // ---- the map --------------------------------------------------------------------
        let Some((mf, m)) = map else {
            self.err(
                Diagnostic::error("E0005", "the world has no `map`")
                    .at(
                        self.world_file,
                        self.world_end.clone(),
                        "expected a `map { cell … legend { … } rows { … } }`",
                    )
                    .with_help("every world needs a map; see docs/language.md"),
            );
            return None;
        };
        let map_ok = self.check_map(mf, m);

        // ---- agent ----------------------------------------------------------------------
        for (f, a) in &agent_decls {
            if let Some((w, h, sp)) = &a.size {
                if *w < 1.0 || *h < 1.0 || w.fract() != 0.0 || h.fract() != 0.0 {
                    self.err(
                        Diagnostic::error(
                            "E0202",
                            "the agent's size must be whole pixels, at least 1",
                        )
                        .at(*f, sp.clone(), "bad size"),
                    );
                } else {
                    self.agent_w = *w as i32;
                    self.agent_h = *h as i32;
                }
            }
        }
        let mut agent_var_decls: Vec<(FileId, &'a ast::VarDecl)> = vec![];
        for (f, a) in &agent_decls {
            for v in &a.vars {
                if AGENT_FIELDS.contains(&v.name.name.as_str()) {
                    self.err(
                        Diagnostic::error("E0003", format!("`agent.{}` is built in", v.name.name))
                            .at(*f, v.name.span.clone(), "already means something")
                            .with_help("choose another name"),
                    );
                    continue;
                }
                if self.agent_var_names.contains_key(&v.name.name) {
                    let prev = agent_var_decls
                        .iter()
                        .find(|(_, d)| d.name.name == v.name.name)
                        .map(|(pf, d)| (*pf, d.name.span.clone()));
                    let d = dup(*f, "agent variable", &v.name, prev);
                    self.err(d);
                    continue;
                }
                let ty = self.value_type(*f, &v.ty, false);
                self.agent_var_names
                    .insert(v.name.name.clone(), self.agent_vars.len());
                self.agent_vars.push((v.name.name.clone(), ty));
                agent_var_decls.push((*f, v));
            }
        }
        let mut slot_names: Vec<String> = self
            .agent_vars
            .iter()
            .map(|(n, _)| format!("agent.{n}"))
            .collect();
        let mut slot_obj: Vec<u32> = vec![u32::MAX; slot_names.len()];
        self.n_slots = slot_names.len() as u32;

        // ---- objects --------------------------------------------------------------------
        let mut place_spans: HashMap<String, Span> = HashMap::new();
        for (f, p) in &places {
            if let Some(prev) = place_spans.get(&p.name.name) {
                let d = dup(*f, "object", &p.name, Some((*f, prev.clone())));
                self.err(d);
                continue;
            }
            if self.lets.contains_key(&p.name.name)
                || BUILTIN_CONSTS.contains(&p.name.name.as_str())
                || p.name.name == "agent"
                || p.name.name == "self"
            {
                let prev = let_spans.get(&p.name.name).cloned();
                let mut d = Diagnostic::error(
                    "E0003",
                    format!("the name `{}` is already taken", p.name.name),
                )
                .at(
                    *f,
                    p.name.span.clone(),
                    "an object cannot share a name with a `let` or a built-in",
                );
                if let Some((pf, ps)) = prev {
                    d = d.also(pf, ps, "defined here");
                }
                self.err(d.with_help("give the object another name"));
                continue;
            }
            place_spans.insert(p.name.name.clone(), p.name.span.clone());
            let Some(&k) = self.kind_names.get(&p.kind.name) else {
                let names: Vec<&str> = self.kind_names.keys().map(String::as_str).collect();
                let d = unknown("E0101", "kind", *f, &p.kind, names, "no kind of this name");
                self.err(d);
                self.poisoned.insert(p.name.name.clone());
                continue;
            };
            let base = self.n_slots;
            let kd = self.kinds[k].decl;
            let oname = &p.name.name;
            for s in ["loc", "col", "row", "solid"] {
                slot_names.push(format!("{oname}.{s}"));
            }
            for s in &kd.states {
                slot_names.push(format!("{oname}.{}", s.name.name));
            }
            let n = slot::FIRST_STATE + kd.states.len() as u32;
            slot_obj.extend(std::iter::repeat_n(self.objects.len() as u32, n as usize));
            self.n_slots += n;
            self.object_names.insert(oname.clone(), self.objects.len());
            self.objects.push(ObjInfo {
                kind: k,
                place: p,
                base,
            });
            // position
            if map_ok {
                let (c, cs) = &p.col;
                let (r, rs) = &p.row;
                let sp = cs.start..rs.end;
                if *c < 0 || *r < 0 || *c >= self.cols as i64 || *r >= self.rows as i64 {
                    self.err(
                        Diagnostic::error(
                            "E0351",
                            format!("`{oname}` is placed off the map, at ({c}, {r})"),
                        )
                        .at(*f, sp, "outside the map")
                        .with_help(format!(
                            "the map has columns 0 to {} and rows 0 to {}",
                            self.cols - 1,
                            self.rows - 1
                        )),
                    );
                } else {
                    let t = self.grid[(*r as i32 * self.cols + *c as i32) as usize];
                    if self.tiles[t as usize].solid {
                        let tn = self.tiles[t as usize].name.clone();
                        self.err(
                            Diagnostic::error(
                                "E0350",
                                format!("`{oname}` is placed inside a `{tn}` at ({c}, {r})"),
                            )
                            .at(*f, sp, format!("this cell is `{tn}`, which is solid"))
                            .with_help("place objects on open cells"),
                        );
                    }
                }
            }
        }
        // kind-wide parameter defaults set by the world (`set lever.flip = 1`)
        for (f, s) in &sets {
            let Some(&k) = self.kind_names.get(&s.path.object.name) else {
                let names: Vec<&str> = self.kind_names.keys().map(String::as_str).collect();
                let d = unknown(
                    "E0101",
                    "kind",
                    *f,
                    &s.path.object,
                    names,
                    "`set` names a kind and one of its parameters",
                );
                self.err(d);
                continue;
            };
            let kd = self.kinds[k].decl;
            if !kd.params.iter().any(|p| p.name.name == s.path.field.name) {
                let names: Vec<&str> = kd.params.iter().map(|p| p.name.name.as_str()).collect();
                let d = no_member(
                    "E0108",
                    &format!("kind `{}`", kd.name.name),
                    "parameter",
                    *f,
                    &s.path.field,
                    names,
                    "no parameter of this name",
                );
                self.err(d);
                continue;
            }
            self.kind_sets
                .insert((k, s.path.field.name.clone()), (*f, &s.value));
        }

        // ---- primitives -----------------------------------------------------------------
        let mut primitives = vec![];
        for (f, p) in &prim_decls {
            let reverse = match &p.reverse {
                None => None,
                Some(r) => match prim_names.get(&r.name) {
                    Some(&i) => Some(i),
                    None => {
                        let names: Vec<&str> = prim_names.keys().map(String::as_str).collect();
                        let d = unknown(
                            "E0105",
                            "primitive",
                            *f,
                            r,
                            names,
                            "no primitive of this name",
                        )
                        .with_note(format!("`{}` names it as its reverse", p.name.name));
                        self.err(d);
                        None
                    }
                },
            };
            if p.available.len() > 1 || p.effect.len() > 1 {
                self.err(
                    Diagnostic::error(
                        "E0005",
                        format!(
                            "primitive `{}` says `available` or `effect` twice",
                            p.name.name
                        ),
                    )
                    .at(*f, p.name.span.clone(), "in this primitive")
                    .with_help("combine the conditions with `&&` and the effects in one block"),
                );
            }
            let available = match p.available.first() {
                Some(e) => {
                    let v = self.expr(*f, Ctx::World, e);
                    self.want(*f, e, v, Ty::Bool, "an `available` condition");
                    self.no_chance(*f, e, v, "an `available` condition");
                    v.id
                }
                None => self.push(E::Const(1.0)),
            };
            let effect = match p.effect.first() {
                Some(b) => self.block(*f, Ctx::World, b, Where::Effect),
                None => {
                    self.err(
                        Diagnostic::error(
                            "E0005",
                            format!("primitive `{}` has no `effect`", p.name.name),
                        )
                        .at(*f, p.name.span.clone(), "in this primitive")
                        .with_help("add `effect { … }`, e.g. `effect { move(0, -step) }`"),
                    );
                    vec![]
                }
            };
            primitives.push(Primitive {
                name: p.name.name.clone(),
                reverse,
                once: p.once,
                available,
                effect,
            });
        }
        for (i, p) in primitives.iter().enumerate() {
            if let Some(r) = p.reverse {
                if primitives[r].reverse != Some(i) {
                    let (f, d) = prim_decls[i];
                    let rr = d
                        .reverse
                        .as_ref()
                        .expect("a primitive with a reverse declares it");
                    self.diags.push(
                        Diagnostic::warning(
                            "W0501",
                            format!(
                                "`{}` is the reverse of `{}`, but not the other way round",
                                primitives[r].name, p.name
                            ),
                        )
                        .at(f, rr.span.clone(), "named as the reverse here")
                        .with_help(format!(
                            "add `reverse {}` to primitive `{}`",
                            p.name, primitives[r].name
                        )),
                    );
                }
            }
        }
        if prim_decls.len() > 64 {
            let (f, p) = prim_decls[64];
            self.err(
                Diagnostic::error(
                    "E0005",
                    format!(
                        "a world has at most 64 primitives, and this one has {}",
                        prim_decls.len()
                    ),
                )
                .at(f, p.name.span.clone(), "the 65th"),
            );
        }
        if prim_decls.is_empty() {
            self.err(
                Diagnostic::error("E0005", "the world has no primitives")
                    .at(
                        self.world_file,
                        self.world_end.clone(),
                        "nothing for the agent to do",
                    )
                    .with_help("`use platform` and `use objects` bring the Treasure Game's five"),
            );
        }

        // ---- object bodies --------------------------------------------------------------
        let mut init: Vec<S> = vec![];
        for (i, (f, v)) in agent_var_decls.iter().enumerate() {
            let ty = self.agent_vars[i].1;
            if let Some(e) = &v.init {
                let val = self.expr(*f, Ctx::World, e);
                self.want(*f, e, val, ty, "the initial value");
                init.push(S::Set {
                    slot: i as u32,
                    value: val.id,
                });
            }
        }
        let mut objects = vec![];
        let mut on_change: Vec<Vec<Vec<S>>> = vec![vec![]; self.n_slots as usize];
        let mut init_handlers: Vec<S> = vec![];
        for oi in 0..self.objects.len() {
            let lo = self.lower_object(oi, true);
            init.extend(lo.init);
            init_handlers.extend(lo.init_handlers);
            for (sl, b) in lo.changes {
                on_change[sl as usize].push(b);
            }
            objects.extend(lo.object);
        }
        init.extend(init_handlers);
        // two solid-capable objects in one cell
        let mut cell_obj = vec![u32::MAX; (self.cols * self.rows).max(0) as usize];
        if map_ok {
            for (i, o) in objects.iter().enumerate() {
                if o.solid.is_none() {
                    continue;
                }
                let (c, r) = o.home;
                if c < 0 || r < 0 || c >= self.cols || r >= self.rows {
                    continue;
                }
                let idx = (r * self.cols + c) as usize;
                if cell_obj[idx] != u32::MAX {
                    let prev = &self.objects[cell_obj[idx] as usize].place;
                    let here = &self.objects[i].place;
                    self.err(
                        Diagnostic::error(
                            "E0353",
                            format!(
                                "`{}` and `{}` are both solid objects in cell ({c}, {r})",
                                prev.name.name, here.name.name
                            ),
                        )
                        .at(
                            self.world_file,
                            here.col.1.start..here.row.1.end,
                            "second one here",
                        )
                        .also(
                            self.world_file,
                            prev.col.1.start..prev.row.1.end,
                            "first one here",
                        ),
                    );
                } else {
                    cell_obj[idx] = i as u32;
                }
            }
        }

        // ---- couplings ------------------------------------------------------------------
        // Per slot and trigger value (false, true): (target, value, file, span of the target).
        type Entry = (u32, f64, FileId, Span);
        let mut entries: Vec<[Vec<Entry>; 2]> = vec![[vec![], vec![]]; self.n_slots as usize];
        for (f, c) in &couples {
            if let (Some(ns), false) = (&c.source_not, c.one_way) {
                self.err(
                    Diagnostic::error(
                        "E0602",
                        "a two-way coupling follows both changes of its source: `!` before it means nothing",
                    )
                    .at(*f, ns.start..c.source.span().end, "negated source")
                    .also(*f, c.arrow.clone(), "two-way")
                    .with_help(format!(
                        "negate the targets instead (`couple {0} -> !…`), or write a one-way trigger \
                         with `=>`: `couple !{0} => …` acts only when `{0}` becomes false",
                        path_text(&c.source)
                    )),
                );
            }
            let Some(src) = self.bool_state_slot(*f, &c.source) else {
                for (_, t) in &c.targets {
                    let _ = self.bool_state_slot(*f, t);
                }
                continue;
            };
            for (i, (neg, t)) in c.targets.iter().enumerate() {
                if let Some(ts) = self.bool_state_slot(*f, t) {
                    if ts == src {
                        self.err(
                            Diagnostic::error("E0601", "a variable cannot be coupled to itself")
                                .at(*f, t.span(), "the same as the source"),
                        );
                        continue;
                    }
                    let span = c.target_span(i);
                    let set = if *neg { 0.0 } else { 1.0 };
                    if c.one_way {
                        let on = usize::from(c.source_not.is_none());
                        entries[src as usize][on].push((ts, set, *f, span));
                    } else {
                        entries[src as usize][1].push((ts, set, *f, span.clone()));
                        entries[src as usize][0].push((ts, 1.0 - set, *f, span));
                    }
                }
            }
        }
        let mut couplings: Vec<[Vec<(u32, f64)>; 2]> =
            vec![[vec![], vec![]]; self.n_slots as usize];
        for (src, lists) in entries.iter().enumerate() {
            for (on, list) in lists.iter().enumerate() {
                for (i, (t, v, f, sp)) in list.iter().enumerate() {
                    // the first coupling of a target wins: a cascade sets a variable once
                    match list[..i].iter().find(|e| e.0 == *t) {
                        Some(first) if first.1 != *v => {
                            let name = &slot_names[src];
                            let target = &slot_names[*t as usize];
                            let becomes = if on == 1 { "true" } else { "false" };
                            self.err(
                                Diagnostic::error(
                                    "E0603",
                                    format!(
                                        "when `{name}` becomes {becomes}, two couplings set `{target}` to different values"
                                    ),
                                )
                                .at(*f, sp.clone(), format!("sets it to {}", v != &0.0))
                                .also(first.2, first.3.clone(), format!("sets it to {}", first.1 != 0.0))
                                .with_help(
                                    "keep one of them; for a target that follows only one change of the \
                                     source, use a one-way trigger `=>`",
                                ),
                            );
                        }
                        Some(first) if first.3 != *sp || first.2 != *f => {
                            self.diags.push(
                                Diagnostic::warning(
                                    "W0604",
                                    format!(
                                        "`{}` is coupled to `{}` twice",
                                        slot_names[*t as usize], slot_names[src]
                                    ),
                                )
                                .at(*f, sp.clone(), "again here")
                                .also(first.2, first.3.clone(), "first here")
                                .with_help("remove one of them"),
                            );
                        }
                        Some(_) => {}
                        None => couplings[src][on].push((*t, *v)),
                    }
                }
            }
        }

        // ---- start, goal, observe, gravity, every ---------------------------------------
        let start = match start {
            Some((f, b)) => {
                let s = self.block(f, Ctx::World, b, Where::Start);
                if !b.stmts.iter().any(|s| assigns(s, "x"))
                    || !b.stmts.iter().any(|s| assigns(s, "y"))
                {
                    self.err(
                        Diagnostic::error("E0005", "`start` must set `agent.x` and `agent.y`")
                            .at(f, b.span.clone(), "in this block")
                            .with_help(
                                "e.g. `start { agent.x = 216 + round(normal(0, 2))  agent.y = 0 }`",
                            ),
                    );
                }
                s
            }
            None => {
                self.err(
                    Diagnostic::error("E0005", "the world has no `start`")
                        .at(self.world_file, self.world_end.clone(), "where does the agent start?")
                        .with_help("add `start { agent.x = …  agent.y = … }` (pixels; `x` is the agent's centre, `y` its top)"),
                );
                vec![]
            }
        };
        let goal = match goal {
            Some((f, e)) => {
                let v = self.expr(f, Ctx::World, e);
                self.want(f, e, v, Ty::Bool, "the goal");
                self.no_chance(f, e, v, "the goal");
                v.id
            }
            None => {
                self.err(
                    Diagnostic::error("E0005", "the world has no `goal`")
                        .at(
                            self.world_file,
                            self.world_end.clone(),
                            "what should the agent achieve?",
                        )
                        .with_help("add e.g. `goal has(gold) && agent.row == 0`"),
                );
                self.push(E::Const(0.0))
            }
        };
        let mut obs = vec![];
        let mut obs_at = vec![];
        match observe {
            Some((f, o)) => {
                let mut seen: HashMap<&str, Span> = HashMap::new();
                for (n, e) in &o.entries {
                    if let Some(prev) = seen.get(n.name.as_str()) {
                        let d = dup(f, "state variable", n, Some((f, prev.clone())));
                        self.err(d);
                        continue;
                    }
                    seen.insert(&n.name, n.span.clone());
                    let v = self.expr(f, Ctx::World, e);
                    self.no_chance(f, e, v, "a state variable");
                    if v.ty == Ty::Bool || v.ty == Ty::Num || v.ty == Ty::Error {
                        obs.push((n.name.clone(), v.id));
                        obs_at.push((f, e.span.clone()));
                    } else {
                        self.err(
                            Diagnostic::error(
                                "E0200",
                                "a state variable must be a number or a truth value",
                            )
                            .at(f, e.span.clone(), "this is an object")
                            .with_help(format!(
                                "observe one of its fields, e.g. `{}.x`",
                                snippet(e)
                            )),
                        );
                    }
                }
                if o.entries.is_empty() {
                    self.err(
                        Diagnostic::error("E0005", "the state vector is empty")
                            .at(f, o.span.clone(), "nothing observed")
                            .with_help(
                                "name what the learner sees, e.g. `playerx = agent.x / width`",
                            ),
                    );
                }
            }
            None => {
                self.err(
                    Diagnostic::error("E0005", "the world has no `observe` block")
                        .at(self.world_file, self.world_end.clone(), "what does the learner see?")
                        .with_help("add `observe { playerx = agent.x / width  playery = agent.y / height … }`"),
                );
            }
        }
        let gravity = gravity_world.or(gravity_module).map(|(f, g)| {
            let a = self.expr(f, Ctx::World, &g.amount);
            self.want(f, &g.amount, a, Ty::Num, "a fall in pixels");
            let w = self.expr(f, Ctx::World, &g.when);
            self.want(f, &g.when, w, Ty::Bool, "a `when` condition");
            self.no_chance(f, &g.when, w, "the gravity condition");
            (a.id, w.id)
        });
        let mut every_s = vec![];
        for (f, b) in &every {
            every_s.extend(self.block(*f, Ctx::World, b, Where::Every));
        }

        self.check_unplaced(synth);
        // every `let` is checked, used or not
        let mut names: Vec<String> = self.lets.keys().cloned().collect();
        names.sort();
        for n in names {
            if !self.let_state.contains_key(&n) {
                let (lf, l) = self.lets[&n];
                let id = Ident {
                    name: n.clone(),
                    span: l.name.span.clone(),
                };
                let _ = self.name(lf, Ctx::World, &id);
            }
        }
        if !map_ok {
            return None;
        }
        Some(World {
            name: String::new(),
            cell: self.cell,
            cols: self.cols,
            rows: self.rows,
            tiles: self.tiles.clone(),
            grid: self.grid.clone(),
            cell_obj,
            agent_w: self.agent_w,
            agent_h: self.agent_h,
            slot_names,
            kinds: self
                .kinds
                .iter()
                .map(|k| k.decl.name.name.clone())
                .collect(),
            objects,
            primitives,
            exprs: std::mem::take(&mut self.exprs),
            init,
            start,
            goal,
            observe: obs,
            observe_at: obs_at,
            gravity,
            every: every_s,
            on_change,
            couplings,
            slot_obj,
        })
    }

    /// Checks module files alone (no world): their lets, primitives, gravity and `every step`
    /// blocks, with the default cell size. Kinds are checked when a world places them.
    fn check_modules(
        &mut self,
        prims: &[(FileId, &'a ast::PrimDecl)],
        every: &[(FileId, &'a ast::Block)],
        gravity: Option<(FileId, &'a ast::GravityDecl)>,
    ) -> Option<World> {
        let names: HashMap<&str, ()> = prims
            .iter()
            .map(|(_, p)| (p.name.name.as_str(), ()))
            .collect();
        for (f, p) in prims {
            if let Some(r) = &p.reverse {
                if !names.contains_key(r.name.as_str()) {
                    let d = unknown(
                        "E0105",
                        "primitive",
                        *f,
                        r,
                        names.keys().copied().collect(),
                        "no primitive of this name",
                    );
                    self.err(d);
                }
            }
            for e in &p.available {
                let v = self.expr(*f, Ctx::World, e);
                self.want(*f, e, v, Ty::Bool, "an `available` condition");
                self.no_chance(*f, e, v, "an `available` condition");
            }
            for b in &p.effect {
                self.block(*f, Ctx::World, b, Where::Effect);
            }
        }
        for (f, b) in every {
            self.block(*f, Ctx::World, b, Where::Every);
        }
        if let Some((f, g)) = gravity {
            let a = self.expr(f, Ctx::World, &g.amount);
            self.want(f, &g.amount, a, Ty::Num, "a fall in pixels");
            let w = self.expr(f, Ctx::World, &g.when);
            self.want(f, &g.when, w, Ty::Bool, "a `when` condition");
        }
        let mut lets: Vec<String> = self.lets.keys().cloned().collect();
        lets.sort();
        for n in lets {
            if !self.let_state.contains_key(&n) {
                let (lf, l) = self.lets[&n];
                let id = Ident {
                    name: n.clone(),
                    span: l.name.span.clone(),
                };
                let _ = self.name(lf, Ctx::World, &id);
            }
        }
        None
    }

    /// Conditions and observations must not draw random numbers: `available`, the goal and
    /// the state vector are read without a random stream.
    fn no_chance(&mut self, f: FileId, e: &ast::Expr, v: Val, what: &str) {
        if draws(&self.exprs, v.id) {
            self.err(
                Diagnostic::error("E0203", format!("{what} cannot depend on chance"))
                    .at(f, e.span.clone(), "draws a random number")
                    .with_help(
                        "randomness belongs in effects, handlers, `start` and initial values",
                    ),
            );
        }
    }

    /// Lowers one object's kind body: initial values, parameters, radius, solidity, handlers.
    fn lower_object(&mut self, oi: usize, report_params: bool) -> LoweredObject {
        let mut out = LoweredObject::default();
        let (k, place, base) = {
            let o = &self.objects[oi];
            (o.kind, o.place, o.base)
        };
        let kf = self.kinds[k].file;
        let kd = self.kinds[k].decl;
        let wf = self.world_file;
        let ctx = Ctx::Obj(oi);
        // placement initialisers: states or params
        for (n, e) in &place.inits {
            let is_state = kd.states.iter().any(|s| s.name.name == n.name);
            let is_param = kd.params.iter().any(|s| s.name.name == n.name);
            if !is_state && !is_param {
                let mut names: Vec<&str> = kd.states.iter().map(|s| s.name.name.as_str()).collect();
                names.extend(kd.params.iter().map(|s| s.name.name.as_str()));
                let d = no_member(
                    "E0104",
                    &format!("kind `{}`", kd.name.name),
                    "state or parameter",
                    wf,
                    n,
                    names,
                    "not a state or parameter of this kind",
                );
                self.err(d);
                let _ = e;
            }
        }
        for (si, s) in kd.states.iter().enumerate() {
            let ty = self.value_type(kf, &s.ty, false);
            let slot_i = base + slot::FIRST_STATE + si as u32;
            let given = place.inits.iter().find(|(n, _)| n.name == s.name.name);
            let val = match (given, &s.init) {
                (Some((_, e)), _) => {
                    let v = self.expr(wf, Ctx::World, e);
                    self.want(wf, e, v, ty, "this initial value");
                    Some(v)
                }
                (None, Some(e)) => {
                    let v = self.expr(kf, ctx, e);
                    self.want(kf, e, v, ty, "the initial value");
                    Some(v)
                }
                (None, None) => None,
            };
            if let Some(v) = val {
                out.init.push(S::Set {
                    slot: slot_i,
                    value: v.id,
                });
            }
        }
        // parameters: checked (and required) for every placement
        for p in &kd.params {
            let _ = self.param(oi, &p.name.name, report_params);
        }
        let radius = kd.radius.as_ref().map(|e| {
            let v = self.expr(kf, ctx, e);
            self.want(kf, e, v, Ty::Num, "a radius");
            self.no_chance(kf, e, v, "a radius");
            v.id
        });
        let solid = kd.solid.as_ref().map(|e| {
            let v = self.expr(kf, ctx, e);
            self.want(kf, e, v, Ty::Bool, "a `solid when` condition");
            self.no_chance(kf, e, v, "a `solid when` condition");
            v.id
        });
        let mut draws = vec![];
        for (i, d) in kd.draws.iter().enumerate() {
            let when = d.when.as_ref().map(|e| {
                let v = self.expr(kf, ctx, e);
                self.want(kf, e, v, Ty::Bool, "a `draw … when` condition");
                self.no_chance(kf, e, v, "a `draw … when` condition");
                v.id
            });
            let hand = d.hand.as_ref().map(|e| {
                let v = self.expr(kf, ctx, e);
                self.want(kf, e, v, Ty::Num, "a `draw … hand`");
                self.no_chance(kf, e, v, "a `draw … hand`");
                v.id
            });
            if let Some(Some(dr)) = self.kinds[k].draws.get(i) {
                draws.push(ir::ObjectDraw {
                    draw: dr.clone(),
                    when,
                    hand,
                });
            }
        }
        let mut interact = vec![];
        for h in &kd.handlers {
            let guard = h.guard.as_ref().map(|e| {
                let v = self.expr(kf, ctx, e);
                self.want(kf, e, v, Ty::Bool, "a `when` condition");
                self.no_chance(kf, e, v, "a `when` condition");
                v.id
            });
            let body = self.block(kf, ctx, &h.body, Where::Handler);
            for ev in &h.events {
                let wrap = |b: &Vec<S>| match guard {
                    Some(g) => vec![S::If(g, b.clone(), vec![])],
                    None => b.clone(),
                };
                match ev {
                    Event::Init(_) => out.init_handlers.extend(wrap(&body)),
                    Event::Interact(_) => interact.push((guard, body.clone())),
                    Event::Change(v) => {
                        match kd.states.iter().position(|s| s.name.name == v.name) {
                            Some(si) => {
                                let sl = base + slot::FIRST_STATE + si as u32;
                                out.changes.push((sl, wrap(&body)));
                            }
                            None => {
                                let names: Vec<&str> =
                                    kd.states.iter().map(|s| s.name.name.as_str()).collect();
                                let d = no_member(
                                    "E0104",
                                    &format!("kind `{}`", kd.name.name),
                                    "state",
                                    kf,
                                    v,
                                    names,
                                    "no state variable of this name",
                                );
                                self.err(d);
                            }
                        }
                    }
                }
            }
        }
        if !interact.is_empty() && radius.is_none() {
            self.err(
                Diagnostic::error(
                    "E0005",
                    format!(
                        "kind `{}` can be interacted with but has no `radius`",
                        kd.name.name
                    ),
                )
                .at(kf, kd.name.span.clone(), "in this kind")
                .with_help("add `radius 24`: the distance in pixels from the agent's centre"),
            );
        }
        out.object = Some(Object {
            name: place.name.name.clone(),
            kind: k,
            home: (place.col.0 as i32, place.row.0 as i32),
            base,
            states: kd.states.iter().map(|s| s.name.name.clone()).collect(),
            radius,
            solid,
            interact,
            draws,
        });
        out
    }

    /// Checks a `draw` declaration: a known shape, a colour `#rgb` or `#rrggbb`, a glyph of
    /// one to three characters.
    fn draw(&mut self, f: FileId, d: &ast::DrawDecl) -> Option<ir::Draw> {
        let mut ok = true;
        let shape = ir::Shape::ALL
            .iter()
            .find(|(n, _)| *n == d.shape.name)
            .map(|(_, s)| *s);
        if shape.is_none() {
            let names = ir::Shape::ALL.iter().map(|(n, _)| *n);
            let help = match crate::diag::did_you_mean(&d.shape.name, names) {
                Some(c) => format!("did you mean `{c}`?"),
                None => format!(
                    "the shapes are {}",
                    ir::Shape::ALL
                        .iter()
                        .map(|(n, _)| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            self.err(
                Diagnostic::error("E0360", format!("unknown shape `{}`", d.shape.name))
                    .at(f, d.shape.span.clone(), "no shape of this name")
                    .with_help(help),
            );
            ok = false;
        }
        let colour = parse_colour(&d.colour.0);
        if colour.is_none() {
            self.err(
                Diagnostic::error("E0360", format!("`{}` is not a colour", d.colour.0))
                    .at(f, d.colour.1.clone(), "not `#rgb` or `#rrggbb`")
                    .with_help("write a colour as hexadecimal red, green and blue: \"#8b5a2b\" or \"#853\""),
            );
            ok = false;
        }
        if let Some((g, sp)) = &d.glyph {
            let n = g.chars().count();
            if n == 0 || n > 3 {
                self.err(
                    Diagnostic::error("E0360", format!("a glyph of {n} characters"))
                        .at(f, sp.clone(), "one to three characters")
                        .with_help("a glyph is a short mark over the shape, e.g. \"K\""),
                );
                ok = false;
            }
        }
        match (ok, shape, colour) {
            (true, Some(shape), Some(colour)) => Some(ir::Draw {
                shape,
                colour,
                glyph: d.glyph.as_ref().map(|g| g.0.clone()),
            }),
            _ => None,
        }
    }

    /// Checks the bodies of kinds that the world does not place, on a stand-in object, so
    /// that a broken kind is reported even before it is used. Nothing of it reaches the IR.
    fn check_unplaced(&mut self, synth: &'a [ast::PlaceDecl]) {
        for p in synth {
            let Some(&k) = self.kind_names.get(&p.kind.name) else {
                continue;
            };
            if self.objects.iter().any(|o| o.kind == k)
                || self.kinds[k].decl.name.span != p.kind.span
            {
                continue;
            }
            let base = self.n_slots;
            self.n_slots += slot::FIRST_STATE + self.kinds[k].decl.states.len() as u32;
            let oi = self.objects.len();
            self.objects.push(ObjInfo {
                kind: k,
                place: p,
                base,
            });
            let _ = self.lower_object(oi, false);
        }
    }

    fn reserved_type(&mut self, f: FileId, n: &Ident) {
        self.err(
            Diagnostic::error("E0003", format!("`{}` is a built-in type", n.name))
                .at(f, n.span.clone(), "already means something")
                .with_help("choose another name"),
        );
    }

    fn single(
        &mut self,
        seen: &mut HashMap<&'static str, (FileId, Span)>,
        what: &'static str,
        f: FileId,
        sp: Span,
    ) -> bool {
        if let Some((pf, ps)) = seen.get(what) {
            let d = Diagnostic::error("E0005", format!("`{what}` is given twice"))
                .at(f, sp.start..sp.start + what.len(), "given again here")
                .also(*pf, ps.start..ps.start + what.len(), "first given here")
                .with_help(format!("a world has one `{what}`"));
            self.err(d);
            false
        } else {
            seen.insert(what, (f, sp));
            true
        }
    }

    fn check_map(&mut self, f: FileId, m: &ast::MapDecl) -> bool {
        let mut ok = true;
        if let Some((c, sp)) = &m.cell {
            if *c < 2.0 || c.fract() != 0.0 || *c > 4096.0 {
                self.err(
                    Diagnostic::error(
                        "E0304",
                        "the cell size must be a whole number of pixels from 2 to 4096",
                    )
                    .at(f, sp.clone(), "bad cell size"),
                );
                ok = false;
            } else {
                self.cell = *c as i32;
                self.agent_w = self.cell / 2;
                self.agent_h = self.cell;
            }
        }
        let mut legend: HashMap<char, u8> = HashMap::new();
        let mut legend_spans: HashMap<char, Span> = HashMap::new();
        for e in &m.legend {
            if let Some(prev) = legend_spans.get(&e.ch) {
                self.err(
                    Diagnostic::error(
                        "E0302",
                        format!("the character `{}` is in the legend twice", e.ch),
                    )
                    .at(f, e.ch_span.clone(), "again here")
                    .also(f, prev.clone(), "first here"),
                );
                continue;
            }
            legend_spans.insert(e.ch, e.ch_span.clone());
            match self.tile_names.get(&e.tile.name) {
                Some(&t) => {
                    legend.insert(e.ch, t);
                }
                None => {
                    legend.insert(e.ch, 0);
                    let names: Vec<&str> = self.tile_names.keys().map(String::as_str).collect();
                    let mut d = unknown("E0102", "tile", f, &e.tile, names, "no tile of this name");
                    if self.tiles.is_empty() {
                        d = d.with_help("no tiles are declared: add `use platform`, which declares `open`, `wall` and `ladder`");
                    }
                    self.err(d);
                    ok = false;
                }
            }
        }
        if !m.has_rows || m.rows.is_empty() {
            self.err(
                Diagnostic::error("E0303", "the map has no rows")
                    .at(f, m.span.start..m.span.start + 3, "this map")
                    .with_help("add `rows { \"////\" \"/  /\" … }`, one quoted string per row"),
            );
            return false;
        }
        let width = m.rows[0].0.chars().count();
        if width == 0 {
            self.err(Diagnostic::error("E0303", "the first map row is empty").at(
                f,
                m.rows[0].1.clone(),
                "empty row",
            ));
            return false;
        }
        // The first rows of another width, then one count of the rest (a generated map
        // with thousands of bad rows is one mistake, not thousands of diagnostics).
        const SHOWN: usize = 20;
        let mut wrong = 0usize;
        for (i, (r, sp)) in m.rows.iter().enumerate().skip(1) {
            let n = r.chars().count();
            if n != width {
                wrong += 1;
                ok = false;
                if wrong > SHOWN {
                    continue;
                }
                self.err(
                    Diagnostic::error(
                        "E0300",
                        format!("map row {i} has {n} cells, but row 0 has {width}"),
                    )
                    .at(f, sp.clone(), format!("{n} cells"))
                    .also(f, m.rows[0].1.clone(), format!("{width} cells"))
                    .with_help("every row of a map must have the same length"),
                );
            }
        }
        if wrong > SHOWN {
            self.err(
                Diagnostic::error(
                    "E0300",
                    format!(
                        "{} more map rows have another length than row 0 ({width} cells)",
                        wrong - SHOWN
                    ),
                )
                .at(f, m.rows[0].1.clone(), format!("{width} cells"))
                .with_help("every row of a map must have the same length"),
            );
        }
        let mut grid = vec![];
        let mut reported: Vec<char> = vec![];
        for (r, sp) in &m.rows {
            for (bi, ch) in r.char_indices() {
                match legend.get(&ch) {
                    Some(&t) => grid.push(t),
                    None => {
                        grid.push(0);
                        ok = false;
                        if reported.contains(&ch) || legend_spans.is_empty() && !reported.is_empty()
                        {
                            continue;
                        }
                        reported.push(ch);
                        let start = sp.start + bi;
                        let mut keys: Vec<String> = vec![];
                        for e in &m.legend {
                            let k = format!("`{}`", e.ch);
                            if !keys.contains(&k) {
                                keys.push(k);
                            }
                        }
                        self.err(
                            Diagnostic::error("E0301", format!("unknown map character `{ch}`"))
                                .at(f, start..start + ch.len_utf8(), "not in the legend")
                                .with_help(if keys.is_empty() {
                                    "add a `legend { '/' = wall  'L' = ladder  ' ' = open }`"
                                        .to_string()
                                } else {
                                    format!(
                                        "the legend has {}; add `'{ch}' = TILE` to it",
                                        keys.join(", ")
                                    )
                                }),
                        );
                    }
                }
            }
        }
        if !ok {
            return false;
        }
        self.cols = width as i32;
        self.rows = m.rows.len() as i32;
        self.grid = grid;
        true
    }

    fn value_type(&mut self, f: FileId, t: &Ident, allow_kind: bool) -> Ty {
        match t.name.as_str() {
            "bool" => Ty::Bool,
            "num" => Ty::Num,
            n => match self.kind_names.get(n) {
                Some(&k) if allow_kind => Ty::Obj(k),
                Some(_) => {
                    self.err(
                        Diagnostic::error("E0200", format!("a state variable cannot hold a `{n}`"))
                            .at(f, t.span.clone(), "an object kind")
                            .with_help("use `param` for a reference to an object; a state is `bool` or `num`"),
                    );
                    Ty::Error
                }
                None => {
                    let mut names = vec!["bool", "num"];
                    if allow_kind {
                        names.extend(self.kind_names.keys().map(String::as_str));
                    }
                    let d = unknown("E0106", "type", f, t, names, "not a type")
                        .with_note("the types are `bool`, `num` and (for parameters) the kinds");
                    self.err(d);
                    Ty::Error
                }
            },
        }
    }

    fn bool_state_slot(&mut self, f: FileId, p: &ast::VarPath) -> Option<u32> {
        if self.poisoned.contains(&p.object.name) {
            return None;
        }
        let Some(&oi) = self.object_names.get(&p.object.name) else {
            let names: Vec<&str> = self.object_names.keys().map(String::as_str).collect();
            let d = unknown(
                "E0103",
                "object",
                f,
                &p.object,
                names,
                "no object of this name",
            );
            self.err(d);
            return None;
        };
        let kd = self.kinds[self.objects[oi].kind].decl;
        let kf = self.kinds[self.objects[oi].kind].file;
        match kd.states.iter().position(|s| s.name.name == p.field.name) {
            Some(si) => {
                let s = &kd.states[si];
                if s.ty.name != "bool" {
                    self.err(
                        Diagnostic::error(
                            "E0200",
                            format!(
                                "only truth values can be coupled, and `{}.{}` is a `{}`",
                                p.object.name, p.field.name, s.ty.name
                            ),
                        )
                        .at(f, p.span(), "not a `bool`")
                        .also(kf, s.ty.span.clone(), "declared here"),
                    );
                    return None;
                }
                Some(self.objects[oi].base + slot::FIRST_STATE + si as u32)
            }
            None => {
                let names: Vec<&str> = kd.states.iter().map(|s| s.name.name.as_str()).collect();
                let d = no_member(
                    "E0104",
                    &format!("`{}`", p.object.name),
                    "state",
                    f,
                    &p.field,
                    names,
                    &format!("kind `{}` has no state of this name", kd.name.name),
                );
                self.err(d);
                None
            }
        }
    }

    /// The value of parameter `name` of object `oi`: given at the placement, set by the world
    /// for the kind, or the kind's default.
    fn param(&mut self, oi: usize, name: &str, report: bool) -> Option<Val> {
        if let Some(v) = self.param_cache.get(&(oi, name.to_string())) {
            return Some(*v);
        }
        let (k, place) = (self.objects[oi].kind, self.objects[oi].place);
        let kf = self.kinds[k].file;
        let kd = self.kinds[k].decl;
        let pd = kd.params.iter().find(|p| p.name.name == name)?;
        let ty = self.value_type(kf, &pd.ty, true);
        let wf = self.world_file;
        let v = if let Some((_, e)) = place.inits.iter().find(|(n, _)| n.name == name) {
            let v = self.expr(wf, Ctx::World, e);
            self.want(wf, e, v, ty, "this parameter");
            v
        } else if let Some((sf, e)) = self.kind_sets.get(&(k, name.to_string())).cloned() {
            let v = self.expr(sf, Ctx::World, e);
            self.want(sf, e, v, ty, "this parameter");
            v
        } else if let Some(e) = &pd.init {
            let v = self.expr(kf, Ctx::Obj(oi), e);
            self.want(kf, e, v, ty, "this parameter");
            v
        } else {
            if report {
                self.err(
                    Diagnostic::error(
                        "E0352",
                        format!("`{}` needs a value for parameter `{name}`", place.name.name),
                    )
                    .at(
                        wf,
                        place.name.span.clone(),
                        format!("a `{}` without `{name}`", kd.name.name),
                    )
                    .also(kf, pd.name.span.clone(), "declared here, with no default")
                    .with_help(format!("add `{{ {name} = … }}` to the placement")),
                );
            }
            self.error_val()
        };
        self.param_cache.insert((oi, name.to_string()), v);
        Some(v)
    }

    /// Checks that a value has the wanted type.
    fn want(&mut self, f: FileId, e: &ast::Expr, v: Val, ty: Ty, what: &str) -> bool {
        if v.ty == Ty::Error || ty == Ty::Error {
            return false;
        }
        if v.ty == ty {
            return true;
        }
        let d = Diagnostic::error(
            "E0200",
            format!(
                "{what} must be {}, but this is {}",
                self.ty_name(ty),
                self.ty_name(v.ty)
            ),
        )
        .at(f, e.span.clone(), self.ty_name(v.ty));
        self.err(d);
        false
    }

    fn ty_name(&self, t: Ty) -> String {
        match t {
            Ty::Bool => "a truth value (`bool`)".into(),
            Ty::Num => "a number (`num`)".into(),
            Ty::Obj(k) => format!("an object of kind `{}`", self.kinds[k].decl.name.name),
            Ty::Error => "unknown".into(),
        }
    }

    /// A constant integer (pixel offset) from an expression without state or randomness.
    fn const_int(&mut self, f: FileId, e: &ast::Expr, v: Val) -> i32 {
        if v.ty != Ty::Num {
            if v.ty != Ty::Error {
                self.want(f, e, v, Ty::Num, "a pixel offset");
            }
            return 0;
        }
        match fold(&self.exprs, v.id) {
            Some(x) if x.is_finite() && x.abs() < 1e6 => x.round() as i32,
            _ => {
                self.err(
                    Diagnostic::error("E0202", "a pixel offset must be a constant")
                        .at(f, e.span.clone(), "depends on the state or on chance")
                        .with_help(
                            "write numbers, `cell`, `agent.w` or `agent.h` and arithmetic on them",
                        ),
                );
                0
            }
        }
    }

    fn expr(&mut self, f: FileId, ctx: Ctx, e: &'a ast::Expr) -> Val {
        match &e.kind {
            ExprKind::Num(n) => self.konst(*n),
            ExprKind::Bool(b) => {
                let id = self.push(E::Const(if *b { 1.0 } else { 0.0 }));
                Val {
                    id,
                    ty: Ty::Bool,
                    obj: 0,
                }
            }
            ExprKind::Path(p) => self.path(f, ctx, p),
            ExprKind::Unary(op, x) => {
                let v = self.expr(f, ctx, x);
                let (want, out) = match op {
                    UnOp::Not => (Ty::Bool, E::Not(v.id)),
                    UnOp::Neg => (Ty::Num, E::Neg(v.id)),
                };
                self.want(
                    f,
                    x,
                    v,
                    want,
                    if want == Ty::Bool {
                        "the operand of `!`"
                    } else {
                        "the operand of `-`"
                    },
                );
                let id = self.push(out);
                Val {
                    id,
                    ty: if v.ty == want { want } else { Ty::Error },
                    obj: 0,
                }
            }
            ExprKind::Binary(op, a, b) => {
                let va = self.expr(f, ctx, a);
                let vb = self.expr(f, ctx, b);
                let sym = format!("an operand of `{}`", op.symbol());
                let out_ty = match op {
                    BinOp::Or | BinOp::And => {
                        let x = self.want(f, a, va, Ty::Bool, &sym);
                        let y = self.want(f, b, vb, Ty::Bool, &sym);
                        if x && y {
                            Ty::Bool
                        } else {
                            Ty::Error
                        }
                    }
                    BinOp::Eq | BinOp::Ne => {
                        let ok = |t: Ty| t == Ty::Bool || t == Ty::Num || t == Ty::Error;
                        if !ok(va.ty) {
                            self.want(f, a, va, Ty::Num, &sym);
                            Ty::Error
                        } else if !ok(vb.ty) {
                            self.want(f, b, vb, Ty::Num, &sym);
                            Ty::Error
                        } else if va.ty == Ty::Error || vb.ty == Ty::Error {
                            Ty::Error
                        } else if va.ty != vb.ty {
                            let d = Diagnostic::error(
                                "E0200",
                                format!(
                                    "`{}` compares {} with {}",
                                    op.symbol(),
                                    self.ty_name(va.ty),
                                    self.ty_name(vb.ty)
                                ),
                            )
                            .at(f, e.span.clone(), "the two sides differ in type")
                            .with_help(
                                "compare numbers with numbers and truth values with truth values",
                            );
                            self.err(d);
                            Ty::Error
                        } else {
                            Ty::Bool
                        }
                    }
                    _ => {
                        let x = self.want(f, a, va, Ty::Num, &sym);
                        let y = self.want(f, b, vb, Ty::Num, &sym);
                        let out = if matches!(op, BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge) {
                            Ty::Bool
                        } else {
                            Ty::Num
                        };
                        if x && y {
                            out
                        } else {
                            Ty::Error
                        }
                    }
                };
                let id = self.push(E::Bin(*op, va.id, vb.id));
                Val {
                    id,
                    ty: out_ty,
                    obj: 0,
                }
            }
            ExprKind::If(c, a, b) => {
                let vc = self.expr(f, ctx, c);
                self.want(f, c, vc, Ty::Bool, "an `if` condition");
                let va = self.expr(f, ctx, a);
                let vb = self.expr(f, ctx, b);
                let mut ty = va.ty;
                if va.ty == Ty::Error {
                    ty = vb.ty;
                } else if vb.ty != Ty::Error && va.ty != vb.ty {
                    let d = Diagnostic::error("E0200", "the two branches of `if` differ in type")
                        .at(f, b.span.clone(), self.ty_name(vb.ty))
                        .also(f, a.span.clone(), self.ty_name(va.ty));
                    self.err(d);
                    ty = Ty::Error;
                }
                if matches!(ty, Ty::Obj(_)) {
                    self.err(
                        Diagnostic::error(
                            "E0200",
                            "an `if` expression must give a number or a truth value",
                        )
                        .at(f, e.span.clone(), "gives an object"),
                    );
                    ty = Ty::Error;
                }
                let id = self.push(E::If(vc.id, va.id, vb.id));
                Val { id, ty, obj: 0 }
            }
            ExprKind::Call(name, args) => self.call(f, ctx, e, name, args),
        }
    }

    fn call(
        &mut self,
        f: FileId,
        ctx: Ctx,
        e: &'a ast::Expr,
        name: &Ident,
        args: &'a [ast::Expr],
    ) -> Val {
        let arity = match name.name.as_str() {
            "interactable" => 0,
            "chance" | "round" | "floor" | "abs" | "has" | "on_map" | "gone" => 1,
            "uniform" | "normal" | "min" | "max" | "solid" | "empty" => 2,
            "at" | "all_empty" => 3,
            "any_at" => 4,
            "move" | "take" | "consume" | "interact" => {
                self.err(
                    Diagnostic::error(
                        "E0601",
                        format!("`{}` is a statement, not a value", name.name),
                    )
                    .at(f, name.span.clone(), "used as a value")
                    .with_help(
                        "call it on its own line inside an `effect`, handler or `every step` block",
                    ),
                );
                return self.error_val();
            }
            _ => {
                let mut d = unknown(
                    "E0106",
                    "function",
                    f,
                    name,
                    BUILTIN_FNS.to_vec(),
                    "no built-in of this name",
                );
                if self.lets.contains_key(&name.name) {
                    d = d.with_help(format!(
                        "`{}` is a `let`: write it without parentheses",
                        name.name
                    ));
                }
                self.err(d);
                for a in args {
                    let _ = self.expr(f, ctx, a);
                }
                return self.error_val();
            }
        };
        if args.len() != arity {
            self.err(
                Diagnostic::error(
                    "E0201",
                    format!(
                        "`{}` takes {arity} argument{}, but {} {} given",
                        name.name,
                        if arity == 1 { "" } else { "s" },
                        args.len(),
                        if args.len() == 1 { "was" } else { "were" }
                    ),
                )
                .at(f, e.span.clone(), "in this call")
                .with_help(signature(&name.name)),
            );
            return self.error_val();
        }
        let tile_arg = |ck: &mut Self, a: &ast::Expr| -> u8 {
            if let ExprKind::Path(p) = &a.kind {
                if p.len() == 1 {
                    if let Some(&t) = ck.tile_names.get(&p[0].name) {
                        return t;
                    }
                    let names: Vec<&str> = ck.tile_names.keys().map(String::as_str).collect();
                    let d = unknown("E0102", "tile", f, &p[0], names, "no tile of this name");
                    ck.err(d);
                    return 0;
                }
            }
            ck.err(
                Diagnostic::error("E0200", "expected the name of a tile")
                    .at(f, a.span.clone(), "not a tile")
                    .with_help(signature(&name.name)),
            );
            0
        };
        let n = name.name.as_str();
        let (node, ty) = match n {
            "interactable" => (E::Interactable, Ty::Bool),
            "has" | "on_map" | "gone" => {
                let v = self.expr(f, ctx, &args[0]);
                match v.ty {
                    Ty::Obj(_) => {
                        let o = v.obj as u32;
                        (
                            match n {
                                "has" => E::Has(o),
                                "on_map" => E::OnMap(o),
                                _ => E::Gone(o),
                            },
                            Ty::Bool,
                        )
                    }
                    Ty::Error => (E::Const(0.0), Ty::Error),
                    _ => {
                        let d = Diagnostic::error(
                            "E0200",
                            format!("`{n}` takes an object, but this is {}", self.ty_name(v.ty)),
                        )
                        .at(f, args[0].span.clone(), "not an object");
                        self.err(d);
                        (E::Const(0.0), Ty::Error)
                    }
                }
            }
            "chance" | "round" | "floor" | "abs" => {
                let v = self.expr(f, ctx, &args[0]);
                self.want(f, &args[0], v, Ty::Num, &format!("the argument of `{n}`"));
                let fun = match n {
                    "chance" => Fn1::Chance,
                    "round" => Fn1::Round,
                    "floor" => Fn1::Floor,
                    _ => Fn1::Abs,
                };
                (
                    E::F1(fun, v.id),
                    if n == "chance" { Ty::Bool } else { Ty::Num },
                )
            }
            "uniform" | "normal" | "min" | "max" => {
                let a = self.expr(f, ctx, &args[0]);
                let b = self.expr(f, ctx, &args[1]);
                self.want(f, &args[0], a, Ty::Num, &format!("an argument of `{n}`"));
                self.want(f, &args[1], b, Ty::Num, &format!("an argument of `{n}`"));
                let fun = match n {
                    "uniform" => Fn2::Uniform,
                    "normal" => Fn2::Normal,
                    "min" => Fn2::Min,
                    _ => Fn2::Max,
                };
                (E::F2(fun, a.id, b.id), Ty::Num)
            }
            "solid" | "empty" => {
                let a = self.expr(f, ctx, &args[0]);
                let b = self.expr(f, ctx, &args[1]);
                let dx = self.const_int(f, &args[0], a);
                let dy = self.const_int(f, &args[1], b);
                (
                    if n == "solid" {
                        E::Solid { dx, dy }
                    } else {
                        E::Empty { dx, dy }
                    },
                    Ty::Bool,
                )
            }
            "at" => {
                let a = self.expr(f, ctx, &args[0]);
                let b = self.expr(f, ctx, &args[1]);
                let dx = self.const_int(f, &args[0], a);
                let dy = self.const_int(f, &args[1], b);
                let tile = tile_arg(self, &args[2]);
                (E::At { dx, dy, tile }, Ty::Bool)
            }
            "all_empty" | "any_at" => {
                let a = self.expr(f, ctx, &args[0]);
                let b = self.expr(f, ctx, &args[1]);
                let c = self.expr(f, ctx, &args[2]);
                let dx = self.const_int(f, &args[0], a);
                let y0 = self.const_int(f, &args[1], b);
                let y1 = self.const_int(f, &args[2], c);
                if y1 < y0 {
                    self.err(
                        Diagnostic::error("E0202", format!("the range {y0} to {y1} is empty")).at(
                            f,
                            args[1].span.start..args[2].span.end,
                            "the second bound is below the first",
                        ),
                    );
                }
                if n == "all_empty" {
                    (E::AllEmpty { dx, y0, y1 }, Ty::Bool)
                } else {
                    let tile = tile_arg(self, &args[3]);
                    (E::AnyAt { dx, y0, y1, tile }, Ty::Bool)
                }
            }
            _ => unreachable!(),
        };
        let id = self.push(node);
        Val { id, ty, obj: 0 }
    }

    fn path(&mut self, f: FileId, ctx: Ctx, p: &[Ident]) -> Val {
        let first = &p[0];
        if p.len() == 1 {
            return self.name(f, ctx, first);
        }
        let field = &p[1];
        if first.name == "agent" {
            let node = match field.name.as_str() {
                "x" => E::AgentX,
                "y" => E::AgentY,
                "row" => E::AgentRow,
                "col" => E::AgentCol,
                "w" => E::Const(self.agent_w as f64),
                "h" => E::Const(self.agent_h as f64),
                n => match self.agent_var_names.get(n) {
                    Some(&i) => {
                        let ty = self.agent_vars[i].1;
                        let id = self.push(E::Var(i as u32));
                        return Val { id, ty, obj: 0 };
                    }
                    None => {
                        let mut names = AGENT_FIELDS.to_vec();
                        names.extend(self.agent_var_names.keys().map(String::as_str));
                        let d = no_member("E0104", "the agent", "field", f, field, names, "not a field of the agent")
                            .with_note("agent fields: x, y (pixels), row, col (its cell), w, h, and the `var`s of `agent` blocks");
                        self.err(d);
                        return self.error_val();
                    }
                },
            };
            let id = self.push(node);
            return Val {
                id,
                ty: Ty::Num,
                obj: 0,
            };
        }
        let obj = self.name(f, ctx, first);
        let oi = match obj.ty {
            Ty::Obj(_) => obj.obj,
            Ty::Error => return obj,
            _ => {
                let d = Diagnostic::error(
                    "E0200",
                    format!(
                        "`{}` is not an object, so it has no field `{}`",
                        first.name, field.name
                    ),
                )
                .at(f, first.span.clone(), self.ty_name(obj.ty));
                self.err(d);
                return self.error_val();
            }
        };
        self.field(f, oi, field)
    }

    #[expect(
        clippy::expect_used,
        reason = "param() finds a parameter the kind declares"
    )]
    fn field(&mut self, f: FileId, oi: usize, field: &Ident) -> Val {
        let base = self.objects[oi].base;
        let kd = self.kinds[self.objects[oi].kind].decl;
        let node = match field.name.as_str() {
            "x" => E::ObjX(oi as u32),
            "y" => E::ObjY(oi as u32),
            "col" => E::Var(base + slot::COL),
            "row" => E::Var(base + slot::ROW),
            n => {
                if let Some(si) = kd.states.iter().position(|s| s.name.name == n) {
                    let kf = self.kinds[self.objects[oi].kind].file;
                    let ty = self.value_type(kf, &kd.states[si].ty, false);
                    let id = self.push(E::Var(base + slot::FIRST_STATE + si as u32));
                    return Val { id, ty, obj: 0 };
                }
                if kd.params.iter().any(|p| p.name.name == n) {
                    return self
                        .param(oi, n, false)
                        .expect("a declared parameter resolves");
                }
                let mut names = OBJECT_FIELDS.to_vec();
                names.extend(kd.states.iter().map(|s| s.name.name.as_str()));
                names.extend(kd.params.iter().map(|s| s.name.name.as_str()));
                let d = no_member(
                    "E0104",
                    &format!("`{}`", self.objects[oi].place.name.name),
                    "field",
                    f,
                    field,
                    names,
                    &format!("kind `{}` has no such field", kd.name.name),
                );
                self.err(d);
                return self.error_val();
            }
        };
        let id = self.push(node);
        Val {
            id,
            ty: Ty::Num,
            obj: 0,
        }
    }

    fn name(&mut self, f: FileId, ctx: Ctx, n: &Ident) -> Val {
        if let Ctx::Obj(oi) = ctx {
            let k = self.objects[oi].kind;
            let kd = self.kinds[k].decl;
            let kf = self.kinds[k].file;
            if n.name == "self" {
                let id = self.push(E::Const(0.0));
                return Val {
                    id,
                    ty: Ty::Obj(k),
                    obj: oi,
                };
            }
            if kd.states.iter().any(|s| s.name.name == n.name)
                || kd.params.iter().any(|s| s.name.name == n.name)
            {
                return self.field(f, oi, n);
            }
            if let Some(l) = kd.lets.iter().find(|l| l.name.name == n.name) {
                let key = (oi, n.name.clone());
                match self.kind_let_state.get(&key) {
                    Some(LetState::Done(v)) => return *v,
                    Some(LetState::InProgress) => {
                        self.err(
                            Diagnostic::error(
                                "E0700",
                                format!("`{}` is defined in terms of itself", n.name),
                            )
                            .at(f, n.span.clone(), "used inside its own definition")
                            .also(
                                kf,
                                l.name.span.clone(),
                                "defined here",
                            ),
                        );
                        let v = self.error_val();
                        self.kind_let_state.insert(key, LetState::Done(v));
                        return v;
                    }
                    None => {
                        self.kind_let_state
                            .insert(key.clone(), LetState::InProgress);
                        let v = self.expr(kf, ctx, &l.value);
                        self.kind_let_state.insert(key, LetState::Done(v));
                        return v;
                    }
                }
            }
        }
        if let Some(&oi) = self.object_names.get(&n.name) {
            if ctx == Ctx::World {
                let id = self.push(E::Const(0.0));
                return Val {
                    id,
                    ty: Ty::Obj(self.objects[oi].kind),
                    obj: oi,
                };
            }
        }
        if let Some((lf, l)) = self.lets.get(&n.name).copied() {
            match self.let_state.get(&n.name) {
                Some(LetState::Done(v)) => return *v,
                Some(LetState::InProgress) => {
                    self.err(
                        Diagnostic::error(
                            "E0700",
                            format!("`{}` is defined in terms of itself", n.name),
                        )
                        .at(f, n.span.clone(), "used inside its own definition")
                        .also(lf, l.name.span.clone(), "defined here"),
                    );
                    let v = self.error_val();
                    self.let_state.insert(n.name.clone(), LetState::Done(v));
                    return v;
                }
                None => {
                    if self.let_depth >= 64 {
                        self.err(
                            Diagnostic::error("E0700", "definitions nested more than 64 deep")
                                .at(f, n.span.clone(), "one `let` too many in this chain")
                                .with_help("shorten the chain of `let`s that use each other"),
                        );
                        return self.error_val();
                    }
                    self.let_state.insert(n.name.clone(), LetState::InProgress);
                    self.let_depth += 1;
                    let v = self.expr(lf, Ctx::World, &l.value);
                    self.let_depth -= 1;
                    self.let_state.insert(n.name.clone(), LetState::Done(v));
                    return v;
                }
            }
        }
        if self.poisoned.contains(&n.name) {
            return self.error_val();
        }
        let c = match n.name.as_str() {
            "width" => Some((self.cols * self.cell) as f64),
            "height" => Some((self.rows * self.cell) as f64),
            "cell" => Some(self.cell as f64),
            "cols" => Some(self.cols as f64),
            "rows" => Some(self.rows as f64),
            _ => None,
        };
        if let Some(c) = c {
            return self.konst(c);
        }
        if self.tile_names.contains_key(&n.name) {
            self.err(
                Diagnostic::error("E0200", format!("`{}` is a tile, not a value", n.name))
                    .at(f, n.span.clone(), "a tile")
                    .with_help(format!("ask about tiles with `at(dx, dy, {})`", n.name)),
            );
            return self.error_val();
        }
        let mut names: Vec<&str> = self.lets.keys().map(String::as_str).collect();
        names.extend(BUILTIN_CONSTS);
        let mut label = "nothing of this name is in scope";
        match ctx {
            Ctx::World => names.extend(self.object_names.keys().map(String::as_str)),
            Ctx::Obj(oi) => {
                let kd = self.kinds[self.objects[oi].kind].decl;
                names.extend(kd.states.iter().map(|s| s.name.name.as_str()));
                names.extend(kd.params.iter().map(|s| s.name.name.as_str()));
                names.extend(kd.lets.iter().map(|s| s.name.name.as_str()));
                names.push("self");
                if self.object_names.contains_key(&n.name) {
                    label = "a kind sees objects only through its parameters";
                }
            }
        }
        let d = unknown("E0107", "name", f, n, names, label);
        self.err(d);
        self.error_val()
    }

    fn block(&mut self, f: FileId, ctx: Ctx, b: &'a ast::Block, w: Where) -> Vec<S> {
        b.stmts
            .iter()
            .filter_map(|s| self.stmt(f, ctx, s, w))
            .collect()
    }

    #[expect(
        clippy::expect_used,
        reason = "an assignment's target has at least one name (the grammar)"
    )]
    fn stmt(&mut self, f: FileId, ctx: Ctx, s: &'a Stmt, w: Where) -> Option<S> {
        match s {
            Stmt::If {
                cond, then, els, ..
            } => {
                let c = self.expr(f, ctx, cond);
                self.want(f, cond, c, Ty::Bool, "an `if` condition");
                let t = self.block(f, ctx, then, w);
                let e = els
                    .as_ref()
                    .map(|b| self.block(f, ctx, b, w))
                    .unwrap_or_default();
                Some(S::If(c.id, t, e))
            }
            Stmt::Assign { target, value, .. } => {
                let v = self.expr(f, ctx, value);
                let tspan =
                    target[0].span.start..target.last().expect("a target has a name").span.end;
                // agent.x / agent.y: only at the start
                if target.len() == 2
                    && target[0].name == "agent"
                    && (target[1].name == "x" || target[1].name == "y")
                {
                    if w != Where::Start {
                        self.err(
                            Diagnostic::error(
                                "E0600",
                                format!("`agent.{}` can be set only in `start`", target[1].name),
                            )
                            .at(f, tspan, "the agent moves only with `move(dx, dy)`")
                            .with_help("write `move(dx, dy)`; gravity and the map decide the rest"),
                        );
                        return None;
                    }
                    self.want(f, value, v, Ty::Num, "a position");
                    return Some(if target[1].name == "x" {
                        S::SetAgentX(v.id)
                    } else {
                        S::SetAgentY(v.id)
                    });
                }
                let (slot, ty) = self.assignable(f, ctx, target)?;
                self.want(f, value, v, ty, "the assigned value");
                Some(S::Set { slot, value: v.id })
            }
            Stmt::Call { name, args, span } => {
                let n = name.name.as_str();
                let allowed = match n {
                    "move" => matches!(w, Where::Effect | Where::Every),
                    "interact" => w == Where::Effect,
                    "take" | "consume" => w != Where::Start,
                    _ => {
                        let mut names = BUILTIN_STMTS.to_vec();
                        if BUILTIN_FNS.contains(&n) {
                            self.err(
                                Diagnostic::error(
                                    "E0601",
                                    format!("`{n}` gives a value; it does nothing on its own"),
                                )
                                .at(f, span.clone(), "a value used as a statement")
                                .with_help(
                                    "use it in an expression, e.g. `if …`, or an assignment",
                                ),
                            );
                            return None;
                        }
                        names.sort();
                        let d = unknown("E0106", "statement", f, name, names, "no statement of this name")
                            .with_note("statements: `move(dx, dy)`, `interact()`, `take(object)`, `consume(object)`, assignments and `if`");
                        self.err(d);
                        return None;
                    }
                };
                if !allowed {
                    let place = match w {
                        Where::Start => "in `start`",
                        Where::Effect => "in a primitive's effect",
                        Where::Every => "in `every step`",
                        Where::Handler => "in a kind's handler",
                    };
                    self.err(
                        Diagnostic::error("E0601", format!("`{n}` cannot be used {place}"))
                            .at(f, span.clone(), "not allowed here")
                            .with_help(match n {
                                "move" => {
                                    "the agent moves in primitive effects and `every step` blocks"
                                }
                                "interact" => "`interact()` belongs in a primitive's effect",
                                _ => "objects go into the bag in effects and handlers",
                            }),
                    );
                    return None;
                }
                let arity = match n {
                    "move" => 2,
                    "interact" => 0,
                    _ => 1,
                };
                if args.len() != arity {
                    self.err(
                        Diagnostic::error(
                            "E0201",
                            format!(
                                "`{n}` takes {arity} argument{}, but {} {} given",
                                if arity == 1 { "" } else { "s" },
                                args.len(),
                                if args.len() == 1 { "was" } else { "were" }
                            ),
                        )
                        .at(f, span.clone(), "in this call")
                        .with_help(signature(n)),
                    );
                    return None;
                }
                match n {
                    "move" => {
                        let a = self.expr(f, ctx, &args[0]);
                        let b = self.expr(f, ctx, &args[1]);
                        self.want(f, &args[0], a, Ty::Num, "a move in pixels");
                        self.want(f, &args[1], b, Ty::Num, "a move in pixels");
                        Some(S::Move(a.id, b.id))
                    }
                    "interact" => Some(S::Interact),
                    _ => {
                        let v = self.expr(f, ctx, &args[0]);
                        match v.ty {
                            Ty::Obj(_) => Some(if n == "take" {
                                S::Take(v.obj as u32)
                            } else {
                                S::Consume(v.obj as u32)
                            }),
                            Ty::Error => None,
                            _ => {
                                let d = Diagnostic::error(
                                    "E0200",
                                    format!(
                                        "`{n}` takes an object, but this is {}",
                                        self.ty_name(v.ty)
                                    ),
                                )
                                .at(
                                    f,
                                    args[0].span.clone(),
                                    "not an object",
                                );
                                self.err(d);
                                None
                            }
                        }
                    }
                }
            }
        }
    }

    #[expect(
        clippy::expect_used,
        reason = "an assignment's target has at least one name (the grammar)"
    )]
    fn assignable(&mut self, f: FileId, ctx: Ctx, target: &[Ident]) -> Option<(u32, Ty)> {
        let tspan = target[0].span.start..target.last().expect("a target has a name").span.end;
        let not_assignable = |ck: &mut Self, why: &str| {
            ck.err(
                Diagnostic::error(
                    "E0600",
                    format!(
                        "cannot assign to `{}`",
                        target
                            .iter()
                            .map(|i| i.name.as_str())
                            .collect::<Vec<_>>()
                            .join(".")
                    ),
                )
                .at(f, tspan.clone(), why.to_string())
                .with_help(
                    "only state variables (`state`) and agent variables (`var`) can be assigned",
                ),
            );
            None
        };
        if target.len() == 2 && target[0].name == "agent" {
            return match self.agent_var_names.get(&target[1].name) {
                Some(&i) => Some((i as u32, self.agent_vars[i].1)),
                None => {
                    if AGENT_FIELDS.contains(&target[1].name.as_str()) {
                        return not_assignable(self, "a built-in field of the agent");
                    }
                    let names: Vec<&str> =
                        self.agent_var_names.keys().map(String::as_str).collect();
                    let d = unknown(
                        "E0104",
                        "agent variable",
                        f,
                        &target[1],
                        names,
                        "declare it with `agent { var NAME: num = 0 }`",
                    );
                    self.err(d);
                    None
                }
            };
        }
        let (oi, field) = if target.len() == 1 {
            match ctx {
                Ctx::Obj(oi) => (oi, &target[0]),
                Ctx::World => {
                    if self.lets.contains_key(&target[0].name) {
                        return not_assignable(self, "a `let` is a fixed definition");
                    }
                    let names: Vec<&str> = self.object_names.keys().map(String::as_str).collect();
                    let d = unknown(
                        "E0107",
                        "name",
                        f,
                        &target[0],
                        names,
                        "write `object.state = …` or `agent.var = …`",
                    );
                    self.err(d);
                    return None;
                }
            }
        } else {
            let v = self.name(f, ctx, &target[0]);
            match v.ty {
                Ty::Obj(_) => (v.obj, &target[1]),
                Ty::Error => return None,
                _ => return not_assignable(self, "not an object"),
            }
        };
        let kd = self.kinds[self.objects[oi].kind].decl;
        let kf = self.kinds[self.objects[oi].kind].file;
        match kd.states.iter().position(|s| s.name.name == field.name) {
            Some(si) => {
                let ty = self.value_type(kf, &kd.states[si].ty, false);
                Some((self.objects[oi].base + slot::FIRST_STATE + si as u32, ty))
            }
            None => {
                if kd.params.iter().any(|p| p.name.name == field.name) {
                    return not_assignable(self, "a parameter is fixed when the object is placed");
                }
                if OBJECT_FIELDS.contains(&field.name.as_str()) {
                    return not_assignable(self, "positions change only with `take` and `consume`");
                }
                let names: Vec<&str> = kd.states.iter().map(|s| s.name.name.as_str()).collect();
                let d = no_member(
                    "E0104",
                    &format!("kind `{}`", kd.name.name),
                    "state",
                    f,
                    field,
                    names,
                    "no state variable of this name",
                );
                self.err(d);
                None
            }
        }
    }
}

fn assigns(s: &Stmt, field: &str) -> bool {
    match s {
        Stmt::Assign { target, .. } => {
            target.len() == 2 && target[0].name == "agent" && target[1].name == field
        }
        Stmt::If { then, els, .. } => {
            then.stmts.iter().any(|s| assigns(s, field))
                && els
                    .as_ref()
                    .is_some_and(|b| b.stmts.iter().any(|s| assigns(s, field)))
        }
        _ => false,
    }
}

fn snippet(e: &ast::Expr) -> String {
    match &e.kind {
        ExprKind::Path(p) => p
            .iter()
            .map(|i| i.name.as_str())
            .collect::<Vec<_>>()
            .join("."),
        _ => "object".into(),
    }
}

fn signature(name: &str) -> String {
    let s = match name {
        "uniform" => "uniform(lo, hi): a real drawn uniformly in [lo, hi)",
        "normal" => "normal(mean, sd): a normal deviate",
        "chance" => "chance(p): true with probability p",
        "round" | "floor" | "abs" => "round(x), floor(x), abs(x)",
        "min" | "max" => "min(a, b), max(a, b)",
        "at" => "at(dx, dy, TILE): the tile at the agent's point (x + dx, y + dy) is TILE",
        "any_at" => "any_at(dx, y0, y1, TILE): some point (x + dx, y + k), y0 <= k <= y1, is TILE",
        "solid" => {
            "solid(dx, dy): a solid tile, a solid object or the map's edge at (x + dx, y + dy)"
        }
        "empty" => "empty(dx, dy): an empty tile and no solid object at (x + dx, y + dy)",
        "all_empty" => {
            "all_empty(dx, y0, y1): every point (x + dx, y + k), y0 <= k <= y1, is empty"
        }
        "interactable" => "interactable(): some object in reach can be interacted with",
        "has" | "on_map" | "gone" => "has(object), on_map(object), gone(object)",
        "move" => "move(dx, dy): moves the agent by (dx, dy) pixels at the end of the step",
        "interact" => "interact(): runs the interact handlers of the objects in reach",
        "take" | "consume" => "take(object) puts it in the bag; consume(object) uses it up",
        _ => "see docs/language.md",
    };
    s.to_string()
}

/// Whether an expression draws random numbers.
fn draws(exprs: &[E], id: ir::ExprId) -> bool {
    match &exprs[id as usize] {
        E::F1(Fn1::Chance, _) | E::F2(Fn2::Uniform | Fn2::Normal, _, _) | E::UniformC(..) => true,
        E::Not(a) | E::Neg(a) | E::F1(_, a) | E::BinC(_, a, _) => draws(exprs, *a),
        E::Bin(_, a, b) | E::F2(_, a, b) => draws(exprs, *a) || draws(exprs, *b),
        E::If(c, a, b) => draws(exprs, *c) || draws(exprs, *a) || draws(exprs, *b),
        _ => false,
    }
}

/// Folds an expression without state or chance to a number.
pub(crate) fn fold(exprs: &[E], id: ir::ExprId) -> Option<f64> {
    let b = |x: bool| if x { 1.0 } else { 0.0 };
    Some(match &exprs[id as usize] {
        E::Const(c) => *c,
        E::Not(a) => b(fold(exprs, *a)? == 0.0),
        E::Neg(a) => -fold(exprs, *a)?,
        E::Bin(op, x, y) => op.apply(fold(exprs, *x)?, fold(exprs, *y)?),
        E::If(c, x, y) => {
            if fold(exprs, *c)? != 0.0 {
                fold(exprs, *x)?
            } else {
                fold(exprs, *y)?
            }
        }
        E::F1(Fn1::Round, a) => fold(exprs, *a)?.round(),
        E::F1(Fn1::Floor, a) => fold(exprs, *a)?.floor(),
        E::F1(Fn1::Abs, a) => fold(exprs, *a)?.abs(),
        E::F2(Fn2::Min, x, y) => fold(exprs, *x)?.min(fold(exprs, *y)?),
        E::F2(Fn2::Max, x, y) => fold(exprs, *x)?.max(fold(exprs, *y)?),
        _ => return None,
    })
}

fn item_span(it: &Item) -> Span {
    match it {
        Item::Use(i) => i.span.clone(),
        Item::Tile(t) => t.name.span.clone(),
        Item::Kind(k) => k.name.span.clone(),
        Item::Primitive(p) => p.name.span.clone(),
        Item::Let(l) => l.name.span.clone(),
        Item::Map(m) => m.span.start..m.span.start + 3,
        Item::Agent(_) => 0..0,
        Item::Place(p) => p.name.span.clone(),
        Item::Couple(c) => c.source.span(),
        Item::Set(s) => s.path.span(),
        Item::Start(b) => b.span.clone(),
        Item::Goal(e) => e.span.clone(),
        Item::Observe(o) => o.span.clone(),
        Item::Gravity(g) => g.span.clone(),
        Item::Every(b) => b.span.clone(),
    }
}

/// `object.field` as written.
fn path_text(p: &ast::VarPath) -> String {
    format!("{}.{}", p.object.name, p.field.name)
}
