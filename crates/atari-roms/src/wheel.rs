//! Just enough of the ZIP format to take the ROMs out of an ale-py wheel.
//!
//! A wheel is a plain ZIP archive. We read its central directory (so that entries are found by
//! name without scanning the whole file) and inflate the few members we want with
//! `miniz_oxide`. Integrity is not the ZIP CRC's job here: every ROM taken out is checked
//! against ALE's MD5 afterwards, which is the check that matters.

use std::fmt;

/// One member of the archive, as its central directory describes it.
#[derive(Debug, Clone)]
pub struct Entry {
    pub name: String,
    method: u16,
    compressed_size: usize,
    size: usize,
    local_header: usize,
}

/// Why an archive could not be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ZipError(pub String);

impl fmt::Display for ZipError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

fn err<T>(msg: impl Into<String>) -> Result<T, ZipError> {
    Err(ZipError(msg.into()))
}

fn u16_at(b: &[u8], at: usize) -> Result<u16, ZipError> {
    match b.get(at..at + 2) {
        Some(s) => Ok(u16::from_le_bytes([s[0], s[1]])),
        None => err("archive ends inside a header"),
    }
}

fn u32_at(b: &[u8], at: usize) -> Result<u32, ZipError> {
    match b.get(at..at + 4) {
        Some(s) => Ok(u32::from_le_bytes([s[0], s[1], s[2], s[3]])),
        None => err("archive ends inside a header"),
    }
}

const EOCD_SIG: u32 = 0x0605_4b50;
const CENTRAL_SIG: u32 = 0x0201_4b50;
const LOCAL_SIG: u32 = 0x0403_4b50;

/// Lists the members of a ZIP archive held in memory.
pub fn entries(zip: &[u8]) -> Result<Vec<Entry>, ZipError> {
    // The end-of-central-directory record is 22 bytes plus a comment of at most 64 KiB.
    let min_start = zip.len().saturating_sub(22 + 0xFFFF);
    let eocd = (min_start..=zip.len().saturating_sub(22))
        .rev()
        .find(|&i| u32_at(zip, i) == Ok(EOCD_SIG))
        .ok_or_else(|| ZipError("not a ZIP archive (no end-of-central-directory record)".into()))?;
    let count = u16_at(zip, eocd + 10)? as usize;
    let mut at = u32_at(zip, eocd + 16)? as usize;
    let mut out = Vec::with_capacity(count);
    for _ in 0..count {
        if u32_at(zip, at)? != CENTRAL_SIG {
            return err("corrupt central directory");
        }
        let method = u16_at(zip, at + 10)?;
        let compressed_size = u32_at(zip, at + 20)? as usize;
        let size = u32_at(zip, at + 24)? as usize;
        let name_len = u16_at(zip, at + 28)? as usize;
        let extra_len = u16_at(zip, at + 30)? as usize;
        let comment_len = u16_at(zip, at + 32)? as usize;
        let local_header = u32_at(zip, at + 42)? as usize;
        let name = zip
            .get(at + 46..at + 46 + name_len)
            .ok_or_else(|| ZipError("archive ends inside a file name".into()))?;
        out.push(Entry {
            name: String::from_utf8_lossy(name).into_owned(),
            method,
            compressed_size,
            size,
            local_header,
        });
        at += 46 + name_len + extra_len + comment_len;
    }
    Ok(out)
}

