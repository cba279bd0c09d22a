//! The `.tw` world language: grammar (`grammar/tw.pest`), typed AST with spans, checker, and
//! the resolved World IR that the simulator runs. The stdlib (`stdlib/*.tw`) is compiled in.
//!
//! Takes: a `.tw` source in a [`SourceMap`]. Gives: a [`World`] (the IR) or every diagnostic
//! of the file and of the modules it uses. The language is described in `docs/language.md`;
//! the Treasure Game facts it reproduces are those of Konidaris et al. (JAIR 2018) with the
//! seed paper's rules (Sartor et al.).

pub mod ast;
pub mod bounds;
pub mod check;
pub mod format;
pub mod ir;
pub mod parse;

pub use ir::World;

use crate::diag::{Diagnostic, FileId, SourceMap};
use std::path::Path;

/// The stdlib modules, by name, compiled into the binary.
pub const STDLIB: &[(&str, &str)] = &[
    ("platform", include_str!("../../stdlib/platform.tw")),
    ("objects", include_str!("../../stdlib/objects.tw")),
];

/// The source of a stdlib module.
pub fn stdlib_module(name: &str) -> Option<&'static str> {
    STDLIB.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// The syntax tree of the stdlib module `STDLIB[i]`, parsed once per process: its text is fixed, and a tree
/// holds no file id (only offsets), so every world that uses the module can take a copy.
/// `None` when the module does not parse (never for the shipped stdlib; the load then
/// parses it itself and reports the errors).
fn stdlib_ast(i: usize) -> Option<&'static ast::File> {
    static PARSED: [std::sync::OnceLock<Option<ast::File>>; STDLIB.len()] =
        [const { std::sync::OnceLock::new() }; STDLIB.len()];
    PARSED
        .get(i)?
        .get_or_init(|| parse::parse_all(FileId::default(), STDLIB[i].1).ok())
        .as_ref()
}

/// Loads a world: parses it and the modules it uses (recursively), checks, lowers.
pub fn load(map: &mut SourceMap, file: FileId) -> Result<World, Vec<Diagnostic>> {
    match load_with_warnings(map, file) {
        (Some(w), _) => Ok(w),
        (None, d) => Err(d),
    }
}

/// Loads a world and gives its warnings too: the world is `None` when there is an error.
pub fn load_with_warnings(map: &mut SourceMap, file: FileId) -> (Option<World>, Vec<Diagnostic>) {
    let (w, mut diags, module) = load_inner(map, file);
    if module && w.is_none() && !crate::diag::has_errors(&diags) {
        let name = map.name(file).to_string();
        diags.push(
            Diagnostic::error("E0006", format!("`{name}` is a module, not a world"))
                .at(file, 0..0, "no `map`, `start`, `goal` or `observe` here")
                .with_help("a world uses modules (`use platform`) and adds a map, objects, a start, a goal and a state vector"),
        );
    }
    (w, diags)
}

/// Whether a parsed file says anything only a world says.
fn is_world_file(f: &ast::File) -> bool {
    f.items.iter().any(|it| {
        matches!(
            it,
            ast::Item::Map(_)
                | ast::Item::Place(_)
                | ast::Item::Couple(_)
                | ast::Item::Set(_)
                | ast::Item::Start(_)
                | ast::Item::Goal(_)
                | ast::Item::Observe(_)
        )
    })
}

/// The error of a file with nothing in it but blank space and comments: at its start (1:1).
fn empty_file(name: &str, file: FileId, text: &str) -> Diagnostic {
    let what = if text.trim().is_empty() {
        "the file is empty"
    } else {
        "the file holds only comments"
    };
    Diagnostic::error("E0007", format!("`{name}` has nothing in it: no map, no definitions"))
        .at(file, 0..0, what)
        .with_help("a world uses modules (`use platform`) and adds a map, objects, a start, a goal and a state vector (see `examples/treasure.tw`)")
}

