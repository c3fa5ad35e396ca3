//! The system bus: address decoding, the data bus, and the system clock.
//!
//! This is the only place the chips meet. The 6507 drives 13 address lines: A12 selects the
//! cartridge; otherwise A7 clear selects the TIA, and A7 set selects the RIOT, whose RAM
//! answers when A9 is clear and whose registers answer when it is set.

use crate::cart::Cartridge;
use crate::cpu::{self, IdleLoop};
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
        first_read: u32,
        period: u32,
        max: u32,
    ) -> Option<IdleLoop> {
        // The code must be plain ROM reading `LDA/LDX/LDY $0284/$0286 (or a mirror); BNE *-3`.
        let byte = |i: u16| self.cart.rom_byte(pc.wrapping_add(i));
        let load = byte(0)?;
        // LDY abs (0xAC), LDA abs (0xAD), LDX abs (0xAE).
        if !(0xac..=0xae).contains(&load) || byte(3)? != 0xd0 || byte(4)? != 0xfb {
            return None;
        }
        let addr = u16::from_le_bytes([byte(1)?, byte(2)?]) & 0x1fff;
        let is_timer = addr & 0x1280 == 0x0280 && matches!(addr & 0x07, 0x04 | 0x06);
        if !is_timer {
            return None;
        }
        let (iterations, last) =
            self.riot.steady_reads(self.cycles.wrapping_add(first_read), period, max)?;
        Some(IdleLoop { iterations, last, load })
    }

    fn set_data_bus(&mut self, value: u8) {
        self.data_bus = value;
    }
}

crate::persist_fields!(SystemBus { cycles, data_bus, riot, tia, cart, input, rng, stop });

#[cfg(test)]
mod tests {
    use super::*;
    use crate::console::Console;
    use crate::cpu::Bus;

    /// The system bus with the idle-loop shortcut on (counting the iterations it skips) or off
    /// (every iteration is executed).
    struct Probe<'a> {
        bus: &'a mut SystemBus,
        skip: bool,
        skipped: u32,
    }

    impl Bus for Probe<'_> {
        fn peek(&mut self, addr: u16) -> u8 {
            self.bus.peek(addr)
        }
        fn poke(&mut self, addr: u16, value: u8, last_access_was_read: bool) {
            self.bus.poke(addr, value, last_access_was_read)
        }
        fn add_cycles(&mut self, cycles: u32) {
            self.bus.add_cycles(cycles)
        }
        fn stop_requested(&self) -> bool {
            self.bus.stop_requested()
        }
        fn clear_stop(&mut self) {
            self.bus.clear_stop()
        }
        fn idle_iterations(
            &mut self,
            pc: u16,
            first_read: u32,
            period: u32,
            max: u32,
        ) -> Option<IdleLoop> {
            let idle = self.bus.idle_iterations(pc, first_read, period, max).filter(|_| self.skip);
            self.skipped += idle.map_or(0, |i| i.iterations);
            idle
        }
        fn set_data_bus(&mut self, value: u8) {
            self.bus.set_data_bus(value)
        }
    }

    /// A 4 KiB ROM that sets the 64-cycle timer and polls it with `load` until it expires,
    /// then stores the register and starts over.
    fn polling_rom(load: u8, timer_addr: u16) -> Vec<u8> {
        let [lo, hi] = timer_addr.to_le_bytes();
        let store = match load {
            0xae => 0x86, // STX zp
            0xac => 0x84, // STY zp
            _ => 0x85,    // STA zp
        };
        #[rustfmt::skip]
        let code = [
            0xa9, 0x64,             // LDA #100
            0x8d, 0x96, 0x02,       // STA TIM64T
            load, lo, hi,           // LDx INTIM
            0xd0, 0xfb,             // BNE *-3
            store, 0x80,            // STx $80
            0x4c, 0x00, 0xf0,       // JMP $F000
        ];
        let mut rom = vec![0xea; 4096];
        rom[..code.len()].copy_from_slice(&code);
        rom[0xffc] = 0x00;
        rom[0xffd] = 0xf0;
        rom
    }

    #[test]
    fn skipping_timer_polling_loops_leaves_the_machine_as_running_them_does() {
        for load in [0xad, 0xae, 0xac] {
            for timer in [0x0284u16, 0x0286, 0x02a4] {
                let rom = polling_rom(load, timer);
                let mut skipped = Console::new(&rom, "not an ALE ROM").unwrap();
                let mut executed = skipped.clone();
                let mut skips = 0;
                for round in 0..200 {
                    // 50 instructions at a time, so that skips are cut short by the count too.
                    let mut probe = Probe { bus: &mut skipped.bus, skip: true, skipped: 0 };
                    skipped.cpu.execute(&mut probe, 50);
                    skips += probe.skipped;
                    let mut probe = Probe { bus: &mut executed.bus, skip: false, skipped: 0 };
                    executed.cpu.execute(&mut probe, 50);
                    let what = format!("load {load:#x}, timer {timer:#x}, round {round}");
                    assert_eq!(skipped.cpu, executed.cpu, "{what}");
                    assert_eq!(skipped.bus.cycles, executed.bus.cycles, "{what}");
                    assert_eq!(skipped.bus.data_bus, executed.bus.data_bus, "{what}");
                    assert_eq!(skipped.bus.riot.ram, executed.bus.riot.ram, "{what}");
                }
                assert!(
                    skips > 1000,
                    "load {load:#x}, timer {timer:#x}: {skips} iterations skipped"
                );
            }
        }
    }
}
