//! Animated GIF (GIF89a), for places where a video player is not at hand.
//!
//! Colours: a GIF frame can only show 256 table entries. We keep one global table of the
//! colours actually seen (Atari frames use at most 128 colours, so they are always exact);
//! entry 0 is reserved as the transparent "unchanged" index. A frame that brings more colours
//! than the global table has room for gets its own local table, exact when the frame itself
//! has at most 255 colours, otherwise reduced to a 6x7x6 colour cube (the only lossy case).
//!
//! Size: after the first frame, each frame covers only the bounding box of the pixels that
//! changed, with unchanged pixels inside it transparent, drawn over the previous frame
//! ("do not dispose"). Atari frames change little, so this is small.
//!
//! Timing: delays are in hundredths of a second. Each frame gets the difference of its
//! rounded timestamps, so rates that divide 100 unevenly (such as 30 fps: 3, 3, 4, ...) keep
//! their average exactly. Browsers show delays under 2/100 s as 10/100 s, so no delay is
//! shorter than 2: above 50 fps (Atari's 60 fps included) a GIF plays at 50 fps, every frame
//! kept, i.e. 60 fps games run at 5/6 speed. Use MP4 for real-time playback.
//!
//! The GIF89a header comes first but holds the global table, so frames are spooled to a
//! temporary file and `finish` writes header, table and frames into the final file.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::atomic::TempFile;
use crate::{frame, Palette, VideoConfig, VideoError, VideoSummary};

const TRANSPARENT: u8 = 0;
/// A frame's own colour table and the index of each colour in it.
type LocalTable = (Vec<[u8; 3]>, HashMap<u32, u8>);
const NO_COLOUR: u32 = u32::MAX;
/// Minimum LZW code size for 8-bit indices.
const MIN_CODE_SIZE: u8 = 8;

/// Streams frames into an animated, looping GIF file.
pub struct GifWriter {
    path: PathBuf,
    config: VideoConfig,
    spool: Option<TempFile>,
    /// Global table entries after the reserved transparent entry 0.
    colours: Vec<[u8; 3]>,
    lookup: HashMap<u32, u8>,
    /// Colour shown at each (unscaled) pixel, as 0xRRGGBB; NO_COLOUR before the first frame.
    canvas: Vec<u32>,
    current: Vec<u32>,
    frames: u64,
    lzw: Lzw,
    block: Vec<u8>,
    rgb: Vec<u8>,
    failed: bool,
}

impl GifWriter {
    /// Checks the settings and opens the temporary file beside `path`; `path` itself appears
    /// only when [`GifWriter::finish`] succeeds.
    pub fn create(path: impl AsRef<Path>, config: VideoConfig) -> Result<GifWriter, VideoError> {
        let path = path.as_ref().to_path_buf();
        frame::check_config(&path, &config, frame::Target::Gif)?;
        let spool = TempFile::create_beside(&path, "frames")?;
        let n = config.width as usize * config.height as usize;
        Ok(GifWriter {
            path,
            config,
            spool: Some(spool),
            colours: Vec::new(),
            lookup: HashMap::new(),
            canvas: vec![NO_COLOUR; n],
            current: Vec::with_capacity(n),
            frames: 0,
            lzw: Lzw::new(),
            block: Vec::new(),
            rgb: Vec::new(),
            failed: false,
        })
    }

