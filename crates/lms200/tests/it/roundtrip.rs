//! Encode/decode round trips, as property tests.

use lms200::{
    Baud, CONFIG_LEN, Config, Decoder, ErrorEntry, Event, MeasuredValues, MeasuringMode,
    ModeCommand, OperatingMode, Reassembler, Reply, Request, Response, STATUS_LEN, ScanHeader,
    StatusReport, Telegram, ValuesRequest, fill_scan,
};
use proptest::collection::vec;
use proptest::prelude::*;
use scan::{Beam, Reading, Scan, Units, Variant};

fn baud() -> impl Strategy<Value = Baud> {
    prop::sample::select(Baud::PROBE_ORDER.to_vec())
}

fn units() -> impl Strategy<Value = Units> {
    prop::sample::select(vec![Units::Mm, Units::Cm])
}

fn variant() -> impl Strategy<Value = Variant> {
    prop::sample::select(Variant::ALL.to_vec())
}

fn config() -> impl Strategy<Value = Config> {
    prop::array::uniform32(any::<u8>()).prop_flat_map(|head| {
        (Just(head), any::<[u8; 2]>()).prop_map(|(head, tail)| {
            let mut bytes = [0u8; CONFIG_LEN];
            bytes[..32].copy_from_slice(&head);
            bytes[32..].copy_from_slice(&tail);
            Config::from_bytes(bytes)
        })
    })
}

/// 0x20 sub-codes that are neither installation, a modelled mode nor a rate.
fn other_mode_code() -> impl Strategy<Value = u8> {
    any::<u8>().prop_filter("modelled sub-code", |c| {
        !OperatingMode::is_known_code(*c) && Baud::from_mode_code(*c).is_none()
    })
}

/// The mean-value and subrange modes with any parameters (the request
/// carries them whether or not a device would accept them).
fn stream_with_parameters() -> impl Strategy<Value = OperatingMode> {
    (any::<u8>(), any::<u16>(), any::<u16>()).prop_flat_map(|(scans, first, last)| {
        prop::sample::select(vec![
            OperatingMode::StreamMean { scans },
            OperatingMode::StreamSubrange { first, last },
            OperatingMode::StreamMeanSubrange { scans, first, last },
        ])
    })
}

fn request() -> impl Strategy<Value = Request> {
    prop_oneof![
        Just(Request::Reset),
        any::<[u8; 8]>()
            .prop_map(|password| Request::OperatingMode(ModeCommand::Installation { password })),
        prop::sample::select(vec![
            OperatingMode::StreamAll,
            OperatingMode::OnRequest,
            OperatingMode::StreamPartial
        ])
        .prop_map(Request::mode),
        stream_with_parameters().prop_map(Request::mode),
        baud().prop_map(Request::baud),
        (other_mode_code(), vec(any::<u8>(), 0..6))
            .prop_map(|(code, params)| Request::OperatingMode(ModeCommand::Other { code, params })),
        prop::sample::select(vec![ValuesRequest::FullScan, ValuesRequest::PartialScan])
            .prop_map(Request::MeasuredValues),
        Just(Request::Status),
        Just(Request::Errors),
        Just(Request::Type),
        (any::<u16>(), any::<u16>()).prop_map(|(fov_deg, resolution_cdeg)| Request::Variant {
            fov_deg,
            resolution_cdeg
        }),
        Just(Request::ReadConfig),
        config().prop_map(Request::WriteConfig),
    ]
}

/// Measured values of up to `max_words` words.
fn measured_values(max_words: usize) -> impl Strategy<Value = MeasuredValues> {
    (
        units(),
        prop::option::of(0u8..4),
        vec(any::<u16>(), 0..=max_words),
        prop::option::of((any::<u8>(), prop::option::of(any::<u8>()))),
    )
        .prop_map(|(units, partial, words, indices)| MeasuredValues {
            units,
            partial,
            words,
            scan_index: indices.map(|(s, _)| s),
            telegram_index: indices.and_then(|(_, t)| t),
        })
}

fn ascii() -> impl Strategy<Value = String> {
    "[ -~]{0,40}"
}

fn reply() -> impl Strategy<Value = Reply> {
    prop_oneof![
        ascii().prop_map(Reply::PowerOn),
        Just(Reply::ResetAck),
        Just(Reply::NotAllowed),
        any::<bool>().prop_map(|accepted| Reply::Mode { accepted }),
        measured_values(401).prop_map(Reply::MeasuredValues),
        // A B7's mean count and subrange take five bytes more than a B0's:
        // with 401 words and both indices it would pass the 812-byte cap.
        (stream_with_parameters(), measured_values(400))
            .prop_map(|(mode, values)| Reply::stream_values(mode, values).unwrap()),
        vec(any::<u8>(), STATUS_LEN)
            .prop_map(|b| Reply::Status(Box::new(StatusReport::from_slice(&b).unwrap()))),
        vec((any::<u8>(), any::<u8>()), 0..10).prop_map(|pairs| Reply::Errors(
            pairs
                .into_iter()
                .map(|(kind, number)| ErrorEntry { kind, number })
                .collect()
        )),
        ascii().prop_map(Reply::Type),
        (any::<bool>(), any::<u16>(), any::<u16>()).prop_map(|(accepted, fov_deg, r)| {
            Reply::Variant {
                accepted,
                fov_deg,
                resolution_cdeg: r,
            }
        }),
        config().prop_map(Reply::Config),
        (any::<bool>(), config())
            .prop_map(|(accepted, config)| Reply::ConfigWritten { accepted, config }),
    ]
}

