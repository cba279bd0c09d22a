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

/// Whether this thread's memo of simulator `sim` is switched off (`None`: it has none).
#[cfg(test)]
fn switched_off(sim: u64) -> Option<bool> {
    MEMOS.with(|m| m.borrow().iter().find(|m| m.sim == sim).map(|m| m.off > 0))
}

#[cfg(test)]
mod tests {
    use super::super::{Env, Run, Simulator, State};
    use crate::rng::{self, seeded, Rng};
    use crate::world::ir::slot;

    fn load(path: &str) -> Simulator {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
        match crate::world::load_path(&p) {
            Ok((w, _)) => Simulator::new(w),
            Err((m, d)) => panic!("{}", crate::diag::render_plain(&m, &d)),
        }
    }

    fn gravity_now(sim: &Simulator, s: &State) -> bool {
        sim.world
            .gravity
            .is_some_and(|(_, c)| sim.eval(s, c, &mut Run::pure()) != 0.0)
    }

    fn gravity_memo(sim: &Simulator, s: &State) -> bool {
        sim.gravity_holds(s, &mut super::Check::Compare)
    }

    /// A primitive drawn uniformly from the non-empty set `av`.
    fn pick(av: u64, rng: &mut Rng) -> usize {
        let mut m = av;
        for _ in 0..rng::below(rng, u64::from(av.count_ones())) {
            m &= m - 1;
        }
        m.trailing_zeros() as usize
    }

    /// A random walk that checks every memo answer against evaluation, and now and then
    /// edits the state behind the memo's back: a slot set to another value, or the agent
    /// moved anywhere on the map.
    fn walk_and_check(sim: &Simulator, seed: u64, steps: usize, edits: bool) {
        let mut rng = seeded(seed);
        let mut edit = seeded(seed + 1000);
        let mut s = sim.reset(&mut rng);
        let n_slots = s.slots.len() as u64;
        let (w, h) = (sim.world.width(), sim.world.height());
        for i in 0..steps {
            if i % 3000 == 0 {
                s = sim.reset(&mut rng);
            }
            if edits && rng::chance(&mut edit, 0.02) {
                // next to an object: ask, change one of its slots, ask again at the same place
                let objects = &sim.world.objects;
                let o = &objects[rng::below(&mut edit, objects.len() as u64) as usize];
                let c = sim.world.cell;
                let x = o.home.0 * c + rng::below(&mut edit, 4 * c as u64) as i32 - 2 * c;
                let y = o.home.1 * c + rng::below(&mut edit, 3 * c as u64) as i32 - c;
                s = sim.with_agent(&s, x.clamp(0, w - 1), y.clamp(0, h - 1));
                assert_eq!(sim.available(&s), sim.available_now(&s), "step {i}: {s:?}");
                assert_eq!(gravity_memo(sim, &s), gravity_now(sim, &s), "step {i}");
                let n = slot::FIRST_STATE as u64 + o.states.len() as u64;
                let k = o.base as usize + rng::below(&mut edit, n) as usize;
                s.slots[k] = [0.0, 1.0, 2.0, s.slots[k] + 1.0][rng::below(&mut edit, 4) as usize];
            } else if edits && n_slots > 0 && rng::chance(&mut edit, 0.005) {
                let k = rng::below(&mut edit, n_slots) as usize;
                s.slots[k] = [0.0, 1.0, s.slots[k] - 1.0][rng::below(&mut edit, 3) as usize];
            }
            let av = sim.available(&s);
            assert_eq!(av, sim.available_now(&s), "available, step {i}: {s:?}");
            assert_eq!(
                gravity_memo(sim, &s),
                gravity_now(sim, &s),
                "gravity, step {i}"
            );
            if av == 0 {
                s = sim.reset(&mut rng);
                continue;
            }
            let p = pick(av, &mut rng);
            // step_and_available: the step's state and draws, and the evaluated answer
            let (mut t, mut r): (State, Rng) = (s.clone(), rng.clone());
            sim.step(&mut t, p, &mut r);
            let got = sim.step_and_available(&mut s, p, &mut rng);
            assert_eq!(s, t, "step {i}");
            assert_eq!(
                rng::unit(&mut r),
                rng::unit(&mut rng.clone()),
                "draws, step {i}"
            );
            assert_eq!(got, sim.available_now(&s), "step_and_available, step {i}");
        }
    }

