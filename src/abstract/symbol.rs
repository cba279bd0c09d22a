//! Stage 4b: symbols.
//!
//! Takes the effect densities of every outcome, the factors and the start states; gives the
//! [`Symbols`]: one distribution per (effect, factor it changes), the effect projected onto the
//! factor (exact for a product-kernel density), and one per factor for the start distribution;
//! symbols on one factor whose distributions match are merged (Skills to Symbols, JAIR 2018,
//! §4.3). "Match" here: on every variable, the means are within
//! [`SymbolParams::mean_tolerance`] (the reference's 0.1) and the supports (the centres' range
//! widened by two of the coarser of the two bandwidths) overlap by at least
//! [`SymbolParams::min_overlap`] of their union.
//! The reference asks only that ranges overlap, which lets a broad symbol swallow a narrow
//! one at its edge ("anywhere on the floor" and "at the lever"), losing what the narrow one knew.

use super::effect::{Density, DensityParams};
use super::factor::Factor;
use crate::rng::Rng;

/// Settings of the symbol stage: when two distributions on one factor match.
#[derive(Debug, Clone, PartialEq)]
pub struct SymbolParams {
    /// The largest difference of the means on any variable (the reference's 0.1).
    pub mean_tolerance: f64,
    /// The smallest overlap of the supports on every variable, as a share of their union.
    pub min_overlap: f64,
}

impl Default for SymbolParams {
    fn default() -> Self {
        SymbolParams {
            mean_tolerance: 0.1,
            min_overlap: 0.5,
        }
    }
}

/// Where a symbol's distribution came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Origin {
    /// Outcome `outcome` of partition `partition`.
    Effect {
        /// Index into [`Partitioning::partitions`](super::partition::Partitioning::partitions).
        partition: usize,
        /// Index into the partition's outcomes.
        outcome: usize,
    },
    /// The episodes' start states, projected onto the factor.
    Start,
}

/// A distribution over the variables of one factor: a proposition of the learned domain.
#[derive(Debug, Clone, PartialEq)]
pub struct Symbol {
    /// Its factor: index into the factors the symbols were built on
    /// ([`Model::factors`](super::Model::factors)).
    pub factor: usize,
    /// The distribution, over the factor's variables (pooled from every merged origin).
    pub density: Density,
    /// The effects and the start it stands for, in the order they were merged into it.
    pub origins: Vec<Origin>,
}

/// The symbols of every factor, and which of them each outcome and the start make true.
/// A symbol's id is its index in `symbols`.
#[derive(Debug, Clone, PartialEq)]
pub struct Symbols {
    /// Every symbol, by id.
    pub symbols: Vec<Symbol>,
    /// Per partition, per outcome: the symbols it makes true (one per factor it changes,
    /// in factor order; empty for a no-change outcome).
    pub effects: Vec<Vec<Vec<usize>>>,
    /// Per factor: the symbol of the start distribution (`usize::MAX` when there are no
    /// start states).
    pub start: Vec<usize>,
    /// Per factor: its symbols, in increasing order.
    pub by_factor: Vec<Vec<usize>>,
}

/// Whether two densities over the same variables match (see the module docs).
pub fn matches(a: &Density, b: &Density, params: &SymbolParams) -> bool {
    let (sa, sb) = (a.summary(), b.summary());
    sa.iter().zip(&sb).all(|(&(ma, la, ha), &(mb, lb, hb))| {
        if (ma - mb).abs() > params.mean_tolerance {
            return false;
        }
        // Both widened alike, by the coarser bandwidth: how far apart two samples are must
        // not depend on which of them the bandwidth selection gave the finer kernel (two
        // samples of one value, a door's 1.0, widened by 0.0025 and 0.001, overlapped by
        // 0.4 of their union and made two symbols of one state).
        let w = 2.0 * a.bandwidth.max(b.bandwidth);
        let (la, ha) = (la - w, ha + w);
        let (lb, hb) = (lb - w, hb + w);
        let inter = (ha.min(hb) - la.max(lb)).max(0.0);
        let union = ha.max(hb) - la.min(lb);
        union <= 0.0 || inter / union >= params.min_overlap
    })
}

/// Builds the symbols. `effects[p][o]` is the density of outcome `o` of partition `p` over its
/// mask (`None` for a no-change outcome); `starts` the episodes' first states.
pub fn symbols(
    effects: &[Vec<Option<Density>>],
    factors: &[Factor],
    starts: &[Vec<f64>],
    params: &SymbolParams,
    density: &DensityParams,
    rng: &mut Rng,
) -> Symbols {
    // Candidates in a fixed order: effects by partition and outcome, then the start.
    let mut cands: Vec<(usize, Density, Origin)> = Vec::new();
    for (p, outs) in effects.iter().enumerate() {
        for (o, d) in outs.iter().enumerate() {
            let Some(d) = d else { continue };
            for (fi, f) in factors.iter().enumerate() {
                if f.variables.iter().all(|v| d.variables.contains(v)) {
                    cands.push((
                        fi,
                        d.project(&f.variables),
                        Origin::Effect {
                            partition: p,
                            outcome: o,
                        },
                    ));
                }
            }
        }
    }
    for (fi, f) in factors.iter().enumerate() {
        let rows: Vec<Vec<f64>> = starts
            .iter()
            .map(|s| f.variables.iter().map(|&v| s[v]).collect())
            .collect();
        if !rows.is_empty() {
            cands.push((
                fi,
                Density::fit(f.variables.clone(), &rows, density, rng),
                Origin::Start,
            ));
        }
    }
    let mut out: Vec<Symbol> = Vec::new();
    let mut by_factor: Vec<Vec<usize>> = vec![Vec::new(); factors.len()];
    let mut effects_out: Vec<Vec<Vec<usize>>> =
        effects.iter().map(|o| vec![Vec::new(); o.len()]).collect();
    let mut start = vec![usize::MAX; factors.len()];
    for (fi, d, origin) in cands {
        let found = by_factor[fi]
            .iter()
            .copied()
            .find(|&s| matches(&out[s].density, &d, params));
        let id = match found {
            Some(s) => {
                let merged = pool(&out[s].density, &d, density, rng);
                out[s].density = merged;
                out[s].origins.push(origin);
                s
            }
            None => {
                out.push(Symbol {
                    factor: fi,
                    density: d,
                    origins: vec![origin],
                });
                by_factor[fi].push(out.len() - 1);
                out.len() - 1
            }
        };
        match origin {
            Origin::Effect { partition, outcome } => effects_out[partition][outcome].push(id),
            Origin::Start => start[fi] = id,
        }
    }
    Symbols {
        symbols: out,
        effects: effects_out,
        start,
        by_factor,
    }
}

