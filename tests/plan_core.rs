//! The planner on hand-built tasks whose answers are known exactly.

use tsc::plan::{self, Algorithm, HeuristicKind, PlannerConfig};
use tsc::ppddl::task::{Action, Cond, Effect, Metric, State, Task};

fn atom_names(names: &[&str]) -> Vec<String> {
    names.iter().map(|n| format!("({n})")).collect()
}

fn act(name: &str, pre: Cond, effect: Effect) -> Action {
    Action {
        name: format!("({name})"),
        precondition: pre,
        effect,
        static_outcomes: None,
    }
}

fn and(cs: Vec<Cond>) -> Cond {
    Cond::And(cs)
}

fn eff(es: Vec<Effect>) -> Effect {
    Effect::And(es)
}

fn task(atoms: &[&str], actions: Vec<Action>, init: &[u32], goal: Cond) -> Task {
    let n = atoms.len();
    Task {
        domain: "test".into(),
        problem: "test".into(),
        atoms: atom_names(atoms),
        actions,
        init: vec![(1.0, State::from_atoms(n, init))],
        goal,
        goal_reward: 0.0,
        metric: Metric::MaximizeGoalProbability,
    }
}

/// at0 → at1 → at2 → at3; each step succeeds with p, else `broken` (a dead end) when
/// `breaks`, or nothing happens.
fn chain(p: f64, breaks: bool) -> Task {
    let names = ["at0", "at1", "at2", "at3", "broken"];
    let mut actions = Vec::new();
    for i in 0..3u32 {
        let mut branches = vec![(p, eff(vec![Effect::Del(i), Effect::Add(i + 1)]))];
        if breaks {
            branches.push((1.0 - p, eff(vec![Effect::Del(i), Effect::Add(4)])));
        }
        actions.push(act(
            &format!("step s{i}"),
            Cond::Atom(i),
            Effect::Prob(branches),
        ));
    }
    task(&names, actions, &[0], Cond::Atom(3))
}

/// From `start`: a risky shortcut (p 0.5 to the goal, 0.5 into a dead end) or a safe
/// route of three sure steps.
fn trap() -> Task {
    let names = ["start", "a", "b", "c", "goal", "pit"];
    let actions = vec![
        act(
            "shortcut",
            Cond::Atom(0),
            Effect::Prob(vec![
                (0.5, eff(vec![Effect::Del(0), Effect::Add(4)])),
                (0.5, eff(vec![Effect::Del(0), Effect::Add(5)])),
            ]),
        ),
        act(
            "walk start a",
            Cond::Atom(0),
            eff(vec![Effect::Del(0), Effect::Add(1)]),
        ),
        act(
            "walk a b",
            Cond::Atom(1),
            eff(vec![Effect::Del(1), Effect::Add(2)]),
        ),
        act(
            "walk b c",
            Cond::Atom(2),
            eff(vec![Effect::Del(2), Effect::Add(3)]),
        ),
        act(
            "walk c goal",
            Cond::Atom(3),
            eff(vec![Effect::Del(3), Effect::Add(4)]),
        ),
    ];
    task(&names, actions, &[0], Cond::Atom(4))
}

fn configs() -> Vec<PlannerConfig> {
    let mut out = Vec::new();
    for algorithm in [Algorithm::Lrtdp, Algorithm::Ilao] {
        for heuristic in [
            HeuristicKind::Zero,
            HeuristicKind::Max,
            HeuristicKind::Add,
            HeuristicKind::Ff,
        ] {
            out.push(PlannerConfig {
                algorithm,
                heuristic,
                ..PlannerConfig::default()
            });
        }
    }
    out
}

#[test]
fn chain_with_breakage_has_the_product_probability() {
    let t = chain(0.8, true);
    for c in configs() {
        let r = plan::solve(&t, &c);
        assert!(r.converged, "{c:?}");
        assert!(r.exact);
        assert!(
            (r.goal_probability - 0.512).abs() < 1e-9,
            "{c:?}: {}",
            r.goal_probability
        );
        assert_eq!(r.plan, vec![0, 1, 2]);
        assert!(r.solved);
    }
}

