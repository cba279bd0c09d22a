//! A memo of the two questions the simulator is asked after nearly every step: which
//! primitives are available, and whether gravity holds.
//!
//! Takes: a state. Gives: the same answers as evaluating the expressions, faster when the agent
//! comes back to places it has been (it walks the same floors and ladders over and over).
//!
//! Both answers are pure functions of the agent's position (x, y) and of the slots the
//! expressions read (`reads_of`: doors' solidity, objects' places, the guards' variables, never
//! a lever's angle unless an expression reads it). The memo keys an answer by (x, y, g), where
//! g numbers the values those slots hold: a state whose read slots hold values seen before
//! (bit for bit) gets the same g back. Nothing random is memoised: availability and gravity are
//! evaluated without a random stream (draws give their deterministic values), and no answer
//! depends on anything outside (x, y, read slots), so a hit is exactly the evaluated answer.
//!
//! The table is direct-mapped (a colliding key overwrites) and lives per thread, for the
//! simulators that thread used last, so a [`super::Simulator`] stays `Sync` and the memo needs
//! no lock. When the read slots change on most calls (a world whose availability reads a
//! variable that moves every step) the memo switches itself off for a while: its bookkeeping
//! would cost more than it saves.

use super::State;
use crate::world::ir::{slot, ExprId, World, E};
use std::cell::RefCell;

/// Slots that `roots` read, directly or through the engine's questions, sorted.
pub(super) fn reads_of(w: &World, roots: &[ExprId]) -> Vec<u32> {
    let mut seen = vec![false; w.exprs.len()];
    let mut slots = vec![false; w.number_of_slots()];
    let mut stack: Vec<ExprId> = roots.to_vec();
    // the tile questions read the solidity of every object that can cover a cell
    let solid_slots = |slots: &mut Vec<bool>| {
        for &o in &w.cell_obj {
            if o != u32::MAX {
                slots[(w.objects[o as usize].base + slot::SOLID) as usize] = true;
            }
        }
    };
    while let Some(id) = stack.pop() {
        if std::mem::replace(&mut seen[id as usize], true) {
            continue;
        }
        let obj = |o: u32, k: u32| (w.objects[o as usize].base + k) as usize;
        match &w.exprs[id as usize] {
            E::Const(_) | E::AgentX | E::AgentY | E::AgentRow | E::AgentCol | E::UniformC(_, _) => {
            }
            E::Var(i) => slots[*i as usize] = true,
            E::ObjX(o) => slots[obj(*o, slot::COL)] = true,
            E::ObjY(o) => slots[obj(*o, slot::ROW)] = true,
            E::Has(o) | E::OnMap(o) | E::Gone(o) => slots[obj(*o, slot::LOC)] = true,
            E::Not(a) | E::Neg(a) | E::F1(_, a) | E::BinC(_, a, _) => stack.push(*a),
            E::Bin(_, a, b) | E::F2(_, a, b) => stack.extend([*a, *b]),
            E::If(c, a, b) => stack.extend([*c, *a, *b]),
            E::At { .. }
            | E::AnyAt { .. }
            | E::Solid { .. }
            | E::Empty { .. }
            | E::AllEmpty { .. } => solid_slots(&mut slots),
            E::Interactable => {
                // `in_reach` and the interact guards of every object that has a radius
                for (o, ob) in w.objects.iter().enumerate() {
                    if ob.radius.is_none() || ob.interact.is_empty() {
                        continue;
                    }
                    for k in [slot::LOC, slot::COL, slot::ROW] {
                        slots[obj(o as u32, k)] = true;
                    }
                    stack.extend(ob.radius);
                    stack.extend(ob.interact.iter().filter_map(|(g, _)| *g));
                }
            }
        }
    }
    (0..slots.len() as u32)
        .filter(|&i| slots[i as usize])
        .collect()
}

/// Runs of consecutive slot numbers: (first, length). Gaps of one slot are bridged (the
/// bridged slot is compared too, which can only cost a spurious new generation).
pub(super) fn runs_of(reads: &[u32]) -> Vec<(u32, u32)> {
    let mut runs: Vec<(u32, u32)> = Vec::new();
    for &r in reads {
        match runs.last_mut() {
            Some((a, n)) if r <= *a + *n + 1 => *n = r - *a + 1,
            _ => runs.push((r, 1)),
        }
    }
    runs
}

