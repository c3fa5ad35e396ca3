//! DPC (David Crane's Display Processor Chip, Pitfall II): F8-style banks for the 8 KiB
//! program plus a coprocessor with 2 KiB of display data, eight data fetchers, three
//! music-mode fetchers clocked at about 15.75 kHz, and a random-number register, mapped at
//! $1000-$107F. As in the Stella core of ALE, every access that reaches the cartridge rather
//! than a plain ROM page clocks the random-number generator: reads of $1000-$107F and of the
//! last 64-byte page ($1FC0-$1FFF, which holds the hotspots $1FF8/$1FF9), and every write.

/// The program ROM's size; the display data follows it in the image.
pub const PROGRAM_SIZE: usize = 8192;
const DISPLAY_SIZE: usize = 2048;

/// Window offsets read straight from ROM: everything between the register page and the
/// hotspot page (Stella maps these 64-byte pages directly).
pub const FAST: std::ops::Range<u16> = 0x0080..0x0fc0;

/// The bank selected at power-on and reset.
pub const RESET_BANK: usize = 1;

/// The CPU clock, and the music fetchers' clock, in Hz (Stella's constants).
const CPU_HZ: f64 = 1193191.66666667;
const MUSIC_HZ: f64 = 15750.0;

#[derive(Debug, Clone)]
pub struct Dpc {
    display: Box<[u8; DISPLAY_SIZE]>,
    tops: [u8; 8],
    bottoms: [u8; 8],
    counters: [u16; 8],
    flags: [u8; 8],
    music_mode: [bool; 3],
    random: u8,
    /// The system cycle the music fetchers were last brought up to date at.
    system_cycles: u32,
    fractional_clocks: f64,
}

impl Default for Dpc {
    fn default() -> Self {
        Dpc {
            display: Box::new([0; DISPLAY_SIZE]),
            tops: [0; 8],
            bottoms: [0; 8],
            counters: [0; 8],
            flags: [0; 8],
            music_mode: [false; 3],
            random: 1,
            system_cycles: 0,
            fractional_clocks: 0.0,
        }
    }
}

crate::persist_fields!(Dpc {
    tops,
    bottoms,
    counters,
    flags,
    music_mode,
    random,
    system_cycles,
    fractional_clocks
});

impl Dpc {
    /// The coprocessor of a DPC image (program ROM, then display data; a 10,495-byte dump
    /// carries a few trailing bytes that are never read).
    pub fn new(image: &[u8]) -> Dpc {
        let mut dpc = Dpc::default();
        let data = &image[PROGRAM_SIZE..];
        let n = data.len().min(DISPLAY_SIZE);
        dpc.display[..n].copy_from_slice(&data[..n]);
        dpc
    }

    /// Console reset: the music clock restarts from now; the registers keep their values.
    pub fn reset(&mut self, cycles: u32) {
        self.system_cycles = cycles;
        self.fractional_clocks = 0.0;
    }

    pub fn system_cycles_reset(&mut self, cycles: u32) {
        self.system_cycles = self.system_cycles.wrapping_sub(cycles);
    }

    /// An 8-bit linear-feedback shift register, clocked once per cartridge access.
    fn clock_random(&mut self) {
        const F: [u8; 16] = [1, 0, 0, 1, 0, 1, 1, 0, 0, 1, 1, 0, 1, 0, 0, 1];
        let index = ((self.random >> 3) & 7) | if self.random & 0x80 != 0 { 8 } else { 0 };
        self.random = (self.random << 1) | F[index as usize];
    }

    /// Advances the music-mode fetchers (5-7) by the music clocks elapsed since the last call.
    fn update_music(&mut self, cycles: u32) {
        let elapsed = cycles.wrapping_sub(self.system_cycles) as i32;
        self.system_cycles = cycles;
        let clocks = (MUSIC_HZ * elapsed as f64) / CPU_HZ + self.fractional_clocks;
        let whole = clocks as i32;
        self.fractional_clocks = clocks - whole as f64;
        if whole <= 0 {
            return;
        }
        for x in 5..8 {
            if !self.music_mode[x - 5] {
                continue;
            }
            let top = self.tops[x] as i32 + 1;
            let mut low = (self.counters[x] & 0x00ff) as i32;
            if self.tops[x] != 0 {
                low -= whole % top;
                if low < 0 {
                    low += top;
                }
            } else {
                low = 0;
            }
            if low <= self.bottoms[x] as i32 {
                self.flags[x] = 0x00;
            } else if low <= self.tops[x] as i32 {
                self.flags[x] = 0xff;
            }
            self.counters[x] = (self.counters[x] & 0x0700) | low as u16;
        }
    }

    /// A read of window offset `offset` at system cycle `cycles`: the register's value (or
    /// `None` for a program ROM byte) and the bank a hotspot selects.
    pub fn peek(&mut self, offset: u16, cycles: u32) -> (Option<u8>, Option<usize>) {
        self.clock_random();
        if offset >= 0x0040 {
            let bank = match offset {
                0x0ff8 => Some(0),
                0x0ff9 => Some(1),
                _ => None,
            };
            return (None, bank);
        }
        let index = (offset & 7) as usize;
        let function = (offset >> 3) & 7;
        let low = (self.counters[index] & 0x00ff) as u8;
        if low == self.tops[index] {
            self.flags[index] = 0xff;
        } else if low == self.bottoms[index] {
            self.flags[index] = 0x00;
        }
        let data = || self.display[(2047 - (self.counters[index] & 0x07ff)) as usize];
        let value = match function {
            0 if index < 4 => self.random,
            0 => {
                const AMPLITUDES: [u8; 8] = [0x00, 0x04, 0x05, 0x09, 0x06, 0x0a, 0x0b, 0x0f];
                self.update_music(cycles);
                let mut i = 0;
                for voice in 0..3 {
                    if self.music_mode[voice] && self.flags[5 + voice] != 0 {
                        i |= 1 << voice;
                    }
                }
                AMPLITUDES[i]
            }
            1 => data(),
            2 => data() & self.flags[index],
            7 => self.flags[index],
            _ => 0,
        };
        if index < 5 || !self.music_mode[index - 5] {
            self.counters[index] = self.counters[index].wrapping_sub(1) & 0x07ff;
        }
        (Some(value), None)
    }

    /// A write of `value` to window offset `offset`; returns the bank a hotspot selects.
    pub fn poke(&mut self, offset: u16, value: u8) -> Option<usize> {
        self.clock_random();
        if !(0x0040..0x0080).contains(&offset) {
            return match offset {
                0x0ff8 => Some(0),
                0x0ff9 => Some(1),
                _ => None,
            };
        }
        let index = (offset & 7) as usize;
        match (offset >> 3) & 7 {
            0 => {
                self.tops[index] = value;
                self.flags[index] = 0x00;
            }
            1 => self.bottoms[index] = value,
            2 => {
                let low =
                    if index >= 5 && self.music_mode[index - 5] { self.tops[index] } else { value };
                self.counters[index] = (self.counters[index] & 0x0700) | low as u16;
            }
            3 => {
                self.counters[index] = ((value as u16 & 7) << 8) | (self.counters[index] & 0x00ff);
                if index >= 5 {
                    self.music_mode[index - 5] = value & 0x10 != 0;
                }
            }
            6 => self.random = 1,
            _ => {}
        }
        None
    }
}
