//! Novelty-seeking exploration: return to a rarely seen state, then explore from it.
//!
//! Uniform choice among the options that can start is a random walk over their outcomes; where
//! the goal lies at the end of a long chain of options each of which the walk picks with a
//! small probability, the walk does not get there in any budget that is spent (on the stock
//! Treasure Game map, 40 walks of 200,000 options never pick up the gold, while a breadth-first
//! search over option outcomes does in 33 options: `tests/explore_stock.rs`). This strategy
//! follows Go-Explore (Ecoffet et al., 2021): an archive of *cells* (observed states on a
//! coarse grid) with how often each was entered and one of the states that entered it; every `segment` options the run returns to
//! an archived state, chosen with weight `1 / sqrt(1 + entries)`, and goes on with uniform
//! choices from there. The world is not asked for anything new: returning is restoring a
//! state the run itself reached.
//!
//! - **Cells**: variable `i` of the observed vector falls in bin `floor((v − loᵢ) / wᵢ)`, with
//!   `loᵢ` and `wᵢ = spanᵢ / bins` frozen after the first episode, which is a plain random
//!   walk (as [`super::explore`] runs it). A variable that did not move there gets a bin per
//!   distinct value (`wᵢ` = 1e-9). No unit of the world is needed.
//! - **What is recorded** is what [`super::explore`] records: every option execution is a real
//!   transition from the state it started in. Episodes still start with a reset, and only
//!   those first states are `starts` (the start distribution); after a return, the episode's
//!   next rows start from the restored state.
//! - Same seed, same experience.
//!
//! `tsc compile` and `tsc explore` (`--strategy auto`, the default) run it when uniform choice
//! ([`super::explore_until_goal`]) reached the goal in none of its batches; its experience then
//! replaces the uniform one ([`crate::abstraction::pipeline::explore_by`]). On the stock map
//! (with the stock game's jump, which also starts in mid-air) it holds the gold on 4 of 5
//! seeds at 40 × 1000 options (uniform choice: 0 of 5) but reaches the goal on none; in
//! batches with one archive ([`explore_novelty_until_goal`]) it first reaches the goal in
//! episodes 43–77 on 5 of 5 seeds (`tests/explore_stock.rs`).

use super::collect::{can_start_set, empty, step_uniform};
use super::{Experience, ExploreConfig};
use crate::discover::Opt;
use crate::rng::{self, Rng};
use crate::sim::Env;
use std::collections::HashMap;

/// The rules of novelty-seeking exploration (the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct NoveltyConfig {
    /// Option executions between two returns.
    pub segment: usize,
    /// Bins of a variable's range over the first episode.
    pub bins: f64,
}

impl Default for NoveltyConfig {
    fn default() -> Self {
        Self {
            segment: 20,
            bins: 24.0,
        }
    }
}

/// The grid of cells, fixed after the first episode.
struct Grid {
    lo: Vec<f64>,
    width: Vec<f64>,
}

impl Grid {
    fn new(states: &[Vec<f64>], n: usize, bins: f64) -> Self {
        let mut lo = vec![f64::INFINITY; n];
        let mut hi = vec![f64::NEG_INFINITY; n];
        for s in states {
            for (i, &v) in s.iter().enumerate().take(n) {
                if v.is_finite() {
                    lo[i] = lo[i].min(v);
                    hi[i] = hi[i].max(v);
                }
            }
        }
        let width = (0..n)
            .map(|i| {
                let span = hi[i] - lo[i];
                if span.is_finite() && span > 0.0 {
                    span / bins.max(1.0)
                } else {
                    1e-9
                }
            })
            .collect();
        let lo = lo
            .into_iter()
            .map(|l| if l.is_finite() { l } else { 0.0 })
            .collect();
        Grid { lo, width }
    }

    fn cell(&self, obs: &[f64]) -> Vec<i64> {
        obs.iter()
            .zip(self.lo.iter().zip(&self.width))
            .map(|(&v, (&lo, &w))| {
                if v.is_finite() {
                    ((v - lo) / w).floor() as i64
                } else {
                    i64::MIN
                }
            })
            .collect()
    }
}

/// An archive of cells: a state that reached each, and how often each was entered. Kept in
/// the order cells were first seen, so that choices depend on the seed only.
struct Archive<S> {
    index: HashMap<Vec<i64>, usize>,
    cells: Vec<(S, u64)>,
}

impl<S: Clone> Archive<S> {
    /// Counts an entry; the cell keeps one of the states that entered it, each with the same
    /// chance (reservoir sampling), so that returns start from the cell's whole extent.
    fn enter(&mut self, cell: Vec<i64>, state: &S, rng: &mut Rng) {
        match self.index.get(&cell) {
            Some(&i) => {
                let c = &mut self.cells[i];
                c.1 += 1;
                if rng::below(rng, c.1) == 0 {
                    c.0 = state.clone();
                }
            }
            None => {
                self.index.insert(cell, self.cells.len());
                self.cells.push((state.clone(), 1));
            }
        }
    }

