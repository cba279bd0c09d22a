//! The world's semantics: World IR → state, `available(state)`, `step(state, primitive, rng)`.
//!
//! Takes: a checked [`World`]. Gives: a [`Simulator`] implementing [`Env`], the contract with
//! discovery, exploration and execution. Physics follow the Treasure Game of Konidaris et al.
//! (JAIR 2018; the public gym-treasure-game fixes the numbers), with whatever the world's
//! `.tw` source says on top: the moves, their availability and gravity are written in the
//! language (`stdlib/platform.tw`), the engine only answers geometric questions.
//!
//! One step of primitive `p`:
//! 1. decide whether the agent falls: the gravity condition, on the state the step starts from;
//! 2. run `p`'s effect, then the `every step` blocks; `move(dx, dy)` adds to the step's motion;
//!    when the agent falls, the vertical motion becomes the fall amount;
//! 3. move horizontally; then, if the agent is unsupported and moving down, descend pixel by
//!    pixel while the gravity condition holds (it lands on floors, not in them); otherwise
//!    move vertically;
//! 4. keep the agent inside the map.
//!
//! Randomness comes only from the `Rng` passed to `reset` and `step`.
//!
//! `available` and the gravity condition are answered from a memo keyed by the agent's
//! position and the slots those expressions read (`memo.rs`): the same answers, computed once
//! per place the agent comes back to.

pub mod env;
mod memo;

pub use env::{Env, PrimSet, PrimitiveInfo};

use crate::rng::{self, Rng};
use crate::world::ir::{loc, slot, BinOp, ExprId, Fn1, Fn2, World, E, S};

/// The full simulator state: the agent's position in pixels and every slot of the world.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// The agent's horizontal centre.
    pub x: i32,
    /// The agent's top edge.
    pub y: i32,
    /// Agent variables, then each object's location, cell, solidity and state variables.
    pub slots: Vec<f64>,
}

/// A `.tw` world, ready to run.
#[derive(Debug, Clone)]
pub struct Simulator {
    world: World,
    prims: Vec<PrimitiveInfo>,
    vars: Vec<String>,
    /// Objects that can be interacted with (have a radius and an interact handler).
    interactive: Vec<u32>,
    tile_solid: Vec<bool>,
    tile_empty: Vec<bool>,
    /// Observe entries that can be read back into the state (for `goal_of_observation`).
    inverse: Vec<Option<(Target, Affine)>>,
    /// Pixel → column and pixel → row, to avoid dividing by the cell size.
    col_of: Vec<u16>,
    row_of: Vec<u16>,
    width_px: i32,
    height_px: i32,
    /// Per object: its radius when it is a constant (squared), else NaN.
    radius2: Vec<f64>,
    /// Per expression: its memo slot when it is shared, deterministic and not trivial.
    memo_of: Vec<u8>,
    /// This simulator's number (its clones share it: they run the same world), naming its
    /// memo of availability and gravity (`memo.rs`).
    id: u64,
    /// The slots availability and gravity read, besides the agent's position, as runs.
    reads: Vec<(u32, u32)>,
}

static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

const NO_MEMO: u8 = u8::MAX;

/// The sub-expressions of `e`.
fn children(e: &E) -> Vec<ExprId> {
    match e {
        E::Not(a) | E::Neg(a) | E::F1(_, a) | E::BinC(_, a, _) => vec![*a],
        E::Bin(_, a, b) | E::F2(_, a, b) => vec![*a, *b],
        E::If(c, a, b) => vec![*c, *a, *b],
        _ => vec![],
    }
}

/// Rewrites nodes with constant operands into their constant forms (fewer nodes to visit).
fn peephole(exprs: &mut [E]) {
    for i in 0..exprs.len() {
        let konst = |id: ExprId| match exprs[id as usize] {
            E::Const(c) => Some(c),
            _ => None,
        };
        let new = match &exprs[i] {
            E::F2(Fn2::Uniform, a, b) => match (konst(*a), konst(*b)) {
                (Some(a), Some(b)) => Some(E::UniformC(a, b)),
                _ => None,
            },
            E::Bin(op, a, b) if !matches!(op, BinOp::And | BinOp::Or) => {
                konst(*b).map(|c| E::BinC(*op, *a, c))
            }
            _ => None,
        };
        if let Some(n) = new {
            exprs[i] = n;
        }
    }
}

/// Shared, deterministic, non-trivial expressions get a memo slot (at most `MEMO`).
fn memo_slots(w: &World) -> Vec<u8> {
    let n = w.exprs.len();
    let mut refs = vec![0u32; n];
    for e in &w.exprs {
        for c in children(e) {
            refs[c as usize] += 1;
        }
    }
    for p in &w.primitives {
        refs[p.available as usize] += 1;
    }
    // random: draws from the RNG, directly or below
    let mut random = vec![false; n];
    for i in 0..n {
        let e = &w.exprs[i];
        random[i] = matches!(
            e,
            E::F1(Fn1::Chance, _) | E::F2(Fn2::Uniform | Fn2::Normal, _, _)
        ) || children(e).iter().any(|&c| random[c as usize]);
    }
    let mut out = vec![NO_MEMO; n];
    let mut next = 0u8;
    for i in 0..n {
        let trivial = matches!(
            w.exprs[i],
            E::Const(_) | E::AgentX | E::AgentY | E::Var(_) | E::Has(_) | E::OnMap(_) | E::Gone(_)
        );
        if refs[i] >= 2 && !random[i] && !trivial && (next as usize) < MEMO {
            out[i] = next;
            next += 1;
        }
    }
    out
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Target {
    AgentX,
    AgentY,
    Slot(u32),
    ObjCol(u32),
    ObjRow(u32),
}

/// value = (observed − add) × mul
#[derive(Debug, Clone, Copy, PartialEq)]
struct Affine {
    add: f64,
    mul: f64,
}

struct Run<'r> {
    rng: Option<&'r mut Rng>,
    dx: i32,
    dy: i32,
    propagate: bool,
    /// Values of shared sub-expressions already computed in this state (see `memo_of`).
    memo: Option<&'r mut Memo>,
    /// Whether a statement set a slot (the state memo then compares the slots again).
    wrote: bool,
}

