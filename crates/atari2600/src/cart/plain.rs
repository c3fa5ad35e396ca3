//! 2K and 4K cartridges: plain ROM, no bank switching. A 2K image appears twice in the 4 KiB
//! window (A11 is not decoded).

/// The 4 KiB window of a 2K cartridge.
pub fn mirrored(image: &[u8]) -> [u8; 4096] {
    let mut window = [0u8; 4096];
    window[..2048].copy_from_slice(&image[..2048]);
    window[2048..].copy_from_slice(&image[..2048]);
    window
}
