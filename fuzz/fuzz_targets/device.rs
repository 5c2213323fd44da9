//! Arbitrary host bytes at arbitrary times into the device model: no
//! panic, and every whole telegram it sends is a reply this crate knows
//! (a request cuts the one being sent short, so stumps are allowed).
#![no_main]

use libfuzzer_sys::fuzz_target;
use lms200::{Decoder, Device, DeviceSettings, DeviceTiming, Event, Response};

fuzz_target!(|data: &[u8]| {
    let mut device = Device::new(DeviceSettings::default(), DeviceTiming::default(), 0.0);
    let mut decoder = Decoder::new(0x80);
    let mut t = 0.0;
    let mut out = Vec::new();
    for piece in data.chunks(9) {
        let (&gap, bytes) = match piece.split_first() {
            Some(x) => x,
            None => continue,
        };
        t += f64::from(gap) * 1e-4;
        device.receive(t, bytes);
        for _ in 0..20 {
            t += 1e-3;
            device.transmit(t, &mut out);
        }
    }
    decoder.push(&out);
    decoder.line_silent();
    for event in decoder.drain() {
        if let Event::Telegram(telegram) = event {
            Response::parse(&telegram.payload).expect("a reply this crate knows");
        }
    }
});
