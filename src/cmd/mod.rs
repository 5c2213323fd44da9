//! One module per subcommand: its arguments and what it does.

pub mod lms200;
pub mod recording;
pub mod render;
pub mod replay;
pub mod run;
pub mod scan;
pub mod sweep;
pub mod world;
