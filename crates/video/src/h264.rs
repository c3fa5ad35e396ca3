//! A lossless H.264 encoder made only of I_PCM and P_Skip macroblocks.
//!
//! Atari screens change in a few macroblocks per frame, so instead of a transform coder we
//! send each changed 16x16 macroblock raw (I_PCM: its 384 Y'CbCr samples, exact) and mark
//! each unchanged one as P_Skip (copy from the previous picture). The stream is therefore an
//! exact copy of the converted frames, uses only Constrained Baseline tools (CAVLC, one
//! reference, no B pictures) that every H.264 decoder has, and costs nothing to encode.
//!
//! Why P_Skip copies exactly: its motion vector is predicted from neighbours, and every
//! neighbour here is either intra (counted as motion 0 with no reference) or another P_Skip
//! with motion 0, so by induction every predicted vector is (0, 0). Deblocking is switched
//! off in every slice header, so a decoder's reference picture is the raw reconstruction.
//!
//! Syntax follows ITU-T H.264 (clause 7.3): SPS 7.3.2.1.1 with VUI E.1.1, PPS 7.3.2.2,
//! slice header 7.3.3, slice data 7.3.4, macroblock layer 7.3.5.

use crate::yuv::Yuv420;

/// Bits are written most significant first, as every H.264 syntax element is.
#[derive(Default)]
pub(crate) struct BitWriter {
    buf: Vec<u8>,
    acc: u64,
    bits: u32,
}

impl BitWriter {
    /// Writes the low `n` bits of `v` (n <= 40).
    pub(crate) fn bits(&mut self, v: u64, n: u32) {
        debug_assert!(n <= 40);
        if n == 0 {
            return;
        }
        self.acc = (self.acc << n) | (v & ((1u64 << n) - 1));
        self.bits += n;
        while self.bits >= 8 {
            self.bits -= 8;
            self.buf.push((self.acc >> self.bits) as u8);
        }
        self.acc &= (1u64 << self.bits) - 1;
    }

    pub(crate) fn flag(&mut self, b: bool) {
        self.bits(b as u64, 1);
    }

    /// Unsigned Exp-Golomb, ue(v) (9.1).
    pub(crate) fn ue(&mut self, v: u32) {
        let x = v as u64 + 1;
        let len = 64 - x.leading_zeros();
        self.bits(0, len - 1);
        self.bits(x, len);
    }

    /// Signed Exp-Golomb, se(v) (9.1.1).
    pub(crate) fn se(&mut self, v: i32) {
        let k = if v > 0 { 2 * v as i64 - 1 } else { -2 * v as i64 };
        self.ue(k as u32);
    }

    pub(crate) fn align_zero(&mut self) {
        let pad = (8 - self.bits % 8) % 8;
        self.bits(0, pad);
    }

    /// `bytes` must start on a byte boundary (after `align_zero`).
    pub(crate) fn bytes(&mut self, bytes: &[u8]) {
        debug_assert_eq!(self.bits, 0);
        self.buf.extend_from_slice(bytes);
    }

    /// rbsp_trailing_bits(): a one bit, then zeros to the byte boundary.
    pub(crate) fn trailing(&mut self) {
        self.bits(1, 1);
        self.align_zero();
    }

    pub(crate) fn into_bytes(self) -> Vec<u8> {
        debug_assert_eq!(self.bits, 0);
        self.buf
    }
}

/// Appends one NAL unit (header byte, then the RBSP with emulation prevention bytes, 7.4.1)
/// to `out`. Raw PCM samples can contain 00 00 0x at any place, so this matters.
pub(crate) fn write_nal(nal_ref_idc: u8, nal_unit_type: u8, rbsp: &[u8], out: &mut Vec<u8>) {
    out.push((nal_ref_idc << 5) | nal_unit_type);
    let mut zeros = 0;
    for &b in rbsp {
        if zeros >= 2 && b <= 3 {
            out.push(3);
            zeros = 0;
        }
        out.push(b);
        zeros = if b == 0 { zeros + 1 } else { 0 };
    }
}

pub(crate) const NAL_SLICE: u8 = 1;
pub(crate) const NAL_IDR: u8 = 5;
pub(crate) const NAL_SPS: u8 = 7;
pub(crate) const NAL_PPS: u8 = 8;

