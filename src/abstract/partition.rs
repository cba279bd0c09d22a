//! Stage 1: partition each option's transitions by effect.
//!
//! Takes the transitions of an [`Experience`]; gives [`Partition`]s, each one option with one
//! initiation set and one or more outcomes (the abstract-subgoal property of Skills to
//! Symbols, JAIR 2018, §4). Per option, transitions are grouped by exact mask, the masked next
//! states of each group are clustered with DBSCAN (linfa-clustering; 5 points, noise dropped,
//! as in the reference implementation; and noise points repeated bit for bit
//! [`PartitionParams::min_repeats`] times or more make a cluster, a deterministic effect seen
//! rarely, the gold put in the bag) and clusters whose start states overlap are merged into
//! one probabilistic partition, an outcome's probability being its share of the partition's
//! transitions.
//!
//! DBSCAN's radius is chosen per mask group from its data ([`effect_eps`]): three times the
//! median k-distance of the group's points (k = 5), kept between 0.01 (in the model's units,
//! where each variable's range is about 1: [`super::scale`]), or 1.5 steps of the data's grid
//! when its values lie on one ([`resolution`]: whole pixels, whatever they are divided by),
//! and [`PartitionParams::unlike_noise`] (0.1) of the narrowest masked variable's observed
//! range. (Measuring the least radius in units of each variable's
//! range instead shrinks it on a variable of small range: the two-floor fixture's landing
//! rows split into four symbols.) The reference's
//! fixed 0.05 joins the foot of a ladder with the floor beside it; a fixed 0.01 cuts a noisy
//! effect that is sparse at that scale (two linked levers' angles redrawn together, a square
//! of side 0.15 holding a few hundred points) into dozens of clusters, each an outcome and a
//! symbol. Deterministic effects repeat exactly, their median k-distance is 0, and they keep
//! 0.01.
//!
//! The overlap test differs from the reference's (DBSCAN on the union of the two start sets
//! finding no more clusters than either alone), which merges two start regions that merely
//! touch — the two sides of a floor where one option stops at different places. Here two
//! start sets overlap when at least [`PartitionParams::overlap_fraction`] of the smaller one's
//! points have a point of the other within a radius, the larger of
//! [`PartitionParams::overlap_radius`] and the 90th percentile of the larger set's own
//! nearest-neighbour distances (so sparse sets are judged at their own density), *and* on
//! every variable alone a value of the other within that variable's radius (the larger of
//! [`PartitionParams::overlap_radius`] of its range and the 90th percentile of the gaps
//! between the larger set's neighbouring values). The second condition keeps a sparse set
//! in many dimensions, whose nearest-neighbour radius is wide because of variables that do
//! not matter, from swallowing a set that lies elsewhere on one variable: the vault's
//! treasure, taken on floor 9, was an outcome of the lever pulled on floor 7.
//! A cluster whose end states fall, along a changed variable, into stretches where different
//! options can start next is cut there ([`split_where_next_differs`]): two subgoals a step
//! apart (a ladder's edge and a lever's reach, 3 px apart), which DBSCAN joins.
//! Transitions that change nothing are clustered by start state; such a cluster merged into a
//! partition is its no-change outcome, and one left alone is an inert partition
//! ([`Partitioning::inert`]): no operator, but its start states are negatives.

use crate::explore::{Experience, Transition};
use crate::rng::Rng;
use linfa::traits::Transformer;
use linfa_clustering::Dbscan;
use ndarray::Array2;

/// Settings of stage 1 (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct PartitionParams {
    /// The least DBSCAN radius, in the model's units ([`super::scale`]) (see [`effect_eps`]; the largest is
    /// [`PartitionParams::unlike_noise`] of the narrowest masked variable's range).
    pub eps: f64,
    /// DBSCAN's radius for one mask's next states is at least this many times the median,
    /// over the points, of the distance to the `min_samples`-th nearest point (see
    /// [`effect_eps`]).
    pub eps_knn_factor: f64,
    /// DBSCAN's least number of points in a core point's neighbourhood, itself included (and
    /// the k of the k-distance in [`effect_eps`]).
    pub min_samples: usize,
    /// Least radius of the start-set overlap test, in the model's units for whole points and as a
    /// share of each variable's range per variable (see the module docs).
    pub overlap_radius: f64,
    /// Share, in [0, 1], of the smaller start set's points that must lie near the larger one for
    /// the two to overlap.
    pub overlap_fraction: f64,
    /// Points of each start set used by the overlap test (a uniform subsample beyond).
    pub max_overlap_points: usize,
    /// A noise transition is unlike a partition's outcomes when it lies further than this
    /// share of a variable's observed range from each of them (see
    /// [`Partition::unexplained_noise`]).
    pub unlike_noise: f64,
    /// Noise points repeated exactly this many times or more form a cluster (0: never).
    pub min_repeats: usize,
    /// A probabilistic partition is split where its outcome depends on the start state (see
    /// [`split_by_start`]): the G statistic of the split must exceed the chi-square quantile
    /// of this upper tail probability,
    pub split_alpha: f64,
    /// the two sides' outcome distributions must differ by this total variation distance,
    pub split_distance: f64,
    /// and each side must hold this many transitions.
    pub split_min_side: usize,
}

impl Default for PartitionParams {
    fn default() -> Self {
        PartitionParams {
            eps: 0.01,
            eps_knn_factor: 3.0,
            min_samples: 5,
            overlap_radius: 0.01,
            overlap_fraction: 0.5,
            max_overlap_points: 300,
            unlike_noise: 0.1,
            min_repeats: 3,
            split_alpha: 1e-6,
            split_distance: 0.2,
            split_min_side: 10,
        }
    }
}

/// One effect of a partition.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The variables it changes, in increasing order.
    pub mask: Vec<usize>,
    /// Indices into [`Experience::transitions`].
    pub transitions: Vec<usize>,
    /// Its share of the partition's transitions, in (0, 1].
    pub probability: f64,
}

/// An option restricted to one initiation set, with its outcomes.
#[derive(Debug, Clone, PartialEq)]
pub struct Partition {
    /// Index of the option (into [`Experience::options`]).
    pub option: usize,
    /// Its rank among the option's partitions.
    pub index: usize,
    /// Its effects, the partition's transitions split by mask and next-state cluster.
    pub outcomes: Vec<Outcome>,
}

impl Partition {
    /// All its transitions, in increasing order.
    pub fn transitions(&self) -> Vec<usize> {
        let mut t: Vec<usize> = self
            .outcomes
            .iter()
            .flat_map(|o| o.transitions.iter().copied())
            .collect();
        t.sort_unstable();
        t
    }

    /// Number of its transitions, over all outcomes.
    pub fn len(&self) -> usize {
        self.outcomes.iter().map(|o| o.transitions.len()).sum()
    }

    /// Whether it has no transition.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether transition `t` could be one of this partition's outcomes: one outcome has its
    /// mask and a member within `radius[v]` of it on every variable `v` of the masked next
    /// state (of the start state, for an outcome that changes nothing).
    pub fn explains(&self, exp: &Experience, t: usize, radius: &[f64]) -> bool {
        let tr = &exp.transitions[t];
        let mask: Vec<usize> = (0..tr.mask.len()).filter(|&v| tr.mask[v]).collect();
        self.outcomes.iter().filter(|o| o.mask == mask).any(|o| {
            o.transitions
                .iter()
                .any(|&u| alike(tr, &exp.transitions[u], radius))
        })
    }

    /// The noise transitions among `noise` (of this partition's option) that it does not
    /// explain at `radius` (see [`Partition::explains`]), in groups of alike effects (the
    /// same mask, and next states chained within `radius` on it; the runs that changed
    /// nothing are one group): evidence that the option, from those start
    /// states, does something else. A door met closed twice among hundreds of runs through
    /// it open is the only evidence that its bolt matters.
    pub fn unexplained_noise(
        &self,
        exp: &Experience,
        noise: &[usize],
        radius: &[f64],
    ) -> Vec<Vec<usize>> {
        let left: Vec<usize> = noise
            .iter()
            .copied()
            .filter(|&t| !self.explains(exp, t, radius))
            .collect();
        // Single-linkage groups (union–find over the few points left).
        let mut parent: Vec<usize> = (0..left.len()).collect();
        for a in 0..left.len() {
            for b in a + 1..left.len() {
                let (ta, tb) = (&exp.transitions[left[a]], &exp.transitions[left[b]]);
                // On the masked next state: runs that changed nothing make one group (split
                // by where they started, each stray run weighed as much as a partition, and
                // the preconditions came out worse).
                let same_end = (0..ta.mask.len().min(radius.len()))
                    .filter(|&v| ta.mask[v])
                    .all(|v| (ta.next_state[v] - tb.next_state[v]).abs() <= radius[v]);
                if ta.mask == tb.mask && same_end {
                    join(&mut parent, a, b);
                }
            }
        }
        let mut groups: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
        for (i, &t) in left.iter().enumerate() {
            let r = root(&mut parent, i);
            groups.entry(r).or_default().push(t);
        }
        groups.into_values().collect()
    }
}

