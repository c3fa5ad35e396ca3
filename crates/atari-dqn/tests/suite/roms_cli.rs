//! The `roms` commands as a user runs them: real processes, real files, real error messages.

use crate::{atari_dqn, run};
use std::fs;
use std::path::Path;
use std::process::Command;

/// A genuine breakout.bin, from the default ROM store (installed on demand).
fn genuine_breakout() -> Vec<u8> {
    let (ok, out, err) = run(&mut atari_dqn(&["roms", "check", "--game", "breakout"]));
    assert!(ok, "{out}{err}");
    let path = out.split(':').next().unwrap();
    fs::read(path).unwrap()
}

#[test]
fn install_then_list_shows_installed_games() {
    let roms = tempfile::tempdir().unwrap();
    let dir = roms.path().to_str().unwrap();
    let (ok, out, err) = run(&mut atari_dqn(&["roms", "install", "--dir", dir]));
    assert!(ok, "{out}{err}");
    assert!(out.contains("installed 108 ROM(s)"), "{out}");
    let (ok, out, _) = run(&mut atari_dqn(&["roms", "list", "--dir", dir]));
    assert!(ok);
    assert!(out.contains("108 of 108 installed"), "{out}");
    let line = out.lines().find(|l| l.starts_with("breakout ")).unwrap();
    assert!(line.contains("yes") && line.contains("f34f08e5eb96e500e851a80be3277a56"), "{line}");
    for id in ["pong", "space_invaders", "enduro", "qbert", "seaquest", "beam_rider"] {
        assert!(out.lines().any(|l| l.starts_with(&format!("{id} ")) && l.contains("yes")), "{id}");
    }
}

#[test]
fn corrupted_breakout_is_rejected_with_both_md5s() {
    let mut rom = genuine_breakout();
    rom[100] ^= 0xFF;
    let src = tempfile::tempdir().unwrap();
    fs::write(src.path().join("breakout.bin"), &rom).unwrap();
    let dst = tempfile::tempdir().unwrap();
    let (ok, _, err) = run(&mut atari_dqn(&[
        "roms",
        "install",
        "--from",
        src.path().to_str().unwrap(),
        "--dir",
        dst.path().to_str().unwrap(),
    ]));
    assert!(!ok, "a corrupted ROM must fail the install");
    assert!(err.contains("MD5 mismatch for breakout"), "{err}");
    assert!(err.contains("expected f34f08e5eb96e500e851a80be3277a56"), "{err}");
    assert!(err.contains(&format!("got {:x}", md5::compute(&rom))), "{err}");
    assert!(!dst.path().join("breakout.bin").exists());
    // The same copy given with --rom is refused too, even with --allow-unknown-rom.
    let path = src.path().join("breakout.bin");
    let (ok, _, err) = run(&mut atari_dqn(&[
        "roms",
        "check",
        "--rom",
        path.to_str().unwrap(),
        "--allow-unknown-rom",
    ]));
    assert!(!ok);
    assert!(err.contains("MD5 mismatch"), "{err}");
}

#[test]
fn renamed_genuine_rom_installs_under_its_id() {
    let src = tempfile::tempdir().unwrap();
    fs::write(src.path().join("BREAKOUT (1978).bin"), genuine_breakout()).unwrap();
    let dst = tempfile::tempdir().unwrap();
    let dst_s = dst.path().to_str().unwrap();
    let (ok, out, err) = run(&mut atari_dqn(&[
        "roms",
        "install",
        "--from",
        src.path().to_str().unwrap(),
        "--dir",
        dst_s,
    ]));
    assert!(ok, "{out}{err}");
    assert!(dst.path().join("breakout.bin").exists());
}

#[test]
fn missing_python_says_how_to_install_from_a_folder() {
    let dst = tempfile::tempdir().unwrap();
    let (ok, _, err) = run(atari_dqn(&["roms", "install", "--dir", dst.path().to_str().unwrap()])
        .env("ATARI_DQN_PYTHON", "/nonexistent/python3"));
    assert!(!ok);
    assert!(err.contains("cannot run '/nonexistent/python3'"), "{err}");
    assert!(err.contains("roms install --from DIR"), "{err}");
}

#[test]
fn python_without_pip_is_explained() {
    let t = tempfile::tempdir().unwrap();
    let fake = t.path().join("python3");
    fs::write(&fake, "#!/bin/sh\necho '/usr/bin/python3: No module named pip' >&2\nexit 1\n")
        .unwrap();
    make_executable(&fake);
    let (ok, _, err) =
        run(atari_dqn(&["roms", "install", "--dir", t.path().join("r").to_str().unwrap()])
            .env("ATARI_DQN_PYTHON", &fake));
    assert!(!ok);
    assert!(err.contains("-m pip' is not available"), "{err}");
}

fn make_executable(p: &Path) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        fs::set_permissions(p, fs::Permissions::from_mode(0o755)).unwrap();
    }
}

