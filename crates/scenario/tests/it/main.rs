//! The `scenario` integration tests, in one binary (one link instead of one per file).

mod judge;
mod judge_incremental;
mod spec;
