//! Unit tests of every physics rule, on small worlds written for each rule.

use super::*;
use crate::rng::seeded;

/// A world from a map (rows), extra items, and the agent's start cell.
fn world(rows: &[&str], extra: &str, start: (i32, i32)) -> Simulator {
    let rows: String = rows.iter().map(|r| format!("        \"{r}\"\n")).collect();
    let src = format!(
        "use platform\nuse objects\nmap {{\n    cell 48\n    legend {{ '/' = wall 'L' = ladder ' ' = open }}\n    rows {{\n{rows}    }}\n}}\n{extra}\nstart {{ agent.x = {} agent.y = {} }}\ngoal agent.row == 0\nobserve {{ x = agent.x / width y = agent.y / height }}\n",
        start.0 * 48 + 24,
        start.1 * 48
    );
    match crate::world::load_str("t.tw", &src) {
        Ok((w, _)) => Simulator::new(w),
        Err((m, d)) => panic!("{}\n{src}", crate::diag::render_plain(&m, &d)),
    }
}

fn prim(sim: &Simulator, n: &str) -> usize {
    sim.primitive_index(n).unwrap()
}

fn avail(sim: &Simulator, s: &State, n: &str) -> bool {
    sim.is_available(s, prim(sim, n))
}

const ROOM: &[&str] = &["//////", "/    /", "/    /", "//////"];

#[test]
fn a_step_is_two_three_or_four_pixels_with_the_stock_odds() {
    let sim = world(ROOM, "", (2, 2));
    let mut rng = seeded(1);
    let s0 = sim.reset(&mut rng);
    let mut counts = [0usize; 5];
    let n = 20_000;
    for _ in 0..n {
        let mut s = s0.clone();
        sim.step(&mut s, prim(&sim, "go_right"), &mut rng);
        counts[(s.x - s0.x) as usize] += 1;
    }
    assert_eq!(counts[0] + counts[1], 0);
    let f = |c: usize| c as f64 / n as f64;
    assert!((f(counts[2]) - 0.25).abs() < 0.02, "{counts:?}");
    assert!((f(counts[3]) - 0.5).abs() < 0.02, "{counts:?}");
    assert!((f(counts[4]) - 0.25).abs() < 0.02, "{counts:?}");
}

#[test]
fn walls_block_walking_16_px_beyond_the_centre() {
    let sim = world(ROOM, "", (1, 2));
    let s = sim.reset(&mut seeded(0));
    // x = 72: the wall at x < 48 is 24 px to the left
    let at = |x| sim.with_agent(&s, x, 96);
    assert!(avail(&sim, &at(64), "go_left"));
    assert!(!avail(&sim, &at(63), "go_left"));
    assert!(avail(&sim, &at(223), "go_right"));
    assert!(!avail(&sim, &at(224), "go_right"));
    // walking to the wall ends with the body inside the room
    let mut s = at(100);
    let mut rng = seeded(2);
    while avail(&sim, &s, "go_left") {
        sim.step(&mut s, prim(&sim, "go_left"), &mut rng);
    }
    assert!((60..64).contains(&s.x), "{}", s.x);
}

#[test]
fn a_closed_door_blocks_and_an_open_one_does_not() {
    let extra = "place d: door at (3, 2) { closed = true }";
    let sim = world(&["//////", "/    /", "/    /", "//////"], extra, (1, 2));
    let s = sim.reset(&mut seeded(0));
    // the door fills x 144..192; the probe is 16 px right of the centre
    assert!(avail(&sim, &sim.with_agent(&s, 127, 96), "go_right"));
    let s = sim.with_agent(&s, 128, 96);
    assert!(!avail(&sim, &s, "go_right"));
    let d = sim.slot_index("d.closed").unwrap();
    let mut open = s.clone();
    open.slots[d] = 0.0;
    sim.update_solid(&mut open, 0);
    assert!(avail(&sim, &open, "go_right"));
}

