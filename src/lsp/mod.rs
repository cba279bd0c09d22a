//! `tsc lsp`: a language server for `.tw` worlds and PPDDL over stdio (the Language Server
//! Protocol, through `lsp-server` and `lsp-types`).
//!
//! - Diagnostics as `tsc check` gives them (codes, spans, help), computed on a worker thread
//!   after an edit has rested for [`DEBOUNCE`], so the server answers requests meanwhile; a
//!   result for an old version of a document is dropped.
//! - `.tw`: hover, definition (into the stdlib, whose modules are written out to a folder
//!   when the workspace has no copy), references, rename, completion (after `.`, in map rows
//!   the legend's characters), the outline, formatting (`tsc fmt`).
//! - PPDDL: the same diagnostics, a problem checked with its domain when the domain is an
//!   open document or a file in the problem's folder or the workspace; hover, definition,
//!   references, completion, the outline and formatting (refused for a file with `;`
//!   comments, which the printer drops).
//!
//! Documents are synchronised incrementally. A request on a document that does not parse
//! answers from its last version that did (completion), or with nothing.

pub mod ppddl;
pub mod text;
pub mod tw;

use crate::diag::{Level, SourceMap};
use crossbeam_channel::{select, Receiver, Sender};
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
use lsp_types as lt;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use text::Lines;

/// How long an edited document rests before its diagnostics are computed (the client may
/// set another in its initialization options: `{"debounceMs": 50}`).
pub const DEBOUNCE: Duration = Duration::from_millis(120);

/// Runs the server on stdin and stdout until the client says `exit`.
pub fn run_stdio() -> Result<(), String> {
    let (conn, io) = Connection::stdio();
    serve(&conn)?;
    drop(conn);
    io.join().map_err(|e| e.to_string())
}

/// The server's capabilities.
pub fn capabilities() -> lt::ServerCapabilities {
    lt::ServerCapabilities {
        text_document_sync: Some(lt::TextDocumentSyncCapability::Options(
            lt::TextDocumentSyncOptions {
                open_close: Some(true),
                change: Some(lt::TextDocumentSyncKind::INCREMENTAL),
                ..Default::default()
            },
        )),
        hover_provider: Some(lt::HoverProviderCapability::Simple(true)),
        definition_provider: Some(lt::OneOf::Left(true)),
        references_provider: Some(lt::OneOf::Left(true)),
        rename_provider: Some(lt::OneOf::Right(lt::RenameOptions {
            prepare_provider: Some(true),
            work_done_progress_options: Default::default(),
        })),
        completion_provider: Some(lt::CompletionOptions {
            trigger_characters: Some(vec![".".into(), "(".into(), "\"".into()]),
            ..Default::default()
        }),
        document_symbol_provider: Some(lt::OneOf::Left(true)),
        document_formatting_provider: Some(lt::OneOf::Left(true)),
        ..Default::default()
    }
}

/// The language of a document, by its language id or its name.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Lang {
    Tw,
    Ppddl,
}

fn lang_of(uri: &str, language_id: &str, text: &str) -> Lang {
    let id = language_id.to_ascii_lowercase();
    if id == "tw" || uri.ends_with(".tw") {
        Lang::Tw
    } else if id.contains("pddl")
        || uri.ends_with(".pddl")
        || uri.ends_with(".ppddl")
        || crate::cli::sniff(text) == crate::cli::InputKind::Ppddl
    {
        Lang::Ppddl
    } else {
        Lang::Tw
    }
}

struct Doc {
    lang: Lang,
    version: i32,
    text: String,
    lines: Lines,
    /// When its text changed last, and whether its diagnostics are due.
    changed: Option<Instant>,
    /// The index of this version, computed on demand (`None` inside: it does not parse).
    tw: Option<(i32, Option<tw::Index>)>,
    /// The index of the last version that parsed.
    tw_good: Option<tw::Index>,
}

/// A job of the diagnostics worker.
struct Job {
    uri: String,
    version: i32,
    lang: Lang,
    text: String,
    name: String,
    /// For a problem: its domain's text and name, when found.
    domain: Option<(String, String)>,
}

struct Done {
    uri: String,
    version: i32,
    diagnostics: Vec<lt::Diagnostic>,
}

struct Server<'c> {
    conn: &'c Connection,
    docs: HashMap<String, Doc>,
    roots: Vec<PathBuf>,
    jobs: Sender<Job>,
    stdlib_dir: Option<PathBuf>,
    shutdown: bool,
    debounce: Duration,
    /// What the scans of the disk for a problem's domain found, so that a hover or a
    /// completion does not read the folder's PPDDL files again.
    scan: std::cell::RefCell<DomainScan>,
}

