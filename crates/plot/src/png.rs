//! PNG encoding (ISO/IEC 15948): 8-bit RGB, one IDAT, zlib via miniz_oxide; and decoding of
//! the same kind of file, so that what was written can be read back and checked.
//!
//! Each row gets the filter (None, Sub, Up, Average, Paeth) whose output has the smallest
//! sum of absolute values, the usual heuristic; for charts (flat areas and thin lines) it
//! makes files several times smaller than no filtering.

/// CRC-32 (ISO 3309, reflected, polynomial 0xEDB88320) as PNG chunks use it.
pub fn crc32(data: &[u8]) -> u32 {
    const TABLE: [u32; 256] = {
        let mut t = [0u32; 256];
        let mut n = 0;
        while n < 256 {
            let mut c = n as u32;
            let mut k = 0;
            while k < 8 {
                c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
                k += 1;
            }
            t[n] = c;
            n += 1;
        }
        t
    };
    !data.iter().fold(!0u32, |c, &b| TABLE[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8))
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], body: &[u8]) {
    out.extend_from_slice(&(body.len() as u32).to_be_bytes());
    let start = out.len();
    out.extend_from_slice(kind);
    out.extend_from_slice(body);
    let crc = crc32(&out[start..]);
    out.extend_from_slice(&crc.to_be_bytes());
}

fn paeth(a: u8, b: u8, c: u8) -> u8 {
    let p = a as i16 + b as i16 - c as i16;
    let (pa, pb, pc) = ((p - a as i16).abs(), (p - b as i16).abs(), (p - c as i16).abs());
    if pa <= pb && pa <= pc {
        a
    } else if pb <= pc {
        b
    } else {
        c
    }
}

/// Encodes `rgb` (`width * height * 3` bytes, rows top to bottom) as a PNG file.
pub fn encode_rgb(width: u32, height: u32, rgb: &[u8]) -> Vec<u8> {
    let stride = width as usize * 3;
    let mut raw = Vec::with_capacity((stride + 1) * height as usize);
    let zero = vec![0u8; stride];
    let mut candidate = vec![0u8; stride];
    let mut best = vec![0u8; stride];
    for y in 0..height as usize {
        let row = &rgb[y * stride..][..stride];
        let up = if y == 0 { &zero[..] } else { &rgb[(y - 1) * stride..][..stride] };
        let mut best_filter = 0u8;
        let mut best_cost = u64::MAX;
        for filter in 0..5u8 {
            for i in 0..stride {
                let a = if i >= 3 { row[i - 3] } else { 0 };
                let c = if i >= 3 { up[i - 3] } else { 0 };
                let b = up[i];
                let predicted = match filter {
                    0 => 0,
                    1 => a,
                    2 => b,
                    3 => ((a as u16 + b as u16) / 2) as u8,
                    _ => paeth(a, b, c),
                };
                candidate[i] = row[i].wrapping_sub(predicted);
            }
            let cost = candidate.iter().map(|&v| (v as i8).unsigned_abs() as u64).sum();
            if cost < best_cost {
                best_cost = cost;
                best_filter = filter;
                std::mem::swap(&mut best, &mut candidate);
            }
        }
        raw.push(best_filter);
        raw.extend_from_slice(&best);
    }

    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::with_capacity(13);
    ihdr.extend_from_slice(&width.to_be_bytes());
    ihdr.extend_from_slice(&height.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]); // 8-bit, truecolour, deflate, adaptive, no interlace
    chunk(&mut out, b"IHDR", &ihdr);
    chunk(&mut out, b"IDAT", &miniz_oxide::deflate::compress_to_vec_zlib(&raw, 6));
    chunk(&mut out, b"IEND", &[]);
    out
}