/// Loads a world, or checks a module: (world, diagnostics, whether the file is a module).
fn load_inner(map: &mut SourceMap, file: FileId) -> (Option<World>, Vec<Diagnostic>, bool) {
    let mut module = false;
    let mut diags = vec![];
    let mut parsed = vec![];
    let mut loaded: Vec<String> = vec![];
    // Each file to read, whether it is the world, and the stdlib module it is, if one.
    let mut queue = std::collections::VecDeque::from([(file, true, None)]);
    while let Some((f, is_world, stdlib)) = queue.pop_front() {
        let text = map.text(f).to_string();
        let tree = match stdlib.and_then(stdlib_ast) {
            Some(ast) => Ok(ast.clone()),
            None => parse::parse_all(f, &text),
        };
        match tree {
            Ok(ast) => {
                let is_world = if f == file {
                    if ast.items.is_empty() {
                        diags.push(empty_file(map.name(f), f, &text));
                        return (None, diags, false);
                    }
                    module = !is_world_file(&ast);
                    !module
                } else {
                    is_world
                };
                for it in &ast.items {
                    let ast::Item::Use(m) = it else { continue };
                    if loaded.contains(&m.name) {
                        continue;
                    }
                    match STDLIB.iter().position(|(n, _)| *n == m.name) {
                        Some(i) => {
                            let id = map.add(format!("<stdlib>/{}.tw", m.name), STDLIB[i].1);
                            loaded.push(m.name.clone());
                            queue.push_back((id, false, Some(i)));
                        }
                        None => {
                            let names = STDLIB.iter().map(|(n, _)| *n);
                            let d =
                                Diagnostic::error("E0002", format!("unknown module `{}`", m.name))
                                    .at(f, m.span.clone(), "no stdlib module of this name");
                            let d = match crate::diag::did_you_mean(&m.name, names) {
                                Some(c) => d.with_help(format!("did you mean `{c}`?")),
                                None => d.with_help(format!(
                                    "the stdlib modules are {}",
                                    STDLIB
                                        .iter()
                                        .map(|(n, _)| format!("`{n}`"))
                                        .collect::<Vec<_>>()
                                        .join(", ")
                                )),
                            };
                            diags.push(d);
                        }
                    }
                }
                parsed.push(check::Parsed {
                    file: f,
                    ast,
                    is_world,
                    len: text.len(),
                });
            }
            Err(d) => diags.extend(d),
        }
    }
    // A syntax error leaves nothing to check; an unknown module does not stop the check of
    // the rest (its missing names are reported with a hint to the `use`).
    if diags.iter().any(|d| d.code == "E0001") {
        return (None, diags, module);
    }
    // Modules first (in load order), the world last: declarations from modules come first.
    parsed.sort_by_key(|p| (p.is_world, p.file));
    let (world, more) = check::check(&parsed);
    diags.extend(more);
    // In source order: by file (the world first), then position.
    diags.sort_by_key(|d| d.primary().map(|l| (l.file, l.span.start)));
    let world = world.map(|mut w| {
        w.name = map.name(file).to_string();
        w
    });
    if let Some(w) = world.as_ref().filter(|_| !crate::diag::has_errors(&diags)) {
        // One simulator for both checks.
        let sim = crate::sim::Simulator::new(w.clone());
        diags.extend(start_in_solid(&sim, &parsed));
        diags.extend(goal_unobserved(&sim, &parsed));
        diags.extend(one_way_unobserved(&sim, &parsed));
        diags.extend(ladders_closed_below(w, &parsed));
    }
    if crate::diag::has_errors(&diags) {
        (None, diags, module)
    } else {
        (world, diags, module)
    }
}

/// The file and span of the world file's first item that `span_of` picks.
fn world_item(
    parsed: &[check::Parsed],
    span_of: impl Fn(&ast::Item) -> Option<std::ops::Range<usize>>,
) -> Option<(FileId, std::ops::Range<usize>)> {
    parsed
        .iter()
        .filter(|p| p.is_world)
        .flat_map(|p| p.ast.items.iter().map(move |it| (p.file, it)))
        .find_map(|(f, it)| span_of(it).map(|s| (f, s)))
}

