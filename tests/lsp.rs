//! `tsc lsp` driven as an editor drives it: the built binary over stdio, a whole session,
//! every message read into the protocol's types (`lsp-types`); and the server in memory under
//! thousands of random edits, answering every request.

use lsp_types as lt;
use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;
use tsc::lsp::text::{path_uri, Lines};

/// A client of the binary: frames messages, reads the server's on a thread.
struct Client {
    child: Child,
    stdin: ChildStdin,
    rx: mpsc::Receiver<Value>,
    next_id: i64,
    /// Notifications read while waiting for a response.
    notes: Vec<Value>,
}

fn read_message(r: &mut impl BufRead) -> Option<Value> {
    let mut len = None;
    loop {
        let mut line = String::new();
        if r.read_line(&mut line).ok()? == 0 {
            return None;
        }
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some(v) = line.strip_prefix("Content-Length: ") {
            len = v.parse::<usize>().ok();
        }
    }
    let mut buf = vec![0; len?];
    r.read_exact(&mut buf).ok()?;
    serde_json::from_slice(&buf).ok()
}

impl Client {
    fn start() -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_tsc"))
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let stdin = child.stdin.take().unwrap();
        let stdout = child.stdout.take().unwrap();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut r = BufReader::new(stdout);
            while let Some(m) = read_message(&mut r) {
                if tx.send(m).is_err() {
                    break;
                }
            }
        });
        Client {
            child,
            stdin,
            rx,
            next_id: 1,
            notes: vec![],
        }
    }

    fn send(&mut self, v: Value) {
        let body = v.to_string();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        self.stdin.flush().unwrap();
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({"jsonrpc": "2.0", "method": method, "params": params}));
    }

    /// Sends a request and reads its response's result as `T` (failing on an error response).
    fn request<T: serde::de::DeserializeOwned>(&mut self, method: &str, params: Value) -> T {
        let r = self.raw_request(method, params);
        assert!(r.get("error").is_none(), "{method}: {r}");
        serde_json::from_value(r["result"].clone())
            .unwrap_or_else(|e| panic!("{method}: not the protocol's type: {e}: {r}"))
    }

    fn raw_request(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        loop {
            let m = self
                .rx
                .recv_timeout(Duration::from_secs(20))
                .unwrap_or_else(|_| panic!("no answer to {method}"));
            if m.get("id") == Some(&json!(id)) {
                return m;
            }
            self.notes.push(m);
        }
    }

    /// The next diagnostics published for `uri` at `version`.
    fn diagnostics(&mut self, uri: &str, version: i32) -> Vec<lt::Diagnostic> {
        let take = |m: &Value| -> Option<Vec<lt::Diagnostic>> {
            if m["method"] != "textDocument/publishDiagnostics" {
                return None;
            }
            let p: lt::PublishDiagnosticsParams =
                serde_json::from_value(m["params"].clone()).expect("publishDiagnostics params");
            (p.uri.as_str() == uri && p.version == Some(version)).then_some(p.diagnostics)
        };
        if let Some(i) = self.notes.iter().position(|m| take(m).is_some()) {
            let m = self.notes.remove(i);
            return take(&m).unwrap();
        }
        loop {
            let m = self
                .rx
                .recv_timeout(Duration::from_secs(20))
                .expect("diagnostics published");
            if let Some(d) = take(&m) {
                return d;
            }
            self.notes.push(m);
        }
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsc-lsp-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d.canonicalize().unwrap()
}

fn pos(text: &str, offset: usize) -> lt::Position {
    Lines::new(text).position(text, offset)
}

fn at(text: &str, needle: &str) -> lt::Position {
    pos(
        text,
        text.find(needle).unwrap_or_else(|| panic!("{needle}")),
    )
}

fn doc_pos(uri: &str, p: lt::Position) -> Value {
    json!({"textDocument": {"uri": uri}, "position": p})
}

/// Applies text edits (as a client does: from the last to the first).
fn apply(text: &str, edits: &[lt::TextEdit]) -> String {
    let lines = Lines::new(text);
    let mut spans: Vec<(usize, usize, &str)> = edits
        .iter()
        .map(|e| {
            (
                lines.offset(text, e.range.start),
                lines.offset(text, e.range.end),
                e.new_text.as_str(),
            )
        })
        .collect();
    spans.sort_by_key(|s| std::cmp::Reverse(s.0));
    let mut out = text.to_string();
    for (a, b, t) in spans {
        out.replace_range(a..b, t);
    }
    out
}

fn text_at(loc: &lt::Location) -> String {
    let path = tsc::lsp::text::uri_path(loc.uri.as_str()).expect("a file URI");
    let text = std::fs::read_to_string(path).unwrap();
    let l = Lines::new(&text);
    text[l.offset(&text, loc.range.start)..l.offset(&text, loc.range.end)].to_string()
}

