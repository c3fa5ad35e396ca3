//! 2K and 4K cartridges: plain ROM, no bank switching. A 2K image is mirrored in the upper
//! half of the 4 KiB window.

/// Address mask of the ROM within the window.
pub fn mask(size: usize) -> u16 {
    if size == 2048 {
        0x07ff
    } else {
        0x0fff
    }
}
