//! MP4 (ISO/IEC 14496-12 and -14, with the AVC file format of 14496-15) around our H.264.
//!
//! Samples are spooled to a temporary file while frames arrive, so memory stays at a few
//! bytes per frame (size and sync flag). `finish` then writes the final file "fast start":
//! ftyp, moov (the index), and mdat last, so a browser can start playing before the whole
//! file has arrived.

use std::path::{Path, PathBuf};

use crate::atomic::TempFile;
use crate::h264::Encoder;
use crate::yuv::Yuv420;
use crate::{frame, Palette, VideoConfig, VideoError, VideoSummary};

/// Media time units per second. A multiple of every frame rate we accept, so one frame is a
/// whole number of units and timestamps never drift.
fn media_timescale(fps: u32) -> u32 {
    fps * 1000
}
const MOVIE_TIMESCALE: u32 = 1000;

/// Streams frames into an H.264 MP4 file.
pub struct Mp4Writer {
    path: PathBuf,
    config: VideoConfig,
    encoder: Encoder,
    picture: Yuv420,
    spool: Option<TempFile>,
    sample_sizes: Vec<u32>,
    sync_samples: Vec<u32>,
    data_len: u64,
    nal: Vec<u8>,
    rgb: Vec<u8>,
    failed: bool,
}

impl Mp4Writer {
    /// Checks the settings and opens the temporary file beside `path`; `path` itself appears
    /// only when [`Mp4Writer::finish`] succeeds.
    pub fn create(path: impl AsRef<Path>, config: VideoConfig) -> Result<Mp4Writer, VideoError> {
        let path = path.as_ref().to_path_buf();
        let (w, h) = frame::check_config(&path, &config, frame::Target::Mp4)?;
        let keyframes = config.keyframe_interval.unwrap_or(config.fps.saturating_mul(2));
        let encoder = Encoder::new(w, h, config.fps, keyframes.max(1));
        let picture = encoder.blank_picture();
        let spool = TempFile::create_beside(&path, "mdat")?;
        Ok(Mp4Writer {
            path,
            config,
            encoder,
            picture,
            spool: Some(spool),
            sample_sizes: Vec::new(),
            sync_samples: Vec::new(),
            data_len: 0,
            nal: Vec::new(),
            rgb: Vec::new(),
            failed: false,
        })
    }