pub(crate) const PROFILE_BASELINE: u8 = 66;
/// constraint_set0_flag and constraint_set1_flag: Baseline that also obeys Main, i.e.
/// "Constrained Baseline", the profile browsers promise to decode.
pub(crate) const CONSTRAINT_FLAGS: u8 = 0b1100_0000;
pub(crate) const LOG2_MAX_FRAME_NUM: u32 = 16;
/// mb_type of I_PCM in an I slice (Table 7-11); in a P slice intra types follow the five
/// P types (Table 7-13), so it is 5 + 25 there.
pub(crate) const MB_I_PCM_IN_I: u32 = 25;
pub(crate) const MB_I_PCM_IN_P: u32 = 30;
/// Slice types 5..9 also promise that every slice of the picture has the same type.
pub(crate) const SLICE_P: u32 = 5;
pub(crate) const SLICE_I: u32 = 7;

/// Limits from Table A-1: (level_idc, MaxMBPS, MaxFS). Levels below 3 are skipped because
/// I_PCM bursts (a full picture is 3 KiB per macroblock) need their bit rate headroom;
/// software and browser decoders do not enforce the bit rate limit in any case.
const LEVELS: [(u8, u64, u64); 9] = [
    (30, 40_500, 1_620),
    (31, 108_000, 3_600),
    (32, 216_000, 5_120),
    (40, 245_760, 8_192),
    (42, 522_240, 8_704),
    (50, 589_824, 22_080),
    (51, 983_040, 36_864),
    (52, 2_073_600, 36_864),
    (52, u64::MAX, u64::MAX),
];

/// The largest picture any level allows, in macroblocks (MaxFS of level 5.1/5.2).
pub(crate) const MAX_FRAME_MBS: u64 = 36_864;
/// Table A-1's side limit: neither dimension may exceed sqrt(8 * MaxFS) macroblocks.
pub(crate) const MAX_SIDE_MBS: u64 = 543;

pub(crate) fn level_for(mb_w: u64, mb_h: u64, fps: u64) -> u8 {
    let fs = mb_w * mb_h;
    let side = mb_w.max(mb_h);
    LEVELS
        .iter()
        .find(|&&(_, mbps, max_fs)| {
            fs <= max_fs && fs.saturating_mul(fps) <= mbps && side * side <= max_fs * 8
        })
        .map_or(52, |l| l.0)
}

/// Encodes successive pictures of one size into NAL units.
pub(crate) struct Encoder {
    mb_w: usize,
    mb_h: usize,
    keyframe_interval: u64,
    /// Pictures since the last IDR; 0 means the next picture is an IDR.
    since_idr: u64,
    idr_count: u32,
    /// The previous picture as a decoder reconstructs it, which is exactly what was coded.
    prev: Yuv420,
    pub(crate) sps: Vec<u8>,
    pub(crate) pps: Vec<u8>,
}

impl Encoder {
    /// `width` x `height` is the shown (cropped) size and must be even; the MP4 writer
    /// checks that, and the size limits above, before creating an encoder.
    pub(crate) fn new(width: u32, height: u32, fps: u32, keyframe_interval: u32) -> Encoder {
        let mb_w = (width as usize).div_ceil(16);
        let mb_h = (height as usize).div_ceil(16);
        let mut sps = Vec::new();
        write_nal(3, NAL_SPS, &sps_rbsp(width, height, fps), &mut sps);
        let mut pps = Vec::new();
        write_nal(3, NAL_PPS, &pps_rbsp(), &mut pps);
        Encoder {
            mb_w,
            mb_h,
            keyframe_interval: keyframe_interval.max(1) as u64,
            since_idr: 0,
            idr_count: 0,
            prev: Yuv420::black(mb_w * 16, mb_h * 16),
            sps,
            pps,
        }
    }

    /// A black picture of this encoder's padded size, to convert frames into.
    pub(crate) fn blank_picture(&self) -> Yuv420 {
        Yuv420::black(self.mb_w * 16, self.mb_h * 16)
    }

