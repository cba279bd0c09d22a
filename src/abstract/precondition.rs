//! Stage 2: the precondition (initiation set) of each partition as a probabilistic classifier.
//!
//! Takes the partition's start states (positives) and the states where it cannot start
//! (negatives: where the option was not executable, and the other partitions' start states);
//! gives a [`Precondition`]: P(the partition can start | state), over the variables that
//! matter. Follows Skills to Symbols (Konidaris et al., JAIR 2018) and its reference
//! implementation: an RBF SVM with balanced class weights, 3-fold cross-validation, backward
//! feature selection (a variable stays when dropping it costs more than 0.02 of CV score; if
//! none does, the best single one; then a variable that adds more than 0.001 comes back) and
//! Platt-scaled probabilities. The probabilities' sigmoid is fitted on out-of-fold decision
//! values (as libsvm does).
//!
//! Where it departs from the reference:
//! - **Hyper-parameters, a scale rule**: γ = m / s², s² the mean squared distance between
//!   two points of the sample over the variables in use (= 2 Σ Var(x_v); scikit-learn's
//!   `gamma = "scale"` is m = 2), recomputed for every subset of variables the selection
//!   tries, so that a kernel spans the same share of the data whatever the variables' units
//!   and however many are kept (a fixed γ is twice as wide, relative to the data, on 2
//!   variables as on 8). (C, m) is chosen by cross-validation on all candidate variables
//!   from a small grid ([`ClassifierParams::grid`]: (4, 4) and (8, 8)). On the Treasure
//!   Game's 2-variable preconditions (s² ≈ 0.27) that is γ ≈ 15–30, about the fixed 8–16
//!   that worked there before; on all nine variables (s² ≈ 2.2) γ ≈ 2–4, smoother.
//! - **A nearest-neighbour check** in the backward selection ([`Neighbours`]): a variable is
//!   also kept when dropping it puts a negative among the 5 nearest neighbours of more than
//!   a tenth of the positives. Balanced accuracy cannot see a small class lose its
//!   separation: nine gold pickups in one cell of a row, the row's few negatives a fraction
//!   of a percent of the score, the column was dropped and the operator needed only the row.
//!   A variable the check keeps needs no fit. The check draws its own sample: up to 300
//!   positives, and every group of negatives at the positives' rate (up to 2700 negatives in
//!   all, [`subsample_at_rate`]), so that a sibling partition's density beside the positives
//!   is the data's; equal shares over 40 groups had kept a dozen of a 1,331-run sibling
//!   against 500 positives, and the check saw the positives clean. In the forward step a
//!   variable comes back on a gain of more than 0.02, or of more than 0.001 that also
//!   separates more positives.
//! - **Sequential backward selection**: each variable is tried without those already
//!   dropped (against the scores on all candidates), not each alone: two variables that say
//!   the same (a pair of coupled levers) were both dropped, each because the other was there.
//! - **Samples**: the selection runs on 300 points, the final fit on 500 (a rare class keeps
//!   up to half of them, every negative group its share); the kernel's rows are computed as
//!   the solver asks for them ([`svm::LazyKernel`]); the selection's fits stop at a KKT
//!   violation of 1e-2 (the final fit at libsvm's 1e-3).
//! - Negatives in groups that weigh the same, and a consistency check ([`consistent`]).
//! - **Bounds** ([`Precondition::bounds`], [`edge_bounds`]) where the data draw a boundary a
//!   step wide and the kernel, wide enough for the rest of the map, cannot: a lever's reach
//!   ends 3 px from the foot of a ladder.

use super::partition::{join, root};
use super::svm::{self, KernelRows, Platt, Svm, SvmParams};
use crate::rng::{self, Rng};

/// Settings of the classifier stage.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassifierParams {
    /// (C, m) settings searched by cross-validation; the RBF width is γ = m / s², s² the
    /// mean squared distance between two sample points over the variables in use.
    pub grid: Vec<(f64, f64)>,
    /// Number of cross-validation folds.
    pub folds: usize,
    /// Samples kept for the final fit (class ratio kept).
    pub max_samples: usize,
    /// Samples kept for the feature selection and the grid search.
    pub max_select_samples: usize,
    /// The solver's stopping tolerance in the feature selection and the grid search (the
    /// final fit uses libsvm's 1e-3): their fits only compare held-out signs.
    pub select_eps: f64,
    /// A variable is kept when dropping it costs more than this much CV score.
    pub drop_threshold: f64,
    /// A dropped variable comes back when adding it gains more than this and keeps more
    /// positives apart from their negative neighbours, or more than `drop_threshold`.
    pub add_threshold: f64,
    /// Neighbours of a positive in the nearest-neighbour check ([`Neighbours`]).
    pub neighbours: usize,
    /// Positives (at most) whose neighbours the check examines.
    pub max_neighbour_points: usize,
    /// Positives kept for the nearest-neighbour check.
    pub max_neighbour_positives: usize,
    /// Negatives kept for the nearest-neighbour check, every group at the positives' rate
    /// while they fit ([`subsample_at_rate`]).
    pub max_neighbour_samples: usize,
    /// A variable is kept when dropping it puts a negative among the nearest neighbours of
    /// more than this share of the positives.
    pub separation_drop: f64,
    /// Samples kept for the consistency check ([`consistent`]).
    pub max_conflict_samples: usize,
    /// Two states coincide on a variable when they differ by at most this share of its range.
    pub coincide: f64,
    /// A variable separates two sets when they lie this share of its range apart.
    pub separate: f64,
    /// Points a region of conflicts needs (at least two of each label) to count.
    pub min_conflict_points: usize,
    /// The chance below which a region's positives lying together on a variable, with few of
    /// its negatives among them, is not taken for luck ([`span_chance`]); shared among the
    /// candidate variables.
    pub span_level: f64,
}

impl Default for ClassifierParams {
    fn default() -> Self {
        ClassifierParams {
            grid: vec![(4.0, 4.0), (8.0, 8.0)],
            folds: 3,
            max_samples: 500,
            max_select_samples: 300,
            select_eps: 1e-2,
            drop_threshold: 0.02,
            add_threshold: 0.001,
            neighbours: 5,
            max_neighbour_points: 100,
            max_neighbour_positives: 300,
            max_neighbour_samples: 2700,
            separation_drop: 0.1,
            max_conflict_samples: 3000,
            coincide: 0.02,
            separate: 0.25,
            min_conflict_points: 6,
            span_level: 1e-3,
        }
    }
}

impl ClassifierParams {
    /// The reference's grid: C ∈ {1, 3, …, 15}, γ ∈ {4, 6, …, 20}, on up to 10,000 samples.
    pub fn reference() -> Self {
        let mut grid = Vec::new();
        for c in (1..=15).step_by(2) {
            for g in (4..=20).step_by(2) {
                grid.push((c as f64, g as f64));
            }
        }
        ClassifierParams {
            grid,
            max_samples: 10_000,
            max_select_samples: 10_000,
            ..Default::default()
        }
    }
}

/// A learned precondition: P(can start | state).
#[derive(Debug, Clone, PartialEq)]
pub struct Precondition {
    /// The state variables it reads, in increasing order.
    pub variables: Vec<usize>,
    /// The model's input is the state's values of [`Precondition::variables`], in order.
    pub model: Classifier,
    /// Balanced-accuracy cross-validation score of the chosen model.
    pub cv_score: f64,
    /// Box constraint C of the chosen model (0 for a constant).
    pub c: f64,
    /// RBF width γ of the chosen model (0 for a constant).
    pub gamma: f64,
    /// Bounds the state must also lie within: `(variable, low, high)`, a boundary the
    /// data draw sharper than the kernel can ([`edge_bounds`]).
    pub bounds: Vec<(usize, f64, f64)>,
}

/// How a precondition maps a state to a probability.
#[derive(Debug, Clone, PartialEq)]
pub enum Classifier {
    /// All samples had one label (or there were none): this probability everywhere.
    Constant(f64),
    /// An RBF SVM whose decision value goes through a Platt sigmoid.
    Svm {
        /// The machine, over the precondition's variables.
        svm: Svm,
        /// The sigmoid fitted to the machine's out-of-fold decision values.
        platt: Platt,
    },
}

impl Precondition {
    /// P(can start | state): the SVM's decision through its Platt sigmoid.
    pub fn probability(&self, state: &[f64]) -> f64 {
        if !self.within(state) {
            return 0.0;
        }
        match &self.model {
            Classifier::Constant(p) => *p,
            Classifier::Svm { svm, platt } => platt.probability(self.decision(svm, state)),
        }
    }

    /// Whether the classifier accepts `state`: the sign of the SVM's decision, the rule
    /// its cross-validation scored. Trained with balanced class weights, the decision
    /// does not lean towards the larger class; the Platt sigmoid, fitted to the raw
    /// counts, does: for a partition of 16 runs among 28,000 negatives it stays below 0.5
    /// even where every decision is positive (the twin vaults' treasure pickups, seed 3).
    pub fn accepts(&self, state: &[f64]) -> bool {
        if !self.within(state) {
            return false;
        }
        match &self.model {
            Classifier::Constant(p) => *p >= 0.5,
            Classifier::Svm { svm, .. } => self.decision(svm, state) >= 0.0,
        }
    }

    /// Whether `state` lies within [`Precondition::bounds`].
    pub fn within(&self, state: &[f64]) -> bool {
        self.bounds
            .iter()
            .all(|&(v, lo, hi)| lo <= state[v] && state[v] <= hi)
    }

    fn decision(&self, svm: &Svm, state: &[f64]) -> f64 {
        let d = self.variables.len();
        let mut buf = [0.0f64; 32];
        let mut heap = Vec::new();
        let x: &mut [f64] = if d <= buf.len() {
            &mut buf[..d]
        } else {
            heap.resize(d, 0.0);
            &mut heap
        };
        for (k, &v) in self.variables.iter().enumerate() {
            x[k] = state[v];
        }
        svm.decision(x)
    }
}

