//! Where a recording may be written: never over one of the run's inputs,
//! never over a file that is not an MCAP recording (or, for a ROS 2 bag,
//! into a folder that holds something else); and where the recordings of
//! several scenario runs go.

use std::path::{Path, PathBuf};

use scenario::Scenario;

use crate::bag_folder::BAG_METADATA;
use crate::file::is_mcap_file;
use crate::recorder::Profile;

/// Why a recording may not be written where asked.
#[derive(Debug, thiserror::Error)]
pub enum TargetError {
    /// The target is one of the run's inputs.
    #[error("refusing to record to {path}: it is the input {input}")]
    Input {
        /// The target.
        path: PathBuf,
        /// The input it is.
        input: PathBuf,
    },
    /// The target exists and is a folder (or something else not a file).
    #[error("refusing to record to {path}: it exists and is not a file")]
    NotAFile {
        /// The target.
        path: PathBuf,
    },
    /// The target exists and is not a recording: it is left alone.
    #[error(
        "refusing to record to {path}: it exists and is not an MCAP recording (not overwriting it)"
    )]
    NotARecording {
        /// The target.
        path: PathBuf,
    },
    /// A ROS 2 bag was to be written where a file is.
    #[error("refusing to record a ROS 2 bag to {path}: it exists and is a file, not a bag folder")]
    NotAFolder {
        /// The target.
        path: PathBuf,
    },
    /// A ROS 2 bag was to be written into a folder that holds other things.
    #[error(
        "refusing to record a ROS 2 bag to {path}: the folder holds other files and no {BAG_METADATA} (not writing into it)"
    )]
    NotABag {
        /// The target.
        path: PathBuf,
    },
    /// The folder for several recordings could not be made.
    #[error("cannot create the folder {path}")]
    CreateFolder {
        /// The folder.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Several scenarios were to be recorded into a file.
    #[error(
        "--record {path}: several scenarios need a folder (one recording each), and this is a file"
    )]
    FolderIsAFile {
        /// The file.
        path: PathBuf,
    },
    /// Two scenarios share a name, so their recordings would share a file.
    #[error("{first} and {second} are both named `{name}`: their recordings would both be {path}")]
    SameName {
        /// The first scenario file.
        first: PathBuf,
        /// The second scenario file.
        second: PathBuf,
        /// Their name.
        name: String,
        /// The recording both would be.
        path: PathBuf,
    },
}

/// What is at a target that may be written.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// Nothing yet.
    New,
    /// An earlier recording, which the new one replaces.
    Replaces,
}

fn refuse_inputs(path: &Path, inputs: &[&Path]) -> Result<(), TargetError> {
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    };
    match inputs.iter().find(|i| same(path, i)) {
        Some(input) => Err(TargetError::Input {
            path: path.to_path_buf(),
            input: input.to_path_buf(),
        }),
        None => Ok(()),
    }
}

/// Checks that a recording of `profile` may be written at `path`: a
/// file ([`check_target`]) or a ROS 2 bag folder ([`check_bag_target`]).
pub fn check_target_for(
    profile: Profile,
    path: &Path,
    inputs: &[&Path],
) -> Result<Target, TargetError> {
    match profile {
        Profile::Foxglove => check_target(path, inputs),
        Profile::Ros2 => check_bag_target(path, inputs),
    }
}

/// Checks that a ROS 2 bag may be written at the folder `path`: not one
/// of `inputs`, not a file, not a folder of other things (an empty one is
/// used). Says whether it replaces an earlier bag (a folder with
/// `metadata.yaml`).
pub fn check_bag_target(path: &Path, inputs: &[&Path]) -> Result<Target, TargetError> {
    refuse_inputs(path, inputs)?;
    let Ok(meta) = std::fs::metadata(path) else {
        return Ok(Target::New);
    };
    if !meta.is_dir() {
        return Err(TargetError::NotAFolder {
            path: path.to_path_buf(),
        });
    }
    if path.join(BAG_METADATA).is_file() {
        return Ok(Target::Replaces);
    }
    match std::fs::read_dir(path).map(|mut d| d.next().is_none()) {
        Ok(true) => Ok(Target::New),
        _ => Err(TargetError::NotABag {
            path: path.to_path_buf(),
        }),
    }
}

/// Checks that a recording may be written at `path`: never over one of
/// `inputs`, never over a file that is not an MCAP recording. Says whether
/// it replaces an earlier recording.
pub fn check_target(path: &Path, inputs: &[&Path]) -> Result<Target, TargetError> {
    refuse_inputs(path, inputs)?;
    let Ok(meta) = std::fs::metadata(path) else {
        return Ok(Target::New);
    };
    if !meta.is_file() {
        return Err(TargetError::NotAFile {
            path: path.to_path_buf(),
        });
    }
    if !is_mcap_file(path) {
        return Err(TargetError::NotARecording {
            path: path.to_path_buf(),
        });
    }
    Ok(Target::Replaces)
}

/// Where the recordings of a run of several scenarios go
/// ([`RunTargets::plan`]), checked before anything runs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunTargets {
    /// The folder made for the recordings, when it was missing.
    pub created_folder: Option<PathBuf>,
    /// One recording per scenario, in their order, and what it replaces.
    pub targets: Vec<(PathBuf, Target)>,
}

