//! A live window, Gymnasium's `render_mode="human"`, spoken to over the X11 protocol.
//!
//! `x11rb`'s pure-Rust connection talks to the X server directly over its socket, so
//! nothing links against Xlib or any other C library, and an SSH session with X forwarding
//! or Xvfb works like a desktop. Frames are sent with PutImage in the server's own pixel
//! layout; the last one is kept so the window can repaint itself when uncovered.

use std::ffi::OsString;
use std::thread;
use std::time::{Duration, Instant};

use x11rb::connection::{Connection, RequestConnection};
use x11rb::protocol::xproto::{
    AtomEnum, ConnectionExt as _, CreateGCAux, CreateWindowAux, EventMask, ImageFormat, ImageOrder,
    PropMode, VisualClass, WindowClass,
};
use x11rb::protocol::Event;
use x11rb::rust_connection::RustConnection;
use x11rb::wrapper::ConnectionExt as _;

use crate::frame::{self, MAX_SCALE};
use crate::{Palette, WindowError, DEFAULT_FPS};

/// How to show frames.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WindowConfig {
    /// Window title, e.g. "atari-dqn — Breakout" (any UTF-8).
    pub title: String,
    /// Size of the frames you show; the window is `scale` times larger.
    pub width: u32,
    pub height: u32,
    /// Whole-number enlargement by pixel repetition (1..=16).
    pub scale: u32,
    /// Frames shown per second; 0 shows each frame as soon as it arrives.
    pub fps: u32,
    /// The X display, such as ":0"; `None` takes `$DISPLAY`.
    pub display: Option<String>,
}

impl WindowConfig {
    /// An Atari-sized window (160x210) enlarged 3 times, paced at 60 fps.
    pub fn new(title: impl Into<String>) -> WindowConfig {
        WindowConfig {
            title: title.into(),
            width: crate::ATARI_WIDTH,
            height: crate::ATARI_HEIGHT,
            scale: 3,
            fps: DEFAULT_FPS,
            display: None,
        }
    }
}

/// Whether the user still has the window open. An evaluation loop should stop showing
/// (and usually stop the episode) on `Closed`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WindowState {
    Open,
    Closed,
}

/// How the server wants pixel values laid out in a ZPixmap image.
struct PixelLayout {
    depth: u8,
    bytes_per_pixel: usize,
    scanline_pad_bytes: usize,
    msb_first: bool,
    /// (shift, bits) of red, green and blue within a pixel value.
    channels: [(u32, u32); 3],
}

impl PixelLayout {
    fn pixel(&self, rgb: [u8; 3]) -> u32 {
        let mut v = 0u32;
        for (c, &(shift, bits)) in rgb.iter().zip(&self.channels) {
            v |= ((*c as u32) >> (8 - bits)) << shift;
        }
        v
    }

    fn stride(&self, width: usize) -> usize {
        (width * self.bytes_per_pixel).next_multiple_of(self.scanline_pad_bytes)
    }
}

/// An open window. Dropping it closes the window.
pub struct Window {
    conn: RustConnection,
    window: u32,
    gc: u32,
    wm_protocols: u32,
    wm_delete_window: u32,
    display: String,
    config: WindowConfig,
    layout: PixelLayout,
    /// The last frame in server layout, for repainting on Expose.
    image: Vec<u8>,
    period: Option<Duration>,
    next_due: Option<Instant>,
    state: WindowState,
}

