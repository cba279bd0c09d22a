//! Experience on disk: three CSV files and a JSON run description, read back bit for bit.
//!
//! - `run.json`: `format`, `version`, `world`, `seed`, `episodes`, `variables`, `options`
//!   (`index`, `label`, `ident`), `files`, `counts` (rows of each CSV), and whatever the
//!   caller adds (the CLI adds its budget).
//! - `transitions.csv`: `episode, step, option` (its index), `option_name` (its ident),
//!   `reward, goal`, then `s_V` for each variable V, `next_V`, `changed_V`, and `next_can_O`
//!   for each option O (by ident).
//! - `initiation.csv`: `episode, step`, the variables by name, `can_O` for each option.
//! - `starts.csv`: `episode` and the variables: each episode's first observed state.
//!
//! Booleans are `0`/`1`. Reals are written in Rust's shortest form that reads back to the
//! same `f64` (`NaN`, `inf` and `-0` included), so `read_dir(write_dir(e))` is `e`, bit for
//! bit. A Python user loads a table with `pandas.read_csv(DIR + "/transitions.csv")`.

use super::{Experience, InitiationSample, Transition};
use std::ops::Range;
use std::path::{Path, PathBuf};

const FORMAT: &str = "tsc-experience";
const VERSION: u64 = 1;
const TRANSITIONS: &str = "transitions.csv";
const INITIATION: &str = "initiation.csv";
const STARTS: &str = "starts.csv";
/// The run description of an experience directory (its presence says tsc wrote the directory).
pub const RUN: &str = "run.json";

/// Why an experience directory could not be read: the file, and where in it when known.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadError {
    /// The file at fault.
    pub path: PathBuf,
    /// 1-based line and column of the fault.
    pub line: Option<u32>,
    /// 1-based column of the fault.
    pub column: Option<u32>,
    /// Byte span of the fault in the file.
    pub span: Option<Range<usize>>,
    /// What is wrong.
    pub message: String,
    /// How to fix it, when known.
    pub help: Option<String>,
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
            if let Some(c) = self.column {
                write!(f, ":{c}")?;
            }
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ReadError {}

impl ReadError {
    fn file(path: &Path, message: impl Into<String>) -> Self {
        Self {
            path: path.to_path_buf(),
            line: None,
            column: None,
            span: None,
            message: message.into(),
            help: None,
        }
    }

    fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// A diagnostic pointing into the file (read again into `map`), or one without a label
    /// when the file cannot be read or the place is unknown.
    pub fn to_diagnostic(&self, map: &mut crate::diag::SourceMap) -> crate::diag::Diagnostic {
        let mut d = crate::diag::Diagnostic::error("E0810", self.message.clone());
        match (&self.span, std::fs::read(&self.path)) {
            (Some(span), Ok(bytes)) => {
                let text = String::from_utf8_lossy(&bytes).into_owned();
                let f = map.add(self.path.display().to_string(), text);
                d = d.at(f, span.clone(), "here");
            }
            _ => d = d.with_note(format!("in `{}`", self.path.display())),
        }
        if let Some(h) = &self.help {
            d = d.with_help(h.clone());
        }
        d
    }
}

fn ident_of(label: &str) -> String {
    match crate::discover::split_label(label) {
        Some((p, Some(t))) => format!("{p}_until_{t}"),
        Some((p, None)) => p.to_string(),
        None => label
            .chars()
            .map(|c| if c.is_alphanumeric() { c } else { '_' })
            .collect(),
    }
}

fn push_field(out: &mut String, field: &str) {
    if field.contains([',', '"', '\n', '\r']) {
        out.push('"');
        out.push_str(&field.replace('"', "\"\""));
        out.push('"');
    } else {
        out.push_str(field);
    }
}

fn header(out: &mut String, names: &[String]) {
    for (i, n) in names.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        push_field(out, n);
    }
    out.push('\n');
}

