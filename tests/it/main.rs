//! The `cowcatcher` integration tests, in one binary (one link instead of one per file).

mod calibrate_cli;
mod common;
mod lms200_cli;
mod lms200_sim;
mod map_cli;
mod record_cli;
mod render_cli;
mod replay_foreign_cli;
mod replay_log_cli;
mod ros2_out_cli;
mod run_cli;
mod scan_cli;
mod scenarios;
mod sweep_cli;
mod world_cli;