#[test]
fn gravity_falls_four_px_a_step_and_lands_on_the_floor() {
    // a ledge at row 2 (cols 1-2), a drop to the floor of row 4
    let rows = ["//////", "/    /", "/    /", "///  /", "/    /", "//////"];
    let sim = world(&rows, "", (1, 2));
    let s0 = sim.reset(&mut seeded(0));
    let mut rng = seeded(3);
    // standing on the ledge: no fall
    let mut s = sim.with_agent(&s0, 72, 96);
    sim.step(&mut s, prim(&sim, "go_right"), &mut rng);
    assert_eq!(s.y, 96, "supported by the wall below");
    // in the open over the gap at x = 170: falls 4 px per step, whatever it does
    let mut s = sim.with_agent(&s0, 170, 96);
    let x0 = s.x;
    sim.step(&mut s, prim(&sim, "go_right"), &mut rng);
    assert_eq!(s.y, 100);
    assert!(s.x > x0, "walking continues while falling");
    // back and forth, to stay over the gap
    for i in 0..200 {
        let p = if s.x > 170 { "go_left" } else { "go_right" };
        let y = s.y;
        sim.step(&mut s, prim(&sim, p), &mut rng);
        if s.y < 188 {
            assert_eq!(s.y, y + 4, "step {i}");
        }
    }
    // the fall stops when the probe 2 px below the feet meets the floor (y + 50 = 240), as in
    // the stock game
    assert_eq!(s.y, 190);
}

#[test]
fn a_closed_door_holds_the_agent_up_like_a_floor() {
    let rows = ["//////", "/    /", "/    /", "/    /", "//////"];
    let sim = world(&rows, "place d: door at (2, 2) { closed = true }", (2, 1));
    let s0 = sim.reset(&mut seeded(0));
    let mut rng = seeded(1);
    let mut s = sim.with_agent(&s0, 120, 48);
    sim.step(&mut s, prim(&sim, "go_left"), &mut rng);
    assert_eq!(s.y, 48, "standing on the closed door");
    let d = sim.slot_index("d.closed").unwrap();
    let mut s = sim.with_agent(&s0, 120, 48);
    s.slots[d] = 0.0;
    sim.update_solid(&mut s, 0);
    sim.step(&mut s, prim(&sim, "go_left"), &mut rng);
    assert_eq!(s.y, 52, "the open door lets it fall");
}

// a ladder in column 3 (x 144..192) through rows 2 and 3 (y 96..192), from floor 1
// (standing at y = 48) down to floor 4 (standing at y = 192)
const SHAFT: &[&str] = &[
    "////////", "/      /", "///L////", "///L////", "/      /", "////////",
];

#[test]
fn climbing_tests_the_ladder_under_the_centre() {
    // ladder column 3: x in 144..192; floor 1 at y = 48, floor 3 at y = 144
    let sim = world(SHAFT, "", (3, 4));
    let s0 = sim.reset(&mut seeded(0));
    let at = |x, y| sim.with_agent(&s0, x, y);
    assert!(avail(&sim, &at(144, 192), "go_up"));
    assert!(avail(&sim, &at(191, 192), "go_up"));
    assert!(
        !avail(&sim, &at(143, 192), "go_up"),
        "the stock ±12 px test would allow this"
    );
    assert!(!avail(&sim, &at(192, 192), "go_up"));
    // at the foot: no way down
    assert!(!avail(&sim, &at(160, 192), "go_down"));
    // above the ladder's top on floor 1: down, not up
    assert!(avail(&sim, &at(160, 48), "go_down"));
    assert!(!avail(&sim, &at(160, 48), "go_up"));
    assert!(!avail(&sim, &at(143, 48), "go_down"));
}

#[test]
fn no_walking_while_on_a_ladder_but_at_its_top_and_foot() {
    let sim = world(SHAFT, "", (3, 4));
    let s0 = sim.reset(&mut seeded(0));
    let at = |y| sim.with_agent(&s0, 168, y);
    for y in [52, 60, 96, 100, 150, 191] {
        assert!(
            avail(&sim, &at(y), "go_up") && avail(&sim, &at(y), "go_down"),
            "y {y}"
        );
        assert!(
            !avail(&sim, &at(y), "go_left") && !avail(&sim, &at(y), "go_right"),
            "y {y}"
        );
    }
    // top (standing on floor 1 over the ladder) and foot (floor 3)
    for y in [48, 51, 192, 195] {
        assert!(
            avail(&sim, &at(y), "go_left") && avail(&sim, &at(y), "go_right"),
            "y {y}"
        );
    }
}

