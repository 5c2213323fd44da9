//! Wavefront OBJ export: every part as triangles, in world coordinates.

use std::f64::consts::{FRAC_PI_2, TAU};
use std::io::{self, Write};

use nalgebra::{Isometry3, Point3, Vector3};

use crate::{ObstacleIndex, Part, PartShape, World};

/// Segments around cylinders, spheres and capsules.
const SEGMENTS: usize = 24;
/// Latitude bands of a sphere (a capsule has two halves of these).
const LATITUDES: usize = 12;

/// Triangles with per-vertex normals, in one frame.
#[derive(Default)]
struct Mesh {
    positions: Vec<Point3<f64>>,
    normals: Vec<Vector3<f64>>,
    /// Vertex indices (positions and normals share them), counter-clockwise
    /// seen from outside.
    triangles: Vec<[usize; 3]>,
}

impl Mesh {
    fn vertex(&mut self, p: Point3<f64>, n: Vector3<f64>) -> usize {
        self.positions.push(p);
        self.normals.push(n);
        self.positions.len() - 1
    }

    fn transformed(mut self, pose: &Isometry3<f64>) -> Mesh {
        for p in &mut self.positions {
            *p = pose * *p;
        }
        for n in &mut self.normals {
            *n = pose * *n;
        }
        self
    }
}

/// One profile point of a surface of revolution about z: radius, height,
/// and the normal's radial and vertical components.
type Profile = (f64, f64, f64, f64);

/// A surface of revolution from bands between profile points, the profile
/// running counter-clockwise in the (r, z) half plane (bottom to top).
fn lathe(bands: &[(Profile, Profile)]) -> Mesh {
    let mut mesh = Mesh::default();
    let ring = |mesh: &mut Mesh, (r, z, nr, nz): Profile| -> Vec<usize> {
        (0..SEGMENTS)
            .map(|i| {
                let (s, c) = (TAU * i as f64 / SEGMENTS as f64).sin_cos();
                mesh.vertex(
                    Point3::new(r * c, r * s, z),
                    Vector3::new(nr * c, nr * s, nz),
                )
            })
            .collect()
    };
    for &(a, b) in bands {
        let (ra, rb) = (ring(&mut mesh, a), ring(&mut mesh, b));
        for i in 0..SEGMENTS {
            let j = (i + 1) % SEGMENTS;
            if a.0 > 1e-9 {
                mesh.triangles.push([ra[i], ra[j], rb[j]]);
            }
            if b.0 > 1e-9 {
                mesh.triangles.push([ra[i], rb[j], rb[i]]);
            }
        }
    }
    mesh
}

/// Bands of a sphere of radius `r`, the lower half shifted by `-h` and the
/// upper by `+h` (a capsule; `h = 0` for a sphere).
fn sphere_bands(r: f64, h: f64) -> Vec<(Profile, Profile)> {
    let point = |lat: f64, shift: f64| {
        let (s, c) = lat.sin_cos();
        (r * c, r * s + shift, c, s)
    };
    let half = LATITUDES / 2;
    let lat = |k: usize| -FRAC_PI_2 + std::f64::consts::PI * k as f64 / LATITUDES as f64;
    let mut bands = Vec::new();
    for k in 0..LATITUDES {
        let shift = if k < half { -h } else { h };
        bands.push((point(lat(k), shift), point(lat(k + 1), shift)));
        if k + 1 == half && h > 0.0 {
            bands.push((point(0.0, -h), point(0.0, h)));
        }
    }
    bands
}

fn cylinder(r: f64, h: f64) -> Mesh {
    lathe(&[
        ((0.0, -h, 0.0, -1.0), (r, -h, 0.0, -1.0)),
        ((r, -h, 1.0, 0.0), (r, h, 1.0, 0.0)),
        ((r, h, 0.0, 1.0), (0.0, h, 0.0, 1.0)),
    ])
}

fn cuboid(h: &Vector3<f64>) -> Mesh {
    let mut mesh = Mesh::default();
    let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
    // For each face: its normal axis and sign, and tangents a, b with a × b = n.
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let n = axes[axis] * sign;
            let (mut a, mut b) = (axes[(axis + 1) % 3], axes[(axis + 2) % 3]);
            if sign < 0.0 {
                std::mem::swap(&mut a, &mut b);
            }
            let corner = |sa: f64, sb: f64| {
                Point3::from(n.component_mul(h) + a.component_mul(h) * sa + b.component_mul(h) * sb)
            };
            let v: Vec<usize> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .into_iter()
                .map(|(sa, sb)| mesh.vertex(corner(sa, sb), n))
                .collect();
            mesh.triangles.push([v[0], v[1], v[2]]);
            mesh.triangles.push([v[0], v[2], v[3]]);
        }
    }
    mesh
}

