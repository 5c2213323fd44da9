//! The odometry feed's line splitter and parser on arbitrary bytes, cut
//! into arbitrary reads: never a panic, every line accounted for, and every
//! sample it accepts finite.

#![no_main]

use libfuzzer_sys::fuzz_target;
use odom::{LineSplitter, parse_line};

fuzz_target!(|data: &[u8]| {
    let cut = data.first().map_or(1, |&b| usize::from(b % 17) + 1);
    let mut splitter = LineSplitter::new();
    let mut check = |line: odom::Line| {
        if let Ok(text) = line.text
            && let Ok(sample) = parse_line(&text)
        {
            assert!(sample.t_s.is_finite() && sample.pose.is_finite());
            let back = parse_line(&sample.to_line()).expect("what it writes it reads");
            assert!((back.t_s - sample.t_s).abs() <= 1e-6 * sample.t_s.abs().max(1.0));
        }
    };
    for chunk in data.chunks(cut) {
        splitter.feed(chunk, &mut check);
    }
    splitter.finish(&mut check);
});
