//! Evaluation on real Breakout with untrained networks: whole games, reproducible scores, the
//! frame limit, videos of every frame (checked with ffprobe when installed), and the models
//! it accepts and refuses.

use std::path::Path;
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};

use atari_env::{EnvPreset, RomImage};
use dqn::eval::{
    evaluate_agent, load_network, locate_model, EpisodeResult, EvalConfig, Recording, ScoreStats,
    VideoFormat, MAX_EPISODES,
};
use dqn::{Config, DqnError};
use qnet::{Head, NetSpec, QNet};

const BREAKOUT: [&str; 4] = ["NOOP", "FIRE", "RIGHT", "LEFT"];

fn rom() -> RomImage {
    RomImage::from(&test_support::rom("breakout"))
}

fn config(episodes: usize, seed: u64) -> EvalConfig {
    let mut c = EvalConfig::for_training(&Config::preset("report-run1").unwrap()).unwrap();
    c.episodes = episodes;
    c.seed = seed;
    c
}

fn fresh(seed: u64) -> QNet {
    QNet::new(&NetSpec::nature(Head::Standard), 4, seed).unwrap()
}

fn run(net: &mut QNet, c: &EvalConfig, recording: Recording) -> Vec<EpisodeResult> {
    let mut seen = Vec::new();
    let stop = AtomicBool::new(false);
    let result = evaluate_agent(net, &rom(), "breakout", c, recording, &stop, &mut |i, e| {
        seen.push((i, e.clone()))
    })
    .unwrap();
    assert!(!result.window_closed && !result.interrupted);
    assert_eq!(
        seen.iter().map(|(i, _)| *i).collect::<Vec<_>>(),
        (0..c.episodes).collect::<Vec<_>>()
    );
    let scores: Vec<f64> = result.episodes.iter().map(|e| e.score).collect();
    assert_eq!(result.stats, ScoreStats::of(&scores));
    assert_eq!(seen.into_iter().map(|(_, e)| e).collect::<Vec<_>>(), result.episodes);
    result.episodes
}

/// `key=value` lines of ffprobe about the first video stream, or `None` without ffprobe.
fn probe(file: &Path) -> Option<Vec<(String, String)>> {
    let out = match Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries"])
        .args([
            "stream=codec_name,width,height,nb_read_frames",
            "-of",
            "default=noprint_wrappers=1",
        ])
        .arg(file)
        .output()
    {
        Ok(out) => out,
        Err(_) => {
            eprintln!(
                "NOTE: ffprobe is not on PATH, so the videos were not decoded (install ffmpeg)"
            );
            return None;
        }
    };
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && stderr.trim().is_empty(),
        "ffprobe on {}: {stderr}",
        file.display()
    );
    let text = String::from_utf8(out.stdout).unwrap();
    Some(
        text.lines().filter_map(|l| l.split_once('=')).map(|(k, v)| (k.into(), v.into())).collect(),
    )
}

fn assert_video(file: &Path, codec: &str, frames: u64) {
    let Some(p) = probe(file) else { return };
    let get = |k: &str| p.iter().find(|(n, _)| n == k).map(|(_, v)| v.as_str()).unwrap_or("-");
    assert_eq!(
        [get("codec_name"), get("width"), get("height"), get("nb_read_frames")],
        [codec, "160", "210", frames.to_string().as_str()],
        "{}: {p:?}",
        file.display()
    );
}

#[test]
fn an_untrained_network_plays_whole_games_reproducibly() {
    let c = config(3, 7);
    let games = run(&mut fresh(1), &c, Recording::default());
    for g in &games {
        // Whole games that end by themselves (the report's 1 to 30 FIRE starts, 16 frames
        // each, can lose balls before the agent acts).
        assert!(!g.truncated && g.frames > 300 && g.frames < 108_000, "{g:?}");
        assert!(g.score >= 0.0 && g.score.fract() == 0.0 && g.steps >= 1, "{g:?}");
    }
    assert_eq!(run(&mut fresh(1), &c, Recording::default()), games, "same seed, same games");
    let other = run(&mut fresh(1), &config(3, 8), Recording::default());
    assert_ne!(other, games, "another seed, other games");
    // ε = 1 ignores the network: any network gives the same games.
    let random = EvalConfig { epsilon: 1.0, ..config(2, 3) };
    assert_eq!(
        run(&mut fresh(1), &random, Recording::default()),
        run(&mut fresh(2), &random, Recording::default())
    );
}