/// At most `MEMO` shared sub-expressions (the `let`s used in several places) are remembered
/// while one state's availability is computed.
struct Memo {
    done: u64,
    vals: [f64; MEMO],
}

const MEMO: usize = 24;

impl Simulator {
    /// A simulator of `world`, ready to [`Env::reset`].
    pub fn new(world: World) -> Simulator {
        let prims = world
            .primitives
            .iter()
            .map(|p| PrimitiveInfo {
                name: p.name.clone(),
                reverse: p.reverse,
                once: p.once,
            })
            .collect();
        let vars = world.observe.iter().map(|(n, _)| n.clone()).collect();
        let interactive = world
            .objects
            .iter()
            .enumerate()
            .filter(|(_, o)| o.radius.is_some() && !o.interact.is_empty())
            .map(|(i, _)| i as u32)
            .collect();
        let tile_solid = world.tiles.iter().map(|t| t.solid).collect();
        let tile_empty = world.tiles.iter().map(|t| t.empty).collect();
        let inverse = world
            .observe
            .iter()
            .map(|(_, e)| invert(&world, *e, Affine { add: 0.0, mul: 1.0 }))
            .collect();
        let width_px = world.cols * world.cell;
        let height_px = world.rows * world.cell;
        let col_of = (0..width_px).map(|x| (x / world.cell) as u16).collect();
        let row_of = (0..height_px).map(|y| (y / world.cell) as u16).collect();
        let radius2 = world
            .objects
            .iter()
            .map(|o| {
                o.radius
                    .and_then(|r| crate::world::check::fold(&world.exprs, r))
                    .map_or(f64::NAN, |r| r * r)
            })
            .collect();
        let mut world = world;
        peephole(&mut world.exprs);
        let memo_of = memo_slots(&world);
        let mut roots: Vec<ExprId> = world.primitives.iter().map(|p| p.available).collect();
        roots.extend(world.gravity.map(|(_, c)| c));
        let reads = memo::runs_of(&memo::reads_of(&world, &roots));
        Simulator {
            memo_of,
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            reads,
            world,
            prims,
            vars,
            interactive,
            tile_solid,
            tile_empty,
            inverse,
            col_of,
            row_of,
            width_px,
            height_px,
            radius2,
        }
    }

    /// The world it simulates.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Index of the primitive named `name`, if the world declares it.
    pub fn primitive_index(&self, name: &str) -> Option<usize> {
        self.prims.iter().position(|p| p.name == name)
    }

    /// The slot of `object.state` or `agent.var`, by its display name.
    pub fn slot_index(&self, name: &str) -> Option<usize> {
        self.world.slot_names.iter().position(|n| n == name)
    }

    /// The agent's cell (column, row): `(x div cell, (y + h/2) div cell)`.
    pub fn agent_cell(&self, s: &State) -> (i32, i32) {
        let c = self.world.cell;
        (
            s.x.div_euclid(c),
            (s.y + self.world.agent_h / 2).div_euclid(c),
        )
    }

    /// Whether the agent's centre lies in a solid tile, a solid object or off the map (a
    /// start inside a wall: no primitive moves it out).
    pub fn agent_in_solid(&self, s: &State) -> bool {
        self.solid_at(s, s.x, s.y + self.world.agent_h / 2)
    }

    /// Where object `o` is: 0 on the map, 1 in the bag, 2 used up.
    pub fn object_location(&self, s: &State, o: usize) -> f64 {
        s.slots[(self.world.objects[o].base + slot::LOC) as usize]
    }

    /// An object's cell (column, row): its home, its bag cell, or (−1, −1) once used up.
    pub fn object_cell(&self, s: &State, o: usize) -> (i32, i32) {
        let b = self.world.objects[o].base;
        (
            s.slots[(b + slot::COL) as usize] as i32,
            s.slots[(b + slot::ROW) as usize] as i32,
        )
    }

    /// The value of `object.state`, if it exists.
    pub fn state_var(&self, s: &State, object: &str, var: &str) -> Option<f64> {
        self.slot_index(&format!("{object}.{var}"))
            .map(|i| s.slots[i])
    }

    // ---- geometry -----------------------------------------------------------------------

    #[inline]
    fn cell_of(&self, px: i32, py: i32) -> Option<usize> {
        if px < 0 || py < 0 || px >= self.width_px || py >= self.height_px {
            return None;
        }
        Some(
            self.row_of[py as usize] as usize * self.world.cols as usize
                + self.col_of[px as usize] as usize,
        )
    }

