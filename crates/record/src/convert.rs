//! Scans, poses and obstacles as Foxglove messages.

use std::f64::consts::FRAC_PI_2;

use foxglove::messages::packed_element_field::NumericType;
use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, FrameTransform, FrameTransforms, KeyValuePair,
    LaserScan, PackedElementField, PointCloud, Pose, Quaternion, SceneEntity, SceneUpdate,
    SpherePrimitive, Timestamp, TriangleListPrimitive, Vector3,
};
use nalgebra::{Isometry3, UnitQuaternion};
use scan::{Mount, Reading, Scan};
use world::{Kind, Obstacle, PartShape, World};

/// The fixed frame: the odometry's floor frame, z = 0 the floor.
pub const WORLD_FRAME: &str = "world";
/// The vehicle's frame: x forward, y left, z up, on the floor.
pub const VEHICLE_FRAME: &str = "base_link";
/// The scanner's frame: x along the 90° beam, y along the 180° beam.
pub const LASER_FRAME: &str = "laser";

/// Nanoseconds of a time in seconds, for MCAP log times: negative and NaN
/// give 0, values past u64 saturate.
pub fn nanos(t_s: f64) -> u64 {
    // `as` saturates and takes NaN to 0.
    (t_s * 1e9).round() as u64
}

/// A Foxglove timestamp of a time in seconds (clamped to 0..2³² s).
pub fn timestamp(t_s: f64) -> Timestamp {
    let ns = nanos(t_s);
    let sec = u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX);
    let nsec = (ns % 1_000_000_000) as u32;
    Timestamp::new_checked(sec, nsec).unwrap_or(Timestamp::MIN)
}

