//! `atari-dqn export` on a real (tiny) Breakout run: the folder has every file the Hub
//! needs, its card's YAML front matter reads as the Hub reads it, the weights and config are
//! the run's own, the score is `eval --json`'s, and a refused or failed export leaves nothing.

use crate::{atari_dqn, run, ATARI_BUDGET};
use std::path::Path;
use std::process::Command;

/// The smallest real Atari run ([`ATARI_BUDGET`]).
fn train_breakout(dir: &Path) {
    let d = dir.to_str().unwrap();
    let (ok, out, err) =
        run(atari_dqn(&["train", "--game", "breakout", "--run-dir", d]).args(ATARI_BUDGET));
    assert!(ok, "{out}{err}");
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

/// The YAML between the card's opening `---` line and the next.
fn front_matter(card: &str) -> serde_yaml::Value {
    let rest = card.strip_prefix("---\n").expect("the card starts with front matter");
    let end = rest.find("\n---\n").expect("the front matter ends");
    serde_yaml::from_str(&rest[..end]).expect("the front matter is YAML")
}

#[test]
fn export_writes_a_hub_folder_from_the_runs_own_files() {
    let root = tempfile::tempdir().unwrap();
    let run_dir = root.path().join("breakout-run");
    train_breakout(&run_dir);
    let out = root.path().join("hub");
    std::fs::create_dir(&out).unwrap(); // an empty folder is taken
    let (r, o) = (run_dir.to_str().unwrap(), out.to_str().unwrap());
    let (ok, stdout, err) =
        run(&mut atari_dqn(&["export", r, "--to", o, "--episodes", "2", "--seed", "3"]));
    assert!(ok, "{stdout}{err}");
    assert!(err.contains("episode 2/2: score ") && err.contains("huggingface-cli upload"), "{err}");
    assert_eq!(
        names_in(&out),
        ["README.md", "config.toml", "eval.json", "model.safetensors", "replay.mp4"]
    );
    assert_eq!(names_in(root.path()), ["breakout-run", "hub"], "no .partial folder is left");

    // The weights and config are the run's, byte for byte: the model `eval` picks.
    let best = run_dir.join("best.safetensors");
    let model = if best.is_file() { best } else { run_dir.join("model.safetensors") };
    let read = |p: &Path| std::fs::read(p).unwrap();
    assert!(read(&out.join("model.safetensors")) == read(&model), "the weights differ");
    assert_eq!(read(&out.join("config.toml")), read(&run_dir.join("config.toml")));

    // The score is what `eval --json` prints for the same games.
    let (ok, eval_out, err) =
        run(&mut atari_dqn(&["eval", r, "--episodes", "2", "--seed", "3", "--json"]));
    assert!(ok, "{err}");
    let eval_json = std::fs::read_to_string(out.join("eval.json")).unwrap();
    assert_eq!(eval_json.trim_end(), eval_out.lines().last().unwrap());
    let scores: serde_json::Value = serde_json::from_str(&eval_json).unwrap();
    let (mean, std) = (scores["mean"].as_f64().unwrap(), scores["std"].as_f64().unwrap());
    assert_eq!(scores["episodes"], 2);

    // The card's front matter, field by field, in the RL Zoo's conventions.
    let card = std::fs::read_to_string(out.join("README.md")).unwrap();
    let meta = front_matter(&card);
    assert_eq!(meta["library_name"].as_str(), Some("atari-dqn"));
    let tags: Vec<&str> =
        meta["tags"].as_sequence().unwrap().iter().map(|t| t.as_str().unwrap()).collect();
    for tag in ["deep-reinforcement-learning", "reinforcement-learning", "ALE/Breakout-v5"] {
        assert!(tags.contains(&tag), "{tag} missing from {tags:?}");
    }
    let index = meta["model-index"].as_sequence().unwrap();
    assert_eq!(index.len(), 1);
    assert_eq!(index[0]["name"].as_str(), Some("DQN"));
    let results = index[0]["results"].as_sequence().unwrap();
    assert_eq!(results.len(), 1);
    let result = &results[0];
    assert_eq!(result["task"]["type"].as_str(), Some("reinforcement-learning"));
    assert_eq!(result["task"]["name"].as_str(), Some("reinforcement-learning"));
    assert_eq!(result["dataset"]["name"].as_str(), Some("ALE/Breakout-v5"));
    assert_eq!(result["dataset"]["type"].as_str(), Some("ALE/Breakout-v5"));
    let metrics = result["metrics"].as_sequence().unwrap();
    assert_eq!(metrics.len(), 1);
    assert_eq!(metrics[0]["type"].as_str(), Some("mean_reward"));
    assert_eq!(metrics[0]["name"].as_str(), Some("mean_reward"));
    let value = format!("{mean:.2} +/- {std:.2}");
    assert_eq!(metrics[0]["value"].as_str(), Some(value.as_str()));
    // The body: the table, how to reproduce and how to load the weights.
    assert!(card.contains(&format!("| Breakout | {mean:.2} | {std:.2} |")), "{card}");
    assert!(card.contains("atari-dqn train --config config.toml --run-dir runs/breakout-run"));
    assert!(card.contains("atari-dqn eval runs/breakout-run --episodes 2 --seed 3 --json"));
    assert!(card.contains("atari-dqn train --game breakout --preset report-run1"), "{card}");
    assert!(card.contains("--set total_steps=150"), "{card}");
    assert!(card.contains("load_state_dict(load_file(\"model.safetensors\"), strict=True)"));
    assert!(card.contains("model = DQN(4)"), "{card}");

    // The replay: an MP4 of one game (ISO base media: its first box is `ftyp`).
    let mp4 = read(&out.join("replay.mp4"));
    assert!(mp4.len() > 1000 && &mp4[4..8] == b"ftyp", "{} bytes", mp4.len());
    if Command::new("ffprobe").arg("-version").output().is_ok() {
        let (ok, probe, err) = run(Command::new("ffprobe")
            .args(["-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries"])
            .args(["stream=width,height,nb_read_frames", "-of", "csv=p=0"])
            .arg(out.join("replay.mp4")));
        assert!(ok && err.is_empty(), "{err}");
        let fields: Vec<&str> = probe.trim().split(',').collect();
        assert_eq!(fields[..2], ["160", "210"]);
        assert!(fields[2].parse::<u64>().unwrap() > 100, "{probe}");
    }

    // A folder that holds files is refused, untouched.
    let (ok, _, err) = run(&mut atari_dqn(&["export", r, "--to", o, "--episodes", "1"]));
    assert!(!ok && err.contains("already holds files"), "{err}");
    assert_eq!(read(&out.join("eval.json")), eval_json.as_bytes());
    // A failed export (here a refused episode count) leaves no folder and no partial one.
    let other = root.path().join("other");
    let bad = ["export", r, "--to", other.to_str().unwrap(), "--episodes", "0"];
    let (ok, _, err) = run(&mut atari_dqn(&bad));
    assert!(!ok && err.contains("at least 1 episode"), "{err}");
    assert_eq!(names_in(root.path()), ["breakout-run", "hub"]);
    // A bare model file is not a run.
    let file = run_dir.join("model.safetensors");
    let (ok, _, err) =
        run(&mut atari_dqn(&["export", file.to_str().unwrap(), "--to", other.to_str().unwrap()]));
    assert!(!ok && err.contains("not a run directory"), "{err}");
}

#[test]
fn a_second_export_to_the_same_folder_is_refused_while_the_first_runs() {
    let root = tempfile::tempdir().unwrap();
    let run_dir = root.path().join("breakout-run");
    train_breakout(&run_dir);
    let out = root.path().join("hub");
    let (r, o) = (run_dir.to_str().unwrap(), out.to_str().unwrap());
    let mut first = atari_dqn(&["export", r, "--to", o, "--episodes", "1000"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let partial = root.path().join("hub.partial");
    let started = std::time::Instant::now();
    while !partial.is_dir() {
        assert!(started.elapsed().as_secs() < 60, "the first export never started writing");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let (ok, _, err) = run(&mut atari_dqn(&["export", r, "--to", o, "--episodes", "1"]));
    assert!(!ok, "{err}");
    assert!(err.contains("is being written by another export to the same folder"), "{err}");
    assert!(partial.is_dir(), "the refused export removed nothing of the first one's");
    first.kill().unwrap();
    first.wait().unwrap();
    // The killed export's leftovers (here one file) go with the next one, which succeeds.
    std::fs::write(partial.join("model.safetensors"), b"half").unwrap();
    let (ok, _, err) = run(&mut atari_dqn(&["export", r, "--to", o, "--episodes", "1"]));
    assert!(ok, "{err}");
    assert!(err.contains("note: removed what an export that was killed left in"), "{err}");
    assert!(out.join("README.md").is_file() && !partial.exists());
}
