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
    object_drawing(sim, s, o).0
}

/// [`object_draw`] and the share of a half turn of its hand, if it has one (clamped to 0..=1).
pub fn object_drawing(sim: &Simulator, s: &State, o: usize) -> (Draw, Option<f64>) {
    let w = sim.world();
    let ob = &w.objects[o];
    for d in &ob.draws {
        if d.when.is_none_or(|e| sim.eval_pure(s, e) != 0.0) {
            let hand = d
                .hand
                .map(|e| sim.eval_pure(s, e))
                .filter(|h| h.is_finite())
                .map(|h| h.clamp(0.0, 1.0));
            return (d.draw.clone(), hand);
        }
    }
    let d = Draw {
        shape: Shape::Circle,
        colour: [0x95, 0xa5, 0xa6],
        glyph: w.kinds[ob.kind]
            .chars()
            .next()
            .map(|c| c.to_uppercase().to_string()),
    };
    (d, None)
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
    let (width, height, body) = map_body(sim, s, layers);
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\">\n{body}</svg>\n"
    )
}

/// The map's size in the picture (width, height) and its SVG elements (for a picture that
/// holds several maps, as [`rollout_svg`]'s).
fn map_body(sim: &Simulator, s: &State, layers: &Layers) -> (f64, f64, String) {
    let p = map_parts(sim, s, layers);
    (
        p.width,
        p.height,
        format!("{}{}{}", p.head, p.tiles, p.rest),
    )
}

/// A map's SVG in three parts: what comes before the tiles (background, title, labels),
/// the tiles (the same in every state of a world), what comes after (start region, objects,
/// agent, overlay).
struct MapParts {
    width: f64,
    height: f64,
    head: String,
    tiles: String,
    rest: String,
}

fn map_parts(sim: &Simulator, s: &State, layers: &Layers) -> MapParts {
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
    let head = std::mem::take(&mut out);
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
    let tiles = std::mem::take(&mut out);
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
        let (d, hand) = object_drawing(sim, s, o);
        let _ = writeln!(out, r#"<g class="object" data-object="{}">"#, esc(&ob.name));
        let _ = writeln!(
            out,
            "<title>{} ({})</title>",
            esc(&ob.name),
            esc(&w.kinds[ob.kind])
        );
        shape(&mut out, &d, x, y, "object-shape");
        if let Some(h) = hand {
            // From the centre, at h of a half turn from pointing left, over the top.
            let a = std::f64::consts::PI * (1.0 - h);
            let (cx, cy) = (x + CELL / 2.0, y + CELL / 2.0);
            let len = 0.46 * CELL;
            let _ = writeln!(
                out,
                r#"<line class="hand" x1="{cx:.1}" y1="{cy:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="3.5" stroke-linecap="round"/><circle cx="{cx:.1}" cy="{cy:.1}" r="2.5" fill="{}"/>"#,
                cx + len * a.cos(),
                cy - len * a.sin(),
                ink(d.colour),
                ink(d.colour)
            );
        }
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
    MapParts {
        width,
        height,
        head,
        tiles,
        rest: out,
    }
}

/// One option of a rollout as drawn: its name, where the agent stood when it began and
/// where the option left it (world pixels), and whether its outcome surprised the model.
#[derive(Debug, Clone)]
pub struct PlanStep {
    /// The option's name (the task action's).
    pub name: String,
    /// The agent's position (x, y) when the option began.
    pub at: (i32, i32),
    /// The agent's position when it ended.
    pub to: (i32, i32),
    /// The outcome was not one the model predicted.
    pub surprise: bool,
}

/// The agent's centre in the picture at world position `at` (its top edge's centre).
fn agent_centre(sim: &Simulator, at: (i32, i32)) -> (f64, f64) {
    let w = sim.world();
    to_picture(sim, f64::from(at.0), f64::from(at.1 + w.agent_h / 2))
}

/// A rollout drawn over the map: a line through where each option began and where the last
/// one ended, a numbered circle where each began (orange when its outcome surprised the
/// model), the option's name as the circle's tooltip.
pub fn rollout_path(sim: &Simulator, steps: &[PlanStep]) -> String {
    let mut out = String::new();
    let mut points: Vec<(f64, f64)> = steps.iter().map(|s| agent_centre(sim, s.at)).collect();
    if let Some(last) = steps.last() {
        points.push(agent_centre(sim, last.to));
    }
    if points.len() > 1 {
        let pts: Vec<String> = points
            .iter()
            .map(|(x, y)| format!("{x:.1},{y:.1}"))
            .collect();
        let _ = writeln!(
            out,
            r##"<polyline class="path" points="{}" fill="none" stroke="#8e44ad" stroke-width="2.5" stroke-linejoin="round" stroke-opacity="0.8"/>"##,
            pts.join(" ")
        );
    }
    for (i, ((x, y), s)) in points.iter().zip(steps).enumerate() {
        let colour = if s.surprise { SURPRISE } else { "#8e44ad" };
        let _ = writeln!(
            out,
            r##"<g class="plan-step"><circle cx="{x:.1}" cy="{y:.1}" r="7" fill="{colour}" stroke="#ffffff" stroke-width="1.5"/><text x="{x:.1}" y="{:.1}" font-family="DejaVu Sans, sans-serif" font-size="8" text-anchor="middle" fill="#ffffff">{}</text><title>{}. {}{}</title></g>"##,
            y + 2.8,
            i + 1,
            i + 1,
            esc(&s.name),
            if s.surprise {
                " (a surprise to the model)"
            } else {
                ""
            }
        );
    }
    out
}

/// The colour of a surprise: an option whose outcome the model did not predict.
pub const SURPRISE: &str = "#e67e22";

/// How [`rollout_svg`] lays its frames out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frames {
    /// Side by side, [`STRIP_COLUMNS`] a row, each captioned.
    Strip,
    /// One after the other in one place, [`FRAME_SECONDS`] each, looping (SVG animation,
    /// which browsers play; a still rasteriser shows the first frame).
    Animation,
}

