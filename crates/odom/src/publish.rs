//! The other end: sending odometry lines to whoever listens.

use std::io::{self, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use crate::feed::FeedSpec;
use crate::sample::OdomSample;

/// How long a write to a TCP client may block before the client is dropped.
const CLIENT_WRITE_TIMEOUT: Duration = Duration::from_millis(200);

/// Sends odometry samples as JSON lines: to every client connected to a
/// TCP server (`tcp://HOST:PORT`: listen there; clients connect with
/// `--odom tcp://HOST:PORT`), or as one datagram each to a UDP address
/// (`udp://HOST:PORT`: where the mapper binds).
///
/// ```
/// use odom::{FeedSpec, OdomPublisher, OdomSample};
/// use scan::Pose2;
///
/// let mut publisher = OdomPublisher::open(&"tcp://127.0.0.1:0".parse().unwrap()).unwrap();
/// let address = publisher.local_addr();
/// let mut client = std::net::TcpStream::connect(address).unwrap();
/// publisher.wait_for_clients(1, std::time::Duration::from_secs(5));
/// publisher.publish(&OdomSample::new(1.5, Pose2::new(1.0, 2.0, 0.0)));
/// let mut line = String::new();
/// std::io::BufRead::read_line(&mut std::io::BufReader::new(&mut client), &mut line).unwrap();
/// assert_eq!(odom::parse_line(&line).unwrap().pose.y, 2.0);
/// ```
pub struct OdomPublisher {
    out: Out,
    sent: u64,
}

enum Out {
    Tcp {
        address: SocketAddr,
        clients: Arc<Mutex<Vec<TcpStream>>>,
    },
    Udp {
        socket: UdpSocket,
        target: SocketAddr,
    },
}

impl OdomPublisher {
    /// Listens (TCP) or prepares to send (UDP) as `spec` says; stdin and
    /// files are not destinations.
    pub fn open(spec: &FeedSpec) -> io::Result<OdomPublisher> {
        let out = match spec {
            FeedSpec::Tcp(address) => {
                let listener = TcpListener::bind(address)?;
                let address = listener.local_addr()?;
                let clients = Arc::new(Mutex::new(Vec::new()));
                accept_clients(listener, Arc::clone(&clients));
                Out::Tcp { address, clients }
            }
            FeedSpec::Udp(address) => {
                let target = std::net::ToSocketAddrs::to_socket_addrs(address.as_str())?
                    .next()
                    .ok_or_else(|| io::Error::other(format!("{address}: no such address")))?;
                let local: SocketAddr = if target.is_ipv4() {
                    "0.0.0.0:0".parse().map_err(io::Error::other)?
                } else {
                    "[::]:0".parse().map_err(io::Error::other)?
                };
                Out::Udp {
                    socket: UdpSocket::bind(local)?,
                    target,
                }
            }
            other => {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!("odometry goes out to tcp://HOST:PORT or udp://HOST:PORT, not {other}"),
                ));
            }
        };
        Ok(OdomPublisher { out, sent: 0 })
    }

    /// Where a TCP publisher listens, or where a UDP one sends.
    pub fn local_addr(&self) -> SocketAddr {
        match &self.out {
            Out::Tcp { address, .. } => *address,
            Out::Udp { target, .. } => *target,
        }
    }

    /// The TCP clients connected now (UDP: 0).
    pub fn clients(&self) -> usize {
        match &self.out {
            Out::Tcp { clients, .. } => {
                clients.lock().unwrap_or_else(PoisonError::into_inner).len()
            }
            Out::Udp { .. } => 0,
        }
    }

    /// Waits up to `wait` until `n` TCP clients are connected; true when they are.
    pub fn wait_for_clients(&self, n: usize, wait: Duration) -> bool {
        let deadline = std::time::Instant::now() + wait;
        while self.clients() < n {
            if std::time::Instant::now() >= deadline {
                return false;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        true
    }

    /// Samples sent so far.
    pub fn sent(&self) -> u64 {
        self.sent
    }

    /// Sends one sample to every client (TCP; a client that does not take
    /// it is dropped) or as a datagram (UDP; lost if nobody listens).
    pub fn publish(&mut self, sample: &OdomSample) {
        let mut line = sample.to_line();
        line.push('\n');
        match &self.out {
            Out::Tcp { clients, .. } => {
                let mut clients = clients.lock().unwrap_or_else(PoisonError::into_inner);
                clients.retain_mut(|c| c.write_all(line.as_bytes()).is_ok());
            }
            Out::Udp { socket, target } => {
                let _ = socket.send_to(line.as_bytes(), target);
            }
        }
        self.sent += 1;
    }
}

/// Takes every client that connects, on a thread of its own.
fn accept_clients(listener: TcpListener, clients: Arc<Mutex<Vec<TcpStream>>>) {
    std::thread::spawn(move || {
        for stream in listener.incoming().flatten() {
            let _ = stream.set_nodelay(true);
            let _ = stream.set_write_timeout(Some(CLIENT_WRITE_TIMEOUT));
            clients
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .push(stream);
        }
    });
}
