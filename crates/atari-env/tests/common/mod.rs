//! Shared by the integration tests: fixtures and ROMs.

#![allow(dead_code)]

use std::path::PathBuf;

use atari_env::RomImage;

pub fn fixture_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

/// A fixture's text, decompressed when it is a `.zlib` file (tools/env_fixtures.py writes them).
pub fn fixture_text(name: &str) -> String {
    test_support::read_fixture_text(&fixture_path(name))
}

pub fn fixture_json(name: &str) -> serde_json::Value {
    serde_json::from_str(&fixture_text(name)).expect("fixture is JSON")
}

/// One of ALE's ROMs, installed on first use as every command does.
pub fn rom(id: &str) -> RomImage {
    RomImage::from(&test_support::rom(id))
}