#[test]
fn retry_chain_reaches_the_goal_surely_in_the_expected_steps() {
    let t = chain(0.8, false);
    for c in configs() {
        let r = plan::solve(&t, &c);
        assert!(r.converged);
        assert!((r.goal_probability - 1.0).abs() < 1e-9);
        // three geometric steps of mean 1/0.8
        assert!((r.value - 3.75).abs() < 1e-2, "{c:?}: value {}", r.value);
    }
}

#[test]
fn the_safe_route_beats_the_shortcut_into_a_dead_end() {
    let t = trap();
    for c in configs() {
        let r = plan::solve(&t, &c);
        assert!((r.goal_probability - 1.0).abs() < 1e-9, "{c:?}");
        assert_eq!(r.plan, vec![1, 2, 3, 4], "{c:?}");
    }
}

/// From `at0`: a sure walk of `n` steps to the goal, or a dash that reaches it at once with
/// `p` and otherwise breaks (a dead end).
fn walk_or_dash(n: u32, p: f64) -> Task {
    let mut names: Vec<String> = (0..=n).map(|i| format!("at{i}")).collect();
    names.push("broken".into());
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut actions: Vec<_> = (0..n)
        .map(|i| {
            act(
                &format!("walk s{i}"),
                Cond::Atom(i),
                eff(vec![Effect::Del(i), Effect::Add(i + 1)]),
            )
        })
        .collect();
    actions.push(act(
        "dash",
        Cond::Atom(0),
        Effect::Prob(vec![
            (p, eff(vec![Effect::Del(0), Effect::Add(n)])),
            (1.0 - p, eff(vec![Effect::Del(0), Effect::Add(n + 1)])),
        ]),
    ));
    task(&names, actions, &[0], Cond::Atom(n))
}

#[test]
fn the_goal_probability_is_not_traded_for_steps() {
    // With the penalty 1000 alone, the dash costs 0.05 × 1000 + 1 = 51 expected steps against
    // the walk's 150: the search would take it and lose 0.05 of the goal probability.
    let t = walk_or_dash(150, 0.95);
    let one = PlannerConfig {
        probability_first: None,
        ..PlannerConfig::default()
    };
    let r = plan::solve(&t, &one);
    assert!((r.goal_probability - 0.95).abs() < 1e-9);
    // The second, probability-first search walks (no time limit: the second search may
    // take twice as long as the first, which a loaded machine could make too short).
    for c in configs() {
        let c = PlannerConfig {
            time_limit: None,
            ..c
        };
        let r = plan::solve(&t, &c);
        assert!(r.converged, "{c:?}");
        assert!((r.goal_probability - 1.0).abs() < 1e-9, "{c:?}");
        assert_eq!(r.plan.len(), 150, "{c:?}");
    }
    // Where the first search already has the best probability, its result stays as it was.
    let t = walk_or_dash(20, 0.95);
    let a = plan::solve(&t, &one);
    let b = plan::solve(&t, &PlannerConfig::default());
    assert_eq!(a.plan, b.plan);
    assert_eq!(a.value, b.value);
    let t = chain(0.8, true);
    let a = plan::solve(&t, &one);
    let b = plan::solve(&t, &PlannerConfig::default());
    assert_eq!((a.plan, a.value, a.states), (b.plan, b.value, b.states));
}

#[test]
fn a_cycle_that_the_relaxation_cannot_see_through_ends() {
    // `loop-a`/`loop-b` cycle between x and y forever; `finish` needs (and y (not y)), which
    // the relaxation (ignoring negations) thinks possible. `escape` from start reaches the goal
    // with 0.3; `enter` goes into the cycle.
    let names = ["start", "x", "y", "goal", "lost"];
    let actions = vec![
        act(
            "enter",
            Cond::Atom(0),
            eff(vec![Effect::Del(0), Effect::Add(1)]),
        ),
        act(
            "escape",
            Cond::Atom(0),
            Effect::Prob(vec![
                (0.3, eff(vec![Effect::Del(0), Effect::Add(3)])),
                (0.7, eff(vec![Effect::Del(0), Effect::Add(4)])),
            ]),
        ),
        act(
            "loop-a",
            Cond::Atom(1),
            eff(vec![Effect::Del(1), Effect::Add(2)]),
        ),
        act(
            "loop-b",
            Cond::Atom(2),
            eff(vec![Effect::Del(2), Effect::Add(1)]),
        ),
        act(
            "finish",
            and(vec![Cond::Atom(2), Cond::Not(Box::new(Cond::Atom(2)))]),
            Effect::Add(3),
        ),
    ];
    let t = task(&names, actions, &[0], Cond::Atom(3));
    for c in configs() {
        let r = plan::solve(&t, &c);
        assert!(r.converged, "{c:?}");
        assert!(
            (r.goal_probability - 0.3).abs() < 1e-9,
            "{c:?}: {}",
            r.goal_probability
        );
        assert_eq!(r.plan, vec![1]);
    }
}

