//! A building's mesh as a world: one `mesh` obstacle per object of an OBJ
//! file or per node of a glTF file's default scene (or one for an STL
//! file), its id from the object's name, its kind from the name or a
//! mapping. A glTF file is y up unless told otherwise: its obstacles say
//! `up = "y"`, which turns them z up as they are read.

use std::fmt::Write as _;
use std::path::Path;

use crate::Kind;
use crate::file::mesh_kinds;
use crate::meshfile;

/// What a mesh object stands for, by the words of its name: the first
/// rule whose pattern the lowercased name contains (the mapping's own
/// rules first, then the kinds' names: `glass_wall` before `wall`).
pub fn kind_of(name: &str, rules: &[(String, Kind)]) -> Kind {
    let lower = name.to_lowercase().replace([' ', '-', '.'], "_");
    if let Some((_, kind)) = rules
        .iter()
        .find(|(p, _)| lower.contains(&p.to_lowercase()))
    {
        return *kind;
    }
    let mut kinds: Vec<Kind> = mesh_kinds().collect();
    kinds.sort_by_key(|k| std::cmp::Reverse(k.as_str().len()));
    kinds
        .into_iter()
        .find(|k| *k != Kind::Mesh && lower.contains(k.as_str()))
        .unwrap_or(Kind::Mesh)
}

/// Reads a mapping file: one `pattern = "kind"` line per rule (`#`
/// comments), in order; the error names the file and line.
pub fn read_rules(path: &Path) -> Result<Vec<(String, Kind)>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut rules = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let at = |why: &str| format!("{}:{}: {why}", path.display(), i + 1);
        let (pattern, kind) = line
            .split_once('=')
            .ok_or_else(|| at("a rule is `pattern = \"kind\"`"))?;
        let kind = kind.trim().trim_matches('"');
        let kind = Kind::from_name(kind)
            .filter(|k| mesh_kinds().any(|m| m == *k))
            .ok_or_else(|| {
                at(&format!(
                    "`{kind}` is not a kind a mesh may stand for ({})",
                    mesh_kinds()
                        .map(Kind::as_str)
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })?;
        rules.push((pattern.trim().trim_matches('"').to_string(), kind));
    }
    Ok(rules)
}

/// The text of a world file holding `mesh_path`'s objects, to be written
/// at `out`: each object a `mesh` obstacle in the file's own coordinates
/// (`up` its up axis, by default the file type's: see
/// [`meshfile::default_up`]), `file` relative to the world file's folder.
pub fn world_text(
    mesh_path: &Path,
    out: &Path,
    up: Option<&str>,
    rules: &[(String, Kind)],
) -> Result<String, String> {
    let mesh = meshfile::read(mesh_path)?;
    let up = up.unwrap_or_else(|| meshfile::default_up(mesh_path));
    let folder = out.parent().unwrap_or(Path::new("."));
    let file = relative(mesh_path, folder);
    let stem = mesh_path
        .file_stem()
        .map_or_else(|| "mesh".to_string(), |s| s.to_string_lossy().into_owned());
    let mut text = String::new();
    let _ = writeln!(
        text,
        "# Imported from {}: one obstacle per object, in the file's coordinates.\n\
         name = {:?}\n",
        mesh_path.display(),
        format!("{stem}_imported")
    );
    let mut ids: Vec<String> = Vec::new();
    let names: Vec<&str> = mesh.objects.iter().map(|(n, _)| n.as_str()).collect();
    let mut seen = Vec::new();
    for name in names {
        if seen.contains(&name) {
            continue;
        }
        seen.push(name);
        let id = unique_id(name, &stem, &ids);
        ids.push(id.clone());
        let kind = kind_of(name, rules);
        let _ = writeln!(text, "[[obstacle]]\nid = {id:?}\nkind = \"mesh\"");
        if kind != Kind::Mesh {
            let _ = writeln!(text, "as_kind = \"{}\"", kind.as_str());
        }
        let _ = writeln!(text, "file = {file:?}");
        if !name.is_empty() {
            let _ = writeln!(text, "object = {name:?}");
        }
        if kind == Kind::GlassWall {
            let _ = writeln!(text, "material = \"glass\"");
        }
        let _ = writeln!(text, "up = \"{up}\"\nat = [0, 0]\nground = false\n");
    }
    Ok(text)
}

/// An obstacle id from an object's name: letters, digits, `_`, `-`, `.`,
/// the rest as `_`; the file's stem for an unnamed object; made unique.
fn unique_id(name: &str, stem: &str, taken: &[String]) -> String {
    let base: String = if name.is_empty() { stem } else { name }
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || matches!(c, '_' | '-' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    let mut id = base.clone();
    let mut k = 2;
    while taken.contains(&id) {
        id = format!("{base}_{k}");
        k += 1;
    }
    id
}

/// `path` as seen from `folder` when it lies under it, else absolute.
fn relative(path: &Path, folder: &Path) -> String {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (p, f) = (abs(path), abs(folder));
    match p.strip_prefix(&f) {
        Ok(rel) => rel.display().to_string(),
        Err(_) => p.display().to_string(),
    }
}
