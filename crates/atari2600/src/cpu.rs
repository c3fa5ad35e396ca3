//! The 6507 CPU, as ALE's Stella core emulates it (`M6502Low`, "low compatibility").
//!
//! This is deliberately not a cycle-accurate 6502. ALE runs Stella's low-compatibility core,
//! and matching ALE frame for frame means matching its simplifications:
//! - an instruction's whole base cycle count is added to the system clock right after the
//!   opcode fetch, so every read and write of the instruction happens "at the end" of it (a TIA
//!   write lands at the instruction's last cycle);
//! - page-crossing penalties are added during addressing, before the operand read; taken
//!   branches add theirs after the operand read;
//! - no dummy reads except the few Stella's instruction macros make (JSR, RTS, RTI, PLA, PLP,
//!   BRK), and read-modify-write instructions write once;
//! - `(zp,X)` and `(zp),Y` fetch the pointer's high byte from `pointer + 1` without wrapping in
//!   the zero page, so a pointer at $FF reads its high byte from $100;
//! - the undocumented opcodes follow Stella's formulas (64doc.txt), including decimal-mode ARR
//!   and SBC's table lookups; the twelve JAM opcodes halt the CPU for good.

/// What one instruction did, for the run loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stepped {
    Done,
    /// A write of the instruction made a device request a stop (see [`Bus::stop_requested`]).
    Stop,
    /// A JAM opcode: the CPU halts.
    Jam,
    /// A BNE, BPL or BMI taken back by 5 bytes: possibly a timer-polling loop (see
    /// `Cpu::skip_idle_loop`).
    BackBy5,
    /// The same taken back by 3 bytes: possibly a delay loop (see `Cpu::skip_delay_loop`).
    BackBy3,
}

/// A timer-polling loop the bus found at the CPU's program counter (see
/// [`Bus::idle_iterations`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IdleLoop {
    /// Iterations that certainly go round again.
    pub iterations: u32,
    /// The value the last of them reads.
    pub last: u8,
    /// The loop's read: `LDA abs` (0xAD), `LDX abs` (0xAE), `LDY abs` (0xAC) or `BIT abs`
    /// (0x2C).
    pub load: u8,
    /// The loop's branch: `BNE` (0xD0), `BPL` (0x10) or `BMI` (0x30).
    pub branch: u8,
}

/// What the CPU sees of the machine: the system bus plus the clock.
pub trait Bus {
    /// Reads a byte (a read can have side effects: bank switching, timer flags).
    fn peek(&mut self, addr: u16) -> u8;
    /// Writes a byte. `last_access_was_read` tells the TIA whether WSYNC may halt the CPU.
    fn poke(&mut self, addr: u16, value: u8, last_access_was_read: bool);
    /// Advances the system clock by `cycles` CPU cycles.
    fn add_cycles(&mut self, cycles: u32);
    /// True once a device asked the CPU to stop after the current instruction (end of frame).
    /// Devices ask only when written to: the CPU tests this after its writes alone.
    fn stop_requested(&self) -> bool;
    /// Clears a stop request before a new run.
    fn clear_stop(&mut self);
    /// For the timer-polling loop `LDA/LDX/LDY/BIT addr; BNE/BPL/BMI *-3` at `pc`, whose next
    /// read of `addr` would happen at the current cycle plus `first_read`: how many iterations
    /// (at most `max`), `period` cycles apart, would read without side effects a value on which
    /// the loop certainly goes round again. `None` (the default) when `pc` or `addr` are not
    /// such a loop.
    fn idle_iterations(
        &mut self,
        _pc: u16,
        _first_read: u32,
        _period: u32,
        _max: u32,
    ) -> Option<IdleLoop> {
        None
    }
    /// Sets the data bus as a skipped stretch of execution would have left it.
    fn set_data_bus(&mut self, _value: u8) {}
    /// A read of `addr` done here when it is a plain RAM or ROM read (no side effect but the
    /// data bus, which this sets); `None` (the default), with nothing done, otherwise.
    fn peek_plain(&mut self, _addr: u16) -> Option<u8> {
        None
    }
    /// A write of `value` to `addr` done here when it is a plain RAM write (no side effect but
    /// the data bus, which this sets); false (the default), with nothing done, otherwise.
    fn poke_plain(&mut self, _addr: u16, _value: u8) -> bool {
        false
    }
    /// The instruction bytes at `pc`, `pc + 1` and `pc + 2` (in the low three bytes, the first
    /// lowest) when reading them is three plain ROM reads; `None` (the default) otherwise or
    /// when the bus cannot tell.
    fn code_word(&self, _pc: u16) -> Option<u32> {
        None
    }
    /// The byte at `addr` when reading it is a plain ROM read, without side effect; `None`
    /// (the default) otherwise or when the bus cannot tell.
    fn rom_byte(&self, _addr: u16) -> Option<u8> {
        None
    }
}

/// One opcode's instruction run from its code word, then up to `chain` more (see
/// `Cpu::execute`).
type Handler<B> = fn(&mut Cpu, &mut B, u32, u32) -> Chained;

/// How a chain of instructions run by their handlers ended: the last one's outcome, and how
/// many of the chain's instructions were left to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Chained {
    stepped: Stepped,
    left: u32,
}

/// The instruction of opcode `OP`, whose code bytes are `code` (the opcode in the low byte):
/// the instruction set's one `match` with the opcode fixed, which the compiler folds to that
/// opcode's arm, and its opcode fetch with the opcode known.
///
/// Then, unless the instruction needs the run loop or `chain` is spent, the handler of the
/// next instruction is called from here, as the last thing done. So each opcode's handler has
/// its own indirect jump to the next one, which the processor predicts from the opcode just
/// run, instead of all instructions sharing one in the run loop. That shared jump was so often
/// mispredicted that a quarter to a third of all time was spent on its targets' first
/// instruction; chaining takes 11% to 13% off the time per frame (Breakout, Ms. Pac-Man,
/// Centipede). The optimised build makes the call a jump, so the stack does not grow; were
/// it not to, `chain` bounds the depth (see `MAX_CHAIN`).
fn handler<const OP: u8, B: Bus>(cpu: &mut Cpu, bus: &mut B, code: u32, chain: u32) -> Chained {
    cpu.pc = cpu.pc.wrapping_add(1);
    bus.set_data_bus(OP);
    cpu.ir = OP;
    bus.add_cycles(CYCLES[OP as usize] as u32);
    let stepped = cpu.operate::<true, B>(OP, bus, &mut (code >> 8));
    if stepped == Stepped::Done && chain != 0 {
        if let Some(word) = bus.code_word(cpu.pc) {
            return Handlers::<B>::FROM_CODE[(word & 0xff) as usize](cpu, bus, word, chain - 1);
        }
    }
    Chained { stepped, left: chain }
}

/// `[handler::<16 * HI + 0, B>, ..., handler::<16 * HI + 15, B>]`.
macro_rules! handler_row {
    ($hi:literal) => {
        handler_row!(@ $hi; 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15)
    };
    (@ $hi:literal; $($lo:literal)*) => {
        [$(handler::<{ $hi * 16 + $lo }, B> as Handler<B>),*]
    };
}

/// The handlers for a bus type.
struct Handlers<B>(std::marker::PhantomData<B>);

impl<B: Bus> Handlers<B> {
    /// By opcode: `ROWS` flattened.
    const FROM_CODE: [Handler<B>; 256] = {
        let rows = Self::ROWS;
        let mut flat = [rows[0][0]; 256];
        let mut op = 0;
        while op < 256 {
            flat[op] = rows[op / 16][op % 16];
            op += 1;
        }
        flat
    };
    /// By the opcode's high nibble, then its low one.
    const ROWS: [[Handler<B>; 16]; 16] = [
        handler_row!(0),
        handler_row!(1),
        handler_row!(2),
        handler_row!(3),
        handler_row!(4),
        handler_row!(5),
        handler_row!(6),
        handler_row!(7),
        handler_row!(8),
        handler_row!(9),
        handler_row!(10),
        handler_row!(11),
        handler_row!(12),
        handler_row!(13),
        handler_row!(14),
        handler_row!(15),
    ];
}

/// The most instructions one handler chain runs before returning to `Cpu::execute`'s loop.
/// It bounds the stack depth should the compiler not turn the handlers' calls into jumps
/// (nothing obliges it to, and an unoptimised build may not), small enough for any thread's
/// stack; returning to the loop this rarely costs nothing measurable.
const MAX_CHAIN: u32 = 64;