#[test]
fn climbs_end_standing_on_a_floor() {
    let sim = world(SHAFT, "", (3, 4));
    let mut rng = seeded(5);
    for _ in 0..100 {
        let mut s = sim.reset(&mut rng);
        s.x = 160;
        while avail(&sim, &s, "go_up") {
            sim.step(&mut s, prim(&sim, "go_up"), &mut rng);
        }
        assert!((48..52).contains(&s.y), "{}", s.y);
        assert!(avail(&sim, &s, "go_left"), "can walk away from the top");
        let y = s.y;
        sim.step(&mut s, prim(&sim, "go_left"), &mut rng);
        assert_eq!(s.y, y, "no fall at the top");
        s.x = 160;
        while avail(&sim, &s, "go_down") {
            sim.step(&mut s, prim(&sim, "go_down"), &mut rng);
        }
        assert!((192..196).contains(&s.y), "{}", s.y);
        assert!(avail(&sim, &s, "go_right"));
    }
}

const LEVERS: &str = "
place h: lever at (1, 1) { up = true }
place k: key at (3, 1)
place b: bolt at (4, 1) { key = k }
place d: door at (5, 1) { closed = true }
couple b.locked -> d.closed
";

fn lever_world(extra: &str) -> Simulator {
    world(
        &["///////", "/     /", "///////"],
        &format!("{LEVERS}{extra}"),
        (2, 1),
    )
}

#[test]
fn interact_reaches_36_px_for_a_lever_and_24_for_the_others() {
    let sim = lever_world("");
    let s0 = sim.reset(&mut seeded(0));
    // lever centre (72, 72); the agent's centre is (x, y + 24)
    let at = |x| sim.with_agent(&s0, x, 48);
    assert!(avail(&sim, &at(107), "interact"));
    assert!(!avail(&sim, &at(108), "interact"));
    // key centre (168, 72)
    assert!(avail(&sim, &at(145), "interact"));
    assert!(!avail(&sim, &at(144), "interact"));
    // the bolt (216, 72) without its key: nothing to do
    assert!(!avail(&sim, &at(216), "interact"));
}

#[test]
fn a_lever_flips_with_probability_0_8_and_its_angle_stays_in_range() {
    let sim = lever_world("");
    let mut rng = seeded(9);
    let s0 = sim.with_agent(&sim.reset(&mut rng), 80, 48);
    let up = sim.slot_index("h.up").unwrap();
    let angle = sim.slot_index("h.angle").unwrap();
    assert!((0.85..1.0).contains(&s0.slots[angle]));
    let n = 10_000;
    let mut flips = 0;
    for _ in 0..n {
        let mut s = s0.clone();
        sim.step(&mut s, prim(&sim, "interact"), &mut rng);
        if s.slots[up] == 0.0 {
            flips += 1;
            assert!((0.0..0.15).contains(&s.slots[angle]));
        } else {
            assert!((0.85..1.0).contains(&s.slots[angle]));
            assert_ne!(s.slots[angle], s0.slots[angle], "drawn again");
        }
    }
    let f = flips as f64 / n as f64;
    assert!((f - 0.8).abs() < 0.015, "{f}");
    // one line makes every flip succeed
    let sure = lever_world("set lever.flip = 1");
    let mut s = sure.with_agent(&sure.reset(&mut rng), 80, 48);
    for i in 0..50 {
        sure.step(&mut s, prim(&sure, "interact"), &mut rng);
        assert_eq!(
            s.slots[up],
            if i % 2 == 0 { 0.0 } else { 1.0 },
            "pull {i}: {s:?}"
        );
    }
}

