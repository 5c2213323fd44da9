//! A bag cut short (the scans before the cut, then the error), and a bag
//! folder whose metadata points outside it.

use ros2bag::{BagError, BagOptions, Ros2Bag};
use scan::{Scan, ScanSource, Units, Variant};

use crate::common::*;

#[test]
fn a_file_cut_at_70_percent_delivers_scans_then_names_the_offset() {
    let dir = temp_dir("cut");
    let mut messages: Vec<Msg> = (0..40)
        .map(|k| scan_msg("/scan", &ScanMsg::lms200(0.1 * f64::from(k))))
        .collect();
    messages.extend((0..=200).map(|j| {
        let t = f64::from(j) * 0.02;
        ros(
            "/odom",
            "nav_msgs/msg/Odometry",
            t,
            odometry(t, "odom", "base_link", t, 0.0, 0.0),
        )
    }));
    let bytes = mcap_bytes(messages, 4096);
    let cut = bytes.len() * 7 / 10;
    let path = dir.join("cut.mcap");
    std::fs::write(&path, &bytes[..cut]).unwrap();

    let mut bag = Ros2Bag::open(&path, &BagOptions::default()).unwrap();
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Cm);
    let mut delivered = 0;
    let err = loop {
        match bag.next_scan(&mut scan) {
            Ok(true) => delivered += 1,
            Ok(false) => panic!("the cut file ended without an error"),
            Err(e) => break e,
        }
    };
    assert!(delivered > 0 && delivered < 40, "{delivered}");
    let BagError::Mcap { offset, .. } = &err else {
        panic!("{err}");
    };
    let offset = offset.unwrap();
    assert!(offset < cut as u64, "{offset} vs {cut}");
    assert!(
        err.to_string().contains(&format!("at byte {offset}")),
        "{err}"
    );
    // The stream has ended.
    assert!(!bag.next_scan(&mut scan).unwrap());
}

#[test]
fn a_file_that_is_not_mcap_is_refused() {
    let dir = temp_dir("not-mcap");
    let path = dir.join("scan.mcap");
    std::fs::write(&path, "FLASER 3 1 2 3\n").unwrap();
    let err = Ros2Bag::open(&path, &BagOptions::default()).unwrap_err();
    assert!(matches!(err, BagError::NotMcap { .. }), "{err}");
    let err = Ros2Bag::open(dir.join("absent"), &BagOptions::default()).unwrap_err();
    assert!(matches!(err, BagError::Io { .. }), "{err}");
}

#[test]
fn a_metadata_file_listing_files_outside_its_folder_is_refused() {
    for listed in ["../elsewhere.mcap", "/etc/passwd", "sub/../../x.mcap"] {
        let dir = temp_dir("outside");
        std::fs::write(
            dir.join("metadata.yaml"),
            format!("rosbag2_bagfile_information:\n  relative_file_paths:\n    - {listed}\n"),
        )
        .unwrap();
        let err = Ros2Bag::open(&dir, &BagOptions::default()).expect_err("refused");
        assert!(
            matches!(err, BagError::OutsideBag { .. }),
            "{listed}: {err}"
        );
        assert!(err.to_string().contains(listed), "{err}");
    }
}
