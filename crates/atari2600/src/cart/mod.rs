//! Cartridges: the ROM image, its bank-switching scheme, and detection as Stella 2.x does it.
//!
//! Each scheme's rules (hotspots, power-on bank, RAM ports) live in its own file. A cartridge
//! sees only the 4 KiB cartridge window of the bus (addresses with A12 set); bank switching
//! happens on reads *and* writes of the hotspots, exactly as Stella's `peek`/`poke` do it.

mod f4;
mod f6;
mod f8;
mod plain;
mod superchip;

use crate::random::Mt19937;

/// The most 4 KiB banks a supported scheme has (F4).
const MAX_BANKS: usize = 8;

/// The bank-switching schemes this emulator knows, named as Stella names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CartKind {
    K2,
    K4,
    F8,
    F8SC,
    F6,
    F6SC,
    F4,
    F4SC,
}

impl CartKind {
    pub fn name(self) -> &'static str {
        match self {
            CartKind::K2 => "2K",
            CartKind::K4 => "4K",
            CartKind::F8 => "F8",
            CartKind::F8SC => "F8SC",
            CartKind::F6 => "F6",
            CartKind::F6SC => "F6SC",
            CartKind::F4 => "F4",
            CartKind::F4SC => "F4SC",
        }
    }
}

/// Why a ROM image cannot be turned into a cartridge.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CartError {
    #[error("the ROM image is empty")]
    Empty,
    #[error(
        "a {size}-byte ROM is not a cartridge size this emulator supports (2K, 4K, 8K, 16K, 32K)"
    )]
    UnsupportedSize { size: usize },
    #[error("this {size}-byte ROM looks like a {scheme} cartridge, a bank-switching scheme this emulator does not support yet")]
    UnsupportedScheme { size: usize, scheme: &'static str },
}

/// Stella's `searchForBytes`: counts non-overlapping occurrences of `sig`, stopping early.
fn search_for_bytes(image: &[u8], sig: &[u8], min_hits: usize) -> bool {
    if sig.len() > image.len() {
        return false;
    }
    let mut count = 0;
    let mut i = 0;
    // Stella scans i < size - sigsize (one start position short of the last).
    while i < image.len() - sig.len() {
        if image[i..i + sig.len()] == *sig {
            count += 1;
            i += sig.len();
        }
        if count >= min_hits {
            break;
        }
        i += 1;
    }
    count >= min_hits
}

/// A SuperChip cartridge holds one repeated byte in the first 256 bytes of every 4K bank
/// (its RAM window, whose ROM contents are never visible).
fn is_probably_sc(image: &[u8]) -> bool {
    image.chunks(4096).all(|bank| bank[..256].iter().all(|&b| b == bank[0]))
}

fn is_probably_cv(image: &[u8]) -> bool {
    search_for_bytes(image, &[0x9d, 0xff, 0xf3], 1)
        || search_for_bytes(image, &[0x99, 0x00, 0xf4], 1)
}

fn is_probably_e0(image: &[u8]) -> bool {
    const SIGS: [[u8; 3]; 6] = [
        [0x8d, 0xe0, 0x1f],
        [0x8d, 0xe0, 0x5f],
        [0x8d, 0xe9, 0xff],
        [0xad, 0xe9, 0xff],
        [0xad, 0xed, 0xff],
        [0xad, 0xf3, 0xbf],
    ];
    SIGS.iter().any(|s| search_for_bytes(image, s, 1))
}

fn is_probably_3e(image: &[u8]) -> bool {
    search_for_bytes(image, &[0x85, 0x3e, 0xa9, 0x00], 1)
}

fn is_probably_3f(image: &[u8]) -> bool {
    search_for_bytes(image, &[0x85, 0x3f], 2)
}

fn is_probably_ua(image: &[u8]) -> bool {
    search_for_bytes(image, &[0x8d, 0x40, 0x02], 1)
}

