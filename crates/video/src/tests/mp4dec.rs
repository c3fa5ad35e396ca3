//! A test-only reader for the MP4 files and the I_PCM/P_Skip H.264 subset we write. It is
//! strict: anything outside that subset, or any field with an unexpected value, is an error,
//! so the tests notice when the writer's syntax drifts.

use crate::yuv::Yuv420;

pub type R<T> = Result<T, String>;

/// The boxes directly inside `data`, as (type, body).
pub fn boxes(data: &[u8]) -> R<Vec<([u8; 4], &[u8])>> {
    let mut out = Vec::new();
    let mut rest = data;
    while !rest.is_empty() {
        if rest.len() < 8 {
            return Err(format!("{} stray bytes after the last box", rest.len()));
        }
        let size32 = u32::from_be_bytes(rest[..4].try_into().unwrap()) as u64;
        let kind: [u8; 4] = rest[4..8].try_into().unwrap();
        let (header, size) = match size32 {
            1 => (16, u64::from_be_bytes(rest[8..16].try_into().unwrap())),
            0 => (8, rest.len() as u64),
            s => (8, s),
        };
        if size < header as u64 || size > rest.len() as u64 {
            return Err(format!("box {} claims {size} bytes", String::from_utf8_lossy(&kind)));
        }
        out.push((kind, &rest[header..size as usize]));
        rest = &rest[size as usize..];
    }
    Ok(out)
}

pub fn child<'a>(data: &'a [u8], kind: &[u8; 4]) -> R<&'a [u8]> {
    let found: Vec<_> = boxes(data)?.into_iter().filter(|b| &b.0 == kind).collect();
    match found.as_slice() {
        [(_, body)] => Ok(body),
        _ => Err(format!(
            "expected one {} box, found {}",
            String::from_utf8_lossy(kind),
            found.len()
        )),
    }
}

pub fn path<'a>(data: &'a [u8], kinds: &[&[u8; 4]]) -> R<&'a [u8]> {
    kinds.iter().try_fold(data, |d, k| child(d, k))
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_be_bytes(b[at..at + 4].try_into().unwrap())
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_be_bytes(b[at..at + 2].try_into().unwrap())
}

/// Rows of a full box that holds an entry count and then `n`-field rows.
fn table(body: &[u8], n: usize) -> R<Vec<Vec<u32>>> {
    let count = u32_at(body, 4) as usize;
    if body.len() != 8 + count * n * 4 {
        return Err(format!("table of {count} rows has {} bytes", body.len()));
    }
    Ok((0..count).map(|r| (0..n).map(|f| u32_at(body, 8 + (r * n + f) * 4)).collect()).collect())
}

pub struct Mp4 {
    pub top: Vec<[u8; 4]>,
    pub movie_timescale: u32,
    pub movie_duration: u32,
    pub track_width: u32,
    pub track_height: u32,
    pub media_timescale: u32,
    pub media_duration: u32,
    pub entry_width: u16,
    pub entry_height: u16,
    pub avcc_profile: [u8; 3],
    pub sps: Vec<u8>,
    pub pps: Vec<u8>,
    pub stts: Vec<Vec<u32>>,
    pub sync: Vec<u32>,
    pub sizes: Vec<u32>,
    /// Each sample's bytes, located through stsc and stco/co64.
    pub samples: Vec<Vec<u8>>,
}

