//! People who pause, change pace, swing their legs and stand in groups,
//! against positions worked out by hand, through the world's rapier casts.

use std::path::Path;

use nalgebra::{Point3, Vector3};
use world::{Target, World};

fn world(text: &str) -> World {
    World::parse(text, Path::new("people.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// The range along x at height `z` from x = −5 to the first part of `id`.
fn range_to(w: &World, y: f64, z: f64) -> Option<(f64, Target)> {
    w.cast_ray(&Point3::new(-5.0, y, z), &Vector3::x(), 40.0, None)
        .map(|h| (h.range_m, h.target))
}

#[test]
fn a_walker_pauses_at_its_points_and_walks_each_leg_at_its_speed() {
    // Out along y = 0: 10 m at 2 m/s (5 s), 3 s standing at (10, 0), then
    // back, that leg again at its 2 m/s. Legs rigid, so the torso (radius
    // 0.14) leads at x − 0.14 seen from x = −5 at 1.2 m.
    let mut w = world(
        r#"
[[obstacle]]
id = "p"
kind = "person"
swing_legs = false
walk = { path = [[0, 0], [10, 0]], mode = "back_and_forth", leg_speeds_mps = [2], pause_s = [0, 3] }
"#,
    );
    let torso_at = |w: &World| range_to(w, 0.0, 1.2).map(|(r, _)| r - 5.0 + 0.14);
    for (t, x) in [(2.0, 4.0), (5.5, 10.0), (7.9, 10.0), (10.0, 6.0)] {
        w.set_time(t);
        let got = torso_at(&w).unwrap();
        assert!((got - x).abs() < 1e-5, "t = {t}: {got} vs {x}");
    }
}

#[test]
fn swinging_legs_are_where_the_gait_puts_them_for_the_scanner() {
    // A 1.7 m walker at 1 m/s along y = 0 from x = 0: half a step in
    // (0.349 m, t = 0.349 s) its legs (radius 0.075, at y = ±0.1) are
    // swung ±25.8° about the hips at 0.8 m. At shin height (0.3 m) the
    // forward leg's axis is 0.5 m below the hip, so 0.5 tan 25.8° = 0.242 m
    // ahead of the hip, the other as far behind: level beams from x = −5
    // at y = 0.1 and y = −0.1 meet the front and the rear leg.
    let mut w = world(
        r#"
[[obstacle]]
id = "p"
kind = "person"
walk = { path = [[0, 0], [30, 0]], speed_mps = 1.0 }
"#,
    );
    let step: f64 = 0.41 * 1.7;
    let swing = (step / (2.0 * 0.8)).asin();
    let t = 0.5 * step;
    w.set_time(t);
    let offset = 0.5 * swing.tan();
    // The leg is a tilted cylinder: its near face at shin height lies
    // 0.075 / cos(swing) before its axis.
    let near = 0.075 / swing.cos();
    let (rear, _) = range_to(&w, -0.1, 0.3).unwrap();
    let (front, _) = range_to(&w, 0.1, 0.3).unwrap();
    assert!((rear - (5.0 + t - offset - near)).abs() < 2e-3, "{rear}");
    assert!((front - (5.0 + t + offset - near)).abs() < 2e-3, "{front}");
    // A whole step on, the legs stand together under the hips.
    w.set_time(step);
    let (a, _) = range_to(&w, -0.1, 0.3).unwrap();
    let (b, _) = range_to(&w, 0.1, 0.3).unwrap();
    assert!((a - b).abs() < 1e-4 && (a - (5.0 + step - 0.075)).abs() < 1e-4);
}

#[test]
fn a_group_stands_in_a_ring_facing_its_centre() {
    let w = world(
        r#"
[[obstacle]]
id = "chat"
kind = "person"
at = [5, 0]
group = { count = 4, radius_m = 0.6 }
"#,
    );
    let chat = w.find("chat").unwrap();
    // Six parts a person, four people; one at (5.6, 0), one at (4.4, 0).
    assert_eq!(w.obstacles()[chat as usize].parts.len(), 24);
    let (r, target) = range_to(&w, 0.0, 1.2).unwrap();
    assert_eq!(target, Target::Obstacle(chat));
    assert!((r - (5.0 + 4.4 - 0.14)).abs() < 1e-5, "{r}");
    // Nobody stands in the middle.
    assert!(w.surface_height_at(5.0, 0.0) < 1e-6);
}

#[test]
fn bad_walks_and_groups_are_refused_where_they_are_written() {
    let err = World::parse(
        r#"
[[obstacle]]
id = "p"
kind = "person"
walk = { path = [[0, 0], [10, 0], [10, 5]], leg_speeds_mps = [1, 1], pause_s = [1, 2] }
"#,
        Path::new("bad.toml"),
    )
    .unwrap_err()
    .to_string();
    // A loop has three legs (the closing one too) and three points.
    assert!(err.contains("bad.toml:5:"), "{err}");
    assert!(err.contains("one value per leg: 3, found 2"), "{err}");
    assert!(
        err.contains("one value per path point: 3, found 2"),
        "{err}"
    );
    let err = World::parse(
        "[[obstacle]]\nid = \"g\"\nkind = \"person\"\nwalk = { path = [[0, 0], [1, 0]] }\ngroup = { count = 3 }\n",
        Path::new("bad.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("bad.toml:5:"), "{err}");
    assert!(err.contains("a group stands"), "{err}");
}

#[test]
fn a_walker_who_made_way_stands_where_it_waited_off_its_path_for_casts_and_bodies() {
    // Out along y = 0 at 2 m/s, rigid legs: at t = 3 s it would be at
    // x = 6. Having waited 1 s and stepped 0.5 m to +y it stands at x = 4,
    // y = 0.5: a level ray along y = 0 misses it, one along y = 0.5 meets
    // its torso (radius 0.14) at x = 4 − 0.14.
    let mut w = world(
        r#"
[[obstacle]]
id = "p"
kind = "person"
swing_legs = false
walk = { path = [[0, 0], [20, 0]], speed_mps = 2.0 }
"#,
    );
    let p = w.find("p").unwrap();
    w.set_detour(
        p,
        world::Detour {
            waited_s: 1.0,
            aside_m: [0.0, 0.5],
        },
    );
    w.set_time(3.0);
    assert_eq!(w.walk_time_s(p, 3.0), 2.0);
    let (xy, heading) = w.person_at(p, 3.0).unwrap();
    assert!((xy[0] - 4.0).abs() < 1e-12 && (xy[1] - 0.5).abs() < 1e-12 && heading == 0.0);
    assert!(range_to(&w, 0.0, 1.2).is_none_or(|(r, _)| r > 20.0));
    let (r, target) = range_to(&w, 0.5, 1.2).unwrap();
    assert_eq!(target, Target::Obstacle(p));
    assert!((r - 5.0 - (4.0 - 0.14)).abs() < 1e-5, "{r}");
    // A 0.2 m box just short of the torso's front (x 3.66..3.84) does not
    // touch it; moved 3 cm on, it does. At t = 3 s as the world stands,
    // and at any other time where the walk (and the detour) put it.
    let body = |x: f64| nalgebra::Isometry3::translation(x, 0.5, 1.2);
    assert!(!w.touches_box(p, 3.0, &body(3.75), [0.09, 0.09, 0.09]));
    assert!(w.touches_box(p, 3.0, &body(3.78), [0.09, 0.09, 0.09]));
    assert!(w.touches_box(p, 2.5, &body(2.78), [0.09, 0.09, 0.09]));
    // Nothing else has a detour.
    assert_eq!(w.detour(p + 1), world::Detour::default());
}
