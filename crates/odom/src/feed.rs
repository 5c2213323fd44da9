//! Where odometry comes from, read on a thread of its own.

use std::fmt;
use std::io::{self, Read};
use std::net::{TcpStream, UdpSocket};
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::time::{Duration, Instant};

use crate::lines::{Line, LineSplitter, LineTrouble};
use crate::sample::{LineError, OdomSample, parse_line};
use crate::track::{OdomTrack, Rejected};

/// Where odometry comes from (`--odom SOURCE`), or goes to (`--odom-out`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FeedSpec {
    /// `tcp://HOST:PORT`: connect and read lines.
    Tcp(String),
    /// `udp://HOST:PORT`: bind and receive datagrams, one sample each (or
    /// lines).
    Udp(String),
    /// `-`: standard input, line by line.
    Stdin,
    /// A file path: read line by line as the file grows.
    File(PathBuf),
}

impl FromStr for FeedSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<FeedSpec, String> {
        let s = s.trim();
        let address = |rest: &str, scheme: &str| {
            if rest
                .rsplit_once(':')
                .is_some_and(|(h, p)| !h.is_empty() && p.parse::<u16>().is_ok())
            {
                Ok(rest.to_string())
            } else {
                Err(format!(
                    "`{scheme}://{rest}`: expected {scheme}://HOST:PORT, e.g. {scheme}://127.0.0.1:7000"
                ))
            }
        };
        if let Some(rest) = s.strip_prefix("tcp://") {
            address(rest, "tcp").map(FeedSpec::Tcp)
        } else if let Some(rest) = s.strip_prefix("udp://") {
            address(rest, "udp").map(FeedSpec::Udp)
        } else if s == "-" {
            Ok(FeedSpec::Stdin)
        } else if s.is_empty() {
            Err(
                "an empty odometry source: give tcp://HOST:PORT, udp://HOST:PORT, - or a file"
                    .into(),
            )
        } else if s.contains("://") {
            Err(format!(
                "`{s}`: the odometry source is tcp://HOST:PORT, udp://HOST:PORT, - (stdin) or a file path"
            ))
        } else {
            Ok(FeedSpec::File(PathBuf::from(s)))
        }
    }
}

impl fmt::Display for FeedSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FeedSpec::Tcp(a) => write!(f, "tcp://{a}"),
            FeedSpec::Udp(a) => write!(f, "udp://{a}"),
            FeedSpec::Stdin => write!(f, "stdin"),
            FeedSpec::File(p) => write!(f, "{}", p.display()),
        }
    }
}

/// Why a feed could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum FeedError {
    /// Connecting, binding or opening failed.
    #[error("odometry from {spec}: {source}")]
    Open {
        /// The source.
        spec: String,
        /// Why.
        #[source]
        source: io::Error,
    },
}

/// What the feed has counted.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct FeedStats {
    /// Lines (or datagrams) received, blank ones not counted.
    pub lines: u64,
    /// Samples taken into the track.
    pub accepted: u64,
    /// Lines that are not samples (bad JSON, missing fields, too long, not text).
    pub malformed: u64,
    /// Samples with a NaN, infinite or null field.
    pub non_finite: u64,
    /// Samples stamped before the newest one taken.
    pub out_of_order: u64,
    /// Samples stamped at the same time as the newest one taken.
    pub duplicate: u64,
    /// The first few problems, with where they were (line and byte offset, or datagram).
    pub problems: Vec<String>,
}

/// How many problems [`FeedStats::problems`] keeps.
const PROBLEMS_KEPT: usize = 8;

impl FeedStats {
    fn problem(&mut self, at: &Where, what: impl fmt::Display) {
        if self.problems.len() < PROBLEMS_KEPT {
            self.problems.push(format!("{at}: {what}"));
        }
    }

    /// One line: how much was taken and what was not.
    pub fn describe(&self) -> String {
        format!(
            "{} odometry lines: {} taken, {} malformed, {} non-finite, {} out of order, {} duplicate",
            self.lines,
            self.accepted,
            self.malformed,
            self.non_finite,
            self.out_of_order,
            self.duplicate
        )
    }
}

/// Where a line was in its feed.
#[derive(Clone, Debug, PartialEq)]
enum Where {
    Line { number: u64, offset: u64 },
    Datagram { number: u64, from: String },
}

impl fmt::Display for Where {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Where::Line { number, offset } => write!(f, "line {number} (byte {offset})"),
            Where::Datagram { number, from } => write!(f, "datagram {number} from {from}"),
        }
    }
}

/// What the reading thread hands over.
enum Item {
    Sample(OdomSample),
    Bad(Where, Bad),
    Ended(String),
}

enum Bad {
    Line(LineError),
    Trouble(LineTrouble),
}