/// Keeps at most `max` of the points. `groups[0]` are the positives, the others groups of
/// negatives. The positives keep their share, or up to half of the sample when rare (an
/// initiation set met 40 times among 40,000 states would otherwise keep one point); the
/// negatives' budget is shared equally among their groups, a small group keeping all of its
/// points and leaving the rest to the others. Returns the points and each one's group.
fn subsample<'a>(
    groups: &[&[&'a [f64]]],
    max: usize,
    rng: &mut Rng,
) -> (Vec<&'a [f64]>, Vec<usize>) {
    let total: usize = groups.iter().map(|g| g.len()).sum();
    let mut take: Vec<usize> = groups.iter().map(|g| g.len()).collect();
    if total > max {
        let npos = groups[0].len();
        let share = (npos as f64 * max as f64 / total as f64).round() as usize;
        let negs = total - npos;
        let np = share
            .max(npos.min(max / 2))
            .min(npos)
            .min(max.saturating_sub(negs.min(max / 2)));
        take[0] = np;
        let cap: Vec<usize> = groups.iter().map(|g| g.len()).collect();
        for t in take.iter_mut().skip(1) {
            *t = 0;
        }
        water_fill(&mut take, &cap, max - np);
    }
    draw(groups, &take, rng)
}

/// Shares `budget` among the negative groups (1..): each open group in turn gets an equal
/// share, up to its `cap`, until the budget or the groups run out (small groups whole, the
/// large ones the rest).
fn water_fill(take: &mut [usize], cap: &[usize], mut budget: usize) {
    let mut open: Vec<usize> = (1..cap.len()).filter(|&g| cap[g] > 0).collect();
    while budget > 0 && !open.is_empty() {
        let each = (budget / open.len()).max(1);
        let mut next = Vec::new();
        for &g in &open {
            if budget == 0 {
                break;
            }
            let add = (cap[g] - take[g]).min(each).min(budget);
            take[g] += add;
            budget -= add;
            if take[g] < cap[g] {
                next.push(g);
            }
        }
        open = next;
    }
}

/// `take[g]` points of each group, drawn with [`choose`], and each point's group.
fn draw<'a>(
    groups: &[&[&'a [f64]]],
    take: &[usize],
    rng: &mut Rng,
) -> (Vec<&'a [f64]>, Vec<usize>) {
    let mut pts = Vec::new();
    let mut grp = Vec::new();
    for (g, set) in groups.iter().enumerate() {
        for i in choose(set.len(), take[g], rng) {
            pts.push(set[i]);
            grp.push(g);
        }
    }
    (pts, grp)
}

/// Keeps up to `max_positives` of the positives (`groups[0]`) and draws every group of
/// negatives at the same rate as the positives, so that the sample's density of each group
/// near a positive is the data's: a sibling partition of 1,331 runs beside one of 2,495 keeps
/// its ratio, where [`subsample`]'s equal shares over 40 groups kept 12 of its runs against
/// 500 positives, and a nearest-neighbour test then saw the positives clean. At most
/// `budget` negatives in all: when the groups at that rate hold more, the budget is
/// water-filled (small groups whole, the large ones, at a lower rate, the rest).
fn subsample_at_rate<'a>(
    groups: &[&[&'a [f64]]],
    max_positives: usize,
    budget: usize,
    rng: &mut Rng,
) -> (Vec<&'a [f64]>, Vec<usize>) {
    let npos = groups[0].len();
    let mut take: Vec<usize> = vec![0; groups.len()];
    take[0] = npos.min(max_positives);
    let rate = if npos == 0 {
        1.0
    } else {
        take[0] as f64 / npos as f64
    };
    let want: Vec<usize> = groups
        .iter()
        .map(|g| ((g.len() as f64 * rate).ceil() as usize).min(g.len()))
        .collect();
    water_fill(&mut take, &want, budget);
    draw(groups, &take, rng)
}

/// `k` distinct indices of 0..n in increasing order (a partial Fisher–Yates shuffle).
pub fn choose(n: usize, k: usize, rng: &mut Rng) -> Vec<usize> {
    if k >= n {
        return (0..n).collect();
    }
    let mut out = if k * 4 < n {
        // Few of many: the same swaps on a sparse copy of 0..n (the positions moved so far).
        // (Only looked up: the hasher does not change the draw.)
        let mut moved: std::collections::HashMap<usize, usize, svm::BuildMix> =
            std::collections::HashMap::with_capacity_and_hasher(2 * k, svm::BuildMix);
        for i in 0..k {
            let j = i + rng::below(rng, (n - i) as u64) as usize;
            let vi = moved.get(&i).copied().unwrap_or(i);
            let vj = moved.get(&j).copied().unwrap_or(j);
            moved.insert(i, vj);
            moved.insert(j, vi);
        }
        (0..k).map(|i| moved[&i]).collect()
    } else {
        let mut idx: Vec<usize> = (0..n).collect();
        for i in 0..k {
            let j = i + rng::below(rng, (n - i) as u64) as usize;
            idx.swap(i, j);
        }
        idx.truncate(k);
        idx
    };
    out.sort_unstable();
    out
}

/// A labelled sample with its groups (0: positives) and a fold assignment stratified by group.
struct Sample<'a> {
    points: Vec<&'a [f64]>,
    labels: Vec<bool>,
    group: Vec<usize>,
    fold: Vec<usize>,
    folds: usize,
    /// Per variable: the population variance of its values in the sample.
    var: Vec<f64>,
    /// Per variable: the width of its values in the sample.
    range: Vec<f64>,
    /// The solver's stopping tolerance.
    eps: f64,
}

/// Per row of `rows`: the positives (group 0) weigh half of the whole, the negatives the
/// other half shared equally among their groups: n / (2 n_0) for a positive, n / (2 G n_g)
/// for a negative of group g, G the negative groups present among `rows`, n_g the rows of
/// its group. (Every group one share, positives included, left the positives 1/G of the
/// weight: with 60 negative groups, a machine that rejected all 16 of a treasure pickup's
/// runs lost 1/61 of its score.)
fn group_weights(rows: &[usize], group: &[usize]) -> Vec<f64> {
    let mut count: std::collections::BTreeMap<usize, usize> = Default::default();
    for &r in rows {
        *count.entry(group[r]).or_default() += 1;
    }
    let n = rows.len() as f64;
    let negatives = count.keys().filter(|&&g| g != 0).count() as f64;
    let classes = (count.contains_key(&0) as usize as f64) + (negatives > 0.0) as usize as f64;
    rows.iter()
        .map(|&r| {
            let g = group[r];
            let share = if g == 0 { 1.0 } else { 1.0 / negatives };
            n * share / (classes * count[&g] as f64)
        })
        .collect()
}

impl<'a> Sample<'a> {
    fn new(
        points: Vec<&'a [f64]>,
        group: Vec<usize>,
        folds: usize,
        eps: f64,
        rng: &mut Rng,
    ) -> Sample<'a> {
        let mut fold = vec![0; group.len()];
        let ngroups = group.iter().max().map_or(0, |m| m + 1);
        let mut dealt = 0usize;
        for g in 0..ngroups {
            let mut members: Vec<usize> = (0..group.len()).filter(|&i| group[i] == g).collect();
            // Shuffle, then deal round-robin (continuing across groups, so that small groups
            // do not all start in fold 0).
            for i in (1..members.len()).rev() {
                let j = rng::below(rng, (i + 1) as u64) as usize;
                members.swap(i, j);
            }
            for &m in &members {
                fold[m] = dealt % folds;
                dealt += 1;
            }
        }
        let labels = group.iter().map(|&g| g == 0).collect();
        let dim = points.first().map_or(0, |p| p.len());
        let n = points.len().max(1) as f64;
        let mut var = vec![0.0; dim];
        let mut range = vec![0.0; dim];
        for v in 0..dim {
            let mean = points.iter().map(|p| p[v]).sum::<f64>() / n;
            var[v] = points
                .iter()
                .map(|p| (p[v] - mean) * (p[v] - mean))
                .sum::<f64>()
                / n;
            let (lo, hi) = points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                    (l.min(p[v]), h.max(p[v]))
                });
            range[v] = (hi - lo).max(0.0);
        }
        Sample {
            points,
            labels,
            group,
            fold,
            folds,
            var,
            range,
            eps,
        }
    }

    fn svm_params(&self, c: f64, gamma: f64) -> SvmParams {
        SvmParams {
            eps: self.eps,
            ..SvmParams::new(c, gamma)
        }
    }

    fn flat(&self, vars: &[usize]) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.points.len() * vars.len());
        for p in &self.points {
            out.extend(vars.iter().map(|&v| p[v]));
        }
        out
    }

    /// The RBF width for the variables `vars` and the grid's multiplier `m`: γ = m / s², s²
    /// the mean squared distance between two points of the sample over `vars` (2 Σ Var(x_v),
    /// scikit-learn's "scale" rule up to the factor). A kernel then spans the same share of
    /// the data whatever the variables' units and however many of them are kept.
    fn gamma(&self, vars: &[usize], m: f64) -> f64 {
        let s2: f64 = 2.0 * vars.iter().map(|&v| self.var[v]).sum::<f64>();
        if s2 > 0.0 {
            m / s2
        } else {
            m
        }
    }

    /// Group-balanced accuracy of k-fold CV and the out-of-fold decision values, at C = `c`
    /// and γ = [`Sample::gamma`]`(vars, m)`.
    fn cv(&self, vars: &[usize], c: f64, m: f64) -> (f64, Vec<f64>) {
        let flat = self.flat(vars);
        let gamma = self.gamma(vars, m);
        let mut k = svm::LazyKernel::new(&flat, vars.len(), gamma);
        self.cv_on(&mut k, c, gamma)
    }

    /// [`Sample::cv`], then the machine on the whole sample at the same γ,
    /// the fit reading the kernel rows the cross-validation computed.
    fn cv_and_fit(&self, vars: &[usize], c: f64, m: f64) -> (f64, Vec<f64>, Svm) {
        let flat = self.flat(vars);
        let gamma = self.gamma(vars, m);
        let mut k = svm::LazyKernel::new(&flat, vars.len(), gamma);
        let (score, dec) = self.cv_on(&mut k, c, gamma);
        let svm = self.fit_on(&mut k, &flat, vars.len(), c, gamma);
        (score, dec, svm)
    }

    /// [`Sample::cv`] on the kernel `k` (of the sample over the variables, at `gamma`).
    fn cv_on(&self, k: &mut svm::LazyKernel, c: f64, gamma: f64) -> (f64, Vec<f64>) {
        let n = self.labels.len();
        let mut dec = vec![0.0; n];
        for f in 0..self.folds {
            let train: Vec<usize> = (0..n).filter(|&i| self.fold[i] != f).collect();
            let test: Vec<usize> = (0..n).filter(|&i| self.fold[i] == f).collect();
            let labels: Vec<bool> = train.iter().map(|&i| self.labels[i]).collect();
            if labels.iter().all(|&l| l) || labels.iter().all(|&l| !l) {
                let v = if labels.first() == Some(&true) {
                    1.0
                } else {
                    -1.0
                };
                for &i in &test {
                    dec[i] = v;
                }
                continue;
            }
            let w = group_weights(&train, &self.group);
            let (coef, rho) = svm::solve_rows(k, &train, &labels, &w, &self.svm_params(c, gamma));
            for &i in &test {
                dec[i] = -rho;
            }
            // Every point with a non-zero coefficient has its kernel row: the solver moved it.
            let at: Vec<usize> = test.iter().map(|&i| k.class(i)).collect();
            for (t, &r) in train.iter().enumerate() {
                if coef[t] != 0.0 {
                    k.prepare(r);
                    let row = k.row(r);
                    for (&i, &c) in test.iter().zip(&at) {
                        dec[i] += coef[t] * row[c];
                    }
                }
            }
        }
        (group_accuracy(&dec, &self.group), dec)
    }

    /// The machine on the whole sample, on the kernel `k` of `flat` (the sample over `dim`
    /// variables) at `gamma`.
    fn fit_on(&self, k: &mut svm::LazyKernel, flat: &[f64], dim: usize, c: f64, gamma: f64) -> Svm {
        let n = self.labels.len();
        let rows: Vec<usize> = (0..n).collect();
        let w = group_weights(&rows, &self.group);
        let (coef, rho) = svm::solve_rows(k, &rows, &self.labels, &w, &self.svm_params(c, gamma));
        Svm::from_solution(flat, dim, &rows, &coef, rho, gamma)
    }
}

