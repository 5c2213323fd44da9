//! The `scenario` integration tests, in one binary (one link instead of one per file).

mod errors;
mod judge;
mod judge_incremental;
mod spec;