#[test]
fn the_frame_limit_cuts_games_off_and_videos_hold_every_frame() {
    let dir = tempfile::tempdir().unwrap();
    // Without the report's FIRE starts a game starts with one press, and 400 frames are
    // not enough to lose five balls.
    let c = EvalConfig { max_episode_frames: 400, fire_starts: 0, ..config(2, 5) };
    let video = Recording {
        video: Some((dir.path().join("new/videos"), VideoFormat::Mp4)),
        window: None,
        saliency: None,
    };
    let games = run(&mut fresh(3), &c, video);
    for (i, g) in games.iter().enumerate() {
        assert!(g.truncated && g.frames == 400, "{g:?}");
        let v = g.video.as_ref().expect("a video per game");
        let name = format!("breakout-episode-{:03}.mp4", i + 1);
        assert_eq!(v.path, dir.path().join("new/videos").join(name));
        // The frame a reset ends on, then every emulated frame.
        assert_eq!(v.frames, 401);
        assert_eq!(std::fs::metadata(&v.path).unwrap().len(), v.bytes);
        assert_video(&v.path, "h264", 401);
    }
    // Recording changes nothing.
    let plain: Vec<_> = run(&mut fresh(3), &c, Recording::default());
    let without_video =
        |g: &[EpisodeResult]| g.iter().map(|e| (e.score, e.steps, e.frames)).collect::<Vec<_>>();
    assert_eq!(without_video(&plain), without_video(&games));

    // A whole game as a GIF, with the report's FIRE starts.
    let c = config(1, 2);
    let gif = Recording {
        video: Some((dir.path().to_path_buf(), VideoFormat::Gif)),
        window: None,
        saliency: None,
    };
    let game = &run(&mut fresh(4), &c, gif)[0];
    let v = game.video.as_ref().unwrap();
    assert!(!game.truncated && v.path.ends_with("breakout-episode-001.gif"), "{game:?}");
    assert_eq!(v.frames, game.frames + 1);
    assert_video(&v.path, "gif", game.frames + 1);
}