/// The nearest-neighbour check of the backward selection: whether the positives stay apart
/// from the negatives around them. For each of (up to `max_points` of) the positives, its
/// `k` nearest other points of the sample over the variables (each scaled by its width in
/// the sample; every point as near as the k-th counts too, as states on a grid tie); the
/// score is the share of those positives whose neighbours are all positives. A variable
/// whose removal puts a negative among the neighbours of more than
/// [`ClassifierParams::separation_drop`] of the positives is kept. That is what the
/// cross-validation misses for a small class: a handful of positives in one cell of a row,
/// the row's few negatives near them a fraction of a percent of a balanced accuracy, but
/// among every positive's neighbours once the column is dropped. Per-variable squared
/// differences are computed once, and the distances over the variables the selection still
/// holds are kept, so that the score without one more variable is a subtraction (exact, the
/// squared differences rounded to multiples of 2^-40) rather than a sum over the others.
///
/// A variable takes few distinct values in a sample (a floor, a lever's two positions): the
/// squared differences from a positive are kept per distinct value, each point reading its
/// value's entry, the same number as a pass over the points computes.
struct Neighbours {
    /// Per variable (position in `vars`), per point: the offset of the point's value in a
    /// positive's table (`tab`).
    at: Vec<Vec<u32>>,
    /// Entries of one positive's table: the distinct values of every variable, in turn.
    width: usize,
    /// Per evaluated positive, `width` entries: per variable, per distinct value, the scaled
    /// squared difference.
    tab: Vec<f64>,
    /// Per evaluated positive, per point: the squared distance over all the variables.
    full: Vec<f64>,
    /// The evaluated positives (points).
    from: Vec<usize>,
    /// The points are numbered negatives first, then positives, each in the sample's order
    /// (so that the passes over the negatives read contiguous values): the negatives are
    /// points 0..`negatives`, the positives the rest.
    negatives: usize,
    n: usize,
    k: usize,
}

impl Neighbours {
    fn new(sample: &Sample, vars: &[usize], k: usize, max_points: usize) -> Neighbours {
        let n = sample.points.len();
        // The sample's points in this numbering: negatives, then positives.
        let order: Vec<usize> = (0..n)
            .filter(|&i| !sample.labels[i])
            .chain((0..n).filter(|&i| sample.labels[i]))
            .collect();
        let negatives = (0..n).filter(|&i| !sample.labels[i]).count();
        let from: Vec<usize> = (negatives..n).take(max_points).collect();
        // Per variable: its distinct values (by bits) and each point's.
        let mut at: Vec<Vec<u32>> = Vec::with_capacity(vars.len());
        let mut values: Vec<f64> = Vec::new();
        let mut offset: Vec<usize> = Vec::with_capacity(vars.len());
        for &v in vars {
            let col: Vec<f64> = order.iter().map(|&i| sample.points[i][v]).collect();
            let (class, rep) = super::svm::classes(&col, 1, n);
            let base = values.len();
            offset.push(base);
            values.extend(rep.iter().map(|&r| col[r]));
            at.push(class.iter().map(|&c| (base + c) as u32).collect());
        }
        let width = values.len();
        let mut tab = vec![0.0; from.len() * width];
        for (a, &i) in from.iter().enumerate() {
            let t = &mut tab[a * width..(a + 1) * width];
            for (vp, &v) in vars.iter().enumerate() {
                let w = sample.range[v];
                let x = sample.points[order[i]][v];
                let end = offset.get(vp + 1).copied().unwrap_or(width);
                for u in offset[vp]..end {
                    t[u] = if w > 0.0 {
                        let d = (values[u] - x) / w;
                        quantize(d * d)
                    } else {
                        0.0
                    };
                }
            }
        }
        let mut full = vec![0.0; from.len() * n];
        for a in 0..from.len() {
            let t = &tab[a * width..(a + 1) * width];
            let d = &mut full[a * n..(a + 1) * n];
            for col in &at {
                for (x, &u) in d.iter_mut().zip(col) {
                    *x += t[u as usize];
                }
            }
        }
        Neighbours {
            at,
            width,
            tab,
            full,
            from,
            negatives,
            n,
            k,
        }
    }

    /// The score over all the variables.
    fn separated(&self) -> f64 {
        let n = self.n;
        self.score(|a, i| self.clean(i, &self.full[a * n..(a + 1) * n]))
    }

    /// The distances over all the variables, per evaluated positive, per point, taken out
    /// (after [`Neighbours::separated`], the only reader): the start of
    /// [`Neighbours::drop_from`].
    fn take_distances(&mut self) -> Vec<f64> {
        std::mem::take(&mut self.full)
    }

    /// The score over the variables that `dist` (from [`Neighbours::take_distances`],
    /// some dropped) covers, less the one at position `v`. Exact: every entry of a table is a
    /// multiple of 2^-40 (see [`quantize`]), so a sum less a term is the sum of the others.
    fn separated_without(&self, dist: &[f64], v: usize) -> f64 {
        let (n, w) = (self.n, self.width);
        let col = &self.at[v][..n];
        // A positive's distances in a row that stays in cache, then read as often as needed.
        let mut row = vec![0.0; n];
        self.score(|a, i| {
            let t = &self.tab[a * w..(a + 1) * w];
            for ((r, &x), &u) in row.iter_mut().zip(&dist[a * n..(a + 1) * n]).zip(col) {
                *r = x - t[u as usize];
            }
            self.clean(i, &row)
        })
    }

    /// Takes the variable at position `v` out of `dist`.
    fn drop_from(&self, dist: &mut [f64], v: usize) {
        let (n, w) = (self.n, self.width);
        let col = &self.at[v][..n];
        for (a, d) in dist.chunks_mut(n).enumerate() {
            let t = &self.tab[a * w..(a + 1) * w];
            for (x, &u) in d.iter_mut().zip(col) {
                *x -= t[u as usize];
            }
        }
    }

    /// The score over the variables at the positions of `vars` where `used` is true.
    fn separated_on(&self, used: &[bool]) -> f64 {
        let (n, w) = (self.n, self.width);
        let cols: Vec<&[u32]> = self
            .at
            .iter()
            .zip(used)
            .filter(|(_, &u)| u)
            .map(|(c, _)| &c[..n])
            .collect();
        let mut row = vec![0.0; n];
        self.score(|a, i| {
            let t = &self.tab[a * w..(a + 1) * w];
            // Each point's sum from 0 in the variables' order, as one sum per point would.
            row.fill(0.0);
            for col in &cols {
                for (r, &u) in row.iter_mut().zip(*col) {
                    *r += t[u as usize];
                }
            }
            self.clean(i, &row)
        })
    }

    /// The score: the share of the evaluated positives for which `clean(a, i)` holds (the
    /// a-th of them, point i).
    fn score(&self, mut clean: impl FnMut(usize, usize) -> bool) -> f64 {
        if self.from.is_empty() {
            return 1.0;
        }
        let mut total = 0.0;
        for (a, &i) in self.from.iter().enumerate() {
            if self.n < 2 || self.k == 0 {
                continue;
            }
            total += clean(a, i) as u8 as f64;
        }
        total / self.from.len() as f64
    }

    /// Whether the neighbours of point `i` (a positive) are all positives, `d` its distances
    /// to every point.
    fn clean(&self, i: usize, d: &[f64]) -> bool {
        let nn = self.negatives;
        let k = self.k.min(self.n - 1);
        let (negatives, positives) = d.split_at(nn.min(d.len()));
        // The nearest negative, in four independent minima (one chain would wait on
        // every comparison); the order of a minimum does not change it.
        let mut low = [f64::INFINITY; 4];
        let mut quads = negatives.chunks_exact(4);
        for q in &mut quads {
            for (l, &x) in low.iter_mut().zip(q) {
                *l = if x < *l { x } else { *l };
            }
        }
        for &x in quads.remainder() {
            low[0] = if x < low[0] { x } else { low[0] };
        }
        let negative = low.iter().copied().fold(f64::INFINITY, f64::min);
        // The neighbours (every point within the k-th distance of another point) are
        // clean when the nearest negative lies beyond them (sums that differ by rounding
        // only, a subtracted variable, still tie): when fl(kth + 1e-9) < negative.
        // x ↦ fl(x + 1e-9) is monotone, so that holds exactly when k of the other points
        // have fl(d + 1e-9) < negative, all of them positives (a negative's d is at
        // least the nearest's): a count, with no k nearest to sort, that can stop at k.
        let mut count = 0usize;
        for (j, &x) in (nn..).zip(positives) {
            if j != i && x + 1e-9 < negative {
                count += 1;
                if count >= k {
                    break;
                }
            }
        }
        count >= k
    }
}

