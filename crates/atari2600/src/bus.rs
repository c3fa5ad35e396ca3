//! The system bus: address decoding, the data bus, and the system clock.
//!
//! This is the only place the chips meet. The 6507 drives 13 address lines: A12 selects the
//! cartridge; otherwise A7 clear selects the TIA, and A7 set selects the RIOT, whose RAM
//! answers when A9 is clear and whose registers answer when it is set.

use crate::cart::{CartKind, Cartridge};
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
        // No device sees the data bus during a write: set first, it need not be kept for after
        // the TIA's write (a call).
        self.data_bus = value;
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
        // The code must be plain ROM: `LDA/LDX/LDY/BIT addr; BNE/BPL/BMI *-3`, with `addr` the
        // RIOT timer (INTIM) or its interrupt flag (TIMINT), or a mirror.
        let byte = |i: u16| self.cart.rom_byte(pc.wrapping_add(i));
        let load = byte(0)?;
        // BIT abs (0x2C), LDY abs (0xAC), LDA abs (0xAD), LDX abs (0xAE).
        let branch = byte(3)?;
        if !matches!(load, 0x2c | 0xac..=0xae) || byte(4)? != 0xfb {
            return None;
        }
        let addr = u16::from_le_bytes([byte(1)?, byte(2)?]) & 0x1fff;
        if addr & 0x1280 != 0x0280 || addr & 0x04 == 0 {
            return None;
        }
        // The values each loop goes round again on (BIT's N flag is the value's bit 7; BIT with
        // BNE tests A too, which is not skipped). The flag reads only 0 or 0x80; reads of 0 or
        // 1 from the timer are left to the CPU: they are next to the timer's expiry.
        let flag = addr & 0x01 != 0;
        let accept = match (branch, load, flag) {
            (0xd0, 0x2c, _) => return None,
            (0xd0 | 0x30, _, true) => 0x80..=0x80,
            (0x10, _, true) => 0..=0,
            (0xd0, _, false) => 2..=255,
            (0x10, _, false) => 2..=127,
            (0x30, _, false) => 128..=255,
            _ => return None,
        };
        let first = self.cycles.wrapping_add(first_read);
        let (iterations, last) = self.riot.steady_reads(first, period, max, addr, accept)?;
        Some(IdleLoop { iterations, last, load, branch })
    }

    #[inline(always)]
    fn set_data_bus(&mut self, value: u8) {
        self.data_bus = value;
    }

    #[inline(always)]
    fn peek_plain(&mut self, full_addr: u16) -> Option<u8> {
        let addr = full_addr & 0x1fff;
        let v = if addr & 0x1000 != 0 {
            self.cart.peek_plain(full_addr)?
        } else if addr & 0x0280 == 0x0080 {
            self.riot.ram[(addr & 0x7f) as usize]
        } else {
            return None;
        };
        self.data_bus = v;
        Some(v)
    }

    #[inline(always)]
    fn poke_plain(&mut self, addr: u16, value: u8) -> bool {
        if addr & 0x1280 != 0x0080 {
            return false;
        }
        self.riot.ram[(addr & 0x7f) as usize] = value;
        self.data_bus = value;
        true
    }

    #[inline(always)]
    fn code_word(&self, pc: u16) -> Option<u32> {
        self.cart.code_word(pc)
    }

    fn rom_byte(&self, addr: u16) -> Option<u8> {
        self.cart.rom_byte(addr)
    }
}

/// The system bus of an FE cartridge, for running the CPU: its cartridge reads, all plain,
/// take one load each ([`Cartridge::peek_fe`]). A separate bus, not a test of the scheme in
/// every read, so that the other schemes' reads stay as short as they are.
pub struct AddressLine13<'a>(&'a mut SystemBus);

impl<'a> AddressLine13<'a> {
    /// `None` unless the cartridge is FE.
    pub fn new(bus: &'a mut SystemBus) -> Option<Self> {
        (bus.cart.kind() == CartKind::FE).then_some(AddressLine13(bus))
    }

    /// A read of the cartridge (`addr & 0x1000` set): always plain.
    #[inline(always)]
    fn cart_read(&mut self, addr: u16) -> u8 {
        let v = self.0.cart.peek_fe(addr);
        self.0.data_bus = v;
        v
    }
}