/// Base cycle counts per opcode (Stella's `ourInstructionProcessorCycleTable`).
#[rustfmt::skip]
const CYCLES: [u8; 256] = [
    7, 6, 2, 8, 3, 3, 5, 5, 3, 2, 2, 2, 4, 4, 6, 6,
    2, 5, 2, 8, 4, 4, 6, 6, 2, 4, 2, 7, 4, 4, 7, 7,
    6, 6, 2, 8, 3, 3, 5, 5, 4, 2, 2, 2, 4, 4, 6, 6,
    2, 5, 2, 8, 4, 4, 6, 6, 2, 4, 2, 7, 4, 4, 7, 7,
    6, 6, 2, 8, 3, 3, 5, 5, 3, 2, 2, 2, 3, 4, 6, 6,
    2, 5, 2, 8, 4, 4, 6, 6, 2, 4, 2, 7, 4, 4, 7, 7,
    6, 6, 2, 8, 3, 3, 5, 5, 4, 2, 2, 2, 5, 4, 6, 6,
    2, 5, 2, 8, 4, 4, 6, 6, 2, 4, 2, 7, 4, 4, 7, 7,
    2, 6, 2, 6, 3, 3, 3, 3, 2, 2, 2, 2, 4, 4, 4, 4,
    2, 6, 2, 6, 4, 4, 4, 4, 2, 5, 2, 5, 5, 5, 5, 5,
    2, 6, 2, 6, 3, 3, 3, 4, 2, 2, 2, 2, 4, 4, 4, 4,
    2, 5, 2, 5, 4, 4, 4, 4, 2, 4, 2, 4, 4, 4, 4, 4,
    2, 6, 2, 8, 3, 3, 5, 5, 2, 2, 2, 2, 4, 4, 6, 6,
    2, 5, 2, 8, 4, 4, 6, 6, 2, 4, 2, 7, 4, 4, 7, 7,
    2, 6, 2, 8, 3, 3, 5, 5, 2, 2, 2, 2, 4, 4, 6, 6,
    2, 5, 2, 8, 4, 4, 6, 6, 2, 4, 2, 7, 4, 4, 7, 7,
];

/// Stella's BCD tables, `[0]` decodes a packed BCD byte to binary, `[1]` encodes binary to BCD.
/// They are one flat array because Stella's decimal SBC can index `[1]` with a negative
/// number, which lands in `[0]`; we reproduce that read instead of its undefined behaviour.
const fn bcd_tables() -> [u8; 512] {
    let mut t = [0u8; 512];
    let mut i = 0;
    while i < 256 {
        t[i] = ((i >> 4) * 10 + (i & 0x0f)) as u8;
        t[256 + i] = ((((i % 100) / 10) << 4) | (i % 10)) as u8;
        i += 1;
    }
    t
}
const BCD: [u8; 512] = bcd_tables();

fn bcd_decode(v: u8) -> i32 {
    BCD[v as usize] as i32
}

/// `ourBCDTable[1][i]` for any `i` in -256..256 (see [`BCD`]).
fn bcd_encode(i: i32) -> u8 {
    BCD[(256 + i) as usize]
}

/// The CPU registers and flags.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cpu {
    pub a: u8,
    pub x: u8,
    pub y: u8,
    pub sp: u8,
    pub pc: u16,
    /// The last opcode fetched.
    pub ir: u8,
    pub n: bool,
    pub v: bool,
    pub b: bool,
    pub d: bool,
    pub i: bool,
    /// Stella keeps Z inverted: `not_z` is true when the last result was non-zero.
    pub not_z: bool,
    pub c: bool,
    /// Set by a JAM opcode; the CPU then executes nothing until the next reset.
    pub jammed: bool,
    /// Set by a write of the current instruction after which a device requested a stop; the
    /// instruction then ends with `Stepped::Stop`. The stop request is tested after writes
    /// only, and instructions that make none never test it.
    stopping: bool,
}

impl Default for Cpu {
    fn default() -> Self {
        Cpu {
            a: 0,
            x: 0,
            y: 0,
            sp: 0xff,
            pc: 0,
            ir: 0,
            n: false,
            v: false,
            b: true,
            d: false,
            i: false,
            not_z: true,
            c: false,
            jammed: false,
            stopping: false,
        }
    }
}

impl Cpu {
    /// Power-on/reset: registers cleared, SP = $FF, P = $20, PC from the reset vector.
    pub fn reset<B: Bus>(&mut self, bus: &mut B) {
        *self = Cpu::default();
        self.set_ps(0x20);
        let lo = bus.peek(0xfffc) as u16;
        let hi = bus.peek(0xfffd) as u16;
        self.pc = lo | (hi << 8);
    }

    /// The status register as pushed on the stack (B always set on the 6507).
    #[inline(always)]
    pub fn ps(&self) -> u8 {
        let mut ps = 0x20;
        if self.n {
            ps |= 0x80;
        }
        if self.v {
            ps |= 0x40;
        }
        if self.b {
            ps |= 0x10;
        }
        if self.d {
            ps |= 0x08;
        }
        if self.i {
            ps |= 0x04;
        }
        if !self.not_z {
            ps |= 0x02;
        }
        if self.c {
            ps |= 0x01;
        }
        ps
    }

    #[inline(always)]
    pub fn set_ps(&mut self, ps: u8) {
        self.n = ps & 0x80 != 0;
        self.v = ps & 0x40 != 0;
        self.b = true;
        self.d = ps & 0x08 != 0;
        self.i = ps & 0x04 != 0;
        self.not_z = ps & 0x02 == 0;
        self.c = ps & 0x01 != 0;
    }

    #[inline(always)]
    fn peek<B: Bus>(&mut self, bus: &mut B, addr: u16) -> u8 {
        bus.peek(addr)
    }

    /// What is left of a read instruction (`read!`) whose operand is not plain RAM or ROM, its
    /// last step: out of line, so that the handler's fast path (almost every read) saves no
    /// host registers for it.
    #[inline(never)]
    fn read_through_bus<B: Bus>(
        &mut self,
        bus: &mut B,
        addr: u16,
        apply: impl FnOnce(&mut Cpu, u8),
    ) -> Stepped {
        let v = self.peek(bus, addr);
        apply(self, v);
        Stepped::Done
    }

    /// `read_through_bus` for a read-modify-write instruction.
    #[inline(never)]
    fn modify_through_bus<B: Bus>(
        &mut self,
        bus: &mut B,
        addr: u16,
        modify: impl FnOnce(&mut Cpu, u8) -> u8,
    ) -> Stepped {
        let v = self.peek(bus, addr);
        let r = modify(self, v);
        self.write_through_bus(bus, addr, r)
    }

    /// A store instruction's write, its last step: RAM first, then the general path. Both are
    /// inline, so that each store opcode's handler has its own indirect call to the TIA's
    /// register functions, which the processor predicts from the path that led to it, as it
    /// does the handlers' own jumps (see `handler`); 4% to 6% less time per frame than with one
    /// call site shared by all stores (Breakout, Ms. Pac-Man, Seaquest, Centipede). Reads stay
    /// out of line: inline, they cost 2% more host instructions for no time saved.
    #[inline(always)]
    fn store<B: Bus>(&mut self, bus: &mut B, addr: u16, value: u8) -> Stepped {
        if bus.poke_plain(addr, value) {
            Stepped::Done
        } else {
            self.write_through_bus(bus, addr, value)
        }
    }

    #[inline(always)]
    fn write_through_bus<B: Bus>(&mut self, bus: &mut B, addr: u16, value: u8) -> Stepped {
        bus.poke(addr, value, true);
        if bus.stop_requested() {
            Stepped::Stop
        } else {
            Stepped::Done
        }
    }

    /// A write that follows a read within the instruction, which is every write but the
    /// second and third pushes of JSR and BRK (see `push_after_write`).
    #[inline(always)]
    fn poke<B: Bus>(&mut self, bus: &mut B, addr: u16, value: u8) {
        bus.poke(addr, value, true);
        self.stop_if_requested(bus);
    }

    /// Ends the run after this instruction if the write just made asked for it (see
    /// `stopping`). Only writes do: the TIA requests the stop when VSYNC is written or a frame
    /// overruns.
    #[inline(always)]
    fn stop_if_requested<B: Bus>(&mut self, bus: &B) {
        self.stopping |= bus.stop_requested();
    }