pub fn parse_mp4(file: &[u8]) -> R<Mp4> {
    let top: Vec<[u8; 4]> = boxes(file)?.iter().map(|b| b.0).collect();
    let moov = child(file, b"moov")?;
    let mvhd = child(moov, b"mvhd")?;
    let trak = child(moov, b"trak")?;
    let tkhd = child(trak, b"tkhd")?;
    let mdia = child(trak, b"mdia")?;
    let mdhd = child(mdia, b"mdhd")?;
    let hdlr = child(mdia, b"hdlr")?;
    if &hdlr[8..12] != b"vide" {
        return Err("handler is not vide".into());
    }
    let minf = child(mdia, b"minf")?;
    child(minf, b"vmhd")?;
    let dref = path(minf, &[b"dinf", b"dref"])?;
    if u32_at(dref, 4) != 1 || child(&dref[8..], b"url ")? != [0, 0, 0, 1] {
        return Err("dref must hold one self-contained url entry".into());
    }
    let stbl = child(minf, b"stbl")?;
    let stsd = child(stbl, b"stsd")?;
    if u32_at(stsd, 4) != 1 {
        return Err("stsd must hold one entry".into());
    }
    let avc1 = child(&stsd[8..], b"avc1")?;
    let avcc = child(&avc1[78..], b"avcC")?;
    if avcc[0] != 1 || avcc[4] != 0xFF || avcc[5] != 0xE1 {
        return Err(format!("avcC header {:02x?}", &avcc[..6]));
    }
    let sps_len = u16_at(avcc, 6) as usize;
    let sps = avcc[8..8 + sps_len].to_vec();
    let at = 8 + sps_len;
    if avcc[at] != 1 {
        return Err("avcC must hold one PPS".into());
    }
    let pps_len = u16_at(avcc, at + 1) as usize;
    let pps = avcc[at + 3..at + 3 + pps_len].to_vec();
    if avcc.len() != at + 3 + pps_len {
        return Err("bytes after the PPS in avcC".into());
    }

    let stts = table(child(stbl, b"stts")?, 2)?;
    let sync = table(child(stbl, b"stss")?, 1)?.into_iter().map(|r| r[0]).collect();
    let stsc = table(child(stbl, b"stsc")?, 3)?;
    let stsz = child(stbl, b"stsz")?;
    if u32_at(stsz, 4) != 0 {
        return Err("expected per-sample sizes".into());
    }
    let n = u32_at(stsz, 8) as usize;
    let sizes: Vec<u32> = (0..n).map(|i| u32_at(stsz, 12 + 4 * i)).collect();
    let offsets: Vec<u64> = match (child(stbl, b"stco"), child(stbl, b"co64")) {
        (Ok(b), Err(_)) => table(b, 1)?.into_iter().map(|r| r[0] as u64).collect(),
        (Err(_), Ok(b)) => {
            let count = u32_at(b, 4) as usize;
            (0..count)
                .map(|i| u64::from_be_bytes(b[8 + 8 * i..16 + 8 * i].try_into().unwrap()))
                .collect()
        }
        _ => return Err("expected exactly one of stco and co64".into()),
    };

    // Expand stsc into samples per chunk and cut the samples out of the file.
    let mut samples = Vec::new();
    let mut next = 0usize;
    for (c, &offset) in offsets.iter().enumerate() {
        let chunk = c as u32 + 1;
        let row = stsc.iter().rev().find(|r| r[0] <= chunk).ok_or("stsc does not cover chunk 1")?;
        let mut at = offset as usize;
        for _ in 0..row[1] {
            let size = *sizes.get(next).ok_or("stsc lists more samples than stsz")? as usize;
            samples.push(file.get(at..at + size).ok_or("sample outside the file")?.to_vec());
            at += size;
            next += 1;
        }
    }
    if next != n {
        return Err(format!("chunks hold {next} samples, stsz lists {n}"));
    }
    let mdat = child(file, b"mdat")?;
    let mdat_start = mdat.as_ptr() as usize - file.as_ptr() as usize;
    for &o in &offsets {
        if (o as usize) < mdat_start || o as usize > mdat_start + mdat.len() {
            return Err("a chunk offset points outside mdat".into());
        }
    }

    Ok(Mp4 {
        top,
        movie_timescale: u32_at(mvhd, 12),
        movie_duration: u32_at(mvhd, 16),
        track_width: u32_at(tkhd, 76) >> 16,
        track_height: u32_at(tkhd, 80) >> 16,
        media_timescale: u32_at(mdhd, 12),
        media_duration: u32_at(mdhd, 16),
        entry_width: u16_at(avc1, 24),
        entry_height: u16_at(avc1, 26),
        avcc_profile: [avcc[1], avcc[2], avcc[3]],
        sps,
        pps,
        stts,
        sync,
        sizes,
        samples,
    })
}