#[test]
fn an_unwritable_video_directory_fails_before_playing() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, b"not a directory").unwrap();
    let recording = Recording {
        video: Some((file.join("videos"), VideoFormat::Mp4)),
        window: None,
        saliency: None,
    };
    let mut played = 0;
    let stop = AtomicBool::new(false);
    let err = evaluate_agent(
        &mut fresh(0),
        &rom(),
        "breakout",
        &config(1, 0),
        recording,
        &stop,
        &mut |_, _| played += 1,
    )
    .unwrap_err();
    assert!(matches!(err, DqnError::VideoDir { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.contains("cannot create the video directory") && msg.contains("a-file"), "{msg}");
    assert_eq!(played, 0);
}

/// A safetensors file as PyTorch's `safetensors.torch.save_file` writes one: tensors sorted
/// by name, `{"format": "pt"}` metadata.
fn write_pytorch_style(net: &QNet, path: &Path) {
    let mut header = serde_json::Map::new();
    header.insert("__metadata__".into(), serde_json::json!({"format": "pt"}));
    let mut tensors: Vec<_> = net.tensors().iter().collect();
    tensors.sort_by(|a, b| a.name.cmp(&b.name));
    let mut data = Vec::new();
    for t in &tensors {
        let begin = data.len();
        for v in &net.params()[t.range()] {
            data.extend_from_slice(&v.to_le_bytes());
        }
        header.insert(
            t.name.clone(),
            serde_json::json!({"dtype": "F32", "shape": t.shape, "data_offsets": [begin, data.len()]}),
        );
    }
    let text = serde_json::to_string(&header).unwrap();
    let mut bytes = (text.len() as u64).to_le_bytes().to_vec();
    bytes.extend_from_slice(text.as_bytes());
    bytes.extend_from_slice(&data);
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn models_are_read_from_their_tensors_and_other_games_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.safetensors");
    let input = [4, 84, 84];
    let obs = vec![90u8; 4 * 84 * 84];
    for (spec, seed) in [
        (NetSpec::nature(Head::Standard), 1),
        (NetSpec::nature(Head::Dueling), 2),
        (NetSpec::tiny(input, Head::Standard), 3),
        (NetSpec::tiny(input, Head::Dueling), 4),
    ] {
        let mut net = QNet::new(&spec, 4, seed).unwrap();
        for save in [0, 1] {
            if save == 0 {
                net.save(&path).unwrap();
            } else {
                write_pytorch_style(&net, &path);
            }
            let mut loaded = load_network(&path, input, "breakout", &BREAKOUT).unwrap();
            assert_eq!(loaded.spec(), &spec);
            assert_eq!(loaded.params(), net.params());
            let (mut a, mut b) = (vec![0.0; 4], vec![0.0; 4]);
            loaded.q_values(&obs, 1, &mut a).unwrap();
            net.q_values(&obs, 1, &mut b).unwrap();
            assert_eq!(a, b);
        }
    }

    // A Pong network (6 actions) on Breakout (4).
    QNet::new(&NetSpec::nature(Head::Standard), 6, 0).unwrap().save(&path).unwrap();
    let msg = load_network(&path, input, "breakout", &BREAKOUT).unwrap_err().to_string();
    assert!(msg.contains("has 6 outputs") && msg.contains("breakout has 4 actions"), "{msg}");
    assert!(msg.contains("NOOP, FIRE, RIGHT, LEFT") && msg.contains("another game"), "{msg}");

    // Damaged and foreign files.
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let msg = load_network(&path, input, "breakout", &BREAKOUT).unwrap_err().to_string();
    assert!(msg.contains("not a valid safetensors file"), "{msg}");
    std::fs::write(&path, b"\x07\x00\x00\x00\x00\x00\x00\x00garbage").unwrap();
    let msg = load_network(&path, input, "breakout", &BREAKOUT).unwrap_err().to_string();
    assert!(msg.contains("not JSON"), "{msg}");
    QNet::new(&NetSpec::tiny([2, 20, 10], Head::Standard), 4, 0).unwrap().save(&path).unwrap();
    let msg = load_network(&path, input, "breakout", &BREAKOUT).unwrap_err().to_string();
    assert!(msg.contains("has shape") && msg.contains("network.0.weight"), "{msg}");
    let header = br#"{"fc.weight":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}}"#;
    let mut foreign = (header.len() as u64).to_le_bytes().to_vec();
    foreign.extend_from_slice(header);
    foreign.extend_from_slice(&[0; 4]);
    std::fs::write(&path, foreign).unwrap();
    let msg = load_network(&path, input, "breakout", &BREAKOUT).unwrap_err().to_string();
    assert!(msg.contains("not a DQN network") && msg.contains("fc.weight"), "{msg}");
}

#[test]
fn run_directories_give_their_best_model_else_the_last_one() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path();
    let missing = locate_model(&run.join("nope")).unwrap_err().to_string();
    assert!(missing.contains("cannot read it") && missing.contains("run directory"), "{missing}");
    let msg = locate_model(run).unwrap_err().to_string();
    assert!(msg.contains("not a run directory"), "{msg}");

    let trained = Config::preset("report-run1").unwrap();
    std::fs::write(run.join("config.toml"), trained.to_toml()).unwrap();
    let msg = locate_model(run).unwrap_err().to_string();
    assert!(msg.contains("no model yet") && msg.contains("every 500000 steps"), "{msg}");

    fresh(0).save(&run.join("model.safetensors")).unwrap();
    let found = locate_model(run).unwrap();
    assert_eq!(found.model, run.join("model.safetensors"));
    assert_eq!(found.run_config.as_ref(), Some(&trained));
    assert!(found.note.unwrap().contains("no best.safetensors yet"));

    fresh(1).save(&run.join("best.safetensors")).unwrap();
    let found = locate_model(run).unwrap();
    assert_eq!((found.model, found.note), (run.join("best.safetensors"), None));
    // A model file of a run (or of one of its checkpoints) is played with the run's config.
    let file = locate_model(&run.join("model.safetensors")).unwrap();
    assert_eq!(file.model, run.join("model.safetensors"));
    assert_eq!(file.run_config.as_ref(), Some(&trained));
    assert!(file.note.unwrap().contains("lies in the run directory"));
    let step = run.join("checkpoints").join("step-0000000100");
    std::fs::create_dir_all(&step).unwrap();
    fresh(2).save(&step.join("online.safetensors")).unwrap();
    let file = locate_model(&step.join("online.safetensors")).unwrap();
    assert_eq!(file.run_config.as_ref(), Some(&trained));
    // A file outside any run directory has no config.
    let elsewhere = tempfile::tempdir().unwrap();
    fresh(3).save(&elsewhere.path().join("dqn.safetensors")).unwrap();
    let file = locate_model(&elsewhere.path().join("dqn.safetensors")).unwrap();
    assert!(file.run_config.is_none() && file.note.is_none());

    std::fs::write(run.join("config.toml"), "gamma = ").unwrap();
    let msg = locate_model(run).unwrap_err().to_string();
    assert!(msg.contains("config.toml") && msg.contains("damaged"), "{msg}");

    // Catch runs have no Atari screen to evaluate on; other presets' settings are checked.
    let mut catch = Config::preset("report-run1").unwrap();
    catch.apply_overrides(&["env_preset=catch", "network=tiny", "fire_starts=0"]).unwrap();
    assert!(EvalConfig::for_training(&catch).unwrap_err().to_string().contains("catch"));
    let c = EvalConfig { env_preset: EnvPreset::Sb3, ..config(1, 0) };
    let msg = c.pipeline(&rom()).err().unwrap().to_string();
    assert!(msg.contains("need the report preset"), "{msg}");
    let c = EvalConfig { epsilon: 1.5, ..config(1, 0) };
    assert!(c.pipeline(&rom()).err().unwrap().to_string().contains("epsilon"));
    let c = EvalConfig { episodes: 0, ..config(1, 0) };
    assert!(c.pipeline(&rom()).err().unwrap().to_string().contains("at least 1 episode"));
}

