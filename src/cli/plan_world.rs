//! `tsc plan WORLD`: compile the world, plan with the bundled planner, then run the policy's
//! options in the world itself, closed loop, and measure how often the world's goal is reached.

use super::Format;
use crate::abstraction::closed_loop::{self, Binding};
use crate::abstraction::naming::Style;
use crate::plan::{Budget, Planner, PlannerConfig};
use crate::ppddl::task::{Cond, State, Task};
use serde_json::json;
use std::io::Write;
use std::path::Path;
use std::time::{Duration, Instant};

/// What the world path of `tsc plan` takes.
#[derive(Debug, Clone)]
pub struct WorldArgs<'a> {
    pub world: &'a Path,
    pub rollouts: usize,
    pub seed: u64,
    pub format: Format,
    /// Seconds for the first search.
    pub time_limit: f64,
    /// Options one rollout may run at most.
    pub max_options: usize,
    /// Where to write the trace of the rollouts (JSON lines).
    pub trace: Option<&'a Path>,
}

/// Surprises a rollout replans around at most.
const MAX_SURPRISES: usize = 64;

/// `task` with each action of `surprises` forbidden in the state where it surprised.
fn forbid(task: &Task, surprises: &[(State, usize)]) -> Task {
    let mut t = task.clone();
    for (s, a) in surprises {
        let here = Cond::And(s.atoms().map(Cond::Atom).collect());
        let pre = std::mem::replace(&mut t.actions[*a].precondition, Cond::True);
        t.actions[*a].precondition = Cond::And(vec![pre, Cond::Not(Box::new(here))]);
    }
    t
}

/// One line of the trace: an option run of rollout `rollout`.
fn trace_line(
    c: &crate::abstraction::pipeline::Compiled,
    task: &Task,
    rollout: usize,
    step: &closed_loop::Step,
) -> serde_json::Value {
    let names = |syms: &[usize]| -> Vec<&str> {
        syms.iter().map(|&s| c.names.symbols[s].as_str()).collect()
    };
    let observation: serde_json::Map<String, serde_json::Value> = c
        .model
        .variables
        .iter()
        .zip(step.observation)
        .map(|(n, &v)| (n.clone(), json!(v)))
        .collect();
    json!({
        "rollout": rollout,
        "option": step.index,
        "before": names(step.before),
        "action": task.actions[step.action].name.trim_start_matches('(').trim_end_matches(')'),
        "ended": step.ended.as_str(),
        "primitive_steps": step.primitive_steps,
        "after": names(step.after),
        "surprise": step.surprise,
        "observation": observation,
    })
}