    #[inline(always)]
    fn fetch<const ROM: bool, B: Bus>(&mut self, bus: &mut B, code: &mut u32) -> u8 {
        // PC moves on before the read, so that it need not be reloaded after the bus access.
        let pc = self.pc;
        self.pc = pc.wrapping_add(1);
        if ROM {
            // The next byte of the instruction's code word (see `execute`): the read it stands for
            // has no side effect but leaving the byte on the data bus.
            let b = *code as u8;
            *code >>= 8;
            bus.set_data_bus(b);
            b
        } else {
            self.peek(bus, pc)
        }
    }

    #[inline(always)]
    fn fetch16<const ROM: bool, B: Bus>(&mut self, bus: &mut B, code: &mut u32) -> u16 {
        let lo = self.fetch::<ROM, _>(bus, code) as u16;
        let hi = self.fetch::<ROM, _>(bus, code) as u16;
        lo | (hi << 8)
    }

    /// Reads a 16-bit pointer at `ptr` and `ptr + 1`, the latter not wrapped to the zero page.
    #[inline(always)]
    fn pointer<B: Bus>(&mut self, bus: &mut B, ptr: u8) -> u16 {
        let lo = self.peek(bus, ptr as u16) as u16;
        let hi = self.peek(bus, ptr as u16 + 1) as u16;
        lo | (hi << 8)
    }

    // Effective addresses. `penalty` adds the page-crossing cycle of the read forms.
    #[inline(always)]
    fn zp<const ROM: bool, B: Bus>(&mut self, bus: &mut B, code: &mut u32) -> u16 {
        self.fetch::<ROM, _>(bus, code) as u16
    }
    #[inline(always)]
    fn zpx<const ROM: bool, B: Bus>(&mut self, bus: &mut B, code: &mut u32) -> u16 {
        self.fetch::<ROM, _>(bus, code).wrapping_add(self.x) as u16
    }
    #[inline(always)]
    fn zpy<const ROM: bool, B: Bus>(&mut self, bus: &mut B, code: &mut u32) -> u16 {
        self.fetch::<ROM, _>(bus, code).wrapping_add(self.y) as u16
    }
    #[inline(always)]
    fn abs<const ROM: bool, B: Bus>(&mut self, bus: &mut B, code: &mut u32) -> u16 {
        self.fetch16::<ROM, _>(bus, code)
    }
    #[inline(always)]
    fn indexed<B: Bus>(&mut self, bus: &mut B, base: u16, index: u8, penalty: bool) -> u16 {
        let addr = base.wrapping_add(index as u16);
        if penalty && (base ^ addr) & 0xff00 != 0 {
            bus.add_cycles(1);
        }
        addr
    }
    #[inline(always)]
    fn absx<const ROM: bool, B: Bus>(&mut self, bus: &mut B, code: &mut u32, penalty: bool) -> u16 {
        let base = self.fetch16::<ROM, _>(bus, code);
        self.indexed(bus, base, self.x, penalty)
    }
    #[inline(always)]
    fn absy<const ROM: bool, B: Bus>(&mut self, bus: &mut B, code: &mut u32, penalty: bool) -> u16 {
        let base = self.fetch16::<ROM, _>(bus, code);
        self.indexed(bus, base, self.y, penalty)
    }
    #[inline(always)]
    fn indx<const ROM: bool, B: Bus>(&mut self, bus: &mut B, code: &mut u32) -> u16 {
        let ptr = self.fetch::<ROM, _>(bus, code).wrapping_add(self.x);
        self.pointer(bus, ptr)
    }
    #[inline(always)]
    fn indy<const ROM: bool, B: Bus>(&mut self, bus: &mut B, code: &mut u32, penalty: bool) -> u16 {
        let ptr = self.fetch::<ROM, _>(bus, code);
        let base = self.pointer(bus, ptr);
        self.indexed(bus, base, self.y, penalty)
    }

    #[inline(always)]
    fn set_nz(&mut self, v: u8) {
        self.not_z = v != 0;
        self.n = v & 0x80 != 0;
    }

    #[inline(always)]
    fn push<B: Bus>(&mut self, bus: &mut B, v: u8) {
        self.poke(bus, 0x0100 + self.sp as u16, v);
        self.sp = self.sp.wrapping_sub(1);
    }

    /// A push right after another write (JSR's and BRK's later pushes): the TIA sees that the
    /// CPU's previous access was not a read, so WSYNC would not halt it.
    #[inline(always)]
    fn push_after_write<B: Bus>(&mut self, bus: &mut B, v: u8) {
        bus.poke(0x0100 + self.sp as u16, v, false);
        self.stop_if_requested(bus);
        self.sp = self.sp.wrapping_sub(1);
    }

    #[inline(always)]
    fn adc(&mut self, operand: u8) {
        let carry = self.c as i32;
        if !self.d {
            let sum = (self.a as i8 as i32) + (operand as i8 as i32) + carry;
            self.v = !(-128..=127).contains(&sum);
            let sum = self.a as i32 + operand as i32 + carry;
            self.a = sum as u8;
            self.c = sum > 0xff;
            self.set_nz(self.a);
        } else {
            let old_a = self.a;
            let sum = bcd_decode(self.a) + bcd_decode(operand) + carry;
            self.c = sum > 99;
            self.a = bcd_encode(sum & 0xff);
            self.set_nz(self.a);
            self.v = ((old_a ^ self.a) & 0x80 != 0) && ((self.a ^ operand) & 0x80 != 0);
        }
    }

    #[inline(always)]
    fn sbc(&mut self, operand: u8) {
        let old_a = self.a;
        if !self.d {
            let inverted = !operand;
            let carry = self.c as i32;
            let diff = (self.a as i8 as i32) + (inverted as i8 as i32) + carry;
            self.v = !(-128..=127).contains(&diff);
            let diff = self.a as i32 + inverted as i32 + carry;
            self.a = diff as u8;
            self.c = diff > 0xff;
            self.set_nz(self.a);
        } else {
            let borrow = if self.c { 0 } else { 1 };
            let mut diff = bcd_decode(self.a) - bcd_decode(operand) - borrow;
            if diff < 0 {
                diff += 100;
            }
            self.a = bcd_encode(diff);
            self.set_nz(self.a);
            self.c = old_a as i32 >= operand as i32 + borrow;
            self.v = ((old_a ^ self.a) & 0x80 != 0) && ((self.a ^ operand) & 0x80 != 0);
        }
    }

    #[inline(always)]
    fn compare(&mut self, reg: u8, operand: u8) {
        let value = (reg as u16).wrapping_sub(operand as u16);
        self.not_z = value != 0;
        self.n = value & 0x0080 != 0;
        self.c = value & 0x0100 == 0;
    }

    #[inline(always)]
    fn asl(&mut self, v: u8) -> u8 {
        self.c = v & 0x80 != 0;
        let r = v << 1;
        self.set_nz(r);
        r
    }
    #[inline(always)]
    fn lsr(&mut self, v: u8) -> u8 {
        self.c = v & 0x01 != 0;
        let r = v >> 1;
        self.set_nz(r);
        r
    }
    #[inline(always)]
    fn rol(&mut self, v: u8) -> u8 {
        let old_c = self.c as u8;
        self.c = v & 0x80 != 0;
        let r = (v << 1) | old_c;
        self.set_nz(r);
        r
    }
    #[inline(always)]
    fn ror(&mut self, v: u8) -> u8 {
        let old_c = if self.c { 0x80 } else { 0 };
        self.c = v & 0x01 != 0;
        let r = (v >> 1) | old_c;
        self.set_nz(r);
        r
    }

    #[inline(always)]
    fn arr(&mut self, operand: u8) {
        if !self.d {
            let t = self.a & operand;
            self.a = (t >> 1) | if self.c { 0x80 } else { 0 };
            self.c = self.a & 0x40 != 0;
            self.v = ((self.a & 0x40) ^ ((self.a & 0x20) << 1)) != 0;
            self.set_nz(self.a);
        } else {
            let value = self.a & operand;
            self.a = (value >> 1) | if self.c { 0x80 } else { 0 };
            self.n = self.c;
            self.not_z = self.a != 0;
            self.v = (value ^ self.a) & 0x40 != 0;
            if (value & 0x0f) as u16 + (value & 0x01) as u16 > 0x05 {
                self.a = (self.a & 0xf0) | (self.a.wrapping_add(0x06) & 0x0f);
            }
            if (value & 0xf0) as u16 + (value & 0x10) as u16 > 0x50 {
                self.a = self.a.wrapping_add(0x60);
                self.c = true;
            } else {
                self.c = false;
            }
        }
    }

    /// A branch.
    #[inline(always)]
    fn branch<const ROM: bool, B: Bus>(&mut self, bus: &mut B, code: &mut u32, taken: bool) {
        self.loop_branch::<ROM, _>(bus, code, taken);
    }

