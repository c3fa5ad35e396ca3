//! F8: 8 KiB in two 4 KiB banks, selected by accessing $1FF8 (bank 0) or $1FF9 (bank 1).

#[derive(Debug, Clone)]
pub struct F8 {
    image: Box<[u8; 8192]>,
    pub bank: usize,
    reset_bank: usize,
}

impl F8 {
    /// `swapped` images (two known ROMs) start in bank 0 instead of bank 1.
    pub fn new(image: &[u8], swapped: bool) -> Self {
        let mut rom = Box::new([0u8; 8192]);
        rom.copy_from_slice(&image[..8192]);
        let reset_bank = if swapped { 0 } else { 1 };
        // Stella's install() maps bank 1 before the first reset.
        F8 { image: rom, bank: 1, reset_bank }
    }

    pub fn reset(&mut self) {
        self.bank = self.reset_bank;
    }

    #[inline(always)]
    fn hotspot(&mut self, offset: u16) {
        match offset {
            0x0ff8 => self.bank = 0,
            0x0ff9 => self.bank = 1,
            _ => {}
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