fn is_probably_fe(image: &[u8]) -> bool {
    const SIGS: [[u8; 5]; 4] = [
        [0x20, 0x00, 0xd0, 0xc6, 0xc5],
        [0x20, 0xc3, 0xf8, 0xa5, 0x82],
        [0xd0, 0xfb, 0x20, 0x73, 0xfe],
        [0x20, 0x00, 0xf0, 0x84, 0xd6],
    ];
    SIGS.iter().any(|s| search_for_bytes(image, s, 1))
}

fn is_probably_e7(image: &[u8]) -> bool {
    let first = image[0x3800];
    if image[0x3800..0x3a00].iter().any(|&b| b != first) {
        return false;
    }
    image[0x3800 - 32..0x3800].iter().any(|&b| b != first)
        || image[0x3a00..0x3a00 + 32].iter().any(|&b| b != first)
}

/// Stella 2.x's `Cartridge::autodetectType`, limited to the schemes we implement; the others
/// are recognised and reported rather than mis-emulated.
pub fn detect(image: &[u8]) -> Result<CartKind, CartError> {
    let size = image.len();
    let unsupported = |scheme| Err(CartError::UnsupportedScheme { size, scheme });
    if size == 0 {
        return Err(CartError::Empty);
    }
    if size.is_multiple_of(8448) {
        return unsupported("AR (Supercharger)");
    }
    if size == 2048 || (size == 4096 && image[..2048] == image[2048..]) {
        return if is_probably_cv(image) { unsupported("CV") } else { Ok(CartKind::K2) };
    }
    match size {
        4096 => {
            if is_probably_cv(image) {
                unsupported("CV")
            } else {
                Ok(CartKind::K4)
            }
        }
        8192 => {
            if is_probably_sc(image) {
                Ok(CartKind::F8SC)
            } else if image[..4096] == image[4096..] {
                Ok(CartKind::K4)
            } else if is_probably_e0(image) {
                unsupported("E0")
            } else if is_probably_3e(image) {
                unsupported("3E")
            } else if is_probably_3f(image) {
                unsupported("3F")
            } else if is_probably_ua(image) {
                unsupported("UA")
            } else if is_probably_fe(image) {
                unsupported("FE")
            } else {
                Ok(CartKind::F8)
            }
        }
        10495 | 10496 | 10240 => unsupported("DPC"),
        12288 => unsupported("FASC"),
        16384 => {
            if is_probably_sc(image) {
                Ok(CartKind::F6SC)
            } else if is_probably_e7(image) {
                unsupported("E7")
            } else if is_probably_3e(image) {
                unsupported("3E")
            } else if is_probably_3f(image) {
                unsupported("3F")
            } else {
                Ok(CartKind::F6)
            }
        }
        32768 => {
            if is_probably_sc(image) {
                Ok(CartKind::F4SC)
            } else if is_probably_3e(image) {
                unsupported("3E")
            } else if is_probably_3f(image) {
                unsupported("3F")
            } else {
                Ok(CartKind::F4)
            }
        }
        _ => {
            if is_probably_3e(image) {
                unsupported("3E")
            } else if is_probably_3f(image) {
                unsupported("3F")
            } else {
                Err(CartError::UnsupportedSize { size })
            }
        }
    }
}

/// A cartridge plugged into the console.
///
/// Reads below the hotspots go straight to `window` (the path every opcode fetch takes); the
/// rest is decided by the scheme's own module.
#[derive(Debug, Clone)]
pub struct Cartridge {
    /// The ROM as up to eight 4 KiB banks (a 2K image is stored mirrored, as the window shows
    /// it), indexed with `bank & 7`.
    banks: [[u8; 4096]; MAX_BANKS],
    /// What a read of each offset below the hotspots returns: the current bank, with the
    /// SuperChip RAM over its read port. Kept up to date at every bank switch and RAM write,
    /// so that such a read is one load at a fixed place and one comparison.
    window: [u8; 4096],
    kind: CartKind,
    bank: usize,
    /// The end of the SuperChip RAM ports (0 without a SuperChip).
    ports_end: u16,
    /// The first hotspot offset: reads below it have no side effect.
    hotspots: u16,
    reset_bank: usize,
    ram: [u8; 128],
}

