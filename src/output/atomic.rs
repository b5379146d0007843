//! Files that appear whole or not at all: the bytes go to `.NAME.tmp` beside the target,
//! which is then renamed onto it (a rename within one folder replaces the target in one
//! step); if either step fails the temporary file is removed. Every file the program
//! writes in one piece goes through `write` (PNG frames, VTK files, run.json, CSVs,
//! figures); the video, written as it grows, uses `temp_path` and renames at its end.

use std::path::{Path, PathBuf};

use anyhow::Context;

/// The temporary name of `path`: `.NAME.tmp` in the same folder.
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    path.with_file_name(format!(".{name}.tmp"))
}

/// Writes `bytes` to `path` through its temporary name and a rename.
pub fn write(path: &Path, bytes: impl AsRef<[u8]>) -> anyhow::Result<()> {
    let tmp = temp_path(path);
    let written = std::fs::write(&tmp, bytes)
        .with_context(|| format!("cannot write {} (temporary file {})", path.display(), tmp.display()))
        .and_then(|()| {
            std::fs::rename(&tmp, path)
                .with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))
        });
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_is_replaced_whole_and_a_failure_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("iisph-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.csv");
        assert_eq!(temp_path(&path), dir.join(".a.csv.tmp"));
        write(&path, "one").unwrap();
        write(&path, "two").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "two");
        // A folder in the way of the target: the rename fails, the temporary goes.
        std::fs::create_dir(dir.join("b")).unwrap();
        std::fs::write(dir.join("b/x"), "").unwrap();
        let e = format!("{:#}", write(&dir.join("b"), "x").unwrap_err());
        assert!(e.contains("cannot rename"), "{e}");
        let mut names: Vec<String> =
            std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        assert_eq!(names, ["a.csv", "b"]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
