//! A LaserScan serialised byte by byte, decoded.

use ros2bag::cdr::CdrError;
use ros2bag::msgs::LaserScanMsg;

/// The message, offsets counted from the end of the 4-byte encapsulation
/// header (alignment is relative to there):
///
/// ```text
///  0  int32   stamp.sec          12
///  4  uint32  stamp.nanosec      500000000
///  8  uint32  frame_id length    6 ("laser" + NUL)
/// 12  bytes   "laser\0"          12..18
/// 18  padding 2 bytes            to 20, a multiple of 4
/// 20  float32 angle_min          -1.5
/// 24  float32 angle_max           1.5
/// 28  float32 angle_increment     1.5
/// 32  float32 time_increment      0.001
/// 36  float32 scan_time           0.0133
/// 40  float32 range_min           0.05
/// 44  float32 range_max           80
/// 48  uint32  ranges count        3
/// 52  float32 x3                  1, 2.5, inf
/// 64  uint32  intensities count   0
/// 68  end (72 bytes with the header)
/// ```
fn by_hand(big_endian: bool) -> Vec<u8> {
    let u32b = |v: u32| {
        if big_endian {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    };
    let f32b = |v: f32| {
        if big_endian {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    };
    let mut b = vec![0, if big_endian { 0 } else { 1 }, 0, 0];
    b.extend(u32b(12));
    b.extend(u32b(500_000_000));
    b.extend(u32b(6));
    b.extend(b"laser\0");
    b.extend([0, 0]);
    for v in [-1.5, 1.5, 1.5, 0.001, 0.0133, 0.05, 80.0] {
        b.extend(f32b(v));
    }
    b.extend(u32b(3));
    for v in [1.0, 2.5, f32::INFINITY] {
        b.extend(f32b(v));
    }
    b.extend(u32b(0));
    assert_eq!(b.len(), 72);
    b
}

fn check(msg: &LaserScanMsg) {
    assert_eq!(msg.header.stamp_s, 12.5);
    assert_eq!(msg.header.frame_id, "laser");
    assert_eq!(msg.angle_min, -1.5);
    assert_eq!(msg.angle_max, 1.5);
    assert_eq!(msg.angle_increment, 1.5);
    assert_eq!(msg.time_increment, 0.001);
    assert_eq!(msg.scan_time, 0.0133);
    assert_eq!(msg.range_min, 0.05);
    assert_eq!(msg.range_max, 80.0);
    assert_eq!(msg.ranges, [1.0, 2.5, f32::INFINITY]);
    assert!(msg.intensities.is_empty());
}

#[test]
fn a_little_endian_laser_scan_written_by_hand_decodes() {
    check(&LaserScanMsg::decode(&by_hand(false)).unwrap());
}

#[test]
fn a_big_endian_laser_scan_written_by_hand_decodes() {
    check(&LaserScanMsg::decode(&by_hand(true)).unwrap());
}

#[test]
fn the_encoder_writes_the_hand_worked_bytes() {
    let msg = LaserScanMsg {
        header: ros2bag::msgs::Header {
            stamp_s: 12.5,
            frame_id: "laser".into(),
        },
        angle_min: -1.5,
        angle_max: 1.5,
        angle_increment: 1.5,
        time_increment: 0.001,
        scan_time: 0.0133,
        range_min: 0.05,
        range_max: 80.0,
        ranges: vec![1.0, 2.5, f32::INFINITY],
        intensities: Vec::new(),
    };
    assert_eq!(msg.encode(), by_hand(false));
}

#[test]
fn every_truncation_is_an_error() {
    for big in [false, true] {
        let bytes = by_hand(big);
        for len in 0..bytes.len() {
            assert!(LaserScanMsg::decode(&bytes[..len]).is_err(), "{len} bytes");
        }
    }
}

#[test]
fn a_cut_names_the_field_and_its_offset() {
    // Cut after range_min: range_max would start at payload byte 44, i.e.
    // message byte 48.
    let err = LaserScanMsg::decode(&by_hand(false)[..50]).unwrap_err();
    assert_eq!(
        err,
        CdrError::Ended {
            offset: 48,
            reading: "float32 range_max"
        }
    );
    assert_eq!(
        err.to_string(),
        "CDR ended at byte 48 reading float32 range_max"
    );
}

#[test]
fn a_ranges_count_of_2_to_the_31_is_refused_without_allocating() {
    let mut bytes = by_hand(false);
    bytes[52..56].copy_from_slice(&(1u32 << 31).to_le_bytes());
    let err = LaserScanMsg::decode(&bytes).unwrap_err();
    assert!(
        matches!(err, CdrError::TooLong { offset: 52, count, .. } if count == 1 << 31),
        "{err}"
    );
}
