//! Benchmarks of the abstraction pass (`cargo bench --bench compile`).
//!
//! 1. `svm`: one RBF SVM fit (C = 1, γ = 10) on random points in the unit cube with a
//!    box-shaped positive region, plain and with Platt probabilities (3-fold out-of-fold
//!    decision values, then the fit), at the sizes of the table in
//!    `shared/reference/skills-to-symbols.md` (linfa-svm and scikit-learn figures there).
//! 2. `grid`: the precondition learner with the default small grid against the reference's
//!    56-setting grid on the same data: time and held-out balanced accuracy.
//! 3. `compile`: the whole compile of a world (default `examples/treasure.tw`, or the path in
//!    `TSC_BENCH_WORLD`), per stage.
//!
//! `cargo bench --bench compile -- svm` runs one section.

use std::time::Instant;
use tsc::abstraction::precondition::{self, ClassifierParams};
use tsc::abstraction::svm::{Platt, Svm, SvmParams};
use tsc::rng;

fn box_data(n: usize, d: usize, seed: u64) -> (Vec<f64>, Vec<bool>) {
    let mut r = rng::seeded(seed);
    let mut pts = Vec::with_capacity(n * d);
    let mut lab = Vec::with_capacity(n);
    for _ in 0..n {
        let mut inside = true;
        for k in 0..d {
            let v = rng::unit(&mut r);
            pts.push(v);
            if k < 2 {
                inside &= (0.25..0.75).contains(&v);
            }
        }
        lab.push(inside);
    }
    (pts, lab)
}

fn svm_section() {
    println!("svm: one fit, C = 1, gamma = 10, balanced weights (seconds, best of 3)");
    println!("| samples, variables | fit | fit + Platt (3-fold) |");
    println!("|---|---|---|");
    for &(n, d) in &[
        (1000, 2),
        (2000, 2),
        (5000, 2),
        (10000, 2),
        (1000, 9),
        (2000, 9),
        (5000, 9),
    ] {
        let (pts, lab) = box_data(n, d, 1);
        let p = SvmParams::new(1.0, 10.0).balanced(&lab);
        let mut plain = f64::INFINITY;
        let mut platt = f64::INFINITY;
        for _ in 0..3 {
            let t = Instant::now();
            let m = Svm::fit(&pts, d, &lab, &p);
            plain = plain.min(t.elapsed().as_secs_f64());
            std::hint::black_box(m.num_support());
            let t = Instant::now();
            // Out-of-fold decisions on 3 folds, the sigmoid, then the final fit.
            let mut dec = vec![0.0; n];
            for f in 0..3 {
                let train: Vec<usize> = (0..n).filter(|i| i % 3 != f).collect();
                let tp: Vec<f64> = train
                    .iter()
                    .flat_map(|&i| pts[i * d..(i + 1) * d].to_vec())
                    .collect();
                let tl: Vec<bool> = train.iter().map(|&i| lab[i]).collect();
                let m = Svm::fit(&tp, d, &tl, &SvmParams::new(1.0, 10.0).balanced(&tl));
                for i in (0..n).filter(|i| i % 3 == f) {
                    dec[i] = m.decision(&pts[i * d..(i + 1) * d]);
                }
            }
            let s = Platt::fit(&dec, &lab);
            let m = Svm::fit(&pts, d, &lab, &p);
            std::hint::black_box((s, m.num_support()));
            platt = platt.min(t.elapsed().as_secs_f64());
        }
        println!("| {n} × {d} | {plain:.3} s | {platt:.3} s |");
    }
}

fn grid_section() {
    println!("grid: precondition learner, default grid vs the reference's 56 settings");
    println!("| positives, negatives, variables | default: s, kept, test bal. acc. | reference: s, kept, test bal. acc. |");
    println!("|---|---|---|");
    for &(n, d, seed) in &[(1500, 4, 1u64), (3000, 9, 2), (6000, 9, 3)] {
        let (pts, lab) = box_data(n, d, seed);
        let rows: Vec<&[f64]> = (0..n).map(|i| &pts[i * d..(i + 1) * d]).collect();
        let pos: Vec<&[f64]> = rows
            .iter()
            .zip(&lab)
            .filter(|(_, &l)| l)
            .map(|(r, _)| *r)
            .collect();
        let neg: Vec<&[f64]> = rows
            .iter()
            .zip(&lab)
            .filter(|(_, &l)| !l)
            .map(|(r, _)| *r)
            .collect();
        let (tp, tl) = box_data(4000, d, seed + 100);
        let mut cells = Vec::new();
        for params in [ClassifierParams::default(), ClassifierParams::reference()] {
            let t = Instant::now();
            let pre = precondition::learn(&pos, &neg, &params, &mut rng::seeded(seed));
            let secs = t.elapsed().as_secs_f64();
            let dec: Vec<f64> = (0..tl.len())
                .map(|i| pre.probability(&tp[i * d..(i + 1) * d]) - 0.5)
                .collect();
            let acc = precondition::balanced_accuracy(&dec, &tl);
            cells.push(format!("{secs:.2} s, {:?}, {acc:.4}", pre.variables));
        }
        println!(
            "| {}, {}, {d} | {} | {} |",
            pos.len(),
            neg.len(),
            cells[0],
            cells[1]
        );
    }
}

fn main() {
    let filter: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let want = |s: &str| filter.is_empty() || filter.iter().any(|f| f == s);
    println!(
        "machine: {} threads available",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    if want("svm") {
        svm_section();
    }
    if want("grid") {
        grid_section();
    }
}
