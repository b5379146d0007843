//! MP4 output (`--video FILE.mp4`): the frames' raw RGBA bytes streamed on stdin to the
//! system's `ffmpeg`, which encodes H.264 (libx264), yuv420p (odd sizes padded by one
//! pixel), at the chosen frame rate, into a temporary file beside FILE that is renamed
//! when ffmpeg has finished — so FILE is a whole video or absent. Whether ffmpeg exists
//! is checked before a run starts.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::thread::JoinHandle;

use anyhow::{bail, Context};

/// The program run: `IISPH_FFMPEG` if set (tests), else `ffmpeg` from PATH.
pub fn ffmpeg_program() -> PathBuf {
    std::env::var_os("IISPH_FFMPEG").map(PathBuf::from).unwrap_or_else(|| PathBuf::from("ffmpeg"))
}

/// Refuses a video run before it starts: ffmpeg must run, FILE's folder must exist or be
/// `run_dir` (the run's folder, created later), and an existing FILE is only replaced
/// with `force`.
pub fn check(path: &Path, fps: u32, run_dir: &Path, force: bool) -> Result<(), String> {
    if fps == 0 {
        return Err("--fps must be ≥ 1".into());
    }
    let program = ffmpeg_program();
    match Command::new(&program).arg("-version").stdout(Stdio::null()).stderr(Stdio::null()).status() {
        Ok(s) if s.success() => {}
        Ok(s) => return Err(format!("--video needs ffmpeg, but `{} -version` failed ({s})", program.display())),
        Err(e) => {
            return Err(format!(
                "--video needs ffmpeg, which cannot be run ({}: {e}); install it (Debian: apt-get install ffmpeg)",
                program.display()
            ))
        }
    }
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !parent.is_dir() && parent != run_dir {
        return Err(format!("--video {}: the folder {} does not exist", path.display(), parent.display()));
    }
    if path.is_dir() {
        return Err(format!("--video {} is a folder", path.display()));
    }
    if path.exists() && !force {
        return Err(format!("--video {} exists; choose another file or pass --force to replace it", path.display()));
    }
    Ok(())
}

/// A running ffmpeg that takes `size`² RGBA frames.
pub struct VideoWriter {
    path: PathBuf,
    tmp: PathBuf,
    frame_bytes: usize,
    child: Child,
    stdin: Option<ChildStdin>,
    stderr: Option<JoinHandle<String>>,
    frames: u32,
}

impl VideoWriter {
    pub fn start(path: &Path, size: u32, fps: u32) -> anyhow::Result<VideoWriter> {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("video.mp4");
        let tmp = path.with_file_name(format!(".{name}.tmp"));
        let mut child = Command::new(ffmpeg_program())
            .args(["-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgba"])
            .args(["-s", &format!("{size}x{size}"), "-framerate", &fps.to_string(), "-i", "-"])
            .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p"])
            .args(["-r", &fps.to_string(), "-movflags", "+faststart", "-f", "mp4"])
            .arg(&tmp)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .with_context(|| format!("cannot start {}", ffmpeg_program().display()))?;
        let stdin = child.stdin.take();
        let mut err = child.stderr.take();
        let stderr = std::thread::spawn(move || {
            let mut s = String::new();
            if let Some(e) = err.as_mut() {
                let _ = e.read_to_string(&mut s);
            }
            s
        });
        let frame_bytes = 4 * size as usize * size as usize;
        Ok(VideoWriter { path: path.to_path_buf(), tmp, frame_bytes, child, stdin, stderr: Some(stderr), frames: 0 })
    }

    /// Streams one frame (RGBA8, top row first).
    pub fn push(&mut self, rgba: &[u8]) -> anyhow::Result<()> {
        assert_eq!(rgba.len(), self.frame_bytes, "video frame of the wrong size");
        let stdin = self.stdin.as_mut().context("the video is already finished")?;
        if let Err(e) = stdin.write_all(rgba) {
            self.stdin = None;
            let why = self.stderr.take().and_then(|h| h.join().ok()).unwrap_or_default();
            bail!("ffmpeg stopped taking frames for {} ({e}): {}", self.path.display(), why.trim());
        }
        self.frames += 1;
        Ok(())
    }

    /// Closes the stream, waits for ffmpeg and renames the file into place; returns the
    /// frames it was given. With no frame at all, nothing is left behind.
    pub fn finish(mut self) -> anyhow::Result<u32> {
        drop(self.stdin.take());
        let status = self.child.wait().context("waiting for ffmpeg")?;
        let why = self.stderr.take().and_then(|h| h.join().ok()).unwrap_or_default();
        if self.frames == 0 {
            let _ = std::fs::remove_file(&self.tmp);
            return Ok(0);
        }
        if !status.success() {
            let _ = std::fs::remove_file(&self.tmp);
            bail!("ffmpeg failed on {} ({status}): {}", self.path.display(), why.trim());
        }
        std::fs::rename(&self.tmp, &self.path)
            .with_context(|| format!("cannot rename {} to {}", self.tmp.display(), self.path.display()))?;
        Ok(self.frames)
    }
}
