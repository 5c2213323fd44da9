//! Finding a bag's MCAP files: a folder with `metadata.yaml`, or one file.

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::error::BagError;

/// The magic every MCAP file starts with.
pub const MCAP_MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> BagError + '_ {
    move |source| BagError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// True when the file at `path` starts with the MCAP magic.
pub fn starts_with_mcap_magic(path: &Path) -> Result<bool, BagError> {
    let mut file = std::fs::File::open(path).map_err(io_error(path))?;
    let mut head = [0u8; 8];
    let mut filled = 0;
    while filled < head.len() {
        let n = file.read(&mut head[filled..]).map_err(io_error(path))?;
        if n == 0 {
            break;
        }
        filled += n;
    }
    Ok(&head == MCAP_MAGIC)
}

/// The MCAP files of the bag at `path`, in reading order.
pub fn bag_files(path: &Path) -> Result<Vec<PathBuf>, BagError> {
    let meta = std::fs::metadata(path).map_err(io_error(path))?;
    if !meta.is_dir() {
        if !starts_with_mcap_magic(path)? {
            return Err(BagError::NotMcap {
                path: path.to_path_buf(),
            });
        }
        return Ok(vec![path.to_path_buf()]);
    }
    let listed = listed_files(path)?;
    if let Some(outside) = listed.iter().find(|name| !inside_the_folder(name)) {
        return Err(BagError::OutsideBag {
            path: path.to_path_buf(),
            listed: outside.clone(),
        });
    }
    let files = if listed.is_empty() {
        mcap_files_by_name(path)?
    } else {
        listed.iter().map(|name| path.join(name)).collect()
    };
    if files.is_empty() {
        return Err(BagError::NoMcapFiles {
            path: path.to_path_buf(),
        });
    }
    for file in &files {
        if !starts_with_mcap_magic(file)? {
            return Err(BagError::NotMcap { path: file.clone() });
        }
    }
    Ok(files)
}

/// True when `name` is a relative path that stays inside its folder (no
/// root, no `..`).
fn inside_the_folder(name: &str) -> bool {
    use std::path::Component;
    Path::new(name)
        .components()
        .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
}

/// The `.mcap` files of a folder, sorted by name.
fn mcap_files_by_name(dir: &Path) -> Result<Vec<PathBuf>, BagError> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io_error(dir))? {
        let path = entry.map_err(io_error(dir))?.path();
        if path.extension().is_some_and(|e| e == "mcap") && path.is_file() {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

/// The files `metadata.yaml` lists under `relative_file_paths`, if it
/// exists and lists any.
fn listed_files(dir: &Path) -> Result<Vec<String>, BagError> {
    let meta = dir.join("metadata.yaml");
    match std::fs::read_to_string(&meta) {
        Ok(text) => Ok(relative_file_paths(&text)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(source) => Err(BagError::Io { path: meta, source }),
    }
}

/// The entries of `relative_file_paths` in a rosbag2 `metadata.yaml`,
/// written as a block list (`- a.mcap` lines) or a flow list (`[a.mcap]`).
/// Only this key is read; the rest of the YAML is not parsed.
pub fn relative_file_paths(yaml: &str) -> Vec<String> {
    let mut lines = yaml.lines();
    let mut out = Vec::new();
    let Some(rest) = lines.find_map(|l| l.trim().strip_prefix("relative_file_paths:")) else {
        return out;
    };
    let rest = rest.trim();
    if let Some(flow) = rest.strip_prefix('[') {
        let flow = flow.split(']').next().unwrap_or("");
        out.extend(flow.split(',').map(unquote).filter(|s| !s.is_empty()));
        return out;
    }
    for line in lines {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        match line.strip_prefix('-') {
            Some(item) => out.push(unquote(item)),
            None => break,
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

fn unquote(s: &str) -> String {
    let s = s.trim();
    let s = s
        .strip_prefix('"')
        .and_then(|s| s.strip_suffix('"'))
        .or_else(|| s.strip_prefix('\'').and_then(|s| s.strip_suffix('\'')))
        .unwrap_or(s);
    s.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_list_styles_are_read() {
        let block = "rosbag2_bagfile_information:\n  version: 5\n  relative_file_paths:\n    - a_0.mcap\n    - \"a_1.mcap\"\n  duration:\n    nanoseconds: 5\n";
        assert_eq!(relative_file_paths(block), ["a_0.mcap", "a_1.mcap"]);
        let flow = "  relative_file_paths: [a_0.mcap, 'a_1.mcap']\n";
        assert_eq!(relative_file_paths(flow), ["a_0.mcap", "a_1.mcap"]);
        assert!(relative_file_paths("version: 5\n").is_empty());
    }
}
