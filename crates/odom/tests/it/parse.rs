//! The line parser on arbitrary input: it never panics, and what it writes
//! it reads back.

use odom::{OdomSample, parse_line};
use proptest::prelude::*;
use scan::Pose2;

proptest! {
    #[test]
    fn never_panics_on_any_text(line in ".{0,200}") {
        let _ = parse_line(&line);
    }

    #[test]
    fn never_panics_on_near_misses(
        t in prop_oneof![Just("1.5".to_string()), Just("NaN".into()), Just("null".into()), Just("\"x\"".into()), Just("1e400".into())],
        x in prop_oneof![Just("0".to_string()), Just("Infinity".into()), Just("-Infinity".into()), Just("[1]".into())],
        tail in prop_oneof![Just("}".to_string()), Just("".into()), Just(", \"yaw_deg\": 1}".into())],
    ) {
        let line = format!("{{\"t_s\": {t}, \"x_m\": {x}, \"y_m\": 0{tail}");
        let _ = parse_line(&line);
    }

    #[test]
    fn what_it_writes_it_reads(t in 0.0f64..2e9, x in -1e4f64..1e4, y in -1e4f64..1e4, yaw in -3.0f64..3.0) {
        let s = OdomSample::new(t, Pose2::new(x, y, yaw));
        let back = parse_line(&s.to_line()).unwrap();
        prop_assert!((back.t_s - t).abs() <= 1e-6);
        prop_assert!((back.pose.x - x).abs() <= 1e-6);
        prop_assert!((back.pose.y - y).abs() <= 1e-6);
        prop_assert!((back.pose.yaw - yaw).abs() <= 1e-7);
    }
}
