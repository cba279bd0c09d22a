//! `tsc plan WORLD`: compile the world, plan with the bundled planner, then run the policy's
//! options in the world itself, closed loop, and measure how often the world's goal is reached.

use super::Format;
use crate::abstraction::closed_loop;
use crate::abstraction::naming::Style;
use crate::ppddl::task::Task;
use serde_json::json;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// What the world path of `tsc plan` takes.
#[derive(Debug, Clone)]
pub struct WorldArgs<'a> {
    /// The world file.
    pub world: &'a Path,
    /// Runs of the policy in the world, each from a reset.
    pub rollouts: usize,
    /// Seed of the compile, the planner and the rollouts.
    pub seed: u64,
    /// Format of the report and the diagnostics.
    pub format: Format,
    /// Seconds of planning in all (the refinement rounds', the first search, the replans),
    /// counted in planner work and capped at that much CPU time.
    pub time_limit: f64,
    /// Options one rollout may run at most.
    pub max_options: usize,
    /// Where to write the trace of the rollouts (JSON lines).
    pub trace: Option<&'a Path>,
    /// Rounds of refinement before the final run.
    pub refine: usize,
    /// Where to write the plan (one ground action a line, as `tsc validate` reads it).
    pub save_plan: Option<&'a Path>,
    /// Where to write the final search's policy graph (dot).
    pub emit_policy: Option<&'a Path>,
    /// Learn from this experience directory instead of discovering and exploring.
    pub from_experience: Option<&'a Path>,
}

/// One line of the trace: an option run of rollout `rollout`.
fn trace_line(
    sim: &crate::sim::Simulator,
    c: &crate::abstraction::pipeline::Compiled,
    task: &Task,
    rollout: usize,
    step: &closed_loop::Step<crate::sim::State>,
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
        "world_before": world_state(sim, step.state_before),
        "world_after": world_state(sim, step.state_after),
        "rollout": rollout,
        "option": step.index,
        "before": names(step.before),
        "action": task.actions[step.action].bare_name(),
        "ended": step.ended.as_str(),
        "primitive_steps": step.primitive_steps,
        "after": names(step.after),
        "surprise": step.surprise,
        "observation": observation,
    })
}

/// The world compiled as `tsc plan WORLD` and `tsc report` start (refining `refine` rounds,
/// each run as `run_cfg` says) and its task grounded, with the compile's seconds; on failure
/// the diagnostics are reported in `format` and the exit code is the error.
pub fn compile_and_ground(
    world: &Path,
    seed: u64,
    from_experience: Option<&Path>,
    format: Format,
    refine: usize,
    run_cfg: &crate::refine::RunConfig,
) -> Result<(super::compile::Loaded, Task, f64), u8> {
    let t0 = Instant::now();
    let rcfg = crate::refine::RefineConfig {
        rounds: refine,
        ..crate::refine::RefineConfig::default()
    };
    let loaded = super::compile::load_and_compile(
        world,
        seed,
        from_experience,
        Style::Readable,
        format,
        (refine > 0).then_some(super::compile::Refining {
            refine: &rcfg,
            run: run_cfg,
        }),
    )?;
    let compile_s = t0.elapsed().as_secs_f64();
    match crate::refine::ground(&loaded.compiled) {
        Ok(task) => Ok((loaded, task, compile_s)),
        Err((map, d)) => {
            eprintln!("error: the compiled domain does not ground (a bug of `tsc compile`)");
            super::report(&map, &d, format);
            Err(1)
        }
    }
}

/// What `tsc plan WORLD --format json` prints of a compile (`loaded`) and its final run:
/// the plan, the model's goal probability, the world's success, the timings, the rounds.
/// Shared with the Python package's `tsc.plan`.
pub fn summary_json<S>(
    world: &str,
    loaded: &super::compile::Loaded,
    run: &crate::refine::WorldRun<S>,
    task: &crate::ppddl::task::Task,
    compile_s: f64,
) -> serde_json::Value {
    let r3 = |x: f64| (x * 1000.0).round() / 1000.0;
    let mut out = run_json(world, run, task);
    if let Some(m) = out.as_object_mut() {
        m.insert("compile_s".into(), json!(r3(compile_s)));
        m.insert("plan_s".into(), json!(r3(run.plan_s)));
        m.insert("rollouts_s".into(), json!(r3(run.run_s)));
        m.insert("planning_work_units".into(), json!(run.work));
        m.insert(
            "time_capped".into(),
            json!(loaded.time_capped || run.time_capped),
        );
        m.insert("refine".into(), super::compile::rounds_json(&loaded.rounds));
    }
    out
}

