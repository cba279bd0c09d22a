//! What the pass chose and why: the settings of every stage and, per partition, the values
//! learned from the world's data (the precondition's variables, C, γ and cross-validated
//! score; each effect's kernel bandwidth). `tsc compile --explain` prints it.

use super::{Model, Params};
use std::fmt::Write;

fn names(m: &Model, vars: &[usize]) -> String {
    if vars.is_empty() {
        return "nothing".into();
    }
    vars.iter()
        .map(|&v| m.variables[v].as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// A precondition's bounds, as `; bounds x ≤ 0.8275, …` (nothing without any), in the
/// model's units.
fn bounds(m: &Model, bounds: &[(usize, f64, f64)]) -> String {
    if bounds.is_empty() {
        return String::new();
    }
    let one = |&(v, lo, hi): &(usize, f64, f64)| {
        let name = m.variables[v].as_str();
        match (lo.is_finite(), hi.is_finite()) {
            (true, true) => format!("{lo:.4} ≤ {name} ≤ {hi:.4}"),
            (true, false) => format!("{name} ≥ {lo:.4}"),
            _ => format!("{name} ≤ {hi:.4}"),
        }
    };
    let all: Vec<String> = bounds.iter().map(one).collect();
    format!("; bounds {}", all.join(", "))
}

/// The explanation, one item a line.
/// What [`super::scale`] chose: the divisor of each variable, the model's units.
pub fn scale_line(m: &Model, scale: &super::scale::Scale) -> String {
    let each: Vec<String> = m
        .variables
        .iter()
        .zip(&scale.divisor)
        .map(|(v, d)| format!("{v} / {d}"))
        .collect();
    format!(
        "units: each variable divided by the power of two nearest its range over the experience, and every distance below in those units: {}",
        each.join(", ")
    )
}

/// The text of `tsc compile --explain`: the settings `p` of every stage, a line each, then what
/// each partition of `m` learned.
pub fn explain(m: &Model, p: &Params) -> String {
    let mut s = String::new();
    let pp = &p.partition;
    let _ = writeln!(
        s,
        "partitions: DBSCAN over each option's effects (next state on the changed variables), per mask group a radius of {} × the median distance of its points to their {}th nearest, at least {} and at most {} of the narrowest changed variable's range; {} points a cluster; noise repeated exactly {} times or more is a cluster; effects whose start sets overlap (share {}, and on every variable alone), or where the larger started {} times inside the smaller's region (of {} runs or more), are one probabilistic partition; it is split at the start threshold where its outcomes differ most, while the G statistic passes the chi-square test at {}, the sides' outcome distributions lie {} apart in total variation and each side holds {} runs; a cluster is cut where, along a changed variable, the options that can start at its end states change (no set of them on both sides, {} runs a side)",
        pp.eps_knn_factor,
        pp.min_samples,
        pp.eps,
        pp.unlike_noise,
        pp.min_samples,
        pp.min_repeats,
        pp.overlap_fraction,
        pp.min_samples,
        pp.split_min_side,
        pp.split_alpha,
        pp.split_distance,
        pp.split_min_side,
        pp.split_min_side
    );
    let cp = &p.classifier;
    let grid: Vec<String> = cp.grid.iter().map(|(c, g)| format!("({c}, {g})")).collect();
    let _ = writeln!(
        s,
        "preconditions: an SVM per partition, the positives weighing half and each group of negatives (where the option cannot start, each other partition, each other effect among the noise but for runs amid the partition's own starts) an equal share of the other half, (C, m) by {}-fold balanced-accuracy cross-validation over {}, with γ = m / s² (s² the mean squared distance between two sample points over the variables in use); a variable is kept when dropping it costs more than {} of the score or puts a negative among the {} nearest neighbours of more than {} of the positives; it comes back when it gains more than {} and separates more positives, or more than {}; a variable that splits a region where positives and negatives coincide (at least {} points, {} of its range apart), or sets its coinciding pairs apart all one way round, or packs the region's positives in a stretch holding so few of its negatives that an unrelated variable does so with a chance below {} shared over the candidates, joins; a state is accepted where the SVM's decision is positive and it lies within the bounds: on a kept variable, half-way to the nearest state where the option cannot start beyond all the positives, coinciding with one elsewhere and within their range, when the SVM accepts that state",
        cp.folds,
        grid.join(" "),
        cp.drop_threshold,
        cp.neighbours,
        cp.separation_drop,
        cp.add_threshold,
        cp.drop_threshold,
        cp.min_conflict_points,
        cp.separate,
        cp.span_level
    );
    let dp = &p.density;
    let _ = writeln!(
        s,
        "effects: a Gaussian kernel density per outcome, bandwidth by {}-fold log-likelihood cross-validation over {} values from {:.3} to {:.3}",
        dp.folds,
        dp.bandwidths.len(),
        dp.bandwidths.first().copied().unwrap_or(0.0),
        dp.bandwidths.last().copied().unwrap_or(0.0)
    );
    let _ = writeln!(
        s,
        "symbols: two projections are one symbol when their means lie within {} and their supports overlap by {} of their union",
        p.symbol.mean_tolerance, p.symbol.min_overlap
    );
    let _ = writeln!(
        s,
        "operators: a combination of symbols some start state lies in; applicability = share of {} of the symbols' own states the precondition accepts{}; kept above {} (above 0 with a symbol of the episodes' start), a failure outcome below {}{}",
        p.operator.samples,
        if p.operator.evidence {
            " (where the SVM rejects a state, it is accepted when its nearest experienced start, within one kernel width 1/√γ on the precondition's variables, is the partition's own and at most half as far as every negative, each variable in units of its symbol's spread)"
        } else {
            ""
        },
        p.operator.threshold,
        p.operator.certain,
        if p.operator.merge {
            "; one option's operators on the same symbols are one, their outcomes weighted by applicability"
        } else {
            ""
        }
    );
    let _ = writeln!(
        s,
        "goal: the symbol combinations of the goal states met, each tested on {} of its symbols' own states; every combination within {} of the best, without the factors whose free draw costs less than that, one alternative of a disjunction",
        p.goal.samples, p.goal.drop_tolerance
    );
    if let Some(g) = &m.goal {
        let _ = writeln!(
            s,
            "    {} alternative{}, goal probability {:.3} on the states of the first, {} goal states in the experience",
            g.alternatives.len(),
            if g.alternatives.len() == 1 { "" } else { "s" },
            g.probability,
            g.goal_states
        );
    }
    if let Some((vars, score)) = &m.goal_from_data {
        let _ = writeln!(
            s,
            "    the goal read from the experience where the observed vector does not decide it: a classifier on {}, cross-validated accuracy {:.3}",
            names(m, vars),
            score
        );
    }
    let _ = writeln!(s, "per partition (learned from this world's data):");
    for (i, (part, pre)) in m
        .partitioning
        .partitions
        .iter()
        .zip(&m.preconditions)
        .enumerate()
    {
        let how = match &pre.model {
            super::precondition::Classifier::Constant(q) => format!("constant {q:.2}"),
            super::precondition::Classifier::Svm { .. } => format!(
                "C {} γ {}, CV balanced accuracy {:.3}{}",
                pre.c,
                pre.gamma,
                pre.cv_score,
                bounds(m, &pre.bounds)
            ),
        };
        let _ = writeln!(
            s,
            "  {i:>3} {} #{}: {} runs; precondition on {} ({how})",
            m.options[part.option],
            part.index,
            part.len(),
            names(m, &pre.variables),
        );
        for (k, o) in part.outcomes.iter().enumerate() {
            let bw = m
                .effects
                .get(i)
                .and_then(|e| e.get(k))
                .and_then(|d| d.as_ref())
                .map_or("no change".to_string(), |d| {
                    format!("bandwidth {}", d.bandwidth)
                });
            let _ = writeln!(
                s,
                "        outcome {k}: p {:.3}, {} runs, changes {} ({bw})",
                o.probability,
                o.transitions.len(),
                names(m, &o.mask)
            );
        }
    }
    s
}
