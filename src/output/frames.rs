//! PNG frames off the GPU thread: a bounded queue feeds worker threads that encode each
//! frame (palette indices, as an indexed-colour PNG with the run's palette,
//! src/render/palette.rs; identical input gives identical bytes), write it under a
//! temporary name in the same folder and rename it, so `frame_NNNNN.png` appears whole
//! or not at all. The first failure (with its path and the OS error) is kept and handed
//! back by the next `submit` and by `finish`.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use anyhow::{anyhow, bail, Context};

use crate::render::palette::Palette;

/// One frame waiting to be encoded.
struct Job {
    index: u32,
    width: u32,
    height: u32,
    /// Palette indices, top row first.
    pixels: Vec<u8>,
}

/// What the workers report back.
#[derive(Default)]
struct Shared {
    /// The first error; once set, workers drop the frames still queued.
    error: Mutex<Option<anyhow::Error>>,
    /// Indices of the frames renamed into place.
    indices: Mutex<Vec<u32>>,
}

impl Shared {
    fn first_error(&self) -> Option<String> {
        lock(&self.error).as_ref().map(|e| format!("{e:#}"))
    }
}

/// What `FrameWriter::finish_report` hands back.
#[derive(Debug)]
pub struct FinishReport {
    /// Indices of the frames written (whole files under their final names), ascending.
    pub written: Vec<u32>,
    /// The first failure (a write, a rename, an encoding, or a panicked worker).
    pub error: Option<anyhow::Error>,
}

/// Writes frames as PNG files into one folder, using worker threads and a bounded queue
/// (2 × threads frames) so memory stays flat when encoding is slower than rendering.
pub struct FrameWriter {
    dir: PathBuf,
    sender: Option<SyncSender<Job>>,
    workers: Vec<JoinHandle<()>>,
    shared: Arc<Shared>,
}

impl FrameWriter {
    /// Starts `threads` workers (at least one) writing frames in `palette` into `dir`,
    /// which must exist; a missing or unwritable folder is reported by `submit`/`finish`.
    pub fn new(dir: &Path, threads: usize, palette: Palette) -> Self {
        let threads = threads.max(1);
        let (sender, receiver) = mpsc::sync_channel::<Job>(2 * threads);
        let receiver = Arc::new(Mutex::new(receiver));
        let shared = Arc::new(Shared::default());
        let palette = Arc::new(palette);
        let workers = (0..threads)
            .map(|i| {
                let (dir, receiver, shared) = (dir.to_path_buf(), Arc::clone(&receiver), Arc::clone(&shared));
                let palette = Arc::clone(&palette);
                std::thread::Builder::new()
                    .name(format!("png-{i}"))
                    .spawn(move || work(&dir, &receiver, &shared, &palette))
                    .expect("cannot start a PNG worker thread")
            })
            .collect();
        FrameWriter { dir: dir.to_path_buf(), sender: Some(sender), workers, shared }
    }

    /// Queues frame `index` (palette indices, `width` × `height`, top row first); blocks
    /// while the queue is full. Fails early with the first worker error if one occurred,
    /// or if `pixels` does not hold `width * height` bytes.
    pub fn submit(&self, index: u32, width: u32, height: u32, pixels: Vec<u8>) -> anyhow::Result<()> {
        if let Some(e) = self.shared.first_error() {
            bail!("{e}");
        }
        check_pixels(&pixels, width, height).map_err(|e| anyhow!("frame {index}: {e}"))?;
        let sender = self.sender.as_ref().expect("FrameWriter used after finish");
        sender.send(Job { index, width, height, pixels }).map_err(|_| {
            self.shared
                .first_error()
                .map_or_else(|| anyhow!("the PNG workers for {} have stopped", self.dir.display()), |e| anyhow!("{e}"))
        })
    }

    /// `dir/frame_00000.png`: the index zero-padded to 5 digits (more when it needs them).
    pub fn frame_path(dir: &Path, index: u32) -> PathBuf {
        dir.join(format!("frame_{index:05}.png"))
    }

    /// Waits until every queued frame is written; returns how many were, or the first
    /// error (with the path and the OS error).
    pub fn finish(self) -> anyhow::Result<u32> {
        let report = self.finish_report();
        match report.error {
            Some(e) => Err(e),
            None => Ok(report.written.len() as u32),
        }
    }

