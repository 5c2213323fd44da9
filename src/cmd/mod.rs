//! One module per subcommand: its arguments and what it does.

pub mod lms200;
pub mod render;
pub mod run;
pub mod scan;
pub mod world;