/// Returns the uncompressed bytes of one member.
pub fn read(zip: &[u8], entry: &Entry) -> Result<Vec<u8>, ZipError> {
    let at = entry.local_header;
    if u32_at(zip, at)? != LOCAL_SIG {
        return err(format!("corrupt local header for {}", entry.name));
    }
    let start = at + 30 + u16_at(zip, at + 26)? as usize + u16_at(zip, at + 28)? as usize;
    let data = zip
        .get(start..start + entry.compressed_size)
        .ok_or_else(|| ZipError(format!("archive ends inside {}", entry.name)))?;
    let bytes = match entry.method {
        0 => data.to_vec(),
        8 => miniz_oxide::inflate::decompress_to_vec_with_limit(data, entry.size)
            .map_err(|e| ZipError(format!("cannot inflate {}: {e}", entry.name)))?,
        m => return err(format!("{} uses unsupported compression method {m}", entry.name)),
    };
    if bytes.len() != entry.size {
        return err(format!(
            "{} inflates to {} bytes, its header says {}",
            entry.name,
            bytes.len(),
            entry.size
        ));
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Builds a one-member archive by hand, stored or deflated.
    fn archive(name: &str, payload: &[u8], deflate: bool) -> Vec<u8> {
        let data = if deflate {
            miniz_oxide::deflate::compress_to_vec(payload, 6)
        } else {
            payload.to_vec()
        };
        let method: u16 = if deflate { 8 } else { 0 };
        let mut z = Vec::new();
        z.extend_from_slice(&LOCAL_SIG.to_le_bytes());
        z.extend_from_slice(&[20, 0, 0, 0]);
        z.extend_from_slice(&method.to_le_bytes());
        z.extend_from_slice(&[0; 8]); // time, date, crc
        z.extend_from_slice(&(data.len() as u32).to_le_bytes());
        z.extend_from_slice(&(payload.len() as u32).to_le_bytes());
        z.extend_from_slice(&(name.len() as u16).to_le_bytes());
        z.extend_from_slice(&0u16.to_le_bytes());
        z.extend_from_slice(name.as_bytes());
        z.extend_from_slice(&data);
        let central = z.len();
        z.extend_from_slice(&CENTRAL_SIG.to_le_bytes());
        z.extend_from_slice(&[20, 0, 20, 0, 0, 0]);
        z.extend_from_slice(&method.to_le_bytes());
        z.extend_from_slice(&[0; 8]);
        z.extend_from_slice(&(data.len() as u32).to_le_bytes());
        z.extend_from_slice(&(payload.len() as u32).to_le_bytes());
        z.extend_from_slice(&(name.len() as u16).to_le_bytes());
        z.extend_from_slice(&[0; 12]); // extra, comment, disk, attrs
        z.extend_from_slice(&0u32.to_le_bytes()); // local header offset
        z.extend_from_slice(name.as_bytes());
        let central_len = z.len() - central;
        z.extend_from_slice(&EOCD_SIG.to_le_bytes());
        z.extend_from_slice(&[0, 0, 0, 0, 1, 0, 1, 0]);
        z.extend_from_slice(&(central_len as u32).to_le_bytes());
        z.extend_from_slice(&(central as u32).to_le_bytes());
        z.extend_from_slice(&0u16.to_le_bytes());
        z
    }

    #[test]
    fn reads_stored_and_deflated_members() {
        let payload: Vec<u8> = (0..5000u32).map(|i| (i * 7 % 251) as u8).collect();
        for deflate in [false, true] {
            let z = archive("ale_py/roms/x.bin", &payload, deflate);
            let e = entries(&z).unwrap();
            assert_eq!(e.len(), 1);
            assert_eq!(e[0].name, "ale_py/roms/x.bin");
            assert_eq!(read(&z, &e[0]).unwrap(), payload);
        }
    }

    #[test]
    fn rejects_garbage_and_truncation() {
        assert!(entries(b"definitely not a zip file").is_err());
        assert!(entries(&[]).is_err());
        let z = archive("a.bin", &[1, 2, 3, 4], true);
        // Cut the member's data short but keep the directory: reading must fail, not panic.
        let e = entries(&z).unwrap();
        let mut cut = z.clone();
        cut.truncate(40);
        assert!(read(&cut, &e[0]).is_err());
        // Damaged deflate data is described in words, not as the decoder's debug dump.
        let payload = [9u8; 3000];
        let mut z = archive("ale_py/roms/x.bin", &payload, true);
        let start = 30 + "ale_py/roms/x.bin".len();
        z[start..start + 4].fill(0xFF);
        let e = entries(&z).unwrap();
        let msg = read(&z, &e[0]).unwrap_err().0;
        assert!(msg.starts_with("cannot inflate ale_py/roms/x.bin: "), "{msg}");
        assert!(!msg.contains("DecompressError") && !msg.contains('['), "{msg}");
    }
}