    /// A branch that can close a loop worth skipping: BNE, BPL or BMI taken back by 5 bytes
    /// (to the start of a possible `LDA abs; BNE` polling loop, or one of its kin) or by 3 (a
    /// delay loop such as `DEX; BPL`).
    #[inline(always)]
    fn loop_branch<const ROM: bool, B: Bus>(
        &mut self,
        bus: &mut B,
        code: &mut u32,
        taken: bool,
    ) -> Stepped {
        let offset = self.fetch::<ROM, _>(bus, code);
        if !taken {
            return Stepped::Done;
        }
        let target = self.pc.wrapping_add(offset as i8 as u16);
        bus.add_cycles(if (self.pc ^ target) & 0xff00 != 0 { 2 } else { 1 });
        self.pc = target;
        match offset {
            0xfb => Stepped::BackBy5,
            0xfd => Stepped::BackBy3,
            _ => Stepped::Done,
        }
    }

    /// Runs up to `count` instructions, or until a device requests a stop (the TIA does at the
    /// end of a frame). Returns false when the CPU is jammed.
    pub fn execute<B: Bus>(&mut self, bus: &mut B, count: u32) -> bool {
        if self.jammed {
            return false;
        }
        bus.clear_stop();
        let mut left = count;
        while left > 0 {
            // When the whole instruction lies in plain ROM (almost always), its code bytes are
            // read at once and the instruction runs in its opcode's own small function, from
            // them instead of reading each byte through the bus; that function goes on to the
            // next such instructions itself, up to `chain` more. (One `match` over all
            // opcodes inlined into this loop, as before, left the compiler spilling and
            // reloading the bus's fields around every instruction: 9% more host instructions
            // per frame on Ms. Pac-Man, and no faster.)
            let chain = left.min(MAX_CHAIN);
            left -= chain;
            let end = match bus.code_word(self.pc) {
                Some(word) => {
                    Handlers::<B>::FROM_CODE[(word & 0xff) as usize](self, bus, word, chain - 1)
                }
                None => Chained { stepped: self.step(bus), left: chain - 1 },
            };
            left += end.left;
            if end.stepped != Stepped::Done {
                match self.after_step(end.stepped, bus, left) {
                    Some(l) => left = l,
                    None => break,
                }
            }
        }
        !self.jammed
    }

    /// What `execute` does after an instruction that did more than `Done`: how many
    /// instructions are left to run, or `None` to end the run. Out of line, so that the run
    /// loop tests one value after each instruction.
    #[cold]
    #[inline(never)]
    fn after_step<B: Bus>(&mut self, stepped: Stepped, bus: &mut B, left: u32) -> Option<u32> {
        match stepped {
            Stepped::Done => Some(left),
            Stepped::Stop => None,
            Stepped::Jam => {
                self.jammed = true;
                None
            }
            // A taken `BNE/BPL/BMI *-3` may close a loop that polls the RIOT timer; its
            // iterations until the timer is about to change the outcome are skipped at once.
            Stepped::BackBy5 if left >= 2 => Some(left - self.skip_idle_loop(bus, left / 2) * 2),
            // A taken `BNE/BPL/BMI *-1` may close a delay loop counting X or Y.
            Stepped::BackBy3 if left >= 2 => Some(left - self.skip_delay_loop(bus, left / 2) * 2),
            Stepped::BackBy5 | Stepped::BackBy3 => Some(left),
        }
    }

    /// `LDA abs; BNE *-3` (or the same with LDX or LDY, as Venture waits) waiting for INTIM to
    /// reach zero is a large share of what Atari games execute; others wait with BPL or BMI
    /// (Wizard of Wor and Tutankham, on the timer's sign) or test the interrupt flag with `BIT
    /// TIMINT; BPL` (Atlantis). While the outcome cannot change, each iteration only reads the
    /// timer or its flag (no side effect before the timer expires) and branches back: skipping
    /// them all at once, with the cycles, registers, flags and data bus they would have left, is
    /// exact. Returns the iterations skipped (at most `max`).
    #[inline(always)]
    fn skip_idle_loop<B: Bus>(&mut self, bus: &mut B, max: u32) -> u32 {
        let pc = self.pc;
        // Branch back by 5 bytes, from PC + 5 (the branch's end) to the load at PC.
        let period = if (pc ^ pc.wrapping_add(5)) & 0xff00 != 0 { 8 } else { 7 };
        let Some(idle) = bus.idle_iterations(pc, 4, period, max) else {
            return 0;
        };
        let n = idle.iterations;
        if n == 0 {
            return 0;
        }
        bus.add_cycles(n * period);
        bus.set_data_bus(0xfb); // the branch's operand, the last byte each iteration fetches
        match idle.load {
            0x2c => self.bit(idle.last),
            0xae => self.ldx(idle.last),
            0xac => self.ldy(idle.last),
            _ => self.lda(idle.last),
        }
        self.ir = idle.branch;
        n
    }

    /// `DEX; BPL *-1` and its kin (DEY, INX or INY; BNE, BPL or BMI) wait a number of cycles
    /// by counting a register. Each iteration touches only that register, the flags and the
    /// clock, and fetches two bytes of code, so when those are plain ROM (no side effect)
    /// skipping every iteration that branches back again, with the register, flags, cycles and
    /// data bus they would have left, is exact. Returns the iterations skipped (at most `max`).
    #[inline(always)]
    fn skip_delay_loop<B: Bus>(&mut self, bus: &mut B, max: u32) -> u32 {
        let pc = self.pc;
        let (Some(count), Some(branch), Some(0xfd)) =
            (bus.rom_byte(pc), bus.rom_byte(pc.wrapping_add(1)), bus.rom_byte(pc.wrapping_add(2)))
        else {
            return 0;
        };
        let (counts_x, step) = match count {
            0xca => (true, 0xff),  // DEX
            0x88 => (false, 0xff), // DEY
            0xe8 => (true, 0x01),  // INX
            0xc8 => (false, 0x01), // INY
            _ => return 0,
        };
        let again = |v: u8| match branch {
            0xd0 => v != 0,
            0x10 => v & 0x80 == 0,
            0x30 => v & 0x80 != 0,
            _ => false,
        };
        // Each branch fails on some value, so this stops within 255 iterations.
        let mut v = if counts_x { self.x } else { self.y };
        let mut n = 0;
        while n < max && again(v.wrapping_add(step)) {
            v = v.wrapping_add(step);
            n += 1;
        }
        if n == 0 {
            return 0;
        }
        // The count (2 cycles) and the taken branch (3, or 4 across a page).
        let period = if (pc ^ pc.wrapping_add(3)) & 0xff00 != 0 { 6 } else { 5 };
        bus.add_cycles(n * period);
        bus.set_data_bus(0xfd); // the branch's operand, the last byte each iteration fetches
        if counts_x {
            self.ldx(v);
        } else {
            self.ldy(v);
        }
        self.ir = branch;
        n
    }

    /// Executes one instruction, every access through the bus: what `execute` does for its
    /// rare instructions whose code is not all plain ROM, kept out of its loop.
    #[inline(never)]
    pub fn step<B: Bus>(&mut self, bus: &mut B) -> Stepped {
        let code = &mut 0;
        let op = self.fetch::<false, _>(bus, code);
        self.ir = op;
        bus.add_cycles(CYCLES[op as usize] as u32);
        self.operate::<false, B>(op, bus, code)
    }

