//! The system bus: address decoding, the data bus, and the system clock.
//!
//! This is the only place the chips meet. The 6507 drives 13 address lines: A12 selects the
//! cartridge; otherwise A7 clear selects the TIA, and A7 set selects the RIOT, whose RAM
//! answers when A9 is clear and whose registers answer when it is set.

use crate::cart::Cartridge;
use crate::cpu;
use crate::input::Input;
use crate::random::Mt19937;
use crate::riot::Riot;
use crate::tia::Tia;

#[derive(Debug, Clone)]
pub struct SystemBus {
    /// CPU cycles since the clock was last rewound (each frame start and each reset).
    pub cycles: u32,
    /// The value last driven on the data bus; the TIA's undriven bits read it back.
    pub data_bus: u8,
    pub riot: Riot,
    pub tia: Tia,
    pub cart: Cartridge,
    pub input: Input,
    /// Stella's system RNG (`system_random_seed`), drawn from at every console reset.
    pub rng: Mt19937,
    stop: bool,
}

impl SystemBus {
    pub fn new(riot: Riot, tia: Tia, cart: Cartridge, input: Input, rng: Mt19937) -> Self {
        SystemBus { cycles: 0, data_bus: 0, riot, tia, cart, input, rng, stop: false }
    }

    /// Rewinds the system clock to zero, telling every chip that remembers cycle counts.
    pub fn reset_cycles(&mut self) {
        self.riot.system_cycles_reset(self.cycles);
        self.tia.system_cycles_reset(self.cycles);
        self.cart.system_cycles_reset(self.cycles);
        self.cycles = 0;
    }

    /// Reads RAM through the bus, as ALE's `readRam` does (it leaves the value on the data
    /// bus).
    pub fn read_ram(&mut self, offset: usize) -> u8 {
        let v = self.riot.ram[offset & 0x7f];
        self.data_bus = v;
        v
    }
}

impl cpu::Bus for SystemBus {
    #[inline(always)]
    fn peek(&mut self, full_addr: u16) -> u8 {
        let addr = full_addr & 0x1fff;
        // The cartridge gets the address unmasked, as Stella's page table passes it on: FE
        // decodes A13.
        let v = if addr & 0x1000 != 0 {
            self.cart.peek(full_addr, self.cycles)
        } else if addr & 0x0080 == 0 {
            self.tia.peek(addr, self.cycles, self.data_bus, &self.input)
        } else if addr & 0x0200 == 0 {
            self.riot.ram[(addr & 0x7f) as usize]
        } else {
            self.riot.peek(addr, self.cycles, &mut self.input)
        };
        self.data_bus = v;
        v
    }

    #[inline(always)]
    fn poke(&mut self, addr: u16, value: u8, last_access_was_read: bool) {
        let addr = addr & 0x1fff;
        if addr & 0x1000 != 0 {
            self.cart.poke(addr, value);
        } else if addr & 0x0080 == 0 {
            let effect = self.tia.poke(addr, value, self.cycles, last_access_was_read);
            self.cycles = self.cycles.wrapping_add(effect.extra_cycles);
            self.stop |= effect.stop;
        } else if addr & 0x0200 == 0 {
            self.riot.ram[(addr & 0x7f) as usize] = value;
        } else {
            self.riot.poke(addr, value, self.cycles);
        }
        self.data_bus = value;
    }

    #[inline(always)]
    fn add_cycles(&mut self, cycles: u32) {
        self.cycles = self.cycles.wrapping_add(cycles);
    }

    #[inline(always)]
    fn stop_requested(&self) -> bool {
        self.stop
    }

    fn clear_stop(&mut self) {
        self.stop = false;
    }

    fn idle_iterations(
        &mut self,
        pc: u16,
        _addr: u16,
        first_read: u32,
        period: u32,
    ) -> Option<(u32, u8)> {
        // The code must be plain ROM reading `LDA $0284/$0286 (or a mirror); BNE *-3`.
        let byte = |i: u16| self.cart.rom_byte(pc.wrapping_add(i));
        if byte(0)? != 0xad || byte(3)? != 0xd0 || byte(4)? != 0xfb {
            return None;
        }
        let code = [0xad, byte(1)?, byte(2)?];
        let addr = u16::from_le_bytes([code[1], code[2]]) & 0x1fff;
        let is_timer = addr & 0x1280 == 0x0280 && matches!(addr & 0x07, 0x04 | 0x06);
        if !is_timer {
            return None;
        }
        self.riot.steady_reads(self.cycles.wrapping_add(first_read), period)
    }

    fn set_data_bus(&mut self, value: u8) {
        self.data_bus = value;
    }
}

crate::persist_fields!(SystemBus { cycles, data_bus, riot, tia, cart, input, rng, stop });
