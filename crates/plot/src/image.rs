use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::{font, png, PlotError};

/// An sRGB colour.
pub type Rgb = [u8; 3];

/// An RGB raster, rows top to bottom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

impl Image {
    pub fn new(width: u32, height: u32, background: Rgb) -> Image {
        let n = width as usize * height as usize;
        Image { width, height, data: background.repeat(n) }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// Interleaved RGB bytes, `width * height * 3` of them.
    pub fn as_rgb(&self) -> &[u8] {
        &self.data
    }

    pub fn pixel(&self, x: u32, y: u32) -> Option<Rgb> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = (y as usize * self.width as usize + x as usize) * 3;
        Some([self.data[i], self.data[i + 1], self.data[i + 2]])
    }

    pub fn to_png(&self) -> Vec<u8> {
        png::encode_rgb(self.width, self.height, &self.data)
    }

    /// Writes the PNG atomically: a temporary file in the same directory, synced, then
    /// renamed, so a reader never sees half a picture.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<(), PlotError> {
        let path = path.as_ref();
        if self.width == 0 || self.height == 0 {
            return Err(PlotError::Empty { path: path.to_path_buf() });
        }
        write_atomic(path, &self.to_png())
    }

    /// The image of a PNG file as `to_png` writes it (8-bit RGB, non-interlaced), for reading
    /// back and checking what was saved; other or damaged files are an error.
    pub fn from_png(data: &[u8]) -> Result<Image, PlotError> {
        let (width, height, data) =
            png::decode_rgb(data).map_err(|reason| PlotError::Png { reason })?;
        Ok(Image { width, height, data })
    }

    /// An image of the given interleaved RGB bytes (`width * height * 3`, rows top to
    /// bottom): a game frame or any picture drawn elsewhere, to be saved as PNG.
    pub fn from_rgb(width: u32, height: u32, rgb: Vec<u8>) -> Result<Image, PlotError> {
        if rgb.len() as u64 != u64::from(width) * u64::from(height) * 3 {
            return Err(PlotError::RgbLength { width, height, len: rgb.len() });
        }
        Ok(Image { width, height, data: rgb })
    }

    /// Mixes `c` into the pixel with weight `alpha` (0..=1); outside the image is ignored.
    pub(crate) fn blend(&mut self, x: i64, y: i64, c: Rgb, alpha: f32) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 || alpha <= 0.0 {
            return;
        }
        let i = (y as usize * self.width as usize + x as usize) * 3;
        let a = alpha.min(1.0);
        for (d, &c) in self.data[i..i + 3].iter_mut().zip(&c) {
            let old = *d as f32;
            *d = (old + (c as f32 - old) * a).round() as u8;
        }
    }

    /// Fills the half-open rectangle [x0, x1) x [y0, y1).
    pub(crate) fn fill_rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb, alpha: f32) {
        for y in y0.max(0)..y1.min(self.height as i64) {
            for x in x0.max(0)..x1.min(self.width as i64) {
                self.blend(x, y, c, alpha);
            }
        }
    }

    /// Text with its top-left corner at (x, y).
    pub(crate) fn text(&mut self, x: i64, y: i64, text: &str, scale: usize, c: Rgb) {
        font::for_each_pixel(text, scale, |dx, dy| {
            self.blend(x + dx as i64, y + dy as i64, c, 1.0)
        });
    }

    /// Text turned a quarter left (read bottom to top), its box's top-left corner at (x, y).
    pub(crate) fn text_up(&mut self, x: i64, y: i64, text: &str, scale: usize, c: Rgb) {
        let len = font::text_width(text, scale) as i64;
        font::for_each_pixel(text, scale, |dx, dy| {
            self.blend(x + dy as i64, y + len - 1 - dx as i64, c, 1.0)
        });
    }
}

/// Anti-aliased coverage of one colour layer, so overlapping pieces of the same line or
/// band (joints, overlapping segments) do not darken where they meet.
pub(crate) struct Mask {
    x0: i64,
    y0: i64,
    w: i64,
    h: i64,
    cov: Vec<f32>,
}

