//! Stage 2: the precondition (initiation set) of each partition as a probabilistic classifier.
//!
//! Takes the partition's start states (positives) and the states where it cannot start
//! (negatives: where the option was not executable, and the other partitions' start states);
//! gives a [`Precondition`]: P(the partition can start | state), over the variables that
//! matter. Follows Skills to Symbols (Konidaris et al., JAIR 2018) and its reference
//! implementation: an RBF SVM with balanced class weights, 3-fold cross-validation, backward
//! feature selection (a variable stays when dropping it costs more than 0.02 of CV score; if
//! none does, the best single one; then a variable that adds more than 0.001 comes back) and
//! Platt-scaled probabilities. Two differences, both for time: the hyper-parameters are
//! searched on a small grid ([`ClassifierParams::grid`]) rather than 56 settings, and the
//! feature selection runs on a smaller subsample than the final fit. The probabilities'
//! sigmoid is fitted on out-of-fold decision values (as libsvm does).

use super::svm::{self, Platt, Svm, SvmParams};
use crate::rng::{self, Rng};

/// Settings of the classifier stage.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassifierParams {
    /// (C, γ) settings searched by cross-validation.
    pub grid: Vec<(f64, f64)>,
    pub folds: usize,
    /// Samples kept for the final fit (class ratio kept).
    pub max_samples: usize,
    /// Samples kept for the feature selection and the grid search.
    pub max_select_samples: usize,
    /// A variable is kept when dropping it costs more than this much CV score.
    pub drop_threshold: f64,
    /// A dropped variable comes back when adding it gains more than this.
    pub add_threshold: f64,
}

