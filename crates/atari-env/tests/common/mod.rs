//! Shared by the integration tests: fixtures and ROMs.

#![allow(dead_code)]

use std::path::PathBuf;

use atari_env::RomImage;

pub fn fixture_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

/// A fixture's text, decompressed when it is a `.zlib` file (tools/env_fixtures.py writes them).
pub fn fixture_text(name: &str) -> String {
    let path = fixture_path(name);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let bytes = if name.ends_with(".zlib") {
        miniz_oxide::inflate::decompress_to_vec_zlib(&bytes)
            .unwrap_or_else(|e| panic!("{}: not zlib data: {e:?}", path.display()))
    } else {
        bytes
    };
    String::from_utf8(bytes).expect("fixtures are UTF-8 JSON")
}

pub fn fixture_json(name: &str) -> serde_json::Value {
    serde_json::from_str(&fixture_text(name)).expect("fixture is JSON")
}

/// One of ALE's ROMs, installed on first use as every command does.
pub fn rom(id: &str) -> RomImage {
    let rom = atari_roms::RomDir::default_location()
        .load_or_install(id, |msg| eprintln!("note: {msg}"))
        .unwrap_or_else(|e| panic!("the tests need ALE's ROM '{id}': {e}"));
    RomImage::from(&rom)
}
