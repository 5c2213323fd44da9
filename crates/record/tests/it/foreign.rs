//! MCAP from another tool: `foxglove.LaserScan` and
//! `foxglove.FrameTransforms`, written here with the MCAP project's writer
//! and Foxglove's own message encoding (none of this crate's recorder): a
//! robot driving 1 m along x at 1 m/s, its laser 0.2 m ahead, 0.5 m up
//! and pitched 10° down on base_link, under odom.

use std::collections::BTreeMap;
use std::path::Path;

use foxglove::messages::{
    FrameTransform, FrameTransforms, LaserScan, Quaternion, Timestamp, Vector3,
};
use record::{ForeignError, ForeignScans, has_foxglove_scans};
use scan::{Reading, Scan, ScanSource, Units, Variant};

use crate::common::scratch;

const PITCH_DEG: f64 = 10.0;

fn stamp(t_s: f64) -> Timestamp {
    Timestamp::new(
        (t_s.floor()) as u32,
        ((t_s - t_s.floor()) * 1e9).round() as u32,
    )
}

fn transform(t_s: f64, parent: &str, child: &str, xyz: [f64; 3], pitch_rad: f64) -> FrameTransform {
    FrameTransform {
        timestamp: Some(stamp(t_s)),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: Some(Vector3 {
            x: xyz[0],
            y: xyz[1],
            z: xyz[2],
        }),
        rotation: Some(Quaternion {
            x: 0.0,
            y: (pitch_rad / 2.0).sin(),
            z: 0.0,
            w: (pitch_rad / 2.0).cos(),
        }),
    }
}

/// 181 beams over 180°, each range where it meets the floor from 0.5 m up
/// and 10° down, +∞ beyond 8 m; the last beam NaN.
fn laser_scan(t_s: f64, frame: &str) -> LaserScan {
    let pitch = PITCH_DEG.to_radians();
    let ranges = (0..181)
        .map(|i| {
            let bearing = (i as f64 - 90.0).to_radians();
            let down = pitch.sin() * bearing.cos();
            let r = if down > 1e-9 {
                0.5 / down
            } else {
                f64::INFINITY
            };
            if i == 180 {
                f64::NAN
            } else if r <= 8.0 {
                r
            } else {
                f64::INFINITY
            }
        })
        .collect();
    LaserScan {
        timestamp: Some(stamp(t_s)),
        frame_id: frame.into(),
        pose: None,
        start_angle: -std::f64::consts::FRAC_PI_2,
        end_angle: std::f64::consts::FRAC_PI_2,
        ranges,
        intensities: Vec::new(),
    }
}

fn encoded(message: &impl foxglove::Encode) -> Vec<u8> {
    let mut bytes = Vec::new();
    message.encode(&mut bytes).unwrap();
    bytes
}

/// Writes the drive: /tf (odom → base_link) at 50 Hz with the laser's
/// link in each message, and ten scans on each of `scan_topics`.
fn write_drive(path: &Path, scan_topics: &[&str]) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut writer = mcap::Writer::new(file).unwrap();
    let mut channel = |schema: &str, topic: &str| {
        let id = writer.add_schema(schema, "protobuf", b"").unwrap();
        writer
            .add_channel(id, topic, "protobuf", &BTreeMap::new())
            .unwrap()
    };
    let tf = channel("foxglove.FrameTransforms", "/tf");
    let scans: Vec<u16> = scan_topics
        .iter()
        .map(|t| channel("foxglove.LaserScan", t))
        .collect();
    let mut messages: Vec<(f64, u16, Vec<u8>)> = Vec::new();
    for k in 0..=50 {
        let t = k as f64 * 0.02;
        let all = FrameTransforms {
            transforms: vec![
                transform(t, "odom", "base_link", [t, 0.0, 0.0], 0.0),
                transform(
                    t,
                    "base_link",
                    "laser",
                    [0.2, 0.0, 0.5],
                    PITCH_DEG.to_radians(),
                ),
            ],
        };
        messages.push((t, tf, encoded(&all)));
    }
    for k in 0..10 {
        let t = 0.05 + k as f64 * 0.1;
        for &id in &scans {
            messages.push((t, id, encoded(&laser_scan(t, "laser"))));
        }
    }
    messages.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (sequence, (t, id, data)) in messages.iter().enumerate() {
        let ns = (t * 1e9).round() as u64;
        let header = mcap::records::MessageHeader {
            channel_id: *id,
            sequence: sequence as u32,
            log_time: ns,
            publish_time: ns,
        };
        writer.write_to_known_channel(&header, data).unwrap();
    }
    writer.finish().unwrap();
}

