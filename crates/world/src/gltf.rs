//! glTF 2.0 meshes: a `.gltf` file (JSON, its buffers in files beside it
//! or in base64 `data:` URIs) or a `.glb` file (a 12-byte header, a JSON
//! chunk, an optional BIN chunk holding buffer 0).
//!
//! Read: the triangles (modes 4, 5 and 6; points and lines are skipped) of
//! the meshes the default scene shows (`scene`, else scene 0, else every
//! node no node holds as a child, else every mesh), each placed by its
//! node's `matrix` or `translation`/`rotation`/`scale` composed down the
//! hierarchy, in the file's own axes (+Y up; a `mesh` obstacle turns them
//! z up unless its `up` says otherwise) and metres. One object per node,
//! named by the node, else its mesh, else `node N`; a name met again gets
//! " 2", " 3", ….
//!
//! Not read: materials, textures, cameras, animations, skins, morph
//! targets, instancing (`EXT_mesh_gpu_instancing`), sparse accessors,
//! accessors without a bufferView, and the compression and quantization
//! extensions (a file that requires one is refused).

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::Path;

use base64::Engine as _;
use nalgebra::{Matrix4, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;
use serde::de::IgnoredAny;

use crate::meshfile::{MeshFile, count_problem};

type Triangle = [Point3<f64>; 3];

/// The required extensions that change how geometry is stored.
const UNREAD_EXTENSIONS: [&str; 4] = [
    "KHR_draco_mesh_compression",
    "EXT_meshopt_compression",
    "KHR_meshopt_compression",
    "KHR_mesh_quantization",
];

/// The parts of a glTF document that say where triangles are.
#[derive(Deserialize, Default)]
#[serde(rename_all = "camelCase", default)]
struct Gltf {
    scene: Option<usize>,
    scenes: Vec<Scene>,
    nodes: Vec<Node>,
    meshes: Vec<Mesh>,
    accessors: Vec<Accessor>,
    buffer_views: Vec<BufferView>,
    buffers: Vec<Buffer>,
    extensions_required: Vec<String>,
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct Scene {
    nodes: Vec<usize>,
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct Node {
    name: Option<String>,
    mesh: Option<usize>,
    children: Vec<usize>,
    matrix: Option<[f64; 16]>,
    translation: Option<[f64; 3]>,
    rotation: Option<[f64; 4]>,
    scale: Option<[f64; 3]>,
}

#[derive(Deserialize)]
struct Mesh {
    name: Option<String>,
    primitives: Vec<Primitive>,
}

#[derive(Deserialize)]
struct Primitive {
    attributes: BTreeMap<String, usize>,
    indices: Option<usize>,
    #[serde(default = "triangles_mode")]
    mode: u32,
}

/// A primitive's mode when it names none: triangles.
fn triangles_mode() -> u32 {
    4
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct Accessor {
    buffer_view: Option<usize>,
    #[serde(default)]
    byte_offset: usize,
    component_type: u32,
    count: usize,
    #[serde(rename = "type")]
    kind: String,
    sparse: Option<IgnoredAny>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct BufferView {
    buffer: usize,
    #[serde(default)]
    byte_offset: usize,
    byte_length: usize,
    byte_stride: Option<usize>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct Buffer {
    uri: Option<String>,
    byte_length: usize,
}

/// A `.gltf` file's meshes; its buffers are files beside it or `data:`
/// URIs. Errors name the file (and for bad JSON its line and column).
pub fn parse_gltf(bytes: &[u8], path: &Path) -> Result<MeshFile, String> {
    let doc = json(bytes, path, "")?;
    meshes(&doc, path, None).map_err(|e| format!("{}: {e}", path.display()))
}

/// A `.glb` file's meshes; buffer 0 may be its BIN chunk. Errors in the
/// container name their byte offset.
pub fn parse_glb(bytes: &[u8], path: &Path) -> Result<MeshFile, String> {
    let (chunk, bin) = glb_chunks(bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    let doc = json(chunk, path, " (in its JSON chunk)")?;
    meshes(&doc, path, bin).map_err(|e| format!("{}: {e}", path.display()))
}

/// The document in `text`; an error reads `file:line:column: why`.
fn json(text: &[u8], path: &Path, within: &str) -> Result<Gltf, String> {
    serde_json::from_slice(text).map_err(|e| {
        let why = e.to_string();
        let why = why.rsplit_once(" at line ").map_or(why.as_str(), |w| w.0);
        format!(
            "{}:{}:{}: {why}{within}",
            path.display(),
            e.line(),
            e.column()
        )
    })
}

/// A little-endian u32 at byte `at`, when the bytes hold one.
fn u32_at(bytes: &[u8], at: usize) -> Option<usize> {
    let word: [u8; 4] = bytes.get(at..at.checked_add(4)?)?.try_into().ok()?;
    usize::try_from(u32::from_le_bytes(word)).ok()
}

/// A GLB file's JSON chunk and its BIN chunk, if any (other chunks are
/// skipped, as the specification asks).
fn glb_chunks(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), String> {
    const JSON: usize = 0x4E4F_534A;
    const BIN: usize = 0x004E_4942;
    if !bytes.starts_with(b"glTF") {
        return Err("byte 0: not a GLB file (it does not begin with \"glTF\")".into());
    }
    let (Some(version), Some(length)) = (u32_at(bytes, 4), u32_at(bytes, 8)) else {
        return Err(format!(
            "byte {}: the file ends inside its 12-byte GLB header",
            bytes.len()
        ));
    };
    if version != 2 {
        return Err(format!("byte 4: GLB version {version}; only 2 is read"));
    }
    let bytes = bytes.get(..length).ok_or_else(|| {
        format!(
            "byte 8: the header says the file is {length} bytes; it is {}",
            bytes.len()
        )
    })?;
    let (mut at, mut json, mut bin) = (12, None, None);
    while at < bytes.len() {
        let (Some(len), Some(kind)) = (u32_at(bytes, at), u32_at(bytes, at + 4)) else {
            return Err(format!("byte {at}: a chunk header cut short"));
        };
        let data = (at + 8)
            .checked_add(len)
            .and_then(|end| bytes.get(at + 8..end))
            .ok_or_else(|| {
                format!(
                    "byte {at}: a chunk of {len} bytes runs past the file's end (byte {})",
                    bytes.len()
                )
            })?;
        match kind {
            JSON if json.is_none() => json = Some(data),
            _ if json.is_none() => return Err(format!("byte {at}: the first chunk is not JSON")),
            BIN if bin.is_none() => bin = Some(data),
            _ => {}
        }
        at += 8 + len;
    }
    let json = json.ok_or("byte 12: no JSON chunk")?;
    Ok((json, bin))
}

/// The triangles of the meshes the default scene shows, one object per
/// node; errors say what is wrong, without the file's name.
fn meshes(doc: &Gltf, path: &Path, bin: Option<&[u8]>) -> Result<MeshFile, String> {
    if let Some(e) = doc
        .extensions_required
        .iter()
        .find(|e| UNREAD_EXTENSIONS.contains(&e.as_str()))
    {
        return Err(format!(
            "it requires {e}, which is not read (export it uncompressed, with float positions)"
        ));
    }
    let data = doc
        .buffers
        .iter()
        .enumerate()
        .map(|(i, b)| buffer(i, b, path, bin))
        .collect::<Result<Vec<_>, _>>()?;
    // Every buffer holds at least its byteLength (checked by `buffer`).
    let buffers: Vec<&[u8]> = data
        .iter()
        .zip(&doc.buffers)
        .map(|(d, b)| &d[..b.byte_length])
        .collect();
    let instances = instances(doc)?;
    // Counted before any is made: a few bytes may name many triangles.
    if let Some(why) = count_problem(total_count(doc, &buffers, &instances)?) {
        return Err(why);
    }
    let mut local: Vec<Option<Vec<Triangle>>> = vec![None; doc.meshes.len()];
    let mut objects = Vec::new();
    for instance in instances {
        let mesh = match &local[instance.mesh] {
            Some(t) => t,
            None => local[instance.mesh].insert(mesh_triangles(doc, &buffers, instance.mesh)?),
        };
        if !mesh.is_empty() {
            objects.push((instance.name.clone(), placed(&instance, mesh)?));
        }
    }
    Ok(MeshFile { objects })
}

/// How many triangles the instances make, each mesh counted once.
fn total_count(doc: &Gltf, buffers: &[&[u8]], instances: &[Instance]) -> Result<usize, String> {
    let mut counts = vec![None; doc.meshes.len()];
    let mut total = 0usize;
    for instance in instances {
        let count = match counts[instance.mesh] {
            Some(n) => n,
            None => *counts[instance.mesh].insert(mesh_count(doc, buffers, instance.mesh)?),
        };
        total = total.saturating_add(count);
    }
    Ok(total)
}

/// A mesh's triangles where its node puts them.
fn placed(instance: &Instance, mesh: &[Triangle]) -> Result<Vec<Triangle>, String> {
    let placed: Vec<Triangle> = mesh
        .iter()
        .map(|t| t.map(|p| instance.transform.transform_point(&p)))
        .collect();
    if placed.iter().flatten().any(|p| !is_finite(p)) {
        return Err(format!(
            "`{}`: its node's transform puts a vertex at a number that is not finite",
            instance.name
        ));
    }
    Ok(placed)
}

/// Whether every coordinate of `p` is a finite number.
fn is_finite(p: &Point3<f64>) -> bool {
    p.coords.iter().all(|c| c.is_finite())
}

/// Buffer `i`'s bytes: the GLB's BIN chunk, a `data:` URI's, or a file's
/// (its URI relative to the glTF file).
fn buffer<'a>(
    i: usize,
    b: &Buffer,
    path: &Path,
    bin: Option<&'a [u8]>,
) -> Result<Cow<'a, [u8]>, String> {
    let data = match b.uri.as_deref() {
        None if i == 0 => Cow::Borrowed(bin.ok_or(
            "buffer 0 has no uri and the file has no BIN chunk (a .gltf's buffers need one)",
        )?),
        None => {
            return Err(format!(
                "buffer {i} has no uri (only a .glb's buffer 0 may lack one)"
            ));
        }
        Some(uri) if uri.starts_with("data:") => {
            Cow::Owned(data_uri(uri).map_err(|e| format!("buffer {i}: {e}"))?)
        }
        Some(uri) if uri.contains("://") => {
            return Err(format!(
                "buffer {i}: `{uri}`: only files beside the glTF file and data: URIs are read"
            ));
        }
        Some(uri) => {
            let file = path
                .parent()
                .unwrap_or(Path::new("."))
                .join(percent_decoded(uri));
            Cow::Owned(
                std::fs::read(&file)
                    .map_err(|e| format!("buffer {i}: cannot read {}: {e}", file.display()))?,
            )
        }
    };
    if data.len() < b.byte_length {
        return Err(format!(
            "buffer {i} holds {} bytes, fewer than its byteLength {}",
            data.len(),
            b.byte_length
        ));
    }
    Ok(data)
}

/// The bytes of a `data:[type];base64,…` URI.
fn data_uri(uri: &str) -> Result<Vec<u8>, String> {
    let (head, text) = uri
        .split_once(',')
        .ok_or("a data: URI without a comma before its data")?;
    if !head.ends_with(";base64") {
        return Err("only base64 data: URIs are read".into());
    }
    base64::engine::general_purpose::STANDARD
        .decode(text)
        .map_err(|e| format!("its data: URI is not base64: {e}"))
}

/// A URI's path with its `%XX` escapes decoded (`my%20box.bin`).
fn percent_decoded(uri: &str) -> String {
    let mut out = Vec::with_capacity(uri.len());
    let mut rest = uri.as_bytes();
    while let Some((&b, tail)) = rest.split_first() {
        let hex = tail.get(..2).and_then(|h| std::str::from_utf8(h).ok());
        match hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
            Some(v) if b == b'%' => {
                out.push(v);
                rest = &tail[2..];
            }
            _ => {
                out.push(b);
                rest = tail;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// A mesh as a node shows it: the object's name, the mesh, and the
/// node's transform to the file's axes.
struct Instance {
    name: String,
    mesh: usize,
    transform: Matrix4<f64>,
}

/// The meshes of the default scene, depth first from its root nodes, each
/// node's transform composed with its parents'.
fn instances(doc: &Gltf) -> Result<Vec<Instance>, String> {
    let roots: Vec<usize> = match (doc.scene, doc.scenes.first()) {
        (Some(s), _) => {
            let scene = doc
                .scenes
                .get(s)
                .ok_or_else(|| format!("scene {s} does not exist ({} scenes)", doc.scenes.len()))?;
            scene.nodes.clone()
        }
        (None, Some(scene)) => scene.nodes.clone(),
        (None, None) if doc.nodes.is_empty() => {
            return Ok(mesh_instances(doc));
        }
        (None, None) => {
            let children: HashSet<usize> =
                doc.nodes.iter().flat_map(|n| n.children.clone()).collect();
            (0..doc.nodes.len())
                .filter(|n| !children.contains(n))
                .collect()
        }
    };
    let mut names = Names::default();
    let mut seen = vec![false; doc.nodes.len()];
    let mut stack: Vec<(usize, Matrix4<f64>)> = roots
        .iter()
        .rev()
        .map(|&n| (n, Matrix4::identity()))
        .collect();
    let mut out = Vec::new();
    while let Some((n, parent)) = stack.pop() {
        let node = doc
            .nodes
            .get(n)
            .ok_or_else(|| format!("node {n} does not exist ({} nodes)", doc.nodes.len()))?;
        if std::mem::replace(&mut seen[n], true) {
            return Err(format!(
                "node {n} is reached twice (a scene's nodes must form trees)"
            ));
        }
        let transform = parent * local_transform(node).map_err(|e| format!("node {n}: {e}"))?;
        if let Some(m) = node.mesh {
            let mesh = doc.meshes.get(m).ok_or_else(|| {
                format!(
                    "node {n}: mesh {m} does not exist ({} meshes)",
                    doc.meshes.len()
                )
            })?;
            let name = node.name.clone().or_else(|| mesh.name.clone());
            out.push(Instance {
                name: names.distinct(name.unwrap_or_else(|| format!("node {n}"))),
                mesh: m,
                transform,
            });
        }
        stack.extend(node.children.iter().rev().map(|&c| (c, transform)));
    }
    Ok(out)
}

/// Every mesh where the file puts it, for a file of meshes without nodes.
fn mesh_instances(doc: &Gltf) -> Vec<Instance> {
    let mut names = Names::default();
    (doc.meshes.iter().enumerate())
        .map(|(m, mesh)| Instance {
            name: names.distinct(mesh.name.clone().unwrap_or_else(|| format!("mesh {m}"))),
            mesh: m,
            transform: Matrix4::identity(),
        })
        .collect()
}

/// The object names given so far, and the number to try next after each.
#[derive(Default)]
struct Names {
    taken: HashSet<String>,
    next: HashMap<String, usize>,
}

impl Names {
    /// `name`, or when taken `name 2`, `name 3`, … (the first free).
    fn distinct(&mut self, name: String) -> String {
        let mut candidate = name.clone();
        let k = self.next.entry(name.clone()).or_insert(2);
        while self.taken.contains(&candidate) {
            candidate = format!("{name} {k}");
            *k += 1;
        }
        self.taken.insert(candidate.clone());
        candidate
    }
}

/// A node's transform from its own axes to its parent's.
fn local_transform(node: &Node) -> Result<Matrix4<f64>, String> {
    if let Some(m) = node.matrix {
        return Ok(Matrix4::from_column_slice(&m));
    }
    let [x, y, z] = node.translation.unwrap_or([0.0; 3]);
    let [qx, qy, qz, qw] = node.rotation.unwrap_or([0.0, 0.0, 0.0, 1.0]);
    let [sx, sy, sz] = node.scale.unwrap_or([1.0; 3]);
    let q = Quaternion::new(qw, qx, qy, qz);
    if !(1e-9..f64::INFINITY).contains(&q.norm()) {
        return Err(format!(
            "its rotation [{qx}, {qy}, {qz}, {qw}] is not a unit quaternion"
        ));
    }
    Ok(Translation3::new(x, y, z).to_homogeneous()
        * UnitQuaternion::from_quaternion(q).to_homogeneous()
        * Matrix4::new_nonuniform_scaling(&Vector3::new(sx, sy, sz)))
}

/// How many triangles mesh `m` (an index checked by [`instances`]) makes.
fn mesh_count(doc: &Gltf, buffers: &[&[u8]], m: usize) -> Result<usize, String> {
    let mut total = 0usize;
    for (p, primitive) in doc.meshes[m].primitives.iter().enumerate() {
        let count = primitive_count(doc, buffers, primitive)
            .map_err(|e| format!("mesh {m} primitive {p}: {e}"))?;
        total = total.saturating_add(count);
    }
    Ok(total)
}

/// Mesh `m`'s triangles in its own axes.
fn mesh_triangles(doc: &Gltf, buffers: &[&[u8]], m: usize) -> Result<Vec<Triangle>, String> {
    let mut triangles = Vec::new();
    for (p, primitive) in doc.meshes[m].primitives.iter().enumerate() {
        primitive_triangles(doc, buffers, primitive, &mut triangles)
            .map_err(|e| format!("mesh {m} primitive {p}: {e}"))?;
    }
    Ok(triangles)
}

/// The accessor of a primitive's positions.
fn position_accessor(primitive: &Primitive) -> Result<usize, String> {
    primitive
        .attributes
        .get("POSITION")
        .copied()
        .ok_or_else(|| "it has no POSITION attribute".to_string())
}

/// How many triangles a primitive makes (none for points and lines).
fn primitive_count(doc: &Gltf, buffers: &[&[u8]], primitive: &Primitive) -> Result<usize, String> {
    if matches!(primitive.mode, 0..=3) {
        return Ok(0);
    }
    let corners = match primitive.indices {
        Some(i) => Elements::of(doc, buffers, i, Role::Indices)?.count,
        None => Elements::of(doc, buffers, position_accessor(primitive)?, Role::Positions)?.count,
    };
    triangle_count(primitive.mode, corners)
}

/// Appends a primitive's triangles to `out`.
fn primitive_triangles(
    doc: &Gltf,
    buffers: &[&[u8]],
    primitive: &Primitive,
    out: &mut Vec<Triangle>,
) -> Result<(), String> {
    let count = primitive_count(doc, buffers, primitive)?;
    if count == 0 {
        return Ok(());
    }
    let positions = Elements::of(doc, buffers, position_accessor(primitive)?, Role::Positions)?;
    let indices = match primitive.indices {
        Some(i) => Some(Elements::of(doc, buffers, i, Role::Indices)?),
        None => None,
    };
    let point = |corner: usize| {
        let v = indices.as_ref().map_or(Ok(corner), |ix| ix.index(corner))?;
        positions.point(v)
    };
    for k in 0..count {
        let [a, b, c] = triangle(primitive.mode, k);
        out.push([point(a)?, point(b)?, point(c)?]);
    }
    Ok(())
}

/// How many triangles `mode` (4 triangles, 5 a strip, 6 a fan) makes of
/// `corners` corners.
fn triangle_count(mode: u32, corners: usize) -> Result<usize, String> {
    match mode {
        4 => Ok(corners / 3),
        5 | 6 => Ok(corners.saturating_sub(2)),
        m => Err(format!("mode {m} is not a glTF primitive mode (0 to 6)")),
    }
}

/// The corners of triangle `k` of `mode`'s list, as the specification
/// orders them (a strip's odd triangles turned to keep their winding; a
/// fan's about corner 0).
fn triangle(mode: u32, k: usize) -> [usize; 3] {
    match mode {
        4 => [3 * k, 3 * k + 1, 3 * k + 2],
        5 if k.is_multiple_of(2) => [k, k + 1, k + 2],
        5 => [k + 1, k, k + 2],
        _ => [k + 1, k + 2, 0],
    }
}

/// What a primitive reads an accessor for.
#[derive(Clone, Copy)]
enum Role {
    /// FLOAT VEC3 corners.
    Positions,
    /// UNSIGNED_BYTE, SHORT or INT SCALARs: which corner is which.
    Indices,
}

impl Role {
    /// The bytes of an element of accessor `index`, or why its type does
    /// not fit.
    fn element_size(self, index: usize, a: &Accessor) -> Result<usize, String> {
        let (component, kind) = (a.component_type, &a.kind);
        match self {
            Role::Positions if component != 5126 || kind != "VEC3" => Err(format!(
                "accessor {index} (POSITION) is componentType {component} type {kind}; positions must be FLOAT (5126) VEC3 (KHR_mesh_quantization is not read)"
            )),
            Role::Indices if !matches!(component, 5121 | 5123 | 5125) || kind != "SCALAR" => {
                Err(format!(
                    "accessor {index} (indices) is componentType {component} type {kind}; indices must be UNSIGNED_BYTE (5121), UNSIGNED_SHORT (5123) or UNSIGNED_INT (5125) SCALARs"
                ))
            }
            Role::Positions => Ok(12),
            Role::Indices => Ok(match component {
                5121 => 1,
                5123 => 2,
                _ => 4,
            }),
        }
    }
}

/// An accessor's elements: `count` of `size` bytes, `stride` apart, all
/// within `bytes` (checked by [`Elements::of`]).
struct Elements<'a> {
    bytes: &'a [u8],
    count: usize,
    stride: usize,
    size: usize,
}

impl<'a> Elements<'a> {
    /// Accessor `index`'s elements, checked to be of the type `role`
    /// needs, to lie within its bufferView, and the view within its buffer.
    fn of(doc: &Gltf, buffers: &[&'a [u8]], index: usize, role: Role) -> Result<Self, String> {
        let a = doc.accessors.get(index).ok_or_else(|| {
            format!(
                "accessor {index} does not exist ({} accessors)",
                doc.accessors.len()
            )
        })?;
        let size = role.element_size(index, a)?;
        if a.sparse.is_some() {
            return Err(format!(
                "accessor {index} is sparse; sparse accessors are not read"
            ));
        }
        let v = a.buffer_view.ok_or_else(|| {
            format!("accessor {index} has no bufferView; accessors without data are not read")
        })?;
        let view = doc.buffer_views.get(v).ok_or_else(|| {
            format!(
                "accessor {index}: bufferView {v} does not exist ({} bufferViews)",
                doc.buffer_views.len()
            )
        })?;
        let buffer = buffers.get(view.buffer).ok_or_else(|| {
            format!(
                "bufferView {v}: buffer {} does not exist ({} buffers)",
                view.buffer,
                buffers.len()
            )
        })?;
        let view_bytes = (view.byte_offset.checked_add(view.byte_length))
            .and_then(|end| buffer.get(view.byte_offset..end))
            .ok_or_else(|| {
                format!(
                    "bufferView {v}: {} bytes from byte {} run past the end of buffer {} ({} bytes)",
                    view.byte_length,
                    view.byte_offset,
                    view.buffer,
                    buffer.len()
                )
            })?;
        let stride = view.byte_stride.unwrap_or(size);
        if stride < size {
            return Err(format!(
                "accessor {index}: bufferView {v}'s byteStride {stride} is less than its {size}-byte elements"
            ));
        }
        let needed = match a.count {
            0 => Some(0),
            n => (n - 1)
                .checked_mul(stride)
                .and_then(|b| b.checked_add(size)),
        };
        let bytes = needed
            .and_then(|n| a.byte_offset.checked_add(n))
            .and_then(|end| view_bytes.get(a.byte_offset..end))
            .ok_or_else(|| {
                format!(
                    "accessor {index}: its {} elements need {} bytes from byte {} of bufferView {v}, which holds {} (buffer {}: {} bytes)",
                    a.count,
                    needed.map_or_else(|| "more than 2^64".into(), |n| n.to_string()),
                    a.byte_offset,
                    view_bytes.len(),
                    view.buffer,
                    buffer.len()
                )
            })?;
        Ok(Elements {
            bytes,
            count: a.count,
            stride,
            size,
        })
    }

    /// Element `k`'s bytes (`k` below `count`).
    fn element(&self, k: usize) -> &'a [u8] {
        &self.bytes[k * self.stride..k * self.stride + self.size]
    }

    /// Index `k`: which position a corner is.
    fn index(&self, k: usize) -> Result<usize, String> {
        let e = self.element(k);
        Ok(match e.len() {
            1 => usize::from(e[0]),
            2 => usize::from(u16::from_le_bytes([e[0], e[1]])),
            _ => u32_at(e, 0).ok_or("an index cut short")?,
        })
    }

    /// Position `v`, a finite point.
    fn point(&self, v: usize) -> Result<Point3<f64>, String> {
        if v >= self.count {
            return Err(format!("index {v} is past the {} positions", self.count));
        }
        let e = self.element(v);
        let f = |i: usize| f64::from(f32::from_le_bytes([e[i], e[i + 1], e[i + 2], e[i + 3]]));
        let p = Point3::new(f(0), f(4), f(8));
        if !is_finite(&p) {
            return Err(format!("position {v} is not a finite point"));
        }
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A change to make to a test's file.
    type Edit<'a, T> = &'a dyn Fn(&mut T);

    /// cos 45° = sin 45°: a quarter turn's quaternion components.
    const H: &str = "0.7071067811865476";

    /// The unit cube's corners: corner v is (v & 1, v >> 1 & 1, v >> 2 & 1).
    const CUBE: [[f32; 3]; 8] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [0.0, 1.0, 1.0],
        [1.0, 1.0, 1.0],
    ];

    /// The cube's 12 triangles, two a face.
    const CUBE_TRIANGLES: [[u16; 3]; 12] = [
        [0, 2, 3],
        [0, 3, 1],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [2, 6, 7],
        [2, 7, 3],
        [0, 4, 6],
        [0, 6, 2],
        [1, 3, 7],
        [1, 7, 5],
    ];

    /// A glTF document being written: one buffer, its views, accessors.
    #[derive(Default)]
    struct Doc {
        bin: Vec<u8>,
        views: Vec<String>,
        accessors: Vec<String>,
    }

    impl Doc {
        /// Adds `bytes` as a bufferView (4-byte aligned) and an accessor of
        /// `count` elements over it; the accessor's index.
        fn add(&mut self, bytes: &[u8], count: usize, component: u32, kind: &str) -> usize {
            self.bin.resize(self.bin.len().next_multiple_of(4), 0);
            self.views.push(format!(
                r#"{{"buffer":0,"byteOffset":{},"byteLength":{}}}"#,
                self.bin.len(),
                bytes.len()
            ));
            self.bin.extend(bytes);
            self.accessors.push(format!(
                r#"{{"bufferView":{},"componentType":{component},"count":{count},"type":"{kind}"}}"#,
                self.views.len() - 1
            ));
            self.accessors.len() - 1
        }

        fn points(&mut self, points: &[[f32; 3]]) -> usize {
            let bytes: Vec<u8> = points
                .iter()
                .flatten()
                .flat_map(|c| c.to_le_bytes())
                .collect();
            self.add(&bytes, points.len(), 5126, "VEC3")
        }

        fn u16s(&mut self, v: &[u16]) -> usize {
            let bytes: Vec<u8> = v.iter().flat_map(|i| i.to_le_bytes()).collect();
            self.add(&bytes, v.len(), 5123, "SCALAR")
        }

        /// The document: `rest` its further members, buffer 0 at `uri`
        /// (none: a GLB's BIN chunk).
        fn json(&self, rest: &str, uri: Option<&str>) -> String {
            let uri = uri.map_or(String::new(), |u| format!(r#","uri":"{u}""#));
            format!(
                r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"byteLength":{}{uri}}}],"bufferViews":[{}],"accessors":[{}],{rest}}}"#,
                self.bin.len(),
                self.views.join(","),
                self.accessors.join(",")
            )
        }

        /// Reads the document as a `.gltf`, its buffer a data: URI.
        fn gltf(&self, rest: &str) -> Result<MeshFile, String> {
            let uri = format!(
                "data:application/octet-stream;base64,{}",
                base64::engine::general_purpose::STANDARD.encode(&self.bin)
            );
            parse_gltf(self.json(rest, Some(&uri)).as_bytes(), Path::new("t.gltf"))
        }

        /// Reads the document as a `.glb`, its buffer the BIN chunk.
        fn glb(&self, rest: &str) -> Result<MeshFile, String> {
            let file = glb(self.json(rest, None).as_bytes(), Some(&self.bin));
            parse_glb(&file, Path::new("t.glb"))
        }
    }

    /// A GLB file of a JSON chunk and a BIN chunk, each padded to 4 bytes.
    fn glb(json: &[u8], bin: Option<&[u8]>) -> Vec<u8> {
        let chunk = |data: &[u8], kind: &[u8; 4], pad: u8| {
            let mut data = data.to_vec();
            data.resize(data.len().next_multiple_of(4), pad);
            let mut c = (data.len() as u32).to_le_bytes().to_vec();
            c.extend(kind);
            c.extend(data);
            c
        };
        let mut body = chunk(json, b"JSON", b' ');
        if let Some(bin) = bin {
            body.extend(chunk(bin, b"BIN\0", 0));
        }
        let mut file = b"glTF".to_vec();
        file.extend(2u32.to_le_bytes());
        file.extend(((12 + body.len()) as u32).to_le_bytes());
        file.extend(body);
        file
    }

    /// A cube's document: a node "crate" scales it 2 along x, turns it a
    /// quarter about +y and moves it 10 along x.
    fn turned_cube() -> (Doc, String) {
        let mut doc = Doc::default();
        let p = doc.points(&CUBE);
        let i = doc.u16s(CUBE_TRIANGLES.as_flattened());
        let rest = format!(
            r#""meshes":[{{"name":"cube","primitives":[{{"attributes":{{"POSITION":{p}}},"indices":{i}}}]}}],
            "nodes":[{{"name":"crate","mesh":0,"translation":[10,0,0],"rotation":[0,{H},0,{H}],"scale":[2,1,1]}}],
            "scenes":[{{"nodes":[0]}}],"scene":0"#
        );
        (doc, rest)
    }

    /// Checks `mesh` is [`turned_cube`]'s: scaled (2x, y, z), turned
    /// ((x, y, z) → (z, y, −x)) and moved: (10 + z, y, −2x), worked by hand.
    fn assert_turned_cube(mesh: &MeshFile) {
        assert_eq!(mesh.objects.len(), 1);
        assert_eq!(mesh.objects[0].0, "crate");
        let triangles = &mesh.objects[0].1;
        assert_eq!(triangles.len(), 12);
        for (t, corners) in triangles.iter().zip(CUBE_TRIANGLES) {
            for (p, v) in t.iter().zip(corners) {
                let [x, y, z] = CUBE[usize::from(v)].map(f64::from);
                assert_close(p, [10.0 + z, y, -2.0 * x]);
            }
        }
    }

    fn assert_close(p: &Point3<f64>, expected: [f64; 3]) {
        assert!(
            (p - Point3::from(expected)).norm() < 1e-9,
            "{p:?} is not {expected:?}"
        );
    }

    /// The names of a file's objects.
    fn names(mesh: &MeshFile) -> Vec<&str> {
        mesh.objects.iter().map(|(n, _)| n.as_str()).collect()
    }

    #[test]
    fn a_cube_lands_where_its_nodes_translation_rotation_and_scale_put_it() {
        let (doc, rest) = turned_cube();
        assert_turned_cube(&doc.gltf(&rest).unwrap());
    }

    #[test]
    fn a_glb_reads_its_bin_chunk_as_buffer_0() {
        let (doc, rest) = turned_cube();
        assert_turned_cube(&doc.glb(&rest).unwrap());
        // A JSON-only GLB whose buffer is a data: URI reads the same.
        let uri = format!(
            "data:;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&doc.bin)
        );
        let file = glb(doc.json(&rest, Some(&uri)).as_bytes(), None);
        assert_turned_cube(&parse_glb(&file, Path::new("t.glb")).unwrap());
    }

    #[test]
    fn a_data_uri_written_by_hand_holds_one_triangle() {
        // (0, 0, 0), (1, 0, 0), (0, 1, 0) as nine little-endian f32s; no
        // indices: the positions in order; no nodes: the mesh itself.
        let json = r#"{"asset":{"version":"2.0"},
            "buffers":[{"byteLength":36,"uri":"data:application/gltf-buffer;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
            "bufferViews":[{"buffer":0,"byteLength":36}],
            "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],
            "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}]}"#;
        let mesh = parse_gltf(json.as_bytes(), Path::new("t.gltf")).unwrap();
        assert_eq!(names(&mesh), ["mesh 0"]);
        let [a, b, c] = &mesh.objects[0].1[0];
        assert_close(a, [0.0, 0.0, 0.0]);
        assert_close(b, [1.0, 0.0, 0.0]);
        assert_close(c, [0.0, 1.0, 0.0]);
    }

    #[test]
    fn nodes_compose_down_the_hierarchy_by_trs_or_matrix() {
        let mut doc = Doc::default();
        let p = doc.points(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        // The parent doubles and lifts 5 in z; child 1 turns a quarter
        // about +z ((x, y, z) → (−y, x, z)) and moves 1 in x; child 2's
        // matrix (column-major) moves (3, 4, 5).
        let rest = format!(
            r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p}}}}}]}}],
            "nodes":[{{"name":"parent","translation":[0,0,5],"scale":[2,2,2],"children":[1,2]}},
                     {{"name":"turned","mesh":0,"translation":[1,0,0],"rotation":[0,0,{H},{H}]}},
                     {{"mesh":0,"matrix":[1,0,0,0, 0,1,0,0, 0,0,1,0, 3,4,5,1]}}],
            "scenes":[{{"nodes":[0]}}]"#
        );
        let mesh = doc.gltf(&rest).unwrap();
        assert_eq!(names(&mesh), ["turned", "node 2"]);
        let expected = [
            // (1, 0, 0) → (0, 1, 0) + (1, 0, 0) = (1, 1, 0) → ×2 + 5 z.
            [[2.0, 2.0, 5.0], [0.0, 0.0, 5.0], [2.0, 0.0, 7.0]],
            // (1, 0, 0) + (3, 4, 5) = (4, 4, 5) → (8, 8, 10) + 5 z.
            [[8.0, 8.0, 15.0], [6.0, 10.0, 15.0], [6.0, 8.0, 17.0]],
        ];
        for ((_, triangles), want) in mesh.objects.iter().zip(expected) {
            assert_eq!(triangles.len(), 1);
            for (p, w) in triangles[0].iter().zip(want) {
                assert_close(p, w);
            }
        }
    }

    #[test]
    fn strips_and_fans_make_the_triangles_the_specification_lists() {
        let mut doc = Doc::default();
        let points: Vec<[f32; 3]> = (0..5).map(|k| [k as f32, (k % 2) as f32, 0.0]).collect();
        let p = doc.points(&points);
        let strip = doc.add(&[0, 1, 2, 3, 4], 5, 5121, "SCALAR");
        // A strip (u8 indices), a fan (no indices) and lines (skipped).
        let rest = format!(
            r#""meshes":[{{"name":"m","primitives":[
                {{"attributes":{{"POSITION":{p}}},"indices":{strip},"mode":5}},
                {{"attributes":{{"POSITION":{p}}},"mode":6}},
                {{"attributes":{{"POSITION":{p}}},"mode":1}}]}}],
            "nodes":[{{"mesh":0}}]"#
        );
        let mesh = doc.gltf(&rest).unwrap();
        assert_eq!(names(&mesh), ["m"]);
        let want: [[usize; 3]; 6] = [
            [0, 1, 2],
            [2, 1, 3],
            [2, 3, 4],
            [1, 2, 0],
            [2, 3, 0],
            [3, 4, 0],
        ];
        let got = &mesh.objects[0].1;
        assert_eq!(got.len(), want.len());
        for (t, w) in got.iter().zip(want) {
            for (p, v) in t.iter().zip(w) {
                assert_close(p, points[v].map(f64::from));
            }
        }
    }

    #[test]
    fn names_come_from_node_mesh_or_index_and_stay_distinct() {
        let mut doc = Doc::default();
        let p = doc.points(&CUBE[..3]);
        let meshes = format!(
            r#""meshes":[{{"name":"chair","primitives":[{{"attributes":{{"POSITION":{p}}}}}]}}]"#
        );
        let nodes = r#""nodes":[{"name":"hidden","mesh":0},{"mesh":0},{"mesh":0},{"name":"chair 2","mesh":0},{"name":"legs","mesh":0}]"#;
        let read = |rest: &str| names(&doc.gltf(&format!("{meshes},{rest}")).unwrap()).join("|");
        // `scene` picks the scene; names repeated get a number.
        assert_eq!(
            read(&format!(
                r#"{nodes},"scenes":[{{"nodes":[0]}},{{"nodes":[1,2,3]}}],"scene":1"#
            )),
            "chair|chair 2|chair 2 2"
        );
        // No `scene`: scene 0.
        assert_eq!(
            read(&format!(
                r#"{nodes},"scenes":[{{"nodes":[0]}},{{"nodes":[1]}}]"#
            )),
            "hidden"
        );
        // No scenes: every node that is no node's child.
        assert_eq!(
            read(&nodes.replace(
                r#""mesh":0},{"name":"legs""#,
                r#""mesh":0,"children":[4]},{"name":"legs""#
            )),
            "hidden|chair|chair 2|chair 2 2|legs"
        );
        assert_eq!(
            read(r#""nodes":[{"mesh":0,"children":[1]},{"mesh":0}]"#),
            "chair|chair 2"
        );
        // No nodes: every mesh.
        assert_eq!(read(r#""extras":{}"#), "chair");
    }

    /// The error of reading `rest` around the cube (accessor 0 its
    /// corners, 1 its indices) as a .gltf.
    fn cube_error(edit: impl Fn(&mut Doc), rest: &str) -> String {
        let mut doc = Doc::default();
        doc.points(&CUBE);
        doc.u16s(CUBE_TRIANGLES.as_flattened());
        edit(&mut doc);
        doc.gltf(rest).unwrap_err()
    }

    const CUBE_MESH: &str =
        r#""meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}]"#;

    #[test]
    fn broken_indices_and_lengths_are_errors_that_say_which_and_how_much() {
        let none = |_: &mut Doc| {};
        let cases: [(Edit<Doc>, &str, &str); 12] = [
            (
                &none,
                r#""meshes":[{"primitives":[{"attributes":{"POSITION":7}}]}]"#,
                "t.gltf: mesh 0 primitive 0: accessor 7 does not exist (2 accessors)",
            ),
            (
                &|d| {
                    d.accessors[0] =
                        d.accessors[0].replace(r#""bufferView":0"#, r#""bufferView":5"#)
                },
                CUBE_MESH,
                "accessor 0: bufferView 5 does not exist (2 bufferViews)",
            ),
            (
                &|d| d.views[1] = d.views[1].replace(r#""buffer":0"#, r#""buffer":3"#),
                CUBE_MESH,
                "mesh 0 primitive 0: bufferView 1: buffer 3 does not exist (1 buffers)",
            ),
            (
                &|d| d.views[1] = d.views[1].replace("72", "80"),
                CUBE_MESH,
                "bufferView 1: 80 bytes from byte 96 run past the end of buffer 0 (168 bytes)",
            ),
            // 9 positions of 12 bytes: 108, in a view of 96.
            (
                &|d| d.accessors[0] = d.accessors[0].replace(r#""count":8"#, r#""count":9"#),
                CUBE_MESH,
                "accessor 0: its 9 elements need 108 bytes from byte 0 of bufferView 0, which holds 96 (buffer 0: 168 bytes)",
            ),
            (
                &|d| d.accessors[0] = d.accessors[0].replace("}", r#","byteOffset":4}"#),
                CUBE_MESH,
                "accessor 0: its 8 elements need 96 bytes from byte 4 of bufferView 0, which holds 96",
            ),
            (
                &|d| d.accessors[1] = d.accessors[1].replace("5123", "5126"),
                CUBE_MESH,
                "accessor 1 (indices) is componentType 5126 type SCALAR; indices must be UNSIGNED_BYTE (5121), UNSIGNED_SHORT (5123) or UNSIGNED_INT (5125) SCALARs",
            ),
            (
                &|d| d.accessors[0] = d.accessors[0].replace("VEC3", "VEC2"),
                CUBE_MESH,
                "accessor 0 (POSITION) is componentType 5126 type VEC2; positions must be FLOAT",
            ),
            (
                &|d| d.accessors[0] = d.accessors[0].replace("5126", "5123"),
                CUBE_MESH,
                "accessor 0 (POSITION) is componentType 5123 type VEC3; positions must be FLOAT (5126) VEC3",
            ),
            (
                &|d| d.accessors[1] = d.accessors[1].replace("}", r#","sparse":{"count":1}}"#),
                CUBE_MESH,
                "t.gltf: mesh 0 primitive 0: accessor 1 is sparse; sparse accessors are not read",
            ),
            (
                &|d| d.bin[96] = 8,
                CUBE_MESH,
                "mesh 0 primitive 0: index 8 is past the 8 positions",
            ),
            (
                &|d| d.bin[..4].copy_from_slice(&f32::NAN.to_le_bytes()),
                CUBE_MESH,
                "mesh 0 primitive 0: position 0 is not a finite point",
            ),
        ];
        for (edit, rest, want) in cases {
            let err = cube_error(edit, rest);
            assert!(err.contains(want), "{err}\nshould say: {want}");
        }
    }

    #[test]
    fn unread_features_and_broken_scenes_are_refused_by_name() {
        let none = |_: &mut Doc| {};
        for (rest, want) in [
            (
                r#""meshes":[{"primitives":[{"attributes":{"POSITION":0},"mode":9}]}]"#.into(),
                "mesh 0 primitive 0: mode 9 is not a glTF primitive mode (0 to 6)",
            ),
            (
                format!(r#"{CUBE_MESH},"extensionsRequired":["KHR_draco_mesh_compression"]"#),
                "t.gltf: it requires KHR_draco_mesh_compression, which is not read",
            ),
            (
                format!(
                    r#"{CUBE_MESH},"nodes":[{{"mesh":0,"children":[0]}}],"scenes":[{{"nodes":[0]}}]"#
                ),
                "t.gltf: node 0 is reached twice (a scene's nodes must form trees)",
            ),
            (
                format!(r#"{CUBE_MESH},"nodes":[{{"mesh":0,"rotation":[0,0,0,0]}}]"#),
                "node 0: its rotation [0, 0, 0, 0] is not a unit quaternion",
            ),
            (
                format!(r#"{CUBE_MESH},"nodes":[{{"mesh":3}}]"#),
                "node 0: mesh 3 does not exist (1 meshes)",
            ),
            (
                format!(r#"{CUBE_MESH},"scenes":[{{"nodes":[4]}}]"#),
                "node 4 does not exist (0 nodes)",
            ),
            (
                format!(r#"{CUBE_MESH},"scene":2"#),
                "scene 2 does not exist (0 scenes)",
            ),
            (
                r#""meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"mode":1}]}]"#
                    .into(),
                "t.gltf: holds no triangle",
            ),
        ] {
            let err = cube_error(none, &rest);
            assert!(err.contains(want), "{err}\nshould say: {want}");
        }
    }

    #[test]
    fn more_triangles_than_a_mesh_may_hold_are_counted_before_they_are_made() {
        // One corner and a strip of 200 003 u8 indices: 200 001 triangles.
        let mut doc = Doc::default();
        doc.points(&CUBE[..1]);
        let n = crate::meshfile::MAX_TRIANGLES + 3;
        doc.add(&vec![0; n], n, 5121, "SCALAR");
        let err = doc
            .glb(
                r#""meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"mode":5}]}]"#,
            )
            .unwrap_err();
        assert_eq!(
            err,
            "t.glb: 200001 triangles, more than the 200000 a mesh may hold"
        );
    }

    #[test]
    fn bad_json_and_bad_glb_containers_say_where() {
        let err =
            parse_gltf(b"{\"asset\": {},\n  \"nodes\": [,]}", Path::new("t.gltf")).unwrap_err();
        assert_eq!(err, "t.gltf:2:13: expected value");
        let err = parse_gltf(b"{\"nodes\": [{\"mesh\": -1}]}", Path::new("t.gltf")).unwrap_err();
        assert!(
            err.starts_with("t.gltf:1:22: invalid value: integer `-1`"),
            "{err}"
        );
        let mut file = glb(b"{\"nodes\": 3}", None);
        let err = parse_glb(&file, Path::new("t.glb")).unwrap_err();
        assert!(
            err.starts_with("t.glb:1:11: invalid type: integer `3`"),
            "{err}"
        );
        assert!(err.ends_with(" (in its JSON chunk)"), "{err}");
        let cases: [(Edit<Vec<u8>>, &str); 6] = [
            (
                &|f| f[3] = b'X',
                "t.glb: byte 0: not a GLB file (it does not begin with \"glTF\")",
            ),
            (
                &|f| f[4] = 1,
                "t.glb: byte 4: GLB version 1; only 2 is read",
            ),
            (
                &|f| f.truncate(10),
                "t.glb: byte 10: the file ends inside its 12-byte GLB header",
            ),
            (
                &|f| f[8] = 100,
                "t.glb: byte 8: the header says the file is 100 bytes; it is 32",
            ),
            (
                &|f| f[12] = 200,
                "t.glb: byte 12: a chunk of 200 bytes runs past the file's end (byte 32)",
            ),
            (
                &|f| f[16] = b'B',
                "t.glb: byte 12: the first chunk is not JSON",
            ),
        ];
        for (edit, want) in cases {
            let mut bad = file.clone();
            edit(&mut bad);
            assert_eq!(parse_glb(&bad, Path::new("t.glb")).unwrap_err(), want);
        }
        file.truncate(12);
        file[8] = 12;
        assert_eq!(
            parse_glb(&file, Path::new("t.glb")).unwrap_err(),
            "t.glb: byte 12: no JSON chunk"
        );
    }

    #[test]
    fn buffers_that_are_missing_short_or_not_base64_are_named() {
        let doc = Doc::default();
        let read = |json: String| {
            parse_gltf(json.as_bytes(), Path::new("no/such/dir/t.gltf")).unwrap_err()
        };
        let err = read(doc.json(r#""extras":0"#, Some("my%20box.bin")));
        assert!(
            err.starts_with("no/such/dir/t.gltf: buffer 0: cannot read no/such/dir/my box.bin: "),
            "{err}"
        );
        let err = read(doc.json(r#""extras":0"#, Some("data:;base64,@@@@")));
        assert!(
            err.starts_with("no/such/dir/t.gltf: buffer 0: its data: URI is not base64"),
            "{err}"
        );
        let err = read(doc.json(r#""extras":0"#, Some("data:,plain")));
        assert_eq!(
            err,
            "no/such/dir/t.gltf: buffer 0: only base64 data: URIs are read"
        );
        let err = read(doc.json(r#""extras":0"#, Some("https://example.com/a.bin")));
        assert!(
            err.contains("only files beside the glTF file and data: URIs are read"),
            "{err}"
        );
        let err = read(doc.json(r#""extras":0"#, None));
        assert!(
            err.contains("buffer 0 has no uri and the file has no BIN chunk"),
            "{err}"
        );
        let err = read(r#"{"buffers":[{"byteLength":4,"uri":"data:;base64,AAA="}]}"#.into());
        assert_eq!(
            err,
            "no/such/dir/t.gltf: buffer 0 holds 2 bytes, fewer than its byteLength 4"
        );
    }
}