/// Stage 1's result: the partitions of every option, the inert ones apart, and the noise.
#[derive(Debug, Clone, PartialEq)]
pub struct Partitioning {
    /// Partitions with at least one outcome that changes something, option by option.
    pub partitions: Vec<Partition>,
    /// Partitions whose every outcome changes nothing: no operator, but their start states
    /// are negatives for the option's other partitions.
    pub inert: Vec<Partition>,
    /// Per option: transitions DBSCAN called noise.
    pub noise: Vec<Vec<usize>>,
}

/// A candidate effect: transitions with one mask whose next states form one cluster.
struct Cluster {
    mask: Vec<usize>,
    transitions: Vec<usize>,
}

/// DBSCAN labels of `rows` (each `dim` values): `None` for noise.
///
/// Exact duplicates are common (positions are whole pixels), and they make every range query
/// return hundreds of points. Each distinct point is kept at most `min_samples` times: a
/// neighbourhood then holds at least `min_samples` points exactly when it did before (if one
/// point has that many copies both counts reach it; otherwise nothing was dropped), so the
/// clusters are the same, and each copy takes its point's label.
pub fn dbscan(rows: &[&[f64]], dim: usize, eps: f64, min_samples: usize) -> Vec<Option<usize>> {
    if dim == 0 {
        return vec![Some(0); rows.len()];
    }
    let key = |r: &[f64]| -> Vec<u64> { r[..dim].iter().map(|v| v.to_bits()).collect() };
    let mut distinct: std::collections::HashMap<Vec<u64>, (usize, usize)> = Default::default();
    let mut kept: Vec<usize> = Vec::new();
    let mut of_row: Vec<usize> = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let e = distinct.entry(key(r)).or_insert((usize::MAX, 0));
        if e.1 < min_samples.max(1) {
            if e.1 == 0 {
                e.0 = kept.len();
            }
            kept.push(i);
        }
        e.1 += 1;
        of_row.push(e.0);
    }
    let mut a = Array2::<f64>::zeros((kept.len(), dim));
    for (k, &i) in kept.iter().enumerate() {
        for d in 0..dim {
            a[[k, d]] = rows[i][d];
        }
    }
    // The parameters are invalid only when eps ≤ 0 or min_samples < 2: then every point is
    // its own cluster of one, that is noise.
    let labels = match Dbscan::params(min_samples).tolerance(eps).transform(&a) {
        Ok(labels) => labels.to_vec(),
        Err(_) => return vec![None; rows.len()],
    };
    // Every copy of a distinct point is within 0 of its first copy, so they share a label
    // unless the point is a border point claimed by two clusters; the first copy decides.
    of_row.iter().map(|&k| labels[k]).collect()
}

/// Per state variable: the width of the values it takes in the experience (1 where it takes
/// one value): the scale of the overlap test and of the largest DBSCAN radius.
pub(crate) fn ranges(exp: &Experience) -> Vec<f64> {
    super::variable_ranges(exp)
        .into_iter()
        .map(|w| if w > 0.0 { w } else { 1.0 })
        .collect()
}

/// Points of a mask group whose neighbourhoods [`effect_eps`] measures at most.
const MAX_EPS_QUERIES: usize = 500;

/// DBSCAN's radius for the next states `rows` of one mask (each `dim` values):
/// `params.eps_knn_factor` times the median over the points of their k-distance (the radius
/// of the smallest ball about the point holding `min_samples` points, itself and its exact
/// copies included), kept between `params.eps` and `cap` (the caller's: `unlike_noise` of the
/// narrowest masked variable's observed range; further apart than that, two effects are
/// unlike, see [`Partition::unexplained_noise`]). Deterministic effects repeat exactly (k-distance 0) and
/// keep the least radius; a noisy effect, say two angles drawn together in a square, gets a
/// radius at which most of its points are core points, so that it is one cluster and not
/// dozens. A group of fewer than `2 min_samples` points has no spacing to speak of and keeps
/// the least radius.
pub fn effect_eps(rows: &[&[f64]], dim: usize, cap: f64, params: &PartitionParams) -> f64 {
    if dim == 0 || rows.len() < 2 * params.min_samples || params.eps_knn_factor <= 0.0 {
        return params.eps;
    }
    // Values one step of the data's own grid apart are never cut apart.
    let least = params
        .eps
        .max(QUANTA * resolution(rows, dim))
        .min(cap.max(params.eps));
    let mut count: std::collections::BTreeMap<Vec<u64>, usize> = Default::default();
    for r in rows {
        *count
            .entry(r[..dim].iter().map(|v| v.to_bits()).collect())
            .or_default() += 1;
    }
    let distinct: Vec<(Vec<f64>, usize)> = count
        .into_iter()
        .map(|(k, c)| (k.into_iter().map(f64::from_bits).collect(), c))
        .collect();
    let k = params.min_samples.max(1);
    let step = distinct.len().div_ceil(MAX_EPS_QUERIES).max(1);
    // (k-distance, weight) of every queried distinct point, the weight its copies.
    let mut kd: Vec<(f64, usize)> = Vec::new();
    let mut near: Vec<(f64, usize)> = Vec::with_capacity(k + 1);
    for (p, c) in distinct.iter().step_by(step) {
        near.clear();
        for (q, m) in &distinct {
            let d = super::svm::sq_dist(p, q);
            // The nearest distinct points, enough to hold k points: at most k of them.
            if near.len() < k || d < near[near.len() - 1].0 {
                let at = near.partition_point(|x| x.0 <= d);
                near.insert(at, (d, *m));
                let mut held = 0;
                let mut keep = near.len();
                for (i, x) in near.iter().enumerate() {
                    held += x.1;
                    if held >= k {
                        keep = i + 1;
                        break;
                    }
                }
                near.truncate(keep);
            }
        }
        let held: usize = near.iter().map(|x| x.1).sum();
        let d = if held >= k {
            near[near.len() - 1].0.sqrt()
        } else {
            f64::INFINITY
        };
        kd.push((d, *c));
    }
    kd.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: usize = kd.iter().map(|x| x.1).sum();
    let mut seen = 0;
    let median = kd
        .iter()
        .find(|x| {
            seen += x.1;
            2 * seen >= total
        })
        .map_or(0.0, |x| x.0);
    if median.is_finite() {
        (params.eps_knn_factor * median).min(cap).max(least)
    } else {
        least
    }
}

/// The least radius of [`effect_eps`] in steps of the data's [`resolution`].
const QUANTA: f64 = 1.5;

/// The grid the values of `rows` lie on, if any: over the `dim` variables, the smallest step
/// of those whose distinct values include three in a row one step apart (the step being the
/// smallest gap between two of them); a variable with gaps near 0 (real values, not on a
/// grid) gives a step near 0, and one without such a run (two deterministic ends, a flag)
/// says nothing. 0 when no variable has a grid. A world that observes whole pixels (in
/// whatever units) has a step of one pixel, and points a pixel apart are one effect: at a
/// least radius below it, a landing spot spread over a few pixels is cut into one cluster per
/// pixel.
pub fn resolution(rows: &[&[f64]], dim: usize) -> f64 {
    let mut finest = f64::INFINITY;
    let mut v: Vec<f64> = Vec::with_capacity(rows.len());
    for d in 0..dim {
        v.clear();
        v.extend(rows.iter().map(|r| r[d]).filter(|x| x.is_finite()));
        v.sort_by(f64::total_cmp);
        v.dedup();
        let step = v
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let same = |g: f64| (g - step).abs() <= 1e-6 * step.max(f64::MIN_POSITIVE);
        if v.windows(3).any(|w| same(w[1] - w[0]) && same(w[2] - w[1])) {
            finest = finest.min(step);
        }
    }
    if finest.is_finite() {
        finest
    } else {
        0.0
    }
}