    #[inline]
    fn object_solid(&self, s: &State, c: usize) -> bool {
        let o = self.world.cell_obj[c];
        o != u32::MAX
            && s.slots[(self.world.objects[o as usize].base + slot::SOLID) as usize] != 0.0
    }

    #[inline]
    fn solid_at(&self, s: &State, px: i32, py: i32) -> bool {
        match self.cell_of(px, py) {
            None => true,
            Some(c) => self.tile_solid[self.world.grid[c] as usize] || self.object_solid(s, c),
        }
    }

    #[inline]
    fn empty_at(&self, s: &State, px: i32, py: i32) -> bool {
        match self.cell_of(px, py) {
            None => false,
            Some(c) => self.tile_empty[self.world.grid[c] as usize] && !self.object_solid(s, c),
        }
    }

    #[inline]
    fn tile_is(&self, s: &State, px: i32, py: i32, tile: u8) -> bool {
        match self.cell_of(px, py) {
            None => false,
            Some(c) => self.world.grid[c] == tile && !self.object_solid(s, c),
        }
    }

    /// Rows of cells covering the pixels `py0..=py1` (clipped to the map).
    #[inline]
    fn cell_rows(&self, py0: i32, py1: i32) -> std::ops::RangeInclusive<i32> {
        let p0 = py0.max(0);
        let p1 = py1.min(self.height_px - 1);
        if p1 < 0 || p0 > p1 {
            #[allow(clippy::reversed_empty_ranges)]
            return 1..=0;
        }
        self.row_of[p0 as usize] as i32..=self.row_of[p1 as usize] as i32
    }

    #[inline(never)]
    fn any_at(&self, s: &State, dx: i32, y0: i32, y1: i32, tile: u8) -> bool {
        let px = s.x + dx;
        let c = self.world.cell;
        self.cell_rows(s.y + y0, s.y + y1)
            .any(|r| self.tile_is(s, px, r * c, tile))
    }

    #[inline(never)]
    fn all_empty(&self, s: &State, dx: i32, y0: i32, y1: i32) -> bool {
        let px = s.x + dx;
        let (py0, py1) = (s.y + y0, s.y + y1);
        if py0 < 0 || py1 >= self.height_px {
            return false;
        }
        let c = self.world.cell;
        self.cell_rows(py0, py1)
            .all(|r| self.empty_at(s, px, r * c))
    }

    #[inline(never)]
    fn interactable(&self, s: &State) -> bool {
        self.interactive.iter().any(|&o| {
            self.in_reach(s, o)
                && self.world.objects[o as usize]
                    .interact
                    .iter()
                    .any(|(g, _)| g.is_none_or(|g| self.eval(s, g, &mut Run::pure()) != 0.0))
        })
    }

    fn in_reach(&self, s: &State, o: u32) -> bool {
        let w = &self.world;
        let ob = &w.objects[o as usize];
        let b = ob.base as usize;
        if s.slots[b + slot::LOC as usize] != loc::MAP {
            return false;
        }
        let c = w.cell as f64;
        let cx = (s.slots[b + slot::COL as usize] + 0.5) * c;
        let cy = (s.slots[b + slot::ROW as usize] + 0.5) * c;
        let ax = s.x as f64;
        let ay = s.y as f64 + w.agent_h as f64 / 2.0;
        let r2 = match (self.radius2[o as usize], ob.radius) {
            (r2, _) if !r2.is_nan() => r2,
            (_, Some(r)) => {
                let r = self.eval(s, r, &mut Run::pure());
                r * r
            }
            (_, None) => return false,
        };
        (ax - cx) * (ax - cx) + (ay - cy) * (ay - cy) < r2
    }

    /// The value of expression `id` in state `s`, for a condition without chance (a
    /// `draw … when`): no random draw is made.
    pub fn eval_pure(&self, s: &State, id: crate::world::ir::ExprId) -> f64 {
        self.eval(s, id, &mut Run::pure())
    }

