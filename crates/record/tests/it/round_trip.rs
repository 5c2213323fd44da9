//! Recordings read back with the `mcap` crate and Foxglove's own message
//! types, and through replay, compared with what was recorded.

use crate::common;
use std::f64::consts::{FRAC_PI_2, PI};

use crate::common::{VARIANT, mount, record_drive, scratch};
use foxglove::Decode;
use foxglove::messages::packed_element_field::NumericType;
use foxglove::messages::{FrameTransforms, Grid, LaserScan, PointCloud};
use map::synth::Scene;
use map::{MapConfig, Mapper};
use record::{Frame, RecordOptions, Recorder, Replay, RunInfo, class_code};
use scan::{Motion, Pose2, Reading, Scan, ScanSource, Units};

fn decode<T: Decode>(data: &[u8]) -> T {
    T::decode(data).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn replay_returns_every_scan_bit_for_bit_with_its_truth() {
    let path = scratch("replay-equal");
    let (recorded, totals) = record_drive(&path, 40, RecordOptions::default());
    assert_eq!(totals.scans, 40);
    let mut replay = Replay::open(&path).unwrap();
    assert!(replay.truncation().is_none(), "{:?}", replay.truncation());
    assert!(replay.has_truth());
    assert_eq!(replay.format(), (VARIANT, Units::Mm));
    let mut scan = Scan::with_variant(VARIANT, Units::Mm);
    let mut replayed = Vec::new();
    while replay.next_scan(&mut scan).unwrap() {
        assert_eq!(replay.true_pose(), Some(scan.motion.end.pose));
        replayed.push(scan.clone());
    }
    assert_eq!(replayed.len(), recorded.len());
    for (a, b) in replayed.iter().zip(&recorded) {
        // Bit for bit: f64 equality, beam by beam, truth included.
        assert_eq!(a, b, "scan {}", b.index);
    }
    let statuses: Vec<&str> = recorded
        .iter()
        .flat_map(|s| s.beams.iter().map(|b| b.reading.status()))
        .collect();
    for status in ["ok", "no_echo", "dazzled", "invalid"] {
        assert!(statuses.contains(&status), "the drive exercises `{status}`");
    }
    assert!(
        !replay.next_scan(&mut scan).unwrap(),
        "the end stays the end"
    );
}

#[test]
fn replay_gives_back_what_the_run_was_built_from() {
    let path = scratch("info");
    record_drive(&path, 5, RecordOptions::default());
    let replay = Replay::open(&path).unwrap();
    let info = replay.info();
    assert_eq!(info.source.as_deref(), Some("simulation"));
    assert_eq!(info.variant, Some(VARIANT));
    assert_eq!(info.units, Some(Units::Mm));
    assert_eq!(info.mount, Some(mount()));
    assert_eq!(info.map, Some(MapConfig::default()));
    assert_eq!(info.seed, Some(7));
    assert_eq!(info.scenario.as_ref().unwrap().path, "scenarios/hall.toml");
    assert_eq!(info.world.as_ref().unwrap().text, "name = \"hall\"\n");
    let report: serde_json::Value =
        serde_json::from_str(info.report_json.as_deref().unwrap()).unwrap();
    assert_eq!(report["scans"], 5);
    assert_eq!(info.totals().unwrap()["scans"], "5");
}

#[test]
fn laser_scans_decode_with_foxglove_types_and_match_the_scans() {
    let path = scratch("laserscan");
    let (recorded, _) = record_drive(&path, 6, RecordOptions::default());
    let scans: Vec<LaserScan> = common::messages(&path)
        .into_iter()
        .filter(|(topic, ..)| topic == "/scan")
        .map(|(_, schema, _, data)| {
            assert_eq!(schema, "foxglove.LaserScan");
            decode(&data)
        })
        .collect();
    assert_eq!(scans.len(), recorded.len());
    for (msg, scan) in scans.iter().zip(&recorded) {
        assert_eq!(msg.frame_id, "laser");
        // 0° (right) is −90° about the laser's z axis, 180° (left) is +90°.
        assert!((msg.start_angle + FRAC_PI_2).abs() < 1e-12);
        assert!((msg.end_angle - FRAC_PI_2).abs() < 1e-12);
        let stamp = msg.timestamp.unwrap();
        let t = f64::from(stamp.sec()) + f64::from(stamp.nsec()) * 1e-9;
        assert!((t - scan.t_s).abs() < 1e-9);
        assert_eq!(msg.ranges.len(), 361);
        for (r, beam) in msg.ranges.iter().zip(&scan.beams) {
            match beam.reading {
                Reading::Range(x) => assert_eq!(*r, x),
                Reading::NoEcho => assert_eq!(*r, f64::INFINITY),
                Reading::Dazzled | Reading::Invalid => assert!(r.is_nan()),
            }
        }
    }
}

#[test]
fn the_frames_hold_the_odometry_pose_and_the_mount() {
    let path = scratch("tf");
    let variant = VARIANT;
    let mut recorder = Recorder::create(
        &path,
        &RunInfo::new("test", variant, Units::Mm, mount()),
        RecordOptions::default(),
    )
    .unwrap();
    let motion = Motion::stationary(Pose2::new(1.0, 2.0, FRAC_PI_2), 0.0);
    let scan = Scene::default().scan(variant, Units::Mm, &mount(), motion, 0, 0.0);
    recorder.scan(&Frame::scan(&scan)).unwrap();
    recorder.finish::<()>(None).unwrap();
    let (_, schema, _, data) = common::messages(&path)
        .into_iter()
        .find(|(t, ..)| t == "/tf")
        .unwrap();
    assert_eq!(schema, "foxglove.FrameTransforms");
    let tf: FrameTransforms = decode(&data);
    let [vehicle, laser] = &tf.transforms[..] else {
        panic!("{tf:?}")
    };
    assert_eq!(
        (
            vehicle.parent_frame_id.as_str(),
            vehicle.child_frame_id.as_str()
        ),
        ("world", "base_link")
    );
    assert_eq!(
        (
            laser.parent_frame_id.as_str(),
            laser.child_frame_id.as_str()
        ),
        ("base_link", "laser")
    );
    // (1, 2) facing +y: a quarter turn about z, q = (0, 0, sin 45°, cos 45°).
    let v = vehicle.translation.unwrap();
    assert_eq!((v.x, v.y, v.z), (1.0, 2.0, 0.0));
    let q = vehicle.rotation.unwrap();
    let h = (PI / 4.0).sin();
    assert!(
        (q.x.abs() + q.y.abs() + (q.z - h).abs() + (q.w - h).abs()) < 1e-12,
        "{q:?}"
    );
    // 12° down at 1.1 m: a pitch of +12° about y, q = (0, sin 6°, 0, cos 6°).
    let l = laser.translation.unwrap();
    assert_eq!((l.x, l.y, l.z), (0.0, 0.0, 1.1));
    let q = laser.rotation.unwrap();
    let (s, c) = 6f64.to_radians().sin_cos();
    assert!(
        (q.x.abs() + (q.y - s).abs() + q.z.abs() + (q.w - c).abs()) < 1e-12,
        "{q:?}"
    );
}

#[test]
fn points_lie_on_the_floor_where_hand_geometry_puts_them() {
    // A bare floor, the vehicle standing at (3, −1) facing +x: every return
    // is on the floor, and the centre beam meets it 1.1 / tan 12° = 5.175 m ahead.
    let path = scratch("points");
    let mut recorder = Recorder::create(
        &path,
        &RunInfo::new("test", VARIANT, Units::Mm, mount()),
        RecordOptions::default(),
    )
    .unwrap();
    let motion = Motion::stationary(Pose2::new(3.0, -1.0, 0.0), 0.0);
    let scan = Scene::default().scan(VARIANT, Units::Mm, &mount(), motion, 0, 0.0);
    recorder.scan(&Frame::scan(&scan)).unwrap();
    recorder.finish::<()>(None).unwrap();
    let (_, schema, _, data) = common::messages(&path)
        .into_iter()
        .find(|(t, ..)| t == "/points")
        .unwrap();
    assert_eq!(schema, "foxglove.PointCloud");
    let cloud: PointCloud = decode(&data);
    assert_eq!(cloud.frame_id, "world");
    assert_eq!(cloud.point_stride, 16);
    let names: Vec<(&str, u32, i32)> = cloud
        .fields
        .iter()
        .map(|f| (f.name.as_str(), f.offset, f.r#type))
        .collect();
    let f32t = NumericType::Float32 as i32;
    assert_eq!(
        names,
        [
            ("x", 0, f32t),
            ("y", 4, f32t),
            ("z", 8, f32t),
            ("range", 12, f32t)
        ]
    );
    let points: Vec<[f32; 4]> = cloud
        .data
        .chunks_exact(16)
        .map(|p| {
            std::array::from_fn(|i| f32::from_le_bytes(p[4 * i..4 * i + 4].try_into().unwrap()))
        })
        .collect();
    let returns = scan
        .beams
        .iter()
        .filter(|b| b.reading.range_m().is_some())
        .count();
    assert_eq!(points.len(), returns);
    assert!(returns > 100, "{returns}");
    for p in &points {
        // Quantised to 1 mm along a beam 12° or less below the horizon.
        assert!(p[2].abs() < 1e-3, "{p:?}");
    }
    let centre = scan
        .beams
        .iter()
        .take_while(|b| b.angle_rad < FRAC_PI_2 - 1e-9)
        .filter(|b| b.reading.range_m().is_some())
        .count();
    let p = points[centre];
    assert!(
        (f64::from(p[0]) - (3.0 + 1.1 / 12f64.to_radians().tan())).abs() < 2e-3,
        "{p:?}"
    );
    assert!((f64::from(p[1]) + 1.0).abs() < 1e-4, "{p:?}");
    assert!(
        (f64::from(p[3]) - 1.1 / 12f64.to_radians().sin()).abs() < 1e-3,
        "{p:?}"
    );
}

/// Records 20 scans of the synthetic hallway with their map (fused with
/// `fusion`'s prior, when given) and the final map at `t_end`; the mapper.
fn record_twenty_mapped_scans(
    path: &std::path::Path,
    fusion: Option<map::Fusion>,
    t_end: f64,
) -> Mapper {
    let scene = Scene::hallway_with_table();
    let mut mapper = Mapper::new(MapConfig::default(), mount()).unwrap();
    let mut recorder = Recorder::create(path, &common::info(), RecordOptions::default()).unwrap();
    if let Some(fusion) = fusion {
        recorder.set_fusion(fusion);
    }
    for i in 0..20 {
        let s = common::scan(&scene, i);
        mapper.integrate(&s);
        recorder
            .scan(&Frame {
                grid: Some(mapper.grid()),
                ..Frame::scan(&s)
            })
            .unwrap();
    }
    recorder.map(mapper.grid(), t_end).unwrap();
    recorder.finish::<()>(None).unwrap();
    mapper
}

#[test]
fn map_frames_follow_foxglove_s_grid_layout_cell_for_cell() {
    let path = scratch("grid");
    let t_end = 20.0 * VARIANT.scan_duration_s();
    let mapper = record_twenty_mapped_scans(&path, None, t_end);
    let (_, schema, log_time, data) = common::messages(&path)
        .into_iter()
        .rfind(|(t, ..)| t == "/map")
        .unwrap();
    assert_eq!(schema, "foxglove.Grid");
    assert_eq!(log_time, (t_end * 1e9).round() as u64);
    let msg: Grid = decode(&data);
    let grid = mapper.grid();
    let n = grid.cells_per_side();
    assert_eq!(msg.frame_id, "world");
    assert_eq!(msg.column_count as usize, n);
    assert_eq!(msg.cell_stride, 22);
    assert_eq!(msg.row_stride as usize, 22 * n);
    assert_eq!(msg.data.len(), 22 * n * n);
    let size = msg.cell_size.unwrap();
    assert_eq!((size.x, size.y), (0.05, 0.05));
    let fields: Vec<(&str, u32, i32)> = msg
        .fields
        .iter()
        .map(|f| (f.name.as_str(), f.offset, f.r#type))
        .collect();
    let (f32t, u8t) = (NumericType::Float32 as i32, NumericType::Uint8 as i32);
    assert_eq!(
        fields,
        [
            ("elevation", 0, f32t),
            ("min", 4, f32t),
            ("max", 8, f32t),
            ("confidence", 12, f32t),
            ("clearance", 16, f32t),
            ("class", 20, u8t),
            ("cost", 22 - 1, u8t)
        ]
    );
    let origin = msg.pose.unwrap().position.unwrap();
    // Foxglove's rule: the element at byte i has its corner nearest the
    // origin at x = (i % row_stride) / cell_stride · size.x, y = i / row_stride · size.y.
    let mut lethal = 0;
    for (x, y) in [
        (4.02, 0.0),
        (5.17, 1.0),
        (4.5, 0.3),
        (1.0, -1.25),
        (-3.0, 5.0),
        (3.0, 0.0),
    ] {
        let col = ((x - origin.x) / size.x).floor() as usize;
        let row = ((y - origin.y) / size.y).floor() as usize;
        let i = row * msg.row_stride as usize + col * msg.cell_stride as usize;
        let at = |o: usize| f32::from_le_bytes(msg.data[i + o..i + o + 4].try_into().unwrap());
        let cell = grid.get(grid.cell_of(x, y)).unwrap();
        assert_eq!(
            at(0).to_bits(),
            cell.elevation_mean_m.to_bits(),
            "({x}, {y})"
        );
        assert_eq!(at(4).to_bits(), cell.elevation_min_m.to_bits());
        assert_eq!(at(8).to_bits(), cell.elevation_max_m.to_bits());
        assert_eq!(at(12), cell.confidence);
        assert_eq!(at(16).to_bits(), cell.clearance_m.to_bits());
        assert_eq!(msg.data[i + 20], class_code(cell.class));
        assert_eq!(msg.data[i + 21], cell.cost);
        lethal += usize::from(cell.is_lethal());
    }
    assert!(
        lethal >= 1,
        "the table's front edge is lethal in the sample"
    );
}

#[test]
fn a_prior_s_layers_follow_the_map_s_in_each_cell() {
    use map::{FREE, Fusion, GridImage, OCCUPIED, PriorMap};
    // A plan from x = 0 to 10, y = −5 to 5 at 5 cm: free, but for a
    // "wall" on [5.0, 5.5] × [0.5, 1.5], where the scanner sees floor.
    let (width, height) = (200, 200);
    let mut pixels = vec![FREE; width * height];
    for row in 0..height {
        for col in 0..width {
            let (x, y) = (col as f64 * 0.05 + 0.025, 5.0 - row as f64 * 0.05 - 0.025);
            if (5.0..5.5).contains(&x) && (0.5..1.5).contains(&y) {
                pixels[row * width + col] = OCCUPIED;
            }
        }
    }
    let plan = GridImage {
        width,
        height,
        pixels,
        resolution_m: 0.05,
        origin_m: [0.0, -5.0],
    };
    let fusion = Fusion::new(PriorMap::from_image(&plan), 1.0, 0.3);
    let path = scratch("grid-prior");
    let mapper = record_twenty_mapped_scans(&path, Some(fusion), 1.0);
    let (.., data) = common::messages(&path)
        .into_iter()
        .rfind(|(t, ..)| t == "/map")
        .unwrap();
    let msg: Grid = decode(&data);
    let n = mapper.grid().cells_per_side();
    assert_eq!(msg.cell_stride, 24);
    assert_eq!(msg.data.len(), 24 * n * n);
    let tail: Vec<(&str, u32)> = msg.fields[7..]
        .iter()
        .map(|f| (f.name.as_str(), f.offset))
        .collect();
    assert_eq!(tail, [("prior", 22), ("fused_cost", 23)]);
    let origin = msg.pose.unwrap().position.unwrap();
    let grid = mapper.grid();
    let bytes_at = |x: f64, y: f64| {
        let col = ((x - origin.x) / 0.05).floor() as usize;
        let row = ((y - origin.y) / 0.05).floor() as usize;
        let i = row * msg.row_stride as usize + col * 24;
        (msg.data[i + 21], msg.data[i + 22], msg.data[i + 23])
    };
    // On the plan's wall, seen as floor: the weighted mean of the plan (1,
    // worth one return) and the floor (0, worth confidence / 0.3 returns).
    let floor = grid.get(grid.cell_of(5.17, 1.0)).unwrap();
    assert_eq!(floor.class, map::Class::Floor);
    let o = 1.0 / (1.0 + f64::from(floor.confidence) / 0.3);
    let expected = if o > 0.65 {
        254
    } else {
        1 + (252.0 * (o - 0.196) / 0.454).round() as u8
    };
    assert_eq!(bytes_at(5.17, 1.0), (0, 100, expected), "occupancy {o}");
    // Where the plan is free, the map's own cost where the map knows the
    // cell, free where only the plan does; beyond the plan, 255 and the map's.
    assert_eq!(
        grid.get(grid.cell_of(5.17, -1.0)).unwrap().class,
        map::Class::Floor
    );
    assert_eq!(bytes_at(5.17, -1.0), (0, 0, 0));
    assert_eq!(bytes_at(6.0, -4.0), (255, 0, 0));
    let (cost, prior, fused) = bytes_at(-3.0, 0.3);
    assert_eq!((prior, fused), (255, cost));
}

#[test]
fn channels_carry_foxglove_s_schema_names_and_a_summary() {
    let path = scratch("schemas");
    record_drive(&path, 10, RecordOptions::default());
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    let mut channels: Vec<(String, String, String, String)> = summary
        .channels
        .values()
        .map(|c| {
            let s = c.schema.as_ref().unwrap();
            (
                c.topic.clone(),
                s.name.clone(),
                s.encoding.clone(),
                c.message_encoding.clone(),
            )
        })
        .collect();
    channels.sort();
    let expect = |t: &str, s: &str, enc: &str, m: &str| {
        (t.to_string(), s.to_string(), enc.to_string(), m.to_string())
    };
    assert_eq!(
        channels,
        [
            expect("/hallway", "cowcatcher.Hallway", "jsonschema", "json"),
            expect(
                "/lms200/scan",
                "cowcatcher.Lms200Scan",
                "jsonschema",
                "json"
            ),
            expect("/map", "foxglove.Grid", "protobuf", "protobuf"),
            expect("/points", "foxglove.PointCloud", "protobuf", "protobuf"),
            expect("/scan", "foxglove.LaserScan", "protobuf", "protobuf"),
            expect("/tf", "foxglove.FrameTransforms", "protobuf", "protobuf"),
            expect("/truth", "cowcatcher.BeamTruth", "jsonschema", "json"),
        ]
    );
    assert!(!summary.chunk_indexes.is_empty(), "chunk indexes");
    assert!(
        summary
            .chunk_indexes
            .iter()
            .all(|c| c.compression == "zstd")
    );
    let stats = summary.stats.expect("statistics");
    let per_topic = |topic: &str| {
        let id = summary
            .channels
            .values()
            .find(|c| c.topic == topic)
            .unwrap()
            .id;
        stats.channel_message_counts[&id]
    };
    for topic in ["/scan", "/tf", "/points", "/lms200/scan", "/truth"] {
        assert_eq!(per_topic(topic), 10, "{topic}");
    }
    // Scans at 26.64 ms: map frames at the first scan's end and every 0.25 s
    // after, up to the last scan's end (10 × 26.64 ms): one frame.
    assert_eq!(per_topic("/map"), 1);
}

#[test]
fn map_frames_come_four_times_a_second() {
    let path = scratch("rate");
    // 76 scans: the last ends at 76 × 26.64 ms = 2.0246 s. Frames at
    // 0.02664 + 0.25 k ≤ 2.0246: k = 0..=7, eight frames.
    let (_, totals) = record_drive(
        &path,
        76,
        RecordOptions {
            queue_capacity: 1024,
            ..RecordOptions::default()
        },
    );
    assert_eq!(totals.map_frames + totals.map_frames_dropped, 8);
    let times: Vec<u64> = common::messages(&path)
        .into_iter()
        .filter(|(t, ..)| t == "/map")
        .map(|m| m.2)
        .collect();
    assert_eq!(times.len() as u64, totals.map_frames);
    if totals.map_frames_dropped == 0 {
        let expected: Vec<u64> = (0..8)
            .map(|k| ((0.02664 + 0.25 * k as f64) * 1e9).round() as u64)
            .collect();
        for (t, e) in times.iter().zip(&expected) {
            // Each frame comes with the first scan ending at or after its due time.
            assert!(*t >= *e && *t < *e + 26_640_001, "{t} vs {e}");
        }
    }
}

#[test]
fn messages_are_in_time_order() {
    let path = scratch("order");
    record_drive(&path, 30, RecordOptions::default());
    let times: Vec<u64> = common::messages(&path).iter().map(|m| m.2).collect();
    assert!(
        times.windows(2).all(|w| w[0] <= w[1]),
        "log times never decrease"
    );
    let scans: Vec<u64> = common::messages(&path)
        .into_iter()
        .filter(|(t, ..)| t == "/scan")
        .map(|m| m.2)
        .collect();
    assert!(
        scans.windows(2).all(|w| w[0] < w[1]),
        "scans strictly increase"
    );
}

#[test]
fn the_same_run_gives_the_same_bytes() {
    let (a, b) = (scratch("same-a"), scratch("same-b"));
    record_drive(&a, 12, RecordOptions::default());
    record_drive(&b, 12, RecordOptions::default());
    assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap());
}

#[test]
fn a_run_s_map_frames_carry_each_cell_s_type_its_confidence_and_its_cost() {
    use record::RunRecorder;
    use scenario::{RunOptions, Scenario};
    // The corridor with one of each type (tests/data/types_corridor_world.toml):
    // its south wall's face at y = −1.5, open floor along y = 0.
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    let scenario = Scenario::load(&data.join("types_corridor.toml")).unwrap();
    let path = scratch("grid-types");
    let mut recorder = RunRecorder::start(&path, &scenario, "types").unwrap();
    scenario::run(&scenario, RunOptions::default(), &mut recorder).unwrap();
    recorder.finished().unwrap();
    // The last frame taken during the run (the final map, taken after it,
    // has the map's own fields only).
    let msg: Grid = common::messages(&path)
        .into_iter()
        .filter(|(t, ..)| t == "/map")
        .map(|(.., data)| decode::<Grid>(&data))
        .rfind(|g| g.cell_stride == 25)
        .expect("a typed map frame");
    let tail: Vec<(&str, u32)> = msg.fields[7..]
        .iter()
        .map(|f| (f.name.as_str(), f.offset))
        .collect();
    assert_eq!(
        tail,
        [("type", 22), ("type_confidence", 23), ("type_cost", 24)]
    );
    let origin = msg.pose.unwrap().position.unwrap();
    let at = |x: f64, y: f64| {
        let col = ((x - origin.x) / 0.05).floor() as usize;
        let row = ((y - origin.y) / 0.05).floor() as usize;
        let i = row * msg.row_stride as usize + col * 25;
        (
            msg.data[i + 21],
            msg.data[i + 22],
            msg.data[i + 23],
            msg.data[i + 24],
        )
    };
    // record::TYPE_CODES: 0 floor, 1 wall, 255 none.
    assert!(record::TYPE_CODES.starts_with("0=floor,1=wall,"));
    let (cost, kind, confidence, type_cost) = at(8.0, -1.52);
    assert_eq!((cost, kind, type_cost), (254, 1, 254), "the wall at x = 8");
    assert!(confidence >= 50, "{confidence} %");
    let (cost, kind, _, type_cost) = at(8.0, 0.0);
    assert_eq!((cost, kind, type_cost), (0, 0, 0), "the floor at x = 8");
}
