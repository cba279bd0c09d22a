//! `tsc render`: the SVG of small worlds (snapshots), and the PNG decoded: every cell and
//! object in its declared colour at its place; `--state` and a kind declared in the world.

use tsc::render::{self, cell_origin, Layers, CELL};
use tsc::sim::env::Env;
use tsc::sim::{Simulator, State};
use tsc::world::ir::Shape;

mod cli;
use cli::tsc;

fn world(path: &str) -> Simulator {
    let (w, _) = tsc::world::load_path(std::path::Path::new(path)).unwrap();
    Simulator::new(w)
}

fn picture(sim: &Simulator, s: &State, title: &str) -> String {
    let layers = Layers {
        title: Some(title.into()),
        starts: render::starts(sim, 0, 20),
        overlay: String::new(),
    };
    render::map_svg(sim, s, &layers)
}

#[test]
fn svg_of_small_worlds() {
    for (name, path) in [
        ("tiny", "tests/fixtures/worlds/tiny.tw"),
        ("drawn", "tests/fixtures/render/drawn.tw"),
    ] {
        let sim = world(path);
        let s = sim.reset(&mut tsc::rng::seeded(0));
        let svg = picture(&sim, &s, path);
        insta::assert_snapshot!(name, svg);
    }
}

/// A point inside a shape drawn in a cell, away from its glyph (fractions of the cell).
fn inside(shape: Shape) -> (f64, f64) {
    match shape {
        Shape::Fill => (0.1, 0.1),
        Shape::Square => (0.25, 0.25),
        // below the centre (a hand turns over the top), left of the glyph
        Shape::Circle => (0.28, 0.62),
        Shape::Diamond => (0.5, 0.22),
        Shape::Bar => (0.5, 0.06),
        Shape::Ladder => (0.25, 0.1),
    }
}

struct Png(resvg::tiny_skia::Pixmap);

impl Png {
    fn of(svg: &str) -> Png {
        let bytes = render::png(svg).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        Png(resvg::tiny_skia::Pixmap::decode_png(&bytes).unwrap())
    }

    fn at(&self, x: f64, y: f64) -> [u8; 3] {
        let p = self.0.pixel(x as u32, y as u32).unwrap();
        [p.red(), p.green(), p.blue()]
    }
}

fn near(a: [u8; 3], b: [u8; 3]) -> bool {
    a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= 2)
}

/// Every tile and every object of `examples/treasure.tw` at seed 0 is its declared colour at
/// its cell; the agent is drawn where it stands.
#[test]
fn png_cells_and_objects_are_their_declared_colours() {
    let sim = world("examples/treasure.tw");
    let s = sim.reset(&mut tsc::rng::seeded(0));
    let png = Png::of(&picture(&sim, &s, "treasure"));
    let w = sim.world();
    let object_cells: Vec<(i32, i32)> = (0..w.objects.len())
        .map(|o| sim.object_cell(&s, o))
        .collect();
    let agent = sim.agent_cell(&s);
    let mut checked = 0;
    for r in 0..w.rows {
        for c in 0..w.cols {
            if object_cells.contains(&(c, r)) || (c, r) == agent {
                continue;
            }
            let t = w.tile_at_cell(c, r).unwrap();
            let d = t.draw.clone().expect("the stdlib draws its tiles");
            let (x, y) = cell_origin(c, r);
            let (fx, fy) = inside(d.shape);
            let got = png.at(x + fx * CELL, y + fy * CELL);
            assert!(
                near(got, d.colour),
                "cell ({c}, {r}) `{}`: {got:?}, want {:?}",
                t.name,
                d.colour
            );
            checked += 1;
        }
    }
    assert!(checked > 150, "{checked}");
    for (o, &(c, r)) in object_cells.iter().enumerate() {
        let d = render::object_draw(&sim, &s, o);
        let (x, y) = cell_origin(c, r);
        let (fx, fy) = inside(d.shape);
        let got = png.at(x + fx * CELL, y + fy * CELL);
        assert!(
            near(got, d.colour),
            "{}: {got:?}, want {:?}",
            w.objects[o].name,
            d.colour
        );
    }
    // the closed door and the open one, the lever up and the one down: different colours
    let colour = |name: &str| {
        let o = w.object_index(name).unwrap();
        render::object_draw(&sim, &s, o).colour
    };
    assert_ne!(colour("door0"), colour("door1"));
    assert_ne!(colour("handle0"), colour("handle1"));
    // the agent
    let (ax, ay) = render::to_picture(&sim, f64::from(s.x), f64::from(s.y + w.agent_h / 2));
    assert!(near(png.at(ax, ay), [0x27, 0xae, 0x60]));
}

