//! The `map` integration tests, in one binary (one link instead of one per file).

mod allocation;
mod behaviour;
mod common;
mod identity;
mod ramps;
mod robustness;
mod whole_map;
