//! Pictures of a world: the map drawn from the World IR (tiles and objects as their `draw`
//! declarations say, the agent, the start region, labelled rows and columns) as SVG written
//! here, and PNG through resvg.
//!
//! Every cell is [`CELL`] pixels in the picture, whatever the world's cell size; positions in
//! the world's pixels are scaled by `CELL / cell`.

use crate::sim::env::Env;
use crate::sim::{Simulator, State};
use crate::world::ir::{loc, Draw, Shape};
use std::fmt::Write as _;

/// The side of a map cell in the picture, in pixels.
pub const CELL: f64 = 32.0;
/// The margin left of the map (row labels) and above it (title and column labels).
pub const LEFT: f64 = 28.0;
/// See [`LEFT`].
pub const TOP: f64 = 40.0;

/// What a picture of the map shows besides the map.
#[derive(Debug, Clone, Default)]
pub struct Layers {
    /// A title line above the map.
    pub title: Option<String>,
    /// Starts drawn as the start region: the agent's (x, y) at reset, in world pixels.
    pub starts: Vec<(i32, i32)>,
    /// Extra SVG drawn over the map, in picture coordinates (symbols, plans).
    pub overlay: String,
}

/// The default drawing of a tile without `draw`.
fn tile_default(solid: bool, empty: bool) -> Draw {
    let colour = if solid {
        [0x3d, 0x44, 0x54]
    } else if empty {
        [0xf4, 0xf1, 0xe8]
    } else {
        [0xd0, 0xd0, 0xd0]
    };
    Draw {
        shape: Shape::Fill,
        colour,
        glyph: None,
    }
}

/// `#rrggbb`.
pub fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Black or white, whichever reads better on `c`.
fn ink(c: [u8; 3]) -> &'static str {
    let l = 0.299 * f64::from(c[0]) + 0.587 * f64::from(c[1]) + 0.114 * f64::from(c[2]);
    if l > 150.0 {
        "#1b1b1b"
    } else {
        "#ffffff"
    }
}

/// Text escaped for XML and HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A shape in the cell whose top left corner is (x, y) in the picture.
fn shape(out: &mut String, d: &Draw, x: f64, y: f64, class: &str) {
    let c = CELL;
    let col = hex(d.colour);
    let _ = match d.shape {
        Shape::Fill => writeln!(
            out,
            r#"<rect class="{class}" x="{x}" y="{y}" width="{c}" height="{c}" fill="{col}"/>"#
        ),
        Shape::Square => writeln!(
            out,
            r#"<rect class="{class}" x="{}" y="{}" width="{}" height="{}" rx="2" fill="{col}"/>"#,
            x + 0.2 * c,
            y + 0.2 * c,
            0.6 * c,
            0.6 * c
        ),
        Shape::Circle => writeln!(
            out,
            r#"<circle class="{class}" cx="{}" cy="{}" r="{}" fill="{col}"/>"#,
            x + c / 2.0,
            y + c / 2.0,
            0.34 * c
        ),
        Shape::Diamond => writeln!(
            out,
            r#"<polygon class="{class}" points="{},{} {},{} {},{} {},{}" fill="{col}"/>"#,
            x + c / 2.0,
            y + 0.12 * c,
            x + 0.88 * c,
            y + c / 2.0,
            x + c / 2.0,
            y + 0.88 * c,
            x + 0.12 * c,
            y + c / 2.0
        ),
        Shape::Bar => writeln!(
            out,
            r#"<rect class="{class}" x="{}" y="{y}" width="{}" height="{c}" fill="{col}"/>"#,
            x + 0.3 * c,
            0.4 * c
        ),
        Shape::Ladder => {
            let mut s = format!(
                r#"<g class="{class}" stroke="{col}" stroke-width="3"><line x1="{a}" y1="{y}" x2="{a}" y2="{e}"/><line x1="{b}" y1="{y}" x2="{b}" y2="{e}"/>"#,
                a = x + 0.25 * c,
                b = x + 0.75 * c,
                e = y + c
            );
            for k in 1..4 {
                let ry = y + f64::from(k) * c / 4.0;
                let _ = write!(
                    s,
                    r#"<line x1="{}" y1="{ry}" x2="{}" y2="{ry}"/>"#,
                    x + 0.25 * c,
                    x + 0.75 * c
                );
            }
            s.push_str("</g>");
            writeln!(out, "{s}")
        }
    };
    if let Some(g) = &d.glyph {
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" font-family="DejaVu Sans, sans-serif" font-size="{}" font-weight="bold" text-anchor="middle" fill="{}">{}</text>"#,
            x + c / 2.0,
            y + c / 2.0 + 0.18 * c,
            0.5 * c,
            ink(d.colour),
            esc(g)
        );
    }
}

