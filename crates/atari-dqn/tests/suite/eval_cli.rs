//! `atari-dqn eval` as a user runs it, on real Breakout with untrained networks: the score
//! table and its JSON line, run directories and model files, the frame limit, videos, the
//! live window under Xvfb, and clear errors for bad input.

use std::collections::HashSet;
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::{atari_dqn, run};
use qnet::{Head, NetSpec, QNet};
use x11rb::connection::Connection;
use x11rb::protocol::xproto::{
    AtomEnum, ClientMessageEvent, ConnectionExt as _, EventMask, ImageFormat, MapState,
};
use x11rb::rust_connection::RustConnection;

fn eval(model: &Path, extra: &[&str]) -> (bool, String, String) {
    run(atari_dqn(&["eval", model.to_str().unwrap()]).args(extra))
}

/// An untrained Nature CNN for `actions` actions, saved as training saves its models.
fn model(dir: &Path, name: &str, actions: usize) -> std::path::PathBuf {
    let path = dir.join(name);
    QNet::new(&NetSpec::nature(Head::Standard), actions, 5).unwrap().save(&path).unwrap();
    path
}

fn json_of_last_line(stdout: &str) -> serde_json::Value {
    let last = stdout.lines().last().expect("output");
    serde_json::from_str(last).unwrap_or_else(|e| panic!("last line {last:?} is not JSON: {e}"))
}