/// The disk scans of [`Server::domain_for`]: where each domain was found (checked again on
/// use: the file may have changed), and the problem versions whose scan found nothing (a new
/// version scans again).
#[derive(Default)]
struct DomainScan {
    found: HashMap<String, PathBuf>,
    missing: std::collections::HashSet<(String, i32)>,
}

/// Serves one session on `conn`: initialize, requests and notifications, shutdown, exit.
pub fn serve(conn: &Connection) -> Result<(), String> {
    let caps = serde_json::to_value(capabilities()).map_err(|e| e.to_string())?;
    let init = conn.initialize(caps).map_err(|e| e.to_string())?;
    let params: lt::InitializeParams = serde_json::from_value(init).unwrap_or_default();
    let debounce = params
        .initialization_options
        .as_ref()
        .and_then(|o| o.get("debounceMs"))
        .and_then(serde_json::Value::as_u64)
        .map_or(DEBOUNCE, |ms| Duration::from_millis(ms.min(10_000)));
    let mut roots: Vec<PathBuf> = params
        .workspace_folders
        .unwrap_or_default()
        .iter()
        .filter_map(|f| text::uri_path(f.uri.as_str()))
        .collect();
    #[allow(deprecated)]
    if let Some(r) = params
        .root_uri
        .as_ref()
        .and_then(|u| text::uri_path(u.as_str()))
    {
        if !roots.contains(&r) {
            roots.push(r);
        }
    }
    let (jobs, job_rx) = crossbeam_channel::unbounded::<Job>();
    let (done_tx, done_rx) = crossbeam_channel::unbounded::<Done>();
    let worker = std::thread::spawn(move || worker(job_rx, done_tx));
    let mut s = Server {
        conn,
        docs: HashMap::new(),
        roots,
        jobs,
        stdlib_dir: None,
        shutdown: false,
        debounce,
        scan: Default::default(),
    };
    let result = s.run(&done_rx);
    drop(s);
    let _ = worker.join();
    result
}