impl cpu::Bus for AddressLine13<'_> {
    #[inline(always)]
    fn peek(&mut self, addr: u16) -> u8 {
        if addr & 0x1000 == 0 {
            return self.0.peek(addr);
        }
        self.cart_read(addr)
    }
    #[inline(always)]
    fn poke(&mut self, addr: u16, value: u8, last_access_was_read: bool) {
        self.0.poke(addr, value, last_access_was_read)
    }
    #[inline(always)]
    fn add_cycles(&mut self, cycles: u32) {
        self.0.add_cycles(cycles)
    }
    #[inline(always)]
    fn stop_requested(&self) -> bool {
        self.0.stop_requested()
    }
    fn clear_stop(&mut self) {
        self.0.clear_stop()
    }
    fn idle_iterations(
        &mut self,
        pc: u16,
        first_read: u32,
        period: u32,
        max: u32,
    ) -> Option<IdleLoop> {
        self.0.idle_iterations(pc, first_read, period, max)
    }
    #[inline(always)]
    fn set_data_bus(&mut self, value: u8) {
        self.0.set_data_bus(value)
    }
    #[inline(always)]
    fn peek_plain(&mut self, addr: u16) -> Option<u8> {
        if addr & 0x1000 == 0 {
            return self.0.peek_plain(addr);
        }
        Some(self.cart_read(addr))
    }
    #[inline(always)]
    fn poke_plain(&mut self, addr: u16, value: u8) -> bool {
        self.0.poke_plain(addr, value)
    }
    #[inline(always)]
    fn code_word(&self, pc: u16) -> Option<u32> {
        self.0.cart.code_word_fe(pc)
    }
    fn rom_byte(&self, addr: u16) -> Option<u8> {
        self.0.rom_byte(addr)
    }
}

crate::persist_fields!(SystemBus { cycles, data_bus, riot, tia, cart, input, rng, stop });

#[cfg(test)]
mod tests {
    use super::*;
    use crate::console::Console;
    use crate::cpu::Bus;

