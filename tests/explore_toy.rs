//! Experience collection, change masks and the on-disk format, on the toy corridor.

mod common;

use common::{Corridor, INTERACT, LEFT, RIGHT};
use std::path::{Path, PathBuf};
use tsc::discover::{self, DiscoverConfig, Opt};
use tsc::explore::{self, Experience, ExploreConfig, InitiationSample, Transition};
use tsc::rng;
use tsc::sim::Env;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tsc-explore-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn corridor_experience(seed: u64, episodes: usize, per: usize) -> (Corridor, Vec<Opt>, Experience) {
    let env = Corridor::new(0.8);
    let opts = discover::discover(&env, &DiscoverConfig::default(), &mut rng::seeded(0)).opts();
    let config = ExploreConfig {
        episodes,
        options_per_episode: per,
        ..ExploreConfig::default()
    };
    let mut exp = explore::explore(&env, &opts, &config, &mut rng::seeded(seed));
    exp.world = "corridor".into();
    exp.seed = seed;
    (env, opts, exp)
}

#[test]
fn transitions_and_initiation_agree() {
    let (env, opts, exp) = corridor_experience(1, 5, 200);
    assert_eq!(exp.options.len(), 11);
    assert_eq!(exp.starts.len(), 5);
    assert_eq!(exp.variables, env.variables());
    assert_eq!(exp.transitions.len(), 1000);
    assert_eq!(exp.initiation.len(), 1000);
    for (k, t) in exp.transitions.iter().enumerate() {
        let init = &exp.initiation[k];
        assert_eq!((init.episode, init.step), (t.episode, t.step));
        assert_eq!(init.state, t.state);
        // the option chosen could start
        assert!(init.can_start >> t.option & 1 == 1);
        // what can start after is what the next sample of the episode says
        if let Some(next) = exp.initiation.get(k + 1) {
            if next.episode == t.episode {
                assert_eq!(next.can_start, t.next_can_start);
                assert_eq!(next.state, t.next_state);
            }
        }
        assert!(t.reward <= -1.0 && t.reward.fract() == 0.0);
        assert_eq!(t.mask.len(), 3);
        let opt = opts[t.option];
        if opt.primitive == INTERACT {
            // interacting moves nobody, and takes one step
            assert!(!t.mask[0] && !t.mask[1]);
            assert_eq!(t.reward, -1.0);
        }
        if opt.primitive == LEFT || opt.primitive == RIGHT {
            assert!(t.mask[0] && !t.mask[1] && !t.mask[2], "{t:?}");
        }
        assert_eq!(t.goal, t.next_state[1] == 1.0 && t.next_state[0] == 0.9);
    }
    // each episode starts at step 0 from its recorded start
    for (e, s) in exp.starts.iter().enumerate() {
        let first = exp
            .initiation
            .iter()
            .find(|i| i.episode as usize == e)
            .unwrap();
        assert_eq!((first.step, &first.state), (0, s));
    }
}

#[test]
fn the_change_tolerance_is_relative_to_the_observed_range() {
    let (_, _, mut exp) = corridor_experience(2, 3, 300);
    // a failed flip redraws the angle inside the same range: under a tolerance of 1 (the
    // whole range) no angle change counts; with 0, every redraw counts
    explore::change_masks(&mut exp, 1.0);
    assert!(exp.transitions.iter().all(|t| !t.mask[2]));
    explore::change_masks(&mut exp, 0.0);
    let exact = exp.transitions.iter().filter(|t| t.mask[2]).count();
    let interacts = exp
        .transitions
        .iter()
        .filter(|t| exp.options[t.option] == "(interact, {})")
        .count();
    assert!(interacts > 0);
    assert_eq!(exact, interacts);
    // at 0.5 of the range a successful flip (up to down) still counts
    explore::change_masks(&mut exp, 0.5);
    for t in &exp.transitions {
        let flipped = (t.state[2] > 0.5) != (t.next_state[2] > 0.5);
        assert_eq!(t.mask[2], flipped, "{t:?}");
    }
}