/// Decodes an 8-bit RGB, non-interlaced PNG (what `encode_rgb` writes, whatever its IDAT
/// chunks and row filters) into (width, height, pixels), checking the signature, the chunk
/// order and every chunk's CRC. Any other PNG, or a damaged one, is an error saying what is
/// wrong; no input makes it panic.
pub fn decode_rgb(data: &[u8]) -> Result<(u32, u32, Vec<u8>), String> {
    if data.get(..8) != Some(b"\x89PNG\r\n\x1a\n") {
        return Err("no PNG signature".into());
    }
    let (mut at, mut size, mut idat, mut ended) = (8, None, Vec::new(), false);
    while at < data.len() {
        let be32 =
            |i: usize| data.get(i..i + 4).map(|b| u32::from_be_bytes([b[0], b[1], b[2], b[3]]));
        let len = be32(at).ok_or("a chunk's length is cut off")? as usize;
        let end =
            at.checked_add(12 + len).filter(|&e| e <= data.len()).ok_or("a chunk is cut off")?;
        let (kind, body) = (&data[at + 4..at + 8], &data[at + 8..end - 4]);
        if be32(end - 4) != Some(crc32(&data[at + 4..end - 4])) {
            return Err(format!(
                "the CRC of chunk {} does not match",
                String::from_utf8_lossy(kind)
            ));
        }
        if ended {
            return Err("data after IEND".into());
        }
        match (kind, size) {
            (b"IHDR", None) => {
                if body.len() != 13 || body[8..] != [8, 2, 0, 0, 0] {
                    return Err("not an 8-bit RGB, non-interlaced image".into());
                }
                let (w, h) = (be32(at + 8).unwrap_or(0), be32(at + 12).unwrap_or(0));
                if w == 0 || h == 0 {
                    return Err("an image without pixels".into());
                }
                size = Some((w, h));
            }
            (_, None) => return Err("the first chunk is not IHDR".into()),
            (b"IHDR", Some(_)) => return Err("a second IHDR".into()),
            (b"IDAT", Some(_)) => idat.extend_from_slice(body),
            (b"IEND", Some(_)) => ended = true,
            _ => {}
        }
        at = end;
    }
    let (Some((w, h)), true) = (size, ended) else {
        return Err("no IEND chunk: the file is cut off".into());
    };
    let stride = w as usize * 3;
    let expected = (stride + 1)
        .checked_mul(h as usize)
        .ok_or_else(|| format!("{w}x{h} pixels are more than this machine can address"))?;
    let raw = miniz_oxide::inflate::decompress_to_vec_zlib_with_limit(&idat, expected)
        .map_err(|e| format!("the image data does not inflate: {e:?}"))?;
    if raw.len() != expected {
        return Err(format!(
            "{} bytes of image data where {w}x{h} pixels need {expected}",
            raw.len()
        ));
    }
    let mut out = vec![0u8; stride * h as usize];
    for (y, line) in raw.chunks_exact(stride + 1).enumerate() {
        let (filter, line) = (line[0], &line[1..]);
        let (done, rest) = out.split_at_mut(y * stride);
        let up = if y == 0 { None } else { Some(&done[(y - 1) * stride..]) };
        let row = &mut rest[..stride];
        for i in 0..stride {
            let a = if i >= 3 { row[i - 3] } else { 0 };
            let b = up.map_or(0, |u| u[i]);
            let c = if i >= 3 { up.map_or(0, |u| u[i - 3]) } else { 0 };
            let predicted = match filter {
                0 => 0,
                1 => a,
                2 => b,
                3 => ((a as u16 + b as u16) / 2) as u8,
                4 => paeth(a, b, c),
                f => return Err(format!("row {y} has the unknown filter {f}")),
            };
            row[i] = line[i].wrapping_add(predicted);
        }
    }
    Ok((w, h, out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_matches_the_check_value_and_a_known_chunk() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b"IEND"), 0xAE42_6082);
    }

    #[test]
    fn paeth_picks_the_nearest_neighbour() {
        assert_eq!(paeth(10, 20, 10), 20);
        assert_eq!(paeth(20, 10, 10), 20);
        assert_eq!(paeth(10, 10, 10), 10);
    }

    #[test]
    fn damaged_or_other_pngs_are_refused_with_the_reason() {
        let good = encode_rgb(3, 2, &[7; 18]);
        assert_eq!(decode_rgb(&good), Ok((3, 2, vec![7; 18])));
        let refused = |bytes: &[u8], reason: &str| {
            let e = decode_rgb(bytes).unwrap_err();
            assert!(e.contains(reason), "{e:?} should say {reason:?}");
        };
        refused(b"GIF89a", "signature");
        for cut in [9, 20, good.len() - 5] {
            refused(&good[..cut], "cut off");
        }
        let mut bad_crc = good.clone();
        bad_crc[30] ^= 1;
        refused(&bad_crc, "CRC");
        // A palette image: the same IHDR with colour type 3 (and its CRC made right).
        let mut palette = good.clone();
        palette[8 + 8 + 9] = 3;
        let crc = crc32(&palette[12..29]);
        palette[29..33].copy_from_slice(&crc.to_be_bytes());
        refused(&palette, "8-bit RGB");
        // Every truncation and every single-byte change is an error or a picture, never a panic.
        for cut in 0..good.len() {
            let _ = decode_rgb(&good[..cut]);
        }
        for i in 0..good.len() {
            let mut b = good.clone();
            b[i] = b[i].wrapping_add(0x55);
            let _ = decode_rgb(&b);
        }
        // The largest header there is (and its CRC made right) is refused, not an overflow.
        let mut huge = good.clone();
        huge[16..24].fill(0xff);
        let crc = crc32(&huge[12..29]);
        huge[29..33].copy_from_slice(&crc.to_be_bytes());
        assert!(decode_rgb(&huge).is_err());
    }
}
