//! `tsc lsp`: the language server (`crate::lsp`) on stdin and stdout.

/// The arguments of `tsc lsp` (none: an editor starts it and speaks on stdio).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Accepted and ignored: the transport is always stdio (editors that pass it expect it)
    #[arg(long, hide = true)]
    pub stdio: bool,
}

/// Runs the server until the client says `exit`; 1 when the connection failed.
pub fn run(_args: Args) -> u8 {
    match crate::lsp::run_stdio() {
        Ok(()) => 0,
        Err(e) => super::fail(format!("tsc lsp: {e}")),
    }
}