    /// The objects whose variables the state variable `v` of `observe` reads.
    pub fn observed_objects(&self, v: usize) -> Vec<usize> {
        let w = &self.world;
        let Some(&(_, e)) = w.observe.get(v) else {
            return vec![];
        };
        let mut out: Vec<usize> = memo::reads_of(w, &[e])
            .into_iter()
            .filter_map(|sl| w.slot_obj.get(sl as usize).copied())
            .filter(|&o| o != u32::MAX)
            .map(|o| o as usize)
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    fn update_solid(&self, s: &mut State, o: usize) {
        let ob = &self.world.objects[o];
        let b = ob.base as usize;
        let v = match ob.solid {
            Some(e) => {
                s.slots[b + slot::LOC as usize] == loc::MAP
                    && self.eval(s, e, &mut Run::pure()) != 0.0
            }
            None => false,
        };
        s.slots[b + slot::SOLID as usize] = if v { 1.0 } else { 0.0 };
    }

    // ---- evaluation ---------------------------------------------------------------------

    #[inline(always)]
    #[expect(
        clippy::expect_used,
        reason = "a memo slot is read only when the run has a memo"
    )]
    fn eval(&self, s: &State, id: ExprId, run: &mut Run) -> f64 {
        if run.memo.is_some() {
            let m = self.memo_of[id as usize];
            if m != NO_MEMO {
                if let Some(memo) = run.memo.as_deref() {
                    if memo.done & (1 << m) != 0 {
                        return memo.vals[m as usize];
                    }
                }
                let v = self.eval_node(s, id, run);
                let memo = run.memo.as_deref_mut().expect("the run has a memo");
                memo.done |= 1 << m;
                memo.vals[m as usize] = v;
                return v;
            }
        }
        self.eval_node(s, id, run)
    }

    fn eval_node(&self, s: &State, id: ExprId, run: &mut Run) -> f64 {
        let b = |x: bool| if x { 1.0 } else { 0.0 };
        let w = &self.world;
        match &w.exprs[id as usize] {
            E::Const(c) => *c,
            E::AgentX => s.x as f64,
            E::AgentY => s.y as f64,
            E::AgentRow => ((s.y + w.agent_h / 2).div_euclid(w.cell)) as f64,
            E::AgentCol => (s.x.div_euclid(w.cell)) as f64,
            E::Var(i) => s.slots[*i as usize],
            E::ObjX(o) => {
                s.slots[(w.objects[*o as usize].base + slot::COL) as usize] * w.cell as f64
            }
            E::ObjY(o) => {
                s.slots[(w.objects[*o as usize].base + slot::ROW) as usize] * w.cell as f64
            }
            E::Has(o) => b(s.slots[(w.objects[*o as usize].base + slot::LOC) as usize] == loc::BAG),
            E::OnMap(o) => {
                b(s.slots[(w.objects[*o as usize].base + slot::LOC) as usize] == loc::MAP)
            }
            E::Gone(o) => {
                b(s.slots[(w.objects[*o as usize].base + slot::LOC) as usize] == loc::GONE)
            }
            E::Not(a) => b(self.eval(s, *a, run) == 0.0),
            E::Neg(a) => -self.eval(s, *a, run),
            E::Bin(op, x, y) => match op {
                BinOp::And => b(self.eval(s, *x, run) != 0.0 && self.eval(s, *y, run) != 0.0),
                BinOp::Or => b(self.eval(s, *x, run) != 0.0 || self.eval(s, *y, run) != 0.0),
                // and/or above short-circuit; the rest evaluate both sides
                _ => op.apply(self.eval(s, *x, run), self.eval(s, *y, run)),
            },
            E::If(c, x, y) => {
                if self.eval(s, *c, run) != 0.0 {
                    self.eval(s, *x, run)
                } else {
                    self.eval(s, *y, run)
                }
            }
            E::F1(f, a) => {
                let a = self.eval(s, *a, run);
                match f {
                    Fn1::Round => round(a),
                    Fn1::Floor => a.floor(),
                    Fn1::Abs => a.abs(),
                    Fn1::Chance => draw_chance(run, a),
                }
            }
            E::F2(f, x, y) => {
                let (x, y) = (self.eval(s, *x, run), self.eval(s, *y, run));
                match f {
                    Fn2::Min => x.min(y),
                    Fn2::Max => x.max(y),
                    Fn2::Uniform => draw_uniform(run, x, y),
                    Fn2::Normal => draw_normal(run, x, y),
                }
            }
            E::At { dx, dy, tile } => b(self.tile_is(s, s.x + dx, s.y + dy, *tile)),
            E::AnyAt { dx, y0, y1, tile } => b(self.any_at(s, *dx, *y0, *y1, *tile)),
            E::Solid { dx, dy } => b(self.solid_at(s, s.x + dx, s.y + dy)),
            E::Empty { dx, dy } => b(self.empty_at(s, s.x + dx, s.y + dy)),
            E::AllEmpty { dx, y0, y1 } => b(self.all_empty(s, *dx, *y0, *y1)),
            E::UniformC(lo, hi) => draw_uniform(run, *lo, *hi),
            E::BinC(op, x, y) => {
                let (x, y) = (self.eval(s, *x, run), *y);
                op.apply(x, y)
            }
            E::Interactable => b(self.interactable(s)),
        }
    }

    fn exec(&self, s: &mut State, stmts: &[S], run: &mut Run) {
        for st in stmts {
            match st {
                S::Set { slot, value } => {
                    run.wrote = true;
                    let v = self.eval(s, *value, run);
                    if run.propagate {
                        let mut visited = vec![*slot];
                        self.set(s, *slot, v, run, &mut visited);
                    } else {
                        s.slots[*slot as usize] = v;
                    }
                }
                S::SetAgentX(e) => s.x = self.eval(s, *e, run).round() as i32,
                S::SetAgentY(e) => s.y = self.eval(s, *e, run).round() as i32,
                S::Move(dx, dy) => {
                    run.dx = run.dx.saturating_add(round(self.eval(s, *dx, run)) as i32);
                    run.dy = run.dy.saturating_add(round(self.eval(s, *dy, run)) as i32);
                }
                S::Interact => {
                    for &o in &self.interactive {
                        if !self.in_reach(s, o) {
                            continue;
                        }
                        for (g, body) in &self.world.objects[o as usize].interact {
                            let go = g.is_none_or(|g| self.eval(s, g, run) != 0.0);
                            if go {
                                self.exec(s, body, run);
                            }
                        }
                    }
                }
                S::Take(o) => {
                    run.wrote = true;
                    let w = &self.world;
                    let n = w
                        .objects
                        .iter()
                        .filter(|ob| s.slots[(ob.base + slot::LOC) as usize] == loc::BAG)
                        .count() as i32;
                    self.relocate(s, *o as usize, loc::BAG, w.cols - 1 - n, w.rows - 1);
                }
                S::Consume(o) => {
                    run.wrote = true;
                    self.relocate(s, *o as usize, loc::GONE, -1, -1);
                }
                S::If(c, t, e) => {
                    if self.eval(s, *c, run) != 0.0 {
                        self.exec(s, t, run);
                    } else {
                        self.exec(s, e, run);
                    }
                }
            }
        }
    }

    fn relocate(&self, s: &mut State, o: usize, l: f64, col: i32, row: i32) {
        let b = self.world.objects[o].base as usize;
        s.slots[b + slot::LOC as usize] = l;
        s.slots[b + slot::COL as usize] = col as f64;
        s.slots[b + slot::ROW as usize] = row as f64;
        self.update_solid(s, o);
    }

    /// Sets a slot; on a change, updates the owner's solidity, runs change handlers, then the
    /// couplings of the value it took (each slot at most once per cascade): a two-way
    /// coupling acts on both changes, a one-way one only when the slot becomes its trigger.
    fn set(&self, s: &mut State, sl: u32, v: f64, run: &mut Run, visited: &mut Vec<u32>) {
        if s.slots[sl as usize] == v {
            return;
        }
        s.slots[sl as usize] = v;
        let o = self.world.slot_obj[sl as usize];
        if o != u32::MAX {
            self.update_solid(s, o as usize);
        }
        for h in &self.world.on_change[sl as usize] {
            self.exec(s, h, run);
        }
        // a two-way coupling is in both lists, a one-way one only in the list of its trigger
        for &(t, tv) in &self.world.couplings[sl as usize][usize::from(v != 0.0)] {
            if visited.contains(&t) {
                continue;
            }
            visited.push(t);
            self.set(s, t, tv, run, visited);
        }
    }

    /// Whether primitive `p` is available in `s`.
    pub fn is_available(&self, s: &State, p: usize) -> bool {
        self.eval(s, self.world.primitives[p].available, &mut Run::pure()) != 0.0
    }

    /// Whether gravity holds in `s`; `check` says whether the memo must compare the read
    /// slots, and is `Trust` after (the caller resets it when it writes a slot).
    fn gravity_holds(&self, s: &State, check: &mut memo::Check) -> bool {
        match self.world.gravity {
            Some((_, c)) => {
                let v = memo::gravity(self.id, s, &self.reads, *check, |s| {
                    self.eval(s, c, &mut Run::pure()) != 0.0
                });
                *check = memo::Check::Trust;
                v
            }
            None => false,
        }
    }

    /// One step (see the module docs). Returns how the memo may treat the state after: it
    /// may trust the last comparison of the read slots when this step made one and wrote no
    /// slot since.
    #[expect(
        clippy::expect_used,
        reason = "a falling agent is one in a world with gravity"
    )]
    fn step_memo(&self, s: &mut State, p: usize, rng: &mut Rng) -> memo::Check {
        let w = &self.world;
        let mut run = Run {
            rng: Some(rng),
            dx: 0,
            dy: 0,
            propagate: true,
            memo: None,
            wrote: false,
        };
        let mut check = memo::Check::Compare;
        // gravity is decided by the state the step starts from
        let falling = self.gravity_holds(s, &mut check);
        self.exec(s, &w.primitives[p].effect, &mut run);
        if !w.every.is_empty() {
            self.exec(s, &w.every, &mut run);
        }
        if run.wrote {
            check = memo::Check::Compare;
        }
        let (dx, mut dy) = (run.dx, run.dy);
        if falling {
            let (amount, _) = w.gravity.expect("a world with gravity");
            dy = self.eval(s, amount, &mut run).round() as i32;
        }
        // nothing moves further than across the map in one step
        let dx = dx.clamp(-self.width_px, self.width_px);
        let dy = dy.clamp(-self.height_px, self.height_px);
        s.x = (s.x + dx).clamp(0, w.cols * w.cell - 1);
        if dy > 0 && w.gravity.is_some() && self.gravity_holds(s, &mut check) {
            for _ in 0..dy {
                s.y += 1;
                if !self.gravity_holds(s, &mut check) {
                    break;
                }
            }
        } else {
            s.y += dy;
        }
        s.y = s.y.clamp(0, (w.rows * w.cell - w.agent_h).max(0));
        check
    }

    /// `available`, evaluated (no memo).
    fn available_now(&self, s: &State) -> PrimSet {
        let mut memo = Memo {
            done: 0,
            vals: [0.0; MEMO],
        };
        let mut run = Run {
            rng: None,
            dx: 0,
            dy: 0,
            propagate: true,
            memo: Some(&mut memo),
            wrote: false,
        };
        let mut m = 0;
        for (i, p) in self.world.primitives.iter().enumerate() {
            if self.eval(s, p.available, &mut run) != 0.0 {
                m |= 1 << i;
            }
        }
        m
    }

    /// A state with the agent moved to (x, y): for tests and tools.
    pub fn with_agent(&self, s: &State, x: i32, y: i32) -> State {
        let mut t = s.clone();
        t.x = x;
        t.y = y;
        t
    }
}

