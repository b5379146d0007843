//! Frame cropping written into an H.264 sequence parameter set. OpenH264 encodes whole
//! macroblocks only (sides that are multiples of 16), so a picture is coded with a margin
//! and the SPS's cropping fields (ITU-T H.264 § 7.3.2.1.1) tell decoders to show its
//! top-left `width` × `height` — even numbers, 4:2:0's cropping unit. `crop` decodes the
//! SPS up to those fields, writes them anew and copies the rest (the VUI) bit for bit.
//! It knows the syntax of every profile but refuses scaling matrices (OpenH264 writes
//! none).

use anyhow::{bail, ensure, Context};

/// Profiles whose SPS carries chroma format, bit depths and scaling matrices.
const HIGH_PROFILES: [u8; 12] = [100, 110, 122, 244, 44, 83, 86, 118, 128, 138, 139, 134];

/// `sps` (a NAL unit without start code, emulation prevention included) showing only the
/// top-left `width` × `height` of its coded picture.
pub fn crop(sps: &[u8], width: usize, height: usize) -> anyhow::Result<Vec<u8>> {
    ensure!(
        width.is_multiple_of(2) && height.is_multiple_of(2) && width > 0 && height > 0,
        "a cropped 4:2:0 picture has even sides"
    );
    let (&header, escaped) = sps.split_first().context("an empty SPS")?;
    ensure!(header & 0x1f == 7, "not an SPS (NAL type {})", header & 0x1f);
    let rbsp = unescape(escaped);
    let mut r = BitReader::new(&rbsp);
    let mut w = BitWriter::default();
    let profile = r.bits(8)? as u8;
    w.bits(u32::from(profile), 8);
    w.copy(&mut r, 16)?; // constraint flags, reserved bits, level
    w.ue(r.ue()?); // seq_parameter_set_id
    if HIGH_PROFILES.contains(&profile) {
        let chroma_format = r.ue()?;
        ensure!(chroma_format == 1, "an SPS for 4:2:0 (chroma_format_idc {chroma_format})");
        w.ue(chroma_format);
        w.ue(r.ue()?); // bit_depth_luma_minus8
        w.ue(r.ue()?); // bit_depth_chroma_minus8
        w.copy(&mut r, 1)?; // qpprime_y_zero_transform_bypass_flag
        if r.bits(1)? == 1 {
            bail!("an SPS with scaling matrices");
        }
        w.bits(0, 1);
    }
    w.ue(r.ue()?); // log2_max_frame_num_minus4
    let poc_type = r.ue()?;
    w.ue(poc_type);
    match poc_type {
        0 => w.ue(r.ue()?), // log2_max_pic_order_cnt_lsb_minus4
        1 => {
            w.copy(&mut r, 1)?; // delta_pic_order_always_zero_flag
            w.ue(r.ue()?); // offset_for_non_ref_pic (se, same code length)
            w.ue(r.ue()?); // offset_for_top_to_bottom_field
            let cycle = r.ue()?;
            w.ue(cycle);
            for _ in 0..cycle {
                w.ue(r.ue()?);
            }
        }
        _ => {}
    }
    w.ue(r.ue()?); // max_num_ref_frames
    w.copy(&mut r, 1)?; // gaps_in_frame_num_value_allowed_flag
    let width_mbs = r.ue()? + 1;
    let height_units = r.ue()? + 1;
    w.ue(width_mbs - 1);
    w.ue(height_units - 1);
    let frame_mbs_only = r.bits(1)?;
    w.bits(frame_mbs_only, 1);
    ensure!(frame_mbs_only == 1, "an SPS for interlaced coding");
    w.copy(&mut r, 1)?; // direct_8x8_inference_flag
    if r.bits(1)? == 1 {
        for _ in 0..4 {
            r.ue()?; // the encoder's own cropping, replaced
        }
    }
    let (coded_w, coded_h) = (16 * width_mbs as usize, 16 * height_units as usize);
    ensure!(
        width <= coded_w && height <= coded_h,
        "{width}×{height} is larger than the coded {coded_w}×{coded_h} picture"
    );
    let (right, bottom) = ((coded_w - width) / 2, (coded_h - height) / 2);
    if right == 0 && bottom == 0 {
        w.bits(0, 1);
    } else {
        w.bits(1, 1);
        for offset in [0, right, 0, bottom] {
            w.ue(offset as u32);
        }
    }
    // The rest up to the stop bit (the VUI), then the stop bit and the byte alignment.
    let stop = last_one_bit(&rbsp).context("an SPS without its stop bit")?;
    ensure!(stop >= r.at, "an SPS that ends inside its fields");
    let rest = stop - r.at;
    w.copy(&mut r, rest)?;
    w.bits(1, 1);
    let mut out = vec![header];
    out.extend(escape(&w.finish()));
    Ok(out)
}

/// The RBSP of a NAL unit's payload: every `00 00 03` loses its `03`.
fn unescape(payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len());
    let mut zeros = 0;
    for &b in payload {
        if zeros >= 2 && b == 3 {
            zeros = 0;
            continue;
        }
        zeros = if b == 0 { zeros + 1 } else { 0 };
        out.push(b);
    }
    out
}

/// A NAL unit's payload for an RBSP: `03` after any `00 00` that meets a byte ≤ 3.
fn escape(rbsp: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(rbsp.len() + 4);
    let mut zeros = 0;
    for &b in rbsp {
        if zeros >= 2 && b <= 3 {
            out.push(3);
            zeros = 0;
        }
        zeros = if b == 0 { zeros + 1 } else { 0 };
        out.push(b);
    }
    out
}

