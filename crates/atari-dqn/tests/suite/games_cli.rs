//! Game ids of every form, game modes and difficulties, and ROMs without game rules, as the
//! commands that take a game see them.

use std::path::Path;

use crate::{atari_dqn, run_status as run, ATARI_BUDGET};
use qnet::{Head, NetSpec, QNet};

/// The error is one line, the last, after whatever notes came before.
fn one_line_error(err: &str) -> &str {
    let last = err.lines().last().unwrap_or("");
    assert!(last.starts_with("error: "), "{err}");
    last
}

/// `key = value  # source` of a `--print-config` output: (value, source).
fn line_of<'a>(text: &'a str, key: &str) -> Option<(&'a str, &'a str)> {
    let line = text.lines().find(|l| l.starts_with(&format!("{key} = ")))?;
    let rest = &line[key.len() + 3..];
    Some(match rest.split_once("  # ") {
        Some((v, s)) => (v.trim(), s.trim()),
        None => (rest.trim(), ""),
    })
}

#[test]
fn gymnasium_ids_set_the_base_env_and_print_config_names_them() {
    let cwd = tempfile::tempdir().unwrap();
    let print = |args: &[&str]| {
        let (code, out, err) =
            run(atari_dqn(&["train", "--print-config"]).args(args).current_dir(cwd.path()));
        assert_eq!(code, Some(0), "{err}");
        out
    };
    let out = print(&["--game", "ALE/MsPacman-v5"]);
    let id = "--game ALE/MsPacman-v5";
    assert_eq!(line_of(&out, "game"), Some(("\"ms_pacman\"", id)), "{out}");
    assert_eq!(line_of(&out, "frameskip"), Some(("4", id)), "{out}");
    assert_eq!(line_of(&out, "repeat_action_probability"), Some(("0.25", id)), "{out}");
    assert_eq!(line_of(&out, "max_num_frames_per_episode"), Some(("108000", id)), "{out}");
    // An ALE id (in any case) keeps the preset's base env: no key is added.
    let out = print(&["--game", "MS_PACMAN"]);
    assert_eq!(line_of(&out, "game"), Some(("\"ms_pacman\"", "--game")), "{out}");
    for key in ["frameskip", "repeat_action_probability", "max_num_frames_per_episode"] {
        assert_eq!(line_of(&out, key), None, "{out}");
    }
    // The -v4 ids draw their frameskip; --set still has the last word.
    let out = print(&["--game", "MsPacman-v4", "--set", "repeat_action_probability=0.1"]);
    assert_eq!(line_of(&out, "frameskip"), Some(("\"2..5\"", "--game MsPacman-v4")), "{out}");
    assert_eq!(line_of(&out, "repeat_action_probability"), Some(("0.1", "--set")), "{out}");
    let out = print(&["--game", "SpaceInvadersDeterministic-v4"]);
    assert_eq!(line_of(&out, "frameskip").map(|l| l.0), Some("3"), "{out}");
    // What it prints reads back.
    let file = cwd.path().join("printed.toml");
    std::fs::write(&file, print(&["--game", "Pong-v0"])).unwrap();
    let again = print(&["--config", file.to_str().unwrap()]);
    assert_eq!(line_of(&again, "frameskip").map(|l| l.0), Some("\"2..5\""), "{again}");

    // A wrong id suggests the nearest real ones, in one line, and nothing is written.
    for (typed, hint) in [
        ("breakot", "did you mean breakout?"),
        ("pogn", "did you mean pong?"),
        ("seaquset", "did you mean seaquest?"),
        ("mspacman", "did you mean ms_pacman, pacman?"),
        ("ALE/Breakout-v4", "did you mean ALE/Breakout-v5, Breakout-v4"),
    ] {
        let (code, _, err) =
            run(atari_dqn(&["train", "--game", typed]).args(ATARI_BUDGET).current_dir(cwd.path()));
        assert_eq!(code, Some(1), "{err}");
        let line = one_line_error(&err);
        assert!(line.contains(&format!("unknown game '{typed}'")) && line.contains(hint), "{err}");
        assert!(line.contains("atari-dqn roms list"), "{err}");
    }
    // `roms check` and `emulate` read every form too.
    let (code, out, err) = run(&mut atari_dqn(&["roms", "check", "--game", "ALE/Pong-v5"]));
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains(": pong, "), "{out}");
    assert!(!cwd.path().join("runs").exists(), "nothing was written");
}

