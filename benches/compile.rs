//! Benchmarks of the abstraction pass (`cargo bench --bench compile`).
//!
//! 1. `svm`: one RBF SVM fit (C = 1, γ = 10) on random points in the unit cube with a
//!    box-shaped positive region, plain and with Platt probabilities (3-fold out-of-fold
//!    decision values, then the fit), at the sizes of the table in
//!    `shared/reference/skills-to-symbols.md` (linfa-svm and scikit-learn figures there).
//! 2. `grid`: the precondition learner with the default small grid against the reference's
//!    56-setting grid on the same data: time and held-out balanced accuracy.
//! 3. `compile`: the whole compile of a world (default `examples/treasure.tw`, or the path in
//!    `TSC_BENCH_WORLD`), per stage (wall), and the CPU time of the whole (user + system).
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

/// CPU seconds (user + system) this process has used so far, from `/proc/self/stat` (Linux;
/// `None` elsewhere). On a loaded machine the stages' wall times overstate the work.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which is in parentheses and may hold spaces).
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    // The clock tick of Linux on every architecture it runs on today.
    Some(ticks / 100.0)
}

fn compile_section() {
    let path = std::env::var("TSC_BENCH_WORLD").unwrap_or_else(|_| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/examples/treasure.tw").to_string()
    });
    let (world, _map) = match tsc::world::load_path(std::path::Path::new(&path)) {
        Ok(x) => x,
        Err(_) => {
            println!("compile: cannot load `{path}`, skipped");
            return;
        }
    };
    let sim = tsc::sim::Simulator::new(world);
    let names = tsc::abstraction::naming::WorldNames::new(sim.world());
    println!("compile: `{path}`, seed 0 (seconds per stage)");
    for threads in [1usize, 2] {
        let mut config = tsc::abstraction::pipeline::CompileConfig::default();
        config.params.threads = threads;
        let t = Instant::now();
        let cpu0 = cpu_seconds();
        let c = tsc::abstraction::pipeline::compile(
            &sim,
            &path,
            &names,
            &config,
            0,
            None,
            &|_, _, _| {},
        )
        .expect("the world compiles");
        let total = t.elapsed().as_secs_f64();
        let cpu = match (cpu0, cpu_seconds()) {
            (Some(a), Some(b)) => format!(", CPU {:.2} s", b - a),
            _ => String::new(),
        };
        let stages: Vec<String> = c
            .timings
            .iter()
            .map(|s| format!("{} {:.2}", s.stage, s.seconds))
            .collect();
        println!(
            "  {threads} thread(s): total {total:.2} s{cpu}: {}",
            stages.join(", ")
        );
        println!(
            "  counts: {} options, {} transitions, {} partitions, {} factors, {} symbols, {} operators",
            c.experience.options.len(),
            c.experience.transitions.len(),
            c.model.partitioning.partitions.len(),
            c.model.factors.len(),
            c.model.symbols.symbols.len(),
            c.model.operators.len()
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
    if want("compile") {
        compile_section();
    }
}