#[test]
fn eval_prints_the_table_row_and_json_last_reproducibly() {
    let dir = tempfile::tempdir().unwrap();
    let file = model(dir.path(), "fresh.safetensors", 4);
    let args = ["--game", "breakout", "--episodes", "3", "--seed", "4", "--json"];
    let (ok, out, err) = eval(&file, &args);
    assert!(ok, "{out}{err}");
    assert!(err.contains("without its run directory") && err.contains("report-run1"), "{err}");
    for i in 1..=3 {
        assert!(err.contains(&format!("episode {i}/3: score ")), "{err}");
    }
    let json = json_of_last_line(&out);
    let mut keys: Vec<&str> = json.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort();
    assert_eq!(keys, ["episodes", "max", "mean", "min", "std"]);
    assert_eq!(json["episodes"], 3);
    let (mean, std, min, max) = (
        json["mean"].as_f64().unwrap(),
        json["std"].as_f64().unwrap(),
        json["min"].as_f64().unwrap(),
        json["max"].as_f64().unwrap(),
    );
    assert!(min <= mean && mean <= max && std >= 0.0 && std <= (max - min) / 2.0 + 1e-9);
    assert!(out.lines().last().unwrap().starts_with(r#"{"mean": "#), "{out}");
    let lines: Vec<&str> = out.lines().collect();
    let header = lines.iter().position(|l| l.starts_with("| Game ")).expect("the table");
    assert!(lines[header].ends_with("| Mean |  Std | Min | Max | Episodes |"), "{out}");
    let row = lines[header + 2];
    assert!(row.starts_with("| Breakout |") && row.ends_with("|        3 |"), "{row}");
    assert!(row.contains(&format!("{mean:.2}")) && row.contains(&format!("{std:.2}")), "{row}");
    assert!(out.contains("population standard deviation (ddof = 0"), "{out}");

    let (ok2, out2, _) = eval(&file, &args);
    assert!(ok2);
    assert_eq!(out2, out, "the same seed gives the same table");
    let (_, out3, _) =
        eval(&file, &["--game", "breakout", "--episodes", "3", "--seed", "5", "--json"]);
    assert_ne!(json_of_last_line(&out3), json, "another seed, other games");

    // The frame limit, and a video per game.
    let videos = dir.path().join("videos");
    let (ok, out, err) = eval(
        &file,
        &[
            "--game",
            "breakout",
            "--episodes",
            "1",
            "--fire-starts",
            "0",
            "--max-episode-frames",
            "400",
        ]
        .into_iter()
        .chain(["--video", videos.to_str().unwrap()])
        .collect::<Vec<_>>(),
    );
    assert!(ok, "{out}{err}");
    assert!(err.contains("(400 frames, cut off at the frame limit)"), "{err}");
    let video = videos.join("breakout-episode-001.mp4");
    assert!(err.contains(&format!("{} (401 frames, ", video.display())), "{err}");
    assert!(out.contains("fire starts 0") && out.contains("frame limit 400"), "{out}");
    if Command::new("ffprobe").arg("-version").output().is_err() {
        eprintln!("NOTE: ffprobe is not on PATH, so the video was not decoded (install ffmpeg)");
    } else {
        let (ok, probe, err) = run(Command::new("ffprobe")
            .args(["-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries"])
            .args(["stream=width,height,nb_read_frames", "-of", "csv=p=0"])
            .arg(&video));
        assert!(ok && err.is_empty(), "{err}");
        assert_eq!(probe.trim(), "160,210,401");
    }
}

#[test]
fn a_run_directory_gives_its_game_settings_and_best_model() {
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path();
    let mut config = dqn::Config::preset("report-run1").unwrap();
    config.apply_overrides(&["fire_starts=0"]).unwrap();
    std::fs::write(run_dir.join("config.toml"), config.to_toml()).unwrap();
    let args = ["--episodes", "1", "--json"];
    let (ok, _, err) = eval(run_dir, &args);
    assert!(!ok && err.contains("the run has no model yet"), "{err}");

    model(run_dir, "model.safetensors", 4);
    let (ok, out, err) = eval(run_dir, &args);
    assert!(ok, "{out}{err}");
    assert!(err.contains("no best.safetensors yet"), "{err}");
    assert!(
        out.contains("model.safetensors on breakout") && out.contains("fire starts 0"),
        "{out}"
    );
    assert_eq!(json_of_last_line(&out)["episodes"], 1);

    model(run_dir, "best.safetensors", 4);
    let (ok, out, err) = eval(run_dir, &args);
    assert!(ok && !err.contains("note:"), "{out}{err}");
    assert!(out.contains("best.safetensors on breakout"), "{out}");

    let (ok, _, err) = eval(run_dir, &["--game", "pong"]);
    assert!(!ok && err.contains("trained on `breakout`, not `pong`"), "{err}");
    let (ok, _, err) = eval(run_dir, &["--preset", "cleanrl"]);
    assert!(!ok && err.contains("leave out --preset"), "{err}");
    // The environment can be overridden (the report's FIRE starts then need the report one).
    let (ok, out, err) = eval(run_dir, &["--episodes", "1", "--env-preset", "sb3"]);
    assert!(ok && err.contains("playing on sb3") && out.contains("env preset sb3"), "{out}{err}");
}

/// Rainbow's networks (noisy layers, a C51 head, the data-efficient torso) cannot be told
/// from their tensors alone (a C51 support is in no tensor): `eval` reads them through the
/// run's config.toml, as a run directory and as a model file inside one, and a bare file names
/// what would load it.
#[test]
fn rainbow_networks_evaluate_through_their_runs_config() {
    for preset in ["der", "rainbow", "c51"] {
        let dir = tempfile::tempdir().unwrap();
        let run_dir = dir.path().join("run");
        std::fs::create_dir(&run_dir).unwrap();
        let config = dqn::Config::preset(preset).unwrap();
        std::fs::write(run_dir.join("config.toml"), config.to_toml()).unwrap();
        let layout = dqn::ObsLayout { stack: 4, height: 84, width: 84, planes_per_step: 1 };
        let spec = dqn::network_spec(&config, layout).unwrap();
        let model = run_dir.join("model.safetensors");
        QNet::new(&spec, 4, 5).unwrap().save(&model).unwrap();
        let args = ["--episodes", "1", "--epsilon", "0.5", "--max-episode-frames", "2000"];
        let args = [&args[..], &["--json"]].concat();
        for target in [&run_dir, &model] {
            let (ok, out, err) = eval(target, &args);
            assert!(ok, "{preset}, {}: {out}{err}", target.display());
            assert_eq!(json_of_last_line(&out)["episodes"], 1, "{preset}");
        }
        // The same file away from its run: its tensors do not say what it is (C51 alone has
        // the plain network's tensor names, with 51 outputs per action), and the error says
        // how to load it.
        let bare = dir.path().join("bare.safetensors");
        std::fs::copy(&model, &bare).unwrap();
        let args = [&args[..], &["--game", "breakout"]].concat();
        let (ok, _, err) = eval(&bare, &args);
        let hint = if preset == "c51" {
            "a C51 network with 51 atoms per action, which loads from its run directory"
        } else {
            "loads only from its run directory"
        };
        assert!(!ok && err.contains(hint), "{preset}: {err}");
        // With the preset it was trained with, it loads.
        let (ok, out, err) = eval(&bare, &[&args[..], &["--preset", preset]].concat());
        assert!(ok, "{preset} --preset: {out}{err}");
    }
}

#[test]
fn eval_refuses_bad_input_with_what_to_do() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let breakout = ["--game", "breakout", "--episodes", "1"];
    let expect = |model: &Path, extra: &[&str], wanted: &[&str]| {
        let (ok, out, err) = eval(model, &[&breakout[..], extra].concat());
        assert!(!ok, "expected a failure: {out}{err}");
        for w in wanted {
            assert!(err.contains(w), "expected {w:?} in:\n{err}");
        }
        assert!(err.lines().last().is_some_and(|l| l.starts_with("error: ")), "{err}");
    };

    expect(&d.join("missing.safetensors"), &[], &["cannot read it", "run directory"]);
    expect(d, &[], &["not a run directory"]);
    let corrupt = d.join("corrupt.safetensors");
    std::fs::write(&corrupt, b"\x10\x00\x00\x00\x00\x00\x00\x00{\"a\": 1").unwrap();
    expect(&corrupt, &[], &["corrupt.safetensors", "not a valid safetensors file"]);
    let pong = model(d, "pong.safetensors", 6);
    expect(&pong, &[], &["has 6 outputs", "breakout has 4 actions", "another game"]);

    let fresh = model(d, "fresh.safetensors", 4);
    let (ok, _, err) = eval(&fresh, &["--episodes", "1"]);
    assert!(!ok && err.contains("choose a game with --game ID"), "{err}");
    let not_a_dir = d.join("a-file");
    std::fs::write(&not_a_dir, b"x").unwrap();
    let videos = not_a_dir.join("videos");
    expect(&fresh, &["--video", videos.to_str().unwrap()], &["cannot create the video directory"]);
    expect(&fresh, &["--epsilon", "2"], &["epsilon must be in [0, 1]"]);
    let (ok, _, err) = eval(&fresh, &["--game", "breakout", "--episodes", "0"]);
    assert!(!ok && err.contains("at least 1 episode"), "{err}");
    expect(&fresh, &["--env-preset", "sb3", "--fire-starts", "5"], &["need the report preset"]);
    expect(&fresh, &["--env-preset", "nope"], &["unknown preset 'nope'"]);
    expect(&fresh, &["--preset", "nope"], &["unknown preset `nope`"]);
    let (ok, _, err) =
        run(atari_dqn(&["eval", fresh.to_str().unwrap(), "--game", "breakout", "--window"])
            .env_remove("DISPLAY"));
    assert!(!ok && err.contains("no X display: set DISPLAY or use --video DIR"), "{err}");
    let (ok, _, err) = eval(&fresh, &["--game", "breakout", "--gif"]);
    assert!(!ok && err.contains("--video"), "{err}");
}

struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    /// A fresh X server on a free display, or `None` (with a note) when Xvfb is missing.
    fn start() -> Option<Xvfb> {
        let spawned = Command::new("Xvfb")
            .args(["-displayfd", "1", "-screen", "0", "800x700x24", "-nolisten", "tcp"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn();
        let Ok(mut child) = spawned else {
            eprintln!("NOTE: `Xvfb` is not on PATH, so the window check did not run (install it)");
            return None;
        };
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let n: u32 = line.trim().parse().unwrap_or_else(|_| {
            let _ = child.kill();
            panic!("Xvfb did not report a display number: {line:?}")
        });
        Some(Xvfb { child, display: format!(":{n}") })
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Our window, once it is on the screen. It exists before its title is set and it is mapped
/// after, so waiting for it to be viewable (the X server handles a client's requests in order)
/// is what makes the title readable.
fn wait_for_window(conn: &RustConnection) -> u32 {
    let root = conn.setup().roots[0].root;
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let children = conn.query_tree(root).unwrap().reply().unwrap().children;
        if let [w] = children[..] {
            let viewable = conn
                .get_window_attributes(w)
                .ok()
                .and_then(|c| c.reply().ok())
                .is_some_and(|a| a.map_state == MapState::VIEWABLE);
            if viewable {
                return w;
            }
        }
        assert!(Instant::now() < deadline, "no window appeared");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn grab(conn: &RustConnection, window: u32, w: u16, h: u16) -> Option<Vec<[u8; 3]>> {
    let reply = conn.get_image(ImageFormat::Z_PIXMAP, window, 0, 0, w, h, !0).ok()?.reply().ok()?;
    Some(reply.data.chunks_exact(4).map(|p| [p[2], p[1], p[0]]).collect())
}

#[test]
fn the_window_shows_the_game_at_60_fps_under_xvfb() {
    let Some(x) = Xvfb::start() else { return };
    let dir = tempfile::tempdir().unwrap();
    let file = model(dir.path(), "fresh.safetensors", 4);
    let start = Instant::now();
    let child = atari_dqn(&["eval", file.to_str().unwrap(), "--game", "breakout", "--window"])
        .args(["--episodes", "1", "--fire-starts", "0", "--max-episode-frames", "300", "--json"])
        .env("DISPLAY", &x.display)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (conn, _) = x11rb::connect(Some(&x.display)).unwrap();
    let window = wait_for_window(&conn);
    let atom = |n: &[u8]| conn.intern_atom(false, n).unwrap().reply().unwrap().atom;
    let title = conn
        .get_property(false, window, atom(b"_NET_WM_NAME"), AtomEnum::ANY, 0, 1024)
        .unwrap()
        .reply()
        .unwrap()
        .value;
    assert_eq!(String::from_utf8(title).unwrap(), "atari-dqn eval — breakout");

    // A Breakout screen, three times enlarged: 3x3 blocks of the NTSC palette's colours, with
    // the wall's six colours and more.
    let palette = ale::Palette::ntsc();
    let colours: HashSet<[u8; 3]> = (0..=255u8).map(|v| palette.rgb(v)).collect();
    let (w, h) = (480usize, 630usize);
    let deadline = Instant::now() + Duration::from_secs(10);
    let shown = loop {
        if let Some(pixels) = grab(&conn, window, w as u16, h as u16) {
            let distinct: HashSet<[u8; 3]> = pixels.iter().copied().collect();
            if distinct.len() >= 7 {
                break pixels;
            }
        }
        assert!(Instant::now() < deadline, "the game never appeared in the window");
        std::thread::sleep(Duration::from_millis(30));
    };
    assert!(shown.iter().all(|p| colours.contains(p)), "colours outside the NTSC palette");
    for y in 0..h {
        for x in 0..w {
            assert_eq!(shown[y * w + x], shown[(y / 3 * 3) * w + x / 3 * 3], "pixel {x},{y}");
        }
    }

    let out = child.wait_with_output().unwrap();
    let elapsed = start.elapsed();
    let (stdout, stderr) =
        (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{stdout}{stderr}");
    assert_eq!(json_of_last_line(&stdout)["episodes"], 1);
    // 301 frames (the reset's and 300 played) shown at 60 per second.
    assert!(elapsed >= Duration::from_millis(4_900), "shown too fast: {elapsed:?}");

    // Closing the window (the window manager's close button) stops the evaluation.
    let child = atari_dqn(&["eval", file.to_str().unwrap(), "--game", "breakout", "--window"])
        .args(["--episodes", "3", "--fire-starts", "0"])
        .env("DISPLAY", &x.display)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let window = wait_for_window(&conn);
    std::thread::sleep(Duration::from_millis(300));
    let (protocols, delete) = (atom(b"WM_PROTOCOLS"), atom(b"WM_DELETE_WINDOW"));
    let event = ClientMessageEvent::new(32, window, protocols, [delete, 0, 0, 0, 0]);
    conn.send_event(false, window, EventMask::NO_EVENT, event).unwrap();
    conn.flush().unwrap();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!out.status.success() && stderr.contains("the window was closed"), "{stderr}");
}

#[test]
fn eval_refuses_absurd_counts_negative_numbers_and_broken_weights_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let fresh = model(dir.path(), "fresh.safetensors", 4);
    let expect = |extra: &[&str], wanted: &str| {
        let start = Instant::now();
        let (ok, out, err) = eval(&fresh, &[&["--game", "breakout"][..], extra].concat());
        assert!(!ok, "expected a failure: {out}{err}");
        assert!(err.contains(wanted), "expected {wanted:?} in:\n{err}");
        // One line of error, and no game was played to find out.
        assert_eq!(err.lines().filter(|l| l.starts_with("error: ")).count(), 1, "{err}");
        assert!(!err.contains("episode 1/"), "{err}");
        assert!(start.elapsed() < Duration::from_secs(20), "{extra:?} took {:?}", start.elapsed());
    };
    expect(&["--episodes", "18446744073709551615"], "at most 1000000");
    expect(&["--episodes", "1000000000000"], "at most 1000000");
    expect(&["--epsilon", "-0.5"], "epsilon must be in [0, 1], got -0.5");
    expect(&["--epsilon", "NaN"], "epsilon must be in [0, 1]");
    expect(&["--fire-starts", "4294967295"], "use at most 6749");
    expect(&["--fire-starts", "25", "--max-episode-frames", "400"], "use at most 24");
    expect(&["--seed", "-1"], "invalid value '-1' for '--seed");
    expect(&["--episodes", "-3"], "invalid value '-3' for '--episodes");

    let mut net = QNet::new(&NetSpec::nature(Head::Standard), 4, 5).unwrap();
    let mut params = net.params().to_vec();
    let last = params.len() - 1;
    params[last] = f32::INFINITY;
    net.set_params(&params).unwrap();
    let broken = dir.path().join("diverged.safetensors");
    net.save(&broken).unwrap();
    let (ok, _, err) = eval(&broken, &["--game", "breakout"]);
    assert!(!ok, "{err}");
    assert!(err.contains("diverged.safetensors") && err.contains("`network.9.bias`"), "{err}");
    assert!(err.contains("not finite"), "{err}");
}

/// Starts `eval --video` with endless games in play, sends `signal` once a game is being
/// recorded, and returns the exit status, stderr and the video folder's files.
fn interrupted_eval(signal: &str) -> (Option<i32>, String, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let file = model(dir.path(), "fresh.safetensors", 4);
    let videos = dir.path().join("videos");
    std::fs::create_dir(&videos).unwrap();
    // What a killed evaluation left (no process has so large a pid) is cleaned up at start.
    let stale = videos.join(".breakout-episode-001.mp4.mdat.4194999999.0.tmp");
    std::fs::write(&stale, b"stale").unwrap();
    let child = atari_dqn(&["eval", file.to_str().unwrap(), "--game", "breakout"])
        .args(["--episodes", "1000", "--video", videos.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let listing = || -> Vec<String> {
        std::fs::read_dir(&videos)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect()
    };
    let deadline = Instant::now() + Duration::from_secs(30);
    while !listing().iter().any(|n| n.ends_with(".tmp") && !n.contains(".4194999999.")) {
        assert!(Instant::now() < deadline, "no game was recorded: {:?}", listing());
        std::thread::sleep(Duration::from_millis(20));
    }
    let sent = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!stale.exists(), "the stale temporary was removed: {stderr}");
    (out.status.code(), stderr, listing())
}

#[test]
fn a_signal_stops_eval_after_the_step_without_leaving_temporaries() {
    for (signal, status) in [("-INT", 130), ("-TERM", 143)] {
        let (code, stderr, files) = interrupted_eval(signal);
        assert_eq!(code, Some(status), "{signal}: {stderr}");
        assert!(stderr.contains("note: stopped;"), "{stderr}");
        assert!(files.iter().all(|f| !f.ends_with(".tmp")), "{signal}: {files:?}");
        // Every video left is a finished game's.
        let finished = stderr.lines().filter(|l| l.starts_with("episode ")).count();
        assert_eq!(files.len(), finished, "{files:?}\n{stderr}");
    }
}
