//! The Python package's own tests (`python/tests`), run by `cargo test`: the package is
//! installed with pip from this checkout, as the README's install command does, into a
//! virtual environment under the target directory, beside the test requirements
//! (`python/requirements-test.txt`: the ale-py and Gymnasium it is compared against, pytest,
//! maturin), and pytest runs. Skipped, saying why, only where no Python 3.9 or later with its
//! `venv` module is found (`ATARI_DQN_TEST_PYTHON` names another interpreter).

use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs `command`, failing the test with its output when it fails.
fn run(what: &str, command: &mut Command) {
    let out = command.output().unwrap_or_else(|e| panic!("cannot run {what}: {e}"));
    if !out.status.success() {
        let tail = |b: &[u8]| {
            let text = String::from_utf8_lossy(b).into_owned();
            let lines: Vec<&str> = text.lines().collect();
            lines[lines.len().saturating_sub(80)..].join("\n")
        };
        panic!("{what} failed ({}):\n{}\n{}", out.status, tail(&out.stdout), tail(&out.stderr));
    }
}

/// The interpreter to build the environment with, if one fits.
fn python() -> Option<String> {
    let python = std::env::var("ATARI_DQN_TEST_PYTHON").unwrap_or_else(|_| "python3".into());
    let fits = Command::new(&python)
        .args(["-c", "import sys, venv; sys.exit(sys.version_info < (3, 9))"])
        .output()
        .is_ok_and(|o| o.status.success());
    fits.then_some(python)
}

#[test]
fn the_python_package_passes_its_tests() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let Some(python) = python() else {
        eprintln!(
            "skipped: no Python 3.9+ with venv (set ATARI_DQN_TEST_PYTHON to one) to test the \
             Python package with"
        );
        return;
    };
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let target = tmp.parent().expect("CARGO_TARGET_TMPDIR is <target>/tmp").to_path_buf();
    let work = tmp.join("python");
    let venv = work.join("venv");
    let venv_python = venv.join("bin").join("python");
    if !venv_python.exists() {
        run("python -m venv", Command::new(&python).args(["-m", "venv"]).arg(&venv));
    }
    let pip = |what: &str, args: &[&str]| {
        let mut c = Command::new(&venv_python);
        c.args(["-m", "pip", "--disable-pip-version-check", "-q"]).args(args);
        // The package's Rust build shares the workspace's target directory (cargo lets go of
        // it once the test binaries are built), so it compiles only PyO3 and the binding
        // crate: the crates below them are the ones this test run was built with.
        c.env("CARGO_TARGET_DIR", &target);
        // The build backend runs the venv's `maturin` by name.
        let path = std::env::var_os("PATH").unwrap_or_default();
        let mut dirs = vec![venv.join("bin")];
        dirs.extend(std::env::split_paths(&path));
        c.env("PATH", std::env::join_paths(dirs).expect("paths without separators"));
        run(what, &mut c);
    };
    let requirements = root.join("python").join("requirements-test.txt");
    pip(
        "pip install -r python/requirements-test.txt",
        &["install", "-r", requirements.to_str().unwrap()],
    );
    pip(
        "pip install . (the package)",
        &[
            "install",
            "--no-build-isolation",
            "--no-deps",
            "--force-reinstall",
            root.to_str().unwrap(),
        ],
    );
    run(
        "pytest python/tests",
        Command::new(&venv_python)
            // In parallel (pytest-xdist): the tests' processes share no state, and no other
            // test binary runs beside this one.
            .args(["-m", "pytest", "-q", "-p", "no:cacheprovider", "-n", "auto"])
            .args(["--maxprocesses", "4"])
            .arg(root.join("python").join("tests"))
            .current_dir(&work),
    );
}