impl RunTargets {
    /// Where the recordings of `scenarios` go when asked to record to
    /// `out`: `out` itself for one scenario (unless it is a folder; for a
    /// ROS 2 bag, a folder that is not a bag), else one `NAME.mcap` (a
    /// bag folder `NAME` for ROS 2) per scenario in the folder `out` (made
    /// if missing). Each is checked with [`check_target_for`] against its
    /// scenario's and world's files.
    pub fn plan(
        out: &Path,
        scenarios: &[Scenario],
        profile: Profile,
    ) -> Result<RunTargets, TargetError> {
        let mut created_folder = None;
        let holds_recordings = match profile {
            Profile::Foxglove => out.is_dir(),
            Profile::Ros2 => out.is_dir() && !out.join(BAG_METADATA).is_file(),
        };
        let paths = if scenarios.len() == 1 && !holds_recordings {
            vec![out.to_path_buf()]
        } else {
            if !out.exists() {
                std::fs::create_dir_all(out).map_err(|source| TargetError::CreateFolder {
                    path: out.to_path_buf(),
                    source,
                })?;
                created_folder = Some(out.to_path_buf());
            }
            if !out.is_dir() {
                return Err(TargetError::FolderIsAFile {
                    path: out.to_path_buf(),
                });
            }
            let name = |s: &Scenario| match profile {
                Profile::Foxglove => format!("{}.mcap", s.name),
                Profile::Ros2 => s.name.clone(),
            };
            scenarios.iter().map(|s| out.join(name(s))).collect()
        };
        let mut targets = Vec::with_capacity(paths.len());
        for (i, path) in paths.iter().enumerate() {
            if let Some(j) = paths[..i].iter().position(|p| p == path) {
                return Err(TargetError::SameName {
                    first: scenarios[j].file.clone(),
                    second: scenarios[i].file.clone(),
                    name: scenarios[i].name.clone(),
                    path: path.clone(),
                });
            }
            let s = &scenarios[i];
            let target = check_target_for(profile, path, &[s.file.as_path(), s.world.as_path()])?;
            targets.push((path.clone(), target));
        }
        Ok(RunTargets {
            created_folder,
            targets,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("record-target-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        let _ = std::fs::remove_dir_all(&path);
        let _ = std::fs::remove_file(&path);
        path
    }

    #[test]
    fn a_free_path_is_new_and_an_input_is_refused() {
        let path = scratch("free.mcap");
        assert_eq!(check_target(&path, &[]).unwrap(), Target::New);
        let input = scratch("scenario.toml");
        std::fs::write(&input, "seed = 1\n").unwrap();
        let err = check_target(&input, &[Path::new("other.toml"), &input]).unwrap_err();
        assert!(matches!(err, TargetError::Input { .. }), "{err}");
        assert!(err.to_string().contains("it is the input"), "{err}");
    }

    #[test]
    fn a_folder_or_a_file_that_is_not_a_recording_is_left_alone() {
        let folder = scratch("folder");
        std::fs::create_dir_all(&folder).unwrap();
        assert!(matches!(
            check_target(&folder, &[]),
            Err(TargetError::NotAFile { .. })
        ));
        let text = scratch("notes.txt");
        std::fs::write(&text, "not a recording").unwrap();
        let err = check_target(&text, &[]).unwrap_err();
        assert!(matches!(err, TargetError::NotARecording { .. }), "{err}");
        assert_eq!(std::fs::read(&text).unwrap(), b"not a recording");
    }

    #[test]
    fn a_bag_goes_to_a_new_or_empty_folder_or_over_an_earlier_bag() {
        let new = scratch("new_bag");
        assert_eq!(check_bag_target(&new, &[]).unwrap(), Target::New);
        std::fs::create_dir_all(&new).unwrap();
        assert_eq!(check_bag_target(&new, &[]).unwrap(), Target::New);
        std::fs::write(new.join(BAG_METADATA), "rosbag2_bagfile_information:\n").unwrap();
        assert_eq!(check_bag_target(&new, &[]).unwrap(), Target::Replaces);
        let other = scratch("photos");
        std::fs::create_dir_all(&other).unwrap();
        std::fs::write(other.join("a.jpg"), "x").unwrap();
        let err = check_bag_target(&other, &[]).unwrap_err();
        assert!(matches!(err, TargetError::NotABag { .. }), "{err}");
        let file = scratch("file.mcap");
        std::fs::write(&file, b"\x89MCAP0\r\n").unwrap();
        let err = check_bag_target(&file, &[]).unwrap_err();
        assert!(matches!(err, TargetError::NotAFolder { .. }), "{err}");
        assert_eq!(std::fs::read(&file).unwrap(), b"\x89MCAP0\r\n");
    }

    #[test]
    fn an_earlier_recording_is_replaced() {
        let path = scratch("earlier.mcap");
        std::fs::write(&path, b"\x89MCAP0\r\n").unwrap();
        assert_eq!(check_target(&path, &[]).unwrap(), Target::Replaces);
    }
}