    /// A cell drawn with weight 1 / sqrt(1 + entries).
    fn choose(&self, rng: &mut Rng) -> Option<&S> {
        let w = |n: u64| 1.0 / (1.0 + n as f64).sqrt();
        let total: f64 = self.cells.iter().map(|c| w(c.1)).sum();
        if self.cells.is_empty() || total <= 0.0 {
            return None;
        }
        let mut r = rng::unit(rng) * total;
        for (s, n) in &self.cells {
            r -= w(*n);
            if r < 0.0 {
                return Some(s);
            }
        }
        self.cells.last().map(|c| &c.0)
    }
}

/// Exploration like [`super::explore`] (same budget, same records), with returns to rarely
/// seen states (module docs).
pub fn explore_novelty<E: Env>(
    env: &E,
    options: &[Opt],
    config: &ExploreConfig,
    novelty: &NoveltyConfig,
    rng: &mut Rng,
) -> Experience {
    explore_novelty_until_goal(env, options, config, novelty, 1, rng)
}

/// [`explore_novelty`] in batches of `config.episodes` episodes, one archive throughout: up
/// to `batches` batches, stopping at the end of the batch after the first in which a run
/// reached the world's goal (so that the goal's neighbourhood is explored for a whole batch,
/// not left at its first transition). On the stock map, the first goal comes in episodes
/// 43–77 of 1000 options each (seeds 0–4; `tests/explore_stock.rs`).
pub fn explore_novelty_until_goal<E: Env>(
    env: &E,
    options: &[Opt],
    config: &ExploreConfig,
    novelty: &NoveltyConfig,
    batches: usize,
    rng: &mut Rng,
) -> Experience {
    explore_novelty_until_goals(env, options, config, novelty, batches, 1, rng)
}

