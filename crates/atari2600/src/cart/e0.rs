//! E0 (Parker Brothers): 8 KiB in eight 1 KiB slices. The window is four segments; the first
//! three show any slice, chosen by accessing $1FE0-$1FE7 (segment 0), $1FE8-$1FEF (segment 1)
//! or $1FF0-$1FF7 (segment 2), and the last always shows slice 7 (it holds the hotspots and
//! the vectors). Stella powers on and resets with slices 4, 5, 6 in the switchable segments.

/// First hotspot offset within the window.
pub const FIRST_HOTSPOT: u16 = 0x0fe0;

/// The slices of the four segments at power-on and after a reset.
pub const POWER_ON_SLICES: [usize; 4] = [4, 5, 6, 7];
pub const RESET_SLICES: [usize; 4] = POWER_ON_SLICES;

/// The (segment, slice) an access to `offset` selects, if it is a hotspot.
pub fn hotspot(offset: u16) -> Option<(usize, usize)> {
    match offset {
        0x0fe0..=0x0ff7 => Some((((offset - 0x0fe0) >> 3) as usize, (offset & 7) as usize)),
        _ => None,
    }
}