/// What a run of the policy in the world measured, as [`summary_json`] names it (the
/// seconds and the compile aside): the plan, the model's goal probability, the world's
/// success. Shared with the Python package's `Compiled.plan`.
pub fn run_json<S>(
    world: &str,
    run: &crate::refine::WorldRun<S>,
    task: &crate::ppddl::task::Task,
) -> serde_json::Value {
    let disagreement = run.disagreement().map(|d| {
        json!({
            "model_goal_probability": d.model,
            "successes": d.successes,
            "judged_rollouts": d.judged,
            "chance": d.chance,
            "most_refuted": refuted_json(run, task),
        })
    });
    json!({
        "world": world,
        "plan": run.plan,
        "model_goal_probability": run.goal_probability,
        "model_goal_probability_exact": run.exact,
        "rollouts": run.rollouts,
        "world_success_rate": run.success_rate(),
        "starved_rollouts": run.starved,
        "mean_options": run.mean_options(),
        "observations_read_afresh": run.rereads,
        "time_capped": run.time_capped,
        "disagreement": disagreement,
    })
}

/// The actions a refuting world contradicted most, at most this many (W0840).
const REFUTED_SHOWN: usize = 3;

fn refuted_json<S>(
    run: &crate::refine::WorldRun<S>,
    task: &crate::ppddl::task::Task,
) -> serde_json::Value {
    run.most_refuted(REFUTED_SHOWN)
        .iter()
        .map(|t| {
            json!({
                "action": task.actions[t.action].bare_name(),
                "runs": t.runs,
                "could_not_start": t.could_not_start,
                "surprised": t.surprised,
                "first_in_rollouts": t.first,
            })
        })
        .collect()
}

/// W0840: the world refutes the model (see [`crate::refine::WorldRun::disagreement`]), at the
/// world's goal, with the actions the world contradicted most.
fn disagreement_warning<S>(
    world: &std::path::Path,
    run: &crate::refine::WorldRun<S>,
    task: &crate::ppddl::task::Task,
) -> Option<(crate::diag::SourceMap, crate::diag::Diagnostic)> {
    let d = run.disagreement()?;
    let mut map = crate::diag::SourceMap::new();
    let file = map.read(world).ok()?;
    let span = crate::world::goal_span(&map, file).unwrap_or(0..0);
    let mut diag = crate::diag::Diagnostic::warning(
        "W0840",
        format!(
            "the learned model does not predict this world: it reaches the goal with probability {:.3}, the world's rollouts did {} of {} times",
            d.model, d.successes, d.judged
        ),
    )
    .at(
        file,
        span,
        format!(
            "a count this far out has a chance of {} if the model were right",
            if d.chance == 0.0 {
                "0".to_string()
            } else {
                format!("{:.1e}", d.chance)
            }
        ),
    );
    let times = |n: usize| {
        if n == 1 {
            "once".to_string()
        } else {
            format!("{n} times")
        }
    };
    for t in run.most_refuted(REFUTED_SHOWN) {
        let mut what = Vec::new();
        if t.first > 0 {
            what.push(format!(
                "the first contradiction in {} of {} rollouts",
                t.first, d.judged
            ));
        }
        if t.could_not_start > 0 {
            what.push(format!(
                "could not start where the model said it could, {}",
                times(t.could_not_start)
            ));
        }
        if t.surprised > 0 {
            what.push(format!(
                "run {}, {} with a result the model does not foresee",
                times(t.runs),
                t.surprised
            ));
        }
        diag = diag.with_note(format!(
            "`{}`: {}",
            task.actions[t.action].bare_name(),
            what.join("; ")
        ));
    }
    Some((
        map,
        diag.with_help(
            "`--trace FILE` records every run, and `tsc compile --explain` what each partition learned; more refinement (`--refine N`), another `--seed` or a longer exploration may learn the world; a world that stays wrong is worth a report with its seed",
        ),
    ))
}

/// The world's whole state by name (`agent.x`, `agent.y` in pixels, then every slot as
/// `tsc simulate` and `tsc render --state` name it): what `tsc render --trace` draws.
fn world_state(sim: &crate::sim::Simulator, s: &crate::sim::State) -> serde_json::Value {
    use crate::sim::env::Env;
    let mut values = Vec::new();
    sim.full_state(s, &mut values);
    let map: serde_json::Map<String, serde_json::Value> = sim
        .full_state_names()
        .into_iter()
        .zip(values)
        .map(|(n, v)| (n, json!(v)))
        .collect();
    serde_json::Value::Object(map)
}