fn transition_header(vars: &[String], idents: &[String]) -> Vec<String> {
    let mut h: Vec<String> = ["episode", "step", "option", "option_name", "reward", "goal"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    h.extend(vars.iter().map(|v| format!("s_{v}")));
    h.extend(vars.iter().map(|v| format!("next_{v}")));
    h.extend(vars.iter().map(|v| format!("changed_{v}")));
    h.extend(idents.iter().map(|o| format!("next_can_{o}")));
    h
}

fn initiation_header(vars: &[String], idents: &[String]) -> Vec<String> {
    let mut h = vec!["episode".to_string(), "step".to_string()];
    h.extend(vars.iter().cloned());
    h.extend(idents.iter().map(|o| format!("can_{o}")));
    h
}

/// The column names of the three tables `exp` is written as, in order: `transitions.csv`,
/// `initiation.csv`, `starts.csv` (for readers that build tables of their own, as the Python
/// package's data frames do).
pub fn column_names(exp: &Experience) -> [Vec<String>; 3] {
    let idents: Vec<String> = exp.options.iter().map(|l| ident_of(l)).collect();
    [
        transition_header(&exp.variables, &idents),
        initiation_header(&exp.variables, &idents),
        starts_header(&exp.variables),
    ]
}

/// The option's name as the tables write it: `go_left_until_go_up`.
pub fn option_ident(label: &str) -> String {
    ident_of(label)
}

fn starts_header(vars: &[String]) -> Vec<String> {
    let mut h = vec!["episode".to_string()];
    h.extend(vars.iter().cloned());
    h
}

/// Remembered text of recently written reals: a state's variables take few distinct values
/// (positions on a pixel grid, flags), and each state is written three times.
struct RealTexts {
    slots: Vec<(u64, u8, [u8; REAL_TEXT])>,
}

/// The longest text remembered (longer ones, like `1e300` written out, are formatted anew).
const REAL_TEXT: usize = 31;
const REAL_SLOTS_BITS: u32 = 12;

impl RealTexts {
    fn new() -> Self {
        // length 0 marks an empty slot: no real is written as nothing
        RealTexts {
            slots: vec![(0, 0, [0; REAL_TEXT]); 1 << REAL_SLOTS_BITS],
        }
    }

    /// Appends `x` as `{x}` writes it (the shortest form that reads back to the same bits).
    #[inline]
    fn push(&mut self, out: &mut Vec<u8>, x: f64) {
        let bits = x.to_bits();
        let i = (bits.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - REAL_SLOTS_BITS)) as usize;
        let (key, len, text) = &mut self.slots[i];
        if *len > 0 && *key == bits {
            out.extend_from_slice(&text[..*len as usize]);
            return;
        }
        let start = out.len();
        {
            use std::io::Write as _;
            let _ = write!(out, "{x}");
        }
        let written = &out[start..];
        if written.len() <= REAL_TEXT {
            *key = bits;
            *len = written.len() as u8;
            text[..written.len()].copy_from_slice(written);
        }
    }
}