impl Run<'_> {
    fn pure() -> Run<'static> {
        Run {
            rng: None,
            dx: 0,
            dy: 0,
            propagate: true,
            memo: None,
            wrote: false,
        }
    }
}

impl Simulator {
    /// Whether some entry of the `observe` block gives back the slot's value (an affine
    /// function of it alone).
    pub fn slot_observed(&self, slot: u32) -> bool {
        self.inverse
            .iter()
            .flatten()
            .any(|(t, _)| matches!(t, Target::Slot(x) if *x == slot))
    }
}

impl Env for Simulator {
    type State = State;

    fn primitives(&self) -> &[PrimitiveInfo] {
        &self.prims
    }

    fn variables(&self) -> &[String] {
        &self.vars
    }

    fn reset(&self, rng: &mut Rng) -> State {
        let w = &self.world;
        let mut s = State {
            x: 0,
            y: 0,
            slots: vec![0.0; w.number_of_slots()],
        };
        for (i, o) in w.objects.iter().enumerate() {
            let _ = i;
            let b = o.base as usize;
            s.slots[b + slot::LOC as usize] = loc::MAP;
            s.slots[b + slot::COL as usize] = o.home.0 as f64;
            s.slots[b + slot::ROW as usize] = o.home.1 as f64;
        }
        let mut run = Run {
            rng: Some(rng),
            dx: 0,
            dy: 0,
            propagate: false,
            memo: None,
            wrote: false,
        };
        self.exec(&mut s, &w.init, &mut run);
        self.exec(&mut s, &w.start, &mut run);
        for o in 0..w.objects.len() {
            self.update_solid(&mut s, o);
        }
        s.x = s.x.clamp(0, w.cols * w.cell - 1);
        s.y = s.y.clamp(0, (w.rows * w.cell - w.agent_h).max(0));
        s
    }