impl Default for ClassifierParams {
    fn default() -> Self {
        ClassifierParams {
            grid: vec![(4.0, 8.0), (8.0, 16.0)],
            folds: 3,
            max_samples: 1500,
            max_select_samples: 600,
            drop_threshold: 0.02,
            add_threshold: 0.001,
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
    pub model: Classifier,
    /// Balanced-accuracy cross-validation score of the chosen model.
    pub cv_score: f64,
    pub c: f64,
    pub gamma: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Classifier {
    /// All samples had one label (or there were none): this probability everywhere.
    Constant(f64),
    Svm {
        svm: Svm,
        platt: Platt,
    },
}

impl Precondition {
    pub fn probability(&self, state: &[f64]) -> f64 {
        match &self.model {
            Classifier::Constant(p) => *p,
            Classifier::Svm { svm, platt } => {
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
                platt.probability(svm.decision(x))
            }
        }
    }
}

/// Keeps at most `max` of the points: each class in proportion, except that a rare class
/// keeps up to half of the sample (an initiation set met 40 times among 40,000 states would
/// otherwise keep one point). The class weights are balanced anyway, and the sigmoid is fitted
/// on this sample, so a probability reads "as likely inside as outside", not the base rate.
fn subsample(
    pos: &[&[f64]],
    neg: &[&[f64]],
    max: usize,
    rng: &mut Rng,
) -> (Vec<Vec<f64>>, Vec<bool>) {
    let total = pos.len() + neg.len();
    let (np, nn) = if total <= max {
        (pos.len(), neg.len())
    } else {
        let share = |n: usize| (n as f64 * max as f64 / total as f64).round() as usize;
        let half = max / 2;
        let np = share(pos.len()).max(pos.len().min(half)).min(pos.len());
        let nn = share(neg.len()).max(neg.len().min(half)).min(neg.len());
        // Trim the larger class back to the budget.
        if np + nn > max {
            if np >= nn {
                (max - nn, nn)
            } else {
                (np, max - np)
            }
        } else {
            (np, nn)
        }
    };
    let mut pts = Vec::with_capacity(np + nn);
    let mut lab = Vec::with_capacity(np + nn);
    for (set, k, l) in [(pos, np, true), (neg, nn, false)] {
        for i in choose(set.len(), k, rng) {
            pts.push(set[i].to_vec());
            lab.push(l);
        }
    }
    (pts, lab)
}

/// `k` distinct indices of 0..n in increasing order (a partial Fisher–Yates shuffle).
pub fn choose(n: usize, k: usize, rng: &mut Rng) -> Vec<usize> {
    if k >= n {
        return (0..n).collect();
    }
    let mut idx: Vec<usize> = (0..n).collect();
    for i in 0..k {
        let j = i + rng::below(rng, (n - i) as u64) as usize;
        idx.swap(i, j);
    }
    let mut out = idx[..k].to_vec();
    out.sort_unstable();
    out
}

/// A labelled sample with its stratified fold assignment.
struct Sample {
    points: Vec<Vec<f64>>,
    labels: Vec<bool>,
    fold: Vec<usize>,
    folds: usize,
}

impl Sample {
    fn new(points: Vec<Vec<f64>>, labels: Vec<bool>, folds: usize, rng: &mut Rng) -> Sample {
        let mut fold = vec![0; labels.len()];
        for class in [true, false] {
            let mut members: Vec<usize> =
                (0..labels.len()).filter(|&i| labels[i] == class).collect();
            // Shuffle, then deal round-robin.
            for i in (1..members.len()).rev() {
                let j = rng::below(rng, (i + 1) as u64) as usize;
                members.swap(i, j);
            }
            for (r, &m) in members.iter().enumerate() {
                fold[m] = r % folds;
            }
        }
        Sample {
            points,
            labels,
            fold,
            folds,
        }
    }

    fn flat(&self, vars: &[usize]) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.points.len() * vars.len());
        for p in &self.points {
            out.extend(vars.iter().map(|&v| p[v]));
        }
        out
    }

    /// Balanced accuracy of k-fold CV and the out-of-fold decision values.
    fn cv(&self, vars: &[usize], c: f64, gamma: f64) -> (f64, Vec<f64>) {
        let n = self.labels.len();
        let flat = self.flat(vars);
        let k = svm::kernel_matrix(&flat, vars.len(), gamma);
        let mut dec = vec![0.0; n];
        for f in 0..self.folds {
            let train: Vec<usize> = (0..n).filter(|&i| self.fold[i] != f).collect();
            let labels: Vec<bool> = train.iter().map(|&i| self.labels[i]).collect();
            if labels.iter().all(|&l| l) || labels.iter().all(|&l| !l) {
                let v = if labels.first() == Some(&true) {
                    1.0
                } else {
                    -1.0
                };
                for i in (0..n).filter(|&i| self.fold[i] == f) {
                    dec[i] = v;
                }
                continue;
            }
            let p = SvmParams::new(c, gamma).balanced(&labels);
            let (coef, rho) = svm::solve(&k, n, &train, &labels, &p);
            for i in (0..n).filter(|&i| self.fold[i] == f) {
                let mut s = -rho;
                for (t, &r) in train.iter().enumerate() {
                    if coef[t] != 0.0 {
                        s += coef[t] * k[i * n + r];
                    }
                }
                dec[i] = s;
            }
        }
        (balanced_accuracy(&dec, &self.labels), dec)
    }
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

/// Learns a precondition from positive and negative states.
pub fn learn(
    pos: &[&[f64]],
    neg: &[&[f64]],
    params: &ClassifierParams,
    rng: &mut Rng,
) -> Precondition {
    let constant = |p: f64| Precondition {
        variables: Vec::new(),
        model: Classifier::Constant(p),
        cv_score: 1.0,
        c: 0.0,
        gamma: 0.0,
    };
    if pos.is_empty() {
        return constant(0.0);
    }
    if neg.is_empty() {
        return constant(1.0);
    }
    let dim = pos[0].len();
    let (pts, lab) = subsample(pos, neg, params.max_select_samples, rng);
    let sel = Sample::new(pts, lab, params.folds, rng);
    // Candidates: the variables that vary in the sample.
    let candidates: Vec<usize> = (0..dim)
        .filter(|&v| {
            let first = sel.points[0][v];
            sel.points.iter().any(|p| p[v] != first)
        })
        .collect();
    if candidates.is_empty() {
        let share = pos.len() as f64 / (pos.len() + neg.len()) as f64;
        return constant(share);
    }
    // Hyper-parameters on all candidates.
    let mut best = (f64::NEG_INFINITY, 0.0, 0.0);
    for &(c, g) in &params.grid {
        let (s, _) = sel.cv(&candidates, c, g);
        if s > best.0 + 1e-12 {
            best = (s, c, g);
        }
    }
    let (full, c, gamma) = best;
    // Backward: keep what costs when dropped.
    let mut kept: Vec<usize> = Vec::new();
    if candidates.len() == 1 {
        kept = candidates.clone();
    } else {
        for &v in &candidates {
            let without: Vec<usize> = candidates.iter().copied().filter(|&u| u != v).collect();
            let (s, _) = sel.cv(&without, c, gamma);
            if full - s > params.drop_threshold {
                kept.push(v);
            }
        }
    }
    let mut score;
    if kept.is_empty() {
        let mut one = (f64::NEG_INFINITY, candidates[0]);
        for &v in &candidates {
            let (s, _) = sel.cv(&[v], c, gamma);
            if s > one.0 + 1e-12 {
                one = (s, v);
            }
        }
        kept.push(one.1);
        score = one.0;
    } else {
        score = sel.cv(&kept, c, gamma).0;
    }
    // Forward: bring back what helps.
    for &v in &candidates {
        if kept.contains(&v) {
            continue;
        }
        let mut with = kept.clone();
        with.push(v);
        with.sort_unstable();
        let (s, _) = sel.cv(&with, c, gamma);
        if s - score > params.add_threshold {
            kept = with;
            score = s;
        }
    }
    kept.sort_unstable();
    // Final fit: out-of-fold decisions for the sigmoid, then the machine on the whole sample.
    let (pts, lab) = subsample(pos, neg, params.max_samples, rng);
    let fin = Sample::new(pts, lab, params.folds, rng);
    let (cv_score, dec) = fin.cv(&kept, c, gamma);
    let platt = Platt::fit(&dec, &fin.labels);
    let flat = fin.flat(&kept);
    let p = SvmParams::new(c, gamma).balanced(&fin.labels);
    let svm = Svm::fit(&flat, kept.len(), &fin.labels, &p);
    Precondition {
        variables: kept,
        model: Classifier::Svm { svm, platt },
        cv_score,
        c,
        gamma,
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
        let (pts, lab) = subsample(&pa, &pb, 400, &mut rng::seeded(1));
        assert_eq!(pts.len(), 400);
        assert_eq!(lab.iter().filter(|&&l| l).count(), 200);
        // A common class keeps its share.
        let (pts, lab) = subsample(&pa[..200], &pb, 400, &mut rng::seeded(1));
        assert_eq!(pts.len(), 400);
        assert_eq!(lab.iter().filter(|&&l| l).count(), 200);
        let (_, lab) = subsample(&pa[..10], &pb, 400, &mut rng::seeded(1));
        assert_eq!(lab.iter().filter(|&&l| l).count(), 10);
        assert_eq!(lab.len(), 400);
    }
}
