//! Experience collection with the discovered options: transitions and initiation samples.
//!
//! These record types are the contract between exploration (which writes them) and the
//! abstraction pass (which learns from them).

/// One option execution.
#[derive(Debug, Clone, PartialEq)]
pub struct Transition {
    pub episode: u32,
    /// Index of the option execution within its episode.
    pub step: u32,
    /// The observed state vector before.
    pub state: Vec<f64>,
    /// Index into [`Experience::options`].
    pub option: usize,
    pub reward: f64,
    /// The observed state vector after.
    pub next_state: Vec<f64>,
    /// The state variables the option changed (see the module docs for what "changed" means).
    pub mask: Vec<bool>,
    /// Whether the world's goal holds after.
    pub goal: bool,
    /// Bit `o` set: option `o` can start in the state after.
    pub next_can_start: u64,
}

/// A visited state and which options can start in it.
#[derive(Debug, Clone, PartialEq)]
pub struct InitiationSample {
    pub episode: u32,
    pub step: u32,
    pub state: Vec<f64>,
    /// Bit `o` set: option `o` can start here.
    pub can_start: u64,
}

/// Everything an exploration run gathered, with what is needed to read it.
#[derive(Debug, Clone, PartialEq)]
pub struct Experience {
    pub world: String,
    pub seed: u64,
    /// Names of the observed state variables, in order.
    pub variables: Vec<String>,
    /// Option labels in the paper's notation, `(go_left, go_up)`, `(go_up, {})`.
    pub options: Vec<String>,
    pub transitions: Vec<Transition>,
    pub initiation: Vec<InitiationSample>,
    /// The first observed state of each episode (the start distribution's samples).
    pub starts: Vec<Vec<f64>>,
}