    fn available(&self, s: &State) -> PrimSet {
        memo::available(self.id, s, &self.reads, memo::Check::Compare, |s| {
            self.available_now(s)
        })
    }

    fn step(&self, s: &mut State, p: usize, rng: &mut Rng) {
        self.step_memo(s, p, rng);
    }

    fn step_and_available(&self, s: &mut State, p: usize, rng: &mut Rng) -> PrimSet {
        let check = self.step_memo(s, p, rng);
        memo::available(self.id, s, &self.reads, check, |s| self.available_now(s))
    }

    fn observe(&self, s: &State, out: &mut Vec<f64>) {
        out.clear();
        for (_, e) in &self.world.observe {
            out.push(self.eval(s, *e, &mut Run::pure()));
        }
    }

    fn goal(&self, s: &State) -> bool {
        self.eval(s, self.world.goal, &mut Run::pure()) != 0.0
    }

    fn full_state_names(&self) -> Vec<String> {
        let mut names = vec!["agent.x".to_string(), "agent.y".to_string()];
        names.extend(self.world.slot_names.iter().cloned());
        names
    }

    fn full_state(&self, s: &State, out: &mut Vec<f64>) {
        out.clear();
        out.push(f64::from(s.x));
        out.push(f64::from(s.y));
        out.extend_from_slice(&s.slots);
    }

    fn goal_unobserved(&self) -> Vec<String> {
        let w = &self.world;
        let seen = |t: &dyn Fn(&Target) -> bool| self.inverse.iter().flatten().any(|(x, _)| t(x));
        let agent = |name: &str, t: fn(&Target) -> bool| (!seen(&t)).then(|| format!("`{name}`"));
        let mut out: Vec<String> = Vec::new();
        let mut stack = vec![w.goal];
        while let Some(id) = stack.pop() {
            let e = &w.exprs[id as usize];
            stack.extend(children(e));
            let ax = || agent("agent.x", |t| matches!(t, Target::AgentX));
            let ay = || agent("agent.y", |t| matches!(t, Target::AgentY));
            let missing: Vec<String> = match e {
                E::AgentX | E::AgentCol => ax().into_iter().collect(),
                E::AgentY | E::AgentRow => ay().into_iter().collect(),
                E::At { .. }
                | E::AnyAt { .. }
                | E::Solid { .. }
                | E::Empty { .. }
                | E::AllEmpty { .. }
                | E::Interactable => ax().into_iter().chain(ay()).collect(),
                E::Var(sl) => (!seen(&|t| matches!(t, Target::Slot(x) if x == sl)))
                    .then(|| format!("`{}`", w.slot_names[*sl as usize]))
                    .into_iter()
                    .collect(),
                E::ObjX(o) => (!seen(&|t| matches!(t, Target::ObjCol(x) if x == o)))
                    .then(|| format!("`{}.x`", w.objects[*o as usize].name))
                    .into_iter()
                    .collect(),
                E::ObjY(o) => (!seen(&|t| matches!(t, Target::ObjRow(x) if x == o)))
                    .then(|| format!("`{}.y`", w.objects[*o as usize].name))
                    .into_iter()
                    .collect(),
                E::Has(o) | E::OnMap(o) | E::Gone(o) => {
                    let placed =
                        seen(&|t| matches!(t, Target::ObjCol(x) | Target::ObjRow(x) if x == o));
                    (!placed)
                        .then(|| format!("where `{}` is", w.objects[*o as usize].name))
                        .into_iter()
                        .collect()
                }
                _ => Vec::new(),
            };
            for m in missing {
                if !out.contains(&m) {
                    out.push(m);
                }
            }
        }
        out.sort();
        out
    }