/// `x` (in 0..=1) to the nearest multiple of 2^-40: sums of up to 2^13 of them, and such
/// sums less some of their terms, are exact in an `f64`, whatever the order.
fn quantize(x: f64) -> f64 {
    const SCALE: f64 = (1u64 << 40) as f64;
    (x * SCALE).round() / SCALE
}

/// The accuracy of the sign of `dec` with the weights of [`group_weights`]: the mean of
/// the positives' accuracy (group 0) and the mean over the negative groups of theirs.
pub fn group_accuracy(dec: &[f64], group: &[usize]) -> f64 {
    let mut hit: std::collections::BTreeMap<usize, (usize, usize)> = Default::default();
    for (d, &g) in dec.iter().zip(group) {
        let e = hit.entry(g).or_default();
        e.1 += 1;
        e.0 += ((*d > 0.0) == (g == 0)) as usize;
    }
    let acc = |&(h, n): &(usize, usize)| h as f64 / n as f64;
    let negative: Vec<f64> = hit
        .iter()
        .filter(|(&g, _)| g != 0)
        .map(|(_, x)| acc(x))
        .collect();
    let mut classes = Vec::new();
    if let Some(x) = hit.get(&0) {
        classes.push(acc(x));
    }
    if !negative.is_empty() {
        classes.push(negative.iter().sum::<f64>() / negative.len() as f64);
    }
    if classes.is_empty() {
        return 1.0;
    }
    classes.iter().sum::<f64>() / classes.len() as f64
}

/// Mean of the per-class accuracies of the sign of `dec`.
pub fn balanced_accuracy(dec: &[f64], labels: &[bool]) -> f64 {
    let (mut tp, mut p, mut tn, mut q) = (0usize, 0usize, 0usize, 0usize);
    for (d, &l) in dec.iter().zip(labels) {
        if l {
            p += 1;
            tp += (*d > 0.0) as usize;
        } else {
            q += 1;
            tn += (*d <= 0.0) as usize;
        }
    }
    let a = if p > 0 { tp as f64 / p as f64 } else { 1.0 };
    let b = if q > 0 { tn as f64 / q as f64 } else { 1.0 };
    (a + b) / 2.0
}

/// The candidates where `mask` is true, in order.
fn selected(candidates: &[usize], mask: &[bool]) -> Vec<usize> {
    candidates
        .iter()
        .zip(mask)
        .filter(|(_, &u)| u)
        .map(|(&u, _)| u)
        .collect()
}

/// Learns a precondition from positive and negative states.
pub fn learn(
    pos: &[&[f64]],
    neg: &[&[f64]],
    params: &ClassifierParams,
    rng: &mut Rng,
) -> Precondition {
    learn_grouped(pos, &[neg], params, rng)
}

/// Learns a precondition from positive states and groups of negative ones (where the option
/// cannot start; each other partition's start states). Every group weighs the same in the
/// machine's loss and in the cross-validation score, so that a few states of another
/// partition that differ from the positives only in one variable (the bolt, with the agent
/// at the same place) count as much as thousands of states far away: dropping that variable
/// then costs a third of the score, not a fraction of a percent.
pub fn learn_grouped(
    pos: &[&[f64]],
    neg: &[&[&[f64]]],
    params: &ClassifierParams,
    rng: &mut Rng,
) -> Precondition {
    let constant = |p: f64| Precondition {
        variables: Vec::new(),
        model: Classifier::Constant(p),
        cv_score: 1.0,
        c: 0.0,
        gamma: 0.0,
        bounds: Vec::new(),
    };
    if pos.is_empty() {
        return constant(0.0);
    }
    let negatives: usize = neg.iter().map(|g| g.len()).sum();
    if negatives == 0 {
        return constant(1.0);
    }
    let dim = pos[0].len();
    let mut groups: Vec<&[&[f64]]> = vec![pos];
    groups.extend(neg.iter().copied().filter(|g| !g.is_empty()));
    let (pts, grp) = subsample(&groups, params.max_select_samples, rng);
    let sel = Sample::new(pts, grp, params.folds, params.select_eps, rng);
    // Candidates: the variables that vary in the sample.
    let candidates: Vec<usize> = (0..dim)
        .filter(|&v| {
            let first = sel.points[0][v];
            sel.points.iter().any(|p| p[v] != first)
        })
        .collect();
    if candidates.is_empty() {
        let share = pos.len() as f64 / (pos.len() + negatives) as f64;
        return constant(share);
    }
    // Hyper-parameters on all candidates.
    let mut best = (f64::NEG_INFINITY, 0.0, 0.0);
    for &(c, m) in &params.grid {
        let (s, _) = sel.cv(&candidates, c, m);
        if s > best.0 + 1e-12 {
            best = (s, c, m);
        }
    }
    let (full, c, m) = best;
    // The scores at (c, m) of the variable sets tried so far: the selection asks for some
    // set twice (all candidates, the kept set when nothing was dropped, one variable back).
    let mut scores: Vec<(Vec<usize>, f64)> = vec![(candidates.clone(), full)];
    let mut score_of = |vars: &[usize]| -> f64 {
        if let Some((_, s)) = scores.iter().find(|(v, _)| v == vars) {
            return *s;
        }
        let s = sel.cv(vars, c, m).0;
        scores.push((vars.to_vec(), s));
        s
    };
    // Backward: keep what costs when dropped, in the neighbours' check (first: it needs no
    // fit) or in the cross-validation.
    let mut kept: Vec<usize> = Vec::new();
    // The neighbours' check on a sample of its own, larger: a row's few negatives near a
    // handful of positives are thinned away from the selection's.
    let (npts, ngrp) = subsample_at_rate(
        &groups,
        params.max_neighbour_positives,
        params.max_neighbour_samples,
        rng,
    );
    let nsample = Sample::new(npts, ngrp, params.folds, params.select_eps, rng);
    let mut near = Neighbours::new(
        &nsample,
        &candidates,
        params.neighbours,
        params.max_neighbour_points,
    );
    if candidates.len() == 1 {
        kept = candidates.clone();
    } else {
        // Sequential: a variable is tried without the ones dropped before it, and each
        // test is against all the candidates, so that two variables that say the same (a
        // coupled pair of levers) are not both dropped, each because the other is there,
        // and the losses of several drops do not add up past the thresholds.
        let base = near.separated();
        let mut current = vec![true; candidates.len()];
        let mut dist = near.take_distances();
        for at in 0..candidates.len() {
            let mut without = current.clone();
            without[at] = false;
            if !without.contains(&true) {
                break;
            }
            let lost = base - near.separated_without(&dist, at);
            if lost > params.separation_drop {
                continue;
            }
            let s = score_of(&selected(&candidates, &without));
            if full - s > params.drop_threshold {
                continue;
            }
            near.drop_from(&mut dist, at);
            current = without;
        }
        let left = selected(&candidates, &current);
        // All but the last dropped, and the last never tried: no variable was needed.
        if !(left.len() == 1 && Some(&left[0]) == candidates.last()) {
            kept = left;
        }
    }
    let mut score;
    if kept.is_empty() {
        let mut one = (f64::NEG_INFINITY, candidates[0]);
        for &v in &candidates {
            let s = score_of(&[v]);
            if s > one.0 + 1e-12 {
                one = (s, v);
            }
        }
        kept.push(one.1);
        score = one.0;
    } else {
        score = score_of(&kept);
    }
    // Forward: bring back what helps: clearly in the cross-validation, or a little there and
    // in the neighbours' check too (a gain of one sample point's worth of score, with the
    // kernel width following the variables, is no evidence on its own).
    for (at, &v) in candidates.iter().enumerate() {
        if kept.contains(&v) {
            continue;
        }
        let mut with = kept.clone();
        with.push(v);
        with.sort_unstable();
        let s = score_of(&with);
        let gain = s - score;
        let helps = gain > params.drop_threshold
            || (gain > params.add_threshold && {
                let mut used: Vec<bool> = candidates.iter().map(|u| kept.contains(u)).collect();
                let before = near.separated_on(&used);
                used[at] = true;
                near.separated_on(&used) > before
            });
        if helps {
            kept = with;
            score = s;
        }
    }
    kept.sort_unstable();
    let kept = consistent(&groups, kept, params, rng);
    // Final fit: out-of-fold decisions for the sigmoid, then the machine on the whole sample.
    let (pts, grp) = subsample(&groups, params.max_samples, rng);
    let fin = Sample::new(pts, grp, params.folds, SvmParams::new(1.0, 1.0).eps, rng);
    let (cv_score, dec, svm) = fin.cv_and_fit(&kept, c, m);
    let platt = Platt::fit(&dec, &fin.labels);
    let gamma = fin.gamma(&kept, m);
    let mut pre = Precondition {
        variables: kept,
        model: Classifier::Svm { svm, platt },
        cv_score,
        c,
        gamma,
        bounds: Vec::new(),
    };
    pre.bounds = edge_bounds(&pre, &groups, neg.first().copied().unwrap_or(&[]), params);
    pre
}