#[test]
#[allow(
    clippy::mutable_key_type,
    reason = "lsp-types keys a workspace edit by its Uri"
)]
fn a_whole_session_over_stdio() {
    let ws = scratch("session");
    let lever = std::fs::read_to_string("examples/lever.tw").unwrap();
    let broken = lever.replace("place d: door", "place d: dor");
    let world = ws.join("w.tw");
    std::fs::write(&world, &broken).unwrap();
    let uri = path_uri(&world);
    let mut c = Client::start();
    let init: lt::InitializeResult = c.request(
        "initialize",
        json!({"processId": null, "rootUri": path_uri(&ws), "capabilities": {},
               "workspaceFolders": [{"uri": path_uri(&ws), "name": "ws"}]}),
    );
    let caps = init.capabilities;
    assert!(caps.hover_provider.is_some() && caps.rename_provider.is_some());
    assert!(caps.completion_provider.is_some() && caps.document_formatting_provider.is_some());
    c.notify("initialized", json!({}));

    // a broken world: the checker's error at the misspelt kind, with its help
    c.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": uri, "languageId": "tw", "version": 1, "text": broken}}),
    );
    let d = c.diagnostics(&uri, 1);
    assert_eq!(d.len(), 1, "{d:?}");
    assert_eq!(d[0].code, Some(lt::NumberOrString::String("E0101".into())));
    assert_eq!(d[0].severity, Some(lt::DiagnosticSeverity::ERROR));
    let s = broken.find("dor at").unwrap();
    assert_eq!(
        d[0].range,
        lt::Range::new(pos(&broken, s), pos(&broken, s + 3))
    );
    assert!(
        d[0].message.contains("did you mean `door`"),
        "{}",
        d[0].message
    );

    // an edit (incremental) mends it: the diagnostics are gone
    let fix = lt::Range::new(pos(&broken, s), pos(&broken, s + 3));
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 2},
               "contentChanges": [{"range": fix, "text": "door"}]}),
    );
    assert_eq!(c.diagnostics(&uri, 2), vec![]);
    let text = lever.clone();

    // hover on an object: what it is, its declaration, its kind's fields and comment
    let h: Option<lt::Hover> = c.request("textDocument/hover", doc_pos(&uri, at(&text, "h.up")));
    let lt::HoverContents::Markup(m) = h.expect("a hover").contents else {
        panic!("markdown hover")
    };
    assert!(
        m.value.contains("object `h`: kind `lever` at (1, 1)"),
        "{}",
        m.value
    );
    assert!(m.value.contains("state up: bool = true"), "{}", m.value);

    // definition of the kind `lever`: into the stdlib's objects module
    let p = pos(&text, text.find("lever at").unwrap() + 1);
    let def: Option<lt::GotoDefinitionResponse> =
        c.request("textDocument/definition", doc_pos(&uri, p));
    let Some(lt::GotoDefinitionResponse::Scalar(loc)) = def else {
        panic!("one location")
    };
    assert!(
        loc.uri.as_str().ends_with("/objects.tw"),
        "{}",
        loc.uri.as_str()
    );
    assert_eq!(text_at(&loc), "lever");

    // references of `h`: its place, the couple, the state vector
    let refs: Option<Vec<lt::Location>> = c.request(
        "textDocument/references",
        json!({"textDocument": {"uri": uri}, "position": at(&text, "h.up"),
               "context": {"includeDeclaration": true}}),
    );
    assert_eq!(refs.unwrap().len(), 3);

    // rename `h` to `handle`: every place; the result checks clean
    let prep: Option<lt::PrepareRenameResponse> = c.request(
        "textDocument/prepareRename",
        doc_pos(&uri, at(&text, "h.up")),
    );
    assert!(prep.is_some());
    let edit: Option<lt::WorkspaceEdit> = c.request(
        "textDocument/rename",
        json!({"textDocument": {"uri": uri}, "position": at(&text, "h.up"), "newName": "handle"}),
    );
    let changes = edit.unwrap().changes.unwrap();
    let edits = changes.values().next().unwrap();
    assert_eq!(edits.len(), 3);
    let renamed = apply(&text, edits);
    assert!(renamed.contains("place handle: lever") && renamed.contains("couple handle.up"));
    assert!(renamed.contains("lever = handle.angle"), "{renamed}");
    assert!(tsc::world::load_str("renamed.tw", &renamed).is_ok());
    // a keyword is no name
    let bad = c.raw_request(
        "textDocument/rename",
        json!({"textDocument": {"uri": uri}, "position": at(&text, "h.up"), "newName": "goal"}),
    );
    assert!(bad.get("error").is_some(), "{bad}");

    // completion after `h.`: the lever's fields
    let dot = text.find("h.up").unwrap() + 2;
    let comp: Option<lt::CompletionResponse> =
        c.request("textDocument/completion", doc_pos(&uri, pos(&text, dot)));
    let Some(lt::CompletionResponse::Array(items)) = comp else {
        panic!("completion items")
    };
    let labels: Vec<&str> = items.iter().map(|i| i.label.as_str()).collect();
    assert!(
        labels.contains(&"up") && labels.contains(&"angle"),
        "{labels:?}"
    );
    assert!(!labels.contains(&"goal"), "{labels:?}");

    // the outline
    let syms: Option<lt::DocumentSymbolResponse> = c.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": uri}}),
    );
    let Some(lt::DocumentSymbolResponse::Nested(syms)) = syms else {
        panic!("nested symbols")
    };
    let names: Vec<&str> = syms.iter().map(|s| s.name.as_str()).collect();
    assert!(
        names.contains(&"h") && names.contains(&"d") && names.contains(&"x"),
        "{names:?}"
    );

    // formatting a messy version gives `tsc fmt`'s text
    let messy = text.replace("\n    ", "\n  ").replace(" = ", "=");
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 3}, "contentChanges": [{"text": messy}]}),
    );
    let edits: Option<Vec<lt::TextEdit>> = c.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": uri}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    assert_eq!(apply(&messy, &edits.unwrap()), lever);

    // PPDDL: a problem checked against its domain, a file of the workspace not open
    let domain = "(define (domain roads) (:requirements :typing)\n  (:types city)\n  (:predicates (at ?c - city) (road ?a ?b - city))\n  (:action drive :parameters (?a ?b - city)\n    :precondition (and (at ?a) (road ?a ?b))\n    :effect (and (not (at ?a)) (at ?b))))\n";
    std::fs::write(ws.join("domain.pddl"), domain).unwrap();
    let problem = "(define (problem p) (:domain roads)\n  (:objects x y - city)\n  (:init (at x) (road x y))\n  (:goal (att y)))\n";
    let pp = ws.join("p.pddl");
    std::fs::write(&pp, problem).unwrap();
    let puri = path_uri(&pp);
    c.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": puri, "languageId": "pddl", "version": 1, "text": problem}}),
    );
    let d = c.diagnostics(&puri, 1);
    assert_eq!(d.len(), 1, "{d:?}");
    let s = problem.find("att").unwrap();
    assert_eq!(d[0].range.start, pos(problem, s));
    assert!(
        d[0].message.contains("did you mean `at`"),
        "{}",
        d[0].message
    );
    // hover and definition of `road` lead to the domain's file
    let h: Option<lt::Hover> =
        c.request("textDocument/hover", doc_pos(&puri, at(problem, "road x")));
    let lt::HoverContents::Markup(m) = h.unwrap().contents else {
        panic!()
    };
    assert!(
        m.value.contains("predicate `road`") && m.value.contains("(road ?a ?b - city)"),
        "{}",
        m.value
    );
    let def: Option<lt::GotoDefinitionResponse> = c.request(
        "textDocument/definition",
        doc_pos(&puri, at(problem, "road x")),
    );
    let Some(lt::GotoDefinitionResponse::Scalar(loc)) = def else {
        panic!()
    };
    assert!(loc.uri.as_str().ends_with("/domain.pddl"));
    assert_eq!(text_at(&loc), "road");

    // shutdown, exit: the process ends cleanly
    let r = c.raw_request("shutdown", Value::Null);
    assert_eq!(r["result"], Value::Null, "{r}");
    c.notify("exit", Value::Null);
    let status = c.child.wait().unwrap();
    assert!(status.success(), "{status:?}");
}