#[test]
fn absurd_counts_are_refused_before_anything_is_reserved_or_played() {
    for episodes in [MAX_EPISODES + 1, 1_000_000_000_000, usize::MAX] {
        let c = EvalConfig { episodes, ..config(1, 0) };
        let msg = c.pipeline(&rom()).err().unwrap().to_string();
        assert!(msg.contains("at most 1000000"), "{msg}");
        let stop = AtomicBool::new(false);
        let err = evaluate_agent(
            &mut fresh(0),
            &rom(),
            "breakout",
            &c,
            Recording::default(),
            &stop,
            &mut |_, _| {},
        )
        .unwrap_err();
        assert!(err.to_string().contains("more than an evaluation plays"), "{err}");
    }
    // The report's FIRE presses are 16 frames each: 6,749 of them fit into 108,000 frames.
    let c = EvalConfig { fire_starts: 6_749, episodes: 1, ..config(1, 0) };
    assert!(c.pipeline(&rom()).is_ok());
    for (fire_starts, limit) in [(6_750, 108_000), (u32::MAX, 108_000), (25, 400)] {
        let c = EvalConfig { fire_starts, max_episode_frames: limit, ..config(1, 0) };
        let msg = c.pipeline(&rom()).err().unwrap().to_string();
        assert!(msg.contains(&format!("the frame limit is {limit} frames")), "{msg}");
        assert!(msg.contains("use at most"), "{msg}");
    }
}