/// An odometry feed being read on its own thread.
///
/// ```no_run
/// use odom::{FeedSpec, OdomFeed, OdomTrack, TrackOptions};
///
/// let mut feed = OdomFeed::open(&"udp://127.0.0.1:7000".parse().unwrap())?;
/// let mut track = OdomTrack::new(TrackOptions::default());
/// feed.drain_into(&mut track);
/// println!("{}", feed.stats().describe());
/// # Ok::<(), odom::FeedError>(())
/// ```
pub struct OdomFeed {
    spec: FeedSpec,
    items: Receiver<Item>,
    stats: FeedStats,
    ended: Option<String>,
    last_arrival: Option<Instant>,
    arrivals: std::collections::VecDeque<Instant>,
    /// Tells the file and UDP readers to stop when the feed is dropped.
    stop: Arc<AtomicBool>,
    /// The TCP connection, shut down when the feed is dropped.
    connection: Option<TcpStream>,
}

impl Drop for OdomFeed {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(c) = &self.connection {
            let _ = c.shutdown(std::net::Shutdown::Both);
        }
    }
}

/// How long `tcp://` keeps trying to connect (the robot may start later).
pub const CONNECT_WAIT: Duration = Duration::from_secs(10);
/// How often a followed file is looked at for more lines.
const FOLLOW_POLL: Duration = Duration::from_millis(10);
/// How often a UDP reader looks whether the feed was dropped.
const STOP_POLL: Duration = Duration::from_millis(100);

impl OdomFeed {
    /// Opens the source (connects, binds or opens now, so that a wrong
    /// address fails here) and starts reading it.
    pub fn open(spec: &FeedSpec) -> Result<OdomFeed, FeedError> {
        let (tx, items) = channel();
        let stop = Arc::new(AtomicBool::new(false));
        let mut connection = None;
        let opened = match spec {
            FeedSpec::Tcp(address) => connect(address).and_then(|s| {
                connection = Some(s.try_clone()?);
                spawn_stream(s, spec, tx);
                Ok(())
            }),
            FeedSpec::Udp(address) => {
                UdpSocket::bind(address).and_then(|s| spawn_udp(s, tx, Arc::clone(&stop)))
            }
            FeedSpec::Stdin => {
                spawn_stream(io::stdin(), spec, tx);
                Ok(())
            }
            FeedSpec::File(path) => {
                std::fs::File::open(path).map(|f| spawn_file(f, path, tx, Arc::clone(&stop)))
            }
        };
        opened.map_err(|source| FeedError::Open {
            spec: spec.to_string(),
            source,
        })?;
        Ok(OdomFeed {
            spec: spec.clone(),
            items,
            stats: FeedStats::default(),
            ended: None,
            last_arrival: None,
            arrivals: std::collections::VecDeque::new(),
            stop,
            connection,
        })
    }

    /// The source.
    pub fn spec(&self) -> &FeedSpec {
        &self.spec
    }

    /// What has been counted.
    pub fn stats(&self) -> &FeedStats {
        &self.stats
    }

    /// Why the feed ended (closed, read error), once it has.
    pub fn ended(&self) -> Option<&str> {
        self.ended.as_deref()
    }

    /// How long ago the last sample was taken (`None` before the first).
    pub fn since_last_sample(&self) -> Option<Duration> {
        self.last_arrival.map(|t| t.elapsed())
    }

    /// Samples taken per second over the last two seconds.
    pub fn rate_hz(&mut self) -> f64 {
        let window = Duration::from_secs(2);
        while self.arrivals.front().is_some_and(|t| t.elapsed() > window) {
            self.arrivals.pop_front();
        }
        self.arrivals.len() as f64 / window.as_secs_f64()
    }

    /// Takes everything received so far into `track`; returns how many
    /// samples it took.
    pub fn drain_into(&mut self, track: &mut OdomTrack) -> u64 {
        let before = self.stats.accepted;
        while let Ok(item) = self.items.try_recv() {
            self.take(item, track);
        }
        self.stats.accepted - before
    }

    /// Waits up to `wait` for the next item and takes it (and what came
    /// with it); false when nothing came or the feed has ended.
    pub fn wait_into(&mut self, track: &mut OdomTrack, wait: Duration) -> bool {
        if self.ended.is_some() {
            return false;
        }
        match self.items.recv_timeout(wait) {
            Ok(item) => {
                self.take(item, track);
                self.drain_into(track);
                true
            }
            Err(RecvTimeoutError::Timeout) => false,
            Err(RecvTimeoutError::Disconnected) => {
                self.ended
                    .get_or_insert_with(|| "the reader stopped".into());
                false
            }
        }
    }