impl Cartridge {
    /// Builds the cartridge for a ROM image. `md5` selects Stella's two known "F8 swapped"
    /// images, which start in the opposite bank.
    pub fn new(image: &[u8], md5: &str) -> Result<Cartridge, CartError> {
        let kind = detect(image)?;
        let swapped =
            md5 == "bc24440b59092559a1ec26055fd1270e" || md5 == "75ee371ccfc4f43e7d9b8f24e1266b55";
        let (first_hotspot, reset_bank) = match kind {
            CartKind::K2 | CartKind::K4 => (0x1000, 0),
            CartKind::F8 => (f8::FIRST_HOTSPOT, f8::reset_bank(swapped)),
            CartKind::F8SC => (f8::FIRST_HOTSPOT, 1),
            CartKind::F6 | CartKind::F6SC => (f6::FIRST_HOTSPOT, 0),
            CartKind::F4 | CartKind::F4SC => (f4::FIRST_HOTSPOT, 0),
        };
        let superchip = matches!(kind, CartKind::F8SC | CartKind::F6SC | CartKind::F4SC);
        // Stella's install() maps bank 1 for F8 (of either kind) before the first reset.
        let initial = if matches!(kind, CartKind::F8 | CartKind::F8SC) { 1 } else { 0 };
        let mut banks = [[0u8; 4096]; MAX_BANKS];
        if kind == CartKind::K2 {
            banks[0] = plain::mirrored(image);
        } else {
            for (bank, b) in banks.iter_mut().zip(image.chunks_exact(4096)) {
                bank.copy_from_slice(b);
            }
        }
        let mut cart = Cartridge {
            window: [0; 4096],
            banks,
            kind,
            bank: initial,
            ports_end: if superchip { superchip::PORTS_END } else { 0 },
            hotspots: first_hotspot,
            reset_bank,
            ram: [0; 128],
        };
        cart.refresh_window();
        Ok(cart)
    }

    pub fn kind(&self) -> CartKind {
        self.kind
    }

    fn superchip(&self) -> bool {
        self.ports_end != 0
    }

    fn select(&mut self, bank: usize) {
        if bank != self.bank {
            self.bank = bank;
            self.refresh_window();
        }
    }

    /// Rebuilds `window` from the current bank and the RAM.
    fn refresh_window(&mut self) {
        self.window = self.banks[self.bank & (MAX_BANKS - 1)];
        if self.superchip() {
            self.window[superchip::READ_PORT..][..128].copy_from_slice(&self.ram);
        }
    }

    /// Console reset: select the power-on bank; SuperChip RAM is refilled from the system RNG.
    pub fn reset(&mut self, rng: &mut Mt19937) {
        if self.superchip() {
            for b in self.ram.iter_mut() {
                *b = rng.next_u32() as u8;
            }
        }
        self.bank = self.reset_bank;
        self.refresh_window();
    }

    fn hotspot(&mut self, offset: u16) {
        let bank = match self.kind {
            CartKind::K2 | CartKind::K4 => None,
            CartKind::F8 | CartKind::F8SC => f8::hotspot(offset),
            CartKind::F6 | CartKind::F6SC => f6::hotspot(offset),
            CartKind::F4 | CartKind::F4SC => f4::hotspot(offset),
        };
        if let Some(b) = bank {
            self.select(b);
        }
    }

    /// A read of the cartridge window (`addr & 0x1000` set).
    #[inline(always)]
    pub fn peek(&mut self, addr: u16) -> u8 {
        let offset = addr & 0x0fff;
        if offset < self.hotspots {
            return self.window[offset as usize];
        }
        self.peek_slow(offset)
    }

