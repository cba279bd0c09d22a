//! Bounds of the observed state vector, from the world alone: an interval analysis of the
//! `observe` block over every value a slot can take.
//!
//! A slot's interval starts at 0 (a state's slots are zero before `init` runs) and grows by
//! the interval of every value any statement can assign to it (`init`, `start`, `every step`,
//! change handlers, primitives' effects, interact handlers, couplings), until nothing grows.
//! A slot still growing after [`WIDEN_AFTER`] rounds (a counter, `n = n + 1`) is widened to
//! the infinite side it grows towards. The agent's position is bounded by the map, an
//! object's cell by the map or its bag and gone encodings, every test (`has`, `==`, `at`, …)
//! by 0 and 1. The bounds are sound: every observation the simulator can produce lies within
//! them (`tests::random_runs_stay_within_the_bounds` checks it on every example world), not
//! necessarily tight (an `if` gives the union of its branches).

use super::ir::{slot, BinOp, Fn1, Fn2, World, E, S};

/// Rounds of growth after which a slot still growing is widened to infinity.
pub const WIDEN_AFTER: usize = 16;

/// A closed interval; `lo > hi` is empty.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Iv {
    lo: f64,
    hi: f64,
}

impl Iv {
    const BOOL: Iv = Iv { lo: 0.0, hi: 1.0 };
    const ALL: Iv = Iv {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    fn at(x: f64) -> Iv {
        Iv { lo: x, hi: x }
    }

    fn new(lo: f64, hi: f64) -> Iv {
        if lo.is_nan() || hi.is_nan() {
            Iv::ALL
        } else {
            Iv { lo, hi }
        }
    }

    fn join(self, o: Iv) -> Iv {
        Iv::new(self.lo.min(o.lo), self.hi.max(o.hi))
    }

    /// The hull of `f` at the four corners (for monotone-by-part operations: +, −, ×).
    fn corners(self, o: Iv, f: impl Fn(f64, f64) -> f64) -> Iv {
        let c = [
            f(self.lo, o.lo),
            f(self.lo, o.hi),
            f(self.hi, o.lo),
            f(self.hi, o.hi),
        ];
        if c.iter().any(|x| x.is_nan()) {
            return Iv::ALL;
        }
        Iv::new(
            c.iter().copied().fold(f64::INFINITY, f64::min),
            c.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    }
}

struct Analysis<'w> {
    w: &'w World,
    slots: Vec<Iv>,
}

impl Analysis<'_> {
    fn expr(&self, id: u32) -> Iv {
        let w = self.w;
        let (width, height) = (f64::from(w.width()), f64::from(w.height()));
        let (cols, rows, cell) = (f64::from(w.cols), f64::from(w.rows), f64::from(w.cell));
        match &w.exprs[id as usize] {
            E::Const(c) => Iv::at(*c),
            E::AgentX => Iv::new(0.0, width),
            E::AgentY => Iv::new(0.0, height),
            // (y + h/2) div cell and x div cell, y and x within the map.
            E::AgentRow => Iv::new(0.0, ((height + f64::from(w.agent_h) / 2.0) / cell).floor()),
            E::AgentCol => Iv::new(0.0, (width / cell).floor()),
            E::Var(s) => self.slots[*s as usize],
            E::ObjX(_) => Iv::new(-cell, (cols - 1.0) * cell),
            E::ObjY(_) => Iv::new(-cell, (rows - 1.0) * cell),
            E::Has(_)
            | E::OnMap(_)
            | E::Gone(_)
            | E::Not(_)
            | E::At { .. }
            | E::AnyAt { .. }
            | E::Solid { .. }
            | E::Empty { .. }
            | E::AllEmpty { .. }
            | E::Interactable => Iv::BOOL,
            E::Neg(a) => {
                let a = self.expr(*a);
                Iv::new(-a.hi, -a.lo)
            }
            E::Bin(op, a, b) => self.bin(*op, self.expr(*a), self.expr(*b)),
            E::BinC(op, a, c) => self.bin(*op, self.expr(*a), Iv::at(*c)),
            E::If(_, a, b) => self.expr(*a).join(self.expr(*b)),
            E::F1(f, a) => {
                let a = self.expr(*a);
                match f {
                    Fn1::Round => Iv::new(a.lo.round(), a.hi.round()),
                    Fn1::Floor => Iv::new(a.lo.floor(), a.hi.floor()),
                    Fn1::Abs if a.lo >= 0.0 => a,
                    Fn1::Abs if a.hi <= 0.0 => Iv::new(-a.hi, -a.lo),
                    Fn1::Abs => Iv::new(0.0, a.hi.max(-a.lo)),
                    Fn1::Chance => Iv::BOOL,
                }
            }
            E::F2(f, a, b) => {
                let (a, b) = (self.expr(*a), self.expr(*b));
                match f {
                    Fn2::Uniform => a.join(b),
                    Fn2::Normal => Iv::ALL,
                    Fn2::Min => Iv::new(a.lo.min(b.lo), a.hi.min(b.hi)),
                    Fn2::Max => Iv::new(a.lo.max(b.lo), a.hi.max(b.hi)),
                }
            }
            E::UniformC(lo, hi) => Iv::new(lo.min(*hi), hi.max(*lo)),
        }
    }