#[test]
fn foxglove_scans_are_posed_by_the_transform_tree_and_mounted_by_it() {
    let path = scratch("foreign.mcap");
    write_drive(&path, &["/front/scan"]);
    assert!(has_foxglove_scans(&path));
    let mut scans = ForeignScans::open(&path, None, "base_link").unwrap();
    assert_eq!(scans.topic(), "/front/scan");
    assert_eq!(scans.fixed_frame(), "odom");
    let mount = scans.mount().expect("the laser's link makes a mount");
    assert!((mount.tilt_deg() - PITCH_DEG).abs() < 1e-9, "{mount:?}");
    assert!((mount.height_m - 0.5).abs() < 1e-12 && (mount.forward_m - 0.2).abs() < 1e-12);
    assert_eq!(scans.format(), (Variant::FOV180_RES1, Units::Cm));

    let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Cm);
    for k in 0..10 {
        assert!(scans.next_scan(&mut scan).unwrap());
        let t = 0.05 + k as f64 * 0.1;
        assert!((scan.t_s - t).abs() < 1e-9);
        // base_link is at x = t (1 m/s), interpolated between /tf samples.
        let pose = scan.motion.pose_at(scan.t_s);
        assert!(
            (pose.x - t).abs() < 1e-9 && pose.y.abs() < 1e-12,
            "{pose:?}"
        );
        assert_eq!(scan.beams.len(), 181);
        // Bearing −90° is this project's 0 (right), +90° its 180° (left).
        assert!(scan.beams[0].angle_rad.abs() < 1e-12);
        assert!((scan.beams[90].angle_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let centre = 0.5 / PITCH_DEG.to_radians().sin();
        assert_eq!(scan.beams[90].reading, Reading::Range(centre));
        assert_eq!(scan.beams[0].reading, Reading::NoEcho);
        assert_eq!(scan.beams[180].reading, Reading::Invalid);
    }
    assert!(!scans.next_scan(&mut scan).unwrap());
}

#[test]
fn two_scan_topics_need_a_choice_and_an_unlinked_frame_is_named() {
    let path = scratch("two-topics.mcap");
    write_drive(&path, &["/front/scan", "/rear/scan"]);
    let err = ForeignScans::open(&path, None, "base_link").err().unwrap();
    let text = err.to_string();
    assert!(
        text.contains("/front/scan")
            && text.contains("/rear/scan")
            && text.contains("--scan-topic"),
        "{text}"
    );
    let chosen = ForeignScans::open(&path, Some("/rear/scan"), "base_link").unwrap();
    assert_eq!(chosen.topic(), "/rear/scan");
    // A base frame the transforms never name.
    let err = ForeignScans::open(&path, Some("/rear/scan"), "chassis")
        .err()
        .expect("chassis is linked to nothing");
    assert!(matches!(err, ForeignError::NoTransform { .. }), "{err}");
    assert!(
        err.to_string()
            .contains("frames seen: base_link, laser, odom"),
        "{err}"
    );
}

#[test]
fn this_projects_own_recordings_have_foxglove_scans_too() {
    let path = scratch("own.mcap");
    crate::common::record_drive(&path, 5, record::RecordOptions::default());
    assert!(has_foxglove_scans(&path));
    let mut scans = ForeignScans::open(&path, Some("/scan"), "base_link").unwrap();
    let mount = scans.mount().expect("the recording's laser link");
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    let mut n = 0;
    while scans.next_scan(&mut scan).unwrap() {
        n += 1;
    }
    assert_eq!(n, 5);
    assert!(mount.height_m > 0.0);
}
