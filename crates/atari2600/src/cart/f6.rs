//! F6: 16 KiB in four 4 KiB banks, selected by accessing $1FF6..$1FF9. Stella 2.x powers on
//! and resets to bank 0.

pub const FIRST_HOTSPOT: u16 = 0x0ff6;

pub fn hotspot(offset: u16) -> Option<usize> {
    (0x0ff6..=0x0ff9).contains(&offset).then(|| (offset - 0x0ff6) as usize)
}