#[test]
fn state_and_kinds_declared_in_the_world() {
    let sim = world("tests/fixtures/render/drawn.tw");
    let s = sim.reset(&mut tsc::rng::seeded(0));
    let crate_at = |png: &Png| {
        let (x, y) = cell_origin(1, 1);
        png.at(x + 0.25 * CELL, y + 0.25 * CELL)
    };
    let png = Png::of(&picture(&sim, &s, "drawn"));
    assert!(near(crate_at(&png), [0x12, 0x34, 0x56]));
    // the world's own tile
    let (x, y) = cell_origin(2, 1);
    assert!(near(png.at(x + 3.0, y + 3.0), [0x5a, 0x8f, 0x29]));
    // a kind without `draw`: the default grey circle
    let (x, y) = cell_origin(4, 1);
    assert!(near(
        png.at(x + 0.25 * CELL, y + 0.5 * CELL),
        [0x95, 0xa5, 0xa6]
    ));
    // the crate open, through the command's --state
    let dir = std::env::temp_dir().join(format!("tsc-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("open.png");
    let (code, _, err) = tsc(&[
        "render",
        "tests/fixtures/render/drawn.tw",
        "--state",
        "c.open=1",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let png = Png(resvg::tiny_skia::Pixmap::decode_png(&std::fs::read(&out).unwrap()).unwrap());
    assert!(near(crate_at(&png), [0xab, 0xcd, 0xef]));
}

#[test]
fn render_usage_errors() {
    let (code, _, err) = tsc(&["render", "examples/treasure.tw", "-o", "x.jpg"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(".svg") && err.contains(".png"), "{err}");
    let (code, _, err) = tsc(&["render", "examples/treasure.tw", "--state", "door0.clsed=1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("did you mean `door0.closed`"), "{err}");
    let (code, out, _) = tsc(&["render", "examples/treasure.tw"]);
    assert_eq!(code, 0);
    assert!(out.starts_with("<svg") && out.trim_end().ends_with("</svg>"));
    // the same seed, the same picture
    assert_eq!(out, tsc(&["render", "examples/treasure.tw"]).1);
}

/// A lever's hand points at its angle: 0 left, 0.5 up, 1 right (stdlib `draw … hand angle`).
#[test]
fn a_lever_hand_points_at_its_angle() {
    let sim = world("examples/treasure.tw");
    let s0 = sim.reset(&mut tsc::rng::seeded(0));
    let slot = sim.slot_index("handle0.angle").unwrap();
    for (angle, want) in [(0.0, (-1.0, 0.0)), (0.5, (0.0, 1.0)), (1.0, (1.0, 0.0))] {
        let mut s = s0.clone();
        s.slots[slot] = angle;
        let svg = picture(&sim, &s, "hand");
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let g = doc
            .descendants()
            .find(|n| n.attribute("data-object") == Some("handle0"))
            .unwrap();
        let line = g
            .descendants()
            .find(|n| n.attribute("class") == Some("hand"))
            .expect("the lever has a hand");
        let f = |a: &str| line.attribute(a).unwrap().parse::<f64>().unwrap();
        let (dx, dy) = (f("x2") - f("x1"), f("y1") - f("y2"));
        let len = (dx * dx + dy * dy).sqrt();
        assert!(
            (dx / len - want.0).abs() < 0.02 && (dy / len - want.1).abs() < 0.02,
            "angle {angle}: hand ({dx}, {dy})"
        );
    }
    // a kind without `hand` has none
    let svg = picture(&sim, &s0, "hand");
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let key = doc
        .descendants()
        .find(|n| n.attribute("data-object") == Some("key"))
        .unwrap();
    assert!(!key
        .descendants()
        .any(|n| n.attribute("class") == Some("hand")));
}

/// The translation of a `transform="translate(x,y)"` attribute.
fn translation(n: roxmltree::Node) -> (f64, f64) {
    let t = n.attribute("transform").unwrap_or("translate(0,0)");
    let inner = t.trim_start_matches("translate(").trim_end_matches(')');
    let (x, y) = inner.split_once(',').unwrap();
    (x.parse().unwrap(), y.parse().unwrap())
}

/// A rollout of a trace drawn: as many frames as the rollout's options and one, each with
/// the agent where the trace's `world_after` has it (the first where `world_before` of the
/// first option has it), the surprises framed; the strip as PNG has the agent's colour at
/// those places; the animation loops over the frames.
#[test]
fn a_rollout_of_a_trace_is_drawn_frame_by_frame() {
    let dir = std::env::temp_dir().join(format!("tsc-render-trace-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let trace = dir.join("t.jsonl");
    let t = trace.to_str().unwrap();
    let (code, _, err) = tsc(&[
        "plan",
        "examples/lever.tw",
        "--rollouts",
        "2",
        "--trace",
        t,
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&trace).unwrap();
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .filter(|v: &serde_json::Value| v["rollout"] == 1 && v.get("action").is_some())
        .collect();
    assert!(!lines.is_empty());
    let sim = world("examples/lever.tw");
    let w = sim.world();
    let agent_at = |v: &serde_json::Value| -> (f64, f64) {
        let (x, y) = (
            v["agent.x"].as_f64().unwrap(),
            v["agent.y"].as_f64().unwrap(),
        );
        render::to_picture(&sim, x - f64::from(w.agent_w) / 2.0, y)
    };
    let mut want: Vec<(f64, f64)> = vec![agent_at(&lines[0]["world_before"])];
    want.extend(lines.iter().map(|v| agent_at(&v["world_after"])));
    let surprises: Vec<bool> = std::iter::once(false)
        .chain(lines.iter().map(|v| v["surprise"].as_bool().unwrap()))
        .collect();
    for (strip, out) in [(false, "a.svg"), (true, "s.svg")] {
        let o = dir.join(out);
        let mut args = vec![
            "render",
            "examples/lever.tw",
            "--trace",
            t,
            "--rollout",
            "1",
            "-o",
            o.to_str().unwrap(),
        ];
        if strip {
            args.push("--strip");
        }
        let (code, _, err) = tsc(&args);
        assert_eq!(code, 0, "{err}");
        let svg = std::fs::read_to_string(&o).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let frames: Vec<_> = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("frame"))
            .collect();
        assert_eq!(frames.len(), want.len(), "{out}");
        for (i, f) in frames.iter().enumerate() {
            let agent = f
                .descendants()
                .find(|n| n.attribute("class") == Some("agent"))
                .unwrap();
            let got: (f64, f64) = (
                agent.attribute("x").unwrap().parse().unwrap(),
                agent.attribute("y").unwrap().parse().unwrap(),
            );
            assert!(
                (got.0 - want[i].0).abs() < 0.06 && (got.1 - want[i].1).abs() < 0.06,
                "{out} frame {i}: agent at {got:?}, want {:?}",
                want[i]
            );
            let framed = f
                .descendants()
                .any(|n| n.attribute("class") == Some("surprise"));
            assert_eq!(framed, surprises[i], "{out} frame {i}");
            // the path so far: one numbered circle per option before the frame's state
            let steps = f
                .descendants()
                .filter(|n| n.attribute("class") == Some("plan-step"))
                .count();
            assert_eq!(steps, i, "{out} frame {i}");
            let animated = f.children().any(|n| n.has_tag_name("animate"));
            assert_eq!(animated, !strip && want.len() > 1, "{out} frame {i}");
        }
        if strip {
            // the PNG of the strip: the agent's colour at each frame's agent
            let png = Png::of(&svg);
            for (i, f) in frames.iter().enumerate() {
                let (fx, fy) = translation(*f);
                let inner = f
                    .children()
                    .find(|n| n.has_tag_name("g"))
                    .map(translation)
                    .unwrap();
                // Four points near the agent's corners: the path ends at its centre and a
                // numbered circle may sit there, but a line through the centre crosses at
                // most two of them and the circle none.
                let k = CELL / f64::from(w.cell);
                let (aw, ah) = (f64::from(w.agent_w) * k, f64::from(w.agent_h) * k);
                let green = [(0.2, 0.15), (0.8, 0.15), (0.2, 0.85), (0.8, 0.85)]
                    .iter()
                    .filter(|(a, b)| {
                        let x = fx + inner.0 + want[i].0 + a * aw;
                        let y = fy + inner.1 + want[i].1 + b * ah;
                        near(png.at(x, y), [0x27, 0xae, 0x60])
                    })
                    .count();
                assert!(
                    green >= 3,
                    "frame {i}: {green} of 4 points in the agent's colour"
                );
            }
        }
    }
    // bad traces: not JSON at line 2, another world's, a rollout it does not hold
    let bad = dir.join("bad.jsonl");
    let first = text.lines().next().unwrap();
    std::fs::write(&bad, format!("{first}\n{{\"rollout\": 0, \"action\": \n")).unwrap();
    let (code, _, err) = tsc(&[
        "render",
        "examples/lever.tw",
        "--trace",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("E0830") && err.contains("bad.jsonl:2:"),
        "{err}"
    );
    let (code, _, err) = tsc(&["render", "examples/treasure.tw", "--trace", t]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("is not a variable of the world"), "{err}");
    let (code, _, err) = tsc(&[
        "render",
        "examples/lever.tw",
        "--trace",
        t,
        "--rollout",
        "9",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("no option of rollout 9") && err.contains("its rollouts are 0, 1"),
        "{err}"
    );
    let (code, _, err) = tsc(&["render", "examples/lever.tw", "--rollout", "1"]);
    assert_eq!(code, 2, "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The learned symbols of the Treasure Game drawn where they hold: the lever-up symbol in a
/// state with the lever up, the gold-held symbol in one without the gold on the map, a row
/// symbol as the cells the agent stands in; every picture parses as SVG.
#[test]
fn symbols_are_drawn_where_they_hold() {
    let sim = world("examples/treasure.tw");
    let names = tsc::abstraction::naming::WorldNames::new(sim.world());
    let config = tsc::abstraction::pipeline::CompileConfig::default();
    let c = tsc::abstraction::pipeline::compile(
        &sim,
        "treasure.tw",
        &names,
        &config,
        0,
        None,
        &|_, _, _| {},
    )
    .unwrap();
    let g = render::grounded(&sim, &c, 0);
    let opt = resvg::usvg::Options::default();
    let by_name = |n: &str| {
        c.names
            .symbols
            .iter()
            .position(|x| x == n)
            .unwrap_or_else(|| panic!("{n}: {:?}", c.names.symbols))
    };
    for s in 0..c.model.symbols.symbols.len() {
        let svg = render::symbol_svg(&sim, &c, &g, s);
        resvg::usvg::Tree::from_str(&svg, &opt)
            .unwrap_or_else(|e| panic!("{}: {e}", c.names.symbols[s]));
    }
    // the state a symbol is drawn in is one where it holds
    let first_holder = |s: usize| {
        (0..g.pool.states.len())
            .find(|&i| g.symbols[i].contains(&s))
            .unwrap()
    };
    let up = first_holder(by_name("handle0_angle_high"));
    assert_eq!(
        sim.state_var(&g.pool.states[up], "handle0", "up"),
        Some(1.0)
    );
    let held = by_name("gold_held");
    let svg = render::symbol_svg(&sim, &c, &g, held);
    assert!(
        !svg.contains("data-object=\"gold\""),
        "the held gold is not on the map"
    );
    let on_map = render::symbol_svg(&sim, &c, &g, by_name("gold_on_map"));
    assert!(on_map.contains("data-object=\"gold\""));
    // a row symbol: its region is every cell the agent stands in where it holds, all in row 4
    let row4 = by_name("agent_row4");
    let svg = render::symbol_svg(&sim, &c, &g, row4);
    let region = svg.matches("fill=\"#e74c3c\"").count();
    let mut cells: Vec<(i32, i32)> = (0..g.pool.states.len())
        .filter(|&i| g.symbols[i].contains(&row4))
        .map(|i| sim.agent_cell(&g.pool.states[i]))
        .collect();
    cells.sort_unstable();
    cells.dedup();
    assert!(!cells.is_empty());
    assert_eq!(region, cells.len());
    assert!(cells.iter().all(|&(_, r)| r == 4), "{cells:?}");
    assert!(!svg.contains("class=\"agent\""));
}