/// Appends `n` in decimal.
#[inline]
fn push_uint(out: &mut Vec<u8>, mut n: u64) {
    let mut digits = [0u8; 20];
    let mut i = digits.len();
    loop {
        i -= 1;
        digits[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    out.extend_from_slice(&digits[i..]);
}

/// One CSV file being written: rows gather in a buffer that goes to the file in large writes.
struct TableWriter {
    file: std::fs::File,
    buf: Vec<u8>,
    reals: RealTexts,
}

const TABLE_BUFFER: usize = 1 << 20;

impl TableWriter {
    fn create(dir: &Path, name: &str, header: &str) -> std::io::Result<TableWriter> {
        let mut buf = Vec::with_capacity(TABLE_BUFFER + (64 << 10));
        buf.extend_from_slice(header.as_bytes());
        Ok(TableWriter {
            file: std::fs::File::create(dir.join(name))?,
            buf,
            reals: RealTexts::new(),
        })
    }

    fn reals(&mut self, xs: &[f64]) {
        for &x in xs {
            self.buf.push(b',');
            self.reals.push(&mut self.buf, x);
        }
    }

    fn bits(&mut self, set: u64, n: usize) {
        for o in 0..n {
            self.buf.extend_from_slice(if o < 64 && set >> o & 1 == 1 {
                b",1"
            } else {
                b",0"
            });
        }
    }

    /// Ends a row; the buffer goes to the file when full.
    fn end_row(&mut self) -> std::io::Result<()> {
        self.buf.push(b'\n');
        if self.buf.len() >= TABLE_BUFFER {
            use std::io::Write as _;
            self.file.write_all(&self.buf)?;
            self.buf.clear();
        }
        Ok(())
    }

    fn finish(mut self) -> std::io::Result<()> {
        use std::io::Write as _;
        self.file.write_all(&self.buf)?;
        self.file.flush()
    }
}

fn header_text(names: &[String]) -> String {
    let mut h = String::new();
    header(&mut h, names);
    h
}

fn write_file(dir: &Path, name: &str, text: &str) -> std::io::Result<()> {
    std::fs::write(dir.join(name), text)
}

/// Writes `exp` into `dir` (created if missing): the three tables and `run.json`.
pub fn write_dir(exp: &Experience, dir: &Path) -> std::io::Result<()> {
    write_dir_described(exp, &serde_json::Map::new(), dir)
}

/// [`write_dir`], with `extra` keys (the run's budget, say) added to `run.json`.
pub fn write_dir_described(
    exp: &Experience,
    extra: &serde_json::Map<String, serde_json::Value>,
    dir: &Path,
) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let vars = &exp.variables;
    let idents: Vec<String> = exp.options.iter().map(|l| ident_of(l)).collect();
    let n_opts = idents.len();
    // option names as CSV fields, written once
    let names: Vec<String> = idents
        .iter()
        .map(|i| {
            let mut f = String::new();
            push_field(&mut f, i);
            f
        })
        .collect();

    let mut t = TableWriter::create(
        dir,
        TRANSITIONS,
        &header_text(&transition_header(vars, &idents)),
    )?;
    for tr in &exp.transitions {
        let b = &mut t.buf;
        push_uint(b, tr.episode.into());
        b.push(b',');
        push_uint(b, tr.step.into());
        b.push(b',');
        push_uint(b, tr.option as u64);
        b.push(b',');
        b.extend_from_slice(names.get(tr.option).map_or("", String::as_str).as_bytes());
        b.push(b',');
        t.reals.push(b, tr.reward);
        b.extend_from_slice(if tr.goal { b",1" } else { b",0" });
        t.reals(&tr.state);
        t.reals(&tr.next_state);
        for &m in &tr.mask {
            t.buf.extend_from_slice(if m { b",1" } else { b",0" });
        }
        t.bits(tr.next_can_start, n_opts);
        t.end_row()?;
    }
    t.finish()?;

    let mut i = TableWriter::create(
        dir,
        INITIATION,
        &header_text(&initiation_header(vars, &idents)),
    )?;
    for s in &exp.initiation {
        push_uint(&mut i.buf, s.episode.into());
        i.buf.push(b',');
        push_uint(&mut i.buf, s.step.into());
        i.reals(&s.state);
        i.bits(s.can_start, n_opts);
        i.end_row()?;
    }
    i.finish()?;

    let mut st = TableWriter::create(dir, STARTS, &header_text(&starts_header(vars)))?;
    for (e, s) in exp.starts.iter().enumerate() {
        push_uint(&mut st.buf, e as u64);
        st.reals(s);
        st.end_row()?;
    }
    st.finish()?;

    let mut run = serde_json::Map::new();
    run.insert("format".into(), FORMAT.into());
    run.insert("version".into(), VERSION.into());
    run.insert("world".into(), exp.world.clone().into());
    run.insert("seed".into(), exp.seed.into());
    run.insert("episodes".into(), exp.starts.len().into());
    run.insert("variables".into(), vars.clone().into());
    run.insert(
        "options".into(),
        exp.options
            .iter()
            .zip(&idents)
            .enumerate()
            .map(|(k, (l, i))| serde_json::json!({"index": k, "label": l, "ident": i}))
            .collect::<Vec<_>>()
            .into(),
    );
    run.insert(
        "files".into(),
        serde_json::json!({"transitions": TRANSITIONS, "initiation": INITIATION, "starts": STARTS}),
    );
    run.insert(
        "counts".into(),
        serde_json::json!({
            "transitions": exp.transitions.len(),
            "initiation": exp.initiation.len(),
            "starts": exp.starts.len(),
        }),
    );
    for (k, v) in extra {
        if !run.contains_key(k) {
            run.insert(k.clone(), v.clone());
        }
    }
    let mut text = serde_json::to_string_pretty(&serde_json::Value::Object(run))
        .map_err(std::io::Error::other)?;
    text.push('\n');
    write_file(dir, RUN, &text)
}

/// The run description, as the reader needs it.
struct Run {
    world: String,
    seed: u64,
    variables: Vec<String>,
    labels: Vec<String>,
    idents: Vec<String>,
    counts: [usize; 3],
}

fn read_text(path: &Path) -> Result<String, ReadError> {
    let bytes = std::fs::read(path)
        .map_err(|e| ReadError::file(path, format!("cannot read the file: {e}")))?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let text = String::from_utf8_lossy(e.as_bytes()).into_owned();
        let mut err = at_offset(path, &text, at..at + 1, "the file is not valid UTF-8");
        err.span = Some(at..at + 1);
        err
    })
}

