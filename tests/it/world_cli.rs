//! `cowcatcher world check|export|import|plan`, end to end.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn cowcatcher(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cowcatcher"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run cowcatcher")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A fresh directory for one test's files.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "cowcatcher-world-cli-{}-{test}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn write(dir: &Path, name: &str, contents: &[u8]) -> String {
    let path = dir.join(name);
    std::fs::write(&path, contents).expect("write file");
    path.to_string_lossy().into_owned()
}

#[test]
fn check_accepts_every_bundled_world_and_summarises_it() {
    let worlds = [
        "worlds/empty.toml",
        "worlds/nist_hallway.toml",
        "worlds/hospital_ward.toml",
        "worlds/glass_bridge.toml",
        "worlds/stairwell.toml",
    ];
    let mut args = vec!["world", "check"];
    args.extend(worlds);
    let out = cowcatcher(&args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), worlds.len(), "{stdout}");
    for (line, world) in lines.iter().zip(worlds) {
        assert!(line.starts_with(&format!("ok  {world}: ")), "{line}");
    }
    assert_eq!(lines[0], "ok  worlds/empty.toml: 0 obstacles");
    assert_eq!(
        lines[4],
        "ok  worlds/stairwell.toml: 9 obstacles (4 wall, 1 pillar, 1 handrail, 1 wastebasket, 2 drop_off)"
    );
}

#[test]
fn check_reports_every_error_with_its_position_and_fails() {
    let dir = scratch("errors");
    let bad = write(
        &dir,
        "bad.toml",
        b"[[obstacle]]\nid = \"t1\"\nkind = \"table\"\nat = [1, 1]\nheigth_m = 0.7\n\n\
          [[obstacle]]\nid = \"d\"\nkind = \"door\"\nwall = \"nowhere\"\ndoorway = \"x\"\n",
    );
    let good = write(
        &dir,
        "good.toml",
        b"[[obstacle]]\nid = \"b\"\nkind = \"box\"\nat = [1, 1]\n",
    );
    let out = cowcatcher(&["world", "check", &good, &bad]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        text(&out.stdout),
        format!("ok  {good}: 1 obstacle (1 box)\n")
    );
    let stderr = text(&out.stderr);
    let lines: Vec<&str> = stderr.lines().collect();
    assert!(
        lines[0].starts_with(&format!(
            "{bad}:5:1: unknown key `heigth_m` in obstacle `t1` (did you mean `height_m`?)"
        )),
        "{stderr}"
    );
    assert_eq!(
        lines[1],
        format!("{bad}:10:8: door `d` is in wall `nowhere`, but there is no wall with that id")
    );
    assert_eq!(lines[2], "1 of 2 world file(s) have errors");
}

