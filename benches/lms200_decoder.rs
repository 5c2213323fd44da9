//! Decoder throughput over a realistic LMS 200 byte stream: 500 kBd of
//! 180°/0.5° scans in mm with the odd ACK, A0 reply, truncated scan and
//! burst of garbage, pushed in 4 KiB reads.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use lms200::{Decoder, Event, MeasuredValues, Reply, Response};
use scan::Units;

fn stream() -> Vec<u8> {
    let mut out = Vec::new();
    for k in 0..400u32 {
        let words = (0..361u32)
            .map(|i| (500 + (i * 37 + k * 101) % 7500) as u16)
            .collect();
        let values = MeasuredValues {
            units: Units::Mm,
            partial: None,
            words,
            scan_index: None,
            telegram_index: None,
        };
        let mut telegram = Vec::new();
        Response::ok(Reply::MeasuredValues(values))
            .encode(0, &mut telegram)
            .unwrap();
        match k % 50 {
            7 => telegram.truncate(300),
            13 => out.extend_from_slice(&[0x55, 0x02, 0x80, 0xFF, 0xFF, 0x13]),
            29 => {
                out.push(0x06);
                Response::ok(Reply::Mode { accepted: true })
                    .encode(0, &mut out)
                    .unwrap();
            }
            _ => {}
        }
        out.extend_from_slice(&telegram);
    }
    out
}

fn decode(c: &mut Criterion) {
    let bytes = stream();
    let mut group = c.benchmark_group("lms200_decoder");
    group.throughput(Throughput::Bytes(bytes.len() as u64));
    group.bench_function("stream_4k_reads", |b| {
        b.iter(|| {
            let mut decoder = Decoder::new(0x80);
            let mut telegrams = 0;
            for chunk in bytes.chunks(4096) {
                decoder.push(black_box(chunk));
                telegrams += decoder
                    .drain()
                    .filter(|e| matches!(e, Event::Telegram(_)))
                    .count();
            }
            black_box(telegrams)
        });
    });
    group.finish();
}

criterion_group!(benches, decode);
criterion_main!(benches);