/// Partitions each option's transitions of `exp` by effect (see the module docs); `rng` draws
/// the subsamples of the start sets compared by the overlap test.
pub fn partition(exp: &Experience, params: &PartitionParams, rng: &mut Rng) -> Partitioning {
    let nopt = exp.options.len();
    let range = ranges(exp);
    let mut partitions = Vec::new();
    let mut inert = Vec::new();
    let mut noise = vec![Vec::new(); nopt];
    for (o, no) in noise.iter_mut().enumerate() {
        let un = &mut Vec::new();
        // Group by mask, in a deterministic order.
        let mut groups: std::collections::BTreeMap<Vec<usize>, Vec<usize>> = Default::default();
        for (i, t) in exp
            .transitions
            .iter()
            .enumerate()
            .filter(|(_, t)| t.option == o)
        {
            let mask: Vec<usize> = t
                .mask
                .iter()
                .enumerate()
                .filter(|(_, &m)| m)
                .map(|(v, _)| v)
                .collect();
            if mask.is_empty() {
                un.push(i);
            } else {
                groups.entry(mask).or_default().push(i);
            }
        }
        let mut clusters = Vec::new();
        // Transitions that changed nothing: one cluster per region of start states, so that a
        // region where the option sometimes does nothing gets a no-change outcome.
        if !un.is_empty() {
            let refs: Vec<&[f64]> = un
                .iter()
                .map(|&i| exp.transitions[i].state.as_slice())
                .collect();
            let dim = refs[0].len();
            for transitions in cluster_members(un, &refs, dim, params.eps, params, no) {
                clusters.push(Cluster {
                    mask: Vec::new(),
                    transitions,
                });
            }
        }
        for (mask, members) in groups {
            let rows: Vec<Vec<f64>> = members
                .iter()
                .map(|&i| {
                    mask.iter()
                        .map(|&v| exp.transitions[i].next_state[v])
                        .collect()
                })
                .collect();
            let refs: Vec<&[f64]> = rows.iter().map(|r| r.as_slice()).collect();
            // At most `unlike_noise` of the narrowest masked variable's range.
            let cap = mask
                .iter()
                .map(|&v| params.unlike_noise * range[v])
                .fold(f64::INFINITY, f64::min);
            let eps = effect_eps(&refs, mask.len(), cap, params);
            for cluster in cluster_members(&members, &refs, mask.len(), eps, params, no) {
                for transitions in split_where_next_differs(exp, &mask, cluster, params) {
                    clusters.push(Cluster {
                        mask: mask.clone(),
                        transitions,
                    });
                }
            }
        }
        // Merge clusters whose start states overlap (union–find).
        let starts: Vec<Vec<&[f64]>> = clusters
            .iter()
            .map(|c| {
                let pick = super::precondition::choose(
                    c.transitions.len(),
                    params.max_overlap_points,
                    rng,
                );
                pick.iter()
                    .map(|&k| exp.transitions[c.transitions[k]].state.as_slice())
                    .collect()
            })
            .collect();
        let margins: Vec<Margins> = starts
            .iter()
            .map(|s| Margins::of(s, &range, params))
            .collect();
        let mut parent: Vec<usize> = (0..clusters.len()).collect();
        // Per cluster, computed the first time a pair needs it: its spacing as the larger
        // set of `overlap`, and its region as the smaller set of `within` (each quadratic in
        // the set, and the same for every pair).
        let mut spacing: Vec<Option<f64>> = vec![None; clusters.len()];
        let mut regions: Vec<Option<Region>> = (0..clusters.len()).map(|_| None).collect();
        for a in 0..clusters.len() {
            for b in a + 1..clusters.len() {
                if root(&mut parent, a) != root(&mut parent, b)
                    && (overlap(&starts, a, b, &margins, &mut spacing, params)
                        || within(
                            exp,
                            &clusters,
                            a,
                            b,
                            &starts,
                            &margins,
                            &mut regions,
                            params,
                        ))
                {
                    join(&mut parent, a, b);
                }
            }
        }
        let mut merged: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
        for c in 0..clusters.len() {
            let r = root(&mut parent, c);
            merged.entry(r).or_default().push(c);
        }
        let mut index = 0;
        for members in merged.values() {
            // (transition, its cluster) over the merged clusters, split where the outcome
            // depends on the start state.
            let labelled: Vec<(usize, usize)> = members
                .iter()
                .flat_map(|&c| clusters[c].transitions.iter().map(move |&t| (t, c)))
                .collect();
            for leaf in split_by_start(exp, labelled, params) {
                let total = leaf.len();
                let outcomes = members
                    .iter()
                    .filter_map(|&c| {
                        let transitions: Vec<usize> = leaf
                            .iter()
                            .filter(|&&(_, l)| l == c)
                            .map(|&(t, _)| t)
                            .collect();
                        (!transitions.is_empty()).then(|| Outcome {
                            mask: clusters[c].mask.clone(),
                            probability: transitions.len() as f64 / total as f64,
                            transitions,
                        })
                    })
                    .collect();
                let p = Partition {
                    option: o,
                    index,
                    outcomes,
                };
                if p.outcomes.iter().all(|c| c.mask.is_empty()) {
                    inert.push(p);
                } else {
                    index += 1;
                    partitions.push(p);
                }
            }
        }
    }
    Partitioning {
        partitions,
        inert,
        noise,
    }
}

/// Splits a partition's transitions, each labelled with its outcome, where the outcome
/// depends on the start state; gives the leaves, each in the order given.
///
/// Skills to Symbols assumes that a partition's outcome distribution is the same from every
/// start state in it. Effects whose start sets overlap break that when the overlap is only
/// in the union: a lever's pull sets its angle high from down (it flipped) and from up (it
/// failed and the angle was drawn again), so "high" and "low" both start anywhere, and the
/// merged partition says "a pull: high or low, half and half" where the world says "the
/// other way, four times in five". The split is a binary tree over the start states: at
/// each node, the one variable and threshold (between two neighbouring values) whose two
/// sides differ most in their outcome counts (the G statistic of the 2 × k table); the node
/// splits when G exceeds the chi-square quantile of [`PartitionParams::split_alpha`] with
/// k − 1 degrees of freedom, the sides' outcome distributions lie
/// [`PartitionParams::split_distance`] apart in total variation and each side holds
/// [`PartitionParams::split_min_side`] transitions. A partition whose outcomes do not depend
/// on where it starts (a noisy landing, a door that sticks anywhere) stays whole.
pub fn split_by_start(
    exp: &Experience,
    labelled: Vec<(usize, usize)>,
    params: &PartitionParams,
) -> Vec<Vec<(usize, usize)>> {
    let mut labels: Vec<usize> = labelled.iter().map(|&(_, l)| l).collect();
    labels.sort_unstable();
    labels.dedup();
    let k = labels.len();
    let n = labelled.len();
    if k < 2 || n < 2 * params.split_min_side.max(1) {
        return vec![labelled];
    }
    let slot = |l: usize| labels.binary_search(&l).unwrap_or(0);
    let xlogx = |x: f64| if x > 0.0 { x * x.ln() } else { 0.0 };
    let mut total = vec![0.0f64; k];
    for &(_, l) in &labelled {
        total[slot(l)] += 1.0;
    }
    let fixed = xlogx(n as f64) - total.iter().map(|&t| xlogx(t)).sum::<f64>();
    let dim = exp.variables.len();
    // The variable whose best threshold has the largest G, and its thresholds:
    // (G, the gap between the two neighbouring values, the threshold).
    type Threshold = (f64, f64, f64);
    let mut best: Option<(f64, usize, Vec<Threshold>)> = None;
    let mut order: Vec<usize> = (0..n).collect();
    let mut left = vec![0.0f64; k];
    for v in 0..dim {
        let value = |i: usize| exp.transitions[labelled[i].0].state[v];
        order.sort_by(|&a, &b| value(a).total_cmp(&value(b)).then(a.cmp(&b)));
        left.iter_mut().for_each(|x| *x = 0.0);
        let mut cands = Vec::new();
        for (j, &i) in order.iter().enumerate().take(n - 1) {
            left[slot(labelled[i].1)] += 1.0;
            let (nl, nr) = (j + 1, n - j - 1);
            let (a, b) = (value(i), value(order[j + 1]));
            if a == b || nl < params.split_min_side || nr < params.split_min_side {
                continue;
            }
            let (fl, fr) = (nl as f64, nr as f64);
            let g = 2.0
                * (fixed
                    + left
                        .iter()
                        .zip(&total)
                        .map(|(&l, &t)| xlogx(l) + xlogx(t - l))
                        .sum::<f64>()
                    - xlogx(fl)
                    - xlogx(fr));
            let tv = 0.5
                * left
                    .iter()
                    .zip(&total)
                    .map(|(&l, &t)| (l / fl - (t - l) / fr).abs())
                    .sum::<f64>();
            // An outcome seen often on one side and never on the other differs in kind,
            // whatever the distance: two levers whose flips look alike (one partition), each
            // with its own failed pull (an outcome of one side only), 150 runs of 1,400.
            let one_sided = left.iter().zip(&total).any(|(&l, &t)| {
                let min = params.split_min_side as f64;
                (l >= min && t - l == 0.0) || (t - l >= min && l == 0.0)
            });
            if tv >= params.split_distance || one_sided {
                cands.push((g, b - a, 0.5 * (a + b)));
            }
        }
        let top = cands.iter().map(|c| c.0).fold(f64::NEG_INFINITY, f64::max);
        if !cands.is_empty() && best.as_ref().is_none_or(|(bg, _, _)| top > *bg) {
            best = Some((top, v, cands));
        }
    }
    let quantile = chi_square_quantile(params.split_alpha, k - 1);
    match best {
        Some((g, v, cands)) if g > quantile => {
            // Where the start values leave a gap, the outcome counts on either side of any
            // threshold near the best differ by chance only: of the thresholds within the
            // test's margin of the best G (its chi-square quantile), the one in the widest gap
            // (a lever's 0.15 to 0.85, not the first few noisy values past it).
            let slack = quantile;
            let at = cands
                .iter()
                .filter(|c| c.0 >= g - slack)
                .fold((f64::NEG_INFINITY, 0.0), |acc, c| {
                    if c.1 > acc.0 {
                        (c.1, c.2)
                    } else {
                        acc
                    }
                })
                .1;
            let (lo, hi): (Vec<_>, Vec<_>) = labelled
                .into_iter()
                .partition(|&(t, _)| exp.transitions[t].state[v] < at);
            let mut leaves = split_by_start(exp, lo, params);
            leaves.extend(split_by_start(exp, hi, params));
            leaves
        }
        _ => vec![labelled],
    }
}

