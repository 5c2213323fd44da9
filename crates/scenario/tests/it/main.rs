//! The `scenario` integration tests, in one binary (one link instead of one per file).

mod closed_loop;
mod errors;
mod floor_edge;
mod judge;
mod judge_incremental;
mod spec;
mod terrain;
