//! A ROS 2 bag's folder as the recorder writes it: made (or an earlier
//! bag in it emptied), its MCAP file named as rosbag2 names it, and its
//! `metadata.yaml` written whole at the end.

use std::path::{Path, PathBuf};

/// A ROS 2 bag's folder and the MCAP file in it.
pub(crate) struct BagFolder {
    folder: PathBuf,
    pub(crate) file_name: String,
}

impl BagFolder {
    /// Makes the folder (or empties an earlier bag in it: its
    /// `metadata.yaml` and the files that lists) and names its file as
    /// rosbag2 does, after the folder.
    pub(crate) fn prepare(folder: &Path) -> std::io::Result<BagFolder> {
        std::fs::create_dir_all(folder)?;
        let metadata = folder.join(BAG_METADATA);
        if let Ok(text) = std::fs::read_to_string(&metadata) {
            for listed in ros2bag::relative_file_paths(&text) {
                let inside = Path::new(&listed).components().count() == 1;
                if inside && listed.ends_with(".mcap") {
                    let _ = std::fs::remove_file(folder.join(listed));
                }
            }
            std::fs::remove_file(&metadata)?;
        }
        let name = folder
            .canonicalize()?
            .file_name()
            .map_or_else(|| "bag".to_string(), |n| n.to_string_lossy().into_owned());
        Ok(BagFolder {
            folder: folder.to_path_buf(),
            file_name: ros2bag::metadata::first_file_name(&name),
        })
    }

    pub(crate) fn file_path(&self) -> PathBuf {
        self.folder.join(&self.file_name)
    }

    /// Writes `metadata.yaml` (through a temporary file, so that a bag
    /// never has half of one).
    pub(crate) fn write_metadata(
        &self,
        metadata: &ros2bag::metadata::BagMetadata,
    ) -> std::io::Result<()> {
        let tmp = self.folder.join(format!(".{BAG_METADATA}.tmp"));
        std::fs::write(&tmp, metadata.to_yaml())?;
        std::fs::rename(&tmp, self.folder.join(BAG_METADATA))
    }
}

/// The file a ROS 2 bag folder is described by.
pub(crate) const BAG_METADATA: &str = "metadata.yaml";
