//! `tsc render WORLD`: the map of a world as SVG or PNG.

use super::report;
use crate::diag::SourceMap;
use crate::sim::env::Env;
use std::path::PathBuf;

/// The arguments of `tsc render`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world to draw
    pub world: PathBuf,
    /// Where to write the picture: `.svg` or `.png` (default: SVG on standard output)
    #[arg(short, long)]
    pub out: Option<PathBuf>,
    /// Seed of the reset drawn (the start's noise, the levers' angles)
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Set variables of the state drawn: `door0.closed=0,agent.x=100` (the slot names of
    /// `tsc simulate`, and `agent.x`, `agent.y` in pixels)
    #[arg(long, value_name = "NAME=VALUE,...")]
    pub state: Option<String>,
    /// Resets sampled for the start region drawn around the agent's start (0: none)
    #[arg(long, default_value_t = 200, value_name = "N")]
    pub starts: usize,
    /// Also compile the world (with `--seed`) and draw each learned symbol where it holds,
    /// one SVG per symbol in this directory (`SYMBOL.svg`), named as in the domain
    #[arg(long, value_name = "DIR")]
    pub symbols: Option<PathBuf>,
    /// With `--symbols`: write PNG pictures (`SYMBOL.png`) instead of SVG
    #[arg(long, requires = "symbols")]
    pub png: bool,
    /// Draw a rollout of this trace (`tsc plan WORLD --trace FILE`) instead of one state: the
    /// world at the start and after each option, with the path so far, surprises in orange;
    /// an animated SVG, or a strip of frames with `--strip` or a `.png` output
    #[arg(long, value_name = "FILE", conflicts_with_all = ["state", "symbols"])]
    pub trace: Option<PathBuf>,
    /// With `--trace`: which rollout of the trace (its `rollout` number)
    #[arg(long, default_value_t = 0, requires = "trace", value_name = "N")]
    pub rollout: usize,
    /// With `--trace`: the frames side by side rather than an animation
    #[arg(long, requires = "trace")]
    pub strip: bool,
}

/// Runs `tsc render`: 1 when the world does not load or the picture cannot be written, 2 on
/// a bad `--state` or output name.
pub fn run(args: Args) -> u8 {
    let png = match args
        .out
        .as_ref()
        .and_then(|p| p.extension())
        .and_then(|e| e.to_str())
    {
        None if args.out.is_none() => false,
        Some("svg") => false,
        Some("png") => true,
        _ => {
            return super::usage(format!(
                "-o {}: the picture is written as `.svg` or `.png`",
                args.out
                    .as_ref()
                    .map_or(String::new(), |p| p.display().to_string())
            ))
        }
    };
    if let Some(o) = &args.out {
        if let Err(code) = super::check_outputs(&[&args.world], &[(o, super::output::Kind::File)]) {
            return code;
        }
    }
    let mut map = SourceMap::new();
    let id = match map.read(&args.world) {
        Ok(id) => id,
        Err(e) => return super::fail(e),
    };
    let world = match crate::world::load(&mut map, id) {
        Ok(w) => w,
        Err(d) => {
            report(&map, &d, super::Format::Text);
            return 1;
        }
    };
    let sim = crate::sim::Simulator::new(world);
    if let Some(trace) = &args.trace {
        let frames = if args.strip || png {
            crate::render::Frames::Strip
        } else {
            crate::render::Frames::Animation
        };
        let (start, steps, states) = match read_trace(&mut map, trace, &sim, args.rollout) {
            Ok(x) => x,
            Err(d) => {
                report(&map, &[d], super::Format::Text);
                return 1;
            }
        };
        let title = format!(
            "{}: rollout {} ({} options)",
            args.world.display(),
            args.rollout,
            steps.len()
        );
        let svg = crate::render::rollout_svg(&sim, &start, &steps, &states, &title, frames);
        return write_picture(args.out.as_deref(), svg, png);
    }
    let mut rng = crate::rng::seeded(args.seed);
    let mut s = sim.reset(&mut rng);
    if let Some(spec) = &args.state {
        for part in spec.split(',').filter(|p| !p.trim().is_empty()) {
            let Some((name, value)) = part.split_once('=') else {
                return super::usage(format!("--state {part}: write NAME=VALUE"));
            };
            let (name, value) = (name.trim(), value.trim());
            let Ok(v) = value.parse::<f64>() else {
                return super::usage(format!("--state {name}={value}: not a number"));
            };
            match name {
                "agent.x" => s = sim.with_agent(&s, v as i32, s.y),
                "agent.y" => s = sim.with_agent(&s, s.x, v as i32),
                _ => match sim.slot_index(name) {
                    Some(i) => s.slots[i] = v,
                    None => {
                        let names = sim.world().slot_names.iter().map(String::as_str);
                        let hint = crate::diag::did_you_mean(name, names)
                            .map_or(String::new(), |c| format!(" (did you mean `{c}`?)"));
                        return super::usage(format!(
                            "--state {name}: the world has no such variable{hint}"
                        ));
                    }
                },
            }
        }
    }
    let layers = crate::render::Layers {
        title: Some(format!("{} (seed {})", args.world.display(), args.seed)),
        starts: crate::render::starts(&sim, args.seed, args.starts),
        overlay: String::new(),
    };
    let svg = crate::render::map_svg(&sim, &s, &layers);
    if let Some(dir) = &args.symbols {
        if let Err(code) = symbols(&args, &sim, dir) {
            return code;
        }
        if args.out.is_none() {
            return 0;
        }
    }
    write_picture(args.out.as_deref(), svg, png)
}

