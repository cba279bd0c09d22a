//! `tsc report`: the page parses (as XML: every element closed), has its sections, refers
//! only to what is inside it, shows every symbol and operator; and a real headless browser
//! opens it without a console error and draws something (skipped, loudly, without one).

use std::collections::HashSet;

mod cli;
mod corpus;
use cli::tsc;

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("tsc-report-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn report(world: &str, dir: &std::path::Path) -> String {
    let out = dir.join("report.html");
    let (code, _, err) = tsc(&[
        "report",
        world,
        "-o",
        out.to_str().unwrap(),
        "--rollouts",
        "10",
        "--refine",
        "0",
    ]);
    assert_eq!(code, 0, "{err}");
    std::fs::read_to_string(out).unwrap()
}

#[test]
fn the_page_is_whole_and_refers_only_to_itself() {
    let dir = scratch("page");
    let page = report("tests/fixtures/worlds/tiny.tw", &dir);
    let doc = roxmltree::Document::parse_with_options(
        &page,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    )
    .unwrap_or_else(|e| panic!("the page does not parse: {e}"));
    let ids: HashSet<&str> = doc
        .descendants()
        .filter_map(|n| n.attribute("id"))
        .collect();
    for section in [
        "world",
        "plan",
        "options",
        "symbols",
        "operators",
        "timings",
    ] {
        assert!(ids.contains(section), "no section `{section}`");
    }
    // every reference is to an element of the page; nothing outside is fetched
    let mut refs = 0;
    for n in doc.descendants() {
        for a in n.attributes() {
            let v = a.value();
            if a.name() == "href" || a.name() == "src" {
                assert!(
                    v.starts_with('#'),
                    "<{} {}=\"{v}\">: outside the page",
                    n.tag_name().name(),
                    a.name()
                );
                assert!(ids.contains(&v[1..]), "`{v}` names nothing in the page");
                refs += 1;
            }
        }
    }
    assert!(refs > 20, "{refs}");
    // one picture per symbol, one row per operator, as many as the compiled domain has
    let dom = dir.join("tiny.ppddl");
    let (code, _, err) = tsc(&[
        "compile",
        "tests/fixtures/worlds/tiny.tw",
        "-o",
        dom.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let domain = std::fs::read_to_string(&dom).unwrap();
    let operators = domain.matches("(:action").count();
    let rows = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("op"))
        .count();
    assert_eq!(rows, operators);
    let symbols = doc
        .descendants()
        .filter(|n| n.attribute("id").is_some_and(|i| i.starts_with("symbol-")))
        .count();
    assert!(symbols >= 5, "{symbols}");
    let plots = doc
        .descendants()
        .find(|n| n.attribute("id") == Some("plots"))
        .and_then(|h| h.next_sibling_element())
        .expect("the plots follow their heading");
    let drawn = plots
        .descendants()
        .filter(|n| n.tag_name().name() == "svg")
        .count();
    // the curiosity curve; `--refine 0` ran no round, and the page says so
    assert_eq!(drawn, 1, "{drawn} plots");
    assert!(page.contains("No refinement round ran"));
    // the world's success is what `tsc plan WORLD` measures with the same seed and rollouts
    let (code, out, err) = tsc(&[
        "plan",
        "tests/fixtures/worlds/tiny.tw",
        "--rollouts",
        "10",
        "--refine",
        "0",
        "--format",
        "json",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let plan: serde_json::Value = serde_json::from_str(&out).unwrap();
    let reached = (plan["world_success_rate"].as_f64().unwrap() * 10.0).round() as u32;
    assert!(
        page.contains(&format!("<b>{reached} of 10</b> rollouts")),
        "the page does not say {reached} of 10"
    );
    // the plan the page shows is the plan's
    for step in plan["plan"].as_array().unwrap() {
        assert!(page.contains(step.as_str().unwrap()), "{step}");
    }
    // the same world and seed: the same page but for its timings
    let again = report("tests/fixtures/worlds/tiny.tw", &dir);
    let cut = |p: &str| p[..p.find("id=\"timings\"").unwrap()].to_string();
    assert_eq!(cut(&page), cut(&again));
}

/// Chromium (Debian's `chromium`, which `.ci/run` installs) opens the page headless: no
/// console error, and the screenshot is not blank.
#[test]
fn a_headless_browser_opens_the_page() {
    let browser = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|b| {
            std::process::Command::new(b)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        });
    let Some(browser) = browser else {
        eprintln!("\n*** SKIPPED: no headless browser (chromium) on this machine: the report was not opened in one ***\n");
        corpus::skipped("no chromium to open the report in");
        return;
    };
    let dir = scratch("browser");
    let _ = report("tests/fixtures/worlds/tiny.tw", &dir);
    let page = dir.join("report.html");
    let shot = dir.join("shot.png");
    let out = std::process::Command::new(browser)
        .args([
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1280,1600",
        ])
        .arg(format!("--user-data-dir={}", dir.join("profile").display()))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{log}");
    let console: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("CONSOLE") && (l.contains("Error") || l.contains("error")))
        .collect();
    assert!(console.is_empty(), "console errors: {console:?}");
    let png = resvg::tiny_skia::Pixmap::decode_png(&std::fs::read(&shot).unwrap()).unwrap();
    let mut colours = HashSet::new();
    for p in png.pixels().iter().step_by(97) {
        colours.insert((p.red(), p.green(), p.blue()));
    }
    assert!(
        colours.len() > 20,
        "a blank page: {} colours",
        colours.len()
    );
}