#[expect(
    clippy::expect_used,
    reason = "a trace error comes only from a trace file"
)]
/// Runs `tsc plan WORLD`: compiles (and refines), plans and runs the rollouts, writes what
/// is asked; returns the exit code (1 when the world does not check, no plan reaches the goal
/// in the model or no rollout reached it in the world).
pub fn run(a: &WorldArgs) -> u8 {
    if let Err(code) = super::expect_world(a.world, "plan") {
        return code;
    }
    // Every file goes to a temporary beside it, renamed over it at the end only.
    let mut outputs = super::output::Outputs::new();
    let trace = match a.trace.map(|p| outputs.create(p)) {
        None => None,
        Some(Ok(f)) => Some(std::io::BufWriter::new(f)),
        Some(Err(e)) => return super::fail(e),
    };
    let run_cfg = crate::refine::RunConfig {
        rollouts: a.rollouts,
        seed: a.seed,
        time_limit: a.time_limit,
        max_options: a.max_options,
        emit_policy: false,
    };
    let (loaded, task, compile_s) = match compile_and_ground(
        a.world,
        a.seed,
        a.from_experience,
        a.format,
        a.refine,
        &run_cfg,
    ) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let (sim, c) = (&loaded.sim, &loaded.compiled);
    let mut trace_error: Option<std::io::Error> = None;
    let trace = std::cell::RefCell::new(trace);
    let mut observe = |r: usize, step: &closed_loop::Step<crate::sim::State>| {
        if let Some(w) = trace.borrow_mut().as_mut() {
            let line = trace_line(sim, c, &task, r, step);
            if let Err(e) = writeln!(w, "{line}") {
                trace_error.get_or_insert(e);
            }
        }
    };
    let mut end_error: Option<std::io::Error> = None;
    let reporter = super::progress::Reporter::new();
    reporter.update("plan", 0, 1);
    let mut finished = |r: usize, out: &closed_loop::Rollout| {
        reporter.update("rollouts", r + 1, a.rollouts);
        if let Some(w) = trace.borrow_mut().as_mut() {
            let end =
                json!({"rollout": r, "reached_goal": out.reached_goal, "options": out.options});
            if let Err(e) = writeln!(w, "{end}") {
                end_error.get_or_insert(e);
            }
        }
    };
    // `--time-limit` bounds the planning of the whole command: what the rounds spent is gone.
    let final_cfg = crate::refine::RunConfig {
        time_limit: (a.time_limit - loaded.planning_s).max(0.0),
        emit_policy: a.emit_policy.is_some(),
        ..run_cfg.clone()
    };
    let run = crate::refine::run_in_world(sim, c, &task, &final_cfg, &mut observe, &mut finished);
    reporter.finish();
    let mut trace = trace.into_inner();
    let trace_error = trace_error.or(end_error);
    let (plan, successes, plan_s, run_s) = (&run.plan, run.successes, run.plan_s, run.run_s);
    if let Some(e) = trace_error.or_else(|| trace.as_mut().and_then(|w| w.flush().err())) {
        return super::fail(format!(
            "cannot write `{}`: {e}",
            a.trace.expect("a trace was written").display()
        ));
    }
    drop(trace);
    let succeeded = run.solved && successes > 0;
    // The plan and the policy graph are written by a run that succeeds only; the trace of any
    // run that went through (it shows why the rollouts failed, when they did).
    if succeeded {
        if let (Some(path), Some(dot)) = (a.emit_policy, &run.policy_dot) {
            if let Err(e) = outputs.file(path, dot.as_bytes()) {
                return super::fail(e);
            }
        }
        if let Some(path) = a.save_plan {
            let names = run
                .plan_actions
                .iter()
                .map(|&i| task.actions[i].name.as_str());
            if let Err(e) = outputs.file(path, super::plan::plan_text(names).as_bytes()) {
                return super::fail(e);
            }
        }
    }
    if let Err(e) = outputs.commit() {
        return super::fail(e);
    }
    let capped = loaded.time_capped || run.time_capped;
    let rate = run.success_rate();
    let mean_options = run.mean_options();
    match a.format {
        Format::Json => {
            let v = summary_json(
                &a.world.display().to_string(),
                &loaded,
                &run,
                &task,
                compile_s,
            );
            println!("{v}");
        }
        Format::Text => {
            super::compile::print_summary(c, &a.world.display().to_string());
            super::compile::print_rounds(&loaded.rounds);
            if plan.is_empty() && !run.solved {
                println!("no plan: the model gives the goal probability 0 from the start");
            } else {
                println!("plan ({} options, the most likely run):", plan.len());
            }
            for (i, p) in plan.iter().enumerate() {
                println!("{:>4} {p}", i + 1);
            }
            println!(
                "model goal probability: {:.4} ({})",
                run.goal_probability.clamp(0.0, 1.0) + 0.0,
                if run.exact { "exact" } else { "estimated" }
            );
            println!(
                "world: {successes} of {} rollouts reached the goal ({:.1} %), {mean_options:.1} options on average",
                a.rollouts,
                100.0 * rate
            );
            println!(
                "time: compile {compile_s:.2} s, plan {plan_s:.2} s, rollouts {run_s:.2} s; the final run's planning {} units of work",
                run.work
            );
            if run.starved > 0 {
                println!(
                    "note: {} rollouts missed the goal having started after the planning time was spent, on the policy planned by then; a larger --time-limit gives them time to replan",
                    run.starved
                );
            }
            if capped {
                println!("note: the time limit stopped a search before its work was done, so this run depends on the machine's speed; a larger --time-limit makes it the same everywhere");
            }
            if let Some((map, d)) = disagreement_warning(a.world, &run, &task) {
                super::report(&map, &[d], a.format);
            }
        }
    }
    if succeeded {
        0
    } else {
        super::plan::not_written(
            &[a.save_plan, a.emit_policy],
            if run.solved {
                "no rollout reached the goal in the world"
            } else {
                "no plan reaches the goal in the model"
            },
        );
        1
    }
}
