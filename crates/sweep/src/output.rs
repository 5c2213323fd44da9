//! The output folder: `sweep.csv`, the heatmaps, `summary.md` and the
//! manifest `shard.json`; and merging shards' folders into the whole.

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::SweepError;
use crate::csv;
use crate::figures::{draw, figures};
use crate::plan::GridSpec;
use crate::row::Row;
use crate::shard::Shard;
use crate::summary::summary;

/// The rows.
pub const CSV_FILE: &str = "sweep.csv";
/// The summary.
pub const SUMMARY_FILE: &str = "summary.md";
/// The manifest.
pub const MANIFEST_FILE: &str = "shard.json";
/// The manifest's format version.
pub const MANIFEST_FORMAT: u32 = 1;

/// What a folder holds: which shard of which grid, and how many rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`MANIFEST_FORMAT`].
    pub format: u32,
    /// `K/N` (`1/1` for a whole sweep or a merge).
    pub shard: String,
    /// The whole grid.
    pub grid: GridSpec,
    /// Rows in this folder's `sweep.csv`.
    pub rows: usize,
}

impl Manifest {
    /// The manifest of `shard` of `grid` holding `rows` rows.
    pub fn new(shard: Shard, grid: GridSpec, rows: usize) -> Manifest {
        Manifest {
            format: MANIFEST_FORMAT,
            shard: shard.to_string(),
            grid,
            rows,
        }
    }
}

/// What [`write()`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct Written {
    /// Every file, in the order written.
    pub files: Vec<PathBuf>,
}

/// A grid point as the CSV writes it: scenario, tilt, height, speed.
type Key = (String, String, String, String);

/// Writes a sweep's (or shard's) folder: the CSV in the canonical order,
/// a heatmap per scenario, speed and metric, the summary and the manifest.
/// Figures and summary are made from the rows as read back from the CSV
/// text, so a merge of shards, which has only their CSVs, writes the very
/// same bytes. Files of an earlier sweep in the folder (`sweep.csv`,
/// `summary.md`, `shard.json`, `heatmap-*.png`) are replaced; nothing else
/// is touched.
pub fn write(
    dir: &Path,
    shard: Shard,
    grid: &GridSpec,
    rows: &[Row],
) -> Result<Written, SweepError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SweepError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    remove_earlier_outputs(dir)?;
    let text = csv::write(rows);
    let rows = csv::read(&text).map_err(|e| SweepError::Csv {
        path: dir.join(CSV_FILE),
        line: e.line,
        reason: format!("the rows do not read back: {}", e.reason),
    })?;
    let mut files = Vec::new();
    put(&mut files, &dir.join(CSV_FILE), text.as_bytes())?;
    for figure in figures(grid, &rows, !shard.is_whole()) {
        let path = dir.join(&figure.file_name);
        let rendered = |source| SweepError::Render {
            path: path.clone(),
            source,
        };
        let image = draw(&figure).map_err(rendered)?;
        raster::save_png(&image, &path).map_err(rendered)?;
        files.push(path);
    }
    put(
        &mut files,
        &dir.join(SUMMARY_FILE),
        summary(grid, shard, &rows).as_bytes(),
    )?;
    let manifest = Manifest::new(shard, grid.clone(), rows.len());
    let json = serde_json::to_string_pretty(&manifest).map_err(|e| SweepError::Manifest {
        path: dir.join(MANIFEST_FILE),
        reason: e.to_string(),
    })?;
    put(
        &mut files,
        &dir.join(MANIFEST_FILE),
        (json + "\n").as_bytes(),
    )?;
    Ok(Written { files })
}

fn put(files: &mut Vec<PathBuf>, path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    std::fs::write(path, bytes).map_err(|source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    files.push(path.to_path_buf());
    Ok(())
}

fn remove_earlier_outputs(dir: &Path) -> Result<(), SweepError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SweepError::Io { path, source }
    };
    for entry in std::fs::read_dir(dir).map_err(io(dir))? {
        let entry = entry.map_err(io(dir))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let ours = [CSV_FILE, SUMMARY_FILE, MANIFEST_FILE].contains(&name.as_str())
            || (name.starts_with("heatmap-") && name.ends_with(".png"));
        if ours && entry.path().is_file() {
            std::fs::remove_file(entry.path()).map_err(io(&entry.path()))?;
        }
    }
    Ok(())
}

/// Every grid point's key, in the canonical order.
fn grid_keys(grid: &GridSpec) -> Vec<Key> {
    let mut keys = Vec::new();
    for entry in &grid.scenarios {
        let own = vec![entry.speed_mps.clone()];
        let speeds = grid.speed_mps.as_ref().unwrap_or(&own);
        for t in &grid.tilt_deg {
            for h in &grid.height_m {
                for v in speeds {
                    keys.push((entry.name.clone(), t.clone(), h.clone(), v.clone()));
                }
            }
        }
    }
    keys
}

fn key_text((scenario, t, h, v): &Key) -> String {
    format!("{scenario} at {t}° tilt, {h} m, {v} m/s")
}

/// Reads a folder's manifest.
pub fn read_manifest(dir: &Path) -> Result<Manifest, SweepError> {
    let path = dir.join(MANIFEST_FILE);
    let text = std::fs::read_to_string(&path).map_err(|source| SweepError::Merge(format!(
        "{} has no readable {MANIFEST_FILE} ({source}): it is not the output of `cowcatcher sweep`",
        dir.display()
    )))?;
    let manifest: Manifest = serde_json::from_str(&text).map_err(|e| SweepError::Manifest {
        path: path.clone(),
        reason: e.to_string(),
    })?;
    if manifest.format != MANIFEST_FORMAT {
        return Err(SweepError::Manifest {
            path,
            reason: format!(
                "format {} is not the {MANIFEST_FORMAT} this program reads",
                manifest.format
            ),
        });
    }
    Ok(manifest)
}