/// The drawing of object `o` in state `s`: its kind's first `draw` whose condition holds,
/// else a grey circle with the kind's initial.
pub fn object_draw(sim: &Simulator, s: &State, o: usize) -> Draw {
    let w = sim.world();
    let ob = &w.objects[o];
    for (d, when) in &ob.draws {
        if when.is_none_or(|e| sim.eval_pure(s, e) != 0.0) {
            return d.clone();
        }
    }
    Draw {
        shape: Shape::Circle,
        colour: [0x95, 0xa5, 0xa6],
        glyph: w.kinds[ob.kind]
            .chars()
            .next()
            .map(|c| c.to_uppercase().to_string()),
    }
}

/// The picture's top left corner of cell (col, row).
pub fn cell_origin(col: i32, row: i32) -> (f64, f64) {
    (LEFT + f64::from(col) * CELL, TOP + f64::from(row) * CELL)
}

/// A world pixel position in the picture.
pub fn to_picture(sim: &Simulator, x: f64, y: f64) -> (f64, f64) {
    let k = CELL / f64::from(sim.world().cell);
    (LEFT + x * k, TOP + y * k)
}

/// The map of the world in state `s` as an SVG document.
pub fn map_svg(sim: &Simulator, s: &State, layers: &Layers) -> String {
    let w = sim.world();
    let (cols, rows) = (w.cols, w.rows);
    let title_width = layers
        .title
        .as_ref()
        .map_or(0.0, |t| LEFT + 7.5 * t.chars().count() as f64);
    let width = (LEFT + f64::from(cols) * CELL + 8.0).max(title_width);
    let height = TOP + f64::from(rows) * CELL + 8.0;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}">"#
    );
    let _ = writeln!(
        out,
        r##"<rect x="0" y="0" width="{width}" height="{height}" fill="#ffffff"/>"##
    );
    if let Some(t) = &layers.title {
        let _ = writeln!(
            out,
            r##"<text x="{LEFT}" y="16" font-family="DejaVu Sans, sans-serif" font-size="13" fill="#1b1b1b">{}</text>"##,
            esc(t)
        );
    }
    // column and row labels
    for c in 0..cols {
        let (x, _) = cell_origin(c, 0);
        let _ = writeln!(
            out,
            r##"<text x="{}" y="{}" font-family="DejaVu Sans, sans-serif" font-size="10" text-anchor="middle" fill="#555555">{c}</text>"##,
            x + CELL / 2.0,
            TOP - 5.0
        );
    }
    for r in 0..rows {
        let (_, y) = cell_origin(0, r);
        let _ = writeln!(
            out,
            r##"<text x="{}" y="{}" font-family="DejaVu Sans, sans-serif" font-size="10" text-anchor="end" fill="#555555">{r}</text>"##,
            LEFT - 5.0,
            y + CELL / 2.0 + 3.5
        );
    }
    // tiles: a shape other than a fill stands on the open tile's colour
    let open = w
        .tiles
        .iter()
        .find(|t| t.empty)
        .map(|t| {
            t.draw
                .clone()
                .unwrap_or_else(|| tile_default(t.solid, t.empty))
        })
        .unwrap_or_else(|| tile_default(false, true));
    out.push_str("<g class=\"tiles\">\n");
    for r in 0..rows {
        for c in 0..cols {
            let Some(t) = w.tile_at_cell(c, r) else {
                continue;
            };
            let d = t
                .draw
                .clone()
                .unwrap_or_else(|| tile_default(t.solid, t.empty));
            let (x, y) = cell_origin(c, r);
            if d.shape != Shape::Fill {
                shape(&mut out, &open, x, y, "tile");
            }
            shape(&mut out, &d, x, y, &format!("tile tile-{}", t.name));
        }
    }
    out.push_str("</g>\n");
    // the start region: the box around the agent's starts
    if !layers.starts.is_empty() {
        let (aw, ah) = (f64::from(w.agent_w), f64::from(w.agent_h));
        let xs = layers.starts.iter().map(|p| f64::from(p.0));
        let ys = layers.starts.iter().map(|p| f64::from(p.1));
        let (x0, x1) = (
            xs.clone().fold(f64::MAX, f64::min),
            xs.fold(f64::MIN, f64::max),
        );
        let (y0, y1) = (
            ys.clone().fold(f64::MAX, f64::min),
            ys.fold(f64::MIN, f64::max),
        );
        let (px0, py0) = to_picture(sim, x0 - aw / 2.0, y0);
        let (px1, py1) = to_picture(sim, x1 + aw / 2.0, y1 + ah);
        let _ = writeln!(
            out,
            r##"<rect class="start" x="{px0:.1}" y="{py0:.1}" width="{:.1}" height="{:.1}" fill="none" stroke="#16a085" stroke-width="2" stroke-dasharray="4 3"/>"##,
            px1 - px0,
            py1 - py0
        );
    }
    // objects on the map
    out.push_str("<g class=\"objects\">\n");
    for (o, ob) in w.objects.iter().enumerate() {
        if sim.object_location(s, o) != loc::MAP {
            continue;
        }
        let (c, r) = sim.object_cell(s, o);
        let (x, y) = cell_origin(c, r);
        let d = object_draw(sim, s, o);
        let _ = writeln!(out, r#"<g class="object" data-object="{}">"#, esc(&ob.name));
        let _ = writeln!(
            out,
            "<title>{} ({})</title>",
            esc(&ob.name),
            esc(&w.kinds[ob.kind])
        );
        shape(&mut out, &d, x, y, "object-shape");
        out.push_str("</g>\n");
    }
    out.push_str("</g>\n");
    // the agent
    let (aw, ah) = (f64::from(w.agent_w), f64::from(w.agent_h));
    let (ax, ay) = to_picture(sim, f64::from(s.x) - aw / 2.0, f64::from(s.y));
    let k = CELL / f64::from(w.cell);
    let _ = writeln!(
        out,
        r##"<rect class="agent" x="{ax:.1}" y="{ay:.1}" width="{:.1}" height="{:.1}" rx="3" fill="#27ae60" stroke="#14532d" stroke-width="1.5"><title>agent at ({}, {})</title></rect>"##,
        aw * k,
        ah * k,
        s.x,
        s.y
    );
    out.push_str(&layers.overlay);
    out.push_str("</svg>\n");
    out
}

