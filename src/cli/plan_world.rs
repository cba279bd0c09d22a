//! `tsc plan WORLD`: compile the world, plan with the bundled planner, then run the policy's
//! options in the world itself, closed loop, and measure how often the world's goal is reached.

use super::Format;
use crate::abstraction::closed_loop::{self, Binding};
use crate::abstraction::naming::Style;
use crate::plan::{Budget, Planner, PlannerConfig};
use serde_json::json;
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
}

pub fn run(a: &WorldArgs) -> u8 {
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
    let t2 = Instant::now();
    let mut successes = 0usize;
    let mut options = 0usize;
    let mut rereads = 0usize;
    let step_cap = crate::discover::DEFAULT_STEP_CAP;
    for r in 0..a.rollouts {
        let mut rng = crate::abstraction::stream(a.seed, 100, r as u64);
        let mut act = |s: &crate::ppddl::task::State| {
            planner.act(s, &Budget::new(Some(Duration::from_millis(500))))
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
        );
        successes += out.reached_goal as usize;
        options += out.options;
        rereads += out.reread;
    }
    let run_s = t2.elapsed().as_secs_f64();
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
