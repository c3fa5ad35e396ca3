//! Running the Python references (ale-py, Gymnasium, PyTorch) beside our code, when installed.
//!
//! Benchmarks compare against the reference in the same invocation, because timings on a
//! shared machine drift. The scripts are compiled into the binary, so this works from any
//! directory; the interpreter is `$ATARI_DQN_PYTHON`, else `python3`.

use std::ffi::OsString;
use std::process::Command;

use anyhow::{bail, Context, Result};

/// The interpreter that runs the references.
pub fn python() -> OsString {
    std::env::var_os("ATARI_DQN_PYTHON")
        .filter(|p| !p.is_empty())
        .unwrap_or_else(|| "python3".into())
}

/// Whether `import <module>` works (and so the reference can run).
pub fn has_module(module: &str) -> bool {
    Command::new(python())
        .args(["-c", &format!("import {module}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Runs an embedded script with arguments and returns its standard output.
pub fn run_script(name: &str, source: &str, args: &[String]) -> Result<String> {
    let out = Command::new(python())
        .arg("-c")
        .arg(source)
        .args(args)
        .output()
        .with_context(|| format!("cannot run {} for {name}", python().to_string_lossy()))?;
    if !out.status.success() {
        bail!("{name} failed ({}):\n{}", out.status, String::from_utf8_lossy(&out.stderr));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The number after `"key": ` in a JSON line (enough for the references' one-line outputs).
pub fn json_number(line: &str, key: &str) -> Option<f64> {
    let tag = format!("\"{key}\": ");
    let rest = &line[line.find(&tag)? + tag.len()..];
    let end = rest.find([',', '}']).unwrap_or(rest.len());
    rest[..end].trim().parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_numbers_from_json_lines() {
        let line = r#"{"game": "pong", "frames": 1000, "frames_per_s": 12345.5}"#;
        assert_eq!(json_number(line, "frames"), Some(1000.0));
        assert_eq!(json_number(line, "frames_per_s"), Some(12345.5));
        assert_eq!(json_number(line, "missing"), None);
    }
}