/// The starts of `n` resets (seeds `seed`, `seed + 1`, …): the agent's (x, y).
pub fn starts(sim: &Simulator, seed: u64, n: usize) -> Vec<(i32, i32)> {
    (0..n as u64)
        .map(|i| {
            let mut rng = crate::rng::seeded(seed.wrapping_add(i));
            let s = sim.reset(&mut rng);
            (s.x, s.y)
        })
        .collect()
}

/// An SVG document as PNG bytes (resvg; text in the system's fonts, where there are any).
pub fn png(svg: &str) -> Result<Vec<u8>, String> {
    let mut opt = resvg::usvg::Options::default();
    opt.fontdb_mut().load_system_fonts();
    let tree = resvg::usvg::Tree::from_str(svg, &opt).map_err(|e| format!("the SVG: {e}"))?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| "an empty picture".to_string())?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    pixmap.encode_png().map_err(|e| format!("PNG: {e}"))
}

/// Episodes of the pool of states symbols are drawn with ([`pool`]).
pub const POOL_EPISODES: usize = 40;
/// Options an episode of the pool runs.
pub const POOL_OPTIONS: usize = 250;

/// World states to draw learned symbols with: where the discovered options lead from resets.
pub struct Pool {
    /// The states.
    pub states: Vec<State>,
    /// Their observations.
    pub observations: Vec<Vec<f64>>,
}