/// Three blocks, a on the table, b on a, c on the table; goal: a on b on c. Picking up fails
/// (the block stays) with 1/4.
fn blocks() -> Task {
    // atoms: on-table x, on x y, clear x, holding x, emptyhand
    let blocks = ["a", "b", "c"];
    let mut names: Vec<String> = Vec::new();
    for x in blocks {
        names.push(format!("on-table {x}"));
    }
    for x in blocks {
        for y in blocks {
            names.push(format!("on {x} {y}"));
        }
    }
    for x in blocks {
        names.push(format!("clear {x}"));
    }
    for x in blocks {
        names.push(format!("holding {x}"));
    }
    names.push("emptyhand".into());
    let ix = |n: &str| names.iter().position(|m| m == n).unwrap() as u32;
    let mut actions = Vec::new();
    for x in blocks {
        let (ot, cl, ho, em) = (
            ix(&format!("on-table {x}")),
            ix(&format!("clear {x}")),
            ix(&format!("holding {x}")),
            ix("emptyhand"),
        );
        actions.push(act(
            &format!("pick-up-from-table {x}"),
            and(vec![Cond::Atom(em), Cond::Atom(cl), Cond::Atom(ot)]),
            Effect::Prob(vec![(
                0.75,
                eff(vec![
                    Effect::Add(ho),
                    Effect::Del(em),
                    Effect::Del(ot),
                    Effect::Del(cl),
                ]),
            )]),
        ));
        actions.push(act(
            &format!("put-down {x}"),
            Cond::Atom(ho),
            eff(vec![
                Effect::Del(ho),
                Effect::Add(ot),
                Effect::Add(em),
                Effect::Add(cl),
            ]),
        ));
        for y in blocks {
            if x == y {
                continue;
            }
            let on = ix(&format!("on {x} {y}"));
            let cy = ix(&format!("clear {y}"));
            actions.push(act(
                &format!("pick-up {x} {y}"),
                and(vec![Cond::Atom(em), Cond::Atom(cl), Cond::Atom(on)]),
                Effect::Prob(vec![(
                    0.75,
                    eff(vec![
                        Effect::Add(ho),
                        Effect::Add(cy),
                        Effect::Del(em),
                        Effect::Del(on),
                        Effect::Del(cl),
                    ]),
                )]),
            ));
            actions.push(act(
                &format!("put-on {x} {y}"),
                and(vec![Cond::Atom(ho), Cond::Atom(cy)]),
                eff(vec![
                    Effect::Del(ho),
                    Effect::Del(cy),
                    Effect::Add(on),
                    Effect::Add(em),
                    Effect::Add(cl),
                ]),
            ));
        }
    }
    let refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let init = [
        ix("on-table a"),
        ix("on b a"),
        ix("on-table c"),
        ix("clear b"),
        ix("clear c"),
        ix("emptyhand"),
    ];
    let goal = and(vec![
        Cond::Atom(ix("on a b")),
        Cond::Atom(ix("on b c")),
        Cond::Atom(ix("on-table c")),
    ]);
    task(&refs, actions, &init, goal)
}

#[test]
fn blocks_world_is_solved_and_its_plan_validates() {
    let t = blocks();
    for c in configs() {
        let r = plan::solve(&t, &c);
        assert!(r.converged);
        assert!((r.goal_probability - 1.0).abs() < 1e-9);
        let names: Vec<&str> = r.plan.iter().map(|&a| t.actions[a].name.as_str()).collect();
        assert_eq!(
            names,
            [
                "(pick-up b a)",
                "(put-on b c)",
                "(pick-up-from-table a)",
                "(put-on a b)"
            ],
            "{c:?}"
        );
        // The most likely run's plan, executed blindly, reaches the goal only when both
        // pick-ups succeed: 3/4 · 3/4.
        let v = plan::validate(&t, &r.plan);
        assert!((v.goal_probability - 0.5625).abs() < 1e-12);
        // The first failure: `(pick-up b a)` leaves b on a; then `(put-on b c)` needs
        // `(holding b)`.
        assert_eq!(v.failures[0].step, 1);
        match &v.failures[0].kind {
            plan::FailureKind::Precondition { unmet, .. } => assert_eq!(unmet, "(holding b)"),
            k => panic!("{k:?}"),
        }
        assert!((v.failures[0].probability - 0.25).abs() < 1e-12);
    }
}