fn at_offset(path: &Path, text: &str, span: Range<usize>, message: impl Into<String>) -> ReadError {
    let mut map = crate::diag::SourceMap::new();
    let f = map.add("", text.to_string());
    let (line, column) = map.line_col(f, span.start);
    ReadError {
        path: path.to_path_buf(),
        line: u32::try_from(line).ok(),
        column: u32::try_from(column).ok(),
        span: Some(span),
        message: message.into(),
        help: None,
    }
}

fn read_run(dir: &Path, text: &mut Texts) -> Result<Run, ReadError> {
    let path = dir.join(RUN);
    let text = text(&path)?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| ReadError {
        path: path.clone(),
        line: u32::try_from(e.line()).ok(),
        column: u32::try_from(e.column()).ok(),
        span: None,
        message: format!("this is not valid JSON: {e}"),
        help: None,
    })?;
    let bad = |what: &str| {
        ReadError::file(&path, format!("the run description has no valid `{what}`"))
            .with_help("`tsc explore` writes this file; write it again")
    };
    if v["format"] != FORMAT {
        return Err(bad("format").with_help(format!(
            "an experience directory has `\"format\": \"{FORMAT}\"` in `{RUN}`"
        )));
    }
    if v["version"].as_u64() != Some(VERSION) {
        return Err(bad("version"));
    }
    let strings = |key: &str| -> Result<Vec<String>, ReadError> {
        v[key]
            .as_array()
            .and_then(|a| {
                a.iter()
                    .map(|x| x.as_str().map(str::to_string))
                    .collect::<Option<Vec<_>>>()
            })
            .ok_or_else(|| bad(key))
    };
    let variables = strings("variables")?;
    let opts = v["options"].as_array().ok_or_else(|| bad("options"))?;
    let mut labels = Vec::new();
    let mut idents = Vec::new();
    for o in opts {
        let label = o["label"].as_str().ok_or_else(|| bad("options"))?;
        labels.push(label.to_string());
        idents.push(ident_of(label));
    }
    if labels.len() > super::MAX_OPTIONS {
        return Err(bad("options").with_help(format!(
            "an experience holds at most {} options",
            super::MAX_OPTIONS
        )));
    }
    let count = |k: &str| {
        v["counts"][k]
            .as_u64()
            .and_then(|n| usize::try_from(n).ok())
            .ok_or_else(|| bad(&format!("counts.{k}")))
    };
    Ok(Run {
        world: v["world"].as_str().ok_or_else(|| bad("world"))?.to_string(),
        seed: v["seed"].as_u64().ok_or_else(|| bad("seed"))?,
        variables,
        labels,
        idents,
        counts: [
            count("transitions")?,
            count("initiation")?,
            count("starts")?,
        ],
    })
}

