//! Cartridges: the ROM image, its bank-switching scheme, and detection as Stella 2.x does it.
//!
//! Each scheme's rules (hotspots, power-on bank, RAM ports) live in its own file. A cartridge
//! sees only the 4 KiB cartridge window of the bus (addresses with A12 set); bank switching
//! happens on reads *and* writes of the hotspots, exactly as Stella's `peek`/`poke` do it.

mod dpc;
mod e0;
mod f4;
mod f6;
mod f8;
mod fe;
mod plain;
mod superchip;

use crate::random::Mt19937;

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
    E0,
    FE,
    DPC,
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
            CartKind::E0 => "E0",
            CartKind::FE => "FE",
            CartKind::DPC => "DPC",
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
                Ok(CartKind::E0)
            } else if is_probably_3e(image) {
                unsupported("3E")
            } else if is_probably_3f(image) {
                unsupported("3F")
            } else if is_probably_ua(image) {
                unsupported("UA")
            } else if is_probably_fe(image) {
                Ok(CartKind::FE)
            } else {
                Ok(CartKind::F8)
            }
        }
        10495 | 10496 | 10240 => Ok(CartKind::DPC),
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

/// The window's length: FE's two banks sit at the offsets `addr & 0x2fff` gives (see
/// [`fe::fill_window`]); every other scheme uses only the first 4 KiB. One byte more, so that
/// a 4-byte load of code at FE's last offset stays inside (see [`Cartridge::window_word`]).
const WINDOW_LEN: usize = 0x3000 + 1;

/// A cartridge plugged into the console.
///
/// The CPU sees a 4 KiB window made of four 1 KiB slices of the ROM image: a 4 KiB bank is
/// four consecutive slices, and segmented schemes (E0) choose each slice on its own. Reads
/// inside `fast` have no side effect and go straight to `window` (the path every opcode fetch
/// takes); everything else is decided by the scheme's own module, as Stella's page table sends
/// it to the cartridge's `peek`/`poke`.
#[derive(Debug, Clone)]
pub struct Cartridge {
    /// The program ROM (a 2K image is stored mirrored to 4K, as the window shows it).
    image: Vec<u8>,
    /// What a read of each window offset returns when it has no side effect: the current
    /// slices, with the SuperChip RAM over its read port. Kept up to date at every switch and
    /// RAM write, so that such a read is one load at a fixed place.
    window: [u8; WINDOW_LEN],
    /// The image offset of each 1 KiB slice of the window.
    slices: [usize; 4],
    kind: CartKind,
    /// The current 4 KiB bank (the bank of slice 0 for segmented schemes).
    bank: usize,
    /// Window offsets whose reads have no side effect.
    fast: std::ops::Range<u16>,
    /// `fast.end` when `fast` starts at 0, else 0: the bound of the one comparison a read
    /// makes before it goes straight to `window` (checking both bounds of `fast`, loaded from
    /// memory at every opcode and operand fetch, made frames 7-10% slower). DPC's window
    /// (which starts above its registers) is read through `peek_slow`, and so is FE's when
    /// the CPU does not run through [`Cartridge::peek_fe`].
    fast_end: u16,
    /// `fast_end - 2` (or 0): an instruction starting below it has all three code bytes in
    /// `fast` (see [`Cartridge::code_word`]).
    code_end: u16,
    /// The end of the SuperChip RAM ports (0 without a SuperChip).
    ports_end: u16,
    reset_bank: usize,
    ram: [u8; 128],
    /// DPC's coprocessor (idle for every other scheme).
    dpc: dpc::Dpc,
}