    /// The instruction of opcode `op`, after its opcode fetch. With `ROM`, its remaining code
    /// bytes are `code` (the next one lowest) instead of reads through the bus.
    #[inline(always)]
    fn operate<const ROM: bool, B: Bus>(&mut self, op: u8, bus: &mut B, code: &mut u32) -> Stepped {
        // Cleared here and tested at the end: in an instruction without writes the compiler
        // sees it still clear and drops the test.
        self.stopping = false;

        // Read-modify-write through an effective address: the instruction's last steps (see
        // `read_through_bus`).
        macro_rules! rmw {
            ($addr:expr, $f:expr) => {{
                let addr = $addr;
                match bus.peek_plain(addr) {
                    Some(v) => {
                        #[allow(clippy::redundant_closure_call)]
                        let r = ($f)(&mut *self, v);
                        return self.store(bus, addr, r);
                    }
                    None => return self.modify_through_bus(bus, addr, $f),
                }
            }};
        }
        // Read the immediate operand (the next code byte) and apply it.
        macro_rules! imm {
            ($f:expr) => {{
                let v = self.fetch::<ROM, _>(bus, code);
                #[allow(clippy::redundant_closure_call)]
                ($f)(&mut *self, v);
            }};
        }
        // Read an operand through an effective address and apply it: the instruction's last
        // step (see `read_through_bus`).
        macro_rules! read {
            ($addr:expr, $f:expr) => {{
                let addr = $addr;
                match bus.peek_plain(addr) {
                    #[allow(clippy::redundant_closure_call)]
                    Some(v) => ($f)(&mut *self, v),
                    None => return self.read_through_bus(bus, addr, $f),
                }
            }};
        }

        match op {
            // ---- loads, stores, transfers
            0xa9 => imm!(|c: &mut Cpu, v| c.lda(v)),
            0xa5 => read!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.lda(v)),
            0xb5 => read!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.lda(v)),
            0xad => read!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.lda(v)),
            0xbd => read!(self.absx::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.lda(v)),
            0xb9 => read!(self.absy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.lda(v)),
            0xa1 => read!(self.indx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.lda(v)),
            0xb1 => read!(self.indy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.lda(v)),

            0xa2 => imm!(|c: &mut Cpu, v| c.ldx(v)),
            0xa6 => read!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.ldx(v)),
            0xb6 => read!(self.zpy::<ROM, _>(bus, code), |c: &mut Cpu, v| c.ldx(v)),
            0xae => read!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.ldx(v)),
            0xbe => read!(self.absy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.ldx(v)),

            0xa0 => imm!(|c: &mut Cpu, v| c.ldy(v)),
            0xa4 => read!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.ldy(v)),
            0xb4 => read!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.ldy(v)),
            0xac => read!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.ldy(v)),
            0xbc => read!(self.absx::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.ldy(v)),

            0x85 => {
                let a = self.zp::<ROM, _>(bus, code);
                return self.store(bus, a, self.a);
            }
            0x95 => {
                let a = self.zpx::<ROM, _>(bus, code);
                return self.store(bus, a, self.a);
            }
            0x8d => {
                let a = self.abs::<ROM, _>(bus, code);
                return self.store(bus, a, self.a);
            }
            0x9d => {
                let a = self.absx::<ROM, _>(bus, code, false);
                return self.store(bus, a, self.a);
            }
            0x99 => {
                let a = self.absy::<ROM, _>(bus, code, false);
                return self.store(bus, a, self.a);
            }
            0x81 => {
                let a = self.indx::<ROM, _>(bus, code);
                return self.store(bus, a, self.a);
            }
            0x91 => {
                let a = self.indy::<ROM, _>(bus, code, false);
                return self.store(bus, a, self.a);
            }
            0x86 => {
                let a = self.zp::<ROM, _>(bus, code);
                return self.store(bus, a, self.x);
            }
            0x96 => {
                let a = self.zpy::<ROM, _>(bus, code);
                return self.store(bus, a, self.x);
            }
            0x8e => {
                let a = self.abs::<ROM, _>(bus, code);
                return self.store(bus, a, self.x);
            }
            0x84 => {
                let a = self.zp::<ROM, _>(bus, code);
                return self.store(bus, a, self.y);
            }
            0x94 => {
                let a = self.zpx::<ROM, _>(bus, code);
                return self.store(bus, a, self.y);
            }
            0x8c => {
                let a = self.abs::<ROM, _>(bus, code);
                return self.store(bus, a, self.y);
            }

            0xaa => {
                self.x = self.a;
                self.set_nz(self.x)
            }
            0xa8 => {
                self.y = self.a;
                self.set_nz(self.y)
            }
            0xba => {
                self.x = self.sp;
                self.set_nz(self.x)
            }
            0x8a => {
                self.a = self.x;
                self.set_nz(self.a)
            }
            0x9a => self.sp = self.x,
            0x98 => {
                self.a = self.y;
                self.set_nz(self.a)
            }

            // ---- logic and arithmetic
            0x09 => imm!(|c: &mut Cpu, v| c.ora(v)),
            0x05 => read!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.ora(v)),
            0x15 => read!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.ora(v)),
            0x0d => read!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.ora(v)),
            0x1d => read!(self.absx::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.ora(v)),
            0x19 => read!(self.absy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.ora(v)),
            0x01 => read!(self.indx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.ora(v)),
            0x11 => read!(self.indy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.ora(v)),

            0x29 => imm!(|c: &mut Cpu, v| c.and(v)),
            0x25 => read!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.and(v)),
            0x35 => read!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.and(v)),
            0x2d => read!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.and(v)),
            0x3d => read!(self.absx::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.and(v)),
            0x39 => read!(self.absy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.and(v)),
            0x21 => read!(self.indx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.and(v)),
            0x31 => read!(self.indy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.and(v)),

            0x49 => imm!(|c: &mut Cpu, v| c.eor(v)),
            0x45 => read!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.eor(v)),
            0x55 => read!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.eor(v)),
            0x4d => read!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.eor(v)),
            0x5d => read!(self.absx::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.eor(v)),
            0x59 => read!(self.absy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.eor(v)),
            0x41 => read!(self.indx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.eor(v)),
            0x51 => read!(self.indy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.eor(v)),

            0x69 => imm!(|c: &mut Cpu, v| c.adc(v)),
            0x65 => read!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.adc(v)),
            0x75 => read!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.adc(v)),
            0x6d => read!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.adc(v)),
            0x7d => read!(self.absx::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.adc(v)),
            0x79 => read!(self.absy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.adc(v)),
            0x61 => read!(self.indx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.adc(v)),
            0x71 => read!(self.indy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.adc(v)),

            0xe9 | 0xeb => imm!(|c: &mut Cpu, v| c.sbc(v)),
            0xe5 => read!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.sbc(v)),
            0xf5 => read!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.sbc(v)),
            0xed => read!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.sbc(v)),
            0xfd => read!(self.absx::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.sbc(v)),
            0xf9 => read!(self.absy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.sbc(v)),
            0xe1 => read!(self.indx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.sbc(v)),
            0xf1 => read!(self.indy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.sbc(v)),

            0xc9 => imm!(|c: &mut Cpu, v| c.compare(c.a, v)),
            0xc5 => read!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.compare(c.a, v)),
            0xd5 => read!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.compare(c.a, v)),
            0xcd => read!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.compare(c.a, v)),
            0xdd => read!(self.absx::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.compare(c.a, v)),
            0xd9 => read!(self.absy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.compare(c.a, v)),
            0xc1 => read!(self.indx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.compare(c.a, v)),
            0xd1 => read!(self.indy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.compare(c.a, v)),
            0xe0 => imm!(|c: &mut Cpu, v| c.compare(c.x, v)),
            0xe4 => read!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.compare(c.x, v)),
            0xec => read!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.compare(c.x, v)),
            0xc0 => imm!(|c: &mut Cpu, v| c.compare(c.y, v)),
            0xc4 => read!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.compare(c.y, v)),
            0xcc => read!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.compare(c.y, v)),

            0x24 => read!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.bit(v)),
            0x2c => read!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.bit(v)),

            // ---- shifts and increments (read-modify-write, and the accumulator forms)
            0x0a => self.a = self.asl(self.a),
            0x06 => rmw!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.asl(v)),
            0x16 => rmw!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.asl(v)),
            0x0e => rmw!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.asl(v)),
            0x1e => rmw!(self.absx::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.asl(v)),
            0x4a => self.a = self.lsr(self.a),
            0x46 => rmw!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.lsr(v)),
            0x56 => rmw!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.lsr(v)),
            0x4e => rmw!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.lsr(v)),
            0x5e => rmw!(self.absx::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.lsr(v)),
            0x2a => self.a = self.rol(self.a),
            0x26 => rmw!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.rol(v)),
            0x36 => rmw!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.rol(v)),
            0x2e => rmw!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.rol(v)),
            0x3e => rmw!(self.absx::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.rol(v)),
            0x6a => self.a = self.ror(self.a),
            0x66 => rmw!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.ror(v)),
            0x76 => rmw!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.ror(v)),
            0x6e => rmw!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.ror(v)),
            0x7e => rmw!(self.absx::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.ror(v)),
            0xe6 => rmw!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.inc(v)),
            0xf6 => rmw!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.inc(v)),
            0xee => rmw!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.inc(v)),
            0xfe => rmw!(self.absx::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.inc(v)),
            0xc6 => rmw!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.dec(v)),
            0xd6 => rmw!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.dec(v)),
            0xce => rmw!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.dec(v)),
            0xde => rmw!(self.absx::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.dec(v)),
            0xe8 => {
                self.x = self.x.wrapping_add(1);
                self.set_nz(self.x)
            }
            0xc8 => {
                self.y = self.y.wrapping_add(1);
                self.set_nz(self.y)
            }
            0xca => {
                self.x = self.x.wrapping_sub(1);
                self.set_nz(self.x)
            }
            0x88 => {
                self.y = self.y.wrapping_sub(1);
                self.set_nz(self.y)
            }

            // ---- flags
            0x18 => self.c = false,
            0x38 => self.c = true,
            0xd8 => self.d = false,
            0xf8 => self.d = true,
            0x58 => self.i = false,
            0x78 => self.i = true,
            0xb8 => self.v = false,

            // ---- branches
            0x10 => return self.loop_branch::<ROM, _>(bus, code, !self.n),
            0x30 => return self.loop_branch::<ROM, _>(bus, code, self.n),
            0x50 => {
                self.branch::<ROM, _>(bus, code, !self.v);
            }
            0x70 => {
                self.branch::<ROM, _>(bus, code, self.v);
            }
            0x90 => {
                self.branch::<ROM, _>(bus, code, !self.c);
            }
            0xb0 => {
                self.branch::<ROM, _>(bus, code, self.c);
            }
            0xd0 => return self.loop_branch::<ROM, _>(bus, code, self.not_z),
            0xf0 => {
                self.branch::<ROM, _>(bus, code, !self.not_z);
            }

            // ---- jumps, subroutines, stack
            0x4c => self.pc = self.abs::<ROM, _>(bus, code),
            0x6c => {
                let addr = self.fetch16::<ROM, _>(bus, code);
                // The 6502's indirect JMP does not carry into the high byte of the pointer.
                let high = if (addr ^ addr.wrapping_add(1)) & 0xff00 != 0 {
                    addr & 0xff00
                } else {
                    addr.wrapping_add(1)
                };
                let lo = self.peek(bus, addr) as u16;
                let hi = self.peek(bus, high) as u16;
                self.pc = lo | (hi << 8);
            }
            0x20 => {
                let low = self.fetch::<ROM, _>(bus, code) as u16;
                self.peek(bus, 0x0100 + self.sp as u16);
                self.push(bus, (self.pc >> 8) as u8);
                self.push_after_write(bus, self.pc as u8);
                let hi = self.peek(bus, self.pc) as u16;
                self.pc = low | (hi << 8);
            }
            0x60 => {
                self.peek(bus, 0x0100 + self.sp as u16);
                self.sp = self.sp.wrapping_add(1);
                let lo = self.peek(bus, 0x0100 + self.sp as u16) as u16;
                self.sp = self.sp.wrapping_add(1);
                let hi = self.peek(bus, 0x0100 + self.sp as u16) as u16;
                self.pc = lo | (hi << 8);
                // A read at the return address (not part of this instruction's code word).
                self.fetch::<false, _>(bus, code);
            }
            0x40 => {
                self.peek(bus, 0x0100 + self.sp as u16);
                self.sp = self.sp.wrapping_add(1);
                let ps = self.peek(bus, 0x0100 + self.sp as u16);
                self.set_ps(ps);
                self.sp = self.sp.wrapping_add(1);
                let lo = self.peek(bus, 0x0100 + self.sp as u16) as u16;
                self.sp = self.sp.wrapping_add(1);
                let hi = self.peek(bus, 0x0100 + self.sp as u16) as u16;
                self.pc = lo | (hi << 8);
            }
            0x00 => {
                self.fetch::<ROM, _>(bus, code);
                self.b = true;
                self.push(bus, (self.pc >> 8) as u8);
                self.push_after_write(bus, self.pc as u8);
                self.push_after_write(bus, self.ps());
                self.i = true;
                let lo = self.peek(bus, 0xfffe) as u16;
                let hi = self.peek(bus, 0xffff) as u16;
                self.pc = lo | (hi << 8);
            }
            0x48 => self.push(bus, self.a),
            0x08 => self.push(bus, self.ps()),
            0x68 => {
                self.peek(bus, 0x0100 + self.sp as u16);
                self.sp = self.sp.wrapping_add(1);
                self.a = self.peek(bus, 0x0100 + self.sp as u16);
                self.set_nz(self.a);
            }
            0x28 => {
                self.peek(bus, 0x0100 + self.sp as u16);
                self.sp = self.sp.wrapping_add(1);
                let ps = self.peek(bus, 0x0100 + self.sp as u16);
                self.set_ps(ps);
            }

            // ---- NOPs, documented and not (the read forms do read their operand)
            0xea | 0x1a | 0x3a | 0x5a | 0x7a | 0xda | 0xfa => {}
            0x80 | 0x82 | 0x89 | 0xc2 | 0xe2 => imm!(|_: &mut Cpu, _| ()),
            0x04 | 0x44 | 0x64 => read!(self.zp::<ROM, _>(bus, code), |_: &mut Cpu, _| ()),
            0x14 | 0x34 | 0x54 | 0x74 | 0xd4 | 0xf4 => {
                read!(self.zpx::<ROM, _>(bus, code), |_: &mut Cpu, _| ())
            }
            0x0c => read!(self.abs::<ROM, _>(bus, code), |_: &mut Cpu, _| ()),
            0x1c | 0x3c | 0x5c | 0x7c | 0xdc | 0xfc => {
                read!(self.absx::<ROM, _>(bus, code, true), |_: &mut Cpu, _| ())
            }

            // ---- undocumented combinations
            0x0b | 0x2b => imm!(|c: &mut Cpu, v| {
                c.and(v);
                c.c = c.n;
            }),
            0x4b => imm!(|c: &mut Cpu, v: u8| {
                let t = c.a & v;
                c.a = c.lsr(t);
            }),
            0x6b => imm!(|c: &mut Cpu, v| c.arr(v)),
            0x8b => imm!(|c: &mut Cpu, v: u8| {
                c.a = (c.a | 0xee) & c.x & v;
                c.set_nz(c.a);
            }),
            0xab => imm!(|c: &mut Cpu, v: u8| {
                c.a = (c.a | 0xee) & v;
                c.x = c.a;
                c.set_nz(c.a);
            }),
            0xcb => imm!(|c: &mut Cpu, v: u8| {
                let value = ((c.x & c.a) as u16).wrapping_sub(v as u16);
                c.x = value as u8;
                c.set_nz(c.x);
                c.c = value & 0x0100 == 0;
            }),
            0xbb => read!(self.absy::<ROM, _>(bus, code, true), |c: &mut Cpu, v: u8| {
                c.sp &= v;
                c.a = c.sp;
                c.x = c.sp;
                c.set_nz(c.a);
            }),

            0xa7 => read!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.lax(v)),
            0xb7 => read!(self.zpy::<ROM, _>(bus, code), |c: &mut Cpu, v| c.lax(v)),
            0xaf => read!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.lax(v)),
            0xbf => read!(self.absy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.lax(v)),
            0xa3 => read!(self.indx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.lax(v)),
            0xb3 => read!(self.indy::<ROM, _>(bus, code, true), |c: &mut Cpu, v| c.lax(v)),

            0x87 => {
                let a = self.zp::<ROM, _>(bus, code);
                return self.store(bus, a, self.a & self.x);
            }
            0x97 => {
                let a = self.zpy::<ROM, _>(bus, code);
                return self.store(bus, a, self.a & self.x);
            }
            0x8f => {
                let a = self.abs::<ROM, _>(bus, code);
                return self.store(bus, a, self.a & self.x);
            }
            0x83 => {
                let a = self.indx::<ROM, _>(bus, code);
                return self.store(bus, a, self.a & self.x);
            }
            0x93 => {
                let a = self.indy::<ROM, _>(bus, code, false);
                self.poke(bus, a, self.a & self.x & high_plus_one(a))
            }
            0x9f => {
                let a = self.absy::<ROM, _>(bus, code, false);
                self.poke(bus, a, self.a & self.x & high_plus_one(a))
            }
            0x9b => {
                let a = self.absy::<ROM, _>(bus, code, false);
                self.sp = self.a & self.x;
                self.poke(bus, a, self.a & self.x & high_plus_one(a))
            }
            0x9e => {
                let a = self.absy::<ROM, _>(bus, code, false);
                self.poke(bus, a, self.x & high_plus_one(a))
            }
            0x9c => {
                let a = self.absx::<ROM, _>(bus, code, false);
                self.poke(bus, a, self.y & high_plus_one(a))
            }

            0x07 => rmw!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.slo(v)),
            0x17 => rmw!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.slo(v)),
            0x0f => rmw!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.slo(v)),
            0x1f => rmw!(self.absx::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.slo(v)),
            0x1b => rmw!(self.absy::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.slo(v)),
            0x03 => rmw!(self.indx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.slo(v)),
            0x13 => rmw!(self.indy::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.slo(v)),

            0x27 => rmw!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.rla(v)),
            0x37 => rmw!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.rla(v)),
            0x2f => rmw!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.rla(v)),
            0x3f => rmw!(self.absx::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.rla(v)),
            0x3b => rmw!(self.absy::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.rla(v)),
            0x23 => rmw!(self.indx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.rla(v)),
            0x33 => rmw!(self.indy::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.rla(v)),

            0x47 => rmw!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.sre(v)),
            0x57 => rmw!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.sre(v)),
            0x4f => rmw!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.sre(v)),
            0x5f => rmw!(self.absx::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.sre(v)),
            0x5b => rmw!(self.absy::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.sre(v)),
            0x43 => rmw!(self.indx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.sre(v)),
            0x53 => rmw!(self.indy::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.sre(v)),

            0x67 => rmw!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.rra(v)),
            0x77 => rmw!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.rra(v)),
            0x6f => rmw!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.rra(v)),
            0x7f => rmw!(self.absx::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.rra(v)),
            0x7b => rmw!(self.absy::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.rra(v)),
            0x63 => rmw!(self.indx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.rra(v)),
            0x73 => rmw!(self.indy::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.rra(v)),

            0xc7 => rmw!(self.zp::<ROM, _>(bus, code), |c: &mut Cpu, v| c.dcp(v)),
            0xd7 => rmw!(self.zpx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.dcp(v)),
            0xcf => rmw!(self.abs::<ROM, _>(bus, code), |c: &mut Cpu, v| c.dcp(v)),
            0xdf => rmw!(self.absx::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.dcp(v)),
            0xdb => rmw!(self.absy::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.dcp(v)),
            0xc3 => rmw!(self.indx::<ROM, _>(bus, code), |c: &mut Cpu, v| c.dcp(v)),
            0xd3 => rmw!(self.indy::<ROM, _>(bus, code, false), |c: &mut Cpu, v| c.dcp(v)),

            0xe7 => self.isb_at(bus, |c, b| c.zp::<ROM, _>(b, code)),
            0xf7 => self.isb_at(bus, |c, b| c.zpx::<ROM, _>(b, code)),
            0xef => self.isb_at(bus, |c, b| c.abs::<ROM, _>(b, code)),
            0xff => self.isb_at(bus, |c, b| c.absx::<ROM, _>(b, code, false)),
            0xfb => self.isb_at(bus, |c, b| c.absy::<ROM, _>(b, code, false)),
            0xe3 => self.isb_at(bus, |c, b| c.indx::<ROM, _>(b, code)),
            0xf3 => self.isb_at(bus, |c, b| c.indy::<ROM, _>(b, code, false)),

            // JAM (KIL): 02 12 22 32 42 52 62 72 92 B2 D2 F2.
            _ => return Stepped::Jam,
        }
        if self.stopping {
            self.stopping = false;
            return Stepped::Stop;
        }
        Stepped::Done
    }

    #[inline(always)]
    fn lda(&mut self, v: u8) {
        self.a = v;
        self.set_nz(v);
    }
    #[inline(always)]
    fn ldx(&mut self, v: u8) {
        self.x = v;
        self.set_nz(v);
    }
    #[inline(always)]
    fn ldy(&mut self, v: u8) {
        self.y = v;
        self.set_nz(v);
    }
    #[inline(always)]
    fn lax(&mut self, v: u8) {
        self.a = v;
        self.x = v;
        self.set_nz(v);
    }
    #[inline(always)]
    fn ora(&mut self, v: u8) {
        self.a |= v;
        self.set_nz(self.a);
    }
    #[inline(always)]
    fn and(&mut self, v: u8) {
        self.a &= v;
        self.set_nz(self.a);
    }
    #[inline(always)]
    fn eor(&mut self, v: u8) {
        self.a ^= v;
        self.set_nz(self.a);
    }
    #[inline(always)]
    fn bit(&mut self, v: u8) {
        self.not_z = self.a & v != 0;
        self.n = v & 0x80 != 0;
        self.v = v & 0x40 != 0;
    }
    #[inline(always)]
    fn inc(&mut self, v: u8) -> u8 {
        let r = v.wrapping_add(1);
        self.set_nz(r);
        r
    }
    #[inline(always)]
    fn dec(&mut self, v: u8) -> u8 {
        let r = v.wrapping_sub(1);
        self.set_nz(r);
        r
    }
    #[inline(always)]
    fn slo(&mut self, v: u8) -> u8 {
        self.c = v & 0x80 != 0;
        let r = v << 1;
        self.a |= r;
        self.set_nz(self.a);
        r
    }
    #[inline(always)]
    fn rla(&mut self, v: u8) -> u8 {
        let r = (v << 1) | self.c as u8;
        self.a &= r;
        self.c = v & 0x80 != 0;
        self.set_nz(self.a);
        r
    }
    #[inline(always)]
    fn sre(&mut self, v: u8) -> u8 {
        self.c = v & 0x01 != 0;
        let r = v >> 1;
        self.a ^= r;
        self.set_nz(self.a);
        r
    }
    #[inline(always)]
    fn rra(&mut self, v: u8) -> u8 {
        let old_c = if self.c { 0x80 } else { 0 };
        self.c = v & 0x01 != 0;
        let r = (v >> 1) | old_c;
        self.adc(r);
        r
    }
    #[inline(always)]
    fn dcp(&mut self, v: u8) -> u8 {
        let r = v.wrapping_sub(1);
        self.compare(self.a, r);
        r
    }

    /// ISB (INC then SBC). Stella writes the incremented value before the subtraction.
    #[inline(always)]
    fn isb_at<B: Bus>(&mut self, bus: &mut B, addr: impl FnOnce(&mut Cpu, &mut B) -> u16) {
        let a = addr(self, bus);
        let v = self.peek(bus, a).wrapping_add(1);
        self.poke(bus, a, v);
        self.sbc(v);
    }
}