/// Where the world file `file` of `map` states its goal (the expression after `goal`), for a
/// diagnostic about the goal that comes after the world loaded (`tsc plan`'s W0840); `None`
/// when the file does not parse or has no goal.
pub fn goal_span(map: &SourceMap, file: FileId) -> Option<std::ops::Range<usize>> {
    let ast = parse::parse_all(file, map.text(file)).ok()?;
    ast.items.iter().find_map(|it| match it {
        ast::Item::Goal(e) => Some(e.span.clone()),
        _ => None,
    })
}

/// Starts drawn to look for one inside a wall ([`start_in_solid`]).
const START_DRAWS: u64 = 64;

/// E0354: a start that puts the agent inside a solid tile or object (or off the map) in some
/// of [`START_DRAWS`] draws (seeds 0, 1, …): no primitive is then available, and discovery
/// finds no option. Said at the `start` block, with the cell and the draw.
fn start_in_solid(sim: &crate::sim::Simulator, parsed: &[check::Parsed]) -> Option<Diagnostic> {
    let (file, span) = world_item(parsed, |it| match it {
        ast::Item::Start(b) => Some(b.span.clone()),
        _ => None,
    })?;
    let (seed, s) = (0..START_DRAWS).find_map(|seed| {
        let s = crate::sim::Env::reset(sim, &mut crate::rng::seeded(seed));
        sim.agent_in_solid(&s).then_some((seed, s))
    })?;
    let (col, row) = sim.agent_cell(&s);
    Some(
        Diagnostic::error(
            "E0354",
            format!(
                "the start puts the agent inside a solid cell: ({col}, {row}), at x = {}, y = {} (seed {seed})",
                s.x, s.y
            ),
        )
        .at(file, span, "this start")
        .with_help(
            "start the agent in an open cell: `agent.x` is its centre and `agent.y` its top edge, in pixels (a cell is `cell` pixels; column c spans c × cell to (c + 1) × cell)",
        ),
    )
}

/// W0205: a goal that reads what the `observe` block does not give back (a door's `closed`
/// with only the lever's angle observed, `has(gold)` with only the treasure's x): a learner
/// can tell where the goal holds only from what it observes, and where that does not decide
/// it, `tsc compile` stops with the evidence. Said at `check`, with the fix.
fn goal_unobserved(sim: &crate::sim::Simulator, parsed: &[check::Parsed]) -> Option<Diagnostic> {
    let (file, span) = world_item(parsed, |it| match it {
        ast::Item::Goal(e) => Some(e.span.clone()),
        _ => None,
    })?;
    let missing = crate::sim::Env::goal_unobserved(sim);
    if missing.is_empty() {
        return None;
    }
    let n = missing.len();
    let list = if n == 1 {
        missing[0].clone()
    } else {
        format!("{} and {}", missing[..n - 1].join(", "), missing[n - 1])
    };
    Some(
        Diagnostic::warning(
            "W0205",
            format!("the goal reads {list}, which the `observe` block does not give back"),
        )
        .at(file, span, "read here")
        .with_help(
            "a learner then tells where the goal holds only from what it does observe (a lever's angle for the door it opens); observe it (e.g. `door = d.closed`; for where an object is, its `x` and `y`) unless that is so",
        ),
    )
}