#[test]
fn the_stop_flag_ends_the_evaluation_after_the_game_in_play() {
    let dir = tempfile::tempdir().unwrap();
    let videos = dir.path().join("videos");
    let recording =
        Recording { video: Some((videos.clone(), VideoFormat::Mp4)), window: None, saliency: None };
    let c = EvalConfig { max_episode_frames: 200, fire_starts: 0, ..config(3, 0) };
    let stop = AtomicBool::new(false);
    let mut played = Vec::new();
    let result =
        evaluate_agent(&mut fresh(0), &rom(), "breakout", &c, recording, &stop, &mut |i, _| {
            played.push(i);
            stop.store(true, Ordering::Relaxed);
        })
        .unwrap();
    assert!(result.interrupted && !result.window_closed);
    assert_eq!((played, result.episodes.len()), (vec![0], 1));
    let files: Vec<String> = std::fs::read_dir(&videos)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(files, ["breakout-episode-001.mp4"], "no temporary or later video");

    // Raised before the first step: no game is played, and no video is left behind.
    let empty = dir.path().join("none");
    let recording =
        Recording { video: Some((empty.clone(), VideoFormat::Mp4)), window: None, saliency: None };
    let result =
        evaluate_agent(&mut fresh(0), &rom(), "breakout", &c, recording, &stop, &mut |_, _| {})
            .unwrap();
    assert!(result.interrupted && result.episodes.is_empty() && result.stats.is_none());
    assert_eq!(std::fs::read_dir(&empty).unwrap().count(), 0);
}

#[test]
fn weights_that_are_not_finite_are_refused_naming_the_file_and_tensor() {
    let dir = tempfile::tempdir().unwrap();
    let input = [4, 84, 84];
    for (bad, name) in [(f32::NAN, "nan.safetensors"), (f32::NEG_INFINITY, "inf.safetensors")] {
        let mut net = fresh(0);
        let t = net.tensors().iter().find(|t| t.name == "network.7.weight").unwrap().clone();
        let mut params = net.params().to_vec();
        params[t.offset + 5] = bad;
        net.set_params(&params).unwrap();
        let path = dir.path().join(name);
        net.save(&path).unwrap();
        let msg = load_network(&path, input, "breakout", &BREAKOUT).unwrap_err().to_string();
        assert!(msg.contains(name) && msg.contains("`network.7.weight`"), "{msg}");
        assert!(msg.contains("not finite") && msg.contains("index 5"), "{msg}");
    }
}

#[test]
fn a_damaged_output_layer_is_described_in_prose() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty-bias.safetensors");
    let net = fresh(0);
    let mut header = serde_json::Map::new();
    let mut data = Vec::new();
    for t in net.tensors() {
        let shape = if t.name == "network.9.bias" { vec![0] } else { t.shape.clone() };
        let values = if t.name == "network.9.bias" { &[][..] } else { &net.params()[t.range()] };
        let begin = data.len();
        for v in values {
            data.extend_from_slice(&v.to_le_bytes());
        }
        header.insert(
            t.name.clone(),
            serde_json::json!({"dtype": "F32", "shape": shape, "data_offsets": [begin, data.len()]}),
        );
    }
    let text = serde_json::to_string(&header).unwrap();
    let mut bytes = (text.len() as u64).to_le_bytes().to_vec();
    bytes.extend_from_slice(text.as_bytes());
    bytes.extend_from_slice(&data);
    std::fs::write(&path, bytes).unwrap();
    let msg = load_network(&path, [4, 84, 84], "breakout", &BREAKOUT).unwrap_err().to_string();
    assert!(msg.contains("`network.9.bias` has shape 0, but it must hold one value"), "{msg}");
    assert!(!msg.contains("Some("), "{msg}");
}