    fn bin(&self, op: BinOp, a: Iv, b: Iv) -> Iv {
        match op {
            BinOp::Add => a.corners(b, |x, y| x + y),
            BinOp::Sub => a.corners(b, |x, y| x - y),
            BinOp::Mul => a.corners(b, |x, y| x * y),
            BinOp::Div if b.lo > 0.0 || b.hi < 0.0 => a.corners(b, |x, y| x / y),
            BinOp::Div => Iv::ALL,
            BinOp::Or
            | BinOp::And
            | BinOp::Eq
            | BinOp::Ne
            | BinOp::Lt
            | BinOp::Le
            | BinOp::Gt
            | BinOp::Ge => Iv::BOOL,
        }
    }

    /// Joins into the slots every value the statements can assign; whether a slot grew.
    fn statements(&mut self, body: &[S]) -> bool {
        let mut grew = false;
        for s in body {
            match s {
                S::Set { slot, value } => {
                    let v = self.expr(*value);
                    let old = self.slots[*slot as usize];
                    let new = old.join(v);
                    if new != old {
                        self.slots[*slot as usize] = new;
                        grew = true;
                    }
                }
                S::If(_, t, e) => {
                    grew |= self.statements(t);
                    grew |= self.statements(e);
                }
                S::SetAgentX(_)
                | S::SetAgentY(_)
                | S::Move(..)
                | S::Interact
                | S::Take(_)
                | S::Consume(_) => {}
            }
        }
        grew
    }

    /// One round over every statement of the world; whether a slot grew.
    fn round(&mut self) -> bool {
        let w = self.w;
        let mut grew = false;
        for body in [&w.init, &w.start, &w.every] {
            grew |= self.statements(body);
        }
        for p in &w.primitives {
            grew |= self.statements(&p.effect);
        }
        for o in &w.objects {
            for (_, body) in &o.interact {
                grew |= self.statements(body);
            }
        }
        for per_slot in &w.on_change {
            for body in per_slot {
                grew |= self.statements(body);
            }
        }
        for per_slot in &w.couplings {
            for side in per_slot {
                for &(target, value) in side {
                    let old = self.slots[target as usize];
                    let new = old.join(Iv::at(value));
                    if new != old {
                        self.slots[target as usize] = new;
                        grew = true;
                    }
                }
            }
        }
        grew
    }
}