/// A reading as a source would give it: ranges finer than a millimetre.
fn reading() -> impl Strategy<Value = Reading> {
    prop_oneof![
        8 => (0.0f64..90.0).prop_map(Reading::Range),
        1 => Just(Reading::NoEcho),
        1 => Just(Reading::Dazzled),
        1 => Just(Reading::Invalid),
    ]
}

fn source_scan() -> impl Strategy<Value = Scan> {
    variant().prop_flat_map(|v| {
        vec(reading(), v.values()).prop_map(move |readings| {
            let mut scan = Scan::with_variant(v, Units::Mm);
            scan.beams = readings
                .into_iter()
                .enumerate()
                .map(|(i, reading)| Beam {
                    angle_rad: v.angle_rad(i),
                    t_s: v.beam_time_offset_s(i),
                    reading,
                })
                .collect();
            scan
        })
    })
}

/// What the device should send for a source reading: quantised to the units.
fn quantised(mode: MeasuringMode, units: Units, reading: Reading) -> Reading {
    match reading {
        Reading::Range(r) => match mode.code_of(units, r) {
            Some(code) => Reading::Range(f64::from(code) / units.steps_per_m()),
            None => Reading::NoEcho,
        },
        other => other,
    }
}

proptest! {
    #[test]
    fn requests_round_trip(request in request()) {
        let bytes = request.to_bytes().unwrap();
        let telegram = Telegram::parse(&bytes).unwrap();
        prop_assert_eq!(Request::parse(&telegram.payload).unwrap(), request);
    }

    #[test]
    fn replies_round_trip(reply in reply(), status in any::<u8>(), address in 0u8..0x80) {
        let response = Response { reply, status };
        let mut bytes = Vec::new();
        response.encode(address, &mut bytes).unwrap();
        prop_assert_eq!(bytes[1], address | 0x80);
        prop_assert_eq!(Response::parse_frame(&bytes).unwrap(), response);
    }

    #[test]
    fn value_words_round_trip(mode in 0u8..=6, units in units(), reading in reading()) {
        let mode = MeasuringMode::from_code(mode).unwrap();
        let word = mode.encode(units, reading);
        prop_assert_eq!(mode.decode(units, word), quantised(mode, units, reading));
        // A decoded reading encodes back to the same word.
        prop_assert_eq!(mode.encode(units, mode.decode(units, word)), word);
    }

    #[test]
    fn scans_survive_a_b0_telegram(scan in source_scan(), units in units(), t_s in 0.0f64..1e5) {
        let v = scan.variant;
        let mode = MeasuringMode::DEFAULT;
        let values = MeasuredValues::from_scan(&scan, v, None, mode, units);
        let mut bytes = Vec::new();
        Response::ok(Reply::MeasuredValues(values)).encode(0, &mut bytes).unwrap();
        let Reply::MeasuredValues(back) = Response::parse_frame(&bytes).unwrap().reply else {
            panic!("not B0");
        };
        let mut out = Scan::with_variant(v, units);
        let header = ScanHeader { index: 7, variant: v, units, t_s };
        fill_scan(&mut out, header, mode, &back.words).unwrap();
        prop_assert_eq!(out.beams.len(), v.values());
        for (i, (got, src)) in out.beams.iter().zip(&scan.beams).enumerate() {
            prop_assert_eq!(got.reading, quantised(mode, units, src.reading));
            prop_assert!((got.angle_rad - v.angle_rad(i)).abs() < 1e-12);
            prop_assert!((got.t_s - t_s - v.beam_time_offset_s(i)).abs() < 1e-9);
        }
    }

    #[test]
    fn partial_scans_reassemble(scan in source_scan(), units in units()) {
        let v = scan.variant;
        let mode = MeasuringMode::DEFAULT;
        let full = MeasuredValues::from_scan(&scan, v, None, mode, units);
        let mut r = Reassembler::new(v, units);
        let turns = v.resolution().turns();
        let mut result = None;
        for turn in 0..turns {
            let part = MeasuredValues::from_scan(&scan, v, Some(turn), mode, units);
            prop_assert_eq!(part.partial, Some(v.partial_scan_index(turn)));
            result = r.push(&part, turn).unwrap();
            prop_assert_eq!(result.is_some(), turn + 1 == turns);
        }
        let (words, first) = result.unwrap();
        prop_assert_eq!(first, 0);
        prop_assert_eq!(words, full.words);
    }

    #[test]
    fn chunking_does_not_matter(
        replies in vec(reply(), 1..8),
        cuts in vec(any::<prop::sample::Index>(), 0..20),
    ) {
        let mut stream = Vec::new();
        for reply in &replies {
            Response::ok(reply.clone()).encode(0, &mut stream).unwrap();
        }
        let mut cuts: Vec<usize> = cuts.iter().map(|i| i.index(stream.len() + 1)).collect();
        cuts.push(0);
        cuts.push(stream.len());
        cuts.sort_unstable();
        let mut decoder = Decoder::new(0x80);
        let mut got = Vec::new();
        for w in cuts.windows(2) {
            decoder.push(&stream[w[0]..w[1]]);
            got.extend(decoder.drain());
        }
        let got: Vec<Reply> = got
            .into_iter()
            .map(|e| match e {
                Event::Telegram(t) => Response::parse(&t.payload).unwrap().reply,
                other => panic!("unexpected {other:?}"),
            })
            .collect();
        prop_assert_eq!(got, replies);
    }
}