    fn goal_of_observation(&self, obs: &[f64]) -> Option<bool> {
        let w = &self.world;
        let mut p = Partial {
            x: None,
            y: None,
            slots: vec![None; w.number_of_slots()],
        };
        let mut cols: Vec<Option<f64>> = vec![None; w.objects.len()];
        let mut rows: Vec<Option<f64>> = vec![None; w.objects.len()];
        for (i, inv) in self.inverse.iter().enumerate() {
            let (Some((t, a)), Some(&v)) = (inv, obs.get(i)) else {
                continue;
            };
            let val = (v - a.add) * a.mul;
            match t {
                Target::AgentX => p.x = Some(val.round()),
                Target::AgentY => p.y = Some(val.round()),
                Target::Slot(sl) => p.slots[*sl as usize] = Some(val),
                Target::ObjCol(o) => cols[*o as usize] = Some(val.round()),
                Target::ObjRow(o) => rows[*o as usize] = Some(val.round()),
            }
        }
        for (o, ob) in w.objects.iter().enumerate() {
            let b = ob.base as usize;
            p.slots[b + slot::COL as usize] = cols[o];
            p.slots[b + slot::ROW as usize] = rows[o];
            p.slots[b + slot::LOC as usize] = location_of(w, ob.home, cols[o], rows[o]);
        }
        self.eval_partial(&p, w.goal).map(|v| v != 0.0)
    }
}

/// Where an object is (map, bag, out of play) from its observed column and row, either of which
/// may be unknown: `None` when the known ones fit more than one place. Objects move only from
/// their home cell to the bag, cell (cols − 1 − items in the bag, rows − 1), so some column in
/// cols − objects ..= cols − 1 of the bottom row, and from there out of play, cell (−1, −1).
/// One coordinate decides it where the places differ in it: the row, when the home is not on
/// the bottom row; the column, when it is not one a bag could put the object at. A position
/// that fits no place is undecided too.
fn location_of(w: &World, home: (i32, i32), col: Option<f64>, row: Option<f64>) -> Option<f64> {
    let fits =
        |c: i32, r: i32| col.is_none_or(|x| x == c as f64) && row.is_none_or(|y| y == r as f64);
    let n = w.objects.len() as i32;
    let in_bag = (w.cols - n).max(0)..w.cols;
    let places = [
        (loc::MAP, fits(home.0, home.1)),
        (
            loc::BAG,
            row.is_none_or(|y| y == (w.rows - 1) as f64)
                && col.is_none_or(|x| in_bag.clone().any(|c| x == c as f64)),
        ),
        (loc::GONE, fits(-1, -1)),
    ];
    if col.is_none() && row.is_none() {
        return None;
    }
    // A position no place fits (a column of the bag on the object's home row: a vector put
    // together from symbols of separate factors, which no state of the world is) decides
    // nothing; counted as the bag, it made such vectors goal states, and a goal of holding one
    // of two treasures was reduced to the agent's row alone (tests/fixtures/worlds/either.tw,
    // seed 6: a plan of no options, 0 of 50).
    let mut fitting = places.iter().filter(|(_, f)| *f);
    match (fitting.next(), fitting.next()) {
        (Some(&(l, _)), None) => Some(l),
        _ => None,
    }
}

#[inline(never)]
fn draw_chance(run: &mut Run, p: f64) -> f64 {
    let c = match run.rng.as_deref_mut() {
        Some(r) => rng::chance(r, p),
        None => p >= 1.0,
    };
    if c {
        1.0
    } else {
        0.0
    }
}

#[inline(never)]
fn draw_normal(run: &mut Run, mean: f64, sd: f64) -> f64 {
    match run.rng.as_deref_mut() {
        Some(r) => rng::normal(r, mean, sd),
        None => mean,
    }
}

#[inline(never)]
fn draw_uniform(run: &mut Run, lo: f64, hi: f64) -> f64 {
    match run.rng.as_deref_mut() {
        Some(r) => rng::uniform(r, lo, hi),
        None => (lo + hi) / 2.0,
    }
}

/// Rounds half away from zero, like `f64::round`, without a library call.
#[inline]
fn round(x: f64) -> f64 {
    // From 2^52 up every f64 is an integer (it was 4e15, which left the halves between it and
    // 2^52 unrounded: round(4503599627370495.5) gave itself where `f64::round`, the checker's
    // folding, gives 4503599627370496; the evaluators' agreement test found it).
    if x.is_nan() || x.abs() >= 4_503_599_627_370_496.0 {
        return x;
    }
    let t = x as i64 as f64;
    let d = x - t;
    let r = if d >= 0.5 {
        t + 1.0
    } else if d <= -0.5 {
        t - 1.0
    } else {
        t
    };
    // The sign of x, as `f64::round` keeps it: -0.3 rounds to -0, not 0 (1 / round(-0.3)
    // is -inf in the checker's folding).
    r.copysign(x)
}

