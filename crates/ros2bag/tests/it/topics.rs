//! Choosing topics and frames, and the errors when it cannot be done.

use ros2bag::{BagError, BagOptions, Ros2Bag};
use scan::{Reading, Scan, ScanSource, Units, Variant};

use crate::common::*;

fn two_lasers(dir: &std::path::Path) -> std::path::PathBuf {
    let front = ScanMsg::lms200(1.0);
    let rear = ScanMsg {
        frame: "rear_laser".into(),
        ranges: vec![7.0; 181],
        ..ScanMsg::lms200(1.0)
    };
    let messages = vec![
        scan_msg("/front/scan", &front),
        scan_msg("/rear/scan", &rear),
        ros(
            "/tf",
            "tf2_msgs/msg/TFMessage",
            1.0,
            tf_message(&[Tf {
                t_s: 1.0,
                parent: "odom",
                child: "base_link",
                xyz: [0.0; 3],
                q: yaw_q(0.0),
            }]),
        ),
    ];
    write_bare(dir, "two.mcap", messages)
}

#[test]
fn two_laser_topics_are_listed_and_one_can_be_chosen() {
    let path = two_lasers(&temp_dir("two"));
    let err = Ros2Bag::open(&path, &BagOptions::default()).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, BagError::SeveralScanTopics { .. }), "{text}");
    assert!(
        text.contains("/front/scan") && text.contains("/rear/scan"),
        "{text}"
    );
    assert!(text.contains("--scan-topic"), "{text}");

    let options = BagOptions {
        scan_topic: Some("/rear/scan".into()),
        ..BagOptions::default()
    };
    let mut bag = Ros2Bag::open(&path, &options).unwrap();
    assert_eq!(bag.scan_topic(), "/rear/scan");
    assert_eq!(bag.laser_frame(), "rear_laser");
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Cm);
    assert!(bag.next_scan(&mut scan).unwrap());
    assert_eq!(scan.beams[0].reading, Reading::Range(7.0));
    assert!(!bag.next_scan(&mut scan).unwrap());
}

#[test]
fn a_topic_that_is_not_there_is_named() {
    let path = two_lasers(&temp_dir("absent"));
    let options = BagOptions {
        scan_topic: Some("/scan".into()),
        ..BagOptions::default()
    };
    let text = Ros2Bag::open(&path, &options).unwrap_err().to_string();
    assert!(
        text.contains("/scan") && text.contains("/front/scan"),
        "{text}"
    );
}

#[test]
fn a_missing_frame_is_a_clear_error() {
    let dir = temp_dir("missing-frame");
    let tf = Tf {
        t_s: 1.0,
        parent: "odom",
        child: "base_footprint",
        xyz: [0.0; 3],
        q: yaw_q(0.0),
    };
    let messages = vec![
        scan_msg("/scan", &ScanMsg::lms200(1.0)),
        ros("/tf", "tf2_msgs/msg/TFMessage", 1.0, tf_message(&[tf])),
    ];
    let path = write_bare(&dir, "bag.mcap", messages);
    let err = Ros2Bag::open(&path, &BagOptions::default()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "no transform from base_link to odom in /tf; frames seen: base_footprint, odom"
    );
}

#[test]
fn a_bag_without_laser_scans_says_what_it_has() {
    let dir = temp_dir("no-scans");
    let messages = vec![ros(
        "/odom",
        "nav_msgs/msg/Odometry",
        1.0,
        odometry(1.0, "odom", "base_link", 0.0, 0.0, 0.0),
    )];
    let path = write_bare(&dir, "bag.mcap", messages);
    let err = Ros2Bag::open(&path, &BagOptions::default()).unwrap_err();
    assert!(matches!(err, BagError::NoScanTopic { .. }), "{err}");
    assert!(
        err.to_string()
            .contains("/odom (nav_msgs/msg/Odometry, cdr)"),
        "{err}"
    );
}

#[test]
fn a_malformed_scan_names_topic_message_and_offset() {
    let dir = temp_dir("malformed");
    let good = scan_msg("/scan", &ScanMsg::lms200(1.0));
    let mut bad = scan_msg("/scan", &ScanMsg::lms200(2.0));
    bad.data.truncate(40);
    let path = write_bare(&dir, "bag.mcap", vec![good, bad]);
    let options = laser_only_options();
    let mut bag = Ros2Bag::open(&path, &options).unwrap();
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Cm);
    assert!(bag.next_scan(&mut scan).unwrap());
    let err = bag.next_scan(&mut scan).unwrap_err();
    // "laser" + NUL ends at payload byte 18, padded to 20: angle_min at
    // payload 20 .. scan_time at payload 36, i.e. message byte 40, where
    // the 40 bytes kept end.
    let cause = std::error::Error::source(&err).expect("the CDR error underneath");
    assert_eq!(
        format!("{err}: {cause}"),
        "/scan message 1 (log time 2000000000 ns): CDR ended at byte 40 reading float32 scan_time"
    );
    assert!(!bag.next_scan(&mut scan).unwrap());
}
