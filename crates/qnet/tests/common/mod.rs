//! Test helpers: a reader for the fixture files (which hold u8 and i32 tensors besides f32) and
//! the comparison rule the fixtures are held to.

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::PathBuf;

pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests").join("fixtures").join(name)
}

pub struct Tensor {
    pub dtype: String,
    pub shape: Vec<usize>,
    pub bytes: Vec<u8>,
}

pub struct Fixture {
    pub tensors: BTreeMap<String, Tensor>,
    pub metadata: BTreeMap<String, String>,
    pub header: serde_json::Value,
}

impl Fixture {
    pub fn open(name: &str) -> Fixture {
        Fixture::read(&fixture(name))
    }

    /// A fixture file, zlib-compressed when its name ends in `.zlib`
    /// (`NAME.safetensors.zlib`).
    pub fn read(path: &std::path::Path) -> Fixture {
        Fixture::parse(&test_support::read_fixture(path))
    }

    pub fn parse(bytes: &[u8]) -> Fixture {
        let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
        let header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + n]).unwrap();
        let data = &bytes[8 + n..];
        let mut tensors = BTreeMap::new();
        let mut metadata = BTreeMap::new();
        for (name, v) in header.as_object().unwrap() {
            if name == "__metadata__" {
                for (k, v) in v.as_object().unwrap() {
                    metadata.insert(k.clone(), v.as_str().unwrap().to_string());
                }
                continue;
            }
            let offsets: Vec<usize> = v["data_offsets"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_u64().unwrap() as usize)
                .collect();
            let shape = v["shape"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_u64().unwrap() as usize)
                .collect();
            tensors.insert(
                name.clone(),
                Tensor {
                    dtype: v["dtype"].as_str().unwrap().to_string(),
                    shape,
                    bytes: data[offsets[0]..offsets[1]].to_vec(),
                },
            );
        }
        Fixture { tensors, metadata, header }
    }

    fn get(&self, name: &str, dtype: &str) -> &Tensor {
        let t = self.tensors.get(name).unwrap_or_else(|| panic!("fixture has no tensor {name}"));
        assert_eq!(t.dtype, dtype, "{name}");
        t
    }

    pub fn f32(&self, name: &str) -> Vec<f32> {
        let t = self.get(name, "F32");
        t.bytes.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect()
    }

    pub fn i32(&self, name: &str) -> Vec<i32> {
        let t = self.get(name, "I32");
        t.bytes.chunks_exact(4).map(|b| i32::from_le_bytes(b.try_into().unwrap())).collect()
    }

    pub fn u8(&self, name: &str) -> Vec<u8> {
        self.get(name, "U8").bytes.clone()
    }
}

/// The fixtures' rule: `max |ours - reference| / max |reference|` (the error relative to the
/// tensor's largest magnitude). Returns that ratio.
pub fn rel_error(ours: &[f32], reference: &[f32]) -> f64 {
    assert_eq!(ours.len(), reference.len(), "length");
    let scale = reference.iter().fold(0.0f64, |m, &v| m.max(f64::from(v).abs()));
    let diff = ours
        .iter()
        .zip(reference)
        .fold(0.0f64, |m, (&a, &b)| m.max((f64::from(a) - f64::from(b)).abs()));
    if scale == 0.0 {
        diff
    } else {
        diff / scale
    }
}

/// The largest allowed `rel_error`.
pub const TOLERANCE: f64 = 1e-5;

/// Records the worst error per named group and fails at the end if any exceeds the tolerance.
#[derive(Default)]
pub struct Report {
    worst: BTreeMap<String, (f64, String)>,
}

impl Report {
    pub fn check(&mut self, group: &str, what: &str, ours: &[f32], reference: &[f32]) {
        let e = rel_error(ours, reference);
        let entry = self.worst.entry(group.to_string()).or_insert((0.0, String::new()));
        if e >= entry.0 {
            *entry = (e, what.to_string());
        }
    }

    /// Prints the table (visible with `--nocapture`) and asserts the tolerance.
    pub fn finish(self) {
        let mut failed = Vec::new();
        for (group, (e, what)) in &self.worst {
            eprintln!("{group:40} max rel error {e:.2e}  ({what})");
            if *e > TOLERANCE || e.is_nan() {
                failed.push(format!("{group}: {e:.2e} at {what}"));
            }
        }
        assert!(failed.is_empty(), "errors above {TOLERANCE:e}: {failed:#?}");
    }
}
