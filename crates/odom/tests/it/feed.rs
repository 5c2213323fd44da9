//! Feeds over TCP, UDP and a growing file, with bad lines mixed in.

use std::io::Write;
use std::net::{TcpListener, UdpSocket};
use std::time::{Duration, Instant};

use odom::{Coverage, FeedSpec, OdomFeed, OdomTrack, TrackOptions};

/// Lines as a robot might send them, with every kind of trouble mixed in;
/// the good ones put the robot at x = t − 100 (metres) at t seconds.
const LINES: &[&str] = &[
    r#"{"t_s": 100.0, "x_m": 0.0, "y_m": 0, "yaw_deg": 0}"#,
    r#"{"t_s": 100.1, "x_m": 0.1, "y_m": 0, "yaw_deg": 0}"#,
    r#"{"t_s": 100.1, "x_m": 0.1, "y_m": 0, "yaw_deg": 0}"#,
    r#"{"t_s": 100.05, "x_m": 0.05, "y_m": 0, "yaw_deg": 0}"#,
    r#"{"t_s": 100.2, "x_m": NaN, "y_m": 0, "yaw_deg": 0}"#,
    r#"not json at all"#,
    r#"{"t_s": 100.2, "x_m": 0.2, "y_m": 0}"#,
    r#"{"t_s": 100.3, "x_m": 0.3, "y_m": 0, "yaw_deg": 0, "v_mps": 1.0}"#,
];

/// Takes from `feed` until `accepted` samples are in or five seconds pass.
fn take(feed: &mut OdomFeed, track: &mut OdomTrack, accepted: u64) {
    let deadline = Instant::now() + Duration::from_secs(5);
    while feed.stats().accepted < accepted && Instant::now() < deadline {
        feed.wait_into(track, Duration::from_millis(50));
    }
}

fn assert_counts(feed: &OdomFeed, track: &OdomTrack) {
    let s = feed.stats();
    assert_eq!(
        (
            s.accepted,
            s.duplicate,
            s.out_of_order,
            s.non_finite,
            s.malformed
        ),
        (3, 1, 1, 1, 2),
        "{s:?}"
    );
    let Coverage::Pose(p) = track.pose_at(100.25) else {
        panic!("{:?}", track.pose_at(100.25))
    };
    assert!((p.x - 0.25).abs() < 1e-9, "{p:?}");
}

#[test]
fn tcp_lines_from_a_plain_server() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let address = listener.local_addr().unwrap();
    let server = std::thread::spawn(move || {
        let (mut client, _) = listener.accept().unwrap();
        for line in LINES {
            // Split each line over two writes: lines need not come whole.
            let (a, b) = line.split_at(line.len() / 2);
            client.write_all(a.as_bytes()).unwrap();
            client.flush().unwrap();
            client.write_all(format!("{b}\n").as_bytes()).unwrap();
        }
    });
    let mut feed = OdomFeed::open(&FeedSpec::Tcp(address.to_string())).unwrap();
    let mut track = OdomTrack::new(TrackOptions::default());
    take(&mut feed, &mut track, 3);
    server.join().unwrap();
    let deadline = Instant::now() + Duration::from_secs(5);
    while feed.ended().is_none() && Instant::now() < deadline {
        feed.wait_into(&mut track, Duration::from_millis(50));
    }
    assert_counts(&feed, &track);
    assert!(
        feed.ended().unwrap().contains("closed"),
        "{:?}",
        feed.ended()
    );
    assert!(
        feed.stats()
            .problems
            .iter()
            .any(|p| p.starts_with("line 6 (byte ")),
        "{:?}",
        feed.stats().problems
    );
}

#[test]
fn udp_datagrams_from_a_plain_sender() {
    let probe = UdpSocket::bind("127.0.0.1:0").unwrap();
    let address = probe.local_addr().unwrap();
    drop(probe);
    let mut feed = OdomFeed::open(&FeedSpec::Udp(address.to_string())).unwrap();
    let sender = UdpSocket::bind("127.0.0.1:0").unwrap();
    for line in LINES {
        sender.send_to(line.as_bytes(), address).unwrap();
    }
    let mut track = OdomTrack::new(TrackOptions::default());
    take(&mut feed, &mut track, 3);
    let deadline = Instant::now() + Duration::from_secs(2);
    while feed.stats().lines < LINES.len() as u64 && Instant::now() < deadline {
        feed.wait_into(&mut track, Duration::from_millis(50));
    }
    assert_counts(&feed, &track);
    assert!(
        feed.stats()
            .problems
            .iter()
            .any(|p| p.starts_with("datagram 6 from 127.0.0.1:")),
        "{:?}",
        feed.stats().problems
    );
}

#[test]
fn a_file_is_followed_as_it_grows() {
    let path = std::env::temp_dir().join(format!("odom-follow-{}.jsonl", std::process::id()));
    let mut file = std::fs::File::create(&path).unwrap();
    writeln!(file, "{}", LINES[0]).unwrap();
    let mut feed = OdomFeed::open(&FeedSpec::File(path.clone())).unwrap();
    let mut track = OdomTrack::new(TrackOptions::default());
    take(&mut feed, &mut track, 1);
    assert_eq!(feed.stats().accepted, 1);
    // The rest arrives later, the last line in two pieces.
    for line in &LINES[1..LINES.len() - 1] {
        writeln!(file, "{line}").unwrap();
    }
    let last = LINES[LINES.len() - 1];
    write!(file, "{}", &last[..10]).unwrap();
    file.flush().unwrap();
    std::thread::sleep(Duration::from_millis(50));
    writeln!(file, "{}", &last[10..]).unwrap();
    take(&mut feed, &mut track, 3);
    assert_counts(&feed, &track);
    assert!(feed.ended().is_none());
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn sources_parse_and_bad_ones_say_why() {
    assert_eq!(
        "tcp://127.0.0.1:7000".parse(),
        Ok(FeedSpec::Tcp("127.0.0.1:7000".into()))
    );
    assert_eq!(
        "udp://robot.local:9".parse(),
        Ok(FeedSpec::Udp("robot.local:9".into()))
    );
    assert_eq!("-".parse(), Ok(FeedSpec::Stdin));
    assert_eq!(
        "odom.jsonl".parse(),
        Ok(FeedSpec::File("odom.jsonl".into()))
    );
    for bad in [
        "tcp://nohost",
        "udp://:80",
        "http://x:1",
        "tcp://h:99999",
        "",
    ] {
        let e = bad.parse::<FeedSpec>().unwrap_err();
        assert!(!e.is_empty(), "{bad}");
    }
    let missing = OdomFeed::open(&FeedSpec::File("/nonexistent/odom.jsonl".into()));
    let e = missing.err().unwrap().to_string();
    assert!(e.contains("/nonexistent/odom.jsonl"), "{e}");
}