#[test]
fn a_run_in_another_mode_records_it_and_plays_it() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    let d = dir.to_str().unwrap();
    let (code, _, err) = run(atari_dqn(&[
        "train",
        "--game",
        "Breakout-v4",
        "--set",
        "mode=4",
        "--set",
        "difficulty=1",
        "--run-dir",
        d,
    ])
    .args(ATARI_BUDGET));
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains(
            "Breakout-v4: breakout, frameskip drawn from 2 to 4 at each step, no sticky actions, \
             minimal action set, 108,000 frames per episode, as ale-py 0.12.1 registers it"
        ),
        "{err}"
    );
    let config = std::fs::read_to_string(dir.join("config.toml")).unwrap();
    for line in ["mode = 4\n", "difficulty = 1\n", "frameskip = \"2..5\"\n"] {
        assert!(config.contains(line), "{line} in\n{config}");
    }
    // The environments ran in that mode: their saved state records the settings they ran on.
    let checkpoints: Vec<_> = std::fs::read_dir(dir.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().path().join("env.bin"))
        .filter(|p| p.is_file())
        .collect();
    assert!(!checkpoints.is_empty());
    for env in checkpoints {
        let bytes = std::fs::read(&env).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        assert!(text.contains("mode: Some(4), difficulty: Some(1)"), "{}", env.display());
        assert!(text.contains("frameskip: 2..5, repeat_action_probability: 0.0"));
    }
    // The mode is fixed for the run, and so are the id's settings.
    let (code, _, err) = run(&mut atari_dqn(&["train", "--resume", d, "--set", "mode=8"]));
    assert_eq!(code, Some(1), "{err}");
    assert!(one_line_error(&err).contains("`mode` cannot change"), "{err}");
    let (code, _, err) =
        run(&mut atari_dqn(&["train", "--resume", d, "--game", "ALE/Breakout-v5"]));
    assert_eq!(code, Some(1), "{err}");
    assert!(
        one_line_error(&err).contains("was not trained on ALE/Breakout-v5's settings"),
        "{err}"
    );
    // eval plays the run's mode; another one the game lacks is refused with the valid ones.
    let eval = |extra: &[&str]| {
        run(atari_dqn(&["eval", d, "--episodes", "1", "--max-episode-frames", "300"]).args(extra))
    };
    let (code, out, err) = eval(&[]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("on breakout"), "{out}");
    let modes = "breakout has no mode 3; its modes are 0, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44";
    let (code, _, err) = eval(&["--mode", "3"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(one_line_error(&err).ends_with(modes), "{err}");
    let (code, _, err) = eval(&["--difficulty", "5"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(one_line_error(&err).contains("its difficulties are 0, 1"), "{err}");

    // A mode the game lacks is refused before any run directory is written.
    let other = root.path().join("bad-mode");
    let (code, _, err) = run(atari_dqn(&[
        "train",
        "--game",
        "breakout",
        "--set",
        "mode=3",
        "--run-dir",
        other.to_str().unwrap(),
    ])
    .args(ATARI_BUDGET));
    assert_eq!(code, Some(1), "{err}");
    assert!(one_line_error(&err).ends_with(modes), "{err}");
    assert!(!other.exists());
    let cwd = tempfile::tempdir().unwrap();
    let (code, _, err) = run(atari_dqn(&["train", "--game", "breakout", "--set", "difficulty=9"])
        .args(ATARI_BUDGET)
        .current_dir(cwd.path()));
    assert_eq!(code, Some(1), "{err}");
    assert!(one_line_error(&err).contains("breakout has no difficulty 9"), "{err}");
    assert!(!cwd.path().join("runs").exists());
}

#[test]
fn emulate_and_observe_take_a_mode_and_refuse_one_the_game_lacks() {
    let t = tempfile::tempdir().unwrap();
    let actions = t.path().join("actions.txt");
    std::fs::write(&actions, "1\n".repeat(200)).unwrap();
    let a = actions.to_str().unwrap();
    let play = |command: &str, extra: &[&str], out: &Path| {
        run(atari_dqn(&[command, "--game", "breakout", "--actions", a, "--out"])
            .arg(out)
            .args(extra))
    };
    for command in ["emulate", "observe"] {
        let (default, four) = (t.path().join("default"), t.path().join("four"));
        let (code, _, err) = play(command, &[], &default);
        assert_eq!(code, Some(0), "{err}");
        let (code, _, err) = play(command, &["--mode", "4", "--difficulty", "1"], &four);
        assert_eq!(code, Some(0), "{err}");
        if command == "emulate" {
            // Another mode is another game: the RAM differs.
            assert_ne!(std::fs::read(&default).unwrap(), std::fs::read(&four).unwrap());
        }
        let bad = t.path().join("bad");
        let (code, _, err) = play(command, &["--mode", "3"], &bad);
        assert_eq!(code, Some(1), "{command}: {err}");
        assert!(one_line_error(&err).contains("its modes are 0, 4, 8,"), "{command}: {err}");
        let (code, _, err) = play(command, &["--difficulty", "2"], &bad);
        assert_eq!(code, Some(1), "{command}: {err}");
        assert!(one_line_error(&err).contains("its difficulties are 0, 1"), "{command}: {err}");
        assert!(!bad.exists());
    }
}

#[test]
fn a_rom_without_rules_is_played_by_emulate_and_observe_but_refused_by_train_and_eval() {
    let root = tempfile::tempdir().unwrap();
    let breakout = test_support::rom("breakout");
    // A ROM ALE does not know: Breakout with one byte of its last bank changed.
    let mut bytes = breakout.bytes.clone();
    let last = bytes.len() - 100;
    bytes[last] ^= 0xff;
    let rom = root.path().join("hacked-breakout.bin");
    std::fs::write(&rom, &bytes).unwrap();
    let r = rom.to_str().unwrap();
    let actions = root.path().join("actions.txt");
    std::fs::write(&actions, "1\n".repeat(30)).unwrap();
    let note = "has no game rules here: reward is always 0 and the game never ends";
    let mut sources: Vec<Vec<&str>> = vec![vec!["--rom", r, "--allow-unknown-rom"]];
    // A game ALE ships without settings (combat, joust, maze_craze, warlords), if one still
    // lacks rules here.
    let ruleless = atari_roms::SUPPORTED.iter().find(|i| ale::games::for_md5(i.md5).is_none());
    if let Some(info) = ruleless {
        sources.push(vec!["--game", info.id]);
    }
    for source in &sources {
        for command in ["emulate", "observe"] {
            let out = root.path().join(format!("{command}.jsonl"));
            let (code, _, err) = run(atari_dqn(&[command]).args(source).args([
                "--actions",
                actions.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ]));
            assert_eq!(code, Some(0), "{command} {source:?}: {err}");
            assert_eq!(err.matches(note).count(), 1, "{command} {source:?}: {err}");
            let text = std::fs::read_to_string(&out).unwrap();
            assert!(text.lines().count() >= 30, "{command} {source:?}");
        }
        // train refuses it before writing anything.
        let dir = root.path().join("run");
        let (code, _, err) = run(atari_dqn(&["train", "--run-dir", dir.to_str().unwrap()])
            .args(source)
            .args(ATARI_BUDGET));
        assert_eq!(code, Some(1), "{source:?}: {err}");
        let line = one_line_error(&err);
        assert!(
            line.contains("has no game rules here") && line.contains("train cannot use it"),
            "{err}"
        );
        assert!(!dir.exists(), "{source:?}");
        // eval too.
        let model = root.path().join("model.safetensors");
        QNet::new(&NetSpec::nature(Head::Standard), 18, 1).unwrap().save(&model).unwrap();
        let (code, _, err) =
            run(atari_dqn(&["eval", model.to_str().unwrap(), "--episodes", "1"]).args(source));
        assert_eq!(code, Some(1), "{source:?}: {err}");
        assert!(one_line_error(&err).contains("eval cannot use it"), "{err}");
    }
}
