//! A scripted walk in `examples/treasure.tw`, primitive by primitive (no options): down from
//! home, pull handle0, through door0, down to floor 4, pull handle1, to the key, down to the
//! bolt, unlock it, to the treasure, and back home. Flips are made sure (`set lever.flip = 1`).

use tsc::rng;
use tsc::sim::{Env, Simulator, State};

fn sim() -> Simulator {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/treasure.tw");
    let text = std::fs::read_to_string(path).unwrap() + "\nset lever.flip = 1\n";
    let (w, _) = tsc::world::load_str("treasure.tw", &text).unwrap_or_else(|(m, d)| {
        panic!("{}", tsc::diag::render_plain(&m, &d));
    });
    Simulator::new(w)
}

struct Walker<'a> {
    sim: &'a Simulator,
    s: State,
    rng: tsc::rng::Rng,
    log: Vec<String>,
}

impl Walker<'_> {
    fn avail(&self, p: &str) -> bool {
        self.sim
            .is_available(&self.s, self.sim.primitive_index(p).unwrap())
    }
    fn step(&mut self, p: &str) {
        assert!(
            self.avail(p),
            "`{p}` not available at {:?} after {:?}",
            (self.s.x, self.s.y),
            self.log.last()
        );
        let i = self.sim.primitive_index(p).unwrap();
        self.sim.step(&mut self.s, i, &mut self.rng);
        self.log
            .push(format!("{p} -> ({}, {})", self.s.x, self.s.y));
    }
    /// Repeats `p` until `stop` holds (at most 500 steps).
    fn until(&mut self, p: &str, stop: impl Fn(&Self) -> bool) {
        for _ in 0..500 {
            if stop(self) {
                return;
            }
            self.step(p);
        }
        panic!(
            "`{p}` ran 500 steps without stopping at {:?}",
            (self.s.x, self.s.y)
        );
    }
    fn while_avail(&mut self, p: &str) {
        self.until(p, |w| !w.avail(p));
    }
    fn cell(&self) -> (i32, i32) {
        self.sim.agent_cell(&self.s)
    }
}

#[test]
fn scripted_walk_reaches_key_bolt_and_treasure_and_returns_home() {
    let sim = sim();
    let mut rng = rng::seeded(3);
    let s = sim.reset(&mut rng);
    let mut w = Walker {
        sim: &sim,
        s,
        rng,
        log: vec![],
    };
    let key = sim.world().object_index("key").unwrap();
    let gold = sim.world().object_index("gold").unwrap();
    assert_eq!(w.cell(), (4, 0));
    w.while_avail("go_down"); // to floor 1
    assert_eq!(w.cell().1, 1);
    w.until("go_left", |w| w.avail("interact")); // to handle0
    w.step("interact");
    assert_eq!(sim.state_var(&w.s, "door0", "closed"), Some(0.0));
    assert_eq!(sim.state_var(&w.s, "door1", "closed"), Some(1.0));
    w.until("go_right", |w| w.avail("go_down") && w.cell().0 == 10); // over the ladder at x = 10
    w.while_avail("go_down"); // to floor 4
    assert_eq!(w.cell(), (10, 4));
    w.until("go_right", |w| w.avail("interact")); // to handle1
    w.step("interact");
    assert_eq!(sim.state_var(&w.s, "door1", "closed"), Some(0.0));
    w.until("go_left", |w| w.cell().0 <= 2 && w.avail("interact")); // to the key
    w.step("interact");
    assert_eq!(sim.object_location(&w.s, key), 1.0, "key in the bag");
    w.until("go_right", |w| w.avail("go_down")); // ladder at x = 5
    w.while_avail("go_down"); // to floor 6
    assert_eq!(w.cell(), (5, 6));
    w.until("go_left", |w| w.avail("go_down")); // ladder at x = 3
    w.while_avail("go_down"); // to floor 11, past floor 8
    assert_eq!(w.cell(), (3, 11));
    w.until("go_left", |w| w.avail("interact")); // to the bolt
    w.step("interact");
    assert_eq!(sim.state_var(&w.s, "bolt", "locked"), Some(0.0));
    assert_eq!(sim.state_var(&w.s, "door2", "closed"), Some(0.0));
    assert_eq!(sim.object_location(&w.s, key), 2.0, "key used up");
    w.until("go_right", |w| w.cell().0 == 7 && w.avail("go_up"));
    w.while_avail("go_up"); // to floor 8
    assert_eq!(w.cell(), (7, 8));
    w.until("go_right", |w| w.avail("interact")); // through door2 to the gold
    w.step("interact");
    assert_eq!(sim.object_location(&w.s, gold), 1.0, "gold in the bag");
    assert_eq!(sim.object_cell(&w.s, gold), (13, 12), "first bag cell");
    w.until("go_left", |w| w.avail("go_down"));
    w.while_avail("go_down"); // floor 11
    w.until("go_left", |w| w.cell().0 == 3 && w.avail("go_up"));
    w.while_avail("go_up"); // floor 6, past floor 8
    assert_eq!(w.cell().1, 6);
    w.until("go_right", |w| w.cell().0 == 5 && w.avail("go_up"));
    w.while_avail("go_up"); // floor 4
    assert_eq!(w.cell().1, 4);
    w.until("go_right", |w| w.avail("interact")); // handle1 again: door0 opens
    w.step("interact");
    w.until("go_left", |w| w.avail("go_up")); // ladder at x = 10
    w.while_avail("go_up"); // floor 1
    w.until("go_left", |w| w.avail("go_up")); // through door0 to the home ladder
    assert!(!sim.goal(&w.s));
    w.while_avail("go_up");
    assert_eq!(w.cell(), (4, 0));
    assert!(sim.goal(&w.s), "gold in the bag and home");
}
