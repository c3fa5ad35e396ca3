//! TensorBoard event files, written directly: TFRecord framing (length, masked CRC-32C of the
//! length, the record, masked CRC-32C of the record) around `Event` protocol buffers
//! (`wall_time` = 1, `step` = 2, `file_version` = 3, `summary` = 5 with repeated `value` = 1,
//! each `tag` = 1 and `simple_value` = 2). That is all TensorBoard needs for scalar charts,
//! and it keeps the trainer free of a protobuf dependency.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::DqnError;

const CRC_TABLE: [u32; 256] = {
    let mut table = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 { 0x82F6_3B78 ^ (c >> 1) } else { c >> 1 };
            k += 1;
        }
        table[i] = c;
        i += 1;
    }
    table
};

/// CRC-32C (Castagnoli), as TFRecord uses.
pub fn crc32c(data: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in data {
        c = CRC_TABLE[((c ^ u32::from(b)) & 0xFF) as usize] ^ (c >> 8);
    }
    !c
}

/// TFRecord's masking, so that a CRC of data that holds CRCs stays informative.
pub fn masked_crc(data: &[u8]) -> u32 {
    let c = crc32c(data);
    c.rotate_right(15).wrapping_add(0xA282_EAD8)
}

fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// One event: a wall time, a step and either the file version or scalar values.
fn encode_event(
    out: &mut Vec<u8>,
    wall_time: f64,
    step: i64,
    version: Option<&str>,
    scalars: &[(&str, f32)],
) {
    out.clear();
    out.push(0x09); // field 1, 64-bit
    out.extend_from_slice(&wall_time.to_le_bytes());
    out.push(0x10); // field 2, varint
    varint(out, step as u64);
    if let Some(v) = version {
        out.push(0x1A); // field 3, bytes
        varint(out, v.len() as u64);
        out.extend_from_slice(v.as_bytes());
    }
    if !scalars.is_empty() {
        let value_len = |tag: &str| 1 + varint_len(tag.len() as u64) + tag.len() + 5;
        let summary_len: usize =
            scalars.iter().map(|(t, _)| 1 + varint_len(value_len(t) as u64) + value_len(t)).sum();
        out.push(0x2A); // field 5, bytes: Summary
        varint(out, summary_len as u64);
        for (tag, v) in scalars {
            out.push(0x0A); // Summary.value, bytes
            varint(out, value_len(tag) as u64);
            out.push(0x0A); // Value.tag
            varint(out, tag.len() as u64);
            out.extend_from_slice(tag.as_bytes());
            out.push(0x15); // Value.simple_value, 32-bit
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
}

fn varint_len(v: u64) -> usize {
    (64 - v.max(1).leading_zeros() as usize).div_ceil(7)
}

/// Appends events to one `events.out.tfevents.<time>.<host>` file.
pub struct EventWriter {
    path: PathBuf,
    file: BufWriter<File>,
    record: Vec<u8>,
    framed: Vec<u8>,
}

impl EventWriter {
    /// Creates `dir/events.out.tfevents.<unix time>.<host>` with its version record.
    pub fn create(dir: &Path, wall_time: f64) -> Result<EventWriter, DqnError> {
        let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
            .ok()
            .map(|h| h.trim().to_string())
            .filter(|h| !h.is_empty() && !h.contains('/'))
            .unwrap_or_else(|| "localhost".into());
        let path = dir.join(format!("events.out.tfevents.{}.{host}", wall_time as u64));
        let file = File::create(&path).map_err(DqnError::io(&path))?;
        let mut w = EventWriter {
            path,
            file: BufWriter::new(file),
            record: Vec::new(),
            framed: Vec::new(),
        };
        encode_event(&mut w.record, wall_time, 0, Some("brain.Event:2"), &[]);
        w.write_record()?;
        Ok(w)
    }

    /// Opens an existing file to be continued after its first `len` bytes (what a checkpoint
    /// recorded), once [`EventWriter::cut`] has dropped the rest.
    pub fn resume(path: &Path, len: u64) -> Result<EventWriter, DqnError> {
        let file = open_for_append(path, len)?;
        Ok(EventWriter {
            path: path.to_path_buf(),
            file: BufWriter::new(file),
            record: Vec::new(),
            framed: Vec::new(),
        })
    }

    /// Drops what follows the first `len` bytes; later events are appended from there.
    pub fn cut(&mut self, len: u64) -> Result<(), DqnError> {
        cut_for_append(self.file.get_mut(), &self.path, len)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Scalars at one step, as one event.
    pub fn scalars(
        &mut self,
        wall_time: f64,
        step: u64,
        values: &[(&str, f32)],
    ) -> Result<(), DqnError> {
        encode_event(&mut self.record, wall_time, step as i64, None, values);
        self.write_record()
    }

    fn write_record(&mut self) -> Result<(), DqnError> {
        let len = (self.record.len() as u64).to_le_bytes();
        self.framed.clear();
        self.framed.extend_from_slice(&len);
        self.framed.extend_from_slice(&masked_crc(&len).to_le_bytes());
        self.framed.extend_from_slice(&self.record);
        self.framed.extend_from_slice(&masked_crc(&self.record).to_le_bytes());
        self.file.write_all(&self.framed).map_err(DqnError::io(&self.path))
    }

    /// Hands what is buffered to the OS, so that TensorBoard sees it (no fsync).
    pub fn flush(&mut self) -> Result<(), DqnError> {
        self.file.flush().map_err(DqnError::io(&self.path))
    }

    /// Flushes and syncs; returns the file's length.
    pub fn sync(&mut self) -> Result<u64, DqnError> {
        self.file.flush().map_err(DqnError::io(&self.path))?;
        let f = self.file.get_ref();
        f.sync_data().map_err(DqnError::io(&self.path))?;
        Ok(f.metadata().map_err(DqnError::io(&self.path))?.len())
    }
}

/// Opens `path` for appending after its first `len` bytes, cutting what a run wrote after its
/// last checkpoint.
/// Opens `path` for writing at `len`, checking that it is at least that long, without changing
/// it yet: a resume writes nothing before all its checks have passed ([`cut_for_append`] does).
pub(crate) fn open_for_append(path: &Path, len: u64) -> Result<File, DqnError> {
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .map_err(DqnError::io(path))?;
    let actual = file.metadata().map_err(DqnError::io(path))?.len();
    if actual < len {
        return Err(DqnError::Checkpoint {
            path: path.to_path_buf(),
            message: format!("is {actual} bytes, shorter than the {len} the checkpoint recorded"),
        });
    }
    Ok(file)
}

/// Cuts a file from [`open_for_append`] to `len` (dropping what was written after the
/// checkpoint) and moves to its end.
pub(crate) fn cut_for_append(file: &mut File, path: &Path, len: u64) -> Result<(), DqnError> {
    use std::io::Seek;
    file.set_len(len).map_err(DqnError::io(path))?;
    file.seek(std::io::SeekFrom::End(0)).map(|_| ()).map_err(DqnError::io(path))
}

/// One event read back: wall time, step, and its scalars.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    pub wall_time: f64,
    pub step: i64,
    pub file_version: Option<String>,
    pub scalars: Vec<(String, f32)>,
}

/// Reads an event file, checking every length and CRC.
pub fn read_events(path: &Path) -> Result<Vec<Event>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut events = Vec::new();
    let mut at = 0;
    while at < bytes.len() {
        let head = bytes.get(at..at + 12).ok_or("truncated record header")?;
        let len = u64::from_le_bytes(head[..8].try_into().expect("8")) as usize;
        if masked_crc(&head[..8]) != u32::from_le_bytes(head[8..12].try_into().expect("4")) {
            return Err(format!("bad length CRC at byte {at}"));
        }
        let data = bytes.get(at + 12..at + 12 + len).ok_or("truncated record")?;
        let crc = bytes.get(at + 12 + len..at + 16 + len).ok_or("truncated record CRC")?;
        if masked_crc(data) != u32::from_le_bytes(crc.try_into().expect("4")) {
            return Err(format!("bad data CRC at byte {at}"));
        }
        events.push(decode_event(data)?);
        at += 16 + len;
    }
    Ok(events)
}

fn read_varint(data: &[u8], at: &mut usize) -> Result<u64, String> {
    let mut v = 0u64;
    for shift in (0..64).step_by(7) {
        let b = *data.get(*at).ok_or("truncated varint")?;
        *at += 1;
        v |= u64::from(b & 0x7F) << shift;
        if b & 0x80 == 0 {
            return Ok(v);
        }
    }
    Err("varint too long".into())
}

/// Calls `f(field, wire type, payload)` for each field of a message.
fn fields(data: &[u8], mut f: impl FnMut(u64, &[u8]) -> Result<(), String>) -> Result<(), String> {
    let mut at = 0;
    while at < data.len() {
        let key = read_varint(data, &mut at)?;
        let payload = match key & 7 {
            0 => {
                let start = at;
                read_varint(data, &mut at)?;
                &data[start..at]
            }
            1 => {
                at += 8;
                data.get(at - 8..at).ok_or("truncated fixed64")?
            }
            2 => {
                let n = read_varint(data, &mut at)? as usize;
                at += n;
                data.get(at - n..at).ok_or("truncated bytes")?
            }
            5 => {
                at += 4;
                data.get(at - 4..at).ok_or("truncated fixed32")?
            }
            w => return Err(format!("unsupported wire type {w}")),
        };
        f(key >> 3, payload)?;
    }
    Ok(())
}

fn decode_event(data: &[u8]) -> Result<Event, String> {
    let mut e = Event { wall_time: 0.0, step: 0, file_version: None, scalars: Vec::new() };
    fields(data, |field, p| {
        match field {
            1 => e.wall_time = f64::from_le_bytes(p.try_into().map_err(|_| "wall_time")?),
            2 => e.step = read_varint(p, &mut 0)? as i64,
            3 => e.file_version = Some(String::from_utf8_lossy(p).into_owned()),
            5 => fields(p, |field, value| {
                if field == 1 {
                    let (mut tag, mut v) = (String::new(), 0f32);
                    fields(value, |field, x| {
                        match field {
                            1 => tag = String::from_utf8_lossy(x).into_owned(),
                            2 => v = f32::from_le_bytes(x.try_into().map_err(|_| "simple_value")?),
                            _ => {}
                        }
                        Ok(())
                    })?;
                    e.scalars.push((tag, v));
                }
                Ok(())
            })?,
            _ => {}
        }
        Ok(())
    })?;
    Ok(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32c_matches_the_published_check_value() {
        assert_eq!(crc32c(b"123456789"), 0xE306_9283);
    }

    #[test]
    fn events_read_back_with_their_scalars() {
        let dir = tempfile::tempdir().unwrap();
        let mut w = EventWriter::create(dir.path(), 1_700_000_000.5).unwrap();
        w.scalars(1.7e9, 300, &[("charts/episodic_return", 12.5), ("charts/epsilon", 0.25)])
            .unwrap();
        w.scalars(1.7e9 + 1.0, 1 << 40, &[("losses/td_loss", -0.125)]).unwrap();
        let len = w.sync().unwrap();
        let path = w.path().to_path_buf();
        assert!(path
            .file_name()
            .unwrap()
            .to_str()
            .unwrap()
            .starts_with("events.out.tfevents.1700000000."));
        let events = read_events(&path).unwrap();
        assert_eq!(events.len(), 3);
        assert_eq!(events[0].file_version.as_deref(), Some("brain.Event:2"));
        assert_eq!(events[1].step, 300);
        assert_eq!(
            events[1].scalars,
            vec![("charts/episodic_return".into(), 12.5), ("charts/epsilon".into(), 0.25)]
        );
        assert_eq!(events[2].step, 1 << 40);
        assert_eq!(events[2].scalars, vec![("losses/td_loss".into(), -0.125)]);
        // Resuming after the second record drops the third.
        let second_end = len - {
            let mut r = Vec::new();
            encode_event(&mut r, 1.7e9 + 1.0, 1 << 40, None, &[("losses/td_loss", -0.125)]);
            r.len() as u64 + 16
        };
        let mut w = EventWriter::resume(&path, second_end).unwrap();
        w.cut(second_end).unwrap();
        w.scalars(5.0, 7, &[("a", 1.0)]).unwrap();
        w.sync().unwrap();
        let events = read_events(&path).unwrap();
        assert_eq!(events.len(), 3);
        assert_eq!(events[2].step, 7);
        // A flipped byte is caught.
        let mut bytes = std::fs::read(&path).unwrap();
        bytes[20] ^= 1;
        std::fs::write(&path, bytes).unwrap();
        assert!(read_events(&path).unwrap_err().contains("CRC"));
    }
}