/// The chi-square quantile with `df` degrees of freedom whose upper tail is `alpha`, by the
/// Wilson–Hilferty approximation (within a few per cent for the small `alpha` used here).
fn chi_square_quantile(alpha: f64, df: usize) -> f64 {
    let k = df.max(1) as f64;
    let z = normal_upper_quantile(alpha);
    let c = 2.0 / (9.0 * k);
    k * (1.0 - c + z * c.sqrt()).powi(3)
}

/// The standard normal's upper `alpha` quantile, by bisection on its tail ([`erfc`]).
fn normal_upper_quantile(alpha: f64) -> f64 {
    let tail = |z: f64| 0.5 * erfc(z / std::f64::consts::SQRT_2);
    let (mut lo, mut hi) = (0.0f64, 40.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if tail(mid) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The complementary error function (Numerical Recipes' Chebyshev fit, relative error below
/// 1.2e-7 everywhere).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

/// Splits an effect cluster where its end states fall into stretches of one changed
/// variable on which different options can start next: two subgoals that DBSCAN joined
/// because they lie a step apart. `go_left` stops at a ladder's edge on one floor and at the
/// edge of a lever's reach on the floor below, 636–639 px and 632–635 px: one cluster of
/// 632–639 px, whose symbol said "the lever is within reach" of states 3 px beyond it, where
/// the agent lands from the ladder and cannot pull (random world 2004). A cut is a threshold
/// between two neighbouring values of a masked variable with no set of startable options
/// (`next_can_start`) on both sides and [`PartitionParams::split_min_side`] transitions on
/// each; of several, the most even; each side is split again. End states whose startable
/// options do not line up with the changed variable (a floor's row decides them, and each
/// row's end states lie over the same stretch) are not cut.
fn split_where_next_differs(
    exp: &Experience,
    mask: &[usize],
    cluster: Vec<usize>,
    params: &PartitionParams,
) -> Vec<Vec<usize>> {
    let min_side = params.split_min_side.max(1);
    let mut done = Vec::new();
    let mut todo = vec![cluster];
    while let Some(set) = todo.pop() {
        let n = set.len();
        let mut best: Option<(usize, usize, usize)> = None; // (imbalance, variable, cut)
        if n >= 2 * min_side {
            for (k, &v) in mask.iter().enumerate() {
                let mut order = set.clone();
                order.sort_by(|&a, &b| {
                    exp.transitions[a].next_state[v].total_cmp(&exp.transitions[b].next_state[v])
                });
                // Each end state's set of startable options, as a dense id.
                let mut ids: std::collections::HashMap<u64, usize> = Default::default();
                let sig: Vec<usize> = order
                    .iter()
                    .map(|&t| {
                        let next = ids.len();
                        *ids.entry(exp.transitions[t].next_can_start).or_insert(next)
                    })
                    .collect();
                let mut right = vec![0usize; ids.len()];
                for &g in &sig {
                    right[g] += 1;
                }
                let mut left = vec![0usize; ids.len()];
                // Sets with members on both sides.
                let mut shared = 0usize;
                for i in 0..n - 1 {
                    let g = sig[i];
                    left[g] += 1;
                    right[g] -= 1;
                    if left[g] == 1 && right[g] > 0 {
                        shared += 1;
                    }
                    if right[g] == 0 && left[g] > 1 {
                        shared -= 1;
                    }
                    let here = exp.transitions[order[i]].next_state[v];
                    let next = exp.transitions[order[i + 1]].next_state[v];
                    let side = (i + 1).min(n - i - 1);
                    if shared == 0 && here < next && side >= min_side {
                        let imbalance = n - 2 * side;
                        if best.is_none_or(|(b, _, _)| imbalance < b) {
                            best = Some((imbalance, k, i + 1));
                        }
                    }
                }
            }
        }
        match best {
            Some((_, k, cut)) => {
                let v = mask[k];
                let mut order = set;
                order.sort_by(|&a, &b| {
                    exp.transitions[a].next_state[v].total_cmp(&exp.transitions[b].next_state[v])
                });
                let mut hi = order.split_off(cut);
                order.sort_unstable();
                hi.sort_unstable();
                todo.push(hi);
                todo.push(order);
            }
            None => done.push(set),
        }
    }
    done.sort_by_key(|s| s[0]);
    done
}

/// DBSCAN on `rows` (one per member): the members of each cluster; noise goes to `noise`.
fn cluster_members(
    members: &[usize],
    rows: &[&[f64]],
    dim: usize,
    eps: f64,
    params: &PartitionParams,
    noise: &mut Vec<usize>,
) -> Vec<Vec<usize>> {
    let mut labels = dbscan(rows, dim, eps, params.min_samples);
    let mut k = labels.iter().flatten().max().map_or(0, |m| m + 1);
    // Noise points repeated exactly, bit for bit, are a deterministic effect seen that many
    // times (the gold dropped into the bag, 4 times in 40,000 runs): a cluster of their own.
    if params.min_repeats > 0 {
        let mut same: std::collections::BTreeMap<Vec<u64>, Vec<usize>> = Default::default();
        for (i, l) in labels.iter().enumerate() {
            if l.is_none() {
                same.entry(rows[i].iter().map(|x| x.to_bits()).collect())
                    .or_default()
                    .push(i);
            }
        }
        for group in same.values().filter(|g| g.len() >= params.min_repeats) {
            for &i in group {
                labels[i] = Some(k);
            }
            k += 1;
        }
    }
    let mut by: Vec<Vec<usize>> = vec![Vec::new(); k];
    for (&i, l) in members.iter().zip(&labels) {
        match l {
            Some(c) => by[*c].push(i),
            None => noise.push(i),
        }
    }
    by.retain(|t| !t.is_empty());
    by
}

/// Whether a transition is like an outcome's member: within `radius[v]` on every variable
/// `v` of their (common) mask, of the next states; of the start states, for an empty mask
/// (the option changed nothing, and where it did so is what tells two such runs apart).
fn alike(a: &Transition, b: &Transition, radius: &[f64]) -> bool {
    let within = |x: &[f64], y: &[f64], v: usize| (x[v] - y[v]).abs() <= radius[v];
    if a.mask.iter().any(|&m| m) {
        (0..a.mask.len().min(radius.len()))
            .filter(|&v| a.mask[v])
            .all(|v| within(&a.next_state, &b.next_state, v))
    } else {
        (0..a.state.len().min(radius.len())).all(|v| within(&a.state, &b.state, v))
    }
}

/// The root of `i` in a union–find forest (halving the path on the way).
pub(crate) fn root(p: &mut [usize], mut i: usize) -> usize {
    while p[i] != i {
        p[i] = p[p[i]];
        i = p[i];
    }
    i
}

/// Joins the sets of `a` and `b`, the smaller root becoming the root.
pub(crate) fn join(p: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (root(p, a), root(p, b));
    p[ra.max(rb)] = ra.min(rb);
}

/// One start set seen one variable at a time: per variable, its values sorted and the
/// radius within which a value counts as one of them (the larger of
/// [`PartitionParams::overlap_radius`] of the variable's range and the 90th percentile of
/// the gaps between the set's neighbouring values).
struct Margins {
    sorted: Vec<Vec<f64>>,
    radius: Vec<f64>,
}

impl Margins {
    fn of(set: &[&[f64]], range: &[f64], params: &PartitionParams) -> Margins {
        let dim = set.first().map_or(0, |p| p.len()).min(range.len());
        let mut sorted = Vec::with_capacity(dim);
        let mut radius = Vec::with_capacity(dim);
        for (v, &rv) in range.iter().enumerate().take(dim) {
            let mut x: Vec<f64> = set.iter().map(|p| p[v]).collect();
            x.sort_by(f64::total_cmp);
            // Each value's distance to its nearest other value.
            let mut nn: Vec<f64> = (0..x.len())
                .filter_map(|i| {
                    let l = (i > 0).then(|| x[i] - x[i - 1]);
                    let r = (i + 1 < x.len()).then(|| x[i + 1] - x[i]);
                    match (l, r) {
                        (Some(l), Some(r)) => Some(l.min(r)),
                        (a, b) => a.or(b),
                    }
                })
                .collect();
            nn.sort_by(f64::total_cmp);
            let q90 = nn
                .get((nn.len() * 9 / 10).min(nn.len().saturating_sub(1)))
                .copied()
                .unwrap_or(0.0);
            radius.push((params.overlap_radius * rv).max(q90));
            sorted.push(x);
        }
        Margins { sorted, radius }
    }

    /// Whether every value of `p` is near one of the set's on its variable.
    fn holds(&self, p: &[f64]) -> bool {
        self.sorted
            .iter()
            .zip(&self.radius)
            .enumerate()
            .all(|(v, (x, &r))| {
                let i = x.partition_point(|&y| y < p[v]);
                let near = |j: usize| x.get(j).is_some_and(|&y| (y - p[v]).abs() <= r);
                near(i) || (i > 0 && near(i - 1))
            })
    }
}

/// The smaller set's start region in [`within`]: its spacing `r` (the 90th percentile of its
/// nearest-neighbour distances, at least [`PartitionParams::overlap_radius`]) and its box
/// widened by `r`.
struct Region {
    r: f64,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Region {
    fn of(small: &[&[f64]], params: &PartitionParams) -> Region {
        let dim = small[0].len();
        let mut own: Vec<f64> = (0..small.len())
            .filter_map(|i| {
                small
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, q)| super::svm::sq_dist(small[i], q))
                    .min_by(f64::total_cmp)
            })
            .map(f64::sqrt)
            .collect();
        own.sort_by(f64::total_cmp);
        let q90 = own
            .get((own.len() * 9 / 10).min(own.len().saturating_sub(1)))
            .copied()
            .unwrap_or(0.0);
        let r = params.overlap_radius.max(q90);
        // The smaller set's box, widened by the radius: a cheap filter before the distances.
        let mut lo = vec![f64::INFINITY; dim];
        let mut hi = vec![f64::NEG_INFINITY; dim];
        for p in small {
            for v in 0..dim {
                lo[v] = lo[v].min(p[v] - r);
                hi[v] = hi[v].max(p[v] + r);
            }
        }
        Region { r, lo, hi }
    }
}

/// Whether the larger of clusters `a` and `b` started, [`PartitionParams::min_samples`] times
/// or more, inside the smaller one's start region: within the smaller set's own spacing (the
/// 90th percentile of its nearest-neighbour distances, at least
/// [`PartitionParams::overlap_radius`]) of one of its points, and inside its margins on
/// every variable. The option then has both effects from that region, however rare the
/// larger one is there: a door opened by the lever's first pull, and the pulls there that
/// failed, whose angle redraws are a handful among the hundreds from elsewhere. Only a
/// smaller set of [`PartitionParams::split_min_side`] or more is tested, so that
/// [`split_by_start`] can carve it out again where the two merely touch.
#[allow(clippy::too_many_arguments)]
fn within(
    exp: &Experience,
    clusters: &[Cluster],
    a: usize,
    b: usize,
    starts: &[Vec<&[f64]>],
    margins: &[Margins],
    regions: &mut [Option<Region>],
    params: &PartitionParams,
) -> bool {
    let (s, l) = if clusters[a].transitions.len() <= clusters[b].transitions.len() {
        (a, b)
    } else {
        (b, a)
    };
    let small = &starts[s];
    if clusters[s].transitions.len() < params.split_min_side || small.is_empty() {
        return false;
    }
    let dim = small[0].len();
    let Region { r, lo, hi } = regions[s].get_or_insert_with(|| Region::of(small, params));
    let (r, lo, hi) = (*r, &lo[..], &hi[..]);
    let r2 = r * r;
    let mut hits = 0;
    for &t in &clusters[l].transitions {
        let p = exp.transitions[t].state.as_slice();
        if (0..dim).any(|v| p[v] < lo[v] || p[v] > hi[v]) || !margins[s].holds(p) {
            continue;
        }
        if small.iter().any(|q| super::svm::sq_dist(p, q) <= r2) {
            hits += 1;
            if hits >= params.min_samples {
                return true;
            }
        }
    }
    false
}

/// The start states of a set of transitions, for asking whether another start coincides
/// with one of them: within, on every variable at once, the set's own spacing on that
/// variable (as in [`Margins`]: the larger of [`PartitionParams::overlap_radius`] of its
/// range and the 90th percentile of the gaps between neighbouring values).
pub struct Starts<'a> {
    /// Sorted on `key`.
    points: Vec<&'a [f64]>,
    key: usize,
    radius: Vec<f64>,
}

impl<'a> Starts<'a> {
    /// `range`: the experience's [`ranges`].
    pub fn of(
        exp: &'a Experience,
        transitions: &[usize],
        range: &[f64],
        params: &PartitionParams,
    ) -> Self {
        let mut points: Vec<&[f64]> = transitions
            .iter()
            .map(|&t| exp.transitions[t].state.as_slice())
            .collect();
        let radius = Margins::of(&points, range, params).radius;
        // The key: the variable on which a window of one radius holds the fewest points.
        let key = (0..radius.len())
            .max_by(|&a, &b| {
                (range[a] / radius[a].max(f64::MIN_POSITIVE))
                    .total_cmp(&(range[b] / radius[b].max(f64::MIN_POSITIVE)))
                    .then(b.cmp(&a))
            })
            .unwrap_or(0);
        if !radius.is_empty() {
            points.sort_by(|a, b| a[key].total_cmp(&b[key]));
        }
        Starts {
            points,
            key,
            radius,
        }
    }

    /// Whether `p` lies within the radius of one start on every variable.
    pub fn contains(&self, p: &[f64]) -> bool {
        if self.radius.is_empty() {
            return !self.points.is_empty();
        }
        let (k, r) = (self.key, self.radius[self.key]);
        let from = self.points.partition_point(|q| q[k] < p[k] - r);
        self.points[from..]
            .iter()
            .take_while(|q| q[k] <= p[k] + r)
            .any(|q| (0..self.radius.len()).all(|v| (q[v] - p[v]).abs() <= self.radius[v]))
    }
}

/// Whether the start sets of clusters `a` and `b` overlap (see the module docs);
/// `spacing[c]`: the 90th percentile of set c's nearest-neighbour distances, once computed.
fn overlap(
    starts: &[Vec<&[f64]>],
    a: usize,
    b: usize,
    margins: &[Margins],
    spacing: &mut [Option<f64>],
    params: &PartitionParams,
) -> bool {
    let (small, l) = if starts[a].len() <= starts[b].len() {
        (&starts[a][..], b)
    } else {
        (&starts[b][..], a)
    };
    let (large, margins) = (&starts[l][..], &margins[l]);
    if small.is_empty() {
        return false;
    }
    let q90 = *spacing[l].get_or_insert_with(|| nn_spacing(large));
    let r = params.overlap_radius.max(q90);
    // Some point within r: the nearest is (sqrt is monotone), the scan stops at the first.
    let hits = small
        .iter()
        .filter(|p| margins.holds(p) && large.iter().any(|q| super::svm::sq_dist(p, q).sqrt() <= r))
        .count();
    hits as f64 >= params.overlap_fraction * small.len() as f64
}

/// The distance from `p` to its nearest point of `set` (but for the one at `skip`).
fn nn(p: &[f64], set: &[&[f64]], skip: Option<usize>) -> f64 {
    set.iter()
        .enumerate()
        .filter(|(i, _)| Some(*i) != skip)
        .map(|(_, q)| super::svm::sq_dist(p, q))
        .fold(f64::INFINITY, f64::min)
        .sqrt()
}

/// The 90th percentile of the distances from each point of `set` to its nearest other one
/// (0 for fewer than two points).
fn nn_spacing(set: &[&[f64]]) -> f64 {
    let mut own: Vec<f64> = (0..set.len())
        .map(|i| nn(set[i], set, Some(i)))
        .filter(|d| d.is_finite())
        .collect();
    own.sort_by(f64::total_cmp);
    if own.is_empty() {
        0.0
    } else {
        own[(own.len() * 9 / 10).min(own.len() - 1)]
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::rng;

    /// A transition of option 0 from `state` to `next`, its mask where they differ.
    pub fn transition(state: Vec<f64>, next: Vec<f64>, reward: f64) -> Transition {
        Transition {
            episode: 0,
            step: 0,
            mask: state.iter().zip(&next).map(|(a, b)| a != b).collect(),
            state,
            option: 0,
            reward,
            next_state: next,
            goal: false,
            next_can_start: 0,
        }
    }

    /// An experience of one option over `variables`, these its transitions.
    pub fn experience(
        variables: &[&str],
        option: &str,
        transitions: Vec<Transition>,
    ) -> Experience {
        Experience {
            world: "t".into(),
            seed: 0,
            variables: variables.iter().map(|v| v.to_string()).collect(),
            options: vec![option.into()],
            transitions,
            initiation: vec![],
            starts: vec![],
            hidden: Default::default(),
        }
    }

    /// A line world: variable 0 the position, variable 1 a lever (0 or 1).
    /// Option 0 "right": from x < 0.5 it stops at 0.5, from x > 0.5 at 0.9 (deterministic).
    /// Option 1 "pull": at x ≈ 0.9 the lever flips with probability 0.8.
    pub fn line_world(n: usize, seed: u64) -> Experience {
        let mut r = rng::seeded(seed);
        let mut transitions = Vec::new();
        for i in 0..n {
            let lever = if rng::chance(&mut r, 0.5) { 1.0 } else { 0.0 };
            let (o, state, next) = if i % 2 == 0 {
                let x = rng::uniform(&mut r, 0.05, 0.85);
                let stop = if x < 0.5 { 0.5 } else { 0.9 } + rng::uniform(&mut r, -0.005, 0.005);
                (0, vec![x, lever], vec![stop, lever])
            } else {
                let x = 0.9 + rng::uniform(&mut r, -0.005, 0.005);
                let flip = rng::chance(&mut r, 0.8);
                (
                    1,
                    vec![x, lever],
                    vec![x, if flip { 1.0 - lever } else { lever }],
                )
            };
            let mask = state.iter().zip(&next).map(|(a, b)| a != b).collect();
            transitions.push(Transition {
                episode: 0,
                step: i as u32,
                state,
                option: o,
                reward: -1.0,
                next_state: next,
                mask,
                goal: false,
                next_can_start: 0,
            });
        }
        Experience {
            world: "line".into(),
            seed,
            variables: vec!["x".into(), "lever".into()],
            options: vec!["(right, {})".into(), "(pull, {})".into()],
            transitions,
            initiation: Vec::new(),
            starts: vec![vec![0.1, 0.0]],
            hidden: Default::default(),
        }
    }

    #[test]
    fn splits_by_effect_and_merges_stochastic_outcomes() {
        let exp = line_world(2000, 1);
        let p = partition(&exp, &PartitionParams::default(), &mut rng::seeded(2));
        let right: Vec<&Partition> = p.partitions.iter().filter(|p| p.option == 0).collect();
        let pull: Vec<&Partition> = p.partitions.iter().filter(|p| p.option == 1).collect();
        // Two deterministic partitions for "right": its start regions touch but do not overlap.
        assert_eq!(right.len(), 2);
        assert!(right.iter().all(|p| p.outcomes.len() == 1));
        // "pull": lever 0→1 or 1→0 with 0.8, else no change. The flips' start sets differ in
        // the lever, so two partitions, each with a flip and a no-change outcome.
        assert_eq!(pull.len(), 2, "{pull:?}");
        assert!(p.inert.is_empty());
        for q in &pull {
            assert_eq!(q.outcomes.len(), 2);
            let flip = q.outcomes.iter().find(|o| o.mask == vec![1]).unwrap();
            assert!(
                (flip.probability - 0.8).abs() < 0.05,
                "{}",
                flip.probability
            );
            assert!(q.outcomes.iter().any(|o| o.mask.is_empty()));
        }
    }

    #[test]
    fn dbscan_with_duplicates_matches_dbscan_without_the_shortcut() {
        let mut r = rng::seeded(8);
        let mut rows: Vec<Vec<f64>> = Vec::new();
        for _ in 0..400 {
            let c = [0.1, 0.5, 0.52, 0.9][rng::below(&mut r, 4) as usize];
            // Few distinct values: many exact duplicates; a sparse tail for noise.
            rows.push(vec![c + (rng::below(&mut r, 5) as f64) * 0.003]);
        }
        for k in 0..6 {
            rows.push(vec![0.3 + k as f64 * 0.07]);
        }
        let refs: Vec<&[f64]> = rows.iter().map(|r| r.as_slice()).collect();
        let fast = dbscan(&refs, 1, 0.05, 5);
        let mut a = Array2::<f64>::zeros((rows.len(), 1));
        for (i, r) in rows.iter().enumerate() {
            a[[i, 0]] = r[0];
        }
        let slow = Dbscan::params(5)
            .tolerance(0.05)
            .transform(&a)
            .unwrap()
            .to_vec();
        // Same partition of the points (cluster ids may be numbered differently).
        for i in 0..rows.len() {
            for j in 0..rows.len() {
                assert_eq!(
                    fast[i].is_some() && fast[i] == fast[j],
                    slow[i].is_some() && slow[i] == slow[j]
                );
            }
        }
        assert!(fast.iter().any(|l| l.is_none()));
    }

    #[test]
    fn overlapping_starts_make_one_probabilistic_partition() {
        // Same start region, two different end points with probabilities 0.7 / 0.3.
        let mut r = rng::seeded(5);
        let mut exp = line_world(0, 0);
        for i in 0..1000 {
            let x = rng::uniform(&mut r, 0.1, 0.2);
            let next = if rng::chance(&mut r, 0.7) { 0.6 } else { 0.3 };
            exp.transitions.push(Transition {
                episode: 0,
                step: i,
                state: vec![x, 0.0],
                option: 0,
                reward: -1.0,
                next_state: vec![next, 0.0],
                mask: vec![true, false],
                goal: false,
                next_can_start: 0,
            });
        }
        let p = partition(&exp, &PartitionParams::default(), &mut rng::seeded(2));
        assert_eq!(p.partitions.len(), 1);
        let q = &p.partitions[0];
        assert_eq!(q.outcomes.len(), 2);
        let probs: Vec<f64> = q.outcomes.iter().map(|o| o.probability).collect();
        assert!((probs.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let big = probs.iter().copied().fold(0.0, f64::max);
        assert!((big - 0.7).abs() < 0.05, "{probs:?}");
    }

    /// A lever whose angle is seen: a pull flips it with probability 0.8, and a failed pull
    /// draws the angle again on the same side. "High" and "low" both start from either side,
    /// so their start sets overlap and merge; the outcome depends on the side, and the
    /// partition splits there: two partitions, each "the other side" with p ≈ 0.8 (without
    /// the split: one partition, half and half).
    #[test]
    fn a_partition_splits_where_its_outcome_depends_on_the_start() {
        let mut r = rng::seeded(3);
        let mut ts = Vec::new();
        for _ in 0..1000 {
            let up = rng::chance(&mut r, 0.5);
            let side = |up: bool, r: &mut Rng| {
                if up {
                    rng::uniform(r, 0.85, 1.0)
                } else {
                    rng::uniform(r, 0.0, 0.15)
                }
            };
            let a = side(up, &mut r);
            let flip = rng::chance(&mut r, 0.8);
            let b = side(up != flip, &mut r);
            ts.push(transition(vec![0.5, a], vec![0.5, b], -1.0));
        }
        let exp = experience(&["x", "lever"], "pull", ts);
        let p = partition(&exp, &PartitionParams::default(), &mut rng::seeded(2));
        let desc: Vec<_> = p
            .partitions
            .iter()
            .map(|q| {
                (
                    q.len(),
                    q.outcomes
                        .iter()
                        .map(|o| {
                            (
                                o.transitions.len(),
                                exp.transitions[o.transitions[0]].next_state[1],
                            )
                        })
                        .collect::<Vec<_>>(),
                    q.transitions()
                        .iter()
                        .filter(|&&t| exp.transitions[t].state[1] > 0.5)
                        .count(),
                )
            })
            .collect();
        assert_eq!(p.partitions.len(), 2, "{desc:?}");
        for q in &p.partitions {
            let up = exp.transitions[q.transitions()[0]].state[1] > 0.5;
            assert!(
                q.transitions()
                    .iter()
                    .all(|&t| (exp.transitions[t].state[1] > 0.5) == up),
                "{desc:?}"
            );
            // The probability of ending on the other side.
            let other: f64 = q
                .outcomes
                .iter()
                .filter(|o| (exp.transitions[o.transitions[0]].next_state[1] > 0.5) != up)
                .map(|o| o.probability)
                .sum();
            assert!((other - 0.8).abs() < 0.05, "{other}");
        }
    }

    /// Two coupled levers (always opposite) at two places (variable 0): a pull at either
    /// flips both with probability 0.85, so the flips look alike from both places and their
    /// partitions merge; a failed pull redraws only the pulled lever's angle, an outcome of
    /// one place only. The outcome distributions differ by 0.15 in total variation, under
    /// the split distance, but each place has an outcome the other never has, so the
    /// partitions split by place (the stock map, seed 10: the planner pulled the right-hand
    /// lever again and again for the left-hand lever's failed pull, 0 of 50 rollouts).
    #[test]
    fn an_outcome_of_one_place_only_splits_the_partition() {
        let mut r = rng::seeded(5);
        let side = |up: bool, r: &mut Rng| {
            if up {
                rng::uniform(r, 0.85, 1.0)
            } else {
                rng::uniform(r, 0.0, 0.15)
            }
        };
        let mut ts = Vec::new();
        for _ in 0..2000 {
            let right = rng::chance(&mut r, 0.5);
            let x = if right { 0.9 } else { 0.1 };
            let up0 = rng::chance(&mut r, 0.5);
            let (a0, a1) = (side(up0, &mut r), side(!up0, &mut r));
            let next = if rng::chance(&mut r, 0.85) {
                vec![x, side(!up0, &mut r), side(up0, &mut r)]
            } else if right {
                vec![x, a0, side(!up0, &mut r)]
            } else {
                vec![x, side(up0, &mut r), a1]
            };
            ts.push(transition(vec![x, a0, a1], next, -1.0));
        }
        let exp = experience(&["x", "lever0", "lever1"], "pull", ts);
        let p = partition(&exp, &PartitionParams::default(), &mut rng::seeded(2));
        for q in &p.partitions {
            let x = exp.transitions[q.transitions()[0]].state[0];
            assert!(
                q.transitions()
                    .iter()
                    .all(|&t| exp.transitions[t].state[0] == x),
                "a partition of both places: {:?}",
                q.outcomes
                    .iter()
                    .map(|o| (o.mask.clone(), o.transitions.len()))
                    .collect::<Vec<_>>()
            );
        }
    }

    /// Outcomes that do not depend on the start (a landing spread at random) keep one
    /// partition, however many thresholds the tree tries.
    #[test]
    fn a_partition_whose_outcome_is_independent_of_the_start_stays_whole() {
        let mut r = rng::seeded(4);
        let ts = (0..2000)
            .map(|_| {
                let x = rng::uniform(&mut r, 0.1, 0.4);
                let y = rng::uniform(&mut r, 0.0, 1.0);
                let next = if rng::chance(&mut r, 0.7) { 0.6 } else { 0.8 };
                transition(vec![x, y], vec![next, y], -1.0)
            })
            .collect();
        let exp = experience(&["x", "y"], "jump", ts);
        let p = partition(&exp, &PartitionParams::default(), &mut rng::seeded(2));
        assert_eq!(p.partitions.len(), 1);
        assert_eq!(p.partitions[0].outcomes.len(), 2);
    }

    /// The first pull of a lever also opens a door (40 runs, the lever and the door change);
    /// the failed pulls there (10 runs) only redraw the angle, like 900 pulls elsewhere with
    /// the door already open. The redraw's start set is dense elsewhere and sparse here, so
    /// only a test inside the smaller set's region sees that both effects start there: one
    /// partition for the closed door, "opens" with p 0.8, not an "opens" that the failed
    /// pulls' start states contradict.
    #[test]
    fn a_rare_effect_inside_a_smaller_start_set_merges_with_it() {
        let mut r = rng::seeded(6);
        let mut ts = Vec::new();
        let angle = |r: &mut Rng| rng::uniform(r, 0.85, 1.0);
        for i in 0..950 {
            let x = 0.2 + rng::uniform(&mut r, -0.01, 0.01);
            let closed = if i < 50 { 1.0 } else { 0.0 };
            let a = angle(&mut r);
            let opens = closed == 1.0 && i % 5 != 0;
            let next = if opens {
                vec![x, 0.1, 0.0]
            } else {
                vec![x, angle(&mut r), closed]
            };
            ts.push(transition(vec![x, a, closed], next, -1.0));
        }
        let exp = experience(&["x", "lever", "door"], "pull", ts);
        let p = partition(&exp, &PartitionParams::default(), &mut rng::seeded(2));
        let door = p
            .partitions
            .iter()
            .find(|q| q.outcomes.iter().any(|o| o.mask.contains(&2)))
            .expect("a partition that opens the door");
        assert_eq!(
            door.len(),
            50,
            "the 10 failed pulls at the closed door join it"
        );
        let opens = door
            .outcomes
            .iter()
            .find(|o| o.mask.contains(&2))
            .unwrap()
            .probability;
        assert!((opens - 0.8).abs() < 1e-9, "{opens}");
        assert!(door
            .transitions()
            .iter()
            .all(|&t| exp.transitions[t].state[2] == 1.0));
    }

    /// Going right ends at the wall (x = 0.9) in the partition; among the option's noise, one
    /// run ended at 0.905 (the partition's effect, noisier), two at the door (0.69) and one
    /// moved the lever instead: two groups of evidence, the door's two runs together.
    #[test]
    fn noise_the_partition_does_not_explain_comes_in_groups_of_alike_effects() {
        let tr = |x: f64, nx: f64, lever: f64| transition(vec![x, 0.0], vec![nx, lever], -1.0);
        let exp = experience(
            &["x", "lever"],
            "(go_right, {})",
            vec![
                tr(0.1, 0.9, 0.0),
                tr(0.2, 0.9, 0.0),
                tr(0.5, 0.905, 0.0),
                tr(0.5, 0.69, 0.0),
                tr(0.52, 0.69, 0.0),
                tr(0.3, 0.3, 1.0),
            ],
        );
        let part = Partition {
            option: 0,
            index: 0,
            outcomes: vec![Outcome {
                mask: vec![0],
                transitions: vec![0, 1],
                probability: 1.0,
            }],
        };
        let radius = [0.05, 0.05];
        assert!(part.explains(&exp, 2, &radius));
        assert!(!part.explains(&exp, 3, &radius));
        let groups = part.unexplained_noise(&exp, &[2, 3, 4, 5], &radius);
        assert_eq!(groups, vec![vec![3, 4], vec![5]]);
    }

    /// Random world 2004, reduced: `go_left` stops at a ladder's edge on the top row
    /// (636–639 px, where `go_down` can start next) and at a lever's reach on the row below
    /// (632–635 px, where `interact` can): one DBSCAN cluster on x, two subgoals. With the
    /// options startable next recorded, the cluster is cut at 635.5 px; where they do not
    /// line up with x (both rows' ends over the same stretch), it stays whole.
    #[test]
    fn an_effect_cluster_is_cut_where_what_can_start_next_changes() {
        let px = |x: f64| x / 768.0;
        let run = |row: f64, end: f64, can: u64| {
            let mut t = transition(vec![px(660.0), row], vec![px(end), row], -1.0);
            t.next_can_start = can;
            t
        };
        let mut apart = Vec::new();
        let mut mixed = Vec::new();
        for k in 0..40 {
            let step = f64::from(k % 4);
            apart.push(run(0.0, 636.0 + step, 0b01));
            apart.push(run(0.2, 632.0 + step, 0b10));
            mixed.push(run(0.0, 632.0 + 2.0 * step, 0b01));
            mixed.push(run(0.2, 632.0 + 2.0 * step + 1.0, 0b10));
        }
        let params = PartitionParams::default();
        let sides = |exp: &Experience| -> Vec<(f64, f64)> {
            let p = partition(exp, &params, &mut rng::seeded(2));
            p.partitions
                .iter()
                .map(|q| {
                    let ends: Vec<f64> = q
                        .transitions()
                        .iter()
                        .map(|&t| exp.transitions[t].next_state[0] * 768.0)
                        .collect();
                    let lo = ends.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = ends.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    (lo.round(), hi.round())
                })
                .collect()
        };
        let exp = experience(&["x", "y"], "(go_left, {})", apart.clone());
        let mut got = sides(&exp);
        got.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert_eq!(got, vec![(632.0, 635.0), (636.0, 639.0)]);
        // The same runs with nothing recorded about what can start next: one partition.
        let blind: Vec<Transition> = apart
            .into_iter()
            .map(|mut t| {
                t.next_can_start = 0;
                t
            })
            .collect();
        assert_eq!(
            sides(&experience(&["x", "y"], "(go_left, {})", blind)).len(),
            1
        );
        // The rows' ends interleaved on x: nothing to cut at.
        assert_eq!(
            sides(&experience(&["x", "y"], "(go_left, {})", mixed)).len(),
            1
        );
    }

    /// A gold put in the bag: four runs, each ending bit for bit in the same place, among
    /// fifty of another effect. Too few for DBSCAN's five; an effect with `min_repeats` 3.
    #[test]
    fn an_effect_repeated_exactly_is_a_cluster_however_rare() {
        let mut transitions: Vec<Transition> = (0..50)
            .map(|i| transition(vec![0.1 + 0.002 * i as f64, 0.0], vec![0.9, 0.0], -1.0))
            .collect();
        for i in 0..4 {
            transitions.push(transition(
                vec![0.6, 0.001 * i as f64],
                vec![0.6, 1.0],
                -1.0,
            ));
        }
        // Two alike but not equal: noise still.
        transitions.push(transition(vec![0.4, 0.0], vec![0.4, 0.5], -1.0));
        transitions.push(transition(vec![0.4, 0.0], vec![0.4, 0.5000001], -1.0));
        let exp = experience(&["x", "bag"], "(interact, {})", transitions);
        let p = partition(&exp, &PartitionParams::default(), &mut rng::seeded(1));
        let sizes: Vec<usize> = p.partitions.iter().map(|q| q.len()).collect();
        assert_eq!(sizes, vec![50, 4], "{sizes:?}");
        assert_eq!(p.noise[0], vec![54, 55]);
        let never = PartitionParams {
            min_repeats: 0,
            ..Default::default()
        };
        let p = partition(&exp, &never, &mut rng::seeded(1));
        assert_eq!(p.partitions.len(), 1);
        assert_eq!(p.noise[0], vec![50, 51, 52, 53, 54, 55]);
    }

    /// Two angles redrawn together in a square of side 0.15: 150 runs are too sparse for
    /// DBSCAN at the least radius (a few points per 0.01-ball), which cuts them into
    /// fragments and noise; the radius from the group's own k-distances makes them one
    /// effect. Exact repeats (k-distance 0) keep the least radius.
    #[test]
    fn a_sparse_noisy_effect_is_one_cluster_and_exact_repeats_keep_the_least_radius() {
        let mut r = rng::seeded(11);
        let mut transitions = Vec::new();
        for _ in 0..150 {
            let x = rng::uniform(&mut r, 0.0, 1.0);
            let a = rng::uniform(&mut r, 0.85, 1.0);
            let b = rng::uniform(&mut r, 0.0, 0.15);
            transitions.push(transition(vec![x, 0.1, 0.9], vec![x, a, b], -1.0));
        }
        // The variables' ranges: 0 … 1.
        transitions.push(transition(vec![0.5, 0.0, 1.0], vec![0.5, 1.0, 0.0], -1.0));
        let exp = experience(&["x", "a", "b"], "(interact, {})", transitions);
        let params = PartitionParams::default();
        let p = partition(&exp, &params, &mut rng::seeded(1));
        let big: Vec<&Outcome> = p
            .partitions
            .iter()
            .flat_map(|q| &q.outcomes)
            .filter(|o| o.mask == vec![1, 2])
            .collect();
        assert_eq!(big.len(), 1, "{:?}", p.partitions);
        assert!(
            big[0].transitions.len() >= 140,
            "{}",
            big[0].transitions.len()
        );
        let fixed = PartitionParams {
            eps_knn_factor: 0.0,
            ..Default::default()
        };
        let q = partition(&exp, &fixed, &mut rng::seeded(1));
        let clustered: usize = q.partitions.iter().map(|q| q.len()).sum();
        assert!(clustered < 100, "{clustered} of 151 clustered at eps 0.01");
        // Two deterministic ends 0.02 apart, each repeated exactly: the least radius.
        let rows: Vec<Vec<f64>> = (0..100)
            .map(|i| vec![0.5 + 0.02 * (i % 2) as f64])
            .collect();
        let refs: Vec<&[f64]> = rows.iter().map(|r| r.as_slice()).collect();
        assert_eq!(effect_eps(&refs, 1, 0.1, &params), params.eps);
        let labels = dbscan(&refs, 1, effect_eps(&refs, 1, 0.1, &params), 5);
        assert_ne!(labels[0], labels[1]);
    }

    /// A landing spot spread over five whole pixels, observed at 72 pixels to the unit (so a
    /// pixel is 0.014, more than the least radius 0.01): one effect, not one per pixel; the
    /// same spot at 720 pixels to the unit, and two exact ends one such step apart, are left
    /// to the least radius.
    #[test]
    fn values_one_step_of_the_data_grid_apart_are_one_effect() {
        let params = PartitionParams::default();
        let rows: Vec<Vec<f64>> = (0..200).map(|i| vec![(i % 5) as f64 / 72.0]).collect();
        let refs: Vec<&[f64]> = rows.iter().map(|r| r.as_slice()).collect();
        assert!((resolution(&refs, 1) - 1.0 / 72.0).abs() < 1e-12);
        let eps = effect_eps(&refs, 1, 0.1, &params);
        assert!(eps >= 1.0 / 72.0, "{eps}");
        let labels = dbscan(&refs, 1, eps, 5);
        assert!(
            labels.iter().all(|l| *l == labels[0] && l.is_some()),
            "{labels:?}"
        );
        let cut = dbscan(&refs, 1, params.eps, 5);
        assert!(
            cut.iter().any(|l| *l != cut[0]),
            "the least radius alone cuts it"
        );
        // Finer than the least radius: the least radius.
        let fine: Vec<Vec<f64>> = (0..200).map(|i| vec![(i % 5) as f64 / 720.0]).collect();
        let refs: Vec<&[f64]> = fine.iter().map(|r| r.as_slice()).collect();
        assert_eq!(effect_eps(&refs, 1, 0.1, &params), params.eps);
        // Two exact ends 1/72 apart are no grid: they stay two effects.
        let two: Vec<Vec<f64>> = (0..200).map(|i| vec![(i % 2) as f64 / 72.0]).collect();
        let refs: Vec<&[f64]> = two.iter().map(|r| r.as_slice()).collect();
        assert_eq!(resolution(&refs, 1), 0.0);
        assert_eq!(effect_eps(&refs, 1, 0.1, &params), params.eps);
    }

    /// Two effects of one option from different floors (y = 0.3 and y = 0.5), their start
    /// states scattered over eight variables the effects do not depend on: the smaller set's
    /// points are all within the larger's nearest-neighbour spacing in 10-D, but none is near
    /// its values of y. Not one partition.
    #[test]
    fn start_sets_apart_on_one_variable_do_not_overlap_however_sparse() {
        let mut r = rng::seeded(12);
        let mut transitions = Vec::new();
        let state = |y: f64, r: &mut Rng| -> Vec<f64> {
            let mut s = vec![0.5, y];
            s.extend((0..8).map(|_| rng::uniform(r, 0.0, 1.0)));
            s.extend([0.0, 0.0]);
            s
        };
        for (n, y, v) in [(40, 0.3, 10), (8, 0.5, 11)] {
            for _ in 0..n {
                let s = state(y, &mut r);
                let mut next = s.clone();
                next[v] = 1.0;
                transitions.push(transition(s, next, -1.0));
            }
        }
        let names: Vec<String> = (0..12).map(|v| format!("v{v}")).collect();
        let names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
        let exp = experience(&names, "(interact, {})", transitions);
        let p = partition(&exp, &PartitionParams::default(), &mut rng::seeded(1));
        let sizes: Vec<usize> = p.partitions.iter().map(|q| q.len()).collect();
        assert_eq!(sizes, vec![40, 8]);
    }
}
