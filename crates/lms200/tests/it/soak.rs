//! Corruption soak over the streaming decoder: random bit flips, dropped
//! and inserted bytes, truncated telegrams and garbage between them. Every
//! intact telegram must come out, in order. A damaged telegram can pass
//! only where SICK's 16-bit checksum cannot see the damage (two flipped
//! bits on one diagonal, see `crc_blind_spot`, or a 1-in-65 536 collision):
//! such frames are valid for any receiver. They are counted and bounded.

use draw::Key;
use lms200::{
    Decoder, ErrorEntry, Event, MeasuredValues, Reply, Response, STATUS_LEN, StatusReport, Telegram,
};
use scan::Units;

/// A counter-based draw of (seed, item, purpose).
fn draw(seed: u64, item: u64, purpose: u64) -> u64 {
    Key::new(seed, (item, 0), purpose).bits(0)
}

fn below(seed: u64, item: u64, purpose: u64, n: usize) -> usize {
    Key::new(seed, (item, 0), purpose).below(0, n as u64) as usize
}

/// A telegram a streaming LMS 200 would send: mostly scans, some replies.
fn telegram(seed: u64, k: u64) -> Vec<u8> {
    let reply = match below(seed, k, 1, 10) {
        0 => Reply::Mode { accepted: true },
        1 => Reply::Status(Box::new(
            StatusReport::from_slice(
                &(0..STATUS_LEN)
                    .map(|i| draw(seed, k, 100 + i as u64) as u8)
                    .collect::<Vec<_>>(),
            )
            .unwrap(),
        )),
        2 => Reply::Errors(vec![ErrorEntry { kind: 2, number: 5 }]),
        _ => {
            let count = [181, 361, 401][below(seed, k, 2, 3)];
            // Ranges of a room, 0.3 m to 8 m, in mm: their bytes hold 0x02s.
            let words = (0..count)
                .map(|i| (300 + draw(seed, k, 1000 + i) % 7700) as u16)
                .collect();
            Reply::MeasuredValues(MeasuredValues {
                units: Units::Mm,
                partial: None,
                words,
                scan_index: None,
                telegram_index: None,
            })
        }
    };
    Response::ok(reply).telegram(0).to_bytes().unwrap()
}

/// Damages `bytes` in one of five ways; returns a description.
fn corrupt(seed: u64, k: u64, bytes: &mut Vec<u8>) -> &'static str {
    let at = below(seed, k, 20, bytes.len());
    match below(seed, k, 21, 5) {
        0 => {
            let flips = 1 + below(seed, k, 22, 3);
            for f in 0..flips {
                let i = below(seed, k, 30 + f as u64, bytes.len());
                bytes[i] ^= 1 << below(seed, k, 40 + f as u64, 8);
            }
            "bit flips"
        }
        1 => {
            bytes.remove(at);
            "dropped byte"
        }
        2 => {
            bytes.insert(at, draw(seed, k, 23) as u8);
            "inserted byte"
        }
        3 => {
            bytes.truncate(at.max(1));
            "truncated"
        }
        _ => {
            let i = below(seed, k, 24, bytes.len());
            bytes[i] = bytes[i].wrapping_add(1 + below(seed, k, 25, 255) as u8);
            "changed byte"
        }
    }
}

