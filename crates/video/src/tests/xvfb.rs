//! The window on a real X server. The test starts its own Xvfb when one is installed,
//! reads the screen back over a second connection, and plays the window manager's part in
//! closing the window.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use x11rb::connection::Connection;
use x11rb::protocol::xproto::{
    AtomEnum, ClientMessageEvent, ConnectionExt as _, EventMask, ImageFormat,
};
use x11rb::rust_connection::RustConnection;

use super::{have, scene};
use crate::{Window, WindowConfig, WindowState};

struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    fn start() -> Xvfb {
        // -displayfd picks a free display number and prints it once the server is ready.
        let mut child = Command::new("Xvfb")
            .args(["-displayfd", "1", "-screen", "0", "800x600x24", "-nolisten", "tcp"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("starting Xvfb");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let n: u32 = line.trim().parse().unwrap_or_else(|_| {
            let _ = child.kill();
            panic!("Xvfb did not report a display number: {line:?}")
        });
        Xvfb { child, display: format!(":{n}") }
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn children(conn: &RustConnection) -> Vec<u32> {
    let root = conn.setup().roots[0].root;
    conn.query_tree(root).unwrap().reply().unwrap().children
}

fn text_property(conn: &RustConnection, window: u32, name: &[u8]) -> Vec<u8> {
    let atom = conn.intern_atom(false, name).unwrap().reply().unwrap().atom;
    conn.get_property(false, window, atom, AtomEnum::ANY, 0, 1024).unwrap().reply().unwrap().value
}

/// The window's pixels as RGB, read with GetImage; assumes the 24-bit TrueColor Xvfb
/// layout (32 bits per pixel, 0x00RRGGBB, least significant byte first).
fn grab(conn: &RustConnection, window: u32, w: u16, h: u16) -> Vec<u8> {
    let reply =
        conn.get_image(ImageFormat::Z_PIXMAP, window, 0, 0, w, h, !0).unwrap().reply().unwrap();
    reply.data.chunks_exact(4).flat_map(|p| [p[2], p[1], p[0]]).collect()
}

#[test]
fn window_shows_frames_paces_and_closes() {
    if !have("Xvfb") {
        return;
    }
    let x = Xvfb::start();
    let (conn, _) = x11rb::connect(Some(&x.display)).unwrap();
    let visual_ok = {
        let s = &conn.setup().roots[0];
        s.root_depth == 24
    };
    assert!(visual_ok, "Xvfb was asked for a 24-bit screen");

    let title = "atari-dqn — Breakout";
    let config = WindowConfig {
        scale: 2,
        fps: 30,
        display: Some(x.display.clone()),
        ..WindowConfig::new(title)
    };
    let mut window = Window::open(config).unwrap();
    let frame = scene::rgb(37);
    let start = Instant::now();
    for _ in 0..10 {
        assert_eq!(window.show_rgb(&frame).unwrap(), WindowState::Open);
    }
    let elapsed = start.elapsed();
    // Ten frames at 30 fps: the first at once, then nine waits of 1/30 s.
    assert!(elapsed >= Duration::from_millis(290), "shown too fast: {elapsed:?}");
    assert!(elapsed < Duration::from_secs(3), "shown too slowly: {elapsed:?}");

    let ours = children(&conn);
    assert_eq!(ours.len(), 1, "exactly our window on the bare server");
    let id = ours[0];
    assert_eq!(text_property(&conn, id, b"_NET_WM_NAME"), title.as_bytes());
    assert_eq!(text_property(&conn, id, b"WM_NAME"), b"atari-dqn - Breakout");

    let want = crate::frame::upscale(&frame, 160, 210, 3, 2);
    let deadline = Instant::now() + Duration::from_secs(5);
    let mut got = grab(&conn, id, 320, 420);
    while got != want && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
        got = grab(&conn, id, 320, 420);
    }
    let wrong = got.chunks_exact(3).zip(want.chunks_exact(3)).filter(|(a, b)| a != b).count();
    assert_eq!(wrong, 0, "{wrong} of {} pixels differ from the frame", 320 * 420);

    // A second, different frame replaces the first.
    let next = scene::rgb(90);
    window.show_rgb(&next).unwrap();
    let want = crate::frame::upscale(&next, 160, 210, 3, 2);
    let deadline = Instant::now() + Duration::from_secs(5);
    while grab(&conn, id, 320, 420) != want {
        assert!(Instant::now() < deadline, "the second frame never appeared");
        std::thread::sleep(Duration::from_millis(50));
    }

    // The window manager's close button sends WM_DELETE_WINDOW.
    let atom = |n: &[u8]| conn.intern_atom(false, n).unwrap().reply().unwrap().atom;
    let (protocols, delete) = (atom(b"WM_PROTOCOLS"), atom(b"WM_DELETE_WINDOW"));
    let event = ClientMessageEvent::new(32, id, protocols, [delete, 0, 0, 0, 0]);
    conn.send_event(false, id, EventMask::NO_EVENT, event).unwrap();
    conn.flush().unwrap();
    let deadline = Instant::now() + Duration::from_secs(5);
    while window.poll().unwrap() == WindowState::Open {
        assert!(Instant::now() < deadline, "the close request was not noticed");
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(window.show_rgb(&frame).unwrap(), WindowState::Closed);
    assert_eq!(window.state(), WindowState::Closed);
    let deadline = Instant::now() + Duration::from_secs(5);
    while !children(&conn).is_empty() {
        assert!(Instant::now() < deadline, "the closed window still exists");
        std::thread::sleep(Duration::from_millis(10));
    }

    // Dropping an open window removes it too; palette frames work as RGB ones do.
    let config =
        WindowConfig { fps: 0, display: Some(x.display.clone()), ..WindowConfig::new("t") };
    let mut second = Window::open(config).unwrap();
    let shown = second.show_indexed(&scene::indices(3), &scene::palette()).unwrap();
    assert_eq!(shown, WindowState::Open);
    assert!(second.show_rgb(&[0; 12]).is_err(), "a wrong-sized frame is refused");
    assert_eq!(children(&conn).len(), 1);
    drop(second);
    let deadline = Instant::now() + Duration::from_secs(5);
    while !children(&conn).is_empty() {
        assert!(Instant::now() < deadline, "the dropped window still exists");
        std::thread::sleep(Duration::from_millis(10));
    }
}