/// W0305: a run of `ladder` cells (the platform module's climbing tile) whose foot stands on
/// a solid tile. Climbing needs a ladder under the agent's centre, and walking is not possible
/// where both climbs are (`platform`'s `on_ladder`): an agent standing at such a foot is on the
/// ladder, so one that walks into it can only climb. With a solid tile above the run as well,
/// it can never walk again (an `L` in the row the agent stands on: discovery finds only the
/// four moves); with an open top, the floor is cut at this column and the ladder leads only
/// up. A ladder that joins two floors fills the wall row between them (its foot is the lower
/// floor's open cell). Said at the foot's map character, with the fix; doors count as open.
fn ladders_closed_below(w: &ir::World, parsed: &[check::Parsed]) -> Vec<Diagnostic> {
    let Some(ladder) = w.tile_index("ladder") else {
        return Vec::new();
    };
    let (cols, rows) = (w.cols.max(0) as usize, w.rows.max(0) as usize);
    let tile = |r: usize, c: usize| w.grid.get(r * cols + c).copied();
    let solid = |r: usize, c: usize| {
        tile(r, c).is_some_and(|t| w.tiles[t as usize].solid)
            && w.cell_obj.get(r * cols + c) == Some(&u32::MAX)
    };
    let map_rows: Vec<(FileId, (String, std::ops::Range<usize>))> = parsed
        .iter()
        .filter(|p| p.is_world)
        .flat_map(|p| p.ast.items.iter().map(move |it| (p.file, it)))
        .filter_map(|(f, it)| match it {
            ast::Item::Map(m) => Some((f, m)),
            _ => None,
        })
        .flat_map(|(f, m)| m.rows.iter().map(move |r| (f, r.clone())))
        .collect();
    let mut out = Vec::new();
    for c in 0..cols {
        let mut r = 0;
        while r < rows {
            if tile(r, c) != Some(ladder) {
                r += 1;
                continue;
            }
            let top = r;
            while r < rows && tile(r, c) == Some(ladder) {
                r += 1;
            }
            let foot = r - 1;
            if r >= rows || !solid(r, c) {
                continue;
            }
            let open_top = top == 0 || !solid(top - 1, c);
            let Some((file, (text, span))) = map_rows.get(foot) else {
                continue;
            };
            let at = text
                .char_indices()
                .nth(c)
                .map_or(span.start, |(i, _)| span.start + i);
            let len = text[at - span.start..]
                .chars()
                .next()
                .map_or(1, char::len_utf8);
            let (message, label) = if open_top {
                (
                    format!("the ladder at column {c} stands on a solid tile in row {foot}, the row the agent walks on there: an agent that walks into it can only climb, and the floor is cut at this column"),
                    "the ladder's foot",
                )
            } else {
                (
                    format!("the ladder at column {c}, row {foot} leads nowhere: solid tiles above and below it, in the row the agent walks on, and an agent that walks into it can never walk again"),
                    "a ladder closed at both ends",
                )
            };
            out.push(
                Diagnostic::warning("W0305", message)
                    .at(*file, at..at + len, label)
                    .with_help(
                        "at a ladder's foot both climbs are open, and `platform` allows no walking where both are; a ladder that joins two floors fills the wall row between them, and its foot is the lower floor's open cell: put the `L` in the wall row, not in the row the agent walks on",
                    ),
            );
        }
    }
    out
}