    /// Appends the picture's one NAL unit (without start code or length) to `out` and says
    /// whether it is an IDR picture, i.e. a sync sample where playback can start.
    pub(crate) fn encode(&mut self, pic: &Yuv420, out: &mut Vec<u8>) -> bool {
        debug_assert_eq!((pic.width, pic.height), (self.mb_w * 16, self.mb_h * 16));
        let idr = self.since_idr == 0;
        let frame_num = (self.since_idr % (1 << LOG2_MAX_FRAME_NUM)) as u32;
        let mut w = BitWriter::default();
        // slice_header()
        w.ue(0); // first_mb_in_slice
        w.ue(if idr { SLICE_I } else { SLICE_P });
        w.ue(0); // pic_parameter_set_id
        w.bits(frame_num as u64, LOG2_MAX_FRAME_NUM);
        if idr {
            w.ue(self.idr_count % 65_536); // idr_pic_id: consecutive IDRs must differ
        } else {
            w.flag(false); // num_ref_idx_active_override_flag
            w.flag(false); // ref_pic_list_modification_flag_l0
        }
        // dec_ref_pic_marking()
        if idr {
            w.flag(false); // no_output_of_prior_pics_flag
            w.flag(false); // long_term_reference_flag
        } else {
            w.flag(false); // adaptive_ref_pic_marking_mode_flag: sliding window
        }
        w.se(0); // slice_qp_delta
        w.ue(1); // disable_deblocking_filter_idc: off
                 // slice_data()
        let mut block = [0u8; 384];
        let mut skip_run = 0u32;
        for mb_y in 0..self.mb_h {
            for mb_x in 0..self.mb_w {
                gather_macroblock(pic, mb_x, mb_y, &mut block);
                if !idr {
                    let mut before = [0u8; 384];
                    gather_macroblock(&self.prev, mb_x, mb_y, &mut before);
                    if before == block {
                        skip_run += 1;
                        continue;
                    }
                    w.ue(skip_run);
                    skip_run = 0;
                }
                w.ue(if idr { MB_I_PCM_IN_I } else { MB_I_PCM_IN_P });
                w.align_zero(); // pcm_alignment_zero_bit
                w.bytes(&block);
            }
        }
        if skip_run > 0 {
            w.ue(skip_run);
        }
        w.trailing();
        let (ref_idc, kind) = if idr { (3, NAL_IDR) } else { (2, NAL_SLICE) };
        write_nal(ref_idc, kind, &w.into_bytes(), out);
        if idr {
            self.idr_count = self.idr_count.wrapping_add(1);
        }
        self.since_idr = (self.since_idr + 1) % self.keyframe_interval;
        self.prev.clone_from(pic);
        idr
    }
}

/// The 384 samples of one macroblock in I_PCM order: 16x16 luma, then 8x8 Cb, then 8x8 Cr,
/// each in raster order.
pub(crate) fn gather_macroblock(pic: &Yuv420, mb_x: usize, mb_y: usize, out: &mut [u8; 384]) {
    let w = pic.width;
    for row in 0..16 {
        let start = (mb_y * 16 + row) * w + mb_x * 16;
        out[row * 16..][..16].copy_from_slice(&pic.y[start..][..16]);
    }
    let cw = w / 2;
    for row in 0..8 {
        let start = (mb_y * 8 + row) * cw + mb_x * 8;
        out[256 + row * 8..][..8].copy_from_slice(&pic.cb[start..][..8]);
        out[320 + row * 8..][..8].copy_from_slice(&pic.cr[start..][..8]);
    }
}

fn sps_rbsp(width: u32, height: u32, fps: u32) -> Vec<u8> {
    let mb_w = width.div_ceil(16);
    let mb_h = height.div_ceil(16);
    let mut w = BitWriter::default();
    w.bits(PROFILE_BASELINE as u64, 8);
    w.bits(CONSTRAINT_FLAGS as u64, 8);
    w.bits(level_for(mb_w as u64, mb_h as u64, fps as u64) as u64, 8);
    w.ue(0); // seq_parameter_set_id
    w.ue(LOG2_MAX_FRAME_NUM - 4);
    w.ue(2); // pic_order_cnt_type 2: output order is decoding order, nothing to send
    w.ue(1); // max_num_ref_frames
    w.flag(false); // gaps_in_frame_num_value_allowed_flag
    w.ue(mb_w - 1);
    w.ue(mb_h - 1); // pic_height_in_map_units_minus1
    w.flag(true); // frame_mbs_only_flag
    w.flag(true); // direct_8x8_inference_flag
    let (crop_right, crop_bottom) = ((mb_w * 16 - width) / 2, (mb_h * 16 - height) / 2);
    let crop = crop_right > 0 || crop_bottom > 0;
    w.flag(crop); // frame_cropping_flag; 4:2:0 frames crop in units of 2 pixels
    if crop {
        w.ue(0);
        w.ue(crop_right);
        w.ue(0);
        w.ue(crop_bottom);
    }
    w.flag(true); // vui_parameters_present_flag
    w.flag(true); // aspect_ratio_info_present_flag
    w.bits(1, 8); // aspect_ratio_idc 1: square pixels
    w.flag(false); // overscan_info_present_flag
    w.flag(true); // video_signal_type_present_flag
    w.bits(5, 3); // video_format: unspecified
    w.flag(false); // video_full_range_flag: limited range
    w.flag(true); // colour_description_present_flag
    w.bits(6, 8); // colour_primaries: SMPTE 170M
    w.bits(6, 8); // transfer_characteristics: SMPTE 170M
    w.bits(6, 8); // matrix_coefficients: SMPTE 170M (BT.601)
    w.flag(false); // chroma_loc_info_present_flag
    w.flag(true); // timing_info_present_flag
    w.bits(1, 32); // num_units_in_tick
    w.bits(2 * fps as u64, 32); // time_scale: a frame is two ticks (two fields)
    w.flag(true); // fixed_frame_rate_flag
    w.flag(false); // nal_hrd_parameters_present_flag
    w.flag(false); // vcl_hrd_parameters_present_flag
    w.flag(false); // pic_struct_present_flag
    w.flag(true); // bitstream_restriction_flag: lets players show each frame at once
    w.flag(true); // motion_vectors_over_pic_boundaries_flag
    w.ue(0); // max_bytes_per_pic_denom
    w.ue(0); // max_bits_per_mb_denom
    w.ue(16); // log2_max_mv_length_horizontal
    w.ue(16); // log2_max_mv_length_vertical
    w.ue(0); // max_num_reorder_frames
    w.ue(1); // max_dec_frame_buffering
    w.trailing();
    w.into_bytes()
}

