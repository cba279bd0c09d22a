//! Option lists: reading them, running them open-loop, success rates (toy corridor).

mod common;

use common::Corridor;
use tsc::diag::{render_plain, SourceMap};
use tsc::discover::{Ended, DEFAULT_STEP_CAP};
use tsc::execute;
use tsc::rng;
use tsc::sim::Env;

const PLAN: &str = "\
# to the lever, flip it, through the door, up the ladder, to the end
(go_right, interact)
(interact, {})
go_right_until_go_up   # the ident form
(go_up, { })
(go_right, {})
";

fn parse(env: &Corridor, text: &str) -> Result<execute::OptionList, String> {
    let mut map = SourceMap::new();
    let f = map.add("plan.options", text);
    execute::parse_option_list(&map, f, env.primitives()).map_err(|d| render_plain(&map, &d))
}

#[test]
fn an_option_list_reads_both_notations_and_comments() {
    let env = Corridor::new(0.8);
    let list = parse(&env, PLAN).unwrap();
    let labels: Vec<String> = list
        .options
        .iter()
        .map(|o| o.label(env.primitives()))
        .collect();
    assert_eq!(
        labels,
        [
            "(go_right, interact)",
            "(interact, {})",
            "(go_right, go_up)",
            "(go_up, {})",
            "(go_right, {})"
        ]
    );
    assert_eq!(&PLAN[list.spans[2].clone()], "go_right_until_go_up");
}

#[test]
fn a_bad_option_list_gets_every_error_with_its_place() {
    let env = Corridor::new(0.8);
    let err = parse(
        &env,
        "(go_right, interact)\n(go_rigth, {})\n(go_up go_down)\n(jump, intract)\n",
    )
    .unwrap_err();
    assert!(err.contains("unknown primitive `go_rigth`"), "{err}");
    assert!(err.contains("plan.options:2:2"), "{err}");
    assert!(err.contains("did you mean `go_right`?"), "{err}");
    assert!(err.contains("`(go_up go_down)` is not an option"), "{err}");
    assert!(err.contains("plan.options:3:1"), "{err}");
    assert!(err.contains("unknown primitive `jump`"), "{err}");
    assert!(err.contains("did you mean `interact`?"), "{err}");
    assert!(err.contains("plan.options:4:8"), "{err}");
    assert_eq!(err.matches("error[").count(), 4, "{err}");
}

#[test]
fn the_plan_reaches_the_goal_when_the_flip_succeeds() {
    let env = Corridor::new(1.0);
    let list = parse(&env, PLAN).unwrap();
    let mut r = rng::seeded(0);
    let mut s = env.reset(&mut r);
    let report = execute::run_open_loop(&env, &list.options, &mut s, &mut r, DEFAULT_STEP_CAP);
    assert!(report.goal && report.broke_at.is_none(), "{report:?}");
    assert_eq!(report.executed.len(), 5);
    assert_eq!(
        report.steps,
        report
            .executed
            .iter()
            .map(|e| e.execution.steps)
            .sum::<usize>()
    );
}

#[test]
fn a_failed_flip_breaks_the_plan_where_the_door_stops_it() {
    let env = Corridor::new(0.0);
    let list = parse(&env, PLAN).unwrap();
    let mut r = rng::seeded(0);
    let mut s = env.reset(&mut r);
    let report = execute::run_open_loop(&env, &list.options, &mut s, &mut r, DEFAULT_STEP_CAP);
    // the closed door stops the walk at cell 4, where go_up cannot start
    assert_eq!(report.broke_at, Some(3));
    assert_eq!(report.executed[3].execution.ended, Ended::CannotStart);
    assert!(!report.goal);
    assert_eq!(s.x, 4);
}

#[test]
fn the_success_rate_follows_the_flip_probability() {
    let list = parse(&Corridor::new(0.8), PLAN).unwrap();
    let r = execute::success_rate(&Corridor::new(0.8), &list.options, 1000, 7, 100);
    // 0.8 over 1000 runs: the standard deviation is about 0.0126
    assert!((0.76..=0.84).contains(&r.rate()), "{r:?}");
    assert_eq!(r.broke_at, vec![(3, r.runs - r.successes)]);
    let sure = execute::success_rate(&Corridor::new(1.0), &list.options, 1000, 7, 100);
    assert_eq!(sure.successes, 1000);
    // seeded: the same again
    assert_eq!(
        execute::success_rate(&Corridor::new(0.8), &list.options, 1000, 7, 100),
        r
    );
}

#[test]
fn a_closed_loop_policy_retries_a_failed_flip() {
    use tsc::discover::Opt;
    use tsc::execute::Stop;
    // flip until the lever is down (the door open), then go: closed loop recovers from the
    // failed flips that break the open-loop plan
    let env = Corridor::new(0.5);
    let p = env.primitives();
    let by = |a: &str, b: Option<&str>| Opt::from_names(p, a, b).unwrap();
    let mut wins = 0;
    let mut r = rng::seeded(3);
    for _ in 0..200 {
        let mut s = env.reset(&mut r);
        let report = execute::run_closed_loop(&env, &mut s, &mut r, 100, 50, |obs| {
            let (x, y, lever) = (obs[0], obs[1], obs[2]);
            Some(if y == 1.0 {
                by("go_right", None)
            } else if x == 0.7 {
                by("go_up", None)
            } else if lever > 0.5 && x == 0.2 {
                by("interact", None)
            } else if lever > 0.5 {
                by("go_right", Some("interact"))
            } else {
                by("go_right", Some("go_up"))
            })
        });
        assert_eq!(report.stop == Stop::Goal, report.goal);
        wins += usize::from(report.goal);
    }
    assert_eq!(wins, 200);
    // a policy that stops at once runs nothing
    let mut s = env.reset(&mut r);
    let report = execute::run_closed_loop(&env, &mut s, &mut r, 100, 50, |_| None);
    assert_eq!((report.stop, report.executed.len()), (Stop::PolicyDone, 0));
    // the option budget: walking between the closed door and the wall never ends
    let mut s = env.reset(&mut r);
    let mut n = 0;
    let report = execute::run_closed_loop(&env, &mut s, &mut r, 100, 3, |_| {
        n += 1;
        Some(by(if n % 2 == 1 { "go_right" } else { "go_left" }, None))
    });
    assert_eq!((report.stop, report.executed.len()), (Stop::Budget, 3));
    assert_eq!(s.x, 4);
}