    fn take(&mut self, item: Item, track: &mut OdomTrack) {
        match item {
            Item::Sample(sample) => {
                self.stats.lines += 1;
                match track.push(sample) {
                    Ok(()) => {
                        self.stats.accepted += 1;
                        let now = Instant::now();
                        self.last_arrival = Some(now);
                        self.arrivals.push_back(now);
                    }
                    Err(Rejected::OutOfOrder) => self.stats.out_of_order += 1,
                    Err(Rejected::Duplicate) => self.stats.duplicate += 1,
                }
            }
            Item::Bad(at, bad) => {
                self.stats.lines += 1;
                match bad {
                    Bad::Line(LineError::NonFinite { field }) => {
                        self.stats.non_finite += 1;
                        self.stats
                            .problem(&at, format!("`{field}` is not a finite number"));
                    }
                    Bad::Line(e) => {
                        self.stats.malformed += 1;
                        self.stats.problem(&at, e);
                    }
                    Bad::Trouble(LineTrouble::TooLong) => {
                        self.stats.malformed += 1;
                        self.stats.problem(
                            &at,
                            format!("longer than {} bytes", crate::lines::MAX_LINE_BYTES),
                        );
                    }
                    Bad::Trouble(LineTrouble::NotUtf8) => {
                        self.stats.malformed += 1;
                        self.stats.problem(&at, "not UTF-8 text");
                    }
                }
            }
            Item::Ended(why) => {
                self.ended.get_or_insert(why);
            }
        }
    }
}

/// Connects, retrying for [`CONNECT_WAIT`] while nobody listens yet.
fn connect(address: &str) -> io::Result<TcpStream> {
    let deadline = Instant::now() + CONNECT_WAIT;
    loop {
        match TcpStream::connect(address) {
            Ok(stream) => return Ok(stream),
            Err(e) if e.kind() == io::ErrorKind::ConnectionRefused && Instant::now() < deadline => {
                std::thread::sleep(Duration::from_millis(100));
            }
            Err(e) => return Err(e),
        }
    }
}

/// Parses one line into an item.
fn item_of(line: Line) -> Item {
    let at = Where::Line {
        number: line.number,
        offset: line.offset,
    };
    match line.text {
        Ok(text) => match parse_line(&text) {
            Ok(sample) => Item::Sample(sample),
            Err(e) => Item::Bad(at, Bad::Line(e)),
        },
        Err(trouble) => Item::Bad(at, Bad::Trouble(trouble)),
    }
}

/// Hands the lines `bytes` complete over; false when nobody takes them any more.
fn hand_over(splitter: &mut LineSplitter, bytes: &[u8], tx: &Sender<Item>) -> bool {
    let mut taken = true;
    splitter.feed(bytes, |l| taken &= tx.send(item_of(l)).is_ok());
    taken
}

/// Reads a byte stream (a TCP connection, stdin) until it ends.
fn spawn_stream<R: Read + Send + 'static>(mut reader: R, spec: &FeedSpec, tx: Sender<Item>) {
    let name = spec.to_string();
    std::thread::spawn(move || {
        let mut splitter = LineSplitter::new();
        let mut buf = [0u8; 4096];
        let why = loop {
            match reader.read(&mut buf) {
                Ok(0) => break format!("the odometry feed {name} closed"),
                Ok(n) => {
                    if !hand_over(&mut splitter, &buf[..n], &tx) {
                        return;
                    }
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => break format!("reading the odometry feed {name}: {e}"),
            }
        };
        splitter.finish(|l| {
            let _ = tx.send(item_of(l));
        });
        let _ = tx.send(Item::Ended(why));
    });
}

/// Follows a file as it grows (as `tail -f`), from its start.
fn spawn_file(mut file: std::fs::File, path: &Path, tx: Sender<Item>, stop: Arc<AtomicBool>) {
    let name = path.display().to_string();
    std::thread::spawn(move || {
        let mut splitter = LineSplitter::new();
        let mut buf = [0u8; 4096];
        loop {
            match file.read(&mut buf) {
                Ok(0) => std::thread::sleep(FOLLOW_POLL),
                Ok(n) => {
                    if !hand_over(&mut splitter, &buf[..n], &tx) {
                        return;
                    }
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => {
                    let _ = tx.send(Item::Ended(format!("reading {name}: {e}")));
                    return;
                }
            }
            if stop.load(Ordering::Relaxed) {
                return;
            }
        }
    });
}

/// Receives datagrams: each holds one sample (or several lines).
fn spawn_udp(socket: UdpSocket, tx: Sender<Item>, stop: Arc<AtomicBool>) -> io::Result<()> {
    socket.set_read_timeout(Some(STOP_POLL))?;
    std::thread::spawn(move || {
        let mut buf = vec![0u8; 65536];
        let mut number = 0u64;
        while !stop.load(Ordering::Relaxed) {
            let (n, from) = match socket.recv_from(&mut buf) {
                Ok(got) => got,
                Err(e) if is_quiet(&e) => continue,
                Err(e) => {
                    let _ = tx.send(Item::Ended(format!("receiving odometry: {e}")));
                    return;
                }
            };
            number += 1;
            let mut splitter = LineSplitter::new();
            let mut items = Vec::new();
            splitter.feed(&buf[..n], |l| items.push(l));
            splitter.finish(|l| items.push(l));
            for line in items {
                let item = match item_of(line) {
                    Item::Bad(_, bad) => Item::Bad(
                        Where::Datagram {
                            number,
                            from: from.to_string(),
                        },
                        bad,
                    ),
                    item => item,
                };
                if tx.send(item).is_err() {
                    return;
                }
            }
        }
    });
    Ok(())
}

fn is_quiet(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::Interrupted | io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
    )
}