/// A run's base-env keys (a Gymnasium id's frameskip and sticky actions, its mode) are what
/// its evaluation plays on; a stochastic frameskip bounds the FIRE starts by its largest draw.
#[test]
fn a_runs_base_env_keys_reach_its_evaluation() {
    let mut run = Config::preset("report-run1").unwrap();
    run.apply_overrides(&[
        "frameskip=2..5",
        "repeat_action_probability=0",
        "max_num_frames_per_episode=5000",
        "mode=4",
        "difficulty=1",
    ])
    .unwrap();
    let c = EvalConfig { episodes: 1, ..EvalConfig::for_training(&run).unwrap() };
    let base = c.base_env();
    assert_eq!(base.frameskip, atari_env::Frameskip::Uniform { low: 2, high: 5 });
    assert_eq!(base.repeat_action_probability, 0.0);
    assert_eq!(base.max_num_frames_per_episode, Some(5000));
    assert_eq!((base.mode, base.difficulty), (Some(4), Some(1)));
    let env = c.pipeline(&rom()).unwrap();
    assert_eq!(env.atari().config(), &base);
    // At most 4 frames x the report's MaxAndSkip(4) per press: 312 presses fit in 5000 frames.
    assert!(EvalConfig { fire_starts: 312, ..c.clone() }.pipeline(&rom()).is_ok());
    let msg = EvalConfig { fire_starts: 313, ..c.clone() }.pipeline(&rom()).err().unwrap();
    assert!(msg.to_string().contains("use at most 312"), "{msg}");
    let bad = EvalConfig { mode: Some(3), ..c };
    let msg = bad.pipeline(&rom()).err().unwrap().to_string();
    assert!(msg.contains("breakout has no mode 3; its modes are 0, 4, 8"), "{msg}");
}

#[test]
fn the_evaluation_follows_the_training_unless_told_otherwise_and_says_where_it_departs() {
    use atari_env::{AtariConfig, Frameskip};
    use dqn::eval::{reconcile, training_config, EvalOverrides};
    let model = Path::new("runs/x/best.safetensors");
    let run = Config::preset("report-run1").unwrap();
    let none = EvalOverrides::default();

    // A run's model plays on the run's environment, silently.
    let mut notes = Vec::new();
    let c = training_config(model, Some(&run), &none, &mut notes).unwrap();
    let e = reconcile(&c, true, &none, &mut notes).unwrap();
    assert_eq!(e, EvalConfig::for_training(&run).unwrap());
    assert!(notes.is_empty(), "{notes:?}");

    // --preset beside a run directory is refused: its config.toml says how it trained.
    let preset = EvalOverrides { preset: Some("cleanrl".into()), ..Default::default() };
    let err = training_config(model, Some(&run), &preset, &mut notes).unwrap_err();
    assert!(err.to_string().contains("leave out --preset"), "{err}");

    // A bare model file plays on the default preset's environment, and says so.
    let c = training_config(model, None, &none, &mut notes).unwrap();
    assert_eq!(c.env_preset, run.env_preset);
    assert!(notes.len() == 1 && notes[0].contains("without its run directory"), "{notes:?}");

    // Another preprocessing: noted for a run; only the report's presets keep FIRE starts.
    notes.clear();
    let sb3 = EvalOverrides { env_preset: Some("sb3".into()), ..Default::default() };
    let mut fire = run.clone();
    fire.fire_starts = 3;
    let e = reconcile(&fire, true, &sb3, &mut notes).unwrap();
    assert_eq!((e.env_preset, e.fire_starts), (EnvPreset::Sb3, 0));
    assert!(notes.len() == 1 && notes[0].contains("playing on sb3"), "{notes:?}");
    let bad = EvalOverrides { env_preset: Some("sb4".into()), ..Default::default() };
    assert!(reconcile(&run, true, &bad, &mut notes).is_err());

    // A Gymnasium id's base env replaces the run's frameskip and sticky actions, noted when
    // they differ; mode and difficulty pass through.
    notes.clear();
    let v4 = AtariConfig {
        frameskip: Frameskip::Uniform { low: 2, high: 5 },
        repeat_action_probability: 0.0,
        ..Default::default()
    };
    let id = EvalOverrides {
        registered: Some(("Breakout-v4".into(), v4.clone())),
        mode: Some(4),
        difficulty: Some(1),
        ..Default::default()
    };
    let e = reconcile(&run, true, &id, &mut notes).unwrap();
    assert_eq!(e.frameskip, Some(v4.frameskip));
    assert_eq!(e.repeat_action_probability, Some(0.0));
    assert_eq!((e.mode, e.difficulty), (Some(4), Some(1)));
    assert!(notes.len() == 1 && notes[0].contains("Breakout-v4's"), "{notes:?}");
    notes.clear();
    reconcile(&run, false, &id, &mut notes).unwrap();
    assert!(notes.is_empty(), "a bare model has no training run to depart from: {notes:?}");
}
