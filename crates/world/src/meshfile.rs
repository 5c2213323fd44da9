//! Triangle meshes from files: Wavefront OBJ (`v` and `f` lines, faces
//! fanned into triangles, `o`/`g` names kept), STL (ASCII or binary) and
//! glTF 2.0 (`.gltf` or `.glb`: the default scene's meshes placed by their
//! nodes, one object per node; see [`parse_gltf`]).

use std::path::Path;

use nalgebra::Point3;

pub use crate::gltf::{parse_glb, parse_gltf};

/// The most triangles a mesh file may hold.
pub const MAX_TRIANGLES: usize = 200_000;

/// A mesh's triangles, grouped by the object (OBJ `o` or `g`, glTF node)
/// they belong to.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshFile {
    /// (object name, its triangles), in file order; one unnamed group for
    /// an STL file or an OBJ file without names; one group per glTF node
    /// that shows a mesh, its names distinct.
    pub objects: Vec<(String, Vec<[Point3<f64>; 3]>)>,
}

impl MeshFile {
    /// Every triangle, or those of the object `name` (None when it has no
    /// such object).
    pub fn triangles(&self, name: Option<&str>) -> Option<Vec<[Point3<f64>; 3]>> {
        match name {
            None => Some(self.objects.iter().flat_map(|(_, t)| t.clone()).collect()),
            Some(n) => self
                .objects
                .iter()
                .filter(|(o, _)| o == n)
                .map(|(_, t)| t.clone())
                .reduce(|mut a, b| {
                    a.extend(b);
                    a
                }),
        }
    }
}

/// Reads a mesh file by its extension (`.obj`, `.stl`, `.gltf` or `.glb`);
/// the error says what is wrong, naming the file and the line (OBJ, ASCII
/// STL), line and column (glTF JSON), or byte offset (binary STL, GLB).
pub fn read(path: &Path) -> Result<MeshFile, String> {
    let parse = match extension(path).as_deref() {
        Some("obj") => parse_obj,
        Some("stl") => parse_stl,
        Some("gltf") => parse_gltf,
        Some("glb") => parse_glb,
        _ => {
            return Err(format!(
                "{}: a mesh file must be .obj, .stl, .gltf or .glb",
                path.display()
            ));
        }
    };
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mesh = parse(&bytes, path)?;
    match count_problem(mesh.objects.iter().map(|(_, t)| t.len()).sum()) {
        Some(why) => Err(format!("{}: {why}", path.display())),
        None => Ok(mesh),
    }
}

/// The up axis a mesh file is written in unless a world file says
/// otherwise: "y" for glTF (its specification's +Y up), "z" for the rest.
pub fn default_up(path: &Path) -> &'static str {
    match extension(path).as_deref() {
        Some("gltf" | "glb") => "y",
        _ => "z",
    }
}

/// A path's extension, lowercased.
fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// What is wrong with a mesh of `count` triangles: none, or more than
/// [`MAX_TRIANGLES`].
pub(crate) fn count_problem(count: usize) -> Option<String> {
    if count == 0 {
        return Some("holds no triangle".into());
    }
    (count > MAX_TRIANGLES)
        .then(|| format!("{count} triangles, more than the {MAX_TRIANGLES} a mesh may hold"))
}

/// A Wavefront OBJ file's faces as triangles.
pub fn parse_obj(bytes: &[u8], path: &Path) -> Result<MeshFile, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        format!(
            "{}: not text (byte {}): not an OBJ file",
            path.display(),
            e.valid_up_to()
        )
    })?;
    let mut vertices: Vec<Point3<f64>> = Vec::new();
    let mut mesh = MeshFile::default();
    let mut current = String::new();
    for (i, line) in text.lines().enumerate() {
        let at = |why: String| format!("{}:{}: {why}", path.display(), i + 1);
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let xyz: Vec<f64> = words
                    .take(3)
                    .map(|w| w.parse::<f64>().ok().filter(|v| v.is_finite()))
                    .collect::<Option<_>>()
                    .filter(|v: &Vec<f64>| v.len() == 3)
                    .ok_or_else(|| {
                        at(format!(
                            "`{}`: a vertex needs three finite numbers",
                            line.trim()
                        ))
                    })?;
                vertices.push(Point3::new(xyz[0], xyz[1], xyz[2]));
            }
            Some("f") => {
                let corners = words
                    .map(|w| vertex_index(w, vertices.len()))
                    .collect::<Option<Vec<usize>>>()
                    .filter(|c| c.len() >= 3)
                    .ok_or_else(|| {
                        at(format!(
                            "`{}`: a face needs three or more indices of vertices defined before it",
                            line.trim()
                        ))
                    })?;
                if mesh.objects.last().is_none_or(|(name, _)| *name != current) {
                    mesh.objects.push((current.clone(), Vec::new()));
                }
                let list = &mut mesh.objects.last_mut().expect("just pushed").1;
                for k in 1..corners.len() - 1 {
                    list.push([
                        vertices[corners[0]],
                        vertices[corners[k]],
                        vertices[corners[k + 1]],
                    ]);
                }
            }
            Some("o") | Some("g") => current = words.collect::<Vec<_>>().join(" "),
            _ => {}
        }
    }
    Ok(mesh)
}

