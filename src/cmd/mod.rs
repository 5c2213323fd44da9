//! One module per subcommand: its arguments, the calls into the crates that
//! do the work, and what it prints; `recording` holds the recording options
//! that `run` and `lms200` share.

pub mod lms200;
pub mod map;
pub mod recording;
pub mod render;
pub mod replay;
pub mod replay_log;
pub mod run;
pub mod scan;
pub mod sweep;
pub mod world;
