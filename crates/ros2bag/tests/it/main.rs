//! Integration tests of the ROS 2 bag reader, against bags written here with
//! the mcap crate's writer and a CDR writer of the tests' own.

mod by_hand;
mod common;
mod damaged;
mod drives;
mod readings;
mod sniffing;
mod topics;