/// Frames a row of a strip.
pub const STRIP_COLUMNS: usize = 4;
/// Seconds a frame of an animation shows.
pub const FRAME_SECONDS: f64 = 0.8;

/// A rollout as frames: the world at its start (`start`), then after each option
/// (`states[i]` after `steps[i]`), each with the path so far, captioned with the option's
/// number and name; a frame whose option surprised the model has an orange border.
pub fn rollout_svg(
    sim: &Simulator,
    start: &State,
    steps: &[PlanStep],
    states: &[State],
    title: &str,
    frames: Frames,
) -> String {
    const CAPTION: f64 = 20.0;
    const GAP: f64 = 10.0;
    let n = states.len().min(steps.len()) + 1;
    let frame = |i: usize| -> (f64, f64, String, String) {
        let s = if i == 0 { start } else { &states[i - 1] };
        let p = map_parts(
            sim,
            s,
            &Layers {
                title: None,
                starts: Vec::new(),
                overlay: rollout_path(sim, &steps[..i]),
            },
        );
        let (w, h) = (p.width, p.height);
        let caption = if i == 0 {
            "start".to_string()
        } else {
            let st = &steps[i - 1];
            format!(
                "{i}. {}{}",
                st.name,
                if st.surprise { " (surprise)" } else { "" }
            )
        };
        let surprise = i > 0 && steps[i - 1].surprise;
        let mut g = String::new();
        let _ = writeln!(
            g,
            r##"<text x="{LEFT}" y="14" font-family="DejaVu Sans, sans-serif" font-size="12" fill="{}">{}</text>"##,
            if surprise { SURPRISE } else { "#1b1b1b" },
            esc(&caption)
        );
        let _ = writeln!(g, r#"<g transform="translate(0,{CAPTION})">"#);
        g.push_str(&p.head);
        g.push_str("<use href=\"#rollout-tiles\"/>\n");
        g.push_str(&p.rest);
        if surprise {
            let _ = writeln!(
                g,
                r#"<rect class="surprise" x="1.5" y="1.5" width="{}" height="{}" fill="none" stroke="{SURPRISE}" stroke-width="3"/>"#,
                w - 3.0,
                h - 3.0
            );
        }
        g.push_str("</g>\n");
        (w, h + CAPTION, g, p.tiles)
    };
    let first = frame(0);
    let (fw, fh) = (first.0, first.1);
    // The tiles do not change: drawn once, used by every frame.
    let tiles = &first.3;
    let head = 24.0;
    let mut out = String::new();
    let (width, height) = match frames {
        Frames::Strip => {
            let cols = n.min(STRIP_COLUMNS);
            let rows = n.div_ceil(STRIP_COLUMNS);
            (cols as f64 * (fw + GAP), head + rows as f64 * (fh + GAP))
        }
        Frames::Animation => (fw, head + fh),
    };
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}">"#
    );
    let _ = write!(
        out,
        "<defs>\n{}</defs>\n",
        tiles.replacen(
            "<g class=\"tiles\">",
            "<g id=\"rollout-tiles\" class=\"tiles\">",
            1
        )
    );
    let _ = writeln!(
        out,
        r##"<rect x="0" y="0" width="{width}" height="{height}" fill="#ffffff"/>"##
    );
    let _ = writeln!(
        out,
        r##"<text x="{LEFT}" y="16" font-family="DejaVu Sans, sans-serif" font-size="13" fill="#1b1b1b">{}</text>"##,
        esc(title)
    );
    let total = n as f64 * FRAME_SECONDS;
    for i in 0..n {
        let body = if i == 0 { first.2.clone() } else { frame(i).2 };
        match frames {
            Frames::Strip => {
                let (c, r) = (i % STRIP_COLUMNS, i / STRIP_COLUMNS);
                let _ = writeln!(
                    out,
                    r#"<g class="frame" data-frame="{i}" transform="translate({},{})">"#,
                    c as f64 * (fw + GAP),
                    head + r as f64 * (fh + GAP)
                );
            }
            Frames::Animation => {
                // Shown from i/n to (i+1)/n of the loop: the first frame is the one a still
                // picture shows.
                let shown = if i == 0 { "visible" } else { "hidden" };
                let (values, times) = match (i, i + 1 == n) {
                    (0, true) => ("visible".to_string(), "0".to_string()),
                    (0, false) => (
                        "visible;hidden".to_string(),
                        format!("0;{:.6}", 1.0 / n as f64),
                    ),
                    (_, true) => (
                        "hidden;visible".to_string(),
                        format!("0;{:.6}", i as f64 / n as f64),
                    ),
                    _ => (
                        "hidden;visible;hidden".to_string(),
                        format!(
                            "0;{:.6};{:.6}",
                            i as f64 / n as f64,
                            (i + 1) as f64 / n as f64
                        ),
                    ),
                };
                let _ = writeln!(
                    out,
                    r#"<g class="frame" data-frame="{i}" visibility="{shown}" transform="translate(0,{head})"><animate attributeName="visibility" values="{values}" keyTimes="{times}" calcMode="discrete" dur="{total:.1}s" repeatCount="indefinite"/>"#
                );
            }
        }
        out.push_str(&body);
        out.push_str("</g>\n");
    }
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
    pixmap(svg)?.encode_png().map_err(|e| format!("PNG: {e}"))
}

/// An SVG document drawn by resvg.
fn pixmap(svg: &str) -> Result<resvg::tiny_skia::Pixmap, String> {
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
    Ok(pixmap)
}

/// An SVG document drawn into pixels: (height, width, RGBA bytes row by row), for arrays
/// (the Python package's `render()`).
pub fn rgba(svg: &str) -> Result<(u32, u32, Vec<u8>), String> {
    let p = pixmap(svg)?;
    let (w, h) = (p.width(), p.height());
    // The map is opaque (a white background), so premultiplied is plain RGBA.
    Ok((h, w, p.take()))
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

/// The symbols of a compile grounded in the pool of states its options reach from resets
/// ([`pool`] of [`POOL_EPISODES`] × [`POOL_OPTIONS`], seeds from `seed`): what `tsc render
/// --symbols` and `tsc report` draw.
pub fn grounded(
    sim: &Simulator,
    c: &crate::abstraction::pipeline::Compiled,
    seed: u64,
) -> Grounded {
    let pool = pool(sim, &c.options, seed, POOL_EPISODES, POOL_OPTIONS);
    ground(sim, c, pool)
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
