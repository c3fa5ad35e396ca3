//! F4: 32 KiB in eight 4 KiB banks, selected by accessing $1FF4..$1FFB. Stella 2.x powers on
//! and resets to bank 0.

pub const FIRST_HOTSPOT: u16 = 0x0ff4;

pub fn hotspot(offset: u16) -> Option<usize> {
    (0x0ff4..=0x0ffb).contains(&offset).then(|| (offset - 0x0ff4) as usize)
}