    /// The byte a read of `addr` returns, if that read is a plain ROM read (no hotspot, no RAM
    /// port): for looking at code without touching the machine.
    pub fn rom_byte(&self, addr: u16) -> Option<u8> {
        let offset = addr & 0x0fff;
        (addr & 0x1000 != 0 && (self.ports_end..self.hotspots).contains(&offset))
            .then(|| self.window[offset as usize])
    }

    /// A read of a hotspot: the bank switches first.
    #[cold]
    fn peek_slow(&mut self, offset: u16) -> u8 {
        self.hotspot(offset);
        self.window[offset as usize]
    }

    /// A write to the cartridge window: ROM ignores it, hotspots switch banks, and the
    /// SuperChip write port stores.
    pub fn poke(&mut self, addr: u16, value: u8) {
        let offset = addr & 0x0fff;
        if offset < self.ports_end {
            let (cell, write_port) = superchip::port(offset);
            if write_port {
                self.ram[cell] = value;
                self.window[superchip::READ_PORT + cell] = value;
            }
            return;
        }
        self.hotspot(offset);
    }

    /// The current bank (0 for unbanked cartridges).
    pub fn bank(&self) -> usize {
        self.bank
    }

    /// The SuperChip RAM (all zero for cartridges without one).
    pub fn ram(&self) -> &[u8; 128] {
        &self.ram
    }
}

// The ROM is not saved: only what changes (the bank, the SuperChip RAM).
impl crate::state::Persist for Cartridge {
    fn save(&self, out: &mut Vec<u8>) {
        self.bank.save(out);
        self.ram.save(out);
    }
    fn load(&mut self, input: &mut &[u8]) -> Result<(), crate::state::StateError> {
        self.bank.load(input)?;
        self.ram.load(input)?;
        self.refresh_window();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detects_by_size_and_content() {
        assert_eq!(detect(&[0xea; 2048]), Ok(CartKind::K2));
        let mut k4 = vec![0xea; 4096];
        k4[3000] = 1;
        assert_eq!(detect(&k4), Ok(CartKind::K4));
        // A 4K image made of two equal halves is a 2K cartridge.
        assert_eq!(detect(&[0xea; 4096]), Ok(CartKind::K2));
        let mut f8 = vec![0u8; 8192];
        f8[0] = 1; // breaks the SuperChip pattern
        f8[5000] = 2;
        assert_eq!(detect(&f8), Ok(CartKind::F8));
        let mut f8sc = vec![0xff; 8192];
        f8sc[300] = 1;
        f8sc[5000] = 2;
        assert_eq!(detect(&f8sc), Ok(CartKind::F8SC));
        let mut f6 = vec![0u8; 16384];
        f6[0] = 1;
        f6[0x3800] = 3;
        assert_eq!(detect(&f6), Ok(CartKind::F6));
        let mut f4 = vec![0u8; 32768];
        f4[0] = 1;
        assert_eq!(detect(&f4), Ok(CartKind::F4));
        assert!(matches!(detect(&[0; 3000]), Err(CartError::UnsupportedSize { .. })));
        assert!(matches!(detect(&[0; 10495]), Err(CartError::UnsupportedScheme { .. })));
        assert_eq!(detect(&[]), Err(CartError::Empty));
    }

    #[test]
    fn search_for_bytes_matches_stellas_scan() {
        // Stella never tests the very last start position.
        assert!(!search_for_bytes(&[0, 0, 0x85, 0x3f], &[0x85, 0x3f], 1));
        assert!(search_for_bytes(&[0, 0x85, 0x3f, 0], &[0x85, 0x3f], 1));
        // After a hit Stella skips the signature and one more byte, so back-to-back
        // signatures count once.
        assert!(!search_for_bytes(&[0x85, 0x3f, 0x85, 0x3f, 0], &[0x85, 0x3f], 2));
        assert!(search_for_bytes(&[0x85, 0x3f, 0, 0x85, 0x3f, 0], &[0x85, 0x3f], 2));
    }
}

#[cfg(test)]
mod bank_tests {
    use super::*;