#[test]
fn the_key_goes_to_the_bag_and_opens_the_bolt_which_opens_the_door() {
    let sim = lever_world("");
    let mut rng = seeded(4);
    let mut s = sim.with_agent(&sim.reset(&mut rng), 168, 48);
    let k = sim.world().object_index("k").unwrap();
    let interact = prim(&sim, "interact");
    sim.step(&mut s, interact, &mut rng);
    assert_eq!(sim.object_location(&s, k), loc::BAG);
    assert_eq!(
        sim.object_cell(&s, k),
        (6, 2),
        "(cols − 1 − items in bag, rows − 1)"
    );
    assert!(!avail(&sim, &s, "interact"), "nothing left to do here");
    let mut s = sim.with_agent(&s, 216, 48);
    assert!(avail(&sim, &s, "interact"));
    sim.step(&mut s, interact, &mut rng);
    assert_eq!(sim.state_var(&s, "b", "locked"), Some(0.0));
    assert_eq!(sim.state_var(&s, "d", "closed"), Some(0.0), "coupled");
    assert_eq!(sim.object_location(&s, k), loc::GONE);
    assert_eq!(sim.object_cell(&s, k), (-1, -1));
}

#[test]
fn linked_levers_flip_together_and_move_their_doors() {
    let extra = "
place h0: lever at (1, 1) { up = true }
place h1: lever at (4, 1) { up = false }
place d0: door at (2, 2) { closed = true }
place d1: door at (3, 2) { closed = false }
couple h0.up -> d0.closed, !d1.closed, !h1.up
couple h1.up -> !d0.closed, d1.closed, !h0.up
set lever.flip = 1
";
    let sim = world(&["//////", "/    /", "/    /", "//////"], extra, (2, 1));
    let mut rng = seeded(4);
    let mut s = sim.with_agent(&sim.reset(&mut rng), 72, 48);
    let v = |s: &State, n: &str| s.slots[sim.slot_index(n).unwrap()];
    sim.step(&mut s, prim(&sim, "interact"), &mut rng);
    assert_eq!((v(&s, "h0.up"), v(&s, "h1.up")), (0.0, 1.0));
    assert_eq!((v(&s, "d0.closed"), v(&s, "d1.closed")), (0.0, 1.0));
    assert!(
        (0.85..1.0).contains(&v(&s, "h1.angle")),
        "the coupled lever's angle follows"
    );
    let mut s = sim.with_agent(&s, 216, 48);
    sim.step(&mut s, prim(&sim, "interact"), &mut rng);
    assert_eq!((v(&s, "h0.up"), v(&s, "h1.up")), (1.0, 0.0));
    assert_eq!((v(&s, "d0.closed"), v(&s, "d1.closed")), (1.0, 0.0));
}

/// A lever at (1, 1) and two doors, with the couplings `extra`; every pull succeeds.
fn one_way_world(extra: &str) -> Simulator {
    let extra = format!(
        "
place h: lever at (1, 1) {{ up = true }}
place d: door at (2, 2) {{ closed = true }}
place e: door at (3, 2) {{ closed = false }}
set lever.flip = 1
{extra}"
    );
    world(&["//////", "/    /", "/    /", "//////"], &extra, (2, 1))
}

/// The lever's and the doors' states after each of `pulls` pulls.
fn pulls(sim: &Simulator, pulls: usize) -> Vec<(f64, f64, f64)> {
    let mut rng = seeded(3);
    let mut s = sim.with_agent(&sim.reset(&mut rng), 72, 48);
    let v = |s: &State, n: &str| s.slots[sim.slot_index(n).unwrap()];
    (0..pulls)
        .map(|_| {
            sim.step(&mut s, prim(sim, "interact"), &mut rng);
            (v(&s, "h.up"), v(&s, "d.closed"), v(&s, "e.closed"))
        })
        .collect()
}