/// `((address >> 8) & 0xff) + 1` as the SHA/SHX/SHY/SHS family uses it.
fn high_plus_one(addr: u16) -> u8 {
    ((addr >> 8) as u8).wrapping_add(1)
}

crate::persist_fields!(Cpu { a, x, y, sp, pc, ir, n, v, b, d, i, not_z, c, jammed });

#[cfg(test)]
mod tests {
    use super::*;

    /// 64 KiB of plain RAM and a cycle counter: enough to check instructions in isolation.
    struct Flat {
        mem: Vec<u8>,
        cycles: u32,
        writes: Vec<(u16, u8)>,
        /// A write here requests a stop, as a VSYNC write does on the console.
        stop_at: Option<u16>,
        stop: bool,
    }

    impl Flat {
        fn with_program(at: u16, code: &[u8]) -> Self {
            let mut mem = vec![0u8; 0x10000];
            mem[at as usize..at as usize + code.len()].copy_from_slice(code);
            mem[0xfffc] = at as u8;
            mem[0xfffd] = (at >> 8) as u8;
            Flat { mem, cycles: 0, writes: Vec::new(), stop_at: None, stop: false }
        }
    }

    impl Bus for Flat {
        fn peek(&mut self, addr: u16) -> u8 {
            self.mem[addr as usize]
        }
        fn poke(&mut self, addr: u16, value: u8, _: bool) {
            self.mem[addr as usize] = value;
            self.writes.push((addr, value));
            self.stop |= self.stop_at == Some(addr);
        }
        fn add_cycles(&mut self, cycles: u32) {
            self.cycles += cycles;
        }
        fn stop_requested(&self) -> bool {
            self.stop
        }
        fn clear_stop(&mut self) {
            self.stop = false;
        }
    }