/// An OBJ face corner (`7`, `7/1`, `7//3`, `-1`) as a 0-based index.
fn vertex_index(word: &str, defined: usize) -> Option<usize> {
    let first = word.split('/').next()?;
    let i: i64 = first.parse().ok()?;
    let index = if i > 0 {
        usize::try_from(i - 1).ok()?
    } else {
        defined.checked_sub(usize::try_from(-i).ok()?)?
    };
    (index < defined).then_some(index)
}

/// An STL file, ASCII (`solid …`, `vertex x y z`) or binary (80-byte
/// header, a triangle count, 50 bytes a triangle).
pub fn parse_stl(bytes: &[u8], path: &Path) -> Result<MeshFile, String> {
    let binary_len = |n: usize| 84 + 50 * n;
    let count = bytes
        .get(80..84)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as usize);
    let is_binary = count.is_some_and(|n| bytes.len() == binary_len(n));
    if !is_binary && bytes.starts_with(b"solid") {
        return parse_ascii_stl(bytes, path);
    }
    let n = count.ok_or_else(|| {
        format!(
            "{}: {} bytes, shorter than a binary STL's 84-byte header",
            path.display(),
            bytes.len()
        )
    })?;
    if bytes.len() < binary_len(n) {
        return Err(format!(
            "{}: cut short at byte {}: its header promises {n} triangles ({} bytes)",
            path.display(),
            bytes.len(),
            binary_len(n)
        ));
    }
    let f = |at: usize| {
        f64::from(f32::from_le_bytes([
            bytes[at],
            bytes[at + 1],
            bytes[at + 2],
            bytes[at + 3],
        ]))
    };
    let mut triangles = Vec::with_capacity(n.min(MAX_TRIANGLES + 1));
    for k in 0..n.min(MAX_TRIANGLES + 1) {
        let base = 84 + 50 * k + 12;
        let corner =
            |c: usize| Point3::new(f(base + 12 * c), f(base + 12 * c + 4), f(base + 12 * c + 8));
        let t = [corner(0), corner(1), corner(2)];
        if t.iter().any(|p| !p.coords.iter().all(|v| v.is_finite())) {
            return Err(format!(
                "{}: triangle {k} (byte {base}) has a corner that is not a finite number",
                path.display()
            ));
        }
        triangles.push(t);
    }
    Ok(MeshFile {
        objects: vec![(String::new(), triangles)],
    })
}

fn parse_ascii_stl(bytes: &[u8], path: &Path) -> Result<MeshFile, String> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| format!("{}: not text at byte {}", path.display(), e.valid_up_to()))?;
    let mut corners = Vec::new();
    let mut triangles = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("vertex") => {
                let xyz: Option<Vec<f64>> = words
                    .take(3)
                    .map(|w| w.parse::<f64>().ok().filter(|v| v.is_finite()))
                    .collect();
                let xyz = xyz.filter(|v| v.len() == 3).ok_or_else(|| {
                    format!(
                        "{}:{}: `{}`: a vertex needs three finite numbers",
                        path.display(),
                        i + 1,
                        line.trim()
                    )
                })?;
                corners.push(Point3::new(xyz[0], xyz[1], xyz[2]));
            }
            Some("endfacet") => {
                if corners.len() != 3 {
                    return Err(format!(
                        "{}:{}: a facet of {} vertices (an STL facet has 3)",
                        path.display(),
                        i + 1,
                        corners.len()
                    ));
                }
                triangles.push([corners[0], corners[1], corners[2]]);
                corners.clear();
            }
            _ => {}
        }
    }
    Ok(MeshFile {
        objects: vec![(String::new(), triangles)],
    })
}