#[test]
fn heuristics_on_blocks_have_known_values() {
    let t = blocks();
    let m = plan::model::Model::new(&t);
    let s = &t.init[0].1;
    let h = |k| plan::heuristic::Relaxed::new(&m, k).eval(s);
    // Relaxed: (on b c) needs (holding b): 1 step, then put-on: 2; (on a b) needs (holding a),
    // which needs (clear a) (after pick-up b a: 1), so pick-up-from-table a at 2, put-on a b
    // at 3; (on-table c) holds.
    assert_eq!(h(HeuristicKind::Max), 3.0);
    // h_add and h_ff count a pick-up (3/4) as 4/3 steps: (on b c) costs 4/3 + 1, (holding a)
    // 4/3 + 4/3, (on a b) 8/3 + 1.
    let close = |x: f64, y: f64| (x - y).abs() < 1e-9;
    assert!(close(h(HeuristicKind::Add), 7.0 / 3.0 + 11.0 / 3.0));
    // The relaxed plan: pick-up b a, put-on b c, pick-up-from-table a, put-on a b.
    assert!(close(
        h(HeuristicKind::Ff),
        4.0 / 3.0 + 1.0 + 4.0 / 3.0 + 1.0
    ));
    assert_eq!(h(HeuristicKind::Zero), 0.0);
}

#[test]
fn an_unreachable_goal_is_a_dead_end_at_the_start() {
    let names = ["start", "goal"];
    let actions = vec![act("noop", Cond::Atom(0), Effect::Del(0))];
    let t = task(&names, actions, &[0], Cond::Atom(1));
    let m = plan::model::Model::new(&t);
    let mut r = plan::heuristic::Relaxed::new(&m, HeuristicKind::Ff);
    assert!(!r.reachable(&t.init[0].1));
    let res = plan::solve(&t, &PlannerConfig::default());
    assert!(!res.solved);
    assert_eq!(res.goal_probability, 0.0);
    assert!(res.plan.is_empty());
}

#[test]
fn conditional_effects_drive_both_search_and_relaxation() {
    // `press` turns the light on only when the power is on; `power` switches it on.
    let names = ["power", "light"];
    let actions = vec![
        act("power", Cond::True, Effect::Add(0)),
        act(
            "press",
            Cond::True,
            Effect::When(Cond::Atom(0), Box::new(Effect::Add(1))),
        ),
    ];
    let t = task(&names, actions, &[], Cond::Atom(1));
    let m = plan::model::Model::new(&t);
    let mut h = plan::heuristic::Relaxed::new(&m, HeuristicKind::Max);
    assert_eq!(h.eval(&t.init[0].1), 2.0);
    for c in configs() {
        let r = plan::solve(&t, &c);
        assert_eq!(r.plan, vec![0, 1], "{c:?}");
        assert!((r.goal_probability - 1.0).abs() < 1e-12);
    }
}

#[test]
fn the_reward_metric_prefers_the_cheaper_sure_route() {
    let names = ["start", "goal"];
    let actions = vec![
        act(
            "dear",
            Cond::Atom(0),
            eff(vec![Effect::Del(0), Effect::Add(1), Effect::Reward(-10.0)]),
        ),
        act(
            "cheap",
            Cond::Atom(0),
            Effect::Prob(vec![(
                0.5,
                eff(vec![Effect::Del(0), Effect::Add(1), Effect::Reward(-1.0)]),
            )]),
        ),
    ];
    let mut t = task(&names, actions, &[0], Cond::Atom(1));
    t.metric = Metric::MaximizeReward;
    let r = plan::solve(&t, &PlannerConfig::default());
    // cheap: retried until it works, costs only when it does: expected -1 vs -10.
    assert_eq!(r.plan, vec![1]);
    assert!((r.goal_probability - 1.0).abs() < 1e-12);
    let rep = plan::run_rounds(&t, &r.policy, 50, 100, 3);
    assert_eq!(rep.reached_goal, 50);
    assert!((rep.mean_reward + 1.0).abs() < 1e-12);
}