/// W0605: a one-way trigger's target that the `observe` block does not give back, while the
/// trigger's source can change back. After a pull down and back up, a lever says nothing of
/// the door its pull opened for good: the door is state the learner cannot see, and a model
/// of what it sees plans through a door that may be shut (a random world: model goal
/// probability 1.0, the world 0.88). Said at the coupling, with the fix.
fn one_way_unobserved(sim: &crate::sim::Simulator, parsed: &[check::Parsed]) -> Vec<Diagnostic> {
    let w = sim.world();
    // The values each slot can be set to after reset: 0, 1, or both (a non-constant value).
    let mut can = vec![[false; 2]; w.number_of_slots()];
    let mark =
        |slot: u32, value: ir::ExprId, can: &mut Vec<[bool; 2]>| match w.exprs[value as usize] {
            ir::E::Const(c) => can[slot as usize][usize::from(c != 0.0)] = true,
            _ => can[slot as usize] = [true, true],
        };
    let mut stack: Vec<&ir::S> = Vec::new();
    stack.extend(w.start.iter().chain(&w.every));
    stack.extend(w.on_change.iter().flatten().flatten());
    stack.extend(w.primitives.iter().flat_map(|p| &p.effect));
    stack.extend(
        w.objects
            .iter()
            .flat_map(|o| o.interact.iter().flat_map(|(_, b)| b)),
    );
    while let Some(st) = stack.pop() {
        match st {
            ir::S::Set { slot, value } => mark(*slot, *value, &mut can),
            ir::S::If(_, a, b) => stack.extend(a.iter().chain(b)),
            _ => {}
        }
    }
    for &(t, x) in w.couplings.iter().flatten().flatten() {
        can[t as usize][usize::from(x != 0.0)] = true;
    }
    let read: std::collections::BTreeSet<u32> = w
        .exprs
        .iter()
        .filter_map(|e| match e {
            ir::E::Var(s) => Some(*s),
            _ => None,
        })
        .collect();
    let mut out = Vec::new();
    for (src, lists) in w.couplings.iter().enumerate() {
        for on in 0..2 {
            for &(t, x) in &lists[on] {
                let both_ways = lists[1 - on].contains(&(t, 1.0 - x));
                if both_ways || !can[src][1 - on] || !read.contains(&t) || sim.slot_observed(t) {
                    continue;
                }
                let (sname, tname) = (&w.slot_names[src], &w.slot_names[t as usize]);
                let path = |p: &ast::VarPath| format!("{}.{}", p.object.name, p.field.name);
                let Some((file, span)) = world_item(parsed, |it| match it {
                    ast::Item::Couple(c)
                        if c.one_way
                            && path(&c.source) == *sname
                            && c.targets.iter().any(|(_, p)| path(p) == *tname) =>
                    {
                        let i = c.targets.iter().position(|(_, p)| path(p) == *tname)?;
                        Some(c.target_span(i))
                    }
                    _ => None,
                }) else {
                    continue;
                };
                let becomes = if on == 1 { "true" } else { "false" };
                out.push(
                    Diagnostic::warning(
                        "W0605",
                        format!(
                            "`{tname}` follows `{sname}` one way only, and the `observe` block does not give it back"
                        ),
                    )
                    .at(file, span, "set when the source becomes ".to_string() + becomes)
                    .with_note(format!(
                        "`{sname}` can change back, and then says nothing of `{tname}`: a learner sees the same state whether it was set or not"
                    ))
                    .with_help(format!(
                        "observe it (e.g. `{} = {tname}`), or make the coupling two-way (`->`)",
                        tname.replace('.', "_")
                    )),
                );
            }
        }
    }
    out
}

/// Checks one `.tw` file, a world or a module (loading the stdlib modules it uses into `map`);
/// all its diagnostics.
pub fn check_source(map: &mut SourceMap, file: FileId) -> Vec<Diagnostic> {
    load_inner(map, file).1
}

/// Reads and loads a world from a path (for the CLI and tests).
pub fn load_path(path: &Path) -> Result<(World, SourceMap), (SourceMap, Vec<Diagnostic>)> {
    let mut map = SourceMap::new();
    let id = match map.read(path) {
        Ok(id) => id,
        Err(e) => {
            return Err((map, vec![Diagnostic::error("E0000", e)]));
        }
    };
    match load(&mut map, id) {
        Ok(w) => Ok((w, map)),
        Err(d) => Err((map, d)),
    }
}

/// Loads a world from source text (for tests): the name is used in diagnostics.
pub fn load_str(
    name: &str,
    text: &str,
) -> Result<(World, SourceMap), (SourceMap, Vec<Diagnostic>)> {
    let mut map = SourceMap::new();
    let id = map.add(name, text);
    match load(&mut map, id) {
        Ok(w) => Ok((w, map)),
        Err(d) => Err((map, d)),
    }
}