/// The server in memory: random edits (insertions of tokens and characters, deletions,
/// whole-text replacements) of a world and a PPDDL file, each followed by a request at a
/// random place; every request is answered, never with an internal error.
#[test]
fn thousands_of_random_edits_and_every_request_is_answered() {
    let (server, client) = lsp_server::Connection::memory();
    let handle = std::thread::spawn(move || tsc::lsp::serve(&server));
    let mut next_id = 1i32;
    let send = |m: lsp_server::Message| client.sender.send(m).unwrap();
    let request = |id: &mut i32, method: &str, params: Value| -> lsp_server::Response {
        *id += 1;
        send(lsp_server::Message::Request(lsp_server::Request::new(
            (*id).into(),
            method.into(),
            params,
        )));
        loop {
            match client.receiver.recv_timeout(Duration::from_secs(20)) {
                Ok(lsp_server::Message::Response(r)) if r.id == (*id).into() => return r,
                Ok(_) => {}
                Err(_) => panic!("no answer to {method}"),
            }
        }
    };
    let init = request(
        &mut next_id,
        "initialize",
        json!({"processId": null, "capabilities": {}}),
    );
    assert!(init.response_result.is_ok());
    send(lsp_server::Message::Notification(
        lsp_server::Notification::new("initialized".into(), json!({})),
    ));
    let tokens = [
        "{", "}", "(", ")", "\"", "'", ".", ",", "=", "==", "->", "!", "-", "//", "\n", " ", "if",
        "else", "kind", "place", "lever", "h", "agent.", "τ", "𝄞", ";", ":", "?x", "(:action",
        "(and", "define",
    ];
    let mut rng = tsc::rng::seeded(7);
    let mut below = |n: usize| tsc::rng::below(&mut rng, n as u64) as usize;
    let docs = [
        (
            "file:///fuzz/w.tw",
            "tw",
            std::fs::read_to_string("examples/treasure.tw").unwrap(),
        ),
        (
            "file:///fuzz/d.pddl",
            "pddl",
            std::fs::read_to_string("tests/fixtures/plan/roads.ppddl").unwrap(),
        ),
    ];
    let mut texts: Vec<String> = vec![];
    for (uri, lang, text) in &docs {
        send(lsp_server::Message::Notification(
            lsp_server::Notification::new(
                "textDocument/didOpen".into(),
                json!({"textDocument": {"uri": uri, "languageId": lang, "version": 1, "text": text}}),
            ),
        ));
        texts.push(text.clone());
    }
    let methods = [
        "textDocument/hover",
        "textDocument/definition",
        "textDocument/references",
        "textDocument/completion",
        "textDocument/documentSymbol",
        "textDocument/formatting",
        "textDocument/prepareRename",
        "textDocument/rename",
    ];
    let boundary = |t: &str, mut i: usize| {
        while !t.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    let (mut answered, mut with_results) = (0, 0);
    for step in 0..3000 {
        let k = step % 2;
        let (uri, _, original) = &docs[k];
        let text = &mut texts[k];
        let n = text.len();
        let a = boundary(text, below(n + 1));
        let b = boundary(text, (a + below(12)).min(n));
        let lines = Lines::new(text);
        let range = lt::Range::new(lines.position(text, a), lines.position(text, b));
        let change = match below(10) {
            0 | 1 => json!({"text": original}),
            2..=6 => {
                let t = tokens[below(tokens.len())];
                json!({"range": lt::Range::new(range.start, range.start), "text": t})
            }
            _ => json!({"range": range, "text": ""}),
        };
        // the client's copy
        match change.get("range") {
            None => *text = original.clone(),
            Some(r) => {
                let r: lt::Range = serde_json::from_value(r.clone()).unwrap();
                let x = lines.offset(text, r.start);
                let y = lines.offset(text, r.end);
                text.replace_range(x..y, change["text"].as_str().unwrap());
            }
        }
        send(lsp_server::Message::Notification(
            lsp_server::Notification::new(
                "textDocument/didChange".into(),
                json!({"textDocument": {"uri": uri, "version": step + 2}, "contentChanges": [change]}),
            ),
        ));
        let mut at = boundary(text, below(text.len() + 1));
        // half the requests on a word, where a name may be
        if below(2) == 0 {
            if let Some(i) = text[at..].find(|c: char| c.is_ascii_alphabetic()) {
                at += i;
            }
        }
        let p = Lines::new(text).position(text, at);
        let method = methods[below(methods.len())];
        let mut params = json!({"textDocument": {"uri": uri}, "position": p});
        match method {
            "textDocument/references" => {
                params["context"] = json!({"includeDeclaration": true});
            }
            "textDocument/rename" => params["newName"] = json!("renamed"),
            "textDocument/formatting" => {
                params = json!({"textDocument": {"uri": uri},
                    "options": {"tabSize": 4, "insertSpaces": true}});
            }
            "textDocument/documentSymbol" => params = json!({"textDocument": {"uri": uri}}),
            _ => {}
        }
        let r = request(&mut next_id, method, params);
        if let Err(e) = &r.response_result {
            assert_ne!(
                e.code,
                lsp_server::ErrorCode::InternalError as i32,
                "step {step}: {method} at {p:?}: {}\n{text}",
                e.message
            );
        }
        answered += 1;
        if matches!(&r.response_result, Ok(v) if !v.is_null() && *v != json!([])) {
            with_results += 1;
        } else if std::env::var_os("TSC_LSP_DEBUG").is_some() {
            eprintln!("{method}: {:?}", r.response_result);
        }
    }
    assert_eq!(answered, 3000);
    // the edits leave the files mostly readable: many requests find something
    assert!(
        with_results >= 500,
        "only {with_results} requests had a result"
    );
    let r = request(&mut next_id, "shutdown", Value::Null);
    assert!(r.response_result.is_ok());
    send(lsp_server::Message::Notification(
        lsp_server::Notification::new("exit".into(), Value::Null),
    ));
    handle.join().unwrap().unwrap();
}
