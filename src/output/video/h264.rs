//! H.264 by OpenH264, built from the source the `openh264` crate bundles: one I420
//! picture in, one access unit out, in the form an MP4 sample holds it — each NAL unit
//! behind its length (4 bytes, big-endian) instead of a start code. The sequence and
//! picture parameter sets, which the encoder repeats before every IDR picture, are kept
//! apart for the MP4's sample entry (avcC) and left out of the samples.
//!
//! OpenH264 codes whole macroblocks: each side of a picture is `coded_side` (a multiple
//! of 16) and the SPS is rewritten to crop them to the video's even sides (`sps`).
//!
//! Settings: rate control off, so every picture is coded at OpenH264's base quantiser
//! (QP 26, the same quality whatever moves); camera-video tools (OpenH264 takes only its
//! two real-time usages), one slice, an IDR picture every `KEYFRAME_SECONDS`.
//!
//! Invariants: every picture gives an access unit with a slice (frame skipping is off,
//! and a skipped or empty frame is an error); the parameter sets never change within a
//! stream (a change is an error); the stream says BT.601, limited range, in its VUI, as
//! `yuv` converts.

use anyhow::{bail, ensure, Context};
use openh264::encoder::{
    Complexity, Encoder, EncoderConfig, FrameType, IntraFramePeriod, RateControlMode, UsageType, VuiConfig,
};
use openh264::OpenH264API;

use crate::output::video::rate::FrameRate;
use crate::output::video::sps;
use crate::output::video::yuv::Picture;

/// The largest short side of a video OpenH264 encodes (it refuses pictures beyond
/// 3840×2160 or 2160×3840).
pub const MAX_SIDE: u32 = 2160;
/// The largest long side of a video OpenH264 encodes.
pub const MAX_LONG_SIDE: u32 = 3840;

/// Seconds between IDR pictures, where a player can start or seek to.
const KEYFRAME_SECONDS: f64 = 2.0;

const NAL_SPS: u8 = 7;
const NAL_PPS: u8 = 8;
const NAL_AUD: u8 = 9;
const NAL_IDR: u8 = 5;

/// One encoded picture as an MP4 sample.
pub struct AccessUnit {
    /// Length-prefixed NAL units (no parameter sets).
    pub data: Vec<u8>,
    /// An IDR picture: decoding can start here.
    pub keyframe: bool,
}

/// The stream's sequence and picture parameter sets (NAL units without start codes).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParameterSets {
    pub sps: Vec<u8>,
    pub pps: Vec<u8>,
}

/// A side of the pictures the encoder takes for a video side `side` (even): whole
/// macroblocks, at least one.
pub fn coded_side(side: usize) -> usize {
    side.max(16).next_multiple_of(16)
}

/// The pictures the encoder takes for a video of `size` (width, height; even).
pub fn coded_size(size: (usize, usize)) -> (usize, usize) {
    (coded_side(size.0), coded_side(size.1))
}

pub struct H264 {
    encoder: Encoder,
    /// The video's width and height (even), to which the coded pictures are cropped.
    size: (usize, usize),
    /// The encoder's SPS as it wrote it, and cropped to `side`.
    sps: Option<(Vec<u8>, Vec<u8>)>,
    pps: Option<Vec<u8>>,
}

impl H264 {
    /// An encoder for a video of `size` (width, height; even) shown at `rate`, on one
    /// thread (the caller's); it takes pictures of `coded_size(size)`.
    pub fn new(rate: FrameRate, size: (usize, usize)) -> anyhow::Result<H264> {
        let even = |s: usize| s.is_multiple_of(2) && s > 0;
        ensure!(even(size.0) && even(size.1), "a 4:2:0 video has even sides");
        let keyframes = (KEYFRAME_SECONDS * rate.as_f64()).round().clamp(1.0, 600.0) as u32;
        let config = EncoderConfig::new()
            .usage_type(UsageType::CameraVideoRealTime)
            .rate_control_mode(RateControlMode::Off)
            .skip_frames(false)
            .complexity(Complexity::Medium)
            .adaptive_quantization(false)
            .background_detection(false)
            .scene_change_detect(true)
            .intra_frame_period(IntraFramePeriod::from_num_frames(keyframes))
            .max_frame_rate(openh264::encoder::FrameRate::from_hz(rate.as_f64() as f32))
            .vui(VuiConfig::bt601())
            .num_threads(1);
        let encoder = Encoder::with_api_config(OpenH264API::from_source(), config)
            .context("cannot start the H.264 encoder (OpenH264)")?;
        Ok(H264 { encoder, size, sps: None, pps: None })
    }

