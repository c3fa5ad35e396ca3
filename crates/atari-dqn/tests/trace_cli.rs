//! `atari-dqn emulate` and `observe` write their output atomically: a failed write leaves
//! no file (and no temporary) under the output's name, and the output never replaces its
//! own input.

use std::fs;
use std::path::Path;
use std::process::Command;

fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    names
}

#[test]
fn output_appears_only_when_complete_and_never_over_the_actions() {
    let tmp = tempfile::tempdir().unwrap();
    let actions = tmp.path().join("actions.txt");
    let text = "1\n".repeat(50);
    fs::write(&actions, &text).unwrap();
    let bin = env!("CARGO_BIN_EXE_atari-dqn");
    for command in ["emulate", "observe"] {
        // The output is the actions file itself (under another spelling).
        let same = tmp.path().join(".").join("actions.txt");
        let out = Command::new(bin)
            .args([command, "--game", "breakout", "--actions", actions.to_str().unwrap()])
            .args(["--out", same.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{command}: {err}");
        assert!(err.contains("is the --actions file itself"), "{command}: {err}");
        assert_eq!(fs::read_to_string(&actions).unwrap(), text, "{command}: the input is kept");

        // A full disk, as a file size limit of 512 bytes makes one (the signal it would send
        // is ignored, so that the write fails with an error instead).
        let dest = tmp.path().join(format!("{command}.jsonl"));
        let script = format!(
            "trap '' XFSZ; ulimit -f 1; exec \"$0\" {command} --game breakout --actions \"$1\" \
             --out \"$2\""
        );
        let out = Command::new("sh")
            .args(["-c", &script, bin, actions.to_str().unwrap(), dest.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{command}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.contains(&format!("cannot write {}", dest.display())), "{command}: {err}");
        assert_eq!(listing(tmp.path()), ["actions.txt"], "{command}: nothing is left");

        // Without the limit the output is complete.
        let out = Command::new(bin)
            .args([command, "--game", "breakout", "--actions", actions.to_str().unwrap()])
            .args(["--out", dest.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let written = fs::read_to_string(&dest).unwrap();
        assert!(written.lines().count() >= 50 && written.ends_with('\n'), "{command}");
        fs::remove_file(&dest).unwrap();
    }
}
