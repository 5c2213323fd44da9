//! The live view through a plain WebSocket client speaking Foxglove's
//! protocol as Foxglove documents it (JSON text frames for the control
//! messages; binary frames `0x01, subscription id u32 LE, log time u64 LE,
//! payload` for the data): the server advertises the five channels with
//! Foxglove's schemas, and a subscribed client receives the scan and the
//! map as they were published.

use std::collections::BTreeMap;
use std::net::TcpStream;
use std::time::{Duration, Instant};

use foxglove::Decode;
use foxglove::messages::{Grid, LaserScan};
use map::{MapConfig, Mapper, synth::Scene};
use record::convert::{laser_range, nanos};
use record::{Frame, LiveOptions, LiveView};
use scan::{Motion, Mount, Pose2, Units, Variant};
use serde_json::{Value, json};
use tungstenite::client::IntoClientRequest;
use tungstenite::{Message, WebSocket};

type Client = WebSocket<TcpStream>;

fn connect(port: u16) -> Client {
    let stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    // A guard against a server that never answers, not a measurement.
    stream
        .set_read_timeout(Some(Duration::from_secs(30)))
        .unwrap();
    let mut request = format!("ws://127.0.0.1:{port}")
        .into_client_request()
        .unwrap();
    request
        .headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let (client, response) = tungstenite::client(request, stream).unwrap();
    assert_eq!(
        response.headers()["sec-websocket-protocol"],
        "foxglove.sdk.v1"
    );
    client
}

/// Reads text messages until the advertised channels number `count`:
/// topic → the channel's JSON.
fn advertised(client: &mut Client, count: usize) -> BTreeMap<String, Value> {
    let mut channels = BTreeMap::new();
    while channels.len() < count {
        let Message::Text(text) = client.read().unwrap() else {
            continue;
        };
        let message: Value = serde_json::from_str(&text).unwrap();
        if message["op"] == "advertise" {
            for c in message["channels"].as_array().unwrap() {
                channels.insert(c["topic"].as_str().unwrap().to_string(), c.clone());
            }
        }
    }
    channels
}

/// The next data message: (subscription id, log time, payload).
fn next_data(client: &mut Client) -> (u32, u64, Vec<u8>) {
    loop {
        if let Message::Binary(data) = client.read().unwrap()
            && data[0] == 0x01
        {
            let id = u32::from_le_bytes(data[1..5].try_into().unwrap());
            let t = u64::from_le_bytes(data[5..13].try_into().unwrap());
            return (id, t, data[13..].to_vec());
        }
    }
}

#[test]
fn a_client_sees_the_channels_and_receives_what_is_published() {
    let mount = Mount::from_tilt_height_deg(12.0, 1.1).unwrap();
    let options = LiveOptions {
        port: 0,
        speed: 0.0,
        ..LiveOptions::default()
    };
    let mut view = LiveView::start(mount, &options).unwrap();
    assert!(view.url().starts_with("ws://127.0.0.1:"));
    let mut client = connect(view.port());
    let channels = advertised(&mut client, 5);
    let schemas: Vec<(&str, &str)> = channels
        .iter()
        .map(|(t, c)| (t.as_str(), c["schemaName"].as_str().unwrap()))
        .collect();
    assert_eq!(
        schemas,
        [
            ("/map", "foxglove.Grid"),
            ("/points", "foxglove.PointCloud"),
            ("/scan", "foxglove.LaserScan"),
            ("/tf", "foxglove.FrameTransforms"),
            ("/world", "foxglove.SceneUpdate"),
        ]
    );
    for c in channels.values() {
        assert_eq!(c["encoding"], "protobuf");
        assert_eq!(c["schemaEncoding"], "protobuf");
    }

    let subscribe = json!({
        "op": "subscribe",
        "subscriptions": [
            { "id": 1, "channelId": channels["/scan"]["id"] },
            { "id": 2, "channelId": channels["/map"]["id"] },
        ],
    });
    client
        .send(Message::Text(subscribe.to_string().into()))
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    while !view.has_subscribers() {
        assert!(Instant::now() < deadline, "the subscription never arrived");
        std::thread::sleep(Duration::from_millis(10));
    }

    let variant = Variant::FOV180_RES05;
    let t = 4.0 * variant.scan_duration_s();
    let scan = Scene::hallway_with_table().scan(
        variant,
        Units::Mm,
        &mount,
        Motion::stationary(Pose2::default(), t),
        4,
        t,
    );
    let mut mapper = Mapper::new(MapConfig::default(), mount).unwrap();
    mapper.integrate(&scan);
    view.scan(&Frame {
        grid: Some(mapper.grid()),
        ..Frame::scan(&scan)
    });
    assert_eq!(
        view.published(),
        2,
        "/scan and /map: nobody listens to the rest"
    );

    let mut got = BTreeMap::new();
    while got.len() < 2 {
        let (id, log_time, payload) = next_data(&mut client);
        got.insert(id, (log_time, payload));
    }
    let (log_time, payload) = &got[&1];
    assert_eq!(*log_time, nanos(scan.t_s));
    let laser = LaserScan::decode(payload.as_slice()).unwrap();
    assert_eq!(laser.ranges.len(), scan.beams.len());
    for (r, beam) in laser.ranges.iter().zip(&scan.beams) {
        let expected = laser_range(beam.reading);
        assert!(*r == expected || (r.is_nan() && expected.is_nan()));
    }
    let (_, payload) = &got[&2];
    let grid = Grid::decode(payload.as_slice()).unwrap();
    let window = mapper.grid().window();
    assert_eq!(grid.column_count as usize, window.width);
    assert_eq!(
        grid.data.len(),
        window.width * window.height * record::CELL_STRIDE
    );
    view.stop();
}