/// Runs one soak; returns (corrupted telegrams, corrupted telegrams accepted).
fn soak(seed: u64, telegrams: u64) -> (u64, u64) {
    let mut stream = Vec::new();
    let mut intact = Vec::new();
    let mut damaged: Vec<(usize, usize)> = Vec::new();
    for k in 0..telegrams {
        let mut bytes = telegram(seed, k);
        let original = bytes.clone();
        if below(seed, k, 10, 4) == 0 {
            corrupt(seed, k, &mut bytes);
        }
        if below(seed, k, 11, 8) == 0 {
            let garbage = below(seed, k, 12, 40);
            stream.extend((0..garbage).map(|g| draw(seed, k, 500 + g as u64) as u8));
        }
        // A byte inserted before the STX, two flips of one bit, or a dropped
        // STX where the byte before happens to be 0x02 leave the telegram
        // whole on the line: it must then be recovered like any other.
        let before = stream.len().saturating_sub(1);
        stream.extend_from_slice(&bytes);
        if stream[before..]
            .windows(original.len())
            .any(|w| w == original)
        {
            intact.push(Telegram::parse(&original).unwrap());
        } else {
            damaged.push((before + 1, stream.len()));
        }
    }
    let mut decoder = Decoder::new(0x80);
    let mut got = Vec::new();
    let mut pos = 0;
    let mut chunk = 0;
    while pos < stream.len() {
        let n = (1 + below(seed, chunk, 13, 1500)).min(stream.len() - pos);
        decoder.push(&stream[pos..pos + n]);
        pos += n;
        chunk += 1;
        got.extend(decoder.drain().filter_map(|e| match e {
            Event::Telegram(t) => Some(t),
            _ => None,
        }));
    }
    decoder.line_silent();
    got.extend(decoder.drain().filter_map(|e| match e {
        Event::Telegram(t) => Some(t),
        _ => None,
    }));
    // Every intact telegram, in order; anything else must be a frame whose
    // CRC happens to match, starting inside a damaged telegram. Such a false
    // frame may swallow the next telegram's STX, and with it that telegram.
    let mut next = 0;
    let mut accepted_damaged = 0;
    let mut after_false = false;
    for telegram in &got {
        if intact.get(next) == Some(telegram) {
            next += 1;
            after_false = false;
            continue;
        }
        if after_false && intact.get(next + 1) == Some(telegram) {
            next += 2;
            after_false = false;
            continue;
        }
        let bytes = telegram.to_bytes().unwrap();
        let inside_damage = stream
            .windows(bytes.len())
            .enumerate()
            .filter(|(_, w)| *w == bytes.as_slice())
            .any(|(at, _)| damaged.iter().any(|&(a, b)| (a..b).contains(&at)));
        assert!(
            inside_damage,
            "seed {seed}: a {}-byte telegram is neither intact nor in a damaged one",
            bytes.len()
        );
        accepted_damaged += 1;
        after_false = true;
    }
    assert_eq!(next, intact.len(), "seed {seed}: intact telegrams lost");
    assert!(
        damaged.len() as u64 > telegrams / 5,
        "the soak corrupted too little"
    );
    let stats = decoder.stats();
    assert_eq!(stats.bytes, stream.len() as u64);
    assert_eq!(decoder.pending_len(), 0);
    (damaged.len() as u64, accepted_damaged)
}

/// SICK's checksum shifts once per byte, so flipping bit `j` of byte `k`
/// has the same effect as flipping bit `j + 1` of byte `k + 1`: two such
/// flips cancel. No receiver can see them; odd numbers of flipped bits and
/// any change confined to one byte it always sees.
#[test]
fn crc_blind_spot() {
    let original = telegram(7, 3);
    for k in 4..original.len() - 4 {
        for j in 0..7 {
            let mut twice = original.clone();
            twice[k] ^= 1 << j;
            twice[k + 1] ^= 1 << (j + 1);
            let body = twice.len() - 2;
            assert_eq!(
                lms200::crc16(&twice[..body]),
                lms200::crc16(&original[..body])
            );
            let mut once = original.clone();
            once[k] ^= 1 << j;
            assert!(Telegram::parse(&once).is_err());
            let mut byte = original.clone();
            byte[k] ^= 0xA5;
            assert!(Telegram::parse(&byte).is_err());
        }
    }
}

#[test]
fn intact_telegrams_come_through_and_only_crc_collisions_pass() {
    // 80 000 telegrams (about 50 MB, 20 000 of them damaged): twenty
    // minutes of a 500 kBd stream.
    for seed in 1..=16 {
        soak(seed, 5000);
    }
}

#[test]
fn a_megabyte_of_garbage_yields_no_telegram() {
    let garbage: Vec<u8> = (0..1 << 20).map(|i| draw(99, i, 0) as u8).collect();
    let mut decoder = Decoder::new(0x80);
    for chunk in garbage.chunks(777) {
        decoder.push(chunk);
    }
    decoder.line_silent();
    assert_eq!(decoder.stats().telegrams, 0);
    assert!(decoder.drain().all(|e| !matches!(e, Event::Telegram(_))));
}