fn vector3(v: &nalgebra::Vector3<f64>) -> Vector3 {
    Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn quaternion(q: &UnitQuaternion<f64>) -> Quaternion {
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

/// The Foxglove pose of an isometry.
pub fn pose(iso: &Isometry3<f64>) -> Pose {
    Pose {
        position: Some(vector3(&iso.translation.vector)),
        orientation: Some(quaternion(&iso.rotation)),
    }
}

/// A pose at `p` with no rotation.
pub fn identity_pose_at(p: [f64; 3]) -> Pose {
    pose(&Isometry3::translation(p[0], p[1], p[2]))
}

/// The LaserScan bearing of a beam at `alpha_rad` in the device's frame:
/// α − 90°, counter-clockwise about the laser's z axis from its x axis
/// (the 90° beam).
pub fn bearing_rad(alpha_rad: f64) -> f64 {
    alpha_rad - FRAC_PI_2
}

/// What a LaserScan range holds for a reading: the range, `+inf` for no
/// echo (REP 117's "nothing within range": no finite point to draw), NaN
/// for dazzled and invalid values (REP 117's erroneous measurement).
pub fn laser_range(reading: Reading) -> f64 {
    match reading {
        Reading::Range(r) => r,
        Reading::NoEcho => f64::INFINITY,
        Reading::Dazzled | Reading::Invalid => f64::NAN,
    }
}

/// The scan as a `foxglove.LaserScan` in the laser frame, stamped at the
/// scan's start. Bearings are the device's angles less 90°, so the 90°
/// beam lies along the laser's x axis.
pub fn laser_scan(scan: &Scan) -> LaserScan {
    let (start, end) = match (scan.beams.first(), scan.beams.last()) {
        (Some(a), Some(b)) => (bearing_rad(a.angle_rad), bearing_rad(b.angle_rad)),
        _ => (0.0, 0.0),
    };
    LaserScan {
        timestamp: Some(timestamp(scan.t_s)),
        frame_id: LASER_FRAME.into(),
        pose: Some(identity_pose_at([0.0; 3])),
        start_angle: start,
        end_angle: end,
        ranges: scan.beams.iter().map(|b| laser_range(b.reading)).collect(),
        intensities: Vec::new(),
    }
}

fn frame_transform(t_s: f64, parent: &str, child: &str, iso: &Isometry3<f64>) -> FrameTransform {
    FrameTransform {
        timestamp: Some(timestamp(t_s)),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: Some(vector3(&iso.translation.vector)),
        rotation: Some(quaternion(&iso.rotation)),
    }
}

/// world → base_link (the vehicle's odometry pose at the scan's start) and
/// base_link → laser (the mount), stamped at the scan's start.
pub fn frame_transforms(scan: &Scan, mount: &Mount) -> FrameTransforms {
    let vehicle = scan.motion.pose_at(scan.t_s).to_isometry3();
    FrameTransforms {
        transforms: vec![
            frame_transform(scan.t_s, WORLD_FRAME, VEHICLE_FRAME, &vehicle),
            frame_transform(
                scan.t_s,
                VEHICLE_FRAME,
                LASER_FRAME,
                &mount.sensor_to_vehicle(),
            ),
        ],
    }
}

/// The scan's returns in the world as [`point_cloud`] packs them: for each
/// beam with a range, placed from the pose at its own time, x, y, z and
/// range as little-endian FLOAT32 ([`POINT_STRIDE`] bytes a point). Both
/// profiles' `/points` carry these bytes.
pub fn point_data(scan: &Scan, mount: &Mount) -> Vec<u8> {
    let mut data = Vec::with_capacity(scan.beams.len() * POINT_STRIDE);
    for beam in &scan.beams {
        let Some(range) = beam.reading.range_m() else {
            continue;
        };
        let vehicle = scan.motion.pose_at(beam.t_s);
        let p = map::beam_endpoint_world(&vehicle, mount, beam.angle_rad, range);
        for v in [p.x, p.y, p.z, range] {
            data.extend_from_slice(&(v as f32).to_le_bytes());
        }
    }
    data
}

/// Bytes per point of `/points`: x, y, z, range as FLOAT32.
pub const POINT_STRIDE: usize = 16;

/// The scan's returns in the world frame: each beam placed from the
/// vehicle pose at its own time (`scan.motion.pose_at(beam.t_s)`) through
/// the mount; beams without a range are left out. Fields `x`, `y`, `z`,
/// `range` (metres, FLOAT32).
pub fn point_cloud(scan: &Scan, mount: &Mount) -> PointCloud {
    let data = point_data(scan, mount);
    let field = |name: &str, offset: u32| PackedElementField {
        name: name.into(),
        offset,
        r#type: NumericType::Float32 as i32,
    };
    PointCloud {
        timestamp: Some(timestamp(scan.t_s)),
        frame_id: WORLD_FRAME.into(),
        pose: Some(identity_pose_at([0.0; 3])),
        point_stride: POINT_STRIDE as u32,
        fields: vec![
            field("x", 0),
            field("y", 4),
            field("z", 8),
            field("range", 12),
        ],
        data: foxglove::bytes::Bytes::from(data),
    }
}

/// What the recorder keeps of one obstacle to draw it: plain data, cheap to
/// copy off the run's thread.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneObstacle {
    /// Its index in the world.
    pub index: u32,
    /// Its id in the world file.
    pub id: String,
    /// Its kind.
    pub kind: Kind,
    /// Its parts' shapes and poses now (people displaced to where they walked).
    pub parts: Vec<(PartShape, Isometry3<f64>, bool)>,
    /// True for an obstacle that moves (a walking person).
    pub moving: bool,
}

impl SceneObstacle {
    /// The obstacle `index` of `world`, placed at the world's current time.
    pub fn of(world: &World, index: u32, obstacle: &Obstacle) -> SceneObstacle {
        let glass = |m| world.material(m).glass.is_some();
        SceneObstacle {
            index,
            id: obstacle.id.clone(),
            kind: obstacle.kind,
            parts: world
                .parts_now(index)
                .map(|p| (p.shape, p.pose, glass(p.material)))
                .collect(),
            moving: obstacle.walk.is_some(),
        }
    }

    /// Every obstacle of `world` (or only the moving ones).
    pub fn all(world: &World, moving_only: bool) -> Vec<SceneObstacle> {
        world
            .obstacles()
            .iter()
            .enumerate()
            .filter(|(_, o)| !moving_only || o.walk.is_some())
            .map(|(i, o)| SceneObstacle::of(world, u32::try_from(i).unwrap_or(u32::MAX), o))
            .collect()
    }
}

/// The colour an obstacle is drawn in: glass clear blue, people orange,
/// walls light grey and see-through, drop-offs dark red, the rest by kind.
pub fn kind_color(kind: Kind, glass: bool) -> Color {
    let rgba = |r, g, b, a| Color { r, g, b, a };
    if glass {
        return rgba(0.55, 0.8, 0.95, 0.3);
    }
    match kind {
        Kind::Wall | Kind::Door | Kind::Pillar => rgba(0.75, 0.75, 0.72, 0.5),
        Kind::Person => rgba(0.95, 0.55, 0.15, 0.9),
        Kind::DropOff => rgba(0.45, 0.05, 0.05, 0.8),
        Kind::Table | Kind::Cart => rgba(0.6, 0.4, 0.2, 0.9),
        Kind::WaterFountain | Kind::Handrail | Kind::Doorknob | Kind::IvPole => {
            rgba(0.7, 0.7, 0.8, 0.95)
        }
        _ => rgba(0.3, 0.6, 0.35, 0.9),
    }
}

/// One obstacle as a scene entity in the world frame, id = its id, with
/// its kind and index as metadata. Capsules are drawn as a cylinder with a
/// ball at each end (Foxglove has no capsule primitive).
pub fn scene_entity(o: &SceneObstacle, t_s: f64) -> SceneEntity {
    let mut entity = SceneEntity {
        timestamp: Some(timestamp(t_s)),
        frame_id: WORLD_FRAME.into(),
        id: o.id.clone(),
        lifetime: None,
        frame_locked: false,
        metadata: vec![
            KeyValuePair {
                key: "kind".into(),
                value: o.kind.as_str().into(),
            },
            KeyValuePair {
                key: "index".into(),
                value: o.index.to_string(),
            },
        ],
        ..SceneEntity::default()
    };
    for (shape, iso, glass) in &o.parts {
        let color = Some(kind_color(o.kind, *glass));
        let size = |x: f64, y: f64, z: f64| Some(Vector3 { x, y, z });
        match *shape {
            PartShape::Cuboid { half_extents: h } => entity.cubes.push(CubePrimitive {
                pose: Some(pose(iso)),
                size: size(2.0 * h.x, 2.0 * h.y, 2.0 * h.z),
                color,
            }),
            PartShape::Cylinder {
                radius,
                half_height,
            } => entity
                .cylinders
                .push(cylinder(iso, radius, half_height, color)),
            PartShape::Sphere { radius } => entity.spheres.push(sphere(iso, radius, color)),
            PartShape::Capsule {
                radius,
                half_height,
            } => {
                entity
                    .cylinders
                    .push(cylinder(iso, radius, half_height, color));
                for end in [-half_height, half_height] {
                    let at = iso * Isometry3::translation(0.0, 0.0, end);
                    entity.spheres.push(sphere(&at, radius, color));
                }
            }
            // A mesh's triangles go into one list, in the world frame.
            PartShape::Triangle { vertices } => {
                if entity.triangles.is_empty() {
                    entity.triangles.push(TriangleListPrimitive {
                        pose: Some(pose(&Isometry3::identity())),
                        color,
                        ..TriangleListPrimitive::default()
                    });
                }
                let list = &mut entity.triangles[0];
                list.points.extend(vertices.iter().map(|v| {
                    let w = iso * v;
                    foxglove::messages::Point3 {
                        x: w.x,
                        y: w.y,
                        z: w.z,
                    }
                }));
            }
        }
    }
    entity
}

fn cylinder(
    iso: &Isometry3<f64>,
    radius: f64,
    half_height: f64,
    color: Option<Color>,
) -> CylinderPrimitive {
    CylinderPrimitive {
        pose: Some(pose(iso)),
        size: Some(Vector3 {
            x: 2.0 * radius,
            y: 2.0 * radius,
            z: 2.0 * half_height,
        }),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color,
    }
}

fn sphere(iso: &Isometry3<f64>, radius: f64, color: Option<Color>) -> SpherePrimitive {
    SpherePrimitive {
        pose: Some(pose(iso)),
        size: Some(Vector3 {
            x: 2.0 * radius,
            y: 2.0 * radius,
            z: 2.0 * radius,
        }),
        color,
    }
}

/// A scene update replacing the entities of these obstacles.
pub fn scene_update(obstacles: &[SceneObstacle], t_s: f64) -> SceneUpdate {
    SceneUpdate {
        deletions: Vec::new(),
        entities: obstacles.iter().map(|o| scene_entity(o, t_s)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timestamps_split_seconds_and_clamp() {
        let t = timestamp(12.25);
        assert_eq!((t.sec(), t.nsec()), (12, 250_000_000));
        assert_eq!(timestamp(-3.0), Timestamp::MIN);
        assert_eq!(timestamp(f64::NAN), Timestamp::MIN);
        assert_eq!(timestamp(1e30).sec(), u32::MAX);
        assert_eq!(nanos(0.026_64), 26_640_000);
    }

    #[test]
    fn the_90_degree_beam_lies_along_the_laser_x_axis() {
        assert_eq!(bearing_rad(FRAC_PI_2), 0.0);
        assert_eq!(bearing_rad(0.0), -FRAC_PI_2);
        assert!((bearing_rad(std::f64::consts::PI) - FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn readings_map_to_rep_117_ranges() {
        assert_eq!(laser_range(Reading::Range(5.291)), 5.291);
        assert_eq!(laser_range(Reading::NoEcho), f64::INFINITY);
        assert!(laser_range(Reading::Dazzled).is_nan());
        assert!(laser_range(Reading::Invalid).is_nan());
    }
}
