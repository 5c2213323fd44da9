//! Arbitrary bytes in arbitrary chunks through the host decoder and the
//! reply parsers: no panic, and every telegram it yields is a well-formed
//! frame with a good CRC whose measured values (if any) fill a scan or are
//! refused with an error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lms200::{
    Decoder, Event, MeasuringMode, Reply, Response, ScanHeader, Telegram, fill_scan,
    variant_for_count,
};
use scan::{Scan, Units, Variant};

fuzz_target!(|data: &[u8]| {
    let Some((&split, bytes)) = data.split_first() else {
        return;
    };
    let chunk = usize::from(split).max(1);
    let mut decoder = Decoder::new(0x80);
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    for (n, piece) in bytes.chunks(chunk).enumerate() {
        decoder.push(piece);
        if n % 7 == 6 {
            decoder.line_silent();
        }
        while let Some(event) = decoder.next_event() {
            let Event::Telegram(telegram) = event else {
                continue;
            };
            let framed = telegram.to_bytes().expect("a decoded telegram re-encodes");
            assert_eq!(Telegram::parse(&framed).expect("and parses"), telegram);
            if let Ok(Response {
                reply: Reply::MeasuredValues(values),
                ..
            }) = Response::parse(&telegram.payload)
            {
                if let Some(variant) = variant_for_count(values.words.len()) {
                    let header = ScanHeader {
                        index: 0,
                        variant,
                        units: values.units,
                        t_s: 0.0,
                    };
                    fill_scan(&mut scan, header, MeasuringMode::DEFAULT, &values.words)
                        .expect("a full scan of its variant");
                }
            }
        }
    }
    decoder.line_silent();
    assert_eq!(decoder.pending_len(), 0);
});