/// `episodes` runs of `options` options each from resets (seeds `seed`, `seed + 1`, …),
/// each option chosen at random among those that can start; every state reached.
pub fn pool(
    sim: &Simulator,
    options: &[crate::discover::Opt],
    seed: u64,
    episodes: usize,
    steps: usize,
) -> Pool {
    let mut p = Pool {
        states: vec![],
        observations: vec![],
    };
    for e in 0..episodes as u64 {
        let mut rng = crate::rng::seeded(seed.wrapping_add(e));
        let mut s = sim.reset(&mut rng);
        for _ in 0..steps {
            let mut obs = vec![];
            sim.observe(&s, &mut obs);
            p.states.push(s.clone());
            p.observations.push(obs);
            let set = crate::explore::can_start_set(sim, options, &s);
            if set == 0 {
                break;
            }
            let o = crate::explore::pick(set, &mut rng);
            crate::discover::execute(sim, options[o], &mut s, &mut rng, 5000);
        }
    }
    p
}

/// Whether state variable `v` follows the agent: it changes when the agent moves a cell.
fn follows_agent(sim: &Simulator, pool: &Pool, v: usize) -> bool {
    let cell = sim.world().cell;
    pool.states.iter().take(50).any(|s| {
        let mut a = vec![];
        let mut b = vec![];
        sim.observe(s, &mut a);
        sim.observe(&sim.with_agent(s, s.x + cell, s.y + cell), &mut b);
        a.get(v) != b.get(v)
    })
}

/// What the symbols of a compiled world are drawn with: a pool of states, each state's
/// grounding ([`crate::abstraction::closed_loop::abstract_observation`]: the symbol of each
/// factor that holds there), and which state variables follow the agent.
pub struct Grounded {
    /// The states.
    pub pool: Pool,
    /// Per state of the pool: the symbols that hold.
    pub symbols: Vec<Vec<usize>>,
    /// Per state variable: whether it changes when the agent moves.
    pub follows_agent: Vec<bool>,
}

/// Grounds every state of `pool` in the compiled model.
pub fn ground(sim: &Simulator, c: &crate::abstraction::pipeline::Compiled, pool: Pool) -> Grounded {
    // Per factor, the symbol of each distinct projection of the observations once (a
    // position repeats across thousands of states): the same answer as
    // `abstract_observation` for each state.
    let mut symbols: Vec<Vec<usize>> = vec![vec![]; pool.observations.len()];
    for (f, fac) in c.model.factors.iter().enumerate() {
        let mut seen: std::collections::HashMap<Vec<u64>, Option<usize>> =
            std::collections::HashMap::new();
        for (i, o) in pool.observations.iter().enumerate() {
            let key: Vec<u64> = fac.variables.iter().map(|&v| o[v].to_bits()).collect();
            let s = *seen
                .entry(key)
                .or_insert_with(|| crate::abstraction::closed_loop::factor_symbol(c, f, o));
            if let Some(s) = s {
                symbols[i].push(s);
            }
        }
    }
    for s in &mut symbols {
        s.sort_unstable();
    }
    let follows_agent = (0..c.model.variables.len())
        .map(|v| follows_agent(sim, &pool, v))
        .collect();
    Grounded {
        pool,
        symbols,
        follows_agent,
    }
}