    pub fn frames(&self) -> u64 {
        self.frames
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends a frame of `width * height * 3` interleaved RGB bytes (unscaled).
    pub fn push_rgb(&mut self, rgb: &[u8]) -> Result<(), VideoError> {
        self.check_usable()?;
        let c = &self.config;
        frame::check_len(&self.path, self.frames, "RGB", c.width, c.height, 3, rgb.len())?;
        self.current.clear();
        self.current.extend(
            rgb.chunks_exact(3).map(|p| (p[0] as u32) << 16 | (p[1] as u32) << 8 | p[2] as u32),
        );
        self.block.clear();
        encode_frame(self);
        let spool = self.spool.as_mut().expect("spool present until finish");
        if let Err(e) = spool.write_all(&self.block) {
            self.failed = true;
            return Err(e);
        }
        std::mem::swap(&mut self.canvas, &mut self.current);
        self.frames += 1;
        Ok(())
    }

    /// Appends a frame of `width * height` palette indices (unscaled) with their palette.
    pub fn push_indexed(&mut self, indices: &[u8], palette: &Palette) -> Result<(), VideoError> {
        self.check_usable()?;
        let c = &self.config;
        let n = self.frames;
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

    /// Writes header, colour table and the spooled frames into the final file and renames
    /// it into place. Without a successful `finish`, no file appears at the path.
    pub fn finish(mut self) -> Result<VideoSummary, VideoError> {
        self.check_usable()?;
        if self.frames == 0 {
            return Err(VideoError::Empty { path: self.path.clone() });
        }
        let mut spool = self.spool.take().expect("spool present until finish");
        let mut out = TempFile::create_beside(&self.path, "gif")?;
        let (w, h) = self.size();
        let mut head = b"GIF89a".to_vec();
        head.extend_from_slice(&w.to_le_bytes());
        head.extend_from_slice(&h.to_le_bytes());
        // Global table present, 8 bits per primary, unsorted, 2^(7+1) entries.
        head.extend_from_slice(&[0x80 | 7 << 4 | 7, 0, 0]);
        head.extend_from_slice(&[0, 0, 0]); // entry 0: transparent, never shown
        for c in &self.colours {
            head.extend_from_slice(c);
        }
        head.resize(head.len() + 3 * (255 - self.colours.len()), 0);
        // NETSCAPE2.0 application extension: loop forever.
        head.extend_from_slice(&[0x21, 0xFF, 11]);
        head.extend_from_slice(b"NETSCAPE2.0");
        head.extend_from_slice(&[3, 1, 0, 0, 0]);
        out.write_all(&head)?;
        out.append_from(&mut spool)?;
        out.write_all(&[0x3B])?;
        let bytes = out.commit()?;
        drop(spool);
        Ok(VideoSummary { path: self.path.clone(), frames: self.frames, bytes })
    }

    fn size(&self) -> (u16, u16) {
        let c = &self.config;
        ((c.width * c.scale) as u16, (c.height * c.scale) as u16)
    }
}

/// Delay of frame `k` in hundredths of a second: see the module notes.
pub(crate) fn delay_cs(k: u64, fps: u32) -> u16 {
    let at = |k: u64| (k * 200 + fps as u64) / (2 * fps as u64);
    (at(k + 1) - at(k)).clamp(2, u16::MAX as u64) as u16
}

/// Appends the frame's graphic control extension and image to `g.block`, and rewrites
/// `g.current` to the colours that will actually be shown (which differ from the input only
/// in the colour-cube case).
fn encode_frame(g: &mut GifWriter) {
    let w = g.config.width as usize;
    let h = g.config.height as usize;
    let changed: Vec<bool> = g.current.iter().zip(&g.canvas).map(|(a, b)| a != b).collect();
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    for (i, _) in changed.iter().enumerate().filter(|c| *c.1) {
        let (x, y) = (i % w, i / w);
        x0 = x0.min(x);
        x1 = x1.max(x + 1);
        y0 = y0.min(y);
        y1 = y1.max(y + 1);
    }
    if x0 >= x1 {
        // Nothing changed: one transparent pixel still makes a frame, so frame count and
        // timing stay those of the input.
        (x0, y0, x1, y1) = (0, 0, 1, 1);
    }
    let in_box = |f: &mut dyn FnMut(usize)| {
        for y in y0..y1 {
            for i in y * w + x0..y * w + x1 {
                f(i);
            }
        }
    };

    // Colours of the changed pixels: the global table if they fit, else a local one.
    let mut fresh: Vec<u32> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut last = NO_COLOUR;
    let room = 255 - g.colours.len();
    in_box(&mut |i| {
        let c = g.current[i];
        if changed[i] {
            let known = c == last || g.lookup.contains_key(&c);
            if !known && fresh.len() <= room && seen.insert(c) {
                fresh.push(c);
            }
            last = c;
        }
    });
    let fits = fresh.len() <= room;
    let local: Option<LocalTable> = if fits {
        for c in fresh {
            g.colours.push(unpack(c));
            g.lookup.insert(c, g.colours.len() as u8);
        }
        None
    } else {
        let mut table = Vec::new();
        let mut map = HashMap::new();
        in_box(&mut |i| {
            let c = g.current[i];
            if changed[i] && table.len() < 256 && !map.contains_key(&c) {
                table.push(unpack(c));
                map.insert(c, table.len() as u8);
            }
        });
        if table.len() > 255 {
            // Too many colours for any table: show the nearest colour of a 6x7x6 cube.
            table = (0..252).map(cube_colour).collect();
            map = (0..252).map(|k| (pack(cube_colour(k)), k as u8 + 1)).collect();
            let current = &mut g.current;
            in_box(&mut |i| {
                if changed[i] {
                    current[i] = pack(cube_colour(cube_index(current[i])));
                }
            });
        }
        Some((table, map))
    };

    let s = g.config.scale as usize;
    let (bw, bh) = ((x1 - x0) * s, (y1 - y0) * s);
    let b = &mut g.block;
    // Graphic control extension: do not dispose, transparent index, delay.
    b.extend_from_slice(&[0x21, 0xF9, 4, 1 << 2 | 1]);
    b.extend_from_slice(&delay_cs(g.frames, g.config.fps).to_le_bytes());
    b.extend_from_slice(&[TRANSPARENT, 0]);
    b.push(0x2C);
    for v in [x0 * s, y0 * s, bw, bh] {
        b.extend_from_slice(&(v as u16).to_le_bytes());
    }
    match &local {
        Some((table, _)) => {
            b.push(0x80 | 7); // local table of 256 entries
            b.extend_from_slice(&[0, 0, 0]);
            for c in table {
                b.extend_from_slice(c);
            }
            b.resize(b.len() + 3 * (255 - table.len()), 0);
        }
        None => b.push(0),
    }

    let map = local.as_ref().map_or(&g.lookup, |l| &l.1);
    let mut indices = Vec::with_capacity(bw * bh);
    let mut row = Vec::with_capacity(bw);
    for y in y0..y1 {
        row.clear();
        for i in y * w + x0..y * w + x1 {
            let idx = if changed[i] { map[&g.current[i]] } else { TRANSPARENT };
            row.extend(std::iter::repeat_n(idx, s));
        }
        for _ in 0..s {
            indices.extend_from_slice(&row);
        }
    }

    let mut data = Vec::new();
    g.lzw.encode(&indices, &mut data);
    b.push(MIN_CODE_SIZE);
    for chunk in data.chunks(255) {
        b.push(chunk.len() as u8);
        b.extend_from_slice(chunk);
    }
    b.push(0);
}

fn unpack(c: u32) -> [u8; 3] {
    [(c >> 16) as u8, (c >> 8) as u8, c as u8]
}

fn pack(c: [u8; 3]) -> u32 {
    (c[0] as u32) << 16 | (c[1] as u32) << 8 | c[2] as u32
}

/// Entry `k` of the 6 (red) x 7 (green) x 6 (blue) cube: eye sensitivity favours green.
fn cube_colour(k: usize) -> [u8; 3] {
    let (r, g, b) = (k / 42, (k / 6) % 7, k % 6);
    [(r * 51) as u8, (g * 255 / 6) as u8, (b * 51) as u8]
}

fn cube_index(c: u32) -> usize {
    let [r, g, b] = unpack(c).map(|v| v as usize);
    let (r, g, b) = ((r + 25) / 51, (g * 6 + 127) / 255, (b + 25) / 51);
    r * 42 + g * 6 + b
}

/// GIF's variable-width LZW (codes of 9 to 12 bits, least significant bit first).
///
/// The code width grows when the next free code no longer fits, checked after each code is
/// written, which is the moment a decoder (one table entry behind the encoder) makes the
/// same decision. The table is cleared when it holds 4095 entries.
struct Lzw {
    /// child[prefix * 256 + byte] = code of prefix+byte, 0 when absent (no string has code
    /// 0 as an extension, since codes 0..=255 are the single bytes).
    child: Vec<u16>,
    used: Vec<usize>,
}

impl Lzw {
    fn new() -> Lzw {
        Lzw { child: vec![0; 4096 * 256], used: Vec::new() }
    }

    fn encode(&mut self, pixels: &[u8], out: &mut Vec<u8>) {
        let clear = 1u16 << MIN_CODE_SIZE;
        let eoi = clear + 1;
        let mut bits = BitsLsb { out, acc: 0, n: 0 };
        let mut width = MIN_CODE_SIZE as u32 + 1;
        let mut next = eoi + 1;
        bits.put(clear, width);
        let Some((&first, rest)) = pixels.split_first() else {
            bits.put(eoi, width);
            bits.flush();
            return;
        };
        let mut cur = first as u16;
        for &p in rest {
            let slot = cur as usize * 256 + p as usize;
            let child = self.child[slot];
            if child != 0 {
                cur = child;
                continue;
            }
            bits.put(cur, width);
            if next >= 1 << width && width < 12 {
                width += 1;
            }
            if next == 4095 {
                bits.put(clear, width);
                self.reset();
                width = MIN_CODE_SIZE as u32 + 1;
                next = eoi + 1;
            } else {
                self.child[slot] = next;
                self.used.push(slot);
                next += 1;
            }
            cur = p as u16;
        }
        bits.put(cur, width);
        if next >= 1 << width && width < 12 {
            width += 1;
        }
        bits.put(eoi, width);
        bits.flush();
        self.reset();
    }

    fn reset(&mut self) {
        for slot in self.used.drain(..) {
            self.child[slot] = 0;
        }
    }
}

struct BitsLsb<'a> {
    out: &'a mut Vec<u8>,
    acc: u32,
    n: u32,
}

impl BitsLsb<'_> {
    fn put(&mut self, code: u16, width: u32) {
        self.acc |= (code as u32) << self.n;
        self.n += width;
        while self.n >= 8 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.n -= 8;
        }
    }

    fn flush(&mut self) {
        if self.n > 0 {
            self.out.push(self.acc as u8);
            self.acc = 0;
            self.n = 0;
        }
    }
}

#[cfg(test)]
pub(crate) fn lzw_encode(pixels: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    Lzw::new().encode(pixels, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delays_keep_the_average_rate_and_never_drop_below_2cs() {
        let d: Vec<u16> = (0..6).map(|k| delay_cs(k, 30)).collect();
        assert_eq!(d, vec![3, 4, 3, 3, 4, 3]);
        assert_eq!((0..30).map(|k| delay_cs(k, 30) as u32).sum::<u32>(), 100);
        assert!((0..120).all(|k| delay_cs(k, 60) == 2), "60 fps plays at 50 fps");
        assert!((0..50).all(|k| delay_cs(k, 50) == 2));
        assert_eq!(delay_cs(0, 1), 100);
    }

    #[test]
    fn cube_round_trips_its_own_colours() {
        for k in 0..252 {
            assert_eq!(cube_index(pack(cube_colour(k))), k);
        }
        assert_eq!(cube_colour(251), [255, 255, 255]);
    }
}