    const WORLDS: [&str; 4] = [
        "examples/treasure.tw",
        "examples/treasure-stock.tw",
        "examples/vault.tw",
        "tests/fixtures/worlds/treasure-sure-flip.tw",
    ];

    #[test]
    fn the_memo_answers_as_evaluation_does() {
        for path in WORLDS {
            let sim = load(path);
            walk_and_check(&sim, 3, 30_000, false);
            assert_eq!(super::switched_off(sim.id), Some(false), "{path}");
        }
    }

    #[test]
    fn the_memo_notices_states_edited_behind_its_back() {
        for path in WORLDS {
            walk_and_check(&load(path), 5, 30_000, true);
        }
    }

    #[test]
    fn simulators_taking_turns_on_one_thread_get_their_own_answers() {
        // more simulators than a thread remembers, a clone among them, each walked in turn
        let a = load("examples/treasure.tw");
        let sims = [
            a.clone(),
            load("examples/treasure-stock.tw"),
            a,
            load("examples/vault.tw"),
            load(WORLDS[3]),
            load("examples/treasure.tw"),
        ];
        let mut rngs: Vec<Rng> = (0..sims.len() as u64).map(seeded).collect();
        let mut states: Vec<State> = sims
            .iter()
            .zip(&mut rngs)
            .map(|(m, r)| m.reset(r))
            .collect();
        for i in 0..20_000 {
            let k = if i % 500 < 250 {
                i % sims.len()
            } else {
                (i / 7) % sims.len()
            };
            let (sim, s, r) = (&sims[k], &mut states[k], &mut rngs[k]);
            let av = sim.available(s);
            assert_eq!(av, sim.available_now(s), "simulator {k}, call {i}");
            assert_eq!(gravity_memo(sim, s), gravity_now(sim, s));
            if av == 0 {
                *s = sim.reset(r);
            } else {
                let p = pick(av, r);
                sim.step(s, p, r);
            }
        }
    }

    #[test]
    fn the_memo_reads_doors_and_places_but_not_a_levers_angle() {
        let sim = load("examples/treasure.tw");
        let reads = super::reads_of(&sim.world, &{
            let mut r: Vec<_> = sim.world.primitives.iter().map(|p| p.available).collect();
            r.extend(sim.world.gravity.map(|(_, c)| c));
            r
        });
        let slot = |n: &str| sim.slot_index(n).unwrap() as u32;
        for n in [
            "door0.solid",
            "door2.solid",
            "key.loc",
            "gold.col",
            "bolt.locked",
        ] {
            assert!(reads.contains(&slot(n)), "{n}: {reads:?}");
        }
        for n in ["handle0.angle", "handle1.angle", "door0.closed"] {
            assert!(!reads.contains(&slot(n)), "{n}: {reads:?}");
        }
    }

    #[test]
    fn runs_bridge_gaps_of_one_slot() {
        assert_eq!(super::runs_of(&[]), vec![]);
        assert_eq!(super::runs_of(&[3]), vec![(3, 1)]);
        assert_eq!(super::runs_of(&[1, 2, 3, 5, 8, 9]), vec![(1, 5), (8, 2)]);
    }

    #[test]
    fn the_memo_switches_off_when_the_read_slots_change_every_step() {
        // availability reads a counter that every step changes
        let src = "use platform\nuse objects\nmap {\n    cell 48\n    legend { '/' = wall ' ' = open }\n    rows {\n        \"//////\"\n        \"/    /\"\n        \"//////\"\n    }\n}\nagent { var t: num = 0 }\nevery step { agent.t = agent.t + 1 }\nprimitive wait {\n    available agent.t < 1000000000\n    effect { move(0, 0) }\n}\nstart { agent.x = 120 agent.y = 48 }\ngoal agent.row == 0\nobserve { x = agent.x / width t = agent.t }\n";
        let sim = match crate::world::load_str("t.tw", src) {
            Ok((w, _)) => Simulator::new(w),
            Err((m, d)) => panic!("{}", crate::diag::render_plain(&m, &d)),
        };
        walk_and_check(&sim, 1, 20_000, false);
        assert_eq!(super::switched_off(sim.id), Some(true));
    }
}
