//! Option semantics and Algorithm 1 on toy worlds (tests/common).

mod common;

use common::{Corridor, Treadmill, DOWN, INTERACT, LEFT, RIGHT, UP};
use std::collections::BTreeSet;
use tsc::discover::{self, split_label, DiscoverConfig, Ended, Opt};
use tsc::rng;
use tsc::sim::Env;

fn o(p: usize, t: Option<usize>) -> Opt {
    Opt::new(p, t)
}

/// The eleven options the paper lists, which the corridor also affords.
fn paper_set() -> BTreeSet<Opt> {
    [
        o(UP, None),
        o(DOWN, None),
        o(LEFT, None),
        o(LEFT, Some(UP)),
        o(LEFT, Some(DOWN)),
        o(LEFT, Some(INTERACT)),
        o(RIGHT, None),
        o(RIGHT, Some(UP)),
        o(RIGHT, Some(DOWN)),
        o(RIGHT, Some(INTERACT)),
        o(INTERACT, None),
    ]
    .into_iter()
    .collect()
}

#[test]
fn labels_and_idents_follow_the_paper() {
    let env = Corridor::new(0.8);
    let p = env.primitives();
    assert_eq!(o(LEFT, Some(UP)).label(p), "(go_left, go_up)");
    assert_eq!(o(UP, None).label(p), "(go_up, {})");
    assert_eq!(o(LEFT, Some(UP)).ident(p), "go_left_until_go_up");
    assert_eq!(o(UP, None).ident(p), "go_up");
    for opt in paper_set() {
        for text in [opt.label(p), opt.ident(p)] {
            let (a, b) = split_label(&text).unwrap();
            assert_eq!(Opt::from_names(p, a, b).unwrap(), opt, "{text}");
        }
    }
    assert_eq!(split_label("( go_up ,{ } )"), Some(("go_up", None)));
    assert_eq!(split_label("(go_up)"), None);
    assert_eq!(split_label("go up"), None);
    let e = Opt::from_names(p, "go_lft", None).unwrap_err();
    assert_eq!(e.suggestion.as_deref(), Some("go_left"));
}

#[test]
fn the_paper_order_is_the_derived_order() {
    let env = Corridor::new(0.8);
    let labels: Vec<String> = paper_set()
        .iter()
        .map(|x| x.label(env.primitives()))
        .collect();
    assert_eq!(
        labels.join(" "),
        "(go_up, {}) (go_down, {}) (go_left, {}) (go_left, go_up) (go_left, go_down) \
         (go_left, interact) (go_right, {}) (go_right, go_up) (go_right, go_down) \
         (go_right, interact) (interact, {})"
    );
}

#[test]
fn an_option_stops_when_its_target_becomes_newly_available() {
    let env = Corridor::new(1.0);
    let mut r = rng::seeded(1);
    // beside the lever, walking right: interact is available at the start, so the option
    // does not stop at once; the closed door stops it at cell 4
    let mut s = env.reset(&mut r);
    s.x = 2;
    let e = discover::execute(&env, o(RIGHT, Some(INTERACT)), &mut s, &mut r, 100);
    assert_eq!((s.x, e.steps, e.ended), (4, 2, Ended::Unavailable));
    // walking back left stops at the lever
    let e = discover::execute(&env, o(LEFT, Some(INTERACT)), &mut s, &mut r, 100);
    assert_eq!((s.x, e.steps, e.ended), (2, 2, Ended::Until));
    // a primitive that acts once makes a one-step option
    let e = discover::execute(&env, o(INTERACT, None), &mut s, &mut r, 100);
    assert_eq!((e.steps, e.ended, s.door_open), (1, Ended::Once, true));
    // through the open door to the ladder
    let e = discover::execute(&env, o(RIGHT, Some(UP)), &mut s, &mut r, 100);
    assert_eq!((s.x, e.ended), (7, Ended::Until));
    let e = discover::execute(&env, o(UP, None), &mut s, &mut r, 100);
    assert_eq!((s.y, e.steps, e.ended), (3, 3, Ended::Unavailable));
    assert!(!discover::can_start(&env, o(UP, None), &s));
    let before = s.clone();
    let e = discover::execute(&env, o(UP, None), &mut s, &mut r, 100);
    assert_eq!((e.steps, e.ended), (0, Ended::CannotStart));
    assert_eq!(s, before);
    let e = discover::execute(&env, o(RIGHT, None), &mut s, &mut r, 100);
    assert_eq!((s.x, e.ended), (9, Ended::Unavailable));
    assert!(env.goal(&s));
}

