//! `tsc report WORLD -o report.html`: compile, plan and run a world as `tsc plan WORLD` does,
//! and write one self-contained HTML page of it all (`crate::report`).

use crate::abstraction::closed_loop;
use crate::sim::env::Env;
use std::path::PathBuf;

/// The arguments of `tsc report`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world
    pub world: PathBuf,
    /// Where to write the page
    #[arg(short, long)]
    pub out: PathBuf,
    /// Seed of the compile, the plan and the rollouts
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Rollouts run in the world
    #[arg(long, default_value_t = 50)]
    pub rollouts: usize,
    /// Refinement rounds before the final plan (as `tsc plan WORLD --refine`)
    #[arg(long, default_value_t = super::plan::REFINE)]
    pub refine: usize,
    /// Seconds of planning (as `tsc plan --time-limit`)
    #[arg(long, default_value_t = 60.0)]
    pub time_limit: f64,
}

/// Runs `tsc report`; 1 when the world does not load or compile or the page cannot be
/// written, 2 on a usage error.
pub fn run(args: Args) -> u8 {
    if let Err(code) = super::expect_world(&args.world, "report") {
        return code;
    }
    if let Err(code) =
        super::check_outputs(&[&args.world], &[(&args.out, super::output::Kind::File)])
    {
        return code;
    }
    let run_cfg = crate::refine::RunConfig {
        rollouts: args.rollouts,
        seed: args.seed,
        time_limit: args.time_limit,
        max_options: 200,
        emit_policy: false,
    };
    let (loaded, task, compile_s) = match super::plan_world::compile_and_ground(
        &args.world,
        args.seed,
        None,
        super::Format::Text,
        args.refine,
        &run_cfg,
    ) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let (sim, c) = (&loaded.sim, &loaded.compiled);
    let mut steps: Vec<crate::report::PlanStep> = vec![];
    let mut observe = |r: usize, step: &closed_loop::Step<crate::sim::State>| {
        if r == 0 {
            steps.push(crate::report::PlanStep {
                name: task.actions[step.action].name.clone(),
                at: (step.state_before.x, step.state_before.y),
                to: (step.state_after.x, step.state_after.y),
                surprise: step.surprise,
            });
        }
    };
    let final_cfg = crate::refine::RunConfig {
        time_limit: (args.time_limit - loaded.planning_s).max(0.0),
        ..run_cfg.clone()
    };
    let run = crate::refine::run_in_world(sim, c, &task, &final_cfg, &mut observe, &mut |_, _| {});
    let t1 = std::time::Instant::now();
    let grounded = crate::render::grounded(sim, c, args.seed);
    let start = sim.reset(&mut crate::rng::seeded(args.seed));
    let mut timings: Vec<(String, f64)> = c
        .timings
        .iter()
        .map(|t| (t.stage.to_string(), t.seconds))
        .collect();
    timings.push(("compile (whole, with refinement)".into(), compile_s));
    timings.push(("plan".into(), run.plan_s));
    timings.push(("rollouts".into(), run.run_s));
    timings.push((
        "pictures: states for the symbols".into(),
        t1.elapsed().as_secs_f64(),
    ));
    let command = format!(
        "tsc report {} -o {} --seed {} --rollouts {} --refine {}",
        args.world.display(),
        args.out.display(),
        args.seed,
        args.rollouts,
        args.refine
    );
    let world = args.world.display().to_string();
    // The compile's own discovery run (a report always discovers: it reads no experience).
    let (first, steps_run): (Vec<u64>, u64) = c.discovery.as_ref().map_or((vec![], 0), |d| {
        (d.options.iter().map(|o| o.first_step).collect(), d.steps)
    });
    let rounds: Vec<(f64, f64)> = loaded
        .rounds
        .iter()
        .map(|r| (r.goal_probability, r.world_success))
        .collect();
    let facts = crate::report::Facts {
        world: &world,
        command: &command,
        seed: args.seed,
        plan: &run.plan,
        goal_probability: run.goal_probability,
        rollouts: (run.rollouts, run.successes),
        rollout: &steps,
        start: &start,
        timings: &timings,
        discovery: (&first, steps_run),
        rounds: &rounds,
    };
    let page = crate::report::html(sim, c, &grounded, &facts);
    if let Err(e) = super::output::write_file(&args.out, page.as_bytes()) {
        return super::fail(e);
    }
    eprintln!(
        "report of `{world}` written to `{}`: {} symbols, {} operators, {} of {} rollouts reached the goal",
        args.out.display(),
        c.model.symbols.symbols.len(),
        c.model.operators.len(),
        run.successes,
        run.rollouts
    );
    0
}