    #[test]
    fn a_stop_requested_by_a_write_ends_the_run_after_that_instruction() {
        // Through a store, a read-modify-write, a plain push and JSR's second push (made right
        // after a write): each ends the run of 1,000 instructions right after itself.
        #[rustfmt::skip]
        let cases: [(&[u8], u16, u16); 4] = [
            (&[0xea, 0xa9, 0x01, 0x85, 0x20, 0xea], 0x0020, 0x1005), // NOP; LDA #1; STA $20
            (&[0xea, 0xe6, 0x21, 0xea], 0x0021, 0x1003),             // NOP; INC $21
            (&[0xa2, 0x30, 0x9a, 0x48, 0xea], 0x0130, 0x1004),       // LDX #$30; TXS; PHA
            (&[0xa2, 0x30, 0x9a, 0x20, 0x00, 0x20], 0x012f, 0x2000), // ...; JSR $2000
        ];
        for (code, stop_at, pc) in cases {
            let mut bus = Flat::with_program(0x1000, code);
            bus.mem[0x1000 + code.len()..0x2000].fill(0xea);
            bus.mem[0x2000..0x3000].fill(0xea);
            bus.stop_at = Some(stop_at);
            let mut cpu = Cpu::default();
            cpu.reset(&mut bus);
            assert!(cpu.execute(&mut bus, 1000));
            assert_eq!(cpu.pc, pc, "stop at {stop_at:#06x}");
            assert!(!cpu.stopping, "no stop is left over outside a run");
            // The next run starts afresh and goes its full length.
            bus.stop_at = None;
            let before = bus.cycles;
            assert!(cpu.execute(&mut bus, 10));
            assert_eq!(bus.cycles - before, 20, "ten NOPs");
        }
    }

