//! Damaged, foreign and hostile files; a full disk; a full queue.

use crate::common;
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::Path;

use crate::common::{VARIANT, record_drive, scratch};
use draw::Key;
use record::{
    FileError, Frame, RawReplay, RecordError, RecordOptions, Recorder, Replay, ReplayError, RunInfo,
};
use scan::{Scan, ScanSource, Units};

/// Replays a file to its end: the scans, or the error.
fn replay_all(path: &Path) -> Result<(Vec<Scan>, Replay), ReplayError> {
    let mut replay = Replay::open(path)?;
    let mut scan = Scan::with_variant(VARIANT, Units::Mm);
    let mut scans = Vec::new();
    while replay.next_scan(&mut scan)? {
        scans.push(scan.clone());
    }
    Ok((scans, replay))
}

/// A counter-based byte stream: a draw per position.
fn noise(seed: u64, len: usize) -> Vec<u8> {
    (0..len as u64)
        .map(|i| Key::new(seed, (i, 0), 0).bits(0) as u8)
        .collect()
}

#[test]
fn a_recording_cut_at_60_percent_replays_its_first_scans_and_says_where_it_was_cut() {
    let path = scratch("cut60");
    // Flush every 0.2 s so the file holds many chunks.
    let options = RecordOptions {
        flush_period_s: 0.2,
        ..RecordOptions::default()
    };
    let (recorded, _) = record_drive(&path, 120, options);
    let bytes = std::fs::read(&path).unwrap();
    let cut = bytes.len() * 6 / 10;
    let cut_path = scratch("cut60-part");
    std::fs::write(&cut_path, &bytes[..cut]).unwrap();
    let (scans, replay) = replay_all(&cut_path).unwrap();
    let truncation = replay.truncation().expect("a cut file says so");
    assert_eq!(truncation.file_len, cut as u64);
    assert!(truncation.at_byte <= cut as u64);
    let message = truncation.to_string();
    assert!(message.starts_with("truncated at byte"), "{message}");
    assert!(
        !scans.is_empty() && scans.len() < recorded.len(),
        "{} of {}",
        scans.len(),
        recorded.len()
    );
    assert_eq!(
        scans[..],
        recorded[..scans.len()],
        "the scans before the cut, unchanged"
    );
    // What replay needs was written first: it survives the cut.
    assert_eq!(replay.info().mount, Some(common::mount()));
    assert!(replay.info().scenario.is_some());
    assert!(
        replay.info().report_json.is_none(),
        "the report was at the end"
    );
}

#[test]
fn every_prefix_of_a_recording_replays_a_prefix_of_its_scans_or_is_refused_cleanly() {
    let path = scratch("prefixes");
    // A small map (2 m, 40 × 40 cells) at 4 Hz: the file holds map chunks
    // and scan chunks and stays small enough to cut it every 337 bytes.
    let options = RecordOptions {
        flush_period_s: 0.1,
        ..RecordOptions::default()
    };
    let config = map::MapConfig {
        size_m: 2.0,
        ..map::MapConfig::default()
    };
    let (recorded, _) = common::record_drive_mapped(&path, 12, options, config);
    let bytes = std::fs::read(&path).unwrap();
    let part = scratch("prefix-part");
    let mut replayed_some = 0;
    for cut in (0..bytes.len()).step_by(337).chain([bytes.len() - 1]) {
        std::fs::write(&part, &bytes[..cut]).unwrap();
        match replay_all(&part) {
            Ok((scans, replay)) => {
                assert!(replay.truncation().is_some(), "cut at {cut}");
                assert_eq!(scans[..], recorded[..scans.len()], "cut at {cut}");
                replayed_some += 1;
            }
            Err(ReplayError::File(FileError::NotMcap { .. })) => assert!(cut < 8, "cut at {cut}"),
            Err(ReplayError::NoScans { truncation, .. }) => {
                assert!(truncation.is_some(), "cut at {cut}")
            }
            Err(e) => panic!("cut at {cut}: {e}"),
        }
    }
    assert!(replayed_some > 10, "{replayed_some}");
}