/// Removes emulation prevention bytes (00 00 03 -> 00 00).
pub fn unescape(nal: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(nal.len());
    let mut zeros = 0;
    for &b in nal {
        if zeros >= 2 && b == 3 {
            zeros = 0;
            continue;
        }
        out.push(b);
        zeros = if b == 0 { zeros + 1 } else { 0 };
    }
    out
}

pub struct Bits<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Bits<'a> {
    pub fn new(data: &'a [u8]) -> Bits<'a> {
        Bits { data, pos: 0 }
    }

    pub fn u(&mut self, n: usize) -> R<u64> {
        let mut v = 0u64;
        for _ in 0..n {
            let byte = *self.data.get(self.pos / 8).ok_or("read past the end of the RBSP")?;
            v = (v << 1) | ((byte >> (7 - self.pos % 8)) & 1) as u64;
            self.pos += 1;
        }
        Ok(v)
    }

    pub fn flag(&mut self) -> R<bool> {
        Ok(self.u(1)? == 1)
    }

    pub fn ue(&mut self) -> R<u32> {
        let mut zeros = 0;
        while self.u(1)? == 0 {
            zeros += 1;
            if zeros > 32 {
                return Err("Exp-Golomb code too long".into());
            }
        }
        Ok(((1u64 << zeros) - 1 + self.u(zeros)?) as u32)
    }

    pub fn se(&mut self) -> R<i32> {
        let k = self.ue()? as i64;
        Ok(if k % 2 == 1 { (k + 1) / 2 } else { -(k / 2) } as i32)
    }

    /// Reads zero bits up to the next byte boundary.
    pub fn align_zero(&mut self) -> R<()> {
        while !self.pos.is_multiple_of(8) {
            if self.u(1)? != 0 {
                return Err("non-zero alignment bit".into());
            }
        }
        Ok(())
    }

    pub fn bytes(&mut self, n: usize) -> R<&'a [u8]> {
        if !self.pos.is_multiple_of(8) {
            return Err("byte read off a byte boundary".into());
        }
        let start = self.pos / 8;
        let b = self.data.get(start..start + n).ok_or("PCM samples run past the end")?;
        self.pos += 8 * n;
        Ok(b)
    }

    /// more_rbsp_data(): is there anything before the rbsp_stop_one_bit?
    pub fn more_data(&self) -> bool {
        let last_one =
            (0..self.data.len() * 8).rev().find(|&p| (self.data[p / 8] >> (7 - p % 8)) & 1 == 1);
        matches!(last_one, Some(p) if p > self.pos)
    }

    /// rbsp_trailing_bits() and the end of the RBSP.
    pub fn trailing(&mut self) -> R<()> {
        if self.u(1)? != 1 {
            return Err("missing rbsp_stop_one_bit".into());
        }
        self.align_zero()?;
        if self.pos / 8 != self.data.len() {
            return Err(format!(
                "{} bytes after the trailing bits",
                self.data.len() - self.pos / 8
            ));
        }
        Ok(())
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Sps {
    pub profile: u8,
    pub constraints: u8,
    pub level: u8,
    pub log2_max_frame_num: u32,
    pub mb_w: u32,
    pub mb_h: u32,
    /// Cropped (shown) size.
    pub width: u32,
    pub height: u32,
    pub colour: Option<(u8, u8, u8, bool)>,
    pub fps: Option<f64>,
    pub max_num_reorder_frames: Option<u32>,
}

pub fn parse_sps(nal: &[u8]) -> R<Sps> {
    if nal[0] != 0x67 {
        return Err(format!("SPS header byte {:#x}", nal[0]));
    }
    let rbsp = unescape(&nal[1..]);
    let mut b = Bits::new(&rbsp);
    let profile = b.u(8)? as u8;
    let constraints = b.u(8)? as u8;
    let level = b.u(8)? as u8;
    if b.ue()? != 0 {
        return Err("sps id".into());
    }
    if profile != 66 {
        return Err(format!("profile {profile}, expected Baseline"));
    }
    let log2_max_frame_num = b.ue()? + 4;
    if b.ue()? != 2 {
        return Err("expected pic_order_cnt_type 2".into());
    }
    if b.ue()? != 1 || b.flag()? {
        return Err("expected one reference frame and no frame_num gaps".into());
    }
    let mb_w = b.ue()? + 1;
    let mb_h = b.ue()? + 1;
    if !b.flag()? {
        return Err("expected frame_mbs_only_flag".into());
    }
    b.flag()?; // direct_8x8_inference_flag
    let (mut width, mut height) = (mb_w * 16, mb_h * 16);
    if b.flag()? {
        let (l, r, t, bo) = (b.ue()?, b.ue()?, b.ue()?, b.ue()?);
        width -= 2 * (l + r);
        height -= 2 * (t + bo);
    }
    let mut colour = None;
    let mut fps = None;
    let mut max_num_reorder_frames = None;
    if b.flag()? {
        if b.flag()? && b.u(8)? == 255 {
            b.u(32)?; // extended sample aspect ratio
        }
        if b.flag()? {
            b.flag()?;
        }
        if b.flag()? {
            b.u(3)?;
            let full = b.flag()?;
            if b.flag()? {
                colour = Some((b.u(8)? as u8, b.u(8)? as u8, b.u(8)? as u8, full));
            }
        }
        if b.flag()? {
            b.ue()?;
            b.ue()?;
        }
        if b.flag()? {
            let units = b.u(32)? as f64;
            let scale = b.u(32)? as f64;
            b.flag()?;
            fps = Some(scale / (2.0 * units));
        }
        if b.flag()? || b.flag()? {
            return Err("HRD parameters are not expected".into());
        }
        b.flag()?; // pic_struct_present_flag
        if b.flag()? {
            b.flag()?;
            for _ in 0..4 {
                b.ue()?;
            }
            max_num_reorder_frames = Some(b.ue()?);
            b.ue()?;
        }
    }
    b.trailing()?;
    Ok(Sps {
        profile,
        constraints,
        level,
        log2_max_frame_num,
        mb_w,
        mb_h,
        width,
        height,
        colour,
        fps,
        max_num_reorder_frames,
    })
}

pub fn check_pps(nal: &[u8]) -> R<()> {
    if nal[0] != 0x68 {
        return Err(format!("PPS header byte {:#x}", nal[0]));
    }
    let rbsp = unescape(&nal[1..]);
    let mut b = Bits::new(&rbsp);
    let ids = (b.ue()?, b.ue()?);
    let cavlc = !b.flag()?;
    let no_field_poc = !b.flag()?;
    let groups = b.ue()?;
    let refs = (b.ue()?, b.ue()?);
    let weights = (b.flag()?, b.u(2)?);
    let qps = (b.se()?, b.se()?, b.se()?);
    let deblocking_control = b.flag()?;
    let tail = (b.flag()?, b.flag()?);
    b.trailing()?;
    let ok = ids == (0, 0)
        && cavlc
        && no_field_poc
        && groups == 0
        && refs == (0, 0)
        && weights == (false, 0)
        && qps == (0, 0, 0)
        && deblocking_control
        && tail == (false, false);
    ok.then_some(()).ok_or_else(|| "unexpected PPS field".into())
}

/// Decodes every sample in order and returns the pictures, checking frame_num, slice types
/// and that IDR pictures are exactly the sync samples.
pub fn decode_all(mp4: &Mp4) -> R<Vec<Yuv420>> {
    let sps = parse_sps(&mp4.sps)?;
    check_pps(&mp4.pps)?;
    let (mb_w, mb_h) = (sps.mb_w as usize, sps.mb_h as usize);
    let mut pic = Yuv420::black(mb_w * 16, mb_h * 16);
    let mut out = Vec::new();
    let mut frame_num = 0u64;
    for (i, sample) in mp4.samples.iter().enumerate() {
        let len = u32_at(sample, 0) as usize;
        if len + 4 != sample.len() {
            return Err(format!("sample {i}: one length-prefixed NAL expected"));
        }
        let nal = &sample[4..];
        let idr = match nal[0] {
            0x65 => true,
            0x41 => false,
            h => return Err(format!("sample {i}: NAL header {h:#x}")),
        };
        if idr != mp4.sync.contains(&(i as u32 + 1)) {
            return Err(format!("sample {i}: IDR and stss disagree"));
        }
        if i == 0 && !idr {
            return Err("the first picture is not an IDR".into());
        }
        let rbsp = unescape(&nal[1..]);
        let mut b = Bits::new(&rbsp);
        if b.ue()? != 0 {
            return Err("first_mb_in_slice".into());
        }
        let slice_type = b.ue()?;
        if slice_type != if idr { 7 } else { 5 } || b.ue()? != 0 {
            return Err(format!("sample {i}: slice type {slice_type}"));
        }
        let fnum = b.u(sps.log2_max_frame_num as usize)?;
        let expected = if idr { 0 } else { (frame_num + 1) % (1 << sps.log2_max_frame_num) };
        if fnum != expected {
            return Err(format!("sample {i}: frame_num {fnum}, expected {expected}"));
        }
        frame_num = fnum;
        if idr {
            b.ue()?; // idr_pic_id
            if b.flag()? || b.flag()? {
                return Err("unexpected IDR marking flags".into());
            }
        } else if b.flag()? || b.flag()? || b.flag()? {
            return Err("unexpected override, list modification or marking".into());
        }
        if b.se()? != 0 || b.ue()? != 1 {
            return Err("expected qp delta 0 and deblocking off".into());
        }
        let total = mb_w * mb_h;
        let mut mb = 0usize;
        let mut block = [0u8; 384];
        while mb < total {
            if !idr {
                let run = b.ue()? as usize;
                if mb + run > total {
                    return Err("skip run past the last macroblock".into());
                }
                mb += run; // skipped: keep the previous picture's samples
                if mb == total {
                    break;
                }
            }
            let mb_type = b.ue()?;
            if mb_type != if idr { 25 } else { 30 } {
                return Err(format!("sample {i}: mb_type {mb_type} is not I_PCM"));
            }
            b.align_zero()?;
            block.copy_from_slice(b.bytes(384)?);
            put_macroblock(&mut pic, mb % mb_w, mb / mb_w, &block);
            mb += 1;
            if mb < total && !b.more_data() {
                return Err("slice data ended early".into());
            }
        }
        b.trailing()?;
        out.push(pic.clone());
    }
    Ok(out)
}

fn put_macroblock(pic: &mut Yuv420, mb_x: usize, mb_y: usize, block: &[u8; 384]) {
    let w = pic.width;
    for row in 0..16 {
        let start = (mb_y * 16 + row) * w + mb_x * 16;
        pic.y[start..start + 16].copy_from_slice(&block[row * 16..][..16]);
    }
    let cw = w / 2;
    for row in 0..8 {
        let start = (mb_y * 8 + row) * cw + mb_x * 8;
        pic.cb[start..start + 8].copy_from_slice(&block[256 + row * 8..][..8]);
        pic.cr[start..start + 8].copy_from_slice(&block[320 + row * 8..][..8]);
    }
}
