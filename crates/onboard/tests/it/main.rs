//! The onboard session's integration tests: a device source and an
//! odometry feed whose clocks are known, put together.

mod clock;
