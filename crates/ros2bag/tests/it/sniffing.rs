//! Telling a ROS 2 recording from this project's protobuf ones.

use ros2bag::is_ros2_mcap;

use crate::common::*;

#[test]
fn ros2_bags_are_told_from_protobuf_recordings() {
    let dir = temp_dir("sniff");
    let bare = write_bare(
        &dir,
        "ros.mcap",
        vec![scan_msg("/scan", &ScanMsg::lms200(1.0))],
    );
    assert!(is_ros2_mcap(&bare));

    let folder = temp_dir("sniff-folder");
    write_folder(
        &folder,
        vec![("f_0.mcap", vec![scan_msg("/scan", &ScanMsg::lms200(1.0))])],
    );
    assert!(is_ros2_mcap(&folder));

    let protobuf = Msg {
        topic: "/lms200/scan".into(),
        schema: "foxglove.LaserScan",
        encoding: "protobuf",
        t_s: 1.0,
        data: vec![8, 1],
    };
    let own = write_bare(&dir, "own.mcap", vec![protobuf]);
    assert!(!is_ros2_mcap(&own));

    let text = dir.join("log.txt");
    std::fs::write(&text, "not mcap").unwrap();
    assert!(!is_ros2_mcap(&text));
}