/// Whether a lookup compares the read slots of the state with the current generation's, or
/// trusts that they still hold them: only right when the caller compared them on this same
/// state (a previous lookup in the same step) and wrote no slot since.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Check {
    Compare,
    Trust,
}

/// One remembered place: `tag` packs its key (x, y, generation) and what is known there
/// (`AVAILABLE`, `GRAVITY`: which answers; `FALLS`: the gravity answer).
#[derive(Clone, Copy, Default)]
struct Entry {
    tag: u64,
    available: u64,
}

/// Coordinates and generations the tag can hold: x and y in ±2¹⁹ px, 2²¹ − 1 generations.
const COORD_BITS: u32 = 20;
const GEN_BITS: u32 = 21;
const KEY_MASK: u64 = (1 << (2 * COORD_BITS + GEN_BITS)) - 1;
const AVAILABLE: u64 = 1 << 61;
const GRAVITY: u64 = 1 << 62;
const FALLS: u64 = 1 << 63;
const COORD_MIN: i32 = -(1 << (COORD_BITS - 1));
const COORD_MAX: i32 = (1 << (COORD_BITS - 1)) - 1;

/// Table sizes (entries): it starts small and grows while places keep being new.
const FIRST_BITS: u32 = 10;
const MAX_BITS: u32 = 16;
/// Snapshots of the read slots remembered for reuse.
const KNOWN: usize = 32;
/// Calls per window of the on/off decision; a window where more than one call in
/// `SWITCH_SHARE` changed the read slots turns the memo off for `OFF_WINDOWS` windows.
const WINDOW: u32 = 4096;
const SWITCH_SHARE: u32 = 8;
const OFF_WINDOWS: u32 = 16;
/// Simulators remembered per thread.
const PER_THREAD: usize = 4;

struct Memo {
    sim: u64,
    bits: u32,
    table: Vec<Entry>,
    inserts: usize,
    /// The read slots' values (bits) of the current generation, run after run.
    now: Vec<u64>,
    generation: u32,
    next_generation: u32,
    known: Vec<(Vec<u64>, u32)>,
    calls: u32,
    switches: u32,
    /// Calls left while switched off.
    off: u32,
}

impl Memo {
    fn new(sim: u64, runs: &[(u32, u32)]) -> Self {
        Memo {
            sim,
            bits: FIRST_BITS,
            table: vec![Entry::default(); 1 << FIRST_BITS],
            inserts: 0,
            now: vec![0; runs.iter().map(|r| r.1 as usize).sum()],
            generation: 0,
            next_generation: 1,
            known: Vec::new(),
            calls: 0,
            switches: 0,
            off: 0,
        }
    }

    /// Whether the read slots of `s` hold the current generation's values.
    #[inline]
    fn same(&self, s: &State, runs: &[(u32, u32)]) -> bool {
        let mut k = 0;
        for &(a, n) in runs {
            let (a, n) = (a as usize, n as usize);
            let (Some(cur), Some(was)) = (s.slots.get(a..a + n), self.now.get(k..k + n)) else {
                return false;
            };
            if !cur.iter().zip(was).all(|(c, w)| c.to_bits() == *w) {
                return false;
            }
            k += n;
        }
        true
    }

    /// Brings the generation in line with `s`; false while the memo is switched off.
    fn sync(&mut self, s: &State, runs: &[(u32, u32)], check: Check) -> bool {
        if self.off > 0 {
            self.off -= 1;
            return false;
        }
        self.calls += 1;
        if self.generation == 0 || (check == Check::Compare && !self.same(s, runs)) {
            self.switches += 1;
            let mut k = 0;
            for &(a, n) in runs {
                for i in a as usize..(a + n) as usize {
                    self.now[k] = s.slots.get(i).map_or(u64::MAX, |v| v.to_bits());
                    k += 1;
                }
            }
            self.generation = match self.known.iter().find(|(v, _)| *v == self.now) {
                Some(&(_, g)) => g,
                None => self.fresh_generation(),
            };
        }
        if self.calls == WINDOW {
            let thrashing = self.switches > WINDOW / SWITCH_SHARE;
            self.calls = 0;
            self.switches = 0;
            if thrashing {
                self.off = WINDOW * OFF_WINDOWS;
                self.generation = 0;
                return false;
            }
        }
        true
    }