    /// Encodes the next picture.
    pub fn encode(&mut self, picture: &Picture) -> anyhow::Result<AccessUnit> {
        let (want, got) = (coded_size(self.size), picture.size());
        ensure!(got == want, "a picture of {}×{}, not {}×{}", got.0, got.1, want.0, want.1);
        let stream = self.encoder.encode(picture).context("H.264 encoding failed")?;
        let frame_type = stream.frame_type();
        if !matches!(frame_type, FrameType::IDR | FrameType::I | FrameType::P) {
            bail!("the H.264 encoder gave no picture ({frame_type:?})");
        }
        let mut unit = AccessUnit { data: Vec::new(), keyframe: frame_type == FrameType::IDR };
        let mut slices = 0;
        for l in 0..stream.num_layers() {
            let Some(layer) = stream.layer(l) else { continue };
            for n in 0..layer.nal_count() {
                let Some(nal) = layer.nal_unit(n).map(strip_start_code) else { continue };
                let Some(&header) = nal.first() else { continue };
                match header & 0x1f {
                    NAL_SPS => match &self.sps {
                        None => self.sps = Some((nal.to_vec(), sps::crop(nal, self.size.0, self.size.1)?)),
                        Some((kept, _)) if kept.as_slice() == nal => {}
                        Some(_) => bail!("the H.264 encoder changed its sequence parameter set within the stream"),
                    },
                    NAL_PPS => keep_once(&mut self.pps, nal, "picture")?,
                    NAL_AUD => {}
                    kind => {
                        slices += usize::from(kind == NAL_IDR || kind == 1);
                        let len = u32::try_from(nal.len()).context("a NAL unit over 4 GiB")?;
                        unit.data.extend_from_slice(&len.to_be_bytes());
                        unit.data.extend_from_slice(nal);
                    }
                }
            }
        }
        if slices == 0 {
            bail!("the H.264 encoder gave a {frame_type:?} picture without a slice");
        }
        Ok(unit)
    }

    /// The parameter sets (the SPS cropped), once the first picture is encoded.
    pub fn parameter_sets(&self) -> Option<ParameterSets> {
        Some(ParameterSets { sps: self.sps.as_ref()?.1.clone(), pps: self.pps.clone()? })
    }
}

/// A NAL unit without its Annex B start code (`00 00 01` or `00 00 00 01`).
fn strip_start_code(nal: &[u8]) -> &[u8] {
    nal.strip_prefix(&[0, 0, 0, 1]).or_else(|| nal.strip_prefix(&[0, 0, 1])).unwrap_or(nal)
}

/// Keeps the first PPS; a different one later is an error.
fn keep_once(slot: &mut Option<Vec<u8>>, nal: &[u8], kind: &str) -> anyhow::Result<()> {
    match slot {
        None => *slot = Some(nal.to_vec()),
        Some(kept) if kept.as_slice() == nal => {}
        Some(_) => bail!("the H.264 encoder changed its {kind} parameter set within the stream"),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::video::yuv::even;

    #[test]
    fn start_codes_go_and_parameter_sets_stay_apart() {
        assert_eq!(strip_start_code(&[0, 0, 0, 1, 0x67, 1]), &[0x67, 1]);
        assert_eq!(strip_start_code(&[0, 0, 1, 0x68]), &[0x68]);
        assert_eq!([2, 16, 18, 64, 66].map(coded_side), [16, 16, 32, 64, 80]);
        let size = (even(17), 40);
        let mut h = H264::new(FrameRate::default(), size).unwrap();
        assert!(h.parameter_sets().is_none());
        assert!(h.encode(&Picture::new(size.0, size.1)).is_err(), "pictures of whole macroblocks");
        let (w, ht) = coded_size(size);
        assert_eq!((w, ht), (32, 48));
        let picture = Picture::new(w, ht);
        let first = h.encode(&picture).unwrap();
        assert!(first.keyframe, "the stream starts with an IDR picture");
        let sets = h.parameter_sets().expect("parameter sets after the first picture");
        assert_eq!(sets.sps[0] & 0x1f, NAL_SPS);
        assert_eq!(sets.pps[0] & 0x1f, NAL_PPS);
        let second = h.encode(&picture).unwrap();
        assert!(!second.keyframe);
        for unit in [first, second] {
            // Length-prefixed NAL units that fill the sample exactly, none a parameter set.
            let mut at = 0;
            while at < unit.data.len() {
                let len = u32::from_be_bytes(unit.data[at..at + 4].try_into().unwrap()) as usize;
                let kind = unit.data[at + 4] & 0x1f;
                assert!(kind != NAL_SPS && kind != NAL_PPS, "a parameter set in a sample");
                at += 4 + len;
            }
            assert_eq!(at, unit.data.len());
        }
    }
}
