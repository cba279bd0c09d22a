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
        Shape::Circle => (0.25, 0.5),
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
    let pool = render::pool(
        &sim,
        &c.options,
        0,
        render::POOL_EPISODES,
        render::POOL_OPTIONS,
    );
    let g = render::ground(&sim, &c, pool);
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