/// Bounds where the data draw a boundary sharper than the kernel: on each kept variable
/// `v`, the nearest state where the option cannot start (`cannot`, the first group of
/// negatives) beyond all the positives (above the highest, below the lowest), among those
/// that coincide with a positive on every other kept variable
/// ([`ClassifierParams::coincide`]) and lie within the positives' range there, so that `v`
/// alone sets them apart; when the machine accepts that state, the bound lies half-way
/// between it and the outermost positive. A lever pulled at the edge of its reach,
/// 632–635 px, and the states from 636 px on, where it cannot be (random world 2004): a
/// kernel wide enough for the rest of the map (some 150 px there) accepts them, and the
/// plan that pulls from the foot of a ladder 3 px beyond the reach fails in every run.
///
/// The agent's start two pixels up, standing in a ladder where it cannot walk, lies beyond
/// the walks' starts on its column and on its height at once: neither is the cause alone,
/// and it gives no bound. Nor do the other partitions' starts: beyond a boundary with one,
/// the option still runs (to the other effect), and a bound there would give the operator
/// a failure outcome the world does not have. A bound never refuses a positive; a negative
/// the machine refuses already gives none.
fn edge_bounds(
    pre: &Precondition,
    groups: &[&[&[f64]]],
    cannot: &[&[f64]],
    params: &ClassifierParams,
) -> Vec<(usize, f64, f64)> {
    let pos = groups[0];
    let Some(first) = pos.first() else {
        return Vec::new();
    };
    let dim = first.len();
    let (mut lo, mut hi) = (vec![f64::INFINITY; dim], vec![f64::NEG_INFINITY; dim]);
    for x in groups.iter().flat_map(|g| g.iter()) {
        for v in 0..dim {
            lo[v] = lo[v].min(x[v]);
            hi[v] = hi[v].max(x[v]);
        }
    }
    let tol: Vec<f64> = (0..dim)
        .map(|v| (hi[v] - lo[v]).max(0.0) * params.coincide)
        .collect();
    let mut bounds = Vec::new();
    // The positives' range on each variable.
    let (mut plo, mut phi) = (vec![f64::INFINITY; dim], vec![f64::NEG_INFINITY; dim]);
    for x in pos {
        for v in 0..dim {
            plo[v] = plo[v].min(x[v]);
            phi[v] = phi[v].max(x[v]);
        }
    }
    // Per kept variable: the others, and the positives to coincide with on them.
    let others: Vec<Vec<usize>> = pre
        .variables
        .iter()
        .map(|&v| pre.variables.iter().copied().filter(|&u| u != v).collect())
        .collect();
    let near: Vec<Option<Coincide>> = others
        .iter()
        .map(|o| (!o.is_empty()).then(|| Coincide::new(pos, o, &tol, scan_key(pos, o))))
        .collect();
    let coincides = |s: usize, x: &[f64]| {
        others[s].iter().all(|&u| plo[u] <= x[u] && x[u] <= phi[u])
            && near[s].as_ref().is_none_or(|n| n.any(x))
    };
    // The nearest coinciding states beyond the positives on each side of each kept variable
    // (of equal values, the first), in one pass over `cannot` for all of them: the states
    // are many, and each variable's search reads them in the same order as a pass of its own.
    let kept = pre.variables.len();
    let mut below: Vec<Option<&[f64]>> = vec![None; kept];
    let mut above: Vec<Option<&[f64]>> = vec![None; kept];
    for &x in cannot {
        for (s, &v) in pre.variables.iter().enumerate() {
            let xv = x[v];
            if xv < plo[v] {
                if below[s].is_none_or(|b| xv > b[v]) && coincides(s, x) {
                    below[s] = Some(x);
                }
            } else if xv > phi[v] && above[s].is_none_or(|a| xv < a[v]) && coincides(s, x) {
                above[s] = Some(x);
            }
        }
    }
    for (s, &v) in pre.variables.iter().enumerate() {
        let edge = |side: Option<&[f64]>, end: f64| -> f64 {
            match side {
                Some(x) if pre.accepts(x) => (x[v] + end) / 2.0,
                _ => f64::NAN,
            }
        };
        let (l, h) = (edge(below[s], plo[v]), edge(above[s], phi[v]));
        if !l.is_nan() || !h.is_nan() {
            let l = if l.is_nan() { f64::NEG_INFINITY } else { l };
            let h = if h.is_nan() { f64::INFINITY } else { h };
            bounds.push((v, l, h));
        }
    }
    bounds
}

/// Adds to `kept` the variables that the data show to matter where the cross-validation
/// cannot see it. A region where positives and negatives coincide on the kept variables (the
/// agent at the same place on the same floor, going right; through the door in some runs, to
/// the door in others) is a conflict the kept variables cannot resolve. When such a region
/// (a connected component of the coinciding pairs, with at least
/// [`ClassifierParams::min_conflict_points`] (6) points and two of each label) is split without
/// exception by one more variable, its positives on one side and its negatives on the other,
/// [`ClassifierParams::separate`] of the variable's range apart (the bolt locked in every
/// negative, open in every positive), the variable joins: the one splitting the most points,
/// repeatedly, while any does. A region with two causes (a door shut by its bolt, and the
/// treasure behind it already taken) is split by neither without exception; a variable
/// also counts for a region when the coinciding pairs it sets apart are all one way round,
/// with two positives and two negatives among them and the region's least points in all:
/// it resolves one cause, and the next round finds the other. The cross-validation misses it when the region's positives
/// are a handful among a thousand: misclassified with the variable or without, they cost
/// the score nothing either way. A variable unrelated to the label splits a region of n
/// points without exception with a chance of about 2^(1−n) (1/32 at 6 points): over many
/// regions and candidate variables a spurious one can come in (a boundary that wanders in two
/// continuous kept variables makes many small regions). It costs operators rather than
/// correctness: the classifier is fitted on it and learns to ignore it where it does not matter.
///
/// A region's labels can also meet at a boundary rather than a gap: a lever pulled at the
/// edge of its reach, 632–635 px, and the states 636 px and on where it cannot be (random
/// world 2004). A variable counts for such a region when its positives lie packed in a
/// stretch of it that holds few of the region's negatives, which an unrelated variable does
/// with a chance ([`span_chance`]) below [`ClassifierParams::span_level`] shared over the
/// candidate variables.
fn consistent(
    groups: &[&[&[f64]]],
    mut kept: Vec<usize>,
    params: &ClassifierParams,
    rng: &mut Rng,
) -> Vec<usize> {
    // The positives of a sample that keeps small groups whole and up to half of it positives
    // (a region's handful of positives among many thousands can be thinned away: the check
    // then misses it; taking every positive was tried and made the Treasure Game's models
    // worse); the sample also sets the variables' ranges.
    let (drawn, drawn_grp) = subsample(groups, params.max_conflict_samples, rng);
    if drawn.is_empty() || kept.is_empty() {
        return kept;
    }
    let dim = drawn[0].len();
    let mut range = vec![0.0f64; dim];
    for v in 0..dim {
        let (lo, hi) = drawn
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p[v]), h.max(p[v]))
            });
        range[v] = (hi - lo).max(0.0);
    }
    let tol: Vec<f64> = range.iter().map(|r| r * params.coincide).collect();
    // The drawn positives, and as negatives every negative of the data that coincides with
    // one of them on the kept variables: only those can join a region (a pair coincides on
    // the kept variables, and a variable that joins makes the test stricter), and a draw
    // thins them away where they are few among many (the bolt locked at a door where the
    // option cannot start: some 20 states among the 100,000 of its `cannot start` group).
    let (pts, grp) = {
        let positives: Vec<&[f64]> = drawn
            .iter()
            .zip(&drawn_grp)
            .filter(|(_, &g)| g == 0)
            .map(|(p, _)| *p)
            .collect();
        let near = Coincide::new(&positives, &kept, &tol, scan_key(&positives, &kept));
        let mut hard: Vec<(&[f64], usize)> = Vec::new();
        for (g, group) in groups.iter().enumerate().skip(1) {
            hard.extend(group.iter().filter(|x| near.any(x)).map(|&x| (x, g)));
        }
        if hard.len() > params.max_conflict_samples {
            let pick = choose(hard.len(), params.max_conflict_samples, rng);
            hard = pick.iter().map(|&k| hard[k]).collect();
        }
        let mut pts: Vec<&[f64]> = positives.clone();
        let mut grp = vec![0; pts.len()];
        pts.extend(hard.iter().map(|&(x, _)| x));
        grp.extend(hard.iter().map(|&(_, g)| g));
        (pts, grp)
    };
    let pos: Vec<usize> = (0..pts.len()).filter(|&i| grp[i] == 0).collect();
    let neg: Vec<usize> = (0..pts.len()).filter(|&i| grp[i] != 0).collect();
    // ln(i!) for the span test's counts (a region holds at most every point).
    let mut ln_fact = vec![0.0f64; pts.len() + 1];
    for i in 1..ln_fact.len() {
        ln_fact[i] = ln_fact[i - 1] + (i as f64).ln();
    }
    loop {
        // Positives sorted on one kept variable; each negative scans its window.
        let key = {
            let positives: Vec<&[f64]> = pos.iter().map(|&i| pts[i]).collect();
            scan_key(&positives, &kept)
        };
        let mut sorted = pos.clone();
        sorted.sort_by(|&a, &b| pts[a][key].total_cmp(&pts[b][key]));
        let mut parent: Vec<usize> = (0..pts.len()).collect();
        let mut in_conflict = vec![false; pts.len()];
        let mut coinciding: Vec<(usize, usize)> = Vec::new();
        // The scan's values in contiguous arrays: the sorted positives' keys, and every
        // point's kept variables (row-major).
        let keys: Vec<f64> = sorted.iter().map(|&i| pts[i][key]).collect();
        let nk = kept.len();
        let values: Vec<f64> = pts
            .iter()
            .flat_map(|p| kept.iter().map(move |&v| p[v]))
            .collect();
        let ktol: Vec<f64> = kept.iter().map(|&v| tol[v]).collect();
        for &j in &neg {
            let x = pts[j][key];
            let from = keys.partition_point(|&y| y < x - tol[key]);
            let xj = &values[j * nk..(j + 1) * nk];
            for (&i, &y) in sorted[from..].iter().zip(&keys[from..]) {
                if y > x + tol[key] {
                    break;
                }
                let xi = &values[i * nk..(i + 1) * nk];
                if xi
                    .iter()
                    .zip(xj)
                    .zip(&ktol)
                    .all(|((a, b), t)| (a - b).abs() <= *t)
                {
                    in_conflict[i] = true;
                    in_conflict[j] = true;
                    join(&mut parent, i, j);
                    coinciding.push((i, j));
                }
            }
        }
        let mut regions: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
        for i in (0..pts.len()).filter(|&i| in_conflict[i]) {
            let r = root(&mut parent, i);
            regions.entry(r).or_default().push(i);
        }
        // The coinciding pairs of each region.
        let mut pairs: std::collections::BTreeMap<usize, Vec<(usize, usize)>> = Default::default();
        for (i, j) in coinciding {
            pairs.entry(root(&mut parent, i)).or_default().push((i, j));
        }
        let mut best: Option<(usize, usize)> = None;
        let free = (0..dim)
            .filter(|v| !kept.contains(v) && range[*v] > 0.0)
            .count();
        let level = params.span_level / free.max(1) as f64;
        for v in (0..dim).filter(|v| !kept.contains(v) && range[*v] > 0.0) {
            let gap = range[v] * params.separate;
            let mut split = 0;
            for (r, members) in &regions {
                let (p, n): (Vec<f64>, Vec<f64>) = (
                    members
                        .iter()
                        .filter(|&&i| grp[i] == 0)
                        .map(|&i| pts[i][v])
                        .collect(),
                    members
                        .iter()
                        .filter(|&&i| grp[i] != 0)
                        .map(|&i| pts[i][v])
                        .collect(),
                );
                if members.len() < params.min_conflict_points || p.len() < 2 || n.len() < 2 {
                    continue;
                }
                let lo = |xs: &[f64]| xs.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = |xs: &[f64]| xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                if hi(&p) + gap < lo(&n) || hi(&n) + gap < lo(&p) {
                    split += members.len();
                    continue;
                }
                if span_chance(&p, &n, &ln_fact) < level {
                    split += members.len();
                    continue;
                }
                // A region with two causes (the vault's door shut by its bolt, and the
                // treasure already taken) is split by neither without exception. The
                // variable still resolves one cause: the pairs it sets apart, all one way
                // round (every positive on one side of its negative), with two positives
                // and two negatives among them and the region's least points in all.
                let (mut up, mut down) = (Vec::new(), Vec::new());
                for &(i, j) in pairs.get(r).map_or(&[][..], |x| x.as_slice()) {
                    let d = pts[i][v] - pts[j][v];
                    if d > gap {
                        up.push((i, j));
                    } else if d < -gap {
                        down.push((i, j));
                    }
                }
                let (one, other) = if up.len() >= down.len() {
                    (&up, &down)
                } else {
                    (&down, &up)
                };
                if !other.is_empty() {
                    continue;
                }
                let mut ps: Vec<usize> = one.iter().map(|&(i, _)| i).collect();
                let mut ns: Vec<usize> = one.iter().map(|&(_, j)| j).collect();
                ps.sort_unstable();
                ps.dedup();
                ns.sort_unstable();
                ns.dedup();
                if ps.len() >= 2
                    && ns.len() >= 2
                    && ps.len() + ns.len() >= params.min_conflict_points
                {
                    split += ps.len() + ns.len();
                }
            }
            if split > 0 && best.is_none_or(|(b, _)| split > b) {
                best = Some((split, v));
            }
        }
        match best {
            Some((_, v)) => {
                kept.push(v);
                kept.sort_unstable();
            }
            None => return kept,
        }
    }
}