impl Mask {
    /// A mask for the clip rectangle [x0, x1) x [y0, y1).
    pub(crate) fn new(x0: i64, y0: i64, x1: i64, y1: i64) -> Mask {
        let (w, h) = ((x1 - x0).max(0), (y1 - y0).max(0));
        Mask { x0, y0, w, h, cov: vec![0.0; (w * h) as usize] }
    }

    fn add(&mut self, x: i64, y: i64, c: f32) {
        let (lx, ly) = (x - self.x0, y - self.y0);
        if lx >= 0 && ly >= 0 && lx < self.w && ly < self.h {
            let v = &mut self.cov[(ly * self.w + lx) as usize];
            *v = v.max(c);
        }
    }

    /// A segment `width` pixels thick with round ends; coverage falls off over one pixel
    /// at the edge, which is what makes 2-pixel lines look smooth.
    pub(crate) fn segment(&mut self, a: (f64, f64), b: (f64, f64), width: f64) {
        let r = width / 2.0;
        let reach = r + 1.0;
        let bx0 = (a.0.min(b.0) - reach).floor().max(self.x0 as f64) as i64;
        let bx1 = (a.0.max(b.0) + reach).ceil().min((self.x0 + self.w) as f64) as i64;
        let by0 = (a.1.min(b.1) - reach).floor().max(self.y0 as f64) as i64;
        let by1 = (a.1.max(b.1) + reach).ceil().min((self.y0 + self.h) as f64) as i64;
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        for y in by0..by1 {
            for x in bx0..bx1 {
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                let t = if len2 > 0.0 {
                    (((px - a.0) * dx + (py - a.1) * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (cx, cy) = (a.0 + t * dx, a.1 + t * dy);
                let d = ((px - cx).powi(2) + (py - cy).powi(2)).sqrt();
                let c = (r + 0.5 - d).clamp(0.0, 1.0);
                if c > 0.0 {
                    self.add(x, y, c as f32);
                }
            }
        }
    }

    /// Fills column `x` between the heights `top` and `bottom` (pixel coordinates),
    /// covering the end pixels in proportion.
    pub(crate) fn span(&mut self, x: i64, top: f64, bottom: f64) {
        let (top, bottom) = (top.min(bottom), top.max(bottom));
        let y0 = top.floor().max(self.y0 as f64) as i64;
        let y1 = bottom.ceil().min((self.y0 + self.h) as f64) as i64;
        for y in y0..y1 {
            let c = (bottom.min(y as f64 + 1.0) - top.max(y as f64)).clamp(0.0, 1.0);
            self.add(x, y, c as f32);
        }
    }

    pub(crate) fn paint(&self, img: &mut Image, c: Rgb, alpha: f32) {
        for ly in 0..self.h {
            for lx in 0..self.w {
                let v = self.cov[(ly * self.w + lx) as usize];
                if v > 0.0 {
                    img.blend(self.x0 + lx, self.y0 + ly, c, v * alpha);
                }
            }
        }
    }
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path.file_name().ok_or_else(|| PlotError::Io {
        path: path.to_path_buf(),
        source: io::Error::new(io::ErrorKind::InvalidInput, "the path has no file name"),
    })?;
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = dir.join(format!(".{}.{}.{n}.tmp", name.to_string_lossy(), std::process::id()));
    let mut file = OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .open(&tmp)
        .map_err(|source| PlotError::Create { dir: dir.clone(), source })?;
    let result = (|| {
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, path)
    })();
    if let Err(source) = result {
        let _ = fs::remove_file(&tmp);
        return Err(PlotError::Io { path: path.to_path_buf(), source });
    }
    // Syncing the directory makes the new name durable; some file systems refuse, and the
    // file's content is already safe, so that failure is not reported.
    if let Ok(d) = File::open(&dir) {
        let _ = d.sync_all();
    }
    Ok(())
}
