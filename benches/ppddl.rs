//! PPDDL front-end figures: the whole corpus parsed and checked, every problem grounded, and
//! the largest problems grounded on their own. Prints the figures; asserts nothing.
//!
//! `cargo bench --bench ppddl` (corpus at `../shared/ppddl`, or `TSC_PPDDL_CORPUS`).

use std::path::{Path, PathBuf};
use std::time::Instant;
use tsc::diag::SourceMap;

fn corpus() -> Option<PathBuf> {
    let dir = std::env::var_os("TSC_PPDDL_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/ppddl")));
    dir.is_dir().then_some(dir)
}

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("readable folder")
        .map(|e| e.expect("entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            files_under(&p, out);
        } else if p.extension().is_some_and(|e| e == "pddl" || e == "ppddl")
            || p.file_name().is_some_and(|n| n == "domain")
        {
            out.push(p);
        }
    }
}

/// (problem file, files to read with it)
fn problems(files: &[PathBuf]) -> Vec<(PathBuf, Vec<PathBuf>)> {
    let mut out = Vec::new();
    for p in files {
        let text = std::fs::read_to_string(p).unwrap().to_ascii_lowercase();
        if !text.contains("(problem") || p.ends_with("elevators/p07.pddl") {
            continue;
        }
        if text.contains(":action") {
            out.push((p.clone(), vec![p.clone()]));
        } else {
            let folder = p.parent().unwrap();
            let domain = ["domain.pddl", "domain.ppddl", "domain"]
                .iter()
                .map(|n| folder.join(n))
                .find(|d| d.is_file())
                .unwrap();
            out.push((p.clone(), vec![domain, p.clone()]));
        }
    }
    out
}

/// CPU time of this (single-threaded) process in seconds, from `/proc/self/schedstat`; the
/// machine is shared, so wall time alone overstates the cost when other jobs run.
fn cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns / 1e9)
}

/// Wall and CPU seconds of `f`.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, Option<f64>) {
    let c0 = cpu_seconds();
    let start = Instant::now();
    let out = f();
    let wall = start.elapsed().as_secs_f64();
    let cpu = match (c0, cpu_seconds()) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    (out, wall, cpu)
}

fn cpu_text(cpu: Option<f64>) -> String {
    cpu.map_or_else(String::new, |c| format!(", cpu {:.1} ms", c * 1e3))
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

fn main() {
    let Some(dir) = corpus() else {
        println!("PPDDL corpus not found (set TSC_PPDDL_CORPUS); nothing measured");
        return;
    };
    let mut files = Vec::new();
    files_under(&dir, &mut files);
    let texts: Vec<(String, String)> = files
        .iter()
        .map(|p| (p.display().to_string(), std::fs::read_to_string(p).unwrap()))
        .collect();
    let bytes: usize = texts.iter().map(|(_, t)| t.len()).sum();
    let runs = 5;

    // 1. every file parsed and checked on its own
    let mut times = Vec::new();
    let mut cpus = Vec::new();
    for _ in 0..runs {
        let ((), wall, cpu) = timed(|| {
            for (name, text) in &texts {
                let mut map = SourceMap::new();
                let id = map.add(name.clone(), text.clone());
                std::hint::black_box(tsc::ppddl::check_sources(&map, &[id]));
            }
        });
        times.push(wall);
        cpus.extend(cpu);
    }
    let t = median(times);
    let cpu = (!cpus.is_empty()).then(|| median(cpus));
    println!(
        "parse + check, whole corpus: {} files, {:.2} MB: wall {:.1} ms{} (median of {runs})",
        texts.len(),
        bytes as f64 / 1e6,
        t * 1e3,
        cpu_text(cpu)
    );

    // 2. every problem parsed, checked and grounded
    let sets = problems(&files);
    let mut per_problem: Vec<(String, usize, usize)> = Vec::new();
    let mut times = Vec::new();
    let mut cpus = Vec::new();
    for run in 0..runs {
        let ((), wall, cpu) = timed(|| {
            for (p, set) in &sets {
                let mut map = SourceMap::new();
                let ids: Vec<usize> = set
                    .iter()
                    .map(|f| map.add(f.display().to_string(), std::fs::read_to_string(f).unwrap()))
                    .collect();
                let (task, stats, _) =
                    tsc::ppddl::load_task_with_stats(&map, &ids).expect("grounds");
                if run == 0 {
                    let name = p.strip_prefix(&dir).unwrap_or(p).display().to_string();
                    per_problem.push((name, stats.atoms, task.actions.len()));
                }
            }
        });
        times.push(wall);
        cpus.extend(cpu);
    }
    let cpu = (!cpus.is_empty()).then(|| median(cpus));
    println!(
        "load_task (parse, check, ground), all {} problems: wall {:.0} ms{} (median of {runs})",
        sets.len(),
        median(times) * 1e3,
        cpu_text(cpu)
    );

    // 3. the largest problems by ground actions, each on its own
    per_problem.sort_by(|a, b| b.2.cmp(&a.2).then(a.0.cmp(&b.0)));
    println!("largest problems (median of {runs} runs each):");
    for (name, atoms, actions) in per_problem.iter().take(6) {
        let (_, set) = sets
            .iter()
            .find(|(p, _)| p.strip_prefix(&dir).unwrap_or(p).display().to_string() == *name)
            .unwrap();
        let mut map = SourceMap::new();
        let ids: Vec<usize> = set
            .iter()
            .map(|f| map.add(f.display().to_string(), std::fs::read_to_string(f).unwrap()))
            .collect();
        let mut ts = Vec::new();
        let mut cs = Vec::new();
        let mut ground_only = Vec::new();
        for _ in 0..runs {
            let (r, wall, cpu) = timed(|| tsc::ppddl::load_task_with_stats(&map, &ids).unwrap());
            ts.push(wall);
            cs.extend(cpu);
            ground_only.push(r.1.seconds);
        }
        let cpu = (!cs.is_empty()).then(|| median(cs));
        println!(
            "  {name}: {atoms} atoms, {actions} actions: load wall {:.1} ms{} (grounding wall {:.1} ms)",
            median(ts) * 1e3,
            cpu_text(cpu),
            median(ground_only) * 1e3
        );
    }
}
