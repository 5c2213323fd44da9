//! A robot driving along x at 1 m/s, posed by odometry and by /tf.

use ros2bag::{BagOptions, PoseSourceKind, Ros2Bag};
use scan::{Scan, ScanSource, Variant};

use crate::common::*;

const X0: f64 = 2.0;
const Y0: f64 = 1.0;

/// The scans' stamps: 0.1 s apart from 0.1 s.
fn scan_times() -> Vec<f64> {
    (0..10).map(|k| 0.1 + 0.1 * k as f64).collect()
}

fn scans() -> Vec<Msg> {
    scan_times()
        .into_iter()
        .map(|t| scan_msg("/scan", &ScanMsg::lms200(t)))
        .collect()
}

/// 50 Hz over 0..1.2 s.
fn pose_times() -> Vec<f64> {
    (0..=60).map(|j| j as f64 * 0.02).collect()
}

fn odometry_msgs() -> Vec<Msg> {
    pose_times()
        .into_iter()
        .map(|t| {
            let data = odometry(t, "odom", "base_link", X0 + t, Y0, 0.0);
            ros("/odom", "nav_msgs/msg/Odometry", t, data)
        })
        .collect()
}

fn tf_msgs() -> Vec<Msg> {
    let mut out: Vec<Msg> = pose_times()
        .into_iter()
        .map(|t| {
            let tf = Tf {
                t_s: t,
                parent: "odom",
                child: "base_link",
                xyz: [X0 + t, Y0, 0.0],
                q: yaw_q(0.0),
            };
            ros("/tf", "tf2_msgs/msg/TFMessage", t, tf_message(&[tf]))
        })
        .collect();
    out.push(ros(
        "/tf_static",
        "tf2_msgs/msg/TFMessage",
        0.0,
        tf_message(&[laser_pitched_down_10_deg()]),
    ));
    out
}

/// base_link → laser: 0.2 m ahead, 0.5 m up, pitched +10° about +y.
///
/// Worked example of the sign: the quaternion (0, sin 5°, 0, cos 5°)
/// rotates the laser's x axis (1, 0, 0) to (1 − 2 sin²5°, 0, −2 sin 5° cos
/// 5°) = (cos 10°, 0, −sin 10°): z is negative, so the laser looks down
/// by 10°, which is a tilt of +10° in this project's convention.
fn laser_pitched_down_10_deg() -> Tf<'static> {
    let half = 5f64.to_radians();
    Tf {
        t_s: 0.0,
        parent: "base_link",
        child: "laser",
        xyz: [0.2, 0.0, 0.5],
        q: [0.0, half.sin(), 0.0, half.cos()],
    }
}

#[test]
fn the_worked_example_pitch_looks_down() {
    let [x, y, z, w] = laser_pitched_down_10_deg().q;
    let rotated_x = (
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y + z * w),
        2.0 * (x * z - y * w),
    );
    let ten = 10f64.to_radians();
    assert!((rotated_x.0 - ten.cos()).abs() < 1e-12);
    assert!((rotated_x.2 + ten.sin()).abs() < 1e-12);
}

/// Every scan's motion is the drive's pose at its first and last beam.
fn check_drive(bag: &mut Ros2Bag) {
    assert_eq!(bag.format().0, Variant::FOV180_RES1);
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, scan::Units::Cm);
    let mut n = 0;
    for (k, t) in scan_times().into_iter().enumerate() {
        assert!(bag.next_scan(&mut scan).unwrap(), "scan {k}");
        let stamp = stamp_s(t);
        let last = stamp + 180.0 * f64::from(1e-4f32);
        assert_eq!(scan.index, k as u64);
        assert!((scan.t_s - stamp).abs() < 1e-12);
        assert_eq!(scan.beams.len(), 181);
        let m = scan.motion;
        assert!((m.start.t_s - stamp).abs() < 1e-12);
        assert!((m.end.t_s - last).abs() < 1e-12);
        assert!((m.start.pose.x - (X0 + stamp)).abs() < 1e-9, "{m:?}");
        assert!((m.end.pose.x - (X0 + last)).abs() < 1e-9, "{m:?}");
        assert!((m.start.pose.y - Y0).abs() < 1e-9 && (m.end.pose.y - Y0).abs() < 1e-9);
        assert!(m.start.pose.yaw.abs() < 1e-9 && m.end.pose.yaw.abs() < 1e-9);
        assert!(scan.truth.is_empty());
        n += 1;
    }
    assert!(!bag.next_scan(&mut scan).unwrap());
    assert_eq!(n, 10);
    assert_eq!(bag.poses_extrapolated(), 0);
    assert_eq!(bag.time_steps_back(), 0);
}