#[test]
fn a_damaged_chunk_ends_the_replay_there() {
    let path = scratch("damaged");
    let options = RecordOptions {
        flush_period_s: 0.1,
        ..RecordOptions::default()
    };
    let (recorded, _) = record_drive(&path, 40, options);
    let mut bytes = std::fs::read(&path).unwrap();
    let middle = bytes.len() / 2;
    for b in &mut bytes[middle..middle + 64] {
        *b ^= 0x5a;
    }
    let damaged = scratch("damaged-part");
    std::fs::write(&damaged, &bytes).unwrap();
    let (scans, replay) = replay_all(&damaged).unwrap();
    let truncation = replay.truncation().expect("damage is reported");
    assert!(truncation.at_byte <= middle as u64, "{truncation}");
    assert!(scans.len() < recorded.len());
    assert_eq!(scans[..], recorded[..scans.len()]);
}

#[test]
fn garbage_is_refused_without_a_panic() {
    let path = scratch("garbage");
    for (seed, len) in [(1, 0), (2, 7), (3, 100), (4, 4096), (5, 70_000)] {
        std::fs::write(&path, noise(seed, len)).unwrap();
        let err = Replay::open(&path).err().expect("garbage is no recording");
        assert!(
            matches!(err, ReplayError::File(FileError::NotMcap { .. })),
            "{err}"
        );
        assert!(
            err.to_string().contains(&path.display().to_string()),
            "{err}"
        );
        assert!(err.to_string().contains("not an MCAP file"), "{err}");
    }
    // Garbage behind a valid magic: read as a damaged file, refused for
    // holding no scans.
    for seed in 10..40 {
        let mut bytes = mcap::MAGIC.to_vec();
        bytes.extend(noise(seed, 5000));
        std::fs::write(&path, &bytes).unwrap();
        match Replay::open(&path) {
            Err(ReplayError::NoScans { truncation, .. }) => assert!(truncation.is_some()),
            Err(e) => panic!("seed {seed}: {e}"),
            Ok(_) => panic!("seed {seed}: garbage replayed"),
        }
        assert!(RawReplay::open(&path).is_ok());
    }
    // Garbage records with plausible frames: opcodes of real records,
    // lengths that fit, bodies of noise.
    for seed in 40..80u64 {
        let mut bytes = mcap::MAGIC.to_vec();
        for (k, op) in [0x01u8, 0x03, 0x04, 0x05, 0x06, 0x09, 0x0c, 0x06]
            .iter()
            .enumerate()
        {
            let body = noise(seed * 8 + k as u64, 40 + 17 * k);
            bytes.push(*op);
            bytes.extend((body.len() as u64).to_le_bytes());
            bytes.extend(body);
        }
        std::fs::write(&path, &bytes).unwrap();
        assert!(Replay::open(&path).is_err(), "seed {seed}");
    }
}

#[test]
fn a_text_file_is_not_a_recording_and_the_message_names_it() {
    let path = scratch("text");
    std::fs::write(&path, "name = \"hallway\"\n").unwrap();
    let err = Replay::open(&path).err().unwrap();
    let message = err.to_string();
    assert!(message.contains(&path.display().to_string()), "{message}");
    assert!(
        message.contains("6e616d6520"),
        "shows what it found: {message}"
    );
    let missing = Path::new(env!("CARGO_TARGET_TMPDIR")).join("no-such-recording.mcap");
    let err = Replay::open(&missing).err().unwrap();
    assert!(
        matches!(err, ReplayError::File(FileError::Io { .. })),
        "{err}"
    );
    assert!(err.to_string().contains("no-such-recording.mcap"), "{err}");
}

