//! Telling a CARMEN log from an MCAP recording by its first bytes.

use carmen::looks_like_carmen;

use crate::common::{excerpt_bytes, excerpt_text};

#[test]
fn the_excerpt_looks_like_carmen_gzipped_or_not() {
    assert!(looks_like_carmen(&excerpt_bytes()[..64]));
    assert!(looks_like_carmen(&excerpt_text().as_bytes()[..64]));
}

#[test]
fn mcap_does_not() {
    let mut mcap = b"\x89MCAP0\r\n".to_vec();
    mcap.extend_from_slice(&[0x01, 0x17, 0, 0, 0, 0, 0, 0, 0]);
    assert!(!looks_like_carmen(&mcap));
}

#[test]
fn message_words_start_a_log() {
    for word in [
        "PARAM",
        "ODOM",
        "FLASER",
        "ROBOTLASER1",
        "RAWLASER3",
        "SYNC",
        "TRUEPOS",
    ] {
        assert!(
            looks_like_carmen(format!("\n{word} 1 2 3\n").as_bytes()),
            "{word}"
        );
    }
    assert!(!looks_like_carmen(b"hello world\n"));
}