/// A CSV table being read: rows as fields with their byte spans.
struct Table<'a> {
    path: &'a Path,
    text: &'a str,
}

struct Row<'a> {
    fields: Vec<(&'a str, Range<usize>)>,
    span: Range<usize>,
}

impl<'a> Table<'a> {
    fn err(&self, span: Range<usize>, message: impl Into<String>) -> ReadError {
        at_offset(self.path, self.text, span, message)
    }

    /// Splits the text into rows (each ending in a newline) and fields.
    fn rows(&self) -> Result<Vec<Row<'a>>, ReadError> {
        let text = self.text;
        let mut rows = Vec::new();
        let mut start = 0;
        while start < text.len() {
            let Some(nl) = text[start..].find('\n') else {
                return Err(self
                    .err(start..text.len(), "the last row has no line end")
                    .with_help("the file looks truncated; write it again with `tsc explore`"));
            };
            let end = start + nl;
            let line = text[start..end]
                .strip_suffix('\r')
                .unwrap_or(&text[start..end]);
            rows.push(Row {
                fields: split_fields(line, start).map_err(|at| {
                    self.err(
                        at..at + 1,
                        "a quoted field is not closed before the next comma",
                    )
                })?,
                span: start..end,
            });
            start = end + 1;
        }
        Ok(rows)
    }

    fn check_header(&self, rows: &[Row<'a>], want: &[String]) -> Result<(), ReadError> {
        let Some(h) = rows.first() else {
            return Err(self.err(0..0, "the file is empty; a header was expected"));
        };
        for (k, w) in want.iter().enumerate() {
            match h.fields.get(k) {
                Some((f, _)) if unquote(f) == *w => {}
                Some((f, span)) => {
                    return Err(self
                        .err(
                            span.clone(),
                            format!("column {} is `{f}`, expected `{w}`", k + 1),
                        )
                        .with_help(format!("the header follows `{RUN}`")))
                }
                None => {
                    return Err(self.err(
                        h.span.end..h.span.end,
                        format!("the header stops before column `{w}`"),
                    ))
                }
            }
        }
        if let Some((f, span)) = h.fields.get(want.len()) {
            return Err(self.err(
                span.clone(),
                format!("unexpected column `{f}` in the header"),
            ));
        }
        Ok(())
    }

    fn check_row(&self, row: &Row<'a>, width: usize) -> Result<(), ReadError> {
        if row.fields.len() != width {
            return Err(self.err(
                row.span.clone(),
                format!(
                    "this row has {} fields, the header has {width}",
                    row.fields.len()
                ),
            ));
        }
        Ok(())
    }

    fn check_count(&self, rows: &[Row<'a>], want: usize) -> Result<(), ReadError> {
        let got = rows.len().saturating_sub(1);
        if got != want {
            let span = rows.last().map_or(0..0, |r| r.span.clone());
            return Err(self
                .err(
                    span,
                    format!("the file has {got} rows, `{RUN}` counts {want}"),
                )
                .with_help(
                    "the file looks truncated or edited; write it again with `tsc explore`",
                ));
        }
        Ok(())
    }

    fn real(&self, (f, span): &(&'a str, Range<usize>)) -> Result<f64, ReadError> {
        f.parse::<f64>()
            .map_err(|_| self.err(span.clone(), format!("`{f}` is not a number")))
    }

    fn flag(&self, (f, span): &(&'a str, Range<usize>)) -> Result<bool, ReadError> {
        match *f {
            "0" => Ok(false),
            "1" => Ok(true),
            _ => Err(self.err(span.clone(), format!("`{f}` is not `0` or `1`"))),
        }
    }

    fn int(&self, (f, span): &(&'a str, Range<usize>)) -> Result<u32, ReadError> {
        f.parse::<u32>()
            .map_err(|_| self.err(span.clone(), format!("`{f}` is not a whole number")))
    }
}

/// Fields of one line with their byte spans (offset `base`); `Err(at)` where a quoted field
/// is not closed, or is followed by something else than a comma.
fn split_fields(line: &str, base: usize) -> Result<Vec<(&str, Range<usize>)>, usize> {
    let mut fields = Vec::new();
    let bytes = line.as_bytes();
    let mut i = 0;
    loop {
        if bytes.get(i) == Some(&b'"') {
            // a quoted field: find the closing quote (doubled quotes stay in)
            let mut j = i + 1;
            loop {
                match bytes.get(j) {
                    None => return Err(base + i),
                    Some(b'"') if bytes.get(j + 1) == Some(&b'"') => j += 2,
                    Some(b'"') => break,
                    Some(_) => j += 1,
                }
            }
            fields.push((&line[i + 1..j], base + i..base + j + 1));
            match bytes.get(j + 1) {
                None => break,
                Some(b',') => i = j + 2,
                Some(_) => return Err(base + j + 1),
            }
        } else {
            let end = line[i..].find(',').map_or(line.len(), |k| i + k);
            fields.push((&line[i..end], base + i..base + end));
            if end >= line.len() {
                break;
            }
            i = end + 1;
        }
    }
    Ok(fields)
}

/// Unquotes a field read by [`split_fields`] (doubled quotes become one).
fn unquote(f: &str) -> String {
    f.replace("\"\"", "\"")
}

/// Where the reader gets a file's text from, by its path.
type Texts<'t> = dyn FnMut(&Path) -> Result<String, ReadError> + 't;

/// Reads an experience directory written by [`write_dir`].
pub fn read_dir(dir: &Path) -> Result<Experience, ReadError> {
    read_with(dir, &mut |p: &Path| read_text(p))
}

/// Reads an experience from its four files' texts, as [`read_dir`] reads them from `dir`
/// (named in the errors): `run.json`, `transitions.csv`, `initiation.csv`, `starts.csv`.
pub fn read_texts(
    dir: &Path,
    run: &str,
    transitions: &str,
    initiation: &str,
    starts: &str,
) -> Result<Experience, ReadError> {
    read_with(dir, &mut |p: &Path| {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        Ok(match name {
            RUN => run,
            TRANSITIONS => transitions,
            INITIATION => initiation,
            _ => starts,
        }
        .to_string())
    })
}

fn read_with(dir: &Path, text_of: &mut Texts) -> Result<Experience, ReadError> {
    let run = read_run(dir, text_of)?;
    let nv = run.variables.len();
    let no = run.idents.len();

    let path = dir.join(TRANSITIONS);
    let text = text_of(&path)?;
    let tab = Table {
        path: &path,
        text: &text,
    };
    let rows = tab.rows()?;
    let want = transition_header(&run.variables, &run.idents);
    tab.check_header(&rows, &want)?;
    tab.check_count(&rows, run.counts[0])?;
    let mut transitions = Vec::with_capacity(run.counts[0]);
    for row in &rows[1..] {
        tab.check_row(row, want.len())?;
        let f = &row.fields;
        let option = tab.int(&f[2])? as usize;
        if option >= no {
            return Err(tab.err(
                f[2].1.clone(),
                format!("option {option} does not exist; `{RUN}` lists {no}"),
            ));
        }
        if unquote(f[3].0) != run.idents[option] {
            return Err(tab.err(
                f[3].1.clone(),
                format!(
                    "option {option} is `{}`, not `{}`",
                    run.idents[option],
                    unquote(f[3].0)
                ),
            ));
        }
        let mut k = 6;
        let take_reals = |k: &mut usize| -> Result<Vec<f64>, ReadError> {
            let v = (0..nv)
                .map(|j| tab.real(&f[*k + j]))
                .collect::<Result<Vec<_>, _>>()?;
            *k += nv;
            Ok(v)
        };
        let state = take_reals(&mut k)?;
        let next_state = take_reals(&mut k)?;
        let mask = (0..nv)
            .map(|j| tab.flag(&f[k + j]))
            .collect::<Result<Vec<_>, _>>()?;
        k += nv;
        let mut next_can_start = 0u64;
        for o in 0..no {
            if tab.flag(&f[k + o])? {
                next_can_start |= 1 << o;
            }
        }
        transitions.push(Transition {
            episode: tab.int(&f[0])?,
            step: tab.int(&f[1])?,
            state,
            option,
            reward: tab.real(&f[4])?,
            next_state,
            mask,
            goal: tab.flag(&f[5])?,
            next_can_start,
        });
    }

    let path = dir.join(INITIATION);
    let text = text_of(&path)?;
    let tab = Table {
        path: &path,
        text: &text,
    };
    let rows = tab.rows()?;
    let want = initiation_header(&run.variables, &run.idents);
    tab.check_header(&rows, &want)?;
    tab.check_count(&rows, run.counts[1])?;
    let mut initiation = Vec::with_capacity(run.counts[1]);
    for row in &rows[1..] {
        tab.check_row(row, want.len())?;
        let f = &row.fields;
        let state = (0..nv)
            .map(|j| tab.real(&f[2 + j]))
            .collect::<Result<Vec<_>, _>>()?;
        let mut can_start = 0u64;
        for o in 0..no {
            if tab.flag(&f[2 + nv + o])? {
                can_start |= 1 << o;
            }
        }
        initiation.push(InitiationSample {
            episode: tab.int(&f[0])?,
            step: tab.int(&f[1])?,
            state,
            can_start,
        });
    }

    let path = dir.join(STARTS);
    let text = text_of(&path)?;
    let tab = Table {
        path: &path,
        text: &text,
    };
    let rows = tab.rows()?;
    let want = starts_header(&run.variables);
    tab.check_header(&rows, &want)?;
    tab.check_count(&rows, run.counts[2])?;
    let mut starts = Vec::with_capacity(run.counts[2]);
    for (e, row) in rows[1..].iter().enumerate() {
        tab.check_row(row, want.len())?;
        let f = &row.fields;
        if tab.int(&f[0])? as usize != e {
            return Err(tab.err(
                f[0].1.clone(),
                format!("expected episode {e} on this row, found `{}`", f[0].0),
            ));
        }
        starts.push(
            (0..nv)
                .map(|j| tab.real(&f[1 + j]))
                .collect::<Result<Vec<_>, _>>()?,
        );
    }

    Ok(Experience {
        world: run.world,
        seed: run.seed,
        variables: run.variables,
        options: run.labels,
        transitions,
        initiation,
        starts,
        hidden: Default::default(),
    })
}

#[cfg(test)]
mod tests {
    use super::{push_uint, RealTexts};
    use crate::rng::{self, seeded};

    #[test]
    fn remembered_real_texts_are_the_formatted_ones() {
        let mut xs = vec![
            0.0,
            -0.0,
            0.1 + 0.2,
            1e-300,
            -1e300,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
        ];
        // positions on a pixel grid (few values, often repeated) and random bit patterns
        xs.extend((0..700).map(|k| f64::from(k) / 672.0));
        let mut r = seeded(4);
        xs.extend((0..20_000).map(|_| f64::from_bits(rng::below(&mut r, u64::MAX))));
        xs.extend((0..20_000).map(|_| rng::uniform(&mut r, -2.0, 2.0)));
        let mut texts = RealTexts::new();
        for round in 0..3 {
            for &x in &xs {
                let mut out = b"prefix".to_vec();
                texts.push(&mut out, x);
                assert_eq!(out[6..], *format!("{x}").as_bytes(), "round {round}, {x:e}");
            }
        }
    }

    #[test]
    fn integers_are_written_in_decimal() {
        for n in [0, 7, 10, 99, 1000, 4_294_967_295, u64::MAX] {
            let mut out = Vec::new();
            push_uint(&mut out, n);
            assert_eq!(out, n.to_string().into_bytes());
        }
    }
}