#[test]
fn a_one_way_coupling_acts_only_when_its_source_becomes_its_trigger() {
    // pulling the lever down opens d; pulling it back up leaves d open
    let sim = one_way_world("couple !h.up => !d.closed");
    assert_eq!(
        pulls(&sim, 4),
        vec![
            (0.0, 0.0, 0.0),
            (1.0, 0.0, 0.0),
            (0.0, 0.0, 0.0),
            (1.0, 0.0, 0.0)
        ]
    );
    // a trigger on `true`: nothing happens until the lever comes back up, then e closes for good
    let sim = one_way_world("couple h.up => e.closed");
    assert_eq!(
        pulls(&sim, 3),
        vec![(0.0, 1.0, 0.0), (1.0, 1.0, 1.0), (0.0, 1.0, 1.0)]
    );
    // the two-way form is the pair of one-way triggers
    let two = pulls(&one_way_world("couple h.up -> d.closed, !e.closed"), 5);
    let pair = pulls(
        &one_way_world(
            "couple h.up => d.closed, !e.closed
             couple !h.up => !d.closed, e.closed",
        ),
        5,
    );
    assert_eq!(two, pair);
    assert_eq!(two[0], (0.0, 0.0, 1.0));
    assert_eq!(two[1], (1.0, 1.0, 0.0));
}

#[test]
fn one_way_couplings_cascade_and_set_each_variable_once() {
    // h down opens d; d opening closes e (one-way), and e closing would close d again: the
    // cascade sets d once, so it stays open
    let sim = one_way_world(
        "couple !h.up => !d.closed
         couple !d.closed => e.closed
         couple e.closed => d.closed",
    );
    assert_eq!(pulls(&sim, 2), vec![(0.0, 0.0, 1.0), (1.0, 0.0, 1.0)]);
    // triggers on both values of one source, then a chain from the target
    let sim = one_way_world(
        "couple !h.up => e.closed
         couple h.up => !e.closed
         couple e.closed => d.closed",
    );
    let got = pulls(&sim, 3);
    assert_eq!(got, vec![(0.0, 1.0, 1.0), (1.0, 1.0, 0.0), (0.0, 1.0, 1.0)]);
}

#[test]
fn interact_acts_once_and_the_moves_have_reverses() {
    let sim = lever_world("");
    let ps = sim.primitives();
    let i = |n| sim.primitive_index(n).unwrap();
    assert!(ps[i("interact")].once);
    assert!(!ps[i("go_left")].once);
    assert_eq!(ps[i("go_left")].reverse, Some(i("go_right")));
    assert_eq!(ps[i("go_up")].reverse, Some(i("go_down")));
    assert_eq!(ps[i("interact")].reverse, None);
}

#[test]
fn goal_of_observation_reads_the_goal_back_from_the_vector() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/treasure.tw");
    let (w, _) = crate::world::load_path(std::path::Path::new(path)).unwrap();
    let sim = Simulator::new(w);
    let mut rng = seeded(1);
    let s = sim.reset(&mut rng);
    let mut obs = vec![];
    sim.observe(&s, &mut obs);
    assert_eq!(obs.len(), 9);
    assert_eq!(obs[4], 1.0 / 14.0);
    assert_eq!(obs[5], 4.0 / 13.0);
    assert_eq!(obs[7], 12.0 / 14.0);
    assert_eq!(sim.goal_of_observation(&obs), Some(false));
    // gold in the first bag cell, agent home
    let mut g = obs.clone();
    g[7] = 13.0 / 14.0;
    g[8] = 12.0 / 13.0;
    assert_eq!(sim.goal_of_observation(&g), Some(true));
    assert_eq!(
        sim.goal_of_observation(&g[..7]),
        None,
        "the gold is not in a short vector"
    );
    g[1] = 400.0 / 624.0;
    assert_eq!(sim.goal_of_observation(&g), Some(false));
}

#[test]
fn start_noise_matches_the_stock_game() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/treasure.tw");
    let (w, _) = crate::world::load_path(std::path::Path::new(path)).unwrap();
    let sim = Simulator::new(w);
    let mut rng = seeded(2);
    let (mut sx, mut sy) = (0.0, 0.0);
    let n = 5000;
    for _ in 0..n {
        let s = sim.reset(&mut rng);
        assert!(
            (200..=232).contains(&s.x) && (0..=8).contains(&s.y),
            "{s:?}"
        );
        sx += (s.x - 216) as f64;
        sy += s.y as f64;
        assert_eq!(sim.agent_cell(&s), (4, 0));
    }
    assert!((sx / n as f64).abs() < 0.1);
    // E|N(0, 1.33)| = 1.06; the floor takes about 0.5 off
    assert!((sy / n as f64 - 0.6).abs() < 0.15, "{}", sy / n as f64);
}