#[test]
fn check_survives_missing_files_garbage_and_nan() {
    let dir = scratch("garbage");
    let garbage: Vec<u8> = (0u32..2000)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
        .collect();
    let garbage = write(&dir, "garbage.toml", &garbage);
    let nan = write(
        &dir,
        "nan.toml",
        b"[[obstacle]]\nid = \"w\"\nkind = \"wall\"\npoints = [[0, 0], [nan, 1]]\n",
    );
    let missing = dir.join("missing.toml").to_string_lossy().into_owned();
    let out = cowcatcher(&["world", "check", &garbage, &nan, &missing]);
    // Errors, not a panic (which would exit with 101).
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(stderr.contains(&format!("{garbage}:1:")), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "{nan}:4:20: `points[1][0]` must be a finite number, found nan"
        )),
        "{stderr}"
    );
    assert!(
        stderr.contains(&format!("{missing}: cannot read the file")),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn export_writes_one_object_per_obstacle_in_world_coordinates() {
    let dir = scratch("export");
    let obj = dir.join("hallway.obj");
    let out = cowcatcher(&[
        "world",
        "export",
        "worlds/nist_hallway.toml",
        "--obj",
        obj.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    // The floor and the hallway's 18 obstacles (the lab's mesh chair among them).
    assert!(text(&out.stdout).starts_with(&format!("wrote {}: 19 objects", obj.display())));
    let contents = std::fs::read_to_string(&obj).unwrap();
    assert!(
        contents
            .lines()
            .take(3)
            .any(|l| l.starts_with('#') && l.contains("z up"))
    );
    let objects: Vec<&str> = contents
        .lines()
        .filter_map(|l| l.strip_prefix("o "))
        .collect();
    assert_eq!(objects.len(), 19);
    assert_eq!(objects[0], "floor");
    for id in [
        "lab_chair",
        "north_wall",
        "double_door",
        "double_door.knob.start",
        "water_fountain",
        "wall_cabinet",
    ] {
        assert!(objects.contains(&id), "no object {id}");
    }
    // The wall cabinet's vertices span its box: x 17.0..18.2, z 1.4..1.9.
    let cabinet: Vec<[f64; 3]> = contents
        .split("o wall_cabinet\n")
        .nth(1)
        .unwrap()
        .lines()
        .take_while(|l| !l.starts_with("o "))
        .filter_map(|l| l.strip_prefix("v "))
        .map(|v| {
            let c: Vec<f64> = v.split(' ').map(|n| n.parse().unwrap()).collect();
            [c[0], c[1], c[2]]
        })
        .collect();
    let extent = |i: usize| {
        let lo = cabinet.iter().map(|v| v[i]).fold(f64::INFINITY, f64::min);
        let hi = cabinet
            .iter()
            .map(|v| v[i])
            .fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    assert_eq!(extent(0), (17.0, 18.2));
    assert_eq!(extent(2), (1.4, 1.9));
    assert!(contents.lines().any(|l| l.starts_with("vn ")));
}

#[test]
fn export_places_walking_people_at_the_time_asked() {
    let dir = scratch("people");
    let world = write(
        &dir,
        "walk.toml",
        b"[[obstacle]]\nid = \"p\"\nkind = \"person\"\nwalk = { path = [[0, 0], [10, 0]], speed_mps = 1.0 }\n",
    );
    let x_of_head = |time: &str| {
        let obj = dir.join(format!("walk-{time}.obj"));
        let out = cowcatcher(&[
            "world",
            "export",
            &world,
            "--obj",
            obj.to_str().unwrap(),
            "--time-s",
            time,
        ]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let contents = std::fs::read_to_string(&obj).unwrap();
        // The highest vertex is the top of the head, above the walker's x.
        contents
            .lines()
            .filter_map(|l| l.strip_prefix("v "))
            .map(|v| {
                v.split(' ')
                    .map(|n| n.parse::<f64>().unwrap())
                    .collect::<Vec<_>>()
            })
            .max_by(|a, b| a[2].total_cmp(&b[2]))
            .map(|v| v[0])
            .unwrap()
    };
    assert!(x_of_head("0").abs() < 1e-6);
    assert!((x_of_head("3.5") - 3.5).abs() < 1e-6);
}

#[test]
fn export_of_a_bad_world_fails_with_its_errors() {
    let dir = scratch("bad-export");
    let bad = write(
        &dir,
        "bad.toml",
        b"[[obstacle]]\nid = \"b\"\nkind = \"box\"\nat = [1]\n",
    );
    let obj = dir.join("out.obj");
    let out = cowcatcher(&["world", "export", &bad, "--obj", obj.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains(&format!(
            "{bad}:4:6: `at` must be an array of 2 numbers [x, y], found [1]"
        )),
        "{}",
        text(&out.stderr)
    );
    assert!(!obj.exists());
}

#[test]
fn import_turns_a_buildings_mesh_into_a_world_of_its_objects() {
    // tests/data/building.obj: objects "North Wall", "glass-wall.east",
    // "Desk 1" (a flat top 0.75 m up at x 4..5, y −0.9..−0.3) and "Lamp".
    let dir = scratch("import");
    let map = dir.join("kinds.map");
    std::fs::write(&map, "# desks are tables\ndesk = \"table\"\n").unwrap();
    let out = dir.join("building.toml");
    let import = || {
        cowcatcher(&[
            "world",
            "import",
            "tests/data/building.obj",
            "--out",
            out.to_str().unwrap(),
            "--kinds",
            map.to_str().unwrap(),
        ])
    };
    let run = import();
    assert!(run.status.success(), "{}", text(&run.stderr));
    assert!(
        text(&run.stdout).contains("4 obstacles (1 wall, 1 glass_wall, 1 table, 1 mesh)"),
        "{}",
        text(&run.stdout)
    );
    let w = world::World::load(&out).unwrap();
    let desk = w.find("Desk_1").expect("the desk by its name");
    assert_eq!(w.obstacles()[desk as usize].kind, world::Kind::Table);
    let glass = w.find("glass-wall.east").unwrap();
    assert!(
        w.material(w.obstacles()[glass as usize].parts[0].material)
            .glass
            .is_some()
    );
    // The desk top stays where the file put it: 0.75 m up over (4.5, −0.6).
    assert!((w.surface_height_at(4.5, -0.6) - 0.75).abs() < 1e-5);
    // A bad mapping names its line.
    std::fs::write(&map, "desk = \"table\"\nlamp = \"lamp\"\n").unwrap();
    let bad = import();
    assert!(!bad.status.success());
    assert!(
        text(&bad.stderr).contains("kinds.map:2: `lamp` is not a kind"),
        "{}",
        text(&bad.stderr)
    );
}

#[test]
fn import_reads_a_gltf_building_y_up_one_obstacle_per_node() {
    // tests/data/building.gltf (y up): node "North Wall" (a wall 1 m to
    // the left, 2.5 m high) and, under a node 0.25 m up, two nodes 0.5 m
    // higher showing one mesh "Table top": x 4..5 and 6..7, y −0.9..−0.3.
    let dir = scratch("import-gltf");
    let out = dir.join("building.toml");
    let run = cowcatcher(&[
        "world",
        "import",
        "tests/data/building.gltf",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    assert!(
        text(&run.stdout).contains("3 obstacles (1 wall, 2 table)"),
        "{}",
        text(&run.stdout)
    );
    let toml = std::fs::read_to_string(&out).unwrap();
    assert!(toml.contains("object = \"Table top 2\""), "{toml}");
    assert_eq!(toml.matches("up = \"y\"").count(), 3, "{toml}");
    let w = world::World::load(&out).unwrap();
    let second = w
        .find("Table_top_2")
        .expect("the second table by its mesh's name");
    assert_eq!(w.obstacles()[second as usize].kind, world::Kind::Table);
    // Turned z up: the tops 0.75 m up where the nodes put them (off the
    // diagonals their triangles share), the floor between them.
    for (x, h) in [(4.2, 0.75), (5.5, 0.0), (6.2, 0.75)] {
        assert!((w.surface_height_at(x, -0.7) - h).abs() < 1e-5, "at {x}");
    }
    // The wall stands at y = 1 (the file's z = −1), up to 2.5 m.
    let wall = w.find("North_Wall").unwrap();
    assert!(w.occupies(wall, [4.9, 0.95], [5.1, 1.05], 2.3, 2.4));
    assert!(!w.occupies(wall, [4.9, 0.85], [5.1, 0.95], 0.0, 2.4));
    assert!(!w.occupies(wall, [4.9, 0.95], [5.1, 1.05], 2.6, 2.7));
}

#[test]
fn plan_draws_a_map_server_map_that_run_reads_as_its_prior() {
    let dir = scratch("plan");
    let yaml = dir.join("plan.yaml").to_string_lossy().into_owned();
    let out = cowcatcher(&[
        "world",
        "plan",
        "tests/data/prior_corridor_before_world.toml",
        "--kinds",
        "wall,box",
        "--out",
        &yaml,
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    // 18 m × 4 m at 5 cm; two walls of 360 × 2 cells and the 0.6 m crate's 12 × 12.
    assert_eq!(
        text(&out.stdout).trim_end(),
        format!(
            "wrote {yaml} and {}: 360 × 80 cells of 0.05 m, {} occupied",
            dir.join("plan.pgm").display(),
            2 * 360 * 2 + 144
        )
    );
    let description = std::fs::read_to_string(&yaml).unwrap();
    assert!(
        description.starts_with(
            "image: plan.pgm\nmode: trinary\nresolution: 0.05\norigin: [-2.0, -2.0, 0.0]\n"
        ),
        "{description}"
    );
    let json = dir.join("run.json").to_string_lossy().into_owned();
    let out = cowcatcher(&[
        "run",
        "-q",
        "--json",
        &json,
        "--prior",
        &yaml,
        "tests/data/prior_corridor_today.toml",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let changes = &report["scenarios"][0]["prior"]["changes"];
    let kinds: Vec<(&str, &str)> = changes
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["kind"].as_str().unwrap(),
                c["obstacle"].as_str().unwrap_or("-"),
            )
        })
        .collect();
    assert_eq!(
        kinds,
        [
            ("vanished", "-"),
            ("appeared", "crate"),
            ("appeared", "partition")
        ]
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn plan_refuses_an_unknown_kind_and_a_bad_resolution() {
    let dir = scratch("plan-bad");
    let yaml = dir.join("plan.yaml").to_string_lossy().into_owned();
    let world = "tests/data/prior_corridor_before_world.toml";
    let out = cowcatcher(&[
        "world",
        "plan",
        world,
        "--kinds",
        "wall,sofa",
        "--out",
        &yaml,
    ]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("--kinds: `sofa` is not a kind of obstacle"),
        "{}",
        text(&out.stderr)
    );
    let out = cowcatcher(&["world", "plan", world, "--resolution", "0", "--out", &yaml]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("--resolution 0: not a positive number"),
        "{}",
        text(&out.stderr)
    );
    assert!(!Path::new(&yaml).exists());
    std::fs::remove_dir_all(dir).unwrap();
}
