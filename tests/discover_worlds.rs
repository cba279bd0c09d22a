//! Discovery and exploration on every shipped world (`examples/*.tw`): what must hold in any
//! world, not only the paper's.

use tsc::diag::render_plain;
use tsc::discover::{self, DiscoverConfig, Ended, Opt};
use tsc::explore::{self, ExploreConfig};
use tsc::rng;
use tsc::sim::{Env, Simulator};

fn worlds() -> Vec<std::path::PathBuf> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "tw"))
        .collect();
    v.sort();
    assert!(!v.is_empty());
    v
}

#[test]
fn every_world_yields_options_that_explore_and_read_back() {
    for path in worlds() {
        let name = path.display().to_string();
        let sim = match tsc::world::load_path(&path) {
            Ok((w, _)) => Simulator::new(w),
            Err((map, d)) => panic!("{name}:\n{}", render_plain(&map, &d)),
        };
        let prims = sim.primitives();
        let config = DiscoverConfig {
            episodes: 20,
            ..DiscoverConfig::default()
        };
        let d = discover::discover(&sim, &config, &mut rng::seeded(1));
        let opts = d.opts();
        assert!(!opts.is_empty(), "{name}");
        // sorted, unique, well formed
        assert!(opts.windows(2).all(|w| w[0] < w[1]), "{name}");
        for o in &opts {
            let p = &prims[o.primitive];
            if p.once {
                assert_eq!(o.until, None, "{name}: {}", o.label(prims));
            }
            if let Some(t) = o.until {
                assert!(
                    t != o.primitive && Some(t) != p.reverse,
                    "{name}: {}",
                    o.label(prims)
                );
            }
            let label = o.label(prims);
            let (a, b) = discover::split_label(&label).unwrap();
            assert_eq!(Opt::from_names(prims, a, b).unwrap(), *o);
        }
        assert!(d.steps <= (config.episodes * config.steps) as u64, "{name}");
        assert_eq!(
            d.dead_ends, 0,
            "{name}: a state with no primitive available"
        );

        // exploration: each chosen option could start, and ran
        let e = explore::explore(
            &sim,
            &opts,
            &ExploreConfig {
                episodes: 3,
                options_per_episode: 150,
                ..ExploreConfig::default()
            },
            &mut rng::seeded(2),
        );
        assert_eq!(e.starts.len(), 3, "{name}");
        for (t, i) in e.transitions.iter().zip(&e.initiation) {
            assert!(i.can_start >> t.option & 1 == 1, "{name}");
            assert!(t.reward <= -1.0, "{name}");
        }
        let dir = std::env::temp_dir().join(format!(
            "tsc-worlds-{}-{}",
            std::process::id(),
            path.file_stem().unwrap().to_string_lossy()
        ));
        explore::write_dir(&e, &dir).unwrap();
        // The full states are diagnostics, never written: all else reads back as it was.
        let mut e = e;
        e.hidden = Default::default();
        assert_eq!(explore::read_dir(&dir).unwrap(), e, "{name}");
        let _ = std::fs::remove_dir_all(&dir);

        // from a start state an option either cannot start (no step) or runs and says why
        let mut g = rng::seeded(3);
        for o in &opts {
            let mut s = sim.reset(&mut g);
            let could = discover::can_start(&sim, *o, &s);
            let r = discover::execute(&sim, *o, &mut s, &mut g, 1000);
            assert_eq!(
                r.ended == Ended::CannotStart,
                !could,
                "{name}: {}",
                o.label(prims)
            );
            assert_eq!(r.steps == 0, !could, "{name}: {}", o.label(prims));
        }
    }
}