/// Copies the messages of `from` into a new file at `to`, with foreign
/// channels (a camera, a log) interleaved, written by the `mcap` crate alone.
fn with_foreign_channels(from: &Path, to: &Path, keep_scans: bool) {
    let bytes = std::fs::read(from).unwrap();
    let mut out =
        mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(to).unwrap())).unwrap();
    let camera_schema = out
        .add_schema(
            "foxglove.CompressedImage",
            "protobuf",
            b"not a real descriptor",
        )
        .unwrap();
    let camera = out
        .add_channel(camera_schema, "/camera/image", "protobuf", &BTreeMap::new())
        .unwrap();
    let log = out
        .add_channel(0, "/rosout", "json", &BTreeMap::new())
        .unwrap();
    let mut channels = BTreeMap::new();
    for (i, message) in mcap::MessageStream::new(&bytes).unwrap().enumerate() {
        let m = message.unwrap();
        if !keep_scans && m.channel.topic == "/lms200/scan" {
            continue;
        }
        let id = *channels.entry(m.channel.id).or_insert_with(|| {
            let s = m.channel.schema.as_ref().unwrap();
            let schema = out.add_schema(&s.name, &s.encoding, &s.data).unwrap();
            out.add_channel(
                schema,
                &m.channel.topic,
                &m.channel.message_encoding,
                &m.channel.metadata,
            )
            .unwrap()
        });
        let header = |channel_id, sequence| mcap::records::MessageHeader {
            channel_id,
            sequence,
            log_time: m.log_time,
            publish_time: m.log_time,
        };
        out.write_to_known_channel(&header(camera, i as u32), &[0xff, 0xd8, 0xff, 0xe0])
            .unwrap();
        out.write_to_known_channel(&header(log, i as u32), br#"{"msg": "hello"}"#)
            .unwrap();
        out.write_to_known_channel(&header(id, m.sequence), &m.data)
            .unwrap();
    }
    out.attach(&mcap::Attachment {
        log_time: 0,
        create_time: 0,
        name: "calibration.yaml".into(),
        media_type: "text/yaml".into(),
        data: Cow::Borrowed(b"k: 1"),
    })
    .unwrap();
    out.finish().unwrap();
}

#[test]
fn a_foreign_mcap_with_other_channels_replays_its_scans_and_ignores_the_rest() {
    let (ours, foreign) = (scratch("ours"), scratch("foreign"));
    let (recorded, _) = record_drive(&ours, 15, RecordOptions::default());
    with_foreign_channels(&ours, &foreign, true);
    let (scans, replay) = replay_all(&foreign).unwrap();
    assert_eq!(scans, recorded);
    assert!(replay.truncation().is_none());
    assert!(replay.counts().topics.contains("/camera/image"));
    assert!(replay.counts().other_messages >= 2 * 15);
    // It carries no run metadata: the format comes from the scans themselves.
    assert_eq!(replay.info().mount, None);
    assert_eq!(replay.format(), (VARIANT, Units::Mm));
}

#[test]
fn a_foreign_mcap_without_scans_is_refused_with_its_channels_named() {
    let (ours, foreign) = (scratch("ours-noscan"), scratch("foreign-noscan"));
    record_drive(&ours, 5, RecordOptions::default());
    with_foreign_channels(&ours, &foreign, false);
    let err = Replay::open(&foreign).err().unwrap();
    let message = err.to_string();
    assert!(matches!(err, ReplayError::NoScans { .. }), "{message}");
    assert!(message.contains("holds no LMS 200 scans"), "{message}");
    assert!(
        message.contains("/camera/image") && message.contains("/scan"),
        "{message}"
    );
    assert!(
        message.contains(&foreign.display().to_string()),
        "{message}"
    );
}

