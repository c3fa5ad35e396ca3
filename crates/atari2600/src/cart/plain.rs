//! 2K and 4K cartridges: plain ROM, no bank switching.

/// A 2 KiB ROM, mirrored twice in the 4 KiB window.
#[derive(Debug, Clone)]
pub struct Rom2K {
    image: Box<[u8; 2048]>,
}

impl Rom2K {
    pub fn new(image: &[u8]) -> Self {
        let mut rom = Box::new([0u8; 2048]);
        rom.copy_from_slice(&image[..2048]);
        Rom2K { image: rom }
    }

    #[inline(always)]
    pub fn peek(&self, addr: u16) -> u8 {
        self.image[(addr & 0x07ff) as usize]
    }
}

/// A 4 KiB ROM filling the window.
#[derive(Debug, Clone)]
pub struct Rom4K {
    image: Box<[u8; 4096]>,
}

impl Rom4K {
    pub fn new(image: &[u8]) -> Self {
        let mut rom = Box::new([0u8; 4096]);
        rom.copy_from_slice(&image[..4096]);
        Rom4K { image: rom }
    }

    #[inline(always)]
    pub fn peek(&self, addr: u16) -> u8 {
        self.image[(addr & 0x0fff) as usize]
    }
}
