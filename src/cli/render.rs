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
    let bytes = if png {
        match crate::render::png(&svg) {
            Ok(b) => b,
            Err(e) => return super::fail(e),
        }
    } else {
        svg.into_bytes()
    };
    if let Some(dir) = &args.symbols {
        if let Err(code) = symbols(&args, &sim, dir) {
            return code;
        }
        if args.out.is_none() {
            return 0;
        }
    }
    match &args.out {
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
    let pool = crate::render::pool(
        sim,
        &c.options,
        args.seed,
        crate::render::POOL_EPISODES,
        crate::render::POOL_OPTIONS,
    );
    let grounded = crate::render::ground(sim, &c, pool);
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