#[test]
fn a_full_disk_is_an_error_that_names_the_file() {
    let full = Path::new("/dev/full");
    if !full.exists() {
        return;
    }
    let scene = map::synth::Scene::hallway_with_table();
    let info = RunInfo::new("test", VARIANT, Units::Mm, common::mount());
    let error = match Recorder::create(full, &info, RecordOptions::default()) {
        Err(e) => e,
        Ok(mut recorder) => {
            let mut first_error = None;
            for i in 0..200 {
                if let Err(e) = recorder.scan(&Frame::scan(&common::scan(&scene, i))) {
                    first_error = Some(e);
                    break;
                }
            }
            let finished = recorder
                .finish::<()>(None)
                .expect_err("nothing can be written to /dev/full");
            if let Some(e) = first_error {
                assert!(matches!(e, RecordError::Stopped { .. }), "{e}");
            }
            finished
        }
    };
    let message = error.to_string();
    assert!(message.contains("/dev/full"), "{message}");
    assert!(
        matches!(error, RecordError::Write { .. } | RecordError::Close { .. }),
        "{message}"
    );
}

#[test]
fn a_full_queue_drops_map_frames_never_scans() {
    let path = scratch("queue");
    // A queue of one: map frames may be dropped whenever the writer is
    // behind; every scan must still be written.
    let options = RecordOptions {
        queue_capacity: 1,
        map_period_s: 0.0,
        ..RecordOptions::default()
    };
    let (recorded, totals) = record_drive(&path, 30, options);
    assert_eq!(totals.scans, 30);
    // A map period of 0 offers a frame with every scan.
    assert_eq!(totals.map_frames + totals.map_frames_dropped, 30);
    let (scans, replay) = replay_all(&path).unwrap();
    assert_eq!(scans, recorded);
    let written: u64 = replay.info().totals().unwrap()["map_frames"]
        .parse()
        .unwrap();
    let dropped: u64 = replay.info().totals().unwrap()["map_frames_dropped"]
        .parse()
        .unwrap();
    assert_eq!(
        (written, dropped),
        (totals.map_frames, totals.map_frames_dropped)
    );
    assert_eq!(replay.counts().map_frames, totals.map_frames);
}

#[test]
fn a_recorder_dropped_without_finishing_still_closes_its_file() {
    let path = scratch("dropped");
    let scene = map::synth::Scene::hallway_with_table();
    let mut recorder = Recorder::create(&path, &common::info(), RecordOptions::default()).unwrap();
    let scans: Vec<Scan> = (0..8).map(|i| common::scan(&scene, i)).collect();
    for s in &scans {
        recorder.scan(&Frame::scan(s)).unwrap();
    }
    drop(recorder);
    let (replayed, replay) = replay_all(&path).unwrap();
    assert!(replay.truncation().is_none());
    assert_eq!(replayed, scans);
}

#[test]
fn raw_telegrams_come_back_byte_for_byte() {
    let path = scratch("raw");
    let info = RunInfo::new("lms200", VARIANT, Units::Mm, common::mount());
    let mut recorder = Recorder::create(&path, &info, RecordOptions::default()).unwrap();
    // SICK's "request status" telegram (STX, address, length, 0x31, CRC) and
    // some bytes of every value.
    let status = [0x02u8, 0x00, 0x01, 0x00, 0x31, 0x15, 0x12];
    let every: Vec<u8> = (0..=255).collect();
    recorder.raw_telegram(0.5, &status).unwrap();
    recorder.raw_telegram(0.75, &every).unwrap();
    recorder.raw_telegram(1.0, &[]).unwrap();
    let totals = recorder.finish::<()>(None).unwrap();
    assert_eq!(totals.raw_telegrams, 3);
    let mut raw = RawReplay::open(&path).unwrap();
    let mut got = Vec::new();
    while let Some(t) = raw.next_telegram().unwrap() {
        got.push((t.t_ns, t.bytes));
    }
    assert_eq!(
        got,
        [
            (500_000_000, status.to_vec()),
            (750_000_000, every),
            (1_000_000_000, Vec::new())
        ]
    );
    // A recording of telegrams and no scans is no scan source.
    assert!(matches!(
        Replay::open(&path),
        Err(ReplayError::NoScans { .. })
    ));
}
