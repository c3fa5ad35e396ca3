//! F4: 32 KiB in eight 4 KiB banks, selected by accessing $1FF4..$1FFB.

#[derive(Debug, Clone)]
pub struct F4 {
    image: Box<[u8; 32768]>,
    pub bank: usize,
}

impl F4 {
    pub fn new(image: &[u8]) -> Self {
        let mut rom = Box::new([0u8; 32768]);
        rom.copy_from_slice(&image[..32768]);
        F4 { image: rom, bank: 0 }
    }

    pub fn reset(&mut self) {
        self.bank = 0;
    }

    #[inline(always)]
    fn hotspot(&mut self, offset: u16) {
        if (0x0ff4..=0x0ffb).contains(&offset) {
            self.bank = (offset - 0x0ff4) as usize;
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
