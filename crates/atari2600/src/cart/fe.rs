//! FE (Activision's 8 KiB games, e.g. Robotank): two 4 KiB banks with no hotspot. The bank is
//! address line A13 of the CPU: code at $Dxxx (A13 clear) runs from the second bank of the
//! image, code at $Fxxx from the first. A subroutine call across banks is a JSR to the other
//! half of the address space. This is how the Stella core in ALE decodes it (modern Stella
//! watches stack accesses instead). Every read is a plain ROM read: the window holds both
//! banks, where the read's address masked by [`WINDOW_MASK`] points.

/// The address bits that pick a byte: A0-A11 within the bank, A13 for the bank.
pub const WINDOW_MASK: u16 = 0x2fff;

/// The image offset a read of the full 16-bit address `addr` returns.
pub fn image_offset(addr: u16) -> usize {
    (addr & 0x0fff) as usize + if addr & 0x2000 == 0 { 4096 } else { 0 }
}

/// Lays both banks out in `window` at the offsets `addr & WINDOW_MASK` gives: the second bank
/// (A13 clear) at 0, the first (A13 set) at $2000. The 4 KiB between are never read.
pub fn fill_window(image: &[u8], window: &mut [u8]) {
    for base in [0x0000usize, 0x2000] {
        let image_base = image_offset(0x1000 | base as u16);
        window[base..base + 4096].copy_from_slice(&image[image_base..image_base + 4096]);
    }
}