/// The chance that `inside.len()` points placed at random among `others` (all of them
/// exchangeable, as for a variable unrelated to which is which) span a stretch holding at
/// most as many of `others` as the real `inside` do (a tie with an end of the span counts
/// as inside, which can only raise the chance). Of the C(N, p) ways to place p points among
/// N ranks, (N − l + 1)·C(l − 2, p − 2) span exactly l ranks; the span holds k others when
/// l = p + k.
/// `ln_fact[i]` is ln(i!), for i up to the points' count at least.
fn span_chance(inside: &[f64], others: &[f64], ln_fact: &[f64]) -> f64 {
    let (p, q) = (inside.len(), others.len());
    if p < 2 || q == 0 || ln_fact.len() <= p + q {
        return 1.0;
    }
    let lo = inside.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = inside.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let k = others.iter().filter(|&&x| lo <= x && x <= hi).count();
    let n = p + q;
    let ln_choose = |a: usize, b: usize| ln_fact[a] - ln_fact[b] - ln_fact[a - b];
    let total = ln_choose(n, p);
    let chance: f64 = (p..=p + k)
        .map(|l| (((n - l + 1) as f64).ln() + ln_choose(l - 2, p - 2) - total).exp())
        .sum();
    chance.min(1.0)
}

/// The kept variable to sort the points on for the window scans of [`consistent`]: the one
/// with the most distinct values among `points` (the first of those), so that a window
/// holds few points (a floor's index puts a whole floor in one). Which variable it is does
/// not change what a scan finds, only how long it takes.
fn scan_key(points: &[&[f64]], kept: &[usize]) -> usize {
    let mut best = (0usize, kept[0]);
    for &v in kept {
        let mut xs: Vec<u64> = points.iter().map(|p| p[v].to_bits()).collect();
        xs.sort_unstable();
        xs.dedup();
        if xs.len() > best.0 {
            best = (xs.len(), v);
        }
    }
    best.1
}

