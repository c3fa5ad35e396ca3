//! F8: 8 KiB in two 4 KiB banks, selected by accessing $1FF8 (bank 0) or $1FF9 (bank 1).
//! Stella powers on in bank 1 and resets to bank 1 (bank 0 for two known mis-dumped images).

/// First hotspot offset within the window.
pub const FIRST_HOTSPOT: u16 = 0x0ff8;

/// The bank an access to `offset` selects, if it is a hotspot.
pub fn hotspot(offset: u16) -> Option<usize> {
    match offset {
        0x0ff8 => Some(0),
        0x0ff9 => Some(1),
        _ => None,
    }
}

/// The bank after a reset; `swapped` images start in bank 0.
pub fn reset_bank(swapped: bool) -> usize {
    if swapped {
        0
    } else {
        1
    }
}
