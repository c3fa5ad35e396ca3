//! FE (Activision's 8 KiB games, e.g. Robotank): two 4 KiB banks with no hotspot. The bank is
//! address line A13 of the CPU: code at $Dxxx (A13 clear) runs from the second bank of the
//! image, code at $Fxxx from the first. A subroutine call across banks is a JSR to the other
//! half of the address space. This is how the Stella core in ALE decodes it (modern Stella
//! watches stack accesses instead); every read goes through it, none through the window.

/// The image offset a read of the full 16-bit address `addr` returns.
pub fn image_offset(addr: u16) -> usize {
    (addr & 0x0fff) as usize + if addr & 0x2000 == 0 { 4096 } else { 0 }
}
