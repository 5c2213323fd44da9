//! Every test vector of LMS200.md, taken from SICK's telegram listing.

use lms200::{
    Baud, Decoder, Event, ModeCommand, OperatingMode, Reply, Request, Response, Telegram,
    ValuesRequest, crc16,
};
use scan::Variant;

fn hex(s: &str) -> Vec<u8> {
    s.split_whitespace()
        .map(|b| u8::from_str_radix(b, 16).unwrap())
        .collect()
}

#[test]
fn crc_of_the_worked_example() {
    assert_eq!(crc16(&hex("02 00 01 00 31")), 0x1215);
}

/// (request, the Listing's telegram)
fn request_vectors() -> Vec<(Request, Vec<u8>)> {
    vec![
        (Request::Status, hex("02 00 01 00 31 15 12")),
        (Request::Type, hex("02 00 01 00 3A 1E 12")),
        (Request::Reset, hex("02 00 01 00 10 34 12")),
        (
            Request::installation(),
            hex("02 00 0A 00 20 00 53 49 43 4B 5F 4C 4D 53 BE C5"),
        ),
        (
            Request::mode(OperatingMode::StreamAll),
            hex("02 00 02 00 20 24 34 08"),
        ),
        (Request::baud(Baud::B500000), hex("02 00 02 00 20 48 58 08")),
        (
            Request::MeasuredValues(ValuesRequest::FullScan),
            hex("02 00 02 00 30 01 31 18"),
        ),
        (
            Request::set_variant(Variant::FOV180_RES05),
            hex("02 00 05 00 3B B4 00 32 00 3B 1F"),
        ),
    ]
}

#[test]
fn requests_encode_to_the_listings_bytes() {
    for (request, bytes) in request_vectors() {
        assert_eq!(request.to_bytes().unwrap(), bytes, "{request:?}");
    }
}

#[test]
fn the_listings_requests_parse_back() {
    for (request, bytes) in request_vectors() {
        let telegram = Telegram::parse(&bytes).unwrap();
        assert_eq!(telegram.address, 0x00);
        assert_eq!(Request::parse(&telegram.payload).unwrap(), request);
    }
}

#[test]
fn the_password_is_sick_lms() {
    let bytes = hex("02 00 0A 00 20 00 53 49 43 4B 5F 4C 4D 53 BE C5");
    let telegram = Telegram::parse(&bytes).unwrap();
    assert_eq!(
        Request::parse(&telegram.payload).unwrap(),
        Request::OperatingMode(ModeCommand::Installation {
            password: *b"SICK_LMS"
        })
    );
}

/// (reply, the Listing's telegram)
fn reply_vectors() -> Vec<(Reply, Vec<u8>)> {
    vec![
        (
            Reply::Mode { accepted: true },
            hex("02 80 03 00 A0 00 10 16 0A"),
        ),
        (
            Reply::Variant {
                accepted: true,
                fov_deg: 180,
                resolution_cdeg: 50,
            },
            hex("02 80 07 00 BB 01 B4 00 32 00 10 03 9D"),
        ),
        (Reply::ResetAck, hex("02 80 02 00 91 10 79 30")),
        (Reply::NotAllowed, hex("02 80 02 00 92 10 7F 33")),
    ]
}

#[test]
fn replies_encode_to_the_listings_bytes() {
    for (reply, bytes) in reply_vectors() {
        let mut out = Vec::new();
        Response::ok(reply.clone()).encode(0x00, &mut out).unwrap();
        assert_eq!(out, bytes, "{reply:?}");
    }
}

#[test]
fn the_listings_replies_parse_and_decode() {
    let mut decoder = Decoder::new(0x80);
    let mut stream = Vec::new();
    for (_, bytes) in reply_vectors() {
        stream.extend_from_slice(&bytes);
    }
    decoder.push(&stream);
    let parsed: Vec<Reply> = decoder
        .drain()
        .map(|e| match e {
            Event::Telegram(t) => Response::parse(&t.payload).unwrap().reply,
            other => panic!("unexpected {other:?}"),
        })
        .collect();
    let expected: Vec<Reply> = reply_vectors().into_iter().map(|(r, _)| r).collect();
    assert_eq!(parsed, expected);
}

#[test]
fn the_listings_typos_do_not_verify() {
    // Table 6-4 spells the password with B4 for 4B: its CRC cannot match
    // the correct telegram's.
    let typo = hex("02 00 0A 00 20 00 53 49 43 B4 5F 4C 4D 53 BE C5");
    assert!(Telegram::parse(&typo).is_err());
}