/// One shard's folder, read and checked.
struct ShardDir {
    dir: PathBuf,
    shard: Shard,
    manifest: Manifest,
    rows: Vec<Row>,
}

fn read_shard(dir: &Path) -> Result<ShardDir, SweepError> {
    let manifest = read_manifest(dir)?;
    let shard: Shard =
        manifest
            .shard
            .parse()
            .map_err(|e: crate::ShardError| SweepError::Manifest {
                path: dir.join(MANIFEST_FILE),
                reason: e.to_string(),
            })?;
    let path = dir.join(CSV_FILE);
    let text = std::fs::read_to_string(&path).map_err(|source| SweepError::Io {
        path: path.clone(),
        source,
    })?;
    let rows = csv::read(&text).map_err(|e| SweepError::Csv {
        path: path.clone(),
        line: e.line,
        reason: e.reason,
    })?;
    Ok(ShardDir {
        dir: dir.to_path_buf(),
        shard,
        manifest,
        rows,
    })
}

/// Reads shards' folders and checks they make up one sweep exactly once:
/// the same grid (same scenario and world files, axes and version), the
/// same N, every K from 1 to N once, and in each folder exactly the rows
/// of its slice. Returns the grid (as shard 1 recorded it) and all rows.
pub fn merge(dirs: &[PathBuf]) -> Result<(GridSpec, Vec<Row>), SweepError> {
    if dirs.is_empty() {
        return Err(SweepError::Merge("no shard folders to merge".to_string()));
    }
    let mut shards = dirs
        .iter()
        .map(|d| read_shard(d))
        .collect::<Result<Vec<_>, _>>()?;
    check_same_sweep(&shards)?;
    check_complete(&shards)?;
    shards.sort_by_key(|s| s.shard);
    let grid = shards[0].manifest.grid.clone();
    let keys = grid_keys(&grid);
    for s in &shards {
        check_rows(s, &keys)?;
    }
    let rows = shards.into_iter().flat_map(|s| s.rows).collect();
    Ok((grid, rows))
}

fn check_same_sweep(shards: &[ShardDir]) -> Result<(), SweepError> {
    let first = &shards[0];
    for other in &shards[1..] {
        if let Some(difference) = first.manifest.grid.difference(&other.manifest.grid) {
            return Err(SweepError::Merge(format!(
                "{} and {} are not shards of the same sweep: {difference}",
                first.dir.display(),
                other.dir.display()
            )));
        }
        if other.shard.count() != first.shard.count() {
            return Err(SweepError::Merge(format!(
                "{} is shard {} but {} is shard {}: all shards must split the grid the same way",
                first.dir.display(),
                first.shard,
                other.dir.display(),
                other.shard
            )));
        }
    }
    Ok(())
}

fn check_complete(shards: &[ShardDir]) -> Result<(), SweepError> {
    let count = shards[0].shard.count();
    let mut seen: BTreeMap<u32, &Path> = BTreeMap::new();
    for s in shards {
        if let Some(before) = seen.insert(s.shard.index(), &s.dir) {
            return Err(SweepError::Merge(format!(
                "shard {} is given twice: {} and {}",
                s.shard,
                before.display(),
                s.dir.display()
            )));
        }
    }
    let missing: Vec<String> = (1..=count)
        .filter(|k| !seen.contains_key(k))
        .map(|k| format!("{k}/{count}"))
        .collect();
    if !missing.is_empty() {
        let given: Vec<String> = seen
            .iter()
            .map(|(k, d)| format!("{k}/{count} ({})", d.display()))
            .collect();
        return Err(SweepError::Merge(format!(
            "shard{} {} missing; given: {}",
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", "),
            given.join(", ")
        )));
    }
    Ok(())
}

fn check_rows(s: &ShardDir, keys: &[Key]) -> Result<(), SweepError> {
    let expected: Vec<&Key> = keys
        .iter()
        .enumerate()
        .filter(|(i, _)| s.shard.holds(*i))
        .map(|(_, k)| k)
        .collect();
    let wanted: HashSet<&Key> = expected.iter().copied().collect();
    let mut found = HashSet::new();
    let csv = s.dir.join(CSV_FILE);
    for row in &s.rows {
        let key = row.key();
        if !wanted.contains(&key) {
            return Err(SweepError::Merge(format!(
                "{} holds a row that is not in shard {}: {}",
                csv.display(),
                s.shard,
                key_text(&key)
            )));
        }
        if !found.insert(key.clone()) {
            return Err(SweepError::Merge(format!(
                "{} holds the row {} twice",
                csv.display(),
                key_text(&key)
            )));
        }
    }
    let absent: Vec<String> = expected
        .iter()
        .filter(|k| !found.contains(**k))
        .map(|k| key_text(k))
        .collect();
    if !absent.is_empty() {
        return Err(SweepError::Merge(format!(
            "{} lacks {} of the {} rows of shard {}: {}",
            csv.display(),
            absent.len(),
            expected.len(),
            s.shard,
            absent.join("; ")
        )));
    }
    if s.manifest.rows != s.rows.len() {
        return Err(SweepError::Merge(format!(
            "{} says it holds {} rows but {} has {}",
            s.dir.join(MANIFEST_FILE).display(),
            s.manifest.rows,
            csv.display(),
            s.rows.len()
        )));
    }
    Ok(())
}