    fn fresh_generation(&mut self) -> u32 {
        if self.next_generation == 1 << GEN_BITS {
            // numbers run out: forget everything and count again
            self.table.fill(Entry::default());
            self.known.clear();
            self.next_generation = 1;
        }
        let g = self.next_generation;
        self.next_generation += 1;
        if self.known.len() == KNOWN {
            self.known.remove(0);
        }
        self.known.push((self.now.clone(), g));
        g
    }

    /// The entry for `s` (the generation is in sync), emptied when it held another place;
    /// `None` for a place too far out to pack.
    #[inline]
    fn entry(&mut self, s: &State) -> Option<&mut Entry> {
        if !(COORD_MIN..=COORD_MAX).contains(&s.x) || !(COORD_MIN..=COORD_MAX).contains(&s.y) {
            return None;
        }
        let field = |v: i32| (v - COORD_MIN) as u64;
        let key =
            field(s.x) | field(s.y) << COORD_BITS | u64::from(self.generation) << (2 * COORD_BITS);
        let mut i = self.index(s);
        if self.table[i].tag & KEY_MASK != key {
            self.inserts += 1;
            if self.inserts > 2 * self.table.len() && self.bits < MAX_BITS {
                self.bits = (self.bits + 2).min(MAX_BITS);
                self.table = vec![Entry::default(); 1 << self.bits];
                self.inserts = 0;
                i = self.index(s);
            }
            self.table[i] = Entry {
                tag: key,
                available: 0,
            };
        }
        Some(&mut self.table[i])
    }

    /// Where (x, y) goes: a row's start hashed from (y, generation), then x along it, so
    /// that a walk along a floor stays in a few cache lines.
    #[inline]
    fn index(&self, s: &State) -> usize {
        let row = (s.y as u32 as u64) << 32 | u64::from(self.generation);
        let start = row.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40;
        (start.wrapping_add(s.x as u32 as u64) & ((1 << self.bits) - 1)) as usize
    }
}

thread_local! {
    static MEMOS: RefCell<Vec<Memo>> = const { RefCell::new(Vec::new()) };
}

/// Runs `f` on this thread's memo of simulator `sim`, or returns `None` when there is none to
/// use (switched off, or the memo is in use further up this thread's stack).
fn with_memo<T>(
    sim: u64,
    s: &State,
    runs: &[(u32, u32)],
    check: Check,
    f: impl FnOnce(&mut Entry) -> T,
) -> Option<T> {
    MEMOS
        .try_with(|m| {
            let mut memos = m.try_borrow_mut().ok()?;
            let k = match memos.iter().position(|m| m.sim == sim) {
                Some(k) => k,
                None => {
                    if memos.len() == PER_THREAD {
                        memos.remove(0);
                    }
                    memos.push(Memo::new(sim, runs));
                    memos.len() - 1
                }
            };
            let memo = &mut memos[k];
            if !memo.sync(s, runs, check) {
                return None;
            }
            memo.entry(s).map(f)
        })
        .ok()
        .flatten()
}

/// `available(s)`, from the memo when known there, else `compute(s)` (then remembered).
pub(super) fn available(
    sim: u64,
    s: &State,
    runs: &[(u32, u32)],
    check: Check,
    compute: impl Fn(&State) -> u64,
) -> u64 {
    with_memo(sim, s, runs, check, |e| {
        if e.tag & AVAILABLE == 0 {
            e.available = compute(s);
            e.tag |= AVAILABLE;
        }
        e.available
    })
    .unwrap_or_else(|| compute(s))
}

/// Whether gravity holds in `s`, from the memo when known there, else `compute(s)`.
pub(super) fn gravity(
    sim: u64,
    s: &State,
    runs: &[(u32, u32)],
    check: Check,
    compute: impl Fn(&State) -> bool,
) -> bool {
    with_memo(sim, s, runs, check, |e| {
        if e.tag & GRAVITY == 0 {
            e.tag |= GRAVITY | if compute(s) { FALLS } else { 0 };
        }
        e.tag & FALLS != 0
    })
    .unwrap_or_else(|| compute(s))
}