/// The density of the two samples pooled, its bandwidth chosen again.
fn pool(a: &Density, b: &Density, params: &DensityParams, rng: &mut Rng) -> Density {
    let rows: Vec<Vec<f64>> = (0..a.len())
        .map(|i| a.row(i).to_vec())
        .chain((0..b.len()).map(|i| b.row(i).to_vec()))
        .collect();
    Density::fit(a.variables.clone(), &rows, params, rng)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng;

    fn dens(vars: Vec<usize>, centre: &[f64], spread: f64, seed: u64) -> Density {
        let mut r = rng::seeded(seed);
        let rows: Vec<Vec<f64>> = (0..60)
            .map(|_| {
                centre
                    .iter()
                    .map(|c| c + rng::uniform(&mut r, -spread, spread))
                    .collect()
            })
            .collect();
        Density::fit(vars, &rows, &DensityParams::default(), &mut r)
    }

    #[test]
    fn equal_effects_merge_and_projection_splits_factors() {
        let factors = vec![
            Factor {
                variables: vec![0],
                changed_by: vec![],
            },
            Factor {
                variables: vec![1, 2],
                changed_by: vec![],
            },
        ];
        // Partition 0 moves to x = 0.5; partition 1 moves to x = 0.5 and sets (1, 2) to 0.2;
        // partition 2 moves to x = 0.9, with a no-change outcome.
        let e0 = dens(vec![0], &[0.5], 0.004, 1);
        let e1 = dens(vec![0, 1, 2], &[0.5, 0.2, 0.2], 0.004, 2);
        let e2 = dens(vec![0], &[0.9], 0.004, 3);
        let effects = vec![vec![Some(e0)], vec![Some(e1)], vec![Some(e2), None]];
        let starts = vec![vec![0.1, 0.7, 0.7]; 20];
        let s = symbols(
            &effects,
            &factors,
            &starts,
            &SymbolParams::default(),
            &DensityParams::default(),
            &mut rng::seeded(9),
        );
        // x: 0.5 (merged from two effects), 0.9, the start 0.1; (1, 2): 0.2 and the start.
        assert_eq!(s.by_factor[0].len(), 3);
        assert_eq!(s.by_factor[1].len(), 2);
        assert_eq!(s.effects[0][0], s.effects[1][0][..1].to_vec());
        assert_eq!(s.effects[1][0].len(), 2);
        assert!(s.effects[2][1].is_empty());
        assert_ne!(s.start[0], s.effects[0][0][0]);
        assert_eq!(s.symbols[s.effects[0][0][0]].origins.len(), 2);
    }

    #[test]
    fn a_broad_symbol_does_not_swallow_a_narrow_one() {
        let p = SymbolParams::default();
        let broad = dens(vec![0], &[0.5], 0.1, 1);
        let narrow = dens(vec![0], &[0.45], 0.004, 2);
        let near = dens(vec![0], &[0.451], 0.004, 3);
        assert!(!matches(&broad, &narrow, &p));
        assert!(matches(&near, &narrow, &p));
    }

    /// Two samples of one value (a door closed: 1.0) are one symbol, whatever bandwidths
    /// their fits chose: a start sample and an effect's, 0.001 and 0.0025, overlapped by 0.4
    /// of their union when each was widened by its own, and the goal that named the start's
    /// symbol could not be reached again once the door had been opened and closed.
    #[test]
    fn one_value_sampled_twice_is_one_symbol() {
        let p = SymbolParams::default();
        let mut r = rng::seeded(1);
        let rows = vec![vec![1.0]; 40];
        let mut fine = Density::fit(vec![0], &rows, &DensityParams::default(), &mut r);
        let mut coarse = fine.clone();
        fine.bandwidth = 0.001;
        coarse.bandwidth = 0.0025;
        assert!(matches(&fine, &coarse, &p));
        assert!(matches(&coarse, &fine, &p));
        // Two values a coarse kernel apart are still two.
        let other = Density::fit(
            vec![0],
            &vec![vec![0.99]; 40],
            &DensityParams::default(),
            &mut r,
        );
        let mut other = other;
        other.bandwidth = 0.001;
        assert!(!matches(&fine, &other, &p));
    }
}
