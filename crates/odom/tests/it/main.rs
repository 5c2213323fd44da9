//! The odometry feed's integration tests: real sockets and files, written
//! by plain writers that know nothing of this crate.

mod feed;
mod parse;
