//! `tsc report`: one self-contained HTML page of a compile and its plan — the world, the
//! options with their counts, the symbols drawn where they hold, the operators (searchable,
//! each drawn as precondition → effects), the plan drawn on the map, how often it reached the
//! goal in the world, the timings, and the command that made it. Nothing is fetched: the
//! pictures are inline SVG, and an operator's picture reuses the map and the symbols'
//! regions by reference (`<use href="#…">`) inside the page.

use crate::abstraction::pipeline::Compiled;
use crate::render::{self, esc, Grounded, Layers};
use crate::sim::{Simulator, State};
use std::fmt::Write as _;

pub use crate::render::PlanStep;

/// What the page reports beyond the compiled model.
pub struct Facts<'a> {
    /// The world's path, as given.
    pub world: &'a str,
    /// The command line that made the page.
    pub command: &'a str,
    /// The seed.
    pub seed: u64,
    /// The plan (the most likely run), option names.
    pub plan: &'a [String],
    /// The model's goal probability.
    pub goal_probability: f64,
    /// Rollouts run in the world, and how many reached the goal.
    pub rollouts: (usize, usize),
    /// The first rollout, option by option.
    pub rollout: &'a [PlanStep],
    /// The state the map is drawn in (a reset with the seed).
    pub start: &'a State,
    /// Seconds per stage (compile stages, plan, rollouts).
    pub timings: &'a [(String, f64)],
    /// Discovery: the primitive step at which each option was first found, and the steps run.
    pub discovery: (&'a [u64], u64),
    /// Per refinement round: the model's goal probability and the world's success rate.
    pub rounds: &'a [(f64, f64)],
}