#[test]
fn rounds_match_the_goal_probability_and_repeat_with_the_seed() {
    let t = chain(0.8, true);
    let r = plan::solve(&t, &PlannerConfig::default());
    let a = plan::run_rounds(&t, &r.policy, 2000, 100, 11);
    let b = plan::run_rounds(&t, &r.policy, 2000, 100, 11);
    assert_eq!(a, b);
    let rate = a.reached_goal as f64 / 2000.0;
    assert!((rate - 0.512).abs() < 0.04, "{rate}");
    assert_eq!(a.reached_goal + a.dead_ends, 2000);
    assert_eq!(a.mean_turns, Some(3.0));
}

#[test]
fn a_turn_limit_stops_rounds() {
    let t = chain(0.1, false);
    let r = plan::solve(&t, &PlannerConfig::default());
    let rep = plan::run_rounds(&t, &r.policy, 200, 3, 1);
    // Three turns suffice only when all three tries succeed: 0.001.
    assert!(rep.reached_goal <= 2);
    assert_eq!(rep.turn_limit_hit + rep.reached_goal, 200);
}

#[test]
fn solve_from_plans_from_any_state() {
    let t = chain(0.8, true);
    let s = State::from_atoms(5, &[2]);
    let r = plan::solve_from(&t, &s, &PlannerConfig::default());
    assert!((r.goal_probability - 0.8).abs() < 1e-12);
    assert_eq!(r.plan, vec![2]);
}

#[test]
fn a_probabilistic_start_is_planned_for_as_a_whole() {
    let mut t = chain(0.8, true);
    t.init = vec![
        (0.5, State::from_atoms(5, &[0])),
        (0.5, State::from_atoms(5, &[2])),
    ];
    let r = plan::solve(&t, &PlannerConfig::default());
    assert!((r.goal_probability - (0.5 * 0.512 + 0.5 * 0.8)).abs() < 1e-12);
}

#[test]
fn the_policy_graph_prints_as_dot() {
    let t = chain(0.8, true);
    let r = plan::solve(&t, &PlannerConfig::default());
    let m = plan::model::Model::new(&t);
    let dot = plan::policy::to_dot(&m, &r.policy, &t.init, 100);
    assert!(dot.starts_with("digraph {"));
    assert!(dot.contains("(step s0) p=0.8"));
    assert!(dot.contains("(step s2) p=0.2"));
    assert!(dot.contains("(goal)"));
    // 3 steps, each with 2 outcomes
    assert_eq!(dot.matches(" -> ").count(), 6);
}

#[test]
fn determinise_and_replan_solves_blocks_and_estimates_its_probability() {
    let t = blocks();
    let c = PlannerConfig {
        algorithm: Algorithm::Replan,
        ..PlannerConfig::default()
    };
    let r = plan::solve(&t, &c);
    assert!(!r.exact);
    assert_eq!(r.goal_probability, 1.0);
    let names: Vec<&str> = r.plan.iter().map(|&a| t.actions[a].name.as_str()).collect();
    assert_eq!(
        names,
        [
            "(pick-up b a)",
            "(put-on b c)",
            "(pick-up-from-table a)",
            "(put-on a b)"
        ]
    );
    // Replanning is what the rounds need: the path alone leaves the policy when a pick-up fails.
    let mut planner = plan::Planner::new(&t, &c);
    let m = plan::model::Model::new(&t);
    let rep = plan::rounds::run_rounds_with(&m, 100, 100, 5, |s| {
        planner.act(s, &plan::Budget::unlimited())
    });
    assert_eq!(rep.reached_goal, 100);
}

#[test]
fn replanning_takes_the_gamble_that_lrtdp_avoids() {
    // The determinisation sees the shortcut's good outcome at cost 2 (1 / 0.5), cheaper
    // than the four sure steps: the known weakness of determinise-and-replan.
    let t = trap();
    let c = PlannerConfig {
        algorithm: Algorithm::Replan,
        ..PlannerConfig::default()
    };
    let r = plan::solve(&t, &c);
    assert_eq!(r.plan, vec![0]);
    assert!(
        (r.goal_probability - 0.5).abs() < 0.15,
        "{}",
        r.goal_probability
    );
}