struct Partial {
    x: Option<f64>,
    y: Option<f64>,
    slots: Vec<Option<f64>>,
}

impl Simulator {
    fn eval_partial(&self, p: &Partial, id: ExprId) -> Option<f64> {
        let w = &self.world;
        let b = |x: bool| if x { 1.0 } else { 0.0 };
        let obj_slot = |o: &u32, k: u32| p.slots[(w.objects[*o as usize].base + k) as usize];
        Some(match &w.exprs[id as usize] {
            E::Const(c) => *c,
            E::AgentX => p.x?,
            E::AgentY => p.y?,
            E::AgentRow => ((p.y? as i32 + w.agent_h / 2).div_euclid(w.cell)) as f64,
            E::AgentCol => ((p.x? as i32).div_euclid(w.cell)) as f64,
            E::Var(i) => p.slots[*i as usize]?,
            E::ObjX(o) => obj_slot(o, slot::COL)? * w.cell as f64,
            E::ObjY(o) => obj_slot(o, slot::ROW)? * w.cell as f64,
            E::Has(o) => b(obj_slot(o, slot::LOC)? == loc::BAG),
            E::OnMap(o) => b(obj_slot(o, slot::LOC)? == loc::MAP),
            E::Gone(o) => b(obj_slot(o, slot::LOC)? == loc::GONE),
            E::Not(a) => b(self.eval_partial(p, *a)? == 0.0),
            E::Neg(a) => -self.eval_partial(p, *a)?,
            E::Bin(BinOp::And, x, y) => {
                let (x, y) = (self.eval_partial(p, *x), self.eval_partial(p, *y));
                match (x, y) {
                    (Some(0.0), _) | (_, Some(0.0)) => 0.0,
                    (Some(_), Some(_)) => 1.0,
                    _ => return None,
                }
            }
            E::Bin(BinOp::Or, x, y) => {
                let (x, y) = (self.eval_partial(p, *x), self.eval_partial(p, *y));
                match (x, y) {
                    (Some(a), _) if a != 0.0 => 1.0,
                    (_, Some(a)) if a != 0.0 => 1.0,
                    (Some(_), Some(_)) => 0.0,
                    _ => return None,
                }
            }
            // and/or are handled above, three-valued
            E::Bin(op, x, y) => op.apply(self.eval_partial(p, *x)?, self.eval_partial(p, *y)?),
            E::If(c, x, y) => {
                if self.eval_partial(p, *c)? != 0.0 {
                    self.eval_partial(p, *x)?
                } else {
                    self.eval_partial(p, *y)?
                }
            }
            E::BinC(op, x, c) => op.apply(self.eval_partial(p, *x)?, *c),
            E::F1(Fn1::Round, a) => self.eval_partial(p, *a)?.round(),
            E::F1(Fn1::Floor, a) => self.eval_partial(p, *a)?.floor(),
            E::F1(Fn1::Abs, a) => self.eval_partial(p, *a)?.abs(),
            E::F2(Fn2::Min, x, y) => self.eval_partial(p, *x)?.min(self.eval_partial(p, *y)?),
            E::F2(Fn2::Max, x, y) => self.eval_partial(p, *x)?.max(self.eval_partial(p, *y)?),
            _ => return None,
        })
    }
}

/// Which state an observe expression reads, when it is an affine function of one thing.
fn invert(w: &World, id: ExprId, a: Affine) -> Option<(Target, Affine)> {
    let konst = |id: &ExprId| match &w.exprs[*id as usize] {
        E::Const(c) => Some(*c),
        _ => None,
    };
    match &w.exprs[id as usize] {
        E::AgentX => Some((Target::AgentX, a)),
        E::AgentY => Some((Target::AgentY, a)),
        E::Var(s) => Some((Target::Slot(*s), a)),
        E::ObjX(o) => Some((
            Target::ObjCol(*o),
            Affine {
                add: a.add,
                mul: a.mul / w.cell as f64,
            },
        )),
        E::ObjY(o) => Some((
            Target::ObjRow(*o),
            Affine {
                add: a.add,
                mul: a.mul / w.cell as f64,
            },
        )),
        // obs = f(v) / c  →  v = obs · c
        E::Bin(BinOp::Div, x, c) => {
            let c = konst(c)?;
            (c != 0.0).then_some(())?;
            invert(
                w,
                *x,
                Affine {
                    add: a.add,
                    mul: a.mul * c,
                },
            )
        }
        E::Bin(BinOp::Mul, x, c) | E::Bin(BinOp::Mul, c, x) if konst(c).is_some() => {
            let c = konst(c)?;
            (c != 0.0).then_some(())?;
            invert(
                w,
                *x,
                Affine {
                    add: a.add,
                    mul: a.mul / c,
                },
            )
        }
        E::Bin(BinOp::Add, x, c) if konst(c).is_some() && a.mul == 1.0 => invert(
            w,
            *x,
            Affine {
                add: a.add + konst(c)?,
                mul: 1.0,
            },
        ),
        E::Bin(BinOp::Sub, x, c) if konst(c).is_some() && a.mul == 1.0 => invert(
            w,
            *x,
            Affine {
                add: a.add - konst(c)?,
                mul: 1.0,
            },
        ),
        _ => None,
    }
}

#[cfg(test)]
mod tests;