impl Window {
    /// Opens and maps the window. Fails with "no X display: set DISPLAY or use --video DIR"
    /// when no display is named or the server cannot be reached.
    pub fn open(config: WindowConfig) -> Result<Window, WindowError> {
        let display = display_name(config.display.as_deref(), std::env::var_os("DISPLAY"))?;
        if config.width == 0 || config.height == 0 {
            return Err(WindowError::Config {
                reason: format!("the frame size {}x{} is empty", config.width, config.height),
            });
        }
        if !(1..=MAX_SCALE).contains(&config.scale) {
            return Err(WindowError::Config {
                reason: format!("scale {} is outside 1..={MAX_SCALE}", config.scale),
            });
        }
        let (w, h) =
            (config.width as u64 * config.scale as u64, config.height as u64 * config.scale as u64);
        if w > 32_767 || h > 32_767 {
            return Err(WindowError::Config {
                reason: format!("a {w}x{h} window is larger than X11 allows (32767x32767)"),
            });
        }
        let (conn, screen_num) = x11rb::connect(Some(&display)).map_err(|e| {
            WindowError::Unreachable { display: display.clone(), reason: e.to_string() }
        })?;
        let proto = |e: &dyn std::fmt::Display| WindowError::Protocol {
            display: display.clone(),
            reason: e.to_string(),
        };
        let setup = conn.setup();
        let screen = setup.roots.get(screen_num).ok_or_else(|| proto(&"no such screen"))?;
        let layout = pixel_layout(setup, screen).map_err(|e| proto(&e))?;
        let (root, visual, black) = (screen.root, screen.root_visual, screen.black_pixel);

        let window = conn.generate_id().map_err(|e| proto(&e))?;
        let aux = CreateWindowAux::new()
            .background_pixel(black)
            .event_mask(EventMask::EXPOSURE | EventMask::STRUCTURE_NOTIFY);
        conn.create_window(
            layout.depth,
            window,
            root,
            0,
            0,
            w as u16,
            h as u16,
            0,
            WindowClass::INPUT_OUTPUT,
            visual,
            &aux,
        )
        .map_err(|e| proto(&e))?;
        let gc = conn.generate_id().map_err(|e| proto(&e))?;
        conn.create_gc(gc, window, &CreateGCAux::new()).map_err(|e| proto(&e))?;

        let atom = |name: &[u8]| -> Result<u32, WindowError> {
            let cookie = conn.intern_atom(false, name).map_err(|e| proto(&e))?;
            Ok(cookie.reply().map_err(|e| proto(&e))?.atom)
        };
        let wm_protocols = atom(b"WM_PROTOCOLS")?;
        let wm_delete_window = atom(b"WM_DELETE_WINDOW")?;
        let net_wm_name = atom(b"_NET_WM_NAME")?;
        let utf8_string = atom(b"UTF8_STRING")?;

        let set = |r: Result<_, x11rb::errors::ConnectionError>| r.map(drop).map_err(|e| proto(&e));
        // Window managers read _NET_WM_NAME (UTF-8); WM_NAME is Latin-1, so characters
        // outside it (such as an em dash) become '-' there.
        let latin1: Vec<u8> =
            config.title.chars().map(|c| if (c as u32) < 256 { c as u8 } else { b'-' }).collect();
        let title = config.title.as_bytes();
        set(conn.change_property8(PropMode::REPLACE, window, net_wm_name, utf8_string, title))?;
        set(conn.change_property8(
            PropMode::REPLACE,
            window,
            AtomEnum::WM_NAME,
            AtomEnum::STRING,
            &latin1,
        ))?;
        set(conn.change_property8(
            PropMode::REPLACE,
            window,
            AtomEnum::WM_CLASS,
            AtomEnum::STRING,
            b"atari-dqn\0atari-dqn\0",
        ))?;
        set(conn.change_property32(
            PropMode::REPLACE,
            window,
            wm_protocols,
            AtomEnum::ATOM,
            &[wm_delete_window],
        ))?;
        // WM_NORMAL_HINTS with equal minimum and maximum size: the picture has one size.
        let mut hints = [0u32; 18];
        hints[0] = 16 | 32; // PMinSize | PMaxSize
        hints[5] = w as u32;
        hints[6] = h as u32;
        hints[7] = w as u32;
        hints[8] = h as u32;
        set(conn.change_property32(
            PropMode::REPLACE,
            window,
            AtomEnum::WM_NORMAL_HINTS,
            AtomEnum::WM_SIZE_HINTS,
            &hints,
        ))?;
        set(conn.map_window(window))?;
        conn.flush().map_err(|e| proto(&e))?;

        let stride = layout.stride(w as usize);
        let period = (config.fps > 0).then(|| Duration::from_secs_f64(1.0 / config.fps as f64));
        Ok(Window {
            conn,
            window,
            gc,
            wm_protocols,
            wm_delete_window,
            display,
            config,
            image: vec![0; stride * h as usize],
            layout,
            period,
            next_due: None,
            state: WindowState::Open,
        })
    }

    pub fn state(&self) -> WindowState {
        self.state
    }

    /// Shows a frame of `width * height * 3` interleaved RGB bytes, waiting first as long
    /// as needed to keep the configured rate. Returns `Closed`, without drawing, once the
    /// user has closed the window.
    pub fn show_rgb(&mut self, rgb: &[u8]) -> Result<WindowState, WindowError> {
        let c = &self.config;
        check_len("RGB", c.width, c.height, 3, rgb.len())?;
        if self.poll()? == WindowState::Closed {
            return Ok(WindowState::Closed);
        }
        self.convert(rgb);
        self.pace();
        self.paint()?;
        Ok(WindowState::Open)
    }