    /// Like `finish`, but also says which frames are on disk when a write failed (the
    /// frames queued after a failure are dropped; those written before it stay).
    pub fn finish_report(mut self) -> FinishReport {
        let panicked = self.join();
        let mut error = lock(&self.shared.error).take();
        if error.is_none() && panicked > 0 {
            error = Some(anyhow!("{panicked} PNG worker thread(s) panicked writing into {}", self.dir.display()));
        }
        let mut written = std::mem::take(&mut *lock(&self.shared.indices));
        written.sort_unstable();
        FinishReport { written, error }
    }

    /// Closes the queue and waits for the workers; returns how many panicked.
    fn join(&mut self) -> usize {
        drop(self.sender.take());
        self.workers.drain(..).map(JoinHandle::join).filter(Result::is_err).count()
    }
}

impl Drop for FrameWriter {
    /// Dropped without `finish`: still writes what was queued, errors are discarded.
    fn drop(&mut self) {
        self.join();
    }
}

/// A worker: takes frames until the queue closes, writes each unless an error is known.
fn work(dir: &Path, receiver: &Mutex<Receiver<Job>>, shared: &Shared, palette: &Palette) {
    loop {
        // The guard is a temporary: the lock is released as soon as a job arrives.
        let Ok(job) = lock(receiver).recv() else { return };
        if lock(&shared.error).is_some() {
            continue;
        }
        match write_frame(dir, &job, palette) {
            Ok(()) => {
                lock(&shared.indices).push(job.index);
            }
            Err(e) => {
                let mut first = lock(&shared.error);
                if first.is_none() {
                    *first = Some(e);
                }
            }
        }
    }
}

/// Encodes one frame, writes it to `.frame_NNNNN.png.tmp` and renames it into place; the
/// temporary file is removed if either step fails.
fn write_frame(dir: &Path, job: &Job, palette: &Palette) -> anyhow::Result<()> {
    let path = FrameWriter::frame_path(dir, job.index);
    let png = encode_png(&job.pixels, job.width, job.height, palette)
        .with_context(|| format!("cannot encode frame {} as PNG", path.display()))?;
    crate::output::atomic::write(&path, png).with_context(|| format!("frame {}", job.index))
}

/// A frame's PNG file in memory (palette indices, `width` × `height`, top row first), as
/// the workers write it: an indexed-colour PNG with `palette` as its PLTE, fdeflate's fast
/// compression with the adaptive filter. A buffer that is not `width * height` bytes is
/// an error.
pub fn encode_png(pixels: &[u8], width: u32, height: u32, palette: &Palette) -> anyhow::Result<Vec<u8>> {
    check_pixels(pixels, width, height)?;
    let mut png = Vec::with_capacity(pixels.len() / 4);
    let mut encoder = png::Encoder::new(&mut png, width, height);
    encoder.set_color(png::ColorType::Indexed);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_palette(palette.plte());
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::Filter::Adaptive);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(pixels)?;
    writer.finish()?;
    Ok(png)
}

/// An error unless `pixels` holds `width * height` bytes of a non-empty image.
fn check_pixels(pixels: &[u8], width: u32, height: u32) -> anyhow::Result<()> {
    let expected = u64::from(width) * u64::from(height);
    if width == 0 || height == 0 || pixels.len() as u64 != expected {
        bail!("{} palette indices do not make a {width}×{height} image ({expected} pixels)", pixels.len());
    }
    Ok(())
}

/// Locks a mutex, ignoring poisoning (a panicking worker leaves consistent data behind).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encode_png_decodes_to_the_palette_colours() {
        let (w, h) = (5u32, 3u32);
        let pixels: Vec<u8> = (0..w * h).map(|k| (k * 37 % 251) as u8).collect();
        let palette = Palette::new(crate::render::color::Colormap::Turbo);
        let png = encode_png(&pixels, w, h, &palette).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let back = image::load_from_memory_with_format(&png, image::ImageFormat::Png).unwrap().into_rgba8();
        assert_eq!(back.dimensions(), (w, h));
        assert_eq!(back.into_raw(), palette.to_rgba(&pixels));
    }

    #[test]
    fn encode_png_refuses_a_buffer_of_the_wrong_size() {
        let palette = Palette::new(crate::render::color::Colormap::Viridis);
        assert!(encode_png(&[0; 5], 2, 2, &palette).is_err());
    }
}
