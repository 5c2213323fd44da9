//! One module per subcommand: its arguments and what it does.

pub mod scan;
pub mod world;
