//! `tsc check FILE...`: `.tw` worlds one by one, PPDDL files together.

use super::{read_source, report, Format};
use crate::diag::{self, SourceMap};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Files to check: `.tw` worlds, `.ppddl` / `.pddl` domains and problems
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Output format of the diagnostics
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
    /// Treat warnings as errors
    #[arg(long)]
    pub deny_warnings: bool,
}

enum Kind {
    World,
    Ppddl,
}

fn kind(path: &std::path::Path) -> Option<Kind> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("tw") => Some(Kind::World),
        Some("ppddl" | "pddl") => Some(Kind::Ppddl),
        _ => None,
    }
}

pub fn run(args: Args) -> u8 {
    for f in &args.files {
        if kind(f).is_none() {
            eprintln!(
                "error: I do not know how to check `{}`: expected a `.tw`, `.ppddl` or `.pddl` file",
                f.display()
            );
            return 2;
        }
    }
    let mut map = SourceMap::new();
    let mut diags = Vec::new();
    let mut ppddl_files = Vec::new();
    let mut unreadable = false;
    for f in &args.files {
        let id = match read_source(&mut map, f) {
            Ok(id) => id,
            Err(e) => {
                eprintln!("error: {e}");
                unreadable = true;
                continue;
            }
        };
        match kind(f) {
            Some(Kind::World) => diags.extend(crate::world::check_source(&mut map, id)),
            Some(Kind::Ppddl) => ppddl_files.push(id),
            None => unreachable!("checked above"),
        }
    }
    if !ppddl_files.is_empty() {
        diags.extend(crate::ppddl::check_sources(&map, &ppddl_files));
    }
    if args.deny_warnings {
        diag::deny_warnings(&mut diags);
    }
    report(&map, &diags, args.format);
    if unreadable || diag::has_errors(&diags) {
        1
    } else {
        0
    }
}