#[test]
fn unwritable_rom_dir_is_reported() {
    let t = tempfile::tempdir().unwrap();
    let file = t.path().join("not-a-dir");
    fs::write(&file, b"x").unwrap();
    let dir = file.join("roms");
    let (ok, _, err) = run(&mut atari_dqn(&[
        "roms",
        "install",
        "--from",
        t.path().to_str().unwrap(),
        "--dir",
        dir.to_str().unwrap(),
    ]));
    assert!(!ok);
    assert!(err.contains("cannot write to the ROM directory"), "{err}");
    // The same through the environment variable that the message recommends.
    let (ok, _, err) =
        run(atari_dqn(&["roms", "check", "--game", "pong"]).env("ATARI_DQN_ROMS", &dir));
    assert!(!ok);
    assert!(err.contains("ATARI_DQN_ROMS"), "{err}");
}

#[test]
fn bad_rom_files_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let cases: [(&str, Vec<u8>, &str); 6] = [
        ("empty.bin", vec![], "the file is empty"),
        ("huge.bin", vec![0; 600 * 1024], "larger than any Atari 2600 cartridge"),
        ("tiny.bin", vec![1, 2, 3], "3 byte(s) is too short to be an Atari 2600 ROM"),
        ("short.bin", vec![0xEA; 1500], "too short to be an Atari 2600 ROM"),
        ("odd.bin", vec![0xEA; 3000], "not the size of any Atari 2600 cartridge"),
        ("breakout.bin", genuine_breakout()[..1024].to_vec(), "truncated or padded"),
    ];
    for (name, bytes, msg) in cases {
        let p = t.path().join(name);
        fs::write(&p, bytes).unwrap();
        let (ok, _, err) = run(&mut atari_dqn(&[
            "roms",
            "check",
            "--rom",
            p.to_str().unwrap(),
            "--allow-unknown-rom",
        ]));
        assert!(!ok, "{name}");
        assert!(err.contains(msg), "{name}: {err}");
    }
    // Without --allow-unknown-rom, a stub is still too short rather than an unknown game.
    let tiny = t.path().join("tiny.bin");
    let (ok, _, err) = run(&mut atari_dqn(&["roms", "check", "--rom", tiny.to_str().unwrap()]));
    assert!(!ok && err.contains("too short") && !err.contains("--allow-unknown-rom"), "{err}");
}

/// A stand-in Python, `dir/name`, for `python3 -m pip download ... -d DIR`: `body` runs with
/// `$dest` set to DIR.
fn fake_pip(dir: &Path, name: &str, body: &str) -> std::path::PathBuf {
    let fake = dir.join(name);
    let script = format!(
        "#!/bin/sh\nwhile [ $# -gt 0 ]; do [ \"$1\" = -d ] && dest=$2; shift; done\n{body}\n"
    );
    fs::write(&fake, script).unwrap();
    make_executable(&fake);
    fake
}

#[test]
fn pip_failures_read_as_prose_and_advise_what_can_be_done() {
    let t = tempfile::tempdir().unwrap();
    let roms = t.path().join("r");
    let install = |fake: &Path| {
        run(atari_dqn(&["roms", "install", "--dir", roms.to_str().unwrap()])
            .env("ATARI_DQN_PYTHON", fake))
    };
    let failing = fake_pip(t.path(), "failing", "echo 'ERROR: no network' >&2; exit 1");
    let (ok, _, err) = install(&failing);
    assert!(!ok);
    assert!(err.contains("(exit status: 1)") && err.contains("ERROR: no network"), "{err}");
    assert!(!err.contains("exit status exit status"), "{err}");

    // A full disk is reported as pip's cause, not as the network.
    let full = fake_pip(
        t.path(),
        "full",
        "echo 'ERROR: Could not install packages due to an OSError: [Errno 28] No space left on \
         device' >&2; exit 1",
    );
    let (ok, _, err) = install(&full);
    assert!(!ok);
    assert!(err.contains("the disk is full (No space left on device)"), "{err}");
    assert!(err.contains("[Errno 28]") && !err.contains("Check your network"), "{err}");

    // A damaged download: the wheel lay in a temporary folder that is gone by now.
    let damaged =
        fake_pip(t.path(), "damaged", "echo garbage > \"$dest/ale_py-0.12.1-py3-none-any.whl\"");
    let (ok, _, err) = install(&damaged);
    assert!(!ok);
    assert!(err.contains("wheel that pip downloaded is not usable"), "{err}");
    assert!(err.contains("pip cache remove ale_py") && !err.contains("Delete it"), "{err}");
    let left: Vec<_> = fs::read_dir(&roms).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.is_empty(), "the download folder is removed: {left:?}");
}