impl Cartridge {
    /// Builds the cartridge for a ROM image. `md5` selects Stella's two known "F8 swapped"
    /// images, which start in the opposite bank.
    pub fn new(image: &[u8], md5: &str) -> Result<Cartridge, CartError> {
        let kind = detect(image)?;
        let swapped =
            md5 == "bc24440b59092559a1ec26055fd1270e" || md5 == "75ee371ccfc4f43e7d9b8f24e1266b55";
        let (fast, reset_bank) = match kind {
            CartKind::K2 | CartKind::K4 => (0..0x1000, 0),
            CartKind::F8 => (0..f8::FIRST_HOTSPOT, f8::reset_bank(swapped)),
            CartKind::F8SC => (0..f8::FIRST_HOTSPOT, 1),
            CartKind::F6 | CartKind::F6SC => (0..f6::FIRST_HOTSPOT, 0),
            CartKind::F4 | CartKind::F4SC => (0..f4::FIRST_HOTSPOT, 0),
            CartKind::E0 => (0..e0::FIRST_HOTSPOT, 0),
            CartKind::FE => (0..0, 0),
            CartKind::DPC => (dpc::FAST, dpc::RESET_BANK),
        };
        let superchip = matches!(kind, CartKind::F8SC | CartKind::F6SC | CartKind::F4SC);
        // Stella's install() maps bank 1 for F8 (of either kind) and DPC before the first
        // reset.
        let initial = match kind {
            CartKind::F8 | CartKind::F8SC | CartKind::DPC => 1,
            _ => 0,
        };
        let program = match kind {
            CartKind::K2 => plain::mirrored(image).to_vec(),
            CartKind::DPC => image[..dpc::PROGRAM_SIZE].to_vec(),
            _ => image.to_vec(),
        };
        let mut cart = Cartridge {
            window: [0; WINDOW_LEN],
            image: program,
            slices: [0; 4],
            kind,
            bank: initial,
            fast_end: if fast.start == 0 { fast.end } else { 0 },
            code_end: if fast.start == 0 { fast.end.saturating_sub(2) } else { 0 },
            fast,
            ports_end: if superchip { superchip::PORTS_END } else { 0 },
            reset_bank,
            ram: [0; 128],
            dpc: if kind == CartKind::DPC { dpc::Dpc::new(image) } else { dpc::Dpc::default() },
        };
        cart.map_bank(initial);
        if kind == CartKind::E0 {
            cart.slices = e0::POWER_ON_SLICES.map(|s| s * 1024);
        }
        cart.refresh_window();
        Ok(cart)
    }

    pub fn kind(&self) -> CartKind {
        self.kind
    }

    fn superchip(&self) -> bool {
        self.ports_end != 0
    }

    /// Points the four slices at 4 KiB bank `bank`.
    fn map_bank(&mut self, bank: usize) {
        self.bank = bank;
        let base = (bank * 4096) % self.image.len();
        self.slices = [base, base + 1024, base + 2048, base + 3072];
    }

    fn select(&mut self, bank: usize) {
        if bank != self.bank {
            self.map_bank(bank);
            self.refresh_window();
        }
    }

    /// Points slice `segment` (0-3) at 1 KiB slice `slice` of the image.
    fn select_slice(&mut self, segment: usize, slice: usize) {
        let offset = slice * 1024;
        if self.slices[segment] != offset {
            self.slices[segment] = offset;
            self.window[segment * 1024..][..1024]
                .copy_from_slice(&self.image[offset..offset + 1024]);
        }
    }

    /// Rebuilds `window` from the current slices and the RAM.
    fn refresh_window(&mut self) {
        if self.kind == CartKind::FE {
            fe::fill_window(&self.image, &mut self.window);
            return;
        }
        for (segment, &offset) in self.slices.iter().enumerate() {
            self.window[segment * 1024..][..1024]
                .copy_from_slice(&self.image[offset..offset + 1024]);
        }
        if self.superchip() {
            self.window[superchip::READ_PORT..][..128].copy_from_slice(&self.ram);
        }
    }

    /// Console reset at system cycle `cycles`: select the power-on bank; SuperChip RAM is
    /// refilled from the system RNG.
    pub fn reset(&mut self, rng: &mut Mt19937, cycles: u32) {
        if self.superchip() {
            for b in self.ram.iter_mut() {
                *b = rng.next_u32() as u8;
            }
        }
        match self.kind {
            CartKind::E0 => self.slices = e0::RESET_SLICES.map(|s| s * 1024),
            CartKind::FE => {}
            CartKind::DPC => {
                self.dpc.reset(cycles);
                self.map_bank(self.reset_bank);
            }
            _ => self.map_bank(self.reset_bank),
        }
        self.refresh_window();
    }

    /// The system clock was rewound by `cycles` (DPC's music clock keeps its distance).
    pub fn system_cycles_reset(&mut self, cycles: u32) {
        if self.kind == CartKind::DPC {
            self.dpc.system_cycles_reset(cycles);
        }
    }