fn pps_rbsp() -> Vec<u8> {
    let mut w = BitWriter::default();
    w.ue(0); // pic_parameter_set_id
    w.ue(0); // seq_parameter_set_id
    w.flag(false); // entropy_coding_mode_flag: CAVLC
    w.flag(false); // bottom_field_pic_order_in_frame_present_flag
    w.ue(0); // num_slice_groups_minus1
    w.ue(0); // num_ref_idx_l0_default_active_minus1
    w.ue(0); // num_ref_idx_l1_default_active_minus1
    w.flag(false); // weighted_pred_flag
    w.bits(0, 2); // weighted_bipred_idc
    w.se(0); // pic_init_qp_minus26
    w.se(0); // pic_init_qs_minus26
    w.se(0); // chroma_qp_index_offset
    w.flag(true); // deblocking_filter_control_present_flag: lets slices turn it off
    w.flag(false); // constrained_intra_pred_flag
    w.flag(false); // redundant_pic_cnt_present_flag
    w.trailing();
    w.into_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_golomb_codes_match_table_9_2() {
        let mut w = BitWriter::default();
        // 0 -> 1, 1 -> 010, 2 -> 011, 3 -> 00100, then se(-1) -> 011, se(2) -> 00100
        w.ue(0);
        w.ue(1);
        w.ue(2);
        w.ue(3);
        w.se(-1);
        w.se(2);
        w.trailing();
        // 1 010 011 00100 011 00100 1 + pad: 10100110 01000110 01001000
        assert_eq!(w.into_bytes(), vec![0b1010_0110, 0b0100_0110, 0b0100_1000]);
    }

    #[test]
    fn emulation_prevention_escapes_every_start_code_prefix() {
        let mut out = Vec::new();
        write_nal(3, NAL_IDR, &[0, 0, 0, 0, 0, 1, 0, 0, 3, 0, 0, 4], &mut out);
        assert_eq!(out, vec![0x65, 0, 0, 3, 0, 0, 3, 0, 1, 0, 0, 3, 3, 0, 0, 4]);
    }

    #[test]
    fn levels_follow_table_a1() {
        assert_eq!(level_for(10, 14, 60), 30); // 160x210 Atari frames
        assert_eq!(level_for(30, 40, 60), 31); // scaled 3x
        assert_eq!(level_for(120, 68, 60), 42); // 1920x1080
        assert_eq!(level_for(240, 135, 60), 52); // 3840x2160
    }

    #[test]
    fn unchanged_pictures_cost_a_few_bytes() {
        let mut enc = Encoder::new(160, 210, 60, 120);
        let pic = enc.blank_picture();
        let mut idr = Vec::new();
        assert!(enc.encode(&pic, &mut idr));
        assert!(idr.len() > 140 * 384, "an IDR picture carries every sample");
        let mut p = Vec::new();
        assert!(!enc.encode(&pic, &mut p));
        assert!(p.len() < 12, "an all-skip P picture is {} bytes", p.len());
    }
}
