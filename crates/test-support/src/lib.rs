//! What the workspace's tests share, as a dev-dependency: ALE's ROMs by id (installed on first
//! use, as every command installs them), running a command and reading what it printed (a
//! panic in it fails the test), and reading fixture files (zlib-compressed or not).

use std::path::Path;
use std::process::{Command, Output};

/// One of ALE's ROMs by id, installed on first use into the default ROM folder.
pub fn rom(id: &str) -> atari_roms::Rom {
    atari_roms::RomDir::default_location()
        .load_or_install(id, |msg| eprintln!("note: {msg}"))
        .unwrap_or_else(|e| panic!("the tests need ALE's ROM '{id}': {e}"))
}

/// `program` with `args`, to run or to set up further (environment, working folder).
pub fn command(program: &str, args: &[&str]) -> Command {
    let mut command = Command::new(program);
    command.args(args);
    command
}

/// What a finished command said.
#[derive(Debug)]
pub struct Ran {
    /// The exit code; `None` when a signal ended it.
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

impl Ran {
    pub fn success(&self) -> bool {
        self.code == Some(0)
    }
}

/// Runs `command` to its end. A command that panicked fails the test, with what it printed:
/// every failure of the programs tested here must be an error message, never a panic.
pub fn run(command: &mut Command) -> Ran {
    let Output { status, stdout, stderr } =
        command.output().unwrap_or_else(|e| panic!("cannot run {:?}: {e}", command.get_program()));
    let stderr = String::from_utf8_lossy(&stderr).into_owned();
    assert!(!stderr.contains("panicked"), "the command panicked:\n{stderr}");
    Ran { code: status.code(), stdout: String::from_utf8_lossy(&stdout).into_owned(), stderr }
}

/// A file's bytes, decompressed when its name ends in `.z` or `.zlib` (the traces and
/// fixtures tools/ writes); a panic names the file.
pub fn read_fixture(path: &Path) -> Vec<u8> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    if name.ends_with(".z") || name.ends_with(".zlib") {
        miniz_oxide::inflate::decompress_to_vec_zlib(&bytes)
            .unwrap_or_else(|e| panic!("{}: not zlib data: {e:?}", path.display()))
    } else {
        bytes
    }
}

/// [`read_fixture`] as UTF-8 text.
pub fn read_fixture_text(path: &Path) -> String {
    String::from_utf8(read_fixture(path))
        .unwrap_or_else(|e| panic!("{}: not UTF-8: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_report_their_output_and_exit_code() {
        let ran = run(&mut command("sh", &["-c", "echo out; echo err >&2; exit 3"]));
        assert_eq!(
            (ran.code, ran.stdout.as_str(), ran.stderr.as_str()),
            (Some(3), "out\n", "err\n")
        );
        assert!(!ran.success() && run(&mut command("true", &[])).success());
    }

    #[test]
    #[should_panic(expected = "the command panicked")]
    fn a_panic_in_the_command_fails_the_test() {
        run(&mut command("sh", &["-c", "echo \"thread 'main' panicked at x\" >&2"]));
    }

    #[test]
    fn fixtures_are_read_plain_or_zlib_compressed() {
        let dir = std::env::temp_dir().join(format!("test-support-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (plain, packed) = (dir.join("a.json"), dir.join("a.json.zlib"));
        std::fs::write(&plain, "{}").unwrap();
        std::fs::write(&packed, miniz_oxide::deflate::compress_to_vec_zlib(b"{\"x\": 1}", 6))
            .unwrap();
        assert_eq!(read_fixture_text(&plain), "{}");
        assert_eq!(read_fixture_text(&packed), "{\"x\": 1}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