const STYLE: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:0 auto;max-width:1100px;padding:1em 1.5em;color:#1b1b1b;line-height:1.45}
h1{font-size:1.6em;margin-bottom:.2em}h2{border-bottom:1px solid #ddd;padding-bottom:.2em;margin-top:1.6em}
nav a{margin-right:1em}code,pre{background:#f4f4f4;padding:.1em .3em;border-radius:3px}
table{border-collapse:collapse;width:100%;font-size:.92em}th,td{text-align:left;padding:.25em .5em;border-bottom:1px solid #eee;vertical-align:top}
.gallery{display:flex;flex-wrap:wrap;gap:1em}.plots svg{width:520px;max-width:100%;height:auto}.gallery figure{margin:0;width:330px}.gallery svg{width:100%;height:auto;border:1px solid #ddd}
figcaption{font-size:.85em}.op svg{width:300px;height:auto;border:1px solid #ddd}
.pre{color:#2e86c1}.eff{color:#c0392b}details summary{cursor:pointer}
#filter{width:100%;padding:.4em;font-size:1em;margin:.5em 0}.figure{max-width:100%;height:auto}";

const SCRIPT: &str = "document.getElementById('filter').addEventListener('input',function(e){var q=e.target.value.toLowerCase();var rows=document.querySelectorAll('#operator-table tbody tr');var n=0;rows.forEach(function(r){var ok=r.textContent.toLowerCase().indexOf(q)>=0;r.style.display=ok?'':'none';if(ok)n++;});document.getElementById('shown').textContent=n;});";

/// The inside of an SVG document (without its outer element), to reuse by reference.
fn svg_body(svg: &str) -> &str {
    let start = svg.find('>').map_or(0, |i| i + 1);
    let end = svg.rfind("</svg>").unwrap_or(svg.len());
    &svg[start..end]
}

/// The page.
pub fn html(sim: &Simulator, c: &Compiled, g: &Grounded, f: &Facts) -> String {
    let m = &c.model;
    let names = &c.names;
    let mut out = String::new();
    let title = format!("tsc report: {}", f.world);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n",
        esc(&title)
    );
    let _ = writeln!(out, "<h1>{}</h1>", esc(f.world));
    let _ = writeln!(
        out,
        "<p>Made by <code>{}</code> (tsc {}, seed {}). {} options, {} transitions, {} symbols, {} operators.</p>",
        esc(f.command),
        env!("CARGO_PKG_VERSION"),
        f.seed,
        c.options.len(),
        c.experience.transitions.len(),
        m.symbols.symbols.len(),
        m.operators.len()
    );
    out.push_str("<nav><a href=\"#world\">World</a><a href=\"#plan\">Plan</a><a href=\"#options\">Options</a><a href=\"#symbols\">Symbols</a><a href=\"#operators\">Operators</a><a href=\"#plots\">Plots</a><a href=\"#timings\">Timings</a></nav>\n");

    // the world and the rollout drawn on it
    let path = render::rollout_path(sim, f.rollout);
    let map = render::map_svg(
        sim,
        f.start,
        &Layers {
            title: None,
            starts: render::starts(sim, f.seed, 200),
            overlay: path,
        },
    );
    out.push_str("<h2 id=\"world\">World</h2>\n");
    let _ = writeln!(
        out,
        "<p>The map at a reset (seed {}); the dashed box is where 200 resets start the agent; the numbered path is the first rollout of the plan, each circle where an option began (orange: its outcome surprised the model).</p>",
        f.seed
    );
    let _ = writeln!(out, "<div class=\"map\">{map}</div>");

    // the plan
    out.push_str("<h2 id=\"plan\">Plan</h2>\n");
    let (runs, reached) = f.rollouts;
    let _ = writeln!(
        out,
        "<p>Model goal probability <b>{:.4}</b>; in the world, <b>{reached} of {runs}</b> rollouts reached the goal ({:.1} %).</p>",
        f.goal_probability.clamp(0.0, 1.0),
        if runs > 0 { 100.0 * reached as f64 / runs as f64 } else { 0.0 }
    );
    out.push_str("<ol class=\"plan\">\n");
    for p in f.plan {
        let _ = writeln!(out, "<li><code>{}</code></li>", esc(p));
    }
    out.push_str("</ol>\n");

    // the options with their counts
    out.push_str("<h2 id=\"options\">Options</h2>\n<table><thead><tr><th>option</th><th>runs in the experience</th><th>partitions</th></tr></thead><tbody>\n");
    for (o, label) in m.options.iter().enumerate() {
        let runs = c
            .experience
            .transitions
            .iter()
            .filter(|t| t.option == o)
            .count();
        let parts = m
            .partitioning
            .partitions
            .iter()
            .filter(|p| p.option == o)
            .count();
        let _ = writeln!(
            out,
            "<tr><td><code>{}</code></td><td>{runs}</td><td>{parts}</td></tr>",
            esc(label)
        );
    }
    out.push_str("</tbody></table>\n");

    // the symbols
    out.push_str("<h2 id=\"symbols\">Symbols</h2>\n");
    let _ = writeln!(
        out,
        "<p>Each symbol where it holds among {} states that the options reach from resets: a symbol over the agent's position as the cells it stands in, a symbol over objects as the map in a state where it holds, its objects outlined.</p>\n<div class=\"gallery\">",
        g.pool.states.len()
    );
    for s in 0..m.symbols.symbols.len() {
        let name = names.symbols.get(s).cloned().unwrap_or_default();
        let svg = render::symbol_svg(sim, c, g, s);
        let _ = writeln!(
            out,
            "<figure id=\"symbol-{}\">{svg}<figcaption><code>{}</code></figcaption></figure>",
            esc(&name),
            esc(&name)
        );
    }
    out.push_str("</div>\n");

    // the operators: the map and each symbol's region once, in definitions; each operator's
    // picture refers to them
    let base = render::map_svg(
        sim,
        f.start,
        &Layers {
            title: None,
            starts: vec![],
            overlay: String::new(),
        },
    );
    let (vw, vh) = view_box(&base);
    let mut defs = format!("<g id=\"op-map\">{}</g>\n", svg_body(&base));
    for s in 0..m.symbols.symbols.len() {
        let _ = writeln!(
            defs,
            "<g id=\"pre-{s}\">{}</g>\n<g id=\"eff-{s}\">{}</g>",
            render::symbol_overlay(sim, c, g, s, ("#2e86c1", "#2e86c1")),
            render::symbol_overlay(sim, c, g, s, ("#e74c3c", "#c0392b"))
        );
    }
    let _ = writeln!(
        out,
        "<svg width=\"0\" height=\"0\" style=\"position:absolute\" aria-hidden=\"true\"><defs>{defs}</defs></svg>"
    );
    out.push_str("<h2 id=\"operators\">Operators</h2>\n");
    let _ = writeln!(
        out,
        "<p>Precondition (<span class=\"pre\">blue</span>) → effects (<span class=\"eff\">red</span>, per outcome, with its probability). <span id=\"shown\">{}</span> shown.</p>\n<input id=\"filter\" type=\"search\" placeholder=\"Filter operators by name, option or symbol\"/>",
        m.operators.len()
    );
    out.push_str("<table id=\"operator-table\"><thead><tr><th>operator</th><th>precondition</th><th>outcomes</th></tr></thead><tbody>\n");
    let sym_name = |s: usize| names.symbols.get(s).cloned().unwrap_or_default();
    for (i, op) in m.operators.iter().enumerate() {
        let name = names.operators.get(i).cloned().unwrap_or_default();
        let pre: Vec<String> = op
            .precondition
            .iter()
            .map(|&s| {
                format!(
                    "<a href=\"#symbol-{}\">{}</a>",
                    esc(&sym_name(s)),
                    esc(&sym_name(s))
                )
            })
            .collect();
        let mut outcomes = String::new();
        let mut pictures = String::new();
        for o in &op.outcomes {
            let add: Vec<String> = o.add.iter().map(|&s| esc(&sym_name(s))).collect();
            let del: Vec<String> = o.delete.iter().map(|&s| esc(&sym_name(s))).collect();
            let _ = write!(
                outcomes,
                "<div>{:.3}: {}{}{}</div>",
                o.probability,
                if o.failure { "fails" } else { "" },
                if add.is_empty() {
                    String::new()
                } else {
                    format!(" +{}", add.join(" +"))
                },
                if del.is_empty() {
                    String::new()
                } else {
                    format!(" −{}", del.join(" −"))
                }
            );
            let mut uses = String::from("<use href=\"#op-map\"/>");
            for &s in &op.precondition {
                let _ = write!(uses, "<use href=\"#pre-{s}\"/>");
            }
            for &s in &o.add {
                let _ = write!(uses, "<use href=\"#eff-{s}\"/>");
            }
            let _ = write!(
                pictures,
                "<figure><svg viewBox=\"0 0 {vw} {vh}\" width=\"{vw}\" height=\"{vh}\">{uses}</svg><figcaption>p = {:.3}</figcaption></figure>",
                o.probability
            );
        }
        let _ = writeln!(
            out,
            "<tr class=\"op\" id=\"operator-{i}\"><td><code>{}</code><br/><small>{}</small></td><td>{}</td><td>{outcomes}<details><summary>picture</summary><div class=\"gallery\">{pictures}</div></details></td></tr>",
            esc(&name),
            esc(m.options.get(m.partitioning.partitions[op.partition].option).map_or("", String::as_str)),
            pre.join(", ")
        );
    }
    out.push_str("</tbody></table>\n");

    // the plots
    out.push_str("<h2 id=\"plots\">Plots</h2>\n<div class=\"gallery plots\">\n");
    let _ = writeln!(
        out,
        "<figure>{}<figcaption>Curiosity: each option's first discovery (the seed paper's Algorithm 1).</figcaption></figure>",
        crate::plots::curiosity(f.discovery.0, f.discovery.1)
    );
    if f.rounds.is_empty() {
        out.push_str(
            "<figure><p>No refinement round ran (<code>--refine 0</code>).</p></figure>\n",
        );
    } else {
        let _ = writeln!(
            out,
            "<figure>{}<figcaption>Each refinement round: what the model predicts and what the world does.</figcaption></figure>",
            crate::plots::rounds(f.rounds)
        );
    }
    out.push_str("</div>\n");

    // the timings
    out.push_str("<h2 id=\"timings\">Timings</h2>\n");
    // The compile's stages come first in the timings.
    let stages = &f.timings[..c.timings.len().min(f.timings.len())];
    let _ = writeln!(
        out,
        "<figure class=\"plots\">{}<figcaption>The compile's stages (wall seconds; these change from run to run).</figcaption></figure>",
        crate::plots::stages(stages)
    );
    out.push_str("<table><thead><tr><th>stage</th><th>seconds</th></tr></thead><tbody>\n");
    for (stage, s) in f.timings {
        let _ = writeln!(out, "<tr><td>{}</td><td>{s:.3}</td></tr>", esc(stage));
    }
    out.push_str("</tbody></table>\n<p><small>The timings are the one part of this page that changes from run to run; the rest is the same for the same world, seed and tsc.</small></p>\n");
    let _ = writeln!(out, "<script>{SCRIPT}</script>\n</body>\n</html>");
    out
}

/// The width and height an SVG document declares.
fn view_box(svg: &str) -> (String, String) {
    let attr = |a: &str| {
        let key = format!("{a}=\"");
        svg.find(&key)
            .and_then(|i| {
                let rest = &svg[i + key.len()..];
                rest.find('"').map(|j| rest[..j].to_string())
            })
            .unwrap_or_else(|| "100".into())
    };
    (attr("width"), attr("height"))
}