impl Server<'_> {
    fn run(&mut self, done: &Receiver<Done>) -> Result<(), String> {
        loop {
            let wait = self.next_due().unwrap_or(Duration::from_secs(3600));
            select! {
                recv(self.conn.receiver) -> msg => {
                    let Ok(msg) = msg else { return Ok(()) };
                    if self.message(msg)? {
                        return Ok(());
                    }
                }
                recv(done) -> d => {
                    if let Ok(d) = d {
                        self.publish(d);
                    }
                }
                default(wait) => {}
            }
            self.start_due();
        }
    }

    /// Time until the next document's diagnostics are due.
    fn next_due(&self) -> Option<Duration> {
        self.docs
            .values()
            .filter_map(|d| d.changed)
            .map(|t| (t + self.debounce).saturating_duration_since(Instant::now()))
            .min()
    }

    /// Sends the documents whose edits have rested to the worker.
    fn start_due(&mut self) {
        let now = Instant::now();
        let due: Vec<String> = self
            .docs
            .iter()
            .filter(|(_, d)| d.changed.is_some_and(|t| now >= t + self.debounce))
            .map(|(u, _)| u.clone())
            .collect();
        for uri in due {
            self.start(&uri);
        }
    }

    fn start(&mut self, uri: &str) {
        let domain = match self.docs.get(uri) {
            Some(d) if d.lang == Lang::Ppddl => self.domain_for(uri, &d.text),
            _ => None,
        };
        let Some(d) = self.docs.get_mut(uri) else {
            return;
        };
        d.changed = None;
        let name = text::uri_path(uri)
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| uri.to_string());
        let _ = self.jobs.send(Job {
            uri: uri.to_string(),
            version: d.version,
            lang: d.lang,
            text: d.text.clone(),
            name,
            domain,
        });
    }

    fn publish(&mut self, d: Done) {
        if self.docs.get(&d.uri).map(|x| x.version) != Some(d.version) {
            return;
        }
        self.notify(
            "textDocument/publishDiagnostics",
            lt::PublishDiagnosticsParams {
                uri: parse_uri(&d.uri),
                diagnostics: d.diagnostics,
                version: Some(d.version),
            },
        );
    }

    fn notify(&self, method: &str, params: impl serde::Serialize) {
        let _ = self
            .conn
            .sender
            .send(Message::Notification(Notification::new(
                method.into(),
                params,
            )));
    }

    /// Handles a message; `true` when the session is over.
    fn message(&mut self, msg: Message) -> Result<bool, String> {
        match msg {
            Message::Request(req) => {
                if req.method == "shutdown" {
                    self.shutdown = true;
                    self.respond(Response::new_ok(req.id, ()));
                    return Ok(false);
                }
                if self.shutdown {
                    self.respond(Response::new_err(
                        req.id,
                        ErrorCode::InvalidRequest as i32,
                        "the server is shutting down".into(),
                    ));
                    return Ok(false);
                }
                let id = req.id.clone();
                let resp = match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    self.request(req)
                })) {
                    Ok(r) => r,
                    Err(_) => Response::new_err(
                        id,
                        ErrorCode::InternalError as i32,
                        "internal error of tsc lsp (a bug: please report the edit sequence)".into(),
                    ),
                };
                self.respond(resp);
            }
            Message::Notification(n) => {
                if n.method == "exit" {
                    return Ok(true);
                }
                let _ =
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.notification(n)));
            }
            Message::Response(_) => {}
        }
        Ok(false)
    }

    fn respond(&self, r: Response) {
        let _ = self.conn.sender.send(Message::Response(r));
    }

    fn notification(&mut self, n: Notification) {
        match n.method.as_str() {
            "textDocument/didOpen" => {
                let Ok(p) = serde_json::from_value::<lt::DidOpenTextDocumentParams>(n.params)
                else {
                    return;
                };
                let uri = p.text_document.uri.as_str().to_string();
                let text = p.text_document.text;
                let lang = lang_of(&uri, &p.text_document.language_id, &text);
                self.docs.insert(
                    uri.clone(),
                    Doc {
                        lang,
                        version: p.text_document.version,
                        lines: Lines::new(&text),
                        text,
                        changed: None,
                        tw: None,
                        tw_good: None,
                    },
                );
                self.start(&uri);
                // a domain opened: the open problems that name it are checked again
                if lang == Lang::Ppddl {
                    self.recheck_problems(&uri);
                }
            }
            "textDocument/didChange" => {
                let Ok(p) = serde_json::from_value::<lt::DidChangeTextDocumentParams>(n.params)
                else {
                    return;
                };
                let uri = p.text_document.uri.as_str().to_string();
                let Some(d) = self.docs.get_mut(&uri) else {
                    return;
                };
                for c in p.content_changes {
                    match c.range {
                        Some(r) => {
                            let a = d.lines.offset(&d.text, r.start);
                            let b = d.lines.offset(&d.text, r.end).max(a);
                            d.text.replace_range(a..b, &c.text);
                        }
                        None => d.text = c.text,
                    }
                    d.lines = Lines::new(&d.text);
                }
                d.version = p.text_document.version;
                d.changed = Some(Instant::now());
                if d.lang == Lang::Ppddl {
                    self.recheck_problems(&uri);
                }
            }
            "textDocument/didClose" => {
                let Ok(p) = serde_json::from_value::<lt::DidCloseTextDocumentParams>(n.params)
                else {
                    return;
                };
                let uri = p.text_document.uri.as_str().to_string();
                self.docs.remove(&uri);
                self.notify(
                    "textDocument/publishDiagnostics",
                    lt::PublishDiagnosticsParams {
                        uri: p.text_document.uri,
                        diagnostics: vec![],
                        version: None,
                    },
                );
            }
            _ => {}
        }
    }

    /// Marks the open problems other than `uri` as due (their domain may have changed).
    fn recheck_problems(&mut self, uri: &str) {
        let now = Instant::now();
        for (u, d) in self.docs.iter_mut() {
            if u != uri && d.lang == Lang::Ppddl && ppddl::problem_domain(&d.text).is_some() {
                d.changed.get_or_insert(now);
            }
        }
    }

    /// The domain of a PPDDL problem: among the open documents, then the files of the
    /// problem's folder and of the workspace folders (their PPDDL files, two levels deep).
    fn domain_for(&self, uri: &str, text: &str) -> Option<(String, String)> {
        let name = ppddl::problem_domain(text)?;
        if ppddl::defined_domains(text).contains(&name) {
            return None;
        }
        for (u, d) in &self.docs {
            if u != uri && d.lang == Lang::Ppddl && ppddl::defined_domains(&d.text).contains(&name)
            {
                return Some((u.clone(), d.text.clone()));
            }
        }
        // A file found before, if it still defines the domain.
        let known = self.scan.borrow().found.get(&name).cloned();
        if let Some(f) = known {
            if let Ok(t) = std::fs::read_to_string(&f) {
                if ppddl::defined_domains(&t).contains(&name) {
                    return Some((text::path_uri(&f), t));
                }
            }
            self.scan.borrow_mut().found.remove(&name);
        }
        let version = self.docs.get(uri).map_or(-1, |d| d.version);
        if self
            .scan
            .borrow()
            .missing
            .contains(&(uri.to_string(), version))
        {
            return None;
        }
        let found = self.scan_disk(uri, &name);
        let mut scan = self.scan.borrow_mut();
        match &found {
            Some((f, _)) => {
                scan.found.insert(name, f.clone());
            }
            None => {
                scan.missing.retain(|(u, _)| u != uri);
                scan.missing.insert((uri.to_string(), version));
            }
        }
        found.map(|(f, t)| (text::path_uri(&f), t))
    }

    /// The first PPDDL file (and its text) that defines domain `name`: in the problem's folder,
    /// then the workspace's, two levels down, 2,000 files at most.
    fn scan_disk(&self, uri: &str, name: &str) -> Option<(PathBuf, String)> {
        let mut dirs: Vec<PathBuf> = vec![];
        if let Some(p) = text::uri_path(uri).and_then(|p| p.parent().map(Path::to_path_buf)) {
            dirs.push(p);
        }
        dirs.extend(self.roots.iter().cloned());
        let mut seen = 0;
        for dir in dirs {
            for f in ppddl_files(&dir, 2) {
                seen += 1;
                if seen > 2000 {
                    return None;
                }
                let Ok(t) = std::fs::read_to_string(&f) else {
                    continue;
                };
                if ppddl::defined_domains(&t).iter().any(|d| d == name) {
                    return Some((f, t));
                }
            }
        }
        None
    }

    // ---- requests -------------------------------------------------------------------

    fn request(&mut self, req: Request) -> Response {
        let id = req.id.clone();
        let r: Result<serde_json::Value, String> = match req.method.as_str() {
            "textDocument/hover" => self.params(req).map(|p| json(self.hover(p))),
            "textDocument/definition" => self.params(req).map(|p| json(self.definition(p))),
            "textDocument/references" => self.params(req).map(|p| json(self.references(p))),
            "textDocument/prepareRename" => self.params(req).map(|p| json(self.prepare_rename(p))),
            "textDocument/rename" => match self.params(req) {
                Ok(p) => match self.rename(p) {
                    Ok(e) => Ok(json(e)),
                    Err(m) => return Response::new_err(id, ErrorCode::RequestFailed as i32, m),
                },
                Err(e) => Err(e),
            },
            "textDocument/completion" => self.params(req).map(|p| json(self.completion(p))),
            "textDocument/documentSymbol" => self.params(req).map(|p| json(self.symbols(p))),
            "textDocument/formatting" => match self.params(req) {
                Ok(p) => match self.formatting(p) {
                    Ok(e) => Ok(json(e)),
                    Err(m) => return Response::new_err(id, ErrorCode::RequestFailed as i32, m),
                },
                Err(e) => Err(e),
            },
            m => {
                return Response::new_err(
                    id,
                    ErrorCode::MethodNotFound as i32,
                    format!("tsc lsp does not answer `{m}`"),
                )
            }
        };
        match r {
            Ok(v) => Response::new_ok(id, v),
            Err(m) => Response::new_err(id, ErrorCode::InvalidParams as i32, m),
        }
    }

    fn params<P: serde::de::DeserializeOwned>(&self, req: Request) -> Result<P, String> {
        serde_json::from_value(req.params).map_err(|e| format!("bad parameters: {e}"))
    }

    /// The document's index for its current text (computed once per version).
    fn tw_index(&mut self, uri: &str) -> Option<&tw::Index> {
        let d = self.docs.get_mut(uri)?;
        if d.lang != Lang::Tw {
            return None;
        }
        if d.tw.as_ref().map(|t| t.0) != Some(d.version) {
            let ix = tw::index(&d.text);
            if let Some(ix) = &ix {
                d.tw_good = Some(ix.clone());
            }
            d.tw = Some((d.version, ix));
        }
        d.tw.as_ref().and_then(|t| t.1.as_ref())
    }

    fn ppddl_index(&self, uri: &str) -> Option<(ppddl::Index, Option<String>)> {
        let d = self.docs.get(uri)?;
        if d.lang != Lang::Ppddl {
            return None;
        }
        let domain = self.domain_for(uri, &d.text);
        let ix = ppddl::index(&d.text, domain.as_ref().map(|x| x.1.as_str()))?;
        Some((ix, domain.map(|x| x.0)))
    }

    fn offset(&self, uri: &str, pos: lt::Position) -> Option<usize> {
        let d = self.docs.get(uri)?;
        Some(d.lines.offset(&d.text, pos))
    }

    /// The protocol location of a span of an indexed `.tw` file.
    fn tw_location(
        &mut self,
        uri: &str,
        ix: &tw::Index,
        file: usize,
        span: std::ops::Range<usize>,
    ) -> Option<lt::Location> {
        let f = &ix.files[file];
        let target = match &f.module {
            None => uri.to_string(),
            Some(m) => text::path_uri(&self.stdlib_file(m, &f.text)?),
        };
        let lines = Lines::new(&f.text);
        Some(lt::Location {
            uri: parse_uri(&target),
            range: lines.range(&f.text, span),
        })
    }

    /// Where a stdlib module's text is on disk: `stdlib/NAME.tw` of a workspace folder when
    /// it holds the same text, else a copy written to a folder of the temporary directory.
    fn stdlib_file(&mut self, module: &str, text: &str) -> Option<PathBuf> {
        for r in &self.roots {
            let p = r.join("stdlib").join(format!("{module}.tw"));
            if std::fs::read_to_string(&p).is_ok_and(|t| t == text) {
                return Some(p);
            }
        }
        let dir = match &self.stdlib_dir {
            Some(d) => d.clone(),
            None => {
                let d =
                    std::env::temp_dir().join(format!("tsc-stdlib-{}", env!("CARGO_PKG_VERSION")));
                std::fs::create_dir_all(&d).ok()?;
                self.stdlib_dir = Some(d.clone());
                d
            }
        };
        let p = dir.join(format!("{module}.tw"));
        if std::fs::read_to_string(&p).map_or(true, |t| t != text) {
            crate::cli::output::write_file(&p, text.as_bytes()).ok()?;
        }
        Some(p)
    }

    fn hover(&mut self, p: lt::HoverParams) -> Option<lt::Hover> {
        let uri = p
            .text_document_position_params
            .text_document
            .uri
            .as_str()
            .to_string();
        let off = self.offset(&uri, p.text_document_position_params.position)?;
        let (value, span) = match self.docs.get(&uri)?.lang {
            Lang::Tw => {
                let ix = self.tw_index(&uri)?;
                let def = ix.def_at(off)?;
                (ix.hover(def), ix.name_at(off)?)
            }
            Lang::Ppddl => {
                let (ix, _) = self.ppddl_index(&uri)?;
                let w = ix.word_at(off)?;
                let def = *ix.defs_of(w.clone()).first()?;
                (ix.hover(def), w)
            }
        };
        let d = self.docs.get(&uri)?;
        Some(lt::Hover {
            contents: lt::HoverContents::Markup(lt::MarkupContent {
                kind: lt::MarkupKind::Markdown,
                value,
            }),
            range: Some(d.lines.range(&d.text, span)),
        })
    }

    fn definition(&mut self, p: lt::GotoDefinitionParams) -> Option<lt::GotoDefinitionResponse> {
        let uri = p
            .text_document_position_params
            .text_document
            .uri
            .as_str()
            .to_string();
        let off = self.offset(&uri, p.text_document_position_params.position)?;
        let loc = match self.docs.get(&uri)?.lang {
            Lang::Tw => {
                let ix = self.tw_index(&uri)?.clone();
                let def = ix.def_at(off)?;
                let d = &ix.defs[def];
                self.tw_location(&uri, &ix, d.file, d.span.clone())?
            }
            Lang::Ppddl => {
                let (ix, domain_uri) = self.ppddl_index(&uri)?;
                let w = ix.word_at(off)?;
                let def = &ix.defs[*ix.defs_of(w).first()?];
                let target = if def.file == 0 {
                    uri.clone()
                } else {
                    domain_uri?
                };
                let text = &ix.texts[def.file];
                lt::Location {
                    uri: parse_uri(&target),
                    range: Lines::new(text).range(text, def.span.clone()),
                }
            }
        };
        Some(lt::GotoDefinitionResponse::Scalar(loc))
    }

    fn references(&mut self, p: lt::ReferenceParams) -> Option<Vec<lt::Location>> {
        let uri = p
            .text_document_position
            .text_document
            .uri
            .as_str()
            .to_string();
        let off = self.offset(&uri, p.text_document_position.position)?;
        let with_decl = p.context.include_declaration;
        match self.docs.get(&uri)?.lang {
            Lang::Tw => {
                let ix = self.tw_index(&uri)?.clone();
                let def = ix.def_at(off)?;
                let mut out = vec![];
                for (i, (f, s)) in ix.occurrences(def).into_iter().enumerate() {
                    if i == 0 && !with_decl {
                        continue;
                    }
                    out.extend(self.tw_location(&uri, &ix, f, s));
                }
                Some(out)
            }
            Lang::Ppddl => {
                let (ix, domain_uri) = self.ppddl_index(&uri)?;
                let w = ix.word_at(off)?;
                let def = *ix.defs_of(w).first()?;
                let d = &ix.defs[def];
                let mut out = vec![];
                for (f, s) in ix.occurrences(def) {
                    if !with_decl && f == d.file && s == d.span {
                        continue;
                    }
                    let target = if f == 0 {
                        Some(uri.clone())
                    } else {
                        domain_uri.clone()
                    };
                    let Some(target) = target else { continue };
                    let text = &ix.texts[f];
                    out.push(lt::Location {
                        uri: parse_uri(&target),
                        range: Lines::new(text).range(text, s),
                    });
                }
                Some(out)
            }
        }
    }

    fn prepare_rename(
        &mut self,
        p: lt::TextDocumentPositionParams,
    ) -> Option<lt::PrepareRenameResponse> {
        let uri = p.text_document.uri.as_str().to_string();
        let off = self.offset(&uri, p.position)?;
        let ix = self.tw_index(&uri)?;
        let def = ix.def_at(off)?;
        if ix.defs[def].file != 0 {
            return None;
        }
        let span = ix.name_at(off)?;
        let d = self.docs.get(&uri)?;
        Some(lt::PrepareRenameResponse::Range(
            d.lines.range(&d.text, span),
        ))
    }

    fn rename(&mut self, p: lt::RenameParams) -> Result<Option<lt::WorkspaceEdit>, String> {
        let uri = p
            .text_document_position
            .text_document
            .uri
            .as_str()
            .to_string();
        let Some(off) = self.offset(&uri, p.text_document_position.position) else {
            return Ok(None);
        };
        let new = p.new_name;
        let is_ident = new
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && new.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !is_ident || tw::keywords().any(|k| k == new) {
            return Err(format!(
                "`{new}` is not a name (letters, digits and `_`, not a keyword)"
            ));
        }
        let Some(ix) = self.tw_index(&uri).cloned() else {
            return Ok(None);
        };
        let Some(def) = ix.def_at(off) else {
            return Ok(None);
        };
        if ix.defs[def].file != 0 {
            return Err(format!(
                "`{}` is defined in the stdlib, which a world cannot rename",
                ix.defs[def].name
            ));
        }
        let Some(d) = self.docs.get(&uri) else {
            return Ok(None);
        };
        let edits: Vec<lt::TextEdit> = ix
            .occurrences(def)
            .into_iter()
            .filter(|(f, _)| *f == 0)
            .map(|(_, s)| lt::TextEdit {
                range: d.lines.range(&d.text, s),
                new_text: new.clone(),
            })
            .collect();
        Ok(Some(lt::WorkspaceEdit {
            changes: Some(HashMap::from([(parse_uri(&uri), edits)])),
            ..Default::default()
        }))
    }

    fn completion(&mut self, p: lt::CompletionParams) -> Option<lt::CompletionResponse> {
        let uri = p
            .text_document_position
            .text_document
            .uri
            .as_str()
            .to_string();
        let off = self.offset(&uri, p.text_document_position.position)?;
        let d = self.docs.get(&uri)?;
        let line_start = d.text[..off].rfind('\n').map_or(0, |i| i + 1);
        let before = d.text[line_start..off].to_string();
        let lang = d.lang;
        let item = |label: String, detail: String, kind| lt::CompletionItem {
            label,
            detail: Some(detail),
            kind: Some(kind),
            ..Default::default()
        };
        let mut items = vec![];
        match lang {
            Lang::Tw => {
                self.tw_index(&uri);
                let ix = self.docs.get(&uri)?.tw_good.clone().unwrap_or_default();
                // the word before a `.` and the part typed after it
                let partial: String = before
                    .chars()
                    .rev()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                let head = &before[..before.len() - partial.len()];
                let in_row =
                    head.trim_start().starts_with('"') && head.matches('"').count() % 2 == 1;
                if in_row {
                    for (c, tile) in ix.legend() {
                        items.push(item(
                            c.to_string(),
                            format!("tile {tile}"),
                            lt::CompletionItemKind::ENUM_MEMBER,
                        ));
                    }
                } else if let Some(obj) = head.strip_suffix('.') {
                    let word: String = obj
                        .chars()
                        .rev()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect::<Vec<_>>()
                        .into_iter()
                        .rev()
                        .collect();
                    for (n, detail) in ix.members(&word, off) {
                        items.push(item(n, detail, lt::CompletionItemKind::FIELD));
                    }
                } else {
                    for (n, detail) in ix.names() {
                        let kind = match detail.as_str() {
                            "keyword" => lt::CompletionItemKind::KEYWORD,
                            "function" | "statement" => lt::CompletionItemKind::FUNCTION,
                            "kind" => lt::CompletionItemKind::CLASS,
                            "primitive" => lt::CompletionItemKind::METHOD,
                            "tile" => lt::CompletionItemKind::ENUM_MEMBER,
                            _ if detail.starts_with("object") => lt::CompletionItemKind::VARIABLE,
                            _ => lt::CompletionItemKind::VALUE,
                        };
                        items.push(item(n, detail, kind));
                    }
                }
            }
            Lang::Ppddl => {
                let text = d.text.clone();
                let domain = self.domain_for(&uri, &text);
                let ix = ppddl::index(&text, domain.as_ref().map(|x| x.1.as_str()));
                for k in ppddl::KEYWORDS {
                    items.push(item(
                        k.to_string(),
                        "keyword".into(),
                        lt::CompletionItemKind::KEYWORD,
                    ));
                }
                for def in ix.map(|i| i.defs).unwrap_or_default() {
                    if items.iter().any(|i| i.label == def.name) {
                        continue;
                    }
                    items.push(item(
                        def.name,
                        def.what.into(),
                        lt::CompletionItemKind::VALUE,
                    ));
                }
            }
        }
        Some(lt::CompletionResponse::Array(items))
    }

    #[allow(deprecated)]
    fn symbols(&mut self, p: lt::DocumentSymbolParams) -> Option<lt::DocumentSymbolResponse> {
        let uri = p.text_document.uri.as_str().to_string();
        let lang = self.docs.get(&uri)?.lang;
        let sym = |name: String, detail: String, kind, range, sel, children| lt::DocumentSymbol {
            name,
            detail: Some(detail),
            kind,
            tags: None,
            deprecated: None,
            range,
            selection_range: sel,
            children,
        };
        let mut out = vec![];
        match lang {
            Lang::Tw => {
                let ix = self.tw_index(&uri)?.clone();
                let d = self.docs.get(&uri)?;
                let r = |s: std::ops::Range<usize>| d.lines.range(&d.text, s);
                for def in ix.defs.iter().filter(|x| x.file == 0) {
                    let kind = match &def.what {
                        tw::What::Kind => lt::SymbolKind::CLASS,
                        tw::What::Primitive => lt::SymbolKind::FUNCTION,
                        tw::What::Object { .. } => lt::SymbolKind::OBJECT,
                        tw::What::Tile => lt::SymbolKind::ENUM_MEMBER,
                        tw::What::Let { kind: None } => lt::SymbolKind::VARIABLE,
                        tw::What::AgentVar | tw::What::StateVar => lt::SymbolKind::PROPERTY,
                        _ => continue, // a kind's members are its children
                    };
                    let children = (def.what == tw::What::Kind).then(|| {
                        ix.defs
                            .iter()
                            .filter(|c| {
                                c.file == 0
                                    && match &c.what {
                                        tw::What::Field { kind, .. } => *kind == def.name,
                                        tw::What::Let { kind: Some(k) } => *k == def.name,
                                        _ => false,
                                    }
                            })
                            .map(|c| {
                                let k = if matches!(c.what, tw::What::Field { .. }) {
                                    lt::SymbolKind::FIELD
                                } else {
                                    lt::SymbolKind::VARIABLE
                                };
                                sym(
                                    c.name.clone(),
                                    c.what.word().into(),
                                    k,
                                    r(c.decl.clone()),
                                    r(c.span.clone()),
                                    None,
                                )
                            })
                            .collect()
                    });
                    out.push(sym(
                        def.name.clone(),
                        def.what.word().into(),
                        kind,
                        r(def.decl.clone()),
                        r(def.span.clone()),
                        children,
                    ));
                }
            }
            Lang::Ppddl => {
                let (ix, _) = self.ppddl_index(&uri)?;
                let text = &ix.texts[0];
                let lines = Lines::new(text);
                for def in ix.defs.iter().filter(|x| x.file == 0) {
                    let kind = match def.what {
                        "domain" | "problem" => lt::SymbolKind::MODULE,
                        "action" => lt::SymbolKind::FUNCTION,
                        "predicate" | "function" => lt::SymbolKind::INTERFACE,
                        "type" => lt::SymbolKind::CLASS,
                        _ => lt::SymbolKind::CONSTANT,
                    };
                    let range = lines.range(
                        text,
                        def.decl.start.min(def.span.start)..def.decl.end.max(def.span.end),
                    );
                    out.push(sym(
                        def.name.clone(),
                        def.what.into(),
                        kind,
                        range,
                        lines.range(text, def.span.clone()),
                        None,
                    ));
                }
            }
        }
        Some(lt::DocumentSymbolResponse::Nested(out))
    }

    fn formatting(
        &mut self,
        p: lt::DocumentFormattingParams,
    ) -> Result<Option<Vec<lt::TextEdit>>, String> {
        let uri = p.text_document.uri.as_str().to_string();
        let Some(d) = self.docs.get(&uri) else {
            return Ok(None);
        };
        let formatted = match d.lang {
            Lang::Tw => crate::world::format::format_source(&d.text, 0),
            Lang::Ppddl => {
                if d.text.contains(';') {
                    return Err("this PPDDL file has `;` comments, which the PPDDL printer does not keep: not formatted".into());
                }
                crate::ppddl::format_source(&d.text, 0)
            }
        };
        let Ok(formatted) = formatted else {
            // a file with syntax errors is left alone; its diagnostics say why
            return Ok(None);
        };
        if formatted == d.text {
            return Ok(Some(vec![]));
        }
        Ok(Some(vec![lt::TextEdit {
            range: d.lines.range(&d.text, 0..d.text.len()),
            new_text: formatted,
        }]))
    }
}

