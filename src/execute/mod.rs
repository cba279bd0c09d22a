//! Runs lists of options, and policies over learned symbols, in the world itself.
