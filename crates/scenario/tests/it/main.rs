//! The `scenario` integration tests, in one binary (one link instead of one per file).

mod by_hand;
mod classes;
mod closed_loop;
mod errors;
mod floor_edge;
mod front_face;
mod judge;
mod judge_incremental;
mod path_warning;
mod prior;
mod spec;
mod terrain;
