//! Benchmarks of `tsc lsp` (`cargo bench --bench lsp`): the time from an edit to its
//! published diagnostics, through the server in memory with no rest before checking
//! (`debounceMs: 0`; an editor's default rest is 120 ms on top), for `examples/treasure.tw`
//! and for the PPDDL domain that `tsc compile` makes of it (about 600 operators); and the time
//! of a hover and a completion on the world.

use lsp_server::{Connection, Message, Notification, Request};
use serde_json::{json, Value};
use std::time::{Duration, Instant};

fn send(c: &Connection, m: Message) {
    c.sender.send(m).unwrap();
}

fn notify(c: &Connection, method: &str, params: Value) {
    send(
        c,
        Message::Notification(Notification::new(method.into(), params)),
    );
}

/// Waits for the diagnostics of `uri` at `version`; gives how many there were.
fn published(c: &Connection, uri: &str, version: i64) -> usize {
    loop {
        match c.receiver.recv_timeout(Duration::from_secs(60)).unwrap() {
            Message::Notification(n)
                if n.method == "textDocument/publishDiagnostics"
                    && n.params["uri"] == uri
                    && n.params["version"] == version =>
            {
                return n.params["diagnostics"].as_array().map_or(0, Vec::len);
            }
            _ => {}
        }
    }
}

fn request(c: &Connection, id: i32, method: &str, params: Value) {
    send(
        c,
        Message::Request(Request::new(id.into(), method.into(), params)),
    );
    loop {
        if let Message::Response(r) = c.receiver.recv_timeout(Duration::from_secs(60)).unwrap() {
            if r.id == id.into() {
                return;
            }
        }
    }
}

/// Median and best of the edit → diagnostics times over `n` edits (alternately breaking and
/// mending the text at `at`).
fn edits(
    c: &Connection,
    uri: &str,
    text: &str,
    at: usize,
    n: usize,
    version: &mut i64,
) -> (f64, f64, usize) {
    let lines = tsc::lsp::text::Lines::new(text);
    let p = lines.position(text, at);
    let mut times = vec![];
    let mut seen = 0;
    for i in 0..n {
        *version += 1;
        let change = if i % 2 == 0 {
            json!({"range": {"start": p, "end": p}, "text": "x"})
        } else {
            let q = lsp_types::Position::new(p.line, p.character + 1);
            json!({"range": {"start": p, "end": q}, "text": ""})
        };
        let t = Instant::now();
        notify(
            c,
            "textDocument/didChange",
            json!({"textDocument": {"uri": uri, "version": *version}, "contentChanges": [change]}),
        );
        seen = seen.max(published(c, uri, *version));
        times.push(t.elapsed().as_secs_f64() * 1000.0);
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], times[0], seen)
}

fn main() {
    let (server, client) = Connection::memory();
    let h = std::thread::spawn(move || tsc::lsp::serve(&server));
    request(
        &client,
        1,
        "initialize",
        json!({"processId": null, "capabilities": {}, "initializationOptions": {"debounceMs": 0}}),
    );
    notify(&client, "initialized", json!({}));
    let root = env!("CARGO_MANIFEST_DIR");
    let world = std::fs::read_to_string(format!("{root}/examples/treasure.tw")).unwrap();
    let uri = "file:///bench/treasure.tw";
    notify(
        &client,
        "textDocument/didOpen",
        json!({"textDocument": {"uri": uri, "languageId": "tw", "version": 1, "text": world}}),
    );
    published(&client, uri, 1);
    let mut version = 1;
    // an edit inside the goal: `gold` becomes `goldx` (an unknown name) and back
    let at = world.find("has(gold)").unwrap() + 8;
    let (median, best, n) = edits(&client, uri, &world, at, 40, &mut version);
    println!("lsp: edit → diagnostics, examples/treasure.tw ({} bytes): median {median:.1} ms, best {best:.1} ms (up to {n} diagnostics)", world.len());

    let lines = tsc::lsp::text::Lines::new(&world);
    let p = lines.position(&world, world.find("place key").unwrap() + 6);
    let t = Instant::now();
    for i in 0..100 {
        request(
            &client,
            100 + i,
            "textDocument/hover",
            json!({"textDocument": {"uri": uri}, "position": p}),
        );
    }
    println!(
        "lsp: hover on an object of examples/treasure.tw: {:.2} ms each",
        t.elapsed().as_secs_f64() * 10.0
    );
    let p = lines.position(&world, world.find("has(gold)").unwrap() + 4);
    let t = Instant::now();
    for i in 0..100 {
        request(
            &client,
            300 + i,
            "textDocument/completion",
            json!({"textDocument": {"uri": uri}, "position": p}),
        );
    }
    println!(
        "lsp: completion in examples/treasure.tw: {:.2} ms each",
        t.elapsed().as_secs_f64() * 10.0
    );

    // the domain the Treasure Game compiles to
    let (w, _map) = tsc::world::load_path(std::path::Path::new(&format!(
        "{root}/examples/treasure.tw"
    )))
    .unwrap();
    let sim = tsc::sim::Simulator::new(w);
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
    let domain = c.emitted.domain.clone();
    let duri = "file:///bench/treasure.ppddl";
    notify(
        &client,
        "textDocument/didOpen",
        json!({"textDocument": {"uri": duri, "languageId": "ppddl", "version": 1, "text": domain}}),
    );
    published(&client, duri, 1);
    let mut version = 1;
    // a predicate of the first operator's precondition misspelt and mended: both texts are
    // read and checked whole
    let first = domain.find("(:action").unwrap();
    let at = first + domain[first..].find("(notfailed)").unwrap() + 2;
    let (median, best, _) = edits(&client, duri, &domain, at, 20, &mut version);
    println!(
        "lsp: edit → diagnostics, the compiled Treasure domain ({} operators, {} bytes): median {median:.1} ms, best {best:.1} ms",
        c.model.operators.len(),
        domain.len()
    );
    request(&client, 999, "shutdown", Value::Null);
    notify(&client, "exit", Value::Null);
    h.join().unwrap().unwrap();
}