#[test]
fn unknown_rom_needs_explicit_permission() {
    let t = tempfile::tempdir().unwrap();
    let p = t.path().join("homebrew.bin");
    fs::write(&p, [0xEAu8; 4096]).unwrap();
    let p = p.to_str().unwrap();
    let (ok, _, err) = run(&mut atari_dqn(&["roms", "check", "--rom", p]));
    assert!(!ok);
    assert!(err.contains("--allow-unknown-rom"), "{err}");
    let (ok, out, err) = run(&mut atari_dqn(&["roms", "check", "--rom", p, "--allow-unknown-rom"]));
    assert!(ok, "{err}");
    assert!(out.contains("not a ROM ALE supports"), "{out}");
}

#[test]
fn unknown_game_id_is_an_error_not_a_panic() {
    let (ok, _, err) = run(&mut atari_dqn(&["roms", "check", "--game", "space-invaders"]));
    assert!(!ok);
    assert!(err.contains("did you mean space_invaders"), "{err}");
    let (ok, _, err) = run(&mut atari_dqn(&["roms", "check"]));
    assert!(!ok);
    assert!(err.contains("--game ID"), "{err}");
}

#[test]
fn list_into_a_closed_pipe_exits_quietly() {
    use std::process::Stdio;
    let mut child =
        atari_dqn(&["roms", "list"]).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    drop(child.stdout.take()); // the reader goes away before the first line
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
}

/// `roms list` says which games are trainable: those whose rules (reward, lives, game over)
/// ALE's game layer has here, as `ale::games` reports them, with a count.
#[test]
fn list_marks_the_trainable_games_and_counts_them() {
    let (ok, out, err) = run(&mut atari_dqn(&["roms", "list"]));
    assert!(ok, "{err}");
    let header = out.lines().nth(1).unwrap();
    assert_eq!(
        header.split_whitespace().collect::<Vec<_>>(),
        ["id", "installed", "trainable", "md5", "bytes"]
    );
    let mut trainable = 0;
    for info in atari_roms::SUPPORTED {
        let line = out.lines().find(|l| l.starts_with(&format!("{} ", info.id))).unwrap();
        let columns: Vec<&str> = line.split_whitespace().collect();
        let rules = ale::games::for_md5(info.md5).is_some();
        trainable += rules as usize;
        assert_eq!(columns[2], if rules { "yes" } else { "no" }, "{line}");
        assert_eq!(columns[3], info.md5, "{line}");
    }
    assert!(trainable > 0);
    let count = format!("{trainable} of 108 trainable");
    assert!(out.lines().any(|l| l.starts_with(&count)), "{out}");
    let line = out.lines().find(|l| l.starts_with("breakout ")).unwrap();
    assert_eq!(line.split_whitespace().nth(2), Some("yes"), "{line}");
}

#[test]
fn a_rom_that_is_a_device_or_a_fifo_is_refused_at_once() {
    let t = tempfile::tempdir().unwrap();
    let fifo = t.path().join("rom.bin");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    for rom in [Path::new("/dev/zero"), fifo.as_path()] {
        // Refused before reading: neither fills the memory nor waits for a writer.
        let (ok, _, err) = run(&mut atari_dqn(&["roms", "check", "--rom", rom.to_str().unwrap()]));
        assert!(!ok, "{}", rom.display());
        assert!(err.contains("is not a regular file"), "{}: {err}", rom.display());
    }
}

#[test]
fn roms_check_looks_in_the_dir_it_is_given() {
    let t = tempfile::tempdir().unwrap();
    let store = t.path().join("roms");
    fs::create_dir(&store).unwrap();
    fs::write(store.join("breakout.bin"), genuine_breakout()).unwrap();
    let (ok, out, err) = run(&mut atari_dqn(&[
        "roms",
        "check",
        "--game",
        "breakout",
        "--dir",
        store.to_str().unwrap(),
    ]));
    assert!(ok, "{err}");
    assert!(out.starts_with(&store.join("breakout.bin").display().to_string()), "{out}");
}

#[test]
fn inputs_larger_than_they_can_be_are_refused_with_their_limit() {
    // A device that never ends, as --actions and --config: refused at the limit, never read
    // to the end of memory.
    let (ok, _, err) = run(&mut atari_dqn(&[
        "emulate",
        "--game",
        "breakout",
        "--actions",
        "/dev/zero",
        "--out",
        "/dev/null",
    ]));
    assert!(!ok && err.contains("cannot read the actions file /dev/zero"), "{err}");
    assert!(err.contains("larger than the 67108864 bytes"), "{err}");
    let (ok, _, err) =
        run(&mut atari_dqn(&["train", "--game", "breakout", "--config", "/dev/zero"]));
    assert!(!ok && err.contains("cannot read the config /dev/zero"), "{err}");
    assert!(err.contains("larger than the 1048576 bytes"), "{err}");
    let (ok, _, err) = run(&mut atari_dqn(&["sweep", "/dev/zero", "--status"]));
    assert!(!ok && err.contains("larger than the 1048576 bytes"), "{err}");
}
