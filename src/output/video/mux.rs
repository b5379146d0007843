//! The MP4 file around the H.264 stream (the `mp4` crate): one video track whose avc1
//! sample entry carries the encoder's parameter sets, one sample per frame. Time is the
//! frame rate's own: the movie's and the track's timescale is the rate's numerator and
//! every sample lasts its denominator, so a player reads back exactly `num/den` frames
//! per second and `frames · den / num` seconds. The samples go to the temporary file
//! `.NAME.tmp` beside FILE (`output::atomic::temp_path`); `finish` writes the index
//! (moov, at the end) and renames it onto FILE, so FILE is a whole video or absent. A
//! file dropped without `finish` removes its temporary.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use mp4::{AvcConfig, MediaConfig, Mp4Config, Mp4Sample, Mp4Writer, TrackConfig, TrackType};

use crate::output::video::h264::{AccessUnit, ParameterSets};
use crate::output::video::rate::FrameRate;

/// The only track's id.
const TRACK: u32 = 1;

pub struct Mp4File {
    path: PathBuf,
    tmp: PathBuf,
    /// `None` once finished.
    writer: Option<Mp4Writer<BufWriter<File>>>,
    /// Width and height in pixels (even).
    size: (u16, u16),
    rate: FrameRate,
    frames: u64,
}

impl Mp4File {
    /// Creates the temporary file for a video of `size` (width, height; even) pixels at
    /// `rate`.
    pub fn create(path: &Path, size: (usize, usize), rate: FrameRate) -> anyhow::Result<Mp4File> {
        let side = |s: usize| {
            u16::try_from(s).ok().filter(|s| s.is_multiple_of(2)).context("an MP4 side is even and below 65536")
        };
        let size = (side(size.0)?, side(size.1)?);
        let tmp = crate::output::atomic::temp_path(path);
        let file = File::create(&tmp)
            .with_context(|| format!("cannot write {} (temporary file {})", path.display(), tmp.display()))?;
        let brand = |s: &str| s.parse().expect("a four-character code");
        let config = Mp4Config {
            major_brand: brand("isom"),
            minor_version: 512,
            compatible_brands: ["isom", "iso2", "avc1", "mp41"].map(brand).to_vec(),
            timescale: rate.num(),
        };
        let mut this = Mp4File { path: path.to_path_buf(), tmp, writer: None, size, rate, frames: 0 };
        let writer = Mp4Writer::write_start(BufWriter::new(file), &config).with_context(|| this.writing())?;
        this.writer = Some(writer);
        Ok(this)
    }

    /// Appends the next frame; the first one also defines the track from `sets`.
    pub fn push(&mut self, unit: AccessUnit, sets: impl FnOnce() -> Option<ParameterSets>) -> anyhow::Result<()> {
        let what = self.writing();
        let writer = self.writer.as_mut().context("the video is already finished")?;
        if self.frames == 0 {
            let Some(ParameterSets { sps, pps }) = sets() else { bail!("no parameter sets before the first frame") };
            let (width, height) = self.size;
            let media = AvcConfig { width, height, seq_param_set: sps, pic_param_set: pps };
            let track = TrackConfig {
                track_type: TrackType::Video,
                timescale: self.rate.num(),
                language: "und".into(),
                media_conf: MediaConfig::AvcConfig(media),
            };
            writer.add_track(&track).with_context(|| what.clone())?;
        }
        let den = u64::from(self.rate.den());
        let sample = Mp4Sample {
            start_time: self.frames * den,
            duration: self.rate.den(),
            rendering_offset: 0,
            is_sync: unit.keyframe,
            bytes: unit.data.into(),
        };
        writer.write_sample(TRACK, &sample).with_context(|| what)?;
        self.frames += 1;
        Ok(())
    }

    /// Writes the index and renames the file onto FILE; returns the frames it holds. With
    /// no frame at all, nothing is left behind.
    pub fn finish(mut self) -> anyhow::Result<u64> {
        let what = self.writing();
        let mut writer = self.writer.take().context("the video is already finished")?;
        if self.frames == 0 {
            drop(writer);
            let _ = std::fs::remove_file(&self.tmp);
            return Ok(0);
        }
        let closed = (|| -> anyhow::Result<()> {
            writer.write_end()?;
            writer.into_writer().into_inner().map_err(|e| e.into_error())?;
            std::fs::rename(&self.tmp, &self.path)
                .with_context(|| format!("cannot rename {} to {}", self.tmp.display(), self.path.display()))
        })();
        if closed.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        closed.with_context(|| what)?;
        Ok(self.frames)
    }

    fn writing(&self) -> String {
        format!("writing the video {} (temporary file {})", self.path.display(), self.tmp.display())
    }
}

impl Drop for Mp4File {
    /// Not finished: the partial video goes.
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}