#[test]
fn same_seed_same_files() {
    let (_, _, a) = corridor_experience(3, 4, 100);
    let (_, _, b) = corridor_experience(3, 4, 100);
    assert_eq!(a, b);
    let (da, db) = (tmp("same-a"), tmp("same-b"));
    explore::write_dir(&a, &da).unwrap();
    explore::write_dir(&b, &db).unwrap();
    for f in [
        "run.json",
        "transitions.csv",
        "initiation.csv",
        "starts.csv",
    ] {
        assert_eq!(
            std::fs::read(da.join(f)).unwrap(),
            std::fs::read(db.join(f)).unwrap(),
            "{f}"
        );
    }
    let _ = std::fs::remove_dir_all(da);
    let _ = std::fs::remove_dir_all(db);
}

/// An experience with awkward reals, to check the round trip bit by bit.
fn awkward() -> Experience {
    let reals = [
        0.1 + 0.2,
        -0.0,
        1e-300,
        f64::MIN_POSITIVE / 3.0,
        1.7976931348623157e308,
        -123456.789e-7,
        f64::INFINITY,
        f64::NAN,
    ];
    let state = |k: usize| vec![reals[k % 8], reals[(k + 3) % 8], reals[(k + 5) % 8]];
    Experience {
        world: "weird \"world\", quoted.tw".into(),
        seed: u64::MAX,
        variables: vec!["a".into(), "b,c".into(), "d\"e".into()],
        options: vec!["(go_up, {})".into(), "(go_left, go_up)".into()],
        transitions: (0..16)
            .map(|k| Transition {
                episode: (k / 8) as u32,
                step: (k % 8) as u32,
                state: state(k),
                option: k % 2,
                reward: -(k as f64) - 0.5,
                next_state: state(k + 1),
                mask: vec![k % 2 == 0, k % 3 == 0, true],
                goal: k % 5 == 0,
                next_can_start: (k % 4) as u64,
            })
            .collect(),
        initiation: (0..16)
            .map(|k| InitiationSample {
                episode: (k / 8) as u32,
                step: (k % 8) as u32,
                state: state(k + 2),
                can_start: (k % 4) as u64,
            })
            .collect(),
        starts: vec![state(0), state(4)],
        hidden: Default::default(),
    }
}

fn bits(e: &Experience) -> Vec<u64> {
    let mut v = Vec::new();
    for t in &e.transitions {
        v.extend(t.state.iter().chain(&t.next_state).map(|x| x.to_bits()));
        v.push(t.reward.to_bits());
    }
    for i in &e.initiation {
        v.extend(i.state.iter().map(|x| x.to_bits()));
    }
    for s in &e.starts {
        v.extend(s.iter().map(|x| x.to_bits()));
    }
    v
}

#[test]
fn reading_back_gives_the_same_experience_bit_for_bit() {
    let e = awkward();
    let dir = tmp("awkward");
    explore::write_dir(&e, &dir).unwrap();
    let back = explore::read_dir(&dir).unwrap();
    assert_eq!(bits(&back), bits(&e));
    // everything but the NaNs compares equal as values too
    let strip = |mut x: Experience| {
        for t in &mut x.transitions {
            t.state.clear();
            t.next_state.clear();
        }
        for i in &mut x.initiation {
            i.state.clear();
        }
        x.starts.clear();
        x
    };
    assert_eq!(strip(back), strip(e));
    let _ = std::fs::remove_dir_all(dir);

    let (_, _, real) = corridor_experience(4, 3, 100);
    let dir = tmp("real");
    explore::write_dir(&real, &dir).unwrap();
    assert_eq!(explore::read_dir(&dir).unwrap(), real);
    let _ = std::fs::remove_dir_all(dir);
}

fn written(name: &str) -> PathBuf {
    let (_, _, e) = corridor_experience(5, 2, 50);
    let dir = tmp(name);
    explore::write_dir(&e, &dir).unwrap();
    dir
}

fn edit(path: &Path, f: impl FnOnce(String) -> String) {
    let text = std::fs::read_to_string(path).unwrap();
    std::fs::write(path, f(text)).unwrap();
}