    /// Frames pushed so far.
    pub fn frames(&self) -> u64 {
        self.sample_sizes.len() as u64
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends a frame of `width * height * 3` interleaved RGB bytes (unscaled).
    pub fn push_rgb(&mut self, rgb: &[u8]) -> Result<(), VideoError> {
        self.check_usable()?;
        let c = &self.config;
        frame::check_len(&self.path, self.frames(), "RGB", c.width, c.height, 3, rgb.len())?;
        self.picture.fill_from_rgb(rgb, c.width as usize, c.height as usize, c.scale as usize);
        self.write_picture()
    }

    /// Appends a frame of `width * height` palette indices (unscaled), such as the screen
    /// ALE reports, with the palette that gives their colours.
    pub fn push_indexed(&mut self, indices: &[u8], palette: &Palette) -> Result<(), VideoError> {
        self.check_usable()?;
        let c = &self.config;
        let n = self.frames();
        frame::check_len(&self.path, n, "palette-index", c.width, c.height, 1, indices.len())?;
        let mut rgb = std::mem::take(&mut self.rgb);
        frame::indexed_to_rgb(indices, palette, &mut rgb);
        let result = self.push_rgb(&rgb);
        self.rgb = rgb;
        result
    }

    fn check_usable(&self) -> Result<(), VideoError> {
        if self.failed {
            return Err(VideoError::Failed { path: self.path.clone() });
        }
        Ok(())
    }

    fn write_picture(&mut self) -> Result<(), VideoError> {
        if self.sample_sizes.len() == u32::MAX as usize {
            self.failed = true;
            return Err(VideoError::Config {
                path: self.path.clone(),
                reason: "an MP4 track holds at most 2^32 - 1 frames; start a new file".into(),
            });
        }
        self.nal.clear();
        // Each sample is its NAL units, each preceded by a 4-byte big-endian length (the
        // avcC's lengthSizeMinusOne is 3).
        self.nal.extend_from_slice(&[0; 4]);
        let idr = self.encoder.encode(&self.picture, &mut self.nal);
        let nal_len = (self.nal.len() - 4) as u32;
        self.nal[..4].copy_from_slice(&nal_len.to_be_bytes());
        let spool = self.spool.as_mut().expect("spool present until finish");
        if let Err(e) = spool.write_all(&self.nal) {
            self.failed = true;
            return Err(e);
        }
        self.data_len += self.nal.len() as u64;
        self.sample_sizes.push(self.nal.len() as u32);
        if idr {
            self.sync_samples.push(self.sample_sizes.len() as u32);
        }
        Ok(())
    }

    /// Writes the index and the spooled samples into the final file and renames it into
    /// place. Without a successful `finish` (an error, or the writer dropped), no file
    /// appears at the path and the temporary files are removed.
    pub fn finish(mut self) -> Result<VideoSummary, VideoError> {
        self.check_usable()?;
        if self.sample_sizes.is_empty() {
            return Err(VideoError::Empty { path: self.path.clone() });
        }
        let mut spool = self.spool.take().expect("spool present until finish");
        let mut out = TempFile::create_beside(&self.path, "mp4")?;
        let ftyp = ftyp();
        let mdat_header_len = if self.data_len + 8 > u32::MAX as u64 { 16 } else { 8 };
        let mut moov = self.moov(false, 0);
        let first_offset = (ftyp.len() + moov.len() + mdat_header_len) as u64;
        if first_offset + self.data_len > u32::MAX as u64 {
            // 32-bit chunk offsets would overflow: use co64, whose size does not depend on
            // the offsets, so one more pass settles them.
            moov = self.moov(true, 0);
            let first_offset = (ftyp.len() + moov.len() + mdat_header_len) as u64;
            moov = self.moov(true, first_offset);
        } else {
            moov = self.moov(false, first_offset);
        }
        out.write_all(&ftyp)?;
        out.write_all(&moov)?;
        if mdat_header_len == 16 {
            out.write_all(&1u32.to_be_bytes())?;
            out.write_all(b"mdat")?;
            out.write_all(&(self.data_len + 16).to_be_bytes())?;
        } else {
            out.write_all(&((self.data_len + 8) as u32).to_be_bytes())?;
            out.write_all(b"mdat")?;
        }
        out.append_from(&mut spool)?;
        let bytes = out.commit()?;
        drop(spool);
        Ok(VideoSummary { path: self.path.clone(), frames: self.frames(), bytes })
    }

    fn samples_per_chunk(&self) -> u32 {
        self.config.fps.max(1)
    }

    fn moov(&self, co64: bool, first_offset: u64) -> Vec<u8> {
        let c = &self.config;
        let (width, height) = (c.width * c.scale, c.height * c.scale);
        let frames = self.sample_sizes.len() as u64;
        let timescale = media_timescale(c.fps);
        let delta = timescale / c.fps;
        let media_duration = frames * delta as u64;
        let movie_duration = frames * MOVIE_TIMESCALE as u64 / c.fps as u64;
        let fit = |d: u64| d.min(u32::MAX as u64) as u32;

        let mut mvhd = full_box(0, 0);
        for v in [0, 0, MOVIE_TIMESCALE, fit(movie_duration), 0x0001_0000] {
            mvhd.extend_from_slice(&v.to_be_bytes()); // times, timescale, duration, rate 1.0
        }
        mvhd.extend_from_slice(&0x0100u16.to_be_bytes()); // volume 1.0
        mvhd.extend_from_slice(&[0; 10]);
        mvhd.extend_from_slice(&matrix());
        mvhd.extend_from_slice(&[0; 24]); // pre_defined
        mvhd.extend_from_slice(&2u32.to_be_bytes()); // next_track_ID

        let mut tkhd = full_box(0, 0x3); // enabled, in movie
        for v in [0, 0, 1, 0, fit(movie_duration), 0, 0] {
            tkhd.extend_from_slice(&v.to_be_bytes()); // times, track_ID, -, duration, -
        }
        tkhd.extend_from_slice(&[0; 8]); // layer, alternate_group, volume, reserved
        tkhd.extend_from_slice(&matrix());
        tkhd.extend_from_slice(&(width << 16).to_be_bytes());
        tkhd.extend_from_slice(&(height << 16).to_be_bytes());

        let mut mdhd = full_box(0, 0);
        for v in [0, 0, timescale, fit(media_duration)] {
            mdhd.extend_from_slice(&v.to_be_bytes());
        }
        mdhd.extend_from_slice(&0x55C4u16.to_be_bytes()); // language "und"
        mdhd.extend_from_slice(&[0; 2]);

        let mut hdlr = full_box(0, 0);
        hdlr.extend_from_slice(&[0; 4]);
        hdlr.extend_from_slice(b"vide");
        hdlr.extend_from_slice(&[0; 12]);
        hdlr.extend_from_slice(b"VideoHandler\0");

        let mut vmhd = full_box(0, 1);
        vmhd.extend_from_slice(&[0; 8]); // graphicsmode, opcolor

        let url = full_box(0, 1); // flag 1: the media is in this file
        let mut dref = full_box(0, 0);
        dref.extend_from_slice(&1u32.to_be_bytes());
        dref.extend(mp4_box(b"url ", &url));
        let dinf = mp4_box(b"dinf", &mp4_box(b"dref", &dref));

        let stbl = [
            mp4_box(b"stsd", &self.stsd(width, height)),
            mp4_box(b"stts", &table(&[[frames as u32, delta]])),
            mp4_box(b"stss", &table(&self.sync_samples.iter().map(|&s| [s]).collect::<Vec<_>>())),
            mp4_box(b"stsc", &self.stsc()),
            mp4_box(b"stsz", &self.stsz()),
            self.chunk_offsets(co64, first_offset),
        ]
        .concat();

        let minf = [mp4_box(b"vmhd", &vmhd), dinf, mp4_box(b"stbl", &stbl)].concat();
        let mdia =
            [mp4_box(b"mdhd", &mdhd), mp4_box(b"hdlr", &hdlr), mp4_box(b"minf", &minf)].concat();
        let trak = [mp4_box(b"tkhd", &tkhd), mp4_box(b"mdia", &mdia)].concat();
        mp4_box(b"moov", &[mp4_box(b"mvhd", &mvhd), mp4_box(b"trak", &trak)].concat())
    }

    fn stsd(&self, width: u32, height: u32) -> Vec<u8> {
        let sps = &self.encoder.sps;
        let pps = &self.encoder.pps;
        let mut avcc = vec![1, sps[1], sps[2], sps[3], 0xFC | 3, 0xE0 | 1];
        avcc.extend_from_slice(&(sps.len() as u16).to_be_bytes());
        avcc.extend_from_slice(sps);
        avcc.push(1);
        avcc.extend_from_slice(&(pps.len() as u16).to_be_bytes());
        avcc.extend_from_slice(pps);

        let mut avc1 = vec![0; 6]; // reserved
        avc1.extend_from_slice(&1u16.to_be_bytes()); // data_reference_index
        avc1.extend_from_slice(&[0; 16]); // pre_defined, reserved
        avc1.extend_from_slice(&(width as u16).to_be_bytes());
        avc1.extend_from_slice(&(height as u16).to_be_bytes());
        avc1.extend_from_slice(&0x0048_0000u32.to_be_bytes()); // 72 dpi
        avc1.extend_from_slice(&0x0048_0000u32.to_be_bytes());
        avc1.extend_from_slice(&[0; 4]);
        avc1.extend_from_slice(&1u16.to_be_bytes()); // frame_count
        let name = b"atari-dqn video";
        let mut compressor = [0u8; 32];
        compressor[0] = name.len() as u8;
        compressor[1..=name.len()].copy_from_slice(name);
        avc1.extend_from_slice(&compressor);
        avc1.extend_from_slice(&0x0018u16.to_be_bytes()); // depth: colour
        avc1.extend_from_slice(&(-1i16).to_be_bytes());
        avc1.extend(mp4_box(b"avcC", &avcc));

        let mut stsd = full_box(0, 0);
        stsd.extend_from_slice(&1u32.to_be_bytes());
        stsd.extend(mp4_box(b"avc1", &avc1));
        stsd
    }

    fn chunk_count(&self) -> u64 {
        (self.sample_sizes.len() as u64).div_ceil(self.samples_per_chunk() as u64)
    }

    fn stsc(&self) -> Vec<u8> {
        let per = self.samples_per_chunk();
        let n = self.sample_sizes.len() as u32;
        let chunks = self.chunk_count() as u32;
        let mut rows = vec![[1, per.min(n), 1]];
        let last = n - (chunks - 1) * per;
        if chunks > 1 && last != per {
            rows.push([chunks, last, 1]);
        }
        table(&rows)
    }

    fn stsz(&self) -> Vec<u8> {
        let mut b = full_box(0, 0);
        b.extend_from_slice(&0u32.to_be_bytes()); // sample_size 0: sizes follow
        b.extend_from_slice(&(self.sample_sizes.len() as u32).to_be_bytes());
        for s in &self.sample_sizes {
            b.extend_from_slice(&s.to_be_bytes());
        }
        b
    }

    fn chunk_offsets(&self, co64: bool, first_offset: u64) -> Vec<u8> {
        let mut b = full_box(0, 0);
        b.extend_from_slice(&(self.chunk_count() as u32).to_be_bytes());
        let mut offset = first_offset;
        for chunk in self.sample_sizes.chunks(self.samples_per_chunk() as usize) {
            if co64 {
                b.extend_from_slice(&offset.to_be_bytes());
            } else {
                b.extend_from_slice(&(offset as u32).to_be_bytes());
            }
            offset += chunk.iter().map(|&s| s as u64).sum::<u64>();
        }
        mp4_box(if co64 { b"co64" } else { b"stco" }, &b)
    }
}

fn ftyp() -> Vec<u8> {
    let mut b = b"isom".to_vec();
    b.extend_from_slice(&0x200u32.to_be_bytes());
    for brand in [b"isom", b"iso2", b"avc1", b"mp41"] {
        b.extend_from_slice(brand);
    }
    mp4_box(b"ftyp", &b)
}

/// The identity transformation matrix of mvhd and tkhd (16.16 and 2.30 fixed point).
fn matrix() -> Vec<u8> {
    [0x0001_0000u32, 0, 0, 0, 0x0001_0000, 0, 0, 0, 0x4000_0000]
        .iter()
        .flat_map(|v| v.to_be_bytes())
        .collect()
}

fn full_box(version: u8, flags: u32) -> Vec<u8> {
    let mut b = flags.to_be_bytes().to_vec();
    b[0] = version;
    b
}

/// A full box body holding an entry count and then rows of 32-bit fields.
fn table<const N: usize>(rows: &[[u32; N]]) -> Vec<u8> {
    let mut b = full_box(0, 0);
    b.extend_from_slice(&(rows.len() as u32).to_be_bytes());
    for row in rows {
        for v in row {
            b.extend_from_slice(&v.to_be_bytes());
        }
    }
    b
}

pub(crate) fn mp4_box(kind: &[u8; 4], body: &[u8]) -> Vec<u8> {
    let mut b = Vec::with_capacity(body.len() + 8);
    b.extend_from_slice(&((body.len() + 8) as u32).to_be_bytes());
    b.extend_from_slice(kind);
    b.extend_from_slice(body);
    b
}