fn json(v: impl serde::Serialize) -> serde_json::Value {
    serde_json::to_value(v).unwrap_or(serde_json::Value::Null)
}

/// A URI the client gave or one made of a path (a text that is not a URI becomes an
/// `untitled:` one rather than a failure).
fn parse_uri(s: &str) -> lt::Uri {
    s.parse()
        .or_else(|_| "untitled:unknown".parse())
        .unwrap_or_else(|_| unreachable_uri())
}

#[allow(clippy::expect_used, reason = "a constant URI that parses")]
fn unreachable_uri() -> lt::Uri {
    "file:///".parse().expect("a constant URI")
}

/// The PPDDL files under `dir`, `depth` levels down, in name order.
fn ppddl_files(dir: &Path, depth: usize) -> Vec<PathBuf> {
    let mut out = vec![];
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    let mut entries: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            if depth > 0
                && !p
                    .file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with('.'))
            {
                out.extend(ppddl_files(&p, depth - 1));
            }
        } else if p.extension().is_some_and(|e| e == "pddl" || e == "ppddl")
            || p.file_name().is_some_and(|n| n == "domain")
        {
            out.push(p);
        }
    }
    out
}

/// The diagnostics worker: takes jobs, the newest of each document first, and sends back
/// their diagnostics.
fn worker(jobs: Receiver<Job>, done: Sender<Done>) {
    while let Ok(first) = jobs.recv() {
        let mut pending: Vec<Job> = vec![first];
        while let Ok(j) = jobs.try_recv() {
            pending.retain(|p| p.uri != j.uri);
            pending.push(j);
        }
        for j in pending {
            let diagnostics = std::panic::catch_unwind(|| diagnose(&j)).unwrap_or_else(|_| vec![]);
            if done
                .send(Done {
                    uri: j.uri,
                    version: j.version,
                    diagnostics,
                })
                .is_err()
            {
                return;
            }
        }
    }
}