pub fn run(a: &WorldArgs) -> u8 {
    let mut trace = match a.trace.map(std::fs::File::create) {
        None => None,
        Some(Ok(f)) => Some(std::io::BufWriter::new(f)),
        Some(Err(e)) => {
            eprintln!(
                "error: cannot write `{}`: {e}",
                a.trace.expect("given").display()
            );
            return 1;
        }
    };
    let t0 = Instant::now();
    let (sim, c) =
        match super::compile::load_and_compile(a.world, a.seed, None, Style::Readable, a.format) {
            Ok(x) => x,
            Err(code) => return code,
        };
    let compile_s = t0.elapsed().as_secs_f64();
    let mut map = crate::diag::SourceMap::new();
    let fd = map.add("domain.ppddl", c.emitted.domain.clone());
    let fp = map.add("problem.ppddl", c.emitted.problem.clone());
    let task = match crate::ppddl::load_task(&map, &[fd, fp]) {
        Ok(t) => t,
        Err(d) => {
            eprintln!("error: the compiled domain does not ground (a bug of `tsc compile`)");
            super::report(&map, &d, a.format);
            return 1;
        }
    };
    let t1 = Instant::now();
    let config = PlannerConfig {
        seed: a.seed,
        time_limit: Some(Duration::from_secs_f64(a.time_limit)),
        ..PlannerConfig::default()
    };
    let mut planner = Planner::new(&task, &config);
    let result = planner.solve_starts(&task.init);
    let plan_s = t1.elapsed().as_secs_f64();
    let plan: Vec<String> = result
        .plan
        .iter()
        .map(|&i| {
            task.actions[i]
                .name
                .trim_start_matches('(')
                .trim_end_matches(')')
                .to_string()
        })
        .collect();
    let binding = Binding::new(&c, &task);
    let mut trace_error: Option<std::io::Error> = None;
    let t2 = Instant::now();
    let mut successes = 0usize;
    let mut options = 0usize;
    let mut rereads = 0usize;
    let step_cap = crate::discover::DEFAULT_STEP_CAP;
    for r in 0..a.rollouts {
        let mut rng = crate::abstraction::stream(a.seed, 100, r as u64);
        // Replanning around surprises: the task with each surprising action forbidden in
        // the abstract state where it surprised (one slot per number of surprises).
        let slots: Vec<std::cell::OnceCell<Task>> = (0..MAX_SURPRISES)
            .map(|_| std::cell::OnceCell::new())
            .collect();
        let mut replanner: Option<(usize, Planner)> = None;
        // The rollout's surprises and, interleaved in the order they happened, the
        // (abstract state, action) pairs the policy chose whose option could not start in the
        // world there: planned around like surprises, or the fallback below may go round in a
        // cycle of abstract states back to the one the policy is stuck in.
        let mut all: Vec<(State, usize)> = Vec::new();
        let mut seen = 0usize;
        let mut act =
            |s: &State, startable: &dyn Fn(usize) -> bool, surprises: &[(State, usize)]| {
                all.extend(surprises[seen..].iter().cloned());
                seen = surprises.len();
                let a = loop {
                    let budget = Budget::new(Some(Duration::from_millis(500)));
                    let k = all.len().min(MAX_SURPRISES);
                    let a = if k == 0 {
                        planner.act(s, &budget)
                    } else {
                        if replanner.as_ref().map(|r| r.0) != Some(k) {
                            let t = slots[k - 1].get_or_init(|| forbid(&task, &all[..k]));
                            replanner = Some((k, Planner::new(t, &config)));
                        }
                        let p = &mut replanner.as_mut().expect("just set").1;
                        p.act(s, &budget)
                    };
                    match a {
                        Some(b) if !startable(b) && all.len() < MAX_SURPRISES => {
                            all.push((s.clone(), b));
                        }
                        _ => break a,
                    }
                };
                if let Some(a) = a.filter(|&a| startable(a)) {
                    return Some(a);
                }
                // No choice that can start here: of the actions the model allows whose options
                // can, the one whose outcomes lead to the lowest expected cost-to-go.
                let mut best: Option<(f64, usize)> = None;
                for (i, action) in task.actions.iter().enumerate() {
                    if !action.applicable(s)
                        || !startable(i)
                        || all.iter().any(|(q, b)| q == s && *b == i)
                    {
                        continue;
                    }
                    let q: f64 = action
                        .outcomes(s)
                        .iter()
                        .map(|o| o.prob * planner.value(&[(1.0, o.apply(s))]))
                        .sum();
                    if best.is_none_or(|(b, _)| q < b) {
                        best = Some((q, i));
                    }
                }
                best.map(|(_, i)| i)
            };
        let mut observe = |step: &closed_loop::Step| {
            if let Some(w) = trace.as_mut() {
                let line = trace_line(&c, &task, r, step);
                if let Err(e) = writeln!(w, "{line}") {
                    trace_error.get_or_insert(e);
                }
            }
        };
        let out = closed_loop::rollout(
            &sim,
            &c,
            &task,
            &binding,
            &mut act,
            a.max_options,
            step_cap,
            &mut rng,
            &mut observe,
        );
        if let Some(w) = trace.as_mut() {
            let end =
                json!({"rollout": r, "reached_goal": out.reached_goal, "options": out.options});
            if let Err(e) = writeln!(w, "{end}") {
                trace_error.get_or_insert(e);
            }
        }
        successes += out.reached_goal as usize;
        options += out.options;
        rereads += out.reread;
    }
    let run_s = t2.elapsed().as_secs_f64();
    if let Some(e) = trace_error.or_else(|| trace.as_mut().and_then(|w| w.flush().err())) {
        eprintln!(
            "error: cannot write `{}`: {e}",
            a.trace.expect("a trace was written").display()
        );
        return 1;
    }
    let rate = if a.rollouts > 0 {
        successes as f64 / a.rollouts as f64
    } else {
        0.0
    };
    let mean_options = if a.rollouts > 0 {
        options as f64 / a.rollouts as f64
    } else {
        0.0
    };
    let r3 = |x: f64| (x * 1000.0).round() / 1000.0;
    match a.format {
        Format::Json => {
            let v = json!({
                "world": a.world.display().to_string(),
                "plan": plan,
                "model_goal_probability": result.goal_probability,
                "model_goal_probability_exact": result.exact,
                "rollouts": a.rollouts,
                "world_success_rate": rate,
                "mean_options": mean_options,
                "observations_read_afresh": rereads,
                "compile_s": r3(compile_s),
                "plan_s": r3(plan_s),
                "rollouts_s": r3(run_s),
            });
            println!("{v}");
        }
        Format::Text => {
            super::compile::print_summary(&c, &a.world.display().to_string());
            println!("plan ({} options, the most likely run):", plan.len());
            for (i, p) in plan.iter().enumerate() {
                println!("{:>4} {p}", i + 1);
            }
            println!(
                "model goal probability: {:.4} ({})",
                result.goal_probability,
                if result.exact { "exact" } else { "estimated" }
            );
            println!(
                "world: {successes} of {} rollouts reached the goal ({:.1} %), {mean_options:.1} options on average",
                a.rollouts,
                100.0 * rate
            );
            println!("time: compile {compile_s:.2} s, plan {plan_s:.2} s, rollouts {run_s:.2} s");
        }
    }
    if result.solved && successes > 0 {
        0
    } else {
        1
    }
}