/// `n` bits, each set or cleared at random by its action: 2^n states, and the goal (all set)
/// needs them all.
fn flip_bits(n: u32) -> Task {
    let names: Vec<String> = (0..n).map(|i| format!("b{i}")).collect();
    let refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let actions = (0..n)
        .map(|i| {
            act(
                &format!("flip b{i}"),
                Cond::True,
                Effect::Prob(vec![(0.5, Effect::Add(i)), (0.5, Effect::Del(i))]),
            )
        })
        .collect();
    let goal = and((0..n).map(Cond::Atom).collect());
    task(&refs, actions, &[], goal)
}

#[test]
fn the_time_limit_stops_a_search_that_cannot_finish() {
    // 20 bits, each set or cleared at random by its action: a million states, and the goal
    // (all set) needs them all. A blind LRTDP cannot label the start solved in 0.2 s.
    let t = flip_bits(20);
    for algorithm in [Algorithm::Lrtdp, Algorithm::Ilao] {
        let c = PlannerConfig {
            algorithm,
            heuristic: HeuristicKind::Zero,
            time_limit: Some(std::time::Duration::from_millis(200)),
            estimate_rounds: 20,
            fallback: false,
            ..PlannerConfig::default()
        };
        let r = plan::solve(&t, &c);
        assert!(!r.converged, "{algorithm:?}");
        assert!(!r.exact);
        assert!(r.estimated_from >= 1);
    }
}

#[test]
fn a_search_stopped_by_counted_work_gives_the_same_result_every_time() {
    // The million-state task of the test above, stopped by a budget of work (about a tenth of
    // a second of this project's machine) long before its 30 s time cap: every run reaches the
    // same states and values, whatever the machine's speed or load. A time budget does not.
    let t = flip_bits(20);
    for algorithm in [Algorithm::Lrtdp, Algorithm::Ilao] {
        let c = PlannerConfig {
            algorithm,
            heuristic: HeuristicKind::Zero,
            time_limit: Some(std::time::Duration::from_secs(30)),
            work_rate: Some(7e6),
            estimate_rounds: 20,
            fallback: false,
            ..PlannerConfig::default()
        };
        let runs: Vec<_> = (0..2)
            .map(|_| {
                plan::work::take_capped();
                let w0 = plan::work::done();
                let r = plan::solve(&t, &c);
                let spent = plan::work::done() - w0;
                assert!(
                    !plan::work::take_capped(),
                    "{algorithm:?}: the time cap bit"
                );
                (r, spent)
            })
            .collect();
        let (a, b) = (&runs[0].0, &runs[1].0);
        assert!(!a.converged, "{algorithm:?}");
        assert!(
            runs[0].1 >= 200_000_000,
            "{algorithm:?}: {} units",
            runs[0].1
        );
        assert_eq!(runs[0].1, runs[1].1, "{algorithm:?}: the work");
        assert_eq!(a.states, b.states, "{algorithm:?}");
        assert_eq!(a.value.to_bits(), b.value.to_bits(), "{algorithm:?}");
        assert_eq!(a.goal_probability, b.goal_probability, "{algorithm:?}");
        assert_eq!(a.plan, b.plan, "{algorithm:?}");
    }
}

/// `t` with action `a` forbidden in `s` (a negative condition, as a rollout's replanner adds).
fn forbidden(t: &Task, a: usize, s: &State) -> Task {
    let mut f = t.clone();
    let here = Cond::And(s.atoms().map(Cond::Atom).collect());
    let pre = std::mem::replace(&mut f.actions[a].precondition, Cond::True);
    f.actions[a].precondition = Cond::And(vec![pre, Cond::Not(Box::new(here))]);
    f
}

