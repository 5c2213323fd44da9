//! Every test vector of LMS200.md, taken from SICK's telegram listing, and
//! the telegrams of the mean-value and subrange streams worked out here from
//! LMS200.md's table and sicktoolbox's layouts.

use lms200::{
    Baud, Decoder, Event, MeasuredValues, ModeCommand, OperatingMode, Reply, Request, Response,
    Telegram, ValuesRequest, crc16,
};
use scan::{Units, Variant};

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

/// `head` (STX to the last byte before the CRC) with the crate's CRC, low
/// byte first.
fn framed(head: &str) -> Vec<u8> {
    let mut bytes = hex(head);
    let crc = crc16(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    bytes
}

#[test]
fn the_mean_and_subrange_requests_are_laid_out_as_the_table_says() {
    // 20 26 0A, its CRC by LMS200.md's rule by hand: the register goes
    // 0002, 0204, 040B, 0B16, 160C, 0C3E, 3E76; sent 76 3E.
    assert_eq!(crc16(&hex("02 00 03 00 20 26 0A")), 0x3E76);
    let cases = [
        (
            OperatingMode::StreamMean { scans: 10 },
            hex("02 00 03 00 20 26 0A 76 3E"),
        ),
        // 1..181 as LMS200.md's example; one NN byte and little-endian
        // words, as sicktoolbox's _switchSickOperatingMode builds them.
        (
            OperatingMode::StreamSubrange {
                first: 1,
                last: 181,
            },
            framed("02 00 06 00 20 27 01 00 B5 00"),
        ),
        (
            OperatingMode::StreamMeanSubrange {
                scans: 250,
                first: 0x0102,
                last: 0x0169,
            },
            framed("02 00 07 00 20 28 FA 02 01 69 01"),
        ),
    ];
    for (mode, bytes) in cases {
        let request = Request::mode(mode);
        assert_eq!(request.to_bytes().unwrap(), bytes, "{mode}");
        let telegram = Telegram::parse(&bytes).unwrap();
        assert_eq!(Request::parse(&telegram.payload).unwrap(), request);
        assert_eq!(request.reply_code(), 0xA0, "acknowledged A0 like 20 24");
    }
}

fn values(words: Vec<u16>, indices: Option<(u8, u8)>) -> MeasuredValues {
    MeasuredValues {
        units: Units::Mm,
        partial: None,
        words,
        scan_index: indices.map(|(s, _)| s),
        telegram_index: indices.map(|(_, t)| t),
    }
}

#[test]
fn b6_b7_and_bf_telegrams_decode_byte_for_byte() {
    let cases = [
        // B6: NN 0A, count word 4001 (1 value, mm), 1000 mm (E8 03), scan
        // index 05, telegram index 07, status 10 (_parseSickScanProfileB6).
        (
            framed("02 80 09 00 B6 0A 01 40 E8 03 05 07 10"),
            Reply::MeanValues {
                scans: 10,
                values: values(vec![1000], Some((5, 7))),
            },
        ),
        // B7: SS 0002, EE 0003, count word 4002, 1234 mm, no echo (1FF7),
        // status 10 (_parseSickScanProfileB7).
        (
            framed("02 80 0C 00 B7 02 00 03 00 02 40 D2 04 F7 1F 10"),
            Reply::SubrangeValues {
                first: 2,
                last: 3,
                values: values(vec![1234, 0x1FF7], None),
            },
        ),
        // BF: NN 0A, SS 0005, EE 0006, count word 4002, 1000 and 1001 mm,
        // status 10 (_parseSickScanProfileBF).
        (
            framed("02 80 0D 00 BF 0A 05 00 06 00 02 40 E8 03 E9 03 10"),
            Reply::MeanSubrangeValues {
                scans: 10,
                first: 5,
                last: 6,
                values: values(vec![1000, 1001], None),
            },
        ),
    ];
    for (bytes, reply) in cases {
        let response = Response::parse_frame(&bytes).unwrap();
        assert_eq!(response, Response::ok(reply.clone()), "{bytes:02X?}");
        let mut out = Vec::new();
        Response::ok(reply).encode(0x00, &mut out).unwrap();
        assert_eq!(out, bytes, "and back");
    }
}

#[test]
fn a_b7_whose_count_disagrees_with_its_length_is_an_error() {
    // The count word says 3 values where 2 follow.
    let bytes = framed("02 80 0C 00 B7 02 00 03 00 03 40 D2 04 F7 1F 10");
    assert!(Response::parse_frame(&bytes).is_err());
    // A B6 too short for its NN.
    assert!(Response::parse_frame(&framed("02 80 01 00 B6")).is_err());
}