    fn numbered_banks(banks: usize) -> Vec<u8> {
        let mut img = vec![0u8; banks * 4096];
        for (b, bank) in img.chunks_mut(4096).enumerate() {
            bank.fill(b as u8 + 1);
            bank[0] = 0xa0 + b as u8; // no SuperChip pattern
        }
        img
    }

    #[test]
    fn f8_switches_on_reads_and_writes() {
        let mut c = Cartridge::new(&numbered_banks(2), "").unwrap();
        assert_eq!(c.kind(), CartKind::F8);
        c.reset(&mut Mt19937::new(1));
        assert_eq!(c.peek(0x1100), 2);
        c.peek(0x1ff8);
        assert_eq!(c.peek(0x1100), 1);
        c.poke(0x1ff9, 0);
        assert_eq!(c.peek(0x1100), 2);
    }

    #[test]
    fn f6_and_f4_select_every_bank() {
        let mut c = Cartridge::new(&numbered_banks(4), "").unwrap();
        assert_eq!(c.kind(), CartKind::F6);
        for b in 0..4 {
            c.peek(0x1ff6 + b as u16);
            assert_eq!(c.bank(), b);
            assert_eq!(c.peek(0x1200), b as u8 + 1);
        }
        let mut c = Cartridge::new(&numbered_banks(8), "").unwrap();
        assert_eq!(c.kind(), CartKind::F4);
        for b in 0..8 {
            c.poke(0x1ff4 + b as u16, 0);
            assert_eq!(c.peek(0x1800), b as u8 + 1);
        }
    }

    #[test]
    fn superchip_ram_ports() {
        let mut img = vec![0xffu8; 8192];
        img[300] = 1;
        img[5000] = 2;
        let mut c = Cartridge::new(&img, "").unwrap();
        assert_eq!(c.kind(), CartKind::F8SC);
        c.reset(&mut Mt19937::new(1));
        c.poke(0x1005, 0x42);
        assert_eq!(c.peek(0x1085), 0x42);
        // Reading the write port gives the ROM underneath; writing the read port does nothing.
        assert_eq!(c.peek(0x1005), 0xff);
        c.poke(0x1085, 0x99);
        assert_eq!(c.peek(0x1085), 0x42);
    }

    #[test]
    fn superchip_ram_shows_in_every_bank_after_resets_and_loads() {
        use crate::state::Persist;
        let mut img = vec![0xffu8; 8192];
        img[300] = 1;
        img[5000] = 2;
        let mut c = Cartridge::new(&img, "").unwrap();
        c.reset(&mut Mt19937::new(1));
        c.poke(0x1005, 0x42);
        for hotspot in [0x1ff8, 0x1ff9, 0x1ff8] {
            c.peek(hotspot);
            assert_eq!(c.peek(0x1085), 0x42, "after {hotspot:04x}");
            assert_eq!(c.peek(0x1100), c.banks[c.bank()][0x100]);
        }
        let mut saved = Vec::new();
        c.save(&mut saved);
        // A reset refills the RAM, in the bank it was in as well.
        c.reset(&mut Mt19937::new(2));
        assert_eq!(c.peek(0x1085), c.ram()[5]);
        c.load(&mut saved.as_slice()).unwrap();
        assert_eq!(c.peek(0x1085), 0x42);
        assert_eq!(c.rom_byte(0x1085), None, "the RAM is not ROM");
    }

    #[test]
    fn two_k_is_mirrored() {
        let mut img = vec![0u8; 2048];
        img[0x10] = 7;
        let mut c = Cartridge::new(&img, "").unwrap();
        assert_eq!(c.peek(0x1010), 7);
        assert_eq!(c.peek(0x1810), 7);
    }
}