/// One triangle, its normal by its corners' order.
fn triangle(vertices: &[Point3<f64>; 3]) -> Mesh {
    let n = (vertices[1] - vertices[0])
        .cross(&(vertices[2] - vertices[0]))
        .try_normalize(1e-12)
        .unwrap_or_else(Vector3::z);
    let mut mesh = Mesh {
        positions: Vec::new(),
        normals: Vec::new(),
        triangles: Vec::new(),
    };
    let v = vertices.map(|p| mesh.vertex(p, n));
    mesh.triangles.push(v);
    mesh
}

fn part_mesh(part: &Part) -> Mesh {
    let local = match part.shape {
        PartShape::Cuboid { half_extents } => cuboid(&half_extents),
        PartShape::Cylinder {
            radius,
            half_height,
        } => cylinder(radius, half_height),
        PartShape::Sphere { radius } => lathe(&sphere_bands(radius, 0.0)),
        PartShape::Capsule {
            radius,
            half_height,
        } => lathe(&sphere_bands(radius, half_height)),
        PartShape::Triangle { vertices } => triangle(&vertices),
    };
    local.transformed(&part.pose)
}

/// Writes OBJ objects, keeping count of the vertices written so far.
struct ObjWriter<'w, W: Write> {
    out: &'w mut W,
    written: usize,
}

impl<W: Write> ObjWriter<'_, W> {
    fn object(&mut self, name: &str, meshes: impl Iterator<Item = Mesh>) -> io::Result<()> {
        writeln!(self.out, "o {}", name.replace(char::is_whitespace, "_"))?;
        for mesh in meshes {
            for p in &mesh.positions {
                writeln!(self.out, "v {:.6} {:.6} {:.6}", p.x, p.y, p.z)?;
            }
            for n in &mesh.normals {
                writeln!(self.out, "vn {:.6} {:.6} {:.6}", n.x, n.y, n.z)?;
            }
            for t in &mesh.triangles {
                let [a, b, c] = t.map(|i| i + self.written + 1);
                writeln!(self.out, "f {a}//{a} {b}//{b} {c}//{c}")?;
            }
            self.written += mesh.positions.len();
        }
        Ok(())
    }
}

impl World {
    /// Writes the world's geometry as Wavefront OBJ: `o floor` (its slabs),
    /// then one `o <id>` per obstacle, every part as triangles with vertex
    /// normals, in world coordinates (metres, z up: import into Blender with
    /// "Up: Z"), people where they are now.
    pub fn write_obj(&self, out: &mut impl Write) -> io::Result<()> {
        writeln!(out, "# cowcatcher world \"{}\": Wavefront OBJ", self.name)?;
        writeln!(
            out,
            "# world coordinates in metres, z up (REP 103: x forward, y left); people at t = {} s",
            self.time_s
        )?;
        let mut writer = ObjWriter { out, written: 0 };
        let slabs = self.floor_parts().map(|slab| part_mesh(&slab));
        writer.object("floor", slabs)?;
        for (i, obstacle) in self.obstacles.iter().enumerate() {
            let parts = self.parts_now(i as ObstacleIndex);
            writer.object(&obstacle.id, parts.map(|p| part_mesh(&p)))?;
        }
        writer.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Twice the signed volume enclosed by a closed mesh (divergence theorem),
    /// times 3: positive when the triangles wind outward.
    fn volume(mesh: &Mesh) -> f64 {
        mesh.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| mesh.positions[i].coords);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum()
    }

    #[test]
    fn a_cuboid_mesh_encloses_its_volume_outward() {
        let mesh = cuboid(&Vector3::new(1.0, 0.5, 0.25));
        assert_eq!(mesh.triangles.len(), 12);
        assert!((volume(&mesh) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn round_meshes_wind_outward_and_approach_their_volume() {
        // A 24-gon prism holds 24/(2π) · sin(2π/24) ≈ 98.9 % of the cylinder.
        let polygon = SEGMENTS as f64 / TAU * (TAU / SEGMENTS as f64).sin();
        let v = volume(&cylinder(0.5, 1.0));
        assert!(
            (v - polygon * std::f64::consts::PI * 0.25 * 2.0).abs() < 1e-9,
            "{v}"
        );
        let sphere = 4.0 / 3.0 * std::f64::consts::PI;
        let v = volume(&lathe(&sphere_bands(1.0, 0.0)));
        assert!(v > 0.95 * sphere && v < sphere, "{v}");
        let capsule = sphere + std::f64::consts::PI * 2.0;
        let v = volume(&lathe(&sphere_bands(1.0, 1.0)));
        assert!(v > 0.95 * capsule && v < capsule, "{v}");
    }
}
