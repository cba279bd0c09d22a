//! The Skills-to-Symbols abstraction: experience → partitions → preconditions and effects →
//! factors → symbols → operators → a checked PPDDL domain.

pub mod effect;
pub mod partition;
pub mod precondition;
pub mod svm;