#[test]
fn a_drive_posed_by_odometry() {
    let dir = temp_dir("odometry");
    let mut messages = scans();
    messages.extend(odometry_msgs());
    let path = write_bare(&dir, "drive.mcap", messages);
    let mut bag = Ros2Bag::open(&path, &BagOptions::default()).unwrap();
    assert_eq!(
        bag.pose_source(),
        &PoseSourceKind::Odometry {
            topic: "/odom".into()
        }
    );
    assert_eq!(bag.fixed_frame(), "odom");
    assert_eq!(bag.mount(), None);
    check_drive(&mut bag);
}

#[test]
fn a_drive_posed_by_tf_with_the_mount_from_tf_static() {
    let dir = temp_dir("tf");
    let mut messages = scans();
    messages.extend(tf_msgs());
    let path = write_bare(&dir, "drive.mcap", messages);
    let mut bag = Ros2Bag::open(&path, &BagOptions::default()).unwrap();
    assert_eq!(bag.pose_source(), &PoseSourceKind::Tf);
    assert_eq!(bag.fixed_frame(), "odom");
    assert_eq!(bag.laser_frame(), "laser");
    let mount = bag.mount().unwrap();
    assert!((mount.forward_m - 0.2).abs() < 1e-9);
    assert!(mount.lateral_m.abs() < 1e-9);
    assert!((mount.height_m - 0.5).abs() < 1e-9);
    assert!((mount.tilt_rad - 10f64.to_radians()).abs() < 1e-9);
    assert!(mount.roll_rad.abs() < 1e-9 && mount.yaw_rad.abs() < 1e-9);
    check_drive(&mut bag);
}

#[test]
fn a_folder_bag_is_read_in_the_order_its_metadata_lists() {
    let dir = temp_dir("folder");
    let (early, late): (Vec<Msg>, Vec<Msg>) = scans()
        .into_iter()
        .chain(odometry_msgs())
        .partition(|m| m.t_s < 0.55);
    // Sorted by name, late_0 would come before early_1: the metadata says
    // otherwise.
    let path = write_folder(&dir, vec![("early_1.mcap", early), ("late_0.mcap", late)]);
    let mut bag = Ros2Bag::open(&path, &BagOptions::default()).unwrap();
    assert_eq!(bag.files().len(), 2);
    assert!(bag.files()[0].ends_with("early_1.mcap"));
    check_drive(&mut bag);
}

#[test]
fn scans_outside_the_poses_take_the_nearest_and_are_counted() {
    let dir = temp_dir("extrapolated");
    let mut messages = scans();
    messages.extend(odometry_msgs().into_iter().filter(|m| m.t_s <= 0.5));
    let path = write_bare(&dir, "drive.mcap", messages);
    let mut bag = Ros2Bag::open(&path, &BagOptions::default()).unwrap();
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, scan::Units::Cm);
    let mut last = None;
    while bag.next_scan(&mut scan).unwrap() {
        last = Some(scan.motion);
    }
    // Scans at 0.5 (its last beam after 0.5) .. 1.0: six.
    assert_eq!(bag.poses_extrapolated(), 6);
    let last = last.unwrap();
    assert!((last.start.pose.x - (X0 + 0.5)).abs() < 1e-12);
    assert!((last.end.pose.x - (X0 + 0.5)).abs() < 1e-12);
}
