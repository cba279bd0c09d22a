//! `tsc fmt FILE...`: prints `.tw` worlds and PPDDL files in canonical form, checks that they
//! are (`--check`), or rewrites them (`--write`).

use super::{report, Format, InputKind};
use crate::diag::SourceMap;
use std::path::PathBuf;

/// The arguments of `tsc fmt`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The files: `.tw` worlds and modules, PPDDL domains and problems; `-`: standard input
    /// (a world or PPDDL by its first characters), printed to standard output
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Print nothing but the files that would change; exit 1 if any would
    #[arg(long, conflicts_with = "write")]
    pub check: bool,
    /// Rewrite the files in place (each written whole, then renamed over the old one).
    /// A PPDDL file with `;` comments is not rewritten: the PPDDL printer does not keep them
    #[arg(long)]
    pub write: bool,
    /// Format of the diagnostics when a file does not parse
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Runs `tsc fmt`; returns the exit code: 1 when a file cannot be read, does not parse, would
/// change (`--check`) or cannot be written.
pub fn run(args: Args) -> u8 {
    let mut map = SourceMap::new();
    let mut code = 0;
    for path in &args.files {
        if path.as_os_str() == "-" {
            code = code.max(stdin(&args));
            continue;
        }
        let kind = super::input_kind(path);
        if kind == InputKind::Unknown {
            return super::usage(format!(
                "`{}`: not a `.tw` world nor a PPDDL file (by its extension or its first characters)",
                path.display()
            ));
        }
        let id = match map.read(path) {
            Ok(id) => id,
            Err(e) => {
                super::fail(e);
                code = 1;
                continue;
            }
        };
        let text = map.text(id).to_string();
        let formatted = match kind {
            InputKind::World => crate::world::format::format_source(&text, id),
            _ => crate::ppddl::format_source(&text, id),
        };
        let formatted = match formatted {
            Ok(t) => t,
            Err(diags) => {
                report(&map, &diags, args.format);
                code = 1;
                continue;
            }
        };
        if args.check {
            if formatted != text {
                println!("{}", path.display());
                code = 1;
            }
        } else if args.write {
            if formatted == text {
                continue;
            }
            if kind != InputKind::World && has_ppddl_comment(&text) {
                eprintln!(
                    "error: `{}` holds `;` comments, which the PPDDL printer does not keep: not rewritten (`tsc fmt {}` prints the canonical form)",
                    path.display(),
                    path.display()
                );
                code = 1;
                continue;
            }
            if let Err(e) = super::output::write_file(path, formatted.as_bytes()) {
                eprintln!("error: {e}");
                code = 1;
            }
        } else {
            print!("{formatted}");
        }
    }
    code
}

/// Whether a PPDDL text has a `;` comment (outside a string: PPDDL has none but in
/// requirement-free names, which cannot hold `;`).
fn has_ppddl_comment(text: &str) -> bool {
    text.contains(';')
}

/// Formats standard input to standard output (what editors' format commands expect): 1 when
/// it does not parse (the diagnostics on stderr, nothing on stdout).
fn stdin(args: &Args) -> u8 {
    let mut text = String::new();
    if let Err(e) = std::io::Read::read_to_string(&mut std::io::stdin(), &mut text) {
        return super::fail(format!("standard input: {e}"));
    }
    let mut map = SourceMap::new();
    let id = map.add("<stdin>", text.clone());
    let formatted = match super::sniff(&text) {
        InputKind::Ppddl => crate::ppddl::format_source(&text, id),
        _ => crate::world::format::format_source(&text, id),
    };
    match formatted {
        Ok(t) if args.check => u8::from(t != text),
        Ok(t) => {
            print!("{t}");
            0
        }
        Err(diags) => {
            report(&map, &diags, args.format);
            1
        }
    }
}