/// The diagnostics of a document, as `tsc check` gives them, at the protocol's ranges.
fn diagnose(j: &Job) -> Vec<lt::Diagnostic> {
    let mut map = SourceMap::new();
    let (id, diags) = match j.lang {
        Lang::Tw => {
            let id = map.add(j.name.clone(), j.text.clone());
            (id, crate::world::check_source(&mut map, id))
        }
        Lang::Ppddl => {
            let mut files = vec![];
            if let Some((name, text)) = &j.domain {
                files.push(map.add(name.clone(), text.clone()));
            }
            let id = map.add(j.name.clone(), j.text.clone());
            files.push(id);
            (id, crate::ppddl::check_sources(&map, &files))
        }
    };
    let lines = Lines::new(&j.text);
    let mut out = vec![];
    for d in diags {
        let Some(primary) = d.primary() else {
            continue;
        };
        if primary.file != id {
            continue;
        }
        let range = lines.range(&j.text, primary.span.clone());
        let mut message = d.message.clone();
        if !primary.message.is_empty() {
            message.push_str(&format!(": {}", primary.message));
        }
        if let Some(h) = &d.help {
            message.push_str(&format!("\nhelp: {h}"));
        }
        for n in &d.notes {
            message.push_str(&format!("\nnote: {n}"));
        }
        let related: Vec<lt::DiagnosticRelatedInformation> = d
            .labels
            .iter()
            .filter(|l| !l.primary && l.file == id)
            .map(|l| lt::DiagnosticRelatedInformation {
                location: lt::Location {
                    uri: parse_uri(&j.uri),
                    range: lines.range(&j.text, l.span.clone()),
                },
                message: l.message.clone(),
            })
            .collect();
        out.push(lt::Diagnostic {
            range,
            severity: Some(match d.level {
                Level::Error => lt::DiagnosticSeverity::ERROR,
                Level::Warning => lt::DiagnosticSeverity::WARNING,
                _ => lt::DiagnosticSeverity::INFORMATION,
            }),
            code: Some(lt::NumberOrString::String(d.code.clone())),
            source: Some("tsc".into()),
            message,
            related_information: (!related.is_empty()).then_some(related),
            ..Default::default()
        });
    }
    out
}
