//! `--video FILE` refused before a run starts, so a bad FILE costs no work and leaves
//! nothing behind: FILE must end in `.mp4` (any case; MP4 is the only container
//! written), the frames must fit the encoder (`h264::MAX_LONG_SIDE` × `h264::MAX_SIDE`,
//! either way round), its folder must exist
//! and take a new file (a probe file is created and removed) or be the run's own folder
//! or one above it, which the run creates (`check_out_dir` has vetted them), FILE must
//! not be a folder, and an existing FILE is replaced only with `force`.

use std::path::Path;

use crate::output::video::h264::{MAX_LONG_SIDE, MAX_SIDE};

/// Why `path` cannot take the video of a run's frames of `frame` (width, height) pixels
/// into `run_dir`, if it cannot.
pub fn check(path: &Path, frame: (u32, u32), run_dir: &Path, force: bool) -> Result<(), String> {
    let shown = path.display();
    if !path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mp4")) {
        return Err(format!("--video {shown}: only MP4 is written; give a FILE.mp4"));
    }
    let (w, h) = frame;
    if w.max(h) > MAX_LONG_SIDE || w.min(h) > MAX_SIDE {
        return Err(format!(
            "--video encodes frames of at most {MAX_LONG_SIDE}×{MAX_SIDE} (or {MAX_SIDE}×{MAX_LONG_SIDE}) pixels; \
             --size gives {w}×{h}"
        ));
    }
    if path.is_dir() {
        return Err(format!("--video {shown} is a folder"));
    }
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !parent.is_dir() {
        // The run creates its folder and the folders above it (`check_out_dir` has vetted
        // them): `--video out/v.mp4` with the default `--out out/<run>` in a fresh folder.
        if run_dir.starts_with(parent) {
            return Ok(());
        }
        return Err(format!("--video {shown}: the folder {} does not exist", parent.display()));
    }
    crate::output::run::probe_writable(parent)
        .map_err(|e| format!("--video {shown}: cannot write into the folder {}: {e}", parent.display()))?;
    if path.exists() && !force {
        return Err(format!("--video {shown} exists; choose another file or pass --force to replace it"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_mp4_into_a_folder_that_exists_or_is_the_runs_own() {
        let dir = std::env::temp_dir().join(format!("iisph-video-check-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let run = dir.join("run");
        assert!(check(&dir.join("a.mp4"), (64, 64), &run, false).is_ok());
        assert!(check(&dir.join("a.MP4"), (64, 64), &run, false).is_ok());
        assert!(check(&run.join("a.mp4"), (64, 64), &run, false).is_ok(), "the run's folder, made later");
        let deep = dir.join("out/run");
        assert!(check(&dir.join("out/a.mp4"), (64, 64), &deep, false).is_ok(), "a folder above the run's, made later");
        assert!(check(&dir.join("other/a.mp4"), (64, 64), &deep, false).unwrap_err().contains("does not exist"));
        for (file, why) in
            [("a.avi", "only MP4"), ("a", "only MP4"), ("a.mp4.tmp", "only MP4"), ("missing/a.mp4", "does not exist")]
        {
            let e = check(&dir.join(file), (64, 64), &run, false).unwrap_err();
            assert!(e.contains(why), "{file}: {e}");
        }
        for big in [(MAX_SIDE + 1, MAX_SIDE + 1), (MAX_LONG_SIDE + 1, 100), (100, MAX_LONG_SIDE + 1)] {
            assert!(check(&dir.join("a.mp4"), big, &run, false).unwrap_err().contains("at most"), "{big:?}");
        }
        for fits in [(MAX_LONG_SIDE, MAX_SIDE), (MAX_SIDE, MAX_LONG_SIDE)] {
            assert!(check(&dir.join("a.mp4"), fits, &run, false).is_ok(), "{fits:?}");
        }
        std::fs::write(dir.join("b.mp4"), "").unwrap();
        assert!(check(&dir.join("b.mp4"), (64, 64), &run, false).unwrap_err().contains("--force"));
        assert!(check(&dir.join("b.mp4"), (64, 64), &run, true).is_ok());
        std::fs::create_dir(dir.join("c.mp4")).unwrap();
        assert!(check(&dir.join("c.mp4"), (64, 64), &run, true).unwrap_err().contains("is a folder"));
        let mut left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        left.sort();
        assert_eq!(left, ["b.mp4", "c.mp4"], "the probe leaves nothing");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
