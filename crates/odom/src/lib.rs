//! Odometry over the wire, both ends.
//!
//! A robot's odometry reaches the mapper as one JSON object per line (TCP,
//! stdin, a growing file) or per datagram (UDP):
//!
//! ```json
//! {"t_s": 1734451200.125, "x_m": 1.25, "y_m": -0.40, "yaw_deg": 3.5, "v_mps": 0.5, "w_dps": 2.0}
//! ```
//!
//! - [`parse_line`] checks one line ([`OdomSample`]); what is wrong with a
//!   bad one ([`LineError`]) says the column, or the field that is not a
//!   finite number.
//! - [`OdomFeed`] reads a source ([`FeedSpec`]: `tcp://HOST:PORT` connects
//!   and reads, `udp://HOST:PORT` binds and receives, `-` reads stdin, a
//!   path follows a file as it grows) on a thread of its own and counts
//!   what it could not take ([`FeedStats`]: malformed, non-finite, out of
//!   order, duplicate, each with its line and byte offset or datagram).
//!   It never stops on a bad line.
//! - [`OdomTrack`] keeps the samples in time order and gives the pose at
//!   any time between two of them ([`Coverage`]): positions linearly, yaw
//!   the short way round; two samples further apart than
//!   [`TrackOptions::timeout_s`] leave a gap, where the caller pauses
//!   rather than guess, and it never extrapolates past the newest sample.
//! - [`OdomPublisher`] is the other end: a TCP server every client of
//!   which gets every line, or a UDP sender.
//!
//! # Clocks
//!
//! `t_s` is the wall clock (Unix seconds) of the host the mapper runs on,
//! or of one synchronised with it (NTP, PTP): the mapper stamps each scan
//! on the same clock (the time it was read less its time on the line) and
//! looks the pose up at each beam's time. A sample stamped `t_s` is taken
//! to say where the robot was at `t_s − latency_s`
//! ([`TrackOptions::latency_s`], `--odom-latency-s`): set it to how old a
//! pose already is when the robot stamps it (0 when it stamps the moment
//! of measurement).

mod feed;
mod lines;
mod publish;
mod sample;
mod track;

pub use feed::{CONNECT_WAIT, FeedError, FeedSpec, FeedStats, OdomFeed};
pub use lines::{Line, LineSplitter, LineTrouble, MAX_LINE_BYTES};
pub use publish::OdomPublisher;
pub use sample::{LineError, OdomSample, parse_line};
pub use track::{Coverage, OdomTrack, Rejected, TrackOptions};