/// [`explore_novelty_until_goal`], the batch that counts being the one in which the runs
/// that reached the goal come to `goal_runs` (1: the first); the same draws up to there.
pub fn explore_novelty_until_goals<E: Env>(
    env: &E,
    options: &[Opt],
    config: &ExploreConfig,
    novelty: &NoveltyConfig,
    batches: usize,
    goal_runs: usize,
    rng: &mut Rng,
) -> Experience {
    let batches = batches.max(1);
    let goal_runs = goal_runs.max(1);
    let mut goals = 0usize;
    let options = &options[..options.len().min(super::MAX_OPTIONS)];
    let n = env.variables().len();
    let mut exp = empty(env, options, config);
    let mut grid: Option<Grid> = None;
    let mut archive: Archive<E::State> = Archive {
        index: HashMap::new(),
        cells: Vec::new(),
    };
    // states of the first episode, archived once the grid is fixed
    let mut first: Vec<(Vec<f64>, E::State)> = Vec::new();
    let segment = novelty.segment.max(1);
    let mut obs = Vec::new();
    // With one batch, the episodes run whatever happens; with more, the run stops at the end
    // of the batch after the one that first reached the goal.
    let mut goal_batch: Option<usize> = None;
    for episode in 0..config.episodes.saturating_mul(batches) {
        let batch = episode / config.episodes.max(1);
        if batches > 1
            && episode % config.episodes.max(1) == 0
            && goal_batch.is_some_and(|g| g + 1 < batch)
        {
            break;
        }
        let episode_u32 = u32::try_from(episode).unwrap_or(u32::MAX);
        let mut s = env.reset(rng);
        env.observe(&s, &mut obs);
        exp.starts.push(obs.clone());
        match &grid {
            Some(g) => archive.enter(g.cell(&obs), &s, rng),
            None => first.push((obs.clone(), s.clone())),
        }
        let mut can = can_start_set(env, options, &s);
        for step in 0..config.options_per_episode {
            if step > 0 && step % segment == 0 {
                if let Some(back) = grid.as_ref().and(archive.choose(rng)) {
                    s = back.clone();
                    env.observe(&s, &mut obs);
                    can = can_start_set(env, options, &s);
                }
            }
            let state = (&mut s, &mut obs, &mut can);
            if !step_uniform(
                env,
                options,
                config,
                &mut exp,
                state,
                (episode_u32, step),
                rng,
            ) {
                break;
            }
            if exp.transitions.last().is_some_and(|t| t.goal) {
                goals += 1;
                if goal_batch.is_none() && goals >= goal_runs {
                    goal_batch = Some(batch);
                }
            }
            match &grid {
                Some(g) => archive.enter(g.cell(&obs), &s, rng),
                None => first.push((obs.clone(), s.clone())),
            }
        }
        if grid.is_none() {
            let states: Vec<Vec<f64>> = first.iter().map(|(o, _)| o.clone()).collect();
            let g = Grid::new(&states, n, novelty.bins);
            for (o, st) in first.drain(..) {
                archive.enter(g.cell(&o), &st, rng);
            }
            grid = Some(g);
        }
    }
    super::change_masks(&mut exp, config.change_tolerance);
    exp
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Simulator;

    /// Two floors joined by a ladder, a lever on the lower one.
    fn world() -> Simulator {
        let src = r#"
use platform
use objects
map {
    cell 48
    legend { '/' = wall 'L' = ladder ' ' = open }
    rows { "//L/////" "/ L    /" "/////L//" "/      /" "////////" }
}
place h: lever at (6, 3)
start { agent.x = 2 * cell + cell / 2 + round(normal(0, 2))  agent.y = 0 }
goal !h.up && agent.row == 0
observe { x = agent.x / width  y = agent.y / height  lever = h.angle }
"#;
        match crate::world::load_str("t.tw", src) {
            Ok((w, _)) => Simulator::new(w),
            Err((m, d)) => panic!("{}", crate::diag::render_plain(&m, &d)),
        }
    }

    /// The options discovery finds in `sim` (seed 0).
    fn options(sim: &Simulator) -> Vec<crate::discover::Opt> {
        crate::discover::discover(
            sim,
            &crate::discover::DiscoverConfig::default(),
            &mut rng::seeded(0),
        )
        .opts()
    }

    fn run(sim: &Simulator, seed: u64) -> Experience {
        let opts = options(sim);
        let config = ExploreConfig {
            episodes: 6,
            options_per_episode: 200,
            ..ExploreConfig::default()
        };
        explore_novelty(
            sim,
            &opts,
            &config,
            &NoveltyConfig::default(),
            &mut rng::seeded(seed),
        )
    }

    #[test]
    fn batched_novelty_stops_one_batch_after_the_first_goal() {
        // The README's lever world: its goal is a few options from the start.
        let src = include_str!("../../examples/lever.tw");
        let sim = match crate::world::load_str("lever.tw", src) {
            Ok((w, _)) => Simulator::new(w),
            Err((m, d)) => panic!("{}", crate::diag::render_plain(&m, &d)),
        };
        let opts = options(&sim);
        let config = ExploreConfig {
            episodes: 1,
            options_per_episode: 6,
            ..ExploreConfig::default()
        };
        let novelty = NoveltyConfig::default();
        let one =
            explore_novelty_until_goal(&sim, &opts, &config, &novelty, 1, &mut rng::seeded(5));
        let plain = explore_novelty(&sim, &opts, &config, &novelty, &mut rng::seeded(5));
        assert_eq!(one, plain, "one batch is the plain run");
        let mut stopped = 0;
        for seed in 0..10 {
            let batches = 12;
            let e = explore_novelty_until_goal(
                &sim,
                &opts,
                &config,
                &novelty,
                batches,
                &mut rng::seeded(seed),
            );
            let first = e
                .transitions
                .iter()
                .find(|t| t.goal)
                .map(|t| t.episode as usize);
            let ran = e.starts.len();
            match first {
                Some(ep) => {
                    let batch = ep / config.episodes;
                    let expect = config.episodes * (batch + 2).min(batches);
                    assert_eq!(ran, expect, "seed {seed}: first goal in episode {ep}");
                    stopped += (ran < config.episodes * batches) as usize;
                }
                None => assert_eq!(ran, config.episodes * batches, "seed {seed}"),
            }
        }
        assert!(stopped > 0, "no seed stopped early: the rule went untested");
    }

    #[test]
    fn same_seed_same_experience_and_the_records_are_real_transitions() {
        let sim = world();
        let a = run(&sim, 3);
        assert_eq!(a, run(&sim, 3));
        assert_ne!(a, run(&sim, 4));
        assert_eq!(a.starts.len(), 6, "one start per episode, from a reset");
        assert_eq!(a.transitions.len(), 6 * 200);
        // each option execution starts where its initiation sample was taken
        for (t, i) in a.transitions.iter().zip(&a.initiation) {
            assert_eq!((t.episode, t.step), (i.episode, i.step));
            assert_eq!(t.state, i.state);
            assert_ne!(i.can_start & (1 << t.option), 0, "the option could start");
        }
        // a return restores a state the run reached before: every start of a segment after
        // the first episode is a state that some earlier transition ended in (or a start)
        let seg = NoveltyConfig::default().segment as u32;
        for (k, t) in a.transitions.iter().enumerate() {
            if t.episode > 0 && t.step > 0 && t.step % seg == 0 {
                let seen = a.transitions[..k].iter().any(|u| u.next_state == t.state)
                    || a.starts.contains(&t.state);
                assert!(seen, "transition {k} starts from a state never reached");
            }
        }
    }
}
