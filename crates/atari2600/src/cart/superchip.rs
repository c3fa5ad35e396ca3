//! SuperChip variants of F8, F6 and F4: 128 bytes of cartridge RAM, written at $1000-$107F
//! and read at $1080-$10FF, on top of the usual bank switching.
//!
//! As in Stella, reading the write port returns the ROM byte underneath (the RAM is not
//! driven), and writing the read port does nothing but check the hotspots.

use super::CartKind;
use crate::random::Mt19937;

#[derive(Debug, Clone)]
pub struct SuperChip {
    image: Vec<u8>,
    ram: [u8; 128],
    pub bank: usize,
    kind: CartKind,
}

impl SuperChip {
    pub fn new(image: &[u8], kind: CartKind) -> Self {
        // Stella installs bank 1 for F8SC and bank 0 for F6SC/F4SC before the first reset.
        let bank = if kind == CartKind::F8SC { 1 } else { 0 };
        SuperChip { image: image.to_vec(), ram: [0; 128], bank, kind }
    }

    pub fn kind(&self) -> CartKind {
        self.kind
    }

    pub fn reset(&mut self, rng: &mut Mt19937) {
        for b in self.ram.iter_mut() {
            *b = rng.next_u32() as u8;
        }
        self.bank = if self.kind == CartKind::F8SC { 1 } else { 0 };
    }

    #[inline(always)]
    fn hotspot(&mut self, offset: u16) {
        match self.kind {
            CartKind::F8SC => match offset {
                0x0ff8 => self.bank = 0,
                0x0ff9 => self.bank = 1,
                _ => {}
            },
            CartKind::F6SC => {
                if (0x0ff6..=0x0ff9).contains(&offset) {
                    self.bank = (offset - 0x0ff6) as usize;
                }
            }
            _ => {
                if (0x0ff4..=0x0ffb).contains(&offset) {
                    self.bank = (offset - 0x0ff4) as usize;
                }
            }
        }
    }

    #[inline(always)]
    pub fn peek(&mut self, addr: u16) -> u8 {
        let offset = addr & 0x0fff;
        if (0x0080..0x0100).contains(&offset) {
            return self.ram[(offset & 0x7f) as usize];
        }
        self.hotspot(offset);
        self.image[self.bank * 4096 + offset as usize]
    }

    pub fn poke(&mut self, addr: u16, value: u8) {
        let offset = addr & 0x0fff;
        if offset < 0x0080 {
            self.ram[offset as usize] = value;
            return;
        }
        self.hotspot(offset);
    }

    pub fn ram(&self) -> &[u8; 128] {
        &self.ram
    }
}
