//! F6: 16 KiB in four 4 KiB banks, selected by accessing $1FF6..$1FF9.

#[derive(Debug, Clone)]
pub struct F6 {
    image: Box<[u8; 16384]>,
    pub bank: usize,
}

impl F6 {
    pub fn new(image: &[u8]) -> Self {
        let mut rom = Box::new([0u8; 16384]);
        rom.copy_from_slice(&image[..16384]);
        // Stella 2.x's install() maps bank 0, and so does its reset().
        F6 { image: rom, bank: 0 }
    }

    pub fn reset(&mut self) {
        self.bank = 0;
    }

    #[inline(always)]
    fn hotspot(&mut self, offset: u16) {
        if (0x0ff6..=0x0ff9).contains(&offset) {
            self.bank = (offset - 0x0ff6) as usize;
        }
    }

    #[inline(always)]
    pub fn peek(&mut self, addr: u16) -> u8 {
        let offset = addr & 0x0fff;
        self.hotspot(offset);
        self.image[self.bank * 4096 + offset as usize]
    }

    pub fn poke(&mut self, addr: u16) {
        self.hotspot(addr & 0x0fff);
    }
}
