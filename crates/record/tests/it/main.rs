//! The `record` integration tests, in one binary (one link instead of one per file).

mod common;
mod faults;
mod foreign;
mod independent_reader;
mod live;
mod replay_equals_live;
mod round_trip;
mod world_scene;