/// A learned symbol drawn on the map: where it holds (the states of the pool whose
/// grounding picks it). A symbol over the agent's position is the region of the cells where
/// the agent stands in those states; a symbol over objects is the map in one of them, those
/// objects outlined.
pub fn symbol_svg(
    sim: &Simulator,
    c: &crate::abstraction::pipeline::Compiled,
    g: &Grounded,
    symbol: usize,
) -> String {
    let pool = &g.pool;
    let m = &c.model;
    let sym = &m.symbols.symbols[symbol];
    let vars = &m.factors[sym.factor].variables;
    let holders: Vec<usize> = (0..pool.states.len())
        .filter(|&i| g.symbols[i].contains(&symbol))
        .collect();
    let name = c.names.symbols.get(symbol).cloned().unwrap_or_default();
    let var_names: Vec<&str> = vars.iter().map(|&v| m.variables[v].as_str()).collect();
    let title = if holders.is_empty() {
        format!(
            "{name} over {}: in none of {} sampled states (drawn: a reset)",
            var_names.join(", "),
            pool.states.len()
        )
    } else {
        format!(
            "{name} over {}: {} of {} sampled states",
            var_names.join(", "),
            holders.len(),
            pool.states.len()
        )
    };
    let positional = vars
        .iter()
        .any(|&v| g.follows_agent.get(v).copied().unwrap_or(false));
    let base = holders
        .first()
        .map_or_else(|| pool.states[0].clone(), |&i| pool.states[i].clone());
    let overlay = symbol_overlay(sim, c, g, symbol, ("#e74c3c", "#f39c12"));
    let layers = Layers {
        title: Some(title),
        starts: vec![],
        overlay,
    };
    let mut svg = map_svg(sim, &base, &layers);
    if positional {
        // the region is the picture: the agent of one state would hide a cell of it
        if let (Some(a), Some(b)) = (svg.find("<rect class=\"agent\""), svg.find("</rect>")) {
            if a < b {
                svg.replace_range(a..b + "</rect>".len(), "");
            }
        }
    }
    svg
}

/// Where a symbol holds, as SVG to lay over the map: the cells the agent stands in (a symbol
/// over its position) filled in `colours.0`, and the objects its variables read outlined in
/// `colours.1`, in the first state of the pool where it holds.
pub fn symbol_overlay(
    sim: &Simulator,
    c: &crate::abstraction::pipeline::Compiled,
    g: &Grounded,
    symbol: usize,
    colours: (&str, &str),
) -> String {
    let pool = &g.pool;
    let m = &c.model;
    let vars = &m.factors[m.symbols.symbols[symbol].factor].variables;
    let holders: Vec<usize> = (0..pool.states.len())
        .filter(|&i| g.symbols[i].contains(&symbol))
        .collect();
    let positional = vars
        .iter()
        .any(|&v| g.follows_agent.get(v).copied().unwrap_or(false));
    let base = holders
        .first()
        .map_or_else(|| pool.states[0].clone(), |&i| pool.states[i].clone());
    let (fill, stroke) = colours;
    let mut overlay = String::new();
    if positional {
        let mut cells: Vec<(i32, i32)> = holders
            .iter()
            .map(|&i| sim.agent_cell(&pool.states[i]))
            .collect();
        cells.sort_unstable();
        cells.dedup();
        overlay.push_str("<g class=\"symbol-region\">\n");
        for (col, row) in cells {
            let (x, y) = cell_origin(col, row);
            let _ = writeln!(
                overlay,
                r#"<rect x="{x}" y="{y}" width="{CELL}" height="{CELL}" fill="{fill}" fill-opacity="0.45" stroke="{fill}" stroke-width="1"/>"#
            );
        }
        overlay.push_str("</g>\n");
    }
    let mut objects: Vec<usize> = vars.iter().flat_map(|&v| sim.observed_objects(v)).collect();
    objects.sort_unstable();
    objects.dedup();
    for o in objects {
        if sim.object_location(&base, o) != loc::MAP {
            continue;
        }
        let (col, row) = sim.object_cell(&base, o);
        let (x, y) = cell_origin(col, row);
        let _ = writeln!(
            overlay,
            r#"<rect class="symbol-object" x="{}" y="{}" width="{}" height="{}" fill="none" stroke="{stroke}" stroke-width="3"/>"#,
            x + 1.5,
            y + 1.5,
            CELL - 3.0,
            CELL - 3.0
        );
    }
    overlay
}
