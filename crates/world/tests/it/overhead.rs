//! Ceilings, hanging signs, cables and round table tops, against casts
//! worked out by hand.

use std::path::Path;

use nalgebra::{Point3, Vector3};
use world::{Target, World};

const OVERHEAD: &str = r#"
[[obstacle]]
id = "ceiling"
kind = "ceiling"
min = [-2, -3]
max = [20, 3]
height_m = 2.7

[[obstacle]]
id = "exit_sign"
kind = "sign"
at = [6, 0]
width_m = 0.9
height_m = 0.3
bottom_m = 2.1
hung_from_m = 2.7

[[obstacle]]
id = "cable"
kind = "cable"
from = [9, 0.5, 2.7]
to = [9, 0.5, 1.0]
radius_m = 0.01

[[obstacle]]
id = "cafe"
kind = "table"
top = "round"
size_m = [0.8, 0.8]
at = [12, -1]
height_m = 0.75
base = "pedestal"
"#;

fn world() -> World {
    World::parse(OVERHEAD, Path::new("overhead.toml")).unwrap_or_else(|e| panic!("{e}"))
}

fn hit(w: &World, from: [f64; 3], dir: Vector3<f64>) -> Option<(f64, Target)> {
    w.cast_ray(&Point3::from(from), &dir, 30.0, None)
        .map(|h| (h.range_m, h.target))
}

#[test]
fn a_ceiling_a_sign_a_cable_and_a_round_top_are_where_their_keys_put_them() {
    let w = world();
    let id = |name| Target::Obstacle(w.find(name).unwrap());
    // Straight up from 1 m: the ceiling's underside at 2.7 m.
    let (r, t) = hit(&w, [2.0, 0.0, 1.0], Vector3::z()).unwrap();
    assert_eq!(t, id("ceiling"));
    assert!((r - 1.7).abs() < 1e-5);
    // Along x at 2.25 m: the sign's board (2 cm thick about x = 6).
    let (r, t) = hit(&w, [0.0, 0.0, 2.25], Vector3::x()).unwrap();
    assert_eq!(t, id("exit_sign"));
    assert!((r - 5.99).abs() < 1e-5);
    // At 2.5 m the board is passed over; its cables (at y = ±0.36) are not in the way.
    assert!(hit(&w, [0.0, 0.0, 2.5], Vector3::x()).is_none_or(|(_, t)| t != id("exit_sign")));
    let (_, t) = hit(&w, [0.0, 0.36, 2.5], Vector3::x()).unwrap();
    assert_eq!(t, id("exit_sign"));
    // The cable hangs to 1 m: met at 1.2 m, passed under at 0.9 m.
    let (r, t) = hit(&w, [0.0, 0.5, 1.2], Vector3::x()).unwrap();
    assert_eq!(t, id("cable"));
    assert!((r - 8.99).abs() < 1e-3);
    assert!(hit(&w, [0.0, 0.5, 0.9], Vector3::x()).is_none());
    // The round top: a disc 0.8 m across, so from (12, −3) along +y at
    // 0.74 m the rim is met 2 − 0.4 m on; at (12.35, −3) the disc's chord
    // starts √(0.4² − 0.35²) = 0.194 m before the centre line.
    let (r, t) = hit(&w, [12.0, -3.0, 0.74], Vector3::y()).unwrap();
    assert_eq!(t, id("cafe"));
    assert!((r - 1.6).abs() < 1e-4);
    let (r, _) = hit(&w, [12.35, -3.0, 0.74], Vector3::y()).unwrap();
    assert!((r - (2.0 - (0.4f64.powi(2) - 0.35f64.powi(2)).sqrt())).abs() < 1e-3);
    // Down through a corner of the disc's square (0.49 m from its centre):
    // no top there, only the floor.
    let (r, t) = hit(&w, [12.35, -0.65, 1.0], -Vector3::z()).unwrap();
    assert_eq!((t, (r - 1.0).abs() < 1e-5), (Target::Floor, true));
}

#[test]
fn overhead_mistakes_are_refused_where_they_are_written() {
    for (text, line, why) in [
        (
            "[[obstacle]]\nid = \"s\"\nkind = \"sign\"\nat = [0, 0]\nbottom_m = 2.6\nhung_from_m = 2.7\n",
            "bad.toml:1:",
            "above the 2.7 m it hangs from",
        ),
        (
            "[[obstacle]]\nid = \"c\"\nkind = \"ceiling\"\nmin = [5, 0]\nmax = [1, 3]\n",
            "bad.toml:1:",
            "`min` must lie below and left of `max`",
        ),
        (
            "[[obstacle]]\nid = \"k\"\nkind = \"cable\"\nfrom = [0, 0, 2]\nto = [0, 0, 2]\n",
            "bad.toml:1:",
            "the same point",
        ),
        (
            "[[obstacle]]\nid = \"t\"\nkind = \"table\"\nat = [0, 0]\ntop = \"oval\"\n",
            "bad.toml:5:7",
            "rectangle",
        ),
    ] {
        let err = World::parse(text, Path::new("bad.toml"))
            .unwrap_err()
            .to_string();
        assert!(err.contains(line) && err.contains(why), "{err}");
    }
}

#[test]
fn a_ceiling_turns_about_its_centre() {
    // A slab 4 × 1 m turned 90° about (0, 0): it now runs along y.
    let text = "[[obstacle]]\nid = \"c\"\nkind = \"ceiling\"\nmin = [-2, -0.5]\nmax = [2, 0.5]\n\
                height_m = 2.5\nyaw_deg = 90\n";
    let w = World::parse(text, std::path::Path::new("c.toml")).unwrap();
    let up = |x: f64, y: f64| {
        w.cast_ray(
            &nalgebra::Point3::new(x, y, 1.0),
            &nalgebra::Vector3::z(),
            5.0,
            None,
        )
        .map(|h| h.point.z)
    };
    assert!((up(0.0, 1.9).unwrap() - 2.5).abs() < 1e-5);
    assert_eq!(up(1.9, 0.0), None);
}
