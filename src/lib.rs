//! tsc: from a described world to symbolic knowledge an agent can plan with.
//!
//! Two wings meet in two places. The world wing: [`world`] (the `.tw` front end and IR) →
//! [`sim`] → [`discover`] → [`explore`] → [`abstraction`]. The planning wing: [`ppddl`]
//! (front end, AST, grounding) → [`plan`] (search, policy, validation). `abstraction` emits
//! into the `ppddl` AST; [`execute`] joins `plan` and `sim` to run options in the world.
//! Below both, [`diag`]; above both, the CLI ([`cli`]). The library does no I/O of its own
//! beyond what the CLI asks of it.

// The panic policy: no `unwrap` in the library, and an `expect` only where an invariant
// holds that no input can break, allowed where it is stated (the parse trees' shapes, in
// the two parsers). Tests may unwrap (clippy.toml).
#![deny(clippy::unwrap_used, clippy::expect_used)]

pub mod codes;
pub mod diag;
pub mod rng;

#[path = "abstract/mod.rs"]
pub mod abstraction;
pub mod discover;
pub mod execute;
pub mod explore;
pub mod sim;
pub mod world;

pub mod plan;
pub mod ppddl;
pub mod refine;

pub mod cli;
pub mod lsp;
pub mod plots;
pub mod render;
pub mod report;
