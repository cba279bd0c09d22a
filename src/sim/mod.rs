//! The world's semantics: World IR → state, `available(state)`, `step(state, primitive, rng)`.

pub mod env;

pub use env::{Env, PrimSet, PrimitiveInfo};