    /// An access to a hotspot of a bank-switching scheme (reads and writes alike).
    fn hotspot(&mut self, offset: u16) {
        let bank = match self.kind {
            CartKind::K2 | CartKind::K4 | CartKind::FE | CartKind::DPC => None,
            CartKind::F8 | CartKind::F8SC => f8::hotspot(offset),
            CartKind::F6 | CartKind::F6SC => f6::hotspot(offset),
            CartKind::F4 | CartKind::F4SC => f4::hotspot(offset),
            CartKind::E0 => {
                if let Some((segment, slice)) = e0::hotspot(offset) {
                    self.select_slice(segment, slice);
                }
                None
            }
        };
        if let Some(b) = bank {
            self.select(b);
        }
    }

    /// A read of the cartridge window (`addr & 0x1000` set), with the full address the CPU
    /// drove (FE decodes A13) at system cycle `cycles` (DPC's music clock reads it).
    #[inline(always)]
    pub fn peek(&mut self, addr: u16, cycles: u32) -> u8 {
        match self.peek_plain(addr) {
            Some(v) => v,
            None => self.peek_slow(addr, cycles),
        }
    }

    /// [`Cartridge::peek`] when the read is a plain one (no side effect), `None` otherwise.
    #[inline(always)]
    pub fn peek_plain(&self, addr: u16) -> Option<u8> {
        let offset = addr & 0x0fff;
        (offset < self.fast_end).then(|| self.window[offset as usize])
    }

    /// [`Cartridge::peek`] for an FE cartridge (meaningless for any other), where every read is a
    /// plain ROM read of the bank address line A13 selects: one load, which the CPU takes
    /// when it runs through `crate::bus::AddressLine13`. (Through `peek`, every FE read took
    /// the slow path: Robotank spent 22% of its time there.)
    #[inline(always)]
    pub fn peek_fe(&self, addr: u16) -> u8 {
        self.window[(addr & fe::WINDOW_MASK) as usize]
    }

    /// The code bytes at `pc`, `pc + 1` and `pc + 2` (the low three bytes of the word; the top
    /// byte is whatever follows), when reading them is three plain reads: one bound check and
    /// one load for a whole instruction.
    #[inline(always)]
    pub fn code_word(&self, pc: u16) -> Option<u32> {
        // Below the cartridge the subtraction wraps far above `code_end`.
        let offset = (pc & 0x1fff).wrapping_sub(0x1000);
        if offset >= self.code_end {
            return None;
        }
        self.window_word((offset & 0x0fff) as usize)
    }

    /// [`Cartridge::code_word`] for an FE cartridge (meaningless for any other): any three
    /// bytes within one bank.
    #[inline(always)]
    pub fn code_word_fe(&self, pc: u16) -> Option<u32> {
        if pc & 0x1000 == 0 || pc & 0x0fff > 0x0ffd {
            return None;
        }
        self.window_word((pc & fe::WINDOW_MASK) as usize)
    }

    /// The four window bytes from `i` (`None` only past the window's end, which the callers'
    /// masks rule out).
    #[inline(always)]
    fn window_word(&self, i: usize) -> Option<u32> {
        let bytes: [u8; 4] = self.window.get(i..i + 4)?.try_into().ok()?;
        Some(u32::from_le_bytes(bytes))
    }

    /// The byte a read of `addr` returns, if that read is a plain ROM read (no hotspot, no RAM
    /// port): for looking at code without touching the machine.
    pub fn rom_byte(&self, addr: u16) -> Option<u8> {
        let offset = addr & 0x0fff;
        if addr & 0x1000 == 0 {
            return None;
        }
        if self.kind == CartKind::FE {
            // FE has no hotspot: every read is a plain ROM read, of the bank A13 selects.
            return Some(self.peek_fe(addr));
        }
        (offset >= self.ports_end && self.fast.contains(&offset))
            .then(|| self.window[offset as usize])
    }

    /// A read with a side effect, or one the window cannot answer.
    #[cold]
    fn peek_slow(&mut self, addr: u16, cycles: u32) -> u8 {
        let offset = addr & 0x0fff;
        if self.fast.contains(&offset) {
            return self.window[offset as usize];
        }
        match self.kind {
            CartKind::FE => self.peek_fe(addr),
            CartKind::DPC => {
                let (value, bank) = self.dpc.peek(offset, cycles);
                if let Some(b) = bank {
                    self.select(b);
                }
                value.unwrap_or(self.window[offset as usize])
            }
            _ => {
                self.hotspot(offset);
                self.window[offset as usize]
            }
        }
    }

