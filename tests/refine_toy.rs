//! The refinement loop's collection (`refine::collect_at`) on a toy world: experience aimed at
//! the places where the model was surprised.

mod common;

use common::{CState, Corridor, INTERACT, LEFT, RIGHT};
use tsc::discover::Opt;
use tsc::refine::{collect_at, RefineConfig, Surprise};
use tsc::rng;
use tsc::sim::Env;

fn options() -> Vec<Opt> {
    vec![
        Opt {
            primitive: LEFT,
            until: None,
        },
        Opt {
            primitive: RIGHT,
            until: None,
        },
        Opt {
            primitive: INTERACT,
            until: None,
        },
    ]
}

#[test]
fn each_place_gets_the_surprising_option_again_then_a_walk() {
    let env = Corridor::new(0.5);
    let at_lever = CState {
        x: env.lever,
        y: 0,
        door_open: false,
        angle: 0.9,
    };
    let surprises = vec![
        Surprise {
            state: at_lever.clone(),
            option: 2,
            first: true,
        },
        // The same place twice counts once.
        Surprise {
            state: at_lever.clone(),
            option: 2,
            first: false,
        },
    ];
    let cfg = RefineConfig {
        repeats: 6,
        walk: 3,
        ..RefineConfig::default()
    };
    let (ts, init) = collect_at(&env, &options(), &surprises, &cfg, 40, &mut rng::seeded(3));
    let mut obs = Vec::new();
    env.observe(&at_lever, &mut obs);
    let firsts: Vec<_> = ts.iter().filter(|t| t.step == 0).collect();
    assert_eq!(firsts.len(), 6, "one run of the option per repeat");
    for t in &firsts {
        assert_eq!(t.state, obs, "every repeat starts at the surprise");
        assert_eq!(t.option, 2);
    }
    // Episodes are numbered from the one given, one per repeat.
    let mut eps: Vec<u32> = ts.iter().map(|t| t.episode).collect();
    eps.dedup();
    assert_eq!(eps, (40..46).collect::<Vec<u32>>());
    // Each repeat walks at most `walk` options after the first.
    for e in 40..46 {
        let n = ts.iter().filter(|t| t.episode == e).count();
        assert!((1..=4).contains(&n), "episode {e}: {n} runs");
    }
    // With flips of 0.5, six pulls open the door at least once and leave it shut at least
    // once (p = 1 - 2 / 64): the collection sees both outcomes of the surprising option.
    let opened = firsts.iter().filter(|t| t.next_state[2] < 0.5).count();
    assert!(opened > 0 && opened < 6, "{opened}");
    // Every state before a run is an initiation sample.
    assert!(init.len() >= ts.len());
    assert!(init
        .iter()
        .any(|i| i.state == obs && i.can_start & 0b100 != 0));
}

#[test]
fn an_option_that_cannot_start_there_leaves_only_the_initiation_sample() {
    let env = Corridor::new(1.0);
    let away = CState {
        x: 0,
        y: 0,
        door_open: false,
        angle: 0.9,
    };
    let surprises = vec![Surprise {
        state: away.clone(),
        option: 2,
        first: true,
    }];
    let cfg = RefineConfig {
        repeats: 2,
        ..RefineConfig::default()
    };
    let (ts, init) = collect_at(&env, &options(), &surprises, &cfg, 0, &mut rng::seeded(1));
    assert!(ts.is_empty());
    assert_eq!(init.len(), 2);
    assert!(init.iter().all(|i| i.can_start & 0b100 == 0));
}

/// The floor's cell `x`, shut door, lever up.
fn at(x: i32) -> CState {
    CState {
        x,
        y: 0,
        door_open: false,
        angle: 0.9,
    }
}

/// Surprises of `go_right` at x = 0..10, `first(x)` saying which were their rollout's first;
/// the observed x of each place `collect_at` ran from, with 3 places of 1 run and no walk.
fn collected_from(env: &Corridor, first: impl Fn(i32) -> bool) -> Vec<f64> {
    let surprises: Vec<Surprise<CState>> = (0..10)
        .map(|x| Surprise {
            state: at(x),
            option: 1,
            first: first(x),
        })
        .collect();
    let cfg = RefineConfig {
        places: 3,
        repeats: 1,
        walk: 0,
        ..RefineConfig::default()
    };
    let (ts, _) = collect_at(env, &options(), &surprises, &cfg, 0, &mut rng::seeded(1));
    ts.iter().map(|t| t.state[0]).collect()
}

#[test]
fn places_are_capped_and_spread_over_the_list() {
    let env = Corridor::new(1.0);
    let xs = collected_from(&env, |_| false);
    assert_eq!(xs.len(), 3);
    assert!(xs[0] < xs[1] && xs[1] < xs[2], "{xs:?}");
}

#[test]
fn the_places_where_rollouts_first_left_the_model_come_first() {
    let env = Corridor::new(1.0);
    // Two rollouts, each leaving the model at x = 3 and x = 8 and then surprised four times
    // more where it wandered.
    let xs = collected_from(&env, |x| x % 5 == 3);
    let x = |i: i32| {
        let mut obs = Vec::new();
        env.observe(&at(i), &mut obs);
        obs[0]
    };
    // Both first places, then one of the eight others (spread: the first of them).
    assert_eq!(xs, vec![x(3), x(8), x(0)]);
}