    /// Shows a frame of `width * height` palette indices with their palette.
    pub fn show_indexed(
        &mut self,
        indices: &[u8],
        palette: &Palette,
    ) -> Result<WindowState, WindowError> {
        let c = &self.config;
        check_len("palette-index", c.width, c.height, 1, indices.len())?;
        let mut rgb = Vec::new();
        frame::indexed_to_rgb(indices, palette, &mut rgb);
        self.show_rgb(&rgb)
    }

    /// Handles pending window events (close, repaint) without showing a new frame; call
    /// it while paused so the window stays responsive.
    pub fn poll(&mut self) -> Result<WindowState, WindowError> {
        if self.state == WindowState::Closed {
            return Ok(WindowState::Closed);
        }
        let mut repaint = false;
        while let Some(event) = self.conn.poll_for_event().map_err(|e| self.protocol(&e))? {
            match event {
                Event::ClientMessage(m)
                    if m.window == self.window
                        && m.type_ == self.wm_protocols
                        && m.format == 32
                        && m.data.as_data32()[0] == self.wm_delete_window =>
                {
                    self.close();
                    return Ok(WindowState::Closed);
                }
                Event::DestroyNotify(d) if d.window == self.window => {
                    self.state = WindowState::Closed;
                    return Ok(WindowState::Closed);
                }
                Event::Expose(e) if e.window == self.window && e.count == 0 => repaint = true,
                Event::Error(e) => return Err(self.protocol(&format!("{e:?}"))),
                _ => {}
            }
        }
        if repaint {
            self.paint()?;
        }
        Ok(WindowState::Open)
    }

    fn protocol(&self, e: &dyn std::fmt::Display) -> WindowError {
        WindowError::Protocol { display: self.display.clone(), reason: e.to_string() }
    }

    fn convert(&mut self, rgb: &[u8]) {
        let (w, s) = (self.config.width as usize, self.config.scale as usize);
        let bpp = self.layout.bytes_per_pixel;
        let stride = self.layout.stride(w * s);
        let mut row = vec![0u8; stride];
        for (y, src) in rgb.chunks_exact(w * 3).enumerate() {
            for (x, p) in src.chunks_exact(3).enumerate() {
                let v = self.layout.pixel([p[0], p[1], p[2]]);
                let bytes = v.to_le_bytes();
                let mut px = [0u8; 4];
                if self.layout.msb_first {
                    for (k, b) in px[..bpp].iter_mut().enumerate() {
                        *b = bytes[bpp - 1 - k];
                    }
                } else {
                    px[..bpp].copy_from_slice(&bytes[..bpp]);
                }
                for k in 0..s {
                    row[(x * s + k) * bpp..][..bpp].copy_from_slice(&px[..bpp]);
                }
            }
            for k in 0..s {
                self.image[(y * s + k) * stride..][..stride].copy_from_slice(&row);
            }
        }
    }

    fn pace(&mut self) {
        let Some(period) = self.period else { return };
        let now = Instant::now();
        let due = self.next_due.unwrap_or(now);
        if due > now {
            thread::sleep(due - now);
        }
        // More than a frame late (the caller was slow): restart the cadence from now
        // rather than rushing frames out to catch up.
        let base = if due + period < now { now } else { due };
        self.next_due = Some(base + period);
    }

    /// Sends the kept frame in horizontal strips that each fit in one request.
    fn paint(&mut self) -> Result<(), WindowError> {
        let (w, h) =
            (self.config.width * self.config.scale, self.config.height * self.config.scale);
        let stride = self.layout.stride(w as usize);
        let max = self.conn.maximum_request_bytes().saturating_sub(64);
        let rows = (max / stride).clamp(1, h as usize);
        let mut y = 0usize;
        while y < h as usize {
            let n = rows.min(h as usize - y);
            let data = &self.image[y * stride..(y + n) * stride];
            self.conn
                .put_image(
                    ImageFormat::Z_PIXMAP,
                    self.window,
                    self.gc,
                    w as u16,
                    n as u16,
                    0,
                    y as i16,
                    0,
                    self.layout.depth,
                    data,
                )
                .map_err(|e| self.protocol(&e))?;
            y += n;
        }
        self.conn.flush().map_err(|e| self.protocol(&e))
    }

    fn close(&mut self) {
        if self.state == WindowState::Open {
            self.state = WindowState::Closed;
            let _ = self.conn.free_gc(self.gc);
            let _ = self.conn.destroy_window(self.window);
            let _ = self.conn.flush();
        }
    }
}

