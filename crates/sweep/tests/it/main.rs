//! The `sweep` integration tests, in one binary (one link instead of one per file).

mod analytic_vs_sim;
mod calibrate;
mod output_and_merge;