/// Writes `svg` (as PNG when `png`) to `out`, or to standard output.
fn write_picture(out: Option<&std::path::Path>, svg: String, png: bool) -> u8 {
    let bytes = if png {
        match crate::render::png(&svg) {
            Ok(b) => b,
            Err(e) => return super::fail(e),
        }
    } else {
        svg.into_bytes()
    };
    match out {
        None => {
            print!("{}", String::from_utf8_lossy(&bytes));
            0
        }
        Some(o) => match super::output::write_file(o, &bytes) {
            Ok(()) => 0,
            Err(e) => super::fail(e),
        },
    }
}

/// A rollout of a trace that `tsc render --trace` draws: the state it started in, its
/// options and the state after each.
type TraceRollout = (
    crate::sim::State,
    Vec<crate::render::PlanStep>,
    Vec<crate::sim::State>,
);

/// Reads rollout `rollout` of a trace as `tsc plan WORLD --trace` writes it: its option
/// lines, in order, each with the world's state before and after (`world_before`,
/// `world_after`). A line that is not JSON, a line of the rollout without the world's
/// states (a trace of an older tsc) or with a variable the world does not have, and a
/// rollout the trace does not hold are errors (E0830) at the line.
#[expect(
    clippy::result_large_err,
    reason = "one diagnostic, returned once, to be printed"
)]
fn read_trace(
    map: &mut SourceMap,
    path: &std::path::Path,
    sim: &crate::sim::Simulator,
    rollout: usize,
) -> Result<TraceRollout, crate::diag::Diagnostic> {
    use crate::diag::Diagnostic;
    let id = map.read(path).map_err(|e| Diagnostic::error("E0000", e))?;
    let text = map.text(id).to_string();
    let names = sim.full_state_names();
    let mut start = None;
    let mut steps = Vec::new();
    let mut states = Vec::new();
    let mut rollouts = std::collections::BTreeSet::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let here = offset;
        offset += line.len();
        let content = line.trim_end();
        if content.trim().is_empty() {
            continue;
        }
        // The span of `needle` in the line (its first character when it is not there).
        let at_text = |d: Diagnostic, after: &str, needle: &str, m: &str| {
            let from = content.find(after).unwrap_or(0);
            let (a, len) = content[from..]
                .find(needle)
                .map_or((0, 1), |a| (from + a, needle.len()));
            d.at(id, here + a..here + a + len, m.to_string())
        };
        let at = |d: Diagnostic, m: &str| at_text(d, "", "", m);
        let v: serde_json::Value = match serde_json::from_str(content) {
            Ok(v) => v,
            Err(e) => {
                let col = here + e.column().saturating_sub(1).min(content.len());
                return Err(Diagnostic::error("E0830", format!("not a line of a trace: {e}"))
                    .at(id, col..(col + 1).min(here + content.len()), "here")
                    .with_help("a trace is what `tsc plan WORLD --trace FILE` writes: one JSON object a line"));
            }
        };
        let Some(r) = v.get("rollout").and_then(serde_json::Value::as_u64) else {
            return Err(at(
                Diagnostic::error("E0830", "a trace line without its `rollout` number"),
                "this line",
            ));
        };
        rollouts.insert(r);
        if r != rollout as u64 || v.get("action").is_none() {
            continue;
        }
        #[expect(
            clippy::result_large_err,
            reason = "one diagnostic, returned once, to be printed"
        )]
        let state = |key: &str| -> Result<crate::sim::State, Diagnostic> {
            let Some(obj) = v.get(key).and_then(serde_json::Value::as_object) else {
                return Err(at(
                    Diagnostic::error("E0830", format!("a trace line without `{key}`")),
                    "this line",
                )
                .with_help("traces of tsc before the world's states were traced cannot be drawn: run `tsc plan WORLD --trace FILE` again"));
            };
            let mut values = vec![f64::NAN; names.len()];
            for (name, x) in obj {
                let Some(i) = names.iter().position(|n| n == name) else {
                    return Err(at_text(
                        Diagnostic::error(
                            "E0830",
                            format!("`{name}` in `{key}` is not a variable of the world"),
                        ),
                        &format!("\"{key}\""),
                        &format!("\"{name}\""),
                        "not in the world",
                    )
                    .with_help("draw a trace with the world that made it"));
                };
                values[i] = x.as_f64().unwrap_or(f64::NAN);
            }
            if let Some(i) = values.iter().position(|x| !x.is_finite()) {
                return Err(at(
                    Diagnostic::error(
                        "E0830",
                        format!("`{key}` lacks a number for `{}`", names[i]),
                    ),
                    "this line",
                ));
            }
            Ok(crate::sim::State {
                x: values[0] as i32,
                y: values[1] as i32,
                slots: values[2..].to_vec(),
            })
        };
        let before = state("world_before")?;
        let after = state("world_after")?;
        let surprise = v
            .get("surprise")
            .and_then(serde_json::Value::as_bool)
            .unwrap_or(false);
        let name = v
            .get("action")
            .and_then(serde_json::Value::as_str)
            .unwrap_or("?")
            .to_string();
        steps.push(crate::render::PlanStep {
            name,
            at: (before.x, before.y),
            to: (after.x, after.y),
            surprise,
        });
        start.get_or_insert(before);
        states.push(after);
    }
    match start {
        Some(s) => Ok((s, steps, states)),
        None => {
            let held: Vec<String> = rollouts.iter().map(u64::to_string).collect();
            let mut d = Diagnostic::error(
                "E0830",
                format!("the trace holds no option of rollout {rollout}"),
            )
            .at(id, 0..text.len().min(1), "in this trace");
            d = if held.is_empty() {
                d.with_help("the trace is empty")
            } else {
                d.with_help(format!("its rollouts are {}", compact(&held)))
            };
            Err(d)
        }
    }
}

