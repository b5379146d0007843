//! `VideoWriter`: the video off the GPU thread. Frames (palette indices) go through a
//! bounded queue to one worker thread that converts each to I420 (`yuv`, padded to whole
//! macroblocks), encodes it (`h264`) and appends it to the MP4 (`mux`), in order. The
//! queue holds `QUEUE` frames, so the render loop waits only when encoding falls that far
//! behind, and memory stays flat. The first failure stops the worker; `push` and `finish` hand it back. `finish`
//! closes the file and renames it into place (FILE whole); a writer dropped without
//! `finish` removes the partial file (FILE absent).

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use anyhow::{anyhow, bail, Context};

use crate::output::video::h264::{coded_size, H264};
use crate::output::video::mux::Mp4File;
use crate::output::video::rate::FrameRate;
use crate::output::video::yuv::{even, Picture, YuvTable};
use crate::render::palette::Palette;

/// Frames waiting for the encoder at most.
const QUEUE: usize = 4;

/// What the worker is told.
enum Job {
    /// Encode this frame (palette indices, width × height, top row first).
    Frame(Vec<u8>),
    /// Close the file and rename it into place.
    Finish,
}

pub struct VideoWriter {
    path: PathBuf,
    /// The frames' width and height in pixels.
    frame: (usize, usize),
    sender: Option<SyncSender<Job>>,
    worker: Option<JoinHandle<anyhow::Result<u64>>>,
    /// The worker's failure, for `push` to report at once.
    failed: Arc<Mutex<Option<String>>>,
    frames: u64,
}

impl VideoWriter {
    /// Creates FILE's temporary file and starts the worker for frames of `frame` (width,
    /// height) pixels in `palette` at `rate`; an odd side is padded to even.
    pub fn start(path: &Path, frame: (u32, u32), rate: FrameRate, palette: &Palette) -> anyhow::Result<VideoWriter> {
        let frame = (frame.0 as usize, frame.1 as usize);
        let file = Mp4File::create(path, video_size(frame), rate)?;
        let table = YuvTable::new(palette);
        let (sender, receiver) = mpsc::sync_channel(QUEUE);
        let failed = Arc::new(Mutex::new(None));
        let shared = Arc::clone(&failed);
        let worker = std::thread::Builder::new()
            .name("video".into())
            .spawn(move || {
                let done = work(&receiver, file, &table, frame, rate);
                if let Err(e) = &done {
                    *shared.lock().unwrap_or_else(|p| p.into_inner()) = Some(format!("{e:#}"));
                }
                done
            })
            .context("cannot start the video thread")?;
        Ok(VideoWriter {
            path: path.to_path_buf(),
            frame,
            sender: Some(sender),
            worker: Some(worker),
            failed,
            frames: 0,
        })
    }

    /// Queues the next frame (palette indices, width × height, top row first); waits while
    /// the queue is full. Fails with the worker's error once it has one.
    pub fn push(&mut self, indices: Vec<u8>) -> anyhow::Result<()> {
        let (w, h) = self.frame;
        if indices.len() != w * h {
            bail!("a video frame of {} pixels, not {w}×{h}", indices.len());
        }
        if let Some(e) = self.failed.lock().unwrap_or_else(|p| p.into_inner()).clone() {
            bail!("{e}");
        }
        let sender = self.sender.as_ref().context("the video is already finished")?;
        if sender.send(Job::Frame(indices)).is_err() {
            return Err(self.stopped());
        }
        self.frames += 1;
        Ok(())
    }

    /// Encodes what is queued, closes the file and renames it onto FILE; returns the
    /// frames it holds (with none, nothing is left behind).
    pub fn finish(mut self) -> anyhow::Result<u64> {
        let sender = self.sender.take().context("the video is already finished")?;
        // A worker that has stopped already has its error in `join`.
        let _ = sender.send(Job::Finish);
        drop(sender);
        self.join()
    }

    fn join(&mut self) -> anyhow::Result<u64> {
        match self.worker.take().map(JoinHandle::join) {
            Some(Ok(done)) => done,
            Some(Err(_)) => Err(anyhow!("the video thread for {} panicked", self.path.display())),
            None => bail!("the video is already finished"),
        }
    }

    /// Why the worker took no more frames.
    fn stopped(&mut self) -> anyhow::Error {
        self.sender = None;
        match self.join() {
            Err(e) => e,
            Ok(_) => anyhow!("the video thread for {} stopped", self.path.display()),
        }
    }
}

impl Drop for VideoWriter {
    /// Not finished: the worker stops without `Finish`, and the partial file goes.
    fn drop(&mut self) {
        self.sender = None;
        if let Some(worker) = self.worker.take() {
            let _ = worker.join();
        }
    }
}

/// The video's width and height for frames of `frame`: each side rounded up to even.
fn video_size(frame: (usize, usize)) -> (usize, usize) {
    (even(frame.0), even(frame.1))
}

/// The worker: frames until `Finish` (close and rename) or a closed queue (abandon).
fn work(
    receiver: &Receiver<Job>,
    mut file: Mp4File,
    table: &YuvTable,
    frame: (usize, usize),
    rate: FrameRate,
) -> anyhow::Result<u64> {
    let mut encoder = H264::new(rate, video_size(frame))?;
    let (coded_w, coded_h) = coded_size(video_size(frame));
    let mut picture = Picture::new(coded_w, coded_h);
    let mut count = 0u64;
    loop {
        match receiver.recv() {
            Ok(Job::Frame(indices)) => {
                table.convert(&indices, frame, &mut picture);
                let unit = encoder.encode(&picture).with_context(|| format!("video frame {count}"))?;
                file.push(unit, || encoder.parameter_sets())?;
                count += 1;
            }
            Ok(Job::Finish) => return file.finish(),
            Err(_) => return Ok(0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::color::Colormap;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("iisph-video-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut n: Vec<String> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        n.sort();
        n
    }

    #[test]
    fn a_finished_video_is_renamed_into_place_and_a_dropped_one_leaves_nothing() {
        let dir = scratch("writer");
        let palette = Palette::new(Colormap::Viridis);
        let path = dir.join("v.mp4");
        let mut video = VideoWriter::start(&path, (9, 6), FrameRate::default(), &palette).unwrap();
        assert_eq!(names(&dir), [".v.mp4.tmp"]);
        for k in 0..3u8 {
            video.push((0..54).map(|i| i as u8 ^ k).collect()).unwrap();
        }
        assert!(video.push(vec![0; 53]).is_err(), "a frame of the wrong size");
        assert_eq!(video.finish().unwrap(), 3);
        assert_eq!(names(&dir), ["v.mp4"]);

        let mut dropped = VideoWriter::start(&dir.join("w.mp4"), (9, 9), FrameRate::default(), &palette).unwrap();
        dropped.push(vec![7; 81]).unwrap();
        drop(dropped);
        let empty = VideoWriter::start(&dir.join("e.mp4"), (9, 9), FrameRate::default(), &palette).unwrap();
        assert_eq!(empty.finish().unwrap(), 0);
        assert_eq!(names(&dir), ["v.mp4"], "an abandoned or empty video leaves no file");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