/// The positives of [`consistent`], sorted on the variable `key` (one of the kept), to ask
/// whether a point coincides with any of them on every kept variable (within `tol`).
struct Coincide<'a> {
    /// The positives' kept variables, row-major, in the sorted order.
    values: Vec<f64>,
    keys: Vec<f64>,
    key: usize,
    kept: &'a [usize],
    tol: Vec<f64>,
    key_tol: f64,
    /// Per kept variable, the least and the greatest of the positives' values.
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl<'a> Coincide<'a> {
    fn new(points: &[&[f64]], kept: &'a [usize], tol: &[f64], key: usize) -> Coincide<'a> {
        let mut sorted = points.to_vec();
        sorted.sort_by(|a, b| a[key].total_cmp(&b[key]));
        let keys = sorted.iter().map(|p| p[key]).collect();
        let values = sorted
            .iter()
            .flat_map(|p| kept.iter().map(move |&v| p[v]))
            .collect();
        let lo = kept
            .iter()
            .map(|&v| points.iter().map(|p| p[v]).fold(f64::INFINITY, f64::min))
            .collect();
        let hi = kept
            .iter()
            .map(|&v| {
                points
                    .iter()
                    .map(|p| p[v])
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .collect();
        Coincide {
            values,
            keys,
            key,
            kept,
            tol: kept.iter().map(|&v| tol[v]).collect(),
            key_tol: tol[key],
            lo,
            hi,
        }
    }

    fn any(&self, x: &[f64]) -> bool {
        // Most points lie beyond the positives' box on some kept variable: none of them then
        // coincides, with no search. Exact: a rounded difference is monotone in each
        // operand, so a positive's |a − x| is at least fl(lo − x) below the box and fl(x − hi)
        // above it.
        for (((&v, &t), &l), &h) in self.kept.iter().zip(&self.tol).zip(&self.lo).zip(&self.hi) {
            let xv = x[v];
            if l - xv > t || xv - h > t {
                return false;
            }
        }
        let at = x[self.key];
        let from = self.keys.partition_point(|&y| y < at - self.key_tol);
        let nk = self.kept.len();
        self.keys[from..]
            .iter()
            .take_while(|&&y| y <= at + self.key_tol)
            .enumerate()
            .any(|(k, _)| {
                let p = &self.values[(from + k) * nk..(from + k + 1) * nk];
                p.iter()
                    .zip(self.kept)
                    .zip(&self.tol)
                    .all(|((a, &v), t)| (a - x[v]).abs() <= *t)
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four variables; the label depends on variables 0 and 2 only; 1 is noise, 3 constant.
    fn data(n: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<bool>) {
        let mut r = rng::seeded(seed);
        let mut pts = Vec::new();
        let mut lab = Vec::new();
        for _ in 0..n {
            let p = vec![rng::unit(&mut r), rng::unit(&mut r), rng::unit(&mut r), 0.5];
            lab.push(p[0] < 0.4 && p[2] > 0.5);
            pts.push(p);
        }
        (pts, lab)
    }

    fn split<'a>(pts: &'a [Vec<f64>], lab: &[bool]) -> (Vec<&'a [f64]>, Vec<&'a [f64]>) {
        let pos = pts
            .iter()
            .zip(lab)
            .filter(|(_, &l)| l)
            .map(|(p, _)| p.as_slice())
            .collect();
        let neg = pts
            .iter()
            .zip(lab)
            .filter(|(_, &l)| !l)
            .map(|(p, _)| p.as_slice())
            .collect();
        (pos, neg)
    }

    /// One place, two causes: the positives (door open, treasure there) coincide on the kept
    /// position with negatives whose door is shut and with negatives whose treasure is
    /// gone. Neither variable splits the region without exception; each sets its own pairs
    /// apart all one way round, and both join (the vault's floor 9 on seed 5, where a plan
    /// walked to the treasure with the bolt still locked).
    #[test]
    fn a_region_with_two_causes_gets_both_variables() {
        let mut r = rng::seeded(2);
        let mut jitter = |x: f64| x + rng::uniform(&mut r, -0.001, 0.001);
        let point = |x: f64, door: f64, gold: f64, j: &mut dyn FnMut(f64) -> f64| {
            vec![j(x), door, gold, j(0.5)]
        };
        let pos: Vec<Vec<f64>> = (0..20).map(|_| point(0.3, 0.0, 1.0, &mut jitter)).collect();
        let shut: Vec<Vec<f64>> = (0..20).map(|_| point(0.3, 1.0, 1.0, &mut jitter)).collect();
        let gone: Vec<Vec<f64>> = (0..20).map(|_| point(0.3, 0.0, 0.0, &mut jitter)).collect();
        // Elsewhere on the floor, where the option does something else.
        let far: Vec<Vec<f64>> = (0..40)
            .map(|k| {
                point(
                    0.6 + 0.01 * (k % 30) as f64,
                    (k % 2) as f64,
                    1.0,
                    &mut jitter,
                )
            })
            .collect();
        fn refs(g: &[Vec<f64>]) -> Vec<&[f64]> {
            g.iter().map(|p| p.as_slice()).collect()
        }
        let (p, a, b, f) = (refs(&pos), refs(&shut), refs(&gone), refs(&far));
        let groups: Vec<&[&[f64]]> = vec![&p, &a, &b, &f];
        let kept = consistent(
            &groups,
            vec![0],
            &ClassifierParams::default(),
            &mut rng::seeded(1),
        );
        assert_eq!(kept, vec![0, 1, 2]);
    }

    /// The positives weigh half of the sample and score half of the accuracy, however many
    /// groups the negatives come in: 16 runs of a treasure pickup against 60 other
    /// partitions of 50 runs. (With one share a group, a machine that rejected all 16 lost
    /// 1/61 of its score, below the selection's drop threshold: the twin vaults' pickup on
    /// seed 3 lost its row and then had no operator.)
    #[test]
    fn positives_weigh_half_however_many_negative_groups() {
        let mut group = vec![0usize; 16];
        for g in 1..=60 {
            group.extend(std::iter::repeat_n(g, 50));
        }
        let rows: Vec<usize> = (0..group.len()).collect();
        let w = group_weights(&rows, &group);
        let total: f64 = w.iter().sum();
        let positive: f64 = w[..16].iter().sum();
        assert!(
            (positive / total - 0.5).abs() < 1e-12,
            "{}",
            positive / total
        );
        // Rejecting every positive and every negative scores one half, not 60/61.
        let dec: Vec<f64> = group.iter().map(|_| -1.0).collect();
        assert!((group_accuracy(&dec, &group) - 0.5).abs() < 1e-12);
        // Accepting the positives and one negative group of 60: 0.5 + 0.5 × 59/60.
        let dec: Vec<f64> = group
            .iter()
            .map(|&g| if g <= 1 { 1.0 } else { -1.0 })
            .collect();
        assert!((group_accuracy(&dec, &group) - (0.5 + 0.5 * 59.0 / 60.0)).abs() < 1e-12);
    }

    #[test]
    fn selects_the_relevant_variables_and_is_calibrated() {
        let (pts, lab) = data(900, 11);
        let (pos, neg) = split(&pts, &lab);
        let mut r = rng::seeded(1);
        let pre = learn(&pos, &neg, &ClassifierParams::default(), &mut r);
        assert_eq!(pre.variables, vec![0, 2]);
        assert!(pre.cv_score > 0.93, "{}", pre.cv_score);
        assert!(pre.probability(&[0.2, 0.9, 0.8, 0.5]) > 0.9);
        assert!(pre.probability(&[0.8, 0.1, 0.8, 0.5]) < 0.1);
        assert!(pre.probability(&[0.2, 0.1, 0.2, 0.5]) < 0.1);
    }

    /// The agent at the same places, a bolt locked or not: the option ends elsewhere when it
    /// is unlocked. A few such hard negatives among many easy ones must keep the bolt.
    #[test]
    fn a_few_hard_negatives_keep_their_variable() {
        let mut r = rng::seeded(21);
        let mut pos = Vec::new();
        let mut hard = Vec::new();
        let mut easy = Vec::new();
        for i in 0..3000 {
            let x = rng::unit(&mut r);
            let bolt = if rng::chance(&mut r, 0.5) { 1.0 } else { 0.0 };
            let p = vec![x, bolt, rng::unit(&mut r)];
            if x < 0.3 {
                if bolt == 0.0 {
                    pos.push(p);
                } else if i % 20 == 0 {
                    hard.push(p);
                }
            } else {
                easy.push(p);
            }
        }
        fn refs(v: &[Vec<f64>]) -> Vec<&[f64]> {
            v.iter().map(|p| p.as_slice()).collect()
        }
        let (p, h, e) = (refs(&pos), refs(&hard), refs(&easy));
        assert!(h.len() < 40);
        let pre = learn_grouped(
            &p,
            &[&e, &h],
            &ClassifierParams::default(),
            &mut rng::seeded(3),
        );
        assert_eq!(pre.variables, vec![0, 1]);
        assert!(pre.probability(&[0.1, 1.0, 0.5]) < 0.5);
        assert!(pre.probability(&[0.1, 0.0, 0.5]) > 0.5);
    }

    /// The seed-1 Treasure Game case: an option ends at the far wall from anywhere on three
    /// floors, lever (variable 3) and bolt (variable 2) as they may be; on the lowest floor
    /// (y = 0.9), from x in [0.5, 0.52], it gets there only when the bolt is open: eight runs
    /// did, four met the door (bolt locked) and did something else. With the cross-validation
    /// having kept the place alone, the consistency check must bring in the bolt, and only it.
    #[test]
    fn a_small_region_split_by_one_variable_brings_it_in() {
        let mut r = rng::seeded(5);
        let mut pos = Vec::new();
        let mut other = Vec::new();
        let mut cannot = Vec::new();
        let lever = |r: &mut Rng| if rng::chance(r, 0.5) { 1.0 } else { 0.0 };
        // Few enough that the check's sample keeps every point.
        for _ in 0..1000 {
            let y = [0.1, 0.3, 0.5][rng::below(&mut r, 3) as usize];
            let (bolt, l) = (lever(&mut r), lever(&mut r));
            pos.push(vec![rng::uniform(&mut r, 0.0, 0.9), y, bolt, l]);
            // Past the wall the option cannot start.
            cannot.push(vec![rng::uniform(&mut r, 0.92, 1.0), y, bolt, l]);
        }
        for k in 0..8 {
            pos.push(vec![0.5 + 0.0025 * k as f64, 0.9, 0.0, lever(&mut r)]);
        }
        for k in 0..4 {
            other.push(vec![0.5 + 0.005 * k as f64, 0.9, 1.0, lever(&mut r)]);
        }
        fn refs(v: &[Vec<f64>]) -> Vec<&[f64]> {
            v.iter().map(|p| p.as_slice()).collect()
        }
        let (p, o, c) = (refs(&pos), refs(&other), refs(&cannot));
        let groups: Vec<&[&[f64]]> = vec![&p, &c, &o];
        let params = ClassifierParams::default();
        let kept = consistent(&groups, vec![0, 1], &params, &mut rng::seeded(2));
        assert_eq!(kept, vec![0, 1, 2]);
        // Without the four, nothing conflicts.
        let kept = consistent(&groups[..2], vec![0, 1], &params, &mut rng::seeded(2));
        assert_eq!(kept, vec![0, 1]);
    }

    /// Random world 2004's pull of a lever, reduced: eight pulls at the edge of its reach
    /// (x = 632–635 px of 768, row y = 0.2), the states where it cannot be pulled everywhere
    /// else, among them those just beyond the reach on the same row (636–707 px) and, many
    /// more, the other rows. With the pulls' place alone (y) kept, the region of the row's
    /// states holds the positives packed at one end of x: x comes back, bounded half-way
    /// between the last pull and the first state beyond it, where no kernel wide enough for
    /// the rest of the map draws the line.
    #[test]
    fn positives_packed_at_a_boundary_bring_their_variable_back_with_a_bound() {
        let px = |x: f64| x / 768.0;
        let mut r = rng::seeded(3);
        let pos: Vec<Vec<f64>> = (0..8)
            .map(|k| vec![px(632.0 + f64::from(k % 4)), 0.2 + 0.001 * f64::from(k % 3)])
            .collect();
        let mut cannot: Vec<Vec<f64>> = (0..200)
            .map(|k| {
                vec![
                    px(636.0 + f64::from(k % 72)),
                    0.2 + 0.001 * f64::from(k % 3),
                ]
            })
            .collect();
        for _ in 0..20_000 {
            let y = [0.0, 0.4, 0.6, 0.8][rng::below(&mut r, 4) as usize];
            cannot.push(vec![rng::unit(&mut r), y]);
        }
        let p: Vec<&[f64]> = pos.iter().map(|v| v.as_slice()).collect();
        let c: Vec<&[f64]> = cannot.iter().map(|v| v.as_slice()).collect();
        let groups: Vec<&[&[f64]]> = vec![&p, &c];
        let params = ClassifierParams::default();
        let kept = consistent(&groups, vec![1], &params, &mut rng::seeded(1));
        assert_eq!(kept, vec![0, 1]);
        // Without the rule, the region says nothing: its labels touch, no gap between them.
        let blind = ClassifierParams {
            span_level: 0.0,
            ..ClassifierParams::default()
        };
        let kept = consistent(&groups, vec![1], &blind, &mut rng::seeded(1));
        assert_eq!(kept, vec![1]);
        // The whole learner: the pulls' states accepted, the states a pixel on refused.
        let pre = learn(&p, &c, &params, &mut rng::seeded(4));
        assert_eq!(pre.variables, vec![0, 1]);
        let (v, lo, hi) = pre.bounds[0];
        assert_eq!(pre.bounds.len(), 1);
        assert!(v == 0 && lo == f64::NEG_INFINITY && (hi - px(635.5)).abs() < 1e-12);
        let kernel_only = Precondition {
            bounds: Vec::new(),
            ..pre.clone()
        };
        assert!(kernel_only.accepts(&[px(636.0), 0.2]));
        for x in [632.0, 633.0, 634.0, 635.0] {
            assert!(pre.accepts(&[px(x), 0.2]), "{x}");
        }
        for x in [636.0, 637.0, 639.0, 660.0] {
            assert!(!pre.accepts(&[px(x), 0.2]), "{x}");
        }
    }

    /// Positives left of 0.5, negatives right of it, with noisy positions: many pairs coincide
    /// at the boundary, and an unrelated lever splits some small stretch of them by chance
    /// only if the check is careless.
    #[test]
    fn a_boundary_does_not_bring_in_an_unrelated_variable() {
        let mut r = rng::seeded(9);
        let mut pos = Vec::new();
        let mut neg = Vec::new();
        for _ in 0..2000 {
            let x = rng::unit(&mut r);
            let p = vec![x, if rng::chance(&mut r, 0.5) { 1.0 } else { 0.0 }];
            if x + rng::uniform(&mut r, -0.02, 0.02) < 0.5 {
                pos.push(p);
            } else {
                neg.push(p);
            }
        }
        let p: Vec<&[f64]> = pos.iter().map(|v| v.as_slice()).collect();
        let n: Vec<&[f64]> = neg.iter().map(|v| v.as_slice()).collect();
        let pre = learn(&p, &n, &ClassifierParams::default(), &mut rng::seeded(4));
        assert_eq!(pre.variables, vec![0]);
        let groups: Vec<&[&[f64]]> = vec![&p, &n];
        let params = ClassifierParams::default();
        assert_eq!(
            consistent(&groups, vec![0], &params, &mut rng::seeded(4)),
            vec![0]
        );
    }

    /// The Treasure Game's gold pickup (seed 5), reduced to two variables: nine positives in
    /// one cell of a row (x in [0.86, 0.91], y = 0.9) among 2000 negatives spread over three
    /// other floors and all columns, four negatives on the positives' row two cells away, and
    /// a small group of negatives elsewhere. Without the column the positives share their row
    /// with the four: 0.0007 of balanced accuracy, below what the cross-validation notices,
    /// but the precondition must read both variables. Every point is in the samples, so that
    /// the case does not depend on the subsample's draw.
    #[test]
    fn a_small_partition_keeps_the_variable_that_separates_it() {
        let mut r = rng::seeded(17);
        let jitter = |r: &mut Rng| rng::uniform(r, -0.003, 0.003);
        let pos: Vec<Vec<f64>> = (0..9)
            .map(|_| vec![rng::uniform(&mut r, 0.86, 0.91), 0.9 + jitter(&mut r)])
            .collect();
        let mut spread: Vec<Vec<f64>> = (0..2000)
            .map(|_| {
                let y = [0.0, 0.2, 0.4][rng::below(&mut r, 3) as usize];
                vec![rng::uniform(&mut r, 0.05, 0.95), y + jitter(&mut r)]
            })
            .collect();
        for _ in 0..4 {
            spread.push(vec![rng::uniform(&mut r, 0.7, 0.75), 0.9 + jitter(&mut r)]);
        }
        let small: Vec<Vec<f64>> = (0..150)
            .map(|_| vec![0.1 + rng::uniform(&mut r, -0.02, 0.02), jitter(&mut r)])
            .collect();
        fn refs(v: &[Vec<f64>]) -> Vec<&[f64]> {
            v.iter().map(|p| p.as_slice()).collect()
        }
        let (p, s, o) = (refs(&pos), refs(&spread), refs(&small));
        let params = ClassifierParams {
            max_select_samples: 10_000,
            max_samples: 10_000,
            ..ClassifierParams::default()
        };
        let pre = learn_grouped(&p, &[&s, &o], &params, &mut rng::seeded(8));
        assert_eq!(pre.variables, vec![0, 1]);
        assert!(pre.probability(&[0.885, 0.9]) > 0.5);
        assert!(pre.probability(&[0.3, 0.9]) < 0.5);
    }

    /// A partition of 613 runs on two floors (variable 1): 600 on one, left of where a
    /// sibling partition's 600 runs start, a third variable (a bolt) either way; and 13 on
    /// the other, all with the bolt open, where the option cannot start with it locked (20
    /// states at the same place) nor anywhere else on that floor (100,000 states, the bolt
    /// either way). The bolt matters to 2 % of the positives: the cross-validation and the
    /// neighbours' check miss it, and a draw of the 100,020 keeps about one of the 20. The
    /// conflict check sees every negative that coincides with a positive and keeps the bolt
    /// (the stock map, seed 7: the runs on the gold's floor, through a door the bolt opens,
    /// kept only the agent's place, and plans went to the door without the key).
    #[test]
    fn a_few_local_negatives_among_many_keep_their_variable() {
        let mut r = rng::seeded(23);
        let j = |r: &mut Rng| rng::uniform(r, -0.003, 0.003);
        let bolt = |r: &mut Rng| if rng::chance(r, 0.5) { 1.0 } else { 0.0 };
        let mut pos: Vec<Vec<f64>> = (0..600)
            .map(|_| {
                vec![
                    rng::uniform(&mut r, 0.05, 0.45),
                    0.2 + j(&mut r),
                    bolt(&mut r),
                ]
            })
            .collect();
        for _ in 0..13 {
            pos.push(vec![rng::uniform(&mut r, 0.6, 0.9), 0.8 + j(&mut r), 0.0]);
        }
        let sibling: Vec<Vec<f64>> = (0..600)
            .map(|_| {
                vec![
                    rng::uniform(&mut r, 0.55, 0.95),
                    0.2 + j(&mut r),
                    bolt(&mut r),
                ]
            })
            .collect();
        let mut cannot: Vec<Vec<f64>> = (0..20)
            .map(|_| vec![rng::uniform(&mut r, 0.6, 0.9), 0.8 + j(&mut r), 1.0])
            .collect();
        while cannot.len() < 100_020 {
            let x = rng::uniform(&mut r, 0.05, 0.5);
            cannot.push(vec![x, 0.8 + j(&mut r), bolt(&mut r)]);
        }
        fn refs(v: &[Vec<f64>]) -> Vec<&[f64]> {
            v.iter().map(|p| p.as_slice()).collect()
        }
        let (p, s, c) = (refs(&pos), refs(&sibling), refs(&cannot));
        let pre = learn_grouped(
            &p,
            &[&c, &s],
            &ClassifierParams::default(),
            &mut rng::seeded(5),
        );
        assert_eq!(pre.variables, vec![0, 1, 2]);
        assert!(pre.accepts(&[0.75, 0.8, 0.0]));
        assert!(!pre.accepts(&[0.75, 0.8, 1.0]));
        assert!(pre.accepts(&[0.3, 0.2, 1.0]));
    }

    /// The stock map's first door (seed 7): going right along the top floor ends past the
    /// door (the positives) from the right of it, or from its left when the lever is down
    /// (variable 2; variable 3, the second lever, is coupled to it: always its opposite);
    /// from the left with the lever up it ends at the door (a sibling partition of 1,300
    /// runs). The option has 38 other partitions on other floors (variable 1), each a group of
    /// negatives as heavy as the sibling, and cannot start against the wall at the end of
    /// each floor (a large group, little of it on this floor). Found on that map: the selection kept the floor
    /// alone. Each lever dropped for the other being there, and the column for a loss the
    /// neighbours' check, its sample sharing the negatives equally over 40 groups (a dozen
    /// of the sibling's runs against 500 positives), saw as 7 % of the positives.
    #[test]
    fn a_sibling_among_many_groups_keeps_the_column_and_one_of_two_coupled_levers() {
        let mut r = rng::seeded(11);
        let lever = |r: &mut Rng| {
            let up = rng::chance(r, 0.5);
            let a = if up { 0.95 } else { 0.05 } + rng::uniform(r, -0.03, 0.03);
            (a, 1.0 - a + rng::uniform(r, -0.03, 0.03))
        };
        let (mut pos, mut sibling, mut cannot) = (Vec::new(), Vec::new(), Vec::new());
        while pos.len() < 2500 || sibling.len() < 1300 {
            let (h0, h1) = lever(&mut r);
            let left = rng::chance(&mut r, 0.6);
            let x = if left {
                rng::uniform(&mut r, 0.05, 0.3)
            } else {
                rng::uniform(&mut r, 0.7, 0.75)
            };
            let p = vec![x, 0.08, h0, h1];
            if !left || h0 < 0.5 {
                pos.push(p);
            } else {
                sibling.push(p);
            }
        }
        // Against the walls at the end of every floor: few of them on this one.
        for g in 0..=38 {
            for _ in 0..1500 {
                let (h0, h1) = lever(&mut r);
                let y = if g == 38 {
                    0.08
                } else {
                    0.15 + 0.02 * g as f64
                };
                cannot.push(vec![rng::uniform(&mut r, 0.76, 0.78), y, h0, h1]);
            }
        }
        let far: Vec<Vec<Vec<f64>>> = (0..38)
            .map(|g| {
                (0..200)
                    .map(|_| {
                        let (h0, h1) = lever(&mut r);
                        let y = 0.15 + 0.02 * g as f64;
                        vec![rng::uniform(&mut r, 0.0, 0.8), y, h0, h1]
                    })
                    .collect()
            })
            .collect();
        fn refs(v: &[Vec<f64>]) -> Vec<&[f64]> {
            v.iter().map(|p| p.as_slice()).collect()
        }
        let (p, s, c) = (refs(&pos), refs(&sibling), refs(&cannot));
        let f: Vec<Vec<&[f64]>> = far.iter().map(|g| refs(g)).collect();
        let mut neg: Vec<&[&[f64]]> = vec![&c, &s];
        neg.extend(f.iter().map(|g| g.as_slice()));
        let pre = learn_grouped(&p, &neg, &ClassifierParams::default(), &mut rng::seeded(4));
        let v = &pre.variables;
        assert!(v.contains(&0) && v.contains(&1), "{v:?}");
        assert!(v.contains(&2) || v.contains(&3), "{v:?}");
        // From the left of the door: past it with the lever down, not with it up.
        assert!(pre.accepts(&[0.2, 0.08, 0.05, 0.95]));
        assert!(!pre.accepts(&[0.2, 0.08, 0.95, 0.05]));
        assert!(pre.accepts(&[0.72, 0.08, 0.95, 0.05]));
    }

    #[test]
    fn one_class_gives_a_constant() {
        let (pts, _) = data(50, 2);
        let all: Vec<&[f64]> = pts.iter().map(|p| p.as_slice()).collect();
        let mut r = rng::seeded(1);
        let pre = learn(&all, &[], &ClassifierParams::default(), &mut r);
        assert_eq!(pre.model, Classifier::Constant(1.0));
        assert_eq!(pre.probability(&[9.0, 9.0, 9.0, 9.0]), 1.0);
    }

    #[test]
    fn same_seed_same_classifier() {
        let (pts, lab) = data(400, 3);
        let (pos, neg) = split(&pts, &lab);
        let a = learn(
            &pos,
            &neg,
            &ClassifierParams::default(),
            &mut rng::seeded(4),
        );
        let b = learn(
            &pos,
            &neg,
            &ClassifierParams::default(),
            &mut rng::seeded(4),
        );
        assert_eq!(a, b);
    }

    #[test]
    fn subsample_keeps_rare_classes() {
        let a: Vec<Vec<f64>> = (0..300).map(|i| vec![i as f64]).collect();
        let b: Vec<Vec<f64>> = (0..900).map(|i| vec![i as f64]).collect();
        let pa: Vec<&[f64]> = a.iter().map(|p| p.as_slice()).collect();
        let pb: Vec<&[f64]> = b.iter().map(|p| p.as_slice()).collect();
        let count = |g: &[usize], k: usize| g.iter().filter(|&&x| x == k).count();
        let (pts, g) = subsample(&[&pa, &pb], 400, &mut rng::seeded(1));
        assert_eq!(pts.len(), 400);
        assert_eq!(count(&g, 0), 200);
        let (_, g) = subsample(&[&pa[..10], &pb], 400, &mut rng::seeded(1));
        assert_eq!(count(&g, 0), 10);
        assert_eq!(g.len(), 400);
        // Negatives: a small group keeps all its points, the rest goes to the big one.
        let (_, g) = subsample(
            &[&pa[..100], &pb[..20], &pb[20..]],
            400,
            &mut rng::seeded(1),
        );
        assert_eq!((count(&g, 0), count(&g, 1), count(&g, 2)), (100, 20, 280));
    }
}