#[test]
fn a_shared_heuristic_cache_answers_a_task_with_a_forbidden_action_for_a_lookup() {
    let t = blocks();
    let s = t.init[0].1.clone();
    let f = forbidden(&t, 0, &s);
    let (mt, mf) = (plan::model::Model::new(&t), plan::model::Model::new(&f));
    let cache = plan::heuristic::Cache::new(HeuristicKind::Ff);
    let mut a = plan::heuristic::Relaxed::new(&mt, HeuristicKind::Ff);
    a.share(&cache);
    let ha = a.eval_cached(&s);
    assert_eq!(cache.len(), 1);
    // The forbidding condition is negative: the relaxation drops it, the value is the same.
    let mut b = plan::heuristic::Relaxed::new(&mf, HeuristicKind::Ff);
    assert_eq!(b.eval(&s), ha);
    b.share(&cache);
    let w = plan::work::done();
    assert_eq!(b.eval_cached(&s), ha);
    assert_eq!(
        plan::work::done() - w,
        plan::work::weight::CACHED,
        "a cached value costs a lookup, not an evaluation"
    );
    // Helpful actions come with the value once asked for, and then from the cache.
    let (mut h1, mut h2) = (Vec::new(), Vec::new());
    let v1 = b.eval_helpful(&s, &mut h1);
    let w = plan::work::done();
    let v2 = a.eval_helpful(&s, &mut h2);
    assert_eq!(plan::work::done() - w, plan::work::weight::CACHED);
    assert_eq!((v1, &h1), (v2, &h2));
    assert!(!h1.is_empty());
    // A cache of another kind is not used.
    let mut c = plan::heuristic::Relaxed::new(&mt, HeuristicKind::Max);
    c.share(&cache);
    assert_eq!(c.eval_cached(&s), 3.0);
    // Planners sharing one cache plan as planners without it.
    for config in configs() {
        let alone = plan::Planner::new(&f, &config).solve_starts(&f.init);
        let mut first = plan::Planner::new(&t, &config);
        let cache = plan::heuristic::Cache::new(config.heuristic);
        first.share_heuristic(&cache);
        first.solve_starts(&t.init);
        let mut second = plan::Planner::new(&f, &config);
        second.share_heuristic(&cache);
        let shared = second.solve_starts(&f.init);
        assert_eq!(
            (shared.plan, shared.goal_probability),
            (alone.plan, alone.goal_probability)
        );
    }
}

/// A planner that forbids an action where it surprised (`Planner::forbidding`, what a
/// rollout's replanners are) plans as a planner built for the task with the forbidding
/// condition written into the action's precondition, and the two models agree on every
/// state's applicable actions.
#[test]
fn a_planner_forbidding_an_action_plans_as_one_built_for_the_rewritten_task() {
    let t = blocks();
    // The first state on the plan's path with a choice: its action forbidden there.
    let m = plan::model::Model::new(&t);
    let path = plan::Planner::new(&t, &PlannerConfig::default())
        .solve_starts(&t.init)
        .plan;
    let mut s = t.init[0].1.clone();
    let mut acts = Vec::new();
    let mut first = usize::MAX;
    for &a in &path {
        m.applicable_actions(&s, &mut acts);
        if acts.len() > 1 {
            first = a;
            break;
        }
        s = m.outcomes(a, &s)[0].apply(&s);
    }
    assert_ne!(first, usize::MAX, "no choice on the plan's path");
    let mut configs = configs();
    configs.push(PlannerConfig {
        algorithm: Algorithm::Replan,
        ..PlannerConfig::default()
    });
    let f = forbidden(&t, first, &s);
    for config in configs {
        let rewritten = plan::Planner::new(&f, &config).solve_starts(&f.init);
        let mut base = plan::Planner::new(&t, &config);
        let derived = base.forbidding(&[(s.clone(), first)]).solve_starts(&t.init);
        assert_eq!(
            (&derived.plan, derived.goal_probability),
            (&rewritten.plan, rewritten.goal_probability),
            "{config:?}"
        );
        let unforbidden = plan::Planner::new(&t, &config).solve_starts(&t.init);
        assert_ne!(
            (&derived.plan, derived.goal_probability),
            (&unforbidden.plan, unforbidden.goal_probability),
            "{config:?}: nothing was forbidden"
        );
    }
    // Applicable actions, over the states a random walk meets.
    let (mf, mt) = (plan::model::Model::new(&f), plan::model::Model::new(&t));
    let md = mt.forbidding(&[(s.clone(), first)]);
    let mut rng = tsc::rng::seeded(3);
    let start = t.init[0].1.clone();
    let mut x = start.clone();
    let (mut a1, mut a2) = (Vec::new(), Vec::new());
    let mut forbidden_seen = 0;
    for _ in 0..500 {
        mf.applicable_actions(&x, &mut a1);
        md.applicable_actions(&x, &mut a2);
        assert_eq!(a1, a2);
        for a in 0..t.actions.len() {
            assert_eq!(mf.applicable(a, &x), md.applicable(a, &x));
        }
        if x == s {
            forbidden_seen += 1;
            assert!(!a2.contains(&(first as u32)));
        }
        if a1.is_empty() {
            x = start.clone();
            continue;
        }
        let a = a1[tsc::rng::below(&mut rng, a1.len() as u64) as usize] as usize;
        let outs = mf.outcomes(a, &x);
        x = outs[0].apply(&x);
    }
    assert!(forbidden_seen > 0, "the walk never met the forbidden state");
}