    /// A write to the cartridge window: ROM ignores it, hotspots switch banks, the SuperChip
    /// write port stores, and DPC's registers take it.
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
        match self.kind {
            CartKind::FE => {}
            CartKind::DPC => {
                if let Some(b) = self.dpc.poke(offset, value) {
                    self.select(b);
                }
            }
            _ => self.hotspot(offset),
        }
    }

    /// The current bank (0 for unbanked cartridges; for E0, the 4 KiB bank of the first
    /// slice).
    pub fn bank(&self) -> usize {
        match self.kind {
            CartKind::E0 => self.slices[0] / 4096,
            _ => self.bank,
        }
    }

    /// The SuperChip RAM (all zero for cartridges without one).
    pub fn ram(&self) -> &[u8; 128] {
        &self.ram
    }
}

// The ROM is not saved: only what changes (the bank, the SuperChip RAM, and for the schemes
// that have them the slices and DPC's registers). The layout of the older schemes is
// unchanged, so their saved states still load.
impl crate::state::Persist for Cartridge {
    fn save(&self, out: &mut Vec<u8>) {
        self.bank.save(out);
        self.ram.save(out);
        match self.kind {
            CartKind::E0 => self.slices.save(out),
            CartKind::DPC => self.dpc.save(out),
            _ => {}
        }
    }
    fn load(&mut self, input: &mut &[u8]) -> Result<(), crate::state::StateError> {
        let mut bank = 0usize;
        bank.load(input)?;
        self.ram.load(input)?;
        match self.kind {
            CartKind::E0 => {
                let mut slices = [0usize; 4];
                slices.load(input)?;
                if slices.iter().any(|&s| s % 1024 != 0 || s + 1024 > self.image.len()) {
                    return Err(crate::state::StateError::Invalid("an E0 slice outside the ROM"));
                }
                self.slices = slices;
            }
            CartKind::FE => {}
            CartKind::DPC => {
                self.dpc.load(input)?;
                self.map_bank(bank);
            }
            _ => self.map_bank(bank),
        }
        if bank * 4096 >= self.image.len().max(4096) {
            return Err(crate::state::StateError::Invalid("a bank the ROM does not have"));
        }
        self.bank = bank;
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
        assert!(matches!(detect(&[0; 12288]), Err(CartError::UnsupportedScheme { .. })));
        assert_eq!(detect(&[0; 10495]), Ok(CartKind::DPC));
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
        c.reset(&mut Mt19937::new(1), 0);
        assert_eq!(c.peek(0x1100, 0), 2);
        c.peek(0x1ff8, 0);
        assert_eq!(c.peek(0x1100, 0), 1);
        c.poke(0x1ff9, 0);
        assert_eq!(c.peek(0x1100, 0), 2);
    }

    #[test]
    fn f6_and_f4_select_every_bank() {
        let mut c = Cartridge::new(&numbered_banks(4), "").unwrap();
        assert_eq!(c.kind(), CartKind::F6);
        for b in 0..4 {
            c.peek(0x1ff6 + b as u16, 0);
            assert_eq!(c.bank(), b);
            assert_eq!(c.peek(0x1200, 0), b as u8 + 1);
        }
        let mut c = Cartridge::new(&numbered_banks(8), "").unwrap();
        assert_eq!(c.kind(), CartKind::F4);
        for b in 0..8 {
            c.poke(0x1ff4 + b as u16, 0);
            assert_eq!(c.peek(0x1800, 0), b as u8 + 1);
        }
    }

    #[test]
    fn superchip_ram_ports() {
        let mut img = vec![0xffu8; 8192];
        img[300] = 1;
        img[5000] = 2;
        let mut c = Cartridge::new(&img, "").unwrap();
        assert_eq!(c.kind(), CartKind::F8SC);
        c.reset(&mut Mt19937::new(1), 0);
        c.poke(0x1005, 0x42);
        assert_eq!(c.peek(0x1085, 0), 0x42);
        // Reading the write port gives the ROM underneath; writing the read port does nothing.
        assert_eq!(c.peek(0x1005, 0), 0xff);
        c.poke(0x1085, 0x99);
        assert_eq!(c.peek(0x1085, 0), 0x42);
    }

