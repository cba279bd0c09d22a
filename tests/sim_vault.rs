//! `examples/vault.tw`: a scripted walk through all five floors (sure flips), and
//! consistency of availability under random play.

use tsc::rng::{self, Rng};
use tsc::sim::{Env, Simulator, State};

fn vault(sure: bool) -> Simulator {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/vault.tw");
    let mut text = std::fs::read_to_string(path).unwrap();
    if sure {
        text.push_str("\nset lever.flip = 1\n");
    }
    match tsc::world::load_str("vault.tw", &text) {
        Ok((w, _)) => Simulator::new(w),
        Err((map, d)) => panic!("{}", tsc::diag::render_plain(&map, &d)),
    }
}

struct Walker<'a> {
    sim: &'a Simulator,
    s: State,
    rng: Rng,
}

impl Walker<'_> {
    fn avail(&self, p: &str) -> bool {
        self.sim
            .is_available(&self.s, self.sim.primitive_index(p).unwrap())
    }
    fn step(&mut self, p: &str) {
        assert!(
            self.avail(p),
            "`{p}` not available at {:?}",
            self.sim.agent_cell(&self.s)
        );
        let i = self.sim.primitive_index(p).unwrap();
        self.sim.step(&mut self.s, i, &mut self.rng);
    }
    fn until(&mut self, p: &str, stop: impl Fn(&Self) -> bool) {
        for _ in 0..800 {
            if stop(self) {
                return;
            }
            self.step(p);
        }
        panic!("`{p}` never stopped, at {:?}", self.sim.agent_cell(&self.s));
    }
    fn col(&self) -> i32 {
        self.sim.agent_cell(&self.s).0
    }
    fn row(&self) -> i32 {
        self.sim.agent_cell(&self.s).1
    }
    /// Walks to column `c` on the current floor.
    fn walk_to(&mut self, c: i32) {
        let p = if c < self.col() {
            "go_left"
        } else {
            "go_right"
        };
        self.until(p, |w| w.col() == c);
    }
    fn climb(&mut self, p: &str) {
        let r = self.row();
        self.until(p, |w| !w.avail(p));
        assert_ne!(self.row(), r, "{p} went nowhere");
    }
    fn var(&self, n: &str) -> f64 {
        self.s.slots[self.sim.slot_index(n).unwrap()]
    }
}

#[test]
fn a_walk_through_all_five_floors_reaches_the_treasure_and_home() {
    let sim = vault(true);
    let mut rng = rng::seeded(8);
    let s = sim.reset(&mut rng);
    let mut w = Walker { sim: &sim, s, rng };
    w.climb("go_down");
    assert_eq!(w.row(), 1);
    w.until("go_left", |w| w.avail("interact")); // north
    w.step("interact");
    assert_eq!(
        (w.var("gate_a.closed"), w.var("gate_c.closed")),
        (0.0, 0.0),
        "floors 1 and 7"
    );
    w.until("go_right", |w| w.col() == 14 && w.avail("interact")); // brass, through gate_a
    w.step("interact");
    w.walk_to(12);
    w.climb("go_down");
    assert_eq!(w.row(), 3);
    w.until("go_right", |w| w.avail("interact")); // middle
    w.step("interact");
    assert_eq!(
        (w.var("gate_b.closed"), w.var("south.up")),
        (0.0, 1.0),
        "floor 5 and the linked lever"
    );
    w.walk_to(9);
    w.climb("go_down");
    assert_eq!(w.row(), 5);
    w.until("go_right", |w| w.col() == 14 && w.avail("interact")); // brass bolt
    w.step("interact");
    assert_eq!(w.var("gate_d.closed"), 0.0, "floor 7");
    w.until("go_left", |w| w.col() <= 1 && w.avail("interact")); // iron, through gate_b
    w.step("interact");
    w.walk_to(3);
    w.climb("go_down");
    assert_eq!(w.row(), 7);
    w.until("go_left", |w| w.col() <= 1 && w.avail("interact")); // iron bolt, through gate_d
    w.step("interact");
    assert_eq!(w.var("vault_door.closed"), 0.0, "floor 9");
    w.walk_to(6); // through gate_c
    w.climb("go_down");
    assert_eq!(w.row(), 9);
    w.until("go_right", |w| w.col() == 14 && w.avail("interact")); // the treasure
    w.step("interact");
    let t = sim.world().object_index("treasure").unwrap();
    assert_eq!(sim.object_location(&w.s, t), 1.0);
    // back: 9 → 7 (col 6) → 5 (col 3) → 3 (col 9) → 1 (col 12) → home (col 6)
    w.walk_to(6);
    w.climb("go_up");
    w.walk_to(3);
    w.climb("go_up");
    w.walk_to(9);
    w.climb("go_up");
    w.walk_to(12);
    w.climb("go_up");
    assert_eq!(w.row(), 1);
    w.walk_to(6);
    assert!(!sim.goal(&w.s));
    w.climb("go_up");
    assert!(sim.goal(&w.s));
}

#[test]
fn random_play_in_the_vault_always_has_a_primitive() {
    let sim = vault(false);
    let mut rng = rng::seeded(21);
    for _ in 0..100 {
        let mut s = sim.reset(&mut rng);
        for _ in 0..300 {
            let av = sim.available(&s);
            assert_ne!(av, 0, "{s:?}");
            let mut m = av;
            for _ in 0..rng::below(&mut rng, av.count_ones() as u64) {
                m &= m - 1;
            }
            let p = m.trailing_zeros() as usize;
            for _ in 0..1 + rng::below(&mut rng, 100) {
                sim.step(&mut s, p, &mut rng);
                assert_ne!(sim.available(&s), 0, "{s:?}");
                if !sim.is_available(&s, p) {
                    break;
                }
            }
        }
    }
}