    fn run(code: &[u8], steps: usize) -> (Cpu, Flat) {
        let mut bus = Flat::with_program(0x1000, code);
        let mut cpu = Cpu::default();
        cpu.reset(&mut bus);
        for _ in 0..steps {
            assert_eq!(cpu.step(&mut bus), Stepped::Done);
        }
        (cpu, bus)
    }

    #[test]
    fn reset_reads_the_vector() {
        let (cpu, _) = run(&[], 0);
        assert_eq!(cpu.pc, 0x1000);
        assert_eq!(cpu.sp, 0xff);
        assert_eq!(cpu.ps(), 0x30);
    }

    #[test]
    fn binary_adc_sets_carry_and_overflow() {
        // LDA #$7F; ADC #$01 -> $80, V set, C clear.
        let (cpu, _) = run(&[0xa9, 0x7f, 0x69, 0x01], 2);
        assert_eq!(cpu.a, 0x80);
        assert!(cpu.v && !cpu.c && cpu.n);
        // SEC; LDA #$FF; ADC #$01 -> $01 with carry.
        let (cpu, _) = run(&[0x38, 0xa9, 0xff, 0x69, 0x01], 3);
        assert_eq!(cpu.a, 0x01);
        assert!(cpu.c && !cpu.v);
    }

    #[test]
    fn decimal_adc_and_sbc() {
        // SED; CLC; LDA #$45; ADC #$38 -> $83.
        let (cpu, _) = run(&[0xf8, 0x18, 0xa9, 0x45, 0x69, 0x38], 4);
        assert_eq!(cpu.a, 0x83);
        assert!(!cpu.c);
        // SED; SEC; LDA #$10; SBC #$01 -> $09, carry kept (no borrow).
        let (cpu, _) = run(&[0xf8, 0x38, 0xa9, 0x10, 0xe9, 0x01], 4);
        assert_eq!(cpu.a, 0x09);
        assert!(cpu.c);
        // SED; SEC; LDA #$00; SBC #$01 -> $99, borrow.
        let (cpu, _) = run(&[0xf8, 0x38, 0xa9, 0x00, 0xe9, 0x01], 4);
        assert_eq!(cpu.a, 0x99);
        assert!(!cpu.c);
    }

    #[test]
    fn decimal_sbc_out_of_range_reads_like_stella() {
        // $00 - $FF - 1 in decimal mode: Stella computes 0 - 165 - 1 + 100 = -66 and reads
        // ourBCDTable[1][-66], i.e. ourBCDTable[0][190] = 11 * 10 + 14 = 124.
        let (cpu, _) = run(&[0xf8, 0x18, 0xa9, 0x00, 0xe9, 0xff], 4);
        assert_eq!(cpu.a, 124);
    }

    #[test]
    fn cycles_include_page_cross_and_branch_penalties() {
        // LDX #$01 (2); LDA $10FF,X (4 + 1, crosses a page); STA $20FF,X (5, no penalty).
        let (_, bus) = run(&[0xa2, 0x01, 0xbd, 0xff, 0x10, 0x9d, 0xff, 0x20], 3);
        assert_eq!(bus.cycles, 2 + 5 + 5);
        // BNE taken within the page: 2 + 1.
        let (cpu, bus) = run(&[0xa2, 0x01, 0xd0, 0x02], 2);
        assert_eq!(bus.cycles, 2 + 3);
        assert_eq!(cpu.pc, 0x1006);
    }

    #[test]
    fn jsr_rts_round_trip_and_stack() {
        // JSR $1010 ... at $1010: RTS. After both, PC = $1003, SP back to $FF.
        let mut code = vec![0x20, 0x10, 0x10];
        code.resize(0x10, 0xea);
        code.push(0x60);
        let (cpu, bus) = run(&code, 2);
        assert_eq!(cpu.pc, 0x1003);
        assert_eq!(cpu.sp, 0xff);
        assert_eq!(bus.mem[0x1ff], 0x10);
        assert_eq!(bus.mem[0x1fe], 0x02);
        assert_eq!(bus.cycles, 6 + 6);
    }

    #[test]
    fn indirect_jmp_page_wrap_bug() {
        // JMP ($10FF) takes the high byte from $1000, not $1100.
        let mut bus = Flat::with_program(0x2000, &[0x6c, 0xff, 0x10]);
        bus.mem[0x10ff] = 0x34;
        bus.mem[0x1000] = 0x12;
        bus.mem[0x1100] = 0x99;
        let mut cpu = Cpu::default();
        cpu.reset(&mut bus);
        cpu.step(&mut bus);
        assert_eq!(cpu.pc, 0x1234);
    }

    #[test]
    fn indexed_indirect_pointer_does_not_wrap_in_zero_page() {
        // LDX #$00; LDA ($FF,X): low byte from $FF, high byte from $100 (not $00).
        let mut bus = Flat::with_program(0x1000, &[0xa2, 0x00, 0xa1, 0xff]);
        bus.mem[0xff] = 0x00;
        bus.mem[0x100] = 0x30;
        bus.mem[0x00] = 0x40;
        bus.mem[0x3000] = 0xab;
        let mut cpu = Cpu::default();
        cpu.reset(&mut bus);
        cpu.step(&mut bus);
        cpu.step(&mut bus);
        assert_eq!(cpu.a, 0xab);
    }

    #[test]
    fn undocumented_lax_sax_dcp_isb() {
        // LDA #$F0; LDX #$3C; SAX $80 -> $30; LAX $80 -> A = X = $30;
        // DCP $80 -> $2F, compare A ($30) > $2F so C set; ISB $80 -> $30, A = $30 - $30 = 0.
        let (cpu, bus) =
            run(&[0xa9, 0xf0, 0xa2, 0x3c, 0x87, 0x80, 0xa7, 0x80, 0xc7, 0x80, 0x38, 0xe7, 0x80], 7);
        assert_eq!(bus.mem[0x80], 0x30);
        assert_eq!(cpu.a, 0x00);
        assert_eq!(cpu.x, 0x30);
        assert!(!cpu.not_z);
    }

    #[test]
    fn jam_halts_for_good() {
        let mut bus = Flat::with_program(0x1000, &[0x02, 0xea]);
        let mut cpu = Cpu::default();
        cpu.reset(&mut bus);
        assert!(!cpu.execute(&mut bus, 10));
        assert!(cpu.jammed);
        let pc = cpu.pc;
        assert!(!cpu.execute(&mut bus, 10));
        assert_eq!(cpu.pc, pc);
    }

    #[test]
    fn every_opcode_runs_without_panicking() {
        // Each opcode with arbitrary operands, on every kind of flag state: no panic, and only
        // the twelve JAMs report a halt.
        let jams = [0x02, 0x12, 0x22, 0x32, 0x42, 0x52, 0x62, 0x72, 0x92, 0xb2, 0xd2, 0xf2];
        for op in 0..=255u8 {
            for ps in [0x00u8, 0xff, 0x08, 0x01] {
                let mut bus = Flat::with_program(0x1000, &[op, 0xff, 0xff]);
                let mut cpu = Cpu::default();
                cpu.reset(&mut bus);
                cpu.set_ps(ps);
                cpu.a = 0x99;
                cpu.x = 0xff;
                cpu.y = 0x80;
                let ok = cpu.step(&mut bus) != Stepped::Jam;
                assert_eq!(ok, !jams.contains(&op), "opcode {op:02x}");
                if ok {
                    assert!(bus.cycles >= CYCLES[op as usize] as u32);
                }
            }
        }
    }
}