    #[test]
    fn superchip_ram_shows_in_every_bank_after_resets_and_loads() {
        use crate::state::Persist;
        let mut img = vec![0xffu8; 8192];
        img[300] = 1;
        img[5000] = 2;
        let mut c = Cartridge::new(&img, "").unwrap();
        c.reset(&mut Mt19937::new(1), 0);
        c.poke(0x1005, 0x42);
        for hotspot in [0x1ff8, 0x1ff9, 0x1ff8] {
            c.peek(hotspot, 0);
            assert_eq!(c.peek(0x1085, 0), 0x42, "after {hotspot:04x}");
            assert_eq!(c.peek(0x1100, 0), c.image[c.bank() * 4096 + 0x100]);
        }
        let mut saved = Vec::new();
        c.save(&mut saved);
        // A reset refills the RAM, in the bank it was in as well.
        c.reset(&mut Mt19937::new(2), 0);
        assert_eq!(c.peek(0x1085, 0), c.ram()[5]);
        c.load(&mut saved.as_slice()).unwrap();
        assert_eq!(c.peek(0x1085, 0), 0x42);
        assert_eq!(c.rom_byte(0x1085), None, "the RAM is not ROM");
    }

    #[test]
    fn two_k_is_mirrored() {
        let mut img = vec![0u8; 2048];
        img[0x10] = 7;
        let mut c = Cartridge::new(&img, "").unwrap();
        assert_eq!(c.peek(0x1010, 0), 7);
        assert_eq!(c.peek(0x1810, 0), 7);
    }
}

#[cfg(test)]
mod segmented_tests {
    use super::*;

    /// An 8K image whose every byte names its 1K slice, with an E0 signature in slice 7.
    fn numbered_slices() -> Vec<u8> {
        let mut img: Vec<u8> = (0..8192).map(|i| (i / 1024) as u8 + 1).collect();
        img[7 * 1024 + 0x200..][..3].copy_from_slice(&[0x8d, 0xe0, 0x1f]); // STA $1FE0
        img[5] = 0xee; // no SuperChip pattern
        img
    }

    #[test]
    fn e0_segments_switch_one_by_one_and_the_last_is_fixed() {
        let mut c = Cartridge::new(&numbered_slices(), "").unwrap();
        assert_eq!(c.kind(), CartKind::E0);
        c.reset(&mut Mt19937::new(1), 0);
        let show = |c: &mut Cartridge| [0x1000, 0x1400, 0x1800, 0x1d00].map(|a| c.peek(a, 0));
        assert_eq!(show(&mut c), [5, 6, 7, 8], "slices 4, 5, 6 and 7 after a reset");
        c.peek(0x1fe1, 0);
        c.poke(0x1fea, 0);
        c.peek(0x1ff3, 0);
        assert_eq!(show(&mut c), [2, 3, 4, 8]);
        c.peek(0x1fe7, 0);
        assert_eq!(show(&mut c), [8, 3, 4, 8]);
        // A hotspot read returns the fixed slice's byte; the vectors stay in slice 7.
        assert_eq!(c.peek(0x1ffc, 0), 8);
        use crate::state::Persist;
        let mut saved = Vec::new();
        c.save(&mut saved);
        c.reset(&mut Mt19937::new(1), 0);
        c.load(&mut saved.as_slice()).unwrap();
        assert_eq!(show(&mut c), [8, 3, 4, 8], "slices survive a save and load");
        assert_eq!(c.rom_byte(0x1ffc), None, "hotspot page reads are not plain ROM");
        assert_eq!(c.rom_byte(0x1400), Some(3));
    }

    #[test]
    fn fe_banks_follow_address_line_13() {
        let mut img = vec![0u8; 8192];
        img[..4096].fill(1);
        img[4096..].fill(2);
        img[100..105].copy_from_slice(&[0x20, 0x00, 0xd0, 0xc6, 0xc5]);
        let mut c = Cartridge::new(&img, "").unwrap();
        assert_eq!(c.kind(), CartKind::FE);
        assert_eq!(c.peek(0xf200, 0), 1, "$Fxxx: the first bank");
        assert_eq!(c.peek(0xd200, 0), 2, "$Dxxx: the second bank");
        assert_eq!(c.peek(0x1200, 0), 2, "A13 clear");
        assert_eq!(c.peek(0x3200, 0), 1, "A13 set");
        c.poke(0xf1fe, 9);
        assert_eq!(c.peek(0xf200, 0), 1, "writes change nothing");
    }