#[test]
fn the_step_cap_ends_an_option_that_never_ends() {
    let env = Treadmill::new();
    let mut r = rng::seeded(0);
    let mut s = env.reset(&mut r);
    let e = discover::execute(&env, o(0, None), &mut s, &mut r, 50);
    assert_eq!((e.steps, e.ended, s), (50, Ended::Cap, 50));
    let e = discover::execute(&env, o(0, None), &mut s, &mut r, 0);
    assert_eq!((e.steps, e.ended), (1, Ended::Cap));
}

#[test]
fn runs_cut_by_the_cap_or_the_budget_make_no_option() {
    let env = Treadmill::new();
    let config = DiscoverConfig {
        episodes: 3,
        steps: 250,
        step_cap: 100,
    };
    let d = discover::discover(&env, &config, &mut rng::seeded(0));
    assert!(d.options.is_empty());
    assert_eq!((d.runs, d.capped, d.cut, d.steps), (9, 6, 3, 750));
}

#[test]
fn discovery_finds_the_eleven_options_on_the_corridor() {
    let env = Corridor::new(0.8);
    for seed in 0..20 {
        let d = discover::discover(&env, &DiscoverConfig::default(), &mut rng::seeded(seed));
        let got: BTreeSet<Opt> = d.opts().into_iter().collect();
        assert_eq!(got, paper_set(), "seed {seed}");
        // the stable order is the paper's
        assert_eq!(d.opts(), paper_set().into_iter().collect::<Vec<_>>());
        assert!(d.steps <= (d.episodes * DiscoverConfig::default().steps) as u64);
        for f in &d.options {
            assert!(f.found >= 1 && f.first_step >= 1 && f.first_step <= d.steps);
        }
    }
}

#[test]
fn climbing_off_a_ladder_makes_an_option_without_a_target() {
    // leaving the ladder at its top makes go_left and go_right available on the step go_up
    // ends: the run ended because go_up could not go on, so it is (go_up, {}) and never
    // (go_up, go_left)
    let env = Corridor::new(1.0);
    let d = discover::discover(&env, &DiscoverConfig::default(), &mut rng::seeded(3));
    for f in &d.options {
        if f.opt.primitive == UP || f.opt.primitive == DOWN {
            assert_eq!(f.opt.until, None, "{:?}", f.opt);
        }
    }
    assert!(d.opts().contains(&o(UP, None)));
}

#[test]
fn two_new_primitives_at_once_make_one_option_each() {
    // lever at the foot of the ladder: arriving there makes go_up and interact new together
    let mut env = Corridor::new(0.8);
    env.lever = env.ladder;
    env.door = 100;
    let d = discover::discover(&env, &DiscoverConfig::default(), &mut rng::seeded(5));
    let get = |opt: Opt| d.options.iter().find(|f| f.opt == opt).cloned().unwrap();
    for p in [LEFT, RIGHT] {
        let a = get(o(p, Some(UP)));
        let b = get(o(p, Some(INTERACT)));
        assert_eq!((a.found, a.first_step), (b.found, b.first_step));
    }
}

#[test]
fn same_seed_same_discovery() {
    let env = Corridor::new(0.8);
    let c = DiscoverConfig {
        episodes: 10,
        steps: 300,
        step_cap: 100,
    };
    let a = discover::discover(&env, &c, &mut rng::seeded(9));
    let b = discover::discover(&env, &c, &mut rng::seeded(9));
    assert_eq!(a, b);
}