/// One observed coordinate of an object decides where it is when the places it can be differ in
/// it: a row that is not the bottom one is home, never the bag; a column a bag could also put it
/// at (one of the last `objects` columns) is not enough.
#[test]
fn goal_of_observation_reads_an_object_from_one_coordinate_where_it_decides() {
    let src = |observe: &str| {
        format!(
            "use platform\nuse objects\nmap {{\n    cell 48\n    legend {{ '/' = wall 'L' = ladder ' ' = open }}\n    rows {{\n        \"///L//////\"\n        \"/        /\"\n        \"//////////\"\n    }}\n}}\nplace near: treasure at (7, 1)\nplace far: treasure at (2, 1)\nstart {{ agent.x = 3 * cell + cell / 2 agent.y = 0 }}\ngoal has(far) && agent.row == 0\nobserve {{ x = agent.x / width y = agent.y / height {observe} }}\n"
        )
    };
    let load = |observe: &str| match crate::world::load_str("t.tw", &src(observe)) {
        Ok((w, _)) => Simulator::new(w),
        Err((m, d)) => panic!("{}", crate::diag::render_plain(&m, &d)),
    };
    // The agent home, and the one observed coordinate of a treasure.
    let goal = |sim: &Simulator, v: f64| sim.goal_of_observation(&[3.5 * 48.0 / 480.0, 0.0, v]);
    // The row alone: home on row 1, the bag on row 2.
    let sim = load("far_row = far.y / cell");
    assert_eq!(
        (goal(&sim, 1.0), goal(&sim, 2.0)),
        (Some(false), Some(true))
    );
    // The column alone, home at 2: the bag's columns are 8 and 9 (two objects).
    let sim = load("far_col = far.x / cell");
    assert_eq!(
        (goal(&sim, 2.0), goal(&sim, 9.0)),
        (Some(false), Some(true))
    );
    // The other treasure's column alone does not decide the goal, which reads `far`.
    let sim = load("near_col = near.x / cell");
    assert_eq!(goal(&sim, 7.0), None);
    // Both coordinates, at a cell no place of `far` is (a bag column on its home row, as
    // symbols of two factors put together can give): undecided, not the bag.
    let sim = load("far_col = far.x / cell far_row = far.y / cell");
    let at = |c: f64, r: f64| sim.goal_of_observation(&[3.5 * 48.0 / 480.0, 0.0, c, r]);
    assert_eq!(
        (at(9.0, 2.0), at(2.0, 1.0), at(9.0, 1.0)),
        (Some(true), Some(false), None)
    );
}

/// What a goal reads that the observed vector does not give back, by name: a lever's `up` seen
/// only through its angle, an object's place with neither coordinate, the agent's row without
/// its y.
#[test]
fn the_goal_names_what_observe_leaves_out() {
    let load = |goal: &str, observe: &str| {
        let src = format!(
            "use platform\nuse objects\nmap {{\n    cell 48\n    legend {{ '/' = wall 'L' = ladder ' ' = open }}\n    rows {{\n        \"///L//////\"\n        \"/        /\"\n        \"//////////\"\n    }}\n}}\nplace h: lever at (1, 1)\nplace gold: treasure at (6, 1)\nstart {{ agent.x = 3 * cell + cell / 2 agent.y = 0 }}\ngoal {goal}\nobserve {{ {observe} }}\n"
        );
        match crate::world::load_str("t.tw", &src) {
            Ok((w, _)) => Simulator::new(w),
            Err((m, d)) => panic!("{}", crate::diag::render_plain(&m, &d)),
        }
    };
    let sim = load(
        "!h.up && has(gold) && agent.row == 0",
        "x = agent.x / width a = h.angle",
    );
    assert_eq!(
        sim.goal_unobserved(),
        vec![
            "`agent.y`".to_string(),
            "`h.up`".to_string(),
            "where `gold` is".to_string()
        ]
    );
    let sim = load(
        "!h.up && has(gold) && agent.row == 0",
        "x = agent.x / width y = agent.y / height up = h.up gold_row = gold.y / cell",
    );
    assert!(sim.goal_unobserved().is_empty());
}