    fn dpc_image() -> Vec<u8> {
        let mut img = vec![0u8; 10495];
        img[..4096].fill(0x10);
        img[4096..8192].fill(0x20);
        for (i, b) in img[8192..10240].iter_mut().enumerate() {
            *b = (i % 251) as u8;
        }
        img
    }

    #[test]
    fn dpc_fetchers_count_down_through_the_display_data() {
        let mut c = Cartridge::new(&dpc_image(), "").unwrap();
        assert_eq!(c.kind(), CartKind::DPC);
        c.reset(&mut Mt19937::new(1), 0);
        assert_eq!(c.peek(0x1200, 0), 0x20, "bank 1 after a reset");
        // Fetcher 2: counter 0x0105 (low byte at $1052, high bits at $105A), top 0x04,
        // bottom 0x01.
        c.poke(0x1052, 0x05);
        c.poke(0x105a, 0x01);
        c.poke(0x1042, 0x04);
        c.poke(0x104a, 0x01);
        for k in 0..3u16 {
            let counter = 0x105 - k;
            let expected = ((2047 - counter) % 251) as u8;
            assert_eq!(c.peek(0x100a, 0), expected, "data fetch {k}");
        }
        // The flag was raised when the counter passed the top (0x04): the masked fetch at
        // 0x02 shows the data; at the bottom (0x01) the flag drops, and stays down below it.
        assert_eq!(c.peek(0x1012, 0), ((2047 - 0x102) % 251) as u8, "masked fetch, flag up");
        assert_eq!(c.peek(0x103a, 0), 0x00, "flag register at the bottom");
        assert_eq!(c.peek(0x1012, 0), 0, "masked fetch, flag down");
        c.peek(0x1ff8, 0);
        assert_eq!(c.peek(0x1200, 0), 0x10, "hotspot $1FF8 selects bank 0");
        c.poke(0x1ff9, 0);
        assert_eq!(c.peek(0x1200, 0), 0x20);
    }

    #[test]
    fn dpc_random_numbers_are_clocked_by_every_cartridge_access() {
        let mut c = Cartridge::new(&dpc_image(), "").unwrap();
        c.reset(&mut Mt19937::new(1), 0);
        c.poke(0x1070, 0); // reset the generator to 1
                           // Each access clocks first; the read itself is the second clock after the reset.
        let mut lfsr = 1u8;
        let clock = |lfsr: &mut u8| {
            const F: [u8; 16] = [1, 0, 0, 1, 0, 1, 1, 0, 0, 1, 1, 0, 1, 0, 0, 1];
            let i = ((*lfsr >> 3) & 7) | if *lfsr & 0x80 != 0 { 8 } else { 0 };
            *lfsr = (*lfsr << 1) | F[i as usize];
        };
        clock(&mut lfsr);
        assert_eq!(c.peek(0x1000, 0), lfsr);
        // Plain ROM pages do not clock it; the hotspot page does.
        c.peek(0x1200, 0);
        c.peek(0x1fc0, 0);
        clock(&mut lfsr);
        clock(&mut lfsr);
        assert_eq!(c.peek(0x1001, 0), lfsr);
        assert_ne!(lfsr, 0, "the generator never sticks at zero here");
    }

    #[test]
    fn dpc_music_fetchers_follow_the_cpu_clock() {
        let mut c = Cartridge::new(&dpc_image(), "").unwrap();
        c.reset(&mut Mt19937::new(1), 0);
        // Fetcher 5 in music mode: top 9, bottom 4, counter low 9.
        c.poke(0x1045, 9);
        c.poke(0x104d, 4);
        c.poke(0x105d, 0x10); // music mode on
        c.poke(0x1055, 0);
        // 1193191.67 / 15750 = 75.76 CPU cycles per music clock: at cycle 76 one clock has
        // passed, the counter is 8, above the bottom: the amplitude is voice 0's.
        assert_eq!(c.peek(0x1005, 76), 0x04);
        // Five more clocks (379 cycles): 8 - 5 = 3, at or below the bottom: silent.
        assert_eq!(c.peek(0x1005, 76 + 379), 0x00);
    }
}