#[test]
fn a_truncated_file_names_the_file_and_the_line() {
    let dir = written("truncated");
    let path = dir.join("transitions.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let cut = text.len() * 2 / 3;
    std::fs::write(&path, &text[..cut]).unwrap();
    let line = text[..cut].matches('\n').count() as u32 + 1;
    let err = explore::read_dir(&dir).unwrap_err();
    assert_eq!(err.path, path);
    assert_eq!(err.line, Some(line));
    let shown = err.to_string();
    assert!(
        shown.contains("transitions.csv:") && shown.contains("no line end"),
        "{shown}"
    );

    // cut exactly at a line end: the row count gives it away
    let at = text[..cut].rfind('\n').unwrap() + 1;
    std::fs::write(&path, &text[..at]).unwrap();
    let err = explore::read_dir(&dir).unwrap_err();
    assert!(err.message.contains("rows"), "{err}");
    assert_eq!(err.line, Some(line - 1));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn an_edited_file_names_the_file_the_line_and_the_column() {
    let dir = written("edited");
    let path = dir.join("initiation.csv");
    // the third row's first state variable becomes text
    edit(&path, |t| {
        let mut lines: Vec<String> = t.lines().map(str::to_string).collect();
        let mut f: Vec<String> = lines[3].split(',').map(str::to_string).collect();
        f[2] = "zero".into();
        lines[3] = f.join(",");
        lines.join("\n") + "\n"
    });
    let err = explore::read_dir(&dir).unwrap_err();
    assert_eq!(err.path, path);
    assert_eq!(err.line, Some(4));
    let col = std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .nth(3)
        .unwrap()
        .find("zero")
        .unwrap() as u32
        + 1;
    assert_eq!(err.column, Some(col));
    assert!(err.message.contains("`zero` is not a number"), "{err}");

    // a mask that is not 0 or 1, in the other table
    let dir = written("edited-mask");
    let path = dir.join("transitions.csv");
    edit(&path, |t| {
        let mut lines: Vec<String> = t.lines().map(str::to_string).collect();
        let header: Vec<&str> = lines[0].split(',').collect();
        let k = header.iter().position(|h| *h == "changed_x").unwrap();
        let mut f: Vec<String> = lines[2].split(',').map(str::to_string).collect();
        f[k] = "2".into();
        lines[2] = f.join(",");
        lines.join("\n") + "\n"
    });
    let err = explore::read_dir(&dir).unwrap_err();
    assert_eq!((err.path.clone(), err.line), (path, Some(3)));
    assert!(err.message.contains("not `0` or `1`"), "{err}");

    // a renamed column in a header
    let path = dir.join("starts.csv");
    edit(&path, |t| t.replacen("lever", "lover", 1));
    std::fs::write(
        dir.join("transitions.csv"),
        std::fs::read_to_string(written("edited-clean").join("transitions.csv")).unwrap(),
    )
    .unwrap();
    let err = explore::read_dir(&dir).unwrap_err();
    assert_eq!((err.path.clone(), err.line), (path, Some(1)));
    assert!(err.message.contains("`lover`"), "{err}");
    for d in ["edited", "edited-mask", "edited-clean"] {
        let _ = std::fs::remove_dir_all(tmp(d));
    }
}

#[test]
fn a_broken_run_description_is_reported() {
    let dir = written("run-json");
    edit(&dir.join("run.json"), |t| {
        t.replacen("\"seed\"", "\"seed\" 1,", 1)
    });
    let err = explore::read_dir(&dir).unwrap_err();
    assert!(
        err.path.ends_with("run.json") && err.line.is_some(),
        "{err}"
    );
    let missing = tmp("missing");
    let err = explore::read_dir(&missing).unwrap_err();
    assert!(err.to_string().contains("cannot read"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_options_of_an_experience_read_back_as_options() {
    let (env, opts, exp) = corridor_experience(6, 1, 10);
    assert_eq!(explore::options_of(&exp, env.primitives()).unwrap(), opts);
}

#[test]
fn no_edit_of_the_files_makes_the_reader_panic() {
    let (_, _, e) = corridor_experience(7, 2, 30);
    let clean = tmp("mutate-clean");
    explore::write_dir(&e, &clean).unwrap();
    let files = [
        "run.json",
        "transitions.csv",
        "initiation.csv",
        "starts.csv",
    ];
    let texts: Vec<Vec<u8>> = files
        .iter()
        .map(|f| std::fs::read(clean.join(f)).unwrap())
        .collect();
    let dir = tmp("mutate");
    std::fs::create_dir_all(&dir).unwrap();
    let pieces: [&[u8]; 8] = [
        b"\"",
        b",",
        b"\n",
        "é".as_bytes(),
        b"-",
        b"1e999",
        b"\"\"x",
        &[0xff],
    ];
    let mut r = rng::seeded(11);
    let mut errors = 0;
    for _ in 0..400 {
        for (f, t) in files.iter().zip(&texts) {
            std::fs::write(dir.join(f), t).unwrap();
        }
        let k = rng::below(&mut r, files.len() as u64) as usize;
        let mut t = texts[k].clone();
        for _ in 0..=rng::below(&mut r, 3) {
            let at = rng::below(&mut r, t.len() as u64 + 1) as usize;
            match rng::below(&mut r, 3) {
                0 => t.truncate(at),
                1 => {
                    let end = (at + 1 + rng::below(&mut r, 8) as usize).min(t.len());
                    t.drain(at..end);
                }
                _ => {
                    let p = pieces[rng::below(&mut r, pieces.len() as u64) as usize];
                    t.splice(at..at, p.iter().copied());
                }
            }
        }
        std::fs::write(dir.join(files[k]), &t).unwrap();
        let got = std::panic::catch_unwind(|| explore::read_dir(&dir));
        match got {
            Ok(Err(err)) => {
                errors += 1;
                // an edit of the run description may show in the tables it describes
                assert!(
                    err.path.ends_with(files[k]) || k == 0,
                    "{err} (edited {})",
                    files[k]
                );
                let mut map = tsc::diag::SourceMap::new();
                let d = err.to_diagnostic(&mut map);
                let _ = tsc::diag::render_plain(&map, &[d]);
            }
            Ok(Ok(_)) => {}
            Err(_) => panic!("the reader panicked on an edit of {}", files[k]),
        }
    }
    assert!(errors > 300, "{errors}");
    let _ = std::fs::remove_dir_all(dir);
    let _ = std::fs::remove_dir_all(clean);
}

/// While no run reaches the goal, exploration goes on in batches of the same budget (fresh
/// streams), up to the limit: one episode of 30 options seldom reaches the corridor's goal,
/// and the batches stop at the first that does. Episodes are numbered on across batches, the
/// same seed gives the same experience, and a world whose goal no run reaches gets exactly
/// the limit.
#[test]
fn exploration_goes_on_in_batches_until_a_run_reaches_the_goal() {
    let env = Corridor::new(0.8);
    let opts = discover::discover(&env, &DiscoverConfig::default(), &mut rng::seeded(0)).opts();
    let config = ExploreConfig {
        episodes: 1,
        options_per_episode: 30,
        ..ExploreConfig::default()
    };
    let mut batches_used = Vec::new();
    for seed in 0..20 {
        let exp = explore::explore_until_goal(&env, &opts, &config, 200, seed);
        let goals: Vec<&Transition> = exp.transitions.iter().filter(|t| t.goal).collect();
        assert!(!goals.is_empty(), "seed {seed}: 200 batches and no goal");
        let batches = exp.starts.len();
        // Only the last batch (its one episode) reached the goal.
        assert!(goals.iter().all(|t| t.episode as usize == batches - 1));
        for (i, t) in exp.transitions.iter().enumerate().skip(1) {
            assert!(t.episode >= exp.transitions[i - 1].episode);
        }
        assert_eq!(
            exp,
            explore::explore_until_goal(&env, &opts, &config, 200, seed)
        );
        batches_used.push(batches);
    }
    assert!(
        batches_used.iter().any(|&b| b > 1),
        "one episode of 30 options reached the goal on every seed: {batches_used:?}"
    );
    // A limit of one batch is plain exploration.
    let one = explore::explore_until_goal(&env, &opts, &config, 1, 3);
    assert_eq!(
        one,
        explore::explore(&env, &opts, &config, &mut rng::seeded(3))
    );
}
