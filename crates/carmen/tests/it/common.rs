//! Helpers shared by the tests.

use carmen::{CARMEN_UNITS, CarmenError, CarmenLog};
use scan::{Scan, ScanSource, Variant};

/// The real Radish excerpt shipped with the tests.
pub fn excerpt_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/aces-excerpt.log.gz")
}

/// The excerpt's bytes (gzip).
pub fn excerpt_bytes() -> Vec<u8> {
    std::fs::read(excerpt_path()).expect("the excerpt ships with the tests")
}

/// The excerpt decompressed by the standard decoder, independent of the reader.
pub fn excerpt_text() -> String {
    use std::io::Read;
    let bytes = excerpt_bytes();
    let mut text = String::new();
    flate2::read::GzDecoder::new(&bytes[..])
        .read_to_string(&mut text)
        .expect("the excerpt is whole");
    text
}

/// Every scan of `log` until its end or its first error.
pub fn read_all(log: &mut CarmenLog) -> (Vec<Scan>, Option<CarmenError>) {
    let mut scans = Vec::new();
    loop {
        let mut scan = Scan::with_variant(Variant::FOV180_RES1, CARMEN_UNITS);
        match log.next_scan(&mut scan) {
            Ok(true) => scans.push(scan),
            Ok(false) => return (scans, None),
            Err(e) => return (scans, Some(e)),
        }
    }
}

/// Every scan of a log given as text.
pub fn scans_of(text: &str) -> Vec<Scan> {
    let mut log = CarmenLog::from_reader("test.log", std::io::Cursor::new(text.to_string()))
        .expect("the log opens");
    let (scans, error) = read_all(&mut log);
    assert!(error.is_none(), "{error:?}");
    scans
}

/// The error a log given as text ends in, at opening or reading.
pub fn error_of(text: &str) -> String {
    match CarmenLog::from_reader("bad.log", std::io::Cursor::new(text.to_string())) {
        Err(e) => e.to_string(),
        Ok(mut log) => match read_all(&mut log).1 {
            Some(e) => e.to_string(),
            None => panic!("no error reading {text:?}"),
        },
    }
}

/// `a` and `b` within `tol`.
pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}