/// Per entry of the world's `observe` block, the least and greatest value it can take
/// (possibly infinite), in the block's order.
pub fn observed_bounds(w: &World) -> Vec<(f64, f64)> {
    let mut a = Analysis {
        w,
        slots: vec![Iv::at(0.0); w.number_of_slots()],
    };
    // An object's fixed slots: where it is (map, bag, gone), its cell (on the map, in the
    // bag's row, -1 when gone), whether it is solid.
    let (cols, rows) = (f64::from(w.cols), f64::from(w.rows));
    for o in &w.objects {
        let at = |k: u32| (o.base + k) as usize;
        a.slots[at(slot::LOC)] = Iv::new(0.0, 2.0);
        a.slots[at(slot::COL)] = Iv::new(-1.0, cols - 1.0);
        a.slots[at(slot::ROW)] = Iv::new(-1.0, rows - 1.0);
        a.slots[at(slot::SOLID)] = Iv::BOOL;
    }
    let mut rounds = 0;
    let mut before = a.slots.clone();
    while a.round() {
        rounds += 1;
        if rounds >= WIDEN_AFTER {
            // Widen what still grows, then one more pass settles what depends on it.
            for (s, b) in a.slots.iter_mut().zip(&before) {
                if s.lo < b.lo {
                    s.lo = f64::NEG_INFINITY;
                }
                if s.hi > b.hi {
                    s.hi = f64::INFINITY;
                }
            }
            rounds = 0;
        }
        before.clone_from(&a.slots);
    }
    w.observe
        .iter()
        .map(|&(_, e)| {
            let iv = a.expr(e);
            (iv.lo, iv.hi)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::env::Env;
    use crate::sim::Simulator;

    fn world(src: &str) -> World {
        let mut map = crate::diag::SourceMap::new();
        let id = map.add("t.tw", src);
        match crate::world::load(&mut map, id) {
            Ok(w) => w,
            Err(d) => panic!("{}", crate::diag::render_plain(&map, &d)),
        }
    }

    #[test]
    fn random_runs_stay_within_the_bounds() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut paths: Vec<_> = ["examples", "tests/fixtures/worlds"]
            .iter()
            .flat_map(|d| std::fs::read_dir(root.join(d)).into_iter().flatten())
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "tw"))
            .collect();
        paths.sort();
        let mut checked = 0;
        for p in &paths {
            // Worlds meant not to load are the checker's tests, not these.
            let Ok((w, _)) = crate::world::load_path(p) else {
                continue;
            };
            checked += 1;
            let bounds = observed_bounds(&w);
            let sim = Simulator::new(w);
            let mut rng = crate::rng::seeded(7);
            let mut obs = Vec::new();
            for _ in 0..20 {
                let mut s = sim.reset(&mut rng);
                for _ in 0..400 {
                    sim.observe(&s, &mut obs);
                    for (v, (&x, &(lo, hi))) in obs.iter().zip(&bounds).enumerate() {
                        assert!(
                            lo <= x && x <= hi,
                            "{}: {} = {x} outside [{lo}, {hi}]",
                            p.display(),
                            sim.variables()[v]
                        );
                    }
                    let av = sim.available(&s);
                    if av == 0 {
                        break;
                    }
                    let k = crate::rng::below(&mut rng, u64::from(av.count_ones()));
                    let mut left = av;
                    for _ in 0..k {
                        left &= left - 1;
                    }
                    sim.step(&mut s, left.trailing_zeros() as usize, &mut rng);
                }
            }
        }
        assert!(checked > 20, "{checked} of {} worlds loaded", paths.len());
    }

    const BASE: &str = "use platform\nuse objects\nmap {\n  cell 48\n  legend {\n    '/' = wall\n    ' ' = open\n  }\n  rows {\n    \"/////\"\n    \"/   /\"\n    \"/////\"\n  }\n}\nstart {\n  agent.x = 72\n  agent.y = 48\n}\n";

    #[test]
    fn the_map_bounds_the_agent_and_tests_are_zero_or_one() {
        let w = world(&format!(
            "{BASE}place l: lever at (2, 1)\ngoal !l.up\nobserve {{\n  x = agent.x\n  up = l.up\n  a = l.angle\n  far = agent.x > 100\n}}\n"
        ));
        let b = observed_bounds(&w);
        assert_eq!(b[0], (0.0, f64::from(w.width())));
        assert_eq!(b[1], (0.0, 1.0));
        // The angle is drawn in U(0.85, 1) or U(0, 0.15), and starts at 0.
        assert_eq!(b[2], (0.0, 1.0));
        assert_eq!(b[3], (0.0, 1.0));
    }

    #[test]
    fn a_slot_that_counts_up_is_unbounded_above_only() {
        let w = world(&format!(
            "{BASE}agent {{\n  var steps: num = 0\n}}\nevery step {{\n  agent.steps = agent.steps + 1\n}}\ngoal agent.steps > 3\nobserve {{\n  n = agent.steps\n  half = agent.steps / 2 - 1\n}}\n"
        ));
        let b = observed_bounds(&w);
        assert_eq!(b[0], (0.0, f64::INFINITY));
        assert_eq!(b[1], (-1.0, f64::INFINITY));
    }
}