/// `0, 1, 2, …, 9` as `0–9` when the numbers run on; else the list.
fn compact(held: &[String]) -> String {
    let nums: Vec<u64> = held.iter().filter_map(|h| h.parse().ok()).collect();
    match (nums.first(), nums.last()) {
        (Some(a), Some(b)) if nums.len() > 2 && b - a + 1 == nums.len() as u64 => {
            format!("{a}–{b}")
        }
        _ => held.join(", "),
    }
}

/// Compiles the world and writes a picture of each symbol into `dir`.
fn symbols(args: &Args, sim: &crate::sim::Simulator, dir: &std::path::Path) -> Result<(), u8> {
    if dir.is_file() {
        return Err(super::usage(format!(
            "--symbols {}: a file, not a directory",
            dir.display()
        )));
    }
    let names = crate::abstraction::naming::WorldNames::new(sim.world());
    let config = crate::abstraction::pipeline::CompileConfig::default();
    let path = args.world.display().to_string();
    let c = crate::abstraction::pipeline::compile(
        sim,
        &path,
        &names,
        &config,
        args.seed,
        None,
        &|_, _, _| {},
    )
    .map_err(|e| super::fail(format!("{path}: {e}")))?;
    let grounded = crate::render::grounded(sim, &c, args.seed);
    std::fs::create_dir_all(dir).map_err(|e| super::fail(format!("{}: {e}", dir.display())))?;
    let mut out = super::output::Outputs::new();
    for s in 0..c.model.symbols.symbols.len() {
        let svg = crate::render::symbol_svg(sim, &c, &grounded, s);
        let name = c
            .names
            .symbols
            .get(s)
            .cloned()
            .unwrap_or_else(|| format!("s{s}"));
        if args.png {
            let png = crate::render::png(&svg).map_err(super::fail)?;
            out.file(&dir.join(format!("{name}.png")), &png)
                .map_err(super::fail)?;
        } else {
            out.file(&dir.join(format!("{name}.svg")), svg.as_bytes())
                .map_err(super::fail)?;
        }
    }
    out.commit().map_err(super::fail)?;
    eprintln!(
        "{} symbols of `{path}` (seed {}) drawn in `{}`",
        c.model.symbols.symbols.len(),
        args.seed,
        dir.display()
    );
    Ok(())
}