/// From `s0`: a gamble (0.1 to the goal, else to `s1`, from where `back` returns to `s0`;
/// each move costs 1) or a sure walk costing 15. Retrying the gamble costs 1.9 / 0.1 = 19 on
/// average; the all-outcomes determinisation sees it at 1 / 0.1 = 10.
fn gamble_or_walk() -> Task {
    let names = ["s0", "s1", "goal"];
    let actions = vec![
        act(
            "gamble",
            Cond::Atom(0),
            Effect::Prob(vec![
                (
                    0.1,
                    eff(vec![Effect::Del(0), Effect::Add(2), Effect::Reward(-1.0)]),
                ),
                (
                    0.9,
                    eff(vec![Effect::Del(0), Effect::Add(1), Effect::Reward(-1.0)]),
                ),
            ]),
        ),
        act(
            "back",
            Cond::Atom(1),
            eff(vec![Effect::Del(1), Effect::Add(0), Effect::Reward(-1.0)]),
        ),
        act(
            "walk",
            Cond::Atom(0),
            eff(vec![Effect::Del(0), Effect::Add(2), Effect::Reward(-15.0)]),
        ),
    ];
    let mut t = task(&names, actions, &[0], Cond::Atom(2));
    t.metric = Metric::MaximizeReward;
    t
}

#[test]
fn an_unsolved_state_is_searched_before_the_replanner_gambles_there() {
    let t = gamble_or_walk();
    let s0 = t.init[0].1.clone();
    let budget = || plan::Budget::counted(Some(std::time::Duration::from_secs(5)), 1e9);
    // The replanner alone, in a state no search has labelled: the determinisation's gamble.
    let mut replanning = plan::Planner::new(&t, &PlannerConfig::default());
    assert_eq!(replanning.act(&s0, &budget()), Some(0));
    // Searched there first: the walk, as the converged search (and `solve`) chooses.
    let c = PlannerConfig {
        search_unsolved: true,
        ..PlannerConfig::default()
    };
    let mut searching = plan::Planner::new(&t, &c);
    assert_eq!(searching.act(&s0, &budget()), Some(2));
    assert_eq!(plan::solve(&t, &c).plan, vec![2]);
}

#[test]
fn a_search_from_an_unsolved_state_that_cannot_converge_is_not_tried_again() {
    // The million-state task above, blind: no search labels a state solved in the budget.
    let t = flip_bits(20);
    let c = PlannerConfig {
        heuristic: HeuristicKind::Zero,
        search_unsolved: true,
        ..PlannerConfig::default()
    };
    let mut planner = plan::Planner::new(&t, &c);
    let whole = plan::Budget::counted(Some(std::time::Duration::from_secs(30)), 1e9);
    let budget = || whole.slice(std::time::Duration::from_millis(20));
    let s0 = t.init[0].1.clone();
    let w0 = plan::work::done();
    let a = planner.act(&s0, &budget());
    let w1 = plan::work::done();
    // The first unsolved state: half of its 2e7 units searched, then the replanner's path.
    assert!(a.is_some());
    assert!(w1 - w0 >= 9_000_000, "{}", w1 - w0);
    // The next one (a bit set, as the path expects): the replanner at once, no second search,
    // in this planner or one derived from it.
    let mut s1 = s0.clone();
    s1.set(a.unwrap_or(0) as u32, true);
    let mut derived = planner.forbidding(&[]);
    let w2 = plan::work::done();
    assert!(derived.act(&s1, &budget()).is_some());
    assert!(planner.act(&s1, &budget()).is_some());
    let w3 = plan::work::done();
    assert!(w3 - w2 < 9_000_000, "{}", w3 - w2);
}
