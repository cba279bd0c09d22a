//! Experience collection with the discovered options: transitions and initiation samples.