    /// The system bus with the idle-loop shortcuts on (counting the polling iterations it
    /// skips) or off (every iteration is executed).
    struct Probe<'a> {
        bus: &'a mut SystemBus,
        skip: bool,
        skipped: u32,
        /// Bus reads made.
        reads: u32,
    }

    impl Bus for Probe<'_> {
        fn peek(&mut self, addr: u16) -> u8 {
            self.reads += 1;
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
        fn rom_byte(&self, addr: u16) -> Option<u8> {
            self.bus.rom_byte(addr).filter(|_| self.skip)
        }
    }

    /// A 4 KiB ROM that sets the 64-cycle timer to `start` and polls `register` with `load`
    /// and `branch` until the loop ends, then stores the register and starts over.
    fn polling_rom(load: u8, branch: u8, register: u16, start: u8) -> Vec<u8> {
        let [lo, hi] = register.to_le_bytes();
        let store = match load {
            0xae => 0x86, // STX zp
            0xac => 0x84, // STY zp
            _ => 0x85,    // STA zp
        };
        #[rustfmt::skip]
        let code = [
            0xa9, start,            // LDA #start
            0x8d, 0x96, 0x02,       // STA TIM64T
            load, lo, hi,           // LDx/BIT INTIM or TIMINT
            branch, 0xfb,           // Bxx *-3
            store, 0x80,            // STx $80
            0x4c, 0x00, 0xf0,       // JMP $F000
        ];
        rom_at_f000(&code)
    }

    /// A 4 KiB ROM holding `code` at $F000, where the reset vector points, and NOPs after it.
    fn rom_at_f000(code: &[u8]) -> Vec<u8> {
        let mut rom = vec![0xea; 4096];
        rom[..code.len()].copy_from_slice(code);
        rom[0xffc] = 0x00;
        rom[0xffd] = 0xf0;
        rom
    }

    #[test]
    fn a_run_executes_exactly_the_instructions_asked_for_however_chains_divide_it() {
        // All NOPs, run from code words: n instructions take 2n cycles, whether n is below,
        // at or above a multiple of the handler chain's length (64). (The runs add up to less
        // than the 4,092 NOPs before the vectors.)
        let mut rom = vec![0xea; 4096];
        rom[0xffc..].copy_from_slice(&[0x00, 0xf0, 0x00, 0xf0]);
        let mut console = Console::new(&rom, "not an ALE ROM").unwrap();
        for n in [1, 2, 63, 64, 65, 66, 127, 128, 129, 1000, 2000] {
            let (cycles, pc) = (console.bus.cycles, console.cpu.pc);
            assert!(console.cpu.execute(&mut console.bus, n));
            assert_eq!(console.bus.cycles - cycles, 2 * n, "{n} NOPs");
            assert_eq!(console.cpu.pc & 0x0fff, pc.wrapping_add(n as u16) & 0x0fff, "{n} NOPs");
        }
    }

    #[test]
    fn instructions_run_from_code_words_as_from_bytes_read_through_the_bus() {
        // Random code (JAMs made NOPs so that runs go on) in a 4K cartridge, in an F8 one
        // whose hotspots it hits at random, and in a SuperChip one whose RAM it may run.
        for (seed, size) in [(1, 4096), (2, 4096), (3, 8192), (4, 8192), (5, 16384)] {
            let mut rng = Mt19937::new(seed);
            let mut rom: Vec<u8> = (0..size).map(|_| rng.next_u32() as u8).collect();
            for b in rom.iter_mut() {
                if *b & 0x0f == 0x02 && *b & 0x90 != 0x80 {
                    *b = 0xea;
                }
            }
            if seed == 5 {
                // F6 with a SuperChip: the RAM window holds one repeated byte in every bank.
                for bank in rom.chunks_mut(4096) {
                    bank[..256].fill(0x00);
                }
            }
            for bank in rom.chunks_mut(4096) {
                bank[0xffc..].copy_from_slice(&[0x00, 0xf1, 0x00, 0xf1]);
            }
            let mut words = Console::new(&rom, "not an ALE ROM").unwrap();
            let mut bytes = words.clone();
            for round in 0..3000 {
                // Mostly short runs, and every tenth one longer than a handler chain (64).
                let n = if round % 10 == 0 { 60 + round % 70 } else { 1 + round % 9 };
                let a = words.cpu.execute(&mut words.bus, n);
                // `Probe` declines `code_word`, `peek_plain` and `poke_plain`: every code byte
                // and operand goes through the bus's general path.
                let mut through_bus =
                    Probe { bus: &mut bytes.bus, skip: true, skipped: 0, reads: 0 };
                let b = bytes.cpu.execute(&mut through_bus, n);
                let what = format!("seed {seed}, round {round}");
                assert_eq!(a, b, "{what}");
                assert_eq!(words.cpu, bytes.cpu, "{what}");
                assert_eq!(words.bus.cycles, bytes.bus.cycles, "{what}");
                assert_eq!(words.bus.data_bus, bytes.bus.data_bus, "{what}");
                assert_eq!(words.bus.riot, bytes.bus.riot, "{what}");
                assert_eq!(words.bus.cart.bank(), bytes.bus.cart.bank(), "{what}");
                assert_eq!(words.bus.cart.ram(), bytes.bus.cart.ram(), "{what}");
                if words.cpu.jammed || words.bus.stop_requested() {
                    words.bus.clear_stop();
                    bytes.bus.clear_stop();
                }
            }
        }
    }

    /// An 8 KiB image that detects as FE, each byte different from its neighbours and from the
    /// byte at the same offset in the other bank.
    fn fe_image() -> Vec<u8> {
        let mut img: Vec<u8> = (0..8192u32).map(|i| (i * 7 + (i >> 12) * 101) as u8).collect();
        img[100..105].copy_from_slice(&[0x20, 0x00, 0xd0, 0xc6, 0xc5]);
        img
    }

    #[test]
    fn fe_reads_through_address_line_13_equal_the_general_path() {
        let mut general = Console::new(&fe_image(), "not an ALE ROM").unwrap();
        let mut fast = general.clone();
        assert!(AddressLine13::new(&mut Console::new(&rom_at_f000(&[]), "").unwrap().bus).is_none());
        let mut line13 = AddressLine13::new(&mut fast.bus).unwrap();
        for addr in 0..=u16::MAX {
            // Only cartridge reads differ between the two buses; RIOT and TIA reads are shared
            // code with side effects, so they are left out.
            if addr & 0x1000 == 0 {
                continue;
            }
            let want = general.bus.peek(addr);
            assert_eq!(line13.peek(addr), want, "{addr:#06x}");
            assert_eq!(line13.0.data_bus, want, "{addr:#06x}");
            assert_eq!(line13.rom_byte(addr), Some(want), "{addr:#06x}");
        }
    }

    #[test]
    fn fe_code_runs_alike_on_both_buses() {
        // A loop at $F000 (first bank) that calls a subroutine at $D100 (second bank), which
        // loads from both banks and returns; the bus the CPU runs on must not matter.
        let mut img = fe_image();
        #[rustfmt::skip]
        let first = [
            0x20, 0x00, 0xd1,       // JSR $D100
            0x85, 0x80,             // STA $80
            0xe6, 0x81,             // INC $81
            0x4c, 0x00, 0xf0,       // JMP $F000
        ];
        #[rustfmt::skip]
        let second = [
            0xa6, 0x81,             // LDX $81
            0xbd, 0x00, 0xf8,       // LDA $F800,X (first bank)
            0x7d, 0x00, 0xd8,       // ADC $D800,X (second bank)
            0x60,                   // RTS
        ];
        img[..first.len()].copy_from_slice(&first);
        img[4096 + 0x100..][..second.len()].copy_from_slice(&second);
        img[0xffc] = 0x00;
        img[0xffd] = 0xf0;
        let mut general = Console::new(&img, "not an ALE ROM").unwrap();
        assert_eq!(general.cart_kind(), CartKind::FE);
        let mut fast = general.clone();
        for round in 0..100 {
            general.cpu.execute(&mut general.bus, 37);
            fast.cpu.execute(&mut AddressLine13::new(&mut fast.bus).unwrap(), 37);
            assert_eq!(general.cpu, fast.cpu, "round {round}");
            assert_eq!(general.bus.cycles, fast.bus.cycles, "round {round}");
            assert_eq!(general.bus.riot, fast.bus.riot, "round {round}");
        }
        assert!(general.bus.riot.ram[1] > 50, "the loop went round");
    }

    #[test]
    fn skipping_timer_polling_loops_leaves_the_machine_as_running_them_does() {
        const INTIM: [u16; 3] = [0x0284, 0x0286, 0x02a4];
        const TIMINT: [u16; 3] = [0x0285, 0x0287, 0x02a5];
        let (bne, bpl, bmi, bit) = (0xd0, 0x10, 0x30, 0x2c);
        let mut loops = Vec::new();
        for load in [0xad, 0xae, 0xac] {
            // Until INTIM reads zero, until it wraps past zero, while it reads 128 or more.
            loops.extend(INTIM.map(|r| (load, bne, r, 100)));
            loops.extend(INTIM.map(|r| (load, bpl, r, 100)));
            loops.extend(INTIM.map(|r| (load, bmi, r, 200)));
        }
        // Until the interrupt flag is set.
        loops.extend(TIMINT.map(|r| (bit, bpl, r, 100)));
        loops.extend(TIMINT.map(|r| (0xad, bpl, r, 100)));
        loops.extend(INTIM.map(|r| (bit, bmi, r, 200)));
        for (load, branch, register, start) in loops {
            let rom = polling_rom(load, branch, register, start);
            let mut skipped = Console::new(&rom, "not an ALE ROM").unwrap();
            let mut executed = skipped.clone();
            let mut skips = 0;
            for round in 0..200 {
                // 50 instructions at a time, so that skips are cut short by the count too.
                let mut probe = Probe { bus: &mut skipped.bus, skip: true, skipped: 0, reads: 0 };
                skipped.cpu.execute(&mut probe, 50);
                skips += probe.skipped;
                let mut probe = Probe { bus: &mut executed.bus, skip: false, skipped: 0, reads: 0 };
                executed.cpu.execute(&mut probe, 50);
                let what =
                    format!("load {load:#x}, branch {branch:#x}, {register:#x}, round {round}");
                assert_eq!(skipped.cpu, executed.cpu, "{what}");
                assert_eq!(skipped.bus.cycles, executed.bus.cycles, "{what}");
                assert_eq!(skipped.bus.data_bus, executed.bus.data_bus, "{what}");
                assert_eq!(skipped.bus.riot, executed.bus.riot, "{what}");
            }
            assert!(
                skips > 1000,
                "load {load:#x}, branch {branch:#x}, {register:#x}: {skips} iterations skipped"
            );
        }
    }

    #[test]
    fn loops_that_test_more_than_the_timer_are_not_skipped() {
        // `BIT INTIM; BNE` also tests A, and `BVS` is no polling branch: both run in full.
        for (load, branch) in [(0x2c, 0xd0), (0xad, 0x70)] {
            let rom = polling_rom(load, branch, 0x0284, 100);
            let mut console = Console::new(&rom, "not an ALE ROM").unwrap();
            let mut probe = Probe { bus: &mut console.bus, skip: true, skipped: 0, reads: 0 };
            console.cpu.execute(&mut probe, 5000);
            assert_eq!(probe.skipped, 0, "load {load:#x}, branch {branch:#x}");
        }
    }

    #[test]
    fn skipping_delay_loops_leaves_the_machine_as_running_them_does() {
        // `LDx #start; count; Bxx *-1; STx $80; JMP $F000`, each count with each branch, from
        // starts on either side of the sign.
        let mut cases = 0;
        for (count, load, store) in
            [(0xca, 0xa2, 0x86), (0x88, 0xa0, 0x84), (0xe8, 0xa2, 0x86), (0xc8, 0xa0, 0x84)]
        {
            for branch in [0xd0u8, 0x10, 0x30] {
                for start in [0u8, 1, 5, 100, 127, 128, 200, 255] {
                    #[rustfmt::skip]
                    let code = [
                        load, start,
                        count,
                        branch, 0xfd,
                        store, 0x80,
                        0x4c, 0x00, 0xf0,
                    ];
                    let rom = rom_at_f000(&code);
                    let mut skipped = Console::new(&rom, "not an ALE ROM").unwrap();
                    let mut executed = skipped.clone();
                    for round in 0..40 {
                        let mut probe =
                            Probe { bus: &mut skipped.bus, skip: true, skipped: 0, reads: 0 };
                        skipped.cpu.execute(&mut probe, 37);
                        let mut probe =
                            Probe { bus: &mut executed.bus, skip: false, skipped: 0, reads: 0 };
                        executed.cpu.execute(&mut probe, 37);
                        let what = format!("{count:#x} {branch:#x} from {start}, round {round}");
                        assert_eq!(skipped.cpu, executed.cpu, "{what}");
                        assert_eq!(skipped.bus.cycles, executed.bus.cycles, "{what}");
                        assert_eq!(skipped.bus.data_bus, executed.bus.data_bus, "{what}");
                        assert_eq!(skipped.bus.riot.ram, executed.bus.riot.ram, "{what}");
                    }
                    cases += 1;
                }
            }
        }
        assert_eq!(cases, 96);
        // And the shortcut does skip: `LDX #100; DEX; BPL *-1; JMP` over and over, with and
        // without it, ends in the same state after far fewer bus reads.
        let code = [0xa2, 100, 0xca, 0x10, 0xfd, 0x4c, 0x00, 0xf0];
        let rom = rom_at_f000(&code);
        let mut reads = [0; 2];
        let mut ends = Vec::new();
        for (skip, reads) in [true, false].into_iter().zip(&mut reads) {
            let mut console = Console::new(&rom, "not an ALE ROM").unwrap();
            let mut probe = Probe { bus: &mut console.bus, skip, skipped: 0, reads: 0 };
            console.cpu.execute(&mut probe, 10_000);
            *reads = probe.reads;
            ends.push((console.cpu.clone(), console.bus.cycles));
        }
        assert_eq!(ends[0], ends[1]);
        assert!(reads[0] * 10 < reads[1], "{reads:?} reads with and without skipping");
    }
}
