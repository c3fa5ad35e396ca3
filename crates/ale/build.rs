//! Makes each trace under `tests/games` a test of its own, named after its file
//! (`breakout.trace.z` is `games::trace::breakout`), so that the test runner names a failing
//! game and `cargo test -p ale breakout` replays one.

use std::path::Path;

fn main() {
    let dir = Path::new("tests/games");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok()?.file_name().into_string().ok())
                .filter_map(|name| name.strip_suffix(".trace.z").map(str::to_string))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    let mut tests = String::new();
    for name in &names {
        let function = name.replace('-', "_");
        tests.push_str(&format!("#[test]\nfn {function}() {{\n    replay_named({name:?});\n}}\n"));
    }
    let out = Path::new(&std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("traces.rs");
    std::fs::write(&out, tests).unwrap_or_else(|e| panic!("cannot write {}: {e}", out.display()));
}