/// A random closed expression (no state, no chance) appended to `exprs`: constants that
/// are edge cases of the operations (signed zeros, halves, infinities, NaN, the largest
/// non-integers), under every operator and function the IR has for them.
fn closed_expr(exprs: &mut Vec<E>, depth: u32, rng: &mut Rng) -> ExprId {
    const EDGES: [f64; 16] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        -0.5,
        2.5,
        -2.5,
        0.49999999999999994,
        4.0e15 + 0.5,
        -4.0e15 - 0.5,
        4503599627370495.5,
        1e300,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    let pick = |rng: &mut Rng, n: u64| crate::rng::below(rng, n) as usize;
    let e = if depth == 0 || pick(rng, 4) == 0 {
        E::Const(EDGES[pick(rng, EDGES.len() as u64)])
    } else {
        let ops = [
            BinOp::Or,
            BinOp::And,
            BinOp::Eq,
            BinOp::Ne,
            BinOp::Lt,
            BinOp::Le,
            BinOp::Gt,
            BinOp::Ge,
            BinOp::Add,
            BinOp::Sub,
            BinOp::Mul,
            BinOp::Div,
        ];
        match pick(rng, 6) {
            0 => E::Not(closed_expr(exprs, depth - 1, rng)),
            1 => E::Neg(closed_expr(exprs, depth - 1, rng)),
            2 => {
                let op = ops[pick(rng, ops.len() as u64)];
                let a = closed_expr(exprs, depth - 1, rng);
                // A constant right operand half the time: the simulator's peephole form.
                let b = if pick(rng, 2) == 0 {
                    closed_expr(exprs, 0, rng)
                } else {
                    closed_expr(exprs, depth - 1, rng)
                };
                E::Bin(op, a, b)
            }
            3 => E::If(
                closed_expr(exprs, depth - 1, rng),
                closed_expr(exprs, depth - 1, rng),
                closed_expr(exprs, depth - 1, rng),
            ),
            4 => E::F1(
                [Fn1::Round, Fn1::Floor, Fn1::Abs][pick(rng, 3)],
                closed_expr(exprs, depth - 1, rng),
            ),
            _ => E::F2(
                [Fn2::Min, Fn2::Max][pick(rng, 2)],
                closed_expr(exprs, depth - 1, rng),
                closed_expr(exprs, depth - 1, rng),
            ),
        }
    };
    exprs.push(e);
    (exprs.len() - 1) as ExprId
}

/// The IR's three evaluators agree on closed expressions, bit for bit (NaN as NaN): the
/// checker's constant folding (`world::check::fold`, which decides what a `let` is), the
/// simulator's (`eval_node`, on its peephole-rewritten nodes) and the partial evaluator of
/// the observation's inversion (`eval_partial`, everything known).
#[test]
fn fold_eval_node_and_eval_partial_agree_on_closed_expressions() {
    let base = world(ROOM, "", (2, 2)).world.clone();
    let mut rng = seeded(2026);
    let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
    for trial in 0..3000 {
        let mut w = base.clone();
        let root = closed_expr(&mut w.exprs, 4, &mut rng);
        let folded = crate::world::check::fold(&w.exprs, root).expect("closed");
        let sim = Simulator::new(w);
        let s = sim.reset(&mut seeded(1));
        let run = sim.eval_node(&s, root, &mut Run::pure());
        let known = Partial {
            x: Some(f64::from(s.x)),
            y: Some(f64::from(s.y)),
            slots: s.slots.iter().map(|&v| Some(v)).collect(),
        };
        let partial = sim.eval_partial(&known, root).expect("closed");
        assert!(
            same(folded, run) && same(partial, run),
            "trial {trial}: fold {folded}, eval_node {run}, eval_partial {partial} on {:?}",
            &sim.world.exprs[base.exprs.len()..]
        );
    }
}