/// The position of the last 1 bit (the RBSP stop bit), most significant bit first.
fn last_one_bit(rbsp: &[u8]) -> Option<usize> {
    let (i, &b) = rbsp.iter().enumerate().rev().find(|(_, &b)| b != 0)?;
    Some(8 * i + 7 - b.trailing_zeros() as usize)
}

struct BitReader<'a> {
    data: &'a [u8],
    /// Bits read.
    at: usize,
}

impl<'a> BitReader<'a> {
    fn new(data: &'a [u8]) -> Self {
        BitReader { data, at: 0 }
    }

    fn bit(&mut self) -> anyhow::Result<u32> {
        let byte = *self.data.get(self.at / 8).context("an SPS that ends too early")?;
        self.at += 1;
        Ok(u32::from(byte >> (7 - (self.at - 1) % 8) & 1))
    }

    fn bits(&mut self, n: u32) -> anyhow::Result<u32> {
        (0..n).try_fold(0, |v, _| Ok(v << 1 | self.bit()?))
    }

    /// An unsigned Exp-Golomb code, ue(v). A signed one, se(v), has the same bits.
    fn ue(&mut self) -> anyhow::Result<u32> {
        let mut zeros = 0;
        while self.bit()? == 0 {
            zeros += 1;
            ensure!(zeros < 32, "an Exp-Golomb code over 32 bits");
        }
        Ok((1u32 << zeros) - 1 + self.bits(zeros)?)
    }
}

#[derive(Default)]
struct BitWriter {
    bytes: Vec<u8>,
    /// Bits written.
    len: usize,
}

impl BitWriter {
    fn bits(&mut self, v: u32, n: u32) {
        for k in (0..n).rev() {
            if self.len.is_multiple_of(8) {
                self.bytes.push(0);
            }
            let last = self.bytes.len() - 1;
            self.bytes[last] |= ((v >> k & 1) as u8) << (7 - self.len % 8);
            self.len += 1;
        }
    }

    fn ue(&mut self, v: u32) {
        let code = u64::from(v) + 1;
        let n = 64 - code.leading_zeros();
        self.bits(0, n - 1);
        for k in (0..n).rev() {
            self.bits((code >> k & 1) as u32, 1);
        }
    }

    /// `n` bits from `r` as they are.
    fn copy(&mut self, r: &mut BitReader, n: usize) -> anyhow::Result<()> {
        for _ in 0..n {
            let b = r.bit()?;
            self.bits(b, 1);
        }
        Ok(())
    }

    /// The bytes, the last one padded with zero bits.
    fn finish(self) -> Vec<u8> {
        self.bytes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reads the fields `crop` rewrites back out of an SPS: coded size in macroblocks and
    /// the four cropping offsets (baseline profile, POC type 0 or 2).
    fn fields(sps: &[u8]) -> (u32, u32, Option<[u32; 4]>) {
        let rbsp = unescape(&sps[1..]);
        let mut r = BitReader::new(&rbsp);
        r.bits(24).unwrap();
        r.ue().unwrap();
        r.ue().unwrap();
        if r.ue().unwrap() == 0 {
            r.ue().unwrap();
        }
        r.ue().unwrap();
        r.bits(1).unwrap();
        let (w, h) = (r.ue().unwrap() + 1, r.ue().unwrap() + 1);
        r.bits(2).unwrap();
        let crop = (r.bits(1).unwrap() == 1).then(|| [0; 4].map(|_| r.ue().unwrap()));
        (w, h, crop)
    }

    #[test]
    fn exp_golomb_and_escaping_round_trip() {
        let mut w = BitWriter::default();
        for v in [0, 1, 2, 3, 7, 8, 255, 65_535, u32::MAX - 1] {
            w.ue(v);
        }
        w.bits(1, 1);
        let bytes = w.finish();
        let mut r = BitReader::new(&bytes);
        for v in [0, 1, 2, 3, 7, 8, 255, 65_535, u32::MAX - 1] {
            assert_eq!(r.ue().unwrap(), v);
        }
        let raw = [0, 0, 0, 0, 0, 1, 0, 0, 2, 0, 0, 4, 0, 0];
        let escaped = escape(&raw);
        assert_eq!(escaped, [0, 0, 3, 0, 0, 3, 0, 1, 0, 0, 3, 2, 0, 0, 4, 0, 0]);
        assert_eq!(unescape(&escaped), raw);
        assert_eq!(last_one_bit(&[0x80, 0x10, 0]), Some(11));
    }

    #[test]
    fn openh264s_sps_gets_the_cropping_and_keeps_the_rest() {
        use crate::output::video::h264::H264;
        use crate::output::video::rate::FrameRate;
        use crate::output::video::yuv::Picture;
        let mut h = H264::new(FrameRate::default(), (80, 80)).unwrap();
        h.encode(&Picture::new(80, 80)).unwrap();
        let sps = h.parameter_sets().unwrap().sps;
        assert_eq!(fields(&sps), (5, 5, None), "80² is 5×5 macroblocks, uncropped");
        let cropped = crop(&sps, 66, 66).unwrap();
        assert_eq!(fields(&cropped), (5, 5, Some([0, 7, 0, 7])), "80 − 2·7 = 66");
        assert_eq!(crop(&cropped, 80, 80).unwrap(), sps, "cropping to the whole picture undoes it");
        assert!(crop(&sps, 82, 66).is_err() && crop(&sps, 65, 66).is_err());
    }
}
