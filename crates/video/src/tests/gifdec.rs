//! A test-only GIF89a decoder: parses every block, decodes LZW, and composites frames the
//! way a viewer does (transparency, "do not dispose"), so tests compare what is shown.

pub type R<T> = Result<T, String>;

pub struct Gif {
    pub width: usize,
    pub height: usize,
    pub loops_forever: bool,
    /// Composited RGB of every frame, and its delay in hundredths of a second.
    pub frames: Vec<Vec<u8>>,
    pub delays: Vec<u16>,
    /// How many frames carried a local colour table.
    pub local_tables: usize,
}

pub fn decode(data: &[u8]) -> R<Gif> {
    if data.len() < 13 || &data[..6] != b"GIF89a" {
        return Err("not a GIF89a file".into());
    }
    let width = u16::from_le_bytes([data[6], data[7]]) as usize;
    let height = u16::from_le_bytes([data[8], data[9]]) as usize;
    let packed = data[10];
    let mut at = 13;
    let mut global = Vec::new();
    if packed & 0x80 != 0 {
        let n = 2usize << (packed & 7);
        global = data.get(at..at + 3 * n).ok_or("truncated global table")?.to_vec();
        at += 3 * n;
    }
    let mut canvas = vec![0u8; width * height * 3];
    let mut gif = Gif {
        width,
        height,
        loops_forever: false,
        frames: Vec::new(),
        delays: Vec::new(),
        local_tables: 0,
    };
    let mut pending: Option<(u8, Option<u8>, u16)> = None; // disposal, transparent, delay
    loop {
        let byte = *data.get(at).ok_or("missing trailer")?;
        at += 1;
        match byte {
            0x3B => break,
            0x21 => {
                let label = data[at];
                at += 1;
                let blocks = sub_blocks(data, &mut at)?;
                match label {
                    0xF9 => {
                        let b = blocks.first().ok_or("empty graphic control extension")?;
                        if b.len() != 4 {
                            return Err("graphic control extension of wrong size".into());
                        }
                        let disposal = (b[0] >> 2) & 7;
                        let transparent = (b[0] & 1 == 1).then_some(b[3]);
                        pending = Some((disposal, transparent, u16::from_le_bytes([b[1], b[2]])));
                    }
                    0xFF => {
                        let id = blocks.first().ok_or("empty application extension")?;
                        if id == b"NETSCAPE2.0" {
                            let sub = blocks.get(1).ok_or("NETSCAPE2.0 without data")?;
                            gif.loops_forever = sub.len() == 3 && sub[0] == 1 && sub[1..] == [0, 0];
                        }
                    }
                    _ => {}
                }
            }
            0x2C => {
                let d = data.get(at..at + 9).ok_or("truncated image descriptor")?;
                at += 9;
                let field = |i: usize| u16::from_le_bytes([d[i], d[i + 1]]) as usize;
                let (x0, y0, w, h) = (field(0), field(2), field(4), field(6));
                if x0 + w > width || y0 + h > height {
                    return Err("image outside the logical screen".into());
                }
                if d[8] & 0x40 != 0 {
                    return Err("interlaced images are not expected".into());
                }
                let table = if d[8] & 0x80 != 0 {
                    let n = 2usize << (d[8] & 7);
                    let t = data.get(at..at + 3 * n).ok_or("truncated local table")?.to_vec();
                    at += 3 * n;
                    gif.local_tables += 1;
                    t
                } else {
                    global.clone()
                };
                let min_code = data[at];
                at += 1;
                let lzw: Vec<u8> = sub_blocks(data, &mut at)?.concat();
                let indices = lzw_decode(&lzw, min_code)?;
                if indices.len() != w * h {
                    return Err(format!("image has {} of {} pixels", indices.len(), w * h));
                }
                let (disposal, transparent, delay) = pending.take().unwrap_or((0, None, 0));
                if disposal > 1 {
                    return Err(format!("disposal method {disposal} is not expected"));
                }
                for (k, &idx) in indices.iter().enumerate() {
                    if Some(idx) == transparent {
                        continue;
                    }
                    let c = table
                        .get(idx as usize * 3..idx as usize * 3 + 3)
                        .ok_or("index past table")?;
                    let p = ((y0 + k / w) * width + x0 + k % w) * 3;
                    canvas[p..p + 3].copy_from_slice(c);
                }
                gif.frames.push(canvas.clone());
                gif.delays.push(delay);
            }
            b => return Err(format!("unexpected block {b:#x} at byte {}", at - 1)),
        }
    }
    if at != data.len() {
        return Err("bytes after the trailer".into());
    }
    Ok(gif)
}

fn sub_blocks<'a>(data: &'a [u8], at: &mut usize) -> R<Vec<&'a [u8]>> {
    let mut out = Vec::new();
    loop {
        let n = *data.get(*at).ok_or("truncated sub-blocks")? as usize;
        *at += 1;
        if n == 0 {
            return Ok(out);
        }
        out.push(data.get(*at..*at + n).ok_or("truncated sub-block")?);
        *at += n;
    }
}

pub fn lzw_decode(data: &[u8], min_code: u8) -> R<Vec<u8>> {
    let clear = 1usize << min_code;
    let eoi = clear + 1;
    let mut width = min_code as usize + 1;
    let mut dict: Vec<Vec<u8>> = (0..clear).map(|i| vec![i as u8]).collect();
    dict.push(Vec::new());
    dict.push(Vec::new());
    let mut prev: Option<usize> = None;
    let mut out = Vec::new();
    let mut bitpos = 0usize;
    loop {
        if bitpos + width > data.len() * 8 {
            return Err("LZW data ended without an end code".into());
        }
        let mut code = 0usize;
        for k in 0..width {
            let bit = (data[(bitpos + k) / 8] >> ((bitpos + k) % 8)) & 1;
            code |= (bit as usize) << k;
        }
        bitpos += width;
        if code == clear {
            dict.truncate(eoi + 1);
            width = min_code as usize + 1;
            prev = None;
            continue;
        }
        if code == eoi {
            break;
        }
        let entry = match prev {
            None => dict.get(code).ok_or("first code after clear is not a literal")?.clone(),
            Some(p) => {
                let entry = if code < dict.len() {
                    dict[code].clone()
                } else if code == dict.len() {
                    let mut e = dict[p].clone();
                    e.push(dict[p][0]);
                    e
                } else {
                    return Err(format!("code {code} beyond the table of {}", dict.len()));
                };
                if dict.len() < 4096 {
                    let mut new = dict[p].clone();
                    new.push(entry[0]);
                    dict.push(new);
                    if dict.len() == 1 << width && width < 12 {
                        width += 1;
                    }
                }
                entry
            }
        };
        out.extend_from_slice(&entry);
        prev = Some(code);
    }
    if data.len() > bitpos.div_ceil(8) {
        return Err("bytes after the LZW end code".into());
    }
    Ok(out)
}