impl Drop for Window {
    fn drop(&mut self) {
        self.close();
    }
}

fn check_len(
    kind: &'static str,
    width: u32,
    height: u32,
    channels: usize,
    got: usize,
) -> Result<(), WindowError> {
    let expected = width as usize * height as usize * channels;
    if got != expected {
        return Err(WindowError::FrameSize { kind, width, height, got, expected });
    }
    Ok(())
}

/// The display to use: the one named, else `$DISPLAY`; neither means there is none.
pub(crate) fn display_name(
    explicit: Option<&str>,
    env: Option<OsString>,
) -> Result<String, WindowError> {
    let name = match explicit {
        Some(d) => d.to_string(),
        None => env.map(|v| v.to_string_lossy().into_owned()).unwrap_or_default(),
    };
    if name.trim().is_empty() {
        return Err(WindowError::NoDisplay);
    }
    Ok(name)
}

fn pixel_layout(
    setup: &x11rb::protocol::xproto::Setup,
    screen: &x11rb::protocol::xproto::Screen,
) -> Result<PixelLayout, String> {
    let depth = screen.root_depth;
    let visual = screen
        .allowed_depths
        .iter()
        .filter(|d| d.depth == depth)
        .flat_map(|d| &d.visuals)
        .find(|v| v.visual_id == screen.root_visual)
        .ok_or("the screen's root visual is not listed")?;
    if visual.class != VisualClass::TRUE_COLOR && visual.class != VisualClass::DIRECT_COLOR {
        return Err(format!("the screen's visual is {:?}, not TrueColor", visual.class));
    }
    let format = setup
        .pixmap_formats
        .iter()
        .find(|f| f.depth == depth)
        .ok_or_else(|| format!("no pixmap format for depth {depth}"))?;
    let bytes_per_pixel = match format.bits_per_pixel {
        16 => 2,
        24 => 3,
        32 => 4,
        b => return Err(format!("{b} bits per pixel is not supported")),
    };
    let mut channels = [(0, 0); 3];
    for (slot, mask) in
        channels.iter_mut().zip([visual.red_mask, visual.green_mask, visual.blue_mask])
    {
        if mask == 0 {
            return Err("the visual has an empty colour mask".into());
        }
        let shift = mask.trailing_zeros();
        let bits = (mask >> shift).trailing_ones().min(8);
        // Keep the top `bits` of each 8-bit channel, aligned to the top of the mask.
        *slot = (shift + (mask >> shift).trailing_ones() - bits, bits);
    }
    Ok(PixelLayout {
        depth,
        bytes_per_pixel,
        scanline_pad_bytes: (format.scanline_pad as usize / 8).max(1),
        msb_first: setup.image_byte_order == ImageOrder::MSB_FIRST,
        channels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_display_is_reported_with_the_way_out() {
        let err = display_name(None, None).unwrap_err();
        assert_eq!(err.to_string(), "no X display: set DISPLAY or use --video DIR");
        assert!(display_name(None, Some("".into())).is_err());
        assert_eq!(display_name(None, Some(":7".into())).unwrap(), ":7");
        assert_eq!(display_name(Some(":3"), Some(":7".into())).unwrap(), ":3");
    }

    #[test]
    fn an_unreachable_server_names_the_display() {
        let config = WindowConfig { display: Some(":4093".into()), ..WindowConfig::new("t") };
        let msg = Window::open(config).err().expect("no server on :4093").to_string();
        assert!(msg.starts_with("no X display"), "{msg}");
        assert!(msg.contains("DISPLAY=:4093") && msg.contains("--video DIR"), "{msg}");
    }

    #[test]
    fn pixel_values_follow_the_visual_masks() {
        let layout = PixelLayout {
            depth: 24,
            bytes_per_pixel: 4,
            scanline_pad_bytes: 4,
            msb_first: false,
            channels: [(16, 8), (8, 8), (0, 8)],
        };
        assert_eq!(layout.pixel([0x12, 0x34, 0x56]), 0x123456);
        let rgb565 =
            PixelLayout { bytes_per_pixel: 2, channels: [(11, 5), (5, 6), (0, 5)], ..layout };
        assert_eq!(rgb565.pixel([255, 255, 255]), 0xFFFF);
        assert_eq!(rgb565.pixel([0x80, 0, 0]), 0x10 << 11);
        assert_eq!(rgb565.stride(3), 8);
    }
}
